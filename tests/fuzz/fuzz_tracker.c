/*
 * fuzz_tracker.c - libFuzzer harness for sk_tracker_step on adversarial
 * frames decoded from the fuzz input. Built and run by `make fuzz`
 * (tools/fuzz.sh); seeds come from a short synthetic recording
 * (tests/fuzz/seed_gen.c).
 *
 * Input format (every field optional: decoding stops where the data ends):
 *   byte 0   configuration: bit 0 model (0 sheep, 1 human); bits 1-2 start
 *            (0: SK_INIT_EXTERNAL from the rest pose, 1: SK_INIT_KMEANS for
 *            the sheep, SK_INIT_EXTERNAL for the human, 2: SK_INIT_TPOSE,
 *            3: SK_INIT_EXTERNAL with a pose from the input); bit 3 update
 *            step off; bits 4-7 frame period (1 + v) ms
 *   byte 1   height of the external pose: model height * (0.5 + b / 128);
 *            with start 3: model height * (b - 8) * 0.03
 *   then frames, each:
 *     A  count: 0..SK_MAX_OBS as A % (SK_MAX_OBS + 1) for A < 250;
 *        250..254: SK_MAX_OBS + 1 + (A - 250) * 97 points (capacity);
 *        255: a tracker reset (sk_tracker_reset), no frame
 *     B  time: bits 0-2: 0-3 one period, 4 the same time again, 5 back by
 *        (B >> 3) ms, 6 forward by (B >> 3) s, 7 INT64_MAX / INT64_MIN /
 *        0 / -1 by (B >> 3) % 4
 *     C  cloud: bits 0-1: 0 points one by one, 1 all points identical,
 *        2 the rest-pose cloud moved by the first point, 3 the previous
 *        frame's points moved by the first point
 *     points: 7 bytes each: a mode byte then x, y, z as int16 LE mm.
 *        mode < 0xF0: the coordinates; 0xF0 + k: a special value in axis
 *        k % 3 (NaN, +Inf, -Inf, 1e30, -FLT_MAX, denormal, 3e38, -0)
 *   at most FZ_MAX_FRAMES frames per input (FZ_MAX_FRAMES_SEARCH with the
 *   standing or k-means start, whose search per frame is slow).
 *
 * Invariants (abort() on violation, so the fuzzer reports it):
 *   - the status is one sk_tracker_step documents (SK_OK,
 *     SK_E_NOT_INITIALIZED, SK_E_LOST, SK_E_CAPACITY, SK_E_TIME);
 *   - out->n_obs <= SK_MAX_OBS, n_markers <= SK_MAX_MARKERS, n_labeled +
 *     n_ghosts <= n_obs;
 *   - every label is a marker id < n_markers or one of SK_LABEL_*; a
 *     non-finite observation is never labeled as a marker;
 *   - pose_valid: n_joints is the model's, every joint, the root and the
 *     quaternions are finite;
 *   - a clean frame afterwards returns a documented status without crash.
 */
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "skeltrack/sk_skeleton.h"
#include "skeltrack/sk_tracker.h"

/* -DFZ_TRACE: one line per step on stderr (count, time, status, step time),
 * to study a reproduction outside the fuzzer. */
#ifdef FZ_TRACE
#include <stdio.h>
#include <time.h>
static double fz_now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}
#define FZ_STEP(st_, t_, fr_, res_)                                                                              \
    do {                                                                                                           \
        double t0_ = fz_now_ms();                                                                                  \
        (st_) = sk_tracker_step((t_), (fr_), (res_));                                                              \
        fprintf(stderr, "step n=%u t_us=%lld status=%d flags=0x%x labeled=%u %.3f ms\n", (unsigned)(fr_)->n_obs, \
                (long long)(fr_)->t_us, (int)(st_), (unsigned)(res_)->flags, (unsigned)(res_)->n_labeled,        \
                fz_now_ms() - t0_);                                                                                \
    } while (0)
