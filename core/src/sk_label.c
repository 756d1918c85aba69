/*
 * sk_label.c - labeling (paper V-A): which observation is which marker.
 *
 * Stage 1 assigns observations to the markers seen in the previous frame,
 * by squared distance to the position their velocity predicts (optimal
 * assignment, gated; a segment's predictions first moved by one
 * translation when that explains more of them). Stage 2 assigns the
 * leftovers to the other markers by distance to where the current skeleton
 * estimate puts them (reappearing markers). What is left is a ghost; a ghost that persists on the body for
 * new_marker_s becomes a new marker (capacity permitting).
 */
#include "sk_internal.h"

#include <math.h>
#include <stddef.h>

/* a stage-1 label this far (m) from its marker's prediction may belong to
 * another marker of the segment ... */
#define SK_MOVE_MIN_M 0.015f
/* ... whose prediction is nearer by this ratio of squared distances, */
#define SK_MOVE_RATIO 0.25f
/* ... in this many frames in a row */
#define SK_MOVE_FRAMES 3U
/* the return check: a label this far (m) from its marker's prediction is
 * also judged relative to its segment's other labels (the predicted pose's
 * translation error cancels) */
#define SK_RETURN_REL_M 0.025f
/* two lost markers equally near a returning point: the one whose distances to
 * the markers seen on its segment match within this RMS takes it */
#define LOST_DIST_TOL_M 0.015f
/* a candidate whose distances to the markers seen on a lost marker's segment
 * match that marker's offsets within this RMS (m) is that marker */
#define LOST_FIT_TOL_M 0.01f
/* ... seen for this long (s): a returning marker needs no new_marker_s */
#define LOST_RETURN_S 0.05f
/* the swap check's half pairs: the unlabeled point at a pair's distance
 * from its labeled marker's point, within this (m) */
#define SK_HALF_TOL_M 0.010f
/* ... and when its direction is turned by more than acos(sqrt(this)) from the pair's (0.64: 143 degrees) */
#define SK_HALF_COS2 0.64f
/* the exchange check: the labels of two markers of a segment, as they are,
 * miss the offsets' distances to the segment's other labels by more than
 * SK_XCHG_OFF_M RMS, exchanged by at most SK_XCHG_FIT_M and by less than
 * SK_XCHG_RATIO of the squared mismatch, SK_XCHG_FRAMES frames in a row */
#define SK_XCHG_OFF_M 0.005f
#define SK_XCHG_FIT_M 0.003f
#define SK_XCHG_RATIO 0.25f
#define SK_XCHG_FRAMES 4U
/* an unlabeled point stands in for the third marker only when no point fits
 * its distances to the two labels as they are within this (m) */
#define SK_XCHG_POINT_OFF_M 0.015f
/* Stage 1's segment shift (docs/algorithms.md 3.1): a segment with at least
 * SK_SEG_SHIFT_ROWS rows whose velocity predictions miss their points moves
 * them by one translation when that explains (a point within
 * SK_SEG_SHIFT_TOL_M of a shifted prediction) at least SK_SEG_SHIFT_AGREE
 * rows and more than no shift does. Of a segment, its first
 * SK_SEG_SHIFT_MAX_ROWS rows and SK_SEG_SHIFT_MAX_PTS points near them are
 * looked at (bounds the work and the stack). */
#define SK_SEG_SHIFT_ROWS 3U
#define SK_SEG_SHIFT_AGREE 2U
#define SK_SEG_SHIFT_TOL_M 0.015f
#define SK_SEG_SHIFT_MAX_ROWS 8U
#define SK_SEG_SHIFT_MAX_PTS 24U
/* Stage 2 on a segment that holds no label (docs/algorithms.md 3.3): a
 * marker there is offered only when its nearest unlabeled point is clearly
 * the nearest (squared distance below SK_STAGE2_CLEAR times the second
 * nearest's) and no other unlabeled marker is predicted about as near to
 * that point (squared distance below 1 / SK_STAGE2_CLEAR times its). */
#define SK_STAGE2_CLEAR 0.35f

/* A candidate rides a segment while its offset there spreads less than
 * CAND_RIDE_M (RMS); after 20 frames beyond CAND_DROP_M on every segment it
 * follows, it starts over. Segments it follows besides the one it rides by
 * likelihood above CAND_ALT_LIK_MIN when it is first seen. */
#define CAND_RIDE_M 0.01f
#define CAND_DROP_M 0.02f
#define CAND_ALT_LIK_MIN 0.05f

/* Assign rows (markers, predicted positions pred[], gates gate[]) to the
 * still-unlabeled valid observations; returns the number of labels made.
 * A row's cost beyond its own gate is its "unassigned" cost, miss_k times the
 * gate squared. */
static uint32_t assign_gated(sk_tracker_t *t, const sk_vec3_t *pred, const float *gate, uint32_t n_rows,
                             float miss_k)
{
    uint32_t n_cols = 0U;
    uint32_t i;
    uint32_t j;
    uint32_t made = 0U;
    for (j = 0U; j < t->n_valid; j++) {
        if ((t->obs_state[j] == SK_OBS_VALID) && (t->obs_label[j] == SK_LABEL_NONE)) {
            t->cols[n_cols] = (int16_t)j;
            n_cols++;
        }
    }
    for (i = 0U; i < n_rows; i++) {
        float g2 = gate[i] * gate[i];
        float miss = g2 * miss_k;
        for (j = 0U; j < n_cols; j++) {
            float d2 = sk_vec3_dist2(pred[i], t->obs[t->cols[j]]);
            t->cost[(i * n_cols) + j] = (d2 < g2) ? d2 : miss;
        }
    }
    if ((n_rows > 0U) && (n_cols > 0U) && (sk_assign_solve(t->cost, n_rows, n_cols, t->r2c, &t->aw) == SK_OK)) {
        for (i = 0U; i < n_rows; i++) {
            int16_t c = t->r2c[i];
            uint32_t cj = (c >= 0) ? (uint32_t)(int32_t)c : 0U;
            if ((c >= 0) && (t->cost[(i * n_cols) + cj] < (gate[i] * gate[i]))) {
                uint32_t o = (uint32_t)t->cols[cj];
                uint32_t mk = (uint32_t)t->rows[i];
                t->obs_label[o] = (int16_t)mk;
                t->marker_obs[mk] = (int16_t)o;
                made++;
            }
        }
    }
    return made;
}

float sk_median_inplace(float *v, uint32_t n)
{
    uint32_t i;
    for (i = 1U; i < n; i++) {
        float x = v[i];
        uint32_t j = i;
        while ((j > 0U) && (v[j - 1U] > x)) {
            v[j] = v[j - 1U];
            j--;
        }
        v[j] = x;
    }
    return (n > 0U) ? v[n / 2U] : 0.0f;
}

/* The whole cloud moved far beyond the predictions (a jump of the subject or
 * of the calibration): estimate the common shift from each prediction's
 * nearest point and return it (zero when there is no clear one). */
/* Median displacement from each shifted prediction to its nearest point
 * within radius_m; *n_out gets how many predictions found one. */
static sk_vec3_t nn_median(sk_tracker_t *t, const sk_vec3_t *pred, uint32_t n_rows, sk_vec3_t shift, float radius_m,
                           uint32_t *n_out)
{
    float *dx = t->iw.tmp;
    float *dy = &t->iw.tmp[SK_MAX_MARKERS];
    float *dz = &t->iw.tmp[(size_t)2U * (size_t)SK_MAX_MARKERS];
    uint32_t n = 0U;
    uint32_t i;
    uint32_t j;
    sk_vec3_t med = sk_vec3(0.0f, 0.0f, 0.0f);
    for (i = 0U; (i < n_rows) && (i < SK_MAX_MARKERS); i++) {
        sk_vec3_t p = sk_vec3_add(pred[i], shift);
        float bd = radius_m * radius_m;
        int32_t bj = -1;
        for (j = 0U; j < t->n_valid; j++) {
            if (t->obs_state[j] == SK_OBS_VALID) {
                float d2 = sk_vec3_dist2(p, t->obs[j]);
                if (d2 < bd) {
                    bd = d2;
                    bj = (int32_t)j;
                }
            }
        }
        if (bj >= 0) {
            sk_vec3_t d = sk_vec3_sub(t->obs[bj], p);
            dx[n] = d.x;
            dy[n] = d.y;
            dz[n] = d.z;
            n++;
        }
    }
    if (n > 0U) {
        med = sk_vec3(sk_median_inplace(dx, n), sk_median_inplace(dy, n), sk_median_inplace(dz, n));
    }
    *n_out = n;
    return med;
}

