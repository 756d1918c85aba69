/*
 * test_tracker.c - the online tracker end to end (sk_tracker.c with the
 * labeling, solver and update it drives), on synthetic frames built here:
 * markers at known offsets on the segments of a built-in model, moved by a
 * smooth motion (slow root translation and yaw, sinusoidal knees, elbows,
 * neck), shuffled every frame. The first pose is given with
 * sk_tracker_set_pose (SK_INIT_EXTERNAL) so the labeling is scored against
 * a known mapping: the label each true marker gets on the first frame.
 *
 * Asserted: argument and parameter validation, the size bound, 100 %
 * correct labels on clean data, joints near the truth, every kind of bad
 * frame reported as documented and followed by correctly labeled frames,
 * lost track, ghosts, occlusion and reappearance, new markers, and
 * bit-identical results for identical input.
 *
 * Tolerances: joints on clean data, mean <= 1 mm and max <= 2 mm over all
 * frames. The markers are exact and the offsets come from the true pose, so
 * the only error is the solver's weak prior pulling toward the previous
 * frame (up to ~5 mm of motion per frame at the hands) and float rounding;
 * measured ~0.05 mm, so 1-2 mm catches any real lag or drift (a tenth of
 * the smallest marker spacing) without depending on solver details.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "skeltrack/sk_posedb.h"
#include "skeltrack/sk_tracker.h"

#define MAXMK 64
#define DT_US 10000 /* 100 Hz */

static sk_tracker_t T;
static sk_tracker_t SNAP;
static sk_result_t R;
static sk_result_t R2;

/* ---- synthetic scene -------------------------------------------------- */

typedef struct {
    const sk_model_t *m;
    uint32_t n;
    uint32_t seg[MAXMK];
    sk_vec3_t local[MAXMK];
} scene_t;

static uint32_t rng = 12345U;
static float urand(void) /* [0, 1) */
{
    rng = rng * 1664525U + 1013904223U;
    return (float)(rng >> 8) / 16777216.0f;
}

static void perp_basis(sk_vec3_t e, sk_vec3_t *u, sk_vec3_t *v)
{
    sk_vec3_t a = (fabsf(e.x) < 0.9f) ? sk_vec3(1.0f, 0.0f, 0.0f) : sk_vec3(0.0f, 1.0f, 0.0f);
    sk_vec3_normalize(sk_vec3_cross(e, a), u);
    *v = sk_vec3_cross(e, *u);
}

/* a point on segment s: fraction tt along the bone, one radius off it at angle a */
static sk_vec3_t skin_local(const sk_model_t *m, uint32_t s, float tt, float a)
{
    sk_vec3_t e, u, v, dir;
    sk_vec3_normalize(m->seg[s].end_m, &e);
    perp_basis(e, &u, &v);
    dir = sk_vec3_add(sk_vec3_scale(u, cosf(a)), sk_vec3_scale(v, sinf(a)));
    return sk_vec3_add(sk_vec3_scale(m->seg[s].end_m, tt), sk_vec3_scale(dir, m->seg[s].radius_m));
}

/* per_seg markers on every segment, spread along and around the bone */
static void scene_make(scene_t *sc, const sk_model_t *m, uint32_t per_seg)
{
    uint32_t s, k;
    sc->m = m;
    sc->n = 0;
    for (s = 0; s < m->n_segments; s++) {
        for (k = 0; k < per_seg && sc->n < MAXMK; k++) {
            float tt = 0.3f + 0.4f * (float)k / (float)(per_seg > 1 ? per_seg - 1 : 1);
            float a = 0.7f * (float)s + 6.2831853f * (float)k / (float)per_seg;
            sc->seg[sc->n] = s;
            sc->local[sc->n] = skin_local(m, s, tt, a);
            sc->n++;
        }
    }
}

static void set_rv(sk_pose_t *p, const sk_model_t *m, const char *name, sk_vec3_t rv)
{
    int32_t s = sk_model_find_segment(m, name);
    assert_true(s >= 0);
    p->q[s] = sk_quat_from_rotvec(rv);
}

/* the motion: 0.2 m/s root translation, slow yaw, 0.5 Hz knees/elbows/neck */
static void pose_at(const sk_model_t *m, uint32_t i, sk_pose_t *p)
{
    float t = (float)i * 0.01f;
    float w = sinf(6.2831853f * 0.5f * t);
    sk_pose_rest(m, p);
    p->root_m = sk_vec3_add(p->root_m, sk_vec3(0.2f * t, 0.05f * sinf(t), 0.0f));
    p->q[0] = sk_quat_from_axis_angle(sk_vec3(0.0f, 0.0f, 1.0f), 0.3f * sinf(0.4f * t));
    if (m->body == (uint32_t)SK_BODY_BIPED) {
        set_rv(p, m, "l_shank", sk_vec3(0.0f, 0.4f + 0.3f * w, 0.0f));
        set_rv(p, m, "r_shank", sk_vec3(0.0f, 0.4f - 0.3f * w, 0.0f));
        set_rv(p, m, "l_forearm", sk_vec3(0.0f, -0.6f - 0.3f * w, 0.0f));
        set_rv(p, m, "r_forearm", sk_vec3(0.0f, -0.6f + 0.3f * w, 0.0f));
        set_rv(p, m, "neck", sk_vec3(0.0f, 0.2f * w, 0.0f));
    } else {
        set_rv(p, m, "lf_lower", sk_vec3(0.0f, 0.3f * w, 0.0f));
        set_rv(p, m, "rh_lower", sk_vec3(0.0f, 0.2f + 0.2f * w, 0.0f));
        set_rv(p, m, "neck", sk_vec3(0.0f, 0.3f * w, 0.0f));
    }
}

/* frame i: visible markers (hidden: bit mask) at pose_at(i), shuffled;
 * who[j] is the true marker of observation j */
typedef struct {
    float xyz[3 * (SK_MAX_OBS + 8)];
    int32_t who[SK_MAX_OBS + 8];
    uint32_t n;
    sk_frame_t fr;
} frame_buf_t;

static frame_buf_t FB;

static void frame_of_pose(const scene_t *sc, const sk_pose_t *pp, uint32_t i, uint64_t hidden, frame_buf_t *b)
{
    sk_frames_t f;
    uint32_t k, j;
    assert_int_equal(sk_fk(sc->m, pp, &f), SK_OK);
    b->n = 0;
    for (k = 0; k < sc->n; k++) {
        if ((hidden >> k) & 1U) continue;
        {
            sk_vec3_t z = sk_frames_point(&f, sc->seg[k], sc->local[k]);
            b->xyz[3 * b->n] = z.x;
            b->xyz[3 * b->n + 1] = z.y;
            b->xyz[3 * b->n + 2] = z.z;
            b->who[b->n] = (int32_t)k;
            b->n++;
        }
    }
    /* Fisher-Yates shuffle */
    for (j = b->n; j > 1; j--) {
        uint32_t r = (uint32_t)(urand() * (float)j);
        float tx[3];
        int32_t tw;
        if (r >= j) r = j - 1;
        memcpy(tx, &b->xyz[3 * (j - 1)], sizeof tx);
        memcpy(&b->xyz[3 * (j - 1)], &b->xyz[3 * r], sizeof tx);
        memcpy(&b->xyz[3 * r], tx, sizeof tx);
        tw = b->who[j - 1];
        b->who[j - 1] = b->who[r];
        b->who[r] = tw;
    }
    b->fr.t_us = (int64_t)i * DT_US;
    b->fr.n_obs = b->n;
    b->fr.xyz = b->xyz;
}

static void frame_at(const scene_t *sc, uint32_t i, uint64_t hidden, frame_buf_t *b)
{
    sk_pose_t p;
    pose_at(sc->m, i, &p);
    frame_of_pose(sc, &p, i, hidden, b);
}

/* append one extra point (who = -1: not a marker) */
static void frame_add(frame_buf_t *b, sk_vec3_t z, int32_t who)
{
    b->xyz[3 * b->n] = z.x;
    b->xyz[3 * b->n + 1] = z.y;
    b->xyz[3 * b->n + 2] = z.z;
    b->who[b->n] = who;
    b->n++;
    b->fr.n_obs = b->n;
}

/* tracker id of each true marker, from the first frame */
static int16_t id_of[MAXMK];

static void default_params(sk_params_t *p)
{
    sk_params_default(p);
    p->init_method = SK_INIT_EXTERNAL;
}

