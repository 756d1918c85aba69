/*
 * cmd_track.c - `skeltrack track`: label and solve a recording online.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "errfmt.h"
#include "modelfile.h"
#include "track.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: skeltrack track --model M --init tpose|kmeans|posedb|oracle [--posedb DB] [--no-update] [--no-init-hold]\n"
            "                       --in REC.(c3d|trc) [--in-extra CLUTTER.trc] [--out LABELED.(c3d|trc)]\n"
            "                       [--bvh SKEL.bvh] [--joints JOINTS.csv] [--truth TRUTH.csv]\n"
            "                       [--report REPORT.json] [--frame-log FRAMES.csv] [--seed N] [--up auto|x|y|z|-x|-y|-z]\n"
            "                       [--height M] [--size-rounds N] [--length-scale F] [--max-frames N] [--quiet]\n"
            "The input's labels never reach the tracker: each frame is shuffled (--seed). When the\n"
            "labels are meaningful the result is scored against them; --truth adds joint errors.\n"
            "--frame-log writes one CSV row a frame: status, flags, point counts, f(C_t) and lambda_50.\n"
            "--init posedb reads --posedb DB (default: posedb/<model>.skdb next to this program, else\n"
            "build/posedb/<model>.skdb; `make posedb` builds them; docs/posedb.md); --window N tracks\n"
            "its candidates over N frames and keeps the lowest lambda (paper IV-A; default 1).\n"
            "The database also gives a lost limb's search its starts (docs/algorithms.md 3.1b); with\n"
            "another --init, --posedb DB gives it that database (none by default).\n"
            "The standing start also fits the model held to its template (feet flat, wrists straight,\n"
            "heading of the free fit) and keeps that fit when it explains the points within 4 mm RMS\n"
            "of the free fit; --no-init-hold keeps the free fit alone (docs/algorithms.md 8.1;\n"
            "--init-hold, the default, is still accepted).\n"
            "After a standing start the model's size is refined from the first seconds of motion, in rounds of\n"
            "at least 2 s (docs/algorithms.md 6.4); --size-rounds N sets how many (default 3; 0 = off;\n"
            "none by default after --init oracle or with --height).\n"
            "The tracking step's distances (gates, tolerances) are set for a human-sized body and scaled\n"
            "by sqrt(model height / 1.75 m) for a biped, sqrt(height / 0.70 m) for a quadruped (1 for the\n"
            "built-in models); --length-scale F sets the scale instead (docs/algorithms.md 3.7).\n");
}

static int parse_up(const char *s, int *axis, int *sign)
{
    int neg = 0;
    if (strcmp(s, "auto") == 0) {
        *axis = -1;
        return 0;
    }
    if (s[0] == '-' || s[0] == '+') {
        neg = s[0] == '-';
        s++;
    }
    if (s[0] < 'x' || s[0] > 'z' || s[1] != '\0') return -1;
    *axis = s[0] - 'x';
    *sign = neg ? -1 : 1;
    return 0;
}

int cmd_track(int argc, char **argv)
{
    track_opts_t o;
    track_summary_t s;
    static sk_model_t model;
    const char *model_name = NULL;
    char err[512];
    int i;
    track_opts_default(&o);
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = (i + 1 < argc) ? argv[i + 1] : NULL;
#define NEEDV CLI_NEEDV("track")
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return 0; }
        else if (!strcmp(a, "--model")) { NEEDV; model_name = v; }
        else if (!strcmp(a, "--init")) { NEEDV; o.init = v; }
        else if (!strcmp(a, "--posedb")) { NEEDV; o.posedb = v; }
        else if (!strcmp(a, "--window")) {
            long wv;
            NEEDV;
            if (sim_parse_long(v, 1, SK_INIT_WINDOW, &wv) != 0) {
                cli_error("track: bad --window '%s' (1..%u frames)", v, SK_INIT_WINDOW);
                return 2;
            }
            o.posedb_window = (int)wv;
        }
        else if (!strcmp(a, "--no-update")) { o.update = 0; }
        else if (!strcmp(a, "--init-hold")) { o.init_hold = 1; }
        else if (!strcmp(a, "--no-init-hold")) { o.init_hold = 0; }
        else if (!strcmp(a, "--in")) { NEEDV; o.in = v; }
        else if (!strcmp(a, "--in-extra")) { NEEDV; o.in_extra = v; }
        else if (!strcmp(a, "--out")) { NEEDV; o.out = v; }
        else if (!strcmp(a, "--bvh")) { NEEDV; o.bvh = v; }
        else if (!strcmp(a, "--joints")) { NEEDV; o.joints = v; }
        else if (!strcmp(a, "--truth")) { NEEDV; o.truth = v; }
        else if (!strcmp(a, "--report")) { NEEDV; o.report = v; }
        else if (!strcmp(a, "--frame-log")) { NEEDV; o.frame_log = v; }
        else if (!strcmp(a, "--seed")) {
            unsigned long long sv;
            NEEDV;
            if (sim_parse_u64(v, &sv) != 0) { cli_error("track: bad --seed '%s' (a whole number)", v); return 2; }
            o.seed = (uint64_t)sv;
        }
        else if (!strcmp(a, "--height")) {
            char *end;
            NEEDV;
            o.height_m = strtod(v, &end);
            if (*end || !(o.height_m > 0.05 && o.height_m < 5.0)) { cli_error("track: bad --height '%s'", v); return 2; }
        }
        else if (!strcmp(a, "--size-rounds")) {
            long rv;
            NEEDV;
            if (sim_parse_long(v, 0, 100, &rv) != 0) {
                cli_error("track: bad --size-rounds '%s' (0..100)", v);
                return 2;
            }
            o.size_rounds = (int)rv;
        }
        else if (!strcmp(a, "--length-scale")) {
            char *end;
            NEEDV;
            o.length_scale = strtod(v, &end);
            if (*end || !(o.length_scale > 0.0 && o.length_scale <= 10.0)) {
                cli_error("track: bad --length-scale '%s' (0 < F <= 10)", v);
                return 2;
            }
        }
        else if (!strcmp(a, "--max-frames")) {
            NEEDV;
            if (sim_parse_long(v, 1, 1000000000L, &o.max_frames) != 0) {
                cli_error("track: bad --max-frames '%s' (a whole number >= 1)", v);
                return 2;
            }
        }
        else if (!strcmp(a, "--up")) {
            NEEDV;
            if (parse_up(v, &o.up, &o.up_sign) != 0) { cli_error("track: bad --up '%s'", v); return 2; }
        }
        else if (!strcmp(a, "--quiet")) { o.quiet = 1; }
        else { cli_error("track: unknown option '%s' (try --help)", a); return 2; }
#undef NEEDV
    }
    if (!model_name || !o.in) {
        cli_error("track: --model and --in are required (try --help)");
        return 2;
    }
    if (model_load_any(model_name, &model, err, sizeof err) != 0) {
        cli_error("%s: %s", model_name, sim_reason(model_name, err, "cannot load the model"));
        return 1;
    }
    if (track_run(&model, &o, &s, err, sizeof err) != 0) {
        cli_error("%s", err);
        track_summary_free(&s);
        return 1;
    }
    if (!o.quiet) {
        printf("frames: %ld\n", s.frames);
        printf("init_frame: %ld\n", s.init_frame);
        printf("frames_with_pose: %ld\n", s.frames_with_pose);
        if (s.labels_meaningful) {
            printf("labeling_accuracy: %.5f\n", s.lab.accuracy);
            printf("labeled_fraction: %.5f\n", s.lab.labeled_fraction);
            printf("swaps: %ld\n", s.lab.swaps);
        }
        if (s.joint_frames > 0) {
            printf("joint_error_mean_m: %.5f\n", s.joint_mean_m);
            printf("joint_error_p95_m: %.5f\n", s.joint_p95_m);
            if (s.hoof_mean_m >= 0) printf("hoof_error_mean_m: %.5f\n", s.hoof_mean_m);
        }
        printf("lost_events: %ld\n", s.lost_events);
        printf("lambda50_mean: %.6g\n", s.lambda_mean);
        printf("joint_accel_mean_mps2: %.4g\n", s.accel_mean);
        printf("travel_windows: %ld\ntravel_facing_backward: %ld\ntravel_feet_backward: %ld\n", s.travel_samples,
               s.travel_backward, s.travel_feet_backward);
        printf("step_p50_us: %.1f\nstep_p99_us: %.1f\nframes_per_s: %.0f\n", s.p50_us, s.p99_us, s.fps_median);
    }
    track_summary_free(&s);
    return 0;
}
