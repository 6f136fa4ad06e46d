/* test_console.c - the operator's node against a scripted controller: a refused START says why.
 *
 * The controller here is the test: it answers the console's SDO downloads,
 * reports its plant alive in STATUS, and then refuses the START the console
 * sends, with the EMCY the firmware sends for a refused command. The console
 * must fail at once, with that reason in its error text, and not count the
 * refusal as a fault. */
#include <setjmp.h>                /* jmp_buf, for cmocka */
#include <stdarg.h>                /* va_list, for cmocka */
#include <stddef.h>                /* size_t, for cmocka */
#include <stdint.h>                /* uint32_t */
#include <cmocka.h>                /* test runner and asserts */
#include <string.h>                /* strstr */
#include "firmware/params.h"       /* param_table, PARAM_COUNT */
#include "hal/can_mem.h"           /* the in-process bus */
#include "host/console/console.h"  /* the unit under test */
#include "proto/proto.h"           /* codec */

static can_mem_bus_t bus;
static can_port_t *console_port, *controller;
static console_t con;
static int32_t values[PARAM_COUNT];
static uint32_t starts_seen;

static void send(const struct can_frame *f)
{
    assert_int_equal(can_send(controller, f), CAN_OK);
}

static void send_status(uint8_t state, uint8_t flags)
{
    struct can_frame f;
    proto_encode_status(&f, &(proto_status_t){ .state = state, .flags = flags, .fault_code = 0, .tick = 1000 });
    send(&f);
}

static void send_emcy(uint16_t code, uint8_t state, int32_t value)
{
    struct can_frame f;
    proto_encode_emcy(&f, PROTO_NODE_CONTROLLER,
                      &(proto_emcy_t){ .code = code, .error_register = 0, .state = state, .value = value });
    send(&f);
}

/* The scripted controller: every SDO download answered, START counted. */
static void controller_answers(void)
{
    struct can_frame f;
    while (can_recv(controller, &f) == CAN_OK) {
        proto_sdo_t sdo;
        proto_host_cmd_t cmd;
        if (proto_decode_sdo(&f, PROTO_ID_SDO_RX(PROTO_NODE_CONTROLLER), &sdo) == PROTO_OK) {
            assert_int_equal(sdo.command, PROTO_SDO_CCS_DOWNLOAD);
            struct can_frame r;
            proto_encode_sdo(&r, PROTO_ID_SDO_TX(PROTO_NODE_CONTROLLER),
                             &(proto_sdo_t){ PROTO_SDO_SCS_DOWNLOAD, sdo.index, 0, 0 });
            send(&r);
        } else if (proto_decode_host_cmd(&f, &cmd) == PROTO_OK && cmd.command == PROTO_CMD_START) {
            starts_seen++;
        }
    }
}


/* One answer to the request the console has out now. */
static void controller_answers_once(void)
{
    struct can_frame r;
    proto_encode_sdo(&r, PROTO_ID_SDO_TX(PROTO_NODE_CONTROLLER),
                     &(proto_sdo_t){ PROTO_SDO_SCS_DOWNLOAD, param_table[con.next_param].od_index, 0, 0 });
    send(&r);
}

/* Boot, configure, report the plant alive: the console sends START. */
static int setup(void **state)
{
    (void)state;
    can_mem_bus_init(&bus);
    console_port = can_mem_port_open(&bus, "console");
    controller = can_mem_port_open(&bus, "controller");
    for (int i = 0; i < PARAM_COUNT; i++)
        values[i] = param_table[i].def;
    console_init(&con, console_port, values, NULL);
    starts_seen = 0;
    struct can_frame hb;
    proto_encode_heartbeat(&hb, PROTO_NODE_CONTROLLER, &(proto_heartbeat_t){ PROTO_HB_OPERATIONAL });
    send(&hb);
    for (int round = 0; round < 2 * PARAM_COUNT + 4 && con.phase != CONSOLE_START; round++) {
        console_process(&con);
        controller_answers();
    }
    assert_int_equal(con.phase, CONSOLE_START);
    send_status(PROTO_STATE_IDLE, PROTO_FLAG_PEER_OK);
    console_process(&con);
    controller_answers();
    assert_int_equal(starts_seen, 1);
    return 0;
}

