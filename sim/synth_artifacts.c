/*
 * synth_artifacts.c - what a real capture volume does to the markers, and
 * the recording it produces.
 *
 * Per marker and frame: the attachment point (with the slow coat shift)
 * from the truth pose, plus soft-tissue wobble (a damped spring driven by
 * the attachment point's acceleration, saturated at the marker's bound),
 * plus Gaussian measurement noise. Occlusion: first geometric (a marker is
 * seen when at least two of the ten barn cameras face its skin normal with
 * an unobstructed line of sight past the trunk and upper limbs), then
 * calibrated to the requested fraction with heavy-tailed random gap runs.
 * Ghosts are born near the floor around the feet and near the body, some
 * persist for a few frames. Markers closer than merge_mm are reported as
 * one point at their midpoint.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "synth_internal.h"

#define N_CAMS 10
#define GAP_ALPHA 1.4      /* Pareto tail of gap lengths */
#define GAP_MIN_S 0.02
#define GAP_MAX_S 4.0

/* Ten cameras as in the paper's barn (3 x 5 m, 2.5 m high): three in three
 * of the corners and seven along the boundary. */
static void barn_cameras(sk_vec3_t cam[N_CAMS])
{
    static const double corner[3][2] = {{-2.5, -1.5}, {2.5, -1.5}, {2.5, 1.5}};
    int i;
    for (i = 0; i < 3; i++) {
        cam[i] = sk_vec3((float)corner[i][0], (float)corner[i][1], 2.5f);
    }
    for (i = 0; i < 7; i++) {
        /* perimeter coordinate from (-2.5,-1.5) counter-clockwise, 16 m long */
        double s = 1.2 + 2.05 * (double)i;
        double x, y;
        if (s < 5.0) {
            x = -2.5 + s; y = -1.5;
        } else if (s < 8.0) {
            x = 2.5; y = -1.5 + (s - 5.0);
        } else if (s < 13.0) {
            x = 2.5 - (s - 8.0); y = 1.5;
        } else {
            x = -2.5; y = 1.5 - (s - 13.0);
        }
        cam[3 + i] = sk_vec3((float)x, (float)y, 2.5f);
    }
}

/* Squared distance between segments [p1,q1] and [p2,q2] (Ericson 2005). */
static float seg_seg_d2(sk_vec3_t p1, sk_vec3_t q1, sk_vec3_t p2, sk_vec3_t q2)
{
    sk_vec3_t d1 = sk_vec3_sub(q1, p1);
    sk_vec3_t d2 = sk_vec3_sub(q2, p2);
    sk_vec3_t r = sk_vec3_sub(p1, p2);
    float a = sk_vec3_dot(d1, d1);
    float e = sk_vec3_dot(d2, d2);
    float f = sk_vec3_dot(d2, r);
    float s, t;
    if (a <= 1e-12f && e <= 1e-12f) {
        return sk_vec3_dot(r, r);
    }
    if (a <= 1e-12f) {
        s = 0.0f;
        t = f / e;
        t = t < 0.0f ? 0.0f : (t > 1.0f ? 1.0f : t);
    } else {
        float c = sk_vec3_dot(d1, r);
        if (e <= 1e-12f) {
            t = 0.0f;
            s = -c / a;
            s = s < 0.0f ? 0.0f : (s > 1.0f ? 1.0f : s);
        } else {
            float b = sk_vec3_dot(d1, d2);
            float den = a * e - b * b;
            s = den > 1e-12f ? (b * f - c * e) / den : 0.0f;
            s = s < 0.0f ? 0.0f : (s > 1.0f ? 1.0f : s);
            t = (b * s + f) / e;
            if (t < 0.0f) {
                t = 0.0f;
                s = -c / a;
                s = s < 0.0f ? 0.0f : (s > 1.0f ? 1.0f : s);
            } else if (t > 1.0f) {
                t = 1.0f;
                s = (b - c) / a;
                s = s < 0.0f ? 0.0f : (s > 1.0f ? 1.0f : s);
            }
        }
    }
    {
        sk_vec3_t c1 = sk_vec3_add(p1, sk_vec3_scale(d1, s));
        sk_vec3_t c2 = sk_vec3_add(p2, sk_vec3_scale(d2, t));
        return sk_vec3_dist2(c1, c2);
    }
}

