/*
 * fuzz_posedb.c - libFuzzer harness for the pose-database reader
 * (sk_posedb_open, sk_posedb_get; docs/posedb.md) and for the
 * pose-database start on whatever database passes it.
 * Built and run by `make fuzz` (tools/fuzz.sh). Seeds: small human and
 * sheep databases of a few poses (seed_gen.c).
 *
 * The input is tried twice: as it is (the checksums must reject nearly
 * every mutation), and with both CRC-32 fields recomputed, so the fuzzer
 * reaches the header rules and the records behind them. Invariants
 * (abort() when broken): a database accepted has a known model hash
 * match, a size of exactly 64 + poses * record bytes, and every pose it
 * yields has finite unit quaternions (or is reported singular); a rejected one
 * leaves the view empty. Databases of at most 64 poses whose first byte asks
 * for it also run one frame of the start (SK_INIT_POSEDB) on the model's rest-pose marker cloud: its
 * status must be one of the documented ones, and a published pose finite.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "skeltrack/sk_posedb.h"
#include "skeltrack/sk_tracker.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FZ_MAX_BYTES (1U << 20)

static uint8_t g_buf[FZ_MAX_BYTES];
static sk_tracker_t g_t;
static sk_result_t g_res;
static float g_xyz[3U * SK_MAX_OBS];

static void put_u32(uint8_t *b, uint32_t v)
{
    b[0] = (uint8_t)(v & 0xFFU);
    b[1] = (uint8_t)((v >> 8) & 0xFFU);
    b[2] = (uint8_t)((v >> 16) & 0xFFU);
    b[3] = (uint8_t)(v >> 24);
}

static void run_start(const uint8_t *db, size_t size, const sk_model_t *m)
{
    sk_params_t prm;
    sk_frame_t fr;
    sk_frames_t frames;
    sk_pose_t rest;
    sk_status_t st;
    uint32_t s, n = 0;
    sk_params_default(&prm);
    prm.init_method = SK_INIT_POSEDB;
    if (sk_tracker_init(&g_t, &prm, m) != SK_OK) abort();
    if (sk_tracker_set_posedb(&g_t, db, size) != SK_OK) abort();
    /* a cloud: two points per segment of the rest pose, on the bone */
    sk_pose_rest(m, &rest);
    if (sk_fk(m, &rest, &frames) != SK_OK) abort();
    for (s = 0; s < m->n_segments && n + 2U <= SK_MAX_OBS; s++) {
        sk_vec3_t a = sk_frames_point(&frames, s, sk_vec3(0.0f, 0.0f, 0.0f));
        sk_vec3_t b = sk_frames_point(&frames, s, m->seg[s].end_m);
        g_xyz[3 * n] = a.x + 0.03f;
        g_xyz[3 * n + 1] = a.y;
        g_xyz[3 * n + 2] = a.z;
        n++;
        g_xyz[3 * n] = 0.5f * (a.x + b.x);
        g_xyz[3 * n + 1] = 0.5f * (a.y + b.y) + 0.03f;
        g_xyz[3 * n + 2] = 0.5f * (a.z + b.z);
        n++;
    }
    fr.t_us = 0;
    fr.n_obs = n;
    fr.xyz = g_xyz;
    st = sk_tracker_step(&g_t, &fr, &g_res);
    if (st != SK_OK && st != SK_E_NOT_INITIALIZED) abort();
    if (g_res.pose_valid) {
        for (s = 0; s < g_res.n_joints; s++) {
            if (!sk_vec3_isfinite(g_res.joints_m[s])) abort();
        }
    }
}

static void try_db(const uint8_t *d, size_t size, const sk_model_t *m, int start)
{
    sk_posedb_t db;
    sk_status_t st = sk_posedb_open(&db, d, size, m);
    if (st != SK_OK) {
        if (db.data != NULL) abort();
        if (st != SK_E_FORMAT && st != SK_E_DIM && st != SK_E_CAPACITY && st != SK_E_ARG) abort();
        return;
    }
    if (db.data != d || db.n_segments != m->n_segments || db.model_hash != sk_posedb_model_hash(m)) abort();
    if ((size_t)SK_POSEDB_HEADER_BYTES + (size_t)db.n_poses * db.record_bytes != size) abort();
    {
        uint32_t i;
        for (i = 0; i < db.n_poses && i < 256U; i++) {
            sk_pose_t p;
            uint32_t s;
            sk_status_t gs = sk_posedb_get(&db, i, m, &p);
            if (gs == SK_E_SINGULAR) continue; /* a zero quaternion stored: reported, not used */
            if (gs != SK_OK) abort();
            for (s = 0; s < m->n_segments; s++) {
                sk_quat_t q = p.q[s];
                float n2 = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
                if (!isfinite(n2) || fabsf(n2 - 1.0f) > 1e-3f) abort();
            }
            if (!sk_vec3_isfinite(p.root_m)) abort();
        }
        {
            sk_pose_t p;
            if (sk_posedb_get(&db, db.n_poses, m, &p) == SK_OK) abort(); /* one past the end */
        }
    }
    if (start && db.n_poses <= 64U) run_start(d, size, m);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const sk_model_t *m;
    int start;
    if (size < 1 || size > FZ_MAX_BYTES) return 0;
    /* the first byte picks the model (bit 0) and whether the start runs
     * (bits 1-2 both set: a start costs ~0.1 s under the sanitizers); the
     * rest is the database */
    m = sk_model_builtin((data[0] & 1U) ? "sheep" : "human");
    start = (data[0] & 6U) == 6U;
    if (m == NULL) abort();
    data++;
    size--;
    try_db(data, size, m, 0);
    if (size >= SK_POSEDB_HEADER_BYTES) {
        memcpy(g_buf, data, size);
        put_u32(g_buf + 56, sk_posedb_crc32(0U, g_buf + SK_POSEDB_HEADER_BYTES, size - SK_POSEDB_HEADER_BYTES));
        put_u32(g_buf + 60, sk_posedb_crc32(0U, g_buf, 60U));
        try_db(g_buf, size, m, start);
    }
    return 0;
}
