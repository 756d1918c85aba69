/*
 * plot.c - charts, a JSON reader, a numeric CSV reader and skeleton drawing
 * aids for `skeltrack plot` and `skeltrack view` (see plot.h).
 *
 * Charts are plain SVG: a clip path keeps series inside the plot area,
 * ticks fall on 1-2-5 steps (or decades on a log axis), every number is
 * printed with a fixed format so the same data gives the same file.
 */
#include "plot.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "errfmt.h"
#include "modelfile.h"

/* ---- charts ------------------------------------------------------------ */

static int g_clip_ids; /* unique clip-path ids across the charts of one process */

int chart_open(chart_t *c, const char *path, double w, double h, const char *title, const char *subtitle)
{
    memset(c, 0, sizeof *c);
    if (svg_open_page(&c->s, path, w, h) != 0) {
        return -1;
    }
    c->l = 80.0;
    c->r = w - 30.0;
    c->t = subtitle != NULL ? 84.0 : 68.0; /* room for the legend row above the plot area */
    c->legend_above = 1;
    c->b = h - 70.0;
    c->x0 = 0.0;
    c->x1 = 1.0;
    c->y0 = 0.0;
    c->y1 = 1.0;
    if (title != NULL) {
        svg_text_px_ex(&c->s, 0.5 * w, 24.0, 15.0, "middle", "bold", 0.0, title);
    }
    if (subtitle != NULL) {
        svg_text_px_ex(&c->s, 0.5 * w, 44.0, 11.0, "middle", "normal", 0.0, subtitle);
    }
    return 0;
}

void chart_area(chart_t *c, double l, double t, double r, double b)
{
    c->l = l;
    c->t = t;
    c->r = r;
    c->b = b;
    c->n_legend = 0;
}

double chart_px(const chart_t *c, double x)
{
    return c->l + (x - c->x0) / (c->x1 - c->x0) * (c->r - c->l);
}

double chart_py(const chart_t *c, double y)
{
    double f;
    if (c->log_y) {
        f = (log10(y) - log10(c->y0)) / (log10(c->y1) - log10(c->y0));
    } else {
        f = (y - c->y0) / (c->y1 - c->y0);
    }
    return c->b - f * (c->b - c->t);
}

double plot_nice_step(double range, int target)
{
    double raw, mag, f;
    if (!(range > 0.0) || target < 1) {
        return 1.0;
    }
    raw = range / (double)target;
    mag = pow(10.0, floor(log10(raw)));
    f = raw / mag;
    if (f < 1.5) {
        f = 1.0;
    } else if (f < 3.5) {
        f = 2.0;
    } else if (f < 7.5) {
        f = 5.0;
    } else {
        f = 10.0;
    }
    return f * mag;
}

void plot_fmt_tick(char *buf, size_t len, double v, double step)
{
    int dec = 0;
    if (fabs(v) < step * 1e-6) {
        v = 0.0;
    }
    if (step > 0.0 && step < 1.0) {
        dec = (int)ceil(-log10(step) - 1e-9);
        if (dec > 9) {
            dec = 9;
        }
    }
    if (fabs(v) >= 1e6 || (v != 0.0 && fabs(v) < 1e-4)) {
        snprintf(buf, len, "%.3g", v);
    } else {
        snprintf(buf, len, "%.*f", dec, v);
    }
}

static void fmt_decade(char *buf, size_t len, int k)
{
    if (k >= -3 && k <= 4) {
        snprintf(buf, len, "%g", pow(10.0, (double)k));
    } else {
        snprintf(buf, len, "1e%d", k);
    }
}

