/*
 * svg.h - a small SVG writer for figures: a view maps world coordinates
 * (metres, horizontal u, vertical v up) onto the page; lines, circles,
 * crosses and text are given in world coordinates, axes are labelled in
 * metres. svg_view places further equal-aspect views (panels) on one page;
 * the *_px functions draw in page pixels (x right, y down) for charts whose
 * axes are not metres (sim/plot.h builds those on top).
 */
#ifndef SKELTRACK_SIM_SVG_H
#define SKELTRACK_SIM_SVG_H

#include <stdio.h>

typedef struct {
    FILE *f;
    double w_px, h_px;           /* page size */
    double margin_px;            /* room for the axes */
    double u0, u1, v0, v1;       /* world window */
    double scale;                /* px per metre (same on both axes) */
    double ox_px, oy_px;         /* page position of world (u0, v0) */
} svg_t;

/* Opens path and writes the header; the window [u0,u1] x [v0,v1] is fitted
 * into the page keeping the aspect ratio. 0 / -1. */
int svg_open(svg_t *s, const char *path, double w_px, double h_px, double u0, double u1, double v0,
             double v1);
/* Opens path with a page only: until svg_view, world = page pixels with v up
 * from the bottom edge. 0 / -1. */
int svg_open_page(svg_t *s, const char *path, double w_px, double h_px);
/* Fit the window [u0,u1] x [v0,v1] (aspect kept, u1/v1 widened to fill) into
 * the page rectangle with top-left (x_px, y_px) and size w_px x h_px; later
 * world-coordinate calls and svg_axes use it. 0 / -1 (bad window). */
int svg_view(svg_t *s, double x_px, double y_px, double w_px, double h_px, double u0, double u1, double v0,
             double v1);
void svg_line(svg_t *s, double u0, double v0, double u1, double v1, const char *color, double width_px);
void svg_circle(svg_t *s, double u, double v, double r_px, const char *fill, const char *stroke);
void svg_cross(svg_t *s, double u, double v, double r_px, const char *color);
/* Text at a world position (anchor "start", "middle" or "end"). */
void svg_text(svg_t *s, double u, double v, double size_px, const char *anchor, const char *text);
/* Text at page coordinates. */
void svg_text_px(svg_t *s, double x, double y, double size_px, const char *text);
/* Page-pixel primitives. dash: NULL for solid, else an SVG dash array
 * ("6 3"). */
void svg_line_px(svg_t *s, double x0, double y0, double x1, double y1, const char *color, double width_px,
                 const char *dash);
void svg_rect_px(svg_t *s, double x, double y, double w, double h, const char *fill, const char *stroke);
/* A polyline of n points xy[2*i], xy[2*i+1]; nothing for n < 2. */
void svg_polyline_px(svg_t *s, const double *xy, long n, const char *color, double width_px, const char *dash);
void svg_circle_px(svg_t *s, double x, double y, double r_px, const char *fill, const char *stroke);
/* Text with anchor ("start", "middle", "end"), weight ("normal", "bold") and
 * rotation in degrees about (x, y) (0: none). */
void svg_text_px_ex(svg_t *s, double x, double y, double size_px, const char *anchor, const char *weight,
                    double rot_deg, const char *text);
/* World to page pixels in the current view. */
double svg_x(const svg_t *s, double u);
double svg_y(const svg_t *s, double v);
/* Axes along the bottom and left edges with ticks every tick_m metres. */
void svg_axes(svg_t *s, double tick_m, const char *u_label, const char *v_label);
/* Closes; -1 when any write failed. */
int svg_close(svg_t *s);

#endif
