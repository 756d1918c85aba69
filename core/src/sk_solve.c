/*
 * sk_solve.c - bounded Levenberg-Marquardt pose optimization with analytic
 * Jacobians on the normal equations (Cholesky).
 *
 * Parameter vector: x[0..2] root translation, x[3+3s .. 5+3s] a world-frame
 * rotation increment about the base of segment s, applied to the local
 * rotation as q_s <- exp(R_parent^T w) q_s. For a point p on segment s and
 * an ancestor a (s included), dp/dw_a = -[p - pos_a]x, so every block of
 * J^T J has the closed form (d_a . d_b) I - d_b d_a^T with d = p - pos. Only
 * the lower triangle of J^T J is filled; that is what the factor reads.
 */
#include "skeltrack/sk_solve.h"

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <string.h>

#include "skeltrack/sk_linalg.h"

#define LM_MAX_TRIES 8U
#define LM_LAMBDA0 1.0e-4f
/* predicted decreases below this (m^2: (3 um)^2) are float noise */
#define LM_PRED_ABS_MIN 1.0e-11f
#define LM_LAMBDA_MIN 1.0e-7f
#define LM_LAMBDA_MAX 1.0e6f

void sk_solve_params_default(sk_solve_params_t *p)
{
    if (p != NULL) {
        p->max_iter = 10U;
        p->w_limit = 0.05f;
        p->w_prior = 1.0e-3f;
        p->w_prior_free = 1.0e-2f;
        p->w_prior_root = 1.0e-4f;
        p->huber_m = 0.02f;
        p->tol_step = 1.0e-5f;
        p->tol_cost_rel = 1.0e-6f;
    }
}

static float minf(float a, float b)
{
    return (a < b) ? a : b;
}

static float maxf(float a, float b)
{
    return (a > b) ? a : b;
}

/* Inverse left Jacobian of SO(3) at rotation vector phi. */
static sk_mat3_t jl_inv(sk_vec3_t phi)
{
    sk_mat3_t s;
    sk_mat3_t s2;
    sk_mat3_t r;
    float th = sk_vec3_norm(phi);
    float c;
    int i;
    int j;
    s = sk_mat3_skew(phi);
    s2 = sk_mat3_mul(s, s);
    r = sk_mat3_identity();
    if (!(th > 1.0e-3f)) {
        c = 1.0f / 12.0f;
    } else {
        float sn = sinf(th);
        if (!(sn > 1.0e-4f)) {
            c = 1.0f / (th * th);
        } else {
            c = (1.0f / (th * th)) - ((1.0f + cosf(th)) / (2.0f * th * sn));
        }
    }
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            r.m[i][j] += (-0.5f * s.m[i][j]) + (c * s2.m[i][j]);
        }
    }
    return r;
}

static float comp(sk_vec3_t v, int i)
{
    float r = v.z;
    if (i == 0) {
        r = v.x;
    } else if (i == 1) {
        r = v.y;
    } else {
        /* z */
    }
    return r;
}

static bool seg_limited(const sk_segment_t *s)
{
    return (s->lim_lo_rad.x > -SK_LIMIT_FREE_RAD) || (s->lim_lo_rad.y > -SK_LIMIT_FREE_RAD) ||
           (s->lim_lo_rad.z > -SK_LIMIT_FREE_RAD) || (s->lim_hi_rad.x < SK_LIMIT_FREE_RAD) ||
           (s->lim_hi_rad.y < SK_LIMIT_FREE_RAD) || (s->lim_hi_rad.z < SK_LIMIT_FREE_RAD);
}

/* Signed excess of component i of rv over segment s's box (0 inside). */
static float limit_excess(const sk_segment_t *s, sk_vec3_t rv, int i)
{
    float v = comp(rv, i);
    float lo = comp(s->lim_lo_rad, i);
    float hi = comp(s->lim_hi_rad, i);
    float e = 0.0f;
    if (v > hi) {
        e = v - hi;
    } else if (v < lo) {
        e = v - lo;
    } else {
        /* inside */
    }
    return e;
}

