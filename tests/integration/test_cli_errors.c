/*
 * test_cli_errors.c - the error contract of build/skeltrack (DESIGN.md,
 * "Command line"): every subcommand given bad input (missing, empty or
 * corrupt files, unknown options, missing required options, bad numbers,
 * unknown models or motions, unwritable output paths) prints exactly one
 * line on stderr, "skeltrack: ...", that names the file or option at fault,
 * and exits non-zero; it never dies of a signal and never exits 0 after
 * failing.
 *
 * One cmocka test per case (the table CASES below). In a case's arguments
 * "@" stands for this binary's scratch directory, where the group setup
 * writes the fixtures: a small valid recording (good.c3d, good.csv), empty
 * and corrupt C3D/TRC files, an empty and a corrupt model file. A case whose
 * command is known to break the contract carries the reason in `known`: it
 * is skipped with that message (a fix in sim/ turns it into a pass; the
 * message then says so).
 *
 * The binary is $BUILD/skeltrack (BUILD defaults to "build").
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

#define OUT_MAX (1 << 16)

typedef struct {
    const char *name;
    const char *args;   /* "@" = scratch directory */
    const char *needle; /* what the error line must name ("@" expanded too) */
    const char *known;  /* non-NULL: the command is known to break the contract */
} cli_case_t;

#define GOOD "--in @/good.c3d"
#define TRACK "track --model sheep --init tpose " GOOD
#define SYNTH "synth --model sheep --seconds 0.2 --out @/s.c3d"

