/*
 * posedb_build.c - pose databases from synthetic motion, BVH captures and
 * joint CSVs, near-duplicates thinned, in the core's format (docs/posedb.md).
 *
 * Thinning: a pose is a near-duplicate of a kept one when every segment's
 * local rotation (the root's with its heading removed) is within thin_rad of
 * it and the root heights differ by less than thin_h model heights. Kept
 * poses are searched newest first, so the usual duplicate (the previous
 * frame of the same motion) is found at once; a new pose is compared with
 * every kept one, each comparison stopping at the first segment that
 * differs. The comparison uses the quantized rotations, as the core reads
 * them.
 */
#define _POSIX_C_SOURCE 200809L
#include "posedb_build.h"
#include "gait.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bvh_read.h"
#include "errfmt.h"
#include "jointcsv.h"
#include "skeltrack/sk_solve.h"
#include "synth.h"
#include "track.h"

int pdbb_init(pdbb_t *b, const sk_model_t *model, double thin_deg, char *err, size_t errlen)
{
    memset(b, 0, sizeof *b);
    if (sk_model_validate(model) != SK_OK) {
        sim_err(err, errlen, "the model does not validate");
        return -1;
    }
    if (!(thin_deg >= 0.0) || thin_deg > 90.0) {
        sim_err(err, errlen, "--thin must be in [0, 90] degrees");
        return -1;
    }
    b->model = *model;
    b->thin_rad = thin_deg * 3.14159265358979 / 180.0;
    b->thin_h = 0.25 * b->thin_rad; /* 5 deg: 2.2 % of the height, ~4 cm */
    b->rec_bytes = SK_POSEDB_RECORD_BYTES(model->n_segments);
    b->cur_src = -1;
    b->cur_t = -1.0;
    return 0;
}

int pdbb_source(pdbb_t *b, const char *name)
{
    if (b->n_names == b->cap_names) {
        int nc = b->cap_names > 0 ? b->cap_names * 2 : 64;
        char (*nn)[PDBB_NAME_LEN] = realloc(b->names, (size_t)nc * sizeof *nn);
        if (!nn) return -1;
        b->names = nn;
        b->cap_names = nc;
    }
    snprintf(b->names[b->n_names], PDBB_NAME_LEN, "%s", name);
    {
        /* the index is a CSV: no commas or line breaks in a name */
        char *c;
        for (c = b->names[b->n_names]; *c; c++) {
            if (*c == ',' || *c == '\n' || *c == '\r') *c = '_';
        }
    }
    b->cur_src = b->n_names++;
    b->cur_t = -1.0;
    return 0;
}

int pdbb_write_index(const pdbb_t *b, const char *path, char *err, size_t errlen)
{
    FILE *f = fopen(path, "w");
    long i;
    if (!f) {
        sim_err(err, errlen, "%s: cannot write (%s)", path, strerror(errno));
        return -1;
    }
    fputs("pose,source,t_s\n", f);
    for (i = 0; i < b->n; i++) {
        int s = b->src[i];
        fprintf(f, "%ld,%s,%.4f\n", i, s >= 0 && s < b->n_names ? b->names[s] : "-", (double)b->ts[i]);
    }
    return sim_close_written(f, path, err, errlen);
}

void pdbb_free(pdbb_t *b)
{
    free(b->rec);
    free(b->qf);
    free(b->hf);
    free(b->src);
    free(b->ts);
    free(b->names);
    b->rec = NULL;
    b->qf = NULL;
    b->hf = NULL;
    b->src = NULL;
    b->ts = NULL;
    b->names = NULL;
    b->n_names = b->cap_names = 0;
    b->n = b->cap = 0;
}

