/* test_slcan.c - the SLCAN codec (hal/slcan.c) and the host's serial port on
 * it (hal/can_slcan.c): every frame form both ways, python-can's own text,
 * and every kind of malformed line rejected and counted while the good ones
 * around it still come through. */
#include <stdarg.h>        /* cmocka */
#include <stddef.h>        /* cmocka */
#include <setjmp.h>        /* cmocka */
#include <cmocka.h>
#include <string.h>        /* memset, strlen, memcmp */
#include <unistd.h>        /* pipe, write, close */
#include "hal/can_slcan.h" /* the port under test */
#include "hal/slcan.h"     /* the codec under test */

static struct can_frame frame(uint32_t id, uint8_t dlc, const uint8_t *data)
{
    struct can_frame f;
    memset(&f, 0, sizeof f);
    f.can_id = id;
    f.can_dlc = dlc;
    if (data)
        memcpy(f.data, data, dlc);
    return f;
}

static void assert_frame_equal(const struct can_frame *a, const struct can_frame *b)
{
    assert_int_equal(a->can_id, b->can_id);
    assert_int_equal(a->can_dlc, b->can_dlc);
    assert_memory_equal(a->data, b->data, a->can_dlc);
}

/* Encode, compare with the text expected, decode back. */
static void round_trip(const struct can_frame *f, const char *text)
{
    char out[SLCAN_FRAME_TEXT_MAX];
    size_t n = slcan_encode(f, out);
    assert_int_equal(n, strlen(text));
    assert_memory_equal(out, text, n);
    struct can_frame back;
    assert_int_equal(slcan_decode(out, n - 1, &back), SLCAN_OK); /* without its '\r' */
    assert_frame_equal(&back, f);
}

static void test_every_form(void **state)
{
    (void)state;
    const uint8_t d[8] = { 0x01, 0x23, 0x45, 0x67, 0x89, 0xAB, 0xCD, 0xEF };
    struct can_frame f;
    f = frame(0x182, 8, d);
    round_trip(&f, "t18280123456789ABCDEF\r");
    f = frame(0x080, 1, d);
    round_trip(&f, "t080101\r");
    f = frame(0x7FF, 0, NULL);
    round_trip(&f, "t7FF0\r");
    f = frame(0x000, 2, d);
    round_trip(&f, "t00020123\r");
    f = frame(0x1ABCDEF0U | CAN_EFF_FLAG, 3, d);
    round_trip(&f, "T1ABCDEF03012345\r");
    f = frame(0x123 | CAN_RTR_FLAG, 4, NULL);
    round_trip(&f, "r1234\r");
    f = frame(0x1FFFFFFFU | CAN_EFF_FLAG | CAN_RTR_FLAG, 8, NULL);
    round_trip(&f, "R1FFFFFFF8\r");
}

/* A sink as the board's UART is one: a character at a time, counted. */
typedef struct {
    char text[SLCAN_FRAME_TEXT_MAX];
    size_t calls;
} char_sink_t;

static void put_char(void *sink, char c)
{
    char_sink_t *k = sink;
    assert_true(k->calls < SLCAN_FRAME_TEXT_MAX);
    k->text[k->calls++] = c;
}

/* slcan_emit to a sink of single characters (the board's path) writes what
 * slcan_encode writes into its buffer, one call a character, for the forms
 * above and every dlc and id width; slcan_frame_ok refuses what encode does. */
static void test_emit_char_by_char(void **state)
{
    (void)state;
    const uint8_t d[8] = { 0xF0, 0x0F, 0x5A, 0xA5, 0x00, 0xFF, 0x12, 0x9C };
    const canid_t ids[] = { 0x000, 0x181, 0x7FF, 0x7FF | CAN_RTR_FLAG, CAN_EFF_FLAG, /* 29-bit id 0 */
                            0x1FFFFFFFU | CAN_EFF_FLAG, 0x0ABCDEF1U | CAN_EFF_FLAG | CAN_RTR_FLAG };
    for (size_t i = 0; i < sizeof ids / sizeof ids[0]; i++)
        for (uint8_t dlc = 0; dlc <= 8; dlc++) {
            struct can_frame f = frame(ids[i], dlc, d);
            char buf[SLCAN_FRAME_TEXT_MAX];
            size_t n = slcan_encode(&f, buf);
            char_sink_t k = { { 0 }, 0 };
            assert_true(slcan_frame_ok(&f));
            assert_int_equal(slcan_emit(&f, put_char, &k), n);
            assert_int_equal(k.calls, n);
            assert_memory_equal(k.text, buf, n);
        }
    char_sink_t k = { { 0 }, 0 };
    struct can_frame f = frame(0x185, 8, d);
    assert_int_equal(slcan_emit(&f, put_char, &k), 22);
    assert_memory_equal(k.text, "t1858F00F5AA500FF129C\r", 22);
    f = frame(0x800, 1, d); /* an 11-bit id out of range, an error frame, dlc 9: no SLCAN form */
    assert_false(slcan_frame_ok(&f));
    f = frame(0x001 | CAN_ERR_FLAG, 1, d);
    assert_false(slcan_frame_ok(&f));
    f = frame(0x001, 1, d);
    f.can_dlc = 9;
    assert_false(slcan_frame_ok(&f));
}

