/*
 * host_port.h - the POSIX port (port.h): frames from a wire-format file or a
 * UDP socket, results to a wire-format file or a UDP destination
 * (docs/protocol.md). Loopback only: every address is 127.0.0.1:PORT.
 *
 * Used by `skeltrack serve` (sim/cmd_serve.c), the replay sender
 * (sim/cmd_replay.c) and the loopback test. Nothing here knows the sim's
 * recording types.
 */
#ifndef SKELTRACK_HOST_PORT_H
#define SKELTRACK_HOST_PORT_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include "port.h"
#include "sk_wire.h"

#define HOST_IO_NONE 0
#define HOST_IO_FILE 1
#define HOST_IO_UDP 2

typedef struct {
    int in_kind;
    FILE *in_f;
    int in_fd;
    int out_kind;
    FILE *out_f;
    int out_fd;
    uint8_t out_addr[16];   /* struct sockaddr_in of the destination */
    uint32_t bad_packets;   /* malformed or oversized packets dropped */
    uint32_t end_seen;      /* an END packet arrived */
    uint32_t send_errors;
    int quiet;              /* 1: log() prints nothing */
    uint8_t buf[SK_WIRE_MAX_BYTES + 4U];
    uint8_t obuf[SK_WIRE_MAX_BYTES];
    float xyz[3U * SK_MAX_OBS];
} host_port_t;

/* Parse "127.0.0.1:PORT" (or "localhost:PORT"); other hosts are refused.
 * 0 on success (port in *port), -1 otherwise. */
int host_parse_loopback(const char *s, uint16_t *port);

/* A non-blocking UDP socket bound to 127.0.0.1:port (0: any free port; the
 * bound port is returned in *bound when bound is not NULL). fd or -1. */
int host_udp_bind(uint16_t port, uint16_t *bound);
/* An unbound UDP socket for sending. fd or -1. */
int host_udp_socket(void);
/* Send one datagram to 127.0.0.1:port. 0 or -1. */
int host_udp_send(int fd, uint16_t port, const uint8_t *buf, size_t len);
/* Wait up to timeout_ms for fd to be readable. 1 readable, 0 not. */
int host_wait_readable(int fd, int timeout_ms);

void host_port_init(host_port_t *hp);
/* 0, or -1 with a one-line reason in err. */
int host_port_in_file(host_port_t *hp, const char *path, char *err, size_t errlen);
int host_port_in_udp(host_port_t *hp, const char *addr, char *err, size_t errlen);
int host_port_out_file(host_port_t *hp, const char *path, char *err, size_t errlen);
int host_port_out_udp(host_port_t *hp, const char *addr, char *err, size_t errlen);
/* Fill the sk_port_t with the host functions and hp as context. */
void host_port_make(host_port_t *hp, sk_port_t *p);
/* Close what is open; 0, or -1 when flushing the output file failed. */
int host_port_close(host_port_t *hp);

uint64_t host_now_us(void);

#endif
