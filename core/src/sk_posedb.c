/*
 * sk_posedb.c - the pose database (paper IV-A): the format's reader and
 * writer, and the pose-database start. docs/posedb.md has the details and
 * the measured effect of each stage.
 *
 * The start, from one frame of unlabeled points:
 *   1. cloud: centroid, floor, top and principal horizontal axis; the
 *      points ordered extremities first (furthest from the centroid);
 *   2. every database pose: decoded, forward kinematics at unit scale; its
 *      vertical bone extent against the cloud's gives the subject height
 *      (implausible heights are pruned), its principal horizontal axis
 *      against the cloud's two headings (four when either axis is
 *      ambiguous); lowest bone point on the floor, body centroid over the
 *      cloud's;
 *   3. every placement ranked by eq. 2 as a sum of logs (each point on its
 *      most likely segment, floored so that a ghost costs a constant); all
 *      terms are <= 0, so a partial sum bounds the total and a placement is
 *      dropped as soon as it falls below the worst of the SK_MAX_HYPOTHESES
 *      kept (a min-heap; a first pass over every 16th pose fills it with
 *      good ones); too few occupied segments prune (the paper's test), the
 *      other empty ones cost a penalty each;
 *   4. the best PDB_LOCAL placements refined by a pattern search over
 *      heading, height (held to the extent's estimate) and root offset;
 *   5. the best SK_POSEDB_REFINE (some reserved for the opposite heading)
 *      fitted by the ICP loop of the model-fitting starts, held weakly to
 *      their database pose; the lowest fit score (plus the deviation from
 *      the database pose) and the best one heading the other way are
 *      finished: a poor fit gets its limbs from other database poses (limb
 *      recombination), then a longer ICP and a search over the subject
 *      height; the one turned round wins when it fits better and bends its
 *      limbs clearly more as database poses do;
 *   6. with init_window > 1 the candidates of stage 5 are tracked over the
 *      next frames (fixed markers, offsets and segments from the first
 *      frame, optimal assignment, eq. 4) and the lowest optimization error
 *      lambda (plus the first frame's fit) wins, as in the paper.
 * Accepted when the fit RMS is within init_max_rms_m. Nothing is allocated:
 * the work area is t->pdb, the database is read in place.
 */
#include "skeltrack/sk_posedb.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "skeltrack/sk_assign.h"
#include "sk_internal.h"
#include "sk_mathf.h"

/* ---- format -------------------------------------------------------------- */

#define PDB_OFF_VERSION 4U
#define PDB_OFF_HDRLEN 6U
#define PDB_OFF_NAME 8U
#define PDB_NAME_BYTES 24U
#define PDB_OFF_HASH 32U
#define PDB_OFF_NSEG 36U
#define PDB_OFF_RECLEN 38U
#define PDB_OFF_NPOSES 40U
#define PDB_OFF_QDEN 44U
#define PDB_OFF_HDEN 48U
#define PDB_OFF_THIN 52U
#define PDB_OFF_PCRC 56U
#define PDB_OFF_HCRC 60U

static uint32_t rd_u16(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8U);
}

static uint32_t rd_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8U) | ((uint32_t)p[2] << 16U) | ((uint32_t)p[3] << 24U);
}

static void wr_u16(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFU);
    p[1] = (uint8_t)((v >> 8U) & 0xFFU);
}

static void wr_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFU);
    p[1] = (uint8_t)((v >> 8U) & 0xFFU);
    p[2] = (uint8_t)((v >> 16U) & 0xFFU);
    p[3] = (uint8_t)((v >> 24U) & 0xFFU);
}

static uint32_t fnv_byte(uint32_t h, uint32_t b)
{
    return (h ^ (b & 0xFFU)) * 16777619U;
}

static uint32_t fnv_u32(uint32_t h, uint32_t v)
{
    uint32_t r = fnv_byte(h, v);
    r = fnv_byte(r, v >> 8U);
    r = fnv_byte(r, v >> 16U);
    return fnv_byte(r, v >> 24U);
}

uint32_t sk_posedb_model_hash(const sk_model_t *m)
{
    uint32_t h = 0U;
    if (m != NULL) {
        uint32_t s;
        uint32_t k;
        h = fnv_u32(2166136261U, m->body);
        h = fnv_u32(h, m->n_segments);
        for (s = 0U; (s < m->n_segments) && (s < SK_MAX_SEGMENTS); s++) {
            for (k = 0U; k < SK_NAME_LEN; k++) {
                uint32_t ch = (uint32_t)(uint8_t)m->seg[s].name[k];
                if (ch == 0U) {
                    break;
                }
                h = fnv_byte(h, ch);
            }
            h = fnv_byte(h, 0U);
            h = fnv_u32(h, (uint32_t)m->seg[s].parent);
        }
    }
    return h;
}

uint32_t sk_posedb_crc32(uint32_t crc, const uint8_t *p, size_t n)
{
    /* nibble table of the reflected polynomial 0xEDB88320 */
    static const uint32_t crc_tab[16] = {0x00000000U, 0x1DB71064U, 0x3B6E20C8U, 0x26D930ACU, 0x76DC4190U, 0x6B6B51F4U,
                                         0x4DB26158U, 0x5005713CU, 0xEDB88320U, 0xF00F9344U, 0xD6D6A3E8U, 0xCB61B38CU,
                                         0x9B64C2B0U, 0x86D3D2D4U, 0xA00AE278U, 0xBDBDF21CU};
    uint32_t c = ~crc;
    if (p != NULL) {
        size_t i;
        for (i = 0U; i < n; i++) {
            c ^= (uint32_t)p[i];
            c = (c >> 4U) ^ crc_tab[c & 15U];
            c = (c >> 4U) ^ crc_tab[c & 15U];
        }
    }
    return ~c;
}

static sk_status_t header_check(sk_posedb_t *db, const uint8_t *data, size_t size)
{
    sk_status_t st = SK_OK;
    uint32_t nseg = 0U;
    uint32_t rec = 0U;
    uint32_t n = 0U;
    uint32_t qden = 0U;
    uint32_t hden = 0U;
    uint32_t thin = 0U;
    /* || stops at the first failure: nothing past the header is read before
     * the size check */
    if ((size < (size_t)SK_POSEDB_HEADER_BYTES) || (data[0] != (uint8_t)'S') || (data[1] != (uint8_t)'K') ||
        (data[2] != (uint8_t)'D') || (data[3] != (uint8_t)'B') ||
        (rd_u16(&data[PDB_OFF_VERSION]) != SK_POSEDB_VERSION) ||
        (rd_u16(&data[PDB_OFF_HDRLEN]) != SK_POSEDB_HEADER_BYTES) ||
        (sk_posedb_crc32(0U, data, PDB_OFF_HCRC) != rd_u32(&data[PDB_OFF_HCRC])) ||
        (memchr(&data[PDB_OFF_NAME], 0, PDB_NAME_BYTES) == NULL)) {
        st = SK_E_FORMAT;
    } else {
        nseg = rd_u16(&data[PDB_OFF_NSEG]);
        rec = rd_u16(&data[PDB_OFF_RECLEN]);
        n = rd_u32(&data[PDB_OFF_NPOSES]);
        qden = rd_u32(&data[PDB_OFF_QDEN]);
        hden = rd_u32(&data[PDB_OFF_HDEN]);
        thin = rd_u32(&data[PDB_OFF_THIN]);
    }
    if (st == SK_OK) {
        if (nseg > SK_MAX_SEGMENTS) {
            st = SK_E_CAPACITY;
        } else if ((nseg == 0U) || (rec != SK_POSEDB_RECORD_BYTES(nseg)) || (n == 0U) || (n > SK_POSEDB_MAX_POSES) ||
                   (qden < 1024U) || (qden > 32767U) || (hden < 256U) || (hden > 65535U) || (thin > 90000U)) {
            st = SK_E_FORMAT;
        } else {
            size_t body = size - (size_t)SK_POSEDB_HEADER_BYTES;
            /* exact size, without forming n * rec (it may not fit a 32-bit size_t) */
            if (((body % (size_t)rec) != 0U) || ((body / (size_t)rec) != (size_t)n)) {
                st = SK_E_FORMAT;
            }
        }
    }
    if (st == SK_OK) {
        db->quat_lsb = 1.0f / (float)qden;
        db->height_lsb = 1.0f / (float)hden;
        db->thin_rad = (float)thin * 1.7453293e-5f;
        db->n_segments = nseg;
        db->record_bytes = rec;
        db->n_poses = n;
        db->model_hash = rd_u32(&data[PDB_OFF_HASH]);
    }
    return st;
}

sk_status_t sk_posedb_open(sk_posedb_t *db, const uint8_t *data, size_t size, const sk_model_t *m)
{
    sk_status_t st = SK_OK;
    if (db == NULL) {
        st = SK_E_ARG;
    } else {
        (void)memset(db, 0, sizeof *db);
        if (data == NULL) {
            st = SK_E_ARG;
        } else {
            st = header_check(db, data, size);
        }
    }
    if ((st == SK_OK) &&
        (sk_posedb_crc32(0U, &data[SK_POSEDB_HEADER_BYTES], size - (size_t)SK_POSEDB_HEADER_BYTES) !=
         rd_u32(&data[PDB_OFF_PCRC]))) {
        st = SK_E_FORMAT;
    }
    if ((st == SK_OK) && (m != NULL) &&
        ((m->n_segments != db->n_segments) || (sk_posedb_model_hash(m) != db->model_hash))) {
        st = SK_E_DIM;
    }
    if (st == SK_OK) {
        uint32_t k;
        for (k = 0U; ((k + 1U) < SK_NAME_LEN) && (k < PDB_NAME_BYTES); k++) {
            db->model_name[k] = (char)data[PDB_OFF_NAME + k];
        }
        db->model_name[SK_NAME_LEN - 1U] = '\0';
        db->data = data;
        db->size = size;
    } else if (db != NULL) {
        (void)memset(db, 0, sizeof *db);
    } else {
        /* nothing to clear */
    }
    return st;
}

/* Byte offset of record i (i < n_poses: the size was checked at open). */
static size_t rec_off(const sk_posedb_t *db, uint32_t i)
{
    return (size_t)SK_POSEDB_HEADER_BYTES + ((size_t)i * (size_t)db->record_bytes);
}

static int32_t db_i16(const sk_posedb_t *db, size_t off)
{
    uint32_t u = (uint32_t)db->data[off] | ((uint32_t)db->data[off + 1U] << 8U);
    return (u >= 32768U) ? ((int32_t)u - 65536) : (int32_t)u;
}

/* The stored local rotation of segment s in record i, normalized. */
static sk_status_t db_quat(const sk_posedb_t *db, uint32_t i, uint32_t s, sk_quat_t *q)
{
    size_t off = rec_off(db, i) + ((size_t)s * 8U);
    sk_quat_t r;
    r.w = (float)db_i16(db, off) * db->quat_lsb;
    r.x = (float)db_i16(db, off + 2U) * db->quat_lsb;
    r.y = (float)db_i16(db, off + 4U) * db->quat_lsb;
    r.z = (float)db_i16(db, off + 6U) * db->quat_lsb;
    return sk_quat_normalize(r, q);
}

sk_status_t sk_posedb_get(const sk_posedb_t *db, uint32_t i, const sk_model_t *m, sk_pose_t *pose)
{
    sk_status_t st = SK_OK;
    if ((db == NULL) || (m == NULL) || (pose == NULL) || (db->data == NULL) || (i >= db->n_poses) ||
        (m->n_segments != db->n_segments)) {
        st = SK_E_ARG;
    } else {
        size_t hoff = rec_off(db, i) + ((size_t)db->n_segments * 8U);
        uint32_t hq = (uint32_t)db->data[hoff] | ((uint32_t)db->data[hoff + 1U] << 8U);
        uint32_t s;
        for (s = 0U; s < SK_MAX_SEGMENTS; s++) {
            pose->q[s] = sk_quat_identity();
        }
        for (s = 0U; s < db->n_segments; s++) {
            if (db_quat(db, i, s, &pose->q[s]) != SK_OK) {
                st = SK_E_SINGULAR;
            }
        }
        pose->root_m = sk_vec3(0.0f, 0.0f, (float)hq * db->height_lsb * m->height_m);
    }
    return st;
}

