/* test_acquire.c - calibration, position, tare, filter, extension against double references. */
#include <setjmp.h>           /* for cmocka.h */
#include <stdarg.h>           /* for cmocka.h */
#include <stddef.h>           /* for cmocka.h */
#include <cmocka.h>           /* the test framework */
#include <math.h>             /* fabs, floor, sqrt, log, cos */
#include <stdint.h>           /* int32_t */
#include "firmware/acquire.h" /* under test */

/* params.def defaults: 10 kN at 4 294 967 counts, 5 mm lead, 2^20 counts/rev */
static const acq_cfg_t defaults = {
    .cal_zero_counts = 0, .cal_span_counts = 4294967, .cal_span_mN = 10000000,
    .lead_nm = 5000000, .counts_per_rev = 1048576, .compliance_nm_per_kN = 50000, .tare_samples = 200,
};

static uint32_t lcg = 1U;
static double uniform01(void)
{
    lcg = lcg * 1664525U + 1013904223U;
    return ((lcg >> 8) + 0.5) / 16777216.0;
}
static double gauss(void)
{
    return sqrt(-2.0 * log(uniform01())) * cos(6.283185307179586 * uniform01());
}

static hal_sample_t sample(int32_t adc, int32_t enc, uint8_t seq)
{
    return (hal_sample_t){ .adc_counts = adc, .encoder_counts = enc, .seq = seq, .fresh = true };
}

static void test_force_calibration_matches_double(void **state)
{
    (void)state;
    const acq_cfg_t cals[] = {
        defaults,
        { .cal_zero_counts = -12345, .cal_span_counts = 3000000, .cal_span_mN = 5000000, .counts_per_rev = 1 },
        { .cal_zero_counts = 8000000, .cal_span_counts = -8000000, .cal_span_mN = 2000000000, .counts_per_rev = 1 },
        { .cal_zero_counts = 100, .cal_span_counts = 101, .cal_span_mN = 1, .counts_per_rev = 1 },
    };
    for (unsigned c = 0; c < sizeof cals / sizeof cals[0]; c++) {
        const acq_cfg_t *k = &cals[c];
        double scale = (double)k->cal_span_mN / ((double)k->cal_span_counts - k->cal_zero_counts);
        for (int32_t counts = -8388608; counts <= 8388607; counts += 997) {
            double want = ((double)counts - k->cal_zero_counts) * scale;
            double got = acq_force_mN(k, counts);
            if (want > 2147483647.0 || want < -2147483648.0)
                continue; /* saturation is tested below */
            assert_true(fabs(got - want) <= 0.5 + 1e-9 * fabs(want));
        }
    }
    /* one count of the default cell is 2.33 mN; the span lands on the span */
    assert_int_equal(acq_force_mN(&defaults, 1), 2);
    assert_int_equal(acq_force_mN(&defaults, 4294967), 10000000);
    assert_int_equal(acq_force_mN(&defaults, -4294967), -10000000);
    /* 8 MN over one count saturates instead of wrapping */
    acq_cfg_t steep = { .cal_zero_counts = 0, .cal_span_counts = 1, .cal_span_mN = 2000000000, .counts_per_rev = 1 };
    assert_int_equal(acq_force_mN(&steep, 8388607), INT32_MAX);
    assert_int_equal(acq_force_mN(&steep, -8388608), INT32_MIN);
}

static void test_position_matches_double(void **state)
{
    (void)state;
    const int32_t leads[] = { 5000000, 100000, 100000000, 3141593 };
    const int32_t cprs[] = { 1048576, 16, 1073741824, 10000 };
    for (unsigned i = 0; i < 4; i++) {
        acq_cfg_t k = defaults;
        k.lead_nm = leads[i];
        k.counts_per_rev = cprs[i];
        for (int64_t c = INT32_MIN; c <= INT32_MAX; c += 7777777) {
            double want = (double)c * k.lead_nm / k.counts_per_rev;
            int32_t got = acq_position_nm(&k, (int32_t)c);
            if (want > 2147483647.0)
                assert_int_equal(got, INT32_MAX);
            else if (want < -2147483648.0)
                assert_int_equal(got, INT32_MIN);
            else
                assert_true(fabs(got - want) <= 0.5 + 1e-9);
        }
    }
    /* 4.768 nm per count by default; 2^20 counts are exactly one 5 mm turn */
    assert_int_equal(acq_position_nm(&defaults, 1), 5);
    assert_int_equal(acq_position_nm(&defaults, 1048576), 5000000);
    assert_int_equal(acq_position_nm(&defaults, -3), -14); /* -14.305 */
}

static void test_tare_is_the_rounded_mean(void **state)
{
    (void)state;
    acq_t a;
    assert_int_equal(acq_init(&a, &defaults), ACQ_OK);
    acq_tare_begin(&a);
    double sum = 0;
    for (int i = 0; i < 200; i++) {
        int32_t counts = 215 + (i % 7) - 3; /* ~500 mN of offset, wobbling */
        hal_sample_t s = sample(counts, 0, (uint8_t)i);
        assert_false(acq_tare_done(&a));
        acq_tick(&a, &s);
        sum += acq_force_mN(&defaults, counts);
    }
    assert_true(acq_tare_done(&a));
    assert_true(a.tared);
    assert_int_equal(a.tare_mN, (int32_t)floor(sum / 200.0 + 0.5));
    hal_sample_t s = sample(215 + 4294967 / 100, 0, 8); /* +100 N */
    acq_tick(&a, &s);
    assert_int_equal(a.force_mN, a.force_cal_mN - a.tare_mN);
    assert_true(fabs(a.force_mN - 100000.0) < 3.0);
}

