/*
 * test_linalg.c - Cholesky on SPD systems up to SK_MAX_DOF, its failure
 * statuses, and the symmetric 3x3 eigen-solver.
 * Tolerance: relative residual 1e-3 for n = SK_MAX_DOF in float (a
 * diagonally dominant system keeps the condition number small).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "skeltrack/sk_linalg.h"

#define N SK_MAX_DOF

static float A[N * N];
static float F[N * N + 4]; /* + canary */
static float X[N + 4];
static float B[N];

static uint32_t rng = 777U;
static float urand(void)
{
    rng = rng * 1664525U + 1013904223U;
    return (float)(rng >> 8) / 16777216.0f - 0.5f;
}

/* A = J^T J + n I, SPD */
static void make_spd(size_t n)
{
    size_t i, j, k;
    static float J[N * N];
    for (i = 0; i < n * n; i++) J[i] = urand();
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            float s = 0.0f;
            for (k = 0; k < n; k++) s += J[k * n + i] * J[k * n + j];
            A[i * n + j] = s + ((i == j) ? (float)n * 0.1f : 0.0f);
        }
}

static void test_solve_sizes(void **state)
{
    size_t sizes[] = {1, 2, 3, 10, 54, N};
    size_t si;
    (void)state;
    for (si = 0; si < sizeof sizes / sizeof sizes[0]; si++) {
        size_t n = sizes[si], i, j;
        float worst = 0.0f, bnorm = 0.0f;
        make_spd(n);
        for (i = 0; i < n; i++) B[i] = urand();
        memcpy(F, A, n * n * sizeof(float));
        F[n * n] = 12345.0f; /* canary after the matrix */
        X[n] = -777.0f;      /* canary after the solution */
        assert_int_equal(sk_linalg_spd_solve(F, n, B, X), SK_OK);
        assert_float_equal(F[n * n], 12345.0f, 0.0f);
        assert_float_equal(X[n], -777.0f, 0.0f);
        for (i = 0; i < n; i++) {
            float r = -B[i];
            for (j = 0; j < n; j++) r += A[i * n + j] * X[j];
            if (fabsf(r) > worst) worst = fabsf(r);
            if (fabsf(B[i]) > bnorm) bnorm = fabsf(B[i]);
        }
        assert_true(worst <= 1e-3f * (bnorm + 1.0f));
    }
}

static void test_in_place_rhs(void **state)
{
    float a[4] = {4.0f, 2.0f, 2.0f, 3.0f};
    float bx[2] = {2.0f, 1.0f};
    (void)state;
    /* x = A^-1 b: det 8; x = (3*2-2*1, -2*2+4*1)/8 = (0.5, 0) */
    assert_int_equal(sk_linalg_spd_solve(a, 2, bx, bx), SK_OK);
    assert_float_equal(bx[0], 0.5f, 1e-6f);
    assert_float_equal(bx[1], 0.0f, 1e-6f);
}

static void test_failures(void **state)
{
    float a[4] = {1.0f, 2.0f, 2.0f, 1.0f}; /* indefinite */
    float z[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    float nanm[4] = {NAN, 0.0f, 0.0f, 1.0f};
    float b[2] = {1.0f, 1.0f};
    float x[2];
    (void)state;
    assert_int_equal(sk_linalg_spd_solve(a, 2, b, x), SK_E_SINGULAR);
    assert_int_equal(sk_linalg_spd_solve(z, 2, b, x), SK_E_SINGULAR);
    assert_int_equal(sk_linalg_spd_solve(nanm, 2, b, x), SK_E_SINGULAR);
    assert_int_equal(sk_linalg_spd_solve(NULL, 2, b, x), SK_E_ARG);
    assert_int_equal(sk_linalg_spd_solve(a, 0, b, x), SK_E_DIM);
    assert_int_equal(sk_chol_factor(a, (size_t)N + 1U), SK_E_DIM);
    assert_int_equal(sk_chol_solve(a, 2, NULL, x), SK_E_ARG);
}

static void test_eig3(void **state)
{
    /* rotate diag(5, 2, 1) by a known rotation and recover it */
    float R[9] = {0.36f, 0.48f, -0.8f, -0.8f, 0.6f, 0.0f, 0.48f, 0.64f, 0.6f};
    float D[3] = {5.0f, 2.0f, 1.0f};
    float a[9], ev[3], V[9];
    int i, j, k;
    (void)state;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            float s = 0.0f;
            for (k = 0; k < 3; k++) s += R[i * 3 + k] * D[k] * R[j * 3 + k];
            a[i * 3 + j] = s;
        }
    assert_int_equal(sk_linalg_eig_sym3(a, ev, V), SK_OK);
    assert_float_equal(ev[0], 5.0f, 1e-4f);
    assert_float_equal(ev[1], 2.0f, 1e-4f);
    assert_float_equal(ev[2], 1.0f, 1e-4f);
    /* first eigenvector parallel to R's first column */
    {
        float d = V[0] * R[0] + V[3] * R[3] + V[6] * R[6];
        assert_float_equal(fabsf(d), 1.0f, 1e-4f);
    }
    a[4] = NAN;
    assert_int_equal(sk_linalg_eig_sym3(a, ev, V), SK_E_NONFINITE);
    assert_int_equal(sk_linalg_eig_sym3(NULL, ev, V), SK_E_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_solve_sizes),
        cmocka_unit_test(test_in_place_rhs),
        cmocka_unit_test(test_failures),
        cmocka_unit_test(test_eig3),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
