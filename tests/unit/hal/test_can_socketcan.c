/* test_can_socketcan.c - the SocketCAN port: error-frame decoding here, real
 * frames between two processes on vcan0 where the kernel has CAN.
 *
 * On a host without CAN the vcan tests skip; tests/uml/test_socketcan_uml.sh
 * runs this binary in a User-Mode-Linux guest with TENSILE_VCAN=vcan0 set,
 * where a port that cannot be opened is a failure, not a skip. */
#include <errno.h>             /* ENAMETOOLONG, ... */
#include <setjmp.h>            /* jmp_buf, for cmocka */
#include <stdarg.h>            /* va_list, for cmocka */
#include <stddef.h>            /* size_t, for cmocka */
#include <stdint.h>            /* uint32_t */
#include <stdlib.h>            /* getenv, _exit */
#include <string.h>            /* memset, memcmp */
#include <sys/socket.h>        /* setsockopt, SO_RCVBUF */
#include <sys/wait.h>          /* waitpid */
#include <time.h>              /* clock_gettime */
#include <unistd.h>            /* fork */
#include <cmocka.h>            /* the test framework */
#include <linux/can/error.h>   /* CAN_ERR_* */
#include "hal/can_socketcan.h" /* the unit under test */

/* ---- error frames (no socket needed) --------------------------------------- */
static struct can_frame err_frame(uint32_t classes, uint8_t crtl, uint8_t tec, uint8_t rec)
{
    struct can_frame f;
    memset(&f, 0, sizeof f);
    f.can_id = CAN_ERR_FLAG | classes;
    f.can_dlc = CAN_ERR_DLC;
    f.data[1] = crtl;
    f.data[6] = tec;
    f.data[7] = rec;
    return f;
}

static void test_err_decode_states(void **state)
{
    (void)state;
    can_err_info_t info;
    struct can_frame f = err_frame(CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_PASSIVE, 130, 3);
    assert_true(can_err_decode(&f, &info));
    assert_true(info.state_known);
    assert_int_equal(info.state, CAN_BUS_PASSIVE);
    assert_int_equal(info.tx_errors, 130);
    assert_int_equal(info.rx_errors, 3);
    assert_int_equal(info.classes, CAN_ERR_CRTL | CAN_ERR_CNT);

    f = err_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_WARNING, 0, 97);
    assert_true(can_err_decode(&f, &info));
    assert_int_equal(info.state, CAN_BUS_WARNING);

    /* warning and passive in one report: the worse one is the state */
    f = err_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_RX_PASSIVE, 0, 128);
    assert_true(can_err_decode(&f, &info));
    assert_int_equal(info.state, CAN_BUS_PASSIVE);

    f = err_frame(CAN_ERR_BUSOFF | CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE, 255, 0);
    assert_true(can_err_decode(&f, &info));
    assert_int_equal(info.state, CAN_BUS_OFF);

    f = err_frame(CAN_ERR_RESTARTED, 0, 0, 0);
    assert_true(can_err_decode(&f, &info));
    assert_int_equal(info.state, CAN_BUS_ACTIVE);

    f = err_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE, 0, 0);
    assert_true(can_err_decode(&f, &info));
    assert_true(info.state_known);
    assert_int_equal(info.state, CAN_BUS_ACTIVE);

    /* an overflow report says nothing about the error counters' state */
    f = err_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW, 0, 0);
    assert_true(can_err_decode(&f, &info));
    assert_false(info.state_known);
    f = err_frame(CAN_ERR_PROT | CAN_ERR_BUSERROR, 0, 0, 0);
    assert_true(can_err_decode(&f, &info));
    assert_false(info.state_known);
}

static void test_err_decode_refuses_non_error_frames(void **state)
{
    (void)state;
    can_err_info_t info;
    struct can_frame f = err_frame(CAN_ERR_BUSOFF, 0, 0, 0);
    f.can_id &= ~CAN_ERR_FLAG;
    assert_false(can_err_decode(&f, &info));
    f = err_frame(CAN_ERR_BUSOFF, 0, 0, 0);
    f.can_dlc = 7; /* the kernel always sends 8 */
    assert_false(can_err_decode(&f, &info));
}

static void test_state_names(void **state)
{
    (void)state;
    assert_string_equal(can_bus_state_name(CAN_BUS_OFF), "bus-off");
    assert_string_equal(can_bus_state_name(CAN_BUS_PASSIVE), "error-passive");
    assert_string_equal(can_bus_state_name((can_bus_state_t)42), "unknown");
}

