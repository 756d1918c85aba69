/*
 * test_posedb_cli.c - the pose database from the outside: `posedb build`
 * from synthetic motion, `posedb info` (and its refusals: another model, a
 * truncated or corrupted file), a short `track --init posedb` and
 * `eval-init --method posedb` (Table I measure) on a synthetic recording
 * whose seed is not in the database, the Table I protocol's index and
 * exclusion (posedb build --index/--stride, eval-init --frames/--index/
 * --exclude-source), and the one-line errors.
 *
 * The binary is $BUILD/skeltrack (BUILD defaults to "build"). Thresholds:
 * the database is small (two motions, one seed, 8 s) so the walk test
 * recording is near its poses: labeling >= 0.97, joint error after the first
 * second <= 6 cm, >= 80 % of the eval-init starts within 10 cm (measured:
 * 1.00, 2.5 cm, 100 %).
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
static char db_path[700];
static char rec_path[700];
static char truth_path[700];

static int run(const char *args)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s %s", bin, args);
    return td_run_cmd(td_tmpdir(), cmd, 0U, out_buf, sizeof out_buf, err_buf, sizeof err_buf);
}

static double field(const char *key)
{
    return td_field(out_buf, key);
}

static int setup(void **state)
{
    char args[3000];
    (void)state;
    if (td_cli_bin(bin, sizeof bin, "test_posedb_cli") != 0) {
        return -1;
    }
    snprintf(db_path, sizeof db_path, "%s/h.skdb", td_tmpdir());
    snprintf(rec_path, sizeof rec_path, "%s/walk.c3d", td_tmpdir());
    snprintf(truth_path, sizeof truth_path, "%s/walk.csv", td_tmpdir());
    snprintf(args, sizeof args, "posedb build --model human --from-synth walk,stand --seeds 601 --seconds 8 --out '%s' --quiet",
             db_path);
    if (run(args) != 0) {
        fprintf(stderr, "test_posedb_cli: posedb build failed: %s\n", err_buf);
        return -1;
    }
    snprintf(args, sizeof args, "synth --model human --motion walk --seconds 3 --seed 733 --out '%s' --truth '%s'",
             rec_path, truth_path);
    if (run(args) != 0) {
        fprintf(stderr, "test_posedb_cli: synth failed: %s\n", err_buf);
        return -1;
    }
    return 0;
}

static void test_build_and_info(void **state)
{
    char args[2000];
    double poses;
    (void)state;
    snprintf(args, sizeof args, "posedb build --model human --from-synth walk --seeds 601 --seconds 4 --thin 0 --out '%s/all.skdb'",
             td_tmpdir());
    assert_int_equal(run(args), 0);
    assert_int_equal((int)field("poses"), 400); /* 4 s at 100 Hz, nothing thinned */
    assert_int_equal((int)field("thinned"), 0);
    snprintf(args, sizeof args, "posedb build --model human --from-synth walk --seeds 601 --seconds 4 --thin 5 --out '%s/thin.skdb'",
             td_tmpdir());
    assert_int_equal(run(args), 0);
    poses = field("poses");
    assert_true(poses > 10.0 && poses < 200.0); /* a walk repeats: most frames are near-duplicates */
    assert_int_equal((int)(field("poses") + field("thinned")), 400);

    snprintf(args, sizeof args, "posedb info '%s' --model human", db_path);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out_buf, "\nmodel: human\n"));
    assert_non_null(strstr(out_buf, "\nsegments: 17\n"));
    assert_non_null(strstr(out_buf, "\nrecord_bytes: 140\n"));
    assert_non_null(strstr(out_buf, "\nchecksums: ok\n"));
    assert_true(field("poses") >= 20.0);
    assert_int_equal((long)field("bytes"), 64L + 140L * (long)field("poses"));
}

