/*
 * cmd_replay.c - `skeltrack replay`: a recording as a camera system would
 * send it, in the wire format of docs/protocol.md, to a UDP port on the
 * loopback (paced at the recording's rate) or to a file (the hub firmware's
 * input).
 *
 * As in `track`, the recording's labels never leave this program: each
 * frame's present points (markers and unlabeled points, not model outputs)
 * are shuffled with the same seeded generator as track.c, in the same order,
 * so `replay` + `serve` and `track` feed the core the same frames.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "shuffle.h"
#include "cli.h"
#include "host/host_port.h"
#include "rec.h"
#include "sk_wire.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: skeltrack replay REC.(c3d|trc) (--to 127.0.0.1:PORT | --to-file FRAMES.skw)\n"
            "                        [--rate-x X] [--seed N] [--max-frames N] [--seconds S]\n"
            "                        [--malformed N] [--no-end] [--quiet]\n"
            "  --to HOST:PORT   UDP destination, loopback only; paced at X times the recording's rate\n"
            "  --to-file F      write the packets back to back to F (no pacing)\n"
            "  --rate-x X       speed factor (1 = real time, 0 = as fast as possible; default 1)\n"
            "  --seed N         shuffle seed (default 1, as `track`)\n"
            "  --malformed N    send a burst of N malformed packets half-way (tests)\n"
            "  --no-end         do not send the END packet at the end\n"
            "Labels are dropped and each frame shuffled, as `track` does.\n");
}

static void sleep_until_us(uint64_t t)
{
    uint64_t now = host_now_us();
    if (t > now) {
        struct timespec ts;
        uint64_t d = t - now;
        ts.tv_sec = (time_t)(d / 1000000U);
        ts.tv_nsec = (long)((d % 1000000U) * 1000U);
        nanosleep(&ts, NULL);
    }
}

/* Malformed packet k of a burst, in buf; its length. */
static size_t make_malformed(uint8_t *buf, size_t cap, int k, uint64_t *rng)
{
    size_t len = 0;
    float xyz[6] = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f};
    size_t i;
    switch (k % 7) {
    case 0: /* bad magic */
        sk_wire_encode_frame(buf, cap, 999999u, 1, 2, xyz, &len);
        buf[0] = 'X';
        break;
    case 1: /* truncated */
        sk_wire_encode_frame(buf, cap, 999999u, 1, 2, xyz, &len);
        len -= 5;
        break;
    case 2: /* size field lies */
        sk_wire_encode_frame(buf, cap, 999999u, 1, 2, xyz, &len);
        buf[4] = 0xFF;
        buf[5] = 0xFF;
        break;
    case 3: /* n_points larger than the packet */
        sk_wire_encode_frame(buf, cap, 999999u, 1, 2, xyz, &len);
        buf[20] = 0x00;
        buf[21] = 0x04;
        break;
    case 4: /* oversized: more points than the receiver holds */
    {
        static float big[3 * SK_WIRE_MAX_POINTS];
        for (i = 0; i < 3 * SK_WIRE_MAX_POINTS; i++) big[i] = 1.0f;
        sk_wire_encode_frame(buf, cap, 999999u, 1, SK_WIRE_MAX_POINTS, big, &len);
        break;
    }
    case 5: /* unknown version */
        sk_wire_encode_frame(buf, cap, 999999u, 1, 2, xyz, &len);
        buf[2] = 77;
        break;
    default: /* garbage */
        len = 64 + (size_t)(sim_rng_next(rng) % 512u);
        for (i = 0; i < len; i++) buf[i] = (uint8_t)(sim_rng_next(rng) >> 56);
        break;
    }
    return len;
}

int cmd_replay(int argc, char **argv)
{
    const char *in = NULL, *to = NULL, *to_file = NULL;
    double rate_x = 1.0, seconds = 0.0;
    uint64_t seed = 1;
    long max_frames = 0, f, nf;
    int malformed = 0, send_end = 1, quiet = 0, i, up, sign = 1, rc = 1;
    uint16_t port = 0;
    int fd = -1;
    FILE *out = NULL;
    rec_t rec;
    char err[512];
    static uint8_t buf[SK_WIRE_MAX_BYTES];
    int *order = NULL;
    float *xyz = NULL;
    uint64_t rng, mrng = 12345, t_start;
    long sent = 0, bad_sent = 0;

    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = (i + 1 < argc) ? argv[i + 1] : NULL;
#define NEEDV CLI_NEEDV("replay")
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return 0; }
        else if (!strcmp(a, "--to")) { NEEDV; to = v; }
        else if (!strcmp(a, "--to-file")) { NEEDV; to_file = v; }
        else if (!strcmp(a, "--rate-x")) {
            char *end;
            NEEDV;
            rate_x = strtod(v, &end);
            if (*end || !(rate_x >= 0.0 && rate_x <= 1000.0)) { cli_error("replay: bad --rate-x '%s'", v); return 2; }
        }
        else if (!strcmp(a, "--seed")) { NEEDV; seed = strtoull(v, NULL, 10); }
        else if (!strcmp(a, "--max-frames")) { NEEDV; max_frames = strtol(v, NULL, 10); }
        else if (!strcmp(a, "--seconds")) { NEEDV; seconds = strtod(v, NULL); }
        else if (!strcmp(a, "--malformed")) {
            NEEDV;
            malformed = atoi(v);
            if (malformed < 0 || malformed > 100000) { cli_error("replay: bad --malformed '%s'", v); return 2; }
        }
        else if (!strcmp(a, "--no-end")) { send_end = 0; }
        else if (!strcmp(a, "--quiet")) { quiet = 1; }
        else if (a[0] == '-') { cli_error("replay: unknown option '%s' (try --help)", a); return 2; }
        else if (!in) { in = a; }
        else { cli_error("replay: more than one recording given"); return 2; }
