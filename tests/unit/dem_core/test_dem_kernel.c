/* test_dem_kernel.c - every instruction-set path of the DEM gives the scalar
 * reference's bits, bonds breaking included, on any number of threads; a path
 * this processor cannot run is skipped (and counted so), never faked; and
 * TENSILE_SIMD refuses what it cannot do. */
#include <setjmp.h>                /* jmp_buf, for cmocka */
#include <stdarg.h>                /* va_list, for cmocka */
#include <stddef.h>                /* size_t, for cmocka */
#include <stdint.h>                /* uint64_t */
#include <cmocka.h>                /* test runner and asserts */
#include <stdlib.h>                /* setenv, unsetenv, getenv */
#include <string.h>                /* memcmp, strstr */
#include "dem_core/dem.h"          /* dem_set_simd, dem_particle */
#include "dem_core/dem_simd.h"     /* dem_simd_* */
#include "dem_core/dem_specimen.h" /* the default specimen */

/* The default specimen on a path and a thread count; bond_gap < 0: the
 * default's bonds, else bonds only across gaps of that many mean radii, and
 * the neighbour list a mean radius beyond. */
static dem_specimen_t *specimen_gap(dem_simd_t path, int threads, double bond_gap)
{
    dumbbell_t g = dumbbell_default();
    dem_specimen_config_t c;
    char err[256];
    assert_int_equal(dem_specimen_preset("", &c, err, sizeof err), 0);
    c.model.threads = threads;
    if (bond_gap >= 0.0) { /* and a skin that takes in the neighbours beyond it */
        c.model.bond_gap = bond_gap;
        c.model.skin = 1.0;
    }
    dem_specimen_t *s = dem_specimen_create(&g, &c, err, sizeof err);
    assert_non_null(s);
    assert_int_equal(dem_set_simd(dem_specimen_model_mut(s), path, err, sizeof err), 0);
    assert_int_equal(dem_simd(dem_specimen_model(s)), path);
    return s;
}

static dem_specimen_t *specimen(dem_simd_t path, int threads)
{
    return specimen_gap(path, threads, -1.0);
}

/* Pulled hard enough to break bonds within a few hundred steps (1 mm in 40 ms:
 * far from quasi-static, so bonds break and rattle), the two models side by
 * side: the same force, energies and every particle's state, to the last bit. */
static void same_bits(dem_specimen_t *a, dem_specimen_t *b)
{
    for (int t = 1; t <= 40; t++) {
        double fa = dem_specimen_pull(a, t * 25e-6, 1e-3);
        double fb = dem_specimen_pull(b, t * 25e-6, 1e-3);
        assert_memory_equal(&fa, &fb, sizeof fa);
        dem_energy_t ea, eb; /* summed by the passes, breaking bonds included */
        dem_energy(dem_specimen_model(a), &ea);
        dem_energy(dem_specimen_model(b), &eb);
        assert_true(ea.strain_j > 0.0);
        assert_memory_equal(&ea.strain_j, &eb.strain_j, sizeof ea.strain_j);
        assert_memory_equal(&ea.kinetic_j, &eb.kinetic_j, sizeof ea.kinetic_j);
    }
    dem_stats_t sa, sb;
    dem_stats(dem_specimen_model(a), &sa);
    dem_stats(dem_specimen_model(b), &sb);
    assert_true(sa.bonds_broken > 0);
    assert_int_equal(sa.bonds_broken, sb.bonds_broken);
    for (size_t i = 0; i < sa.particles; i++) {
        dem_particle_t pa, pb;
        dem_particle(dem_specimen_model(a), i, &pa);
        dem_particle(dem_specimen_model(b), i, &pb);
        assert_memory_equal(pa.pos, pb.pos, sizeof pa.pos);
        assert_memory_equal(pa.vel, pb.vel, sizeof pa.vel);
        assert_memory_equal(pa.spin, pb.spin, sizeof pa.spin);
        assert_memory_equal(pa.force, pb.force, sizeof pa.force);
        assert_memory_equal(pa.torque, pb.torque, sizeof pa.torque);
    }
    for (size_t k = 0; k < sa.bonds_made; k++) {
        dem_bond_info_t ba, bb;
        dem_bond(dem_specimen_model(a), k, &ba);
        dem_bond(dem_specimen_model(b), k, &bb);
        assert_int_equal(ba.i, bb.i);
        assert_int_equal(ba.j, bb.j);
        assert_memory_equal(ba.shear, bb.shear, sizeof ba.shear);
    }
}

