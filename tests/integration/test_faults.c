/*
 * test_faults.c - fault injection on whole synthetic recordings (issue
 * "Robustness", item 2; results in docs/robustness.md).
 *
 * Recordings (in memory, synth_run, evaluation seeds 8001+): a human walk at
 * 100 Hz (12 s) and a sheep walk at 300 Hz (8 s). Each frame is built as
 * sim/track.c builds it (present points only, shuffled with sim_shuffle from
 * a seeded generator), then a fault is injected, and sk_tracker_step runs
 * from the external start (SK_INIT_EXTERNAL + the truth pose of frame 0) and,
 * for the human, from the standing start (SK_INIT_TPOSE).
 *
 * Per case: no crash; the affected frames flagged as fits the fault; the
 * frames from the end of the fault to recovery (the first frame that starts
 * RUN_OK good frames in a row: SK_OK, pose published, no bad-frame flag, at
 * least 90 % of the present true markers labeled) within a bound set from the
 * measured value with margin; labeling accuracy (sim/eval.h) over the frames
 * from the recovery point on >= 99.5 %. Every case prints one row of the
 * table of docs/robustness.md with print_message.
 *
 * "Half the markers gone for 10 s" of the issue runs for 3 s here to keep
 * the test short.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eval.h"
#include "rec.h"
#include "shuffle.h"
#include "skeltrack/sk_tracker.h"
#include "synth.h"

#define RUN_OK 10        /* good frames in a row that make a recovery */
#define MIN_ACC 0.995    /* labeling accuracy after recovery */
#define N_INJ_GHOSTS 5   /* 10x the default 0.5 ghosts per frame */
#define FAULT_T0_S 4.0   /* every fault starts here */

typedef enum {
    F_NONE,
    F_ALL_GONE,   /* every point gone for 1 s */
    F_HALF_GONE,  /* every other true marker gone for 3 s */
    F_GHOSTS,     /* 5 extra ghost points per frame near the body for 2 s */
    F_REPEAT,     /* every frame of 1 s sent twice with the same t_us */
    F_DROP,       /* 2 of 3 frames dropped for 2 s, then a 0.3 s gap */
    F_BACK_GLITCH,/* 5 frames stamped 0.5 s in the past, then correct times */
    F_BACK_STEP,  /* the clock steps back 1 s and stays */
    F_LEAVE,      /* subject leaves the volume: all points gone for 3 s */
    F_FALLOFF,    /* one marker falls to the floor and stays there */
    F_JUMP        /* the whole cloud jumps by 0.5 m and stays shifted */
} fault_t;

static const char *const fault_name[] = {
    "none (reference)", "all markers gone 1 s", "half the markers gone 3 s", "10x ghosts 2 s",
    "repeated frames 1 s", "dropped frames 2 s + 0.3 s gap", "time backwards (5-frame glitch)",
    "time backwards (clock -1 s)", "leave volume 3 s", "marker falls off", "cloud jumps 0.5 m"};

/* ---- recordings --------------------------------------------------------- */

typedef struct {
    synth_result_t r;
    const sk_model_t *ref;
    const char *name;
    int *true_of;   /* per rec point: true marker index or -1 (ghost slot) */
    int ok;
} recording_t;

static recording_t g_human, g_sheep;
static long g_trace; /* FAULTS_TRACE=N: print N frames after each fault (debugging) */

static int gen(recording_t *g, const char *model, double seconds, uint64_t seed)
{
    synth_params_t p;
    char err[256];
    int i, k = 0;
    memset(g, 0, sizeof *g);
    synth_params_default(&p, model);
    snprintf(p.motion, sizeof p.motion, "walk");
    p.seconds = seconds;
    p.seed = seed;
    if (synth_run(&p, &g->r, err, sizeof err) != 0) {
        print_error("synth_run: %s\n", err);
        return -1;
    }
    g->ref = sk_model_builtin(model);
    g->name = model;
    g->true_of = malloc(sizeof(int) * (size_t)g->r.rec.n_points);
    if (g->ref == NULL || g->true_of == NULL) return -1;
    for (i = 0; i < g->r.rec.n_points; i++) {
        g->true_of[i] = g->r.rec.points[i].kind == REC_MARKER ? k++ : -1;
    }
    g->ok = 1;
    return 0;
}