/* init T, give it the true pose of frame 0 and step frame 0 */
static void start(const scene_t *sc, const sk_params_t *pp)
{
    sk_pose_t p0;
    uint32_t j, k;
    assert_int_equal(sk_tracker_init(&T, pp, sc->m), SK_OK);
    pose_at(sc->m, 0, &p0);
    assert_int_equal(sk_tracker_set_pose(&T, &p0, sc->m->height_m), SK_OK);
    frame_at(sc, 0, 0, &FB);
    assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
    assert_true((R.flags & SK_RF_INIT) != 0U);
    assert_true(R.pose_valid);
    assert_int_equal(R.n_markers, sc->n);
    for (k = 0; k < MAXMK; k++) id_of[k] = -100;
    for (j = 0; j < FB.n; j++) {
        int16_t l = R.label[j];
        assert_true(l >= 0 && l < (int16_t)sc->n);
        /* the first pose is the truth: every marker on its own segment */
        assert_int_equal(R.marker_segment[l], sc->seg[FB.who[j]]);
        id_of[FB.who[j]] = l;
    }
    for (k = 0; k < sc->n; k++) {
        uint32_t k2;
        for (k2 = k + 1; k2 < sc->n; k2++) assert_true(id_of[k] != id_of[k2]);
    }
}

/* number of observations of b whose label in r is right (markers: their id;
 * who == -1: GHOST; who == -2: INVALID; who == -3: DUPLICATE) */
static uint32_t n_right(const frame_buf_t *b, const sk_result_t *r)
{
    uint32_t j, ok = 0;
    for (j = 0; j < b->n; j++) {
        int32_t w = b->who[j];
        int16_t want = (w >= 0) ? id_of[w] : (int16_t)w;
        if (r->label[j] == want) ok++;
    }
    return ok;
}

static void assert_all_right(const frame_buf_t *b, const sk_result_t *r, uint32_t frame)
{
    uint32_t ok = n_right(b, r);
    if (ok != b->n) {
        uint32_t j;
        print_error("frame %u: %u of %u labels right (status %s)\n", frame, ok, b->n, sk_status_str(r->status));
        for (j = 0; j < b->n; j++) {
            int32_t w = b->who[j];
            int16_t want = (w >= 0) ? id_of[w] : (int16_t)w;
            if (r->label[j] != want) print_error("  obs %u: who %d want %d got %d\n", j, w, want, r->label[j]);
        }
    }
    assert_int_equal(ok, b->n);
}

static void joint_err(const sk_model_t *m, uint32_t i, const sk_result_t *r, float *mean, float *mx)
{
    sk_pose_t p;
    sk_frames_t f;
    sk_vec3_t jt[SK_MAX_JOINTS];
    uint32_t k;
    float s = 0.0f;
    *mx = 0.0f;
    pose_at(m, i, &p);
    sk_fk(m, &p, &f);
    sk_fk_joints(m, &f, jt);
    assert_int_equal(r->n_joints, m->n_joints);
    for (k = 0; k < m->n_joints; k++) {
        float d = sk_vec3_dist(jt[k], r->joints_m[k]);
        s += d;
        if (d > *mx) *mx = d;
    }
    *mean = s / (float)m->n_joints;
}

/* step a clean frame i and assert all labels right, pose published */
static void step_clean(const scene_t *sc, uint32_t i)
{
    frame_at(sc, i, 0, &FB);
    assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
    assert_all_right(&FB, &R, i);
    assert_true(R.pose_valid);
}

/* ---- tests ------------------------------------------------------------ */

static void test_init_validation(void **state)
{
    sk_params_t p;
    sk_result_t *r = &R;
    sk_frame_t fr;
    sk_pose_t pose;
    sk_model_t bad;
    (void)state;
    /* the whole state of a tracker fits a small board's RAM budget */
    assert_true(sizeof(sk_tracker_t) <= 256U * 1024U);
    sk_params_default(&p);
    assert_int_equal(sk_tracker_init(NULL, &p, sk_model_human()), SK_E_ARG);
    assert_int_equal(sk_tracker_init(&T, &p, NULL), SK_E_ARG);
    assert_int_equal(sk_tracker_init(&T, NULL, sk_model_human()), SK_OK);
    assert_int_equal(T.params.init_method, SK_INIT_TPOSE); /* NULL params: the defaults */
    assert_int_equal(sk_tracker_init(&T, &p, sk_model_sheep()), SK_OK);
    sk_params_default(NULL); /* no crash */
    /* each parameter out of range on its own is SK_E_ARG */
    {
        int k;
        for (k = 0; k < 21; k++) {
            sk_params_t q = p;
            switch (k) {
            case 0: q.init_method = (sk_init_method_t)7; break;
            case 1: q.gate_pred_m = 0.0f; break;
            case 2: q.gate_pred_m = NAN; break;
            case 3: q.gate_skel_m = -1.0f; break;
            case 4: q.outlier_m = NAN; break;
            case 5: q.dup_m = -0.001f; break;
            case 6: q.lik_init_min = 1.5f; break;
            case 7: q.lost_frames = 0U; break;
            case 8: q.kf_fast_r = 0.0f; break;
            case 9: q.kf_slow_q = NAN; break;
            case 10: q.kf_tie_r = -1.0f; break;
            case 11: q.seg_switch_ratio = 1.0f; break;
            case 12: q.seg_tau_s = 0.0f; break;
            case 13: q.height_m = 20.0f; break;
            case 14: q.solve.max_iter = 0U; break;
            case 15: q.gate_speed_k = -0.5f; break;
            case 16: q.gate_skel_wide_m = 0.5f * q.gate_skel_m; break; /* narrower than the narrow gate */
            case 17: q.vel_alpha = 0.0f; break;                       /* no velocity smoothing at all */
            case 18: q.gate_miss_k = 0.5f; break;                     /* a miss cheaper than a match */
            case 19: q.gate_miss_k = NAN; break;
            default: q.solve.max_iter = SK_SOLVE_MAX_ITER + 1U; break;
            }
            if (sk_tracker_init(&T, &q, sk_model_human()) != SK_E_ARG) {
                print_error("bad parameter case %d accepted\n", k);
                fail();
            }
        }
    }
    /* a broken model gives its validation status */
    bad = *sk_model_human();
    bad.n_segments = 0U;
    assert_int_equal(sk_tracker_init(&T, &p, &bad), sk_model_validate(&bad));
    assert_true(sk_model_validate(&bad) != SK_OK);
    /* step and set_pose arguments */
    assert_int_equal(sk_tracker_init(&T, &p, sk_model_human()), SK_OK);
    fr.t_us = 0;
    fr.n_obs = 0;
    fr.xyz = NULL;
    assert_int_equal(sk_tracker_step(NULL, &fr, r), SK_E_ARG);
    assert_int_equal(sk_tracker_step(&T, NULL, r), SK_E_ARG);
    assert_int_equal(sk_tracker_step(&T, &fr, NULL), SK_E_ARG);
    fr.n_obs = 3;
    assert_int_equal(sk_tracker_step(&T, &fr, r), SK_E_ARG);
    assert_int_equal(r->status, SK_E_ARG);
    sk_pose_rest(sk_model_human(), &pose);
    assert_int_equal(sk_tracker_set_pose(NULL, &pose, 1.75f), SK_E_ARG);
    assert_int_equal(sk_tracker_set_pose(&T, NULL, 1.75f), SK_E_ARG);
    assert_int_equal(sk_tracker_set_pose(&T, &pose, 0.0f), SK_E_ARG);
    assert_int_equal(sk_tracker_set_pose(&T, &pose, NAN), SK_E_ARG);
    assert_int_equal(sk_tracker_set_pose(&T, &pose, 11.0f), SK_E_ARG);
    pose.q[3].y = NAN;
    assert_int_equal(sk_tracker_set_pose(&T, &pose, 1.75f), SK_E_NONFINITE);
    sk_pose_rest(sk_model_human(), &pose);
    pose.root_m.z = INFINITY;
    assert_int_equal(sk_tracker_set_pose(&T, &pose, 1.75f), SK_E_NONFINITE);
    sk_tracker_reset(NULL); /* no crash */
    /* an empty first frame with SK_INIT_EXTERNAL and no pose: not initialized */
    p.init_method = SK_INIT_EXTERNAL;
    assert_int_equal(sk_tracker_init(&T, &p, sk_model_human()), SK_OK);
    fr.n_obs = 0;
    assert_int_equal(sk_tracker_step(&T, &fr, r), SK_E_NOT_INITIALIZED);
    assert_false(r->pose_valid);
    assert_true((r->flags & SK_RF_EMPTY) != 0U);
}

