/*
 * test_solve.c - pose optimization: recovers a known pose from exact marker
 * positions, respects joint limits, holds unobserved segments, survives bad
 * input. Tolerances: 1 mm on joints when every segment carries 2+ markers
 * (float LM converges to ~1e-5 m); looser where the problem is ill-posed.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "skeltrack/sk_solve.h"

static sk_solve_work_t W;
static uint32_t rng = 31337U;
static float urand(void)
{
    rng = rng * 1664525U + 1013904223U;
    return (float)(rng >> 8) / 16777216.0f - 0.5f;
}

/* a random pose within the model's limits (half-range) */
static void random_pose(const sk_model_t *m, sk_pose_t *p, float amount)
{
    uint32_t s;
    sk_pose_rest(m, p);
    p->root_m = sk_vec3_add(p->root_m, sk_vec3(urand(), urand(), 0.2f * urand()));
    p->q[0] = sk_quat_from_rotvec(sk_vec3(0.3f * urand(), 0.3f * urand(), 6.0f * urand()));
    for (s = 1; s < m->n_segments; s++) {
        const sk_segment_t *g = &m->seg[s];
        sk_vec3_t rv = sk_vec3(0.5f * (g->lim_lo_rad.x + g->lim_hi_rad.x) + amount * urand() * (g->lim_hi_rad.x - g->lim_lo_rad.x),
                               0.5f * (g->lim_lo_rad.y + g->lim_hi_rad.y) + amount * urand() * (g->lim_hi_rad.y - g->lim_lo_rad.y),
                               0.5f * (g->lim_lo_rad.z + g->lim_hi_rad.z) + amount * urand() * (g->lim_hi_rad.z - g->lim_lo_rad.z));
        p->q[s] = sk_quat_from_rotvec(rv);
    }
}

static uint32_t make_targets(const sk_model_t *m, const sk_pose_t *truth, sk_target_t *tg, uint32_t per_seg, int skip_seg)
{
    sk_frames_t f;
    uint32_t s, k, n = 0;
    sk_fk(m, truth, &f);
    for (s = 0; s < m->n_segments; s++) {
        if ((int)s == skip_seg) continue;
        for (k = 0; k < per_seg; k++) {
            float t = 0.5f + urand();
            sk_vec3_t along = sk_vec3_scale(m->seg[s].end_m, t);
            sk_vec3_t off = sk_vec3(urand(), urand(), urand());
            sk_vec3_t u;
            sk_vec3_normalize(off, &u);
            tg[n].segment = s;
            tg[n].local_m = sk_vec3_add(along, sk_vec3_scale(u, m->seg[s].radius_m));
            tg[n].target_m = sk_frames_point(&f, s, tg[n].local_m);
            tg[n].weight = 1.0f;
            n++;
        }
    }
    return n;
}

static float max_joint_err(const sk_model_t *m, const sk_pose_t *a, const sk_pose_t *b)
{
    sk_frames_t fa, fb;
    sk_vec3_t ja[SK_MAX_JOINTS], jb[SK_MAX_JOINTS];
    float e = 0.0f;
    uint32_t i;
    sk_fk(m, a, &fa);
    sk_fk(m, b, &fb);
    sk_fk_joints(m, &fa, ja);
    sk_fk_joints(m, &fb, jb);
    for (i = 0; i < m->n_joints; i++) {
        float d = sk_vec3_dist(ja[i], jb[i]);
        if (d > e) e = d;
    }
    return e;
}

static void test_recovers_pose(void **state)
{
    const sk_model_t *models[2] = {sk_model_sheep(), sk_model_human()};
    sk_solve_params_t p;
    int mi, trial;
    (void)state;
    sk_solve_params_default(&p);
    p.max_iter = SK_SOLVE_MAX_ITER;
    for (mi = 0; mi < 2; mi++) {
        const sk_model_t *m = models[mi];
        for (trial = 0; trial < 10; trial++) {
            sk_pose_t truth, est;
            sk_target_t tg[SK_MAX_TARGETS];
            sk_solve_info_t info;
            uint32_t n;
            sk_status_t st;
            random_pose(m, &truth, 0.6f);
            n = make_targets(m, &truth, tg, 3, -1);
            /* start near the truth, as tracking does: 0.15 rad off per segment, 5 cm off at the root */
            est = truth;
            {
                uint32_t s;
                est.root_m = sk_vec3_add(est.root_m, sk_vec3(0.05f, -0.03f, 0.02f));
                for (s = 0; s < m->n_segments; s++)
                    est.q[s] = sk_quat_mul(sk_quat_from_rotvec(sk_vec3(0.3f * urand(), 0.3f * urand(), 0.3f * urand())), est.q[s]);
            }
            st = sk_solve_pose(m, &p, tg, n, NULL, &est, &W, &info);
            assert_true(st == SK_OK || st == SK_E_NOCONV);
            assert_true(info.cost_data < 1e-6f * (float)n);
            assert_true(max_joint_err(m, &truth, &est) < 1e-3f);
        }
    }
}

