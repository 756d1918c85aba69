/*
 * test_golden.c - golden replay (PX4 ECL style): two short synthetic
 * recordings are generated and tracked through the sim's C API (synth_run,
 * track_run) and their outputs are compared with the files kept in
 * tests/golden/:
 *   <case>.joints.csv   the joint CSV of `track --joints`, every N-th frame
 *                       (sheep 5, human 4: the whole file would not stay small),
 *                       lines identical; the whole file's FNV-1a digest and
 *                       size are in the report, so a change in any frame fails
 *   <case>.labels.csv   per run of frames with the same labeling ("a-b"), the
 *                       tracker marker id given to each point of the input
 *                       recording, "-" a ghost, empty when absent (identical)
 *   <case>.report.txt   the key REPORT figures: labeling, swaps, joint errors,
 *                       lambda_50, smoothness, events and counters; no timing
 *                       (identical)
 * Each case also runs twice and every output (recording, truth, joint CSV,
 * labeled C3D, labels, report) must be byte-identical between the runs.
 *
 * Cases: sheep 3 s at 300 Hz, seed 7777, --init oracle; human 5 s at 100 Hz,
 * seed 7778, --init tpose (generator defaults otherwise).
 *
 * A deliberate numeric change is recorded with `make golden-update`
 * (tools/golden-update.sh), which runs this binary with
 * SKELTRACK_GOLDEN_UPDATE=1: it then writes tests/golden/ instead of
 * comparing. SKELTRACK_GOLDEN_DIR overrides the folder (default
 * tests/golden, relative to the project root where `make test` runs).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "jointcsv.h"
#include "modelfile.h"
#include "rec.h"
#include "synth.h"
#include "test_data.h"
#include "track.h"

typedef struct {
    const char *name;
    const char *model;
    double seconds;
    double rate_hz;
    uint64_t seed;
    const char *init;
    long joint_step; /* the kept joint CSV holds every joint_step-th frame */
} golden_case_t;

static const golden_case_t CASES[] = {
    {"sheep_oracle", "sheep", 3.0, 300.0, 7777, "oracle", 5},
    {"human_tpose", "human", 5.0, 100.0, 7778, "tpose", 4},
};

/* kept in tests/golden/ as <case>.<name> */
static const char *const KEPT[] = {"joints.csv", "labels.csv", "report.txt"};
/* every output of a run, for the same-run determinism check */
static const char *const ALL_OUT[] = {"rec.c3d",    "truth.csv",  "joints_full.csv", "joints.csv",
                                      "labeled.c3d", "labels.csv", "report.txt"};

static const char *golden_dir(void)
{
    const char *d = getenv("SKELTRACK_GOLDEN_DIR");
    return (d != NULL && d[0] != '\0') ? d : "tests/golden";
}

static int updating(void)
{
    const char *u = getenv("SKELTRACK_GOLDEN_UPDATE");
    return u != NULL && strcmp(u, "1") == 0;
}

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *buf;
    long n;
    if (f == NULL) {
        return NULL;
    }
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return NULL;
    }
    buf = malloc((size_t)n + 1);
    if (buf == NULL || fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        fclose(f);
        return NULL;
    }
    buf[n] = '\0';
    *len = (size_t)n;
    fclose(f);
    return buf;
}

/* 0 when equal; else prints the first differing line (1-based) of a text
 * file, or the first differing byte, and returns 1. */
static int compare_files(const char *got, const char *want, int text)
{
    size_t na = 0, nb = 0, i, line = 1, ls = 0;
    char *a = slurp(got, &na);
    char *b = slurp(want, &nb);
    int rc = 0;
    if (a == NULL || b == NULL) {
        print_error("golden: cannot read %s\n", a == NULL ? got : want);
        free(a);
        free(b);
        return 1;
    }
    for (i = 0; i < na && i < nb && a[i] == b[i]; i++) {
        if (a[i] == '\n') {
            line++;
            ls = i + 1;
        }
    }
    if (i < na || i < nb) {
        rc = 1;
        if (text) {
            const char *ea = strchr(a + ls, '\n');
            const char *eb = strchr(b + ls, '\n');
            int la = ea ? (int)(ea - (a + ls)) : (int)(na - ls);
            int lb = eb ? (int)(eb - (b + ls)) : (int)(nb - ls);
            print_error("golden: %s differs from %s at line %zu:\n  got:  %.*s\n  want: %.*s\n", got, want, line,
                        la > 300 ? 300 : la, a + ls, lb > 300 ? 300 : lb, b + ls);
        } else {
            print_error("golden: %s differs from %s at byte %zu (sizes %zu, %zu)\n", got, want, i, na, nb);
        }
    }
    free(a);
    free(b);
    return rc;
}