static void run_clean(const sk_model_t *m, uint32_t per_seg)
{
    scene_t sc;
    sk_params_t p;
    uint32_t i;
    float worst_mean = 0.0f, worst_max = 0.0f;
    scene_make(&sc, m, per_seg);
    default_params(&p);
    start(&sc, &p);
    for (i = 1; i < 300; i++) {
        float mean, mx;
        step_clean(&sc, i);
        assert_true((R.flags & SK_RF_TRACKING) != 0U);
        assert_true((R.flags & SK_RF_BAD_FRAME) == 0U);
        assert_int_equal(R.n_labeled, sc.n);
        assert_int_equal(R.n_ghosts, 0);
        assert_int_equal(R.n_markers, sc.n);
        assert_true(isfinite(R.cost) && R.cost >= 0.0f);
        joint_err(m, i, &R, &mean, &mx);
        if (mean > worst_mean) worst_mean = mean;
        if (mx > worst_max) worst_max = mx;
    }
    print_message("%s: worst mean joint error %.2f mm, worst max %.2f mm, lambda50 %.3g\n", m->name,
                  (double)(1e3f * worst_mean), (double)(1e3f * worst_max), (double)R.lambda50);
    assert_true(worst_mean <= 0.001f);
    assert_true(worst_max <= 0.002f);
    assert_int_equal(T.count.frames, 300);
    assert_int_equal(T.count.frames_tracked, 300);
    assert_int_equal(T.count.bad_frames, 0);
    assert_int_equal(T.count.new_markers, 0);
    assert_int_equal(T.count.segment_changes, 0);
    assert_true(R.lambda50 >= 0.0f && R.lambda50 < 1e-3f);
}

static void test_clean_human(void **state)
{
    (void)state;
    run_clean(sk_model_human(), 3);
}

static void test_clean_sheep(void **state)
{
    (void)state;
    run_clean(sk_model_sheep(), 3);
}

/* snapshot T; after a rejected frame T must equal it except for the counters */
static void assert_state_unchanged(void)
{
    SNAP.count = T.count;
    assert_memory_equal(&SNAP, &T, sizeof T);
}

static void test_bad_frames(void **state)
{
    scene_t sc;
    sk_params_t p;
    uint32_t i = 1, j;
    static float big[3 * (SK_MAX_OBS + 1)];
    (void)state;
    scene_make(&sc, sk_model_human(), 3);
    default_params(&p);
    start(&sc, &p);
    for (; i < 20; i++) step_clean(&sc, i);

    /* NaN and Inf coordinates: those points INVALID, the rest labeled */
    frame_at(&sc, i, 0, &FB);
    FB.xyz[0] = NAN;
    FB.who[0] = -2;
    FB.xyz[3 * 5 + 1] = INFINITY;
    FB.who[5] = -2;
    FB.xyz[3 * 9 + 2] = -INFINITY;
    FB.who[9] = -2;
    assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
    assert_all_right(&FB, &R, i);
    assert_int_equal(T.count.nonfinite_obs, 3);
    i++;
    step_clean(&sc, i++);
    step_clean(&sc, i++); /* the NaN'd markers come back under their ids (stage 2) */

    /* huge coordinates (1e30, and 1e5 m: beyond any capture volume) */
    frame_at(&sc, i, 0, &FB);
    FB.xyz[3 * 2] = 1e30f;
    FB.who[2] = -2;
    FB.xyz[3 * 7 + 2] = -1e5f;
    FB.who[7] = -2;
    assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
    assert_all_right(&FB, &R, i);
    assert_true(R.pose_valid);
    i++;
    step_clean(&sc, i++);
    step_clean(&sc, i++);

    /* more than SK_MAX_OBS points: SK_E_CAPACITY, nothing but counters changes */
    for (j = 0; j < 3 * (SK_MAX_OBS + 1); j++) big[j] = 0.001f * (float)j;
    {
        sk_frame_t fr;
        fr.t_us = (int64_t)i * DT_US;
        fr.n_obs = SK_MAX_OBS + 1U;
        fr.xyz = big;
        memcpy(&SNAP, &T, sizeof T);
        assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_E_CAPACITY);
        assert_int_equal(R.status, SK_E_CAPACITY);
        assert_true((R.flags & SK_RF_BAD_FRAME) != 0U);
        assert_false(R.pose_valid);
        assert_int_equal(T.count.capacity_frames, 1);
        assert_state_unchanged();
    }
    step_clean(&sc, i++); /* same time as the rejected frame: accepted */
    step_clean(&sc, i++);

    /* time repeats, then goes backwards: SK_E_TIME, skipped, counted */
    frame_at(&sc, i - 1, 0, &FB);
    memcpy(&SNAP, &T, sizeof T);
    assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_E_TIME);
    assert_int_equal(T.count.time_frames, 1);
    assert_state_unchanged();
    frame_at(&sc, i - 5, 0, &FB);
    assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_E_TIME);
    assert_true((R.flags & SK_RF_BAD_FRAME) != 0U);
    assert_false(R.pose_valid);
    for (j = 0; j < FB.n; j++) assert_int_equal(R.label[j], SK_LABEL_NONE);
    assert_int_equal(T.count.time_frames, 2);
    assert_state_unchanged();
    step_clean(&sc, i++);
    step_clean(&sc, i++);

    /* an empty frame: SK_RF_EMPTY, no pose, then labeled again */
    {
        sk_frame_t fr;
        fr.t_us = (int64_t)i * DT_US;
        fr.n_obs = 0;
        fr.xyz = NULL;
        assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_OK);
        assert_true((R.flags & SK_RF_EMPTY) != 0U);
        assert_true((R.flags & SK_RF_BAD_FRAME) != 0U);
        assert_false(R.pose_valid);
        assert_int_equal(T.count.empty_frames, 1);
        i++;
    }
    step_clean(&sc, i++);
    step_clean(&sc, i++);

    /* duplicates: exact copies and copies 0.2 mm off (dup_m is 0.5 mm) */
    frame_at(&sc, i, 0, &FB);
    {
        uint32_t n0 = FB.n;
        frame_add(&FB, sk_vec3(FB.xyz[0], FB.xyz[1], FB.xyz[2]), -3);
        frame_add(&FB, sk_vec3(FB.xyz[3 * 4] + 0.0002f, FB.xyz[3 * 4 + 1], FB.xyz[3 * 4 + 2]), -3);
        frame_add(&FB, sk_vec3(FB.xyz[3 * 4], FB.xyz[3 * 4 + 1] - 0.0001f, FB.xyz[3 * 4 + 2]), -3);
        assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
        assert_all_right(&FB, &R, i);
        assert_int_equal(R.label[n0], SK_LABEL_DUPLICATE);
        assert_int_equal(T.count.duplicate_obs, 3);
        i++;
    }
    step_clean(&sc, i++);

    /* all points identical (at the pelvis joint, inside the body) */
    frame_at(&sc, i, 0, &FB);
    {
        sk_vec3_t c = sk_vec3(FB.xyz[0], FB.xyz[1], FB.xyz[2]);
        uint32_t n = FB.n;
        sk_result_t *r = &R;
        sk_pose_t pp;
        pose_at(sc.m, i, &pp);
        c = pp.root_m;
        for (j = 0; j < n; j++) {
            FB.xyz[3 * j] = c.x;
            FB.xyz[3 * j + 1] = c.y;
            FB.xyz[3 * j + 2] = c.z;
        }
        assert_int_equal(sk_tracker_step(&T, &FB.fr, r), SK_OK);
        assert_true(r->label[0] == SK_LABEL_GHOST);
        for (j = 1; j < n; j++) assert_int_equal(r->label[j], SK_LABEL_DUPLICATE);
        assert_true((r->flags & SK_RF_BAD_FRAME) != 0U);
        assert_false(r->pose_valid);
        i++;
    }
    step_clean(&sc, i++);
    step_clean(&sc, i++);
    /* and the tracker is still tracking normally: 50 more clean frames */
    {
        uint32_t end = i + 50;
        for (; i < end; i++) step_clean(&sc, i);
    }
    assert_int_equal(T.count.lost_events, 0);
}