static void test_a_refused_start_fails_with_its_reason(void **state)
{
    (void)state;
    /* the plant went away between STATUS and START: the controller refuses */
    send_emcy(PROTO_EMCY_REFUSED(PROTO_REFUSED_NO_PLANT), PROTO_STATE_IDLE, PROTO_CMD_START);
    send_status(PROTO_STATE_IDLE, 0);
    console_process(&con);
    assert_int_equal(con.phase, CONSOLE_FAILED);
    assert_non_null(strstr(con.error, "refused START"));
    assert_non_null(strstr(con.error, "does not see its plant"));
    assert_non_null(strstr(con.error, "refused_no_plant"));
    assert_non_null(strstr(con.error, "0xFF12"));
    assert_int_equal(con.fault_code, 0); /* a refusal is no fault */
    assert_int_equal(con.stats.emcys, 1);
}

static void test_a_refusal_of_another_command_is_not_the_consoles(void **state)
{
    (void)state;
    /* some other node's JOG refused: noted, the console goes on waiting */
    send_emcy(PROTO_EMCY_REFUSED(PROTO_REFUSED_STATE), PROTO_STATE_IDLE, PROTO_CMD_JOG);
    console_process(&con);
    assert_int_equal(con.phase, CONSOLE_START);
    assert_int_equal(con.fault_code, 0);
    /* and the test starts */
    send_status(PROTO_STATE_TARE, PROTO_FLAG_PEER_OK);
    console_process(&con);
    assert_int_equal(con.phase, CONSOLE_RUNNING);
}


static void send_sync(void)
{
    struct can_frame f;
    proto_encode_sync(&f, &(proto_sync_t){ 1 });
    send(&f);
}

/* What the console sent: heartbeats (their states) and other frames. */
static int drain_heartbeats(uint8_t *last_state, int *others)
{
    int n = 0;
    struct can_frame f;
    while (can_recv(controller, &f) == CAN_OK) {
        proto_heartbeat_t hb;
        if (proto_decode_heartbeat(&f, PROTO_NODE_HOST, &hb) == PROTO_OK) {
            n++;
            *last_state = hb.state;
        } else {
            (*others)++;
        }
    }
    return n;
}

/* The console's heartbeat: boot-up first, then every period's SYNC; muted,
 * nothing leaves it, yet it still hears the controller. */
static void test_heartbeat_and_mute(void **state)
{
    (void)state;
    can_mem_bus_init(&bus);
    console_port = can_mem_port_open(&bus, "console");
    controller = can_mem_port_open(&bus, "controller");
    console_init(&con, console_port, values, NULL);
    console_set_heartbeat(&con, 100);
    console_process(&con);
    uint8_t st = 0xFF;
    int others = 0;
    assert_int_equal(drain_heartbeats(&st, &others), 1);
    assert_int_equal(st, PROTO_HB_BOOTUP);
    int beats = 0;
    for (int i = 1; i <= 350; i++) {
        send_sync();
        console_process(&con);
        beats += drain_heartbeats(&st, &others);
    }
    assert_int_equal(beats, 3);
    assert_int_equal(st, PROTO_HB_OPERATIONAL);
    console_set_muted(&con, true);
    for (int i = 0; i < 300; i++) {
        send_sync();
        console_process(&con);
    }
    assert_int_equal(drain_heartbeats(&st, &others), 0);
    assert_int_equal(others, 0);
    assert_int_equal(con.syncs, 650); /* it still listens */
}

/* A second boot-up of the controller during the test: the test is lost, and
 * the new boot's samples (a new clock) are not recorded as this test's. */
static uint32_t samples_seen;
static void count_sample(void *ctx, const console_sample_t *smp)
{
    (void)ctx;
    (void)smp;
    samples_seen++;
}

