/* mps2_lateness.c - the board's lateness histogram (see mps2_lateness.h). */
#include "mps2_lateness.h"

static uint32_t bucket_of(uint32_t us)
{
    if (us < 16U)
        return us;
    if (us < 256U)
        return 16U + (us - 16U) / 16U; /* 16..30 */
    if (us < 4096U)
        return 31U + (us - 256U) / 256U; /* 31..45 */
    return 46U;
}

/* The first microsecond above bucket b. */
static uint32_t bucket_top_us(uint32_t b)
{
    if (b < 16U)
        return b + 1U;
    if (b < 31U)
        return 16U + (b - 15U) * 16U;
    if (b < 46U)
        return 256U + (b - 30U) * 256U;
    return UINT32_MAX;
}

void mps2_lateness_init(mps2_lateness_t *h)
{
    *h = (mps2_lateness_t){ 0 };
}

void mps2_lateness_add(mps2_lateness_t *h, uint32_t us)
{
    h->bucket[bucket_of(us)]++;
    h->count++;
    if (us > h->max_us)
        h->max_us = us;
}

uint32_t mps2_lateness_percentile_us(const mps2_lateness_t *h, uint32_t pct)
{
    if (h->count == 0)
        return 0;
    /* rank = ceil(count * pct / 100), in 64 bits: no overflow at any count */
    const uint64_t rank = ((uint64_t)h->count * pct + 99U) / 100U;
    uint64_t seen = 0;
    for (uint32_t b = 0; b < MPS2_LATENESS_BUCKETS; b++) {
        seen += h->bucket[b];
        if (seen >= rank) {
            const uint32_t top = bucket_top_us(b);
            return top < h->max_us ? top : h->max_us;
        }
    }
    return h->max_us;
}