void chart_axes(chart_t *c, double x0, double x1, double y0, double y1, int log_y, const char *x_label,
                const char *y_label)
{
    char buf[48];
    double t, step;
    svg_t *s = &c->s;
    if (!(x1 > x0)) {
        x1 = x0 + 1.0;
    }
    if (log_y && !(y0 > 0.0)) {
        y0 = y1 > 0.0 ? y1 * 1e-3 : 1e-6;
    }
    if (!(y1 > y0)) {
        y1 = log_y ? y0 * 10.0 : y0 + 1.0;
    }
    c->x0 = x0;
    c->x1 = x1;
    c->y0 = y0;
    c->y1 = y1;
    c->log_y = log_y;
    c->clip_id = ++g_clip_ids;
    fprintf(s->f, "<defs><clipPath id=\"plotarea%d\"><rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\"/></clipPath></defs>\n",
            c->clip_id, c->l, c->t, c->r - c->l, c->b - c->t);
    /* grid and ticks: x */
    step = plot_nice_step(x1 - x0, 8);
    for (t = ceil(x0 / step - 1e-9) * step; t <= x1 + step * 1e-9; t += step) {
        double x = chart_px(c, t);
        svg_line_px(s, x, c->t, x, c->b, "#e4e4e4", 1.0, NULL);
        svg_line_px(s, x, c->b, x, c->b + 5.0, "#444", 1.0, NULL);
        plot_fmt_tick(buf, sizeof buf, t, step);
        svg_text_px_ex(s, x, c->b + 18.0, 11.0, "middle", "normal", 0.0, buf);
    }
    /* y */
    if (log_y) {
        int k, k0 = (int)floor(log10(y0) + 1e-9), k1 = (int)ceil(log10(y1) - 1e-9);
        for (k = k0; k <= k1; k++) {
            int m;
            for (m = 1; m <= 9; m++) {
                double v = (double)m * pow(10.0, (double)k), y;
                if (v < y0 * (1.0 - 1e-9) || v > y1 * (1.0 + 1e-9)) {
                    continue;
                }
                y = chart_py(c, v);
                if (m == 1) {
                    svg_line_px(s, c->l, y, c->r, y, "#e4e4e4", 1.0, NULL);
                    svg_line_px(s, c->l - 6.0, y, c->l, y, "#444", 1.0, NULL);
                    fmt_decade(buf, sizeof buf, k);
                    svg_text_px_ex(s, c->l - 9.0, y + 4.0, 11.0, "end", "normal", 0.0, buf);
                } else {
                    svg_line_px(s, c->l - 3.0, y, c->l, y, "#444", 1.0, NULL);
                }
            }
        }
    } else {
        step = plot_nice_step(y1 - y0, 6);
        for (t = ceil(y0 / step - 1e-9) * step; t <= y1 + step * 1e-9; t += step) {
            double y = chart_py(c, t);
            svg_line_px(s, c->l, y, c->r, y, "#e4e4e4", 1.0, NULL);
            svg_line_px(s, c->l - 5.0, y, c->l, y, "#444", 1.0, NULL);
            plot_fmt_tick(buf, sizeof buf, t, step);
            svg_text_px_ex(s, c->l - 8.0, y + 4.0, 11.0, "end", "normal", 0.0, buf);
        }
    }
    svg_rect_px(s, c->l, c->t, c->r - c->l, c->b - c->t, "none", "#444");
    if (x_label != NULL) {
        svg_text_px_ex(s, 0.5 * (c->l + c->r), c->b + 38.0, 12.0, "middle", "normal", 0.0, x_label);
    }
    if (y_label != NULL) {
        svg_text_px_ex(s, c->l - 58.0, 0.5 * (c->t + c->b), 12.0, "middle", "normal", -90.0, y_label);
    }
}

static int y_ok(const chart_t *c, double y)
{
    return isfinite(y) && (!c->log_y || y > 0.0);
}

long chart_series(chart_t *c, const double *x, const double *y, long n, const char *color, double width,
                  const char *dash)
{
    double *xy = malloc(sizeof(double) * 2 * (size_t)(n > 0 ? n : 1));
    long i, k = 0, drawn = 0;
    if (xy == NULL) {
        return 0;
    }
    fprintf(c->s.f, "<g clip-path=\"url(#plotarea%d)\">\n", c->clip_id);
    for (i = 0; i <= n; i++) {
        if (i < n && isfinite(x[i]) && y_ok(c, y[i])) {
            xy[2 * k] = chart_px(c, x[i]);
            xy[2 * k + 1] = chart_py(c, y[i]);
            k++;
            continue;
        }
        if (k == 1) {
            svg_circle_px(&c->s, xy[0], xy[1], 0.8 * width, color, "none");
        } else {
            svg_polyline_px(&c->s, xy, k, color, width, dash);
        }
        drawn += k;
        k = 0;
    }
    fputs("</g>\n", c->s.f);
    free(xy);
    return drawn;
}

