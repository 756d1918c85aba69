/*
 * cmd_plot.c - `skeltrack plot KIND ...`: the figures of the paper and of
 * the benches as SVG, drawn by skeltrack itself (docs/figures.md):
 *
 *   velocity  a joint's velocity over time from joint CSVs (paper Fig. 4)
 *   lambda    lambda_50 over time from `track --frame-log` CSVs (Fig. 3)
 *   init      Table I / II threshold shares of an eval-init REPORT.json,
 *             next to the paper's figures
 *   frame     one frame: markers and the solved skeleton, side and top view
 *             (Fig. 1)
 *   bench     cost per frame against markers or segments (bench results.json)
 *
 * Every figure has a title, axes with units and tick labels, and a legend.
 * Output is deterministic: the same inputs give the same bytes.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "errfmt.h"
#include "jointcsv.h"
#include "plot.h"
#include "rec.h"

#define PLOT_MAX_SERIES 6

static void usage(FILE *f)
{
    fprintf(f,
            "usage: skeltrack plot KIND [options] -o OUT.svg\n"
            "  velocity --joint NAME --in JOINTS.csv [--label L] [--in JOINTS2.csv [--label L2]] ...\n"
            "           [--component speed|x|y|z] [--from S] [--to S]      joint velocity over time (Fig. 4)\n"
            "  lambda   --in FRAMES.csv [--label L] [--in ...] [--linear] [--from S] [--to S]\n"
            "           lambda_50 over time from `track --frame-log` files (Fig. 3)\n"
            "  init     --report REPORT.json [--paper table1|table2|none] [--label L]\n"
            "           eval-init threshold shares next to the paper's Table I / II\n"
            "  frame    --labeled LABELED.(c3d|trc) --joints JOINTS.csv [--model M] [--frame N]\n"
            "           markers and solved skeleton of one frame, side and top view (Fig. 1)\n"
            "  bench    --in results.json [--x markers|segments]   step cost against markers or segments\n"
            "common: -o/--out OUT.svg (required), --title T\n");
}

typedef struct {
    const char *kind;
    const char *out;
    const char *title;
    const char *in[PLOT_MAX_SERIES];
    const char *label[PLOT_MAX_SERIES];
    int n_in;
    const char *joint, *component, *report, *paper, *labeled, *joints, *model, *xaxis;
    double from_s, to_s;
    long frame;
    int linear;
} plot_opts_t;

static int write_fail(chart_t *c, const char *out)
{
    if (chart_close(c) != 0) {
        cli_error("%s: write failed", out);
        return 1;
    }
    return 0;
}

/* ---- velocity ---------------------------------------------------------- */

