/* test_can_udp.c - the python-can compatible UDP port: its codec against the
 * msgpack spec, every kind of bad datagram, and real multicast between ports
 * and processes inside a private network namespace.
 *
 * The socket tests first move this process into a network namespace of its
 * own (unshare(CLONE_NEWNET), lo up with multicast): no datagram can leave
 * the machine. Where that is not permitted (not root) they skip.
 * tests/interop/ has the python-can peer and the IPv6 group. */
#define _GNU_SOURCE             /* unshare, CLONE_NEWNET */
#include <arpa/inet.h>          /* inet_pton, htons */
#include <errno.h>              /* errno */
#include <math.h>               /* NAN */
#include <msgpack.h>            /* a second packer, to build bad datagrams */
#include <net/if.h>             /* struct ifreq, IFF_UP, IFF_MULTICAST */
#include <sched.h>              /* unshare */
#include <setjmp.h>             /* jmp_buf, for cmocka */
#include <stdarg.h>             /* va_list, for cmocka */
#include <stddef.h>             /* size_t, for cmocka */
#include <stdint.h>             /* uint8_t */
#include <stdlib.h>             /* _exit */
#include <string.h>             /* memcmp, memset */
#include <sys/ioctl.h>          /* SIOCGIFFLAGS, SIOCSIFFLAGS */
#include <sys/socket.h>         /* socket, sendto */
#include <sys/wait.h>           /* waitpid */
#include <unistd.h>             /* fork, close */
#include <cmocka.h>             /* the test framework */
#include "hal/can_udp.h"        /* the unit under test */

static bool in_private_netns;
static msgpack_zone zone;

static struct can_frame frame_of(uint32_t id, uint8_t dlc, uint8_t seed)
{
    struct can_frame f;
    memset(&f, 0, sizeof f);
    f.can_id = id;
    f.can_dlc = dlc;
    for (uint8_t i = 0; i < dlc && !(id & CAN_RTR_FLAG); i++)
        f.data[i] = (uint8_t)(seed + i * 29U);
    return f;
}

static void assert_same_frame(const struct can_frame *a, const struct can_frame *b)
{
    assert_int_equal(a->can_id, b->can_id);
    assert_int_equal(a->can_dlc, b->can_dlc);
    assert_memory_equal(a->data, b->data, 8);
}

/* ---- the codec --------------------------------------------------------------- */
/* One frame, written out by hand from the msgpack spec: what python-can's
 * pack_message() gives for Message(timestamp=1.5, arbitration_id=0x182,
 * data=[0xde, 0xad], is_extended_id=False). */
static void test_encode_matches_the_spec_bytes(void **state)
{
    (void)state;
    static const uint8_t want[] = {
        0x8b,                                                       /* fixmap, 11 pairs */
        0xa9, 't', 'i', 'm', 'e', 's', 't', 'a', 'm', 'p',
        0xcb, 0x3f, 0xf8, 0, 0, 0, 0, 0, 0,                         /* float64 1.5 */
        0xae, 'a', 'r', 'b', 'i', 't', 'r', 'a', 't', 'i', 'o', 'n', '_', 'i', 'd',
        0xcd, 0x01, 0x82,                                           /* uint16 0x182 */
        0xae, 'i', 's', '_', 'e', 'x', 't', 'e', 'n', 'd', 'e', 'd', '_', 'i', 'd', 0xc2,
        0xaf, 'i', 's', '_', 'r', 'e', 'm', 'o', 't', 'e', '_', 'f', 'r', 'a', 'm', 'e', 0xc2,
        0xae, 'i', 's', '_', 'e', 'r', 'r', 'o', 'r', '_', 'f', 'r', 'a', 'm', 'e', 0xc2,
        0xa7, 'c', 'h', 'a', 'n', 'n', 'e', 'l', 0xc0,              /* nil */
        0xa3, 'd', 'l', 'c', 0x02,                                  /* positive fixint */
        0xa4, 'd', 'a', 't', 'a', 0xc4, 0x02, 0xde, 0xad,           /* bin8 */
        0xa5, 'i', 's', '_', 'f', 'd', 0xc2,
        0xae, 'b', 'i', 't', 'r', 'a', 't', 'e', '_', 's', 'w', 'i', 't', 'c', 'h', 0xc2,
        0xb5, 'e', 'r', 'r', 'o', 'r', '_', 's', 't', 'a', 't', 'e', '_',
        'i', 'n', 'd', 'i', 'c', 'a', 't', 'o', 'r', 0xc2,
    };
    struct can_frame f = frame_of(0x182, 2, 0);
    f.data[0] = 0xde;
    f.data[1] = 0xad;
    uint8_t buf[256];
    size_t n = can_udp_encode(&f, 1.5, buf, sizeof buf);
    assert_int_equal(n, sizeof want);
    assert_memory_equal(buf, want, sizeof want);
    /* and it does not fit a buffer one byte short */
    assert_int_equal(can_udp_encode(&f, 1.5, buf, sizeof want - 1), 0);
}