static int setup(void **state)
{
    (void)state;
    if (getenv("FAULTS_TRACE") != NULL) g_trace = atol(getenv("FAULTS_TRACE"));
    if (gen(&g_human, "human", 12.0, 8001U) != 0) return -1;
    if (gen(&g_sheep, "sheep", 8.0, 8002U) != 0) return -1;
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    synth_result_free(&g_human.r);
    synth_result_free(&g_sheep.r);
    free(g_human.true_of);
    free(g_sheep.true_of);
    return 0;
}

/* ---- one run ------------------------------------------------------------ */

#define CAP (SK_MAX_OBS)

static sk_tracker_t T;
static sk_result_t R;

typedef struct {
    long nf, f0, f_end;      /* frames; fault start; first frame after the fault */
    long recover_frame;      /* -1: never */
    long recover_frames;     /* recover_frame - f_end */
    double acc;              /* after recovery */
    double labeled;          /* labeled share of true observations after recovery */
    long correct, scored;
    /* what the tracker did in the fault window (f0 .. f_end-1) plus extras */
    long win_frames, win_bad, win_empty, win_lost, win_notinit, win_time, win_ok;
    long reseeds;                     /* external start given again after a loss */
    long repeat_steps, repeat_time;   /* second sends of repeated frames */
    long lost_seen;     /* SK_E_LOST seen */
    long notinit_after_lost;          /* SK_E_NOT_INITIALIZED frames after the first loss */
    long frames_after_lost;
    long inj_ghost_obs, inj_ghost_rejected;
    long fall_obs, fall_old_id, fall_last_old; /* marker fall-off: frames the fallen point kept its id */
    int fall_id, fall_end_label;
    sk_counters_t cnt;
} outcome_t;

static int   g_order[CAP + 64];
static int   g_true[CAP + 64];
static int   g_src[CAP + 64];
static float g_xyz[3 * (CAP + 64)];

/* labels and true indices of every observation sent, by frame (g_off) */
static int16_t *g_lab;
static int *g_tlab;
static long *g_off;
static long g_nlab;

static long t0_frame(const recording_t *g) { return (long)llround(FAULT_T0_S * g->r.rate_hz); }

