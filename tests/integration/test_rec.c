/*
 * test_rec.c - the in-memory recording (sim/rec.c): allocation, missing
 * fractions, format dispatch by extension, the up-axis detector on every
 * real recording (expected answers: docs/up-axis.md) and rec_make_z_up as a
 * proper rotation.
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
#include "synth.h"
#include "test_data.h"

static void test_alloc_free(void **state)
{
    rec_t r;
    long f;
    int p;
    (void)state;
    assert_int_equal(rec_alloc(&r, 5, 7), 0);
    assert_int_equal(r.n_points, 5);
    assert_int_equal(r.n_frames, 7);
    assert_non_null(r.points);
    assert_non_null(r.xyz);
    for (f = 0; f < 7; f++) {
        for (p = 0; p < 5; p++) {
            const float *x = rec_at_c(&r, f, p);
            assert_true(isnan(x[0]) && isnan(x[1]) && isnan(x[2]));
            assert_int_equal(rec_present(&r, f, p), 0);
        }
    }
    rec_at(&r, 3, 2)[0] = 1.0f;
    assert_int_equal(rec_present(&r, 3, 2), 0); /* y, z still NaN */
    rec_at(&r, 3, 2)[1] = 2.0f;
    rec_at(&r, 3, 2)[2] = 3.0f;
    assert_int_equal(rec_present(&r, 3, 2), 1);
    /* frame-major layout */
    assert_ptr_equal(rec_at(&r, 3, 2), r.xyz + (3 * 5 + 2) * 3);
    /* out of range is "not present", never a crash */
    assert_int_equal(rec_present(&r, 7, 0), 0);
    assert_int_equal(rec_present(&r, -1, 0), 0);
    assert_int_equal(rec_present(&r, 0, 5), 0);
    rec_free(&r);
    assert_null(r.xyz);
    assert_null(r.points);
    rec_free(&r); /* twice is harmless */

    assert_int_equal(rec_alloc(&r, 0, 0), 0);
    rec_free(&r);
    assert_int_equal(rec_alloc(&r, -1, 10), -1);
    assert_int_equal(rec_alloc(&r, 10, -1), -1);
    assert_int_equal(rec_alloc(&r, 100000, 100000000L), -1); /* refused, not attempted */
    rec_free(&r);
}

static void test_missing_fraction(void **state)
{
    rec_t r;
    long f;
    (void)state;
    assert_int_equal(rec_alloc(&r, 4, 10), 0);
    r.points[0].kind = REC_MARKER;
    r.points[1].kind = REC_MARKER;
    r.points[2].kind = REC_UNLABELED;
    r.points[3].kind = REC_MODEL;
    assert_int_equal(rec_count_kind(&r, REC_MARKER), 2);
    assert_int_equal(rec_count_kind(&r, REC_UNLABELED), 1);
    assert_int_equal(rec_count_kind(&r, REC_MODEL), 1);
    for (f = 0; f < 10; f++) {
        float *a = rec_at(&r, f, 0);
        a[0] = a[1] = a[2] = 0.5f; /* marker 0 always present */
        if (f < 3) {               /* marker 1 present in 3 of 10 frames */
            float *b = rec_at(&r, f, 1);
            b[0] = b[1] = b[2] = 1.0f;
        }
    }
    /* markers: 20 samples, 7 missing */
    assert_float_equal(rec_missing_fraction(&r, REC_MARKER), 0.35, 1e-12);
    assert_float_equal(rec_missing_fraction(&r, REC_UNLABELED), 1.0, 1e-12);
    /* all: 40 samples, 27 missing */
    assert_float_equal(rec_missing_fraction(&r, -1), 27.0 / 40.0, 1e-12);
    rec_free(&r);
}

static void test_unknown_extension(void **state)
{
    rec_t r;
    char err[256];
    (void)state;
    assert_int_equal(rec_alloc(&r, 1, 1), 0);
    err[0] = 0;
    assert_int_equal(rec_write_any("/tmp/x.foo", &r, err, sizeof err), -1);
    assert_non_null(strstr(err, ".foo"));
    assert_null(strchr(err, '\n'));
    err[0] = 0;
    assert_int_equal(rec_write_any("/tmp/noext", &r, err, sizeof err), -1);
    assert_true(err[0] != 0);
    rec_free(&r);
    err[0] = 0;
    assert_int_equal(rec_read_any("/tmp/whatever.bvhx", &r, err, sizeof err), -1);
    assert_non_null(strstr(err, ".bvhx"));
    rec_free(&r);
    err[0] = 0;
    assert_int_equal(rec_read_any("some.dir/file", &r, err, sizeof err), -1);
    assert_true(err[0] != 0);
    rec_free(&r);
}