static void test_controller_reset_ends_the_test(void **state)
{
    (void)state;
    send_status(PROTO_STATE_PULL, PROTO_FLAG_PEER_OK);
    console_process(&con);
    assert_int_equal(con.phase, CONSOLE_RUNNING);
    samples_seen = 0;
    con.events = (console_events_t){ .sample = count_sample };
    struct can_frame f;
    proto_encode_telem_force(&f, &(proto_telem_force_t){ .force_mN = 1000, .time_ms = 1002, .seq = 1,
                                                          .state = PROTO_STATE_PULL });
    send(&f);
    proto_encode_telem_motion(&f, &(proto_telem_motion_t){ .position_nm = 5000, .extension_nm = 4000 });
    send(&f);
    console_process(&con);
    assert_int_equal(samples_seen, 1);
    proto_encode_heartbeat(&f, PROTO_NODE_CONTROLLER, &(proto_heartbeat_t){ PROTO_HB_BOOTUP });
    send(&f);
    console_process(&con);
    assert_int_equal(con.phase, CONSOLE_FAILED);
    assert_int_equal(con.stats.controller_resets, 1);
    assert_non_null(strstr(con.error, "controller reset"));
    proto_encode_telem_force(&f, &(proto_telem_force_t){ .force_mN = 0, .time_ms = 2, .seq = 1,
                                                          .state = PROTO_STATE_IDLE });
    send(&f);
    proto_encode_telem_motion(&f, &(proto_telem_motion_t){ .position_nm = 5000, .extension_nm = 0 });
    send(&f);
    console_process(&con);
    assert_int_equal(samples_seen, 1);
}

/* An SDO download without an answer goes out again every 25 SYNCs, and the
 * console gives up only after 100; an answer to any of the tries will do. */
static void test_sdo_sent_again_on_a_lossy_bus(void **state)
{
    (void)state;
    can_mem_bus_init(&bus);
    console_port = can_mem_port_open(&bus, "console");
    controller = can_mem_port_open(&bus, "controller");
    console_init(&con, console_port, values, NULL);
    struct can_frame f;
    proto_encode_heartbeat(&f, PROTO_NODE_CONTROLLER, &(proto_heartbeat_t){ PROTO_HB_OPERATIONAL });
    send(&f);
    console_process(&con);
    assert_int_equal(con.phase, CONSOLE_CONFIGURE);
    int requests = 0;
    for (int i = 0; i < 60; i++) { /* the controller hears nothing (lost) */
        while (can_recv(controller, &f) == CAN_OK)
            requests++;
        send_sync();
        console_process(&con);
    }
    while (can_recv(controller, &f) == CAN_OK)
        requests++;
    assert_int_equal(requests, 1 + 2); /* the first, then at 25 and 50 */
    assert_int_equal(con.stats.sdo_retries, 2);
    assert_int_equal(con.next_param, 0);
    assert_int_equal(con.phase, CONSOLE_CONFIGURE);
    controller_answers_once();
    console_process(&con);
    assert_int_equal(con.next_param, 1);
    for (int i = 0; i < 120; i++) { /* now silent for good: it gives up at 100 */
        send_sync();
        console_process(&con);
        while (can_recv(controller, &f) == CAN_OK) {
        }
    }
    assert_int_equal(con.phase, CONSOLE_FAILED);
    assert_non_null(strstr(con.error, "no SDO answer"));
}


/* Back in IDLE with one RESULT frame lost: after 100 SYNCs the console asks
 * for the set again (PROTO_CMD_RESULTS), is done once it is whole; with no
 * answer at all it gives up after five requests, with a reason. */
static int results_requested(void)
{
    int n = 0;
    struct can_frame f;
    while (can_recv(controller, &f) == CAN_OK) {
        proto_host_cmd_t cmd;
        if (proto_decode_host_cmd(&f, &cmd) == PROTO_OK && cmd.command == PROTO_CMD_RESULTS)
            n++;
    }
    return n;
}