static void run(const recording_t *g, fault_t fault, sk_init_method_t im, outcome_t *o)
{
    const synth_result_t *r = &g->r;
    const rec_t *rec = &r->rec;
    const double rate = r->rate_hz;
    sk_params_t prm;
    eval_label_t ev;
    uint64_t rng = 8101U * 0x9E3779B97F4A7C15ULL + 1U;
    uint64_t grng = 0x1234567ULL;
    long f, nf = r->n_frames;
    long dur = 0;
    int seen_lost = 0;
    sk_status_t last_st = SK_OK;
    int *statuses;
    unsigned char *good;
    float gh_pos[N_INJ_GHOSTS][3];
    int gh_life[N_INJ_GHOSTS];
    int fall_k = -1;      /* rec point index that falls */
    float fall_pos[3] = {0, 0, 0};
    int i;

    memset(o, 0, sizeof *o);
    memset(gh_life, 0, sizeof gh_life);
    o->nf = nf;
    o->f0 = t0_frame(g);
    o->fall_id = -99;
    switch (fault) {
    case F_ALL_GONE: dur = (long)llround(1.0 * rate); break;
    case F_HALF_GONE: dur = (long)llround(3.0 * rate); break;
    case F_GHOSTS: dur = (long)llround(2.0 * rate); break;
    case F_REPEAT: dur = (long)llround(1.0 * rate); break;
    case F_DROP: dur = (long)llround(2.3 * rate); break;
    case F_BACK_GLITCH: dur = 5; break;
    case F_BACK_STEP: dur = (long)llround(1.0 * rate); break; /* frames whose stamps are not after the last good one */
    case F_LEAVE: dur = (long)llround(3.0 * rate); break;
    default: dur = 0; break;
    }
    o->f_end = o->f0 + dur;
    statuses = malloc(sizeof(int) * (size_t)nf);
    good = calloc((size_t)nf, 1);
    assert_non_null(statuses);
    assert_non_null(good);
    g_lab = malloc(sizeof(int16_t) * (size_t)nf * (size_t)(rec->n_points + N_INJ_GHOSTS + 1));
    g_tlab = malloc(sizeof(int) * (size_t)nf * (size_t)(rec->n_points + N_INJ_GHOSTS + 1));
    g_off = calloc((size_t)nf + 1U, sizeof(long));
    assert_non_null(g_lab);
    assert_non_null(g_tlab);
    assert_non_null(g_off);
    g_nlab = 0;

    if (fault == F_FALLOFF) {
        /* the lowest true marker at f0 (a foot or hoof marker): it drops
         * straight down to the floor there and stays while the body walks on,
         * the hardest case for "not keeping its id" */
        float best = 1e9f;
        for (i = 0; i < rec->n_points; i++) {
            if (g->true_of[i] < 0 || !rec_present(rec, o->f0, i)) continue;
            if (rec_at_c(rec, o->f0, i)[2] < best) {
                best = rec_at_c(rec, o->f0, i)[2];
                fall_k = i;
            }
        }
        assert_true(fall_k >= 0);
        fall_pos[0] = rec_at_c(rec, o->f0, fall_k)[0];
        fall_pos[1] = rec_at_c(rec, o->f0, fall_k)[1];
        fall_pos[2] = 0.005f;
    }

    sk_params_default(&prm);
    prm.init_method = im;
    assert_int_equal(sk_tracker_init(&T, &prm, g->ref), SK_OK);
    if (im == SK_INIT_EXTERNAL) {
        assert_int_equal(sk_tracker_set_pose(&T, &r->poses[0], (float)r->model.height_m), SK_OK);
    }
    assert_int_equal(eval_label_init(&ev, r->n_markers, SK_MAX_MARKERS, nf), 0);

    for (f = 0; f < nf; f++) {
        sk_frame_t fr;
        sk_status_t st;
        int n = 0, np = 0, n_true_present = 0, in_win = f >= o->f0 && f < o->f_end;
        int64_t t_us = (int64_t)llround((double)f * 1e6 / rate);
        int p;
        int sends = 1, s;
        /* the present points of the recording, as sim/track.c takes them */
        for (p = 0; p < rec->n_points; p++) {
            if (rec->points[p].kind == REC_MODEL) continue;
            if (p == fall_k && f >= o->f0) {
                g_order[np++] = p; /* on the floor from f0 on, always seen */
                continue;
            }
            if (!rec_present(rec, f, p)) continue;
            if (in_win && (fault == F_ALL_GONE || fault == F_LEAVE)) continue;
            if (in_win && fault == F_HALF_GONE && g->true_of[p] >= 0 && (g->true_of[p] & 1) == 0) continue;
            g_order[np++] = p;
        }
        n = np;
        if (in_win && fault == F_GHOSTS) {
            for (i = 0; i < N_INJ_GHOSTS; i++) {
                if (gh_life[i] <= 0 && np > 0) {
                    /* born near a random present point, 5..25 cm away, lives 1..8 frames */
                    const float *c = rec_at_c(rec, f, g_order[sim_rng_next(&grng) % (uint64_t)np]);
                    double u = (double)(sim_rng_next(&grng) >> 11) / 9007199254740992.0;
                    double v = (double)(sim_rng_next(&grng) >> 11) / 9007199254740992.0;
                    double w = (double)(sim_rng_next(&grng) >> 11) / 9007199254740992.0;
                    double th = 6.283185307179586 * u, cz = 2.0 * v - 1.0, rr = 0.05 + 0.20 * w;
                    double sz = sqrt(1.0 - cz * cz);
                    gh_pos[i][0] = c[0] + (float)(rr * sz * cos(th));
                    gh_pos[i][1] = c[1] + (float)(rr * sz * sin(th));
                    gh_pos[i][2] = c[2] + (float)(rr * cz);
                    gh_life[i] = 1 + (int)(sim_rng_next(&grng) % 8U);
                }
                if (gh_life[i] > 0) {
                    g_order[n++] = -1 - i;
                    gh_life[i]--;
                }
            }
        }
        sim_shuffle(g_order, n, &rng);
        for (i = 0; i < n; i++) {
            int q = g_order[i];
            const float *src;
            if (q < 0) {
                src = gh_pos[-1 - q];
                g_true[i] = -1;
            } else if (q == fall_k && f >= o->f0) {
                src = fall_pos;
                g_true[i] = -2; /* scored apart */
            } else {
                src = rec_at_c(rec, f, q);
                g_true[i] = g->true_of[q];
                if (g_true[i] >= 0) n_true_present++;
            }
            g_src[i] = q;
            memcpy(&g_xyz[3 * i], src, 3 * sizeof(float));
            if (fault == F_JUMP && f >= o->f0) g_xyz[3 * i] += 0.5f;
        }
        if (fault == F_BACK_GLITCH && in_win) t_us -= 500000;
        if (fault == F_BACK_STEP && f >= o->f0) t_us -= 1000000;
        if (fault == F_REPEAT && in_win) sends = 2;
        if (fault == F_DROP && in_win) {
            long k = f - o->f0;
            if (k >= (long)llround(2.0 * rate) || (k % 3) != 0) {
                statuses[f] = -100; /* dropped: never sent */
                good[f] = 0;
                g_off[f + 1] = g_nlab;
                continue;
            }
        }
        /* the external start's contract: after a loss the caller gives the
         * pose again (here the truth, shifted with the cloud); not when the
         * subject left the volume, where the waiting itself is asserted */
        if (im == SK_INIT_EXTERNAL && fault != F_LEAVE && n > 0 &&
            (last_st == SK_E_LOST || last_st == SK_E_NOT_INITIALIZED)) {
            sk_pose_t ps = r->poses[f];
            if (fault == F_JUMP && f >= o->f0) ps.root_m.x += 0.5f;
            assert_int_equal(sk_tracker_set_pose(&T, &ps, (float)r->model.height_m), SK_OK);
            o->reseeds++;
        }
        fr.t_us = t_us;
        fr.n_obs = (uint32_t)n;
        fr.xyz = g_xyz;
        for (s = 0; s < sends; s++) {
            st = sk_tracker_step(&T, &fr, &R);
            if (s == 1) {
                o->repeat_steps++;
                if (st == SK_E_TIME && (R.flags & SK_RF_BAD_FRAME) != 0U) o->repeat_time++;
                continue;
            }
            statuses[f] = (int)st;
            last_st = st;
            if (st == SK_E_LOST) {
                o->lost_seen++;
                seen_lost = 1;
            } else if (seen_lost) {
                o->frames_after_lost++;
                if (st == SK_E_NOT_INITIALIZED && R.n_labeled == 0U) o->notinit_after_lost++;
            }
            if (in_win) {
                o->win_frames++;
                if ((R.flags & SK_RF_BAD_FRAME) != 0U) o->win_bad++;
                if ((R.flags & SK_RF_EMPTY) != 0U) o->win_empty++;
                if (st == SK_E_LOST || (R.flags & SK_RF_LOST) != 0U) o->win_lost++;
                if (st == SK_E_NOT_INITIALIZED) o->win_notinit++;
                if (st == SK_E_TIME) o->win_time++;
                if (st == SK_OK && (R.flags & SK_RF_BAD_FRAME) == 0U) o->win_ok++;
            }
            {
                uint32_t nl = 0;
                for (i = 0; i < n && i < (int)R.n_obs; i++) {
                    if (g_true[i] >= 0 && R.label[i] >= 0) nl++;
                    if (g_src[i] < 0) {
                        o->inj_ghost_obs++;
                        if (R.label[i] < 0) o->inj_ghost_rejected++;
                    }
                    if (g_true[i] == -2 && f > 0) {
                        o->fall_obs++;
                        o->fall_end_label = R.label[i];
                        if (R.label[i] == o->fall_id) {
                            o->fall_old_id++;
                            o->fall_last_old = f;
                        }
                    }
                    if (fall_k >= 0 && f == o->f0 - 1 && g_src[i] == fall_k) o->fall_id = R.label[i];
                }
                if (g_trace && f >= o->f0 - 2 && f < o->f_end + g_trace) {
                    fprintf(stderr, "f %ld st %d fl 0x%02x lab %u/%d(true %u) gh %u mk %u cost %.4g\n", f, (int)st,
                            (unsigned)R.flags, R.n_labeled, n_true_present, nl, R.n_ghosts, R.n_markers, (double)R.cost);
                }
                good[f] = (unsigned char)(st == SK_OK && R.pose_valid && (R.flags & SK_RF_BAD_FRAME) == 0U &&
                                          (double)nl >= 0.9 * (double)n_true_present);
            }
        }
        /* this frame's labels, scored once the recovery point is known */
        for (i = 0; i < n; i++) {
            g_lab[g_nlab] = (statuses[f] == (int)SK_OK) ? R.label[i] : (int16_t)SK_LABEL_NONE;
            g_tlab[g_nlab] = g_true[i];
            g_nlab++;
        }
        g_off[f + 1] = g_nlab;
    }
    o->cnt = T.count;
    /* recovery: the first frame at or after f_end that starts RUN_OK good
     * frames in a row (dropped frames are passed over) */
    o->recover_frame = -1;
    for (f = o->f_end; f < nf && o->recover_frame < 0; f++) {
        long k = f, run_n = 0;
        if (statuses[f] == -100 || !good[f]) continue;
        while (k < nf && run_n < RUN_OK) {
            if (statuses[k] == -100) { k++; continue; }
            if (!good[k]) break;
            run_n++;
            k++;
        }
        if (run_n >= RUN_OK) o->recover_frame = f;
    }
    o->recover_frames = o->recover_frame >= 0 ? o->recover_frame - o->f_end : -1;
    {
        /* scored from the recovery point; without one, from the fault's end
         * (reported, to show what the labels are worth in that state) */
        for (f = o->recover_frame >= 0 ? o->recover_frame : o->f_end; f < nf; f++) {
            long a;
            for (a = g_off[f]; a < g_off[f + 1]; a++) {
                if (g_tlab[a] == -2) continue; /* the fallen marker: checked apart */
                eval_label_add(&ev, f, g_tlab[a], g_lab[a], 1);
            }
        }
    }
    assert_int_equal(eval_label_finish(&ev), 0);
    o->acc = ev.accuracy;
    o->labeled = ev.labeled_fraction;
    o->correct = ev.correct;
    o->scored = ev.labeled_true + ev.ghost_as_marker;
    eval_label_free(&ev);
    free(statuses);
    free(good);
    free(g_lab);
    free(g_tlab);
    free(g_off);
}


