/* test_safety.c - every fault: its own EMCY, motor off within 2 ticks, FAULT until cleared. */
#include <setjmp.h>                 /* for cmocka.h */
#include <stdarg.h>                 /* for cmocka.h */
#include <stddef.h>                 /* for cmocka.h */
#include <cmocka.h>                 /* the test framework */
#include <stdint.h>                 /* int32_t */
#include "firmware/controller.h"    /* ctl_view */
#include "firmware/params.h"        /* param_get, PARAM_* */
#include "proto/proto.h"            /* PROTO_* */
#include "firmware/safety.h"        /* the module, by itself */
#include "tests/mocks/fw_harness.h" /* fw_boot, fw_step, fw_plant */
#include "tests/mocks/hal_mock.h"   /* hal_mock */

#define EMCY_ID PROTO_ID_EMCY(PROTO_NODE_CONTROLLER)

/* ---- the module alone ------------------------------------------------------------- */
static const safety_cfg_t cfg = {
    .overload_mN = 10000000, .travel_min_nm = -20000000, .travel_max_nm = 200000000,
    .heartbeat_timeout_ticks = 300, .sensor_timeout_ticks = 5, .stall_error_nm = 100000,
};

static safety_in_t calm(void)
{
    return (safety_in_t){ .peer_silence_ticks = 10, .sensor_seen = true, .sensor_stale_ticks = 0 };
}

static void test_each_input_cause_once_with_its_value(void **state)
{
    (void)state;
    struct { safety_in_t in; safety_cause_t cause; uint16_t code; int32_t value; } cases[6];
    for (int i = 0; i < 6; i++)
        cases[i].in = calm();
    cases[0].in.inputs = HAL_IN_ESTOP; cases[0].cause = SAFETY_ESTOP; cases[0].code = PROTO_EMCY_ESTOP; cases[0].value = HAL_IN_ESTOP;
    cases[1].in.inputs = HAL_IN_DRIVE_FAULT; cases[1].cause = SAFETY_DRIVE_FAULT; cases[1].code = PROTO_EMCY_DRIVE_FAULT; cases[1].value = HAL_IN_DRIVE_FAULT;
    cases[2].in.force_cal_mN = -10000001; cases[2].cause = SAFETY_OVERLOAD; cases[2].code = PROTO_EMCY_OVERLOAD; cases[2].value = -10000001;
    cases[3].in.adc_counts = 8388607; cases[3].cause = SAFETY_SENSOR_RANGE; cases[3].code = PROTO_EMCY_SENSOR_RANGE; cases[3].value = 8388607;
    cases[4].in.sensor_stale_ticks = 5; cases[4].cause = SAFETY_SENSOR_LOST; cases[4].code = PROTO_EMCY_SENSOR_LOST; cases[4].value = 5;
    cases[5].in.peer_silence_ticks = 301; cases[5].cause = SAFETY_HEARTBEAT; cases[5].code = PROTO_EMCY_HEARTBEAT; cases[5].value = 301;
    for (int i = 0; i < 6; i++) {
        safety_t s;
        safety_init(&s, &cfg);
        safety_in_t ok = calm();
        assert_int_equal(safety_check_inputs(&s, &ok), 0);
        assert_true(s.peer_ok);
        uint16_t got = safety_check_inputs(&s, &cases[i].in);
        assert_int_equal(got, SAFETY_BIT(cases[i].cause));
        assert_int_equal(safety_emcy_code(safety_first(got)), cases[i].code);
        assert_int_equal(s.value[cases[i].cause], cases[i].value);
        assert_int_equal(safety_check_inputs(&s, &cases[i].in), 0); /* reported once */
        assert_false(safety_clearable(&s));
        assert_int_equal(safety_check_inputs(&s, &ok), 0);
        assert_true(safety_clearable(&s));
        safety_acknowledge(&s);
        assert_int_equal(safety_check_inputs(&s, &cases[i].in), SAFETY_BIT(cases[i].cause));
    }
}

