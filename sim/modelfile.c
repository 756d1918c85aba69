/*
 * modelfile.c - the plain-text skeleton model format of docs/model-format.md:
 * a line-numbered, bounded parser (every error is "line N: reason"), the
 * matching writer, and model_load_any (built-in name first, else a file).
 */
#include "modelfile.h"
#include "errfmt.h"
#include "rec.h"

#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#define MF_LINE_MAX 1024          /* longest line accepted */
#define MF_TOK_MAX 48             /* most tokens on a line */
#define MF_FILE_MAX ((size_t)1 << 20) /* a model file is small: 1 MiB cap */

static const double MF_PI = 3.14159265358979323846;

static const char *const mf_roles[] = {"trunk", "neck", "head", "forelimb",
                                       "hindlimb", "tail", "other"};

/* Parser state across lines. */
typedef struct {
    sk_model_t *m;
    int have_model, have_body, have_height;
    long line;
    char *err;
    size_t errlen;
} mf_state_t;

/* A name: 1..SK_NAME_LEN-1 characters of [A-Za-z0-9_.:-]. 0 ok, -1 error. */
static int mf_name(mf_state_t *st, const char *tok, const char *what, char *dst)
{
    size_t n = strlen(tok), i;
    if (n >= SK_NAME_LEN) {
        sim_err(st->err, st->errlen, "line %ld: %s name too long (%zu characters, at most %u)",
               st->line, what, n, (unsigned)(SK_NAME_LEN - 1U));
        return -1;
    }
    for (i = 0; i < n; i++) {
        unsigned char ch = (unsigned char)tok[i];
        if (!(isalnum(ch) || ch == '_' || ch == '.' || ch == '-' || ch == ':')) {
            sim_err(st->err, st->errlen, "line %ld: bad character in %s name '%s'", st->line,
                   what, tok);
            return -1;
        }
    }
    if (n == 0 || strcmp(tok, "-") == 0) {
        sim_err(st->err, st->errlen, "line %ld: missing %s name", st->line, what);
        return -1;
    }
    memcpy(dst, tok, n + 1);
    return 0;
}

/* A finite number. 0 ok, -1 error. */
static int mf_num(mf_state_t *st, char **tok, int ntok, int i, const char *what, double *v)
{
    char *end;
    if (i >= ntok) {
        sim_err(st->err, st->errlen, "line %ld: missing number for '%s'", st->line, what);
        return -1;
    }
    *v = strtod(tok[i], &end);
    if (end == tok[i] || *end != '\0') {
        sim_err(st->err, st->errlen, "line %ld: '%s' is not a number (for '%s')", st->line,
               tok[i], what);
        return -1;
    }
    if (!isfinite(*v) || fabs(*v) > 1e6) {
        sim_err(st->err, st->errlen, "line %ld: '%s' is not a finite number in range (for '%s')",
               st->line, tok[i], what);
        return -1;
    }
    return 0;
}

static int mf_vec(mf_state_t *st, char **tok, int ntok, int i, const char *what, sk_vec3_t *v)
{
    double a, b, c;
    if (mf_num(st, tok, ntok, i, what, &a) != 0 || mf_num(st, tok, ntok, i + 1, what, &b) != 0 ||
        mf_num(st, tok, ntok, i + 2, what, &c) != 0) {
        return -1;
    }
    v->x = (float)a;
    v->y = (float)b;
    v->z = (float)c;
    return 0;
}

