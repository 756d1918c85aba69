/*
 * synth_motion.c - truth motion of the synthetic generator.
 *
 * Quadrupeds: a gait engine places hoof targets on the floor (stance hoofs
 * stay where they landed; swing hoofs travel to a landing point predicted
 * under the hip) and a two-link sagittal leg IK with abduction turns them
 * into joint rotations; the trunk is driven by speed, heading (steering
 * between waypoints inside the 3 x 5 m barn) and small gait-locked
 * oscillations; neck and head follow posture targets (normal, grazing,
 * raised, shaking). Bipeds: joint-angle curves per activity, crossfaded, with
 * the root height from floor contact and the horizontal root from anchoring
 * the stance foot. A BVH capture can drive a biped by direction matching.
 * Every rotation passes sk_model_clamp_rotvec, so the model's limits hold.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bvh_read.h"
#include "gait.h"
#include "synth_internal.h"

#define BARN_HX 2.5 /* barn half extents (x 5 m, y 3 m) */
#define BARN_HY 1.5
#define GRAV 9.81

/* Grazing: nose-down trunk pitch (rad) at the root, lumbar and thoracic
 * joints (the spine limits are 15 and 12 deg), and the muzzle height the
 * head aims for (m, for the 0.70 m reference ewe). The pitches are what the
 * fore legs can absorb with the hoofs planted: at 0.08 / 0.10 / 0.10, in
 * grazing bouts of `mixed` recordings (seeds 679, 696), the fore legs ran
 * out of flexion and the IK folded the feet back at the carpus with the
 * hoofs 10-20 cm up. The muzzle ends ~8 cm up either way (the neck at its
 * flexion limit), short of GRAZE_MUZZLE_M. */
#define GRAZE_PITCH_ROOT 0.06
#define GRAZE_PITCH_LUMBAR 0.075
#define GRAZE_PITCH_THORACIC 0.075
#define GRAZE_MUZZLE_M 0.025
#define GRAZE_CARPUS 0.35 /* preferred carpal flexion of the fore cannons, rad */
#define GAIT_BLEND_S 0.5  /* walk <-> trot transition, s */
#define LEG_RATE_MAX 15.0 /* largest leg joint angular speed, rad/s (a trot's swing needs ~10) */
#define SWEEP_MAX 0.30    /* longest stance sweep of a hoof (v x stance time), m x size */
/* Limits of the root height and pitch controllers (m x size, rad). With
 * 0.10 and 0.12 a stance hoof the leg could not reach wound them up: trunk
 * 9 cm down and 7 deg nose-down, the fore feet folded in the air. */
#define DROP_MAX 0.03
#define PITCH_CORR_MAX 0.04

/* ---- small helpers ------------------------------------------------------ */

static double wrap_pi(double a)
{
    while (a > SYNTH_PI) {
        a -= 2.0 * SYNTH_PI;
    }
    while (a < -SYNTH_PI) {
        a += 2.0 * SYNTH_PI;
    }
    return a;
}

/* a cycle fraction difference into [-0.5, 0.5) */
static double wrap_half(double d)
{
    return d - floor(d + 0.5);
}

static double clampd(double v, double lo, double hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

static sk_quat_t qaxis(int axis, double ang)
{
    sk_vec3_t a = sk_vec3(axis == 0 ? 1.0f : 0.0f, axis == 1 ? 1.0f : 0.0f, axis == 2 ? 1.0f : 0.0f);
    return sk_quat_from_axis_angle(a, (float)ang);
}

/* Clamp a local rotation into the segment's limits; adds the excess. */
static sk_quat_t clamp_q(const sk_model_t *m, int seg, sk_quat_t q, double *excess)
{
    sk_vec3_t rv = sk_quat_to_rotvec(q);
    float ex = sk_model_clamp_rotvec(m, (uint32_t)seg, &rv);
    if (excess != NULL) {
        *excess += (double)ex;
    }
    return sk_quat_from_rotvec(rv);
}

static sk_quat_t rv_q(const sk_model_t *m, int seg, double x, double y, double z, double *excess)
{
    sk_vec3_t rv = sk_vec3((float)x, (float)y, (float)z);
    float ex = sk_model_clamp_rotvec(m, (uint32_t)seg, &rv);
    if (excess != NULL) {
        *excess += (double)ex;
    }
    return sk_quat_from_rotvec(rv);
}

/* Filtered noise, unit variance: two cascaded first-order low-passes of
 * white noise. One stage alone is a random walk at the frame rate (its
 * velocity is white noise: at 300 Hz the head jittered by up to 2.5 cm a
 * frame); after the second stage the velocity is bounded by ~3/tau. */
typedef struct {
    double v;
    double w;
} lpn_t;

static double lpn_step(lpn_t *n, synth_rng_t *g, double dt, double tau)
{
    double a = dt / (tau + dt);
    n->v += a * (synth_rng_gauss(g) * sqrt((2.0 - a) / a) - n->v);
    n->w += a * (n->v - n->w);
    return n->w * 1.41421356237;
}

static double approach(double v, double target, double max_step)
{
    if (v < target - max_step) {
        return v + max_step;
    }
    if (v > target + max_step) {
        return v - max_step;
    }
    return target;
}

/* ---- quadruped ---------------------------------------------------------- */

enum { ACT_STAND = 0, ACT_WALK, ACT_TROT, ACT_TURN, ACT_GRAZE, ACT_HEADUP, ACT_SHAKE, ACT_COUNT };

typedef struct {
    int type;
    double dur_s;
} act_t;

#define MAX_ACTS 4096

typedef struct {
    int upper, lower, foot, parent;
    int hoof_joint;
    int fore;
    sk_vec3_t hoof_local;   /* in the foot frame */
    sk_vec3_t neutral_body; /* rest hoof position relative to the root, root frame */
    /* gait state */
    int swing;
    sk_vec3_t planted;
    sk_vec3_t actual;       /* where the hoof really was last frame */
    sk_vec3_t p0;
    double u;
    double dur;
    int prev_in_stance;
    double phase_off;
    double stance_s;
    double ang[3];  /* last IK solution (warm start) */
    double ang_f[3]; /* the previous frame's solution */
    int have_f;
    double max_step; /* largest change of a leg angle in one frame, rad */
    double lead_s;   /* swing: landing lead (half the stance), fixed at lift-off */
    double swing_h;  /* swing: hoof lift, fixed at lift-off */
} leg_t;

/* Gait tables: touchdown offsets (fraction of the cycle) for lf rf lh rh.
 * Lateral-sequence walk (Hildebrand 1965/1989): LH, LF, RH, RF, 25 % apart.
 * Trot: diagonal pairs LF+RH and RF+LH half a cycle apart. */
static const double walk_off[4] = {0.25, 0.75, 0.0, 0.5};
static const double trot_off[4] = {0.5, 0.0, 0.0, 0.5};

typedef struct {
    double freq_hz, duty, speed, swing_h, bob;
} gait_t;

static int build_schedule(int motion_kind, double seconds, synth_rng_t *g, act_t *acts, int *n)
{
    double t = 0.0;
    int k = 0;
    int prev = ACT_STAND;
    while (t < seconds + 1.0 && k < MAX_ACTS) {
        act_t a;
        switch (motion_kind) {
        case ACT_COUNT: { /* mixed: a plausible Markov chain of activities */
            static const int next_of[ACT_COUNT][4] = {
                {ACT_WALK, ACT_GRAZE, ACT_HEADUP, ACT_WALK},   /* after stand */
                {ACT_STAND, ACT_TROT, ACT_TURN, ACT_GRAZE},    /* after walk */
                {ACT_WALK, ACT_WALK, ACT_WALK, ACT_STAND},     /* after trot */
                {ACT_WALK, ACT_STAND, ACT_WALK, ACT_TROT},     /* after turn */
                {ACT_HEADUP, ACT_WALK, ACT_SHAKE, ACT_GRAZE},  /* after graze */
                {ACT_SHAKE, ACT_WALK, ACT_GRAZE, ACT_STAND},   /* after headup */
                {ACT_STAND, ACT_WALK, ACT_GRAZE, ACT_HEADUP}}; /* after shake */
            a.type = k == 0 ? ACT_STAND : next_of[prev][synth_rng_int(g, 4)];
            break;
        }
        case ACT_HEADUP + 100: /* stop-start */
            a.type = (k % 2 == 0) ? ACT_WALK : ACT_STAND;
            break;
        default:
            a.type = motion_kind;
            break;
        }
        switch (a.type) {
        case ACT_STAND: a.dur_s = synth_rng_range(g, 1.5, 4.0); break;
        case ACT_WALK: a.dur_s = synth_rng_range(g, 4.0, 9.0); break;
        case ACT_TROT: a.dur_s = synth_rng_range(g, 2.0, 3.5); break;
        case ACT_TURN: a.dur_s = synth_rng_range(g, 3.0, 6.0); break;
        case ACT_GRAZE: a.dur_s = synth_rng_range(g, 4.0, 8.0); break;
        case ACT_HEADUP: a.dur_s = synth_rng_range(g, 2.0, 4.0); break;
        default: a.dur_s = synth_rng_range(g, 1.0, 2.0); break;
        }
        if (motion_kind != ACT_COUNT && motion_kind != ACT_HEADUP + 100) {
            a.dur_s = seconds + 2.0; /* one activity for the whole recording */
        }
        acts[k++] = a;
        t += a.dur_s;
        prev = a.type;
    }
    *n = k;
    return 0;
}

static sk_vec3_t quat_apply(sk_quat_t q, sk_vec3_t v) { return sk_quat_rotate(q, v); }

/* Box-constrained damped Gauss-Newton on the planar three-joint chain
 * rot(a1)[k + rot(a2)[l + rot(a3) h]] -> (ax, az), foot pitch sum -> pref.
 * Returns the final cost; ang is in/out. */
static double chain_gn(const sk_vec3_t k, const sk_vec3_t l, const sk_vec3_t h, double axp, double azp,
                       double pref, const double lo[3], const double hi[3], const double prior[3], double wp,
                       double ang[3])
{
    const double wf = 0.03 * 0.03; /* 3 cm of hoof error per radian of foot pitch */
    double cost = 0.0;
    int it, i;
    for (it = 0; it < 16; it++) {
        double c1 = cos(ang[0]), s1 = sin(ang[0]);
        double c12 = cos(ang[0] + ang[1]), s12 = sin(ang[0] + ang[1]);
        double c123 = cos(ang[0] + ang[1] + ang[2]), s123 = sin(ang[0] + ang[1] + ang[2]);
        /* rot(a)(x,z) = (c x + s z, -s x + c z) */
        double kx = c1 * (double)k.x + s1 * (double)k.z, kz = -s1 * (double)k.x + c1 * (double)k.z;
        double lx = c12 * (double)l.x + s12 * (double)l.z, lz = -s12 * (double)l.x + c12 * (double)l.z;
        double hx = c123 * (double)h.x + s123 * (double)h.z, hz = -s123 * (double)h.x + c123 * (double)h.z;
        double px = kx + lx + hx, pz = kz + lz + hz;
        double ex = axp - px, ez = azp - pz;
        double ef = pref - (ang[0] + ang[1] + ang[2]);
        const double wr = 1e-5;
        double J[2][3];
        double A[3][3], g[3], d[3];
        int r, c;
        cost = ex * ex + ez * ez + wf * ef * ef;
        for (i = 0; i < 3; i++) {
            cost += wp * (ang[i] - prior[i]) * (ang[i] - prior[i]);
        }
        if (it == 15) {
            break;
        }
        /* d/da of a rotated vector v' is (v'.z, -v'.x) */
        J[0][0] = pz; J[1][0] = -px;
        J[0][1] = lz + hz; J[1][1] = -(lx + hx);
        J[0][2] = hz; J[1][2] = -hx;
        for (r = 0; r < 3; r++) {
            for (c = 0; c < 3; c++) {
                A[r][c] = J[0][r] * J[0][c] + J[1][r] * J[1][c] + wf + (r == c ? wr : 0.0);
            }
            A[r][r] += wp;
            g[r] = J[0][r] * ex + J[1][r] * ez + wf * ef + wp * (prior[r] - ang[r]);
        }
        {
            double det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
                         A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                         A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
            int q;
            if (!(fabs(det) > 1e-18)) {
                break;
            }
            for (q = 0; q < 3; q++) {
                double M[3][3];
                memcpy(M, A, sizeof M);
                for (r = 0; r < 3; r++) {
                    M[r][q] = g[r];
                }
                d[q] = (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
                        M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                        M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0])) / det;
            }
        }
        for (i = 0; i < 3; i++) {
            ang[i] = clampd(ang[i] + clampd(d[i], -0.4, 0.4), lo[i], hi[i]);
        }
    }
    return cost;
}

/* Leg IK: set q[upper], q[lower], q[foot] so that the hoof reaches target,
 * the foot preferring world pitch foot_pitch (about the heading's y axis).
 * Abduction about x points the leg plane at the target; in that plane a
 * box-constrained damped Gauss-Newton on the three flexion angles (planar
 * chain, analytic Jacobian) keeps every angle inside the model's limits. */
