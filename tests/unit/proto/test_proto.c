/* test_proto.c - codec round trips and the decoders' refusal of bad frames. */
#include <stdarg.h>           /* cmocka */
#include <stddef.h>           /* cmocka */
#include <setjmp.h>           /* cmocka */
#include <cmocka.h>
#include <string.h>           /* memset */
#include "proto/proto.h"      /* codec */
#include "proto/proto_text.h" /* proto_*_name */

static uint32_t lcg = 12345;
static uint32_t rnd(void)
{
    lcg = lcg * 1664525U + 1013904223U;
    return lcg ^ (lcg >> 15);
}

static void test_round_trips(void **state)
{
    (void)state;
    struct can_frame f;
    for (int i = 0; i < 1000; i++) {
        proto_sensor_t s = { (int32_t)rnd(), (int32_t)(rnd() % 16777216) - 8388608, (uint8_t)(rnd() & 15),
                             (uint8_t)(rnd() & 15) }, s2;
        proto_encode_sensor(&f, &s);
        assert_int_equal(f.can_id, 0x182);
        assert_int_equal(f.can_dlc, 8);
        assert_int_equal(proto_decode_sensor(&f, &s2), PROTO_OK);
        assert_int_equal(s2.encoder_counts, s.encoder_counts);
        assert_int_equal(s2.adc_counts, s.adc_counts);
        assert_int_equal(s2.inputs, s.inputs);
        assert_int_equal(s2.seq, s.seq);

        proto_drive_cmd_t d = { (int32_t)rnd(), (rnd() & 1) != 0, (uint8_t)rnd() }, d2;
        proto_encode_drive_cmd(&f, &d);
        assert_int_equal(proto_decode_drive_cmd(&f, &d2), PROTO_OK);
        assert_int_equal(d2.velocity_nm_per_s, d.velocity_nm_per_s);
        assert_int_equal(d2.enable, d.enable);
        assert_int_equal(d2.seq, d.seq);

        proto_telem_force_t t = { (int32_t)rnd(), (uint16_t)rnd(), (uint8_t)rnd(), (uint8_t)(rnd() % 10) }, t2;
        proto_encode_telem_force(&f, &t);
        assert_int_equal(proto_decode_telem_force(&f, &t2), PROTO_OK);
        assert_memory_equal(&t, &t2, sizeof t);

        proto_telem_motion_t m = { (int32_t)rnd(), (int32_t)rnd() }, m2;
        proto_encode_telem_motion(&f, &m);
        assert_int_equal(proto_decode_telem_motion(&f, &m2), PROTO_OK);
        assert_memory_equal(&m, &m2, sizeof m);

        proto_status_t st = { (uint8_t)(rnd() % 10), (uint8_t)rnd(), (uint16_t)rnd(), rnd() }, st2;
        proto_encode_status(&f, &st);
        assert_int_equal(proto_decode_status(&f, &st2), PROTO_OK);
        assert_memory_equal(&st, &st2, sizeof st);

        proto_emcy_t e = { (uint16_t)rnd(), (uint8_t)rnd(), (uint8_t)rnd(), (int32_t)rnd() }, e2;
        proto_encode_emcy(&f, PROTO_NODE_PLANT, &e);
        assert_int_equal(f.can_id, 0x082);
        assert_int_equal(proto_decode_emcy(&f, PROTO_NODE_PLANT, &e2), PROTO_OK);
        assert_memory_equal(&e, &e2, sizeof e);
        assert_int_equal(proto_decode_emcy(&f, PROTO_NODE_CONTROLLER, &e2), PROTO_E_ID);

        proto_result_t r = { (uint8_t)(rnd() % PROTO_RES_COUNT), (uint8_t)(rnd() % 14), (uint8_t)(rnd() & 7),
                             (int32_t)rnd(), (uint8_t)rnd(), (uint8_t)rnd() }, r2;
        proto_encode_result(&f, &r);
        assert_int_equal(proto_decode_result(&f, &r2), PROTO_OK);
        assert_int_equal(r2.index, r.index);
        assert_int_equal(r2.method, r.method);
        assert_int_equal(r2.quality, r.quality);
        assert_int_equal(r2.value, r.value);
        assert_int_equal(r2.total, r.total);
        assert_int_equal(r2.set_seq, r.set_seq);

        proto_host_cmd_t h = { (uint8_t)(1 + rnd() % 7), (int32_t)rnd(), (uint8_t)rnd() }, h2;
        proto_encode_host_cmd(&f, &h);
        assert_int_equal(proto_decode_host_cmd(&f, &h2), PROTO_OK);
        assert_int_equal(h2.command, h.command);
        assert_int_equal(h2.argument, h.argument);
        assert_int_equal(h2.source, h.source);

        proto_sdo_t sd = { (uint8_t)rnd(), (uint16_t)rnd(), (uint8_t)rnd(), rnd() }, sd2;
        proto_encode_sdo(&f, PROTO_ID_SDO_RX(PROTO_NODE_CONTROLLER), &sd);
        assert_int_equal(f.can_id, 0x601);
        assert_int_equal(proto_decode_sdo(&f, 0x601, &sd2), PROTO_OK);
        assert_int_equal(sd2.command, sd.command);
        assert_int_equal(sd2.index, sd.index);
        assert_int_equal(sd2.subindex, sd.subindex);
        assert_int_equal(sd2.data, sd.data);
    }
    proto_sync_t y = { 240 }, y2;
    proto_encode_sync(&f, &y);
    assert_int_equal(f.can_id, 0x080);
    assert_int_equal(f.can_dlc, 1);
    assert_int_equal(proto_decode_sync(&f, &y2), PROTO_OK);
    assert_int_equal(y2.counter, 240);
    proto_heartbeat_t hb = { PROTO_HB_OPERATIONAL }, hb2;
    proto_encode_heartbeat(&f, PROTO_NODE_PLANT, &hb);
    assert_int_equal(f.can_id, 0x702);
    assert_int_equal(f.data[0], 5);
    assert_int_equal(proto_decode_heartbeat(&f, PROTO_NODE_PLANT, &hb2), PROTO_OK);
    assert_int_equal(hb2.state, 5);
    proto_nmt_t n = { PROTO_NMT_STOP, 1 }, n2;
    proto_encode_nmt(&f, &n);
    assert_int_equal(f.can_id, 0);
    assert_int_equal(proto_decode_nmt(&f, &n2), PROTO_OK);
    assert_int_equal(n2.command, 2);
}

