/*
 * sk_wire.c - encoder and decoder of the wire format (docs/protocol.md).
 *
 * Bytes are written one by one (little-endian whatever the host), floats as
 * their IEEE-754 bit patterns. Decoders check the magic, version, type and
 * the exact size before reading a field, so a short, long or lying packet is
 * SK_E_FORMAT and never read out of bounds.
 *
 * Result body (offsets from the packet start):
 *   20 i32 status   24 u32 flags   28 u16 n_obs   30 u16 n_joints
 *   32 u16 n_segments   34 u8 pose_valid   35 u8 n_markers
 *   36 f32 cost   40 f32 lambda50   44 u32 n_labeled   48 u32 n_ghosts
 *   52 i16 label[n_obs], then 2 zero bytes when n_obs is odd
 *   when n_segments > 0: f32 root[3], f32 quat[4 * n_segments] (w x y z),
 *                        f32 joint[3 * n_joints]
 */
#include "sk_wire.h"

#include <string.h>

static void put_u8(uint8_t *b, size_t at, uint32_t v) { b[at] = (uint8_t)(v & 0xFFU); }

static void put_u16(uint8_t *b, size_t at, uint32_t v)
{
    b[at] = (uint8_t)(v & 0xFFU);
    b[at + 1U] = (uint8_t)((v >> 8) & 0xFFU);
}

static void put_u32(uint8_t *b, size_t at, uint32_t v)
{
    uint32_t i;
    for (i = 0U; i < 4U; i++) {
        b[at + i] = (uint8_t)((v >> (8U * i)) & 0xFFU);
    }
}

static void put_u64(uint8_t *b, size_t at, uint64_t v)
{
    uint32_t i;
    for (i = 0U; i < 8U; i++) {
        b[at + i] = (uint8_t)((v >> (8U * i)) & 0xFFU);
    }
}

static void put_f32(uint8_t *b, size_t at, float f)
{
    uint32_t v;
    (void)memcpy(&v, &f, sizeof v);
    put_u32(b, at, v);
}

static uint32_t get_u16(const uint8_t *b, size_t at)
{
    return (uint32_t)b[at] | ((uint32_t)b[at + 1U] << 8);
}

static uint32_t get_u32(const uint8_t *b, size_t at)
{
    return (uint32_t)b[at] | ((uint32_t)b[at + 1U] << 8) | ((uint32_t)b[at + 2U] << 16) |
           ((uint32_t)b[at + 3U] << 24);
}

static uint64_t get_u64(const uint8_t *b, size_t at)
{
    return (uint64_t)get_u32(b, at) | ((uint64_t)get_u32(b, at + 4U) << 32);
}

static float get_f32(const uint8_t *b, size_t at)
{
    uint32_t v = get_u32(b, at);
    float f;
    (void)memcpy(&f, &v, sizeof f);
    return f;
}

static int64_t u64_to_i64(uint64_t v)
{
    int64_t r;
    (void)memcpy(&r, &v, sizeof r);
    return r;
}

static uint64_t i64_to_u64(int64_t v)
{
    uint64_t r;
    (void)memcpy(&r, &v, sizeof r);
    return r;
}

static void put_header(uint8_t *b, uint32_t type, uint32_t size, uint32_t frame_no, int64_t t_us)
{
    b[0] = (uint8_t)'S';
    b[1] = (uint8_t)'K';
    put_u8(b, 2U, SK_WIRE_VERSION);
    put_u8(b, 3U, type);
    put_u32(b, 4U, size);
    put_u32(b, 8U, frame_no);
    put_u64(b, 12U, i64_to_u64(t_us));
}

sk_status_t sk_wire_header(const uint8_t *buf, size_t len, sk_wire_hdr_t *h)
{
    uint32_t minsz;
    if ((buf == NULL) || (h == NULL)) {
        return SK_E_ARG;
    }
    if (len < SK_WIRE_HDR_BYTES) {
        return SK_E_FORMAT;
    }
    if ((buf[0] != (uint8_t)'S') || (buf[1] != (uint8_t)'K') || ((uint32_t)buf[2] != SK_WIRE_VERSION)) {
        return SK_E_FORMAT;
    }
    h->type = (uint32_t)buf[3];
    h->size = get_u32(buf, 4U);
    h->frame_no = get_u32(buf, 8U);
    h->t_us = u64_to_i64(get_u64(buf, 12U));
    if (h->type == SK_WIRE_FRAME) {
        minsz = SK_WIRE_HDR_BYTES + 4U;
    } else if (h->type == SK_WIRE_RESULT) {
        minsz = SK_WIRE_RESULT_FIXED;
    } else if (h->type == SK_WIRE_END) {
        minsz = SK_WIRE_HDR_BYTES;
    } else {
        return SK_E_FORMAT;
    }
    if ((h->size < minsz) || (h->size > SK_WIRE_MAX_BYTES)) {
        return SK_E_FORMAT;
    }
    return SK_OK;
}

