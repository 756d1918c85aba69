/*
 * sk_tracker.c - the per-frame pipeline: frame checks, initialization,
 * labeling, pose optimization, update step, lost-track detection and the
 * published result. All state lives in sk_tracker_t.
 */
#include "sk_internal.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

/* a gap longer than this (s) makes the velocities meaningless */
#define SK_GAP_S 0.1f
/* ICP passes and headings of the re-acquisition */
#define SK_REACQ_ITER 4U
#define SK_REACQ_YAWS 8U
/* Limb re-acquisition (docs/algorithms.md 3.1b): a limb with at least
 * SK_LIMB_MIN_ACTIVE active markers, SK_LIMB_MIN_UNLABELED of them
 * unlabeled and at most one in SK_LIMB_LABELED_DIV labeled, tried from
 * SK_LIMB_TRIES of SK_LIMB_STARTS rotations of its top joint (the solved
 * pose, then the turned ones in turn, search after search) with
 * SK_LIMB_ITER shrinking gates; kept when every one of its
 * active markers is found within gate_skel_m at an RMS of at most
 * SK_LIMB_RMS_M, or SK_LIMB_RMS_REL times the rest of the body's when that
 * is larger (a suit whose markers fit no better) up to SK_LIMB_RMS_MAX_M
 * (a body fitting worse has a wrong label somewhere), and the rest of the
 * body's RMS rises by less than SK_LIMB_REST_M (in quadrature). Points
 * further than the limb's length plus SK_LIMB_PAD_M from its top joint are
 * not counted. */
#define SK_LIMB_MIN_ACTIVE 3U
#define SK_LIMB_MIN_UNLABELED 2U
#define SK_LIMB_LABELED_DIV 3U
#define SK_LIMB_RMS_REL 1.5f
#define SK_LIMB_RMS_MAX_M 0.012f
#define SK_LIMB_STARTS 7U
#define SK_LIMB_ITER 4U
#define SK_LIMB_RMS_M 0.006f
#define SK_LIMB_REST_M 0.003f
#define SK_LIMB_PAD_M 0.15f
#define SK_LIMB_PARENT_LABELS 2U
/* A search tries SK_LIMB_TRIES starts, not all SK_LIMB_STARTS (bounds the
 * worst frame; session 14); a limb searched for in vain is not searched
 * again for SK_LIMB_RETRY_US (at most 2 starts in 15 ms, where 7 in 50 ms
 * were before); the solves of a search's passes stop after
 * SK_LIMB_SOLVE_ITER iterations (each pass relabels). All bound the cost;
 * chosen on the limb-loss tuning sets (docs/algorithms.md 3.1b). */
#define SK_LIMB_TRIES 2U
#define SK_LIMB_RETRY_US 15000
#define SK_LIMB_SOLVE_ITER 5U
/* At most SK_LIMB_PER_FRAME searches a frame (the worst frame's cost); a limb
 * left out is due the next frame. On the tuning sets 1 cost 0.2-0.3 points,
 * 2 nothing (docs/algorithms.md 3.1b). */
#define SK_LIMB_PER_FRAME 2U
#define SK_PI_F 3.14159265358979f

static void params_fill(sk_params_t *p)
{
    p->init_method = SK_INIT_TPOSE;
    p->update = true;
    p->gate_pred_m = 0.03f;
    p->gate_speed_k = 0.5f;
    p->gate_miss_k = 2.0f;
    p->shift_max_m = 1.0f;
    p->gate_skel_m = 0.04f;
    p->gate_skel_wide_m = 0.06f;
    p->outlier_m = 0.05f;
    p->swap_near_m = 0.05f;
    p->innov_max_m = 0.03f;
    p->dup_m = 0.0005f;
    p->new_marker_s = 0.5f;
    p->reacquire_m = 0.15f;
    p->lik_init_min = 0.005f;
    p->lost_frames = 10U;
    p->vel_alpha = 0.3f;
    p->lost_min_fraction = 0.25f;
    p->lost_cost_m = 0.04f;
    p->kf_fast_q = 2.5e-5f;   /* (5 mm)^2 per s */
    p->kf_fast_r = 9.0e-6f;   /* (3 mm)^2 */
    p->kf_slow_q = 2.5e-7f;   /* (0.5 mm)^2 per s */
    p->kf_slow_r = 1.0e-4f;   /* (10 mm)^2 */
    p->kf_tie_r = 1.6e-5f;    /* (4 mm)^2 */
    p->kf_init_var = 4.0e-4f; /* (20 mm)^2 */
    p->seg_switch_ratio = 4.0f;
    p->seg_switch_min_m = 0.015f;
    p->seg_tau_s = 1.0f;
    p->height_m = 0.0f;
    p->length_scale = 0.0f;
    p->init_max_rms_m = 0.05f;
    p->size_window_s = 2.0f;
    p->size_rounds = 3U;
    p->size_info_min = 100.0f;
    p->init_window = 1U;
    p->init_hold = true;
    sk_solve_params_default(&p->solve);
}

void sk_params_default(sk_params_t *p)
{
    if (p != NULL) {
        params_fill(p);
    }
}

static bool params_ok(const sk_params_t *p)
{
    return ((p->init_method == SK_INIT_TPOSE) || (p->init_method == SK_INIT_KMEANS) ||
            (p->init_method == SK_INIT_POSEDB) || (p->init_method == SK_INIT_EXTERNAL)) && (p->gate_pred_m > 0.0f) &&
           (p->gate_pred_m < 10.0f) && (p->gate_speed_k >= 0.0f) && (p->gate_speed_k < 10.0f) &&
           (p->gate_miss_k >= 1.0f) && (p->gate_miss_k <= 100.0f) && (p->shift_max_m >= 0.0f) &&
           (p->shift_max_m < 100.0f) && (p->gate_skel_m > 0.0f) && (p->gate_skel_m < 10.0f) && (p->gate_skel_wide_m >= p->gate_skel_m) &&
           (p->gate_skel_wide_m < 10.0f) &&
           (p->outlier_m > 0.0f) && (p->swap_near_m >= 0.0f) && (p->innov_max_m > 0.0f) && (p->dup_m >= 0.0f) && (p->new_marker_s >= 0.0f) && (p->reacquire_m >= 0.0f) && (p->reacquire_m < 10.0f) && 
           (p->lik_init_min >= 0.0f) && (p->lik_init_min <= 1.0f) && (p->lost_frames >= 1U) && (p->vel_alpha > 0.0f) && (p->vel_alpha <= 1.0f) && (p->lost_min_fraction >= 0.0f) &&
           (p->lost_cost_m > 0.0f) && (p->kf_fast_q >= 0.0f) && (p->kf_fast_r > 0.0f) && (p->kf_slow_q >= 0.0f) &&
           (p->kf_slow_r > 0.0f) && (p->kf_tie_r > 0.0f) && (p->kf_init_var > 0.0f) &&
           (p->seg_switch_ratio > 1.0f) && (p->seg_switch_min_m >= 0.0f) && (p->seg_tau_s > 0.0f) &&
           (p->height_m >= 0.0f) && (p->height_m < 10.0f) && (p->init_max_rms_m > 0.0f) &&
           (p->size_window_s >= 0.0f) && (p->size_window_s < 100.0f) && (p->size_rounds <= 100U) &&
           (p->length_scale >= 0.0f) && (p->length_scale <= 10.0f) &&
           (p->size_info_min > 0.0f) && (p->size_info_min < 1.0e9f) &&
           (p->init_window >= 1U) && (p->init_window <= SK_INIT_WINDOW) &&
           (p->solve.max_iter >= 1U) && (p->solve.max_iter <= SK_SOLVE_MAX_ITER) && (p->solve.w_limit >= 0.0f) &&
           (p->solve.w_prior > 0.0f) && (p->solve.w_prior_free > 0.0f) && (p->solve.w_prior_root > 0.0f);
}

