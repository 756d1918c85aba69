/*
 * test_cli.c - build/skeltrack from the outside: `info` on every real
 * recording against /work/shared/data/MANIFEST.md, the one-line error
 * contract on bad input, `convert` round trips and `models`.
 *
 * The binary is $BUILD/skeltrack (BUILD defaults to "build"); `make test`
 * builds it first.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cmocka.h>

#include "test_data.h"

#define OUT_MAX (1 << 20)

static char bin[512];
static char out_buf[OUT_MAX];
static char err_buf[OUT_MAX];

static int setup(void **state)
{
    (void)state;
    return td_cli_bin(bin, sizeof bin, "test_cli");
}

/* Run "bin ARGS", capture stdout and stderr; returns the exit status
 * (-1 when it did not exit normally). */
static int run(const char *args)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s %s", bin, args);
    return td_run_cmd(td_tmpdir(), cmd, 0U, out_buf, sizeof out_buf, err_buf, sizeof err_buf);
}

/* run() of "synth ... / track ..." args naming files NAME.c3d and NAME.csv
 * in the scratch directory: fmt has two %s for that directory. */
static int run_tmp(const char *fmt)
{
    char a[2048];
    const char *d = td_tmpdir();
    snprintf(a, sizeof a, fmt, d, d);
    return run(a);
}

static double field(const char *key)
{
    return td_field(out_buf, key);
}

static void test_info_cmu(void **state)
{
    char path[1024], args[1200];
    (void)state;
    if (td_path(path, sizeof path, "c3d/cmu_02_05.c3d") == NULL) {
        skip();
    }
    snprintf(args, sizeof args, "info '%s'", path);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out_buf, "\nmarkers: 41\n"));
    assert_non_null(strstr(out_buf, "\nframes: 1854\n"));
    assert_non_null(strstr(out_buf, "\nrate_hz: 120\n"));
    assert_non_null(strstr(out_buf, "\nformat: C3D\n"));
    assert_non_null(strstr(out_buf, "\nup_axis: +z\n"));
    assert_string_equal(err_buf, "");
    snprintf(args, sizeof args, "info --json '%s'", path);
    assert_int_equal(run(args), 0);
    assert_int_equal(td_count_lines(out_buf), 1);
    assert_non_null(strstr(out_buf, "\"markers\": 41"));
    assert_non_null(strstr(out_buf, "\"frames\": 1854"));
    assert_non_null(strstr(out_buf, "\"rate_hz\": 120"));
}

typedef struct {
    const char *rel;
    int markers;
    int unlabeled; /* -1: not checked */
    long frames;
    double rate_hz;
} manifest_row_t;

/* From /work/shared/data/MANIFEST.md (Mk, frames, Hz). One deliberate
 * difference: Dance1.c3d declares POINT:FRAMES = 499 (the MANIFEST's figure)
 * but its header range is 2..499 and the file holds exactly 498 frames of
 * data (file size - data start = 498 * 672 bytes), so 498 is what a reader
 * can deliver. Its rate is stored as the float 65.0364 (MANIFEST: 65.04). */
static const manifest_row_t manifest[] = {
    {"c3d/cmu_02_05.c3d", 41, -1, 1854, 120.0},
    {"c3d/kinematics_tennis_serve.c3d", 39, -1, 1092, 50.0},
    {"c3d/kinematics_tennis_serve_nan.c3d", 39, -1, 1092, 50.0},
    {"c3d/kinematics_tennis_serve_2players.c3d", 78, -1, 599, 50.0},
    {"c3d/mocap36.c3d", 36, -1, 1380, 100.0},
    {"c3d/PiG_Motion-FlatFoot-Full.c3d", 35, -1, 315, 100.0},
    {"c3d/Qualisys.c3d", 55, -1, 340, 200.0},
    {"c3d/markers_analogs.c3d", 51, -1, 580, 100.0},
    {"c3d/Eb015pr.c3d", 26, -1, 450, 50.0},
    {"c3d/gait-raw.c3d", 27, -1, 142, 50.0},
    {"c3d/phasespace_sample.c3d", 40, -1, 701, 30.0},
    {"c3d/Dance1.c3d", 40, -1, 498, 65.04},
    {"hdm05/HDM_dg_06-03_03_120.c3d", 41, -1, 202, 120.0},
    {"trc/Gait2392_subject01_walk1.trc", 41, -1, 151, 60.0},
    {"trc/Gait2392_subject01_static.trc", 49, -1, 300, 60.0},
    {"trc/Hamner_subject02_running.trc", 41, -1, 600, 60.0},
    {"trc/Rajagopal_motion_capture_run.trc", 42, -1, 510, 100.0},
    {"trc/Rajagopal_motion_capture_walk.trc", 41, -1, 238, 100.0},
    {"trc/T.trc", 41, -1, 89, 30.0},
    {"trc/ballet_reduced.trc", 41, -1, 100, 30.0},
    {"trc/Gait.trc", 33, -1, 487, 100.0},
    {"mouse/MOS1aD_S2_M5_MC2_T2_TRM_5MMIN_E_labeled.trc", 11, -1, 10500, 300.0},
    {"mouse/MOS1aD_S2_M5_MC2_T2_TRM_5MMIN_E_unidentified.trc", 0, 58, 10500, 300.0},
};