static void leg_ik(const sk_model_t *m, leg_t *L, const sk_frames_t *fr, sk_vec3_t target,
                   double heading, double foot_pitch, sk_pose_t *pose, double *excess)
{
    sk_quat_t qp = fr->rot[L->parent];
    sk_vec3_t H = fr->pos_m[L->upper];
    sk_vec3_t k = m->seg[L->lower].offset_m;
    sk_vec3_t l = m->seg[L->foot].offset_m;
    sk_vec3_t h = L->hoof_local;
    sk_vec3_t a = quat_apply(sk_quat_conj(qp), sk_vec3_sub(target, H));
    double y0 = (double)(k.y + l.y + h.y);
    double ab = atan2((double)a.y - y0, -(double)a.z);
    sk_quat_t qab;
    sk_vec3_t ap;
    double ang[3] = {0.0, 0.0, 0.0};
    double lo[3], hi[3];
    double pitch_p;
    double pref;
    int seg3[3];
    int i;
    sk_quat_t qu, ql, qf;
    seg3[0] = L->upper;
    seg3[1] = L->lower;
    seg3[2] = L->foot;
    for (i = 0; i < 3; i++) {
        lo[i] = (double)m->seg[seg3[i]].lim_lo_rad.y;
        hi[i] = (double)m->seg[seg3[i]].lim_hi_rad.y;
    }
    ab = clampd(ab, (double)m->seg[L->upper].lim_lo_rad.x, (double)m->seg[L->upper].lim_hi_rad.x);
    qab = qaxis(0, ab);
    ap = quat_apply(sk_quat_conj(qab), a);
    {
        /* the parent's pitch relative to the heading */
        sk_vec3_t xa = quat_apply(qp, sk_vec3(1.0f, 0.0f, 0.0f));
        double hor = (double)xa.x * cos(heading) + (double)xa.y * sin(heading);
        pitch_p = -atan2((double)xa.z, hor);
    }
    pref = foot_pitch - pitch_p;
    {
        /* starts: last frame's solution, and the rigid leg swung onto the
         * target (a pendulum); keep the better */
        double best = 1e30;
        double cost[2];
        double sol[2][3];
        double st[2][3];
        int si;
        double th_rest = atan2((double)(k.z + l.z + h.z), (double)(k.x + l.x + h.x));
        double th_t = atan2((double)ap.z, (double)ap.x);
        /* warm start from the previous frame's solution (not the previous
         * pass's): two passes a frame otherwise alternate between branches */
        memcpy(st[0], L->have_f ? L->ang_f : L->ang, sizeof st[0]);
        st[1][0] = wrap_pi(th_rest - th_t);
        st[1][1] = 0.0;
        st[1][2] = pref - st[1][0];
        for (si = 0; si < 2; si++) {
            double t3[3];
            double c;
            for (i = 0; i < 3; i++) {
                t3[i] = clampd(st[si][i], lo[i], hi[i]);
            }
            /* a pull towards the previous frame's angles (1 cm of hoof error
             * per radian) keeps the redundant chain on one branch where the
             * target is out of reach */
            c = chain_gn(k, l, h, (double)ap.x, (double)ap.z, pref, lo, hi, L->have_f ? L->ang_f : st[si],
                         L->have_f ? 0.01 * 0.01 : 0.0, t3);
            cost[si] = c;
            memcpy(sol[si], t3, sizeof t3);
        }
        /* keep the warm-started branch unless it clearly fails: switching
         * between two near-equal solutions flips the leg in one frame */
        si = (cost[1] < 0.25 * cost[0] && cost[0] > 2.25e-4) ? 1 : 0;
        best = cost[si];
        memcpy(ang, sol[si], sizeof ang);
        (void)best;
        /* joint speed limit: where the target is out of reach the two
         * starts trade places and the leg flipped in one frame (hoof steps
         * of 10-14 cm at 300 Hz); limited, the change takes several frames */
        if (L->have_f) {
            for (i = 0; i < 3; i++) {
                ang[i] = clampd(ang[i], L->ang_f[i] - L->max_step, L->ang_f[i] + L->max_step);
            }
        }
        memcpy(L->ang, ang, sizeof L->ang);
    }
    qu = clamp_q(m, L->upper, sk_quat_mul(qab, qaxis(1, ang[0])), excess);
    ql = clamp_q(m, L->lower, qaxis(1, ang[1]), excess);
    qf = clamp_q(m, L->foot, qaxis(1, ang[2]), excess);
    pose->q[L->upper] = qu;
    pose->q[L->lower] = ql;
    pose->q[L->foot] = qf;
}

#define HEAD_SCAN 40

/* Muzzle height in the rest stance with the grazing trunk pitch and the
 * given neck and head pitches. */
static double graze_muzzle_z(const sk_model_t *m, int pelvis, int lumbar, int thoracic, int neck, int head, int hj,
                             double neck_pitch, double head_pitch)
{
    sk_vec3_t js[SK_MAX_JOINTS];
    sk_pose_t p2;
    sk_frames_t f2;
    sk_pose_rest(m, &p2);
    p2.q[pelvis] = qaxis(1, GRAZE_PITCH_ROOT);
    p2.q[lumbar] = rv_q(m, lumbar, 0.0, GRAZE_PITCH_LUMBAR, 0.0, NULL);
    p2.q[thoracic] = rv_q(m, thoracic, 0.0, GRAZE_PITCH_THORACIC, 0.0, NULL);
    p2.q[neck] = rv_q(m, neck, 0.0, neck_pitch, 0.0, NULL);
    p2.q[head] = rv_q(m, head, 0.0, head_pitch, 0.0, NULL);
    (void)sk_fk(m, &p2, &f2);
    (void)sk_fk_joints(m, &f2, js);
    return (double)js[hj].z;
}

static int find_seg(const sk_model_t *m, const char *name, char *err, size_t errlen)
{
    int32_t s = sk_model_find_segment(m, name);
    if (s < 0) {
        snprintf(err, errlen, "model %s has no segment '%s' (needed by the quadruped motion)", m->name, name);
    }
    return (int)s;
}

