/*
 * cmd_view.c - `skeltrack view REC LABELED JOINTS -o view.html`: a tracked
 * recording as one self-contained HTML page (see view.h).
 */
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "errfmt.h"
#include "view.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: skeltrack view REC LABELED JOINTS -o VIEW.html [--model M] [--title T]\n"
            "                      [--every K] [--max-frames N] [--max-mb MB]\n"
            "REC: the recording given to track; LABELED: its --out; JOINTS: its --joints.\n"
            "Writes one HTML file (no network, no external script) that plays the tracked\n"
            "recording: markers coloured by tracker label, ghosts grey, skeleton as lines,\n"
            "play/pause, frame slider, drag to orbit, wheel to zoom. Long recordings are\n"
            "decimated to at most --max-frames frames (6000) and about --max-mb MB (16).\n");
}

int cmd_view(int argc, char **argv)
{
    view_opts_t o;
    view_info_t info;
    const char *pos[3];
    int npos = 0, i;
    char err[768];
    view_opts_default(&o);
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = (i + 1 < argc) ? argv[i + 1] : NULL;
#define NEEDV CLI_NEEDV("view")
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return 0; }
        else if (!strcmp(a, "-o") || !strcmp(a, "--out")) { NEEDV; o.out = v; }
        else if (!strcmp(a, "--model")) { NEEDV; o.model = v; }
        else if (!strcmp(a, "--title")) { NEEDV; o.title = v; }
        else if (!strcmp(a, "--every")) {
            NEEDV;
            if (sim_parse_long(v, 1, 1000000L, &o.every) != 0) { cli_error("view: bad --every '%s' (a whole number >= 1)", v); return 2; }
        }
        else if (!strcmp(a, "--max-frames")) {
            NEEDV;
            if (sim_parse_long(v, 1, 100000000L, &o.max_frames) != 0) { cli_error("view: bad --max-frames '%s' (a whole number >= 1)", v); return 2; }
        }
        else if (!strcmp(a, "--max-mb")) {
            long mb;
            NEEDV;
            if (sim_parse_long(v, 1, 1024L, &mb) != 0) { cli_error("view: bad --max-mb '%s' (1..1024)", v); return 2; }
            o.max_bytes = mb * 1024L * 1024L;
        }
        else if (a[0] == '-' && a[1] != '\0') { cli_error("view: unknown option '%s' (try --help)", a); return 2; }
        else if (npos < 3) { pos[npos++] = a; }
        else { cli_error("view: too many arguments ('%s'; try --help)", a); return 2; }
#undef NEEDV
    }
    if (npos != 3 || !o.out) {
        cli_error("view: REC LABELED JOINTS and -o VIEW.html are required (try --help)");
        return 2;
    }
    o.rec = pos[0];
    o.labeled = pos[1];
    o.joints = pos[2];
    if (view_write(&o, &info, err, sizeof err) != 0) {
        cli_error("%s", err);
        return 1;
    }
    printf("view: %s\n", o.out);
    printf("frames: %ld\nframes_in_page: %ld\nevery: %ld\n", info.frames_total, info.frames_written, info.every);
    printf("markers: %d\nghost_points: %d\njoints: %d\nbytes: %ld\n", info.n_markers, info.n_ghost_points, info.n_joints, info.bytes);
    if (info.every > 1) printf("decimated: every %ld-th frame, to keep the page bounded\n", info.every);
    return 0;
}
