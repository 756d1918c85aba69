/*
 * sk_tracker.h - the online tracker: frames of unlabeled points in, a label
 * per point and the skeleton pose out, in fixed memory.
 *
 * One sk_tracker_t holds all state; its size is fixed by sk_config.h and it
 * never allocates. Per frame (paper V, VI):
 *   1. labeling: optimal assignment of observations to markers seen in the
 *      previous frame (predicted by their velocity), gated; then the
 *      leftovers against the positions the current skeleton predicts for the
 *      other markers; then ghosts, of which persistent points on the body
 *      become new markers;
 *   2. pose optimization (eq. 4) on the labeled observations;
 *   3. update: two zero-motion Kalman filters per marker on its offset in
 *      its segment's frame, and a change of segment when the marker's
 *      variance shows it rides another one;
 *   4. lost-track detection, and re-initialization by the configured method.
 * Time arrives in the frame (t_us); the core never reads a clock.
 */
#ifndef SKELTRACK_SK_TRACKER_H
#define SKELTRACK_SK_TRACKER_H

#include <stdbool.h>
#include <stdint.h>
#include "skeltrack/sk_assign.h"
#include "skeltrack/sk_config.h"
#include "skeltrack/sk_posedb.h"
#include "skeltrack/sk_skeleton.h"
#include "skeltrack/sk_solve.h"
#include "skeltrack/sk_status.h"

/* Candidate new markers followed at once. */
#ifndef SK_MAX_CANDIDATES
#define SK_MAX_CANDIDATES 16U
#endif
/* Other segments a marker's association is compared with (parent, children). */
#ifndef SK_ALT_SEGS
#define SK_ALT_SEGS 4U
#endif
/* Frames in the optimization-error window lambda_N (paper VII-A). */
#ifndef SK_LAMBDA_N
#define SK_LAMBDA_N 50U
#endif
#if (SK_MAX_CANDIDATES < 1U) || (SK_MAX_CANDIDATES > 64U)
#error "SK_MAX_CANDIDATES must be in [1, 64]"
#endif
#if (SK_ALT_SEGS < 1U) || (SK_ALT_SEGS > 8U)
#error "SK_ALT_SEGS must be in [1, 8]"
#endif
#if (SK_LAMBDA_N < 1U) || (SK_LAMBDA_N > 1000U)
#error "SK_LAMBDA_N must be in [1, 1000]"
#endif

/* Labels of observations in a result, besides marker ids 0..n_markers-1. */
#define SK_LABEL_GHOST (-1)     /* not a marker (reflection, clutter, unknown) */
#define SK_LABEL_INVALID (-2)   /* non-finite coordinates: rejected */
#define SK_LABEL_DUPLICATE (-3) /* the same point as an earlier observation */
#define SK_LABEL_NONE (-4)      /* not processed (bad frame, not initialized) */

typedef enum {
    SK_INIT_TPOSE = 0,    /* standing-pose start: T-pose, A-pose, arms down */
    SK_INIT_KMEANS = 1,   /* quadruped k-means start (paper IV-B) */
    SK_INIT_POSEDB = 2,   /* pose-database start (paper IV-A) */
    SK_INIT_EXTERNAL = 3  /* the caller gives the first pose (sk_tracker_set_pose) */
} sk_init_method_t;

/* Result flags. */
#define SK_RF_TRACKING 0x01U  /* the tracker is tracking after this frame */
#define SK_RF_INIT 0x02U      /* initialized on this frame */
#define SK_RF_LOST 0x04U      /* tracking was lost on this frame */
#define SK_RF_BAD_FRAME 0x08U /* frame rejected (capacity, time) or judged bad */
#define SK_RF_NOCONV 0x10U    /* the solver hit its iteration cap */
#define SK_RF_EMPTY 0x20U     /* no valid observation */

/* One frame as the cameras deliver it. The core never modifies it. */
typedef struct {
    int64_t t_us;       /* capture time, microseconds, strictly increasing */
    uint32_t n_obs;     /* number of points; > SK_MAX_OBS is SK_E_CAPACITY */
    const float *xyz;   /* n_obs * 3 floats, metres, world frame, z up */
} sk_frame_t;

