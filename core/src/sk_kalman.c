/*
 * sk_kalman.c - the update step (paper VI): per marker, a fast zero-motion
 * Kalman filter on its offset in its segment's frame (R_t, follows the skin
 * moving over the bone), held near a slow one (R^_t, absorbs marker shift
 * and initialization error); and the change of a marker's segment when its
 * spread shows it rides another segment.
 *
 * The filters are isotropic (one variance for the three axes): the process
 * and measurement noises are the same along every axis, so the covariance
 * stays a multiple of the identity and each filter is three scalar updates.
 */
#include "sk_internal.h"

#include <math.h>

void sk_kalman_marker_start(sk_marker_t *mk, sk_vec3_t local_m, float init_var)
{
    uint32_t k;
    mk->off_m = local_m;
    mk->off_slow_m = local_m;
    mk->var_fast = init_var;
    mk->var_slow = init_var;
    mk->spread_own = 0.0f;
    for (k = 0U; k < SK_ALT_SEGS; k++) {
        mk->alt_spread[k] = -1.0f; /* no statistics yet */
        mk->alt_mean[k] = sk_vec3(0.0f, 0.0f, 0.0f);
    }
}

/* One scalar-gain Kalman update of a 3-vector state. */
static void kf_update(sk_vec3_t *x, float *var, float q_dt, float r, sk_vec3_t y)
{
    float pv = *var + q_dt;
    float k = pv / (pv + r); /* r > 0 is checked by the parameters */
    *x = sk_vec3_add(*x, sk_vec3_scale(sk_vec3_sub(y, *x), k));
    *var = (1.0f - k) * pv;
}

void sk_kalman_marker_update(sk_marker_t *mk, const sk_params_t *p, sk_vec3_t local_m, float dt_s)
{
    float pf;
    float k2;
    kf_update(&mk->off_slow_m, &mk->var_slow, p->kf_slow_q * dt_s, p->kf_slow_r, local_m);
    kf_update(&mk->off_m, &mk->var_fast, p->kf_fast_q * dt_s, p->kf_fast_r, local_m);
    /* hold R_t near R^_t: fuse R^_t as a pseudo-measurement */
    pf = mk->var_fast;
    k2 = pf / (pf + p->kf_tie_r);
    mk->off_m = sk_vec3_add(mk->off_m, sk_vec3_scale(sk_vec3_sub(mk->off_slow_m, mk->off_m), k2));
    mk->var_fast = (1.0f - k2) * pf;
}

/* a segment this likely at the marker (and not a neighbour) is a
 * candidate too [skeltrack]: with the arms hanging, a forearm marker beside
 * the hip can start on the pelvis, which is no kinematic neighbour of the
 * forearm, and could never move to it. Limb segments only, or any segment
 * for a limb marker. */
#define SK_ALT_LIK_MIN 0.05f

void sk_kalman_marker_alts(sk_marker_t *mk, const sk_model_t *m, const sk_frames_t *f, sk_vec3_t z)
{
    uint32_t n = 0U;
    uint32_t s;
    int32_t par = m->seg[mk->segment].parent;
    if (par >= 0) {
        mk->alt_seg[n] = (uint8_t)par;
        n++;
    }
    for (s = (uint32_t)mk->segment + 1U; (s < m->n_segments) && (n < SK_ALT_SEGS); s++) {
        if (m->seg[s].parent == (int32_t)mk->segment) {
            mk->alt_seg[n] = (uint8_t)s;
            n++;
        }
    }
    /* then the most likely other segments at z, best first (ties: lowest
     * index); trunk, neck and head move nearly as one: two of them that are
     * not neighbours are no useful pair to tell apart by spread */
    n = sk_segment_more_likely(m, f, z, mk->segment, m->seg[mk->segment].limb_level == 0U, SK_ALT_LIK_MIN,
                               mk->alt_seg, n, SK_ALT_SEGS);
    mk->n_alt = (uint8_t)n;
    for (s = 0U; s < SK_ALT_SEGS; s++) {
        mk->alt_spread[s] = -1.0f;
    }
    for (s = 0U; s < (1U + SK_ALT_SEGS); s++) {
        mk->rig_partner[s] = -1;
        mk->rig_n[s] = 0U;
        mk->rig_mean[s] = 0.0f;
        mk->rig_spread[s] = 0.0f;
    }
}

void sk_kalman_seg_partners(sk_tracker_t *t, uint32_t seg)
{
    uint32_t s0 = 0U;
    uint32_t s1 = SK_MAX_SEGMENTS;
    uint32_t s;
    uint32_t j;
    if (seg < SK_MAX_SEGMENTS) {
        s0 = seg;
        s1 = seg + 1U;
    }
    for (s = s0; s < s1; s++) {
        t->seg_first[s] = -1;
        t->seg_second[s] = -1;
    }
    for (j = 0U; j < t->n_markers; j++) {
        uint32_t sj = t->marker[j].segment;
        if ((t->marker[j].active != 0U) && (t->marker_obs[j] >= 0) && (sj >= s0) && (sj < s1)) {
            if (t->seg_first[sj] < 0) {
                t->seg_first[sj] = (int16_t)j;
            } else if (t->seg_second[sj] < 0) {
                t->seg_second[sj] = (int16_t)j;
            } else {
                /* a third: not needed */
            }
        }
    }
}

/* a marker whose distance to its own segment's partner spreads this much
 * (RMS, m) and seg_switch_ratio times more than to an alternative's partner
 * rides that alternative */
#define SK_RIGID_MIN_M 0.01f