static const cli_case_t CASES[] = {
    /* the program */
    {"unknown_command", "frobnicate", "frobnicate", NULL},
    /* info */
    {"info_missing_file", "info @/missing.c3d", "@/missing.c3d", NULL},
    {"info_empty_c3d", "info @/empty.c3d", "@/empty.c3d", NULL},
    {"info_empty_trc", "info @/empty.trc", "@/empty.trc", NULL},
    {"info_corrupt_c3d", "info @/corrupt.c3d", "@/corrupt.c3d", NULL},
    {"info_corrupt_trc", "info @/corrupt.trc", "@/corrupt.trc", NULL},
    {"info_truncated_c3d", "info @/truncated.c3d", "@/truncated.c3d", NULL},
    {"info_unknown_option", "info --bogus @/good.c3d", "--bogus", NULL},
    {"info_no_file", "info", "FILE", NULL},
    /* convert */
    {"convert_missing_file", "convert @/missing.c3d @/o.trc", "@/missing.c3d", NULL},
    {"convert_empty_trc", "convert @/empty.trc @/o.c3d", "@/empty.trc", NULL},
    {"convert_corrupt_c3d", "convert @/corrupt.c3d @/o.trc", "@/corrupt.c3d", NULL},
    {"convert_unwritable_out", "convert @/good.c3d /nonexistent/dir/x.c3d", "/nonexistent/dir/x.c3d", NULL},
    {"convert_unknown_extension", "convert @/good.c3d @/o.xyz", "@/o.xyz", NULL},
    {"convert_unknown_option", "convert --bogus @/good.c3d @/o.trc", "--bogus", NULL},
    {"convert_missing_out", "convert @/good.c3d", "OUT", NULL},
    /* models */
    {"models_unknown_model", "models nosuchmodel", "nosuchmodel", NULL},
    {"models_corrupt_model_file", "models @/corrupt.model", "@/corrupt.model", NULL},
    {"models_empty_model_file", "models @/empty.model", "@/empty.model", NULL},
    {"models_unknown_option", "models --bogus", "--bogus", NULL},
    /* synth */
    {"synth_negative_seconds", "synth --model sheep --seconds -1 --out @/s.c3d", "--seconds", NULL},
    {"synth_zero_seconds", "synth --model sheep --seconds 0 --out @/s.c3d", "--seconds", NULL},
    {"synth_seconds_not_a_number", "synth --model sheep --seconds abc --out @/s.c3d", "--seconds", NULL},
    {"synth_missing_seconds", "synth --model sheep --out @/s.c3d", "--seconds", NULL},
    {"synth_zero_markers", SYNTH " --markers 0", "--markers", NULL},
    {"synth_markers_not_a_number", SYNTH " --markers many", "--markers", NULL},
    {"synth_zero_rate", SYNTH " --rate 0", "--rate", NULL},
    {"synth_negative_seed", SYNTH " --seed -5", "--seed", NULL},
    {"synth_occlusion_over_one", SYNTH " --occlusion 2", "--occlusion", NULL},
    {"synth_negative_noise", SYNTH " --noise-mm -1", "--noise-mm", NULL},
    {"synth_negative_ghosts", SYNTH " --ghosts -1", "--ghosts", NULL},
    {"synth_unknown_model", "synth --model nosuchmodel --seconds 0.2 --out @/s.c3d", "nosuchmodel", NULL},
    {"synth_corrupt_model_file", "synth --model @/corrupt.model --seconds 0.2 --out @/s.c3d", "@/corrupt.model", NULL},
    {"synth_unknown_motion", SYNTH " --motion moonwalk", "moonwalk", NULL},
    {"synth_unwritable_out", "synth --model sheep --seconds 0.2 --out /nonexistent/dir/x.c3d", "/nonexistent/dir/x.c3d",
     NULL},
    {"synth_unwritable_truth", SYNTH " --truth /nonexistent/dir/t.csv", "/nonexistent/dir/t.csv", NULL},
    {"synth_unknown_option", SYNTH " --bogus", "--bogus", NULL},
    {"synth_trailing_unknown_flag", SYNTH " --bogus", "unknown option", NULL},
    {"synth_trailing_option_without_value", SYNTH " --seed", "needs a value", NULL},
    {"synth_missing_model", "synth --seconds 0.2 --out @/s.c3d", "--model", NULL},
    {"synth_option_without_value", "synth --model sheep --seconds 0.2 --out", "--out", NULL},
    {"synth_missing_motion_bvh", SYNTH " --model human --motion-bvh @/missing.bvh", "@/missing.bvh", NULL},
    /* track */
    {"track_missing_file", "track --model sheep --init tpose --in @/missing.c3d", "@/missing.c3d", NULL},
    {"track_empty_trc", "track --model sheep --init tpose --in @/empty.trc", "@/empty.trc", NULL},
    {"track_corrupt_c3d", "track --model sheep --init tpose --in @/corrupt.c3d", "@/corrupt.c3d", NULL},
    {"track_corrupt_trc", "track --model sheep --init tpose --in @/corrupt.trc", "@/corrupt.trc", NULL},
    {"track_unknown_model", "track --model nosuchmodel --init tpose " GOOD, "nosuchmodel", NULL},
    {"track_corrupt_model_file", "track --model @/corrupt.model --init tpose " GOOD, "@/corrupt.model", NULL},
    {"track_unknown_init", "track --model sheep --init bogus " GOOD, "bogus", NULL},
    {"track_unknown_option", TRACK " --bogus", "--bogus", NULL},
    {"track_missing_model", "track --init tpose " GOOD, "--model", NULL},
    {"track_missing_in", "track --model sheep --init tpose", "--in", NULL},
    {"track_option_without_value", TRACK " --out", "--out", NULL},
    {"track_oracle_without_truth", "track --model sheep --init oracle " GOOD, "--truth", NULL},
    {"track_missing_truth", TRACK " --truth @/missing.csv", "@/missing.csv", NULL},
    {"track_corrupt_truth", TRACK " --truth @/corrupt.trc", "@/corrupt.trc", NULL},
    {"track_missing_in_extra", TRACK " --in-extra @/missing.trc", "@/missing.trc", NULL},
    {"track_unwritable_out", TRACK " --out /nonexistent/dir/x.c3d", "/nonexistent/dir/x.c3d", NULL},
    {"track_unwritable_joints", TRACK " --joints /nonexistent/dir/j.csv", "/nonexistent/dir/j.csv", NULL},
    {"track_unwritable_bvh", TRACK " --bvh /nonexistent/dir/s.bvh", "/nonexistent/dir/s.bvh", NULL},
    {"track_unwritable_report", TRACK " --report /nonexistent/dir/r.json", "/nonexistent/dir/r.json", NULL},
    {"track_negative_height", TRACK " --height -1", "--height", NULL},
    {"track_bad_up", TRACK " --up w", "--up", NULL},
    {"track_max_frames_not_a_number", TRACK " --max-frames abc", "--max-frames", NULL},
    {"track_negative_max_frames", TRACK " --max-frames -1", "--max-frames", NULL},
    {"track_seed_not_a_number", TRACK " --seed abc", "--seed", NULL},
    /* bench (its errors come before any measuring) */
    {"bench_negative_seconds", "bench --seconds -1", "--seconds", NULL},
    {"bench_seconds_not_a_number", "bench --seconds abc", "--seconds", NULL},
    {"bench_unknown_option", "bench --bogus", "--bogus", NULL},
    /* eval-init (skipped when this build has no such command) */
    {"evalinit_unknown_option", "eval-init --bogus", "--bogus", NULL},
    {"evalinit_missing_truth_option", "eval-init --model sheep --method kmeans " GOOD, "--truth", NULL},
    {"evalinit_unknown_method", "eval-init --model sheep --method bogus " GOOD " --truth @/good.csv", "bogus", NULL},
    {"evalinit_unknown_model", "eval-init --model nosuchmodel --method kmeans " GOOD " --truth @/good.csv",
     "nosuchmodel", NULL},
    {"evalinit_missing_file", "eval-init --model sheep --method kmeans --in @/missing.c3d --truth @/good.csv",
     "@/missing.c3d", NULL},
    {"evalinit_corrupt_c3d", "eval-init --model sheep --method kmeans --in @/corrupt.c3d --truth @/good.csv",
     "@/corrupt.c3d", NULL},
    {"evalinit_missing_truth_file", "eval-init --model sheep --method kmeans " GOOD " --truth @/missing.csv",
     "@/missing.csv", NULL},
    {"evalinit_zero_every", "eval-init --model sheep --method kmeans " GOOD " --truth @/good.csv --every 0", "--every",
     NULL},
    {"evalinit_unwritable_report",
     "eval-init --model sheep --method kmeans " GOOD " --truth @/good.csv --report /nonexistent/dir/r.json",
     "/nonexistent/dir/r.json", NULL},
    {"evalinit_seed_not_a_number", "eval-init --model sheep --method kmeans " GOOD " --truth @/good.csv --seed abc",
     "--seed", NULL},
    {"evalinit_max_frames_not_a_number",
     "eval-init --model sheep --method kmeans " GOOD " --truth @/good.csv --max-frames abc", "--max-frames",
     NULL},
    /* serve / replay (skipped when this build has no such command) */
    {"serve_unknown_option", "serve --bogus", "--bogus", NULL},
    {"replay_unknown_option", "replay --bogus", "--bogus", NULL},
    {"replay_missing_file", "replay @/missing.c3d --to 127.0.0.1:9", "@/missing.c3d", NULL},
};

