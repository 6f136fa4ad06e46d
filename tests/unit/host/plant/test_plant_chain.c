/* test_plant_chain.c - frame, grips and specimen in series against the analytic solution. */
#include <setjmp.h>                         /* jmp_buf, for cmocka */
#include <stdarg.h>                         /* va_list, for cmocka */
#include <stddef.h>                         /* size_t, for cmocka */
#include <stdint.h>                         /* int32_t */
#include <cmocka.h>                         /* test runner and asserts */
#include <math.h>                           /* exp, expm1, fabs, pow */
#include "dem_core/dumbbell.h"              /* dumbbell_default, dumbbell_compliance */
#include "host/plant/plant.h"               /* plant_t, the chain through the machine */
#include "host/plant/plant_chain.h"         /* the unit under test */
#include "host/specimen/specimen_elastic.h" /* the specimen of the end-to-end tests */
#include "tests/test_util.h"                /* assert_close */

/* The defaults: 20 kN/mm frame, 0.05 mm toe seating over 0.3 N, and about the
 * default specimen's stiffness (14.8 N/mm). */
static const plant_chain_config_t toe = {
    .frame_stiffness_n_per_m = 2e7, .toe_m = 0.05e-3, .seat_force_n = 0.3 };
static const plant_chain_config_t no_toe = {
    .frame_stiffness_n_per_m = 2e7, .toe_m = 0.0, .seat_force_n = 0.3 };
static const double k_spec = 1.48e4;

/* The analytic forward map: travel for a force (expm1: 1 - exp(-f/s) would
 * cancel to nothing at the tiny forces the sweeps below reach). */
static double travel_for(const plant_chain_config_t *c, double f, double k)
{
    double slip = f > 0.0 ? -c->toe_m * expm1(-f / c->seat_force_n) : 0.0;
    return f / c->frame_stiffness_n_per_m + slip + f / k;
}

/* Without toe: F = x / (1/k_frame + 1/k), the closed form of two springs. */
static void series_without_toe_is_exact(void **state)
{
    (void)state;
    const double xs[] = { 1e-9, 1e-6, 0.3e-3, 0.7e-3, 5e-3, -0.2e-3 };
    for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++) {
        plant_chain_specimen_t s = { 0.0, 0.0, k_spec };
        plant_chain_solution_t sol = plant_chain_solve(&no_toe, xs[i], &s);
        double f = xs[i] / (1.0 / no_toe.frame_stiffness_n_per_m + 1.0 / k_spec);
        assert_close(sol.force_n, f, 1e-12 * fabs(f));
        assert_close(sol.elongation_m, f / k_spec, 1e-12 * fabs(f / k_spec));
        assert_close(sol.slip_m, 0.0, 0.0);
        assert_true(sol.iterations <= 2);
    }
}

/* With toe: pick the force, get the travel from the forward map, and ask the
 * solver (from cold) for the force back. */
static void series_with_toe_inverts_the_forward_map(void **state)
{
    (void)state;
    const double fs[] = { 1e-6, 0.01, 0.1, 0.3, 1.0, 3.0, 10.9, 100.0, 5000.0 };
    for (size_t i = 0; i < sizeof fs / sizeof fs[0]; i++) {
        double x = travel_for(&toe, fs[i], k_spec);
        plant_chain_specimen_t s = { 0.0, 0.0, k_spec };
        plant_chain_solution_t sol = plant_chain_solve(&toe, x, &s);
        assert_close(sol.force_n, fs[i], 1e-11 * fs[i]);
        assert_close(sol.slip_m, toe.toe_m * (1.0 - exp(-fs[i] / toe.seat_force_n)), 1e-11 * toe.toe_m);
        assert_close(sol.elongation_m, fs[i] / k_spec, 1e-11 * fs[i] / k_spec + 1e-18);
        /* the travel adds up */
        assert_close(sol.force_n / toe.frame_stiffness_n_per_m + sol.slip_m + sol.elongation_m, x,
                     1e-15 * x);
        assert_true(sol.iterations >= 1 && sol.iterations <= 10);
    }
}

/* The toe: at the seat force 1 - 1/e = 63 % of the toe has been taken up, and
 * the force is well under half the no-toe force at the same travel. */