static void test_thresholds_are_where_the_parameters_say(void **state)
{
    (void)state;
    safety_t s;
    safety_init(&s, &cfg);
    safety_in_t in = calm();
    in.force_cal_mN = 10000000;    /* at the capacity: fine */
    in.adc_counts = 8388606;       /* one below the rail */
    in.sensor_stale_ticks = 4;
    in.peer_silence_ticks = 300;
    assert_int_equal(safety_check_inputs(&s, &in), 0);
    in.peer_silence_ticks = UINT32_MAX; /* never heard: not a loss, but not ok either */
    assert_int_equal(safety_check_inputs(&s, &in), 0);
    assert_false(s.peer_ok);
    in = calm();
    in.sensor_seen = false;
    in.sensor_stale_ticks = 1000;
    assert_int_equal(safety_check_inputs(&s, &in), 0);
    assert_false(s.peer_ok);
    in = calm();
    in.adc_counts = -8388608;
    assert_int_equal(safety_check_inputs(&s, &in), SAFETY_BIT(SAFETY_SENSOR_RANGE));
}

static void test_limits_are_directional_and_stall_needs_an_enabled_drive(void **state)
{
    (void)state;
    safety_t s;
    safety_init(&s, &cfg);
    safety_in_t in = calm();
    in.inputs = HAL_IN_LIMIT_LOWER;
    in.position_nm = -5000000;
    assert_int_equal(safety_check_inputs(&s, &in), 0);
    assert_int_equal(safety_limits(&s), SAFETY_LIMIT_LOWER | SAFETY_LIMIT_SWITCH);
    safety_motion_t up = { .velocity_nm_per_s = 1000, .enable = true };
    safety_motion_t down = { .velocity_nm_per_s = -1000, .enable = true };
    safety_motion_t off = { .velocity_nm_per_s = -1000, .enable = false };
    assert_int_equal(safety_check_motion(&s, &up), 0);   /* away from it: fine */
    assert_int_equal(safety_check_motion(&s, &off), 0);
    assert_int_equal(safety_check_motion(&s, &down), SAFETY_BIT(SAFETY_TRAVEL_LIMIT));
    assert_int_equal(s.value[SAFETY_TRAVEL_LIMIT], -5000000);
    assert_int_equal(safety_check_motion(&s, &off), 0);
    assert_true(safety_clearable(&s));                   /* motor off: cause gone */

    safety_init(&s, &cfg);
    in = calm();
    in.position_nm = 200000000; /* at the soft maximum */
    safety_check_inputs(&s, &in);
    assert_int_equal(safety_limits(&s), SAFETY_LIMIT_UPPER);
    assert_int_equal(safety_check_motion(&s, &down), 0);
    assert_int_equal(safety_check_motion(&s, &up), SAFETY_BIT(SAFETY_TRAVEL_LIMIT));

    safety_init(&s, &cfg);
    in = calm();
    safety_check_inputs(&s, &in);
    safety_motion_t lag = { .velocity_nm_per_s = 5, .enable = true, .following_error_nm = 100000 };
    assert_int_equal(safety_check_motion(&s, &lag), 0);
    lag.following_error_nm = -100001;
    assert_int_equal(safety_check_motion(&s, &lag), SAFETY_BIT(SAFETY_STALL));
    assert_int_equal(s.value[SAFETY_STALL], -100001);
    lag.enable = false;
    assert_int_equal(safety_check_motion(&s, &lag), 0);
    assert_true(safety_clearable(&s));
}

static void test_precedence_and_error_register(void **state)
{
    (void)state;
    uint16_t all = SAFETY_BIT(SAFETY_HEARTBEAT) | SAFETY_BIT(SAFETY_OVERLOAD) | SAFETY_BIT(SAFETY_STALL);
    assert_int_equal(safety_first(all), SAFETY_OVERLOAD);
    assert_int_equal(safety_first(0), SAFETY_CAUSE_COUNT);
    assert_int_equal(safety_error_register(SAFETY_HEARTBEAT), PROTO_ERRREG_GENERIC | PROTO_ERRREG_COMMUNICATION);
    assert_int_equal(safety_error_register(SAFETY_STALL), PROTO_ERRREG_GENERIC);
    /* every cause has its own code */
    for (int a = 0; a < SAFETY_CAUSE_COUNT; a++)
        for (int b = a + 1; b < SAFETY_CAUSE_COUNT; b++)
            assert_int_not_equal(safety_emcy_code((safety_cause_t)a), safety_emcy_code((safety_cause_t)b));
}

