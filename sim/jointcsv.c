/*
 * jointcsv.c - joint position CSV: a streaming writer for --joints/--truth and
 * a bounded, tolerant reader (CRLF, empty cells as NaN, one-line errors).
 * Layout in docs/formats.md.
 */
#include "jointcsv.h"
#include "errfmt.h"
#include "rec.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#define JCSV_MAX_JOINTS 4096
#define JCSV_MAX_SAMPLES ((long)1 << 26) /* frames * joints */
#define JCSV_CELL_MAX 63

int jcsv_open(jcsv_writer_t *w, const char *path, const char *const *names, int n_joints,
              char *err, size_t errlen)
{
    int j;
    if (w == NULL) {
        sim_err(err, errlen, "bad arguments");
        return -1;
    }
    w->f = NULL;
    w->n_joints = 0;
    if (path == NULL || n_joints < 0 || n_joints > JCSV_MAX_JOINTS ||
        (n_joints > 0 && names == NULL)) {
        sim_err(err, errlen, "bad arguments");
        return -1;
    }
    for (j = 0; j < n_joints; j++) {
        if (names[j] == NULL || names[j][0] == '\0' || strpbrk(names[j], ",\r\n") != NULL) {
            sim_err(err, errlen, "joint %d: empty name or name with a comma or line break", j);
            return -1;
        }
    }
    w->f = fopen(path, "wb");
    if (w->f == NULL) {
        sim_err(err, errlen, "cannot create %s", path);
        return -1;
    }
    w->n_joints = n_joints;
    fputs("frame,time_s", w->f);
    for (j = 0; j < n_joints; j++) {
        fprintf(w->f, ",%s.x,%s.y,%s.z", names[j], names[j], names[j]);
    }
    fputc('\n', w->f);
    return 0;
}

int jcsv_row(jcsv_writer_t *w, long frame, double time_s, const float *xyz)
{
    int j;
    if (w == NULL || w->f == NULL || (w->n_joints > 0 && xyz == NULL)) {
        return -1;
    }
    fprintf(w->f, "%ld,", frame);
    if (isfinite(time_s)) {
        fprintf(w->f, "%.6f", time_s);
    }
    for (j = 0; j < w->n_joints; j++) {
        const float *p = xyz + 3 * j;
        if (isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2])) {
            fprintf(w->f, ",%.6f,%.6f,%.6f", (double)p[0], (double)p[1], (double)p[2]);
        } else {
            fputs(",,,", w->f);
        }
    }
    fputc('\n', w->f);
    return ferror(w->f) ? -1 : 0;
}

