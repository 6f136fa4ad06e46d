/* test_sdo.c - the expedited SDO server: uploads, downloads, and aborts that change nothing. */
#include <setjmp.h>                 /* for cmocka.h */
#include <stdarg.h>                 /* for cmocka.h */
#include <stddef.h>                 /* for cmocka.h */
#include <cmocka.h>                 /* the test framework */
#include <stdint.h>                 /* int32_t */
#include <string.h>                 /* memcmp */
#include "firmware/controller.h"    /* ctl_view */
#include "firmware/params.h"        /* the table */
#include "proto/proto.h"            /* PROTO_SDO_*, codec */
#include "firmware/sdo.h"           /* under test */
#include "tests/mocks/fw_harness.h" /* the controller on the mocked HAL */
#include "tests/mocks/hal_mock.h"   /* hal_mock */

#define RX PROTO_ID_SDO_RX(PROTO_NODE_CONTROLLER)
#define TX PROTO_ID_SDO_TX(PROTO_NODE_CONTROLLER)

static struct can_frame request(uint8_t cs, uint16_t index, uint8_t sub, uint32_t data)
{
    struct can_frame f;
    proto_encode_sdo(&f, RX, &(proto_sdo_t){ .command = cs, .index = index, .subindex = sub, .data = data });
    return f;
}

static proto_sdo_t decode(const struct can_frame *f)
{
    proto_sdo_t m;
    assert_int_equal(proto_decode_sdo(f, TX, &m), PROTO_OK);
    return m;
}

static void snapshot(int32_t *v)
{
    for (int i = 0; i < PARAM_COUNT; i++)
        v[i] = param_get((param_id_t)i);
}

static int setup(void **state)
{
    (void)state;
    param_reset();
    return 0;
}

static void test_upload_every_parameter(void **state)
{
    (void)state;
    sdo_t s;
    sdo_init(&s);
    for (int i = 0; i < PARAM_COUNT; i++) {
        struct can_frame req = request(PROTO_SDO_CCS_UPLOAD, param_table[i].od_index, 0, 0), rep;
        assert_int_equal(sdo_handle(&s, &req, true, &rep), SDO_REPLIED); /* reading is always fine */
        proto_sdo_t m = decode(&rep);
        assert_int_equal(m.command, PROTO_SDO_SCS_UPLOAD);
        assert_int_equal(m.index, param_table[i].od_index);
        assert_int_equal((int32_t)m.data, param_table[i].def);
    }
    assert_int_equal(s.uploads, PARAM_COUNT);
}

static void test_downloads_of_4_2_1_bytes(void **state)
{
    (void)state;
    sdo_t s;
    sdo_init(&s);
    struct can_frame rep;
    struct can_frame req = request(PROTO_SDO_CCS_DOWNLOAD, 0x2001, 0, 12345); /* speed 12.345 mm/min */
    assert_int_equal(sdo_handle(&s, &req, false, &rep), SDO_WRITTEN);
    proto_sdo_t m = decode(&rep);
    assert_int_equal(m.command, PROTO_SDO_SCS_DOWNLOAD);
    assert_int_equal(m.index, 0x2001);
    assert_int_equal(m.data, 0);
    assert_int_equal(param_get(PARAM_SPEED_UM_PER_MIN), 12345);
    assert_int_equal(s.last_written, PARAM_SPEED_UM_PER_MIN);
    /* 2 bytes, INTEGER16: 0xFF9C is -100 (travel_min may be negative) */
    req = request(0x2B, 0x2030, 0, 0xFF9CU);
    assert_int_equal(sdo_handle(&s, &req, false, &rep), SDO_WRITTEN);
    assert_int_equal(param_get(PARAM_TRAVEL_MIN_NM), -100);
    /* 1 byte: 0x32 = 50 %; the bytes past the size do not count */
    req = request(0x2F, 0x2020, 0, 0xABCDEF32U);
    assert_int_equal(sdo_handle(&s, &req, false, &rep), SDO_WRITTEN);
    assert_int_equal(param_get(PARAM_BREAK_THRESHOLD_PCT), 0x32);
    assert_int_equal(s.downloads, 3);
}

/* Every abort: the code, the index and subindex echoed, and the table unchanged. */
static void expect_abort(sdo_t *s, uint8_t cs, uint16_t index, uint8_t sub, uint32_t data, bool busy, uint32_t code)
{
    int32_t before[PARAM_COUNT], after[PARAM_COUNT];
    snapshot(before);
    struct can_frame req = request(cs, index, sub, data), rep;
    assert_int_equal(sdo_handle(s, &req, busy, &rep), SDO_REPLIED);
    proto_sdo_t m = decode(&rep);
    assert_int_equal(m.command, PROTO_SDO_ABORT);
    assert_int_equal(m.index, index);
    assert_int_equal(m.subindex, sub);
    assert_int_equal(m.data, code);
    snapshot(after);
    assert_memory_equal(before, after, sizeof before);
}