static void test_roundtrip_every_kind_of_frame(void **state)
{
    (void)state;
    const struct can_frame frames[] = {
        frame_of(0x000, 2, 1),
        frame_of(0x080, 0, 0),
        frame_of(0x7FF, 8, 3),
        frame_of(CAN_EFF_FLAG | 0x1FFFFFFF, 8, 4),
        frame_of(CAN_EFF_FLAG | 0x800, 5, 5),
        frame_of(CAN_RTR_FLAG | 0x701, 1, 0), /* remote: a dlc, no data */
        frame_of(CAN_EFF_FLAG | CAN_RTR_FLAG | 0x12345, 8, 0),
        frame_of(CAN_ERR_FLAG | 0x40, 8, 9), /* bus-off error frame */
    };
    for (size_t i = 0; i < sizeof frames / sizeof frames[0]; i++) {
        uint8_t buf[256];
        double ts = 1700000000.0 + (double)i * 0.001;
        size_t n = can_udp_encode(&frames[i], ts, buf, sizeof buf);
        assert_true(n > 0);
        struct can_frame back;
        double ts_back = -1;
        assert_int_equal(can_udp_decode(&zone, buf, n, &back, &ts_back), CAN_UDP_OK);
        assert_same_frame(&back, &frames[i]);
        assert_true(ts_back == ts); /* a float64 carries it exactly */
    }
}

static void test_encode_refuses_malformed_frames(void **state)
{
    (void)state;
    uint8_t buf[256];
    struct can_frame f = frame_of(0x800, 1, 0);
    assert_int_equal(can_udp_encode(&f, 0.0, buf, sizeof buf), 0);
    f = frame_of(0x123, 8, 0);
    f.can_dlc = 9;
    assert_int_equal(can_udp_encode(&f, 0.0, buf, sizeof buf), 0);
    f = frame_of(CAN_RTR_FLAG | CAN_ERR_FLAG | 0x1, 0, 0);
    assert_int_equal(can_udp_encode(&f, 0.0, buf, sizeof buf), 0);
}

/* ---- bad datagrams ---------------------------------------------------------- */
/* A datagram built key by key, so that each test can break one thing. */
typedef enum { V_NIL, V_BOOL, V_UINT, V_INT, V_DOUBLE, V_STR, V_BIN } vkind_t;
typedef struct {
    const char *key;
    vkind_t kind;
    int64_t i;
    double d;
    const char *bytes;
    size_t len;
} kv_t;