/* ---- through the controller, HAL mocked -------------------------------------------- */
/* Boot, let the plant be heard, and jog at v nm/s. */
static void boot_and_jog(int32_t v)
{
    fw_boot();
    fw_steps(5);
    assert_true(ctl_view()->flags & PROTO_FLAG_PEER_OK);
    fw_send_cmd(PROTO_CMD_JOG, v);
    fw_step();
    assert_int_equal(ctl_view()->state, PROTO_STATE_JOG);
    fw_steps(20);
    assert_true(hal_mock.drive_enable);
    hal_mock_tx_clear();
}

/* Step until the drive is off; returns how many ticks that took. */
static uint32_t ticks_to_motor_off(uint32_t max)
{
    uint32_t n = 0;
    while (hal_mock.drive_enable && n < max) {
        fw_step();
        n++;
    }
    return n;
}

/* Exactly one EMCY, of this code; returns its value. */
static int32_t the_one_emcy(uint16_t code)
{
    assert_int_equal(hal_mock_tx_count(EMCY_ID, NULL), 1);
    proto_emcy_t m;
    assert_int_equal(proto_decode_emcy(hal_mock_tx_nth(EMCY_ID, 0), PROTO_NODE_CONTROLLER, &m), PROTO_OK);
    assert_int_equal(m.code, code);
    assert_int_equal(ctl_view()->state, PROTO_STATE_FAULT);
    assert_int_equal(ctl_view()->fault_code, code);
    return m.value;
}

static void clear_and_expect(uint8_t state_after)
{
    fw_send_cmd(PROTO_CMD_CLEAR_FAULT, 0);
    fw_step();
    assert_int_equal(ctl_view()->state, state_after);
}

static void test_estop_motor_off_in_the_tick_that_reads_it(void **state)
{
    (void)state;
    boot_and_jog(200000);
    fw_plant.inputs = HAL_IN_ESTOP; /* pressed now: in the sample made after the next tick */
    fw_step();
    assert_true(hal_mock.drive_enable);
    /* the tick that reads that sample must write (0, false) */
    hal_mock.check_drive = true;
    expect_value(hal_drive_write, velocity_nm_per_s, 0);
    expect_value(hal_drive_write, enable, false);
    fw_step();
    hal_mock.check_drive = false;
    assert_false(hal_mock.drive_enable);
    assert_int_equal(the_one_emcy(PROTO_EMCY_ESTOP), HAL_IN_ESTOP);
    assert_true(ctl_view()->flags & PROTO_FLAG_ESTOP);
    fw_steps(50);
    assert_false(hal_mock.drive_enable);
    assert_int_equal(hal_mock_tx_count(EMCY_ID, NULL), 1); /* no repeats */
    clear_and_expect(PROTO_STATE_FAULT); /* still pressed: refused */
    fw_plant.inputs = 0;
    fw_steps(2);
    hal_mock_tx_clear();
    clear_and_expect(PROTO_STATE_IDLE);
    proto_emcy_t m;
    assert_int_equal(proto_decode_emcy(hal_mock_tx_nth(EMCY_ID, 0), PROTO_NODE_CONTROLLER, &m), PROTO_OK);
    assert_int_equal(m.code, PROTO_EMCY_NO_ERROR);
    assert_int_equal(ctl_view()->fault_code, 0);
}

static void test_drive_fault_overload_and_adc_rail(void **state)
{
    (void)state;
    boot_and_jog(100000);
    fw_plant.inputs = HAL_IN_DRIVE_FAULT;
    assert_true(ticks_to_motor_off(10) <= 2);
    the_one_emcy(PROTO_EMCY_DRIVE_FAULT);

    boot_and_jog(100000);
    fw_plant.extra_mN = 10001000.0; /* 10 001 N on the 10 kN cell, OVERLOAD_PCT 100 */
    assert_true(ticks_to_motor_off(10) <= 2);
    int32_t v = the_one_emcy(PROTO_EMCY_OVERLOAD);
    assert_true(v > 10000000 && v < 10002000);
    fw_plant.extra_mN = 0;
    fw_steps(2);
    clear_and_expect(PROTO_STATE_IDLE);

    /* At the default calibration the rail is 19.5 kN: overload and rail both
     * trip, one EMCY each, the rail first by precedence (a railed ADC's
     * force is no measurement: saturation or an open bridge, not a load). */
    boot_and_jog(100000);
    fw_plant.adc_override = 8388607;
    assert_true(ticks_to_motor_off(10) <= 2);
    assert_int_equal(hal_mock_tx_count(EMCY_ID, NULL), 2);
    assert_int_equal(ctl_view()->fault_code, PROTO_EMCY_SENSOR_RANGE);
    assert_true(ctl_view()->fault_causes & SAFETY_BIT(SAFETY_OVERLOAD));

    /* A 4 kN span puts the rail (7.8 kN) below the overload: the rail alone. */
    fw_boot();
    fw_steps(5);
    fw_send_sdo(PROTO_SDO_CCS_DOWNLOAD, 0x2052, 0, 4000000);
    fw_step();
    assert_int_equal(param_get(PARAM_CAL_SPAN_MN), 4000000);
    fw_send_cmd(PROTO_CMD_JOG, 100000);
    fw_steps(10);
    hal_mock_tx_clear();
    fw_plant.adc_override = -8388608;
    assert_true(ticks_to_motor_off(10) <= 2);
    assert_int_equal(the_one_emcy(PROTO_EMCY_SENSOR_RANGE), -8388608);
}

