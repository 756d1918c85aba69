/*
 * test_trc.c - the TRC reader and writer against every real TRC recording in
 * the shared data (MANIFEST.md facts), a write/read round trip, and corrupt
 * input (truncation, byte flips, empty and binary buffers) through
 * rec_read_trc_mem: either -1 with a message or 0 with a consistent result.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "rec.h"
#include "test_data.h"

typedef struct {
    const char *rel;
    int markers;   /* REC_MARKER points */
    int unlabeled; /* REC_UNLABELED points */
    long frames;
    double rate;
} trc_fact_t;

static const trc_fact_t facts[] = {
    {"trc/Gait2392_subject01_walk1.trc", 41, 0, 151, 60.0},
    {"trc/Gait2392_subject01_static.trc", 49, 0, 300, 60.0},
    {"trc/Hamner_subject02_running.trc", 41, 0, 600, 60.0},
    {"trc/Rajagopal_motion_capture_run.trc", 42, 0, 510, 100.0},
    {"trc/Rajagopal_motion_capture_walk.trc", 41, 0, 238, 100.0},
    {"trc/T.trc", 41, 0, 89, 30.0},
    {"trc/ballet_reduced.trc", 41, 0, 100, 30.0},
    {"trc/Gait.trc", 33, 0, 487, 100.0},
    {"mouse/MOS1aD_S2_M5_MC2_T2_TRM_5MMIN_E_labeled.trc", 11, 0, 10500, 300.0},
    {"mouse/MOS1aD_S2_M5_MC2_T2_TRM_5MMIN_E_unidentified.trc", 0, 58, 10500, 300.0},
};
#define N_FACTS (sizeof facts / sizeof facts[0])

/* A result of a successful read must be internally consistent. */
static void check_consistent(const rec_t *r)
{
    long f;
    int i;
    assert_true(r->n_points > 0);
    assert_true(r->n_frames > 0);
    assert_non_null(r->points);
    assert_non_null(r->xyz);
    assert_true(r->rate_hz > 0.0 && isfinite(r->rate_hz));
    for (i = 0; i < r->n_points; i++) {
        assert_non_null(memchr(r->points[i].label, '\0', REC_LABEL_LEN));
        assert_true(r->points[i].kind == REC_MARKER || r->points[i].kind == REC_UNLABELED);
    }
    for (f = 0; f < r->n_frames; f++) {
        if (r->time_s != NULL) {
            assert_true(isfinite(r->time_s[f]));
        }
        for (i = 0; i < r->n_points; i++) {
            const float *p = rec_at_c(r, f, i);
            /* all three finite or all three NaN */
            int fin = isfinite(p[0]) + isfinite(p[1]) + isfinite(p[2]);
            assert_true(fin == 0 || fin == 3);
        }
    }
}

static void test_manifest_facts(void **state)
{
    size_t k;
    int found = 0;
    (void)state;
    for (k = 0; k < N_FACTS; k++) {
        char path[1024], err[256] = "";
        rec_t r;
        if (td_path(path, sizeof path, facts[k].rel) == NULL) {
            continue;
        }
        found++;
        if (rec_read_trc(path, &r, err, sizeof err) != 0) {
            fail_msg("%s: %s", facts[k].rel, err);
        }
        assert_string_equal(r.format, "TRC");
        assert_int_equal(rec_count_kind(&r, REC_MARKER), facts[k].markers);
        assert_int_equal(rec_count_kind(&r, REC_UNLABELED), facts[k].unlabeled);
        assert_int_equal(r.n_frames, facts[k].frames);
        assert_float_equal(r.rate_hz, facts[k].rate, 1e-9);
        assert_non_null(r.time_s);
        /* time advances by 1/rate (tolerance: 3 decimals in some files) */
        assert_float_equal(r.time_s[r.n_frames - 1] - r.time_s[0],
                           (double)(r.n_frames - 1) / r.rate_hz, 2e-3);
        check_consistent(&r);
        rec_free(&r);
    }
    if (found == 0) {
        skip();
    }
}