static void test_lost_track(void **state)
{
    scene_t sc;
    sk_params_t p;
    uint32_t i, k, n_lost = 0;
    (void)state;
    scene_make(&sc, sk_model_human(), 3);
    default_params(&p);
    start(&sc, &p);
    for (i = 1; i < 20; i++) step_clean(&sc, i);
    /* all points gone for lost_frames + 5 frames */
    for (k = 0; k < p.lost_frames + 5U; k++, i++) {
        sk_frame_t fr;
        sk_status_t st;
        fr.t_us = (int64_t)i * DT_US;
        fr.n_obs = 0;
        fr.xyz = NULL;
        st = sk_tracker_step(&T, &fr, &R);
        if (k + 1U < p.lost_frames) {
            assert_int_equal(st, SK_OK); /* bad, but not yet lost */
            assert_true((R.flags & SK_RF_BAD_FRAME) != 0U);
        } else if (k + 1U == p.lost_frames) {
            assert_int_equal(st, SK_E_LOST);
            assert_true((R.flags & SK_RF_LOST) != 0U);
            assert_false(R.pose_valid);
            n_lost++;
        } else {
            assert_int_equal(st, SK_E_NOT_INITIALIZED);
        }
    }
    assert_int_equal(n_lost, 1);
    assert_int_equal(T.count.lost_events, 1);
    /* the points are back, but SK_INIT_EXTERNAL has no new pose: stays uninitialized */
    for (k = 0; k < 20; k++, i++) {
        uint32_t j;
        frame_at(&sc, i, 0, &FB);
        assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_E_NOT_INITIALIZED);
        assert_false(R.pose_valid);
        assert_true((R.flags & SK_RF_LOST) == 0U);
        for (j = 0; j < FB.n; j++) assert_int_equal(R.label[j], SK_LABEL_NONE);
    }
    /* a new pose restarts it */
    {
        sk_pose_t pp;
        pose_at(sc.m, i, &pp);
        assert_int_equal(sk_tracker_set_pose(&T, &pp, sc.m->height_m), SK_OK);
        frame_at(&sc, i, 0, &FB);
        assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
        assert_true((R.flags & SK_RF_INIT) != 0U);
        assert_int_equal(R.n_labeled, FB.n);
    }
}

static void test_ghosts(void **state)
{
    scene_t sc;
    sk_params_t p;
    uint32_t i, g;
    (void)state;
    scene_make(&sc, sk_model_human(), 3);
    default_params(&p);
    start(&sc, &p);
    for (i = 1; i < 200; i++) {
        sk_pose_t pp;
        frame_at(&sc, i, 0, &FB);
        pose_at(sc.m, i, &pp);
        /* 6 random points 0.6-2 m from the subject's root, some persistent */
        for (g = 0; g < 6; g++) {
            float ang = 6.2831853f * urand();
            float rr = 0.6f + 1.4f * urand();
            sk_vec3_t z = sk_vec3(pp.root_m.x + rr * cosf(ang), pp.root_m.y + rr * sinf(ang), 2.2f * urand());
            if (g == 0) z = sk_vec3(3.0f, 3.0f, 0.5f); /* a static reflection */
            frame_add(&FB, z, -1);
        }
        assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
        assert_all_right(&FB, &R, i);
        assert_int_equal(R.n_ghosts, 6);
        assert_int_equal(R.n_markers, sc.n);
    }
    assert_int_equal(T.count.new_markers, 0);
}

static void test_occlusion(void **state)
{
    scene_t sc;
    sk_params_t p;
    uint32_t i, k;
    uint64_t hidden = 0;
    int32_t fa = sk_model_find_segment(sk_model_human(), "l_forearm");
    uint32_t hid = MAXMK;
    (void)state;
    scene_make(&sc, sk_model_human(), 3);
    for (k = 0; k < sc.n; k++)
        if ((int32_t)sc.seg[k] == fa) hid = k; /* the last marker of the moving forearm */
    assert_true(hid < sc.n);
    default_params(&p);
    start(&sc, &p);
    for (i = 1; i < 30; i++) step_clean(&sc, i);
    hidden = (uint64_t)1 << hid;
    for (k = 0; k < 50; k++, i++) {
        frame_at(&sc, i, hidden, &FB);
        assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
        assert_all_right(&FB, &R, i);
        assert_int_equal(R.n_labeled, sc.n - 1U);
    }
    /* back: its old id at once (stage 2, skeleton prediction), and from then on */
    for (k = 0; k < 50; k++, i++) step_clean(&sc, i);
    assert_int_equal(T.count.new_markers, 0);
    assert_int_equal(R.n_markers, sc.n);
}

/* After a gap a marker's velocity starts from its first difference, not from
 * 0.7 of it (blended with the zero it had while away): a hand swinging 5 cm a
 * frame would otherwise be predicted 1.5 cm short, near its neighbour. */
static void test_velocity_after_gap(void **state)
{
    scene_t sc;
    sk_params_t p;
    uint32_t i, k, j;
    int32_t fa = sk_model_find_segment(sk_model_human(), "l_forearm");
    uint32_t hid = MAXMK;
    sk_vec3_t z1 = sk_vec3(0.0f, 0.0f, 0.0f), z2 = z1, v, want;
    (void)state;
    scene_make(&sc, sk_model_human(), 3);
    for (k = 0; k < sc.n; k++)
        if ((int32_t)sc.seg[k] == fa) hid = k;
    assert_true(hid < sc.n);
    default_params(&p);
    start(&sc, &p);
    for (i = 1; i < 20; i++) step_clean(&sc, i);
    for (k = 0; k < 10; k++, i++) {
        frame_at(&sc, i, (uint64_t)1 << hid, &FB);
        assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
    }
    for (k = 0; k < 2; k++, i++) {
        step_clean(&sc, i);
        for (j = 0; j < FB.n; j++) {
            if (FB.who[j] == (int32_t)hid) {
                sk_vec3_t z = sk_vec3(FB.xyz[3 * j], FB.xyz[3 * j + 1], FB.xyz[3 * j + 2]);
                if (k == 0) z1 = z; else z2 = z;
            }
        }
    }
    v = T.marker[id_of[hid]].vel_mps;
    want = sk_vec3_scale(sk_vec3_sub(z2, z1), 1.0e6f / (float)DT_US);
    print_message("velocity after the gap %.4f m/s, first difference %.4f m/s\n", (double)sk_vec3_norm(v),
                  (double)sk_vec3_norm(want));
    assert_true(sk_vec3_norm(want) > 0.1f);
    assert_true(sk_vec3_dist(v, want) < 0.01f * sk_vec3_norm(want));
}

/* A marker the start did not see: the scene's markers (per_seg a segment)
 * and one more on segment seg at local offset extra_local, hidden until
 * frame appear and seen from then on (to frame 200). Every other marker keeps
 * its label throughout; the late one, once labeled, keeps its id. Returns
 * that id (-100: never labeled) and the frames from its appearance to its
 * first label in *after. */
static int16_t run_late_marker(scene_t *sc, uint32_t seg, sk_vec3_t extra_local, uint32_t appear, uint32_t *after)
{
    sk_params_t p;
    uint32_t i;
    int16_t new_id = -100;
    uint32_t appeared, became = 0;
    const sk_model_t *m = sc->m;
    sc->seg[sc->n] = seg;
    sc->local[sc->n] = extra_local;
    sc->n++;
    default_params(&p);
    {
        /* start() without the late marker */
        sk_pose_t p0;
        uint32_t j;
        uint64_t hide = (uint64_t)1 << (sc->n - 1U);
        assert_int_equal(sk_tracker_init(&T, &p, m), SK_OK);
        pose_at(m, 0, &p0);
        assert_int_equal(sk_tracker_set_pose(&T, &p0, m->height_m), SK_OK);
        frame_at(sc, 0, hide, &FB);
        assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
        assert_int_equal(R.n_markers, sc->n - 1U);
        for (j = 0; j < FB.n; j++) id_of[FB.who[j]] = R.label[j];
        for (i = 1; i < appear; i++) {
            frame_at(sc, i, hide, &FB);
            assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
            assert_all_right(&FB, &R, i);
        }
    }
    appeared = i;
    for (; i < 200; i++) {
        uint32_t j;
        frame_at(sc, i, 0, &FB);
        assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
        for (j = 0; j < FB.n; j++) {
            if (FB.who[j] == (int32_t)(sc->n - 1U)) {
                if (R.label[j] >= 0) {
                    if (new_id < 0) {
                        new_id = R.label[j];
                        became = i;
                    }
                    assert_int_equal(R.label[j], new_id);
                } else {
                    assert_true(new_id < 0); /* once a marker, always labeled */
                    assert_int_equal(R.label[j], SK_LABEL_GHOST);
                }
            } else {
                assert_int_equal(R.label[j], id_of[FB.who[j]]);
            }
        }
    }
    *after = became - appeared;
    return new_id;
}

