/*
 * cmd_posedb.c - `skeltrack posedb build` (a pose database from synthetic
 * motion, BVH captures and joint CSVs, near-duplicates thinned) and
 * `skeltrack posedb info` (a database validated by the core's reader and
 * described). Format: docs/posedb.md.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"
#include "errfmt.h"
#include "modelfile.h"
#include "posedb_build.h"
#include "skeltrack/sk_posedb.h"

#define PDB_MAX_SOURCES 256
#define PDB_MAX_SEEDS 1024

typedef enum { SRC_SYNTH = 0, SRC_BVH = 1, SRC_JOINTS = 2, SRC_DB = 3, SRC_LIMITS = 4, SRC_GAIT = 5 } src_kind_t;

typedef struct {
    src_kind_t kind;
    const char *arg;     /* motion list, BVH path or CSV path */
    pdbb_drop_t drop;
} src_t;

static void usage_build(FILE *f)
{
    fprintf(f,
            "usage: skeltrack posedb build --model M --out DB.skdb [sources...] [--thin DEG] [--stride K] [--index FILE.csv] [--quiet]\n"
            "sources (any number, in order; at least one):\n"
            "  --from-synth MOTION[,MOTION...]  synthetic motion (skeltrack synth --motion), for every seed\n"
            "      --seeds A-B|A,B,...          seeds of the synthetic sources (default 601-602)\n"
            "      --seconds S                  length of each synthetic motion (default 30)\n"
            "      --rate HZ                    frame rate of synthetic/BVH sources (model default)\n"
            "  --from-bvh FILE.bvh              a BVH capture retargeted onto the (human) model\n"
            "  --from-joints JOINTS.csv         a joint CSV (truth, or `track --joints`), model fitted per row\n"
            "  --from-db DB.skdb                every pose of another database of the model (merge)\n"
            "  --from-limits N                  any model: N random poses within its joint limits, per seed\n"
            "  --from-gait G[,G...]             any quadruped model: a generic gait (walk, trot, bound, stand)\n"
            "                                   from segment roles and limb levels, per seed (--seconds, --rate)\n"
            "  --drop-s A:B                     leave out seconds [A, B) of the source before it (repeatable)\n"
            "--stride K: keep only every K-th pose offered, over all sources in order (the paper's every fifth).\n"
            "--index FILE.csv: also write `pose,source,t_s` per kept pose (source synth:MOTION:SEED, bvh:FILE,\n"
            "joints:FILE, db:FILE, limits:SEED, gait:G:SEED; t_s its time in the source) for eval-init --index.\n"
            "--thin DEG: a pose whose every segment rotation is within DEG of a kept pose (and root\n"
            "height within 0.25*DEG(rad) model heights) is a near-duplicate and left out (default 4; 0 keeps all).\n");
}

