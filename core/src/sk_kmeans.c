/*
 * sk_kmeans.c - bounded, deterministic k-means (Lloyd) with farthest-point
 * seeding (or caller-given seeds) and per-axis distance weights; see
 * sk_kmeans.h. Used by the quadruped start (sk_init_kmeans.c) to find the
 * legs and a low head among the points below the centre of mass (paper IV-B).
 */
#include "skeltrack/sk_kmeans.h"

#include <math.h>
#include <stddef.h>

static float wdist2(sk_vec3_t a, sk_vec3_t b, sk_vec3_t w)
{
    float dx = a.x - b.x;
    float dy = a.y - b.y;
    float dz = a.z - b.z;
    return ((w.x * dx * dx) + (w.y * dy * dy)) + (w.z * dz * dz);
}

static bool args_ok(const sk_vec3_t *pts, uint32_t n, uint32_t k, sk_vec3_t w, uint32_t max_iter,
                    const uint8_t *assign, const sk_kmeans_result_t *res)
{
    bool ok = (pts != NULL) && (assign != NULL) && (res != NULL);
    if (ok) {
        ok = (k >= 1U) && (k <= SK_KMEANS_MAX_K) && (n >= k) && (n <= SK_MAX_OBS) && (max_iter >= 1U) &&
             (max_iter <= SK_KMEANS_MAX_ITER);
    }
    if (ok) {
        ok = (w.x >= 0.0f) && (w.y >= 0.0f) && (w.z >= 0.0f) && sk_vec3_isfinite(w) &&
             (((w.x + w.y) + w.z) > 0.0f);
    }
    return ok;
}

/* Farthest-point seeding: the point farthest from the mean, then repeatedly
 * the point farthest from its nearest chosen centre; ties to the lower index. */
static void seed_centres(const sk_vec3_t *pts, uint32_t n, uint32_t k, sk_vec3_t w, sk_kmeans_result_t *res)
{
    sk_vec3_t mean = sk_vec3(0.0f, 0.0f, 0.0f);
    uint32_t i;
    uint32_t c;
    uint32_t best = 0U;
    float best_d = -1.0f;
    for (i = 0U; i < n; i++) {
        mean = sk_vec3_add(mean, pts[i]);
    }
    mean = sk_vec3_scale(mean, 1.0f / (float)n);
    for (i = 0U; i < n; i++) {
        float d = wdist2(pts[i], mean, w);
        if (d > best_d) {
            best_d = d;
            best = i;
        }
    }
    res->centre[0] = pts[best];
    for (c = 1U; (c < k) && (c < SK_KMEANS_MAX_K); c++) {
        best = 0U;
        best_d = -1.0f;
        for (i = 0U; i < n; i++) {
            float dmin = 1.0e30f;
            uint32_t j;
            for (j = 0U; j < c; j++) {
                float d = wdist2(pts[i], res->centre[j], w);
                dmin = (d < dmin) ? d : dmin;
            }
            if (dmin > best_d) {
                best_d = dmin;
                best = i;
            }
        }
        res->centre[c] = pts[best];
    }
}

/* Assign every point to its nearest centre (ties to the lower cluster);
 * returns the number of points whose cluster changed. */
static uint32_t assign_points(const sk_vec3_t *pts, uint32_t n, uint32_t k, sk_vec3_t w, uint8_t *assign,
                              sk_kmeans_result_t *res, bool first)
{
    uint32_t i;
    uint32_t changed = 0U;
    res->sse = 0.0f;
    for (i = 0U; i < n; i++) {
        uint32_t c;
        uint32_t bc = 0U;
        float bd = 1.0e30f;
        for (c = 0U; c < k; c++) {
            float d = wdist2(pts[i], res->centre[c], w);
            if (d < bd) {
                bd = d;
                bc = c;
            }
        }
        if (first || (assign[i] != (uint8_t)bc)) {
            changed++;
        }
        assign[i] = (uint8_t)bc;
        res->sse += bd;
    }
    return changed;
}

/* New centres as means; an empty cluster takes the point farthest from its
 * own centre (which then leaves its cluster). */