uint32_t sk_wire_frame_bytes(uint32_t n_points)
{
    if (n_points > SK_WIRE_MAX_POINTS) {
        return 0U;
    }
    return SK_WIRE_HDR_BYTES + 4U + (12U * n_points);
}

sk_status_t sk_wire_encode_frame(uint8_t *buf, size_t cap, uint32_t frame_no, int64_t t_us, uint32_t n_points,
                                 const float *xyz, size_t *len)
{
    uint32_t size = sk_wire_frame_bytes(n_points);
    uint32_t i;
    if ((buf == NULL) || (len == NULL) || ((xyz == NULL) && (n_points > 0U))) {
        return SK_E_ARG;
    }
    if ((size == 0U) || ((size_t)size > cap)) {
        return SK_E_CAPACITY;
    }
    put_header(buf, SK_WIRE_FRAME, size, frame_no, t_us);
    put_u16(buf, 20U, n_points);
    put_u16(buf, 22U, 0U);
    for (i = 0U; i < (3U * n_points); i++) {
        put_f32(buf, 24U + (4U * (size_t)i), xyz[i]);
    }
    *len = (size_t)size;
    return SK_OK;
}

sk_status_t sk_wire_decode_frame(const uint8_t *buf, size_t len, float *xyz, uint32_t cap_points,
                                 sk_port_frame_t *f)
{
    sk_wire_hdr_t h;
    uint32_t n;
    uint32_t i;
    sk_status_t st;
    if ((xyz == NULL) || (f == NULL)) {
        return SK_E_ARG;
    }
    st = sk_wire_header(buf, len, &h);
    if (st != SK_OK) {
        return st;
    }
    if ((h.type != SK_WIRE_FRAME) || ((size_t)h.size != len)) {
        return SK_E_FORMAT;
    }
    n = get_u16(buf, 20U);
    if ((n > SK_WIRE_MAX_POINTS) || (get_u16(buf, 22U) != 0U) || (sk_wire_frame_bytes(n) != h.size)) {
        return SK_E_FORMAT;
    }
    if (n > cap_points) {
        return SK_E_CAPACITY;
    }
    for (i = 0U; i < (3U * n); i++) {
        xyz[i] = get_f32(buf, 24U + (4U * (size_t)i));
    }
    f->frame_no = h.frame_no;
    f->frame.t_us = h.t_us;
    f->frame.n_obs = n;
    f->frame.xyz = xyz;
    return SK_OK;
}

static uint32_t result_bytes(uint32_t n_obs, uint32_t n_segments, uint32_t n_joints)
{
    uint32_t size = SK_WIRE_RESULT_FIXED + (2U * n_obs) + (((n_obs & 1U) != 0U) ? 2U : 0U);
    if (n_segments > 0U) {
        size += 12U + (16U * n_segments) + (12U * n_joints);
    }
    return size;
}

sk_status_t sk_wire_encode_result(uint8_t *buf, size_t cap, uint32_t frame_no, const sk_result_t *r,
                                  uint32_t n_segments, size_t *len)
{
    uint32_t n_obs;
    uint32_t ns = 0U;
    uint32_t nj = 0U;
    uint32_t size;
    uint32_t i;
    size_t at;
    if ((buf == NULL) || (r == NULL) || (len == NULL)) {
        return SK_E_ARG;
    }
    n_obs = (r->n_obs <= SK_MAX_OBS) ? r->n_obs : SK_MAX_OBS;
    if (r->pose_valid) {
        ns = (n_segments <= SK_MAX_SEGMENTS) ? n_segments : SK_MAX_SEGMENTS;
        nj = (r->n_joints <= SK_MAX_JOINTS) ? r->n_joints : SK_MAX_JOINTS;
        if (ns == 0U) {
            nj = 0U;
        }
    }
    if ((n_obs > SK_WIRE_MAX_POINTS) || (ns > SK_WIRE_MAX_SEGMENTS) || (nj > SK_WIRE_MAX_JOINTS)) {
        return SK_E_CAPACITY;
    }
    size = result_bytes(n_obs, ns, nj);
    if ((size > SK_WIRE_MAX_BYTES) || ((size_t)size > cap)) {
        return SK_E_CAPACITY;
    }
    (void)memset(buf, 0, (size_t)size);
    put_header(buf, SK_WIRE_RESULT, size, frame_no, r->t_us);
    put_u32(buf, 20U, (uint32_t)(int32_t)r->status);
    put_u32(buf, 24U, r->flags);
    put_u16(buf, 28U, n_obs);
    put_u16(buf, 30U, nj);
    put_u16(buf, 32U, ns);
    put_u8(buf, 34U, (ns > 0U) ? 1U : 0U);
    put_u8(buf, 35U, (r->n_markers <= 255U) ? r->n_markers : 255U);
    put_f32(buf, 36U, r->cost);
    put_f32(buf, 40U, r->lambda50);
    put_u32(buf, 44U, r->n_labeled);
    put_u32(buf, 48U, r->n_ghosts);
    at = SK_WIRE_RESULT_FIXED;
    for (i = 0U; i < n_obs; i++) {
        put_u16(buf, at, (uint32_t)(uint16_t)r->label[i]);
        at += 2U;
    }
    if ((n_obs & 1U) != 0U) {
        at += 2U;
    }
    if (ns > 0U) {
        put_f32(buf, at, r->pose.root_m.x);
        put_f32(buf, at + 4U, r->pose.root_m.y);
        put_f32(buf, at + 8U, r->pose.root_m.z);
        at += 12U;
        for (i = 0U; i < ns; i++) {
            put_f32(buf, at, r->pose.q[i].w);
            put_f32(buf, at + 4U, r->pose.q[i].x);
            put_f32(buf, at + 8U, r->pose.q[i].y);
            put_f32(buf, at + 12U, r->pose.q[i].z);
            at += 16U;
        }
        for (i = 0U; i < nj; i++) {
            put_f32(buf, at, r->joints_m[i].x);
            put_f32(buf, at + 4U, r->joints_m[i].y);
            put_f32(buf, at + 8U, r->joints_m[i].z);
            at += 12U;
        }
    }
    *len = (size_t)size;
    return SK_OK;
}

