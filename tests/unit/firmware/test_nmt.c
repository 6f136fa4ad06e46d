/* test_nmt.c - NMT slave and heartbeat: the module, then through the controller. */
#include <setjmp.h>                 /* for cmocka.h */
#include <stdarg.h>                 /* for cmocka.h */
#include <stddef.h>                 /* for cmocka.h */
#include <cmocka.h>                 /* the test framework */
#include <stdint.h>                 /* uint32_t */
#include "firmware/controller.h"    /* ctl_view */
#include "firmware/nmt.h"           /* under test */
#include "firmware/params.h"        /* param_get */
#include "proto/proto.h"            /* PROTO_NMT_*, PROTO_HB_* */
#include "tests/mocks/fw_harness.h" /* the controller on the mocked HAL */
#include "tests/mocks/hal_mock.h"   /* hal_mock */

#define HB_ID PROTO_ID_HEARTBEAT(PROTO_NODE_CONTROLLER)

static struct can_frame nmt(uint8_t cmd, uint8_t node)
{
    struct can_frame f;
    proto_encode_nmt(&f, &(proto_nmt_t){ .command = cmd, .node = node });
    return f;
}

static uint8_t hb_state(const struct can_frame *f)
{
    proto_heartbeat_t m;
    assert_int_equal(proto_decode_heartbeat(f, PROTO_NODE_CONTROLLER, &m), PROTO_OK);
    return m.state;
}

static void test_module_states_and_heartbeat_period(void **state)
{
    (void)state;
    nmt_t n;
    struct can_frame f;
    nmt_init(&n, 1000, &f);
    assert_int_equal(hb_state(&f), PROTO_HB_BOOTUP);
    assert_true(nmt_operational(&n)); /* self-starting */
    int sent = 0;
    for (uint32_t t = 1000; t < 1000 + 10 * NMT_HEARTBEAT_TICKS; t++) {
        if (nmt_tick(&n, t, &f)) {
            sent++;
            assert_int_equal((t - 1000) % NMT_HEARTBEAT_TICKS, 0);
            assert_int_equal(hb_state(&f), PROTO_HB_OPERATIONAL);
        }
    }
    assert_int_equal(sent, 9); /* at +100 ... +900 */
    f = nmt(PROTO_NMT_STOP, 2);
    assert_int_equal(nmt_handle(&n, &f), NMT_NOT_FOR_US);
    assert_true(nmt_operational(&n));
    f = nmt(PROTO_NMT_STOP, 1);
    assert_int_equal(nmt_handle(&n, &f), NMT_STATE_CHANGED);
    assert_int_equal(n.state, PROTO_HB_STOPPED);
    assert_false(nmt_sdo_allowed(&n));
    f = nmt(PROTO_NMT_PREOPERATIONAL, 0); /* all nodes */
    assert_int_equal(nmt_handle(&n, &f), NMT_STATE_CHANGED);
    assert_true(nmt_sdo_allowed(&n));
    assert_false(nmt_operational(&n));
    assert_int_equal(nmt_handle(&n, &f), NMT_NONE); /* already there */
    f = nmt(PROTO_NMT_START, 0);
    assert_int_equal(nmt_handle(&n, &f), NMT_STATE_CHANGED);
    f = nmt(PROTO_NMT_RESET_NODE, 1);
    assert_int_equal(nmt_handle(&n, &f), NMT_RESET_NODE);
    f = nmt(PROTO_NMT_RESET_COMM, 0);
    assert_int_equal(nmt_handle(&n, &f), NMT_RESET_COMM);
    /* malformed: unknown command, wrong length */
    f = nmt(0x55, 1);
    assert_int_equal(nmt_handle(&n, &f), NMT_MALFORMED);
    f = nmt(PROTO_NMT_STOP, 1);
    f.can_dlc = 1;
    assert_int_equal(nmt_handle(&n, &f), NMT_MALFORMED);
    assert_int_equal(n.malformed, 2);
    assert_true(nmt_operational(&n));
    /* the period survives the wrap of the tick counter */
    nmt_init(&n, UINT32_MAX - 50, &f);
    sent = 0;
    for (uint32_t t = UINT32_MAX - 50, k = 0; k < 301; k++, t++)
        sent += nmt_tick(&n, t, &f);
    assert_int_equal(sent, 3); /* at +100, +200, +300 */
}

static void test_bootup_then_every_100_ms(void **state)
{
    (void)state;
    fw_boot();
    assert_int_equal(hal_mock.init_calls, 1);
    assert_int_equal(hal_mock_tx_count(HB_ID, NULL), 1);
    assert_int_equal(hb_state(hal_mock_tx_nth(HB_ID, 0)), PROTO_HB_BOOTUP);
    hal_mock_tx_clear();
    fw_steps(1000);
    assert_int_equal(hal_mock_tx_count(HB_ID, NULL), 10);
    for (uint32_t i = 0; i < 10; i++)
        assert_int_equal(hb_state(hal_mock_tx_nth(HB_ID, i)), PROTO_HB_OPERATIONAL);
}