static int grow(pdbb_t *b)
{
    long nc = b->cap > 0 ? b->cap * 2 : 4096;
    size_t ns = b->model.n_segments;
    uint8_t *r = realloc(b->rec, (size_t)nc * b->rec_bytes);
    float *q;
    float *h;
    int *si;
    float *ti;
    if (!r) return -1;
    b->rec = r;
    q = realloc(b->qf, (size_t)nc * ns * 4 * sizeof(float));
    if (!q) return -1;
    b->qf = q;
    h = realloc(b->hf, (size_t)nc * sizeof(float));
    if (!h) return -1;
    b->hf = h;
    si = realloc(b->src, (size_t)nc * sizeof(int));
    if (!si) return -1;
    b->src = si;
    ti = realloc(b->ts, (size_t)nc * sizeof(float));
    if (!ti) return -1;
    b->ts = ti;
    b->cap = nc;
    return 0;
}

/* Decode a record as the core does (quaternions normalized). */
static void decode(const pdbb_t *b, const uint8_t *rec, float *q, float *h)
{
    uint32_t s, k;
    for (s = 0; s < b->model.n_segments; s++) {
        double v[4], n = 0.0;
        for (k = 0; k < 4; k++) {
            const uint8_t *p = rec + 8 * s + 2 * k;
            int u = p[0] | (p[1] << 8);
            if (u >= 32768) u -= 65536;
            v[k] = u / (double)SK_POSEDB_QUAT_DEN;
            n += v[k] * v[k];
        }
        n = n > 0.0 ? 1.0 / sqrt(n) : 0.0;
        for (k = 0; k < 4; k++) q[4 * s + k] = (float)(v[k] * n);
    }
    {
        const uint8_t *p = rec + 8 * b->model.n_segments;
        *h = (float)((p[0] | (p[1] << 8)) / (double)SK_POSEDB_HEIGHT_DEN);
    }
}

static int near_dup(const pdbb_t *b, const float *q, float h)
{
    long i;
    uint32_t s, ns = b->model.n_segments;
    float c = (float)cos(0.5 * b->thin_rad);
    float th = (float)b->thin_h;
    for (i = b->n - 1; i >= 0; i--) {
        const float *o = b->qf + (size_t)i * ns * 4;
        if (fabsf(b->hf[i] - h) > th) continue;
        for (s = 0; s < ns; s++) {
            float d = q[4 * s] * o[4 * s] + q[4 * s + 1] * o[4 * s + 1] + q[4 * s + 2] * o[4 * s + 2] +
                      q[4 * s + 3] * o[4 * s + 3];
            if (fabsf(d) < c) break;
        }
        if (s == ns) return 1;
    }
    return 0;
}

int pdbb_add(pdbb_t *b, const sk_model_t *scaled, const sk_pose_t *pose)
{
    uint8_t rec[SK_POSEDB_RECORD_BYTES(SK_MAX_SEGMENTS)];
    float q[4 * SK_MAX_SEGMENTS];
    float h;
    b->offered++;
    if (b->stride > 1 && (b->offered - 1) % b->stride != 0) {
        b->thinned++;
        return 0;
    }
    if (scaled->n_segments != b->model.n_segments ||
        sk_posedb_record_write(rec, sizeof rec, scaled, pose) != SK_OK) {
        b->rejected++;
        return 0;
    }
    decode(b, rec, q, &h);
    if (b->thin_rad > 0.0 && near_dup(b, q, h)) {
        b->thinned++;
        return 0;
    }
    if (b->n == b->cap && grow(b) != 0) return -1;
    memcpy(b->rec + (size_t)b->n * b->rec_bytes, rec, b->rec_bytes);
    memcpy(b->qf + (size_t)b->n * b->model.n_segments * 4, q, sizeof(float) * 4 * b->model.n_segments);
    b->hf[b->n] = h;
    b->src[b->n] = b->cur_src;
    b->ts[b->n] = (float)b->cur_t;
    b->n++;
    return 1;
}

static int dropped(const pdbb_drop_t *d, double t)
{
    int i;
    if (!d) return 0;
    for (i = 0; i < d->n; i++) {
        if (t >= d->a[i] && t < d->b[i]) return 1;
    }
    return 0;
}

