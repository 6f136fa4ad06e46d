/* dem_vec.h - the portable vector types of the DEM's vector passes.
 *
 * Doubles in GCC's (and clang's) generic vector extension: the compiler maps
 * each operation onto the instruction set of the function it is compiled in.
 * Two widths, each the one that fits its registers: four lanes (one ymm on
 * AVX2, two q registers on NEON) and eight (one zmm on AVX-512; eight lanes on
 * AVX2's sixteen registers spill). Only what the vector extension lacks is
 * written here, as a few lines of portable C that the vectoriser turns into
 * one instruction per register. With -ffp-contract=off (the Makefile's DEM
 * flags), a * b + c stays a multiply and an add, as in the scalar reference. */
#ifndef DEM_VEC_H
#define DEM_VEC_H

#include <stddef.h> /* size_t */
#include <stdint.h> /* int64_t, uint32_t */
#include <string.h> /* memcpy */

typedef double vd4 __attribute__((vector_size(4 * sizeof(double))));
typedef int64_t vm4 __attribute__((vector_size(4 * sizeof(int64_t))));
typedef double vd8 __attribute__((vector_size(8 * sizeof(double))));
typedef int64_t vm8 __attribute__((vector_size(8 * sizeof(int64_t))));

#define VEC_INLINE __attribute__((always_inline)) static inline

/* out[c][l] = in[l][c] for a 4 x 4 block of doubles: in-lane unpacks, then
 * 128-bit swaps (AVX2 and NEON both have them as single instructions). */
VEC_INLINE void vd4_transpose(const vd4 in[4], vd4 out[4])
{
    const vd4 t0 = __builtin_shufflevector(in[0], in[1], 0, 4, 2, 6);
    const vd4 t1 = __builtin_shufflevector(in[0], in[1], 1, 5, 3, 7);
    const vd4 t2 = __builtin_shufflevector(in[2], in[3], 0, 4, 2, 6);
    const vd4 t3 = __builtin_shufflevector(in[2], in[3], 1, 5, 3, 7);
    out[0] = __builtin_shufflevector(t0, t2, 0, 1, 4, 5);
    out[1] = __builtin_shufflevector(t1, t3, 0, 1, 4, 5);
    out[2] = __builtin_shufflevector(t0, t2, 2, 3, 6, 7);
    out[3] = __builtin_shufflevector(t1, t3, 2, 3, 6, 7);
}

/* out[c][l] = in[l][c] for 8 x 8 (AVX-512's unpacks and two-source permutes). */
VEC_INLINE void vd8_transpose(const vd8 in[8], vd8 out[8])
{
    vd8 t[8], u[8];
#pragma GCC unroll 4
    for (int p = 0; p < 4; p++) {
        t[2 * p] = __builtin_shufflevector(in[2 * p], in[2 * p + 1], 0, 8, 2, 10, 4, 12, 6, 14);
        t[2 * p + 1] = __builtin_shufflevector(in[2 * p], in[2 * p + 1], 1, 9, 3, 11, 5, 13, 7, 15);
    }
    /* t[0]: a0 b0 a2 b2 a4 b4 a6 b6, t[1]: a1 b1 a3 b3 ..., t[2]: c0 d0 c2 d2 ... */
#pragma GCC unroll 2
    for (int p = 0; p < 2; p++) {
#pragma GCC unroll 2
        for (int s = 0; s < 2; s++) {
            const vd8 x = t[4 * p + s], y = t[4 * p + 2 + s];
            u[4 * p + s] = __builtin_shufflevector(x, y, 0, 1, 8, 9, 4, 5, 12, 13);
            u[4 * p + 2 + s] = __builtin_shufflevector(x, y, 2, 3, 10, 11, 6, 7, 14, 15);
        }
    }
    /* u[0]: a0 b0 c0 d0 a4 b4 c4 d4, u[4]: e0 f0 g0 h0 e4 ..., u[1]: column 1, u[2]: 2 */
#pragma GCC unroll 4
    for (int c = 0; c < 4; c++) {
        const vd8 x = u[c], y = u[4 + c];
        out[c] = __builtin_shufflevector(x, y, 0, 1, 2, 3, 8, 9, 10, 11);
        out[4 + c] = __builtin_shufflevector(x, y, 4, 5, 6, 7, 12, 13, 14, 15);
    }
}

/* Records of DEM_VEC_RECORD doubles, 64-byte aligned: out[c] lane l =
 * rec[DEM_VEC_RECORD * idx[l] + c], c < 8. Aligned loads of whole halves
 * (an unaligned 32-byte load is split in two by GCC's generic tuning, and
 * then stored and reloaded). */
#define DEM_VEC_RECORD 8

VEC_INLINE void vd4_records_to_lanes(const double *rec, const uint32_t *idx, vd4 out[8])
{
    const double *r = __builtin_assume_aligned(rec, 64);
    const vd4 *r0 = (const vd4 *)(r + DEM_VEC_RECORD * (size_t)idx[0]);
    const vd4 *r1 = (const vd4 *)(r + DEM_VEC_RECORD * (size_t)idx[1]);
    const vd4 *r2 = (const vd4 *)(r + DEM_VEC_RECORD * (size_t)idx[2]);
    const vd4 *r3 = (const vd4 *)(r + DEM_VEC_RECORD * (size_t)idx[3]);
    const vd4 lo[4] = { r0[0], r1[0], r2[0], r3[0] }, hi[4] = { r0[1], r1[1], r2[1], r3[1] };
    vd4_transpose(lo, out);
    vd4_transpose(hi, out + 4);
}

VEC_INLINE void vd8_records_to_lanes(const double *rec, const uint32_t *idx, vd8 out[8])
{
    const double *r = __builtin_assume_aligned(rec, 64);
    vd8 in[8];
#pragma GCC unroll 8
    for (int l = 0; l < 8; l++)
        in[l] = *(const vd8 *)(r + DEM_VEC_RECORD * (size_t)idx[l]);
    vd8_transpose(in, out);
}

#endif /* DEM_VEC_H */
