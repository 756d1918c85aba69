/*
 * sk_loop.h - the one firmware loop every port runs:
 *   read a frame (non-blocking) -> sk_tracker_step -> publish the result,
 * with frame counters, dropped-frame, malformed-packet and overrun
 * statistics. The loop is bounded: it stops when the source ends
 * (SK_PORT_END), after max_frames frames, after idle_exit_us without a
 * frame, or after max_polls iterations, whichever comes first.
 *
 * All state is in sk_loop_t (a board puts it in .bss next to the tracker);
 * no heap, no static mutable state.
 */
#ifndef SKELTRACK_SK_LOOP_H
#define SKELTRACK_SK_LOOP_H

#include <stdbool.h>
#include <stdint.h>
#include "port.h"
#include "skeltrack/sk_tracker.h"

/* Iterations of sk_loop_run when the configuration gives no cap. */
#define SK_LOOP_DEFAULT_POLLS 4000000000ULL

typedef struct {
    uint32_t max_frames;   /* stop after this many frames; 0: no limit */
    uint64_t idle_exit_us; /* stop after this long without a frame (needs now_us); 0: never */
    uint64_t max_polls;    /* cap on iterations; 0: SK_LOOP_DEFAULT_POLLS */
    uint32_t period_us;    /* a step longer than this is an overrun; 0: not checked */
} sk_loop_cfg_t;

/* Why sk_loop_run stopped. */
typedef enum {
    SK_LOOP_RUNNING = 0,
    SK_LOOP_SOURCE_END = 1,  /* the source said SK_PORT_END */
    SK_LOOP_MAX_FRAMES = 2,
    SK_LOOP_IDLE = 3,        /* idle_exit_us without a frame */
    SK_LOOP_MAX_POLLS = 4,
    SK_LOOP_SOURCE_ERROR = 5 /* the source failed (SK_E_ARG or another hard error) */
} sk_loop_stop_t;

typedef struct {
    uint64_t polls;         /* iterations */
    uint64_t idle_polls;    /* iterations with nothing ready */
    uint32_t frames;        /* frames read and stepped */
    uint32_t published;     /* results the sink accepted */
    uint32_t tracked;       /* results with a pose */
    uint32_t dropped;       /* frames missing by frame number */
    uint32_t reordered;     /* frame numbers not after the last one */
    uint32_t malformed;     /* packets the source rejected (format, size) */
    uint32_t sink_errors;   /* results the sink refused */
    uint32_t step_errors;   /* steps that returned an error other than "not initialized" */
    uint32_t overruns;      /* steps longer than period_us */
    uint64_t step_us_sum;   /* time in sk_tracker_step (with a clock) */
    uint64_t step_us_max;
    uint32_t steady_frames;   /* frames stepped while tracking (no initialization on them) */
    uint64_t steady_us_sum;   /* their time in sk_tracker_step */
    uint64_t steady_us_max;
    uint32_t stop;          /* sk_loop_stop_t */
} sk_loop_stats_t;

typedef struct {
    sk_tracker_t *tracker;
    const sk_port_t *port;
    sk_loop_cfg_t cfg;
    sk_loop_stats_t st;
    bool have_last;
    uint32_t last_no;
    uint64_t last_frame_us; /* clock at the last frame (idle timeout) */
    sk_result_t result;
} sk_loop_t;

/* Bind a loop to an initialized tracker and a port. cfg may be NULL
 * (no limits but the poll cap). SK_OK, SK_E_ARG (NULL tracker or port, or
 * a port without frame_read). */
sk_status_t sk_loop_init(sk_loop_t *l, sk_tracker_t *t, const sk_port_t *p, const sk_loop_cfg_t *cfg);

/* One iteration: SK_OK (a frame was processed), SK_E_AGAIN (nothing ready,
 * the port's idle hook has run), SK_E_FORMAT (a packet was dropped), or
 * SK_PORT_END / another error of the source. */
sk_status_t sk_loop_poll(sk_loop_t *l);

/* Iterate until a stop condition; returns the reason (sk_loop_stop_t). */
sk_loop_stop_t sk_loop_run(sk_loop_t *l);

/* The statistics as log lines through the port's log function. */
void sk_loop_report(const sk_loop_t *l);

/* A short English name of a stop reason. */
const char *sk_loop_stop_str(sk_loop_stop_t s);

#endif /* SKELTRACK_SK_LOOP_H */
