/*
 * sk_vec.h - 3-vectors and 3x3 matrices in single precision.
 *
 * Plain value types passed by value; every operation that divides guards its
 * divisor so that a zero or NaN input gives a defined, finite result and a
 * status where it matters.
 */
#ifndef SKELTRACK_SK_VEC_H
#define SKELTRACK_SK_VEC_H

#include <stdbool.h>
#include "skeltrack/sk_status.h"

typedef struct {
    float x;
    float y;
    float z;
} sk_vec3_t;

/* Row-major 3x3 matrix: m[row][col]. */
typedef struct {
    float m[3][3];
} sk_mat3_t;

sk_vec3_t sk_vec3(float x, float y, float z);
sk_vec3_t sk_vec3_add(sk_vec3_t a, sk_vec3_t b);
sk_vec3_t sk_vec3_sub(sk_vec3_t a, sk_vec3_t b);
sk_vec3_t sk_vec3_scale(sk_vec3_t a, float s);
float sk_vec3_dot(sk_vec3_t a, sk_vec3_t b);
sk_vec3_t sk_vec3_cross(sk_vec3_t a, sk_vec3_t b);
float sk_vec3_norm2(sk_vec3_t a);
float sk_vec3_norm(sk_vec3_t a);
float sk_vec3_dist2(sk_vec3_t a, sk_vec3_t b);
float sk_vec3_dist(sk_vec3_t a, sk_vec3_t b);
bool sk_vec3_isfinite(sk_vec3_t a);

/*
 * Unit vector of a. Returns SK_OK, or SK_E_SINGULAR when |a| is below SK_EPS
 * or not finite; then *out is set to (0,0,1) so the caller still holds a unit
 * vector.
 */
sk_status_t sk_vec3_normalize(sk_vec3_t a, sk_vec3_t *out);

/* Distance from point p to the segment [a, b]; *t_out (may be NULL) gets the
 * parameter of the closest point in [0, 1]. A degenerate segment is a point. */
float sk_vec3_point_segment_dist(sk_vec3_t p, sk_vec3_t a, sk_vec3_t b, float *t_out);

sk_mat3_t sk_mat3_identity(void);
sk_mat3_t sk_mat3_mul(sk_mat3_t a, sk_mat3_t b);
sk_mat3_t sk_mat3_transpose(sk_mat3_t a);
sk_vec3_t sk_mat3_mulv(sk_mat3_t a, sk_vec3_t v);
/* Transpose(a) * v: the inverse rotation for a rotation matrix. */
sk_vec3_t sk_mat3_tmulv(sk_mat3_t a, sk_vec3_t v);
/* Skew-symmetric matrix [v]x with [v]x w = v x w. */
sk_mat3_t sk_mat3_skew(sk_vec3_t v);

#endif /* SKELTRACK_SK_VEC_H */
