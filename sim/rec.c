/*
 * rec.c - the in-memory recording: allocation, sample access, counts, whole-file
 * reading, format dispatch by extension, and up-axis detection/correction.
 * The C3D and TRC readers/writers live in c3d.c and trc.c.
 */
#include "rec.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define REC_MAX_POINTS 100000
#define REC_MAX_SAMPLES ((long)1 << 31) /* points * frames bound: 24 GiB worth of floats is refused */
#define REC_SLURP_MAX ((size_t)1 << 30)  /* 1 GiB */

static void seterr(char *err, size_t errlen, const char *fmt, const char *a, const char *b)
{
    if (err != NULL && errlen > 0) {
        snprintf(err, errlen, fmt, a ? a : "", b ? b : "");
    }
}

int rec_alloc(rec_t *r, int n_points, long n_frames)
{
    size_t n, i;
    if (r == NULL) {
        return -1;
    }
    memset(r, 0, sizeof *r);
    if (n_points < 0 || n_points > REC_MAX_POINTS || n_frames < 0) {
        return -1;
    }
    if (n_points > 0 && n_frames > REC_MAX_SAMPLES / n_points) {
        return -1;
    }
    n = (size_t)n_points * (size_t)n_frames * 3U;
    r->points = (rec_point_t *)calloc(n_points > 0 ? (size_t)n_points : 1U, sizeof *r->points);
    r->xyz = (float *)malloc(n > 0 ? n * sizeof(float) : sizeof(float));
    if (r->points == NULL || r->xyz == NULL) {
        free(r->points);
        free(r->xyz);
        memset(r, 0, sizeof *r);
        return -1;
    }
    for (i = 0; i < n; i++) {
        r->xyz[i] = NAN;
    }
    r->n_points = n_points;
    r->n_frames = n_frames;
    r->first_frame = 1;
    return 0;
}

void rec_free(rec_t *r)
{
    if (r == NULL) {
        return;
    }
    free(r->points);
    free(r->xyz);
    free(r->time_s);
    memset(r, 0, sizeof *r);
}

float *rec_at(rec_t *r, long frame, int point)
{
    return r->xyz + ((size_t)frame * (size_t)r->n_points + (size_t)point) * 3U;
}

const float *rec_at_c(const rec_t *r, long frame, int point)
{
    return r->xyz + ((size_t)frame * (size_t)r->n_points + (size_t)point) * 3U;
}

int rec_present(const rec_t *r, long frame, int point)
{
    const float *p;
    if (r == NULL || r->xyz == NULL || frame < 0 || frame >= r->n_frames || point < 0 ||
        point >= r->n_points) {
        return 0;
    }
    p = rec_at_c(r, frame, point);
    return isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]);
}

int rec_count_kind(const rec_t *r, int kind)
{
    int i, n = 0;
    if (r == NULL || r->points == NULL) {
        return 0;
    }
    for (i = 0; i < r->n_points; i++) {
        if (r->points[i].kind == kind) {
            n++;
        }
    }
    return n;
}

double rec_missing_fraction(const rec_t *r, int kind)
{
    long f;
    int i;
    double total = 0.0, missing = 0.0;
    if (r == NULL || r->points == NULL) {
        return 0.0;
    }
    for (i = 0; i < r->n_points; i++) {
        if (kind >= 0 && r->points[i].kind != kind) {
            continue;
        }
        for (f = 0; f < r->n_frames; f++) {
            total += 1.0;
            if (!rec_present(r, f, i)) {
                missing += 1.0;
            }
        }
    }
    return total > 0.0 ? missing / total : 0.0;
}

