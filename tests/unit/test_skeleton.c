/*
 * test_skeleton.c - models (built-in sheep and human), validation, scaling
 * and forward kinematics.
 * Tolerances: 1e-5 m for FK of the rest pose (a few additions of O(1)
 * numbers), 1e-4 m after random rotations.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "skeltrack/sk_skeleton.h"

static uint32_t rng = 99U;
static float urand(void)
{
    rng = rng * 1664525U + 1013904223U;
    return (float)(rng >> 8) / 16777216.0f - 0.5f;
}

static void rest_joints(const sk_model_t *m, sk_vec3_t *j)
{
    sk_pose_t p;
    sk_frames_t f;
    sk_pose_rest(m, &p);
    assert_int_equal(sk_fk(m, &p, &f), SK_OK);
    assert_int_equal(sk_fk_joints(m, &f, j), SK_OK);
}

static sk_vec3_t joint(const sk_model_t *m, const sk_vec3_t *j, const char *name)
{
    int32_t i = sk_model_find_joint(m, name);
    assert_true(i >= 0);
    return j[i];
}

static void test_sheep(void **state)
{
    const sk_model_t *m = sk_model_sheep();
    sk_vec3_t j[SK_MAX_JOINTS];
    const char *hooves[] = {"lf_hoof", "rf_hoof", "lh_hoof", "rh_hoof"};
    size_t i;
    (void)state;
    assert_non_null(m);
    assert_int_equal(sk_model_validate(m), SK_OK);
    assert_int_equal(m->n_segments, 17);
    assert_int_equal(3 + 3 * m->n_segments, 54);
    assert_int_equal(m->body, SK_BODY_QUADRUPED);
    rest_joints(m, j);
    for (i = 0; i < 4; i++) {
        sk_vec3_t h = joint(m, j, hooves[i]);
        assert_float_equal(h.z, 0.0f, 1e-5f); /* stands on the floor */
    }
    /* head forward of the trunk, fore legs forward of hind legs, left is +y */
    assert_true(joint(m, j, "head_end").x > joint(m, j, "lf_shoulder").x);
    assert_true(joint(m, j, "lf_hoof").x > joint(m, j, "lh_hoof").x + 0.3f);
    assert_true(joint(m, j, "lf_hoof").y > 0.0f && joint(m, j, "rf_hoof").y < 0.0f);
    assert_non_null(sk_model_builtin("sheep"));
    assert_null(sk_model_builtin("goat"));
}

static void test_human(void **state)
{
    const sk_model_t *m = sk_model_human();
    sk_vec3_t j[SK_MAX_JOINTS];
    const char *need[] = {"head_end", "l_wrist", "r_wrist", "l_ankle", "r_ankle"};
    size_t i;
    (void)state;
    assert_int_equal(sk_model_validate(m), SK_OK);
    assert_int_equal(m->n_segments, 17);
    rest_joints(m, j);
    for (i = 0; i < 5; i++) assert_true(sk_model_find_joint(m, need[i]) >= 0);
    assert_float_equal(joint(m, j, "head_end").z, m->height_m, 1e-5f);
    assert_float_equal(joint(m, j, "l_toe").z, 0.0f, 1e-5f);
    /* Drillis & Contini: knee at 0.285 H, shoulder at 0.818 H */
    assert_float_equal(joint(m, j, "l_knee").z, 0.285f * m->height_m, 2e-3f);
    assert_float_equal(joint(m, j, "l_shoulder").z, 0.818f * m->height_m, 2e-3f);
}

static void test_scale(void **state)
{
    sk_model_t s;
    sk_vec3_t j0[SK_MAX_JOINTS], j1[SK_MAX_JOINTS];
    uint32_t i;
    (void)state;
    assert_int_equal(sk_model_scale(sk_model_human(), 1.50f, &s), SK_OK);
    assert_int_equal(sk_model_validate(&s), SK_OK);
    rest_joints(sk_model_human(), j0);
    rest_joints(&s, j1);
    for (i = 0; i < s.n_joints; i++) {
        assert_float_equal(j1[i].z, j0[i].z * (1.50f / 1.75f), 1e-5f);
        assert_float_equal(j1[i].y, j0[i].y * (1.50f / 1.75f), 1e-5f);
    }
    assert_int_equal(sk_model_scale(sk_model_human(), 0.0f, &s), SK_E_ARG);
    assert_int_equal(sk_model_scale(sk_model_human(), NAN, &s), SK_E_ARG);
    assert_int_equal(sk_model_scale(NULL, 1.0f, &s), SK_E_ARG);
    /* in place */
    s = *sk_model_sheep();
    assert_int_equal(sk_model_scale(&s, 0.35f, &s), SK_OK);
    assert_float_equal(s.seg[0].offset_m.z, 0.28f, 1e-5f);
}

static void test_validate_rejects(void **state)
{
    sk_model_t m;
    (void)state;
    m = *sk_model_sheep();
    m.seg[5].parent = 7; /* child before parent */
    assert_int_equal(sk_model_validate(&m), SK_E_FORMAT);
    m = *sk_model_sheep();
    m.seg[3].radius_m = NAN;
    assert_int_equal(sk_model_validate(&m), SK_E_FORMAT);
    m = *sk_model_sheep();
    m.n_segments = SK_MAX_SEGMENTS + 1U;
    assert_int_equal(sk_model_validate(&m), SK_E_CAPACITY);
    m = *sk_model_sheep();
    memset(m.seg[2].name, 'a', SK_NAME_LEN); /* no terminator */
    assert_int_equal(sk_model_validate(&m), SK_E_FORMAT);
    m = *sk_model_sheep();
    strcpy(m.seg[4].name, "neck"); /* duplicate name */
    assert_int_equal(sk_model_validate(&m), SK_E_FORMAT);
    m = *sk_model_sheep();
    m.joint[3].segment = 40;
    assert_int_equal(sk_model_validate(&m), SK_E_FORMAT);
    m = *sk_model_sheep();
    m.seg[6].lim_lo_rad.y = 1.0f;
    m.seg[6].lim_hi_rad.y = -1.0f;
    assert_int_equal(sk_model_validate(&m), SK_E_FORMAT);
    assert_int_equal(sk_model_validate(NULL), SK_E_ARG);
}

