/* test_dem_specimen.c - the DEM dumb-bell pulled at 5 mm/min: the paper's model 1
 * peak, the curve's shape, the fracture plane, quasi-static loading (halving the
 * mass scaling keeps the peak), the calibrated default, grips, bad input. */
#include <setjmp.h>                /* jmp_buf, for cmocka */
#include <stdarg.h>                /* va_list, for cmocka */
#include <stddef.h>                /* size_t, for cmocka */
#include <stdint.h>                /* uint64_t */
#include <cmocka.h>                /* test runner and asserts */
#include <math.h>                  /* fabs, sqrt */
#include <string.h>                /* strstr */
#include "dem_core/dem.h"          /* dem_particle, DEM_FREE */
#include "dem_core/dem_specimen.h" /* the unit under test */
#include "dem_core/dumbbell.h"     /* dumbbell_default, dumbbell_compliance */

#define SPEED_M_PER_S (5e-3 / 60.0) /* the paper's 5 mm/min */
#define TICK_S 1e-3

typedef struct {
    dem_specimen_stats_t st;
    double modulus_pa;      /* slope of the rise (20-60 % of the peak), as E */
    double r2;              /* how straight the rise is (20-80 % of the peak) */
    int drops;              /* tick-to-tick force drops on the rise above 20 % */
    double largest_drop_n;  /* below the running maximum, on the rise */
    double drop_travel_m;   /* from the peak until the force is below a fifth of it */
} pull_t;

/* Pulls at 5 mm/min, like the machine's crosshead, until the specimen has
 * fractured and the grip's force has fallen below a fifth of the peak (or 3 mm),
 * and reads the curve back from the history. */
static pull_t pull_to_fracture(const dem_specimen_config_t *c)
{
    dumbbell_t g = dumbbell_default();
    char err[256];
    dem_specimen_t *s = dem_specimen_create(&g, c, err, sizeof err);
    if (s == NULL)
        fail_msg("%s", err);
    pull_t r = { .drop_travel_m = -1.0 };
    dem_specimen_stats_t now;
    for (long t = 1; t < 36000; t++) {
        dem_specimen_pull(s, (double)t * SPEED_M_PER_S * TICK_S, TICK_S);
        dem_specimen_stats(s, &now);
        if (now.broken && now.force_n < 0.2 * now.peak_force_n)
            break;
    }
    dem_specimen_stats(s, &r.st);
    size_t n;
    const dem_specimen_sample_t *h = dem_specimen_history(s, &n);
    const double peak = r.st.peak_force_n;
    /* Least squares over the rise, force on elongation. */
    double su = 0, sf = 0, suu = 0, suf = 0, sff = 0, m = 0, run = 0.0;
    for (size_t k = 1; k < n && h[k].elongation_m <= r.st.peak_elongation_m; k++) {
        const double u = h[k].elongation_m, f = h[k].force_n;
        if (f > 0.2 * peak && f < 0.8 * peak) {
            su += u, sf += f, suu += u * u, suf += u * f, sff += f * f, m += 1;
        }
        if (f > 0.2 * peak) {
            if (f < h[k - 1].force_n - 1e-4 * peak)
                r.drops++;
            if (run - f > r.largest_drop_n)
                r.largest_drop_n = run - f;
        }
        run = f > run ? f : run;
    }
    const double cov = m * suf - su * sf, vu = m * suu - su * su, vf = m * sff - sf * sf;
    r.r2 = cov * cov / (vu * vf);
    r.modulus_pa = cov / vu * dumbbell_compliance(&g, 1.0); /* k = E / C(1) */
    for (size_t k = 0; k < n; k++)
        if (h[k].elongation_m > r.st.peak_elongation_m && h[k].force_n < 0.2 * peak) {
            r.drop_travel_m = h[k].elongation_m - r.st.peak_elongation_m;
            break;
        }
    dem_specimen_destroy(s);
    return r;
}

/* Model 1 (Table 3): the paper's PFC model predicted 138.48 N. */
static void model1_peak_is_the_papers_and_the_curve_has_its_shape(void **state)
{
    (void)state;
    dumbbell_t g = dumbbell_default();
    /* Seed 4 leaves a ligament: the force falls with the grips still joined and
     * no bond broken after the peak, so its crack is found by the opened bonds. */
    for (uint64_t seed = 1; seed <= 4; seed++) {
        dem_specimen_config_t c;
        char err[256];
        assert_int_equal(dem_specimen_preset("model1", &c, err, sizeof err), 0);
        c.pack.seed = seed;
        pull_t r = pull_to_fracture(&c);
        print_message("model1 seed %lu: peak %.1f N at %.3f mm, E %.0f MPa (r2 %.5f), %d drops (largest "
                      "%.2f N), fracture at x = %.1f mm (spread %.2f mm, %zu bonds), "
                      "KE/SE <= %.1e\n",
                      (unsigned long)seed, r.st.peak_force_n, r.st.peak_elongation_m * 1e3,
                      r.modulus_pa * 1e-6, r.r2, r.drops, r.largest_drop_n, r.st.fracture_x_m * 1e3,
                      r.st.fracture_spread_m * 1e3, r.st.fracture_bonds, r.st.qs_ratio_max);
        assert_true(fabs(r.st.peak_force_n - 138.48) < 0.30 * 138.48);
        /* The linear rise. */
        assert_true(r.r2 > 0.99);
        /* Small load drops from bond failures on the way up. */
        assert_true(r.drops >= 1);
        assert_true(r.largest_drop_n < 0.05 * r.st.peak_force_n);
        assert_true(r.st.bonds_broken_at_peak > 0);
        /* Brittle: from the peak to a fifth of it within a tenth of the travel. */
        assert_true(r.st.broken);
        assert_true(r.drop_travel_m >= 0.0 && r.drop_travel_m < 0.1 * r.st.peak_elongation_m);
        /* One flat crack across the narrow section (where the width is within
         * 10 % of the neck's: the neck and 2.5 mm into each fillet). */
        assert_true(fabs(r.st.fracture_x_m) < 0.5 * g.neck_length_m + 2.5e-3);
        assert_true(r.st.fracture_spread_m < 2.0 * c.pack.radius_max_m * 2.0);
        assert_true(r.st.fracture_bonds >= 5);
    }
}