static sk_vec3_t to_local(const sk_frames_t *f, uint32_t seg, sk_vec3_t z)
{
    return sk_mat3_tmulv(f->rmat[seg], sk_vec3_sub(z, f->pos_m[seg]));
}

/* Slot k of marker id's rigidity statistics on segment seg: its partner (a
 * marker labeled this frame on seg, lowest id first, kept while it stays on
 * seg) and the running mean and spread of the distance to it. */
static void rigid_slot(sk_marker_t *mk, uint32_t id, const sk_tracker_t *t, uint32_t k, uint32_t seg, sk_vec3_t z,
                       float a)
{
    int16_t pj = mk->rig_partner[k];
    if ((pj >= 0) && (((uint32_t)pj >= t->n_markers) || (t->marker[pj].active == 0U) ||
                      (t->marker[pj].segment != seg))) {
        pj = -1;
    }
    if (pj < 0) {
        mk->rig_n[k] = 0U;
        /* the lowest id labeled on seg other than this one
         * (sk_kalman_seg_partners) */
        if (seg < SK_MAX_SEGMENTS) {
            if ((int32_t)t->seg_first[seg] != (int32_t)id) {
                pj = t->seg_first[seg];
            } else {
                pj = t->seg_second[seg];
            }
        }
        mk->rig_partner[k] = pj;
    }
    if ((pj >= 0) && (t->marker_obs[pj] >= 0)) {
        float d = sk_vec3_dist(z, t->obs[t->marker_obs[pj]]);
        if (mk->rig_n[k] == 0U) {
            mk->rig_mean[k] = d;
            mk->rig_spread[k] = 0.0f;
        } else {
            float e;
            mk->rig_mean[k] += a * (d - mk->rig_mean[k]);
            e = d - mk->rig_mean[k];
            mk->rig_spread[k] = ((1.0f - a) * mk->rig_spread[k]) + (a * e * e);
        }
        if (mk->rig_n[k] < 0xFFFFU) {
            mk->rig_n[k]++;
        }
    }
}

bool sk_kalman_marker_assoc(sk_marker_t *mk, uint32_t id, const sk_tracker_t *t, sk_vec3_t z, float dt_s)
{
    const sk_params_t *p = &t->params;
    const sk_frames_t *f = &t->frames;
    float a = dt_s / p->seg_tau_s; /* seg_tau_s > 0 checked */
    float best = -1.0f;
    uint32_t bk = 0U;
    uint32_t k;
    bool moved = false;
    bool rigid = false;
    sk_vec3_t y = to_local(f, mk->segment, z);
    if (a > 1.0f) {
        a = 1.0f;
    }
    mk->spread_own = ((1.0f - a) * mk->spread_own) + (a * sk_vec3_dist2(y, mk->off_slow_m));
    for (k = 0U; k < mk->n_alt; k++) {
        sk_vec3_t ya = to_local(f, mk->alt_seg[k], z);
        if (mk->alt_spread[k] < 0.0f) {
            mk->alt_mean[k] = ya;
            mk->alt_spread[k] = 0.0f;
        } else {
            mk->alt_mean[k] = sk_vec3_add(mk->alt_mean[k], sk_vec3_scale(sk_vec3_sub(ya, mk->alt_mean[k]), a));
            mk->alt_spread[k] = ((1.0f - a) * mk->alt_spread[k]) + (a * sk_vec3_dist2(ya, mk->alt_mean[k]));
        }
        if ((best < 0.0f) || (mk->alt_spread[k] < best)) {
            best = mk->alt_spread[k];
            bk = k;
        }
    }
    /* rigidity against one partner on the own segment and on each
     * alternative: pose-free, so it works where the pose of the segments
     * involved is poorly held (a marker near a joint, taken for the
     * neighbour's, leaves that neighbour short of markers, and the frames
     * the spreads above are measured in go wrong with it) */
    {
        float judge_n = (2.0f * p->seg_tau_s) / ((dt_s > 0.0f) ? dt_s : 0.01f);
        float rbest = -1.0f;
        uint32_t rk = 0U;
        rigid_slot(mk, id, t, 0U, mk->segment, z, a);
        for (k = 0U; k < mk->n_alt; k++) {
            rigid_slot(mk, id, t, 1U + k, mk->alt_seg[k], z, a);
            if (((float)mk->rig_n[1U + k] > judge_n) && ((rbest < 0.0f) || (mk->rig_spread[1U + k] < rbest))) {
                rbest = mk->rig_spread[1U + k];
                rk = k;
            }
        }
        if ((rbest >= 0.0f) && ((float)mk->rig_n[0] > judge_n) &&
            (mk->rig_spread[0] > (SK_RIGID_MIN_M * SK_RIGID_MIN_M * sk_length_scale2(t))) &&
            (mk->rig_spread[0] > (p->seg_switch_ratio * rbest))) {
            rigid = true;
            bk = rk;
        }
    }
    /* judge only after about two time constants of data */
    if (rigid || ((best >= 0.0f) && (((float)mk->seen_frames * dt_s) > (2.0f * p->seg_tau_s)) &&
                  (mk->spread_own > (p->seg_switch_min_m * p->seg_switch_min_m)) &&
                  (mk->spread_own > (p->seg_switch_ratio * best)))) {
        uint8_t ns = mk->alt_seg[bk];
        sk_vec3_t nm = mk->alt_mean[bk];
        mk->segment = ns;
        sk_kalman_marker_start(mk, nm, p->kf_init_var);
        sk_kalman_marker_alts(mk, &t->model, f, z);
        mk->seen_frames = 0U;
        moved = true;
    }
    return moved;
}