int rec_slurp(const char *path, unsigned char **buf, size_t *len, char *err, size_t errlen)
{
    FILE *f;
    struct stat st;
    unsigned char *b;
    size_t cap, n = 0;
    if (buf == NULL || len == NULL || path == NULL) {
        seterr(err, errlen, "bad arguments%s%s", NULL, NULL);
        return -1;
    }
    *buf = NULL;
    *len = 0;
    f = fopen(path, "rb");
    if (f == NULL) {
        seterr(err, errlen, "%s%s", strerror(errno), NULL);
        return -1;
    }
    if (fstat(fileno(f), &st) != 0) {
        seterr(err, errlen, "%s%s", strerror(errno), NULL);
        fclose(f);
        return -1;
    }
    if (S_ISDIR(st.st_mode)) {
        seterr(err, errlen, "is a directory%s%s", NULL, NULL);
        fclose(f);
        return -1;
    }
    if (st.st_size > (off_t)REC_SLURP_MAX) {
        seterr(err, errlen, "file too large (over 1 GiB)%s%s", NULL, NULL);
        fclose(f);
        return -1;
    }
    /* Size from stat is a hint; read until EOF but never beyond the bound. */
    cap = st.st_size > 0 ? (size_t)st.st_size + 1U : 65536U;
    b = (unsigned char *)malloc(cap + 1U);
    if (b == NULL) {
        seterr(err, errlen, "out of memory%s%s", NULL, NULL);
        fclose(f);
        return -1;
    }
    for (;;) {
        size_t got;
        if (n == cap) {
            unsigned char *nb;
            if (cap >= REC_SLURP_MAX) {
                free(b);
                fclose(f);
                seterr(err, errlen, "file too large (over 1 GiB)%s%s", NULL, NULL);
                return -1;
            }
            cap = cap * 2U > REC_SLURP_MAX ? REC_SLURP_MAX + 1U : cap * 2U;
            nb = (unsigned char *)realloc(b, cap + 1U);
            if (nb == NULL) {
                free(b);
                fclose(f);
                seterr(err, errlen, "out of memory%s%s", NULL, NULL);
                return -1;
            }
            b = nb;
        }
        got = fread(b + n, 1, cap - n, f);
        n += got;
        if (got == 0) {
            break;
        }
    }
    if (ferror(f)) {
        seterr(err, errlen, "read error: %s%s", strerror(errno), NULL);
        free(b);
        fclose(f);
        return -1;
    }
    fclose(f);
    if (n > REC_SLURP_MAX) {
        free(b);
        seterr(err, errlen, "file too large (over 1 GiB)%s%s", NULL, NULL);
        return -1;
    }
    b[n] = 0;
    *buf = b;
    *len = n;
    return 0;
}

/* 0 = c3d, 1 = trc, -1 unknown. */
static int ext_kind(const char *path, char *ext, size_t extlen)
{
    const char *dot = strrchr(path, '.');
    const char *slash = strrchr(path, '/');
    char e[8];
    size_t i;
    if (ext != NULL && extlen > 0) {
        ext[0] = 0;
    }
    if (dot == NULL || (slash != NULL && dot < slash)) {
        return -2;
    }
    if (ext != NULL && extlen > 0) {
        snprintf(ext, extlen, "%s", dot);
    }
    if (strlen(dot + 1) >= sizeof e) {
        return -1;
    }
    for (i = 0; dot[1 + i] != 0; i++) {
        e[i] = (char)tolower((unsigned char)dot[1 + i]);
    }
    e[i] = 0;
    if (strcmp(e, "c3d") == 0) {
        return 0;
    }
    if (strcmp(e, "trc") == 0) {
        return 1;
    }
    return -1;
}

static int ext_error(const char *path, int k, char *err, size_t errlen)
{
    char ext[64];
    (void)ext_kind(path, ext, sizeof ext);
    if (k == -2) {
        seterr(err, errlen, "no file extension (expected .c3d or .trc)%s%s", NULL, NULL);
    } else {
        seterr(err, errlen, "unknown extension '%s' (expected .c3d or .trc)%s", ext, NULL);
    }
    return -1;
}