static void test_lower_case_and_commands(void **state)
{
    (void)state;
    struct can_frame f;
    assert_int_equal(slcan_decode("t1a22abcd", 9, &f), SLCAN_OK);
    assert_int_equal(f.can_id, 0x1A2);
    assert_int_equal(f.data[0], 0xAB);
    assert_int_equal(f.data[1], 0xCD);
    assert_int_equal(slcan_decode("O", 1, &f), SLCAN_COMMAND);
    assert_int_equal(slcan_decode("S6", 2, &f), SLCAN_COMMAND);
    assert_int_equal(slcan_decode("#t", 2, &f), SLCAN_COMMAND);
    assert_int_equal(slcan_decode("", 0, &f), SLCAN_E_EMPTY);
}

static void test_malformed(void **state)
{
    (void)state;
    struct can_frame f;
    const struct {
        const char *line;
        slcan_status_t want;
    } bad[] = {
        { "t18G80000000000000000", SLCAN_E_HEX },  /* G in the id */
        { "t1828000000000000000Z", SLCAN_E_HEX },  /* Z in the data */
        { "t182X", SLCAN_E_HEX },                  /* the dlc is not a digit */
        { "t1823AABB", SLCAN_E_LENGTH },           /* dlc 3, two bytes */
        { "t1821AABB", SLCAN_E_LENGTH },           /* dlc 1, two bytes */
        { "t1828000", SLCAN_E_LENGTH },            /* cut in half */
        { "t18", SLCAN_E_LENGTH },                 /* no dlc */
        { "t", SLCAN_E_LENGTH },
        { "r1234AA", SLCAN_E_LENGTH },             /* a remote frame with data */
        { "t1829000000000000000000", SLCAN_E_DLC }, /* dlc 9 */
        { "T200000000", SLCAN_E_ID },              /* above 29 bits */
        { "T1234567", SLCAN_E_LENGTH },            /* a short extended id */
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        memset(&f, 0x5A, sizeof f);
        slcan_status_t st = slcan_decode(bad[i].line, strlen(bad[i].line), &f);
        if (st != bad[i].want)
            fail_msg("'%s': %d, not %d", bad[i].line, st, bad[i].want);
    }
    /* no SLCAN form: an error frame, dlc 9, an 11-bit id above 0x7FF */
    char out[SLCAN_FRAME_TEXT_MAX];
    f = frame(0x001 | CAN_ERR_FLAG, 0, NULL);
    assert_int_equal(slcan_encode(&f, out), 0);
    f = frame(0x100, 9, NULL);
    assert_int_equal(slcan_encode(&f, out), 0);
    f = frame(0x800, 0, NULL);
    assert_int_equal(slcan_encode(&f, out), 0);
}

static void feed(slcan_reader_t *r, const char *bytes, char lines[][SLCAN_LINE_MAX + 1], int *n)
{
    for (const char *p = bytes; *p; p++)
        if (slcan_reader_push(r, (uint8_t)*p))
            memcpy(lines[(*n)++], r->line, r->len + 1);
}