/* Coordinates in metres: human recordings span a body (0.3 .. 3 m), no value above 10 m. */
static void check_plausible_metres(const rec_t *r)
{
    long f;
    int i, a;
    float lo[3] = {1e9f, 1e9f, 1e9f}, hi[3] = {-1e9f, -1e9f, -1e9f};
    for (f = 0; f < r->n_frames; f++) {
        for (i = 0; i < r->n_points; i++) {
            const float *p;
            if (!rec_present(r, f, i)) {
                continue;
            }
            p = rec_at_c(r, f, i);
            for (a = 0; a < 3; a++) {
                assert_true(fabsf(p[a]) < 10.0f);
                lo[a] = p[a] < lo[a] ? p[a] : lo[a];
                hi[a] = p[a] > hi[a] ? p[a] : hi[a];
            }
        }
    }
    /* the largest extent is a human body or a walkway, between 0.5 and 10 m */
    {
        float ext = 0.0f;
        for (a = 0; a < 3; a++) {
            ext = (hi[a] - lo[a]) > ext ? (hi[a] - lo[a]) : ext;
        }
        assert_true(ext > 0.5f && ext < 10.0f);
    }
}

static void test_values_plausible(void **state)
{
    char path[1024], err[256] = "";
    rec_t r;
    int found = 0;
    (void)state;
    if (td_path(path, sizeof path, "trc/T.trc") != NULL) {
        found++;
        assert_int_equal(rec_read_trc(path, &r, err, sizeof err), 0);
        assert_string_equal(r.units, "mm");
        /* frame 1, RFHD = -336.42437 1639.63722 -22.06800 mm */
        assert_string_equal(r.points[0].label, "RFHD");
        assert_float_equal(rec_at(&r, 0, 0)[0], -0.33642437, 1e-6);
        assert_float_equal(rec_at(&r, 0, 0)[1], 1.63963722, 1e-6);
        assert_float_equal(rec_at(&r, 0, 0)[2], -0.02206800, 1e-6);
        assert_true(rec_missing_fraction(&r, -1) == 0.0);
        check_plausible_metres(&r);
        rec_free(&r);
    }
    if (td_path(path, sizeof path, "trc/Gait.trc") != NULL) {
        double miss;
        found++;
        assert_int_equal(rec_read_trc(path, &r, err, sizeof err), 0);
        assert_string_equal(r.points[0].label, "R.Shoulder");
        assert_string_equal(r.points[32].label, "PX");
        /* ~45 % missing; first frame entirely empty */
        miss = rec_missing_fraction(&r, -1);
        assert_true(miss > 0.40 && miss < 0.50);
        assert_false(rec_present(&r, 0, 0));
        check_plausible_metres(&r);
        rec_free(&r);
    }
    if (td_path(path, sizeof path, "trc/Rajagopal_motion_capture_run.trc") != NULL) {
        found++;
        assert_int_equal(rec_read_trc(path, &r, err, sizeof err), 0);
        assert_int_equal(r.first_frame, 23);
        assert_float_equal(r.time_s[0], 0.23, 1e-9);
        rec_free(&r);
    }
    if (found == 0) {
        skip();
    }
}

static int labels_equal(const char *a, const char *b)
{
    /* the writer marks unlabeled points with a leading '*' */
    if (a[0] == '*') {
        a++;
    }
    if (b[0] == '*') {
        b++;
    }
    return strcmp(a, b) == 0;
}

static void check_same(const rec_t *a, const rec_t *b, double tol_m)
{
    long f;
    int i, k;
    assert_int_equal(a->n_points, b->n_points);
    assert_int_equal(a->n_frames, b->n_frames);
    assert_float_equal(a->rate_hz, b->rate_hz, 1e-6);
    assert_int_equal(a->first_frame, b->first_frame);
    for (i = 0; i < a->n_points; i++) {
        assert_true(labels_equal(a->points[i].label, b->points[i].label));
        assert_int_equal(a->points[i].kind, b->points[i].kind);
    }
    for (f = 0; f < a->n_frames; f++) {
        assert_float_equal(a->time_s[f], b->time_s[f], 1e-6);
        for (i = 0; i < a->n_points; i++) {
            assert_int_equal(rec_present(a, f, i), rec_present(b, f, i));
            if (rec_present(a, f, i)) {
                for (k = 0; k < 3; k++) {
                    assert_float_equal(rec_at_c(a, f, i)[k], rec_at_c(b, f, i)[k], tol_m);
                }
            }
        }
    }
}

