/*
 * bvh_read.c - BVH reader (see bvh_read.h). The parser is a tokenizer over
 * the whole text with a bounded joint stack; malformed files give an error,
 * never a crash.
 */
#include "bvh_read.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    const char *p;
    const char *end;
    char tok[128];
} lex_t;

static int next(lex_t *l)
{
    size_t n = 0;
    while (l->p < l->end && isspace((unsigned char)*l->p)) {
        l->p++;
    }
    if (l->p >= l->end) {
        l->tok[0] = '\0';
        return 0;
    }
    if (*l->p == '{' || *l->p == '}') {
        l->tok[0] = *l->p++;
        l->tok[1] = '\0';
        return 1;
    }
    while (l->p < l->end && !isspace((unsigned char)*l->p) && *l->p != '{' && *l->p != '}') {
        if (n + 1 < sizeof l->tok) {
            l->tok[n++] = *l->p;
        }
        l->p++;
    }
    l->tok[n] = '\0';
    return 1;
}

static int num(lex_t *l, double *v)
{
    char *e;
    if (!next(l)) {
        return -1;
    }
    *v = strtod(l->tok, &e);
    return (*e == '\0' && isfinite(*v)) ? 0 : -1;
}

void bvhr_free(bvhr_t *b)
{
    if (b != NULL) {
        free(b->motion);
        b->motion = NULL;
    }
}

int bvhr_find(const bvhr_t *b, const char *name)
{
    int i;
    for (i = 0; i < b->n_joints; i++) {
        if (strcmp(b->joint[i].name, name) == 0) {
            return i;
        }
    }
    return -1;
}

static int chan_code(const char *s)
{
    static const char *const names[6] = {"Xposition", "Yposition", "Zposition",
                                         "Xrotation", "Yrotation", "Zrotation"};
    int i;
    for (i = 0; i < 6; i++) {
        if (strcmp(s, names[i]) == 0) {
            return i;
        }
    }
    return -1;
}

int bvhr_parse(const char *text, size_t len, bvhr_t *b, char *err, size_t errlen)
{
    lex_t l;
    int stack[BVHR_MAX_JOINTS];
    int depth = 0;
    int cur = -1;
    long f;
    int c;
    memset(b, 0, sizeof *b);
    l.p = text;
    l.end = text + len;
    if (!next(&l) || strcmp(l.tok, "HIERARCHY") != 0) {
        snprintf(err, errlen, "BVH: no HIERARCHY");
        return -1;
    }
    for (;;) {
        if (!next(&l)) {
            snprintf(err, errlen, "BVH: unexpected end of hierarchy");
            return -1;
        }
        if (strcmp(l.tok, "ROOT") == 0 || strcmp(l.tok, "JOINT") == 0 || strcmp(l.tok, "End") == 0) {
            int is_end = strcmp(l.tok, "End") == 0;
            bvhr_joint_t *j;
            if (b->n_joints >= BVHR_MAX_JOINTS) {
                snprintf(err, errlen, "BVH: more than %d joints", BVHR_MAX_JOINTS);
                return -1;
            }
            if ((strcmp(l.tok, "ROOT") == 0) != (b->n_joints == 0) || (is_end && cur < 0)) {
                snprintf(err, errlen, "BVH: misplaced %s", l.tok);
                return -1;
            }
            if (!next(&l)) {
                snprintf(err, errlen, "BVH: joint without a name");
                return -1;
            }
            j = &b->joint[b->n_joints];
            if (is_end) {
                char pn[BVHR_NAME_LEN];
                memcpy(pn, b->joint[cur].name, sizeof pn);
                snprintf(j->name, sizeof j->name, "%.40s_End", pn);
            } else {
                snprintf(j->name, sizeof j->name, "%.47s", l.tok);
            }
            j->parent = cur;
            if (!next(&l) || strcmp(l.tok, "{") != 0) {
                snprintf(err, errlen, "BVH: '{' expected after %s", j->name);
                return -1;
            }
            if (depth >= BVHR_MAX_JOINTS) {
                snprintf(err, errlen, "BVH: nesting too deep");
                return -1;
            }
            stack[depth++] = cur;
            cur = b->n_joints++;
        } else if (strcmp(l.tok, "OFFSET") == 0) {
            if (cur < 0 || num(&l, &b->joint[cur].offset[0]) != 0 || num(&l, &b->joint[cur].offset[1]) != 0 ||
                num(&l, &b->joint[cur].offset[2]) != 0) {
                snprintf(err, errlen, "BVH: bad OFFSET");
                return -1;
            }
        } else if (strcmp(l.tok, "CHANNELS") == 0) {
            double n;
            int i;
            if (cur < 0 || num(&l, &n) != 0 || n < 0.0 || n > 6.0) {
                snprintf(err, errlen, "BVH: bad CHANNELS");
                return -1;
            }
            b->joint[cur].n_channels = (int)n;
            b->joint[cur].first_channel = b->n_channels;
            for (i = 0; i < (int)n; i++) {
                int code;
                if (!next(&l) || (code = chan_code(l.tok)) < 0) {
                    snprintf(err, errlen, "BVH: unknown channel '%s'", l.tok);
                    return -1;
                }
                b->joint[cur].channel[i] = code;
            }
            b->n_channels += (int)n;
        } else if (strcmp(l.tok, "}") == 0) {
            if (depth <= 0) {
                snprintf(err, errlen, "BVH: unbalanced '}'");
                return -1;
            }
            cur = stack[--depth];
            if (depth == 0) {
                break;
            }
        } else {
            snprintf(err, errlen, "BVH: unexpected '%s' in hierarchy", l.tok);
            return -1;
        }
    }
    {
        double nf;
        double ft;
        if (!next(&l) || strcmp(l.tok, "MOTION") != 0 || !next(&l) || strcmp(l.tok, "Frames:") != 0 ||
            num(&l, &nf) != 0 || !next(&l) || strcmp(l.tok, "Frame") != 0 || !next(&l) ||
            strcmp(l.tok, "Time:") != 0 || num(&l, &ft) != 0) {
            snprintf(err, errlen, "BVH: bad MOTION header");
            return -1;
        }
        if (nf < 1.0 || nf > 1.0e7 || !(ft > 0.0)) {
            snprintf(err, errlen, "BVH: bad frame count or frame time");
            return -1;
        }
        b->n_frames = (long)nf;
        b->frame_time_s = ft;
    }
    if (b->n_channels < 1) {
        snprintf(err, errlen, "BVH: no channels");
        return -1;
    }
    b->motion = malloc((size_t)b->n_frames * (size_t)b->n_channels * sizeof(double));
    if (b->motion == NULL) {
        snprintf(err, errlen, "BVH: out of memory");
        return -1;
    }
    for (f = 0; f < b->n_frames; f++) {
        for (c = 0; c < b->n_channels; c++) {
            if (num(&l, &b->motion[f * b->n_channels + c]) != 0) {
                snprintf(err, errlen, "BVH: frame %ld: bad or missing value", f);
                bvhr_free(b);
                return -1;
            }
        }
    }
    return 0;
}

