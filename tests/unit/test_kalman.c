/*
 * test_kalman.c - the update step (sk_kalman.c, paper VI): the slow filter
 * R^_t absorbs a marker shift at the rate its noises imply, the fast one R_t
 * follows skin motion more closely and is held near R^_t by the tie,
 * variances stay positive and finite, the tracker with update off never
 * changes an offset, and the association moves a marker to the segment it
 * really rides.
 *
 * Expected rates come from the parameters, not from the code: the
 * steady-state gain of a zero-motion Kalman filter with process noise q per
 * step and measurement noise r is K = P/(P + r) with
 * P = (q + sqrt(q^2 + 4 q r)) / 2 (the prior variance at steady state), and
 * an error decays as (1 - K)^n. Tolerances are stated where used.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "skeltrack/sk_tracker.h"
#include "../../core/src/sk_internal.h"

#define DT 0.01f

static sk_tracker_t T;
static sk_result_t R;

static float ss_gain(float q_step, float r)
{
    double q = q_step, rr = r;
    double pp = 0.5 * (q + sqrt(q * q + 4.0 * q * rr));
    return (float)(pp / (pp + rr));
}

static float dist(sk_vec3_t a, sk_vec3_t b)
{
    return sk_vec3_dist(a, b);
}

/* a marker that has sat still at y0 long enough for both filters to reach steady state */
static void settled(sk_marker_t *mk, const sk_params_t *p, sk_vec3_t y0)
{
    int i;
    memset(mk, 0, sizeof *mk);
    sk_kalman_marker_start(mk, y0, p->kf_init_var);
    for (i = 0; i < 20000; i++) sk_kalman_marker_update(mk, p, y0, DT);
}

static void test_start(void **state)
{
    sk_marker_t mk;
    sk_vec3_t y = sk_vec3(0.01f, -0.02f, 0.15f);
    int k;
    (void)state;
    memset(&mk, 0xA5, sizeof mk);
    sk_kalman_marker_start(&mk, y, 4e-4f);
    assert_memory_equal(&mk.off_m, &y, sizeof y);
    assert_memory_equal(&mk.off_slow_m, &y, sizeof y);
    assert_true(mk.var_fast == 4e-4f);
    assert_true(mk.var_slow == 4e-4f);
    assert_true(mk.spread_own == 0.0f);
    for (k = 0; k < (int)SK_ALT_SEGS; k++) assert_true(mk.alt_spread[k] < 0.0f);
}

/* a 2 cm shift of a settled marker: the slow filter takes it up at its steady-state rate */
static void test_slow_absorbs_shift(void **state)
{
    sk_params_t p;
    sk_marker_t mk;
    sk_vec3_t y0 = sk_vec3(0.05f, 0.0f, 0.2f);
    sk_vec3_t y1 = sk_vec3(0.05f, 0.02f, 0.2f); /* shifted 2 cm */
    float k_slow, tau;
    int n, i;
    (void)state;
    sk_params_default(&p);
    k_slow = ss_gain(p.kf_slow_q * DT, p.kf_slow_r);
    tau = -1.0f / logf(1.0f - k_slow); /* frames per e-fold */
    print_message("slow gain %.4g per frame, tau %.0f frames (%.2f s)\n", (double)k_slow, (double)tau, (double)(tau * DT));
    /* the defaults make R^ a slow filter: seconds, not frames */
    assert_true(tau * DT > 0.5f && tau * DT < 10.0f);
    settled(&mk, &p, y0);
    n = (int)(0.5f * tau);
    for (i = 0; i < n; i++) sk_kalman_marker_update(&mk, &p, y1, DT);
    /* after half a time constant, still > 45 % of the shift left (e^-0.5 = 61 %) */
    assert_true(dist(mk.off_slow_m, y1) > 0.45f * 0.02f);
    for (; i < (int)(5.0f * tau); i++) sk_kalman_marker_update(&mk, &p, y1, DT);
    /* after five, < 2 % left (e^-5 = 0.7 %; 3x for float and the variance transient) */
    assert_true(dist(mk.off_slow_m, y1) < 0.02f * 0.02f);
    /* the fast one is there too, within 0.5 mm */
    assert_true(dist(mk.off_m, y1) < 0.0005f);
}