typedef struct {
    sk_init_method_t init_method;
    bool update;             /* Kalman update of offsets and segments (paper VI) */
    float gate_pred_m;       /* stage-1 gate around a marker's predicted position */
    float gate_speed_k;      /* stage-1 gate grows by this times the predicted step */
    float gate_miss_k;       /* stage 1: a marker left without a point costs this times its gate
                                squared (>= 1; 1 = a match at the gate's edge is worth nothing;
                                the other labeling assignments use 1; docs/algorithms.md 2) */
    float shift_max_m;       /* largest common jump of the cloud that stage 1 follows */
    float gate_skel_m;       /* stage-2 gate around the skeleton's prediction */
    float gate_skel_wide_m;  /* the same for segments with no labeled marker this frame */
    float outlier_m;         /* a labeled point further than this from its marker is dropped */
    float swap_near_m;       /* labeled points closer than this are checked for a swap */
    float innov_max_m;       /* an offset measurement further than this from R^_t is not fused */
    float dup_m;             /* points closer than this are duplicates */
    float new_marker_s;      /* a point must persist this long to become a marker */
    float reacquire_m;       /* such a point this close to a lost marker's prediction is that marker */
    float lik_init_min;      /* segment likelihood at or above which a point is on the body
                                (at initialization, and for points that ride a segment) */
    uint32_t lost_frames;    /* bad frames in a row that make a lost track */
    float vel_alpha;         /* smoothing of the pose velocities behind the temporal prior */
    float lost_min_fraction; /* labeled share of markers below which a frame is bad */
    float lost_cost_m;       /* RMS residual per labeled marker above which a frame is bad */
    float kf_fast_q;         /* process noise of R_t, m^2/s */
    float kf_fast_r;         /* measurement noise of R_t, m^2 */
    float kf_slow_q;         /* process noise of R^_t, m^2/s */
    float kf_slow_r;         /* measurement noise of R^_t, m^2 */
    float kf_tie_r;          /* how tightly R_t is held to R^_t, m^2 */
    float kf_init_var;       /* variance of an offset at initialization, m^2 */
    float seg_switch_ratio;  /* variance ratio that moves a marker to another segment */
    float seg_switch_min_m;  /* own-segment RMS spread below which it never moves */
    float seg_tau_s;         /* time constant of the association statistics */
    float height_m;          /* subject height for the standing start; 0 = estimate */
    float length_scale;      /* every distance of the tracking step (the gates above, the
                                outlier, swap, innovation, re-acquisition, lost-track and
                                segment-switch distances, and the labeling's own tolerances)
                                is this times its value for a human-sized body; 0 (default) =
                                from the model, sqrt(height / 1.75 m) for a biped, sqrt(height /
                                0.70 m) for a quadruped (1 for the built-in models;
                                docs/algorithms.md 3.7). Read at sk_tracker_init */
    float init_max_rms_m;    /* standing start declines above this fit RMS */
    float size_window_s;     /* size refinement after a standing or external start: one round, s; 0 = off
                                (docs/algorithms.md 6.4) */
    uint32_t size_rounds;    /* rounds of size refinement after a start */
    float size_info_min;     /* size information a round needs before it decides, m^2
                                (a subject standing still gathers next to none) */
    uint32_t init_window;    /* pose-database start: frames its candidates are tracked over
                                before the lowest lambda wins (paper IV-A), 1..SK_INIT_WINDOW;
                                1 (default) = decide on the first frame (docs/posedb.md) */
    bool init_hold;          /* standing start: search again held to the template (feet flat,
                                wrists straight, joints near the template) and keep that fit
                                when its RMS is within 4 mm of the free one; for subjects known
                                to stand as the template does (docs/algorithms.md 8.1); default on */
    sk_solve_params_t solve;
} sk_params_t;

