/*
 * sk_init_fit.c - what the model-fitting starts share: the skin point a
 * marker is pulled to, and the score of a fitted hypothesis.
 */
#include "sk_internal.h"

#include <math.h>
#include <stddef.h>

/* Residual cap per point in the score: a point further off the skin than
 * this counts as this much (clutter must not dominate the choice). */
#define FIT_ERR_CAP_M 0.10f
/* Score of a model none of whose segments gets a point. */
#define FIT_EMPTY_M2 0.0004f

sk_vec3_t sk_init_skin_local(const sk_model_t *m, const sk_frames_t *f, uint32_t seg, sk_vec3_t z)
{
    sk_vec3_t a;
    sk_vec3_t b;
    sk_vec3_t c;
    sk_vec3_t u;
    float tt = 0.0f;
    sk_frames_bone(m, f, seg, &a, &b);
    (void)sk_vec3_point_segment_dist(z, a, b, &tt);
    c = sk_vec3_add(a, sk_vec3_scale(sk_vec3_sub(b, a), tt));
    if (sk_vec3_normalize(sk_vec3_sub(z, c), &u) != SK_OK) {
        u = sk_vec3(1.0f, 0.0f, 0.0f);
    }
    c = sk_vec3_add(c, sk_vec3_scale(u, m->seg[seg].radius_m));
    return sk_mat3_tmulv(f->rmat[seg], sk_vec3_sub(c, f->pos_m[seg]));
}

float sk_init_bone_dist(const sk_model_t *m, const sk_frames_t *f, sk_vec3_t z, uint32_t *seg, float *radius_m)
{
    sk_vec3_t a;
    sk_vec3_t b;
    float lik;
    uint32_t s = sk_segment_best(m, f, z, &lik);
    sk_frames_bone(m, f, s, &a, &b);
    *seg = s;
    *radius_m = m->seg[s].radius_m;
    return sk_vec3_point_segment_dist(z, a, b, NULL);
}

static float fit_score(sk_tracker_t *t, const sk_pose_t *pose, float len, bool limbs_only, float *rms_out);

float sk_init_fit_score(sk_tracker_t *t, const sk_pose_t *pose, float *rms_out)
{
    return fit_score(t, pose, 1.0f, true, rms_out);
}

float sk_init_fit_score_at(sk_tracker_t *t, const sk_pose_t *pose, float len, float *rms_out)
{
    return fit_score(t, pose, len, false, rms_out);
}

/* The fit score of pose: mean squared skin distance of the points to their
 * most likely segments (capped), plus a term per segment no point rides;
 * limbs_only: only limb segments and the head count as empty (a short trunk
 * or neck segment without a marker of its own is common). */
static float fit_score(sk_tracker_t *t, const sk_pose_t *pose, float len, bool limbs_only, float *rms_out)
{
    float cap = FIT_ERR_CAP_M * len;
    float sum = 0.0f;
    float score;
    uint32_t n = 0U;
    uint32_t occupied = 0U;
    uint32_t j;
    uint8_t occ[SK_MAX_SEGMENTS];
    (void)sk_fk(&t->model, pose, &t->frames);
    for (j = 0U; j < SK_MAX_SEGMENTS; j++) {
        occ[j] = 0U;
    }
    for (j = 0U; j < t->n_valid; j++) {
        if (t->obs_state[j] == SK_OBS_VALID) {
            uint32_t s;
            float r;
            float e = fabsf(sk_init_bone_dist(&t->model, &t->frames, t->obs[j], &s, &r) - r);
            e = (e < cap) ? e : cap;
            sum += e * e;
            n++;
            occ[s] = 1U;
        }
    }
    for (j = 0U; (j < t->model.n_segments) && (j < SK_MAX_SEGMENTS); j++) {
        const sk_segment_t *sg = &t->model.seg[j];
        bool counts = !limbs_only || (sg->limb_level > 0U) || (sg->role == (uint8_t)SK_ROLE_HEAD);
        occupied += counts ? occ[j] : 1U;
    }
    if (n == 0U) {
        *rms_out = cap;
        score = 1.0e9f;
    } else {
        uint32_t empty = t->model.n_segments - occupied;
        float mean = sum / (float)n;
        *rms_out = sqrtf(mean);
        /* empty segments mean the model does not cover the cloud */
        score = mean + (((FIT_EMPTY_M2 * len * len) * (float)empty) / (float)t->model.n_segments);
    }
    return score;
}

/* Virtual targets holding each hand and foot near its rest orientation
 * relative to its parent (t->frames current); returns the new count. */
static uint32_t rest_end_targets(sk_tracker_t *t, float w, uint32_t n_tg)
{
    uint32_t n = n_tg;
    if (w > 0.0f) {
        uint32_t s;
        for (s = 1U; (s < t->model.n_segments) && (s < SK_MAX_SEGMENTS) && (n < SK_MAX_TARGETS); s++) {
            const sk_segment_t *sg = &t->model.seg[s];
            if ((sg->limb_level == 3U) && (sg->parent >= 0) && (sg->parent < (int32_t)SK_MAX_SEGMENTS)) {
                uint32_t p = (uint32_t)sg->parent;
                t->tg[n].segment = s;
                t->tg[n].local_m = sg->end_m;
                t->tg[n].target_m = sk_vec3_add(t->frames.pos_m[s], sk_mat3_mulv(t->frames.rmat[p], sg->end_m));
                t->tg[n].weight = w;
                n++;
            }
        }
    }
    return n;
}

void sk_init_icp(sk_tracker_t *t, sk_pose_t *pose, const sk_init_icp_t *c, const sk_pose_t *prior)
{
    sk_solve_params_t sp = t->params.solve;
    uint32_t it;
    uint32_t j;
    sp.max_iter = 5U;
    sp.huber_m = c->huber_m;
    if (c->prior_w > 0.0f) {
        sp.w_prior = c->prior_w;
        sp.w_prior_free = c->prior_w;
    }
    for (it = 0U; (it < c->iters) && (it < SK_INIT_ICP_MAX_ITERS); it++) {
        uint32_t n_tg = 0U;
        (void)sk_fk(&t->model, pose, &t->frames);
        for (j = 0U; (j < t->n_valid) && (n_tg < SK_MAX_TARGETS); j++) {
            if (t->obs_state[j] == SK_OBS_VALID) {
                float lik;
                uint32_t s = sk_segment_best(&t->model, &t->frames, t->obs[j], &lik);
                if (lik >= c->lik_use) {
                    t->tg[n_tg].segment = s;
                    t->tg[n_tg].local_m = sk_init_skin_local(&t->model, &t->frames, s, t->obs[j]);
                    t->tg[n_tg].target_m = t->obs[j];
                    t->tg[n_tg].weight = 1.0f;
                    n_tg++;
                }
            }
        }
        if (n_tg < c->min_points) {
            break;
        }
        n_tg = rest_end_targets(t, c->rest_end_w, n_tg);
        (void)sk_solve_pose(&t->model, &sp, t->tg, n_tg, prior, pose, &t->sw, NULL);
    }
}
