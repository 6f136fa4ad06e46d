/* test_busload.c - the bus-load figures against a bit-level CAN encoder
 * written here (fields, CRC-15, real bit stuffing), and the machine's traffic
 * against the 50 % budget at 1 Mbit/s, decimating telemetry where needed. */
#include <setjmp.h>               /* jmp_buf, for cmocka */
#include <stdarg.h>               /* va_list, for cmocka */
#include <stddef.h>               /* size_t, for cmocka */
#include <stdint.h>               /* uint8_t, uint32_t */
#include <cmocka.h>               /* the test framework */
#include "firmware/params.h"      /* param_table */
#include "host/console/busload.h" /* the unit under test */

/* ---- an independent model: the frame as bits on the wire -------------------- */
typedef struct {
    uint8_t bits[160];
    int n;
} bitbuf_t;

static void put(bitbuf_t *b, uint32_t value, int width)
{
    for (int i = width - 1; i >= 0; i--)
        b->bits[b->n++] = (uint8_t)((value >> i) & 1U);
}

/* ISO 11898-1 CRC-15, polynomial 0x4599, over SOF..data. */
static uint32_t crc15(const bitbuf_t *b)
{
    uint32_t crc = 0;
    for (int i = 0; i < b->n; i++) {
        uint32_t next = b->bits[i] ^ ((crc >> 14) & 1U);
        crc = (crc << 1) & 0x7FFFU;
        if (next)
            crc ^= 0x4599U;
    }
    return crc;
}

/* Length on the wire of one frame, stuffing counted for real. */
static int wire_bits(bool ext, bool rtr, uint32_t id, uint8_t dlc, const uint8_t *data)
{
    bitbuf_t b = { .n = 0 };
    put(&b, 0, 1); /* SOF, dominant */
    if (ext) {
        put(&b, id >> 18, 11);
        put(&b, 1, 1); /* SRR */
        put(&b, 1, 1); /* IDE */
        put(&b, id & 0x3FFFFU, 18);
        put(&b, rtr, 1);
        put(&b, 0, 2); /* r1, r0 */
    } else {
        put(&b, id, 11);
        put(&b, rtr, 1);
        put(&b, 0, 1); /* IDE */
        put(&b, 0, 1); /* r0 */
    }
    put(&b, dlc, 4);
    for (int i = 0; i < (rtr ? 0 : dlc); i++)
        put(&b, data[i], 8);
    put(&b, crc15(&b), 15);
    /* Stuffing: after five equal bits insert the complement; the stuff bit
     * itself starts the next run. */
    int stuff = 0, run = 1;
    uint8_t last = b.bits[0];
    for (int i = 1; i < b.n; i++) {
        if (b.bits[i] == last) {
            run++;
        } else {
            last = b.bits[i];
            run = 1;
        }
        if (run == 5) { /* (a run that ends the CRC is stuffed too) */
            stuff++;
            last = (uint8_t)!last;
            run = 1;
        }
    }
    return b.n + stuff + 1 + 2 + 7 + 3; /* CRC delim, ACK slot + delim, EOF, intermission */
}

static uint32_t rng_state = 0xC0FFEEU;
static uint32_t rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 17;
    rng_state ^= rng_state << 5;
    return rng_state;
}

static void test_published_worst_cases(void **state)
{
    (void)state;
    /* Davis et al. 2007: 8-byte frames take at most 135 (11-bit) and 160 (29-bit) bits. */
    assert_int_equal(busload_frame_bits(false, false, 8), 135);
    assert_int_equal(busload_frame_bits(true, false, 8), 160);
    assert_int_equal(busload_frame_bits(false, false, 0), 55);
    assert_int_equal(busload_frame_bits(false, false, 1), 65);
    assert_int_equal(busload_frame_bits(false, false, 6), 115);
    /* a remote frame carries no data, whatever its dlc */
    assert_int_equal(busload_frame_bits(false, true, 8), busload_frame_bits(false, false, 0));
}