static void send_result(uint8_t index, uint8_t total)
{
    struct can_frame f;
    proto_encode_result(&f, &(proto_result_t){ .index = index, .total = total, .quality = PROTO_QUALITY_VALID,
                                                .value = 1000 + index });
    send(&f);
}

static void test_a_lost_result_is_asked_for_again(void **state)
{
    (void)state;
    send_status(PROTO_STATE_PULL, PROTO_FLAG_PEER_OK);
    console_process(&con);
    assert_int_equal(con.phase, CONSOLE_RUNNING);
    for (uint8_t i = 0; i < 3; i++)
        if (i != 1) /* lost */
            send_result(i, 3);
    send_status(PROTO_STATE_IDLE, PROTO_FLAG_PEER_OK | PROTO_FLAG_RESULTS);
    console_process(&con);
    int asked = 0;
    for (int i = 0; i < 100; i++) {
        send_sync();
        console_process(&con);
        asked += results_requested();
    }
    assert_int_equal(asked, 0); /* within 100 SYNCs: still waiting */
    send_sync();
    console_process(&con);
    assert_int_equal(results_requested(), 1);
    assert_int_equal(con.phase, CONSOLE_RUNNING);
    for (uint8_t i = 0; i < 3; i++)
        send_result(i, 3);
    send_status(PROTO_STATE_IDLE, PROTO_FLAG_PEER_OK | PROTO_FLAG_RESULTS);
    console_process(&con);
    assert_int_equal(con.phase, CONSOLE_DONE);
    assert_int_equal(con.results[1].value, 1001);
}

static void test_results_that_never_come_fail(void **state)
{
    (void)state;
    send_status(PROTO_STATE_PULL, PROTO_FLAG_PEER_OK);
    console_process(&con);
    send_result(0, 3);
    send_status(PROTO_STATE_IDLE, PROTO_FLAG_PEER_OK | PROTO_FLAG_RESULTS);
    console_process(&con);
    int asked = 0;
    for (int i = 0; i < 700 && con.phase == CONSOLE_RUNNING; i++) {
        send_sync();
        console_process(&con);
        asked += results_requested();
    }
    assert_int_equal(asked, 5);
    assert_int_equal(con.phase, CONSOLE_FAILED);
    assert_non_null(strstr(con.error, "result set stayed incomplete"));
}


/* START refused because the crosshead is not at rest yet (a plant that has
 * just come): the console sends START again 20 SYNCs later, and the test
 * starts; any other refusal still ends the run. */
static void test_start_again_when_moving(void **state)
{
    (void)state;
    send_emcy(PROTO_EMCY_REFUSED(PROTO_REFUSED_MOVING), PROTO_STATE_IDLE, PROTO_CMD_START);
    console_process(&con);
    assert_int_equal(con.phase, CONSOLE_START);
    for (int i = 0; i < 19; i++) {
        send_sync();
        send_status(PROTO_STATE_IDLE, PROTO_FLAG_PEER_OK);
        console_process(&con);
        controller_answers();
    }
    assert_int_equal(starts_seen, 1);
    send_sync();
    console_process(&con);
    controller_answers();
    assert_int_equal(starts_seen, 2);
    send_status(PROTO_STATE_TARE, PROTO_FLAG_PEER_OK);
    console_process(&con);
    assert_int_equal(con.phase, CONSOLE_RUNNING);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_a_refused_start_fails_with_its_reason, setup),
        cmocka_unit_test_setup(test_a_refusal_of_another_command_is_not_the_consoles, setup),
        cmocka_unit_test(test_heartbeat_and_mute),
        cmocka_unit_test_setup(test_controller_reset_ends_the_test, setup),
        cmocka_unit_test(test_sdo_sent_again_on_a_lossy_bus),
        cmocka_unit_test_setup(test_a_lost_result_is_asked_for_again, setup),
        cmocka_unit_test_setup(test_start_again_when_moving, setup),
        cmocka_unit_test_setup(test_results_that_never_come_fail, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
