/*
 * cmd_bench.c - `skeltrack bench`: measures the tracker on this machine.
 *
 * Recordings come from the generator with seeds kept for benchmarking only
 * (tuning used other seeds). Each measurement runs sk_tracker_step on
 * pre-built shuffled frames, so only the step itself is timed. The stack
 * high-water mark is measured by running the step loop in a thread whose
 * stack we own and painted beforehand. Benchmarks report; they never fail
 * on a time.
 *
 * Cases: the sheep (36 markers) and the human (41) with the update step on
 * and off; a sweep over markers (12..64, sheep); a sweep over segments (the
 * sheep with a tail chain of 0, 3 or 7 segments: 17, 20, 24 segments, the
 * model written to a temporary model file so the generator and the tracker
 * read the same one); and the starts alone (k-means on the sheep, the
 * standing start on the human, and the pose-database start on the human
 * with each database given by --posedb: a fresh tracker and one step per
 * tried frame, as eval-init does; wall-clock and CPU time of the step).
 * Instruction counts come from callgrind in
 * tools/bench.sh (`--only KEY` runs one case for it) and are passed back
 * with --ipf-file to land in the tables and results.json.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <unistd.h>

#include "shuffle.h"
#include "cli.h"
#include "errfmt.h"
#include "eval.h"
#include "json.h"
#include "modelfile.h"
#include "posedb_build.h"
#include "synth.h"
#include "skeltrack/sk_tracker.h"

#define BENCH_STACK_BYTES (256 * 1024)
#define BENCH_PAINT 0xA5u

static sk_tracker_t g_t;
static sk_result_t g_res;

typedef struct {
    long n_frames;
    uint32_t *n_obs;
    float *xyz;       /* n_frames * SK_MAX_OBS * 3 */
    int64_t *t_us;
} frames_t;

typedef struct {
    char name[96];
    const char *sweep;   /* "main", "markers" or "segments" */
    const char *model;   /* model name as reported */
    int markers, segments, update;
    double p50_us, p90_us, p99_us, max_us, mean_us, fps_median;
    long frames;
    double accuracy, lambda_mean, accel;
    long stack_bytes;
} bench_row_t;

/* A start measured alone. */
typedef struct {
    const char *method, *model, *motion;
    double seconds;
    uint64_t seed;
    long every, tried, accepted;
    double median_ms, p90_ms, max_ms;   /* wall clock */
    double cpu_median_ms, cpu_p90_ms;   /* CPU time of this thread */
    /* pose-database start only (db_poses 0 otherwise) */
    const char *db_path;
    long db_poses, db_bytes;
    double placements, pruned_height, pruned_bound, pruned_occupied, scored; /* means per start */
} init_row_t;

#define BENCH_MAX_ROWS 24
#define BENCH_MAX_POSEDB 4
#define BENCH_POSEDB_EVERY 50 /* 20 starts on the 10 s human walk */

static double now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e6 + (double)ts.tv_nsec * 1e-3;
}

/* Shuffled frames of a synthetic recording; true labels in lab (marker index or -1). */
static int build_frames(const synth_result_t *r, frames_t *fr, int **lab)
{
    long f;
    int p;
    uint64_t rng = 12345;
    fr->n_frames = r->n_frames;
    fr->n_obs = calloc((size_t)r->n_frames, sizeof(uint32_t));
    fr->xyz = malloc((size_t)r->n_frames * SK_MAX_OBS * 3 * sizeof(float));
    fr->t_us = malloc((size_t)r->n_frames * sizeof(int64_t));
    *lab = malloc((size_t)r->n_frames * SK_MAX_OBS * sizeof(int));
    if (!fr->n_obs || !fr->xyz || !fr->t_us || !*lab) return -1;
    for (f = 0; f < r->n_frames; f++) {
        int n = 0, i;
        int order[SK_MAX_OBS];
        for (p = 0; p < r->rec.n_points && n < (int)SK_MAX_OBS; p++) {
            if (rec_present(&r->rec, f, p)) order[n++] = p;
        }
        sim_shuffle(order, n, &rng);
        for (i = 0; i < n; i++) {
            memcpy(&fr->xyz[((size_t)f * SK_MAX_OBS + i) * 3], rec_at_c(&r->rec, f, order[i]), 3 * sizeof(float));
            (*lab)[(size_t)f * SK_MAX_OBS + i] = order[i] < r->n_markers ? order[i] : -1;
        }
        fr->n_obs[f] = (uint32_t)n;
        fr->t_us[f] = (int64_t)llround((double)f * 1e6 / r->rate_hz);
    }
    return 0;
}

