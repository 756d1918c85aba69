/*
 * seed_gen.c - small seed inputs for the fuzz targets (tools/fuzz.sh):
 *   OUT/corpus_fuzz_c3d/synth_*.c3d    short synthetic recordings (sheep, human)
 *   OUT/corpus_fuzz_trc/synth_*.trc    the same as TRC
*   OUT/corpus_fuzz_modelfile/NAME.model  the built-in models (modelfile_write)
*   OUT/corpus_fuzz_tracker/NAME.bin      frames of short synthetic recordings in
 *                                      the input format of fuzz_tracker.c
 *   OUT/corpus_fuzz_wire/NAME.skw         wire packets (frames, a result, end),
 *                                      one alone and several back to back
 *   OUT/corpus_fuzz_posedb/NAME.bin       a model byte, then a pose database of
 *                                      a few rotated rest poses
 * Usage: seed_gen OUT   (the directories must exist)
 * Host tooling, not a fuzz target (its name does not start with fuzz_).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "modelfile.h"
#include "rec.h"
#include "synth.h"
#include "sk_wire.h"
#include "skeltrack/sk_skeleton.h"
#include "skeltrack/sk_posedb.h"

static FILE *open_out(const char *dir, const char *sub, const char *name)
{
    char path[1024];
    FILE *f;
    snprintf(path, sizeof path, "%s/%s/%s", dir, sub, name);
    f = fopen(path, "wb");
    if (f == NULL) {
        fprintf(stderr, "seed_gen: cannot write %s\n", path);
        exit(1);
    }
    return f;
}

static void put_i16(FILE *f, double v_m)
{
    long mm = lround(v_m * 1000.0);
    uint16_t u;
    if (mm > 32767) mm = 32767;
    if (mm < -32768) mm = -32768;
    u = (uint16_t)(int16_t)mm;
    fputc(u & 0xFF, f);
    fputc(u >> 8, f);
}

/* The recording's present points, frame by frame, in fuzz_tracker's format.
 * cfg: its configuration byte; every `bad_every`-th frame (0: none) gets a
 * special value in one point and a repeated time. */
static void write_tracker_seed(const char *dir, const char *name, const rec_t *r, long n_frames, int cfg,
                               int bad_every)
{
    FILE *f = open_out(dir, "corpus_fuzz_tracker", name);
    long fr;
    fputc(cfg, f);
    fputc(64, f); /* height: the model's */
    for (fr = 0; fr < n_frames && fr < r->n_frames; fr++) {
        int p, n = 0, k = 0;
        int bad = bad_every > 0 && fr > 0 && (fr % bad_every) == 0;
        for (p = 0; p < r->n_points; p++) n += rec_present(r, fr, p);
        if (n > 128) n = 128;
        fputc(n, f);
        fputc(bad ? 4 : 0, f); /* time: one period, or the same again */
        fputc(0, f);           /* points one by one */
        for (p = 0; p < r->n_points && k < n; p++) {
            const float *x;
            if (!rec_present(r, fr, p)) continue;
            x = rec_at_c(r, fr, p);
            fputc((bad && k == 0) ? 0xF0 + (int)(fr % 8) : 0, f);
            put_i16(f, x[0]);
            put_i16(f, x[1]);
            put_i16(f, x[2]);
            k++;
        }
    }
    fclose(f);
}

static void synth_one(const char *dir, const char *model, double seconds, uint64_t seed, synth_result_t *out)
{
    synth_params_t p;
    char err[256];
    synth_params_default(&p, model);
    snprintf(p.model, sizeof p.model, "%s", model);
    p.seconds = seconds;
    p.seed = seed;
    if (synth_run(&p, out, err, sizeof err) != 0) {
        fprintf(stderr, "seed_gen: synth %s: %s\n", model, err);
        exit(1);
    }
    (void)dir;
}

/* Wire seeds: frame packets of the first frames of r, then a result packet
 * labeling them, then the end packet; and the first frame alone. */
