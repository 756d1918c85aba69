/*
 * test_posedb.c - the pose database (sk_posedb.c): the format's reader
 * rejects every malformed input with a status (bad magic, version, header
 * fields, sizes, checksums, another model; every truncation; random byte
 * corruption) and never reads out of bounds; records round-trip within
 * their quantization; and the pose-database start (SK_INIT_POSEDB through
 * sk_tracker_step) recovers a pose of the database from a marker cloud of
 * it, at any heading, place and subject height, and a pose near one of the
 * database within the tolerance of Table I's best bin; a database holding
 * every pose three times gives distinct ICP candidates (twins), and a lone
 * ghost under a subject in the air does not set the cloud's floor.
 *
 * Tolerances: quaternion components 1/32767 (one LSB) after renormalization
 * -> angle error <= 1e-3 rad; root height one LSB of 1/16384 heights.
 * Recovery of a database pose: mean joint error <= 2.5 cm per start (the
 * markers sit one segment radius, 3-14 cm, from the bones and the start
 * knows the proportions only up to one scale factor; measured ~0.5 cm), the
 * height within 5 %. A pose 8 deg (per joint) away from every database
 * pose: <= 5 cm, the paper's strictest Table I bin.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "skeltrack/sk_posedb.h"
#include "skeltrack/sk_tracker.h"
#include "../../core/src/sk_internal.h"

static sk_tracker_t T;
static sk_result_t R;

#define N_FAMILY 36U
#define DB_CAP (SK_POSEDB_HEADER_BYTES + 64U * SK_POSEDB_RECORD_BYTES(SK_MAX_SEGMENTS))
static uint8_t DB[DB_CAP + 16U];
static size_t DB_LEN;
static uint8_t BAD[DB_CAP + 16U];

static uint32_t rng = 777U;
static float urand(void) /* [0, 1) */
{
    rng = rng * 1664525U + 1013904223U;
    return (float)(rng >> 8) / 16777216.0f;
}
static float nrand(void)
{
    float s = 0.0f;
    int k;
    for (k = 0; k < 12; k++) s += urand();
    return s - 6.0f;
}

static int32_t seg(const char *name)
{
    int32_t s = sk_model_find_segment(sk_model_human(), name);
    assert_true(s >= 0);
    return s;
}

/* Put the pose's lowest bone point on the floor (z = 0). */
static void floor_pose(const sk_model_t *m, sk_pose_t *pose)
{
    static sk_frames_t f;
    uint32_t s;
    float zmin = 1e9f;
    assert_int_equal(sk_fk(m, pose, &f), SK_OK);
    for (s = 0; s < m->n_segments; s++) {
        sk_vec3_t a, b;
        sk_frames_bone(m, &f, s, &a, &b);
        zmin = fminf(zmin, fminf(a.z, b.z));
    }
    pose->root_m.z -= zmin;
}

/* Pose i of a family of 36: arms x elbows x hips/knees x trunk lean, rotations by axis. */
static void family_pose(const sk_model_t *m, uint32_t i, sk_pose_t *pose)
{
    static const float arm_deg[3] = {5.0f, 45.0f, 88.0f};
    static const float hip_deg[3] = {0.0f, 40.0f, 85.0f};
    float d2r = 0.01745329f;
    float arm = arm_deg[i % 3U] * d2r;
    float elbow = ((i / 3U) % 2U == 0U ? 5.0f : 70.0f) * d2r;
    float hip = hip_deg[(i / 6U) % 3U] * d2r;
    float lean = ((i / 18U) % 2U == 0U ? 0.0f : 25.0f) * d2r;
    sk_pose_rest(m, pose);
    pose->q[seg("l_upperarm")] = sk_quat_from_rotvec(sk_vec3(arm, 0.0f, 0.0f));
    pose->q[seg("r_upperarm")] = sk_quat_from_rotvec(sk_vec3(-arm, -0.3f * (float)((i / 3U) % 2U), 0.0f));
    pose->q[seg("l_forearm")] = sk_quat_from_rotvec(sk_vec3(0.0f, -elbow, 0.0f));
    pose->q[seg("r_forearm")] = sk_quat_from_rotvec(sk_vec3(0.0f, -elbow, 0.0f));
    pose->q[seg("l_thigh")] = sk_quat_from_rotvec(sk_vec3(0.0f, -hip, 0.0f));
    pose->q[seg("r_thigh")] = sk_quat_from_rotvec(sk_vec3(0.0f, -0.5f * hip, 0.0f));
    pose->q[seg("l_shank")] = sk_quat_from_rotvec(sk_vec3(0.0f, 1.2f * hip, 0.0f));
    pose->q[seg("r_shank")] = sk_quat_from_rotvec(sk_vec3(0.0f, 0.6f * hip, 0.0f));
    pose->q[seg("abdomen")] = sk_quat_from_rotvec(sk_vec3(0.0f, lean, 0.0f));
    floor_pose(m, pose);
}