static void free_frames(frames_t *fr)
{
    free(fr->n_obs);
    free(fr->xyz);
    free(fr->t_us);
}

typedef struct {
    const synth_result_t *r;
    const sk_model_t *model; /* the unscaled model the tracker gets */
    const frames_t *fr;
    const int *lab;
    int update;
    double *us;
    eval_label_t *ev;
    double lambda_sum;
    long lambda_n;
    double accel_sum;
    long accel_n;
    int ok;
} run_args_t;

static void *run_loop(void *arg)
{
    run_args_t *a = arg;
    sk_params_t p;
    long f;
    static sk_vec3_t jp[2][SK_MAX_JOINTS];
    int have[2] = {0, 0};
    sk_params_default(&p);
    p.init_method = SK_INIT_EXTERNAL;
    p.update = a->update != 0;
    a->ok = 0;
    if (sk_tracker_init(&g_t, &p, a->model) != SK_OK) return NULL;
    if (sk_tracker_set_pose(&g_t, &a->r->poses[0], (float)a->r->model.height_m) != SK_OK) return NULL;
    for (f = 0; f < a->fr->n_frames; f++) {
        sk_frame_t in;
        double t0, t1;
        uint32_t i;
        in.t_us = a->fr->t_us[f];
        in.n_obs = a->fr->n_obs[f];
        in.xyz = &a->fr->xyz[(size_t)f * SK_MAX_OBS * 3];
        t0 = now_us();
        (void)sk_tracker_step(&g_t, &in, &g_res);
        t1 = now_us();
        a->us[f] = t1 - t0;
        for (i = 0; i < g_res.n_obs; i++) eval_label_add(a->ev, f, a->lab[(size_t)f * SK_MAX_OBS + i], g_res.label[i], 1);
        if (g_res.pose_valid) {
            if (g_res.lambda50 > 0.0f) {
                a->lambda_sum += g_res.lambda50;
                a->lambda_n++;
            }
            if (have[0] && have[1]) {
                double dt = 1.0 / a->r->rate_hz;
                for (i = 0; i < g_res.n_joints; i++) {
                    sk_vec3_t acc = sk_vec3_add(sk_vec3_sub(g_res.joints_m[i], sk_vec3_scale(jp[1][i], 2.0f)), jp[0][i]);
                    a->accel_sum += sk_vec3_norm(acc) / (dt * dt);
                    a->accel_n++;
                }
            }
            memcpy(jp[0], jp[1], sizeof jp[0]);
            memcpy(jp[1], g_res.joints_m, sizeof jp[1]);
            have[0] = have[1];
            have[1] = 1;
        } else {
            have[0] = have[1] = 0;
        }
    }
    a->ok = 1;
    return NULL;
}

/* Run in a thread with a painted stack; returns the high-water mark in bytes. */
static long run_measured(run_args_t *a)
{
    pthread_attr_t attr;
    pthread_t th;
    unsigned char *stk = malloc(BENCH_STACK_BYTES);
    long used = -1, i;
    if (!stk) return -1;
    memset(stk, BENCH_PAINT, BENCH_STACK_BYTES);
    pthread_attr_init(&attr);
    if (pthread_attr_setstack(&attr, stk, BENCH_STACK_BYTES) == 0 && pthread_create(&th, &attr, run_loop, a) == 0) {
        pthread_join(th, NULL);
        /* the stack grows down: find the lowest touched byte */
        for (i = 0; i < BENCH_STACK_BYTES; i++) {
            if (stk[i] != BENCH_PAINT) break;
        }
        used = BENCH_STACK_BYTES - i;
    }
    pthread_attr_destroy(&attr);
    free(stk);
    return used;
}

