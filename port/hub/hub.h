/*
 * hub.h - the hub firmware's own functions (port/hub).
 */
#ifndef SKELTRACK_HUB_H
#define SKELTRACK_HUB_H

#include <stdint.h>
#include "port.h"

/* The firmware proper, called by Reset_Handler; returns the exit status. */
int hub_main(void);

/* Stack bytes touched so far (watermark of the painted stack) and its size. */
uint32_t hub_stack_used(void);
uint32_t hub_stack_size(void);

/* The hub port: frames from a semihosting file, results to another. */
typedef struct {
    int32_t in_fd;
    int32_t out_fd;
    uint32_t hi;         /* 64-bit extension of the 32-bit FPGA counter */
    uint32_t last_lo;
    uint32_t bad_stream; /* a header that cannot be resynchronized: end */
    uint8_t buf[16384];  /* one packet (SK_WIRE_MAX_BYTES) */
    float xyz[3U * SK_MAX_OBS];
} hub_port_t;

void hub_port_make(hub_port_t *hp, sk_port_t *p);
/* FPGA counter ticks (25 MHz) since reset, 64-bit. */
uint64_t hub_ticks(hub_port_t *hp);

#endif
