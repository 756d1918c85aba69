/*
 * board_port.c - TEMPLATE of a skeltrack port: copy port/template/ to
 * port/<board>/, fill in every function marked TODO, and link exactly this
 * one port with the core, port/sk_loop.c and port/sk_wire.c.
 * (Not built by any target: it is the starting point of a new board.)
 *
 * The contract is port/port.h; port/hub/ is a complete example for a
 * bare-metal Cortex-M7, port/host/ for POSIX. Rules: C99, no heap, every
 * loop bounded, nothing blocks for long, bad packets are counted and
 * dropped, never trusted.
 */
#include <string.h>

#include "port.h"
#include "sk_loop.h"
#include "sk_wire.h"
#include "skeltrack/sk_skeleton.h"

typedef struct {
    uint8_t rx[SK_WIRE_MAX_BYTES]; /* one received packet */
    uint8_t tx[SK_WIRE_MAX_BYTES]; /* one result packet */
    float xyz[3U * SK_MAX_OBS];    /* the decoded points */
} board_t;

/* Frame source. Non-blocking: SK_E_AGAIN when no complete packet is there.
 * TODO: take a finished packet from your camera link (DMA ring, Ethernet
 * driver, ...) into b->rx and decode it; report SK_PORT_END when the run
 * should stop (host command, power-down). */
static sk_status_t board_frame_read(void *ctx, sk_port_frame_t *f)
{
    board_t *b = (board_t *)ctx;
    size_t len = 0U; /* TODO: bytes of the packet now in b->rx, 0 if none */
    if (len == 0U) {
        return SK_E_AGAIN;
    }
    return sk_wire_decode_frame(b->rx, len, b->xyz, SK_MAX_OBS, f);
}

/* Result sink. TODO: hand b->tx[0..len) to your transmit path; if it is
 * busy, drop the result and return an error (the loop counts it): never
 * wait here. */
static sk_status_t board_result_write(void *ctx, uint32_t frame_no, const sk_result_t *r, uint32_t n_segments)
{
    board_t *b = (board_t *)ctx;
    size_t len = 0U;
    sk_status_t st = sk_wire_encode_result(b->tx, sizeof b->tx, frame_no, r, n_segments, &len);
    if (st != SK_OK) {
        return st;
    }
    /* TODO: transmit b->tx, len bytes */
    return SK_OK;
}

/* Monotonic microseconds. TODO: a hardware timer or the DWT cycle counter
 * (DWT->CYCCNT / (core MHz)), extended to 64 bits. */
static uint64_t board_now_us(void *ctx)
{
    (void)ctx;
    return 0U;
}

/* One log line. TODO: UART, RTT, semihosting, or nothing. */
static void board_log(void *ctx, const char *line)
{
    (void)ctx;
    (void)line;
}

/* Nothing to do: TODO: __WFI() until the next interrupt, or return. */
static void board_idle(void *ctx)
{
    (void)ctx;
}

static board_t g_board;
static sk_port_t g_port;
static sk_tracker_t g_tracker; /* .bss: sizeof is fixed by sk_config.h */
static sk_loop_t g_loop;

/* TODO: call from your reset handler after clocks, FPU (CPACR) and .data/.bss. */
int board_main(void);
int board_main(void)
{
    sk_params_t prm;
    sk_loop_cfg_t cfg;
    g_port.ctx = &g_board;
    g_port.frame_read = board_frame_read;
    g_port.result_write = board_result_write;
    g_port.now_us = board_now_us;
    g_port.log = board_log;
    g_port.idle = board_idle;
    sk_params_default(&prm);
    prm.init_method = SK_INIT_TPOSE; /* TODO: the start your subjects need */
    if (sk_tracker_init(&g_tracker, &prm, sk_model_sheep()) != SK_OK) {
        return 1;
    }
    (void)memset(&cfg, 0, sizeof cfg);
    cfg.period_us = 3333U;            /* TODO: your frame period (300 Hz here) */
    cfg.idle_exit_us = 0U;            /* TODO: stop after a silence, or never */
    (void)sk_loop_init(&g_loop, &g_tracker, &g_port, &cfg);
    (void)sk_loop_run(&g_loop);       /* returns on SK_PORT_END or the poll cap */
    sk_loop_report(&g_loop);
    return 0;
}
