/*
 * sk_models.c - the built-in skeleton models, as const data.
 *
 * Sources and the derivation of every number are in docs/models.md. Both
 * models are given at a reference height and scaled to a subject with
 * sk_model_scale. Frames: x forward, y left, z up; rest pose = standing.
 * Joint limits are boxes on the rotation-vector components of the local
 * rotation, written here in degrees; left and right sides mirror x and z.
 * The human's limb joints are free: on real recordings their limits cost
 * more labels than they saved (docs/models.md).
 */
#include "skeltrack/sk_skeleton.h"

#include <stddef.h>
#include <string.h>

#define D2R(d) ((d) * 0.017453293f)
#define V(x, y, z) {(x), (y), (z)}
/* Left limits (x: lx..hx, y: ly..hy, z: lz..hz) and their mirror for the right side. */
#define LIM_L(lx, hx, ly, hy, lz, hz) LIM(lx, ly, lz, hx, hy, hz)
#define LIM_R(lx, hx, ly, hy, lz, hz) LIM(-(hx), ly, -(hz), -(lx), hy, -(lz))
#define FREE LIM(-180.0f, -180.0f, -180.0f, 180.0f, 180.0f, 180.0f)
/* Designated initializers: every field is named, so a reordered struct cannot
 * silently shift the data (and cppcheck's MISRA 9.x parser handles them). */
/* NOLINTBEGIN(bugprone-macro-parentheses): deviation SK-DEV-02 (docs/misra.md),
 * these parameters are brace initializers and strings, which cannot take (). */
#define LIMS(lo, hi) .lim_lo_rad = lo, .lim_hi_rad = hi
#define LIM(lx, ly, lz, hx, hy, hz) LIMS(V(D2R(lx), D2R(ly), D2R(lz)), V(D2R(hx), D2R(hy), D2R(hz)))
#define SEG(nm, par, off, end, rad, lim, rl, sd, lvl) \
    {.name = nm, .parent = (par), .offset_m = off, .end_m = end, .radius_m = (rad), lim, \
     .role = (rl), .side = (sd), .limb_level = (lvl), .reserved = 0U}
#define JNT(nm, sg, loc) {.name = nm, .segment = (sg), .local_m = loc}
/* NOLINTEND(bugprone-macro-parentheses) */

/* ---- human: Drillis & Contini segment lengths as fractions of stature H ---- */
#define HH 1.75f
#define H(f) ((f) * HH)