/* The whole cloud moved far beyond the predictions (a jump of the subject or
 * of the calibration): start from the difference of the centroids of the
 * points and of the predictions, then refine a few times by the median
 * displacement to the nearest point (a translation-only ICP). Returns the
 * shift, zero when there is no clear one. */
static sk_vec3_t common_shift(sk_tracker_t *t, const sk_vec3_t *pred, uint32_t n_rows, float max_m)
{
    sk_vec3_t cp = sk_vec3(0.0f, 0.0f, 0.0f);
    sk_vec3_t co = sk_vec3(0.0f, 0.0f, 0.0f);
    sk_vec3_t shift = sk_vec3(0.0f, 0.0f, 0.0f);
    uint32_t no = 0U;
    uint32_t i;
    uint32_t n = 0U;
    for (i = 0U; i < n_rows; i++) {
        cp = sk_vec3_add(cp, pred[i]);
    }
    for (i = 0U; i < t->n_valid; i++) {
        if (t->obs_state[i] == SK_OBS_VALID) {
            co = sk_vec3_add(co, t->obs[i]);
            no++;
        }
    }
    if ((n_rows >= 4U) && (no >= 4U)) {
        uint32_t it;
        shift = sk_vec3_sub(sk_vec3_scale(co, 1.0f / (float)no), sk_vec3_scale(cp, 1.0f / (float)n_rows));
        for (it = 0U; it < 4U; it++) {
            float radius = (it == 0U) ? 0.25f : 0.10f;
            sk_vec3_t med = nn_median(t, pred, n_rows, shift, radius, &n);
            shift = sk_vec3_add(shift, med);
        }
        if ((n < 4U) || !(sk_vec3_norm(shift) <= max_m)) {
            shift = sk_vec3(0.0f, 0.0f, 0.0f);
        }
    }
    return shift;
}

static void clear_labels(sk_tracker_t *t)
{
    uint32_t m;
    for (m = 0U; m < t->n_markers; m++) {
        int16_t o = t->marker_obs[m];
        if (o >= 0) {
            t->obs_label[o] = SK_LABEL_NONE;
            t->marker_obs[m] = -1;
        }
    }
}

/* Rows rr[0 .. nr) of one segment, their predictions moved by c: how many
 * have one of the points pp[0 .. np) within tol2 (squared), the sum of those
 * squared distances in *sse and the mean of those residuals in *mean. */
static uint32_t shift_inliers(const sk_tracker_t *t, const sk_vec3_t *pred, const uint8_t *rr, uint32_t nr,
                              const int16_t *pp, uint32_t np, sk_vec3_t c, float tol2, float *sse, sk_vec3_t *mean)
{
    uint32_t k;
    uint32_t j;
    uint32_t n = 0U;
    sk_vec3_t acc = sk_vec3(0.0f, 0.0f, 0.0f);
    *sse = 0.0f;
    for (k = 0U; k < nr; k++) {
        sk_vec3_t p = sk_vec3_add(pred[rr[k]], c);
        float bd = tol2;
        int32_t bj = -1;
        for (j = 0U; j < np; j++) {
            float d2 = sk_vec3_dist2(p, t->obs[pp[j]]);
            if (d2 < bd) {
                bd = d2;
                bj = (int32_t)pp[j];
            }
        }
        if (bj >= 0) {
            n++;
            *sse += bd;
            acc = sk_vec3_add(acc, sk_vec3_sub(t->obs[bj], p));
        }
    }
    *mean = (n > 0U) ? sk_vec3_scale(acc, 1.0f / (float)n) : acc;
    return n;
}

/* Whether every row rr[0 .. nr) has some valid point within tol2 (squared)
 * of its prediction: then no shift can explain more (the usual case, so
 * each row stops at its first such point). */
static bool rows_explained(const sk_tracker_t *t, const sk_vec3_t *pred, const uint8_t *rr, uint32_t nr, float tol2)
{
    bool all = true;
    uint32_t k;
    uint32_t j;
    for (k = 0U; (k < nr) && all; k++) {
        bool hit = false;
        for (j = 0U; (j < t->n_valid) && !hit; j++) {
            hit = (t->obs_state[j] == SK_OBS_VALID) && (sk_vec3_dist2(pred[rr[k]], t->obs[j]) < tol2);
        }
        all = hit;
    }
    return all;
}

/* The segment shift [skeltrack] (docs/algorithms.md 3.1) of segment sg's
 * stage-1 rows: the translation, tried from every row to every point in its
 * gate, that explains most rows (then: the lowest sum of squares), refined
 * by the mean residual of the rows it explains; applied to pred[] when it
 * explains at least SK_SEG_SHIFT_AGREE rows and more than no shift does.
 * Returns true when it was applied. */
static bool segment_shift(const sk_tracker_t *t, sk_vec3_t *pred, const float *gate, uint32_t n_rows, uint32_t sg)
{
    uint8_t rr[SK_SEG_SHIFT_MAX_ROWS];
    int16_t pp[SK_SEG_SHIFT_MAX_PTS];
    float tol2 = SK_SEG_SHIFT_TOL_M * SK_SEG_SHIFT_TOL_M * sk_length_scale2(t);
    float reach = 0.0f;
    /* only read once a shift explaining more than n0 rows has set it */
    float best_sse = -1.0f;
    sk_vec3_t best = sk_vec3(0.0f, 0.0f, 0.0f);
    sk_vec3_t best_mean = sk_vec3(0.0f, 0.0f, 0.0f);
    uint32_t nr = 0U;
    uint32_t np = 0U;
    uint32_t n0 = 0U;
    uint32_t best_n = 0U;
    uint32_t i;
    uint32_t j;
    bool open = false;
    for (i = 0U; (i < n_rows) && (nr < SK_SEG_SHIFT_MAX_ROWS); i++) {
        if (t->marker[t->rows[i]].segment == sg) {
            rr[nr] = (uint8_t)i;
            reach = (gate[i] > reach) ? gate[i] : reach;
            nr++;
        }
    }
    if ((nr >= SK_SEG_SHIFT_ROWS) && !rows_explained(t, pred, rr, nr, tol2)) {
        /* a shift moves a prediction by less than the largest gate: only
         * points that near any row can explain one. The distances to the
         * rows are taken again here (rows_explained stops early, the usual
         * case costs it alone); n0 counts the rows explained unshifted */
        float r = reach + (SK_SEG_SHIFT_TOL_M * t->params.length_scale);
        uint8_t hit[SK_SEG_SHIFT_MAX_ROWS];
        for (i = 0U; i < nr; i++) {
            hit[i] = 0U;
        }
        for (j = 0U; (j < t->n_valid) && (np < SK_SEG_SHIFT_MAX_PTS); j++) {
            bool near = false;
            for (i = 0U; (i < nr) && (t->obs_state[j] == SK_OBS_VALID); i++) {
                float d2 = sk_vec3_dist2(pred[rr[i]], t->obs[j]);
                near = near || (d2 < (r * r));
                hit[i] = (d2 < tol2) ? 1U : hit[i];
            }
            if (near) {
                pp[np] = (int16_t)j;
                np++;
            }
        }
        for (i = 0U; i < nr; i++) {
            n0 += hit[i];
        }
        /* a shift is kept only if it explains more rows than none does, so
         * the best is sought among those alone */
        best_n = n0;
        open = true;
    }
    for (i = 0U; (i < nr) && open; i++) {
        float g2 = gate[rr[i]] * gate[rr[i]];
        for (j = 0U; j < np; j++) {
            sk_vec3_t c = sk_vec3_sub(t->obs[pp[j]], pred[rr[i]]);
            if (sk_vec3_dot(c, c) < g2) {
                float sse = 0.0f;
                sk_vec3_t mean;
                uint32_t n = shift_inliers(t, pred, rr, nr, pp, np, c, tol2, &sse, &mean);
                if ((n > best_n) || ((n == best_n) && (n > n0) && (sse < best_sse))) {
                    best_n = n;
                    best_sse = sse;
                    best = c;
                    best_mean = mean;
                }
            }
        }
    }
    open = open && (best_n >= SK_SEG_SHIFT_AGREE) && (best_n > n0);
    if (open) {
        sk_vec3_t c = sk_vec3_add(best, best_mean);
        for (i = 0U; i < nr; i++) {
            pred[rr[i]] = sk_vec3_add(pred[rr[i]], c);
        }
    }
    return open;
}

