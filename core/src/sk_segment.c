/*
 * sk_segment.c - the segment likelihood L(s|z) (paper eq. 2, after Meyer et
 * al.): a marker sits on the skin, about one radius from the bone line, so
 * the likelihood peaks at distance r from the bone and falls off as a
 * Gaussian in (d - r) whose width grows with the segment's size.
 */
#include "skeltrack/sk_tracker.h"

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

uint32_t sk_segment_best(const sk_model_t *m, const sk_frames_t *f, sk_vec3_t z, float *lik_out)
{
    uint32_t best = 0U;
    float bl = -1.0f;
    if ((m != NULL) && (f != NULL)) {
        uint32_t s;
        for (s = 0U; (s < m->n_segments) && (s < SK_MAX_SEGMENTS); s++) {
            float l = sk_segment_likelihood(m, f, s, z);
            if (l > bl) {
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