/* Largest absolute difference between two joint CSVs (both empty cells
 * count as equal; an empty against a number is infinite). -1 when the
 * shapes differ. */
static double joint_csv_maxdiff(const char *a, const char *b)
{
    jcsv_t ja, jb;
    char err[256];
    double m = 0.0;
    long i, n;
    if (jcsv_read(a, &ja, err, sizeof err) != 0) {
        print_error("golden: %s\n", err);
        return -1.0;
    }
    if (jcsv_read(b, &jb, err, sizeof err) != 0) {
        print_error("golden: %s\n", err);
        jcsv_free(&ja);
        return -1.0;
    }
    if (ja.n_joints != jb.n_joints || ja.n_frames != jb.n_frames) {
        m = -1.0;
    } else {
        n = ja.n_frames * ja.n_joints * 3;
        for (i = 0; i < n; i++) {
            float x = ja.xyz[i], y = jb.xyz[i];
            if (isnan(x) && isnan(y)) continue;
            if (isnan(x) || isnan(y)) {
                m = INFINITY;
                break;
            }
            if (fabs((double)x - (double)y) > m) m = fabs((double)x - (double)y);
        }
    }
    jcsv_free(&ja);
    jcsv_free(&jb);
    return m;
}

/* One line of the labels CSV: frames a-b and the label of each input point. */
static void emit_run(FILE *f, long a, long b, const int *id, int n)
{
    int p;
    fprintf(f, "%ld-%ld", a, b);
    for (p = 0; p < n; p++) {
        if (id[p] >= 0) fprintf(f, ",%d", id[p]);
        else if (id[p] == -1) fprintf(f, ",-");
        else if (id[p] == -3) fprintf(f, ",?"); /* present in the input, not in the output */
        else fprintf(f, ",");
    }
    fprintf(f, "\n");
}

/* Per frame, the label the tracker gave each point of the input recording:
 * its marker id, "-" for a point it kept as a ghost, empty when the point is
 * absent. Points are matched by position (the tracker's output copies the
 * input coordinates), within 1e-5 m. */
static void write_labels(const char *in_path, const char *labeled_path, const char *out_path)
{
    rec_t in, lab;
    char err[256];
    FILE *f;
    long fr;
    long run_start = 0;
    int p, q, up, sign;
    int *id, *prev;
    assert_int_equal(rec_read_any(in_path, &in, err, sizeof err), 0);
    assert_int_equal(rec_read_any(labeled_path, &lab, err, sizeof err), 0);
    /* the tracker made its input z up; do the same (synthetic data is z up) */
    up = rec_detect_up(&in, &sign);
    if (up >= 0) {
        rec_make_z_up(&in, up, sign);
    }
    assert_int_equal(in.n_frames, lab.n_frames);
    id = malloc(sizeof(int) * (size_t)(in.n_points + 1));
    assert_non_null(id);
    f = fopen(out_path, "w");
    assert_non_null(f);
    fprintf(f, "frames");
    for (p = 0; p < in.n_points; p++) fprintf(f, ",%s", in.points[p].label);
    fprintf(f, "\n");
    prev = malloc(sizeof(int) * (size_t)(in.n_points + 1));
    assert_non_null(prev);
    for (fr = 0; fr < in.n_frames; fr++) {
        for (p = 0; p < in.n_points; p++) id[p] = rec_present(&in, fr, p) ? -3 : -2; /* -3 unmatched */
        for (q = 0; q < lab.n_points; q++) {
            const float *b;
            int best = -1;
            double bd = 1e-10;
            if (!rec_present(&lab, fr, q)) continue;
            b = rec_at_c(&lab, fr, q);
            for (p = 0; p < in.n_points; p++) {
                const float *a;
                double d;
                if (id[p] != -3) continue;
                a = rec_at_c(&in, fr, p);
                d = ((double)a[0] - b[0]) * ((double)a[0] - b[0]) + ((double)a[1] - b[1]) * ((double)a[1] - b[1]) +
                    ((double)a[2] - b[2]) * ((double)a[2] - b[2]);
                if (d < bd) {
                    bd = d;
                    best = p;
                }
            }
            if (best >= 0) id[best] = lab.points[q].kind == REC_MARKER ? q : -1;
        }
        if (fr > 0 && memcmp(id, prev, sizeof(int) * (size_t)in.n_points) != 0) {
            emit_run(f, run_start, fr - 1, prev, in.n_points);
            run_start = fr;
        }
        memcpy(prev, id, sizeof(int) * (size_t)in.n_points);
    }
    if (in.n_frames > 0) emit_run(f, run_start, in.n_frames - 1, prev, in.n_points);
    assert_int_equal(fclose(f), 0);
    free(id);
    free(prev);
    rec_free(&in);
    rec_free(&lab);
}

