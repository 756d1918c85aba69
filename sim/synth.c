/*
 * synth.c - the synthetic recording generator: parameters, the seeded PRNG,
 * the run that strings the stages together (motion -> markers -> artifacts)
 * and the truth outputs (joint CSV, pose CSV, JSON sidecar).
 */
#include "synth.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "jointcsv.h"
#include "json.h"
#include "modelfile.h"
#include "synth_internal.h"

/* ---- PCG32 (O'Neill 2014), XSH-RR output ------------------------------ */

void synth_rng_seed(synth_rng_t *g, uint64_t seed, uint64_t stream)
{
    /* splitmix64 of the seed so that nearby seeds give unrelated streams */
    uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1U);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    g->state = 0U;
    g->inc = (stream << 1) | 1U;
    (void)synth_rng_u32(g);
    g->state += z;
    (void)synth_rng_u32(g);
}

uint32_t synth_rng_u32(synth_rng_t *g)
{
    uint64_t old = g->state;
    uint32_t xorshifted;
    uint32_t rot;
    g->state = old * 6364136223846793005ULL + g->inc;
    xorshifted = (uint32_t)(((old >> 18) ^ old) >> 27);
    rot = (uint32_t)(old >> 59);
    return (xorshifted >> rot) | (xorshifted << ((32U - rot) & 31U));
}

double synth_rng_uniform(synth_rng_t *g)
{
    uint64_t hi = synth_rng_u32(g);
    uint64_t lo = synth_rng_u32(g);
    return (double)((hi << 21) ^ lo) / 9007199254740992.0; /* 2^53 */
}

double synth_rng_range(synth_rng_t *g, double a, double b)
{
    return a + (b - a) * synth_rng_uniform(g);
}

double synth_rng_gauss(synth_rng_t *g)
{
    double u1 = synth_rng_uniform(g);
    double u2 = synth_rng_uniform(g);
    if (u1 < 1e-300) {
        u1 = 1e-300;
    }
    return sqrt(-2.0 * log(u1)) * cos(2.0 * SYNTH_PI * u2);
}

int synth_rng_int(synth_rng_t *g, int n)
{
    if (n <= 1) {
        return 0;
    }
    return (int)(synth_rng_uniform(g) * (double)n) % n;
}

/* ---- parameters -------------------------------------------------------- */

void synth_params_default(synth_params_t *p, const char *model)
{
    memset(p, 0, sizeof *p);
    snprintf(p->model, sizeof p->model, "%s", model != NULL ? model : "sheep");
    snprintf(p->motion, sizeof p->motion, "mixed");
    p->seconds = 10.0;
    p->rate_hz = -1.0;
    p->seed = 1U;
    p->height_m = 0.0;
    p->n_markers = -1;
    p->noise_mm = 0.5;
    p->wobble_mm = 4.0;
    p->girth = 1.0;
    p->wrist_deg = 0.0;
    p->pairs_mm = 0.0;
    p->shift_mm = 20.0;
    p->occlusion = 0.05;
    p->ghosts = 0.5;
    p->merge_mm = 5.0;
    p->cameras = 1;
    p->landmarks = 0;
}

static const char *const sheep_motions[] = {"mixed", "stand", "walk", "trot", "turn", "graze",
                                            "headup", "headshake", "stopstart", NULL};
static const char *const human_motions[] = {"mixed", "tpose", "apose", "stand", "walk",
                                            "sit", "jump", "arms", "bvh", NULL};

static const char *const gait_motions[] = {"mixed", "walk", "trot", "bound", "stand", NULL};

const char *const *synth_motion_names(int kind)
{
    return kind == 1 ? human_motions : kind == 2 ? gait_motions : sheep_motions;
}

static int known_motion(int kind, const char *name)
{
    const char *const *m = synth_motion_names(kind);
    for (; *m != NULL; m++) {
        if (strcmp(*m, name) == 0) {
            return 1;
        }
    }
    return 0;
}