static void toe_softens_the_start(void **state)
{
    (void)state;
    plant_chain_specimen_t s = { 0.0, 0.0, k_spec };
    double x = travel_for(&toe, 0.3, k_spec);
    plant_chain_solution_t with = plant_chain_solve(&toe, x, &s);
    plant_chain_solution_t without = plant_chain_solve(&no_toe, x, &s);
    assert_close(with.slip_m / toe.toe_m, 1.0 - exp(-1.0), 1e-9);
    assert_close(with.force_n, 0.3, 1e-12);
    assert_close(without.force_n, x / (1.0 / toe.frame_stiffness_n_per_m + 1.0 / k_spec), 1e-12);
    assert_true(with.force_n < 0.5 * without.force_n);
}

/* Compression never slips the grips: closed form, no iterations. */
static void compression_is_linear(void **state)
{
    (void)state;
    plant_chain_specimen_t s = { 0.0, 0.0, k_spec };
    plant_chain_solution_t sol = plant_chain_solve(&toe, -0.1e-3, &s);
    double f = -0.1e-3 / (1.0 / toe.frame_stiffness_n_per_m + 1.0 / k_spec);
    assert_close(sol.force_n, f, 1e-12 * fabs(f));
    assert_close(sol.slip_m, 0.0, 0.0);
    assert_int_equal(sol.iterations, 0);
}

/* A broken specimen (stiffness 0, force 0) takes all the travel. */
static void broken_specimen_takes_all_travel(void **state)
{
    (void)state;
    plant_chain_specimen_t s = { 0.6e-3, 0.0, 0.0 };
    plant_chain_solution_t sol = plant_chain_solve(&toe, 0.8e-3, &s);
    assert_close(sol.force_n, 0.0, 0.0);
    assert_close(sol.elongation_m, 0.8e-3, 0.0);
}

/* Linearised about a state that is not on a line through the origin (as a
 * DEM specimen's is), the solution lies on both the chain and the line. */
static void solution_satisfies_chain_and_line(void **state)
{
    (void)state;
    plant_chain_specimen_t s = { 0.42e-3, 5.0, 9e3 };
    const double xs[] = { 0.5e-3, 0.55e-3, 0.7e-3, 0.2e-3 };
    for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++) {
        plant_chain_solution_t sol = plant_chain_solve(&toe, xs[i], &s);
        double line = s.force_n + s.stiffness_n_per_m * (sol.elongation_m - s.elongation_m);
        assert_close(sol.force_n, line, 1e-11 * fabs(line) + 1e-12);
        assert_close(travel_for(&toe, sol.force_n, 1e300) + sol.elongation_m, xs[i], 1e-17);
    }
}

/* Warm-started from the last tick, as in a run, Newton needs few updates:
 * the documented figure is 2 to 4. */
static void warm_start_converges_fast(void **state)
{
    (void)state;
    plant_chain_specimen_t s = { 0.0, 0.0, k_spec };
    int worst = 0;
    for (int i = 1; i <= 12000; i++) {
        double x = i * 83.333e-9; /* 5 mm/min, 1 ms steps, 1 mm in all */
        plant_chain_solution_t sol = plant_chain_solve(&toe, x, &s);
        if (sol.iterations > worst)
            worst = sol.iterations;
        s.elongation_m = sol.elongation_m;
        s.force_n = k_spec * sol.elongation_m;
    }
    assert_true(worst >= 1 && worst <= 4);
}

/* From cold (F = 0), over nine decades of travel and eight of specimen
 * stiffness, it converges within the documented 12 updates, on the root. */
static void cold_start_converges_everywhere(void **state)
{
    (void)state;
    for (double k = 1.0; k <= 1e8; k *= 10.0) {
        int worst = 0;
        for (int i = 0; i <= 2000; i++) {
            double x = pow(10.0, -10.0 + 9.0 * i / 2000.0);
            plant_chain_specimen_t s = { 0.0, 0.0, k };
            plant_chain_solution_t sol = plant_chain_solve(&toe, x, &s);
            if (sol.iterations > worst)
                worst = sol.iterations;
            assert_close(travel_for(&toe, sol.force_n, k), x, 1e-12 * x);
        }
        assert_true(worst <= 12);
    }
}

