/*
 * bvh.c - BVH output of a skeleton pose sequence.
 *
 * Conventions (also in the file's header comment and docs/formats.md):
 * skeltrack's world is x forward, y left, z up, metres. The BVH file is Y-up,
 * right-handed, centimetres, with BVH X = world y (left), BVH Y = world z (up),
 * BVH Z = world x (forward) - a proper rotation (cyclic axis permutation), so
 * no mirroring. Every joint has channels "Zrotation Xrotation Yrotation" in
 * degrees, composed intrinsically in file order: R = Rz(a) * Rx(b) * Ry(c),
 * and a joint's transform is T(OFFSET) * R. The ROOT has OFFSET 0 0 0 and its
 * position channels carry the root position. One JOINT per segment, in
 * depth-first order of the tree (children in index order); leaves get an
 * End Site at their bone end.
 */
#include "errfmt.h"
#include "bvh.h"

#include <math.h>
#include <stdarg.h>
#include <string.h>

static const double BVH_PI = 3.14159265358979323846;
#define BVH_CM_PER_M 100.0
#define BVH_COUNT_WIDTH 10

/* World vector (x fwd, y left, z up) -> BVH axes (X left, Y up, Z fwd). */
static void bvh_axes(sk_vec3_t w, double out[3])
{
    out[0] = (double)w.y;
    out[1] = (double)w.z;
    out[2] = (double)w.x;
}

/*
 * Depth-first order of the segment tree without recursion: order[k] is the
 * k-th segment written, depth[s] its nesting depth. Returns the count.
 */
static int bvh_order(const sk_model_t *m, int order[SK_MAX_SEGMENTS], int depth[SK_MAX_SEGMENTS])
{
    int stack[SK_MAX_SEGMENTS];
    int sp = 0, n = 0, i;
    int nseg = (int)m->n_segments;
    stack[sp++] = 0;
    depth[0] = 0;
    while (sp > 0 && n < nseg) {
        int s = stack[--sp];
        order[n++] = s;
        /* Push children in reverse index order so they come out in index order. */
        for (i = nseg - 1; i > s; i--) {
            if (m->seg[i].parent == s && sp < (int)SK_MAX_SEGMENTS) {
                depth[i] = depth[s] + 1;
                stack[sp++] = i;
            }
        }
    }
    return n;
}

static int bvh_is_leaf(const sk_model_t *m, int s)
{
    uint32_t i;
    for (i = (uint32_t)s + 1U; i < m->n_segments; i++) {
        if (m->seg[i].parent == s) {
            return 0;
        }
    }
    return 1;
}

static void bvh_indent(FILE *f, int d)
{
    int i;
    for (i = 0; i < d; i++) {
        fputc('\t', f);
    }
}

static void bvh_close_joint(FILE *f, const sk_model_t *m, int s, int d)
{
    if (bvh_is_leaf(m, s)) {
        double e[3];
        bvh_axes(m->seg[s].end_m, e);
        bvh_indent(f, d + 1);
        fputs("End Site\n", f);
        bvh_indent(f, d + 1);
        fputs("{\n", f);
        bvh_indent(f, d + 2);
        fprintf(f, "OFFSET %.6f %.6f %.6f\n", e[0] * BVH_CM_PER_M, e[1] * BVH_CM_PER_M,
                e[2] * BVH_CM_PER_M);
        bvh_indent(f, d + 1);
        fputs("}\n", f);
    }
    bvh_indent(f, d);
    fputs("}\n", f);
}

int bvh_open(bvh_writer_t *w, const char *path, const sk_model_t *m, double rate_hz, char *err,
             size_t errlen)
{
    int order[SK_MAX_SEGMENTS], depth[SK_MAX_SEGMENTS], open_stack[SK_MAX_SEGMENTS];
    int n, k, sp = 0;
    FILE *f;
    if (w == NULL) {
        sim_err(err, errlen, "bad arguments");
        return -1;
    }
    memset(w, 0, sizeof *w);
    if (path == NULL || m == NULL || !(rate_hz > 0.0) || !isfinite(rate_hz)) {
        sim_err(err, errlen, "bad arguments (path, model, rate)");
        return -1;
    }
    if (sk_model_validate(m) != SK_OK) {
        sim_err(err, errlen, "model does not validate");
        return -1;
    }
    n = bvh_order(m, order, depth);
    if (n != (int)m->n_segments) {
        sim_err(err, errlen, "model tree is not connected");
        return -1;
    }
    f = fopen(path, "wb");
    if (f == NULL) {
        sim_err(err, errlen, "cannot create %s", path);
        return -1;
    }
    fputs("HIERARCHY\n", f);
    for (k = 0; k < n; k++) {
        int s = order[k];
        double o[3];
        while (sp > 0 && depth[open_stack[sp - 1]] >= depth[s]) {
            sp--;
            bvh_close_joint(f, m, open_stack[sp], depth[open_stack[sp]]);
        }
        bvh_indent(f, depth[s]);
        fprintf(f, "%s %s\n", s == 0 ? "ROOT" : "JOINT", m->seg[s].name);
        bvh_indent(f, depth[s]);
        fputs("{\n", f);
        if (s == 0) {
            o[0] = o[1] = o[2] = 0.0;
        } else {
            bvh_axes(m->seg[s].offset_m, o);
        }
        bvh_indent(f, depth[s] + 1);
        fprintf(f, "OFFSET %.6f %.6f %.6f\n", o[0] * BVH_CM_PER_M, o[1] * BVH_CM_PER_M,
                o[2] * BVH_CM_PER_M);
        bvh_indent(f, depth[s] + 1);
        if (s == 0) {
            fputs("CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n", f);
        } else {
            fputs("CHANNELS 3 Zrotation Xrotation Yrotation\n", f);
        }
        open_stack[sp++] = s;
    }
    while (sp > 0) {
        sp--;
        bvh_close_joint(f, m, open_stack[sp], depth[open_stack[sp]]);
    }
    fputs("MOTION\n", f);
    fputs("Frames: ", f);
    w->count_pos = ftell(f);
    fprintf(f, "%*ld\n", BVH_COUNT_WIDTH, 0L);
    fprintf(f, "Frame Time: %.8f\n", 1.0 / rate_hz);
    if (ferror(f) || w->count_pos < 0) {
        fclose(f);
        sim_err(err, errlen, "write error on %s", path);
        return -1;
    }
    w->f = f;
    w->m = m;
    w->n_frames = 0;
    return 0;
}