float sk_solve_limit_cost(const sk_model_t *m, const sk_pose_t *pose)
{
    float c = 0.0f;
    uint32_t s;
    int i;
    uint32_t ns = ((m != NULL) && (pose != NULL)) ? m->n_segments : 0U;
    for (s = 1U; (s < ns) && (s < SK_MAX_SEGMENTS); s++) {
        if (seg_limited(&m->seg[s])) {
            sk_vec3_t rv = sk_quat_to_rotvec(pose->q[s]);
            for (i = 0; i < 3; i++) {
                float e = limit_excess(&m->seg[s], rv, i);
                c += e * e;
            }
        }
    }
    return c;
}

static float huber(float e2, float delta, float *wt)
{
    float rho = e2;
    *wt = 1.0f;
    if ((delta > 0.0f) && (e2 > (delta * delta))) {
        float e = sqrtf(e2);
        rho = (2.0f * delta * e) - (delta * delta);
        *wt = delta / e; /* e > delta > 0 */
    }
    return rho;
}

/* f(C) at pose whose frames are f; robust weights into rw when not NULL. */
static float eval_cost(const sk_model_t *m, const sk_solve_params_t *p, const sk_target_t *tg, uint32_t n_tg,
                       const sk_pose_t *prior, const sk_pose_t *pose, const sk_frames_t *f,
                       const uint8_t *constrained, float *rw, float *data_out)
{
    float c = 0.0f;
    float data = 0.0f;
    uint32_t k;
    for (k = 0U; k < n_tg; k++) {
        sk_vec3_t pt = sk_frames_point(f, tg[k].segment, tg[k].local_m);
        float e2 = sk_vec3_dist2(pt, tg[k].target_m);
        float wt;
        float rho = huber(e2, p->huber_m, &wt);
        if (rw != NULL) {
            rw[k] = wt;
        }
        c += tg[k].weight * rho;
        data += tg[k].weight * e2;
    }
    c += p->w_limit * sk_solve_limit_cost(m, pose);
    if (prior != NULL) {
        uint32_t s;
        c += p->w_prior_root * sk_vec3_dist2(pose->root_m, prior->root_m);
        for (s = 0U; s < m->n_segments; s++) {
            sk_vec3_t phi = sk_quat_to_rotvec(sk_quat_mul(pose->q[s], sk_quat_conj(prior->q[s])));
            float wp = (constrained[s] != 0U) ? p->w_prior : p->w_prior_free;
            c += wp * sk_vec3_norm2(phi);
        }
    }
    if (data_out != NULL) {
        *data_out = data;
    }
    return c;
}

static void add_block(float *jtj, uint32_t n, uint32_t r0, uint32_t c0, float b[3][3])
{
    uint32_t i;
    uint32_t j;
    for (i = 0U; i < 3U; i++) {
        for (j = 0U; j < 3U; j++) {
            jtj[((r0 + i) * n) + c0 + j] += b[i][j];
        }
    }
}

static void add_vec(float *g, uint32_t i0, sk_vec3_t v, float s)
{
    g[i0] += s * v.x;
    g[i0 + 1U] += s * v.y;
    g[i0 + 2U] += s * v.z;
}

