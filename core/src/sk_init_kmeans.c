/*
 * sk_init_kmeans.c - the quadruped k-means start (paper IV-B), from one
 * frame of unlabeled points, in any standing pose.
 *
 * The points below the centre of mass are clustered with k = 4 and k = 5
 * (sk_kmeans, mostly horizontal distances: legs are vertical columns). A
 * clustering is a leg hypothesis when four of its clusters reach down to
 * the floor; with k = 5 the fifth cluster must lie beyond one end of the
 * legs along the body axis, and is then the low (grazing) head, which also
 * gives the heading. The legs' order along the body axis tells fore from
 * hind, their side of it left from right; without a head cluster both
 * headings are tried. The height comes from the highest trunk marker (the
 * points above the centre of mass between the leg pairs). The model, scaled
 * to it, is placed on the legs and fitted by least squares to the clusters
 * (hoof tips onto the legs' lowest points, the head onto the head cluster),
 * then by an ICP loop on every point (skin-point targets, as in the
 * standing start) with the stance hooves held on the floor. The hypothesis
 * with the lowest residual wins; the start declines (SK_E_CANNOT_INIT) when
 * no hypothesis exists (too few points, fewer than four leg clusters, a
 * lying animal, a cloud without legs) or the winner's residual is above
 * init_max_rms_m. docs/algorithms.md, "K-means start", has the numbers.
 */
#include "sk_internal.h"

#include <math.h>
#include <stddef.h>

#include "skeltrack/sk_kmeans.h"
#include "sk_mathf.h"

#define KM_MIN_POINTS 10U      /* valid points of the frame */
#define KM_MIN_BELOW 6U        /* points below the centre of mass */
#define KM_MIN_TALL_M 0.25f    /* a cloud lower than this is not a standing animal */
#define KM_FLOOR_MAX_M 0.25f   /* lowest point above this: the floor is not z = 0 */
#define KM_REACH 0.30f         /* a leg cluster reaches below floor + this * cloud height */
#define KM_STANCE 0.10f        /* a fitted hoof tip below floor + this * height stands */
#define KM_FOOT_DROP 0.07f     /* hoof tip below a leg's lowest point, times the height */
#define KM_HEAD_BEYOND 0.10f   /* head cluster lies beyond the leg pair by this * leg spacing */
#define KM_LIK_USE 0.02f       /* points less likely than this on every segment are ignored */
#define KM_ICP_ITERS 3U        /* ICP iterations per hypothesis */
#define KM_ICP_POLISH 3U       /* ICP iterations of the winner after the rescale */
#define KM_RESCALE_MAX 0.15f   /* largest relative change of the height by the floor */
#define KM_ICP_MAX_ITERS 10U
#define KM_MAX_HYP 3U          /* two headings for k = 4, one for k = 5 */
#define KM_KMEANS_ITERS 30U

/* Feet: lf, rf, lh, rh. */
#define KM_LEGS 4U

typedef struct {
    sk_vec3_t com;
    float floor_z;
    float top_z;
    uint32_t n;
} km_cloud_t;

typedef struct {
    int32_t foot[KM_LEGS]; /* foot segments lf, rf, lh, rh */
    int32_t head;
    float top_ratio;       /* highest trunk skin point of the rest model / height_m */
} km_roles_t;

typedef struct {
    sk_vec3_t hoof[KM_LEGS]; /* hoof targets lf, rf, lh, rh */
    bool has_head;
    sk_vec3_t head;
    float yaw;
    float h;
} km_hyp_t;

/* Per-cluster summary of one clustering. */
typedef struct {
    sk_vec3_t centre;
    sk_vec3_t low;    /* lowest point */
    uint32_t count;
} km_cluster_t;

static bool find_roles(const sk_tracker_t *t, km_roles_t *r)
{
    const sk_model_t *m = t->model_ref;
    uint32_t s;
    uint32_t found = 0U;
    bool ok = (m->body == (uint32_t)SK_BODY_QUADRUPED);
    for (s = 0U; s < KM_LEGS; s++) {
        r->foot[s] = -1;
    }
    r->head = -1;
    r->top_ratio = 1.0f;
    for (s = 0U; (s < m->n_segments) && (s < SK_MAX_SEGMENTS); s++) {
        const sk_segment_t *sg = &m->seg[s];
        if ((sg->limb_level == 3U) && (sg->side != 0) &&
            ((sg->role == (uint8_t)SK_ROLE_FORELIMB) || (sg->role == (uint8_t)SK_ROLE_HINDLIMB))) {
            uint32_t i = 0U;
            if (sg->role != (uint8_t)SK_ROLE_FORELIMB) {
                i = 2U;
            }
            if (sg->side < 0) {
                i++;
            }
            if (r->foot[i] < 0) {
                r->foot[i] = (int32_t)s;
                found++;
            }
        }
        if ((sg->role == (uint8_t)SK_ROLE_HEAD) && (r->head < 0)) {
            r->head = (int32_t)s;
        }
    }
    return ok && (found == KM_LEGS) && (r->head >= 0);
}