static int bench_case(const char *name, const char *model, const char *motion, int markers, double seconds,
                      uint64_t seed, int update, bench_row_t *row)
{
    static sk_model_t ref;
    synth_params_t sp;
    synth_result_t r;
    frames_t fr;
    int *lab = NULL;
    char err[256];
    run_args_t a;
    eval_label_t ev;
    memset(row, 0, sizeof *row);
    memset(&fr, 0, sizeof fr);
    snprintf(row->name, sizeof row->name, "%s", name);
    row->sweep = "main";
    row->markers = markers;
    row->update = update;
    if (model_load_any(model, &ref, err, sizeof err) != 0) {
        cli_error("%s: %s", model, sim_reason(model, err, "cannot load the model"));
        return -1;
    }
    row->model = strcmp(ref.name, "sheep") == 0 ? "sheep" : (strcmp(ref.name, "human") == 0 ? "human" : "variant");
    row->segments = (int)ref.n_segments;
    synth_params_default(&sp, model);
    snprintf(sp.motion, sizeof sp.motion, "%s", motion);
    sp.seconds = seconds;
    sp.seed = seed;
    sp.n_markers = markers;
    if (synth_run(&sp, &r, err, sizeof err) != 0) {
        cli_error("bench: %s", err);
        return -1;
    }
    if (build_frames(&r, &fr, &lab) != 0 || eval_label_init(&ev, r.n_markers, SK_MAX_MARKERS, r.n_frames) != 0) {
        synth_result_free(&r);
        cli_error("bench: out of memory");
        return -1;
    }
    memset(&a, 0, sizeof a);
    a.r = &r;
    a.model = &ref;
    a.fr = &fr;
    a.lab = lab;
    a.update = update;
    a.us = malloc((size_t)r.n_frames * sizeof(double));
    a.ev = &ev;
    row->stack_bytes = run_measured(&a);
    if (a.ok) {
        long f;
        double sum = 0.0;
        for (f = 0; f < r.n_frames; f++) sum += a.us[f];
        row->frames = r.n_frames;
        row->p50_us = eval_percentile(a.us, r.n_frames, 50.0);
        row->p90_us = eval_percentile(a.us, r.n_frames, 90.0);
        row->p99_us = eval_percentile(a.us, r.n_frames, 99.0);
        row->max_us = eval_percentile(a.us, r.n_frames, 100.0);
        row->mean_us = sum / (double)r.n_frames;
        row->fps_median = row->p50_us > 0 ? 1e6 / row->p50_us : 0.0;
        eval_label_finish(&ev);
        row->accuracy = ev.accuracy;
        row->lambda_mean = a.lambda_n ? a.lambda_sum / a.lambda_n : 0.0;
        row->accel = a.accel_n ? a.accel_sum / a.accel_n : 0.0;
    }
    free(a.us);
    eval_label_free(&ev);
    free(lab);
    free_frames(&fr);
    synth_result_free(&r);
    return a.ok ? 0 : -1;
}

static void print_row(FILE *f, const bench_row_t *r)
{
    fprintf(f, "| %s | %ld | %.0f | %.1f | %.1f | %.1f | %.5f | %.3g | %.3g | %ld |\n", r->name, r->frames, r->fps_median,
            r->p50_us, r->p99_us, r->max_us, r->accuracy, r->lambda_mean, r->accel, r->stack_bytes);
}

static void json_row(json_t *j, const bench_row_t *r, double ipf)
{
    json_obj_begin(j, NULL);
    json_str(j, "name", r->name);
    json_str(j, "sweep", r->sweep);
    json_str(j, "model", r->model);
    json_int(j, "markers", r->markers);
    json_int(j, "segments", r->segments);
    json_bool(j, "update", r->update);
    json_int(j, "frames", r->frames);
    json_num(j, "frames_per_s_median", r->fps_median);
    json_num(j, "p50_us", r->p50_us);
    json_num(j, "p90_us", r->p90_us);
    json_num(j, "p99_us", r->p99_us);
    json_num(j, "max_us", r->max_us);
    if (ipf > 0) json_num(j, "instructions_per_frame", ipf);
    else json_null(j, "instructions_per_frame");
    json_num(j, "mean_us", r->mean_us);
    json_num(j, "labeling_accuracy", r->accuracy);
    json_num(j, "lambda50_mean", r->lambda_mean);
    json_num(j, "mean_joint_accel_mps2", r->accel);
    json_int(j, "stack_high_water_bytes", r->stack_bytes);
    json_obj_end(j);
}

/* The sheep with a tail chain of n_tail segments hung from the pelvis,
 * written as a model file (so the generator and the tracker read the same
 * model). 0 / -1. */
static int write_tail_variant(const char *path, int n_tail, char *err, size_t errlen)
{
    static sk_model_t m;
    int k;
    m = *sk_model_sheep();
    if (m.n_segments + (uint32_t)n_tail > SK_MAX_SEGMENTS) {
        sim_err(err, errlen, "%d tail segments exceed SK_MAX_SEGMENTS %u", n_tail, SK_MAX_SEGMENTS);
        return -1;
    }
    for (k = 0; k < n_tail; k++) {
        sk_segment_t *s = &m.seg[m.n_segments];
        memset(s, 0, sizeof *s);
        snprintf(s->name, sizeof s->name, "tail%d", k + 1);
        s->parent = k == 0 ? 0 : (int32_t)m.n_segments - 1;
        /* from the pelvis's rear end (tail_base, 0.18 m behind its base) down and back */
        s->offset_m = k == 0 ? sk_vec3(-0.18f, 0.0f, 0.0f) : sk_vec3(-0.06f, 0.0f, -0.03f);
        s->end_m = sk_vec3(-0.06f, 0.0f, -0.03f);
        s->radius_m = 0.03f;
        s->lim_lo_rad = sk_vec3(-0.35f, -0.35f, -0.35f);
        s->lim_hi_rad = sk_vec3(0.35f, 0.35f, 0.35f);
        s->role = (uint8_t)SK_ROLE_TAIL;
        s->side = 0;
        s->limb_level = 0;
        m.n_segments++;
    }
    snprintf(m.name, sizeof m.name, "sheep_tail%d", n_tail);
    if (sk_model_validate(&m) != SK_OK) {
        sim_err(err, errlen, "the tail variant does not validate");
        return -1;
    }
    return modelfile_write(path, &m, err, errlen);
}