static void test_nmt_stop_stops_the_motor(void **state)
{
    (void)state;
    fw_boot();
    fw_steps(5);
    fw_send_cmd(PROTO_CMD_JOG, 100000);
    fw_steps(10);
    assert_true(hal_mock.drive_enable);
    fw_send_nmt(PROTO_NMT_STOP, 2); /* someone else's: nothing happens */
    fw_step();
    assert_true(hal_mock.drive_enable);
    fw_send_nmt(PROTO_NMT_STOP, 1);
    fw_step();
    assert_false(hal_mock.drive_enable); /* in the same tick */
    assert_int_equal(ctl_view()->state, PROTO_STATE_HOLD);
    assert_int_equal(ctl_view()->nmt_state, PROTO_HB_STOPPED);
    /* stopped: no PDOs, no SDO; host commands are refused; heartbeat says 4 */
    hal_mock_tx_clear();
    uint32_t refused = ctl_view()->commands_refused;
    fw_send_cmd(PROTO_CMD_RETURN, 0);
    fw_send_sdo(PROTO_SDO_CCS_UPLOAD, 0x2001, 0, 0);
    fw_steps(200);
    assert_int_equal(ctl_view()->commands_refused, refused + 1);
    assert_int_equal(hal_mock_tx_count(PROTO_ID_SDO_TX(1), NULL), 0);
    assert_int_equal(hal_mock_tx_count(PROTO_ID_TELEM_FORCE, NULL), 0);
    assert_int_equal(hal_mock_tx_count(PROTO_ID_STATUS, NULL), 0);
    assert_int_equal(hal_mock_tx_count(PROTO_ID_SYNC, NULL), 200); /* the time base goes on */
    assert_int_equal(hb_state(hal_mock_tx_nth(HB_ID, 0)), PROTO_HB_STOPPED);
    assert_false(hal_mock.drive_enable);
    /* pre-operational: SDO answers again, still no host commands */
    fw_send_nmt(PROTO_NMT_PREOPERATIONAL, 0);
    fw_step();
    hal_mock_tx_clear();
    fw_send_sdo(PROTO_SDO_CCS_UPLOAD, 0x2001, 0, 0);
    fw_step();
    assert_int_equal(hal_mock_tx_count(PROTO_ID_SDO_TX(1), NULL), 1);
    refused = ctl_view()->commands_refused;
    fw_send_cmd(PROTO_CMD_JOG, 1000);
    fw_step();
    assert_int_equal(ctl_view()->commands_refused, refused + 1);
    /* operational again: commands are taken (HOLD -> STOP ends the hold) */
    fw_send_nmt(PROTO_NMT_START, 0);
    fw_step();
    fw_send_cmd(PROTO_CMD_STOP, 0);
    fw_step();
    assert_int_equal(ctl_view()->state, PROTO_STATE_IDLE);
    fw_send_cmd(PROTO_CMD_JOG, 1000);
    fw_step();
    assert_int_equal(ctl_view()->state, PROTO_STATE_JOG);
}

static void test_reset_node_and_reset_communication(void **state)
{
    (void)state;
    fw_boot();
    fw_steps(5);
    fw_send_sdo(PROTO_SDO_CCS_DOWNLOAD, 0x2001, 0, 7000);
    fw_step();
    assert_int_equal(param_get(PARAM_SPEED_UM_PER_MIN), 7000);
    hal_mock_tx_clear();
    fw_send_nmt(PROTO_NMT_RESET_COMM, 1);
    fw_step();
    assert_int_equal(hb_state(hal_mock_tx_nth(HB_ID, 0)), PROTO_HB_BOOTUP);
    assert_int_equal(param_get(PARAM_SPEED_UM_PER_MIN), 7000); /* kept */
    assert_int_equal(ctl_view()->nmt_state, PROTO_HB_OPERATIONAL);
    fw_send_cmd(PROTO_CMD_JOG, 100000);
    fw_steps(10);
    assert_true(hal_mock.drive_enable);
    hal_mock_tx_clear();
    fw_send_nmt(PROTO_NMT_RESET_NODE, 0);
    fw_step();
    assert_false(hal_mock.drive_enable);
    assert_int_equal(hb_state(hal_mock_tx_nth(HB_ID, 0)), PROTO_HB_BOOTUP);
    assert_int_equal(param_get(PARAM_SPEED_UM_PER_MIN), 5000); /* defaults again */
    fw_steps(2);
    assert_int_equal(ctl_view()->state, PROTO_STATE_IDLE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_module_states_and_heartbeat_period),
        cmocka_unit_test(test_bootup_then_every_100_ms),
        cmocka_unit_test(test_nmt_stop_stops_the_motor),
        cmocka_unit_test(test_reset_node_and_reset_communication),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
