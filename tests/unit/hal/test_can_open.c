/* test_can_open.c - bus names: what each one parses to, what is refused, and
 * that every backend opens behind the one can_port_t. */
#define _GNU_SOURCE             /* unshare, CLONE_NEWNET */
#include <errno.h>              /* EAFNOSUPPORT, ENODEV */
#include <net/if.h>             /* struct ifreq, IFF_UP, IFF_MULTICAST */
#include <sched.h>              /* unshare */
#include <setjmp.h>             /* jmp_buf, for cmocka */
#include <stdarg.h>             /* va_list, for cmocka */
#include <stddef.h>             /* size_t, for cmocka */
#include <string.h>             /* strcpy, memset */
#include <sys/ioctl.h>          /* SIOCGIFFLAGS, SIOCSIFFLAGS */
#include <sys/socket.h>         /* socket */
#include <unistd.h>             /* close */
#include <cmocka.h>             /* the test framework */
#include "hal/can_open.h"       /* the unit under test */

static void test_parse_good_names(void **state)
{
    (void)state;
    can_bus_spec_t s;
    assert_int_equal(can_bus_parse("mem", &s), CAN_OPEN_OK);
    assert_int_equal(s.kind, CAN_LINK_MEM);

    assert_int_equal(can_bus_parse("socketcan:vcan0", &s), CAN_OPEN_OK);
    assert_int_equal(s.kind, CAN_LINK_SOCKETCAN);
    assert_string_equal(s.ifname, "vcan0");

    assert_int_equal(can_bus_parse("udp", &s), CAN_OPEN_OK);
    assert_int_equal(s.kind, CAN_LINK_UDP);
    assert_string_equal(s.group, "239.74.163.2");
    assert_int_equal(s.port, 43113);
    assert_string_equal(s.ifname, "");

    assert_int_equal(can_bus_parse("udp6", &s), CAN_OPEN_OK);
    assert_string_equal(s.group, "ff15:7079:7468:6f6e:6465:6d6f:6d63:6173");

    assert_int_equal(can_bus_parse("udp:239.1.2.3", &s), CAN_OPEN_OK);
    assert_string_equal(s.group, "239.1.2.3");
    assert_int_equal(s.port, 43113);

    assert_int_equal(can_bus_parse("udp:224.0.0.251:5353", &s), CAN_OPEN_OK);
    assert_string_equal(s.group, "224.0.0.251");
    assert_int_equal(s.port, 5353);

    assert_int_equal(can_bus_parse("udp:ff15::1", &s), CAN_OPEN_OK);
    assert_string_equal(s.group, "ff15::1");
    assert_int_equal(s.port, 43113);

    assert_int_equal(can_bus_parse("udp:[ff15::1]:1", &s), CAN_OPEN_OK);
    assert_string_equal(s.group, "ff15::1");
    assert_int_equal(s.port, 1);

    assert_int_equal(can_bus_parse("udp:[ff02::2]", &s), CAN_OPEN_OK);
    assert_string_equal(s.group, "ff02::2");

    assert_int_equal(can_bus_parse("udp:239.9.9.9:65535%eth0", &s), CAN_OPEN_OK);
    assert_string_equal(s.group, "239.9.9.9");
    assert_int_equal(s.port, 65535);
    assert_string_equal(s.ifname, "eth0");

    assert_int_equal(can_bus_parse("udp6%tnsl0", &s), CAN_OPEN_OK);
    assert_string_equal(s.ifname, "tnsl0");
}

static void test_parse_refuses_bad_names(void **state)
{
    (void)state;
    static const char *const bad[] = {
        "", "MEM", "mem:", "memory", "socketcan", "socketcan:", "socketcan:vcan0 ",
        "socketcan:a-name-far-too-long", "socketcan:eth/0",
        "udp:", "udp4", "udp:10.0.0.1", "udp:127.0.0.1:43113", "udp:239.1.2.3:",
        "udp:239.1.2.3:0", "udp:239.1.2.3:65536", "udp:239.1.2.3:+5", "udp:239.1.2.3:12a",
        "udp:239.1.2.3:1:2", "udp:2001:db8::1", "udp:[ff15::1", "udp:[ff15::1]x",
        "udp:[ff15::1]:", "udp:[239.1.2.3]:99999", "udp%", "udp%eth 0", "udp:host.example",
        "tcp:1.2.3.4", "socketcan:vcan0%x",
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        can_bus_spec_t s;
        if (can_bus_parse(bad[i], &s) != CAN_OPEN_E_NAME)
            fail_msg("accepted a bad bus name: \"%s\"", bad[i]);
    }
    can_bus_spec_t s;
    assert_int_equal(can_bus_parse(NULL, &s), CAN_OPEN_E_NAME);
}