static double now_ms(void)
{
    return now_us() * 1e-3;
}

/* CPU time of the calling thread (the start runs in it alone), ms. */
static double cpu_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

/* A start alone on every `every`-th frame of a synthetic recording: a fresh
 * tracker (given the pose database db, db_len when db is not NULL) and one
 * step per frame; times every try (wall clock and CPU), counts the accepted
 * and, for the pose-database start, sums its search statistics. */
static int bench_init(const char *model, const char *motion, double seconds, uint64_t seed, sk_init_method_t method,
                      long every, const char *method_name, const uint8_t *db, size_t db_len, init_row_t *row)
{
    synth_params_t sp;
    synth_result_t r;
    frames_t fr;
    int *lab = NULL;
    char err[256];
    double *ms, *cpu;
    long f, n = 0;
    sk_params_t p;
    memset(row, 0, sizeof *row);
    memset(&fr, 0, sizeof fr);
    row->method = method_name;
    row->model = model;
    row->motion = motion;
    row->seconds = seconds;
    row->seed = seed;
    row->every = every;
    synth_params_default(&sp, model);
    snprintf(sp.motion, sizeof sp.motion, "%s", motion);
    sp.seconds = seconds;
    sp.seed = seed;
    if (synth_run(&sp, &r, err, sizeof err) != 0) {
        cli_error("bench: %s", err);
        return -1;
    }
    ms = malloc(sizeof(double) * (size_t)(r.n_frames / every + 1));
    cpu = malloc(sizeof(double) * (size_t)(r.n_frames / every + 1));
    if (!ms || !cpu || build_frames(&r, &fr, &lab) != 0) {
        free(ms);
        free(cpu);
        free(lab);
        free_frames(&fr);
        synth_result_free(&r);
        cli_error("bench: out of memory");
        return -1;
    }
    sk_params_default(&p);
    p.init_method = method;
    for (f = 0; f < r.n_frames; f += every) {
        sk_frame_t in;
        double t0, t1, c0, c1;
        if (sk_tracker_init(&g_t, &p, sk_model_builtin(model)) != SK_OK) break;
        /* validates the whole database (CRCs) each time: outside the timing */
        if (db && sk_tracker_set_posedb(&g_t, db, db_len) != SK_OK) {
            cli_error("bench: not a valid pose database for model %s", model);
            break;
        }
        in.t_us = fr.t_us[f];
        in.n_obs = fr.n_obs[f];
        in.xyz = &fr.xyz[(size_t)f * SK_MAX_OBS * 3];
        c0 = cpu_ms();
        t0 = now_ms();
        (void)sk_tracker_step(&g_t, &in, &g_res);
        t1 = now_ms();
        c1 = cpu_ms();
        ms[n] = t1 - t0;
        cpu[n] = c1 - c0;
        n++;
        row->accepted += (g_res.flags & SK_RF_INIT) && g_res.pose_valid;
        if (db) {
            row->placements += g_t.pdb.stats.placements;
            row->pruned_height += g_t.pdb.stats.pruned_height;
            row->pruned_bound += g_t.pdb.stats.pruned_bound;
            row->pruned_occupied += g_t.pdb.stats.pruned_occupied;
            row->scored += g_t.pdb.stats.scored;
        }
    }
    row->tried = n;
    if (n > 0) {
        row->median_ms = eval_percentile(ms, n, 50.0);
        row->p90_ms = eval_percentile(ms, n, 90.0);
        row->max_ms = eval_percentile(ms, n, 100.0);
        row->cpu_median_ms = eval_percentile(cpu, n, 50.0);
        row->cpu_p90_ms = eval_percentile(cpu, n, 90.0);
        row->placements /= (double)n;
        row->pruned_height /= (double)n;
        row->pruned_bound /= (double)n;
        row->pruned_occupied /= (double)n;
        row->scored /= (double)n;
    }
    free(ms);
    free(cpu);
    free(lab);
    free_frames(&fr);
    synth_result_free(&r);
    return n > 0 ? 0 : -1;
}