typedef struct {
    uint8_t active;
    uint8_t segment;           /* zeta_t(m) */
    uint8_t seen_last;         /* labeled in the previous frame: 1, and its velocity known: SK_SEEN_VEL */
    uint8_t n_alt;
    uint8_t move_to;           /* the neighbour its point sat on after the last solves ... */
    uint8_t move_run;          /* ... in this many frames in a row (sk_label_move_check) */
    uint8_t xchg_with;         /* the marker of its segment its label looked exchanged with ... */
    uint8_t xchg_run;          /* ... in this many frames in a row (sk_label_exchange_check) */
    uint32_t unseen_frames;
    uint32_t seen_frames;
    sk_vec3_t pos_m;           /* last observed world position */
    sk_vec3_t vel_mps;         /* world velocity from the last observations */
    sk_vec3_t off_m;           /* R_t: offset in the segment frame (fast filter) */
    sk_vec3_t off_slow_m;      /* R^_t (slow filter) */
    float var_fast;            /* isotropic variances, m^2 */
    float var_slow;
    float spread_own;          /* running mean squared deviation on the own segment */
    uint8_t alt_seg[SK_ALT_SEGS];
    sk_vec3_t alt_mean[SK_ALT_SEGS];
    float alt_spread[SK_ALT_SEGS];
    /* rigidity: the distance to one partner marker on the own segment (slot
     * 0) and on each alternative (1 + k): partner id (-1 none), running mean
     * and spread of that distance, frames behind them */
    int16_t rig_partner[1U + SK_ALT_SEGS];
    uint16_t rig_n[1U + SK_ALT_SEGS];
    float rig_mean[1U + SK_ALT_SEGS];
    float rig_spread[1U + SK_ALT_SEGS];
} sk_marker_t;

/* An unlabeled point followed from frame to frame until it rides a segment
 * (a new marker) or is a lost one coming back (sk_label_candidates). Its
 * local statistics are kept on up to SK_CAND_SEGS segments at once: the one
 * it rides by likelihood when first seen, then the next most likely ones (a
 * wrist marker between forearm and hand rides only one of them). */
#define SK_CAND_SEGS 3U
typedef struct {
    uint8_t active;
    uint8_t segment;                    /* the segment it is promoted on */
    uint8_t n_seg;
    uint8_t seg[SK_CAND_SEGS];
    uint8_t holder;                     /* 1 + the marker that held its point in the frame before it started, 0 none */
    uint16_t frames;
    int64_t first_us;
    sk_vec3_t pos_m;
    sk_vec3_t local_mean[SK_CAND_SEGS]; /* mean offset in seg[k]'s frame */
    float local_spread[SK_CAND_SEGS];   /* mean squared deviation from it */
} sk_candidate_t;

typedef struct {
    uint32_t frames;           /* frames given to sk_tracker_step */
    uint32_t frames_tracked;   /* frames with a published pose */
    uint32_t bad_frames;
    uint32_t capacity_frames;  /* rejected: too many points */
    uint32_t time_frames;      /* rejected: time not increasing */
    uint32_t empty_frames;
    uint32_t nonfinite_obs;
    uint32_t duplicate_obs;
    uint32_t ghosts;
    uint32_t inits;
    uint32_t init_failures;
    uint32_t lost_events;
    uint32_t new_markers;
    uint32_t segment_changes;
    uint32_t solver_noconv;
    uint32_t outliers_dropped;
    uint32_t swaps_fixed;      /* stage-1 label exchanges the skeleton asked for */
    uint32_t labels_moved;     /* labels moved to a neighbouring marker of their segment after the solve */
    uint32_t labels_exchanged; /* pairs of labels of a segment exchanged back by their distances (before the solve) */
    uint32_t labels_claimed;   /* points taken from another segment's label by their distances (before the solve) */
    uint32_t ids_kept;         /* new markers under the id of the marker that held their point (sk_label_candidates) */
    uint32_t labels_released;  /* stage-1 labels given up for a returning marker of the segment */
    uint32_t reacquired;       /* lost markers recovered from persistent points */
    uint32_t shifts;           /* frames where the whole cloud jumped and was followed */
    uint32_t segment_shifts;   /* segments whose stage-1 predictions were moved by one translation */
    uint32_t reacquisitions;   /* frames where the body was found again by ICP of the skeleton */
    uint32_t limbs_reacquired; /* lost limbs found again by ICP of their joints */
    uint32_t limb_searches;    /* searches for a lost limb (found or not) */
    uint32_t innovations_rejected; /* offset updates skipped as implausible */
} sk_counters_t;