/* ---- through the plant: a pull at 5 mm/min on the default elastic specimen ---- */

static void default_plant(plant_config_t *cfg)
{
    hparams_t hp;
    hparams_defaults(&hp);
    int32_t fw[PARAM_COUNT];
    for (int i = 0; i < PARAM_COUNT; i++)
        fw[i] = param_table[i].def;
    char err[200];
    assert_int_equal(plant_config_from_params(cfg, &hp, fw, err, sizeof err), 0);
}

/* The test's own inverse of the forward map, by bisection (a different
 * method from the plant's Newton). */
static double force_for_travel(const plant_chain_config_t *c, double x, double k)
{
    if (x <= 0.0)
        return x / (1.0 / c->frame_stiffness_n_per_m + 1.0 / k);
    double lo = 0.0, hi = x * k;
    for (int i = 0; i < 200; i++) {
        double mid = 0.5 * (lo + hi);
        if (travel_for(c, mid, k) < x)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

static void plant_pull_follows_series_solution_and_breaks_at_strength(void **state)
{
    (void)state;
    plant_config_t cfg;
    default_plant(&cfg);
    dumbbell_t g = dumbbell_default();
    const double modulus = 60e6, strength = 1.09e6;
    char err[200];
    specimen_t *spec = specimen_elastic_create(&g, modulus, strength, err, sizeof err);
    assert_non_null(spec);
    double k = 1.0 / dumbbell_compliance(&g, modulus);
    double f_break = strength * dumbbell_neck_area(&g);
    plant_t p;
    plant_init(&p, &cfg, spec);
    const double v = 5e-3 / 60.0;
    int broke_at = -1;
    double expected_break_s = -1.0;
    for (int i = 1; i <= 20000 && broke_at < 0; i++) {
        plant_command(&p, v, true);
        plant_step(&p, 1e-3);
        const plant_truth_t *t = plant_truth(&p);
        double f = force_for_travel(&cfg.chain, t->position_m, k);
        if (f >= f_break) {
            expected_break_s = t->time_s;
            assert_close(t->force_n, 0.0, 0.0);
            broke_at = i;
        } else {
            assert_close(t->force_n, f, 1e-9 * f_break);
            assert_close(t->slip_m, cfg.chain.toe_m * (1.0 - exp(-f / cfg.chain.seat_force_n)),
                         1e-12);
            assert_close(t->elongation_m, f / k, 1e-9 * f_break / k);
            assert_close(t->fracture_time_s, -1.0, 0.0);
        }
    }
    assert_true(broke_at > 0);
    /* travel at break (toe + F/k_frame + F/k) = (0.05 + 0.0005 + 0.738) mm at
     * 5 mm/min is 9.46 s, plus the drive's lag tau, in the first 1 ms step after */
    double x_break = cfg.chain.toe_m + f_break / cfg.chain.frame_stiffness_n_per_m + f_break / k;
    double t_break = x_break / v + cfg.drive.time_constant_s;
    assert_true(expected_break_s >= t_break && expected_break_s < t_break + 1e-3);
    assert_close(plant_truth(&p)->fracture_time_s, expected_break_s, 1e-12);
    /* broken for good: nothing carried, the specimen takes all travel */
    for (int i = 0; i < 100; i++) {
        plant_command(&p, v, true);
        plant_step(&p, 1e-3);
    }
    const plant_truth_t *t = plant_truth(&p);
    assert_close(t->force_n, 0.0, 0.0);
    assert_close(t->elongation_m, t->position_m, 0.0);
    assert_close(t->fracture_time_s, expected_break_s, 1e-12);
    spec->ops->destroy(spec);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(series_without_toe_is_exact),
        cmocka_unit_test(series_with_toe_inverts_the_forward_map),
        cmocka_unit_test(toe_softens_the_start),
        cmocka_unit_test(compression_is_linear),
        cmocka_unit_test(broken_specimen_takes_all_travel),
        cmocka_unit_test(solution_satisfies_chain_and_line),
        cmocka_unit_test(warm_start_converges_fast),
        cmocka_unit_test(cold_start_converges_everywhere),
        cmocka_unit_test(plant_pull_follows_series_solution_and_breaks_at_strength),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