/* The family as a database (reference model, headings varied: the writer removes them). */
static void build_db(void)
{
    const sk_model_t *m = sk_model_human();
    size_t rb = SK_POSEDB_RECORD_BYTES(m->n_segments);
    uint32_t i;
    for (i = 0; i < N_FAMILY; i++) {
        sk_pose_t p;
        family_pose(m, i, &p);
        p.q[0] = sk_quat_mul(sk_quat_from_axis_angle(sk_vec3(0, 0, 1), 0.37f * (float)i), p.q[0]);
        p.root_m.x = 0.1f * (float)i;
        assert_int_equal(sk_posedb_record_write(&DB[SK_POSEDB_HEADER_BYTES + i * rb], rb, m, &p), SK_OK);
    }
    DB_LEN = SK_POSEDB_HEADER_BYTES + N_FAMILY * rb;
    assert_int_equal(sk_posedb_header_write(DB, m, N_FAMILY, 0.05f,
                                            sk_posedb_crc32(0U, &DB[SK_POSEDB_HEADER_BYTES], N_FAMILY * rb)),
                     SK_OK);
}

static void test_crc_known(void **state)
{
    (void)state;
    assert_int_equal(sk_posedb_crc32(0U, (const uint8_t *)"123456789", 9U), 0xCBF43926U);
    assert_int_equal(sk_posedb_crc32(0U, NULL, 0U), 0U);
    /* incremental = whole */
    assert_int_equal(sk_posedb_crc32(sk_posedb_crc32(0U, (const uint8_t *)"1234", 4U), (const uint8_t *)"56789", 5U),
                     0xCBF43926U);
}

static void test_heading(void **state)
{
    float a;
    (void)state;
    for (a = -3.0f; a < 3.1f; a += 0.5f) {
        sk_quat_t q = sk_quat_from_axis_angle(sk_vec3(0, 0, 1), a);
        sk_quat_t tilt = sk_quat_from_rotvec(sk_vec3(0.2f, -0.3f, 0.0f));
        assert_float_equal(sk_posedb_heading(q), a, 1e-4f);
        /* yaw applied after a tilt: the twist about z is the yaw, up to the tilt's own twist */
        assert_float_equal(sk_posedb_heading(sk_quat_mul(q, tilt)) - sk_posedb_heading(tilt), a, 2e-2f);
    }
}

static void test_roundtrip(void **state)
{
    const sk_model_t *m = sk_model_human();
    sk_posedb_t db;
    sk_pose_t p, q;
    uint8_t rec[SK_POSEDB_RECORD_BYTES(SK_MAX_SEGMENTS) + 4U];
    size_t rb = SK_POSEDB_RECORD_BYTES(m->n_segments);
    uint32_t s, i;
    (void)state;
    build_db();
    assert_int_equal(sk_posedb_open(&db, DB, DB_LEN, m), SK_OK);
    assert_int_equal(db.n_poses, N_FAMILY);
    assert_int_equal(db.n_segments, m->n_segments);
    assert_string_equal(db.model_name, "human");
    assert_float_equal(db.thin_rad, 0.05f, 2e-5f); /* stored in millidegrees */
    for (i = 0; i < N_FAMILY; i++) {
        family_pose(m, i, &p);
        assert_int_equal(sk_posedb_get(&db, i, m, &q), SK_OK);
        /* heading removed, horizontal root at the origin, height kept */
        assert_float_equal(q.root_m.x, 0.0f, 0.0f);
        assert_float_equal(q.root_m.y, 0.0f, 0.0f);
        assert_float_equal(q.root_m.z, p.root_m.z, 2.0f * m->height_m / (float)SK_POSEDB_HEIGHT_DEN);
        for (s = 0; s < m->n_segments; s++) {
            assert_true(sk_quat_angle(p.q[s], q.q[s]) < 1e-3f);
        }
        for (s = m->n_segments; s < SK_MAX_SEGMENTS; s++) {
            assert_float_equal(q.q[s].w, 1.0f, 0.0f);
        }
    }
    /* out of range, wrong model */
    assert_int_equal(sk_posedb_get(&db, N_FAMILY, m, &q), SK_E_ARG);
    assert_int_equal(sk_posedb_get(&db, 0, sk_model_sheep(), &q), sk_model_sheep()->n_segments == m->n_segments ? SK_OK : SK_E_ARG);
    /* the writer stays inside its buffer (canary) and checks its arguments */
    memset(rec, 0xA5, sizeof rec);
    family_pose(m, 3, &p);
    assert_int_equal(sk_posedb_record_write(rec, rb, m, &p), SK_OK);
    for (i = (uint32_t)rb; i < sizeof rec; i++) assert_int_equal(rec[i], 0xA5);
    assert_int_equal(sk_posedb_record_write(rec, rb - 1U, m, &p), SK_E_ARG);
    p.root_m.z = -0.5f;
    assert_int_equal(sk_posedb_record_write(rec, rb, m, &p), SK_E_DIM);
    p.root_m.z = NAN;
    assert_int_equal(sk_posedb_record_write(rec, rb, m, &p), SK_E_NONFINITE);
    assert_int_equal(sk_posedb_header_write(rec, m, 0U, 0.0f, 0U), SK_E_CAPACITY);
}

