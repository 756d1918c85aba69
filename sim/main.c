/*
 * main.c - build/skeltrack: one program, one subcommand per job.
 */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "posedb_build.h"

typedef struct {
    const char *name;
    int (*fn)(int argc, char **argv);
    const char *help;
} cmd_t;

static const cmd_t cmds[] = {
    {"info", cmd_info, "FILE                 format, markers, frames, rate, units, up axis, missing %"},
    {"convert", cmd_convert, "IN OUT            C3D <-> TRC (by extension), labels and gaps kept"},
    {"models", cmd_models, "[NAME|FILE]        the built-in skeleton models, their segments and joints"},
    {"synth", cmd_synth, "--model M ...        synthetic recording with ground truth"},
    {"track", cmd_track, "--model M --in REC  label and solve a recording online"},
    {"eval-init", cmd_evalinit, "--model M --method kmeans|tpose --in REC --truth T.csv  initialization alone, Table II"},
    {"plot", cmd_plot, "KIND ... -o OUT.svg   figures: velocity, lambda, init, frame, bench"},
    {"view", cmd_view, "REC LABELED JOINTS -o view.html  a tracked recording as one HTML page"},
    {"posedb", cmd_posedb, "build|info ...       pose databases for --init posedb (docs/posedb.md)"},
    {"bench", cmd_bench, "[--quick]            measure the tracker on this machine"},
    {"serve", cmd_serve, "--listen A --publish B --model M  the host port: frames in, results out (UDP/file)"},
    {"replay", cmd_replay, "REC --to 127.0.0.1:PORT  send a recording as camera frames (UDP/file)"},
};

void cli_error(const char *fmt, ...)
{
    va_list ap;
    fputs("skeltrack: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

static void usage(FILE *f)
{
    size_t i;
    fprintf(f, "usage: skeltrack COMMAND [ARGS]   (skeltrack COMMAND --help for more)\n\ncommands:\n");
    for (i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
        fprintf(f, "  %-9s %s\n", cmds[i].name, cmds[i].help);
    }
}

int main(int argc, char **argv)
{
    size_t i;
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "help") == 0) {
        usage(stdout);
        return 0;
    }
    for (i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
        if (strcmp(argv[1], cmds[i].name) == 0) {
            return cmds[i].fn(argc - 1, argv + 1);
        }
    }
    cli_error("unknown command '%s' (try skeltrack --help)", argv[1]);
    return 2;
}
