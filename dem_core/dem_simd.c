/* dem_simd.c - the DEM's instruction-set paths: names, what this processor has. */
#include "dem_simd.h"
#include <stdio.h>  /* snprintf */
#include <stdlib.h> /* getenv */
#include <string.h> /* strcmp */

static const char *const names[DEM_SIMD_PATHS] = { "scalar", "avx2", "avx512", "neon" };

const char *dem_simd_name(dem_simd_t path)
{
    return (unsigned)path < DEM_SIMD_PATHS ? names[path] : "?";
}

bool dem_simd_supported(dem_simd_t path)
{
    switch (path) {
    case DEM_SIMD_SCALAR:
        return true;
#if defined(__x86_64__) && defined(__GNUC__)
    case DEM_SIMD_AVX2: /* the x86-64-v3 level: AVX2, FMA, BMI2 (Haswell, Zen 1 on) */
        return __builtin_cpu_supports("x86-64-v3");
    case DEM_SIMD_AVX512: /* x86-64-v4: AVX-512 F, BW, CD, DQ, VL (Skylake-SP, Zen 4 on) */
        return __builtin_cpu_supports("x86-64-v4");
#endif
#if defined(__aarch64__)
    case DEM_SIMD_NEON:
        return true; /* Advanced SIMD is part of the aarch64 base architecture */
#endif
    default:
        return false;
    }
}

dem_simd_t dem_simd_best(void)
{
    static const dem_simd_t fastest_first[] = { DEM_SIMD_AVX512, DEM_SIMD_AVX2, DEM_SIMD_NEON };
    for (size_t k = 0; k < sizeof fastest_first / sizeof fastest_first[0]; k++)
        if (dem_simd_supported(fastest_first[k]))
            return fastest_first[k];
    return DEM_SIMD_SCALAR;
}

int dem_simd_parse(const char *name, dem_simd_t *path, char *err, size_t err_len)
{
    if (name == NULL || name[0] == '\0' || strcmp(name, "auto") == 0) {
        *path = dem_simd_best();
        return 0;
    }
    for (int p = 0; p < DEM_SIMD_PATHS; p++) {
        if (strcmp(name, names[p]) != 0)
            continue;
        if (!dem_simd_supported((dem_simd_t)p)) {
            char here[64] = "";
            size_t at = 0;
            for (int q = 0; q < DEM_SIMD_PATHS; q++)
                if (dem_simd_supported((dem_simd_t)q) && at < sizeof here)
                    at += (size_t)snprintf(here + at, sizeof here - at, "%s ", names[q]);
            snprintf(err, err_len, "TENSILE_SIMD=%s: not on this processor or build (here: %sor auto)",
                     name, here);
            return -1;
        }
        *path = (dem_simd_t)p;
        return 0;
    }
    snprintf(err, err_len, "TENSILE_SIMD=%s: unknown (scalar, avx2, avx512, neon or auto)", name);
    return -1;
}

int dem_simd_from_env(dem_simd_t *path, char *err, size_t err_len)
{
    return dem_simd_parse(getenv("TENSILE_SIMD"), path, err, err_len);
}