static void build_normal(const sk_model_t *m, const sk_solve_params_t *p, const sk_target_t *tg, uint32_t n_tg,
                         const sk_pose_t *prior, const sk_pose_t *pose, sk_solve_work_t *w, uint32_t n)
{
    const sk_frames_t *f = &w->frames;
    uint32_t k;
    uint32_t s;
    uint32_t chain[SK_MAX_SEGMENTS];
    sk_vec3_t d[SK_MAX_SEGMENTS];
    (void)memset(w->jtj, 0, sizeof(float) * n * n);
    (void)memset(w->g, 0, sizeof(float) * n);
    for (k = 0U; k < n_tg; k++) {
        uint32_t len = 0U;
        uint32_t a = tg[k].segment;
        uint32_t i;
        uint32_t j;
        float wk = tg[k].weight * w->rw[k];
        sk_vec3_t pt = sk_frames_point(f, a, tg[k].local_m);
        sk_vec3_t r = sk_vec3_sub(pt, tg[k].target_m);
        float b[3][3];
        /* chain of ancestors, s first, root last */
        for (i = 0U; i < SK_MAX_SEGMENTS; i++) {
            chain[len] = a;
            d[len] = sk_vec3_sub(pt, f->pos_m[a]);
            len++;
            if ((a == 0U) || (m->seg[a].parent < 0)) {
                break;
            }
            a = (uint32_t)m->seg[a].parent;
        }
        /* translation */
        w->jtj[0] += wk;
        w->jtj[n + 1U] += wk;
        w->jtj[(2U * n) + 2U] += wk;
        add_vec(w->g, 0U, r, wk);
        for (i = 0U; i < len; i++) {
            uint32_t ri = 3U + (3U * chain[i]);
            sk_vec3_t da = d[i];
            sk_mat3_t sk;
            uint32_t x;
            uint32_t y;
            sk = sk_mat3_skew(da);
            /* block (a, t) = [d_a]x */
            for (x = 0U; x < 3U; x++) {
                for (y = 0U; y < 3U; y++) {
                    b[x][y] = wk * sk.m[x][y];
                }
            }
            add_block(w->jtj, n, ri, 0U, b);
            add_vec(w->g, ri, sk_vec3_cross(da, r), wk);
            for (j = i; j < len; j++) {
                /* chain is in descending index order: block (a, b) is lower */
                uint32_t cj = 3U + (3U * chain[j]);
                sk_vec3_t db = d[j];
                float dd = sk_vec3_dot(da, db);
                b[0][0] = wk * (dd - (db.x * da.x));
                b[0][1] = wk * (-db.x * da.y);
                b[0][2] = wk * (-db.x * da.z);
                b[1][0] = wk * (-db.y * da.x);
                b[1][1] = wk * (dd - (db.y * da.y));
                b[1][2] = wk * (-db.y * da.z);
                b[2][0] = wk * (-db.z * da.x);
                b[2][1] = wk * (-db.z * da.y);
                b[2][2] = wk * (dd - (db.z * da.z));
                add_block(w->jtj, n, ri, cj, b);
            }
        }
    }
    /* joint limits */
    for (s = 1U; s < m->n_segments; s++) {
        if (seg_limited(&m->seg[s])) {
            sk_vec3_t rv = sk_quat_to_rotvec(pose->q[s]);
            int i;
            bool any = false;
            for (i = 0; i < 3; i++) {
                if (fabsf(limit_excess(&m->seg[s], rv, i)) > 0.0f) {
                    any = true;
                }
            }
            if (any) {
                uint32_t par = (uint32_t)m->seg[s].parent;
                sk_mat3_t a;
                uint32_t ri = 3U + (3U * s);
                a = sk_mat3_mul(jl_inv(rv), sk_mat3_transpose(f->rmat[par]));
                for (i = 0; i < 3; i++) {
                    float e = limit_excess(&m->seg[s], rv, i);
                    if (fabsf(e) > 0.0f) {
                        float b[3][3];
                        uint32_t x;
                        uint32_t y;
                        for (x = 0U; x < 3U; x++) {
                            for (y = 0U; y < 3U; y++) {
                                b[x][y] = p->w_limit * a.m[i][x] * a.m[i][y];
                            }
                            w->g[ri + x] += p->w_limit * a.m[i][x] * e;
                        }
                        add_block(w->jtj, n, ri, ri, b);
                    }
                }
            }
        }
    }
    /* priors */
    if (prior != NULL) {
        sk_vec3_t dr = sk_vec3_sub(pose->root_m, prior->root_m);
        w->jtj[0] += p->w_prior_root;
        w->jtj[n + 1U] += p->w_prior_root;
        w->jtj[(2U * n) + 2U] += p->w_prior_root;
        add_vec(w->g, 0U, dr, p->w_prior_root);
        for (s = 0U; s < m->n_segments; s++) {
            uint32_t ri = 3U + (3U * s);
            float wp = (w->constrained[s] != 0U) ? p->w_prior : p->w_prior_free;
            sk_vec3_t phi = sk_quat_to_rotvec(sk_quat_mul(pose->q[s], sk_quat_conj(prior->q[s])));
            sk_vec3_t gphi = phi;
            if (s > 0U) {
                gphi = sk_mat3_mulv(f->rmat[(uint32_t)m->seg[s].parent], phi);
            }
            w->jtj[(ri * n) + ri] += wp;
            w->jtj[((ri + 1U) * n) + ri + 1U] += wp;
            w->jtj[((ri + 2U) * n) + ri + 2U] += wp;
            add_vec(w->g, ri, gphi, wp);
        }
    }
}