static const sk_model_t human_model = {
    .name = "human",
    .n_segments = 17U,
    .n_joints = 22U,
    .height_m = HH,
    .body = (uint32_t)SK_BODY_BIPED,
    .seg = {
        [0] = SEG("pelvis", -1, V(0.0f, 0.0f, H(0.530f)), V(0.0f, 0.0f, H(0.070f)), 0.12f, FREE,
            (uint8_t)SK_ROLE_TRUNK, 0, 0U),
        [1] = SEG("abdomen", 0, V(0.0f, 0.0f, H(0.070f)), V(0.0f, 0.0f, H(0.120f)), 0.13f,
            LIM_L(-25.0f, 25.0f, -20.0f, 45.0f, -30.0f, 30.0f), (uint8_t)SK_ROLE_TRUNK, 0, 0U),
        [2] = SEG("thorax", 1, V(0.0f, 0.0f, H(0.120f)), V(0.0f, 0.0f, H(0.098f)), 0.14f,
            LIM_L(-20.0f, 20.0f, -20.0f, 35.0f, -30.0f, 30.0f), (uint8_t)SK_ROLE_TRUNK, 0, 0U),
        [3] = SEG("neck", 2, V(0.0f, 0.0f, H(0.098f)), V(0.0f, 0.0f, H(0.052f)), 0.05f,
            LIM_L(-40.0f, 40.0f, -50.0f, 60.0f, -60.0f, 60.0f), (uint8_t)SK_ROLE_NECK, 0, 0U),
        [4] = SEG("head", 3, V(0.0f, 0.0f, H(0.052f)), V(0.0f, 0.0f, H(0.130f)), 0.09f,
            LIM_L(-30.0f, 30.0f, -40.0f, 40.0f, -50.0f, 50.0f), (uint8_t)SK_ROLE_HEAD, 0, 0U),
        [5] = SEG("l_upperarm", 2, V(0.0f, H(0.100f), H(0.098f)), V(0.0f, 0.0f, H(-0.186f)), 0.045f,
            FREE, (uint8_t)SK_ROLE_FORELIMB, 1, 1U),
        [6] = SEG("l_forearm", 5, V(0.0f, 0.0f, H(-0.186f)), V(0.0f, 0.0f, H(-0.146f)), 0.035f,
            FREE, (uint8_t)SK_ROLE_FORELIMB, 1, 2U),
        [7] = SEG("l_hand", 6, V(0.0f, 0.0f, H(-0.146f)), V(0.0f, 0.0f, H(-0.108f)), 0.03f,
            FREE, (uint8_t)SK_ROLE_FORELIMB, 1, 3U),
        [8] = SEG("r_upperarm", 2, V(0.0f, H(-0.100f), H(0.098f)), V(0.0f, 0.0f, H(-0.186f)), 0.045f,
            FREE, (uint8_t)SK_ROLE_FORELIMB, -1, 1U),
        [9] = SEG("r_forearm", 8, V(0.0f, 0.0f, H(-0.186f)), V(0.0f, 0.0f, H(-0.146f)), 0.035f,
            FREE, (uint8_t)SK_ROLE_FORELIMB, -1, 2U),
        [10] = SEG("r_hand", 9, V(0.0f, 0.0f, H(-0.146f)), V(0.0f, 0.0f, H(-0.108f)), 0.03f,
            FREE, (uint8_t)SK_ROLE_FORELIMB, -1, 3U),
        [11] = SEG("l_thigh", 0, V(0.0f, H(0.050f), 0.0f), V(0.0f, 0.0f, H(-0.245f)), 0.07f,
            FREE, (uint8_t)SK_ROLE_HINDLIMB, 1, 1U),
        [12] = SEG("l_shank", 11, V(0.0f, 0.0f, H(-0.245f)), V(0.0f, 0.0f, H(-0.246f)), 0.05f,
            FREE, (uint8_t)SK_ROLE_HINDLIMB, 1, 2U),
        [13] = SEG("l_foot", 12, V(0.0f, 0.0f, H(-0.246f)), V(H(0.114f), 0.0f, H(-0.039f)), 0.04f,
            FREE, (uint8_t)SK_ROLE_HINDLIMB, 1, 3U),
        [14] = SEG("r_thigh", 0, V(0.0f, H(-0.050f), 0.0f), V(0.0f, 0.0f, H(-0.245f)), 0.07f,
            FREE, (uint8_t)SK_ROLE_HINDLIMB, -1, 1U),
        [15] = SEG("r_shank", 14, V(0.0f, 0.0f, H(-0.245f)), V(0.0f, 0.0f, H(-0.246f)), 0.05f,
            FREE, (uint8_t)SK_ROLE_HINDLIMB, -1, 2U),
        [16] = SEG("r_foot", 15, V(0.0f, 0.0f, H(-0.246f)), V(H(0.114f), 0.0f, H(-0.039f)), 0.04f,
            FREE, (uint8_t)SK_ROLE_HINDLIMB, -1, 3U),
    },
    .joint = {
        [0] = JNT("pelvis", 0, V(0.0f, 0.0f, 0.0f)),
        [1] = JNT("lumbar", 1, V(0.0f, 0.0f, 0.0f)),
        [2] = JNT("thorax", 2, V(0.0f, 0.0f, 0.0f)),
        [3] = JNT("neck", 3, V(0.0f, 0.0f, 0.0f)),
        [4] = JNT("head", 4, V(0.0f, 0.0f, 0.0f)),
        [5] = JNT("head_end", 4, V(0.0f, 0.0f, H(0.130f))),
        [6] = JNT("l_shoulder", 5, V(0.0f, 0.0f, 0.0f)),
        [7] = JNT("l_elbow", 6, V(0.0f, 0.0f, 0.0f)),
        [8] = JNT("l_wrist", 7, V(0.0f, 0.0f, 0.0f)),
        [9] = JNT("l_hand_end", 7, V(0.0f, 0.0f, H(-0.108f))),
        [10] = JNT("r_shoulder", 8, V(0.0f, 0.0f, 0.0f)),
        [11] = JNT("r_elbow", 9, V(0.0f, 0.0f, 0.0f)),
        [12] = JNT("r_wrist", 10, V(0.0f, 0.0f, 0.0f)),
        [13] = JNT("r_hand_end", 10, V(0.0f, 0.0f, H(-0.108f))),
        [14] = JNT("l_hip", 11, V(0.0f, 0.0f, 0.0f)),
        [15] = JNT("l_knee", 12, V(0.0f, 0.0f, 0.0f)),
        [16] = JNT("l_ankle", 13, V(0.0f, 0.0f, 0.0f)),
        [17] = JNT("l_toe", 13, V(H(0.114f), 0.0f, H(-0.039f))),
        [18] = JNT("r_hip", 14, V(0.0f, 0.0f, 0.0f)),
        [19] = JNT("r_knee", 15, V(0.0f, 0.0f, 0.0f)),
        [20] = JNT("r_ankle", 16, V(0.0f, 0.0f, 0.0f)),
        [21] = JNT("r_toe", 16, V(H(0.114f), 0.0f, H(-0.039f))),
    },
};