static void usage(FILE *f)
{
    fprintf(f, "usage: skeltrack posedb build --model M --out DB [sources...]   (posedb build --help)\n"
               "       skeltrack posedb info DB [--model M]\n");
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* The file name of a path (the index names sources by it). */
static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

static int parse_seeds(const char *s, unsigned long long *out, int cap)
{
    int n = 0;
    const char *p = s;
    while (*p) {
        char *e;
        unsigned long long a = strtoull(p, &e, 10), b;
        if (e == p) return -1;
        b = a;
        if (*e == '-') {
            const char *q = e + 1;
            b = strtoull(q, &e, 10);
            if (e == q || b < a || b - a > PDB_MAX_SEEDS) return -1;
        }
        for (; a <= b; a++) {
            if (n >= cap) return -1;
            out[n++] = a;
        }
        if (*e == ',') e++;
        else if (*e != 0) return -1;
        p = e;
    }
    return n > 0 ? n : -1;
}

static int pdb_cmd_build(int argc, char **argv)
{
    static src_t src[PDB_MAX_SOURCES];
    static unsigned long long seeds[PDB_MAX_SEEDS];
    static sk_model_t model;
    static pdbb_t b;
    const char *model_name = NULL, *out = NULL, *index_path = NULL;
    char name[PDBB_NAME_LEN];
    int n_src = 0, n_seeds = 0, quiet = 0, i, k;
    long stride = 1;
    double thin = 4.0, seconds = 30.0, rate = -1.0, t0;
    char err[512];
    n_seeds = parse_seeds("601-602", seeds, PDB_MAX_SEEDS);
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = (i + 1 < argc) ? argv[i + 1] : NULL;
#define NEEDV CLI_NEEDV("posedb build")
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage_build(stdout); return 0; }
        else if (!strcmp(a, "--quiet")) { quiet = 1; }
        else if (!strcmp(a, "--model")) { NEEDV; model_name = v; }
        else if (!strcmp(a, "--out")) { NEEDV; out = v; }
        else if (!strcmp(a, "--index")) { NEEDV; index_path = v; }
        else if (!strcmp(a, "--stride")) {
            NEEDV;
            if (sim_parse_long(v, 1, 1000000L, &stride) != 0) { cli_error("posedb build: bad --stride '%s' (1..1000000)", v); return 2; }
        }
        else if (!strcmp(a, "--thin")) {
            char *e;
            NEEDV;
            thin = strtod(v, &e);
            if (*e || !(thin >= 0.0 && thin <= 90.0)) { cli_error("posedb build: bad --thin '%s' (degrees, 0..90)", v); return 2; }
        } else if (!strcmp(a, "--seconds")) {
            char *e;
            NEEDV;
            seconds = strtod(v, &e);
            if (*e || !(seconds > 0.0 && seconds <= 36000.0)) { cli_error("posedb build: bad --seconds '%s'", v); return 2; }
        } else if (!strcmp(a, "--rate")) {
            char *e;
            NEEDV;
            rate = strtod(v, &e);
            if (*e || !(rate > 0.0 && rate <= 10000.0)) { cli_error("posedb build: bad --rate '%s'", v); return 2; }
        } else if (!strcmp(a, "--seeds")) {
            NEEDV;
            n_seeds = parse_seeds(v, seeds, PDB_MAX_SEEDS);
            if (n_seeds < 0) { cli_error("posedb build: bad --seeds '%s' (A-B or A,B,...)", v); return 2; }
        } else if (!strcmp(a, "--from-synth") || !strcmp(a, "--from-bvh") || !strcmp(a, "--from-joints") ||
                   !strcmp(a, "--from-db") || !strcmp(a, "--from-limits") || !strcmp(a, "--from-gait")) {
            NEEDV;
            if (n_src >= PDB_MAX_SOURCES) { cli_error("posedb build: more than %d sources", PDB_MAX_SOURCES); return 2; }
            memset(&src[n_src], 0, sizeof src[n_src]);
            src[n_src].kind = !strcmp(a, "--from-synth") ? SRC_SYNTH : !strcmp(a, "--from-bvh") ? SRC_BVH :
                              !strcmp(a, "--from-joints") ? SRC_JOINTS : !strcmp(a, "--from-db") ? SRC_DB :
                              !strcmp(a, "--from-limits") ? SRC_LIMITS : SRC_GAIT;
            if (src[n_src].kind == SRC_LIMITS) {
                char *e;
                long nl = strtol(v, &e, 10);
                if (*e || nl < 1 || nl > 10000000L) { cli_error("posedb build: bad --from-limits '%s' (poses per seed, 1..10000000)", v); return 2; }
            }
            src[n_src].arg = v;
            n_src++;
        } else if (!strcmp(a, "--drop-s")) {
            char *e;
            double x, y;
            pdbb_drop_t *d;
            NEEDV;
            if (n_src == 0) { cli_error("posedb build: --drop-s must follow a --from-* source"); return 2; }
            d = &src[n_src - 1].drop;
            x = strtod(v, &e);
            if (*e != ':') { cli_error("posedb build: bad --drop-s '%s' (A:B seconds)", v); return 2; }
            y = strtod(e + 1, &e);
            if (*e || !(y > x) || d->n >= PDBB_MAX_DROPS) { cli_error("posedb build: bad --drop-s '%s' (A:B seconds, A < B)", v); return 2; }
            d->a[d->n] = x;
            d->b[d->n] = y;
            d->n++;
        } else { cli_error("posedb build: unknown option '%s' (try --help)", a); return 2; }
#undef NEEDV
    }
    if (!model_name || !out) {
        cli_error("posedb build: --model and --out are required (try --help)");
        return 2;
    }
    if (n_src == 0) {
        cli_error("posedb build: no source (--from-synth, --from-bvh, --from-joints, --from-db, --from-limits or --from-gait; try --help)");
        return 2;
    }
    if (model_load_any(model_name, &model, err, sizeof err) != 0) {
        cli_error("%s: %s", model_name, sim_reason(model_name, err, "cannot load the model"));
        return 1;
    }
    if (pdbb_init(&b, &model, thin, err, sizeof err) != 0) {
        cli_error("posedb build: %s", err);
        return 2;
    }
    b.stride = stride;
    t0 = now_s();
    for (i = 0; i < n_src; i++) {
        long before = b.n, off = b.offered;
        if (src[i].kind == SRC_SYNTH) {
            char list[512];
            char *save = NULL, *tok;
            snprintf(list, sizeof list, "%s", src[i].arg);
            for (tok = strtok_r(list, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
                for (k = 0; k < n_seeds; k++) {
                    snprintf(name, sizeof name, "synth:%s:%llu", tok, seeds[k]);
                    if (pdbb_source(&b, name) != 0) { cli_error("posedb build: out of memory"); pdbb_free(&b); return 1; }
                    if (pdbb_add_synth(&b, model_name, tok, (uint64_t)seeds[k], seconds, rate, &src[i].drop, err,
                                       sizeof err) != 0) {
                        cli_error("posedb build: synth %s seed %llu: %s", tok, seeds[k], err);
                        pdbb_free(&b);
                        return 1;
                    }
                }
            }
        } else if (src[i].kind == SRC_BVH) {
            snprintf(name, sizeof name, "bvh:%s", base_name(src[i].arg));
            if (pdbb_source(&b, name) != 0) { cli_error("posedb build: out of memory"); pdbb_free(&b); return 1; }
            if (pdbb_add_bvh(&b, model_name, src[i].arg, rate, &src[i].drop, err, sizeof err) != 0) {
                cli_error("%s: %s", src[i].arg, sim_reason(src[i].arg, err, "cannot retarget"));
                pdbb_free(&b);
                return 1;
            }
        } else if (src[i].kind == SRC_LIMITS) {
            for (k = 0; k < n_seeds; k++) {
                snprintf(name, sizeof name, "limits:%llu", seeds[k]);
                if (pdbb_source(&b, name) != 0) { cli_error("posedb build: out of memory"); pdbb_free(&b); return 1; }
                if (pdbb_add_limits(&b, strtol(src[i].arg, NULL, 10), (uint64_t)seeds[k], err, sizeof err) != 0) {
                    cli_error("posedb build: --from-limits: %s", err);
                    pdbb_free(&b);
                    return 1;
                }
            }
        } else if (src[i].kind == SRC_GAIT) {
            char list[512];
            char *save = NULL, *tok;
            snprintf(list, sizeof list, "%s", src[i].arg);
            for (tok = strtok_r(list, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
                for (k = 0; k < n_seeds; k++) {
                    snprintf(name, sizeof name, "gait:%s:%llu", tok, seeds[k]);
                    if (pdbb_source(&b, name) != 0) { cli_error("posedb build: out of memory"); pdbb_free(&b); return 1; }
                    if (pdbb_add_gait(&b, tok, (uint64_t)seeds[k], seconds, rate, err, sizeof err) != 0) {
                        cli_error("posedb build: --from-gait %s: %s", tok, err);
                        pdbb_free(&b);
                        return 1;
                    }
                }
            }
        } else if (src[i].kind == SRC_DB) {
            snprintf(name, sizeof name, "db:%s", base_name(src[i].arg));
            if (pdbb_source(&b, name) != 0) { cli_error("posedb build: out of memory"); pdbb_free(&b); return 1; }
            if (pdbb_add_db(&b, src[i].arg, err, sizeof err) != 0) {
                cli_error("%s", err);
                pdbb_free(&b);
                return 1;
            }
        } else {
            snprintf(name, sizeof name, "joints:%s", base_name(src[i].arg));
            if (pdbb_source(&b, name) != 0) { cli_error("posedb build: out of memory"); pdbb_free(&b); return 1; }
            if (pdbb_add_joints(&b, src[i].arg, &src[i].drop, err, sizeof err) != 0) {
                cli_error("%s: %s", src[i].arg, sim_reason(src[i].arg, err, "cannot read"));
                pdbb_free(&b);
                return 1;
            }
        }
        if (!quiet) {
            fprintf(stderr, "posedb: %s %s: %ld poses offered, %ld kept (total %ld)\n",
                    src[i].kind == SRC_SYNTH ? "synth" : src[i].kind == SRC_BVH ? "bvh" : src[i].kind == SRC_DB ? "db" :
                    src[i].kind == SRC_LIMITS ? "limits" : src[i].kind == SRC_GAIT ? "gait" : "joints", src[i].arg,
                    b.offered - off, b.n - before, b.n);
        }
    }
    if (pdbb_write(&b, out, err, sizeof err) != 0) {
        cli_error("%s", err);
        pdbb_free(&b);
        return 1;
    }
    if (index_path && pdbb_write_index(&b, index_path, err, sizeof err) != 0) {
        cli_error("%s", err);
        pdbb_free(&b);
        return 1;
    }
    if (!quiet) {
        printf("database: %s\nmodel: %s\nposes: %ld\noffered: %ld\nthinned: %ld\nrejected: %ld\nthin_deg: %.2f\n"
               "bytes: %zu\nbuild_s: %.2f\n",
               out, model.name, b.n, b.offered, b.thinned, b.rejected, thin,
               (size_t)SK_POSEDB_HEADER_BYTES + (size_t)b.n * b.rec_bytes, now_s() - t0);
    }
    pdbb_free(&b);
    return 0;
}

static int cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

static int pdb_cmd_info(int argc, char **argv)
{
    static sk_model_t model;
    const char *path = NULL, *model_name = NULL;
    uint8_t *buf = NULL;
    size_t n = 0;
    sk_posedb_t db;
    sk_status_t st;
    char err[512];
    int i;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = (i + 1 < argc) ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return 0; }
        else if (!strcmp(a, "--model")) { CLI_NEEDV("posedb info"); model_name = v; }
        else if (a[0] == '-') { cli_error("posedb info: unknown option '%s' (try --help)", a); return 2; }
        else if (!path) path = a;
        else { cli_error("posedb info: one database at a time"); return 2; }
    }
    if (!path) {
        cli_error("posedb info: which database? (posedb info DB)");
        return 2;
    }
    if (model_name && model_load_any(model_name, &model, err, sizeof err) != 0) {
        cli_error("%s: %s", model_name, sim_reason(model_name, err, "cannot load the model"));
        return 1;
    }
    if (posedb_load_file(path, &buf, &n, err, sizeof err) != 0) {
        cli_error("%s", err);
        return 1;
    }
    st = sk_posedb_open(&db, buf, n, model_name ? &model : NULL);
    if (st != SK_OK) {
        cli_error("%s: %s", path,
                  st == SK_E_DIM ? "the database is for another model" :
                  st == SK_E_CAPACITY ? "more segments than this build holds (SK_MAX_SEGMENTS)" :
                  "not a valid pose database (magic, version, size or checksum)");
        free(buf);
        return 1;
    }
    {
        float *h = malloc(sizeof(float) * db.n_poses);
        uint32_t k;
        if (!h) {
            cli_error("posedb info: out of memory");
            free(buf);
            return 1;
        }
        for (k = 0; k < db.n_poses; k++) {
            const uint8_t *r = buf + SK_POSEDB_HEADER_BYTES + (size_t)k * db.record_bytes + 8 * db.n_segments;
            h[k] = (float)((r[0] | (r[1] << 8)) * (double)db.height_lsb);
        }
        qsort(h, db.n_poses, sizeof *h, cmp_float);
        printf("database: %s\nformat_version: %u\nmodel: %s\nmodel_hash: 0x%08x\nsegments: %u\nposes: %u\n"
               "record_bytes: %u\nbytes: %zu\nquat_lsb: %.9g\nheight_lsb: %.9g\nthin_deg: %.2f\n"
               "root_height_rel: min %.4f median %.4f max %.4f\nchecksums: ok\n",
               path, SK_POSEDB_VERSION, db.model_name, db.model_hash, db.n_segments, db.n_poses, db.record_bytes,
               db.size, db.quat_lsb, db.height_lsb, db.thin_rad * 180.0 / 3.14159265358979, h[0],
               h[db.n_poses / 2], h[db.n_poses - 1]);
        if (model_name) printf("model_check: ok (%s)\n", model.name);
        free(h);
    }
    free(buf);
    return 0;
}

int cmd_posedb(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(argv[1], "build")) return pdb_cmd_build(argc - 1, argv + 1);
    if (!strcmp(argv[1], "info")) return pdb_cmd_info(argc - 1, argv + 1);
    cli_error("posedb: unknown subcommand '%s' (build or info)", argv[1]);
    return 2;
}