/* The header and every step-th frame row of a joint CSV into out; the FNV-1a
 * 64-bit digest and the size of the whole file into *digest, *bytes. */
static void decimate_joints(const char *full, const char *out, long step, uint64_t *digest, size_t *bytes)
{
    size_t n = 0, i, ls = 0;
    long row = -1; /* the header is row -1 */
    char *buf = slurp(full, &n);
    FILE *f;
    uint64_t h = 1469598103934665603ULL;
    assert_non_null(buf);
    f = fopen(out, "wb");
    assert_non_null(f);
    for (i = 0; i < n; i++) {
        h = (h ^ (unsigned char)buf[i]) * 1099511628211ULL;
        if (buf[i] == '\n') {
            if (row < 0 || row % step == 0) assert_int_equal(fwrite(buf + ls, 1, i + 1 - ls, f), i + 1 - ls);
            row++;
            ls = i + 1;
        }
    }
    assert_int_equal(fclose(f), 0);
    free(buf);
    *digest = h;
    *bytes = n;
}

static void write_report(const track_summary_t *s, const char *path, long step, uint64_t digest, size_t bytes)
{
    FILE *f = fopen(path, "w");
    const sk_counters_t *c = &s->counters;
    assert_non_null(f);
    fprintf(f, "# key REPORT figures of the golden case (timing figures are not deterministic: left out)\n");
    fprintf(f, "joints_csv_bytes: %zu\njoints_csv_fnv1a64: %016llx\njoints_csv_kept_every: %ld\n", bytes,
            (unsigned long long)digest, step);
    fprintf(f, "frames: %ld\nrate_hz: %.17g\ninit_frame: %ld\nframes_with_pose: %ld\n", s->frames, s->rate_hz,
            s->init_frame, s->frames_with_pose);
    fprintf(f, "tracker_markers: %d\ntrue_markers: %d\n", s->n_markers, s->lab.n_true);
    fprintf(f, "labeling_accuracy: %.17g\nlabeled_fraction: %.17g\nswaps: %ld\ncorrect: %ld\n", s->lab.accuracy,
            s->lab.labeled_fraction, s->lab.swaps, s->lab.correct);
    fprintf(f, "ghosts_rejected: %ld\nghosts_labeled_as_marker: %ld\n", s->lab.ghost_rejected, s->lab.ghost_as_marker);
    fprintf(f, "joint_error_mean_m: %.17g\njoint_error_p95_m: %.17g\nhoof_error_mean_m: %.17g\njoint_frames: %ld\n",
            s->joint_mean_m, s->joint_p95_m, s->hoof_mean_m, s->joint_frames);
    fprintf(f, "lambda50_mean: %.17g\nlambda50_max: %.17g\njoint_accel_mean_mps2: %.17g\n", s->lambda_mean,
            s->lambda_max, s->accel_mean);
    fprintf(f, "lost_events: %ld\n", s->lost_events);
#define C(name) fprintf(f, "counters.%s: %lu\n", #name, (unsigned long)c->name)
    C(frames); C(frames_tracked); C(bad_frames); C(capacity_frames); C(time_frames); C(empty_frames);
    C(nonfinite_obs); C(duplicate_obs); C(ghosts); C(inits); C(init_failures); C(lost_events); C(new_markers);
    C(segment_changes); C(solver_noconv); C(outliers_dropped); C(swaps_fixed); C(reacquired); C(shifts);
    C(innovations_rejected);
#undef C
    assert_int_equal(fclose(f), 0);
}

/* Generate, track and write every output of case gc into dir. */
static void run_case(const golden_case_t *gc, const char *dir)
{
    synth_params_t p;
    synth_result_t r;
    track_opts_t o;
    track_summary_t s;
    static sk_model_t model;
    char err[512], rec[700], tru[700], joints[700], jfull[700], labeled[700], labels[700], report[700];
    uint64_t digest = 0;
    size_t bytes = 0;
    mkdir(dir, 0777);
    snprintf(rec, sizeof rec, "%s/rec.c3d", dir);
    snprintf(tru, sizeof tru, "%s/truth.csv", dir);
    snprintf(joints, sizeof joints, "%s/joints.csv", dir);
    snprintf(jfull, sizeof jfull, "%s/joints_full.csv", dir);
    snprintf(labeled, sizeof labeled, "%s/labeled.c3d", dir);
    snprintf(labels, sizeof labels, "%s/labels.csv", dir);
    snprintf(report, sizeof report, "%s/report.txt", dir);

    synth_params_default(&p, gc->model);
    snprintf(p.model, sizeof p.model, "%s", gc->model);
    p.seconds = gc->seconds;
    p.rate_hz = gc->rate_hz;
    p.seed = gc->seed;
    if (synth_run(&p, &r, err, sizeof err) != 0) fail_msg("synth %s: %s", gc->name, err);
    assert_int_equal(rec_write_any(rec, &r.rec, err, sizeof err), 0);
    assert_int_equal(synth_write_truth(&r, tru, err, sizeof err), 0);
    synth_result_free(&r);

    assert_int_equal(model_load_any(gc->model, &model, err, sizeof err), 0);
    track_opts_default(&o);
    o.in = rec;
    o.truth = tru;
    o.joints = jfull;
    o.out = labeled;
    o.init = gc->init;
    o.quiet = 1;
    if (track_run(&model, &o, &s, err, sizeof err) != 0) {
        track_summary_free(&s);
        fail_msg("track %s: %s", gc->name, err);
    }
    decimate_joints(jfull, joints, gc->joint_step, &digest, &bytes);
    write_report(&s, report, gc->joint_step, digest, bytes);
    track_summary_free(&s);
    write_labels(rec, labeled, labels);
}