static void test_info_manifest(void **state)
{
    size_t i;
    int tested = 0, wrong = 0;
    (void)state;
    if (td_data_dir() == NULL) {
        skip();
    }
    for (i = 0; i < sizeof manifest / sizeof manifest[0]; i++) {
        const manifest_row_t *m = &manifest[i];
        char path[1024], args[1200];
        int rc;
        double mk, fr, hz, un;
        if (td_path(path, sizeof path, m->rel) == NULL) {
            print_message("absent, skipped: %s\n", m->rel);
            continue;
        }
        snprintf(args, sizeof args, "info '%s'", path);
        rc = run(args);
        tested++;
        if (rc != 0) {
            print_error("%s: exit %d: %s", m->rel, rc, err_buf);
            wrong++;
            continue;
        }
        mk = field("markers");
        fr = field("frames");
        hz = field("rate_hz");
        un = field("unlabeled");
        if ((int)mk != m->markers || (long)fr != m->frames || !(hz > m->rate_hz - 0.01 && hz < m->rate_hz + 0.01) ||
            (m->unlabeled >= 0 && (int)un != m->unlabeled)) {
            print_error("%s: markers %g frames %g rate %g unlabeled %g; MANIFEST: %d %ld %g %d\n", m->rel, mk,
                        fr, hz, un, m->markers, m->frames, m->rate_hz, m->unlabeled);
            wrong++;
        }
    }
    if (tested == 0) {
        skip();
    }
    assert_int_equal(wrong, 0);
}

/* One line on stderr starting "skeltrack: FILE: ", nothing on stdout, exit != 0. */
static void expect_one_line_error(const char *file, const char *args)
{
    char pre[1200];
    int rc = run(args);
    if (rc == 0 || td_count_lines(err_buf) != 1) {
        print_error("args: %s\nexit %d\nstderr:\n%s\n", args, rc, err_buf);
    }
    assert_true(rc != 0);
    assert_true(rc != -1);
    assert_int_equal(td_count_lines(err_buf), 1);
    snprintf(pre, sizeof pre, "skeltrack: %s: ", file);
    if (strncmp(err_buf, pre, strlen(pre)) != 0) {
        print_error("stderr '%s' does not start with '%s'\n", err_buf, pre);
        fail();
    }
    assert_true(strlen(err_buf) > strlen(pre) + 1); /* a reason follows */
    assert_string_equal(out_buf, "");
}

static void write_file(const char *path, const void *data, size_t len)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    if (len > 0) {
        assert_int_equal(fwrite(data, 1, len, f), len);
    }
    fclose(f);
}

static void test_info_bad_input(void **state)
{
    const char *tmp = td_tmpdir();
    char p[700], args[1600], real[1024];
    static const char text[] = "this is not a c3d file\njust some text\n";
    (void)state;

    snprintf(p, sizeof p, "%s/empty.c3d", tmp);
    write_file(p, "", 0);
    snprintf(args, sizeof args, "info '%s'", p);
    expect_one_line_error(p, args);

    snprintf(p, sizeof p, "%s/empty.trc", tmp);
    write_file(p, "", 0);
    snprintf(args, sizeof args, "info '%s'", p);
    expect_one_line_error(p, args);

    snprintf(p, sizeof p, "%s/text.c3d", tmp);
    write_file(p, text, sizeof text - 1);
    snprintf(args, sizeof args, "info '%s'", p);
    expect_one_line_error(p, args);

    snprintf(p, sizeof p, "%s/does-not-exist.c3d", tmp);
    snprintf(args, sizeof args, "info '%s'", p);
    expect_one_line_error(p, args);

    snprintf(p, sizeof p, "%s/unknown.xyz", tmp);
    write_file(p, text, sizeof text - 1);
    snprintf(args, sizeof args, "info '%s'", p);
    expect_one_line_error(p, args);
    assert_non_null(strstr(err_buf, ".xyz"));

    if (td_path(real, sizeof real, "c3d/cmu_02_05.c3d") != NULL) {
        unsigned char head[1000];
        FILE *f = fopen(real, "rb");
        assert_non_null(f);
        assert_int_equal(fread(head, 1, sizeof head, f), sizeof head);
        fclose(f);
        snprintf(p, sizeof p, "%s/truncated.c3d", tmp);
        write_file(p, head, sizeof head);
        snprintf(args, sizeof args, "info '%s'", p);
        expect_one_line_error(p, args);
        /* a truncated one with its parameter section but half its data */
        {
            unsigned char *buf = malloc(600000);
            size_t n;
            assert_non_null(buf);
            f = fopen(real, "rb");
            assert_non_null(f);
            n = fread(buf, 1, 600000, f);
            fclose(f);
            snprintf(p, sizeof p, "%s/half.c3d", tmp);
            write_file(p, buf, n);
            free(buf);
            snprintf(args, sizeof args, "info '%s'", p);
            expect_one_line_error(p, args);
        }
    }
}

