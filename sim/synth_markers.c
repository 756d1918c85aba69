/*
 * synth_markers.c - free marker placement, as in the paper: no fixed marker
 * set, markers at random skin positions of the segments (offset from the
 * bone line by about the segment's soft-tissue radius, random around and
 * along it), at least one on the head and on each foot, the rest spread over
 * the segments by skin area.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "synth_internal.h"

/* Wobble factor of a segment: soft tissue over thighs and the trunk moves
 * most, over the distal limb and the skull least (Camomilla et al. 2017,
 * Leardini et al. 2005 for humans; Schwencke et al. 2012 for horses). */
#define SYNTH_MIN_SPACING_M 0.02

static double wobble_factor(const sk_segment_t *s)
{
    if (s->role == (uint8_t)SK_ROLE_HEAD) {
        return 0.5;
    }
    if (s->role == (uint8_t)SK_ROLE_TRUNK) {
        return 1.5;
    }
    if (s->role == (uint8_t)SK_ROLE_NECK) {
        return 1.0;
    }
    switch (s->limb_level) {
    case 1: return 1.5;
    case 2: return 1.0;
    case 3: return 0.4;
    default: return 1.0;
    }
}

static sk_vec3_t any_perp(sk_vec3_t d)
{
    sk_vec3_t r = fabsf(d.z) < 0.9f ? sk_vec3(0.0f, 0.0f, 1.0f) : sk_vec3(1.0f, 0.0f, 0.0f);
    sk_vec3_t p = sk_vec3_cross(d, r);
    (void)sk_vec3_normalize(p, &p);
    return p;
}

/* --pairs-mm: the second marker of a foot or hand sits sep_m (centre to
 * centre) from the first, as an LED suit's or a cluster's neighbours do (the
 * PhaseSpace sample's feet carry two LEDs 3.1 and 3.8 cm apart): at the
 * first's distance from the bone, turned around it until the chord is sep_m,
 * and moved along the bone (towards its middle, at most to its ends) for what
 * a half turn cannot give. The new skin normal goes to *nrm_out. */
static sk_vec3_t pair_position(const synth_marker_t *first, sk_vec3_t d, double L, double sep_m, double turn,
                               sk_vec3_t *nrm_out)
{
    double along = (double)sk_vec3_dot(first->local_m, d);
    sk_vec3_t radial = sk_vec3_sub(first->local_m, sk_vec3_scale(d, (float)along));
    double rad = (double)sk_vec3_norm(radial);
    sk_vec3_t n0, e, nrm;
    double half, phi, chord, dl;
    if (sk_vec3_normalize(radial, &n0) != SK_OK) {
        n0 = any_perp(d);
        rad = 0.0;
    }
    e = sk_vec3_cross(d, n0);
    half = (rad > 0.0) ? sep_m / (2.0 * rad) : 1.0;
    phi = 2.0 * asin(half < 1.0 ? half : 1.0);
    if (turn < 0.0) {
        phi = -phi;
    }
    nrm = sk_vec3_add(sk_vec3_scale(n0, (float)cos(phi)), sk_vec3_scale(e, (float)sin(phi)));
    chord = 2.0 * rad * fabs(sin(0.5 * phi));
    dl = (sep_m * sep_m > chord * chord) ? sqrt(sep_m * sep_m - chord * chord) : 0.0;
    along += (along < 0.5 * L) ? dl : -dl;
    along = (along < 0.0) ? 0.0 : ((along > L) ? L : along);
    *nrm_out = nrm;
    return sk_vec3_add(sk_vec3_scale(d, (float)along), sk_vec3_scale(nrm, (float)rad));
}

/* The slow shift and the wobble of marker mk on segment sg, whose skin
 * normal is nrm and bone direction d (both placements). */
