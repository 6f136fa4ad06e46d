/* test_controller.c - the tick as a whole: bad frames dropped, one drive write per tick, the view. */
#include <setjmp.h>                 /* for cmocka.h */
#include <stdarg.h>                 /* for cmocka.h */
#include <stddef.h>                 /* for cmocka.h */
#include <cmocka.h>                 /* the test framework */
#include <stdint.h>                 /* uint32_t */
#include "firmware/controller.h"
#include "firmware/params.h"       /* param_get */    /* under test */
#include "proto/proto.h"            /* codec */
#include "tests/mocks/fw_harness.h" /* the controller on the mocked HAL */
#include "tests/mocks/hal_mock.h"   /* hal_mock */

#define EMCY_ID PROTO_ID_EMCY(PROTO_NODE_CONTROLLER)

static void jogging(int32_t v)
{
    fw_boot();
    fw_steps(5);
    fw_send_cmd(PROTO_CMD_JOG, v);
    fw_steps(50);
    assert_int_equal(ctl_view()->state, PROTO_STATE_JOG);
    hal_mock_tx_clear();
}

static struct can_frame host_cmd(uint8_t cmd, int32_t arg)
{
    struct can_frame f;
    proto_encode_host_cmd(&f, &(proto_host_cmd_t){ .command = cmd, .argument = arg, .source = PROTO_NODE_HOST });
    return f;
}

static uint16_t emcy_code(uint32_t n)
{
    proto_emcy_t m;
    assert_int_equal(proto_decode_emcy(hal_mock_tx_nth(EMCY_ID, n), PROTO_NODE_CONTROLLER, &m), PROTO_OK);
    return m.code;
}

static void test_malformed_frames_are_counted_and_dropped(void **state)
{
    (void)state;
    jogging(100000);
    int32_t v = hal_mock.drive_velocity_nm_per_s;
    struct can_frame bad[5];
    bad[0] = host_cmd(PROTO_CMD_STOP, 0);
    bad[0].can_dlc = 5;                          /* short */
    bad[1] = host_cmd(PROTO_CMD_STOP, 0);
    bad[1].data[0] = 99;                         /* no such command */
    bad[2] = host_cmd(PROTO_CMD_STOP, 0);
    bad[2].can_id |= CAN_RTR_FLAG;               /* remote frame */
    bad[3] = host_cmd(PROTO_CMD_STOP, 0);
    bad[3].data[0] = PROTO_CMD_NONE;             /* 0 is not a command */
    proto_encode_nmt(&bad[4], &(proto_nmt_t){ .command = 0x42, .node = 1 });
    for (int i = 0; i < 5; i++)
        hal_mock_rx_push(&bad[i]);
    fw_step();
    const ctl_view_t *cv = ctl_view();
    assert_int_equal(cv->frames_malformed, 5);
    assert_int_equal(cv->state, PROTO_STATE_JOG);     /* no STOP got through */
    assert_true(hal_mock.drive_enable);
    assert_int_equal(hal_mock.drive_velocity_nm_per_s, v); /* no motor effect at all */
    /* one EMCY PROTOCOL for the burst, carrying the first bad frame's id */
    assert_int_equal(hal_mock_tx_count(EMCY_ID, NULL), 1);
    assert_int_equal(emcy_code(0), PROTO_EMCY_PROTOCOL);
    /* more bad frames within the burst: counted, no new EMCY */
    for (int i = 0; i < 50; i++) {
        hal_mock_rx_push(&bad[i % 5]);
        fw_step();
    }
    assert_int_equal(cv->frames_malformed, 55);
    assert_int_equal(hal_mock_tx_count(EMCY_ID, NULL), 1);
    /* quiet for 100 ms: the next one starts a new burst */
    fw_steps(CTL_PROTOCOL_QUIET_TICKS);
    hal_mock_rx_push(&bad[0]);
    fw_step();
    assert_int_equal(hal_mock_tx_count(EMCY_ID, NULL), 2);
    assert_int_equal(cv->state, PROTO_STATE_JOG);   /* a protocol error is not a fault */
}

