/*
 * rec.h - an in-memory motion-capture recording, the common currency of the
 * simulator's readers, writers, generators and evaluation.
 *
 * Host tooling: heap allocation and stdio are fine here. Coordinates are
 * stored in metres exactly as the file's axes give them (no axis change); a
 * missing sample is NaN in all three coordinates. Frames are stored
 * frame-major: xyz[(frame * n_points + point) * 3 + axis].
 */
#ifndef SKELTRACK_SIM_REC_H
#define SKELTRACK_SIM_REC_H

#include <stddef.h>
#include <stdio.h>

#define REC_LABEL_LEN 64

typedef enum {
    REC_MARKER = 0,     /* a labeled physical marker */
    REC_UNLABELED = 1,  /* an unlabeled trajectory ("*12" or no label at all) */
    REC_MODEL = 2       /* a model output point (angles, forces, joint centres...) */
} rec_kind_t;

typedef struct {
    char label[REC_LABEL_LEN];  /* label as in the file, subject prefix stripped */
    int kind;                   /* rec_kind_t */
} rec_point_t;

typedef struct {
    char format[8];             /* "C3D" or "TRC" or "" */
    char units[8];              /* units the file declared ("mm", "m", ...) */
    char subject[REC_LABEL_LEN];/* subject prefix when one was present */
    char processor[8];          /* C3D: "Intel", "DEC", "MIPS" */
    int storage_float;          /* C3D: 1 float, 0 integer */
    double rate_hz;
    long first_frame;           /* number of the first frame in the file (C3D header / TRC) */
    int n_points;
    long n_frames;
    rec_point_t *points;        /* n_points */
    float *xyz;                 /* n_frames * n_points * 3, metres, NaN = gap */
    double *time_s;             /* n_frames; may be NULL (then frame / rate) */
} rec_t;

/* Allocate an empty recording of the given size (all samples NaN). Returns 0
 * on success, -1 when out of memory or the sizes are out of range. */
int rec_alloc(rec_t *r, int n_points, long n_frames);
void rec_free(rec_t *r);

/* Pointer to a sample's 3 floats. */
float *rec_at(rec_t *r, long frame, int point);
const float *rec_at_c(const rec_t *r, long frame, int point);
/* 1 when the sample holds three finite numbers. */
int rec_present(const rec_t *r, long frame, int point);

/* Counts of points by kind. */
int rec_count_kind(const rec_t *r, int kind);
/* Fraction of missing samples over points of the given kind (-1 for all). */
double rec_missing_fraction(const rec_t *r, int kind);

/*
 * Detected up axis from the data: 0 = x, 1 = y, 2 = z, with *sign = +1/-1.
 * Returns -1 when the recording has too little data to tell.
 */
int rec_detect_up(const rec_t *r, int *sign);

/* Rotate the recording in place so that the given up axis becomes +z
 * (right-handed rotation; no mirroring). */
void rec_make_z_up(rec_t *r, int up_axis, int sign);

/*
 * Readers and writers. Every reader returns 0 on success and -1 on any
 * error, with a one-line reason in err (no trailing newline); on error *r is
 * left empty (nothing to free, but rec_free is harmless). Readers never
 * crash, hang or read out of bounds on corrupt input.
 */
int rec_read_c3d(const char *path, rec_t *r, char *err, size_t errlen);
int rec_read_c3d_mem(const unsigned char *buf, size_t len, rec_t *r, char *err, size_t errlen);
int rec_write_c3d(const char *path, const rec_t *r, char *err, size_t errlen);

int rec_read_trc(const char *path, rec_t *r, char *err, size_t errlen);
int rec_read_trc_mem(const char *buf, size_t len, rec_t *r, char *err, size_t errlen);
int rec_write_trc(const char *path, const rec_t *r, char *err, size_t errlen);

/* By extension (.c3d / .trc, case-insensitive). */
int rec_read_any(const char *path, rec_t *r, char *err, size_t errlen);
int rec_write_any(const char *path, const rec_t *r, char *err, size_t errlen);

/* Read a whole file into a malloc'ed buffer (NUL-terminated). 0 / -1. */
int rec_slurp(const char *path, unsigned char **buf, size_t *len, char *err, size_t errlen);

#endif /* SKELTRACK_SIM_REC_H */
