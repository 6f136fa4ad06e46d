/* test_can_udp_python.c - the UDP port against python-can itself, both ways.
 *
 * python-can's own udp_multicast (Debian's python3-can, tests/interop/udp_peer.py)
 * is the independent peer: it packs frames that must equal ours byte for byte,
 * and it answers frames that we send, over IPv4 and over python-can's default
 * IPv6 group. All of it in a private network namespace that this process makes
 * for itself (unshare + tests/interop/netns_setup.sh): nothing leaves the
 * machine. Skips where python3-can or a namespace is not to be had.
 * Run from the repository root (as make test does). */
#define _GNU_SOURCE             /* unshare, CLONE_NEWNET */
#include <errno.h>              /* errno */
#include <sched.h>              /* unshare */
#include <setjmp.h>             /* jmp_buf, for cmocka */
#include <stdarg.h>             /* va_list, for cmocka */
#include <stddef.h>             /* size_t, for cmocka */
#include <stdint.h>             /* uint8_t */
#include <stdio.h>              /* popen, fgets, snprintf */
#include <stdlib.h>             /* getenv, system */
#include <string.h>             /* memset, strlen */
#include <sys/wait.h>           /* waitpid */
#include <unistd.h>             /* fork, execl */
#include <cmocka.h>             /* the test framework */
#include "hal/can_udp.h"        /* the unit under test */

#define PEER "tests/interop/udp_peer.py"
#define READY_ID 0x7F0U

static const char *python;
static const char *why_skipped; /* NULL when the peer can run */

static void need_peer(void)
{
    if (why_skipped != NULL) {
        print_message("%s: skipped\n", why_skipped);
        skip();
    }
}

static struct can_frame frame_of(uint32_t id, uint8_t dlc, uint8_t seed)
{
    struct can_frame f;
    memset(&f, 0, sizeof f);
    f.can_id = id;
    f.can_dlc = dlc;
    for (uint8_t i = 0; i < dlc && !(id & CAN_RTR_FLAG); i++)
        f.data[i] = (uint8_t)(seed * 13U + i);
    return f;
}

/* Our bytes for a frame equal python-can's pack_message() for the same frame. */
static void test_pack_equals_python_can(void **state)
{
    (void)state;
    need_peer();
    const struct can_frame frames[] = {
        frame_of(0x182, 8, 1), frame_of(0x080, 1, 2), frame_of(0x000, 2, 3), frame_of(0x7FF, 0, 0),
        frame_of(CAN_EFF_FLAG | 0x1FFFFFFF, 8, 4), frame_of(CAN_EFF_FLAG | 0x12, 3, 5),
        frame_of(CAN_RTR_FLAG | 0x701, 1, 0), frame_of(CAN_ERR_FLAG | 0x44, 8, 6),
    };
    const double ts[] = { 0.0, 1.5, 1799999999.123456, 1e-9, 42.0, 3.25, 7.0, 8.5 };
    char in_path[] = "/tmp/tensile-udp-pack.XXXXXX";
    int fd = mkstemp(in_path);
    assert_true(fd >= 0);
    FILE *in = fdopen(fd, "w");
    for (size_t i = 0; i < sizeof frames / sizeof frames[0]; i++) {
        const struct can_frame *f = &frames[i];
        bool ext = f->can_id & CAN_EFF_FLAG, rtr = f->can_id & CAN_RTR_FLAG, err = f->can_id & CAN_ERR_FLAG;
        uint32_t id = f->can_id & (err ? CAN_ERR_MASK : ext ? CAN_EFF_MASK : CAN_SFF_MASK);
        char hex[17] = "-";
        for (uint8_t b = 0; b < f->can_dlc && !rtr; b++)
            snprintf(hex + 2 * b, 3, "%02x", f->data[b]);
        fprintf(in, "%x %d %d %d %u %s %.17g\n", id, ext, rtr, err, f->can_dlc, hex, ts[i]);
    }
    fclose(in);
    char cmd[512];
    snprintf(cmd, sizeof cmd, "%s %s pack < %s", python, PEER, in_path);
    FILE *out = popen(cmd, "r");
    assert_non_null(out);
    for (size_t i = 0; i < sizeof frames / sizeof frames[0]; i++) {
        char line[1024];
        assert_non_null(fgets(line, sizeof line, out));
        uint8_t ours[256];
        size_t n = can_udp_encode(&frames[i], ts[i], ours, sizeof ours);
        assert_true(n > 0);
        char hex[2 * sizeof ours + 2];
        for (size_t b = 0; b < n; b++)
            snprintf(hex + 2 * b, 3, "%02x", ours[b]);
        line[strcspn(line, "\n")] = '\0';
        assert_string_equal(hex, line);
    }
    assert_int_equal(pclose(out), 0);
    unlink(in_path);
}