static int check_params(const synth_params_t *p, char *err, size_t errlen)
{
    const char *bad = NULL;
    if (!(p->seconds > 0.0) || p->seconds > 36000.0) {
        bad = "--seconds must be in (0, 36000]";
    } else if (!(p->rate_hz < 0.0 || (p->rate_hz >= 1.0 && p->rate_hz <= 10000.0))) {
        bad = "--rate must be in [1, 10000] Hz";
    } else if (p->n_markers == 0 || p->n_markers > SYNTH_MAX_MARKERS) {
        bad = "--markers must be in [1, 256]";
    } else if (!(p->noise_mm >= 0.0 && p->noise_mm <= 100.0)) {
        bad = "--noise-mm must be in [0, 100]";
    } else if (!(p->wobble_mm >= 0.0 && p->wobble_mm <= 100.0)) {
        bad = "--wobble-mm must be in [0, 100]";
    } else if (!(p->girth >= 0.5 && p->girth <= 2.0)) {
        bad = "--girth must be in [0.5, 2]";
    } else if (!(p->wrist_deg >= 0.0 && p->wrist_deg <= 60.0)) {
        bad = "--wrist-deg must be in [0, 60]";
    } else if (!(p->pairs_mm == 0.0 || (p->pairs_mm >= 15.0 && p->pairs_mm <= 150.0))) {
        bad = "--pairs-mm must be 0 or in [15, 150]";
    } else if (!(p->shift_mm >= 0.0 && p->shift_mm <= 500.0)) {
        bad = "--shift-mm must be in [0, 500]";
    } else if (!(p->occlusion >= 0.0 && p->occlusion <= 0.9)) {
        bad = "--occlusion must be in [0, 0.9]";
    } else if (!(p->ghosts >= 0.0 && p->ghosts <= 50.0)) {
        bad = "--ghosts must be in [0, 50]";
    } else if (!(p->merge_mm >= 0.0 && p->merge_mm <= 100.0)) {
        bad = "--merge-mm must be in [0, 100]";
    } else if (!(p->height_m == 0.0 || (p->height_m >= 0.05 && p->height_m <= 5.0))) {
        bad = "--height must be in [0.05, 5] m";
    } else {
        /* fine */
    }
    if (bad != NULL) {
        snprintf(err, errlen, "%s", bad);
        return -1;
    }
    return 0;
}

void synth_result_free(synth_result_t *r)
{
    if (r == NULL) {
        return;
    }
    free(r->markers);
    free(r->poses);
    free(r->occluded);
    free(r->merged);
    free(r->stance);
    rec_free(&r->rec);
    memset(r, 0, sizeof *r);
}