static void marker_motion(const synth_result_t *out, synth_marker_t *mk, const sk_segment_t *sg, sk_vec3_t d,
                          sk_vec3_t nrm, synth_rng_t *gs)
{
    /* tangential shift direction: a random mix of along-bone and around-bone */
    double a = synth_rng_range(gs, 0.0, 2.0 * SYNTH_PI);
    sk_vec3_t tan2 = sk_vec3_cross(nrm, d);
    sk_vec3_t sd = sk_vec3_add(sk_vec3_scale(d, (float)cos(a)), sk_vec3_scale(tan2, (float)sin(a)));
    (void)sk_vec3_normalize(sd, &mk->shift_dir);
    /* about a third of the markers slide by up to the full
     * amount, the rest stay within 15 % of it */
    mk->shift_max_m = out->params.shift_mm * 1e-3 *
                      (synth_rng_uniform(gs) < 0.33 ? synth_rng_range(gs, 0.5, 1.0) : synth_rng_range(gs, 0.0, 0.15));
    mk->wobble_max_m = out->params.wobble_mm * 1e-3 * wobble_factor(sg);
}

/* --pairs-mm, after every marker is drawn (so the others stay where they
 * were): the second marker of each foot and hand moves next to its first,
 * turned the way it was drawn, or the other way when that puts it within
 * 2 cm of a third marker of the segment; its shift and wobble are drawn
 * anew for its new skin normal. */
static void place_pairs(synth_result_t *out, synth_rng_t *gs)
{
    const sk_model_t *m = &out->model;
    double sep_m = out->params.pairs_mm * 1e-3;
    uint32_t s;
    for (s = 0; s < m->n_segments; s++) {
        const sk_segment_t *sg = &m->seg[s];
        int k0 = -1, k1 = -1, k, pass;
        sk_vec3_t d, nrm = sk_vec3(0.0f, 0.0f, 1.0f), pos = sk_vec3(0.0f, 0.0f, 0.0f);
        double L = (double)sk_vec3_norm(sg->end_m);
        double turn;
        if (sg->limb_level != 3U) {
            continue;
        }
        for (k = 0; k < out->n_markers && k1 < 0; k++) {
            if (out->markers[k].segment == (int)s) {
                if (k0 < 0) {
                    k0 = k;
                } else {
                    k1 = k;
                }
            }
        }
        if (k1 < 0) {
            continue;
        }
        if (sk_vec3_normalize(sg->end_m, &d) != SK_OK) {
            d = sk_vec3(0.0f, 0.0f, 1.0f);
        }
        turn = (double)sk_vec3_dot(sk_vec3_cross(d, out->markers[k0].normal), out->markers[k1].normal) < 0.0 ? -1.0
                                                                                                          : 1.0;
        for (pass = 0; pass < 2; pass++) {
            int clash = 0;
            pos = pair_position(&out->markers[k0], d, L, sep_m, pass == 0 ? turn : -turn, &nrm);
            for (k = k1 + 1; k < out->n_markers; k++) {
                if (out->markers[k].segment == (int)s &&
                    (double)sk_vec3_dist(out->markers[k].local_m, pos) < SYNTH_MIN_SPACING_M) {
                    clash = 1;
                }
            }
            if (!clash) {
                break;
            }
        }
        out->markers[k1].local_m = pos;
        out->markers[k1].normal = nrm;
        marker_motion(out, &out->markers[k1], sg, d, nrm, gs);
    }
}

/* --landmarks: the 39 markers of a full-body protocol (the names and sites of
 * Vicon's Plug-in Gait full-body set: 4 head, C7, T10, CLAV, STRN, RBAK, and
 * per side the shoulder (acromion), upper arm, elbow (lateral epicondyle),
 * forearm, two wrist markers (radial and ulnar styloid), finger (second
 * metacarpal head), ASIS, PSIS, thigh, knee (lateral femoral epicondyle),
 * tibia, ankle (lateral malleolus), heel, toe (second metatarsal head)).
 * Each site: a segment, how far along its bone (0 its origin joint, 1 its
 * end joint), the direction off the bone in the model's rest frame (x
 * forward, y left, z up; mirrored for the right side) and the distance of
 * the marker's centre from the bone line on a 1.75 m subject (marker radius
 * and base included), from typical adult surface anatomy: bony landmarks sit
 * nearer the bone than a segment's mean soft tissue (the knee marker 5.5 cm
 * off the knee's axis, the thigh's radius being 7 cm). The distances scale
 * with the subject's height and with --girth. */