static void test_lost_heartbeat(void **state)
{
    (void)state;
    boot_and_jog(100000);
    fw_plant.heartbeat_on = false; /* silence counts up from here */
    uint32_t timeout = (uint32_t)param_get(PARAM_HEARTBEAT_TIMEOUT_MS);
    while (fw_plant.silence <= timeout) {
        assert_true(hal_mock.drive_enable);
        fw_step();
    }
    /* the next tick reads a silence beyond the timeout */
    assert_true(ticks_to_motor_off(10) <= 2);
    assert_int_equal(the_one_emcy(PROTO_EMCY_HEARTBEAT), (int32_t)timeout + 1);
    assert_false(ctl_view()->flags & PROTO_FLAG_PEER_OK);
    fw_plant.heartbeat_on = true;
    fw_plant.silence = 0;
    fw_steps(2);
    clear_and_expect(PROTO_STATE_IDLE);
}

static void test_lost_sensor_frames(void **state)
{
    (void)state;
    boot_and_jog(100000);
    fw_plant.sensor_on = false;
    uint32_t timeout = (uint32_t)param_get(PARAM_SENSOR_TIMEOUT_MS);
    /* the first sample-less tick is the one after this step's */
    fw_step();
    for (uint32_t i = 1; i < timeout; i++) {
        fw_step();
        assert_true(hal_mock.drive_enable);
    }
    assert_true(ticks_to_motor_off(10) <= 2);
    assert_int_equal(the_one_emcy(PROTO_EMCY_SENSOR_LOST), (int32_t)timeout);
    fw_plant.sensor_on = true;
    fw_steps(2);
    clear_and_expect(PROTO_STATE_IDLE);
}

static void test_stall(void **state)
{
    (void)state;
    boot_and_jog(1000000); /* 1 mm/s: the reference runs away 1 um per tick */
    fw_plant.jammed = true;
    int32_t stall = param_get(PARAM_STALL_ERROR_NM);
    uint32_t n = 0;
    while (ctl_view()->following_error_nm <= stall && hal_mock.drive_enable && n++ < 1000)
        fw_step();
    /* the tick whose error passed the limit has already written (0, false) */
    assert_false(hal_mock.drive_enable);
    assert_true(n > 90 && n < 120);
    int32_t v = the_one_emcy(PROTO_EMCY_STALL);
    assert_true(v > stall && v < stall + 2000);
    fw_steps(2);
    clear_and_expect(PROTO_STATE_IDLE); /* motor off: no error any more */
}

static void test_limit_switch_then_jog_away(void **state)
{
    (void)state;
    boot_and_jog(-500000);
    fw_plant.inputs = HAL_IN_LIMIT_LOWER;
    assert_true(ticks_to_motor_off(10) <= 2);
    the_one_emcy(PROTO_EMCY_TRAVEL_LIMIT);
    assert_true(ctl_view()->flags & PROTO_FLAG_LIMIT);
    fw_steps(3);
    clear_and_expect(PROTO_STATE_IDLE); /* still on the switch, but not moving into it */
    uint32_t refused = ctl_view()->commands_refused;
    fw_send_cmd(PROTO_CMD_JOG, -1000); /* further into it: refused */
    fw_step();
    assert_int_equal(ctl_view()->state, PROTO_STATE_IDLE);
    assert_int_equal(ctl_view()->commands_refused, refused + 1);
    assert_false(hal_mock.drive_enable);
    fw_send_cmd(PROTO_CMD_JOG, 200000); /* away: fine */
    fw_step();
    assert_int_equal(ctl_view()->state, PROTO_STATE_JOG);
    assert_true(hal_mock.drive_enable);
    fw_steps(10);
    fw_plant.inputs = 0; /* off the switch */
    fw_steps(10);
    assert_int_equal(ctl_view()->state, PROTO_STATE_JOG);
    assert_true(fw_plant.vel_nm_per_s > 0);
}

