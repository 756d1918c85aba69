/*
 * test_label.c - the labeling stages of sk_label.c in isolation, driven
 * through the fields of sk_tracker_t they read and write: stage 1 (gated
 * optimal assignment to velocity-predicted positions of markers seen in the
 * previous frame), stage 2 (gated assignment of the leftovers to where the
 * current skeleton puts the other markers) and the new-marker candidates
 * (a ghost persisting on the body for new_marker_s becomes a marker).
 *
 * Distances are chosen a few mm clear of every gate, so no float tolerance
 * decides an outcome.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "skeltrack/sk_tracker.h"
#include "../../core/src/sk_internal.h"

static sk_tracker_t T;

/* a tracker on the human model at rest (frames valid), no markers */
static void fresh(void)
{
    sk_params_t p;
    uint32_t k;
    sk_params_default(&p);
    p.init_method = SK_INIT_EXTERNAL;
    assert_int_equal(sk_tracker_init(&T, &p, sk_model_human()), SK_OK);
    T.dt_s = 0.01f;
    T.n_markers = 0;
    T.n_valid = 0;
    for (k = 0; k < SK_MAX_MARKERS; k++) T.marker_obs[k] = -1;
}

static void add_marker(sk_vec3_t pos, sk_vec3_t vel_mps, uint8_t seen_last)
{
    sk_marker_t *mk = &T.marker[T.n_markers];
    memset(mk, 0, sizeof *mk);
    mk->active = 1U;
    mk->seen_last = seen_last;
    mk->pos_m = pos;
    mk->vel_mps = vel_mps;
    T.marker_obs[T.n_markers] = -1;
    T.n_markers++;
}

static void add_obs(sk_vec3_t z)
{
    T.obs[T.n_valid] = z;
    T.obs_state[T.n_valid] = SK_OBS_VALID;
    T.obs_label[T.n_valid] = SK_LABEL_NONE;
    T.n_valid++;
}

static sk_vec3_t zero(void)
{
    return sk_vec3(0.0f, 0.0f, 0.0f);
}

static void test_pred_gate(void **state)
{
    sk_vec3_t c = sk_vec3(0.3f, -0.2f, 1.1f);
    (void)state;
    /* inside the gate (27 mm < 30 mm): labeled, both directions of the link set */
    fresh();
    assert_true(T.params.gate_pred_m == 0.03f); /* the documented default the distances are chosen for */
    add_marker(c, zero(), 1U);
    add_obs(sk_vec3_add(c, sk_vec3(0.0f, 0.027f, 0.0f)));
    sk_label_stage_pred(&T);
    assert_int_equal(T.obs_label[0], 0);
    assert_int_equal(T.marker_obs[0], 0);
    /* beyond the gate (33 mm): not labeled, even though it is the only choice */
    fresh();
    add_marker(c, zero(), 1U);
    add_obs(sk_vec3_add(c, sk_vec3(0.0f, 0.0f, -0.033f)));
    sk_label_stage_pred(&T);
    assert_int_equal(T.obs_label[0], SK_LABEL_NONE);
    assert_int_equal(T.marker_obs[0], -1);
    /* the gate is the parameter: widened to 4 cm, the same point is labeled */
    fresh();
    T.params.gate_pred_m = 0.04f;
    add_marker(c, zero(), 1U);
    add_obs(sk_vec3_add(c, sk_vec3(0.0f, 0.0f, -0.033f)));
    sk_label_stage_pred(&T);
    assert_int_equal(T.obs_label[0], 0);
    /* the gate is around the velocity prediction, not the last position:
     * 1 m/s for 10 ms is 1 cm; the point 3.5 cm from the last position is 2.5 cm
     * from the prediction (speed term of the gate off here, tested below) */
    fresh();
    T.params.gate_speed_k = 0.0f;
    add_marker(c, sk_vec3(1.0f, 0.0f, 0.0f), 1U);
    add_obs(sk_vec3_add(c, sk_vec3(0.035f, 0.0f, 0.0f)));
    sk_label_stage_pred(&T);
    assert_int_equal(T.obs_label[0], 0);
    /* ... and the other way: 2.5 cm behind the last position is 3.5 cm from the prediction */
    fresh();
    T.params.gate_speed_k = 0.0f;
    add_marker(c, sk_vec3(1.0f, 0.0f, 0.0f), 1U);
    add_obs(sk_vec3_add(c, sk_vec3(-0.025f, 0.0f, 0.0f)));
    sk_label_stage_pred(&T);
    assert_int_equal(T.obs_label[0], SK_LABEL_NONE);
}

/* the stage-1 gate grows with the predicted step: gate_pred_m + gate_speed_k |v dt| */
static void test_pred_gate_speed(void **state)
{
    sk_vec3_t c = sk_vec3(0.3f, -0.2f, 1.1f);
    int k;
    (void)state;
    for (k = 0; k < 2; k++) {
        /* 2 m/s: a 2 cm step; with k = 0.5 the gate is 3 + 1 = 4 cm, so a point
         * 3.7 cm off the prediction is labeled, with k = 0 (3 cm) it is not */
        fresh();
        T.params.gate_pred_m = 0.03f;
        T.params.gate_speed_k = (k == 0) ? 0.5f : 0.0f;
        add_marker(c, sk_vec3(0.0f, 2.0f, 0.0f), 1U);
        add_obs(sk_vec3_add(c, sk_vec3(0.037f, 0.02f, 0.0f)));
        sk_label_stage_pred(&T);
        assert_int_equal(T.obs_label[0], (k == 0) ? 0 : SK_LABEL_NONE);
    }
    /* a still marker keeps the plain gate even with k = 0.5 */
    fresh();
    T.params.gate_pred_m = 0.03f;
    T.params.gate_speed_k = 0.5f;
    add_marker(c, zero(), 1U);
    add_obs(sk_vec3_add(c, sk_vec3(0.0f, 0.0f, 0.033f)));
    sk_label_stage_pred(&T);
    assert_int_equal(T.obs_label[0], SK_LABEL_NONE);
}

/* Stage 1's segment shift: three markers of a hand 36-40 mm apart, moving
 * 6 m/s, whose points all lie 36 mm off their velocity predictions (one
 * hidden). Alone, the assignment gives the hidden marker's neighbour's point
 * away (C takes A's, A is left out: cheaper than two matches at 36 mm); one
 * translation explains A and B at once and both are right. Not with two
 * rows on the segment, and not when no shift explains more than none. */
static void seg_setup(int32_t s, sk_vec3_t e, uint32_t n_on_seg)
{
    sk_vec3_t c0 = sk_vec3(0.3f, -0.2f, 1.1f);
    sk_vec3_t off[3] = {{0.0f, 0.0f, 0.0f}, {0.04f, 0.0f, 0.0f}, {0.02f, 0.035f, 0.0f}};
    sk_vec3_t back = sk_vec3(-0.06f, 0.0f, 0.0f);
    uint32_t k;
    fresh();
    for (k = 0U; k < 3U; k++) {
        add_marker(sk_vec3_add(sk_vec3_add(c0, off[k]), back), sk_vec3(6.0f, 0.0f, 0.0f), 1U);
        T.marker[k].segment = (uint8_t)((k < n_on_seg) ? s : 0);
    }
    add_obs(sk_vec3_add(sk_vec3_add(c0, off[0]), e)); /* A's point */
    add_obs(sk_vec3_add(sk_vec3_add(c0, off[1]), e)); /* B's point; C hidden */
}

