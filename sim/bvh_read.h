/*
 * bvh_read.h - a small BVH (Biovision hierarchy) reader for driving the
 * synthetic generator from real captures.
 *
 * Reads HIERARCHY (ROOT/JOINT/End Site, OFFSET, CHANNELS in any order) and
 * MOTION. End Sites become joints named "<parent>_End" with no channels.
 * World positions are in the file's own axes and units; the caller converts
 * (CMU files are Y-up).
 */
#ifndef SKELTRACK_SIM_BVH_READ_H
#define SKELTRACK_SIM_BVH_READ_H

#include <stddef.h>

#define BVHR_MAX_JOINTS 128
#define BVHR_NAME_LEN 48

enum { BVHR_XPOS = 0, BVHR_YPOS, BVHR_ZPOS, BVHR_XROT, BVHR_YROT, BVHR_ZROT };

typedef struct {
    char name[BVHR_NAME_LEN];
    int parent;          /* -1 for the root */
    double offset[3];
    int n_channels;      /* 0..6 */
    int channel[6];      /* BVHR_* */
    int first_channel;   /* index of its first channel in a frame */
} bvhr_joint_t;

typedef struct {
    int n_joints;
    bvhr_joint_t joint[BVHR_MAX_JOINTS];
    int n_channels;      /* per frame */
    long n_frames;
    double frame_time_s;
    double *motion;      /* n_frames * n_channels */
} bvhr_t;

/* 0, or -1 with a one-line reason in err. */
int bvhr_read(const char *path, bvhr_t *b, char *err, size_t errlen);
int bvhr_parse(const char *text, size_t len, bvhr_t *b, char *err, size_t errlen);
void bvhr_free(bvhr_t *b);
/* Index of a joint by exact name, or -1. */
int bvhr_find(const bvhr_t *b, const char *name);
/* World positions of every joint in frame f (out: n_joints*3 doubles),
 * in file axes and units. f is clamped into range. */
void bvhr_positions(const bvhr_t *b, long f, double *out);
/* Positions as bvhr_positions and, when rot is not NULL, the world rotation
 * of every joint (n_joints row-major 3x3 matrices, file axes: a joint's
 * rotation moves its children's offsets). */
void bvhr_pose(const bvhr_t *b, long f, double *pos, double *rot);

#endif
