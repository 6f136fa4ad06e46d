/* test_can_udp_bomb.c - a datagram cannot make the UDP decoder allocate more than
 * its own bytes' worth: msgpack headers that claim 2^32 elements (five bytes on
 * the wire) are refused before msgpack-c allocates for them.
 *
 * This binary stands between the program and glibc's allocator (malloc and
 * its kin defined here, forwarding to __libc_*): it records the largest block
 * asked for while a datagram is decoded. */
#include <stdarg.h>     /* cmocka */
#include <stddef.h>     /* cmocka */
#include <setjmp.h>     /* cmocka */
#include <cmocka.h>
#include <msgpack.h>    /* msgpack_zone */
#include <stdint.h>     /* uint8_t */
#include <string.h>     /* memset */
#include "hal/can_udp.h" /* can_udp_decode, can_udp_encode */

#if defined(__SANITIZE_ADDRESS__)
/* AddressSanitizer owns malloc: standing between it and the program is not
 * possible, and its own allocator already refuses blocks of 128 GiB. The
 * bound is checked in the plain build. */
#include <stdio.h> /* puts */
int main(void)
{
    puts("test_can_udp_bomb: SKIP under AddressSanitizer (it owns malloc)");
    return 77;
}
#else
extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void __libc_free(void *);

static int watching;
static size_t largest;

static void note(size_t n)
{
    if (watching && n > largest)
        largest = n;
}
void *malloc(size_t n)
{
    note(n);
    return __libc_malloc(n);
}
void *calloc(size_t n, size_t size)
{
    note(n * size);
    return __libc_calloc(n, size);
}
void *realloc(void *p, size_t n)
{
    note(n);
    return __libc_realloc(p, n);
}
void free(void *p)
{
    __libc_free(p);
}

static msgpack_zone zone;

static can_udp_err_t decode_watched(const uint8_t *buf, size_t len, size_t *biggest)
{
    struct can_frame f;
    double ts;
    largest = 0;
    watching = 1;
    can_udp_err_t e = can_udp_decode(&zone, buf, len, &f, &ts);
    watching = 0;
    *biggest = largest;
    return e;
}

static void test_headers_that_claim_more_than_the_datagram_are_refused(void **state)
{
    (void)state;
    static const struct {
        const char *what;
        uint8_t bytes[12];
        size_t len;
    } bombs[] = {
        { "array32 of 16 M (32 MiB of objects)", { 0xdd, 0x01, 0x00, 0x00, 0x00 }, 5 },
        { "array32 of 4 G (128 GiB)", { 0xdd, 0xff, 0xff, 0xff, 0xff }, 5 },
        { "map32 of 4 G", { 0xdf, 0xff, 0xff, 0xff, 0xff }, 5 },
        { "map16 of 64 k", { 0xde, 0xff, 0xff }, 3 },
        { "an array inside an array", { 0x91, 0xdd, 0x00, 0x10, 0x00, 0x00 }, 6 },
        { "a map whose key is a str32 of 4 GB", { 0x81, 0xdb, 0xff, 0xff, 0xff, 0xff }, 6 },
        { "fixarray of 15 in 3 bytes", { 0x9f, 0x01, 0x02 }, 3 },
    };
    for (size_t k = 0; k < sizeof bombs / sizeof bombs[0]; k++) {
        size_t biggest;
        can_udp_err_t e = decode_watched(bombs[k].bytes, bombs[k].len, &biggest);
        print_message("%-40s -> %s, largest block %zu B\n", bombs[k].what, can_udp_err_name(e), biggest);
        assert_int_equal(e, CAN_UDP_E_MSGPACK);
        assert_true(biggest <= 64 * 1024);
    }
}

/* A real frame still decodes, and within the same bound. */
static void test_a_frame_still_decodes(void **state)
{
    (void)state;
    struct can_frame f;
    memset(&f, 0, sizeof f);
    f.can_id = 0x181;
    f.can_dlc = 8;
    for (int i = 0; i < 8; i++)
        f.data[i] = (uint8_t)(i * 17);
    uint8_t buf[CAN_UDP_MAX_DATAGRAM];
    size_t n = can_udp_encode(&f, 12.5, buf, sizeof buf);
    assert_true(n > 0);
    size_t biggest;
    assert_int_equal(decode_watched(buf, n, &biggest), CAN_UDP_OK);
    assert_true(biggest <= 64 * 1024);
}

int main(void)
{
    msgpack_zone_init(&zone, MSGPACK_ZONE_CHUNK_SIZE);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_headers_that_claim_more_than_the_datagram_are_refused),
        cmocka_unit_test(test_a_frame_still_decodes),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    msgpack_zone_destroy(&zone);
    return rc;
}
#endif /* __SANITIZE_ADDRESS__ */