static size_t build(const kv_t *kv, size_t count, uint8_t *out, size_t cap)
{
    msgpack_sbuffer sb;
    msgpack_sbuffer_init(&sb);
    msgpack_packer pk;
    msgpack_packer_init(&pk, &sb, msgpack_sbuffer_write);
    msgpack_pack_map(&pk, count);
    for (size_t i = 0; i < count; i++) {
        msgpack_pack_str_with_body(&pk, kv[i].key, strlen(kv[i].key));
        switch (kv[i].kind) {
        case V_NIL: msgpack_pack_nil(&pk); break;
        case V_BOOL: kv[i].i ? msgpack_pack_true(&pk) : msgpack_pack_false(&pk); break;
        case V_UINT: msgpack_pack_uint64(&pk, (uint64_t)kv[i].i); break;
        case V_INT: msgpack_pack_int64(&pk, kv[i].i); break;
        case V_DOUBLE: msgpack_pack_double(&pk, kv[i].d); break;
        case V_STR: msgpack_pack_str_with_body(&pk, kv[i].bytes, kv[i].len); break;
        case V_BIN: msgpack_pack_bin_with_body(&pk, kv[i].bytes, kv[i].len); break;
        }
    }
    assert_true(sb.size <= cap);
    memcpy(out, sb.data, sb.size);
    size_t n = sb.size;
    msgpack_sbuffer_destroy(&sb);
    return n;
}

/* python-can's 11 keys for a good 3-byte frame 0x123. */
static void good_kv(kv_t kv[11])
{
    const kv_t good[11] = {
        { "timestamp", V_DOUBLE, 0, 12.25, NULL, 0 },
        { "arbitration_id", V_UINT, 0x123, 0, NULL, 0 },
        { "is_extended_id", V_BOOL, 0, 0, NULL, 0 },
        { "is_remote_frame", V_BOOL, 0, 0, NULL, 0 },
        { "is_error_frame", V_BOOL, 0, 0, NULL, 0 },
        { "channel", V_STR, 0, 0, "vcan0", 5 },
        { "dlc", V_UINT, 3, 0, NULL, 0 },
        { "data", V_BIN, 0, 0, "\x01\x02\x03", 3 },
        { "is_fd", V_BOOL, 0, 0, NULL, 0 },
        { "bitrate_switch", V_BOOL, 0, 0, NULL, 0 },
        { "error_state_indicator", V_BOOL, 0, 0, NULL, 0 },
    };
    memcpy(kv, good, sizeof good);
}

static can_udp_err_t decode_kv(const kv_t *kv, size_t count)
{
    uint8_t buf[1024];
    size_t n = build(kv, count, buf, sizeof buf);
    struct can_frame f;
    double ts;
    return can_udp_decode(&zone, buf, n, &f, &ts);
}

static void test_decode_good_and_key_order_free(void **state)
{
    (void)state;
    kv_t kv[11];
    good_kv(kv);
    uint8_t buf[1024];
    size_t n = build(kv, 11, buf, sizeof buf);
    struct can_frame f;
    double ts;
    assert_int_equal(can_udp_decode(&zone, buf, n, &f, &ts), CAN_UDP_OK);
    assert_int_equal(f.can_id, 0x123);
    assert_int_equal(f.can_dlc, 3);
    assert_int_equal(f.data[2], 3);
    assert_true(ts == 12.25);
    /* a map is a map: the keys in another order mean the same frame */
    kv_t rev[11];
    for (int i = 0; i < 11; i++)
        rev[i] = kv[10 - i];
    assert_int_equal(decode_kv(rev, 11), CAN_UDP_OK);
    /* an integer timestamp and an integer channel are what Message() accepts */
    kv[0] = (kv_t){ "timestamp", V_UINT, 7, 0, NULL, 0 };
    kv[5] = (kv_t){ "channel", V_INT, -1, 0, NULL, 0 };
    assert_int_equal(decode_kv(kv, 11), CAN_UDP_OK);
}

static void test_decode_refuses_bad_keys(void **state)
{
    (void)state;
    kv_t kv[12];
    good_kv(kv);
    assert_int_equal(decode_kv(kv, 10), CAN_UDP_E_KEY); /* error_state_indicator missing */
    kv[11] = (kv_t){ "is_rx", V_BOOL, 1, 0, NULL, 0 };
    assert_int_equal(decode_kv(kv, 12), CAN_UDP_E_KEY); /* one too many */
    good_kv(kv);
    kv[3].key = "is_remote";
    assert_int_equal(decode_kv(kv, 11), CAN_UDP_E_KEY); /* unknown */
    good_kv(kv);
    kv[3].key = "dlc";
    assert_int_equal(decode_kv(kv, 11), CAN_UDP_E_KEY); /* repeated, one missing */
}