static int mf_segment(mf_state_t *st, char **tok, int ntok)
{
    sk_model_t *m = st->m;
    sk_segment_t *s;
    int i, have_parent = 0, have_offset = 0, have_end = 0, have_radius = 0;
    int32_t idx;
    if (m->n_segments >= SK_MAX_SEGMENTS) {
        sim_err(st->err, st->errlen, "line %ld: more than %u segments", st->line,
               (unsigned)SK_MAX_SEGMENTS);
        return -1;
    }
    s = &m->seg[m->n_segments];
    memset(s, 0, sizeof *s);
    s->role = (uint8_t)SK_ROLE_OTHER;
    s->lim_lo_rad = sk_vec3(-SK_LIMIT_FREE_RAD, -SK_LIMIT_FREE_RAD, -SK_LIMIT_FREE_RAD);
    s->lim_hi_rad = sk_vec3(SK_LIMIT_FREE_RAD, SK_LIMIT_FREE_RAD, SK_LIMIT_FREE_RAD);
    if (ntok < 2) {
        sim_err(st->err, st->errlen, "line %ld: missing segment name", st->line);
        return -1;
    }
    if (mf_name(st, tok[1], "segment", s->name) != 0) {
        return -1;
    }
    if (sk_model_find_segment(m, s->name) >= 0) {
        sim_err(st->err, st->errlen, "line %ld: duplicate segment '%s'", st->line, s->name);
        return -1;
    }
    for (i = 2; i < ntok;) {
        const char *k = tok[i];
        if (strcmp(k, "parent") == 0) {
            if (i + 1 >= ntok) {
                sim_err(st->err, st->errlen, "line %ld: missing parent name", st->line);
                return -1;
            }
            if (strcmp(tok[i + 1], "-") == 0) {
                s->parent = -1;
            } else {
                idx = sk_model_find_segment(m, tok[i + 1]);
                if (idx < 0) {
                    sim_err(st->err, st->errlen,
                           "line %ld: unknown parent '%.*s' (a parent must be defined before "
                           "its children)",
                           st->line, (int)SK_NAME_LEN, tok[i + 1]);
                    return -1;
                }
                s->parent = idx;
            }
            have_parent = 1;
            i += 2;
        } else if (strcmp(k, "offset") == 0) {
            if (mf_vec(st, tok, ntok, i + 1, "offset", &s->offset_m) != 0) {
                return -1;
            }
            have_offset = 1;
            i += 4;
        } else if (strcmp(k, "end") == 0) {
            if (mf_vec(st, tok, ntok, i + 1, "end", &s->end_m) != 0) {
                return -1;
            }
            have_end = 1;
            i += 4;
        } else if (strcmp(k, "radius") == 0) {
            double r;
            if (mf_num(st, tok, ntok, i + 1, "radius", &r) != 0) {
                return -1;
            }
            if (!(r > 0.0 && r < 10.0)) {
                sim_err(st->err, st->errlen, "line %ld: radius must be in (0, 10) m", st->line);
                return -1;
            }
            s->radius_m = (float)r;
            have_radius = 1;
            i += 2;
        } else if (strcmp(k, "limits") == 0) {
            double v[6];
            int a;
            for (a = 0; a < 6; a++) {
                if (mf_num(st, tok, ntok, i + 1 + a, "limits", &v[a]) != 0) {
                    return -1;
                }
                if (fabs(v[a]) > 360.0) {
                    sim_err(st->err, st->errlen, "line %ld: limit %g outside [-360, 360] degrees",
                           st->line, v[a]);
                    return -1;
                }
            }
            for (a = 0; a < 3; a++) {
                if (v[a] > v[a + 3]) {
                    sim_err(st->err, st->errlen, "line %ld: limits: low %g above high %g",
                           st->line, v[a], v[a + 3]);
                    return -1;
                }
            }
            s->lim_lo_rad = sk_vec3((float)(v[0] * MF_PI / 180.0), (float)(v[1] * MF_PI / 180.0),
                                    (float)(v[2] * MF_PI / 180.0));
            s->lim_hi_rad = sk_vec3((float)(v[3] * MF_PI / 180.0), (float)(v[4] * MF_PI / 180.0),
                                    (float)(v[5] * MF_PI / 180.0));
            i += 7;
        } else if (strcmp(k, "role") == 0) {
            int r, found = -1;
            if (i + 1 >= ntok) {
                sim_err(st->err, st->errlen, "line %ld: missing role", st->line);
                return -1;
            }
            for (r = 0; r < (int)(sizeof mf_roles / sizeof mf_roles[0]); r++) {
                if (strcmp(tok[i + 1], mf_roles[r]) == 0) {
                    found = r;
                }
            }
            if (found < 0) {
                sim_err(st->err, st->errlen,
                       "line %ld: unknown role '%.*s' (trunk neck head forelimb hindlimb tail "
                       "other)",
                       st->line, 32, tok[i + 1]);
                return -1;
            }
            s->role = (uint8_t)found;
            i += 2;
        } else if (strcmp(k, "side") == 0) {
            if (i + 1 >= ntok) {
                sim_err(st->err, st->errlen, "line %ld: missing side", st->line);
                return -1;
            }
            if (strcmp(tok[i + 1], "left") == 0) {
                s->side = 1;
            } else if (strcmp(tok[i + 1], "right") == 0) {
                s->side = -1;
            } else if (strcmp(tok[i + 1], "mid") == 0) {
                s->side = 0;
            } else {
                sim_err(st->err, st->errlen, "line %ld: side must be left, right or mid",
                       st->line);
                return -1;
            }
            i += 2;
        } else if (strcmp(k, "level") == 0) {
            double lv;
            if (mf_num(st, tok, ntok, i + 1, "level", &lv) != 0) {
                return -1;
            }
            if (!(lv >= 0.0 && lv <= 3.0) || lv != floor(lv)) {
                sim_err(st->err, st->errlen, "line %ld: level must be 0, 1, 2 or 3", st->line);
                return -1;
            }
            s->limb_level = (uint8_t)lv;
            i += 2;
        } else {
            sim_err(st->err, st->errlen, "line %ld: unknown segment field '%.*s'", st->line, 32,
                   k);
            return -1;
        }
    }
    if (!have_parent || !have_offset || !have_end || !have_radius) {
        sim_err(st->err, st->errlen, "line %ld: segment '%s' needs %s", st->line, s->name,
               !have_parent ? "parent" : !have_offset ? "offset X Y Z"
                                       : !have_end    ? "end X Y Z"
                                                      : "radius R");
        return -1;
    }
    if (m->n_segments == 0 && s->parent != -1) {
        sim_err(st->err, st->errlen, "line %ld: the first segment is the root: 'parent -'",
               st->line);
        return -1;
    }
    if (m->n_segments > 0 && s->parent < 0) {
        sim_err(st->err, st->errlen, "line %ld: only the first segment may have 'parent -'",
               st->line);
        return -1;
    }
    m->n_segments++;
    return 0;
}