static void golden_case(const golden_case_t *gc)
{
    char d1[600], d2[600], a[800], b[800];
    size_t i;
    int bad = 0;
    snprintf(d1, sizeof d1, "%s/%s_run1", td_tmpdir(), gc->name);
    snprintf(d2, sizeof d2, "%s/%s_run2", td_tmpdir(), gc->name);
    run_case(gc, d1);
    if (updating()) {
        for (i = 0; i < sizeof KEPT / sizeof KEPT[0]; i++) {
            size_t n = 0;
            char *buf;
            FILE *f;
            snprintf(a, sizeof a, "%s/%s", d1, KEPT[i]);
            snprintf(b, sizeof b, "%s/%s.%s", golden_dir(), gc->name, KEPT[i]);
            buf = slurp(a, &n);
            assert_non_null(buf);
            f = fopen(b, "wb");
            if (f == NULL) fail_msg("cannot write %s", b);
            assert_int_equal(fwrite(buf, 1, n, f), n);
            assert_int_equal(fclose(f), 0);
            free(buf);
            print_message("golden: wrote %s (%zu bytes)\n", b, n);
        }
        return;
    }
    /* against the kept files */
    for (i = 0; i < sizeof KEPT / sizeof KEPT[0]; i++) {
        struct stat st;
        snprintf(a, sizeof a, "%s/%s", d1, KEPT[i]);
        snprintf(b, sizeof b, "%s/%s.%s", golden_dir(), gc->name, KEPT[i]);
        if (stat(b, &st) != 0) {
            fail_msg("golden: %s missing (run `make golden-update` from the project root)", b);
        }
        if (compare_files(a, b, 1) != 0) {
            if (strcmp(KEPT[i], "joints.csv") == 0) {
                print_error("golden: max |joint difference| %.3g m\n", joint_csv_maxdiff(a, b));
            }
            bad++;
        }
    }
    if (bad > 0) {
        fail_msg("golden: %d of the kept outputs of %s changed; if the change is meant, run `make golden-update` "
                 "and commit tests/golden/", bad, gc->name);
    }
    /* same-run determinism: a second run is byte-identical */
    run_case(gc, d2);
    for (i = 0; i < sizeof ALL_OUT / sizeof ALL_OUT[0]; i++) {
        int text = strstr(ALL_OUT[i], ".c3d") == NULL;
        snprintf(a, sizeof a, "%s/%s", d2, ALL_OUT[i]);
        snprintf(b, sizeof b, "%s/%s", d1, ALL_OUT[i]);
        if (compare_files(a, b, text) != 0) bad++;
    }
    if (bad > 0) fail_msg("golden: %s: a second run in the same process differs", gc->name);
}

static void test_sheep_oracle(void **state)
{
    (void)state;
    golden_case(&CASES[0]);
}

static void test_human_tpose(void **state)
{
    (void)state;
    golden_case(&CASES[1]);
}

/* The kept files stay small (< 300 KB in all). */
static void test_golden_small(void **state)
{
    size_t c, i;
    long total = 0;
    char b[800];
    (void)state;
    if (updating()) skip();
    for (c = 0; c < sizeof CASES / sizeof CASES[0]; c++) {
        for (i = 0; i < sizeof KEPT / sizeof KEPT[0]; i++) {
            struct stat st;
            snprintf(b, sizeof b, "%s/%s.%s", golden_dir(), CASES[c].name, KEPT[i]);
            if (stat(b, &st) == 0) total += (long)st.st_size;
        }
    }
    if (total >= 300L * 1024L) fail_msg("golden files take %ld bytes (limit 300 KB)", total);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sheep_oracle),
        cmocka_unit_test(test_human_tpose),
        cmocka_unit_test(test_golden_small),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