/* The tracking step's length scale [skeltrack] (docs/algorithms.md 3.7): the
 * distances are set for a human-sized body. Per-frame displacements at a
 * given frame rate go with the subject's speed, and speeds of similar
 * bodies go with the square root of their size (dynamic similarity, Froude
 * number; Alexander & Jayes 1983): so sqrt(height / reference) of the body
 * type, 1 for the built-in human (1.75 m) and sheep (0.70 m). */
#define SK_LEN_REF_BIPED_M 1.75f
#define SK_LEN_REF_QUADRUPED_M 0.70f
static void apply_length_scale(sk_params_t *p, const sk_model_t *m)
{
    float k = p->length_scale;
    if (!(k > 0.0f)) {
        float ref = (m->body == (uint32_t)SK_BODY_QUADRUPED) ? SK_LEN_REF_QUADRUPED_M : SK_LEN_REF_BIPED_M;
        k = sqrtf(m->height_m / ref); /* height validated > 0 */
    }
    p->length_scale = k;
    p->gate_pred_m *= k;
    p->gate_skel_m *= k;
    p->gate_skel_wide_m *= k;
    p->outlier_m *= k;
    p->swap_near_m *= k;
    p->innov_max_m *= k;
    p->reacquire_m *= k;
    p->lost_cost_m *= k;
    p->seg_switch_min_m *= k;
}

float sk_length_scale2(const sk_tracker_t *t)
{
    return t->params.length_scale * t->params.length_scale;
}

sk_status_t sk_tracker_init(sk_tracker_t *t, const sk_params_t *p, const sk_model_t *m)
{
    sk_status_t st;
    if ((t == NULL) || (m == NULL)) {
        st = SK_E_ARG;
    } else {
        st = sk_model_validate(m);
        if ((st == SK_OK) && (p != NULL) && !params_ok(p)) {
            st = SK_E_ARG;
        }
    }
    if (st == SK_OK) {
        (void)memset(t, 0, sizeof *t);
        if (p != NULL) {
            t->params = *p;
        } else {
            params_fill(&t->params);
        }
        apply_length_scale(&t->params, m);
        t->model_ref = m;
        t->model = *m;
        sk_pose_rest(&t->model, &t->pose);
        t->pose_prev = t->pose;
        (void)sk_fk(&t->model, &t->pose, &t->frames);
    }
    return st;
}

void sk_tracker_reset(sk_tracker_t *t)
{
    if (t != NULL) {
        uint32_t k;
        t->initialized = 0U;
        t->n_markers = 0U;
        t->bad_run = 0U;
        t->lambda_count = 0U;
        t->lambda_pos = 0U;
        t->lambda_sum = 0.0f;
        t->cost_level = 0.0f;
        for (k = 0U; k < SK_MAX_CANDIDATES; k++) {
            t->cand[k].active = 0U;
        }
        for (k = 0U; k < SK_MAX_SEGMENTS; k++) {
            t->limb_next_us[k] = 0;
            t->limb_turn[k] = 0U;
            t->limb_db[k] = 0U;
            t->limb_lost_m[k] = 0.0f;
        }
    }
}

sk_status_t sk_tracker_set_pose(sk_tracker_t *t, const sk_pose_t *pose, float height_m)
{
    sk_status_t st = SK_OK;
    uint32_t s;
    if ((t == NULL) || (pose == NULL) || !(height_m > 0.01f) || !(height_m < 10.0f)) {
        st = SK_E_ARG;
    } else if (!sk_vec3_isfinite(pose->root_m)) {
        st = SK_E_NONFINITE;
    } else {
        for (s = 0U; (s < t->model_ref->n_segments) && (st == SK_OK); s++) {
            if (isfinite(pose->q[s].w + pose->q[s].x + pose->q[s].y + pose->q[s].z) == 0) {
                st = SK_E_NONFINITE;
            }
        }
    }
    if (st == SK_OK) {
        t->ext_pose = *pose;
        t->ext_height_m = height_m;
        t->ext_pose_set = true;
        sk_tracker_reset(t);
    }
    return st;
}

sk_status_t sk_tracker_set_posedb(sk_tracker_t *t, const uint8_t *db, size_t size)
{
    sk_status_t st;
    if (t == NULL) {
        st = SK_E_ARG;
    } else if ((db == NULL) && (size == 0U)) {
        (void)memset(&t->pdb.db, 0, sizeof t->pdb.db);
        st = SK_OK;
    } else {
        st = sk_posedb_open(&t->pdb.db, db, size, t->model_ref);
    }
    return st;
}

sk_status_t sk_tracker_solve(sk_tracker_t *t, uint32_t n_tg, sk_pose_t *pose, const sk_pose_t *prior,
                             sk_solve_info_t *info)
{
    sk_status_t st = sk_solve_pose(&t->model, &t->params.solve, t->tg, n_tg, prior, pose, &t->sw, info);
    (void)sk_fk(&t->model, pose, &t->frames);
    return st;
}

/* Copy the frame's points, rejecting non-finite ones and duplicates. */
static uint32_t frame_prepare(sk_tracker_t *t, const sk_frame_t *in)
{
    uint32_t j;
    uint32_t k;
    uint32_t ok = 0U;
    float d2 = t->params.dup_m * t->params.dup_m;
    t->n_valid = in->n_obs;
    for (j = 0U; j < in->n_obs; j++) {
        size_t b = (size_t)j * 3U;
        sk_vec3_t z = sk_vec3(in->xyz[b], in->xyz[b + 1U], in->xyz[b + 2U]);
        t->obs[j] = z;
        t->obs_label[j] = SK_LABEL_NONE;
        /* 1e4 m bounds every coordinate a capture volume can give */
        if (!sk_vec3_isfinite(z) || !(fabsf(z.x) < 1.0e4f) || !(fabsf(z.y) < 1.0e4f) || !(fabsf(z.z) < 1.0e4f)) {
            t->obs_state[j] = SK_OBS_INVALID;
            t->obs_label[j] = SK_LABEL_INVALID;
            t->count.nonfinite_obs++;
        } else {
            t->obs_state[j] = SK_OBS_VALID;
            for (k = 0U; k < j; k++) {
                if ((t->obs_state[k] == SK_OBS_VALID) && !(sk_vec3_dist2(z, t->obs[k]) > d2)) {
                    t->obs_state[j] = SK_OBS_DUPLICATE;
                    t->obs_label[j] = SK_LABEL_DUPLICATE;
                    t->count.duplicate_obs++;
                    break;
                }
            }
            if (t->obs_state[j] == SK_OBS_VALID) {
                ok++;
            }
        }
    }
    return ok;
}