static void test_decode_refuses_bad_types(void **state)
{
    (void)state;
    kv_t kv[11];
    const struct { int index; kv_t value; } cases[] = {
        { 7, { "data", V_STR, 0, 0, "\x01\x02\x03", 3 } },   /* str, not bin */
        { 6, { "dlc", V_STR, 0, 0, "3", 1 } },
        { 6, { "dlc", V_INT, -3, 0, NULL, 0 } },
        { 1, { "arbitration_id", V_INT, -1, 0, NULL, 0 } },
        { 1, { "arbitration_id", V_DOUBLE, 0, 291.0, NULL, 0 } },
        { 2, { "is_extended_id", V_UINT, 0, 0, NULL, 0 } },  /* 0, not false */
        { 0, { "timestamp", V_STR, 0, 0, "now", 3 } },
        { 5, { "channel", V_BIN, 0, 0, "x", 1 } },
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        good_kv(kv);
        kv[cases[i].index] = cases[i].value;
        assert_int_equal(decode_kv(kv, 11), CAN_UDP_E_TYPE);
    }
}

static void test_decode_refuses_what_python_can_refuses(void **state)
{
    (void)state;
    kv_t kv[11];
    good_kv(kv);
    kv[6].i = 2; /* dlc 2 with 3 data bytes */
    assert_int_equal(decode_kv(kv, 11), CAN_UDP_E_FRAME);
    good_kv(kv);
    kv[1].i = 0x800; /* 11-bit id of 0x800 */
    assert_int_equal(decode_kv(kv, 11), CAN_UDP_E_FRAME);
    kv[2].i = 1; /* but fine as a 29-bit id */
    assert_int_equal(decode_kv(kv, 11), CAN_UDP_OK);
    kv[1].i = 0x20000000;
    assert_int_equal(decode_kv(kv, 11), CAN_UDP_E_FRAME);
    good_kv(kv);
    kv[3].i = 1; /* remote frame with data */
    assert_int_equal(decode_kv(kv, 11), CAN_UDP_E_FRAME);
    kv[7].len = 0; /* remote frame, dlc 3, no data: fine */
    assert_int_equal(decode_kv(kv, 11), CAN_UDP_OK);
    kv[4].i = 1; /* remote and error at once */
    assert_int_equal(decode_kv(kv, 11), CAN_UDP_E_FRAME);
    good_kv(kv);
    kv[6].i = 9;
    kv[7] = (kv_t){ "data", V_BIN, 0, 0, "123456789", 9 };
    assert_int_equal(decode_kv(kv, 11), CAN_UDP_E_FRAME); /* 9 bytes, classical */
    good_kv(kv);
    kv[9].i = 1; /* bitrate switch without FD */
    assert_int_equal(decode_kv(kv, 11), CAN_UDP_E_FRAME);
    good_kv(kv);
    kv[0].d = -1.0;
    assert_int_equal(decode_kv(kv, 11), CAN_UDP_E_FRAME);
    kv[0].d = NAN;
    assert_int_equal(decode_kv(kv, 11), CAN_UDP_E_FRAME);
    good_kv(kv);
    kv[8].i = 1; /* a good CAN FD frame: not ours to carry */
    assert_int_equal(decode_kv(kv, 11), CAN_UDP_E_FD);
}

