/*
 * test_vec.c - sk_vec: vector algebra and the guards of normalization.
 * Tolerance 1e-6: single-precision results of O(1) values.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "skeltrack/sk_vec.h"

#define TOL 1e-6f

static void test_basic_ops(void **state)
{
    sk_vec3_t a = sk_vec3(1.0f, 2.0f, 3.0f);
    sk_vec3_t b = sk_vec3(-2.0f, 0.5f, 4.0f);
    sk_vec3_t c = sk_vec3_cross(a, b);
    (void)state;
    assert_float_equal(sk_vec3_dot(a, b), -2.0f + 1.0f + 12.0f, TOL);
    /* cross is orthogonal to both factors */
    assert_float_equal(sk_vec3_dot(c, a), 0.0f, 1e-5f);
    assert_float_equal(sk_vec3_dot(c, b), 0.0f, 1e-5f);
    assert_float_equal(c.x, 2.0f * 4.0f - 3.0f * 0.5f, TOL);
    assert_float_equal(sk_vec3_norm(sk_vec3(3.0f, 4.0f, 12.0f)), 13.0f, TOL);
    assert_float_equal(sk_vec3_dist(a, b), sqrtf(9.0f + 2.25f + 1.0f), TOL);
}

static void test_normalize_guards(void **state)
{
    sk_vec3_t u;
    (void)state;
    assert_int_equal(sk_vec3_normalize(sk_vec3(0.0f, 3.0f, 4.0f), &u), SK_OK);
    assert_float_equal(u.y, 0.6f, TOL);
    assert_float_equal(u.z, 0.8f, TOL);
    /* zero, NaN and Inf give SK_E_SINGULAR and still a unit vector */
    assert_int_equal(sk_vec3_normalize(sk_vec3(0.0f, 0.0f, 0.0f), &u), SK_E_SINGULAR);
    assert_float_equal(sk_vec3_norm(u), 1.0f, TOL);
    assert_int_equal(sk_vec3_normalize(sk_vec3(NAN, 1.0f, 0.0f), &u), SK_E_SINGULAR);
    assert_true(sk_vec3_isfinite(u));
    assert_int_equal(sk_vec3_normalize(sk_vec3(INFINITY, 1.0f, 0.0f), &u), SK_E_SINGULAR);
    assert_true(sk_vec3_isfinite(u));
    assert_int_equal(sk_vec3_normalize(sk_vec3(1.0f, 0.0f, 0.0f), NULL), SK_E_ARG);
    /* the norm of a NaN vector is 0, never NaN */
    assert_float_equal(sk_vec3_norm(sk_vec3(NAN, 0.0f, 0.0f)), 0.0f, 0.0f);
}

static void test_point_segment(void **state)
{
    float t = -1.0f;
    sk_vec3_t a = sk_vec3(0.0f, 0.0f, 0.0f);
    sk_vec3_t b = sk_vec3(0.0f, 0.0f, 2.0f);
    (void)state;
    assert_float_equal(sk_vec3_point_segment_dist(sk_vec3(1.0f, 0.0f, 1.0f), a, b, &t), 1.0f, TOL);
    assert_float_equal(t, 0.5f, TOL);
    assert_float_equal(sk_vec3_point_segment_dist(sk_vec3(0.0f, 0.0f, 5.0f), a, b, &t), 3.0f, TOL);
    assert_float_equal(t, 1.0f, TOL);
    assert_float_equal(sk_vec3_point_segment_dist(sk_vec3(0.0f, 0.0f, -1.0f), a, b, NULL), 1.0f, TOL);
    /* degenerate segment: distance to the point */
    assert_float_equal(sk_vec3_point_segment_dist(sk_vec3(0.0f, 3.0f, 4.0f), a, a, &t), 5.0f, TOL);
    assert_float_equal(t, 0.0f, 0.0f);
}

static void test_mat3(void **state)
{
    sk_mat3_t r = sk_mat3_identity();
    sk_mat3_t s;
    sk_vec3_t v = sk_vec3(1.0f, -2.0f, 0.5f);
    sk_vec3_t w;
    (void)state;
    r.m[0][1] = 2.0f;
    r.m[2][0] = -1.0f;
    w = sk_mat3_mulv(r, v);
    assert_float_equal(w.x, 1.0f - 4.0f, TOL);
    assert_float_equal(w.z, -1.0f + 0.5f, TOL);
    w = sk_mat3_tmulv(r, v);
    s = sk_mat3_transpose(r);
    {
        sk_vec3_t w2 = sk_mat3_mulv(s, v);
        assert_float_equal(w.x, w2.x, TOL);
        assert_float_equal(w.y, w2.y, TOL);
        assert_float_equal(w.z, w2.z, TOL);
    }
    s = sk_mat3_mul(r, sk_mat3_identity());
    assert_float_equal(s.m[0][1], 2.0f, TOL);
    /* skew(v) w == v x w */
    {
        sk_vec3_t a = sk_vec3(0.3f, -1.0f, 2.0f);
        sk_vec3_t c1 = sk_mat3_mulv(sk_mat3_skew(a), v);
        sk_vec3_t c2 = sk_vec3_cross(a, v);
        assert_float_equal(c1.x, c2.x, TOL);
        assert_float_equal(c1.y, c2.y, TOL);
        assert_float_equal(c1.z, c2.z, TOL);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_basic_ops),
        cmocka_unit_test(test_normalize_guards),
        cmocka_unit_test(test_point_segment),
        cmocka_unit_test(test_mat3),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