static float wrap_pi(float a)
{
    float r = a;
    if (r > 3.14159265f) {
        r -= 6.28318531f;
    }
    if (r < -3.14159265f) {
        r += 6.28318531f;
    }
    return r;
}

float sk_posedb_heading(sk_quat_t q)
{
    /* twist about z of q = (w, x, y, z): (w, 0, 0, z) normalized, angle 2 atan2(z, w) */
    return wrap_pi(2.0f * sk_atan2f(q.z, q.w));
}

/* round(v * den) clamped to [lo, hi] */
static int32_t quantize(float v, uint32_t den, int32_t lo, int32_t hi)
{
    float x = floorf((v * (float)den) + 0.5f);
    int32_t r = lo;
    if (x > (float)hi) {
        r = hi;
    } else if (x > (float)lo) {
        r = (int32_t)x;
    } else {
        /* at or below lo (NaN is rejected by the caller) */
    }
    return r;
}

sk_status_t sk_posedb_record_write(uint8_t *out, size_t cap, const sk_model_t *m, const sk_pose_t *pose)
{
    sk_status_t st = SK_OK;
    uint32_t s;
    uint32_t rb = 0U;
    if ((m != NULL) && (m->n_segments <= SK_MAX_SEGMENTS)) {
        rb = SK_POSEDB_RECORD_BYTES(m->n_segments);
    }
    if ((out == NULL) || (m == NULL) || (pose == NULL) || (m->n_segments == 0U) ||
        (m->n_segments > SK_MAX_SEGMENTS) || !(m->height_m > 0.0f) || (cap < (size_t)rb)) {
        st = SK_E_ARG;
    } else if (!sk_vec3_isfinite(pose->root_m)) {
        st = SK_E_NONFINITE;
    } else {
        for (s = 0U; s < m->n_segments; s++) {
            if (isfinite(pose->q[s].w + pose->q[s].x + pose->q[s].y + pose->q[s].z) == 0) {
                st = SK_E_NONFINITE;
            }
        }
    }
    if (st == SK_OK) {
        float h = pose->root_m.z / m->height_m;
        if (!(h >= 0.0f) || !(h < 4.0f)) {
            st = SK_E_DIM;
        } else {
            float yaw = sk_posedb_heading(pose->q[0]);
            sk_quat_t unyaw = sk_quat_from_axis_angle(sk_vec3(0.0f, 0.0f, 1.0f), -yaw);
            for (s = 0U; s < m->n_segments; s++) {
                sk_quat_t q = (s == 0U) ? sk_quat_mul(unyaw, pose->q[0]) : pose->q[s];
                sk_quat_t u;
                uint8_t *p = &out[(size_t)8U * (size_t)s];
                (void)sk_quat_normalize(q, &u); /* w >= 0 */
                wr_u16(p, (uint32_t)quantize(u.w, SK_POSEDB_QUAT_DEN, -32767, 32767) & 0xFFFFU);
                wr_u16(&p[2], (uint32_t)quantize(u.x, SK_POSEDB_QUAT_DEN, -32767, 32767) & 0xFFFFU);
                wr_u16(&p[4], (uint32_t)quantize(u.y, SK_POSEDB_QUAT_DEN, -32767, 32767) & 0xFFFFU);
                wr_u16(&p[6], (uint32_t)quantize(u.z, SK_POSEDB_QUAT_DEN, -32767, 32767) & 0xFFFFU);
            }
            wr_u16(&out[(size_t)8U * (size_t)m->n_segments], (uint32_t)quantize(h, SK_POSEDB_HEIGHT_DEN, 0, 65535));
            wr_u16(&out[((size_t)8U * (size_t)m->n_segments) + 2U], 0U);
        }
    }
    return st;
}

sk_status_t sk_posedb_header_write(uint8_t out[SK_POSEDB_HEADER_BYTES], const sk_model_t *m, uint32_t n_poses,
                                   float thin_rad, uint32_t payload_crc)
{
    sk_status_t st = SK_OK;
    if ((out == NULL) || (m == NULL) || (m->n_segments == 0U) || (m->n_segments > SK_MAX_SEGMENTS) ||
        (isfinite(thin_rad) == 0) || !(thin_rad >= 0.0f) || !(thin_rad <= 1.5707964f)) {
        st = SK_E_ARG;
    } else if ((n_poses == 0U) || (n_poses > SK_POSEDB_MAX_POSES)) {
        st = SK_E_CAPACITY;
    } else {
        uint32_t k;
        (void)memset(out, 0, SK_POSEDB_HEADER_BYTES);
        out[0] = (uint8_t)'S';
        out[1] = (uint8_t)'K';
        out[2] = (uint8_t)'D';
        out[3] = (uint8_t)'B';
        wr_u16(&out[PDB_OFF_VERSION], SK_POSEDB_VERSION);
        wr_u16(&out[PDB_OFF_HDRLEN], SK_POSEDB_HEADER_BYTES);
        for (k = 0U; ((k + 1U) < PDB_NAME_BYTES) && (k < SK_NAME_LEN); k++) {
            uint8_t ch = (uint8_t)m->name[k];
            if (ch == 0U) {
                break;
            }
            out[PDB_OFF_NAME + k] = ch;
        }
        wr_u32(&out[PDB_OFF_HASH], sk_posedb_model_hash(m));
        wr_u16(&out[PDB_OFF_NSEG], m->n_segments);
        wr_u16(&out[PDB_OFF_RECLEN], SK_POSEDB_RECORD_BYTES(m->n_segments));
        wr_u32(&out[PDB_OFF_NPOSES], n_poses);
        wr_u32(&out[PDB_OFF_QDEN], SK_POSEDB_QUAT_DEN);
        wr_u32(&out[PDB_OFF_HDEN], SK_POSEDB_HEIGHT_DEN);
        wr_u32(&out[PDB_OFF_THIN], (uint32_t)quantize(thin_rad, 57296U, 0, 90000)); /* millidegrees */
        wr_u32(&out[PDB_OFF_PCRC], payload_crc);
        wr_u32(&out[PDB_OFF_HCRC], sk_posedb_crc32(0U, out, PDB_OFF_HCRC));
    }
    return st;
}

/* ---- the start ----------------------------------------------------------- */

#define PDB_MIN_POINTS 8U
#define PDB_LOG_FLOOR (-8.0f)     /* log L of a point no segment explains: a ghost costs this */
#define PDB_REACH_K 4.0f          /* sqrt(-2 PDB_LOG_FLOOR): beyond r + K sigma L is at the floor */
#define PDB_EMPTY_PENALTY 1.5f    /* per segment that no point rides, log units */
#define PDB_MIN_OCCUPIED 0.5f     /* share of segments that must get a point */
#define PDB_H_MIN 0.70f           /* plausible subject heights, times the model's */
#define PDB_H_MAX 1.35f
#define PDB_EXT_RATIO 0.97f       /* marker extent of a cloud / bone extent of its pose */
#define PDB_NEAR_M 0.25f          /* a point with no other within this (x length scale) is isolated */
#define PDB_ANISO 2.0f            /* eigenvalue ratio under which an axis is ambiguous */
#define PDB_SEED_STRIDE 16U       /* the seeding pass takes every 16th pose */
#define PDB_ICP_ITERS 6U
#define PDB_POLISH_ITERS 20U
#define PDB_ICP_MAX_ITERS 20U
#define PDB_LIK_USE 0.02f         /* ICP ignores points less likely than this everywhere */
#define PDB_MAX_HEADINGS 4U
#define PDB_RECOMB_RMS 0.010f     /* fit RMS above which the winner's limbs are recombined */
#define PDB_RECOMB_MAX 8192U      /* records tried per limb chain (strided) */
#define PDB_RECOMB_GAIN 0.5f      /* log-likelihood a replacement chain must gain */
#define PDB_WIN_GATE_M 0.06f      /* window tracking: largest step of a marker between frames */
#define PDB_WIN_ITERS 8U          /* window tracking: solver iterations per frame */
#define PDB_PRIOR_W 5.0e-5f       /* fit score per rad^2 of deviation from the database pose, m^2 */
#define PDB_SCALE_STEPS 6U        /* heights tried around the winner's */
#define PDB_SCALE_SIGMA 0.04f     /* prior on the height: relative sigma around the extent's */
#define PDB_TURN_DEV 0.25f        /* rad^2 (one limb 30 deg off) less implausible a turned winner must be */
#define PDB_TURN_FIT 0.8f         /* ... or less implausible at all with a score below this times the winner's */
#define PDB_LIMB_MAX 512U         /* records tried for the tracker's limb-search start (strided) */
#define PDB_LIMB_CAP_M 0.10f      /* ... a limb marker's distance to a point counts up to this (x length scale) */
#define PDB_OPPOSITE 4U           /* ICP candidates reserved for the opposite heading */
#define PDB_LOCAL 32U             /* hypotheses refined by the local search */
#define PDB_TWIN_YAW 0.05f        /* twins (hyp_twin): heading within, rad */
#define PDB_TWIN_SCALE 0.01f      /* height within, times the model's */
#define PDB_TWIN_ROOT_M 0.02f     /* root within, m (times the length scale) */
#define PDB_TWIN_DEV2 0.01f       /* database poses within, rad^2 (pose_dev2) */
#define PDB_LOCAL_LEVELS 4U       /* step halvings of the local search */
#define PDB_LOCAL_ITERS 4U        /* sweeps per step size */
#define PDB_LEN_REF_M 0.70f       /* the metric constants are for a body of at least this extent */
#define PDB_MIN_EXTENT_M 0.05f    /* smallest vertical extent of a cloud */
#define PDB_SIG_FLOOR_M 0.01f     /* smallest sigma of the likelihood */
#define PDB_HUBER_M 0.03f         /* Huber width of the ICP */
#define PDB_GIRTH_ALT 1.2f        /* the stockier build tried second, times the model's radii */
#define PDB_GIRTH_GAIN 0.8f       /* its fit RMS must be below this times the model build's */
#define PDB_GIRTH_OUT 1.02f       /* tried when the first fit's markers sit, in the median, this many radii off the bone */
#define PDB_GIRTH_REACH 2.5f      /* points further than this many radii off their bone are not skin */

/* The model at height_m with the search's build: every skin radius times
 * w->girth (pdb_builds). */
static sk_status_t pdb_model(const sk_tracker_t *t, float height_m, sk_model_t *out)
{
    sk_status_t st = sk_model_scale(t->model_ref, height_m, out);
    if (st == SK_OK) {
        uint32_t s;
        for (s = 0U; (s < out->n_segments) && (s < SK_MAX_SEGMENTS); s++) {
            out->seg[s].radius_m *= t->pdb.girth;
        }
    }
    return st;
}

/* Length scale of the start [skeltrack]: the largest extent of the
 * model's rest pose (a biped's stature, a quadruped's length) over
 * PDB_LEN_REF_M, at most 1: 1 for the human and the sheep (every length
 * constant as measured), 0.13 for a mouse of 90 mm, so the metric constants
 * (sigma floor, ICP Huber width, local search steps, the window gate, the
 * fit cap, the acceptance RMS) shrink with the animal. Into w->len_scale;
 * uses t->frames. */
static void pdb_set_len(sk_tracker_t *t)
{
    const sk_model_t *m = t->model_ref;
    float lo[3] = {1.0e9f, 1.0e9f, 1.0e9f};
    float hi[3] = {-1.0e9f, -1.0e9f, -1.0e9f};
    float ext = 0.0f;
    uint32_t s;
    uint32_t k;
    sk_pose_rest(m, &t->iw.pose);
    (void)sk_fk(m, &t->iw.pose, &t->frames);
    for (s = 0U; s < m->n_segments; s++) {
        sk_vec3_t e[2];
        uint32_t q;
        sk_frames_bone(m, &t->frames, s, &e[0], &e[1]);
        for (q = 0U; q < 2U; q++) {
            float v[3];
            v[0] = e[q].x;
            v[1] = e[q].y;
            v[2] = e[q].z;
            for (k = 0U; k < 3U; k++) {
                lo[k] = (v[k] < lo[k]) ? v[k] : lo[k];
                hi[k] = (v[k] > hi[k]) ? v[k] : hi[k];
            }
        }
    }
    for (k = 0U; k < 3U; k++) {
        ext = ((hi[k] - lo[k]) > ext) ? (hi[k] - lo[k]) : ext;
    }
    t->pdb.len_scale = 1.0f;
    if (ext < PDB_LEN_REF_M) {
        float rel = ext / PDB_LEN_REF_M;
        t->pdb.len_scale = (rel > 0.01f) ? rel : 0.01f;
    }
}