typedef struct {
    sk_status_t status;      /* SK_OK, SK_E_NOT_INITIALIZED, SK_E_LOST, SK_E_CAPACITY, SK_E_TIME, ... */
    uint32_t flags;          /* SK_RF_* */
    int64_t t_us;
    uint32_t n_obs;          /* observations of the frame (<= SK_MAX_OBS) */
    int16_t label[SK_MAX_OBS]; /* marker id or SK_LABEL_* per observation */
    uint32_t n_labeled;
    uint32_t n_ghosts;
    bool pose_valid;         /* pose and joints are published only when true */
    sk_pose_t pose;
    sk_vec3_t joints_m[SK_MAX_JOINTS];
    uint32_t n_joints;
    float cost;              /* f(C_t): sum of squared residuals + limit cost, m^2 */
    float lambda50;          /* mean f over the last SK_LAMBDA_N frames */
    uint32_t n_markers;
    uint8_t marker_segment[SK_MAX_MARKERS];
} sk_result_t;

/* Work areas of the initializations, one at a time. */
typedef struct {
    sk_vec3_t pred[SK_MAX_OBS];   /* predicted marker positions while labeling */
    float gate[SK_MAX_OBS];       /* their gates */
    float tmp[3U * SK_MAX_MARKERS]; /* scratch of the shift estimate */
    sk_pose_t best_pose;
    sk_pose_t pose;
    sk_model_t best_model;
    float best_rms_m;   /* fit RMS of the last standing-start attempt */
    sk_vec3_t km_pts[SK_MAX_OBS];  /* k-means start: the points below the centre of mass */
    uint8_t km_assign[SK_MAX_OBS]; /* k-means start: their clusters */
} sk_init_work_t;

typedef struct {
    const sk_model_t *model_ref; /* the model as given (unscaled) */
    sk_model_t model;            /* scaled to the subject */
    sk_params_t params;
    uint32_t initialized;        /* 0: waiting for initialization, 1: tracking */
    bool have_time;
    int64_t t_prev_us;
    float dt_s;
    sk_vec3_t frame_shift;       /* common jump of the cloud stage 1 followed this frame */
    sk_pose_t pose;              /* C_t */
    sk_pose_t pose_prev;         /* C_{t-1} while solving C_t */
    sk_pose_t pose_pred;         /* constant-velocity prediction of C_t */
    bool have_vel;               /* the velocities below are valid */
    sk_vec3_t vel_root_mps;      /* smoothed root velocity */
    sk_vec3_t vel_rot_rps[SK_MAX_SEGMENTS]; /* smoothed local angular velocities */
    sk_frames_t frames;          /* FK of pose */
    uint32_t n_markers;
    sk_marker_t marker[SK_MAX_MARKERS];
    sk_candidate_t cand[SK_MAX_CANDIDATES];
    float lambda_hist[SK_LAMBDA_N];
    uint32_t lambda_count;
    uint32_t lambda_pos;
    float lambda_sum;
    float cost_level;            /* running level of the per-marker cost */
    uint32_t bad_run;
    bool ext_pose_set;
    sk_pose_t ext_pose;
    float ext_height_m;
    float size_info;             /* size refinement: summed information of this round */
    float size_grad;             /* ... and its summed slope */
    float size_elapsed_s;        /* time into this round */
    uint32_t size_round;         /* rounds done since the start */
    sk_vec3_t size_u[SK_MAX_SEGMENTS]; /* each segment's origin less the root's at the start, in its frame */
    int64_t limb_next_us[SK_MAX_SEGMENTS]; /* a limb searched for in vain is not searched again before this time */
    uint8_t limb_turn[SK_MAX_SEGMENTS];    /* the turned start a limb's next search tries (1 .. SK_LIMB_STARTS-1) */
    uint8_t limb_db[SK_MAX_SEGMENTS];      /* 1: a limb's last search tried the pose-database start (they alternate with the turns) */
    float limb_lost_m[SK_MAX_SEGMENTS];    /* > 0: the limb from this segment down was lost at this frame's limb check; its reach from the segment's joint */
    sk_counters_t count;
    /* per-frame work */
    uint32_t n_valid;
    sk_vec3_t obs[SK_MAX_OBS];
    int16_t obs_label[SK_MAX_OBS];
    uint8_t obs_state[SK_MAX_OBS];
    int16_t marker_obs[SK_MAX_MARKERS]; /* observation labeled to each marker this frame, or -1 */
    int16_t seg_first[SK_MAX_SEGMENTS];  /* lowest id labeled on each segment this frame, or -1 ... */
    int16_t seg_second[SK_MAX_SEGMENTS]; /* ... and the next (the update step's rigidity partners,
                                            sk_kalman_seg_partners) */
    int16_t rows[SK_MAX_OBS];
    int16_t cols[SK_MAX_OBS];
    int16_t r2c[SK_MAX_OBS];
    int16_t tg_obs[SK_MAX_TARGETS];
    float cost[SK_MAX_MARKERS * SK_MAX_OBS];
    sk_assign_work_t aw;
    sk_target_t tg[SK_MAX_TARGETS];
    sk_solve_work_t sw;
    sk_init_work_t iw;
    sk_posedb_work_t pdb;        /* pose-database start: the database view and its work area */
} sk_tracker_t;