/* skin moving 3 mm at 5 Hz: the fast filter follows, the slow one stays at the mean */
static void test_fast_follows_oscillation(void **state)
{
    sk_params_t p;
    sk_marker_t mk;
    sk_vec3_t y0 = sk_vec3(0.0f, 0.04f, -0.1f);
    double ef = 0.0, es = 0.0;
    int i, n = 0;
    (void)state;
    sk_params_default(&p);
    settled(&mk, &p, y0);
    for (i = 0; i < 400; i++) {
        float t = (float)i * DT;
        sk_vec3_t y = sk_vec3_add(y0, sk_vec3(0.003f * sinf(6.2831853f * 5.0f * t), 0.0f, 0.0f));
        sk_kalman_marker_update(&mk, &p, y, DT);
        if (i >= 100) { /* past the transient */
            ef += (double)sk_vec3_dist2(mk.off_m, y);
            es += (double)sk_vec3_dist2(mk.off_slow_m, y);
            n++;
        }
    }
    ef = sqrt(ef / n);
    es = sqrt(es / n);
    print_message("5 Hz, 3 mm: rms error fast %.2f mm, slow %.2f mm\n", 1e3 * ef, 1e3 * es);
    /* the slow one does not follow: its error is about the signal RMS (2.1 mm) */
    assert_true(es > 0.0018);
    /* the fast one does better: measured 0.81 of the slow one's error with the
     * defaults (its gain ~0.15 per frame is partly cancelled by the tie's ~0.08
     * pull to R^); 0.9 leaves margin, a fast filter as slow as R^ gives 1.0 */
    assert_true(ef < 0.9 * es);
}

/* the tie: the fast estimate is held between the slow one and the measurement */
static void test_tie_holds_fast_near_slow(void **state)
{
    sk_params_t p, loose;
    sk_marker_t mk, mk_loose;
    sk_vec3_t y0 = sk_vec3(0.02f, 0.0f, 0.1f);
    sk_vec3_t y1 = sk_vec3(0.02f, 0.0f, 0.12f); /* 2 cm shift */
    int i;
    (void)state;
    sk_params_default(&p);
    loose = p;
    loose.kf_tie_r = 1e3f; /* practically no tie */
    settled(&mk, &p, y0);
    settled(&mk_loose, &loose, y0);
    for (i = 0; i < 30; i++) {
        float gap = dist(y1, mk.off_slow_m);
        sk_kalman_marker_update(&mk, &p, y1, DT);
        sk_kalman_marker_update(&mk_loose, &loose, y1, DT);
        /* never beyond the measurement nor behind the slow estimate (on the line between) */
        assert_true(dist(mk.off_m, mk.off_slow_m) <= gap + 1e-6f);
        assert_true(dist(mk.off_m, y1) <= gap + 1e-6f);
    }
    /* 30 frames (0.3 s) after the shift: without the tie R_t has reached the
     * measurement (< 0.5 mm), with it it is held back toward R^_t (> 2 mm of the 2 cm) */
    print_message("after 0.3 s: untied %.2f mm, tied %.2f mm from the measurement\n",
                  (double)(1e3f * dist(mk_loose.off_m, y1)), (double)(1e3f * dist(mk.off_m, y1)));
    assert_true(dist(mk_loose.off_m, y1) < 0.0005f);
    assert_true(dist(mk.off_m, y1) > 0.002f);
    /* but it moved: it is not stuck at the slow one either */
    assert_true(dist(mk.off_m, mk.off_slow_m) > 0.005f);
}

static void test_variances_positive_finite(void **state)
{
    sk_params_t p;
    sk_marker_t mk;
    uint32_t rs = 99U;
    int i;
    static const float dts[6] = {0.0f, 1e-4f, 0.001f, 0.01f, 0.1f, 0.5f};
    (void)state;
    sk_params_default(&p);
    memset(&mk, 0, sizeof mk);
    sk_kalman_marker_start(&mk, sk_vec3(0.0f, 0.0f, 0.0f), p.kf_init_var);
    for (i = 0; i < 100000; i++) {
        float dt = dts[i % 6];
        sk_vec3_t y;
        rs = rs * 1664525U + 1013904223U;
        y = sk_vec3(0.05f * (float)(rs >> 8) / 16777216.0f, 0.0f, 0.1f);
        sk_kalman_marker_update(&mk, &p, y, dt);
        assert_true(mk.var_fast > 0.0f && isfinite(mk.var_fast));
        assert_true(mk.var_slow > 0.0f && isfinite(mk.var_slow));
        /* variances never grow beyond the start (the start is the least certain) */
        assert_true(mk.var_fast <= p.kf_init_var && mk.var_slow <= p.kf_init_var);
        assert_true(sk_vec3_isfinite(mk.off_m) && sk_vec3_isfinite(mk.off_slow_m));
    }
    /* zero process noise: variances shrink but stay positive */
    p.kf_fast_q = 0.0f;
    p.kf_slow_q = 0.0f;
    for (i = 0; i < 100000; i++) sk_kalman_marker_update(&mk, &p, sk_vec3(0.0f, 0.0f, 0.1f), DT);
    assert_true(mk.var_fast > 0.0f && isfinite(mk.var_fast));
    assert_true(mk.var_slow > 0.0f && isfinite(mk.var_slow));
}

