/*
 * sk_models.c - the built-in skeleton models, as const data.
 *
 * Sources and the derivation of every number are in docs/models.md. Both
 * models are given at a reference height and scaled to a subject with
 * sk_model_scale. Frames: x forward, y left, z up; rest pose = standing.
 * Joint limits are boxes on the rotation-vector components of the local
 * rotation, written here in degrees; left and right sides mirror x and z.
 */
#include "skeltrack/sk_skeleton.h"

#include <stddef.h>
#include <string.h>

#define D2R(d) ((d) * 0.017453293f)
#define V(x, y, z) {(x), (y), (z)}
#define LIM(lx, ly, lz, hx, hy, hz) V(D2R(lx), D2R(ly), D2R(lz)), V(D2R(hx), D2R(hy), D2R(hz))
/* Left limits (x: lx..hx, y: ly..hy, z: lz..hz) and their mirror for the right side. */
#define LIM_L(lx, hx, ly, hy, lz, hz) LIM(lx, ly, lz, hx, hy, hz)
#define LIM_R(lx, hx, ly, hy, lz, hz) LIM(-(hx), ly, -(hz), -(lx), hy, -(lz))
#define FREE LIM(-180.0f, -180.0f, -180.0f, 180.0f, 180.0f, 180.0f)
#define SEG(nm, par, off, end, rad, lim, role, side, lvl) {nm, par, off, end, rad, lim, role, side, lvl, 0U}

/* ---- human: Drillis & Contini segment lengths as fractions of stature H ---- */
#define HH 1.75f
#define H(f) ((f) * HH)

