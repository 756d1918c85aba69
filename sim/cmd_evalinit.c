/*
 * cmd_evalinit.c - `skeltrack eval-init`: an initialization method alone on
 * every N-th frame of a recording (a fresh tracker per frame, the frame's
 * present points shuffled as `track` does), scored against truth joints.
 *
 * The measure is the paper's: for the sheep (a model with *_hoof joints) the
 * mean distance of the four hoof joints to the truth (Table II); for other
 * models the mean distance over all joints (Table I). A frame where the
 * method declines counts as failed (and under no threshold).
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "shuffle.h"
#include "cli.h"
#include "errfmt.h"
#include "eval.h"
#include "jointcsv.h"
#include "json.h"
#include "modelfile.h"
#include "posedb_build.h"
#include "rec.h"
#include "skeltrack/sk_tracker.h"

static sk_tracker_t g_t;
static sk_result_t g_res;

#define EI_NT 4
static const double ei_thr[EI_NT] = {0.03, 0.05, 0.07, 0.10};
/* the pose-database start is scored as the paper's Table I: 5/7/10/15 cm */
static const double ei_thr_posedb[EI_NT] = {0.05, 0.07, 0.10, 0.15};

static void usage(FILE *f)
{
    fprintf(f,
            "usage: skeltrack eval-init --model M --method kmeans|tpose|posedb [--posedb DB] [--window N] --in REC --truth TRUTH.csv\n"
            "                           [--every N] [--max-frames N] [--seed N] [--report REPORT.json] [--quiet]\n"
            "                           [--per-frame]   (a line per evaluated frame, hoof errors)\n"
            "                           [--candidates]  (posedb: also the start's ICP candidates, each against the truth)\n"
            "                           [--frames F,F,...]   (exactly these frames, instead of every N-th)\n"
            "                           [--index DB.csv --exclude-source NAME [--exclude-s W]]   (Table I protocol:\n"
            "                           per test frame at time t the database without NAME's poses within t +- W s,\n"
            "                           W default 2; the index is `posedb build --index`, NAME e.g. synth:walk:750)\n"
            "                           [--up auto|x|y|z|-x|-y|-z]   (up axis of the recording; auto detects it)\n"
            "Runs the initialization alone on every N-th frame (fresh tracker, shuffled points) and\n"
            "prints the Table II row: frames whose initial skeleton is within 3/5/7/10 cm of the truth\n"
            "(mean of the four hoof joints for the sheep, of all joints otherwise); failed = declined.\n");
}

/* The host-side index of a database (posedb build --index): per pose whether
 * it comes from the excluded source, and its time there. */
typedef struct {
    long n;
    unsigned char *self;
    float *t;
} ei_index_t;

static int index_read(const char *path, const char *source, ei_index_t *ix, char *err, size_t errlen)
{
    FILE *f = fopen(path, "r");
    char line[512];
    long cap = 0;
    memset(ix, 0, sizeof *ix);
    if (!f) {
        snprintf(err, errlen, "%s: cannot open", path);
        return -1;
    }
    if (!fgets(line, sizeof line, f) || strncmp(line, "pose,source,t_s", 15) != 0) {
        fclose(f);
        snprintf(err, errlen, "%s: not a pose-database index (header pose,source,t_s)", path);
        return -1;
    }
    while (fgets(line, sizeof line, f)) {
        char *c1 = strchr(line, ','), *c2;
        long k;
        if (!c1) continue;
        c2 = strrchr(line, ',');
        if (c2 == c1) continue;
        k = strtol(line, NULL, 10);
        if (k != ix->n) {
            fclose(f);
            snprintf(err, errlen, "%s: pose %ld out of order", path, k);
            return -1;
        }
        if (ix->n == cap) {
            long nc = cap ? cap * 2 : 65536;
            unsigned char *ns = realloc(ix->self, (size_t)nc);
            float *nt;
            if (!ns) { fclose(f); snprintf(err, errlen, "out of memory"); return -1; }
            ix->self = ns;
            nt = realloc(ix->t, (size_t)nc * sizeof(float));
            if (!nt) { fclose(f); snprintf(err, errlen, "out of memory"); return -1; }
            ix->t = nt;
            cap = nc;
        }
        *c2 = 0;
        ix->self[ix->n] = (unsigned char)(strcmp(c1 + 1, source) == 0);
        ix->t[ix->n] = strtof(c2 + 1, NULL);
        ix->n++;
    }
    fclose(f);
    return 0;
}

