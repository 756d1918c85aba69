/*
 * test_init_tpose.c - the standing start (sk_init_tpose.c through
 * sk_tracker_step with SK_INIT_TPOSE): a human marker cloud standing arms
 * down, in a T-pose and in an A-pose, at several headings and places in the
 * room, 1.5-1.9 m tall, with 1 mm noise, initializes on its first frame with
 * the joints near the truth and the model scaled to the subject; clouds that
 * are not a standing person decline without harm.
 *
 * Tolerances: mean joint error <= 5 cm per start, and <= 2 cm averaged over
 * all starts (measured 1.1 cm on average, worst 1.6 cm). Markers sit on the skin, one segment radius (3-14 cm) from the
 * bones the start has to place, and the start only knows the model's
 * proportions scaled by one factor: 5 cm is a third of the trunk radius and
 * the paper's strictest Table I bin; it separates a correct start from a
 * flipped heading or a wrong arm pose (those give 15-40 cm). Height within
 * 10 % (the brief's bound; the scale hypotheses are 6 % apart).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "skeltrack/sk_tracker.h"

static sk_tracker_t T;
static sk_result_t R;

static uint32_t rng = 4242U;
static float urand(void) /* [0, 1) */
{
    rng = rng * 1664525U + 1013904223U;
    return (float)(rng >> 8) / 16777216.0f;
}
/* roughly N(0, 1): sum of 12 uniforms */
static float nrand(void)
{
    float s = 0.0f;
    int k;
    for (k = 0; k < 12; k++) s += urand();
    return s - 6.0f;
}

static void perp_basis(sk_vec3_t e, sk_vec3_t *u, sk_vec3_t *v)
{
    sk_vec3_t a = (fabsf(e.x) < 0.9f) ? sk_vec3(1.0f, 0.0f, 0.0f) : sk_vec3(0.0f, 1.0f, 0.0f);
    sk_vec3_normalize(sk_vec3_cross(e, a), u);
    *v = sk_vec3_cross(e, *u);
}

typedef enum { ARMS_DOWN = 0, A_POSE = 1, T_POSE = 2 } arms_t;

static const char *arms_name[3] = {"arms down", "A-pose", "T-pose"};

/* truth: model scaled to h, standing at (x, y) facing yaw; cloud of 3 markers per segment */
static float XYZ[3 * SK_MAX_OBS];

static uint32_t make_cloud(sk_model_t *scaled, float h, arms_t arms, float yaw, float x, float y, float noise_m,
                           sk_vec3_t *joints)
{
    const sk_model_t *m = sk_model_human();
    sk_pose_t pose;
    sk_frames_t f;
    uint32_t s, k, n = 0;
    float arm = (arms == ARMS_DOWN) ? 0.0f : (arms == A_POSE) ? 0.785398f : 1.5707963f;
    assert_int_equal(sk_model_scale(m, h, scaled), SK_OK);
    sk_pose_rest(scaled, &pose);
    pose.root_m.x += x;
    pose.root_m.y += y;
    pose.q[0] = sk_quat_from_axis_angle(sk_vec3(0.0f, 0.0f, 1.0f), yaw);
    pose.q[sk_model_find_segment(m, "l_upperarm")] = sk_quat_from_rotvec(sk_vec3(arm, 0.0f, 0.0f));
    pose.q[sk_model_find_segment(m, "r_upperarm")] = sk_quat_from_rotvec(sk_vec3(-arm, 0.0f, 0.0f));
    assert_int_equal(sk_fk(scaled, &pose, &f), SK_OK);
    assert_int_equal(sk_fk_joints(scaled, &f, joints), SK_OK);
    for (s = 0; s < scaled->n_segments; s++) {
        for (k = 0; k < 3; k++) {
            sk_vec3_t e, u, v, d, loc, z;
            float a = 0.7f * (float)s + 2.0943951f * (float)k;
            float tt = 0.3f + 0.2f * (float)k;
            sk_vec3_normalize(scaled->seg[s].end_m, &e);
            perp_basis(e, &u, &v);
            d = sk_vec3_add(sk_vec3_scale(u, cosf(a)), sk_vec3_scale(v, sinf(a)));
            loc = sk_vec3_add(sk_vec3_scale(scaled->seg[s].end_m, tt), sk_vec3_scale(d, scaled->seg[s].radius_m));
            z = sk_frames_point(&f, s, loc);
            XYZ[3 * n] = z.x + noise_m * nrand();
            XYZ[3 * n + 1] = z.y + noise_m * nrand();
            XYZ[3 * n + 2] = z.z + noise_m * nrand();
            n++;
        }
    }
    return n;
}

static void tpose_tracker(void)
{
    sk_params_t p;
    sk_params_default(&p);
    p.init_method = SK_INIT_TPOSE;
    assert_int_equal(sk_tracker_init(&T, &p, sk_model_human()), SK_OK);
}