static void test_unknown_and_foreign_frames(void **state)
{
    (void)state;
    jogging(100000);
    uint32_t rx = ctl_view()->frames_rx;
    struct can_frame f = { .can_id = 0x301, .can_dlc = 8 }; /* RPDO2 of node 1: nothing there */
    hal_mock_rx_push(&f);
    f.can_id = PROTO_ID_HEARTBEAT(PROTO_NODE_HOST);        /* the console's heartbeat: consumed */
    f.can_dlc = 1;
    f.data[0] = PROTO_HB_OPERATIONAL;
    hal_mock_rx_push(&f);
    f.can_id = 0x201 | CAN_EFF_FLAG;                         /* extended id: not ours */
    hal_mock_rx_push(&f);
    proto_encode_nmt(&f, &(proto_nmt_t){ .command = PROTO_NMT_STOP, .node = 5 });
    hal_mock_rx_push(&f);
    fw_step();
    assert_int_equal(ctl_view()->frames_unknown, 1);
    assert_int_equal(ctl_view()->frames_foreign, 2);
    assert_int_equal(ctl_view()->host_heartbeats, 1);
    assert_int_equal(ctl_view()->frames_rx, rx + 4);
    assert_int_equal(ctl_view()->state, PROTO_STATE_JOG);
    assert_int_equal(hal_mock_tx_count(EMCY_ID, NULL), 1); /* the unknown one */
}

static void test_rx_is_bounded_per_tick(void **state)
{
    (void)state;
    jogging(100000);
    uint32_t before = ctl_view()->commands;
    for (int i = 0; i < 40; i++) {
        struct can_frame f = host_cmd(PROTO_CMD_JOG, 100000 + i);
        hal_mock_rx_push(&f);
    }
    fw_step();
    assert_int_equal(ctl_view()->commands, before + CTL_RX_PER_TICK);
    fw_step();
    assert_int_equal(ctl_view()->commands, before + 2 * CTL_RX_PER_TICK);
    fw_step();
    assert_int_equal(ctl_view()->commands, before + 40);
    assert_int_equal(ctl_view()->state, PROTO_STATE_JOG);
    assert_int_equal(ctl_view()->commands_refused, 0);
}

static void test_one_drive_write_per_tick_and_the_view(void **state)
{
    (void)state;
    fw_boot();
    assert_int_equal(hal_mock.drive_writes, 0);
    fw_steps(300);
    assert_int_equal(hal_mock.drive_writes, 300);
    /* A view taken once is the controller's live state, not a copy: one
     * more tick shows in it without asking again. */
    const ctl_view_t *cv = ctl_view();
    assert_int_equal(cv->tick, 300);
    fw_step();
    assert_int_equal(cv->tick, 301);
    assert_int_equal(hal_mock.drive_writes, 301);
    assert_int_equal(cv->state, PROTO_STATE_IDLE);
    assert_int_equal(cv->samples, 301);
    assert_int_equal(cv->sample_seq_gaps, 0);
    assert_false(cv->drive_enable);
    /* the view follows the plant: 1 mm up, as read by the encoder */
    fw_send_cmd(PROTO_CMD_JOG, 1000000);
    fw_steps(1000);
    fw_send_cmd(PROTO_CMD_JOG, 0);
    fw_steps(20);
    assert_int_equal(hal_mock.drive_writes, 1321);
    assert_int_equal(cv->state, PROTO_STATE_IDLE);
    assert_true(cv->position_nm > 990000 && cv->position_nm < 1010000);
    assert_true(cv->position_nm - fw_plant.pos_nm <= 0 && cv->position_nm - fw_plant.pos_nm > -6); /* floor count */
    /* lost samples show in the counter (the plant skips 3 of them) */
    fw_plant.seq += 3;
    fw_steps(2);
    assert_int_equal(cv->sample_seq_gaps, 3);
}

