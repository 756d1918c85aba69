/*
 * trc.c - OpenSim / Motion Analysis TRC marker files: reader and writer.
 *
 * The reader is tolerant of the variants seen in real files (docs/formats.md):
 * doubled tabs or spaces in the header, empty cells and 0,0,0 triplets as
 * gaps, trailing tabs, CRLF, blank lines, row counts that disagree with
 * NumFrames, a NumMarkers that disagrees with the label line, `Subject:`
 * label prefixes and unlabeled trajectories. It works on a private
 * NUL-terminated copy of the input, every loop is bounded by the input size,
 * and sizes are capped before anything is allocated.
 */
#include "errfmt.h"
#include "rec.h"

#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define TRC_MAX_BYTES ((size_t)1 << 30)   /* 1 GiB of text */
#define TRC_MAX_POINTS 65536
#define TRC_MAX_SAMPLES ((long)1 << 26)   /* frames * points (768 MiB of floats) */
#define TRC_CELL_MAX 63                   /* longest numeric cell accepted */

/* A line of the private copy: [s, s + n), without the line terminator. */
typedef struct {
    char *s;
    size_t n;
    long lineno; /* 1-based */
} trc_line_t;

/* Cursor over the private copy. */
typedef struct {
    char *buf;
    size_t len;
    size_t pos;
    long lineno;
} trc_cur_t;

/* Next line (LF, CRLF or lone CR terminated). 0 at end of input. */
static int trc_next_line(trc_cur_t *c, trc_line_t *ln)
{
    size_t start, end;
    if (c->pos >= c->len) {
        return 0;
    }
    start = c->pos;
    end = start;
    while (end < c->len && c->buf[end] != '\n' && c->buf[end] != '\r') {
        end++;
    }
    ln->s = c->buf + start;
    ln->n = end - start;
    ln->lineno = ++c->lineno;
    if (end < c->len && c->buf[end] == '\r') {
        end++;
        if (end < c->len && c->buf[end] == '\n') {
            end++;
        }
    } else if (end < c->len) {
        end++;
    }
    c->pos = end;
    return 1;
}

static int trc_blank(const trc_line_t *ln)
{
    size_t i;
    for (i = 0; i < ln->n; i++) {
        if (ln->s[i] != ' ' && ln->s[i] != '\t') {
            return 0;
        }
    }
    return 1;
}

/*
 * Tab-separated field iterator. Returns 1 with [*f, *f + *fn) the next field
 * (surrounding spaces trimmed), 0 when the line is exhausted.
 */
typedef struct {
    const char *s;
    size_t n;
    size_t pos;
    int done;
} trc_fields_t;

static void trc_fields_init(trc_fields_t *it, const trc_line_t *ln)
{
    it->s = ln->s;
    it->n = ln->n;
    it->pos = 0;
    it->done = 0;
}

static int trc_field(trc_fields_t *it, const char **f, size_t *fn)
{
    size_t a, b;
    if (it->done) {
        return 0;
    }
    a = it->pos;
    b = a;
    while (b < it->n && it->s[b] != '\t') {
        b++;
    }
    if (b >= it->n) {
        it->done = 1;
    }
    it->pos = b + 1;
    while (a < b && (it->s[a] == ' ' || it->s[a] == '\0')) {
        a++;
    }
    while (b > a && (it->s[b - 1] == ' ' || it->s[b - 1] == '\0')) {
        b--;
    }
    *f = it->s + a;
    *fn = b - a;
    return 1;
}

/* Whitespace-or-tab separated non-empty tokens (for the header key/value lines). */
static int trc_token(const trc_line_t *ln, size_t *pos, const char **t, size_t *tn)
{
    size_t a = *pos, b;
    while (a < ln->n && (ln->s[a] == '\t' || ln->s[a] == ' ')) {
        a++;
    }
    if (a >= ln->n) {
        *pos = a;
        return 0;
    }
    b = a;
    while (b < ln->n && ln->s[b] != '\t' && ln->s[b] != ' ') {
        b++;
    }
    *t = ln->s + a;
    *tn = b - a;
    *pos = b;
    return 1;
}

/*
 * Parse a numeric cell. Returns 1 with *v set, 0 for an empty cell, -1 when
 * the cell is not a number.
 */
static int trc_num(const char *f, size_t fn, double *v)
{
    char tmp[TRC_CELL_MAX + 1];
    char *end;
    if (fn == 0) {
        return 0;
    }
    if (fn > TRC_CELL_MAX) {
        return -1;
    }
    memcpy(tmp, f, fn);
    tmp[fn] = '\0';
    *v = strtod(tmp, &end);
    if (end == tmp || *end != '\0') {
        return -1;
    }
    return 1;
}

