/*
 * sk_solve.h - pose optimization (paper eq. 4): bounded Levenberg-Marquardt
 * over root translation + one rotation increment per segment.
 *
 * Minimizes
 *   f(C) = sum_k w_k rho(|p_k(C) - z_k|^2) + l(C) + prior(C)
 * where p_k is a point fixed in a segment frame (a marker at its offset, or
 * a joint), z_k its observed world position, rho the Huber kernel, l the
 * quadratic joint-limit cost (rotation-vector components outside the
 * model's box) and prior a weak pull toward a prior pose that keeps
 * segments without any target from drifting. Jacobians are analytic: a
 * world rotation increment w_a at joint a moves p by w_a x (p - pos_a).
 */
#ifndef SKELTRACK_SK_SOLVE_H
#define SKELTRACK_SK_SOLVE_H

#include <stdint.h>
#include "skeltrack/sk_config.h"
#include "skeltrack/sk_skeleton.h"
#include "skeltrack/sk_status.h"

/* Compile-time cap on LM iterations. */
#ifndef SK_SOLVE_MAX_ITER
#define SK_SOLVE_MAX_ITER 30U
#endif
#if (SK_SOLVE_MAX_ITER < 1U) || (SK_SOLVE_MAX_ITER > 200U)
#error "SK_SOLVE_MAX_ITER must be in [1, 200]"
#endif

/* Targets per solve: every observation of a frame at most. */
#define SK_MAX_TARGETS SK_MAX_OBS

typedef struct {
    sk_vec3_t local_m;  /* point in the segment's frame */
    sk_vec3_t target_m; /* where it was observed, world */
    float weight;       /* > 0 */
    uint32_t segment;
} sk_target_t;

typedef struct {
    uint32_t max_iter;     /* 1 .. SK_SOLVE_MAX_ITER */
    float w_limit;         /* joint-limit weight, m^2 per rad^2 */
    float w_prior;         /* prior on segments that some target constrains, m^2/rad^2 */
    float w_prior_free;    /* prior on segments no target constrains, m^2/rad^2 */
    float w_prior_root;    /* prior on root translation, unitless (m^2/m^2) */
    float huber_m;         /* Huber threshold on a target's residual; <= 0 off */
    float tol_step;        /* stop when the largest step component is below */
    float tol_cost_rel;    /* stop when the relative cost decrease is below */
} sk_solve_params_t;

typedef struct {
    float cost;            /* f(C) at the result (with rho and priors) */
    float cost_data;       /* sum_k w_k |p_k - z_k|^2 at the result */
    uint32_t iterations;
    uint32_t n_targets;
} sk_solve_info_t;

/* Work area for one solve: the caller owns it (a member of the tracker). */
typedef struct {
    float jtj[SK_MAX_DOF * SK_MAX_DOF];
    float fac[SK_MAX_DOF * SK_MAX_DOF];
    float g[SK_MAX_DOF];
    float dx[SK_MAX_DOF];
    float rw[SK_MAX_TARGETS];     /* robust weights of the iteration */
    sk_frames_t frames;           /* frames of the current pose */
    sk_frames_t tframes;          /* frames of the trial pose */
    sk_pose_t trial;
    uint8_t constrained[SK_MAX_SEGMENTS];
} sk_solve_work_t;

/* Defaults tuned for marker tracking (docs/algorithms.md). */
void sk_solve_params_default(sk_solve_params_t *p);

/*
 * Optimize the pose.
 *   m      model (validated by the caller)
 *   p      parameters
 *   tg     n_tg targets (segment < m->n_segments, finite)
 *   prior  pose the prior pulls toward (may equal pose's start; NULL: no prior)
 *   pose   in: start; out: result (always a finite pose with unit quaternions)
 *   w      work area
 *   info   out, may be NULL
 * Returns SK_OK (converged, or no damped step lowers the cost any more),
 * SK_E_ARG, SK_E_DIM (n_tg > SK_MAX_TARGETS or a bad segment),
 * SK_E_NONFINITE (non-finite target or start; the start pose is kept),
 * SK_E_NOCONV (iteration cap hit; the best pose found is returned).
 * A factorization that fails at some damping only raises the damping.
 */
sk_status_t sk_solve_pose(const sk_model_t *m, const sk_solve_params_t *p, const sk_target_t *tg,
                          uint32_t n_tg, const sk_pose_t *prior, sk_pose_t *pose, sk_solve_work_t *w,
                          sk_solve_info_t *info);

/*
 * Size information at a solved pose (docs/algorithms.md 6.4): with every
 * bone scaled by (1 + sigma) about the root and the targets' local points
 * held (or, with u_local, moved by -sigma u_local[s] in the frame of their
 * segment s: the offsets a start would have found at that size), *info is
 * the curvature of the cost in sigma with the pose marginalized out and
 * *grad its slope at sigma = 0 (halved, as g).
 * Returns false (both 0) on bad input or a singular system. Uses w's
 * buffers; call after sk_solve_pose on the same targets.
 */
bool sk_solve_scale_info(const sk_model_t *m, const sk_solve_params_t *p, const sk_target_t *tg, uint32_t n_tg,
                         const sk_pose_t *prior, const sk_pose_t *pose, const sk_vec3_t *u_local, sk_solve_work_t *w,
                         float *info, float *grad);

/* The joint-limit cost l(C) of a pose (unweighted sum of squared excess, rad^2). */
float sk_solve_limit_cost(const sk_model_t *m, const sk_pose_t *pose);

#endif /* SKELTRACK_SK_SOLVE_H */