static int add_synth_result(pdbb_t *b, const synth_result_t *r, const pdbb_drop_t *drop, char *err, size_t errlen)
{
    long f;
    for (f = 0; f < r->n_frames; f++) {
        if (dropped(drop, (double)f / r->rate_hz)) continue;
        b->cur_t = (double)f / r->rate_hz;
        if (pdbb_add(b, &r->model, &r->poses[f]) < 0) {
            sim_err(err, errlen, "out of memory");
            return -1;
        }
    }
    return 0;
}

static void synth_quiet(synth_params_t *p)
{
    /* only the poses are used: no artifacts to compute */
    p->occlusion = 0.0;
    p->ghosts = 0.0;
    p->noise_mm = 0.0;
    p->wobble_mm = 0.0;
    p->shift_mm = 0.0;
    p->merge_mm = 0.0;
    p->cameras = 0;
}

int pdbb_add_synth(pdbb_t *b, const char *model_arg, const char *motion, uint64_t seed, double seconds,
                   double rate_hz, const pdbb_drop_t *drop, char *err, size_t errlen)
{
    synth_params_t p;
    synth_result_t r;
    int rc;
    memset(&r, 0, sizeof r);
    synth_params_default(&p, model_arg);
    snprintf(p.motion, sizeof p.motion, "%s", motion);
    p.seed = seed;
    p.seconds = seconds;
    p.rate_hz = rate_hz > 0.0 ? rate_hz : -1.0;
    synth_quiet(&p);
    if (synth_run(&p, &r, err, errlen) != 0) {
        synth_result_free(&r);
        return -1;
    }
    rc = add_synth_result(b, &r, drop, err, errlen);
    synth_result_free(&r);
    return rc;
}

int pdbb_add_bvh(pdbb_t *b, const char *model_arg, const char *path, double rate_hz, const pdbb_drop_t *drop,
                 char *err, size_t errlen)
{
    synth_params_t p;
    synth_result_t r;
    bvhr_t bv;
    double secs;
    int rc;
    memset(&r, 0, sizeof r);
    memset(&bv, 0, sizeof bv);
    if (bvhr_read(path, &bv, err, errlen) != 0) return -1;
    secs = (double)(bv.n_frames > 1 ? bv.n_frames - 1 : 1) * bv.frame_time_s;
    bvhr_free(&bv);
    if (!(secs > 0.0)) {
        sim_err(err, errlen, "%s: no motion", path);
        return -1;
    }
    synth_params_default(&p, model_arg);
    snprintf(p.motion, sizeof p.motion, "bvh");
    snprintf(p.motion_bvh, sizeof p.motion_bvh, "%s", path);
    p.seconds = secs;
    p.rate_hz = rate_hz > 0.0 ? rate_hz : -1.0;
    p.seed = 1;
    synth_quiet(&p);
    if (synth_run(&p, &r, err, errlen) != 0) {
        synth_result_free(&r);
        return -1;
    }
    rc = add_synth_result(b, &r, drop, err, errlen);
    synth_result_free(&r);
    return rc;
}

/* Warm-started fit of the scaled model to one row of joints; RMS in *rms. */
static int fit_row_warm(const sk_model_t *m, const jcsv_t *J, long row, const int *col, sk_pose_t *pose,
                        double *rms)
{
    static sk_solve_work_t w;
    static sk_target_t tg[SK_MAX_JOINTS];
    sk_solve_params_t sp;
    sk_solve_info_t info;
    uint32_t n = track_truth_targets(m, J, row, col, tg, &sp);
    if (n < 4) return -1;
    (void)sk_solve_pose(m, &sp, tg, n, NULL, pose, &w, &info);
    *rms = sqrt((double)info.cost_data / n);
    return 0;
}

