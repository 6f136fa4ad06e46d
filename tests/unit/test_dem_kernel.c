/* test_dem_kernel.c - the AVX-512 bond pass gives the plain C pass's bits, bonds
 * breaking included, and the model is a pure function of its input and seed. */
#include <setjmp.h> /* jmp_buf, for cmocka */
#include <stdarg.h> /* va_list, for cmocka */
#include <stddef.h> /* size_t, for cmocka */
#include <stdint.h> /* uint64_t */
#include <cmocka.h> /* test runner and asserts */
#include <string.h> /* memcmp */
#include "../../dem_core/dem.h"          /* dem_use_simd, dem_particle */
#include "../../dem_core/dem_specimen.h" /* the default specimen */

/* The default specimen pulled hard enough to break bonds within a few hundred
 * steps, run twice: particle by particle the same state, to the last bit. */
static void simd_and_plain_c_agree_to_the_bit(void **state)
{
    (void)state;
    dumbbell_t g = dumbbell_default();
    dem_specimen_config_t c;
    char err[256];
    assert_int_equal(dem_specimen_preset("", &c, err, sizeof err), 0);
    dem_specimen_t *a = dem_specimen_create(&g, &c, err, sizeof err);
    dem_specimen_t *b = dem_specimen_create(&g, &c, err, sizeof err);
    assert_non_null(a);
    assert_non_null(b);
    dem_use_simd(dem_specimen_model_mut(b), false);
    if (!dem_simd_active(dem_specimen_model(a)))
        print_message("no AVX-512 here: both runs take the plain C pass\n");
    assert_false(dem_simd_active(dem_specimen_model(b)));
    /* 1 mm in 40 ms: far from quasi-static, so bonds break and rattle. */
    for (int t = 1; t <= 40; t++) {
        double fa = dem_specimen_pull(a, t * 25e-6, 1e-3);
        double fb = dem_specimen_pull(b, t * 25e-6, 1e-3);
        assert_memory_equal(&fa, &fb, sizeof fa);
        dem_energy_t ea, eb; /* summed by both passes, breaking bonds included */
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
    }
    dem_specimen_destroy(a);
    dem_specimen_destroy(b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(simd_and_plain_c_agree_to_the_bit),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