static void test_slurp(void **state)
{
    char path[600];
    unsigned char *buf = NULL;
    size_t len = 0;
    char err[256];
    FILE *f;
    (void)state;
    snprintf(path, sizeof path, "%s/slurp.txt", td_tmpdir());
    f = fopen(path, "wb");
    assert_non_null(f);
    fputs("hello\n", f);
    fclose(f);
    assert_int_equal(rec_slurp(path, &buf, &len, err, sizeof err), 0);
    assert_int_equal(len, 6);
    assert_int_equal(buf[6], 0);
    assert_memory_equal(buf, "hello\n", 6);
    free(buf);
    buf = NULL;
    assert_int_equal(rec_slurp("/nonexistent/skeltrack.c3d", &buf, &len, err, sizeof err), -1);
    assert_null(buf);
    assert_true(err[0] != 0);
    assert_int_equal(rec_slurp("/tmp", &buf, &len, err, sizeof err), -1);
    assert_null(buf);
}

/* A small synthetic "human" standing on z = 0 that walks along +x. */
static void make_walker(rec_t *r, long frames)
{
    static const float body[][3] = {
        {0.0f, 0.10f, 0.05f},  {0.0f, -0.10f, 0.05f}, {0.10f, 0.10f, 0.02f}, {0.1f, -0.1f, 0.02f},
        {0.0f, 0.10f, 0.50f},  {0.0f, -0.10f, 0.50f}, {0.0f, 0.15f, 1.00f},  {0.0f, -0.15f, 1.0f},
        {0.0f, 0.20f, 1.45f},  {0.0f, -0.20f, 1.45f}, {0.05f, 0.0f, 1.75f},  {0.0f, 0.3f, 1.1f},
    };
    int n = (int)(sizeof body / sizeof body[0]);
    long f;
    int p;
    assert_int_equal(rec_alloc(r, n, frames), 0);
    r->rate_hz = 100.0;
    for (p = 0; p < n; p++) {
        r->points[p].kind = REC_MARKER;
        snprintf(r->points[p].label, REC_LABEL_LEN, "M%d", p);
    }
    for (f = 0; f < frames; f++) {
        float t = (float)f / 100.0f;
        for (p = 0; p < n; p++) {
            float *x = rec_at(r, f, p);
            float swing = (p < 4) ? 0.05f * sinf(6.0f * t + (float)p) : 0.0f;
            x[0] = body[p][0] + 1.2f * t - 2.0f + swing;
            x[1] = body[p][1] + 0.3f;
            x[2] = body[p][2] + ((p < 4) ? 0.03f * fabsf(sinf(3.0f * t + (float)p)) : 0.02f * sinf(6.0f * t));
        }
    }
}

/* Apply a proper rotation that maps +z onto the given axis/sign. */
static void tilt(rec_t *r, int axis, int sign)
{
    long f;
    int p;
    for (f = 0; f < r->n_frames; f++) {
        for (p = 0; p < r->n_points; p++) {
            float *x = rec_at(r, f, p);
            float a = x[0], b = x[1], c = x[2];
            if (sign < 0) { /* 180 deg about x */
                b = -b;
                c = -c;
            }
            if (axis == 0) { /* z -> x: (a,b,c) -> (c,a,b) */
                x[0] = c; x[1] = a; x[2] = b;
            } else if (axis == 1) { /* z -> y: (a,b,c) -> (b,c,a) */
                x[0] = b; x[1] = c; x[2] = a;
            } else {
                x[0] = a; x[1] = b; x[2] = c;
            }
        }
    }
}

static void test_detect_synthetic(void **state)
{
    int axis, s;
    (void)state;
    for (axis = 0; axis < 3; axis++) {
        for (s = 1; s >= -1; s -= 2) {
            rec_t r;
            int sign = 0;
            make_walker(&r, 400);
            tilt(&r, axis, s);
            assert_int_equal(rec_detect_up(&r, &sign), axis);
            assert_int_equal(sign, s);
            rec_make_z_up(&r, axis, s);
            assert_int_equal(rec_detect_up(&r, &sign), 2);
            assert_int_equal(sign, 1);
            rec_free(&r);
        }
    }
}