static void test_status_in_the_tick_of_a_change_and_tx_failures(void **state)
{
    (void)state;
    fw_boot();
    fw_steps(12); /* at rest: ACQ_STILL_SAMPLES still samples */
    hal_mock_tx_clear();
    fw_send_cmd(PROTO_CMD_TARE, 0);
    fw_step();
    assert_int_equal(hal_mock_tx_count(PROTO_ID_STATUS, NULL), 1);
    proto_status_t st;
    proto_decode_status(hal_mock_tx_nth(PROTO_ID_STATUS, 0), &st);
    assert_int_equal(st.state, PROTO_STATE_TARE);
    assert_int_equal(st.tick, ctl_view()->tick);
    assert_true(st.flags & PROTO_FLAG_PEER_OK);
    hal_mock.tx_fail = true;
    fw_steps(10);
    assert_true(ctl_view()->tx_failed >= 10); /* SYNCs at least */
    hal_mock.tx_fail = false;
    assert_true(fw_run_until_state(PROTO_STATE_IDLE, 300)); /* the tare ends by itself */
}

/* The last EMCY the controller sent. */
static proto_emcy_t last_emcy(void)
{
    uint32_t n = hal_mock_tx_count(EMCY_ID, NULL);
    assert_true(n > 0);
    proto_emcy_t m;
    assert_int_equal(proto_decode_emcy(hal_mock_tx_nth(EMCY_ID, n - 1), PROTO_NODE_CONTROLLER, &m), PROTO_OK);
    return m;
}

/* One refused command: exactly one EMCY, PROTO_EMCY_REFUSED(why), the command
 * in its value, the state it stayed in, the error register as it stands. */
static void expect_refusal_emcy(uint8_t cmd, int32_t arg, uint8_t why, uint8_t errreg)
{
    uint8_t before = ctl_view()->state;
    uint32_t refused = ctl_view()->commands_refused;
    hal_mock_tx_clear();
    fw_send_cmd(cmd, arg);
    fw_step();
    assert_int_equal(ctl_view()->state, before);
    assert_int_equal(ctl_view()->commands_refused, refused + 1);
    assert_int_equal(ctl_view()->last_refusal, why);
    assert_int_equal(hal_mock_tx_count(EMCY_ID, NULL), 1);
    proto_emcy_t m = last_emcy();
    assert_int_equal(m.code, PROTO_EMCY_REFUSED(why));
    assert_int_equal(proto_emcy_refusal(m.code), why);
    assert_int_equal(m.value, cmd);
    assert_int_equal(m.state, before);
    assert_int_equal(m.error_register, errreg);
}

/* A START with no plant on the bus used to leave STATUS idle, flags 0, and
 * nothing else: every refused command now says why on the bus. */
static void test_a_refused_command_says_why(void **state)
{
    (void)state;
    fw_boot();
    fw_plant.sensor_on = false; /* no plant: no samples, no heartbeat */
    fw_plant.heartbeat_on = false;
    fw_plant.silence = UINT32_MAX;
    fw_feed.fresh = false;
    fw_steps(20);
    assert_int_equal(ctl_view()->state, PROTO_STATE_IDLE);
    assert_false(ctl_view()->flags & PROTO_FLAG_PEER_OK);
    expect_refusal_emcy(PROTO_CMD_START, 0, PROTO_REFUSED_NO_PLANT, 0);
    expect_refusal_emcy(PROTO_CMD_TARE, 0, PROTO_REFUSED_NO_PLANT, 0);
    expect_refusal_emcy(PROTO_CMD_JOG, 1000, PROTO_REFUSED_NO_PLANT, 0);
    expect_refusal_emcy(PROTO_CMD_RESULTS, 0, PROTO_REFUSED_NO_RESULTS, 0);
    expect_refusal_emcy(PROTO_CMD_RETURN, 0, PROTO_REFUSED_STATE, 0); /* no start position */
    expect_refusal_emcy(PROTO_CMD_CLEAR_FAULT, 0, PROTO_REFUSED_STATE, 0);

    /* with the plant: a jog too fast, then a fault whose cause is present */
    fw_boot();
    fw_steps(5);
    expect_refusal_emcy(PROTO_CMD_JOG, 2000000000, PROTO_REFUSED_VALUE, 0);
    fw_plant.inputs = HAL_IN_ESTOP;
    fw_steps(3);
    assert_int_equal(ctl_view()->state, PROTO_STATE_FAULT);
    proto_emcy_t fault = last_emcy();
    assert_int_equal(fault.code, PROTO_EMCY_ESTOP);
    expect_refusal_emcy(PROTO_CMD_CLEAR_FAULT, 0, PROTO_REFUSED_FAULT_PRESENT, fault.error_register);
    expect_refusal_emcy(PROTO_CMD_START, 0, PROTO_REFUSED_STATE, fault.error_register);

    /* pre-operational: PDOs are not processed, and the controller says so */
    fw_boot();
    fw_steps(5);
    fw_send_nmt(PROTO_NMT_PREOPERATIONAL, PROTO_NODE_CONTROLLER);
    fw_step();
    expect_refusal_emcy(PROTO_CMD_START, 0, PROTO_REFUSED_NOT_OPERATIONAL, 0);
    /* stopped: no EMCY at all (CiA 301); the heartbeat's state is the answer */
    fw_send_nmt(PROTO_NMT_STOP, PROTO_NODE_CONTROLLER);
    fw_step();
    hal_mock_tx_clear();
    fw_send_cmd(PROTO_CMD_START, 0);
    fw_steps(200);
    assert_int_equal(hal_mock_tx_count(EMCY_ID, NULL), 0);
    proto_heartbeat_t hb;
    const struct can_frame *f = hal_mock_tx_nth(PROTO_ID_HEARTBEAT(PROTO_NODE_CONTROLLER), 0);
    assert_non_null(f);
    assert_int_equal(proto_decode_heartbeat(f, PROTO_NODE_CONTROLLER, &hb), PROTO_OK);
    assert_int_equal(hb.state, PROTO_HB_STOPPED);
}