/* Re-seal a modified header (so a field check, not the checksum, must catch it). */
static void reseal_header(uint8_t *b)
{
    uint32_t c = sk_posedb_crc32(0U, b, 60U);
    b[60] = (uint8_t)c;
    b[61] = (uint8_t)(c >> 8);
    b[62] = (uint8_t)(c >> 16);
    b[63] = (uint8_t)(c >> 24);
}

static sk_status_t open_modified(size_t off, uint8_t val, int reseal)
{
    sk_posedb_t db;
    sk_status_t st;
    memcpy(BAD, DB, DB_LEN);
    BAD[off] = val;
    if (reseal) reseal_header(BAD);
    st = sk_posedb_open(&db, BAD, DB_LEN, sk_model_human());
    if (st != SK_OK) assert_null(db.data);
    return st;
}

static void test_validation(void **state)
{
    const sk_model_t *m = sk_model_human();
    sk_posedb_t db;
    size_t n;
    (void)state;
    build_db();
    assert_int_equal(sk_posedb_open(NULL, DB, DB_LEN, m), SK_E_ARG);
    assert_int_equal(sk_posedb_open(&db, NULL, DB_LEN, m), SK_E_ARG);
    assert_int_equal(sk_posedb_open(&db, DB, DB_LEN, NULL), SK_OK); /* no model check */
    /* magic, version, header length: caught even with a valid header checksum */
    assert_int_equal(open_modified(0, 'X', 1), SK_E_FORMAT);
    assert_int_equal(open_modified(4, 2, 1), SK_E_FORMAT);
    assert_int_equal(open_modified(6, 65, 1), SK_E_FORMAT);
    /* segment count 0, more than this build holds, record length, pose count, LSBs */
    assert_int_equal(open_modified(36, 0, 1), SK_E_FORMAT);
    assert_int_equal(open_modified(37, 1, 1), SK_E_CAPACITY); /* 256 + 17 segments */
    assert_int_equal(open_modified(38, 0, 1), SK_E_FORMAT);
    assert_int_equal(open_modified(40, (uint8_t)(N_FAMILY + 1U), 1), SK_E_FORMAT);
    assert_int_equal(open_modified(40, 0, 1), SK_E_FORMAT);
    assert_int_equal(open_modified(47, 0x7F, 1), SK_E_FORMAT);  /* quaternion denominator huge */
    assert_int_equal(open_modified(45, 0x00, 1), SK_E_FORMAT);  /* ... and tiny (32767 -> 255) */
    assert_int_equal(open_modified(51, 0xFF, 1), SK_E_FORMAT);  /* height denominator huge */
    assert_int_equal(open_modified(55, 0xFF, 1), SK_E_FORMAT);  /* thin beyond 90 deg */
    /* the model name must be NUL-terminated within its 24 bytes */
    memcpy(BAD, DB, DB_LEN);
    memset(&BAD[8], 'a', 24);
    reseal_header(BAD);
    assert_int_equal(sk_posedb_open(&db, BAD, DB_LEN, m), SK_E_FORMAT);
    /* a changed header byte without resealing: the header checksum */
    assert_int_equal(open_modified(20, 0x55, 0), SK_E_FORMAT);
    /* a changed pose byte: the payload checksum */
    assert_int_equal(open_modified(SK_POSEDB_HEADER_BYTES + 100U, (uint8_t)(DB[SK_POSEDB_HEADER_BYTES + 100U] ^ 1U), 0),
                     SK_E_FORMAT);
    /* another model (the same segment count would still differ in names) */
    assert_int_equal(sk_posedb_open(&db, DB, DB_LEN, sk_model_sheep()), SK_E_DIM);
    /* every truncation, and one byte too many */
    for (n = 0; n < DB_LEN; n++) {
        assert_int_not_equal(sk_posedb_open(&db, DB, n, m), SK_OK);
        assert_null(db.data);
    }
    DB[DB_LEN] = 0;
    assert_int_equal(sk_posedb_open(&db, DB, DB_LEN + 1U, m), SK_E_FORMAT);
    assert_int_equal(sk_posedb_open(&db, DB, DB_LEN, m), SK_OK);
}

