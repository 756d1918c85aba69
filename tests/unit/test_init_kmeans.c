/*
 * test_init_kmeans.c - the quadruped k-means start (sk_init_kmeans.c through
 * sk_tracker_step with SK_INIT_KMEANS): a sheep marker cloud built here from
 * the model (two markers per segment on the skin, 1 mm noise), standing,
 * walking-like (legs swung) and grazing (head down), at several headings
 * and places, initializes on its first frame with the four hoof joints near
 * the truth, also with one leg hidden below the knee, with floor
 * reflections and a body ghost, and the same way whatever the order of the
 * points; a lying animal, a cloud of the trunk alone, two legs hidden below
 * the knee (a partly visible animal) and too few points decline without
 * harm, and the tracker tries again on the next frames.
 *
 * Tolerance: mean hoof error <= 5 cm per start (the brief's bound and the
 * Table II 5 cm bin).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "skeltrack/sk_tracker.h"

static sk_tracker_t T;
static sk_result_t R;
static float XYZ[3 * SK_MAX_OBS];
/* segments make_cloud leaves out (bit s: segment s hidden) */
static uint32_t hidden = 0U;

static uint32_t rng = 99U;
static float urand(void)
{
    rng = rng * 1664525U + 1013904223U;
    return (float)(rng >> 8) / 16777216.0f;
}

typedef enum { STAND = 0, WALK = 1, GRAZE = 2 } pose_kind_t;
static const char *kind_name[3] = {"stand", "walk", "graze"};

static void perp_basis(sk_vec3_t e, sk_vec3_t *u, sk_vec3_t *v)
{
    sk_vec3_t a = (fabsf(e.x) < 0.9f) ? sk_vec3(1.0f, 0.0f, 0.0f) : sk_vec3(0.0f, 1.0f, 0.0f);
    sk_vec3_normalize(sk_vec3_cross(e, a), u);
    *v = sk_vec3_cross(e, *u);
}

static void seg_rot(const sk_model_t *m, sk_pose_t *p, const char *name, float ry)
{
    int32_t s = sk_model_find_segment(m, name);
    assert_true(s >= 0);
    p->q[s] = sk_quat_from_rotvec(sk_vec3(0.0f, ry, 0.0f));
}

/* the truth pose; the hoof joints of it into hoof[4]; the cloud into XYZ */
static uint32_t make_cloud(sk_model_t *sc, float h, pose_kind_t kind, float yaw, float x, float y, sk_vec3_t *hoof,
                           int only_trunk, float squash)
{
    static const char *hoofs[4] = {"lf_hoof", "rf_hoof", "lh_hoof", "rh_hoof"};
    sk_pose_t pose;
    sk_frames_t f;
    sk_vec3_t jm[SK_MAX_JOINTS];
    uint32_t s, k, n = 0, i;
    assert_int_equal(sk_model_scale(sk_model_sheep(), h, sc), SK_OK);
    sk_pose_rest(sc, &pose);
    if (kind == WALK) {
        seg_rot(sc, &pose, "lf_upper", 0.25f);
        seg_rot(sc, &pose, "rf_upper", -0.2f);
        seg_rot(sc, &pose, "lh_upper", -0.2f);
        seg_rot(sc, &pose, "rh_upper", 0.25f);
    } else if (kind == GRAZE) {
        seg_rot(sc, &pose, "neck", 1.5f);
        seg_rot(sc, &pose, "head", 0.6f);
    }
    pose.root_m.x += x;
    pose.root_m.y += y;
    pose.q[0] = sk_quat_from_axis_angle(sk_vec3(0.0f, 0.0f, 1.0f), yaw);
    assert_int_equal(sk_fk(sc, &pose, &f), SK_OK);
    assert_int_equal(sk_fk_joints(sc, &f, jm), SK_OK);
    for (i = 0; i < 4; i++) hoof[i] = jm[sk_model_find_joint(sc, hoofs[i])];
    /* the swung legs' hooves are lifted a few cm off the floor, as in a step */
    for (s = 0; s < sc->n_segments; s++) {
        if (only_trunk && sc->seg[s].role != SK_ROLE_TRUNK) continue;
        if ((hidden >> s) & 1U) continue;
        for (k = 0; k < 2; k++) {
            sk_vec3_t a, b, d, u, v, z;
            float ang = 0.9f * (float)s + 3.1f * (float)k + 0.5f;
            float tt = 0.25f + 0.5f * (float)k;
            sk_frames_bone(sc, &f, s, &a, &b);
            sk_vec3_normalize(sk_vec3_sub(b, a), &d);
            perp_basis(d, &u, &v);
            z = sk_vec3_add(a, sk_vec3_scale(sk_vec3_sub(b, a), tt));
            z = sk_vec3_add(z, sk_vec3_scale(sk_vec3_add(sk_vec3_scale(u, cosf(ang)), sk_vec3_scale(v, sinf(ang))),
                                             sc->seg[s].radius_m));
            XYZ[3 * n + 0] = z.x + 0.001f * (urand() - 0.5f);
            XYZ[3 * n + 1] = z.y + 0.001f * (urand() - 0.5f);
            XYZ[3 * n + 2] = squash * z.z + 0.001f * (urand() - 0.5f);
            n++;
        }
    }
    return n;
}