int pdbb_add_joints(pdbb_t *b, const char *path, const pdbb_drop_t *drop, char *err, size_t errlen)
{
    jcsv_t J;
    int col[SK_MAX_JOINTS];
    sk_model_t scaled;
    sk_pose_t pose;
    int have = 0, n_col = 0;
    uint32_t i;
    long f, fitted = 0;
    char e2[256];
    if (jcsv_read(path, &J, e2, sizeof e2) != 0) {
        sim_err_path(err, errlen, path, e2);
        return -1;
    }
    for (i = 0; i < b->model.n_joints; i++) {
        col[i] = jcsv_find(&J, b->model.joint[i].name);
        n_col += col[i] >= 0;
    }
    if (n_col < 4) {
        sim_err(err, errlen, "%s: fewer than 4 joints of model %s", path, b->model.name);
        jcsv_free(&J);
        return -1;
    }
    for (f = 0; f < J.n_frames; f++) {
        double rms = 1.0;
        if (dropped(drop, J.time_s ? J.time_s[f] : (double)f)) continue;
        b->cur_t = J.time_s ? J.time_s[f] : (double)f;
        if (have) {
            sk_pose_t p2 = pose;
            if (fit_row_warm(&scaled, &J, f, col, &p2, &rms) == 0 && rms < 0.03) pose = p2;
            else rms = 1.0;
        }
        if (rms >= 0.03) {
            float h;
            if (track_fit_truth_pose(&b->model, &J, f, col, &pose, &h) != 0 ||
                sk_model_scale(&b->model, h, &scaled) != SK_OK) {
                continue;
            }
            have = 1;
        }
        if (pdbb_add(b, &scaled, &pose) < 0) {
            sim_err(err, errlen, "out of memory");
            jcsv_free(&J);
            return -1;
        }
        fitted++;
    }
    jcsv_free(&J);
    if (fitted == 0) {
        sim_err(err, errlen, "%s: no row could be fitted", path);
        return -1;
    }
    return 0;
}

int pdbb_add_db(pdbb_t *b, const char *path, char *err, size_t errlen)
{
    uint8_t *buf = NULL;
    size_t n = 0;
    sk_posedb_t db;
    sk_status_t st;
    uint32_t i;
    if (posedb_load_file(path, &buf, &n, err, errlen) != 0) return -1;
    st = sk_posedb_open(&db, buf, n, &b->model);
    if (st != SK_OK) {
        sim_err(err, errlen, "%s: %s", path,
                st == SK_E_DIM ? "the database is for another model" : "not a valid pose database");
        free(buf);
        return -1;
    }
    for (i = 0; i < db.n_poses; i++) {
        sk_pose_t pose;
        if (sk_posedb_get(&db, i, &b->model, &pose) != SK_OK) continue;
        if (pdbb_add(b, &b->model, &pose) < 0) {
            sim_err(err, errlen, "out of memory");
            free(buf);
            return -1;
        }
    }
    free(buf);
    return 0;
}

int pdbb_write(const pdbb_t *b, const char *path, char *err, size_t errlen)
{
    uint8_t hdr[SK_POSEDB_HEADER_BYTES];
    uint32_t crc;
    FILE *f;
    if (b->n < 1) {
        sim_err(err, errlen, "no pose to write");
        return -1;
    }
    crc = sk_posedb_crc32(0U, b->rec, (size_t)b->n * b->rec_bytes);
    if (sk_posedb_header_write(hdr, &b->model, (uint32_t)b->n, (float)b->thin_rad, crc) != SK_OK) {
        sim_err(err, errlen, "cannot encode the header (%ld poses)", b->n);
        return -1;
    }
    f = fopen(path, "wb");
    if (!f) {
        sim_err(err, errlen, "%s: cannot write (%s)", path, strerror(errno));
        return -1;
    }
    fwrite(hdr, 1, sizeof hdr, f);
    fwrite(b->rec, b->rec_bytes, (size_t)b->n, f);
    return sim_close_written(f, path, err, errlen);
}

