/*
 * c3d.c - C3D motion-capture files: reader and writer (docs/formats-c3d.md).
 *
 * Written from the public C3D specification (C3D.org user guide): a 512-byte
 * header block, a parameter section of groups and parameters, and a data
 * section of frames, each holding every 3-D point (x, y, z, residual word)
 * followed by the frame's analog samples. The reader handles the three
 * processor types (Intel, DEC with VAX F-floats, MIPS big-endian), integer
 * and float storage, and the quirks of the real files in ../shared/data
 * (labels split over LABELS/LABELS2..., missing description-length bytes,
 * header frame ranges that disagree with POINT:FRAMES, >65535 frames,
 * subject prefixes, model-output points, unlabeled duplicates). Every read
 * from the input is bounds-checked, every loop is bounded by the input size
 * and sizes are capped before anything is allocated, so corrupt input gives
 * -1 with a reason, never a crash. The writer emits Intel float C3D that
 * this reader (and the common third-party readers) read back losslessly.
 */
#include "errfmt.h"
#include "rec.h"

#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define C3D_BLOCK 512U
#define C3D_MAX_POINTS 65535
#define C3D_MAX_XYZ_BYTES ((double)((size_t)1 << 31)) /* frames*points*3*4 cap */
#define C3D_MAX_PARAMS 20000                            /* parameter records kept */
#define C3D_STR_MAX 256                                 /* C3D strings are <= 255 wide */
#define C3D_MAX_LIST_PARAMS 300                         /* LABELS, LABELS2 .. LABELS299 */

enum { PROC_INTEL = 84, PROC_DEC = 85, PROC_MIPS = 86 };

/* ---- byte access ------------------------------------------------------ */

typedef struct {
    const unsigned char *b;
    size_t len;
    int proc;
} c3d_in_t;

/* Callers check off + 2 <= len (or off + 4) before calling these. */
static unsigned rd_u16(const c3d_in_t *in, size_t off)
{
    const unsigned char *p = in->b + off;
    if (in->proc == PROC_MIPS) {
        return ((unsigned)p[0] << 8) | (unsigned)p[1];
    }
    return ((unsigned)p[1] << 8) | (unsigned)p[0];
}

static int rd_i16(const c3d_in_t *in, size_t off)
{
    unsigned u = rd_u16(in, off);
    return u >= 0x8000U ? (int)u - 0x10000 : (int)u;
}