sk_vec3_t sk_label_stage_pred(sk_tracker_t *t)
{
    uint32_t n_rows = 0U;
    uint32_t m;
    uint32_t made;
    sk_vec3_t shift = sk_vec3(0.0f, 0.0f, 0.0f);
    sk_vec3_t *pred = t->iw.pred;
    float *gate = t->iw.gate;
    uint8_t per_seg[SK_MAX_SEGMENTS];
    for (m = 0U; m < t->n_markers; m++) {
        const sk_marker_t *mk = &t->marker[m];
        if ((mk->active != 0U) && (mk->seen_last != 0U)) {
            sk_vec3_t step = sk_vec3_scale(mk->vel_mps, t->dt_s);
            pred[n_rows] = sk_vec3_add(mk->pos_m, step);
            /* the prediction is less certain the faster the marker moves */
            gate[n_rows] = t->params.gate_pred_m + (t->params.gate_speed_k * sk_vec3_norm(step));
            t->rows[n_rows] = (int16_t)m;
            n_rows++;
        }
    }
    /* a fast limb's markers miss their velocity predictions by about the
     * same step (a hand at 30 Hz: 30-40 mm, its markers 40 mm apart); one
     * translation a segment takes most of it out (docs/algorithms.md 3.1) */
    for (m = 0U; m < SK_MAX_SEGMENTS; m++) {
        per_seg[m] = 0U;
    }
    for (m = 0U; m < n_rows; m++) {
        uint32_t sg = t->marker[t->rows[m]].segment;
        per_seg[sg] = (per_seg[sg] < 255U) ? (uint8_t)(per_seg[sg] + 1U) : per_seg[sg];
    }
    for (m = 0U; m < t->model.n_segments; m++) {
        if ((per_seg[m] >= SK_SEG_SHIFT_ROWS) && segment_shift(t, pred, gate, n_rows, m)) {
            t->count.segment_shifts++;
        }
    }
    /* a marker left without a point costs more than a match at its gate's
     * edge: two markers of a pair each matched a little off beat one matched
     * close and the other left out (docs/algorithms.md 2) */
    made = assign_gated(t, pred, gate, n_rows, t->params.gate_miss_k);
    if ((n_rows >= 4U) && ((2U * made) < n_rows)) {
        /* most predictions found nothing: try them shifted by the cloud's
         * common motion, and keep that if it explains more */
        shift = common_shift(t, pred, n_rows, t->params.shift_max_m);
        if (sk_vec3_norm(shift) > t->params.gate_pred_m) {
            uint32_t i;
            clear_labels(t);
            for (i = 0U; i < n_rows; i++) {
                pred[i] = sk_vec3_add(pred[i], shift);
            }
            if (assign_gated(t, pred, gate, n_rows, t->params.gate_miss_k) > made) {
                t->count.shifts++;
            } else {
                clear_labels(t);
                for (i = 0U; i < n_rows; i++) {
                    pred[i] = sk_vec3_sub(pred[i], shift);
                }
                (void)assign_gated(t, pred, gate, n_rows, t->params.gate_miss_k);
                shift = sk_vec3(0.0f, 0.0f, 0.0f);
            }
        } else {
            shift = sk_vec3(0.0f, 0.0f, 0.0f);
        }
    }
    return shift;
}

/* Rows for the active markers (on the segments flagged in in_sub; NULL:
 * all) at their positions on t->frames, gate gate_m each; their labels are
 * cleared first. Returns the rows made (into t->iw.pred, t->iw.gate,
 * t->rows). */
static uint32_t frame_rows(sk_tracker_t *t, const uint8_t *in_sub, float gate_m)
{
    uint32_t n_rows = 0U;
    uint32_t m;
    for (m = 0U; m < t->n_markers; m++) {
        const sk_marker_t *mk = &t->marker[m];
        if ((mk->active != 0U) && ((in_sub == NULL) || (in_sub[mk->segment] != 0U))) {
            int16_t o = t->marker_obs[m];
            if (o >= 0) {
                t->obs_label[o] = SK_LABEL_NONE;
                t->marker_obs[m] = -1;
            }
            t->iw.pred[n_rows] = sk_frames_point(&t->frames, mk->segment, mk->off_m);
            t->iw.gate[n_rows] = gate_m;
            t->rows[n_rows] = (int16_t)m;
            n_rows++;
        }
    }
    return n_rows;
}

uint32_t sk_label_reacquire(sk_tracker_t *t, float gate_m, sk_vec3_t *shift_out)
{
    uint32_t n_rows;
    sk_vec3_t *pred = t->iw.pred;
    clear_labels(t);
    n_rows = frame_rows(t, NULL, gate_m);
    if (shift_out != NULL) {
        uint32_t i;
        /* the body may be anywhere in the volume after a gap */
        sk_vec3_t shift = common_shift(t, pred, n_rows, SK_REACQ_SHIFT_MAX_M);
        for (i = 0U; i < n_rows; i++) {
            pred[i] = sk_vec3_add(pred[i], shift);
        }
        *shift_out = shift;
    }
    return assign_gated(t, pred, t->iw.gate, n_rows, 1.0f);
}

uint32_t sk_label_subtree(sk_tracker_t *t, const uint8_t *in_sub, float gate_m)
{
    uint32_t n_rows = frame_rows(t, in_sub, gate_m);
    return assign_gated(t, t->iw.pred, t->iw.gate, n_rows, 1.0f);
}

/* Row i (prediction pred[i]) tells its point apart (SK_STAGE2_CLEAR) among
 * the unlabeled points within its gate, and from the other rows. The second
 * nearest is sought within the gate too: a point alone there must lie within
 * sqrt(SK_STAGE2_CLEAR) of the gate. */
static bool stage2_clear(const sk_tracker_t *t, const sk_vec3_t *pred, const float *gate, uint32_t n_rows, uint32_t i)
{
    float d1 = gate[i] * gate[i];
    float d2 = d1;
    int32_t j1 = -1;
    uint32_t j;
    uint32_t q;
    bool clear;
    for (j = 0U; j < t->n_valid; j++) {
        if ((t->obs_state[j] == SK_OBS_VALID) && (t->obs_label[j] == SK_LABEL_NONE)) {
            float d = sk_vec3_dist2(pred[i], t->obs[j]);
            if (d < d1) {
                d2 = d1;
                d1 = d;
                j1 = (int32_t)j;
            } else if (d < d2) {
                d2 = d;
            } else {
                /* further */
            }
        }
    }
    clear = (j1 >= 0) && (d1 < (SK_STAGE2_CLEAR * d2));
    for (q = 0U; clear && (q < n_rows); q++) {
        if (q != i) {
            clear = ((SK_STAGE2_CLEAR * sk_vec3_dist2(pred[q], t->obs[j1])) >= d1);
        }
    }
    return clear;
}

uint32_t sk_label_stage_skeleton(sk_tracker_t *t)
{
    uint32_t n_rows = 0U;
    uint32_t n_keep = 0U;
    uint32_t m;
    uint32_t i;
    sk_vec3_t *pred = t->iw.pred;
    float *gate = t->iw.gate;
    uint8_t seen_seg[SK_MAX_SEGMENTS];
    uint8_t keep[SK_MAX_MARKERS];
    for (m = 0U; m < SK_MAX_SEGMENTS; m++) {
        seen_seg[m] = 0U;
    }
    for (m = 0U; m < t->n_markers; m++) {
        if (t->marker_obs[m] >= 0) {
            seen_seg[t->marker[m].segment] = 1U;
        }
    }
    for (m = 0U; m < t->n_markers; m++) {
        const sk_marker_t *mk = &t->marker[m];
        if ((mk->active != 0U) && (t->marker_obs[m] < 0)) {
            pred[n_rows] = sk_frames_point(&t->frames, mk->segment, mk->off_m);
            /* a segment without any labeled marker is only held by the prior:
             * its prediction is poor, so look wider (outliers are dropped
             * after the solve) */
            gate[n_rows] = (seen_seg[mk->segment] != 0U) ? t->params.gate_skel_m : t->params.gate_skel_wide_m;
            t->rows[n_rows] = (int16_t)m;
            n_rows++;
        }
    }
    /* ... but on such a segment only where the marker's point is clear:
     * among neighbours closer together than the prediction's error (a
     * hand's LEDs, a fast limb that stage 1 lost whole) the nearest is a
     * guess, and the next frames keep the guess */
    for (i = 0U; i < n_rows; i++) {
        keep[i] = ((seen_seg[t->marker[t->rows[i]].segment] != 0U) || stage2_clear(t, pred, gate, n_rows, i)) ? 1U : 0U;
    }
    for (i = 0U; i < n_rows; i++) {
        if (keep[i] != 0U) {
            pred[n_keep] = pred[i];
            gate[n_keep] = gate[i];
            t->rows[n_keep] = t->rows[i];
            n_keep++;
        }
    }
    return assign_gated(t, pred, gate, n_keep, 1.0f);
}