/* ---- cases -------------------------------------------------------------- */

typedef struct {
    recording_t *g;
    fault_t fault;
    sk_init_method_t im;
    long max_recover;   /* asserted bound on frames to recover (measured, with margin) */
    const char *bug;    /* non-NULL: a known tracker bug, the case is skipped after its row */
} case_t;

static const char *init_name(sk_init_method_t im) { return im == SK_INIT_EXTERNAL ? "external" : "standing"; }

static void did_text(const case_t *c, const outcome_t *o, char *buf, size_t len)
{
    int k = 0;
    k += snprintf(buf + k, len - (size_t)k, "window %ld fr: bad %ld, empty %ld, time %ld, not-init %ld, ok %ld; ",
                  o->win_frames, o->win_bad, o->win_empty, o->win_time, o->win_notinit, o->win_ok);
    k += snprintf(buf + k, len - (size_t)k, "lost %u, inits %u, shifts %u, body found again %u, new %u, reacq %u",
                  o->cnt.lost_events, o->cnt.inits, o->cnt.shifts, o->cnt.reacquisitions, o->cnt.new_markers,
                  o->cnt.reacquired);
    if (o->reseeds > 0) k += snprintf(buf + k, len - (size_t)k, ", external pose given again %ld x", o->reseeds);
    if (c->fault == F_REPEAT) {
        k += snprintf(buf + k, len - (size_t)k, "; repeats %ld -> SK_E_TIME %ld", o->repeat_steps, o->repeat_time);
    }
    if (c->fault == F_GHOSTS) {
        k += snprintf(buf + k, len - (size_t)k, "; injected ghosts %ld, rejected %ld", o->inj_ghost_obs,
                      o->inj_ghost_rejected);
    }
    if (c->fault == F_FALLOFF) {
        k += snprintf(buf + k, len - (size_t)k,
                      "; fallen point kept its id %d on %ld of %ld frames (last frame %ld, fall at %ld), label at the end %s %d",
                      o->fall_id, o->fall_old_id, o->fall_obs, o->fall_last_old, o->f0,
                      o->fall_end_label < 0 ? "ghost" : "marker", o->fall_end_label);
    }
    if (c->fault == F_LEAVE && c->im == SK_INIT_EXTERNAL) {
        k += snprintf(buf + k, len - (size_t)k, "; after SK_E_LOST: %ld of %ld frames SK_E_NOT_INITIALIZED",
                      o->notinit_after_lost, o->frames_after_lost);
    }
    (void)k;
}

