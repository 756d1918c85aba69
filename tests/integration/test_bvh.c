/*
 * test_bvh.c - the BVH writer: write random (seeded) poses of the built-in
 * models, parse the file back with an independent minimal BVH reader,
 * re-compose the Euler channels as a BVH reader does (intrinsic, file order)
 * and check that every segment base, leaf end site and model joint lands
 * where sk_fk / sk_fk_joints put it. Also the patched Frames count.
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

#include "bvh.h"
#include "test_data.h"

#define MAXJ 128
#define NFRAMES 40
/* Tolerance on world positions: single-precision FK vs double re-composition
 * of 6-decimal degrees and centimetres; 20 micrometres. */
#define POS_TOL_M 2e-5

typedef struct {
    char name[72];
    int parent;
    int is_end;
    double off[3];
    int nch;
    char ch[6][12];
} bj_t;

typedef struct {
    bj_t j[MAXJ];
    int n;
    long frames;
    double frame_time;
    double *motion; /* frames * total channels */
    int nchan;
} bvh_t;

static int next_tok(FILE *f, char *tok, size_t n)
{
    return fscanf(f, "%63s", tok) == 1 && strlen(tok) < n;
}

static void parse_bvh(const char *path, bvh_t *b)
{
    FILE *f = fopen(path, "rb");
    char tok[64];
    int stack[MAXJ], sp = 0, last = -1;
    long i;
    assert_non_null(f);
    memset(b, 0, sizeof *b);
    assert_true(next_tok(f, tok, sizeof tok));
    assert_string_equal(tok, "HIERARCHY");
    while (next_tok(f, tok, sizeof tok)) {
        if (strcmp(tok, "ROOT") == 0 || strcmp(tok, "JOINT") == 0 || strcmp(tok, "End") == 0) {
            bj_t *j;
            assert_true(b->n < MAXJ);
            j = &b->j[b->n];
            if (tok[0] == 'E') {
                assert_true(next_tok(f, tok, sizeof tok)); /* Site */
                j->is_end = 1;
                {
                    char site[64];
                    memcpy(site, b->j[stack[sp - 1]].name, sizeof site);
                    site[sizeof site - 1] = '\0';
                    snprintf(j->name, sizeof j->name, "%s_site", site);
                }
            } else {
                assert_true(next_tok(f, j->name, sizeof j->name));
            }
            j->parent = sp > 0 ? stack[sp - 1] : -1;
            last = b->n++;
        } else if (strcmp(tok, "{") == 0) {
            stack[sp++] = last;
        } else if (strcmp(tok, "}") == 0) {
            assert_true(sp > 0);
            sp--;
        } else if (strcmp(tok, "OFFSET") == 0) {
            bj_t *j = &b->j[stack[sp - 1]];
            assert_int_equal(fscanf(f, "%lf %lf %lf", &j->off[0], &j->off[1], &j->off[2]), 3);
        } else if (strcmp(tok, "CHANNELS") == 0) {
            bj_t *j = &b->j[stack[sp - 1]];
            int k;
            assert_int_equal(fscanf(f, "%d", &j->nch), 1);
            assert_true(j->nch == 3 || j->nch == 6);
            for (k = 0; k < j->nch; k++) {
                assert_true(next_tok(f, j->ch[k], sizeof j->ch[k]));
            }
            b->nchan += j->nch;
        } else if (strcmp(tok, "MOTION") == 0) {
            break;
        } else {
            fail_msg("unexpected token '%s'", tok);
        }
    }
    assert_int_equal(sp, 0);
    assert_int_equal(fscanf(f, " Frames: %ld", &b->frames), 1);
    assert_int_equal(fscanf(f, " Frame Time: %lf", &b->frame_time), 1);
    b->motion = calloc((size_t)(b->frames > 0 ? b->frames : 1) * (size_t)b->nchan, sizeof(double));
    assert_non_null(b->motion);
    for (i = 0; i < b->frames * b->nchan; i++) {
        assert_int_equal(fscanf(f, "%lf", &b->motion[i]), 1);
    }
    /* nothing after the last frame */
    assert_int_equal(fscanf(f, "%63s", tok), EOF);
    fclose(f);
}

typedef struct {
    double r[3][3];
} m3_t;