static void test_aborts_leave_the_table_unchanged(void **state)
{
    (void)state;
    sdo_t s;
    sdo_init(&s);
    expect_abort(&s, PROTO_SDO_CCS_DOWNLOAD, 0x1234, 0, 1, false, PROTO_SDO_ABORT_NO_OBJECT);
    expect_abort(&s, PROTO_SDO_CCS_UPLOAD, 0x2FFF, 0, 0, false, PROTO_SDO_ABORT_NO_OBJECT);
    expect_abort(&s, PROTO_SDO_CCS_DOWNLOAD, 0x2001, 1, 5000, false, PROTO_SDO_ABORT_NO_SUB);
    expect_abort(&s, PROTO_SDO_CCS_UPLOAD, 0x2001, 3, 0, false, PROTO_SDO_ABORT_NO_SUB);
    expect_abort(&s, PROTO_SDO_CCS_DOWNLOAD, 0x2001, 0, 1000001, false, PROTO_SDO_ABORT_RANGE_HIGH);
    expect_abort(&s, PROTO_SDO_CCS_DOWNLOAD, 0x2001, 0, 0, false, PROTO_SDO_ABORT_RANGE_LOW);
    expect_abort(&s, PROTO_SDO_CCS_DOWNLOAD, 0x2001, 0, 0xFFFFFFFFU, false, PROTO_SDO_ABORT_RANGE_LOW); /* -1 */
    expect_abort(&s, 0x2F, 0x2020, 0, 0xFF, false, PROTO_SDO_ABORT_RANGE_LOW);  /* 1 byte -1 */
    expect_abort(&s, PROTO_SDO_CCS_DOWNLOAD, 0x2001, 0, 6000, true, PROTO_SDO_ABORT_STATE); /* test running */
    expect_abort(&s, 0x27, 0x2001, 0, 6000, false, PROTO_SDO_ABORT_CS);  /* 3 bytes */
    expect_abort(&s, 0x22, 0x2001, 0, 6000, false, PROTO_SDO_ABORT_CS);  /* size not indicated */
    expect_abort(&s, 0x21, 0x2001, 0, 6000, false, PROTO_SDO_ABORT_CS);  /* segmented */
    expect_abort(&s, 0x60, 0x2001, 0, 6000, false, PROTO_SDO_ABORT_CS);  /* a server's answer */
    expect_abort(&s, 0xC0, 0x2001, 0, 6000, false, PROTO_SDO_ABORT_CS);  /* block upload */
    expect_abort(&s, 0x41, 0x2001, 0, 0, false, PROTO_SDO_ABORT_CS);     /* upload, reserved bit */
    assert_int_equal(s.aborts, 15);
    assert_int_equal(s.downloads, 0);
    assert_int_equal(s.last_abort, PROTO_SDO_ABORT_CS);
}

static void test_malformed_requests_and_client_abort(void **state)
{
    (void)state;
    sdo_t s;
    sdo_init(&s);
    int32_t before[PARAM_COUNT], after[PARAM_COUNT];
    snapshot(before);
    struct can_frame rep, req = request(PROTO_SDO_CCS_DOWNLOAD, 0x2001, 0, 6000);
    req.can_dlc = 7;
    assert_int_equal(sdo_handle(&s, &req, false, &rep), SDO_MALFORMED);
    req = request(PROTO_SDO_CCS_DOWNLOAD, 0x2001, 0, 6000);
    req.can_id |= CAN_RTR_FLAG;
    assert_int_equal(sdo_handle(&s, &req, false, &rep), SDO_MALFORMED);
    req = request(PROTO_SDO_ABORT, 0x2001, 0, PROTO_SDO_ABORT_CS);
    assert_int_equal(sdo_handle(&s, &req, false, &rep), SDO_NO_REPLY);
    snapshot(after);
    assert_memory_equal(before, after, sizeof before);
    assert_int_equal(s.malformed, 2);
    assert_int_equal(s.aborts, 0);
}

