/*
 * test_plot.c - `skeltrack plot` and `track --frame-log` from the outside:
 * a short synthetic human walk is tracked with the update step on and off,
 * then every kind of figure is drawn and its SVG checked for what a reader
 * needs (title, axis labels with units, tick labels, legend) and for the
 * data (the number of polyline points equals the number of samples, the
 * bar labels carry the report's and the paper's shares). Bad input must give
 * exactly one line `skeltrack: FILE: reason` and exit 1.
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

#define OUT_MAX (1 << 22)

static char bin[512];
static char out_buf[OUT_MAX];
static char err_buf[OUT_MAX];
static char svg[OUT_MAX];
static char dir[600];

/* Run "bin ARGS", capture stdout and stderr; the exit status or -1. */
static int run(const char *args)
{
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "%s %s", bin, args);
    return td_run_cmd(dir, cmd, 0U, out_buf, sizeof out_buf, err_buf, sizeof err_buf);
}

static int count_str(const char *hay, const char *needle)
{
    int n = 0;
    const char *p = hay;
    size_t k = strlen(needle);
    while ((p = strstr(p, needle)) != NULL) {
        n++;
        p += k;
    }
    return n;
}

/* Points of all polylines in the clipped data groups plus their single-point
 * circles: every sample a series drew. */
static long count_series_points(const char *s)
{
    long n = 0;
    const char *g = s;
    while ((g = strstr(g, "<g clip-path=")) != NULL) {
        const char *end = strstr(g, "</g>");
        const char *p = g;
        if (end == NULL) {
            break;
        }
        while ((p = strstr(p, "<polyline points=\"")) != NULL && p < end) {
            const char *q = p + strlen("<polyline points=\"");
            n++;
            for (; *q != '"' && *q != 0; q++) {
                n += *q == ' ';
            }
            p = q;
        }
        p = g;
        while ((p = strstr(p, "<circle")) != NULL && p < end) {
            n++;
            p++;
        }
        g = end;
    }
    return n;
}

/* Assert stderr is exactly one line starting "skeltrack: <path>: ". */
static void assert_one_line_naming(const char *path)
{
    char pre[1024];
    snprintf(pre, sizeof pre, "skeltrack: %s: ", path);
    if (strncmp(err_buf, pre, strlen(pre)) != 0) {
        print_error("stderr does not start with '%s':\n%s\n", pre, err_buf);
        fail();
    }
    assert_int_equal(td_count_lines(err_buf), 1);
}

/* Column index of name in the CSV header line, or -1. */
static int header_col(const char *csv, const char *name)
{
    int c = 0;
    const char *p = csv;
    size_t k = strlen(name);
    while (*p && *p != '\n') {
        if (strncmp(p, name, k) == 0 && (p[k] == ',' || p[k] == '\n' || p[k] == '\r')) {
            return c;
        }
        while (*p && *p != ',' && *p != '\n') p++;
        if (*p == ',') {
            p++;
            c++;
        }
    }
    return -1;
}

/* Per data row: 1 when cell `col` is non-empty (and, with positive, > 0).
 * Returns the number of rows; flags in has[]. */
static long cells_present(const char *csv, int col, int positive, unsigned char *has, long cap)
{
    const char *p = strchr(csv, '\n');
    long r = 0;
    while (p != NULL && p[1] != 0 && r < cap) {
        const char *q = p + 1;
        int c = 0;
        while (c < col && *q && *q != '\n') {
            if (*q == ',') c++;
            q++;
        }
        has[r] = (c == col && *q != ',' && *q != '\n' && *q != 0) && (!positive || strtod(q, NULL) > 0.0);
        r++;
        p = strchr(q, '\n');
    }
    return r;
}

static char path_h[700], path_hj[700], path_hj0[700], path_hl[700], path_hf[700], path_hf0[700], path_truth[700];