static float pdb_len(const sk_posedb_work_t *w)
{
    return w->len_scale;
}

typedef struct {
    sk_vec3_t c;      /* centroid */
    float floor_z;
    float top_z;
    float axis;       /* principal horizontal axis angle, defined modulo pi */
    float ratio;      /* its eigenvalue ratio (>= 1) */
} pdb_cloud_t;

/* Principal axis angle (mod pi) and eigenvalue ratio of a 2-D covariance. */
static void axis_of(float cxx, float cxy, float cyy, float *axis, float *ratio)
{
    float h = 0.5f * (cxx - cyy);
    float rr = sqrtf((h * h) + (cxy * cxy));
    float mean = 0.5f * (cxx + cyy);
    float l2 = mean - rr;
    *axis = 0.5f * sk_atan2f(2.0f * cxy, cxx - cyy);
    if (l2 > (1.0e-6f * (mean + 1.0e-9f))) {
        *ratio = (mean + rr) / l2;
    } else {
        *ratio = 1.0e6f;
    }
}

/* Point j of w->pts has another point within PDB_NEAR_M (times the length
 * scale). */
static bool has_neighbour(const sk_posedb_work_t *w, uint32_t n, uint32_t j)
{
    float r = PDB_NEAR_M * w->len_scale;
    float r2 = r * r;
    bool near = false;
    uint32_t k;
    for (k = 0U; (k < n) && !near; k++) {
        near = (k != j) && (sk_vec3_norm2(sk_vec3_sub(w->pts[k], w->pts[j])) < r2);
    }
    return near;
}

/* Floor and top of the first n points of w->pts; an isolated point is not
 * the floor (unless every point is isolated). A lone point below the feet is
 * a ghost, typically a floor reflection under a subject in the air: the
 * markers of a foot have neighbours within a hand's breadth, and one such
 * ghost under a jump's apex made the extent, hence the start's height, 25 %
 * too large (synthetic jump 758, frame 409: 2.24 m for 1.80 m with the test
 * pose itself as the only database pose). The top keeps every point: sparse
 * sets end in lone markers there (two pelvis markers 28 cm apart on a
 * lower-body set, a box on an arm-only one). */
static void cloud_extent(const sk_posedb_work_t *w, uint32_t n, pdb_cloud_t *c)
{
    uint32_t j;
    c->floor_z = 1.0e9f;
    c->top_z = -1.0e9f;
    for (j = 0U; j < n; j++) {
        float z = w->pts[j].z;
        c->top_z = (z > c->top_z) ? z : c->top_z;
        if ((z < c->floor_z) && has_neighbour(w, n, j)) {
            c->floor_z = z;
        }
    }
    if (!(c->floor_z <= c->top_z)) {
        /* every point isolated: the lowest of all */
        for (j = 0U; j < n; j++) {
            c->floor_z = (w->pts[j].z < c->floor_z) ? w->pts[j].z : c->floor_z;
        }
    }
}

/* Valid points into w->pts (extremities first, centroid removed); cloud statistics. */
static uint32_t cloud_prepare(sk_tracker_t *t, pdb_cloud_t *c)
{
    sk_posedb_work_t *w = &t->pdb;
    float d2[SK_MAX_OBS];
    float cxx = 0.0f;
    float cxy = 0.0f;
    float cyy = 0.0f;
    sk_vec3_t sum = sk_vec3(0.0f, 0.0f, 0.0f);
    uint32_t n = 0U;
    uint32_t j;
    uint32_t k;
    for (j = 0U; (j < t->n_valid) && (j < SK_MAX_OBS); j++) {
        if (t->obs_state[j] == SK_OBS_VALID) {
            sk_vec3_t z = t->obs[j];
            w->pts[n] = z;
            sum = sk_vec3_add(sum, z);
            n++;
        }
    }
    cloud_extent(w, n, c);
    c->c = (n > 0U) ? sk_vec3_scale(sum, 1.0f / (float)n) : sum;
    for (j = 0U; j < n; j++) {
        sk_vec3_t v = sk_vec3_sub(w->pts[j], c->c);
        w->pts[j] = v;
        d2[j] = sk_vec3_norm2(v);
        cxx += v.x * v.x;
        cxy += v.x * v.y;
        cyy += v.y * v.y;
    }
    axis_of(cxx, cxy, cyy, &c->axis, &c->ratio);
    /* insertion sort, furthest first (ties keep the observation order) */
    for (j = 1U; j < n; j++) {
        sk_vec3_t pv = w->pts[j];
        float dv = d2[j];
        for (k = j; k > 0U; k--) {
            if (!(d2[k - 1U] < dv)) {
                break;
            }
            d2[k] = d2[k - 1U];
            w->pts[k] = w->pts[k - 1U];
        }
        d2[k] = dv;
        w->pts[k] = pv;
    }
    w->n_pts = n;
    return n;
}

/* 1 / l2 of a squared bone length; 0 for a point bone (the projection then
 * is its base). */
static float inv_len2(float l2)
{
    float r = 0.0f;
    if (l2 > 1.0e-12f) {
        r = 1.0f / l2;
    }
    return r;
}

/* Pose features at unit scale (root at the origin). */
typedef struct {
    sk_vec3_t g;      /* body centroid: base, middle and end of every bone */
    float zmin;
    float zmax;
    float axis;
    float ratio;
} pdb_shape_t;

/* Bones of the decoded pose (t->frames, unit scale, root at root) into the work area. */
static void pose_shape(sk_tracker_t *t, sk_vec3_t root, pdb_shape_t *sh)
{
    const sk_model_t *m = t->model_ref;
    sk_posedb_work_t *w = &t->pdb;
    sk_vec3_t g = sk_vec3(0.0f, 0.0f, 0.0f);
    float cxx = 0.0f;
    float cxy = 0.0f;
    float cyy = 0.0f;
    uint32_t s;
    uint32_t ns = m->n_segments;
    float inv_n;
    sh->zmin = 1.0e9f;
    sh->zmax = -1.0e9f;
    for (s = 0U; s < ns; s++) {
        sk_vec3_t a;
        sk_vec3_t b;
        float l2;
        sk_frames_bone(m, &t->frames, s, &a, &b);
        a = sk_vec3_sub(a, root);
        b = sk_vec3_sub(b, root);
        w->sa[s] = a;
        w->sab[s] = sk_vec3_sub(b, a);
        l2 = sk_vec3_norm2(w->sab[s]);
        w->sinv[s] = inv_len2(l2);
        w->srad[s] = m->seg[s].radius_m * w->girth;
        g = sk_vec3_add(g, sk_vec3_add(sk_vec3_scale(a, 1.5f), sk_vec3_scale(b, 1.5f)));
        sh->zmin = (a.z < sh->zmin) ? a.z : sh->zmin;
        sh->zmin = (b.z < sh->zmin) ? b.z : sh->zmin;
        sh->zmax = (a.z > sh->zmax) ? a.z : sh->zmax;
        sh->zmax = (b.z > sh->zmax) ? b.z : sh->zmax;
    }
    inv_n = 1.0f / (3.0f * (float)ns); /* ns >= 1 (validated model) */
    g = sk_vec3_scale(g, inv_n);
    for (s = 0U; s < ns; s++) {
        sk_vec3_t a = sk_vec3_sub(w->sa[s], g);
        sk_vec3_t mid = sk_vec3_add(a, sk_vec3_scale(w->sab[s], 0.5f));
        sk_vec3_t b = sk_vec3_add(a, w->sab[s]);
        cxx += (a.x * a.x) + (mid.x * mid.x) + (b.x * b.x);
        cxy += (a.x * a.y) + (mid.x * mid.y) + (b.x * b.y);
        cyy += (a.y * a.y) + (mid.y * mid.y) + (b.y * b.y);
    }
    sh->g = g;
    axis_of(cxx, cxy, cyy, &sh->axis, &sh->ratio);
}

/* Likelihood constants of the bones for a subject scale k (unit-scale units). */
static void bones_scale(sk_posedb_work_t *w, uint32_t ns, float k, float len)
{
    uint32_t s;
    float floor_sig = (PDB_SIG_FLOOR_M * len) / k; /* k >= PDB_H_MIN */
    for (s = 0U; s < ns; s++) {
        float sig = (0.5f * w->srad[s]) + floor_sig;
        float reach = w->srad[s] + (PDB_REACH_K * sig);
        w->sisig[s] = 1.0f / sig;
        w->sreach2[s] = reach * reach;
    }
}

/* "a is a worse hypothesis than b": lower score, ties by pose index then heading. */
static bool hyp_worse(const sk_posedb_hyp_t *a, const sk_posedb_hyp_t *b)
{
    bool r;
    if (a->score < b->score) {
        r = true;
    } else if (a->score > b->score) {
        r = false;
    } else if (a->pose != b->pose) {
        r = (a->pose > b->pose);
    } else {
        r = (a->yaw_rad > b->yaw_rad);
    }
    return r;
}

static void heap_down(sk_posedb_hyp_t *h, uint32_t n, uint32_t start)
{
    uint32_t i = start;
    uint32_t guard;
    for (guard = 0U; guard < 32U; guard++) {
        uint32_t l = (2U * i) + 1U;
        uint32_t r = l + 1U;
        uint32_t m = i;
        if ((l < n) && hyp_worse(&h[l], &h[m])) {
            m = l;
        }
        if ((r < n) && hyp_worse(&h[r], &h[m])) {
            m = r;
        }
        if (m == i) {
            break;
        }
        {
            sk_posedb_hyp_t tmp = h[i];
            h[i] = h[m];
            h[m] = tmp;
        }
        i = m;
    }
}

/* Keep hy among the SK_MAX_HYPOTHESES best (min-heap on the worst). */
static void heap_offer(sk_posedb_work_t *w, const sk_posedb_hyp_t *hy)
{
    if (w->n_hyp < SK_MAX_HYPOTHESES) {
        uint32_t i = w->n_hyp;
        uint32_t guard;
        w->hyp[i] = *hy;
        w->n_hyp++;
        for (guard = 0U; (guard < 32U) && (i > 0U); guard++) {
            uint32_t p = (i - 1U) / 2U;
            if (!hyp_worse(&w->hyp[i], &w->hyp[p])) {
                break;
            }
            {
                sk_posedb_hyp_t tmp = w->hyp[i];
                w->hyp[i] = w->hyp[p];
                w->hyp[p] = tmp;
            }
            i = p;
        }
    } else if (hyp_worse(&w->hyp[0], hy)) {
        w->hyp[0] = *hy;
        heap_down(w->hyp, w->n_hyp, 0U);
    } else {
        /* not better than the worst kept */
    }
}

/* Sort the heap best-first (heap sort: each round the worst left goes to the
 * end of the unsorted part, so the array ends best first). */
static void heap_sort_best_first(sk_posedb_work_t *w)
{
    uint32_t k;
    for (k = w->n_hyp; k > 1U; k--) {
        sk_posedb_hyp_t tmp = w->hyp[0];
        w->hyp[0] = w->hyp[k - 1U];
        w->hyp[k - 1U] = tmp;
        heap_down(w->hyp, k - 1U, 0U);
    }
}

