/* rng.h - the project's one source of random numbers (the plant's noise, the DEM's
 * packing and strengths): the same seed gives the same numbers everywhere.
 *
 * xoshiro256** (Blackman and Vigna) seeded through splitmix64, and standard
 * normal deviates by Marsaglia's polar method. Bit-for-bit reproducibility on
 * every IEEE-754 machine is the point, so nothing here calls libm (but the
 * DEM's Box-Muller, below, kept for its recorded results): the polar
 * method needs a logarithm, and rng_log() computes one from + - * / and
 * frexp/ldexp only (exact operations), which do not change with the libm version
 * or the CPU. sqrt() is the one other call and IEEE 754 rounds it exactly. This
 * holds while the compiler does not contract a*b+c into a fused multiply-add:
 * -std=c11 (the Makefile's) keeps GCC's -ffp-contract=off. */
#ifndef RNG_H
#define RNG_H

#include <stdbool.h> /* bool */
#include <stdint.h>  /* uint64_t */

typedef struct {
    uint64_t s[4];     /* xoshiro256** state, never all zero */
    double spare;      /* the polar method makes normals in pairs: the second one */
    bool has_spare;
} rng_t;

/* Any seed is fine, 0 included: splitmix64 spreads it over the 256-bit state. */
void rng_seed(rng_t *r, uint64_t seed);

/* The next 64 random bits. */
uint64_t rng_next_u64(rng_t *r);

/* Uniform on [0, 1), in steps of 2^-53. */
double rng_uniform(rng_t *r);

/* Standard normal: mean 0, variance 1. */
double rng_gaussian(rng_t *r);

/* Standard normal by Box-Muller from two uniforms (1 - u keeps the log away
 * from 0): the DEM's bond strengths. It goes through libm's log and cos, which
 * the polar method above avoids; the DEM keeps it so that every DEM result
 * recorded before the two generators became this one stays the same to the
 * bit (glibc rounds both alike on x86-64 and aarch64: tests/cross compares a
 * whole DEM run on the two). Moving the DEM to rng_gaussian() is a change of
 * its results, to be made with a recalibration. */
double rng_normal_box_muller(rng_t *r);
/* Natural logarithm for finite x > 0 (within 1 ulp of libm's log; see rng.c);
 * NaN for x <= 0 or NaN, +inf for +inf. Exposed for its test. */
double rng_log(double x);

#endif /* RNG_H */