static m3_t m3_mul(m3_t a, m3_t b)
{
    m3_t c;
    int i, j, k;
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            c.r[i][j] = 0.0;
            for (k = 0; k < 3; k++) {
                c.r[i][j] += a.r[i][k] * b.r[k][j];
            }
        }
    }
    return c;
}

static m3_t m3_axis(char axis, double deg)
{
    double a = deg * 3.14159265358979323846 / 180.0, c = cos(a), s = sin(a);
    m3_t m;
    memset(&m, 0, sizeof m);
    if (axis == 'X') {
        m.r[0][0] = 1.0;
        m.r[1][1] = c;
        m.r[1][2] = -s;
        m.r[2][1] = s;
        m.r[2][2] = c;
    } else if (axis == 'Y') {
        m.r[1][1] = 1.0;
        m.r[0][0] = c;
        m.r[0][2] = s;
        m.r[2][0] = -s;
        m.r[2][2] = c;
    } else {
        m.r[2][2] = 1.0;
        m.r[0][0] = c;
        m.r[0][1] = -s;
        m.r[1][0] = s;
        m.r[1][1] = c;
    }
    return m;
}

/* BVH FK of one frame: global position (BVH axes, cm) and rotation per joint. */
static void bvh_fk(const bvh_t *b, long frame, double pos[MAXJ][3], m3_t rot[MAXJ])
{
    const double *v = b->motion + frame * b->nchan;
    int i, k, a, c = 0;
    for (i = 0; i < b->n; i++) {
        const bj_t *j = &b->j[i];
        double t[3] = {j->off[0], j->off[1], j->off[2]};
        m3_t r;
        memset(&r, 0, sizeof r);
        r.r[0][0] = r.r[1][1] = r.r[2][2] = 1.0;
        for (k = 0; k < j->nch; k++) {
            double x = v[c++];
            if (strstr(j->ch[k], "position") != NULL) {
                t[j->ch[k][0] - 'X'] += x;
            } else {
                r = m3_mul(r, m3_axis(j->ch[k][0], x)); /* intrinsic: file order */
            }
        }
        if (j->parent < 0) {
            for (a = 0; a < 3; a++) {
                pos[i][a] = t[a];
            }
            rot[i] = r;
        } else {
            const m3_t *pr = &rot[j->parent];
            for (a = 0; a < 3; a++) {
                pos[i][a] = pos[j->parent][a] + pr->r[a][0] * t[0] + pr->r[a][1] * t[1] +
                            pr->r[a][2] * t[2];
            }
            rot[i] = m3_mul(*pr, r);
        }
    }
}

/* BVH (X left, Y up, Z fwd, cm) -> world (x fwd, y left, z up, m). */
static sk_vec3_t to_world(const double p[3])
{
    return sk_vec3((float)(p[2] / 100.0), (float)(p[0] / 100.0), (float)(p[1] / 100.0));
}

static uint32_t rnd(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return *s >> 8;
}

static float urand(uint32_t *s, float lo, float hi)
{
    return lo + (hi - lo) * (float)(rnd(s) % 1000001u) / 1000000.0f;
}

static void random_pose(const sk_model_t *m, uint32_t *s, sk_pose_t *p)
{
    uint32_t i;
    p->root_m = sk_vec3(urand(s, -2.0f, 2.0f), urand(s, -2.0f, 2.0f), urand(s, 0.0f, 1.5f));
    for (i = 0; i < SK_MAX_SEGMENTS; i++) {
        sk_vec3_t axis = sk_vec3(urand(s, -1, 1), urand(s, -1, 1), urand(s, -1, 1));
        float ang = urand(s, 0.0f, 3.1f);
        p->q[i] = i < m->n_segments ? sk_quat_from_axis_angle(axis, ang) : sk_quat_identity();
    }
}