static void test_new_marker(void **state)
{
    scene_t sc;
    sk_params_t p;
    uint32_t k, after = 0;
    const sk_model_t *m = sk_model_human();
    int32_t th = sk_model_find_segment(m, "thorax");
    sk_vec3_t extra_local;
    int16_t new_id;
    (void)state;
    /* the last marker of the scene is the late one: hidden until frame 40 */
    scene_make(&sc, m, 2);
    extra_local = skin_local(m, (uint32_t)th, 0.5f, 3.14159265f / 2.0f + 0.3f);
    for (k = 0; k < sc.n; k++) {
        sk_vec3_t d = sk_vec3_sub(sc.local[k], extra_local);
        /* keep it clear of the other thorax markers */
        if ((int32_t)sc.seg[k] == th) assert_true(sk_vec3_norm(d) > 0.05f);
    }
    new_id = run_late_marker(&sc, (uint32_t)th, extra_local, 40U, &after);
    default_params(&p);
    assert_true(new_id >= 0);
    assert_int_equal(new_id, (int16_t)(sc.n - 1U)); /* the next id */
    assert_int_equal(R.n_markers, sc.n);
    assert_int_equal(T.count.new_markers, 1);
    assert_int_equal(R.marker_segment[new_id], (uint8_t)th);
    /* not before new_marker_s of persistence, and not much later (within 5 frames) */
    print_message("new marker after %u frames (new_marker_s %.2f s)\n", after, (double)p.new_marker_s);
    assert_true((float)after * 0.01f >= p.new_marker_s - 1e-4f);
    assert_true((float)after * 0.01f <= p.new_marker_s + 0.05f);
}

/* A late marker on the shank just below the knee, far enough off the bone
 * that the thigh (the thicker segment) is its most likely segment when it
 * appears. It rides the shank, not the thigh (the knee bends +-17 deg), so
 * the candidate must find that among the segments it follows and become a
 * shank marker as soon as it has ridden it new_marker_s (a candidate kept on
 * the thigh alone spreads there and is never promoted). */
static void test_new_marker_beside_joint(void **state)
{
    scene_t sc;
    sk_params_t p;
    sk_pose_t p0;
    float lik;
    uint32_t after = 0;
    const sk_model_t *m = sk_model_human();
    int32_t sh = sk_model_find_segment(m, "l_shank");
    int32_t th = sk_model_find_segment(m, "l_thigh");
    sk_vec3_t extra_local;
    int16_t new_id;
    (void)state;
    scene_make(&sc, m, 2);
    /* behind the knee, 1 cm below it, 2 shank radii off the bone (away from
     * the knee's axis, so the bending moves it in the thigh's frame); it
     * appears at frame 75, as the knee bends fastest (0.4 rad in 0.5 s) */
    extra_local = sk_vec3_add(sk_vec3_scale(m->seg[sh].end_m, 0.02f), sk_vec3(-2.0f * m->seg[sh].radius_m, 0.0f, 0.0f));
    {
        /* the premise: at its first frame the thigh is its most likely segment */
        sk_frames_t fr;
        sk_vec3_t z;
        pose_at(m, 75, &p0);
        assert_int_equal(sk_fk(m, &p0, &fr), SK_OK);
        z = sk_frames_point(&fr, (uint32_t)sh, extra_local);
        assert_int_equal(sk_segment_ridden(m, &fr, z, &lik), (uint32_t)th);
    }
    new_id = run_late_marker(&sc, (uint32_t)sh, extra_local, 75U, &after);
    default_params(&p);
    assert_true(new_id >= 0);
    assert_int_equal(R.marker_segment[new_id], (uint8_t)sh);
    print_message("shank marker after %u frames (new_marker_s %.2f s)\n", after, (double)p.new_marker_s);
    assert_true((float)after * 0.01f <= p.new_marker_s + 0.05f);
}

/* The scene's markers on the left forearm and hand (bit k: marker k), and
 * the first forearm one in *first_fa. */
static uint64_t left_arm_markers(const scene_t *sc, int32_t *first_fa)
{
    int32_t fa = sk_model_find_segment(sc->m, "l_forearm");
    int32_t ha = sk_model_find_segment(sc->m, "l_hand");
    uint64_t mask = 0;
    uint32_t k;
    *first_fa = -1;
    for (k = 0; k < sc->n; k++) {
        if ((int32_t)sc->seg[k] == fa || (int32_t)sc->seg[k] == ha) {
            mask |= (uint64_t)1 << k;
            if (((int32_t)sc->seg[k] == fa) && (*first_fa < 0)) *first_fa = (int32_t)k;
        }
    }
    return mask;
}

/* pose_at, with segment `name` turned by `ang` rad about y from frame 30 on:
 * in its own frame (after its rotation) or, with `outer`, in its parent's. */
static void turned_from_30(const sk_model_t *m, uint32_t i, sk_pose_t *p, const char *name, float ang, bool outer)
{
    pose_at(m, i, p);
    if (i >= 30U) {
        int32_t s = sk_model_find_segment(m, name);
        sk_quat_t turn = sk_quat_from_axis_angle(sk_vec3(0.0f, 1.0f, 0.0f), ang);
        assert_true(s >= 0);
        p->q[s] = outer ? sk_quat_mul(turn, p->q[s]) : sk_quat_mul(p->q[s], turn);
    }
}

/* A limb left behind: the left forearm and hand (6 markers) are hidden for
 * 0.3 s while the elbow bends 0.9 rad further (the hand moves about 25 cm);
 * the upper arm stays in view. The tracker held the hidden limb where it
 * was, so its markers come back far outside the skeleton stage's gates. The
 * limb re-acquisition finds it among the unlabeled points on the first
 * frame back: every label is right from then on, no new marker is made. */
static void lost_limb_pose(const sk_model_t *m, uint32_t i, sk_pose_t *p)
{
    turned_from_30(m, i, p, "l_forearm", -0.9f, false);
}

/* How far the tracker holds the hidden markers from their points at frame i. */
static float held_far(const scene_t *sc, uint64_t hidden, uint32_t i)
{
    sk_frames_t f;
    sk_pose_t pose;
    uint32_t k;
    float far = 0.0f;
    lost_limb_pose(sc->m, i, &pose);
    assert_int_equal(sk_fk(sc->m, &pose, &f), SK_OK);
    for (k = 0; k < sc->n; k++) {
        if ((hidden >> k) & 1U) {
            const sk_marker_t *mk = &T.marker[id_of[k]];
            float d = sk_vec3_dist(sk_frames_point(&T.frames, mk->segment, mk->off_m),
                                   sk_frames_point(&f, sc->seg[k], sc->local[k]));
            far = (d > far) ? d : far;
        }
    }
    return far;
}

/* Every marker back in view from frame i for 0.4 s: every label right on
 * every frame, found by one limb re-acquisition, no new marker. */
static void limb_back(const scene_t *sc, uint32_t i0)
{
    sk_pose_t pose;
    uint32_t i;
    for (i = i0; i < i0 + 40U; i++) {
        lost_limb_pose(sc->m, i, &pose);
        frame_of_pose(sc, &pose, i, 0, &FB);
        assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
        assert_all_right(&FB, &R, i);
    }
    assert_int_equal(T.count.limbs_reacquired, 1);
    assert_int_equal(T.count.new_markers, 0);
    assert_int_equal(R.n_markers, sc->n);
}

