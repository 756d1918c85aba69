/*
 * sk_skeleton.h - hierarchical skeleton models and forward kinematics.
 *
 * A model is a tree of rigid segments. Segment 0 is the root; every other
 * segment names a parent with a smaller index, so one forward loop computes
 * the whole tree (no recursion). Frames are right-handed: x forward
 * (cranial), y left, z up; the rest pose (every local rotation the identity)
 * is the standing pose of the model with its feet on z = 0.
 *
 * A configuration (sk_pose_t) is the root position plus one unit quaternion
 * per segment: the rotation of the segment relative to its parent's frame
 * (the root's is its world orientation). That is 3 + 3*|S| degrees of
 * freedom; 54 for the 17-segment sheep.
 *
 * Models are plain data with fixed-size arrays so that the built-in ones are
 * `const` (flash on a board) and a parsed model file fills the same struct.
 */
#ifndef SKELTRACK_SK_SKELETON_H
#define SKELTRACK_SK_SKELETON_H

#include <stdint.h>
#include "skeltrack/sk_config.h"
#include "skeltrack/sk_quat.h"
#include "skeltrack/sk_status.h"
#include "skeltrack/sk_vec.h"

/* What a segment is, for the initializations that need to find limbs. */
typedef enum {
    SK_ROLE_TRUNK = 0,
    SK_ROLE_NECK = 1,
    SK_ROLE_HEAD = 2,
    SK_ROLE_FORELIMB = 3, /* human arm, quadruped fore leg */
    SK_ROLE_HINDLIMB = 4, /* human leg, quadruped hind leg */
    SK_ROLE_TAIL = 5,
    SK_ROLE_OTHER = 6
} sk_role_t;

typedef enum {
    SK_BODY_BIPED = 0,
    SK_BODY_QUADRUPED = 1
} sk_body_t;

/* Joint limits smaller than this magnitude on both sides mean "free". */
#define SK_LIMIT_FREE_RAD 3.14159f

typedef struct {
    char name[SK_NAME_LEN];
    int32_t parent;        /* parent segment index, -1 for segment 0 only */
    sk_vec3_t offset_m;    /* base (proximal joint) in the parent's frame; for
                              the root: its rest position in the world */
    sk_vec3_t end_m;       /* bone end (distal point) in the segment's frame */
    float radius_m;        /* soft-tissue radius around the bone line */
    sk_vec3_t lim_lo_rad;  /* joint limits on the components of the rotation */
    sk_vec3_t lim_hi_rad;  /* vector of the local rotation (parent frame) */
    uint8_t role;          /* sk_role_t */
    int8_t side;           /* +1 left, -1 right, 0 midline */
    uint8_t limb_level;    /* 0 trunk/head, 1 upper, 2 lower, 3 foot/hand */
    uint8_t reserved;
} sk_segment_t;

typedef struct {
    char name[SK_NAME_LEN];
    int32_t segment;       /* segment whose frame holds the joint */
    sk_vec3_t local_m;     /* position in that frame */
} sk_joint_t;

typedef struct {
    char name[SK_NAME_LEN];
    uint32_t n_segments;   /* 1 .. SK_MAX_SEGMENTS */
    uint32_t n_joints;     /* 1 .. SK_MAX_JOINTS */
    float height_m;        /* reference height the data is given at: stature
                              for a biped, top of the trunk (withers) for a
                              quadruped */
    uint32_t body;         /* sk_body_t */
    sk_segment_t seg[SK_MAX_SEGMENTS];
    sk_joint_t joint[SK_MAX_JOINTS];
} sk_model_t;

/* A configuration C: root translation + local unit quaternion per segment. */
typedef struct {
    sk_vec3_t root_m;
    sk_quat_t q[SK_MAX_SEGMENTS];
} sk_pose_t;

/* World frames of all segments after forward kinematics. */
typedef struct {
    sk_vec3_t pos_m[SK_MAX_SEGMENTS]; /* segment base in the world */
    sk_quat_t rot[SK_MAX_SEGMENTS];   /* segment orientation in the world */
    sk_mat3_t rmat[SK_MAX_SEGMENTS];  /* the same as a matrix */
} sk_frames_t;

/*
 * Check a model: counts in range, parents before children, names non-empty
 * and NUL-terminated, joints on existing segments, every number finite,
 * radii > 0, limits ordered, height > 0. Returns SK_OK, SK_E_ARG (NULL),
 * SK_E_CAPACITY or SK_E_FORMAT.
 */
sk_status_t sk_model_validate(const sk_model_t *m);

/*
 * Uniformly scale a model to a new reference height (stature or withers
 * height): lengths, radii and the root rest position scale by
 * height_m / in->height_m. in and out may be the same object.
 * Returns SK_E_ARG (NULL, height not in (0.01, 10] m) or the validation
 * status of in.
 */
sk_status_t sk_model_scale(const sk_model_t *in, float height_m, sk_model_t *out);

/* Index of the named segment/joint, or -1. */
int32_t sk_model_find_segment(const sk_model_t *m, const char *name);
int32_t sk_model_find_joint(const sk_model_t *m, const char *name);

/* The rest configuration: root at its rest position, identity rotations. */
void sk_pose_rest(const sk_model_t *m, sk_pose_t *pose);

/*
 * Forward kinematics: world frame of every segment. Quaternions are
 * normalized on the way; a non-finite pose gives SK_E_NONFINITE and a
 * quaternion that cannot be normalized SK_E_SINGULAR (the identity is used
 * for it, so *out is always filled with finite values).
 */
sk_status_t sk_fk(const sk_model_t *m, const sk_pose_t *pose, sk_frames_t *out);

/* World position of a point given in segment seg's frame. */
sk_vec3_t sk_frames_point(const sk_frames_t *f, uint32_t seg, sk_vec3_t local_m);

/* Segment seg's bone as a world line [base, end]. */
void sk_frames_bone(const sk_model_t *m, const sk_frames_t *f, uint32_t seg,
                    sk_vec3_t *base, sk_vec3_t *end);

/*
 * World positions of all joints of m (n_joints entries of joints_m).
 * Returns SK_E_ARG on NULL.
 */
sk_status_t sk_fk_joints(const sk_model_t *m, const sk_frames_t *f, sk_vec3_t *joints_m);

/*
 * Rotation vector of a local rotation clamped into segment seg's limits.
 * Returns the amount (radians, summed over components) that was outside.
 */
float sk_model_clamp_rotvec(const sk_model_t *m, uint32_t seg, sk_vec3_t *rv);

/* Built-in models, const data. */
const sk_model_t *sk_model_sheep(void);
const sk_model_t *sk_model_human(void);
/* Built-in model by name ("sheep", "human"), or NULL. */
const sk_model_t *sk_model_builtin(const char *name);
/* Number of built-in models and the i-th one (NULL when out of range). */
uint32_t sk_model_builtin_count(void);
const sk_model_t *sk_model_builtin_at(uint32_t i);

#endif /* SKELTRACK_SK_SKELETON_H */