/* ---- tracker level: update off never changes an offset ---------------- */

static void perp_basis(sk_vec3_t e, sk_vec3_t *u, sk_vec3_t *v)
{
    sk_vec3_t a = (fabsf(e.x) < 0.9f) ? sk_vec3(1.0f, 0.0f, 0.0f) : sk_vec3(0.0f, 1.0f, 0.0f);
    sk_vec3_normalize(sk_vec3_cross(e, a), u);
    *v = sk_vec3_cross(e, *u);
}

/* run 200 frames of a walking sheep whose markers wobble 4 mm on the skin at
 * 3 Hz; returns the largest change of any offset from its value at init */
static float run_wobble(bool update)
{
    const sk_model_t *m = sk_model_sheep();
    sk_params_t p;
    sk_vec3_t loc[64];
    uint32_t seg[64], n = 0, s, k, i;
    sk_vec3_t off0[SK_MAX_MARKERS], slow0[SK_MAX_MARKERS];
    float worst = 0.0f;
    static float xyz[3 * 64];
    sk_params_default(&p);
    p.init_method = SK_INIT_EXTERNAL;
    p.update = update;
    for (s = 0; s < m->n_segments; s++) {
        for (k = 0; k < 2; k++) {
            sk_vec3_t e, u, v, d;
            float a = 0.9f * (float)s + 3.14159265f * (float)k;
            sk_vec3_normalize(m->seg[s].end_m, &e);
            perp_basis(e, &u, &v);
            d = sk_vec3_add(sk_vec3_scale(u, cosf(a)), sk_vec3_scale(v, sinf(a)));
            loc[n] = sk_vec3_add(sk_vec3_scale(m->seg[s].end_m, 0.35f + 0.3f * (float)k), sk_vec3_scale(d, m->seg[s].radius_m));
            seg[n] = s;
            n++;
        }
    }
    assert_int_equal(sk_tracker_init(&T, &p, m), SK_OK);
    for (i = 0; i < 200; i++) {
        sk_pose_t pose;
        sk_frames_t f;
        sk_frame_t fr;
        float t = (float)i * DT;
        sk_pose_rest(m, &pose);
        pose.root_m.x += 0.3f * t;
        pose.q[sk_model_find_segment(m, "neck")] = sk_quat_from_rotvec(sk_vec3(0.0f, 0.3f * sinf(3.0f * t), 0.0f));
        sk_fk(m, &pose, &f);
        if (i == 0) assert_int_equal(sk_tracker_set_pose(&T, &pose, m->height_m), SK_OK);
        for (k = 0; k < n; k++) {
            sk_vec3_t w = sk_vec3_add(loc[k], sk_vec3(0.004f * sinf(6.2831853f * 3.0f * t + (float)k), 0.0f, 0.0f));
            sk_vec3_t z = sk_frames_point(&f, seg[k], w);
            xyz[3 * k] = z.x;
            xyz[3 * k + 1] = z.y;
            xyz[3 * k + 2] = z.z;
        }
        fr.t_us = (int64_t)i * 10000;
        fr.n_obs = n;
        fr.xyz = xyz;
        assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_OK);
        assert_int_equal(R.n_labeled, n);
        if (i == 0) {
            for (k = 0; k < T.n_markers; k++) {
                off0[k] = T.marker[k].off_m;
                slow0[k] = T.marker[k].off_slow_m;
            }
        } else {
            for (k = 0; k < T.n_markers; k++) {
                float d = dist(off0[k], T.marker[k].off_m);
                float ds = dist(slow0[k], T.marker[k].off_slow_m);
                if (d > worst) worst = d;
                if (ds > worst) worst = ds;
                if (!update) {
                    /* bit for bit, not just close */
                    assert_memory_equal(&off0[k], &T.marker[k].off_m, sizeof off0[k]);
                    assert_memory_equal(&slow0[k], &T.marker[k].off_slow_m, sizeof slow0[k]);
                }
            }
        }
    }
    assert_int_equal(T.n_markers, n);
    return worst;
}

