/*
 * sk_wire.h - the binary wire format of frames and results (docs/protocol.md).
 *
 * One format for UDP datagrams (one packet per datagram) and for files (the
 * packets back to back): the host port, the hub firmware (over semihosting)
 * and the sim's replay all speak it. Little-endian, every size bounded by the
 * constants below; a decoder checks every field before it trusts one and
 * returns SK_E_FORMAT (malformed) or SK_E_CAPACITY (more points than the
 * receiver holds) without touching its outputs beyond the header.
 *
 * Header, 20 bytes, every packet:
 *   0  u8[2] magic 'S' 'K'      2  u8  version (1)      3  u8 type
 *   4  u32   size (whole packet, header included)
 *   8  u32   frame number       12 i64 time, microseconds
 * Frame (type 1): 20 u16 n_points, 22 u16 0, 24 f32 x, y, z per point (m).
 * Result (type 2): see sk_wire.c / docs/protocol.md.
 * End (type 3): the header alone; the stream ends.
 */
#ifndef SKELTRACK_SK_WIRE_H
#define SKELTRACK_SK_WIRE_H

#include <stddef.h>
#include <stdint.h>
#include "port.h"
#include "skeltrack/sk_status.h"
#include "skeltrack/sk_tracker.h"

#define SK_WIRE_VERSION 1U
#define SK_WIRE_HDR_BYTES 20U
#define SK_WIRE_MAX_POINTS 1024U   /* points in a frame, labels in a result */
#define SK_WIRE_MAX_SEGMENTS 64U
#define SK_WIRE_MAX_JOINTS 128U
#define SK_WIRE_MAX_BYTES 16384U   /* no packet is larger */
#define SK_WIRE_RESULT_FIXED 52U   /* header + fixed part of a result */
#define SK_WIRE_LABEL_MIN SK_LABEL_NONE /* lowest SK_LABEL_* value a result carries */

#define SK_WIRE_FRAME 1U
#define SK_WIRE_RESULT 2U
#define SK_WIRE_END 3U

typedef struct {
    uint32_t type;
    uint32_t size;
    uint32_t frame_no;
    int64_t t_us;
} sk_wire_hdr_t;

/* A decoded result (host side: tests, comparison). */
typedef struct {
    uint32_t frame_no;
    int64_t t_us;
    int32_t status;
    uint32_t flags;
    uint32_t n_obs;
    uint32_t n_joints;   /* 0 when no pose was published */
    uint32_t n_segments; /* 0 when no pose was published */
    uint32_t pose_valid;
    uint32_t n_markers;
    float cost;
    float lambda50;
    uint32_t n_labeled;
    uint32_t n_ghosts;
    int16_t label[SK_WIRE_MAX_POINTS];
    float root[3];
    float quat[4U * SK_WIRE_MAX_SEGMENTS]; /* w, x, y, z per segment */
    float joint[3U * SK_WIRE_MAX_JOINTS];
} sk_wire_result_t;

/* Check the first SK_WIRE_HDR_BYTES of buf (len of them present): magic,
 * version, known type, size within [minimum of the type, SK_WIRE_MAX_BYTES].
 * SK_OK, SK_E_ARG, SK_E_FORMAT. */
sk_status_t sk_wire_header(const uint8_t *buf, size_t len, sk_wire_hdr_t *h);

/* Bytes of a frame of n points (0 when n > SK_WIRE_MAX_POINTS). */
uint32_t sk_wire_frame_bytes(uint32_t n_points);

sk_status_t sk_wire_encode_frame(uint8_t *buf, size_t cap, uint32_t frame_no, int64_t t_us, uint32_t n_points,
                                 const float *xyz, size_t *len);

/* Decode a whole frame packet of len bytes; points go to xyz (room for
 * cap_points points) and f->frame.xyz points at xyz. SK_OK, SK_E_FORMAT
 * (malformed, not a frame, size disagrees), SK_E_CAPACITY (n > cap_points). */
sk_status_t sk_wire_decode_frame(const uint8_t *buf, size_t len, float *xyz, uint32_t cap_points,
                                 sk_port_frame_t *f);

/* A result of a tracker whose model has n_segments segments. */
sk_status_t sk_wire_encode_result(uint8_t *buf, size_t cap, uint32_t frame_no, const sk_result_t *r,
                                  uint32_t n_segments, size_t *len);
sk_status_t sk_wire_decode_result(const uint8_t *buf, size_t len, sk_wire_result_t *out);

sk_status_t sk_wire_encode_end(uint8_t *buf, size_t cap, uint32_t frame_no, size_t *len);

#endif /* SKELTRACK_SK_WIRE_H */