/* The pose-database start on the human walk (seed 9003: the databases of
 * tools/bench.sh hold seeds 601-607 only) with the database at path. */
static int bench_init_posedb(const char *path, init_row_t *row)
{
    uint8_t *db = NULL;
    size_t len = 0;
    char err[256];
    int rc;
    if (posedb_load_file(path, &db, &len, err, sizeof err) != 0) {
        cli_error("bench: %s", err);
        return -1;
    }
    rc = bench_init("human", "walk", 10.0, 9003, SK_INIT_POSEDB, BENCH_POSEDB_EVERY, "posedb", db, len, row);
    row->db_path = path;
    row->db_poses = (long)g_t.pdb.db.n_poses;
    row->db_bytes = (long)len;
    free(db);
    if (rc != 0) cli_error("bench: %s: the pose-database start was not timed", path);
    return rc;
}

/* The cases, by key (--only KEY, --ipf-file lines). tail >= 0: the sheep
 * with that many tail segments, from a temporary model file. */
typedef struct {
    const char *key, *name, *model, *motion;
    int markers, tail;
    uint64_t seed;
    int update;
    const char *sweep;
} case_def_t;

static const case_def_t g_cases[] = {
    {"sheep", "sheep 36 markers, walk, update on", "sheep", "walk", 36, -1, 9001, 1, "main"},
    {"sheep-noupdate", "sheep 36 markers, walk, update off", "sheep", "walk", 36, -1, 9001, 0, "main"},
    {"sheep-mixed", "sheep 36 markers, mixed, update on", "sheep", "mixed", 36, -1, 9002, 1, "main"},
    {"human", "human 41 markers, walk, update on", "human", "walk", 41, -1, 9003, 1, "main"},
    {"human-noupdate", "human 41 markers, walk, update off", "human", "walk", 41, -1, 9003, 0, "main"},
    {"markers:12", "sheep 12 markers, walk", "sheep", "walk", 12, -1, 9004, 1, "markers"},
    {"markers:24", "sheep 24 markers, walk", "sheep", "walk", 24, -1, 9004, 1, "markers"},
    {"markers:36", "sheep 36 markers, walk", "sheep", "walk", 36, -1, 9004, 1, "markers"},
    {"markers:48", "sheep 48 markers, walk", "sheep", "walk", 48, -1, 9004, 1, "markers"},
    {"markers:64", "sheep 64 markers, walk", "sheep", "walk", 64, -1, 9004, 1, "markers"},
    {"segments:17", "sheep, 17 segments, 36 markers, walk", "sheep", "walk", 36, 0, 9004, 1, "segments"},
    {"segments:20", "sheep + 3 tail segments (20), 36 markers, walk", "sheep", "walk", 36, 3, 9004, 1, "segments"},
    {"segments:24", "sheep + 7 tail segments (24), 36 markers, walk", "sheep", "walk", 36, 7, 9004, 1, "segments"},
};
#define N_CASES ((int)(sizeof g_cases / sizeof g_cases[0]))

static int run_def(const case_def_t *c, double seconds, bench_row_t *row)
{
    char tmpdir[] = "/tmp/skeltrack-bench-XXXXXX", path[96], err[256];
    int rc;
    if (c->tail < 0) {
        rc = bench_case(c->name, c->model, c->motion, c->markers, seconds, c->seed, c->update, row);
    } else {
        if (mkdtemp(tmpdir) == NULL) {
            cli_error("%s: cannot create a temporary directory", tmpdir);
            return -1;
        }
        snprintf(path, sizeof path, "%s/sheep_tail%d.model", tmpdir, c->tail);
        if (write_tail_variant(path, c->tail, err, sizeof err) != 0) {
            cli_error("%s: %s", path, err);
            (void)rmdir(tmpdir);
            return -1;
        }
        rc = bench_case(c->name, path, c->motion, c->markers, seconds, c->seed, c->update, row);
        (void)remove(path);
        (void)rmdir(tmpdir);
    }
    row->sweep = c->sweep;
    return rc;
}

/* Instructions per frame by case key from "KEY VALUE" lines; -1 unknown. */
static double ipf_lookup(const char *path, const char *key)
{
    FILE *f;
    char k[64];
    double v, found = -1.0;
    if (!path) return -1.0;
    f = fopen(path, "r");
    if (!f) return -1.0;
    while (fscanf(f, "%63s %lf", k, &v) == 2) {
        if (!strcmp(k, key)) found = v;
    }
    fclose(f);
    return found;
}

