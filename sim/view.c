/*
 * view.c - writes the `skeltrack view` page (see view.h): the data object
 * D of view_page.h from a recording, its labeled version and its joints.
 *
 * Coordinates are written as whole millimetres, which keeps the page small
 * and the output identical from run to run.
 */
#include "view.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "errfmt.h"
#include "jointcsv.h"
#include "plot.h"
#include "rec.h"
#include "view_page.h"

void view_opts_default(view_opts_t *o)
{
    memset(o, 0, sizeof *o);
    o->every = 1;
    o->max_frames = 6000;
    o->max_bytes = 16L * 1024 * 1024;
}

/* A JSON string safe inside a <script> element. */
static void js_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') {
            fprintf(f, "\\%c", c);
        } else if (c < 0x20 || c == '<' || c == '>' || c == '&') {
            fprintf(f, "\\u%04x", c);
        } else {
            fputc(c, f);
        }
    }
    fputc('"', f);
}

static long mm(double v)
{
    return lround(v * 1000.0);
}

static const char *base_name(const char *p)
{
    const char *s = strrchr(p, '/');
    return s ? s + 1 : p;
}

int view_write(const view_opts_t *o, view_info_t *info, char *err, size_t errlen)
{
    static sk_model_t m;
    rec_t rec, lab;
    jcsv_t jc;
    int col[SK_MAX_JOINTS], parent[SK_MAX_JOINTS];
    int have_rec = 0, rc = -1, p, j, n_mk = 0;
    long f, nf, every, n_out, est = 0;
    double size_m = 0.0;
    char e2[256];
    FILE *out = NULL;
    size_t i;

    memset(info, 0, sizeof *info);
    memset(&rec, 0, sizeof rec);
    memset(&lab, 0, sizeof lab);
    memset(&jc, 0, sizeof jc);
    if (rec_read_any(o->rec, &rec, e2, sizeof e2) != 0) {
        sim_err_path(err, errlen, o->rec, e2);
        return -1;
    }
    have_rec = 1;
    {
        int sign = 1, up = rec_detect_up(&rec, &sign);
        if (up < 0) {
            up = 2;
            sign = 1;
        }
        rec_make_z_up(&rec, up, sign); /* as track does before it shuffles */
    }
    if (rec_read_any(o->labeled, &lab, e2, sizeof e2) != 0) {
        sim_err_path(err, errlen, o->labeled, e2);
        goto done;
    }
    if (jcsv_read(o->joints, &jc, e2, sizeof e2) != 0) {
        sim_err_path(err, errlen, o->joints, e2);
        goto done;
    }
    if (plot_model_for(o->model, &jc, &m, col, e2, sizeof e2) != 0) {
        if (o->model) {
            sim_err(err, errlen, "%s", e2); /* already "MODEL: reason" */
        } else {
            sim_err_path(err, errlen, o->joints, e2);
        }
        goto done;
    }
    plot_joint_parents(&m, parent);
    nf = lab.n_frames < jc.n_frames ? lab.n_frames : jc.n_frames;
    if (nf < 1) {
        sim_err(err, errlen, "%s: no frame", o->labeled);
        goto done;
    }
    if (rec.n_frames != lab.n_frames) {
        /* a labeled file of another recording would play against wrong input points */
        if (rec.n_frames < nf) {
            sim_err(err, errlen, "%s: %ld frames, but %s has %ld (not the recording it was tracked from?)", o->rec,
                    rec.n_frames, o->labeled, lab.n_frames);
            goto done;
        }
    }
    for (p = 0; p < lab.n_points; p++) {
        n_mk += lab.points[p].kind == REC_MARKER;
    }
    info->n_markers = n_mk;
    info->n_ghost_points = lab.n_points - n_mk;
    info->n_joints = (int)m.n_joints;
    /* size of the subject: largest joint extent over a few frames */
    for (f = 0; f < nf; f += nf / 20 + 1) {
        double lo[3] = {1e30, 1e30, 1e30}, hi[3] = {-1e30, -1e30, -1e30};
        int k, n = 0;
        for (j = 0; j < (int)m.n_joints; j++) {
            const float *a;
            if (col[j] < 0) continue;
            a = &jc.xyz[((size_t)f * (size_t)jc.n_joints + (size_t)col[j]) * 3];
            if (!isfinite(a[0])) continue;
            for (k = 0; k < 3; k++) {
                lo[k] = fmin(lo[k], a[k]);
                hi[k] = fmax(hi[k], a[k]);
            }
            n++;
        }
        if (n > 1) {
            for (k = 0; k < 3; k++) size_m = fmax(size_m, hi[k] - lo[k]);
        }
    }
    if (!(size_m > 0.0)) size_m = (double)m.height_m > 0.0 ? (double)m.height_m : 1.0;
    /* decimation: frame count, then the byte budget (about 7 bytes a number) */
    every = o->every > 0 ? o->every : 1;
    if (o->max_frames > 0 && (nf + every - 1) / every > o->max_frames) every = (nf + o->max_frames - 1) / o->max_frames;
    for (f = 0; f < nf; f++) {
        long pts = 0;
        for (p = 0; p < lab.n_points; p++) pts += rec_present(&lab, f, p);
        if (f < rec.n_frames) {
            for (p = 0; p < rec.n_points; p++) pts += rec.points[p].kind != REC_MODEL && rec_present(&rec, f, p);
        }
        est += 28 * pts + 18 * (long)m.n_joints + 24;
    }
    while (o->max_bytes > 0 && est / every > o->max_bytes && every < nf) every++;
    n_out = (nf + every - 1) / every;

    out = fopen(o->out, "w");
    if (!out) {
        sim_err(err, errlen, "%s: cannot open for writing (%s)", o->out, strerror(errno));
        goto done;
    }
    for (i = 0; view_page_head[i] != NULL; i++) fputs(view_page_head[i], out);
    fputs("{\n\"title\": ", out);
    {
        char t[600];
        if (o->title) snprintf(t, sizeof t, "%s", o->title);
        else snprintf(t, sizeof t, "skeltrack view: %s (labeled %s, joints %s)", base_name(o->rec), base_name(o->labeled),
                      base_name(o->joints));
        js_str(out, t);
        if (every > 1) {
            snprintf(t, sizeof t, "%ld of %ld frames shown (every %ld-th frame: the page is kept under %ld frames and about %ld MB)",
                     n_out, nf, every, o->max_frames, o->max_bytes / (1024 * 1024));
        } else {
            snprintf(t, sizeof t, "all %ld frames. Drag: orbit, wheel: zoom, space: play/pause, arrows: step. Markers coloured by "
                     "tracker label, ghosts grey, orange rings: input points of %s", nf, base_name(o->rec));
        }
        fputs(",\n\"note\": ", out);
        js_str(out, t);
    }
    fprintf(out, ",\n\"model\": ");
    js_str(out, m.name);
    {
        /* the subject's heading in the first frame with a skeleton, for the first camera */
        double yaw = 0.0;
        float xyz[3 * SK_MAX_JOINTS];
        for (f = 0; f < nf; f++) {
            for (j = 0; j < (int)m.n_joints; j++) {
                const float *a = col[j] >= 0 ? &jc.xyz[((size_t)f * (size_t)jc.n_joints + (size_t)col[j]) * 3] : NULL;
                xyz[3 * j] = a ? a[0] : NAN;
                xyz[3 * j + 1] = a ? a[1] : NAN;
                xyz[3 * j + 2] = a ? a[2] : NAN;
            }
            if (plot_heading(&m, xyz, &yaw) == 0) break;
        }
        fprintf(out, ",\n\"heading\": %.4f", f < nf ? yaw : 0.0);
    }
    fprintf(out, ",\n\"rate\": %.9g,\n\"every\": %ld,\n\"frames_total\": %ld,\n\"size\": %ld,\n\"joints\": [", lab.rate_hz > 0 ? lab.rate_hz : 100.0,
            every, nf, mm(size_m));
    for (j = 0; j < (int)m.n_joints; j++) {
        if (j) fputc(',', out);
        js_str(out, m.joint[j].name);
    }
    fputs("],\n\"parent\": [", out);
    for (j = 0; j < (int)m.n_joints; j++) fprintf(out, "%s%d", j ? "," : "", parent[j]);
    fputs("],\n\"side\": [", out);
    for (j = 0; j < (int)m.n_joints; j++) fprintf(out, "%s%d", j ? "," : "", (int)m.seg[m.joint[j].segment].side);
    fputs("],\n\"labels\": [", out);
    for (p = 0, j = 0; p < lab.n_points; p++) {
        if (lab.points[p].kind != REC_MARKER) continue;
        if (j++) fputc(',', out);
        js_str(out, lab.points[p].label);
    }
    fputs("],\n\"F\": [", out);
    for (f = 0; f < nf; f += every) fprintf(out, "%s%ld", f ? "," : "", f);
    fputs("],\n\"T\": [", out);
    for (f = 0; f < nf; f += every) fprintf(out, "%s%.4f", f ? "," : "", jc.time_s[f]);
    fputs("],\n\"P\": [\n", out);
    for (f = 0; f < nf; f += every) {
        int k = 0, first = 1;
        fputc('[', out);
        for (p = 0; p < lab.n_points; p++) {
            int mk = lab.points[p].kind == REC_MARKER;
            const float *a = rec_at_c(&lab, f, p);
            if (rec_present(&lab, f, p)) {
                fprintf(out, "%s%d,%ld,%ld,%ld", first ? "" : ",", mk ? k : -1, mm(a[0]), mm(a[1]), mm(a[2]));
                first = 0;
            }
            k += mk;
        }
        fputs(f + every < nf ? "],\n" : "]\n", out);
    }
    fputs("],\n\"J\": [\n", out);
    for (f = 0; f < nf; f += every) {
        int any = 0;
        for (j = 0; j < (int)m.n_joints && !any; j++) {
            any = col[j] >= 0 && isfinite(jc.xyz[((size_t)f * (size_t)jc.n_joints + (size_t)col[j]) * 3]);
        }
        if (!any) {
            fputs("null", out);
        } else {
            fputc('[', out);
            for (j = 0; j < (int)m.n_joints; j++) {
                const float *a = col[j] >= 0 ? &jc.xyz[((size_t)f * (size_t)jc.n_joints + (size_t)col[j]) * 3] : NULL;
                if (j) fputc(',', out);
                if (a && isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2])) fprintf(out, "%ld,%ld,%ld", mm(a[0]), mm(a[1]), mm(a[2]));
                else fputs("null,null,null", out);
            }
            fputc(']', out);
        }
        fputs(f + every < nf ? ",\n" : "\n", out);
    }
    fputs("],\n\"R\": [\n", out);
    for (f = 0; f < nf; f += every) {
        int first = 1;
        fputc('[', out);
        for (p = 0; f < rec.n_frames && p < rec.n_points; p++) {
            const float *a = rec_at_c(&rec, f, p);
            if (rec.points[p].kind == REC_MODEL || !rec_present(&rec, f, p)) continue;
            fprintf(out, "%s%ld,%ld,%ld", first ? "" : ",", mm(a[0]), mm(a[1]), mm(a[2]));
            first = 0;
        }
        fputs(f + every < nf ? "],\n" : "]\n", out);
    }
    fputs("]\n}", out);
    for (i = 0; view_page_tail[i] != NULL; i++) fputs(view_page_tail[i], out);
    info->bytes = ftell(out);
    {
        int bad = ferror(out) != 0;
        if (fclose(out) != 0) bad = 1;
        out = NULL;
        if (bad) {
            sim_err(err, errlen, "%s: write failed", o->out);
            remove(o->out);
            goto done;
        }
    }
    info->frames_total = nf;
    info->frames_written = n_out;
    info->every = every;
    rc = 0;
done:
    if (have_rec) rec_free(&rec);
    rec_free(&lab);
    jcsv_free(&jc);
    return rc;
}
