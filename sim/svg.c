/*
 * svg.c - small SVG writer (see svg.h).
 */
#include "svg.h"

#include <math.h>
#include <string.h>

static double px(const svg_t *s, double u) { return s->ox_px + (u - s->u0) * s->scale; }
static double py(const svg_t *s, double v) { return s->oy_px - (v - s->v0) * s->scale; }

static void header(svg_t *s)
{
    fprintf(s->f,
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\">\n"
            "<rect x=\"0\" y=\"0\" width=\"%.0f\" height=\"%.0f\" fill=\"white\"/>\n",
            s->w_px, s->h_px, s->w_px, s->h_px, s->w_px, s->h_px);
}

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
    s->ox_px = s->margin_px;
    s->oy_px = h_px - s->margin_px;
    header(s);
    return 0;
}

int svg_open_page(svg_t *s, const char *path, double w_px, double h_px)
{
    memset(s, 0, sizeof *s);
    if (!(w_px > 100.0) || !(h_px > 100.0)) {
        return -1;
    }
    s->f = fopen(path, "w");
    if (s->f == NULL) {
        return -1;
    }
    s->w_px = w_px;
    s->h_px = h_px;
    s->margin_px = 50.0;
    /* until svg_view: world = page pixels, v up from the bottom edge */
    s->scale = 1.0;
    s->u0 = 0.0;
    s->v0 = 0.0;
    s->u1 = w_px;
    s->v1 = h_px;
    s->ox_px = 0.0;
    s->oy_px = h_px;
    header(s);
    return 0;
}

int svg_view(svg_t *s, double x_px, double y_px, double w_px, double h_px, double u0, double u1, double v0,
             double v1)
{
    double su, sv;
    if (!(u1 > u0) || !(v1 > v0) || !(w_px > 10.0) || !(h_px > 10.0)) {
        return -1;
    }
    su = w_px / (u1 - u0);
    sv = h_px / (v1 - v0);
    s->scale = su < sv ? su : sv;
    s->u0 = u0;
    s->v0 = v0;
    s->u1 = u0 + w_px / s->scale;
    s->v1 = v0 + h_px / s->scale;
    s->ox_px = x_px;
    s->oy_px = y_px + h_px;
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

double svg_x(const svg_t *s, double u) { return px(s, u); }
double svg_y(const svg_t *s, double v) { return py(s, v); }

static void dash_attr(FILE *f, const char *dash)
{
    if (dash != NULL && dash[0] != '\0') {
        fprintf(f, " stroke-dasharray=\"%s\"", dash);
    }
}

void svg_line_px(svg_t *s, double x0, double y0, double x1, double y1, const char *color, double width_px,
                 const char *dash)
{
    fprintf(s->f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"%s\" stroke-width=\"%.2f\"", x0, y0,
            x1, y1, color, width_px);
    dash_attr(s->f, dash);
    fputs("/>\n", s->f);
}

void svg_rect_px(svg_t *s, double x, double y, double w, double h, const char *fill, const char *stroke)
{
    fprintf(s->f, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"%s\" stroke=\"%s\"/>\n", x, y,
            w, h, fill, stroke);
}

void svg_polyline_px(svg_t *s, const double *xy, long n, const char *color, double width_px, const char *dash)
{
    long i;
    if (n < 2) {
        return;
    }
    fputs("<polyline points=\"", s->f);
    for (i = 0; i < n; i++) {
        fprintf(s->f, "%s%.2f,%.2f", i > 0 ? " " : "", xy[2 * i], xy[2 * i + 1]);
    }
    fprintf(s->f, "\" fill=\"none\" stroke=\"%s\" stroke-width=\"%.2f\" stroke-linejoin=\"round\"", color, width_px);
    dash_attr(s->f, dash);
    fputs("/>\n", s->f);
}

void svg_circle_px(svg_t *s, double x, double y, double r_px, const char *fill, const char *stroke)
{
    fprintf(s->f, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"%.2f\" fill=\"%s\" stroke=\"%s\"/>\n", x, y, r_px, fill, stroke);
}

void svg_text_px_ex(svg_t *s, double x, double y, double size_px, const char *anchor, const char *weight,
                    double rot_deg, const char *text)
{
    fprintf(s->f, "<text x=\"%.2f\" y=\"%.2f\" font-family=\"sans-serif\" font-size=\"%.1f\" text-anchor=\"%s\"", x, y,
            size_px, anchor);
    if (weight != NULL && strcmp(weight, "normal") != 0) {
        fprintf(s->f, " font-weight=\"%s\"", weight);
    }
    if (rot_deg > 1e-9 || rot_deg < -1e-9) {
        fprintf(s->f, " transform=\"rotate(%.1f %.2f %.2f)\"", rot_deg, x, y);
    }
    fputc('>', s->f);
    text_esc(s->f, text);
    fputs("</text>\n", s->f);
}

void svg_axes(svg_t *s, double tick_m, const char *u_label, const char *v_label)
{
    double t;
    char buf[32];
    double xb = s->ox_px, yb = s->oy_px;
    double xr = px(s, s->u1), yt = py(s, s->v1);
    fprintf(s->f, "<g stroke=\"#444\" stroke-width=\"1\">\n");
    fprintf(s->f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n", xb, yb, xr, yb);
    fprintf(s->f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n", xb, yb, xb, yt);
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
                0.5 * (xb + xr), yb + 40.0);
        text_esc(s->f, u_label);
        fputs("</text>\n", s->f);
    }
    if (v_label != NULL) {
        double xl = xb - 36.0, ym = 0.5 * (yb + yt);
        fprintf(s->f, "<text x=\"%.0f\" y=\"%.2f\" font-family=\"sans-serif\" font-size=\"12\" text-anchor=\"middle\" "
                      "transform=\"rotate(-90 %.0f %.2f)\">", xl, ym, xl, ym);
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
