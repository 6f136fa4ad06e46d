/* test_console_rx.c - the host nodes' frame decoder: each message the machine
 * sends comes back with its kind and its fields, a malformed frame is an
 * error with no kind, another node's traffic is no message. */
#include <setjmp.h>                  /* jmp_buf, for cmocka */
#include <stdarg.h>                  /* va_list, for cmocka */
#include <stddef.h>                  /* size_t, for cmocka */
#include <stdint.h>                  /* uint8_t */
#include <string.h>                  /* memset */
#include <cmocka.h>                  /* the test framework */
#include "host/console/console_rx.h" /* the unit under test */

static void each_message_comes_back_with_its_kind(void **state)
{
    (void)state;
    struct can_frame f;
    console_rx_t rx;

    const proto_status_t st = { .state = PROTO_STATE_PULL, .flags = PROTO_FLAG_PEER_OK, .fault_code = 0, .tick = 123456 };
    proto_encode_status(&f, &st);
    assert_int_equal(console_rx_decode(&f, &rx), PROTO_OK);
    assert_int_equal(rx.kind, CONSOLE_RX_STATUS);
    assert_int_equal(rx.m.status.state, PROTO_STATE_PULL);
    assert_int_equal(rx.m.status.tick, 123456);

    const proto_emcy_t em = { .code = 0x8611, .error_register = 0x81, .state = PROTO_STATE_PULL, .value = -42 };
    proto_encode_emcy(&f, PROTO_NODE_PLANT, &em);
    assert_int_equal(console_rx_decode(&f, &rx), PROTO_OK);
    assert_int_equal(rx.kind, CONSOLE_RX_EMCY);
    assert_int_equal(rx.node, PROTO_NODE_PLANT);
    assert_int_equal(rx.m.emcy.code, 0x8611);
    assert_int_equal(rx.m.emcy.value, -42);

    const proto_heartbeat_t hb = { .state = PROTO_HB_BOOTUP };
    proto_encode_heartbeat(&f, PROTO_NODE_CONTROLLER, &hb);
    assert_int_equal(console_rx_decode(&f, &rx), PROTO_OK);
    assert_int_equal(rx.kind, CONSOLE_RX_HEARTBEAT);
    assert_int_equal(rx.m.heartbeat.state, PROTO_HB_BOOTUP);

    memset(&f, 0, sizeof f);
    f.can_id = PROTO_ID_SYNC;
    assert_int_equal(console_rx_decode(&f, &rx), PROTO_OK);
    assert_int_equal(rx.kind, CONSOLE_RX_SYNC);
}

static void malformed_is_an_error_and_foreign_is_nothing(void **state)
{
    (void)state;
    struct can_frame f;
    console_rx_t rx;
    const proto_status_t st = { .state = PROTO_STATE_IDLE, .flags = 0, .fault_code = 0, .tick = 1 };
    proto_encode_status(&f, &st);
    f.can_dlc = 3; /* cut short */
    assert_int_not_equal(console_rx_decode(&f, &rx), PROTO_OK);
    assert_int_equal(rx.kind, CONSOLE_RX_NONE);

    /* the console's own heartbeat and another node's SDO request are not for it */
    const proto_heartbeat_t hb = { .state = PROTO_HB_OPERATIONAL };
    proto_encode_heartbeat(&f, PROTO_NODE_HOST, &hb);
    assert_int_equal(console_rx_decode(&f, &rx), PROTO_OK);
    assert_int_equal(rx.kind, CONSOLE_RX_NONE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(each_message_comes_back_with_its_kind),
        cmocka_unit_test(malformed_is_an_error_and_foreign_is_nothing),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
