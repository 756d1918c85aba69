/*
 * sk_init_kmeans.c - the quadruped k-means start (paper IV-B), from one
 * frame of unlabeled points, in any standing pose.
 *
 * The points below the centre of mass (floor reflections left out) are the
 * legs, and a low head. They are clustered by k-means in the body frame of
 * the cloud (its horizontal principal axis; distances across the body count
 * more than along it): k = 4 seeded with the four quadrants of the legs'
 * rectangle (a 1-D 2-means along the axis, then one across each half), and
 * k = 5 with a fifth seed at the point the four explain worst (the low head
 * of a grazing animal, or clutter). A clustering is a leg hypothesis when
 * its leg clusters reach down to the floor (one of four may be hidden below
 * the knee). The leg pairs give the body axis; their order along it tells
 * fore from hind, their side of it left from right; both headings are
 * hypotheses. The height comes from the highest trunk marker (paper).
 *
 * Each hypothesis places the scaled model on its legs, poses the neck and
 * head by a small search over the points in front, and each leg by a leg
 * search (the pitch of its three segments, on a grid within the joint
 * limits, that best explains the leg's points, with the hoof kept off the
 * floor's underside and a weak pull to the rest shape); then least squares
 * (ICP on skin points with the tracker's solver: a leg cluster's points
 * only on their own leg or the body, hooves near the floor held on it, the
 * height rescaled once so the standing hooves reach the floor, the head and
 * legs searched again once the trunk has settled). The lowest score (mean
 * capped squared skin distance, empty segments, an empty head) wins. Its
 * legs whose lowest point is off the floor are fitted again from a swing
 * start (hoof lifted, foot flexed) and keep it where it explains their
 * points clearly better. The start declines (SK_E_CANNOT_INIT) when no
 * hypothesis exists (too few points, fewer than three leg clusters reaching
 * the floor, a lying animal, a cloud without legs) or the winner's RMS is
 * above init_max_rms_m. docs/algorithms.md, "K-means start", has the
 * numbers.
 *
 * Work areas: t->iw (km_pts, km_assign, pose, best_pose; gate and pred as
 * per-point scratch of the leg search), t->tg and t->sw for the solver,
 * t->frames; nothing else of the tracker is touched.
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
#define KM_FLOOR_GHOST_M 0.012f /* points this close to the floor are reflections */
#define KM_REACH 0.42f         /* a leg cluster reaches below floor + this * cloud height */
#define KM_MIN_REACH 3U        /* leg clusters that must reach it (one leg may be hidden below the knee) */
#define KM_STANCE 0.06f        /* a fitted hoof tip below floor + this * height stands, */
#define KM_LOW_STANCE 0.12f    /* when its leg's lowest point is below floor + this * height */
#define KM_RESCALE_BAND 0.12f  /* hoof tips within this * height of the floor set the scale */
#define KM_RESCALE_MAX 0.12f   /* largest relative change of the height by the floor */
#define KM_CAP_M 0.10f         /* residual cap of the score */
#define KM_GATE_M 0.08f        /* ICP: a point further than this from the skin is no target */
#define KM_W_LAT 4.0f          /* k-means weight across the body (along it: 1) */
#define KM_W_Z 0.02f           /* k-means weight of height */
#define KM_KMEANS_ITERS 30U
#define KM_ICP_ROUNDS 3U
#define KM_ICP_MAX_ROUNDS 8U
#define KM_ICP_RESCALE 1U      /* km_icp flags: rescale to the floor after the first round, */
#define KM_ICP_SEARCH 2U       /* ... search the head and the legs again after it */
#define KM_LM_ITERS 2U
#define KM_PRIOR_GAIN 10.0f     /* the pull to the placed pose, times the tracker's */
#define KM_EMPTY_W 0.0004f     /* score per empty segment (m^2, over |S|) */
#define KM_BELLY_NZ (-0.6f)    /* a trunk point whose normal points further down is under the belly */
#define KM_BELLY_M 0.03f       /* ... and counts this much further off that segment */
#define KM_HEAD_NEAR_M 0.03f   /* a point this close to the posed head or neck is not a leg's lowest */
#define KM_SWING_LOW 0.06f     /* a leg whose lowest point is this * height up may swing */
#define KM_SWING_PREF 0.8f     /* ... and is taken as swinging when that explains it this much better */
#define KM_SWING_MIN_M2 0.0003f /* ... and by at least this much (m^2) */
#define KM_FLEX_SHARE 0.7f     /* swing flexion of a foot: this share of its larger pitch limit */
#define KM_SWING_C 0.05f       /* leg search: shape cost of a swing (rad^2 equivalent) */
#define KM_FLOOR_W 1.0f        /* leg search: cost of a hoof under the floor, per m^2 */
#define KM_LIFT_W 0.1f         /* leg search: cost of a hoof above the floor, per m^2 */
#define KM_SHAPE_W 0.01f       /* leg search: cost of a segment's pitch, m^2 per rad^2 */
#define KM_LIFT_SWING_W 0.02f  /* the same for the swing start */
#define KM_SHAPE_SWING_W 0.001f
#define KM_LEG_NEAR_M 0.06f    /* an unclustered point this close to a leg belongs to it */
#define KM_ROLE_W 0.0001f      /* score for an empty head segment (m^2) */

/* Feet: lf, rf, lh, rh. */
#define KM_LEGS 4U
#define KM_CHAIN 4U            /* segments of a leg at most */
#define KM_LEG_PTS 24U         /* points a leg search looks at */
#define KM_LEG_SWEEPS 3U       /* coordinate refinement sweeps of a leg search */
#define KM_LEG_STEP 0.12f      /* ... and the first one's step (rad) */
#define KM_SWING_ROUNDS 2U     /* ICP rounds from the swing start */
#define KM_SWING_POLISH 2U     /* ICP rounds of the legs combined from the swing start */
#define KM_GIVE_UP 1.5f        /* a hypothesis this many times worse than the best after one round stops */
#define KM_NONE 0xFFU
/* two clusterings (k = 4, 5) times two headings */
#define KM_MAX_HYP 4U

typedef struct {
    sk_vec3_t com;
    sk_vec3_t centre; /* horizontal centroid, z = 0 */
    sk_vec3_t axis;   /* horizontal principal axis, unit */
    sk_vec3_t side;   /* z x axis */
    float floor_z;
    float top_z;
    uint32_t n;
} km_cloud_t;

typedef struct {
    int32_t foot[KM_LEGS];   /* foot segments lf, rf, lh, rh */
    int32_t anchor[KM_LEGS]; /* upper-most limb segment of each leg */
    int32_t chain[KM_LEGS][KM_CHAIN]; /* each leg's segments from the anchor down to the foot */
    uint32_t chain_n[KM_LEGS];
    int32_t head;
    int32_t neck;            /* the head's parent when it is a neck segment, else -1 */
    uint8_t leg_of[SK_MAX_SEGMENTS]; /* leg of each segment, KM_NONE for the body */
    float top_ratio;         /* highest trunk skin point of the rest model / height_m */
} km_roles_t;

typedef struct {
    uint32_t k;                      /* clustering the hypothesis comes from */
    sk_vec3_t fwd;                   /* heading, horizontal unit vector */
    uint8_t cl_leg[SK_KMEANS_MAX_K]; /* leg of each cluster, KM_NONE when not a leg */
    sk_vec3_t low[KM_LEGS];          /* lowest point of each leg cluster */
    float h;
    float score;
    uint32_t nb;                     /* points below the centre of mass */
} km_hyp_t;

/* Per-cluster summary of one clustering. */
typedef struct {
    sk_vec3_t centre; /* body coordinates (along, across, z) */
    sk_vec3_t low;    /* lowest point, world */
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
        r->anchor[s] = -1;
    }
    for (s = 0U; s < SK_MAX_SEGMENTS; s++) {
        r->leg_of[s] = KM_NONE;
    }
    r->head = -1;
    r->neck = -1;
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
    /* each leg: the foot and its limb ancestors */
    for (s = 0U; (s < KM_LEGS) && (found == KM_LEGS); s++) {
        int32_t a = r->foot[s];
        int32_t up[KM_CHAIN];
        uint32_t d;
        uint32_t n = 0U;
        for (d = 0U; (d < SK_MAX_SEGMENTS) && (a > 0) && ((uint32_t)a < m->n_segments); d++) {
            if ((m->seg[a].limb_level == 0U) || (n >= KM_CHAIN)) {
                break;
            }
            r->leg_of[a] = (uint8_t)s;
            r->anchor[s] = a;
            up[n] = a;
            n++;
            a = m->seg[a].parent;
        }
        r->chain_n[s] = n;
        for (d = 0U; d < n; d++) {
            r->chain[s][d] = up[(n - 1U) - d];
        }
    }
    if ((r->head > 0) && (m->seg[r->head].parent >= 0)) {
        int32_t p = m->seg[r->head].parent;
        if (m->seg[p].role == (uint8_t)SK_ROLE_NECK) {
            r->neck = p;
        }
    }
    return ok && (found == KM_LEGS) && (r->head >= 0) && (r->anchor[0] > 0) && (r->anchor[1] > 0) &&
           (r->anchor[2] > 0) && (r->anchor[3] > 0);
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