static void test_segment_shift(void **state)
{
    const sk_model_t *m = sk_model_human();
    int32_t s = sk_model_find_segment(m, "l_hand");
    sk_vec3_t e = sk_vec3(0.03f, 0.02f, 0.0f);
    (void)state;
    assert_true(s > 0);
    /* shifted: A and B right, C left out */
    seg_setup(s, e, 3U);
    assert_true(T.params.gate_pred_m == 0.03f);
    assert_true(T.params.gate_speed_k == 0.5f);
    sk_label_stage_pred(&T);
    assert_int_equal(T.marker_obs[0], 0);
    assert_int_equal(T.marker_obs[1], 1);
    assert_int_equal(T.marker_obs[2], -1);
    assert_int_equal(T.count.segment_shifts, 1);
    /* C on another segment (two rows on the hand): no shift, and the
     * assignment alone gives C A's point */
    seg_setup(s, e, 2U);
    sk_label_stage_pred(&T);
    assert_int_equal(T.count.segment_shifts, 0);
    assert_int_equal(T.marker_obs[2], 0);
    assert_int_equal(T.marker_obs[0], -1);
    /* the points 12 mm off (within the 15 mm): no shift explains more than
     * none, nothing moves, and the labels are right */
    seg_setup(s, sk_vec3(0.012f, 0.0f, 0.0f), 3U);
    sk_label_stage_pred(&T);
    assert_int_equal(T.count.segment_shifts, 0);
    assert_int_equal(T.marker_obs[0], 0);
    assert_int_equal(T.marker_obs[1], 1);
}

/* a pair of markers 3 cm apart whose points both fall 2.4 cm short of their
 * predictions (a foot decelerating at heel strike): matched each to its own
 * (2 x 2.4^2 = 11.5 cm^2), not the front marker to the back one's point 0.6
 * cm off with the back marker left out (0.36 + gate_miss_k x 9 cm^2, which
 * is the cheaper with gate_miss_k = 1) */
static void test_pred_pair_miss_cost(void **state)
{
    sk_vec3_t c = sk_vec3(0.3f, -0.2f, 1.1f);
    int k;
    (void)state;
    for (k = 0; k < 2; k++) {
        fresh();
        assert_true(T.params.gate_miss_k == 2.0f); /* the documented default */
        T.params.gate_speed_k = 0.0f;
        if (k == 1) {
            T.params.gate_miss_k = 1.0f;
        }
        add_marker(c, zero(), 1U);
        add_marker(sk_vec3_add(c, sk_vec3(0.03f, 0.0f, 0.0f)), zero(), 1U);
        add_obs(sk_vec3_add(c, sk_vec3(-0.024f, 0.0f, 0.0f)));
        add_obs(sk_vec3_add(c, sk_vec3(0.006f, 0.0f, 0.0f)));
        sk_label_stage_pred(&T);
        if (k == 0) {
            assert_int_equal(T.obs_label[0], 0);
            assert_int_equal(T.obs_label[1], 1);
        } else {
            assert_int_equal(T.obs_label[0], SK_LABEL_NONE);
            assert_int_equal(T.obs_label[1], 0);
            assert_int_equal(T.marker_obs[1], -1);
        }
    }
}

static void test_pred_only_seen_active(void **state)
{
    sk_vec3_t c = sk_vec3(0.0f, 0.0f, 1.0f);
    (void)state;
    fresh();
    add_marker(c, zero(), 0U);                                  /* not seen last frame */
    add_marker(sk_vec3_add(c, sk_vec3(0.2f, 0.0f, 0.0f)), zero(), 1U);
    T.marker[1].active = 0U;                                    /* inactive */
    add_marker(sk_vec3_add(c, sk_vec3(0.4f, 0.0f, 0.0f)), zero(), 1U);
    add_obs(c);
    add_obs(sk_vec3_add(c, sk_vec3(0.2f, 0.0f, 0.0f)));
    add_obs(sk_vec3_add(c, sk_vec3(0.4f, 0.0f, 0.0f)));
    sk_label_stage_pred(&T);
    assert_int_equal(T.obs_label[0], SK_LABEL_NONE);
    assert_int_equal(T.obs_label[1], SK_LABEL_NONE);
    assert_int_equal(T.obs_label[2], 2);
    assert_int_equal(T.marker_obs[0], -1);
    assert_int_equal(T.marker_obs[1], -1);
    assert_int_equal(T.marker_obs[2], 2);
    /* invalid, duplicate and already labeled observations are never reassigned */
    fresh();
    add_marker(c, zero(), 1U);
    add_marker(sk_vec3_add(c, sk_vec3(0.1f, 0.0f, 0.0f)), zero(), 1U);
    add_marker(sk_vec3_add(c, sk_vec3(0.2f, 0.0f, 0.0f)), zero(), 1U);
    add_obs(c);
    T.obs_state[0] = SK_OBS_INVALID;
    T.obs_label[0] = SK_LABEL_INVALID;
    add_obs(sk_vec3_add(c, sk_vec3(0.1f, 0.0f, 0.0f)));
    T.obs_state[1] = SK_OBS_DUPLICATE;
    T.obs_label[1] = SK_LABEL_DUPLICATE;
    add_obs(sk_vec3_add(c, sk_vec3(0.2f, 0.0f, 0.0f)));
    T.obs_label[2] = 7; /* labeled by an earlier stage */
    sk_label_stage_pred(&T);
    assert_int_equal(T.obs_label[0], SK_LABEL_INVALID);
    assert_int_equal(T.obs_label[1], SK_LABEL_DUPLICATE);
    assert_int_equal(T.obs_label[2], 7);
    assert_int_equal(T.marker_obs[0], -1);
    assert_int_equal(T.marker_obs[1], -1);
    assert_int_equal(T.marker_obs[2], -1);
}

/*
 * Two markers 11 mm apart whose velocities cross their predictions: A was at
 * x = 11 mm moving to 0, B at 0 moving to 11 mm. Observations at -9 mm and
 * +5 mm. Squared costs (mm^2): A-lo 81, A-hi 25, B-lo 400, B-hi 36.
 *   greedy by row (A first) or by smallest cost: A-hi, B-lo = 425
 *   optimal:                                    A-lo, B-hi = 117
 *   by last position instead of prediction:     A-hi, B-lo
 * Only the optimal assignment on predicted positions gives A-lo, B-hi.
 */
static void test_pred_optimal_not_greedy(void **state)
{
    sk_vec3_t c = sk_vec3(-0.4f, 0.8f, 0.9f);
    int order;
    (void)state;
    for (order = 0; order < 2; order++) {
        uint32_t lo, hi;
        fresh();
        add_marker(sk_vec3_add(c, sk_vec3(0.011f, 0.0f, 0.0f)), sk_vec3(-1.1f, 0.0f, 0.0f), 1U); /* A */
        add_marker(c, sk_vec3(1.1f, 0.0f, 0.0f), 1U);                                         /* B */
        if (order == 0) {
            add_obs(sk_vec3_add(c, sk_vec3(-0.009f, 0.0f, 0.0f)));
            add_obs(sk_vec3_add(c, sk_vec3(0.005f, 0.0f, 0.0f)));
            lo = 0;
            hi = 1;
        } else {
            add_obs(sk_vec3_add(c, sk_vec3(0.005f, 0.0f, 0.0f)));
            add_obs(sk_vec3_add(c, sk_vec3(-0.009f, 0.0f, 0.0f)));
            lo = 1;
            hi = 0;
        }
        sk_label_stage_pred(&T);
        assert_int_equal(T.obs_label[lo], 0);
        assert_int_equal(T.obs_label[hi], 1);
        assert_int_equal(T.marker_obs[0], (int16_t)lo);
        assert_int_equal(T.marker_obs[1], (int16_t)hi);
    }
}