/* Defaults (documented in docs/algorithms.md). */
void sk_params_default(sk_params_t *p);

/*
 * Initialize a tracker for model m (validated; kept by pointer, must outlive
 * the tracker). p may be NULL for defaults. Returns SK_OK, SK_E_ARG or the
 * model's validation status.
 */
sk_status_t sk_tracker_init(sk_tracker_t *t, const sk_params_t *p, const sk_model_t *m);

/*
 * Process one frame. out is always filled (labels SK_LABEL_NONE when the
 * frame was not processed). Returns:
 *   SK_OK                 labels and pose published (pose_valid may still be
 *                         false on a bad frame, flagged SK_RF_BAD_FRAME)
 *   SK_E_NOT_INITIALIZED  waiting for a successful initialization
 *   SK_E_LOST             tracking lost on this frame; re-initialization runs
 *                         on the following frames
 *   SK_E_CAPACITY         more than SK_MAX_OBS points: frame skipped
 *   SK_E_TIME             t_us not after the previous frame: frame skipped
 *   SK_E_ARG              NULL arguments
 * Every status leaves the tracker usable for the next frame.
 */
sk_status_t sk_tracker_step(sk_tracker_t *t, const sk_frame_t *in, sk_result_t *out);

/*
 * Give the tracker its first pose (SK_INIT_EXTERNAL, e.g. from ground truth
 * to measure tracking apart from initialization). height_m scales the model
 * (the pose is in the scaled model's terms). The next step initializes from
 * it. Returns SK_OK, SK_E_ARG, SK_E_NONFINITE.
 */
sk_status_t sk_tracker_set_pose(sk_tracker_t *t, const sk_pose_t *pose, float height_m);

/*
 * Give the pose-database start (SK_INIT_POSEDB) its database: size bytes at
 * db in the format of docs/posedb.md, read in place (never copied; the
 * memory must outlive the tracker or the next call). Call after
 * sk_tracker_init (which forgets it); db == NULL with size 0 removes it.
 * Without a database the start declines every frame. Returns SK_OK,
 * SK_E_ARG (NULL t, NULL db with size > 0), SK_E_FORMAT (malformed,
 * truncated, bad checksum), SK_E_CAPACITY (more segments than
 * SK_MAX_SEGMENTS), SK_E_DIM (built for another model); on error the
 * tracker has no database.
 */
sk_status_t sk_tracker_set_posedb(sk_tracker_t *t, const uint8_t *db, size_t size);

/* Force re-initialization on the next frame (markers forgotten). */
void sk_tracker_reset(sk_tracker_t *t);

/*
 * Segment likelihood L(s|z) in (0, 1]: how well point z fits on the skin of
 * segment s of a posed model (docs/algorithms.md):
 *   d = distance from z to the bone line segment, r = segment radius,
 *   sigma = 0.5 r + 0.01 m,  L = exp(-0.5 ((d - r) / sigma)^2).
 */
float sk_segment_likelihood(const sk_model_t *m, const sk_frames_t *f, uint32_t seg, sk_vec3_t z);

/* The most likely segment of z and its likelihood. */
uint32_t sk_segment_best(const sk_model_t *m, const sk_frames_t *f, sk_vec3_t z, float *lik_out);

/* The segment a marker at z is taken to ride (a start's markers, new
 * markers): the most likely one, where lying beyond a bone's end, along the
 * bone, counts against it as a Gaussian of the same width as L's; a point
 * between two segments' bones (an ankle, an elbow) goes to the one it lies
 * beside rather than beyond. Its likelihood L in *lik_out. */
uint32_t sk_segment_ridden(const sk_model_t *m, const sk_frames_t *f, sk_vec3_t z, float *lik_out);

#endif /* SKELTRACK_SK_TRACKER_H */