static void check_model(const sk_model_t *m, uint32_t seed)
{
    char path[600], err[256] = "";
    bvh_writer_t w;
    bvh_t b;
    static sk_pose_t poses[NFRAMES];
    long fr;
    uint32_t s = seed, i;
    int bi;
    snprintf(path, sizeof path, "%s/%s.bvh", td_tmpdir(), m->name);
    if (bvh_open(&w, path, m, 120.0, err, sizeof err) != 0) {
        fail_msg("%s", err);
    }
    for (fr = 0; fr < NFRAMES; fr++) {
        if (fr == 0) {
            sk_pose_rest(m, &poses[fr]);
            assert_int_equal(bvh_frame(&w, NULL), 0); /* NULL = rest pose */
            continue;
        }
        random_pose(m, &s, &poses[fr]);
        if (fr == 1) {
            /* gimbal case: 90 degrees about world y = BVH X (the middle channel) */
            for (i = 0; i < m->n_segments; i++) {
                poses[fr].q[i] = sk_quat_from_axis_angle(sk_vec3(0, 1, 0), 1.5707963f);
            }
        }
        assert_int_equal(bvh_frame(&w, &poses[fr]), 0);
    }
    assert_int_equal(bvh_close(&w), 0);

    parse_bvh(path, &b);
    assert_int_equal(b.frames, NFRAMES);
    assert_float_equal(b.frame_time, 1.0 / 120.0, 1e-8);
    assert_int_equal(b.nchan, 6 + 3 * ((int)m->n_segments - 1));
    for (fr = 0; fr < NFRAMES; fr++) {
        double pos[MAXJ][3];
        m3_t rot[MAXJ];
        sk_frames_t f;
        sk_vec3_t joints[SK_MAX_JOINTS];
        bvh_fk(&b, fr, pos, rot);
        assert_true(sk_fk(m, &poses[fr], &f) == SK_OK);
        assert_int_equal(sk_fk_joints(m, &f, joints), SK_OK);
        for (bi = 0; bi < b.n; bi++) {
            sk_vec3_t got = to_world(pos[bi]), want;
            int32_t seg;
            if (b.j[bi].is_end) {
                seg = sk_model_find_segment(m, b.j[b.j[bi].parent].name);
                assert_true(seg >= 0);
                sk_frames_bone(m, &f, (uint32_t)seg, NULL, &want);
            } else {
                seg = sk_model_find_segment(m, b.j[bi].name);
                assert_true(seg >= 0);
                want = f.pos_m[seg];
            }
            if (!(sk_vec3_dist(got, want) < POS_TOL_M)) {
                fail_msg("%s frame %ld %s: bvh (%g %g %g) fk (%g %g %g)", m->name, fr,
                         b.j[bi].name, (double)got.x, (double)got.y, (double)got.z,
                         (double)want.x, (double)want.y, (double)want.z);
            }
        }
        /* model joints through the BVH segment frames */
        for (i = 0; i < m->n_joints; i++) {
            const sk_joint_t *jt = &m->joint[i];
            double l[3] = {(double)jt->local_m.y * 100.0, (double)jt->local_m.z * 100.0,
                           (double)jt->local_m.x * 100.0};
            double p[3];
            int a;
            for (bi = 0; bi < b.n; bi++) {
                if (!b.j[bi].is_end && strcmp(b.j[bi].name, m->seg[jt->segment].name) == 0) {
                    break;
                }
            }
            assert_true(bi < b.n);
            for (a = 0; a < 3; a++) {
                p[a] = pos[bi][a] + rot[bi].r[a][0] * l[0] + rot[bi].r[a][1] * l[1] +
                       rot[bi].r[a][2] * l[2];
            }
            assert_true(sk_vec3_dist(to_world(p), joints[i]) < POS_TOL_M);
        }
    }
    free(b.motion);
}

static void test_sheep(void **state)
{
    (void)state;
    check_model(sk_model_sheep(), 2024u);
}

static void test_human(void **state)
{
    (void)state;
    check_model(sk_model_human(), 7u);
}

static void test_empty_and_args(void **state)
{
    char path[600], err[256] = "";
    bvh_writer_t w;
    bvh_t b;
    (void)state;
    snprintf(path, sizeof path, "%s/empty.bvh", td_tmpdir());
    assert_int_equal(bvh_open(&w, path, sk_model_human(), 100.0, err, sizeof err), 0);
    assert_int_equal(bvh_close(&w), 0);
    parse_bvh(path, &b);
    assert_int_equal(b.frames, 0);
    free(b.motion);
    assert_int_equal(bvh_open(&w, path, sk_model_human(), 0.0, err, sizeof err), -1);
    assert_int_equal(bvh_open(&w, "/nonexistent/dir/x.bvh", sk_model_human(), 100.0, err,
                              sizeof err),
                     -1);
    assert_true(err[0] != '\0');
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sheep),
        cmocka_unit_test(test_human),
        cmocka_unit_test(test_empty_and_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