static void test_soft_limit(void **state)
{
    (void)state;
    fw_boot();
    fw_steps(5);
    /* TRAVEL_MAX = 0.1 mm over SDO, then jog up at 1 mm/s */
    fw_send_sdo(PROTO_SDO_CCS_DOWNLOAD, 0x2031, 0, 100000);
    fw_step();
    assert_int_equal(param_get(PARAM_TRAVEL_MAX_NM), 100000);
    fw_send_cmd(PROTO_CMD_JOG, 1000000);
    fw_step();
    assert_int_equal(ctl_view()->state, PROTO_STATE_JOG);
    hal_mock_tx_clear();
    uint32_t n = 0;
    while (ctl_view()->position_nm < 100000 && n++ < 1000)
        fw_step();
    /* the tick that saw the position at the limit wrote (0, false) */
    assert_false(hal_mock.drive_enable);
    int32_t v = the_one_emcy(PROTO_EMCY_TRAVEL_LIMIT);
    assert_true(v >= 100000 && v < 102000);
    fw_steps(2);
    clear_and_expect(PROTO_STATE_IDLE);
    fw_send_cmd(PROTO_CMD_JOG, -100000);
    fw_step();
    assert_int_equal(ctl_view()->state, PROTO_STATE_JOG);
}

static void test_fault_while_idle_and_two_causes(void **state)
{
    (void)state;
    fw_boot();
    fw_steps(5);
    hal_mock_tx_clear();
    fw_plant.inputs = HAL_IN_ESTOP | HAL_IN_DRIVE_FAULT;
    fw_steps(2);
    assert_int_equal(ctl_view()->state, PROTO_STATE_FAULT);
    assert_int_equal(ctl_view()->fault_code, PROTO_EMCY_ESTOP); /* the first by precedence */
    assert_int_equal(hal_mock_tx_count(EMCY_ID, NULL), 2);    /* one per cause */
    fw_plant.inputs = HAL_IN_DRIVE_FAULT;
    fw_steps(2);
    clear_and_expect(PROTO_STATE_FAULT);
    fw_plant.inputs = 0;
    fw_steps(2);
    clear_and_expect(PROTO_STATE_IDLE);
}


/* The console's heartbeat: not watched until it first comes; then, while the
 * machine works (a jog here), silence beyond HOST_TIMEOUT_MS stops it with
 * EMCY 0xFF03; standing idle, the console may go. */
static void send_host_heartbeat(void)
{
    struct can_frame f;
    proto_encode_heartbeat(&f, PROTO_NODE_HOST, &(proto_heartbeat_t){ .state = PROTO_HB_OPERATIONAL });
    hal_mock_rx_push(&f);
}

static void test_host_lost_while_working_only(void **state)
{
    (void)state;
    const uint32_t timeout = (uint32_t)param_get(PARAM_HOST_TIMEOUT_MS);
    assert_int_equal(timeout, 500);
    /* never heard: a console without a heartbeat is not watched */
    boot_and_jog(100000);
    fw_steps(2 * timeout);
    assert_true(hal_mock.drive_enable);
    assert_int_equal(hal_mock_tx_count(EMCY_ID, NULL), 0);

    /* heard, then silent: the motor stops at timeout + 1 ticks of silence */
    boot_and_jog(100000);
    send_host_heartbeat();
    fw_step(); /* heard in this tick */
    uint32_t n = 0;
    while (hal_mock.drive_enable && n < 2 * timeout) {
        fw_step();
        n++;
    }
    assert_int_equal(n, timeout + 1);
    assert_int_equal(the_one_emcy(PROTO_EMCY_HOST_LOST), (int32_t)timeout + 1);
    /* the cause goes with the motion: the console, back, may clear the fault */
    clear_and_expect(PROTO_STATE_IDLE);

    /* heartbeats on time keep a jog going; idle, silence is no fault */
    boot_and_jog(100000);
    for (int i = 0; i < 8; i++) {
        send_host_heartbeat();
        fw_steps(timeout / 2);
    }
    assert_true(hal_mock.drive_enable);
    fw_send_cmd(PROTO_CMD_STOP, 0);
    fw_steps(20);
    assert_false(hal_mock.drive_enable);
    hal_mock_tx_clear();
    fw_steps(3 * timeout);
    assert_int_equal(hal_mock_tx_count(EMCY_ID, NULL), 0);
    assert_true(ctl_view()->state != PROTO_STATE_FAULT);
}