static void test_decode_refuses_non_msgpack(void **state)
{
    (void)state;
    struct can_frame f;
    double ts;
    static const uint8_t never_used[] = { 0xc1 };
    assert_int_equal(can_udp_decode(&zone, never_used, 1, &f, &ts), CAN_UDP_E_MSGPACK);
    static const uint8_t text[] = "hello, can"; /* 'h' is a fixint, then bytes to spare */
    assert_int_equal(can_udp_decode(&zone, text, sizeof text - 1, &f, &ts), CAN_UDP_E_MSGPACK);
    static const uint8_t number[] = { 0xcd, 0x01, 0x82 };
    assert_int_equal(can_udp_decode(&zone, number, sizeof number, &f, &ts), CAN_UDP_E_NOT_MAP);
    static const uint8_t array[] = { 0x93, 1, 2, 3 };
    assert_int_equal(can_udp_decode(&zone, array, sizeof array, &f, &ts), CAN_UDP_E_NOT_MAP);
    assert_int_equal(can_udp_decode(&zone, array, 0, &f, &ts), CAN_UDP_E_MSGPACK);

    uint8_t buf[CAN_UDP_MAX_DATAGRAM + 2];
    struct can_frame good = frame_of(0x181, 8, 7);
    size_t n = can_udp_encode(&good, 3.0, buf, sizeof buf);
    assert_int_equal(can_udp_decode(&zone, buf, n - 1, &f, &ts), CAN_UDP_E_MSGPACK); /* truncated */
    buf[n] = 0xc0;
    assert_int_equal(can_udp_decode(&zone, buf, n + 1, &f, &ts), CAN_UDP_E_MSGPACK); /* trailing */
    assert_int_equal(can_udp_decode(&zone, buf, CAN_UDP_MAX_DATAGRAM + 1, &f, &ts), CAN_UDP_E_MSGPACK);
    assert_int_equal(can_udp_decode(&zone, buf, n, &f, &ts), CAN_UDP_OK);
}

/* Mutated datagrams: whatever the bytes, the decoder answers and anything it
 * accepts is a well-formed frame. A fixed seed: the same bytes every run. */
static void test_decode_survives_mutations(void **state)
{
    (void)state;
    uint32_t rng = 0x12345678U;
    uint8_t good[256];
    struct can_frame src = frame_of(CAN_EFF_FLAG | 0x1ABCDEF, 8, 0x55);
    size_t n = can_udp_encode(&src, 1234.5, good, sizeof good);
    uint32_t accepted = 0, refused = 0;
    for (int round = 0; round < 20000; round++) {
        uint8_t buf[256];
        memcpy(buf, good, n);
        size_t len = n;
        int flips = 1 + round % 4;
        for (int k = 0; k < flips; k++) {
            rng = rng * 1664525U + 1013904223U; /* LCG: cheap, deterministic */
            buf[(rng >> 8) % n] ^= (uint8_t)(1U << ((rng >> 4) % 8));
        }
        if (round % 7 == 0)
            len = (rng >> 12) % (n + 1);
        struct can_frame f;
        double ts;
        if (can_udp_decode(&zone, buf, len, &f, &ts) == CAN_UDP_OK) {
            assert_true(can_frame_valid(&f));
            accepted++;
        } else {
            refused++;
        }
    }
    print_message("mutations: %u accepted (valid frames), %u refused\n", accepted, refused);
    assert_true(refused > 10000);
}

/* ---- real multicast, in this process's own network namespace ------------------ */
static bool enter_private_netns(void)
{
    if (unshare(CLONE_NEWNET) != 0)
        return false;
    int fd = socket(AF_INET, SOCK_DGRAM, 0);
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    strcpy(ifr.ifr_name, "lo");
    bool ok = fd >= 0 && ioctl(fd, SIOCGIFFLAGS, &ifr) == 0;
    ifr.ifr_flags |= IFF_UP | IFF_MULTICAST;
    ok = ok && ioctl(fd, SIOCSIFFLAGS, &ifr) == 0;
    if (fd >= 0)
        close(fd);
    return ok;
}

static void need_netns(void)
{
    if (!in_private_netns) {
        print_message("no private network namespace (unshare(CLONE_NEWNET) needs root): skipped\n");
        skip();
    }
}

