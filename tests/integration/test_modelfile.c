/*
 * test_modelfile.c - the model text format: models/mouse.model parses and
 * is plausible, built-in models round-trip through write/parse, and bad
 * files fail with "line N:" messages without crashing (every truncation of
 * a small model, binary junk, malformed lines).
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

#include "modelfile.h"
#include "rec.h"
#include "test_data.h"

static const char small_model[] =
    "# tiny\n"
    "model tiny\n"
    "body biped\n"
    "height 1.5\n"
    "segment pelvis parent - offset 0 0 1 end 0 0 0.1 radius 0.1 role trunk\n"
    "segment l_leg parent pelvis offset 0 0.1 0 end 0 0 -1 radius 0.05 limits -10 -20 -30 10 "
    "20 30 role hindlimb side left level 1\n"
    "joint hip pelvis 0 0 0\n"
    "joint l_foot l_leg 0 0 -1\n";

static void expect_fail(const char *text, const char *needle)
{
    sk_model_t m;
    char err[256];
    err[0] = '\0';
    if (modelfile_parse(text, strlen(text), &m, err, sizeof err) != -1) {
        fail_msg("accepted: %s", text);
    }
    if (strncmp(err, "line ", 5) != 0) {
        fail_msg("message without line number: '%s'", err);
    }
    assert_null(strchr(err, '\n'));
    if (needle != NULL && strstr(err, needle) == NULL) {
        fail_msg("'%s' does not mention '%s'", err, needle);
    }
}

static void test_mouse(void **state)
{
    sk_model_t m;
    sk_pose_t pose;
    sk_frames_t fr;
    sk_vec3_t j[SK_MAX_JOINTS];
    char err[256] = "";
    int32_t k, t;
    float minz = 1.0f, maxz = -1.0f;
    uint32_t i;
    (void)state;
    if (modelfile_load("models/mouse.model", &m, err, sizeof err) != 0) {
        fail_msg("%s", err);
    }
    assert_string_equal(m.name, "mouse");
    assert_int_equal(m.body, SK_BODY_QUADRUPED);
    assert_int_equal(sk_model_validate(&m), SK_OK);
    assert_true(sk_model_find_segment(&m, "pelvis") == 0);
    assert_true(m.n_segments >= 11);
    /* Rest pose: feet on the ground, head forward, back at about height_m. */
    sk_pose_rest(&m, &pose);
    assert_int_equal(sk_fk(&m, &pose, &fr), SK_OK);
    assert_int_equal(sk_fk_joints(&m, &fr, j), SK_OK);
    for (i = 0; i < m.n_joints; i++) {
        minz = j[i].z < minz ? j[i].z : minz;
        maxz = j[i].z > maxz ? j[i].z : maxz;
    }
    assert_float_equal(minz, 0.0f, 1e-4);
    /* spine line (joints) within the body below the top of the back */
    assert_true(maxz < m.height_m && maxz > 0.6f * m.height_m);
    k = sk_model_find_joint(&m, "head_end");
    t = sk_model_find_joint(&m, "tail_base");
    assert_true(k >= 0 && t >= 0);
    /* nose to tail base ~9 cm (within 1 cm) */
    assert_float_equal(j[k].x - j[t].x, 0.09f, 0.01f);
    /* femur ~15.5 mm, tibia ~18 mm (1 mm tolerance) */
    assert_float_equal(sk_vec3_dist(j[sk_model_find_joint(&m, "l_hip")],
                                    j[sk_model_find_joint(&m, "l_knee")]),
                       0.0155f, 0.001f);
    assert_float_equal(sk_vec3_dist(j[sk_model_find_joint(&m, "r_knee")],
                                    j[sk_model_find_joint(&m, "r_ankle")]),
                       0.018f, 0.001f);
    /* model_load_any takes a path too */
    assert_int_equal(model_load_any("models/mouse.model", &m, err, sizeof err), 0);
}