static void test_open_bad_names(void **state)
{
    (void)state;
    can_socketcan_t sc;
    can_socketcan_cfg_t cfg;
    can_socketcan_cfg_default(&cfg);
    assert_int_equal(can_socketcan_open(&sc, "a-name-longer-than-ifnamsiz", &cfg), -ENAMETOOLONG);
    assert_int_equal(can_socketcan_open(&sc, "", &cfg), -EINVAL);
    cfg.filter_count = CAN_SOCKETCAN_MAX_FILTERS + 1;
    assert_int_equal(can_socketcan_open(&sc, "vcan0", &cfg), -EINVAL);
    /* no such interface: -ENODEV where there is CAN, -EAFNOSUPPORT where not */
    can_socketcan_cfg_default(&cfg);
    int rc = can_socketcan_open(&sc, "nocan7", &cfg);
    assert_true(rc == -ENODEV || rc == -EAFNOSUPPORT);
}

/* ---- vcan ------------------------------------------------------------------ */
static const char *vcan_name(void)
{
    const char *name = getenv("TENSILE_VCAN");
    return name ? name : "vcan0";
}

/* Open a port on vcan, or skip (or fail, where TENSILE_VCAN promises one). */
static void open_or_skip(can_socketcan_t *sc, const can_socketcan_cfg_t *cfg)
{
    int rc = can_socketcan_open(sc, vcan_name(), cfg);
    if (rc != 0 && getenv("TENSILE_VCAN") == NULL) {
        print_message("no %s here (%s): vcan tests skipped; tests/uml runs them\n", vcan_name(),
                      strerror(-rc));
        skip();
    }
    assert_int_equal(rc, 0);
}

static struct can_frame data_frame(uint32_t id, uint8_t dlc, uint8_t seed)
{
    struct can_frame f;
    memset(&f, 0, sizeof f);
    f.can_id = id;
    f.can_dlc = dlc;
    for (uint8_t i = 0; i < dlc; i++)
        f.data[i] = (uint8_t)(seed * 31U + i * 7U);
    return f;
}

/* Receive one frame within timeout_us (wait + recv, as a node does). */
static can_status_t recv_within(can_port_t *port, struct can_frame *f, uint32_t timeout_us)
{
    can_status_t st = can_recv(port, f);
    if (st != CAN_EMPTY)
        return st;
    if (can_wait(port, timeout_us) != CAN_OK)
        return CAN_EMPTY;
    return can_recv(port, f);
}

#define ECHO_STOP_ID 0x7FFU
#define ECHO_COUNT 200

/* The second process: echo every frame back with id + 0x100 and the bytes
 * inverted, until the stop id; exit 0 only if all came in order. */
static void echo_child(void)
{
    can_socketcan_t sc;
    can_socketcan_cfg_t cfg;
    can_socketcan_cfg_default(&cfg);
    if (can_socketcan_open(&sc, vcan_name(), &cfg) != 0)
        _exit(10);
    /* ready: the parent starts sending once it sees this */
    struct can_frame hello = data_frame(0x700, 1, 0);
    if (can_send(&sc.port, &hello) != CAN_OK)
        _exit(11);
    uint32_t expect = 0;
    for (;;) {
        struct can_frame f;
        if (recv_within(&sc.port, &f, 2000000U) != CAN_OK)
            _exit(12);
        if (f.can_id == ECHO_STOP_ID)
            break;
        struct can_frame want = data_frame(0x100U + expect % 0x100U, (uint8_t)(expect % 9U),
                                           (uint8_t)expect);
        if (f.can_id != want.can_id || f.can_dlc != want.can_dlc || memcmp(f.data, want.data, 8) != 0)
            _exit(13);
        expect++;
        struct can_frame back = f;
        back.can_id += 0x100U;
        for (int i = 0; i < 8; i++)
            back.data[i] = (uint8_t)~back.data[i];
        memset(back.data + back.can_dlc, 0, (size_t)(8 - back.can_dlc));
        if (can_send(&sc.port, &back) != CAN_OK)
            _exit(14);
    }
    can_socketcan_close(&sc);
    _exit(expect == ECHO_COUNT ? 0 : 15);
}