/* Best log-likelihood of unit-frame point p over the bones, floored; *seg gets the segment. */
static float point_loglik(const sk_posedb_work_t *w, uint32_t ns, sk_vec3_t p, uint32_t *seg)
{
    float best = PDB_LOG_FLOOR;
    uint32_t bs = SK_MAX_SEGMENTS;
    uint32_t s;
    for (s = 0U; s < ns; s++) {
        sk_vec3_t v = sk_vec3_sub(p, w->sa[s]);
        sk_vec3_t ab = w->sab[s];
        float tt = ((v.x * ab.x) + (v.y * ab.y) + (v.z * ab.z)) * w->sinv[s];
        float dx;
        float dy;
        float dz;
        float d2;
        tt = (tt > 0.0f) ? ((tt < 1.0f) ? tt : 1.0f) : 0.0f;
        dx = v.x - (tt * ab.x);
        dy = v.y - (tt * ab.y);
        dz = v.z - (tt * ab.z);
        d2 = (dx * dx) + (dy * dy) + (dz * dz);
        if (d2 < w->sreach2[s]) {
            float u = (sqrtf(d2) - w->srad[s]) * w->sisig[s];
            float l = -0.5f * u * u;
            if (l > best) {
                best = l;
                bs = s;
            }
        }
    }
    *seg = bs;
    return best;
}

/* Outcome of scoring one placement. */
#define PDB_PRUNED_BOUND 0U
#define PDB_PRUNED_OCC 1U
#define PDB_SCORED 2U

/* Log of eq. 2 of a placement (subject scale k, heading yaw, root in the
 * world) of the pose whose bones are in the work area, minus the
 * empty-segment penalty, into *score. Stops early (PDB_PRUNED_BOUND) once
 * the partial sum is below bound: every term is <= 0, so the partial sum
 * bounds the total from above. */
static uint32_t placement_score(sk_tracker_t *t, const pdb_cloud_t *c, float k, float yaw, sk_vec3_t root, float bound,
                                float *score)
{
    sk_posedb_work_t *w = &t->pdb;
    uint32_t ns = t->model_ref->n_segments;
    float cy = cosf(yaw);
    float sy = sinf(yaw);
    float ik = 1.0f / k; /* k >= PDB_H_MIN (callers) */
    /* unit-frame point = R(-yaw) (z - root) / k, z = pts + c */
    sk_vec3_t d = sk_vec3_sub(c->c, root);
    float sum = 0.0f;
    uint32_t j;
    uint32_t s;
    uint32_t occupied = 0U;
    uint32_t r = PDB_SCORED;
    for (s = 0U; s < ns; s++) {
        w->occ[s] = 0U;
    }
    for (j = 0U; j < w->n_pts; j++) {
        sk_vec3_t z = sk_vec3_add(w->pts[j], d);
        sk_vec3_t p = sk_vec3(((cy * z.x) + (sy * z.y)) * ik, ((cy * z.y) - (sy * z.x)) * ik, z.z * ik);
        uint32_t seg;
        sum += point_loglik(w, ns, p, &seg);
        if (seg < ns) {
            w->occ[seg] = 1U;
        }
        if (sum < bound) {
            r = PDB_PRUNED_BOUND;
            break;
        }
    }
    if (r == PDB_SCORED) {
        /* of the segments that can get a point: a cloud of fewer points than
         * segments (a mouse: 11 markers, unmarked fore legs) occupies at most
         * as many segments as it has points */
        uint32_t can = (w->n_pts < ns) ? w->n_pts : ns;
        for (s = 0U; s < ns; s++) {
            occupied += w->occ[s];
        }
        if ((float)occupied < (PDB_MIN_OCCUPIED * (float)can)) {
            r = PDB_PRUNED_OCC;
        }
    }
    {
        uint32_t empty = ns - occupied;
        *score = sum - (PDB_EMPTY_PENALTY * (float)empty);
    }
    return r;
}

/* Summed squared rotation angle (rad^2) of the local rotations of b against
 * a, the root's excluded (heading and tilt are the placement's). */
static float pose_dev2(const sk_model_t *m, const sk_pose_t *a, const sk_pose_t *b)
{
    float d = 0.0f;
    uint32_t s;
    for (s = 1U; s < m->n_segments; s++) {
        d += sk_vec3_norm2(sk_quat_to_rotvec(sk_quat_mul(b->q[s], sk_quat_conj(a->q[s]))));
    }
    return d;
}

/* Placements a and b alike: heading, height and root (the first test of a twin). */
static bool place_alike(const sk_tracker_t *t, const sk_posedb_hyp_t *a, const sk_posedb_hyp_t *b)
{
    return (fabsf(wrap_pi(a->yaw_rad - b->yaw_rad)) < PDB_TWIN_YAW) &&
           (fabsf(a->height_m - b->height_m) < (PDB_TWIN_SCALE * t->model_ref->height_m)) &&
           (sk_vec3_norm(sk_vec3_sub(a->root_m, b->root_m)) < (PDB_TWIN_ROOT_M * pdb_len(&t->pdb)));
}

/* Hypotheses a and b place the same body the same way: heading, height and
 * root alike and the two database poses alike (pose_dev2). A periodic motion
 * repeats its poses exactly (a jump every 2.6 s, the same stance in every
 * seed), and such twins, refined alike, would take several of the
 * SK_POSEDB_REFINE ICP places for one fit. Decodes a into t->iw.pose and b
 * into t->iw.best_pose, scratch until pdb_refine (while poses are ranked,
 * t->iw.pose holds the one being placed, so a is that one: heap_twin). */
static bool hyp_twin(sk_tracker_t *t, const sk_posedb_hyp_t *a, const sk_posedb_hyp_t *b)
{
    const sk_model_t *ref = t->model_ref;
    return place_alike(t, a, b) && ((a->pose == b->pose) ||
                                    ((sk_posedb_get(&t->pdb.db, a->pose, ref, &t->iw.pose) == SK_OK) &&
                                     (sk_posedb_get(&t->pdb.db, b->pose, ref, &t->iw.best_pose) == SK_OK) &&
                                     (pose_dev2(ref, &t->iw.pose, &t->iw.best_pose) < PDB_TWIN_DEV2)));
}

/* The heap entry that is a twin of hy (hyp_twin); n_hyp when there is none. */
static uint32_t heap_twin(sk_tracker_t *t, const sk_posedb_hyp_t *hy)
{
    const sk_posedb_work_t *w = &t->pdb;
    uint32_t j;
    uint32_t r = w->n_hyp;
    for (j = 0U; (j < w->n_hyp) && (r == w->n_hyp); j++) {
        if (hyp_twin(t, hy, &w->hyp[j])) {
            r = j;
        }
    }
    return r;
}

/* Score one placement and keep it when it is among the best. */
static void offer_placement(sk_tracker_t *t, const pdb_cloud_t *c, uint32_t pose_i, float k, float yaw, sk_vec3_t root)
{
    sk_posedb_work_t *w = &t->pdb;
    float bound = (w->n_hyp >= SK_MAX_HYPOTHESES) ? w->hyp[0].score : -1.0e30f;
    float score = 0.0f;
    uint32_t r = placement_score(t, c, k, yaw, root, bound, &score);
    w->stats.placements++;
    if (r == PDB_PRUNED_BOUND) {
        w->stats.pruned_bound++;
    } else if (r == PDB_PRUNED_OCC) {
        w->stats.pruned_occupied++;
    } else {
        w->stats.scored++;
        if (!(score < bound)) {
            sk_posedb_hyp_t hy;
            uint32_t tw;
            hy.pose = pose_i;
            hy.yaw_rad = yaw;
            hy.height_m = k * t->model_ref->height_m;
            hy.score = score;
            hy.root_m = root;
            tw = heap_twin(t, &hy);
            if (tw >= w->n_hyp) {
                heap_offer(w, &hy);
            } else {
                /* one place per body: the better twin keeps it (better is
                 * less worse, so it sinks from the heap's root side) */
                w->stats.twins++;
                if (hyp_worse(&w->hyp[tw], &hy)) {
                    w->hyp[tw] = hy;
                    heap_down(w->hyp, w->n_hyp, tw);
                }
            }
        }
    }
}

/* Decode pose i, forward kinematics at unit scale, bones into the work area. */
static bool pose_prepare(sk_tracker_t *t, uint32_t i, pdb_shape_t *sh)
{
    const sk_model_t *ref = t->model_ref;
    sk_pose_t *pose = &t->iw.pose;
    bool ok = (sk_posedb_get(&t->pdb.db, i, ref, pose) == SK_OK) && (sk_fk(ref, pose, &t->frames) == SK_OK);
    if (ok) {
        pose_shape(t, pose->root_m, sh);
    }
    return ok;
}

/* The canonical root of a placement: body centroid over the cloud's, lowest
 * bone point on the floor. */
static sk_vec3_t canonical_root(const pdb_cloud_t *c, const pdb_shape_t *sh, float k, float yaw)
{
    float cy = cosf(yaw);
    float sy = sinf(yaw);
    sk_vec3_t root;
    root.x = c->c.x - (k * ((cy * sh->g.x) - (sy * sh->g.y)));
    root.y = c->c.y - (k * ((sy * sh->g.x) + (cy * sh->g.y)));
    root.z = c->floor_z - (k * sh->zmin);
    return root;
}

/* Every placement of database pose i. */
static void place_pose(sk_tracker_t *t, const pdb_cloud_t *c, uint32_t i)
{
    const sk_model_t *ref = t->model_ref;
    sk_posedb_work_t *w = &t->pdb;
    pdb_shape_t sh;
    if (pose_prepare(t, i, &sh)) {
        float k;
        float ext = sh.zmax - sh.zmin;
        if (t->params.height_m > 0.0f) {
            k = t->params.height_m / ref->height_m;
        } else if (ext > (0.01f * ref->height_m)) {
            k = (c->top_z - c->floor_z) / (PDB_EXT_RATIO * ext);
        } else {
            k = 0.0f;
        }
        if (!(k >= PDB_H_MIN) || !(k <= PDB_H_MAX)) {
            w->stats.pruned_height++;
        } else {
            static const float off[PDB_MAX_HEADINGS] = {0.0f, 3.14159265f, 1.57079633f, -1.57079633f};
            float base = wrap_pi(c->axis - sh.axis);
            uint32_t nh = 2U;
            uint32_t h;
            if ((c->ratio < PDB_ANISO) || (sh.ratio < PDB_ANISO)) {
                nh = PDB_MAX_HEADINGS;
            }
            bones_scale(w, ref->n_segments, k, pdb_len(w));
            for (h = 0U; (h < nh) && (h < PDB_MAX_HEADINGS); h++) {
                float yaw = wrap_pi(base + off[h]);
                offer_placement(t, c, i, k, yaw, canonical_root(c, &sh, k, yaw));
            }
        }
    }
}

/* Local refinement of one hypothesis by pattern search on the log-likelihood
 * over heading, scale and a root offset from the canonical placement (so
 * heading turns and scale changes act about the body, not the root): each
 * parameter is stepped both ways, a better score is taken, and the steps
 * halve when none is. */