static int quadruped(synth_result_t *out, char *err, size_t errlen)
{
    static const char *const pre[4] = {"lf", "rf", "lh", "rh"};
    const sk_model_t *m = &out->model;
    const double dt = 1.0 / out->rate_hz;
    const double s = (double)m->height_m / 0.70; /* size relative to the reference ewe */
    const double sq = sqrt(s);
    synth_rng_t g;
    act_t *acts;
    int n_acts = 0;
    int ai = 0;
    double act_t0 = 0.0;
    leg_t leg[4];
    int pelvis = 0, lumbar, thoracic, neck, head;
    sk_pose_t pose;
    sk_frames_t fr;
    gait_t gaits[2];
    gait_t gb;              /* walk and trot blended by tw */
    double tw = 0.0;        /* trot weight 0..1, ramped (GAIT_BLEND_S) */
    double fq = 1.0;        /* stride frequency of this frame, Hz */
    double graze_neck = 0.0, graze_head = 0.0;
    double gw = 0.0;        /* grazing weight 0..1 (low-passed) */
    double graze_c = 0.0;   /* head pitch correction holding the muzzle down */
    double graze_head_max = 0.0; /* head pitch of the lowest muzzle */
    int hj_muzzle;
    double x, y, heading, v = 0.0, yaw_rate = 0.0, phase = 0.0;
    double wx, wy;
    double neck_p = 0.0, head_p = 0.0, drop = 0.0, drop_s = 0.0;
    double turn_sign = 1.0;
    double pitch_corr = 0.0;
    double cx_body = 0.0;
    lpn_t n_look = {0.0, 0.0}, n_sway = {0.0, 0.0}, n_sway2 = {0.0, 0.0}, n_tilt = {0.0, 0.0};
    double excess = 0.0;
    double shake_t = 0.0;
    double hd_sx = 0.0, hd_sz = 0.0;
    int kind;
    int i;
    long f;
    double rest_z;

    lumbar = find_seg(m, "lumbar", err, errlen);
    thoracic = find_seg(m, "thoracic", err, errlen);
    neck = find_seg(m, "neck", err, errlen);
    head = find_seg(m, "head", err, errlen);
    if (lumbar < 0 || thoracic < 0 || neck < 0 || head < 0) {
        return -1;
    }
    sk_pose_rest(m, &pose);
    (void)sk_fk(m, &pose, &fr);
    rest_z = (double)pose.root_m.z;
    for (i = 0; i < 4; i++) {
        char nm[SK_NAME_LEN + 8];
        leg_t *L = &leg[i];
        memset(L, 0, sizeof *L);
        snprintf(nm, sizeof nm, "%s_upper", pre[i]);
        L->upper = find_seg(m, nm, err, errlen);
        snprintf(nm, sizeof nm, "%s_lower", pre[i]);
        L->lower = find_seg(m, nm, err, errlen);
        snprintf(nm, sizeof nm, "%s_foot", pre[i]);
        L->foot = find_seg(m, nm, err, errlen);
        if (L->upper < 0 || L->lower < 0 || L->foot < 0) {
            return -1;
        }
        L->parent = (int)m->seg[L->upper].parent;
        L->fore = i < 2;
        snprintf(nm, sizeof nm, "%s_hoof", pre[i]);
        L->hoof_joint = (int)sk_model_find_joint(m, nm);
        L->hoof_local = (L->hoof_joint >= 0 && m->joint[L->hoof_joint].segment == L->foot)
                            ? m->joint[L->hoof_joint].local_m
                            : m->seg[L->foot].end_m;
        L->neutral_body = sk_vec3_sub(sk_frames_point(&fr, (uint32_t)L->foot, L->hoof_local), pose.root_m);
        cx_body += 0.25 * (double)L->neutral_body.x;
    }
    /* x, y below are the body centre (between hips and shoulders): the body
     * turns about it, not about the pelvis */
    for (i = 0; i < 4; i++) {
        leg[i].neutral_body.x -= (float)cx_body;
    }
    /* Grazing posture. The neck base stands ~0.59 m up and neck + head
     * reach ~0.47 m below it, so the fore quarters come down: the trunk
     * pitches nose-down (root, lumbar and thoracic, within their limits;
     * the fore legs flex under it through the leg IK, hoofs planted), the
     * neck goes down to 95 % of its flexion limit and the head pitch is
     * found by bisection so that the muzzle is at GRAZE_MUZZLE_M (x size)
     * in the rest stance; a per-frame correction on the head holds it
     * there against the looking around and the sway. */
    hj_muzzle = (int)sk_model_find_joint(m, "head_end");
    {
        double lo = (double)m->seg[head].lim_lo_rad.y, hi = (double)m->seg[head].lim_hi_rad.y;
        double zbest = 1e9, hbest = hi;
        int it;
        graze_neck = 0.95 * (double)m->seg[neck].lim_hi_rad.y;
        /* the muzzle is lowest with the head near vertical: scan for that
         * pitch, then bisect on the monotonic side below it */
        for (it = 0; it <= 2 * HEAD_SCAN && hj_muzzle >= 0; it++) {
            double hp = lo + (hi - lo) * (double)it / (2.0 * HEAD_SCAN);
            double zm = graze_muzzle_z(m, pelvis, lumbar, thoracic, neck, head, hj_muzzle, graze_neck, hp);
            if (zm < zbest) {
                zbest = zm;
                hbest = hp;
            }
        }
        graze_head_max = hbest;
        hi = hbest;
        for (it = 0; it < 40 && hj_muzzle >= 0; it++) {
            double mid = 0.5 * (lo + hi);
            /* the muzzle descends while the head turns towards vertical */
            if (graze_muzzle_z(m, pelvis, lumbar, thoracic, neck, head, hj_muzzle, graze_neck, mid) >
                GRAZE_MUZZLE_M * s) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        graze_head = 0.5 * (lo + hi);
    }
    gaits[0].freq_hz = 1.0 / sq; /* sheep walk ~1 Hz, duty 0.65 */
    gaits[0].duty = 0.65;
    gaits[0].speed = 0.60 * sq;
    gaits[0].swing_h = 0.05 * s;
    gaits[0].bob = 0.008 * s;
    gaits[1].freq_hz = 2.0 / sq; /* trot ~2 Hz, duty 0.45 */
    gaits[1].duty = 0.45;
    gaits[1].speed = 1.40 * sq;
    gaits[1].swing_h = 0.07 * s;
    gaits[1].bob = 0.015 * s;

    synth_rng_seed(&g, out->params.seed, SYNTH_STREAM_MOTION);
    acts = malloc(sizeof(act_t) * MAX_ACTS);
    if (acts == NULL) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    {
        const char *mo = out->params.motion;
        kind = strcmp(mo, "stand") == 0       ? ACT_STAND
               : strcmp(mo, "walk") == 0      ? ACT_WALK
               : strcmp(mo, "trot") == 0      ? ACT_TROT
               : strcmp(mo, "turn") == 0      ? ACT_TURN
               : strcmp(mo, "graze") == 0     ? ACT_GRAZE
               : strcmp(mo, "headup") == 0    ? ACT_HEADUP
               : strcmp(mo, "headshake") == 0 ? ACT_SHAKE
               : strcmp(mo, "stopstart") == 0 ? ACT_HEADUP + 100
                                              : ACT_COUNT;
    }
    (void)build_schedule(kind, out->params.seconds, &g, acts, &n_acts);
    x = synth_rng_range(&g, -1.0, 1.0);
    y = synth_rng_range(&g, -0.5, 0.5);
    heading = synth_rng_range(&g, -SYNTH_PI, SYNTH_PI);
    wx = synth_rng_range(&g, -BARN_HX + 0.8, BARN_HX - 0.8);
    wy = synth_rng_range(&g, -BARN_HY + 0.7, BARN_HY - 0.7);
    turn_sign = synth_rng_uniform(&g) < 0.5 ? -1.0 : 1.0;
    /* plant the feet under the hips */
    for (i = 0; i < 4; i++) {
        sk_quat_t qh = qaxis(2, heading);
        sk_vec3_t nb = quat_apply(qh, leg[i].neutral_body);
        leg[i].planted = sk_vec3((float)x + nb.x, (float)y + nb.y, 0.0f);
        leg[i].actual = leg[i].planted;
        leg[i].prev_in_stance = 1;
    }

    for (f = 0; f < out->n_frames; f++) {
        double t = (double)f * dt;
        const act_t *a;
        int gi;
        const gait_t *gt;
        double v_target = 0.0;
        double neck_t = 0.0, head_t = 0.0;


        sk_quat_t qh;
        sk_quat_t qroot;
        double bob, roll, pitch_osc, lat, look;
        int active;
        while (ai + 1 < n_acts && t >= act_t0 + acts[ai].dur_s) {
            act_t0 += acts[ai].dur_s;
            ai++;
            if (acts[ai].type == ACT_TURN) {
                turn_sign = -turn_sign;
            }
            if (acts[ai].type == ACT_SHAKE) {
                shake_t = 0.0;
            }
        }
        a = &acts[ai];
        gi = a->type == ACT_TROT ? 1 : 0;
        /* walk <-> trot: the gait parameters and the footfall offsets are
         * ramped over GAIT_BLEND_S; switched in one frame, the landing
         * prediction of a swinging hoof moved by up to 16 cm (v times the
         * change of half the stance time) and the swing height by 2 cm */
        tw = approach(tw, (double)gi, dt / GAIT_BLEND_S);
        gb.freq_hz = gaits[0].freq_hz + tw * (gaits[1].freq_hz - gaits[0].freq_hz);
        gb.duty = gaits[0].duty + tw * (gaits[1].duty - gaits[0].duty);
        gb.speed = gaits[0].speed + tw * (gaits[1].speed - gaits[0].speed);
        gb.swing_h = gaits[0].swing_h + tw * (gaits[1].swing_h - gaits[0].swing_h);
        gb.bob = gaits[0].bob + tw * (gaits[1].bob - gaits[0].bob);
        gt = &gaits[gi];
        switch (a->type) {
        case ACT_WALK: v_target = gt->speed; break;
        case ACT_TURN: v_target = 0.8 * gt->speed; break;
        case ACT_TROT: v_target = gt->speed; break;
        case ACT_GRAZE: neck_t = graze_neck; head_t = graze_head; break;
        case ACT_HEADUP: neck_t = -0.35; head_t = 0.25; break;
        case ACT_SHAKE: neck_t = -0.15; head_t = 0.1; break;
        default: break;
        }
        /* steering: waypoints inside the barn; turning = steady circling */
        {
            double want;
            double dx = wx - x, dy = wy - y;
            double max_rate = (a->type == ACT_TROT ? 20.0 : 16.0) * SYNTH_PI / 180.0;
            if (dx * dx + dy * dy < 0.5 * 0.5 || fabs(x) > BARN_HX + 1.0 || fabs(y) > BARN_HY + 1.0) {
                wx = synth_rng_range(&g, -BARN_HX + 0.8, BARN_HX - 0.8);
                wy = synth_rng_range(&g, -BARN_HY + 0.7, BARN_HY - 0.7);
                dx = wx - x;
                dy = wy - y;
            }
            if (a->type == ACT_TURN) {
                want = turn_sign * 14.0 * SYNTH_PI / 180.0;
            } else {
                double herr = wrap_pi(atan2(dy, dx) - heading);
                want = clampd(1.5 * herr, -max_rate, max_rate);
                v_target *= clampd(cos(herr) + 0.3, 0.35, 1.0);
            }
            if (v < 0.05 && v_target <= 0.0) {
                want = 0.0; /* standing: no pivoting on planted feet */
            }
            yaw_rate = approach(yaw_rate, want, 2.0 * dt);
        }
        v = approach(v, v_target, 0.8 * sq * dt);
        heading = wrap_pi(heading + yaw_rate * dt);
        qh = qaxis(2, heading);
        x += v * cos(heading) * dt;
        y += v * sin(heading) * dt;
        /* stride frequency rises with speed where the stance sweep
         * (v x stance time) would outrun the legs' reach */
        fq = v * gb.duty / (SWEEP_MAX * s);
        fq = fq > gb.freq_hz ? fq : gb.freq_hz;
        phase += fq * dt;
        phase -= floor(phase);
        active = v > 0.03 || v_target > 0.0;


        /* trunk oscillations locked to the gait, scaled by speed */
        {
            double amp = clampd(v / gb.speed, 0.0, 1.0);
            double w = 2.0 * SYNTH_PI * phase;
            bob = gb.bob * amp * 0.5 * (1.0 - cos(2.0 * w));
            roll = 0.03 * amp * sin(w);
            pitch_osc = 0.012 * amp * sin(2.0 * w);
            lat = 0.035 * amp * sin(w) + 0.25 * yaw_rate * 0.5;
        }
        look = 0.25 * lpn_step(&n_look, &g, dt, 1.5);
        /* standing sway */
        {
            double sw = lpn_step(&n_sway, &g, dt, 1.0);
            double sw2 = lpn_step(&n_sway2, &g, dt, 1.3);
            double tl = lpn_step(&n_tilt, &g, dt, 2.0);
            bob += 0.003 * s * sw;
            roll += 0.01 * sw2;
            pitch_osc += 0.01 * tl;
        }
        {
            double tau = a->type == ACT_GRAZE ? 0.6 : 0.4;
            double al = dt / (tau + dt);
            neck_p += al * (neck_t - neck_p);
            head_p += al * (head_t - head_p);
            gw += al * ((a->type == ACT_GRAZE ? 1.0 : 0.0) - gw);
        }
        sk_pose_rest(m, &pose);
        qroot = sk_quat_mul(qh, sk_quat_mul(qaxis(1, pitch_osc + pitch_corr + gw * GRAZE_PITCH_ROOT), qaxis(0, roll)));
        pose.root_m = sk_vec3((float)(x - cx_body * cos(heading)), (float)(y - cx_body * sin(heading)),
                              (float)(rest_z - bob - drop_s));
        pose.q[pelvis] = qroot;
        pose.q[lumbar] = rv_q(m, lumbar, 0.0, -0.5 * pitch_osc + gw * GRAZE_PITCH_LUMBAR, 0.5 * lat, &excess);
        pose.q[thoracic] =
            rv_q(m, thoracic, -0.5 * roll, -0.5 * pitch_osc + gw * GRAZE_PITCH_THORACIC, 0.5 * lat, &excess);
        {
            double sx = 0.0, sz = 0.0;
            if (a->type == ACT_SHAKE) {
                double env = sin(SYNTH_PI * clampd(shake_t / 1.2, 0.0, 1.0));
                sx = 0.45 * env * sin(2.0 * SYNTH_PI * 4.0 * shake_t);
                sz = 0.25 * env * sin(2.0 * SYNTH_PI * 4.0 * shake_t + 0.7);
                shake_t += dt;
            }
            pose.q[neck] = rv_q(m, neck, 0.0, neck_p, look + 0.3 * lat, &excess);
            pose.q[head] = rv_q(m, head, sx, head_p + gw * graze_c, 0.3 * look + sz, &excess);
            hd_sx = sx;
            hd_sz = 0.3 * look + sz;
        }
        (void)sk_fk(m, &pose, &fr);

        /* gait: lift-offs, swings, landings; hoof targets */
        {
            sk_vec3_t target[4];
            double footp[4];
            double need = 0.0;
            int pass;
            int nsw0 = 0;
            for (i = 0; i < 4; i++) {
                nsw0 += leg[i].swing;
            }
            for (i = 0; i < 4; i++) {
                leg_t *L = &leg[i];
                /* trot_off is walk_off shifted by 0 or +0.25 cycle */
                double fp = phase - (walk_off[i] + tw * wrap_half(trot_off[i] - walk_off[i]));
                int in_stance;
                sk_vec3_t hip = fr.pos_m[L->upper];
                double legang;
                fp -= floor(fp);
                in_stance = fp < gb.duty;
                /* lift-off at the phase's stance end, or later while the
                 * phase still says swing: at a start from standing a leg
                 * whose lift-off had just passed otherwise stayed planted
                 * for a whole cycle and was dragged out of reach */
                if (!L->swing && active && !in_stance &&
                    (L->prev_in_stance || (L->stance_s > 0.3 && nsw0 < 2))) {
                    nsw0++;
                    L->swing = 1;
                    L->p0 = L->actual; /* not planted: the leg may not have held it */
                    L->u = 0.0;
                    L->dur = (1.0 - gb.duty) / fq;
                    L->lead_s = 0.5 * gb.duty / fq;
                    L->swing_h = gb.swing_h;
                }
                L->prev_in_stance = in_stance;
                if (L->swing) {
                    /* land where the hip will be at mid-stance */
                    double rem = (1.0 - L->u) * L->dur;
                    double tau = rem + L->lead_s;
                    double hp = heading + yaw_rate * tau;
                    double hm = heading + 0.5 * yaw_rate * tau;
                    sk_quat_t qhp = qaxis(2, hp);
                    sk_vec3_t nb = quat_apply(qhp, L->neutral_body);
                    double px = x + v * cos(hm) * tau + (double)nb.x;
                    double py = y + v * sin(hm) * tau + (double)nb.y;
                    double sm;
                    L->u += dt / L->dur;
                    if (L->u >= 1.0) {
                        L->u = 1.0;
                    }
                    sm = L->u * L->u * (3.0 - 2.0 * L->u);
                    target[i] = sk_vec3((float)((double)L->p0.x + ((px - (double)L->p0.x) * sm)),
                                        (float)((double)L->p0.y + ((py - (double)L->p0.y) * sm)),
                                        (float)((double)L->p0.z * (1.0 - sm) + L->swing_h * sin(SYNTH_PI * L->u)));
                    if (L->u >= 1.0) {
                        L->swing = 0;
                        L->planted = target[i];
                        L->planted.z = 0.0f;
                    }
                } else {
                    target[i] = L->planted;
                }
                /* foot (cannon + pastern): along the leg line in stance,
                 * flexed in swing */
                {
                    sk_vec3_t d = sk_vec3_sub(target[i], hip);
                    double fwd = (double)d.x * cos(heading) + (double)d.y * sin(heading);
                    double hgt = -(double)d.z;
                    double flex = 0.0;
                    legang = atan2(-fwd, hgt > 0.05 ? hgt : 0.05);
                    if (L->swing) {
                        flex = (L->fore ? 0.9 : -0.35) * sin(SYNTH_PI * L->u);
                    }
                    /* grazing: the fore legs fold under the lowered
                     * withers at the carpus (the cannon's preferred pitch
                     * tilts; held upright, the IK left the hoofs pressed
                     * into the floor and the height and pitch controllers
                     * lifted the trunk back up) */
                    if (L->fore) {
                        flex += gw * GRAZE_CARPUS;
                    }
                    footp[i] = 0.6 * legang + flex;
                }
            }
            for (i = 0; i < 4; i++) {
                memcpy(leg[i].ang_f, leg[i].ang, sizeof leg[i].ang_f);
                leg[i].have_f = f > 0;
                leg[i].max_step = LEG_RATE_MAX * dt;
            }
            /* root height: an integrating controller on the stance hoofs'
             * height error keeps them on the floor (two IK passes a frame) */
            for (pass = 0; pass < 2; pass++) {
                double ez = 0.0;
                int ns = 0;
                pose.root_m.z = (float)(rest_z - bob - drop_s);
                (void)sk_fk(m, &pose, &fr);
                for (i = 0; i < 4; i++) {
                    leg_ik(m, &leg[i], &fr, target[i], heading, footp[i], &pose, &excess);
                    out->stance[f * 4 + i] = (unsigned char)(leg[i].swing ? 0 : 1);
                }
                if (pass == 1) {
                    /* a stance hoof the leg cannot hold any more (turning on
                     * the spot, a long stop) is lifted and re-placed: the
                     * animal takes a step instead of sliding */
                    int nsw = 0;
                    (void)sk_fk(m, &pose, &fr);
                    for (i = 0; i < 4; i++) {
                        nsw += leg[i].swing;
                    }
                    for (i = 0; i < 4; i++) {
                        leg_t *L = &leg[i];
                        sk_vec3_t hp = sk_frames_point(&fr, (uint32_t)L->foot, L->hoof_local);
                        L->actual = hp;
                        L->stance_s = L->swing ? 0.0 : L->stance_s + dt;
                        double slip = (double)sk_vec3_dist(hp, L->planted);
                        /* a third leg may lift where the hoof is being
                         * dragged off (a stance held past the leg's reach
                         * at a start from standing): held there, the IK
                         * flipped between two branches every frame */
                        if (!L->swing && L->stance_s > 0.25 &&
                            ((nsw < 2 && slip > 0.012 * s) || (nsw < 3 && slip > 0.03 * s))) {
                            L->swing = 1;
                            L->p0 = hp; /* the step starts where the hoof is */
                            L->u = 0.0;
                            L->dur = (1.0 - gaits[0].duty) / gaits[0].freq_hz * 0.8;
                            L->lead_s = 0.5 * gaits[0].duty / gaits[0].freq_hz;
                            L->swing_h = gaits[0].swing_h;
                            nsw++;
                        }
                    }
                    break;
                }
                (void)sk_fk(m, &pose, &fr);
                {
                    double efo = 0.0, ehi = 0.0;
                    int nfo = 0, nhi = 0;
                    for (i = 0; i < 4; i++) {
                        if (!leg[i].swing) {
                            sk_vec3_t hp = sk_frames_point(&fr, (uint32_t)leg[i].foot, leg[i].hoof_local);
                            double e = clampd((double)hp.z, -0.01 * s, 0.01 * s);
                            ez += e;
                            ns++;
                            if (leg[i].fore) {
                                efo += e;
                                nfo++;
                            } else {
                                ehi += e;
                                nhi++;
                            }
                        }
                    }
                    if (ns > 0) {
                        drop = clampd(drop * (1.0 - dt / 2.0) + clampd(ez / (double)ns, -0.003, 0.003), -0.03 * s, DROP_MAX * s);
                    }
                    if (pass == 0) {
                        /* the root follows the controller through a 30 ms
                         * low-pass: its raw 3 mm steps a frame were pelvis
                         * accelerations of up to 270 m/s^2 at 300 Hz */
                        drop_s += dt / (0.03 + dt) * (drop - drop_s);
                    }
                    if (nfo > 0 && nhi > 0) {
                        double body_l = (double)(leg[0].neutral_body.x - leg[2].neutral_body.x);
                        double dp = (efo / nfo - ehi / nhi) / (body_l > 0.1 ? body_l : 0.1);
                        pitch_corr = clampd(pitch_corr * (1.0 - dt / 2.0) + clampd(dp, -0.003, 0.003), -PITCH_CORR_MAX, PITCH_CORR_MAX);
                        qroot = sk_quat_mul(
                            qh, sk_quat_mul(qaxis(1, pitch_osc + pitch_corr + gw * GRAZE_PITCH_ROOT), qaxis(0, roll)));
                        pose.q[pelvis] = qroot;
                    }
                }
                (void)need;
            }
        }
        if (gw > 1e-3 && hj_muzzle >= 0) {
            /* hold the muzzle at the grass: two secant steps on the head
             * pitch correction, warm-started from the last frame's; after
             * the bout the correction is frozen and fades out with gw */
            int it;
            for (it = 0; it < (a->type == ACT_GRAZE ? 2 : 0); it++) {
                double z0, z1, dz;
                const double h_d = 0.01;
                sk_vec3_t js[SK_MAX_JOINTS];
                pose.q[head] = rv_q(m, head, hd_sx, head_p + gw * graze_c, hd_sz, NULL);
                (void)sk_fk(m, &pose, &fr);
                (void)sk_fk_joints(m, &fr, js);
                z0 = (double)js[hj_muzzle].z;
                pose.q[head] = rv_q(m, head, hd_sx, head_p + gw * (graze_c + h_d), hd_sz, NULL);
                (void)sk_fk(m, &pose, &fr);
                (void)sk_fk_joints(m, &fr, js);
                z1 = (double)js[hj_muzzle].z;
                dz = (z1 - z0) / h_d;
                if (!(fabs(dz) > 1e-4)) {
                    break;
                }
                graze_c = clampd(graze_c - (z0 - GRAZE_MUZZLE_M * s) / dz, -0.6, 0.6);
                /* past the vertical head the muzzle rises again */
                if (head_p + gw * graze_c > graze_head_max) {
                    graze_c = (graze_head_max - head_p) / gw;
                }
                graze_c = clampd(graze_c, -0.6, 0.6);
            }
            pose.q[head] = rv_q(m, head, hd_sx, head_p + gw * graze_c, hd_sz, &excess);
        }
        out->poses[f] = pose;
    }
    free(acts);
    out->stats.joint_limit_excess_rad = excess;
    return 0;
}

/* ---- biped -------------------------------------------------------------- */

enum { HA_TPOSE = 0, HA_APOSE, HA_STAND, HA_WALK, HA_SIT, HA_JUMP, HA_ARMS, HA_COUNT };

typedef struct {
    int pelvis, abdomen, thorax, neck, head;
    int uarm[2], farm[2], hand[2], thigh[2], shank[2], foot[2];
} hseg_t;

/* Local rotation vectors (x, y, z per segment) of one activity at time t
 * into the activity; *flight_m is the ballistic lift of the root. */
static void human_angles(int act, double t, const hseg_t *h, double rv[][3], double *flight_m,
                         double *pelvis_pitch)
{
    int sd;
    double d2r = SYNTH_PI / 180.0;
    *flight_m = 0.0;
    *pelvis_pitch = 0.0;
    for (sd = 0; sd < 2; sd++) {
        double sg = sd == 0 ? 1.0 : -1.0; /* left abducts with +x */
        rv[h->uarm[sd]][0] = sg * 6.0 * d2r;
    }
    switch (act) {
    case HA_TPOSE:
    case HA_APOSE: {
        double ab = (act == HA_TPOSE ? 88.0 : 45.0) * d2r;
        rv[h->uarm[0]][0] = ab;
        rv[h->uarm[1]][0] = -ab;
        rv[h->thigh[0]][0] = 0.06;
        rv[h->thigh[1]][0] = -0.06;
        rv[h->abdomen][1] = 0.01 * sin(2.0 * SYNTH_PI * 0.25 * t);
        break;
    }
    case HA_STAND:
        rv[h->abdomen][1] = 0.02 * sin(2.0 * SYNTH_PI * 0.2 * t);
        rv[h->neck][2] = 0.3 * sin(2.0 * SYNTH_PI * 0.1 * t);
        rv[h->farm[0]][1] = -0.2;
        rv[h->farm[1]][1] = -0.2;
        break;
    case HA_WALK: {
        /* sagittal joint angles after Winter (2009) normative gait curves;
         * stride 1.1 s (cadence ~110 steps/min) */
        const double fr = 0.9;
        for (sd = 0; sd < 2; sd++) {
            double ph = fr * t + (sd == 0 ? 0.0 : 0.5);
            double hip, knee, ank, sh;
            double e1, e2, e3, e4;
            ph -= floor(ph);
            e1 = (ph - 0.15) / 0.07;
            e2 = (ph - 0.72) / 0.11;
            e3 = (ph - 0.62) / 0.06;
            e4 = (ph - 0.40) / 0.12;
            hip = 10.0 + 20.0 * cos(2.0 * SYNTH_PI * (ph - 0.02));
            knee = 4.0 + 15.0 * exp(-e1 * e1) + 55.0 * exp(-e2 * e2);
            ank = -15.0 * exp(-e3 * e3) + 8.0 * exp(-e4 * e4);
            sh = -12.0 * cos(2.0 * SYNTH_PI * ph); /* arm opposite to the leg */
            rv[h->thigh[sd]][1] = -hip * d2r;
            rv[h->shank[sd]][1] = knee * d2r;
            rv[h->foot[sd]][1] = -ank * d2r;
            rv[h->uarm[sd]][1] = -sh * d2r;
            rv[h->farm[sd]][1] = -(18.0 + 8.0 * cos(2.0 * SYNTH_PI * ph)) * d2r;
        }
        rv[h->pelvis][2] = 4.0 * d2r * sin(2.0 * SYNTH_PI * fr * t);
        rv[h->pelvis][0] = 3.0 * d2r * sin(2.0 * SYNTH_PI * fr * t + 1.2);
        rv[h->thorax][2] = -6.0 * d2r * sin(2.0 * SYNTH_PI * fr * t);
        *pelvis_pitch = 4.0 * d2r;
        break;
    }
    case HA_SIT: {
        /* stand 1 s, down 1.6 s, sit 2 s, up 1.6 s, stand 0.8 s (7 s) */
        double c = fmod(t, 7.0);
        double u;
        double lean;
        if (c < 1.0) {
            u = 0.0;
        } else if (c < 2.6) {
            u = (c - 1.0) / 1.6;
        } else if (c < 4.6) {
            u = 1.0;
        } else if (c < 6.2) {
            u = 1.0 - (c - 4.6) / 1.6;
        } else {
            u = 0.0;
        }
        u = u * u * (3.0 - 2.0 * u);
        lean = 35.0 * sin(SYNTH_PI * u) + 5.0 * u;
        for (sd = 0; sd < 2; sd++) {
            rv[h->thigh[sd]][1] = -88.0 * d2r * u;
            rv[h->shank[sd]][1] = 88.0 * d2r * u;
            rv[h->farm[sd]][1] = -25.0 * d2r * u;
            rv[h->uarm[sd]][1] = -20.0 * d2r * u;
        }
        *pelvis_pitch = lean * d2r;
        rv[h->abdomen][1] = 0.2 * lean * d2r;
        break;
    }
    case HA_JUMP:
        /* legs, root, arms and pelvis pitch come from the jump's own
         * timeline (hjump_*); only the forearms are set here */
        rv[h->farm[0]][1] = -20.0 * d2r;
        rv[h->farm[1]][1] = -20.0 * d2r;
        break;
    case HA_ARMS: {
        /* arm swings: alternating flexion and abduction circles */
        double w = 2.0 * SYNTH_PI * 0.5 * t;
        rv[h->uarm[0]][1] = -70.0 * d2r * (0.5 - 0.5 * cos(w));
        rv[h->uarm[1]][1] = -70.0 * d2r * (0.5 - 0.5 * cos(w + SYNTH_PI));
        rv[h->uarm[0]][0] = (10.0 + 60.0 * (0.5 - 0.5 * cos(w * 0.5))) * d2r;
        rv[h->uarm[1]][0] = -(10.0 + 60.0 * (0.5 - 0.5 * cos(w * 0.5 + 1.0))) * d2r;
        rv[h->farm[0]][1] = -(30.0 + 40.0 * (0.5 + 0.5 * sin(w))) * d2r;
        rv[h->farm[1]][1] = -(30.0 + 40.0 * (0.5 + 0.5 * sin(w + 1.0))) * d2r;
        rv[h->thorax][2] = 10.0 * d2r * sin(w * 0.5);
        break;
    }
    default:
        break;
    }
}

/* Wrists that move (--wrist-deg A, 0 = off, the default): each hand flexes
 * and extends by +-A degrees, deviates by +-0.4 A and twists by +-0.27 A
 * against its forearm, and the forearm twists (pronation, supination) by
 * +-0.83 A, as sines of 0.19-0.37 Hz, the two sides out of phase. Real
 * wrists move through every activity; the activities' own angles leave the
 * hands rigid on the forearms, which favours a tracker that assumes so. */
static void wrist_motion(const hseg_t *h, double t, double amp_deg, double rv[][3])
{
    double a = amp_deg * SYNTH_PI / 180.0;
    int sd;
    for (sd = 0; sd < 2; sd++) {
        double ph = (sd == 0) ? 0.0 : 2.1;
        rv[h->hand[sd]][0] += 0.4 * a * sin(2.0 * SYNTH_PI * 0.37 * t + ph + 0.5);
        rv[h->hand[sd]][1] += a * sin(2.0 * SYNTH_PI * 0.29 * t + ph);
        rv[h->hand[sd]][2] += 0.27 * a * sin(2.0 * SYNTH_PI * 0.23 * t + ph + 1.0);
        rv[h->farm[sd]][2] += 0.83 * a * sin(2.0 * SYNTH_PI * 0.19 * t + ph + 2.0);
    }
}

static int hfind(const sk_model_t *m, const char *n, int *dst, char *err, size_t errlen)
{
    *dst = (int)sk_model_find_segment(m, n);
    if (*dst < 0) {
        snprintf(err, errlen, "model %s has no segment '%s' (needed by the biped motion)", m->name, n);
        return -1;
    }
    return 0;
}

static int human_segments(const sk_model_t *m, hseg_t *h, char *err, size_t errlen)
{
    static const char *const sn[2] = {"l", "r"};
    int sd;
    if (hfind(m, "pelvis", &h->pelvis, err, errlen) || hfind(m, "abdomen", &h->abdomen, err, errlen) ||
        hfind(m, "thorax", &h->thorax, err, errlen) || hfind(m, "neck", &h->neck, err, errlen) ||
        hfind(m, "head", &h->head, err, errlen)) {
        return -1;
    }
    for (sd = 0; sd < 2; sd++) {
        char nm[40];
        snprintf(nm, sizeof nm, "%s_upperarm", sn[sd]);
        if (hfind(m, nm, &h->uarm[sd], err, errlen)) return -1;
        snprintf(nm, sizeof nm, "%s_forearm", sn[sd]);
        if (hfind(m, nm, &h->farm[sd], err, errlen)) return -1;
        snprintf(nm, sizeof nm, "%s_hand", sn[sd]);
        if (hfind(m, nm, &h->hand[sd], err, errlen)) return -1;
        snprintf(nm, sizeof nm, "%s_thigh", sn[sd]);
        if (hfind(m, nm, &h->thigh[sd], err, errlen)) return -1;
        snprintf(nm, sizeof nm, "%s_shank", sn[sd]);
        if (hfind(m, nm, &h->shank[sd], err, errlen)) return -1;
        snprintf(nm, sizeof nm, "%s_foot", sn[sd]);
        if (hfind(m, nm, &h->foot[sd], err, errlen)) return -1;
    }
    return 0;
}

/* Contact points of a foot in its frame: toe (bone end) and heel. */
static void foot_contacts(const sk_model_t *m, int foot, sk_vec3_t c[2])
{
    sk_vec3_t e = m->seg[foot].end_m;
    c[0] = e;
    c[1] = sk_vec3(-0.25f * fabsf(e.x), 0.0f, e.z);
}

/* Root placement shared by the biped motions: height from floor contact and
 * the horizontal position from anchoring the lowest (stance) foot point. */
typedef struct {
    int have_prev;
    int anchor_foot;
    int anchor_pt;
    sk_vec3_t anchor_w;
} anchor_t;

static void place_root(const sk_model_t *m, const hseg_t *h, sk_pose_t *pose, double flight,
                       anchor_t *an, int use_anchor, unsigned char *stance)
{
    sk_frames_t fr;
    sk_vec3_t c[2][2];
    double zmin = 1e9;
    int best_f = 0, best_p = 0;
    int sd, k;
    (void)sk_fk(m, pose, &fr);
    for (sd = 0; sd < 2; sd++) {
        sk_vec3_t lc[2];
        foot_contacts(m, h->foot[sd], lc);
        for (k = 0; k < 2; k++) {
            c[sd][k] = sk_frames_point(&fr, (uint32_t)h->foot[sd], lc[k]);
            if ((double)c[sd][k].z < zmin - 1e-6 ||
                ((double)c[sd][k].z < zmin + 0.004 && an->have_prev && sd == an->anchor_foot && k == an->anchor_pt)) {
                if ((double)c[sd][k].z < zmin) {
                    zmin = (double)c[sd][k].z;
                }
                best_f = sd;
                best_p = k;
            }
        }
    }
    pose->root_m.z = (float)((double)pose->root_m.z - zmin + flight);
    for (sd = 0; sd < 2; sd++) {
        double lo = (double)(c[sd][0].z < c[sd][1].z ? c[sd][0].z : c[sd][1].z) - zmin;
        stance[sd] = (unsigned char)(flight <= 0.0 && lo < 0.01);
    }
    if (use_anchor && an->have_prev && best_f == an->anchor_foot && best_p == an->anchor_pt) {
        pose->root_m.x += an->anchor_w.x - c[best_f][best_p].x;
        pose->root_m.y += an->anchor_w.y - c[best_f][best_p].y;
        an->anchor_w = an->anchor_w; /* unchanged: it is planted */
    } else {
        an->anchor_w = c[best_f][best_p];
        an->anchor_foot = best_f;
        an->anchor_pt = best_p;
    }
    an->have_prev = 1;
}

/* ---- human walk: a foot-placement gait ------------------------------------
 * The walk is driven like the sheep: the pelvis follows a smooth path (speed
 * and heading rate-limited), every stance foot stays where it landed (flat,
 * then rolling over the toe in the last 45 % of stance) and a swing foot
 * travels to where the hip will be at 40 % of its next stance. A two-link
 * analytic IK with the knee pointing along the foot turns the ankle targets
 * into hip, knee and ankle rotations (clamped into the model's limits). */

#define HW_FREQ 0.9      /* stride frequency, Hz (cadence ~108 steps/min) */
#define HW_DUTY 0.62     /* stance share of the stride (Winter 2009: ~60 %) */
#define HW_TOE_OFF 0.61  /* foot pitch at toe-off, rad (~35 deg, heel up) */

typedef struct {
    int swing;
    int prev_in;          /* phase said stance in the previous frame */
    double s;             /* stance time / nominal stance duration, capped at 1 */
    sk_vec3_t toe;        /* stance: planted toe point (z = 0) */
    double yaw;           /* stance: foot yaw; swing: current */
    double pitch;         /* current world pitch of the foot (heel up > 0) */
    sk_vec3_t a0;         /* swing start: ankle */
    double yaw0, pitch0;
    double u;             /* swing progress 0..1 */
} hfoot_t;

typedef struct {
    hfoot_t foot[2];
    double px, py;        /* pelvis path (root without the lateral sway) */
    double v;
    double drop;          /* pelvis lowering below standing, m */
    double tw;            /* time into the walk */
    double v_nom, drop_walk, bob;
    int active;           /* the previous frame was a walk frame */
    double rv_last[SK_MAX_SEGMENTS][3]; /* last walk frame's rotation vectors */
    double pp_last;
} hwalk_t;

static sk_quat_t quat_cols(sk_vec3_t xv, sk_vec3_t yv, sk_vec3_t zv)
{
    sk_mat3_t r;
    r.m[0][0] = xv.x; r.m[0][1] = yv.x; r.m[0][2] = zv.x;
    r.m[1][0] = xv.y; r.m[1][1] = yv.y; r.m[1][2] = zv.y;
    r.m[2][0] = xv.z; r.m[2][1] = yv.z; r.m[2][2] = zv.z;
    sk_quat_t q = sk_quat_from_mat3(r);
    (void)sk_quat_normalize(q, &q);
    return q;
}

static sk_quat_t foot_world_q(double yaw, double pitch)
{
    return sk_quat_mul(qaxis(2, yaw), qaxis(1, pitch));
}

/* Ankle position of a foot resting on its toe point with the given yaw and
 * pitch. */
static sk_vec3_t ankle_from_toe(const sk_model_t *m, int foot, sk_vec3_t toe, double yaw, double pitch)
{
    return sk_vec3_sub(toe, sk_quat_rotate(foot_world_q(yaw, pitch), m->seg[foot].end_m));
}

/* Two-link leg IK: thigh, shank and foot of side sd so that the ankle reaches
 * A with the knee pointing along yaw and the foot at world (yaw, pitch). */
static void hleg_ik(const sk_model_t *m, const hseg_t *h, int sd, sk_pose_t *pose, sk_vec3_t A, double yaw,
                    double pitch, double *excess)
{
    sk_frames_t fr;
    int th = h->thigh[sd], sh = h->shank[sd], ft = h->foot[sd];
    double Lt = (double)sk_vec3_norm(m->seg[sh].offset_m);
    double Ls = (double)sk_vec3_norm(m->seg[ft].offset_m);
    sk_vec3_t H, d, u, fw, n, bt, xt, zt, yt;
    sk_quat_t qp, qtw, qsw;
    double D, ca, al, ck, kap;
    (void)sk_fk(m, pose, &fr);
    H = fr.pos_m[th];
    qp = fr.rot[m->seg[th].parent];
    d = sk_vec3_sub(A, H);
    D = (double)sk_vec3_norm(d);
    if (!(D > 1e-6)) {
        return;
    }
    u = sk_vec3_scale(d, (float)(1.0 / D));
    D = clampd(D, 0.35 * (Lt + Ls), 0.9995 * (Lt + Ls));
    fw = sk_vec3((float)cos(yaw), (float)sin(yaw), 0.0f);
    n = sk_vec3_sub(fw, sk_vec3_scale(u, sk_vec3_dot(fw, u)));
    if (sk_vec3_normalize(n, &n) != SK_OK) {
        n = sk_vec3(1.0f, 0.0f, 0.0f);
    }
    ca = clampd((Lt * Lt + D * D - Ls * Ls) / (2.0 * Lt * D), -1.0, 1.0);
    ck = clampd((Lt * Lt + Ls * Ls - D * D) / (2.0 * Lt * Ls), -1.0, 1.0);
    al = acos(ca);
    kap = SYNTH_PI - acos(ck);
    bt = sk_vec3_add(sk_vec3_scale(u, (float)cos(al)), sk_vec3_scale(n, (float)sin(al)));
    xt = sk_vec3_sub(sk_vec3_scale(n, (float)cos(al)), sk_vec3_scale(u, (float)sin(al)));
    zt = sk_vec3_scale(bt, -1.0f);
    yt = sk_vec3_cross(zt, xt);
    qtw = quat_cols(xt, yt, zt);
    pose->q[th] = clamp_q(m, th, sk_quat_mul(sk_quat_conj(qp), qtw), excess);
    pose->q[sh] = clamp_q(m, sh, qaxis(1, kap), excess);
    qsw = sk_quat_mul(sk_quat_mul(qp, pose->q[th]), pose->q[sh]);
    pose->q[ft] = clamp_q(m, ft, sk_quat_mul(sk_quat_conj(qsw), foot_world_q(yaw, pitch)), excess);
}

/* Start a walk from the current pose: both feet planted where they are. */
static void hwalk_begin(const sk_model_t *m, const hseg_t *h, hwalk_t *w, const sk_pose_t *cur)
{
    sk_frames_t fr;
    int sd;
    (void)sk_fk(m, cur, &fr);
    for (sd = 0; sd < 2; sd++) {
        hfoot_t *F = &w->foot[sd];
        double ph = sd == 0 ? 0.0 : 0.5;
        sk_vec3_t xa = sk_quat_rotate(fr.rot[h->foot[sd]], sk_vec3(1.0f, 0.0f, 0.0f));
        memset(F, 0, sizeof *F);
        F->toe = sk_frames_point(&fr, (uint32_t)h->foot[sd], m->seg[h->foot[sd]].end_m);
        F->toe.z = 0.0f;
        F->yaw = atan2((double)xa.y, (double)xa.x);
        F->pitch = 0.0;
        F->prev_in = 1;
        F->s = ph / HW_DUTY;
    }
    w->px = (double)cur->root_m.x;
    w->py = (double)cur->root_m.y;
    w->tw = 0.0;
    w->drop = 0.0;
}

/* One frame of the walk: pelvis path, feet, IK, root height. pose arrives
 * with every non-leg rotation set (pelvis included) and root x, y ignored. */
static void hwalk_step(const sk_model_t *m, const hseg_t *h, hwalk_t *w, sk_pose_t *pose, double dt,
                       double heading, double yaw_rate, double rest_z, double *excess, unsigned char st[2])
{
    const double ts = HW_DUTY / HW_FREQ;          /* stance duration */
    const double tsw = (1.0 - HW_DUTY) / HW_FREQ; /* swing duration */
    double amp = clampd(w->v / w->v_nom, 0.0, 1.0);
    double phl = HW_FREQ * w->tw;
    double lat, bob;
    int sd;
    phl -= floor(phl);
    /* pelvis: lowest in double support (phase 0.06 and 0.56), lateral sway
     * over the stance foot */
    w->drop = approach(w->drop, 0.004 + amp * (w->drop_walk - 0.004), 0.05 * dt);
    bob = amp * w->bob * 0.5 * (1.0 + cos(4.0 * SYNTH_PI * (phl - 0.06)));
    lat = amp * 0.015 * sin(2.0 * SYNTH_PI * (phl - 0.06));
    pose->root_m.x = (float)(w->px - lat * sin(heading));
    pose->root_m.y = (float)(w->py + lat * cos(heading));
    pose->root_m.z = (float)(rest_z - w->drop - bob);
    for (sd = 0; sd < 2; sd++) {
        hfoot_t *F = &w->foot[sd];
        int foot = h->foot[sd];
        double ph = phl + (sd == 0 ? 0.0 : 0.5);
        int in_st;
        sk_vec3_t A;
        ph -= floor(ph);
        in_st = ph < HW_DUTY;
        if (!F->swing && F->prev_in && !in_st && (w->v > 0.08 || amp > 0.2)) {
            F->swing = 1;
            F->u = 0.0;
            F->a0 = ankle_from_toe(m, foot, F->toe, F->yaw, F->pitch);
            F->yaw0 = F->yaw;
            F->pitch0 = F->pitch;
        }
        F->prev_in = in_st;
        if (F->swing) {
            /* land so that the ankle is under the hip at 40 % of stance */
            double rem = (1.0 - F->u) * tsw;
            double tau = rem + 0.4 * ts;
            double hp = heading + yaw_rate * tau;
            double hm = heading + 0.5 * yaw_rate * tau;
            double hy = (double)m->seg[h->thigh[sd]].offset_m.y;
            sk_vec3_t a1 = sk_vec3((float)(w->px + w->v * cos(hm) * tau - hy * sin(hp)),
                                   (float)(w->py + w->v * sin(hm) * tau + hy * cos(hp)),
                                   -m->seg[foot].end_m.z);
            double dy;
            double sm, sp;
            F->u += dt / tsw;
            if (F->u > 1.0) {
                F->u = 1.0;
            }
            sm = F->u * F->u * (3.0 - 2.0 * F->u);
            sp = clampd(F->u / 0.6, 0.0, 1.0);
            sp = sp * sp * (3.0 - 2.0 * sp);
            dy = wrap_pi(hp - F->yaw0);
            F->yaw = F->yaw0 + dy * sm;
            F->pitch = F->pitch0 * (1.0 - sp);
            A = sk_vec3_add(F->a0, sk_vec3_scale(sk_vec3_sub(a1, F->a0), (float)sm));
            A.z += (float)(0.05 * (double)m->height_m / 1.75 * sin(SYNTH_PI * F->u));
            if (F->u >= 1.0) {
                F->swing = 0;
                F->s = 0.0;
                F->pitch = 0.0;
                F->toe = sk_vec3_add(a1, sk_quat_rotate(foot_world_q(F->yaw, 0.0), m->seg[foot].end_m));
                F->toe.z = 0.0f;
                A = ankle_from_toe(m, foot, F->toe, F->yaw, 0.0);
            }
        } else {
            double r;
            F->s = clampd(F->s + dt / ts, 0.0, 1.0);
            r = clampd((F->s - 0.55) / 0.45, 0.0, 1.0);
            F->pitch = HW_TOE_OFF * amp * r * r;
            A = ankle_from_toe(m, foot, F->toe, F->yaw, F->pitch);
        }
        hleg_ik(m, h, sd, pose, A, F->yaw, F->pitch, excess);
        st[sd] = (unsigned char)(F->swing ? 0 : 1);
    }
    w->tw += dt;
}

/* ---- human jump: a countermovement jump on planted feet ------------------
 * The jump is driven like the walk, from the feet up: both toes stay where
 * they stood, the pelvis height follows a designed C1 curve (cubic Hermite
 * pieces: position and velocity continuous at every phase change) and the
 * two-link leg IK (hleg_ik) turns pelvis, toe and foot pitch into hip, knee
 * and ankle rotations. One cycle (HJ_CYCLE s): quiet stand 0.6 s, crouch
 * (countermovement) 0.45 s, push-off at constant acceleration up to the
 * take-off speed v0 with the heels rising, ballistic flight (pelvis a
 * parabola under g, the legs first finishing their extension, then tucking
 * a little, then reaching for the floor so that the toes arrive at zero
 * speed), landing on the toes at -v0 with a constant deceleration into a
 * crouch while the heels come down, recovery to standing. The old
 * angle-curve jump rooted the body on its lowest toe/heel point; the switch
 * between the two at landing was a pelvis step of ~5 m/s in one frame. */

#define HJ_CYCLE 2.6    /* s; mixed recordings give the jump two whole cycles */
#define HJ_NK 12

typedef struct {
    int n;
    double t[HJ_NK], y[HJ_NK], v[HJ_NK];
} hknots_t;

static void hk_add(hknots_t *k, double t, double y, double v)
{
    if (k->n < HJ_NK) {
        k->t[k->n] = t;
        k->y[k->n] = y;
        k->v[k->n] = v;
        k->n++;
    }
}

/* Cubic Hermite through the knots; constant outside them. */
static double hk_eval(const hknots_t *k, double t)
{
    int i;
    if (k->n == 0) {
        return 0.0;
    }
    if (t <= k->t[0]) {
        return k->y[0];
    }
    for (i = 0; i + 1 < k->n; i++) {
        if (t < k->t[i + 1]) {
            double T = k->t[i + 1] - k->t[i];
            double u = (t - k->t[i]) / T;
            double h00 = (1.0 + 2.0 * u) * (1.0 - u) * (1.0 - u), h10 = u * (1.0 - u) * (1.0 - u);
            double h01 = u * u * (3.0 - 2.0 * u), h11 = u * u * (u - 1.0);
            return h00 * k->y[i] + h10 * T * k->v[i] + h01 * k->y[i + 1] + h11 * T * k->v[i + 1];
        }
    }
    return k->y[k->n - 1];
}

typedef struct {
    int active;
    sk_vec3_t toe[2];     /* planted toe points (z = 0) */
    double yaw[2];
    double x0, y0, z_s;   /* standing root */
    double heading;
    double d_cm;          /* countermovement depth */
    double v0;            /* take-off speed */
    double t_to, t_land, t_f, y_to;
    hknots_t z;           /* root height above z_s, outside the flight */
    hknots_t leg;         /* flight: root height minus toe height */
    hknots_t phi;         /* foot pitch (heel up) */
    hknots_t arm;         /* arm swing, -1 back .. 1.5 forward-up */
    hknots_t cr;          /* crouch 0..1: pelvis pitch and hips back */
    double rv_last[SK_MAX_SEGMENTS][3];
    double pp_last;
} hjump_t;

/* Ankle height above a toe on the floor at foot pitch phi. */
static double ankle_h(const sk_model_t *m, int foot, double phi)
{
    sk_vec3_t e = m->seg[foot].end_m;
    return (double)e.x * sin(phi) - (double)e.z * cos(phi);
}

/* Start a jump from the current pose: toes planted where they are. */
static void hjump_begin(const sk_model_t *m, const hseg_t *h, hjump_t *J, const sk_pose_t *cur, double heading,
                        double hs)
{
    const double phi_to = 35.0 * SYNTH_PI / 180.0;
    const double Lleg = (double)(sk_vec3_norm(m->seg[h->shank[0]].offset_m) + sk_vec3_norm(m->seg[h->foot[0]].offset_m));
    sk_frames_t fr;
    double t_q = 0.6, t_b, t_ab, t_rec, t_push, t_a, d_l, eps, tuck, hor;
    int sd;
    (void)sk_fk(m, cur, &fr);
    for (sd = 0; sd < 2; sd++) {
        sk_vec3_t xa = sk_quat_rotate(fr.rot[h->foot[sd]], sk_vec3(1.0f, 0.0f, 0.0f));
        J->toe[sd] = sk_frames_point(&fr, (uint32_t)h->foot[sd], m->seg[h->foot[sd]].end_m);
        J->toe[sd].z = 0.0f;
        J->yaw[sd] = atan2((double)xa.y, (double)xa.x);
    }
    J->x0 = (double)cur->root_m.x;
    J->y0 = (double)cur->root_m.y;
    J->heading = heading;
    /* stand with the knees just off full extension (the IK's reach limit) */
    J->z_s = (double)cur->root_m.z - 0.008 * hs;
    J->d_cm = 0.20 * hs;
    J->v0 = 2.2 * sqrt(hs); /* countermovement jump take-off ~2-2.5 m/s */
    /* take-off: leg at 95 % of its length, heels up phi_to */
    hor = 0.0;
    {
        sk_vec3_t a = ankle_from_toe(m, h->foot[0], J->toe[0], J->yaw[0], phi_to);
        sk_vec3_t hip = sk_vec3_add(cur->root_m, sk_quat_rotate(cur->q[0], m->seg[h->thigh[0]].offset_m));
        double dx = (double)(a.x - hip.x), dy = (double)(a.y - hip.y);
        hor = dx * dx + dy * dy;
    }
    J->y_to = sqrt((0.95 * Lleg) * (0.95 * Lleg) - hor) + ankle_h(m, h->foot[0], phi_to) - J->z_s;
    t_b = t_q + 0.45;
    t_push = 2.0 * (J->d_cm + J->y_to) / J->v0; /* constant acceleration from rest */
    J->t_to = t_b + t_push;
    J->t_f = 2.0 * J->v0 / GRAV;
    J->t_land = J->t_to + J->t_f;
    d_l = 0.15 * hs;
    t_a = 2.0 * (J->y_to + d_l) / J->v0; /* constant deceleration to rest */
    t_ab = J->t_land + t_a;
    t_rec = t_ab + 0.45;
    memset(&J->z, 0, sizeof J->z);
    hk_add(&J->z, 0.0, (double)cur->root_m.z - J->z_s, 0.0); /* from where it stands */
    hk_add(&J->z, t_q, 0.0, 0.0);
    hk_add(&J->z, t_b, -J->d_cm, 0.0);
    hk_add(&J->z, J->t_to, J->y_to, J->v0);
    hk_add(&J->z, J->t_land, J->y_to, -J->v0); /* flight in between: the parabola */
    hk_add(&J->z, t_ab, -d_l, 0.0);
    hk_add(&J->z, t_rec < HJ_CYCLE ? t_rec : HJ_CYCLE, 0.0, 0.0);
    /* flight leg (root minus toe height): extension finishes at constant
     * deceleration within eps, tuck, reach, and shortening at v0 at
     * touchdown so that the toe lands at zero speed */
    eps = 0.025 * hs;
    tuck = 0.06 * hs;
    memset(&J->leg, 0, sizeof J->leg);
    {
        double L0 = J->z_s + J->y_to;
        double t1 = 2.0 * eps / J->v0;
        hk_add(&J->leg, 0.0, L0, J->v0);
        hk_add(&J->leg, t1, L0 + eps, 0.0);
        hk_add(&J->leg, 0.5 * J->t_f, L0 - tuck, 0.0);
        hk_add(&J->leg, J->t_f - t1, L0 + eps, 0.0);
        hk_add(&J->leg, J->t_f, L0, -J->v0);
    }
    memset(&J->phi, 0, sizeof J->phi);
    /* heels a little up in the crouches: the model's ankle dorsiflexes
     * 25 deg at most, a flat foot under a deep crouch needs more */
    hk_add(&J->phi, t_q, 0.0, 0.0);
    hk_add(&J->phi, t_b, 0.2, 0.0);
    hk_add(&J->phi, J->t_to, phi_to, 0.0);
    hk_add(&J->phi, J->t_to + 0.5 * J->t_f, phi_to + 0.15, 0.0);
    hk_add(&J->phi, J->t_land, phi_to, 0.0);
    hk_add(&J->phi, t_ab, 0.15, 0.0);
    hk_add(&J->phi, t_rec < HJ_CYCLE ? t_rec : HJ_CYCLE, 0.0, 0.0);
    memset(&J->arm, 0, sizeof J->arm);
    hk_add(&J->arm, t_q, 0.0, 0.0);
    hk_add(&J->arm, t_b - 0.1, -1.0, 0.0);
    hk_add(&J->arm, J->t_to, 1.5, 0.0);
    hk_add(&J->arm, J->t_land, -0.3, 0.0);
    hk_add(&J->arm, t_rec < HJ_CYCLE ? t_rec : HJ_CYCLE, 0.0, 0.0);
    /* the crouch follows time, not the root height: as a function of the
     * height its onset at landing (u^2 at 2 m/s) shook the hips back and
     * forth at 28 m/s^2 */
    memset(&J->cr, 0, sizeof J->cr);
    hk_add(&J->cr, t_q, 0.0, 0.0);
    hk_add(&J->cr, t_b, 1.0, 0.0);
    hk_add(&J->cr, J->t_to, 0.0, 0.0);
    hk_add(&J->cr, J->t_land, 0.0, 0.0);
    hk_add(&J->cr, t_ab, 0.6, 0.0);
    hk_add(&J->cr, t_rec < HJ_CYCLE ? t_rec : HJ_CYCLE, 0.0, 0.0);
    J->active = 1;
}

/* The jump's root height, toe height, foot pitch, crouch (0..1) and arm
 * swing at time c into the cycle. */
static void hjump_eval(const hjump_t *J, double c, double *zr, double *ht, double *phi, double *cr, double *arm)
{
    if (c > J->t_to && c < J->t_land) {
        double tf = c - J->t_to;
        *zr = J->z_s + J->y_to + J->v0 * tf - 0.5 * GRAV * tf * tf;
        *ht = *zr - hk_eval(&J->leg, tf);
        if (*ht < 0.0) {
            *ht = 0.0;
        }
    } else {
        *zr = J->z_s + hk_eval(&J->z, c);
        *ht = 0.0;
    }
    *phi = hk_eval(&J->phi, c);
    *cr = hk_eval(&J->cr, c);
    *arm = hk_eval(&J->arm, c);
}

/* One frame of the jump: pose arrives with every non-leg rotation set
 * (pelvis included); sets the root and the legs. */
static void hjump_step(const sk_model_t *m, const hseg_t *h, const hjump_t *J, sk_pose_t *pose, double c,
                       double hs, double *excess, unsigned char st[2])
{
    double zr, ht, phi, cr, arm;
    int sd;
    hjump_eval(J, c, &zr, &ht, &phi, &cr, &arm);
    {
        /* the hips go back as the body folds over the feet */
        double back = 0.10 * hs * cr;
        pose->root_m.x = (float)(J->x0 - back * cos(J->heading));
        pose->root_m.y = (float)(J->y0 - back * sin(J->heading));
        pose->root_m.z = (float)zr;
    }
    for (sd = 0; sd < 2; sd++) {
        sk_vec3_t toe = J->toe[sd];
        sk_vec3_t A;
        toe.z = (float)ht;
        A = ankle_from_toe(m, h->foot[sd], toe, J->yaw[sd], phi);
        hleg_ik(m, h, sd, pose, A, J->yaw[sd], phi, excess);
        st[sd] = (unsigned char)(ht < 0.01);
    }
}

static int biped(synth_result_t *out, char *err, size_t errlen)
{
    const sk_model_t *m = &out->model;
    const double dt = 1.0 / out->rate_hz;
    const double hs = (double)m->height_m / 1.75;
    hseg_t h;
    synth_rng_t g;
    int seq[512];
    double dur[512];
    int n_seq = 0;
    double tt = 0.0;
    int si = 0;
    double t0 = 0.0;
    double heading;
    double yaw_rate = 0.0;
    double wx, wy;
    anchor_t an;
    hwalk_t hw;
    hjump_t jp;
    double excess = 0.0;
    double rest_z;
    long f;
    const char *mo = out->params.motion;
    int single;

    if (human_segments(m, &h, err, errlen) != 0) {
        return -1;
    }
    memset(&an, 0, sizeof an);
    memset(&hw, 0, sizeof hw);
    memset(&jp, 0, sizeof jp);
    synth_rng_seed(&g, out->params.seed, SYNTH_STREAM_MOTION);
    single = strcmp(mo, "tpose") == 0   ? HA_TPOSE
             : strcmp(mo, "apose") == 0 ? HA_APOSE
             : strcmp(mo, "stand") == 0 ? HA_STAND
             : strcmp(mo, "walk") == 0  ? HA_WALK
             : strcmp(mo, "sit") == 0   ? HA_SIT
             : strcmp(mo, "jump") == 0  ? HA_JUMP
             : strcmp(mo, "arms") == 0  ? HA_ARMS
                                        : -1;
    if (single >= 0) {
        seq[0] = single;
        dur[0] = out->params.seconds + 1.0;
        n_seq = 1;
    } else {
        static const int order[] = {HA_TPOSE, HA_STAND, HA_WALK, HA_STAND, HA_SIT, HA_ARMS,
                                    HA_WALK,  HA_JUMP,  HA_APOSE, HA_WALK, HA_STAND};
        while (tt < out->params.seconds + 1.0 && n_seq < 512) {
            int a = n_seq < (int)(sizeof order / sizeof order[0]) ? order[n_seq] : 1 + synth_rng_int(&g, HA_COUNT - 1);
            double d;
            switch (a) {
            case HA_WALK: d = synth_rng_range(&g, 5.0, 9.0); break;
            case HA_SIT: d = 7.0; break;
            case HA_JUMP: d = 2.0 * HJ_CYCLE; break; /* whole jump cycles */
            case HA_ARMS: d = synth_rng_range(&g, 3.0, 6.0); break;
            default: d = synth_rng_range(&g, 1.5, 3.0); break;
            }
            seq[n_seq] = a;
            dur[n_seq] = d;
            n_seq++;
            tt += d;
        }
    }
    heading = synth_rng_range(&g, -SYNTH_PI, SYNTH_PI);
    wx = synth_rng_range(&g, -BARN_HX + 1.0, BARN_HX - 1.0);
    wy = synth_rng_range(&g, -BARN_HY + 0.7, BARN_HY - 0.7);
    {
        sk_pose_t rest;
        sk_pose_rest(m, &rest);
        rest_z = (double)rest.root_m.z;
        out->poses[0].root_m = sk_vec3(synth_rng_range(&g, -1.0, 1.0) > 0 ? 0.5f : -0.5f, 0.0f, rest.root_m.z);
        out->poses[0].q[0] = qaxis(2, heading);
    }
    /* walk geometry: speed ~1.0 m/s scaled by dynamic similarity; pelvis
     * low enough that the leading leg reaches its heel strike */
    {
        double L = (double)(sk_vec3_norm(m->seg[h.shank[0]].offset_m) + sk_vec3_norm(m->seg[h.foot[0]].offset_m));
        double a, hlow, hhigh;
        hw.v_nom = 1.0 * sqrt(hs);
        a = hw.v_nom * HW_DUTY / HW_FREQ * 0.4;
        hlow = sqrt((0.985 * L) * (0.985 * L) - a * a);
        hhigh = hlow + 0.035 * hs;
        if (hhigh > 0.985 * L) {
            hhigh = 0.985 * L;
        }
        hw.bob = hhigh - hlow;
        hw.drop_walk = L - hhigh;
    }
    for (f = 0; f < out->n_frames; f++) {
        double t = (double)f * dt;
        double rv[SK_MAX_SEGMENTS][3];
        double rv2[SK_MAX_SEGMENTS][3];
        double fl = 0.0, fl2 = 0.0, pp = 0.0, pp2 = 0.0;
        double blend = 1.0;
        sk_pose_t pose;
        sk_pose_t prevp;
        uint32_t sgi;
        int act;
        int c;
        while (si + 1 < n_seq && t >= t0 + dur[si]) {
            t0 += dur[si];
            si++;
        }
        act = seq[si];
        prevp = f > 0 ? out->poses[f - 1] : out->poses[0];
        memset(rv, 0, sizeof rv);
        human_angles(act, t - t0, &h, rv, &fl, &pp);
        if (act == HA_WALK) {
            /* the walk's oscillations grow with speed out of standing */
            double amp = clampd(hw.v / hw.v_nom, 0.0, 1.0);
            double fl3 = 0.0, pp3 = 0.0;
            memset(rv2, 0, sizeof rv2);
            human_angles(HA_STAND, t - t0, &h, rv2, &fl3, &pp3);
            for (sgi = 0; sgi < m->n_segments; sgi++) {
                for (c = 0; c < 3; c++) {
                    rv[sgi][c] = amp * rv[sgi][c] + (1.0 - amp) * rv2[sgi][c];
                }
            }
            pp = amp * pp + (1.0 - amp) * pp3;
        }
        if (act == HA_JUMP) {
            double d2r = SYNTH_PI / 180.0;
            double zr, ht, phi, cr, arm;
            if (!jp.active) {
                sk_pose_t b = prevp;
                if (f == 0) {
                    sk_pose_rest(m, &b);
                    b.root_m = out->poses[0].root_m;
                    b.q[0] = out->poses[0].q[0];
                }
                hjump_begin(m, &h, &jp, &b, heading, hs);
            }
            if (t - t0 >= HJ_CYCLE) {
                jp.z.y[0] = 0.0; /* later cycles start from the standing height */
            }
            hjump_eval(&jp, fmod(t - t0, HJ_CYCLE), &zr, &ht, &phi, &cr, &arm);
            rv[h.uarm[0]][1] = -40.0 * d2r * arm;
            rv[h.uarm[1]][1] = -40.0 * d2r * arm;
            pp = 40.0 * d2r * cr;
        }
        if (si > 0 && t - t0 < 0.6) { /* crossfade from the previous activity */
            memset(rv2, 0, sizeof rv2);
            if (seq[si - 1] == HA_WALK) {
                memcpy(rv2, hw.rv_last, sizeof rv2);
                pp2 = hw.pp_last;
            } else if (seq[si - 1] == HA_JUMP) {
                memcpy(rv2, jp.rv_last, sizeof rv2);
                pp2 = jp.pp_last;
            } else {
                human_angles(seq[si - 1], t - (t0 - dur[si - 1]), &h, rv2, &fl2, &pp2);
            }
            blend = (t - t0) / 0.6;
            blend = blend * blend * (3.0 - 2.0 * blend);
            for (sgi = 0; sgi < m->n_segments; sgi++) {
                for (c = 0; c < 3; c++) {
                    rv[sgi][c] = blend * rv[sgi][c] + (1.0 - blend) * rv2[sgi][c];
                }
            }
            fl = blend * fl + (1.0 - blend) * fl2;
            pp = blend * pp + (1.0 - blend) * pp2;
        }
        if (act == HA_WALK) {
            double vt = hw.v_nom;
            double want = 0.0;
            double dx, dy, herr;
            if (!hw.active) {
                hwalk_begin(m, &h, &hw, &prevp);
            }
            dx = wx - hw.px;
            dy = wy - hw.py;
            if (dx * dx + dy * dy < 0.6 * 0.6) {
                wx = synth_rng_range(&g, -BARN_HX + 1.0, BARN_HX - 1.0);
                wy = synth_rng_range(&g, -BARN_HY + 0.7, BARN_HY - 0.7);
                dx = wx - hw.px;
                dy = wy - hw.py;
            }
            herr = wrap_pi(atan2(dy, dx) - heading);
            vt *= clampd(cos(herr) + 0.3, 0.35, 1.0);
            if (single < 0 && t - t0 > dur[si] - 1.8) {
                vt = 0.0; /* mixed: come to a stop before the next activity */
            }
            if (vt > 0.0) {
                want = clampd(1.2 * herr, -0.7, 0.7);
            }
            yaw_rate = approach(yaw_rate, want, 2.0 * dt);
            hw.v = approach(hw.v, vt, 0.8 * dt);
        } else {
            yaw_rate = approach(yaw_rate, 0.0, 2.0 * dt);
        }
        heading = wrap_pi(heading + yaw_rate * dt);
        if (out->params.wrist_deg > 0.0) {
            wrist_motion(&h, t, out->params.wrist_deg, rv);
        }
        sk_pose_rest(m, &pose);
        pose.root_m.x = prevp.root_m.x;
        pose.root_m.y = prevp.root_m.y;
        for (sgi = 1; sgi < m->n_segments; sgi++) {
            pose.q[sgi] = rv_q(m, (int)sgi, rv[sgi][0], rv[sgi][1], rv[sgi][2], &excess);
        }
        pose.q[0] = sk_quat_mul(qaxis(2, heading + rv[0][2]),
                                sk_quat_mul(qaxis(1, pp + rv[0][1]), qaxis(0, rv[0][0])));
        /* the trunk counter-rotates so that the thorax stays near upright */
        pose.q[h.abdomen] = sk_quat_mul(rv_q(m, h.abdomen, 0.0, -0.6 * pp, 0.0, &excess), pose.q[h.abdomen]);
        pose.q[h.abdomen] = clamp_q(m, h.abdomen, pose.q[h.abdomen], &excess);
        if (act == HA_WALK) {
            unsigned char st[2];
            hw.px += hw.v * cos(heading) * dt;
            hw.py += hw.v * sin(heading) * dt;
            hwalk_step(m, &h, &hw, &pose, dt, heading, yaw_rate, rest_z, &excess, st);
            out->stance[f * 4] = st[0];
            out->stance[f * 4 + 1] = st[1];
            for (sgi = 1; sgi < m->n_segments; sgi++) {
                sk_vec3_t r3 = sk_quat_to_rotvec(pose.q[sgi]);
                hw.rv_last[sgi][0] = (double)r3.x;
                hw.rv_last[sgi][1] = (double)r3.y;
                hw.rv_last[sgi][2] = (double)r3.z;
            }
            memcpy(hw.rv_last[0], rv[0], sizeof hw.rv_last[0]);
            hw.pp_last = pp;
            hw.active = 1;
            jp.active = 0;
            an.have_prev = 0; /* re-anchor on the planted foot after the walk */
        } else if (act == HA_JUMP) {
            unsigned char st[2];
            sk_quat_t qrv[SK_MAX_SEGMENTS];
            hw.active = 0;
            memcpy(qrv, pose.q, sizeof qrv);
            hjump_step(m, &h, &jp, &pose, fmod(t - t0, HJ_CYCLE), hs, &excess, st);
            if (blend < 1.0) {
                /* crossfade: the legs come from the previous activity's
                 * angles into the IK's (the jump starts standing still) */
                int sd;
                for (sd = 0; sd < 2; sd++) {
                    const int ls[3] = {h.thigh[sd], h.shank[sd], h.foot[sd]};
                    int q;
                    for (q = 0; q < 3; q++) {
                        sk_quat_t a = qrv[ls[q]], b = pose.q[ls[q]];
                        float dp = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
                        float sg = dp < 0.0f ? -1.0f : 1.0f;
                        sk_quat_t r;
                        r.w = (float)((1.0 - blend) * (double)a.w + blend * (double)(sg * b.w));
                        r.x = (float)((1.0 - blend) * (double)a.x + blend * (double)(sg * b.x));
                        r.y = (float)((1.0 - blend) * (double)a.y + blend * (double)(sg * b.y));
                        r.z = (float)((1.0 - blend) * (double)a.z + blend * (double)(sg * b.z));
                        (void)sk_quat_normalize(r, &r);
                        pose.q[ls[q]] = clamp_q(m, ls[q], r, &excess);
                    }
                }
            }
            out->stance[f * 4] = st[0];
            out->stance[f * 4 + 1] = st[1];
            for (sgi = 1; sgi < m->n_segments; sgi++) {
                sk_vec3_t r3 = sk_quat_to_rotvec(pose.q[sgi]);
                jp.rv_last[sgi][0] = (double)r3.x;
                jp.rv_last[sgi][1] = (double)r3.y;
                jp.rv_last[sgi][2] = (double)r3.z;
            }
            memcpy(jp.rv_last[0], rv[0], sizeof jp.rv_last[0]);
            jp.pp_last = pp;
            an.have_prev = 0;
        } else {
            unsigned char st[2];
            hw.active = 0;
            jp.active = 0;
            place_root(m, &h, &pose, fl, &an, 1, st);
            out->stance[f * 4] = st[0];
            out->stance[f * 4 + 1] = st[1];
        }
        out->poses[f] = pose;
    }
    out->stats.joint_limit_excess_rad = excess;
    return 0;
}

/* ---- BVH-driven biped ----------------------------------------------------- */

static int bvh_pick(const bvhr_t *b, const char *const *names)
{
    for (; *names != NULL; names++) {
        int j = bvhr_find(b, *names);
        if (j >= 0) {
            return j;
        }
    }
    return -1;
}

static sk_quat_t frame_quat(sk_vec3_t lat, sk_vec3_t up)
{
    sk_vec3_t yv, zv, xv;
    sk_mat3_t r;
    (void)sk_vec3_normalize(lat, &yv);
    zv = sk_vec3_sub(up, sk_vec3_scale(yv, sk_vec3_dot(up, yv)));
    (void)sk_vec3_normalize(zv, &zv);
    xv = sk_vec3_cross(yv, zv);
    r.m[0][0] = xv.x; r.m[0][1] = yv.x; r.m[0][2] = zv.x;
    r.m[1][0] = xv.y; r.m[1][1] = yv.y; r.m[1][2] = zv.y;
    r.m[2][0] = xv.z; r.m[2][1] = yv.z; r.m[2][2] = zv.z;
    return sk_quat_from_mat3(r);
}

#define BVH_LOWPASS_HZ 8.0 /* capture smoothing before retargeting */

/* Indices of the per-frame vectors the retargeting reads (bvh_vectors). */
enum {
    BV_LHIP = 0, BV_RHIP, BV_LKNEE, BV_RKNEE, BV_LANK, BV_RANK, BV_LTOE, BV_RTOE, BV_BACK, BV_CHEST, BV_NECK,
    BV_HEAD, BV_HEADEND, BV_LSH, BV_RSH, BV_LEL, BV_REL, BV_LWR, BV_RWR, BV_LFI, BV_RFI, BV_HIPS,
    BV_NJ, /* joint positions above, reference directions below */
    BV_PELVIS_UP = BV_NJ, BV_PELVIS_FWD, BV_CHEST_FWD, BV_NECK_FWD, BV_HEAD_FWD, BV_LTH_FWD, BV_RTH_FWD,
    BV_LUA_FWD, BV_RUA_FWD, BV_N
};

/* File axes (Y up, x the subject's left, z forward in the rest pose) to the
 * world (x forward, y left, z up): a cyclic permutation, a proper rotation. */
static sk_vec3_t bvh_conv(const double v[3], double sc)
{
    return sk_vec3((float)(v[2] * sc), (float)(v[0] * sc), (float)(v[1] * sc));
}

/* Direction d (file axes) rotated by joint j's world rotation, converted. */
static sk_vec3_t bvh_dir(const double *rot, int j, double dx, double dy, double dz)
{
    const double *r = rot + 9 * j;
    double v[3];
    v[0] = r[0] * dx + r[1] * dy + r[2] * dz;
    v[1] = r[3] * dx + r[4] * dy + r[5] * dz;
    v[2] = r[6] * dx + r[7] * dy + r[8] * dz;
    return bvh_conv(v, 1.0);
}

/* Component of r perpendicular to the unit vector u. */
static sk_vec3_t perp(sk_vec3_t r, sk_vec3_t u)
{
    return sk_vec3_sub(r, sk_vec3_scale(u, sk_vec3_dot(r, u)));
}

/* Orthonormal frame (columns) from a primary direction b and a secondary r
 * (its part perpendicular to b). 0, or -1 when degenerate. */
static int two_vec_frame(sk_vec3_t b, sk_vec3_t r, double f[3][3])
{
    double e1[3], e2[3], n1, n2, d;
    int i;
    e1[0] = (double)b.x; e1[1] = (double)b.y; e1[2] = (double)b.z;
    n1 = sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
    if (!(n1 > 1e-9)) {
        return -1;
    }
    for (i = 0; i < 3; i++) {
        e1[i] /= n1;
    }
    e2[0] = (double)r.x; e2[1] = (double)r.y; e2[2] = (double)r.z;
    d = e2[0] * e1[0] + e2[1] * e1[1] + e2[2] * e1[2];
    for (i = 0; i < 3; i++) {
        e2[i] -= d * e1[i];
    }
    n2 = sqrt(e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2]);
    if (!(n2 > 1e-6)) {
        return -1;
    }
    for (i = 0; i < 3; i++) {
        e2[i] /= n2;
        f[i][0] = e1[i];
        f[i][1] = e2[i];
    }
    f[0][2] = e1[1] * e2[2] - e1[2] * e2[1];
    f[1][2] = e1[2] * e2[0] - e1[0] * e2[2];
    f[2][2] = e1[0] * e2[1] - e1[1] * e2[0];
    return 0;
}

