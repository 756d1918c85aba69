/*
 * posedb_build.h - making pose databases (docs/posedb.md) on the host:
 * poses from synthetic motion, from BVH captures retargeted onto the model,
 * and from joint CSVs (e.g. `skeltrack track --joints` of a recording, the
 * paper's way), near-duplicates thinned, written in the core's format
 * (sk_posedb_record_write / sk_posedb_header_write). Also the loader the
 * CLI uses to hand a database file to the core, and `skeltrack posedb`.
 *
 * Host tooling: allocates on the heap.
 */
#ifndef SKELTRACK_SIM_POSEDB_BUILD_H
#define SKELTRACK_SIM_POSEDB_BUILD_H

#include <stddef.h>
#include <stdint.h>

#include "skeltrack/sk_posedb.h"
#include "skeltrack/sk_skeleton.h"

#define PDBB_MAX_DROPS 64
#define PDBB_NAME_LEN 160

typedef struct {
    sk_model_t model;    /* the (reference) model the database is for */
    double thin_rad;     /* 0: keep every pose */
    double thin_h;       /* root-height tolerance of a near-duplicate, model heights */
    size_t rec_bytes;
    uint8_t *rec;        /* n * rec_bytes encoded records */
    float *qf;           /* n * n_segments * 4 decoded quaternions, for thinning */
    float *hf;           /* n root heights / model height */
    long n, cap;
    long offered, thinned, rejected;
    /* host-side index (`posedb build --index`): per kept pose the source it
     * came from and its time in that source, so that a tool can leave out a
     * source's poses near a test frame without rebuilding (eval-init
     * --index/--exclude-source). Not part of the database format. */
    int *src;            /* n source ids (into names) */
    float *ts;           /* n times in the source, s (-1: none) */
    char (*names)[PDBB_NAME_LEN];
    int n_names, cap_names;
    long stride;         /* > 1: keep only every stride-th pose offered (before thinning) */
    int cur_src;         /* source of the poses being added (-1 none) */
    double cur_t;        /* time of the pose being added */
} pdbb_t;

/* Time ranges [a, b) in seconds of a source that are left out. */
typedef struct {
    int n;
    double a[PDBB_MAX_DROPS], b[PDBB_MAX_DROPS];
} pdbb_drop_t;

/* 0, or -1 with a reason. thin_deg >= 0. */
int pdbb_init(pdbb_t *b, const sk_model_t *model, double thin_deg, char *err, size_t errlen);
void pdbb_free(pdbb_t *b);

/* One pose of the model scaled to some height (floor at z = 0).
 * Returns 1 kept, 0 thinned or unusable, -1 out of memory. */
int pdbb_add(pdbb_t *b, const sk_model_t *scaled, const sk_pose_t *pose);

/* Start a named source: the poses added next are tagged with it in the
 * index (names: synth:MOTION:SEED, bvh:FILE, joints:FILE, db:FILE, ...).
 * 0, or -1 out of memory. */
int pdbb_source(pdbb_t *b, const char *name);
/* Write the index: `pose,source,t_s` per kept pose, in database order. */
int pdbb_write_index(const pdbb_t *b, const char *path, char *err, size_t errlen);

/* Synthetic motion (skeltrack synth): model_arg as given to --model. */
int pdbb_add_synth(pdbb_t *b, const char *model_arg, const char *motion, uint64_t seed, double seconds,
                   double rate_hz, const pdbb_drop_t *drop, char *err, size_t errlen);
/* A BVH capture retargeted onto the (biped) model (synth --motion-bvh), whole file. */
int pdbb_add_bvh(pdbb_t *b, const char *model_arg, const char *path, double rate_hz, const pdbb_drop_t *drop,
                 char *err, size_t errlen);
/* A joint CSV: the model fitted to every row (rows with too few joints skipped). */
int pdbb_add_joints(pdbb_t *b, const char *path, const pdbb_drop_t *drop, char *err, size_t errlen);

/* Any model: n random poses within the joint limits (each component uniform
 * in [f lo, f hi] with one f in [0.1, 1] per pose, free components as
 * +-0.5 rad, the root tilted by at most 0.35 rad), feet on the floor. */
int pdbb_add_limits(pdbb_t *b, long n, uint64_t seed, char *err, size_t errlen);
/* Any quadruped model: a generic gait ("walk", "trot", "bound", "stand")
 * from segment roles, sides and limb levels (docs/posedb.md), one pose a
 * frame over seconds at rate_hz (<= 0: 100 Hz), clamped into the limits. */
int pdbb_add_gait(pdbb_t *b, const char *kind, uint64_t seed, double seconds, double rate_hz, char *err,
                  size_t errlen);

/* Every pose of another database of the same model (merging). */
int pdbb_add_db(pdbb_t *b, const char *path, char *err, size_t errlen);

/* Write the database. 0 / -1. */
int pdbb_write(const pdbb_t *b, const char *path, char *err, size_t errlen);

/* Read a whole file into a malloc'd buffer (*buf, *n). 0 / -1. */
int posedb_load_file(const char *path, uint8_t **buf, size_t *n, char *err, size_t errlen);

/* The default database of a model name: $SKELTRACK_POSEDB_DIR/<name>.skdb,
 * else <directory of this executable>/posedb/<name>.skdb when it exists,
 * else build/posedb/<name>.skdb. */
void posedb_default_path(const char *model_name, char *buf, size_t n);

/* `skeltrack posedb build|info` (registered in main.c). */
int cmd_posedb(int argc, char **argv);

#endif