/* The bound is never beaten by a real frame, it is the unstuffed length plus
 * at most one bit in four, and real frames come close to it. */
static void test_bound_holds_for_real_frames(void **state)
{
    (void)state;
    for (int ext = 0; ext <= 1; ext++) {
        for (uint8_t dlc = 0; dlc <= 8; dlc++) {
            uint32_t bound = busload_frame_bits(ext, false, dlc);
            int plain = (ext ? 67 : 47) + 8 * dlc;
            assert_int_equal((int)bound - plain, ((ext ? 54 : 34) + 8 * dlc - 1) / 4);
            int worst = 0;
            for (int trial = 0; trial < 20000; trial++) {
                uint8_t data[8];
                uint32_t r = rnd();
                /* runs of equal bits force stuffing: mostly all-0 / all-1 bytes */
                for (int i = 0; i < 8; i++)
                    data[i] = (rnd() & 3U) ? ((rnd() & 1U) ? 0x00U : 0xFFU) : (uint8_t)rnd();
                uint32_t id = (r & 1U) ? 0U : (rnd() & (ext ? 0x1FFFFFFFU : 0x7FFU));
                int bits = wire_bits(ext, false, id, dlc, data);
                assert_true(bits >= plain);
                assert_true(bits <= (int)bound);
                if (bits > worst)
                    worst = bits;
            }
            /* Nibble patterns (each 4 bits all 0 or all 1) force a stuff bit
             * every 4 bits in the data: the search reaches near the bound. */
            for (uint32_t pat = 0; pat < (1U << (2 * dlc)) && pat < 65536U; pat++) {
                uint8_t data[8] = { 0 };
                for (int i = 0; i < dlc; i++)
                    data[i] = (uint8_t)(((pat >> (2 * i)) & 1U ? 0xF0U : 0) | ((pat >> (2 * i + 1)) & 1U ? 0x0FU : 0));
                for (uint32_t id = 0; id < 4; id++) {
                    uint32_t ident = ext ? (id ? 0x1FFFFFFFU >> id : 0U) : (id ? 0x7FFU >> id : 0U);
                    int bits = wire_bits(ext, false, ident, dlc, data);
                    assert_true(bits <= (int)bound);
                    if (bits > worst)
                        worst = bits;
                }
            }
            print_message("%s dlc %u: worst found %d, bound %u, unstuffed %d\n", ext ? "29-bit" : "11-bit",
                          dlc, worst, bound, plain);
            assert_true(worst > plain);
            assert_true(worst >= (int)bound - 6); /* and the bound is not far above what occurs */
        }
    }
}

/* Every 11-bit id with no data: exhaustively, none beats the bound. */
static void test_bound_holds_for_every_11bit_id(void **state)
{
    (void)state;
    int worst = 0;
    for (uint32_t id = 0; id < 0x800U; id++)
        for (int rtr = 0; rtr <= 1; rtr++) {
            int bits = wire_bits(false, rtr, id, 0, NULL);
            assert_true(bits <= (int)busload_frame_bits(false, rtr, 0));
            if (bits > worst)
                worst = bits;
        }
    print_message("11-bit, no data: worst real %d bits, bound %u\n", worst, busload_frame_bits(false, false, 0));
}

/* ---- the machine's traffic ------------------------------------------------------ */
/* The same traffic, added up here from the frame sizes (bits per second). */
static double reference_bps(uint32_t telemetry_ms)
{
    const double b1 = 65, b6 = 115, b8 = 135; /* 1, 6 and 8 data bytes, 11-bit */
    return 1000.0 * (b1 /* SYNC */ + b6 /* DRIVE_CMD */ + b8 /* SENSOR */)
           + 1000.0 / telemetry_ms * 2.0 * b8  /* TELEM_FORCE + TELEM_MOTION */
           + 10.0 * b8                         /* STATUS, every 100 ms */
           + 10.0 * b1 + 10.0 * b1;            /* controller and plant heartbeats */
}