static void test_random_corruption(void **state)
{
    const sk_model_t *m = sk_model_human();
    sk_posedb_t db;
    int k;
    (void)state;
    build_db();
    for (k = 0; k < 3000; k++) {
        size_t off = (size_t)(urand() * (float)DB_LEN);
        uint8_t x = (uint8_t)(1U + (uint32_t)(urand() * 255.0f));
        memcpy(BAD, DB, DB_LEN);
        BAD[off] ^= x;
        /* CRC-32 detects every error within one byte */
        assert_int_not_equal(sk_posedb_open(&db, BAD, DB_LEN, m), SK_OK);
        assert_null(db.data);
    }
}

static sk_vec3_t perp(sk_vec3_t e)
{
    sk_vec3_t a = (fabsf(e.x) < 0.9f) ? sk_vec3(1, 0, 0) : sk_vec3(0, 1, 0);
    sk_vec3_t u;
    sk_vec3_normalize(sk_vec3_cross(e, a), &u);
    return u;
}

static float XYZ[3 * SK_MAX_OBS];
/* the subject's build: markers GIRTH segment radii off the bone */
static float GIRTH = 1.0f;

/* Markers (3 per segment on the skin, 1 mm noise) of pose p of the model
 * scaled to h, turned by yaw and moved to (x, y); the truth joints into jt. */
static uint32_t make_cloud(const sk_pose_t *p0, float h, float yaw, float x, float y, sk_model_t *scaled, sk_vec3_t *jt)
{
    static sk_frames_t f;
    sk_pose_t p = *p0;
    uint32_t s, k, n = 0;
    float sc;
    assert_int_equal(sk_model_scale(sk_model_human(), h, scaled), SK_OK);
    sc = h / sk_model_human()->height_m;
    p.root_m = sk_vec3(x, y, p0->root_m.z * sc);
    p.q[0] = sk_quat_mul(sk_quat_from_axis_angle(sk_vec3(0, 0, 1), yaw), p0->q[0]);
    assert_int_equal(sk_fk(scaled, &p, &f), SK_OK);
    assert_int_equal(sk_fk_joints(scaled, &f, jt), SK_OK);
    for (s = 0; s < scaled->n_segments; s++) {
        for (k = 0; k < 3; k++) {
            sk_vec3_t e, u, v, d, loc, z;
            float a = 0.9f * (float)s + 2.0943951f * (float)k;
            sk_vec3_normalize(scaled->seg[s].end_m, &e);
            u = perp(e);
            v = sk_vec3_cross(e, u);
            d = sk_vec3_add(sk_vec3_scale(u, cosf(a)), sk_vec3_scale(v, sinf(a)));
            loc = sk_vec3_add(sk_vec3_scale(scaled->seg[s].end_m, 0.25f + 0.25f * (float)k),
                              sk_vec3_scale(d, GIRTH * scaled->seg[s].radius_m));
            z = sk_frames_point(&f, s, loc);
            XYZ[3 * n] = z.x + 0.001f * nrand();
            XYZ[3 * n + 1] = z.y + 0.001f * nrand();
            XYZ[3 * n + 2] = z.z + 0.001f * nrand();
            n++;
        }
    }
    return n;
}

static void posedb_tracker(int with_db)
{
    sk_params_t p;
    sk_params_default(&p);
    p.init_method = SK_INIT_POSEDB;
    assert_int_equal(sk_tracker_init(&T, &p, sk_model_human()), SK_OK);
    if (with_db) assert_int_equal(sk_tracker_set_posedb(&T, DB, DB_LEN), SK_OK);
}