static void usage(FILE *f)
{
    int i;
    fprintf(f, "usage: skeltrack bench [--seconds S] [--quick] [--only KEY] [--json OUT.json] [--md OUT.md]\n"
               "                       [--ipf-file FILE] [--posedb DB.skdb]...\n"
               "  --quick        the warm-up and the sheep 36-marker case only\n"
               "  --posedb DB    time the pose-database start with this human database (up to %d)\n"
               "  --only KEY     one case (no warm-up, no extras), for callgrind; prints stepped_frames: N\n"
               "  --ipf-file F   lines \"KEY INSTRUCTIONS_PER_FRAME\" measured by callgrind (tools/bench.sh)\n"
               "keys:", BENCH_MAX_POSEDB);
    for (i = 0; i < N_CASES; i++) fprintf(f, " %s", g_cases[i].key);
    fprintf(f, "\n");
}

int cmd_bench(int argc, char **argv)
{
    const char *json_path = NULL, *md_path = NULL, *only = NULL, *ipf_path = NULL;
    const char *pdb_path[BENCH_MAX_POSEDB];
    double seconds = 20.0, ipf_sheep, ipf_human;
    int i, n = 0, n_init = 0, n_pdb = 0, n_pdb_rows = 0, quick = 0, rc = 0;
    static bench_row_t rows[BENCH_MAX_ROWS];
    static double row_ipf[BENCH_MAX_ROWS];
    init_row_t inits[2 + BENCH_MAX_POSEDB];
    FILE *md;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = (i + 1 < argc) ? argv[i + 1] : NULL;
#define NEEDV CLI_NEEDV("bench")
        if (!strcmp(a, "--json")) { NEEDV; json_path = v; }
        else if (!strcmp(a, "--md")) { NEEDV; md_path = v; }
        else if (!strcmp(a, "--seconds")) { NEEDV; seconds = atof(v); }
        else if (!strcmp(a, "--only")) { NEEDV; only = v; }
        else if (!strcmp(a, "--ipf-file")) { NEEDV; ipf_path = v; }
        else if (!strcmp(a, "--posedb")) {
            NEEDV;
            if (n_pdb == BENCH_MAX_POSEDB) {
                cli_error("bench: at most %d --posedb databases", BENCH_MAX_POSEDB);
                return 2;
            }
            pdb_path[n_pdb++] = v;
        }
        else if (!strcmp(a, "--quick")) quick = 1;
        else if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        } else {
            cli_error("bench: unknown option '%s' (try --help)", a);
            return 2;
        }