static char bin[512];
static char tmp[512];
static char out_buf[OUT_MAX];
static char err_buf[OUT_MAX];

static void write_file(const char *name, const void *data, size_t n)
{
    char p[700];
    FILE *f;
    snprintf(p, sizeof p, "%s/%s", tmp, name);
    f = fopen(p, "wb");
    if (f == NULL || fwrite(data, 1, n, f) != n || fclose(f) != 0) {
        fprintf(stderr, "test_cli_errors: cannot write %s\n", p);
        exit(1);
    }
}

/* s with every "@" replaced by the scratch directory */
static void expand(const char *s, char *out, size_t cap)
{
    size_t n = 0, k;
    for (; *s != 0 && n + 1 < cap; s++) {
        if (*s == '@') {
            for (k = 0; tmp[k] != 0 && n + 1 < cap; k++) out[n++] = tmp[k];
        } else {
            out[n++] = *s;
        }
    }
    out[n] = 0;
}

/* Run "bin ARGS" with stdin from /dev/null; -1 when it did not exit
 * normally (a signal), else its exit status. */
static int run(const char *args)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s %s", bin, args);
    /* timeout(1): a command that hangs on bad input fails its case (124) */
    return td_run_cmd(tmp, cmd, 60U, out_buf, sizeof out_buf, err_buf, sizeof err_buf);
}

static int group_setup(void **state)
{
    const char *b = getenv("BUILD");
    struct stat st;
    char args[1200];
    static const char corrupt_trc[] =
        "PathFileType\t4\t(X/Y/Z)\tbroken.trc\n"
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
        "abc\tdef\t-3\tx\tparsecs\n"
        "Frame#\tTime\tA\n";
    static const char corrupt_model[] = "this is not a model\nsegment ??? 1 2 3\n";
    unsigned char junk[1024];
    size_t i;
    (void)state;
    snprintf(bin, sizeof bin, "%s/skeltrack", (b != NULL && b[0] != 0) ? b : "build");
    if (stat(bin, &st) != 0) {
        fprintf(stderr, "test_cli_errors: %s does not exist; run `make` (or `make test`) first\n", bin);
        return -1;
    }
    snprintf(tmp, sizeof tmp, "%s", td_tmpdir());
    write_file("empty.c3d", "", 0);
    write_file("empty.trc", "", 0);
    write_file("empty.model", "", 0);
    write_file("corrupt.trc", corrupt_trc, sizeof corrupt_trc - 1);
    write_file("corrupt.model", corrupt_model, sizeof corrupt_model - 1);
    /* a C3D header block whose parameter pointer points past the end */
    for (i = 0; i < sizeof junk; i++) junk[i] = (unsigned char)((i * 131U + 7U) & 0xFFU);
    junk[0] = 200;
    junk[1] = 0x50;
    write_file("corrupt.c3d", junk, sizeof junk);
    snprintf(args, sizeof args, "synth --model sheep --seconds 0.5 --seed 3 --out '%s/good.c3d' --truth '%s/good.csv'",
             tmp, tmp);
    if (run(args) != 0) {
        fprintf(stderr, "test_cli_errors: cannot make the fixture: %s\n", err_buf);
        return -1;
    }
    /* the valid recording cut in half */
    {
        char p[700];
        FILE *f;
        unsigned char *buf;
        size_t n;
        snprintf(p, sizeof p, "%s/good.c3d", tmp);
        f = fopen(p, "rb");
        if (f == NULL) return -1;
        buf = malloc(1 << 20);
        if (buf == NULL) return -1;
        n = fread(buf, 1, 1 << 20, f);
        fclose(f);
        write_file("truncated.c3d", buf, n / 2);
        free(buf);
    }
    return 0;
}