/* more markers than points and more points than markers: each point its nearest */
static void test_pred_unbalanced(void **state)
{
    uint32_t k;
    (void)state;
    fresh();
    for (k = 0; k < 5; k++) add_marker(sk_vec3(0.1f * (float)k, 0.0f, 1.0f), zero(), 1U);
    add_obs(sk_vec3(0.402f, 0.0f, 1.0f));
    add_obs(sk_vec3(0.099f, 0.003f, 1.0f));
    add_obs(sk_vec3(0.2f, 0.0f, 1.004f));
    sk_label_stage_pred(&T);
    assert_int_equal(T.obs_label[0], 4);
    assert_int_equal(T.obs_label[1], 1);
    assert_int_equal(T.obs_label[2], 2);
    assert_int_equal(T.marker_obs[0], -1);
    assert_int_equal(T.marker_obs[3], -1);
    fresh();
    add_marker(sk_vec3(0.0f, 0.0f, 1.0f), zero(), 1U);
    add_marker(sk_vec3(0.5f, 0.0f, 1.0f), zero(), 1U);
    for (k = 0; k < 20; k++) add_obs(sk_vec3(-1.0f + 0.1f * (float)k, 0.3f, 1.0f)); /* 30 cm off: ghosts */
    add_obs(sk_vec3(0.5f, 0.001f, 1.0f));
    add_obs(sk_vec3(0.0f, -0.002f, 1.0f));
    sk_label_stage_pred(&T);
    for (k = 0; k < 20; k++) assert_int_equal(T.obs_label[k], SK_LABEL_NONE);
    assert_int_equal(T.obs_label[20], 1);
    assert_int_equal(T.obs_label[21], 0);
}

/* A fresh tracker with stage 2's gates and marker 0 on segment seg_name at
 * offset off; returns marker 0's predicted point. */
static sk_vec3_t stage2_marker0(const char *seg_name, sk_vec3_t off, float gate_m, float wide_m)
{
    int32_t s = sk_model_find_segment(sk_model_human(), seg_name);
    fresh();
    T.params.gate_skel_m = gate_m;
    T.params.gate_skel_wide_m = wide_m;
    add_marker(sk_vec3(5.0f, 5.0f, 5.0f), zero(), 0U);
    T.marker[0].segment = (uint8_t)s;
    T.marker[0].off_m = off;
    return sk_frames_point(&T.frames, (uint32_t)s, off);
}

/* stage 2: markers not labeled yet, against the skeleton's prediction */
static void test_stage_skeleton(void **state)
{
    const sk_model_t *m = sk_model_human();
    int32_t s = sk_model_find_segment(m, "l_forearm");
    sk_vec3_t off = sk_vec3(0.035f, 0.0f, -0.1f);
    sk_vec3_t pw;
    (void)state;
    /* marker 0: on the forearm, not seen last frame (far from where it was) */
    pw = stage2_marker0("l_forearm", off, 0.04f, 0.04f);
    /* marker 1: same prediction but already labeled this frame -> not a row */
    add_marker(sk_vec3(5.0f, 5.0f, 5.0f), zero(), 0U);
    T.marker[1].segment = (uint8_t)s;
    T.marker[1].off_m = sk_vec3(0.035f, 0.0f, -0.2f);
    T.marker_obs[1] = 2;
    add_obs(sk_vec3_add(pw, sk_vec3(0.0f, 0.036f, 0.0f))); /* 36 mm < gate_skel 40 mm */
    add_obs(sk_vec3_add(sk_frames_point(&T.frames, (uint32_t)s, T.marker[1].off_m), sk_vec3(0.0f, 0.0f, 0.001f)));
    add_obs(sk_vec3(9.0f, 9.0f, 9.0f));
    T.obs_label[2] = 1;
    assert_int_equal(sk_label_stage_skeleton(&T), 1);
    assert_int_equal(T.obs_label[0], 0);
    assert_int_equal(T.marker_obs[0], 0);
    assert_int_equal(T.obs_label[1], SK_LABEL_NONE); /* marker 1 was not a row */
    assert_int_equal(T.marker_obs[1], 2);
    /* beyond gate_skel_m (44 mm > 40 mm): nothing, when the segment has
     * another labeled marker (its prediction is good, the narrow gate applies) */
    fresh();
    T.params.gate_skel_m = 0.04f;
    T.params.gate_skel_wide_m = 0.08f;
    add_marker(sk_vec3(5.0f, 5.0f, 5.0f), zero(), 0U);
    T.marker[0].segment = (uint8_t)s;
    T.marker[0].off_m = off;
    add_marker(sk_vec3(5.0f, 5.0f, 5.0f), zero(), 0U);
    T.marker[1].segment = (uint8_t)s;
    T.marker_obs[1] = 1;
    add_obs(sk_vec3_add(pw, sk_vec3(0.0f, 0.044f, 0.0f)));
    add_obs(sk_vec3(9.0f, 9.0f, 9.0f));
    T.obs_label[1] = 1;
    assert_int_equal(sk_label_stage_skeleton(&T), 0);
    assert_int_equal(T.obs_label[0], SK_LABEL_NONE);
    /* the same point when no marker of the segment is labeled: the wide gate (8 cm) */
    fresh();
    T.params.gate_skel_m = 0.04f;
    T.params.gate_skel_wide_m = 0.08f;
    add_marker(sk_vec3(5.0f, 5.0f, 5.0f), zero(), 0U);
    T.marker[0].segment = (uint8_t)s;
    T.marker[0].off_m = off;
    add_obs(sk_vec3_add(pw, sk_vec3(0.0f, 0.044f, 0.0f)));
    assert_int_equal(sk_label_stage_skeleton(&T), 1);
    assert_int_equal(T.obs_label[0], 0);
    /* and beyond the wide gate (85 mm): nothing */
    fresh();
    T.params.gate_skel_m = 0.04f;
    T.params.gate_skel_wide_m = 0.08f;
    add_marker(sk_vec3(5.0f, 5.0f, 5.0f), zero(), 0U);
    T.marker[0].segment = (uint8_t)s;
    T.marker[0].off_m = off;
    add_obs(sk_vec3_add(pw, sk_vec3(0.0f, 0.0f, 0.085f)));
    assert_int_equal(sk_label_stage_skeleton(&T), 0);
    /* inactive markers are not predicted */
    fresh();
    add_marker(sk_vec3(5.0f, 5.0f, 5.0f), zero(), 0U);
    T.marker[0].segment = (uint8_t)s;
    T.marker[0].off_m = off;
    T.marker[0].active = 0U;
    add_obs(pw);
    assert_int_equal(sk_label_stage_skeleton(&T), 0);
    assert_int_equal(T.obs_label[0], SK_LABEL_NONE);
}

/* stage 2 on a segment that holds no label: a marker is offered only where
 * its point is clear. Marker 0 predicted at pw; a point 10 mm off it and a
 * second point at 30 mm (squared ratio 0.11 < 0.35: clear), at 15 mm (0.44:
 * not clear); a second marker of the segment predicted 15 mm from the first
 * point (its squared distance 2.25 x marker 0's < 1 / 0.35: not clear); and
 * the 15 mm second point when the segment holds a label (no test then). */
static void clear_setup(float second_mm, bool rival, bool held_seg)
{
    int32_t s = sk_model_find_segment(sk_model_human(), "l_hand");
    sk_vec3_t off = sk_vec3(0.03f, 0.0f, -0.05f);
    sk_vec3_t pw = stage2_marker0("l_hand", off, 0.06f, 0.06f);
    add_obs(sk_vec3_add(pw, sk_vec3(0.0f, 0.010f, 0.0f)));
    add_obs(sk_vec3_add(pw, sk_vec3(0.0f, -0.001f * second_mm, 0.0f)));
    if (rival) {
        /* predicted 15 mm from point 0 (and 43 mm from point 1 at 30 mm) */
        add_marker(sk_vec3(5.0f, 5.0f, 5.0f), zero(), 0U);
        T.marker[1].segment = (uint8_t)s;
        T.marker[1].off_m = sk_mat3_tmulv(T.frames.rmat[s],
                                          sk_vec3_sub(sk_vec3_add(pw, sk_vec3(0.0f, 0.010f, 0.015f)), T.frames.pos_m[s]));
    }
    if (held_seg) {
        /* a third marker of the segment labeled on a third point */
        uint32_t k = T.n_markers;
        add_marker(sk_vec3(5.0f, 5.0f, 5.0f), zero(), 0U);
        T.marker[k].segment = (uint8_t)s;
        T.marker[k].off_m = sk_vec3(0.0f, 0.0f, -0.09f);
        add_obs(sk_frames_point(&T.frames, (uint32_t)s, T.marker[k].off_m));
        T.marker_obs[k] = 2;
        T.obs_label[2] = (int16_t)k;
    }
}

