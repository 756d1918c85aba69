/*
 * sk_mathf.c - atan2f and acosf in plain float C99 (see sk_mathf.h).
 *
 * Range reduction of atan to |t| <= tan(pi/12) by the addition formula with
 * tan(pi/6), then the odd Taylor polynomial to t^13 (truncation below
 * 2e-9 there); a few ulp overall. Every operation is a separate float
 * operation (-ffp-contract=off), so any IEEE-754 single-precision target
 * gives the same bits. sqrtf is correctly rounded on both targets.
 */
#include "sk_mathf.h"

#include <math.h>

#define SK_PI_F 3.14159265358979f
#define SK_PI_2_F 1.57079632679490f
#define SK_PI_6_F 0.52359877559830f
#define SK_PI_4_F 0.78539816339745f
#define SK_3PI_4_F 2.35619449019234f
#define SK_TAN_PI_12_F 0.26794919243112f
#define SK_INV_SQRT3_F 0.57735026918963f

/* atan of t in [0, 1] */
static float atan_unit(float t)
{
    float a = t;
    float off = 0.0f;
    float z;
    float p;
    if (a > SK_TAN_PI_12_F) {
        a = (a - SK_INV_SQRT3_F) / (1.0f + (a * SK_INV_SQRT3_F));
        off = SK_PI_6_F;
    }
    z = a * a;
    p = (1.0f / 13.0f);
    p = (-1.0f / 11.0f) + (z * p);
    p = (1.0f / 9.0f) + (z * p);
    p = (-1.0f / 7.0f) + (z * p);
    p = (1.0f / 5.0f) + (z * p);
    p = (-1.0f / 3.0f) + (z * p);
    p = 1.0f + (z * p);
    return off + (a * p);
}

float sk_atan2f(float y, float x)
{
    float ax = fabsf(x);
    float ay = fabsf(y);
    float r;
    if ((isnan(x) != 0) || (isnan(y) != 0)) {
        r = x + y;
    } else {
        if ((isinf(ax) != 0) && (isinf(ay) != 0)) {
            r = (signbit(x) != 0) ? SK_3PI_4_F : SK_PI_4_F;
        } else if (((ax < 1e-38f) && (ay < 1e-38f)) || (isinf(ax) != 0)) {
            /* (0, 0) and a finite y over an infinite x lie on the x axis */
            r = (signbit(x) != 0) ? SK_PI_F : 0.0f;
        } else if (isinf(ay) != 0) {
            r = SK_PI_2_F;
        } else {
            if (ay <= ax) {
                r = atan_unit(ay / ax); /* ax >= ay, ax >= 1e-38 here */
            } else {
                r = SK_PI_2_F - atan_unit(ax / ay);
            }
            if (signbit(x) != 0) {
                r = SK_PI_F - r;
            }
        }
        if (signbit(y) != 0) {
            r = -r;
        }
    }
    return r;
}

float sk_acosf(float x)
{
    float r;
    if ((isnan(x) != 0) || (x > 1.0f) || (x < -1.0f)) {
        r = NAN;
    } else {
        r = sk_atan2f(sqrtf((1.0f - x) * (1.0f + x)), x);
    }
    return r;
}
