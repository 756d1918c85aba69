/*
 * test_c3d.c - the C3D reader and writer (sim/c3d.c) against the real
 * recordings of ../shared/data (MANIFEST.md), a synthetic round trip, and
 * corrupt input (truncation, byte flips, non-C3D buffers).
 *
 * Tests that need a data file skip when it is absent. Tolerances: rates
 * within 0.01 Hz (Dance1 is 65.036 Hz), round-trip coordinates within
 * 0.1 mm = 1e-4 m (the writer stores float millimetres, so the real error
 * is ~1e-7 relative).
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

#include "rec.h"
#include "test_data.h"

typedef struct {
    const char *rel;
    int markers;
    long frames;
    double rate_hz;
    const char *units;     /* NULL: not checked */
    const char *processor; /* NULL: not checked */
    double miss_lo, miss_hi; /* fraction of missing marker samples */
} c3d_case_t;

/*
 * MANIFEST.md rows. One deliberate difference: Dance1.c3d declares
 * POINT:FRAMES = 499, but its header says frames 2..499 and the data section
 * holds exactly 498 frames (340800 bytes = 12 blocks + 498 x 672), so the
 * reader reports the 498 frames that are there.
 */
static const c3d_case_t cases[] = {
    {"c3d/cmu_02_05.c3d", 41, 1854, 120.0, "mm", "Intel", 0.0, 0.005},
    {"c3d/kinematics_tennis_serve.c3d", 39, 1092, 50.0, "m", "Intel", 0.0, 0.0},
    {"c3d/kinematics_tennis_serve_nan.c3d", 39, 1092, 50.0, "m", "Intel", 0.001, 0.006},
    {"c3d/kinematics_tennis_serve_2players.c3d", 78, 599, 50.0, "m", "Intel", 0.0, 0.0},
    {"c3d/mocap36.c3d", 36, 1380, 100.0, "mm", NULL, 0.15, 0.18},
    {"c3d/PiG_Motion-FlatFoot-Full.c3d", 35, 315, 100.0, "mm", NULL, 0.001, 0.005},
    {"c3d/Qualisys.c3d", 55, 340, 200.0, "mm", NULL, 0.0, 0.0},
    {"c3d/markers_analogs.c3d", 51, 580, 100.0, "mm", NULL, 0.005, 0.02},
    {"c3d/Eb015pr.c3d", 26, 450, 50.0, "mm", NULL, 0.01, 0.03},
    {"c3d/gait-raw.c3d", 27, 142, 50.0, "mm", "DEC", 0.50, 0.58},
    {"c3d/phasespace_sample.c3d", 40, 701, 30.0, "mm", "Intel", 0.03, 0.06},
    {"c3d/Dance1.c3d", 40, 498, 65.04, "mm", NULL, 0.0, 0.005},
    {"hdm05/HDM_dg_06-03_03_120.c3d", 41, 202, 120.0, "mm", NULL, 0.0, 0.001},
};
#define N_CASES (sizeof cases / sizeof cases[0])

static int read_case(const char *rel, rec_t *r)
{
    char path[1024], err[256] = "";
    if (td_path(path, sizeof path, rel) == NULL) {
        return -1;
    }
    if (rec_read_c3d(path, r, err, sizeof err) != 0) {
        fail_msg("%s: %s", rel, err);
    }
    return 0;
}

static void test_manifest_rows(void **state)
{
    size_t i;
    int ran = 0;
    (void)state;
    for (i = 0; i < N_CASES; i++) {
        const c3d_case_t *c = &cases[i];
        rec_t r;
        double miss;
        if (read_case(c->rel, &r) != 0) {
            continue;
        }
        ran++;
        if (rec_count_kind(&r, REC_MARKER) != c->markers || r.n_frames != c->frames) {
            fail_msg("%s: %d markers, %ld frames (want %d, %ld)", c->rel,
                     rec_count_kind(&r, REC_MARKER), r.n_frames, c->markers, c->frames);
        }
        assert_float_equal(r.rate_hz, c->rate_hz, 0.01);
        assert_string_equal(r.format, "C3D");
        if (c->units != NULL) {
            assert_string_equal(r.units, c->units);
        }
        if (c->processor != NULL) {
            assert_string_equal(r.processor, c->processor);
        }
        miss = rec_missing_fraction(&r, REC_MARKER);
        if (!(miss >= c->miss_lo && miss <= c->miss_hi)) {
            fail_msg("%s: missing fraction %.4f not in [%.4f, %.4f]", c->rel, miss, c->miss_lo, c->miss_hi);
        }
        rec_free(&r);
    }
    if (ran == 0) {
        skip();
    }
}

