/*
 * test_assign.c - the Hungarian solver against brute force on small random
 * rectangular problems, ties, gating semantics and bad input.
 * Tolerance 1e-4 on summed costs of O(1) values.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "skeltrack/sk_assign.h"

static sk_assign_work_t W;
static uint32_t rng = 4242U;
static float urand(void)
{
    rng = rng * 1664525U + 1013904223U;
    return (float)(rng >> 8) / 16777216.0f;
}

/* best total cost over all matchings of size min(n, m), by brute force */
static float brute(const float *c, int n, int m, int row, unsigned used)
{
    float best = 1e30f;
    int j;
    if (row == n) return 0.0f;
    if (n > m) { /* more rows than columns: rows may stay unmatched */
        int unmatched_left = n - m;
        int matched = __builtin_popcount(used);
        int rows_left = n - row;
        if (rows_left > m - matched) {
            /* this row may be skipped */
            float s = brute(c, n, m, row + 1, used);
            if (s < best) best = s;
        }
        (void)unmatched_left;
    }
    for (j = 0; j < m; j++) {
        if (!(used & (1u << j))) {
            float s = c[row * m + j] + brute(c, n, m, row + 1, used | (1u << j));
            if (s < best) best = s;
        }
    }
    return best;
}

static void test_against_brute_force(void **state)
{
    int trial;
    (void)state;
    for (trial = 0; trial < 300; trial++) {
        int n = 1 + (int)(urand() * 6.0f);
        int m = 1 + (int)(urand() * 6.0f);
        float c[36];
        int16_t r2c[8];
        float total = 0.0f;
        int i, k = n < m ? n : m, matched = 0;
        unsigned seen = 0;
        for (i = 0; i < n * m; i++) c[i] = (trial % 3 == 0) ? (float)(int)(urand() * 4.0f) : urand();
        assert_int_equal(sk_assign_solve(c, (uint32_t)n, (uint32_t)m, r2c, &W), SK_OK);
        for (i = 0; i < n; i++) {
            if (r2c[i] >= 0) {
                assert_true(r2c[i] < m);
                assert_false(seen & (1u << r2c[i])); /* one-to-one */
                seen |= 1u << r2c[i];
                total += c[i * m + r2c[i]];
                matched++;
            }
        }
        assert_int_equal(matched, k);
        assert_float_equal(total, brute(c, n, m, 0, 0), 1e-4f);
    }
}

static void test_deterministic_ties(void **state)
{
    float c[9] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
    int16_t a[3], b[3];
    (void)state;
    assert_int_equal(sk_assign_solve(c, 3, 3, a, &W), SK_OK);
    assert_int_equal(sk_assign_solve(c, 3, 3, b, &W), SK_OK);
    assert_memory_equal(a, b, sizeof a);
}

static void test_gating_by_truncation(void **state)
{
    /* marker 0 near obs 1; marker 1 far from everything (gate 1.0) */
    float g = 1.0f;
    float c[2 * 3] = {0.5f, 0.01f, 0.9f, g, g, g};
    int16_t r2c[2];
    (void)state;
    assert_int_equal(sk_assign_solve(c, 2, 3, r2c, &W), SK_OK);
    assert_int_equal(r2c[0], 1);
    assert_true(r2c[1] >= 0 && c[3 + r2c[1]] >= g); /* at the gate: dropped by the caller */
}

static void test_bad_input(void **state)
{
    float c[4] = {0.0f, NAN, 1.0f, 2.0f};
    float neg[4] = {0.0f, -1.0f, 1.0f, 2.0f};
    int16_t r2c[2] = {5, 5};
    (void)state;
    assert_int_equal(sk_assign_solve(c, 2, 2, r2c, &W), SK_E_NONFINITE);
    assert_int_equal(r2c[0], -1);
    assert_int_equal(sk_assign_solve(neg, 2, 2, r2c, &W), SK_E_NONFINITE);
    assert_int_equal(sk_assign_solve(NULL, 2, 2, r2c, &W), SK_E_ARG);
    assert_int_equal(sk_assign_solve(c, SK_ASSIGN_MAX + 1U, 2, r2c, &W), SK_E_DIM);
    assert_int_equal(sk_assign_solve(c, 0, 2, r2c, &W), SK_OK);
}

static void test_full_size(void **state)
{
    /* SK_MAX_MARKERS x SK_MAX_OBS with a planted optimum on a shifted diagonal */
    static float c[SK_MAX_MARKERS * SK_MAX_OBS];
    static int16_t r2c[SK_MAX_MARKERS];
    uint32_t i, j;
    (void)state;
    for (i = 0; i < SK_MAX_MARKERS; i++)
        for (j = 0; j < SK_MAX_OBS; j++)
            c[i * SK_MAX_OBS + j] = (j == (i * 7U + 3U) % SK_MAX_OBS) ? 0.0f : 0.5f + urand();
    assert_int_equal(sk_assign_solve(c, SK_MAX_MARKERS, SK_MAX_OBS, r2c, &W), SK_OK);
    for (i = 0; i < SK_MAX_MARKERS; i++) assert_int_equal(r2c[i], (int)((i * 7U + 3U) % SK_MAX_OBS));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_against_brute_force), cmocka_unit_test(test_deterministic_ties),
        cmocka_unit_test(test_gating_by_truncation), cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_full_size),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
