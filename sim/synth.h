/*
 * synth.h - synthetic motion-capture recordings with ground truth.
 *
 * The generator is the bench for every accuracy figure of the project: it
 * moves a skeleton model (sheep or human, or any model file) through
 * realistic motion with the core's forward kinematics, places markers freely
 * on the skin as in the paper, and adds the artifacts of a real capture
 * volume: measurement noise, soft-tissue wobble, slow marker shift on the
 * coat, occlusion runs (partly from a barn camera layout), ghost points and
 * merged markers. Everything is deterministic per seed: each subsystem draws
 * from its own PCG32 stream, so changing the ghost rate does not change the
 * motion. docs/synthetic.md documents every default and its source.
 *
 * Host tooling: allocates on the heap.
 */
#ifndef SKELTRACK_SIM_SYNTH_H
#define SKELTRACK_SIM_SYNTH_H

#include <stddef.h>
#include <stdint.h>

#include "rec.h"
#include "skeltrack/sk_skeleton.h"

#define SYNTH_PATH_LEN 512
#define SYNTH_MAX_MARKERS 256

/* Parameters. A negative value in a field marked "(<0: default)" means the
 * model's default (sheep 300 Hz / 36 markers, human 100 Hz / 41 markers). */
typedef struct {
    char model[SYNTH_PATH_LEN];     /* built-in name or model file */
    char motion[32];                /* see synth_motion_names(); "" = mixed */
    char motion_bvh[SYNTH_PATH_LEN];/* drive the (biped) model from a BVH capture */
    double seconds;                 /* > 0 */
    double rate_hz;                 /* (<0: default) */
    uint64_t seed;
    double height_m;                /* 0: model height * (1 +- 15 %) from the seed */
    int n_markers;                  /* (<0: default) */
    double noise_mm;                /* measurement noise sigma per axis */
    double wobble_mm;               /* soft-tissue wobble amplitude (average segment) */
    double girth;                   /* the subject's build: markers this many segment radii off the bone */
    double wrist_deg;               /* human: wrists that move, flexion amplitude in degrees (0: rigid) */
    double pairs_mm;                /* biped: each foot's and hand's second marker this far from its first (0: free) */
    double shift_mm;                /* max slow shift of a marker on the coat */
    double occlusion;               /* target fraction of occluded marker samples */
    double ghosts;                  /* mean ghost points per frame */
    double merge_mm;                /* markers closer than this merge (0: off) */
    int cameras;                    /* 1: visibility from the barn camera layout */
    int landmarks;                  /* 1: the human's markers on a protocol's anatomical landmarks */
} synth_params_t;

/* One placed marker. */
typedef struct {
    char label[REC_LABEL_LEN];
    int segment;
    sk_vec3_t local_m;   /* attachment point in the segment frame (at t = 0) */
    sk_vec3_t normal;    /* outward skin normal in the segment frame */
    sk_vec3_t shift_dir; /* unit tangential direction of the slow shift */
    double shift_max_m;  /* final shift magnitude of this marker */
    double wobble_max_m; /* bound of this marker's wobble */
} synth_marker_t;

/* What the generator actually produced. */
typedef struct {
    double occluded_fraction;      /* over all marker samples (incl. merged-away) */
    double occluded_geometric;     /* share hidden by the camera layout alone */
    long occlusion_runs;
    double longest_gap_s;
    double ghosts_per_frame;
    long ghosts_dropped;           /* births that found no free ghost slot */
    long merged_count;             /* samples merged into another marker */
    double max_shift_m;
    double max_wobble_m;
    double rms_wobble_m;
    double noise_rms_m;
    double joint_limit_excess_rad; /* summed clamp amounts of the motion (0 ideal) */
    double foot_slide_mm_s;        /* mean horizontal hoof/foot speed in stance */
    double foot_stance_z_mm;       /* mean |z| of the contact point in stance */
    double foot_slide_max_mm;      /* max drift of a foot within one stance */
    double subject_height_m;
} synth_stats_t;

typedef struct {
    sk_model_t model;          /* the scaled model the recording was made with */
    synth_params_t params;     /* resolved parameters (defaults filled in) */
    long n_frames;
    double rate_hz;
    int n_markers;
    int n_ghost_slots;
    synth_marker_t *markers;   /* n_markers */
    sk_pose_t *poses;          /* n_frames truth configurations */
    rec_t rec;                 /* n_markers labeled points then ghost slots "*k" */
    unsigned char *occluded;   /* n_frames * n_markers: 1 hidden (any cause) */
    unsigned char *merged;     /* n_frames * n_markers: 1 merged into another */
    unsigned char *stance;     /* n_frames * 4 stance flags of the contact feet */
    synth_stats_t stats;
} synth_result_t;

/* Fill p with the documented defaults for the given model name ("sheep" when
 * NULL). */
void synth_params_default(synth_params_t *p, const char *model);

/* The motion names a model supports, as a NULL-terminated list. */
/* motions of kind 0 the sheep, 1 a biped, 2 any other quadruped (the generic gait) */
const char *const *synth_motion_names(int kind);

/*
 * Generate a recording. Returns 0, or -1 with a one-line reason in err (bad
 * parameter, unknown model or motion, unreadable BVH, out of memory); on
 * error *out is empty (synth_result_free is harmless).
 */
int synth_run(const synth_params_t *p, synth_result_t *out, char *err, size_t errlen);
void synth_result_free(synth_result_t *r);

/* Outputs; each 0 / -1 with a reason in err. */
int synth_write_truth(const synth_result_t *r, const char *path, char *err, size_t errlen);
int synth_write_pose(const synth_result_t *r, const char *path, char *err, size_t errlen);
int synth_write_sidecar(const synth_result_t *r, const char *path, const char *rec_path,
                        char *err, size_t errlen);
/* Side view (x-z) of one frame as SVG. */
int synth_write_picture(const synth_result_t *r, long frame, const char *path, char *err,
                        size_t errlen);

/* World attachment point of marker k in frame f from the truth pose, with
 * the marker's slow shift at that time included when with_shift != 0. */
sk_vec3_t synth_attachment(const synth_result_t *r, int k, long f, int with_shift);
/* Shift of marker k (metres, segment frame) at time t_s. */
sk_vec3_t synth_shift_at(const synth_result_t *r, int k, double t_s);

#endif