/* Marker a's label (a point) goes to marker b, which had none. */
static void move_label(sk_tracker_t *t, uint32_t a, uint32_t b)
{
    int16_t o = t->marker_obs[a];
    t->marker_obs[a] = -1;
    t->marker_obs[b] = o;
    t->obs_label[o] = (int16_t)b;
}

/* Markers a and b (both labeled) exchange their points. */
static void exchange_labels(sk_tracker_t *t, uint32_t a, uint32_t b)
{
    int16_t oa = t->marker_obs[a];
    int16_t ob = t->marker_obs[b];
    t->marker_obs[a] = ob;
    t->marker_obs[b] = oa;
    t->obs_label[oa] = (int16_t)b;
    t->obs_label[ob] = (int16_t)a;
}

/* The swap check's half pairs [skeltrack] (docs/algorithms.md 3.2): marker a
 * labeled in stage 1, b of its segment seen in the last frame but left
 * without a point, their slow offsets less than near apart, and exactly
 * one unlabeled point z' at their distance from a's point (within
 * SK_HALF_TOL_M). When z_a - z' points against the pair as it stood in the
 * last frame (pos_a - pos_b; more than 143 degrees apart, SK_HALF_COS2), a
 * took b's point: a gets z', b a's point. The directions, not the
 * distances, decide: a fast limb overshoots both predictions alike. Each
 * marker takes part in one exchange a frame. Returns the pairs exchanged. */
static uint32_t half_pair_swaps(sk_tracker_t *t, float near2, float k2)
{
    uint32_t swapped = 0U;
    float tol = SK_HALF_TOL_M * sqrtf(k2);
    uint8_t done[SK_MAX_MARKERS];
    uint32_t b;
    for (b = 0U; b < t->n_markers; b++) {
        done[b] = 0U;
    }
    for (b = 0U; b < t->n_markers; b++) {
        const sk_marker_t *mb = &t->marker[b];
        uint32_t a;
        bool open = (mb->active != 0U) && (mb->seen_last != 0U) && (t->marker_obs[b] < 0);
        for (a = 0U; (a < t->n_markers) && open; a++) {
            int16_t oa = t->marker_obs[a];
            const sk_marker_t *ma = &t->marker[a];
            bool pair = (oa >= 0) && (a != b) && (done[a] == 0U) && (ma->segment == mb->segment) &&
                        (ma->seen_last != 0U);
            float dr2 = pair ? sk_vec3_dist2(ma->off_slow_m, mb->off_slow_m) : near2;
            if (dr2 < near2) {
                float dr = sqrtf(dr2);
                float lo = (dr > tol) ? ((dr - tol) * (dr - tol)) : 0.0f;
                float hi = (dr + tol) * (dr + tol);
                int32_t found = -1;
                uint32_t n_found = 0U;
                uint32_t o;
                for (o = 0U; o < t->n_valid; o++) {
                    if ((t->obs_state[o] == SK_OBS_VALID) && (t->obs_label[o] == SK_LABEL_NONE)) {
                        float d2 = sk_vec3_dist2(t->obs[o], t->obs[oa]);
                        if ((d2 > lo) && (d2 < hi)) {
                            found = (int32_t)o;
                            n_found++;
                        }
                    }
                }
                if (n_found == 1U) {
                    sk_vec3_t d = sk_vec3_sub(t->obs[oa], t->obs[found]);
                    sk_vec3_t e = sk_vec3_sub(ma->pos_m, mb->pos_m);
                    float de = sk_vec3_dot(d, e);
                    if ((de < 0.0f) && ((de * de) > (SK_HALF_COS2 * sk_vec3_norm2(d) * sk_vec3_norm2(e)))) {
                        move_label(t, a, b);
                        t->marker_obs[a] = (int16_t)found;
                        t->obs_label[found] = (int16_t)a;
                        open = false;
                        done[a] = 1U;
                        done[b] = 1U;
                        swapped++;
                    }
                }
            }
        }
    }
    return swapped;
}

uint32_t sk_label_swap_check(sk_tracker_t *t)
{
    uint32_t a;
    uint32_t b;
    uint32_t swapped = 0U;
    float near2 = t->params.swap_near_m * t->params.swap_near_m;
    float k2 = sk_length_scale2(t);
    /* predictions from the previous pose (t->frames before this frame's
     * solve) plus each marker's own motion: independent of this frame's labels */
    for (a = 0U; a < t->n_markers; a++) {
        const sk_marker_t *ma = &t->marker[a];
        t->iw.pred[a] = sk_vec3_add(sk_frames_point(&t->frames, ma->segment, ma->off_m),
                                    sk_vec3_scale(ma->vel_mps, t->dt_s));
    }
    for (a = 0U; a < t->n_markers; a++) {
        for (b = a + 1U; b < t->n_markers; b++) {
            int16_t oa = t->marker_obs[a];
            int16_t ob = t->marker_obs[b];
            if ((oa >= 0) && (ob >= 0) &&
                (sk_vec3_dist2(t->obs[oa], t->obs[ob]) < near2)) {
                float keep = sk_vec3_dist2(t->iw.pred[a], t->obs[oa]) + sk_vec3_dist2(t->iw.pred[b], t->obs[ob]);
                float swap = sk_vec3_dist2(t->iw.pred[a], t->obs[ob]) + sk_vec3_dist2(t->iw.pred[b], t->obs[oa]);
                /* the skeleton must clearly prefer the exchange */
                if ((swap < (0.5f * keep)) && (keep > (0.005f * 0.005f * k2))) {
                    exchange_labels(t, a, b);
                    swapped++;
                }
            }
        }
    }
    swapped += half_pair_swaps(t, near2, k2);
    t->count.swaps_fixed += swapped;
    return swapped;
}

static void candidate_stats(sk_candidate_t *c, const sk_frames_t *f, sk_vec3_t z)
{
    float n = (float)c->frames; /* >= 1 */
    uint32_t k;
    for (k = 0U; (k < c->n_seg) && (k < SK_CAND_SEGS); k++) {
        uint32_t s = c->seg[k];
        sk_vec3_t y = sk_mat3_tmulv(f->rmat[s], sk_vec3_sub(z, f->pos_m[s]));
        sk_vec3_t d = sk_vec3_sub(y, c->local_mean[k]);
        c->local_mean[k] = sk_vec3_add(c->local_mean[k], sk_vec3_scale(d, 1.0f / n));
        c->local_spread[k] += (sk_vec3_norm2(d) - c->local_spread[k]) / n;
    }
    c->pos_m = z;
}

/* A candidate starts at z: on the segment z rides (sk_segment_ridden) and
 * the next most likely ones (likelihood above CAND_ALT_LIK_MIN, best first,
 * ties by index). */
static void candidate_start(sk_candidate_t *c, const sk_model_t *m, const sk_frames_t *f, sk_vec3_t z, int64_t t_us)
{
    float lik;
    uint32_t n;
    uint32_t k;
    c->active = 1U;
    c->segment = (uint8_t)sk_segment_ridden(m, f, z, &lik);
    c->seg[0] = c->segment;
    n = sk_segment_more_likely(m, f, z, c->segment, false, CAND_ALT_LIK_MIN, c->seg, 1U, SK_CAND_SEGS);
    c->n_seg = (uint8_t)n;
    for (k = 0U; k < n; k++) {
        uint32_t s = c->seg[k];
        c->local_mean[k] = sk_mat3_tmulv(f->rmat[s], sk_vec3_sub(z, f->pos_m[s]));
        c->local_spread[k] = 0.0f;
    }
    c->holder = 0U;
    c->frames = 1U;
    c->first_us = t_us;
    c->pos_m = z;
}

/* The segment (index into c->seg) the candidate rides: where z is likely
 * enough (>= lik_min; not evaluated when lik_min <= 0) and its offset
 * spread is below max2. The segment z
 * rides by likelihood when it does (two segments that move as one, thorax
 * and abdomen, ride it both), else the other with the lowest spread; -1
 * when none. */