static void hyp_local(sk_tracker_t *t, const pdb_cloud_t *c, sk_posedb_hyp_t *hy)
{
    static const float step0[5] = {0.20f, 0.04f, 0.06f, 0.06f, 0.04f}; /* rad, relative, m, m, m */
    const sk_model_t *ref = t->model_ref;
    sk_posedb_work_t *w = &t->pdb;
    float len = pdb_len(w);
    pdb_shape_t sh;
    if (pose_prepare(t, hy->pose, &sh)) {
        float x[5];
        float step[5];
        float best;
        float k0 = hy->height_m / ref->height_m;
        sk_vec3_t r0 = canonical_root(c, &sh, k0, hy->yaw_rad);
        uint32_t lvl;
        uint32_t it;
        uint32_t q;
        x[0] = hy->yaw_rad;
        x[1] = k0;
        x[2] = hy->root_m.x - r0.x;
        x[3] = hy->root_m.y - r0.y;
        x[4] = hy->root_m.z - r0.z;
        best = hy->score;
        for (q = 0U; q < 5U; q++) {
            step[q] = (q >= 2U) ? (step0[q] * len) : step0[q];
        }
        for (lvl = 0U; lvl < PDB_LOCAL_LEVELS; lvl++) {
            for (it = 0U; it < PDB_LOCAL_ITERS; it++) {
                bool improved = false;
                for (q = 0U; q < 10U; q++) {
                    float y[5];
                    uint32_t m;
                    for (m = 0U; m < 5U; m++) {
                        y[m] = x[m];
                    }
                    m = q / 2U;
                    if (m == 1U) {
                        y[1] = x[1] * (((q % 2U) == 0U) ? (1.0f + step[1]) : (1.0f / (1.0f + step[1])));
                    } else {
                        y[m] = x[m] + (((q % 2U) == 0U) ? step[m] : -step[m]);
                    }
                    if ((y[1] >= PDB_H_MIN) && (y[1] <= PDB_H_MAX) && !((m == 1U) && (t->params.height_m > 0.0f))) {
                        sk_vec3_t root = canonical_root(c, &sh, y[1], y[0]);
                        float sc = 0.0f;
                        /* the height the cloud's extent gives is a prior: a bigger
                         * model must not swallow points its pose does not explain */
                        float u = (y[1] - k0) / (PDB_SCALE_SIGMA * k0);
                        float pen = 0.5f * u * u;
                        root = sk_vec3_add(root, sk_vec3(y[2], y[3], y[4]));
                        bones_scale(w, ref->n_segments, y[1], pdb_len(w));
                        if ((placement_score(t, c, y[1], y[0], root, best + pen, &sc) != PDB_PRUNED_BOUND) &&
                            ((sc - pen) > best)) {
                            best = sc - pen;
                            for (m = 0U; m < 5U; m++) {
                                x[m] = y[m];
                            }
                            improved = true;
                        }
                    }
                }
                if (!improved) {
                    break;
                }
            }
            for (q = 0U; q < 5U; q++) {
                step[q] *= 0.5f;
            }
        }
        hy->yaw_rad = wrap_pi(x[0]);
        hy->height_m = x[1] * ref->height_m;
        hy->root_m = sk_vec3_add(canonical_root(c, &sh, x[1], x[0]), sk_vec3(x[2], x[3], x[4]));
        hy->score = best;
    }
}

/* Insertion sort of the first n hypotheses, best first (n <= SK_MAX_HYPOTHESES). */
static void hyp_sort(sk_posedb_hyp_t *h, uint32_t n)
{
    uint32_t j;
    uint32_t k;
    for (j = 1U; j < n; j++) {
        sk_posedb_hyp_t v = h[j];
        for (k = j; (k > 0U) && hyp_worse(&h[k - 1U], &v); k--) {
            h[k] = h[k - 1U];
        }
        h[k] = v;
    }
}

/* ICP fit of t->model at *pose to the valid points (as the standing start); returns the fit score. */
static float pdb_icp(sk_tracker_t *t, sk_pose_t *pose, uint32_t iters, float *rms_out)
{
    sk_init_icp_t c;
    float len = pdb_len(&t->pdb);
    c.iters = (iters < PDB_ICP_MAX_ITERS) ? iters : PDB_ICP_MAX_ITERS;
    c.min_points = PDB_MIN_POINTS;
    c.lik_use = PDB_LIK_USE;
    c.huber_m = PDB_HUBER_M * len;
    c.rest_end_w = 0.0f;
    c.prior_w = 0.0f;
    /* held weakly to the database pose (t->pdb.prior, set by the caller):
     * directions the markers do not see (a trunk sliding along its axis
     * while the knees bend) stay as the database pose has them */
    sk_init_icp(t, pose, &c, &t->pdb.prior);
    /* a fit that had to leave its database pose far behind (a body turned
     * round whose free feet and knees flipped back) is less plausible */
    return sk_init_fit_score_at(t, pose, len, rms_out) +
           ((PDB_PRIOR_W * len * len) * pose_dev2(&t->model, &t->pdb.prior, pose));
}

/* Limb chains: a segment whose parent is a trunk segment and which is not
 * one itself starts a chain (neck, arms, legs, tail), its descendants
 * belong to it. Returns the number of chains. */
static uint32_t find_chains(sk_tracker_t *t)
{
    const sk_model_t *m = &t->model;
    sk_posedb_work_t *w = &t->pdb;
    uint32_t n = 0U;
    uint32_t s;
    for (s = 0U; s < m->n_segments; s++) {
        int32_t p = m->seg[s].parent;
        w->chain[s] = -1;
        if ((p >= 0) && ((uint32_t)p < s) && (m->seg[s].role != (uint8_t)SK_ROLE_TRUNK)) {
            if (w->chain[p] >= 0) {
                w->chain[s] = w->chain[p];
            } else if ((m->seg[p].role == (uint8_t)SK_ROLE_TRUNK) && (n < 127U)) {
                w->chain[s] = (int8_t)n;
                n++;
            } else {
                /* a non-trunk segment under a non-chain one: left alone */
            }
        }
    }
    return n;
}

/* World bones of t->frames (scaled model) into the work area (k = 1). */
static void bones_world(sk_tracker_t *t)
{
    const sk_model_t *m = &t->model;
    sk_posedb_work_t *w = &t->pdb;
    uint32_t s;
    for (s = 0U; s < m->n_segments; s++) {
        sk_vec3_t a;
        sk_vec3_t b;
        float l2;
        sk_frames_bone(m, &t->frames, s, &a, &b);
        w->sa[s] = a;
        w->sab[s] = sk_vec3_sub(b, a);
        l2 = sk_vec3_norm2(w->sab[s]);
        w->sinv[s] = inv_len2(l2);
        w->srad[s] = m->seg[s].radius_m;
    }
    bones_scale(w, m->n_segments, 1.0f, pdb_len(&t->pdb));
}

/* Log-likelihood of point p on bone s of the work area. */
static float bone_loglik(const sk_posedb_work_t *w, uint32_t s, sk_vec3_t p)
{
    float l = PDB_LOG_FLOOR;
    sk_vec3_t v = sk_vec3_sub(p, w->sa[s]);
    sk_vec3_t ab = w->sab[s];
    float tt = sk_vec3_dot(v, ab) * w->sinv[s];
    sk_vec3_t e;
    float d2;
    tt = (tt > 0.0f) ? ((tt < 1.0f) ? tt : 1.0f) : 0.0f;
    e = sk_vec3_sub(v, sk_vec3_scale(ab, tt));
    d2 = sk_vec3_norm2(e);
    if (d2 < w->sreach2[s]) {
        float u = (sqrtf(d2) - w->srad[s]) * w->sisig[s];
        l = -0.5f * u * u;
        l = (l > PDB_LOG_FLOOR) ? l : PDB_LOG_FLOOR;
    }
    return l;
}

/* Score of chain ch with the bones now in the work area: the near points
 * on their best segment (the fixed part or the chain), minus the penalty
 * of chain segments no point rides. Stops below bound. */
static float chain_score(sk_posedb_work_t *w, const sk_model_t *m, int32_t ch, uint32_t n_near, float bound)
{
    float sum = 0.0f;
    uint32_t k;
    uint32_t s;
    uint32_t empty = 0U;
    for (s = 0U; s < m->n_segments; s++) {
        w->occ[s] = 0U;
    }
    for (k = 0U; (k < n_near) && !(sum < bound); k++) {
        uint32_t j = w->near[k];
        float best = w->fixed[j];
        uint32_t bs = SK_MAX_SEGMENTS;
        for (s = 0U; s < m->n_segments; s++) {
            if (w->chain[s] == ch) {
                float l = bone_loglik(w, s, w->loc[j]);
                if (l > best) {
                    best = l;
                    bs = s;
                }
            }
        }
        if (bs < SK_MAX_SEGMENTS) {
            w->occ[bs] = 1U;
        }
        sum += best;
    }
    for (s = 0U; s < m->n_segments; s++) {
        if ((w->chain[s] == ch) && (w->occ[s] == 0U)) {
            empty++;
        }
    }
    return sum - (PDB_EMPTY_PENALTY * (float)empty);
}

/* Bones of chain ch for the local rotations of record i (other segments as posed). */
static bool chain_from_record(sk_tracker_t *t, int32_t ch, uint32_t i)
{
    const sk_model_t *m = &t->model;
    sk_posedb_work_t *w = &t->pdb;
    sk_quat_t wq[SK_MAX_SEGMENTS];
    uint32_t s;
    bool ok = true;
    for (s = 0U; (s < m->n_segments) && ok; s++) {
        if (w->chain[s] == ch) {
            uint32_t par = (uint32_t)m->seg[s].parent; /* chain segments have a parent */
            sk_quat_t q;
            sk_quat_t pq = (w->chain[par] == ch) ? wq[par] : t->frames.rot[par];
            sk_vec3_t ppos = (w->chain[par] == ch) ? w->sa[par] : t->frames.pos_m[par];
            sk_vec3_t a;
            float l2;
            ok = (db_quat(&w->db, i, s, &q) == SK_OK);
            a = sk_vec3_add(ppos, sk_quat_rotate(pq, m->seg[s].offset_m));
            wq[s] = sk_quat_mul(pq, q);
            w->sa[s] = a;
            w->sab[s] = sk_quat_rotate(wq[s], m->seg[s].end_m);
            l2 = sk_vec3_norm2(w->sab[s]);
            w->sinv[s] = inv_len2(l2);
        } else {
            wq[s] = t->frames.rot[s];
        }
    }
    return ok;
}

/* Limb recombination [skeltrack]: for every limb chain of *pose (t->model,
 * scaled), the chain's local rotations of every database pose (strided to
 * at most PDB_RECOMB_MAX) are tried in place, scored on the points within
 * the chain's reach, and the best replaces the chain's when it is better.
 * Whole-body poses are a vocabulary of limb configurations: an arm held as
 * in one pose and the legs as in another are found although no database
 * pose has both. The chains replaced are replaced in *prior too (the
 * database pose the fit is held to). Returns the chains replaced. */
static uint32_t limb_recombine(sk_tracker_t *t, sk_pose_t *pose, sk_pose_t *prior)
{
    const sk_model_t *m = &t->model;
    sk_posedb_work_t *w = &t->pdb;
    uint32_t n_ch = find_chains(t);
    uint32_t n_pts = 0U;
    uint32_t swapped = 0U;
    uint32_t stride = 1U + ((w->db.n_poses - 1U) / PDB_RECOMB_MAX);
    uint32_t ch;
    uint32_t j;
    for (j = 0U; (j < t->n_valid) && (n_pts < SK_MAX_OBS); j++) {
        if (t->obs_state[j] == SK_OBS_VALID) {
            w->loc[n_pts] = t->obs[j];
            n_pts++;
        }
    }
    for (ch = 0U; ch < n_ch; ch++) {
        uint32_t n_near = 0U;
        uint32_t s;
        uint32_t i;
        uint32_t best_i = w->db.n_poses;
        float reach = 0.0f;
        float cur;
        float best;
        sk_vec3_t base = sk_vec3(0.0f, 0.0f, 0.0f);
        bool have_base = false;
        (void)sk_fk(m, pose, &t->frames);
        bones_world(t);
        for (s = 0U; s < m->n_segments; s++) {
            if (w->chain[s] == (int32_t)ch) {
                reach += sk_vec3_norm(m->seg[s].end_m) + sk_vec3_norm(m->seg[s].offset_m);
                if (!have_base) {
                    base = t->frames.pos_m[s];
                    have_base = true;
                }
            }
        }
        reach += 0.25f * m->height_m / 1.75f; /* radius and likelihood tail, scaled */
        for (j = 0U; j < n_pts; j++) {
            float f = PDB_LOG_FLOOR;
            for (s = 0U; s < m->n_segments; s++) {
                if (w->chain[s] != (int32_t)ch) {
                    float l = bone_loglik(w, s, w->loc[j]);
                    f = (l > f) ? l : f;
                }
            }
            w->fixed[j] = f;
            if (sk_vec3_dist2(w->loc[j], base) < (reach * reach)) {
                w->near[n_near] = (uint16_t)j;
                n_near++;
            }
        }
        cur = chain_score(w, m, (int32_t)ch, n_near, -1.0e30f);
        best = cur + PDB_RECOMB_GAIN;
        for (i = 0U; i < w->db.n_poses; i += stride) {
            if (chain_from_record(t, (int32_t)ch, i)) {
                float sc = chain_score(w, m, (int32_t)ch, n_near, best);
                if (sc > best) {
                    best = sc;
                    best_i = i;
                }
            }
        }
        if (best_i < w->db.n_poses) {
            for (s = 0U; s < m->n_segments; s++) {
                if (w->chain[s] == (int32_t)ch) {
                    (void)db_quat(&w->db, best_i, s, &pose->q[s]);
                    prior->q[s] = pose->q[s];
                }
            }
            swapped++;
        }
    }
    w->stats.limbs_swapped += swapped;
    return swapped;
}

