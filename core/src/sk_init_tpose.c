/*
 * sk_init_tpose.c - the standing-pose start (Meyer et al.'s T-pose
 * initialization, made tolerant of the A-pose and arms down).
 *
 * From one frame: the floor and the top of the cloud give the subject's
 * height; eight headings around the principal horizontal axis of the cloud
 * and the direction of the feet are the heading candidates. For every hypothesis (heading sign x arm pose x a few scales) the
 * scaled rest model is placed on the cloud and fitted by an ICP loop: each
 * point is attached to its most likely segment at the closest skin point,
 * and the pose solver pulls those skin points onto the points. The
 * hypothesis with the lowest residual wins.
 * With params.init_hold the whole search runs twice: free, and held to the
 * template (a weak prior on every joint, hands and feet pulled to their rest
 * orientation, a penalty for joints under the floor). Two or
 * three markers per limb segment leave a free fit room to twist a foot or
 * swing a straight arm without any cost, and those errors would stay in the
 * marker offsets; the held fit wins whenever its RMS is within
 * TP_HELD_SLACK_M of the free one's. Above init_max_rms_m the frame does
 * not show a standing subject and the start declines.
 */
#include "sk_internal.h"

#include <math.h>
#include <stddef.h>

#include "skeltrack/sk_linalg.h"
#include "sk_mathf.h"

#define TP_ICP_ITERS 6U
#define TP_ICP_MAX_ITERS SK_INIT_ICP_MAX_ITERS
#define TP_MIN_POINTS 8U
#define TP_LIK_USE 0.02f       /* points less likely than this on every segment are ignored */
#define TP_FLOOR_SLACK_M 0.02f /* joints may sit this far under the lowest point */
#define TP_FLOOR_W 0.1f        /* weight of the below-floor term in the score */
#define TP_PRIOR_W 0.01f       /* held fits: prior on every joint, m^2/rad^2 */
#define TP_REST_END_W 1.0f     /* held fits: weight pulling hands and feet to rest */
#define TP_HELD_SLACK_M 0.004f /* the held fit wins within this much RMS of the free one */
#define TP_FLOOR_GAP_M 0.09f  /* a lowest point this far under all others is no foot (more than a foot is thick) */
#define TP_COARSE_MAX 33U      /* coarse hypotheses: 11 headings x 3 arm poses */

/* ICP fit of t->model at *pose to the valid points; returns the score.
 * held: the fit is held to its starting pose (a weak prior on every joint,
 * hands and feet pulled to their rest orientation). */
static float icp_fit(sk_tracker_t *t, sk_pose_t *pose, uint32_t iters, bool held, float *rms_out)
{
    sk_pose_t prior = *pose;
    sk_init_icp_t c;
    c.iters = iters;
    c.min_points = TP_MIN_POINTS;
    c.lik_use = TP_LIK_USE;
    c.huber_m = 0.03f;
    c.rest_end_w = held ? TP_REST_END_W : 0.0f;
    c.prior_w = held ? TP_PRIOR_W : 0.0f;
    sk_init_icp(t, pose, &c, held ? &prior : NULL);
    return sk_init_fit_score(t, pose, rms_out);
}

/* Floor, top, centroid and horizontal major-axis angle of the valid points. */
typedef struct {
    float floor_z;
    float top_z;
    float cx;
    float cy;
    float yaw;
    float yaw_feet;     /* heading from the body's centroid to its lowest points */
    bool have_feet;
    uint32_t n;
} tp_cloud_t;

/* The floor from the lowest point [skeltrack], unless that point lies more
 * than TP_FLOOR_GAP_M below every other: a lone point under the feet is a
 * ghost (a reflection in the floor), and the height would be that much too
 * large. Twice at most. */