typedef struct {
    const char *name; /* left-side or midline name; right side: 'L' -> 'R' */
    const char *segment;
    int sided;        /* 1: one per side (segment name "l_..." mirrored) */
    float t;          /* along the bone */
    float dx, dy, dz; /* direction off the bone (left side) */
    float dist_m;     /* at 1.75 m */
} landmark_t;

#define SYNTH_LANDMARK_REF_H 1.75

static const landmark_t landmarks[] = {
    {"LFHD", "head", 1, 0.45f, 0.8f, 0.5f, 0.0f, 0.100f},
    {"LBHD", "head", 1, 0.45f, -0.8f, 0.5f, 0.0f, 0.100f},
    {"C7", "thorax", 0, 1.00f, -1.0f, 0.0f, 0.0f, 0.080f},
    {"T10", "abdomen", 0, 0.95f, -1.0f, 0.0f, 0.0f, 0.110f},
    {"CLAV", "thorax", 0, 0.95f, 1.0f, 0.0f, 0.0f, 0.085f},
    {"STRN", "thorax", 0, 0.10f, 1.0f, 0.0f, 0.0f, 0.120f},
    {"RBAK", "thorax", 0, 0.60f, -0.8f, -0.6f, 0.0f, 0.120f},
    {"LSHO", "thorax", 1, 1.00f, 0.0f, 1.0f, 0.15f, 0.180f},
    {"LUPA", "l_upperarm", 1, 0.50f, 0.0f, 1.0f, 0.0f, 0.050f},
    {"LELB", "l_upperarm", 1, 1.00f, -0.3f, 1.0f, 0.0f, 0.045f},
    {"LFRM", "l_forearm", 1, 0.60f, -0.5f, 1.0f, 0.0f, 0.045f},
    {"LWRA", "l_forearm", 1, 1.00f, 1.0f, 0.3f, 0.0f, 0.035f},
    {"LWRB", "l_forearm", 1, 1.00f, -1.0f, 0.3f, 0.0f, 0.035f},
    {"LFIN", "l_hand", 1, 0.45f, 0.3f, 1.0f, 0.0f, 0.025f},
    {"LASI", "pelvis", 1, 0.55f, 0.55f, 0.83f, 0.0f, 0.145f},
    {"LPSI", "pelvis", 1, 0.70f, -0.9f, 0.42f, 0.0f, 0.110f},
    {"LTHI", "l_thigh", 1, 0.60f, 0.0f, 1.0f, 0.0f, 0.085f},
    {"LKNE", "l_thigh", 1, 1.00f, 0.0f, 1.0f, 0.0f, 0.055f},
    {"LTIB", "l_shank", 1, 0.55f, 0.3f, 1.0f, 0.0f, 0.060f},
    {"LANK", "l_shank", 1, 1.00f, 0.0f, 1.0f, 0.0f, 0.040f},
    {"LHEE", "l_foot", 1, 0.00f, -0.9f, 0.0f, -0.45f, 0.075f},
    {"LTOE", "l_foot", 1, 0.70f, 0.0f, 0.0f, 1.0f, 0.030f},
};