/* Known bytes: the layout is little-endian as the DBC says. */
static void test_known_bytes(void **state)
{
    (void)state;
    struct can_frame f;
    proto_sensor_t s = { .encoder_counts = 0x01020304, .adc_counts = -2, .inputs = 0x5, .seq = 0xA };
    proto_encode_sensor(&f, &s);
    const uint8_t want[8] = { 0x04, 0x03, 0x02, 0x01, 0xFE, 0xFF, 0xFF, 0xA5 };
    assert_memory_equal(f.data, want, 8);
    proto_drive_cmd_t d = { .velocity_nm_per_s = 83333, .enable = true, .seq = 7 };
    proto_encode_drive_cmd(&f, &d);
    const uint8_t want_d[6] = { 0x85, 0x45, 0x01, 0x00, 0x01, 0x07 };
    assert_int_equal(f.can_dlc, 6);
    assert_memory_equal(f.data, want_d, 6);
}

/* Every decoder refuses a frame that is not exactly its message. */
static void test_bad_frames(void **state)
{
    (void)state;
    struct can_frame f;
    proto_sensor_t s = { 1, 2, 3, 4 }, out;
    proto_encode_sensor(&f, &s);
    struct can_frame bad = f;
    bad.can_dlc = 7;
    assert_int_equal(proto_decode_sensor(&bad, &out), PROTO_E_DLC);
    bad = f;
    bad.can_dlc = 9; /* longer than classical CAN allows */
    assert_int_equal(proto_decode_sensor(&bad, &out), PROTO_E_DLC);
    bad = f;
    bad.can_id |= CAN_RTR_FLAG;
    assert_int_equal(proto_decode_sensor(&bad, &out), PROTO_E_FLAGS);
    bad = f;
    bad.can_id |= CAN_EFF_FLAG;
    assert_int_equal(proto_decode_sensor(&bad, &out), PROTO_E_FLAGS);
    bad = f;
    bad.can_id = 0x183;
    assert_int_equal(proto_decode_sensor(&bad, &out), PROTO_E_ID);

    proto_host_cmd_t h = { PROTO_CMD_START, 0, PROTO_NODE_HOST }, h2;
    proto_encode_host_cmd(&f, &h);
    f.data[0] = 99; /* unknown command */
    assert_int_equal(proto_decode_host_cmd(&f, &h2), PROTO_E_VALUE);
    f.data[0] = 0;
    assert_int_equal(proto_decode_host_cmd(&f, &h2), PROTO_E_VALUE);

    proto_sync_t y = { 1 }, y2;
    proto_encode_sync(&f, &y);
    f.data[0] = 241; /* beyond the CiA 301 counter range */
    assert_int_equal(proto_decode_sync(&f, &y2), PROTO_E_VALUE);
    f.data[0] = 0;
    assert_int_equal(proto_decode_sync(&f, &y2), PROTO_E_VALUE);

    proto_result_t r = { 0 }, r2;
    proto_encode_result(&f, &r);
    f.data[0] = PROTO_RES_COUNT;
    assert_int_equal(proto_decode_result(&f, &r2), PROTO_E_VALUE);

    proto_nmt_t n = { PROTO_NMT_START, 0 }, n2;
    proto_encode_nmt(&f, &n);
    f.data[0] = 3;
    assert_int_equal(proto_decode_nmt(&f, &n2), PROTO_E_VALUE);
}