static float robust_floor(const sk_tracker_t *t, float lowest)
{
    float f = lowest;
    bool moved = true;
    uint32_t r;
    for (r = 0U; (r < 2U) && moved; r++) {
        float next = 1.0e9f;
        uint32_t j;
        for (j = 0U; j < t->n_valid; j++) {
            if ((t->obs_state[j] == SK_OBS_VALID) && (t->obs[j].z > f) && (t->obs[j].z < next)) {
                next = t->obs[j].z;
            }
        }
        moved = (next < 1.0e8f) && ((next - f) > TP_FLOOR_GAP_M);
        if (moved) {
            f = next;
        }
    }
    return f;
}

static void cloud_stats(const sk_tracker_t *t, tp_cloud_t *c)
{
    float cov[9] = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
    float ev[3];
    float evec[9];
    uint32_t j;
    uint32_t k = 0U;
    c->floor_z = 1.0e9f;
    c->top_z = -1.0e9f;
    c->cx = 0.0f;
    c->cy = 0.0f;
    c->n = 0U;
    for (j = 0U; j < t->n_valid; j++) {
        if (t->obs_state[j] == SK_OBS_VALID) {
            sk_vec3_t z = t->obs[j];
            c->floor_z = (z.z < c->floor_z) ? z.z : c->floor_z;
            c->top_z = (z.z > c->top_z) ? z.z : c->top_z;
            c->cx += z.x;
            c->cy += z.y;
            c->n++;
        }
    }
    if (c->n > 0U) {
        c->cx /= (float)c->n;
        c->cy /= (float)c->n;
    }
    c->floor_z = robust_floor(t, c->floor_z);
    for (j = 0U; j < t->n_valid; j++) {
        if (t->obs_state[j] == SK_OBS_VALID) {
            float dx = t->obs[j].x - c->cx;
            float dy = t->obs[j].y - c->cy;
            cov[0] += dx * dx;
            cov[1] += dx * dy;
            cov[4] += dy * dy;
        }
    }
    cov[3] = cov[1];
    cov[8] = 1.0f; /* z is not used: keep the 2-D problem in the top-left block */
    (void)sk_linalg_eig_sym3(cov, ev, evec);
    /* the horizontal major axis: the eigenvector of largest eigenvalue whose
     * z component is small (the z slot holds a unit placeholder) */
    for (j = 3U; j > 0U; j--) {
        if (fabsf(evec[6U + (j - 1U)]) < 0.5f) {
            k = j - 1U;
        }
    }
    c->yaw = sk_atan2f(evec[3U + k], evec[k]);
    /* feet point forward: the lowest tenth of the cloud lies ahead of the
     * body's vertical axis when standing */
    {
        float lim = c->floor_z + (0.1f * (c->top_z - c->floor_z));
        float fx = 0.0f;
        float fy = 0.0f;
        uint32_t nf = 0U;
        for (j = 0U; j < t->n_valid; j++) {
            if ((t->obs_state[j] == SK_OBS_VALID) && (t->obs[j].z < lim)) {
                fx += t->obs[j].x;
                fy += t->obs[j].y;
                nf++;
            }
        }
        c->have_feet = false;
        c->yaw_feet = 0.0f;
        if (nf >= 2U) {
            fx = (fx / (float)nf) - c->cx;
            fy = (fy / (float)nf) - c->cy;
            if (((fx * fx) + (fy * fy)) > (0.02f * 0.02f)) {
                c->have_feet = true;
                c->yaw_feet = sk_atan2f(fy, fx);
            }
        }
    }
}