/* Highest trunk skin point of the rest model relative to its height. */
static void rest_top_ratio(sk_tracker_t *t, km_roles_t *r)
{
    const sk_model_t *m = t->model_ref;
    uint32_t s;
    float top = 0.0f;
    sk_pose_rest(m, &t->iw.pose);
    (void)sk_fk(m, &t->iw.pose, &t->frames);
    for (s = 0U; (s < m->n_segments) && (s < SK_MAX_SEGMENTS); s++) {
        if (m->seg[s].role == (uint8_t)SK_ROLE_TRUNK) {
            sk_vec3_t a;
            sk_vec3_t b;
            float z;
            sk_frames_bone(m, &t->frames, s, &a, &b);
            z = ((a.z > b.z) ? a.z : b.z) + m->seg[s].radius_m;
            top = (z > top) ? z : top;
        }
    }
    if ((top > 0.0f) && (m->height_m > 0.0f)) {
        r->top_ratio = top / m->height_m;
    }
}

static void km_cloud_stats(const sk_tracker_t *t, km_cloud_t *c)
{
    uint32_t j;
    float min_z = 1.0e9f;
    c->com = sk_vec3(0.0f, 0.0f, 0.0f);
    c->top_z = -1.0e9f;
    c->n = 0U;
    for (j = 0U; j < t->n_valid; j++) {
        if (t->obs_state[j] == SK_OBS_VALID) {
            sk_vec3_t z = t->obs[j];
            min_z = (z.z < min_z) ? z.z : min_z;
            c->top_z = (z.z > c->top_z) ? z.z : c->top_z;
            c->com = sk_vec3_add(c->com, z);
            c->n++;
        }
    }
    if (c->n > 0U) {
        c->com = sk_vec3_scale(c->com, 1.0f / (float)c->n);
    }
    /* the capture floor is z = 0 (calibration convention); a cloud whose
     * lowest point is clearly off that floor brings its own */
    if (min_z < 0.0f) {
        c->floor_z = min_z;
    } else if (min_z < KM_FLOOR_MAX_M) {
        c->floor_z = 0.0f;
    } else {
        c->floor_z = min_z - 0.02f;
    }
}

/* The points below the centre of mass into iw.km_pts; returns their number. */
static uint32_t collect_below(sk_tracker_t *t, const km_cloud_t *c)
{
    uint32_t j;
    uint32_t n = 0U;
    for (j = 0U; (j < t->n_valid) && (n < SK_MAX_OBS); j++) {
        if ((t->obs_state[j] == SK_OBS_VALID) && (t->obs[j].z < c->com.z)) {
            t->iw.km_pts[n] = t->obs[j];
            n++;
        }
    }
    return n;
}

static void summarize(const sk_tracker_t *t, uint32_t n, const sk_kmeans_result_t *res, km_cluster_t *cl)
{
    uint32_t c;
    uint32_t i;
    for (c = 0U; (c < res->k) && (c < SK_KMEANS_MAX_K); c++) {
        cl[c].centre = res->centre[c];
        cl[c].count = res->count[c];
        cl[c].low = sk_vec3(0.0f, 0.0f, 1.0e9f);
    }
    for (i = 0U; i < n; i++) {
        uint32_t a = t->iw.km_assign[i];
        if ((a < res->k) && (t->iw.km_pts[i].z < cl[a].low.z)) {
            cl[a].low = t->iw.km_pts[i];
        }
    }
}

/* Order four leg clusters (indices leg[0..3]) into lf, rf, lh, rh for the
 * heading given by fwd (unit, horizontal): fore = the two furthest along
 * fwd, left = the one on the +z x fwd side of each pair. */
