/*
 * track.c - a recording through sk_tracker_step, scored and written out.
 *
 * The labels of the input never reach the core: each frame's present points
 * are shuffled (seeded) into an anonymous cloud. Their true identities are
 * kept aside only to score the tracker afterwards.
 */
#define _POSIX_C_SOURCE 200809L
#include "shuffle.h"
#include "track.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "bvh.h"
#include "errfmt.h"
#include "json.h"
#include "jointcsv.h"
#include "posedb_build.h"
#include "skeltrack/sk_solve.h"

static sk_tracker_t g_tracker; /* large: static, as on a board */

/* Does the skeleton face where it goes? For a model with pelvis, l_hip, r_hip
 * and neck joints: over 0.2-s windows in which the pelvis travels faster
 * than 0.3 m/s across the body's up axis (pelvis -> neck), the facing
 * (l_hip - r_hip) x up against the travel: a skeleton turned round by its
 * start labels its markers as well as the right one (labeling accuracy
 * cannot see it) but walks backwards. Counts windows with |cos| > 0.3, and
 * among them those whose feet (l/r ankle -> toe, summed) point against the
 * travel: a foot turned round on its ankle fits its markers as well. */
static void track_travel_facing(const sk_model_t *m, const float *joints, const unsigned char *ok, long nf,
                                double rate, track_summary_t *s)
{
    int jp = (int)sk_model_find_joint(m, "pelvis");
    int jl = (int)sk_model_find_joint(m, "l_hip");
    int jr = (int)sk_model_find_joint(m, "r_hip");
    int jn = (int)sk_model_find_joint(m, "neck");
    int jla = (int)sk_model_find_joint(m, "l_ankle");
    int jlt = (int)sk_model_find_joint(m, "l_toe");
    int jra = (int)sk_model_find_joint(m, "r_ankle");
    int jrt = (int)sk_model_find_joint(m, "r_toe");
    int feet = jla >= 0 && jlt >= 0 && jra >= 0 && jrt >= 0;
    long w = (long)(0.1 * rate + 0.5);
    long f;
    s->travel_samples = 0;
    s->travel_backward = 0;
    s->travel_feet_backward = 0;
    if (jp < 0 || jl < 0 || jr < 0 || jn < 0 || w < 1 || !(rate > 0.0)) return;
    for (f = w; f + w < nf; f += w) {
        const float *a, *b, *c;
        double up[3], lf[3], fw[3], v[3], nu, vu, nv, nfw, d;
        int k;
        if (!ok[f - w] || !ok[f] || !ok[f + w]) continue;
        a = &joints[((f - w) * SK_MAX_JOINTS + jp) * 3];
        b = &joints[((f + w) * SK_MAX_JOINTS + jp) * 3];
        c = &joints[(f * SK_MAX_JOINTS) * 3];
        for (k = 0; k < 3; k++) {
            up[k] = c[jn * 3 + k] - c[jp * 3 + k];
            lf[k] = c[jl * 3 + k] - c[jr * 3 + k];
            v[k] = b[k] - a[k];
        }
        nu = sqrt(up[0] * up[0] + up[1] * up[1] + up[2] * up[2]);
        if (!(nu > 1e-6)) continue;
        for (k = 0; k < 3; k++) up[k] /= nu;
        vu = v[0] * up[0] + v[1] * up[1] + v[2] * up[2];
        for (k = 0; k < 3; k++) v[k] -= vu * up[k];
        fw[0] = lf[1] * up[2] - lf[2] * up[1];
        fw[1] = lf[2] * up[0] - lf[0] * up[2];
        fw[2] = lf[0] * up[1] - lf[1] * up[0];
        nv = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        nfw = sqrt(fw[0] * fw[0] + fw[1] * fw[1] + fw[2] * fw[2]);
        if (!(nv > 0.3 * (2.0 * (double)w / rate)) || !(nfw > 1e-6)) continue;
        d = (v[0] * fw[0] + v[1] * fw[1] + v[2] * fw[2]) / (nv * nfw);
        if (d > 0.3 || d < -0.3) {
            s->travel_samples++;
            if (d < -0.3) s->travel_backward++;
            if (feet) {
                double ft = 0.0;
                for (k = 0; k < 3; k++) {
                    ft += (c[jlt * 3 + k] - c[jla * 3 + k] + c[jrt * 3 + k] - c[jra * 3 + k]) * v[k];
                }
                if (ft < 0.0) s->travel_feet_backward++;
            }
        }
    }
}