static void write_wire_seeds(const char *dir, const rec_t *r)
{
    static uint8_t pkt[SK_WIRE_MAX_BYTES];
    static float xyz[3 * SK_WIRE_MAX_POINTS];
    static sk_result_t res;
    FILE *all = open_out(dir, "corpus_fuzz_wire", "stream.skw");
    long fr;
    size_t len = 0;
    uint32_t n = 0;
    for (fr = 0; fr < 6 && fr < r->n_frames; fr++) {
        int p;
        n = 0;
        for (p = 0; p < r->n_points && n < SK_WIRE_MAX_POINTS; p++) {
            if (!rec_present(r, fr, p)) continue;
            memcpy(&xyz[3 * n], rec_at_c(r, fr, p), 3 * sizeof(float));
            n++;
        }
        if (sk_wire_encode_frame(pkt, sizeof pkt, (uint32_t)fr, (int64_t)fr * 3333, n, xyz, &len) != SK_OK) exit(1);
        fwrite(pkt, 1, len, all);
        if (fr == 0) {
            FILE *one = open_out(dir, "corpus_fuzz_wire", "frame.skw");
            fwrite(pkt, 1, len, one);
            fclose(one);
        }
    }
    memset(&res, 0, sizeof res);
    res.n_obs = n;
    res.n_markers = n;
    for (uint32_t i = 0; i < n; i++) {
        res.label[i] = (int16_t)((i % 5U == 4U) ? SK_LABEL_GHOST : (int16_t)i);
        if (res.label[i] >= 0) res.n_labeled++; else res.n_ghosts++;
    }
    res.pose_valid = true;
    {
        const sk_model_t *m = sk_model_builtin("sheep");
        if (m == NULL) exit(1);
        sk_pose_rest(m, &res.pose);
        res.n_joints = m->n_joints;
        if (sk_wire_encode_result(pkt, sizeof pkt, 5U, &res, m->n_segments, &len) != SK_OK) exit(1);
    }
    fwrite(pkt, 1, len, all);
    {
        FILE *one = open_out(dir, "corpus_fuzz_wire", "result.skw");
        fwrite(pkt, 1, len, one);
        fclose(one);
    }
    if (sk_wire_encode_end(pkt, sizeof pkt, 6U, &len) != SK_OK) exit(1);
    fwrite(pkt, 1, len, all);
    fclose(all);
}

/* Pose-database seeds: byte 0 selects the model (fuzz_posedb.c), then a
 * database of 6 poses: the rest pose with each segment in turn bent. */
static void write_posedb_seed(const char *dir, const char *model, int sel)
{
    static uint8_t rec[6][SK_POSEDB_RECORD_BYTES(SK_MAX_SEGMENTS)];
    uint8_t hdr[SK_POSEDB_HEADER_BYTES];
    const sk_model_t *m = sk_model_builtin(model);
    uint32_t rb, crc = 0;
    int k;
    FILE *f;
    char name[64];
    if (m == NULL) exit(1);
    rb = SK_POSEDB_RECORD_BYTES(m->n_segments);
    for (k = 0; k < 6; k++) {
        sk_pose_t p;
        sk_pose_rest(m, &p);
        p.q[(uint32_t)(k + 1) % m->n_segments] = sk_quat_from_axis_angle(sk_vec3(1.0f, 0.0f, 0.0f), 0.3f * (float)k);
        if (sk_posedb_record_write(rec[k], sizeof rec[k], m, &p) != SK_OK) exit(1);
        crc = sk_posedb_crc32(crc, rec[k], rb);
    }
    if (sk_posedb_header_write(hdr, m, 6U, 0.05f, crc) != SK_OK) exit(1);
    snprintf(name, sizeof name, "%s.bin", model);
    f = open_out(dir, "corpus_fuzz_posedb", name);
    fputc(sel, f);
    fwrite(hdr, 1, sizeof hdr, f);
    for (k = 0; k < 6; k++) fwrite(rec[k], 1, rb, f);
    fclose(f);
}