/* Known facts beyond the table. */
static void test_known_facts(void **state)
{
    rec_t r;
    long f;
    int p, any = 0;
    (void)state;
    if (read_case("c3d/gait-raw.c3d", &r) == 0) {
        any = 1;
        assert_string_equal(r.processor, "DEC");
        assert_int_equal(r.storage_float, 0);
        assert_string_equal(r.points[0].label, "SACR");
        rec_free(&r);
    }
    if (read_case("c3d/mocap36.c3d", &r) == 0) {
        any = 1;
        /* MANIFEST.md says "first 229 frames empty, then complete"; the data
         * section says the opposite end: frames 0..1150 are complete and
         * the last 229 (1151..1379) hold 0,0,0 with residual -1. */
        for (f = 0; f < 1151; f++) {
            for (p = 0; p < r.n_points; p++) {
                assert_true(rec_present(&r, f, p));
            }
        }
        for (f = 1151; f < r.n_frames; f++) {
            for (p = 0; p < r.n_points; p++) {
                assert_false(rec_present(&r, f, p));
            }
        }
        assert_string_equal(r.points[0].label, "Skeleton_Hip2");
        rec_free(&r);
    }
    if (read_case("hdm05/HDM_dg_06-03_03_120.c3d", &r) == 0) {
        any = 1;
        assert_int_equal(rec_count_kind(&r, REC_UNLABELED), 0);
        assert_int_equal(r.n_points, 41);
        assert_string_equal(r.subject, "Daniel");
        assert_string_equal(r.points[0].label, "LFHD");
        assert_int_equal(r.first_frame, 2925);
        rec_free(&r);
    }
    if (read_case("c3d/PiG_Motion-FlatFoot-Full.c3d", &r) == 0) {
        any = 1;
        assert_int_equal(r.n_points, 193);
        assert_int_equal(rec_count_kind(&r, REC_MODEL), 158);
        for (p = 0; p < 34; p++) {
            assert_int_equal(r.points[p].kind, REC_MARKER);
        }
        rec_free(&r);
    }
    if (read_case("c3d/cmu_02_05.c3d", &r) == 0) {
        any = 1;
        assert_string_equal(r.subject, "TakeoMonday");
        assert_null(strchr(r.points[0].label, ':'));
        rec_free(&r);
    }
    if (read_case("c3d/kinematics_tennis_serve.c3d", &r) == 0) {
        any = 1;
        /* metres: a person's markers lie within a few metres of the origin */
        for (p = 0; p < r.n_points; p++) {
            const float *v = rec_at(&r, 0, p);
            assert_true(fabsf(v[0]) < 20.0f && fabsf(v[1]) < 20.0f && fabsf(v[2]) < 20.0f);
        }
        rec_free(&r);
    }
    if (read_case("c3d/phasespace_sample.c3d", &r) == 0) {
        any = 1;
        assert_string_equal(r.points[0].label, "P001");
        rec_free(&r);
    }
    if (!any) {
        skip();
    }
}

/* ---- round trip ------------------------------------------------------- */

static void check_same(const rec_t *a, const rec_t *b, double tol_m)
{
    long f;
    int p;
    assert_int_equal(a->n_points, b->n_points);
    assert_int_equal(a->n_frames, b->n_frames);
    assert_float_equal(a->rate_hz, b->rate_hz, 1e-3);
    for (p = 0; p < a->n_points; p++) {
        assert_string_equal(a->points[p].label, b->points[p].label);
        assert_int_equal(a->points[p].kind, b->points[p].kind);
    }
    for (f = 0; f < a->n_frames; f++) {
        for (p = 0; p < a->n_points; p++) {
            int pa = rec_present(a, f, p), pb = rec_present(b, f, p);
            if (pa != pb) {
                fail_msg("frame %ld point %d: present %d vs %d", f, p, pa, pb);
            }
            if (pa) {
                const float *u = rec_at_c(a, f, p), *v = rec_at_c(b, f, p);
                int k;
                for (k = 0; k < 3; k++) {
                    if (!(fabs((double)u[k] - (double)v[k]) <= tol_m)) {
                        fail_msg("frame %ld point %d axis %d: %.7f vs %.7f", f, p, k, (double)u[k], (double)v[k]);
                    }
                }
            }
        }
    }
}

