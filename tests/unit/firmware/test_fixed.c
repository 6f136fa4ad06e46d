/* test_fixed.c - saturating arithmetic and rounding division against double references. */
#include <setjmp.h>         /* for cmocka.h */
#include <stdarg.h>         /* for cmocka.h */
#include <stddef.h>         /* for cmocka.h */
#include <cmocka.h>         /* the test framework */
#include <math.h>           /* round, the reference rounding (halves away from zero) */
#include <stdint.h>         /* INT32_MAX, ... */
#include "firmware/fixed.h" /* under test */

/* The reference: the exact result in double, clipped to int32. */
static int32_t ref_sat(double x)
{
    if (x > (double)INT32_MAX) return INT32_MAX;
    if (x < (double)INT32_MIN) return INT32_MIN;
    return (int32_t)x;
}

static uint32_t lcg = 2463534242U;
static int32_t rnd32(void)
{
    lcg ^= lcg << 13; lcg ^= lcg >> 17; lcg ^= lcg << 5; /* xorshift32 */
    return (int32_t)lcg;
}

static void test_add_sub_saturate_at_the_edges(void **state)
{
    (void)state;
    assert_int_equal(fx_add_sat(INT32_MAX, 1), INT32_MAX);
    assert_int_equal(fx_add_sat(INT32_MAX - 1, 1), INT32_MAX);
    assert_int_equal(fx_add_sat(INT32_MIN, -1), INT32_MIN);
    assert_int_equal(fx_add_sat(INT32_MIN, INT32_MIN), INT32_MIN);
    assert_int_equal(fx_add_sat(INT32_MAX, INT32_MIN), -1);
    assert_int_equal(fx_sub_sat(INT32_MIN, 1), INT32_MIN);
    assert_int_equal(fx_sub_sat(INT32_MAX, -1), INT32_MAX);
    assert_int_equal(fx_sub_sat(0, INT32_MIN), INT32_MAX);
    assert_int_equal(fx_sub_sat(-1, INT32_MIN), INT32_MAX);
    assert_int_equal(fx_abs_sat(INT32_MIN), INT32_MAX);
    assert_int_equal(fx_abs_sat(-5), 5);
    for (int i = 0; i < 100000; i++) {
        int32_t a = rnd32(), b = rnd32();
        assert_int_equal(fx_add_sat(a, b), ref_sat((double)a + (double)b));
        assert_int_equal(fx_sub_sat(a, b), ref_sat((double)a - (double)b));
    }
}

static void test_mul_saturates_and_is_exact_inside(void **state)
{
    (void)state;
    assert_int_equal(fx_mul_sat(65536, 32768), INT32_MAX);    /* 2^31 */
    assert_int_equal(fx_mul_sat(-65536, 32768), INT32_MIN);   /* -2^31 fits exactly */
    assert_int_equal(fx_mul_sat(-65536, 32769), INT32_MIN);
    assert_int_equal(fx_mul_sat(INT32_MIN, -1), INT32_MAX);
    assert_int_equal(fx_mul_sat(46341, 46340), 2147441940);   /* just inside */
    for (int i = 0; i < 100000; i++) {
        int32_t a = rnd32() >> (i % 24), b = rnd32() >> (i % 16);
        /* in double a*b is exact below 2^53; anything above 2^31 saturates anyway */
        assert_int_equal(fx_mul_sat(a, b), ref_sat((double)a * (double)b));
    }
}

static void test_div_round_halves_away_from_zero(void **state)
{
    (void)state;
    assert_int_equal(fx_div_round64(5, 2), 3);
    assert_int_equal(fx_div_round64(-5, 2), -3);
    assert_int_equal(fx_div_round64(5, -2), -3);
    assert_int_equal(fx_div_round64(-5, -2), 3);
    assert_int_equal(fx_div_round64(7, 3), 2);
    assert_int_equal(fx_div_round64(8, 3), 3);
    assert_int_equal(fx_div_round64(-8, 3), -3);
    assert_int_equal(fx_div_round64(1, 3), 0);
    assert_int_equal(fx_div_round64(0, 7), 0);
    assert_int_equal(fx_div_round64(42, 0), 0); /* documented: no trap */
    assert_true(fx_div_round64(INT64_MIN, -1) == INT64_MAX);
    assert_true(fx_div_round64(INT64_MIN, 1) == INT64_MIN);
    assert_true(fx_div_round64(INT64_MAX, 1) == INT64_MAX);
    assert_true(fx_div_round64(INT64_MIN, 2) == INT64_MIN / 2);
    assert_true(fx_div_round64(INT64_MAX, INT64_MAX) == 1);
    assert_true(fx_div_round64(INT64_MAX, INT64_MIN) == -1);
    assert_true(fx_div_round64(INT64_MAX / 2, INT64_MAX) == 0);   /* just under a half */
    assert_true(fx_div_round64(INT64_MAX / 2 + 1, INT64_MAX) == 1); /* just over */
}

static void test_div_round_matches_double_reference(void **state)
{
    (void)state;
    for (int i = 0; i < 200000; i++) {
        /* |num| < 2^40, 1 <= |den| < 2^20: num/den is correctly rounded in double
         * and any non-half fraction is >= 2^-20 from a half, so round() is exact. */
        int64_t num = (int64_t)rnd32() * 256 ^ (rnd32() & 0xFF); /* * 256: a negative value may not be shifted */
        int64_t den = (rnd32() >> 12);
        if (den == 0)
            den = 1;
        if (i % 7 == 0)
            num = den * (rnd32() >> 16) + den / 2; /* provoke halves */
        int64_t want = (int64_t)round((double)num / (double)den);
        assert_true(fx_div_round64(num, den) == want);
        assert_int_equal(fx_div_round_sat(num, den), ref_sat((double)want));
    }
    assert_int_equal(fx_div_round_sat(INT64_MAX, 3), INT32_MAX);
    assert_int_equal(fx_div_round_sat(INT64_MIN, 3), INT32_MIN);
}