static void test_open_mem(void **state)
{
    (void)state;
    can_mem_bus_t bus;
    can_mem_bus_init(&bus);
    can_link_t a, b;
    assert_int_equal(can_open(&a, "mem", &bus, "a"), CAN_OPEN_OK);
    assert_int_equal(can_open(&b, "mem", &bus, "b"), CAN_OPEN_OK);
    struct can_frame f = { .can_id = 0x123, .can_dlc = 1, .data = { 7 } }, g;
    assert_int_equal(can_send(a.port, &f), CAN_OK);
    assert_int_equal(can_wait(b.port, 1000), CAN_OK); /* no wait op: at once */
    assert_int_equal(can_recv(b.port, &g), CAN_OK);
    assert_int_equal(g.data[0], 7);
    assert_int_equal(can_link_bus_state(&a), CAN_BUS_ACTIVE);
    can_close(&a);
    can_close(&b);
    assert_null(a.port);

    can_link_t l;
    assert_int_equal(can_open(&l, "mem", NULL, "x"), CAN_OPEN_E_NO_BUS);
    for (int i = 2; i < CAN_MEM_MAX_PORTS; i++)
        assert_int_equal(can_open(&l, "mem", &bus, "fill"), CAN_OPEN_OK);
    assert_int_equal(can_open(&l, "mem", &bus, "one too many"), CAN_OPEN_E_FULL);
    assert_int_equal(can_open(&l, "nonsense", &bus, "x"), CAN_OPEN_E_NAME);
    assert_null(l.port);
    assert_string_not_equal(can_open_status_name(CAN_OPEN_E_NAME), "unknown");
}

static void test_open_socketcan_reports_errno(void **state)
{
    (void)state;
    can_link_t l;
    can_open_status_t st = can_open(&l, "socketcan:nocan9", NULL, NULL);
    assert_int_equal(st, CAN_OPEN_E_SYS);
    /* ENODEV where the kernel has CAN, EAFNOSUPPORT where it has none */
    assert_true(l.sys_errno == ENODEV || l.sys_errno == EAFNOSUPPORT);
    assert_null(l.port);
    can_close(&l); /* harmless on a link that never opened */
}

/* UDP for real: only in a private network namespace of this process. */
static void test_open_udp_in_private_netns(void **state)
{
    (void)state;
    if (unshare(CLONE_NEWNET) != 0) {
        print_message("no private network namespace (needs root): skipped\n");
        skip();
    }
    int fd = socket(AF_INET, SOCK_DGRAM, 0);
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    strcpy(ifr.ifr_name, "lo");
    assert_int_equal(ioctl(fd, SIOCGIFFLAGS, &ifr), 0);
    ifr.ifr_flags |= IFF_UP | IFF_MULTICAST;
    assert_int_equal(ioctl(fd, SIOCSIFFLAGS, &ifr), 0);
    close(fd);

    can_link_t a, b;
    assert_int_equal(can_open(&a, "udp:239.74.163.9:40000", NULL, NULL), CAN_OPEN_OK);
    assert_int_equal(can_open(&b, "udp:239.74.163.9:40000%lo", NULL, NULL), CAN_OPEN_OK);
    assert_string_equal(a.port->name, "udp:239.74.163.9:40000");
    struct can_frame f = { .can_id = 0x281, .can_dlc = 2, .data = { 1, 2 } }, g;
    assert_int_equal(can_send(a.port, &f), CAN_OK);
    assert_int_equal(can_wait(b.port, 1000000U), CAN_OK);
    assert_int_equal(can_recv(b.port, &g), CAN_OK);
    assert_int_equal(g.can_id, 0x281);
    assert_int_equal(can_link_bus_state(&b), CAN_BUS_ACTIVE);
    can_close(&a);
    can_close(&b);
    can_link_t l;
    assert_int_equal(can_open(&l, "udp%nosuch0", NULL, NULL), CAN_OPEN_E_SYS);
    assert_int_equal(l.sys_errno, ENODEV);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse_good_names),
        cmocka_unit_test(test_parse_refuses_bad_names),
        cmocka_unit_test(test_open_mem),
        cmocka_unit_test(test_open_socketcan_reports_errno),
        cmocka_unit_test(test_open_udp_in_private_netns),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