static int plot_velocity(const plot_opts_t *o)
{
    jcsv_t jc[PLOT_MAX_SERIES];
    double *xs[PLOT_MAX_SERIES], *ys[PLOT_MAX_SERIES], acc[PLOT_MAX_SERIES];
    long ns[PLOT_MAX_SERIES];
    double tmin = 1e300, tmax = -1e300, ymin = 0.0, ymax = 0.0;
    int comp = -1, i, rc = 1;
    char err[256], buf[256], title[256];
    chart_t c;
    if (!o->joint || o->n_in < 1) {
        cli_error("plot velocity: --joint and --in are required (try --help)");
        return 2;
    }
    if (o->component == NULL || strcmp(o->component, "speed") == 0) comp = -1;
    else if (!strcmp(o->component, "x")) comp = 0;
    else if (!strcmp(o->component, "y")) comp = 1;
    else if (!strcmp(o->component, "z")) comp = 2;
    else {
        cli_error("plot velocity: bad --component '%s' (speed, x, y or z)", o->component);
        return 2;
    }
    memset(jc, 0, sizeof jc);
    memset(xs, 0, sizeof xs);
    memset(ys, 0, sizeof ys);
    for (i = 0; i < o->n_in; i++) {
        int col;
        long f, k = 0, na = 0;
        double asum = 0.0, pv[3] = {NAN, NAN, NAN}, pt = NAN;
        if (jcsv_read(o->in[i], &jc[i], err, sizeof err) != 0) {
            cli_error("%s: %s", o->in[i], sim_reason(o->in[i], err, "cannot read"));
            goto done;
        }
        col = jcsv_find(&jc[i], o->joint);
        if (col < 0) {
            cli_error("%s: no joint '%s' in the joint CSV", o->in[i], o->joint);
            goto done;
        }
        xs[i] = malloc(sizeof(double) * (size_t)(jc[i].n_frames + 1));
        ys[i] = malloc(sizeof(double) * (size_t)(jc[i].n_frames + 1));
        if (!xs[i] || !ys[i]) {
            cli_error("%s: out of memory", o->in[i]);
            goto done;
        }
        for (f = 1; f < jc[i].n_frames; f++) {
            const float *a = &jc[i].xyz[((size_t)(f - 1) * (size_t)jc[i].n_joints + (size_t)col) * 3];
            const float *b = &jc[i].xyz[((size_t)f * (size_t)jc[i].n_joints + (size_t)col) * 3];
            double dt = jc[i].time_s[f] - jc[i].time_s[f - 1], t = jc[i].time_s[f], v[3], y;
            int d;
            if (o->from_s >= 0.0 && t < o->from_s) continue;
            if (o->to_s >= 0.0 && t > o->to_s) break;
            xs[i][k] = t;
            if (!(dt > 0.0) || !isfinite(a[0]) || !isfinite(b[0])) {
                ys[i][k++] = NAN;
                pv[0] = NAN;
                continue;
            }
            for (d = 0; d < 3; d++) v[d] = ((double)b[d] - (double)a[d]) / dt;
            y = comp < 0 ? sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) : v[comp];
            ys[i][k++] = y;
            if (isfinite(pv[0]) && t > pt) {
                double dv = sqrt((v[0] - pv[0]) * (v[0] - pv[0]) + (v[1] - pv[1]) * (v[1] - pv[1]) +
                                 (v[2] - pv[2]) * (v[2] - pv[2]));
                asum += dv / (t - pt);
                na++;
            }
            memcpy(pv, v, sizeof pv);
            pt = t;
            if (t < tmin) tmin = t;
            if (t > tmax) tmax = t;
            if (y > ymax) ymax = y;
            if (y < ymin) ymin = y;
        }
        ns[i] = k;
        acc[i] = na ? asum / (double)na : NAN;
        if (k < 2) {
            cli_error("%s: fewer than 2 frames with joint '%s' in the time window", o->in[i], o->joint);
            goto done;
        }
    }
    if (!(tmax > tmin)) {
        cli_error("%s: no time span to plot", o->in[0]);
        goto done;
    }
    snprintf(title, sizeof title, "%s", o->title ? o->title : "");
    if (!o->title) snprintf(title, sizeof title, "Velocity of joint %s", o->joint);
    snprintf(buf, sizeof buf, "%s from %s, backward differences of the joint CSV%s", comp < 0 ? "speed |v|" : "velocity component",
             o->n_in > 1 ? "each run" : "the run", o->n_in > 1 ? " (paper Fig. 4: update step against Meyer et al.)" : "");
    if (chart_open(&c, o->out, 900.0, 420.0, title, buf) != 0) {
        cli_error("%s: cannot open for writing", o->out);
        goto done;
    }
    {
        double pad = 0.05 * (ymax - ymin > 0 ? ymax - ymin : 1.0);
        char ylab[64];
        if (comp < 0) snprintf(ylab, sizeof ylab, "speed of %s (m/s)", o->joint);
        else snprintf(ylab, sizeof ylab, "%s velocity %c (m/s)", o->joint, "xyz"[comp]);
        chart_axes(&c, tmin, tmax, comp < 0 ? 0.0 : ymin - pad, ymax + pad, 0, "time (s)", ylab);
    }
    for (i = 0; i < o->n_in; i++) {
        char lab[200];
        const char *name = o->label[i] ? o->label[i] : o->in[i];
        chart_series(&c, xs[i], ys[i], ns[i], plot_color(i), i == 0 ? 1.6 : 1.2, i == 0 ? NULL : "5 2");
        if (isfinite(acc[i])) snprintf(lab, sizeof lab, "%s (mean |dv/dt| %.3g m/s^2)", name, acc[i]);
        else snprintf(lab, sizeof lab, "%s", name);
        chart_legend(&c, lab, plot_color(i), i == 0 ? NULL : "5 2", 0);
    }
    rc = write_fail(&c, o->out);
done:
    for (i = 0; i < PLOT_MAX_SERIES; i++) {
        jcsv_free(&jc[i]);
        free(xs[i]);
        free(ys[i]);
    }
    return rc;
}

/* ---- lambda ------------------------------------------------------------ */