/* One start from the cloud of pose p; returns the mean joint error. */
static float start_error(const sk_pose_t *p, float h, float yaw, float x, float y)
{
    sk_model_t scaled;
    sk_vec3_t jt[SK_MAX_JOINTS];
    sk_frame_t fr;
    float e = 0.0f;
    uint32_t k;
    fr.n_obs = make_cloud(p, h, yaw, x, y, &scaled, jt);
    fr.xyz = XYZ;
    fr.t_us = 1000;
    posedb_tracker(1);
    assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_OK);
    assert_true((R.flags & SK_RF_INIT) != 0U);
    assert_true(R.pose_valid);
    assert_true(R.n_labeled >= fr.n_obs - 2U);
    for (k = 0; k < R.n_joints; k++) e += sk_vec3_dist(jt[k], R.joints_m[k]);
    e /= (float)R.n_joints;
    assert_true(fabsf(T.model.height_m - h) < 0.05f * h);
    assert_true(T.pdb.stats.placements > 0U);
    assert_true(T.pdb.stats.refined >= 1U);
    return e;
}

static void test_recover_own_pose(void **state)
{
    static const uint32_t which[4] = {0U, 13U, 22U, 35U};
    static const float yaws[3] = {0.3f, 2.4f, -1.9f};
    static const float hs[3] = {1.55f, 1.75f, 1.95f};
    const sk_model_t *m = sk_model_human();
    uint32_t wi, yi;
    float worst = 0.0f, sum = 0.0f;
    int n = 0;
    (void)state;
    build_db();
    for (wi = 0; wi < 4; wi++) {
        for (yi = 0; yi < 3; yi++) {
            sk_pose_t p;
            float e;
            family_pose(m, which[wi], &p);
            e = start_error(&p, hs[(wi + yi) % 3], yaws[yi], 1.0f - (float)yi, 0.5f * (float)wi - 0.7f);
            if (e > 0.025f) print_error("pose %u yaw %.1f: mean joint error %.3f m\n", which[wi], (double)yaws[yi], (double)e);
            assert_true(e <= 0.025f);
            assert_int_equal(T.pdb.stats.best_pose, which[wi]);
            worst = fmaxf(worst, e);
            sum += e;
            n++;
        }
    }
    print_message("own poses: mean joint error %.4f m on average, worst %.4f m\n", (double)(sum / (float)n), (double)worst);
}

static void test_recover_near_pose(void **state)
{
    const sk_model_t *m = sk_model_human();
    static const char *const bend[6] = {"l_upperarm", "r_forearm", "l_thigh", "r_shank", "abdomen", "neck"};
    uint32_t i, b;
    (void)state;
    build_db();
    for (i = 4; i < N_FAMILY; i += 9) {
        sk_pose_t p;
        float e;
        family_pose(m, i, &p);
        for (b = 0; b < 6; b++) {
            int32_t s = seg(bend[b]);
            sk_quat_t d = sk_quat_from_rotvec(sk_vec3(0.0f, ((b % 2U) == 0U ? 1.0f : -1.0f) * 0.14f, 0.0f));
            p.q[s] = sk_quat_mul(p.q[s], d); /* 8 deg */
        }
        floor_pose(m, &p);
        e = start_error(&p, 1.8f, -0.6f + (float)i * 0.2f, 0.2f, -0.4f);
        if (e > 0.05f) print_error("near pose %u: mean joint error %.3f m\n", i, (double)e);
        assert_true(e <= 0.05f);
    }
}

/* The paper's hypothesis tracking: the start declines while its window
 * fills, decides on the last frame (within the same tolerance), and a break
 * in the frames starts the window again. */
static void test_window(void **state)
{
    const sk_model_t *m = sk_model_human();
    sk_params_t prm;
    sk_pose_t p;
    sk_model_t scaled;
    sk_vec3_t jt[SK_MAX_JOINTS];
    sk_frame_t fr;
    uint32_t k, j;
    const uint32_t win = (SK_INIT_WINDOW < 4U) ? SK_INIT_WINDOW : 4U;
    float e = 0.0f;
    (void)state;
    build_db();
    sk_params_default(&prm);
    prm.init_method = SK_INIT_POSEDB;
    prm.init_window = win;
    assert_int_equal(sk_tracker_init(&T, &prm, m), SK_OK);
    assert_int_equal(sk_tracker_set_posedb(&T, DB, DB_LEN), SK_OK);
    for (k = 0; k < win; k++) {
        /* pose 13 with the left forearm swinging a little: the markers move */
        family_pose(m, 13, &p);
        p.q[seg("l_forearm")] = sk_quat_mul(p.q[seg("l_forearm")], sk_quat_from_rotvec(sk_vec3(0.0f, -0.02f * (float)k, 0.0f)));
        fr.n_obs = make_cloud(&p, 1.8f, 0.8f, 0.3f, -0.2f, &scaled, jt);
        fr.xyz = XYZ;
        fr.t_us = 10000 * (int64_t)(k + 1U);
        if (k + 1U < win) {
            assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_E_NOT_INITIALIZED);
            assert_int_equal(T.pdb.win_count, k + 1U);
        } else {
            assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_OK);
            assert_true((R.flags & SK_RF_INIT) != 0U);
        }
    }
    for (j = 0; j < R.n_joints; j++) e += sk_vec3_dist(jt[j], R.joints_m[j]);
    e /= (float)R.n_joints;
    assert_true(e <= 0.025f);
    assert_int_equal(T.pdb.stats.window_frames, win);
    assert_int_equal(T.pdb.stats.best_pose, 13U);
    /* a gap restarts the window: after a 0.5 s gap the next frame is its first */
    sk_tracker_reset(&T);
    fr.t_us += 10000;
    assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_E_NOT_INITIALIZED);
    assert_int_equal(T.pdb.win_count, 1U);
    fr.t_us += 500000;
    assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_E_NOT_INITIALIZED);
    assert_int_equal(T.pdb.win_count, 1U);
    /* out-of-range windows are rejected by sk_tracker_init */
    prm.init_window = 0U;
    assert_int_equal(sk_tracker_init(&T, &prm, m), SK_E_ARG);
    prm.init_window = SK_INIT_WINDOW + 1U;
    assert_int_equal(sk_tracker_init(&T, &prm, m), SK_E_ARG);
}

