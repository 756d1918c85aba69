/*
 * sk_internal.h - functions shared by the tracker's modules (labeling,
 * update, initializations). Not part of the public API.
 */
#ifndef SKELTRACK_SK_INTERNAL_H
#define SKELTRACK_SK_INTERNAL_H

#include "skeltrack/sk_tracker.h"

/* obs_state values of the per-frame work arrays */
#define SK_OBS_VALID 0U
#define SK_OBS_INVALID 1U
#define SK_OBS_DUPLICATE 2U
/* sk_marker_t.seen_last: seen in the last two frames, its velocity known */
#define SK_SEEN_VEL 2U

/* sk_kalman.c: the offset filters of one marker (paper VI). */
void sk_kalman_marker_start(sk_marker_t *mk, sk_vec3_t local_m, float init_var);
void sk_kalman_marker_update(sk_marker_t *mk, const sk_params_t *p, sk_vec3_t local_m, float dt_s);
/* Association statistics and the change of segment; returns true when the
 * marker moved to another segment. t->seg_first / seg_second must be current
 * (sk_kalman_seg_partners). */
bool sk_kalman_marker_assoc(sk_marker_t *mk, uint32_t id, const sk_tracker_t *t, sk_vec3_t z, float dt_s);
/* The other segments a marker is compared with: its segment's parent and
 * children, then the most likely other segments at z (pose f). */
void sk_kalman_marker_alts(sk_marker_t *mk, const sk_model_t *m, const sk_frames_t *f, sk_vec3_t z);
/* t->seg_first / seg_second of segment seg (seg >= SK_MAX_SEGMENTS: of every
 * segment) from this frame's labels. */
void sk_kalman_seg_partners(sk_tracker_t *t, uint32_t seg);

/* sk_label.c: labeling of t->obs into t->obs_label (paper V-A). */
/* Stage 1 (each segment's predictions first moved by its segment shift,
 * when one explains more rows); returns the common shift of the cloud it
 * applied (zero mostly). */
sk_vec3_t sk_label_stage_pred(sk_tracker_t *t);
uint32_t sk_label_stage_skeleton(sk_tracker_t *t);
/* Re-acquisition: clear every label, then label every active marker from its
 * position on the skeleton's current frames (t->frames) within gate_m. With
 * shift_out, the predictions are first moved by the common shift of the
 * cloud (centroids, then translation ICP), which is returned. */
uint32_t sk_label_reacquire(sk_tracker_t *t, float gate_m, sk_vec3_t *shift_out);
/* Limb re-acquisition: clear the labels of the active markers on the
 * segments flagged in in_sub (SK_MAX_SEGMENTS entries), then label them from
 * their positions on t->frames within gate_m, on points no other marker
 * holds; returns the labels made. */
uint32_t sk_label_subtree(sk_tracker_t *t, const uint8_t *in_sub, float gate_m);
/* largest common shift the re-acquisition follows (a capture volume) */
#define SK_REACQ_SHIFT_MAX_M 50.0f
/* Exchange stage-1 labels of nearby markers when the skeleton's prediction
 * clearly prefers it, and a label on the wrong one of two close markers of a
 * segment whose other found no point (half pairs, by the pair's direction);
 * returns the exchanges made. */
uint32_t sk_label_swap_check(sk_tracker_t *t);
/* Before the solve (predictions from t->pose_pred): a stage-1 label whose
 * point lies clearly nearer where a returning marker of the same segment
 * (active, unlabeled, not seen in the last frame) should be than to its own
 * marker is given up, for stage 2 to decide; returns the labels given up. */
uint32_t sk_label_return_check(sk_tracker_t *t);
/* Before the solve, from distances alone: two labels of a segment whose
 * points' distances to the segment's other labels fit each other's offsets
 * clearly better than their own, SK_XCHG_FRAMES frames in a row, are
 * exchanged; an unlabeled marker whose offsets' distances to two labels of
 * its segment a point of another segment's marker fits takes it (the claim
 * check); returns the exchanges and claims made. */
uint32_t sk_label_exchange_check(sk_tracker_t *t);
/* After a solve (t->frames at this frame's pose): a label whose point lies
 * far from its marker (SK_MOVE_MIN_M) and clearly nearer where an unlabeled
 * marker of the same segment should be moves to that marker (the label went
 * to the wrong one of two neighbours, e.g. when a limb moved further than
 * the gate in one frame); returns the labels moved. */
uint32_t sk_label_move_check(sk_tracker_t *t);
void sk_label_candidates(sk_tracker_t *t, int64_t t_us);
/* Median of n floats (v sorted in place by insertion; the upper median,
 * v[n / 2]; 0 for n = 0). */
float sk_median_inplace(float *v, uint32_t n);

/* sk_tracker.c: after stage 1 (t->tg[0..n_tg) the targets of its labels),
 * segments no labeled marker depends on, and subtrees with at least three
 * active markers of which fewer than two are labeled, keep their rotation of
 * t->pose_prev in t->pose_pred instead of the extrapolated one: nothing would
 * stop them drifting at their old velocity. */
void sk_tracker_hold_free(sk_tracker_t *t, uint32_t n_tg);

/* sk_init_tpose.c: standing-pose initialization; fills t->model (scaled) and
 * *pose. SK_E_CANNOT_INIT when the frame does not show a standing subject. */
sk_status_t sk_init_tpose(sk_tracker_t *t, sk_pose_t *pose);