static void test_lost_limb(void **state)
{
    scene_t sc;
    sk_params_t p;
    sk_pose_t pose;
    uint32_t i;
    uint64_t hidden;
    uint32_t searches;
    int32_t first = -1;
    float far = 0.0f;
    const sk_model_t *m = sk_model_human();
    int32_t fa = sk_model_find_segment(m, "l_forearm");
    (void)state;
    scene_make(&sc, m, 3);
    hidden = left_arm_markers(&sc, &first);
    default_params(&p);
    start(&sc, &p);
    for (i = 1; i < 30; i++) step_clean(&sc, i);
    searches = T.count.limb_searches;
    for (; i < 60; i++) {
        sk_frames_t f;
        lost_limb_pose(m, i, &pose);
        frame_of_pose(&sc, &pose, i, hidden, &FB);
        if (i >= 40U) {
            /* three ghosts in the hidden limb's reach, 20-25 cm off it: a
             * search runs (they are points to search among) and fails */
            assert_int_equal(sk_fk(m, &pose, &f), SK_OK);
            frame_add(&FB, sk_vec3_add(f.pos_m[fa], sk_vec3(0.20f, 0.15f, 0.0f)), -1);
            frame_add(&FB, sk_vec3_add(f.pos_m[fa], sk_vec3(0.20f, -0.15f, 0.0f)), -1);
            frame_add(&FB, sk_vec3_add(f.pos_m[fa], sk_vec3(0.25f, 0.0f, 0.10f)), -1);
        }
        assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
        assert_all_right(&FB, &R, i);
    }
    /* while the limb was hidden without points near it, no search; with the
     * ghosts, 0.2 s at 100 Hz: one every SK_LIMB_RETRY_US (15 ms) at most,
     * so every other frame */
    searches = T.count.limb_searches - searches;
    print_message("searches while hidden: %u\n", searches);
    assert_true(searches >= 5U);
    assert_true(searches <= 10U);
    assert_int_equal(T.count.limbs_reacquired, 0);
    /* the premise: the held limb's markers are far from their points */
    far = held_far(&sc, hidden, i);
    print_message("held limb: markers up to %.3f m from their points\n", (double)far);
    assert_true(far > 2.0f * p.gate_skel_wide_m);
    limb_back(&sc, i);
}

/* A limb held by one label: as above, but one forearm marker, on the
 * elbow's axis 1.5 cm from the joint, stays in view and labeled while the
 * other five are hidden. That label does not see the bend: the hidden
 * markers come back outside the gates, and the limb (one label in six
 * active markers) is searched for, its label freed, and found on the first
 * frame back. */
static void test_lost_limb_one_label(void **state)
{
    scene_t sc;
    sk_params_t p;
    sk_pose_t pose;
    uint32_t i;
    uint64_t hidden;
    int32_t kept = -1;
    float far = 0.0f;
    const sk_model_t *m = sk_model_human();
    int32_t fa = sk_model_find_segment(m, "l_forearm");
    (void)state;
    scene_make(&sc, m, 3);
    hidden = left_arm_markers(&sc, &kept);
    assert_true(kept >= 0);
    hidden &= ~((uint64_t)1 << kept);
    /* on the elbow's axis: the bend does not move it */
    sc.local[kept] = sk_vec3(0.0f, m->seg[fa].radius_m, 0.1f * m->seg[fa].end_m.z);
    default_params(&p);
    start(&sc, &p);
    assert_int_equal(T.marker[id_of[kept]].segment, (uint32_t)fa);
    for (i = 1; i < 30; i++) step_clean(&sc, i);
    for (; i < 60; i++) {
        lost_limb_pose(m, i, &pose);
        frame_of_pose(&sc, &pose, i, hidden, &FB);
        assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
    }
    assert_int_equal(T.count.limbs_reacquired, 0);
    /* the premise: the one label stayed, the others are far off */
    assert_true(T.marker_obs[id_of[kept]] >= 0);
    far = held_far(&sc, hidden, i);
    print_message("limb held by one label: markers up to %.3f m from their points\n", (double)far);
    assert_true(far > 2.0f * p.gate_skel_wide_m);
    limb_back(&sc, i);
}

/* A lost limb's marker back first: the left forearm and hand are hidden and
 * their elbow bent 1.2 rad further (then held), but one forearm marker, off
 * the elbow's axis, is back after 50 ms, about 0.18 m from where the held
 * limb puts it. It rides the abdomen's frame there and would become a new
 * marker after new_marker_s (checked: at frame 85 without the rule); in a
 * lost limb's reach it stays a ghost (near_lost_limb in sk_label.c), and
 * when the rest of the limb comes back the limb search finds all six: every
 * label right, no new marker. */
static void bent_held_pose(const sk_model_t *m, uint32_t i, sk_pose_t *p)
{
    pose_at(m, i, p);
    if (i >= 30U) {
        sk_pose_t p30;
        int32_t fa = sk_model_find_segment(m, "l_forearm");
        sk_quat_t bend = sk_quat_from_axis_angle(sk_vec3(0.0f, 1.0f, 0.0f), -1.2f);
        assert_true(fa >= 0);
        pose_at(m, 30U, &p30);
        p->q[fa] = sk_quat_mul(p30.q[fa], bend);
    }
}

static void test_lost_limb_marker_first(void **state)
{
    scene_t sc;
    sk_params_t p;
    sk_pose_t pose;
    uint32_t i, j;
    uint64_t hidden;
    uint64_t limb;
    int32_t early = -1;
    uint32_t ghost_frames = 0;
    const sk_model_t *m = sk_model_human();
    int32_t fa = sk_model_find_segment(m, "l_forearm");
    (void)state;
    scene_make(&sc, m, 3);
    limb = left_arm_markers(&sc, &early);
    assert_true(early >= 0);
    /* off the elbow's axis, 0.6 of the way down the forearm */
    sc.local[early] = sk_vec3(m->seg[fa].radius_m, 0.0f, 0.6f * m->seg[fa].end_m.z);
    default_params(&p);
    start(&sc, &p);
    for (i = 1; i < 30; i++) step_clean(&sc, i);
    for (; i < 110; i++) {
        hidden = (i < 35U) ? limb : (limb & ~((uint64_t)1 << early));
        bent_held_pose(m, i, &pose);
        frame_of_pose(&sc, &pose, i, hidden, &FB);
        assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
        for (j = 0; j < FB.n; j++) {
            if (FB.who[j] == early) {
                /* never another marker's id, nor a new one */
                assert_true((R.label[j] == SK_LABEL_GHOST) || (R.label[j] == id_of[early]));
                ghost_frames += (R.label[j] == SK_LABEL_GHOST) ? 1U : 0U;
            } else {
                assert_int_equal(R.label[j], id_of[FB.who[j]]);
            }
        }
    }
    print_message("early marker a ghost for %u frames of %u\n", ghost_frames, 110U - 35U);
    /* the premise: long enough for a new marker (new_marker_s), and far off */
    assert_true((float)ghost_frames * 0.01f > p.new_marker_s + 0.1f);
    assert_int_equal(T.count.new_markers, 0);
    assert_int_equal(T.count.limbs_reacquired, 0);
    for (; i < 150; i++) {
        bent_held_pose(m, i, &pose);
        frame_of_pose(&sc, &pose, i, 0, &FB);
        assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
        assert_all_right(&FB, &R, i);
    }
    assert_int_equal(T.count.limbs_reacquired, 1);
    assert_int_equal(T.count.new_markers, 0);
    assert_int_equal(R.n_markers, sc.n);
}

/* The left arm (upper arm, forearm and hand) hidden in frames 30-59 and in
 * view in 60..end-1, posed by arm_pose; db (len bytes) set as the tracker's
 * pose database when not NULL. Returns the first frame from which every
 * label is right (0: none), asserting they stay right; *searches: the limb
 * searches from frame 60 on. */
static uint32_t hidden_arm_run(void (*arm_pose)(const sk_model_t *, uint32_t, sk_pose_t *), uint32_t end,
                               const uint8_t *db, size_t len, uint32_t *searches)
{
    scene_t sc;
    sk_params_t p;
    sk_pose_t pose;
    uint32_t i, k;
    uint32_t back = 0;
    uint64_t hidden;
    int32_t first = -1;
    const sk_model_t *m = sk_model_human();
    int32_t ua = sk_model_find_segment(m, "l_upperarm");
    scene_make(&sc, m, 3);
    hidden = left_arm_markers(&sc, &first);
    for (k = 0; k < sc.n; k++)
        if ((int32_t)sc.seg[k] == ua) hidden |= (uint64_t)1 << k;
    default_params(&p);
    start(&sc, &p);
    if (db != NULL) assert_int_equal(sk_tracker_set_posedb(&T, db, len), SK_OK);
    for (i = 1; i < 30; i++) step_clean(&sc, i);
    for (; i < 60; i++) {
        arm_pose(m, i, &pose);
        frame_of_pose(&sc, &pose, i, hidden, &FB);
        assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
    }
    *searches = T.count.limb_searches;
    for (; i < end; i++) {
        arm_pose(m, i, &pose);
        frame_of_pose(&sc, &pose, i, 0, &FB);
        assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
        if ((back == 0U) && (n_right(&FB, &R) == FB.n)) back = i;
        if (back != 0U) assert_all_right(&FB, &R, i);
    }
    *searches = T.count.limb_searches - *searches;
    return back;
}

