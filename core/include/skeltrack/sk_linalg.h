/*
 * sk_linalg.h - small dense linear algebra for the pose solver.
 *
 * Matrices are row-major float arrays of n*n with n <= SK_MAX_DOF, owned by
 * the caller. The factorization works in place; no temporaries live on the
 * stack beyond a few scalars.
 */
#ifndef SKELTRACK_SK_LINALG_H
#define SKELTRACK_SK_LINALG_H

#include <stddef.h>
#include "skeltrack/sk_config.h"
#include "skeltrack/sk_status.h"

/*
 * Cholesky factorization A = L L^T of a symmetric positive definite n x n
 * matrix, in place: on SK_OK the lower triangle of a (a[i*n+j], j <= i) holds
 * L; the strict upper triangle is left untouched.
 *   a  in/out, n*n floats
 *   n  1 .. SK_MAX_DOF
 * Returns SK_E_ARG (NULL), SK_E_DIM (n out of range), SK_E_SINGULAR (a pivot
 * that is not positive, or NaN).
 */
sk_status_t sk_chol_factor(float *a, size_t n);

/*
 * Solve L L^T x = b with the factor from sk_chol_factor. b and x are n floats
 * and may be the same array. Returns SK_E_ARG, SK_E_DIM, SK_E_SINGULAR (zero
 * diagonal) or SK_E_NONFINITE (a non-finite result).
 */
sk_status_t sk_chol_solve(const float *l, size_t n, const float *b, float *x);

/*
 * Factor and solve in one call: a is overwritten by its factor, x gets the
 * solution of A x = b. Same statuses as the two calls.
 */
sk_status_t sk_linalg_spd_solve(float *a, size_t n, const float *b, float *x);

/*
 * Symmetric 3x3 eigen-decomposition by cyclic Jacobi (capped sweeps).
 *   a     in, row-major 3x3 symmetric
 *   evals out, 3 eigenvalues sorted descending
 *   evecs out, row-major 3x3 whose columns are the unit eigenvectors
 * Returns SK_OK, SK_E_ARG, SK_E_NONFINITE, or SK_E_NOCONV when the sweep cap
 * is hit (the output then is the best estimate).
 */
sk_status_t sk_linalg_eig_sym3(const float a[9], float evals[3], float evecs[9]);

#endif /* SKELTRACK_SK_LINALG_H */