/* sk_init_kmeans.c: quadruped k-means start (paper IV-B); fills t->model (scaled)
 * and *pose. SK_E_CANNOT_INIT when the frame does not show a standing quadruped. */
sk_status_t sk_init_kmeans(sk_tracker_t *t, sk_pose_t *pose);

/* sk_posedb.c: pose-database start (paper IV-A) from t->pdb.db; fills t->model
 * (scaled) and *pose. SK_E_CANNOT_INIT without a database, with too few
 * points, or when no database pose fits within init_max_rms_m. */
sk_status_t sk_init_posedb(sk_tracker_t *t, sk_pose_t *pose);
/* The heading choice of its stage 5 (docs/posedb.md section 4, step 5): the
 * finished candidate turned round (score fit_turn, limb implausibility
 * dev_turn, rad^2) replaces the finished winner (fit_win, dev_win) when its
 * score is lower and its limbs are less implausible by PDB_TURN_DEV, or, with
 * a score below PDB_TURN_FIT times the winner's, less implausible at all. */
bool sk_posedb_turn_wins(float fit_win, float dev_win, float fit_turn, float dev_turn);
/* A start for the tracker's limb search (docs/algorithms.md 3.1b) from the
 * database t->pdb.db: the local rotations of the limb's segments (in_sub,
 * top segment s) in every record (strided to at most PDB_LIMB_MAX), the rest
 * of the body as *pose has it, placing the limb's active markers; scored by
 * each marker's squared distance to the nearest unlabeled point within reach
 * of s, capped. Returns true, with *out = *pose but for the best record's
 * rotations of the limb, when that scores below *pose as it is; false (*out
 * untouched) without a database or when none does. */
bool sk_posedb_limb_start(sk_tracker_t *t, uint32_t s, const uint8_t *in_sub, float reach, const sk_pose_t *pose,
                          sk_pose_t *out);

/* sk_init_fit.c: the closest skin point of segment seg to z, in the
 * segment's frame (the ICP target of the model-fitting starts). */
sk_vec3_t sk_init_skin_local(const sk_model_t *m, const sk_frames_t *f, uint32_t seg, sk_vec3_t z);
/* Distance of z from the bone of its most likely segment (pose f of m),
 * whose index goes to *seg and radius to *radius_m. */
float sk_init_bone_dist(const sk_model_t *m, const sk_frames_t *f, sk_vec3_t z, uint32_t *seg, float *radius_m);
/* Score of t->model at pose against the valid points: mean squared distance
 * of each point from the skin of its best segment (capped), plus a term for
 * each limb segment or head no point lies on (a short trunk or neck segment
 * often carries no marker of its own: counting it made the standing start
 * prefer fits turned round or of the wrong size that happen to put a point
 * on it); *rms_out gets the RMS distance. Updates t->frames. */
float sk_init_fit_score(sk_tracker_t *t, const sk_pose_t *pose, float *rms_out);
/* The same with its distances (the residual cap, the empty-segment term)
 * scaled by len, for bodies smaller than a person or a sheep; every segment
 * counts as empty there (the pose-database start). */
float sk_init_fit_score_at(sk_tracker_t *t, const sk_pose_t *pose, float len, float *rms_out);

/* The ICP of the model-fitting starts: c->iters rounds (at most
 * SK_INIT_ICP_MAX_ITERS) of attaching every valid point at least c->lik_use
 * likely to its most likely segment's closest skin point and solving (5 LM
 * iterations, Huber c->huber_m, prior when not NULL); stops when fewer than
 * c->min_points attach. With c->rest_end_w > 0 every hand and foot
 * (limb_level 3) also gets a virtual target of that weight pulling its end
 * to where the rest pose would put it relative to its parent: a standing
 * subject's feet are flat and its wrists straight, which three markers on a
 * short segment do not pin down on their own. */
#define SK_INIT_ICP_MAX_ITERS 20U
typedef struct {
    uint32_t iters;
    uint32_t min_points;
    float lik_use;
    float huber_m;
    float rest_end_w;
    float prior_w;        /* > 0: w_prior and w_prior_free of the solve (m^2/rad^2) */
} sk_init_icp_t;
void sk_init_icp(sk_tracker_t *t, sk_pose_t *pose, const sk_init_icp_t *c, const sk_pose_t *prior);

/* sk_segment.c: appends to list[n..n_max) the segments most likely at z
 * (likelihood above lik_min, best first, ties by index) that are neither
 * skip nor already in list[0..n); limbs_only leaves out trunk, neck and head
 * segments. Returns the new count. (A marker's alternatives, a candidate's
 * segments.) */
uint32_t sk_segment_more_likely(const sk_model_t *m, const sk_frames_t *f, sk_vec3_t z, uint32_t skip, bool limbs_only,
                                float lik_min, uint8_t *list, uint32_t n, uint32_t n_max);

/* sk_tracker.c: the square of the tracking step's length scale (distances
 * compared squared scale by it; docs/algorithms.md 3.7). */
float sk_length_scale2(const sk_tracker_t *t);
/* sk_tracker.c: fit targets to the pose with the tracker's solver. */
sk_status_t sk_tracker_solve(sk_tracker_t *t, uint32_t n_tg, sk_pose_t *pose, const sk_pose_t *prior,
                             sk_solve_info_t *info);

#endif /* SKELTRACK_SK_INTERNAL_H */