static void models_equal(const sk_model_t *a, const sk_model_t *b)
{
    uint32_t i;
    assert_string_equal(a->name, b->name);
    assert_int_equal(a->n_segments, b->n_segments);
    assert_int_equal(a->n_joints, b->n_joints);
    assert_int_equal(a->body, b->body);
    assert_float_equal(a->height_m, b->height_m, 0.0);
    for (i = 0; i < a->n_segments; i++) {
        const sk_segment_t *s = &a->seg[i], *t = &b->seg[i];
        assert_string_equal(s->name, t->name);
        assert_int_equal(s->parent, t->parent);
        /* floats are written with enough digits to read back exactly */
        assert_float_equal(s->offset_m.x, t->offset_m.x, 0.0);
        assert_float_equal(s->offset_m.y, t->offset_m.y, 0.0);
        assert_float_equal(s->offset_m.z, t->offset_m.z, 0.0);
        assert_float_equal(s->end_m.x, t->end_m.x, 0.0);
        assert_float_equal(s->end_m.y, t->end_m.y, 0.0);
        assert_float_equal(s->end_m.z, t->end_m.z, 0.0);
        assert_float_equal(s->radius_m, t->radius_m, 0.0);
        /* limits pass through degrees: 1e-6 rad */
        assert_float_equal(s->lim_lo_rad.x, t->lim_lo_rad.x, 1e-6);
        assert_float_equal(s->lim_lo_rad.y, t->lim_lo_rad.y, 1e-6);
        assert_float_equal(s->lim_lo_rad.z, t->lim_lo_rad.z, 1e-6);
        assert_float_equal(s->lim_hi_rad.x, t->lim_hi_rad.x, 1e-6);
        assert_float_equal(s->lim_hi_rad.y, t->lim_hi_rad.y, 1e-6);
        assert_float_equal(s->lim_hi_rad.z, t->lim_hi_rad.z, 1e-6);
        assert_int_equal(s->role, t->role);
        assert_int_equal(s->side, t->side);
        assert_int_equal(s->limb_level, t->limb_level);
    }
    for (i = 0; i < a->n_joints; i++) {
        assert_string_equal(a->joint[i].name, b->joint[i].name);
        assert_int_equal(a->joint[i].segment, b->joint[i].segment);
        assert_float_equal(a->joint[i].local_m.x, b->joint[i].local_m.x, 0.0);
        assert_float_equal(a->joint[i].local_m.y, b->joint[i].local_m.y, 0.0);
        assert_float_equal(a->joint[i].local_m.z, b->joint[i].local_m.z, 0.0);
    }
}

static void test_builtin_round_trip(void **state)
{
    uint32_t i;
    (void)state;
    assert_true(sk_model_builtin_count() >= 2);
    for (i = 0; i < sk_model_builtin_count(); i++) {
        const sk_model_t *b = sk_model_builtin_at(i);
        sk_model_t m, m2;
        char path[600], err[256] = "";
        assert_non_null(b);
        snprintf(path, sizeof path, "%s/%s.model", td_tmpdir(), b->name);
        if (modelfile_write(path, b, err, sizeof err) != 0) {
            fail_msg("write %s: %s", b->name, err);
        }
        if (modelfile_load(path, &m, err, sizeof err) != 0) {
            fail_msg("parse %s: %s", b->name, err);
        }
        models_equal(b, &m);
        assert_int_equal(model_load_any(b->name, &m2, err, sizeof err), 0);
        models_equal(b, &m2);
    }
    {
        /* the mouse file through write/parse too */
        sk_model_t a, c;
        char path[600], err[256] = "";
        assert_int_equal(modelfile_load("models/mouse.model", &a, err, sizeof err), 0);
        snprintf(path, sizeof path, "%s/mouse2.model", td_tmpdir());
        assert_int_equal(modelfile_write(path, &a, err, sizeof err), 0);
        assert_int_equal(modelfile_load(path, &c, err, sizeof err), 0);
        models_equal(&a, &c);
    }
}

/* The rest pose's lowest joint or bone end (z). */
static float rest_low(const sk_model_t *m)
{
    static sk_pose_t pose;
    static sk_frames_t fr;
    static sk_vec3_t j[SK_MAX_JOINTS];
    float z = 1.0e30f;
    uint32_t i;
    sk_pose_rest(m, &pose);
    assert_int_equal(sk_fk(m, &pose, &fr), SK_OK);
    assert_int_equal(sk_fk_joints(m, &fr, j), SK_OK);
    for (i = 0; i < m->n_joints; i++) {
        z = j[i].z < z ? j[i].z : z;
    }
    for (i = 0; i < m->n_segments; i++) {
        sk_vec3_t e = sk_frames_point(&fr, i, m->seg[i].end_m);
        z = e.z < z ? e.z : z;
    }
    return z;
}

static int seg_index(const sk_model_t *m, const char *name)
{
    uint32_t i;
    for (i = 0; i < m->n_segments; i++) {
        if (strcmp(m->seg[i].name, name) == 0) {
            return (int)i;
        }
    }
    fail_msg("no segment %s", name);
    return -1;
}