static void test_stage_skeleton_clear(void **state)
{
    (void)state;
    clear_setup(30.0f, false, false);
    assert_int_equal(sk_label_stage_skeleton(&T), 1);
    assert_int_equal(T.obs_label[0], 0);
    clear_setup(15.0f, false, false);
    assert_int_equal(sk_label_stage_skeleton(&T), 0);
    assert_int_equal(T.obs_label[0], SK_LABEL_NONE);
    assert_int_equal(T.obs_label[1], SK_LABEL_NONE);
    clear_setup(30.0f, true, false);
    assert_int_equal(sk_label_stage_skeleton(&T), 0);
    assert_int_equal(T.obs_label[0], SK_LABEL_NONE);
    clear_setup(15.0f, false, true);
    assert_int_equal(sk_label_stage_skeleton(&T), 1);
    assert_int_equal(T.obs_label[0], 0);
}

/* The move check after a solve: a label whose point lies where an unlabeled
 * marker of the same segment should be (and far from its own marker) moves
 * to that marker once it has sat there after three solves in a row; not when
 * the point is near its own marker, not when two unlabeled markers are about
 * as near, not to a marker of another segment. Distances: own 30 mm
 * (> 15 mm), the other 3 mm (9 mm^2 < 0.25 * 900 mm^2). */
static void move_setup(int32_t s, int32_t s_other)
{
    sk_vec3_t off_a = sk_vec3(0.035f, 0.0f, -0.10f);
    sk_vec3_t off_b = sk_vec3(0.035f, 0.0f, -0.13f);
    fresh();
    add_marker(sk_vec3(5.0f, 5.0f, 5.0f), zero(), 1U); /* 0: labeled */
    T.marker[0].segment = (uint8_t)s;
    T.marker[0].off_m = off_a;
    add_marker(sk_vec3(5.0f, 5.0f, 5.0f), zero(), 0U); /* 1: unlabeled */
    T.marker[1].segment = (uint8_t)s_other;
    T.marker[1].off_m = off_b;
    add_obs(sk_vec3_add(sk_frames_point(&T.frames, (uint32_t)s_other, off_b), sk_vec3(0.0f, 0.003f, 0.0f)));
    T.obs_label[0] = 0;
    T.marker_obs[0] = 0;
}

/* three frames of the move check that must leave the label where it is */
static void three_checks(void)
{
    uint32_t k;
    for (k = 0; k < 3U; k++) {
        assert_int_equal(sk_label_move_check(&T), 0);
    }
}

static void test_move_check(void **state)
{
    const sk_model_t *m = sk_model_human();
    int32_t s = sk_model_find_segment(m, "l_forearm");
    int32_t s2 = sk_model_find_segment(m, "r_forearm");
    uint32_t before;
    (void)state;
    assert_true((s >= 0) && (s2 >= 0));
    /* the point sits on marker 1's place: the label moves in the third frame */
    move_setup(s, s);
    before = T.count.labels_moved;
    assert_int_equal(sk_label_move_check(&T), 0);
    assert_int_equal(sk_label_move_check(&T), 0);
    assert_int_equal(T.obs_label[0], 0);
    assert_int_equal(sk_label_move_check(&T), 1);
    assert_int_equal(T.obs_label[0], 1);
    assert_int_equal(T.marker_obs[1], 0);
    assert_int_equal(T.marker_obs[0], -1);
    assert_int_equal(T.count.labels_moved, before + 1U);
    /* the point near its own marker (within 15 mm): it stays */
    move_setup(s, s);
    T.marker[0].off_m = sk_vec3(0.035f, 0.0f, -0.12f); /* 10 mm from the point's place */
    three_checks();
    assert_int_equal(T.obs_label[0], 0);
    assert_int_equal(T.marker_obs[1], -1);
    /* a second unlabeled marker of the segment about as near: ambiguous, it stays */
    move_setup(s, s);
    add_marker(sk_vec3(5.0f, 5.0f, 5.0f), zero(), 0U);
    T.marker[2].segment = (uint8_t)s;
    T.marker[2].off_m = sk_vec3(0.035f, 0.0f, -0.131f); /* 1 mm from marker 1 */
    three_checks();
    assert_int_equal(T.obs_label[0], 0);
    /* the near unlabeled marker rides another segment: not a neighbour, it stays */
    move_setup(s, s2);
    three_checks();
    assert_int_equal(T.obs_label[0], 0);
    assert_int_equal(T.marker_obs[1], -1);
    /* an inactive marker is not a target */
    move_setup(s, s);
    T.marker[1].active = 0U;
    three_checks();
    assert_int_equal(T.obs_label[0], 0);
    /* an interrupted run starts again: two frames on marker 1's place, one
     * near its own (the run resets), then two more are not enough */
    move_setup(s, s);
    assert_int_equal(sk_label_move_check(&T), 0);
    assert_int_equal(sk_label_move_check(&T), 0);
    T.marker[0].off_m = sk_vec3(0.035f, 0.0f, -0.13f);
    assert_int_equal(sk_label_move_check(&T), 0);
    T.marker[0].off_m = sk_vec3(0.035f, 0.0f, -0.10f);
    assert_int_equal(sk_label_move_check(&T), 0);
    assert_int_equal(sk_label_move_check(&T), 0);
    assert_int_equal(T.obs_label[0], 0);
    assert_int_equal(sk_label_move_check(&T), 1);
    assert_int_equal(T.obs_label[0], 1);
}

/* The exchange check: three markers of the left hand with slow offsets A
 * (0, 0, 0), B (40, 0, 0) and C (0, 60, 0) mm (AC 60 mm, BC 72.1 mm), and
 * their points 1 m away turned however (only distances count). Labels as
 * given by lab[] (marker -> point). */
static void xchg_setup(int32_t s, sk_vec3_t c_off, const int16_t *lab, sk_vec3_t c_shift)
{
    sk_vec3_t off[3];
    sk_vec3_t base = sk_vec3(1.0f, -0.5f, 1.2f);
    uint32_t k;
    off[0] = sk_vec3(0.0f, 0.0f, 0.0f);
    off[1] = sk_vec3(0.04f, 0.0f, 0.0f);
    off[2] = c_off;
    fresh();
    for (k = 0; k < 3U; k++) {
        /* the points: the offsets turned 90 degrees about z */
        sk_vec3_t z = sk_vec3_add(base, sk_vec3(-off[k].y, off[k].x, off[k].z));
        add_marker(z, zero(), 1U);
        T.marker[k].segment = (uint8_t)s;
        T.marker[k].off_slow_m = off[k];
        T.marker[k].off_m = off[k];
        add_obs((k == 2U) ? sk_vec3_add(z, c_shift) : z);
    }
    for (k = 0; k < 3U; k++) {
        T.marker_obs[k] = lab[k];
        if (lab[k] >= 0) {
            T.obs_label[lab[k]] = (int16_t)k;
        }
    }
}

/* SK_XCHG_FRAMES checks that must leave every label where it is */
static void xchg_none(void)
{
    uint32_t k;
    for (k = 0; k < 6U; k++) {
        assert_int_equal(sk_label_exchange_check(&T), 0);
    }
    assert_int_equal(T.count.labels_exchanged, 0);
}