/* starts of the given arm poses (first..last) at 3 heights x 4 headings x 3 places */
static void run_starts(int a_first, int a_last)
{
    static const float heights[3] = {1.5f, 1.7f, 1.9f};
    static const float yaws[4] = {0.0f, 1.0f, 2.6f, -2.0f};
    static const float places[3][2] = {{0.0f, 0.0f}, {1.5f, -0.7f}, {-2.2f, 1.3f}};
    int ai, hi, yi;
    int n = 0, n_fail = 0;
    double sum_mean = 0.0;
    float worst = 0.0f;
    for (ai = a_first; ai <= a_last; ai++) {
        for (hi = 0; hi < 3; hi++) {
            for (yi = 0; yi < 4; yi++) {
                sk_model_t scaled;
                sk_vec3_t jt[SK_MAX_JOINTS];
                sk_frame_t fr;
                sk_status_t st;
                float h = heights[hi];
                float mean = 0.0f;
                uint32_t k;
                const float *pl = places[(hi + yi) % 3];
                fr.n_obs = make_cloud(&scaled, h, (arms_t)ai, yaws[yi], pl[0], pl[1], 0.001f, jt);
                fr.xyz = XYZ;
                fr.t_us = 0;
                tpose_tracker();
                st = sk_tracker_step(&T, &fr, &R);
                n++;
                if (st != SK_OK) {
                    print_error("%s h %.2f yaw %.1f: declined (%s)\n", arms_name[ai], (double)h, (double)yaws[yi],
                                sk_status_str(st));
                    n_fail++;
                    continue;
                }
                assert_true((R.flags & SK_RF_INIT) != 0U);
                assert_true(R.pose_valid);
                for (k = 0; k < R.n_joints; k++) mean += sk_vec3_dist(jt[k], R.joints_m[k]);
                mean /= (float)R.n_joints;
                sum_mean += mean;
                if (mean > worst) worst = mean;
                if (!(mean <= 0.05f) || !(fabsf(T.model.height_m - h) <= 0.1f * h)) {
                    print_error("%s h %.2f yaw %.1f at (%.1f, %.1f): mean joint error %.1f cm, height %.2f m\n",
                                arms_name[ai], (double)h, (double)yaws[yi], (double)pl[0], (double)pl[1],
                                (double)(100.0f * mean), (double)T.model.height_m);
                    {
                        sk_vec3_t fx = sk_quat_rotate(R.pose.q[0], sk_vec3(1.0f, 0.0f, 0.0f));
                        print_error("   est yaw %.2f truth %.2f\n", (double)atan2f(fx.y, fx.x), (double)yaws[yi]);
                    }
                    n_fail++;
                    continue;
                }
                /* every marker of a clean standing cloud gets a label at the start */
                assert_int_equal(R.n_labeled, fr.n_obs);
                /* and the next frame (same cloud, 10 ms later) tracks */
                fr.t_us = 10000;
                assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_OK);
                assert_int_equal(R.n_labeled, fr.n_obs);
            }
        }
    }
    print_message("%d starts: mean joint error %.1f cm on average (declined count as 0), worst %.1f cm, %d failed\n", n,
                  100.0 * sum_mean / (double)n, (double)(100.0f * worst), n_fail);
    assert_int_equal(n_fail, 0);
    assert_true(sum_mean / (double)n <= 0.02);
}

static void test_standing_starts_t_a(void **state)
{
    (void)state;
    run_starts((int)A_POSE, (int)T_POSE);
}

/*
 * KNOWN BUG (sk_init_tpose.c, heading hypotheses): with the arms down the
 * cloud's horizontal principal axis need not be left-right (markers around
 * the trunk and the forward feet make the horizontal spread near-isotropic),
 * but the start tries only that axis and its opposite (yaw0, yaw0 + pi). 11
 * of these 12 arms-down starts come out 90 deg (or 0.2-0.4 rad) off in
 * heading with 5.5-19 cm mean joint error. Adding yaw0 +- pi/2 hypotheses
 * fixes the 90 deg cases but 0.2-0.4 rad errors remain (the ICP does not
 * turn the trunk). Set to 0 when fixed: the test then asserts.
 */
#define KNOWN_BUG_TPOSE_ARMS_DOWN_HEADING 0

static void test_standing_starts_arms_down(void **state)
{
    (void)state;
#if KNOWN_BUG_TPOSE_ARMS_DOWN_HEADING
    print_message("SKIP: known bug in sk_init_tpose.c: arms-down standing start gets the heading wrong\n");
    skip(); /* known bug: arms-down standing start gets the heading wrong (see above) */
#else
    run_starts((int)ARMS_DOWN, (int)ARMS_DOWN);
#endif
}

/* the subject's height given as a parameter is used as is */
static void test_given_height(void **state)
{
    sk_params_t p;
    sk_model_t scaled;
    sk_vec3_t jt[SK_MAX_JOINTS];
    sk_frame_t fr;
    (void)state;
    sk_params_default(&p);
    p.init_method = SK_INIT_TPOSE;
    p.height_m = 1.62f;
    assert_int_equal(sk_tracker_init(&T, &p, sk_model_human()), SK_OK);
    fr.n_obs = make_cloud(&scaled, 1.62f, A_POSE, 0.4f, 0.3f, 0.2f, 0.001f, jt);
    fr.xyz = XYZ;
    fr.t_us = 0;
    assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_OK);
    assert_float_equal(T.model.height_m, 1.62f, 1e-4f); /* float scaling only */
}

