/*
 * sk_posedb.h - the pose database (paper IV-A): its binary format, read in
 * place from caller-provided const memory (flash on a board), and the work
 * area of the pose-database start that lives inside sk_tracker_t.
 *
 * A database is a 64-byte little-endian header and n_poses fixed-size
 * records; a record holds one int16-quantized unit quaternion per segment
 * (the local rotations; the root's with its heading removed) and the root
 * height above the floor in units of the model's reference height.
 * docs/posedb.md is the format's specification. The core never copies or
 * writes the database; sk_posedb_open validates it completely (magic,
 * version, sizes, checksums, model) so that the search can read any record
 * without further checks.
 *
 * The encoder (sk_posedb_header_write, sk_posedb_record_write) is here too,
 * so the host's builder and the core share one definition of the format.
 */
#ifndef SKELTRACK_SK_POSEDB_H
#define SKELTRACK_SK_POSEDB_H

#include <stddef.h>
#include <stdint.h>
#include "skeltrack/sk_config.h"
#include "skeltrack/sk_skeleton.h"
#include "skeltrack/sk_status.h"

#define SK_POSEDB_VERSION 1U
#define SK_POSEDB_HEADER_BYTES 64U
/* Bytes of one record for a model of n segments: 4 int16 per segment, the
 * uint16 root height and a uint16 reserved word. */
#define SK_POSEDB_RECORD_BYTES(n) ((8U * (uint32_t)(n)) + 4U)
/* Largest database the format describes (n_poses is checked against it). */
#define SK_POSEDB_MAX_POSES 16777216U

/* Quantization of the version-1 writer: a stored integer is value * DEN. */
#define SK_POSEDB_QUAT_DEN 32767U   /* quaternion components */
#define SK_POSEDB_HEIGHT_DEN 16384U /* root height / model reference height */

/* Refinement ICP fits of the best hypotheses (the search's last stage). */
#ifndef SK_POSEDB_REFINE
#define SK_POSEDB_REFINE 12U
#endif
#if (SK_POSEDB_REFINE < 1U) || (SK_POSEDB_REFINE > SK_MAX_HYPOTHESES)
#error "SK_POSEDB_REFINE must be in [1, SK_MAX_HYPOTHESES]"
#endif

/* A validated view of a database in caller memory. */
typedef struct {
    const uint8_t *data;   /* NULL: no database */
    size_t size;
    uint32_t n_poses;
    uint32_t n_segments;
    uint32_t record_bytes;
    uint32_t model_hash;
    float quat_lsb;        /* 1 / the stored quaternion denominator */
    float height_lsb;      /* 1 / the stored height denominator */
    float thin_rad;        /* near-duplicate threshold the builder used (information) */
    char model_name[SK_NAME_LEN];
} sk_posedb_t;

/* One placed database pose: a candidate C_1,i of the start. */
typedef struct {
    uint32_t pose;         /* record index */
    float yaw_rad;         /* heading given to the root */
    float height_m;        /* subject height (the model scaled to it) */
    float score;           /* log of eq. 2 minus the empty-segment penalty */
    sk_vec3_t root_m;      /* root position in the world */
} sk_posedb_hyp_t;

/* Statistics of the last pose-database start (for benchmarks and docs). */
typedef struct {
    uint32_t placements;   /* pose x heading placements considered */
    uint32_t pruned_height;/* rejected: the implied subject height is implausible */
    uint32_t pruned_bound; /* rejected by the partial log-likelihood bound */
    uint32_t pruned_occupied; /* rejected: too few segments get a point (paper IV-A) */
    uint32_t scored;       /* fully scored placements */
    uint32_t refined;      /* ICP fits of the best hypotheses */
    uint32_t twins;        /* placements and refined hypotheses dropped as twins of a
                              better one (the same body placed alike) */
    uint32_t limbs_swapped;/* limb chains taken from other database poses */
    uint32_t points;       /* valid points of the frame used */
    float best_rms_m;      /* fit RMS of the chosen hypothesis */
    float best_score;      /* its rank score (eq. 2, log) */
    uint32_t best_pose;    /* its record index */
    uint32_t window_frames;/* frames the candidates were tracked over (0: single frame) */
    float window_lambda;   /* the winner's optimization error over them plus its first-frame
                              fit score, m^2 per marker */
    uint32_t window_choice;/* the winner's candidate index (0: the single-frame winner) */
    uint32_t passes;       /* searches run (pdb_builds: 1, 2, or 3 with a window) */
    float girth;           /* the subject's build chosen: skin radii over the model's (1: as the model) */
} sk_posedb_stats_t;

