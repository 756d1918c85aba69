/*
 * test_segment.c - the segment likelihood L(s|z) (sk_segment.c): 1 on the
 * skin (exactly one radius from the bone line), falling off inwards and
 * outwards, ~0 far away, 0 for non-finite points and bad arguments; and
 * sk_segment_best finds the segment a skin point sits on, for every segment
 * of both built-in models, at rest and in a moved pose.
 *
 * Tolerances: 1e-5 on "L = 1 at the skin" (a float distance of ~1 m carries
 * ~1e-7 m rounding, so u = (d - r)/sigma is ~1e-5 and 1 - L ~ 1e-10; 1e-5
 * leaves room for sqrtf/expf rounding); 1e-4 on L = exp(-1/2) at one sigma.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "skeltrack/sk_tracker.h"

/* unit vectors u, v perpendicular to the bone direction e */
static void perp_basis(sk_vec3_t e, sk_vec3_t *u, sk_vec3_t *v)
{
    sk_vec3_t a = (fabsf(e.x) < 0.9f) ? sk_vec3(1.0f, 0.0f, 0.0f) : sk_vec3(0.0f, 1.0f, 0.0f);
    sk_vec3_normalize(sk_vec3_cross(e, a), u);
    *v = sk_vec3_cross(e, *u);
}

/* world point at fraction tt along segment s's bone, dist_m from the bone in direction angle */
static sk_vec3_t skin_world(const sk_model_t *m, const sk_frames_t *f, uint32_t s, float tt, float angle, float dist_m)
{
    sk_vec3_t e, u, v, dir, loc;
    sk_vec3_normalize(m->seg[s].end_m, &e);
    perp_basis(e, &u, &v);
    dir = sk_vec3_add(sk_vec3_scale(u, cosf(angle)), sk_vec3_scale(v, sinf(angle)));
    loc = sk_vec3_add(sk_vec3_scale(m->seg[s].end_m, tt), sk_vec3_scale(dir, dist_m));
    return sk_frames_point(f, s, loc);
}

static void moved_pose(const sk_model_t *m, sk_pose_t *p)
{
    uint32_t s;
    sk_pose_rest(m, p);
    p->root_m = sk_vec3_add(p->root_m, sk_vec3(0.7f, -1.2f, 0.05f));
    p->q[0] = sk_quat_from_axis_angle(sk_vec3(0.0f, 0.0f, 1.0f), 2.1f);
    for (s = 1; s < m->n_segments; s++) {
        /* mid-range of the limits: a plausible, non-rest posture */
        sk_vec3_t rv = sk_vec3_scale(sk_vec3_add(m->seg[s].lim_lo_rad, m->seg[s].lim_hi_rad), 0.5f);
        p->q[s] = sk_quat_from_rotvec(rv);
    }
}

static void test_peak_at_radius(void **state)
{
    const sk_model_t *models[2] = {sk_model_sheep(), sk_model_human()};
    int mi;
    (void)state;
    for (mi = 0; mi < 2; mi++) {
        const sk_model_t *m = models[mi];
        sk_pose_t p;
        sk_frames_t f;
        uint32_t s;
        moved_pose(m, &p);
        assert_int_equal(sk_fk(m, &p, &f), SK_OK);
        for (s = 0; s < m->n_segments; s++) {
            float r = m->seg[s].radius_m;
            float sigma = 0.5f * r + 0.01f;
            float a;
            for (a = 0.0f; a < 6.2f; a += 1.3f) {
                float l_skin = sk_segment_likelihood(m, &f, s, skin_world(m, &f, s, 0.5f, a, r));
                assert_float_equal(l_skin, 1.0f, 1e-5f);
                /* one sigma outside: exp(-1/2), the documented width */
                assert_float_equal(sk_segment_likelihood(m, &f, s, skin_world(m, &f, s, 0.5f, a, r + sigma)),
                                   expf(-0.5f), 1e-4f);
                /* strictly decreasing away from the skin, outwards and inwards */
                {
                    float prev_out = l_skin, prev_in = l_skin;
                    int k;
                    for (k = 1; k <= 4; k++) {
                        float step = 0.2f * r * (float)k; /* inwards reaches 0.8 r, still outside the bone line */
                        float lo = sk_segment_likelihood(m, &f, s, skin_world(m, &f, s, 0.5f, a, r + step));
                        float li = sk_segment_likelihood(m, &f, s, skin_world(m, &f, s, 0.5f, a, r - step));
                        assert_true(lo < prev_out);
                        assert_true(li < prev_in);
                        assert_true(lo > 0.0f && li > 0.0f);
                        prev_out = lo;
                        prev_in = li;
                    }
                }
                /* far away (1 m off the bone): ~0 (u ~ 20: exp(-200)) */
                assert_true(sk_segment_likelihood(m, &f, s, skin_world(m, &f, s, 0.5f, a, 1.0f)) < 1e-6f);
            }
            /* beyond the bone's end the distance is to the end point: a point one radius
             * past the distal end, on the bone axis, is on the skin */
            {
                sk_vec3_t e;
                sk_vec3_t loc;
                sk_vec3_normalize(m->seg[s].end_m, &e);
                loc = sk_vec3_add(m->seg[s].end_m, sk_vec3_scale(e, r));
                assert_float_equal(sk_segment_likelihood(m, &f, s, sk_frames_point(&f, s, loc)), 1.0f, 1e-5f);
                loc = sk_vec3_add(m->seg[s].end_m, sk_vec3_scale(e, r + 0.5f));
                assert_true(sk_segment_likelihood(m, &f, s, sk_frames_point(&f, s, loc)) < 1e-6f);
            }
        }
    }
}

