/* test_dem_bond.c - one bond pulled, sheared, bent and twisted: its force and
 * moment against the spring laws, its break at its strength, and what it leaves. */
#include <setjmp.h>       /* jmp_buf, for cmocka */
#include <stdarg.h>       /* va_list, for cmocka */
#include <stddef.h>       /* size_t, for cmocka */
#include <stdint.h>       /* int8_t */
#include <cmocka.h>       /* test runner and asserts */
#include <math.h>         /* fabs, sqrt */
#include "dem_core/dem.h" /* the unit under test */
#include "tests/test_util.h" /* assert_close */

#define PI 3.14159265358979323846

static const double R = 0.5e-3;  /* both spheres, touching at 1 mm */
static const double DT = 1e-6;   /* fixed: no free particle sets a critical step */

/* Sphere 0 held by group 0, sphere 1 by group 1: both move only as told. */
static dem_t *pair(const dem_config_t *c)
{
    const double x[2] = { 0.0, 2.0 * R }, y[2] = { 0.0, 0.0 }, z[2] = { 0.0, 0.0 };
    const double r[2] = { R, R };
    const int8_t g[2] = { 0, 1 };
    const dem_input_t in = { 2, x, y, z, r, g };
    char err[256];
    dem_t *d = dem_create(c, &in, 1, err, sizeof err);
    if (d == NULL)
        fail_msg("%s", err);
    return d;
}

static dem_config_t contact_bond(void)
{
    dem_config_t c = dem_config_default();
    c.dt_s = DT;
    return c;
}

static dem_config_t parallel_bond(void)
{
    dem_config_t c = dem_config_default();
    c.dt_s = DT;
    c.bond_model = DEM_BOND_PARALLEL;
    c.pb_radius_mult = 0.8;
    c.pb_kn_pa_per_m = 2e12;
    c.pb_ks_pa_per_m = 1e12;
    c.pb_sigma_pa = 10.0003e6; /* off the 1 nm grid of the pulls, so no break sits on a tie */
    c.pb_tau_pa = 6e6;
    return c;
}

static void step1(dem_t *d, dem_bond_info_t *b, double f1[3])
{
    dem_step(d, 1, false);
    dem_bond(d, 0, b);
    dem_group_force(d, 1, f1);
}

/* Pulled along its axis: F = kn u on each side until kn u reaches n-bond. */
static void contact_bond_pulled_breaks_at_its_normal_strength(void **state)
{
    (void)state;
    dem_config_t c = contact_bond();
    dem_t *d = pair(&c);
    dem_stats_t st;
    dem_stats(d, &st);
    assert_int_equal(st.bonds_made, 1);
    const double v = 1e-3, du = v * DT; /* 1 nm a step */
    dem_group_set_motion(d, 1, (const double[3]){ v, 0, 0 }, NULL);
    dem_bond_info_t b;
    double f1[3], f0[3];
    long n = 0;
    for (;;) {
        /* After n steps the grip is n du out and the forces are taken there. */
        step1(d, &b, f1);
        n++;
        double u = (double)n * du;
        if (!b.intact)
            break;
        assert_close(b.normal_n, c.kn_n_per_m * u, 1e-9 * c.nbond_n);
        assert_close(f1[0], -c.kn_n_per_m * u, 1e-9 * c.nbond_n);
        dem_group_force(d, 0, f0);
        assert_close(f0[0], -f1[0], 1e-15);
        assert_true(n < 20000);
    }
    /* It broke at the first step at or past the strength, not a step later. */
    double u_break = (double)n * du;
    assert_true(c.kn_n_per_m * u_break >= c.nbond_n);
    assert_true(c.kn_n_per_m * (u_break - du) < c.nbond_n);
    assert_int_equal(b.mode, 1);
    assert_close(f1[0], 0.0, 0.0); /* nothing holds it in tension now */
    dem_stats(d, &st);
    assert_int_equal(st.bonds_broken, 1);
    assert_int_equal(st.broken_tension, 1);
    /* Pushed back past its rest length, the broken pair pushes like a contact. */
    dem_group_set_motion(d, 1, (const double[3]){ -v, 0, 0 }, NULL);
    long back = n + 2000; /* 2 um past the rest length */
    dem_step(d, back, false);
    double u_now[3];
    dem_group_displacement(d, 1, u_now);
    dem_group_force(d, 1, f1);
    assert_true(u_now[0] < -1.5e-6);
    assert_close(f1[0], -c.kn_n_per_m * u_now[0], 1e-6 * fabs(c.kn_n_per_m * u_now[0]));
    dem_destroy(d);
}

/* Sheared across its axis: F = ks u (small rotation), until ks u reaches s-bond;
 * the shear force's moment on each sphere is its radius times the force. */