/* ---- sheep: 17 segments, 54 DOF; adult ewe, withers height 0.70 m ---- */
static const sk_model_t sheep_model = {
    .name = "sheep",
    .n_segments = 17U,
    .n_joints = 22U,
    .height_m = 0.70f,
    .body = (uint32_t)SK_BODY_QUADRUPED,
    .seg = {
        [0] = SEG("pelvis", -1, V(0.0f, 0.0f, 0.56f), V(-0.18f, 0.0f, 0.0f), 0.11f, FREE, (uint8_t)SK_ROLE_TRUNK, 0,
            0U),
        [1] = SEG("lumbar", 0, V(0.0f, 0.0f, 0.0f), V(0.22f, 0.0f, 0.01f), 0.13f,
            LIM_L(-10.0f, 10.0f, -15.0f, 15.0f, -20.0f, 20.0f), (uint8_t)SK_ROLE_TRUNK, 0, 0U),
        [2] = SEG("thoracic", 1, V(0.22f, 0.0f, 0.01f), V(0.32f, 0.0f, 0.02f), 0.14f,
            LIM_L(-10.0f, 10.0f, -12.0f, 12.0f, -15.0f, 15.0f), (uint8_t)SK_ROLE_TRUNK, 0, 0U),
        [3] = SEG("neck", 2, V(0.32f, 0.0f, 0.02f), V(0.14f, 0.0f, 0.20f), 0.06f,
            LIM_L(-25.0f, 25.0f, -40.0f, 130.0f, -50.0f, 50.0f), (uint8_t)SK_ROLE_NECK, 0, 0U),
        [4] = SEG("head", 3, V(0.14f, 0.0f, 0.20f), V(0.20f, 0.0f, -0.10f), 0.06f,
            LIM_L(-30.0f, 30.0f, -40.0f, 70.0f, -35.0f, 35.0f), (uint8_t)SK_ROLE_HEAD, 0, 0U),
        [5] = SEG("lf_upper", 2, V(0.24f, 0.09f, -0.07f), V(-0.05f, 0.0f, -0.15f), 0.05f,
            LIM_L(-10.0f, 15.0f, -45.0f, 45.0f, -10.0f, 10.0f), (uint8_t)SK_ROLE_FORELIMB, 1, 1U),
        [6] = SEG("lf_lower", 5, V(-0.05f, 0.0f, -0.15f), V(0.0f, 0.0f, -0.17f), 0.035f,
            LIM_L(-8.0f, 8.0f, -50.0f, 30.0f, -8.0f, 8.0f), (uint8_t)SK_ROLE_FORELIMB, 1, 2U),
        [7] = SEG("lf_foot", 6, V(0.0f, 0.0f, -0.17f), V(0.02f, 0.0f, -0.18f), 0.02f,
            LIM_L(-8.0f, 8.0f, -10.0f, 110.0f, -10.0f, 10.0f), (uint8_t)SK_ROLE_FORELIMB, 1, 3U),
        [8] = SEG("rf_upper", 2, V(0.24f, -0.09f, -0.07f), V(-0.05f, 0.0f, -0.15f), 0.05f,
            LIM_R(-10.0f, 15.0f, -45.0f, 45.0f, -10.0f, 10.0f), (uint8_t)SK_ROLE_FORELIMB, -1, 1U),
        [9] = SEG("rf_lower", 8, V(-0.05f, 0.0f, -0.15f), V(0.0f, 0.0f, -0.17f), 0.035f,
            LIM_R(-8.0f, 8.0f, -50.0f, 30.0f, -8.0f, 8.0f), (uint8_t)SK_ROLE_FORELIMB, -1, 2U),
        [10] = SEG("rf_foot", 9, V(0.0f, 0.0f, -0.17f), V(0.02f, 0.0f, -0.18f), 0.02f,
            LIM_R(-8.0f, 8.0f, -10.0f, 110.0f, -10.0f, 10.0f), (uint8_t)SK_ROLE_FORELIMB, -1, 3U),
        [11] = SEG("lh_upper", 0, V(-0.08f, 0.07f, -0.03f), V(0.06f, 0.0f, -0.17f), 0.06f,
            LIM_L(-10.0f, 15.0f, -45.0f, 40.0f, -10.0f, 10.0f), (uint8_t)SK_ROLE_HINDLIMB, 1, 1U),
        [12] = SEG("lh_lower", 11, V(0.06f, 0.0f, -0.17f), V(-0.08f, 0.0f, -0.19f), 0.035f,
            LIM_L(-8.0f, 8.0f, -30.0f, 70.0f, -8.0f, 8.0f), (uint8_t)SK_ROLE_HINDLIMB, 1, 2U),
        [13] = SEG("lh_foot", 12, V(-0.08f, 0.0f, -0.19f), V(0.02f, 0.0f, -0.17f), 0.02f,
            LIM_L(-8.0f, 8.0f, -90.0f, 25.0f, -10.0f, 10.0f), (uint8_t)SK_ROLE_HINDLIMB, 1, 3U),
        [14] = SEG("rh_upper", 0, V(-0.08f, -0.07f, -0.03f), V(0.06f, 0.0f, -0.17f), 0.06f,
            LIM_R(-10.0f, 15.0f, -45.0f, 40.0f, -10.0f, 10.0f), (uint8_t)SK_ROLE_HINDLIMB, -1, 1U),
        [15] = SEG("rh_lower", 14, V(0.06f, 0.0f, -0.17f), V(-0.08f, 0.0f, -0.19f), 0.035f,
            LIM_R(-8.0f, 8.0f, -30.0f, 70.0f, -8.0f, 8.0f), (uint8_t)SK_ROLE_HINDLIMB, -1, 2U),
        [16] = SEG("rh_foot", 15, V(-0.08f, 0.0f, -0.19f), V(0.02f, 0.0f, -0.17f), 0.02f,
            LIM_R(-8.0f, 8.0f, -90.0f, 25.0f, -10.0f, 10.0f), (uint8_t)SK_ROLE_HINDLIMB, -1, 3U),
    },
    .joint = {
        [0] = JNT("pelvis", 0, V(0.0f, 0.0f, 0.0f)),
        [1] = JNT("tail_base", 0, V(-0.18f, 0.0f, 0.0f)),
        [2] = JNT("thoracolumbar", 2, V(0.0f, 0.0f, 0.0f)),
        [3] = JNT("neck_base", 3, V(0.0f, 0.0f, 0.0f)),
        [4] = JNT("poll", 4, V(0.0f, 0.0f, 0.0f)),
        [5] = JNT("head_end", 4, V(0.20f, 0.0f, -0.10f)),
        [6] = JNT("lf_shoulder", 5, V(0.0f, 0.0f, 0.0f)),
        [7] = JNT("lf_elbow", 6, V(0.0f, 0.0f, 0.0f)),
        [8] = JNT("lf_carpus", 7, V(0.0f, 0.0f, 0.0f)),
        [9] = JNT("lf_hoof", 7, V(0.02f, 0.0f, -0.18f)),
        [10] = JNT("rf_shoulder", 8, V(0.0f, 0.0f, 0.0f)),
        [11] = JNT("rf_elbow", 9, V(0.0f, 0.0f, 0.0f)),
        [12] = JNT("rf_carpus", 10, V(0.0f, 0.0f, 0.0f)),
        [13] = JNT("rf_hoof", 10, V(0.02f, 0.0f, -0.18f)),
        [14] = JNT("lh_hip", 11, V(0.0f, 0.0f, 0.0f)),
        [15] = JNT("lh_stifle", 12, V(0.0f, 0.0f, 0.0f)),
        [16] = JNT("lh_hock", 13, V(0.0f, 0.0f, 0.0f)),
        [17] = JNT("lh_hoof", 13, V(0.02f, 0.0f, -0.17f)),
        [18] = JNT("rh_hip", 14, V(0.0f, 0.0f, 0.0f)),
        [19] = JNT("rh_stifle", 15, V(0.0f, 0.0f, 0.0f)),
        [20] = JNT("rh_hock", 16, V(0.0f, 0.0f, 0.0f)),
        [21] = JNT("rh_hoof", 16, V(0.02f, 0.0f, -0.17f)),
    },
};

const sk_model_t *sk_model_sheep(void)
{
    return &sheep_model;
}

const sk_model_t *sk_model_human(void)
{
    return &human_model;
}

uint32_t sk_model_builtin_count(void)
{
    return 2U;
}

const sk_model_t *sk_model_builtin_at(uint32_t i)
{
    const sk_model_t *m = NULL;
    if (i == 0U) {
        m = &sheep_model;
    } else if (i == 1U) {
        m = &human_model;
    } else {
        /* out of range */
    }
    return m;
}

const sk_model_t *sk_model_builtin(const char *name)
{
    const sk_model_t *m = NULL;
    if (name != NULL) {
        uint32_t i;
        for (i = 0U; (i < sk_model_builtin_count()) && (m == NULL); i++) {
            const sk_model_t *c = sk_model_builtin_at(i);
            if ((c != NULL) && (strncmp(c->name, name, SK_NAME_LEN) == 0)) {
                m = c;
            }
        }
    }
    return m;
}