/* Place the scaled rest model (arms abducted arm_rad) on the cloud at yaw. */
static void place_hypothesis(sk_tracker_t *t, const tp_cloud_t *c, float yaw, float arm_rad, int32_t la,
                             int32_t ra, float h, float dz)
{
    sk_vec3_t jc = sk_vec3(0.0f, 0.0f, 0.0f);
    sk_vec3_t jm[SK_MAX_JOINTS];
    uint32_t i;
    sk_pose_rest(&t->model, &t->iw.pose);
    t->iw.pose.q[0] = sk_quat_from_axis_angle(sk_vec3(0.0f, 0.0f, 1.0f), yaw);
    if ((la >= 0) && (ra >= 0) && (arm_rad > 0.0f)) {
        t->iw.pose.q[la] = sk_quat_from_rotvec(sk_vec3(arm_rad, 0.0f, 0.0f));
        t->iw.pose.q[ra] = sk_quat_from_rotvec(sk_vec3(-arm_rad, 0.0f, 0.0f));
    }
    /* put the rest model's joint centroid on the cloud's centroid */
    (void)sk_fk(&t->model, &t->iw.pose, &t->frames);
    (void)sk_fk_joints(&t->model, &t->frames, jm);
    for (i = 0U; i < t->model.n_joints; i++) {
        jc = sk_vec3_add(jc, jm[i]);
    }
    jc = sk_vec3_scale(jc, 1.0f / (float)t->model.n_joints);
    t->iw.pose.root_m.x += c->cx - jc.x;
    t->iw.pose.root_m.y += c->cy - jc.y;
    t->iw.pose.root_m.z += (c->floor_z - (0.02f * h)) + dz;
}

/* A standing subject has nothing below the floor: the squared depth of
 * every joint more than TP_FLOOR_SLACK_M under the lowest point, weighted
 * so that a foot pitched 8 cm into the floor loses against a few mm of RMS.
 * Call right after icp_fit: t->frames holds the fitted pose (its score
 * leaves it there). */
static float below_floor(sk_tracker_t *t, float floor_z)
{
    sk_vec3_t jw[SK_MAX_JOINTS];
    float pen = 0.0f;
    uint32_t i;
    (void)sk_fk_joints(&t->model, &t->frames, jw);
    for (i = 0U; (i < t->model.n_joints) && (i < SK_MAX_JOINTS); i++) {
        float d = (floor_z - TP_FLOOR_SLACK_M) - jw[i].z;
        if (d > 0.0f) {
            pen += TP_FLOOR_W * d * d;
        }
    }
    return pen;
}

/* The best hypothesis so far. */
typedef struct {
    float score;
    float rms;
    float yaw;
    float h;
    float dz;
    uint32_t arm;
    bool held;          /* the search's ICP fits are held to the template */
} tp_best_t;

/* Fit one hypothesis and keep it when it beats *b. */
static float try_hypothesis(sk_tracker_t *t, const tp_cloud_t *c, tp_best_t *b, float yaw, uint32_t arm, float h,
                           float dz)
{
    static const float arm_deg[3] = {0.0f, 45.0f, 90.0f};
    int32_t la = sk_model_find_segment(t->model_ref, "l_upperarm");
    int32_t ra = sk_model_find_segment(t->model_ref, "r_upperarm");
    float rms = 1.0f;
    float score = 1.0e30f;
    if ((arm < 3U) && (sk_model_scale(t->model_ref, h, &t->model) == SK_OK)) {
        place_hypothesis(t, c, yaw, arm_deg[arm] * 0.017453293f, la, ra, h, dz);
        score = icp_fit(t, &t->iw.pose, TP_ICP_ITERS, b->held, &rms);
        if (b->held) {
            score += below_floor(t, c->floor_z);
        }
        if (score < b->score) {
            b->score = score;
            b->rms = rms;
            b->yaw = yaw;
            b->arm = arm;
            b->h = h;
            b->dz = dz;
            t->iw.best_pose = t->iw.pose;
            t->iw.best_model = t->model;
        }
    }
    return score;
}

/* |a - b| as an angle in [0, pi]. */
static float heading_diff(float a, float b)
{
    float d = fmodf(fabsf(a - b), 6.2831853f);
    if (d > 3.1415927f) {
        d = 6.2831853f - d;
    }
    return d;
}