static float hoof_error(const sk_vec3_t *hoof)
{
    static const char *hoofs[4] = {"lf_hoof", "rf_hoof", "lh_hoof", "rh_hoof"};
    float e = 0.0f;
    uint32_t i;
    for (i = 0; i < 4; i++) e += sk_vec3_dist(R.joints_m[sk_model_find_joint(sk_model_sheep(), hoofs[i])], hoof[i]);
    return 0.25f * e;
}

static void start_tracker(void)
{
    sk_params_t p;
    sk_params_default(&p);
    p.init_method = SK_INIT_KMEANS;
    assert_int_equal(sk_tracker_init(&T, &p, sk_model_sheep()), SK_OK);
}

static void test_poses(void **state)
{
    static const float yaws[4] = {0.0f, 1.3f, 2.7f, -2.0f};
    sk_model_t sc;
    sk_vec3_t hoof[4];
    int kind, iy, fails = 0;
    (void)state;
    for (kind = 0; kind < 3; kind++) {
        for (iy = 0; iy < 4; iy++) {
            sk_frame_t fr;
            float h = 0.62f + 0.05f * (float)iy;
            uint32_t n = make_cloud(&sc, h, (pose_kind_t)kind, yaws[iy], 0.5f * (float)iy - 0.7f, 0.3f, hoof, 0, 1.0f);
            float e;
            start_tracker();
            fr.t_us = 1000;
            fr.n_obs = n;
            fr.xyz = XYZ;
            (void)sk_tracker_step(&T, &fr, &R);
            e = (R.flags & SK_RF_INIT) ? hoof_error(hoof) : -1.0f;
            printf("  %-5s yaw %+.1f h %.2f: %s hoof error %.3f m, height %.3f\n", kind_name[kind], yaws[iy], h,
                   (R.flags & SK_RF_INIT) ? "init" : "declined", e, T.model.height_m);
            if (!(e >= 0.0f && e <= 0.05f)) fails++;
        }
    }
    assert_int_equal(fails, 0);
}

static void decline_case(uint32_t n)
{
    sk_frame_t fr;
    start_tracker();
    fr.t_us = 1000;
    fr.n_obs = n;
    fr.xyz = XYZ;
    assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_E_NOT_INITIALIZED);
    assert_false(R.pose_valid);
    assert_int_equal(R.flags & SK_RF_INIT, 0);
    assert_int_equal(T.initialized, 0);
}

static void test_lying(void **state)
{
    sk_model_t sc;
    sk_vec3_t hoof[4];
    uint32_t n = make_cloud(&sc, 0.7f, STAND, 0.4f, 0.0f, 0.0f, hoof, 0, 0.18f); /* all within 0.15 m */
    uint32_t i;
    (void)state;
    for (i = 0; i < n; i++) assert_true(XYZ[3 * i + 2] < 0.15f);
    decline_case(n);
}

static void test_trunk_only(void **state)
{
    sk_model_t sc;
    sk_vec3_t hoof[4];
    uint32_t n = make_cloud(&sc, 0.7f, STAND, 0.4f, 0.0f, 0.0f, hoof, 1, 1.0f);
    (void)state;
    decline_case(n);
}

static void test_too_few(void **state)
{
    sk_model_t sc;
    sk_vec3_t hoof[4];
    (void)make_cloud(&sc, 0.7f, STAND, 0.4f, 0.0f, 0.0f, hoof, 0, 1.0f);
    (void)state;
    decline_case(0U);
    decline_case(6U);
}

/* declines on a bad frame, then initializes on the next good one */
static void test_retry(void **state)
{
    sk_model_t sc;
    sk_vec3_t hoof[4];
    sk_frame_t fr;
    uint32_t n;
    (void)state;
    start_tracker();
    n = make_cloud(&sc, 0.7f, STAND, 0.4f, 0.0f, 0.0f, hoof, 1, 1.0f);
    fr.t_us = 1000;
    fr.n_obs = n;
    fr.xyz = XYZ;
    assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_E_NOT_INITIALIZED);
    n = make_cloud(&sc, 0.7f, STAND, 0.4f, 0.0f, 0.0f, hoof, 0, 1.0f);
    fr.t_us = 4333;
    fr.n_obs = n;
    assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_OK);
    assert_true((R.flags & SK_RF_INIT) != 0U);
    assert_true(hoof_error(hoof) <= 0.05f);
}