static int trc_tok_eq(const char *t, size_t tn, const char *word)
{
    size_t i, wn = strlen(word);
    if (tn != wn) {
        return 0;
    }
    for (i = 0; i < tn; i++) {
        if (tolower((unsigned char)t[i]) != tolower((unsigned char)word[i])) {
            return 0;
        }
    }
    return 1;
}

/* 1 when label is "U" followed only by digits (Qualisys unidentified export). */
static int trc_u_label(const char *s)
{
    size_t i;
    if (s[0] != 'U' || s[1] == '\0') {
        return 0;
    }
    for (i = 1; s[i] != '\0'; i++) {
        if (!isdigit((unsigned char)s[i])) {
            return 0;
        }
    }
    return 1;
}

static int trc_ci_contains(const char *hay, size_t hn, const char *needle)
{
    size_t nn = strlen(needle), i, j;
    if (nn == 0 || hn < nn) {
        return 0;
    }
    for (i = 0; i + nn <= hn; i++) {
        for (j = 0; j < nn; j++) {
            if (tolower((unsigned char)hay[i + j]) != tolower((unsigned char)needle[j])) {
                break;
            }
        }
        if (j == nn) {
            return 1;
        }
    }
    return 0;
}

/* Does the line look like a data row: first field a number? */
static int trc_is_data_row(const trc_line_t *ln)
{
    trc_fields_t it;
    const char *f;
    size_t fn;
    double v;
    trc_fields_init(&it, ln);
    if (!trc_field(&it, &f, &fn)) {
        return 0;
    }
    return trc_num(f, fn, &v) == 1;
}

/* Header info collected from lines 1-3. */
typedef struct {
    double data_rate;
    double camera_rate;
    long num_frames;
    int num_markers;
    char units[8];
    double scale; /* file unit -> metres */
    int unidentified_name; /* file name in line 1 says unidentified/unlabeled */
} trc_hdr_t;

static int trc_parse_header(trc_cur_t *c, trc_hdr_t *h, char *err, size_t errlen)
{
    trc_line_t l1, l2, l3;
    const char *keys[32];
    size_t keyn[32];
    int nk = 0, nv = 0;
    size_t pos;
    const char *t;
    size_t tn;
    memset(h, 0, sizeof *h);
    h->scale = 0.001;
    strcpy(h->units, "mm");
    if (!trc_next_line(c, &l1)) {
        sim_err(err, errlen, "empty input");
        return -1;
    }
    pos = 0;
    if (!trc_token(&l1, &pos, &t, &tn) || !trc_tok_eq(t, tn, "PathFileType")) {
        sim_err(err, errlen, "line 1: not a TRC file (no PathFileType)");
        return -1;
    }
    h->unidentified_name = trc_ci_contains(l1.s, l1.n, "unidentified") ||
                           trc_ci_contains(l1.s, l1.n, "unlabeled");
    if (!trc_next_line(c, &l2) || !trc_next_line(c, &l3)) {
        sim_err(err, errlen, "truncated header (need key and value lines)");
        return -1;
    }
    pos = 0;
    while (nk < 32 && trc_token(&l2, &pos, &t, &tn)) {
        keys[nk] = t;
        keyn[nk] = tn;
        nk++;
    }
    if (nk == 0 || !trc_tok_eq(keys[0], keyn[0], "DataRate")) {
        sim_err(err, errlen, "line 2: expected header keys starting with DataRate");
        return -1;
    }
    h->data_rate = -1.0;
    h->camera_rate = -1.0;
    h->num_frames = -1;
    h->num_markers = -1;
    pos = 0;
    /* Values matched to keys by order of non-empty tokens: tolerates doubled tabs. */
    while (nv < nk && trc_token(&l3, &pos, &t, &tn)) {
        double v = 0.0;
        int isnum = trc_num(t, tn, &v);
        if (trc_tok_eq(keys[nv], keyn[nv], "Units")) {
            if (tn == 0 || tn >= sizeof h->units) {
                sim_err(err, errlen, "line 3: bad Units");
                return -1;
            }
            memcpy(h->units, t, tn);
            h->units[tn] = '\0';
            if (trc_tok_eq(t, tn, "mm")) {
                h->scale = 0.001;
            } else if (trc_tok_eq(t, tn, "m")) {
                h->scale = 1.0;
            } else if (trc_tok_eq(t, tn, "cm")) {
                h->scale = 0.01;
            } else {
                sim_err(err, errlen, "line 3: unsupported Units '%s' (mm, cm, m)", h->units);
                return -1;
            }
        } else if (isnum == 1) {
            if (trc_tok_eq(keys[nv], keyn[nv], "DataRate")) {
                h->data_rate = v;
            } else if (trc_tok_eq(keys[nv], keyn[nv], "CameraRate")) {
                h->camera_rate = v;
            } else if (trc_tok_eq(keys[nv], keyn[nv], "NumFrames")) {
                h->num_frames = (v >= 0.0 && v < 1e12) ? (long)v : -1;
            } else if (trc_tok_eq(keys[nv], keyn[nv], "NumMarkers")) {
                h->num_markers = (v >= 0.0 && v < 1e9) ? (int)v : -1;
            }
        }
        nv++;
    }
    if (!(h->data_rate > 0.0) || !isfinite(h->data_rate) || h->data_rate > 1e7) {
        if (h->camera_rate > 0.0 && isfinite(h->camera_rate) && h->camera_rate <= 1e7) {
            h->data_rate = h->camera_rate;
        } else {
            sim_err(err, errlen, "line 3: missing or bad DataRate");
            return -1;
        }
    }
    return 0;
}

