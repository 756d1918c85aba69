/*
 * test_mathf.c - sk_atan2f / sk_acosf (core/src/sk_mathf.c): accuracy
 * against the double-precision C library over a dense grid of arguments,
 * the special values, and the quadrant signs.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "../../core/src/sk_mathf.h"

/* absolute error bound in radians: a few float ulp of pi */
#define ATAN_TOL 1.0e-6

static void test_atan2_grid(void **state)
{
    double worst = 0.0;
    int i;
    int j;
    (void)state;
    for (i = -200; i <= 200; i++) {
        for (j = -200; j <= 200; j++) {
            float y = (float)i * 0.0137f;
            float x = (float)j * 0.0191f;
            double want;
            double err;
            if ((i == 0) && (j == 0)) {
                continue;
            }
            want = atan2((double)y, (double)x);
            err = fabs((double)sk_atan2f(y, x) - want);
            if (err > worst) {
                worst = err;
            }
        }
    }
    print_message("sk_atan2f worst error on the grid: %.3g rad\n", worst);
    assert_true(worst < ATAN_TOL);
}

static void test_atan2_wide_range(void **state)
{
    /* ratios from 1e-6 to 1e6, all four quadrants */
    double worst = 0.0;
    int k;
    (void)state;
    for (k = -60; k <= 60; k++) {
        float r = powf(10.0f, (float)k * 0.1f);
        int q;
        for (q = 0; q < 4; q++) {
            float y = ((q & 1) != 0) ? -r : r;
            float x = ((q & 2) != 0) ? -1.0f : 1.0f;
            double err = fabs((double)sk_atan2f(y, x) - atan2((double)y, (double)x));
            if (err > worst) {
                worst = err;
            }
        }
    }
    assert_true(worst < ATAN_TOL);
}

static void test_atan2_special(void **state)
{
    (void)state;
    assert_true(isnan(sk_atan2f(NAN, 1.0f)));
    assert_true(isnan(sk_atan2f(1.0f, NAN)));
    assert_float_equal(sk_atan2f(0.0f, 0.0f), 0.0f, 0.0f);
    assert_float_equal(sk_atan2f(0.0f, -0.0f), 3.14159265f, 1e-6f);
    assert_float_equal(sk_atan2f(1.0f, INFINITY), 0.0f, 0.0f);
    assert_float_equal(sk_atan2f(-1.0f, -INFINITY), -3.14159265f, 1e-6f);
    assert_float_equal(sk_atan2f(INFINITY, 1.0f), 1.57079633f, 1e-6f);
    assert_float_equal(sk_atan2f(-INFINITY, -INFINITY), -2.35619449f, 1e-6f);
    assert_float_equal(sk_atan2f(1e-30f, 1e30f), 0.0f, 1e-6f);
    assert_float_equal(sk_atan2f(1e30f, 1e-30f), 1.57079633f, 1e-6f);
}

static void test_acos(void **state)
{
    double worst = 0.0;
    int i;
    (void)state;
    for (i = -1000; i <= 1000; i++) {
        float x = (float)i * 0.001f;
        double err = fabs((double)sk_acosf(x) - acos((double)x));
        if (err > worst) {
            worst = err;
        }
    }
    print_message("sk_acosf worst error on [-1, 1]: %.3g rad\n", worst);
    assert_true(worst < ATAN_TOL);
    assert_float_equal(sk_acosf(1.0f), 0.0f, 0.0f);
    assert_float_equal(sk_acosf(-1.0f), 3.14159265f, 1e-6f);
    assert_true(isnan(sk_acosf(1.0001f)));
    assert_true(isnan(sk_acosf(-2.0f)));
    assert_true(isnan(sk_acosf(NAN)));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_atan2_grid),
        cmocka_unit_test(test_atan2_wide_range),
        cmocka_unit_test(test_atan2_special),
        cmocka_unit_test(test_acos),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