static void round_trip(const rec_t *a)
{
    char path[600], err[256] = "";
    rec_t b;
    snprintf(path, sizeof path, "%s/rt_%d_%ld.c3d", td_tmpdir(), a->n_points, a->n_frames);
    if (rec_write_c3d(path, a, err, sizeof err) != 0) {
        fail_msg("write %s: %s", path, err);
    }
    if (rec_read_c3d(path, &b, err, sizeof err) != 0) {
        fail_msg("read back %s: %s", path, err);
    }
    check_same(a, &b, 1e-4);
    assert_string_equal(b.subject, a->subject);
    assert_string_equal(b.units, "mm");
    rec_free(&b);
    remove(path);
}

static void test_round_trip_real(void **state)
{
    static const char *const files[] = {"c3d/cmu_02_05.c3d", "c3d/markers_analogs.c3d",
                                        "c3d/PiG_Motion-FlatFoot-Full.c3d", "c3d/gait-raw.c3d",
                                        "c3d/kinematics_tennis_serve_2players.c3d"};
    size_t i;
    int ran = 0;
    (void)state;
    for (i = 0; i < sizeof files / sizeof files[0]; i++) {
        rec_t a;
        if (read_case(files[i], &a) != 0) {
            continue;
        }
        ran++;
        round_trip(&a);
        rec_free(&a);
    }
    if (ran == 0) {
        skip();
    }
}

/* Needs no data: >255 labels (LABELS2), every kind, gaps, sizes. */
static void test_round_trip_synthetic(void **state)
{
    rec_t a;
    long f;
    int p;
    (void)state;
    assert_int_equal(rec_alloc(&a, 300, 7), 0);
    a.rate_hz = 240.0;
    for (p = 0; p < 300; p++) {
        if (p % 50 == 7) {
            a.points[p].kind = REC_UNLABELED;
            snprintf(a.points[p].label, REC_LABEL_LEN, "*%d", p);
        } else if (p % 50 == 9) {
            a.points[p].kind = REC_MODEL;
            snprintf(a.points[p].label, REC_LABEL_LEN, "Out%d", p);
        } else {
            a.points[p].kind = REC_MARKER;
            snprintf(a.points[p].label, REC_LABEL_LEN, "M%03d", p);
        }
        for (f = 0; f < 7; f++) {
            float *v = rec_at(&a, f, p);
            if ((f + p) % 5 == 0) {
                continue; /* gap */
            }
            v[0] = (float)p * 0.01f - 1.5f;
            v[1] = (float)f * 0.123f + (float)p * 0.001f;
            v[2] = 0.8f + (float)(p % 13) * 0.01f;
        }
    }
    round_trip(&a);
    rec_free(&a);
}

/* More than 65535 frames: POINT:LONG_FRAMES / TRIAL fields carry the count. */
static void test_round_trip_long(void **state)
{
    rec_t a;
    long f;
    (void)state;
    assert_int_equal(rec_alloc(&a, 1, 70000), 0);
    a.rate_hz = 1000.0;
    snprintf(a.points[0].label, REC_LABEL_LEN, "HOOF");
    for (f = 0; f < a.n_frames; f++) {
        float *v = rec_at(&a, f, 0);
        if (f % 1000 == 3) {
            continue;
        }
        v[0] = 0.001f * (float)(f % 977);
        v[1] = -0.25f;
        v[2] = 1.0f;
    }
    round_trip(&a);
    rec_free(&a);
}

/* ---- robustness ------------------------------------------------------- */

static uint32_t lcg(uint32_t *s)
{
    *s = *s * 1664525U + 1013904223U;
    return *s >> 8;
}

static int n_ok, n_rejected;

static void check_result(int rc, rec_t *r, const char *err, const char *what)
{
    if (rc == 0) {
        n_ok++;
        long f;
        int p;
        size_t present = 0;
        assert_true(r->n_points >= 0);
        assert_true(r->n_frames >= 0);
        for (p = 0; p < r->n_points; p++) {
            assert_non_null(memchr(r->points[p].label, '\0', REC_LABEL_LEN));
            assert_true(r->points[p].kind >= REC_MARKER && r->points[p].kind <= REC_MODEL);
        }
        for (f = 0; f < r->n_frames; f++) { /* touch every sample (ASan) */
            for (p = 0; p < r->n_points; p++) {
                present += (size_t)rec_present(r, f, p);
            }
        }
        assert_true(present <= (size_t)r->n_frames * (size_t)r->n_points);
        rec_free(r);
    } else {
        n_rejected++;
        if (rc != -1 || err[0] == '\0') {
            fail_msg("%s: rc %d, err '%s'", what, rc, err);
        }
        assert_null(r->points);
        assert_null(r->xyz);
    }
}