static void test_exchange_check(void **state)
{
    const sk_model_t *m = sk_model_human();
    int32_t s = sk_model_find_segment(m, "l_hand");
    int32_t s2 = sk_model_find_segment(m, "l_forearm");
    static const int16_t swapped[3] = {1, 0, 2};
    static const int16_t right[3] = {0, 1, 2};
    static const int16_t two[3] = {1, 0, -1};
    sk_vec3_t c = sk_vec3(0.0f, 0.06f, 0.0f);
    sk_vec3_t none = zero();
    uint32_t k;
    (void)state;
    assert_true((s >= 0) && (s2 >= 0));
    /* A and B exchanged (each 12.1 mm off its distance to C, exact
     * exchanged): back in the fourth frame, not before */
    xchg_setup(s, c, swapped, none);
    for (k = 0; k < 3U; k++) {
        assert_int_equal(sk_label_exchange_check(&T), 0);
        assert_int_equal(T.marker_obs[0], 1);
    }
    assert_int_equal(sk_label_exchange_check(&T), 1);
    assert_int_equal(T.marker_obs[0], 0);
    assert_int_equal(T.marker_obs[1], 1);
    assert_int_equal(T.obs_label[0], 0);
    assert_int_equal(T.obs_label[1], 1);
    assert_int_equal(T.marker_obs[2], 2);
    assert_int_equal(T.count.labels_exchanged, 1);
    /* then nothing more to do */
    for (k = 0; k < 6U; k++) {
        assert_int_equal(sk_label_exchange_check(&T), 0);
    }
    /* labels right: nothing */
    xchg_setup(s, c, right, none);
    xchg_none();
    /* C as far from A as from B: the exchange cannot be seen */
    xchg_setup(s, sk_vec3(0.02f, 0.06f, 0.0f), swapped, none);
    xchg_none();
    /* no third label on the segment, and no point for it: nothing */
    xchg_setup(s, c, two, none);
    T.obs_state[2] = SK_OBS_INVALID;
    xchg_none();
    /* no third label, but C's point unlabeled: it stands in for C (as the
     * labels are, it misses C's distances by 12.1 mm twice: 17.1 mm, over
     * SK_XCHG_POINT_OFF_M) */
    xchg_setup(s, c, two, none);
    for (k = 0; k < 3U; k++) {
        assert_int_equal(sk_label_exchange_check(&T), 0);
    }
    assert_int_equal(sk_label_exchange_check(&T), 1);
    assert_int_equal(T.marker_obs[0], 0);
    assert_int_equal(T.marker_obs[1], 1);
    assert_int_equal(T.obs_label[2], SK_LABEL_NONE); /* stage 2's to give */
    /* C at (10, 60, 0) mm: AC 60.8, BC 67.1 mm. Labeled, C shows the exchange
     * (8.9 mm as the labels are); as a stand-in point that is too little */
    xchg_setup(s, sk_vec3(0.01f, 0.06f, 0.0f), swapped, none);
    for (k = 0; k < 3U; k++) {
        assert_int_equal(sk_label_exchange_check(&T), 0);
    }
    assert_int_equal(sk_label_exchange_check(&T), 1);
    xchg_setup(s, sk_vec3(0.01f, 0.06f, 0.0f), two, none);
    xchg_none();
    /* ... not when another unlabeled point fits C's distances as they are */
    xchg_setup(s, c, two, none);
    add_obs(sk_vec3_add(T.obs[1], sk_vec3(-0.06f, 0.0f, 0.0f))); /* 60 mm from A's point (AC), 72.1 from B's */
    xchg_none();
    /* the third marker rides another segment */
    xchg_setup(s, c, swapped, none);
    T.marker[2].segment = (uint8_t)s2;
    xchg_none();
    /* C's point 5 mm off: exchanged, the two distances still miss by 5.0
     * and 4.2 mm (42.8 mm^2, over SK_XCHG_FIT_M^2 = 9 mm^2), though far
     * better than as they are (316 mm^2) */
    xchg_setup(s, c, swapped, sk_vec3(-0.005f, 0.0f, 0.0f));
    xchg_none();
    /* an interrupted run starts again */
    xchg_setup(s, c, swapped, none);
    assert_int_equal(sk_label_exchange_check(&T), 0);
    assert_int_equal(sk_label_exchange_check(&T), 0);
    assert_int_equal(sk_label_exchange_check(&T), 0);
    T.marker_obs[2] = -1; /* C and its point gone for a frame */
    T.obs_label[2] = SK_LABEL_NONE;
    T.obs_state[2] = SK_OBS_INVALID;
    assert_int_equal(sk_label_exchange_check(&T), 0);
    T.obs_state[2] = SK_OBS_VALID;
    T.marker_obs[2] = 2;
    T.obs_label[2] = 2;
    for (k = 0; k < 3U; k++) {
        assert_int_equal(sk_label_exchange_check(&T), 0);
    }
    assert_int_equal(sk_label_exchange_check(&T), 1);
    assert_int_equal(T.marker_obs[0], 0);
}

/* The claim check: the hand's A, B, C as in xchg_setup, all points right but
 * C's point held by marker D of the forearm (offset (0, 0, 0.2) m there),
 * labeled in 10 frames against C's 100.
 * With e_off, a forearm marker E labeled on a new point whose distance to
 * C's point is e_dist against |R_D - R_E| = 0.1 m. */
static void claim_setup(int32_t s, int32_t s2, bool with_e, float e_dist)
{
    static const int16_t two_right[3] = {0, 1, -1};
    xchg_setup(s, sk_vec3(0.0f, 0.06f, 0.0f), two_right, zero());
    add_marker(T.obs[2], zero(), 1U);
    T.marker[3].segment = (uint8_t)s2;
    T.marker[3].off_slow_m = sk_vec3(0.0f, 0.0f, 0.2f);
    T.marker[3].off_m = T.marker[3].off_slow_m;
    T.marker_obs[3] = 2;
    T.obs_label[2] = 3;
    T.marker[2].seen_frames = 100U; /* C has the longer record of labels */
    T.marker[3].seen_frames = 10U;
    if (with_e) {
        add_marker(zero(), zero(), 1U);
        T.marker[4].segment = (uint8_t)s2;
        T.marker[4].off_slow_m = sk_vec3(0.0f, 0.0f, 0.1f);
        T.marker[4].off_m = T.marker[4].off_slow_m;
        add_obs(sk_vec3_add(T.obs[2], sk_vec3(0.0f, 0.0f, e_dist)));
        T.marker_obs[4] = 3;
        T.obs_label[3] = 4;
    }
}

/* SK_XCHG_FRAMES claim checks that must leave every label where it is */
static void claim_none(void)
{
    xchg_none();
    assert_int_equal(T.count.labels_claimed, 0);
    assert_int_equal(T.marker_obs[2], -1);
}