/* A jog refused while jogging (too fast) ends the jog: the drive stops, and
 * the refusal says why. It kept jogging at the old speed before. */
static void test_a_refused_jog_stops_the_jog(void **state)
{
    (void)state;
    fw_boot();
    fw_steps(5);
    fw_send_cmd(PROTO_CMD_JOG, 100000); /* 0.1 mm/s */
    fw_steps(50);
    assert_int_equal(ctl_view()->state, PROTO_STATE_JOG);
    assert_true(hal_mock.drive_enable && hal_mock.drive_velocity_nm_per_s > 50000);
    uint32_t refused = ctl_view()->commands_refused;
    hal_mock_tx_clear();
    fw_send_cmd(PROTO_CMD_JOG, -2000000000);
    fw_step();
    assert_int_equal(ctl_view()->commands_refused, refused + 1);
    assert_int_equal(ctl_view()->last_refusal, PROTO_REFUSED_VALUE);
    assert_int_equal(hal_mock_tx_count(EMCY_ID, NULL), 1);
    assert_int_equal(last_emcy().code, PROTO_EMCY_REFUSED(PROTO_REFUSED_VALUE));
    assert_int_equal(ctl_view()->state, PROTO_STATE_IDLE);
    fw_steps(50);
    assert_int_equal(hal_mock.drive_velocity_nm_per_s, 0);
    assert_false(ctl_view()->drive_enable && hal_mock.drive_velocity_nm_per_s != 0);
}

/* A tick's worth of refused commands gives one EMCY, not one each. */
static void test_refusals_are_one_emcy_a_tick(void **state)
{
    (void)state;
    fw_boot();
    fw_steps(5);
    uint32_t refused = ctl_view()->commands_refused;
    hal_mock_tx_clear();
    for (int k = 0; k < 10; k++)
        fw_send_cmd(PROTO_CMD_JOG, 2000000000);
    fw_step();
    assert_int_equal(ctl_view()->commands_refused, refused + 10);
    assert_int_equal(hal_mock_tx_count(EMCY_ID, NULL), 1);
    fw_send_cmd(PROTO_CMD_JOG, 2000000000); /* the next tick: its own */
    fw_step();
    assert_int_equal(hal_mock_tx_count(EMCY_ID, NULL), 2);
}


/* Command authority: HOST_CMD from a node other than HOST_NODE_ID (Source)
 * moves nothing and says so (EMCY refused_not_authorized); its STOP is taken,
 * and the host's own commands work. TARE and START want the crosshead at
 * rest: right after a jog they are refused (refused_moving). */