static bool is_reflection(const km_cloud_t *c, sk_vec3_t z)
{
    return z.z < (c->floor_z + KM_FLOOR_GHOST_M);
}

/* Centre of mass, top, floor, and the horizontal principal axis. */
static void km_cloud_stats(const sk_tracker_t *t, km_cloud_t *c)
{
    uint32_t j;
    uint32_t nh = 0U;
    float min_z = 1.0e9f;
    float sxx = 0.0f;
    float syy = 0.0f;
    float sxy = 0.0f;
    float ang;
    c->com = sk_vec3(0.0f, 0.0f, 0.0f);
    c->centre = sk_vec3(0.0f, 0.0f, 0.0f);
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
    for (j = 0U; j < t->n_valid; j++) {
        if ((t->obs_state[j] == SK_OBS_VALID) && !is_reflection(c, t->obs[j])) {
            c->centre.x += t->obs[j].x;
            c->centre.y += t->obs[j].y;
            nh++;
        }
    }
    if (nh > 0U) {
        c->centre = sk_vec3_scale(c->centre, 1.0f / (float)nh);
    }
    for (j = 0U; j < t->n_valid; j++) {
        if ((t->obs_state[j] == SK_OBS_VALID) && !is_reflection(c, t->obs[j])) {
            float dx = t->obs[j].x - c->centre.x;
            float dy = t->obs[j].y - c->centre.y;
            sxx += dx * dx;
            syy += dy * dy;
            sxy += dx * dy;
        }
    }
    ang = 0.5f * sk_atan2f(2.0f * sxy, sxx - syy);
    c->axis = sk_vec3(cosf(ang), sinf(ang), 0.0f);
    c->side = sk_vec3(-c->axis.y, c->axis.x, 0.0f);
}

static bool is_below(const km_cloud_t *c, sk_vec3_t z)
{
    return (z.z < c->com.z) && !is_reflection(c, z);
}

/* The points below the centre of mass into iw.km_pts in body coordinates
 * (along the axis, across it, z); returns their number. */
static uint32_t collect_below(sk_tracker_t *t, const km_cloud_t *c)
{
    uint32_t j;
    uint32_t n = 0U;
    for (j = 0U; (j < t->n_valid) && (n < SK_MAX_OBS); j++) {
        if ((t->obs_state[j] == SK_OBS_VALID) && is_below(c, t->obs[j])) {
            sk_vec3_t d = sk_vec3_sub(t->obs[j], c->centre);
            t->iw.km_pts[n] = sk_vec3(sk_vec3_dot(d, c->axis), sk_vec3_dot(d, c->side), t->obs[j].z);
            n++;
        }
    }
    return n;
}

/* Exact 1-D 2-means of the points of group g (component x or y): those at
 * or below the returned threshold and those above. Returns false when the
 * group has fewer than two distinct values. */
static bool split_1d(const sk_vec3_t *p, uint32_t n, const uint8_t *grp, uint8_t g, bool across, float *thr)
{
    float best = 1.0e30f;
    bool ok = false;
    uint32_t i;
    for (i = 0U; i < n; i++) {
        if (grp[i] == g) {
            float ti = across ? p[i].y : p[i].x;
            float s1 = 0.0f;
            float s2 = 0.0f;
            float q = 0.0f;
            float n1 = 0.0f;
            float n2 = 0.0f;
            uint32_t j;
            for (j = 0U; j < n; j++) {
                if (grp[j] == g) {
                    float v = across ? p[j].y : p[j].x;
                    q += v * v;
                    if (v <= ti) {
                        s1 += v;
                        n1 += 1.0f;
                    } else {
                        s2 += v;
                        n2 += 1.0f;
                    }
                }
            }
            if ((n1 > 0.0f) && (n2 > 0.0f)) {
                float sse = q - ((s1 * s1) / n1) - ((s2 * s2) / n2);
                if (sse < best) {
                    best = sse;
                    *thr = ti;
                    ok = true;
                }
            }
        }
    }
    return ok;
}

static void group_means(const sk_vec3_t *p, uint32_t n, const uint8_t *grp, uint32_t k, sk_vec3_t *mean)
{
    float cnt[SK_KMEANS_MAX_K];
    uint32_t i;
    for (i = 0U; (i < k) && (i < SK_KMEANS_MAX_K); i++) {
        mean[i] = sk_vec3(0.0f, 0.0f, 0.0f);
        cnt[i] = 0.0f;
    }
    for (i = 0U; i < n; i++) {
        uint32_t g = grp[i];
        if (g < k) {
            mean[g] = sk_vec3_add(mean[g], p[i]);
            cnt[g] += 1.0f;
        }
    }
    for (i = 0U; (i < k) && (i < SK_KMEANS_MAX_K); i++) {
        if (cnt[i] > 0.0f) {
            mean[i] = sk_vec3_scale(mean[i], 1.0f / cnt[i]);
        }
    }
}

static float km_wdist2(sk_vec3_t a, sk_vec3_t b)
{
    float dx = a.x - b.x;
    float dy = a.y - b.y;
    float dz = a.z - b.z;
    return ((dx * dx) + (KM_W_LAT * dy * dy)) + (KM_W_Z * dz * dz);
}

/* Clustering k (4 or 5) of the nb points in iw.km_pts into iw.km_assign.
 * k = 4: seeds at the means of the four quadrants (a 2-means along the
 * axis, then one across each half); k = 5: the k = 4 clusters plus the
 * point furthest from its cluster. Deterministic, so a hypothesis can
 * re-run its clustering. */
static bool km_cluster(sk_tracker_t *t, uint32_t nb, uint32_t k, sk_kmeans_result_t *res)
{
    uint8_t *grp = t->iw.km_assign;
    const sk_vec3_t *p = t->iw.km_pts;
    float thr = 0.0f;
    uint32_t i;
    bool ok = (nb >= KM_MIN_BELOW) && ((k == 4U) || (k == 5U));
    if (ok) {
        for (i = 0U; i < nb; i++) {
            grp[i] = 0U;
        }
        ok = split_1d(p, nb, grp, 0U, false, &thr);
    }
    if (ok) {
        for (i = 0U; i < nb; i++) {
            grp[i] = (p[i].x <= thr) ? (uint8_t)0U : (uint8_t)1U;
        }
        ok = split_1d(p, nb, grp, 0U, true, &thr);
        if (ok) {
            for (i = 0U; i < nb; i++) {
                if ((grp[i] == 0U) && (p[i].y > thr)) {
                    grp[i] = 2U;
                }
            }
            ok = split_1d(p, nb, grp, 1U, true, &thr);
        }
        if (ok) {
            for (i = 0U; i < nb; i++) {
                if ((grp[i] == 1U) && (p[i].y > thr)) {
                    grp[i] = 3U;
                }
            }
        }
    }
    if (ok) {
        sk_vec3_t seeds[SK_KMEANS_MAX_K];
        sk_status_t st;
        group_means(p, nb, grp, 4U, seeds);
        st = sk_kmeans_seeded(p, nb, 4U, sk_vec3(1.0f, KM_W_LAT, KM_W_Z), KM_KMEANS_ITERS, seeds, grp, res);
        ok = (st == SK_OK) || (st == SK_E_NOCONV);
        if (ok && (k == 5U)) {
            float worst = -1.0f;
            uint32_t wi = 0U;
            for (i = 0U; i < nb; i++) {
                float d = km_wdist2(p[i], res->centre[grp[i]]);
                if (d > worst) {
                    worst = d;
                    wi = i;
                }
            }
            for (i = 0U; i < 4U; i++) {
                seeds[i] = res->centre[i];
            }
            seeds[4] = p[wi];
            ok = (nb > 5U);
            if (ok) {
                st = sk_kmeans_seeded(p, nb, 5U, sk_vec3(1.0f, KM_W_LAT, KM_W_Z), KM_KMEANS_ITERS, seeds, grp, res);
                ok = (st == SK_OK) || (st == SK_E_NOCONV);
            }
        }
    }
    return ok;
}

static void summarize(const sk_tracker_t *t, const km_cloud_t *c, uint32_t nb, const sk_kmeans_result_t *res,
                      km_cluster_t *cl)
{
    uint32_t q;
    uint32_t j;
    uint32_t i = 0U;
    for (q = 0U; (q < res->k) && (q < SK_KMEANS_MAX_K); q++) {
        cl[q].centre = res->centre[q];
        cl[q].count = res->count[q];
        cl[q].low = sk_vec3(0.0f, 0.0f, 1.0e9f);
    }
    for (j = 0U; (j < t->n_valid) && (i < nb); j++) {
        if ((t->obs_state[j] == SK_OBS_VALID) && is_below(c, t->obs[j])) {
            uint32_t a = t->iw.km_assign[i];
            if ((a < res->k) && (t->obs[j].z < cl[a].low.z)) {
                cl[a].low = t->obs[j];
            }
            i++;
        }
    }
}

/* Height from the highest trunk marker: points above the centre of mass whose
 * position along the heading lies between the leg pairs (the head and neck
 * lie beyond the fore legs); fore and hind are the pairs' positions along it. */