static int setup(void **state)
{
    char args[4096];
    (void)state;
    if (td_cli_bin(bin, sizeof bin, "test_plot") != 0) {
        return -1;
    }
    snprintf(dir, sizeof dir, "%s", td_tmpdir());
    snprintf(path_h, sizeof path_h, "%s/h.c3d", dir);
    snprintf(path_truth, sizeof path_truth, "%s/h.truth.csv", dir);
    snprintf(path_hj, sizeof path_hj, "%s/h.joints.csv", dir);
    snprintf(path_hj0, sizeof path_hj0, "%s/h0.joints.csv", dir);
    snprintf(path_hl, sizeof path_hl, "%s/h.labeled.c3d", dir);
    snprintf(path_hf, sizeof path_hf, "%s/h.frames.csv", dir);
    snprintf(path_hf0, sizeof path_hf0, "%s/h0.frames.csv", dir);
    snprintf(args, sizeof args, "synth --model human --motion walk --seconds 4 --seed 77 --out '%s' --truth '%s'", path_h,
             path_truth);
    if (run(args) != 0) {
        fprintf(stderr, "test_plot: synth failed: %s\n", err_buf);
        return -1;
    }
    snprintf(args, sizeof args, "track --model human --init tpose --in '%s' --out '%s' --joints '%s' --frame-log '%s' --quiet",
             path_h, path_hl, path_hj, path_hf);
    if (run(args) != 0) {
        fprintf(stderr, "test_plot: track failed: %s\n", err_buf);
        return -1;
    }
    snprintf(args, sizeof args, "track --model human --init tpose --no-update --in '%s' --joints '%s' --frame-log '%s' --quiet",
             path_h, path_hj0, path_hf0);
    if (run(args) != 0) {
        fprintf(stderr, "test_plot: track --no-update failed: %s\n", err_buf);
        return -1;
    }
    return 0;
}

static unsigned char has_a[100000], has_b[100000];

static void test_frame_log(void **state)
{
    static char csv[OUT_MAX];
    long rows, i, valid = 0;
    (void)state;
    td_read_all(path_hf, csv, sizeof csv);
    assert_true(strncmp(csv, "frame,time_s,status,flags,pose_valid,n_obs,n_labeled,n_ghosts,n_markers,cost_m2,lambda50_m2\n",
                        strlen("frame,time_s,status,flags,pose_valid,n_obs,n_labeled,n_ghosts,n_markers,cost_m2,lambda50_m2\n")) == 0);
    /* 4 s at 100 Hz: a row a frame */
    assert_int_equal(td_count_lines(csv), 401);
    rows = cells_present(csv, 10, 1, has_a, 100000);
    assert_int_equal(rows, 400);
    for (i = 0; i < rows; i++) valid += has_a[i];
    assert_true(valid > 350);
    /* deterministic: a second run writes the same bytes */
    {
        static char csv2[OUT_MAX];
        char args[2048], p2[700];
        snprintf(p2, sizeof p2, "%s/h.frames2.csv", dir);
        snprintf(args, sizeof args, "track --model human --init tpose --in '%s' --frame-log '%s' --quiet", path_h, p2);
        assert_int_equal(run(args), 0);
        td_read_all(p2, csv2, sizeof csv2);
        assert_string_equal(csv, csv2);
    }
}

static void test_velocity(void **state)
{
    static char csv[OUT_MAX];
    char args[4096], out[700];
    long ra, rb, i, expect = 0;
    int col;
    (void)state;
    snprintf(out, sizeof out, "%s/vel.svg", dir);
    snprintf(args, sizeof args,
             "plot velocity --joint l_elbow --in '%s' --label 'update on' --in '%s' --label 'update off' -o '%s'", path_hj,
             path_hj0, out);
    assert_int_equal(run(args), 0);
    assert_string_equal(err_buf, "");
    td_read_all(out, svg, sizeof svg);
    assert_non_null(strstr(svg, "<svg xmlns=\"http://www.w3.org/2000/svg\""));
    assert_non_null(strstr(svg, "Velocity of joint l_elbow"));
    assert_non_null(strstr(svg, ">time (s)</text>"));
    assert_non_null(strstr(svg, ">speed of l_elbow (m/s)</text>"));
    assert_non_null(strstr(svg, ">update on (mean |dv/dt| "));
    assert_non_null(strstr(svg, ">update off (mean |dv/dt| "));
    assert_non_null(strstr(svg, ">0.0</text>")); /* a y tick label */
    assert_non_null(strstr(svg, "</svg>"));
    /* one sample per frame pair with both positions, per run */
    td_read_all(path_hj, csv, sizeof csv);
    col = header_col(csv, "l_elbow.x");
    assert_true(col > 1);
    ra = cells_present(csv, col, 0, has_a, 100000);
    for (i = 1; i < ra; i++) expect += has_a[i] && has_a[i - 1];
    td_read_all(path_hj0, csv, sizeof csv);
    rb = cells_present(csv, col, 0, has_b, 100000);
    for (i = 1; i < rb; i++) expect += has_b[i] && has_b[i - 1];
    assert_int_equal(ra, 400);
    assert_true(expect > 700);
    assert_int_equal(count_series_points(svg), expect);
    /* a time window keeps fewer points; a component gives a signed axis */
    snprintf(args, sizeof args, "plot velocity --joint l_elbow --in '%s' --from 1 --to 2 --component z -o '%s'", path_hj, out);
    assert_int_equal(run(args), 0);
    td_read_all(out, svg, sizeof svg);
    assert_non_null(strstr(svg, ">l_elbow velocity z (m/s)</text>"));
    assert_true(count_series_points(svg) <= 101 && count_series_points(svg) >= 95);
}

