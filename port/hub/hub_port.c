/*
 * hub_port.c - the port of the qemu mps2-an500 hub (port.h).
 *
 * frame_read:   the next packet of the frames file (wire format,
 *               docs/protocol.md) read by semihosting; a malformed frame
 *               packet is dropped and counted by the loop; a header that
 *               cannot be trusted (bad magic, size) ends the stream since a
 *               file cannot be resynchronized; an END packet or end of file
 *               ends it too.
 * result_write: the result as a wire packet appended to the results file.
 * now_us:       the FPGA IO block's 32-bit COUNTER (25 MHz, qemu's virtual
 *               clock; under -icount shift=0 one tick is 40 instructions),
 *               extended to 64 bits.
 * log:          semihosting SYS_WRITE0 to qemu's console.
 */
#include <string.h>

#include "hub.h"
#include "semihost.h"
#include "sk_wire.h"

#define FPGAIO_COUNTER (*(volatile uint32_t *)0x40028018U)
#define FPGAIO_HZ 25000000U

uint64_t hub_ticks(hub_port_t *hp)
{
    uint32_t lo = FPGAIO_COUNTER;
    if (lo < hp->last_lo) {
        hp->hi++;
    }
    hp->last_lo = lo;
    return ((uint64_t)hp->hi << 32) | (uint64_t)lo;
}

static sk_status_t hub_frame_read(void *ctx, sk_port_frame_t *f)
{
    hub_port_t *hp = (hub_port_t *)ctx;
    sk_wire_hdr_t h;
    size_t got;
    if ((hp->in_fd < 0) || (hp->bad_stream != 0U)) {
        return SK_PORT_END;
    }
    got = sh_read(hp->in_fd, hp->buf, SK_WIRE_HDR_BYTES);
    if (got < SK_WIRE_HDR_BYTES) {
        return SK_PORT_END;
    }
    if (sk_wire_header(hp->buf, got, &h) != SK_OK) {
        hp->bad_stream = 1U;
        return SK_E_FORMAT;
    }
    if (h.type == SK_WIRE_END) {
        return SK_PORT_END;
    }
    got = sh_read(hp->in_fd, &hp->buf[SK_WIRE_HDR_BYTES], (size_t)h.size - SK_WIRE_HDR_BYTES);
    if (got < ((size_t)h.size - SK_WIRE_HDR_BYTES)) {
        return SK_PORT_END;
    }
    return sk_wire_decode_frame(hp->buf, (size_t)h.size, hp->xyz, SK_MAX_OBS, f);
}

static sk_status_t hub_result_write(void *ctx, uint32_t frame_no, const sk_result_t *r, uint32_t n_segments)
{
    hub_port_t *hp = (hub_port_t *)ctx;
    size_t len = 0U;
    sk_status_t st = sk_wire_encode_result(hp->buf, sizeof hp->buf, frame_no, r, n_segments, &len);
    if (st != SK_OK) {
        return st;
    }
    if ((hp->out_fd < 0) || (sh_write(hp->out_fd, hp->buf, len) != len)) {
        return SK_E_CAPACITY;
    }
    return SK_OK;
}

static uint64_t hub_now_us(void *ctx)
{
    return hub_ticks((hub_port_t *)ctx) / (FPGAIO_HZ / 1000000U);
}

static void hub_log(void *ctx, const char *line)
{
    (void)ctx;
    sh_write0(line);
    sh_write0("\n");
}

void hub_port_make(hub_port_t *hp, sk_port_t *p)
{
    p->ctx = hp;
    p->frame_read = hub_frame_read;
    p->result_write = hub_result_write;
    p->now_us = hub_now_us;
    p->log = hub_log;
    p->idle = NULL;
}