static void test_claim_check(void **state)
{
    const sk_model_t *m = sk_model_human();
    int32_t s = sk_model_find_segment(m, "l_hand");
    int32_t s2 = sk_model_find_segment(m, "l_forearm");
    uint32_t k;
    (void)state;
    assert_true((s >= 0) && (s2 >= 0));
    /* C's point fits C's distances to A and B exactly, D has nothing to be
     * measured against: C takes it in the fourth frame, not before */
    claim_setup(s, s2, false, 0.0f);
    for (k = 0; k < 3U; k++) {
        assert_int_equal(sk_label_exchange_check(&T), 0);
        assert_int_equal(T.marker_obs[3], 2);
    }
    assert_int_equal(sk_label_exchange_check(&T), 1);
    assert_int_equal(T.marker_obs[2], 2);
    assert_int_equal(T.obs_label[2], 2);
    assert_int_equal(T.marker_obs[3], -1);
    assert_int_equal(T.count.labels_claimed, 1);
    assert_int_equal(T.count.labels_exchanged, 0);
    for (k = 0; k < 6U; k++) {
        assert_int_equal(sk_label_exchange_check(&T), 0);
    }
    /* D's distance to E misses its offsets' by 20 mm: claimed too */
    claim_setup(s, s2, true, 0.12f);
    for (k = 0; k < 3U; k++) {
        assert_int_equal(sk_label_exchange_check(&T), 0);
    }
    assert_int_equal(sk_label_exchange_check(&T), 1);
    assert_int_equal(T.marker_obs[2], 2);
    /* ... but not when it fits them (D's 4 mm, under SK_XCHG_OFF_M) */
    claim_setup(s, s2, true, 0.104f);
    claim_none();
    /* the point 4 mm off C's distances (56.0 and 68.8 mm from A and B: 26.8
     * mm^2, 3.7 mm RMS, over SK_XCHG_FIT_M); D alone on its segment, its
     * label measured by nothing: the fit is asked within SK_XCHG_OFF_M,
     * claimed in the fourth frame */
    claim_setup(s, s2, false, 0.0f);
    T.obs[2].x += 0.004f;
    for (k = 0; k < 3U; k++) {
        assert_int_equal(sk_label_exchange_check(&T), 0);
    }
    assert_int_equal(sk_label_exchange_check(&T), 1);
    assert_int_equal(T.marker_obs[2], 2);
    /* 6 mm off (60.1 mm^2, 5.5 mm RMS, over SK_XCHG_OFF_M): nothing */
    claim_setup(s, s2, false, 0.0f);
    T.obs[2].x += 0.006f;
    claim_none();
    /* 4 mm off with E labeled beside D (D's distance to it 20 mm off):
     * within SK_XCHG_FIT_M only, nothing */
    claim_setup(s, s2, true, 0.12f);
    T.obs[2].x += 0.004f;
    claim_none();
    /* one label left on the hand: nothing */
    claim_setup(s, s2, false, 0.0f);
    T.marker_obs[1] = -1;
    T.obs_label[1] = SK_LABEL_NONE;
    claim_none();
    /* an unlabeled point fits C's distances within SK_XCHG_POINT_OFF_M: C
     * may be there, nothing */
    claim_setup(s, s2, false, 0.0f);
    add_obs(sk_vec3_add(T.obs[2], sk_vec3(0.0f, 0.0f, 0.01f)));
    claim_none();
    /* D labeled longer than C: D keeps it */
    claim_setup(s, s2, false, 0.0f);
    T.marker[3].seen_frames = 100U;
    claim_none();
    /* C on the forearm too: not this check's (the exchange check's) */
    claim_setup(s, s2, false, 0.0f);
    T.marker[2].segment = (uint8_t)s2;
    claim_none();
}

/* The swap check's half pairs: two left-foot markers A, B with slow offsets
 * 31 mm apart, both seen in the last frame at pa, pb (B 31 mm along -x of
 * A, as the pair stood). This frame A's label sits on the point at B's side
 * and the other point, 31 mm away on A's side, is unlabeled; B found none. */
static void half_setup(int32_t s, sk_vec3_t za, sk_vec3_t zb)
{
    sk_vec3_t pa = sk_vec3(0.50f, 0.20f, 0.10f);
    sk_vec3_t pb = sk_vec3(0.469f, 0.20f, 0.10f);
    fresh();
    add_marker(pa, zero(), 1U);
    add_marker(pb, zero(), 1U);
    T.marker[0].segment = (uint8_t)s;
    T.marker[1].segment = (uint8_t)s;
    T.marker[0].off_slow_m = sk_vec3(0.0f, 0.0f, 0.0f);
    T.marker[1].off_slow_m = sk_vec3(0.031f, 0.0f, 0.0f);
    T.marker[0].off_m = T.marker[0].off_slow_m;
    T.marker[1].off_m = T.marker[1].off_slow_m;
    add_obs(za); /* A's true point, unlabeled */
    add_obs(zb); /* B's true point, labeled A */
    T.marker_obs[0] = 1;
    T.obs_label[1] = 0;
}

static void test_half_pair_swap(void **state)
{
    const sk_model_t *m = sk_model_human();
    int32_t s = sk_model_find_segment(m, "l_foot");
    /* the pair moved 120 mm and turned 20 degrees; its points 31 mm apart */
    sk_vec3_t za = sk_vec3(0.62f, 0.25f, 0.12f);
    sk_vec3_t zb = sk_vec3_add(za, sk_vec3(-0.0291f, -0.0106f, 0.0f));
    (void)state;
    assert_true(s >= 0);
    /* A sits on B's side: exchanged at once, B gets A's point */
    half_setup(s, za, zb);
    assert_int_equal(sk_label_swap_check(&T), 1);
    assert_int_equal(T.marker_obs[0], 0);
    assert_int_equal(T.marker_obs[1], 1);
    assert_int_equal(T.obs_label[0], 0);
    assert_int_equal(T.obs_label[1], 1);
    /* A on its own side (the points the other way round): nothing */
    half_setup(s, zb, za);
    T.marker_obs[0] = 1; /* A labeled on za, now at obs 1 */
    assert_int_equal(sk_label_swap_check(&T), 0);
    assert_int_equal(T.marker_obs[0], 1);
    assert_int_equal(T.marker_obs[1], -1);
    /* the pair turned 90 degrees (not over 143): nothing */
    half_setup(s, za, sk_vec3_add(za, sk_vec3(0.0f, -0.031f, 0.0f)));
    assert_int_equal(sk_label_swap_check(&T), 0);
    /* the unlabeled point 12 mm too far (over SK_HALF_TOL_M): nothing */
    half_setup(s, sk_vec3_add(zb, sk_vec3(0.0431f * 0.9397f, 0.0431f * 0.3420f, 0.0f)), zb);
    assert_int_equal(sk_label_swap_check(&T), 0);
    /* two unlabeled points at the distance, both on A's side: nothing */
    half_setup(s, za, zb);
    add_obs(sk_vec3_add(zb, sk_vec3(0.0268f, -0.0155f, 0.0f)));
    assert_int_equal(sk_label_swap_check(&T), 0);
    /* B not seen in the last frame: nothing */
    half_setup(s, za, zb);
    T.marker[1].seen_last = 0U;
    assert_int_equal(sk_label_swap_check(&T), 0);
    /* B on another segment: nothing */
    half_setup(s, za, zb);
    T.marker[1].segment = (uint8_t)sk_model_find_segment(m, "l_shank");
    assert_int_equal(sk_label_swap_check(&T), 0);
    assert_int_equal(T.marker_obs[0], 1);
}

/* The return check before the solve: a stage-1 label whose point lies where
 * a returning marker of the same segment is predicted (and far from its own
 * prediction) is given up at once, for stage 2 to decide; not when the point
 * is near its own marker, not for a marker seen in the last frame, labeled
 * already, inactive or on another segment, and not when the returning marker
 * is not clearly nearer. Same distances as the move check (own 30 mm,
 * returning 3 mm); predictions from the predicted pose (here the rest pose). */
static void return_setup(int32_t s, int32_t s_other)
{
    move_setup(s, s_other);
    T.pose_pred = T.pose;
}