static void test_vcan_two_processes(void **state)
{
    (void)state;
    can_socketcan_t sc;
    can_socketcan_cfg_t cfg;
    can_socketcan_cfg_default(&cfg);
    open_or_skip(&sc, &cfg);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0)
        echo_child();

    struct can_frame f;
    assert_int_equal(recv_within(&sc.port, &f, 5000000U), CAN_OK);
    assert_int_equal(f.can_id, 0x700);
    for (uint32_t i = 0; i < ECHO_COUNT; i++) {
        struct can_frame out = data_frame(0x100U + i % 0x100U, (uint8_t)(i % 9U), (uint8_t)i);
        assert_int_equal(can_send(&sc.port, &out), CAN_OK);
        /* the echo, never our own frame back (CAN_RAW_RECV_OWN_MSGS is off) */
        assert_int_equal(recv_within(&sc.port, &f, 2000000U), CAN_OK);
        assert_int_equal(f.can_id, out.can_id + 0x100U);
        assert_int_equal(f.can_dlc, out.can_dlc);
        for (uint8_t b = 0; b < out.can_dlc; b++)
            assert_int_equal(f.data[b], (uint8_t)~out.data[b]);
    }
    struct can_frame stop = data_frame(ECHO_STOP_ID, 0, 0);
    assert_int_equal(can_send(&sc.port, &stop), CAN_OK);
    int status = -1;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
    assert_int_equal(sc.port.stats.tx_frames, ECHO_COUNT + 1);
    assert_int_equal(sc.port.stats.rx_frames, ECHO_COUNT + 1);
    assert_int_equal(sc.port.stats.rx_overruns, 0);
    /* nothing else is waiting: not even our own stop frame */
    assert_int_equal(can_recv(&sc.port, &f), CAN_EMPTY);
    can_socketcan_close(&sc);
}

static void test_vcan_filters_and_bad_frames(void **state)
{
    (void)state;
    can_socketcan_t tx, rx;
    can_socketcan_cfg_t cfg;
    can_socketcan_cfg_default(&cfg);
    open_or_skip(&tx, &cfg);
    cfg.filters[0] = (can_socketcan_filter_t){ .id = 0x182, .mask = CAN_SFF_MASK | CAN_EFF_FLAG };
    cfg.filters[1] = (can_socketcan_filter_t){ .id = 0x700, .mask = 0x780 }; /* 0x700..0x77F */
    cfg.filter_count = 2;
    open_or_skip(&rx, &cfg);

    const uint32_t ids[] = { 0x080, 0x182, 0x181, 0x702, 0x182, 0x7FF, 0x281, 0x77F };
    for (size_t i = 0; i < sizeof ids / sizeof ids[0]; i++) {
        struct can_frame f = data_frame(ids[i], 8, (uint8_t)i);
        assert_int_equal(can_send(&tx.port, &f), CAN_OK);
    }
    /* refused before the kernel sees them */
    struct can_frame bad = data_frame(0x182, 8, 0);
    bad.can_dlc = 9;
    assert_int_equal(can_send(&tx.port, &bad), CAN_EINVAL);
    bad = data_frame(0x800, 8, 0); /* 11-bit id out of range */
    assert_int_equal(can_send(&tx.port, &bad), CAN_EINVAL);
    assert_int_equal(tx.port.stats.tx_rejected, 2);

    const uint32_t want[] = { 0x182, 0x702, 0x182, 0x77F };
    for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
        struct can_frame f;
        assert_int_equal(recv_within(&rx.port, &f, 1000000U), CAN_OK);
        assert_int_equal(f.can_id, want[i]);
    }
    struct can_frame f;
    assert_int_equal(recv_within(&rx.port, &f, 20000U), CAN_EMPTY);
    can_socketcan_close(&tx);
    can_socketcan_close(&rx);
}

static void test_vcan_wait_times_out(void **state)
{
    (void)state;
    can_socketcan_t sc;
    can_socketcan_cfg_t cfg;
    can_socketcan_cfg_default(&cfg);
    open_or_skip(&sc, &cfg);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    assert_int_equal(can_wait(&sc.port, 30000U), CAN_EMPTY);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    /* a bound, not a timing: the wait must not return early */
    int64_t waited_us = (int64_t)(t1.tv_sec - t0.tv_sec) * 1000000 + (t1.tv_nsec - t0.tv_nsec) / 1000;
    assert_true(waited_us >= 30000);
    struct can_frame f;
    assert_int_equal(can_recv(&sc.port, &f), CAN_EMPTY);
    can_socketcan_close(&sc);
}

/* Error frames reach the node as a bus state, delivered or not. vcan has no
 * controller of its own, so a second socket plays the driver that reports. */
