/*
 * port.h - what a board provides to run the skeltrack core.
 *
 * The model is FreeRTOS's portable/template: this header is the whole
 * contract, port/template/ is a copy-me skeleton with every function stubbed,
 * and each board (port/host/ for POSIX, port/hub/ for the bare-metal
 * Cortex-M7 camera hub) fills an sk_port_t and hands it to the shared loop
 * in sk_loop.h. Exactly one port is linked per target.
 *
 * A port is a struct of function pointers plus an opaque context (not
 * link-time functions) so that one host program can pick a recording file or
 * a UDP socket at run time, and so that tests can plug in a fake. Every
 * function is called from the loop's one thread; none may block for long.
 *
 * Rules for a port (the core's rules apply: C99, no heap in the hot path,
 * every loop bounded, bad input counted and dropped, never trusted):
 *   frame_read   non-blocking. Fills *f and returns SK_OK when a frame is
 *                ready; SK_E_AGAIN when nothing is ready yet; SK_E_FORMAT
 *                when a malformed or oversized packet was read and dropped
 *                (the loop counts it and polls again); SK_PORT_END when
 *                the source has ended (end of file, an "end" packet, a stop
 *                request): the loop then stops. f->xyz points into the
 *                port's own buffer, valid until the next frame_read.
 *   result_write publishes one result (n_segments: of the tracker's model,
 *                to size the pose). SK_OK, or an error the loop counts
 *                (a sink that cannot keep up must drop, not block).
 *   now_us       monotonic clock in microseconds (any epoch; wraps are the
 *                port's business: return a 64-bit count).
 *   log          one line of text, no newline; may be a no-op.
 *   idle         called when frame_read said SK_E_AGAIN: the place to wait
 *                a little (host: poll() the socket for up to a millisecond;
 *                a board: WFI until the next interrupt). Must return.
 * Any pointer may be NULL except frame_read: a port without a sink, clock or
 * log simply loses those features (no statistics of time without a clock).
 */
#ifndef SKELTRACK_PORT_H
#define SKELTRACK_PORT_H

#include <stdint.h>
#include "skeltrack/sk_status.h"
#include "skeltrack/sk_tracker.h"

/* frame_read's "the source has ended" (the core has no end-of-stream status;
 * a source that is gone for good is "lost"). */
#define SK_PORT_END SK_E_LOST

/* One frame as a port delivers it: the core's frame plus the camera's frame
 * number (for dropped-frame statistics: a jump in the number is a drop). */
typedef struct {
    uint32_t frame_no;
    sk_frame_t frame;
} sk_port_frame_t;

typedef struct {
    void *ctx; /* the port's own state, passed back to every function */
    sk_status_t (*frame_read)(void *ctx, sk_port_frame_t *f);
    sk_status_t (*result_write)(void *ctx, uint32_t frame_no, const sk_result_t *r, uint32_t n_segments);
    uint64_t (*now_us)(void *ctx);
    void (*log)(void *ctx, const char *line);
    void (*idle)(void *ctx);
} sk_port_t;

#endif /* SKELTRACK_PORT_H */
