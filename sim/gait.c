/*
 * gait.c - a generic quadruped gait from segment roles, sides and limb
 * levels (gait.h; docs/posedb.md section 7, docs/synthetic.md).
 */
#include "gait.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

uint64_t gait_rng_next(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

double gait_rng_range(uint64_t *s, double a, double b)
{
    return a + (b - a) * ((double)(gait_rng_next(s) >> 11) * (1.0 / 9007199254740992.0));
}

void gait_comp_limits(float lo, float hi, double free_rad, double *a, double *b)
{
    *a = (fabsf(lo) >= SK_LIMIT_FREE_RAD) ? -free_rad : (double)lo;
    *b = (fabsf(hi) >= SK_LIMIT_FREE_RAD) ? free_rad : (double)hi;
    if (*a > 0.0) *a = 0.0; /* the rest pose (0) is always inside */
    if (*b < 0.0) *b = 0.0;
}

float gait_vget(sk_vec3_t v, int k)
{
    return k == 0 ? v.x : k == 1 ? v.y : v.z;
}

sk_quat_t gait_limited(const sk_model_t *m, uint32_t s, sk_vec3_t rv)
{
    (void)sk_model_clamp_rotvec(m, s, &rv);
    return sk_quat_from_rotvec(rv);
}

int gait_floor_pose(const sk_model_t *m, sk_pose_t *pose)
{
    static sk_frames_t fr;
    uint32_t s;
    double zmin = 1e9;
    if (sk_fk(m, pose, &fr) != SK_OK) return -1;
    for (s = 0; s < m->n_segments; s++) {
        sk_vec3_t a, b;
        sk_frames_bone(m, &fr, s, &a, &b);
        if (a.z < zmin) zmin = a.z;
        if (b.z < zmin) zmin = b.z;
    }
    pose->root_m.x = 0.0f;
    pose->root_m.y = 0.0f;
    pose->root_m.z = (float)(pose->root_m.z - zmin);
    return 0;
}

/* Phase offsets (fraction of a stride) of the legs: left hind, left fore,
 * right hind, right fore. */
static int gait_phases(const char *kind, double ph[4], double *duty)
{
    if (!strcmp(kind, "walk")) { /* lateral sequence */
        ph[0] = 0.0; ph[1] = 0.25; ph[2] = 0.5; ph[3] = 0.75; *duty = 0.65;
    } else if (!strcmp(kind, "trot")) { /* diagonal pairs */
        ph[0] = 0.0; ph[3] = 0.0; ph[1] = 0.5; ph[2] = 0.5; *duty = 0.5;
    } else if (!strcmp(kind, "bound")) { /* hind pair, fore pair */
        ph[0] = 0.0; ph[2] = 0.0; ph[1] = 0.5; ph[3] = 0.5; *duty = 0.4;
    } else if (!strcmp(kind, "stand")) {
        ph[0] = ph[1] = ph[2] = ph[3] = 0.0; *duty = 1.0;
    } else {
        return -1;
    }
    return 0;
}

int gait_init(gait_gen_t *G, const sk_model_t *m, const char *kind, uint64_t seed, char *err, size_t errlen)
{
    int k;
    memset(G, 0, sizeof *G);
    if (m->body != (uint32_t)SK_BODY_QUADRUPED) {
        snprintf(err, errlen, "a gait needs a quadruped model (body quadruped)");
        return -1;
    }
    if (gait_phases(kind, G->ph, &G->duty) != 0) {
        snprintf(err, errlen, "unknown gait '%s' (walk, trot, bound, stand)", kind);
        return -1;
    }
    G->g = seed * 0x9E3779B97F4A7C15ULL + 0x6A17ULL;
    G->stride_hz = gait_rng_range(&G->g, 1.0, 4.0);
    for (k = 0; k < 4; k++) G->amp[k] = gait_rng_range(&G->g, 0.5, 1.2); /* per level: trunk, 1, 2, 3 */
    for (k = 0; k < 16; k++) G->stance[k / 4][k % 4] = gait_rng_range(&G->g, -0.3, 0.3);
    return 0;
}

void gait_pose(gait_gen_t *G, const sk_model_t *m, double t, sk_pose_t *pose, unsigned char stance[4])
{
    uint32_t s;
    int k;
    double body = 2.0 * 3.14159265358979 * G->stride_hz * t;
    double hp, hy, sp;
    /* head and spine wander slowly (looking about, sniffing, grazing) */
    if (G->smooth_a > 0.0) {
        double k = G->step_k, d = 0.01 * k * k; /* the same spread at any rate */
        G->head_p += k * gait_rng_range(&G->g, -0.02, 0.02) - d * G->head_p;
        G->head_y += k * gait_rng_range(&G->g, -0.02, 0.02) - d * G->head_y;
        G->spine_p += k * gait_rng_range(&G->g, -0.01, 0.01) - d * G->spine_p;
        G->head_ps += G->smooth_a * (G->head_p - G->head_ps);
        G->head_ys += G->smooth_a * (G->head_y - G->head_ys);
        G->spine_ps += G->smooth_a * (G->spine_p - G->spine_ps);
        hp = G->head_ps;
        hy = G->head_ys;
        sp = G->spine_ps;
    } else {
        G->head_p += gait_rng_range(&G->g, -0.02, 0.02) - 0.01 * G->head_p;
        G->head_y += gait_rng_range(&G->g, -0.02, 0.02) - 0.01 * G->head_y;
        G->spine_p += gait_rng_range(&G->g, -0.01, 0.01) - 0.01 * G->spine_p;
        hp = G->head_p;
        hy = G->head_y;
        sp = G->spine_p;
    }
    if (G->duty >= 1.0) {
        for (k = 0; k < 16; k++) {
            double *o = &G->stance[k / 4][k % 4];
            *o += gait_rng_range(&G->g, -0.01, 0.01);
            *o = *o < -0.4 ? -0.4 : *o > 0.4 ? 0.4 : *o;
        }
    }
    if (stance != NULL) {
        for (k = 0; k < 4; k++) {
            double p = fmod(t * G->stride_hz + G->ph[k], 1.0);
            stance[k] = (unsigned char)(G->duty >= 1.0 || p < G->duty);
        }
    }
    sk_pose_rest(m, pose);
    for (s = 0; s < m->n_segments; s++) {
        const sk_segment_t *sg = &m->seg[s];
        double lo[3], hi[3];
        double rv[3] = {0.0, 0.0, 0.0};
        int c;
        for (c = 0; c < 3; c++) gait_comp_limits(gait_vget(sg->lim_lo_rad, c), gait_vget(sg->lim_hi_rad, c), 0.5, &lo[c], &hi[c]);
        if (s == 0) {
            rv[1] = 0.05 * G->amp[0] * sin(2.0 * body); /* pitch bob */
            rv[0] = 0.03 * G->amp[0] * sin(body);       /* roll */
        } else if (sg->role == SK_ROLE_FORELIMB || sg->role == SK_ROLE_HINDLIMB) {
            int leg = (sg->role == SK_ROLE_HINDLIMB ? 0 : 1) + (sg->side < 0 ? 2 : 0);
            double p = fmod(t * G->stride_hz + G->ph[leg], 1.0);
            double swing = G->duty < 1.0 && p >= G->duty ? sin(3.14159265358979 * (p - G->duty) / (1.0 - G->duty)) : 0.0;
            /* protraction during swing, retraction during stance: a
             * saw-tooth between -1 and 1 */
            double pro = G->duty < 1.0 ? (p < G->duty ? 1.0 - 2.0 * p / G->duty : -1.0 + 2.0 * (p - G->duty) / (1.0 - G->duty)) : 0.0;
            double flexdir = hi[1] > -lo[1] ? 1.0 : -1.0; /* the larger side is flexion */
            double flexmax = flexdir > 0 ? hi[1] : -lo[1];
            double span = (hi[1] < -lo[1] ? hi[1] : -lo[1]); /* symmetric swing room */
            if (sg->limb_level <= 1) {
                rv[1] = -0.45 * G->amp[1] * span * pro;
            } else if (sg->limb_level == 2) {
                rv[1] = flexdir * 0.5 * G->amp[2] * flexmax * swing;
            } else {
                rv[1] = 0.35 * G->amp[3] * span * sin(2.0 * 3.14159265358979 * p);
            }
            if (G->duty >= 1.0) {
                /* standing: a stance of the seed, shifting slowly */
                rv[1] = G->stance[leg][sg->limb_level < 4 ? sg->limb_level : 3] * span;
            }
        } else if (sg->role == SK_ROLE_NECK || sg->role == SK_ROLE_HEAD) {
            rv[1] = hp * (hp > 0 ? hi[1] : -lo[1]) * 4.0;
            rv[2] = hy * (hy > 0 ? hi[2] : -lo[2]) * 4.0;
        } else if (sg->role == SK_ROLE_TAIL) {
            rv[2] = 0.3 * hi[2] * sin(body);
        } else {
            /* spine: lateral bending with the stride, slow pitch */
            rv[2] = 0.3 * G->amp[0] * hi[2] * sin(body);
            rv[1] = sp * (sp > 0 ? hi[1] : -lo[1]) * 4.0;
        }
        for (c = 0; c < 3; c++) rv[c] = rv[c] < lo[c] ? lo[c] : rv[c] > hi[c] ? hi[c] : rv[c];
        pose->q[s] = gait_limited(m, s, sk_vec3((float)rv[0], (float)rv[1], (float)rv[2]));
    }
}