static void run_case(const case_t *c)
{
    outcome_t o;
    char did[512];
    int waits = c->fault == F_LEAVE && c->im == SK_INIT_EXTERNAL;
    int pass;
    assert_true(c->g->ok);
    run(c->g, c->fault, c->im, &o);
    did_text(c, &o, did, sizeof did);
    pass = c->bug != NULL ? 0 : waits ? (o.lost_seen == 1 && o.notinit_after_lost == o.frames_after_lost &&
                    o.frames_after_lost > 0)
                 : (o.recover_frame >= 0 && o.recover_frames <= c->max_recover && o.acc >= MIN_ACC);
    if (c->bug != NULL) {
        print_message("| %s | %s | %s | %s | %s | %.2f %% from the fault's end (%ld/%ld, labeled %.1f %%) | "
                      "SKIP: %s |\n",
                      c->g->name, init_name(c->im), fault_name[c->fault], did,
                      o.recover_frame >= 0 ? "recovered late" : "never (to the end)", 100.0 * o.acc, o.correct,
                      o.scored, 100.0 * o.labeled, c->bug);
    } else if (waits) {
        print_message("| %s | %s | %s | %s | waits (SK_E_NOT_INITIALIZED to the end, by design) | - | %s |\n",
                      c->g->name, init_name(c->im), fault_name[c->fault], did, pass ? "pass" : "FAIL");
    } else {
        print_message("| %s | %s | %s | %s | %ld (bound %ld) | %.2f %% (%ld/%ld, labeled %.1f %%) | %s |\n",
                      c->g->name, init_name(c->im), fault_name[c->fault], did, o.recover_frames, c->max_recover,
                      100.0 * o.acc, o.correct, o.scored, 100.0 * o.labeled, pass ? "pass" : "FAIL");
    }
    /* the fault was seen as it should be */
    switch (c->fault) {
    case F_ALL_GONE:
    case F_LEAVE:
        assert_int_equal(o.win_empty, o.win_frames);
        assert_int_equal(o.win_ok, 0);
        break;
    case F_REPEAT:
        assert_true(o.repeat_steps > 0);
        assert_int_equal(o.repeat_time, o.repeat_steps);
        assert_int_equal(o.cnt.time_frames, (uint32_t)o.repeat_steps);
        break;
    case F_BACK_GLITCH:
    case F_BACK_STEP:
        assert_int_equal(o.win_time, o.win_frames);
        assert_int_equal(o.win_bad, o.win_frames);
        break;
    case F_GHOSTS:
        assert_true(o.inj_ghost_obs > 0);
        assert_true((double)o.inj_ghost_rejected >= 0.95 * (double)o.inj_ghost_obs);
        break;
    case F_FALLOFF:
        assert_true(o.fall_id >= 0);
        assert_true(o.fall_obs > 0);
        /* it may keep its id for a moment, never for the rest of the recording,
         * and it ends as a ghost or as a new marker */
        assert_true(o.fall_last_old < o.f0 + (long)llround(1.0 * c->g->r.rate_hz));
        assert_true(o.fall_end_label != o.fall_id);
        break;
    default:
        break;
    }
    if (c->bug != NULL) {
        skip();
    }
    if (waits) {
        assert_int_equal(o.lost_seen, 1);
        assert_true(o.frames_after_lost > 0);
        assert_int_equal(o.notinit_after_lost, o.frames_after_lost);
        return;
    }
    assert_true(o.recover_frame >= 0);
    assert_true(o.recover_frames <= c->max_recover);
    assert_true(o.acc >= MIN_ACC);
}