static int mf_joint(mf_state_t *st, char **tok, int ntok)
{
    sk_model_t *m = st->m;
    sk_joint_t *j;
    int32_t seg;
    if (m->n_joints >= SK_MAX_JOINTS) {
        sim_err(st->err, st->errlen, "line %ld: more than %u joints", st->line,
               (unsigned)SK_MAX_JOINTS);
        return -1;
    }
    if (ntok != 6) {
        sim_err(st->err, st->errlen, "line %ld: expected 'joint NAME SEGMENT X Y Z'", st->line);
        return -1;
    }
    j = &m->joint[m->n_joints];
    memset(j, 0, sizeof *j);
    if (mf_name(st, tok[1], "joint", j->name) != 0) {
        return -1;
    }
    if (sk_model_find_joint(m, j->name) >= 0) {
        sim_err(st->err, st->errlen, "line %ld: duplicate joint '%s'", st->line, j->name);
        return -1;
    }
    seg = sk_model_find_segment(m, tok[2]);
    if (seg < 0) {
        sim_err(st->err, st->errlen, "line %ld: joint '%s' on unknown segment '%.*s'", st->line,
               j->name, (int)SK_NAME_LEN, tok[2]);
        return -1;
    }
    j->segment = seg;
    if (mf_vec(st, tok, ntok, 3, "joint position", &j->local_m) != 0) {
        return -1;
    }
    m->n_joints++;
    return 0;
}

static int mf_line(mf_state_t *st, char *line)
{
    char *tok[MF_TOK_MAX];
    int ntok = 0;
    char *p = line, *hash;
    sk_model_t *m = st->m;
    hash = strchr(line, '#');
    if (hash != NULL) {
        *hash = '\0';
    }
    for (;;) {
        while (*p == ' ' || *p == '\t') {
            p++;
        }
        if (*p == '\0') {
            break;
        }
        if (ntok >= MF_TOK_MAX) {
            sim_err(st->err, st->errlen, "line %ld: too many fields", st->line);
            return -1;
        }
        tok[ntok++] = p;
        while (*p != '\0' && *p != ' ' && *p != '\t') {
            p++;
        }
        if (*p != '\0') {
            *p++ = '\0';
        }
    }
    if (ntok == 0) {
        return 0;
    }
    if (strcmp(tok[0], "model") == 0) {
        if (st->have_model) {
            sim_err(st->err, st->errlen, "line %ld: 'model' given twice", st->line);
            return -1;
        }
        if (ntok != 2) {
            sim_err(st->err, st->errlen, "line %ld: expected 'model NAME'", st->line);
            return -1;
        }
        if (mf_name(st, tok[1], "model", m->name) != 0) {
            return -1;
        }
        st->have_model = 1;
        return 0;
    }
    if (strcmp(tok[0], "body") == 0) {
        if (ntok != 2) {
            sim_err(st->err, st->errlen, "line %ld: expected 'body quadruped|biped'", st->line);
            return -1;
        }
        if (strcmp(tok[1], "quadruped") == 0) {
            m->body = (uint32_t)SK_BODY_QUADRUPED;
        } else if (strcmp(tok[1], "biped") == 0) {
            m->body = (uint32_t)SK_BODY_BIPED;
        } else {
            sim_err(st->err, st->errlen, "line %ld: body must be quadruped or biped", st->line);
            return -1;
        }
        st->have_body = 1;
        return 0;
    }
    if (strcmp(tok[0], "height") == 0) {
        double h;
        if (ntok != 2) {
            sim_err(st->err, st->errlen, "line %ld: expected 'height METRES'", st->line);
            return -1;
        }
        if (mf_num(st, tok, ntok, 1, "height", &h) != 0) {
            return -1;
        }
        if (!(h > 0.001 && h < 100.0)) {
            sim_err(st->err, st->errlen, "line %ld: height must be in (0.001, 100) m", st->line);
            return -1;
        }
        m->height_m = (float)h;
        st->have_height = 1;
        return 0;
    }
    if (strcmp(tok[0], "segment") == 0) {
        return mf_segment(st, tok, ntok);
    }
    if (strcmp(tok[0], "joint") == 0) {
        return mf_joint(st, tok, ntok);
    }
    sim_err(st->err, st->errlen, "line %ld: unknown keyword '%.*s' (model body height segment "
                                "joint)",
           st->line, 32, tok[0]);
    return -1;
}