static void test_update_off_keeps_offsets(void **state)
{
    float w_off, w_on;
    (void)state;
    w_off = run_wobble(false);
    assert_true(w_off == 0.0f);
    assert_int_equal(T.count.segment_changes, 0);
    /* the same data with the update on does move offsets (so the check above can fail) */
    w_on = run_wobble(true);
    print_message("largest offset change: update off %.3g m, on %.3g m\n", (double)w_off, (double)w_on);
    assert_true(w_on > 0.001f);
}

/* ---- association -------------------------------------------------------- */

/*
 * A marker believed on l_forearm (alternatives: its parent l_upperarm and its
 * child l_hand) while the elbow flexes 0.3-1.3 rad at 0.5 Hz. If it truly sits
 * on the upper arm, its position in the forearm frame sweeps ~10 cm while in
 * the upper-arm frame it is constant: it must move to l_upperarm, with the
 * offset it has there. If it truly sits on the forearm it must stay.
 */
static int run_assoc(bool on_upper, sk_marker_t *mk, sk_vec3_t *true_local, float *moved_at_s)
{
    const sk_model_t *m = sk_model_human();
    sk_params_t p;
    int32_t ua = sk_model_find_segment(m, "l_upperarm");
    int32_t fa = sk_model_find_segment(m, "l_forearm");
    int32_t truth_seg = on_upper ? ua : fa;
    sk_vec3_t loc = on_upper ? sk_vec3(0.045f, 0.0f, -0.25f) : sk_vec3(0.035f, 0.0f, -0.12f);
    sk_pose_t pose;
    int i, moves = 0;
    sk_params_default(&p);
    assert_int_equal(sk_tracker_init(&T, &p, m), SK_OK);
    sk_pose_rest(m, &pose);
    pose.q[fa] = sk_quat_from_rotvec(sk_vec3(0.0f, -0.3f, 0.0f));
    sk_fk(m, &pose, &T.frames);
    {
        sk_vec3_t z = sk_frames_point(&T.frames, (uint32_t)truth_seg, loc);
        memset(mk, 0, sizeof *mk);
        mk->active = 1U;
        mk->segment = (uint8_t)fa;
        sk_kalman_marker_start(mk, sk_mat3_tmulv(T.frames.rmat[fa], sk_vec3_sub(z, T.frames.pos_m[fa])), p.kf_init_var);
        sk_kalman_marker_alts(mk, m, &T.frames, z);
    }
    assert_true(mk->n_alt >= 2);
    assert_int_equal(mk->alt_seg[0], (uint8_t)ua); /* the parent first */
    assert_int_equal(mk->alt_seg[1], (uint8_t)sk_model_find_segment(m, "l_hand"));
    *moved_at_s = -1.0f;
    for (i = 1; i < 1000; i++) {
        float t = (float)i * DT;
        sk_vec3_t z;
        pose.q[fa] = sk_quat_from_rotvec(sk_vec3(0.0f, -0.8f + 0.5f * cosf(3.14159265f * t), 0.0f));
        sk_fk(m, &pose, &T.frames);
        z = sk_frames_point(&T.frames, (uint32_t)truth_seg, loc);
        mk->seen_frames++; /* what update_markers does before calling assoc */
        sk_kalman_seg_partners(&T, SK_MAX_SEGMENTS); /* as update_markers does */
        if (sk_kalman_marker_assoc(mk, 0U, &T, z, DT)) {
            moves++;
            if (*moved_at_s < 0.0f) *moved_at_s = t;
        }
    }
    *true_local = loc;
    return moves;
}

static void test_assoc_moves_to_riding_segment(void **state)
{
    const sk_model_t *m = sk_model_human();
    sk_marker_t mk;
    sk_vec3_t loc;
    float at;
    int moves;
    (void)state;
    moves = run_assoc(true, &mk, &loc, &at);
    print_message("moved to %s after %.2f s\n", m->seg[mk.segment].name, (double)at);
    assert_int_equal(moves, 1);
    assert_int_equal(mk.segment, (uint8_t)sk_model_find_segment(m, "l_upperarm"));
    /* not before two time constants of statistics (seg_tau_s = 1 s), and within 10 s */
    assert_true(at > 2.0f && at < 10.0f);
    /* the new offset is its place on the upper arm (exact data: 1 mm, the running
     * mean's float rounding) and both filters restarted there */
    assert_true(dist(mk.off_m, loc) < 0.001f);
    assert_true(dist(mk.off_slow_m, loc) < 0.001f);
    assert_int_equal(mk.seen_frames <= 1000U, 1);
    /* the alternatives are now the upper arm's: thorax (parent) and forearm (child) */
    assert_int_equal(mk.alt_seg[0], (uint8_t)sk_model_find_segment(m, "thorax"));
    assert_int_equal(mk.alt_seg[1], (uint8_t)sk_model_find_segment(m, "l_forearm"));
}