/* Markers from the valid points of the frame at pose (C_1 -> chi_1, zeta_1, R_1). */
static void start_from_pose(sk_tracker_t *t, const sk_pose_t *pose)
{
    uint32_t j;
    t->pose = *pose;
    t->pose_prev = *pose;
    (void)sk_fk(&t->model, &t->pose, &t->frames);
    t->n_markers = 0U;
    for (j = 0U; j < t->n_valid; j++) {
        if ((t->obs_state[j] == SK_OBS_VALID) && (t->n_markers < SK_MAX_MARKERS)) {
            float lik;
            uint32_t s = sk_segment_ridden(&t->model, &t->frames, t->obs[j], &lik);
            if (lik >= t->params.lik_init_min) {
                uint32_t id = t->n_markers;
                sk_marker_t *mk = &t->marker[id];
                (void)memset(mk, 0, sizeof *mk);
                mk->active = 1U;
                mk->segment = (uint8_t)s;
                mk->seen_last = 1U;
                mk->seen_frames = 1U;
                mk->pos_m = t->obs[j];
                sk_kalman_marker_start(mk, sk_mat3_tmulv(t->frames.rmat[s], sk_vec3_sub(t->obs[j], t->frames.pos_m[s])),
                                       t->params.kf_init_var);
                sk_kalman_marker_alts(mk, &t->model, &t->frames, t->obs[j]);
                t->obs_label[j] = (int16_t)id;
                t->n_markers++;
            } else {
                t->obs_label[j] = SK_LABEL_GHOST;
            }
        }
    }
    for (j = 0U; j < SK_MAX_CANDIDATES; j++) {
        t->cand[j].active = 0U;
    }
    t->initialized = 1U;
    t->have_vel = false;
    t->bad_run = 0U;
    t->lambda_count = 0U;
    t->lambda_pos = 0U;
    t->lambda_sum = 0.0f;
    t->cost_level = 0.0f;
    t->size_info = 0.0f;
    t->size_grad = 0.0f;
    t->size_elapsed_s = 0.0f;
    t->size_round = 0U;
    for (j = 0U; j < SK_MAX_SEGMENTS; j++) {
        t->size_u[j] = sk_vec3(0.0f, 0.0f, 0.0f);
        if (j < t->model.n_segments) {
            t->size_u[j] = sk_mat3_tmulv(t->frames.rmat[j], sk_vec3_sub(t->frames.pos_m[j], t->frames.pos_m[0]));
        }
    }
}

static sk_status_t run_init(sk_tracker_t *t, sk_pose_t *pose)
{
    sk_status_t st = SK_E_CANNOT_INIT;
    switch (t->params.init_method) {
    case SK_INIT_TPOSE:
        st = sk_init_tpose(t, pose);
        break;
    case SK_INIT_EXTERNAL:
        if (t->ext_pose_set) {
            st = sk_model_scale(t->model_ref, t->ext_height_m, &t->model);
            if (st == SK_OK) {
                *pose = t->ext_pose;
                t->ext_pose_set = false;
            }
        }
        break;
    case SK_INIT_KMEANS:
        st = sk_init_kmeans(t, pose);
        break;
    case SK_INIT_POSEDB:
        st = sk_init_posedb(t, pose);
        break;
    default:
        st = SK_E_CANNOT_INIT;
        break;
    }
    return st;
}

static uint32_t collect_targets(sk_tracker_t *t)
{
    uint32_t n = 0U;
    uint32_t m;
    for (m = 0U; (m < t->n_markers) && (n < SK_MAX_TARGETS); m++) {
        int16_t o = t->marker_obs[m];
        if (o >= 0) {
            t->tg[n].segment = t->marker[m].segment;
            t->tg[n].local_m = t->marker[m].off_m;
            t->tg[n].target_m = t->obs[o];
            t->tg[n].weight = 1.0f;
            t->tg_obs[n] = (int16_t)m;
            n++;
        }
    }
    return n;
}

/* Drop labels whose residual after the solve exceeds outlier_m. */
static uint32_t drop_outliers(sk_tracker_t *t)
{
    uint32_t m;
    uint32_t dropped = 0U;
    float o2 = t->params.outlier_m * t->params.outlier_m;
    for (m = 0U; m < t->n_markers; m++) {
        int16_t o = t->marker_obs[m];
        if (o >= 0) {
            sk_vec3_t p = sk_frames_point(&t->frames, t->marker[m].segment, t->marker[m].off_m);
            if (sk_vec3_dist2(p, t->obs[o]) > o2) {
                t->obs_label[o] = SK_LABEL_NONE;
                t->marker_obs[m] = -1;
                dropped++;
            }
        }
    }
    t->count.outliers_dropped += dropped;
    return dropped;
}

/* Share of the newest first difference in a marker's velocity (algorithms.md
 * 6.3); the pose velocities have their own smoothing, params.vel_alpha. */
#define SK_MARKER_VEL_NEW 0.7f

static void update_markers(sk_tracker_t *t)
{
    uint32_t m;
    if (t->params.update) {
        /* the rigidity partners of the segment association, once per frame */
        sk_kalman_seg_partners(t, SK_MAX_SEGMENTS);
    }
    for (m = 0U; m < t->n_markers; m++) {
        sk_marker_t *mk = &t->marker[m];
        int16_t o = t->marker_obs[m];
        if (o >= 0) {
            sk_vec3_t z = t->obs[o];
            if ((mk->seen_last != 0U) && (t->dt_s > 0.0f)) {
                /* a jump of the whole cloud is not the marker's velocity */
                sk_vec3_t v = sk_vec3_scale(sk_vec3_sub(z, sk_vec3_add(mk->pos_m, t->frame_shift)), 1.0f / t->dt_s);
                if (mk->seen_last >= SK_SEEN_VEL) {
                    mk->vel_mps = sk_vec3_add(sk_vec3_scale(mk->vel_mps, 1.0f - SK_MARKER_VEL_NEW),
                                              sk_vec3_scale(v, SK_MARKER_VEL_NEW));
                } else {
                    /* the first difference after a gap: the zero velocity
                     * before it is no estimate to blend with (a hand
                     * swinging 5 cm a frame would be predicted 1.5 cm short,
                     * near enough to its neighbour to take its point) */
                    mk->vel_mps = v;
                }
            } else {
                mk->vel_mps = sk_vec3(0.0f, 0.0f, 0.0f);
            }
            mk->pos_m = z;
            mk->seen_last = (mk->seen_last != 0U) ? SK_SEEN_VEL : 1U;
            mk->unseen_frames = 0U;
            if (mk->seen_frames < 0x7FFFFFFFU) {
                mk->seen_frames++;
            }
            if (t->params.update) {
                uint32_t s = mk->segment;
                sk_vec3_t y = sk_mat3_tmulv(t->frames.rmat[s], sk_vec3_sub(z, t->frames.pos_m[s]));
                /* a jump of the measured offset is a labeling error or a bad
                 * pose, not skin motion: do not let the filters follow it */
                if (sk_vec3_dist2(y, mk->off_slow_m) > (t->params.innov_max_m * t->params.innov_max_m)) {
                    t->count.innovations_rejected++;
                } else {
                    sk_kalman_marker_update(mk, &t->params, y, t->dt_s);
                }
                {
                    uint32_t was = mk->segment;
                    if (sk_kalman_marker_assoc(mk, m, t, z, t->dt_s)) {
                        t->count.segment_changes++;
                        sk_kalman_seg_partners(t, was);
                        sk_kalman_seg_partners(t, mk->segment);
                    }
                }
            }
        } else {
            mk->seen_last = 0U;
            if (mk->unseen_frames < 0x7FFFFFFFU) {
                mk->unseen_frames++;
            }
        }
    }
}

static float frame_cost(const sk_tracker_t *t, const sk_solve_info_t *info)
{
    return info->cost_data + (t->params.solve.w_limit * sk_solve_limit_cost(&t->model, &t->pose));
}