/* Scale search of the winner: the model at a few heights around its own
 * (the pose scaled about the floor), each fitted by ICP; the lowest fit
 * score wins. The likelihood ranking ties scale to the cloud's extent;
 * the fit decides it. Returns the best score; t->iw.best_* updated. */
static float scale_search(sk_tracker_t *t, float floor_z, float best_score, float *best_rms)
{
    static const float fac[PDB_SCALE_STEPS] = {0.94f, 0.97f, 1.03f, 1.06f, 0.985f, 1.015f};
    float score_out = best_score;
    float h0 = t->iw.best_model.height_m;
    sk_pose_t p0 = t->iw.best_pose;
    uint32_t k;
    for (k = 0U; k < PDB_SCALE_STEPS; k++) {
        float f = fac[k];
        if (k == 4U) {
            /* the fine pair around the coarse winner */
            h0 = t->iw.best_model.height_m;
            p0 = t->iw.best_pose;
        }
        if (pdb_model(t, h0 * f, &t->model) == SK_OK) {
            float rms = 1.0f;
            float score;
            t->iw.pose = p0;
            t->iw.pose.root_m.z = floor_z + (f * (p0.root_m.z - floor_z));
            score = pdb_icp(t, &t->iw.pose, PDB_ICP_ITERS, &rms);
            if (score < score_out) {
                score_out = score;
                *best_rms = rms;
                t->iw.best_pose = t->iw.pose;
                t->iw.best_model = t->model;
            }
        }
    }
    return score_out;
}

/* Hypothesis k as a pose of t->model (scaled to it). */
static sk_status_t hyp_pose(sk_tracker_t *t, const sk_posedb_hyp_t *hy, sk_pose_t *pose)
{
    sk_status_t st = pdb_model(t, hy->height_m, &t->model);
    if (st == SK_OK) {
        st = sk_posedb_get(&t->pdb.db, hy->pose, &t->model, pose);
    }
    if (st == SK_OK) {
        sk_quat_t yq = sk_quat_from_axis_angle(sk_vec3(0.0f, 0.0f, 1.0f), hy->yaw_rad);
        (void)sk_quat_normalize(sk_quat_mul(yq, pose->q[0]), &pose->q[0]);
        pose->root_m = hy->root_m;
    }
    return st;
}

/* Heading diversity of the ICP candidates: a body turned round (head for
 * tail, front for back) can rank just below the right one and fit after
 * ICP better or worse than the ranking says, so up to PDB_OPPOSITE of the
 * SK_POSEDB_REFINE places go to the best locally refined hypotheses
 * heading more than 90 deg away from the best one. */
static bool opposite(const sk_posedb_hyp_t *a, float y0)
{
    return fabsf(wrap_pi(a->yaw_rad - y0)) > 1.5707963f;
}

static void diversify(sk_posedb_hyp_t *h, uint32_t n_hyp)
{
    uint32_t n_ref = n_hyp;
    uint32_t n_loc = n_hyp;
    uint32_t have = 0U;
    uint32_t slot;
    uint32_t k;
    float y0 = 0.0f;
    if (n_ref > SK_POSEDB_REFINE) {
        n_ref = SK_POSEDB_REFINE;
    }
    if (n_loc > PDB_LOCAL) {
        n_loc = PDB_LOCAL;
    }
    if (n_hyp > 0U) {
        y0 = h[0].yaw_rad;
    }
    slot = n_ref;
    for (k = 0U; k < n_ref; k++) {
        if (opposite(&h[k], y0)) {
            have++;
        }
    }
    for (k = n_ref; k < n_loc; k++) {
        if ((have < PDB_OPPOSITE) && opposite(&h[k], y0)) {
            /* into the last place not already holding an opposite one */
            bool placed = false;
            for (; (slot > 1U) && !placed; slot--) {
                if (!opposite(&h[slot - 1U], y0)) {
                    sk_posedb_hyp_t tmp = h[slot - 1U];
                    h[slot - 1U] = h[k];
                    h[k] = tmp;
                    have++;
                    placed = true;
                }
            }
        }
    }
}

/* Twins among the first n hypotheses, sorted best first, leave the heap:
 * the first of each stays, the rest of the heap closes up. The heap keeps
 * one of each twin placement (offer_placement); this is for the locally
 * refined ones, which can converge onto one another. */
static void drop_twins(sk_tracker_t *t, uint32_t n)
{
    sk_posedb_work_t *w = &t->pdb;
    uint32_t kept = 0U;
    uint32_t k;
    uint32_t j;
    for (k = 0U; k < n; k++) {
        bool twin = false;
        for (j = 0U; (j < kept) && !twin; j++) {
            twin = hyp_twin(t, &w->hyp[j], &w->hyp[k]);
        }
        if (!twin) {
            w->hyp[kept] = w->hyp[k];
            kept++;
        }
    }
    w->stats.twins += n - kept;
    for (k = n; k < w->n_hyp; k++) {
        w->hyp[kept + (k - n)] = w->hyp[k];
    }
    w->n_hyp -= n - kept;
}

/* An empty hypothesis heap. */
static void search_reset(sk_posedb_work_t *w)
{
    w->n_hyp = 0U;
    w->n_cand = 0U;
}

/* Stages 1-3: every placement ranked (seeding pass first), the local
 * refinement of the best. */
static sk_status_t pdb_search(sk_tracker_t *t, pdb_cloud_t *c)
{
    sk_posedb_work_t *w = &t->pdb;
    sk_status_t st = SK_OK;
    uint32_t k;
    search_reset(w);
    if ((w->db.data == NULL) || (w->db.n_segments != t->model_ref->n_segments)) {
        st = SK_E_CANNOT_INIT;
    }
    if (st == SK_OK) {
        uint32_t n_pts = cloud_prepare(t, c);
        if ((n_pts < PDB_MIN_POINTS) || !((c->top_z - c->floor_z) > (PDB_MIN_EXTENT_M * pdb_len(&t->pdb)))) {
            st = SK_E_CANNOT_INIT;
        }
    }
    if (st == SK_OK) {
        uint32_t i;
        w->stats.points = w->n_pts;
        if (w->n_recs > 0U) {
            /* a later build: the first search's records only (pdb_builds) */
            for (i = 0U; (i < w->n_recs) && (i < SK_MAX_HYPOTHESES); i++) {
                place_pose(t, c, w->recs[i]);
            }
        } else {
            for (i = 0U; i < w->db.n_poses; i += PDB_SEED_STRIDE) {
                place_pose(t, c, i);
            }
            for (i = 0U; i < w->db.n_poses; i++) {
                if ((i % PDB_SEED_STRIDE) != 0U) {
                    place_pose(t, c, i);
                }
            }
        }
        heap_sort_best_first(w);
        if (w->n_hyp == 0U) {
            st = SK_E_CANNOT_INIT;
        }
    }
    for (k = 0U; (st == SK_OK) && (k < w->n_hyp) && (k < PDB_LOCAL); k++) {
        hyp_local(t, c, &w->hyp[k]);
    }
    if (st == SK_OK) {
        uint32_t n_loc = (w->n_hyp < PDB_LOCAL) ? w->n_hyp : PDB_LOCAL;
        hyp_sort(w->hyp, n_loc);
        drop_twins(t, n_loc);
        diversify(t->pdb.hyp, t->pdb.n_hyp);
    }
    return st;
}

/* Anatomical implausibility of *pose (t->model's segments) [skeltrack]: per
 * limb chain (find_chains) the squared rotation angle (rad^2) of its local
 * rotations from the nearest configuration of that chain in the database,
 * summed over the chains. The database poses bend knees, elbows and feet
 * the way people do; a body fitted turned round must bend them the other
 * way, as no database pose does. Reads every record once per chain. */
static float chain_dev2(sk_tracker_t *t, const sk_pose_t *pose)
{
    const sk_model_t *m = &t->model;
    sk_posedb_work_t *w = &t->pdb;
    uint32_t n_ch = find_chains(t);
    uint32_t ch;
    float tot = 0.0f;
    for (ch = 0U; ch < n_ch; ch++) {
        float best = 1.0e30f;
        uint32_t i;
        for (i = 0U; i < w->db.n_poses; i++) {
            float d = 0.0f;
            uint32_t s;
            for (s = 0U; s < m->n_segments; s++) {
                /* once past the best so far this record cannot win */
                if ((w->chain[s] == (int32_t)ch) && (d < best)) {
                    sk_quat_t q;
                    if (db_quat(&w->db, i, s, &q) != SK_OK) {
                        q = sk_quat_identity();
                    }
                    d += sk_vec3_norm2(sk_quat_to_rotvec(sk_quat_mul(pose->q[s], sk_quat_conj(q))));
                }
            }
            best = (d < best) ? d : best;
        }
        tot += best;
    }
    return tot;
}

/* Finish of one candidate: its limbs from other database poses when it
 * fits poorly (limb recombination), a longer ICP and the scale search.
 * In and out: t->iw.best_pose, t->iw.best_model and t->pdb.best_prior (the
 * candidate's fit, its model, the database pose it is held to), its score
 * (returned) and *rms. */
static float pdb_finish(sk_tracker_t *t, const pdb_cloud_t *c, float score_in, float *rms)
{
    sk_posedb_work_t *w = &t->pdb;
    float best_score = score_in;
    float best_rms = *rms;
    if (best_rms > (PDB_RECOMB_RMS * pdb_len(w))) {
        t->model = t->iw.best_model;
        t->iw.pose = t->iw.best_pose;
        w->prior = w->best_prior;
        if (limb_recombine(t, &t->iw.pose, &w->prior) > 0U) {
            float r = 1.0f;
            float score = pdb_icp(t, &t->iw.pose, PDB_ICP_ITERS, &r);
            if (score < best_score) {
                best_score = score;
                best_rms = r;
                t->iw.best_pose = t->iw.pose;
                w->best_prior = w->prior;
            }
        }
    }
    {
        float r = 1.0f;
        float score;
        t->model = t->iw.best_model;
        t->iw.pose = t->iw.best_pose;
        w->prior = w->best_prior;
        score = pdb_icp(t, &t->iw.pose, PDB_POLISH_ITERS, &r);
        if (score < best_score) {
            best_score = score;
            best_rms = r;
            t->iw.best_pose = t->iw.pose;
        }
        if (t->params.height_m <= 0.0f) {
            best_score = scale_search(t, c->floor_z, best_score, &best_rms);
        }
    }
    *rms = best_rms;
    return best_score;
}

/* Candidate n (an ICP fit of hypothesis k) into t->iw.best_* and
 * t->pdb.best_prior, as pdb_finish takes it. */
static bool cand_load(sk_tracker_t *t, uint32_t n, uint32_t k)
{
    sk_posedb_work_t *w = &t->pdb;
    bool ok = (hyp_pose(t, &w->hyp[k], &w->best_prior) == SK_OK);
    if (ok) {
        t->iw.best_model = t->model;
        t->iw.best_pose = w->cand_pose[n];
    }
    return ok;
}

/* Candidates n and m exchange their places. */
static void cand_swap(sk_posedb_work_t *w, uint32_t n, uint32_t m)
{
    sk_pose_t p = w->cand_pose[n];
    float h = w->cand_height[n];
    float f = w->cand_fit[n];
    float r = w->cand_rms[n];
    uint32_t rec = w->cand_rec[n];
    w->cand_pose[n] = w->cand_pose[m];
    w->cand_height[n] = w->cand_height[m];
    w->cand_fit[n] = w->cand_fit[m];
    w->cand_rms[n] = w->cand_rms[m];
    w->cand_rec[n] = w->cand_rec[m];
    w->cand_pose[m] = p;
    w->cand_height[m] = h;
    w->cand_fit[m] = f;
    w->cand_rms[m] = r;
    w->cand_rec[m] = rec;
}