int posedb_load_file(const char *path, uint8_t **buf, size_t *n, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    long sz;
    uint8_t *p;
    *buf = NULL;
    *n = 0;
    if (!f) {
        sim_err(err, errlen, "%s: cannot open (%s)", path, strerror(errno));
        return -1;
    }
    if (fseek(f, 0, SEEK_END) != 0 || (sz = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        sim_err(err, errlen, "%s: cannot read", path);
        return -1;
    }
    p = malloc((size_t)sz + 1);
    if (!p) {
        fclose(f);
        sim_err(err, errlen, "%s: out of memory", path);
        return -1;
    }
    if (sz > 0 && fread(p, 1, (size_t)sz, f) != (size_t)sz) {
        fclose(f);
        free(p);
        sim_err(err, errlen, "%s: cannot read", path);
        return -1;
    }
    fclose(f);
    *buf = p;
    *n = (size_t)sz;
    return 0;
}

void posedb_default_path(const char *model_name, char *buf, size_t n)
{
    const char *env = getenv("SKELTRACK_POSEDB_DIR");
    char exe[1024];
    ssize_t k;
    struct stat st;
    if (env && env[0]) {
        snprintf(buf, n, "%s/%s.skdb", env, model_name);
        return;
    }
    k = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (k > 0) {
        char *slash;
        exe[k] = 0;
        slash = strrchr(exe, '/');
        if (slash) {
            *slash = 0;
            snprintf(buf, n, "%s/posedb/%s.skdb", exe, model_name);
            if (stat(buf, &st) == 0) return;
        }
    }
    snprintf(buf, n, "build/posedb/%s.skdb", model_name);
}

/* ---- any model: poses within the joint limits, a generic quadruped gait -- */

/* splitmix64: a small seeded generator of the host builder. */
/* The pose, root put on the floor, into the database; a pose whose forward
 * kinematics fail is skipped (0). -1 and err: out of memory. */
static int add_floored(pdbb_t *b, const sk_model_t *m, sk_pose_t *pose, char *err, size_t errlen)
{
    if (gait_floor_pose(m, pose) != 0) return 0;
    if (pdbb_add(b, m, pose) < 0) {
        sim_err(err, errlen, "out of memory");
        return -1;
    }
    return 0;
}

int pdbb_add_limits(pdbb_t *b, long n, uint64_t seed, char *err, size_t errlen)
{
    const sk_model_t *m = &b->model;
    uint64_t g = seed * 0xD1B54A32D192ED03ULL + 0x5EEDULL;
    long i;
    for (i = 0; i < n; i++) {
        sk_pose_t pose;
        uint32_t s;
        /* a spread per pose: near the rest pose as often as near the limits */
        double frac = gait_rng_range(&g, 0.1, 1.0);
        sk_pose_rest(m, &pose);
        for (s = 0; s < m->n_segments; s++) {
            double v[3];
            int k;
            for (k = 0; k < 3; k++) {
                double lo, hi;
                /* the root: tilt only (its heading is not stored) */
                gait_comp_limits(gait_vget(m->seg[s].lim_lo_rad, k), gait_vget(m->seg[s].lim_hi_rad, k), s == 0 ? 0.35 : 0.5, &lo, &hi);
                if (s == 0) {
                    lo = k == 2 ? 0.0 : -0.35;
                    hi = k == 2 ? 0.0 : 0.35;
                }
                v[k] = gait_rng_range(&g, frac * lo, frac * hi);
            }
            pose.q[s] = gait_limited(m, s, sk_vec3((float)v[0], (float)v[1], (float)v[2]));
        }
        if (add_floored(b, m, &pose, err, errlen) < 0) return -1;
    }
    return 0;
}

int pdbb_add_gait(pdbb_t *b, const char *kind, uint64_t seed, double seconds, double rate_hz, char *err,
                  size_t errlen)
{
    const sk_model_t *m = &b->model;
    gait_gen_t G;
    double rate = rate_hz > 0.0 ? rate_hz : 100.0;
    long f, nf;
    if (m->body != (uint32_t)SK_BODY_QUADRUPED) {
        sim_err(err, errlen, "--from-gait needs a quadruped model (body quadruped)");
        return -1;
    }
    if (gait_init(&G, m, kind, seed, err, errlen) != 0) return -1;
    nf = (long)(seconds * rate);
    if (nf < 1) nf = 1;
    for (f = 0; f < nf; f++) {
        sk_pose_t pose;
        double t = (double)f / rate;
        b->cur_t = t;
        gait_pose(&G, m, t, &pose, NULL);
        if (add_floored(b, m, &pose, err, errlen) < 0) return -1;
    }
    return 0;
}