/* One path against the scalar reference; skipped where it cannot run. */
static void path_against_reference(void **state)
{
    const dem_simd_t path = (dem_simd_t)(intptr_t)*state;
    if (!dem_simd_supported(path)) {
        print_message("%s: not on this processor or build, skipped\n", dem_simd_name(path));
        skip();
    }
    dem_specimen_t *ref = specimen(DEM_SIMD_SCALAR, 1), *vec = specimen(path, 1);
    same_bits(ref, vec);
    dem_specimen_destroy(ref);
    dem_specimen_destroy(vec);
}

/* Threads split the bond blocks' slabs, the kick-drift and the contacts; each
 * sphere's sums keep one order, so any count gives the same bits, on the
 * fastest path and on the reference: 2, 3 (which does not divide the 8
 * slabs evenly), 9 (more threads than slabs: the kick-drift in even shares)
 * and the automatic count. */
static void any_thread_count_gives_the_same_bits(void **state)
{
    (void)state;
    const dem_simd_t paths[] = { DEM_SIMD_SCALAR, dem_simd_best() };
    static const int counts[] = { 0, 2, 3, 9 }; /* 0: automatic */
    for (size_t p = 0; p < sizeof paths / sizeof paths[0]; p++) {
        for (size_t c = 0; c < sizeof counts / sizeof counts[0]; c++) {
            const int threads = counts[c];
            dem_specimen_t *one = specimen(paths[p], 1), *many = specimen(paths[p], threads);
            assert_int_equal(dem_threads(dem_specimen_model(many)),
                             threads ? threads : dem_threads_available());
            same_bits(one, many);
            dem_specimen_destroy(one);
            dem_specimen_destroy(many);
        }
    }
}

/* Bonds across the smallest gaps only leave unbonded neighbours in the
 * Verlet list, which the threads share out and add as they do the broken
 * bonds: the same bits on 2 threads as on 1, the contacts touching. */
static void contacts_on_threads_give_the_same_bits(void **state)
{
    (void)state;
    dem_specimen_t *one = specimen_gap(dem_simd_best(), 1, 0.1);
    dem_specimen_t *two = specimen_gap(dem_simd_best(), 2, 0.1);
    dem_stats_t st;
    dem_stats(dem_specimen_model(two), &st);
    print_message("%zu neighbour pairs\n", st.neighbour_pairs);
    assert_true(st.neighbour_pairs > 100);
    same_bits(one, two);
    dem_stats(dem_specimen_model(two), &st);
    assert_true(st.contacts > 0);
    dem_specimen_destroy(one);
    dem_specimen_destroy(two);
}

/* Parallel bonds have no blocks (their pass is scalar and serial), but the
 * kick-drift still runs on the threads: the same bits as one thread. */
static void parallel_bonds_on_threads_give_the_same_bits(void **state)
{
    (void)state;
    dumbbell_t g = dumbbell_default();
    dem_specimen_config_t c;
    char err[256];
    assert_int_equal(dem_specimen_preset("", &c, err, sizeof err), 0);
    c.model.bond_model = DEM_BOND_PARALLEL;
    dem_specimen_t *m[2];
    for (int k = 0; k < 2; k++) {
        c.model.threads = k + 1;
        m[k] = dem_specimen_create(&g, &c, err, sizeof err);
        assert_non_null(m[k]);
    }
    for (int t = 1; t <= 20; t++) {
        double f0 = dem_specimen_pull(m[0], t * 25e-6, 1e-3);
        double f1 = dem_specimen_pull(m[1], t * 25e-6, 1e-3);
        assert_true(f0 != 0.0);
        assert_memory_equal(&f0, &f1, sizeof f0);
    }
    dem_stats_t st;
    dem_stats(dem_specimen_model(m[0]), &st);
    for (size_t i = 0; i < st.particles; i++) {
        dem_particle_t p0, p1;
        dem_particle(dem_specimen_model(m[0]), i, &p0);
        dem_particle(dem_specimen_model(m[1]), i, &p1);
        assert_memory_equal(p0.pos, p1.pos, sizeof p0.pos);
        assert_memory_equal(p0.force, p1.force, sizeof p0.force);
    }
    dem_specimen_destroy(m[0]);
    dem_specimen_destroy(m[1]);
}

