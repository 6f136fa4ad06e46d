/* test_rng.c - the plant's random numbers: reference sequence, distributions, the libm-free log. */
#include <setjmp.h>          /* jmp_buf, for cmocka */
#include <stdarg.h>          /* va_list, for cmocka */
#include <stddef.h>          /* size_t, for cmocka */
#include <stdint.h>          /* uint64_t */
#include <cmocka.h>          /* test runner and asserts */
#include <math.h>            /* exp, fabs, log, nextafter, sqrt */
#include "lib/rng.h" /* the unit under test */
#include "tests/test_util.h" /* assert_close */

/* The published algorithms, written out again here from their definitions:
 * splitmix64 fills the state, xoshiro256** steps it. */
typedef struct { uint64_t a, b, c, d; } ref_t;

static uint64_t ref_splitmix(uint64_t *counter)
{
    *counter += 0x9E3779B97F4A7C15ULL;
    uint64_t z = *counter;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static uint64_t ref_next(ref_t *s)
{
    uint64_t m = s->b * 5U;
    uint64_t out = ((m << 7) | (m >> 57)) * 9U;
    uint64_t t = s->b << 17;
    s->c ^= s->a;
    s->d ^= s->b;
    s->b ^= s->c;
    s->a ^= s->d;
    s->c ^= t;
    s->d = (s->d << 45) | (s->d >> 19);
    return out;
}

static void matches_reference_xoshiro(void **state)
{
    (void)state;
    const uint64_t seeds[] = { 0, 1, 42, 0xFFFFFFFFFFFFFFFFULL };
    for (size_t k = 0; k < sizeof seeds / sizeof seeds[0]; k++) {
        uint64_t counter = seeds[k];
        ref_t ref;
        ref.a = ref_splitmix(&counter);
        ref.b = ref_splitmix(&counter);
        ref.c = ref_splitmix(&counter);
        ref.d = ref_splitmix(&counter);
        rng_t r;
        rng_seed(&r, seeds[k]);
        for (int i = 0; i < 10000; i++)
            assert_true(rng_next_u64(&r) == ref_next(&ref));
    }
}

/* Uniform on [0, 1): range, mean 1/2, variance 1/12 within 5 standard errors. */
static void uniform_moments(void **state)
{
    (void)state;
    rng_t r;
    rng_seed(&r, 3);
    const int n = 200000;
    double sum = 0.0, sum2 = 0.0;
    for (int i = 0; i < n; i++) {
        double u = rng_uniform(&r);
        assert_true(u >= 0.0 && u < 1.0);
        sum += u;
        sum2 += u * u;
    }
    double mean = sum / n, var = sum2 / n - mean * mean;
    assert_close(mean, 0.5, 5.0 * sqrt(1.0 / 12.0 / n));
    /* var of (u - 1/2)^2 is 1/180: the sample variance's standard error */
    assert_close(var, 1.0 / 12.0, 5.0 * sqrt(1.0 / 180.0 / n));
}

/* Standard normal: mean 0, variance 1, skewness 0, kurtosis 3, each within 5
 * of its standard errors (sqrt(1/n), sqrt(2/n), sqrt(6/n), sqrt(24/n)). */
static void gaussian_moments(void **state)
{
    (void)state;
    rng_t r;
    rng_seed(&r, 2024);
    const int n = 400000;
    double m1 = 0, m2 = 0, m3 = 0, m4 = 0;
    for (int i = 0; i < n; i++) {
        double g = rng_gaussian(&r);
        m1 += g;
        m2 += g * g;
        m3 += g * g * g;
        m4 += g * g * g * g;
    }
    m1 /= n; m2 /= n; m3 /= n; m4 /= n;
    assert_close(m1, 0.0, 5.0 * sqrt(1.0 / n));
    assert_close(m2, 1.0, 5.0 * sqrt(2.0 / n));
    assert_close(m3, 0.0, 5.0 * sqrt(15.0 / n)); /* var of g^3 is 15 */
    assert_close(m4, 3.0, 5.0 * sqrt(96.0 / n)); /* var of g^4 is 105 - 9 */
}

/* Same seed, same normals (the pair's second half included). */
static void gaussian_reproducible(void **state)
{
    (void)state;
    rng_t a, b;
    rng_seed(&a, 99);
    rng_seed(&b, 99);
    for (int i = 0; i < 1001; i++)
        assert_true(rng_gaussian(&a) == rng_gaussian(&b));
}

/* rng_log against libm over the whole double range, subnormals included:
 * within 1 ulp of libm's result (itself within about half an ulp). */
static void log_matches_libm(void **state)
{
    (void)state;
    rng_t r;
    rng_seed(&r, 5);
    for (int i = 0; i < 200000; i++) {
        double x;
        if (i % 4 == 0)
            x = rng_uniform(&r);                          /* the polar method's range */
        else
            x = exp((rng_uniform(&r) - 0.5) * 1418.0);    /* 1e-308 .. 1e308 */
        if (!(x > 0.0))
            continue;
        double want = log(x);
        double ulp = want == 0.0 ? 4.9e-324 : nextafter(fabs(want), INFINITY) - fabs(want);
        assert_close(rng_log(x), want, ulp);
    }
    const double special[] = { 1.0, 2.0, 0.5, 4.9e-324, 2.2250738585072014e-308, 1.7976931348623157e308,
                               0.70710678118654746, 0.70710678118654757, 1.0000000000000002,
                               0.99999999999999989 };
    for (size_t i = 0; i < sizeof special / sizeof special[0]; i++) {
        double want = log(special[i]);
        double ulp = want == 0.0 ? 4.9e-324 : nextafter(fabs(want), INFINITY) - fabs(want);
        assert_close(rng_log(special[i]), want, ulp);
    }
    assert_true(isnan(rng_log(0.0)));
    assert_true(isnan(rng_log(-1.0)));
    assert_true(isnan(rng_log(NAN)));
    assert_true(rng_log(INFINITY) == INFINITY);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(matches_reference_xoshiro),
        cmocka_unit_test(uniform_moments),
        cmocka_unit_test(gaussian_moments),
        cmocka_unit_test(gaussian_reproducible),
        cmocka_unit_test(log_matches_libm),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
