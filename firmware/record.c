/* record.c - the decimated force-extension record (see record.h). */
#include "record.h"
#include "fixed.h" /* fx_div_round64, fx_div_round_sat, fx_sat_i32, fx_clamp64 */

void rec_init(rec_t *r, int32_t head_until_nm, int64_t capacity_mN)
{
    *r = (rec_t){ 0 };
    r->head_until_nm = head_until_nm;
    /* 2 * capacity * 2^f_shift < 2^31: the ADC rails before twice the capacity */
    while (r->f_shift < REC_FORCE_SHIFT_MAX && (capacity_mN << (r->f_shift + 2)) < ((int64_t)1 << 31))
        r->f_shift++;
}

int32_t rec_force_from_mN(const rec_t *r, int64_t force_mN)
{
    return fx_sat_i32(fx_clamp64(force_mN, INT32_MIN, INT32_MAX) * ((int64_t)1 << r->f_shift));
}

int32_t rec_force_to_mN(const rec_t *r, int64_t force)
{
    return fx_div_round_sat(force, (int64_t)1 << r->f_shift);
}

/* sum / 2^k rounded to nearest, halves to even. The floor is taken without
 * shifting a negative number (implementation-defined in C). */
static int32_t mean_pow2(int64_t sum, uint8_t k)
{
    if (k == 0)
        return fx_sat_i32(sum);
    int64_t one = (int64_t)1 << k;
    int64_t q = sum >= 0 ? sum >> k : -((-sum + one - 1) >> k);
    int64_t rem = sum - q * one; /* 0 <= rem < 2^k */
    int64_t half = one >> 1;
    if (rem > half || (rem == half && (q & 1)))
        q++;
    return fx_sat_i32(q);
}

/* (x + y) / 2 rounded to nearest, halves to even: mean_pow2(x + y, 1) with
 * no variable 64-bit shift (a merge takes 256 of them in one tick; on a
 * 32-bit MCU the general one is several times the cost). */
static int32_t mean2(int32_t x, int32_t y)
{
    int64_t sum = (int64_t)x + y;
    int64_t rem = sum & 1;        /* 0 <= rem < 2, two's complement */
    int64_t q = (sum - rem) / 2;  /* the floor: an even number halved exactly */
    return (int32_t)(q + (rem & q & 1)); /* a half goes to the even neighbour */
}

/* Merge pt[from..count) in pairs (count - from is even). */
static void merge(rec_t *r, uint16_t from)
{
    uint16_t n = (uint16_t)(r->count - from) / 2U;
    for (uint16_t i = 0; i < n; i++) {
        const rec_point_t *a = &r->pt[from + 2U * i], *b = a + 1;
        rec_point_t m = { mean2(a->ext_nm, b->ext_nm), mean2(a->force, b->force) };
        r->pt[from + i] = m;
    }
    r->count = (uint16_t)(from + n);
}

static void push(rec_t *r, int32_t ext_nm, int32_t force)
{
    r->pt[r->count++] = (rec_point_t){ ext_nm, force };
    /* freeze the head once past its extension, at an even count so that the
     * tail always merges whole pairs; at most half the record */
    if (r->head == 0 && ext_nm >= r->head_until_nm && (r->count & 1U) == 0) {
        while (r->count > REC_POINTS / 2) {
            merge(r, 0);
            r->shift++;
        }
        r->head = (uint16_t)(r->count & ~1U); /* an odd last point starts the tail */
        r->head_shift = r->shift;
    }
    if (r->count == REC_POINTS) {
        merge(r, r->head);
        r->shift++;
    }
}

void rec_add(rec_t *r, int32_t ext_nm, int32_t force_mN)
{
    r->sum_ext_nm += ext_nm;
    r->sum_force_mN += force_mN;
    r->samples++;
    if (++r->gathered < ((uint32_t)1 << r->shift))
        return;
    /* the force mean in 2^-f_shift mN: sum * 2^f_shift / 2^shift */
    int32_t force = r->shift >= r->f_shift ? mean_pow2(r->sum_force_mN, (uint8_t)(r->shift - r->f_shift))
                                           : fx_sat_i32(r->sum_force_mN * ((int64_t)1 << (r->f_shift - r->shift)));
    push(r, mean_pow2(r->sum_ext_nm, r->shift), force);
    r->sum_ext_nm = 0;
    r->sum_force_mN = 0;
    r->gathered = 0;
}

void rec_flush(rec_t *r)
{
    if (r->gathered == 0)
        return;
    /* sum < 2^57 (record.h), * 2^8 would not fit: divide first, then scale
     * the remainder's share */
    int64_t q = r->sum_force_mN / (int64_t)r->gathered, rem = r->sum_force_mN % (int64_t)r->gathered;
    int64_t force = q * ((int64_t)1 << r->f_shift) +
                    fx_div_round64(rem * ((int64_t)1 << r->f_shift), (int64_t)r->gathered);
    push(r, fx_sat_i32(fx_div_round64(r->sum_ext_nm, r->gathered)), fx_sat_i32(force));
    r->sum_ext_nm = 0;
    r->sum_force_mN = 0;
    r->gathered = 0;
}

uint16_t rec_points_through(const rec_t *r, uint32_t samples)
{
    if (samples >= r->samples)
        return r->count; /* every point, the flushed last one too */
    uint64_t n, head_samples = (uint64_t)r->head << r->head_shift;
    if (r->head == 0)
        n = (uint64_t)samples >> r->shift;
    else if (samples <= head_samples)
        n = (uint64_t)samples >> r->head_shift;
    else
        n = r->head + (((uint64_t)samples - head_samples) >> r->shift);
    return n < r->count ? (uint16_t)n : r->count;
}