static void test_round_trip(void **state)
{
    size_t k;
    int found = 0;
    (void)state;
    for (k = 0; k < N_FACTS; k++) {
        char path[1024], out[1200], err[256] = "";
        rec_t a, b;
        if (td_path(path, sizeof path, facts[k].rel) == NULL) {
            continue;
        }
        found++;
        assert_int_equal(rec_read_trc(path, &a, err, sizeof err), 0);
        snprintf(out, sizeof out, "%s/rt_%u.trc", td_tmpdir(), (unsigned)k);
        if (rec_write_trc(out, &a, err, sizeof err) != 0) {
            fail_msg("write %s: %s", out, err);
        }
        if (rec_read_trc(out, &b, err, sizeof err) != 0) {
            fail_msg("re-read %s: %s", out, err);
        }
        check_same(&a, &b, 1e-4); /* 0.1 mm */
        rec_free(&a);
        rec_free(&b);
    }
    if (found == 0) {
        skip();
    }
}

/* Units, subject prefixes, '*' labels, 0,0,0 gaps, CRLF, fewer rows than NumFrames. */
static void test_variants(void **state)
{
    static const char txt[] =
        "PathFileType\t4\t(X/Y/Z)\tx.trc\r\n"
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\t"
        "OrigNumFrames\r\n"
        "50\t50\t9\t3\tcm\t50\t1\t9\r\n"
        "Frame#\tTime\tBob:A\t\t\tBob:B\t\t\t*7\t\t\t\r\n"
        "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3\t\r\n"
        "\r\n"
        "1\t0.00\t1\t2\t3\t0\t0\t0\t\t\t\t\r\n"
        "2\t0.02\t4\t5\t6\t7\t8\t9\t1\t1\t1\r\n"
        "3\t0.04\t4\t5\n";
    rec_t r;
    char err[256] = "";
    (void)state;
    assert_int_equal(rec_read_trc_mem(txt, sizeof txt - 1, &r, err, sizeof err), 0);
    assert_int_equal(r.n_points, 3);
    assert_int_equal(r.n_frames, 3);
    assert_string_equal(r.subject, "Bob");
    assert_string_equal(r.points[0].label, "A");
    assert_string_equal(r.points[1].label, "B");
    assert_int_equal(r.points[0].kind, REC_MARKER);
    assert_int_equal(r.points[2].kind, REC_UNLABELED);
    assert_string_equal(r.units, "cm");
    assert_float_equal(rec_at(&r, 0, 0)[2], 0.03, 1e-7);
    assert_false(rec_present(&r, 0, 1)); /* 0,0,0 */
    assert_false(rec_present(&r, 0, 2)); /* empty */
    assert_true(rec_present(&r, 1, 2));
    assert_false(rec_present(&r, 2, 0)); /* short row: partial triplet is a gap */
    assert_false(rec_present(&r, 2, 1));
    check_consistent(&r);
    rec_free(&r);
}

static void test_bad_inputs(void **state)
{
    static const unsigned char bin[] = {0x7f, 'E', 'L', 'F', 2, 1, 1, 0, 0, 0, 0xff, 0xfe,
                                        0,    0,   0,   0,   3, 0, 0x3e, 0, '\n', 0x80};
    static const char nodata[] =
        "PathFileType\t4\t(X/Y/Z)\tx.trc\n"
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
        "50\t50\t9\t3\tmm\n"
        "Frame#\tTime\tA\t\t\n"
        "\t\tX1\tY1\tZ1\n";
    static const char badunits[] =
        "PathFileType\t4\t(X/Y/Z)\tx.trc\n"
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
        "50\t50\t1\t1\tfurlong\n"
        "Frame#\tTime\tA\t\t\n"
        "\t\tX1\tY1\tZ1\n"
        "1\t0\t1\t2\t3\n";
    rec_t r;
    char err[256];
    (void)state;
    err[0] = '\0';
    assert_int_equal(rec_read_trc_mem("", 0, &r, err, sizeof err), -1);
    assert_true(err[0] != '\0');
    err[0] = '\0';
    assert_int_equal(rec_read_trc_mem((const char *)bin, sizeof bin, &r, err, sizeof err), -1);
    assert_true(err[0] != '\0');
    assert_null(strchr(err, '\n'));
    err[0] = '\0';
    assert_int_equal(rec_read_trc_mem(nodata, sizeof nodata - 1, &r, err, sizeof err), -1);
    assert_true(err[0] != '\0');
    err[0] = '\0';
    assert_int_equal(rec_read_trc_mem(badunits, sizeof badunits - 1, &r, err, sizeof err), -1);
    assert_non_null(strstr(err, "Units"));
    rec_free(&r); /* harmless after an error */
    assert_int_equal(rec_read_trc("/nonexistent/x.trc", &r, err, sizeof err), -1);
    assert_true(err[0] != '\0');
}

