/*
 * host_port.c - the POSIX port (host_port.h).
 *
 * UDP: one wire packet per datagram. A datagram whose size disagrees with
 * its header, with a bad magic/version/type, or with more points than
 * SK_MAX_OBS is counted in bad_packets and dropped (the loop counts it as
 * malformed too); an END packet stops the source. Files: packets back to
 * back; a header that cannot be trusted ends the file (a stream cannot be
 * resynchronized) after counting it.
 */
#include "host_port.h"

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

uint64_t host_now_us(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_MONOTONIC, &ts);
    return ((uint64_t)ts.tv_sec * 1000000U) + ((uint64_t)ts.tv_nsec / 1000U);
}

int host_parse_loopback(const char *s, uint16_t *port)
{
    const char *colon;
    size_t hl;
    unsigned long v = 0UL;
    size_t i;
    if ((s == NULL) || (port == NULL)) {
        return -1;
    }
    colon = strrchr(s, ':');
    if (colon == NULL) {
        return -1;
    }
    hl = (size_t)(colon - s);
    if (!(((hl == 9U) && (strncmp(s, "127.0.0.1", 9U) == 0)) || ((hl == 9U) && (strncmp(s, "localhost", 9U) == 0)))) {
        return -1;
    }
    if (colon[1] == '\0') {
        return -1;
    }
    for (i = 1U; (colon[i] != '\0') && (i < 8U); i++) {
        if ((colon[i] < '0') || (colon[i] > '9')) {
            return -1;
        }
        v = (v * 10UL) + (unsigned long)(colon[i] - '0');
    }
    if ((colon[i] != '\0') || (v == 0UL) || (v > 65535UL)) {
        return -1;
    }
    *port = (uint16_t)v;
    return 0;
}

static void loopback_addr(struct sockaddr_in *a, uint16_t port)
{
    (void)memset(a, 0, sizeof *a);
    a->sin_family = AF_INET;
    a->sin_port = htons(port);
    a->sin_addr.s_addr = htonl(INADDR_LOOPBACK);
}

int host_udp_bind(uint16_t port, uint16_t *bound)
{
    struct sockaddr_in a;
    socklen_t al = (socklen_t)sizeof a;
    int fd = socket(AF_INET, SOCK_DGRAM, 0);
    int big = 4 * 1024 * 1024;
    int fl;
    if (fd < 0) {
        return -1;
    }
    (void)setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &big, (socklen_t)sizeof big);
    loopback_addr(&a, port);
    if (bind(fd, (const struct sockaddr *)(const void *)&a, (socklen_t)sizeof a) != 0) {
        (void)close(fd);
        return -1;
    }
    fl = fcntl(fd, F_GETFL, 0);
    if ((fl < 0) || (fcntl(fd, F_SETFL, fl | O_NONBLOCK) != 0)) {
        (void)close(fd);
        return -1;
    }
    if (bound != NULL) {
        if (getsockname(fd, (struct sockaddr *)(void *)&a, &al) != 0) {
            (void)close(fd);
            return -1;
        }
        *bound = ntohs(a.sin_port);
    }
    return fd;
}

int host_udp_socket(void)
{
    int fd = socket(AF_INET, SOCK_DGRAM, 0);
    int big = 4 * 1024 * 1024;
    if (fd >= 0) {
        (void)setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &big, (socklen_t)sizeof big);
    }
    return fd;
}

int host_udp_send(int fd, uint16_t port, const uint8_t *buf, size_t len)
{
    struct sockaddr_in a;
    ssize_t n;
    uint32_t tries;
    loopback_addr(&a, port);
    for (tries = 0U; tries < 100U; tries++) {
        n = sendto(fd, buf, len, 0, (const struct sockaddr *)(const void *)&a, (socklen_t)sizeof a);
        if ((n >= 0) && ((size_t)n == len)) {
            return 0;
        }
        if ((n < 0) && (errno != EAGAIN) && (errno != EWOULDBLOCK) && (errno != ENOBUFS) && (errno != EINTR)) {
            return -1;
        }
        {
            struct timespec ts;
            ts.tv_sec = 0;
            ts.tv_nsec = 200000L;
            (void)nanosleep(&ts, NULL);
        }
    }
    return -1;
}