static void lambda_push(sk_tracker_t *t, float f)
{
    if (t->lambda_count == SK_LAMBDA_N) {
        t->lambda_sum -= t->lambda_hist[t->lambda_pos];
    } else {
        t->lambda_count++;
    }
    t->lambda_hist[t->lambda_pos] = f;
    t->lambda_sum += f;
    t->lambda_pos = (t->lambda_pos + 1U) % SK_LAMBDA_N;
    if (t->lambda_pos == 0U) {
        /* re-sum once a window against float drift */
        uint32_t i;
        float s = 0.0f;
        for (i = 0U; i < t->lambda_count; i++) {
            s += t->lambda_hist[i];
        }
        t->lambda_sum = s;
    }
}

static bool pose_is_finite(const sk_tracker_t *t)
{
    uint32_t s;
    bool ok = sk_vec3_isfinite(t->pose.root_m);
    for (s = 0U; s < t->model.n_segments; s++) {
        ok = ok && (isfinite(t->pose.q[s].w + t->pose.q[s].x + t->pose.q[s].y + t->pose.q[s].z) != 0);
    }
    return ok;
}

static void publish(sk_tracker_t *t, sk_result_t *out, bool pose_ok)
{
    uint32_t j;
    uint32_t m;
    out->n_labeled = 0U;
    out->n_ghosts = 0U;
    for (j = 0U; j < out->n_obs; j++) {
        int16_t l = t->obs_label[j];
        if ((l == SK_LABEL_NONE) && (t->obs_state[j] == SK_OBS_VALID) && (t->initialized != 0U)) {
            l = SK_LABEL_GHOST;
        }
        out->label[j] = l;
        if (l >= 0) {
            out->n_labeled++;
        } else if (l == SK_LABEL_GHOST) {
            out->n_ghosts++;
        } else {
            /* invalid, duplicate, none */
        }
    }
    t->count.ghosts += out->n_ghosts;
    out->n_markers = t->n_markers;
    for (m = 0U; m < t->n_markers; m++) {
        out->marker_segment[m] = t->marker[m].segment;
    }
    out->n_joints = t->model.n_joints;
    out->pose_valid = pose_ok && pose_is_finite(t);
    if (out->pose_valid) {
        out->pose = t->pose;
        (void)sk_fk_joints(&t->model, &t->frames, out->joints_m);
        for (j = 0U; j < t->model.n_joints; j++) {
            if (!sk_vec3_isfinite(out->joints_m[j])) {
                out->pose_valid = false;
            }
        }
        t->count.frames_tracked++;
    }
    out->lambda50 = (t->lambda_count > 0U) ? (t->lambda_sum / (float)t->lambda_count) : 0.0f;
}

static void result_clear(sk_result_t *out, int64_t t_us, uint32_t n_obs)
{
    uint32_t j;
    out->status = SK_OK;
    out->flags = 0U;
    out->t_us = t_us;
    out->n_obs = (n_obs <= SK_MAX_OBS) ? n_obs : 0U;
    for (j = 0U; j < SK_MAX_OBS; j++) {
        out->label[j] = SK_LABEL_NONE;
    }
    out->n_labeled = 0U;
    out->n_ghosts = 0U;
    out->pose_valid = false;
    out->n_joints = 0U;
    out->cost = 0.0f;
    out->lambda50 = 0.0f;
    out->n_markers = 0U;
}

/* Prediction of this frame's pose (t->pose = C_{t-1}) with the smoothed
 * velocities of the root and of every local rotation: the solver's start and
 * the pose its temporal prior pulls toward, so the prior smooths measurement
 * noise without lagging behind smooth motion. */
static void predict_pose(sk_tracker_t *t)
{
    t->pose_pred = t->pose;
    /* after a gap the velocities say nothing about this frame */
    if (t->have_vel && (t->dt_s <= SK_GAP_S)) {
        uint32_t s;
        t->pose_pred.root_m = sk_vec3_add(t->pose.root_m, sk_vec3_scale(t->vel_root_mps, t->dt_s));
        for (s = 0U; s < t->model.n_segments; s++) {
            sk_quat_t d = sk_quat_from_rotvec(sk_vec3_scale(t->vel_rot_rps[s], t->dt_s));
            (void)sk_quat_normalize(sk_quat_mul(d, t->pose.q[s]), &t->pose_pred.q[s]);
        }
    }
}

/* A subtree holds its rotation when fewer than SK_HOLD_LABELED labeled markers
 * ride it although SK_HOLD_ACTIVE active ones do: one label fixes a point, not
 * a rotation, so its segments would turn on at their old velocity. Subtrees
 * of one or two active markers keep the extrapolation: a single label is
 * often all they have, and holding them too cost real-recording labeling
 * (docs/results.md, sessions 7 and 8, also for what the hold still costs a
 * recording with long gaps). */
#define SK_HOLD_LABELED 2U
#define SK_HOLD_ACTIVE  3U

/* Count one marker on segment a and on every segment above it. */
static void count_up_chain(const sk_tracker_t *t, uint32_t a0, uint8_t cnt[SK_MAX_SEGMENTS])
{
    uint32_t a = a0;
    uint32_t s;
    for (s = 0U; (s < SK_MAX_SEGMENTS) && (a < SK_MAX_SEGMENTS); s++) {
        if (cnt[a] < 255U) {
            cnt[a]++;
        }
        if ((a == 0U) || (t->model.seg[a].parent < 0)) {
            break;
        }
        a = (uint32_t)t->model.seg[a].parent;
    }
}

void sk_tracker_hold_free(sk_tracker_t *t, uint32_t n_tg)
{
    uint8_t lab[SK_MAX_SEGMENTS];
    uint8_t act[SK_MAX_SEGMENTS];
    uint32_t k;
    uint32_t s;
    for (s = 0U; s < SK_MAX_SEGMENTS; s++) {
        lab[s] = 0U;
        act[s] = 0U;
    }
    for (k = 0U; k < n_tg; k++) {
        count_up_chain(t, t->tg[k].segment, lab);
    }
    for (k = 0U; k < t->n_markers; k++) {
        if (t->marker[k].active != 0U) {
            count_up_chain(t, t->marker[k].segment, act);
        }
    }
    for (s = 0U; s < t->model.n_segments; s++) {
        if ((lab[s] == 0U) || ((lab[s] < SK_HOLD_LABELED) && (act[s] >= SK_HOLD_ACTIVE))) {
            t->pose_pred.q[s] = t->pose_prev.q[s];
        }
    }
}

/* Update the smoothed velocities from the solved pose and the previous one. */
static void update_velocity(sk_tracker_t *t, bool ok)
{
    uint32_t s;
    float a = t->params.vel_alpha;
    if (ok && (t->dt_s > 0.0f) && (t->dt_s <= SK_GAP_S)) {
        float inv = 1.0f / t->dt_s;
        sk_vec3_t vr = sk_vec3_scale(sk_vec3_sub(t->pose.root_m, t->pose_prev.root_m), inv);
        float b = t->have_vel ? a : 1.0f;
        t->vel_root_mps = sk_vec3_add(sk_vec3_scale(t->vel_root_mps, 1.0f - b), sk_vec3_scale(vr, b));
        for (s = 0U; s < t->model.n_segments; s++) {
            sk_vec3_t w = sk_vec3_scale(
                sk_quat_to_rotvec(sk_quat_mul(t->pose.q[s], sk_quat_conj(t->pose_prev.q[s]))), inv);
            t->vel_rot_rps[s] = sk_vec3_add(sk_vec3_scale(t->vel_rot_rps[s], 1.0f - b), sk_vec3_scale(w, b));
        }
        t->have_vel = true;
    } else {
        t->have_vel = false;
        t->vel_root_mps = sk_vec3(0.0f, 0.0f, 0.0f);
        for (s = 0U; s < SK_MAX_SEGMENTS; s++) {
            t->vel_rot_rps[s] = sk_vec3(0.0f, 0.0f, 0.0f);
        }
    }
}

