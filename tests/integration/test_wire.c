/*
 * test_wire.c - the wire-format decoders (port/sk_wire.c, docs/protocol.md)
 * on good packets and on packets broken one field at a time: every broken
 * one is SK_E_FORMAT (or SK_E_CAPACITY), never trusted.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "sk_wire.h"

static uint8_t g_pkt[SK_WIRE_MAX_BYTES];
static uint8_t g_bad[SK_WIRE_MAX_BYTES];
static sk_result_t g_res;
static sk_wire_result_t g_out;

/* a result of 5 observations (odd: padded), 3 markers, 2 segments */
static size_t make_result(void)
{
    size_t len = 0;
    memset(&g_res, 0, sizeof g_res);
    g_res.status = SK_OK;
    g_res.n_obs = 5;
    g_res.label[0] = 0;
    g_res.label[1] = 2;
    g_res.label[2] = SK_LABEL_GHOST;
    g_res.label[3] = 1;
    g_res.label[4] = SK_LABEL_DUPLICATE;
    g_res.n_labeled = 3;
    g_res.n_ghosts = 1;
    g_res.n_markers = 3;
    g_res.pose_valid = true;
    g_res.pose.q[0].w = 1.0f;
    g_res.pose.q[1].w = 1.0f;
    g_res.n_joints = 2;
    g_res.joints_m[1] = sk_vec3(0.5f, 0.25f, 1.0f);
    assert_int_equal(sk_wire_encode_result(g_pkt, sizeof g_pkt, 7U, &g_res, 2U, &len), SK_OK);
    return len;
}

static void put16(uint8_t *b, size_t at, uint16_t v)
{
    b[at] = (uint8_t)(v & 0xFFU);
    b[at + 1] = (uint8_t)(v >> 8);
}

static void put32(uint8_t *b, size_t at, uint32_t v)
{
    put16(b, at, (uint16_t)(v & 0xFFFFU));
    put16(b, at + 2, (uint16_t)(v >> 16));
}

static void test_result_round_trip(void **state)
{
    size_t len = make_result();
    (void)state;
    assert_int_equal(sk_wire_decode_result(g_pkt, len, &g_out), SK_OK);
    assert_int_equal(g_out.frame_no, 7);
    assert_int_equal(g_out.n_obs, 5);
    assert_int_equal(g_out.label[1], 2);
    assert_int_equal(g_out.label[4], SK_LABEL_DUPLICATE);
    assert_int_equal(g_out.n_labeled, 3);
    assert_int_equal(g_out.n_joints, 2);
    assert_true(g_out.joint[3 + 1] == 0.25f);
}

static void test_result_counts_checked(void **state)
{
    size_t len = make_result();
    (void)state;
    memcpy(g_bad, g_pkt, len);
    put32(g_bad, 44, 6); /* more labeled than observations */
    assert_int_equal(sk_wire_decode_result(g_bad, len, &g_out), SK_E_FORMAT);
    assert_int_equal(g_out.n_obs, 0); /* nothing of it kept */
    memcpy(g_bad, g_pkt, len);
    put32(g_bad, 48, 3); /* labeled + ghosts > observations */
    assert_int_equal(sk_wire_decode_result(g_bad, len, &g_out), SK_E_FORMAT);
}

static void test_result_labels_checked(void **state)
{
    size_t len = make_result();
    (void)state;
    memcpy(g_bad, g_pkt, len);
    put16(g_bad, 52 + 2 * 1, 3); /* marker id 3 of 3 markers */
    assert_int_equal(sk_wire_decode_result(g_bad, len, &g_out), SK_E_FORMAT);
    memcpy(g_bad, g_pkt, len);
    put16(g_bad, 52 + 2 * 2, (uint16_t)(int16_t)-5); /* below SK_LABEL_NONE */
    assert_int_equal(sk_wire_decode_result(g_bad, len, &g_out), SK_E_FORMAT);
    memcpy(g_bad, g_pkt, len);
    put16(g_bad, 52 + 2 * 5, 1); /* the padding after an odd count */
    assert_int_equal(sk_wire_decode_result(g_bad, len, &g_out), SK_E_FORMAT);
    /* 255 markers means "255 or more": any id passes */
    memcpy(g_bad, g_pkt, len);
    g_bad[35] = 255;
    put16(g_bad, 52, 300);
    assert_int_equal(sk_wire_decode_result(g_bad, len, &g_out), SK_OK);
    assert_int_equal(g_out.label[0], 300);
}

static void test_result_truncated_and_resized(void **state)
{
    size_t len = make_result();
    size_t n;
    (void)state;
    for (n = 0; n < len; n++) {
        assert_int_not_equal(sk_wire_decode_result(g_pkt, n, &g_out), SK_OK);
    }
    memcpy(g_bad, g_pkt, len);
    put32(g_bad, 4, (uint32_t)len + 4U); /* size field disagrees with the datagram */
    assert_int_equal(sk_wire_decode_result(g_bad, len, &g_out), SK_E_FORMAT);
}

static void test_frame_round_trip_and_capacity(void **state)
{
    float xyz[9] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
    float back[9];
    sk_port_frame_t f;
    size_t len = 0;
    (void)state;
    assert_int_equal(sk_wire_encode_frame(g_pkt, sizeof g_pkt, 3U, 1000, 3U, xyz, &len), SK_OK);
    assert_int_equal(len, sk_wire_frame_bytes(3U));
    assert_int_equal(sk_wire_decode_frame(g_pkt, len, back, 3U, &f), SK_OK);
    assert_int_equal(f.frame.n_obs, 3);
    assert_true(back[8] == 9.0f);
    assert_int_equal(sk_wire_decode_frame(g_pkt, len, back, 2U, &f), SK_E_CAPACITY);
    assert_int_equal(sk_wire_decode_frame(g_pkt, len - 1U, back, 3U, &f), SK_E_FORMAT);
    g_pkt[22] = 1; /* reserved */
    assert_int_equal(sk_wire_decode_frame(g_pkt, len, back, 3U, &f), SK_E_FORMAT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_result_round_trip),
        cmocka_unit_test(test_result_counts_checked),
        cmocka_unit_test(test_result_labels_checked),
        cmocka_unit_test(test_result_truncated_and_resized),
        cmocka_unit_test(test_frame_round_trip_and_capacity),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