/* -g.dx - 0.5 dx^T A dx with A given by its lower triangle. */
static float predicted_decrease(const float *a, const float *g, const float *dx, uint32_t n)
{
    float lin = 0.0f;
    float quad = 0.0f;
    uint32_t i;
    uint32_t j;
    for (i = 0U; i < n; i++) {
        float row = 0.0f;
        lin += g[i] * dx[i];
        for (j = 0U; j < i; j++) {
            row += a[(i * n) + j] * dx[j];
        }
        quad += dx[i] * ((2.0f * row) + (a[(i * n) + i] * dx[i]));
    }
    return -lin - (0.5f * quad);
}

static void apply_step(const sk_model_t *m, const sk_frames_t *f, const sk_pose_t *x, const float *dx,
                       sk_pose_t *out)
{
    uint32_t s;
    out->root_m = sk_vec3_add(x->root_m, sk_vec3(dx[0], dx[1], dx[2]));
    for (s = 0U; s < m->n_segments; s++) {
        uint32_t i0 = 3U + (3U * s);
        sk_vec3_t om = sk_vec3(dx[i0], dx[i0 + 1U], dx[i0 + 2U]);
        sk_vec3_t eta = om;
        if (s > 0U) {
            eta = sk_mat3_tmulv(f->rmat[(uint32_t)m->seg[s].parent], om);
        }
        (void)sk_quat_normalize(sk_quat_mul(sk_quat_from_rotvec(eta), x->q[s]), &out->q[s]);
    }
    for (s = m->n_segments; s < SK_MAX_SEGMENTS; s++) {
        out->q[s] = x->q[s];
    }
}

static bool pose_finite(const sk_model_t *m, const sk_pose_t *x)
{
    bool ok = sk_vec3_isfinite(x->root_m);
    uint32_t s;
    for (s = 0U; s < m->n_segments; s++) {
        if (isfinite(x->q[s].w + x->q[s].x + x->q[s].y + x->q[s].z) == 0) {
            ok = false;
        }
    }
    return ok;
}

static sk_status_t check_input(const sk_model_t *m, const sk_solve_params_t *p, const sk_target_t *tg,
                               uint32_t n_tg, const sk_pose_t *prior, const sk_pose_t *pose,
                               const sk_solve_work_t *w)
{
    sk_status_t st = SK_OK;
    uint32_t k;
    if ((m == NULL) || (p == NULL) || (pose == NULL) || (w == NULL) || ((tg == NULL) && (n_tg > 0U))) {
        st = SK_E_ARG;
    } else if ((n_tg > SK_MAX_TARGETS) || (m->n_segments == 0U) || (m->n_segments > SK_MAX_SEGMENTS)) {
        st = SK_E_DIM;
    } else if (!pose_finite(m, pose) || ((prior != NULL) && !pose_finite(m, prior))) {
        st = SK_E_NONFINITE;
    } else {
        for (k = 0U; (k < n_tg) && (st == SK_OK); k++) {
            if (tg[k].segment >= m->n_segments) {
                st = SK_E_DIM;
            } else if (!sk_vec3_isfinite(tg[k].target_m) || !sk_vec3_isfinite(tg[k].local_m) ||
                       !(tg[k].weight > 0.0f) || !(tg[k].weight < 1.0e6f)) {
                st = SK_E_NONFINITE;
            } else {
                /* ok */
            }
        }
    }
    return st;
}