/* A whole arm swung a quarter turn while hidden: the left upper arm,
 * forearm and hand (9 markers) are hidden for 0.3 s while the shoulder turns
 * -90 deg about the thorax's y axis. From the held pose the limb search
 * cannot find them (the hand comes back some 0.7 m off); from the start
 * that turns the shoulder that way it can. A search tries the solved pose
 * and one turned start, the next one each time (limb_turn), so the right
 * turn comes on the fourth search: the arm is found within a few frames of
 * its return, and every label is right from then on. */
static void swung_arm_pose(const sk_model_t *m, uint32_t i, sk_pose_t *p)
{
    turned_from_30(m, i, p, "l_upperarm", -1.5707963f, true);
}

static void test_lost_limb_turned(void **state)
{
    uint32_t back;
    uint32_t searches;
    (void)state;
    back = hidden_arm_run(swung_arm_pose, 120U, NULL, 0U, &searches);
    print_message("turned arm: all labels right at frame %u (back at 60), %u searches\n", back, searches);
    assert_true(back >= 60U);
    assert_true(back <= 70U);
    /* not by the first search: neither the held pose nor the first turn
     * reaches it (from the held pose alone: 24 searches, all right only
     * from frame 106; checked) */
    assert_true(searches >= 2U);
    assert_int_equal(T.count.limbs_reacquired, 1);
    assert_int_equal(T.count.new_markers, 0);
}

/* A whole arm gone far while hidden, found from the pose database: the left
 * upper arm, forearm and hand (9 markers) are hidden for 0.3 s while the
 * shoulder turns 2.8 rad about its x axis and the elbow bends 2 rad. No
 * quarter turn of the shoulder from the held pose comes near it, so the
 * limb search alone does not find the arm (not in 0.7 s, asserted; 35
 * searches). With a pose database set (here: eight records, one of them
 * with the arm so), the search also starts from
 * the record whose arm puts the arm's markers nearest to the unlabeled
 * points (sk_posedb_limb_start, docs/algorithms.md 3.1b). */
static void far_arm_pose(const sk_model_t *m, uint32_t i, sk_pose_t *p)
{
    pose_at(m, i, p);
    if (i >= 30U) {
        set_rv(p, m, "l_upperarm", sk_vec3(2.8f, 0.0f, 0.0f));
        set_rv(p, m, "l_forearm", sk_vec3(0.0f, -2.0f, 0.0f));
    }
}

#define FAR_DB_N 8U
static uint8_t FAR_DB[SK_POSEDB_HEADER_BYTES + FAR_DB_N * SK_POSEDB_RECORD_BYTES(SK_MAX_SEGMENTS)];

/* Eight records: the far arm, and seven others (the shoulder turned up to
 * 1.75 rad about x and 1.4 about z, the elbow straight or bent); with the far
 * arm's record left out, the arm is not found (checked). */
static size_t far_arm_db(const sk_model_t *m)
{
    size_t rb = SK_POSEDB_RECORD_BYTES(m->n_segments);
    uint32_t i;
    for (i = 0; i < FAR_DB_N; i++) {
        sk_pose_t p;
        sk_pose_rest(m, &p);
        if (i == 5U) {
            far_arm_pose(m, 40U, &p);
        } else {
            set_rv(&p, m, "l_upperarm", sk_vec3(0.25f * (float)i, 0.0f, -0.2f * (float)i));
            set_rv(&p, m, "l_forearm", sk_vec3(0.0f, -0.5f * (float)(i % 2U), 0.0f));
        }
        assert_int_equal(sk_posedb_record_write(&FAR_DB[SK_POSEDB_HEADER_BYTES + i * rb], rb, m, &p), SK_OK);
    }
    assert_int_equal(sk_posedb_header_write(FAR_DB, m, FAR_DB_N, 0.05f,
                                            sk_posedb_crc32(0U, &FAR_DB[SK_POSEDB_HEADER_BYTES], FAR_DB_N * rb)),
                     SK_OK);
    return SK_POSEDB_HEADER_BYTES + FAR_DB_N * rb;
}

static void test_lost_limb_from_db(void **state)
{
    uint32_t back;
    uint32_t searches;
    const sk_model_t *m = sk_model_human();
    (void)state;
    /* the premise: without a database the arm is not found in 0.7 s (other
     * arms tried: shoulder 2.3 rad about x and 0.6 about y, elbow 1.6 rad,
     * is found from the held pose on the first frame back) */
    back = hidden_arm_run(far_arm_pose, 130U, NULL, 0U, &searches);
    print_message("far arm, no database: all labels right at frame %u (0: never), %u searches\n", back, searches);
    assert_int_equal(back, 0);
    assert_int_equal(T.count.limbs_reacquired, 0);
    back = hidden_arm_run(far_arm_pose, 130U, FAR_DB, far_arm_db(m), &searches);
    print_message("far arm, with the database: all labels right at frame %u (back at 60), %u searches\n", back,
                  searches);
    assert_true(back >= 60U);
    assert_true(back <= 62U);
    assert_int_equal(T.count.limbs_reacquired, 1);
    assert_int_equal(T.count.new_markers, 0);
}

/* The tracking step's distances go with the body's size (params.length_scale,
 * docs/algorithms.md 3.7): 1 for the built-in human and sheep (their values
 * unchanged, bit for bit), sqrt(height / 1.75 m) for a smaller biped, a
 * given scale as given; out of range refused. */
static void test_length_scale(void **state)
{
    sk_params_t p, d;
    sk_model_t small;
    (void)state;
    sk_params_default(&d);
    assert_true(d.length_scale == 0.0f); /* automatic */
    default_params(&p);
    assert_int_equal(sk_tracker_init(&T, &p, sk_model_human()), SK_OK);
    assert_true(T.params.length_scale == 1.0f);
    assert_true(T.params.gate_pred_m == d.gate_pred_m && T.params.gate_skel_wide_m == d.gate_skel_wide_m);
    assert_true(T.params.lost_cost_m == d.lost_cost_m && T.params.seg_switch_min_m == d.seg_switch_min_m);
    assert_int_equal(sk_tracker_init(&T, &p, sk_model_sheep()), SK_OK);
    assert_true(T.params.length_scale == 1.0f);
    assert_true(T.params.reacquire_m == d.reacquire_m);
    /* a biped a quarter of the human's height: half the distances */
    assert_int_equal(sk_model_scale(sk_model_human(), 0.4375f, &small), SK_OK);
    assert_int_equal(sk_tracker_init(&T, &p, &small), SK_OK);
    assert_float_equal(T.params.length_scale, 0.5f, 1e-6f);
    assert_float_equal(T.params.gate_pred_m, 0.5f * d.gate_pred_m, 1e-7f);
    assert_float_equal(T.params.swap_near_m, 0.5f * d.swap_near_m, 1e-7f);
    assert_float_equal(T.params.innov_max_m, 0.5f * d.innov_max_m, 1e-7f);
    assert_float_equal(T.params.outlier_m, 0.5f * d.outlier_m, 1e-7f);
    /* given: as given, whatever the model */
    p.length_scale = 2.0f;
    assert_int_equal(sk_tracker_init(&T, &p, &small), SK_OK);
    assert_true(T.params.length_scale == 2.0f);
    assert_float_equal(T.params.gate_skel_m, 2.0f * d.gate_skel_m, 1e-7f);
    p.length_scale = -1.0f;
    assert_int_equal(sk_tracker_init(&T, &p, &small), SK_E_ARG);
    p.length_scale = 11.0f;
    assert_int_equal(sk_tracker_init(&T, &p, &small), SK_E_ARG);
}

