/*
 * sk_quat.c - unit quaternions: composition, conversion, interpolation.
 *
 * Every result that is a rotation is renormalized; degenerate inputs become
 * the identity so that callers never carry a non-unit or NaN rotation on.
 */
#include "skeltrack/sk_quat.h"

#include <math.h>
#include <stddef.h>

#include "skeltrack/sk_config.h"
#include "sk_mathf.h"

static sk_quat_t quat_make(float w, float x, float y, float z)
{
    sk_quat_t q;
    q.w = w;
    q.x = x;
    q.y = y;
    q.z = z;
    return q;
}

static float clampf(float v, float lo, float hi)
{
    float r = v;
    if (!(r > lo)) {
        r = lo; /* also maps NaN to lo */
    }
    if (r > hi) {
        r = hi;
    }
    return r;
}

sk_quat_t sk_quat_identity(void)
{
    return quat_make(1.0f, 0.0f, 0.0f, 0.0f);
}

sk_quat_t sk_quat_mul(sk_quat_t a, sk_quat_t b)
{
    return quat_make((a.w * b.w) - (a.x * b.x) - (a.y * b.y) - (a.z * b.z),
                     (a.w * b.x) + (a.x * b.w) + (a.y * b.z) - (a.z * b.y),
                     (a.w * b.y) - (a.x * b.z) + (a.y * b.w) + (a.z * b.x),
                     (a.w * b.z) + (a.x * b.y) - (a.y * b.x) + (a.z * b.w));
}

sk_quat_t sk_quat_conj(sk_quat_t q)
{
    return quat_make(q.w, -q.x, -q.y, -q.z);
}

float sk_quat_dot(sk_quat_t a, sk_quat_t b)
{
    return (a.w * b.w) + (a.x * b.x) + (a.y * b.y) + (a.z * b.z);
}

sk_status_t sk_quat_normalize(sk_quat_t q, sk_quat_t *out)
{
    sk_status_t st = SK_OK;
    float n2 = sk_quat_dot(q, q);
    if (out == NULL) {
        st = SK_E_ARG;
    } else if (!(n2 > (SK_EPS * SK_EPS)) || (isfinite(n2) == 0)) {
        *out = sk_quat_identity();
        st = SK_E_SINGULAR;
    } else {
        float s = 1.0f / sqrtf(n2);
        if (q.w < 0.0f) {
            s = -s;
        }
        *out = quat_make(q.w * s, q.x * s, q.y * s, q.z * s);
    }
    return st;
}

sk_quat_t sk_quat_from_rotvec(sk_vec3_t v)
{
    sk_quat_t q;
    float th2 = sk_vec3_norm2(v);
    if (!(th2 > 1.0e-12f) || (isfinite(th2) == 0)) {
        /* small angle: first-order series, renormalized */
        q = quat_make(1.0f, 0.5f * v.x, 0.5f * v.y, 0.5f * v.z);
    } else {
        float th = sqrtf(th2);
        float s = sinf(0.5f * th) / th;
        q = quat_make(cosf(0.5f * th), v.x * s, v.y * s, v.z * s);
    }
    (void)sk_quat_normalize(q, &q);
    return q;
}

sk_vec3_t sk_quat_to_rotvec(sk_quat_t q)
{
    sk_quat_t u;
    sk_vec3_t r;
    float sn;
    (void)sk_quat_normalize(q, &u); /* w >= 0: angle in [0, pi] */
    sn = sqrtf((u.x * u.x) + (u.y * u.y) + (u.z * u.z));
    if (!(sn > 1.0e-7f)) {
        r = sk_vec3(2.0f * u.x, 2.0f * u.y, 2.0f * u.z);
    } else {
        float ang = 2.0f * sk_atan2f(sn, u.w);
        float k = ang / sn;
        r = sk_vec3(u.x * k, u.y * k, u.z * k);
    }
    return r;
}

sk_quat_t sk_quat_from_axis_angle(sk_vec3_t axis, float angle_rad)
{
    sk_vec3_t u;
    sk_quat_t q;
    if (sk_vec3_normalize(axis, &u) != SK_OK) {
        q = sk_quat_identity();
    } else {
        q = sk_quat_from_rotvec(sk_vec3_scale(u, angle_rad));
    }
    return q;
}

sk_vec3_t sk_quat_rotate(sk_quat_t q, sk_vec3_t v)
{
    /* v' = v + 2w (u x v) + 2 u x (u x v), u the vector part */
    sk_vec3_t u = sk_vec3(q.x, q.y, q.z);
    sk_vec3_t t = sk_vec3_scale(sk_vec3_cross(u, v), 2.0f);
    return sk_vec3_add(sk_vec3_add(v, sk_vec3_scale(t, q.w)), sk_vec3_cross(u, t));
}