static void open_port(can_udp_t *udp, const char *group, uint16_t port)
{
    can_udp_cfg_t cfg;
    can_udp_cfg_default(&cfg);
    if (group)
        cfg.group = group;
    if (port)
        cfg.port = port;
    int rc = can_udp_open(udp, &cfg);
    if (rc != 0)
        print_message("can_udp_open(%s): %s\n", cfg.group, strerror(-rc));
    assert_int_equal(rc, 0);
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

static void test_open_refuses_bad_groups(void **state)
{
    (void)state;
    can_udp_t udp;
    can_udp_cfg_t cfg;
    can_udp_cfg_default(&cfg);
    cfg.group = "127.0.0.1"; /* not multicast */
    assert_int_equal(can_udp_open(&udp, &cfg), -EINVAL);
    cfg.group = "2001:db8::1";
    assert_int_equal(can_udp_open(&udp, &cfg), -EINVAL);
    cfg.group = "not-an-address";
    assert_int_equal(can_udp_open(&udp, &cfg), -EINVAL);
    can_udp_cfg_default(&cfg);
    cfg.hop_limit = 0;
    assert_int_equal(can_udp_open(&udp, &cfg), -EINVAL);
    can_udp_cfg_default(&cfg);
    cfg.ifname = "nosuch0";
    assert_int_equal(can_udp_open(&udp, &cfg), -ENODEV);
}

static void test_two_ports_own_frames_dropped(void **state)
{
    (void)state;
    need_netns();
    can_udp_t a, b;
    open_port(&a, NULL, 0);
    open_port(&b, NULL, 0);
    assert_string_equal(a.port.name, "udp:239.74.163.2:43113");
    for (uint8_t i = 0; i < 50; i++) {
        struct can_frame out = frame_of(0x281, (uint8_t)(i % 9), i), in;
        assert_int_equal(can_send(&a.port, &out), CAN_OK);
        assert_int_equal(recv_within(&b.port, &in, 1000000U), CAN_OK);
        assert_same_frame(&in, &out);
    }
    struct can_frame back = frame_of(CAN_EFF_FLAG | 0x18FF0102, 8, 9), in;
    assert_int_equal(can_send(&b.port, &back), CAN_OK);
    assert_int_equal(recv_within(&a.port, &in, 1000000U), CAN_OK);
    assert_same_frame(&in, &back);
    /* the group looped every frame back to its sender too: dropped there */
    assert_int_equal(recv_within(&a.port, &in, 20000U), CAN_EMPTY);
    assert_int_equal(recv_within(&b.port, &in, 20000U), CAN_EMPTY);
    assert_int_equal(a.stats.own, 50);
    assert_int_equal(b.stats.own, 1);
    assert_int_equal(a.port.stats.rx_frames, 1);
    assert_int_equal(b.port.stats.rx_frames, 50);
    assert_int_equal(a.port.stats.rx_malformed + b.port.stats.rx_malformed, 0);
    can_udp_close(&a);
    can_udp_close(&b);
}

static void test_two_processes(void **state)
{
    (void)state;
    need_netns();
    can_udp_t a;
    open_port(&a, NULL, 0);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        can_udp_t b;
        can_udp_cfg_t cfg;
        can_udp_cfg_default(&cfg);
        if (can_udp_open(&b, &cfg) != 0)
            _exit(10);
        struct can_frame hello = frame_of(0x701, 1, 0), f;
        if (can_send(&b.port, &hello) != CAN_OK)
            _exit(11);
        for (int i = 0; i < 100; i++) {
            if (recv_within(&b.port, &f, 2000000U) != CAN_OK)
                _exit(12);
            f.can_id += 1;
            if (can_send(&b.port, &f) != CAN_OK)
                _exit(13);
        }
        /* the loop-back of the last echo, still waiting: read and dropped */
        if (recv_within(&b.port, &f, 20000U) != CAN_EMPTY)
            _exit(14);
        _exit(b.stats.own == 101 && b.port.stats.rx_malformed == 0 ? 0 : 15);
    }
    struct can_frame f;
    assert_int_equal(recv_within(&a.port, &f, 5000000U), CAN_OK);
    assert_int_equal(f.can_id, 0x701);
    for (uint8_t i = 0; i < 100; i++) {
        struct can_frame out = frame_of(0x200U + i, 8, i);
        assert_int_equal(can_send(&a.port, &out), CAN_OK);
        assert_int_equal(recv_within(&a.port, &f, 2000000U), CAN_OK);
        out.can_id += 1;
        assert_same_frame(&f, &out);
    }
    int status = -1;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
    can_udp_close(&a);
}