/* The optimization proper, on checked input. */
static sk_status_t solve_core(const sk_model_t *m, const sk_solve_params_t *p, const sk_target_t *tg,
                              uint32_t n_tg, const sk_pose_t *prior, sk_pose_t *pose, sk_solve_work_t *w,
                              sk_solve_info_t *info)
{
    sk_status_t st = SK_OK;
    sk_frames_t *tf;
    uint32_t n;
    uint32_t k;
    uint32_t it;
    uint32_t s;
    uint32_t max_iter;
    float cost;
    float data = 0.0f;
    float lambda = LM_LAMBDA0;
    bool converged = false;
    n = 3U + (3U * m->n_segments);
    max_iter = ((p->max_iter >= 1U) && (p->max_iter <= SK_SOLVE_MAX_ITER)) ? p->max_iter : SK_SOLVE_MAX_ITER;

    /* which segments some target depends on */
    (void)memset(w->constrained, 0, sizeof w->constrained);
    for (k = 0U; k < n_tg; k++) {
        uint32_t a = tg[k].segment;
        for (s = 0U; s < SK_MAX_SEGMENTS; s++) {
            w->constrained[a] = 1U;
            if ((a == 0U) || (m->seg[a].parent < 0)) {
                break;
            }
            a = (uint32_t)m->seg[a].parent;
        }
    }
    for (s = 0U; s < m->n_segments; s++) {
        (void)sk_quat_normalize(pose->q[s], &pose->q[s]);
    }
    (void)sk_fk(m, pose, &w->frames);
    cost = eval_cost(m, p, tg, n_tg, prior, pose, &w->frames, w->constrained, w->rw, &data);
    tf = &w->tframes;
    for (it = 0U; (it < max_iter) && !converged; it++) {
        uint32_t tries;
        bool accepted = false;
        float new_cost = cost;
        float new_data = data;
        build_normal(m, p, tg, n_tg, prior, pose, w, n);
        for (tries = 0U; (tries < LM_MAX_TRIES) && !accepted && !converged; tries++) {
            uint32_t i;
            sk_status_t cs;
            (void)memcpy(w->fac, w->jtj, sizeof(float) * n * n);
            for (i = 0U; i < n; i++) {
                w->fac[(i * n) + i] += lambda * (w->jtj[(i * n) + i] + 1.0e-6f);
                w->dx[i] = -w->g[i];
            }
            cs = sk_linalg_spd_solve(w->fac, n, w->dx, w->dx);
            if (cs == SK_OK) {
                /* the decrease of f/2 the quadratic model predicts for this step
                 * (g is half the gradient of f); compared with a share of f */
                float pred = predicted_decrease(w->jtj, w->g, w->dx, n);
                if (!(pred > (p->tol_cost_rel * cost)) || !(pred > LM_PRED_ABS_MIN)) {
                    converged = true; /* nothing left worth a step at float precision */
                } else {
                    apply_step(m, &w->frames, pose, w->dx, &w->trial);
                    (void)sk_fk(m, &w->trial, tf);
                    new_cost = eval_cost(m, p, tg, n_tg, prior, &w->trial, tf, w->constrained, NULL, &new_data);
                    if (new_cost < cost) {
                        accepted = true;
                    }
                }
            }
            if (!accepted && !converged) {
                lambda = minf(lambda * 4.0f, LM_LAMBDA_MAX);
            }
        }
        if (!accepted) {
            /* no step improved: a minimum at this precision, unless the
             * damping can still grow (then the next iteration tries on) */
            if (converged || !(lambda < LM_LAMBDA_MAX)) {
                converged = true;
            }
        } else {
            float maxstep = 0.0f;
            uint32_t i;
            float dec = cost - new_cost;
            for (i = 0U; i < n; i++) {
                float a = fabsf(w->dx[i]);
                maxstep = (a > maxstep) ? a : maxstep;
            }
            *pose = w->trial;
            w->frames = *tf;
            cost = eval_cost(m, p, tg, n_tg, prior, pose, &w->frames, w->constrained, w->rw, &data);
            lambda = maxf(lambda / 3.0f, LM_LAMBDA_MIN);
            if ((maxstep < p->tol_step) || (dec <= (p->tol_cost_rel * (cost + 1.0e-12f)))) {
                converged = true;
            }
        }
    }
    if (!converged) {
        st = SK_E_NOCONV;
    }
    if (info != NULL) {
        info->cost = cost;
        info->cost_data = data;
        info->iterations = it;
        info->n_targets = n_tg;
    }
    return st;
}