static void test_info_refuses(void **state)
{
    char args[2000], bad[700];
    FILE *in, *out;
    long n = 0;
    int c;
    (void)state;
    /* another model */
    snprintf(args, sizeof args, "posedb info '%s' --model sheep", db_path);
    assert_int_equal(run(args), 1);
    assert_int_equal(td_count_lines(err_buf), 1);
    assert_non_null(strstr(err_buf, "another model"));
    /* truncated copy, then a copy with one byte changed */
    snprintf(bad, sizeof bad, "%s/bad.skdb", td_tmpdir());
    in = fopen(db_path, "rb");
    out = fopen(bad, "wb");
    assert_non_null(in);
    assert_non_null(out);
    while ((c = fgetc(in)) != EOF && n < 1000) {
        fputc(c, out);
        n++;
    }
    fclose(in);
    fclose(out);
    snprintf(args, sizeof args, "posedb info '%s'", bad);
    assert_int_equal(run(args), 1);
    assert_int_equal(td_count_lines(err_buf), 1);
    assert_non_null(strstr(err_buf, "not a valid pose database"));
    in = fopen(db_path, "rb");
    out = fopen(bad, "wb");
    n = 0;
    while ((c = fgetc(in)) != EOF) {
        fputc(n == 500 ? (c ^ 0x10) : c, out);
        n++;
    }
    fclose(in);
    fclose(out);
    assert_int_equal(run(args), 1);
    assert_non_null(strstr(err_buf, "not a valid pose database"));
    /* track and eval-init refuse it too, in one line */
    snprintf(args, sizeof args, "track --model human --init posedb --posedb '%s' --in '%s' --quiet", bad, rec_path);
    assert_int_equal(run(args), 1);
    assert_int_equal(td_count_lines(err_buf), 1);
    snprintf(args, sizeof args, "track --model human --init posedb --posedb '%s/none.skdb' --in '%s' --quiet", td_tmpdir(),
             rec_path);
    assert_int_equal(run(args), 1);
    assert_int_equal(td_count_lines(err_buf), 1);
    assert_non_null(strstr(err_buf, "none.skdb"));
    /* given with another start (for the limb search), it is read and checked too */
    snprintf(args, sizeof args, "track --model human --init tpose --posedb '%s' --in '%s' --quiet", bad, rec_path);
    assert_int_equal(run(args), 1);
    assert_int_equal(td_count_lines(err_buf), 1);
    assert_non_null(strstr(err_buf, "not a valid pose database"));
    snprintf(args, sizeof args, "track --model sheep --init tpose --posedb '%s' --in '%s' --quiet", db_path, rec_path);
    assert_int_equal(run(args), 1);
    assert_non_null(strstr(err_buf, "another model"));
    /* usage errors */
    assert_int_equal(run("posedb build --model human --out x.skdb"), 2);
    assert_int_equal(td_count_lines(err_buf), 1);
    assert_int_equal(run("posedb frob"), 2);
    assert_int_equal(run("posedb build --model human --from-synth walk --drop-s 3 --out x.skdb"), 2);
}

static void test_track_posedb(void **state)
{
    char args[3000];
    (void)state;
    snprintf(args, sizeof args,
             "track --model human --init posedb --posedb '%s' --in '%s' --truth '%s' --report '%s/rep.json'", db_path,
             rec_path, truth_path, td_tmpdir());
    assert_int_equal(run(args), 0);
    assert_int_equal((int)field("init_frame"), 0);
    assert_true(field("labeling_accuracy") >= 0.97);
    assert_true(field("joint_error_mean_m") <= 0.06);
    assert_int_equal((int)field("lost_events"), 0);
    {
        char rep[700];
        snprintf(rep, sizeof rep, "%s/rep.json", td_tmpdir());
        td_read_all(rep, out_buf, sizeof out_buf);
        assert_non_null(strstr(out_buf, "\"method\": \"posedb\""));
    }
    /* the standing start with a database for the limb search */
    snprintf(args, sizeof args, "track --model human --init tpose --posedb '%s' --in '%s' --truth '%s'", db_path,
             rec_path, truth_path);
    assert_int_equal(run(args), 0);
    assert_true(field("labeling_accuracy") >= 0.97);
}