static float trunk_height(const sk_tracker_t *t, const km_cloud_t *c, const km_roles_t *r, sk_vec3_t fwd, float fore,
                          float hind)
{
    float span = fore - hind;
    float lo = hind - (0.15f * span);
    float hi = fore + (0.10f * span);
    float top = -1.0e9f;
    float h = 0.0f;
    uint32_t j;
    for (j = 0U; j < t->n_valid; j++) {
        if ((t->obs_state[j] == SK_OBS_VALID) && (t->obs[j].z > c->com.z)) {
            float a = sk_vec3_dot(t->obs[j], fwd);
            if ((a > lo) && (a < hi) && (t->obs[j].z > top)) {
                top = t->obs[j].z;
            }
        }
    }
    if ((top > c->floor_z) && (r->top_ratio > 0.1f) && (span > 0.0f)) {
        h = (top - c->floor_z) / r->top_ratio;
    }
    return h;
}

/* World position (horizontal) of a cluster centre given in body coordinates. */
static sk_vec3_t world_xy(const km_cloud_t *c, sk_vec3_t b)
{
    sk_vec3_t w = sk_vec3_add(c->centre, sk_vec3_add(sk_vec3_scale(c->axis, b.x), sk_vec3_scale(c->side, b.y)));
    w.z = 0.0f;
    return w;
}

/* The rule for k = 5 (paper: five clusters when the head is below the
 * trunk): its fifth cluster is a low head for heading fwd when it holds at
 * least two points, lies between the legs across the body (within the
 * pairs' spacing of their middle line) and along it at or beyond the middle
 * of the fore pair less half the pairs' distance (a grazing head hangs
 * among or in front of the fore legs). o: the four leg clusters sorted
 * along the axis; dir 0: fwd is +axis. */
static bool low_head(const km_cloud_t *c, const km_cluster_t *cl, const uint32_t *o, uint32_t x, sk_vec3_t fwd,
                     uint32_t dir)
{
    bool ok = (x < SK_KMEANS_MAX_K) && (cl[x].count >= 2U);
    if (ok) {
        sk_vec3_t left = sk_vec3(-fwd.y, fwd.x, 0.0f);
        sk_vec3_t hx = world_xy(c, cl[x].centre);
        sk_vec3_t f0 = world_xy(c, cl[(dir == 0U) ? o[2] : o[0]].centre);
        sk_vec3_t f1 = world_xy(c, cl[(dir == 0U) ? o[3] : o[1]].centre);
        sk_vec3_t b0 = world_xy(c, cl[(dir == 0U) ? o[0] : o[2]].centre);
        sk_vec3_t b1 = world_xy(c, cl[(dir == 0U) ? o[1] : o[3]].centre);
        float fore = 0.5f * (sk_vec3_dot(f0, fwd) + sk_vec3_dot(f1, fwd));
        float hind = 0.5f * (sk_vec3_dot(b0, fwd) + sk_vec3_dot(b1, fwd));
        float mid_l = 0.5f * (sk_vec3_dot(f0, left) + sk_vec3_dot(f1, left));
        float spacing = fabsf(sk_vec3_dot(f0, left) - sk_vec3_dot(f1, left));
        ok = (sk_vec3_dot(hx, fwd) > (fore - (0.5f * (fore - hind)))) &&
             (fabsf(sk_vec3_dot(hx, left) - mid_l) < (spacing + 0.02f));
    }
    return ok;
}

/* A k = 5 hypothesis whose fifth cluster is a single point and whose legs
 * have the same lowest points as an earlier one of the same heading adds
 * nothing worth a fit. */
static bool duplicate(const km_hyp_t *hyp, uint32_t n, const km_hyp_t *hy, uint32_t n_other)
{
    bool dup = false;
    uint32_t i;
    for (i = 0U; (i < n) && (i < KM_MAX_HYP) && !dup && (n_other <= 1U); i++) {
        if ((hyp[i].k != hy->k) && (sk_vec3_dot(hyp[i].fwd, hy->fwd) > 0.9f)) {
            uint32_t j;
            dup = true;
            for (j = 0U; j < KM_LEGS; j++) {
                dup = dup && (sk_vec3_dist2(hyp[i].low[j], hy->low[j]) < 1.0e-12f);
            }
        }
    }
    return dup;
}

/* Hypotheses (both headings) from clustering k into hyp[*n_hyp ...]. */
static void hypotheses(sk_tracker_t *t, const km_cloud_t *c, const km_roles_t *r, uint32_t nb, uint32_t k,
                       km_hyp_t *hyp, uint32_t *n_hyp)
{
    sk_kmeans_result_t res;
    km_cluster_t cl[SK_KMEANS_MAX_K];
    uint32_t leg[KM_LEGS];
    uint32_t n_other = 0U;
    uint32_t head_cl = SK_KMEANS_MAX_K;
    bool ok = km_cluster(t, nb, k, &res);
    float reach = c->floor_z + (KM_REACH * (c->top_z - c->floor_z));
    uint32_t q0;
    for (q0 = 0U; q0 < SK_KMEANS_MAX_K; q0++) {
        cl[q0].centre = sk_vec3(0.0f, 0.0f, 0.0f);
        cl[q0].low = sk_vec3(0.0f, 0.0f, 1.0e9f);
        cl[q0].count = 0U;
    }
    if (ok) {
        uint32_t i;
        summarize(t, c, nb, &res, cl);
        if (k == 4U) {
            uint32_t n_reach = 0U;
            for (i = 0U; i < KM_LEGS; i++) {
                leg[i] = i;
                n_reach += (cl[i].low.z < reach) ? 1U : 0U;
            }
            ok = (n_reach >= KM_MIN_REACH);
        } else {
            /* the cluster that is not a leg: the one whose removal leaves
             * the best rectangle of four clusters reaching the floor */
            float best = -1.0e9f;
            uint32_t x;
            ok = false;
            for (x = 0U; x < 5U; x++) {
                uint32_t o[KM_LEGS];
                uint32_t q = 0U;
                uint32_t n_reach = 0U;
                for (i = 0U; i < 5U; i++) {
                    if (i != x) {
                        o[q] = i;
                        q++;
                        n_reach += (cl[i].low.z < reach) ? 1U : 0U;
                    }
                }
                if (n_reach == KM_LEGS) {
                    /* sort the four by position along the axis */
                    uint32_t a;
                    uint32_t b;
                    float qual;
                    for (a = 1U; a < KM_LEGS; a++) {
                        for (b = a; b > 0U; b--) {
                            if (cl[o[b]].centre.x < cl[o[b - 1U]].centre.x) {
                                uint32_t tmp = o[b];
                                o[b] = o[b - 1U];
                                o[b - 1U] = tmp;
                            }
                        }
                    }
                    qual = (0.5f * ((cl[o[2]].centre.x + cl[o[3]].centre.x) - (cl[o[0]].centre.x + cl[o[1]].centre.x))) -
                           fabsf(cl[o[1]].centre.x - cl[o[0]].centre.x) -
                           fabsf(cl[o[3]].centre.x - cl[o[2]].centre.x) +
                           fabsf(cl[o[1]].centre.y - cl[o[0]].centre.y) + fabsf(cl[o[3]].centre.y - cl[o[2]].centre.y);
                    if (qual > best) {
                        best = qual;
                        n_other = cl[x].count;
                        head_cl = x;
                        for (i = 0U; i < KM_LEGS; i++) {
                            leg[i] = o[i];
                        }
                        ok = true;
                    }
                }
            }
        }
    }
    if (ok) {
        uint32_t dir;
        uint32_t o[KM_LEGS];
        uint32_t a;
        uint32_t b;
        sk_vec3_t mid_fore;
        sk_vec3_t mid_hind;
        sk_vec3_t ax;
        float h;
        /* sort the legs by position along the axis: o[0], o[1] rear-most */
        for (a = 0U; a < KM_LEGS; a++) {
            o[a] = leg[a];
        }
        for (a = 1U; a < KM_LEGS; a++) {
            for (b = a; b > 0U; b--) {
                if (cl[o[b]].centre.x < cl[o[b - 1U]].centre.x) {
                    uint32_t tmp = o[b];
                    o[b] = o[b - 1U];
                    o[b - 1U] = tmp;
                }
            }
        }
        mid_hind = sk_vec3_scale(sk_vec3_add(world_xy(c, cl[o[0]].centre), world_xy(c, cl[o[1]].centre)), 0.5f);
        mid_fore = sk_vec3_scale(sk_vec3_add(world_xy(c, cl[o[2]].centre), world_xy(c, cl[o[3]].centre)), 0.5f);
        /* the body axis from the leg pairs (the cloud's axis can be turned
         * by the head or a long stride) */
        if (sk_vec3_normalize(sk_vec3_sub(mid_fore, mid_hind), &ax) != SK_OK) {
            ax = c->axis;
        }
        for (dir = 0U; (dir < 2U) && (*n_hyp < KM_MAX_HYP); dir++) {
            km_hyp_t *hy = &hyp[*n_hyp];
            sk_vec3_t fwd = (dir == 0U) ? ax : sk_vec3_scale(ax, -1.0f);
            sk_vec3_t left = sk_vec3(-fwd.y, fwd.x, 0.0f);
            bool head_ok = true;
            if (k == 5U) {
                head_ok = low_head(c, cl, o, head_cl, fwd, dir);
            }
            /* fore pair, then hind pair; in each the left one first */
            uint32_t fp0 = (dir == 0U) ? o[2] : o[0];
            uint32_t fp1 = (dir == 0U) ? o[3] : o[1];
            uint32_t hp0 = (dir == 0U) ? o[0] : o[2];
            uint32_t hp1 = (dir == 0U) ? o[1] : o[3];
            bool f0_left = (sk_vec3_dot(world_xy(c, cl[fp0].centre), left) >= sk_vec3_dot(world_xy(c, cl[fp1].centre), left));
            bool h0_left = (sk_vec3_dot(world_xy(c, cl[hp0].centre), left) >= sk_vec3_dot(world_xy(c, cl[hp1].centre), left));
            uint32_t lf = f0_left ? fp0 : fp1;
            uint32_t rf = f0_left ? fp1 : fp0;
            uint32_t lh = h0_left ? hp0 : hp1;
            uint32_t rh = h0_left ? hp1 : hp0;
            sk_vec3_t mf = (dir == 0U) ? mid_fore : mid_hind;
            sk_vec3_t mh = (dir == 0U) ? mid_hind : mid_fore;
            if (t->params.height_m > 0.0f) {
                h = t->params.height_m; /* the caller knows the animal's height */
            } else {
                h = trunk_height(t, c, r, fwd, sk_vec3_dot(mf, fwd), sk_vec3_dot(mh, fwd));
            }
            hy->k = k;
            hy->nb = nb;
            hy->fwd = fwd;
            for (a = 0U; a < SK_KMEANS_MAX_K; a++) {
                hy->cl_leg[a] = KM_NONE;
            }
            hy->cl_leg[lf] = 0U;
            hy->cl_leg[rf] = 1U;
            hy->cl_leg[lh] = 2U;
            hy->cl_leg[rh] = 3U;
            hy->low[0] = cl[lf].low;
            hy->low[1] = cl[rf].low;
            hy->low[2] = cl[lh].low;
            hy->low[3] = cl[rh].low;
            hy->h = h;
            hy->score = 1.0e30f;
            if (head_ok && (h > 0.05f) && (h < 5.0f) && !duplicate(hyp, *n_hyp, hy, n_other)) {
                (*n_hyp)++;
            }
        }
    }
}