/* World rotation taking the rest (b0, r0) onto the target (b1, r1): b0 maps
 * exactly onto b1's direction, r0 as near r1 as that allows. 0 / -1. */
static int two_vec_rot(sk_vec3_t b0, sk_vec3_t r0, sk_vec3_t b1, sk_vec3_t r1, sk_quat_t *q)
{
    double f0[3][3], f1[3][3];
    sk_mat3_t m;
    int i, j;
    if (two_vec_frame(b0, r0, f0) != 0 || two_vec_frame(b1, r1, f1) != 0) {
        return -1;
    }
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            m.m[i][j] = (float)(f1[i][0] * f0[j][0] + f1[i][1] * f0[j][1] + f1[i][2] * f0[j][2]);
        }
    }
    *q = sk_quat_from_mat3(m);
    (void)sk_quat_normalize(*q, q);
    return 0;
}

/* The vectors of one BVH frame: joint positions (world axes, scaled by sc)
 * and the reference directions that fix each segment's twist. */
static void bvh_vectors(const bvhr_t *b, long f, const int *J, double sc, double *pos, double *rot, sk_vec3_t *V)
{
    int i;
    bvhr_pose(b, f, pos, rot);
    for (i = 0; i < BV_NJ; i++) {
        V[i] = bvh_conv(pos + 3 * J[i], sc);
    }
    /* the rest pose of the capture stands upright facing file +z; a joint's
     * rotation carries that forward (and up) with the bones it moves */
    V[BV_PELVIS_UP] = bvh_dir(rot, J[BV_HIPS], 0.0, 1.0, 0.0);
    V[BV_PELVIS_FWD] = bvh_dir(rot, J[BV_HIPS], 0.0, 0.0, 1.0);
    V[BV_CHEST_FWD] = bvh_dir(rot, J[BV_CHEST], 0.0, 0.0, 1.0);
    V[BV_NECK_FWD] = bvh_dir(rot, J[BV_NECK], 0.0, 0.0, 1.0);
    V[BV_HEAD_FWD] = bvh_dir(rot, J[BV_HEAD], 0.0, 0.0, 1.0);
    V[BV_LTH_FWD] = bvh_dir(rot, J[BV_LHIP], 0.0, 0.0, 1.0);
    V[BV_RTH_FWD] = bvh_dir(rot, J[BV_RHIP], 0.0, 0.0, 1.0);
    V[BV_LUA_FWD] = bvh_dir(rot, J[BV_LSH], 0.0, 0.0, 1.0);
    V[BV_RUA_FWD] = bvh_dir(rot, J[BV_RSH], 0.0, 0.0, 1.0);
}