int jcsv_close(jcsv_writer_t *w)
{
    int rc = 0;
    if (w == NULL || w->f == NULL) {
        return -1;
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

void jcsv_free(jcsv_t *t)
{
    if (t == NULL) {
        return;
    }
    free(t->names);
    free(t->frame);
    free(t->time_s);
    free(t->xyz);
    memset(t, 0, sizeof *t);
}

int jcsv_find(const jcsv_t *t, const char *name)
{
    int j;
    if (t == NULL || name == NULL || t->names == NULL) {
        return -1;
    }
    for (j = 0; j < t->n_joints; j++) {
        if (strcmp(t->names[j], name) == 0) {
            return j;
        }
    }
    return -1;
}

/* Line cursor over a buffer; lines end in LF, CRLF or CR. */
typedef struct {
    const char *b;
    size_t len, pos;
    long lineno;
} jc_cur_t;

static int jc_line(jc_cur_t *c, const char **s, size_t *n)
{
    size_t a, e;
    if (c->pos >= c->len) {
        return 0;
    }
    a = c->pos;
    e = a;
    while (e < c->len && c->b[e] != '\n' && c->b[e] != '\r') {
        e++;
    }
    *s = c->b + a;
    *n = e - a;
    c->lineno++;
    if (e < c->len && c->b[e] == '\r') {
        e++;
    }
    if (e < c->len && c->b[e] == '\n') {
        e++;
    }
    c->pos = e;
    return 1;
}

static int jc_blank(const char *s, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (s[i] != ' ' && s[i] != '\t') {
            return 0;
        }
    }
    return 1;
}

/* Split the next comma field off [*s, *s+*n): returns 0 when none is left. */
static int jc_field(const char **s, size_t *n, int *done, const char **f, size_t *fn)
{
    size_t i = 0;
    if (*done) {
        return 0;
    }
    while (i < *n && (*s)[i] != ',') {
        i++;
    }
    *f = *s;
    *fn = i;
    if (i >= *n) {
        *done = 1;
        *s += i;
        *n = 0;
    } else {
        *s += i + 1;
        *n -= i + 1;
    }
    while (*fn > 0 && ((*f)[0] == ' ' || (*f)[0] == '\t')) {
        (*f)++;
        (*fn)--;
    }
    while (*fn > 0 && ((*f)[*fn - 1] == ' ' || (*f)[*fn - 1] == '\t')) {
        (*fn)--;
    }
    return 1;
}

/* 1 number, 0 empty, -1 bad. */
static int jc_num(const char *f, size_t fn, double *v)
{
    char tmp[JCSV_CELL_MAX + 1];
    char *end;
    if (fn == 0) {
        return 0;
    }
    if (fn > JCSV_CELL_MAX || memchr(f, '\0', fn) != NULL) {
        return -1;
    }
    memcpy(tmp, f, fn);
    tmp[fn] = '\0';
    *v = strtod(tmp, &end);
    return (end == tmp || *end != '\0') ? -1 : 1;
}

static int jc_parse(const char *b, size_t len, jcsv_t *out, char *err, size_t errlen)
{
    jc_cur_t c;
    const char *s, *f;
    size_t n, fn;
    int done = 0, ncol = 0, j;
    long rows = 0, row;
    size_t data_pos;
    long data_line;
    const size_t name_cap = sizeof out->names[0];

    c.b = b;
    c.len = len;
    c.pos = 0;
    c.lineno = 0;
    if (!jc_line(&c, &s, &n) || jc_blank(s, n)) {
        sim_err(err, errlen, "line 1: empty file, no header");
        return -1;
    }
    /* Header: count and check the columns. */
    {
        const char *hs = s;
        size_t hn = n;
        int col = 0;
        while (jc_field(&hs, &hn, &done, &f, &fn)) {
            if (col == 0 && !(fn == 5 && memcmp(f, "frame", 5) == 0)) {
                sim_err(err, errlen, "line 1: first column must be 'frame'");
                return -1;
            }
            if (col == 1 && !(fn == 6 && memcmp(f, "time_s", 6) == 0)) {
                sim_err(err, errlen, "line 1: second column must be 'time_s'");
                return -1;
            }
            col++;
            if (col > 2 + 3 * JCSV_MAX_JOINTS) {
                sim_err(err, errlen, "line 1: too many columns");
                return -1;
            }
        }
        /* A trailing comma leaves one empty column: tolerated. */
        if (col > 2 && fn == 0) {
            col--;
        }
        if (col < 2 || (col - 2) % 3 != 0) {
            sim_err(err, errlen, "line 1: %d columns; expected frame,time_s and x,y,z per joint",
                   col);
            return -1;
        }
        ncol = col;
    }
    out->n_joints = (ncol - 2) / 3;
    out->names = calloc(out->n_joints > 0 ? (size_t)out->n_joints : 1U, name_cap);
    if (out->names == NULL) {
        sim_err(err, errlen, "out of memory");
        return -1;
    }
    done = 0;
    (void)jc_field(&s, &n, &done, &f, &fn);
    (void)jc_field(&s, &n, &done, &f, &fn);
    for (j = 0; j < out->n_joints; j++) {
        int k;
        for (k = 0; k < 3; k++) {
            static const char ax[3] = {'x', 'y', 'z'};
            if (!jc_field(&s, &n, &done, &f, &fn) || fn < 3 || f[fn - 2] != '.' ||
                f[fn - 1] != ax[k]) {
                sim_err(err, errlen, "line 1: column %d must be <joint>.%c", 3 + 3 * j + k, ax[k]);
                return -1;
            }
            if (fn - 2 >= name_cap || memchr(f, '\0', fn) != NULL) {
                sim_err(err, errlen, "line 1: joint name too long in column %d", 3 + 3 * j + k);
                return -1;
            }
            if (k == 0) {
                memcpy(out->names[j], f, fn - 2);
                out->names[j][fn - 2] = '\0';
            } else if (strlen(out->names[j]) != fn - 2 ||
                       memcmp(out->names[j], f, fn - 2) != 0) {
                sim_err(err, errlen, "line 1: column %d does not belong to joint '%s'",
                       3 + 3 * j + k, out->names[j]);
                return -1;
            }
        }
    }
    /* Count rows. */
    data_pos = c.pos;
    data_line = c.lineno;
    while (jc_line(&c, &s, &n)) {
        if (!jc_blank(s, n)) {
            rows++;
        }
    }
    if (out->n_joints > 0 && rows > JCSV_MAX_SAMPLES / out->n_joints) {
        sim_err(err, errlen, "too many rows (%ld)", rows);
        return -1;
    }
    out->frame = malloc((size_t)(rows > 0 ? rows : 1) * sizeof *out->frame);
    out->time_s = malloc((size_t)(rows > 0 ? rows : 1) * sizeof *out->time_s);
    out->xyz = malloc((size_t)(rows > 0 ? rows : 1) * (size_t)(out->n_joints > 0 ? out->n_joints : 1) *
                      3U * sizeof *out->xyz);
    if (out->frame == NULL || out->time_s == NULL || out->xyz == NULL) {
        sim_err(err, errlen, "out of memory");
        return -1;
    }
    c.pos = data_pos;
    c.lineno = data_line;
    row = 0;
    while (row < rows && jc_line(&c, &s, &n)) {
        int col = 0, res;
        double v;
        if (jc_blank(s, n)) {
            continue;
        }
        done = 0;
        while (jc_field(&s, &n, &done, &f, &fn)) {
            if (col >= ncol) {
                if (fn == 0 && done) {
                    break; /* trailing comma */
                }
                sim_err(err, errlen, "line %ld: more than %d columns", c.lineno, ncol);
                return -1;
            }
            res = jc_num(f, fn, &v);
            if (res < 0) {
                sim_err(err, errlen, "line %ld: column %d is not a number", c.lineno, col + 1);
                return -1;
            }
            if (col == 0) {
                if (res != 1 || !(v > -1e15 && v < 1e15)) {
                    sim_err(err, errlen, "line %ld: missing or bad frame number", c.lineno);
                    return -1;
                }
                out->frame[row] = (long)v;
            } else if (col == 1) {
                out->time_s[row] = res == 1 ? v : NAN;
            } else {
                out->xyz[(size_t)row * (size_t)out->n_joints * 3U + (size_t)(col - 2)] =
                    res == 1 ? (float)v : NAN;
            }
            col++;
        }
        if (col != ncol) {
            sim_err(err, errlen, "line %ld: %d columns, header has %d", c.lineno, col, ncol);
            return -1;
        }
        /* A joint is present only with all three coordinates finite. */
        for (j = 0; j < out->n_joints; j++) {
            float *p = out->xyz + ((size_t)row * (size_t)out->n_joints + (size_t)j) * 3U;
            if (!(isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]))) {
                p[0] = p[1] = p[2] = NAN;
            }
        }
        row++;
    }
    out->n_frames = rows;
    return 0;
}

int jcsv_read(const char *path, jcsv_t *out, char *err, size_t errlen)
{
    unsigned char *buf = NULL;
    size_t len = 0;
    if (out == NULL) {
        sim_err(err, errlen, "bad arguments");
        return -1;
    }
    memset(out, 0, sizeof *out);
    if (rec_slurp(path, &buf, &len, err, errlen) != 0) {
        return -1;
    }
    if (jc_parse((const char *)buf, len, out, err, errlen) != 0) {
        jcsv_free(out);
        free(buf);
        return -1;
    }
    free(buf);
    return 0;
}