static int32_t candidate_rides(const sk_candidate_t *c, const sk_model_t *m, const sk_frames_t *f, sk_vec3_t z,
                               float lik_min, float max2)
{
    int32_t best = -1;
    float bs = max2;
    uint32_t k;
    for (k = 0U; (k < c->n_seg) && (k < SK_CAND_SEGS) && (best != 0); k++) {
        if ((c->local_spread[k] < bs) && ((lik_min <= 0.0f) || (sk_segment_likelihood(m, f, c->seg[k], z) >= lik_min))) {
            bs = c->local_spread[k];
            best = (int32_t)k;
        }
    }
    return best;
}

/* The first marker from index k on, other than m and skip, that is active
 * and labeled in this frame on marker m's segment (its partners);
 * t->n_markers when there is none. */
static uint32_t next_partner(const sk_tracker_t *t, uint32_t m, uint32_t skip, uint32_t k)
{
    uint32_t c = k;
    bool found = false;
    while ((c < t->n_markers) && !found) {
        const sk_marker_t *pc = &t->marker[c];
        int16_t o = t->marker_obs[c];
        found = (c != m) && (c != skip) && (pc->active != 0U) && (pc->segment == t->marker[m].segment) && (o >= 0) &&
                ((uint32_t)o < t->n_valid);
        c += found ? 0U : 1U;
    }
    return c;
}

/* Mean squared mismatch between the distances of z to the markers labeled in
 * this frame on marker m's segment and the distances of m's offset to theirs
 * (the slow offsets R^ when slow, else the fast R; pose-free: distances
 * within one rigid segment do not depend on its pose); *n_out partners. 0
 * with no partner. */
static float offset_distance_mismatch(const sk_tracker_t *t, uint32_t m, sk_vec3_t z, bool slow, uint32_t *n_out)
{
    const sk_marker_t *mk = &t->marker[m];
    float sum = 0.0f;
    uint32_t n = 0U;
    uint32_t k;
    for (k = next_partner(t, m, m, 0U); k < t->n_markers; k = next_partner(t, m, m, k + 1U)) {
        const sk_marker_t *pk = &t->marker[k];
        float e = sk_vec3_dist(z, t->obs[t->marker_obs[k]]) -
                  (slow ? sk_vec3_dist(mk->off_slow_m, pk->off_slow_m) : sk_vec3_dist(mk->off_m, pk->off_m));
        sum += e * e;
        n++;
    }
    *n_out = n;
    return (n > 0U) ? (sum / (float)n) : 0.0f;
}

/* z is lost marker m coming back, by distances alone: z's distances to the
 * markers seen on m's segment match m's offset's to theirs within
 * LOST_FIT_TOL_M RMS (half that with a single one: a sphere, not a point). */
static bool lost_fits_partners(const sk_tracker_t *t, uint32_t m, sk_vec3_t z)
{
    uint32_t n = 0U;
    float e = offset_distance_mismatch(t, m, z, false, &n);
    float tol = ((n >= 2U) ? LOST_FIT_TOL_M : (0.5f * LOST_FIT_TOL_M)) * t->params.length_scale;
    return (n >= 1U) && (e < (tol * tol));
}

/* The two unlabeled active markers whose skeleton-predicted positions are
 * nearest to z, nearer than *best2 on entry (squared, m^2): on segment seg
 * only (seg >= 0; any segment and lost ones only, unseen_frames > 0, when
 * seg < 0), marker skip left out. Returns the nearest (-1 none); *best2 and
 * *second2 get their squared distances, *sec the second (-1 none); ties go to
 * the lower id. */
static int32_t nearest_two(const sk_tracker_t *t, sk_vec3_t z, int32_t seg, uint32_t skip, float *best2,
                           float *second2, int32_t *sec)
{
    int32_t best = -1;
    uint32_t m;
    for (m = 0U; m < t->n_markers; m++) {
        const sk_marker_t *mk = &t->marker[m];
        bool on_seg = (seg >= 0) && ((uint32_t)seg == (uint32_t)mk->segment);
        bool lost = (seg < 0) && (mk->unseen_frames > 0U);
        bool wanted = on_seg || lost;
        if ((m != skip) && wanted && (mk->active != 0U) && (t->marker_obs[m] < 0)) {
            float d2 = sk_vec3_dist2(z, sk_frames_point(&t->frames, mk->segment, mk->off_m));
            if (d2 < *best2) {
                *second2 = *best2;
                *sec = best;
                *best2 = d2;
                best = (int32_t)m;
            } else if (d2 < *second2) {
                *second2 = d2;
                *sec = (int32_t)m;
            } else {
                /* further */
            }
        }
    }
    return best;
}

/* The unlabeled existing marker whose skeleton-predicted position is nearest
 * to z, within reacquire_m; -1 when there is none, -2 when a second lost
 * marker is about as near (ambiguous). A point that rides the body where a
 * lost marker should be is that marker coming back. Two lost markers about as
 * near (a segment whose pose is poorly held while they were away) are told
 * apart by their distances to the markers seen on their segment. */
static int32_t lost_marker_near(const sk_tracker_t *t, sk_vec3_t z)
{
    int32_t sec = -1;
    float r2 = t->params.reacquire_m * t->params.reacquire_m;
    float bd = r2;
    float second = r2;
    int32_t best = nearest_two(t, z, -1, t->n_markers, &bd, &second, &sec);
    /* two lost markers about as near: do not guess which one it is */
    if ((best >= 0) && !(bd < (0.5f * second))) {
        uint32_t nb = 0U;
        uint32_t ns = 0U;
        float eb = offset_distance_mismatch(t, (uint32_t)best, z, false, &nb);
        float es = (sec >= 0) ? offset_distance_mismatch(t, (uint32_t)sec, z, false, &ns) : 0.0f;
        float tol2 = LOST_DIST_TOL_M * LOST_DIST_TOL_M * sk_length_scale2(t);
        if ((nb > 0U) && (ns > 0U) && (eb < tol2) && (eb < (0.25f * es))) {
            /* best fits its segment's markers, the other does not */
        } else if ((nb > 0U) && (ns > 0U) && (es < tol2) && (es < (0.25f * eb))) {
            best = sec;
        } else {
            best = -2;
        }
    }
    return best;
}

/* z lies within the reach of a limb lost at this frame's limb check (its
 * reach from its top joint, limb_lost_m): a ghost there is more likely a
 * marker of that limb, which the body has misplaced, than a marker first
 * seen now (docs/algorithms.md 3.6). */
static bool near_lost_limb(const sk_tracker_t *t, sk_vec3_t z)
{
    uint32_t s;
    bool near = false;
    for (s = 1U; (s < t->model.n_segments) && !near; s++) {
        float r = t->limb_lost_m[s];
        near = (r > 0.0f) && (sk_vec3_dist2(z, t->frames.pos_m[s]) < (r * r));
    }
    return near;
}

/* 1 + the marker that held the point at z in the last frame and holds no
 * point now (its label was dropped or released this frame), 0 when none: a
 * candidate that starts there is that marker's point going on (docs/
 * algorithms.md 3.6). Nearest to its last position, within gate_pred_m. */
static uint8_t last_holder(const sk_tracker_t *t, sk_vec3_t z)
{
    uint8_t id = 0U;
    float bd = t->params.gate_pred_m * t->params.gate_pred_m;
    uint32_t m;
    for (m = 0U; m < t->n_markers; m++) {
        const sk_marker_t *mk = &t->marker[m];
        if ((mk->active != 0U) && (mk->seen_last != 0U) && (t->marker_obs[m] < 0)) {
            float d2 = sk_vec3_dist2(z, mk->pos_m);
            if (d2 < bd) {
                bd = d2;
                id = (uint8_t)(m + 1U);
            }
        }
    }
    return id;
}

/* The candidate's holder (last_holder) is still there to take its point:
 * active, and labeled nowhere this frame. */
static bool holder_free(const sk_tracker_t *t, const sk_candidate_t *c)
{
    uint32_t h = (c->holder > 0U) ? ((uint32_t)c->holder - 1U) : SK_MAX_MARKERS;
    return (h < t->n_markers) && (t->marker[h].active != 0U) && (t->marker_obs[h] < 0);
}

/* A candidate that rode its segment long enough becomes a marker: the lost
 * one it stands in for (old, from lost_marker_near, when >= 0), else under
 * the id of the marker that held its point before it started (when that
 * one holds none now: a new marker on the candidate's segment, old id), or a
 * new one (capacity permitting), labeled with observation j of this frame. */