int rec_read_trc_mem(const char *buf, size_t len, rec_t *r, char *err, size_t errlen)
{
    char *copy = NULL;
    trc_cur_t c;
    trc_hdr_t h;
    trc_line_t l4, l5, ln;
    trc_fields_t it;
    const char *f;
    size_t fn;
    int n_labels = 0, n_coords = 0, n_points, i, has_l5 = 0, all_u = 1;
    long n_rows = 0, row, data_start_line;
    size_t data_start_pos;
    char subject[REC_LABEL_LEN];
    int subject_set = 0, subject_same = 1;

    if (r == NULL) {
        sim_err(err, errlen, "bad arguments");
        return -1;
    }
    memset(r, 0, sizeof *r);
    if (buf == NULL || len == 0) {
        sim_err(err, errlen, "empty input");
        return -1;
    }
    if (len > TRC_MAX_BYTES) {
        sim_err(err, errlen, "file too large (%zu bytes)", len);
        return -1;
    }
    copy = (char *)malloc(len + 1);
    if (copy == NULL) {
        sim_err(err, errlen, "out of memory");
        return -1;
    }
    memcpy(copy, buf, len);
    copy[len] = '\0';
    c.buf = copy;
    c.len = len;
    c.pos = 0;
    c.lineno = 0;

    if (trc_parse_header(&c, &h, err, errlen) != 0) {
        free(copy);
        return -1;
    }
    /* Line 4: Frame# Time labels. */
    if (!trc_next_line(&c, &l4)) {
        sim_err(err, errlen, "truncated header (no marker label line)");
        free(copy);
        return -1;
    }
    trc_fields_init(&it, &l4);
    if (!trc_field(&it, &f, &fn) || fn < 5 || strncmp(f, "Frame", 5) != 0) {
        sim_err(err, errlen, "line %ld: expected 'Frame#' label line", l4.lineno);
        free(copy);
        return -1;
    }
    (void)trc_field(&it, &f, &fn); /* Time */
    while (trc_field(&it, &f, &fn)) {
        if (fn > 0) {
            n_labels++;
        }
    }
    /* Line 5: X1 Y1 Z1 ... (optional). */
    {
        trc_cur_t save = c;
        if (trc_next_line(&c, &l5) && !trc_is_data_row(&l5) && !trc_blank(&l5)) {
            has_l5 = 1;
            trc_fields_init(&it, &l5);
            while (trc_field(&it, &f, &fn)) {
                if (fn > 0) {
                    n_coords++;
                }
            }
        } else {
            c = save;
        }
    }
    n_points = n_labels;
    if (has_l5 && n_coords / 3 > n_points) {
        n_points = n_coords / 3;
    }
    if (n_points <= 0) {
        sim_err(err, errlen, "line %ld: no markers", l4.lineno);
        free(copy);
        return -1;
    }
    if (n_points > TRC_MAX_POINTS) {
        sim_err(err, errlen, "too many markers (%d)", n_points);
        free(copy);
        return -1;
    }
    /* Count the data rows (bounded by the input size). */
    data_start_pos = c.pos;
    data_start_line = c.lineno;
    while (trc_next_line(&c, &ln)) {
        if (trc_blank(&ln)) {
            continue;
        }
        if (!trc_is_data_row(&ln)) {
            sim_err(err, errlen, "line %ld: data row does not start with a frame number",
                    ln.lineno);
            free(copy);
            return -1;
        }
        n_rows++;
    }
    if (n_rows == 0) {
        sim_err(err, errlen, "no data rows");
        free(copy);
        return -1;
    }
    if (n_rows > TRC_MAX_SAMPLES / n_points) {
        sim_err(err, errlen, "recording too large (%ld frames x %d markers)", n_rows, n_points);
        free(copy);
        return -1;
    }
    if (rec_alloc(r, n_points, n_rows) != 0) {
        sim_err(err, errlen, "out of memory (%ld frames x %d markers)", n_rows, n_points);
        free(copy);
        memset(r, 0, sizeof *r);
        return -1;
    }
    r->time_s = (double *)malloc((size_t)n_rows * sizeof(double));
    if (r->time_s == NULL) {
        sim_err(err, errlen, "out of memory");
        rec_free(r);
        free(copy);
        return -1;
    }
    strcpy(r->format, "TRC");
    snprintf(r->units, sizeof r->units, "%s", h.units);
    r->rate_hz = h.data_rate;
    r->first_frame = 1;

    /* Labels. */
    trc_fields_init(&it, &l4);
    (void)trc_field(&it, &f, &fn);
    (void)trc_field(&it, &f, &fn);
    i = 0;
    subject[0] = '\0';
    while (i < n_points && trc_field(&it, &f, &fn)) {
        const char *lab = f;
        size_t labn = fn, k;
        if (fn == 0) {
            continue;
        }
        for (k = 0; k < fn; k++) {
            if (f[k] == ':') {
                char sub[REC_LABEL_LEN];
                size_t sn = k < REC_LABEL_LEN - 1 ? k : REC_LABEL_LEN - 1;
                memcpy(sub, f, sn);
                sub[sn] = '\0';
                if (!subject_set) {
                    memcpy(subject, sub, sn + 1);
                    subject_set = 1;
                } else if (strcmp(subject, sub) != 0) {
                    subject_same = 0;
                }
                lab = f + k + 1;
                labn = fn - k - 1;
                break;
            }
        }
        if (labn >= REC_LABEL_LEN) {
            labn = REC_LABEL_LEN - 1;
        }
        memcpy(r->points[i].label, lab, labn);
        r->points[i].label[labn] = '\0';
        /* NUL bytes in a label would silently shorten it; that is harmless. */
        i++;
    }
    if (subject_set && subject_same) {
        snprintf(r->subject, sizeof r->subject, "%s", subject);
    }
    for (i = 0; i < n_points; i++) {
        if (!trc_u_label(r->points[i].label)) {
            all_u = 0;
        }
    }
    for (i = 0; i < n_points; i++) {
        const char *lab = r->points[i].label;
        if (lab[0] == '\0' || lab[0] == '*' || h.unidentified_name ||
            (all_u && n_points >= 2)) {
            r->points[i].kind = REC_UNLABELED;
        } else {
            r->points[i].kind = REC_MARKER;
        }
    }

    /* Data rows. */
    c.pos = data_start_pos;
    c.lineno = data_start_line;
    row = 0;
    while (row < n_rows && trc_next_line(&c, &ln)) {
        double frame_no = 0.0, t = NAN, v;
        int p, res;
        if (trc_blank(&ln)) {
            continue;
        }
        trc_fields_init(&it, &ln);
        (void)trc_field(&it, &f, &fn);
        (void)trc_num(f, fn, &frame_no);
        if (row == 0) {
            if (isfinite(frame_no) && frame_no > -1e9 && frame_no < 1e9) {
                r->first_frame = (long)floor(frame_no + 0.5);
            }
        }
        if (trc_field(&it, &f, &fn)) {
            res = trc_num(f, fn, &v);
            if (res == 1 && isfinite(v)) {
                t = v;
            } else if (res < 0) {
                sim_err(err, errlen, "line %ld: bad time value", ln.lineno);
                goto fail;
            }
        }
        r->time_s[row] = isfinite(t) ? t : (double)row / r->rate_hz;
        for (p = 0; p < n_points; p++) {
            double xyz[3];
            int k, present = 1, zero = 1;
            for (k = 0; k < 3; k++) {
                xyz[k] = NAN;
                if (trc_field(&it, &f, &fn)) {
                    res = trc_num(f, fn, &v);
                    if (res < 0) {
                        sim_err(err, errlen, "line %ld: bad number in column %d", ln.lineno,
                                3 + 3 * p + k);
                        goto fail;
                    }
                    if (res == 1) {
                        xyz[k] = v;
                    }
                }
                if (!isfinite(xyz[k]) || fabs(xyz[k]) > 1e9) {
                    present = 0;
                }
                if (xyz[k] != 0.0) {
                    zero = 0;
                }
            }
            if (present && !zero) {
                float *dst = rec_at(r, row, p);
                for (k = 0; k < 3; k++) {
                    dst[k] = (float)(xyz[k] * h.scale);
                }
            }
        }
        row++;
    }
    /* Rows are trusted over NumFrames, the label line over NumMarkers. */
    free(copy);
    return 0;
fail:
    rec_free(r);
    free(copy);
    return -1;
}