/* One re-acquisition hypothesis: the start pose turned by yaw about the
 * vertical through its root, moved by the cloud's common shift, then labeled
 * and solved again with shrinking gates. Leaves the result in t->pose (and
 * t->frames, the labels); returns the markers labeled at the end and their
 * mean squared residual in *msr. */
static uint32_t reacquire_try(sk_tracker_t *t, const sk_pose_t *start, float yaw, float *msr)
{
    static const float gates_m[SK_REACQ_ITER] = {0.25f, 0.15f, 0.10f, 0.07f};
    sk_pose_t prior;
    sk_solve_info_t info;
    sk_vec3_t shift = sk_vec3(0.0f, 0.0f, 0.0f);
    uint32_t made;
    uint32_t it;
    t->pose = *start;
    if (fabsf(yaw) > 0.0f) {
        (void)sk_quat_normalize(sk_quat_mul(sk_quat_from_axis_angle(sk_vec3(0.0f, 0.0f, 1.0f), yaw), start->q[0]),
                                &t->pose.q[0]);
    }
    (void)sk_fk(&t->model, &t->pose, &t->frames);
    made = sk_label_reacquire(t, gates_m[0], &shift);
    t->pose.root_m = sk_vec3_add(t->pose.root_m, shift);
    (void)sk_fk(&t->model, &t->pose, &t->frames);
    info.cost_data = 0.0f;
    for (it = 0U; (it < SK_REACQ_ITER) && (made >= 3U); it++) {
        uint32_t n_tg;
        made = sk_label_reacquire(t, gates_m[it], NULL);
        n_tg = collect_targets(t);
        if (n_tg >= 3U) {
            prior = t->pose;
            if (sk_tracker_solve(t, n_tg, &t->pose, &prior, &info) != SK_OK) {
                t->pose = prior;
                (void)sk_fk(&t->model, &t->pose, &t->frames);
            }
        }
    }
    made = sk_label_reacquire(t, t->params.gate_skel_wide_m, NULL);
    *msr = 0.0f;
    if (made > 0U) {
        uint32_t m;
        float sum = 0.0f;
        for (m = 0U; m < t->n_markers; m++) {
            int16_t o = t->marker_obs[m];
            if (o >= 0) {
                sum += sk_vec3_dist2(sk_frames_point(&t->frames, t->marker[m].segment, t->marker[m].off_m), t->obs[o]);
            }
        }
        *msr = sum / (float)made;
    }
    if (!pose_is_finite(t)) {
        made = 0U;
    }
    return made;
}

/* Re-acquisition when the previous frame's labels explain less than half of
 * the markers seen then (a gap in the stream, every marker hidden for a
 * while, a jump the common shift missed): the skeleton is placed on the cloud
 * again from its last pose, under SK_REACQ_YAWS headings (the subject may
 * have turned), by ICP over the whole body (joints free to move), so markers
 * are found from their places on the body rather than from where they were.
 * The hypothesis that labels most markers (then: lowest residual) wins; it
 * is kept only when it labels more than stage 1 did and at least half of the
 * active markers. Returns true when kept. */
static bool reacquire(sk_tracker_t *t, uint32_t n_active)
{
    sk_pose_t start = t->pose;
    sk_pose_t best;
    int16_t kept[SK_MAX_MARKERS];
    uint32_t had = 0U;
    uint32_t best_made = 0U;
    float best_msr = 0.0f;
    uint32_t k;
    uint32_t m;
    bool better;
    for (m = 0U; m < t->n_markers; m++) {
        kept[m] = t->marker_obs[m];
        had += (t->marker_obs[m] >= 0) ? 1U : 0U;
    }
    best = start;
    for (k = 0U; k < SK_REACQ_YAWS; k++) {
        /* 0, +45, -45, +90, -90, +135, -135, 180 degrees */
        uint32_t eighths = (k + 1U) / 2U;
        float step = (float)eighths * (0.25f * SK_PI_F);
        float yaw = ((k % 2U) == 1U) ? step : -step;
        float msr = 0.0f;
        uint32_t made = reacquire_try(t, &start, yaw, &msr);
        if ((made > best_made) || ((made == best_made) && (made > 0U) && (msr < best_msr))) {
            best_made = made;
            best_msr = msr;
            best = t->pose;
        }
    }
    t->pose = best;
    (void)sk_fk(&t->model, &t->pose, &t->frames);
    better = (best_made > had) && ((2U * best_made) >= n_active);
    if (better) {
        (void)sk_label_reacquire(t, t->params.gate_skel_wide_m, NULL);
        t->count.reacquisitions++;
        /* the markers were found again, not followed: their velocities
         * start anew from this frame */
        for (m = 0U; m < t->n_markers; m++) {
            t->marker[m].seen_last = 0U;
        }
    } else {
        /* keep what stage 1 found */
        t->pose = start;
        (void)sk_fk(&t->model, &t->pose, &t->frames);
        for (m = 0U; m < t->n_markers; m++) {
            int16_t o = t->marker_obs[m];
            if (o >= 0) {
                t->obs_label[o] = SK_LABEL_NONE;
            }
        }
        for (m = 0U; m < t->n_markers; m++) {
            t->marker_obs[m] = kept[m];
            if (kept[m] >= 0) {
                t->obs_label[kept[m]] = (int16_t)m;
            }
        }
    }
    return better;
}

/* Size refinement after a start [skeltrack] (docs/algorithms.md 6.4): one
 * frame's pose says little about the bones' length (the start's marker
 * offsets absorb a wrong size), but joints that bend show it. Over each
 * round the size information of the good frames is summed
 * (sk_solve_scale_info; each marker's offset taken as the start would have
 * found it at the other size: size_u). A round ends once it is
 * size_window_s long and holds size_info_min of information (standing
 * still decides nothing); then the model is scaled by the Gauss-Newton
 * step, at most SK_SIZE_STEP_MAX. A round still short of the information
 * after SK_SIZE_ROUND_MAX windows ends unchanged, which bounds the work.
 * size_rounds rounds; none when params.height_m gives the height, and none
 * after the pose-database and k-means starts (tuned on standing starts
 * only; after the pose-database start it cost the tennis serve
 * 99.23 -> 96.49 %). */
#define SK_SIZE_STEP_MAX 0.05f
#define SK_SIZE_ROUND_MAX 10.0f

/* Scale the model by (1 + sg) and move every marker's offsets (fast and
 * slow) as the start would have set them at that size. */
static void rescale_model(sk_tracker_t *t, float sg)
{
    if (sk_model_scale(t->model_ref, t->model.height_m * (1.0f + sg), &t->model) == SK_OK) {
        uint32_t m;
        uint32_t s;
        for (m = 0U; m < t->n_markers; m++) {
            sk_vec3_t d = sk_vec3_scale(t->size_u[t->marker[m].segment], sg);
            t->marker[m].off_m = sk_vec3_sub(t->marker[m].off_m, d);
            t->marker[m].off_slow_m = sk_vec3_sub(t->marker[m].off_slow_m, d);
        }
        for (s = 0U; s < SK_MAX_SEGMENTS; s++) {
            t->size_u[s] = sk_vec3_scale(t->size_u[s], 1.0f + sg);
        }
        (void)sk_fk(&t->model, &t->pose, &t->frames);
    }
}

