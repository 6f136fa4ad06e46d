/* test_plant_loadcell.c - load cell and ADC: counts against the formula, rails, noise statistics. */
#include <setjmp.h>                    /* jmp_buf, for cmocka */
#include <stdarg.h>                    /* va_list, for cmocka */
#include <stddef.h>                    /* size_t, for cmocka */
#include <stdint.h>                    /* int32_t */
#include <cmocka.h>                    /* test runner and asserts */
#include <math.h>                      /* ceil, erf, fabs, floor, llroundl, sqrt, NAN */
#include "firmware/params.h"           /* the controller's calibration defaults */
#include "host/plant/plant_loadcell.h" /* the unit under test */
#include "tests/test_util.h"           /* assert_close */

/* The 10 kN cell of the defaults: 2 mV/V at 5 V, gain 128, +/-2.5 V, 24 bits. */
static const plant_loadcell_config_t cell = {
    .capacity_n = 10000.0, .sensitivity_v_per_v = 2e-3, .excitation_v = 5.0, .offset_v = 0.0,
    .gain = 128.0, .vref_v = 2.5, .bits = 24, .noise_rms_v = 0.0,
};

/* The test's own formula, in long double. */
static long long counts_for(const plant_loadcell_config_t *c, long double force_n)
{
    long double v = force_n / c->capacity_n * c->sensitivity_v_per_v * c->excitation_v + c->offset_v;
    return llroundl(v * c->gain / c->vref_v * (long double)(1L << (c->bits - 1)));
}

static void counts_follow_the_formula(void **state)
{
    (void)state;
    plant_loadcell_t lc;
    plant_loadcell_init(&lc, &cell, 1);
    const double forces[] = { 0.0, 1e-3, 0.0123, 1.0, 10.9, -3.3, 123.456, 5000.0, -9999.0, 10000.0 };
    for (size_t i = 0; i < sizeof forces / sizeof forces[0]; i++) {
        plant_adc_sample_t s = plant_loadcell_sample(&lc, forces[i]);
        assert_int_equal(s.counts, counts_for(&cell, forces[i]));
        assert_false(s.saturated);
    }
    /* a 0.5 uV bridge offset is 215 counts at gain 128 */
    plant_loadcell_config_t off = cell;
    off.offset_v = 0.5e-6;
    plant_loadcell_t lo;
    plant_loadcell_init(&lo, &off, 1);
    assert_int_equal(plant_loadcell_sample(&lo, 0.0).counts, counts_for(&off, 0.0));
    assert_int_equal(plant_loadcell_sample(&lo, 0.0).counts, 215);
}

/* Resolution of the default cell, and the firmware's default calibration
 * (counts at the span force) agrees with what this cell reads. */
static void default_cell_matches_firmware_calibration(void **state)
{
    (void)state;
    double n_per_count = cell.capacity_n /
                         (cell.sensitivity_v_per_v * cell.excitation_v * cell.gain / cell.vref_v * 8388608.0);
    assert_close(plant_loadcell_n_per_count(&cell), n_per_count, 1e-15);
    assert_true(n_per_count > 2.3e-3 && n_per_count < 2.4e-3); /* 2.33 mN */
    double span_n = param_table[PARAM_CAL_SPAN_MN].def * 1e-3;
    plant_adc_sample_t s = plant_loadcell_convert(&cell, plant_loadcell_bridge_v(&cell, span_n));
    assert_int_equal(s.counts, param_table[PARAM_CAL_SPAN_COUNTS].def);
    s = plant_loadcell_convert(&cell, plant_loadcell_bridge_v(&cell, 0.0));
    assert_int_equal(s.counts, param_table[PARAM_CAL_ZERO_COUNTS].def);
}