static int landmarks_place(synth_result_t *out, char *err, size_t errlen)
{
    const sk_model_t *m = &out->model;
    double scale = out->params.height_m / SYNTH_LANDMARK_REF_H * out->params.girth;
    synth_rng_t gs;
    size_t q;
    int side;
    int k = 0;
    synth_rng_seed(&gs, out->params.seed, SYNTH_STREAM_SHIFT);
    for (q = 0; q < sizeof landmarks / sizeof landmarks[0]; q++) {
        const landmark_t *L = &landmarks[q];
        for (side = 0; side < (L->sided ? 2 : 1); side++) {
            char seg[SK_NAME_LEN];
            synth_marker_t *mk;
            const sk_segment_t *sg;
            sk_vec3_t d, nrm;
            int32_t si;
            float sy = side == 0 ? 1.0f : -1.0f;
            snprintf(seg, sizeof seg, "%s", L->segment);
            if (side == 1 && seg[0] == 'l' && seg[1] == '_') {
                seg[0] = 'r';
            }
            si = sk_model_find_segment(m, seg);
            if (si < 0) {
                snprintf(err, errlen, "--landmarks: model %s has no segment %s", m->name, seg);
                return -1;
            }
            if (k >= out->n_markers) {
                snprintf(err, errlen, "internal: more landmarks than the %d markers", out->n_markers);
                return -1;
            }
            sg = &m->seg[si];
            mk = &out->markers[k];
            if (sk_vec3_normalize(sg->end_m, &d) != SK_OK) {
                d = sk_vec3(0.0f, 0.0f, 1.0f);
            }
            if (sk_vec3_normalize(sk_vec3(L->dx, sy * L->dy, L->dz), &nrm) != SK_OK) {
                nrm = any_perp(d);
            }
            mk->segment = (int)si;
            mk->normal = nrm;
            mk->local_m = sk_vec3_add(sk_vec3_scale(sg->end_m, L->t), sk_vec3_scale(nrm, (float)(L->dist_m * scale)));
            marker_motion(out, mk, sg, d, nrm, &gs);
            snprintf(mk->label, sizeof mk->label, "%s", L->name);
            if (side == 1) {
                mk->label[0] = 'R';
            }
            k++;
        }
    }
    if (k != out->n_markers) {
        snprintf(err, errlen, "internal: placed %d of %d landmarks", k, out->n_markers);
        return -1;
    }
    return 0;
}