/* Bytes past the dlc never leak into an encoded frame. */
/* A decoder reads only the message it was written for: ids made from a node
 * number or given by the caller can name another message (EMCY of node 0 is
 * SYNC's 0x080), which decoded as OK with fields never written. */
static void test_decoders_take_only_their_own_message(void **state)
{
    (void)state;
    struct can_frame f;
    proto_encode_sync(&f, &(proto_sync_t){ 7 });
    proto_emcy_t e = { 0 };
    assert_int_equal(proto_decode_emcy(&f, 0, &e), PROTO_E_ID);
    proto_encode_status(&f, &(proto_status_t){ PROTO_STATE_PULL, 0x13, 0, 1234 });
    proto_sdo_t sdo;
    assert_int_equal(proto_decode_sdo(&f, PROTO_ID_STATUS, &sdo), PROTO_E_ID);
    proto_emcy_t ok;
    proto_encode_emcy(&f, PROTO_NODE_PLANT, &(proto_emcy_t){ PROTO_EMCY_ESTOP, 0x81, 4, -5 });
    assert_int_equal(proto_decode_emcy(&f, PROTO_NODE_PLANT, &ok), PROTO_OK);
    assert_int_equal(ok.code, PROTO_EMCY_ESTOP);
    assert_int_equal(ok.value, -5);
}

static void test_encode_clears_frame(void **state)
{
    (void)state;
    struct can_frame f;
    memset(&f, 0xAA, sizeof f);
    proto_heartbeat_t hb = { PROTO_HB_BOOTUP };
    proto_encode_heartbeat(&f, PROTO_NODE_CONTROLLER, &hb);
    assert_int_equal(f.can_dlc, 1);
    for (int i = 0; i < 8; i++)
        assert_int_equal(f.data[i], 0);
}

static void test_names(void **state)
{
    (void)state;
    assert_string_equal(proto_emcy_name(PROTO_EMCY_OVERLOAD), "overload");
    assert_string_equal(proto_emcy_name(PROTO_EMCY_ESTOP), "estop");
    assert_string_equal(proto_emcy_name(0x1234), "unknown");
    assert_string_equal(proto_state_name(PROTO_STATE_PULL), "pull");
    assert_string_equal(proto_state_name(200), "unknown");
    assert_string_equal(proto_result_name(PROTO_RES_TENSILE_STRENGTH), "tensile_strength");
    assert_string_equal(proto_method_name(PROTO_METHOD_CHORD), "chord");
    /* every EMCY code has its own name */
    const uint16_t codes[] = { PROTO_EMCY_DRIVE_FAULT, PROTO_EMCY_SENSOR_LOST, PROTO_EMCY_SENSOR_RANGE,
                               PROTO_EMCY_HEARTBEAT, PROTO_EMCY_PROTOCOL, PROTO_EMCY_STALL,
                               PROTO_EMCY_TRAVEL_LIMIT, PROTO_EMCY_OVERLOAD, PROTO_EMCY_ESTOP };
    for (size_t i = 0; i < sizeof codes / sizeof codes[0]; i++)
        for (size_t j = i + 1; j < sizeof codes / sizeof codes[0]; j++)
            assert_string_not_equal(proto_emcy_name(codes[i]), proto_emcy_name(codes[j]));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trips), cmocka_unit_test(test_known_bytes),
        cmocka_unit_test(test_bad_frames), cmocka_unit_test(test_encode_clears_frame),
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_decoders_take_only_their_own_message),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