/* a ghost 12 cm under the lowest foot marker (a reflection in the floor)
 * must not set the floor: taken as the floor it makes the subject 7 % taller
 * (measured: 1.840 against 1.715 m). The ghost still pulls the fit as a
 * point (3 %: 1.766 m), so the bound is 5 %. */
static void test_floor_ghost(void **state)
{
    sk_model_t scaled;
    sk_vec3_t jt[SK_MAX_JOINTS];
    sk_frame_t fr;
    float h_clean, h_ghost;
    uint32_t n, j, lo = 0;
    (void)state;
    n = make_cloud(&scaled, 1.7f, A_POSE, 0.4f, 0.3f, 0.2f, 0.001f, jt);
    fr.n_obs = n;
    fr.xyz = XYZ;
    fr.t_us = 0;
    tpose_tracker();
    assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_OK);
    h_clean = T.model.height_m;
    for (j = 1; j < n; j++) {
        if (XYZ[3 * j + 2] < XYZ[3 * lo + 2]) lo = j;
    }
    XYZ[3 * n] = XYZ[3 * lo];
    XYZ[3 * n + 1] = XYZ[3 * lo + 1];
    XYZ[3 * n + 2] = XYZ[3 * lo + 2] - 0.12f;
    fr.n_obs = n + 1U;
    tpose_tracker();
    assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_OK);
    h_ghost = T.model.height_m;
    print_message("height clean %.3f m, with a ghost under the floor %.3f m\n", (double)h_clean, (double)h_ghost);
    assert_true(fabsf(h_ghost - h_clean) < 0.05f * h_clean);
}

static void test_declines(void **state)
{
    sk_frame_t fr;
    uint32_t k;
    int trial;
    (void)state;
    /* a random jumble of 50 points in a 2 m box: not a person */
    for (trial = 0; trial < 5; trial++) {
        tpose_tracker();
        for (k = 0; k < 50; k++) {
            XYZ[3 * k] = 2.0f * urand();
            XYZ[3 * k + 1] = 2.0f * urand();
            XYZ[3 * k + 2] = 2.0f * urand();
        }
        fr.n_obs = 50;
        fr.xyz = XYZ;
        fr.t_us = 0;
        assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_E_NOT_INITIALIZED);
        assert_false(R.pose_valid);
        assert_true((R.flags & SK_RF_INIT) == 0U);
        for (k = 0; k < 50; k++) assert_int_equal(R.label[k], SK_LABEL_NONE);
        assert_int_equal(T.count.init_failures, 1);
    }
    /* too few points: the first 5 of a standing cloud */
    {
        sk_model_t scaled;
        sk_vec3_t jt[SK_MAX_JOINTS];
        tpose_tracker();
        (void)make_cloud(&scaled, 1.75f, T_POSE, 0.0f, 0.0f, 0.0f, 0.001f, jt);
        fr.n_obs = 5;
        fr.xyz = XYZ;
        fr.t_us = 0;
        assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_E_NOT_INITIALIZED);
        assert_false(R.pose_valid);
    }
    /* an empty frame */
    tpose_tracker();
    fr.n_obs = 0;
    fr.xyz = NULL;
    fr.t_us = 0;
    assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_E_NOT_INITIALIZED);
    assert_true((R.flags & SK_RF_EMPTY) != 0U);
    /* all points in one place, and points on a flat line */
    for (k = 0; k < 40; k++) {
        XYZ[3 * k] = 1.0f;
        XYZ[3 * k + 1] = 1.0f;
        XYZ[3 * k + 2] = 1.0f;
    }
    fr.n_obs = 40;
    fr.xyz = XYZ;
    fr.t_us = 10000;
    assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_E_NOT_INITIALIZED);
    for (k = 0; k < 40; k++) {
        XYZ[3 * k] = 0.05f * (float)k;
        XYZ[3 * k + 1] = 0.0f;
        XYZ[3 * k + 2] = 0.0f;
    }
    fr.t_us = 20000;
    assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_E_NOT_INITIALIZED);
    /* after all that, a standing subject still initializes the same tracker */
    {
        sk_model_t scaled;
        sk_vec3_t jt[SK_MAX_JOINTS];
        fr.n_obs = make_cloud(&scaled, 1.8f, ARMS_DOWN, 0.5f, 0.0f, 0.0f, 0.001f, jt);
        fr.t_us = 30000;
        assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_OK);
        assert_true((R.flags & SK_RF_INIT) != 0U);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_standing_starts_t_a),
        cmocka_unit_test(test_standing_starts_arms_down),
        cmocka_unit_test(test_given_height),
        cmocka_unit_test(test_floor_ghost),
        cmocka_unit_test(test_declines),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