/* Front or back [skeltrack]: the skin model is front/back symmetric but for
 * the feet, so a coarse fit turned round can score as well as the right one,
 * or better: by which segments happen to get a point, and on a striding
 * subject, whose legs the short coarse ICP has not bent yet, by up to 4.5
 * times (docs/results.md, session 8). The coarse score does not tell front
 * from back, so the feet do: a subject's lowest points lie ahead of its
 * centre (c->yaw_feet). When the best coarse hypothesis faces away from them
 * and one facing them exists, the best of those is taken. */
static void front_back(sk_tracker_t *t, const tp_cloud_t *c, tp_best_t *b, float h0, const float *rec_yaw,
                       const uint8_t *rec_arm, const float *rec_score, uint32_t n_rec)
{
    float best_yaw = b->yaw;
    float o_score = 1.0e30f;
    uint32_t o = n_rec;
    uint32_t k;
    for (k = 0U; k < n_rec; k++) {
        if ((heading_diff(rec_yaw[k], best_yaw) > 1.5707963f) && (rec_score[k] < o_score)) {
            o_score = rec_score[k];
            o = k;
        }
    }
    if ((o < n_rec) && (o_score < 1.0e29f) && (heading_diff(best_yaw, c->yaw_feet) > 1.5707963f) &&
        (heading_diff(rec_yaw[o], c->yaw_feet) < 1.5707963f)) {
        b->score = 1.0e30f;
        (void)try_hypothesis(t, c, b, rec_yaw[o], rec_arm[o], h0, 0.0f);
    }
}

/* The whole search (coarse headings and arm poses, fine scale, height and
 * heading, a long polish), its winner in t->iw.best_pose / best_model. */
static void tp_search(sk_tracker_t *t, const tp_cloud_t *c, float h0, bool fixed_h, const float *yaw_free,
                      tp_best_t *b)
{
    static const float fine_scale[5] = {0.94f, 0.97f, 1.0f, 1.03f, 1.06f};
    static const float fine_dz[5] = {-0.05f, -0.025f, 0.0f, 0.025f, 0.05f};
    static const float fine_yaw[2] = {-0.2f, 0.2f};
    const sk_model_t *ref = t->model_ref;
    uint32_t k;
    uint32_t ia;
    uint32_t n_arm = 1U;
    bool biped = (ref->body == (uint32_t)SK_BODY_BIPED);
    float rec_yaw[TP_COARSE_MAX];
    uint8_t rec_arm[TP_COARSE_MAX];
    float rec_score[TP_COARSE_MAX];
    uint32_t n_rec = 0U;
    b->score = 1.0e30f;
    b->rms = 1.0f;
    b->yaw = 0.0f;
    b->h = 1.0f;
    b->dz = 0.0f;
    b->arm = 0U;
    if (biped && (sk_model_find_segment(ref, "l_upperarm") >= 0) && (sk_model_find_segment(ref, "r_upperarm") >= 0)) {
        n_arm = 3U;
    }
    /* coarse: eight headings from the cloud's principal axis (a standing
     * cloud with arms down need not be widest from left to right), every arm
     * pose, the estimated height */
    for (k = 0U; k < 11U; k++) {
        float yaw = c->yaw + (0.78539816f * (float)k);
        bool use = (k < 8U) || (biped && c->have_feet);
        if (k >= 8U) {
            /* and around the heading the feet give */
            yaw = c->yaw_feet + (0.35f * ((float)k - 9.0f));
        }
        if (yaw_free != NULL) {
            /* held: the free fit's heading and its neighbours only; holding
             * the legs to the template must not turn a striding subject round */
            use = (k >= 8U);
            yaw = *yaw_free + (0.35f * ((float)k - 9.0f));
        }
        if (use) {
            for (ia = 0U; ia < n_arm; ia++) {
                float sc = try_hypothesis(t, c, b, yaw, ia, h0, 0.0f);
                if ((yaw_free == NULL) && (n_rec < TP_COARSE_MAX)) {
                    rec_yaw[n_rec] = yaw;
                    rec_arm[n_rec] = (uint8_t)ia;
                    rec_score[n_rec] = sc;
                    n_rec++;
                }
            }
        }
    }
    if ((yaw_free == NULL) && biped && c->have_feet && (b->score < 1.0e29f)) {
        front_back(t, c, b, h0, rec_yaw, rec_arm, rec_score, n_rec);
    }
    /* fine: scale, height above the floor (which the cylinders of legs and
     * trunk hardly constrain on their own) and heading around the winner */
    if (b->score < 1.0e29f) {
        float h1 = b->h;
        uint32_t iz;
        for (k = 0U; k < 5U; k++) {
            for (iz = 0U; iz < 5U; iz++) {
                if (((k != 2U) || (iz != 2U)) && (!fixed_h || (k == 2U))) {
                    (void)try_hypothesis(t, c, b, b->yaw, b->arm, h1 * fine_scale[k], fine_dz[iz]);
                }
            }
        }
        {
            float yaw1 = b->yaw;
            for (k = 0U; k < 2U; k++) {
                (void)try_hypothesis(t, c, b, yaw1 + fine_yaw[k], b->arm, b->h, b->dz);
            }
        }
        /* polish the winner with a longer ICP */
        t->model = t->iw.best_model;
        t->iw.pose = t->iw.best_pose;
        {
            float rms = 1.0f;
            float score = icp_fit(t, &t->iw.pose, TP_ICP_MAX_ITERS, b->held, &rms);
            if (b->held) {
                score += below_floor(t, c->floor_z);
            }
            if (score < b->score) {
                b->score = score;
                b->rms = rms;
                t->iw.best_pose = t->iw.pose;
            }
        }
    }
}

