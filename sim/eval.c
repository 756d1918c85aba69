/*
 * eval.c - scoring a tracked recording against its true labels.
 *
 * The mapping of tracker ids to true labels is the one-to-one assignment
 * that maximizes the number of co-occurrences (solved with the core's
 * Hungarian method on max - count). Accuracy counts an observation as right
 * when its tracker id maps to its true label; a ghost labeled as a marker is
 * wrong; unlabeled observations are not labels and show in
 * labeled_fraction instead. A swap is a change of tracker id between two
 * consecutive labeled samples of one true marker.
 */
#include "eval.h"

#include <stdlib.h>
#include <string.h>

#include "skeltrack/sk_assign.h"

int eval_label_init(eval_label_t *e, int n_true, int n_ids, long n_frames)
{
    long i;
    memset(e, 0, sizeof *e);
    if (n_true < 0 || n_ids < 1 || n_frames < 0) {
        return -1;
    }
    e->n_true = n_true;
    e->n_ids = n_ids;
    e->n_frames = n_frames;
    e->co = calloc((size_t)n_ids * (size_t)(n_true > 0 ? n_true : 1), sizeof(long));
    e->id_of = malloc((size_t)(n_frames > 0 ? n_frames : 1) * (size_t)(n_true > 0 ? n_true : 1) * sizeof(short));
    e->map = malloc((size_t)n_ids * sizeof(int));
    if (!e->co || !e->id_of || !e->map) {
        eval_label_free(e);
        return -1;
    }
    for (i = 0; i < n_frames * (long)n_true; i++) {
        e->id_of[i] = -1;
    }
    return 0;
}

void eval_label_add(eval_label_t *e, long f, int true_idx, int tracker_label, int counted)
{
    if (true_idx >= 0 && true_idx < e->n_true) {
        e->true_obs_all++;
        if (!counted) {
            return;
        }
        e->true_obs++;
        if (tracker_label >= 0 && tracker_label < e->n_ids) {
            e->labeled_true++;
            e->co[(long)tracker_label * e->n_true + true_idx]++;
            if (f >= 0 && f < e->n_frames) {
                e->id_of[f * e->n_true + true_idx] = (short)tracker_label;
            }
        }
    } else if (counted) {
        e->ghost_obs++;
        if (tracker_label >= 0) {
            e->ghost_as_marker++;
        } else {
            e->ghost_rejected++;
        }
    }
}

int eval_label_finish(eval_label_t *e)
{
    static sk_assign_work_t w;
    int i;
    long f;
    long maxc = 0;
    int rows = e->n_ids, cols = e->n_true;
    e->correct = 0;
    for (i = 0; i < e->n_ids; i++) {
        e->map[i] = -1;
    }
    if (cols > 0) {
        float *cost;
        int16_t *r2c;
        if (rows > (int)SK_ASSIGN_MAX || cols > (int)SK_ASSIGN_MAX) {
            return -1;
        }
        cost = malloc((size_t)rows * (size_t)cols * sizeof(float));
        r2c = malloc((size_t)rows * sizeof(int16_t));
        if (!cost || !r2c) {
            free(cost);
            free(r2c);
            return -1;
        }
        for (i = 0; i < rows * cols; i++) {
            if (e->co[i] > maxc) maxc = e->co[i];
        }
        for (i = 0; i < rows * cols; i++) {
            cost[i] = (float)(maxc - e->co[i]);
        }
        if (sk_assign_solve(cost, (uint32_t)rows, (uint32_t)cols, r2c, &w) != SK_OK) {
            free(cost);
            free(r2c);
            return -1;
        }
        for (i = 0; i < rows; i++) {
            if (r2c[i] >= 0 && e->co[(long)i * cols + r2c[i]] > 0) {
                e->map[i] = r2c[i];
                e->correct += e->co[(long)i * cols + r2c[i]];
            }
        }
        free(cost);
        free(r2c);
    }
    {
        long denom = e->labeled_true + e->ghost_as_marker;
        e->accuracy = denom > 0 ? (double)e->correct / (double)denom : 0.0;
        e->labeled_fraction = e->true_obs > 0 ? (double)e->labeled_true / (double)e->true_obs : 0.0;
    }
    e->swaps = 0;
    for (i = 0; i < e->n_true; i++) {
        short last = -1;
        for (f = 0; f < e->n_frames; f++) {
            short id = e->id_of[f * e->n_true + i];
            if (id >= 0) {
                if (last >= 0 && id != last) {
                    e->swaps++;
                }
                last = id;
            }
        }
    }
    return 0;
}

void eval_label_free(eval_label_t *e)
{
    free(e->co);
    free(e->id_of);
    free(e->map);
    e->co = NULL;
    e->id_of = NULL;
    e->map = NULL;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double eval_percentile(const double *v, long n, double pct)
{
    double *c, r;
    long k;
    if (n <= 0) {
        return 0.0;
    }
    c = malloc((size_t)n * sizeof(double));
    if (!c) {
        return 0.0;
    }
    memcpy(c, v, (size_t)n * sizeof(double));
    qsort(c, (size_t)n, sizeof(double), cmp_double);
    k = (long)(pct / 100.0 * (double)(n - 1) + 0.5);
    if (k < 0) k = 0;
    if (k >= n) k = n - 1;
    r = c[k];
    free(c);
    return r;
}