/* Set segment s so that its rest bone (end_m) points along bone and its
 * rest reference ref0 (segment frame) turns towards ref (world); the parent
 * is already placed (W[parent]). Clamped into the limits; W[s] updated. */
static void bvh_set_seg(const sk_model_t *m, int s, sk_vec3_t bone, sk_vec3_t ref, sk_vec3_t ref0, sk_pose_t *pose,
                        sk_quat_t *W, double *excess)
{
    int par = (int)m->seg[s].parent;
    sk_quat_t Wt;
    if (two_vec_rot(m->seg[s].end_m, ref0, bone, ref, &Wt) != 0) {
        /* no usable twist reference: the shortest turn from the parent's */
        sk_vec3_t d0 = sk_quat_rotate(W[par], m->seg[s].end_m);
        Wt = sk_quat_mul(sk_quat_from_to(d0, bone), W[par]);
    }
    pose->q[s] = clamp_q(m, s, sk_quat_mul(sk_quat_conj(W[par]), Wt), excess);
    (void)sk_quat_normalize(sk_quat_mul(W[par], pose->q[s]), &W[s]);
}

/* Twist reference of a thigh or upper arm: the direction its distal joint
 * bends towards (sg = -1 for the knee, which flexes backwards, +1 for the
 * elbow), strong when bent, with the capture's own segment forward as the
 * fallback when the limb is straight. */