sk_status_t sk_wire_decode_result(const uint8_t *buf, size_t len, sk_wire_result_t *out)
{
    sk_wire_hdr_t h;
    sk_status_t st;
    uint32_t n_obs;
    uint32_t ns;
    uint32_t nj;
    uint32_t i;
    size_t at;
    if (out == NULL) {
        return SK_E_ARG;
    }
    st = sk_wire_header(buf, len, &h);
    if (st != SK_OK) {
        return st;
    }
    if ((h.type != SK_WIRE_RESULT) || ((size_t)h.size != len)) {
        return SK_E_FORMAT;
    }
    n_obs = get_u16(buf, 28U);
    nj = get_u16(buf, 30U);
    ns = get_u16(buf, 32U);
    if ((n_obs > SK_WIRE_MAX_POINTS) || (ns > SK_WIRE_MAX_SEGMENTS) || (nj > SK_WIRE_MAX_JOINTS) ||
        ((ns == 0U) && (nj > 0U)) || (result_bytes(n_obs, ns, nj) != h.size) ||
        ((uint32_t)buf[34] != ((ns > 0U) ? 1U : 0U))) {
        return SK_E_FORMAT;
    }
    (void)memset(out, 0, sizeof *out);
    out->frame_no = h.frame_no;
    out->t_us = h.t_us;
    {
        uint32_t s = get_u32(buf, 20U);
        (void)memcpy(&out->status, &s, sizeof s);
    }
    out->flags = get_u32(buf, 24U);
    out->n_obs = n_obs;
    out->n_joints = nj;
    out->n_segments = ns;
    out->pose_valid = (uint32_t)buf[34];
    out->n_markers = (uint32_t)buf[35];
    out->cost = get_f32(buf, 36U);
    out->lambda50 = get_f32(buf, 40U);
    out->n_labeled = get_u32(buf, 44U);
    out->n_ghosts = get_u32(buf, 48U);
    /* counts of the labels that follow: neither may exceed them */
    if ((out->n_labeled > n_obs) || (out->n_ghosts > (n_obs - out->n_labeled))) {
        (void)memset(out, 0, sizeof *out);
        return SK_E_FORMAT;
    }
    at = SK_WIRE_RESULT_FIXED;
    for (i = 0U; i < n_obs; i++) {
        uint16_t u = (uint16_t)get_u16(buf, at);
        (void)memcpy(&out->label[i], &u, sizeof u);
        /* a marker id below n_markers (255: 255 or more markers) or SK_LABEL_* */
        if ((out->label[i] < SK_WIRE_LABEL_MIN) ||
            ((out->n_markers < 255U) && (out->label[i] >= (int16_t)out->n_markers))) {
            (void)memset(out, 0, sizeof *out);
            return SK_E_FORMAT;
        }
        at += 2U;
    }
    if ((n_obs & 1U) != 0U) {
        if (get_u16(buf, at) != 0U) {
            (void)memset(out, 0, sizeof *out);
            return SK_E_FORMAT;
        }
        at += 2U;
    }
    if (ns > 0U) {
        for (i = 0U; i < 3U; i++) {
            out->root[i] = get_f32(buf, at);
            at += 4U;
        }
        for (i = 0U; i < (4U * ns); i++) {
            out->quat[i] = get_f32(buf, at);
            at += 4U;
        }
        for (i = 0U; i < (3U * nj); i++) {
            out->joint[i] = get_f32(buf, at);
            at += 4U;
        }
    }
    return SK_OK;
}

sk_status_t sk_wire_encode_end(uint8_t *buf, size_t cap, uint32_t frame_no, size_t *len)
{
    if ((buf == NULL) || (len == NULL)) {
        return SK_E_ARG;
    }
    if (cap < (size_t)SK_WIRE_HDR_BYTES) {
        return SK_E_CAPACITY;
    }
    put_header(buf, SK_WIRE_END, SK_WIRE_HDR_BYTES, frame_no, 0);
    *len = (size_t)SK_WIRE_HDR_BYTES;
    return SK_OK;
}