static const sk_model_t human_model = {
    "human",
    17U,
    22U,
    HH,
    (uint32_t)SK_BODY_BIPED,
    {
        SEG("pelvis", -1, V(0.0f, 0.0f, H(0.530f)), V(0.0f, 0.0f, H(0.070f)), 0.12f, FREE,
            (uint8_t)SK_ROLE_TRUNK, 0, 0U),
        SEG("abdomen", 0, V(0.0f, 0.0f, H(0.070f)), V(0.0f, 0.0f, H(0.120f)), 0.13f,
            LIM_L(-25.0f, 25.0f, -20.0f, 45.0f, -30.0f, 30.0f), (uint8_t)SK_ROLE_TRUNK, 0, 0U),
        SEG("thorax", 1, V(0.0f, 0.0f, H(0.120f)), V(0.0f, 0.0f, H(0.098f)), 0.14f,
            LIM_L(-20.0f, 20.0f, -20.0f, 35.0f, -30.0f, 30.0f), (uint8_t)SK_ROLE_TRUNK, 0, 0U),
        SEG("neck", 2, V(0.0f, 0.0f, H(0.098f)), V(0.0f, 0.0f, H(0.052f)), 0.05f,
            LIM_L(-40.0f, 40.0f, -50.0f, 60.0f, -60.0f, 60.0f), (uint8_t)SK_ROLE_NECK, 0, 0U),
        SEG("head", 3, V(0.0f, 0.0f, H(0.052f)), V(0.0f, 0.0f, H(0.130f)), 0.09f,
            LIM_L(-30.0f, 30.0f, -40.0f, 40.0f, -50.0f, 50.0f), (uint8_t)SK_ROLE_HEAD, 0, 0U),
        SEG("l_upperarm", 2, V(0.0f, H(0.100f), H(0.098f)), V(0.0f, 0.0f, H(-0.186f)), 0.045f,
            LIM_L(-30.0f, 170.0f, -180.0f, 60.0f, -90.0f, 90.0f), (uint8_t)SK_ROLE_FORELIMB, 1, 1U),
        SEG("l_forearm", 5, V(0.0f, 0.0f, H(-0.186f)), V(0.0f, 0.0f, H(-0.146f)), 0.035f,
            LIM_L(-10.0f, 10.0f, -150.0f, 5.0f, -90.0f, 90.0f), (uint8_t)SK_ROLE_FORELIMB, 1, 2U),
        SEG("l_hand", 6, V(0.0f, 0.0f, H(-0.146f)), V(0.0f, 0.0f, H(-0.108f)), 0.03f,
            LIM_L(-40.0f, 40.0f, -70.0f, 80.0f, -25.0f, 25.0f), (uint8_t)SK_ROLE_FORELIMB, 1, 3U),
        SEG("r_upperarm", 2, V(0.0f, H(-0.100f), H(0.098f)), V(0.0f, 0.0f, H(-0.186f)), 0.045f,
            LIM_R(-30.0f, 170.0f, -180.0f, 60.0f, -90.0f, 90.0f), (uint8_t)SK_ROLE_FORELIMB, -1, 1U),
        SEG("r_forearm", 8, V(0.0f, 0.0f, H(-0.186f)), V(0.0f, 0.0f, H(-0.146f)), 0.035f,
            LIM_R(-10.0f, 10.0f, -150.0f, 5.0f, -90.0f, 90.0f), (uint8_t)SK_ROLE_FORELIMB, -1, 2U),
        SEG("r_hand", 9, V(0.0f, 0.0f, H(-0.146f)), V(0.0f, 0.0f, H(-0.108f)), 0.03f,
            LIM_R(-40.0f, 40.0f, -70.0f, 80.0f, -25.0f, 25.0f), (uint8_t)SK_ROLE_FORELIMB, -1, 3U),
        SEG("l_thigh", 0, V(0.0f, H(0.050f), 0.0f), V(0.0f, 0.0f, H(-0.245f)), 0.07f,
            LIM_L(-30.0f, 50.0f, -125.0f, 30.0f, -45.0f, 45.0f), (uint8_t)SK_ROLE_HINDLIMB, 1, 1U),
        SEG("l_shank", 11, V(0.0f, 0.0f, H(-0.245f)), V(0.0f, 0.0f, H(-0.246f)), 0.05f,
            LIM_L(-8.0f, 8.0f, -5.0f, 150.0f, -20.0f, 20.0f), (uint8_t)SK_ROLE_HINDLIMB, 1, 2U),
        SEG("l_foot", 12, V(0.0f, 0.0f, H(-0.246f)), V(H(0.114f), 0.0f, H(-0.039f)), 0.04f,
            LIM_L(-30.0f, 30.0f, -25.0f, 50.0f, -30.0f, 30.0f), (uint8_t)SK_ROLE_HINDLIMB, 1, 3U),
        SEG("r_thigh", 0, V(0.0f, H(-0.050f), 0.0f), V(0.0f, 0.0f, H(-0.245f)), 0.07f,
            LIM_R(-30.0f, 50.0f, -125.0f, 30.0f, -45.0f, 45.0f), (uint8_t)SK_ROLE_HINDLIMB, -1, 1U),
        SEG("r_shank", 14, V(0.0f, 0.0f, H(-0.245f)), V(0.0f, 0.0f, H(-0.246f)), 0.05f,
            LIM_R(-8.0f, 8.0f, -5.0f, 150.0f, -20.0f, 20.0f), (uint8_t)SK_ROLE_HINDLIMB, -1, 2U),
        SEG("r_foot", 15, V(0.0f, 0.0f, H(-0.246f)), V(H(0.114f), 0.0f, H(-0.039f)), 0.04f,
            LIM_R(-30.0f, 30.0f, -25.0f, 50.0f, -30.0f, 30.0f), (uint8_t)SK_ROLE_HINDLIMB, -1, 3U),
    },
    {
        {"pelvis", 0, V(0.0f, 0.0f, 0.0f)},
        {"lumbar", 1, V(0.0f, 0.0f, 0.0f)},
        {"thorax", 2, V(0.0f, 0.0f, 0.0f)},
        {"neck", 3, V(0.0f, 0.0f, 0.0f)},
        {"head", 4, V(0.0f, 0.0f, 0.0f)},
        {"head_end", 4, V(0.0f, 0.0f, H(0.130f))},
        {"l_shoulder", 5, V(0.0f, 0.0f, 0.0f)},
        {"l_elbow", 6, V(0.0f, 0.0f, 0.0f)},
        {"l_wrist", 7, V(0.0f, 0.0f, 0.0f)},
        {"l_hand_end", 7, V(0.0f, 0.0f, H(-0.108f))},
        {"r_shoulder", 8, V(0.0f, 0.0f, 0.0f)},
        {"r_elbow", 9, V(0.0f, 0.0f, 0.0f)},
        {"r_wrist", 10, V(0.0f, 0.0f, 0.0f)},
        {"r_hand_end", 10, V(0.0f, 0.0f, H(-0.108f))},
        {"l_hip", 11, V(0.0f, 0.0f, 0.0f)},
        {"l_knee", 12, V(0.0f, 0.0f, 0.0f)},
        {"l_ankle", 13, V(0.0f, 0.0f, 0.0f)},
        {"l_toe", 13, V(H(0.114f), 0.0f, H(-0.039f))},
        {"r_hip", 14, V(0.0f, 0.0f, 0.0f)},
        {"r_knee", 15, V(0.0f, 0.0f, 0.0f)},
        {"r_ankle", 16, V(0.0f, 0.0f, 0.0f)},
        {"r_toe", 16, V(H(0.114f), 0.0f, H(-0.039f))},
    },
};