typedef struct {
    int marker;
    long start;
    long len;
    int geometric;
} run_t;

typedef struct {
    run_t *v;
    long n, cap;
} runs_t;

static int runs_push(runs_t *r, int marker, long start, long len, int geo)
{
    if (r->n == r->cap) {
        long nc = r->cap > 0 ? r->cap * 2 : 1024;
        run_t *nv = realloc(r->v, (size_t)nc * sizeof *nv);
        if (nv == NULL) {
            return -1;
        }
        r->v = nv;
        r->cap = nc;
    }
    r->v[r->n].marker = marker;
    r->v[r->n].start = start;
    r->v[r->n].len = len;
    r->v[r->n].geometric = geo;
    r->n++;
    return 0;
}

static void shuffle_runs(runs_t *r, synth_rng_t *g)
{
    long i;
    for (i = r->n - 1; i > 0; i--) {
        long j = (long)(synth_rng_uniform(g) * (double)(i + 1));
        run_t t;
        if (j > i) {
            j = i;
        }
        t = r->v[i];
        r->v[i] = r->v[j];
        r->v[j] = t;
    }
}

/* Relative gap propensity of a marker: distal limbs are hidden by the other
 * legs and the belly more often than the back (the paper's barn; Table II's
 * feet measure is the hard one). */
static double gap_factor(const sk_model_t *m, const synth_marker_t *mk)
{
    const sk_segment_t *s = &m->seg[mk->segment];
    double f;
    if (s->role == (uint8_t)SK_ROLE_TRUNK) {
        f = mk->normal.z < 0.0f ? 1.4 : 0.6;
    } else if (s->role == (uint8_t)SK_ROLE_HEAD || s->role == (uint8_t)SK_ROLE_NECK) {
        f = 0.8;
    } else {
        f = s->limb_level >= 2U ? 1.6 : 1.1;
    }
    if (m->body == (uint32_t)SK_BODY_QUADRUPED && s->side != 0 && mk->normal.y * (float)s->side < 0.0f) {
        f *= 1.3; /* medial side of a leg: between the legs */
    }
    return f;
}

static double gap_len_s(synth_rng_t *g)
{
    double u = 1.0 - synth_rng_uniform(g);
    double L = GAP_MIN_S * pow(u, -1.0 / GAP_ALPHA);
    return L > GAP_MAX_S ? GAP_MAX_S : L;
}

static double gap_mean_s(void)
{
    return GAP_MIN_S + (GAP_MIN_S - pow(GAP_MIN_S, GAP_ALPHA) * pow(GAP_MAX_S, 1.0 - GAP_ALPHA)) /
                           (GAP_ALPHA - 1.0);
}

static long poisson(synth_rng_t *g, double lambda)
{
    double L = exp(-lambda);
    double p = 1.0;
    long k = 0;
    do {
        k++;
        p *= synth_rng_uniform(g);
    } while (p > L && k < 1000);
    return k - 1;
}

