/*
 * plot.h - what `skeltrack plot` and `skeltrack view` share: x/y charts with
 * real axes (ticks, units, a log scale, legends, titles) drawn on the small
 * SVG writer of svg.h; a tiny JSON reader for REPORT.json and the bench
 * results; a numeric CSV reader for `track --frame-log` files; and the
 * drawing aids for a skeleton given only its joint positions (which joint a
 * bone line joins to which, the subject's heading).
 *
 * Host tooling: heap allocation and stdio are fine here. Every reader
 * returns 0, or -1 with a one-line reason (no path, no newline) in err.
 */
#ifndef SKELTRACK_SIM_PLOT_H
#define SKELTRACK_SIM_PLOT_H

#include <stddef.h>

#include "jointcsv.h"
#include "svg.h"
#include "skeltrack/sk_skeleton.h"

/* ---- charts ------------------------------------------------------------ */

typedef struct {
    svg_t s;
    double l, t, r, b;     /* plot area in page pixels (left, top, right, bottom) */
    double x0, x1, y0, y1; /* data window */
    int log_y;             /* 1: y axis log10 (y0, y1 > 0) */
    int clip_id;           /* id of the plot area's clip path */
    int n_legend;
    int legend_above;      /* 1 (default): legend entries in a row above the plot area;
                              0: stacked inside its top right corner */
    double legend_x;       /* (internal) left end of the next entry in that row */
} chart_t;

/* Opens an SVG page of w x h pixels with a title (bold) and a subtitle line
 * (may be NULL); the plot area defaults to the page less the room for axes,
 * ticks and the titles. 0 / -1 (cannot open). */
int chart_open(chart_t *c, const char *path, double w, double h, const char *title, const char *subtitle);
/* Moves the plot area (page pixels), for several panels on one page. */
void chart_area(chart_t *c, double l, double t, double r, double b);
/* Sets the data window and draws the frame, grid, ticks with labels and the
 * axis labels (units belong in the label: "time (s)"). For log_y the window
 * must be positive; ticks then fall on decades. */
void chart_axes(chart_t *c, double x0, double x1, double y0, double y1, int log_y, const char *x_label,
                const char *y_label);
/* Data to page pixels. */
double chart_px(const chart_t *c, double x);
double chart_py(const chart_t *c, double y);
/* A line series, clipped to the plot area; a non-finite y (or, for log_y, a
 * y <= 0) breaks the line. Returns the number of points drawn. */
long chart_series(chart_t *c, const double *x, const double *y, long n, const char *color, double width,
                  const char *dash);
/* Markers (circles) at the points of a series. */
void chart_points(chart_t *c, const double *x, const double *y, long n, const char *color, double r_px);
/* One more legend entry: with legend_above (the default) in a row above the
 * plot area, left to right; else stacked inside its top right corner.
 * kind 0 a line (dash may be NULL), 1 a filled box. */
void chart_legend(chart_t *c, const char *label, const char *color, const char *dash, int kind);
/* A note in small grey type under the plot area (line k = 0, 1, ...). */
void chart_note(chart_t *c, int k, const char *text);
/* Closes; -1 when any write failed. */
int chart_close(chart_t *c);

/* A 1-2-5 step for about `target` ticks over range. */
double plot_nice_step(double range, int target);
/* Tick label of v for ticks `step` apart (no "-0", trailing digits cut). */
void plot_fmt_tick(char *buf, size_t len, double v, double step);

/* Colour i of a fixed 12-colour palette (distinct hues, readable on white). */
const char *plot_color(int i);

/* ---- JSON (reader) ---------------------------------------------------- */

typedef enum { PJ_NULL, PJ_BOOL, PJ_NUM, PJ_STR, PJ_ARR, PJ_OBJ } pj_type_t;

typedef struct {
    int type;          /* pj_type_t */
    char *key;         /* member name inside an object (malloc'ed), else NULL */
    char *str;         /* PJ_STR: unescaped value (malloc'ed) */
    double num;        /* PJ_NUM, PJ_BOOL (0/1) */
    int first, next;   /* first child, next sibling (node indices, -1 none) */
    int n_children;
} pj_node_t;

typedef struct {
    pj_node_t *n;
    int count, cap;
} pj_doc_t;

/* Parses a whole JSON text (RFC 8259, depth <= 64). 0 / -1 with
 * "line N: reason" in err. The root is node 0. */
int pj_parse(pj_doc_t *d, const char *text, size_t len, char *err, size_t errlen);
/* Reads and parses a file; err has no path ("cannot open", "line 3: ..."). */
int pj_load(pj_doc_t *d, const char *path, char *err, size_t errlen);
void pj_free(pj_doc_t *d);
/* Member of object node o by name, or -1 (also when o is not an object). */
int pj_get(const pj_doc_t *d, int o, const char *key);
/* Element i of array node a, or -1. */
int pj_at(const pj_doc_t *d, int a, int i);
/* Number of node i (NaN when i < 0 or not a number). */
double pj_num(const pj_doc_t *d, int i);
/* String of node i (NULL when not a string). */
const char *pj_str(const pj_doc_t *d, int i);

/* ---- numeric CSV (reader) --------------------------------------------- */

typedef struct {
    int n_cols;
    long n_rows;
    char (*names)[64]; /* n_cols column names */
    double *v;         /* n_rows * n_cols; NaN for empty or non-numeric cells */
} pcsv_t;

/* A CSV with one header line of names and numeric rows. 0 / -1. */
int pcsv_read(const char *path, pcsv_t *t, char *err, size_t errlen);
void pcsv_free(pcsv_t *t);
/* Column index by name, or -1. */
int pcsv_col(const pcsv_t *t, const char *name);

/* ---- a skeleton from joint positions ---------------------------------- */

/* The joint each joint's bone line starts from (-1 for a root), from the
 * model's hierarchy and rest pose: a joint off its segment's base joins that
 * base; a base joint joins the nearest (rest pose) joint of the first
 * ancestor segment that has joints, or of an earlier sibling limb's base
 * there (a shoulder joins the neck). parent: m->n_joints entries. */
void plot_joint_parents(const sk_model_t *m, int *parent);
/* Rest-pose joint positions of the model (metres). */
void plot_rest_joints(const sk_model_t *m, sk_vec3_t *js);
/* Heading (yaw, radians about +z) of a frame's joints against the rest pose
 * (2-D Procrustes about joint 0); xyz: n_joints*3 in model joint order, NaN
 * for a missing joint. 0, or -1 when fewer than 3 joints are present. */
int plot_heading(const sk_model_t *m, const float *xyz, double *yaw);
/* The model a joint CSV belongs to: name (built-in or model file) when given,
 * else the first built-in whose joints all appear in the CSV. col[i]: CSV
 * column of model joint i (-1 absent). 0 / -1 with a reason in err. */
int plot_model_for(const char *name, const jcsv_t *jc, sk_model_t *m, int *col, char *err, size_t errlen);

#endif