static void refine_size(sk_tracker_t *t, uint32_t n_tg)
{
    float info = 0.0f;
    float grad = 0.0f;
    bool on = (t->params.size_window_s > 0.0f) && (t->size_round < t->params.size_rounds) &&
              !(t->params.height_m > 0.0f) && (t->params.init_method != SK_INIT_POSEDB) &&
              (t->params.init_method != SK_INIT_KMEANS);
    if (on && sk_solve_scale_info(&t->model, &t->params.solve, t->tg, n_tg, &t->pose_pred, &t->pose, t->size_u,
                                  &t->sw, &info, &grad)) {
        t->size_info += info;
        t->size_grad += grad;
    }
    if (on) {
        bool enough = (t->size_info >= t->params.size_info_min);
        t->size_elapsed_s += t->dt_s;
        if ((t->size_elapsed_s >= t->params.size_window_s) &&
            (enough || (t->size_elapsed_s >= (SK_SIZE_ROUND_MAX * t->params.size_window_s)))) {
            if (enough) {
                float sg = -t->size_grad / t->size_info;
                sg = (sg > SK_SIZE_STEP_MAX) ? SK_SIZE_STEP_MAX : sg;
                sg = (sg < -SK_SIZE_STEP_MAX) ? -SK_SIZE_STEP_MAX : sg;
                if (fabsf(sg) > 0.0f) {
                    rescale_model(t, sg);
                }
            }
            t->size_info = 0.0f;
            t->size_grad = 0.0f;
            t->size_elapsed_s = 0.0f;
            t->size_round++;
        }
    }
}

/* in_sub[a] = 1 for segment s and every segment below it. */
static void subtree_of(const sk_model_t *m, uint32_t s, uint8_t in_sub[SK_MAX_SEGMENTS])
{
    uint32_t a;
    for (a = 0U; a < SK_MAX_SEGMENTS; a++) {
        in_sub[a] = 0U;
    }
    for (a = 0U; a < m->n_segments; a++) {
        uint32_t b = a;
        uint32_t k;
        bool up = true;
        /* walk up from a until s, or the root */
        for (k = 0U; (k < SK_MAX_SEGMENTS) && up; k++) {
            if (b == s) {
                in_sub[a] = 1U;
                up = false;
            } else if ((b == 0U) || (m->seg[b].parent < 0)) {
                up = false;
            } else {
                b = (uint32_t)m->seg[b].parent;
            }
        }
    }
}

/* Mean squared residual of the labeled markers inside (or outside) the
 * flagged segments at t->frames; 0 when there are none. */
static float labels_msr(const sk_tracker_t *t, const uint8_t *in_sub, bool inside)
{
    uint32_t m;
    uint32_t n = 0U;
    float sum = 0.0f;
    for (m = 0U; m < t->n_markers; m++) {
        int16_t o = t->marker_obs[m];
        if ((o >= 0) && ((in_sub[t->marker[m].segment] != 0U) == inside)) {
            sum += sk_vec3_dist2(sk_frames_point(&t->frames, t->marker[m].segment, t->marker[m].off_m), t->obs[o]);
            n++;
        }
    }
    return (n > 0U) ? (sum / (float)n) : 0.0f;
}

/* A limb's reach from its top joint: its segments' lengths and SK_LIMB_PAD_M. */
static float limb_reach(const sk_tracker_t *t, const uint8_t *in_sub)
{
    float reach = SK_LIMB_PAD_M * t->params.length_scale;
    uint32_t a;
    for (a = 0U; a < t->model.n_segments; a++) {
        if (in_sub[a] != 0U) {
            reach += sk_vec3_norm(t->model.seg[a].end_m);
        }
    }
    return reach;
}

/* Unlabeled valid points within reach (limb_reach) of the limb's top joint s. */
static uint32_t limb_points(const sk_tracker_t *t, uint32_t s, float reach)
{
    uint32_t a;
    uint32_t n = 0U;
    for (a = 0U; a < t->n_valid; a++) {
        if ((t->obs_state[a] == SK_OBS_VALID) && (t->obs_label[a] == SK_LABEL_NONE) &&
            (sk_vec3_dist2(t->obs[a], t->frames.pos_m[s]) < (reach * reach))) {
            n++;
        }
    }
    return n;
}

/* One start of the limb search: ICP of the limb's markers (shrinking gates,
 * unlabeled points only) with the whole body solved each time, the other
 * labels held. A start stops once fewer than `need` are found at the second
 * gate or later. Leaves the pose in t->pose; returns the limb's markers found
 * at gate_skel_m, their mean squared residual in *msr. */
static uint32_t limb_try(sk_tracker_t *t, const uint8_t *in_sub, const sk_pose_t *start, uint32_t need, float *msr)
{
    static const float gates_m[SK_LIMB_ITER] = {0.25f, 0.15f, 0.10f, 0.07f};
    sk_solve_info_t info;
    sk_solve_params_t sp = t->params.solve;
    sk_pose_t prior;
    uint32_t it;
    uint32_t made;
    sp.max_iter = (sp.max_iter < SK_LIMB_SOLVE_ITER) ? sp.max_iter : SK_LIMB_SOLVE_ITER;
    t->pose = *start;
    (void)sk_fk(&t->model, &t->pose, &t->frames);
    for (it = 0U; it < SK_LIMB_ITER; it++) {
        uint32_t n_tg;
        sk_status_t st;
        made = sk_label_subtree(t, in_sub, gates_m[it]);
        if ((made < 2U) || ((it > 0U) && (made < need))) {
            break;
        }
        n_tg = collect_targets(t);
        prior = t->pose;
        st = sk_solve_pose(&t->model, &sp, t->tg, n_tg, &prior, &t->pose, &t->sw, &info);
        if ((st != SK_OK) && (st != SK_E_NOCONV)) {
            /* capped is fine here (the next pass relabels); refused is not */
            t->pose = prior;
        }
        (void)sk_fk(&t->model, &t->pose, &t->frames);
    }
    made = sk_label_subtree(t, in_sub, t->params.gate_skel_m);
    *msr = labels_msr(t, in_sub, true);
    return made;
}

/* Search limb s (its markers in_sub, n_act of them active, its labels
 * freed) from SK_LIMB_TRIES starts: the solved pose as it is, then its top
 * joint turned by +-90 degrees about a world axis, the next of the six
 * turns each search (limb_turn). Returns true, with the pose and
 * labels set, when the best start finds every active marker of the limb
 * (see SK_LIMB_*); else the pose and the labels are as they were. */