#else
#define FZ_STEP(st_, t_, fr_, res_) ((st_) = sk_tracker_step((t_), (fr_), (res_)))
#endif

#define FZ_MAX_FRAMES 100U
/* the standing start searches on every frame until it succeeds: one search
 * takes ~0.2 s at -O2 and ~1 s under ASan+UBSan, so its inputs are short */
#define FZ_MAX_FRAMES_SEARCH 8U
#define FZ_BIG_N (SK_MAX_OBS + 1U + 4U * 97U)
#define FZ_REST_MAX (4U * SK_MAX_SEGMENTS)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static sk_tracker_t tr;
static sk_result_t res;
static float xyz[3U * FZ_BIG_N];
static float prev[3U * FZ_BIG_N];
static uint32_t n_prev;
static float rest_cloud[2][3U * FZ_REST_MAX];
static uint32_t n_rest[2];
static int rest_ready;

typedef struct {
    const uint8_t *p;
    size_t n;
    size_t at;
} rd_t;

static int rd_u8(rd_t *r, uint8_t *v)
{
    if (r->at >= r->n) {
        return 0;
    }
    *v = r->p[r->at++];
    return 1;
}

static int rd_i16(rd_t *r, int16_t *v)
{
    if (r->at + 2U > r->n) {
        return 0;
    }
    *v = (int16_t)(uint16_t)((uint16_t)r->p[r->at] | (uint16_t)((uint16_t)r->p[r->at + 1U] << 8));
    r->at += 2U;
    return 1;
}

static void violation(void)
{
    abort();
}

/* Points on the skin of the rest pose: on each segment, two points on its
 * bone at 1/3 and 2/3, pushed out by the radius sideways and upwards. */
static void make_rest_cloud(int which, const sk_model_t *m)
{
    sk_pose_t pose;
    sk_frames_t f;
    uint32_t s, n = 0;
    sk_pose_rest(m, &pose);
    (void)sk_fk(m, &pose, &f);
    for (s = 0; s < m->n_segments && n + 2U <= FZ_REST_MAX; s++) {
        const sk_vec3_t e = m->seg[s].end_m;
        const float r = m->seg[s].radius_m;
        int k;
        for (k = 1; k <= 2; k++) {
            sk_vec3_t loc, w;
            float fr = (float)k / 3.0f;
            loc.x = e.x * fr;
            loc.y = e.y * fr + ((k == 1) ? r : -r);
            loc.z = e.z * fr + ((fabsf(e.z) > fabsf(e.x)) ? 0.0f : r);
            w = sk_frames_point(&f, s, loc);
            rest_cloud[which][3U * n + 0U] = w.x;
            rest_cloud[which][3U * n + 1U] = w.y;
            rest_cloud[which][3U * n + 2U] = w.z;
            n++;
        }
    }
    n_rest[which] = n;
}

static float special(uint8_t k)
{
    static const float v[8] = {0.0f, 0.0f, 0.0f, 1e30f, -FLT_MAX, 1e-42f, 3e38f, -0.0f};
    switch (k & 7U) {
    case 0: return NAN;
    case 1: return INFINITY;
    case 2: return -INFINITY;
    default: return v[k & 7U];
    }
}

/* One point: mode byte + 3 int16 mm. 0 when the data ran out. */
static int rd_point(rd_t *r, float *out)
{
    uint8_t mode;
    int16_t c[3];
    int k;
    if (!rd_u8(r, &mode) || !rd_i16(r, &c[0]) || !rd_i16(r, &c[1]) || !rd_i16(r, &c[2])) {
        return 0;
    }
    for (k = 0; k < 3; k++) {
        out[k] = (float)c[k] * 0.001f;
    }
    if (mode >= 0xF0U) {
        out[(mode - 0xF0U) % 3U] = special((uint8_t)(mode - 0xF0U));
    }
    return 1;
}