/* model_scale_roles (skeltrack models --write --scale): each role's bones by
 * its factor, children's bases in a scaled frame with it, the feet kept on
 * the floor; everything else as it was. */
static void test_scale_roles(void **state)
{
    const sk_model_t *h = sk_model_human();
    sk_model_t m = *h;
    sk_model_t back;
    char path[600], err[256] = "";
    /* trunk neck head forelimb hindlimb tail other */
    float f[7] = {1.0f, 1.0f, 1.0f, 0.5f, 1.2f, 1.0f, 1.0f};
    int fa = seg_index(h, "l_forearm");
    int ua = seg_index(h, "l_upperarm");
    int th = seg_index(h, "l_thigh");
    int sh = seg_index(h, "l_shank");
    int tx = seg_index(h, "thorax");
    uint32_t i;
    (void)state;
    assert_int_equal(model_scale_roles(&m, f, err, sizeof err), 0);
    assert_float_equal(m.seg[fa].end_m.z, 0.5f * h->seg[fa].end_m.z, 1e-7);
    assert_float_equal(m.seg[fa].offset_m.z, 0.5f * h->seg[fa].offset_m.z, 1e-7); /* in the upper arm's frame */
    assert_float_equal(m.seg[ua].offset_m.y, h->seg[ua].offset_m.y, 0.0);         /* the shoulder on the thorax */
    assert_float_equal(m.seg[th].end_m.z, 1.2f * h->seg[th].end_m.z, 1e-7);
    assert_float_equal(m.seg[sh].offset_m.z, 1.2f * h->seg[sh].offset_m.z, 1e-7);
    assert_float_equal(m.seg[tx].end_m.z, h->seg[tx].end_m.z, 0.0);
    assert_float_equal(m.height_m, h->height_m, 0.0);
    for (i = 0; i < m.n_segments; i++) {
        assert_float_equal(m.seg[i].radius_m, h->seg[i].radius_m, 0.0);
    }
    /* longer legs lift the pelvis; the feet stay where they were */
    assert_true(m.seg[0].offset_m.z > h->seg[0].offset_m.z + 0.1f);
    assert_float_equal(rest_low(&m), rest_low(h), 1e-5);
    assert_int_equal(sk_model_validate(&m), SK_OK);
    snprintf(path, sizeof path, "%s/scaled.model", td_tmpdir());
    assert_int_equal(modelfile_write(path, &m, err, sizeof err), 0);
    assert_int_equal(modelfile_load(path, &back, err, sizeof err), 0);
    models_equal(&m, &back);
    /* out of range: refused, the model untouched */
    f[3] = 0.1f;
    back = *h;
    err[0] = 0;
    assert_int_equal(model_scale_roles(&back, f, err, sizeof err), -1);
    assert_non_null(strstr(err, "out of range"));
    models_equal(&back, h);
}

static void test_small_and_defaults(void **state)
{
    sk_model_t m;
    char err[256] = "";
    static const char nojoints[] = "model a\nbody quadruped\nheight 0.5\r\n"
                                   "segment root parent - offset 0 0 0.5 end 0.3 0 0 radius 0.1\n"
                                   "segment leg parent root offset 0 0 0 end 0 0 -0.5 radius 0.05\n";
    (void)state;
    assert_int_equal(modelfile_parse(small_model, strlen(small_model), &m, err, sizeof err), 0);
    assert_int_equal(m.n_segments, 2);
    assert_int_equal(m.seg[1].side, 1);
    assert_float_equal(m.seg[1].lim_lo_rad.z, -30.0 * 3.14159265358979 / 180.0, 1e-6);
    assert_int_equal(m.seg[1].role, SK_ROLE_HINDLIMB);
    /* without joint lines: one per segment base plus leaf ends */
    assert_int_equal(modelfile_parse(nojoints, strlen(nojoints), &m, err, sizeof err), 0);
    assert_int_equal(m.n_joints, 3);
    assert_true(sk_model_find_joint(&m, "leg_end") == 2);
    assert_int_equal(m.seg[0].role, SK_ROLE_OTHER);
}