static void test_filter_step_and_noise(void **state)
{
    (void)state;
    acq_t a;
    acq_init(&a, &defaults);
    int32_t ten_n = 4294967 / 1000; /* counts of 10 N */
    hal_sample_t s = sample(ten_n, 0, 0);
    for (int i = 0; i < 20; i++)
        acq_tick(&a, &s);
    int32_t full = a.force_filt_mN;
    assert_int_equal(full, a.force_mN);
    /* a fracture: the force falls to zero at once; the average falls by 1/8 per reading */
    s.adc_counts = 0;
    for (int i = 1; i <= ACQ_FILTER_LEN; i++) {
        acq_tick(&a, &s);
        assert_true(fabs(a.force_filt_mN - full * (double)(ACQ_FILTER_LEN - i) / ACQ_FILTER_LEN) <= 1.0);
    }
    assert_int_equal(a.force_filt_mN, 0);

    /* 20 mN rms noise (the plant's default): about 20/sqrt(8) = 7.1 mN after the filter */
    double sr = 0, sf = 0;
    int n = 20000;
    for (int i = 0; i < n; i++) {
        s.adc_counts = ten_n + (int32_t)floor(20.0 / (10000000.0 / 4294967) * gauss() + 0.5);
        acq_tick(&a, &s);
        if (i >= ACQ_FILTER_LEN) {
            sr += (a.force_mN - full) * (double)(a.force_mN - full);
            sf += (a.force_filt_mN - full) * (double)(a.force_filt_mN - full);
        }
    }
    double raw_rms = sqrt(sr / (n - ACQ_FILTER_LEN)), filt_rms = sqrt(sf / (n - ACQ_FILTER_LEN));
    assert_in_range((int)raw_rms, 18, 22);
    assert_true(filt_rms > 6.0 && filt_rms < 8.2);
    print_message("noise: raw %.1f mN rms, filtered %.1f mN rms\n", raw_rms, filt_rms);
}

static void test_extension_subtracts_frame_compliance(void **state)
{
    (void)state;
    acq_t a;
    acq_init(&a, &defaults);
    hal_sample_t s = sample(43, 1000, 0); /* 0.1 N preload at 4.77 um */
    acq_tick(&a, &s);
    assert_int_equal(a.extension_nm, 0);
    acq_zero_extension(&a);
    int32_t f0 = a.force_mN, p0 = a.position_nm;
    for (int i = 1; i < 50; i++) {
        s = sample(43 + i * 4000, 1000 + i * 20000, (uint8_t)i);
        acq_tick(&a, &s);
        double travel = (double)a.position_nm - p0;
        double frame = ((double)a.force_mN - f0) * 50000.0 / 1e6; /* mN * nm/kN */
        assert_true(fabs(a.extension_nm - (travel - frame)) <= 0.5 + 1e-9);
    }
    assert_true(a.extension_nm > 0);
}

static void test_stale_samples_and_sequence_gaps(void **state)
{
    (void)state;
    acq_t a;
    acq_init(&a, &defaults);
    assert_false(a.seen);
    hal_sample_t s = sample(1000, 2000, 14);
    assert_true(acq_tick(&a, &s));
    int32_t f = a.force_mN;
    s.fresh = false;
    s.adc_counts = 99999;
    for (uint32_t i = 1; i <= 5; i++) {
        assert_false(acq_tick(&a, &s));
        assert_int_equal(a.stale_ticks, i);
        assert_int_equal(a.force_mN, f); /* held, not taken from a stale sample */
    }
    s = sample(1000, 2000, 15);
    acq_tick(&a, &s);
    s = sample(1000, 2000, 0); /* 15 -> 0 wraps without a gap */
    acq_tick(&a, &s);
    assert_int_equal(a.seq_gaps, 0);
    s = sample(1000, 2000, 3); /* 1 and 2 lost */
    acq_tick(&a, &s);
    assert_int_equal(a.seq_gaps, 2);
    assert_int_equal(a.stale_ticks, 0);
    assert_int_equal(a.samples, 4);
}

static void test_unusable_configuration_is_reported(void **state)
{
    (void)state;
    acq_t a;
    acq_cfg_t bad = defaults;
    bad.cal_span_counts = bad.cal_zero_counts;
    assert_int_equal(acq_init(&a, &bad), ACQ_E_CAL);
    assert_false(a.cal_ok);
    hal_sample_t s = sample(123456, 0, 0);
    acq_tick(&a, &s);
    assert_int_equal(a.force_mN, 0);
    bad = defaults;
    bad.counts_per_rev = 0;
    assert_int_equal(acq_configure(&a, &bad), ACQ_E_ENCODER);
    assert_int_equal(acq_configure(&a, &defaults), ACQ_OK);
    assert_true(a.cal_ok);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_force_calibration_matches_double),
        cmocka_unit_test(test_position_matches_double),
        cmocka_unit_test(test_tare_is_the_rounded_mean),
        cmocka_unit_test(test_filter_step_and_noise),
        cmocka_unit_test(test_extension_subtracts_frame_compliance),
        cmocka_unit_test(test_stale_samples_and_sequence_gaps),
        cmocka_unit_test(test_unusable_configuration_is_reported),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