void chart_points(chart_t *c, const double *x, const double *y, long n, const char *color, double r_px)
{
    long i;
    for (i = 0; i < n; i++) {
        if (isfinite(x[i]) && y_ok(c, y[i])) {
            svg_circle_px(&c->s, chart_px(c, x[i]), chart_py(c, y[i]), r_px, color, "white");
        }
    }
}

void chart_legend(chart_t *c, const char *label, const char *color, const char *dash, int kind)
{
    double x = c->r - 12.0, y = c->t + 18.0 + 18.0 * c->n_legend;
    double w = 6.2 * (double)strlen(label) + 40.0;
    if (c->legend_above) {
        /* left to right in the order given, from the plot area's left edge */
        if (c->n_legend == 0) {
            c->legend_x = c->l - 4.0;
        }
        x = c->legend_x + w;
        y = c->t - 8.0;
        c->legend_x += w + 12.0;
    } else {
        svg_rect_px(&c->s, x - w, y - 12.0, w + 6.0, 18.0, "white", "none");
    }
    if (kind == 1) {
        svg_rect_px(&c->s, x - w + 4.0, y - 8.0, 20.0, 11.0, color, "none");
    } else {
        svg_line_px(&c->s, x - w + 4.0, y - 3.0, x - w + 26.0, y - 3.0, color, 2.5, dash);
    }
    svg_text_px_ex(&c->s, x - w + 32.0, y + 1.0, 11.0, "start", "normal", 0.0, label);
    c->n_legend++;
}

void chart_note(chart_t *c, int k, const char *text)
{
    fprintf(c->s.f, "<g fill=\"#555\">\n");
    svg_text_px_ex(&c->s, c->l, c->b + 54.0 + 13.0 * k, 10.0, "start", "normal", 0.0, text);
    fputs("</g>\n", c->s.f);
}

int chart_close(chart_t *c)
{
    return svg_close(&c->s);
}

const char *plot_color(int i)
{
    static const char *const pal[12] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
                                        "#e377c2", "#17becf", "#bcbd22", "#393b79", "#e6550d", "#31a354"};
    if (i < 0) {
        i = -i;
    }
    return pal[i % 12];
}

/* ---- JSON -------------------------------------------------------------- */

typedef struct {
    const char *p, *end, *start;
    pj_doc_t *d;
    char *err;
    size_t errlen;
    int failed;
} pj_in_t;

static int pj_line(const pj_in_t *in)
{
    const char *q;
    int line = 1;
    for (q = in->start; q < in->p && q < in->end; q++) {
        line += *q == '\n';
    }
    return line;
}

static int pj_fail(pj_in_t *in, const char *what)
{
    if (!in->failed) {
        sim_err(in->err, in->errlen, "line %d: %s", pj_line(in), what);
    }
    in->failed = 1;
    return -1;
}

static void pj_ws(pj_in_t *in)
{
    while (in->p < in->end && (*in->p == ' ' || *in->p == '\t' || *in->p == '\n' || *in->p == '\r')) {
        in->p++;
    }
}

static int pj_new(pj_in_t *in)
{
    pj_doc_t *d = in->d;
    if (d->count == d->cap) {
        int nc = d->cap ? 2 * d->cap : 64;
        pj_node_t *nn;
        if (nc > 4000000) {
            return pj_fail(in, "too many values");
        }
        nn = realloc(d->n, sizeof *nn * (size_t)nc);
        if (nn == NULL) {
            return pj_fail(in, "out of memory");
        }
        d->n = nn;
        d->cap = nc;
    }
    memset(&d->n[d->count], 0, sizeof d->n[0]);
    d->n[d->count].first = d->n[d->count].next = -1;
    return d->count++;
}