/* Through the controller: answers on 0x581, busy during a test, changes apply. */
static void test_sdo_through_the_controller(void **state)
{
    (void)state;
    fw_boot();
    fw_steps(5);
    hal_mock_tx_clear();
    fw_send_sdo(PROTO_SDO_CCS_DOWNLOAD, 0x2072, 0, 10); /* telemetry every 10 ms */
    fw_step();
    assert_int_equal(hal_mock_tx_count(TX, NULL), 1);
    assert_int_equal(decode(hal_mock_tx_nth(TX, 0)).command, PROTO_SDO_SCS_DOWNLOAD);
    hal_mock_tx_clear();
    fw_steps(100);
    assert_in_range(hal_mock_tx_count(PROTO_ID_TELEM_FORCE, NULL), 9, 11);

    fw_plant.k_mN_per_nm = 0.012;
    fw_send_cmd(PROTO_CMD_START, 0);
    fw_step();
    assert_int_equal(ctl_view()->state, PROTO_STATE_TARE);
    hal_mock_tx_clear();
    int32_t before[PARAM_COUNT], after[PARAM_COUNT];
    snapshot(before);
    fw_send_sdo(PROTO_SDO_CCS_DOWNLOAD, 0x2001, 0, 6000);
    fw_send_sdo(PROTO_SDO_CCS_UPLOAD, 0x2001, 0, 0);
    fw_step();
    snapshot(after);
    assert_memory_equal(before, after, sizeof before);
    assert_int_equal(hal_mock_tx_count(TX, NULL), 2);
    proto_sdo_t a = decode(hal_mock_tx_nth(TX, 0)), u = decode(hal_mock_tx_nth(TX, 1));
    assert_int_equal(a.command, PROTO_SDO_ABORT);
    assert_int_equal(a.data, PROTO_SDO_ABORT_STATE);
    assert_int_equal(u.command, PROTO_SDO_SCS_UPLOAD);
    assert_int_equal(u.data, 5000);
    assert_int_equal(ctl_view()->sdo_aborts, 1);
    assert_int_equal(ctl_view()->last_sdo_abort, PROTO_SDO_ABORT_STATE);
    assert_int_equal(ctl_view()->state, PROTO_STATE_TARE); /* the test goes on */
}

/* A board's default (tensile firmware's for separate processes) is what the
 * controller boots with and what NMT reset-node restores; an SDO download
 * still wins until the next reset; out-of-range defaults are refused. */
static void test_board_default(void **state)
{
    (void)state;
    assert_int_equal(param_set_default(PARAM_SENSOR_TIMEOUT_MS, 0), PARAM_E_LOW);
    assert_int_equal(param_set_default(PARAM_SENSOR_TIMEOUT_MS, 1001), PARAM_E_HIGH);
    assert_int_equal(param_set_default(PARAM_COUNT, 1), PARAM_E_UNKNOWN);
    assert_int_equal(param_default(PARAM_SENSOR_TIMEOUT_MS), param_table[PARAM_SENSOR_TIMEOUT_MS].def);
    assert_int_equal(param_set_default(PARAM_SENSOR_TIMEOUT_MS, 100), PARAM_OK);
    fw_boot();
    assert_int_equal(param_get(PARAM_SENSOR_TIMEOUT_MS), 100);
    assert_int_equal(param_get(PARAM_SPEED_UM_PER_MIN), param_table[PARAM_SPEED_UM_PER_MIN].def);
    fw_steps(5);
    hal_mock_tx_clear();
    fw_send_sdo(PROTO_SDO_CCS_UPLOAD, 0x2070, 0, 0);
    fw_step();
    assert_int_equal(decode(hal_mock_tx_nth(TX, 0)).data, 100);
    fw_send_sdo(PROTO_SDO_CCS_DOWNLOAD, 0x2070, 0, 7);
    fw_step();
    assert_int_equal(param_get(PARAM_SENSOR_TIMEOUT_MS), 7);
    fw_send_nmt(PROTO_NMT_RESET_NODE, PROTO_NODE_CONTROLLER);
    fw_step();
    assert_int_equal(param_get(PARAM_SENSOR_TIMEOUT_MS), 100);
    assert_int_equal(param_table[PARAM_SENSOR_TIMEOUT_MS].def, 5); /* the table keeps the factory value */
    /* the table's value as the board's: as if none had been set */
    assert_int_equal(param_set_default(PARAM_SENSOR_TIMEOUT_MS, param_table[PARAM_SENSOR_TIMEOUT_MS].def), PARAM_OK);
    param_reset();
    assert_int_equal(param_get(PARAM_SENSOR_TIMEOUT_MS), 5);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_upload_every_parameter, setup),
        cmocka_unit_test_setup(test_downloads_of_4_2_1_bytes, setup),
        cmocka_unit_test_setup(test_aborts_leave_the_table_unchanged, setup),
        cmocka_unit_test_setup(test_malformed_requests_and_client_abort, setup),
        cmocka_unit_test_setup(test_sdo_through_the_controller, setup),
        cmocka_unit_test_setup(test_board_default, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