static uint32_t seg_bit(const char *name)
{
    int32_t s = sk_model_find_segment(sk_model_sheep(), name);
    assert_true(s >= 0);
    return 1U << (uint32_t)s;
}

static void start_frame(uint32_t n)
{
    sk_frame_t fr;
    start_tracker();
    fr.t_us = 1000;
    fr.n_obs = n;
    fr.xyz = XYZ;
    (void)sk_tracker_step(&T, &fr, &R);
}

/* one leg hidden below the knee (its lower segment and foot): three leg
 * clusters reach the floor, the start goes on, the hidden hoof from the
 * model */
static void test_one_leg_hidden(void **state)
{
    sk_model_t sc;
    sk_vec3_t hoof[4];
    uint32_t n;
    (void)state;
    hidden = seg_bit("rf_lower") | seg_bit("rf_foot");
    n = make_cloud(&sc, 0.7f, STAND, 0.9f, 0.2f, -0.4f, hoof, 0, 1.0f);
    hidden = 0U;
    start_frame(n);
    assert_true((R.flags & SK_RF_INIT) != 0U);
    printf("  one leg hidden: hoof error %.3f m\n", hoof_error(hoof));
    assert_true(hoof_error(hoof) <= 0.05f);
}

/* two legs hidden below the knee: a partly visible animal, declined */
static void test_two_legs_hidden(void **state)
{
    sk_model_t sc;
    sk_vec3_t hoof[4];
    uint32_t n;
    (void)state;
    hidden = seg_bit("rf_lower") | seg_bit("rf_foot") | seg_bit("lh_lower") | seg_bit("lh_foot");
    n = make_cloud(&sc, 0.7f, STAND, 0.9f, 0.2f, -0.4f, hoof, 0, 1.0f);
    hidden = 0U;
    decline_case(n);
}

/* floor reflections next to the feet (z < 1 cm) and a ghost riding the
 * body do not derail the start */
static void test_reflections(void **state)
{
    sk_model_t sc;
    sk_vec3_t hoof[4];
    uint32_t n = make_cloud(&sc, 0.72f, WALK, -1.1f, 0.4f, 0.3f, hoof, 0, 1.0f);
    uint32_t i;
    (void)state;
    for (i = 0; i < 3; i++) {
        XYZ[3 * n + 0] = hoof[i].x + 0.08f + 0.03f * (float)i;
        XYZ[3 * n + 1] = hoof[i].y - 0.05f;
        XYZ[3 * n + 2] = 0.004f;
        n++;
    }
    XYZ[3 * n + 0] = XYZ[0] + 0.06f;
    XYZ[3 * n + 1] = XYZ[1];
    XYZ[3 * n + 2] = XYZ[2] + 0.04f;
    n++;
    start_frame(n);
    assert_true((R.flags & SK_RF_INIT) != 0U);
    printf("  reflections: hoof error %.3f m\n", hoof_error(hoof));
    assert_true(hoof_error(hoof) <= 0.05f);
}

/* the same frame, points in another order: the same start (deterministic,
 * ties by index only where values tie) within float rounding */
static void test_order(void **state)
{
    sk_model_t sc;
    sk_vec3_t hoof[4];
    sk_vec3_t j0[SK_MAX_JOINTS];
    uint32_t n = make_cloud(&sc, 0.68f, GRAZE, 2.2f, -0.3f, 0.5f, hoof, 0, 1.0f);
    uint32_t i;
    (void)state;
    start_frame(n);
    assert_true((R.flags & SK_RF_INIT) != 0U);
    memcpy(j0, R.joints_m, sizeof j0);
    for (i = 0; i < n / 2U; i++) {
        uint32_t k;
        for (k = 0; k < 3U; k++) {
            float tmp = XYZ[3 * i + k];
            XYZ[3 * i + k] = XYZ[3 * (n - 1U - i) + k];
            XYZ[3 * (n - 1U - i) + k] = tmp;
        }
    }
    start_frame(n);
    assert_true((R.flags & SK_RF_INIT) != 0U);
    for (i = 0; i < sk_model_sheep()->n_joints; i++) assert_true(sk_vec3_dist(j0[i], R.joints_m[i]) < 0.01f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_poses),      cmocka_unit_test(test_lying), cmocka_unit_test(test_trunk_only),
        cmocka_unit_test(test_too_few),    cmocka_unit_test(test_retry),
        cmocka_unit_test(test_one_leg_hidden), cmocka_unit_test(test_two_legs_hidden),
        cmocka_unit_test(test_reflections), cmocka_unit_test(test_order),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