/* Parses a string at in->p (after the quote) into a malloc'ed buffer. */
static char *pj_string(pj_in_t *in)
{
    size_t cap = 32, n = 0;
    char *b = malloc(cap);
    if (b == NULL) {
        pj_fail(in, "out of memory");
        return NULL;
    }
    while (in->p < in->end && *in->p != '"') {
        unsigned c = (unsigned char)*in->p++;
        char tmp[4];
        size_t k = 1;
        if (c < 0x20) {
            free(b);
            pj_fail(in, "control character in a string");
            return NULL;
        }
        tmp[0] = (char)c;
        if (c == '\\') {
            if (in->p >= in->end) {
                break;
            }
            c = (unsigned char)*in->p++;
            switch (c) {
            case 'n': tmp[0] = '\n'; break;
            case 't': tmp[0] = '\t'; break;
            case 'r': tmp[0] = '\r'; break;
            case 'b': tmp[0] = '\b'; break;
            case 'f': tmp[0] = '\f'; break;
            case '"': case '\\': case '/': tmp[0] = (char)c; break;
            case 'u': {
                unsigned u = 0;
                int i;
                for (i = 0; i < 4; i++) {
                    int h = in->p < in->end ? *in->p++ : 0;
                    u <<= 4;
                    if (h >= '0' && h <= '9') u |= (unsigned)(h - '0');
                    else if (h >= 'a' && h <= 'f') u |= (unsigned)(h - 'a' + 10);
                    else if (h >= 'A' && h <= 'F') u |= (unsigned)(h - 'A' + 10);
                    else {
                        free(b);
                        pj_fail(in, "bad \\u escape");
                        return NULL;
                    }
                }
                /* UTF-8 of the BMP code point (surrogates kept as is: labels only) */
                if (u < 0x80) {
                    tmp[0] = (char)u;
                } else if (u < 0x800) {
                    tmp[0] = (char)(0xC0 | (u >> 6));
                    tmp[1] = (char)(0x80 | (u & 0x3F));
                    k = 2;
                } else {
                    tmp[0] = (char)(0xE0 | (u >> 12));
                    tmp[1] = (char)(0x80 | ((u >> 6) & 0x3F));
                    tmp[2] = (char)(0x80 | (u & 0x3F));
                    k = 3;
                }
                break;
            }
            default:
                free(b);
                pj_fail(in, "bad escape in a string");
                return NULL;
            }
        }
        if (n + k + 1 > cap) {
            char *nb;
            cap *= 2;
            nb = realloc(b, cap);
            if (nb == NULL) {
                free(b);
                pj_fail(in, "out of memory");
                return NULL;
            }
            b = nb;
        }
        memcpy(b + n, tmp, k);
        n += k;
    }
    if (in->p >= in->end) {
        free(b);
        pj_fail(in, "unterminated string");
        return NULL;
    }
    in->p++;
    b[n] = '\0';
    return b;
}

static int pj_value(pj_in_t *in, int depth);

static int pj_container(pj_in_t *in, int node, int depth, int obj)
{
    int last = -1;
    char close = obj ? '}' : ']';
    pj_ws(in);
    if (in->p < in->end && *in->p == close) {
        in->p++;
        return 0;
    }
    for (;;) {
        int child;
        char *key = NULL;
        pj_ws(in);
        if (obj) {
            if (in->p >= in->end || *in->p != '"') {
                return pj_fail(in, "expected a member name");
            }
            in->p++;
            key = pj_string(in);
            if (key == NULL) {
                return -1;
            }
            pj_ws(in);
            if (in->p >= in->end || *in->p != ':') {
                free(key);
                return pj_fail(in, "expected ':'");
            }
            in->p++;
        }
        child = pj_value(in, depth + 1);
        if (child < 0) {
            free(key);
            return -1;
        }
        in->d->n[child].key = key;
        if (last < 0) {
            in->d->n[node].first = child;
        } else {
            in->d->n[last].next = child;
        }
        last = child;
        in->d->n[node].n_children++;
        pj_ws(in);
        if (in->p < in->end && *in->p == ',') {
            in->p++;
            continue;
        }
        if (in->p < in->end && *in->p == close) {
            in->p++;
            return 0;
        }
        return pj_fail(in, obj ? "expected ',' or '}'" : "expected ',' or ']'");
    }
}