/* ---- residuals ---------------------------------------------------------- */

/* A bone prepared for many distance queries. */
typedef struct {
    sk_vec3_t a;
    sk_vec3_t ab;
    float inv_len2;
    float r;
} km_seg_t;

static km_seg_t seg_make(sk_vec3_t a, sk_vec3_t b, float r)
{
    km_seg_t g;
    float len2;
    g.a = a;
    g.ab = sk_vec3_sub(b, a);
    len2 = ((g.ab.x * g.ab.x) + (g.ab.y * g.ab.y)) + (g.ab.z * g.ab.z);
    g.inv_len2 = 0.0f;
    if (len2 > (SK_EPS * SK_EPS)) {
        g.inv_len2 = 1.0f / len2;
    }
    g.r = r;
    return g;
}

/* p minus its nearest point on the bone (the projection clamped to it) */
static sk_vec3_t bone_off(const km_seg_t *g, sk_vec3_t p)
{
    float px = p.x - g->a.x;
    float py = p.y - g->a.y;
    float pz = p.z - g->a.z;
    float tt = (((px * g->ab.x) + (py * g->ab.y)) + (pz * g->ab.z)) * g->inv_len2;
    tt = (tt > 0.0f) ? tt : 0.0f;
    tt = (tt < 1.0f) ? tt : 1.0f;
    return sk_vec3(px - (tt * g->ab.x), py - (tt * g->ab.y), pz - (tt * g->ab.z));
}

/* |distance of p from the bone - radius| */
static float seg_err(const km_seg_t *g, sk_vec3_t p)
{
    sk_vec3_t v = bone_off(g, p);
    return fabsf(sqrtf(((v.x * v.x) + (v.y * v.y)) + (v.z * v.z)) - g->r);
}

/* The bones of all segments at a pose. */
typedef struct {
    km_seg_t g[SK_MAX_SEGMENTS];
} km_bones_t;

static void km_bones(const sk_tracker_t *t, km_bones_t *bn)
{
    uint32_t s;
    for (s = 0U; (s < t->model.n_segments) && (s < SK_MAX_SEGMENTS); s++) {
        sk_vec3_t a;
        sk_vec3_t b;
        sk_frames_bone(&t->model, &t->frames, s, &a, &b);
        bn->g[s] = seg_make(a, b, t->model.seg[s].radius_m);
    }
}

/* Distance of z from the skin of segment s, and the same in units of the
 * segment likelihood's sigma (the likelihood's ordering of segments). A
 * point under a trunk segment counts KM_BELLY_M further off it: markers sit
 * on the back and the flanks, not under the belly. */
static float skin_err(const sk_tracker_t *t, const km_bones_t *bn, uint32_t s, sk_vec3_t z, float *norm)
{
    const km_seg_t *g = &bn->g[s];
    float r = g->r;
    sk_vec3_t v = bone_off(g, z);
    float d = sqrtf(((v.x * v.x) + (v.y * v.y)) + (v.z * v.z));
    float e = fabsf(d - r);
    if ((t->model.seg[s].role == (uint8_t)SK_ROLE_TRUNK) && (d > (0.5f * r)) && ((v.z / d) < KM_BELLY_NZ)) {
        e += KM_BELLY_M;
    }
    *norm = e / ((0.5f * r) + 0.01f);
    return e;
}

/* Best segment of z among those allowed for leg group g (KM_NONE: all):
 * a point of a leg cluster lies on that leg or on the body. */
static uint32_t best_segment(const sk_tracker_t *t, const km_roles_t *r, const km_bones_t *bn, sk_vec3_t z, uint8_t g,
                             float *err)
{
    uint32_t s;
    uint32_t best = 0U;
    float bn_best = 1.0e30f;
    *err = 1.0e9f;
    for (s = 0U; (s < t->model.n_segments) && (s < SK_MAX_SEGMENTS); s++) {
        if ((g == KM_NONE) || (r->leg_of[s] == KM_NONE) || (r->leg_of[s] == g)) {
            float nrm;
            float e = skin_err(t, bn, s, z, &nrm);
            if (nrm < bn_best) {
                bn_best = nrm;
                best = s;
                *err = e;
            }
        }
    }
    return best;
}

/* Score of t->model at pose on all valid points: mean capped squared skin
 * distance on the best segment plus a term for empty segments (as the
 * standing start's); *rms_out gets the RMS distance. Updates t->frames. */
static float km_score(sk_tracker_t *t, const km_roles_t *r, const km_cloud_t *c, const sk_pose_t *pose, float *rms_out)
{
    km_bones_t bn;
    uint8_t occ[SK_MAX_SEGMENTS];
    float sum = 0.0f;
    float score = 1.0e9f;
    uint32_t n = 0U;
    uint32_t occupied = 0U;
    uint32_t j;
    (void)sk_fk(&t->model, pose, &t->frames);
    km_bones(t, &bn);
    for (j = 0U; j < SK_MAX_SEGMENTS; j++) {
        occ[j] = 0U;
    }
    for (j = 0U; j < t->n_valid; j++) {
        if ((t->obs_state[j] == SK_OBS_VALID) && !is_reflection(c, t->obs[j])) {
            float e;
            uint32_t s = best_segment(t, r, &bn, t->obs[j], KM_NONE, &e);
            e = (e < KM_CAP_M) ? e : KM_CAP_M;
            sum += e * e;
            n++;
            occ[s] = 1U;
        }
    }
    for (j = 0U; (j < t->model.n_segments) && (j < SK_MAX_SEGMENTS); j++) {
        occupied += occ[j];
    }
    *rms_out = KM_CAP_M;
    if (n > 0U) {
        float mean = sum / (float)n;
        uint32_t empty = t->model.n_segments - occupied;
        *rms_out = sqrtf(mean);
        score = mean + ((KM_EMPTY_W * (float)empty) / (float)t->model.n_segments);
        /* the head carries a marker (the method's assumption): a model
         * whose head no point lies on is misplaced (feet: a foot marker is
         * hidden too often for the same rule) */
        if ((r->head >= 0) && (occ[r->head] == 0U)) {
            score += KM_ROLE_W;
        }
    }
    return score;
}

/* ---- placement ---------------------------------------------------------- */

/* Turn segment s (about its base) so that the world direction from its base
 * to point from_w points toward to_w. */
static void turn_segment(sk_tracker_t *t, sk_pose_t *pose, uint32_t s, sk_vec3_t from_w, sk_vec3_t to_w)
{
    sk_vec3_t base = t->frames.pos_m[s];
    sk_vec3_t u;
    sk_vec3_t v;
    if ((sk_vec3_normalize(sk_vec3_sub(from_w, base), &u) == SK_OK) &&
        (sk_vec3_normalize(sk_vec3_sub(to_w, base), &v) == SK_OK)) {
        sk_quat_t arc = sk_quat_from_to(u, v);
        sk_quat_t par = sk_quat_identity();
        if (t->model.seg[s].parent >= 0) {
            par = t->frames.rot[t->model.seg[s].parent];
        }
        /* world rotation arc applied to the segment: local <- par^-1 arc par local */
        (void)sk_quat_normalize(sk_quat_mul(sk_quat_mul(sk_quat_conj(par), sk_quat_mul(arc, par)), pose->q[s]),
                                &pose->q[s]);
    }
}

