/*
 * bvh.h - BVH (Biovision hierarchy) output of a skeleton pose sequence, and
 * reading of BVH captures to drive synthetic motion.
 */
#ifndef SKELTRACK_SIM_BVH_H
#define SKELTRACK_SIM_BVH_H

#include <stddef.h>
#include <stdio.h>
#include "skeltrack/sk_skeleton.h"

/* Streaming writer: the MOTION frame count is patched at close. */
typedef struct {
    FILE *f;
    const sk_model_t *m;
    long n_frames;
    long count_pos; /* file offset of the frame count field */
} bvh_writer_t;

/* Writes HIERARCHY for model m (one JOINT per segment, End Site for leaves),
 * root position channels + rotation channels, degrees. 0 / -1. */
int bvh_open(bvh_writer_t *w, const char *path, const sk_model_t *m, double rate_hz,
             char *err, size_t errlen);
/* One frame: the pose. A NULL pose writes the rest pose (frame not solved). */
int bvh_frame(bvh_writer_t *w, const sk_pose_t *pose);
int bvh_close(bvh_writer_t *w);

#endif