static void test_assoc_stays_on_own_segment(void **state)
{
    const sk_model_t *m = sk_model_human();
    sk_marker_t mk;
    sk_vec3_t loc;
    float at;
    (void)state;
    assert_int_equal(run_assoc(false, &mk, &loc, &at), 0);
    assert_int_equal(mk.segment, (uint8_t)sk_model_find_segment(m, "l_forearm"));
    /* its own spread is ~0: the marker is rigid on its segment */
    assert_true(mk.spread_own < 1e-8f);
}

/*
 * Rigidity by distance (algorithms.md 6.2): a marker on the upper arm near the
 * elbow, taken for the forearm's, while the skeleton's frames are of no use
 * (held at the rest pose, as a segment short of markers would leave them): the
 * frame spreads cannot tell, but its distance to a forearm marker changes as
 * the elbow bends and the one to an upper-arm marker does not. It must move to
 * the upper arm; with the partners on the forearm alone it must not.
 */
static int run_rigid(bool partner_on_upper, sk_marker_t **out)
{
    const sk_model_t *m = sk_model_human();
    sk_params_t p;
    int32_t ua = sk_model_find_segment(m, "l_upperarm");
    int32_t fa = sk_model_find_segment(m, "l_forearm");
    sk_vec3_t loc_test = sk_vec3(0.045f, 0.0f, -0.27f);   /* upper arm, near the elbow */
    sk_vec3_t loc_ua = sk_vec3(-0.045f, 0.0f, -0.10f);    /* upper-arm partner */
    sk_vec3_t loc_fa = sk_vec3(0.035f, 0.0f, -0.15f);     /* forearm partner (marker 0 on the forearm) */
    sk_frames_t truth;
    sk_pose_t rest, pose;
    int i, moves = 0;
    uint32_t k;
    sk_params_default(&p);
    assert_int_equal(sk_tracker_init(&T, &p, m), SK_OK);
    sk_pose_rest(m, &rest);
    sk_fk(m, &rest, &T.frames); /* frozen: the frames never follow */
    T.n_markers = 3U;
    for (k = 0U; k < 3U; k++) {
        sk_marker_t *mk = &T.marker[k];
        uint32_t seg = (k == 0U) ? (uint32_t)(partner_on_upper ? ua : fa) : (uint32_t)fa;
        memset(mk, 0, sizeof *mk);
        mk->active = 1U;
        mk->segment = (uint8_t)seg;
        sk_kalman_marker_start(mk, sk_vec3(0.0f, 0.0f, 0.0f), p.kf_init_var);
        sk_kalman_marker_alts(mk, m, &T.frames, sk_frames_point(&T.frames, seg, sk_vec3(0.0f, 0.0f, 0.0f)));
        T.marker_obs[k] = (int16_t)k;
    }
    T.n_valid = 3U;
    pose = rest;
    for (i = 1; i < 1000; i++) {
        float t = (float)i * DT;
        sk_vec3_t z;
        pose.q[ua] = sk_quat_from_rotvec(sk_vec3(0.4f * sinf(2.0f * t), 0.0f, 0.0f));
        pose.q[fa] = sk_quat_from_rotvec(sk_vec3(0.0f, -0.8f + 0.5f * cosf(3.14159265f * t), 0.0f));
        sk_fk(m, &pose, &truth);
        T.obs[0] = sk_frames_point(&truth, T.marker[0].segment, (T.marker[0].segment == (uint8_t)ua) ? loc_ua : loc_fa);
        T.obs[1] = sk_frames_point(&truth, (uint32_t)fa, sk_vec3(-0.035f, 0.0f, -0.05f));
        z = sk_frames_point(&truth, (uint32_t)ua, loc_test);
        T.obs[2] = z;
        T.marker[2].seen_frames++;
        sk_kalman_seg_partners(&T, SK_MAX_SEGMENTS); /* as update_markers does */
        if (sk_kalman_marker_assoc(&T.marker[2], 2U, &T, z, DT)) {
            moves++;
        }
    }
    *out = &T.marker[2];
    return moves;
}