/* Twins: a database holding every pose three times (a periodic motion
 * repeats its poses exactly) must not spend several ICP places on one fit:
 * no two candidates are the same database pose at the same heading. */
#define N_TWIN_BASE 21U
static void build_db_thrice(void)
{
    const sk_model_t *m = sk_model_human();
    size_t rb = SK_POSEDB_RECORD_BYTES(m->n_segments);
    uint32_t i;
    for (i = 0; i < 3U * N_TWIN_BASE; i++) {
        sk_pose_t p;
        family_pose(m, i % N_TWIN_BASE, &p);
        assert_int_equal(sk_posedb_record_write(&DB[SK_POSEDB_HEADER_BYTES + i * rb], rb, m, &p), SK_OK);
    }
    DB_LEN = SK_POSEDB_HEADER_BYTES + 3U * N_TWIN_BASE * rb;
    assert_int_equal(sk_posedb_header_write(DB, m, 3U * N_TWIN_BASE, 0.05f,
                                            sk_posedb_crc32(0U, &DB[SK_POSEDB_HEADER_BYTES], 3U * N_TWIN_BASE * rb)),
                     SK_OK);
}

static void test_twins(void **state)
{
    sk_pose_t p;
    float e;
    uint32_t a, b;
    (void)state;
    build_db_thrice();
    family_pose(sk_model_human(), 13U, &p);
    e = start_error(&p, 1.7f, 1.1f, 0.4f, -0.3f);
    assert_true(e <= 0.025f);
    assert_int_equal(T.pdb.stats.best_pose % N_TWIN_BASE, 13U);
    assert_true(T.pdb.n_cand >= 2U);
    for (a = 0; a < T.pdb.n_cand; a++) {
        for (b = a + 1U; b < T.pdb.n_cand; b++) {
            float dy = sk_posedb_heading(T.pdb.cand_pose[a].q[0]) - sk_posedb_heading(T.pdb.cand_pose[b].q[0]);
            dy = fabsf(atan2f(sinf(dy), cosf(dy)));
            if ((T.pdb.cand_rec[a] % N_TWIN_BASE) == (T.pdb.cand_rec[b] % N_TWIN_BASE)) {
                if (dy < 0.05f) print_error("candidates %u and %u: records %u and %u, one pose\n", a, b,
                                            T.pdb.cand_rec[a], T.pdb.cand_rec[b]);
                assert_true(dy >= 0.05f);
            }
        }
    }
    assert_true(T.pdb.stats.twins > 0U);
}

/* A subject in the air over a floor reflection: the lone ghost under the
 * feet is not the cloud's floor, so the start's height and pose hold
 * (with the ghost as the floor the extent, and the height, came out 21 %
 * too large: 2.13 m for 1.75 m). */