/* Work area of the pose-database start inside sk_tracker_t. */
typedef struct {
    sk_posedb_t db;
    float len_scale;                 /* the start's length scale (1 for bodies of 0.7 m and larger) */
    float girth;                     /* skin radii of the search over the model's (pdb_builds) */
    uint32_t n_recs;                 /* 0: the search places every record; else only recs[] */
    uint32_t recs[SK_MAX_HYPOTHESES];/* the records of the first search's hypotheses, ascending */
    /* the first search's winner while the stockier build is tried (pdb_builds) */
    sk_pose_t keep_pose;
    float keep_height_m;
    float keep_rms_m;
    float keep_score;                /* its stats.best_score and best_pose */
    uint32_t keep_rec;
    uint32_t n_hyp;
    sk_posedb_hyp_t hyp[SK_MAX_HYPOTHESES]; /* the best placements, best first after the search */
    sk_posedb_stats_t stats;
    uint32_t n_pts;
    sk_vec3_t pts[SK_MAX_OBS];   /* valid points, extremities first, minus the cloud centroid */
    sk_vec3_t loc[SK_MAX_OBS];   /* the same in the frame of the pose being scored; once started,
                                    the limb search's points (sk_posedb_limb_start) */
    sk_vec3_t sa[SK_MAX_SEGMENTS];   /* bone base of the unit-scale pose (root at the origin) */
    sk_vec3_t sab[SK_MAX_SEGMENTS];  /* bone vector */
    float sinv[SK_MAX_SEGMENTS];     /* 1 / |bone|^2 (0 for a point bone) */
    float srad[SK_MAX_SEGMENTS];     /* radius, unit scale */
    float sisig[SK_MAX_SEGMENTS];    /* 1 / sigma of the likelihood, unit scale */
    float sreach2[SK_MAX_SEGMENTS];  /* squared distance beyond which L is at its floor */
    uint8_t occ[SK_MAX_SEGMENTS];
    int8_t chain[SK_MAX_SEGMENTS];   /* limb chain of each segment, -1 for the trunk */
    float fixed[SK_MAX_OBS];         /* best log-likelihood of a point off the chain being replaced */
    uint16_t near[SK_MAX_OBS];       /* points within reach of that chain */
    sk_pose_t prior;                 /* the database pose an ICP fit starts from and is held to;
                                        once started, the limb search's database start */
    sk_pose_t best_prior;            /* the same for the single-frame winner */
    /* candidates: the ICP-fitted best hypotheses of the first frame (0: the winner) */
    uint32_t n_cand;
    sk_pose_t cand_pose[SK_POSEDB_REFINE];
    float cand_height[SK_POSEDB_REFINE];
    float cand_fit[SK_POSEDB_REFINE];
    float cand_rms[SK_POSEDB_REFINE];
    uint32_t cand_rec[SK_POSEDB_REFINE];
    /* the window of frames the candidates are tracked over (paper IV-A) */
    uint32_t win_count;              /* frames buffered */
    uint32_t win_frame;              /* the tracker's frame counter at the last one */
    uint16_t win_n[SK_INIT_WINDOW];
    sk_vec3_t win_pts[SK_INIT_WINDOW][SK_MAX_OBS];
    uint8_t mk_seg[SK_MAX_MARKERS];  /* one candidate's markers while it is tracked */
    sk_vec3_t mk_off[SK_MAX_MARKERS];
    sk_vec3_t mk_pos[SK_MAX_MARKERS];
} sk_posedb_work_t;

/* FNV-1a 32 of a model's topology (body, segment count, names, parents):
 * what a database is valid for. 0 for NULL. */
uint32_t sk_posedb_model_hash(const sk_model_t *m);

/* CRC-32 (IEEE 802.3, reflected, as zlib) continued from crc over n bytes;
 * start with crc = 0. */
uint32_t sk_posedb_crc32(uint32_t crc, const uint8_t *p, size_t n);

/*
 * Validate a database of size bytes at data and fill the view *db (which
 * keeps the pointer: the memory must outlive every use). m may be NULL (no
 * model check; e.g. `skeltrack posedb info`).
 * Returns SK_OK, SK_E_ARG (NULL db, NULL data with size > 0), SK_E_FORMAT
 * (bad magic, unknown version, truncated or oversized, inconsistent
 * header, checksum mismatch, no pose), SK_E_DIM (built for a model with
 * another topology than m). On error *db is cleared (db->data == NULL).
 */
sk_status_t sk_posedb_open(sk_posedb_t *db, const uint8_t *data, size_t size, const sk_model_t *m);

/*
 * Decode record i for model m (the model the database was opened for, at
 * any scale): local rotations as stored (root heading 0), root at
 * (0, 0, stored height * m->height_m). Returns SK_OK, SK_E_ARG (NULL,
 * i >= n_poses, segment count differs), SK_E_SINGULAR (a stored quaternion
 * is zero: the identity is used for it).
 */
sk_status_t sk_posedb_get(const sk_posedb_t *db, uint32_t i, const sk_model_t *m, sk_pose_t *pose);

/* Heading (yaw about +z, radians) of a root rotation: the twist of q about z. */
float sk_posedb_heading(sk_quat_t q);

/*
 * Encode one pose of model m (at any scale, floor at z = 0) as a record of
 * SK_POSEDB_RECORD_BYTES(m->n_segments) bytes into out (cap bytes): the
 * root's heading is removed, quaternions get w >= 0 and are quantized.
 * Returns SK_OK, SK_E_ARG (NULL, cap too small), SK_E_NONFINITE, SK_E_DIM
 * (root height outside [0, 4) model heights).
 */
sk_status_t sk_posedb_record_write(uint8_t *out, size_t cap, const sk_model_t *m, const sk_pose_t *pose);

/*
 * Write the 64-byte header for n_poses records of model m whose bytes
 * have CRC-32 payload_crc; thin_rad in [0, pi/2] is stored in millidegrees
 * (information only). Returns SK_OK, SK_E_ARG, SK_E_CAPACITY
 * (n_poses == 0 or > SK_POSEDB_MAX_POSES).
 */
sk_status_t sk_posedb_header_write(uint8_t out[SK_POSEDB_HEADER_BYTES], const sk_model_t *m, uint32_t n_poses,
                                   float thin_rad, uint32_t payload_crc);

#endif /* SKELTRACK_SK_POSEDB_H */
