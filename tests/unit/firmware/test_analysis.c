/* test_analysis.c - peak, strength, break point and quality bits against double references. */
#include <setjmp.h>            /* for cmocka.h */
#include <stdarg.h>            /* for cmocka.h */
#include <stddef.h>            /* for cmocka.h */
#include <cmocka.h>            /* the test framework */
#include <math.h>              /* fabs, round */
#include <stdint.h>            /* int32_t */
#include <stdlib.h>            /* abs */
#include "firmware/analysis.h" /* under test */

/* the paper's specimen: 5 x 2 mm neck, 50 mm between the grips, 10 kN cell;
 * the default test method (params.def), no frame compliance */
static const analysis_cfg_t cfg = {
    .neck_width_um = 5000, .thickness_um = 2000, .gauge_length_um = 50000,
    .capacity_N = 10000, .verified_min_pct_x100 = 100,
    .activation_mN = 1000, .modulus_method = ANALYSIS_MODULUS_CHORD, .strain_lo_ppm = 500, .strain_hi_ppm = 2500,
    .force_lo_mN = 1000, .force_hi_mN = 5000, .yield_dip_pct_x100 = 200, .yield_offset_ppm = 2000,
};

/* A brittle curve: 12 N/mm from the preload, 83.33 nm per tick, noise of a
 * few mN on the raw force, then the fracture. */
static void run_curve(analysis_t *a, double peak_mN, uint32_t *break_tick)
{
    analysis_begin(a, 1000);
    uint32_t t = 1000;
    double f = 0;
    int i = 0;
    for (; f < peak_mN; i++, t++) {
        double ext = 83.333 * i;
        f = 0.012 * ext;
        int32_t noise = (i % 5) - 2;
        analysis_sample_t s = {
            .tick = t, .force_mN = (int32_t)round(f) + noise, .force_filt_mN = (int32_t)round(f - 3.5),
            .position_nm = 2000000 + (int32_t)round(ext), .extension_nm = (int32_t)round(ext),
        };
        analysis_sample(a, &s);
    }
    *break_tick = t - 1;
    /* after the fracture: raw force gone, the filtered falls by 1/8 per reading */
    for (int k = 1; k <= 3; k++, t++) {
        analysis_sample_t s = {
            .tick = t, .force_mN = 1, .force_filt_mN = (int32_t)round(f * (8 - k) / 8.0),
            .position_nm = 2000000 + (int32_t)round(83.333 * (i + k)), .extension_nm = (int32_t)round(83.333 * (i + k)),
        };
        analysis_sample(a, &s);
    }
}

