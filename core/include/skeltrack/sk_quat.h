/*
 * sk_quat.h - unit quaternions for segment rotations.
 *
 * Convention: q = (w, x, y, z), Hamilton product, q * v * q^-1 rotates v.
 * Every function that returns a rotation returns a unit quaternion: inputs
 * that cannot be normalized become the identity with SK_E_SINGULAR.
 */
#ifndef SKELTRACK_SK_QUAT_H
#define SKELTRACK_SK_QUAT_H

#include "skeltrack/sk_vec.h"

typedef struct {
    float w;
    float x;
    float y;
    float z;
} sk_quat_t;

sk_quat_t sk_quat_identity(void);
sk_quat_t sk_quat_mul(sk_quat_t a, sk_quat_t b);
sk_quat_t sk_quat_conj(sk_quat_t q);
float sk_quat_dot(sk_quat_t a, sk_quat_t b);
/*
 * Unit quaternion of q, sign fixed to w >= 0. Returns SK_OK, or SK_E_SINGULAR
 * (|q| < SK_EPS or not finite) with *out set to the identity.
 */
sk_status_t sk_quat_normalize(sk_quat_t q, sk_quat_t *out);
/* Rotation by the rotation vector v (axis * angle in radians). */
sk_quat_t sk_quat_from_rotvec(sk_vec3_t v);
/* Rotation vector (axis * angle, angle in [0, pi]) of a unit quaternion. */
sk_vec3_t sk_quat_to_rotvec(sk_quat_t q);
/* Rotation of angle_rad about a (not necessarily unit) axis; identity if the
 * axis is degenerate. */
sk_quat_t sk_quat_from_axis_angle(sk_vec3_t axis, float angle_rad);
sk_vec3_t sk_quat_rotate(sk_quat_t q, sk_vec3_t v);
sk_mat3_t sk_quat_to_mat3(sk_quat_t q);
/* Quaternion of a rotation matrix (Shepperd's method, guarded). */
sk_quat_t sk_quat_from_mat3(sk_mat3_t r);
/* Shortest rotation taking direction a onto direction b. */
sk_quat_t sk_quat_from_to(sk_vec3_t a, sk_vec3_t b);
/* Spherical interpolation, t in [0, 1], shortest path. */
sk_quat_t sk_quat_slerp(sk_quat_t a, sk_quat_t b, float t);
/* Angle between two rotations in radians, [0, pi]. */
float sk_quat_angle(sk_quat_t a, sk_quat_t b);

#endif /* SKELTRACK_SK_QUAT_H */