#define CASE(fn, G, F, IM, B) CASEB(fn, G, F, IM, B, NULL)
#define CASEB(fn, G, F, IM, B, BUG)                                                                               \
    static void fn(void **state)                                                                             \
    {                                                                                                        \
        case_t c = {&G, F, IM, B, BUG};                                                                        \
        (void)state;                                                                                         \
        run_case(&c);                                                                                        \
    }

#define HE SK_INIT_EXTERNAL
#define HT SK_INIT_TPOSE
/* bounds: frames at the recording's rate, measured values in docs/robustness.md */
CASE(h_ext_none, g_human, F_NONE, HE, 10)
CASE(h_tp_none, g_human, F_NONE, HT, 10)
CASE(s_ext_none, g_sheep, F_NONE, HE, 30)
CASE(h_ext_allgone, g_human, F_ALL_GONE, HE, 20)
CASE(h_tp_allgone, g_human, F_ALL_GONE, HT, 20)
CASE(s_ext_allgone, g_sheep, F_ALL_GONE, HE, 60)
CASE(h_ext_half, g_human, F_HALF_GONE, HE, 60)
CASE(h_tp_half, g_human, F_HALF_GONE, HT, 20)
CASE(s_ext_half, g_sheep, F_HALF_GONE, HE, 60)
CASE(h_ext_ghosts, g_human, F_GHOSTS, HE, 10)
CASE(h_tp_ghosts, g_human, F_GHOSTS, HT, 10)
CASE(s_ext_ghosts, g_sheep, F_GHOSTS, HE, 30)
CASE(h_ext_repeat, g_human, F_REPEAT, HE, 10)
CASE(h_tp_repeat, g_human, F_REPEAT, HT, 10)
CASE(s_ext_repeat, g_sheep, F_REPEAT, HE, 30)
CASE(h_ext_drop, g_human, F_DROP, HE, 10)
CASE(h_tp_drop, g_human, F_DROP, HT, 10)
CASE(s_ext_drop, g_sheep, F_DROP, HE, 30)
CASE(h_ext_backg, g_human, F_BACK_GLITCH, HE, 10)
CASE(h_tp_backg, g_human, F_BACK_GLITCH, HT, 10)
CASE(s_ext_backg, g_sheep, F_BACK_GLITCH, HE, 30)
CASE(h_ext_backs, g_human, F_BACK_STEP, HE, 30)
CASE(h_tp_backs, g_human, F_BACK_STEP, HT, 30)
CASE(s_ext_backs, g_sheep, F_BACK_STEP, HE, 30)
CASE(h_ext_leave, g_human, F_LEAVE, HE, 0)
CASE(h_tp_leave, g_human, F_LEAVE, HT, 20)
CASE(s_ext_leave, g_sheep, F_LEAVE, HE, 0)
CASE(h_ext_fall, g_human, F_FALLOFF, HE, 10)
CASE(h_tp_fall, g_human, F_FALLOFF, HT, 10)
CASE(s_ext_fall, g_sheep, F_FALLOFF, HE, 30)
/* BUG-A (the jump was not followed) is fixed: the common shift starts from
 * the centroids and is refined by a translation-only ICP */