/* A standing, head-up sheep hardly moves: no axis's floor end wanders, and
 * -x (its rear) once won over +z; the +z preference keeps it upright. (The
 * same animal turned onto another axis is then not told apart either: a
 * near-static subject falls back to +z, docs/up-axis.md.) */
static void test_detect_standing_sheep(void **state)
{
    synth_params_t p;
    synth_result_t r;
    char err[256];
    int sign = 0;
    (void)state;
    synth_params_default(&p, "sheep");
    snprintf(p.motion, sizeof p.motion, "headup");
    p.seconds = 8.0;
    p.seed = 602;
    assert_int_equal(synth_run(&p, &r, err, sizeof err), 0);
    assert_int_equal(rec_detect_up(&r.rec, &sign), 2);
    assert_int_equal(sign, 1);
    synth_result_free(&r);
}

static void test_detect_too_little(void **state)
{
    rec_t r;
    int sign = 0;
    (void)state;
    assert_int_equal(rec_alloc(&r, 3, 10), 0);
    assert_int_equal(rec_detect_up(&r, &sign), -1); /* all NaN */
    rec_free(&r);
    assert_int_equal(rec_alloc(&r, 0, 0), 0);
    assert_int_equal(rec_detect_up(&r, &sign), -1);
    rec_free(&r);
}