/* ---- sheep: 17 segments, 54 DOF; adult ewe, withers height 0.70 m ---- */
static const sk_model_t sheep_model = {
    "sheep",
    17U,
    22U,
    0.70f,
    (uint32_t)SK_BODY_QUADRUPED,
    {
        SEG("pelvis", -1, V(0.0f, 0.0f, 0.56f), V(-0.18f, 0.0f, 0.0f), 0.11f, FREE, (uint8_t)SK_ROLE_TRUNK, 0,
            0U),
        SEG("lumbar", 0, V(0.0f, 0.0f, 0.0f), V(0.22f, 0.0f, 0.01f), 0.13f,
            LIM_L(-10.0f, 10.0f, -15.0f, 15.0f, -20.0f, 20.0f), (uint8_t)SK_ROLE_TRUNK, 0, 0U),
        SEG("thoracic", 1, V(0.22f, 0.0f, 0.01f), V(0.32f, 0.0f, 0.02f), 0.14f,
            LIM_L(-10.0f, 10.0f, -12.0f, 12.0f, -15.0f, 15.0f), (uint8_t)SK_ROLE_TRUNK, 0, 0U),
        SEG("neck", 2, V(0.32f, 0.0f, 0.02f), V(0.14f, 0.0f, 0.20f), 0.06f,
            LIM_L(-25.0f, 25.0f, -40.0f, 110.0f, -50.0f, 50.0f), (uint8_t)SK_ROLE_NECK, 0, 0U),
        SEG("head", 3, V(0.14f, 0.0f, 0.20f), V(0.20f, 0.0f, -0.10f), 0.06f,
            LIM_L(-30.0f, 30.0f, -40.0f, 70.0f, -35.0f, 35.0f), (uint8_t)SK_ROLE_HEAD, 0, 0U),
        SEG("lf_upper", 2, V(0.24f, 0.09f, -0.07f), V(-0.05f, 0.0f, -0.15f), 0.05f,
            LIM_L(-10.0f, 15.0f, -45.0f, 45.0f, -10.0f, 10.0f), (uint8_t)SK_ROLE_FORELIMB, 1, 1U),
        SEG("lf_lower", 5, V(-0.05f, 0.0f, -0.15f), V(0.0f, 0.0f, -0.17f), 0.035f,
            LIM_L(-8.0f, 8.0f, -50.0f, 30.0f, -8.0f, 8.0f), (uint8_t)SK_ROLE_FORELIMB, 1, 2U),
        SEG("lf_foot", 6, V(0.0f, 0.0f, -0.17f), V(0.02f, 0.0f, -0.18f), 0.02f,
            LIM_L(-8.0f, 8.0f, -10.0f, 110.0f, -10.0f, 10.0f), (uint8_t)SK_ROLE_FORELIMB, 1, 3U),
        SEG("rf_upper", 2, V(0.24f, -0.09f, -0.07f), V(-0.05f, 0.0f, -0.15f), 0.05f,
            LIM_R(-10.0f, 15.0f, -45.0f, 45.0f, -10.0f, 10.0f), (uint8_t)SK_ROLE_FORELIMB, -1, 1U),
        SEG("rf_lower", 8, V(-0.05f, 0.0f, -0.15f), V(0.0f, 0.0f, -0.17f), 0.035f,
            LIM_R(-8.0f, 8.0f, -50.0f, 30.0f, -8.0f, 8.0f), (uint8_t)SK_ROLE_FORELIMB, -1, 2U),
        SEG("rf_foot", 9, V(0.0f, 0.0f, -0.17f), V(0.02f, 0.0f, -0.18f), 0.02f,
            LIM_R(-8.0f, 8.0f, -10.0f, 110.0f, -10.0f, 10.0f), (uint8_t)SK_ROLE_FORELIMB, -1, 3U),
        SEG("lh_upper", 0, V(-0.08f, 0.07f, -0.03f), V(0.06f, 0.0f, -0.17f), 0.06f,
            LIM_L(-10.0f, 15.0f, -45.0f, 40.0f, -10.0f, 10.0f), (uint8_t)SK_ROLE_HINDLIMB, 1, 1U),
        SEG("lh_lower", 11, V(0.06f, 0.0f, -0.17f), V(-0.08f, 0.0f, -0.19f), 0.035f,
            LIM_L(-8.0f, 8.0f, -30.0f, 70.0f, -8.0f, 8.0f), (uint8_t)SK_ROLE_HINDLIMB, 1, 2U),
        SEG("lh_foot", 12, V(-0.08f, 0.0f, -0.19f), V(0.02f, 0.0f, -0.17f), 0.02f,
            LIM_L(-8.0f, 8.0f, -90.0f, 25.0f, -10.0f, 10.0f), (uint8_t)SK_ROLE_HINDLIMB, 1, 3U),
        SEG("rh_upper", 0, V(-0.08f, -0.07f, -0.03f), V(0.06f, 0.0f, -0.17f), 0.06f,
            LIM_R(-10.0f, 15.0f, -45.0f, 40.0f, -10.0f, 10.0f), (uint8_t)SK_ROLE_HINDLIMB, -1, 1U),
        SEG("rh_lower", 14, V(0.06f, 0.0f, -0.17f), V(-0.08f, 0.0f, -0.19f), 0.035f,
            LIM_R(-8.0f, 8.0f, -30.0f, 70.0f, -8.0f, 8.0f), (uint8_t)SK_ROLE_HINDLIMB, -1, 2U),
        SEG("rh_foot", 15, V(-0.08f, 0.0f, -0.19f), V(0.02f, 0.0f, -0.17f), 0.02f,
            LIM_R(-8.0f, 8.0f, -90.0f, 25.0f, -10.0f, 10.0f), (uint8_t)SK_ROLE_HINDLIMB, -1, 3U),
    },
    {
        {"pelvis", 0, V(0.0f, 0.0f, 0.0f)},
        {"tail_base", 0, V(-0.18f, 0.0f, 0.0f)},
        {"thoracolumbar", 2, V(0.0f, 0.0f, 0.0f)},
        {"neck_base", 3, V(0.0f, 0.0f, 0.0f)},
        {"poll", 4, V(0.0f, 0.0f, 0.0f)},
        {"head_end", 4, V(0.20f, 0.0f, -0.10f)},
        {"lf_shoulder", 5, V(0.0f, 0.0f, 0.0f)},
        {"lf_elbow", 6, V(0.0f, 0.0f, 0.0f)},
        {"lf_carpus", 7, V(0.0f, 0.0f, 0.0f)},
        {"lf_hoof", 7, V(0.02f, 0.0f, -0.18f)},
        {"rf_shoulder", 8, V(0.0f, 0.0f, 0.0f)},
        {"rf_elbow", 9, V(0.0f, 0.0f, 0.0f)},
        {"rf_carpus", 10, V(0.0f, 0.0f, 0.0f)},
        {"rf_hoof", 10, V(0.02f, 0.0f, -0.18f)},
        {"lh_hip", 11, V(0.0f, 0.0f, 0.0f)},
        {"lh_stifle", 12, V(0.0f, 0.0f, 0.0f)},
        {"lh_hock", 13, V(0.0f, 0.0f, 0.0f)},
        {"lh_hoof", 13, V(0.02f, 0.0f, -0.17f)},
        {"rh_hip", 14, V(0.0f, 0.0f, 0.0f)},
        {"rh_stifle", 15, V(0.0f, 0.0f, 0.0f)},
        {"rh_hock", 16, V(0.0f, 0.0f, 0.0f)},
        {"rh_hoof", 16, V(0.02f, 0.0f, -0.17f)},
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
    uint32_t i;
    if (name != NULL) {
        for (i = 0U; (i < sk_model_builtin_count()) && (m == NULL); i++) {
            const sk_model_t *c = sk_model_builtin_at(i);
            if ((c != NULL) && (strncmp(c->name, name, SK_NAME_LEN) == 0)) {
                m = c;
            }
        }
    }
    return m;
}