int synth_run(const synth_params_t *p, synth_result_t *out, char *err, size_t errlen)
{
    sk_model_t base;
    synth_rng_t g;
    double h;
    double rate;
    double frames;
    int biped;
    char merr[256];

    memset(out, 0, sizeof *out);
    if (p == NULL || err == NULL) {
        return -1;
    }
    if (check_params(p, err, errlen) != 0) {
        return -1;
    }
    if (model_load_any(p->model, &base, merr, sizeof merr) != 0) {
        snprintf(err, errlen, "unknown model '%s': %s", p->model, merr);
        return -1;
    }
    biped = base.body == (uint32_t)SK_BODY_BIPED;
    out->params = *p;
    if (out->params.motion[0] == '\0') {
        snprintf(out->params.motion, sizeof out->params.motion, "mixed");
    }
    if (out->params.motion_bvh[0] != '\0') {
        if (!biped) {
            snprintf(err, errlen, "--motion-bvh drives biped models only");
            return -1;
        }
        snprintf(out->params.motion, sizeof out->params.motion, "bvh");
    }
    if (!known_motion(synth_motion_kind(&base), out->params.motion)) {
        snprintf(err, errlen, "unknown motion '%s' for model %s", out->params.motion, base.name);
        return -1;
    }
    if (strcmp(out->params.motion, "bvh") == 0 && out->params.motion_bvh[0] == '\0') {
        snprintf(err, errlen, "motion bvh needs --motion-bvh FILE");
        return -1;
    }
    rate = p->rate_hz > 0.0 ? p->rate_hz : (biped ? 100.0 : 300.0);
    out->params.rate_hz = rate;
    if (out->params.landmarks != 0) {
        if (!biped || sk_model_find_segment(&base, "l_thigh") < 0) {
            snprintf(err, errlen, "--landmarks places the built-in human's markers only");
            return -1;
        }
        if (out->params.n_markers >= 0 && out->params.n_markers != SYNTH_LANDMARKS) {
            snprintf(err, errlen, "--landmarks places %d markers; --markers %d asks otherwise", SYNTH_LANDMARKS,
                     out->params.n_markers);
            return -1;
        }
        out->params.n_markers = SYNTH_LANDMARKS;
        if (out->params.pairs_mm > 0.0) {
            snprintf(err, errlen, "--pairs-mm places free markers; --landmarks has fixed sites");
            return -1;
        }
    }
    if (out->params.n_markers < 0) {
        out->params.n_markers = biped ? 41 : 36;
    }
    frames = floor(p->seconds * rate + 0.5);
    if (frames < 1.0 || frames > 2.0e7) {
        snprintf(err, errlen, "--seconds * --rate gives %.0f frames (1 .. 2e7)", frames);
        return -1;
    }
    if ((double)out->params.n_markers * frames > 4.0e8) {
        snprintf(err, errlen, "recording too large (markers * frames > 4e8)");
        return -1;
    }
    /* subject size */
    synth_rng_seed(&g, p->seed, SYNTH_STREAM_SIZE);
    h = p->height_m > 0.0 ? p->height_m
                          : (double)base.height_m * (1.0 + 0.15 * (2.0 * synth_rng_uniform(&g) - 1.0));
    if (sk_model_scale(&base, (float)h, &out->model) != SK_OK) {
        snprintf(err, errlen, "cannot scale model %s to %.3f m", base.name, h);
        return -1;
    }
    out->stats.subject_height_m = h;
    out->params.height_m = h;
    out->rate_hz = rate;
    out->n_frames = (long)frames;
    out->n_markers = out->params.n_markers;
    out->poses = calloc((size_t)out->n_frames, sizeof *out->poses);
    out->stance = calloc((size_t)out->n_frames * 4U, 1U);
    out->markers = calloc((size_t)out->n_markers, sizeof *out->markers);
    if (out->poses == NULL || out->markers == NULL || out->stance == NULL) {
        snprintf(err, errlen, "out of memory");
        synth_result_free(out);
        return -1;
    }
    if (synth_motion(out, err, errlen) != 0 || synth_markers_place(out, err, errlen) != 0 ||
        synth_artifacts(out, err, errlen) != 0) {
        synth_result_free(out);
        return -1;
    }
    return 0;
}

/* ---- truth geometry ---------------------------------------------------- */

sk_vec3_t synth_shift_at(const synth_result_t *r, int k, double t_s)
{
    const synth_marker_t *m = &r->markers[k];
    /* The coat slides slowly: full shift after max(recording, 60 s), eased in
     * and out so that the shift velocity starts and ends at zero. */
    double tref = (double)r->n_frames / r->rate_hz;
    double x;
    double s;
    if (tref < 60.0) {
        tref = 60.0;
    }
    x = t_s / tref;
    x = x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
    s = x * x * (3.0 - 2.0 * x) * m->shift_max_m;
    return sk_vec3_scale(m->shift_dir, (float)s);
}