void track_opts_default(track_opts_t *o)
{
    memset(o, 0, sizeof *o);
    o->init = "tpose";
    o->update = 1;
    o->init_hold = 1;
    o->size_rounds = -1;
    o->seed = 1;
    o->up = -1;
    o->up_sign = 1;
}

void track_summary_free(track_summary_t *s)
{
    eval_label_free(&s->lab);
}

static double now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e6 + (double)ts.tv_nsec * 1e-3;
}

uint32_t track_truth_targets(const sk_model_t *m, const jcsv_t *J, long row, const int *col, sk_target_t *tg,
                             sk_solve_params_t *sp)
{
    uint32_t i, n = 0;
    for (i = 0; i < m->n_joints; i++) {
        const float *a;
        if (col[i] < 0) continue;
        a = &J->xyz[((size_t)row * (size_t)J->n_joints + (size_t)col[i]) * 3];
        if (!isfinite(a[0]) || !isfinite(a[1]) || !isfinite(a[2])) continue;
        tg[n].segment = (uint32_t)m->joint[i].segment;
        tg[n].local_m = m->joint[i].local_m;
        tg[n].target_m = sk_vec3(a[0], a[1], a[2]);
        tg[n].weight = 1.0f;
        n++;
    }
    sk_solve_params_default(sp);
    sp->max_iter = SK_SOLVE_MAX_ITER;
    sp->huber_m = 0.0f;
    sp->w_limit = 0.001f;
    return n;
}

/* Fit a pose of the model (scaled to the truth's size) to one frame of truth
 * joints: the oracle start. Returns 0 / -1. */
int track_fit_truth_pose(const sk_model_t *ref, const jcsv_t *truth, long row, const int *col,
                          sk_pose_t *pose, float *height_out)
{
    static sk_solve_work_t w;
    static sk_target_t tg[SK_MAX_JOINTS];
    sk_model_t m;
    sk_pose_t rest, best_pose;
    sk_frames_t f;
    sk_vec3_t jr[SK_MAX_JOINTS];
    sk_solve_params_t sp;
    double num = 0.0, den = 0.0, best = 1e30;
    uint32_t i, n = 0;
    int k;
    sk_pose_rest(ref, &rest);
    sk_fk(ref, &rest, &f);
    sk_fk_joints(ref, &f, jr);
    /* scale from the lengths between each segment's base joint and its parent's */
    for (i = 0; i < ref->n_joints; i++) {
        int32_t s = ref->joint[i].segment;
        int32_t p;
        uint32_t q;
        if (s <= 0 || col[i] < 0 || sk_vec3_norm(ref->joint[i].local_m) > 0.0f) continue;
        p = ref->seg[s].parent;
        for (q = 0; q < ref->n_joints; q++) {
            if (ref->joint[q].segment == p && sk_vec3_norm(ref->joint[q].local_m) == 0.0f && col[q] >= 0) {
                const float *a = &truth->xyz[(row * truth->n_joints + col[i]) * 3];
                const float *b = &truth->xyz[(row * truth->n_joints + col[q]) * 3];
                if (isfinite(a[0]) && isfinite(b[0])) {
                    num += sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
                    den += sk_vec3_dist(jr[i], jr[q]);
                }
                break;
            }
        }
    }
    if (den <= 0.0) return -1;
    *height_out = (float)(ref->height_m * num / den);
    if (sk_model_scale(ref, *height_out, &m) != SK_OK) return -1;
    n = track_truth_targets(&m, truth, row, col, tg, &sp);
    if (n < 4) return -1;
    for (k = 0; k < 12; k++) {
        sk_pose_t p;
        sk_solve_info_t info;
        sk_pose_rest(&m, &p);
        p.root_m = tg[0].target_m;
        for (i = 0; i < n; i++) {
            if (tg[i].segment == 0 && sk_vec3_norm(tg[i].local_m) == 0.0f) p.root_m = tg[i].target_m;
        }
        p.q[0] = sk_quat_from_axis_angle(sk_vec3(0, 0, 1), (float)k * 0.5235988f);
        sk_solve_pose(&m, &sp, tg, n, NULL, &p, &w, &info);
        sp.max_iter = SK_SOLVE_MAX_ITER;
        if (info.cost_data < best) {
            best = info.cost_data;
            best_pose = p;
        }
    }
    *pose = best_pose;
    return 0;
}