static void test_floor_ghost(void **state)
{
    sk_pose_t p;
    sk_model_t scaled;
    sk_vec3_t jt[SK_MAX_JOINTS];
    sk_frame_t fr;
    float e = 0.0f;
    uint32_t j;
    const float lift = 0.40f;
    const float h = 1.75f;
    (void)state;
    build_db();
    family_pose(sk_model_human(), 22U, &p);
    fr.n_obs = make_cloud(&p, h, -0.7f, 0.5f, 0.2f, &scaled, jt);
    for (j = 0; j < fr.n_obs; j++) XYZ[3 * j + 2] += lift;
    for (j = 0; j < SK_MAX_JOINTS; j++) jt[j].z += lift;
    XYZ[3 * fr.n_obs] = 0.55f;
    XYZ[3 * fr.n_obs + 1] = 0.25f;
    XYZ[3 * fr.n_obs + 2] = 0.003f;
    fr.n_obs++;
    fr.xyz = XYZ;
    fr.t_us = 1000;
    posedb_tracker(1);
    assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_OK);
    assert_true(R.pose_valid);
    for (j = 0; j < R.n_joints; j++) e += sk_vec3_dist(jt[j], R.joints_m[j]);
    e /= (float)R.n_joints;
    if (fabsf(T.model.height_m - h) >= 0.05f * h || e > 0.025f)
        print_error("airborne start: height %.3f m (truth %.2f), mean joint error %.3f m\n", (double)T.model.height_m,
                    (double)h, (double)e);
    assert_true(fabsf(T.model.height_m - h) < 0.05f * h);
    assert_true(e <= 0.025f);
}

/* A subject stockier than the model (markers 1.3 radii off the bone, as
 * marker bases and a heavier build put them) is started near its height,
 * not as a taller body crouched to the cloud, and its build is found: over
 * the 36 poses of the family the mean height error is 3.4 cm (the search at
 * the model's build alone, as before session 10: 6.1 cm). */
static void test_stocky(void **state)
{
    const float h = 1.70f;
    float err = 0.0f;
    uint32_t i;
    (void)state;
    build_db();
    GIRTH = 1.3f;
    for (i = 0; i < N_FAMILY; i++) {
        sk_pose_t p;
        sk_model_t scaled;
        sk_vec3_t jt[SK_MAX_JOINTS];
        sk_frame_t fr;
        family_pose(sk_model_human(), i, &p);
        fr.n_obs = make_cloud(&p, h, 0.4f, -0.3f, 0.6f, &scaled, jt);
        fr.xyz = XYZ;
        fr.t_us = 1000;
        posedb_tracker(1);
        assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_OK);
        assert_true(R.pose_valid);
        if (!(T.pdb.stats.girth > 1.15f) || (T.pdb.stats.passes < 2U))
            print_error("stocky subject, pose %u: build %.3f after %u passes\n", (unsigned)i,
                        (double)T.pdb.stats.girth, (unsigned)T.pdb.stats.passes);
        assert_true(T.pdb.stats.girth > 1.15f);
        assert_true(T.pdb.stats.passes >= 2U);
        err += fabsf(T.model.height_m - h);
    }
    GIRTH = 1.0f;
    err /= (float)N_FAMILY;
    if (err >= 0.025f * h) print_error("stocky subject: mean height error %.3f m\n", (double)err);
    assert_true(err < 0.025f * h);
    /* the model's own build: one search */
    {
        sk_pose_t p;
        sk_model_t scaled;
        sk_vec3_t jt[SK_MAX_JOINTS];
        sk_frame_t fr;
        family_pose(sk_model_human(), 17U, &p);
        fr.n_obs = make_cloud(&p, h, 0.4f, -0.3f, 0.6f, &scaled, jt);
        fr.xyz = XYZ;
        fr.t_us = 1000;
        posedb_tracker(1);
        assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_OK);
        /* its markers sit on the skin: the stockier build is not even tried */
        assert_int_equal(T.pdb.stats.passes, 1U);
        assert_true(fabsf(T.pdb.stats.girth - 1.0f) < 1.0e-6f);
    }
}

static void test_declines(void **state)
{
    sk_pose_t p;
    sk_model_t scaled;
    sk_vec3_t jt[SK_MAX_JOINTS];
    sk_frame_t fr;
    (void)state;
    build_db();
    family_pose(sk_model_human(), 0, &p);
    fr.n_obs = make_cloud(&p, 1.7f, 0.0f, 0.0f, 0.0f, &scaled, jt);
    fr.xyz = XYZ;
    fr.t_us = 0;
    /* no database: declines every frame, harmlessly */
    posedb_tracker(0);
    assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_E_NOT_INITIALIZED);
    assert_false(R.pose_valid);
    assert_int_equal(T.count.init_failures, 1U);
    /* too few points */
    posedb_tracker(1);
    fr.n_obs = 5;
    assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_E_NOT_INITIALIZED);
    /* a flat cloud (no height) */
    {
        uint32_t j;
        fr.n_obs = 30;
        for (j = 0; j < 30; j++) {
            XYZ[3 * j] = 0.1f * (float)j;
            XYZ[3 * j + 1] = 0.05f * (float)(j % 7U);
            XYZ[3 * j + 2] = 0.01f;
        }
        fr.t_us = 10000;
        assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_E_NOT_INITIALIZED);
    }
}