static void test_results_of_a_brittle_test(void **state)
{
    (void)state;
    analysis_t a;
    analysis_init(&a, &cfg);
    uint32_t break_tick;
    run_curve(&a, 10900.0, &break_tick);
    analysis_finish(&a, PROTO_METHOD_BREAK_SHARP);
    assert_true(a.final);
    const analysis_result_t *r = a.res;

    double peak = r[PROTO_RES_PEAK_FORCE].value;
    assert_true(peak >= 10900.0 - 3.5 - 1 && peak <= 10900.0 + 83.333 * 0.012 + 1);
    /* strength: N / m^2 from mN / (um * um) */
    double want_pa = peak * 1e-3 / (5000e-6 * 2000e-6);
    assert_true(fabs(r[PROTO_RES_TENSILE_STRENGTH].value - want_pa) <= 0.5);
    assert_int_equal(r[PROTO_RES_TENSILE_STRENGTH].method, PROTO_METHOD_PEAK_OVER_AREA);
    /* the break point is the last sample before the fall of the raw force */
    assert_int_equal(r[PROTO_RES_TEST_TIME].value, (int32_t)(break_tick - 1000));
    double ext_break = r[PROTO_RES_ELONGATION_AT_BREAK].value;
    assert_true(fabs(ext_break - 83.333 * (break_tick - 1000)) <= 1.0);
    assert_true(fabs(r[PROTO_RES_STRAIN_AT_BREAK].value - ext_break / 50000e3 * 1e6) <= 0.5);
    /* the filtered force of the break point: the peak's own footing */
    assert_true(r[PROTO_RES_FORCE_AT_BREAK].value > 10890);
    assert_true(r[PROTO_RES_FORCE_AT_BREAK].value <= r[PROTO_RES_PEAK_FORCE].value);
    assert_int_equal(r[PROTO_RES_FORCE_AT_BREAK].method, PROTO_METHOD_BREAK_SHARP);
    /* the peak of the filtered force is its last whole reading here */
    assert_int_equal(r[PROTO_RES_POSITION_AT_PEAK].value, 2000000 + r[PROTO_RES_ELONGATION_AT_PEAK].value);
    assert_true(fabs(r[PROTO_RES_ELONGATION_AT_PEAK].value - ext_break) <= 1.0);

    /* quality: 10.9 N is below the verified 1 % of 10 kN (100 N) */
    uint8_t below = PROTO_QUALITY_VALID | PROTO_QUALITY_BELOW_RANGE;
    uint8_t xhead = PROTO_QUALITY_VALID | PROTO_QUALITY_CROSSHEAD;
    assert_int_equal(r[PROTO_RES_PEAK_FORCE].quality, below);
    assert_int_equal(r[PROTO_RES_TENSILE_STRENGTH].quality, below);
    assert_int_equal(r[PROTO_RES_FORCE_AT_BREAK].quality, below);
    assert_int_equal(r[PROTO_RES_STRAIN_AT_BREAK].quality, xhead);
    assert_int_equal(r[PROTO_RES_ELONGATION_AT_BREAK].quality, xhead);
    assert_int_equal(r[PROTO_RES_ELONGATION_AT_PEAK].quality, xhead);
    assert_int_equal(r[PROTO_RES_POSITION_AT_PEAK].quality, PROTO_QUALITY_VALID);
    assert_int_equal(r[PROTO_RES_TEST_TIME].quality, PROTO_QUALITY_VALID);
    assert_int_equal(r[PROTO_RES_TEST_TIME].method, PROTO_METHOD_CLOCK);
    /* the modulus: 12 N/mm over 50 mm / 10 mm^2 = 60 MPa = 60 000 kPa, the
     * chord by default; below the verified range, from crosshead travel (no
     * compliance configured, no toe compensation) */
    assert_int_equal(r[PROTO_RES_MODULUS].method, PROTO_METHOD_CHORD);
    assert_int_equal(r[PROTO_RES_MODULUS].quality, below | PROTO_QUALITY_CROSSHEAD);
    assert_true(fabs(r[PROTO_RES_MODULUS].value - 60000.0) <= 60.0);
    /* a straight brittle curve has no yield: no local maximum before the break
     * and the offset line never meets it; tried, not valid */
    assert_int_equal(r[PROTO_RES_YIELD_STRESS].method, PROTO_METHOD_OFFSET);
    assert_int_equal(r[PROTO_RES_YIELD_STRESS].quality & PROTO_QUALITY_VALID, 0);
    assert_int_equal(r[PROTO_RES_STRAIN_AT_YIELD].quality & PROTO_QUALITY_VALID, 0);
    /* the line through the origin: no toe */
    assert_int_equal(r[PROTO_RES_TOE_OFFSET].method, PROTO_METHOD_TOE);
    assert_true(r[PROTO_RES_TOE_OFFSET].quality & PROTO_QUALITY_VALID);
    assert_true(abs(r[PROTO_RES_TOE_OFFSET].value) <= 200);
}

static void test_verified_range_edge(void **state)
{
    (void)state;
    /* 1 % of 10 kN = 100 000 mN */
    assert_true(analysis_below_range(&cfg, 99999));
    assert_false(analysis_below_range(&cfg, 100000));
    analysis_cfg_t small = cfg;
    small.capacity_N = 50;           /* a 50 N cell */
    small.verified_min_pct_x100 = 200; /* verified from 2 % = 1 N */
    assert_true(analysis_below_range(&small, 999));
    assert_false(analysis_below_range(&small, 1000));
    analysis_t a;
    analysis_init(&a, &small);
    uint32_t bt;
    run_curve(&a, 10900.0, &bt);
    analysis_finish(&a, PROTO_METHOD_BREAK_DROP);
    assert_int_equal(a.res[PROTO_RES_PEAK_FORCE].quality, PROTO_QUALITY_VALID);
    assert_int_equal(a.res[PROTO_RES_FORCE_AT_BREAK].method, PROTO_METHOD_BREAK_DROP);
}