static float bits_to_float(uint32_t u)
{
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static float rd_f32(const c3d_in_t *in, size_t off)
{
    const unsigned char *p = in->b + off;
    uint32_t u;
    if (in->proc == PROC_MIPS) {
        u = ((uint32_t)p[0] << 24) | ((uint32_t)p[1] << 16) | ((uint32_t)p[2] << 8) | (uint32_t)p[3];
        return bits_to_float(u);
    }
    if (in->proc == PROC_DEC) {
        /* VAX F-float: two little-endian 16-bit words, most significant word
         * first, exponent bias 128 instead of 127 with the hidden bit at 0.5:
         * swapping the words gives an IEEE pattern 4 times the value. */
        u = ((uint32_t)p[1] << 24) | ((uint32_t)p[0] << 16) | ((uint32_t)p[3] << 8) | (uint32_t)p[2];
        if (((u >> 23) & 0xFFU) == 0U) {
            return 0.0f; /* VAX zero (or reserved operand) */
        }
        return bits_to_float(u) / 4.0f;
    }
    u = ((uint32_t)p[3] << 24) | ((uint32_t)p[2] << 16) | ((uint32_t)p[1] << 8) | (uint32_t)p[0];
    return bits_to_float(u);
}

/* ---- parameter section ------------------------------------------------ */

typedef struct {
    int gid;             /* group id (positive) */
    char name[32];       /* parameter name, upper-cased, truncated */
    int type;            /* -1 char, 1 byte, 2 int16, 4 float */
    int nd;
    int dims[7];
    size_t data;         /* offset of the data in the buffer */
    size_t count;        /* number of elements (product of dims) */
} c3d_param_t;

typedef struct {
    char group_name[129][32]; /* by group id 1..128 (id -128 is legal in a byte) */
    c3d_param_t *p;
    int n;
} c3d_params_t;

static void copy_upper(char *dst, size_t dstlen, const unsigned char *src, size_t n)
{
    size_t i;
    if (n >= dstlen) {
        n = dstlen - 1U;
    }
    for (i = 0; i < n; i++) {
        dst[i] = (char)toupper(src[i]);
    }
    dst[n] = '\0';
}

/*
 * Walk the records from start to end. Each record is located through the
 * previous record's offset word, never through the description bytes, which
 * is what makes the OptiTrack files without a description length readable.
 * Returns 0, or -1 when out of memory.
 */
static int params_parse(const c3d_in_t *in, size_t start, size_t end, c3d_params_t *ps)
{
    size_t p = start;
    int cap = 0;
    memset(ps->group_name, 0, sizeof ps->group_name);
    ps->p = NULL;
    ps->n = 0;
    while (p + 2U <= end) {
        int nl = (signed char)in->b[p];
        int gid = (signed char)in->b[p + 1U];
        size_t n, q, rec_end;
        int off;
        if (nl == 0) {
            break; /* end of the parameter section */
        }
        n = (size_t)(nl < 0 ? -nl : nl);
        q = p + 2U + n;
        if (q + 2U > end) {
            break;
        }
        off = rd_i16(in, q);
        if (off < 0) {
            break;
        }
        rec_end = (off == 0 || q + (size_t)off > end) ? end : q + (size_t)off;
        if (gid < 0) {
            copy_upper(ps->group_name[-gid], sizeof ps->group_name[0], in->b + p + 2U, n);
        } else if (gid > 0 && q + 4U <= rec_end) {
            c3d_param_t pr;
            int type = (signed char)in->b[q + 2U];
            int nd = in->b[q + 3U];
            int i;
            size_t count = 1;
            memset(&pr, 0, sizeof pr);
            if ((type == -1 || type == 1 || type == 2 || type == 4) && nd <= 7 &&
                q + 4U + (size_t)nd <= rec_end) {
                for (i = 0; i < nd; i++) {
                    pr.dims[i] = in->b[q + 4U + (size_t)i];
                    count *= (size_t)pr.dims[i]; /* <= 255^7 fits size_t on 64-bit; capped below */
                    if (count > in->len) {
                        break;
                    }
                }
                pr.data = q + 4U + (size_t)nd;
                if (count <= in->len && count * (size_t)(type < 0 ? 1 : type) <= rec_end - pr.data) {
                    pr.gid = gid;
                    copy_upper(pr.name, sizeof pr.name, in->b + p + 2U, n);
                    pr.type = type;
                    pr.nd = nd;
                    pr.count = count;
                    if (ps->n >= C3D_MAX_PARAMS) {
                        break;
                    }
                    if (ps->n == cap) {
                        int nc = cap == 0 ? 64 : cap * 2;
                        c3d_param_t *np = (c3d_param_t *)realloc(ps->p, (size_t)nc * sizeof *np);
                        if (np == NULL) {
                            return -1;
                        }
                        ps->p = np;
                        cap = nc;
                    }
                    ps->p[ps->n++] = pr;
                }
            }
        }
        if (off == 0) {
            break;
        }
        p = q + (size_t)off; /* strictly increases: off >= 1 */
    }
    return 0;
}

static const c3d_param_t *param_find(const c3d_params_t *ps, const char *group, const char *name)
{
    int i;
    for (i = 0; i < ps->n; i++) {
        const c3d_param_t *pr = &ps->p[i];
        if (strcmp(pr->name, name) == 0 && strcmp(ps->group_name[pr->gid], group) == 0) {
            return pr;
        }
    }
    return NULL;
}

/* Element idx of a numeric parameter as double. 0 / -1 (absent, char, out of range). */
static int param_num(const c3d_in_t *in, const c3d_param_t *pr, size_t idx, double *out)
{
    if (pr == NULL || idx >= pr->count) {
        return -1;
    }
    switch (pr->type) {
    case 1:
        *out = (double)in->b[pr->data + idx];
        return 0;
    case 2:
        *out = (double)rd_i16(in, pr->data + 2U * idx);
        return 0;
    case 4:
        *out = (double)rd_f32(in, pr->data + 4U * idx);
        return isfinite(*out) ? 0 : -1;
    default:
        return -1;
    }
}

/* Element idx of an int16 parameter read as unsigned 16 bits (counts that
 * writers store past 32767). */
static int param_u16(const c3d_in_t *in, const c3d_param_t *pr, size_t idx, long *out)
{
    double d;
    if (pr == NULL || idx >= pr->count) {
        return -1;
    }
    if (pr->type == 2) {
        *out = (long)rd_u16(in, pr->data + 2U * idx);
        return 0;
    }
    if (param_num(in, pr, idx, &d) != 0 || !(d >= 0.0) || !(d < 2147483647.0)) {
        return -1;
    }
    *out = (long)d;
    return 0;
}

/* Number of strings in a char parameter and their width. */
static size_t param_nstr(const c3d_param_t *pr, size_t *width)
{
    size_t i, n = 1;
    if (pr == NULL || pr->type != -1 || pr->nd == 0) {
        *width = (pr != NULL && pr->type == -1) ? 1U : 0U;
        return (pr != NULL && pr->type == -1) ? 1U : 0U;
    }
    *width = (size_t)pr->dims[0];
    for (i = 1; i < (size_t)pr->nd; i++) {
        n *= (size_t)pr->dims[i];
    }
    return *width == 0 ? 0U : n;
}

/* String k of a char parameter, trimmed of spaces and NULs on both ends. */
static void param_str(const c3d_in_t *in, const c3d_param_t *pr, size_t k, char *out, size_t outlen)
{
    size_t w, i, a, b, n = param_nstr(pr, &w);
    const unsigned char *s;
    out[0] = '\0';
    if (k >= n || outlen == 0) {
        return;
    }
    s = in->b + pr->data + k * w;
    /* A NUL ends the string (C writers pad with NULs). */
    for (b = 0; b < w && s[b] != '\0'; b++) {
    }
    a = 0;
    while (a < b && isspace(s[a])) {
        a++;
    }
    while (b > a && isspace(s[b - 1U])) {
        b--;
    }
    if (b - a >= outlen) {
        b = a + outlen - 1U;
    }
    for (i = a; i < b; i++) {
        unsigned char c = s[i];
        out[i - a] = (c < 32U || c == 127U) ? '_' : (char)c;
    }
    out[b - a] = '\0';
}

/*
 * The strings of a list parameter and its continuations (NAME, NAME2,
 * NAME3, ...), appended to *list (malloc'ed array of C3D_STR_MAX strings).
 * Returns the number of strings or -1 when out of memory.
 */
static long param_list(const c3d_in_t *in, const c3d_params_t *ps, const char *group,
                       const char *name, char (**list)[C3D_STR_MAX], long max_items)
{
    long n = 0, cap = 0;
    int part;
    *list = NULL;
    for (part = 1; part < C3D_MAX_LIST_PARAMS; part++) {
        char pname[40];
        const c3d_param_t *pr;
        size_t w, k, ns;
        if (part == 1) {
            snprintf(pname, sizeof pname, "%s", name);
        } else {
            snprintf(pname, sizeof pname, "%s%d", name, part);
        }
        pr = param_find(ps, group, pname);
        if (pr == NULL) {
            if (part == 1) {
                continue; /* LABELS2 without LABELS: still look */
            }
            break;
        }
        ns = param_nstr(pr, &w);
        for (k = 0; k < ns && n < max_items; k++) {
            if (n == cap) {
                long nc = cap == 0 ? 64 : cap * 2;
                char(*nl)[C3D_STR_MAX] = realloc(*list, (size_t)nc * sizeof **list);
                if (nl == NULL) {
                    free(*list);
                    *list = NULL;
                    return -1;
                }
                *list = nl;
                cap = nc;
            }
            param_str(in, pr, k, (*list)[n], C3D_STR_MAX);
            n++;
        }
    }
    return n;
}

/* ---- labels and kinds ------------------------------------------------- */

static int ieq(const char *a, const char *b)
{
    while (*a != '\0' && *b != '\0') {
        if (toupper((unsigned char)*a) != toupper((unsigned char)*b)) {
            return 0;
        }
        a++;
        b++;
    }
    return *a == *b;
}

static int iends(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && ieq(s + n - m, suffix);
}

static const char *strip_prefix(const char *s)
{
    const char *c = strchr(s, ':');
    return (c != NULL && c[1] != '\0') ? c + 1 : s;
}

/*
 * Model outputs that Vicon Nexus stores as points without listing them in
 * a POINT:<type> group: Plug-in-Gait "bone" points (segment code + O/A/L/P:
 * origin, anterior, lateral, proximal axis ends), joint centres (LKJC,
 * RHJC...), centre of mass, and the angle/force/moment/power outputs.
 */
static int looks_like_model(const char *s)
{
    static const char *const seg[] = {"PEL", "LFE", "RFE", "LTI", "RTI", "LFO", "RFO",
                                      "LTO", "RTO", "HED", "TRX", "LHU", "RHU", "LRA",
                                      "RRA", "LHN", "RHN", "LCL", "RCL"};
    size_t n = strlen(s), i;
    if (n == 4 && strchr("OALP", s[3]) != NULL) {
        for (i = 0; i < sizeof seg / sizeof seg[0]; i++) {
            if (strncmp(s, seg[i], 3) == 0) {
                return 1;
            }
        }
    }
    if ((n == 4 || n == 5) && s[n - 2] == 'J' && s[n - 1] == 'C') {
        for (i = 0; i + 2U < n; i++) {
            if (!isupper((unsigned char)s[i])) {
                return 0;
            }
        }
        return 1;
    }
    return strncmp(s, "CentreOfMass", 12) == 0 || strncmp(s, "CenterOfMass", 12) == 0 ||
           iends(s, "Angles") || iends(s, "Angle") || iends(s, "Force") ||
           iends(s, "Moment") || iends(s, "Power");
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

/* ---- duplicate unlabeled points --------------------------------------- */

typedef struct {
    uint64_t h;
    int point;
} c3d_hash_t;

static int cmp_hash(const void *a, const void *b)
{
    const c3d_hash_t *x = (const c3d_hash_t *)a, *y = (const c3d_hash_t *)b;
    if (x->h != y->h) {
        return x->h < y->h ? -1 : 1;
    }
    return x->point - y->point;
}

/* FNV-1a over the point's samples, gaps hashed as a fixed word. */
static uint64_t traj_hash(const rec_t *r, int pt, long *n_present)
{
    uint64_t h = 1469598103934665603ULL;
    long f;
    *n_present = 0;
    for (f = 0; f < r->n_frames; f++) {
        const float *v = r->xyz + ((size_t)f * (size_t)r->n_points + (size_t)pt) * 3U;
        unsigned char bytes[12];
        size_t i;
        if (isfinite(v[0])) {
            memcpy(bytes, v, sizeof bytes);
            (*n_present)++;
        } else {
            memset(bytes, 0xA5, sizeof bytes);
        }
        for (i = 0; i < sizeof bytes; i++) {
            h = (h ^ bytes[i]) * 1099511628211ULL;
        }
    }
    return h;
}

static int traj_equal(const rec_t *r, int a, int b)
{
    long f;
    for (f = 0; f < r->n_frames; f++) {
        const float *u = r->xyz + ((size_t)f * (size_t)r->n_points + (size_t)a) * 3U;
        const float *v = r->xyz + ((size_t)f * (size_t)r->n_points + (size_t)b) * 3U;
        int pu = isfinite(u[0]) != 0, pv = isfinite(v[0]) != 0;
        if (pu != pv || (pu && memcmp(u, v, 3U * sizeof(float)) != 0)) {
            return 0;
        }
    }
    return 1;
}

/*
 * Drop unlabeled points that are exact copies (same gaps, same values) of a
 * labeled marker: Vicon keeps such "*n" copies when a trajectory was
 * labeled (HDM05). Compaction is in place; the arrays keep their size.
 */
static int drop_duplicates(rec_t *r)
{
    c3d_hash_t *mk;
    char *drop;
    int n_mk = 0, i, j, n_keep = 0;
    long f;
    if (r->n_points == 0 || r->n_frames == 0) {
        return 0;
    }
    mk = (c3d_hash_t *)malloc((size_t)r->n_points * sizeof *mk);
    drop = (char *)calloc((size_t)r->n_points, 1);
    if (mk == NULL || drop == NULL) {
        free(mk);
        free(drop);
        return -1;
    }
    for (i = 0; i < r->n_points; i++) {
        long np;
        if (r->points[i].kind == REC_MARKER) {
            mk[n_mk].h = traj_hash(r, i, &np);
            mk[n_mk].point = i;
            n_mk++;
        }
    }
    qsort(mk, (size_t)n_mk, sizeof *mk, cmp_hash);
    for (i = 0; i < r->n_points && n_mk > 0; i++) {
        long np;
        c3d_hash_t key;
        int lo = 0, hi = n_mk;
        if (r->points[i].kind != REC_UNLABELED) {
            continue;
        }
        key.h = traj_hash(r, i, &np);
        if (np == 0) {
            continue; /* an empty trajectory duplicates nothing */
        }
        while (lo < hi) { /* first entry with hash >= key.h */
            int mid = lo + (hi - lo) / 2;
            if (mk[mid].h < key.h) {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        for (j = lo; j < n_mk && mk[j].h == key.h; j++) {
            if (traj_equal(r, i, mk[j].point)) {
                drop[i] = 1;
                break;
            }
        }
    }
    for (i = 0; i < r->n_points; i++) {
        if (!drop[i]) {
            n_keep++;
        }
    }
    if (n_keep != r->n_points) {
        size_t old = (size_t)r->n_points;
        for (f = 0; f < r->n_frames; f++) {
            int k = 0;
            for (i = 0; i < r->n_points; i++) {
                if (!drop[i]) {
                    memmove(r->xyz + ((size_t)f * (size_t)n_keep + (size_t)k) * 3U,
                            r->xyz + ((size_t)f * old + (size_t)i) * 3U, 3U * sizeof(float));
                    k++;
                }
            }
        }
        j = 0;
        for (i = 0; i < r->n_points; i++) {
            if (!drop[i]) {
                r->points[j++] = r->points[i];
            }
        }
        r->n_points = n_keep;
    }
    free(mk);
    free(drop);
    return 0;
}

/* ---- labels ----------------------------------------------------------- */

/*
 * Fill r->points from POINT:LABELS... and the model lists. Subject prefixes
 * ("Subject:LABEL") are stripped when one subject is present, or when
 * several are and the stripped labels stay unique; otherwise (two people
 * wearing the same marker set) the full labels are kept so that every label
 * still names one marker.
 */
static int set_labels(const c3d_in_t *in, const c3d_params_t *ps, rec_t *r)
{
    static const char *const model_lists[] = {"ANGLES", "FORCES", "MOMENTS", "POWERS",
                                              "MODELED", "REACTIONS", "SCALARS"};
    char(*lab)[C3D_STR_MAX] = NULL;
    char(*models)[C3D_STR_MAX] = NULL;
    const char **sorted = NULL, **msorted = NULL;
    long n_lab, n_models = 0;
    int i, n = r->n_points, strip = 1, n_prefixed = 0, rc = -1;
    size_t li;
    char first_prefix[C3D_STR_MAX] = "";
    int distinct = 0;

    n_lab = param_list(in, ps, "POINT", "LABELS", &lab, n);
    if (n_lab < 0) {
        return -1;
    }
    for (li = 0; li < sizeof model_lists / sizeof model_lists[0]; li++) {
        char(*part)[C3D_STR_MAX] = NULL;
        long k, np = param_list(in, ps, "POINT", model_lists[li], &part, 65535);
        if (np < 0) {
            goto out;
        }
        if (np > 0) {
            char(*nm)[C3D_STR_MAX] = realloc(models, (size_t)(n_models + np) * sizeof *models);
            if (nm == NULL) {
                free(part);
                goto out;
            }
            models = nm;
            for (k = 0; k < np; k++) {
                snprintf(models[n_models + k], C3D_STR_MAX, "%s", strip_prefix(part[k]));
            }
            n_models += np;
        }
        free(part);
    }
    /* Prefixes: how many distinct ones? */
    for (i = 0; i < n_lab && i < n; i++) {
        const char *c = strchr(lab[i], ':');
        size_t plen;
        if (c == NULL || c[1] == '\0') {
            continue;
        }
        plen = (size_t)(c - lab[i]);
        n_prefixed++;
        if (distinct == 0) {
            memcpy(first_prefix, lab[i], plen);
            first_prefix[plen] = '\0';
            distinct = 1;
        } else if (distinct == 1 && (strlen(first_prefix) != plen || strncmp(first_prefix, lab[i], plen) != 0)) {
            distinct = 2;
        }
    }
    sorted = (const char **)malloc((size_t)(n > 0 ? n : 1) * sizeof *sorted);
    msorted = (const char **)malloc((size_t)(n_models > 0 ? n_models : 1) * sizeof *msorted);
    if (sorted == NULL || msorted == NULL) {
        goto out;
    }
    if (distinct == 2) {
        int m = 0;
        for (i = 0; i < n_lab && i < n; i++) {
            if (lab[i][0] != '\0' && lab[i][0] != '*') {
                sorted[m++] = strip_prefix(lab[i]);
            }
        }
        qsort(sorted, (size_t)m, sizeof *sorted, cmp_str);
        for (i = 1; i < m; i++) {
            if (strcmp(sorted[i - 1], sorted[i]) == 0) {
                strip = 0;
                break;
            }
        }
    }
    if (strip && n_prefixed > 0) {
        /* The most frequent prefix is the subject (the person, not the props). */
        int best = 0;
        for (i = 0; i < n_lab && i < n; i++) {
            const char *c = strchr(lab[i], ':');
            int j, cnt = 0;
            size_t plen;
            if (c == NULL || c[1] == '\0') {
                continue;
            }
            plen = (size_t)(c - lab[i]);
            for (j = 0; j < n_lab && j < n; j++) {
                if (strncmp(lab[j], lab[i], plen + 1U) == 0) {
                    cnt++;
                }
                if (j > 4096) {
                    break; /* bounded: enough to pick the subject */
                }
            }
            if (cnt > best) {
                best = cnt;
                snprintf(r->subject, sizeof r->subject, "%.*s", (int)(plen < 63U ? plen : 63U), lab[i]);
            }
            if (i > 64) {
                break;
            }
        }
    }
    for (i = 0; i < n_models; i++) {
        msorted[i] = models[i];
    }
    qsort(msorted, (size_t)n_models, sizeof *msorted, cmp_str);
    for (i = 0; i < n; i++) {
        rec_point_t *pt = &r->points[i];
        const char *full = (i < n_lab) ? lab[i] : "";
        const char *s = strip ? strip_prefix(full) : full;
        const char *key = strip_prefix(full);
        if (s[0] == '\0') {
            /* No label (phasespace_sample.c3d has no parameters at all): the
             * point index is the identity, consistently over the file, so it
             * is a marker whose name is its number. */
            snprintf(pt->label, sizeof pt->label, "P%03d", i + 1);
            pt->kind = REC_MARKER;
            continue;
        }
        snprintf(pt->label, sizeof pt->label, "%s", s);
        if (full[0] == '*' || key[0] == '*') {
            pt->kind = REC_UNLABELED;
        } else if ((n_models > 0 && bsearch(&key, msorted, (size_t)n_models, sizeof *msorted, cmp_str) != NULL) ||
                   looks_like_model(key)) {
            pt->kind = REC_MODEL;
        } else {
            pt->kind = REC_MARKER;
        }
    }
    rc = 0;
out:
    free(lab);
    free(models);
    free(sorted);
    free(msorted);
    return rc;
}

/* ---- reader ----------------------------------------------------------- */

static double units_to_m(const char *u)
{
    if (ieq(u, "m")) {
        return 1.0;
    }
    if (ieq(u, "cm")) {
        return 0.01;
    }
    if (ieq(u, "dm")) {
        return 0.1;
    }
    if (ieq(u, "in") || ieq(u, "inch") || ieq(u, "inches")) {
        return 0.0254;
    }
    if (ieq(u, "ft")) {
        return 0.3048;
    }
    return 0.001; /* "mm", absent or unknown: C3D's customary unit */
}

int rec_read_c3d_mem(const unsigned char *buf, size_t len, rec_t *r, char *err, size_t errlen)
{
    c3d_in_t in;
    c3d_params_t ps;
    const c3d_param_t *pr;
    size_t param_off, param_end, data_off, word, frame_bytes, avail;
    long n_points, n_analog, first, last, n_frames = -1, header_n, cand[5];
    int n_cand = 0, i, is_float;
    double scale, rate, unit, d;
    char units[C3D_STR_MAX] = "";
    char procname[8];

    if (r == NULL) {
        sim_err(err, errlen, "bad arguments");
        return -1;
    }
    memset(r, 0, sizeof *r);
    memset(&ps, 0, sizeof ps);
    if (buf == NULL || len == 0) {
        sim_err(err, errlen, "empty file");
        return -1;
    }
    if (len < 2 || buf[1] != 0x50) {
        sim_err(err, errlen, "not a C3D file (byte 2 is 0x%02x not 0x50)", len < 2 ? 0U : (unsigned)buf[1]);
        return -1;
    }
    if (len < C3D_BLOCK) {
        sim_err(err, errlen, "truncated: header needs %u bytes, file has %zu", C3D_BLOCK, len);
        return -1;
    }
    in.b = buf;
    in.len = len;
    in.proc = PROC_INTEL;

    /* Processor type lives in the parameter section's 4-byte header. */
    param_off = buf[0] >= 1 ? ((size_t)buf[0] - 1U) * C3D_BLOCK : 0U;
    if (buf[0] < 2U) {
        sim_err(err, errlen, "not a C3D file (parameter block number %u)", (unsigned)buf[0]);
        return -1;
    }
    if (param_off + 4U > len) {
        sim_err(err, errlen, "truncated: parameter section at byte %zu, file has %zu", param_off, len);
        return -1;
    }
    switch (buf[param_off + 3U]) {
    case PROC_INTEL:
        snprintf(procname, sizeof procname, "Intel");
        break;
    case PROC_DEC:
        snprintf(procname, sizeof procname, "DEC");
        break;
    case PROC_MIPS:
        snprintf(procname, sizeof procname, "MIPS");
        break;
    default:
        sim_err(err, errlen, "unknown C3D processor type %u (expected 84, 85 or 86)",
                (unsigned)buf[param_off + 3U]);
        return -1;
    }
    in.proc = buf[param_off + 3U];

    n_points = (long)rd_u16(&in, 2);
    n_analog = (long)rd_u16(&in, 4);
    first = (long)rd_u16(&in, 6);
    last = (long)rd_u16(&in, 8);
    scale = (double)rd_f32(&in, 12);
    word = (size_t)rd_u16(&in, 16);
    rate = (double)rd_f32(&in, 20);

    /* The parameter section runs to the data section (or the file end when
     * the data start is bogus); a zero block count means no parameters. */
    data_off = word >= 1U ? (word - 1U) * C3D_BLOCK : 0U;
    param_end = (data_off > param_off && data_off <= len) ? data_off : len;
    if (buf[param_off + 2U] != 0U) {
        if (params_parse(&in, param_off + 4U, param_end, &ps) != 0) {
            sim_err(err, errlen, "out of memory reading parameters");
            return -1;
        }
    }

    if ((pr = param_find(&ps, "POINT", "SCALE")) != NULL && param_num(&in, pr, 0, &d) == 0 && d != 0.0) {
        scale = d;
    }
    if (!isfinite(scale)) {
        scale = -1.0;
    }
    is_float = scale < 0.0;
    scale = fabs(scale);
    if (!(scale > 0.0)) {
        scale = 1.0;
    }
    if ((pr = param_find(&ps, "POINT", "RATE")) != NULL && param_num(&in, pr, 0, &d) == 0 && d > 0.0) {
        rate = d;
    }
    if (!isfinite(rate) || !(rate > 0.0) || rate > 1e7) {
        rate = 0.0;
    }
    if (word == 0U) {
        long ds;
        if ((pr = param_find(&ps, "POINT", "DATA_START")) != NULL && param_u16(&in, pr, 0, &ds) == 0 && ds >= 1) {
            word = (size_t)ds;
            data_off = (word - 1U) * C3D_BLOCK;
        }
    }
    if (word == 0U) {
        sim_err(err, errlen, "bad C3D header: data start block is 0");
        goto fail;
    }
    if (n_analog == 0) {
        /* Header count missing: ANALOG:USED x samples per frame. */
        double used;
        long spf = (long)rd_u16(&in, 18);
        if ((pr = param_find(&ps, "ANALOG", "USED")) != NULL && param_num(&in, pr, 0, &used) == 0 &&
            used > 0.0 && used < 65536.0 && spf > 0) {
            n_analog = (long)used * spf;
        }
    }
    if (n_points > C3D_MAX_POINTS) {
        sim_err(err, errlen, "too many points (%ld)", n_points);
        goto fail;
    }

    /* Frame count: the candidates the file declares, most specific first;
     * the first that the data section can hold wins (Dance1.c3d declares
     * POINT:FRAMES 499 but holds the header's 2..499). */
    header_n = last >= first ? last - first + 1 : 0;
    {
        long pf = -1, lf = -1, tr = -1, ts = -1, te = -1, v0, v1;
        if ((pr = param_find(&ps, "POINT", "LONG_FRAMES")) != NULL && param_num(&in, pr, 0, &d) == 0 &&
            d >= 1.0 && d < 2147483647.0) {
            lf = (long)d;
        }
        if ((pr = param_find(&ps, "TRIAL", "ACTUAL_START_FIELD")) != NULL && param_u16(&in, pr, 0, &v0) == 0 &&
            param_u16(&in, pr, 1, &v1) == 0 && v1 < 32768) {
            ts = v0 + v1 * 65536L;
        }
        if ((pr = param_find(&ps, "TRIAL", "ACTUAL_END_FIELD")) != NULL && param_u16(&in, pr, 0, &v0) == 0 &&
            param_u16(&in, pr, 1, &v1) == 0 && v1 < 32768) {
            te = v0 + v1 * 65536L;
        }
        if (ts >= 0 && te >= ts) {
            tr = te - ts + 1;
            if (tr > 65535 && ts > 0) {
                first = ts;
            }
        }
        if ((pr = param_find(&ps, "POINT", "FRAMES")) != NULL && param_u16(&in, pr, 0, &v0) == 0) {
            pf = v0;
        }
        if (lf > 0) {
            cand[n_cand++] = lf;
        }
        if (tr > 65535) {
            cand[n_cand++] = tr;
        }
        if (pf > 0 && pf != 65535) {
            cand[n_cand++] = pf;
        }
        if (tr > 0 && tr <= 65535) {
            cand[n_cand++] = tr;
        }
        if (header_n > 0) {
            cand[n_cand++] = header_n;
        }
    }
    frame_bytes = ((size_t)n_points * 4U + (size_t)n_analog) * (is_float ? 4U : 2U);
    avail = 0;
    if (frame_bytes > 0 && data_off <= len) {
        avail = (len - data_off) / frame_bytes;
    }
    for (i = 0; i < n_cand; i++) {
        if (frame_bytes == 0 || (size_t)cand[i] <= avail) {
            n_frames = cand[i];
            break;
        }
    }
    if (n_cand == 0) {
        n_frames = 0;
    }
    if (n_frames < 0) {
        long want = cand[0];
        for (i = 1; i < n_cand; i++) {
            if (cand[i] < want) {
                want = cand[i];
            }
        }
        sim_err(err, errlen, "truncated: data section needs %.0f bytes, file has %zu",
                (double)data_off + (double)want * (double)frame_bytes, len);
        goto fail;
    }
    if (frame_bytes == 0 && n_frames > 10000000L) {
        n_frames = 10000000L; /* no data to read: just a bound */
    }
    if ((double)n_frames * (double)n_points * 12.0 > C3D_MAX_XYZ_BYTES) {
        sim_err(err, errlen, "recording too large (%ld frames x %ld points)", n_frames, n_points);
        goto fail;
    }
    if (rec_alloc(r, (int)n_points, n_frames) != 0) {
        sim_err(err, errlen, "out of memory (%ld frames x %ld points)", n_frames, n_points);
        memset(r, 0, sizeof *r);
        goto fail;
    }

    if ((pr = param_find(&ps, "POINT", "UNITS")) != NULL && param_nstr(pr, &word) > 0) {
        param_str(&in, pr, 0, units, sizeof units);
    }
    if (units[0] == '\0') {
        snprintf(units, sizeof units, "mm"); /* absent: the C3D default */
    }
    unit = units_to_m(units);
    snprintf(r->units, sizeof r->units, "%.7s", units);
    snprintf(r->format, sizeof r->format, "C3D");
    snprintf(r->processor, sizeof r->processor, "%s", procname);
    r->storage_float = is_float;
    r->rate_hz = rate;
    r->first_frame = first;
    r->time_s = NULL;

    /* Data: per frame, each point's x y z and residual word, then analogs.
     * A negative residual marks a gap (its xyz is meaningless, often
     * 0,0,0, sometimes not: phasespace_sample.c3d); so does a NaN. */
    {
        long f;
        int p;
        size_t ws = is_float ? 4U : 2U;
        for (f = 0; f < n_frames; f++) {
            size_t off = data_off + (size_t)f * frame_bytes;
            for (p = 0; p < (int)n_points; p++) {
                size_t o = off + (size_t)p * 4U * ws;
                double x, y, z;
                int gap;
                float *dst = r->xyz + ((size_t)f * (size_t)n_points + (size_t)p) * 3U;
                if (is_float) {
                    float res = rd_f32(&in, o + 12U);
                    x = (double)rd_f32(&in, o);
                    y = (double)rd_f32(&in, o + 4U);
                    z = (double)rd_f32(&in, o + 8U);
                    gap = res < 0.0f;
                } else {
                    x = (double)rd_i16(&in, o) * scale;
                    y = (double)rd_i16(&in, o + 2U) * scale;
                    z = (double)rd_i16(&in, o + 4U) * scale;
                    gap = rd_i16(&in, o + 6U) < 0;
                }
                if (gap || !isfinite(x) || !isfinite(y) || !isfinite(z) ||
                    fabs(x) > 1e30 || fabs(y) > 1e30 || fabs(z) > 1e30) {
                    continue; /* stays NaN */
                }
                dst[0] = (float)(x * unit);
                dst[1] = (float)(y * unit);
                dst[2] = (float)(z * unit);
            }
        }
    }

    if (set_labels(&in, &ps, r) != 0 || drop_duplicates(r) != 0) {
        sim_err(err, errlen, "out of memory reading labels");
        goto fail;
    }
    free(ps.p);
    return 0;

fail:
    free(ps.p);
    rec_free(r);
    return -1;
}

int rec_read_c3d(const char *path, rec_t *r, char *err, size_t errlen)
{
    unsigned char *buf = NULL;
    size_t len = 0;
    int rc;
    char e2[200];
    if (r != NULL) {
        memset(r, 0, sizeof *r);
    }
    if (rec_slurp(path, &buf, &len, e2, sizeof e2) != 0) {
        sim_err(err, errlen, "%s: %s", path != NULL ? path : "(null)", e2);
        return -1;
    }
    rc = rec_read_c3d_mem(buf, len, r, e2, sizeof e2);
    if (rc != 0) {
        sim_err(err, errlen, "%s: %s", path, e2);
    }
    free(buf);
    return rc;
}

/* ---- writer ----------------------------------------------------------- */

typedef struct {
    unsigned char *b;
    size_t n, cap;
    int oom;
} c3d_out_t;

static void out_bytes(c3d_out_t *o, const void *src, size_t n)
{
    if (o->oom) {
        return;
    }
    if (o->n + n > o->cap) {
        size_t nc = o->cap == 0 ? 4096U : o->cap;
        unsigned char *nb;
        while (nc < o->n + n) {
            nc *= 2U;
        }
        nb = (unsigned char *)realloc(o->b, nc);
        if (nb == NULL) {
            o->oom = 1;
            return;
        }
        o->b = nb;
        o->cap = nc;
    }
    memcpy(o->b + o->n, src, n);
    o->n += n;
}

static void out_u8(c3d_out_t *o, unsigned v)
{
    unsigned char c = (unsigned char)(v & 0xFFU);
    out_bytes(o, &c, 1);
}

static void put_u16(unsigned char *p, unsigned v)
{
    p[0] = (unsigned char)(v & 0xFFU);
    p[1] = (unsigned char)((v >> 8) & 0xFFU);
}

static void put_f32(unsigned char *p, float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    p[0] = (unsigned char)(u & 0xFFU);
    p[1] = (unsigned char)((u >> 8) & 0xFFU);
    p[2] = (unsigned char)((u >> 16) & 0xFFU);
    p[3] = (unsigned char)((u >> 24) & 0xFFU);
}

static void out_u16(c3d_out_t *o, unsigned v)
{
    unsigned char b[2];
    put_u16(b, v);
    out_bytes(o, b, 2);
}

static void out_f32(c3d_out_t *o, float f)
{
    unsigned char b[4];
    put_f32(b, f);
    out_bytes(o, b, 4);
}

static void out_group(c3d_out_t *o, int gid, const char *name)
{
    size_t n = strlen(name);
    out_u8(o, (unsigned)n);
    out_u8(o, (unsigned)(-gid) & 0xFFU);
    out_bytes(o, name, n);
    out_u16(o, 3U); /* offset word + empty description */
    out_u8(o, 0U);
}

/* Parameter record header; the caller appends data of data_len bytes. */
static void out_param_head(c3d_out_t *o, int gid, const char *name, int type, int nd, const int *dims,
                           size_t data_len, int last)
{
    size_t n = strlen(name);
    int i;
    out_u8(o, (unsigned)n);
    out_u8(o, (unsigned)gid);
    out_bytes(o, name, n);
    out_u16(o, last ? 0U : (unsigned)(2U + 2U + (size_t)nd + data_len + 1U));
    out_u8(o, (unsigned)type & 0xFFU);
    out_u8(o, (unsigned)nd);
    for (i = 0; i < nd; i++) {
        out_u8(o, (unsigned)dims[i]);
    }
}

static void out_param_i16(c3d_out_t *o, int gid, const char *name, unsigned v)
{
    out_param_head(o, gid, name, 2, 0, NULL, 2U, 0);
    out_u16(o, v);
    out_u8(o, 0U);
}

static void out_param_i16x2(c3d_out_t *o, int gid, const char *name, long v)
{
    int dims[1] = {2};
    out_param_head(o, gid, name, 2, 1, dims, 4U, 0);
    out_u16(o, (unsigned)(v & 0xFFFFL));
    out_u16(o, (unsigned)((v >> 16) & 0xFFFFL));
    out_u8(o, 0U);
}

static void out_param_f32(c3d_out_t *o, int gid, const char *name, float v)
{
    out_param_head(o, gid, name, 4, 0, NULL, 4U, 0);
    out_f32(o, v);
    out_u8(o, 0U);
}

static void out_param_str(c3d_out_t *o, int gid, const char *name, const char *s)
{
    int dims[1];
    size_t n = strlen(s);
    dims[0] = (int)n;
    out_param_head(o, gid, name, -1, 1, dims, n, 0);
    out_bytes(o, s, n);
    out_u8(o, 0U);
}

/* A list of strings, split into NAME, NAME2, ... of at most 255 each. */
static void out_param_list(c3d_out_t *o, int gid, const char *name, char (*s)[C3D_STR_MAX], int n)
{
    int done = 0, part = 1;
    size_t w = 1;
    int i;
    for (i = 0; i < n; i++) {
        size_t l = strlen(s[i]);
        if (l > w) {
            w = l;
        }
    }
    while (done < n) {
        /* at most 255 strings (a byte dimension) and a record under the
         * signed 16-bit offset limit */
        int per = (int)(32000U / w) < 255 ? (int)(32000U / w) : 255;
        int cnt = n - done > per ? per : n - done, dims[2];
        char pname[40];
        char pad[C3D_STR_MAX];
        if (part == 1) {
            snprintf(pname, sizeof pname, "%s", name);
        } else {
            snprintf(pname, sizeof pname, "%s%d", name, part);
        }
        dims[0] = (int)w;
        dims[1] = cnt;
        out_param_head(o, gid, pname, -1, 2, dims, w * (size_t)cnt, 0);
        for (i = 0; i < cnt; i++) {
            size_t l = strlen(s[done + i]);
            memset(pad, ' ', w);
            memcpy(pad, s[done + i], l);
            out_bytes(o, pad, w);
        }
        out_u8(o, 0U);
        done += cnt;
        part++;
    }
}

int rec_write_c3d(const char *path, const rec_t *r, char *err, size_t errlen)
{
    c3d_out_t o;
    unsigned char hdr[C3D_BLOCK];
    char(*labels)[C3D_STR_MAX] = NULL;
    char(*models)[C3D_STR_MAX] = NULL;
    int n = 0, n_models = 0, i, n_unl = 0;
    long nf, first, last, f;
    size_t param_blocks, data_block;
    float rate;
    FILE *fp = NULL;
    unsigned char *row = NULL;
    int rc = -1;

    memset(&o, 0, sizeof o);
    if (path == NULL || r == NULL || r->n_points < 0 || r->n_frames < 0 ||
        (r->n_points > 0 && (r->points == NULL || (r->n_frames > 0 && r->xyz == NULL)))) {
        sim_err(err, errlen, "bad arguments");
        return -1;
    }
    if (r->n_points > C3D_MAX_POINTS) {
        sim_err(err, errlen, "too many points for C3D (%d > %d)", r->n_points, C3D_MAX_POINTS);
        return -1;
    }
    n = r->n_points;
    nf = r->n_frames;
    labels = calloc((size_t)(n > 0 ? n : 1), sizeof *labels);
    models = calloc((size_t)(n > 0 ? n : 1), sizeof *models);
    row = (unsigned char *)malloc((size_t)(n > 0 ? n : 1) * 16U);
    if (labels == NULL || models == NULL || row == NULL) {
        sim_err(err, errlen, "out of memory");
        goto out;
    }
    for (i = 0; i < n; i++) {
        const rec_point_t *pt = &r->points[i];
        const char *l = pt->label;
        if (pt->kind == REC_UNLABELED) {
            if (l[0] == '*') {
                snprintf(labels[i], C3D_STR_MAX, "%s", l);
            } else {
                snprintf(labels[i], C3D_STR_MAX, "*%d", n_unl);
            }
            n_unl++;
            continue;
        }
        if (l[0] == '\0') {
            snprintf(labels[i], C3D_STR_MAX, "P%03d", i + 1);
        } else if (r->subject[0] != '\0' && strchr(l, ':') == NULL) {
            snprintf(labels[i], C3D_STR_MAX, "%.63s:%.63s", r->subject, l);
        } else {
            snprintf(labels[i], C3D_STR_MAX, "%s", l);
        }
        if (pt->kind == REC_MODEL) {
            snprintf(models[n_models++], C3D_STR_MAX, "%s", labels[i]);
        }
    }
    first = r->first_frame >= 1 ? r->first_frame : 1;
    if (first > 65535) {
        first = 1; /* the header holds 16 bits; TRIAL keeps nothing better */
    }
    last = nf > 0 ? first + nf - 1 : first;
    rate = (r->rate_hz > 0.0 && isfinite(r->rate_hz)) ? (float)r->rate_hz : 100.0f;

    /* Parameter section: 4-byte header, then records. Block 2 on. */
    out_u8(&o, 1U);
    out_u8(&o, 0x50U);
    out_u8(&o, 0U); /* block count, patched below */
    out_u8(&o, PROC_INTEL);
    out_group(&o, 1, "POINT");
    out_group(&o, 2, "ANALOG");
    out_group(&o, 3, "TRIAL");
    out_param_i16(&o, 1, "USED", (unsigned)n);
    out_param_f32(&o, 1, "SCALE", -1.0f);
    out_param_f32(&o, 1, "RATE", rate);
    out_param_i16(&o, 1, "FRAMES", nf < 65535 ? (unsigned)nf : 65535U);
    if (nf >= 65535) {
        out_param_f32(&o, 1, "LONG_FRAMES", (float)nf);
    }
    out_param_str(&o, 1, "UNITS", "mm");
    out_param_list(&o, 1, "LABELS", labels, n);
    out_param_list(&o, 1, "MODELED", models, n_models);
    out_param_i16(&o, 2, "USED", 0U);
    out_param_f32(&o, 2, "RATE", rate);
    out_param_i16x2(&o, 3, "ACTUAL_START_FIELD", first);
    out_param_i16x2(&o, 3, "ACTUAL_END_FIELD", last);
    /* DATA_START is the last record: its offset word is 0 (end). */
    param_blocks = (o.n + 10U + 15U + C3D_BLOCK - 1U) / C3D_BLOCK;
    data_block = 2U + param_blocks;
    if (data_block > 65535U) {
        sim_err(err, errlen, "parameter section too large");
        goto out;
    }
    out_param_head(&o, 1, "DATA_START", 2, 0, NULL, 2U, 1);
    out_u16(&o, (unsigned)data_block);
    out_u8(&o, 0U);
    while (o.n < param_blocks * C3D_BLOCK) {
        out_u8(&o, 0U);
    }
    if (o.oom || o.n != param_blocks * C3D_BLOCK || param_blocks > 255U) {
        sim_err(err, errlen, o.oom ? "out of memory" : "parameter section too large (%zu blocks)", param_blocks);
        goto out;
    }
    o.b[2] = (unsigned char)param_blocks;

    memset(hdr, 0, sizeof hdr);
    hdr[0] = 2;
    hdr[1] = 0x50;
    put_u16(hdr + 2, (unsigned)n);
    put_u16(hdr + 4, 0U);
    put_u16(hdr + 6, (unsigned)first);
    put_u16(hdr + 8, (unsigned)(last > 65535 ? 65535 : last));
    put_u16(hdr + 10, 10U);
    put_f32(hdr + 12, -1.0f);
    put_u16(hdr + 16, (unsigned)data_block);
    put_u16(hdr + 18, 0U);
    put_f32(hdr + 20, rate);
    put_u16(hdr + 2U * 149U, 12345U); /* word 150: supports 4-character event labels */

    fp = fopen(path, "wb");
    if (fp == NULL) {
        sim_err(err, errlen, "cannot create %s", path);
        goto out;
    }
    if (fwrite(hdr, 1, sizeof hdr, fp) != sizeof hdr || fwrite(o.b, 1, o.n, fp) != o.n) {
        sim_err(err, errlen, "write error on %s", path);
        goto out;
    }
    for (f = 0; f < nf; f++) {
        for (i = 0; i < n; i++) {
            const float *v = r->xyz + ((size_t)f * (size_t)n + (size_t)i) * 3U;
            unsigned char *p = row + (size_t)i * 16U;
            if (isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2])) {
                put_f32(p, (float)((double)v[0] * 1000.0));
                put_f32(p + 4, (float)((double)v[1] * 1000.0));
                put_f32(p + 8, (float)((double)v[2] * 1000.0));
                put_f32(p + 12, 0.0f);
            } else {
                put_f32(p, 0.0f);
                put_f32(p + 4, 0.0f);
                put_f32(p + 8, 0.0f);
                put_f32(p + 12, -1.0f);
            }
        }
        if (n > 0 && fwrite(row, 16U, (size_t)n, fp) != (size_t)n) {
            sim_err(err, errlen, "write error on %s", path);
            goto out;
        }
    }
    {
        /* Pad the data section to whole blocks, as most writers do. */
        size_t data_len = (size_t)nf * (size_t)n * 16U;
        size_t pad = (C3D_BLOCK - data_len % C3D_BLOCK) % C3D_BLOCK;
        static const unsigned char zeros[C3D_BLOCK];
        if (pad > 0 && fwrite(zeros, 1, pad, fp) != pad) {
            sim_err(err, errlen, "write error on %s", path);
            goto out;
        }
    }
    if (fclose(fp) != 0) {
        fp = NULL;
        sim_err(err, errlen, "write error on %s", path);
        goto out;
    }
    fp = NULL;
    rc = 0;
out:
    if (fp != NULL) {
        fclose(fp);
    }
    free(labels);
    free(models);
    free(row);
    free(o.b);
    return rc;
}
