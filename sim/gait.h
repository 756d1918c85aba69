/*
 * gait.h - a generic quadruped gait for any model whose segments carry roles,
 * sides and limb levels (docs/model-format.md): the poses `posedb build
 * --from-gait` stores, and the motion `synth` gives a quadruped model that is
 * not the built-in sheep. Host tooling.
 */
#ifndef SKELTRACK_SIM_GAIT_H
#define SKELTRACK_SIM_GAIT_H

#include <stddef.h>
#include <stdint.h>

#include "skeltrack/sk_skeleton.h"

/* splitmix64 stream: next value, uniform in [0, 1), uniform in [a, b). */
uint64_t gait_rng_next(uint64_t *s);
double gait_rng_range(uint64_t *s, double a, double b);

/* A component's limits, a free one (|limit| >= SK_LIMIT_FREE_RAD) as
 * +-free_rad, widened to hold the rest pose (0). */
void gait_comp_limits(float lo, float hi, double free_rad, double *a, double *b);
/* Component k (0 x, 1 y, 2 z) of v. */
float gait_vget(sk_vec3_t v, int k);
/* Local rotation of segment s from a rotation vector, clamped into its limits. */
sk_quat_t gait_limited(const sk_model_t *m, uint32_t s, sk_vec3_t rv);
/* Root on the floor: horizontal root position 0, the lowest bone point at
 * z = 0. 0, or -1 when the forward kinematics fail. */
int gait_floor_pose(const sk_model_t *m, sk_pose_t *pose);

typedef struct {
    uint64_t g;
    double ph[4];        /* phase offsets: left hind, left fore, right hind, right fore */
    double duty;         /* stance fraction of a stride (1: standing) */
    double stride_hz;
    double amp[4];       /* per level: trunk, 1, 2, 3 */
    double stance[4][4]; /* standing: each leg's stance per level */
    double head_p, head_y, spine_p;
    /* 0 (gait_init): the head and spine wander by a random walk, one step a
     * call (the poses of a database). Else, for a recording at a frame rate:
     * the walk's step scaled by step_k, and what the pose uses is the walk
     * low-passed with this coefficient a call (smooth_a in (0, 1]). */
    double smooth_a, step_k;
    double head_ps, head_ys, spine_ps;
} gait_gen_t;

/* A gait ("walk", "trot", "bound", "stand") of the seed. 0, or -1 (unknown
 * kind, or not a quadruped) with a reason. */
int gait_init(gait_gen_t *G, const sk_model_t *m, const char *kind, uint64_t seed, char *err, size_t errlen);
/* The pose at time t_s (frames in order: the head and spine wander one step
 * a call), root at the origin with its rest rotation. stance (may be NULL):
 * per leg as above, 1 while its foot is on the ground. */
void gait_pose(gait_gen_t *G, const sk_model_t *m, double t_s, sk_pose_t *pose, unsigned char stance[4]);

#endif