/* Quasi-static: the kinetic energy is a tiny share of the strain energy, and
 * halving the mass scaling S (sqrt 2 more steps per ms) moves the peak < 2 %.
 * The default preset is the paper's fresh pith, 60 MPa and 1.09 MPa as the whole
 * machine measures them (docs/series.md): the material itself is 48.6 MPa (the
 * dumb-bell's wide ends stretch less than its neck: the machine reads 1.23x). */
static void halving_the_mass_scaling_keeps_the_peak(void **state)
{
    (void)state;
    const char *presets[2] = { "", "model1" };
    for (int p = 0; p < 2; p++) {
        dem_specimen_config_t c;
        char err[256];
        assert_int_equal(dem_specimen_preset(presets[p], &c, err, sizeof err), 0);
        pull_t a = pull_to_fracture(&c);
        c.steps_per_ms *= sqrt(2.0);
        pull_t b = pull_to_fracture(&c);
        print_message("%s: S %.3g peak %.4f N, S %.3g peak %.4f N (%+.2f %%), KE/SE <= %.1e / %.1e\n",
                      p ? "model1" : "default", a.st.mass_scale, a.st.peak_force_n, b.st.mass_scale,
                      b.st.peak_force_n, 100.0 * (b.st.peak_force_n / a.st.peak_force_n - 1.0),
                      a.st.qs_ratio_max, b.st.qs_ratio_max);
        assert_true(fabs(b.st.mass_scale / a.st.mass_scale - 0.5) < 1e-9);
        assert_true(fabs(b.st.peak_force_n - a.st.peak_force_n) < 0.02 * a.st.peak_force_n);
        assert_true(a.st.qs_ratio_max < 1e-2 && b.st.qs_ratio_max < 1e-2);
        /* Both grips feel the same force while it rises. */
        assert_true(a.st.mass_scale > 1e3); /* the scaling is doing real work */
        if (p == 0) {
            dumbbell_t g = dumbbell_default();
            double strength = a.st.peak_force_n / dumbbell_neck_area(&g);
            print_message("default: E %.1f MPa, strength %.3f MPa\n", a.modulus_pa * 1e-6,
                          strength * 1e-6);
            assert_true(fabs(a.modulus_pa - 48.6e6) < 0.1 * 48.6e6);
            assert_true(fabs(strength - 1.09e6) < 0.15 * 1.09e6);
        }
    }
}

/* The spheres beyond the grip lines move with their grip; the free ones between
 * follow; the stiffness estimate tracks the curve's slope. */
