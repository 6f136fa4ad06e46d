/* fixed.h - saturating integer arithmetic and the fixed-point formats of the firmware.
 *
 * Everything the controller computes is an integer with its unit in its name.
 * Sums and products that could leave the int32 range saturate instead of wrapping
 * (a wrapped force or position is a wrong sign, a saturated one is only too small),
 * divisions round to nearest instead of truncating (truncation is a bias that a
 * long test integrates). int64 intermediates are allowed; no float anywhere.
 *
 * Q formats: a value "_q16" is a signed fraction with 16 fractional bits
 * (x_q16 = round(x * 65536)); fx_mul_q16() multiplies by one, rounded. */
#ifndef FIXED_H
#define FIXED_H

#include <stdbool.h> /* bool */
#include <stdint.h>  /* int32_t, int64_t, INT32_MAX, ... */

#define FX_Q16_ONE 65536 /* 1.0 in Q16 */

/* An int64 value clipped into the int32 range. */
static inline int32_t fx_sat_i32(int64_t x)
{
    if (x > INT32_MAX)
        return INT32_MAX;
    if (x < INT32_MIN)
        return INT32_MIN;
    return (int32_t)x;
}

static inline int32_t fx_add_sat(int32_t a, int32_t b)
{
    return fx_sat_i32((int64_t)a + b);
}

static inline int32_t fx_sub_sat(int32_t a, int32_t b)
{
    return fx_sat_i32((int64_t)a - b);
}

/* The full 64-bit product always fits, so only the result needs clipping. */
static inline int32_t fx_mul_sat(int32_t a, int32_t b)
{
    return fx_sat_i32((int64_t)a * b);
}

/* |x|, with |INT32_MIN| saturated to INT32_MAX. */
static inline int32_t fx_abs_sat(int32_t x)
{
    return x < 0 ? fx_sat_i32(-(int64_t)x) : x;
}

static inline int32_t fx_clamp(int32_t x, int32_t lo, int32_t hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

static inline int64_t fx_clamp64(int64_t x, int64_t lo, int64_t hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

/* num / den rounded to nearest, halves away from zero (so the result is
 * symmetric in the sign, unlike floor-based rounding). den must not be 0; a
 * zero den returns 0 rather than trapping, and INT64_MIN / -1 saturates.
 * The magnitudes are divided as uint64, so |num| + |den|/2 cannot overflow. */
static inline int64_t fx_div_round64(int64_t num, int64_t den)
{
    if (den == 0)
        return 0;
    bool neg = (num < 0) != (den < 0);
    uint64_t n = num < 0 ? (uint64_t)0 - (uint64_t)num : (uint64_t)num;
    uint64_t d = den < 0 ? (uint64_t)0 - (uint64_t)den : (uint64_t)den;
    uint64_t q, r;
    /* A 32-bit MCU has no 64-bit divide: its C library's takes ~100
     * instructions. The tick's divisors are mostly powers of two (the
     * encoder's counts per revolution, the 8-sample filter) or both sides fit
     * 32 bits (the compliance): a shift, or one hardware divide; same result. */
    if ((d & (d - 1U)) == 0) {
        q = n >> __builtin_ctzll(d);
        r = n & (d - 1U);
    } else if (((n | d) >> 32) == 0) {
        q = (uint32_t)n / (uint32_t)d;
        r = (uint32_t)n - (uint32_t)q * (uint32_t)d;
    } else {
        q = n / d;
        r = n % d;
    }
    if (r >= d - r) /* remainder >= half of d, without computing d/2 */
        q++;
    if (neg)
        return q > (uint64_t)INT64_MAX + 1U ? INT64_MIN : (int64_t)(0 - q);
    return q > (uint64_t)INT64_MAX ? INT64_MAX : (int64_t)q;
}

/* num / den rounded and saturated to int32. */
static inline int32_t fx_div_round_sat(int64_t num, int64_t den)
{
    return fx_sat_i32(fx_div_round64(num, den));
}

/* a * b / c rounded, with the product in int64: exact while |a * b| < 2^63,
 * which the callers guarantee by the ranges of their parameters. */
static inline int32_t fx_muldiv_sat(int32_t a, int32_t b, int32_t c)
{
    return fx_div_round_sat((int64_t)a * b, c);
}

/* x * k_q16 rounded to nearest (halves away from zero), saturated. */
static inline int32_t fx_mul_q16(int32_t x, int32_t k_q16)
{
    return fx_div_round_sat((int64_t)x * k_q16, FX_Q16_ONE);
}

/* A ratio num/den as Q16, rounded and saturated (den != 0). */
static inline int32_t fx_q16_from_ratio(int32_t num, int32_t den)
{
    return fx_div_round_sat((int64_t)num * FX_Q16_ONE, den);
}

#endif /* FIXED_H */
