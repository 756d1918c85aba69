/*
 * sk_assign.h - optimal rectangular assignment (Hungarian method with
 * potentials, Kuhn 1955 / the shortest-augmenting-path form), bounded.
 *
 * Minimizes the sum of cost[r * n_cols + c] over a matching that covers
 * min(n_rows, n_cols) rows or columns. Costs must be finite and >= 0; callers
 * gate by truncating costs to a finite gate cost and dropping matches at the
 * gate afterwards (equivalent to giving each row an "unassigned" option of
 * that cost). Ties go to the lower index, so results are deterministic.
 */
#ifndef SKELTRACK_SK_ASSIGN_H
#define SKELTRACK_SK_ASSIGN_H

#include <stdint.h>
#include "skeltrack/sk_config.h"
#include "skeltrack/sk_status.h"

/* Largest dimension handled (rows and columns each). */
#define SK_ASSIGN_MAX SK_MAX_OBS

/* Work area: the caller owns it (a member of the tracker). */
typedef struct {
    float u[SK_ASSIGN_MAX + 1U];
    float v[SK_ASSIGN_MAX + 1U];
    float minv[SK_ASSIGN_MAX + 1U];
    int16_t p[SK_ASSIGN_MAX + 1U];
    int16_t way[SK_ASSIGN_MAX + 1U];
    uint8_t used[SK_ASSIGN_MAX + 1U];
} sk_assign_work_t;

/*
 * Solve the assignment.
 *   cost        in, n_rows * n_cols floats, row-major, finite, >= 0
 *   n_rows      0 .. SK_ASSIGN_MAX
 *   n_cols      0 .. SK_ASSIGN_MAX
 *   row_to_col  out, n_rows entries: matched column or -1
 *   w           work area
 * Returns SK_OK, SK_E_ARG (NULL), SK_E_DIM (sizes), SK_E_NONFINITE (a cost
 * not finite or negative; row_to_col is then all -1), SK_E_NOCONV (an
 * augmenting search exceeded its bound; cannot happen with valid input).
 */
sk_status_t sk_assign_solve(const float *cost, uint32_t n_rows, uint32_t n_cols, int16_t *row_to_col,
                            sk_assign_work_t *w);

#endif /* SKELTRACK_SK_ASSIGN_H */