CASE(h_ext_jump, g_human, F_JUMP, HE, 10)
CASE(h_tp_jump, g_human, F_JUMP, HT, 10)
CASE(s_ext_jump, g_sheep, F_JUMP, HE, 30)

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(h_ext_none),    cmocka_unit_test(h_tp_none),    cmocka_unit_test(s_ext_none),
        cmocka_unit_test(h_ext_allgone), cmocka_unit_test(h_tp_allgone), cmocka_unit_test(s_ext_allgone),
        cmocka_unit_test(h_ext_half),    cmocka_unit_test(h_tp_half),    cmocka_unit_test(s_ext_half),
        cmocka_unit_test(h_ext_ghosts),  cmocka_unit_test(h_tp_ghosts),  cmocka_unit_test(s_ext_ghosts),
        cmocka_unit_test(h_ext_repeat),  cmocka_unit_test(h_tp_repeat),  cmocka_unit_test(s_ext_repeat),
        cmocka_unit_test(h_ext_drop),    cmocka_unit_test(h_tp_drop),    cmocka_unit_test(s_ext_drop),
        cmocka_unit_test(h_ext_backg),   cmocka_unit_test(h_tp_backg),   cmocka_unit_test(s_ext_backg),
        cmocka_unit_test(h_ext_backs),   cmocka_unit_test(h_tp_backs),   cmocka_unit_test(s_ext_backs),
        cmocka_unit_test(h_ext_leave),   cmocka_unit_test(h_tp_leave),   cmocka_unit_test(s_ext_leave),
        cmocka_unit_test(h_ext_fall),    cmocka_unit_test(h_tp_fall),    cmocka_unit_test(s_ext_fall),
        cmocka_unit_test(h_ext_jump),    cmocka_unit_test(h_tp_jump),    cmocka_unit_test(s_ext_jump),
    };
    if (getenv("FAULTS_FILTER") != NULL) cmocka_set_test_filter(getenv("FAULTS_FILTER"));
    return cmocka_run_group_tests(tests, setup, teardown);
}