/* The size information of a solved pose [skeltrack]: the model's bones
 * scaled by (1 + sigma) about the root. The origin of segment a then moves
 * by sigma (pos_a - pos_root); with u_local, a target's local point also
 * moves by -sigma u_local[a], which the world sees as -sigma R_a u_local[a].
 * The sum of the two is the target's Jacobian column. The pose is
 * marginalized out (Schur complement on the normal equations at the
 * result): *info = h_ss - h_ps^T H^-1 h_ps, *grad = g_s - h_ps^T H^-1 g.
 * -grad / info is the Gauss-Newton change of sigma this frame asks for.
 * Returns false when the system is not positive definite. */
bool sk_solve_scale_info(const sk_model_t *m, const sk_solve_params_t *p, const sk_target_t *tg, uint32_t n_tg,
                         const sk_pose_t *prior, const sk_pose_t *pose, const sk_vec3_t *u_local, sk_solve_work_t *w,
                         float *info, float *grad)
{
    bool ok = false;
    *info = 0.0f;
    *grad = 0.0f;
    if (check_input(m, p, tg, n_tg, prior, pose, w) == SK_OK) {
        float hps[SK_MAX_DOF];
        float hss = 0.0f;
        float gs = 0.0f;
        uint32_t n = 3U + (3U * m->n_segments);
        uint32_t k;
        uint32_t i;
        const sk_frames_t *f = &w->frames;
        (void)sk_fk(m, pose, &w->frames);
        for (k = 0U; k < n_tg; k++) {
            float e2 = sk_vec3_dist2(sk_frames_point(f, tg[k].segment, tg[k].local_m), tg[k].target_m);
            (void)huber(e2, p->huber_m, &w->rw[k]);
        }
        build_normal(m, p, tg, n_tg, prior, pose, w, n);
        (void)memset(hps, 0, sizeof hps);
        for (k = 0U; k < n_tg; k++) {
            uint32_t s = tg[k].segment;
            float wk = tg[k].weight * w->rw[k];
            sk_vec3_t pt = sk_frames_point(f, s, tg[k].local_m);
            sk_vec3_t r = sk_vec3_sub(pt, tg[k].target_m);
            sk_vec3_t js = sk_vec3_sub(f->pos_m[s], f->pos_m[0]);
            if (u_local != NULL) {
                js = sk_vec3_sub(js, sk_mat3_mulv(f->rmat[s], u_local[s]));
            }
            hss += wk * sk_vec3_norm2(js);
            gs += wk * sk_vec3_dot(js, r);
            add_vec(hps, 0U, js, wk);
            for (i = 0U; i < SK_MAX_SEGMENTS; i++) {
                add_vec(hps, 3U + (3U * s), sk_vec3_cross(sk_vec3_sub(pt, f->pos_m[s]), js), wk);
                if ((s == 0U) || (m->seg[s].parent < 0)) {
                    break;
                }
                s = (uint32_t)m->seg[s].parent;
            }
        }
        (void)memcpy(w->fac, w->jtj, sizeof(float) * n * n);
        for (i = 0U; i < n; i++) {
            w->fac[(i * n) + i] += 1.0e-6f;
        }
        if (sk_linalg_spd_solve(w->fac, n, hps, w->dx) == SK_OK) {
            float a = 0.0f;
            float b = 0.0f;
            for (i = 0U; i < n; i++) {
                a += hps[i] * w->dx[i];
                b += w->g[i] * w->dx[i];
            }
            *info = hss - a;
            *grad = gs - b;
            ok = (*info > 0.0f) && (isfinite(*grad) != 0);
            if (!ok) {
                *info = 0.0f;
                *grad = 0.0f;
            }
        }
    }
    return ok;
}

sk_status_t sk_solve_pose(const sk_model_t *m, const sk_solve_params_t *p, const sk_target_t *tg,
                          uint32_t n_tg, const sk_pose_t *prior, sk_pose_t *pose, sk_solve_work_t *w,
                          sk_solve_info_t *info)
{
    sk_status_t st = check_input(m, p, tg, n_tg, prior, pose, w);
    if (st == SK_OK) {
        st = solve_core(m, p, tg, n_tg, prior, pose, w, info);
    } else if (info != NULL) {
        info->cost = 0.0f;
        info->cost_data = 0.0f;
        info->iterations = 0U;
        info->n_targets = n_tg;
    } else {
        /* nothing to report */
    }
    return st;
}