/* Cost of the points in front (base_e >= 0: their error on the other
 * segments) with the neck and head at local rotation vectors rn, rh. */
static float head_cost(sk_tracker_t *t, const km_roles_t *r, km_bones_t *bn, const float *base_e, sk_pose_t *pose,
                       sk_vec3_t rn, sk_vec3_t rh)
{
    uint32_t nk = (uint32_t)r->neck;
    uint32_t hd = (uint32_t)r->head;
    float cost = 0.0f;
    uint32_t q;
    /* only the neck and the head move: their frames from the neck's parent */
    sk_quat_t wn = sk_quat_mul(t->frames.rot[t->model.seg[nk].parent], sk_quat_from_rotvec(rn));
    sk_quat_t wh = sk_quat_mul(wn, sk_quat_from_rotvec(rh));
    sk_vec3_t pn = t->frames.pos_m[nk];
    sk_vec3_t ph = sk_vec3_add(pn, sk_quat_rotate(wn, t->model.seg[hd].offset_m));
    pose->q[nk] = sk_quat_from_rotvec(rn);
    pose->q[hd] = sk_quat_from_rotvec(rh);
    bn->g[nk] = seg_make(pn, sk_vec3_add(pn, sk_quat_rotate(wn, t->model.seg[nk].end_m)), t->model.seg[nk].radius_m);
    bn->g[hd] = seg_make(ph, sk_vec3_add(ph, sk_quat_rotate(wh, t->model.seg[hd].end_m)), t->model.seg[hd].radius_m);
    for (q = 0U; q < t->n_valid; q++) {
        if (base_e[q] >= 0.0f) {
            float nrm;
            float e = base_e[q];
            float e1 = skin_err(t, bn, nk, t->obs[q], &nrm);
            float e2 = skin_err(t, bn, hd, t->obs[q], &nrm);
            e = (e1 < e) ? e1 : e;
            e = (e2 < e) ? e2 : e;
            cost += e * e;
        }
    }
    return cost;
}

/* Neck and head posture from a small search: the neck pitch (head raised
 * to grazing) and head pitch, then the neck's turn to the side, that
 * explain the points in front of the body best. */
static void head_search(sk_tracker_t *t, const km_roles_t *r, const km_hyp_t *hy, sk_pose_t *pose)
{
    static const float neck_pitch[7] = {-0.6f, -0.2f, 0.3f, 0.8f, 1.3f, 1.8f, 2.2f};
    static const float head_pitch[4] = {-0.7f, -0.2f, 0.4f, 1.1f};
    static const float neck_yaw[4] = {-0.5f, -0.25f, 0.25f, 0.5f};
    km_bones_t bn;
    float base_e[SK_MAX_OBS];
    uint32_t nk = (uint32_t)r->neck;
    uint32_t hd = (uint32_t)r->head;
    sk_vec3_t bn_rot = sk_quat_to_rotvec(pose->q[r->neck]);
    sk_vec3_t bh_rot = sk_quat_to_rotvec(pose->q[r->head]);
    float front;
    float best;
    uint32_t i;
    uint32_t j;
    (void)sk_fk(&t->model, pose, &t->frames);
    km_bones(t, &bn);
    /* in front: ahead of a point a little behind the fore legs' anchors */
    front = 0.5f * (sk_vec3_dot(t->frames.pos_m[r->anchor[0]], hy->fwd) +
                    sk_vec3_dot(t->frames.pos_m[r->anchor[1]], hy->fwd));
    front -= 0.25f * hy->h;
    for (j = 0U; (j < t->n_valid) && (j < SK_MAX_OBS); j++) {
        base_e[j] = -1.0f;
        if ((t->obs_state[j] == SK_OBS_VALID) && (sk_vec3_dot(t->obs[j], hy->fwd) > front)) {
            float e = KM_CAP_M;
            uint32_t s;
            for (s = 0U; (s < t->model.n_segments) && (s < SK_MAX_SEGMENTS); s++) {
                if ((s != nk) && (s != hd)) {
                    float nrm;
                    float es = skin_err(t, &bn, s, t->obs[j], &nrm);
                    e = (es < e) ? es : e;
                }
            }
            base_e[j] = e;
        }
    }
    best = head_cost(t, r, &bn, base_e, pose, bn_rot, bh_rot);
    for (i = 0U; i < 7U; i++) {
        for (j = 0U; j < 4U; j++) {
            sk_vec3_t rn = sk_vec3(0.0f, neck_pitch[i], 0.0f);
            sk_vec3_t rh = sk_vec3(0.0f, head_pitch[j], 0.0f);
            float cost = head_cost(t, r, &bn, base_e, pose, rn, rh);
            if (cost < best) {
                best = cost;
                bn_rot = rn;
                bh_rot = rh;
            }
        }
    }
    {
        sk_vec3_t pitch = bn_rot;
        for (i = 0U; i < 4U; i++) {
            /* the turn about the vertical, after the pitch */
            sk_quat_t q = sk_quat_mul(sk_quat_from_rotvec(sk_vec3(0.0f, 0.0f, neck_yaw[i])), sk_quat_from_rotvec(pitch));
            sk_vec3_t rn = sk_quat_to_rotvec(q);
            float cost = head_cost(t, r, &bn, base_e, pose, rn, bh_rot);
            if (cost < best) {
                best = cost;
                bn_rot = rn;
            }
        }
    }
    pose->q[nk] = sk_quat_from_rotvec(bn_rot);
    pose->q[hd] = sk_quat_from_rotvec(bh_rot);
}

/* The lowest point of each leg cluster that the posed neck and head do not
 * explain (a grazing head hangs among the fore legs) into hy->low; a leg
 * with no such point keeps its cluster's lowest point. The hypothesis'
 * clustering must be in iw.km_assign; t->frames must hold the pose. */
static void leg_lows(sk_tracker_t *t, const km_roles_t *r, const km_cloud_t *c, uint32_t nb, km_hyp_t *hy)
{
    km_bones_t bn;
    sk_vec3_t low[KM_LEGS];
    uint32_t j;
    uint32_t i = 0U;
    for (j = 0U; j < KM_LEGS; j++) {
        low[j] = sk_vec3(0.0f, 0.0f, 1.0e9f);
    }
    km_bones(t, &bn);
    for (j = 0U; (j < t->n_valid) && (i < nb); j++) {
        if ((t->obs_state[j] == SK_OBS_VALID) && is_below(c, t->obs[j])) {
            uint32_t a = t->iw.km_assign[i];
            uint8_t g = (a < SK_KMEANS_MAX_K) ? hy->cl_leg[a] : KM_NONE;
            if ((g < KM_LEGS) && (t->obs[j].z < low[g].z)) {
                float nrm;
                float e = skin_err(t, &bn, (uint32_t)r->head, t->obs[j], &nrm);
                if (r->neck >= 0) {
                    float en = skin_err(t, &bn, (uint32_t)r->neck, t->obs[j], &nrm);
                    e = (en < e) ? en : e;
                }
                if (e > KM_HEAD_NEAR_M) {
                    low[g] = t->obs[j];
                }
            }
            i++;
        }
    }
    for (j = 0U; j < KM_LEGS; j++) {
        if (low[j].z < 1.0e8f) {
            hy->low[j] = low[j];
        }
    }
}

/* Flexion of a foot in the swing of a step: a share of its larger pitch
 * limit (fore feet flex one way, hind feet the other). */
static float swing_flex(const sk_model_t *m, uint32_t foot)
{
    float lo = m->seg[foot].lim_lo_rad.y;
    float hi = m->seg[foot].lim_hi_rad.y;
    return KM_FLEX_SHARE * ((hi > -lo) ? hi : lo);
}

/* Bones of leg i's chain at local pitch angles th (about each segment's
 * local lateral axis; the rest of the body as in t->frames). */
static void chain_bones(const sk_tracker_t *t, const km_roles_t *r, uint32_t leg, const float *th, sk_vec3_t *a,
                        sk_vec3_t *b)
{
    uint32_t k;
    uint32_t s0 = (uint32_t)r->chain[leg][0];
    sk_quat_t w = t->frames.rot[t->model.seg[s0].parent];
    sk_vec3_t base = t->frames.pos_m[s0];
    for (k = 0U; (k < r->chain_n[leg]) && (k < KM_CHAIN); k++) {
        uint32_t s = (uint32_t)r->chain[leg][k];
        if (k > 0U) {
            base = sk_vec3_add(base, sk_quat_rotate(w, t->model.seg[s].offset_m));
        }
        w = sk_quat_mul(w, sk_quat_from_rotvec(sk_vec3(0.0f, th[k], 0.0f)));
        a[k] = base;
        b[k] = sk_vec3_add(base, sk_quat_rotate(w, t->model.seg[s].end_m));
        base = a[k];
    }
}

/* The priors of a leg shape (pitch angles th, hoof tip height tip_z): the
 * hoof under the floor, a small pull to the floor and to the rest shape
 * (the foot's pitch counted in the world: it hangs as at rest, straight in
 * stance or flexed in a swing). */