static void test_unobserved_segment_holds(void **state)
{
    const sk_model_t *m = sk_model_sheep();
    sk_solve_params_t p;
    sk_pose_t truth, est;
    sk_target_t tg[SK_MAX_TARGETS];
    uint32_t n;
    int32_t head = sk_model_find_segment(m, "head");
    (void)state;
    sk_solve_params_default(&p);
    random_pose(m, &truth, 0.3f);
    n = make_targets(m, &truth, tg, 3, head);
    est = truth;
    est.root_m.x += 0.01f;
    assert_true(sk_solve_pose(m, &p, tg, n, &truth, &est, &W, NULL) >= SK_E_NOCONV);
    /* the head had no marker: the prior keeps its local rotation */
    assert_true(sk_quat_angle(est.q[head], truth.q[head]) < 0.01f);
}

static void test_limits_respected(void **state)
{
    const sk_model_t *m = sk_model_human();
    sk_solve_params_t p;
    sk_pose_t truth, est;
    sk_target_t tg[SK_MAX_TARGETS];
    uint32_t n, i;
    int32_t shank = sk_model_find_segment(m, "l_shank");
    (void)state;
    sk_solve_params_default(&p);
    p.w_limit = 10.0f;
    p.max_iter = SK_SOLVE_MAX_ITER;
    sk_pose_rest(m, &truth);
    n = make_targets(m, &truth, tg, 2, -1);
    /* pull the shank markers 10 cm forward: a knee hyperextension */
    for (i = 0; i < n; i++)
        if ((int32_t)tg[i].segment == shank) tg[i].target_m.x += 0.10f;
    est = truth;
    (void)sk_solve_pose(m, &p, tg, n, NULL, &est, &W, NULL);
    {
        sk_vec3_t rv = sk_quat_to_rotvec(est.q[shank]);
        assert_true(rv.y > m->seg[shank].lim_lo_rad.y - 0.05f);
    }
    assert_true(sk_solve_limit_cost(m, &est) < 0.01f);
}

static void test_bad_input(void **state)
{
    const sk_model_t *m = sk_model_human();
    sk_solve_params_t p;
    sk_pose_t est;
    sk_target_t tg[2];
    (void)state;
    sk_solve_params_default(&p);
    sk_pose_rest(m, &est);
    memset(tg, 0, sizeof tg);
    tg[0].weight = 1.0f;
    tg[1].weight = 1.0f;
    tg[1].target_m.x = NAN;
    assert_int_equal(sk_solve_pose(m, &p, tg, 2, NULL, &est, &W, NULL), SK_E_NONFINITE);
    tg[1].target_m.x = 0.0f;
    tg[1].segment = 99;
    assert_int_equal(sk_solve_pose(m, &p, tg, 2, NULL, &est, &W, NULL), SK_E_DIM);
    assert_int_equal(sk_solve_pose(m, &p, tg, SK_MAX_TARGETS + 1U, NULL, &est, &W, NULL), SK_E_DIM);
    assert_int_equal(sk_solve_pose(NULL, &p, tg, 2, NULL, &est, &W, NULL), SK_E_ARG);
    est.q[2].x = INFINITY;
    tg[1].segment = 0;
    assert_int_equal(sk_solve_pose(m, &p, tg, 2, NULL, &est, &W, NULL), SK_E_NONFINITE);
    /* no targets and a prior: stays at the prior, finite */
    sk_pose_rest(m, &est);
    {
        sk_pose_t prior = est;
        assert_true(sk_solve_pose(m, &p, tg, 0, &prior, &est, &W, NULL) >= SK_E_NOCONV);
        assert_true(max_joint_err(m, &prior, &est) < 1e-4f);
    }
}

static void test_iteration_cap(void **state)
{
    const sk_model_t *m = sk_model_sheep();
    sk_solve_params_t p;
    sk_pose_t truth, est;
    sk_target_t tg[SK_MAX_TARGETS];
    sk_solve_info_t info;
    uint32_t n;
    (void)state;
    sk_solve_params_default(&p);
    p.max_iter = 1;
    random_pose(m, &truth, 0.5f);
    n = make_targets(m, &truth, tg, 2, -1);
    sk_pose_rest(m, &est);
    assert_int_equal(sk_solve_pose(m, &p, tg, n, NULL, &est, &W, &info), SK_E_NOCONV);
    assert_int_equal(info.iterations, 1);
}