sk_vec3_t synth_attachment(const synth_result_t *r, int k, long f, int with_shift)
{
    sk_frames_t fr;
    sk_vec3_t local = r->markers[k].local_m;
    (void)sk_fk(&r->model, &r->poses[f], &fr);
    if (with_shift != 0) {
        local = sk_vec3_add(local, synth_shift_at(r, k, (double)f / r->rate_hz));
    }
    return sk_frames_point(&fr, (uint32_t)r->markers[k].segment, local);
}

/* ---- outputs ----------------------------------------------------------- */

int synth_write_truth(const synth_result_t *r, const char *path, char *err, size_t errlen)
{
    const sk_model_t *m = &r->model;
    const char *names[SK_MAX_JOINTS];
    sk_vec3_t j[SK_MAX_JOINTS];
    float xyz[SK_MAX_JOINTS * 3];
    jcsv_writer_t w;
    sk_frames_t fr;
    uint32_t i;
    long f;
    int rc = 0;
    for (i = 0; i < m->n_joints; i++) {
        names[i] = m->joint[i].name;
    }
    if (jcsv_open(&w, path, names, (int)m->n_joints, err, errlen) != 0) {
        return -1;
    }
    for (f = 0; f < r->n_frames && rc == 0; f++) {
        (void)sk_fk(m, &r->poses[f], &fr);
        (void)sk_fk_joints(m, &fr, j);
        for (i = 0; i < m->n_joints; i++) {
            xyz[i * 3U] = j[i].x;
            xyz[i * 3U + 1U] = j[i].y;
            xyz[i * 3U + 2U] = j[i].z;
        }
        rc = jcsv_row(&w, f, (double)f / r->rate_hz, xyz);
    }
    if (jcsv_close(&w) != 0 || rc != 0) {
        snprintf(err, errlen, "%s: write failed", path);
        return -1;
    }
    return 0;
}

int synth_write_pose(const synth_result_t *r, const char *path, char *err, size_t errlen)
{
    const sk_model_t *m = &r->model;
    FILE *f = fopen(path, "w");
    uint32_t s;
    long i;
    if (f == NULL) {
        snprintf(err, errlen, "%s: cannot open for writing", path);
        return -1;
    }
    fprintf(f, "frame,time_s,root.x,root.y,root.z");
    for (s = 0; s < m->n_segments; s++) {
        fprintf(f, ",%s.qw,%s.qx,%s.qy,%s.qz", m->seg[s].name, m->seg[s].name, m->seg[s].name,
                m->seg[s].name);
    }
    fputc('\n', f);
    for (i = 0; i < r->n_frames; i++) {
        const sk_pose_t *p = &r->poses[i];
        fprintf(f, "%ld,%.6f,%.9g,%.9g,%.9g", i, (double)i / r->rate_hz, (double)p->root_m.x,
                (double)p->root_m.y, (double)p->root_m.z);
        for (s = 0; s < m->n_segments; s++) {
            fprintf(f, ",%.9g,%.9g,%.9g,%.9g", (double)p->q[s].w, (double)p->q[s].x,
                    (double)p->q[s].y, (double)p->q[s].z);
        }
        fputc('\n', f);
    }
    if (ferror(f) != 0) {
        fclose(f);
        snprintf(err, errlen, "%s: write failed", path);
        return -1;
    }
    if (fclose(f) != 0) {
        snprintf(err, errlen, "%s: write failed", path);
        return -1;
    }
    return 0;
}

static void json_vec(json_t *j, const char *key, sk_vec3_t v)
{
    json_arr_begin(j, key);
    json_num(j, NULL, (double)v.x);
    json_num(j, NULL, (double)v.y);
    json_num(j, NULL, (double)v.z);
    json_arr_end(j);
}

