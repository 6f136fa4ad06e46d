/* dem_simd.h - which instruction set the DEM's hot passes run on.
 *
 * The passes are written once, in plain C for the scalar reference and once
 * more with GCC's portable vector types (dem_vec.h) for the vector paths; the
 * vector source is compiled several times, once per instruction set, and the
 * model picks one copy when it is made (hand-made function multiversioning:
 * unlike GCC's target_clones, it can be forced, so every path is testable on
 * every machine that has it). Every path gives the scalar reference's bits:
 * the same operations in the same order, no contraction into fused
 * multiply-adds, correctly rounded sqrt and division in every instruction set.
 *
 * TENSILE_SIMD=scalar|avx2|avx512|neon|auto (unset: auto) chooses the path of
 * every model made afterwards; a path this processor or this build does not
 * have is refused with a message, never silently replaced. */
#ifndef DEM_SIMD_H
#define DEM_SIMD_H

#include <stdbool.h> /* bool */
#include <stddef.h>  /* size_t */

typedef enum {
    DEM_SIMD_SCALAR = 0, /* the reference: one pair at a time, plain C */
    DEM_SIMD_AVX2,       /* x86-64-v3: AVX2 and FMA (Haswell, Zen 1 and later) */
    DEM_SIMD_AVX512,     /* x86-64-v4: AVX-512 F, BW, CD, DQ, VL (Skylake-SP, Zen 4 on) */
    DEM_SIMD_NEON,       /* aarch64's Advanced SIMD, there on every aarch64 */
    DEM_SIMD_PATHS
} dem_simd_t;

/* "scalar", "avx2", "avx512", "neon". */
const char *dem_simd_name(dem_simd_t path);

/* Whether this build has the path and this processor can run it. */
bool dem_simd_supported(dem_simd_t path);

/* The fastest supported path. */
dem_simd_t dem_simd_best(void);

/* A path by name ("auto": the fastest supported). 0, or -1 with a message
 * when the name is unknown or the path cannot run here. */
int dem_simd_parse(const char *name, dem_simd_t *path, char *err, size_t err_len);

/* The path TENSILE_SIMD asks for (auto when unset or empty), as dem_simd_parse. */
int dem_simd_from_env(dem_simd_t *path, char *err, size_t err_len);

#endif /* DEM_SIMD_H */