int synth_markers_place(synth_result_t *out, char *err, size_t errlen)
{
    const sk_model_t *m = &out->model;
    const int K = out->n_markers;
    const int quad = m->body == (uint32_t)SK_BODY_QUADRUPED;
    int count[SK_MAX_SEGMENTS];
    double w[SK_MAX_SEGMENTS];
    int used = 0;
    uint32_t s;
    int k;
    synth_rng_t g;
    synth_rng_t gs;

    if (out->params.landmarks != 0) {
        return landmarks_place(out, err, errlen);
    }
    synth_rng_seed(&g, out->params.seed, SYNTH_STREAM_MARKERS);
    synth_rng_seed(&gs, out->params.seed, SYNTH_STREAM_SHIFT);
    memset(count, 0, sizeof count);
    for (s = 0; s < m->n_segments; s++) {
        double L = (double)sk_vec3_norm(m->seg[s].end_m);
        w[s] = 2.0 * SYNTH_PI * (double)m->seg[s].radius_m * (L > 0.02 ? L : 0.02);
    }
    if ((uint32_t)K >= m->n_segments) {
        for (s = 0; s < m->n_segments; s++) {
            count[s] = 1;
        }
        used = (int)m->n_segments;
    } else {
        /* the head and each foot first (the k-means initialization needs them) */
        for (s = 0; s < m->n_segments && used < K; s++) {
            if (m->seg[s].role == (uint8_t)SK_ROLE_HEAD) {
                count[s] = 1;
                used++;
            }
        }
        for (s = 0; s < m->n_segments && used < K; s++) {
            if (m->seg[s].limb_level == 3U && m->seg[s].role == (uint8_t)SK_ROLE_HINDLIMB) {
                count[s] = 1;
                used++;
            }
        }
        for (s = 0; s < m->n_segments && used < K && quad; s++) {
            if (m->seg[s].limb_level == 3U && m->seg[s].role == (uint8_t)SK_ROLE_FORELIMB) {
                count[s] = 1;
                used++;
            }
        }
    }
    /* a biped gets the per-segment counts of a standard full-body protocol
     * (CMU's 41-marker set: 4 head, C7, T10/CLAV/STRN/RBAK, 4 pelvis, per
     * side shoulder + upper arm, elbow + forearm, 2 wrist + finger, knee +
     * thigh, shin + ankle, heel + toe + MT5), filled in priority order (feet,
     * hands, head, pelvis, the rest) as far as the marker budget goes; a
     * segment with one or two markers cannot fix its own rotation, which no
     * capture protocol accepts for the feet and hands */
    if (!quad && (m->body == (uint32_t)SK_BODY_BIPED)) {
        static const struct {
            const char *name;
            int n;
        } proto[] = {{"l_foot", 3}, {"r_foot", 3}, {"l_hand", 3}, {"r_hand", 3}, {"head", 4},
                     {"pelvis", 4}, {"thorax", 3}, {"l_shank", 2}, {"r_shank", 2}, {"l_thigh", 2},
                     {"r_thigh", 2}, {"l_forearm", 2}, {"r_forearm", 2}, {"l_upperarm", 2}, {"r_upperarm", 2},
                     {"neck", 1}, {"abdomen", 1}};
        size_t q;
        for (q = 0; q < sizeof proto / sizeof proto[0] && used < K; q++) {
            int32_t si = sk_model_find_segment(m, proto[q].name);
            if (si < 0) continue;
            while (count[si] < proto[q].n && used < K) {
                count[si]++;
                used++;
            }
        }
    }
    /* the rest by skin area: each marker goes to a segment drawn with
     * probability proportional to area / (1 + markers already there), which
     * spreads them by size without piling onto the trunk */
    while (used < K) {
        double sc[SK_MAX_SEGMENTS];
        double tot = 0.0;
        double r;
        for (s = 0; s < m->n_segments; s++) {
            sc[s] = w[s] / (1.0 + 0.5 * (double)count[s]);
            tot += sc[s];
        }
        r = synth_rng_uniform(&g) * tot;
        for (s = 0; s + 1U < m->n_segments && r >= sc[s]; s++) {
            r -= sc[s];
        }
        count[s]++;
        used++;
    }
    k = 0;
    for (s = 0; s < m->n_segments; s++) {
        const sk_segment_t *sg = &m->seg[s];
        int c;
        for (c = 0; c < count[s]; c++) {
            synth_marker_t *mk = &out->markers[k];
            sk_vec3_t d;
            sk_vec3_t e1, e2, nrm;
            double t, th, rad;
            int tries;
            double L = (double)sk_vec3_norm(sg->end_m);
            if (sk_vec3_normalize(sg->end_m, &d) != SK_OK) {
                d = sk_vec3(0.0f, 0.0f, 1.0f);
            }
            e1 = any_perp(d);
            e2 = sk_vec3_cross(d, e1);
            nrm = e1;
            t = 0.5;
            for (tries = 0; tries < 64; tries++) {
                th = synth_rng_range(&g, 0.0, 2.0 * SYNTH_PI);
                t = synth_rng_range(&g, 0.12, 0.88);
                nrm = sk_vec3_add(sk_vec3_scale(e1, (float)cos(th)), sk_vec3_scale(e2, (float)sin(th)));
                /* trunk markers of a quadruped sit on the back and flanks:
                 * nobody fixes a marker under the belly */
                if (!(quad && sg->role == (uint8_t)SK_ROLE_TRUNK && nrm.z < -0.35f)) {
                    /* markers are balls of 10-15 mm on bases: nobody sticks two
                     * on top of each other (2 cm apart at least, less on a
                     * small animal's short bones) */
                    sk_vec3_t cand = sk_vec3_add(sk_vec3_scale(d, (float)(t * L)),
                                                 sk_vec3_scale(nrm, sg->radius_m));
                    double sep = (0.5 * L < SYNTH_MIN_SPACING_M) ? 0.5 * L : SYNTH_MIN_SPACING_M;
                    int q, clash = 0;
                    for (q = 0; q < k; q++) {
                        if (out->markers[q].segment == (int)s &&
                            (double)sk_vec3_dist(out->markers[q].local_m, cand) < sep) {
                            clash = 1;
                        }
                    }
                    if (!clash || tries == 63) {
                        break;
                    }
                }
            }
            rad = (double)sg->radius_m * out->params.girth * synth_rng_range(&g, 0.9, 1.1);
            mk->segment = (int)s;
            mk->normal = nrm;
            mk->local_m = sk_vec3_add(sk_vec3_scale(d, (float)(t * L)), sk_vec3_scale(nrm, (float)rad));
            marker_motion(out, mk, sg, d, nrm, &gs);
            snprintf(mk->label, sizeof mk->label, "M%02d_%s", k + 1, sg->name);
            k++;
        }
    }
    if (k != K) {
        snprintf(err, errlen, "internal: placed %d of %d markers", k, K);
        return -1;
    }
    if (out->params.pairs_mm > 0.0) {
        place_pairs(out, &gs);
    }
    return 0;
}