static void test_bad_input_is_zero(void **state)
{
    const sk_model_t *m = sk_model_human();
    sk_pose_t p;
    sk_frames_t f;
    sk_vec3_t z;
    float lik = 7.0f;
    uint32_t best;
    (void)state;
    sk_pose_rest(m, &p);
    sk_fk(m, &p, &f);
    z = skin_world(m, &f, 2, 0.5f, 0.3f, m->seg[2].radius_m);
    assert_float_equal(sk_segment_likelihood(m, &f, 2, z), 1.0f, 1e-5f);
    assert_true(sk_segment_likelihood(m, &f, m->n_segments, z) == 0.0f);
    assert_true(sk_segment_likelihood(m, &f, 0xFFFFFFFFU, z) == 0.0f);
    assert_true(sk_segment_likelihood(NULL, &f, 2, z) == 0.0f);
    assert_true(sk_segment_likelihood(m, NULL, 2, z) == 0.0f);
    assert_true(sk_segment_likelihood(m, &f, 2, sk_vec3(NAN, z.y, z.z)) == 0.0f);
    assert_true(sk_segment_likelihood(m, &f, 2, sk_vec3(z.x, INFINITY, z.z)) == 0.0f);
    assert_true(sk_segment_likelihood(m, &f, 2, sk_vec3(z.x, z.y, -INFINITY)) == 0.0f);
    /* best of a non-finite point: likelihood 0, an index in range */
    best = sk_segment_best(m, &f, sk_vec3(NAN, 0.0f, 0.0f), &lik);
    assert_true(lik == 0.0f);
    assert_true(best < m->n_segments);
    lik = 7.0f;
    best = sk_segment_best(NULL, &f, z, &lik);
    assert_true(lik == 0.0f);
    assert_int_equal(best, 0);
    /* lik_out may be NULL */
    assert_int_equal(sk_segment_best(m, &f, z, NULL), 2);
}

/* The skin point of segment s, at fraction tt, in the direction (of 16 around the
 * bone) that is farthest outside every other segment's skin, measured with
 * sk_vec3_point_segment_dist directly (not with the function under test). */
static sk_vec3_t clear_skin_point(const sk_model_t *m, const sk_frames_t *f, uint32_t s, float tt, float *clear_out)
{
    sk_vec3_t best_z = sk_vec3(0.0f, 0.0f, 0.0f);
    float best_c = -1e9f;
    int k;
    for (k = 0; k < 16; k++) {
        float a = (float)k * 0.39269908f;
        sk_vec3_t z = skin_world(m, f, s, tt, a, m->seg[s].radius_m);
        float c = 1e9f;
        uint32_t o;
        for (o = 0; o < m->n_segments; o++) {
            sk_vec3_t b0, b1;
            float d;
            if (o == s) continue;
            sk_frames_bone(m, f, o, &b0, &b1);
            d = fabsf(sk_vec3_point_segment_dist(z, b0, b1, NULL) - m->seg[o].radius_m) / (0.5f * m->seg[o].radius_m + 0.01f);
            if (d < c) c = d;
        }
        if (c > best_c) {
            best_c = c;
            best_z = z;
        }
    }
    *clear_out = best_c;
    return best_z;
}