static int status_ok(sk_status_t st)
{
    return st == SK_OK || st == SK_E_NOT_INITIALIZED || st == SK_E_LOST || st == SK_E_CAPACITY ||
           st == SK_E_TIME;
}

static void check(sk_status_t st, const sk_frame_t *fr, const sk_model_t *m)
{
    uint32_t i;
    if (!status_ok(st) || res.status != st) {
        violation();
    }
    if (res.n_obs > SK_MAX_OBS || res.n_markers > SK_MAX_MARKERS) {
        violation();
    }
    if (res.n_labeled + res.n_ghosts > res.n_obs) {
        violation();
    }
    for (i = 0; i < res.n_obs; i++) {
        int l = res.label[i];
        if (l >= 0) {
            if ((uint32_t)l >= res.n_markers) {
                violation();
            }
            if (i < fr->n_obs && fr->n_obs <= SK_MAX_OBS &&
                !(isfinite(fr->xyz[3U * i]) && isfinite(fr->xyz[3U * i + 1U]) && isfinite(fr->xyz[3U * i + 2U]))) {
                violation(); /* a non-finite point labeled as a marker */
            }
        } else if (l != SK_LABEL_GHOST && l != SK_LABEL_INVALID && l != SK_LABEL_DUPLICATE && l != SK_LABEL_NONE) {
            violation();
        }
    }
    if (res.pose_valid) {
        if (res.n_joints != m->n_joints || res.n_joints > SK_MAX_JOINTS) {
            violation();
        }
        for (i = 0; i < res.n_joints; i++) {
            if (!(isfinite(res.joints_m[i].x) && isfinite(res.joints_m[i].y) && isfinite(res.joints_m[i].z))) {
                violation();
            }
        }
        if (!(isfinite(res.pose.root_m.x) && isfinite(res.pose.root_m.y) && isfinite(res.pose.root_m.z))) {
            violation();
        }
        for (i = 0; i < m->n_segments; i++) {
            const sk_quat_t q = res.pose.q[i];
            if (!(isfinite(q.w) && isfinite(q.x) && isfinite(q.y) && isfinite(q.z))) {
                violation();
            }
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    rd_t r;
    uint8_t cfg = 0, hb = 64, a, b, c;
    const sk_model_t *m;
    sk_params_t prm;
    sk_frame_t fr;
    int which, start;
    int64_t t = 0, period;
    uint32_t frames = 0, i, max_frames;
    sk_status_t st;

    if (!rest_ready) {
        make_rest_cloud(0, sk_model_sheep());
        make_rest_cloud(1, sk_model_human());
        rest_ready = 1;
    }
    r.p = data;
    r.n = size;
    r.at = 0;
    (void)rd_u8(&r, &cfg);
    (void)rd_u8(&r, &hb);
    which = (int)(cfg & 1U);
    m = which ? sk_model_human() : sk_model_sheep();
    start = (int)((cfg >> 1) & 3U);
    period = 1000 * (int64_t)(1U + (cfg >> 4));
    sk_params_default(&prm);
    if (start == 1 && which == 0) {
        prm.init_method = SK_INIT_KMEANS;
    } else if (start == 2) {
        prm.init_method = SK_INIT_TPOSE;
    } else {
        prm.init_method = SK_INIT_EXTERNAL;
        if (start == 1) {
            start = 0;
        }
    }
    prm.update = (cfg & 8U) == 0U;
    if (sk_tracker_init(&tr, &prm, m) != SK_OK) {
        violation();
    }
    if (prm.init_method == SK_INIT_EXTERNAL) {
        sk_pose_t pose;
        float h = m->height_m * (0.5f + (float)hb / 128.0f);
        sk_pose_rest(m, &pose);
        if (start == 3) {
            /* a pose from the input: root, a few quaternion components and
             * any height from -0.24 to 7.4 times the model's */
            float pt[3];
            h = m->height_m * ((float)hb - 8.0f) * 0.03f;
            if (rd_point(&r, pt)) {
                pose.root_m.x = pt[0];
                pose.root_m.y = pt[1];
                pose.root_m.z = pt[2];
            }
            if (rd_point(&r, pt)) {
                pose.q[0].x = pt[0];
                pose.q[0].y = pt[1];
                pose.q[0].z = pt[2];
            }
        }
        st = sk_tracker_set_pose(&tr, &pose, h);
        if (st != SK_OK && st != SK_E_ARG && st != SK_E_NONFINITE) {
            violation();
        }
        if (start != 3 && st != SK_OK) {
            violation(); /* the rest pose at a sane height must be accepted */
        }
    }
    n_prev = 0;
    max_frames = (prm.init_method == SK_INIT_EXTERNAL) ? FZ_MAX_FRAMES : FZ_MAX_FRAMES_SEARCH;
    while (frames < max_frames && rd_u8(&r, &a)) {
        uint32_t n;
        if (a == 255U) {
            sk_tracker_reset(&tr);
            continue;
        }
        if (!rd_u8(&r, &b) || !rd_u8(&r, &c)) {
            break;
        }
        n = (a < 250U) ? (uint32_t)a % (SK_MAX_OBS + 1U) : SK_MAX_OBS + 1U + (uint32_t)(a - 250U) * 97U;
        switch (b & 7U) {
        case 4: break;
        case 5:
            if (t > INT64_MIN + 100000) {
                t -= 1000 * (int64_t)(b >> 3);
            }
            break;
        case 6:
            if (t < INT64_MAX - 100000000) {
                t += 1000000 * (int64_t)(b >> 3);
            }
            break;
        case 7: {
            static const int64_t ex[4] = {INT64_MAX, INT64_MIN, 0, -1};
            t = ex[(b >> 3) & 3U];
            break;
        }
        default:
            if (t < INT64_MAX - period) {
                t += period;
            }
            break;
        }
        switch (c & 3U) {
        case 0:
            for (i = 0; i < n; i++) {
                if (!rd_point(&r, &xyz[3U * i])) {
                    break;
                }
            }
            n = i;
            break;
        case 1:
            if (!rd_point(&r, xyz)) {
                n = 0;
            }
            for (i = 1; i < n; i++) {
                memcpy(&xyz[3U * i], xyz, 3U * sizeof(float));
            }
            break;
        default: {
            float d[3] = {0.0f, 0.0f, 0.0f};
            const float *src = ((c & 3U) == 2U) ? rest_cloud[which] : prev;
            uint32_t ns = ((c & 3U) == 2U) ? n_rest[which] : n_prev;
            (void)rd_point(&r, d);
            if (n > ns) {
                n = ns;
            }
            for (i = 0; i < n; i++) {
                /* rotate the order by c >> 2 so the cloud arrives shuffled */
                uint32_t k = (i + (uint32_t)(c >> 2)) % (ns > 0U ? ns : 1U);
                xyz[3U * i + 0U] = src[3U * k + 0U] + d[0] * 0.01f;
                xyz[3U * i + 1U] = src[3U * k + 1U] + d[1] * 0.01f;
                xyz[3U * i + 2U] = src[3U * k + 2U] + d[2] * 0.01f;
            }
            break;
        }
        }
        fr.t_us = t;
        fr.n_obs = n;
        fr.xyz = xyz;
        FZ_STEP(st, &tr, &fr, &res);
        check(st, &fr, m);
        if (n <= FZ_BIG_N) {
            memcpy(prev, xyz, 3U * n * sizeof(float));
            n_prev = n;
        }
        frames++;
    }
    /* the tracker stays usable: a clean frame afterwards */
    fr.t_us = (t < INT64_MAX - 1000000) ? t + 1000000 : t;
    fr.n_obs = n_rest[which];
    fr.xyz = rest_cloud[which];
    FZ_STEP(st, &tr, &fr, &res);
    check(st, &fr, m);
    return 0;
}