static int plot_lambda(const plot_opts_t *o)
{
    pcsv_t t[PLOT_MAX_SERIES];
    double *xs[PLOT_MAX_SERIES], *ys[PLOT_MAX_SERIES], mean[PLOT_MAX_SERIES];
    long ns[PLOT_MAX_SERIES];
    double tmin = 1e300, tmax = -1e300, ymin = 1e300, ymax = 0.0;
    int i, rc = 1;
    char err[256];
    chart_t c;
    if (o->n_in < 1) {
        cli_error("plot lambda: --in is required (try --help)");
        return 2;
    }
    memset(t, 0, sizeof t);
    memset(xs, 0, sizeof xs);
    memset(ys, 0, sizeof ys);
    for (i = 0; i < o->n_in; i++) {
        int ct, cl;
        long r, k = 0, nm = 0;
        double sum = 0.0;
        if (pcsv_read(o->in[i], &t[i], err, sizeof err) != 0) {
            cli_error("%s: %s", o->in[i], err);
            goto done;
        }
        ct = pcsv_col(&t[i], "time_s");
        cl = pcsv_col(&t[i], "lambda50_m2");
        if (ct < 0 || cl < 0) {
            cli_error("%s: no time_s and lambda50_m2 columns (write it with skeltrack track --frame-log)", o->in[i]);
            goto done;
        }
        xs[i] = malloc(sizeof(double) * (size_t)t[i].n_rows);
        ys[i] = malloc(sizeof(double) * (size_t)t[i].n_rows);
        if (!xs[i] || !ys[i]) {
            cli_error("%s: out of memory", o->in[i]);
            goto done;
        }
        for (r = 0; r < t[i].n_rows; r++) {
            double x = t[i].v[r * t[i].n_cols + ct], y = t[i].v[r * t[i].n_cols + cl];
            if (o->from_s >= 0.0 && x < o->from_s) continue;
            if (o->to_s >= 0.0 && x > o->to_s) break;
            xs[i][k] = x;
            ys[i][k] = y;
            k++;
            if (!isfinite(x)) continue;
            if (x < tmin) tmin = x;
            if (x > tmax) tmax = x;
            if (isfinite(y) && y > 0.0) {
                if (y < ymin) ymin = y;
                if (y > ymax) ymax = y;
                sum += y;
                nm++;
            }
        }
        ns[i] = k;
        mean[i] = nm ? sum / (double)nm : NAN;
        if (nm == 0) {
            cli_error("%s: no frame with a positive lambda50_m2 in the time window", o->in[i]);
            goto done;
        }
    }
    if (!(tmax > tmin)) {
        cli_error("%s: no time span to plot", o->in[0]);
        goto done;
    }
    if (chart_open(&c, o->out, 900.0, 420.0, o->title ? o->title : "Optimization error \xce\xbb\xe2\x82\x85\xe2\x82\x80 over time",
                   "mean of f(C) over the last 50 frames, from skeltrack track --frame-log (paper Fig. 3)") != 0) {
        cli_error("%s: cannot open for writing", o->out);
        goto done;
    }
    if (o->linear) {
        chart_axes(&c, tmin, tmax, 0.0, ymax * 1.05, 0, "time (s)", "\xce\xbb\xe2\x82\x85\xe2\x82\x80 (m\xc2\xb2)");
    } else {
        double lo = pow(10.0, floor(log10(ymin))), hi = pow(10.0, ceil(log10(ymax)));
        chart_axes(&c, tmin, tmax, lo, hi, 1, "time (s)", "\xce\xbb\xe2\x82\x85\xe2\x82\x80 (m\xc2\xb2, log scale)");
    }
    for (i = 0; i < o->n_in; i++) {
        char lab[200];
        chart_series(&c, xs[i], ys[i], ns[i], plot_color(i), 1.5, i == 0 ? NULL : "5 2");
        snprintf(lab, sizeof lab, "%s (mean %.3g m^2)", o->label[i] ? o->label[i] : o->in[i], mean[i]);
        chart_legend(&c, lab, plot_color(i), i == 0 ? NULL : "5 2", 0);
    }
    rc = write_fail(&c, o->out);
done:
    for (i = 0; i < PLOT_MAX_SERIES; i++) {
        pcsv_free(&t[i]);
        free(xs[i]);
        free(ys[i]);
    }
    return rc;
}

/* ---- init (Table I / II bars) -------------------------------------------- */

typedef struct {
    double thr_cm[4];
    double pct[4];
    const char *what;
} paper_table_t;

/* Schubert et al., Table I (pose database, humans, mean joint distance) and
 * Table II (k-means, sheep, mean feet-joint distance), the "%" rows. */
static const paper_table_t paper_t1 = {{5, 7, 10, 15}, {22.33, 54.37, 81.55, 89.32}, "paper Table I (pose database, humans)"};
static const paper_table_t paper_t2 = {{3, 5, 7, 10}, {13.87, 48.27, 60.95, 80.67}, "paper Table II (k-means, sheep)"};