/* Whether the command (first word of args) exists: `skeltrack CMD --help`
 * exits 0. The program and the core commands always do. */
static int have_command(const char *args)
{
    static const char *const opt[] = {"eval-init", "serve", "replay"};
    static int known[3] = {-1, -1, -1};
    size_t i, n = strcspn(args, " ");
    char a[64];
    for (i = 0; i < 3; i++) {
        if (strlen(opt[i]) == n && strncmp(args, opt[i], n) == 0) {
            if (known[i] < 0) {
                snprintf(a, sizeof a, "%s --help", opt[i]);
                known[i] = run(a) == 0;
            }
            return known[i];
        }
    }
    return 1;
}

/* The contract; NULL when kept, else what is wrong (static buffer). */
static const char *violation(const cli_case_t *c, int rc, const char *needle)
{
    static char why[1200];
    size_t n = strlen(err_buf);
    if (rc == -1) {
        snprintf(why, sizeof why, "died of a signal");
    } else if (rc == 124) {
        snprintf(why, sizeof why, "still running after 60 s (killed)");
    } else if (rc == 0) {
        snprintf(why, sizeof why, "exit status 0 (stderr: '%.300s')", err_buf);
    } else if (n == 0) {
        snprintf(why, sizeof why, "exit %d with nothing on stderr", rc);
    } else if (td_count_lines(err_buf) != 1 || err_buf[n - 1] != '\n') {
        snprintf(why, sizeof why, "exit %d with %d lines on stderr: '%.400s'", rc, td_count_lines(err_buf), err_buf);
    } else if (strncmp(err_buf, "skeltrack: ", 11) != 0) {
        snprintf(why, sizeof why, "the line does not start with 'skeltrack: ': '%.300s'", err_buf);
    } else if (strstr(err_buf, needle) == NULL) {
        snprintf(why, sizeof why, "the line does not name '%s': '%.300s'", needle, err_buf);
    } else if (n < strlen("skeltrack: ") + strlen(needle) + 8) {
        snprintf(why, sizeof why, "the line names '%s' but not the problem: '%.300s'", needle, err_buf);
    } else {
        return NULL;
    }
    (void)c;
    return why;
}

static void test_case(void **state)
{
    const cli_case_t *c = *state;
    char args[2048], needle[700];
    const char *why;
    int rc;
    expand(c->args, args, sizeof args);
    expand(c->needle, needle, sizeof needle);
    if (!have_command(c->args)) {
        print_message("skeltrack has no command '%.*s' in this build\n", (int)strcspn(c->args, " "), c->args);
        skip();
    }
    rc = run(args);
    why = violation(c, rc, needle);
    if (why != NULL && c->known != NULL) {
        print_message("known problem: skeltrack %s: %s (%s)\n", c->args, c->known, why);
        skip();
    }
    if (why == NULL && c->known != NULL) {
        print_message("note: skeltrack %s now keeps the contract; drop its `known` entry\n", c->args);
    }
    if (why != NULL) {
        fail_msg("skeltrack %s: %s", args, why);
    }
}

int main(void)
{
    enum { N = sizeof CASES / sizeof CASES[0] };
    struct CMUnitTest tests[N];
    size_t i;
    for (i = 0; i < N; i++) {
        tests[i].name = CASES[i].name;
        tests[i].test_func = test_case;
        tests[i].setup_func = NULL;
        tests[i].teardown_func = NULL;
        tests[i].initial_state = (void *)&CASES[i];
    }
    return cmocka_run_group_tests(tests, group_setup, NULL);
}
