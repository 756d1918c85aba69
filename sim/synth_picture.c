/*
 * synth_picture.c - a side view of one synthetic frame as SVG: the truth
 * skeleton (bones and joints; the far, right side lighter), the markers as
 * recorded (filled: seen, hollow: occluded or merged, at their attachment
 * point) and the ghost points, projected onto the subject's sagittal plane
 * (horizontal axis: along the heading, relative to the root).
 */
#include <math.h>
#include <stdio.h>

#include "svg.h"
#include "synth_internal.h"

int synth_write_picture(const synth_result_t *r, long frame, const char *path, char *err, size_t errlen)
{
    const sk_model_t *m = &r->model;
    sk_frames_t fr;
    sk_vec3_t fwd, root;
    sk_vec3_t js[SK_MAX_JOINTS];
    svg_t s;
    double H = (double)m->height_m;
    double u0, u1, v1;
    uint32_t i;
    int k;
    char buf[160];
    if (frame < 0 || frame >= r->n_frames) {
        snprintf(err, errlen, "--picture-frame %ld out of range (0..%ld)", frame, r->n_frames - 1);
        return -1;
    }
    (void)sk_fk(m, &r->poses[frame], &fr);
    (void)sk_fk_joints(m, &fr, js);
    fwd = sk_mat3_mulv(fr.rmat[0], sk_vec3(1.0f, 0.0f, 0.0f));
    fwd.z = 0.0f;
    if (sk_vec3_normalize(fwd, &fwd) != SK_OK) {
        fwd = sk_vec3(1.0f, 0.0f, 0.0f);
    }
    root = r->poses[frame].root_m;
    if (m->body == (uint32_t)SK_BODY_QUADRUPED) {
        u0 = -1.2 * H;
        u1 = 1.4 * H;
        v1 = 1.5 * H;
    } else {
        u0 = -0.7 * H;
        u1 = 0.7 * H;
        v1 = 1.15 * H;
    }
#define U(p) ((double)sk_vec3_dot(sk_vec3_sub((p), root), fwd))
    if (svg_open(&s, path, 800.0, 560.0, u0, u1, -0.05 * H, v1) != 0) {
        snprintf(err, errlen, "%s: cannot open for writing", path);
        return -1;
    }
    svg_line(&s, s.u0, 0.0, s.u1, 0.0, "#8a6d3b", 2.0); /* floor */
    /* far side first so the near (left) side is drawn over it */
    for (k = 0; k < 2; k++) {
        for (i = 0; i < m->n_segments; i++) {
            sk_vec3_t a, b;
            int far = m->seg[i].side < 0;
            if (far != (k == 0)) {
                continue;
            }
            sk_frames_bone(m, &fr, i, &a, &b);
            svg_line(&s, U(a), (double)a.z, U(b), (double)b.z, far ? "#b8b8b8" : "#333333", far ? 5.0 : 6.0);
        }
    }
    for (i = 0; i < m->n_joints; i++) {
        svg_circle(&s, U(js[i]), (double)js[i].z, 3.0, "#222222", "none");
    }
    for (k = 0; k < r->n_markers; k++) {
        const float *o = rec_at_c(&r->rec, frame, k);
        int seg = r->markers[k].segment;
        const char *col = m->seg[seg].side > 0 ? "#1f77b4" : (m->seg[seg].side < 0 ? "#ff9f4a" : "#2ca02c");
        if (isfinite(o[0])) {
            sk_vec3_t p = sk_vec3(o[0], o[1], o[2]);
            svg_circle(&s, U(p), (double)p.z, 4.5, col, "black");
        } else {
            sk_vec3_t p = synth_attachment(r, k, frame, 1);
            svg_circle(&s, U(p), (double)p.z, 4.5, "none", col);
        }
    }
    for (k = r->n_markers; k < r->rec.n_points; k++) {
        const float *o = rec_at_c(&r->rec, frame, k);
        if (isfinite(o[0])) {
            sk_vec3_t p = sk_vec3(o[0], o[1], o[2]);
            svg_cross(&s, U(p), (double)p.z, 5.0, "#d62728");
        }
    }
#undef U
    svg_axes(&s, H > 1.2 ? 0.25 : 0.1, "along heading, relative to the root (m)", "height (m)");
    snprintf(buf, sizeof buf, "skeltrack synth: %s, motion %s, seed %lu, frame %ld (t = %.3f s), %d markers",
             m->name, r->params.motion, (unsigned long)r->params.seed, frame, (double)frame / r->rate_hz,
             r->n_markers);
    svg_text_px(&s, 60.0, 24.0, 14.0, buf);
    svg_text_px(&s, 60.0, 42.0, 11.0,
                "markers: blue left, orange right, green midline; hollow = occluded/merged; red x = ghost; "
                "grey = far-side bones");
    if (svg_close(&s) != 0) {
        snprintf(err, errlen, "%s: write failed", path);
        return -1;
    }
    return 0;
}