static void order_legs(const km_cluster_t *cl, const uint32_t *leg, sk_vec3_t fwd, uint32_t *out)
{
    float proj[KM_LEGS];
    uint32_t ord[KM_LEGS];
    uint32_t i;
    uint32_t j;
    sk_vec3_t left = sk_vec3(-fwd.y, fwd.x, 0.0f);
    for (i = 0U; i < KM_LEGS; i++) {
        proj[i] = sk_vec3_dot(cl[leg[i]].centre, fwd);
        ord[i] = i;
    }
    /* insertion sort, descending projection, ties by index */
    for (i = 1U; i < KM_LEGS; i++) {
        for (j = i; j > 0U; j--) {
            if (proj[ord[j]] > proj[ord[j - 1U]]) {
                uint32_t tmp = ord[j];
                ord[j] = ord[j - 1U];
                ord[j - 1U] = tmp;
            }
        }
    }
    for (i = 0U; i < 2U; i++) {
        size_t ia = (size_t)i + (size_t)i;
        size_t ib = ia + 1U;
        uint32_t a = leg[ord[ia]];
        uint32_t b = leg[ord[ib]];
        bool a_left = (sk_vec3_dot(cl[a].centre, left) >= sk_vec3_dot(cl[b].centre, left));
        out[ia] = a_left ? a : b;
        out[ib] = a_left ? b : a;
    }
}