bool sk_posedb_turn_wins(float fit_win, float dev_win, float fit_turn, float dev_turn)
{
    bool lower = (fit_turn < fit_win);
    /* its limbs clearly less implausible (one limb 30 deg nearer a database pose) */
    bool clearly = (dev_turn + PDB_TURN_DEV) < dev_win;
    /* ... or both cues agree, the score by a clear margin */
    bool agree = (fit_turn < (PDB_TURN_FIT * fit_win)) && (dev_turn < dev_win);
    return lower && (clearly || agree);
}

/* Stage 5: ICP fits of the best SK_POSEDB_REFINE (the candidates). The one
 * with the lowest fit score and the best one heading more than 90 deg away
 * from it (front/back: the skin model is front/back symmetric) are both
 * finished (pdb_finish), since a 6-round ICP does not tell them apart where
 * no database pose is near. The one turned round wins only when its finished
 * score is lower and its limbs are less implausible (sk_posedb_turn_wins):
 * on fit alone the heading is a near tie either way (a ready stance: the
 * right heading by 20 %; two walking trials: the wrong one by 3-10 %), while
 * a body fitted turned round bends its knees, elbows and feet as no database
 * pose does. Candidate 0 is the winner; t->iw.best_* hold it. */
static sk_status_t pdb_refine(sk_tracker_t *t, const pdb_cloud_t *c)
{
    sk_posedb_work_t *w = &t->pdb;
    float best_score = 1.0e30f;
    float best_rms = 1.0f;
    uint32_t best_k = 0U;
    uint32_t opp_k = SK_POSEDB_REFINE;
    uint8_t cand_hyp[SK_POSEDB_REFINE];
    uint32_t k;
    for (k = 0U; k < SK_POSEDB_REFINE; k++) {
        cand_hyp[k] = 0U;
    }
    sk_status_t st = SK_OK;
    w->n_cand = 0U;
    for (k = 0U; (k < w->n_hyp) && (k < SK_POSEDB_REFINE); k++) {
        if (hyp_pose(t, &w->hyp[k], &t->iw.pose) == SK_OK) {
            float rms = 1.0f;
            float score;
            uint32_t n = w->n_cand;
            w->prior = t->iw.pose;
            score = pdb_icp(t, &t->iw.pose, PDB_ICP_ITERS, &rms);
            w->stats.refined++;
            w->cand_pose[n] = t->iw.pose;
            w->cand_height[n] = t->model.height_m;
            w->cand_fit[n] = score;
            w->cand_rms[n] = rms;
            w->cand_rec[n] = w->hyp[k].pose;
            cand_hyp[n] = (uint8_t)k;
            if (score < best_score) {
                best_score = score;
                best_rms = rms;
                best_k = n;
            }
            w->n_cand++;
        }
    }
    if (w->n_cand == 0U) {
        st = SK_E_CANNOT_INIT;
    } else {
        float y0 = sk_posedb_heading(w->cand_pose[best_k].q[0]);
        float opp_score = 1.0e30f;
        for (k = 0U; k < w->n_cand; k++) {
            if ((fabsf(wrap_pi(sk_posedb_heading(w->cand_pose[k].q[0]) - y0)) > 1.5707963f) &&
                (w->cand_fit[k] < opp_score)) {
                opp_score = w->cand_fit[k];
                opp_k = k;
            }
        }
    }
    /* the best one heading the other way, finished into its place */
    if ((st == SK_OK) && (opp_k < w->n_cand) && cand_load(t, opp_k, cand_hyp[opp_k])) {
        float rms = w->cand_rms[opp_k];
        float score = pdb_finish(t, c, w->cand_fit[opp_k], &rms);
        w->cand_pose[opp_k] = t->iw.best_pose;
        w->cand_height[opp_k] = t->iw.best_model.height_m;
        w->cand_fit[opp_k] = score;
        w->cand_rms[opp_k] = rms;
    }
    if ((st == SK_OK) && cand_load(t, best_k, cand_hyp[best_k])) {
        uint32_t win = best_k;
        best_score = pdb_finish(t, c, best_score, &best_rms);
        w->cand_pose[best_k] = t->iw.best_pose;
        w->cand_height[best_k] = t->iw.best_model.height_m;
        w->cand_fit[best_k] = best_score;
        w->cand_rms[best_k] = best_rms;
        /* the score test of sk_posedb_turn_wins first: chain_dev2 scans the database */
        if ((opp_k < w->n_cand) && (w->cand_fit[opp_k] < best_score)) {
            float dev_best = chain_dev2(t, &w->cand_pose[best_k]);
            float dev_opp = chain_dev2(t, &w->cand_pose[opp_k]);
            if (sk_posedb_turn_wins(best_score, dev_best, w->cand_fit[opp_k], dev_opp)) {
                win = opp_k;
            }
        }
        if (win == opp_k) {
            best_rms = w->cand_rms[opp_k];
            t->iw.best_pose = w->cand_pose[opp_k];
            (void)pdb_model(t, w->cand_height[opp_k], &t->iw.best_model);
        }
        w->stats.best_pose = w->cand_rec[win];
        w->stats.best_score = w->hyp[cand_hyp[win]].score;
        /* the winner is candidate 0 */
        cand_swap(w, 0U, win);
    } else if (st == SK_OK) {
        st = SK_E_CANNOT_INIT;
    } else {
        /* no candidate */
    }
    w->stats.best_rms_m = best_rms;
    t->iw.best_rms_m = best_rms;
    if ((st == SK_OK) && !(best_rms <= (t->params.init_max_rms_m * pdb_len(&t->pdb)))) {
        st = SK_E_CANNOT_INIT;
    }
    return st;
}

/* Where the winner's markers sit: the median over the points of their
 * distance from the bone of their most likely segment over that segment's
 * radius (points beyond PDB_GIRTH_REACH radii are not skin); 1 when too few
 * points are skin. */
static float girth_ratio(sk_tracker_t *t)
{
    sk_posedb_work_t *w = &t->pdb;
    float g = 1.0f;
    uint32_t n = 0U;
    uint32_t j;
    (void)sk_fk(&t->iw.best_model, &t->iw.best_pose, &t->frames);
    for (j = 0U; (j < t->n_valid) && (n < SK_MAX_OBS); j++) {
        if (t->obs_state[j] == SK_OBS_VALID) {
            uint32_t s;
            float r;
            float d = sk_init_bone_dist(&t->iw.best_model, &t->frames, t->obs[j], &s, &r);
            if ((r > SK_EPS) && (d < (PDB_GIRTH_REACH * r))) {
                w->fixed[n] = d / r;
                n++;
            }
        }
    }
    if (n >= PDB_MIN_POINTS) {
        g = sk_median_inplace(w->fixed, n);
    }
    return g;
}

/* The distinct records of the hypotheses into w->recs, ascending. */
static void collect_recs(sk_posedb_work_t *w)
{
    uint32_t n = 0U;
    uint32_t k;
    for (k = 0U; (k < w->n_hyp) && (k < SK_MAX_HYPOTHESES); k++) {
        uint32_t r = w->hyp[k].pose;
        bool dup = false;
        uint32_t q;
        for (q = 0U; q < n; q++) {
            dup = dup || (w->recs[q] == r);
        }
        if (!dup) {
            uint32_t i = n;
            while ((i > 0U) && (w->recs[i - 1U] > r)) {
                w->recs[i] = w->recs[i - 1U];
                i--;
            }
            w->recs[i] = r;
            n++;
        }
    }
    w->n_recs = n;
}

/* Stages 1-5 at build girth (w->recs only when w->n_recs > 0). */
static sk_status_t pdb_pass(sk_tracker_t *t, pdb_cloud_t *c, float girth)
{
    sk_status_t st;
    t->pdb.girth = girth;
    t->pdb.stats.passes++;
    st = pdb_search(t, c);
    if (st == SK_OK) {
        st = pdb_refine(t, c);
    }
    return st;
}

/* The subject's build [skeltrack]. The skin likelihood peaks at a segment's
 * radius and the radii grow with the height, so a subject stockier than the
 * model (or markers further off the skin than its radii: a marker's base
 * and half its ball) is fitted as a taller body crouched to the cloud's
 * extent; synthetic subjects with markers at 1.3 radii started 7-11 % too
 * tall. So the search runs at the model's build and, when its winner leaves
 * the markers outside the skin (girth_ratio above PDB_GIRTH_OUT), again at
 * PDB_GIRTH_ALT over the records of the first search's hypotheses only (the
 * poses are not what is in doubt; the sizes and ranks are); the stockier
 * build is kept when its fit RMS is below PDB_GIRTH_GAIN times the first's,
 * else the first search's winner, kept meanwhile, is put back (with
 * every_cand, the window, which tracks all candidates of the first frame,
 * the first search is run again in full instead). Without the test on
 * where the markers sit, a poor fit of a subject of the model's build (its
 * markers on both sides of the skin) was taken over by a stockier body on
 * 4 of 191 synthetic tuning frames. */
static sk_status_t pdb_builds(sk_tracker_t *t, pdb_cloud_t *c, bool every_cand)
{
    sk_posedb_work_t *w = &t->pdb;
    sk_status_t st;
    w->stats.passes = 0U;
    w->n_recs = 0U;
    st = pdb_pass(t, c, 1.0f);
    if ((st == SK_OK) && (girth_ratio(t) > PDB_GIRTH_OUT)) {
        float rms1 = t->iw.best_rms_m;
        w->keep_pose = t->iw.best_pose;
        w->keep_height_m = t->iw.best_model.height_m;
        w->keep_rms_m = rms1;
        w->keep_score = w->stats.best_score;
        w->keep_rec = w->stats.best_pose;
        collect_recs(w);
        if (!((pdb_pass(t, c, PDB_GIRTH_ALT) == SK_OK) && (t->iw.best_rms_m < (PDB_GIRTH_GAIN * rms1)))) {
            w->n_recs = 0U;
            if (every_cand) {
                st = pdb_pass(t, c, 1.0f);
            } else {
                /* the winner's statistics back; the counts keep both searches' work */
                w->girth = 1.0f;
                w->stats.best_rms_m = w->keep_rms_m;
                w->stats.best_score = w->keep_score;
                w->stats.best_pose = w->keep_rec;
                t->iw.best_pose = w->keep_pose;
                t->iw.best_rms_m = w->keep_rms_m;
                st = pdb_model(t, w->keep_height_m, &t->iw.best_model);
            }
        }
    }
    w->n_recs = 0U;
    w->stats.girth = w->girth;
    return st;
}

/* The valid points of this frame into window slot slot. */
static void win_store(sk_tracker_t *t, uint32_t slot)
{
    sk_posedb_work_t *w = &t->pdb;
    uint32_t j;
    uint32_t n = 0U;
    for (j = 0U; (j < t->n_valid) && (j < SK_MAX_OBS); j++) {
        if (t->obs_state[j] == SK_OBS_VALID) {
            w->win_pts[slot][n] = t->obs[j];
            n++;
        }
    }
    w->win_n[slot] = (uint16_t)n;
}

/* Track candidate k through the buffered window the way the tracker would:
 * markers, segments and offsets from its pose on the first frame (chi_1,
 * zeta_1, R_1), then per frame an optimal assignment to the previous
 * positions (gated) and a solve of eq. 4 from the previous pose. Returns
 * lambda: the mean over the later frames of the squared residual per
 * marker, a marker not found counting as the gate; the pose on the last
 * frame into *pose_out. */
