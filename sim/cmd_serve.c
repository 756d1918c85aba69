/*
 * cmd_serve.c - `skeltrack serve`: the host port (port/host) running the
 * shared firmware loop (port/sk_loop.c), exactly as a board runs it.
 *
 * Frames come from a UDP port on the loopback (--listen) or a wire-format
 * file (--in, what the hub firmware reads); results go to a UDP destination
 * (--publish) or a file (--out). The loop stops on an END packet or end of
 * file, after --max-frames frames, or after --idle-exit-s seconds without a
 * frame (default 10 s when listening), so it always terminates.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "host/host_port.h"
#include "modelfile.h"
#include "sk_loop.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: skeltrack serve (--listen 127.0.0.1:PORT | --in FRAMES.skw)\n"
            "                       (--publish 127.0.0.1:PORT2 | --out RESULTS.skw) --model M\n"
            "                       [--init tpose|kmeans] [--max-frames N] [--idle-exit-s S]\n"
            "                       [--rate HZ] [--quiet]\n"
            "Runs the tracker as the hub firmware does: frames in the wire format of\n"
            "docs/protocol.md in, one result packet per frame out. Loopback only.\n"
            "  --idle-exit-s S  stop after S seconds without a frame (default 10 when listening)\n"
            "  --rate HZ        frame rate: a step longer than 1/HZ counts as an overrun\n"
            "On exit prints the loop's counters (frames, published, dropped, malformed, ...).\n");
}

static sk_tracker_t g_tracker;
static sk_loop_t g_loop;
static host_port_t g_hp;
static sk_model_t g_model;

int cmd_serve(int argc, char **argv)
{
    const char *listen = NULL, *in = NULL, *publish = NULL, *out = NULL, *model = NULL, *init = "tpose";
    long max_frames = 0;
    double idle_s = -1.0, rate = 0.0;
    int quiet = 0, i, rc = 1;
    char err[512];
    sk_params_t prm;
    sk_loop_cfg_t cfg;
    sk_port_t port;
    sk_loop_stop_t why;

    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = (i + 1 < argc) ? argv[i + 1] : NULL;
#define NEEDV CLI_NEEDV("serve")
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return 0; }
        else if (!strcmp(a, "--listen")) { NEEDV; listen = v; }
        else if (!strcmp(a, "--in")) { NEEDV; in = v; }
        else if (!strcmp(a, "--publish")) { NEEDV; publish = v; }
        else if (!strcmp(a, "--out")) { NEEDV; out = v; }
        else if (!strcmp(a, "--model")) { NEEDV; model = v; }
        else if (!strcmp(a, "--init")) { NEEDV; init = v; }
        else if (!strcmp(a, "--max-frames")) {
            char *end;
            NEEDV;
            max_frames = strtol(v, &end, 10);
            if (*end || max_frames < 0) { cli_error("serve: bad --max-frames '%s'", v); return 2; }
        }
        else if (!strcmp(a, "--idle-exit-s")) {
            char *end;
            NEEDV;
            idle_s = strtod(v, &end);
            if (*end || !(idle_s >= 0.0 && idle_s <= 86400.0)) { cli_error("serve: bad --idle-exit-s '%s'", v); return 2; }
        }
        else if (!strcmp(a, "--rate")) {
            char *end;
            NEEDV;
            rate = strtod(v, &end);
            if (*end || !(rate >= 0.0 && rate <= 100000.0)) { cli_error("serve: bad --rate '%s'", v); return 2; }
        }
        else if (!strcmp(a, "--quiet")) { quiet = 1; }
        else { cli_error("serve: unknown option '%s' (try --help)", a); return 2; }
#undef NEEDV
    }
    if (!model || (!listen == !in) || (!publish == !out)) {
        cli_error("serve: --model, one of --listen/--in and one of --publish/--out are required (try --help)");
        return 2;
    }
    if (model_load_any(model, &g_model, err, sizeof err) != 0) {
        cli_error("%s", err);
        return 1;
    }
    sk_params_default(&prm);
    if (!strcmp(init, "tpose")) prm.init_method = SK_INIT_TPOSE;
    else if (!strcmp(init, "kmeans")) prm.init_method = SK_INIT_KMEANS;
    else {
        cli_error("serve: --init %s: not available here (tpose or kmeans)", init);
        return 2;
    }
    if (sk_tracker_init(&g_tracker, &prm, &g_model) != SK_OK) {
        cli_error("serve: the model does not validate");
        return 1;
    }
    host_port_init(&g_hp);
    g_hp.quiet = quiet;
    if ((listen ? host_port_in_udp(&g_hp, listen, err, sizeof err) : host_port_in_file(&g_hp, in, err, sizeof err)) != 0 ||
        (publish ? host_port_out_udp(&g_hp, publish, err, sizeof err) : host_port_out_file(&g_hp, out, err, sizeof err)) != 0) {
        cli_error("serve: %s", err);
        host_port_close(&g_hp);
        return 1;
    }
    host_port_make(&g_hp, &port);
    memset(&cfg, 0, sizeof cfg);
    cfg.max_frames = (uint32_t)max_frames;
    if (idle_s < 0.0) idle_s = listen ? 10.0 : 0.0;
    cfg.idle_exit_us = (uint64_t)(idle_s * 1e6);
    cfg.period_us = rate > 0.0 ? (uint32_t)(1e6 / rate) : 0u;
    if (sk_loop_init(&g_loop, &g_tracker, &port, &cfg) != SK_OK) {
        cli_error("serve: loop init failed");
        host_port_close(&g_hp);
        return 1;
    }
    if (!quiet) fprintf(stderr, "serve: %s -> %s, model %s, init %s\n", listen ? listen : in, publish ? publish : out,
                        g_model.name, init);
    why = sk_loop_run(&g_loop);
    if (host_port_close(&g_hp) != 0) {
        cli_error("serve: write failed: %s", out ? out : "?");
        return 1;
    }
    if (!quiet) sk_loop_report(&g_loop);
    printf("frames: %u\npublished: %u\ntracked: %u\ndropped: %u\nreordered: %u\nmalformed: %u\n"
           "sink_errors: %u\nstep_errors: %u\noverruns: %u\nstep_us_mean: %.1f\nstep_us_max: %llu\nstop: %s\n",
           g_loop.st.frames, g_loop.st.published, g_loop.st.tracked, g_loop.st.dropped, g_loop.st.reordered,
           g_loop.st.malformed, g_loop.st.sink_errors, g_loop.st.step_errors, g_loop.st.overruns,
           g_loop.st.frames ? (double)g_loop.st.step_us_sum / g_loop.st.frames : 0.0,
           (unsigned long long)g_loop.st.step_us_max, sk_loop_stop_str(why));
    rc = (why == SK_LOOP_SOURCE_ERROR || g_loop.st.sink_errors > 0) ? 1 : 0;
    return rc;
}
