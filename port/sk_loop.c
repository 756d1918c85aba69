/*
 * sk_loop.c - the shared firmware loop (sk_loop.h).
 */
#include "sk_loop.h"

#include <string.h>

static uint64_t clock_us(const sk_loop_t *l)
{
    return (l->port->now_us != NULL) ? l->port->now_us(l->port->ctx) : 0U;
}

sk_status_t sk_loop_init(sk_loop_t *l, sk_tracker_t *t, const sk_port_t *p, const sk_loop_cfg_t *cfg)
{
    if ((l == NULL) || (t == NULL) || (p == NULL) || (p->frame_read == NULL)) {
        return SK_E_ARG;
    }
    (void)memset(l, 0, sizeof *l);
    l->tracker = t;
    l->port = p;
    if (cfg != NULL) {
        l->cfg = *cfg;
    }
    if (l->cfg.max_polls == 0U) {
        l->cfg.max_polls = SK_LOOP_DEFAULT_POLLS;
    }
    l->last_frame_us = clock_us(l);
    return SK_OK;
}

static void count_frame_no(sk_loop_t *l, uint32_t no)
{
    if (l->have_last) {
        if (no > l->last_no) {
            l->st.dropped += (no - l->last_no) - 1U;
        } else {
            l->st.reordered++;
        }
    }
    if ((!l->have_last) || (no > l->last_no)) {
        l->last_no = no;
    }
    l->have_last = true;
}

sk_status_t sk_loop_poll(sk_loop_t *l)
{
    sk_port_frame_t f;
    sk_status_t st;
    uint64_t t0;
    uint64_t t1;
    bool was_tracking;
    if ((l == NULL) || (l->port == NULL) || (l->tracker == NULL)) {
        return SK_E_ARG;
    }
    l->st.polls++;
    (void)memset(&f, 0, sizeof f);
    st = l->port->frame_read(l->port->ctx, &f);
    if (st == SK_E_AGAIN) {
        l->st.idle_polls++;
        if (l->port->idle != NULL) {
            l->port->idle(l->port->ctx);
        }
        return SK_E_AGAIN;
    }
    if ((st == SK_E_FORMAT) || (st == SK_E_CAPACITY)) {
        l->st.malformed++;
        return SK_E_FORMAT;
    }
    if (st != SK_OK) {
        return st;
    }
    count_frame_no(l, f.frame_no);
    t0 = clock_us(l);
    was_tracking = (l->tracker->initialized != 0U);
    st = sk_tracker_step(l->tracker, &f.frame, &l->result);
    t1 = clock_us(l);
    l->last_frame_us = t1;
    l->st.frames++;
    if ((st != SK_OK) && (st != SK_E_NOT_INITIALIZED)) {
        l->st.step_errors++;
    }
    if (l->result.pose_valid) {
        l->st.tracked++;
    }
    if (t1 >= t0) {
        uint64_t d = t1 - t0;
        l->st.step_us_sum += d;
        if (d > l->st.step_us_max) {
            l->st.step_us_max = d;
        }
        if (was_tracking && ((l->result.flags & SK_RF_INIT) == 0U)) {
            l->st.steady_frames++;
            l->st.steady_us_sum += d;
            if (d > l->st.steady_us_max) {
                l->st.steady_us_max = d;
            }
        }
        if ((l->cfg.period_us > 0U) && (d > (uint64_t)l->cfg.period_us)) {
            l->st.overruns++;
        }
    }
    if (l->port->result_write != NULL) {
        if (l->port->result_write(l->port->ctx, f.frame_no, &l->result, l->tracker->model.n_segments) == SK_OK) {
            l->st.published++;
        } else {
            l->st.sink_errors++;
        }
    }
    return SK_OK;
}