static void send_cmd_from(uint8_t source, uint8_t cmd, int32_t arg)
{
    struct can_frame f;
    proto_encode_host_cmd(&f, &(proto_host_cmd_t){ .command = cmd, .argument = arg, .source = source });
    hal_mock_rx_push(&f);
}

static void test_command_authority_and_rest(void **state)
{
    (void)state;
    fw_boot();
    fw_steps(12);
    const uint8_t rogue = 0x05;
    uint8_t rogue_cmds[] = { PROTO_CMD_START, PROTO_CMD_JOG, PROTO_CMD_TARE, PROTO_CMD_CLEAR_FAULT,
                             PROTO_CMD_RETURN };
    for (size_t i = 0; i < sizeof rogue_cmds; i++) {
        hal_mock_tx_clear();
        send_cmd_from(rogue, rogue_cmds[i], 100000);
        fw_steps(5);
        assert_int_equal(ctl_view()->state, PROTO_STATE_IDLE);
        assert_false(hal_mock.drive_enable);
        proto_emcy_t m = last_emcy();
        assert_int_equal(m.code, PROTO_EMCY_REFUSED(PROTO_REFUSED_NOT_AUTHORIZED));
        assert_int_equal(m.value, rogue_cmds[i]);
    }
    assert_int_equal(ctl_view()->commands_foreign, 5);
    /* the host jogs; the rogue's STOP is taken */
    fw_send_cmd(PROTO_CMD_JOG, 200000);
    fw_steps(20);
    assert_int_equal(ctl_view()->state, PROTO_STATE_JOG);
    assert_true(hal_mock.drive_enable);
    send_cmd_from(rogue, PROTO_CMD_STOP, 0);
    fw_step();
    assert_false(hal_mock.drive_enable);
    assert_int_equal(ctl_view()->state, PROTO_STATE_HOLD);
    /* the host's jog, ended by JOG 0: the crosshead coasts a few ticks, and
     * TARE and START are refused until it is at rest */
    fw_boot();
    fw_steps(12);
    fw_send_cmd(PROTO_CMD_JOG, 200000);
    fw_steps(20);
    fw_send_cmd(PROTO_CMD_JOG, 0);
    fw_step();
    assert_int_equal(ctl_view()->state, PROTO_STATE_IDLE);
    expect_refusal_emcy(PROTO_CMD_TARE, 0, PROTO_REFUSED_MOVING, 0);
    expect_refusal_emcy(PROTO_CMD_START, 0, PROTO_REFUSED_MOVING, 0);
    fw_steps(15);
    fw_send_cmd(PROTO_CMD_TARE, 0);
    fw_step();
    assert_int_equal(ctl_view()->state, PROTO_STATE_TARE);
    /* the host id is a parameter: the same node is a rogue once another is host */
    fw_steps(300);
    fw_send_sdo(PROTO_SDO_CCS_DOWNLOAD, 0x2074, 0, rogue);
    fw_step();
    assert_int_equal(param_get(PARAM_HOST_NODE_ID), rogue);
    expect_refusal_emcy(PROTO_CMD_JOG, 100000, PROTO_REFUSED_NOT_AUTHORIZED, 0);
    send_cmd_from(rogue, PROTO_CMD_JOG, 100000);
    fw_step();
    assert_int_equal(ctl_view()->state, PROTO_STATE_JOG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_refusals_are_one_emcy_a_tick),
        cmocka_unit_test(test_a_refused_jog_stops_the_jog),
        cmocka_unit_test(test_malformed_frames_are_counted_and_dropped),
        cmocka_unit_test(test_unknown_and_foreign_frames),
        cmocka_unit_test(test_rx_is_bounded_per_tick),
        cmocka_unit_test(test_one_drive_write_per_tick_and_the_view),
        cmocka_unit_test(test_status_in_the_tick_of_a_change_and_tx_failures),
        cmocka_unit_test(test_a_refused_command_says_why),
        cmocka_unit_test(test_command_authority_and_rest),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
