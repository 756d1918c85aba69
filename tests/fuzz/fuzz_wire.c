/*
 * fuzz_wire.c - libFuzzer harness for the wire-format packet parser
 * (port/sk_wire.c, docs/protocol.md), the code every port runs on bytes from
 * the network or a file before anything trusts them.
 * Built and run by `make fuzz` (tools/fuzz.sh). Seeds: frame, result and end
 * packets of a short synthetic recording, back to back (seed_gen.c).
 *
 * The input is read two ways:
 *  1. as one UDP datagram: header check, then frame decode (receivers with
 *     room for SK_MAX_OBS points and for 3 points) and result decode;
 *  2. as a file stream (packets back to back): header, then the packet of
 *     its size; after a bad header the scan moves on by one byte (a file
 *     port stops there; scanning on reaches more packets).
 * Invariants (abort() when broken): a header accepted has a known type and
 * a size in [20, SK_WIRE_MAX_BYTES]; a frame decoded has at most the
 * receiver's points, the header's frame number and time, and re-encodes to
 * the very bytes it came from; a result decoded has its counts within the
 * wire bounds; statuses are the documented ones.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "sk_wire.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static float g_xyz[3U * SK_WIRE_MAX_POINTS];
static uint8_t g_enc[SK_WIRE_MAX_BYTES];
static sk_wire_result_t g_res;

static void check_frame(const uint8_t *pkt, size_t len, uint32_t cap)
{
    sk_port_frame_t f;
    sk_status_t st;
    size_t n_enc = 0;
    memset(&f, 0, sizeof f);
    st = sk_wire_decode_frame(pkt, len, g_xyz, cap, &f);
    if (st == SK_OK) {
        sk_wire_hdr_t h;
        if (sk_wire_header(pkt, len, &h) != SK_OK || h.type != SK_WIRE_FRAME) abort();
        if (f.frame.n_obs > cap || f.frame.xyz != g_xyz) abort();
        if (f.frame_no != h.frame_no || f.frame.t_us != h.t_us) abort();
        if (sk_wire_frame_bytes(f.frame.n_obs) != len) abort();
        if (sk_wire_encode_frame(g_enc, sizeof g_enc, f.frame_no, f.frame.t_us, f.frame.n_obs, g_xyz, &n_enc) != SK_OK)
            abort();
        if (n_enc != len || memcmp(g_enc, pkt, len) != 0) abort();
    } else if (st != SK_E_FORMAT && st != SK_E_CAPACITY) {
        abort();
    }
}

static void check_result(const uint8_t *pkt, size_t len)
{
    sk_status_t st = sk_wire_decode_result(pkt, len, &g_res);
    if (st == SK_OK) {
        if (g_res.n_obs > SK_WIRE_MAX_POINTS || g_res.n_joints > SK_WIRE_MAX_JOINTS ||
            g_res.n_segments > SK_WIRE_MAX_SEGMENTS || g_res.n_labeled > g_res.n_obs) {
            abort();
        }
    } else if (st != SK_E_FORMAT && st != SK_E_CAPACITY) {
        abort();
    }
}

static void check_packet(const uint8_t *pkt, size_t len)
{
    check_frame(pkt, len, SK_MAX_OBS);
    check_frame(pkt, len, 3U);
    check_result(pkt, len);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    size_t pos = 0;
    sk_wire_hdr_t h;
    sk_status_t st;
    /* 1. one datagram */
    st = sk_wire_header(data, size, &h);
    if (st == SK_OK) {
        if (h.type < SK_WIRE_FRAME || h.type > SK_WIRE_END || h.size < SK_WIRE_HDR_BYTES ||
            h.size > SK_WIRE_MAX_BYTES) {
            abort();
        }
    } else if (st != SK_E_FORMAT && st != SK_E_ARG) {
        abort();
    }
    check_packet(data, size);
    /* 2. a stream of packets; each step advances pos, so the loop ends */
    while (pos + SK_WIRE_HDR_BYTES <= size) {
        st = sk_wire_header(data + pos, size - pos, &h);
        if (st != SK_OK) {
            pos++;
            continue;
        }
        if ((size_t)h.size > size - pos) {
            break; /* truncated last packet */
        }
        check_packet(data + pos, (size_t)h.size);
        pos += (size_t)h.size;
    }
    return 0;
}