sk_loop_stop_t sk_loop_run(sk_loop_t *l)
{
    uint64_t i;
    if ((l == NULL) || (l->port == NULL)) {
        return SK_LOOP_SOURCE_ERROR;
    }
    l->st.stop = (uint32_t)SK_LOOP_RUNNING;
    for (i = 0U; i < l->cfg.max_polls; i++) {
        sk_status_t st = sk_loop_poll(l);
        if (st == SK_PORT_END) {
            l->st.stop = (uint32_t)SK_LOOP_SOURCE_END;
        } else if ((st != SK_OK) && (st != SK_E_AGAIN) && (st != SK_E_FORMAT)) {
            l->st.stop = (uint32_t)SK_LOOP_SOURCE_ERROR;
        } else if ((l->cfg.max_frames > 0U) && (l->st.frames >= l->cfg.max_frames)) {
            l->st.stop = (uint32_t)SK_LOOP_MAX_FRAMES;
        } else if ((st == SK_E_AGAIN) && (l->cfg.idle_exit_us > 0U)) {
            uint64_t now = clock_us(l);
            if ((now >= l->last_frame_us) && ((now - l->last_frame_us) >= l->cfg.idle_exit_us)) {
                l->st.stop = (uint32_t)SK_LOOP_IDLE;
            }
        } else {
            /* keep going */
        }
        if (l->st.stop != (uint32_t)SK_LOOP_RUNNING) {
            break;
        }
    }
    if (l->st.stop == (uint32_t)SK_LOOP_RUNNING) {
        l->st.stop = (uint32_t)SK_LOOP_MAX_POLLS;
    }
    return (sk_loop_stop_t)l->st.stop;
}

const char *sk_loop_stop_str(sk_loop_stop_t s)
{
    const char *r;
    switch (s) {
    case SK_LOOP_RUNNING: r = "running"; break;
    case SK_LOOP_SOURCE_END: r = "end of source"; break;
    case SK_LOOP_MAX_FRAMES: r = "max frames"; break;
    case SK_LOOP_IDLE: r = "idle timeout"; break;
    case SK_LOOP_MAX_POLLS: r = "poll cap"; break;
    case SK_LOOP_SOURCE_ERROR: r = "source error"; break;
    default: r = "?"; break;
    }
    return r;
}

/* Minimal formatting without stdio: append text / a decimal number. */
typedef struct {
    char b[160];
    uint32_t n;
} line_t;

static void put_s(line_t *ln, const char *s)
{
    uint32_t i;
    for (i = 0U; (s[i] != '\0') && (i < 160U); i++) {
        if (ln->n + 1U < (uint32_t)sizeof ln->b) {
            ln->b[ln->n] = s[i];
            ln->n++;
        }
    }
    ln->b[ln->n] = '\0';
}

static void put_n(line_t *ln, uint64_t v)
{
    char d[24];
    uint32_t k = 0U;
    uint64_t x = v;
    do {
        d[k] = (char)('0' + (int)(x % 10U));
        x /= 10U;
        k++;
    } while ((x > 0U) && (k < 24U));
    while (k > 0U) {
        char one[2];
        k--;
        one[0] = d[k];
        one[1] = '\0';
        put_s(ln, one);
    }
}

static void emit(const sk_loop_t *l, line_t *ln)
{
    if (l->port->log != NULL) {
        l->port->log(l->port->ctx, ln->b);
    }
    ln->n = 0U;
    ln->b[0] = '\0';
}

void sk_loop_report(const sk_loop_t *l)
{
    line_t ln;
    if ((l == NULL) || (l->port == NULL)) {
        return;
    }
    ln.n = 0U;
    ln.b[0] = '\0';
    put_s(&ln, "loop: frames ");
    put_n(&ln, l->st.frames);
    put_s(&ln, " published ");
    put_n(&ln, l->st.published);
    put_s(&ln, " tracked ");
    put_n(&ln, l->st.tracked);
    put_s(&ln, " dropped ");
    put_n(&ln, l->st.dropped);
    put_s(&ln, " reordered ");
    put_n(&ln, l->st.reordered);
    put_s(&ln, " malformed ");
    put_n(&ln, l->st.malformed);
    emit(l, &ln);
    put_s(&ln, "loop: sink errors ");
    put_n(&ln, l->st.sink_errors);
    put_s(&ln, " step errors ");
    put_n(&ln, l->st.step_errors);
    put_s(&ln, " overruns ");
    put_n(&ln, l->st.overruns);
    put_s(&ln, " step us sum ");
    put_n(&ln, l->st.step_us_sum);
    put_s(&ln, " max ");
    put_n(&ln, l->st.step_us_max);
    put_s(&ln, " polls ");
    put_n(&ln, l->st.polls);
    emit(l, &ln);
    put_s(&ln, "loop: steady frames ");
    put_n(&ln, l->st.steady_frames);
    put_s(&ln, " steady us sum ");
    put_n(&ln, l->st.steady_us_sum);
    put_s(&ln, " max ");
    put_n(&ln, l->st.steady_us_max);
    emit(l, &ln);
    put_s(&ln, "loop: stopped: ");
    put_s(&ln, sk_loop_stop_str((sk_loop_stop_t)l->st.stop));
    emit(l, &ln);
}
