/*
 * sk_linalg.c - Cholesky factor/solve for the normal equations of the pose
 * solver, and a 3x3 symmetric eigen-decomposition for principal axes.
 *
 * Accumulations run in float like the rest of the core; n is bounded by
 * SK_MAX_DOF so every loop has a compile-time bound.
 */
#include "skeltrack/sk_linalg.h"

#include <math.h>
#include <stdbool.h>
#include <stdint.h>

sk_status_t sk_chol_factor(float *a, size_t n)
{
    sk_status_t st = SK_OK;
    size_t i;
    size_t j;
    size_t k;
    if (a == NULL) {
        st = SK_E_ARG;
    } else if ((n == 0U) || (n > SK_MAX_DOF)) {
        st = SK_E_DIM;
    } else {
        for (j = 0U; (j < n) && (st == SK_OK); j++) {
            float d = a[(j * n) + j];
            for (k = 0U; k < j; k++) {
                d -= a[(j * n) + k] * a[(j * n) + k];
            }
            if (!(d > 0.0f) || (isfinite(d) == 0)) {
                st = SK_E_SINGULAR;
            } else {
                float ljj = sqrtf(d);
                float inv = 1.0f / ljj;
                a[(j * n) + j] = ljj;
                for (i = j + 1U; i < n; i++) {
                    float s = a[(i * n) + j];
                    for (k = 0U; k < j; k++) {
                        s -= a[(i * n) + k] * a[(j * n) + k];
                    }
                    a[(i * n) + j] = s * inv;
                }
            }
        }
    }
    return st;
}

sk_status_t sk_chol_solve(const float *l, size_t n, const float *b, float *x)
{
    sk_status_t st = SK_OK;
    size_t i;
    size_t k;
    if ((l == NULL) || (b == NULL) || (x == NULL)) {
        st = SK_E_ARG;
    } else if ((n == 0U) || (n > SK_MAX_DOF)) {
        st = SK_E_DIM;
    } else {
        /* forward: L y = b (y stored in x) */
        for (i = 0U; (i < n) && (st == SK_OK); i++) {
            float s = b[i];
            float d = l[(i * n) + i];
            for (k = 0U; k < i; k++) {
                s -= l[(i * n) + k] * x[k];
            }
            if (!(fabsf(d) > 0.0f)) {
                st = SK_E_SINGULAR;
            } else {
                x[i] = s / d;
            }
        }
        /* backward: L^T x = y */
        for (i = n; (i > 0U) && (st == SK_OK); i--) {
            size_t r = i - 1U;
            float s = x[r];
            for (k = r + 1U; k < n; k++) {
                s -= l[(k * n) + r] * x[k];
            }
            x[r] = s / l[(r * n) + r];
            if (isfinite(x[r]) == 0) {
                st = SK_E_NONFINITE;
            }
        }
    }
    return st;
}

sk_status_t sk_linalg_spd_solve(float *a, size_t n, const float *b, float *x)
{
    sk_status_t st = sk_chol_factor(a, n);
    if (st == SK_OK) {
        st = sk_chol_solve(a, n, b, x);
    }
    return st;
}

#define SK_JACOBI_MAX_SWEEPS 32U

/* One Jacobi rotation pass over the three off-diagonal pairs of m, with the
 * rotations accumulated into v. */
static void jacobi_pass(float m[3][3], float v[3][3])
{
    int p;
    for (p = 0; p < 3; p++) {
        int q = (p == 2) ? 0 : (p + 1);
        int pp = (p < q) ? p : q;
        int qq = (p < q) ? q : p;
        float apq = m[pp][qq];
        if (fabsf(apq) > 1.0e-30f) {
            float theta = (m[qq][qq] - m[pp][pp]) / (2.0f * apq);
            float t = 1.0f / (fabsf(theta) + sqrtf((theta * theta) + 1.0f));
            float c;
            float s;
            int k;
            if (theta < 0.0f) {
                t = -t;
            }
            c = 1.0f / sqrtf((t * t) + 1.0f);
            s = t * c;
            for (k = 0; k < 3; k++) {
                float mkp = m[k][pp];
                float mkq = m[k][qq];
                m[k][pp] = (c * mkp) - (s * mkq);
                m[k][qq] = (s * mkp) + (c * mkq);
            }
            for (k = 0; k < 3; k++) {
                float mpk = m[pp][k];
                float mqk = m[qq][k];
                m[pp][k] = (c * mpk) - (s * mqk);
                m[qq][k] = (s * mpk) + (c * mqk);
            }
            for (k = 0; k < 3; k++) {
                float vkp = v[k][pp];
                float vkq = v[k][qq];
                v[k][pp] = (c * vkp) - (s * vkq);
                v[k][qq] = (s * vkp) + (c * vkq);
            }
        }
    }
}

/* Diagonal of m sorted descending into evals, the columns of v following. */
static void eig_sorted_out(float m[3][3], float v[3][3], float evals[3], float evecs[9])
{
    int order[3] = {0, 1, 2};
    int x;
    int y;
    int i;
    int j;
    for (x = 0; x < 2; x++) {
        for (y = 0; y < (2 - x); y++) {
            if (m[order[y + 1]][order[y + 1]] > m[order[y]][order[y]]) {
                int tmp = order[y];
                order[y] = order[y + 1];
                order[y + 1] = tmp;
            }
        }
    }
    for (j = 0; j < 3; j++) {
        evals[j] = m[order[j]][order[j]];
        for (i = 0; i < 3; i++) {
            evecs[(i * 3) + j] = v[i][order[j]];
        }
    }
}

sk_status_t sk_linalg_eig_sym3(const float a[9], float evals[3], float evecs[9])
{
    sk_status_t st = SK_OK;
    if ((a == NULL) || (evals == NULL) || (evecs == NULL)) {
        st = SK_E_ARG;
    } else {
        float m[3][3];
        float v[3][3];
        int i;
        int j;
        for (i = 0; i < 3; i++) {
            for (j = 0; j < 3; j++) {
                /* symmetrize so a slightly asymmetric input still converges */
                m[i][j] = 0.5f * (a[(i * 3) + j] + a[(j * 3) + i]);
                v[i][j] = (i == j) ? 1.0f : 0.0f;
                if (isfinite(m[i][j]) == 0) {
                    st = SK_E_NONFINITE;
                }
            }
        }
        if (st != SK_OK) {
            for (i = 0; i < 9; i++) {
                evecs[i] = ((i % 4) == 0) ? 1.0f : 0.0f;
            }
            evals[0] = 0.0f;
            evals[1] = 0.0f;
            evals[2] = 0.0f;
        } else {
            uint32_t sweep;
            bool done = false;
            for (sweep = 0U; (sweep < SK_JACOBI_MAX_SWEEPS) && !done; sweep++) {
                float off = (m[0][1] * m[0][1]) + (m[0][2] * m[0][2]) + (m[1][2] * m[1][2]);
                float diag = (m[0][0] * m[0][0]) + (m[1][1] * m[1][1]) + (m[2][2] * m[2][2]);
                if (!(off > (1.0e-14f * (diag + 1.0e-30f)))) {
                    done = true;
                } else {
                    jacobi_pass(m, v);
                }
            }
            if (!done) {
                st = SK_E_NOCONV;
            }
            eig_sorted_out(m, v, evals, evecs);
        }
    }
    return st;
}
