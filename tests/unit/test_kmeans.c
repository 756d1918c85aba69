/*
 * test_kmeans.c - sk_kmeans: planted clusters are found, the result is
 * deterministic (bit-identical on a second run and independent of nothing
 * but the input), the iteration cap reports SK_E_NOCONV with a usable
 * clustering, and bad input is rejected without touching the outputs;
 * the seeded variant (caller-given initial centres) does the same.
 *
 * Tolerance: planted clusters have 5 mm spread 0.3 m apart; centres within
 * 1 cm of the planted centres.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "skeltrack/sk_kmeans.h"

static uint32_t rng = 777U;
static float urand(void)
{
    rng = rng * 1664525U + 1013904223U;
    return (float)(rng >> 8) / 16777216.0f;
}

static sk_vec3_t P[SK_MAX_OBS];
static uint8_t A[SK_MAX_OBS + 4];

static const sk_vec3_t planted[4] = {{0.2f, 0.1f, 0.1f}, {0.2f, -0.1f, 0.1f}, {-0.25f, 0.1f, 0.15f},
                                     {-0.25f, -0.12f, 0.1f}};

static uint32_t make_planted(uint32_t per)
{
    uint32_t c, i, n = 0;
    for (i = 0; i < per; i++) {
        for (c = 0; c < 4; c++) {
            P[n++] = sk_vec3(planted[c].x + 0.01f * (urand() - 0.5f), planted[c].y + 0.01f * (urand() - 0.5f),
                             planted[c].z + 0.2f * (urand() - 0.5f));
        }
    }
    return n;
}

static void test_planted(void **state)
{
    sk_kmeans_result_t r;
    uint32_t n = make_planted(6), c, d;
    (void)state;
    assert_int_equal(sk_kmeans(P, n, 4U, sk_vec3(1.0f, 1.0f, 0.25f), SK_KMEANS_MAX_ITER, A, &r), SK_OK);
    assert_int_equal(r.k, 4);
    for (c = 0; c < 4; c++) {
        float best = 1.0e9f;
        assert_int_equal(r.count[c], 6);
        for (d = 0; d < 4; d++) {
            float dx = r.centre[c].x - planted[d].x, dy = r.centre[c].y - planted[d].y;
            float e = sqrtf(dx * dx + dy * dy);
            best = e < best ? e : best;
        }
        assert_true(best < 0.01f);
    }
    /* points of one planted cluster share a label */
    for (c = 0; c < n; c++) assert_int_equal(A[c], A[c % 4]);
}

static void test_deterministic(void **state)
{
    sk_kmeans_result_t r1, r2;
    uint8_t a2[SK_MAX_OBS];
    uint32_t n = make_planted(5);
    (void)state;
    assert_int_equal(sk_kmeans(P, n, 5U, sk_vec3(1.0f, 1.0f, 1.0f), 20U, A, &r1), SK_OK);
    assert_int_equal(sk_kmeans(P, n, 5U, sk_vec3(1.0f, 1.0f, 1.0f), 20U, a2, &r2), SK_OK);
    assert_memory_equal(A, a2, n);
    assert_memory_equal(r1.centre, r2.centre, sizeof r1.centre[0] * 5U);
    assert_int_equal(r1.iterations, r2.iterations);
}

static void test_identical_points_and_k1(void **state)
{
    sk_kmeans_result_t r;
    uint32_t i;
    (void)state;
    for (i = 0; i < 10; i++) P[i] = sk_vec3(1.0f, 2.0f, 3.0f);
    /* more clusters than distinct points: every cluster still non-empty */
    assert_true(sk_kmeans(P, 10U, 4U, sk_vec3(1.0f, 1.0f, 1.0f), 10U, A, &r) >= SK_E_NOCONV);
    for (i = 0; i < 4; i++) assert_true(r.count[i] >= 1U);
    assert_int_equal(sk_kmeans(P, 10U, 1U, sk_vec3(1.0f, 1.0f, 1.0f), 10U, A, &r), SK_OK);
    assert_int_equal(r.count[0], 10);
    assert_float_equal(r.centre[0].y, 2.0f, 1e-6f);
}

static void test_cap(void **state)
{
    sk_kmeans_result_t r;
    uint32_t n = 60, i, total = 0;
    (void)state;
    for (i = 0; i < n; i++) P[i] = sk_vec3(urand(), urand(), urand());
    /* one iteration on a uniform cloud cannot settle */
    assert_int_equal(sk_kmeans(P, n, 8U, sk_vec3(1.0f, 1.0f, 1.0f), 1U, A, &r), SK_E_NOCONV);
    assert_int_equal(r.iterations, 1);
    for (i = 0; i < 8; i++) total += r.count[i];
    assert_int_equal(total, n);
    for (i = 0; i < n; i++) assert_true(A[i] < 8U);
}