/* 0 threads: every core this process may use. */
static void zero_threads_is_every_core(void **state)
{
    (void)state;
    dem_specimen_t *s = specimen(DEM_SIMD_SCALAR, 0);
    assert_int_equal(dem_threads(dem_specimen_model(s)), dem_threads_available());
    assert_true(dem_threads_available() >= 1);
    dem_specimen_destroy(s);
}

/* TENSILE_SIMD: names, auto, and clear refusals. */
static void tensile_simd_is_parsed_and_refuses_clearly(void **state)
{
    (void)state;
    char err[256] = "";
    dem_simd_t p;
    assert_int_equal(dem_simd_parse("auto", &p, err, sizeof err), 0);
    assert_int_equal(p, dem_simd_best());
    assert_int_equal(dem_simd_parse("scalar", &p, err, sizeof err), 0);
    assert_int_equal(p, DEM_SIMD_SCALAR);
    assert_int_equal(dem_simd_parse("sse9", &p, err, sizeof err), -1);
    assert_non_null(strstr(err, "unknown"));
    for (int q = 0; q < DEM_SIMD_PATHS; q++) {
        const int ok = dem_simd_parse(dem_simd_name((dem_simd_t)q), &p, err, sizeof err);
        assert_int_equal(ok, dem_simd_supported((dem_simd_t)q) ? 0 : -1);
        if (ok != 0) /* the message names the path and what this machine has */
            assert_non_null(strstr(err, dem_simd_name((dem_simd_t)q)));
    }
    /* A model is not made on a path that cannot run, and says why. */
    dem_simd_t missing = DEM_SIMD_PATHS;
    for (int q = 0; q < DEM_SIMD_PATHS; q++)
        if (!dem_simd_supported((dem_simd_t)q))
            missing = (dem_simd_t)q;
    assert_true(missing != DEM_SIMD_PATHS); /* no machine has AVX-512 and NEON */
    setenv("TENSILE_SIMD", dem_simd_name(missing), 1);
    dumbbell_t g = dumbbell_default();
    dem_specimen_config_t c;
    assert_int_equal(dem_specimen_preset("", &c, err, sizeof err), 0);
    err[0] = '\0';
    dem_specimen_t *s = dem_specimen_create(&g, &c, err, sizeof err);
    assert_null(s);
    assert_non_null(strstr(err, "TENSILE_SIMD"));
    setenv("TENSILE_SIMD", "scalar", 1);
    s = dem_specimen_create(&g, &c, err, sizeof err);
    assert_non_null(s);
    assert_int_equal(dem_simd(dem_specimen_model(s)), DEM_SIMD_SCALAR);
    dem_specimen_destroy(s);
    unsetenv("TENSILE_SIMD");
    s = dem_specimen_create(&g, &c, err, sizeof err);
    assert_non_null(s);
    assert_int_equal(dem_simd(dem_specimen_model(s)), dem_simd_best());
    dem_specimen_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        { "avx2_gives_the_scalar_bits", path_against_reference, NULL, NULL,
          (void *)(intptr_t)DEM_SIMD_AVX2 },
        { "avx512_gives_the_scalar_bits", path_against_reference, NULL, NULL,
          (void *)(intptr_t)DEM_SIMD_AVX512 },
        { "neon_gives_the_scalar_bits", path_against_reference, NULL, NULL,
          (void *)(intptr_t)DEM_SIMD_NEON },
        cmocka_unit_test(any_thread_count_gives_the_same_bits),
        cmocka_unit_test(contacts_on_threads_give_the_same_bits),
        cmocka_unit_test(parallel_bonds_on_threads_give_the_same_bits),
        cmocka_unit_test(zero_threads_is_every_core),
        cmocka_unit_test(tensile_simd_is_parsed_and_refuses_clearly),
    };
    /* CMOCKA_TEST_FILTER=neon*: one path alone (tests/cross runs it under qemu). */
    const char *only = getenv("CMOCKA_TEST_FILTER");
    if (only != NULL && only[0] != '\0')
        cmocka_set_test_filter(only);
    return cmocka_run_group_tests(tests, NULL, NULL);
}