static float chain_prior(const km_roles_t *r, const sk_tracker_t *t, const km_cloud_t *c, uint32_t leg, const float *th,
                         float tip_z, float lw, float sw)
{
    uint32_t n = r->chain_n[leg];
    uint32_t k;
    float cost = 0.0f;
    float tsum = 0.0f;
    float lift = tip_z - c->floor_z;
    if (lift < 0.0f) {
        cost += KM_FLOOR_W * lift * lift;
    } else {
        cost += lw * lift * lift;
    }
    for (k = 0U; (k < n) && (k < KM_CHAIN); k++) {
        float q2 = th[k] * th[k];
        tsum += th[k];
        if ((k + 1U) == n) {
            float fs = swing_flex(&t->model, (uint32_t)r->chain[leg][k]);
            float d = th[k] - fs;
            float sq = (d * d) + KM_SWING_C;
            q2 = tsum * tsum;
            q2 = (sq < q2) ? sq : q2;
        }
        cost += sw * q2;
    }
    return cost;
}

/* Cost of leg i's chain at pitch angles th: the capped squared skin error of
 * the leg's points (each on the leg or on its alternative, alt_e) plus the
 * priors. */
static float chain_cost(const sk_tracker_t *t, const km_roles_t *r, const km_cloud_t *c, uint32_t leg, const float *th,
                        const sk_vec3_t *pts, const float *alt_e, uint32_t np, float lw, float sw)
{
    sk_vec3_t a[KM_CHAIN];
    sk_vec3_t b[KM_CHAIN];
    uint32_t n = r->chain_n[leg];
    uint32_t k;
    uint32_t q;
    float cost = 0.0f;
    float tip_z = c->floor_z;
    km_seg_t g[KM_CHAIN];
    for (k = 0U; k < KM_CHAIN; k++) {
        a[k] = sk_vec3(0.0f, 0.0f, 0.0f);
        b[k] = a[k];
    }
    chain_bones(t, r, leg, th, a, b);
    for (k = 0U; (k < n) && (k < KM_CHAIN); k++) {
        g[k] = seg_make(a[k], b[k], t->model.seg[r->chain[leg][k]].radius_m);
    }
    for (q = 0U; q < np; q++) {
        float e = alt_e[q];
        for (k = 0U; (k < n) && (k < KM_CHAIN); k++) {
            float ek = seg_err(&g[k], pts[q]);
            e = (ek < e) ? ek : e;
        }
        cost += e * e;
    }
    if ((n > 0U) && (n <= KM_CHAIN)) {
        tip_z = b[n - 1U].z;
    }
    return cost + chain_prior(r, t, c, leg, th, tip_z, lw, sw);
}

/* Before the leg searches of a pose: each valid point's skin error on the
 * body (iw.gate) and on its best segment of all (iw.pred[].x). */
static void leg_prep(sk_tracker_t *t, const km_roles_t *r)
{
    km_bones_t bn;
    uint32_t j;
    km_bones(t, &bn);
    for (j = 0U; (j < t->n_valid) && (j < SK_MAX_OBS); j++) {
        float e_body = KM_CAP_M;
        float e_all = KM_CAP_M;
        if (t->obs_state[j] == SK_OBS_VALID) {
            uint32_t s;
            for (s = 0U; (s < t->model.n_segments) && (s < SK_MAX_SEGMENTS); s++) {
                float nrm;
                float e = skin_err(t, &bn, s, t->obs[j], &nrm);
                e_all = (e < e_all) ? e : e_all;
                if (r->leg_of[s] == KM_NONE) {
                    e_body = (e < e_body) ? e : e_body;
                }
            }
        }
        t->iw.gate[j] = e_body;
        t->iw.pred[j].x = e_all;
    }
}

/* Leg search: the sagittal shape of leg i (the pitch of each segment of its
 * chain, within the joint limits) that explains the leg's points best, by
 * a coarse grid and a coordinate refinement. The leg's points: its cluster's
 * (on the leg or the body) and the unclustered points near the leg (on the
 * leg or anywhere else). t->frames must hold pose and leg_prep must have run
 * on it. swing: the priors of a swing start (the hoof may well be lifted). */
static void leg_search(sk_tracker_t *t, const km_roles_t *r, const km_cloud_t *c, uint32_t nb, const km_hyp_t *hy,
                       sk_pose_t *pose, uint32_t leg, bool swing)
{
    static const float grid[3][6] = {{-0.4f, 0.0f, 0.4f, 0.0f, 0.0f, 0.0f},
                                     {-0.85f, -0.5f, -0.2f, 0.1f, 0.45f, 0.9f},
                                     {-1.0f, -0.5f, -0.15f, 0.2f, 0.6f, 1.1f}};
    static const uint32_t n_grid[3] = {3U, 6U, 6U};
    float lw = swing ? KM_LIFT_SWING_W : KM_LIFT_W;
    float sw = swing ? KM_SHAPE_SWING_W : KM_SHAPE_W;
    sk_vec3_t pts[KM_LEG_PTS];
    float alt_e[KM_LEG_PTS];
    float best_th[KM_CHAIN];
    uint32_t n = r->chain_n[leg];
    uint32_t np = 0U;
    uint32_t j;
    uint32_t i = 0U;
    uint32_t k;
    km_seg_t lg[KM_CHAIN];
    for (k = 0U; (k < n) && (k < KM_CHAIN); k++) {
        uint32_t s = (uint32_t)r->chain[leg][k];
        lg[k] = seg_make(t->frames.pos_m[s], sk_frames_point(&t->frames, s, t->model.seg[s].end_m),
                         t->model.seg[s].radius_m);
    }
    for (j = 0U; (j < t->n_valid) && (j < SK_MAX_OBS) && (np < KM_LEG_PTS); j++) {
        if ((t->obs_state[j] == SK_OBS_VALID) && !is_reflection(c, t->obs[j])) {
            uint8_t g = KM_NONE;
            float e_leg = KM_CAP_M;
            float e_body = t->iw.gate[j];
            float e_all = t->iw.pred[j].x;
            if (is_below(c, t->obs[j]) && (i < nb)) {
                uint32_t a = t->iw.km_assign[i];
                g = (a < SK_KMEANS_MAX_K) ? hy->cl_leg[a] : KM_NONE;
                i++;
            }
            for (k = 0U; (k < n) && (k < KM_CHAIN); k++) {
                float e = seg_err(&lg[k], t->obs[j]);
                e_leg = (e < e_leg) ? e : e_leg;
            }
            /* the leg's points: its cluster's (on the leg or on the body),
             * and the unclustered ones this leg explains best (the body as
             * the alternative; another leg would have explained them) */
            if ((g == (uint8_t)leg) || ((g == KM_NONE) && (e_leg < KM_LEG_NEAR_M) && !(e_leg > e_all))) {
                pts[np] = t->obs[j];
                alt_e[np] = e_body;
                np++;
            }
        }
    }
    if ((np > 0U) && (n == 3U)) {
        const sk_segment_t *sg[3];
        sk_quat_t gq[3][6];
        float gth[3][6];
        float d0[KM_LEG_PTS];
        float d1[KM_LEG_PTS];
        uint32_t a0;
        uint32_t a1;
        uint32_t a2;
        uint32_t sweep;
        float best;
        uint32_t s0 = (uint32_t)r->chain[leg][0];
        sk_quat_t wp = t->frames.rot[t->model.seg[s0].parent];
        for (k = 0U; k < 3U; k++) {
            uint32_t m;
            sg[k] = &t->model.seg[r->chain[leg][k]];
            best_th[k] = sk_quat_to_rotvec(pose->q[r->chain[leg][k]]).y;
            for (m = 0U; m < n_grid[k]; m++) {
                float v = grid[k][m];
                v = (v < sg[k]->lim_lo_rad.y) ? sg[k]->lim_lo_rad.y : v;
                v = (v > sg[k]->lim_hi_rad.y) ? sg[k]->lim_hi_rad.y : v;
                gth[k][m] = v;
                gq[k][m] = sk_quat_from_rotvec(sk_vec3(0.0f, v, 0.0f));
            }
        }
        best = chain_cost(t, r, c, leg, best_th, pts, alt_e, np, lw, sw);
        /* the grid, one segment at a time down the chain */
        for (a0 = 0U; a0 < n_grid[0]; a0++) {
            sk_quat_t w0 = sk_quat_mul(wp, gq[0][a0]);
            sk_vec3_t b0a = t->frames.pos_m[s0];
            sk_vec3_t b1a = sk_vec3_add(b0a, sk_quat_rotate(w0, sg[1]->offset_m));
            km_seg_t g0 = seg_make(b0a, sk_vec3_add(b0a, sk_quat_rotate(w0, sg[0]->end_m)), sg[0]->radius_m);
            uint32_t q;
            for (q = 0U; q < np; q++) {
                float e = seg_err(&g0, pts[q]);
                d0[q] = (e < alt_e[q]) ? e : alt_e[q];
            }
            for (a1 = 0U; a1 < n_grid[1]; a1++) {
                sk_quat_t w1 = sk_quat_mul(w0, gq[1][a1]);
                sk_vec3_t b2a = sk_vec3_add(b1a, sk_quat_rotate(w1, sg[2]->offset_m));
                km_seg_t g1 = seg_make(b1a, sk_vec3_add(b1a, sk_quat_rotate(w1, sg[1]->end_m)), sg[1]->radius_m);
                for (q = 0U; q < np; q++) {
                    float e = seg_err(&g1, pts[q]);
                    d1[q] = (e < d0[q]) ? e : d0[q];
                }
                for (a2 = 0U; a2 < n_grid[2]; a2++) {
                    sk_quat_t w2 = sk_quat_mul(w1, gq[2][a2]);
                    sk_vec3_t b2b = sk_vec3_add(b2a, sk_quat_rotate(w2, sg[2]->end_m));
                    km_seg_t g2 = seg_make(b2a, b2b, sg[2]->radius_m);
                    float th[3];
                    float cost = 0.0f;
                    for (q = 0U; q < np; q++) {
                        float e = seg_err(&g2, pts[q]);
                        e = (e < d1[q]) ? e : d1[q];
                        cost += e * e;
                    }
                    th[0] = gth[0][a0];
                    th[1] = gth[1][a1];
                    th[2] = gth[2][a2];
                    cost += chain_prior(r, t, c, leg, th, b2b.z, lw, sw);
                    if (cost < best) {
                        best = cost;
                        best_th[0] = th[0];
                        best_th[1] = th[1];
                        best_th[2] = th[2];
                    }
                }
            }
        }
        /* coordinate refinement */
        for (sweep = 0U; sweep < KM_LEG_SWEEPS; sweep++) {
            float step = KM_LEG_STEP / ((float)sweep + 1.0f);
            for (k = 0U; k < n; k++) {
                int32_t d;
                for (d = -1; d <= 1; d++) {
                    if (d != 0) {
                        float th[KM_CHAIN];
                        float cost;
                        uint32_t m;
                        for (m = 0U; m < n; m++) {
                            th[m] = best_th[m];
                        }
                        th[k] += step * (float)d;
                        cost = chain_cost(t, r, c, leg, th, pts, alt_e, np, lw, sw);
                        if (cost < best) {
                            best = cost;
                            best_th[k] = th[k];
                        }
                    }
                }
            }
        }
        for (k = 0U; k < n; k++) {
            pose->q[r->chain[leg][k]] = sk_quat_from_rotvec(sk_vec3(0.0f, best_th[k], 0.0f));
        }
    }
}