static void test_vcan_error_frames_report_bus_state(void **state)
{
    (void)state;
    can_socketcan_t drv, node, raw;
    can_socketcan_cfg_t cfg;
    can_socketcan_cfg_default(&cfg);
    open_or_skip(&drv, &cfg);
    open_or_skip(&node, &cfg);
    cfg.deliver_error_frames = true;
    open_or_skip(&raw, &cfg);

    struct can_frame seq[] = {
        err_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING, 97, 0),
        err_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE, 128, 0),
        err_frame(CAN_ERR_BUSOFF, 0, 255, 0),
        err_frame(CAN_ERR_RESTARTED, 0, 0, 0),
    };
    const can_bus_state_t want[] = { CAN_BUS_WARNING, CAN_BUS_PASSIVE, CAN_BUS_OFF, CAN_BUS_ACTIVE };
    struct can_frame data = data_frame(0x182, 8, 1);
    for (size_t i = 0; i < sizeof seq / sizeof seq[0]; i++) {
        assert_int_equal(can_send(&drv.port, &seq[i]), CAN_OK);
        assert_int_equal(can_send(&drv.port, &data), CAN_OK);
        /* the node gets only the data frame; the error frame became its state */
        struct can_frame f;
        assert_int_equal(recv_within(&node.port, &f, 1000000U), CAN_OK);
        assert_int_equal(f.can_id, 0x182);
        assert_int_equal(can_socketcan_bus_state(&node), want[i]);
        /* the other port asked for error frames as well */
        assert_int_equal(recv_within(&raw.port, &f, 1000000U), CAN_OK);
        assert_true(f.can_id & CAN_ERR_FLAG);
        assert_int_equal(can_socketcan_bus_state(&raw), want[i]);
        assert_int_equal(recv_within(&raw.port, &f, 1000000U), CAN_OK);
        assert_int_equal(f.can_id, 0x182);
    }
    assert_int_equal(node.stats.error_frames, 4);
    assert_int_equal(node.stats.passive, 1);
    assert_int_equal(node.stats.bus_off, 1);
    assert_int_equal(node.stats.restarted, 1);
    assert_int_equal(node.last_error.tx_errors, 0);
    assert_int_equal(node.port.stats.rx_frames, 4); /* error frames are not data */
    can_socketcan_close(&drv);
    can_socketcan_close(&node);
    can_socketcan_close(&raw);
}

/* Frames the kernel had to drop (receiver too slow) are counted, not lost
 * silently: received + overruns = sent. */
static void test_vcan_kernel_drops_are_counted(void **state)
{
    (void)state;
    can_socketcan_t tx, rx;
    can_socketcan_cfg_t cfg;
    can_socketcan_cfg_default(&cfg);
    open_or_skip(&tx, &cfg);
    open_or_skip(&rx, &cfg);
    int small = 4096; /* the kernel doubles it and keeps a minimum: a few dozen frames */
    assert_int_equal(setsockopt(rx.fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small), 0);
    const uint32_t sent = 2000;
    uint32_t refused = 0;
    for (uint32_t i = 0; i < sent; i++) {
        struct can_frame f = data_frame(0x281, 8, (uint8_t)i);
        can_status_t st = can_send(&tx.port, &f);
        assert_true(st == CAN_OK || st == CAN_FULL);
        refused += st == CAN_FULL;
    }
    struct can_frame f;
    while (recv_within(&rx.port, &f, 20000U) == CAN_OK)
        ;
    /* The drop counter only reaches us with a frame: send one more. */
    struct can_frame last = data_frame(0x281, 8, 0);
    assert_int_equal(can_send(&tx.port, &last), CAN_OK);
    assert_int_equal(recv_within(&rx.port, &f, 1000000U), CAN_OK);
    print_message("vcan: %u sent, %u refused by the sender, %u received, %u dropped by the kernel\n",
                  sent + 1, refused, rx.port.stats.rx_frames, rx.port.stats.rx_overruns);
    assert_true(rx.port.stats.rx_overruns > 0);
    assert_int_equal(rx.port.stats.rx_frames + rx.port.stats.rx_overruns + refused, sent + 1);
    can_socketcan_close(&tx);
    can_socketcan_close(&rx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_err_decode_states),
        cmocka_unit_test(test_err_decode_refuses_non_error_frames),
        cmocka_unit_test(test_state_names),
        cmocka_unit_test(test_open_bad_names),
        cmocka_unit_test(test_vcan_two_processes),
        cmocka_unit_test(test_vcan_filters_and_bad_frames),
        cmocka_unit_test(test_vcan_wait_times_out),
        cmocka_unit_test(test_vcan_error_frames_report_bus_state),
        cmocka_unit_test(test_vcan_kernel_drops_are_counted),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