/* The size information (sk_solve_scale_info) finds a model 4 % too large or
 * too small from one bent pose, with the pose marginalized: targets made on
 * the scaled model, local points held (u = NULL); and with the local points
 * the start frame would have given at the wrong size (u = each segment's
 * origin less the root's at the start, in its frame). First-order
 * Gauss-Newton: within 0.8 % of the 4 %. */
static void test_scale_info(void **state)
{
    const sk_model_t *models[2] = {sk_model_sheep(), sk_model_human()};
    static const float ks[2] = {1.04f, 0.96f};
    sk_solve_params_t p;
    int mi, ki, trial;
    (void)state;
    sk_solve_params_default(&p);
    p.max_iter = SK_SOLVE_MAX_ITER;
    for (mi = 0; mi < 2; mi++) {
        const sk_model_t *m = models[mi];
        for (ki = 0; ki < 2; ki++) {
            static sk_model_t big;
            assert_int_equal(sk_model_scale(m, ks[ki] * m->height_m, &big), SK_OK);
            for (trial = 0; trial < 4; trial++) {
                sk_pose_t truth, est, p0;
                sk_frames_t f0, fb0;
                sk_target_t tg[SK_MAX_TARGETS];
                sk_vec3_t u[SK_MAX_SEGMENTS];
                float info, grad, sg;
                uint32_t n, k, s;
                random_pose(m, &truth, 0.6f);
                /* held local points */
                n = make_targets(&big, &truth, tg, 3, -1);
                est = truth;
                assert_true(sk_solve_pose(m, &p, tg, n, NULL, &est, &W, NULL) != SK_E_ARG);
                assert_true(sk_solve_scale_info(m, &p, tg, n, NULL, &est, NULL, &W, &info, &grad));
                sg = -grad / info;
                assert_true(fabsf(sg - (ks[ki] - 1.0f)) < 0.008f);
                /* local points from a start in the rest pose at the wrong size */
                sk_pose_rest(m, &p0);
                sk_fk(m, &p0, &f0);
                sk_fk(&big, &p0, &fb0);
                for (s = 0; s < m->n_segments; s++)
                    u[s] = sk_mat3_tmulv(f0.rmat[s], sk_vec3_sub(f0.pos_m[s], f0.pos_m[0]));
                for (k = 0; k < n; k++) {
                    sk_vec3_t z0 = sk_frames_point(&fb0, tg[k].segment, tg[k].local_m);
                    tg[k].local_m = sk_mat3_tmulv(f0.rmat[tg[k].segment], sk_vec3_sub(z0, f0.pos_m[tg[k].segment]));
                }
                est = truth;
                assert_true(sk_solve_pose(m, &p, tg, n, NULL, &est, &W, NULL) != SK_E_ARG);
                assert_true(sk_solve_scale_info(m, &p, tg, n, NULL, &est, u, &W, &info, &grad));
                sg = -grad / info;
                assert_true(fabsf(sg - (ks[ki] - 1.0f)) < 0.008f);
                /* the held-offset estimate cannot see this error as well */
                if (trial == 0) {
                    float i2, g2;
                    assert_true(sk_solve_scale_info(m, &p, tg, n, NULL, &est, NULL, &W, &i2, &g2));
                    print_message("%s k %.2f: with u %.4f, held %.4f\n", m->name, (double)ks[ki], (double)sg,
                                  (double)(-g2 / i2));
                }
            }
        }
    }
    /* bad input: a non-finite target */
    {
        const sk_model_t *m = sk_model_human();
        sk_pose_t est;
        sk_target_t tg[SK_MAX_TARGETS];
        float info = 1.0f, grad = 1.0f;
        uint32_t n;
        random_pose(m, &est, 0.3f);
        n = make_targets(m, &est, tg, 2, -1);
        tg[3].target_m.x = NAN;
        assert_false(sk_solve_scale_info(m, &p, tg, n, NULL, &est, NULL, &W, &info, &grad));
        assert_true(info == 0.0f && grad == 0.0f);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_recovers_pose), cmocka_unit_test(test_unobserved_segment_holds),
        cmocka_unit_test(test_limits_respected), cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_iteration_cap), cmocka_unit_test(test_scale_info),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