static void test_strength_saturates_and_nothing_without_samples(void **state)
{
    (void)state;
    analysis_cfg_t tiny = cfg;
    tiny.neck_width_um = 1;
    tiny.thickness_um = 1;
    analysis_t a;
    analysis_init(&a, &tiny);
    analysis_begin(&a, 0);
    analysis_sample_t s = { .tick = 1, .force_mN = 5000000, .force_filt_mN = 5000000 };
    analysis_sample(&a, &s);
    analysis_finish(&a, PROTO_METHOD_BREAK_DROP);
    assert_int_equal(a.res[PROTO_RES_TENSILE_STRENGTH].value, INT32_MAX); /* 5e15 Pa clipped */

    analysis_init(&a, &cfg);
    analysis_begin(&a, 0);
    analysis_finish(&a, PROTO_METHOD_BREAK_DROP);
    assert_true(a.final);
    for (int i = 0; i < PROTO_RES_COUNT; i++)
        assert_int_equal(a.res[i].quality, 0);
    /* an aborted test leaves no results, and later samples are ignored */
    analysis_begin(&a, 0);
    analysis_abort(&a);
    analysis_sample(&a, &s);
    assert_false(a.final);
    assert_int_equal(a.samples, 0);
}

static void test_history_is_bounded(void **state)
{
    (void)state;
    analysis_t a;
    analysis_init(&a, &cfg);
    analysis_begin(&a, 0);
    /* a long ductile-ish test: 100 000 samples, a big fall early, a small one at the end */
    for (uint32_t t = 1; t <= 100000; t++) {
        int32_t f = t == 500 ? 0 : (t > 99990 ? 50000 - (int32_t)(t - 99990) * 100 : 50000);
        analysis_sample_t s = { .tick = t, .force_mN = f, .force_filt_mN = f, .extension_nm = (int32_t)t };
        analysis_sample(&a, &s);
    }
    analysis_finish(&a, PROTO_METHOD_BREAK_DROP);
    /* only the last ANALYSIS_HISTORY samples count for the break point */
    int32_t ext = a.res[PROTO_RES_ELONGATION_AT_BREAK].value;
    assert_true(ext > 100000 - ANALYSIS_HISTORY && ext >= 99990);
    assert_int_equal(sizeof a.hist / sizeof a.hist[0], ANALYSIS_HISTORY);
}

/* analysis_cfg_equal tells every field apart (the controller finishes a
 * result set at once only when the configuration really changes). */
static void test_cfg_equal_sees_every_field(void **state)
{
    (void)state;
    const analysis_cfg_t base = {
        .neck_width_um = 5000, .thickness_um = 2000, .gauge_length_um = 50000, .capacity_N = 10000,
        .verified_min_pct_x100 = 100, .compliance_nm_per_kN = 50000, .activation_mN = 1000,
        .modulus_method = ANALYSIS_MODULUS_CHORD, .strain_lo_ppm = 500, .strain_hi_ppm = 2500,
        .force_lo_mN = 1000, .force_hi_mN = 5000, .toe_compensation = ANALYSIS_TOE_DETECTED,
        .yield_dip_pct_x100 = 200, .yield_offset_ppm = 2000,
    };
    analysis_cfg_t c = base;
    assert_true(analysis_cfg_equal(&base, &c));
    int32_t *fields[] = { &c.neck_width_um, &c.thickness_um, &c.gauge_length_um, &c.capacity_N,
                          &c.verified_min_pct_x100, &c.compliance_nm_per_kN, &c.activation_mN,
                          &c.strain_lo_ppm, &c.strain_hi_ppm, &c.force_lo_mN, &c.force_hi_mN,
                          &c.yield_dip_pct_x100, &c.yield_offset_ppm };
    for (size_t i = 0; i < sizeof fields / sizeof fields[0]; i++) {
        c = base;
        *fields[i] += 1;
        assert_false(analysis_cfg_equal(&base, &c));
    }
    c = base;
    c.modulus_method = ANALYSIS_MODULUS_REGRESSION;
    assert_false(analysis_cfg_equal(&base, &c));
    c = base;
    c.toe_compensation = ANALYSIS_TOE_OFF;
    assert_false(analysis_cfg_equal(&base, &c));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_results_of_a_brittle_test),
        cmocka_unit_test(test_verified_range_edge),
        cmocka_unit_test(test_strength_saturates_and_nothing_without_samples),
        cmocka_unit_test(test_history_is_bounded),
        cmocka_unit_test(test_cfg_equal_sees_every_field),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