int host_wait_readable(int fd, int timeout_ms)
{
    struct pollfd p;
    p.fd = fd;
    p.events = POLLIN;
    p.revents = 0;
    return (poll(&p, 1U, timeout_ms) > 0) ? 1 : 0;
}

void host_port_init(host_port_t *hp)
{
    (void)memset(hp, 0, sizeof *hp);
    hp->in_fd = -1;
    hp->out_fd = -1;
}

static void set_err(char *err, size_t errlen, const char *a, const char *b)
{
    if ((err != NULL) && (errlen > 0U)) {
        (void)snprintf(err, errlen, "%s%s", a, b);
    }
}

int host_port_in_file(host_port_t *hp, const char *path, char *err, size_t errlen)
{
    hp->in_f = fopen(path, "rb");
    if (hp->in_f == NULL) {
        set_err(err, errlen, "cannot open ", path);
        return -1;
    }
    hp->in_kind = HOST_IO_FILE;
    return 0;
}

int host_port_in_udp(host_port_t *hp, const char *addr, char *err, size_t errlen)
{
    uint16_t port;
    if (host_parse_loopback(addr, &port) != 0) {
        set_err(err, errlen, "not a loopback address 127.0.0.1:PORT: ", addr);
        return -1;
    }
    hp->in_fd = host_udp_bind(port, NULL);
    if (hp->in_fd < 0) {
        set_err(err, errlen, "cannot bind UDP ", addr);
        return -1;
    }
    hp->in_kind = HOST_IO_UDP;
    return 0;
}

int host_port_out_file(host_port_t *hp, const char *path, char *err, size_t errlen)
{
    hp->out_f = fopen(path, "wb");
    if (hp->out_f == NULL) {
        set_err(err, errlen, "cannot create ", path);
        return -1;
    }
    hp->out_kind = HOST_IO_FILE;
    return 0;
}

int host_port_out_udp(host_port_t *hp, const char *addr, char *err, size_t errlen)
{
    uint16_t port;
    struct sockaddr_in a;
    if (host_parse_loopback(addr, &port) != 0) {
        set_err(err, errlen, "not a loopback address 127.0.0.1:PORT: ", addr);
        return -1;
    }
    hp->out_fd = host_udp_socket();
    if (hp->out_fd < 0) {
        set_err(err, errlen, "cannot open a UDP socket for ", addr);
        return -1;
    }
    loopback_addr(&a, port);
    (void)memcpy(hp->out_addr, &a, sizeof a);
    hp->out_kind = HOST_IO_UDP;
    return 0;
}

static sk_status_t read_file_packet(host_port_t *hp, sk_port_frame_t *f)
{
    sk_wire_hdr_t h;
    size_t got = fread(hp->buf, 1U, SK_WIRE_HDR_BYTES, hp->in_f);
    size_t rest;
    if (got < SK_WIRE_HDR_BYTES) {
        return SK_PORT_END;
    }
    if (sk_wire_header(hp->buf, got, &h) != SK_OK) {
        hp->bad_packets++;
        hp->end_seen = 1U; /* cannot resynchronize a stream */
        return SK_E_FORMAT;
    }
    if (h.type == SK_WIRE_END) {
        hp->end_seen = 1U;
        return SK_PORT_END;
    }
    rest = (size_t)h.size - SK_WIRE_HDR_BYTES;
    if (fread(&hp->buf[SK_WIRE_HDR_BYTES], 1U, rest, hp->in_f) != rest) {
        return SK_PORT_END;
    }
    {
        sk_status_t st = sk_wire_decode_frame(hp->buf, (size_t)h.size, hp->xyz, SK_MAX_OBS, f);
        if (st != SK_OK) {
            hp->bad_packets++;
        }
        return st;
    }
}