static int pj_value(pj_in_t *in, int depth)
{
    int node;
    if (depth > 64) {
        return pj_fail(in, "nested too deeply");
    }
    pj_ws(in);
    if (in->p >= in->end) {
        return pj_fail(in, "unexpected end of input");
    }
    node = pj_new(in);
    if (node < 0) {
        return -1;
    }
    switch (*in->p) {
    case '{':
    case '[': {
        int obj = *in->p == '{';
        in->p++;
        in->d->n[node].type = obj ? PJ_OBJ : PJ_ARR;
        if (pj_container(in, node, depth, obj) != 0) {
            return -1;
        }
        return node;
    }
    case '"': {
        char *str;
        in->p++;
        str = pj_string(in);
        if (str == NULL) {
            return -1;
        }
        in->d->n[node].type = PJ_STR;
        in->d->n[node].str = str;
        return node;
    }
    default:
        break;
    }
    if ((size_t)(in->end - in->p) >= 4 && strncmp(in->p, "true", 4) == 0) {
        in->d->n[node].type = PJ_BOOL;
        in->d->n[node].num = 1.0;
        in->p += 4;
    } else if ((size_t)(in->end - in->p) >= 5 && strncmp(in->p, "false", 5) == 0) {
        in->d->n[node].type = PJ_BOOL;
        in->p += 5;
    } else if ((size_t)(in->end - in->p) >= 4 && strncmp(in->p, "null", 4) == 0) {
        in->d->n[node].type = PJ_NULL;
        in->p += 4;
    } else {
        char buf[64];
        size_t k = 0;
        char *endp;
        while (in->p + k < in->end && k < sizeof buf - 1 && strchr("+-0123456789.eE", in->p[k]) != NULL) {
            buf[k] = in->p[k];
            k++;
        }
        buf[k] = '\0';
        if (k == 0) {
            return pj_fail(in, "unexpected character");
        }
        in->d->n[node].num = strtod(buf, &endp);
        if (*endp != '\0') {
            return pj_fail(in, "bad number");
        }
        in->d->n[node].type = PJ_NUM;
        in->p += k;
    }
    return node;
}

int pj_parse(pj_doc_t *d, const char *text, size_t len, char *err, size_t errlen)
{
    pj_in_t in;
    memset(d, 0, sizeof *d);
    in.p = in.start = text;
    in.end = text + len;
    in.d = d;
    in.err = err;
    in.errlen = errlen;
    in.failed = 0;
    if (pj_value(&in, 0) != 0) {
        if (!in.failed) {
            pj_fail(&in, "bad document");
        }
        pj_free(d);
        return -1;
    }
    pj_ws(&in);
    if (in.p != in.end) {
        pj_fail(&in, "text after the document");
        pj_free(d);
        return -1;
    }
    return 0;
}

int pj_load(pj_doc_t *d, const char *path, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    char *buf;
    long n;
    int rc;
    memset(d, 0, sizeof *d);
    if (f == NULL) {
        sim_err(err, errlen, "%s", strerror(errno));
        return -1;
    }
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        sim_err(err, errlen, "cannot read");
        return -1;
    }
    if (n == 0) {
        fclose(f);
        sim_err(err, errlen, "empty file");
        return -1;
    }
    if (n > 64L * 1024 * 1024) {
        fclose(f);
        sim_err(err, errlen, "larger than 64 MiB");
        return -1;
    }
    buf = malloc((size_t)n + 1);
    if (buf == NULL || fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        fclose(f);
        sim_err(err, errlen, "cannot read");
        return -1;
    }
    fclose(f);
    buf[n] = '\0';
    rc = pj_parse(d, buf, (size_t)n, err, errlen);
    free(buf);
    return rc;
}

void pj_free(pj_doc_t *d)
{
    int i;
    for (i = 0; i < d->count; i++) {
        free(d->n[i].str);
        free(d->n[i].key);
    }
    free(d->n);
    memset(d, 0, sizeof *d);
}

int pj_get(const pj_doc_t *d, int o, const char *key)
{
    int c;
    if (o < 0 || o >= d->count || d->n[o].type != PJ_OBJ) {
        return -1;
    }
    for (c = d->n[o].first; c >= 0; c = d->n[c].next) {
        if (d->n[c].key != NULL && strcmp(d->n[c].key, key) == 0) {
            return c;
        }
    }
    return -1;
}

int pj_at(const pj_doc_t *d, int a, int i)
{
    int c, k = 0;
    if (a < 0 || a >= d->count || d->n[a].type != PJ_ARR || i < 0) {
        return -1;
    }
    for (c = d->n[a].first; c >= 0; c = d->n[c].next, k++) {
        if (k == i) {
            return c;
        }
    }
    return -1;
}

double pj_num(const pj_doc_t *d, int i)
{
    if (i < 0 || i >= d->count || (d->n[i].type != PJ_NUM && d->n[i].type != PJ_BOOL)) {
        return NAN;
    }
    return d->n[i].num;
}

