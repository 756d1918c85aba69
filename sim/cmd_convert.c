/*
 * cmd_convert.c - `skeltrack convert IN OUT`: rewrite a recording in the
 * format its output extension names (.c3d / .trc), keeping labels, kinds,
 * rate and gaps. With --z-up the detected up axis is rotated onto +z first.
 */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "errfmt.h"
#include "cli.h"
#include "rec.h"

static void convert_help(FILE *f)
{
    fprintf(f,
            "usage: skeltrack convert IN OUT [--z-up] [--quiet]\n"
            "\n"
            "Convert a recording between C3D and TRC (also C3D->C3D, TRC->TRC); the\n"
            "format is chosen by each file's extension (.c3d / .trc, any case).\n"
            "Labels, point kinds, rate, first frame and gaps are kept.\n"
            "\n"
            "  --z-up    detect the up axis from the data and rotate it onto +z\n"
            "            (a proper rotation; no mirroring)\n"
            "  --quiet   print nothing on success\n"
            "On success prints one line: converted: IN -> OUT (P points, F frames)\n"
            "Exit status: 0 ok, 1 unreadable input or unwritable output, 2 usage.\n");
}

static int has_ext(const char *path)
{
    const char *dot = strrchr(path, '.');
    const char *slash = strrchr(path, '/');
    char e[5];
    size_t i;
    if (dot == NULL || (slash != NULL && dot < slash) || strlen(dot) != 4U) {
        return 0;
    }
    for (i = 0; i < 4U; i++) {
        char c = dot[i];
        e[i] = (char)((c >= 'A' && c <= 'Z') ? c - 'A' + 'a' : c);
    }
    e[4] = 0;
    return strcmp(e, ".c3d") == 0 || strcmp(e, ".trc") == 0;
}

int cmd_convert(int argc, char **argv)
{
    const char *in = NULL, *out = NULL;
    int zup = 0, quiet = 0;
    int i;
    rec_t r;
    char err[256];
    struct stat st;

    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            convert_help(stdout);
            return 0;
        } else if (strcmp(argv[i], "--z-up") == 0) {
            zup = 1;
        } else if (strcmp(argv[i], "--quiet") == 0 || strcmp(argv[i], "-q") == 0) {
            quiet = 1;
        } else if (argv[i][0] == '-' && argv[i][1] != 0) {
            cli_error("convert: unknown option '%s' (try skeltrack convert --help)", argv[i]);
            return 2;
        } else if (in == NULL) {
            in = argv[i];
        } else if (out == NULL) {
            out = argv[i];
        } else {
            cli_error("convert: too many arguments ('%s')", argv[i]);
            return 2;
        }
    }
    if (in == NULL || out == NULL) {
        cli_error("convert: need IN and OUT (try skeltrack convert --help)");
        return 2;
    }
    if (!has_ext(out)) {
        const char *dot = strrchr(out, '.');
        cli_error("%s: unknown extension '%s' (expected .c3d or .trc)", out,
                  dot != NULL ? dot : "");
        return 1;
    }
    if (stat(in, &st) != 0) {
        cli_error("%s: %s", in, strerror(errno));
        return 1;
    }
    if (rec_read_any(in, &r, err, sizeof err) != 0) {
        cli_error("%s: %s", in, sim_reason(in, err, "unreadable"));
        rec_free(&r);
        return 1;
    }
    if (zup) {
        int sign = 1;
        int ax = rec_detect_up(&r, &sign);
        if (ax < 0) {
            cli_error("%s: cannot detect the up axis (too little data)", in);
            rec_free(&r);
            return 1;
        }
        rec_make_z_up(&r, ax, sign);
    }
    if (rec_write_any(out, &r, err, sizeof err) != 0) {
        cli_error("%s: %s", out, sim_reason(out, err, "cannot write"));
        rec_free(&r);
        (void)remove(out);
        return 1;
    }
    if (!quiet) {
        printf("converted: %s -> %s (%d points, %ld frames)\n", in, out, r.n_points, r.n_frames);
    }
    rec_free(&r);
    return 0;
}