/* No joint lines: one joint at each segment base, one at the end of each leaf. */
static void mf_default_joints(sk_model_t *m)
{
    uint32_t i, k;
    m->n_joints = 0;
    for (i = 0; i < m->n_segments && m->n_joints < SK_MAX_JOINTS; i++) {
        sk_joint_t *j = &m->joint[m->n_joints++];
        memcpy(j->name, m->seg[i].name, sizeof j->name);
        j->name[sizeof j->name - 1] = '\0';
        j->segment = (int32_t)i;
        j->local_m = sk_vec3(0.0f, 0.0f, 0.0f);
    }
    for (i = 0; i < m->n_segments && m->n_joints < SK_MAX_JOINTS; i++) {
        int leaf = 1;
        char nm[SK_NAME_LEN + 8];
        for (k = i + 1; k < m->n_segments; k++) {
            if (m->seg[k].parent == (int32_t)i) {
                leaf = 0;
            }
        }
        if (!leaf) {
            continue;
        }
        snprintf(nm, sizeof nm, "%s_end", m->seg[i].name);
        if (strlen(nm) >= SK_NAME_LEN || sk_model_find_joint(m, nm) >= 0) {
            continue;
        }
        {
            sk_joint_t *j = &m->joint[m->n_joints++];
            memcpy(j->name, nm, strlen(nm) + 1);
            j->segment = (int32_t)i;
            j->local_m = m->seg[i].end_m;
        }
    }
}

int modelfile_parse(const char *text, size_t len, sk_model_t *out, char *err, size_t errlen)
{
    mf_state_t st;
    size_t pos = 0;
    sk_model_t *m;
    char line[MF_LINE_MAX + 1];
    sk_status_t vs;
    if (out == NULL || (text == NULL && len > 0)) {
        sim_err(err, errlen, "line 0: bad arguments");
        return -1;
    }
    if (len > MF_FILE_MAX) {
        sim_err(err, errlen, "line 0: model text too large (%zu bytes)", len);
        return -1;
    }
    m = (sk_model_t *)calloc(1, sizeof *m);
    if (m == NULL) {
        sim_err(err, errlen, "line 0: out of memory");
        return -1;
    }
    memset(&st, 0, sizeof st);
    st.m = m;
    st.err = err;
    st.errlen = errlen;
    while (pos < len) {
        size_t a = pos, n;
        while (pos < len && text[pos] != '\n') {
            pos++;
        }
        n = pos - a;
        if (pos < len) {
            pos++; /* the LF */
        }
        if (n > 0 && text[a + n - 1] == '\r') {
            n--;
        }
        st.line++;
        if (n > MF_LINE_MAX) {
            sim_err(err, errlen, "line %ld: line too long (more than %d characters)", st.line,
                   MF_LINE_MAX);
            free(m);
            return -1;
        }
        memcpy(line, text + a, n);
        line[n] = '\0';
        {
            size_t i;
            for (i = 0; i < n; i++) {
                unsigned char ch = (unsigned char)line[i];
                if ((ch < 0x20 && ch != '\t') || ch >= 0x7f) {
                    /* Comments may hold UTF-8 (author names, citations). */
                    char *hash = memchr(line, '#', n);
                    if (hash != NULL && (size_t)(hash - line) < i && ch >= 0x80) {
                        continue;
                    }
                    sim_err(err, errlen, "line %ld: unexpected byte 0x%02x", st.line, ch);
                    free(m);
                    return -1;
                }
            }
        }
        if (mf_line(&st, line) != 0) {
            free(m);
            return -1;
        }
    }
    if (!st.have_model || !st.have_body || !st.have_height || m->n_segments == 0) {
        sim_err(err, errlen, "line %ld: incomplete model: missing %s", st.line,
               !st.have_model ? "'model NAME'" : !st.have_body ? "'body quadruped|biped'"
                                             : !st.have_height ? "'height METRES'"
                                                               : "segments");
        free(m);
        return -1;
    }
    if (m->n_joints == 0) {
        mf_default_joints(m);
    }
    vs = sk_model_validate(m);
    if (vs != SK_OK) {
        sim_err(err, errlen, "line %ld: model does not validate (%s)", st.line, sk_status_str(vs));
        free(m);
        return -1;
    }
    *out = *m;
    free(m);
    return 0;
}