static void update_centres(const sk_vec3_t *pts, uint32_t n, uint32_t k, sk_vec3_t w, uint8_t *assign,
                           sk_kmeans_result_t *res)
{
    sk_vec3_t sum[SK_KMEANS_MAX_K];
    uint32_t i;
    uint32_t c;
    for (c = 0U; c < SK_KMEANS_MAX_K; c++) {
        sum[c] = sk_vec3(0.0f, 0.0f, 0.0f);
        res->count[c] = 0U;
    }
    for (i = 0U; i < n; i++) {
        uint32_t a = assign[i];
        sum[a] = sk_vec3_add(sum[a], pts[i]);
        res->count[a]++;
    }
    for (c = 0U; c < k; c++) {
        if (res->count[c] == 0U) {
            uint32_t best = n;
            float best_d = -1.0f;
            for (i = 0U; i < n; i++) {
                uint32_t a = assign[i];
                if (res->count[a] > 1U) {
                    float d = wdist2(pts[i], res->centre[a], w);
                    if (d > best_d) {
                        best_d = d;
                        best = i;
                    }
                }
            }
            if (best < n) {
                uint32_t a = assign[best];
                sum[a] = sk_vec3_sub(sum[a], pts[best]);
                res->count[a]--;
                assign[best] = (uint8_t)c;
                sum[c] = pts[best];
                res->count[c] = 1U;
            }
        }
    }
    for (c = 0U; c < k; c++) {
        if (res->count[c] > 0U) {
            res->centre[c] = sk_vec3_scale(sum[c], 1.0f / (float)res->count[c]);
        }
    }
}

/* Lloyd's iteration from the centres in res (checked input). */
static sk_status_t lloyd(const sk_vec3_t *pts, uint32_t n, uint32_t k, sk_vec3_t w, uint32_t max_iter,
                         uint8_t *assign, sk_kmeans_result_t *res)
{
    sk_status_t st = SK_OK;
    uint32_t it;
    bool stable = false;
    res->k = k;
    res->iterations = 0U;
    (void)assign_points(pts, n, k, w, assign, res, true);
    for (it = 0U; (it < max_iter) && (it < SK_KMEANS_MAX_ITER) && !stable; it++) {
        update_centres(pts, n, k, w, assign, res);
        stable = (assign_points(pts, n, k, w, assign, res, false) == 0U);
        res->iterations = it + 1U;
    }
    /* centres and counts consistent with the final assignment */
    update_centres(pts, n, k, w, assign, res);
    if (!stable) {
        st = SK_E_NOCONV;
    }
    return st;
}

static sk_status_t points_ok(const sk_vec3_t *pts, uint32_t n)
{
    sk_status_t st = SK_OK;
    uint32_t i;
    for (i = 0U; (i < n) && (st == SK_OK); i++) {
        if (!sk_vec3_isfinite(pts[i]) || !(fabsf(pts[i].x) < 1.0e4f) || !(fabsf(pts[i].y) < 1.0e4f) ||
            !(fabsf(pts[i].z) < 1.0e4f)) {
            st = SK_E_NONFINITE;
        }
    }
    return st;
}

sk_status_t sk_kmeans(const sk_vec3_t *pts, uint32_t n, uint32_t k, sk_vec3_t w, uint32_t max_iter,
                      uint8_t *assign, sk_kmeans_result_t *res)
{
    sk_status_t st = SK_OK;
    if (!args_ok(pts, n, k, w, max_iter, assign, res)) {
        st = SK_E_ARG;
    } else {
        st = points_ok(pts, n);
    }
    if (st == SK_OK) {
        seed_centres(pts, n, k, w, res);
        st = lloyd(pts, n, k, w, max_iter, assign, res);
    }
    return st;
}

sk_status_t sk_kmeans_seeded(const sk_vec3_t *pts, uint32_t n, uint32_t k, sk_vec3_t w, uint32_t max_iter,
                             const sk_vec3_t *seeds, uint8_t *assign, sk_kmeans_result_t *res)
{
    sk_status_t st = SK_OK;
    if (!args_ok(pts, n, k, w, max_iter, assign, res) || (seeds == NULL)) {
        st = SK_E_ARG;
    } else {
        st = points_ok(pts, n);
        if (st == SK_OK) {
            st = points_ok(seeds, k);
        }
    }
    if (st == SK_OK) {
        uint32_t c;
        for (c = 0U; (c < k) && (c < SK_KMEANS_MAX_K); c++) {
            res->centre[c] = seeds[c];
        }
        st = lloyd(pts, n, k, w, max_iter, assign, res);
    }
    return st;
}