static void test_lambda(void **state)
{
    static char csv[OUT_MAX];
    char args[4096], out[700];
    long r, i, expect = 0;
    (void)state;
    snprintf(out, sizeof out, "%s/lam.svg", dir);
    snprintf(args, sizeof args, "plot lambda --in '%s' --label 'update on' --in '%s' --label 'update off' -o '%s'", path_hf,
             path_hf0, out);
    assert_int_equal(run(args), 0);
    td_read_all(out, svg, sizeof svg);
    assert_non_null(strstr(svg, "over time</text>"));
    assert_non_null(strstr(svg, "(m\xc2\xb2, log scale)</text>"));
    assert_non_null(strstr(svg, ">update on (mean "));
    assert_non_null(strstr(svg, ">update off (mean "));
    assert_non_null(strstr(svg, ">0.001</text>") != NULL ? strstr(svg, ">0.001</text>") : strstr(svg, ">0.0001</text>"));
    td_read_all(path_hf, csv, sizeof csv);
    r = cells_present(csv, 10, 1, has_a, 100000);
    for (i = 0; i < r; i++) expect += has_a[i];
    td_read_all(path_hf0, csv, sizeof csv);
    r = cells_present(csv, 10, 1, has_b, 100000);
    for (i = 0; i < r; i++) expect += has_b[i];
    assert_int_equal(count_series_points(svg), expect);
    /* deterministic */
    {
        static char svg2[OUT_MAX];
        char out2[700];
        snprintf(out2, sizeof out2, "%s/lam2.svg", dir);
        snprintf(args, sizeof args, "plot lambda --in '%s' --label 'update on' --in '%s' --label 'update off' -o '%s'", path_hf,
                 path_hf0, out2);
        assert_int_equal(run(args), 0);
        td_read_all(out2, svg2, sizeof svg2);
        assert_string_equal(svg, svg2);
    }
    /* --linear */
    snprintf(args, sizeof args, "plot lambda --in '%s' --linear -o '%s'", path_hf, out);
    assert_int_equal(run(args), 0);
    td_read_all(out, svg, sizeof svg);
    assert_null(strstr(svg, "log scale"));
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

static void test_init_bars(void **state)
{
    char args[4096], rep[700], out[700];
    (void)state;
    snprintf(rep, sizeof rep, "%s/kmeans.json", dir);
    snprintf(out, sizeof out, "%s/t2.svg", dir);
    write_file(rep, "{\"method\": \"kmeans\", \"recording\": \"x.c3d\", \"frames_evaluated\": 200, \"every\": 10,\n"
                    " \"measure\": \"feet\", \"thresholds_m\": [0.03, 0.05, 0.07, 0.1],\n"
                    " \"within\": [0.125, 0.5, 0.625, 0.9], \"within_count\": [25, 100, 125, 180], \"failed\": 7,\n"
                    " \"time_ms\": {\"median\": 1.5, \"max\": 4.0}}\n");
    snprintf(args, sizeof args, "plot init --report '%s' -o '%s'", rep, out);
    assert_int_equal(run(args), 0);
    td_read_all(out, svg, sizeof svg);
    assert_non_null(strstr(svg, "Table II"));
    assert_non_null(strstr(svg, ">&lt; 3 cm</text>"));
    assert_non_null(strstr(svg, ">&lt; 10 cm</text>"));
    /* ours */
    assert_non_null(strstr(svg, ">12.5%</text>"));
    assert_non_null(strstr(svg, ">50.0%</text>"));
    assert_non_null(strstr(svg, ">90.0%</text>"));
    /* the paper's Table II */
    assert_non_null(strstr(svg, ">13.9%</text>"));
    assert_non_null(strstr(svg, ">48.3%</text>"));
    assert_non_null(strstr(svg, ">80.7%</text>"));
    assert_non_null(strstr(svg, "200 start frames, 7 declined"));
    assert_non_null(strstr(svg, ">start frames within the threshold (%)</text>"));
    /* 4 bars each + 1 legend box each */
    assert_int_equal(count_str(svg, "fill=\"#1f77b4\""), 5);
    assert_int_equal(count_str(svg, "fill=\"#9a9a9a\""), 5);
    /* all joints -> Table I by default; its 15 cm has no bar of ours */
    write_file(rep, "{\"method\": \"tpose\", \"measure\": \"all_joints\", \"frames_evaluated\": 10, \"failed\": 0,"
                    " \"thresholds_m\": [0.03, 0.05, 0.07, 0.1], \"within\": [0, 0.1, 0.2, 0.3]}");
    assert_int_equal(run(args), 0);
    td_read_all(out, svg, sizeof svg);
    assert_non_null(strstr(svg, ">89.3%</text>"));
    assert_non_null(strstr(svg, ">22.3%</text>"));
    assert_non_null(strstr(svg, ">&lt; 15 cm</text>"));
    assert_int_equal(count_str(svg, ">n/a</text>"), 2); /* ours at 15 cm, the paper's at 3 cm */
    /* --paper none: our bars alone */
    snprintf(args, sizeof args, "plot init --report '%s' --paper none -o '%s'", rep, out);
    assert_int_equal(run(args), 0);
    td_read_all(out, svg, sizeof svg);
    assert_int_equal(count_str(svg, "fill=\"#9a9a9a\""), 0);
}

static void test_frame(void **state)
{
    char args[4096], out[700];
    (void)state;
    snprintf(out, sizeof out, "%s/frame.svg", dir);
    snprintf(args, sizeof args, "plot frame --labeled '%s' --joints '%s' --frame 200 -o '%s'", path_hl, path_hj, out);
    assert_int_equal(run(args), 0);
    td_read_all(out, svg, sizeof svg);
    assert_non_null(strstr(svg, "side view"));
    assert_non_null(strstr(svg, "top view"));
    assert_non_null(strstr(svg, ">height (m)</text>"));
    assert_non_null(strstr(svg, ">to the left (m)</text>"));
    assert_non_null(strstr(svg, "frame 200 (t = 2.000 s)"));
    assert_non_null(strstr(svg, "model human"));
    /* 21 bones per view (22 joints, one root), markers in both views */
    assert_true(count_str(svg, "<line x1=") >= 2 * 21);
    assert_true(count_str(svg, "stroke=\"black\"/>") >= 2 * 30);
    /* out of range */
    snprintf(args, sizeof args, "plot frame --labeled '%s' --joints '%s' --frame 9999 -o '%s'", path_hl, path_hj, out);
    assert_int_equal(run(args), 1);
    assert_one_line_naming(path_hj);
}

static void test_bench_plot(void **state)
{
    char args[4096], rep[700], out[700];
    (void)state;
    snprintf(rep, sizeof rep, "%s/results.json", dir);
    snprintf(out, sizeof out, "%s/bm.svg", dir);
    write_file(rep, "{\"sizeof_tracker_bytes\": 1000, \"cases\": [\n"
                    "{\"name\": \"a\", \"sweep\": \"main\", \"markers\": 36, \"segments\": 17, \"p50_us\": 100, \"p90_us\": 150},\n"
                    "{\"name\": \"m12\", \"sweep\": \"markers\", \"markers\": 12, \"segments\": 17, \"p50_us\": 70, \"p90_us\": 90, \"instructions_per_frame\": 900000},\n"
                    "{\"name\": \"m64\", \"sweep\": \"markers\", \"markers\": 64, \"segments\": 17, \"p50_us\": 130, \"p90_us\": 190, \"instructions_per_frame\": 1800000},\n"
                    "{\"name\": \"m36\", \"sweep\": \"markers\", \"markers\": 36, \"segments\": 17, \"p50_us\": 100, \"p90_us\": 140, \"instructions_per_frame\": 1300000},\n"
                    "{\"name\": \"s20\", \"sweep\": \"segments\", \"markers\": 36, \"segments\": 20, \"p50_us\": 120, \"p90_us\": null}\n"
                    "]}\n");
    snprintf(args, sizeof args, "plot bench --in '%s' --x markers -o '%s'", rep, out);
    assert_int_equal(run(args), 0);
    td_read_all(out, svg, sizeof svg);
    assert_non_null(strstr(svg, ">markers on the subject</text>"));
    assert_non_null(strstr(svg, ">instructions per frame (millions)</text>"));
    assert_non_null(strstr(svg, "wall-clock time per frame"));
    /* three sweep points in each of three series (instructions, p90, p50) */
    assert_int_equal(count_series_points(svg), 9);
    /* only one segments case: not a sweep */
    snprintf(args, sizeof args, "plot bench --in '%s' --x segments -o '%s'", rep, out);
    assert_int_equal(run(args), 1);
    assert_one_line_naming(rep);
}

static void test_errors(void **state)
{
    char args[4096], out[700], bad[700];
    (void)state;
    snprintf(out, sizeof out, "%s/err.svg", dir);
    /* missing input */
    snprintf(bad, sizeof bad, "%s/no_such.csv", dir);
    snprintf(args, sizeof args, "plot velocity --joint l_elbow --in '%s' -o '%s'", bad, out);
    assert_int_equal(run(args), 1);
    assert_one_line_naming(bad);
    /* unknown joint */
    snprintf(args, sizeof args, "plot velocity --joint no_joint --in '%s' -o '%s'", path_hj, out);
    assert_int_equal(run(args), 1);
    assert_one_line_naming(path_hj);
    assert_non_null(strstr(err_buf, "no_joint"));
    /* a joint CSV is not a frame log */
    snprintf(args, sizeof args, "plot lambda --in '%s' -o '%s'", path_hj, out);
    assert_int_equal(run(args), 1);
    assert_one_line_naming(path_hj);
    /* broken JSON: the line is named */
    snprintf(bad, sizeof bad, "%s/broken.json", dir);
    write_file(bad, "{\"method\": \"kmeans\",\n \"within\": [0.1, }\n");
    snprintf(args, sizeof args, "plot init --report '%s' -o '%s'", bad, out);
    assert_int_equal(run(args), 1);
    assert_one_line_naming(bad);
    assert_non_null(strstr(err_buf, "line 2:"));
    /* JSON without the arrays */
    write_file(bad, "{\"method\": \"kmeans\"}");
    assert_int_equal(run(args), 1);
    assert_one_line_naming(bad);
    /* shares outside [0, 1] */
    write_file(bad, "{\"thresholds_m\": [0.05], \"within\": [48.3]}");
    assert_int_equal(run(args), 1);
    assert_one_line_naming(bad);
    /* output that cannot be written */
    snprintf(bad, sizeof bad, "%s/no_dir/x.svg", dir);
    snprintf(args, sizeof args, "plot lambda --in '%s' -o '%s'", path_hf, bad);
    assert_int_equal(run(args), 1);
    assert_one_line_naming(bad);
    /* usage errors: exit 2, one line */
    assert_int_equal(run("plot nonsense -o x.svg"), 2);
    assert_int_equal(td_count_lines(err_buf), 1);
    snprintf(args, sizeof args, "plot lambda --in '%s'", path_hf);
    assert_int_equal(run(args), 2);
    assert_int_equal(td_count_lines(err_buf), 1);
    assert_int_equal(run("plot --help"), 0);
    assert_non_null(strstr(out_buf, "velocity"));
    /* track --frame-log into a missing folder */
    snprintf(bad, sizeof bad, "%s/no_dir/f.csv", dir);
    snprintf(args, sizeof args, "track --model human --init tpose --in '%s' --frame-log '%s' --quiet", path_h, bad);
    assert_int_equal(run(args), 1);
    assert_one_line_naming(bad);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_frame_log),
        cmocka_unit_test(test_velocity),
        cmocka_unit_test(test_lambda),
        cmocka_unit_test(test_init_bars),
        cmocka_unit_test(test_frame),
        cmocka_unit_test(test_bench_plot),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
