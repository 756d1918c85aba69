/*
 * track.h - running a recording through the tracker the way a board would
 * feed it (labels dropped, each frame shuffled), scoring the result, and
 * writing its outputs. Used by `skeltrack track`, the tests and the benches.
 */
#ifndef SKELTRACK_SIM_TRACK_H
#define SKELTRACK_SIM_TRACK_H

#include <stddef.h>
#include <stdint.h>

#include "eval.h"
#include "rec.h"
#include "skeltrack/sk_tracker.h"

typedef struct {
    const char *in;          /* recording (.c3d / .trc) */
    const char *in_extra;    /* clutter points merged into each frame (may be NULL) */
    const char *truth;       /* joint truth CSV (may be NULL) */
    const char *out;         /* labeled recording (may be NULL) */
    const char *bvh;         /* skeleton BVH (may be NULL) */
    const char *joints;      /* joint CSV (may be NULL) */
    const char *report;      /* REPORT.json (may be NULL) */
    const char *frame_log;   /* per-frame CSV: counts, f(C_t), lambda_50 (may be NULL) */
    const char *init;        /* tpose | kmeans | posedb | oracle */
    const char *posedb;      /* pose database for --init posedb (NULL: posedb_default_path) */
    int posedb_window;       /* --init posedb: frames its candidates are tracked over (0: default) */
    int update;              /* 1: Kalman update step on */
    int init_hold;           /* 1 (default): standing start also held to the template; 0: --no-init-hold */
    int size_rounds;         /* --size-rounds N: rounds of size refinement after a start; -1: the default
                                (3, none after an oracle start) */
    uint64_t seed;           /* shuffle seed */
    int up;                  /* -1 auto, else axis 0..2 */
    int up_sign;
    double height_m;         /* 0: estimate */
    double length_scale;     /* --length-scale F; 0: from the model (params.length_scale) */
    long max_frames;         /* 0: all */
    int quiet;
} track_opts_t;

typedef struct {
    long frames;
    double rate_hz;
    long init_frame;         /* frame where tracking first started, -1 never */
    double init_ms;          /* time of the successful initialization step */
    double init_height_m;    /* the subject height the start scaled the model to */
    double init_girth;       /* the pose-database start's build (skin radii over the model's; 1 otherwise) */
    double final_height_m;   /* the model's height at the last tracked frame (after size refinement) */
    double length_scale;     /* the tracking step's length scale in use (params.length_scale after init) */
    long lost_events;
    long frames_with_pose;
    eval_label_t lab;
    int labels_meaningful;
    double joint_mean_m, joint_p95_m, hoof_mean_m;   /* after the first second; <0 when no truth */
    long joint_frames;
    double lambda_mean, lambda_max;
    double accel_mean;       /* mean joint acceleration, m/s^2 */
    long travel_samples;     /* bipeds: 0.2-s windows moving faster than 0.3 m/s sideways to up... */
    long travel_backward;    /* ... of them with the skeleton facing away from its travel */
    long travel_feet_backward; /* ... with the feet (ankle -> toe) pointing away from it */
    double fps_median, p50_us, p99_us, max_us, mean_us;
    sk_counters_t counters;
    int n_markers;
} track_summary_t;

/* Fit the model, scaled to the truth's size, to row `row` of a joint truth
 * CSV (col[i]: the CSV column of model joint i, or -1): the oracle start.
 * 0 / -1. */
#include "jointcsv.h"
int track_fit_truth_pose(const sk_model_t *ref, const jcsv_t *truth, long row, const int *col, sk_pose_t *pose,
                         float *height_out);

/* Targets pinning model m's joints to row `row` of a joint CSV (col[i] as
 * above; non-finite cells skipped) into tg[SK_MAX_JOINTS], and in *sp the
 * solver settings of a fit to them. Returns the number of targets. */
uint32_t track_truth_targets(const sk_model_t *m, const jcsv_t *J, long row, const int *col, sk_target_t *tg,
                             sk_solve_params_t *sp);

void track_opts_default(track_opts_t *o);
/* 0, or -1 with a one-line reason in err. */
int track_run(const sk_model_t *model, const track_opts_t *o, track_summary_t *s, char *err, size_t errlen);
void track_summary_free(track_summary_t *s);

#endif