static void test_best_finds_segment(void **state)
{
    const sk_model_t *models[2] = {sk_model_sheep(), sk_model_human()};
    int mi, pi;
    (void)state;
    for (mi = 0; mi < 2; mi++) {
        const sk_model_t *m = models[mi];
        for (pi = 0; pi < 2; pi++) {
            sk_pose_t p;
            sk_frames_t f;
            uint32_t s;
            if (pi == 0) {
                sk_pose_rest(m, &p);
            } else {
                moved_pose(m, &p);
            }
            sk_fk(m, &p, &f);
            for (s = 0; s < m->n_segments; s++) {
                float tt;
                for (tt = 0.3f; tt < 0.75f; tt += 0.2f) {
                    float clear, lik = -1.0f;
                    sk_vec3_t z = clear_skin_point(m, &f, s, tt, &clear);
                    uint32_t b = sk_segment_best(m, &f, z, &lik);
                    /* the point is at least 0.02 sigma off every other skin (asserted: the
                     * trunk segments overlap, so no more is available), so every other
                     * segment's L is below exp(-0.5 * 0.02^2) = 0.9998, far outside the
                     * 1e-5 rounding of the own L = 1: the best is unambiguous */
                    assert_true(clear > 0.02f);
                    if (b != s) {
                        print_error("%s pose %d: segment %s (t=%.2f) -> %s\n", m->name, pi, m->seg[s].name, (double)tt,
                                    m->seg[b].name);
                    }
                    assert_int_equal(b, s);
                    assert_float_equal(lik, 1.0f, 1e-5f);
                }
            }
        }
    }
}

/* sk_segment_ridden (algorithms.md 1a): points on the foot's skin near the
 * ankle (0-8 % along its bone, 0.8-1.4 radii out) are often as likely on the
 * shank, whose bone ends at the same ankle with a larger radius: by L alone 39 of
 * these 96 go to the shank; those that lie beyond the shank's end ride the foot.
 * A point beside the middle of a bone keeps its segment, and a non-finite point
 * gets likelihood 0. */
static void test_ridden_beside_not_beyond(void **state)
{
    const sk_model_t *m = sk_model_human();
    sk_pose_t pose;
    sk_frames_t f;
    int32_t foot = sk_model_find_segment(m, "l_foot");
    int32_t shank = sk_model_find_segment(m, "l_shank");
    uint32_t k, rb, rr;
    float lb, lr;
    int beside_foot = 0, best_shank = 0;
    (void)state;
    sk_pose_rest(m, &pose);
    sk_fk(m, &pose, &f);
    for (k = 0U; k < 8U * 3U * 4U; k++) {
        float tt = 0.04f * (float)((k / 8U) % 3U);
        float dist = m->seg[foot].radius_m * (0.8f + (0.2f * (float)(k / 24U)));
        sk_vec3_t z = skin_world(m, &f, (uint32_t)foot, tt, (float)(k % 8U) * 0.785398f, dist);
        rb = sk_segment_best(m, &f, z, &lb);
        rr = sk_segment_ridden(m, &f, z, &lr);
        /* the likelihood reported is L of the segment chosen */
        assert_true(fabsf(lr - sk_segment_likelihood(m, &f, rr, z)) < 1e-6f);
        if (rb == (uint32_t)shank) {
            best_shank++;
            beside_foot += (rr == (uint32_t)foot) ? 1 : 0;
        }
        /* never the other way: a point L gives the foot stays on it */
        assert_false((rb == (uint32_t)foot) && (rr != (uint32_t)foot));
    }
    print_message("foot skin near the ankle: L picks the shank for %d of 96 points, ridden the foot for %d of them\n",
                  best_shank, beside_foot);
    assert_true(best_shank >= 4);   /* the ambiguity exists */
    /* those beyond the shank's end move (the rest lie beside both bones, at the
     * ankle itself, and stay ambiguous) */
    assert_true(3 * beside_foot >= best_shank);
    for (k = 0U; k < m->n_segments; k++) {
        sk_vec3_t z = skin_world(m, &f, k, 0.5f, 1.0f, m->seg[k].radius_m);
        assert_int_equal(sk_segment_ridden(m, &f, z, &lr), sk_segment_best(m, &f, z, &lb));
    }
    rr = sk_segment_ridden(m, &f, sk_vec3(NAN, 0.0f, 0.0f), &lr);
    assert_true(lr == 0.0f);
    (void)rr;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_peak_at_radius),
        cmocka_unit_test(test_bad_input_is_zero),
        cmocka_unit_test(test_best_finds_segment),
        cmocka_unit_test(test_ridden_beside_not_beyond),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