static sk_status_t read_udp_packet(host_port_t *hp, sk_port_frame_t *f)
{
    ssize_t n = recv(hp->in_fd, hp->buf, sizeof hp->buf, 0);
    sk_wire_hdr_t h;
    sk_status_t st;
    if (n < 0) {
        if ((errno == EAGAIN) || (errno == EWOULDBLOCK) || (errno == EINTR)) {
            return SK_E_AGAIN;
        }
        return SK_E_ARG;
    }
    if ((size_t)n > SK_WIRE_MAX_BYTES) {
        hp->bad_packets++;
        return SK_E_FORMAT;
    }
    st = sk_wire_header(hp->buf, (size_t)n, &h);
    if ((st == SK_OK) && (h.type == SK_WIRE_END) && (h.size == (uint32_t)n)) {
        hp->end_seen = 1U;
        return SK_PORT_END;
    }
    st = sk_wire_decode_frame(hp->buf, (size_t)n, hp->xyz, SK_MAX_OBS, f);
    if (st != SK_OK) {
        hp->bad_packets++;
        return (st == SK_E_CAPACITY) ? SK_E_CAPACITY : SK_E_FORMAT;
    }
    return SK_OK;
}

static sk_status_t host_frame_read(void *ctx, sk_port_frame_t *f)
{
    host_port_t *hp = (host_port_t *)ctx;
    if (hp->end_seen != 0U) {
        return SK_PORT_END;
    }
    if (hp->in_kind == HOST_IO_FILE) {
        return read_file_packet(hp, f);
    }
    if (hp->in_kind == HOST_IO_UDP) {
        return read_udp_packet(hp, f);
    }
    return SK_PORT_END;
}

static sk_status_t host_result_write(void *ctx, uint32_t frame_no, const sk_result_t *r, uint32_t n_segments)
{
    host_port_t *hp = (host_port_t *)ctx;
    size_t len = 0U;
    sk_status_t st = sk_wire_encode_result(hp->obuf, sizeof hp->obuf, frame_no, r, n_segments, &len);
    if (st != SK_OK) {
        return st;
    }
    if (hp->out_kind == HOST_IO_FILE) {
        if (fwrite(hp->obuf, 1U, len, hp->out_f) != len) {
            hp->send_errors++;
            return SK_E_CAPACITY;
        }
    } else if (hp->out_kind == HOST_IO_UDP) {
        struct sockaddr_in a;
        ssize_t n;
        (void)memcpy(&a, hp->out_addr, sizeof a);
        n = sendto(hp->out_fd, hp->obuf, len, 0, (const struct sockaddr *)(const void *)&a, (socklen_t)sizeof a);
        if ((n < 0) || ((size_t)n != len)) {
            hp->send_errors++;
            return SK_E_CAPACITY;
        }
    } else {
        /* no sink: results are dropped */
    }
    return SK_OK;
}

static uint64_t host_now(void *ctx)
{
    (void)ctx;
    return host_now_us();
}

static void host_log(void *ctx, const char *line)
{
    const host_port_t *hp = (const host_port_t *)ctx;
    if (hp->quiet == 0) {
        (void)fprintf(stderr, "%s\n", line);
    }
}

static void host_idle(void *ctx)
{
    const host_port_t *hp = (const host_port_t *)ctx;
    if ((hp->in_kind == HOST_IO_UDP) && (hp->in_fd >= 0)) {
        (void)host_wait_readable(hp->in_fd, 1);
    }
}

void host_port_make(host_port_t *hp, sk_port_t *p)
{
    p->ctx = hp;
    p->frame_read = host_frame_read;
    p->result_write = host_result_write;
    p->now_us = host_now;
    p->log = host_log;
    p->idle = host_idle;
}

int host_port_close(host_port_t *hp)
{
    int rc = 0;
    if (hp->in_f != NULL) {
        (void)fclose(hp->in_f);
        hp->in_f = NULL;
    }
    if (hp->out_f != NULL) {
        if (fclose(hp->out_f) != 0) {
            rc = -1;
        }
        hp->out_f = NULL;
    }
    if (hp->in_fd >= 0) {
        (void)close(hp->in_fd);
        hp->in_fd = -1;
    }
    if (hp->out_fd >= 0) {
        (void)close(hp->out_fd);
        hp->out_fd = -1;
    }
    return rc;
}