static void test_usage(void **state)
{
    (void)state;
    assert_int_equal(run("info --help"), 0);
    assert_non_null(strstr(out_buf, "usage: skeltrack info"));
    assert_int_equal(run("convert --help"), 0);
    assert_non_null(strstr(out_buf, "usage: skeltrack convert"));
    assert_int_equal(run("models --help"), 0);
    assert_non_null(strstr(out_buf, "usage: skeltrack models"));
    assert_int_equal(run("info"), 2);
    assert_int_equal(td_count_lines(err_buf), 1);
    assert_int_equal(run("convert onlyone.c3d"), 2);
    assert_int_equal(td_count_lines(err_buf), 1);
    assert_int_equal(run("info --bogus x.c3d"), 2);
    assert_int_equal(td_count_lines(err_buf), 1);
}

static void convert_roundtrip(const char *rel, const char *mid_ext)
{
    char real[1024], mid[700], back[700], args[3000];
    double mk0, fr0, mk1, fr1, mk2, fr2;
    if (td_path(real, sizeof real, rel) == NULL) {
        skip();
    }
    snprintf(args, sizeof args, "info '%s'", real);
    assert_int_equal(run(args), 0);
    mk0 = field("markers");
    fr0 = field("frames");
    snprintf(mid, sizeof mid, "%s/rt_mid.%s", td_tmpdir(), mid_ext);
    snprintf(back, sizeof back, "%s/rt_back.%s", td_tmpdir(), strcmp(mid_ext, "trc") == 0 ? "c3d" : "trc");
    snprintf(args, sizeof args, "convert '%s' '%s'", real, mid);
    if (run(args) != 0) {
        print_error("%s", err_buf);
        fail();
    }
    assert_non_null(strstr(out_buf, "converted: "));
    snprintf(args, sizeof args, "info '%s'", mid);
    assert_int_equal(run(args), 0);
    mk1 = field("markers");
    fr1 = field("frames");
    snprintf(args, sizeof args, "convert '%s' '%s'", mid, back);
    if (run(args) != 0) {
        print_error("%s", err_buf);
        fail();
    }
    snprintf(args, sizeof args, "info '%s'", back);
    assert_int_equal(run(args), 0);
    mk2 = field("markers");
    fr2 = field("frames");
    assert_int_equal((int)mk1, (int)mk0);
    assert_int_equal((int)mk2, (int)mk0);
    assert_int_equal((long)fr1, (long)fr0);
    assert_int_equal((long)fr2, (long)fr0);
}

static void test_convert_c3d_trc_c3d(void **state)
{
    (void)state;
    convert_roundtrip("c3d/cmu_02_05.c3d", "trc");
}

static void test_convert_trc_c3d_trc(void **state)
{
    (void)state;
    convert_roundtrip("trc/Gait2392_subject01_walk1.trc", "c3d");
}

static void test_convert_errors(void **state)
{
    char real[1024], p[700], args[2000];
    (void)state;
    snprintf(p, sizeof p, "%s/missing-input.c3d", td_tmpdir());
    snprintf(args, sizeof args, "convert '%s' '%s/x.trc'", p, td_tmpdir());
    expect_one_line_error(p, args);
    if (td_path(real, sizeof real, "c3d/cmu_02_05.c3d") == NULL) {
        skip();
    }
    snprintf(p, sizeof p, "%s/out.bvhx", td_tmpdir());
    snprintf(args, sizeof args, "convert '%s' '%s'", real, p);
    expect_one_line_error(p, args);
    snprintf(p, sizeof p, "/nonexistent-dir-skeltrack/out.trc");
    snprintf(args, sizeof args, "convert '%s' '%s'", real, p);
    expect_one_line_error(p, args);
}

/* The held standing start (the default; --no-init-hold switches it off): on
 * a synthetic subject standing as the template, the start held to it leaves
 * the markers' offsets, and so the joints, closer to the truth than the free
 * fit (tuning seed 670 of docs/results.md); --init-hold is the default. */