static void test_reader(void **state)
{
    (void)state;
    slcan_reader_t r;
    slcan_reader_init(&r);
    char lines[8][SLCAN_LINE_MAX + 1];
    int n = 0;
    char overlong[200];
    memset(overlong, 'A', 150);
    overlong[150] = '\0';
    feed(&r, "t0801\r\r\n\a", lines, &n);
    feed(&r, overlong, lines, &n);
    feed(&r, "\rt7010", lines, &n);
    assert_int_equal(n, 1);
    feed(&r, "\rO\r", lines, &n);
    assert_int_equal(n, 3);
    assert_string_equal(lines[0], "t0801");
    assert_string_equal(lines[1], "t7010");
    assert_string_equal(lines[2], "O");
    assert_int_equal(r.stats.lines, 3);
    assert_int_equal(r.stats.overlong, 1);
    assert_int_equal(r.stats.bells, 1);
    /* exactly SLCAN_LINE_MAX characters is a line, one more is not */
    char longest[SLCAN_LINE_MAX + 2];
    memset(longest, 'B', SLCAN_LINE_MAX);
    longest[SLCAN_LINE_MAX] = '\r';
    longest[SLCAN_LINE_MAX + 1] = '\0';
    feed(&r, longest, lines, &n);
    assert_int_equal(n, 4);
    assert_int_equal(strlen(lines[3]), SLCAN_LINE_MAX);
    longest[SLCAN_LINE_MAX] = 'B';
    feed(&r, longest, lines, &n);
    feed(&r, "\r", lines, &n);
    assert_int_equal(n, 4);
    assert_int_equal(r.stats.overlong, 2);
}

/* The host's port over a pipe: good frames between bad lines arrive in
 * order; each bad line is counted by kind and in rx_malformed; commands go
 * to the callback; what it sends is the codec's text. */
static char seen[4][SLCAN_LINE_MAX + 1];
static int nseen;
static void on_line(void *ctx, const char *line, size_t len)
{
    (void)ctx;
    if (nseen < 4)
        memcpy(seen[nseen++], line, len + 1);
}

static void test_port(void **state)
{
    (void)state;
    int in[2], out[2];
    assert_int_equal(pipe(in), 0);
    assert_int_equal(pipe(out), 0);
    static can_slcan_t s;
    can_slcan_open(&s, in[0], out[1], "test");
    can_slcan_on_line(&s, on_line, NULL);
    nseen = 0;
    char overlong[120];
    memset(overlong, '7', 100);
    overlong[100] = '\r';
    overlong[101] = '\0';
    const char *text[] = { "t0801", "01\r", /* one line in two writes */
                           "t18G8000000000000000\rt1823AABB\r", "#e000000000000\r", overlong,
                           "t182900000000000000000\rT200000000\rt1828000\r", "t7010\r\a" };
    for (size_t i = 0; i < sizeof text / sizeof text[0]; i++)
        assert_int_equal(write(in[1], text[i], strlen(text[i])), (ssize_t)strlen(text[i]));
    struct can_frame f;
    assert_int_equal(can_recv(&s.port, &f), CAN_OK);
    assert_int_equal(f.can_id, 0x080);
    assert_int_equal(f.data[0], 0x01);
    assert_int_equal(can_recv(&s.port, &f), CAN_OK);
    assert_int_equal(f.can_id, 0x701);
    assert_int_equal(f.can_dlc, 0);
    assert_int_equal(can_recv(&s.port, &f), CAN_EMPTY);
    assert_int_equal(nseen, 1);
    assert_string_equal(seen[0], "#e000000000000");
    assert_int_equal(s.lines.frames, 2);
    assert_int_equal(s.lines.bad_hex, 1);
    assert_int_equal(s.lines.bad_length, 2);
    assert_int_equal(s.lines.bad_dlc, 1);
    assert_int_equal(s.lines.bad_id, 1);
    assert_int_equal(s.reader.stats.overlong, 1);
    assert_int_equal(s.reader.stats.bells, 1);
    assert_int_equal(can_slcan_rejected(&s), 6);
    assert_int_equal(s.port.stats.rx_malformed, 6);
    assert_int_equal(s.port.stats.rx_frames, 2);

    const uint8_t d[2] = { 0xBE, 0xEF };
    struct can_frame tx = frame(0x201, 2, d), bad = frame(0x100, 9, NULL);
    assert_int_equal(can_send(&s.port, &tx), CAN_OK);
    assert_int_equal(can_send(&s.port, &bad), CAN_EINVAL);
    char got[64];
    ssize_t n = read(out[0], got, sizeof got);
    assert_int_equal(n, 10);
    assert_memory_equal(got, "t2012BEEF\r", 10);
    assert_int_equal(s.port.stats.tx_rejected, 1);

    close(in[1]); /* the other end closed: EIO, not EMPTY */
    assert_int_equal(can_recv(&s.port, &f), CAN_EIO);
    assert_true(s.eof);
    close(in[0]);
    close(out[0]);
    close(out[1]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_form),
        cmocka_unit_test(test_emit_char_by_char),
        cmocka_unit_test(test_lower_case_and_commands),
        cmocka_unit_test(test_malformed),
        cmocka_unit_test(test_reader),
        cmocka_unit_test(test_port),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
