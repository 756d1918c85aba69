/*
 * svg.h - a small SVG writer for figures: a view maps world coordinates
 * (metres, horizontal u, vertical v up) onto the page; lines, circles,
 * crosses and text are given in world coordinates, axes are labelled in
 * metres.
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
} svg_t;

/* Opens path and writes the header; the window [u0,u1] x [v0,v1] is fitted
 * into the page keeping the aspect ratio. 0 / -1. */
int svg_open(svg_t *s, const char *path, double w_px, double h_px, double u0, double u1, double v0,
             double v1);
void svg_line(svg_t *s, double u0, double v0, double u1, double v1, const char *color, double width_px);
void svg_circle(svg_t *s, double u, double v, double r_px, const char *fill, const char *stroke);
void svg_cross(svg_t *s, double u, double v, double r_px, const char *color);
/* Text at a world position (anchor "start", "middle" or "end"). */
void svg_text(svg_t *s, double u, double v, double size_px, const char *anchor, const char *text);
/* Text at page coordinates. */
void svg_text_px(svg_t *s, double x, double y, double size_px, const char *text);
/* Axes along the bottom and left edges with ticks every tick_m metres. */
void svg_axes(svg_t *s, double tick_m, const char *u_label, const char *v_label);
/* Closes; -1 when any write failed. */
int svg_close(svg_t *s);

#endif
