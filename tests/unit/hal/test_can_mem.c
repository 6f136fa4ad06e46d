/* test_can_mem.c - the in-process bus keeps its documented delivery order. */
#include <stdarg.h>      /* cmocka */
#include <stddef.h>      /* cmocka */
#include <setjmp.h>      /* cmocka */
#include <cmocka.h>
#include <string.h>      /* memset */
#include "hal/can_mem.h" /* the bus under test */

static can_mem_bus_t bus;

static struct can_frame frame(uint32_t id, uint8_t dlc, uint8_t first)
{
    struct can_frame f;
    memset(&f, 0, sizeof f);
    f.can_id = id;
    f.can_dlc = dlc;
    for (int i = 0; i < dlc; i++)
        f.data[i] = (uint8_t)(first + i);
    return f;
}

static int taps;
static void tap(void *ctx, const can_port_t *sender, const struct can_frame *f)
{
    (void)ctx;
    (void)sender;
    (void)f;
    taps++;
}

static void test_order_and_no_echo(void **state)
{
    (void)state;
    can_mem_bus_init(&bus);
    can_port_t *a = can_mem_port_open(&bus, "a"), *b = can_mem_port_open(&bus, "b"),
               *c = can_mem_port_open(&bus, "c");
    can_mem_set_tap(&bus, tap, NULL);
    taps = 0;
    struct can_frame f1 = frame(0x100, 2, 1), f2 = frame(0x200, 8, 10), f3 = frame(0x080, 1, 7), got;
    assert_int_equal(can_send(a, &f1), CAN_OK);
    assert_int_equal(can_send(b, &f2), CAN_OK);
    assert_int_equal(can_send(a, &f3), CAN_OK);
    assert_int_equal(taps, 3);
    /* a gets only b's frame, never its own */
    assert_int_equal(can_recv(a, &got), CAN_OK);
    assert_int_equal(got.can_id, 0x200);
    assert_int_equal(can_recv(a, &got), CAN_EMPTY);
    /* c sees every frame in global send order */
    assert_int_equal(can_recv(c, &got), CAN_OK);
    assert_int_equal(got.can_id, 0x100);
    assert_int_equal(can_recv(c, &got), CAN_OK);
    assert_int_equal(got.can_id, 0x200);
    assert_memory_equal(got.data, f2.data, 8);
    assert_int_equal(can_recv(c, &got), CAN_OK);
    assert_int_equal(got.can_id, 0x080);
    assert_int_equal(can_recv(c, &got), CAN_EMPTY);
    assert_int_equal(can_mem_pending(b), 2);
    assert_int_equal(a->stats.tx_frames, 2);
    assert_int_equal(c->stats.rx_frames, 3);
}

static void test_malformed_refused(void **state)
{
    (void)state;
    can_mem_bus_init(&bus);
    can_port_t *a = can_mem_port_open(&bus, "a"), *b = can_mem_port_open(&bus, "b");
    struct can_frame f = frame(0x800, 1, 0); /* 11-bit id out of range */
    assert_int_equal(can_send(a, &f), CAN_EINVAL);
    f = frame(0x100, 1, 0);
    f.can_dlc = 9;
    assert_int_equal(can_send(a, &f), CAN_EINVAL);
    assert_int_equal(a->stats.tx_rejected, 2);
    assert_int_equal(can_mem_pending(b), 0);
    /* an extended id is fine */
    f = frame(0x1ABCDEF | CAN_EFF_FLAG, 0, 0);
    assert_int_equal(can_send(a, &f), CAN_OK);
    assert_int_equal(can_mem_pending(b), 1);
}

static void test_overrun_counted(void **state)
{
    (void)state;
    can_mem_bus_init(&bus);
    can_port_t *a = can_mem_port_open(&bus, "a"), *b = can_mem_port_open(&bus, "b");
    for (int i = 0; i < CAN_MEM_QUEUE_LEN; i++) {
        struct can_frame f = frame(0x100, 1, (uint8_t)i);
        assert_int_equal(can_send(a, &f), CAN_OK);
    }
    struct can_frame f = frame(0x100, 1, 0xEE), got;
    assert_int_equal(can_send(a, &f), CAN_FULL);
    assert_int_equal(b->stats.rx_overruns, 1);
    /* the oldest frames survive, in order; the overflowing one is the one lost */
    for (int i = 0; i < CAN_MEM_QUEUE_LEN; i++) {
        assert_int_equal(can_recv(b, &got), CAN_OK);
        assert_int_equal(got.data[0], (uint8_t)i);
    }
    assert_int_equal(can_recv(b, &got), CAN_EMPTY);
}

static void test_ports_bounded(void **state)
{
    (void)state;
    can_mem_bus_init(&bus);
    for (int i = 0; i < CAN_MEM_MAX_PORTS; i++)
        assert_non_null(can_mem_port_open(&bus, "p"));
    assert_null(can_mem_port_open(&bus, "one too many"));
}


/* The loss model takes a frame before anyone sees it: no receiver, no tap;
 * the sender is told CAN_OK (a lossy link does not tell), the bus counts it. */
static bool drop_odd(void *ctx, const can_port_t *sender, const struct can_frame *f)
{
    (void)sender;
    (*(int *)ctx)++;
    return f->data[0] & 1U;
}

static void test_loss_model(void **state)
{
    (void)state;
    can_mem_bus_init(&bus);
    can_port_t *a = can_mem_port_open(&bus, "a");
    can_port_t *b = can_mem_port_open(&bus, "b");
    int asked = 0;
    taps = 0;
    can_mem_set_tap(&bus, tap, NULL);
    can_mem_set_drop(&bus, drop_odd, &asked);
    for (uint8_t i = 0; i < 10; i++) {
        struct can_frame f = frame(0x100, 1, i);
        assert_int_equal(can_send(a, &f), CAN_OK);
    }
    assert_int_equal(asked, 10);
    assert_int_equal(bus.dropped, 5);
    assert_int_equal(taps, 5);
    struct can_frame got;
    for (uint8_t i = 0; i < 10; i += 2) {
        assert_int_equal(can_recv(b, &got), CAN_OK);
        assert_int_equal(got.data[0], i);
    }
    assert_int_equal(can_recv(b, &got), CAN_EMPTY);
    /* a malformed frame is refused before the model is asked */
    struct can_frame bad = frame(0x100, 1, 0);
    bad.can_dlc = 9;
    assert_int_equal(can_send(a, &bad), CAN_EINVAL);
    assert_int_equal(asked, 10);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_order_and_no_echo), cmocka_unit_test(test_malformed_refused),
        cmocka_unit_test(test_overrun_counted), cmocka_unit_test(test_ports_bounded),
        cmocka_unit_test(test_loss_model),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