static void test_machine_load_at_1_mbit(void **state)
{
    (void)state;
    busload_machine_cfg_t cfg;
    busload_machine_defaults(&cfg);
    assert_int_equal(cfg.telemetry_period_ms, param_table[PARAM_TELEMETRY_PERIOD_MS].def);
    busload_t bl;
    assert_int_equal(busload_machine(&bl, &cfg), 0);
    double want = reference_bps(cfg.telemetry_period_ms);
    assert_true((double)busload_bits_per_s(&bl) >= want);
    assert_true((double)busload_bits_per_s(&bl) <= want + bl.count); /* rounding up only */
    uint32_t ppm = busload_ppm(&bl, 1000000U);
    print_message("default traffic at 1 Mbit/s: %.1f %% (%u streams)\n", ppm / 1e4, bl.count);
    assert_true(ppm < BUSLOAD_LIMIT_PPM); /* the budget: under half the bus */
    assert_true(ppm >= (uint32_t)(want)); /* 1 bit/s at 1 Mbit/s is 1 ppm */
}

static void test_telemetry_decimated_to_fit(void **state)
{
    (void)state;
    busload_machine_cfg_t cfg;
    busload_machine_defaults(&cfg);
    cfg.telemetry_period_ms = 1; /* every tick: 58.8 % of 1 Mbit/s */
    busload_t bl;
    assert_int_equal(busload_machine(&bl, &cfg), 0);
    assert_true(busload_ppm(&bl, 1000000U) > BUSLOAD_LIMIT_PPM);
    /* the reference: the smallest period whose load fits */
    for (uint32_t rate = 600000; rate <= 1000000; rate += 100000) {
        uint32_t want = 0;
        for (uint32_t p = 1; p <= 1000 && want == 0; p++)
            if (reference_bps(p) / rate <= 0.5)
                want = p;
        uint32_t got = busload_fit_telemetry_ms(&cfg, rate, BUSLOAD_LIMIT_PPM, 1000);
        print_message("%u kbit/s: telemetry every %u ms\n", rate / 1000, got);
        assert_int_equal(got, want);
    }
    assert_int_equal(busload_fit_telemetry_ms(&cfg, 1000000U, BUSLOAD_LIMIT_PPM, 1000), 2);
    /* 500 kbit/s: SYNC + DRIVE_CMD + SENSOR alone are 63 %: nothing fits */
    assert_int_equal(busload_fit_telemetry_ms(&cfg, 500000U, BUSLOAD_LIMIT_PPM, 1000), 0);
    /* a period already long enough is kept */
    cfg.telemetry_period_ms = 10;
    assert_int_equal(busload_fit_telemetry_ms(&cfg, 1000000U, BUSLOAD_LIMIT_PPM, 1000), 10);
}

static void test_add_refuses_bad_streams(void **state)
{
    (void)state;
    busload_t bl;
    busload_init(&bl);
    busload_stream_t s = { .name = "x", .id = 0x100, .dlc = 9, .period_us = 1000 };
    assert_int_equal(busload_add(&bl, &s), -1);
    s.dlc = 8;
    s.period_us = 0;
    assert_int_equal(busload_add(&bl, &s), -1);
    s.period_us = 1000;
    for (int i = 0; i < BUSLOAD_MAX_STREAMS; i++)
        assert_int_equal(busload_add(&bl, &s), 0);
    assert_int_equal(busload_add(&bl, &s), -1);
    assert_int_equal(busload_ppm(&bl, 0), UINT32_MAX);
    busload_machine_cfg_t cfg;
    busload_machine_defaults(&cfg);
    cfg.tick_us = 0;
    assert_int_equal(busload_machine(&bl, &cfg), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_published_worst_cases),
        cmocka_unit_test(test_bound_holds_for_real_frames),
        cmocka_unit_test(test_bound_holds_for_every_11bit_id),
        cmocka_unit_test(test_machine_load_at_1_mbit),
        cmocka_unit_test(test_telemetry_decimated_to_fit),
        cmocka_unit_test(test_add_refuses_bad_streams),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