static void put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

/* The database without the excluded source's poses within +-w s of t: the
 * records copied into out (as large as the full database), the header's pose
 * count and checksums rewritten. Returns the size, 0 when nothing is left. */
static size_t db_exclude(const uint8_t *full, const ei_index_t *ix, uint32_t rec_bytes, double t, double w,
                         uint8_t *out, long *n_out)
{
    long i, n = 0;
    for (i = 0; i < ix->n; i++) {
        if (ix->self[i] && fabs((double)ix->t[i] - t) <= w) continue;
        memcpy(out + SK_POSEDB_HEADER_BYTES + (size_t)n * rec_bytes,
               full + SK_POSEDB_HEADER_BYTES + (size_t)i * rec_bytes, rec_bytes);
        n++;
    }
    *n_out = ix->n - n;
    if (n == 0) return 0;
    memcpy(out, full, SK_POSEDB_HEADER_BYTES);
    put_u32(out + 40, (uint32_t)n);
    put_u32(out + 56, sk_posedb_crc32(0U, out + SK_POSEDB_HEADER_BYTES, (size_t)n * rec_bytes));
    put_u32(out + 60, sk_posedb_crc32(0U, out, 60));
    return SK_POSEDB_HEADER_BYTES + (size_t)n * rec_bytes;
}

static int in_list(const long *v, int n, long f)
{
    int i;
    for (i = 0; i < n; i++) {
        if (v[i] == f) return 1;
    }
    return 0;
}

static double now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e6 + (double)ts.tv_nsec * 1e-3;
}

static int is_hoof(const char *name)
{
    size_t n = strlen(name);
    return n > 5 && strcmp(name + n - 5, "_hoof") == 0;
}

