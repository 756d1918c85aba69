/*
 * view.h - `skeltrack view`: a tracked recording as one self-contained HTML
 * page (sim/view_page.h) that plays it: markers coloured by tracker label,
 * ghosts grey, the skeleton as lines, play/pause, a frame slider, orbit and
 * zoom with the mouse. No network, no external script.
 *
 * The page is bounded: frames are decimated (every k-th) until the page
 * holds at most max_frames frames and about max_bytes bytes; the page and
 * the command's output say so.
 */
#ifndef SKELTRACK_SIM_VIEW_H
#define SKELTRACK_SIM_VIEW_H

#include <stddef.h>

typedef struct {
    const char *rec;       /* the recording as given to track (input points overlay) */
    const char *labeled;   /* track --out: tracker markers then ghost points */
    const char *joints;    /* track --joints */
    const char *out;       /* the HTML page */
    const char *model;     /* built-in name or model file; NULL: from the joint names */
    const char *title;     /* NULL: from the file names */
    long every;            /* keep every k-th frame at least (1: all) */
    long max_frames;       /* frames in the page at most */
    long max_bytes;        /* page size bound (approximate) */
} view_opts_t;

typedef struct {
    long frames_total;     /* frames of the tracked recording */
    long frames_written;
    long every;            /* decimation used */
    long bytes;            /* size of the page */
    int n_markers, n_ghost_points, n_joints;
} view_info_t;

void view_opts_default(view_opts_t *o);
/* Writes the page. 0, or -1 with "FILE: reason" in err (a partial page is
 * removed). */
int view_write(const view_opts_t *o, view_info_t *info, char *err, size_t errlen);

#endif