int rec_read_trc(const char *path, rec_t *r, char *err, size_t errlen)
{
    unsigned char *buf = NULL;
    size_t len = 0;
    int rc;
    if (r != NULL) {
        memset(r, 0, sizeof *r);
    }
    if (rec_slurp(path, &buf, &len, err, errlen) != 0) {
        return -1;
    }
    rc = rec_read_trc_mem((const char *)buf, len, r, err, errlen);
    free(buf);
    return rc;
}

/* Is the label already one the reader classifies as unlabeled on its own? */
static int trc_label_unlabeled(const char *s)
{
    return s[0] == '*';
}

static void trc_write_label(FILE *f, const rec_t *r, int i)
{
    const rec_point_t *p = &r->points[i];
    char lab[REC_LABEL_LEN + 16];
    size_t k;
    if (p->label[0] == '\0') {
        snprintf(lab, sizeof lab, "*%d", i);
    } else if (p->kind == REC_UNLABELED && !trc_label_unlabeled(p->label)) {
        snprintf(lab, sizeof lab, "*%s", p->label);
    } else {
        snprintf(lab, sizeof lab, "%s", p->label);
    }
    /* Tabs and line breaks would break the layout. */
    for (k = 0; lab[k] != '\0'; k++) {
        if (lab[k] == '\t' || lab[k] == '\n' || lab[k] == '\r') {
            lab[k] = '_';
        }
    }
    if (r->subject[0] != '\0' && lab[0] != '*') {
        fprintf(f, "%s:%s", r->subject, lab);
    } else {
        fputs(lab, f);
    }
}