static sk_vec3_t limb_ref(sk_vec3_t a, sk_vec3_t b, sk_vec3_t c, sk_vec3_t fwd, float sg)
{
    sk_vec3_t u, v, r;
    if (sk_vec3_normalize(sk_vec3_sub(b, a), &u) != SK_OK || sk_vec3_normalize(sk_vec3_sub(c, b), &v) != SK_OK) {
        return fwd;
    }
    r = sk_vec3_add(sk_vec3_scale(perp(v, u), 4.0f * sg), perp(fwd, u));
    return r;
}

/* Zero-lag low-pass of one channel (stride apart, n samples): a
 * second-order Butterworth run forwards and backwards (4th order, no phase
 * shift), started at rest on the end samples. Optical captures carry
 * millimetre jitter that differentiates into pelvis accelerations of
 * 50 m/s^2 at 120 Hz (CMU 131_01); 6-8 Hz is the usual cut-off for gait
 * kinematics (Winter 2009, ch. 2). */
static void lowpass_zero_lag(float *x, long n, long stride, double fc_hz, double rate_hz)
{
    double k = tan(SYNTH_PI * fc_hz / rate_hz);
    double q = 1.0 / sqrt(2.0);
    double norm = 1.0 / (1.0 + k / q + k * k);
    double b0 = k * k * norm, b1 = 2.0 * b0, b2 = b0;
    double a1 = 2.0 * (k * k - 1.0) * norm, a2 = (1.0 - k / q + k * k) * norm;
    int pass;
    if (n < 4 || !(fc_hz < 0.45 * rate_hz)) {
        return;
    }
    for (pass = 0; pass < 2; pass++) {
        long i0 = pass == 0 ? 0 : n - 1;
        long di = pass == 0 ? 1 : -1;
        double x1 = (double)x[i0 * stride], x2 = x1, y1 = x1, y2 = x1;
        long c, i;
        for (c = 0; c < n; c++) {
            double xi, yi;
            i = i0 + c * di;
            xi = (double)x[i * stride];
            yi = b0 * xi + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
            x2 = x1;
            x1 = xi;
            y2 = y1;
            y1 = yi;
            x[i * stride] = (float)yi;
        }
    }
}