static void test_return_check(void **state)
{
    const sk_model_t *m = sk_model_human();
    int32_t s = sk_model_find_segment(m, "l_hand");
    int32_t s2 = sk_model_find_segment(m, "r_hand");
    uint32_t before;
    (void)state;
    assert_true((s >= 0) && (s2 >= 0));
    /* the point sits where returning marker 1 should be: released */
    return_setup(s, s);
    before = T.count.labels_released;
    assert_int_equal(sk_label_return_check(&T), 1);
    assert_int_equal(T.marker_obs[0], -1);
    assert_int_equal(T.obs_label[0], SK_LABEL_NONE);
    assert_int_equal(T.marker_obs[1], -1); /* stage 2 decides, not this check */
    assert_int_equal(T.count.labels_released, before + 1U);
    /* the same, but the predicted pose is 60 mm higher: the check uses it, and
     * the returning marker's predicted place is then 60 mm from the point, not
     * clearly nearer than marker 0's */
    return_setup(s, s);
    T.pose_pred.root_m = sk_vec3_add(T.pose.root_m, sk_vec3(0.0f, 0.0f, 0.06f));
    assert_int_equal(sk_label_return_check(&T), 0);
    assert_int_equal(T.marker_obs[0], 0);
    /* the point near its own marker (10 mm): kept */
    return_setup(s, s);
    T.marker[0].off_m = sk_vec3(0.035f, 0.0f, -0.12f);
    assert_int_equal(sk_label_return_check(&T), 0);
    assert_int_equal(T.marker_obs[0], 0);
    assert_int_equal(T.obs_label[0], 0);
    /* marker 1 was seen in the last frame: it is no returning marker */
    return_setup(s, s);
    T.marker[1].seen_last = 1U;
    assert_int_equal(sk_label_return_check(&T), 0);
    assert_int_equal(T.marker_obs[0], 0);
    /* marker 1 labeled already this frame */
    return_setup(s, s);
    T.marker_obs[1] = 1;
    assert_int_equal(sk_label_return_check(&T), 0);
    assert_int_equal(T.marker_obs[0], 0);
    /* marker 1 inactive */
    return_setup(s, s);
    T.marker[1].active = 0U;
    assert_int_equal(sk_label_return_check(&T), 0);
    /* marker 1 rides another segment */
    return_setup(s, s2);
    assert_int_equal(sk_label_return_check(&T), 0);
    assert_int_equal(T.marker_obs[0], 0);
    /* not clearly nearer: the point 20 mm from marker 1's place and 30 mm
     * from marker 0's is no release (400 > 0.25 * 900 mm^2) */
    return_setup(s, s);
    T.marker[0].off_m = sk_vec3(0.035f, 0.0f, -0.08f);
    T.marker[1].off_m = sk_vec3(0.035f, 0.0f, -0.13f);
    T.obs[0] = sk_frames_point(&T.frames, (uint32_t)s, sk_vec3(0.035f, 0.0f, -0.11f));
    assert_int_equal(sk_label_return_check(&T), 0);
    assert_int_equal(T.marker_obs[0], 0);
}

/* The return check's relative form: the left hand's marker 0 labeled,
 * marker 1 returning (its offset `gap` m from 0's along the hand), marker 2
 * labeled as an anchor; the hand's points lie `shift_m` m off the predicted
 * pose (the rest pose), across the 0-1 direction (a fast limb's prediction
 * overshoots them alike). Marker 0's label sits on marker 1's point, or on
 * its own with `own_point`. */
static void return_rel_setup(int32_t s, float gap, float shift_m, bool own_point)
{
    sk_vec3_t off_a = sk_vec3(0.035f, 0.0f, -0.10f);
    sk_vec3_t off_b = sk_vec3(0.035f, 0.0f, -0.10f - gap);
    sk_vec3_t off_c = sk_vec3(0.0f, 0.03f, -0.11f);
    sk_vec3_t u;
    sk_vec3_t d;
    fresh();
    T.pose_pred = T.pose;
    u = sk_vec3_sub(sk_frames_point(&T.frames, (uint32_t)s, off_a), sk_frames_point(&T.frames, (uint32_t)s, off_b));
    assert_int_equal(sk_vec3_normalize(sk_vec3_cross(u, sk_vec3(0.0f, 1.0f, 0.0f)), &d), SK_OK);
    d = sk_vec3_scale(d, shift_m);
    add_marker(zero(), zero(), 1U); /* 0: labeled */
    add_marker(zero(), zero(), 0U); /* 1: returning */
    add_marker(zero(), zero(), 1U); /* 2: the anchor */
    T.marker[0].off_m = off_a;
    T.marker[1].off_m = off_b;
    T.marker[2].off_m = off_c;
    T.marker[0].segment = (uint8_t)s;
    T.marker[1].segment = (uint8_t)s;
    T.marker[2].segment = (uint8_t)s;
    add_obs(sk_vec3_add(sk_frames_point(&T.frames, (uint32_t)s, own_point ? off_a : off_b), d));
    add_obs(sk_vec3_add(sk_frames_point(&T.frames, (uint32_t)s, off_c), d));
    T.obs_label[0] = 0;
    T.marker_obs[0] = 0;
    T.obs_label[1] = 2;
    T.marker_obs[2] = 1;
}

static void test_return_check_relative(void **state)
{
    const sk_model_t *m = sk_model_human();
    int32_t s = sk_model_find_segment(m, "l_hand");
    (void)state;
    assert_true(s >= 0);
    /* 50 mm across a 30 mm gap: marker 0's prediction misses the point by
     * 58 mm, marker 1's by 50 mm (not clearly nearer); relative to the
     * anchor, marker 1's misses by nothing: released */
    return_rel_setup(s, 0.03f, 0.05f, false);
    assert_int_equal(sk_label_return_check(&T), 1);
    assert_int_equal(T.marker_obs[0], -1);
    assert_int_equal(T.marker_obs[2], 1);
    /* the same without the anchor's label: only the absolute form, kept */
    return_rel_setup(s, 0.03f, 0.05f, false);
    T.marker_obs[2] = -1;
    T.obs_label[1] = SK_LABEL_NONE;
    assert_int_equal(sk_label_return_check(&T), 0);
    assert_int_equal(T.marker_obs[0], 0);
    /* marker 0's label on its own point, 50 mm off its prediction: kept */
    return_rel_setup(s, 0.03f, 0.05f, true);
    assert_int_equal(sk_label_return_check(&T), 0);
    assert_int_equal(T.marker_obs[0], 0);
    /* a 20 mm gap, 12 mm across: marker 0's prediction misses by 23 mm,
     * under SK_RETURN_REL_M, so the relative form does not apply; the
     * absolute one finds marker 1's 12 mm not clearly nearer: kept */
    return_rel_setup(s, 0.02f, 0.012f, false);
    assert_int_equal(sk_label_return_check(&T), 0);
    assert_int_equal(T.marker_obs[0], 0);
}

/* The prediction's hold (sk_tracker_hold_free): three active markers on the
 * left hand; pose_pred turns the hand, its parents and the right hand by
 * 0.2 rad from pose_prev. */
static void hold_setup(uint32_t n_active, uint32_t n_labeled, int32_t hand)
{
    uint32_t k;
    uint32_t s;
    fresh();
    T.pose_prev = T.pose;
    T.pose_pred = T.pose;
    for (s = 0U; s < T.model.n_segments; s++) {
        T.pose_pred.q[s] = sk_quat_from_rotvec(sk_vec3(0.0f, 0.2f, 0.0f));
    }
    for (k = 0U; k < n_active; k++) {
        add_marker(zero(), zero(), 1U);
        T.marker[k].segment = (uint8_t)hand;
    }
    for (k = 0U; k < n_labeled; k++) {
        T.tg[k].segment = (uint32_t)hand;
    }
}

static bool held(int32_t s)
{
    return memcmp(&T.pose_pred.q[s], &T.pose_prev.q[s], sizeof T.pose_pred.q[s]) == 0;
}

static void test_hold_free(void **state)
{
    const sk_model_t *m = sk_model_human();
    int32_t hand = sk_model_find_segment(m, "l_hand");
    int32_t fore = sk_model_find_segment(m, "l_forearm");
    int32_t other = sk_model_find_segment(m, "r_hand");
    (void)state;
    assert_true((hand >= 0) && (fore >= 0) && (other >= 0));
    /* two of three labeled: the labeled chain is extrapolated, the right hand
     * (nothing labeled depends on it) is held */
    hold_setup(3U, 2U, hand);
    sk_tracker_hold_free(&T, 2U);
    assert_false(held(hand));
    assert_false(held(fore));
    assert_true(held(other));
    /* one of three labeled: the hand and the chain above it are held */
    hold_setup(3U, 1U, hand);
    sk_tracker_hold_free(&T, 1U);
    assert_true(held(hand));
    assert_true(held(fore));
    assert_true(held(other));
    /* one of two labeled: a two-marker subtree keeps the extrapolation */
    hold_setup(2U, 1U, hand);
    sk_tracker_hold_free(&T, 1U);
    assert_false(held(hand));
    assert_false(held(fore));
    /* none labeled: held, however many markers */
    hold_setup(2U, 0U, hand);
    sk_tracker_hold_free(&T, 0U);
    assert_true(held(hand));
}

