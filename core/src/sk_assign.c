/*
 * sk_assign.c - Hungarian method for rectangular cost matrices.
 *
 * The shortest-augmenting-path form with row and column potentials: for
 * each row an augmenting path is grown one column at a time (at most
 * n + 1 steps), so the whole solve is O(n^2 m) with every loop bounded by
 * SK_ASSIGN_MAX. When there are more rows than columns the problem is solved
 * on the transpose.
 */
#include "skeltrack/sk_assign.h"

#include <math.h>
#include <stdbool.h>
#include <stddef.h>

/* Larger than any sum of gated costs; a finite working bound, not a cost. */
#define ASSIGN_BIG 1.0e30f

static float cost_at(const float *cost, uint32_t n_cols, bool transposed, uint32_t i, uint32_t j)
{
    /* i, j are 0-based indices into the (possibly transposed) problem */
    return transposed ? cost[(j * n_cols) + i] : cost[(i * n_cols) + j];
}

/* The solve proper, on checked input with n_rows, n_cols >= 1. */
static sk_status_t assign_core(const float *cost, uint32_t n_rows, uint32_t n_cols, int16_t *row_to_col,
                               sk_assign_work_t *w)
{
    sk_status_t st = SK_OK;
    bool transposed;
    uint32_t n;
    uint32_t m;
    uint32_t i;
    uint32_t j;
    transposed = (n_rows > n_cols);
    n = transposed ? n_cols : n_rows; /* rows of the solved problem, n <= m */
    m = transposed ? n_rows : n_cols;

    for (j = 0U; j <= m; j++) {
        w->v[j] = 0.0f;
        w->p[j] = 0;
        w->way[j] = 0;
    }
    for (i = 0U; i <= n; i++) {
        w->u[i] = 0.0f;
    }
    for (i = 1U; (i <= n) && (st == SK_OK); i++) {
        uint32_t j0 = 0U;
        uint32_t steps;
        bool augmented = false;
        w->p[0] = (int16_t)i;
        for (j = 0U; j <= m; j++) {
            w->minv[j] = ASSIGN_BIG;
            w->used[j] = 0U;
        }
        for (steps = 0U; (steps <= m) && !augmented; steps++) {
            uint32_t i0 = (uint32_t)w->p[j0];
            uint32_t j1 = 0U;
            float delta = ASSIGN_BIG;
            w->used[j0] = 1U;
            for (j = 1U; j <= m; j++) {
                if (w->used[j] == 0U) {
                    float cur = cost_at(cost, n_cols, transposed, i0 - 1U, j - 1U) - w->u[i0] - w->v[j];
                    if (cur < w->minv[j]) {
                        w->minv[j] = cur;
                        w->way[j] = (int16_t)j0;
                    }
                    if (w->minv[j] < delta) {
                        delta = w->minv[j];
                        j1 = j;
                    }
                }
            }
            if (j1 == 0U) {
                /* no free column reachable: cannot happen for n <= m */
                st = SK_E_NOCONV;
                augmented = true;
            } else {
                for (j = 0U; j <= m; j++) {
                    if (w->used[j] != 0U) {
                        w->u[(uint32_t)w->p[j]] += delta;
                        w->v[j] -= delta;
                    } else {
                        w->minv[j] -= delta;
                    }
                }
                j0 = j1;
                if (w->p[j0] == 0) {
                    augmented = true;
                }
            }
        }
        if ((st == SK_OK) && augmented) {
            /* flip the augmenting path; it has at most m + 1 edges */
            for (steps = 0U; (steps <= m) && (j0 != 0U); steps++) {
                uint32_t j1 = (uint32_t)w->way[j0];
                w->p[j0] = w->p[j1];
                j0 = j1;
            }
        } else if (st == SK_OK) {
            st = SK_E_NOCONV;
        } else {
            /* keep the error */
        }
    }
    if (st == SK_OK) {
        for (j = 1U; j <= m; j++) {
            if (w->p[j] > 0) {
                uint32_t r = (uint32_t)w->p[j];
                r -= 1U;
                if (transposed) {
                    row_to_col[j - 1U] = (int16_t)r;
                } else {
                    uint32_t c = j - 1U;
                    row_to_col[r] = (int16_t)c;
                }
            }
        }
    } else {
        for (i = 0U; i < n_rows; i++) {
            row_to_col[i] = -1;
        }
    }
    return st;
}

sk_status_t sk_assign_solve(const float *cost, uint32_t n_rows, uint32_t n_cols, int16_t *row_to_col,
                            sk_assign_work_t *w)
{
    sk_status_t st = SK_OK;
    uint32_t i;
    if ((cost == NULL) || (row_to_col == NULL) || (w == NULL)) {
        st = SK_E_ARG;
    } else if ((n_rows > SK_ASSIGN_MAX) || (n_cols > SK_ASSIGN_MAX)) {
        st = SK_E_DIM;
    } else {
        for (i = 0U; i < n_rows; i++) {
            row_to_col[i] = -1;
        }
        for (i = 0U; (i < (n_rows * n_cols)) && (st == SK_OK); i++) {
            if (!(cost[i] >= 0.0f) || !(cost[i] < ASSIGN_BIG)) {
                st = SK_E_NONFINITE;
            }
        }
        if ((st == SK_OK) && (n_rows > 0U) && (n_cols > 0U)) {
            st = assign_core(cost, n_rows, n_cols, row_to_col, w);
        }
    }
    return st;
}