static int plot_init(const plot_opts_t *o)
{
    pj_doc_t d;
    char err[256], sub[320], buf[64];
    int jt, jw, n, i, k, nc = 0, rc = 1;
    double thr[12], ours[12], paper[12];
    const paper_table_t *pt = NULL;
    const char *method, *measure;
    double frames, failed;
    chart_t c;
    if (!o->report) {
        cli_error("plot init: --report is required (try --help)");
        return 2;
    }
    if (pj_load(&d, o->report, err, sizeof err) != 0) {
        cli_error("%s: %s", o->report, err);
        return 1;
    }
    jt = pj_get(&d, 0, "thresholds_m");
    jw = pj_get(&d, 0, "within");
    n = jt >= 0 ? d.n[jt].n_children : 0;
    if (jt < 0 || jw < 0 || n < 1 || n > 8 || d.n[jw].n_children != n) {
        cli_error("%s: no 'thresholds_m' and 'within' arrays of the same length (an eval-init REPORT.json?)", o->report);
        goto done;
    }
    method = pj_str(&d, pj_get(&d, 0, "method"));
    measure = pj_str(&d, pj_get(&d, 0, "measure"));
    frames = pj_num(&d, pj_get(&d, 0, "frames_evaluated"));
    failed = pj_num(&d, pj_get(&d, 0, "failed"));
    if (o->paper == NULL) pt = (measure && strcmp(measure, "feet") == 0) ? &paper_t2 : &paper_t1;
    else if (!strcmp(o->paper, "table1")) pt = &paper_t1;
    else if (!strcmp(o->paper, "table2")) pt = &paper_t2;
    else if (strcmp(o->paper, "none") != 0) {
        cli_error("plot init: bad --paper '%s' (table1, table2 or none)", o->paper);
        rc = 2;
        goto done;
    }
    /* categories: the union of our thresholds and the paper's, in cm */
    for (k = 0; k < 12; k++) ours[k] = paper[k] = NAN;
    for (i = 0; i < n; i++) {
        double tcm = 100.0 * pj_num(&d, pj_at(&d, jt, i)), w = pj_num(&d, pj_at(&d, jw, i));
        if (!isfinite(tcm) || !(tcm > 0.0) || !isfinite(w) || w < 0.0 || w > 1.0) {
            cli_error("%s: 'thresholds_m' / 'within' entry %d is not a positive threshold and a fraction in [0, 1]", o->report, i);
            goto done;
        }
        tcm = floor(tcm * 10.0 + 0.5) / 10.0;
        for (k = 0; k < nc && fabs(thr[k] - tcm) > 1e-6; k++) {}
        if (k == nc) thr[nc++] = tcm;
        ours[k] = 100.0 * w;
    }
    if (pt) {
        for (i = 0; i < 4; i++) {
            for (k = 0; k < nc && fabs(thr[k] - pt->thr_cm[i]) > 1e-6; k++) {}
            if (k == nc) thr[nc++] = pt->thr_cm[i];
            paper[k] = pt->pct[i];
        }
    }
    /* sort the categories by threshold */
    for (i = 1; i < nc; i++) {
        for (k = i; k > 0 && thr[k - 1] > thr[k]; k--) {
            double a = thr[k], b = ours[k], p = paper[k];
            thr[k] = thr[k - 1]; ours[k] = ours[k - 1]; paper[k] = paper[k - 1];
            thr[k - 1] = a; ours[k - 1] = b; paper[k - 1] = p;
        }
    }
    snprintf(sub, sizeof sub, "skeltrack eval-init --method %s: %.0f start frames, %.0f declined (counted under no threshold); measure: %s",
             method ? method : "?", frames, failed, measure && !strcmp(measure, "feet") ? "mean distance of the four hoof joints" : "mean distance of all joints");
    if (chart_open(&c, o->out, 820.0, 440.0,
                   o->title ? o->title : (measure && !strcmp(measure, "feet") ? "Initialization success (Table II measure)" : "Initialization success (Table I measure)"),
                   sub) != 0) {
        cli_error("%s: cannot open for writing", o->out);
        goto done;
    }
    chart_axes(&c, 0.0, (double)nc, 0.0, 100.0, 0, NULL, "start frames within the threshold (%)");
    /* the x axis is categorical: hide the numeric tick labels under a white band */
    svg_rect_px(&c.s, c.l - 20.0, c.b + 6.0, c.r - c.l + 40.0, 16.0, "white", "none");
    for (k = 0; k < nc; k++) {
        double xc = chart_px(&c, (double)k + 0.5), bw = 0.32 * (chart_px(&c, 1.0) - chart_px(&c, 0.0));
        int s;
        snprintf(buf, sizeof buf, "< %g cm", thr[k]);
        svg_text_px_ex(&c.s, xc, c.b + 18.0, 12.0, "middle", "bold", 0.0, buf);
        for (s = 0; s < 2; s++) {
            double v = s == 0 ? ours[k] : paper[k];
            double x = s == 0 ? xc - bw - 2.0 : xc + 2.0;
            if (s == 1 && !pt) continue;
            if (isfinite(v)) {
                double y = chart_py(&c, v);
                svg_rect_px(&c.s, x, y, bw, c.b - y, s == 0 ? "#1f77b4" : "#9a9a9a", "none");
                snprintf(buf, sizeof buf, "%.1f%%", v);
                svg_text_px_ex(&c.s, x + 0.5 * bw, y - 4.0, 11.0, "middle", "normal", 0.0, buf);
            } else {
                svg_text_px_ex(&c.s, x + 0.5 * bw, c.b - 6.0, 10.0, "middle", "normal", 0.0, "n/a");
            }
        }
    }
    {
        char lab[160];
        snprintf(lab, sizeof lab, "skeltrack (%s start)", method ? method : "?");
        chart_legend(&c, o->label[0] ? o->label[0] : lab, "#1f77b4", NULL, 1);
        if (pt) chart_legend(&c, pt->what, "#9a9a9a", NULL, 1);
    }
    svg_text_px_ex(&c.s, 0.5 * (c.l + c.r), c.b + 38.0, 12.0, "middle", "normal", 0.0,
                   "threshold on the mean distance to the truth (n/a: not measured at that threshold)");
    rc = write_fail(&c, o->out);
done:
    pj_free(&d);
    return rc;
}

