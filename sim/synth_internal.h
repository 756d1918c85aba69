/*
 * synth_internal.h - shared pieces of the synthetic generator: the seeded
 * PRNG (PCG32, one stream per subsystem) and the stage entry points.
 */
#ifndef SKELTRACK_SIM_SYNTH_INTERNAL_H
#define SKELTRACK_SIM_SYNTH_INTERNAL_H

#include <math.h>
#include <stdint.h>

#include "synth.h"

typedef struct {
    uint64_t state;
    uint64_t inc;
} synth_rng_t;

/* Streams: one per subsystem so that parameters of one do not move another. */
enum {
    SYNTH_STREAM_SIZE = 1,
    SYNTH_STREAM_MOTION = 2,
    SYNTH_STREAM_MARKERS = 3,
    SYNTH_STREAM_OCCLUSION = 4,
    SYNTH_STREAM_GHOSTS = 5,
    SYNTH_STREAM_NOISE = 6,
    SYNTH_STREAM_SHIFT = 7
};

void synth_rng_seed(synth_rng_t *g, uint64_t seed, uint64_t stream);
uint32_t synth_rng_u32(synth_rng_t *g);
double synth_rng_uniform(synth_rng_t *g);          /* [0, 1) */
double synth_rng_range(synth_rng_t *g, double a, double b);
double synth_rng_gauss(synth_rng_t *g);            /* N(0, 1) */
int synth_rng_int(synth_rng_t *g, int n);          /* [0, n) */

/* Motion: fill out->poses (n_frames) for the resolved params. 0 / -1. */
/* The kind of motion a model gets: 1 biped, 0 the sheep (a quadruped with
 * the sheep's segment names), 2 any other quadruped (the generic gait). */
int synth_motion_kind(const sk_model_t *m);
int synth_motion(synth_result_t *out, char *err, size_t errlen);
/* Markers of --landmarks: a full-body protocol's 39 (synth_markers.c). */
#define SYNTH_LANDMARKS 39

/* Markers: place out->n_markers markers (free placement, or the landmarks of
 * out->params.landmarks). 0 / -1. */
int synth_markers_place(synth_result_t *out, char *err, size_t errlen);
/* Artifacts and the recording: fills out->rec and the stats. 0 / -1. */
int synth_artifacts(synth_result_t *out, char *err, size_t errlen);

#define SYNTH_PI 3.14159265358979323846

#endif