static void promote(sk_tracker_t *t, sk_candidate_t *c, uint32_t j, int32_t old)
{
    uint32_t id;
    sk_marker_t *mk;
    if (old >= 0) {
        id = (uint32_t)old;
        mk = &t->marker[id];
        t->count.reacquired++;
    } else {
        if (holder_free(t, c)) {
            id = (uint32_t)c->holder - 1U;
            t->count.ids_kept++;
        } else {
            id = t->n_markers;
            t->n_markers++;
        }
        mk = &t->marker[id];
        mk->segment = c->segment;
        t->count.new_markers++;
    }
    mk->active = 1U;
    mk->seen_last = 0U;
    mk->unseen_frames = 0U;
    mk->pos_m = t->obs[j];
    mk->vel_mps = sk_vec3(0.0f, 0.0f, 0.0f);
    /* a lost marker keeps its offset: the pose, not the marker, is what
     * drifted while it was away; a new one starts from the candidate's */
    if (old < 0) {
        /* a new marker (a renewed id too): no runs of the checks behind it */
        mk->move_run = 0U;
        mk->xchg_run = 0U;
        mk->seen_frames = 0U;
        sk_kalman_marker_start(mk, c->local_mean[0], t->params.kf_init_var);
        sk_kalman_marker_alts(mk, &t->model, &t->frames, t->obs[j]);
    }
    t->obs_label[j] = (int16_t)id;
    t->marker_obs[id] = (int16_t)j;
    c->active = 0U;
}

void sk_label_candidates(sk_tracker_t *t, int64_t t_us)
{
    const sk_params_t *p = &t->params;
    uint8_t matched[SK_MAX_CANDIDATES];
    uint32_t j;
    uint32_t k;
    float g2 = p->gate_pred_m * p->gate_pred_m;
    float k2 = sk_length_scale2(t);
    for (k = 0U; k < SK_MAX_CANDIDATES; k++) {
        matched[k] = 0U;
    }
    for (j = 0U; j < t->n_valid; j++) {
        if ((t->obs_state[j] == SK_OBS_VALID) && (t->obs_label[j] == SK_LABEL_NONE)) {
            sk_vec3_t z = t->obs[j];
            int32_t bk = -1;
            float bd = g2;
            for (k = 0U; k < SK_MAX_CANDIDATES; k++) {
                if ((t->cand[k].active != 0U) && (matched[k] == 0U)) {
                    float d2 = sk_vec3_dist2(z, t->cand[k].pos_m);
                    if (d2 < bd) {
                        bd = d2;
                        bk = (int32_t)k;
                    }
                }
            }
            if (bk >= 0) {
                sk_candidate_t *c = &t->cand[bk];
                matched[bk] = 1U;
                if (c->frames < 60000U) {
                    c->frames++;
                }
                candidate_stats(c, &t->frames, z);
                {
                    int64_t age_us = t_us - c->first_us;
                    float age_s = (float)age_us * 1.0e-6f;
                    if ((c->frames >= 20U) &&
                        (candidate_rides(c, &t->model, &t->frames, z, 0.0f, CAND_DROP_M * CAND_DROP_M * k2) < 0)) {
                        /* it rides none of its segments: start over on the best ones now */
                        c->active = 0U;
                    }
                    if ((c->active != 0U) && (age_s >= LOST_RETURN_S)) {
                        int32_t lost = lost_marker_near(t, z);
                        /* it rides its segment's frame, or it is a lost marker
                         * coming back: its distances to the markers seen on that
                         * marker's segment are the offsets' (pose-free: the frame
                         * of a segment that lost markers may have drifted) */
                        int32_t rk = candidate_rides(c, &t->model, &t->frames, z, p->lik_init_min,
                                                     CAND_RIDE_M * CAND_RIDE_M * k2);
                        /* ... but not a new one near a lost limb: the limb
                         * search may find it there */
                        bool rides = (age_s >= p->new_marker_s) && (rk >= 0) &&
                                     ((lost >= 0) || !near_lost_limb(t, z));
                        bool returns = (lost >= 0) && lost_fits_partners(t, (uint32_t)lost, z);
                        if ((rides || returns) && (lost != -2) &&
                            ((t->n_markers < SK_MAX_MARKERS) || (lost >= 0) || holder_free(t, c))) {
                            if (rk >= 0) {
                                c->segment = c->seg[rk];
                                c->local_mean[0] = c->local_mean[rk];
                            }
                            promote(t, c, j, lost);
                        }
                    }
                }
            } else {
                /* a new candidate in a free slot */
                for (k = 0U; k < SK_MAX_CANDIDATES; k++) {
                    if ((t->cand[k].active == 0U) && (matched[k] == 0U)) {
                        candidate_start(&t->cand[k], &t->model, &t->frames, z, t_us);
                        t->cand[k].holder = last_holder(t, z);
                        matched[k] = 1U;
                        break;
                    }
                }
            }
        }
    }
    /* a candidate must be seen in every frame */
    for (k = 0U; k < SK_MAX_CANDIDATES; k++) {
        if (matched[k] == 0U) {
            t->cand[k].active = 0U;
        }
    }
}

/* How point z misses marker m's prediction relative to the other labels of
 * m's segment (marker skip left out): the mean over them of |(z - z_c) -
 * (p_m - p_c)|^2, predictions from the frames fp. The predicted pose's
 * translation error cancels. -1 when the segment holds no other label. */
static float relative_miss(const sk_tracker_t *t, const sk_frames_t *fp, uint32_t m, uint32_t skip, sk_vec3_t z)
{
    const sk_marker_t *mm = &t->marker[m];
    sk_vec3_t pm = sk_frames_point(fp, mm->segment, mm->off_m);
    float sum = 0.0f;
    uint32_t n = 0U;
    uint32_t c;
    for (c = next_partner(t, m, skip, 0U); c < t->n_markers; c = next_partner(t, m, skip, c + 1U)) {
        sk_vec3_t u = sk_vec3_sub(z, t->obs[t->marker_obs[c]]);
        sk_vec3_t r = sk_vec3_sub(pm, sk_frames_point(fp, mm->segment, t->marker[c].off_m));
        sum += sk_vec3_dist2(u, r);
        n++;
    }
    return (n > 0U) ? (sum / (float)n) : -1.0f;
}

/* The return check [skeltrack], after stage 1 and the swap check, before the
 * solve. A marker seen in the last frame whose stage-1 point lies clearly
 * nearer to where a returning marker of its own segment (active, unlabeled,
 * not seen in the last frame) is predicted than to its own prediction gives
 * the label up; stage 2 then gives the point to whichever of the two the
 * solved skeleton puts nearer. Predictions from the predicted pose C^_t;
 * when its own misses by more than SK_RETURN_REL_M, also relative to the
 * segment's other labels (relative_miss: a fast limb's predicted pose is
 * off by a translation that hides which of the two the point is).
 * Why: when one marker of a segment is hidden in the frame its neighbour
 * reappears, stage 1 (rows: markers seen in the last frame) offers the
 * neighbour's point to the hidden one's velocity prediction alone; with two
 * markers left on the segment the solve fits the exchange, and the swap and
 * move checks then see nothing wrong. */
uint32_t sk_label_return_check(sk_tracker_t *t)
{
    uint32_t a;
    uint32_t released = 0U;
    float k2 = sk_length_scale2(t);
    float min2 = SK_MOVE_MIN_M * SK_MOVE_MIN_M * k2;
    float rel2 = SK_RETURN_REL_M * SK_RETURN_REL_M * k2;
    /* scratch: the solver sets its trial frames anew in every trial */
    sk_frames_t *fp = &t->sw.tframes;
    (void)sk_fk(&t->model, &t->pose_pred, fp);
    for (a = 0U; a < t->n_markers; a++) {
        const sk_marker_t *ma = &t->marker[a];
        int16_t oa = t->marker_obs[a];
        if ((oa >= 0) && ((uint32_t)oa < t->n_valid)) {
            sk_vec3_t z = t->obs[oa];
            float own = sk_vec3_dist2(sk_frames_point(fp, ma->segment, ma->off_m), z);
            float own_rel = (own > rel2) ? relative_miss(t, fp, a, a, z) : -1.0f;
            bool release = false;
            bool far = (own > min2);
            uint32_t b;
            for (b = 0U; far && (b < t->n_markers) && !release; b++) {
                const sk_marker_t *mb = &t->marker[b];
                if ((b != a) && (mb->active != 0U) && (mb->segment == ma->segment) && (t->marker_obs[b] < 0) &&
                    (mb->seen_last == 0U)) {
                    release = (sk_vec3_dist2(sk_frames_point(fp, mb->segment, mb->off_m), z) < (SK_MOVE_RATIO * own)) ||
                              ((own_rel >= 0.0f) && (relative_miss(t, fp, b, a, z) < (SK_MOVE_RATIO * own_rel)));
                }
            }
            if (release) {
                t->marker_obs[a] = -1;
                t->obs_label[oa] = SK_LABEL_NONE;
                released++;
            }
        }
    }
    t->count.labels_released += released;
    return released;
}

