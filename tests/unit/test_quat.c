/*
 * test_quat.c - sk_quat: composition, conversions and degenerate inputs.
 * Tolerance 2e-5 for rotated unit vectors (a few float roundings).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "skeltrack/sk_quat.h"

#define TOL 2e-5f

static uint32_t rng = 12345U;
static float urand(void)
{
    rng = rng * 1664525U + 1013904223U;
    return (float)(rng >> 8) / 16777216.0f;
}

static sk_quat_t rand_quat(void)
{
    sk_vec3_t rv = sk_vec3(urand() * 4.0f - 2.0f, urand() * 4.0f - 2.0f, urand() * 4.0f - 2.0f);
    return sk_quat_from_rotvec(rv);
}

static void assert_vec_near(sk_vec3_t a, sk_vec3_t b, float tol)
{
    assert_float_equal(a.x, b.x, tol);
    assert_float_equal(a.y, b.y, tol);
    assert_float_equal(a.z, b.z, tol);
}

static void test_axis_rotations(void **state)
{
    sk_quat_t qz = sk_quat_from_axis_angle(sk_vec3(0.0f, 0.0f, 1.0f), 1.5707963f);
    sk_quat_t qy = sk_quat_from_axis_angle(sk_vec3(0.0f, 2.0f, 0.0f), 1.5707963f);
    (void)state;
    assert_vec_near(sk_quat_rotate(qz, sk_vec3(1.0f, 0.0f, 0.0f)), sk_vec3(0.0f, 1.0f, 0.0f), TOL);
    /* +y rotation takes a bone pointing down (-z) toward -x: the convention
     * the models' joint limits rely on */
    assert_vec_near(sk_quat_rotate(qy, sk_vec3(0.0f, 0.0f, -1.0f)), sk_vec3(-1.0f, 0.0f, 0.0f), TOL);
    /* degenerate axis gives the identity */
    {
        sk_quat_t q = sk_quat_from_axis_angle(sk_vec3(0.0f, 0.0f, 0.0f), 1.0f);
        assert_float_equal(q.w, 1.0f, 0.0f);
    }
}

static void test_mul_matches_matrices(void **state)
{
    int i;
    (void)state;
    for (i = 0; i < 200; i++) {
        sk_quat_t a = rand_quat();
        sk_quat_t b = rand_quat();
        sk_vec3_t v = sk_vec3(urand() - 0.5f, urand() - 0.5f, urand() - 0.5f);
        sk_vec3_t r1 = sk_quat_rotate(sk_quat_mul(a, b), v);
        sk_vec3_t r2 = sk_quat_rotate(a, sk_quat_rotate(b, v));
        sk_vec3_t r3 = sk_mat3_mulv(sk_mat3_mul(sk_quat_to_mat3(a), sk_quat_to_mat3(b)), v);
        assert_vec_near(r1, r2, TOL);
        assert_vec_near(r1, r3, TOL);
    }
}

static void test_conversions_roundtrip(void **state)
{
    int i;
    (void)state;
    for (i = 0; i < 500; i++) {
        sk_quat_t q = rand_quat();
        sk_quat_t q2 = sk_quat_from_mat3(sk_quat_to_mat3(q));
        sk_quat_t q3 = sk_quat_from_rotvec(sk_quat_to_rotvec(q));
        assert_true(sk_quat_angle(q, q2) < 1e-3f);
        assert_true(sk_quat_angle(q, q3) < 1e-3f);
        assert_float_equal(sk_quat_dot(q2, q2), 1.0f, 1e-5f);
    }
    /* rotation vector of a half turn has length pi */
    {
        sk_quat_t h = sk_quat_from_axis_angle(sk_vec3(1.0f, 1.0f, 0.0f), 3.14159265f);
        assert_float_equal(sk_vec3_norm(sk_quat_to_rotvec(h)), 3.14159265f, 1e-4f);
    }
}

static void test_normalize_guards(void **state)
{
    sk_quat_t q;
    sk_quat_t bad = {NAN, 0.0f, 0.0f, 0.0f};
    sk_quat_t zero = {0.0f, 0.0f, 0.0f, 0.0f};
    sk_quat_t neg = {-2.0f, 0.0f, 0.0f, 0.0f};
    (void)state;
    assert_int_equal(sk_quat_normalize(bad, &q), SK_E_SINGULAR);
    assert_float_equal(q.w, 1.0f, 0.0f);
    assert_int_equal(sk_quat_normalize(zero, &q), SK_E_SINGULAR);
    assert_float_equal(q.w, 1.0f, 0.0f);
    assert_int_equal(sk_quat_normalize(neg, &q), SK_OK);
    assert_float_equal(q.w, 1.0f, TOL); /* sign fixed to w >= 0 */
    assert_int_equal(sk_quat_normalize(neg, NULL), SK_E_ARG);
    /* rotvec of NaN stays finite */
    {
        sk_quat_t r = sk_quat_from_rotvec(sk_vec3(NAN, 0.0f, 0.0f));
        assert_true(isfinite(r.w) && isfinite(r.x));
    }
}

static void test_from_to_and_slerp(void **state)
{
    int i;
    (void)state;
    for (i = 0; i < 200; i++) {
        sk_vec3_t a = sk_vec3(urand() - 0.5f, urand() - 0.5f, urand() - 0.5f);
        sk_vec3_t b = sk_vec3(urand() - 0.5f, urand() - 0.5f, urand() - 0.5f);
        sk_vec3_t ua;
        sk_vec3_t ub;
        (void)sk_vec3_normalize(a, &ua);
        (void)sk_vec3_normalize(b, &ub);
        assert_vec_near(sk_quat_rotate(sk_quat_from_to(a, b), ua), ub, 1e-4f);
    }
    /* opposite directions */
    assert_vec_near(sk_quat_rotate(sk_quat_from_to(sk_vec3(0.0f, 0.0f, 1.0f), sk_vec3(0.0f, 0.0f, -1.0f)),
                                   sk_vec3(0.0f, 0.0f, 1.0f)),
                    sk_vec3(0.0f, 0.0f, -1.0f), 1e-4f);
    {
        sk_quat_t a = sk_quat_identity();
        sk_quat_t b = sk_quat_from_axis_angle(sk_vec3(0.0f, 0.0f, 1.0f), 1.0f);
        sk_quat_t m = sk_quat_slerp(a, b, 0.5f);
        assert_float_equal(sk_quat_angle(a, m), 0.5f, 1e-4f);
        assert_float_equal(sk_quat_angle(sk_quat_slerp(a, b, 1.0f), b), 0.0f, 1e-3f);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_axis_rotations),
        cmocka_unit_test(test_mul_matches_matrices),
        cmocka_unit_test(test_conversions_roundtrip),
        cmocka_unit_test(test_normalize_guards),
        cmocka_unit_test(test_from_to_and_slerp),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
