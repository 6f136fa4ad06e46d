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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_a_refused_start_fails_with_its_reason, setup),
        cmocka_unit_test_setup(test_a_refusal_of_another_command_is_not_the_consoles, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