static int bvh_driven(synth_result_t *out, char *err, size_t errlen)
{
    /* candidate names: CMU (Vicon BVH export) and CMU-as-in-131_01 */
    static const char *const n_lhip[] = {"LeftUpLeg", "LeftHip", NULL};
    static const char *const n_rhip[] = {"RightUpLeg", "RightHip", NULL};
    static const char *const n_lknee[] = {"LeftLeg", "LeftKnee", NULL};
    static const char *const n_rknee[] = {"RightLeg", "RightKnee", NULL};
    static const char *const n_lank[] = {"LeftFoot", "LeftAnkle", NULL};
    static const char *const n_rank[] = {"RightFoot", "RightAnkle", NULL};
    static const char *const n_ltoe[] = {"LeftToeBase", "LeftToe", NULL};
    static const char *const n_rtoe[] = {"RightToeBase", "RightToe", NULL};
    static const char *const n_back[] = {"LowerBack", "lowerback", "Spine", NULL};
    static const char *const n_chest[] = {"Spine1", "Chest2", "Chest", NULL};
    static const char *const n_neck[] = {"Neck", "lowerneck", NULL};
    static const char *const n_head[] = {"Head", NULL};
    static const char *const n_headend[] = {"Head_End", NULL};
    static const char *const n_lsh[] = {"LeftArm", "LeftShoulder", NULL};
    static const char *const n_rsh[] = {"RightArm", "RightShoulder", NULL};
    static const char *const n_lel[] = {"LeftForeArm", "LeftElbow", NULL};
    static const char *const n_rel[] = {"RightForeArm", "RightElbow", NULL};
    static const char *const n_lwr[] = {"LeftHand", "LeftWrist", NULL};
    static const char *const n_rwr[] = {"RightHand", "RightWrist", NULL};
    static const char *const n_lfi[] = {"LeftFingerBase", "LFingers", "lhand", NULL};
    static const char *const n_rfi[] = {"RightFingerBase", "RFingers", "rhand", NULL};
    static const char *const n_hips[] = {"Hips", NULL};
    static const char *const *const names[BV_NJ] = {
        n_lhip, n_rhip, n_lknee, n_rknee, n_lank, n_rank, n_ltoe, n_rtoe, n_back, n_chest, n_neck,
        n_head, n_headend, n_lsh, n_rsh, n_lel, n_rel, n_lwr, n_rwr, n_lfi, n_rfi, n_hips};
    const sk_model_t *m = &out->model;
    const sk_vec3_t ex = sk_vec3(1.0f, 0.0f, 0.0f), ey = sk_vec3(0.0f, 1.0f, 0.0f);
    hseg_t h;
    bvhr_t b;
    int J[BV_NJ];
    double *pos = NULL, *rot = NULL;
    sk_vec3_t *V = NULL; /* n_frames * BV_N */
    double sc, legm, legb;
    double excess = 0.0;
    long f;
    int i;
    double zmin = 1e9;
    double cx = 0.0, cy = 0.0;

    if (human_segments(m, &h, err, errlen) != 0) {
        return -1;
    }
    if (bvhr_read(out->params.motion_bvh, &b, err, errlen) != 0) {
        return -1;
    }
    for (i = 0; i < BV_NJ; i++) {
        J[i] = bvh_pick(&b, names[i]);
        if (J[i] < 0) {
            snprintf(err, errlen, "%s: BVH lacks joint '%s' (or an alias) the human mapping needs",
                     out->params.motion_bvh, names[i][0]);
            bvhr_free(&b);
            return -1;
        }
    }
    pos = malloc(sizeof(double) * 3U * (size_t)b.n_joints);
    rot = malloc(sizeof(double) * 9U * (size_t)b.n_joints);
    V = malloc(sizeof(sk_vec3_t) * BV_N * (size_t)b.n_frames);
    if (pos == NULL || rot == NULL || V == NULL) {
        free(pos);
        free(rot);
        free(V);
        bvhr_free(&b);
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    /* scale: model leg (hip-ankle) over the capture's in its first frame;
     * the file's units cancel (CMU: 1 unit = 1/0.45 inch) */
    bvh_vectors(&b, 0, J, 1.0, pos, rot, V);
    legb = 0.5 * (double)(sk_vec3_dist(V[BV_LHIP], V[BV_LKNEE]) + sk_vec3_dist(V[BV_LKNEE], V[BV_LANK]) +
                          sk_vec3_dist(V[BV_RHIP], V[BV_RKNEE]) + sk_vec3_dist(V[BV_RKNEE], V[BV_RANK]));
    legm = (double)(sk_vec3_norm(m->seg[h.thigh[0]].end_m) + sk_vec3_norm(m->seg[h.shank[0]].end_m));
    sc = legb > 1e-9 ? legm / legb : 1.0;
    for (f = 0; f < b.n_frames; f++) {
        bvh_vectors(&b, f, J, sc, pos, rot, V + f * BV_N);
    }
    for (i = 0; i < BV_N; i++) {
        const double fc = BVH_LOWPASS_HZ;
        const long st = (long)(sizeof(sk_vec3_t) / sizeof(float)) * BV_N;
        lowpass_zero_lag(&V[i].x, b.n_frames, st, fc, 1.0 / b.frame_time_s);
        lowpass_zero_lag(&V[i].y, b.n_frames, st, fc, 1.0 / b.frame_time_s);
        lowpass_zero_lag(&V[i].z, b.n_frames, st, fc, 1.0 / b.frame_time_s);
    }
    for (f = 0; f < out->n_frames; f++) {
        double tb = (double)f / out->rate_hz / b.frame_time_s;
        long f0 = (long)floor(tb);
        double w = tb - (double)f0;
        sk_vec3_t P[BV_N];
        sk_quat_t W[SK_MAX_SEGMENTS];
        sk_pose_t pose;
        int sd;
        if (f0 >= b.n_frames - 1) { /* hold the last frame past the capture */
            f0 = b.n_frames - 1;
            w = 0.0;
        }
        for (i = 0; i < BV_N; i++) {
            sk_vec3_t A = V[f0 * BV_N + i];
            sk_vec3_t B = V[(f0 + (w > 0.0 ? 1 : 0)) * BV_N + i];
            P[i] = sk_vec3_add(A, sk_vec3_scale(sk_vec3_sub(B, A), (float)w));
        }
        sk_pose_rest(m, &pose);
        /* pelvis: the hip line, and up from the capture's hips rotation; the
         * model's hip joints sit on the pelvis origin's lateral axis */
        pose.root_m = sk_vec3_scale(sk_vec3_add(P[BV_LHIP], P[BV_RHIP]), 0.5f);
        W[h.pelvis] = frame_quat(sk_vec3_sub(P[BV_LHIP], P[BV_RHIP]), P[BV_PELVIS_UP]);
        pose.q[h.pelvis] = W[h.pelvis];
        /* spine: bones lower back -> chest, chest -> neck (twist from the
         * shoulder line), neck -> head, head -> head end */
        {
            sk_vec3_t lat_h, lat_s, lat_a;
            (void)sk_vec3_normalize(sk_vec3_sub(P[BV_LHIP], P[BV_RHIP]), &lat_h);
            (void)sk_vec3_normalize(sk_vec3_sub(P[BV_LSH], P[BV_RSH]), &lat_s);
            lat_a = sk_vec3_add(lat_h, lat_s);
            bvh_set_seg(m, h.abdomen, sk_vec3_sub(P[BV_CHEST], P[BV_BACK]), lat_a, ey, &pose, W, &excess);
            bvh_set_seg(m, h.thorax, sk_vec3_sub(P[BV_NECK], P[BV_CHEST]), lat_s, ey, &pose, W, &excess);
            bvh_set_seg(m, h.neck, sk_vec3_sub(P[BV_HEAD], P[BV_NECK]), P[BV_NECK_FWD], ex, &pose, W, &excess);
            bvh_set_seg(m, h.head, sk_vec3_sub(P[BV_HEADEND], P[BV_HEAD]), P[BV_HEAD_FWD], ex, &pose, W,
                        &excess);
        }
        for (sd = 0; sd < 2; sd++) {
            const int hp = sd == 0 ? BV_LHIP : BV_RHIP, kn = hp + 2, an = hp + 4, to = hp + 6;
            const int shj = sd == 0 ? BV_LSH : BV_RSH, el = shj + 2, wr = shj + 4;
            sk_vec3_t r;
            /* legs: the knee's bending plane fixes the thigh's twist */
            r = limb_ref(P[hp], P[kn], P[an], P[sd == 0 ? BV_LTH_FWD : BV_RTH_FWD], -1.0f);
            bvh_set_seg(m, h.thigh[sd], sk_vec3_sub(P[kn], P[hp]), r, ex, &pose, W, &excess);
            bvh_set_seg(m, h.shank[sd], sk_vec3_sub(P[an], P[kn]), sk_quat_rotate(W[h.thigh[sd]], ey), ey, &pose,
                        W, &excess);
            bvh_set_seg(m, h.foot[sd], sk_vec3_sub(P[to], P[an]), sk_quat_rotate(W[h.shank[sd]], ey), ey, &pose,
                        W, &excess);
            /* arms: the elbow's bending plane fixes the upper arm's twist */
            r = limb_ref(P[shj], P[el], P[wr], P[sd == 0 ? BV_LUA_FWD : BV_RUA_FWD], 1.0f);
            bvh_set_seg(m, h.uarm[sd], sk_vec3_sub(P[el], P[shj]), r, ex, &pose, W, &excess);
            bvh_set_seg(m, h.farm[sd], sk_vec3_sub(P[wr], P[el]), sk_quat_rotate(W[h.uarm[sd]], ey), ey, &pose, W,
                        &excess);
            /* the capture's hand (a 3.7 cm wrist -> finger-base bone from
             * two markers) is too unreliable to drive the model's 17 cm
             * hand: its direction swings through the wrist's limits and
             * past 180 deg; the hand stays in line with the forearm */
            pose.q[h.hand[sd]] = sk_quat_identity();
            W[h.hand[sd]] = W[h.farm[sd]];
        }
        out->poses[f] = pose;
    }
    /* floor: the lowest foot contact of the first frame goes to z = 0;
     * centre the walk in the capture volume */
    for (f = 0; f < out->n_frames; f++) {
        if (f == 0) {
            sk_frames_t fr;
            int sd, k;
            (void)sk_fk(m, &out->poses[f], &fr);
            for (sd = 0; sd < 2; sd++) {
                sk_vec3_t lc[2];
                foot_contacts(m, h.foot[sd], lc);
                for (k = 0; k < 2; k++) {
                    sk_vec3_t c = sk_frames_point(&fr, (uint32_t)h.foot[sd], lc[k]);
                    if ((double)c.z < zmin) {
                        zmin = (double)c.z;
                    }
                }
            }
        }
        cx += (double)out->poses[f].root_m.x;
        cy += (double)out->poses[f].root_m.y;
    }
    cx /= (double)out->n_frames;
    cy /= (double)out->n_frames;
    for (f = 0; f < out->n_frames; f++) {
        sk_frames_t fr;
        int sd;
        out->poses[f].root_m.x -= (float)cx;
        out->poses[f].root_m.y -= (float)cy;
        out->poses[f].root_m.z -= (float)zmin;
        (void)sk_fk(m, &out->poses[f], &fr);
        for (sd = 0; sd < 2; sd++) {
            sk_vec3_t lc[2];
            sk_vec3_t c0, c1;
            foot_contacts(m, h.foot[sd], lc);
            c0 = sk_frames_point(&fr, (uint32_t)h.foot[sd], lc[0]);
            c1 = sk_frames_point(&fr, (uint32_t)h.foot[sd], lc[1]);
            out->stance[f * 4 + sd] = (unsigned char)((c0.z < c1.z ? c0.z : c1.z) < 0.02f);
        }
    }
    free(pos);
    free(rot);
    free(V);
    bvhr_free(&b);
    out->stats.joint_limit_excess_rad = excess;
    return 0;
}

/* ---- foot sliding measurement ---------------------------------------- */

static void measure_feet(synth_result_t *out)
{
    const sk_model_t *m = &out->model;
    int foot_seg[4];
    sk_vec3_t foot_pt[4];
    int n_feet = 0;
    sk_vec3_t prev[4];
    sk_vec3_t start[4];
    double slide = 0.0, zsum = 0.0, maxd = 0.0;
    long n = 0;
    long f;
    int i;
    if (m->body == (uint32_t)SK_BODY_QUADRUPED) {
        static const char *const pre[4] = {"lf", "rf", "lh", "rh"};
        for (i = 0; i < 4; i++) {
            char nm[SK_NAME_LEN + 8];
            int32_t j;
            snprintf(nm, sizeof nm, "%s_hoof", pre[i]);
            j = sk_model_find_joint(m, nm);
            if (j < 0) {
                return;
            }
            foot_seg[i] = (int)m->joint[j].segment;
            foot_pt[i] = m->joint[j].local_m;
        }
        n_feet = 4;
    } else {
        static const char *const fn[2] = {"l_foot", "r_foot"};
        for (i = 0; i < 2; i++) {
            int32_t s = sk_model_find_segment(m, fn[i]);
            if (s < 0) {
                return;
            }
            foot_seg[i] = (int)s;
            foot_pt[i] = m->seg[s].end_m; /* toe */
        }
        n_feet = 2;
    }
    for (f = 0; f < out->n_frames; f++) {
        sk_frames_t fr;
        (void)sk_fk(m, &out->poses[f], &fr);
        for (i = 0; i < n_feet; i++) {
            sk_vec3_t p = sk_frames_point(&fr, (uint32_t)foot_seg[i], foot_pt[i]);
            int st = out->stance[f * 4 + i];
            int pst = f > 0 ? out->stance[(f - 1) * 4 + i] : 0;
            if (st && pst) {
                double dx = (double)(p.x - prev[i].x), dy = (double)(p.y - prev[i].y);
                double ddx = (double)(p.x - start[i].x), ddy = (double)(p.y - start[i].y);
                double dd = sqrt(ddx * ddx + ddy * ddy);
                slide += sqrt(dx * dx + dy * dy);
                zsum += fabs((double)p.z);
                n++;
                if (dd > maxd) {
                    maxd = dd;
                }
            } else if (st) {
                start[i] = p;
            }
            prev[i] = p;
        }
    }
    if (n > 0) {
        out->stats.foot_slide_mm_s = 1000.0 * slide / ((double)n / out->rate_hz);
        out->stats.foot_stance_z_mm = 1000.0 * zsum / (double)n;
    }
    out->stats.foot_slide_max_mm = 1000.0 * maxd;
}

/* A quadruped model that is not the built-in sheep (a model file whose
 * segments carry roles, sides and limb levels, e.g. the mouse): the generic
 * gait of gait.c (the one `posedb build --from-gait` stores), on a treadmill:
 * the root stays over the origin, heading +x, the lowest bone point on the
 * floor. "mixed" changes gait every GQ_SPELL_S (walk, trot, bound, stand),
 * each spell blended into the next over GQ_BLEND_S. */
#define GQ_SPELL_S 6.0
#define GQ_BLEND_S 0.5
#define GQ_WANDER_S 0.25
#define GQ_ROOT_FC_HZ 20.0
static int generic_quadruped(synth_result_t *out, char *err, size_t errlen)
{
    static const char *const kinds[4] = {"walk", "trot", "bound", "stand"};
    const sk_model_t *m = &out->model;
    const int mixed = strcmp(out->params.motion, "mixed") == 0;
    gait_gen_t gen[4];
    int n_kinds = mixed ? 4 : 1;
    long f;
    int k;
    for (k = 0; k < n_kinds; k++) {
        const char *kind = mixed ? kinds[k] : out->params.motion;
        if (gait_init(&gen[k], m, kind, out->params.seed * 4ULL + (uint64_t)k, err, errlen) != 0) {
            return -1;
        }
        /* the database's wander is a step a pose at 100 Hz: the same spread
         * at this rate, smoothed over GQ_WANDER_S */
        gen[k].step_k = sqrt(100.0 / out->rate_hz);
        gen[k].smooth_a = 1.0 / (GQ_WANDER_S * out->rate_hz);
        gen[k].smooth_a = gen[k].smooth_a > 1.0 ? 1.0 : gen[k].smooth_a;
    }
    for (f = 0; f < out->n_frames; f++) {
        double t = (double)f / out->rate_hz;
        sk_pose_t pose;
        unsigned char st[4];
        int a = 0;
        double w = 0.0; /* weight of the next spell's gait */
        if (mixed) {
            double into = fmod(t, GQ_SPELL_S);
            a = (int)fmod(floor(t / GQ_SPELL_S), 4.0);
            if (into > GQ_SPELL_S - GQ_BLEND_S) {
                w = (into - (GQ_SPELL_S - GQ_BLEND_S)) / GQ_BLEND_S;
                w = 0.5 - 0.5 * cos(3.14159265358979 * w);
            }
        }
        gait_pose(&gen[a], m, t, &pose, st);
        if (w > 0.0) {
            sk_pose_t p2;
            unsigned char st2[4];
            uint32_t s;
            gait_pose(&gen[(a + 1) % 4], m, t, &p2, st2);
            for (s = 0; s < m->n_segments; s++) {
                pose.q[s] = sk_quat_slerp(pose.q[s], p2.q[s], (float)w);
            }
            if (w > 0.5) {
                memcpy(st, st2, sizeof st);
            }
        }
        if (gait_floor_pose(m, &pose) != 0) {
            snprintf(err, errlen, "gait pose at %.3f s fails its forward kinematics", t);
            return -1;
        }
        out->poses[f] = pose;
        for (k = 0; k < 4; k++) {
            out->stance[f * 4 + k] = st[k];
        }
    }
    {
        /* the lowest bone point changes from foot to foot with kinks (no
         * foot placement here): the root's height low-passed */
        float *z = malloc((size_t)out->n_frames * sizeof *z);
        if (z == NULL) {
            snprintf(err, errlen, "out of memory");
            return -1;
        }
        for (f = 0; f < out->n_frames; f++) z[f] = out->poses[f].root_m.z;
        lowpass_zero_lag(z, out->n_frames, 1, GQ_ROOT_FC_HZ, out->rate_hz);
        for (f = 0; f < out->n_frames; f++) out->poses[f].root_m.z = z[f];
        free(z);
    }
    return 0;
}

int synth_motion_kind(const sk_model_t *m)
{
    int kind = 1;
    if (m->body == (uint32_t)SK_BODY_QUADRUPED) {
        kind = (sk_model_find_segment(m, "lf_foot") < 0) ? 2 : 0;
    }
    return kind;
}

int synth_motion(synth_result_t *out, char *err, size_t errlen)
{
    int rc;
    if (strcmp(out->params.motion, "bvh") == 0) {
        rc = bvh_driven(out, err, errlen);
    } else if (synth_motion_kind(&out->model) == 2) {
        rc = generic_quadruped(out, err, errlen);
    } else if (synth_motion_kind(&out->model) == 0) {
        rc = quadruped(out, err, errlen);
    } else {
        rc = biped(out, err, errlen);
    }
    if (rc == 0) {
        measure_feet(out);
    }
    return rc;
}