int main(int argc, char **argv)
{
    const char *dir;
    char path[1024], err[256];
    synth_result_t rs, rh;
    uint32_t i;
    rec_t cut;
    if (argc != 2) {
        fprintf(stderr, "usage: seed_gen OUT\n");
        return 2;
    }
    dir = argv[1];
    /* models */
    for (i = 0; i < sk_model_builtin_count(); i++) {
        const sk_model_t *m = sk_model_builtin_at(i);
        snprintf(path, sizeof path, "%s/corpus_fuzz_modelfile/%s.model", dir, m->name);
        if (modelfile_write(path, m, err, sizeof err) != 0) {
            fprintf(stderr, "seed_gen: %s\n", err);
            return 1;
        }
    }
    synth_one(dir, "sheep", 1.0, 11, &rs);
    synth_one(dir, "human", 2.0, 12, &rh);
    /* readers: the first frames only, so the seeds stay small */
    {
        const synth_result_t *src[2] = {&rs, &rh};
        const char *nm[2] = {"sheep", "human"};
        int k;
        for (k = 0; k < 2; k++) {
            long nf = 20, fr;
            if (rec_alloc(&cut, src[k]->rec.n_points, nf) != 0) return 1;
            cut.rate_hz = src[k]->rec.rate_hz;
            memcpy(cut.points, src[k]->rec.points, sizeof(rec_point_t) * (size_t)cut.n_points);
            snprintf(cut.units, sizeof cut.units, "%s", src[k]->rec.units);
            for (fr = 0; fr < nf; fr++) {
                memcpy(rec_at(&cut, fr, 0), rec_at_c(&src[k]->rec, fr, 0),
                       sizeof(float) * 3 * (size_t)cut.n_points);
            }
            snprintf(path, sizeof path, "%s/corpus_fuzz_c3d/synth_%s.c3d", dir, nm[k]);
            if (rec_write_c3d(path, &cut, err, sizeof err) != 0) {
                fprintf(stderr, "seed_gen: %s\n", err);
                return 1;
            }
            snprintf(path, sizeof path, "%s/corpus_fuzz_trc/synth_%s.trc", dir, nm[k]);
            if (rec_write_trc(path, &cut, err, sizeof err) != 0) {
                fprintf(stderr, "seed_gen: %s\n", err);
                return 1;
            }
            rec_free(&cut);
        }
    }
    /* tracker: cfg bit 0 model (1 human), bits 1-2 start (2: tpose, 0: rest
     * pose, 1: k-means for the sheep), bits 4-7 period - 1 in ms (human 100 Hz: 9; sheep ~300 Hz: 2) */
    write_tracker_seed(dir, "human_tpose.bin", &rh.rec, 40, 1 | (2 << 1) | (9 << 4), 0);
    write_tracker_seed(dir, "human_tpose_bad.bin", &rh.rec, 40, 1 | (2 << 1) | (9 << 4), 7);
    write_tracker_seed(dir, "human_rest.bin", &rh.rec, 60, 1 | (0 << 1) | (9 << 4), 0);
    write_tracker_seed(dir, "sheep_rest.bin", &rs.rec, 120, 0 | (0 << 1) | (2 << 4), 0);
    write_tracker_seed(dir, "sheep_rest_noupdate.bin", &rs.rec, 60, 0 | (0 << 1) | 8 | (2 << 4), 11);
    write_tracker_seed(dir, "sheep_tpose.bin", &rs.rec, 30, 0 | (2 << 1) | (2 << 4), 0);
    write_tracker_seed(dir, "sheep_kmeans.bin", &rs.rec, 8, 0 | (1 << 1) | (2 << 4), 0);
    /* the rest-pose cloud, drifting, for both models; then a reset and more */
    {
        int k, fr;
        for (k = 0; k < 2; k++) {
            FILE *f = open_out(dir, "corpus_fuzz_tracker", k ? "human_restcloud.bin" : "sheep_restcloud.bin");
            fputc(k | (0 << 1) | (4 << 4), f);
            fputc(64, f);
            for (fr = 0; fr < 80; fr++) {
                if (fr == 50) fputc(255, f); /* reset */
                fputc(127, f);
                fputc(fr == 30 ? 5 | (3 << 3) : 0, f);
                fputc(2 | ((fr % 5) << 2), f);
                fputc(0, f);
                put_i16(f, 0.001 * fr);
                put_i16(f, 0.0);
                put_i16(f, 0.0);
            }
            fclose(f);
        }
    }
    write_wire_seeds(dir, &rs.rec);
    write_posedb_seed(dir, "human", 6);
    write_posedb_seed(dir, "sheep", 1);
    synth_result_free(&rs);
    synth_result_free(&rh);
    return 0;
}