static void test_track_init_hold(void **state)
{
    double e_free, e_held, e_flag;
    (void)state;
    assert_int_equal(run_tmp("synth --model human --motion mixed --seconds 8 --seed 670 --out %s/hold.c3d --truth %s/hold.csv"), 0);
    assert_int_equal(run_tmp("track --model human --init tpose --no-init-hold --in %s/hold.c3d --truth %s/hold.csv"), 0);
    e_free = field("joint_error_mean_m");
    assert_int_equal(run_tmp("track --model human --init tpose --in %s/hold.c3d --truth %s/hold.csv"), 0);
    e_held = field("joint_error_mean_m");
    assert_true(field("labeling_accuracy") >= 0.995);
    assert_int_equal(run_tmp("track --model human --init tpose --init-hold --in %s/hold.c3d --truth %s/hold.csv"), 0);
    e_flag = field("joint_error_mean_m");
    assert_true(e_held < 0.015);
    assert_true(e_held < 0.7 * e_free);
    assert_true(e_flag == e_held);
}

/* The travel measure of `track`: a synthetic walk tracked from its truth
 * moves in enough windows to count, and faces (hips and feet) where it goes
 * in every one of them; a sign error in the measure fails both counts. */
static void test_track_travel(void **state)
{
    (void)state;
    assert_int_equal(run_tmp("synth --model human --motion walk --seconds 8 --seed 671 --out %s/walk.c3d --truth %s/walk.csv"), 0);
    assert_int_equal(run_tmp("track --model human --init oracle --in %s/walk.c3d --truth %s/walk.csv"), 0);
    assert_true(field("travel_windows") >= 20.0);
    assert_true(field("travel_facing_backward") == 0.0);
    assert_true(field("travel_feet_backward") == 0.0);
}

/* A standing start on a striding subject is not turned round: on walk seed
 * 762 (a tuning recording of docs/results.md, session 8) the best coarse fit
 * faces away from the feet and scores about 4 times better than the one
 * facing them; the feet decide whatever the coarse scores (turned round: 26 cm mean
 * joint error; right: 3 cm). */
static void test_track_striding_start(void **state)
{
    (void)state;
    assert_int_equal(run_tmp("synth --model human --motion walk --seconds 2 --seed 762 --out %s/stride.c3d --truth %s/stride.csv"), 0);
    assert_int_equal(run_tmp("track --model human --init tpose --in %s/stride.c3d --truth %s/stride.csv"), 0);
    assert_true(field("joint_error_mean_m") < 0.08);
}

static void test_models(void **state)
{
    (void)state;
    assert_int_equal(run("models"), 0);
    assert_non_null(strstr(out_buf, "model: sheep "));
    assert_non_null(strstr(out_buf, "model: human "));
    assert_non_null(strstr(out_buf, "dof="));
    assert_int_equal(run("models sheep"), 0);
    assert_non_null(strstr(out_buf, "model: sheep\n"));
    assert_non_null(strstr(out_buf, "\nsegment: 0 "));
    assert_non_null(strstr(out_buf, " lf_hoof "));
    assert_non_null(strstr(out_buf, " head_end "));
    assert_true((int)field("dof") == 3 + 3 * (int)field("segments"));
    assert_int_equal(run("models human"), 0);
    assert_non_null(strstr(out_buf, " l_ankle "));
    assert_non_null(strstr(out_buf, " head_end "));
    expect_one_line_error("no-such-model", "models no-such-model");
    /* --write, with --scale: a model file the tracker reads */
    {
        char a[1200];
        snprintf(a, sizeof a, "models human --write %s/arms.model --scale forelimb=0.9 --scale trunk=1.05",
                 td_tmpdir());
        assert_int_equal(run(a), 0);
        snprintf(a, sizeof a, "models %s/arms.model", td_tmpdir());
        assert_int_equal(run(a), 0);
        assert_non_null(strstr(out_buf, "model: human\n"));
        /* the built-in forearm is 0.255 m long */
        assert_non_null(strstr(out_buf, " l_forearm parent=l_upperarm length_m=0.230 "));
    }
    expect_one_line_error("models", "models human --scale forelimb=0.9");
    expect_one_line_error("models", "models human --write x.model --scale wing=0.9");
    expect_one_line_error("models", "models human --write x.model --scale forelimb=9");
    expect_one_line_error("models", "models --write x.model");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_usage),
        cmocka_unit_test(test_info_cmu),
        cmocka_unit_test(test_info_manifest),
        cmocka_unit_test(test_info_bad_input),
        cmocka_unit_test(test_convert_c3d_trc_c3d),
        cmocka_unit_test(test_convert_trc_c3d_trc),
        cmocka_unit_test(test_convert_errors),
        cmocka_unit_test(test_track_init_hold), cmocka_unit_test(test_track_travel),
        cmocka_unit_test(test_track_striding_start),
        cmocka_unit_test(test_models),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