static void test_setter(void **state)
{
    sk_pose_t p;
    sk_model_t scaled;
    sk_vec3_t jt[SK_MAX_JOINTS];
    sk_frame_t fr;
    (void)state;
    build_db();
    posedb_tracker(0);
    assert_int_equal(sk_tracker_set_posedb(NULL, DB, DB_LEN), SK_E_ARG);
    assert_int_equal(sk_tracker_set_posedb(&T, NULL, 10U), SK_E_ARG);
    assert_int_equal(sk_tracker_set_posedb(&T, DB, DB_LEN - 3U), SK_E_FORMAT);
    assert_null(T.pdb.db.data);
    memcpy(BAD, DB, DB_LEN);
    BAD[SK_POSEDB_HEADER_BYTES + 7U] ^= 0x40U;
    assert_int_equal(sk_tracker_set_posedb(&T, BAD, DB_LEN), SK_E_FORMAT);
    assert_null(T.pdb.db.data);
    /* a rejected database leaves the start declining, not crashing */
    family_pose(sk_model_human(), 0, &p);
    fr.n_obs = make_cloud(&p, 1.7f, 0.0f, 0.0f, 0.0f, &scaled, jt);
    fr.xyz = XYZ;
    fr.t_us = 0;
    assert_int_equal(sk_tracker_step(&T, &fr, &R), SK_E_NOT_INITIALIZED);
    /* a good one works, and NULL/0 removes it again */
    assert_int_equal(sk_tracker_set_posedb(&T, DB, DB_LEN), SK_OK);
    assert_ptr_equal(T.pdb.db.data, DB);
    assert_int_equal(sk_tracker_set_posedb(&T, NULL, 0U), SK_OK);
    assert_null(T.pdb.db.data);
    /* sheep tracker, human database */
    {
        sk_params_t prm;
        sk_params_default(&prm);
        prm.init_method = SK_INIT_POSEDB;
        assert_int_equal(sk_tracker_init(&T, &prm, sk_model_sheep()), SK_OK);
        assert_int_equal(sk_tracker_set_posedb(&T, DB, DB_LEN), SK_E_DIM);
    }
    /* the start's memory is inside the tracker, whose size stays bounded */
    assert_true(sizeof(sk_tracker_t) <= 256U * 1024U);
}

/* The heading choice between the finished winner and the finished candidate
 * turned round (docs/posedb.md section 4, step 5), with the figures measured
 * on real starts (scores m^2, implausibility rad^2). */
static void test_turn_wins(void **state)
{
    (void)state;
    /* the tennis serve at the model's build: turned round by score 0.79 and
     * limbs 0.49 less implausible, it wins by the limbs */
    assert_true(sk_posedb_turn_wins(1.966e-4f, 0.841f, 1.562e-4f, 0.352f));
    /* the same with the trunk 1 % longer: score 0.65, limbs 0.16 less
     * implausible: under PDB_TURN_DEV, but both cues agree */
    assert_true(sk_posedb_turn_wins(1.988e-4f, 0.775f, 1.289e-4f, 0.613f));
    /* mocap36: score 0.97, limbs 0.003 less implausible, a tie: the winner stays */
    assert_false(sk_posedb_turn_wins(1.0e-4f, 0.316f, 0.97e-4f, 0.313f));
    /* score 0.9 only, limbs 0.16 less implausible: the winner stays */
    assert_false(sk_posedb_turn_wins(1.0e-4f, 0.775f, 0.9e-4f, 0.613f));
    /* a far lower score, but its limbs more implausible: the winner stays */
    assert_false(sk_posedb_turn_wins(2.0e-4f, 0.40f, 1.0e-4f, 0.45f));
    /* far less implausible limbs, but a higher score: the winner stays */
    assert_false(sk_posedb_turn_wins(1.0e-4f, 0.90f, 1.1e-4f, 0.30f));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc_known),
        cmocka_unit_test(test_heading),
        cmocka_unit_test(test_turn_wins),
        cmocka_unit_test(test_roundtrip),
        cmocka_unit_test(test_validation),
        cmocka_unit_test(test_random_corruption),
        cmocka_unit_test(test_recover_own_pose),
        cmocka_unit_test(test_recover_near_pose),
        cmocka_unit_test(test_window),
        cmocka_unit_test(test_twins),
        cmocka_unit_test(test_floor_ghost),
        cmocka_unit_test(test_stocky),
        cmocka_unit_test(test_declines),
        cmocka_unit_test(test_setter),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
