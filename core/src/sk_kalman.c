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

void sk_kalman_marker_alts(sk_marker_t *mk, const sk_model_t *m)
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
    mk->n_alt = (uint8_t)n;
    for (s = 0U; s < SK_ALT_SEGS; s++) {
        mk->alt_spread[s] = -1.0f;
    }
}

static sk_vec3_t to_local(const sk_frames_t *f, uint32_t seg, sk_vec3_t z)
{
    return sk_mat3_tmulv(f->rmat[seg], sk_vec3_sub(z, f->pos_m[seg]));
}

bool sk_kalman_marker_assoc(sk_marker_t *mk, const sk_tracker_t *t, sk_vec3_t z, float dt_s)
{
    const sk_params_t *p = &t->params;
    const sk_frames_t *f = &t->frames;
    float a = dt_s / p->seg_tau_s; /* seg_tau_s > 0 checked */
    float best = -1.0f;
    uint32_t bk = 0U;
    uint32_t k;
    bool moved = false;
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
    /* judge only after about two time constants of data */
    if ((best >= 0.0f) && (((float)mk->seen_frames * dt_s) > (2.0f * p->seg_tau_s)) &&
        (mk->spread_own > (p->seg_switch_min_m * p->seg_switch_min_m)) &&
        (mk->spread_own > (p->seg_switch_ratio * best))) {
        uint8_t ns = mk->alt_seg[bk];
        sk_vec3_t nm = mk->alt_mean[bk];
        mk->segment = ns;
        sk_kalman_marker_start(mk, nm, p->kf_init_var);
        sk_kalman_marker_alts(mk, &t->model);
        mk->seen_frames = 0U;
        moved = true;
    }
    return moved;
}