#undef NEEDV
    }
    if (!in || (!to == !to_file)) {
        cli_error("replay: a recording and one of --to or --to-file are required (try --help)");
        return 2;
    }
    if (to && host_parse_loopback(to, &port) != 0) {
        cli_error("replay: --to must be 127.0.0.1:PORT (loopback only), not '%s'", to);
        return 2;
    }
    memset(&rec, 0, sizeof rec);
    if (rec_read_any(in, &rec, err, sizeof err) != 0) {
        cli_error("%s", err);
        return 1;
    }
    if (!(rec.rate_hz > 0.0)) {
        cli_error("%s: no frame rate", in);
        goto done;
    }
    up = rec_detect_up(&rec, &sign);
    if (up < 0) { up = 2; sign = 1; }
    rec_make_z_up(&rec, up, sign);
    nf = rec.n_frames;
    if (max_frames > 0 && max_frames < nf) nf = max_frames;
    if (seconds > 0.0 && (long)(seconds * rec.rate_hz) < nf) nf = (long)(seconds * rec.rate_hz);
    order = malloc(sizeof(int) * (size_t)(rec.n_points + 1));
    xyz = malloc(sizeof(float) * 3 * (size_t)(rec.n_points + 1));
    if (!order || !xyz) { cli_error("out of memory"); goto done; }
    if (to) {
        fd = host_udp_socket();
        if (fd < 0) { cli_error("replay: cannot open a UDP socket"); goto done; }
    } else {
        out = fopen(to_file, "wb");
        if (!out) { cli_error("replay: cannot create %s", to_file); goto done; }
    }
    rng = seed * 0x9E3779B97F4A7C15ULL + 1;
    t_start = host_now_us() + 20000u;
    for (f = 0; f < nf; f++) {
        int n = 0, p, k;
        int64_t t_us;
        size_t len = 0;
        for (p = 0; p < rec.n_points; p++) {
            if (rec.points[p].kind == REC_MODEL || !rec_present(&rec, f, p)) continue;
            order[n++] = p;
        }
        sim_shuffle(order, n, &rng);
        for (k = 0; k < n; k++) memcpy(&xyz[3 * k], rec_at_c(&rec, f, order[k]), 3 * sizeof(float));
        t_us = rec.time_s ? (int64_t)llround(rec.time_s[f] * 1e6) : (int64_t)llround((double)f * 1e6 / rec.rate_hz);
        if (rec.time_s && f > 0 && t_us <= (int64_t)llround(rec.time_s[f - 1] * 1e6)) {
            t_us = (int64_t)llround((double)f * 1e6 / rec.rate_hz);
        }
        if (sk_wire_encode_frame(buf, sizeof buf, (uint32_t)f, t_us, (uint32_t)n, xyz, &len) != SK_OK) {
            cli_error("replay: frame %ld has too many points (%d)", f, n);
            goto done;
        }
        if (to) {
            if (rate_x > 0.0) sleep_until_us(t_start + (uint64_t)((double)f * 1e6 / rec.rate_hz / rate_x));
            if (host_udp_send(fd, port, buf, len) != 0) { cli_error("replay: send failed at frame %ld", f); goto done; }
            if (malformed > 0 && f == nf / 2) {
                int b;
                for (b = 0; b < malformed; b++) {
                    static uint8_t mb[SK_WIRE_MAX_BYTES + 64];
                    size_t ml = make_malformed(mb, sizeof mb, b, &mrng);
                    if (host_udp_send(fd, port, mb, ml) == 0) bad_sent++;
                }
            }
        } else if (fwrite(buf, 1, len, out) != len) {
            cli_error("replay: write failed: %s", to_file);
            goto done;
        }
        sent++;
        if (!quiet && isatty(2) && (f % 300) == 0) fprintf(stderr, "\rreplay %ld/%ld", f, nf);
    }
    if (!quiet && isatty(2)) fprintf(stderr, "\r%30s\r", "");
    if (send_end) {
        size_t len = 0;
        sk_wire_encode_end(buf, sizeof buf, (uint32_t)nf, &len);
        if (to) {
            struct timespec ts = {0, 50000000L};
            nanosleep(&ts, NULL);
            host_udp_send(fd, port, buf, len);
        } else {
            fwrite(buf, 1, len, out);
        }
    }
    if (out && fclose(out) != 0) {
        out = NULL;
        cli_error("replay: write failed: %s", to_file);
        goto done;
    }
    out = NULL;
    if (!quiet) printf("frames_sent: %ld\nmalformed_sent: %ld\nrate_hz: %g\n", sent, bad_sent, rec.rate_hz);
    rc = 0;
done:
    if (out) fclose(out);
    if (fd >= 0) close(fd);
    free(order);
    free(xyz);
    rec_free(&rec);
    return rc;
}