/* The two squared misses of markers a and b against a third c, their
 * points dac, dbc from c's and their offsets off_ac, off_bc from c's: as the
 * labels are (*keep) and exchanged (*swap). */
static void exchange_terms(float dac, float dbc, float off_ac, float off_bc, float *keep, float *swap)
{
    *keep = ((dac - off_ac) * (dac - off_ac)) + ((dbc - off_bc) * (dbc - off_bc));
    *swap = ((dbc - off_ac) * (dbc - off_ac)) + ((dac - off_bc) * (dac - off_bc));
}

/* A segment (active markers seg_m[0 .. n), slow offsets' distances dr)
 * that holds only the labels of its markers i and j: an unlabeled point
 * stands in for each unlabeled marker c of the segment. The point that fits
 * c's distances to i and j exchanged best is taken, when it fits them
 * within fit2 and no unlabeled point fits them as they are within off2
 * (SK_XCHG_POINT_OFF_M); its two terms are added to *keep and *swap.
 * Returns the markers counted. */
static uint32_t exchange_point_terms(const sk_tracker_t *t, const uint8_t *seg_m, uint32_t n_seg, const float *dr,
                                     uint32_t i, uint32_t j, float off2, float fit2, float *keep, float *swap)
{
    sk_vec3_t za = t->obs[t->marker_obs[seg_m[i]]];
    sk_vec3_t zb = t->obs[t->marker_obs[seg_m[j]]];
    uint32_t n = 0U;
    uint32_t k;
    for (k = 0U; k < n_seg; k++) {
        if ((k != i) && (k != j) && (t->marker_obs[seg_m[k]] < 0)) {
            float off_ac = dr[(i * n_seg) + k];
            float off_bc = dr[(j * n_seg) + k];
            float best_keep = -1.0f;
            float best_swap = -1.0f;
            uint32_t o;
            for (o = 0U; o < t->n_valid; o++) {
                if ((t->obs_state[o] == SK_OBS_VALID) && (t->obs_label[o] == SK_LABEL_NONE)) {
                    float k1;
                    float s1;
                    exchange_terms(sk_vec3_dist(za, t->obs[o]), sk_vec3_dist(zb, t->obs[o]), off_ac, off_bc, &k1, &s1);
                    best_keep = ((best_keep < 0.0f) || (k1 < best_keep)) ? k1 : best_keep;
                    best_swap = ((best_swap < 0.0f) || (s1 < best_swap)) ? s1 : best_swap;
                }
            }
            if ((best_swap >= 0.0f) && (best_keep > off2) && (best_swap < fit2)) {
                *keep += best_keep;
                *swap += best_swap;
                n++;
            }
        }
    }
    return n;
}

/* Do the labeled markers i and j of a segment fit each other's offsets
 * clearly better than their own? The segment's active markers are seg_m[0
 * .. n), their pairwise distances dz (points; negative: not both labeled)
 * and dr (slow offsets), n x n each. Distances to the segment's other
 * labels (or, with none, to unlabeled points: exchange_point_terms) against
 * the offsets' distances (both free of the pose). */
static bool exchange_fits(const sk_tracker_t *t, const uint8_t *seg_m, uint32_t n_seg, const float *dz,
                          const float *dr, uint32_t i, uint32_t j, const float *lim2)
{
    float keep = 0.0f;
    float swap = 0.0f;
    uint32_t n = 0U;
    uint32_t k;
    for (k = 0U; k < n_seg; k++) {
        float dac = dz[(i * n_seg) + k];
        float dbc = dz[(j * n_seg) + k];
        if ((k != i) && (k != j) && (dac >= 0.0f) && (dbc >= 0.0f)) {
            float k1;
            float s1;
            exchange_terms(dac, dbc, dr[(i * n_seg) + k], dr[(j * n_seg) + k], &k1, &s1);
            keep += k1;
            swap += s1;
            n++;
        }
    }
    if (n == 0U) {
        n = exchange_point_terms(t, seg_m, n_seg, dr, i, j, lim2[2], lim2[1], &keep, &swap);
    }
    return (n > 0U) && (keep > ((float)n * lim2[0])) && (swap < (SK_XCHG_RATIO * keep)) &&
           (swap < ((float)n * lim2[1]));
}

/* Sum over the labeled markers c of a segment (seg_m, n_seg; not j) of
 * (|z - z_c| - dr[j][c])^2: how z misses marker j's offsets' distances; -1
 * as soon as one term exceeds lim2 (a cheap reject), or with fewer than two
 * labels (*n_out gets their number). */
static float claim_fit(const sk_tracker_t *t, const uint8_t *seg_m, uint32_t n_seg, const float *dr, uint32_t j,
                       sk_vec3_t z, float lim2, uint32_t *n_out)
{
    float sum = 0.0f;
    uint32_t n = 0U;
    uint32_t k;
    bool within = true;
    for (k = 0U; (k < n_seg) && within; k++) {
        int16_t oc = t->marker_obs[seg_m[k]];
        if ((k != j) && (oc >= 0)) {
            float e = sk_vec3_dist(z, t->obs[oc]) - dr[(j * n_seg) + k];
            within = (e * e) <= lim2;
            sum += e * e;
            n++;
        }
    }
    *n_out = n;
    return (within && (n >= 2U)) ? sum : -1.0f;
}

/* The claim check [skeltrack] (docs/algorithms.md 3.2c) for the unlabeled
 * marker j of a segment with at least two labels: the marker of another
 * segment whose labeled point fits j's offsets' distances to them within
 * SK_XCHG_FIT_M RMS, when that marker's own distances to its segment's
 * labels miss by more than SK_XCHG_OFF_M RMS and four times that fit; or
 * within SK_XCHG_OFF_M RMS when that marker has no other label on its
 * segment to be measured against; and no unlabeled point fits
 * j's within SK_XCHG_POINT_OFF_M RMS (j's own point may be in view). -1
 * when there is none. */
static int32_t claim_from(const sk_tracker_t *t, const uint8_t *seg_m, uint32_t n_seg, const float *dr, uint32_t j,
                          const float *lim2)
{
    uint32_t seg = t->marker[seg_m[j]].segment;
    int32_t best = -1;
    float best_fit = 0.0f;
    uint32_t n = 0U;
    uint32_t o;
    for (o = 0U; o < t->n_valid; o++) {
        int16_t a = t->obs_label[o];
        if ((t->obs_state[o] == SK_OBS_VALID) && (a >= 0) && (t->marker[a].segment != seg) &&
            (t->marker[a].seen_frames < t->marker[seg_m[j]].seen_frames)) {
            /* every term within n_seg times the looser limit: no sum can
             * pass beyond it */
            float fit = claim_fit(t, seg_m, n_seg, dr, j, t->obs[o], (float)n_seg * lim2[0], &n);
            if ((fit >= 0.0f) && (fit < ((float)n * lim2[0])) && ((best < 0) || (fit < best_fit))) {
                uint32_t n_a = 0U;
                float own = offset_distance_mismatch(t, (uint32_t)a, t->obs[o], true, &n_a);
                /* a alone on its segment, nothing measures its label: the
                 * fit within SK_XCHG_OFF_M; else within SK_XCHG_FIT_M and
                 * clearly better than a's own */
                if ((n_a == 0U) ||
                    ((fit < ((float)n * lim2[1])) && (own > lim2[0]) && ((fit / (float)n) < (SK_XCHG_RATIO * own)))) {
                    best = (int32_t)a;
                    best_fit = fit;
                }
            }
        }
    }
    for (o = 0U; (o < t->n_valid) && (best >= 0); o++) {
        if ((t->obs_state[o] == SK_OBS_VALID) && (t->obs_label[o] == SK_LABEL_NONE)) {
            float fit = claim_fit(t, seg_m, n_seg, dr, j, t->obs[o], (float)n_seg * lim2[2], &n);
            best = ((fit >= 0.0f) && (fit < ((float)n * lim2[2]))) ? -1 : best;
        }
    }
    return best;
}

/* The exchange check of one segment (its active markers seg_m[0 .. n)):
 * hit[] gets, for each labeled one, the first marker of the segment (index
 * order) its label looks exchanged with. The pairwise distances go to
 * t->cost (scratch until the next assignment). */