sk_mat3_t sk_quat_to_mat3(sk_quat_t q)
{
    sk_mat3_t r;
    float xx = q.x * q.x;
    float yy = q.y * q.y;
    float zz = q.z * q.z;
    float xy = q.x * q.y;
    float xz = q.x * q.z;
    float yz = q.y * q.z;
    float wx = q.w * q.x;
    float wy = q.w * q.y;
    float wz = q.w * q.z;
    r.m[0][0] = 1.0f - (2.0f * (yy + zz));
    r.m[0][1] = 2.0f * (xy - wz);
    r.m[0][2] = 2.0f * (xz + wy);
    r.m[1][0] = 2.0f * (xy + wz);
    r.m[1][1] = 1.0f - (2.0f * (xx + zz));
    r.m[1][2] = 2.0f * (yz - wx);
    r.m[2][0] = 2.0f * (xz - wy);
    r.m[2][1] = 2.0f * (yz + wx);
    r.m[2][2] = 1.0f - (2.0f * (xx + yy));
    return r;
}

sk_quat_t sk_quat_from_mat3(sk_mat3_t r)
{
    sk_quat_t q;
    float tr = r.m[0][0] + r.m[1][1] + r.m[2][2];
    if (tr > 0.0f) {
        float s = 2.0f * sqrtf(clampf(tr + 1.0f, 1.0e-12f, 4.0f));
        q = quat_make(0.25f * s, (r.m[2][1] - r.m[1][2]) / s, (r.m[0][2] - r.m[2][0]) / s,
                      (r.m[1][0] - r.m[0][1]) / s);
    } else if ((r.m[0][0] > r.m[1][1]) && (r.m[0][0] > r.m[2][2])) {
        float s = 2.0f * sqrtf(clampf(1.0f + r.m[0][0] - r.m[1][1] - r.m[2][2], 1.0e-12f, 4.0f));
        q = quat_make((r.m[2][1] - r.m[1][2]) / s, 0.25f * s, (r.m[0][1] + r.m[1][0]) / s,
                      (r.m[0][2] + r.m[2][0]) / s);
    } else if (r.m[1][1] > r.m[2][2]) {
        float s = 2.0f * sqrtf(clampf(1.0f + r.m[1][1] - r.m[0][0] - r.m[2][2], 1.0e-12f, 4.0f));
        q = quat_make((r.m[0][2] - r.m[2][0]) / s, (r.m[0][1] + r.m[1][0]) / s, 0.25f * s,
                      (r.m[1][2] + r.m[2][1]) / s);
    } else {
        float s = 2.0f * sqrtf(clampf(1.0f + r.m[2][2] - r.m[0][0] - r.m[1][1], 1.0e-12f, 4.0f));
        q = quat_make((r.m[1][0] - r.m[0][1]) / s, (r.m[0][2] + r.m[2][0]) / s,
                      (r.m[1][2] + r.m[2][1]) / s, 0.25f * s);
    }
    (void)sk_quat_normalize(q, &q);
    return q;
}

sk_quat_t sk_quat_from_to(sk_vec3_t a, sk_vec3_t b)
{
    sk_vec3_t ua;
    sk_vec3_t ub;
    sk_quat_t q;
    if ((sk_vec3_normalize(a, &ua) != SK_OK) || (sk_vec3_normalize(b, &ub) != SK_OK)) {
        q = sk_quat_identity();
    } else {
        float d = sk_vec3_dot(ua, ub);
        if (d < -0.999999f) {
            /* opposite: half turn about any axis perpendicular to a */
            sk_vec3_t ax = sk_vec3_cross(sk_vec3(1.0f, 0.0f, 0.0f), ua);
            if (sk_vec3_norm2(ax) < 1.0e-6f) {
                ax = sk_vec3_cross(sk_vec3(0.0f, 1.0f, 0.0f), ua);
            }
            q = sk_quat_from_axis_angle(ax, 3.14159265f);
        } else {
            sk_vec3_t c = sk_vec3_cross(ua, ub);
            q = quat_make(1.0f + d, c.x, c.y, c.z);
            (void)sk_quat_normalize(q, &q);
        }
    }
    return q;
}

sk_quat_t sk_quat_slerp(sk_quat_t a, sk_quat_t b, float t)
{
    sk_quat_t bb = b;
    sk_quat_t q;
    float tt = clampf(t, 0.0f, 1.0f);
    float d = sk_quat_dot(a, b);
    if (d < 0.0f) {
        bb = quat_make(-b.w, -b.x, -b.y, -b.z);
        d = -d;
    }
    if (d > 0.9995f) {
        q = quat_make(a.w + (tt * (bb.w - a.w)), a.x + (tt * (bb.x - a.x)), a.y + (tt * (bb.y - a.y)),
                      a.z + (tt * (bb.z - a.z)));
    } else {
        float th = sk_acosf(clampf(d, -1.0f, 1.0f));
        float sn = sinf(th);
        float wa = sinf((1.0f - tt) * th) / sn; /* sn > sin(acos(0.9995)) > 0.03 */
        float wb = sinf(tt * th) / sn;
        q = quat_make((wa * a.w) + (wb * bb.w), (wa * a.x) + (wb * bb.x), (wa * a.y) + (wb * bb.y),
                      (wa * a.z) + (wb * bb.z));
    }
    (void)sk_quat_normalize(q, &q);
    return q;
}

float sk_quat_angle(sk_quat_t a, sk_quat_t b)
{
    float d = fabsf(sk_quat_dot(a, b));
    return 2.0f * sk_acosf(clampf(d, 0.0f, 1.0f));
}