static int is_hoof(const char *name)
{
    size_t n = strlen(name);
    return n > 5 && strcmp(name + n - 5, "_hoof") == 0;
}

/* One row of the per-frame log (--frame-log). */
typedef struct {
    uint32_t flags;
    int status;
    uint16_t n_obs, n_labeled, n_ghosts, n_markers;
    unsigned char pose_valid;
    float cost, lambda50;
} frame_log_t;

/* --frame-log: frame,time_s,status,flags,pose_valid,n_obs,n_labeled,n_ghosts,
 * n_markers,cost_m2,lambda50_m2 (cost and lambda empty without a pose). No
 * timing column, so the file is the same on every run. */
static int write_frame_log(const char *path, const frame_log_t *fl, long nf, double rate_hz, char *err, size_t errlen)
{
    FILE *f = fopen(path, "w");
    long i;
    if (!f) {
        sim_err(err, errlen, "%s: cannot open for writing", path);
        return -1;
    }
    fputs("frame,time_s,status,flags,pose_valid,n_obs,n_labeled,n_ghosts,n_markers,cost_m2,lambda50_m2\n", f);
    for (i = 0; i < nf; i++) {
        const frame_log_t *r = &fl[i];
        fprintf(f, "%ld,%.6f,%d,%u,%d,%u,%u,%u,%u,", i, (double)i / rate_hz, r->status, (unsigned)r->flags, r->pose_valid,
                (unsigned)r->n_obs, (unsigned)r->n_labeled, (unsigned)r->n_ghosts, (unsigned)r->n_markers);
        if (r->pose_valid) {
            fprintf(f, "%.6g,%.6g\n", (double)r->cost, (double)r->lambda50);
        } else {
            fputs(",\n", f);
        }
    }
    {
        int bad = ferror(f) != 0;
        if (fclose(f) != 0) bad = 1;
        if (bad) {
            sim_err(err, errlen, "%s: write failed", path);
            return -1;
        }
    }
    return 0;
}