static void test_bad_input(void **state)
{
    sk_kmeans_result_t r;
    sk_vec3_t w = sk_vec3(1.0f, 1.0f, 1.0f);
    uint32_t n = make_planted(3);
    (void)state;
    memset(A, 0xAB, sizeof A);
    assert_int_equal(sk_kmeans(NULL, n, 4U, w, 10U, A, &r), SK_E_ARG);
    assert_int_equal(sk_kmeans(P, n, 4U, w, 10U, NULL, &r), SK_E_ARG);
    assert_int_equal(sk_kmeans(P, n, 4U, w, 10U, A, NULL), SK_E_ARG);
    assert_int_equal(sk_kmeans(P, n, 0U, w, 10U, A, &r), SK_E_ARG);
    assert_int_equal(sk_kmeans(P, n, SK_KMEANS_MAX_K + 1U, w, 10U, A, &r), SK_E_ARG);
    assert_int_equal(sk_kmeans(P, 3U, 4U, w, 10U, A, &r), SK_E_ARG);
    assert_int_equal(sk_kmeans(P, SK_MAX_OBS + 1U, 4U, w, 10U, A, &r), SK_E_ARG);
    assert_int_equal(sk_kmeans(P, n, 4U, w, 0U, A, &r), SK_E_ARG);
    assert_int_equal(sk_kmeans(P, n, 4U, w, SK_KMEANS_MAX_ITER + 1U, A, &r), SK_E_ARG);
    assert_int_equal(sk_kmeans(P, n, 4U, sk_vec3(0.0f, 0.0f, 0.0f), 10U, A, &r), SK_E_ARG);
    assert_int_equal(sk_kmeans(P, n, 4U, sk_vec3(-1.0f, 1.0f, 1.0f), 10U, A, &r), SK_E_ARG);
    assert_int_equal(sk_kmeans(P, n, 4U, sk_vec3(NAN, 1.0f, 1.0f), 10U, A, &r), SK_E_ARG);
    P[2].y = NAN;
    assert_int_equal(sk_kmeans(P, n, 4U, w, 10U, A, &r), SK_E_NONFINITE);
    P[2].y = INFINITY;
    assert_int_equal(sk_kmeans(P, n, 4U, w, 10U, A, &r), SK_E_NONFINITE);
    {
        uint32_t i;
        for (i = 0; i < sizeof A; i++) assert_int_equal(A[i], 0xAB); /* untouched */
    }
}

static void test_canary(void **state)
{
    sk_kmeans_result_t r;
    uint32_t n = make_planted(4);
    (void)state;
    memset(A, 0xCD, sizeof A);
    assert_int_equal(sk_kmeans(P, n, 4U, sk_vec3(1.0f, 1.0f, 1.0f), 30U, A, &r), SK_OK);
    assert_int_equal(A[n], 0xCD);
    assert_int_equal(A[n + 1], 0xCD);
}

/* sk_kmeans_seeded: from seeds near the planted centres (even a poor one,
 * 0.15 m off) the planted clusters come back, cluster c at seed c; the
 * result does not depend on anything but the input; bad seeds are rejected
 * without touching the outputs. */
static void test_seeded(void **state)
{
    sk_kmeans_result_t r, r2;
    sk_vec3_t seeds[4];
    uint8_t a2[SK_MAX_OBS];
    uint32_t n = make_planted(6), c;
    (void)state;
    for (c = 0; c < 4; c++) seeds[c] = sk_vec3(planted[c].x + 0.03f, planted[c].y - 0.02f, 0.5f);
    seeds[3].x += 0.15f;
    assert_int_equal(sk_kmeans_seeded(P, n, 4U, sk_vec3(1.0f, 4.0f, 0.02f), 30U, seeds, A, &r), SK_OK);
    for (c = 0; c < 4; c++) {
        float dx = r.centre[c].x - planted[c].x, dy = r.centre[c].y - planted[c].y;
        assert_true(sqrtf(dx * dx + dy * dy) < 0.01f);
        assert_int_equal(r.count[c], 6);
    }
    for (c = 0; c < n; c++) assert_int_equal(A[c], c % 4);
    assert_int_equal(sk_kmeans_seeded(P, n, 4U, sk_vec3(1.0f, 4.0f, 0.02f), 30U, seeds, a2, &r2), SK_OK);
    assert_memory_equal(A, a2, n);
    assert_memory_equal(r.centre, r2.centre, sizeof r.centre[0] * 4U);
    /* a seed no point is nearest to is re-seeded: no empty cluster */
    seeds[3] = sk_vec3(50.0f, 50.0f, 0.0f);
    assert_true(sk_kmeans_seeded(P, n, 4U, sk_vec3(1.0f, 1.0f, 1.0f), 30U, seeds, A, &r) >= SK_E_NOCONV);
    for (c = 0; c < 4; c++) assert_true(r.count[c] >= 1U);
    /* bad input */
    memset(A, 0xAB, sizeof A);
    assert_int_equal(sk_kmeans_seeded(P, n, 4U, sk_vec3(1.0f, 1.0f, 1.0f), 30U, NULL, A, &r), SK_E_ARG);
    assert_int_equal(sk_kmeans_seeded(P, n, 0U, sk_vec3(1.0f, 1.0f, 1.0f), 30U, seeds, A, &r), SK_E_ARG);
    seeds[1].z = NAN;
    assert_int_equal(sk_kmeans_seeded(P, n, 4U, sk_vec3(1.0f, 1.0f, 1.0f), 30U, seeds, A, &r), SK_E_NONFINITE);
    for (c = 0; c < sizeof A; c++) assert_int_equal(A[c], 0xAB);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_planted),   cmocka_unit_test(test_deterministic),
        cmocka_unit_test(test_identical_points_and_k1), cmocka_unit_test(test_cap),
        cmocka_unit_test(test_bad_input), cmocka_unit_test(test_canary),
        cmocka_unit_test(test_seeded),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