/* Raw datagrams to the group, as a hostile or broken peer would send them. */
static void send_raw(const char *group, uint16_t port, const void *buf, size_t len)
{
    int fd = socket(AF_INET, SOCK_DGRAM, 0);
    assert_true(fd >= 0);
    struct in_addr lo = { .s_addr = htonl(INADDR_LOOPBACK) };
    assert_int_equal(setsockopt(fd, IPPROTO_IP, IP_MULTICAST_IF, &lo, sizeof lo), 0);
    struct sockaddr_in to = { .sin_family = AF_INET, .sin_port = htons(port) };
    assert_int_equal(inet_pton(AF_INET, group, &to.sin_addr), 1);
    assert_int_equal(sendto(fd, buf, len, 0, (struct sockaddr *)&to, sizeof to), (ssize_t)len);
    close(fd);
}

static void test_bad_datagrams_counted_and_dropped(void **state)
{
    (void)state;
    need_netns();
    can_udp_t rx;
    open_port(&rx, NULL, 0);
    const char *g = CAN_UDP_GROUP_V4;
    kv_t kv[11];
    uint8_t buf[CAN_UDP_MAX_DATAGRAM + 100];
    size_t n;

    send_raw(g, CAN_UDP_PORT, "\xc1\xc1", 2);               /* not msgpack */
    send_raw(g, CAN_UDP_PORT, "\x93\x01\x02\x03", 4);       /* an array */
    good_kv(kv);
    n = build(kv, 10, buf, sizeof buf);                      /* a key missing */
    send_raw(g, CAN_UDP_PORT, buf, n);
    good_kv(kv);
    kv[5].key = "chanel";                                    /* an unknown key */
    n = build(kv, 11, buf, sizeof buf);
    send_raw(g, CAN_UDP_PORT, buf, n);
    good_kv(kv);
    kv[6].i = 8;                                             /* dlc 8, 3 data bytes */
    n = build(kv, 11, buf, sizeof buf);
    send_raw(g, CAN_UDP_PORT, buf, n);
    good_kv(kv);
    kv[1].i = 0x800;                                         /* 11-bit id 0x800 */
    n = build(kv, 11, buf, sizeof buf);
    send_raw(g, CAN_UDP_PORT, buf, n);
    good_kv(kv);
    kv[7].kind = V_STR;                                      /* data as text */
    n = build(kv, 11, buf, sizeof buf);
    send_raw(g, CAN_UDP_PORT, buf, n);
    memset(buf, 0x80, sizeof buf);                           /* longer than 4096 */
    send_raw(g, CAN_UDP_PORT, buf, CAN_UDP_MAX_DATAGRAM + 50);
    good_kv(kv);
    kv[8].i = 1;                                             /* CAN FD: ignored */
    n = build(kv, 11, buf, sizeof buf);
    send_raw(g, CAN_UDP_PORT, buf, n);
    good_kv(kv);                                             /* and then a good one */
    n = build(kv, 11, buf, sizeof buf);
    send_raw(g, CAN_UDP_PORT, buf, n);

    struct can_frame f;
    assert_int_equal(recv_within(&rx.port, &f, 1000000U), CAN_OK);
    assert_int_equal(f.can_id, 0x123);
    assert_int_equal(f.can_dlc, 3);
    assert_int_equal(recv_within(&rx.port, &f, 20000U), CAN_EMPTY);
    assert_int_equal(rx.stats.not_msgpack, 3);
    assert_int_equal(rx.stats.bad_key, 2);
    assert_int_equal(rx.stats.bad_frame, 2);
    assert_int_equal(rx.stats.bad_type, 1);
    assert_int_equal(rx.stats.fd_ignored, 1);
    assert_int_equal(rx.port.stats.rx_malformed, 8);
    assert_int_equal(rx.port.stats.rx_frames, 1);
    can_udp_close(&rx);
}