static int write_report(const char *path, const track_opts_t *o, const track_summary_t *s, const sk_model_t *m)
{
    FILE *f = fopen(path, "w");
    json_t j;
    int rc;
    if (!f) return -1;
    json_init(&j, f);
    json_obj_begin(&j, NULL);
    json_str(&j, "input", o->in);
    json_str(&j, "model", m->name);
    json_int(&j, "frames", s->frames);
    json_num(&j, "rate_hz", s->rate_hz);
    json_bool(&j, "update", o->update);
    json_obj_begin(&j, "init");
    json_str(&j, "method", o->init);
    json_int(&j, "frame", s->init_frame);
    json_num(&j, "time_ms", s->init_ms);
    json_num(&j, "height_m", s->init_height_m);
    json_num(&j, "girth", s->init_girth);
    json_num(&j, "final_height_m", s->final_height_m);
    json_num(&j, "length_scale", s->length_scale);
    json_obj_end(&j);
    json_obj_begin(&j, "labeling");
    json_bool(&j, "scored", s->labels_meaningful);
    json_num(&j, "accuracy", s->lab.accuracy);
    json_int(&j, "swaps", s->lab.swaps);
    json_num(&j, "labeled_fraction", s->lab.labeled_fraction);
    json_int(&j, "ghosts_rejected", s->lab.ghost_rejected);
    json_int(&j, "ghosts_labeled_as_marker", s->lab.ghost_as_marker);
    json_int(&j, "true_markers", s->lab.n_true);
    json_int(&j, "tracker_markers", s->n_markers);
    json_obj_end(&j);
    json_obj_begin(&j, "joints");
    if (s->joint_frames > 0) {
        json_num(&j, "mean_error_m", s->joint_mean_m);
        json_num(&j, "p95_error_m", s->joint_p95_m);
        if (s->hoof_mean_m >= 0.0) json_num(&j, "hoof_mean_error_m", s->hoof_mean_m);
        json_int(&j, "frames_scored", s->joint_frames);
    } else {
        json_null(&j, "mean_error_m");
        json_null(&j, "p95_error_m");
    }
    json_obj_end(&j);
    json_obj_begin(&j, "lambda_50");
    json_num(&j, "mean", s->lambda_mean);
    json_num(&j, "max", s->lambda_max);
    json_obj_end(&j);
    json_obj_begin(&j, "smoothness");
    json_num(&j, "mean_joint_accel_mps2", s->accel_mean);
    json_obj_end(&j);
    json_obj_begin(&j, "travel");
    json_num(&j, "windows", (double)s->travel_samples);
    json_num(&j, "facing_backward", (double)s->travel_backward);
    json_num(&j, "feet_backward", (double)s->travel_feet_backward);
    json_obj_end(&j);
    json_obj_begin(&j, "timing");
    json_num(&j, "frames_per_s", s->fps_median);
    json_num(&j, "mean_us", s->mean_us);
    json_num(&j, "p50_us", s->p50_us);
    json_num(&j, "p99_us", s->p99_us);
    json_num(&j, "max_us", s->max_us);
    json_obj_end(&j);
    json_obj_begin(&j, "memory");
    json_int(&j, "sizeof_tracker_bytes", (long)sizeof(sk_tracker_t));
    json_obj_end(&j);
    json_obj_begin(&j, "events");
    json_int(&j, "frames_with_pose", s->frames_with_pose);
    json_int(&j, "lost", s->counters.lost_events);
    json_int(&j, "inits", s->counters.inits);
    json_int(&j, "bad_frames", s->counters.bad_frames);
    json_int(&j, "nonfinite_points", s->counters.nonfinite_obs);
    json_int(&j, "duplicate_points", s->counters.duplicate_obs);
    json_int(&j, "new_markers", s->counters.new_markers);
    json_int(&j, "segment_changes", s->counters.segment_changes);
    json_int(&j, "outliers_dropped", s->counters.outliers_dropped);
    json_int(&j, "swaps_fixed", s->counters.swaps_fixed);
    json_int(&j, "labels_moved", s->counters.labels_moved);
    json_int(&j, "labels_exchanged", s->counters.labels_exchanged);
    json_int(&j, "labels_claimed", s->counters.labels_claimed);
    json_int(&j, "ids_kept", s->counters.ids_kept);
    json_int(&j, "labels_released", s->counters.labels_released);
    json_int(&j, "reacquired", s->counters.reacquired);
    json_int(&j, "limbs_reacquired", s->counters.limbs_reacquired);
    json_int(&j, "limb_searches", s->counters.limb_searches);
    json_int(&j, "innovations_rejected", s->counters.innovations_rejected);
    json_int(&j, "cloud_shifts_followed", s->counters.shifts);
    json_int(&j, "segment_shifts", s->counters.segment_shifts);
    json_int(&j, "capacity_frames", s->counters.capacity_frames);
    json_int(&j, "time_frames", s->counters.time_frames);
    json_int(&j, "empty_frames", s->counters.empty_frames);
    json_int(&j, "solver_capped", s->counters.solver_noconv);
    json_obj_end(&j);
    json_obj_end(&j);
    rc = json_finish(&j);
    if (fclose(f) != 0) rc = -1;
    return rc;
}