const char *pj_str(const pj_doc_t *d, int i)
{
    if (i < 0 || i >= d->count || d->n[i].type != PJ_STR) {
        return NULL;
    }
    return d->n[i].str;
}

/* ---- numeric CSV ------------------------------------------------------- */

int pcsv_read(const char *path, pcsv_t *t, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    char *line = NULL;
    size_t cap = 0;
    ssize_t len;
    long rows_cap = 0, lineno = 1;
    int c;
    memset(t, 0, sizeof *t);
    if (f == NULL) {
        sim_err(err, errlen, "%s", strerror(errno));
        return -1;
    }
    len = getline(&line, &cap, f);
    if (len <= 0) {
        sim_err(err, errlen, "empty file");
        goto fail;
    }
    /* header */
    {
        char *p = line;
        int n = 1;
        for (; *p; p++) {
            n += *p == ',';
        }
        if (n > 4096) {
            sim_err(err, errlen, "line 1: more than 4096 columns");
            goto fail;
        }
        t->names = calloc((size_t)n, sizeof *t->names);
        if (t->names == NULL) {
            sim_err(err, errlen, "out of memory");
            goto fail;
        }
        t->n_cols = n;
        p = line;
        for (c = 0; c < n; c++) {
            size_t k = 0;
            while (*p && *p != ',' && *p != '\n' && *p != '\r') {
                if (k + 1 < sizeof t->names[0]) {
                    t->names[c][k++] = *p;
                }
                p++;
            }
            t->names[c][k] = '\0';
            if (*p == ',') {
                p++;
            }
        }
        if (n < 2 || (t->names[0][0] >= '0' && t->names[0][0] <= '9')) {
            sim_err(err, errlen, "line 1: not a CSV header (expected column names)");
            goto fail;
        }
    }
    while ((len = getline(&line, &cap, f)) > 0) {
        char *p = line;
        lineno++;
        if (line[0] == '\n' || line[0] == '\r') {
            continue;
        }
        if (t->n_rows == rows_cap) {
            long nc = rows_cap ? 2 * rows_cap : 1024;
            double *nv = realloc(t->v, sizeof(double) * (size_t)nc * (size_t)t->n_cols);
            if (nv == NULL) {
                sim_err(err, errlen, "out of memory");
                goto fail;
            }
            t->v = nv;
            rows_cap = nc;
        }
        for (c = 0; c < t->n_cols; c++) {
            double *cell = &t->v[t->n_rows * t->n_cols + c];
            char *endp;
            *cell = NAN;
            if (*p == '\0' || *p == '\n' || *p == '\r') {
                if (c > 0) {
                    sim_err(err, errlen, "line %ld: %d cells, the header has %d", lineno, c, t->n_cols);
                    goto fail;
                }
            }
            if (*p != ',' && *p != '\n' && *p != '\r' && *p != '\0') {
                double v = strtod(p, &endp);
                if (endp != p) {
                    *cell = v;
                    p = endp;
                }
                while (*p && *p != ',' && *p != '\n' && *p != '\r') {
                    p++;
                }
            }
            if (*p == ',') {
                p++;
            } else if (c + 1 < t->n_cols) {
                sim_err(err, errlen, "line %ld: %d cells, the header has %d", lineno, c + 1, t->n_cols);
                goto fail;
            }
        }
        t->n_rows++;
    }
    free(line);
    fclose(f);
    if (t->n_rows == 0) {
        sim_err(err, errlen, "no data rows");
        pcsv_free(t);
        return -1;
    }
    return 0;
fail:
    free(line);
    fclose(f);
    pcsv_free(t);
    return -1;
}

void pcsv_free(pcsv_t *t)
{
    free(t->names);
    free(t->v);
    memset(t, 0, sizeof *t);
}

int pcsv_col(const pcsv_t *t, const char *name)
{
    int c;
    for (c = 0; c < t->n_cols; c++) {
        if (strcmp(t->names[c], name) == 0) {
            return c;
        }
    }
    return -1;
}

/* ---- a skeleton from joint positions ----------------------------------- */

void plot_rest_joints(const sk_model_t *m, sk_vec3_t *js)
{
    sk_pose_t rest;
    sk_frames_t fr;
    sk_pose_rest(m, &rest);
    (void)sk_fk(m, &rest, &fr);
    (void)sk_fk_joints(m, &fr, js);
}

