/*
 * cmd_info.c - `skeltrack info FILE [--json]`: what a recording holds, one
 * fact a line ("key: value") so that scripts and tests can grep it, or one
 * JSON object with the same keys.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "errfmt.h"
#include "cli.h"
#include "rec.h"

#define INFO_LABELS_SHOWN 8

static void info_help(FILE *f)
{
    fprintf(f,
            "usage: skeltrack info FILE [--json]\n"
            "\n"
            "Print what a recording (.c3d or .trc) holds, one fact a line:\n"
            "  file, format, processor/storage (C3D), markers, unlabeled, model_points,\n"
            "  points, frames, first_frame, rate_hz, duration_s, units, subject,\n"
            "  up_axis (detected from the data: +x -x +y -y +z -z or unknown),\n"
            "  missing_pct (over markers), labels (the first %d).\n"
            "\n"
            "  --json   one JSON object with the same keys\n"
            "Exit status: 0 ok, 1 unreadable input, 2 usage.\n",
            INFO_LABELS_SHOWN);
}

static void json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s != 0; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') {
            fputc('\\', f);
            fputc((int)c, f);
        } else if (c < 0x20U) {
            fprintf(f, "\\u%04x", (unsigned)c);
        } else {
            fputc((int)c, f);
        }
    }
    fputc('"', f);
}

static void up_text(const rec_t *r, char *buf, size_t len)
{
    int sign = 1;
    int ax = rec_detect_up(r, &sign);
    if (ax < 0 || ax > 2) {
        snprintf(buf, len, "unknown");
    } else {
        snprintf(buf, len, "%c%c", sign < 0 ? '-' : '+', "xyz"[ax]);
    }
}

int cmd_info(int argc, char **argv)
{
    const char *path = NULL;
    int json = 0;
    int i;
    rec_t r;
    char err[256];
    char up[16];
    struct stat st;
    int n_mk, n_un, n_mo;
    double miss, dur;
    const char *miss_over;

    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            info_help(stdout);
            return 0;
        } else if (strcmp(argv[i], "--json") == 0) {
            json = 1;
        } else if (argv[i][0] == '-' && argv[i][1] != 0) {
            cli_error("info: unknown option '%s' (try skeltrack info --help)", argv[i]);
            return 2;
        } else if (path == NULL) {
            path = argv[i];
        } else {
            cli_error("info: more than one FILE given ('%s')", argv[i]);
            return 2;
        }
    }
    if (path == NULL) {
        cli_error("info: no FILE given (try skeltrack info --help)");
        return 2;
    }
    if (stat(path, &st) != 0) {
        cli_error("%s: %s", path, strerror(errno));
        return 1;
    }
    if (rec_read_any(path, &r, err, sizeof err) != 0) {
        cli_error("%s: %s", path, sim_reason(path, err, "unreadable"));
        rec_free(&r);
        return 1;
    }
    n_mk = rec_count_kind(&r, REC_MARKER);
    n_un = rec_count_kind(&r, REC_UNLABELED);
    n_mo = rec_count_kind(&r, REC_MODEL);
    if (n_mk > 0) {
        miss = rec_missing_fraction(&r, REC_MARKER);
        miss_over = "markers";
    } else {
        miss = rec_missing_fraction(&r, -1);
        miss_over = "all_points";
    }
    dur = r.rate_hz > 0.0 ? (double)r.n_frames / r.rate_hz : 0.0;
    up_text(&r, up, sizeof up);

    if (json) {
        int shown = 0;
        printf("{\"file\": ");
        json_str(stdout, path);
        printf(", \"format\": ");
        json_str(stdout, r.format);
        if (strcmp(r.format, "C3D") == 0) {
            printf(", \"processor\": ");
            json_str(stdout, r.processor);
            printf(", \"storage\": \"%s\"", r.storage_float ? "float" : "integer");
        }
        printf(", \"markers\": %d, \"unlabeled\": %d, \"model_points\": %d, \"points\": %d",
               n_mk, n_un, n_mo, r.n_points);
        printf(", \"frames\": %ld, \"first_frame\": %ld, \"rate_hz\": %.6g, \"duration_s\": %.6g",
               r.n_frames, r.first_frame, r.rate_hz, dur);
        printf(", \"units\": ");
        json_str(stdout, r.units);
        printf(", \"subject\": ");
        json_str(stdout, r.subject);
        printf(", \"up_axis\": \"%s\", \"missing_pct\": %.4f, \"missing_over\": \"%s\"", up,
               100.0 * miss, miss_over);
        printf(", \"labels\": [");
        for (i = 0; i < r.n_points && shown < INFO_LABELS_SHOWN; i++) {
            if (r.points[i].kind == REC_MODEL) {
                continue;
            }
            if (shown > 0) {
                printf(", ");
            }
            json_str(stdout, r.points[i].label);
            shown++;
        }
        printf("]}\n");
    } else {
        int shown = 0;
        printf("file: %s\n", path);
        printf("format: %s\n", r.format[0] != 0 ? r.format : "unknown");
        if (strcmp(r.format, "C3D") == 0) {
            printf("processor: %s\n", r.processor[0] != 0 ? r.processor : "unknown");
            printf("storage: %s\n", r.storage_float ? "float" : "integer");
        }
        printf("markers: %d\n", n_mk);
        printf("unlabeled: %d\n", n_un);
        printf("model_points: %d\n", n_mo);
        printf("points: %d\n", r.n_points);
        printf("frames: %ld\n", r.n_frames);
        printf("first_frame: %ld\n", r.first_frame);
        printf("rate_hz: %.6g\n", r.rate_hz);
        printf("duration_s: %.6g\n", dur);
        printf("units: %s\n", r.units[0] != 0 ? r.units : "none");
        printf("subject: %s\n", r.subject[0] != 0 ? r.subject : "none");
        printf("up_axis: %s\n", up);
        printf("missing_pct: %.2f\n", 100.0 * miss);
        printf("missing_over: %s\n", miss_over);
        printf("labels:");
        for (i = 0; i < r.n_points && shown < INFO_LABELS_SHOWN; i++) {
            if (r.points[i].kind == REC_MODEL) {
                continue;
            }
            printf("%s%s", shown > 0 ? ", " : " ", r.points[i].label[0] != 0 ? r.points[i].label : "(none)");
            shown++;
        }
        if (shown < n_mk + n_un) {
            printf("%s...", shown > 0 ? ", " : " ");
        }
        printf("\n");
    }
    rec_free(&r);
    return 0;
}