int synth_write_sidecar(const synth_result_t *r, const char *path, const char *rec_path,
                        char *err, size_t errlen)
{
    const synth_params_t *p = &r->params;
    const synth_stats_t *s = &r->stats;
    FILE *f = fopen(path, "w");
    json_t j;
    int k;
    int rc;
    if (f == NULL) {
        snprintf(err, errlen, "%s: cannot open for writing", path);
        return -1;
    }
    json_init(&j, f);
    json_obj_begin(&j, NULL);
    json_str(&j, "generator", "skeltrack synth");
    json_str(&j, "recording", rec_path != NULL ? rec_path : "");
    json_obj_begin(&j, "params");
    json_str(&j, "model", p->model);
    json_str(&j, "motion", p->motion);
    json_str(&j, "motion_bvh", p->motion_bvh);
    json_num(&j, "seconds", p->seconds);
    json_num(&j, "rate_hz", p->rate_hz);
    json_int(&j, "seed", (long)p->seed);
    json_num(&j, "height_m", p->height_m);
    json_int(&j, "markers", p->n_markers);
    json_num(&j, "noise_mm", p->noise_mm);
    json_num(&j, "wobble_mm", p->wobble_mm);
    json_num(&j, "girth", p->girth);
    json_num(&j, "wrist_deg", p->wrist_deg);
    json_num(&j, "pairs_mm", p->pairs_mm);
    json_num(&j, "shift_mm", p->shift_mm);
    json_num(&j, "occlusion", p->occlusion);
    json_num(&j, "ghosts", p->ghosts);
    json_num(&j, "merge_mm", p->merge_mm);
    json_bool(&j, "cameras", p->cameras);
    json_bool(&j, "landmarks", p->landmarks);
    json_obj_end(&j);
    json_str(&j, "model_name", r->model.name);
    json_num(&j, "model_height_m", (double)r->model.height_m);
    json_int(&j, "frames", r->n_frames);
    json_int(&j, "ghost_slots", r->n_ghost_slots);
    json_arr_begin(&j, "markers");
    for (k = 0; k < r->n_markers; k++) {
        const synth_marker_t *m = &r->markers[k];
        json_obj_begin(&j, NULL);
        json_str(&j, "label", m->label);
        json_int(&j, "point", k);
        json_str(&j, "segment", r->model.seg[m->segment].name);
        json_int(&j, "segment_index", m->segment);
        json_vec(&j, "local_m", m->local_m);
        json_vec(&j, "normal", m->normal);
        json_vec(&j, "shift_dir", m->shift_dir);
        json_num(&j, "shift_max_m", m->shift_max_m);
        json_num(&j, "wobble_max_m", m->wobble_max_m);
        json_obj_end(&j);
    }
    json_arr_end(&j);
    json_obj_begin(&j, "stats");
    json_num(&j, "occluded_fraction", s->occluded_fraction);
    json_num(&j, "occluded_geometric", s->occluded_geometric);
    json_int(&j, "occlusion_runs", s->occlusion_runs);
    json_num(&j, "longest_gap_s", s->longest_gap_s);
    json_num(&j, "ghosts_per_frame", s->ghosts_per_frame);
    json_int(&j, "ghosts_dropped", s->ghosts_dropped);
    json_int(&j, "merged_count", s->merged_count);
    json_num(&j, "max_shift_m", s->max_shift_m);
    json_num(&j, "max_wobble_m", s->max_wobble_m);
    json_num(&j, "rms_wobble_m", s->rms_wobble_m);
    json_num(&j, "noise_rms_m", s->noise_rms_m);
    json_num(&j, "joint_limit_excess_rad", s->joint_limit_excess_rad);
    json_num(&j, "foot_slide_mm_s", s->foot_slide_mm_s);
    json_num(&j, "foot_stance_z_mm", s->foot_stance_z_mm);
    json_num(&j, "foot_slide_max_mm", s->foot_slide_max_mm);
    json_num(&j, "subject_height_m", s->subject_height_m);
    json_obj_end(&j);
    json_obj_end(&j);
    rc = json_finish(&j);
    if (fclose(f) != 0) {
        rc = -1;
    }
    if (rc != 0) {
        snprintf(err, errlen, "%s: write failed", path);
    }
    return rc;
}