static void test_corrupt_real(void **state)
{
    size_t i;
    int ran = 0;
    uint32_t seed = 12345U;
    (void)state;
    for (i = 0; i < N_CASES; i++) {
        char path[1024], err[256];
        unsigned char *buf = NULL, *copy;
        size_t len = 0, k;
        rec_t r;
        if (td_path(path, sizeof path, cases[i].rel) == NULL) {
            continue;
        }
        assert_int_equal(rec_slurp(path, &buf, &len, err, sizeof err), 0);
        ran++;
        /* 20 cuts: inside the header, the parameter section, the data. */
        for (k = 0; k < 20; k++) {
            static const size_t fixed[6] = {1, 2, 300, 511, 516, 700};
            size_t cut = k < 6 ? fixed[k] : len * (k - 5U) / 15U;
            int rc;
            if (cut >= len) {
                cut = len - 1U;
            }
            copy = (unsigned char *)malloc(cut); /* exact size: ASan sees overreads */
            assert_non_null(copy);
            memcpy(copy, buf, cut);
            err[0] = '\0';
            rc = rec_read_c3d_mem(copy, cut, &r, err, sizeof err);
            check_result(rc, &r, err, cases[i].rel);
            free(copy);
        }
        /* 20 variants of 16 random byte flips; half of them aimed at the
         * first 8 blocks, where the header and parameters live. */
        for (k = 0; k < 20; k++) {
            int j, rc;
            unsigned char *m = (unsigned char *)malloc(len);
            assert_non_null(m);
            memcpy(m, buf, len);
            for (j = 0; j < 16; j++) {
                size_t span = (k % 2 == 0 && len > 4096U) ? 4096U : len;
                size_t at = (size_t)lcg(&seed) % span;
                m[at] = (unsigned char)(m[at] ^ (1U + lcg(&seed) % 255U));
            }
            err[0] = '\0';
            rc = rec_read_c3d_mem(m, len, &r, err, sizeof err);
            check_result(rc, &r, err, cases[i].rel);
            free(m);
        }
        free(buf);
    }
    if (ran == 0) {
        skip();
    }
    print_message("corrupt variants: %d read, %d rejected\n", n_ok, n_rejected);
}

static void test_not_c3d(void **state)
{
    static const char text[] = "frame,time_s,a.x,a.y,a.z\n1,0.0,1,2,3\n";
    unsigned char *one = (unsigned char *)malloc(1);
    unsigned char big[2048];
    char err[256];
    rec_t r;
    (void)state;
    assert_non_null(one);
    one[0] = 2;

    err[0] = '\0';
    assert_int_equal(rec_read_c3d_mem(NULL, 0, &r, err, sizeof err), -1);
    assert_true(err[0] != '\0');
    err[0] = '\0';
    assert_int_equal(rec_read_c3d_mem(one, 0, &r, err, sizeof err), -1);
    assert_true(err[0] != '\0');
    err[0] = '\0';
    assert_int_equal(rec_read_c3d_mem(one, 1, &r, err, sizeof err), -1);
    assert_true(err[0] != '\0');
    err[0] = '\0';
    assert_int_equal(rec_read_c3d_mem((const unsigned char *)text, sizeof text - 1U, &r, err, sizeof err), -1);
    assert_non_null(strstr(err, "not a C3D"));

    /* A plausible header with nothing behind it. */
    memset(big, 0, sizeof big);
    big[0] = 2;
    big[1] = 0x50;
    big[2] = 10;  /* 10 points */
    big[6] = 1;   /* first frame 1 */
    big[8] = 100; /* last frame 100 */
    big[16] = 3;  /* data at block 3 */
    big[512 + 1] = 0x50;
    big[512 + 3] = 84;
    err[0] = '\0';
    assert_int_equal(rec_read_c3d_mem(big, sizeof big, &r, err, sizeof err), -1);
    assert_non_null(strstr(err, "truncated"));
    big[512 + 3] = 99;
    err[0] = '\0';
    assert_int_equal(rec_read_c3d_mem(big, sizeof big, &r, err, sizeof err), -1);
    assert_true(err[0] != '\0');

    err[0] = '\0';
    assert_int_equal(rec_read_c3d("/nonexistent/x.c3d", &r, err, sizeof err), -1);
    assert_true(err[0] != '\0');
    free(one);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_manifest_rows),
        cmocka_unit_test(test_known_facts),
        cmocka_unit_test(test_round_trip_real),
        cmocka_unit_test(test_round_trip_synthetic),
        cmocka_unit_test(test_round_trip_long),
        cmocka_unit_test(test_corrupt_real),
        cmocka_unit_test(test_not_c3d),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