/* Turn leg i (at its anchor, along the body only: the leg keeps the model's
 * lateral place) toward its lowest point; t->frames must hold the pose. */
static void place_leg(sk_tracker_t *t, const km_roles_t *r, const km_cloud_t *c, const km_hyp_t *hy, sk_pose_t *pose,
                      uint32_t i)
{
    uint32_t f = (uint32_t)r->foot[i];
    uint32_t a = (uint32_t)r->anchor[i];
    sk_vec3_t tip = sk_frames_point(&t->frames, f, t->model.seg[f].end_m);
    sk_vec3_t tg = sk_vec3_add(tip, sk_vec3_scale(hy->fwd, sk_vec3_dot(sk_vec3_sub(hy->low[i], tip), hy->fwd)));
    /* a leg whose lowest point is high swings: its hoof below that point */
    tg.z = hy->low[i].z - (KM_LOW_STANCE * hy->h);
    tg.z = (tg.z > c->floor_z) ? tg.z : c->floor_z;
    turn_segment(t, pose, a, tip, tg);
}

/* Place the scaled rest model at the hypothesis' heading on its legs: the
 * mean hoof under the legs' mean lowest point, the neck and head searched,
 * then each leg turned along the body toward its lowest point that is not
 * on the head. */
static void place(sk_tracker_t *t, const km_roles_t *r, const km_cloud_t *c, uint32_t nb, km_hyp_t *hy,
                  sk_pose_t *pose)
{
    sk_vec3_t mean_rest = sk_vec3(0.0f, 0.0f, 0.0f);
    sk_vec3_t mean_tg = sk_vec3(0.0f, 0.0f, 0.0f);
    sk_vec3_t fwd = hy->fwd;
    uint32_t i;
    sk_pose_rest(&t->model, pose);
    pose->q[0] = sk_quat_from_axis_angle(sk_vec3(0.0f, 0.0f, 1.0f), sk_atan2f(fwd.y, fwd.x));
    (void)sk_fk(&t->model, pose, &t->frames);
    for (i = 0U; i < KM_LEGS; i++) {
        uint32_t s = (uint32_t)r->foot[i];
        mean_rest = sk_vec3_add(mean_rest, sk_frames_point(&t->frames, s, t->model.seg[s].end_m));
        mean_tg = sk_vec3_add(mean_tg, hy->low[i]);
    }
    pose->root_m.x += 0.25f * (mean_tg.x - mean_rest.x);
    pose->root_m.y += 0.25f * (mean_tg.y - mean_rest.y);
    pose->root_m.z += c->floor_z;
    (void)sk_fk(&t->model, pose, &t->frames);
    for (i = 0U; i < KM_LEGS; i++) {
        place_leg(t, r, c, hy, pose, i);
    }
    if (r->neck >= 0) {
        head_search(t, r, hy, pose);
    }
    (void)sk_fk(&t->model, pose, &t->frames);
    leg_lows(t, r, c, nb, hy);
    leg_prep(t, r);
    for (i = 0U; i < KM_LEGS; i++) {
        leg_search(t, r, c, nb, hy, pose, i, false);
    }
}

/* ---- fit ---------------------------------------------------------------- */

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

/* Legs of the fitted model reach as far down as the cloud's legs, but the
 * standing hooves are on the floor: scale the model (about the root) so that
 * the hoof tips near the floor reach it (by at most KM_RESCALE_MAX). */
static void rescale_to_floor(sk_tracker_t *t, const km_roles_t *r, const km_cloud_t *c, const sk_pose_t *pose,
                             float *h)
{
    float sum = 0.0f;
    float cnt = 0.0f;
    uint32_t i;
    float above = pose->root_m.z - c->floor_z;
    (void)sk_fk(&t->model, pose, &t->frames);
    for (i = 0U; i < KM_LEGS; i++) {
        uint32_t s = (uint32_t)r->foot[i];
        float z = sk_frames_point(&t->frames, s, t->model.seg[s].end_m).z;
        float depth = pose->root_m.z - z;
        if ((fabsf(z - c->floor_z) < (KM_RESCALE_BAND * *h)) && (depth > (0.5f * above))) {
            sum += above / depth;
            cnt += 1.0f;
        }
    }
    if ((above > 0.05f) && (cnt > 0.0f)) {
        float ratio = sum / cnt;
        float hn;
        ratio = (ratio < (1.0f + KM_RESCALE_MAX)) ? ratio : (1.0f + KM_RESCALE_MAX);
        ratio = (ratio > (1.0f - KM_RESCALE_MAX)) ? ratio : (1.0f - KM_RESCALE_MAX);
        hn = *h * ratio;
        if (sk_model_scale(t->model_ref, hn, &t->model) == SK_OK) {
            *h = hn;
        }
    }
}

/* ICP of the hypothesis from its placed pose: every valid point pulls the
 * closest skin point of its best segment (a leg cluster's points only their
 * own leg's or the body's segments), points far off the skin are left out,
 * hoof tips near the floor are held on it; after the first round the height
 * is rescaled to the floor. The clustering of the hypothesis must be in
 * iw.km_assign. */