/* ---- frame (Fig. 1) ------------------------------------------------------ */

#define FRAME_PANEL_W 440.0
#define FRAME_PANEL_H 380.0

static double nice_metres(double span)
{
    double s = plot_nice_step(span, 5);
    return s < 0.01 ? 0.01 : s;
}

static int plot_frame(const plot_opts_t *o)
{
    static sk_model_t m;
    jcsv_t jc;
    rec_t lab;
    int col[SK_MAX_JOINTS], parent[SK_MAX_JOINTS];
    float xyz[3 * SK_MAX_JOINTS];
    char err[256], buf[320];
    long f, nf;
    int rc = 1, j, p, view, n_marker = 0, n_ghost = 0, n_out = 0, n_joint = 0;
    double yaw, cx, cy, ca, sa;
    double umin = 1e300, umax = -1e300, zmin = 1e300, zmax = -1e300, wmin = 1e300, wmax = -1e300;
    svg_t *s;
    chart_t c;
    memset(&jc, 0, sizeof jc);
    memset(&lab, 0, sizeof lab);
    if (!o->labeled || !o->joints) {
        cli_error("plot frame: --labeled and --joints are required (try --help)");
        return 2;
    }
    if (rec_read_any(o->labeled, &lab, err, sizeof err) != 0) {
        cli_error("%s: %s", o->labeled, sim_reason(o->labeled, err, "cannot read"));
        return 1;
    }
    if (jcsv_read(o->joints, &jc, err, sizeof err) != 0) {
        cli_error("%s: %s", o->joints, sim_reason(o->joints, err, "cannot read"));
        goto done;
    }
    if (plot_model_for(o->model, &jc, &m, col, err, sizeof err) != 0) {
        cli_error("%s: %s", o->model ? o->model : o->joints, o->model ? sim_reason(o->model, err, err) : err);
        goto done;
    }
    nf = lab.n_frames < jc.n_frames ? lab.n_frames : jc.n_frames;
    if (nf < 1) {
        cli_error("%s: no frame", o->joints);
        goto done;
    }
    /* the frame: as asked, else the first from the middle on with joints */
    f = o->frame;
    if (f >= nf) {
        cli_error("%s: --frame %ld out of range (0..%ld)", o->joints, f, nf - 1);
        goto done;
    }
    if (f < 0) {
        long k;
        f = -1;
        for (k = nf / 2; k < nf + nf / 2 && f < 0; k++) {
            long q = k % nf;
            if (col[0] >= 0 && isfinite(jc.xyz[((size_t)q * (size_t)jc.n_joints + (size_t)col[0]) * 3])) f = q;
        }
        if (f < 0) {
            cli_error("%s: no frame with a solved skeleton", o->joints);
            goto done;
        }
    }
    for (j = 0; j < (int)m.n_joints; j++) {
        const float *a = col[j] >= 0 ? &jc.xyz[((size_t)f * (size_t)jc.n_joints + (size_t)col[j]) * 3] : NULL;
        xyz[3 * j] = a ? a[0] : NAN;
        xyz[3 * j + 1] = a ? a[1] : NAN;
        xyz[3 * j + 2] = a ? a[2] : NAN;
        n_joint += a && isfinite(a[0]);
    }
    if (n_joint < 3 || plot_heading(&m, xyz, &yaw) != 0) {
        cli_error("%s: frame %ld has no solved skeleton", o->joints, f);
        goto done;
    }
    plot_joint_parents(&m, parent);
    cx = xyz[0];
    cy = xyz[1];
    ca = cos(yaw);
    sa = sin(yaw);
#define FU(px_, py_) (((px_) - cx) * ca + ((py_) - cy) * sa)  /* along the heading */
#define FW(px_, py_) (-((px_) - cx) * sa + ((py_) - cy) * ca) /* to the subject's left */
    for (j = 0; j < (int)m.n_joints; j++) {
        if (!isfinite(xyz[3 * j])) continue;
        umin = fmin(umin, FU(xyz[3 * j], xyz[3 * j + 1]));
        umax = fmax(umax, FU(xyz[3 * j], xyz[3 * j + 1]));
        wmin = fmin(wmin, FW(xyz[3 * j], xyz[3 * j + 1]));
        wmax = fmax(wmax, FW(xyz[3 * j], xyz[3 * j + 1]));
        zmin = fmin(zmin, xyz[3 * j + 2]);
        zmax = fmax(zmax, xyz[3 * j + 2]);
    }
    for (p = 0; p < lab.n_points; p++) {
        const float *q = rec_at_c(&lab, f, p);
        if (!rec_present(&lab, f, p) || lab.points[p].kind != REC_MARKER) continue;
        umin = fmin(umin, FU(q[0], q[1]));
        umax = fmax(umax, FU(q[0], q[1]));
        wmin = fmin(wmin, FW(q[0], q[1]));
        wmax = fmax(wmax, FW(q[0], q[1]));
        zmin = fmin(zmin, q[2]);
        zmax = fmax(zmax, q[2]);
    }
    {
        /* one scale for both panels (the heading axis is shared), each
         * window centred on what it shows */
        double span = fmax(umax - umin, fmax(zmax - zmin, wmax - wmin)), pad = 0.12 * span, k, h;
        umin -= pad;
        umax += pad;
        wmin -= pad;
        wmax += pad;
        zmin = fmin(zmin, 0.0) - 0.3 * pad;
        zmax += pad;
        k = fmin(FRAME_PANEL_W / (umax - umin), fmin(FRAME_PANEL_H / (zmax - zmin), FRAME_PANEL_H / (wmax - wmin)));
        h = 0.5 * FRAME_PANEL_W / k;
        umin = 0.5 * (umin + umax) - h;
        umax = umin + 2.0 * h;
        h = 0.5 * FRAME_PANEL_H / k;
        zmin = 0.5 * (zmin + zmax) - h;
        zmax = zmin + 2.0 * h;
        wmin = 0.5 * (wmin + wmax) - h;
        wmax = wmin + 2.0 * h;
    }
    snprintf(buf, sizeof buf, "%s: frame %ld (t = %.3f s) of %s, model %s", o->labeled, f, jc.time_s[f], o->joints, m.name);
    if (chart_open(&c, o->out, 1100.0, 560.0, o->title ? o->title : "Markers and the solved skeleton (paper Fig. 1)", buf) != 0) {
        cli_error("%s: cannot open for writing", o->out);
        goto done;
    }
    s = &c.s;
    for (view = 0; view < 2; view++) {
        double x0 = view == 0 ? 80.0 : 620.0, w = FRAME_PANEL_W, y0 = 90.0, h = FRAME_PANEL_H;
        double v0 = view == 0 ? zmin : wmin, v1 = view == 0 ? zmax : wmax;
        int k;
        if (svg_view(s, x0, y0, w, h, umin, umax, v0, v1) != 0) {
            cli_error("%s: frame %ld: degenerate extent", o->joints, f);
            chart_close(&c);
            goto done;
        }
        svg_text_px_ex(s, x0 + 0.5 * w, y0 - 12.0, 13.0, "middle", "bold", 0.0,
                       view == 0 ? "side view (along the heading, height)" : "top view (along the heading, to the left)");
        if (view == 0) svg_line(s, s->u0, 0.0, s->u1, 0.0, "#8a6d3b", 2.0); /* floor */
#define VV(px_, py_, pz_) (view == 0 ? (double)(pz_) : FW(px_, py_))
        /* bones */
        for (j = 0; j < (int)m.n_joints; j++) {
            int q = parent[j];
            if (q < 0 || !isfinite(xyz[3 * j]) || !isfinite(xyz[3 * q])) continue;
            svg_line(s, FU(xyz[3 * q], xyz[3 * q + 1]), VV(xyz[3 * q], xyz[3 * q + 1], xyz[3 * q + 2]),
                     FU(xyz[3 * j], xyz[3 * j + 1]), VV(xyz[3 * j], xyz[3 * j + 1], xyz[3 * j + 2]),
                     m.seg[m.joint[j].segment].side < 0 ? "#777777" : "#222222", 3.5);
        }
        for (j = 0; j < (int)m.n_joints; j++) {
            if (!isfinite(xyz[3 * j])) continue;
            svg_circle(s, FU(xyz[3 * j], xyz[3 * j + 1]), VV(xyz[3 * j], xyz[3 * j + 1], xyz[3 * j + 2]), 3.0, "#222222", "none");
        }
        /* markers coloured by tracker label, ghosts grey */
        k = 0;
        for (p = 0; p < lab.n_points; p++) {
            const float *q = rec_at_c(&lab, f, p);
            double u, v;
            int mk = lab.points[p].kind == REC_MARKER;
            if (mk) k++;
            if (!rec_present(&lab, f, p)) continue;
            u = FU(q[0], q[1]);
            v = VV(q[0], q[1], q[2]);
            if (u < s->u0 || u > s->u1 || v < s->v0 || v > s->v1) {
                if (view == 0) n_out++;
                continue;
            }
            if (mk) {
                svg_circle(s, u, v, 4.5, plot_color(k - 1), "black");
                if (view == 0) n_marker++;
            } else {
                svg_cross(s, u, v, 4.5, "#9a9a9a");
                if (view == 0) n_ghost++;
            }
        }
#undef VV
        svg_axes(s, nice_metres(fmax(s->u1 - s->u0, s->v1 - s->v0)), "along the heading, from joint 0 (m)",
                 view == 0 ? "height (m)" : "to the left (m)");
    }
#undef FU
#undef FW
    chart_area(&c, 80.0, 90.0, 1070.0, 470.0);
    snprintf(buf, sizeof buf, "%d labeled markers (coloured by tracker label), %d ghosts (grey x)%s; skeleton: the %d joints of the "
             "joint CSV joined along the model's hierarchy (far side lighter)", n_marker, n_ghost,
             n_out ? ", some points outside the window" : "", n_joint);
    svg_text_px_ex(s, 80.0, 540.0, 11.0, "start", "normal", 0.0, buf);
    rc = write_fail(&c, o->out);
done:
    jcsv_free(&jc);
    rec_free(&lab);
    return rc;
}