static float win_track(sk_tracker_t *t, uint32_t k, sk_pose_t *pose_out)
{
    sk_posedb_work_t *w = &t->pdb;
    sk_solve_params_t sp = t->params.solve;
    const float gate = PDB_WIN_GATE_M * pdb_len(&t->pdb);
    const float gate2 = gate * gate;
    float lambda = 1.0e9f;
    float sum = 0.0f;
    uint32_t n_mk = 0U;
    uint32_t nf = 0U;
    uint32_t f;
    uint32_t j;
    sp.max_iter = PDB_WIN_ITERS;
    if (pdb_model(t, w->cand_height[k], &t->model) == SK_OK) {
        *pose_out = w->cand_pose[k];
        (void)sk_fk(&t->model, pose_out, &t->frames);
        for (j = 0U; (j < w->win_n[0]) && (n_mk < SK_MAX_MARKERS); j++) {
            float lik;
            sk_vec3_t z = w->win_pts[0][j];
            uint32_t s = sk_segment_best(&t->model, &t->frames, z, &lik);
            if (lik >= t->params.lik_init_min) {
                w->mk_seg[n_mk] = (uint8_t)s;
                w->mk_off[n_mk] = sk_mat3_tmulv(t->frames.rmat[s], sk_vec3_sub(z, t->frames.pos_m[s]));
                w->mk_pos[n_mk] = z;
                n_mk++;
            }
        }
    }
    for (f = 1U; (f < w->win_count) && (f < SK_INIT_WINDOW) && (n_mk >= PDB_MIN_POINTS); f++) {
        uint32_t n_o = w->win_n[f];
        uint32_t n_tg = 0U;
        uint32_t m;
        sk_solve_info_t info;
        for (m = 0U; m < n_mk; m++) {
            for (j = 0U; j < n_o; j++) {
                float d2 = sk_vec3_dist2(w->mk_pos[m], w->win_pts[f][j]);
                t->cost[(m * n_o) + j] = (d2 < gate2) ? d2 : gate2;
            }
        }
        if (sk_assign_solve(t->cost, n_mk, n_o, t->r2c, &t->aw) == SK_OK) {
            for (m = 0U; (m < n_mk) && (n_tg < SK_MAX_TARGETS); m++) {
                int32_t o = (int32_t)t->r2c[m];
                uint32_t oj = (o >= 0) ? (uint32_t)o : 0U;
                if ((o >= 0) && (oj < n_o) && (t->cost[(m * n_o) + oj] < gate2)) {
                    t->tg[n_tg].segment = w->mk_seg[m];
                    t->tg[n_tg].local_m = w->mk_off[m];
                    t->tg[n_tg].target_m = w->win_pts[f][oj];
                    t->tg[n_tg].weight = 1.0f;
                    w->mk_pos[m] = w->win_pts[f][oj];
                    n_tg++;
                }
            }
        }
        if (n_tg >= PDB_MIN_POINTS) {
            w->prior = *pose_out;
            (void)sk_solve_pose(&t->model, &sp, t->tg, n_tg, &w->prior, pose_out, &t->sw, &info);
            uint32_t lost = n_mk - n_tg;
            sum += (info.cost_data + (gate2 * (float)lost)) / (float)n_mk;
        } else {
            sum += gate2;
        }
        nf++;
    }
    if (nf > 0U) {
        lambda = sum / (float)nf;
    }
    return lambda;
}

/* Paper IV-A: the candidates of the first frame tracked over the window;
 * the lowest optimization error lambda wins. While the window fills the
 * start declines (SK_E_CANNOT_INIT); a break in the frames (a skipped or
 * rejected frame, a gap over 0.1 s) starts a new window. */
static sk_status_t pdb_window(sk_tracker_t *t, sk_pose_t *pose, uint32_t win)
{
    sk_posedb_work_t *w = &t->pdb;
    sk_status_t st = SK_E_CANNOT_INIT;
    bool cont = (w->win_count > 0U) && (w->win_count < win) && (t->count.frames == (w->win_frame + 1U)) &&
                (t->dt_s <= 0.1f);
    if (!cont) {
        pdb_cloud_t c;
        w->win_count = 0U;
        (void)memset(&w->stats, 0, sizeof w->stats);
        if (pdb_builds(t, &c, true) == SK_OK) {
            win_store(t, 0U);
            w->win_count = 1U;
        }
    } else {
        win_store(t, w->win_count);
        w->win_count++;
    }
    w->win_frame = t->count.frames;
    if (w->win_count >= win) {
        float best = 1.0e30f;
        uint32_t best_k = 0U;
        uint32_t k;
        for (k = 0U; k < w->n_cand; k++) {
            if (w->cand_rms[k] <= (t->params.init_max_rms_m * pdb_len(&t->pdb))) {
                /* lambda measures how consistently the candidate's markers move;
                 * a subject that stands still gives every candidate ~0, so the
                 * first frame's fit score is added (both m^2) */
                float lam = win_track(t, k, &t->iw.pose);
                if ((lam + w->cand_fit[k]) < best) {
                    best = lam + w->cand_fit[k];
                    best_k = k;
                    t->iw.best_pose = t->iw.pose;
                    t->iw.best_model = t->model;
                }
            }
        }
        w->win_count = 0U;
        w->stats.window_frames = win;
        w->stats.window_lambda = best;
        w->stats.window_choice = best_k;
        if (best < 1.0e29f) {
            /* the winner, tracked to this frame, fitted again on it as the
             * single-frame winner was on the first (its offsets came from that
             * frame's fit and carry its error) */
            float rms = 1.0f;
            float score;
            w->stats.best_pose = w->cand_rec[best_k];
            t->model = t->iw.best_model;
            t->iw.pose = t->iw.best_pose;
            w->prior = t->iw.best_pose;
            score = pdb_icp(t, &t->iw.pose, PDB_POLISH_ITERS, &rms);
            t->iw.best_pose = t->iw.pose;
            if (t->params.height_m <= 0.0f) {
                pdb_cloud_t c;
                (void)cloud_prepare(t, &c);
                (void)scale_search(t, c.floor_z, score, &rms);
            }
            w->stats.best_rms_m = rms;
            t->iw.best_rms_m = rms;
            t->model = t->iw.best_model;
            *pose = t->iw.best_pose;
            st = SK_OK;
        }
    }
    return st;
}

sk_status_t sk_init_posedb(sk_tracker_t *t, sk_pose_t *pose)
{
    sk_status_t st;
    uint32_t win = t->params.init_window;
    pdb_set_len(t);
    if (win > 1U) {
        st = pdb_window(t, pose, (win < SK_INIT_WINDOW) ? win : SK_INIT_WINDOW);
    } else {
        pdb_cloud_t c;
        (void)memset(&t->pdb.stats, 0, sizeof t->pdb.stats);
        t->pdb.win_count = 0U;
        st = pdb_builds(t, &c, false);
        if (st == SK_OK) {
            t->model = t->iw.best_model;
            *pose = t->iw.best_pose;
        }
    }
    return st;
}

/* Squared distance of p to the nearest of pts[0..n), at most cap2. */
static float nearest2(const sk_vec3_t *pts, uint32_t n, sk_vec3_t p, float cap2)
{
    float d = cap2;
    uint32_t j;
    for (j = 0U; j < n; j++) {
        float e = sk_vec3_dist2(pts[j], p);
        d = (e < d) ? e : d;
    }
    return d;
}

/* The limb search's view of a frame: the limb's active markers and the
 * unlabeled points within reach of its top joint (pts: the start's point
 * scratch t->pdb.loc, idle once the tracker has started). */
typedef struct {
    sk_vec3_t *pts;
    uint8_t mk[SK_MAX_MARKERS];
    uint32_t n_pts;
    uint32_t n_mk;
    float cap2;  /* a marker's squared distance counts up to this */
} limb_view_t;

/* Record i's local rotations for the limb's segments (in_sub, from s down),
 * the rest of the body as t->frames has it: the sum of the markers' capped
 * squared distances to their nearest points in *score (stops once at or
 * above bound). False when a stored rotation does not decode. */
static bool limb_place(const sk_tracker_t *t, const limb_view_t *v, uint32_t s, const uint8_t *in_sub,
                       uint32_t i, float bound, float *score)
{
    const sk_model_t *m = &t->model;
    sk_quat_t wq[SK_MAX_SEGMENTS];
    sk_vec3_t wp[SK_MAX_SEGMENTS];
    float sum = 0.0f;
    uint32_t a;
    uint32_t k;
    bool ok = true;
    bool under = true;
    for (a = s; (a < m->n_segments) && ok; a++) {
        if (in_sub[a] != 0U) {
            /* a limb segment's parent has a lower index (validated model) */
            uint32_t par = (uint32_t)m->seg[a].parent;
            sk_quat_t pq = (in_sub[par] != 0U) ? wq[par] : t->frames.rot[par];
            sk_vec3_t pp = (in_sub[par] != 0U) ? wp[par] : t->frames.pos_m[par];
            sk_quat_t q;
            ok = (db_quat(&t->pdb.db, i, a, &q) == SK_OK);
            wp[a] = sk_vec3_add(pp, sk_quat_rotate(pq, m->seg[a].offset_m));
            ok = ok && (sk_quat_normalize(sk_quat_mul(pq, q), &wq[a]) == SK_OK);
        }
    }
    for (k = 0U; ok && under && (k < v->n_mk); k++) {
        const sk_marker_t *mm = &t->marker[v->mk[k]];
        sk_vec3_t p = sk_vec3_add(wp[mm->segment], sk_quat_rotate(wq[mm->segment], mm->off_m));
        sum += nearest2(v->pts, v->n_pts, p, v->cap2);
        under = (sum < bound);
    }
    *score = sum;
    return ok;
}

bool sk_posedb_limb_start(sk_tracker_t *t, uint32_t s, const uint8_t *in_sub, float reach, const sk_pose_t *pose,
                          sk_pose_t *out)
{
    limb_view_t v;
    const sk_model_t *m = &t->model;
    const sk_posedb_t *db = &t->pdb.db;
    uint32_t best_i = 0U;
    bool found = false;
    bool usable = (db->data != NULL) && (db->n_poses > 0U) && (db->n_segments == m->n_segments) &&
                  (s > 0U) && (s < m->n_segments) && (sk_fk(m, pose, &t->frames) == SK_OK);
    float len = t->params.length_scale;
    float best = 0.0f;
    uint32_t a;
    uint32_t k;
    v.pts = t->pdb.loc;
    v.n_pts = 0U;
    v.n_mk = 0U;
    v.cap2 = (PDB_LIMB_CAP_M * len) * (PDB_LIMB_CAP_M * len);
    for (a = 0U; usable && (a < t->n_valid) && (v.n_pts < SK_MAX_OBS); a++) {
        if ((t->obs_state[a] == SK_OBS_VALID) && (t->obs_label[a] == SK_LABEL_NONE) &&
            (sk_vec3_dist2(t->obs[a], t->frames.pos_m[s]) < (reach * reach))) {
            v.pts[v.n_pts] = t->obs[a];
            v.n_pts++;
        }
    }
    for (k = 0U; usable && (k < t->n_markers); k++) {
        if ((t->marker[k].active != 0U) && (in_sub[t->marker[k].segment] != 0U)) {
            v.mk[v.n_mk] = (uint8_t)k;
            v.n_mk++;
        }
    }
    usable = usable && (v.n_pts > 0U) && (v.n_mk > 0U);
    /* the pose as it is: the score a record must beat */
    for (k = 0U; usable && (k < v.n_mk); k++) {
        const sk_marker_t *mm = &t->marker[v.mk[k]];
        best += nearest2(v.pts, v.n_pts, sk_frames_point(&t->frames, mm->segment, mm->off_m), v.cap2);
    }
    if (usable) {
        uint32_t stride = 1U + ((db->n_poses - 1U) / PDB_LIMB_MAX);
        uint32_t i;
        for (i = 0U; i < db->n_poses; i += stride) {
            float sc = 0.0f;
            if (limb_place(t, &v, s, in_sub, i, best, &sc) && (sc < best)) {
                best = sc;
                best_i = i;
                found = true;
            }
        }
    }
    if (found) {
        *out = *pose;
    }
    for (a = s; found && (a < m->n_segments); a++) {
        if (in_sub[a] != 0U) {
            (void)db_quat(db, best_i, a, &out->q[a]);
        }
    }
    return found;
}