int bvhr_read(const char *path, bvhr_t *b, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    char *buf;
    long n;
    int rc;
    memset(b, 0, sizeof *b);
    if (f == NULL) {
        snprintf(err, errlen, "%s: cannot open", path);
        return -1;
    }
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        snprintf(err, errlen, "%s: cannot read", path);
        return -1;
    }
    buf = malloc((size_t)n + 1U);
    if (buf == NULL || fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        fclose(f);
        snprintf(err, errlen, "%s: cannot read", path);
        return -1;
    }
    fclose(f);
    buf[n] = '\0';
    rc = bvhr_parse(buf, (size_t)n, b, err, errlen);
    free(buf);
    return rc;
}

/* 3x3 rotation about one axis, degrees. */
static void rot_axis(int axis, double deg, double r[3][3])
{
    double a = deg * 3.14159265358979323846 / 180.0;
    double c = cos(a);
    double s = sin(a);
    memset(r, 0, sizeof(double) * 9U);
    if (axis == 0) {
        r[0][0] = 1.0; r[1][1] = c; r[1][2] = -s; r[2][1] = s; r[2][2] = c;
    } else if (axis == 1) {
        r[1][1] = 1.0; r[0][0] = c; r[0][2] = s; r[2][0] = -s; r[2][2] = c;
    } else {
        r[2][2] = 1.0; r[0][0] = c; r[0][1] = -s; r[1][0] = s; r[1][1] = c;
    }
}

static void mat_mul(const double a[3][3], const double b[3][3], double o[3][3])
{
    int i;
    int j;
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            o[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
}

void bvhr_positions(const bvhr_t *b, long f, double *out)
{
    bvhr_pose(b, f, out, NULL);
}

void bvhr_pose(const bvhr_t *b, long f, double *out, double *rot_out)
{
    double rot[BVHR_MAX_JOINTS][3][3];
    int i;
    int k;
    const double *mo;
    if (f < 0) {
        f = 0;
    }
    if (f >= b->n_frames) {
        f = b->n_frames - 1;
    }
    mo = b->motion + f * b->n_channels;
    for (i = 0; i < b->n_joints; i++) {
        const bvhr_joint_t *j = &b->joint[i];
        double local[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
        double t[3];
        double tmp[3][3];
        t[0] = j->offset[0];
        t[1] = j->offset[1];
        t[2] = j->offset[2];
        for (k = 0; k < j->n_channels; k++) {
            int ch = j->channel[k];
            double v = mo[j->first_channel + k];
            if (ch <= BVHR_ZPOS) {
                t[ch] = j->offset[ch] + v;
            } else {
                double r[3][3];
                rot_axis(ch - BVHR_XROT, v, r);
                mat_mul(local, r, tmp);
                memcpy(local, tmp, sizeof tmp);
            }
        }
        if (j->parent < 0) {
            memcpy(rot[i], local, sizeof local);
            out[i * 3] = t[0];
            out[i * 3 + 1] = t[1];
            out[i * 3 + 2] = t[2];
        } else {
            const double (*pr)[3] = rot[j->parent];
            int a;
            for (a = 0; a < 3; a++) {
                out[i * 3 + a] = out[j->parent * 3 + a] + pr[a][0] * t[0] + pr[a][1] * t[1] + pr[a][2] * t[2];
            }
            mat_mul(rot[j->parent], local, rot[i]);
        }
    }
    if (rot_out != NULL) {
        memcpy(rot_out, rot, sizeof(double) * 9U * (size_t)b->n_joints);
    }
}
