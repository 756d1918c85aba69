/*
 * jointcsv.h - joint position CSV (DESIGN.md format), for --joints and --truth.
 *
 * Header `frame,time_s,<joint>.x,<joint>.y,<joint>.z,...`, metres, Z up, one
 * row a frame; a joint not solved in a frame has empty cells.
 */
#ifndef SKELTRACK_SIM_JOINTCSV_H
#define SKELTRACK_SIM_JOINTCSV_H

#include <stddef.h>
#include <stdio.h>
#include "skeltrack/sk_config.h"

/* Streaming writer. */
typedef struct {
    FILE *f;
    int n_joints;
} jcsv_writer_t;

/* names: n_joints strings. Returns 0 / -1 (reason in err). */
int jcsv_open(jcsv_writer_t *w, const char *path, const char *const *names, int n_joints,
              char *err, size_t errlen);
/* xyz: n_joints*3 floats in metres; a non-finite joint is written as empty cells. */
int jcsv_row(jcsv_writer_t *w, long frame, double time_s, const float *xyz);
/* Closes; returns -1 when any write failed. */
int jcsv_close(jcsv_writer_t *w);

/* A whole joint CSV in memory. */
typedef struct {
    int n_joints;
    long n_frames;
    char (*names)[SK_NAME_LEN + 8]; /* n_joints joint names (without .x/.y/.z) */
    long *frame;                    /* n_frames */
    double *time_s;                 /* n_frames */
    float *xyz;                     /* n_frames * n_joints * 3; NaN for empty cells */
} jcsv_t;

int jcsv_read(const char *path, jcsv_t *out, char *err, size_t errlen);
void jcsv_free(jcsv_t *t);
/* Column index of a joint name, or -1. */
int jcsv_find(const jcsv_t *t, const char *name);

#endif