/* the same sequence twice (with ghosts, an occlusion and a bad frame) */
static void run_sequence(sk_tracker_t *t, sk_result_t *out, int16_t *labels, sk_pose_t *poses, uint32_t nf)
{
    scene_t sc;
    sk_params_t p;
    sk_pose_t p0;
    uint32_t i;
    rng = 777U;
    scene_make(&sc, sk_model_sheep(), 3);
    default_params(&p);
    assert_int_equal(sk_tracker_init(t, &p, sc.m), SK_OK);
    pose_at(sc.m, 0, &p0);
    assert_int_equal(sk_tracker_set_pose(t, &p0, sc.m->height_m), SK_OK);
    for (i = 0; i < nf; i++) {
        frame_at(&sc, i, (i > 50 && i < 90) ? 0x30ULL : 0ULL, &FB);
        frame_add(&FB, sk_vec3(2.0f * urand(), 2.0f * urand(), urand()), -1);
        if (i == 120) FB.xyz[4] = NAN;
        (void)sk_tracker_step(t, &FB.fr, out);
        memcpy(&labels[i * (SK_MAX_OBS)], out->label, sizeof out->label);
        poses[i] = out->pose;
    }
}

static int16_t LAB1[200 * SK_MAX_OBS], LAB2[200 * SK_MAX_OBS];
static sk_pose_t POS1[200], POS2[200];

static void test_determinism(void **state)
{
    (void)state;
    memset(POS1, 0, sizeof POS1);
    memset(POS2, 0, sizeof POS2);
    run_sequence(&T, &R, LAB1, POS1, 200);
    run_sequence(&SNAP, &R2, LAB2, POS2, 200);
    assert_memory_equal(LAB1, LAB2, sizeof LAB1);
    assert_memory_equal(POS1, POS2, sizeof POS1);
    assert_memory_equal(&T.count, &SNAP.count, sizeof T.count);
    assert_memory_equal(T.marker, SNAP.marker, sizeof T.marker);
    /* and the sequence was really tracked (not trivially equal) */
    assert_true(T.count.frames_tracked > 190U);
}

/* Size refinement (docs/algorithms.md 6.4): a subject 5 % taller than the
 * model the start was given, moving knees and elbows. The start's offsets
 * absorb the wrong size; three rounds of at least 2 s bring the model's
 * height within 2 % of the truth (measured 1.5 %; the marker offsets keep
 * part of the error) and the joint error of the last second under half of
 * the same run's with the refinement off (measured 8.2 against 25.6 mm). With params.height_m set nothing moves. */
/* a deeper motion than pose_at's: hips, knees, shoulders and elbows through
 * a metre of arc at 0.5 Hz */
static void size_pose_at(const sk_model_t *m, uint32_t i, sk_pose_t *p)
{
    float w = sinf(6.2831853f * 0.5f * (float)i * 0.01f);
    pose_at(m, i, p);
    set_rv(p, m, "l_thigh", sk_vec3(0.0f, -0.5f - 0.4f * w, 0.0f));
    set_rv(p, m, "r_thigh", sk_vec3(0.0f, -0.5f + 0.4f * w, 0.0f));
    set_rv(p, m, "l_shank", sk_vec3(0.0f, 0.9f + 0.5f * w, 0.0f));
    set_rv(p, m, "r_shank", sk_vec3(0.0f, 0.9f - 0.5f * w, 0.0f));
    set_rv(p, m, "l_upperarm", sk_vec3(0.6f, -0.5f * w, 0.0f));
    set_rv(p, m, "r_upperarm", sk_vec3(-0.6f, 0.5f * w, 0.0f));
    set_rv(p, m, "l_forearm", sk_vec3(0.0f, -0.9f - 0.5f * w, 0.0f));
    set_rv(p, m, "r_forearm", sk_vec3(0.0f, -0.9f + 0.5f * w, 0.0f));
}

static float size_run(const sk_model_t *big, const sk_params_t *pp, uint32_t nf, float *err_out)
{
    scene_t sc;
    sk_pose_t p0;
    uint32_t i;
    float sum = 0.0f;
    uint32_t cnt = 0;
    rng = 12345U; /* the same shuffles in every run */
    scene_make(&sc, big, 3);
    assert_int_equal(sk_tracker_init(&T, pp, sk_model_human()), SK_OK);
    size_pose_at(big, 0, &p0);
    assert_int_equal(sk_tracker_set_pose(&T, &p0, sk_model_human()->height_m), SK_OK);
    for (i = 0; i < nf; i++) {
        sk_pose_t pi;
        size_pose_at(big, i, &pi);
        frame_of_pose(&sc, &pi, i, 0, &FB);
        assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
        assert_true(R.pose_valid);
        if (i >= nf - 100U) {
            sk_frames_t f;
            sk_vec3_t jt[SK_MAX_JOINTS];
            uint32_t k;
            sk_fk(big, &pi, &f);
            sk_fk_joints(big, &f, jt);
            for (k = 0; k < big->n_joints; k++) sum += sk_vec3_dist(jt[k], R.joints_m[k]) / (float)big->n_joints;
            cnt++;
        }
    }
    assert_int_equal(T.count.lost_events, 0);
    *err_out = sum / (float)cnt;
    return T.model.height_m;
}

static void test_size_refinement(void **state)
{
    static sk_model_t big;
    sk_params_t p;
    float h_true, h_on, h_off, h_given, e_on, e_off, e_given;
    (void)state;
    h_true = 1.05f * sk_model_human()->height_m;
    assert_int_equal(sk_model_scale(sk_model_human(), h_true, &big), SK_OK);
    default_params(&p);
    p.size_info_min = 10.0f; /* this motion gathers about 5 a second */
    h_on = size_run(&big, &p, 900, &e_on);
    p.size_rounds = 0;
    h_off = size_run(&big, &p, 900, &e_off);
    default_params(&p);
    p.height_m = sk_model_human()->height_m;
    h_given = size_run(&big, &p, 900, &e_given);
    print_message("height %.4f -> %.4f (truth %.4f); joint error on %.2f mm, off %.2f mm\n",
                  (double)sk_model_human()->height_m, (double)h_on, (double)h_true, (double)(1e3f * e_on),
                  (double)(1e3f * e_off));
    assert_true(fabsf(h_on / h_true - 1.0f) < 0.02f);
    assert_true(h_off == sk_model_human()->height_m);
    assert_true(h_given == sk_model_human()->height_m);
    assert_true(e_given == e_off);
    assert_true(e_on < 0.5f * e_off);
    /* a subject standing still: the round gathers no information and ends
     * unchanged after ten windows (20 s), which bounds the extra work */
    {
        scene_t sc;
        sk_pose_t p0;
        uint32_t i;
        default_params(&p);
        scene_make(&sc, &big, 3);
        assert_int_equal(sk_tracker_init(&T, &p, sk_model_human()), SK_OK);
        size_pose_at(&big, 0, &p0);
        assert_int_equal(sk_tracker_set_pose(&T, &p0, sk_model_human()->height_m), SK_OK);
        for (i = 0; i < 2005; i++) {
            frame_of_pose(&sc, &p0, i, 0, &FB);
            assert_int_equal(sk_tracker_step(&T, &FB.fr, &R), SK_OK);
        }
        print_message("standing still: rounds %u, information %.3g m^2\n", T.size_round, (double)T.size_info);
        assert_int_equal(T.size_round, 1);
        assert_true(T.model.height_m == sk_model_human()->height_m);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_init_validation),
        cmocka_unit_test(test_clean_human),
        cmocka_unit_test(test_clean_sheep),
        cmocka_unit_test(test_bad_frames),
        cmocka_unit_test(test_lost_track),
        cmocka_unit_test(test_ghosts),
        cmocka_unit_test(test_occlusion),
        cmocka_unit_test(test_velocity_after_gap),
        cmocka_unit_test(test_new_marker),
        cmocka_unit_test(test_new_marker_beside_joint),
        cmocka_unit_test(test_lost_limb),
        cmocka_unit_test(test_lost_limb_one_label),
        cmocka_unit_test(test_lost_limb_marker_first),
        cmocka_unit_test(test_lost_limb_turned),
        cmocka_unit_test(test_lost_limb_from_db),
        cmocka_unit_test(test_length_scale),
        cmocka_unit_test(test_determinism),
        cmocka_unit_test(test_size_refinement),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