static void test_assoc_rigid_by_distance(void **state)
{
    const sk_model_t *m = sk_model_human();
    sk_marker_t *mk;
    (void)state;
    /* an upper-arm partner: the distance to it is constant, to the forearm's not */
    assert_true(run_rigid(true, &mk) >= 1);
    assert_int_equal(mk->segment, (uint8_t)sk_model_find_segment(m, "l_upperarm"));
    /* no upper-arm partner: nothing to be rigid with, it stays on the forearm
     * (the frozen frames alone do not make it move) */
    (void)run_rigid(false, &mk);
    assert_int_equal(mk->segment, (uint8_t)sk_model_find_segment(m, "l_forearm"));
}

/*
 * Spatial alternatives (algorithms.md 6.2): with the arms hanging, a forearm
 * marker beside the hip can start on the pelvis, which is no kinematic
 * neighbour of the forearm. The most likely other segments at the marker are
 * alternatives too, so when the arm swings the marker moves to the forearm;
 * and a trunk marker gets no non-neighbouring trunk segment as alternative.
 */
static void test_assoc_spatial_alternative(void **state)
{
    const sk_model_t *m = sk_model_human();
    sk_params_t p;
    sk_marker_t *mk = &T.marker[0];
    int32_t pel = sk_model_find_segment(m, "pelvis");
    int32_t ua = sk_model_find_segment(m, "l_upperarm");
    int32_t fa = sk_model_find_segment(m, "l_forearm");
    int32_t th = sk_model_find_segment(m, "thorax");
    sk_vec3_t loc = sk_vec3(0.0f, -0.035f, -0.08f); /* forearm skin, near the elbow, facing the body */
    sk_pose_t pose;
    sk_vec3_t z;
    uint32_t k;
    bool listed = false;
    int i, moves = 0;
    (void)state;
    sk_params_default(&p);
    assert_int_equal(sk_tracker_init(&T, &p, m), SK_OK);
    sk_pose_rest(m, &pose);
    sk_fk(m, &pose, &T.frames);
    z = sk_frames_point(&T.frames, (uint32_t)fa, loc);
    memset(mk, 0, sizeof *mk);
    mk->active = 1U;
    mk->segment = (uint8_t)pel;
    sk_kalman_marker_start(mk, sk_mat3_tmulv(T.frames.rmat[pel], sk_vec3_sub(z, T.frames.pos_m[pel])), p.kf_init_var);
    sk_kalman_marker_alts(mk, m, &T.frames, z);
    for (k = 0U; k < mk->n_alt; k++) {
        listed = listed || (mk->alt_seg[k] == (uint8_t)fa);
        /* the thorax is trunk and no neighbour of the pelvis: never listed */
        assert_true(mk->alt_seg[k] != (uint8_t)th);
    }
    assert_true(listed);
    T.n_markers = 1U;
    for (i = 1; i < 1000; i++) {
        float t = (float)i * DT;
        pose.q[ua] = sk_quat_from_rotvec(sk_vec3(0.0f, 0.4f * sinf(2.0f * t), 0.0f));
        pose.q[fa] = sk_quat_from_rotvec(sk_vec3(0.0f, -0.3f + 0.3f * cosf(3.14159265f * t), 0.0f));
        sk_fk(m, &pose, &T.frames);
        z = sk_frames_point(&T.frames, (uint32_t)fa, loc);
        mk->seen_frames++;
        sk_kalman_seg_partners(&T, SK_MAX_SEGMENTS); /* as update_markers does */
        if (sk_kalman_marker_assoc(mk, 0U, &T, z, DT)) {
            moves++;
        }
    }
    print_message("pelvis marker on the forearm: %d move(s), now on %s\n", moves, m->seg[mk->segment].name);
    assert_int_equal(mk->segment, (uint8_t)fa);
    assert_true(dist(mk->off_m, loc) < 0.002f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_start),
        cmocka_unit_test(test_slow_absorbs_shift),
        cmocka_unit_test(test_fast_follows_oscillation),
        cmocka_unit_test(test_tie_holds_fast_near_slow),
        cmocka_unit_test(test_variances_positive_finite),
        cmocka_unit_test(test_update_off_keeps_offsets),
        cmocka_unit_test(test_assoc_moves_to_riding_segment),
        cmocka_unit_test(test_assoc_stays_on_own_segment),
        cmocka_unit_test(test_assoc_rigid_by_distance),
        cmocka_unit_test(test_assoc_spatial_alternative),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