static double clampd_art(double v, double lo, double hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

typedef struct {
    long left;        /* frames still to live; 0 = free slot */
    int anchor;       /* marker it rides (-1: fixed in the world) */
    sk_vec3_t pos;    /* world position, or offset from the anchor marker */
} ghost_t;

int synth_artifacts(synth_result_t *out, char *err, size_t errlen)
{
    const sk_model_t *m = &out->model;
    const long nf = out->n_frames;
    const int K = out->n_markers;
    const double rate = out->rate_hz;
    const double dt = 1.0 / rate;
    const synth_params_t *p = &out->params;
    float *clean = NULL;   /* nf*K*3 attachment points incl. shift */
    float *wob = NULL;     /* nf*K*3 wobble */
    float *nrm = NULL;     /* nf*K*3 world normals (for visibility) */
    unsigned char *geo = NULL;
    runs_t runs = {NULL, 0, 0};
    ghost_t *gh = NULL;
    sk_vec3_t cam[N_CAMS];
    int blockers[SK_MAX_SEGMENTS];
    int n_block = 0;
    int feet[8];
    int n_feet = 0;
    int slots;
    long f;
    int k;
    uint32_t s;
    synth_rng_t go, gg, gn;
    double hidden = 0.0;
    double target;
    double wob2 = 0.0, wobmax = 0.0, noise2 = 0.0;
    long n_noise = 0;
    long ghost_samples = 0;
    int rc = -1;

    synth_rng_seed(&go, p->seed, SYNTH_STREAM_OCCLUSION);
    synth_rng_seed(&gg, p->seed, SYNTH_STREAM_GHOSTS);
    synth_rng_seed(&gn, p->seed, SYNTH_STREAM_NOISE);
    slots = p->ghosts > 0.0 ? (int)ceil(p->ghosts + 4.0 * sqrt(p->ghosts) + 2.0) : 0;
    out->n_ghost_slots = slots;
    clean = malloc((size_t)nf * (size_t)K * 3U * sizeof(float));
    wob = calloc((size_t)nf * (size_t)K * 3U, sizeof(float));
    nrm = malloc((size_t)nf * (size_t)K * 3U * sizeof(float));
    geo = calloc((size_t)nf * (size_t)K, 1U);
    out->occluded = calloc((size_t)nf * (size_t)K, 1U);
    out->merged = calloc((size_t)nf * (size_t)K, 1U);
    gh = calloc((size_t)(slots > 0 ? slots : 1), sizeof *gh);
    if (clean == NULL || wob == NULL || nrm == NULL || geo == NULL || out->occluded == NULL ||
        out->merged == NULL || gh == NULL) {
        snprintf(err, errlen, "out of memory");
        goto done;
    }
    if (rec_alloc(&out->rec, K + slots, nf) != 0) {
        snprintf(err, errlen, "out of memory for the recording");
        goto done;
    }
    out->rec.rate_hz = rate;
    snprintf(out->rec.format, sizeof out->rec.format, "C3D");
    snprintf(out->rec.units, sizeof out->rec.units, "m");
    out->rec.first_frame = 1;
    for (k = 0; k < K; k++) {
        snprintf(out->rec.points[k].label, REC_LABEL_LEN, "%s", out->markers[k].label);
        out->rec.points[k].kind = REC_MARKER;
    }
    for (k = 0; k < slots; k++) {
        snprintf(out->rec.points[K + k].label, REC_LABEL_LEN, "*%d", k);
        out->rec.points[K + k].kind = REC_UNLABELED;
    }
    for (s = 0; s < m->n_segments; s++) {
        const sk_segment_t *sg = &m->seg[s];
        if (sg->role == (uint8_t)SK_ROLE_TRUNK || sg->role == (uint8_t)SK_ROLE_NECK || sg->limb_level == 1U) {
            blockers[n_block++] = (int)s;
        }
        if (sg->limb_level == 3U && n_feet < 8) {
            feet[n_feet++] = (int)s;
        }
    }
    barn_cameras(cam);

    /* 1. attachment points and normals */
    for (f = 0; f < nf; f++) {
        sk_frames_t fr;
        double t = (double)f * dt;
        (void)sk_fk(m, &out->poses[f], &fr);
        for (k = 0; k < K; k++) {
            const synth_marker_t *mk = &out->markers[k];
            sk_vec3_t loc = sk_vec3_add(mk->local_m, synth_shift_at(out, k, t));
            sk_vec3_t w = sk_frames_point(&fr, (uint32_t)mk->segment, loc);
            sk_vec3_t n = sk_mat3_mulv(fr.rmat[mk->segment], mk->normal);
            float *c = clean + ((size_t)f * (size_t)K + (size_t)k) * 3U;
            float *nn = nrm + ((size_t)f * (size_t)K + (size_t)k) * 3U;
            c[0] = w.x; c[1] = w.y; c[2] = w.z;
            nn[0] = n.x; nn[1] = n.y; nn[2] = n.z;
        }
        /* 2. geometric visibility, every ~10 ms */
        if (p->cameras != 0) {
            long step = (long)(rate / 100.0 + 0.5);
            if (step < 1) {
                step = 1;
            }
            if (f % step == 0) {
                sk_vec3_t ba[SK_MAX_SEGMENTS], bb[SK_MAX_SEGMENTS];
                float br2[SK_MAX_SEGMENTS];
                int b;
                for (b = 0; b < n_block; b++) {
                    sk_frames_bone(m, &fr, (uint32_t)blockers[b], &ba[b], &bb[b]);
                    br2[b] = 0.85f * m->seg[blockers[b]].radius_m;
                    br2[b] *= br2[b];
                }
                for (k = 0; k < K; k++) {
                    const float *c = clean + ((size_t)f * (size_t)K + (size_t)k) * 3U;
                    const float *nn = nrm + ((size_t)f * (size_t)K + (size_t)k) * 3U;
                    sk_vec3_t pm = sk_vec3(c[0], c[1], c[2]);
                    sk_vec3_t nv = sk_vec3(nn[0], nn[1], nn[2]);
                    sk_vec3_t p0 = sk_vec3_add(pm, sk_vec3_scale(nv, 0.01f));
                    int seen = 0;
                    int ci;
                    for (ci = 0; ci < N_CAMS && seen < 2; ci++) {
                        sk_vec3_t d = sk_vec3_sub(cam[ci], pm);
                        float dn = sk_vec3_norm(d);
                        int blocked = 0;
                        if (!(sk_vec3_dot(d, nv) > 0.1f * dn)) {
                            continue; /* skin faces away from this camera */
                        }
                        for (b = 0; b < n_block && !blocked; b++) {
                            if (blockers[b] == out->markers[k].segment) {
                                continue;
                            }
                            if (seg_seg_d2(p0, cam[ci], ba[b], bb[b]) < br2[b]) {
                                blocked = 1;
                            }
                        }
                        if (!blocked) {
                            seen++;
                        }
                    }
                    geo[f * K + k] = (unsigned char)(seen < 2);
                }
            } else {
                memcpy(geo + f * K, geo + (f - 1) * K, (size_t)K);
            }
        }
    }

    /* 3. soft-tissue wobble: damped spring (10 Hz, zeta 0.4) driven by the
     * attachment acceleration, saturated at the marker's bound */
    {
        const double wn = 2.0 * SYNTH_PI * 10.0;
        const double zeta = 0.4;
        const double xref = 1.0e-3;
        const int sub = 4;
        for (k = 0; k < K; k++) {
            double x[3] = {0, 0, 0}, v[3] = {0, 0, 0};
            double A = out->markers[k].wobble_max_m;
            for (f = 0; f < nf; f++) {
                double acc[3] = {0, 0, 0};
                double xn;
                int a, it;
                if (f > 0 && f + 1 < nf) {
                    for (a = 0; a < 3; a++) {
                        acc[a] = ((double)clean[((f + 1) * K + k) * 3 + a] - 2.0 * (double)clean[(f * K + k) * 3 + a] +
                                  (double)clean[((f - 1) * K + k) * 3 + a]) * rate * rate;
                    }
                }
                for (it = 0; it < sub; it++) {
                    double h = dt / (double)sub;
                    for (a = 0; a < 3; a++) {
                        v[a] += h * (-wn * wn * x[a] - 2.0 * zeta * wn * v[a] - acc[a]);
                        x[a] += h * v[a];
                    }
                }
                xn = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
                if (xn > 1e-12 && A > 0.0) {
                    double sc = A * tanh(xn / xref) / xn;
                    float *w = wob + ((size_t)f * (size_t)K + (size_t)k) * 3U;
                    double wl;
                    w[0] = (float)(x[0] * sc);
                    w[1] = (float)(x[1] * sc);
                    w[2] = (float)(x[2] * sc);
                    wl = A * tanh(xn / xref);
                    wob2 += wl * wl;
                    if (wl > wobmax) {
                        wobmax = wl;
                    }
                }
            }
        }
    }

    /* 4. occlusion: geometric runs, then calibration to the target */
    target = p->occlusion * (double)nf * (double)K;
    {
        double geo_n = 0.0;
        for (k = 0; k < K; k++) {
            long st = -1;
            for (f = 0; f <= nf; f++) {
                int h = f < nf && geo[f * K + k];
                if (h && st < 0) {
                    st = f;
                } else if (!h && st >= 0) {
                    if (runs_push(&runs, k, st, f - st, 1) != 0) {
                        snprintf(err, errlen, "out of memory");
                        goto done;
                    }
                    geo_n += (double)(f - st);
                    st = -1;
                }
            }
        }
        out->stats.occluded_geometric = geo_n / ((double)nf * (double)K);
        if (geo_n > target) {
            /* more hidden than asked: keep geometric gaps (in random order)
             * up to the target, the rest become visible */
            long i;
            shuffle_runs(&runs, &go);
            for (i = 0; i < runs.n; i++) {
                const run_t *r = &runs.v[i];
                if (hidden + (double)r->len <= target * 1.01) {
                    long q;
                    for (q = 0; q < r->len; q++) {
                        out->occluded[(r->start + q) * K + r->marker] = 1;
                    }
                    hidden += (double)r->len;
                    out->stats.occlusion_runs++;
                }
            }
        } else {
            /* all geometric gaps, then random heavy-tailed gaps (a two-state
             * renewal process per marker: Pareto gap lengths, exponential
             * visible stretches) accepted in random order until the target */
            double need = (target - geo_n) / ((double)nf * (double)K);
            double fsum = 0.0;
            long i;
            long first_random;
            for (i = 0; i < runs.n; i++) {
                const run_t *r = &runs.v[i];
                long q;
                for (q = 0; q < r->len; q++) {
                    out->occluded[(r->start + q) * K + r->marker] = 1;
                }
                out->stats.occlusion_runs++;
            }
            hidden = geo_n;
            for (k = 0; k < K; k++) {
                fsum += gap_factor(m, &out->markers[k]);
            }
            first_random = runs.n;
            for (k = 0; k < K && need > 0.0; k++) {
                double pm = 1.6 * need * gap_factor(m, &out->markers[k]) * (double)K / fsum;
                double mo = gap_mean_s();
                double mv;
                double t = 0.0;
                double T = (double)nf * dt;
                if (pm > 0.95) {
                    pm = 0.95;
                }
                mv = mo * (1.0 - pm) / pm;
                t = -log(1.0 - synth_rng_uniform(&go)) * mv * synth_rng_uniform(&go);
                while (t < T) {
                    double L = gap_len_s(&go);
                    long st = (long)(t * rate);
                    long ln = (long)(L * rate + 0.5);
                    if (ln < 1) {
                        ln = 1;
                    }
                    if (st + ln > nf) {
                        ln = nf - st;
                    }
                    if (ln > 0 && runs_push(&runs, k, st, ln, 0) != 0) {
                        snprintf(err, errlen, "out of memory");
                        goto done;
                    }
                    t += L - log(1.0 - synth_rng_uniform(&go)) * mv;
                }
            }
            /* shuffle only the random candidates */
            {
                runs_t tail;
                tail.v = runs.v + first_random;
                tail.n = runs.n - first_random;
                tail.cap = tail.n;
                shuffle_runs(&tail, &go);
            }
            for (i = first_random; i < runs.n && hidden < target * 0.995; i++) {
                const run_t *r = &runs.v[i];
                long q, add = 0;
                for (q = 0; q < r->len; q++) {
                    add += out->occluded[(r->start + q) * K + r->marker] == 0;
                }
                if (add > 0 && hidden + (double)add <= target * 1.02) {
                    for (q = 0; q < r->len; q++) {
                        out->occluded[(r->start + q) * K + r->marker] = 1;
                    }
                    hidden += (double)add;
                    out->stats.occlusion_runs++;
                }
            }
        }
    }

    /* 5. positions with noise; 6. merging; 7. ghosts */
    {
        double ev_len;
        double lambda;
        const double sigma = p->noise_mm * 1e-3;
        const double merge2 = p->merge_mm * 1e-3 * p->merge_mm * 1e-3;
        /* ghost lifetimes: 60 % one frame, 30 % a few frames (2 + geometric,
         * mean ~7.5), 10 % persistent reflections of 0.1-0.3 s */
        ev_len = 0.6 * 1.0 + 0.3 * (2.0 + 1.0 / (exp(1.0 / 6.0) - 1.0)) + 0.1 * 0.2 * rate;
        lambda = p->ghosts / ev_len;
        for (f = 0; f < nf; f++) {
            int i, j;
            for (k = 0; k < K; k++) {
                float *o = rec_at(&out->rec, f, k);
                const float *c = clean + ((size_t)f * (size_t)K + (size_t)k) * 3U;
                const float *w = wob + ((size_t)f * (size_t)K + (size_t)k) * 3U;
                double nx = sigma * synth_rng_gauss(&gn);
                double ny = sigma * synth_rng_gauss(&gn);
                double nz = sigma * synth_rng_gauss(&gn);
                if (out->occluded[f * K + k]) {
                    continue;
                }
                o[0] = (float)((double)c[0] + (double)w[0] + nx);
                o[1] = (float)((double)c[1] + (double)w[1] + ny);
                o[2] = (float)((double)c[2] + (double)w[2] + nz);
                noise2 += nx * nx + ny * ny + nz * nz;
                n_noise++;
            }
            if (merge2 > 0.0) {
                for (i = 0; i < K; i++) {
                    float *a = rec_at(&out->rec, f, i);
                    if (!isfinite(a[0])) {
                        continue;
                    }
                    for (j = i + 1; j < K; j++) {
                        float *b = rec_at(&out->rec, f, j);
                        double dx, dy, dz;
                        if (!isfinite(b[0])) {
                            continue;
                        }
                        dx = (double)(a[0] - b[0]);
                        dy = (double)(a[1] - b[1]);
                        dz = (double)(a[2] - b[2]);
                        if (dx * dx + dy * dy + dz * dz < merge2) {
                            a[0] = 0.5f * (a[0] + b[0]);
                            a[1] = 0.5f * (a[1] + b[1]);
                            a[2] = 0.5f * (a[2] + b[2]);
                            b[0] = b[1] = b[2] = NAN;
                            out->merged[f * K + j] = 1;
                            out->stats.merged_count++;
                        }
                    }
                }
            }
            if (slots > 0) {
                /* Births follow the asked rate with a slow feedback on the
                 * samples produced so far: 10 % of the ghosts live 0.1-0.3 s
                 * and carry ~70 % of the samples, so an open-loop Poisson
                 * process missed the asked rate by +-10-15 % over 20-40 s
                 * (e.g. 0.44 for 0.5). The feedback window is 2 s. */
                double win = 2.0 * rate * p->ghosts;
                double corr = 1.0 + (p->ghosts * (double)f - (double)ghost_samples) / (win > 1.0 ? win : 1.0);
                long births = poisson(&gg, lambda * clampd_art(corr, 0.0, 3.0));
                long bi;
                for (bi = 0; bi < births; bi++) {
                    int sl = -1;
                    double u = synth_rng_uniform(&gg);
                    ghost_t *G;
                    for (i = 0; i < slots && sl < 0; i++) {
                        if (gh[i].left == 0) {
                            sl = i;
                        }
                    }
                    if (sl < 0) {
                        out->stats.ghosts_dropped++;
                        continue;
                    }
                    G = &gh[sl];
                    G->left = u < 0.6   ? 1
                              : u < 0.9 ? 2 + (long)(-log(1.0 - synth_rng_uniform(&gg)) * 6.0)
                                        : (long)(synth_rng_range(&gg, 0.1, 0.3) * rate + 0.5);
                    if (G->left < 1) {
                        G->left = 1;
                    }
                    if (synth_rng_uniform(&gg) < 0.5 && n_feet > 0) {
                        /* floor reflection near a foot */
                        sk_frames_t fr;
                        sk_vec3_t fb, fe;
                        double r = synth_rng_range(&gg, 0.02, 0.25) * (double)m->height_m / 0.9;
                        double a = synth_rng_range(&gg, 0.0, 2.0 * SYNTH_PI);
                        (void)sk_fk(m, &out->poses[f], &fr);
                        sk_frames_bone(m, &fr, (uint32_t)feet[synth_rng_int(&gg, n_feet)], &fb, &fe);
                        G->anchor = -1;
                        G->pos = sk_vec3(fe.x + (float)(r * cos(a)), fe.y + (float)(r * sin(a)),
                                         (float)synth_rng_range(&gg, 0.0, 0.01));
                    } else {
                        /* spurious reflection close to the body, riding it */
                        double r = synth_rng_range(&gg, 0.02, 0.12);
                        sk_vec3_t d = sk_vec3((float)synth_rng_gauss(&gg), (float)synth_rng_gauss(&gg),
                                              (float)synth_rng_gauss(&gg));
                        (void)sk_vec3_normalize(d, &d);
                        G->anchor = synth_rng_int(&gg, K);
                        G->pos = sk_vec3_scale(d, (float)r);
                    }
                }
                for (i = 0; i < slots; i++) {
                    ghost_t *G = &gh[i];
                    float *o = rec_at(&out->rec, f, K + i);
                    sk_vec3_t q;
                    if (G->left <= 0) {
                        continue;
                    }
                    if (G->anchor >= 0) {
                        const float *c = clean + ((size_t)f * (size_t)K + (size_t)G->anchor) * 3U;
                        q = sk_vec3_add(sk_vec3(c[0], c[1], c[2]), G->pos);
                    } else {
                        q = G->pos;
                    }
                    o[0] = (float)((double)q.x + sigma * synth_rng_gauss(&gn));
                    o[1] = (float)((double)q.y + sigma * synth_rng_gauss(&gn));
                    o[2] = (float)((double)q.z + sigma * synth_rng_gauss(&gn));
                    ghost_samples++;
                    G->left--;
                }
            }
        }
    }
    /* statistics actually produced */
    {
        long occ = 0;
        long i;
        double longest = 0.0;
        for (i = 0; i < nf * K; i++) {
            occ += out->occluded[i];
        }
        out->stats.occluded_fraction = (double)occ / ((double)nf * (double)K);
        for (k = 0; k < K; k++) {
            long run = 0;
            for (f = 0; f < nf; f++) {
                run = out->occluded[f * K + k] ? run + 1 : 0;
                if ((double)run * dt > longest) {
                    longest = (double)run * dt;
                }
            }
        }
        out->stats.longest_gap_s = longest;
        out->stats.ghosts_per_frame = (double)ghost_samples / (double)nf;
        out->stats.max_wobble_m = wobmax;
        out->stats.rms_wobble_m = sqrt(wob2 / ((double)nf * (double)K));
        out->stats.noise_rms_m = n_noise > 0 ? sqrt(noise2 / (3.0 * (double)n_noise)) : 0.0;
        for (k = 0; k < K; k++) {
            sk_vec3_t sv = synth_shift_at(out, k, (double)(nf - 1) * dt);
            double sn = (double)sk_vec3_norm(sv);
            if (sn > out->stats.max_shift_m) {
                out->stats.max_shift_m = sn;
            }
        }
    }
    rc = 0;
done:
    free(clean);
    free(wob);
    free(nrm);
    free(geo);
    free(runs.v);
    free(gh);
    return rc;
}