static void exchange_segment(sk_tracker_t *t, const uint8_t *seg_m, uint32_t n_seg, const float *lim2, int16_t *hit)
{
    float *dz = t->cost;
    float *dr = &t->cost[(size_t)n_seg * (size_t)n_seg];
    uint32_t i;
    uint32_t j;
    for (i = 0U; i < n_seg; i++) {
        const sk_marker_t *mi = &t->marker[seg_m[i]];
        int16_t oi = t->marker_obs[seg_m[i]];
        dz[(i * n_seg) + i] = -1.0f;
        dr[(i * n_seg) + i] = 0.0f;
        for (j = i + 1U; j < n_seg; j++) {
            int16_t oj = t->marker_obs[seg_m[j]];
            float d = ((oi >= 0) && (oj >= 0)) ? sk_vec3_dist(t->obs[oi], t->obs[oj]) : -1.0f;
            float r = sk_vec3_dist(mi->off_slow_m, t->marker[seg_m[j]].off_slow_m);
            dz[(i * n_seg) + j] = d;
            dz[(j * n_seg) + i] = d;
            dr[(i * n_seg) + j] = r;
            dr[(j * n_seg) + i] = r;
        }
    }
    for (i = 0U; i < n_seg; i++) {
        if (t->marker_obs[seg_m[i]] >= 0) {
            for (j = 0U; (j < n_seg) && (hit[seg_m[i]] < 0); j++) {
                if ((j != i) && (t->marker_obs[seg_m[j]] >= 0) && exchange_fits(t, seg_m, n_seg, dz, dr, i, j, lim2)) {
                    hit[seg_m[i]] = (int16_t)seg_m[j];
                }
            }
        } else if (t->marker[seg_m[i]].active != 0U) {
            hit[seg_m[i]] = (int16_t)claim_from(t, seg_m, n_seg, dr, i, lim2);
        } else {
            /* inactive */
        }
    }
}

/* The exchange check [skeltrack] (docs/algorithms.md 3.2b), after the return
 * check, before the solve. Two markers of a segment whose labels were
 * exchanged (a hand turned, two markers a few cm apart overshot) fit a solve
 * that turns the segment, and from then on their offsets too: the swap and
 * move checks, which compare with the skeleton, see nothing wrong. Their
 * distances to the segment's other labels do: a marker's distance to another
 * on its segment is fixed, whatever the pose. A pair that fits exchanged
 * (SK_XCHG_*) in SK_XCHG_FRAMES frames in a row is exchanged back. Needs a
 * third label on the segment (or its point, exchange_point_terms), and
 * distances that differ: two markers alone, or equally far from the others,
 * cannot be told apart this way. A segment with more active markers than
 * the scratch holds two n x n tables of (SK_MAX_MARKERS * SK_MAX_OBS: 64 at
 * the default sizes) is checked over its first ones. */
uint32_t sk_label_exchange_check(sk_tracker_t *t)
{
    float k2 = sk_length_scale2(t);
    /* before, after, and before for a stand-in point, squared */
    float lim2[3];
    /* the active markers by segment, in index order within each */
    uint8_t by_seg[SK_MAX_MARKERS];
    uint8_t first[SK_MAX_SEGMENTS + 1U];
    uint8_t fill[SK_MAX_SEGMENTS];
    int16_t hit[SK_MAX_MARKERS];
    uint32_t n_cap = 1U;
    uint32_t done = 0U;
    uint32_t claimed = 0U;
    uint32_t a;
    uint32_t s;
    lim2[0] = SK_XCHG_OFF_M * SK_XCHG_OFF_M * k2;
    lim2[1] = SK_XCHG_FIT_M * SK_XCHG_FIT_M * k2;
    lim2[2] = SK_XCHG_POINT_OFF_M * SK_XCHG_POINT_OFF_M * k2;
    while ((n_cap < SK_MAX_MARKERS) && ((2U * (n_cap + 1U) * (n_cap + 1U)) <= (SK_MAX_MARKERS * SK_MAX_OBS))) {
        n_cap++;
    }
    for (s = 0U; s <= SK_MAX_SEGMENTS; s++) {
        first[s] = 0U;
    }
    for (a = 0U; a < t->n_markers; a++) {
        hit[a] = -1;
        if ((t->marker[a].active != 0U) && (t->marker[a].segment < SK_MAX_SEGMENTS)) {
            first[t->marker[a].segment + 1U]++;
        }
    }
    for (s = 0U; s < SK_MAX_SEGMENTS; s++) {
        first[s + 1U] = (uint8_t)(first[s + 1U] + first[s]);
        fill[s] = first[s];
    }
    for (a = 0U; a < t->n_markers; a++) {
        uint32_t sg = t->marker[a].segment;
        if ((t->marker[a].active != 0U) && (sg < SK_MAX_SEGMENTS)) {
            by_seg[fill[sg]] = (uint8_t)a;
            fill[sg]++;
        }
    }
    for (s = 0U; s < SK_MAX_SEGMENTS; s++) {
        uint32_t n_seg = (uint32_t)first[s + 1U] - (uint32_t)first[s];
        if (n_seg >= 2U) {
            exchange_segment(t, &by_seg[first[s]], (n_seg < n_cap) ? n_seg : n_cap, lim2, hit);
        }
    }
    for (a = 0U; a < t->n_markers; a++) {
        sk_marker_t *ma = &t->marker[a];
        if (hit[a] < 0) {
            ma->xchg_run = 0U;
        } else if ((ma->xchg_run > 0U) && (ma->xchg_with == (uint8_t)hit[a])) {
            ma->xchg_run = (ma->xchg_run < 255U) ? (uint8_t)(ma->xchg_run + 1U) : ma->xchg_run;
        } else {
            ma->xchg_with = (uint8_t)hit[a];
            ma->xchg_run = 1U;
        }
    }
    for (a = 0U; a < t->n_markers; a++) {
        sk_marker_t *ma = &t->marker[a];
        uint32_t b = ma->xchg_with;
        if ((ma->xchg_run >= SK_XCHG_FRAMES) && (b < t->n_markers) && (t->marker_obs[a] < 0) &&
            (t->marker_obs[b] >= 0) && (t->marker[b].segment != ma->segment)) {
            /* a claims b's point */
            move_label(t, b, a);
            ma->xchg_run = 0U;
            claimed++;
        } else if ((ma->xchg_run >= SK_XCHG_FRAMES) && (b > a) && (b < t->n_markers) &&
                   (t->marker[b].xchg_run >= SK_XCHG_FRAMES) && (t->marker[b].xchg_with == (uint8_t)a)) {
            exchange_labels(t, a, b);
            ma->xchg_run = 0U;
            t->marker[b].xchg_run = 0U;
            done++;
        } else {
            /* nothing to do */
        }
    }
    t->count.labels_exchanged += done;
    t->count.labels_claimed += claimed;
    return done + claimed;
}

uint32_t sk_label_move_check(sk_tracker_t *t)
{
    uint32_t a;
    uint32_t moved = 0U;
    float min2 = SK_MOVE_MIN_M * SK_MOVE_MIN_M * sk_length_scale2(t);
    for (a = 0U; a < t->n_markers; a++) {
        sk_marker_t *ma = &t->marker[a];
        int16_t oa = t->marker_obs[a];
        int32_t bb = -1;
        if (oa >= 0) {
            sk_vec3_t z = t->obs[oa];
            float own = sk_vec3_dist2(sk_frames_point(&t->frames, ma->segment, ma->off_m), z);
            if (own > min2) {
                float best = own;
                float second = own;
                int32_t sec = -1;
                bb = nearest_two(t, z, (int32_t)ma->segment, a, &best, &second, &sec);
                /* clearly that marker, and no other unlabeled one about as near */
                if (!((best < (SK_MOVE_RATIO * own)) && (best < (SK_MOVE_RATIO * second)))) {
                    bb = -1;
                }
            }
        }
        if (bb < 0) {
            ma->move_run = 0U;
        } else {
            uint32_t ub = (uint32_t)bb;
            /* the same neighbour in SK_MOVE_FRAMES frames in a row: not a
             * moment of a poorly solved pose */
            if ((ma->move_run > 0U) && (ma->move_to == (uint8_t)ub)) {
                ma->move_run++;
            } else {
                ma->move_to = (uint8_t)ub;
                ma->move_run = 1U;
            }
            if (ma->move_run >= SK_MOVE_FRAMES) {
                ma->move_run = 0U;
                move_label(t, a, ub);
                t->marker[ub].move_run = 0U;
                moved++;
            }
        }
    }
    t->count.labels_moved += moved;
    return moved;
}