static void test_other_group_or_port_not_heard(void **state)
{
    (void)state;
    need_netns();
    can_udp_t a, other_group, other_port;
    open_port(&a, NULL, 0);
    open_port(&other_group, "239.74.163.3", 0);
    open_port(&other_port, NULL, 43114);
    struct can_frame out = frame_of(0x181, 8, 1), f;
    assert_int_equal(can_send(&other_group.port, &out), CAN_OK);
    assert_int_equal(can_send(&other_port.port, &out), CAN_OK);
    assert_int_equal(recv_within(&a.port, &f, 50000U), CAN_EMPTY);
    assert_int_equal(a.port.stats.rx_frames + a.stats.own + a.port.stats.rx_malformed, 0);
    can_udp_close(&a);
    can_udp_close(&other_group);
    can_udp_close(&other_port);
}

/* A receiver too slow for the sender: what the kernel dropped is counted,
 * received + dropped = sent. */
static void test_kernel_drops_are_counted(void **state)
{
    (void)state;
    need_netns();
    can_udp_t tx, rx;
    open_port(&tx, "239.74.163.4", 0);
    open_port(&rx, "239.74.163.4", 0);
    int small = 4096; /* the kernel doubles it and keeps a minimum: a few datagrams */
    assert_int_equal(setsockopt(rx.rx_fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small), 0);
    const uint32_t sent = 500;
    for (uint32_t i = 0; i < sent; i++) {
        struct can_frame f = frame_of(0x281, 8, (uint8_t)i);
        assert_int_equal(can_send(&tx.port, &f), CAN_OK);
    }
    struct can_frame f;
    while (recv_within(&rx.port, &f, 20000U) == CAN_OK)
        ;
    /* the counter travels with a datagram: one more after the flood */
    struct can_frame last = frame_of(0x281, 8, 0);
    assert_int_equal(can_send(&tx.port, &last), CAN_OK);
    assert_int_equal(recv_within(&rx.port, &f, 1000000U), CAN_OK);
    print_message("udp: %u sent, %u received, %u dropped by the kernel\n", sent + 1, rx.port.stats.rx_frames,
                  rx.port.stats.rx_overruns);
    assert_true(rx.port.stats.rx_overruns > 0);
    assert_int_equal(rx.port.stats.rx_frames + rx.port.stats.rx_overruns, sent + 1);
    can_udp_close(&tx);
    can_udp_close(&rx);
}

int main(void)
{
    assert_true(msgpack_zone_init(&zone, MSGPACK_ZONE_CHUNK_SIZE));
    in_private_netns = enter_private_netns();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_encode_matches_the_spec_bytes),
        cmocka_unit_test(test_roundtrip_every_kind_of_frame),
        cmocka_unit_test(test_encode_refuses_malformed_frames),
        cmocka_unit_test(test_decode_good_and_key_order_free),
        cmocka_unit_test(test_decode_refuses_bad_keys),
        cmocka_unit_test(test_decode_refuses_bad_types),
        cmocka_unit_test(test_decode_refuses_what_python_can_refuses),
        cmocka_unit_test(test_decode_refuses_non_msgpack),
        cmocka_unit_test(test_decode_survives_mutations),
        cmocka_unit_test(test_open_refuses_bad_groups),
        cmocka_unit_test(test_two_ports_own_frames_dropped),
        cmocka_unit_test(test_two_processes),
        cmocka_unit_test(test_bad_datagrams_counted_and_dropped),
        cmocka_unit_test(test_other_group_or_port_not_heard),
        cmocka_unit_test(test_kernel_drops_are_counted),
    };
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    msgpack_zone_destroy(&zone);
    return failed;
}
