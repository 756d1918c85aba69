/*
 * sk_mathf.c - atan2f and acosf written once, in plain float C99, for the
 * bit-exact host-vs-firmware comparison (make hub-test, "port libm" mode).
 *
 * newlib's Cortex-M7 libm evaluates atan2f/acosf with fused multiply-adds
 * (its build contracts a*b+c into vfma), glibc does not, so the two differ
 * by 1 ulp on some arguments and the tracker's iterations amplify that
 * (docs/hub.md). Linked ahead of the C library into both the hub-test host
 * binary and a second firmware image, these replace exactly those two
 * functions; sqrtf, sinf, cosf and expf are already bit-identical between
 * newlib and glibc. Compiled with -ffp-contract=off everywhere.
 * Accuracy: a few ulp (range reduction to |t| <= tan(pi/12), odd
 * polynomial to t^13).
 */
#include <math.h>

float atan2f(float y, float x);
float acosf(float x);

#define PI_F 3.14159265358979f
#define PI_2_F 1.57079632679490f
#define PI_6_F 0.52359877559830f
#define TAN_PI_12_F 0.26794919243112f
#define INV_SQRT3_F 0.57735026918963f

/* atan of t in [0, 1] */
static float atan_unit(float t)
{
    float a = t;
    float off = 0.0f;
    float z;
    float p;
    if (a > TAN_PI_12_F) {
        a = (a - INV_SQRT3_F) / (1.0f + (a * INV_SQRT3_F));
        off = PI_6_F;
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

float atan2f(float y, float x)
{
    float ax = fabsf(x);
    float ay = fabsf(y);
    float r;
    if (isnan(x) || isnan(y)) {
        return x + y;
    }
    if ((ax < 1e-38f) && (ay < 1e-38f)) {
        r = (signbit(x) != 0) ? PI_F : 0.0f;
        return (signbit(y) != 0) ? -r : r;
    }
    if (isinf(ax) || isinf(ay)) {
        if (isinf(ax) && isinf(ay)) {
            r = (signbit(x) != 0) ? (3.0f * PI_F / 4.0f) : (PI_F / 4.0f);
        } else if (isinf(ax)) {
            r = (signbit(x) != 0) ? PI_F : 0.0f;
        } else {
            r = PI_2_F;
        }
        return (signbit(y) != 0) ? -r : r;
    }
    if (ay <= ax) {
        r = atan_unit(ay / ax);
    } else {
        r = PI_2_F - atan_unit(ax / ay);
    }
    if (signbit(x) != 0) {
        r = PI_F - r;
    }
    return (signbit(y) != 0) ? -r : r;
}

float acosf(float x)
{
    if (isnan(x) || (x > 1.0f) || (x < -1.0f)) {
        return (x - x) / (x - x);
    }
    return atan2f(sqrtf((1.0f - x) * (1.0f + x)), x);
}