void plot_joint_parents(const sk_model_t *m, int *parent)
{
    sk_vec3_t js[SK_MAX_JOINTS];
    int base[SK_MAX_SEGMENTS];
    uint32_t j, k, s;
    plot_rest_joints(m, js);
    for (s = 0; s < SK_MAX_SEGMENTS; s++) {
        base[s] = -1;
    }
    for (j = 0; j < m->n_joints; j++) {
        int32_t sg = m->joint[j].segment;
        if (base[sg] < 0 && sk_vec3_norm(m->joint[j].local_m) < 1e-6f) {
            base[sg] = (int)j;
        }
    }
    for (j = 0; j < m->n_joints; j++) {
        int32_t sg = m->joint[j].segment, a;
        int guard = 0;
        parent[j] = -1;
        if (base[sg] >= 0 && base[sg] != (int)j) {
            parent[j] = base[sg];
            continue;
        }
        /* up the hierarchy to the first segment with joints of its own or
         * with an earlier child's base joint (where a sibling limb starts, as
         * the neck for a shoulder); the nearest of those in the rest pose.
         * Each link goes to a higher segment, or to an earlier joint at the
         * same depth, so the links form a forest. */
        for (a = m->seg[sg].parent; a >= 0 && parent[j] < 0 && guard++ < (int)SK_MAX_SEGMENTS; a = m->seg[a].parent) {
            double best = 1e30;
            for (k = 0; k < m->n_joints; k++) {
                int32_t sk = m->joint[k].segment;
                int cand = sk == a || (k < j && m->seg[sk].parent == a && sk != sg && base[sk] == (int)k);
                double d;
                if (!cand || k == j) continue;
                d = (double)sk_vec3_dist(js[j], js[k]);
                if (d < best) {
                    best = d;
                    parent[j] = (int)k;
                }
            }
        }
    }
}

int plot_heading(const sk_model_t *m, const float *xyz, double *yaw)
{
    sk_vec3_t js[SK_MAX_JOINTS];
    double sc = 0.0, sd = 0.0;
    uint32_t j;
    int n = 0;
    if (!isfinite(xyz[0]) || !isfinite(xyz[1])) {
        return -1;
    }
    plot_rest_joints(m, js);
    for (j = 1; j < m->n_joints; j++) {
        double ax = (double)(js[j].x - js[0].x), ay = (double)(js[j].y - js[0].y);
        double bx = (double)xyz[3 * j] - (double)xyz[0], by = (double)xyz[3 * j + 1] - (double)xyz[1];
        if (!isfinite(bx) || !isfinite(by)) {
            continue;
        }
        sc += ax * by - ay * bx;
        sd += ax * bx + ay * by;
        n++;
    }
    if (n < 2 || !(fabs(sc) + fabs(sd) > 1e-12)) {
        return -1;
    }
    *yaw = atan2(sc, sd);
    return 0;
}

static int map_columns(const sk_model_t *m, const jcsv_t *jc, int *col)
{
    uint32_t j;
    int found = 0;
    for (j = 0; j < m->n_joints; j++) {
        col[j] = jcsv_find(jc, m->joint[j].name);
        found += col[j] >= 0;
    }
    return found;
}

int plot_model_for(const char *name, const jcsv_t *jc, sk_model_t *m, int *col, char *err, size_t errlen)
{
    uint32_t i;
    if (name != NULL) {
        char e2[256];
        if (model_load_any(name, m, e2, sizeof e2) != 0) {
            sim_err(err, errlen, "%s: %s", name, sim_reason(name, e2, "cannot load the model"));
            return -1;
        }
        if (map_columns(m, jc, col) < 3) {
            sim_err(err, errlen, "%s: fewer than 3 joints of model %s in the joint CSV", name, m->name);
            return -1;
        }
        return 0;
    }
    for (i = 0; i < sk_model_builtin_count(); i++) {
        const sk_model_t *b = sk_model_builtin_at(i);
        if (b != NULL && map_columns(b, jc, col) == (int)b->n_joints) {
            *m = *b;
            return 0;
        }
    }
    sim_err(err, errlen, "the joint CSV matches no built-in model (give --model NAME|FILE)");
    return -1;
}
