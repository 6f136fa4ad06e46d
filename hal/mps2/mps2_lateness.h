/* mps2_lateness.h - a small histogram of tick lateness, for a board with 8 KiB
 * of RAM: 1 us buckets to 16 us, 16 us to 256 us, 256 us to 4 ms, then one. */
#ifndef MPS2_LATENESS_H
#define MPS2_LATENESS_H

#include <stdint.h> /* uint32_t */

#define MPS2_LATENESS_BUCKETS 47U

typedef struct {
    uint32_t bucket[MPS2_LATENESS_BUCKETS];
    uint32_t count;
    uint32_t max_us;
} mps2_lateness_t;

void mps2_lateness_init(mps2_lateness_t *h);
void mps2_lateness_add(mps2_lateness_t *h, uint32_t us);
/* Nearest-rank percentile (1..100): the top of the bucket that holds it, in
 * us (the exact maximum where that is lower); 0 when empty. */
uint32_t mps2_lateness_percentile_us(const mps2_lateness_t *h, uint32_t pct);

#endif /* MPS2_LATENESS_H */