/* Local rotation (unit quaternion, world axes) -> ZXY Euler degrees in BVH axes. */
static void bvh_euler_zxy(sk_quat_t q, double deg[3])
{
    double w = (double)q.w, x, y, z, n, r[3][3], a, b, c;
    /* The axis change is a rotation A; A q A^T has its vector part permuted. */
    x = (double)q.y;
    y = (double)q.z;
    z = (double)q.x;
    n = sqrt(w * w + x * x + y * y + z * z);
    if (!(n > 1e-12) || !isfinite(n)) {
        deg[0] = deg[1] = deg[2] = 0.0;
        return;
    }
    w /= n;
    x /= n;
    y /= n;
    z /= n;
    r[0][0] = 1.0 - 2.0 * (y * y + z * z);
    r[0][1] = 2.0 * (x * y - w * z);
    r[1][0] = 2.0 * (x * y + w * z);
    r[1][1] = 1.0 - 2.0 * (x * x + z * z);
    r[2][0] = 2.0 * (x * z - w * y);
    r[2][1] = 2.0 * (y * z + w * x);
    r[2][2] = 1.0 - 2.0 * (x * x + y * y);
    /* R = Rz(a) Rx(b) Ry(c): r21 = sin b, r01 = -sin a cos b, r11 = cos a cos b,
     * r20 = -cos b sin c, r22 = cos b cos c. */
    if (r[2][1] > 1.0) {
        r[2][1] = 1.0;
    }
    if (r[2][1] < -1.0) {
        r[2][1] = -1.0;
    }
    b = asin(r[2][1]);
    if (fabs(r[2][1]) < 1.0 - 1e-12) {
        a = atan2(-r[0][1], r[1][1]);
        c = atan2(-r[2][0], r[2][2]);
    } else {
        /* Gimbal lock: only a + c (or a - c) is defined; put it all in a. */
        a = atan2(r[1][0], r[0][0]);
        c = 0.0;
    }
    deg[0] = a * 180.0 / BVH_PI;
    deg[1] = b * 180.0 / BVH_PI;
    deg[2] = c * 180.0 / BVH_PI;
}

int bvh_frame(bvh_writer_t *w, const sk_pose_t *pose)
{
    int order[SK_MAX_SEGMENTS], depth[SK_MAX_SEGMENTS];
    int n, k;
    const sk_model_t *m;
    sk_vec3_t root;
    double p[3];
    if (w == NULL || w->f == NULL || w->m == NULL) {
        return -1;
    }
    m = w->m;
    n = bvh_order(m, order, depth);
    root = (pose != NULL && sk_vec3_isfinite(pose->root_m)) ? pose->root_m : m->seg[0].offset_m;
    bvh_axes(root, p);
    fprintf(w->f, "%.6f %.6f %.6f", p[0] * BVH_CM_PER_M, p[1] * BVH_CM_PER_M,
            p[2] * BVH_CM_PER_M);
    for (k = 0; k < n; k++) {
        double e[3];
        sk_quat_t q = pose != NULL ? pose->q[order[k]] : sk_quat_identity();
        bvh_euler_zxy(q, e);
        fprintf(w->f, " %.6f %.6f %.6f", e[0], e[1], e[2]);
    }
    fputc('\n', w->f);
    w->n_frames++;
    return ferror(w->f) ? -1 : 0;
}

int bvh_close(bvh_writer_t *w)
{
    int rc = 0;
    if (w == NULL || w->f == NULL) {
        return -1;
    }
    if (fseek(w->f, w->count_pos, SEEK_SET) != 0) {
        rc = -1;
    } else {
        fprintf(w->f, "%*ld", BVH_COUNT_WIDTH, w->n_frames);
    }
    if (ferror(w->f)) {
        rc = -1;
    }
    if (fclose(w->f) != 0) {
        rc = -1;
    }
    w->f = NULL;
    return rc;
}