int rec_write_trc(const char *path, const rec_t *r, char *err, size_t errlen)
{
    FILE *f;
    const char *base;
    long fr;
    int i;
    double rate;
    if (path == NULL || r == NULL || r->n_points <= 0 || r->n_frames < 0 ||
        (r->n_frames > 0 && (r->xyz == NULL || r->points == NULL))) {
        sim_err(err, errlen, "nothing to write");
        return -1;
    }
    rate = (r->rate_hz > 0.0 && isfinite(r->rate_hz)) ? r->rate_hz : 100.0;
    f = fopen(path, "wb");
    if (f == NULL) {
        sim_err(err, errlen, "cannot create %s", path);
        return -1;
    }
    base = strrchr(path, '/');
    base = base != NULL ? base + 1 : path;
    fprintf(f, "PathFileType\t4\t(X/Y/Z)\t%s\n", base);
    fprintf(f, "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
               "OrigDataStartFrame\tOrigNumFrames\n");
    fprintf(f, "%.2f\t%.2f\t%ld\t%d\tmm\t%.2f\t%ld\t%ld\n", rate, rate, r->n_frames, r->n_points,
            rate, r->first_frame, r->n_frames);
    fputs("Frame#\tTime", f);
    for (i = 0; i < r->n_points; i++) {
        fputc('\t', f);
        trc_write_label(f, r, i);
        fputs("\t\t", f);
    }
    fputs("\n\t", f);
    for (i = 0; i < r->n_points; i++) {
        fprintf(f, "\tX%d\tY%d\tZ%d", i + 1, i + 1, i + 1);
    }
    fputs("\n\n", f);
    for (fr = 0; fr < r->n_frames; fr++) {
        double t = (r->time_s != NULL && isfinite(r->time_s[fr])) ? r->time_s[fr]
                                                                  : (double)fr / rate;
        fprintf(f, "%ld\t%.6f", r->first_frame + fr, t);
        for (i = 0; i < r->n_points; i++) {
            if (rec_present(r, fr, i)) {
                const float *p = rec_at_c(r, fr, i);
                double x = (double)p[0] * 1000.0, y = (double)p[1] * 1000.0,
                       z = (double)p[2] * 1000.0;
                /* An exact 0,0,0 would read back as a gap; nudge it below resolution. */
                if (x == 0.0 && y == 0.0 && z == 0.0) {
                    x = 0.00001;
                }
                fprintf(f, "\t%.5f\t%.5f\t%.5f", x, y, z);
            } else {
                fputs("\t\t\t", f);
            }
        }
        fputc('\n', f);
    }
    return sim_close_written(f, path, err, errlen);
}