/* Any model: poses within the joint limits and a generic quadruped gait
 * (docs/posedb.md section 2) for the mouse model file; the gait refuses a
 * biped and an unknown gait, in one line. */
static void test_build_any_model(void **state)
{
    char args[2000];
    (void)state;
    snprintf(args, sizeof args,
             "posedb build --model models/mouse.model --from-limits 200 --seeds 601 --thin 0 --out '%s/ml.skdb'",
             td_tmpdir());
    assert_int_equal(run(args), 0);
    assert_int_equal((int)field("poses"), 200);
    snprintf(args, sizeof args,
             "posedb build --model models/mouse.model --from-gait walk,trot,bound,stand --seeds 601-602 --seconds 2 "
             "--out '%s/mg.skdb'",
             td_tmpdir());
    assert_int_equal(run(args), 0);
    assert_int_equal((int)(field("poses") + field("thinned")), 1600); /* 4 gaits x 2 seeds x 2 s x 100 Hz */
    assert_true(field("poses") > 50.0);
    snprintf(args, sizeof args, "posedb info '%s/mg.skdb' --model models/mouse.model", td_tmpdir());
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out_buf, "\nmodel: mouse\n"));
    assert_non_null(strstr(out_buf, "\nchecksums: ok\n"));
    snprintf(args, sizeof args, "posedb build --model human --from-gait walk --out '%s/x.skdb'", td_tmpdir());
    assert_int_equal(run(args), 1);
    assert_int_equal(td_count_lines(err_buf), 1);
    assert_non_null(strstr(err_buf, "quadruped"));
    snprintf(args, sizeof args, "posedb build --model models/mouse.model --from-gait gallop --out '%s/x.skdb'", td_tmpdir());
    assert_int_equal(run(args), 1);
    assert_int_equal(td_count_lines(err_buf), 1);
    assert_int_equal(run("posedb build --model human --from-limits 0 --out x.skdb"), 2);
}

static void test_evalinit_posedb(void **state)
{
    char args[3000];
    double n, w10;
    (void)state;
    snprintf(args, sizeof args,
             "eval-init --model human --method posedb --posedb '%s' --in '%s' --truth '%s' --every 30 --report '%s/ei.json'",
             db_path, rec_path, truth_path, td_tmpdir());
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out_buf, "\nmeasure: all_joints\n"));
    assert_non_null(strstr(out_buf, "5cm      7cm     10cm     15cm"));
    n = field("frames_evaluated");
    assert_int_equal((int)n, 10);
    assert_int_equal((int)field("failed"), 0);
    {
        const char *p = strstr(out_buf, "\ncount ");
        long fr, a, b, c, d;
        assert_non_null(p);
        assert_int_equal(sscanf(p, "\ncount %ld %ld %ld %ld %ld", &fr, &a, &b, &c, &d), 5);
        w10 = (double)c / n;
        assert_true(a <= b && b <= c && c <= d);
        assert_true(w10 >= 0.8);
    }
    assert_true(field("time_ms_median") > 0.0);
    {
        char rep[700];
        snprintf(rep, sizeof rep, "%s/ei.json", td_tmpdir());
        td_read_all(rep, out_buf, sizeof out_buf);
        assert_non_null(strstr(out_buf, "\"measure\": \"all_joints\""));
        assert_non_null(strstr(out_buf, "0.15"));
    }
}

/* The Table I protocol's pieces: posedb build --index/--stride and eval-init
 * --frames/--index/--exclude-source (the exclusion is a host-side filter of
 * the database, docs/posedb.md section 6). The database holds exactly the
 * test recording's poses (walk, seed 733, 3 s at 100 Hz, thin 0). */
