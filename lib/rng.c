/* rng.c - seeded, platform-independent random numbers (see rng.h). */
#include "rng.h"
#include <math.h> /* frexp, sqrt, NAN, INFINITY, isnan; log, cos (Box-Muller) */

/* splitmix64 (Steele, Lea, Flood): one 64-bit step. Used only to fill the
 * xoshiro state from a seed, as xoshiro's authors recommend. */
static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static inline uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

void rng_seed(rng_t *r, uint64_t seed)
{
    uint64_t x = seed;
    for (int i = 0; i < 4; i++)
        r->s[i] = splitmix64(&x);
    /* splitmix64 is a bijection of a counter, so four successive outputs are
     * never all zero: the forbidden xoshiro state cannot occur. */
    r->spare = 0.0;
    r->has_spare = false;
}

uint64_t rng_next_u64(rng_t *r)
{
    uint64_t *s = r->s;
    uint64_t result = rotl(s[1] * 5U, 7) * 9U;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double rng_uniform(rng_t *r)
{
    /* The top 53 bits fill a double's mantissa exactly: no rounding. */
    return (double)(rng_next_u64(r) >> 11) * 0x1.0p-53;
}

double rng_log(double x)
{
    if (isnan(x) || x <= 0.0)
        return NAN;
    if (x == INFINITY)
        return INFINITY;
    /* x = m * 2^e with m in [0.5, 1); move m to [sqrt(1/2), sqrt(2)) so that
     * z below stays small. frexp is exact, subnormals included. */
    int e;
    double m = frexp(x, &e);
    if (m < 0.70710678118654752440) {
        m *= 2.0; /* exact */
        e -= 1;
    }
    /* ln(m) = ln(1 + f) = 2 atanh(z), z = f / (2 + f), |z| <= 0.1716,
     * z^2 <= 0.02944: the series 2z (1 + z^2/3 + z^4/5 + ...) has shrunk below
     * 1e-17 of its first term by the 13th term; 16 terms (Horner, innermost
     * first) leave only rounding. f = m - 1 is exact (Sterbenz), and since
     * 2z = f - z f, the result is f minus a small correction: the large part
     * carries no rounding error at all. */
    double f = m - 1.0;
    double z = f / (2.0 + f);
    double z2 = z * z;
    double tail = 1.0 / 31.0; /* 1/3 + z^2/5 + z^4/7 + ... */
    for (int k = 29; k >= 3; k -= 2)
        tail = tail * z2 + 1.0 / (double)k;
    double ln_m = f - z * (f - 2.0 * z2 * tail);
    /* ln 2 split in a part with few mantissa bits (e * hi is exact for any
     * exponent) and the rest, so that large exponents add no rounding error. */
    const double ln2_hi = 6.93147180369123816490e-01; /* 0x3FE62E42FEE00000 */
    const double ln2_lo = 1.90821492927058770002e-10; /* ln 2 - ln2_hi */
    return (double)e * ln2_hi + ((double)e * ln2_lo + ln_m);
}

double rng_normal_box_muller(rng_t *r)
{
    const double u = 1.0 - rng_uniform(r), v = rng_uniform(r);
    return sqrt(-2.0 * log(u)) * cos(6.283185307179586 * v);
}

double rng_gaussian(rng_t *r)
{
    if (r->has_spare) {
        r->has_spare = false;
        return r->spare;
    }
    /* Marsaglia's polar method: a uniform point in the unit disc (rejecting
     * about 21 % of the square's points) gives two independent normals. */
    double u, v, s;
    do {
        u = 2.0 * rng_uniform(r) - 1.0;
        v = 2.0 * rng_uniform(r) - 1.0;
        s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    double f = sqrt(-2.0 * rng_log(s) / s);
    r->spare = v * f;
    r->has_spare = true;
    return u * f;
}