/* Body axis of four leg clusters: the major axis of their horizontal centres. */
static sk_vec3_t leg_axis(const km_cluster_t *cl, const uint32_t *leg)
{
    float mx = 0.0f;
    float my = 0.0f;
    float sxx = 0.0f;
    float syy = 0.0f;
    float sxy = 0.0f;
    float ang;
    uint32_t i;
    for (i = 0U; i < KM_LEGS; i++) {
        mx += 0.25f * cl[leg[i]].centre.x;
        my += 0.25f * cl[leg[i]].centre.y;
    }
    for (i = 0U; i < KM_LEGS; i++) {
        float dx = cl[leg[i]].centre.x - mx;
        float dy = cl[leg[i]].centre.y - my;
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    ang = 0.5f * sk_atan2f(2.0f * sxy, sxx - syy);
    return sk_vec3(cosf(ang), sinf(ang), 0.0f);
}

/* Height from the highest trunk marker: points above the centre of mass whose
 * position along the body lies between the leg pairs (the head and neck lie
 * beyond the fore legs). */
static float trunk_height(const sk_tracker_t *t, const km_cloud_t *c, const km_roles_t *r, const km_hyp_t *hy,
                          sk_vec3_t fwd)
{
    float fore = 0.5f * (sk_vec3_dot(hy->hoof[0], fwd) + sk_vec3_dot(hy->hoof[1], fwd));
    float hind = 0.5f * (sk_vec3_dot(hy->hoof[2], fwd) + sk_vec3_dot(hy->hoof[3], fwd));
    float span = fore - hind;
    float top = -1.0e9f;
    float h = 0.0f;
    uint32_t j;
    for (j = 0U; j < t->n_valid; j++) {
        if ((t->obs_state[j] == SK_OBS_VALID) && (t->obs[j].z > c->com.z)) {
            float a = sk_vec3_dot(t->obs[j], fwd);
            if ((a > (hind - (0.15f * span))) && (a < (fore + (0.10f * span))) && (t->obs[j].z > top)) {
                top = t->obs[j].z;
            }
        }
    }
    if ((top > c->floor_z) && (r->top_ratio > 0.1f)) {
        h = (top - c->floor_z) / r->top_ratio;
    }
    return h;
}

/* closest skin point of segment seg to z, in the segment's frame */
static uint32_t add_target(sk_tracker_t *t, uint32_t n, uint32_t seg, sk_vec3_t local, sk_vec3_t target, float w)
{
    uint32_t k = n;
    if (k < SK_MAX_TARGETS) {
        t->tg[k].segment = seg;
        t->tg[k].local_m = local;
        t->tg[k].target_m = target;
        t->tg[k].weight = w;
        k++;
    }
    return k;
}

/* The cluster fit: hoof tips onto the hoof targets, the head bone's middle
 * onto the head cluster; the rest held by the solver's prior. */
static void cluster_fit(sk_tracker_t *t, const km_roles_t *r, const km_hyp_t *hy, sk_pose_t *pose)
{
    sk_solve_params_t sp = t->params.solve;
    uint32_t n = 0U;
    uint32_t i;
    sp.max_iter = 6U;
    sp.huber_m = 0.0f;
    for (i = 0U; i < KM_LEGS; i++) {
        uint32_t s = (uint32_t)r->foot[i];
        n = add_target(t, n, s, t->model.seg[s].end_m, hy->hoof[i], 1.0f);
    }
    if (hy->has_head) {
        uint32_t s = (uint32_t)r->head;
        n = add_target(t, n, s, sk_vec3_scale(t->model.seg[s].end_m, 0.5f), hy->head, 0.5f);
    }
    t->iw.best_pose = *pose; /* scratch: the prior is the placed rest pose */
    (void)sk_solve_pose(&t->model, &sp, t->tg, n, &t->iw.best_pose, pose, &t->sw, NULL);
}

/* ICP on every valid point (skin-point targets), stance hooves held on the
 * floor; returns the score (mean capped squared residual + empty segments). */
static float km_icp_fit(sk_tracker_t *t, const km_roles_t *r, float floor_z, sk_pose_t *pose, uint32_t iters,
                     float *rms_out)
{
    sk_solve_params_t sp = t->params.solve;
    uint32_t it;
    uint32_t j;
    sp.max_iter = 4U;
    sp.huber_m = 0.03f;
    for (it = 0U; (it < iters) && (it < KM_ICP_MAX_ITERS); it++) {
        uint32_t n_tg = 0U;
        (void)sk_fk(&t->model, pose, &t->frames);
        for (j = 0U; (j < t->n_valid) && (n_tg < SK_MAX_TARGETS); j++) {
            if (t->obs_state[j] == SK_OBS_VALID) {
                float lik;
                uint32_t s = sk_segment_best(&t->model, &t->frames, t->obs[j], &lik);
                if (lik >= KM_LIK_USE) {
                    n_tg = add_target(t, n_tg, s, sk_init_skin_local(&t->model, &t->frames, s, t->obs[j]), t->obs[j],
                                      1.0f);
                }
            }
        }
        /* a hoof tip near the floor stands on it (z only: its x, y stay) */
        for (j = 0U; (j < KM_LEGS) && (r != NULL); j++) {
            uint32_t s = (uint32_t)r->foot[j];
            sk_vec3_t tip = sk_frames_point(&t->frames, s, t->model.seg[s].end_m);
            if (tip.z < (floor_z + (KM_STANCE * t->model.height_m))) {
                tip.z = floor_z;
                n_tg = add_target(t, n_tg, s, t->model.seg[s].end_m, tip, 1.0f);
            }
        }
        if (n_tg >= KM_MIN_POINTS) {
            (void)sk_solve_pose(&t->model, &sp, t->tg, n_tg, NULL, pose, &t->sw, NULL);
        }
    }
    return sk_init_fit_score(t, pose, rms_out);
}

/* Place the scaled rest model at the hypothesis' heading on its hooves. */
static void place(sk_tracker_t *t, const km_roles_t *r, const km_cloud_t *c, const km_hyp_t *hy, sk_pose_t *pose)
{
    sk_vec3_t mean_rest = sk_vec3(0.0f, 0.0f, 0.0f);
    sk_vec3_t mean_tg = sk_vec3(0.0f, 0.0f, 0.0f);
    uint32_t i;
    sk_pose_rest(&t->model, pose);
    pose->q[0] = sk_quat_from_axis_angle(sk_vec3(0.0f, 0.0f, 1.0f), hy->yaw);
    (void)sk_fk(&t->model, pose, &t->frames);
    for (i = 0U; i < KM_LEGS; i++) {
        uint32_t s = (uint32_t)r->foot[i];
        mean_rest = sk_vec3_add(mean_rest, sk_frames_point(&t->frames, s, t->model.seg[s].end_m));
        mean_tg = sk_vec3_add(mean_tg, hy->hoof[i]);
    }
    pose->root_m.x += 0.25f * (mean_tg.x - mean_rest.x);
    pose->root_m.y += 0.25f * (mean_tg.y - mean_rest.y);
    pose->root_m.z += c->floor_z;
}

typedef struct {
    float score;
    float rms;
    uint32_t n_hyp;
    km_hyp_t hyp[KM_MAX_HYP];
} km_search_t;

/* Hypotheses from one clustering (k = 4 or 5) into s->hyp. */
static void hypotheses(sk_tracker_t *t, const km_cloud_t *c, const km_roles_t *r, uint32_t nb, uint32_t k,
                       km_search_t *s)
{
    sk_kmeans_result_t res;
    km_cluster_t cl[SK_KMEANS_MAX_K];
    uint32_t leg[KM_LEGS];
    int32_t head = -1;
    bool ok = false;
    float reach = c->floor_z + (KM_REACH * (c->top_z - c->floor_z));
    sk_status_t st = sk_kmeans(t->iw.km_pts, nb, k, sk_vec3(1.0f, 1.0f, 0.25f), KM_KMEANS_ITERS, t->iw.km_assign,
                               &res);
    if ((st == SK_OK) || (st == SK_E_NOCONV)) {
        uint32_t i;
        uint32_t n_reach = 0U;
        summarize(t, nb, &res, cl);
        for (i = 0U; i < k; i++) {
            n_reach += (cl[i].low.z < reach) ? 1U : 0U;
        }
        if ((k == 4U) && (n_reach == 4U)) {
            for (i = 0U; i < KM_LEGS; i++) {
                leg[i] = i;
            }
            ok = true;
        } else if ((k == 5U) && (n_reach >= 4U)) {
            /* the head: the cluster furthest from the others' middle whose
             * removal leaves four clusters on the floor */
            float best = -1.0f;
            uint32_t h;
            for (h = 0U; h < 5U; h++) {
                sk_vec3_t m = sk_vec3(0.0f, 0.0f, 0.0f);
                uint32_t nr = 0U;
                for (i = 0U; i < 5U; i++) {
                    if (i != h) {
                        m = sk_vec3_add(m, cl[i].centre);
                        nr += (cl[i].low.z < reach) ? 1U : 0U;
                    }
                }
                m = sk_vec3_scale(m, 0.25f);
                if (nr == 4U) {
                    float dx = cl[h].centre.x - m.x;
                    float dy = cl[h].centre.y - m.y;
                    float d = (dx * dx) + (dy * dy);
                    if (d > best) {
                        best = d;
                        head = (int32_t)h;
                    }
                }
            }
            if (head >= 0) {
                uint32_t q = 0U;
                for (i = 0U; (i < 5U) && (q < KM_LEGS); i++) {
                    if (i != (uint32_t)head) {
                        leg[q] = i;
                        q++;
                    }
                }
                ok = true;
            }
        } else {
            /* not a standing quadruped's legs */
        }
    }
    if (ok) {
        sk_vec3_t axis = leg_axis(cl, leg);
        uint32_t dir;
        for (dir = 0U; (dir < 2U) && (s->n_hyp < KM_MAX_HYP); dir++) {
            sk_vec3_t fwd = (dir == 0U) ? axis : sk_vec3_scale(axis, -1.0f);
            uint32_t o[KM_LEGS];
            bool use = true;
            km_hyp_t *hy = &s->hyp[s->n_hyp];
            uint32_t i;
            order_legs(cl, leg, fwd, o);
            hy->has_head = false;
            if (head >= 0) {
                float fore = 0.5f * (sk_vec3_dot(cl[o[0]].centre, fwd) + sk_vec3_dot(cl[o[1]].centre, fwd));
                float hind = 0.5f * (sk_vec3_dot(cl[o[2]].centre, fwd) + sk_vec3_dot(cl[o[3]].centre, fwd));
                float hp = sk_vec3_dot(cl[head].centre, fwd);
                use = (hp > (fore + (KM_HEAD_BEYOND * (fore - hind))));
                hy->has_head = true;
                hy->head = cl[head].centre;
            }
            for (i = 0U; i < KM_LEGS; i++) {
                hy->hoof[i] = cl[o[i]].low;
            }
            hy->yaw = sk_atan2f(fwd.y, fwd.x);
            hy->h = use ? trunk_height(t, c, r, hy, fwd) : 0.0f;
            if (use && (hy->h > 0.05f) && (hy->h < 5.0f)) {
                for (i = 0U; i < KM_LEGS; i++) {
                    /* the lowest marker of a leg sits somewhere on its foot */
                    float z = hy->hoof[i].z - (KM_FOOT_DROP * hy->h);
                    hy->hoof[i].z = (z > c->floor_z) ? z : c->floor_z;
                }
                s->n_hyp++;
            }
        }
    }
}

/* Legs of the fitted model reach as far down as the cloud's legs, but the
 * floor is where at least two hooves stand: scale the model so that the
 * second-lowest hoof tip reaches the floor (by at most KM_RESCALE_MAX). */
static void rescale_to_floor(sk_tracker_t *t, const km_roles_t *r, const km_cloud_t *c, const sk_pose_t *pose,
                             float *h)
{
    float z[KM_LEGS];
    float lo1 = 1.0e9f;
    float lo2 = 1.0e9f;
    uint32_t i;
    float above = pose->root_m.z - c->floor_z;
    (void)sk_fk(&t->model, pose, &t->frames);
    for (i = 0U; i < KM_LEGS; i++) {
        uint32_t s = (uint32_t)r->foot[i];
        z[i] = sk_frames_point(&t->frames, s, t->model.seg[s].end_m).z;
        if (z[i] < lo1) {
            lo2 = lo1;
            lo1 = z[i];
        } else if (z[i] < lo2) {
            lo2 = z[i];
        } else {
            /* higher */
        }
    }
    if ((above > 0.05f) && ((pose->root_m.z - lo2) > (0.5f * above))) {
        float ratio = above / (pose->root_m.z - lo2);
        float hn;
        ratio = (ratio < (1.0f + KM_RESCALE_MAX)) ? ratio : (1.0f + KM_RESCALE_MAX);
        ratio = (ratio > (1.0f - KM_RESCALE_MAX)) ? ratio : (1.0f - KM_RESCALE_MAX);
        hn = *h * ratio;
        if (sk_model_scale(t->model_ref, hn, &t->model) == SK_OK) {
            *h = hn;
        }
    }
}

sk_status_t sk_init_kmeans(sk_tracker_t *t, sk_pose_t *pose)
{
    km_cloud_t c;
    km_roles_t r;
    km_search_t s;
    sk_status_t st = SK_OK;
    uint32_t nb = 0U;
    c.floor_z = 0.0f;
    c.top_z = 0.0f;
    c.com = sk_vec3(0.0f, 0.0f, 0.0f);
    c.n = 0U;
    s.score = 1.0e30f;
    s.rms = 1.0f;
    s.n_hyp = 0U;
    t->iw.best_rms_m = 1.0f;
    if (!find_roles(t, &r)) {
        st = SK_E_CANNOT_INIT;
    } else {
        rest_top_ratio(t, &r);
        km_cloud_stats(t, &c);
        if ((c.n < KM_MIN_POINTS) || !((c.top_z - c.floor_z) > KM_MIN_TALL_M)) {
            st = SK_E_CANNOT_INIT;
        }
    }
    if (st == SK_OK) {
        nb = collect_below(t, &c);
        if (nb < KM_MIN_BELOW) {
            st = SK_E_CANNOT_INIT;
        }
    }
    if (st == SK_OK) {
        uint32_t best = KM_MAX_HYP;
        uint32_t i;
        hypotheses(t, &c, &r, nb, 4U, &s);
        hypotheses(t, &c, &r, nb, 5U, &s);
        /* every hypothesis fitted to its clusters and scored on all points */
        for (i = 0U; (i < s.n_hyp) && (i < KM_MAX_HYP); i++) {
            float rms = 1.0f;
            if (sk_model_scale(t->model_ref, s.hyp[i].h, &t->model) == SK_OK) {
                float score;
                place(t, &r, &c, &s.hyp[i], &t->iw.pose);
                cluster_fit(t, &r, &s.hyp[i], &t->iw.pose);
                score = km_icp_fit(t, NULL, c.floor_z, &t->iw.pose, 0U, &rms);
                if (score < s.score) {
                    s.score = score;
                    best = i;
                    t->iw.best_model = t->model;
                    *pose = t->iw.pose;
                }
            }
        }
        /* the winner: ICP on every point, the scale set by the floor, ICP again */
        if (best < KM_MAX_HYP) {
            float rms = 1.0f;
            float h = s.hyp[best].h;
            t->model = t->iw.best_model;
            t->iw.pose = *pose;
            (void)km_icp_fit(t, NULL, c.floor_z, &t->iw.pose, KM_ICP_ITERS, &rms);
            rescale_to_floor(t, &r, &c, &t->iw.pose, &h);
            (void)km_icp_fit(t, &r, c.floor_z, &t->iw.pose, KM_ICP_POLISH, &rms);
            s.rms = rms;
            *pose = t->iw.pose;
        }
        t->iw.best_rms_m = s.rms;
        if ((best >= KM_MAX_HYP) || !(s.rms <= t->params.init_max_rms_m)) {
            st = SK_E_CANNOT_INIT;
        }
    }
    return st;
}