int cmd_evalinit(int argc, char **argv)
{
    static sk_model_t model;
    const char *model_name = NULL, *method = NULL, *in = NULL, *truth_path = NULL, *report = NULL;
    long every = 1, max_frames = 0, f, nf, n_eval = 0, n_failed = 0;
    long within[EI_NT] = {0, 0, 0, 0};
    uint64_t seed = 1, rng;
    int quiet = 0, per_frame = 0, i, p, rc = 1, feet = 0, n_use = 0;
    int up_axis = -1, up_sign = 1;
    int col[SK_MAX_JOINTS], use[SK_MAX_JOINTS];
    rec_t rec;
    jcsv_t truth;
    sk_params_t prm;
    char err[512];
    float *xyz = NULL;
    int *order = NULL;
    double *times = NULL, *errs = NULL;
    double esum = 0.0;
    long en = 0;
    const char *posedb_path = NULL;
    const double *thr = ei_thr;
    uint8_t *pdb_buf = NULL;
    size_t pdb_len = 0;
    sk_posedb_stats_t pdb_sum;
    long pdb_window = 0;
    double pdb_pre_ms = 0.0;
    const char *index_path = NULL, *excl_src = NULL;
    double excl_w = 2.0;
    ei_index_t ix;
    uint8_t *pdb_full = NULL;
    uint32_t pdb_rec_bytes = 0;
    static long frame_list[4096];
    int n_frame_list = 0;
    int show_cand = 0;

    memset(&rec, 0, sizeof rec);
    memset(&truth, 0, sizeof truth);
    memset(&ix, 0, sizeof ix);
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = (i + 1 < argc) ? argv[i + 1] : NULL;
        int needv = strcmp(a, "--help") && strcmp(a, "-h") && strcmp(a, "--quiet") && strcmp(a, "--per-frame") &&
                    strcmp(a, "--candidates");
        if (needv && !v) {
            cli_error("eval-init: %s needs a value", a);
            return 2;
        }
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return 0; }
        else if (!strcmp(a, "--quiet")) { quiet = 1; continue; }
        else if (!strcmp(a, "--per-frame")) { per_frame = 1; continue; }
        else if (!strcmp(a, "--candidates")) { per_frame = 1; show_cand = 1; continue; }
        else if (!strcmp(a, "--up")) {
            const char *u = v;
            up_sign = 1;
            if (!strcmp(u, "auto")) up_axis = -1;
            else {
                if (u[0] == '-' || u[0] == '+') { up_sign = u[0] == '-' ? -1 : 1; u++; }
                if (u[0] < 'x' || u[0] > 'z' || u[1] != '\0') { cli_error("eval-init: bad --up '%s'", v); return 2; }
                up_axis = u[0] - 'x';
            }
        }
        else if (!strcmp(a, "--model")) model_name = v;
        else if (!strcmp(a, "--method")) method = v;
        else if (!strcmp(a, "--in")) in = v;
        else if (!strcmp(a, "--truth")) truth_path = v;
        else if (!strcmp(a, "--report")) report = v;
        else if (!strcmp(a, "--posedb")) posedb_path = v;
        else if (!strcmp(a, "--index")) index_path = v;
        else if (!strcmp(a, "--exclude-source")) excl_src = v;
        else if (!strcmp(a, "--exclude-s")) {
            char *e;
            excl_w = strtod(v, &e);
            if (*e || !(excl_w >= 0.0 && excl_w <= 1e6)) { cli_error("eval-init: bad --exclude-s '%s' (seconds >= 0)", v); return 2; }
        }
        else if (!strcmp(a, "--frames")) {
            const char *q = v;
            n_frame_list = 0;
            while (*q) {
                char *e;
                long fv = strtol(q, &e, 10);
                if (e == q || fv < 0 || n_frame_list >= (int)(sizeof frame_list / sizeof frame_list[0])) {
                    cli_error("eval-init: bad --frames '%s' (F,F,... frame numbers >= 0, at most 4096)", v);
                    return 2;
                }
                frame_list[n_frame_list++] = fv;
                q = *e == ',' ? e + 1 : e;
                if (*e && *e != ',') { cli_error("eval-init: bad --frames '%s'", v); return 2; }
            }
        }
        else if (!strcmp(a, "--window")) {
            if (sim_parse_long(v, 1, SK_INIT_WINDOW, &pdb_window) != 0) { cli_error("eval-init: bad --window '%s' (1..%u)", v, SK_INIT_WINDOW); return 2; }
        }
        else if (!strcmp(a, "--every")) {
            if (sim_parse_long(v, 1, 1000000000L, &every) != 0) { cli_error("eval-init: bad --every '%s' (a whole number >= 1)", v); return 2; }
        } else if (!strcmp(a, "--max-frames")) {
            if (sim_parse_long(v, 1, 1000000000L, &max_frames) != 0) { cli_error("eval-init: bad --max-frames '%s' (a whole number >= 1)", v); return 2; }
        } else if (!strcmp(a, "--seed")) {
            unsigned long long sv;
            if (sim_parse_u64(v, &sv) != 0) { cli_error("eval-init: bad --seed '%s' (a whole number)", v); return 2; }
            seed = (uint64_t)sv;
        }
        else { cli_error("eval-init: unknown option '%s' (try --help)", a); return 2; }
        i++;
    }
    if (!model_name || !method || !in || !truth_path) {
        cli_error("eval-init: --model, --method, --in and --truth are required (try --help)");
        return 2;
    }
    if (every < 1) {
        cli_error("eval-init: --every must be >= 1");
        return 2;
    }
    sk_params_default(&prm);
    if (!strcmp(method, "kmeans")) prm.init_method = SK_INIT_KMEANS;
    else if (!strcmp(method, "tpose")) prm.init_method = SK_INIT_TPOSE;
    else if (!strcmp(method, "posedb")) {
        prm.init_method = SK_INIT_POSEDB;
        thr = ei_thr_posedb;
        if (pdb_window > 0) prm.init_window = (uint32_t)pdb_window;
    } else {
        cli_error("eval-init: unknown --method '%s' (kmeans, tpose)", method);
        return 2;
    }
    if (model_load_any(model_name, &model, err, sizeof err) != 0) {
        cli_error("%s: %s", model_name, sim_reason(model_name, err, "cannot load the model"));
        return 1;
    }
    memset(&pdb_sum, 0, sizeof pdb_sum);
    if (prm.init_method == SK_INIT_POSEDB) {
        char dflt[1024];
        if (!posedb_path) {
            posedb_default_path(model.name, dflt, sizeof dflt);
            posedb_path = dflt;
        }
        if (posedb_load_file(posedb_path, &pdb_buf, &pdb_len, err, sizeof err) != 0) {
            cli_error("%s (make posedb builds the default databases)", err);
            return 1;
        }
        if (sk_tracker_init(&g_t, &prm, &model) != SK_OK || sk_tracker_set_posedb(&g_t, pdb_buf, pdb_len) != SK_OK) {
            cli_error("%s: not a valid pose database for model %s", posedb_path, model.name);
            free(pdb_buf);
            return 1;
        }
        if ((index_path != NULL) != (excl_src != NULL)) {
            cli_error("eval-init: --index and --exclude-source go together");
            free(pdb_buf);
            return 2;
        }
        if (index_path) {
            if (index_read(index_path, excl_src, &ix, err, sizeof err) != 0) {
                cli_error("%s", err);
                free(pdb_buf);
                return 1;
            }
            if (ix.n != (long)g_t.pdb.db.n_poses) {
                cli_error("%s: %ld poses, the database %u (not its index)", index_path, ix.n, g_t.pdb.db.n_poses);
                free(pdb_buf);
                free(ix.self);
                free(ix.t);
                return 1;
            }
            pdb_rec_bytes = g_t.pdb.db.record_bytes;
            pdb_full = pdb_buf;
            pdb_buf = malloc(pdb_len);
            if (!pdb_buf) {
                cli_error("eval-init: out of memory");
                free(pdb_full);
                return 1;
            }
        }
    } else if (index_path || excl_src) {
        cli_error("eval-init: --index/--exclude-source need --method posedb");
        return 2;
    }
    if (rec_read_any(in, &rec, err, sizeof err) != 0) {
        cli_error("%s: %s", in, sim_reason(in, err, "cannot read"));
        return 1;
    }
    {
        int sign = up_sign, up = up_axis >= 0 ? up_axis : rec_detect_up(&rec, &sign);
        if (up < 0) { up = 2; sign = 1; }
        rec_make_z_up(&rec, up, sign);
    }
    if (jcsv_read(truth_path, &truth, err, sizeof err) != 0) {
        cli_error("%s: %s", truth_path, sim_reason(truth_path, err, "cannot read"));
        goto done;
    }
    for (p = 0; p < (int)model.n_joints; p++) {
        col[p] = jcsv_find(&truth, model.joint[p].name);
        if (col[p] >= 0 && is_hoof(model.joint[p].name)) feet++;
    }
    if (prm.init_method == SK_INIT_POSEDB) feet = 0; /* Table I: mean over all joints, any model */
    for (p = 0; p < (int)model.n_joints; p++) {
        use[p] = col[p] >= 0 && (feet == 4 ? is_hoof(model.joint[p].name) : 1);
        n_use += use[p];
    }
    if (n_use == 0) {
        cli_error("%s: no joint of model %s in the truth", truth_path, model.name);
        goto done;
    }
    nf = rec.n_frames < truth.n_frames ? rec.n_frames : truth.n_frames;
    if (max_frames > 0 && max_frames < nf) nf = max_frames;
    xyz = malloc(sizeof(float) * 3 * (size_t)(rec.n_points + 1));
    order = malloc(sizeof(int) * (size_t)(rec.n_points + 1));
    times = malloc(sizeof(double) * (size_t)(nf / every + 2 + n_frame_list));
    errs = malloc(sizeof(double) * (size_t)(nf / every + 2 + n_frame_list));
    if (!xyz || !order || !times || !errs) {
        cli_error("eval-init: out of memory");
        goto done;
    }
    rng = seed * 0x9E3779B97F4A7C15ULL + 1;
    for (f = 0; f < nf; f += n_frame_list > 0 ? 1 : every) {
        sk_frame_t fr;
        int n = 0;
        double t0, t1;
        long n_excl = 0;
        if (n_frame_list > 0 && !in_list(frame_list, n_frame_list, f)) continue;
        if (pdb_full) {
            double tf = truth.time_s ? truth.time_s[f] : (double)f / (rec.rate_hz > 0.0 ? rec.rate_hz : 100.0);
            pdb_len = db_exclude(pdb_full, &ix, pdb_rec_bytes, tf, excl_w, pdb_buf, &n_excl);
            if (pdb_len == 0) {
                cli_error("eval-init: frame %ld: every pose of the database is excluded", f);
                goto done;
            }
        }
        if (sk_tracker_init(&g_t, &prm, &model) != SK_OK) {
            cli_error("the model does not validate");
            goto done;
        }
        if (pdb_buf && sk_tracker_set_posedb(&g_t, pdb_buf, pdb_len) != SK_OK) {
            cli_error("the pose database does not validate");
            goto done;
        }
        pdb_pre_ms = 0.0;
        if (pdb_buf && prm.init_window > 1U) {
            /* the start tracks its candidates over init_window frames: feed the
             * frames before f so that it decides on frame f (scored there) */
            long g;
            double tp;
            if (f < (long)prm.init_window - 1) continue;
            tp = now_us();
            for (g = f - (long)prm.init_window + 1; g < f; g++) {
                sk_frame_t fg;
                int m = 0;
                for (p = 0; p < rec.n_points; p++) {
                    if (rec.points[p].kind == REC_MODEL || !rec_present(&rec, g, p)) continue;
                    order[m++] = p;
                }
                sim_shuffle(order, m, &rng);
                for (i = 0; i < m; i++) memcpy(&xyz[3 * i], rec_at_c(&rec, g, order[i]), 3 * sizeof(float));
                fg.t_us = (int64_t)llround((double)g * 1e6 / (rec.rate_hz > 0.0 ? rec.rate_hz : 100.0));
                fg.n_obs = (uint32_t)m;
                fg.xyz = xyz;
                (void)sk_tracker_step(&g_t, &fg, &g_res);
            }
            pdb_pre_ms = (now_us() - tp) * 1e-3;
        }
        for (p = 0; p < rec.n_points; p++) {
            if (rec.points[p].kind == REC_MODEL || !rec_present(&rec, f, p)) continue;
            order[n++] = p;
        }
        sim_shuffle(order, n, &rng);
        for (i = 0; i < n; i++) memcpy(&xyz[3 * i], rec_at_c(&rec, f, order[i]), 3 * sizeof(float));
        fr.t_us = (int64_t)llround((double)f * 1e6 / (rec.rate_hz > 0.0 ? rec.rate_hz : 100.0));
        fr.n_obs = (uint32_t)n;
        fr.xyz = xyz;
        t0 = now_us();
        (void)sk_tracker_step(&g_t, &fr, &g_res);
        t1 = now_us();
        times[n_eval] = (t1 - t0) * 1e-3;
        if (pdb_buf) {
            times[n_eval] += pdb_pre_ms; /* the whole start: every frame of its window */
            pdb_sum.placements += g_t.pdb.stats.placements;
            pdb_sum.pruned_height += g_t.pdb.stats.pruned_height;
            pdb_sum.pruned_bound += g_t.pdb.stats.pruned_bound;
            pdb_sum.pruned_occupied += g_t.pdb.stats.pruned_occupied;
            pdb_sum.scored += g_t.pdb.stats.scored;
            pdb_sum.refined += g_t.pdb.stats.refined;
            pdb_sum.twins += g_t.pdb.stats.twins;
        }
        if (show_cand && pdb_buf) {
            /* the start's ICP candidates (0: the winner), each scored against the truth */
            uint32_t k;
            for (k = 0; k < g_t.pdb.n_cand && k < SK_POSEDB_REFINE; k++) {
                static sk_model_t cm;
                static sk_frames_t cf;
                sk_vec3_t cj[SK_MAX_JOINTS];
                double d = 0.0;
                int nd = 0;
                if (sk_model_scale(&model, g_t.pdb.cand_height[k], &cm) != SK_OK ||
                    sk_fk(&cm, &g_t.pdb.cand_pose[k], &cf) != SK_OK) continue;
                (void)sk_fk_joints(&cm, &cf, cj);
                for (p = 0; p < (int)model.n_joints; p++) {
                    const float *tj = &truth.xyz[((size_t)f * (size_t)truth.n_joints + (size_t)(col[p] < 0 ? 0 : col[p])) * 3];
                    if (!use[p] || !isfinite(tj[0])) continue;
                    d += sqrt((cj[p].x - tj[0]) * (cj[p].x - tj[0]) + (cj[p].y - tj[1]) * (cj[p].y - tj[1]) +
                              (cj[p].z - tj[2]) * (cj[p].z - tj[2]));
                    nd++;
                }
                printf("  cand %u rec %u fit %.3e rms %.4f h %.3f yaw %+.2f err %.4f\n", k, g_t.pdb.cand_rec[k],
                       g_t.pdb.cand_fit[k], g_t.pdb.cand_rms[k], g_t.pdb.cand_height[k],
                       2.0 * atan2(g_t.pdb.cand_pose[k].q[0].z, g_t.pdb.cand_pose[k].q[0].w), nd ? d / nd : -1.0);
            }
        }
        if ((g_res.flags & SK_RF_INIT) && g_res.pose_valid) {
            double d = 0.0;
            int nd = 0;
            for (p = 0; p < (int)model.n_joints; p++) {
                const float *tj = &truth.xyz[((size_t)f * (size_t)truth.n_joints + (size_t)(col[p] < 0 ? 0 : col[p])) * 3];
                double dx, dy, dz;
                if (!use[p] || !isfinite(tj[0])) continue;
                dx = g_res.joints_m[p].x - tj[0];
                dy = g_res.joints_m[p].y - tj[1];
                dz = g_res.joints_m[p].z - tj[2];
                d += sqrt(dx * dx + dy * dy + dz * dz);
                if (per_frame) printf("  %s %+.3f %+.3f %+.3f\n", model.joint[p].name, dx, dy, dz);
                nd++;
            }
            if (nd > 0) {
                d /= nd;
                for (i = 0; i < EI_NT; i++) within[i] += d < thr[i];
                errs[en++] = d;
                if (per_frame) printf("frame %ld n %d err %.4f h %.3f girth %.2f rms %.4f ms %.1f excluded %ld\n", f, n, d, g_t.model.height_m, pdb_buf ? (double)g_t.pdb.stats.girth : 1.0, g_t.iw.best_rms_m, times[n_eval], n_excl);
                esum += d;
            } else {
                n_failed++;
            }
        } else {
            n_failed++;
            if (per_frame) printf("frame %ld n %d declined rms %.4f ms %.1f excluded %ld\n", f, n, g_t.iw.best_rms_m, times[n_eval], n_excl);
        }
        n_eval++;
    }
    if (n_eval == 0) {
        cli_error("%s: no frame to evaluate", in);
        goto done;
    }
    {
        double med = eval_percentile(times, n_eval, 50.0), mx = 0.0;
        for (f = 0; f < n_eval; f++) mx = times[f] > mx ? times[f] : mx;
        if (!quiet) {
            printf("method: %s\nmeasure: %s\nframes_evaluated: %ld\n", method, feet == 4 ? "feet" : "all_joints", n_eval);
            printf("%-10s %8s %6.0fcm %6.0fcm %6.0fcm %6.0fcm\n", "", "frames", thr[0] * 100.0, thr[1] * 100.0,
                   thr[2] * 100.0, thr[3] * 100.0);
            printf("%-10s %8ld %8ld %8ld %8ld %8ld\n", "count", n_eval, within[0], within[1], within[2], within[3]);
            printf("%-10s %7.2f%% %7.2f%% %7.2f%% %7.2f%% %7.2f%%\n", "percent", 100.0, 100.0 * within[0] / n_eval,
                   100.0 * within[1] / n_eval, 100.0 * within[2] / n_eval, 100.0 * within[3] / n_eval);
            printf("failed: %ld\n", n_failed);
            if (en > 0) printf("error_mean_m: %.5f\nerror_p95_m: %.5f\n", esum / en, eval_percentile(errs, en, 95.0));
            if (pdb_buf) {
                printf("posedb_window: %u\n", prm.init_window);
                /* RAM of the start beyond the database: its work area, inside the tracker */
                printf("posedb_work_bytes: %zu\ntracker_bytes: %zu\n", sizeof g_t.pdb, sizeof g_t);
                printf("posedb_poses: %u\nposedb_per_start: placements %.0f, pruned_height %.0f, pruned_bound %.0f, "
                       "pruned_occupied %.0f, scored %.0f, refined %.0f, twins %.1f\n", g_t.pdb.db.n_poses,
                       (double)pdb_sum.placements / n_eval, (double)pdb_sum.pruned_height / n_eval,
                       (double)pdb_sum.pruned_bound / n_eval, (double)pdb_sum.pruned_occupied / n_eval,
                       (double)pdb_sum.scored / n_eval, (double)pdb_sum.refined / n_eval,
                       (double)pdb_sum.twins / n_eval);
            }
            printf("time_ms_median: %.3f\ntime_ms_max: %.3f\n", med, mx);
        }
        if (report) {
            FILE *o = fopen(report, "w");
            json_t j;
            if (!o) {
                cli_error("%s: cannot write", report);
                goto done;
            }
            json_init(&j, o);
            json_obj_begin(&j, NULL);
            json_str(&j, "method", method);
            json_str(&j, "recording", in);
            json_int(&j, "frames_evaluated", n_eval);
            json_int(&j, "every", every);
            json_str(&j, "measure", feet == 4 ? "feet" : "all_joints");
            json_arr_begin(&j, "thresholds_m");
            for (i = 0; i < EI_NT; i++) json_num(&j, NULL, thr[i]);
            json_arr_end(&j);
            json_arr_begin(&j, "within");
            for (i = 0; i < EI_NT; i++) json_num(&j, NULL, (double)within[i] / (double)n_eval);
            json_arr_end(&j);
            json_arr_begin(&j, "within_count");
            for (i = 0; i < EI_NT; i++) json_int(&j, NULL, within[i]);
            json_arr_end(&j);
            json_int(&j, "failed", n_failed);
            if (en > 0) {
                json_num(&j, "error_mean_m", esum / en);
                json_num(&j, "error_p95_m", eval_percentile(errs, en, 95.0));
            }
            json_obj_begin(&j, "time_ms");
            json_num(&j, "median", med);
            json_num(&j, "max", mx);
            json_obj_end(&j);
            json_obj_end(&j);
            if (json_finish(&j) != 0 || fclose(o) != 0) {
                cli_error("%s: write failed", report);
                goto done;
            }
        }
    }
    rc = 0;
done:
    free(xyz);
    free(order);
    free(times);
    free(errs);
    free(pdb_buf);
    free(pdb_full);
    free(ix.self);
    free(ix.t);
    jcsv_free(&truth);
    rec_free(&rec);
    return rc;
}