/* one candidate frame: the points given, all unlabeled */
static void cand_frame(const sk_vec3_t *z, uint32_t n, int64_t t_us)
{
    uint32_t k;
    T.n_valid = 0;
    for (k = 0; k < SK_MAX_MARKERS; k++) T.marker_obs[k] = -1;
    for (k = 0; k < n; k++) add_obs(z[k]);
    sk_label_candidates(&T, t_us);
}

static void test_candidates(void **state)
{
    const sk_model_t *m = sk_model_human();
    int32_t th = sk_model_find_segment(m, "thorax");
    sk_vec3_t on_body;
    sk_vec3_t z[3];
    int64_t t_us = 1000000;
    uint32_t i, born = 0;
    (void)state;
    fresh();
    on_body = sk_frames_point(&T.frames, (uint32_t)th, sk_vec3(m->seg[th].radius_m, 0.0f, 0.15f));
    /* z[0]: on the thorax skin, steady; z[1]: 1 m from the body; z[2]: on the
     * thorax but jumping 3 cm back and forth every frame (1.5 cm RMS spread
     * from its mean, > the 1 cm allowed; each jump within the 3 cm match gate) */
    for (i = 0; i < 100; i++, t_us += 10000) {
        float jig = (i & 1U) ? 0.014f : -0.014f;
        z[0] = on_body;
        z[1] = sk_vec3(on_body.x + 1.0f, on_body.y, on_body.z);
        z[2] = sk_frames_point(&T.frames, (uint32_t)th, sk_vec3(-m->seg[th].radius_m, jig, 0.15f));
        cand_frame(z, 3, t_us);
        if (T.obs_label[0] >= 0 && born == 0) born = i;
        assert_true(T.obs_label[1] == SK_LABEL_NONE);
        assert_true(T.obs_label[2] == SK_LABEL_NONE);
    }
    /* z[0] became marker 0 on the frame it was new_marker_s old (0.5 s = frame 50) */
    assert_int_equal(T.n_markers, 1);
    assert_int_equal(born, 50);
    assert_int_equal(T.count.new_markers, 1);
    assert_int_equal(T.marker[0].active, 1);
    assert_int_equal(T.marker[0].segment, (uint8_t)th);
    /* its offset is where it sits in the thorax frame (1e-5 m: float rounding only) */
    assert_float_equal(T.marker[0].off_m.x, m->seg[th].radius_m, 1e-5f);
    assert_float_equal(T.marker[0].off_m.y, 0.0f, 1e-5f);
    assert_float_equal(T.marker[0].off_m.z, 0.15f, 1e-5f);
    /* a candidate missing one frame starts over */
    fresh();
    t_us = 1000000;
    for (i = 0; i < 100; i++, t_us += 10000) {
        z[0] = on_body;
        cand_frame(z, (i == 40U) ? 0U : 1U, t_us);
    }
    /* restart at frame 41, becomes a marker at 41 + 50 */
    assert_int_equal(T.n_markers, 1);
    fresh();
    t_us = 1000000;
    for (i = 0; i < 90; i++, t_us += 10000) {
        z[0] = on_body;
        cand_frame(z, (i == 40U) ? 0U : 1U, t_us);
    }
    assert_int_equal(T.n_markers, 0);
    /* no new marker when the tracker is full */
    fresh();
    T.n_markers = SK_MAX_MARKERS;
    t_us = 1000000;
    for (i = 0; i < 100; i++, t_us += 10000) {
        z[0] = on_body;
        cand_frame(z, 1U, t_us);
        assert_true(T.obs_label[0] == SK_LABEL_NONE);
    }
    assert_int_equal(T.n_markers, SK_MAX_MARKERS);
}

/* A marker whose label was dropped from a point that goes on (a start that put
 * it on the wrong segment) is that point's marker: the candidate that starts
 * on the point keeps its id when it becomes a marker (docs/algorithms.md
 * 3.6), on the candidate's segment with the candidate's offset. */
static void test_candidate_keeps_holder(void **state)
{
    const sk_model_t *m = sk_model_human();
    int32_t th = sk_model_find_segment(m, "thorax");
    int32_t ua = sk_model_find_segment(m, "r_upperarm");
    sk_vec3_t z;
    int64_t t_us = 1000000;
    uint32_t i, run;
    (void)state;
    for (run = 0; run < 3; run++) {
        fresh();
        z = sk_frames_point(&T.frames, (uint32_t)th, sk_vec3(m->seg[th].radius_m, 0.0f, 0.15f));
        /* marker 0: held z in the last frame, on the upper arm, where the skeleton
         * puts it 0.3 m from z (no lost marker near z: lost_marker_near finds none) */
        add_marker(z, zero(), run == 2U ? 0U : 1U);
        T.marker[0].segment = (uint8_t)ua;
        T.marker[0].off_m = sk_vec3(0.0f, 0.0f, -0.3f);
        T.marker[0].off_slow_m = T.marker[0].off_m;
        assert_true(sk_vec3_dist(z, sk_frames_point(&T.frames, (uint32_t)ua, T.marker[0].off_m)) > 0.2f);
        for (i = 0; i <= 50; i++, t_us += 10000) { /* a candidate is due at 0.5 s, frame 50 */
            sk_vec3_t zz[2];
            uint32_t k;
            zz[0] = z;
            zz[1] = sk_vec3(z.x + 1.0f, z.y, z.z); /* far off: where marker 0 goes in run 1 */
            T.n_valid = 0;
            for (k = 0; k < SK_MAX_MARKERS; k++) T.marker_obs[k] = -1;
            add_obs(zz[0]);
            add_obs(zz[1]);
            if ((run == 1U) && (i == 50U)) {
                /* marker 0 labeled elsewhere when the candidate is due */
                T.marker_obs[0] = 1;
                T.obs_label[1] = 0;
            }
            sk_label_candidates(&T, t_us);
            T.marker[0].seen_last = 0U; /* as update_markers leaves an unlabeled marker */
            T.marker[0].unseen_frames++;
        }
        if (run == 0U) {
            /* the point became marker 0 again, on the thorax, its offset where it sits */
            assert_int_equal(T.n_markers, 1);
            assert_int_equal(T.obs_label[0], 0);
            assert_int_equal(T.marker[0].segment, (uint8_t)th);
            assert_float_equal(T.marker[0].off_m.x, m->seg[th].radius_m, 1e-5f);
            assert_float_equal(T.marker[0].off_m.z, 0.15f, 1e-5f);
            assert_int_equal(T.count.ids_kept, 1);
            assert_int_equal(T.count.new_markers, 1);
        } else {
            /* run 1: the holder is labeled elsewhere; run 2: it did not hold the
             * point in the frame the candidate started: a new id */
            assert_int_equal(T.n_markers, 2);
            assert_int_equal(T.marker[1].segment, (uint8_t)th);
            assert_int_equal(T.marker[0].segment, (uint8_t)ua);
            assert_int_equal(T.count.ids_kept, 0);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pred_gate),
        cmocka_unit_test(test_pred_gate_speed),
        cmocka_unit_test(test_segment_shift),
        cmocka_unit_test(test_pred_pair_miss_cost),
        cmocka_unit_test(test_pred_only_seen_active),
        cmocka_unit_test(test_pred_optimal_not_greedy),
        cmocka_unit_test(test_pred_unbalanced),
        cmocka_unit_test(test_stage_skeleton),
        cmocka_unit_test(test_stage_skeleton_clear),
        cmocka_unit_test(test_move_check),
        cmocka_unit_test(test_return_check),
        cmocka_unit_test(test_return_check_relative),
        cmocka_unit_test(test_exchange_check),
        cmocka_unit_test(test_claim_check),
        cmocka_unit_test(test_half_pair_swap),
        cmocka_unit_test(test_hold_free),
        cmocka_unit_test(test_candidates),
        cmocka_unit_test(test_candidate_keeps_holder),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
