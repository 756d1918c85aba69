/*
 * test_jointcsv.c - joint CSV writer/reader round trip (with empty cells for
 * unsolved joints) and malformed files rejected with a one-line reason.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "jointcsv.h"
#include "test_data.h"

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static void test_round_trip(void **state)
{
    static const char *const names[] = {"lf_hoof", "rf_hoof", "head_end"};
    char path[600], err[256] = "";
    jcsv_writer_t w;
    jcsv_t t;
    long fr;
    int j, k;
    (void)state;
    snprintf(path, sizeof path, "%s/joints.csv", td_tmpdir());
    assert_int_equal(jcsv_open(&w, path, names, 3, err, sizeof err), 0);
    for (fr = 0; fr < 50; fr++) {
        float xyz[9];
        for (j = 0; j < 9; j++) {
            xyz[j] = 0.001f * (float)(fr * 9 + j) - 0.2f;
        }
        if (fr % 7 == 3) {
            xyz[3] = NAN; /* rf_hoof unsolved */
        }
        if (fr % 11 == 5) {
            xyz[8] = INFINITY; /* head_end unsolved */
        }
        assert_int_equal(jcsv_row(&w, fr + 10, (double)fr / 100.0, xyz), 0);
    }
    assert_int_equal(jcsv_close(&w), 0);

    if (jcsv_read(path, &t, err, sizeof err) != 0) {
        fail_msg("%s", err);
    }
    assert_int_equal(t.n_joints, 3);
    assert_int_equal(t.n_frames, 50);
    assert_string_equal(t.names[0], "lf_hoof");
    assert_string_equal(t.names[2], "head_end");
    assert_int_equal(jcsv_find(&t, "rf_hoof"), 1);
    assert_int_equal(jcsv_find(&t, "nope"), -1);
    for (fr = 0; fr < 50; fr++) {
        assert_int_equal(t.frame[fr], fr + 10);
        assert_float_equal(t.time_s[fr], (double)fr / 100.0, 1e-6);
        for (j = 0; j < 3; j++) {
            int unsolved = (j == 1 && fr % 7 == 3) || (j == 2 && fr % 11 == 5);
            for (k = 0; k < 3; k++) {
                float v = t.xyz[(fr * 3 + j) * 3 + k];
                if (unsolved) {
                    assert_true(isnan(v));
                } else {
                    /* %.6f metres: 1 micrometre resolution */
                    assert_float_equal(v, 0.001f * (float)(fr * 9 + j * 3 + k) - 0.2f, 1e-6);
                }
            }
        }
    }
    jcsv_free(&t);
}

static void test_crlf_and_empty(void **state)
{
    char path[600], err[256] = "";
    jcsv_t t;
    (void)state;
    snprintf(path, sizeof path, "%s/crlf.csv", td_tmpdir());
    write_text(path, "frame,time_s,a.x,a.y,a.z\r\n1,0.5,1,2,3\r\n\r\n2,,,,\r\n3,1.5,4,,6\r\n");
    assert_int_equal(jcsv_read(path, &t, err, sizeof err), 0);
    assert_int_equal(t.n_frames, 3);
    assert_float_equal(t.xyz[2], 3.0, 1e-9);
    assert_true(isnan(t.time_s[1]));
    assert_true(isnan(t.xyz[3]));
    /* a joint with any empty coordinate is absent as a whole */
    assert_true(isnan(t.xyz[6]) && isnan(t.xyz[7]) && isnan(t.xyz[8]));
    jcsv_free(&t);
}

static void test_malformed(void **state)
{
    static const char *const bad[] = {
        "",
        "frame,time\n1,2\n",
        "frame,time_s,a.x,a.y\n1,0,1,2\n",
        "frame,time_s,a.x,a.y,b.z\n1,0,1,2,3\n",
        "frame,time_s,a.x,a.y,a.z\n1,0,1,2\n",
        "frame,time_s,a.x,a.y,a.z\n1,0,1,2,3,4\n",
        "frame,time_s,a.x,a.y,a.z\n1,0,1,zz,3\n",
        "frame,time_s,a.x,a.y,a.z\n,0,1,2,3\n",
        "\x7f" "ELF\x01\x02\x00\x00\xff\xfe",
        "frame,time_s,aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa.x,aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa.y,"
        "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa.z\n1,0,1,2,3\n",
    };
    size_t k;
    char path[600], err[256];
    jcsv_t t;
    (void)state;
    for (k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        snprintf(path, sizeof path, "%s/bad%u.csv", td_tmpdir(), (unsigned)k);
        write_text(path, bad[k]);
        err[0] = '\0';
        if (jcsv_read(path, &t, err, sizeof err) != -1) {
            fail_msg("case %u accepted", (unsigned)k);
        }
        assert_true(err[0] != '\0');
        assert_null(strchr(err, '\n'));
        jcsv_free(&t);
    }
    assert_int_equal(jcsv_read("/nonexistent/j.csv", &t, err, sizeof err), -1);
}

static void test_writer_args(void **state)
{
    static const char *const names[] = {"a,b"};
    char path[600], err[256];
    jcsv_writer_t w;
    (void)state;
    snprintf(path, sizeof path, "%s/w.csv", td_tmpdir());
    assert_int_equal(jcsv_open(&w, path, names, 1, err, sizeof err), -1);
    assert_int_equal(jcsv_open(&w, "/nonexistent/dir/w.csv", names, 0, err, sizeof err), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_crlf_and_empty),
        cmocka_unit_test(test_malformed),
        cmocka_unit_test(test_writer_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