/* One corrupt buffer: -1 with a one-line message, or 0 and consistent. */
static void try_corrupt(const char *buf, size_t len)
{
    rec_t r;
    char err[256];
    err[0] = '\0';
    if (rec_read_trc_mem(buf, len, &r, err, sizeof err) == 0) {
        check_consistent(&r);
        rec_free(&r);
    } else {
        assert_true(err[0] != '\0');
        assert_null(strchr(err, '\n'));
        assert_null(r.xyz);
    }
}

static int load_small(unsigned char **buf, size_t *len)
{
    char path[1024], err[256];
    if (td_path(path, sizeof path, "trc/T.trc") == NULL) {
        return -1;
    }
    return rec_slurp(path, buf, len, err, sizeof err);
}

static void test_truncation(void **state)
{
    unsigned char *buf = NULL;
    size_t len = 0;
    int k;
    (void)state;
    if (load_small(&buf, &len) != 0) {
        skip();
    }
    for (k = 0; k < 20; k++) {
        /* cut points spread over the header (first 1 %) and the body */
        size_t cut = k < 10 ? (size_t)k * (len / 1000 + 1) : (size_t)(k - 9) * (len / 11);
        char *copy;
        if (cut > len) {
            cut = len;
        }
        /* a tight heap copy so ASan catches any read past the cut */
        copy = malloc(cut > 0 ? cut : 1);
        assert_non_null(copy);
        memcpy(copy, buf, cut);
        try_corrupt(copy, cut);
        free(copy);
    }
    free(buf);
}

static void test_byte_flips(void **state)
{
    unsigned char *buf = NULL;
    size_t len = 0, keep;
    int trial;
    uint32_t seed = 12345u;
    (void)state;
    if (load_small(&buf, &len) != 0) {
        skip();
    }
    /* Flip bytes within a prefix (header + some rows) to keep the test fast. */
    keep = len < 12000 ? len : 12000;
    for (trial = 0; trial < 300; trial++) {
        char *copy = malloc(keep);
        int n, j;
        assert_non_null(copy);
        memcpy(copy, buf, keep);
        seed = seed * 1664525u + 1013904223u;
        n = 1 + (int)((seed >> 16) % 8u);
        for (j = 0; j < n; j++) {
            size_t pos;
            seed = seed * 1664525u + 1013904223u;
            /* bias towards the header, where the structure lives */
            pos = (trial & 1) ? (seed >> 8) % 700u : (seed >> 8) % keep;
            if (pos >= keep) {
                pos = keep - 1;
            }
            seed = seed * 1664525u + 1013904223u;
            copy[pos] = (char)(seed >> 24);
        }
        try_corrupt(copy, keep);
        free(copy);
    }
    free(buf);
}

static void test_random_binary(void **state)
{
    uint32_t seed = 777u;
    int trial;
    (void)state;
    for (trial = 0; trial < 50; trial++) {
        char b[2048];
        size_t i, n;
        seed = seed * 1664525u + 1013904223u;
        n = (seed >> 8) % sizeof b;
        for (i = 0; i < n; i++) {
            seed = seed * 1664525u + 1013904223u;
            b[i] = (char)(seed >> 24);
        }
        if (trial % 5 == 0 && n > 13) {
            memcpy(b, "PathFileType\t", 13); /* get past the first check */
        }
        try_corrupt(b, n);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_manifest_facts),  cmocka_unit_test(test_values_plausible),
        cmocka_unit_test(test_round_trip),      cmocka_unit_test(test_variants),
        cmocka_unit_test(test_bad_inputs),      cmocka_unit_test(test_truncation),
        cmocka_unit_test(test_byte_flips),      cmocka_unit_test(test_random_binary),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