static bool limb_search(sk_tracker_t *t, uint32_t s, const uint8_t *in_sub, uint32_t n_act)
{
    sk_pose_t base = t->pose;
    sk_pose_t best = t->pose;
    bool have_db;
    uint32_t best_made = 0U;
    float best_msr = 0.0f;
    float rest0 = labels_msr(t, in_sub, false);
    float k2 = sk_length_scale2(t);
    float ok_msr = SK_LIMB_RMS_M * SK_LIMB_RMS_M * k2;
    int16_t held[SK_MAX_MARKERS];
    uint32_t i;
    uint32_t k;
    bool kept;
    for (k = 0U; k < SK_MAX_MARKERS; k++) {
        held[k] = -1;
        if (k < t->n_markers) {
            held[k] = t->marker_obs[k];
        }
    }
    if ((SK_LIMB_RMS_REL * SK_LIMB_RMS_REL * rest0) > ok_msr) {
        ok_msr = SK_LIMB_RMS_REL * SK_LIMB_RMS_REL * rest0;
    }
    if (ok_msr > (SK_LIMB_RMS_MAX_M * SK_LIMB_RMS_MAX_M * k2)) {
        ok_msr = SK_LIMB_RMS_MAX_M * SK_LIMB_RMS_MAX_M * k2;
    }
    t->count.limb_searches++;
    /* the second start: with a pose database, every other search the
     * limb configuration of its records that puts the limb's markers
     * nearest to unlabeled points (turns and database starts in turn,
     * limb_db); else, and without one, the next turned start */
    t->limb_db[s] = (uint8_t)(1U - t->limb_db[s]);
    /* its reach was set by limb_reacquire; the start goes into the start's
     * scratch pose, idle once started */
    have_db = (t->limb_db[s] != 0U) && sk_posedb_limb_start(t, s, in_sub, t->limb_lost_m[s], &base, &t->pdb.prior);
    for (i = 0U; i < SK_LIMB_TRIES; i++) {
        bool from_db = have_db && (i == 1U);
        sk_pose_t st = from_db ? t->pdb.prior : base;
        float msr = 0.0f;
        uint32_t made;
        k = 0U;
        if ((i > 0U) && !from_db) {
            /* 1 .. SK_LIMB_STARTS-1 in turn */
            t->limb_turn[s] = (uint8_t)((t->limb_turn[s] % (SK_LIMB_STARTS - 1U)) + 1U);
            k = t->limb_turn[s];
        }
        if (k > 0U) {
            uint32_t axis = (k - 1U) / 2U;
            sk_vec3_t ax = sk_vec3((axis == 0U) ? 1.0f : 0.0f, (axis == 1U) ? 1.0f : 0.0f, (axis == 2U) ? 1.0f : 0.0f);
            float right = 0.5f * SK_PI_F;
            float ang = ((k % 2U) == 1U) ? right : -right;
            (void)sk_quat_normalize(sk_quat_mul(sk_quat_from_axis_angle(ax, ang), base.q[s]), &st.q[s]);
        }
        made = limb_try(t, in_sub, &st, n_act, &msr);
        if (pose_is_finite(t) &&
            ((made > best_made) || ((made == best_made) && (made > 0U) && (msr < best_msr)))) {
            best_made = made;
            best_msr = msr;
            best = t->pose;
        }
    }
    t->pose = best;
    (void)sk_fk(&t->model, &t->pose, &t->frames);
    (void)sk_label_subtree(t, in_sub, t->params.gate_skel_m);
    kept = (best_made >= n_act) && (best_msr < ok_msr) &&
           (labels_msr(t, in_sub, false) < (rest0 + (SK_LIMB_REST_M * SK_LIMB_REST_M * k2)));
    if (!kept) {
        uint32_t m;
        t->pose = base;
        (void)sk_fk(&t->model, &t->pose, &t->frames);
        for (m = 0U; m < t->n_markers; m++) {
            int16_t o = t->marker_obs[m];
            if ((o >= 0) && (in_sub[t->marker[m].segment] != 0U)) {
                t->obs_label[o] = SK_LABEL_NONE;
                t->marker_obs[m] = -1;
            }
        }
        /* the labels the limb held before the search, back */
        for (m = 0U; m < t->n_markers; m++) {
            int16_t o = held[m];
            if ((o >= 0) && (in_sub[t->marker[m].segment] != 0U)) {
                t->obs_label[o] = (int16_t)m;
                t->marker_obs[m] = o;
            }
        }
    }
    return kept;
}

/* Limb re-acquisition [skeltrack] (docs/algorithms.md 3.1b): after the
 * solve, a limb (a segment and everything below it) that has at least
 * SK_LIMB_MIN_ACTIVE active markers, SK_LIMB_MIN_UNLABELED of them
 * unlabeled and at most one in SK_LIMB_LABELED_DIV labeled, while its parent
 * segment holds SK_LIMB_PARENT_LABELS labels of its own, was left behind by
 * the body
 * (held by the prior since, section 5.7, or by a label or two that stayed
 * on it) and the skeleton stage cannot find it. It is searched for, its
 * labels freed, among the unlabeled points
 * (limb_search), at most once per SK_LIMB_RETRY_US. A limb found keeps its new
 * rotations as if it had not moved (no velocity from the jump), and its
 * markers count as not seen in the last frame. */
static void limb_reacquire(sk_tracker_t *t)
{
    uint8_t lab[SK_MAX_SEGMENTS];
    uint8_t act[SK_MAX_SEGMENTS];
    uint8_t own[SK_MAX_SEGMENTS];
    uint8_t own_act[SK_MAX_SEGMENTS];
    uint32_t s;
    uint32_t m;
    uint32_t searched = 0U;
    for (s = 0U; s < SK_MAX_SEGMENTS; s++) {
        lab[s] = 0U;
        act[s] = 0U;
        own[s] = 0U;
        own_act[s] = 0U;
    }
    for (m = 0U; m < t->n_markers; m++) {
        uint32_t sg = t->marker[m].segment;
        if (t->marker[m].active != 0U) {
            count_up_chain(t, sg, act);
            own_act[sg] = (own_act[sg] < 255U) ? (uint8_t)(own_act[sg] + 1U) : own_act[sg];
            if (t->marker_obs[m] >= 0) {
                count_up_chain(t, sg, lab);
                own[sg] = (own[sg] < 255U) ? (uint8_t)(own[sg] + 1U) : own[sg];
            }
        }
    }
    for (s = 1U; s < t->model.n_segments; s++) {
        int32_t p = t->model.seg[s].parent;
        /* lost: the limb, and its top segment itself (else the lost part
         * is a limb further down, searched for on its own) */
        bool lost = ((lab[s] * SK_LIMB_LABELED_DIV) <= act[s]) && (act[s] >= SK_LIMB_MIN_ACTIVE) &&
                    (act[s] >= (SK_LIMB_MIN_UNLABELED + lab[s])) &&
                    ((own[s] * SK_LIMB_LABELED_DIV) <= own_act[s]);
        t->limb_lost_m[s] = 0.0f;
        if ((p >= 0) && lost && (own[p] >= SK_LIMB_PARENT_LABELS)) {
            uint8_t in_sub[SK_MAX_SEGMENTS];
            bool due;
            bool found;
            subtree_of(&t->model, s, in_sub);
            /* flagged before its search, found or not: no new marker from a
             * ghost in its reach this frame (sk_label_candidates) */
            t->limb_lost_m[s] = limb_reach(t, in_sub);
            due = (searched < SK_LIMB_PER_FRAME) && (t->t_prev_us >= t->limb_next_us[s]) &&
                  (limb_points(t, s, t->limb_lost_m[s]) >= SK_LIMB_MIN_ACTIVE);
            found = due && limb_search(t, s, in_sub, act[s]);
            searched += due ? 1U : 0U;
            if (!due) {
                /* searched for in vain a moment ago, no points near it, or
                 * SK_LIMB_PER_FRAME limbs searched for this frame already */
            } else if (!found) {
                t->limb_next_us[s] = t->t_prev_us + SK_LIMB_RETRY_US;
            } else {
                uint32_t a;
                for (a = 0U; a < t->model.n_segments; a++) {
                    if (in_sub[a] != 0U) {
                        t->pose_prev.q[a] = t->pose.q[a];
                    }
                }
                for (m = 0U; m < t->n_markers; m++) {
                    if (in_sub[t->marker[m].segment] != 0U) {
                        t->marker[m].seen_last = 0U;
                    }
                }
                t->count.limbs_reacquired++;
            }
        }
    }
}