static void km_icp(sk_tracker_t *t, const km_roles_t *r, const km_cloud_t *c, km_hyp_t *hy, sk_pose_t *pose,
                   uint32_t rounds, uint32_t free_legs, uint32_t flags, float give_up)
{
    bool go = true;
    sk_solve_params_t sp = t->params.solve;
    uint32_t it;
    sp.max_iter = KM_LM_ITERS;
    sp.huber_m = 0.03f;
    sp.w_prior *= KM_PRIOR_GAIN;
    t->iw.best_pose = *pose; /* the prior: the placed pose */
    for (it = 0U; (it < rounds) && (it < KM_ICP_MAX_ROUNDS) && go; it++) {
        km_bones_t bn;
        /* a wide gate while the fit may still be far off */
        float gate = KM_GATE_M;
        uint32_t n_tg = 0U;
        uint32_t j;
        uint32_t i = 0U;
        if (it == 0U) {
            gate = 2.0f * KM_GATE_M;
        }
        (void)sk_fk(&t->model, pose, &t->frames);
        km_bones(t, &bn);
        for (j = 0U; (j < t->n_valid) && (n_tg < SK_MAX_TARGETS); j++) {
            if (t->obs_state[j] == SK_OBS_VALID) {
                uint8_t g = KM_NONE;
                float e;
                uint32_t s;
                if (is_below(c, t->obs[j])) {
                    uint32_t a = t->iw.km_assign[i];
                    if (a < SK_KMEANS_MAX_K) {
                        g = hy->cl_leg[a];
                    }
                    i++;
                }
                s = best_segment(t, r, &bn, t->obs[j], g, &e);
                if ((e < gate) && !is_reflection(c, t->obs[j])) {
                    n_tg = add_target(t, n_tg, s, sk_init_skin_local(&t->model, &t->frames, s, t->obs[j]), t->obs[j],
                                      1.0f);
                }
            }
        }
        for (j = 0U; j < KM_LEGS; j++) {
            uint32_t s = (uint32_t)r->foot[j];
            sk_vec3_t tip = sk_frames_point(&t->frames, s, t->model.seg[s].end_m);
            /* a hoof never goes into the floor; one near it on a leg whose
             * lowest marker is low stands on it */
            bool stance = (it > 0U) && (hy->low[j].z < (c->floor_z + (KM_LOW_STANCE * t->model.height_m))) &&
                          (tip.z < (c->floor_z + (KM_STANCE * t->model.height_m))) && (((free_legs >> j) & 1U) == 0U);
            if (stance || (tip.z < c->floor_z)) {
                tip.z = c->floor_z;
                n_tg = add_target(t, n_tg, s, t->model.seg[s].end_m, tip, 1.0f);
            }
        }
        if (n_tg >= KM_MIN_POINTS) {
            (void)sk_solve_pose(&t->model, &sp, t->tg, n_tg, &t->iw.best_pose, pose, &t->sw, NULL);
        }
        if ((it == 0U) && ((flags & KM_ICP_RESCALE) != 0U) && !(t->params.height_m > 0.0f)) {
            rescale_to_floor(t, r, c, pose, &hy->h);
        }
        if ((it == 0U) && ((flags & KM_ICP_SEARCH) != 0U)) {
            /* the trunk has settled (a grazing animal's pitches down, the
             * scale changed): the neck and head, and the legs, again */
            uint32_t q;
            if (r->neck >= 0) {
                (void)sk_fk(&t->model, pose, &t->frames);
                head_search(t, r, hy, pose);
            }
            (void)sk_fk(&t->model, pose, &t->frames);
            leg_prep(t, r);
            for (q = 0U; q < KM_LEGS; q++) {
                leg_search(t, r, c, hy->nb, hy, pose, q, false);
            }
            if (give_up > 0.0f) {
                /* far behind the best hypothesis so far: not worth more */
                float rr;
                go = (km_score(t, r, c, pose, &rr) < give_up);
            }
        }
    }
}

/* Residual of each leg cluster's points (capped squared skin distance on
 * their own leg or the body) at pose. iw.km_assign holds the clustering. */
static void leg_residuals(sk_tracker_t *t, const km_roles_t *r, const km_cloud_t *c, uint32_t nb, const km_hyp_t *hy,
                          const sk_pose_t *pose, float *res)
{
    km_bones_t bn;
    uint32_t j;
    uint32_t i = 0U;
    (void)sk_fk(&t->model, pose, &t->frames);
    km_bones(t, &bn);
    for (j = 0U; j < KM_LEGS; j++) {
        res[j] = 0.0f;
    }
    for (j = 0U; (j < t->n_valid) && (i < nb); j++) {
        if ((t->obs_state[j] == SK_OBS_VALID) && is_below(c, t->obs[j])) {
            uint32_t a = t->iw.km_assign[i];
            uint8_t g = (a < SK_KMEANS_MAX_K) ? hy->cl_leg[a] : KM_NONE;
            if (g < KM_LEGS) {
                float e;
                (void)best_segment(t, r, &bn, t->obs[j], g, &e);
                e = (e < KM_CAP_M) ? e : KM_CAP_M;
                res[g] += e * e;
            }
            i++;
        }
    }
}

/* The winner's legs whose lowest point is off the floor may be swinging:
 * they are fitted again from a swing start (foot flexed, hoof lifted, not
 * held on the floor), and each such leg keeps the start whose fit explains
 * its cluster's points better; the combination is polished and kept when
 * its score is not worse. *pose, *score and *rms are updated. */
static void swing_variant(sk_tracker_t *t, const km_roles_t *r, const km_cloud_t *c, uint32_t nb, km_hyp_t *hy,
                          sk_pose_t *pose, float *score, float *rms)
{
    float ra[KM_LEGS];
    uint32_t amb = 0U;
    uint32_t i;
    for (i = 0U; i < KM_LEGS; i++) {
        if (hy->low[i].z > (c->floor_z + (KM_SWING_LOW * hy->h))) {
            amb |= (1U << i);
        }
    }
    if (amb != 0U) {
        leg_residuals(t, r, c, nb, hy, pose, ra);
        for (i = 0U; i < KM_LEGS; i++) {
            /* a leg its fit explains within KM_SWING_MIN_M2 cannot gain that much */
            if (!(ra[i] > KM_SWING_MIN_M2)) {
                amb &= ~(1U << i);
            }
        }
    }
    if (amb != 0U) {
        float rb[KM_LEGS];
        uint32_t use = 0U;
        km_hyp_t hb = *hy;
        place(t, r, c, nb, &hb, &t->iw.pose);
        (void)sk_fk(&t->model, &t->iw.pose, &t->frames);
        leg_prep(t, r);
        for (i = 0U; i < KM_LEGS; i++) {
            if (((amb >> i) & 1U) != 0U) {
                leg_search(t, r, c, nb, &hb, &t->iw.pose, i, true);
            }
        }
        km_icp(t, r, c, &hb, &t->iw.pose, KM_SWING_ROUNDS, amb, KM_ICP_SEARCH, 0.0f);
        leg_residuals(t, r, c, nb, hy, &t->iw.pose, rb);
        for (i = 0U; i < KM_LEGS; i++) {
            if ((((amb >> i) & 1U) != 0U) && (rb[i] < (KM_SWING_PREF * ra[i])) && ((ra[i] - rb[i]) > KM_SWING_MIN_M2)) {
                use |= (1U << i);
            }
        }
        if (use != 0U) {
            sk_quat_t bq[SK_MAX_SEGMENTS];
            uint32_t s;
            float sc;
            float rr;
            for (s = 0U; (s < t->model.n_segments) && (s < SK_MAX_SEGMENTS); s++) {
                bq[s] = t->iw.pose.q[s];
            }
            t->iw.pose = *pose;
            for (s = 0U; (s < t->model.n_segments) && (s < SK_MAX_SEGMENTS); s++) {
                uint8_t g = r->leg_of[s];
                if ((g < KM_LEGS) && (((use >> g) & 1U) != 0U)) {
                    t->iw.pose.q[s] = bq[s];
                }
            }
            hb = *hy;
            km_icp(t, r, c, &hb, &t->iw.pose, KM_SWING_POLISH, use, KM_ICP_SEARCH, 0.0f);
            sc = km_score(t, r, c, &t->iw.pose, &rr);
            if (sc <= *score) {
                *pose = t->iw.pose;
                *score = sc;
                *rms = rr;
            }
        }
    }
}

sk_status_t sk_init_kmeans(sk_tracker_t *t, sk_pose_t *pose)
{
    km_cloud_t c;
    km_roles_t r;
    km_hyp_t hyp[KM_MAX_HYP];
    sk_status_t st = SK_OK;
    uint32_t nb = 0U;
    uint32_t n_hyp = 0U;
    float best_rms = 1.0f;
    c.floor_z = 0.0f;
    c.top_z = 0.0f;
    c.com = sk_vec3(0.0f, 0.0f, 0.0f);
    c.n = 0U;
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
        uint32_t i;
        uint32_t best = KM_MAX_HYP;
        float best_score = 1.0e30f;
        float best_h = 0.0f;
        hypotheses(t, &c, &r, nb, 4U, hyp, &n_hyp);
        hypotheses(t, &c, &r, nb, 5U, hyp, &n_hyp);
        for (i = 0U; (i < n_hyp) && (i < KM_MAX_HYP); i++) {
            float rms = 1.0f;
            sk_kmeans_result_t res;
            if ((sk_model_scale(t->model_ref, hyp[i].h, &t->model) == SK_OK) && km_cluster(t, nb, hyp[i].k, &res)) {
                place(t, &r, &c, nb, &hyp[i], &t->iw.pose);
                float give_up = 0.0f;
                if (best < KM_MAX_HYP) {
                    give_up = KM_GIVE_UP * best_score;
                }
                km_icp(t, &r, &c, &hyp[i], &t->iw.pose, KM_ICP_ROUNDS, 0U, KM_ICP_RESCALE | KM_ICP_SEARCH, give_up);
                hyp[i].score = km_score(t, &r, &c, &t->iw.pose, &rms);
                if (hyp[i].score < best_score) {
                    best_score = hyp[i].score;
                    best = i;
                    best_h = hyp[i].h;
                    best_rms = rms;
                    *pose = t->iw.pose;
                }
            }
        }
        if (best < KM_MAX_HYP) {
            sk_kmeans_result_t res;
            if ((sk_model_scale(t->model_ref, best_h, &t->model) != SK_OK) || !km_cluster(t, nb, hyp[best].k, &res)) {
                best = KM_MAX_HYP;
            } else {
                hyp[best].h = best_h;
                swing_variant(t, &r, &c, nb, &hyp[best], pose, &best_score, &best_rms);
            }
        }
        t->iw.best_rms_m = best_rms;
        if ((best >= KM_MAX_HYP) || !(best_rms <= t->params.init_max_rms_m)) {
            st = SK_E_CANNOT_INIT;
        }
    }
    return st;
}