static void contact_bond_sheared_breaks_at_its_shear_strength(void **state)
{
    (void)state;
    dem_config_t c = contact_bond();
    c.nbond_n = 100.0; /* keep the normal strength out of the way */
    c.sbond_n = 8.0;
    dem_t *d = pair(&c);
    const double v = 1e-3, du = v * DT;
    dem_group_set_motion(d, 1, (const double[3]){ 0, v, 0 }, NULL);
    dem_bond_info_t b;
    double f1[3];
    long n = 0;
    for (;;) {
        step1(d, &b, f1);
        n++;
        double u = (double)n * du;
        if (!b.intact)
            break;
        /* The axis turns by u / 2R: the shear law is ks u to second order in it. */
        double theta = u / (2.0 * R), tol = 1e-12 + 2.0 * theta * theta * c.ks_n_per_m * u;
        assert_close(f1[1], -c.ks_n_per_m * u, tol);
        assert_close(b.shear[1], c.ks_n_per_m * u, tol);
        dem_particle_t p;
        dem_particle(d, 0, &p);
        assert_close(p.torque[2], R * c.ks_n_per_m * u, 2.0 * R * tol + 1e-15);
        assert_true(n < 20000);
    }
    double u_break = (double)n * du;
    assert_true(c.ks_n_per_m * u_break * (1.0 + 1e-4) >= c.sbond_n);
    assert_true(c.ks_n_per_m * (u_break - du) * (1.0 - 1e-4) < c.sbond_n);
    assert_int_equal(b.mode, 2);
    dem_destroy(d);
}

/* Rolled: a contact bond carries no moment of its own, but rolling one sphere
 * drags its contact point R theta along, which loads the shear spring. */
static void contact_bond_rolled_loads_its_shear_spring(void **state)
{
    (void)state;
    dem_config_t c = contact_bond();
    dem_t *d = pair(&c);
    const double w = 2.0; /* rad/s about z */
    dem_group_set_motion(d, 1, NULL, (const double[3]){ 0, 0, w });
    long n = 1000;
    dem_step(d, n, false);
    dem_bond_info_t b;
    dem_bond(d, 0, &b);
    /* Sphere 1's contact point is at -R x: spin +z moves it by -R theta y. */
    double theta = (double)n * w * DT;
    assert_true(b.intact);
    assert_close(b.shear[1], -c.ks_n_per_m * R * theta, 1e-9 * c.ks_n_per_m * R * theta);
    /* Both spheres counter-rotated: the contact points move together, nothing loads. */
    dem_t *e = pair(&c);
    dem_group_set_motion(e, 0, NULL, (const double[3]){ 0, 0, -w });
    dem_group_set_motion(e, 1, NULL, (const double[3]){ 0, 0, w });
    dem_step(e, n, false);
    dem_bond(e, 0, &b);
    assert_close(b.shear[1], 0.0, 1e-15);
    assert_close(b.normal_n, 0.0, 1e-15);
    dem_destroy(d);
    dem_destroy(e);
}

/* The parallel bond pulled: F = kn_b A u, breaking when F / A reaches sigma_c. */
static void parallel_bond_pulled_breaks_at_its_tensile_strength(void **state)
{
    (void)state;
    dem_config_t c = parallel_bond();
    dem_t *d = pair(&c);
    const double rb = c.pb_radius_mult * R, A = PI * rb * rb;
    const double v = 1e-3, du = v * DT;
    dem_group_set_motion(d, 1, (const double[3]){ v, 0, 0 }, NULL);
    dem_bond_info_t b;
    double f1[3];
    long n = 0;
    for (;;) {
        step1(d, &b, f1);
        n++;
        double u = (double)n * du;
        if (!b.intact)
            break;
        assert_close(f1[0], -c.pb_kn_pa_per_m * A * u, 1e-9 * c.pb_sigma_pa * A);
        assert_true(n < 20000);
    }
    double u_break = (double)n * du;
    assert_true(c.pb_kn_pa_per_m * u_break >= c.pb_sigma_pa);
    assert_true(c.pb_kn_pa_per_m * (u_break - du) < c.pb_sigma_pa);
    assert_int_equal(b.mode, 1);
    dem_destroy(d);
}

/* Sheared: Fs = ks_b A u until |Fs| / A reaches tau_c. */
static void parallel_bond_sheared_breaks_at_its_shear_strength(void **state)
{
    (void)state;
    dem_config_t c = parallel_bond();
    dem_t *d = pair(&c);
    const double rb = c.pb_radius_mult * R, A = PI * rb * rb;
    const double v = 1e-3, du = v * DT;
    dem_group_set_motion(d, 1, (const double[3]){ 0, 0, v }, NULL);
    dem_bond_info_t b;
    double f1[3];
    long n = 0;
    for (;;) {
        step1(d, &b, f1);
        n++;
        double u = (double)n * du;
        if (!b.intact)
            break;
        double theta = u / (2.0 * R), ref = c.pb_ks_pa_per_m * A * u;
        assert_close(f1[2], -ref, 1e-12 + 2.0 * theta * theta * ref);
        assert_true(n < 20000);
    }
    double u_break = (double)n * du;
    assert_true(c.pb_ks_pa_per_m * u_break * (1.0 + 1e-4) >= c.pb_tau_pa);
    assert_true(c.pb_ks_pa_per_m * (u_break - du) * (1.0 - 1e-4) < c.pb_tau_pa);
    assert_int_equal(b.mode, 2);
    dem_destroy(d);
}

