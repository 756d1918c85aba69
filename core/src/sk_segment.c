/*
 * sk_segment.c - the segment likelihood L(s|z) (paper eq. 2, after Meyer et
 * al.): a marker sits on the skin, about one radius from the bone line, so
 * the likelihood peaks at distance r from the bone and falls off as a
 * Gaussian in (d - r) whose width grows with the segment's size.
 */
#include "skeltrack/sk_tracker.h"

#include "sk_internal.h"

#include <math.h>
#include <stddef.h>

float sk_segment_likelihood(const sk_model_t *m, const sk_frames_t *f, uint32_t seg, sk_vec3_t z)
{
    float lik = 0.0f;
    if ((m != NULL) && (f != NULL) && (seg < m->n_segments) && sk_vec3_isfinite(z)) {
        sk_vec3_t a;
        sk_vec3_t b;
        float r = m->seg[seg].radius_m;
        float sigma = (0.5f * r) + 0.01f;
        float d;
        float u;
        sk_frames_bone(m, f, seg, &a, &b);
        d = sk_vec3_point_segment_dist(z, a, b, NULL);
        u = (d - r) / sigma; /* sigma >= 0.01 */
        lik = expf(-0.5f * u * u);
    }
    return lik;
}

/* How far z lies beyond the ends of segment seg's bone, along the bone (m). */
static float bone_overshoot(const sk_model_t *m, const sk_frames_t *f, uint32_t seg, sk_vec3_t z)
{
    sk_vec3_t a;
    sk_vec3_t b;
    sk_vec3_t ab;
    float len2;
    float o = 0.0f;
    sk_frames_bone(m, f, seg, &a, &b);
    ab = sk_vec3_sub(b, a);
    len2 = sk_vec3_norm2(ab);
    if (len2 > (SK_EPS * SK_EPS)) {
        float len = sqrtf(len2);
        float u = sk_vec3_dot(sk_vec3_sub(z, a), ab) / len; /* along the bone, m */
        if (u < 0.0f) {
            o = -u;
        } else if (u > len) {
            o = u - len;
        } else {
            /* beside the bone */
        }
    }
    return o;
}

/* The segment of z with the highest score, L alone or L with the overshoot
 * term (ties: lowest index); *lik_out gets L of that segment. */
static uint32_t segment_pick(const sk_model_t *m, const sk_frames_t *f, sk_vec3_t z, bool overshoot, float *lik_out)
{
    uint32_t best = 0U;
    float bl = -1.0f;
    if ((m != NULL) && (f != NULL)) {
        uint32_t s;
        float bscore = -1.0f;
        for (s = 0U; (s < m->n_segments) && (s < SK_MAX_SEGMENTS); s++) {
            float l = sk_segment_likelihood(m, f, s, z);
            float score = l;
            if (overshoot) {
                float sigma = (0.5f * m->seg[s].radius_m) + 0.01f;
                float o = bone_overshoot(m, f, s, z) / sigma; /* sigma >= 0.01 */
                score = l * expf(-0.5f * o * o);
            }
            if (score > bscore) {
                bscore = score;
                bl = l;
                best = s;
            }
        }
    }
    if (lik_out != NULL) {
        *lik_out = (bl > 0.0f) ? bl : 0.0f;
    }
    return best;
}

uint32_t sk_segment_best(const sk_model_t *m, const sk_frames_t *f, sk_vec3_t z, float *lik_out)
{
    return segment_pick(m, f, z, false, lik_out);
}

uint32_t sk_segment_ridden(const sk_model_t *m, const sk_frames_t *f, sk_vec3_t z, float *lik_out)
{
    return segment_pick(m, f, z, true, lik_out);
}

uint32_t sk_segment_more_likely(const sk_model_t *m, const sk_frames_t *f, sk_vec3_t z, uint32_t skip, bool limbs_only,
                                float lik_min, uint8_t *list, uint32_t n, uint32_t n_max)
{
    uint32_t count = n;
    while ((count < n_max) && (m != NULL) && (f != NULL) && (list != NULL)) {
        float bl = lik_min;
        int32_t bs = -1;
        uint32_t s;
        for (s = 0U; (s < m->n_segments) && (s < SK_MAX_SEGMENTS); s++) {
            bool listed = (s == skip) || (limbs_only && (m->seg[s].limb_level == 0U));
            uint32_t k;
            for (k = 0U; k < count; k++) {
                listed = listed || ((uint32_t)list[k] == s);
            }
            if (!listed) {
                float l = sk_segment_likelihood(m, f, s, z);
                if (l > bl) {
                    bl = l;
                    bs = (int32_t)s;
                }
            }
        }
        if (bs < 0) {
            break;
        }
        list[count] = (uint8_t)bs;
        count++;
    }
    return count;
}
