/*
 * cmd_bench.c - `skeltrack bench`: measures the tracker on this machine.
 *
 * Recordings come from the generator with seeds kept for benchmarking only
 * (tuning used other seeds). Each measurement runs sk_tracker_step on
 * pre-built shuffled frames, so only the step itself is timed. The stack
 * high-water mark is measured by running the step loop in a thread whose
 * stack we own and painted beforehand. Benchmarks report; they never fail
 * on a time.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "shuffle.h"
#include "cli.h"
#include "eval.h"
#include "json.h"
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
    const char *name;
    double p50_us, p99_us, max_us, mean_us, fps_median;
    long frames;
    double accuracy, lambda_mean, accel;
    long stack_bytes;
} bench_row_t;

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
    if (sk_tracker_init(&g_t, &p, sk_model_builtin(a->r->params.model)) != SK_OK) return NULL;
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
    synth_params_t sp;
    synth_result_t r;
    frames_t fr;
    int *lab = NULL;
    char err[256];
    run_args_t a;
    eval_label_t ev;
    memset(row, 0, sizeof *row);
    memset(&fr, 0, sizeof fr);
    row->name = name;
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

static void json_row(json_t *j, const bench_row_t *r)
{
    json_obj_begin(j, NULL);
    json_str(j, "name", r->name);
    json_int(j, "frames", r->frames);
    json_num(j, "frames_per_s_median", r->fps_median);
    json_num(j, "p50_us", r->p50_us);
    json_num(j, "p99_us", r->p99_us);
    json_num(j, "max_us", r->max_us);
    json_num(j, "mean_us", r->mean_us);
    json_num(j, "labeling_accuracy", r->accuracy);
    json_num(j, "lambda50_mean", r->lambda_mean);
    json_num(j, "mean_joint_accel_mps2", r->accel);
    json_int(j, "stack_high_water_bytes", r->stack_bytes);
    json_obj_end(j);
}

int cmd_bench(int argc, char **argv)
{
    const char *json_path = NULL, *md_path = NULL;
    double seconds = 20.0;
    int i, n = 0, quick = 0;
    bench_row_t rows[16];
    FILE *md;
    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--json") && i + 1 < argc) json_path = argv[++i];
        else if (!strcmp(argv[i], "--md") && i + 1 < argc) md_path = argv[++i];
        else if (!strcmp(argv[i], "--seconds") && i + 1 < argc) seconds = atof(argv[++i]);
        else if (!strcmp(argv[i], "--quick")) quick = 1;
        else if (!strcmp(argv[i], "--help")) {
            printf("usage: skeltrack bench [--seconds S] [--quick] [--json OUT.json] [--md OUT.md]\n");
            return 0;
        } else {
            cli_error("bench: unknown option '%s'", argv[i]);
            return 2;
        }
    }
    if (!(seconds > 0.5 && seconds < 3600)) {
        cli_error("bench: bad --seconds");
        return 2;
    }
    /* warm-up: the first thread of a process touches more stack (libc's own
     * first-use paths); its figures are discarded */
    (void)bench_case("warm-up", "sheep", "walk", 36, 1.0, 9000, 1, &rows[0]);
    /* benchmark seeds 9001.. are used by nothing else */
    if (bench_case("sheep 36 markers, walk, update on", "sheep", "walk", 36, seconds, 9001, 1, &rows[n]) == 0) n++;
    if (!quick) {
        if (bench_case("sheep 36 markers, walk, update off", "sheep", "walk", 36, seconds, 9001, 0, &rows[n]) == 0) n++;
        if (bench_case("sheep 36 markers, mixed, update on", "sheep", "mixed", 36, seconds, 9002, 1, &rows[n]) == 0) n++;
        if (bench_case("human 41 markers, walk, update on", "human", "walk", 41, seconds, 9003, 1, &rows[n]) == 0) n++;
        if (bench_case("human 41 markers, walk, update off", "human", "walk", 41, seconds, 9003, 0, &rows[n]) == 0) n++;
        if (bench_case("sheep 12 markers, walk", "sheep", "walk", 12, seconds, 9004, 1, &rows[n]) == 0) n++;
        if (bench_case("sheep 24 markers, walk", "sheep", "walk", 24, seconds, 9004, 1, &rows[n]) == 0) n++;
        if (bench_case("sheep 48 markers, walk", "sheep", "walk", 48, seconds, 9004, 1, &rows[n]) == 0) n++;
        if (bench_case("sheep 64 markers, walk", "sheep", "walk", 64, seconds, 9004, 1, &rows[n]) == 0) n++;
    }
    md = md_path ? fopen(md_path, "w") : stdout;
    if (!md) {
        cli_error("bench: %s: cannot write", md_path);
        return 1;
    }
    fprintf(md, "sizeof(sk_tracker_t) = %lu bytes (%.1f KiB); SK_MAX_MARKERS %u, SK_MAX_OBS %u, SK_MAX_SEGMENTS %u\n\n",
            (unsigned long)sizeof(sk_tracker_t), sizeof(sk_tracker_t) / 1024.0, SK_MAX_MARKERS, SK_MAX_OBS, SK_MAX_SEGMENTS);
    fprintf(md, "| case | frames | frames/s (median) | p50 us | p99 us | max us | labeling acc. | lambda_50 mean (m^2) | mean joint accel (m/s^2) | stack high-water (B) |\n");
    fprintf(md, "|---|---|---|---|---|---|---|---|---|---|\n");
    for (i = 0; i < n; i++) print_row(md, &rows[i]);
    if (md != stdout) fclose(md);
    if (json_path) {
        FILE *f = fopen(json_path, "w");
        json_t j;
        if (!f) {
            cli_error("bench: %s: cannot write", json_path);
            return 1;
        }
        json_init(&j, f);
        json_obj_begin(&j, NULL);
        json_int(&j, "sizeof_tracker_bytes", (long)sizeof(sk_tracker_t));
        json_arr_begin(&j, "cases");
        for (i = 0; i < n; i++) json_row(&j, &rows[i]);
        json_arr_end(&j);
        json_obj_end(&j);
        json_finish(&j);
        fclose(f);
    }
    return n > 0 ? 0 : 1;
}