sk_status_t sk_init_tpose(sk_tracker_t *t, sk_pose_t *pose)
{
    const sk_model_t *ref = t->model_ref;
    tp_cloud_t c;
    tp_best_t b;
    sk_status_t st = SK_OK;
    float h0;
    bool fixed_h = (t->params.height_m > 0.0f);
    b.score = 1.0e30f;
    b.rms = 1.0f;
    cloud_stats(t, &c);
    if (ref->body == (uint32_t)SK_BODY_BIPED) {
        h0 = (c.top_z - c.floor_z) / 0.96f;
    } else {
        h0 = (c.top_z - c.floor_z) / 1.10f;
    }
    if (fixed_h) {
        h0 = t->params.height_m;
    }
    if ((c.n < TP_MIN_POINTS) || !(h0 > 0.05f) || !(h0 < 5.0f)) {
        st = SK_E_CANNOT_INIT;
    }
    if (st == SK_OK) {
        b.held = false;
        tp_search(t, &c, h0, fixed_h, NULL, &b);
        /* the same search held to the template: a standing subject is
         * closer to it than a free fit of two or three markers per limb
         * segment says, so it wins unless the points fit it clearly worse
         * (a subject that is not standing as the template does) */
        if (t->params.init_hold && (b.score < 1.0e29f)) {
            sk_pose_t free_pose = t->iw.best_pose;
            tp_best_t bh;
            bh.held = true;
            tp_search(t, &c, h0, fixed_h, &b.yaw, &bh);
            if ((bh.score < 1.0e29f) && (bh.rms <= (b.rms + TP_HELD_SLACK_M))) {
                b = bh;
            } else {
                t->iw.best_pose = free_pose;
                (void)sk_model_scale(ref, b.h, &t->iw.best_model);
            }
        }
    }
    t->iw.best_rms_m = b.rms;
    if ((st == SK_OK) && (!(b.score < 1.0e29f) || !(b.rms <= t->params.init_max_rms_m))) {
        st = SK_E_CANNOT_INIT;
    }
    if (st == SK_OK) {
        t->model = t->iw.best_model;
        *pose = t->iw.best_pose;
    }
    return st;
}