static void test_index_exclude(void **state)
{
    char args[3000];
    char idx[700];
    char pdb[700];
    const char *p;
    double err;
    (void)state;
    snprintf(idx, sizeof idx, "%s/own.csv", td_tmpdir());
    snprintf(pdb, sizeof pdb, "%s/own.skdb", td_tmpdir());
    snprintf(args, sizeof args,
             "posedb build --model human --from-synth walk --seeds 733 --seconds 3 --thin 0 --index '%s' --out '%s'", idx,
             pdb);
    assert_int_equal(run(args), 0);
    assert_int_equal((int)field("poses"), 300);
    td_read_all(idx, out_buf, sizeof out_buf);
    assert_int_equal(td_count_lines(out_buf), 301);
    assert_non_null(strstr(out_buf, "pose,source,t_s\n0,synth:walk:733,0.0000\n1,synth:walk:733,0.0100\n"));
    assert_non_null(strstr(out_buf, "\n299,synth:walk:733,2.9900\n"));
    /* every fifth */
    snprintf(args, sizeof args, "posedb build --model human --from-synth walk --seeds 733 --seconds 3 --thin 0 --stride 5 --out '%s/s5.skdb'",
             td_tmpdir());
    assert_int_equal(run(args), 0);
    assert_int_equal((int)field("poses"), 60);
    /* nothing excluded: the test frame's own pose is there, the start finds it */
    snprintf(args, sizeof args,
             "eval-init --model human --method posedb --posedb '%s' --in '%s' --truth '%s' --frames 150,210 --per-frame "
             "--index '%s' --exclude-source synth:walk:999",
             pdb, rec_path, truth_path, idx);
    assert_int_equal(run(args), 0);
    assert_int_equal((int)field("frames_evaluated"), 2);
    assert_non_null(strstr(out_buf, "\nframe 150 "));
    p = strstr(out_buf, "\nframe 210 ");
    assert_non_null(p);
    assert_non_null(strstr(p, " excluded 0\n"));
    assert_int_equal(sscanf(strstr(p, " err ") + 5, "%lf", &err), 1);
    assert_true(err < 0.03); /* measured 1.2 cm (frame 150: 5.0 cm, a 1.4 % taller fit) */
    /* +-1 s of t = 1.5 s: frames 50..250 left out, 201 poses */
    snprintf(args, sizeof args,
             "eval-init --model human --method posedb --posedb '%s' --in '%s' --truth '%s' --frames 150 --per-frame "
             "--index '%s' --exclude-source synth:walk:733 --exclude-s 1",
             pdb, rec_path, truth_path, idx);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out_buf, " excluded 201\n"));
    assert_int_equal((int)field("posedb_poses"), 99);
    /* everything excluded, an index of another database, half the options */
    snprintf(args, sizeof args,
             "eval-init --model human --method posedb --posedb '%s' --in '%s' --truth '%s' --frames 150 "
             "--index '%s' --exclude-source synth:walk:733 --exclude-s 10",
             pdb, rec_path, truth_path, idx);
    assert_int_equal(run(args), 1);
    assert_int_equal(td_count_lines(err_buf), 1);
    assert_non_null(strstr(err_buf, "every pose of the database is excluded"));
    snprintf(args, sizeof args,
             "eval-init --model human --method posedb --posedb '%s' --in '%s' --truth '%s' --index '%s' --exclude-source x",
             db_path, rec_path, truth_path, idx);
    assert_int_equal(run(args), 1);
    assert_int_equal(td_count_lines(err_buf), 1);
    assert_non_null(strstr(err_buf, "not its index"));
    snprintf(args, sizeof args, "eval-init --model human --method posedb --posedb '%s' --in '%s' --truth '%s' --index '%s'",
             pdb, rec_path, truth_path, idx);
    assert_int_equal(run(args), 2);
    assert_int_equal(run("eval-init --model human --method posedb --in x.c3d --truth x.csv --frames 1,x"), 2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_build_and_info),
        cmocka_unit_test(test_info_refuses),
        cmocka_unit_test(test_track_posedb),
        cmocka_unit_test(test_evalinit_posedb),
        cmocka_unit_test(test_build_any_model),
        cmocka_unit_test(test_index_exclude),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