/* Beyond the rails the reading holds there and says so. */
static void saturates_at_the_rails(void **state)
{
    (void)state;
    plant_adc_sample_t s = plant_loadcell_convert(&cell, 1.0); /* 1 V at the bridge */
    assert_int_equal(s.counts, 8388607);
    assert_true(s.saturated);
    s = plant_loadcell_convert(&cell, -1.0);
    assert_int_equal(s.counts, -8388608);
    assert_true(s.saturated);
    /* full scale is vref / gain = 19.5 mV, 1.95 times the capacity's 10 mV */
    s = plant_loadcell_convert(&cell, plant_loadcell_bridge_v(&cell, 19000.0));
    assert_false(s.saturated);
    s = plant_loadcell_convert(&cell, plant_loadcell_bridge_v(&cell, 19600.0));
    assert_true(s.saturated);
    plant_loadcell_config_t c16 = cell;
    c16.bits = 16;
    s = plant_loadcell_convert(&c16, 1.0);
    assert_int_equal(s.counts, 32767);
    s = plant_loadcell_convert(&c16, -1.0);
    assert_int_equal(s.counts, -32768);
    s = plant_loadcell_convert(&c16, plant_loadcell_bridge_v(&c16, 100.0));
    assert_int_equal(s.counts, counts_for(&c16, 100.0));
    s = plant_loadcell_convert(&cell, NAN);
    assert_true(s.saturated);
}

/* Noise: over N samples at zero force the mean sits at the offset and the
 * spread is the input-referred rms times the gain in counts, plus the
 * quantisation's 1/12 count^2; both within 5 standard errors. And the shape is
 * the normal's: the share of readings in a band of whole counts around the
 * mean is the normal probability of the band widened by half a count each way
 * (erf), within 5 standard errors. */
static void noise_statistics(void **state)
{
    (void)state;
    plant_loadcell_config_t c = cell;
    c.offset_v = 0.5e-6;
    c.noise_rms_v = 0.02e-6;
    plant_loadcell_t lc;
    plant_loadcell_init(&lc, &c, 12345);
    const int n = 200000;
    double counts_per_v = c.gain / c.vref_v * 8388608.0;
    double mu = c.offset_v * counts_per_v;                  /* 214.7 counts */
    double sigma_n = c.noise_rms_v * counts_per_v;          /* 8.59 counts */
    double sigma = sqrt(sigma_n * sigma_n + 1.0 / 12.0);
    double lo = ceil(mu - sigma), hi = floor(mu + sigma);   /* whole counts */
    double sum = 0.0, sum2 = 0.0;
    int inside = 0;
    for (int i = 0; i < n; i++) {
        double x = plant_loadcell_sample(&lc, 0.0).counts;
        sum += x;
        sum2 += x * x;
        if (x >= lo && x <= hi)
            inside++;
    }
    double mean = sum / n;
    double sd = sqrt((sum2 - n * mean * mean) / (n - 1));
    assert_close(mean, mu, 5.0 * sigma / sqrt(n));
    assert_close(sd, sigma, 5.0 * sigma / sqrt(2.0 * n));
    double p = 0.5 * (erf((hi + 0.5 - mu) / (sigma_n * sqrt(2.0))) -
                      erf((lo - 0.5 - mu) / (sigma_n * sqrt(2.0))));
    assert_true(p > 0.6 && p < 0.75); /* about the 68 % of +/-1 sigma */
    assert_close((double)inside / n, p, 5.0 * sqrt(p * (1.0 - p) / n));
    assert_close(plant_loadcell_counts_per_v(&c), counts_per_v, 1e-6);
}

/* The same seed reads the same numbers; another seed other numbers. */
static void noise_is_reproducible(void **state)
{
    (void)state;
    plant_loadcell_config_t c = cell;
    c.noise_rms_v = 0.02e-6;
    plant_loadcell_t a, b, other;
    plant_loadcell_init(&a, &c, 7);
    plant_loadcell_init(&b, &c, 7);
    plant_loadcell_init(&other, &c, 8);
    int differ = 0;
    for (int i = 0; i < 1000; i++) {
        int32_t ca = plant_loadcell_sample(&a, 10.0).counts;
        assert_int_equal(ca, plant_loadcell_sample(&b, 10.0).counts);
        differ += ca != plant_loadcell_sample(&other, 10.0).counts;
    }
    assert_true(differ > 900);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(counts_follow_the_formula),
        cmocka_unit_test(default_cell_matches_firmware_calibration),
        cmocka_unit_test(saturates_at_the_rails),
        cmocka_unit_test(noise_statistics),
        cmocka_unit_test(noise_is_reproducible),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