static double det3(const double m[3][3])
{
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

/* rec_make_z_up is linear: recover its matrix from the unit vectors, check it
 * is orthonormal with det +1, that it maps the up axis to +z, and that
 * lengths and pairwise distances survive on a cloud. */
static void test_make_z_up_rotation(void **state)
{
    int axis, s, i, j;
    (void)state;
    for (axis = 0; axis < 3; axis++) {
        for (s = 1; s >= -1; s -= 2) {
            rec_t r;
            double m[3][3];
            float up[3];
            assert_int_equal(rec_alloc(&r, 5, 1), 0);
            for (i = 0; i < 3; i++) {
                float *x = rec_at(&r, 0, i);
                x[0] = x[1] = x[2] = 0.0f;
                x[i] = 1.0f;
            }
            {
                float *x = rec_at(&r, 0, 3);
                x[0] = 0.3f; x[1] = -1.7f; x[2] = 2.2f;
                x = rec_at(&r, 0, 4);
                x[0] = -0.9f; x[1] = 0.4f; x[2] = 0.1f;
            }
            rec_make_z_up(&r, axis, s);
            for (j = 0; j < 3; j++) { /* column j = image of e_j */
                const float *x = rec_at_c(&r, 0, j);
                for (i = 0; i < 3; i++) {
                    m[i][j] = (double)x[i];
                }
            }
            for (i = 0; i < 3; i++) {
                for (j = 0; j < 3; j++) {
                    double d = m[0][i] * m[0][j] + m[1][i] * m[1][j] + m[2][i] * m[2][j];
                    assert_float_equal(d, i == j ? 1.0 : 0.0, 1e-6);
                }
            }
            assert_float_equal(det3(m), 1.0, 1e-6);
            /* the old up direction becomes +z */
            for (i = 0; i < 3; i++) {
                up[i] = (float)(m[i][axis] * s);
            }
            assert_float_equal(up[0], 0.0, 1e-6);
            assert_float_equal(up[1], 0.0, 1e-6);
            assert_float_equal(up[2], 1.0, 1e-6);
            {
                const float *a = rec_at_c(&r, 0, 3), *b = rec_at_c(&r, 0, 4);
                double la = sqrt((double)(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]));
                double dab = sqrt((double)((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                                           (a[2] - b[2]) * (a[2] - b[2])));
                double la0 = sqrt(0.09 + 1.7 * 1.7 + 2.2 * 2.2);
                double dab0 = sqrt(1.2 * 1.2 + 2.1 * 2.1 + 2.1 * 2.1);
                assert_float_equal(la, la0, 1e-5);
                assert_float_equal(dab, dab0, 1e-5);
            }
            rec_free(&r);
        }
    }
}

/* NaN gaps stay gaps through the rotation. */
static void test_make_z_up_keeps_gaps(void **state)
{
    rec_t r;
    (void)state;
    assert_int_equal(rec_alloc(&r, 2, 2), 0);
    rec_at(&r, 0, 0)[0] = 1.0f;
    rec_at(&r, 0, 0)[1] = 2.0f;
    rec_at(&r, 0, 0)[2] = 3.0f;
    rec_make_z_up(&r, 1, 1);
    assert_int_equal(rec_present(&r, 0, 0), 1);
    assert_int_equal(rec_present(&r, 0, 1), 0);
    assert_int_equal(rec_present(&r, 1, 0), 0);
    assert_float_equal(rec_at_c(&r, 0, 0)[2], 2.0, 1e-6);
    rec_free(&r);
}

typedef struct {
    const char *rel;
    int axis;
    int sign;
} up_case_t;

/* Established by hand from the data and the sources; see docs/up-axis.md. */
static const up_case_t up_cases[] = {
    {"c3d/cmu_02_05.c3d", 2, 1},
    {"c3d/kinematics_tennis_serve.c3d", 2, 1},
    {"c3d/kinematics_tennis_serve_nan.c3d", 2, 1},
    {"c3d/kinematics_tennis_serve_2players.c3d", 2, 1},
    {"c3d/mocap36.c3d", 2, 1},
    {"c3d/PiG_Motion-FlatFoot-Full.c3d", 2, 1},
    {"c3d/Qualisys.c3d", 2, 1},
    {"c3d/markers_analogs.c3d", 2, 1},
    {"c3d/Eb015pr.c3d", 2, 1},
    {"c3d/gait-raw.c3d", 2, 1},
    {"c3d/phasespace_sample.c3d", 2, 1},
    {"c3d/Dance1.c3d", 0, 1},
    {"hdm05/HDM_dg_06-03_03_120.c3d", 2, 1},
    {"trc/Gait2392_subject01_walk1.trc", 1, 1},
    {"trc/Gait2392_subject01_static.trc", 1, 1},
    {"trc/Hamner_subject02_running.trc", 1, 1},
    {"trc/Rajagopal_motion_capture_run.trc", 1, 1},
    {"trc/Rajagopal_motion_capture_walk.trc", 1, 1},
    {"trc/T.trc", 1, 1},
    {"trc/ballet_reduced.trc", 1, 1},
    {"trc/Gait.trc", 2, 1},
    {"mouse/MOS1aD_S2_M5_MC2_T2_TRM_5MMIN_E_labeled.trc", 2, 1},
    {"mouse/MOS1aD_S2_M5_MC2_T2_TRM_5MMIN_E_unidentified.trc", 2, 1},
};

static void test_detect_real(void **state)
{
    size_t i;
    int tested = 0, wrong = 0;
    (void)state;
    if (td_data_dir() == NULL) {
        skip();
    }
    for (i = 0; i < sizeof up_cases / sizeof up_cases[0]; i++) {
        char path[1024];
        char err[256];
        rec_t r;
        int sign = 0, axis, s2 = 0;
        if (td_path(path, sizeof path, up_cases[i].rel) == NULL) {
            print_message("absent, skipped: %s\n", up_cases[i].rel);
            continue;
        }
        if (rec_read_any(path, &r, err, sizeof err) != 0) {
            print_error("cannot read %s: %s\n", up_cases[i].rel, err);
            wrong++;
            continue;
        }
        axis = rec_detect_up(&r, &sign);
        if (axis != up_cases[i].axis || sign != up_cases[i].sign) {
            print_error("%s: detected %c%c, expected %c%c\n", up_cases[i].rel, sign < 0 ? '-' : '+',
                        axis >= 0 ? "xyz"[axis] : '?', up_cases[i].sign < 0 ? '-' : '+',
                        "xyz"[up_cases[i].axis]);
            wrong++;
        } else {
            /* after the correction the same detector must say +z */
            rec_make_z_up(&r, axis, sign);
            if (rec_detect_up(&r, &s2) != 2 || s2 != 1) {
                print_error("%s: not +z after rec_make_z_up\n", up_cases[i].rel);
                wrong++;
            }
        }
        tested++;
        rec_free(&r);
    }
    if (tested == 0) {
        skip();
    }
    assert_int_equal(wrong, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_alloc_free),
        cmocka_unit_test(test_missing_fraction),
        cmocka_unit_test(test_unknown_extension),
        cmocka_unit_test(test_slurp),
        cmocka_unit_test(test_detect_synthetic),
        cmocka_unit_test(test_detect_too_little),
        cmocka_unit_test(test_make_z_up_rotation),
        cmocka_unit_test(test_make_z_up_keeps_gaps),
        cmocka_unit_test(test_detect_real),
        cmocka_unit_test(test_detect_standing_sheep),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
