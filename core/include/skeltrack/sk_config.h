/*
 * sk_config.h - compile-time capacities of the skeltrack core, with checked
 * defaults.
 *
 * Every capacity has a default and may be overridden with -D or by a board's
 * own header included before this one (define SK_CONFIG_USER_HEADER to the
 * name of that header). Values out of the supported range stop the build with
 * #error, so a board cannot silently get a tracker that does not fit.
 */
#ifndef SKELTRACK_SK_CONFIG_H
#define SKELTRACK_SK_CONFIG_H

#ifdef SK_CONFIG_USER_HEADER
#include SK_CONFIG_USER_HEADER
#endif

/* Physical markers the tracker can follow at once. */
#ifndef SK_MAX_MARKERS
#define SK_MAX_MARKERS 64U
#endif

/* Observations (points) accepted in one frame; more is SK_E_CAPACITY. */
#ifndef SK_MAX_OBS
#define SK_MAX_OBS 128U
#endif

/* Segments of a skeleton model (the sheep has 17, the human 17). */
#ifndef SK_MAX_SEGMENTS
#define SK_MAX_SEGMENTS 24U
#endif

/* Named joints of a model: one at each segment base plus end sites. */
#ifndef SK_MAX_JOINTS
#define SK_MAX_JOINTS (2U * SK_MAX_SEGMENTS)
#endif

/* Pose hypotheses kept by the pose-database initialization. */
#ifndef SK_MAX_HYPOTHESES
#define SK_MAX_HYPOTHESES 100U
#endif

/* Frames buffered while initialization hypotheses are compared. */
#ifndef SK_INIT_WINDOW
#define SK_INIT_WINDOW 8U
#endif

/* Length of a name (segment, joint, model) including the terminating NUL. */
#ifndef SK_NAME_LEN
#define SK_NAME_LEN 24U
#endif

/* Degrees of freedom of a configuration: root translation + 3 per segment. */
#define SK_MAX_DOF (3U + (3U * SK_MAX_SEGMENTS))

#if (SK_MAX_MARKERS < 4U) || (SK_MAX_MARKERS > 255U)
#error "SK_MAX_MARKERS must be in [4, 255]"
#endif
#if (SK_MAX_OBS < SK_MAX_MARKERS) || (SK_MAX_OBS > 1024U)
#error "SK_MAX_OBS must be in [SK_MAX_MARKERS, 1024]"
#endif
#if (SK_MAX_SEGMENTS < 1U) || (SK_MAX_SEGMENTS > 64U)
#error "SK_MAX_SEGMENTS must be in [1, 64]"
#endif
#if (SK_MAX_JOINTS < SK_MAX_SEGMENTS) || (SK_MAX_JOINTS > 128U)
#error "SK_MAX_JOINTS must be in [SK_MAX_SEGMENTS, 128]"
#endif
#if (SK_MAX_HYPOTHESES < 1U) || (SK_MAX_HYPOTHESES > 1000U)
#error "SK_MAX_HYPOTHESES must be in [1, 1000]"
#endif
#if (SK_INIT_WINDOW < 1U) || (SK_INIT_WINDOW > 64U)
#error "SK_INIT_WINDOW must be in [1, 64]"
#endif
#if (SK_NAME_LEN < 8U) || (SK_NAME_LEN > 64U)
#error "SK_NAME_LEN must be in [8, 64]"
#endif

/* Programmer-error check; a board may map it to its own fault handler. The
 * default evaluates to nothing so release firmware never aborts on it. */
#ifndef SK_ASSERT
#define SK_ASSERT(cond) ((void)0)
#endif

/* Smallest length treated as non-zero when normalizing (metres or unitless). */
#ifndef SK_EPS
#define SK_EPS 1.0e-9f
#endif

#endif /* SKELTRACK_SK_CONFIG_H */