int rec_read_any(const char *path, rec_t *r, char *err, size_t errlen)
{
    int k;
    if (r != NULL) {
        memset(r, 0, sizeof *r);
    }
    if (path == NULL || r == NULL) {
        seterr(err, errlen, "bad arguments%s%s", NULL, NULL);
        return -1;
    }
    k = ext_kind(path, NULL, 0);
    if (k == 0) {
        return rec_read_c3d(path, r, err, errlen);
    }
    if (k == 1) {
        return rec_read_trc(path, r, err, errlen);
    }
    return ext_error(path, k, err, errlen);
}

int rec_write_any(const char *path, const rec_t *r, char *err, size_t errlen)
{
    int k;
    if (path == NULL || r == NULL) {
        seterr(err, errlen, "bad arguments%s%s", NULL, NULL);
        return -1;
    }
    k = ext_kind(path, NULL, 0);
    if (k == 0) {
        return rec_write_c3d(path, r, err, errlen);
    }
    if (k == 1) {
        return rec_write_trc(path, r, err, errlen);
    }
    return ext_error(path, k, err, errlen);
}

/* ---- up axis ------------------------------------------------------------ */

#define UP_MAX_FRAMES 600
/* how much better (score) another axis must be than +z to be taken */
#define UP_Z_MARGIN 0.05

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* q-quantile (0..1) of v[0..n-1]; sorts v. */
static double quantile(double *v, size_t n, double q)
{
    size_t k;
    if (n == 0) {
        return 0.0;
    }
    qsort(v, n, sizeof *v, cmp_double);
    k = (size_t)(q * (double)(n - 1) + 0.5);
    return v[k < n ? k : n - 1];
}