/* ---- bench (cost against markers / segments) ----------------------------- */

static int plot_bench(const plot_opts_t *o)
{
    pj_doc_t d;
    char err[256], sub[256];
    const char *xk = o->xaxis ? o->xaxis : "markers";
    double x[32], p50[32], p90[32], ipf[32], ymax = 0.0, imax = 0.0;
    int cases, i, n = 0, n_ipf = 0, rc = 1;
    chart_t c;
    if (!o->n_in) {
        cli_error("plot bench: --in results.json is required (try --help)");
        return 2;
    }
    if (strcmp(xk, "markers") != 0 && strcmp(xk, "segments") != 0) {
        cli_error("plot bench: bad --x '%s' (markers or segments)", xk);
        return 2;
    }
    if (pj_load(&d, o->in[0], err, sizeof err) != 0) {
        cli_error("%s: %s", o->in[0], err);
        return 1;
    }
    cases = pj_get(&d, 0, "cases");
    for (i = 0; cases >= 0 && i < d.n[cases].n_children && n < 32; i++) {
        int cs = pj_at(&d, cases, i);
        const char *sweep = pj_str(&d, pj_get(&d, cs, "sweep"));
        if (!sweep || strcmp(sweep, xk) != 0) continue;
        x[n] = pj_num(&d, pj_get(&d, cs, xk));
        p50[n] = pj_num(&d, pj_get(&d, cs, "p50_us"));
        p90[n] = pj_num(&d, pj_get(&d, cs, "p90_us"));
        ipf[n] = pj_num(&d, pj_get(&d, cs, "instructions_per_frame")) * 1e-6;
        if (!isfinite(x[n]) || !isfinite(p50[n])) continue;
        if (isfinite(p90[n]) && p90[n] > ymax) ymax = p90[n];
        if (p50[n] > ymax) ymax = p50[n];
        if (isfinite(ipf[n])) {
            n_ipf++;
            if (ipf[n] > imax) imax = ipf[n];
        }
        n++;
    }
    if (n < 2) {
        cli_error("%s: fewer than 2 cases of the '%s' sweep (a skeltrack bench --json file?)", o->in[0], xk);
        goto done;
    }
    /* sort by x */
    for (i = 1; i < n; i++) {
        int k;
        for (k = i; k > 0 && x[k - 1] > x[k]; k--) {
            double t;
            t = x[k]; x[k] = x[k - 1]; x[k - 1] = t;
            t = p50[k]; p50[k] = p50[k - 1]; p50[k - 1] = t;
            t = p90[k]; p90[k] = p90[k - 1]; p90[k - 1] = t;
            t = ipf[k]; ipf[k] = ipf[k - 1]; ipf[k - 1] = t;
        }
    }
    snprintf(sub, sizeof sub, "skeltrack bench on this machine: sheep walk, %s", !strcmp(xk, "markers")
             ? "17 segments, 12 to 64 markers" : "36 markers, the sheep with 0, 3 and 7 tail segments added");
    if (chart_open(&c, o->out, 820.0, n_ipf >= 2 ? 680.0 : 420.0,
                   o->title ? o->title : (!strcmp(xk, "markers") ? "Cost of sk_tracker_step against markers" : "Cost of sk_tracker_step against segments"),
                   sub) != 0) {
        cli_error("%s: cannot open for writing", o->out);
        goto done;
    }
    {
        double span = x[n - 1] - x[0], xa = x[0] - 0.05 * span, xb = x[n - 1] + 0.05 * span;
        const char *xl = !strcmp(xk, "markers") ? "markers on the subject" : "segments in the model (DOF = 3 + 3 x segments)";
        if (n_ipf >= 2) {
            /* top: the stable measure */
            chart_area(&c, 90.0, 84.0, 790.0, 310.0);
            chart_axes(&c, xa, xb, 0.0, imax * 1.15, 0, xl, "instructions per frame (millions)");
            chart_series(&c, x, ipf, n, "#9467bd", 2.0, NULL);
            chart_points(&c, x, ipf, n, "#9467bd", 3.5);
            chart_legend(&c, "callgrind: instructions per sk_tracker_step", "#9467bd", NULL, 0);
            chart_area(&c, 90.0, 384.0, 790.0, 610.0);
        }
        chart_axes(&c, xa, xb, 0.0, ymax * 1.15, 0, xl, "wall-clock time per frame (\xc2\xb5s)");
    }
    chart_series(&c, x, p90, n, "#d62728", 1.5, "5 2");
    chart_points(&c, x, p90, n, "#d62728", 3.5);
    chart_series(&c, x, p50, n, "#1f77b4", 2.0, NULL);
    chart_points(&c, x, p50, n, "#1f77b4", 3.5);
    chart_legend(&c, "p90 latency", "#d62728", "5 2", 0);
    chart_legend(&c, "p50 latency (median)", "#1f77b4", NULL, 0);
    chart_note(&c, 0, "wall-clock times on a shared 2-core machine are noisy; instruction counts are stable. "
                      "make bench reports them and never fails on them");
    rc = write_fail(&c, o->out);
done:
    pj_free(&d);
    return rc;
}