static pid_t start_echo_peer(const char *group, int count)
{
    char n[16];
    snprintf(n, sizeof n, "%d", count);
    pid_t pid = fork();
    if (pid == 0) {
        execl(python, python, PEER, "echo", group, n, (char *)NULL);
        _exit(127);
    }
    return pid;
}

static can_status_t recv_within(can_port_t *port, struct can_frame *f, uint32_t timeout_us)
{
    can_status_t st = can_recv(port, f);
    if (st != CAN_EMPTY)
        return st;
    if (can_wait(port, timeout_us) != CAN_OK)
        return CAN_EMPTY;
    return can_recv(port, f);
}

/* python-can answers what we send, and we read what python-can sends. */
static void echo_round(const char *group)
{
    enum { COUNT = 60 };
    can_udp_t udp;
    can_udp_cfg_t cfg;
    can_udp_cfg_default(&cfg);
    cfg.group = group;
    int rc = can_udp_open(&udp, &cfg);
    if (rc != 0)
        print_message("can_udp_open(%s): %s\n", group, strerror(-rc));
    assert_int_equal(rc, 0);
    pid_t pid = start_echo_peer(group, COUNT);
    assert_true(pid > 0);

    struct can_frame f;
    do { /* python-can's hello: it has joined the group */
        assert_int_equal(recv_within(&udp.port, &f, 10000000U), CAN_OK);
    } while (f.can_id != READY_ID);
    for (uint32_t i = 0; i < COUNT; i++) {
        struct can_frame out;
        if (i % 5 == 3)
            out = frame_of(CAN_EFF_FLAG | (0x18DA00U + i), (uint8_t)(i % 9U), (uint8_t)i);
        else if (i % 7 == 6)
            out = frame_of(CAN_RTR_FLAG | (0x100U + i), (uint8_t)(i % 9U), 0);
        else
            out = frame_of(0x100U + i, (uint8_t)(i % 9U), (uint8_t)i);
        assert_int_equal(can_send(&udp.port, &out), CAN_OK);
        do { /* late hellos may still be on their way */
            assert_int_equal(recv_within(&udp.port, &f, 5000000U), CAN_OK);
        } while (f.can_id == READY_ID);
        bool ext = out.can_id & CAN_EFF_FLAG;
        assert_int_equal(f.can_id, out.can_id + (ext ? 0x10000000U : 0x400U));
        assert_int_equal(f.can_dlc, out.can_dlc);
        if (!(out.can_id & CAN_RTR_FLAG))
            for (uint8_t b = 0; b < out.can_dlc; b++)
                assert_int_equal(f.data[b], (uint8_t)~out.data[b]);
    }
    int status = -1;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
    print_message("%s: %u frames each way, %u own dropped, %u malformed\n", udp.port.name, COUNT,
                  udp.stats.own, udp.port.stats.rx_malformed);
    assert_int_equal(udp.stats.own, COUNT);
    assert_int_equal(udp.port.stats.rx_malformed, 0);
    can_udp_close(&udp);
}

static void test_echo_ipv4(void **state)
{
    (void)state;
    need_peer();
    echo_round(CAN_UDP_GROUP_V4);
}

static void test_echo_ipv6_default_group(void **state)
{
    (void)state;
    need_peer();
    echo_round(CAN_UDP_GROUP_V6);
}

int main(void)
{
    python = getenv("TENSILE_PYTHON") ? getenv("TENSILE_PYTHON") : "/usr/bin/python3";
    char cmd[512];
    snprintf(cmd, sizeof cmd, "%s -c 'import can, msgpack' 2>/dev/null", python);
    if (access(PEER, R_OK) != 0)
        why_skipped = "run from the repository root: " PEER " not found";
    else if (system(cmd) != 0)
        why_skipped = "python3-can or python3-msgpack missing (apt-get install python3-can python3-msgpack)";
    else if (unshare(CLONE_NEWNET) != 0)
        why_skipped = "no private network namespace (unshare(CLONE_NEWNET) needs root)";
    else if (system("sh tests/interop/netns_setup.sh") != 0)
        why_skipped = "tests/interop/netns_setup.sh failed";
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pack_equals_python_can),
        cmocka_unit_test(test_echo_ipv4),
        cmocka_unit_test(test_echo_ipv6_default_group),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
