/*
 * svg.c - small SVG writer (see svg.h).
 */
#include "svg.h"

#include <math.h>
#include <string.h>

static double px(const svg_t *s, double u) { return s->margin_px + (u - s->u0) * s->scale; }
static double py(const svg_t *s, double v) { return s->h_px - s->margin_px - (v - s->v0) * s->scale; }

int svg_open(svg_t *s, const char *path, double w_px, double h_px, double u0, double u1, double v0,
             double v1)
{
    double su, sv;
    memset(s, 0, sizeof *s);
    if (!(u1 > u0) || !(v1 > v0) || !(w_px > 100.0) || !(h_px > 100.0)) {
        return -1;
    }
    s->f = fopen(path, "w");
    if (s->f == NULL) {
        return -1;
    }
    s->w_px = w_px;
    s->h_px = h_px;
    s->margin_px = 50.0;
    su = (w_px - 2.0 * s->margin_px) / (u1 - u0);
    sv = (h_px - 2.0 * s->margin_px) / (v1 - v0);
    s->scale = su < sv ? su : sv;
    s->u0 = u0;
    s->v0 = v0;
    s->u1 = u0 + (w_px - 2.0 * s->margin_px) / s->scale;
    s->v1 = v0 + (h_px - 2.0 * s->margin_px) / s->scale;
    fprintf(s->f,
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\">\n"
            "<rect x=\"0\" y=\"0\" width=\"%.0f\" height=\"%.0f\" fill=\"white\"/>\n",
            w_px, h_px, w_px, h_px, w_px, h_px);
    return 0;
}

void svg_line(svg_t *s, double u0, double v0, double u1, double v1, const char *color, double width_px)
{
    fprintf(s->f,
            "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"%s\" stroke-width=\"%.2f\" "
            "stroke-linecap=\"round\"/>\n",
            px(s, u0), py(s, v0), px(s, u1), py(s, v1), color, width_px);
}

void svg_circle(svg_t *s, double u, double v, double r_px, const char *fill, const char *stroke)
{
    fprintf(s->f, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"%.2f\" fill=\"%s\" stroke=\"%s\"/>\n", px(s, u), py(s, v),
            r_px, fill, stroke);
}

void svg_cross(svg_t *s, double u, double v, double r_px, const char *color)
{
    double x = px(s, u), y = py(s, v);
    fprintf(s->f,
            "<path d=\"M%.2f %.2fL%.2f %.2fM%.2f %.2fL%.2f %.2f\" stroke=\"%s\" stroke-width=\"1.5\"/>\n",
            x - r_px, y - r_px, x + r_px, y + r_px, x - r_px, y + r_px, x + r_px, y - r_px, color);
}

static void text_esc(FILE *f, const char *t)
{
    for (; *t != '\0'; t++) {
        if (*t == '<') {
            fputs("&lt;", f);
        } else if (*t == '>') {
            fputs("&gt;", f);
        } else if (*t == '&') {
            fputs("&amp;", f);
        } else {
            fputc(*t, f);
        }
    }
}

void svg_text(svg_t *s, double u, double v, double size_px, const char *anchor, const char *text)
{
    fprintf(s->f, "<text x=\"%.2f\" y=\"%.2f\" font-family=\"sans-serif\" font-size=\"%.1f\" text-anchor=\"%s\">",
            px(s, u), py(s, v), size_px, anchor);
    text_esc(s->f, text);
    fputs("</text>\n", s->f);
}

void svg_text_px(svg_t *s, double x, double y, double size_px, const char *text)
{
    fprintf(s->f, "<text x=\"%.2f\" y=\"%.2f\" font-family=\"sans-serif\" font-size=\"%.1f\">", x, y, size_px);
    text_esc(s->f, text);
    fputs("</text>\n", s->f);
}

void svg_axes(svg_t *s, double tick_m, const char *u_label, const char *v_label)
{
    double t;
    char buf[32];
    double xb = s->margin_px, yb = s->h_px - s->margin_px;
    fprintf(s->f, "<g stroke=\"#444\" stroke-width=\"1\">\n");
    fprintf(s->f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n", xb, yb, s->w_px - s->margin_px, yb);
    fprintf(s->f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n", xb, yb, xb, s->margin_px);
    fprintf(s->f, "</g>\n");
    if (!(tick_m > 0.0)) {
        return;
    }
    for (t = ceil(s->u0 / tick_m) * tick_m; t <= s->u1 + 1e-9; t += tick_m) {
        double x = px(s, t);
        fprintf(s->f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#444\"/>\n", x, yb, x, yb + 5.0);
        snprintf(buf, sizeof buf, "%.2f", fabs(t) < 1e-9 ? 0.0 : t);
        fprintf(s->f, "<text x=\"%.2f\" y=\"%.2f\" font-family=\"sans-serif\" font-size=\"11\" text-anchor=\"middle\">%s</text>\n",
                x, yb + 18.0, buf);
    }
    for (t = ceil(s->v0 / tick_m) * tick_m; t <= s->v1 + 1e-9; t += tick_m) {
        double y = py(s, t);
        fprintf(s->f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#444\"/>\n", xb - 5.0, y, xb, y);
        snprintf(buf, sizeof buf, "%.2f", fabs(t) < 1e-9 ? 0.0 : t);
        fprintf(s->f, "<text x=\"%.2f\" y=\"%.2f\" font-family=\"sans-serif\" font-size=\"11\" text-anchor=\"end\">%s</text>\n",
                xb - 8.0, y + 4.0, buf);
    }
    if (u_label != NULL) {
        fprintf(s->f, "<text x=\"%.2f\" y=\"%.2f\" font-family=\"sans-serif\" font-size=\"12\" text-anchor=\"middle\">",
                0.5 * s->w_px, s->h_px - 10.0);
        text_esc(s->f, u_label);
        fputs("</text>\n", s->f);
    }
    if (v_label != NULL) {
        fprintf(s->f, "<text x=\"14\" y=\"%.2f\" font-family=\"sans-serif\" font-size=\"12\" text-anchor=\"middle\" "
                      "transform=\"rotate(-90 14 %.2f)\">", 0.5 * s->h_px, 0.5 * s->h_px);
        text_esc(s->f, v_label);
        fputs("</text>\n", s->f);
    }
}

int svg_close(svg_t *s)
{
    int rc;
    if (s->f == NULL) {
        return -1;
    }
    fputs("</svg>\n", s->f);
    rc = ferror(s->f) ? -1 : 0;
    if (fclose(s->f) != 0) {
        rc = -1;
    }
    s->f = NULL;
    return rc;
}