/* Bus-off: the motor command is off in the tick that sees it (the drive's own
 * watchdog stops the motor, as the command cannot reach it); the EMCYs that
 * could not go out are sent once back on the bus, the bus-off's (0x8140,
 * "recovered from bus-off") first. */
static void test_bus_off_reported_when_back(void **state)
{
    (void)state;
    boot_and_jog(100000);
    hal_mock.bus_off = true;
    hal_mock.tx_fail = true; /* the port refuses every frame */
    assert_true(ticks_to_motor_off(10) <= 1);
    assert_int_equal(ctl_view()->state, PROTO_STATE_FAULT);
    assert_int_equal(ctl_view()->fault_code, PROTO_EMCY_BUS_OFF);
    fw_plant.sensor_on = false; /* off the bus: no samples either */
    fw_steps(50);
    assert_false(hal_mock.drive_enable);
    hal_mock_tx_clear();
    hal_mock.bus_off = false;
    hal_mock.tx_fail = false;
    fw_plant.sensor_on = true;
    fw_step();
    assert_int_equal(hal_mock_tx_count(EMCY_ID, NULL), 2);
    proto_emcy_t m;
    assert_int_equal(proto_decode_emcy(hal_mock_tx_nth(EMCY_ID, 0), PROTO_NODE_CONTROLLER, &m), PROTO_OK);
    assert_int_equal(m.code, PROTO_EMCY_BUS_OFF);
    assert_int_equal(proto_decode_emcy(hal_mock_tx_nth(EMCY_ID, 1), PROTO_NODE_CONTROLLER, &m), PROTO_OK);
    assert_int_equal(m.code, PROTO_EMCY_SENSOR_LOST);
    fw_steps(20);
    assert_int_equal(hal_mock_tx_count(EMCY_ID, NULL), 2); /* once each */
    clear_and_expect(PROTO_STATE_IDLE);
}

/* A position that jumps further in a tick than four times the top speed
 * allows (50 um at least) is no reading: EMCY 0x7305 in the tick; a fast but
 * possible move is none. */
static void test_encoder_jump(void **state)
{
    (void)state;
    boot_and_jog(100000);
    fw_plant.encoder_offset_counts = 1 << 20; /* one leadscrew turn: 5 mm at once */
    assert_true(ticks_to_motor_off(10) <= 2);
    int32_t v = the_one_emcy(PROTO_EMCY_ENCODER);
    assert_true(v > 4900000 && v < 5100000); /* the step, in nm */
    fw_plant.encoder_offset_counts = 0;

    /* 40 um in one tick (within the 66.7 um of 1 000 mm/min x 4): no fault */
    boot_and_jog(100000);
    fw_plant.encoder_offset_counts = (int32_t)(40000.0 / 4.76837158203125);
    fw_steps(5);
    assert_true(hal_mock.drive_enable);
    assert_int_equal(hal_mock_tx_count(EMCY_ID, NULL), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_each_input_cause_once_with_its_value),
        cmocka_unit_test(test_thresholds_are_where_the_parameters_say),
        cmocka_unit_test(test_limits_are_directional_and_stall_needs_an_enabled_drive),
        cmocka_unit_test(test_precedence_and_error_register),
        cmocka_unit_test(test_estop_motor_off_in_the_tick_that_reads_it),
        cmocka_unit_test(test_drive_fault_overload_and_adc_rail),
        cmocka_unit_test(test_lost_heartbeat),
        cmocka_unit_test(test_lost_sensor_frames),
        cmocka_unit_test(test_stall),
        cmocka_unit_test(test_limit_switch_then_jog_away),
        cmocka_unit_test(test_soft_limit),
        cmocka_unit_test(test_fault_while_idle_and_two_causes),
        cmocka_unit_test(test_host_lost_while_working_only),
        cmocka_unit_test(test_bus_off_reported_when_back),
        cmocka_unit_test(test_encoder_jump),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
