/*
 * eval.h - the quality measures of DESIGN.md: labeling accuracy by a
 * one-to-one mapping of tracker ids to true labels (by co-occurrence),
 * swaps, joint errors against a truth CSV, smoothness, timing percentiles.
 */
#ifndef SKELTRACK_SIM_EVAL_H
#define SKELTRACK_SIM_EVAL_H

#include <stddef.h>

typedef struct {
    int n_true;          /* true labels (marker points of the input) */
    int n_ids;           /* tracker ids considered (<= SK_MAX_MARKERS) */
    long n_frames;
    long *co;            /* n_ids * n_true co-occurrence counts */
    short *id_of;        /* n_frames * n_true: tracker id per (frame, true marker), -1 none */
    long true_obs;       /* observations of true markers after initialization */
    long true_obs_all;   /* observations of true markers in every frame */
    long labeled_true;   /* of true_obs: labeled with a tracker id */
    long ghost_obs;      /* observations of true ghosts / clutter */
    long ghost_as_marker;/* of those: labeled as a marker */
    long ghost_rejected; /* of those: labeled ghost */
    /* results of eval_label_finish */
    int *map;            /* n_ids: true label of each tracker id, or -1 */
    long correct;
    double accuracy;     /* correct / (labeled_true + ghost_as_marker) */
    double labeled_fraction; /* labeled_true / true_obs */
    long swaps;
} eval_label_t;

int eval_label_init(eval_label_t *e, int n_true, int n_ids, long n_frames);
/* One observation of frame f: its true index (-1: ghost/clutter) and the
 * tracker's label (>= 0 marker id; < 0 not a marker). counted: whether the
 * tracker was initialized (frames before the start count only in
 * true_obs_all). */
void eval_label_add(eval_label_t *e, long f, int true_idx, int tracker_label, int counted);
int eval_label_finish(eval_label_t *e);
void eval_label_free(eval_label_t *e);

/* Percentile (0..100) of n doubles (sorted copy inside). */
double eval_percentile(const double *v, long n, double pct);

#endif