int modelfile_load(const char *path, sk_model_t *out, char *err, size_t errlen)
{
    unsigned char *buf = NULL;
    size_t len = 0;
    int rc;
    char e2[200];
    if (rec_slurp(path, &buf, &len, e2, sizeof e2) != 0) {
        sim_err(err, errlen, "%s: %s", path != NULL ? path : "(null)", e2);
        return -1;
    }
    rc = modelfile_parse((const char *)buf, len, out, err, errlen);
    free(buf);
    return rc;
}

/* Shortest decimal that reads back to the same float. */
static void mf_fmt(char *dst, size_t n, double v)
{
    int prec;
    for (prec = 6; prec <= 9; prec++) {
        snprintf(dst, n, "%.*g", prec, v);
        if ((float)strtod(dst, NULL) == (float)v) {
            return;
        }
    }
}

static void mf_put(FILE *f, double v)
{
    char b[40];
    mf_fmt(b, sizeof b, v);
    fprintf(f, " %s", b);
}

/* Degrees that map back to the same float radians through the parser. */
static void mf_put_deg(FILE *f, float rad)
{
    char b[40];
    int prec;
    double deg = (double)rad * 180.0 / MF_PI;
    for (prec = 6; prec <= 17; prec++) {
        snprintf(b, sizeof b, "%.*g", prec, deg);
        if ((float)(strtod(b, NULL) * MF_PI / 180.0) == rad) {
            break;
        }
    }
    fprintf(f, " %s", b);
}

/* The lowest z of the rest pose's joints and bone ends. */
static int rest_floor(const sk_model_t *m, float *z_out)
{
    static sk_pose_t pose;
    static sk_frames_t fr;
    static sk_vec3_t joints[SK_MAX_JOINTS];
    float z = 1.0e30f;
    uint32_t i;
    sk_pose_rest(m, &pose);
    if (sk_fk(m, &pose, &fr) != SK_OK || sk_fk_joints(m, &fr, joints) != SK_OK) {
        return -1;
    }
    for (i = 0; i < m->n_joints; i++) {
        z = joints[i].z < z ? joints[i].z : z;
    }
    for (i = 0; i < m->n_segments; i++) {
        sk_vec3_t e = sk_frames_point(&fr, i, m->seg[i].end_m);
        z = e.z < z ? e.z : z;
    }
    *z_out = z;
    return 0;
}