static void test_bad_files(void **state)
{
    char buf[4096];
    int i;
    (void)state;
    expect_fail("model a\nbody biped\nheight 1\n"
                "segment pelvis parent - offset 0 0 1 end 0 0 1 radius 0.1\n"
                "segment thorax parent thorx offset 0 0 1 end 0 0 1 radius 0.1\n",
                "line 5: unknown parent 'thorx'");
    /* parent after child */
    expect_fail("model a\nbody biped\nheight 1\n"
                "segment pelvis parent - offset 0 0 1 end 0 0 1 radius 0.1\n"
                "segment head parent neck offset 0 0 1 end 0 0 1 radius 0.1\n"
                "segment neck parent pelvis offset 0 0 1 end 0 0 1 radius 0.1\n",
                "line 5: unknown parent 'neck'");
    expect_fail("model a\nbody biped\nheight 1\n"
                "segment pelvis parent - offset 0 0 end 0 0 1 radius 0.1\n",
                "line 4:");
    expect_fail("model a\nbody biped\nheight 1\n"
                "segment pelvis parent - offset 0 0 1 end 0 0 1 radius\n",
                "line 4: missing number");
    expect_fail("model a\nbody biped\nheight 1\n"
                "segment pelvis parent - offset 0 nan 1 end 0 0 1 radius 0.1\n",
                "line 4:");
    expect_fail("model a\nbody biped\nheight inf\n", "line 3:");
    expect_fail("model a\nbody biped\nheight 1\n"
                "segment pelvis parent - offset 0 0 1 end 0 0 1 radius 0.1 limits 10 0 0 -10 0 0\n",
                "line 4: limits");
    expect_fail("model a\nbody hexapod\n", "line 2:");
    expect_fail("model a\nbody biped\nheight 1\nbone x\n", "line 4: unknown keyword");
    expect_fail("model a\nbody biped\nheight 1\n"
                "segment a_very_long_segment_name_indeed parent - offset 0 0 1 end 0 0 1 radius 0.1\n",
                "line 4: segment name too long");
    expect_fail("model a\nbody biped\nheight 1\n"
                "segment pelvis parent - offset 0 0 1 end 0 0 1 radius 0.1\n"
                "joint j nowhere 0 0 0\n",
                "line 5:");
    expect_fail("model a\nbody biped\n", "missing 'height");
    expect_fail("", "line 0:");
    expect_fail("model a\nbody biped\nheight 1\n"
                "segment pelvis parent - offset 0 0 1 end 0 0 1 radius 0.1\n"
                "segment pelvis parent pelvis offset 0 0 1 end 0 0 1 radius 0.1\n",
                "line 5: duplicate");
    /* too many segments */
    {
        size_t n = (size_t)snprintf(buf, sizeof buf,
                                    "model a\nbody biped\nheight 1\n"
                                    "segment s0 parent - offset 0 0 1 end 0 0 1 radius 0.1\n");
        for (i = 1; i <= (int)SK_MAX_SEGMENTS; i++) {
            n += (size_t)snprintf(buf + n, sizeof buf - n,
                                  "segment s%d parent s%d offset 0 0 1 end 0 0 1 radius 0.1\n", i,
                                  i - 1);
        }
        assert_true(n < sizeof buf);
        expect_fail(buf, "more than");
    }
    /* binary junk */
    {
        uint32_t seed = 99u;
        int t;
        for (t = 0; t < 200; t++) {
            size_t k, len;
            sk_model_t m;
            char err[256];
            seed = seed * 1664525u + 1013904223u;
            len = 1 + (seed >> 8) % 512u;
            for (k = 0; k < len; k++) {
                seed = seed * 1664525u + 1013904223u;
                buf[k] = (char)(seed >> 24);
            }
            err[0] = '\0';
            assert_int_equal(modelfile_parse(buf, len, &m, err, sizeof err), -1);
            assert_true(strncmp(err, "line ", 5) == 0);
        }
    }
}

/* Every prefix of a small model: -1 with "line N:", or a valid model. */
static void test_truncation(void **state)
{
    size_t len = strlen(small_model), cut;
    (void)state;
    for (cut = 0; cut <= len; cut++) {
        sk_model_t m;
        char err[256];
        char *copy = malloc(cut > 0 ? cut : 1); /* tight: ASan sees over-reads */
        assert_non_null(copy);
        memcpy(copy, small_model, cut);
        err[0] = '\0';
        if (modelfile_parse(copy, cut, &m, err, sizeof err) == 0) {
            assert_int_equal(sk_model_validate(&m), SK_OK);
        } else {
            assert_true(strncmp(err, "line ", 5) == 0);
        }
        free(copy);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mouse),
        cmocka_unit_test(test_builtin_round_trip),
        cmocka_unit_test(test_scale_roles),
        cmocka_unit_test(test_small_and_defaults),
        cmocka_unit_test(test_bad_files),
        cmocka_unit_test(test_truncation),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