int track_run(const sk_model_t *model, const track_opts_t *o, track_summary_t *s, char *err, size_t errlen)
{
    sk_tracker_t *t = &g_tracker;
    rec_t rec, extra;
    jcsv_t truth;
    sk_params_t prm;
    sk_result_t *res = NULL;
    int have_truth = 0, have_extra = 0, rc = -1;
    int *true_idx = NULL, *order = NULL, *truth_col = NULL, *rec_marker_index = NULL;
    float *xyz = NULL;
    double *step_us = NULL, *jerr = NULL;
    sk_pose_t *poses = NULL;
    unsigned char *pose_ok = NULL;
    float *joints = NULL;
    frame_log_t *flog = NULL;
    uint8_t *pdb_buf = NULL; /* the pose database, alive while the tracker runs */
    size_t pdb_len = 0;
    rec_t lab;
    long f, nf;
    int n_true = 0, p, cap;
    uint64_t rng = o->seed * 0x9E3779B97F4A7C15ULL + 1;
    double sum_us = 0.0, jsum = 0.0, hsum = 0.0, lsum = 0.0, asum = 0.0;
    long jn = 0, hn = 0, ln = 0, an = 0;
    char e2[256];
    int up = o->up, sign = o->up_sign;

    memset(s, 0, sizeof *s);
    memset(&rec, 0, sizeof rec);
    memset(&extra, 0, sizeof extra);
    memset(&truth, 0, sizeof truth);
    memset(&lab, 0, sizeof lab);
    s->init_frame = -1;
    s->joint_mean_m = s->joint_p95_m = s->hoof_mean_m = -1.0;

    if (rec_read_any(o->in, &rec, e2, sizeof e2) != 0) {
        sim_err_path(err, errlen, o->in, e2);
        return -1;
    }
    if (up < 0) {
        up = rec_detect_up(&rec, &sign);
        if (up < 0) { up = 2; sign = 1; }
    }
    rec_make_z_up(&rec, up, sign);
    if (o->in_extra) {
        if (rec_read_any(o->in_extra, &extra, e2, sizeof e2) != 0) {
            sim_err_path(err, errlen, o->in_extra, e2);
            goto done;
        }
        rec_make_z_up(&extra, up, sign);
        have_extra = 1;
    }
    nf = rec.n_frames;
    if (o->max_frames > 0 && o->max_frames < nf) nf = o->max_frames;
    s->frames = nf;
    s->rate_hz = rec.rate_hz;
    if (!(rec.rate_hz > 0.0)) {
        snprintf(err, errlen, "%s: no frame rate", o->in);
        goto done;
    }
    /* true identities: marker points in file order; unlabeled points are ghosts */
    rec_marker_index = malloc(sizeof(int) * (size_t)(rec.n_points > 0 ? rec.n_points : 1));
    if (!rec_marker_index) goto oom;
    for (p = 0; p < rec.n_points; p++) {
        rec_marker_index[p] = rec.points[p].kind == REC_MARKER ? n_true++ : -1;
    }
    s->labels_meaningful = n_true > 0;
    cap = rec.n_points + (have_extra ? extra.n_points : 0);
    true_idx = malloc(sizeof(int) * (size_t)(cap + 1));
    order = malloc(sizeof(int) * (size_t)(cap + 1));
    xyz = malloc(sizeof(float) * 3 * (size_t)(cap + 1));
    res = malloc(sizeof *res);
    step_us = malloc(sizeof(double) * (size_t)(nf + 1));
    jerr = malloc(sizeof(double) * (size_t)(nf + 1));
    poses = malloc(sizeof(sk_pose_t) * (size_t)(nf + 1));
    pose_ok = calloc((size_t)(nf + 1), 1);
    joints = malloc(sizeof(float) * 3 * SK_MAX_JOINTS * (size_t)(nf + 1));
    if (o->frame_log) flog = calloc((size_t)(nf + 1), sizeof *flog);
    if (!true_idx || !order || !xyz || !res || !step_us || !jerr || !poses || !pose_ok || !joints) goto oom;
    if (o->frame_log && !flog) goto oom;
    if (eval_label_init(&s->lab, n_true, SK_MAX_MARKERS, nf) != 0) goto oom;
    if (rec_alloc(&lab, SK_MAX_MARKERS + SK_MAX_OBS, nf) != 0) goto oom;
    lab.rate_hz = rec.rate_hz;
    snprintf(lab.units, sizeof lab.units, "m");

    if (o->truth) {
        if (jcsv_read(o->truth, &truth, e2, sizeof e2) != 0) {
            sim_err_path(err, errlen, o->truth, e2);
            goto done;
        }
        have_truth = 1;
        truth_col = malloc(sizeof(int) * SK_MAX_JOINTS);
        if (!truth_col) goto oom;
        for (p = 0; p < (int)model->n_joints; p++) truth_col[p] = jcsv_find(&truth, model->joint[p].name);
    }

    sk_params_default(&prm);
    prm.update = o->update != 0;
    prm.init_hold = o->init_hold != 0;
    prm.height_m = (float)o->height_m;
    prm.length_scale = (float)o->length_scale;
    if (o->size_rounds >= 0) prm.size_rounds = (uint32_t)o->size_rounds;
    if (strcmp(o->init, "tpose") == 0) prm.init_method = SK_INIT_TPOSE;
    else if (strcmp(o->init, "kmeans") == 0) prm.init_method = SK_INIT_KMEANS;
    else if (strcmp(o->init, "posedb") == 0) {
        prm.init_method = SK_INIT_POSEDB;
        if (o->posedb_window > 0) prm.init_window = (uint32_t)o->posedb_window;
    }
    else if (strcmp(o->init, "oracle") == 0) {
        prm.init_method = SK_INIT_EXTERNAL;
        /* the truth's height is exact: nothing to refine unless asked */
        if (o->size_rounds < 0) prm.size_rounds = 0U;
    }
    else {
        snprintf(err, errlen, "unknown --init '%s' (tpose, kmeans, posedb or oracle)", o->init);
        goto done;
    }
    if (prm.init_method == SK_INIT_EXTERNAL && !have_truth) {
        snprintf(err, errlen, "--init oracle needs --truth TRUTH.csv");
        goto done;
    }
    if (sk_tracker_init(t, &prm, model) != SK_OK) {
        snprintf(err, errlen, "the model does not validate");
        goto done;
    }
    /* the pose-database start reads one (its default when none is given); any
     * other start takes one given, for the limb search (docs/algorithms.md 3.1b) */
    if ((prm.init_method == SK_INIT_POSEDB) || o->posedb) {
        char dflt[1024];
        const char *path = o->posedb;
        sk_status_t pst;
        if (!path) {
            posedb_default_path(model->name, dflt, sizeof dflt);
            path = dflt;
        }
        if (posedb_load_file(path, &pdb_buf, &pdb_len, e2, sizeof e2) != 0) {
            snprintf(err, errlen, "%s (make posedb builds the default databases)", e2);
            goto done;
        }
        pst = sk_tracker_set_posedb(t, pdb_buf, pdb_len);
        if (pst != SK_OK) {
            snprintf(err, errlen, "%s: %s", path,
                     pst == SK_E_DIM ? "the pose database is for another model" : "not a valid pose database");
            goto done;
        }
    }
    if (prm.init_method == SK_INIT_EXTERNAL) {
        sk_pose_t pose;
        float h;
        if (truth.n_frames < 1 || track_fit_truth_pose(model, &truth, 0, truth_col, &pose, &h) != 0 ||
            sk_tracker_set_pose(t, &pose, h) != SK_OK) {
            snprintf(err, errlen, "%s: cannot fit the model to the first truth frame", o->truth);
            goto done;
        }
    }

    for (f = 0; f < nf; f++) {
        sk_frame_t fr;
        int n = 0, i, counted;
        double t0, t1;
        sk_status_t st;
        for (p = 0; p < rec.n_points; p++) {
            if (rec.points[p].kind == REC_MODEL || !rec_present(&rec, f, p)) continue;
            order[n] = p;
            n++;
        }
        if (have_extra && f < extra.n_frames) {
            for (p = 0; p < extra.n_points; p++) {
                if (!rec_present(&extra, f, p)) continue;
                order[n] = rec.n_points + p;
                n++;
            }
        }
        /* shuffle: the core must not see the file's order */
        sim_shuffle(order, n, &rng);
        for (i = 0; i < n; i++) {
            const float *src = order[i] < rec.n_points ? rec_at_c(&rec, f, order[i]) : rec_at_c(&extra, f, order[i] - rec.n_points);
            memcpy(&xyz[3 * i], src, 3 * sizeof(float));
            true_idx[i] = order[i] < rec.n_points ? rec_marker_index[order[i]] : -1;
        }
        fr.t_us = rec.time_s ? (int64_t)llround(rec.time_s[f] * 1e6) : (int64_t)llround((double)f * 1e6 / rec.rate_hz);
        if (rec.time_s && f > 0 && fr.t_us <= (int64_t)llround(rec.time_s[f - 1] * 1e6)) {
            fr.t_us = (int64_t)llround((double)f * 1e6 / rec.rate_hz);
        }
        fr.n_obs = (uint32_t)n;
        fr.xyz = xyz;
        t0 = now_us();
        st = sk_tracker_step(t, &fr, res);
        t1 = now_us();
        step_us[f] = t1 - t0;
        sum_us += t1 - t0;
        if ((res->flags & SK_RF_INIT) && s->init_frame < 0) {
            s->init_frame = f;
            s->init_ms = (t1 - t0) * 1e-3;
            s->init_height_m = (double)t->model.height_m;
            s->init_girth = (t->params.init_method == SK_INIT_POSEDB) ? (double)t->pdb.stats.girth : 1.0;
        }
        if (t->initialized != 0U) {
            s->final_height_m = (double)t->model.height_m;
            s->length_scale = (double)t->params.length_scale;
        }
        counted = s->init_frame >= 0;
        {
            int ghost_slot = 0;
            for (i = 0; i < n && i < (int)res->n_obs; i++) {
                int l = res->label[i];
                eval_label_add(&s->lab, f, true_idx[i], l, counted);
                if (l >= 0 && l < (int)SK_MAX_MARKERS) {
                    memcpy(rec_at(&lab, f, l), &xyz[3 * i], 3 * sizeof(float));
                } else if (ghost_slot < (int)SK_MAX_OBS) {
                    memcpy(rec_at(&lab, f, SK_MAX_MARKERS + ghost_slot), &xyz[3 * i], 3 * sizeof(float));
                    ghost_slot++;
                }
            }
        }
        if ((int)res->n_markers > s->n_markers) {
            s->n_markers = (int)res->n_markers;
            for (i = 0; i < (int)res->n_markers; i++) {
                snprintf(lab.points[i].label, REC_LABEL_LEN, "M%02d_%s", i, t->model.seg[res->marker_segment[i]].name);
            }
        }
        pose_ok[f] = res->pose_valid ? 1 : 0;
        if (flog) {
            flog[f].flags = res->flags;
            flog[f].status = (int)st;
            flog[f].n_obs = (uint16_t)res->n_obs;
            flog[f].n_labeled = (uint16_t)res->n_labeled;
            flog[f].n_ghosts = (uint16_t)res->n_ghosts;
            flog[f].n_markers = (uint16_t)res->n_markers;
            flog[f].pose_valid = pose_ok[f];
            flog[f].cost = res->cost;
            flog[f].lambda50 = res->lambda50;
        }
        if (res->pose_valid) {
            s->frames_with_pose++;
            poses[f] = res->pose;
            for (i = 0; i < (int)model->n_joints; i++) {
                joints[(f * SK_MAX_JOINTS + i) * 3 + 0] = res->joints_m[i].x;
                joints[(f * SK_MAX_JOINTS + i) * 3 + 1] = res->joints_m[i].y;
                joints[(f * SK_MAX_JOINTS + i) * 3 + 2] = res->joints_m[i].z;
            }
            if (res->lambda50 > 0.0f) {
                lsum += res->lambda50;
                ln++;
                if (res->lambda50 > s->lambda_max) s->lambda_max = res->lambda50;
            }
        }
        if (st == SK_E_LOST) s->lost_events++;
        if (have_truth && res->pose_valid && f < truth.n_frames && s->init_frame >= 0 &&
            (double)(f - s->init_frame) / rec.rate_hz >= 1.0) {
            double e = 0.0, he = 0.0;
            int ne = 0, nh = 0;
            for (i = 0; i < (int)model->n_joints; i++) {
                const float *a;
                if (truth_col[i] < 0) continue;
                a = &truth.xyz[(f * truth.n_joints + truth_col[i]) * 3];
                if (!isfinite(a[0])) continue;
                {
                    double d = sk_vec3_dist(res->joints_m[i], sk_vec3(a[0], a[1], a[2]));
                    e += d;
                    ne++;
                    if (is_hoof(model->joint[i].name)) { he += d; nh++; }
                }
            }
            if (ne > 0) {
                jerr[jn] = e / ne;
                jsum += e / ne;
                jn++;
            }
            if (nh > 0) { hsum += he / nh; hn++; }
        }
        if (!o->quiet && isatty(2) && (f % 1000) == 0) {
            fprintf(stderr, "\rtracking %ld/%ld", f, nf);
        }
    }
    if (!o->quiet && isatty(2)) fprintf(stderr, "\r%40s\r", "");
    /* smoothness: second differences of joints over runs of valid poses */
    for (f = 1; f + 1 < nf; f++) {
        int i;
        double dt = 1.0 / rec.rate_hz;
        if (!pose_ok[f - 1] || !pose_ok[f] || !pose_ok[f + 1]) continue;
        for (i = 0; i < (int)model->n_joints; i++) {
            double a2 = 0.0;
            int k;
            for (k = 0; k < 3; k++) {
                double d = joints[((f + 1) * SK_MAX_JOINTS + i) * 3 + k] - 2.0 * joints[(f * SK_MAX_JOINTS + i) * 3 + k] +
                           joints[((f - 1) * SK_MAX_JOINTS + i) * 3 + k];
                a2 += d * d;
            }
            asum += sqrt(a2) / (dt * dt);
            an++;
        }
    }
    s->accel_mean = an ? asum / an : 0.0;
    track_travel_facing(model, joints, pose_ok, nf, rec.rate_hz, s);
    s->lambda_mean = ln ? lsum / ln : 0.0;
    s->joint_frames = jn;
    if (jn > 0) {
        s->joint_mean_m = jsum / jn;
        s->joint_p95_m = eval_percentile(jerr, jn, 95.0);
    }
    if (hn > 0) s->hoof_mean_m = hsum / hn;
    s->p50_us = eval_percentile(step_us, nf, 50.0);
    s->p99_us = eval_percentile(step_us, nf, 99.0);
    s->max_us = eval_percentile(step_us, nf, 100.0);
    s->mean_us = nf ? sum_us / nf : 0.0;
    s->fps_median = s->p50_us > 0 ? 1e6 / s->p50_us : 0.0;
    s->counters = t->count;
    if (eval_label_finish(&s->lab) != 0) goto oom;

    /* outputs */
    if (o->joints) {
        jcsv_writer_t w;
        const char *names[SK_MAX_JOINTS];
        float nanv[3 * SK_MAX_JOINTS];
        int i;
        for (i = 0; i < (int)model->n_joints; i++) names[i] = model->joint[i].name;
        for (i = 0; i < 3 * (int)SK_MAX_JOINTS; i++) nanv[i] = NAN;
        if (jcsv_open(&w, o->joints, names, (int)model->n_joints, e2, sizeof e2) != 0) {
            snprintf(err, errlen, "%s", e2);
            goto done;
        }
        for (f = 0; f < nf; f++) {
            jcsv_row(&w, f, (double)f / rec.rate_hz, pose_ok[f] ? &joints[f * SK_MAX_JOINTS * 3] : nanv);
        }
        if (jcsv_close(&w) != 0) {
            snprintf(err, errlen, "%s: write failed", o->joints);
            goto done;
        }
    }
    if (o->bvh) {
        bvh_writer_t w;
        if (bvh_open(&w, o->bvh, &t->model, rec.rate_hz, e2, sizeof e2) != 0) {
            snprintf(err, errlen, "%s", e2);
            goto done;
        }
        for (f = 0; f < nf; f++) bvh_frame(&w, pose_ok[f] ? &poses[f] : NULL);
        if (bvh_close(&w) != 0) {
            snprintf(err, errlen, "%s: write failed", o->bvh);
            goto done;
        }
    }
    if (o->out) {
        /* compact: tracker markers, then as many ghost slots as were used */
        int used_ghosts = 0, q;
        rec_t outr;
        for (q = 0; q < (int)SK_MAX_OBS; q++) {
            for (f = 0; f < nf; f++) {
                if (rec_present(&lab, f, SK_MAX_MARKERS + q)) { used_ghosts = q + 1; break; }
            }
        }
        if (rec_alloc(&outr, s->n_markers + used_ghosts, nf) != 0) goto oom;
        outr.rate_hz = rec.rate_hz;
        for (q = 0; q < s->n_markers + used_ghosts; q++) {
            int src = q < s->n_markers ? q : (int)SK_MAX_MARKERS + (q - s->n_markers);
            if (q < s->n_markers) {
                snprintf(outr.points[q].label, REC_LABEL_LEN, "%s", lab.points[q].label);
                outr.points[q].kind = REC_MARKER;
            } else {
                snprintf(outr.points[q].label, REC_LABEL_LEN, "*%d", q - s->n_markers);
                outr.points[q].kind = REC_UNLABELED;
            }
            for (f = 0; f < nf; f++) memcpy(rec_at(&outr, f, q), rec_at_c(&lab, f, src), 3 * sizeof(float));
        }
        if (rec_write_any(o->out, &outr, e2, sizeof e2) != 0) {
            rec_free(&outr);
            snprintf(err, errlen, "%s", e2);
            goto done;
        }
        rec_free(&outr);
    }
    if (flog && write_frame_log(o->frame_log, flog, nf, rec.rate_hz, err, errlen) != 0) goto done;
    if (o->report && write_report(o->report, o, s, &t->model) != 0) {
        snprintf(err, errlen, "%s: cannot write", o->report);
        goto done;
    }
    rc = 0;
    goto done;
oom:
    snprintf(err, errlen, "out of memory");
done:
    rec_free(&rec);
    rec_free(&extra);
    rec_free(&lab);
    if (have_truth) jcsv_free(&truth);
    free(true_idx);
    free(order);
    free(xyz);
    free(res);
    free(step_us);
    free(jerr);
    free(poses);
    free(pose_ok);
    free(joints);
    free(flog);
    free(pdb_buf);
    free(truth_col);
    free(rec_marker_index);
    return rc;
}