#undef NEEDV
    }
    if (!(seconds > 0.5 && seconds < 3600)) {
        cli_error("bench: bad --seconds");
        return 2;
    }
    if (only) {
        /* one case for callgrind: nothing else steps the tracker */
        for (i = 0; i < N_CASES && strcmp(g_cases[i].key, only) != 0; i++) {}
        if (i == N_CASES) {
            cli_error("bench: unknown --only '%s' (try --help for the keys)", only);
            return 2;
        }
        if (run_def(&g_cases[i], seconds, &rows[0]) != 0) return 1;
        printf("stepped_frames: %ld\n", rows[0].frames);
        return 0;
    }
    /* warm-up: the first thread of a process touches more stack (libc's own
     * first-use paths); its figures are discarded */
    (void)bench_case("warm-up", "sheep", "walk", 36, 1.0, 9000, 1, &rows[0]);
    /* benchmark seeds 9001.. are used by nothing else */
    for (i = 0; i < N_CASES && n < BENCH_MAX_ROWS; i++) {
        if (quick && i > 0) break;
        if (run_def(&g_cases[i], seconds, &rows[n]) == 0) {
            row_ipf[n] = ipf_lookup(ipf_path, g_cases[i].key);
            n++;
        }
    }
    if (!quick) {
        if (bench_init("sheep", "mixed", 10.0, 9002, SK_INIT_KMEANS, 10, "kmeans", NULL, 0, &inits[n_init]) == 0) n_init++;
        if (bench_init("human", "walk", 10.0, 9003, SK_INIT_TPOSE, 25, "tpose", NULL, 0, &inits[n_init]) == 0) n_init++;
        for (i = 0; i < n_pdb; i++) {
            if (bench_init_posedb(pdb_path[i], &inits[n_init]) == 0) {
                n_init++;
                n_pdb_rows++;
            }
        }
    }
    ipf_sheep = ipf_lookup(ipf_path, "sheep");
    ipf_human = ipf_lookup(ipf_path, "human");
    md = md_path ? fopen(md_path, "w") : stdout;
    if (!md) {
        cli_error("%s: cannot open for writing", md_path);
        return 1;
    }
    fprintf(md, "sizeof(sk_tracker_t) = %lu bytes (%.1f KiB); SK_MAX_MARKERS %u, SK_MAX_OBS %u, SK_MAX_SEGMENTS %u. "
                "Stack high-water: the deepest use of a painted thread stack over the whole run (tracker in `.bss`, not on the stack).\n\n",
            (unsigned long)sizeof(sk_tracker_t), sizeof(sk_tracker_t) / 1024.0, SK_MAX_MARKERS, SK_MAX_OBS, SK_MAX_SEGMENTS);
    fprintf(md, "### sk_tracker_step\n\n");
    fprintf(md, "| case | frames | frames/s (median) | p50 us | p99 us | max us | labeling acc. | lambda_50 mean (m^2) | mean joint accel (m/s^2) | stack high-water (B) |\n");
    fprintf(md, "|---|---|---|---|---|---|---|---|---|---|\n");
    for (i = 0; i < n; i++) {
        if (!strcmp(rows[i].sweep, "main")) print_row(md, &rows[i]);
    }
    fprintf(md, "\nInstructions per `sk_tracker_step` (callgrind, stable across machine load): ");
    if (ipf_sheep > 0) fprintf(md, "sheep 36 markers %.0f", ipf_sheep);
    else fprintf(md, "sheep: not measured (valgrind missing)");
    if (ipf_human > 0) fprintf(md, "; human 41 markers %.0f", ipf_human);
    else fprintf(md, "; human: not measured");
    fprintf(md, ".\n\n### Cost against markers and segments\n\n");
    fprintf(md, "| case | markers | segments (DOF) | frames | instructions/frame (callgrind) | frames/s (median) | p50 us | p90 us | p99 us | labeling acc. |\n");
    fprintf(md, "|---|---|---|---|---|---|---|---|---|---|\n");
    for (i = 0; i < n; i++) {
        const bench_row_t *r = &rows[i];
        char ipf[32];
        if (!strcmp(r->sweep, "main")) continue;
        if (row_ipf[i] > 0) snprintf(ipf, sizeof ipf, "%.0f", row_ipf[i]);
        else snprintf(ipf, sizeof ipf, "-");
        fprintf(md, "| %s | %d | %d (%d) | %ld | %s | %.0f | %.1f | %.1f | %.1f | %.5f |\n", r->name, r->markers, r->segments,
                3 + 3 * r->segments, r->frames, ipf, r->fps_median, r->p50_us, r->p90_us, r->p99_us, r->accuracy);
    }
    fprintf(md, "\n### Starts (initialization alone: a fresh tracker and one step per tried frame)\n\n");
    fprintf(md, "| method | recording | frames tried | accepted | median ms | p90 ms | max ms | CPU median ms | CPU p90 ms |\n"
                "|---|---|---|---|---|---|---|---|---|\n");
    for (i = 0; i < n_init; i++) {
        const init_row_t *r = &inits[i];
        char method[64];
        if (r->db_poses > 0) snprintf(method, sizeof method, "posedb, %ld poses", r->db_poses);
        else snprintf(method, sizeof method, "%s", r->method);
        fprintf(md, "| %s | %s %s seed %llu, %.0f s, every %ldth frame | %ld | %ld | %.3f | %.3f | %.3f | %.3f | %.3f |\n",
                method, r->model, r->motion, (unsigned long long)r->seed, r->seconds, r->every, r->tried, r->accepted,
                r->median_ms, r->p90_ms, r->max_ms, r->cpu_median_ms, r->cpu_p90_ms);
    }
    /* BENCH-POSEDB: the pose-database start (paper: 388.6 +- 206.4 s per
     * start with 170k poses, eight threads) with the databases tools/bench.sh
     * builds (make bench-posedb); its search per start below. */
    if (!quick && n_pdb == 0) {
        fprintf(md, "| posedb | - | - | - | not measured (no --posedb database) | | | | |\n");
    } else if (!quick && n_pdb_rows < n_pdb) {
        fprintf(md, "| posedb | - | - | - | %d of %d databases not measured (see the errors) | | | | |\n",
                n_pdb - n_pdb_rows, n_pdb);
    }
    if (n_pdb_rows > 0) {
        fprintf(md, "\nPose-database start, per start (means over the frames tried; docs/posedb.md section 4): a database "
                    "pose whose implied height is implausible is dropped before it is placed; the others are placed at "
                    "2 or 4 headings, and a placement is pruned by the partial log-likelihood bound or by too few "
                    "occupied segments, else fully scored.\n\n");
        fprintf(md, "| database | poses | bytes | poses dropped by height | placements | pruned by bound | pruned: occupied | pruned (share of placements) | fully scored |\n"
                    "|---|---|---|---|---|---|---|---|---|\n");
        for (i = 0; i < n_init; i++) {
            const init_row_t *r = &inits[i];
            const char *base;
            double pr;
            if (r->db_poses == 0) continue;
            base = strrchr(r->db_path, '/');
            base = base ? base + 1 : r->db_path;
            /* pruned_height counts poses, which make no placements */
            pr = r->pruned_bound + r->pruned_occupied;
            fprintf(md, "| %s | %ld | %ld | %.0f | %.0f | %.0f | %.0f | %.0f (%.1f %%) | %.0f |\n", base, r->db_poses,
                    r->db_bytes, r->pruned_height, r->placements, r->pruned_bound, r->pruned_occupied, pr,
                    r->placements > 0 ? 100.0 * pr / r->placements : 0.0, r->scored);
        }
    }
    if (md != stdout && fclose(md) != 0) {
        cli_error("%s: write failed", md_path);
        rc = 1;
    }
    if (json_path) {
        FILE *f = fopen(json_path, "w");
        json_t j;
        if (!f) {
            cli_error("%s: cannot open for writing", json_path);
            return 1;
        }
        json_init(&j, f);
        json_obj_begin(&j, NULL);
        json_int(&j, "sizeof_tracker_bytes", (long)sizeof(sk_tracker_t));
        json_obj_begin(&j, "capacities");
        json_int(&j, "SK_MAX_MARKERS", SK_MAX_MARKERS);
        json_int(&j, "SK_MAX_OBS", SK_MAX_OBS);
        json_int(&j, "SK_MAX_SEGMENTS", SK_MAX_SEGMENTS);
        json_obj_end(&j);
        {
            long hw = 0;
            for (i = 0; i < n; i++) hw = rows[i].stack_bytes > hw ? rows[i].stack_bytes : hw;
            json_int(&j, "stack_high_water_bytes", hw);
        }
        json_obj_begin(&j, "instructions_per_frame");
        if (ipf_sheep > 0) json_num(&j, "sheep_36", ipf_sheep); else json_null(&j, "sheep_36");
        if (ipf_human > 0) json_num(&j, "human_41", ipf_human); else json_null(&j, "human_41");
        json_str(&j, "tool", "valgrind --tool=callgrind --toggle-collect=sk_tracker_step");
        json_obj_end(&j);
        json_arr_begin(&j, "cases");
        for (i = 0; i < n; i++) json_row(&j, &rows[i], row_ipf[i]);
        json_arr_end(&j);
        json_arr_begin(&j, "init");
        for (i = 0; i < n_init; i++) {
            json_obj_begin(&j, NULL);
            json_str(&j, "method", inits[i].method);
            json_str(&j, "model", inits[i].model);
            json_int(&j, "frames_tried", inits[i].tried);
            json_int(&j, "accepted", inits[i].accepted);
            json_num(&j, "median_ms", inits[i].median_ms);
            json_num(&j, "p90_ms", inits[i].p90_ms);
            json_num(&j, "max_ms", inits[i].max_ms);
            json_num(&j, "cpu_median_ms", inits[i].cpu_median_ms);
            json_num(&j, "cpu_p90_ms", inits[i].cpu_p90_ms);
            if (inits[i].db_poses > 0) {
                const init_row_t *r = &inits[i];
                double pr = r->pruned_bound + r->pruned_occupied;
                json_str(&j, "posedb", r->db_path);
                json_int(&j, "posedb_poses", r->db_poses);
                json_int(&j, "posedb_bytes", r->db_bytes);
                json_obj_begin(&j, "per_start");
                json_num(&j, "placements", r->placements);
                json_num(&j, "poses_pruned_height", r->pruned_height);
                json_num(&j, "pruned_bound", r->pruned_bound);
                json_num(&j, "pruned_occupied", r->pruned_occupied);
                json_num(&j, "scored", r->scored);
                json_num(&j, "pruned_share", r->placements > 0 ? pr / r->placements : 0.0);
                json_obj_end(&j);
            }
            json_obj_end(&j);
        }
        if (!quick && (n_pdb == 0 || n_pdb_rows < n_pdb)) {
            json_obj_begin(&j, NULL);
            json_str(&j, "method", "posedb");
            json_str(&j, "status", n_pdb == 0 ? "not measured (no --posedb database)" : "some databases not measured");
            json_obj_end(&j);
        }
        json_arr_end(&j);
        json_obj_end(&j);
        if (json_finish(&j) != 0 || fclose(f) != 0) {
            cli_error("%s: write failed", json_path);
            rc = 1;
        }
    }
    return rc != 0 ? rc : (n > 0 ? 0 : 1);
}