int model_scale_roles(sk_model_t *out, const float factor[SK_ROLE_OTHER + 1], char *err, size_t errlen)
{
    static sk_model_t work; /* out changes only when the whole scaling succeeds */
    sk_model_t *m = &work;
    float f[SK_MAX_SEGMENTS];
    float z0;
    float z1;
    uint32_t i;
    for (i = 0; i <= (uint32_t)SK_ROLE_OTHER; i++) {
        if (!(factor[i] > 0.2f && factor[i] < 5.0f)) {
            sim_err(err, errlen, "scale factor %u out of range (0.2, 5): %g", (unsigned)i, (double)factor[i]);
            return -1;
        }
    }
    if (sk_model_validate(out) != SK_OK || rest_floor(out, &z0) != 0) {
        sim_err(err, errlen, "the model does not validate");
        return -1;
    }
    *m = *out;
    for (i = 0; i < m->n_segments; i++) {
        f[i] = factor[m->seg[i].role <= (uint8_t)SK_ROLE_OTHER ? m->seg[i].role : (uint32_t)SK_ROLE_OTHER];
    }
    for (i = 0; i < m->n_segments; i++) {
        m->seg[i].end_m = sk_vec3_scale(m->seg[i].end_m, f[i]);
        if (m->seg[i].parent >= 0) {
            m->seg[i].offset_m = sk_vec3_scale(m->seg[i].offset_m, f[m->seg[i].parent]);
        }
    }
    for (i = 0; i < m->n_joints; i++) {
        m->joint[i].local_m = sk_vec3_scale(m->joint[i].local_m, f[m->joint[i].segment]);
    }
    if (rest_floor(m, &z1) != 0) {
        sim_err(err, errlen, "the scaled model does not validate");
        return -1;
    }
    m->seg[0].offset_m.z += z0 - z1;
    if (sk_model_validate(m) != SK_OK) {
        sim_err(err, errlen, "the scaled model does not validate");
        return -1;
    }
    *out = *m;
    return 0;
}

int modelfile_write(const char *path, const sk_model_t *m, char *err, size_t errlen)
{
    FILE *f;
    uint32_t i;
    sk_status_t vs;
    if (path == NULL || m == NULL) {
        sim_err(err, errlen, "bad arguments");
        return -1;
    }
    vs = sk_model_validate(m);
    if (vs != SK_OK) {
        sim_err(err, errlen, "model does not validate (%s)", sk_status_str(vs));
        return -1;
    }
    f = fopen(path, "wb");
    if (f == NULL) {
        sim_err(err, errlen, "cannot create %s", path);
        return -1;
    }
    fprintf(f, "# skeltrack model file (docs/model-format.md). Metres; limits in degrees.\n");
    fprintf(f, "model %s\n", m->name);
    fprintf(f, "body %s\n", m->body == (uint32_t)SK_BODY_QUADRUPED ? "quadruped" : "biped");
    fputs("height", f);
    mf_put(f, (double)m->height_m);
    fputs("\n\n", f);
    for (i = 0; i < m->n_segments; i++) {
        const sk_segment_t *s = &m->seg[i];
        fprintf(f, "segment %s parent %s offset", s->name,
                s->parent < 0 ? "-" : m->seg[s->parent].name);
        mf_put(f, (double)s->offset_m.x);
        mf_put(f, (double)s->offset_m.y);
        mf_put(f, (double)s->offset_m.z);
        fputs(" end", f);
        mf_put(f, (double)s->end_m.x);
        mf_put(f, (double)s->end_m.y);
        mf_put(f, (double)s->end_m.z);
        fputs(" radius", f);
        mf_put(f, (double)s->radius_m);
        fputs(" limits", f);
        mf_put_deg(f, s->lim_lo_rad.x);
        mf_put_deg(f, s->lim_lo_rad.y);
        mf_put_deg(f, s->lim_lo_rad.z);
        mf_put_deg(f, s->lim_hi_rad.x);
        mf_put_deg(f, s->lim_hi_rad.y);
        mf_put_deg(f, s->lim_hi_rad.z);
        fprintf(f, " role %s side %s level %u\n",
                s->role < (uint8_t)(sizeof mf_roles / sizeof mf_roles[0]) ? mf_roles[s->role]
                                                                          : "other",
                s->side > 0 ? "left" : s->side < 0 ? "right" : "mid", (unsigned)s->limb_level);
    }
    fputc('\n', f);
    for (i = 0; i < m->n_joints; i++) {
        const sk_joint_t *j = &m->joint[i];
        fprintf(f, "joint %s %s", j->name, m->seg[j->segment].name);
        mf_put(f, (double)j->local_m.x);
        mf_put(f, (double)j->local_m.y);
        mf_put(f, (double)j->local_m.z);
        fputc('\n', f);
    }
    return sim_close_written(f, path, err, errlen);
}

int model_load_any(const char *name_or_path, sk_model_t *out, char *err, size_t errlen)
{
    const sk_model_t *b;
    if (name_or_path == NULL || out == NULL) {
        sim_err(err, errlen, "bad arguments");
        return -1;
    }
    b = sk_model_builtin(name_or_path);
    if (b != NULL) {
        *out = *b;
        return 0;
    }
    return modelfile_load(name_or_path, out, err, errlen);
}