/* round(num / den), halves away from zero, by 128-bit arithmetic: the
 * reference for fx_div_round64's three paths (a power-of-two divisor: a
 * shift; both magnitudes below 2^32: a 32-bit divide; else 64-bit). */
static int64_t ref_div_round(int64_t num, int64_t den)
{
    __int128 n = num, d = den;
    bool neg = (n < 0) != (d < 0);
    if (n < 0) n = -n;
    if (d < 0) d = -d;
    __int128 q = n / d, r = n % d;
    if (2 * r >= d)
        q++;
    if (neg)
        q = -q;
    return q > INT64_MAX ? INT64_MAX : (q < INT64_MIN ? INT64_MIN : (int64_t)q);
}

static void test_div_round_fast_paths_match_128_bit(void **state)
{
    (void)state;
    /* powers of two: the encoder's 2^20 counts a revolution, the filter's 8 */
    assert_true(fx_div_round64(3 * 1048576 + 524288, 1048576) == 4); /* a half: away from zero */
    assert_true(fx_div_round64(-(3 * 1048576 + 524288), 1048576) == -4);
    assert_true(fx_div_round64(3 * 1048576 + 524287, 1048576) == 3);
    assert_true(fx_div_round64(-20, 8) == -3);                       /* -2.5 */
    assert_true(fx_div_round64(INT64_MIN, (int64_t)1 << 62) == -2);
    assert_true(fx_div_round64(INT64_MIN, INT64_MIN) == 1);
    assert_true(fx_div_round64(INT64_MAX, (int64_t)1 << 62) == 2);   /* 1.99999 */
    assert_true(fx_div_round64(17, 1) == 17);
    /* both below 2^32: the compliance, 11 N * 50 um/kN / 10^6 */
    assert_true(fx_div_round64(550000000, 1000000) == 550);
    assert_true(fx_div_round64(-1500000, 1000000) == -2);
    assert_true(fx_div_round64(4294967295LL, 4294967294LL) == 1);
    assert_true(fx_div_round64(2147483647LL, -4294967295LL) == 0);  /* 0.4999999998 */
    assert_true(fx_div_round64(2147483648LL, -4294967295LL) == -1); /* just over a half */
    /* just past 32 bits: the 64-bit path */
    assert_true(fx_div_round64(4294967296LL + 3, 3) == 1431655766LL);
    for (int i = 0; i < 300000; i++) {
        int64_t num = (int64_t)(((uint64_t)(uint32_t)rnd32() << 32) | (uint32_t)rnd32()) >> (i % 64);
        int64_t den;
        switch (i % 4) {
        case 0: den = (int64_t)1 << (i / 4 % 63); break;                    /* a power of two */
        case 1: den = (rnd32() >> (i / 4 % 31)) | 1; num >>= 31 - i % 2; break; /* 32-bit sides */
        case 2: den = -((int64_t)1 << (i / 4 % 63)); break;
        default: den = (int64_t)(((uint64_t)(uint32_t)rnd32() << 32) | (uint32_t)rnd32()) >> (i / 4 % 64); break;
        }
        if (den == 0)
            den = 3;
        assert_true(fx_div_round64(num, den) == ref_div_round(num, den));
    }
}

static void test_muldiv_and_q16(void **state)
{
    (void)state;
    /* the calibration shape: counts * span / span_counts */
    assert_int_equal(fx_muldiv_sat(4294967, 10000000, 4294967), 10000000);
    assert_int_equal(fx_muldiv_sat(1, 10000000, 4294967), 2);  /* 2.328 -> 2 */
    assert_int_equal(fx_muldiv_sat(3, 10000000, 4294967), 7);  /* 6.985 -> 7 */
    assert_int_equal(fx_muldiv_sat(INT32_MAX, INT32_MAX, 1), INT32_MAX);
    assert_int_equal(fx_q16_from_ratio(1, 3), 21845);          /* 21845.33 */
    assert_int_equal(fx_q16_from_ratio(2, 3), 43691);          /* 43690.67 */
    assert_int_equal(fx_mul_q16(1000, FX_Q16_ONE / 2), 500);
    assert_int_equal(fx_mul_q16(-3, FX_Q16_ONE / 2), -2);      /* -1.5 -> -2 */
    for (int i = 0; i < 100000; i++) {
        int32_t x = rnd32() >> 4, k = rnd32() >> 8;
        double want = round((double)x * (double)k / 65536.0);
        assert_int_equal(fx_mul_q16(x, k), ref_sat(want));
    }
    assert_int_equal(fx_clamp(5, -3, 3), 3);
    assert_int_equal(fx_clamp(-5, -3, 3), -3);
    assert_int_equal(fx_clamp(2, -3, 3), 2);
    assert_true(fx_clamp64(INT64_MIN, -1, 1) == -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_add_sub_saturate_at_the_edges),
        cmocka_unit_test(test_mul_saturates_and_is_exact_inside),
        cmocka_unit_test(test_div_round_halves_away_from_zero),
        cmocka_unit_test(test_div_round_matches_double_reference),
        cmocka_unit_test(test_div_round_fast_paths_match_128_bit),
        cmocka_unit_test(test_muldiv_and_q16),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