/* Bent by counter-rotation: M = kn_b I theta, breaking when M R / I reaches
 * sigma_c; twisted: M = ks_b J theta, breaking when M R / J reaches tau_c. */
static void parallel_bond_bent_and_twisted_break_at_their_strengths(void **state)
{
    (void)state;
    const dem_config_t c = parallel_bond();
    const double rb = c.pb_radius_mult * R, I = 0.25 * PI * rb * rb * rb * rb, J = 2.0 * I;
    const double w = 2.0;
    for (int axis = 2; axis >= 0; axis -= 2) { /* z: bending, x (the bond's axis): twist */
        dem_t *d = pair(&c);
        double spin[3] = { 0, 0, 0 };
        spin[axis] = w;
        dem_group_set_motion(d, 1, NULL, spin);
        spin[axis] = -w;
        dem_group_set_motion(d, 0, NULL, spin);
        const double k = axis == 2 ? c.pb_kn_pa_per_m * I : c.pb_ks_pa_per_m * J;
        const double strength = axis == 2 ? c.pb_sigma_pa : c.pb_tau_pa;
        const double lever = axis == 2 ? rb / I : rb / J; /* stress per moment */
        dem_bond_info_t b;
        double f1[3];
        long n = 0;
        for (;;) {
            step1(d, &b, f1);
            n++;
            double theta = 2.0 * w * DT * (double)n; /* relative rotation */
            if (!b.intact)
                break;
            /* Moment on sphere 0 is +k theta about the axis of the spin of 1. */
            assert_close(b.moment[axis], k * theta, 1e-9 * strength / lever);
            dem_particle_t p;
            dem_particle(d, 0, &p);
            assert_close(p.torque[axis], k * theta, 1e-9 * strength / lever);
            assert_close(f1[0], 0.0, 1e-12);
            assert_true(n < 20000);
        }
        double theta_break = 2.0 * w * DT * (double)n;
        assert_true(k * theta_break * lever >= strength * (1.0 - 1e-12));
        assert_true(k * (theta_break - 2.0 * w * DT) * lever < strength);
        assert_int_equal(b.mode, axis == 2 ? 1 : 2);
        dem_destroy(d);
    }
}

/* An unbonded pair: pushes only in compression and slides at mu Fn. */
static void contact_pushes_and_slides_at_mu(void **state)
{
    (void)state;
    dem_config_t c = contact_bond();
    c.bond_gap = -1.0; /* no bonds */
    c.friction = 0.5;
    dem_t *d = pair(&c);
    dem_stats_t st;
    dem_stats(d, &st);
    assert_int_equal(st.bonds_made, 0);
    assert_int_equal(st.neighbour_pairs, 1);
    const double v = 1e-3;
    /* Press 2 um, then slide sideways. */
    dem_group_set_motion(d, 1, (const double[3]){ -v, 0, 0 }, NULL);
    dem_step(d, 2000, false);
    double f1[3];
    dem_group_force(d, 1, f1);
    assert_close(f1[0], c.kn_n_per_m * 2e-6, 1e-9);
    dem_group_set_motion(d, 1, (const double[3]){ 0, v, 0 }, NULL);
    dem_step(d, 3000, false);
    dem_group_force(d, 1, f1);
    /* Sliding: the shear force is mu times the normal force, along the pair's
     * present axis (it has turned by 3 um / 1 mm). */
    dem_particle_t p0, p1;
    dem_particle(d, 0, &p0);
    dem_particle(d, 1, &p1);
    double n[3], len = 0.0, fn = 0.0, fs2 = 0.0;
    for (int k = 0; k < 3; k++) {
        n[k] = p1.pos[k] - p0.pos[k];
        len += n[k] * n[k];
    }
    len = sqrt(len);
    for (int k = 0; k < 3; k++)
        fn += f1[k] * n[k] / len;
    for (int k = 0; k < 3; k++)
        fs2 += (f1[k] - fn * n[k] / len) * (f1[k] - fn * n[k] / len);
    assert_close(sqrt(fs2) / fabs(fn), c.friction, 1e-9);
    /* Pulled apart, it lets go: no force, no history. */
    dem_group_set_motion(d, 1, (const double[3]){ v, 0, 0 }, NULL);
    dem_step(d, 3000, false);
    dem_group_force(d, 1, f1);
    assert_close(f1[0], 0.0, 0.0);
    assert_close(f1[1], 0.0, 0.0);
    dem_destroy(d);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(contact_bond_pulled_breaks_at_its_normal_strength),
        cmocka_unit_test(contact_bond_sheared_breaks_at_its_shear_strength),
        cmocka_unit_test(contact_bond_rolled_loads_its_shear_spring),
        cmocka_unit_test(parallel_bond_pulled_breaks_at_its_tensile_strength),
        cmocka_unit_test(parallel_bond_sheared_breaks_at_its_shear_strength),
        cmocka_unit_test(parallel_bond_bent_and_twisted_break_at_their_strengths),
        cmocka_unit_test(contact_pushes_and_slides_at_mu),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