/* FK of a random pose equals composing rotations by hand along the chain. */
static void test_fk_chain(void **state)
{
    const sk_model_t *m = sk_model_sheep();
    sk_pose_t p;
    sk_frames_t f;
    int trial;
    (void)state;
    for (trial = 0; trial < 50; trial++) {
        uint32_t s;
        sk_pose_rest(m, &p);
        p.root_m = sk_vec3(urand(), urand(), 0.5f + urand());
        for (s = 0; s < m->n_segments; s++)
            p.q[s] = sk_quat_from_rotvec(sk_vec3(urand(), urand(), urand()));
        assert_int_equal(sk_fk(m, &p, &f), SK_OK);
        /* walk the left fore leg: pelvis -> lumbar -> thoracic -> lf_upper -> lf_lower -> lf_foot */
        {
            const int chain[] = {0, 1, 2, 5, 6, 7};
            sk_quat_t r = sk_quat_identity();
            sk_vec3_t pos = p.root_m;
            size_t c;
            for (c = 0; c < 6; c++) {
                int sg = chain[c];
                if (c > 0) pos = sk_vec3_add(pos, sk_quat_rotate(r, m->seg[sg].offset_m));
                r = sk_quat_mul(r, p.q[sg]);
                assert_float_equal(f.pos_m[sg].x, pos.x, 1e-4f);
                assert_float_equal(f.pos_m[sg].y, pos.y, 1e-4f);
                assert_float_equal(f.pos_m[sg].z, pos.z, 1e-4f);
            }
            /* bone lengths are kept */
            {
                sk_vec3_t b, e;
                sk_frames_bone(m, &f, 7, &b, &e);
                assert_float_equal(sk_vec3_dist(b, e), sk_vec3_norm(m->seg[7].end_m), 1e-5f);
            }
        }
    }
}

static void test_fk_bad_pose(void **state)
{
    const sk_model_t *m = sk_model_human();
    sk_pose_t p;
    sk_frames_t f;
    uint32_t s;
    (void)state;
    sk_pose_rest(m, &p);
    p.q[3].w = NAN;
    assert_int_equal(sk_fk(m, &p, &f), SK_E_NONFINITE);
    for (s = 0; s < m->n_segments; s++) assert_true(isfinite(f.pos_m[s].x) && isfinite(f.rot[s].w));
    sk_pose_rest(m, &p);
    p.q[5].w = 0.0f; /* zero quaternion */
    assert_int_equal(sk_fk(m, &p, &f), SK_E_SINGULAR);
    sk_pose_rest(m, &p);
    p.root_m.x = INFINITY;
    assert_int_equal(sk_fk(m, &p, &f), SK_E_NONFINITE);
    assert_true(isfinite(f.pos_m[0].x));
    assert_int_equal(sk_fk(NULL, &p, &f), SK_E_ARG);
}

static void test_clamp(void **state)
{
    const sk_model_t *m = sk_model_sheep();
    int32_t knee = sk_model_find_segment(m, "lh_lower");
    sk_vec3_t rv = sk_vec3(0.0f, -1.5f, 0.0f); /* stifle far past its extension limit */
    float ex;
    (void)state;
    assert_true(knee > 0);
    ex = sk_model_clamp_rotvec(m, (uint32_t)knee, &rv);
    assert_true(ex > 0.9f);
    assert_float_equal(rv.y, m->seg[knee].lim_lo_rad.y, 1e-6f);
    /* root is free: nothing clamped */
    rv = sk_vec3(3.0f, -3.0f, 3.0f);
    assert_float_equal(sk_model_clamp_rotvec(m, 0, &rv), 0.0f, 0.0f);
    /* left/right mirror of abduction limits */
    {
        int32_t l = sk_model_find_segment(m, "lf_upper");
        int32_t r = sk_model_find_segment(m, "rf_upper");
        assert_float_equal(m->seg[l].lim_hi_rad.x, -m->seg[r].lim_lo_rad.x, 1e-6f);
        assert_true(m->seg[l].lim_hi_rad.x > m->seg[r].lim_hi_rad.x); /* not symmetric: mirrored */
    }
    /* the human's limbs are free (docs/models.md), its spine is not */
    {
        const sk_model_t *h = sk_model_human();
        sk_vec3_t big = sk_vec3(2.0f, -2.0f, 2.0f);
        assert_float_equal(sk_model_clamp_rotvec(h, (uint32_t)sk_model_find_segment(h, "l_shank"), &big), 0.0f, 0.0f);
        big = sk_vec3(2.0f, -2.0f, 2.0f);
        assert_true(sk_model_clamp_rotvec(h, (uint32_t)sk_model_find_segment(h, "abdomen"), &big) > 1.0f);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sheep),        cmocka_unit_test(test_human),
        cmocka_unit_test(test_scale),        cmocka_unit_test(test_validate_rejects),
        cmocka_unit_test(test_fk_chain),     cmocka_unit_test(test_fk_bad_pose),
        cmocka_unit_test(test_clamp),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
