/*
 * sk_kmeans.h - bounded, deterministic k-means on a small set of 3-D points.
 *
 * Lloyd's iteration with farthest-point seeding: the first centre is the
 * point farthest from the mean, each further one the point farthest from
 * the centres chosen so far (ties to the lowest index). Distances are
 * weighted per axis (w.x dx^2 + w.y dy^2 + w.z dz^2), so a caller can
 * cluster mostly horizontally (the legs of a standing animal are vertical
 * columns). A cluster that empties is re-seeded with the point farthest
 * from its current centre. sk_kmeans_seeded starts from given centres
 * instead. Everything is deterministic: no random numbers,
 * ties by index, a compile-time iteration cap. No heap, no recursion.
 */
#ifndef SKELTRACK_SK_KMEANS_H
#define SKELTRACK_SK_KMEANS_H

#include <stdint.h>
#include "skeltrack/sk_config.h"
#include "skeltrack/sk_status.h"
#include "skeltrack/sk_vec.h"

/* Largest number of clusters. */
#define SK_KMEANS_MAX_K 8U
/* Compile-time cap on Lloyd iterations. */
#ifndef SK_KMEANS_MAX_ITER
#define SK_KMEANS_MAX_ITER 50U
#endif
#if (SK_KMEANS_MAX_ITER < 1U) || (SK_KMEANS_MAX_ITER > 1000U)
#error "SK_KMEANS_MAX_ITER must be in [1, 1000]"
#endif

typedef struct {
    uint32_t k;
    sk_vec3_t centre[SK_KMEANS_MAX_K];  /* unweighted mean of each cluster's points */
    uint32_t count[SK_KMEANS_MAX_K];    /* points per cluster (>= 1 on SK_OK) */
    uint32_t iterations;                /* Lloyd iterations run */
    float sse;                          /* sum of weighted squared distances to the centres */
} sk_kmeans_result_t;

/*
 * Cluster n points into k groups.
 *   pts       n points (in)
 *   n         k .. SK_MAX_OBS
 *   k         1 .. SK_KMEANS_MAX_K
 *   w         per-axis distance weights, each finite and >= 0, not all 0
 *   max_iter  1 .. SK_KMEANS_MAX_ITER
 *   assign    n entries (out): cluster of each point, 0 .. k-1
 *   res       out
 * Returns SK_OK (assignments stable), SK_E_ARG (NULL, k, n, w or max_iter
 * out of range), SK_E_NONFINITE (a point is not finite), SK_E_NOCONV
 * (max_iter reached before the assignment stopped changing; assign and res
 * hold the last iterate, a usable clustering).
 */
sk_status_t sk_kmeans(const sk_vec3_t *pts, uint32_t n, uint32_t k, sk_vec3_t w, uint32_t max_iter,
                      uint8_t *assign, sk_kmeans_result_t *res);

/*
 * The same from caller-given initial centres instead of the farthest-point
 * seeding (a caller that knows the layout, e.g. four legs in a rectangle,
 * seeds one centre per expected group).
 *   seeds     k initial centres (in), finite
 * Other arguments and the statuses as sk_kmeans; SK_E_ARG also for a NULL
 * seeds, SK_E_NONFINITE for a non-finite seed. A seed no point is nearest
 * to starts as an empty cluster and is re-seeded as in sk_kmeans.
 */
sk_status_t sk_kmeans_seeded(const sk_vec3_t *pts, uint32_t n, uint32_t k, sk_vec3_t w, uint32_t max_iter,
                             const sk_vec3_t *seeds, uint8_t *assign, sk_kmeans_result_t *res);

#endif /* SKELTRACK_SK_KMEANS_H */
