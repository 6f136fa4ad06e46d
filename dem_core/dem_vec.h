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
    for (int p = 0; p < 4; p++) {
        t[2 * p] = __builtin_shufflevector(in[2 * p], in[2 * p + 1], 0, 8, 2, 10, 4, 12, 6, 14);
        t[2 * p + 1] = __builtin_shufflevector(in[2 * p], in[2 * p + 1], 1, 9, 3, 11, 5, 13, 7, 15);
    }
    /* t[0]: a0 b0 a2 b2 a4 b4 a6 b6, t[1]: a1 b1 a3 b3 ..., t[2]: c0 d0 c2 d2 ... */
    for (int p = 0; p < 2; p++) {
        for (int s = 0; s < 2; s++) {
            const vd8 x = t[4 * p + s], y = t[4 * p + 2 + s];
            u[4 * p + s] = __builtin_shufflevector(x, y, 0, 1, 8, 9, 4, 5, 12, 13);
            u[4 * p + 2 + s] = __builtin_shufflevector(x, y, 2, 3, 10, 11, 6, 7, 14, 15);
        }
    }
    /* u[0]: a0 b0 c0 d0 a4 b4 c4 d4, u[4]: e0 f0 g0 h0 e4 ..., u[1]: column 1, u[2]: 2 */
    for (int c = 0; c < 4; c++) {
        const vd8 x = u[c], y = u[4 + c];
        out[c] = __builtin_shufflevector(x, y, 0, 1, 2, 3, 8, 9, 10, 11);
        out[4 + c] = __builtin_shufflevector(x, y, 4, 5, 6, 7, 12, 13, 14, 15);
    }
}

/* Records of `stride` doubles: out[c] lane l = rec[stride * idx[l] + c], c < 8. */
VEC_INLINE void vd4_records_to_lanes(const double *rec, size_t stride, const uint32_t *idx,
                                     vd4 out[8])
{
    for (int half = 0; half < 2; half++) {
        vd4 in[4];
        for (int l = 0; l < 4; l++)
            memcpy(&in[l], rec + stride * (size_t)idx[l] + 4 * half, sizeof in[l]);
        vd4_transpose(in, out + 4 * half);
    }
}

VEC_INLINE void vd8_records_to_lanes(const double *rec, size_t stride, const uint32_t *idx,
                                     vd8 out[8])
{
    vd8 in[8];
    for (int l = 0; l < 8; l++)
        memcpy(&in[l], rec + stride * (size_t)idx[l], sizeof in[l]);
    vd8_transpose(in, out);
}

#endif /* DEM_VEC_H */