static void grips_hold_their_spheres_and_the_stiffness_follows(void **state)
{
    (void)state;
    dumbbell_t g = dumbbell_default();
    dem_specimen_config_t c;
    char err[256];
    assert_int_equal(dem_specimen_preset("", &c, err, sizeof err), 0);
    dem_specimen_t *s = dem_specimen_create(&g, &c, err, sizeof err);
    assert_non_null(s);
    const dem_t *d = dem_specimen_model(s);
    dem_specimen_stats_t st;
    dem_specimen_stats(s, &st);
    /* Where each sphere started, to compare with after the pull. */
    enum { MAXP = 4000 };
    static double x0[MAXP];
    assert_true(st.particles < MAXP);
    for (size_t i = 0; i < st.particles; i++) {
        dem_particle_t p;
        dem_particle(d, i, &p);
        x0[i] = p.pos[0];
    }
    const long ticks = 3000;
    double f = 0.0;
    for (long t = 1; t <= ticks; t++)
        f = dem_specimen_pull(s, (double)t * SPEED_M_PER_S * TICK_S, TICK_S);
    const double e = (double)ticks * SPEED_M_PER_S * TICK_S;
    size_t in_grip[2] = { 0, 0 };
    for (size_t i = 0; i < st.particles; i++) {
        dem_particle_t p;
        dem_particle(d, i, &p);
        double u = p.pos[0] - x0[i];
        if (x0[i] < -0.5 * g.grip_distance_m) {
            assert_int_equal(p.group, 0);
            assert_true(fabs(u) < 1e-15);
            in_grip[0]++;
        } else if (x0[i] > 0.5 * g.grip_distance_m) {
            assert_int_equal(p.group, 1);
            assert_true(fabs(u - e) < 1e-12 * e);
            in_grip[1]++;
        } else {
            assert_int_equal(p.group, DEM_FREE);
            assert_true(u > -0.05 * e && u < 1.05 * e);
        }
    }
    assert_true(in_grip[0] > 100 && in_grip[1] > 100);
    dem_specimen_stats(s, &st);
    assert_false(st.broken);
    assert_true(fabs(st.force_n - f) < 1e-12);
    assert_true(fabs(st.force_fixed_n - st.force_n) < 1e-3 * st.force_n);
    /* Linear so far: the tangent is the secant. The elastic guess at the start
     * (every sphere following the mean strain) is an upper bound. Over one tick
     * the mass-scaled specimen answers far stiffer, and that is what a caller
     * stepping once per tick is told. */
    double secant = st.force_n / st.elongation_m, k = dem_specimen_stiffness(s);
    assert_true(fabs(st.tangent_stiffness_n_per_m - secant) < 0.02 * secant);
    assert_true(st.initial_stiffness_n_per_m > secant);
    assert_true(st.initial_stiffness_n_per_m < 2.0 * secant);
    assert_true(st.tick_stiffness_n_per_m > 10.0 * secant);
    assert_true(k == st.tick_stiffness_n_per_m);
    size_t n;
    const dem_specimen_sample_t *h = dem_specimen_history(s, &n);
    assert_int_equal(n, ticks);
    assert_true(fabs(h[n - 1].force_n - f) < 1e-12);
    dem_specimen_destroy(s);
}

static void expect_refused(const char *preset, void (*edit)(dumbbell_t *, dem_specimen_config_t *),
                           const char *words)
{
    dumbbell_t g = dumbbell_default();
    dem_specimen_config_t c;
    char err[256] = "";
    assert_int_equal(dem_specimen_preset(preset, &c, err, sizeof err), 0);
    edit(&g, &c);
    dem_specimen_t *s = dem_specimen_create(&g, &c, err, sizeof err);
    assert_null(s);
    if (strstr(err, words) == NULL)
        fail_msg("message '%s' does not say '%s'", err, words);
}

static void negative_kn(dumbbell_t *g, dem_specimen_config_t *c) { (void)g; c->model.kn_n_per_m = -1e6; }
static void zero_ks(dumbbell_t *g, dem_specimen_config_t *c) { (void)g; c->model.ks_n_per_m = 0.0; }
static void porosity_1(dumbbell_t *g, dem_specimen_config_t *c) { (void)g; c->pack.porosity = 1.0; }
static void porosity_0(dumbbell_t *g, dem_specimen_config_t *c) { (void)g; c->pack.porosity = 0.0; }
static void big_radius(dumbbell_t *g, dem_specimen_config_t *c)
{
    (void)g;
    c->pack.radius_min_m = 1.5e-3;
    c->pack.radius_max_m = 2.5e-3; /* larger than the 2 mm thickness */
}
static void wide_neck(dumbbell_t *g, dem_specimen_config_t *c) { (void)c; g->neck_width_m = 20e-3; }
static void damping_1(dumbbell_t *g, dem_specimen_config_t *c) { (void)g; c->model.damping = 1.0; }
static void no_strength(dumbbell_t *g, dem_specimen_config_t *c) { (void)g; c->model.nbond_n = 0.0; }
static void light_mass(dumbbell_t *g, dem_specimen_config_t *c)
{
    (void)g;
    c->steps_per_ms = 0.0;
    c->model.mass_scale = 0.5;
}

static void impossible_parameters_are_refused(void **state)
{
    (void)state;
    expect_refused("", negative_kn, "normal contact stiffness kn (N/m) must be positive (got -1e+06)");
    expect_refused("", zero_ks, "shear contact stiffness ks (N/m) must be positive");
    expect_refused("", porosity_1, "porosity must be inside (0, 1) (got 1)");
    expect_refused("", porosity_0, "porosity must be inside (0, 1) (got 0)");
    expect_refused("", big_radius, "particle radius 2.5 mm does not fit the 2 mm thickness");
    expect_refused("model1", wide_neck, "neck width 20 mm must be less than the end width 15 mm");
    expect_refused("", damping_1, "local damping must be in [0, 1)");
    expect_refused("", no_strength, "contact bond strengths must be positive");
    expect_refused("", light_mass, "mass scale must be >= 1");
    dem_specimen_config_t c;
    char err[256];
    assert_int_equal(dem_specimen_preset("model3", &c, err, sizeof err), -1);
    assert_non_null(strstr(err, "unknown DEM preset 'model3'"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(model1_peak_is_the_papers_and_the_curve_has_its_shape),
        cmocka_unit_test(halving_the_mass_scaling_keeps_the_peak),
        cmocka_unit_test(grips_hold_their_spheres_and_the_stiffness_follows),
        cmocka_unit_test(impossible_parameters_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