int rec_detect_up(const rec_t *r, int *sign)
{
    double *lo[3], *hi[3], *mean[3];
    double *tmp = NULL;
    size_t nf = 0, i;
    long f, step;
    int a, p, use_all = 0, result = -1;
    double ext[3], wlo[3], whi[3], wm[3], g_lo[3], g_hi[3];

    if (sign != NULL) {
        *sign = 1;
    }
    if (r == NULL || r->xyz == NULL || r->points == NULL || r->n_frames <= 0 || r->n_points <= 0) {
        return -1;
    }
    if (rec_count_kind(r, REC_MARKER) < 3) {
        use_all = 1;
    }
    for (a = 0; a < 3; a++) {
        lo[a] = (double *)malloc(UP_MAX_FRAMES * sizeof(double));
        hi[a] = (double *)malloc(UP_MAX_FRAMES * sizeof(double));
        mean[a] = (double *)malloc(UP_MAX_FRAMES * sizeof(double));
    }
    tmp = (double *)malloc(UP_MAX_FRAMES * sizeof(double));
    step = r->n_frames / UP_MAX_FRAMES;
    if (step < 1) {
        step = 1;
    }
    for (a = 0; a < 3; a++) {
        if (lo[a] == NULL || hi[a] == NULL || mean[a] == NULL) {
            goto done;
        }
    }
    if (tmp == NULL) {
        goto done;
    }
    for (f = 0; f < r->n_frames && nf < UP_MAX_FRAMES; f += step) {
        double l[3] = {0, 0, 0}, h[3] = {0, 0, 0}, s[3] = {0, 0, 0};
        int n = 0;
        for (p = 0; p < r->n_points; p++) {
            const float *x;
            if (!use_all && r->points[p].kind != REC_MARKER) {
                continue;
            }
            if (!rec_present(r, f, p)) {
                continue;
            }
            x = rec_at_c(r, f, p);
            for (a = 0; a < 3; a++) {
                double v = (double)x[a];
                if (n == 0 || v < l[a]) {
                    l[a] = v;
                }
                if (n == 0 || v > h[a]) {
                    h[a] = v;
                }
                s[a] += v;
            }
            n++;
        }
        if (n < 3) {
            continue;
        }
        for (a = 0; a < 3; a++) {
            lo[a][nf] = l[a];
            hi[a][nf] = h[a];
            mean[a][nf] = s[a] / n;
        }
        nf++;
    }
    if (nf < 1) {
        goto done;
    }
    for (a = 0; a < 3; a++) {
        for (i = 0; i < nf; i++) {
            tmp[i] = hi[a][i] - lo[a][i];
        }
        ext[a] = quantile(tmp, nf, 0.5);
        memcpy(tmp, lo[a], nf * sizeof(double));
        wlo[a] = quantile(tmp, nf, 0.9) - quantile(tmp, nf, 0.1);
        g_lo[a] = quantile(tmp, nf, 0.05);
        memcpy(tmp, hi[a], nf * sizeof(double));
        whi[a] = quantile(tmp, nf, 0.9) - quantile(tmp, nf, 0.1);
        g_hi[a] = quantile(tmp, nf, 0.95);
        memcpy(tmp, mean[a], nf * sizeof(double));
        wm[a] = quantile(tmp, nf, 0.9) - quantile(tmp, nf, 0.1);
    }
    {
        /* Body size: the largest typical per-frame extent. */
        double L = ext[0] > ext[1] ? ext[0] : ext[1];
        double best = 0.0, zplus = 1e9;
        int have = 0;
        L = L > ext[2] ? L : ext[2];
        if (!(L > 1e-4)) {
            goto done;
        }
        for (a = 0; a < 3; a++) {
            int s;
            for (s = 1; s >= -1; s -= 2) {
                /* Floor end of the range for this sign, in the signed coordinate. */
                double floor_wander = (s > 0 ? wlo[a] : whi[a]) / L;
                double floor_level = (s > 0 ? g_lo[a] : -g_hi[a]) / L;
                double origin = fabs(floor_level);
                double flat = 0.25 * (1.0 - ext[a] / L);
                double score;
                if (origin > 1.0) {
                    origin = 1.0;
                }
                if (floor_wander > 1.0) {
                    floor_wander = 1.0;
                }
                score = floor_wander + origin + flat;
                if (getenv("SKELTRACK_UP_DEBUG") != NULL) {
                    fprintf(stderr, "  %c%c ext=%.3f wander=%.3f origin=%.3f flat=%.3f score=%.3f (wm=%.3f)\n",
                            s > 0 ? '+' : '-', "xyz"[a], ext[a], floor_wander, origin, flat, score, wm[a]);
                }
                if (a == 2 && s > 0) {
                    zplus = score;
                }
                if (!have || score < best) {
                    have = 1;
                    best = score;
                    result = a;
                    if (sign != NULL) {
                        *sign = s;
                    }
                }
            }
        }
        /* +z, the usual calibration convention, unless another axis is
         * clearly better: a standing animal barely moves, so its floor end
         * hardly wanders on any axis and the rest of the score is close
         * (a head-up sheep scored -x 0.063 against +z 0.096) */
        if (result != 2 && zplus <= best + UP_Z_MARGIN) {
            result = 2;
            if (sign != NULL) {
                *sign = 1;
            }
        }
    }
done:
    for (a = 0; a < 3; a++) {
        free(lo[a]);
        free(hi[a]);
        free(mean[a]);
    }
    free(tmp);
    return result;
}

void rec_make_z_up(rec_t *r, int up_axis, int sign)
{
    long f;
    int i;
    if (r == NULL || r->xyz == NULL || up_axis < 0 || up_axis > 2) {
        return;
    }
    if (up_axis == 2 && sign > 0) {
        return;
    }
    for (f = 0; f < r->n_frames; f++) {
        for (i = 0; i < r->n_points; i++) {
            float *p = rec_at(r, f, i);
            float x = p[0], y = p[1], z = p[2];
            /* Cyclic permutations and 180-degree turns only: each is a proper rotation. */
            if (up_axis == 0) {         /* (x,y,z) -> (y,z,x): x becomes z */
                p[0] = y; p[1] = z; p[2] = x;
            } else if (up_axis == 1) {  /* (x,y,z) -> (z,x,y): y becomes z */
                p[0] = z; p[1] = x; p[2] = y;
            }
            if (sign < 0) {             /* 180 degrees about the new x axis */
                p[1] = -p[1];
                p[2] = -p[2];
            }
        }
    }
}
