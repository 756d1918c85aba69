/*
 * sk_vec.c - 3-vectors and 3x3 matrices in single precision, guarded where
 * they divide.
 */
#include "skeltrack/sk_vec.h"

#include <math.h>
#include <stddef.h>

#include "skeltrack/sk_config.h"

sk_vec3_t sk_vec3(float x, float y, float z)
{
    sk_vec3_t v;
    v.x = x;
    v.y = y;
    v.z = z;
    return v;
}

sk_vec3_t sk_vec3_add(sk_vec3_t a, sk_vec3_t b)
{
    return sk_vec3(a.x + b.x, a.y + b.y, a.z + b.z);
}

sk_vec3_t sk_vec3_sub(sk_vec3_t a, sk_vec3_t b)
{
    return sk_vec3(a.x - b.x, a.y - b.y, a.z - b.z);
}

sk_vec3_t sk_vec3_scale(sk_vec3_t a, float s)
{
    return sk_vec3(a.x * s, a.y * s, a.z * s);
}

float sk_vec3_dot(sk_vec3_t a, sk_vec3_t b)
{
    return (a.x * b.x) + (a.y * b.y) + (a.z * b.z);
}

sk_vec3_t sk_vec3_cross(sk_vec3_t a, sk_vec3_t b)
{
    return sk_vec3((a.y * b.z) - (a.z * b.y), (a.z * b.x) - (a.x * b.z), (a.x * b.y) - (a.y * b.x));
}

float sk_vec3_norm2(sk_vec3_t a)
{
    return sk_vec3_dot(a, a);
}

float sk_vec3_norm(sk_vec3_t a)
{
    float n2 = sk_vec3_norm2(a);
    /* NaN fails the test and gives 0 rather than a NaN root. */
    return (n2 > 0.0f) ? sqrtf(n2) : 0.0f;
}

float sk_vec3_dist2(sk_vec3_t a, sk_vec3_t b)
{
    return sk_vec3_norm2(sk_vec3_sub(a, b));
}

float sk_vec3_dist(sk_vec3_t a, sk_vec3_t b)
{
    return sk_vec3_norm(sk_vec3_sub(a, b));
}

bool sk_vec3_isfinite(sk_vec3_t a)
{
    return (isfinite(a.x) != 0) && (isfinite(a.y) != 0) && (isfinite(a.z) != 0);
}

sk_status_t sk_vec3_normalize(sk_vec3_t a, sk_vec3_t *out)
{
    sk_status_t st = SK_OK;
    float n = sk_vec3_norm(a);
    if (out == NULL) {
        st = SK_E_ARG;
    } else if (!(n > SK_EPS) || !sk_vec3_isfinite(a)) {
        *out = sk_vec3(0.0f, 0.0f, 1.0f);
        st = SK_E_SINGULAR;
    } else {
        *out = sk_vec3_scale(a, 1.0f / n);
    }
    return st;
}

float sk_vec3_point_segment_dist(sk_vec3_t p, sk_vec3_t a, sk_vec3_t b, float *t_out)
{
    sk_vec3_t ab = sk_vec3_sub(b, a);
    float len2 = sk_vec3_norm2(ab);
    float t = 0.0f;
    if (len2 > (SK_EPS * SK_EPS)) {
        t = sk_vec3_dot(sk_vec3_sub(p, a), ab) / len2;
        if (!(t > 0.0f)) {
            t = 0.0f;
        } else if (t > 1.0f) {
            t = 1.0f;
        } else {
            /* inside the segment */
        }
    }
    if (t_out != NULL) {
        *t_out = t;
    }
    return sk_vec3_dist(p, sk_vec3_add(a, sk_vec3_scale(ab, t)));
}

sk_mat3_t sk_mat3_identity(void)
{
    sk_mat3_t r;
    int i;
    int j;
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            r.m[i][j] = (i == j) ? 1.0f : 0.0f;
        }
    }
    return r;
}

sk_mat3_t sk_mat3_mul(sk_mat3_t a, sk_mat3_t b)
{
    sk_mat3_t r;
    int i;
    int j;
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            r.m[i][j] = (a.m[i][0] * b.m[0][j]) + (a.m[i][1] * b.m[1][j]) + (a.m[i][2] * b.m[2][j]);
        }
    }
    return r;
}

sk_mat3_t sk_mat3_transpose(sk_mat3_t a)
{
    sk_mat3_t r;
    int i;
    int j;
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            r.m[i][j] = a.m[j][i];
        }
    }
    return r;
}

sk_vec3_t sk_mat3_mulv(sk_mat3_t a, sk_vec3_t v)
{
    return sk_vec3((a.m[0][0] * v.x) + (a.m[0][1] * v.y) + (a.m[0][2] * v.z),
                   (a.m[1][0] * v.x) + (a.m[1][1] * v.y) + (a.m[1][2] * v.z),
                   (a.m[2][0] * v.x) + (a.m[2][1] * v.y) + (a.m[2][2] * v.z));
}

sk_vec3_t sk_mat3_tmulv(sk_mat3_t a, sk_vec3_t v)
{
    return sk_vec3((a.m[0][0] * v.x) + (a.m[1][0] * v.y) + (a.m[2][0] * v.z),
                   (a.m[0][1] * v.x) + (a.m[1][1] * v.y) + (a.m[2][1] * v.z),
                   (a.m[0][2] * v.x) + (a.m[1][2] * v.y) + (a.m[2][2] * v.z));
}

sk_mat3_t sk_mat3_skew(sk_vec3_t v)
{
    sk_mat3_t r;
    r.m[0][0] = 0.0f;
    r.m[0][1] = -v.z;
    r.m[0][2] = v.y;
    r.m[1][0] = v.z;
    r.m[1][1] = 0.0f;
    r.m[1][2] = -v.x;
    r.m[2][0] = -v.y;
    r.m[2][1] = v.x;
    r.m[2][2] = 0.0f;
    return r;
}