static sk_status_t track_frame(sk_tracker_t *t, sk_result_t *out, int64_t t_us)
{
    sk_solve_info_t info;
    sk_status_t st;
    sk_vec3_t shift;
    uint32_t n_tg;
    uint32_t m;
    uint32_t n_active = 0U;
    uint32_t n_seen = 0U;
    uint32_t n_lab = 0U;
    uint32_t moved;
    float rms = 0.0f;
    bool bad;
    bool pose_ok = true;
    predict_pose(t);
    t->pose_prev = t->pose;
    for (m = 0U; m < t->n_markers; m++) {
        t->marker_obs[m] = -1;
        n_active += t->marker[m].active;
        n_seen += ((t->marker[m].active != 0U) && (t->marker[m].seen_last != 0U)) ? 1U : 0U;
    }
    /* 1. labeling from the previous frame, then the skeleton */
    shift = sk_label_stage_pred(t);
    t->frame_shift = shift;
    if (sk_vec3_norm2(shift) > 0.0f) {
        /* the subject jumped: start the solve from the shifted pose */
        t->pose.root_m = sk_vec3_add(t->pose.root_m, shift);
        t->pose_prev.root_m = t->pose.root_m;
        t->pose_pred = t->pose;
        (void)sk_fk(&t->model, &t->pose, &t->frames);
    }
    for (m = 0U; m < t->n_markers; m++) {
        n_lab += (t->marker_obs[m] >= 0) ? 1U : 0U;
    }
    if ((n_active >= 4U) && ((n_seen < 3U) || ((2U * n_lab) < n_seen))) {
        /* the previous frame explains little of this one: find the body */
        if (reacquire(t, n_active)) {
            t->pose_prev = t->pose;
            t->pose_pred = t->pose;
        }
    }
    (void)sk_label_swap_check(t);
    (void)sk_label_return_check(t);
    (void)sk_label_exchange_check(t);
    n_tg = collect_targets(t);
    sk_tracker_hold_free(t, n_tg);
    t->pose = t->pose_pred;
    st = sk_tracker_solve(t, n_tg, &t->pose, &t->pose_pred, &info);
    if (sk_label_stage_skeleton(t) > 0U) {
        n_tg = collect_targets(t);
        st = sk_tracker_solve(t, n_tg, &t->pose, &t->pose_pred, &info);
    }
    /* a label on the wrong one of two neighbours, then the outliers */
    moved = sk_label_move_check(t);
    if ((moved + drop_outliers(t)) > 0U) {
        n_tg = collect_targets(t);
        st = sk_tracker_solve(t, n_tg, &t->pose, &t->pose_pred, &info);
    }
    if (st == SK_E_NOCONV) {
        t->count.solver_noconv++;
        out->flags |= SK_RF_NOCONV;
    } else if ((st != SK_OK) || !pose_is_finite(t)) {
        /* the solver refused: hold the previous pose, this frame is bad */
        t->pose = t->pose_prev;
        (void)sk_fk(&t->model, &t->pose, &t->frames);
        pose_ok = false;
    } else {
        /* converged */
    }
    if (pose_ok) {
        /* limbs left behind, from the unlabeled points */
        limb_reacquire(t);
    }
    /* new markers from persistent ghosts on the body */
    sk_label_candidates(t, t_us);
    /* 3. update step */
    update_markers(t);
    /* 4. quality and lost track */
    n_lab = n_tg;
    out->cost = frame_cost(t, &info);
    if (n_lab > 0U) {
        rms = sqrtf(info.cost_data / (float)n_lab);
    }
    bad = !pose_ok || (n_lab < 3U) || ((float)n_lab < (t->params.lost_min_fraction * (float)n_active)) ||
          (rms > t->params.lost_cost_m);
    if (!bad && (t->cost_level > 0.0f) && (rms > 0.015f) && (rms > (8.0f * t->cost_level))) {
        bad = true;
    }
    update_velocity(t, !bad);
    if (!bad) {
        refine_size(t, n_tg);
    }
    if (bad) {
        t->bad_run++;
        t->count.bad_frames++;
        out->flags |= SK_RF_BAD_FRAME;
    } else {
        t->bad_run = 0U;
        t->cost_level = (t->cost_level > 0.0f) ? ((0.98f * t->cost_level) + (0.02f * rms)) : rms;
        lambda_push(t, out->cost);
    }
    if (t->bad_run >= t->params.lost_frames) {
        t->count.lost_events++;
        out->flags |= SK_RF_LOST;
        publish(t, out, false);
        sk_tracker_reset(t);
        st = SK_E_LOST;
    } else {
        out->flags |= SK_RF_TRACKING;
        publish(t, out, !bad);
        st = SK_OK;
    }
    return st;
}

/* Checks that skip a frame before it touches the tracker's state. */
static sk_status_t frame_check(sk_tracker_t *t, const sk_frame_t *in, sk_result_t *out)
{
    sk_status_t st = SK_OK;
    if (in->n_obs > SK_MAX_OBS) {
        t->count.capacity_frames++;
        t->count.bad_frames++;
        out->flags = SK_RF_BAD_FRAME;
        st = SK_E_CAPACITY;
    } else if ((in->n_obs > 0U) && (in->xyz == NULL)) {
        st = SK_E_ARG;
    } else if (t->have_time && !(in->t_us > t->t_prev_us)) {
        t->count.time_frames++;
        t->count.bad_frames++;
        out->flags = SK_RF_BAD_FRAME;
        st = SK_E_TIME;
    } else {
        /* processed */
    }
    return st;
}

static void frame_time(sk_tracker_t *t, int64_t t_us)
{
    if (t->have_time) {
        int64_t d_us = t_us - t->t_prev_us;
        float dt = (float)d_us * 1.0e-6f;
        t->dt_s = (dt < 0.5f) ? dt : 0.5f;
        if (dt > SK_GAP_S) {
            /* a long gap: velocities mean nothing any more */
            uint32_t m;
            for (m = 0U; m < t->n_markers; m++) {
                t->marker[m].seen_last = 0U;
            }
        }
    } else {
        t->dt_s = 0.01f;
    }
    t->t_prev_us = t_us;
    t->have_time = true;
}

static sk_status_t init_frame(sk_tracker_t *t, sk_result_t *out, uint32_t n_ok)
{
    sk_pose_t pose;
    sk_status_t st;
    sk_pose_rest(&t->model, &pose);
    st = (n_ok > 0U) ? run_init(t, &pose) : SK_E_CANNOT_INIT;
    if (st == SK_OK) {
        start_from_pose(t, &pose);
        t->count.inits++;
        out->flags |= SK_RF_INIT | SK_RF_TRACKING;
        out->cost = 0.0f;
        publish(t, out, true);
    } else {
        t->count.init_failures++;
        publish(t, out, false);
        st = SK_E_NOT_INITIALIZED;
    }
    return st;
}

sk_status_t sk_tracker_step(sk_tracker_t *t, const sk_frame_t *in, sk_result_t *out)
{
    sk_status_t st = SK_E_ARG;
    if ((t != NULL) && (in != NULL) && (out != NULL)) {
        result_clear(out, in->t_us, in->n_obs);
        t->count.frames++;
        st = frame_check(t, in, out);
        if (st == SK_OK) {
            uint32_t n_ok;
            frame_time(t, in->t_us);
            n_ok = frame_prepare(t, in);
            if (n_ok == 0U) {
                t->count.empty_frames++;
                out->flags |= SK_RF_EMPTY;
            }
            if (t->initialized == 0U) {
                st = init_frame(t, out, n_ok);
            } else {
                st = track_frame(t, out, in->t_us);
            }
        }
        out->status = st;
    }
    return st;
}