/* ---- the command ---------------------------------------------------------- */

int cmd_plot(int argc, char **argv)
{
    plot_opts_t o;
    int i;
    memset(&o, 0, sizeof o);
    o.from_s = o.to_s = -1.0;
    o.frame = -1;
    if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    o.kind = argv[1];
    for (i = 2; i < argc; i++) {
        const char *a = argv[i];
        const char *v = (i + 1 < argc) ? argv[i + 1] : NULL;
#define NEEDV CLI_NEEDV("plot")
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return 0; }
        else if (!strcmp(a, "-o") || !strcmp(a, "--out")) { NEEDV; o.out = v; }
        else if (!strcmp(a, "--title")) { NEEDV; o.title = v; }
        else if (!strcmp(a, "--in")) {
            NEEDV;
            if (o.n_in >= PLOT_MAX_SERIES) { cli_error("plot: at most %d --in files", PLOT_MAX_SERIES); return 2; }
            o.in[o.n_in++] = v;
        }
        else if (!strcmp(a, "--label")) {
            NEEDV;
            /* a label names the last --in (or, before any, the report's bars) */
            o.label[o.n_in > 0 ? o.n_in - 1 : 0] = v;
        }
        else if (!strcmp(a, "--joint")) { NEEDV; o.joint = v; }
        else if (!strcmp(a, "--component")) { NEEDV; o.component = v; }
        else if (!strcmp(a, "--report")) { NEEDV; o.report = v; }
        else if (!strcmp(a, "--paper")) { NEEDV; o.paper = v; }
        else if (!strcmp(a, "--labeled")) { NEEDV; o.labeled = v; }
        else if (!strcmp(a, "--joints")) { NEEDV; o.joints = v; }
        else if (!strcmp(a, "--model")) { NEEDV; o.model = v; }
        else if (!strcmp(a, "--x")) { NEEDV; o.xaxis = v; }
        else if (!strcmp(a, "--linear")) { o.linear = 1; }
        else if (!strcmp(a, "--frame")) {
            NEEDV;
            if (sim_parse_long(v, 0, 1000000000L, &o.frame) != 0) { cli_error("plot: bad --frame '%s' (a whole number >= 0)", v); return 2; }
        }
        else if (!strcmp(a, "--from") || !strcmp(a, "--to")) {
            char *end;
            double t;
            NEEDV;
            t = strtod(v, &end);
            if (*end || !(t >= 0.0) || !isfinite(t)) { cli_error("plot: bad %s '%s' (seconds >= 0)", a, v); return 2; }
            if (a[2] == 'f') o.from_s = t; else o.to_s = t;
        }
        else { cli_error("plot: unknown option '%s' (try --help)", a); return 2; }
#undef NEEDV
    }
    if (!o.out) {
        cli_error("plot %s: -o OUT.svg is required (try --help)", o.kind);
        return 2;
    }
    if (!strcmp(o.kind, "velocity")) return plot_velocity(&o);
    if (!strcmp(o.kind, "lambda")) return plot_lambda(&o);
    if (!strcmp(o.kind, "init")) return plot_init(&o);
    if (!strcmp(o.kind, "frame")) return plot_frame(&o);
    if (!strcmp(o.kind, "bench")) return plot_bench(&o);
    cli_error("plot: unknown kind '%s' (velocity, lambda, init, frame or bench)", o.kind);
    return 2;
}
