/* test_dem_lattice.c - regular packings against their lattice formulas, energy
 * conservation without damping, and Newton's third law over a whole model. */
#include <setjmp.h>       /* jmp_buf, for cmocka */
#include <stdarg.h>       /* va_list, for cmocka */
#include <stddef.h>       /* size_t, for cmocka */
#include <stdint.h>       /* int8_t */
#include <cmocka.h>       /* test runner and asserts */
#include <math.h>         /* fabs, sqrt */
#include <stdlib.h>       /* malloc, free */
#include "dem_core/dem.h" /* the unit under test */

#define R 0.5e-3

typedef struct {
    size_t n;
    double *x, *y, *z, *r;
    int8_t *g;
} lattice_t;

static lattice_t lattice_alloc(size_t n)
{
    lattice_t l = { n, malloc(n * sizeof(double)), malloc(n * sizeof(double)),
                    malloc(n * sizeof(double)), malloc(n * sizeof(double)), malloc(n) };
    assert_non_null(l.x);
    assert_non_null(l.g);
    return l;
}

static void lattice_free(lattice_t *l)
{
    free(l->x);
    free(l->y);
    free(l->z);
    free(l->r);
    free(l->g);
}

static dem_t *build(const dem_config_t *c, const lattice_t *l)
{
    const dem_input_t in = { l->n, l->x, l->y, l->z, l->r, l->g };
    char err[256];
    dem_t *d = dem_create(c, &in, 7, err, sizeof err);
    if (d == NULL)
        fail_msg("%s", err);
    return d;
}

/* Pulls group 1 along x by delta over n steps, then holds it n_hold steps. */
static void pull_and_hold(dem_t *d, double delta, long n, long n_hold)
{
    double v = delta / ((double)n * dem_dt(d));
    dem_group_set_motion(d, 1, (const double[3]){ v, 0, 0 }, NULL);
    dem_step(d, n, false);
    dem_group_set_motion(d, 1, NULL, NULL);
    dem_step(d, n_hold, false);
}

/* Simple cubic, bonds along the axes only: chains of kn springs in series, in
 * parallel, so E = kn / (2R) exactly and Poisson's ratio is 0 (the lateral
 * bonds are not loaded), whatever ks. */
static void simple_cubic_modulus_is_kn_over_2r(void **state)
{
    (void)state;
    const int nx = 10, ny = 3, nz = 3;
    lattice_t l = lattice_alloc((size_t)(nx * ny * nz));
    size_t k = 0;
    for (int i = 0; i < nx; i++)
        for (int j = 0; j < ny; j++)
            for (int m = 0; m < nz; m++, k++) {
                l.x[k] = 2.0 * R * i;
                l.y[k] = 2.0 * R * j;
                l.z[k] = 2.0 * R * m;
                l.r[k] = R;
                l.g[k] = i == 0 ? 0 : (i == nx - 1 ? 1 : DEM_FREE);
            }
    dem_config_t c = dem_config_default();
    c.bond_gap = 0.1; /* nearest neighbours only */
    dem_t *d = build(&c, &l);
    dem_stats_t st;
    dem_stats(d, &st);
    /* Axis neighbours only (diagonals are 0.41 mm apart, beyond the 0.05 mm gap),
     * none inside a grip layer. */
    assert_int_equal(st.bonds_made, (size_t)((nx - 1) * ny * nz + 2 * (nx - 2) * (ny - 1) * nz));
    const double delta = 1e-6;
    pull_and_hold(d, delta, 4000, 20000);
    double f0[3], f1[3];
    dem_group_force(d, 0, f0);
    dem_group_force(d, 1, f1);
    const double area = ny * nz * (2.0 * R) * (2.0 * R), length = (nx - 1) * 2.0 * R;
    const double e_lattice = c.kn_n_per_m / (2.0 * R);
    const double e_model = -f1[0] / area * length / delta;
    print_message("simple cubic: E %.6g Pa (lattice %.6g)\n", e_model, e_lattice);
    assert_true(fabs(e_model - e_lattice) < 0.01 * e_lattice);
    assert_true(fabs(f0[0] + f1[0]) < 1e-6 * fabs(f1[0])); /* at rest: both grips agree */
    /* No lateral contraction: a middle particle has not moved across. */
    dem_particle_t p;
    dem_particle(d, (size_t)(5 * ny * nz + 0), &p);
    assert_true(fabs(p.pos[1]) < 1e-6 * delta && fabs(p.pos[2]) < 1e-6 * delta);
    dem_destroy(d);
    lattice_free(&l);
}

/* The triangular (hexagonal) sheet, one sphere thick, rows along x. Affine
 * strain with both springs gives, per unit thickness-free sheet of bond length a:
 *   W = 1/sqrt(3) [kn (e1^2 + (e1 + 3 e2)^2 / 8) + ks 3/8 (e2 - e1)^2],
 * so under uniaxial stress nu = (kn - ks) / (3 kn + ks) and the sheet's
 * stiffness E2 = dW/de1 / e1 at e2 = -nu e1. The free edges of such a sheet are
 * in equilibrium under that state, so away from the grips it is exact; an
 * "extensometer" on the middle columns measures the strain there. */
static void triangular_sheet_modulus_and_poisson_ratio(void **state)
{
    (void)state;
    const int cols = 40, rows = 7;
    const double a = 2.0 * R, h = a * sqrt(3.0) / 2.0;
    lattice_t l = lattice_alloc((size_t)(cols * rows));
    size_t k = 0;
    for (int j = 0; j < rows; j++)
        for (int i = 0; i < cols; i++, k++) {
            l.x[k] = a * (i + 0.5 * (j % 2));
            l.y[k] = h * j;
            l.z[k] = 0.0;
            l.r[k] = R;
            l.g[k] = i < 2 ? 0 : (i >= cols - 2 ? 1 : DEM_FREE);
        }
    dem_config_t c = dem_config_default();
    c.bond_gap = 0.1; /* nearest neighbours only */
    dem_t *d = build(&c, &l);
    /* Gauge: columns 15 and 24 of the rows, on both sides of the middle. */
    double x0[2] = { 0, 0 }, y0[2] = { 0, 0 };
    const int gauge[2] = { 15, 24 };
    for (int s = 0; s < 2; s++)
        for (int j = 0; j < rows; j++)
            x0[s] += l.x[(size_t)(j * cols + gauge[s])] / rows;
    for (int i = gauge[0]; i <= gauge[1]; i++) {
        y0[0] += l.y[(size_t)i] / (gauge[1] - gauge[0] + 1);
        y0[1] += l.y[(size_t)((rows - 1) * cols + i)] / (gauge[1] - gauge[0] + 1);
    }
    const double delta = 2e-6;
    pull_and_hold(d, delta, 5000, 60000);
    double x1[2] = { 0, 0 }, y1[2] = { 0, 0 };
    dem_particle_t p;
    for (int s = 0; s < 2; s++)
        for (int j = 0; j < rows; j++) {
            dem_particle(d, (size_t)(j * cols + gauge[s]), &p);
            x1[s] += p.pos[0] / rows;
        }
    for (int i = gauge[0]; i <= gauge[1]; i++) {
        dem_particle(d, (size_t)i, &p);
        y1[0] += p.pos[1] / (gauge[1] - gauge[0] + 1);
        dem_particle(d, (size_t)((rows - 1) * cols + i), &p);
        y1[1] += p.pos[1] / (gauge[1] - gauge[0] + 1);
    }
    const double e1 = (x1[1] - x1[0]) / (x0[1] - x0[0]) - 1.0;
    const double e2 = (y1[1] - y1[0]) / (y0[1] - y0[0]) - 1.0;
    double f1[3];
    dem_group_force(d, 1, f1);
    const double kn = c.kn_n_per_m, ks = c.ks_n_per_m;
    const double nu = (kn - ks) / (3.0 * kn + ks);
    /* Per unit e1, a horizontal bond pulls kn a; a 60-degree one, from its
     * normal and shear springs, kn a (1 - 3 nu) / 8 + 3/8 ks a (1 + nu) along x.
     * A cut across the sheet meets one of each per row, less one diagonal (there
     * are rows - 1 gaps between rows): the sheet's lattice force. Per row that is
     * h dW/de1, the bulk modulus of the energy above. */
    const double f_h = kn * a, f_d = kn * a * (1.0 - 3.0 * nu) / 8.0 + 0.375 * ks * a * (1.0 + nu);
    const double f_lattice = rows * (f_h + f_d) - f_d;
    const double e2_ref = -nu;
    const double stiff = (kn * (2.0 + (1.0 + 3.0 * e2_ref) / 4.0) - ks * 0.75 * (e2_ref - 1.0)) / sqrt(3.0);
    assert_true(fabs(stiff * h - (f_h + f_d)) < 1e-9 * stiff * h); /* the two views agree */
    const double f_model = -f1[0] / e1;
    print_message("sheet: %.6g N per unit strain (lattice %.6g), nu %.5f (lattice %.5f)\n",
                  f_model, f_lattice, -e2 / e1, nu);
    assert_true(fabs(f_model - f_lattice) < 0.01 * f_lattice);
    assert_true(fabs(-e2 / e1 - nu) < 0.01 * nu + 1e-3);
    dem_destroy(d);
    lattice_free(&l);
}

/* A jittered cubic block: bonds of every orientation, lengths and levers. */
static lattice_t jittered_block(int n, double jitter)
{
    lattice_t l = lattice_alloc((size_t)(n * n * n));
    uint64_t s = 12345;
    size_t k = 0;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            for (int m = 0; m < n; m++, k++) {
                double u[4];
                for (int q = 0; q < 4; q++) { /* a small LCG is enough for jitter */
                    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
                    u[q] = (double)(s >> 11) * 0x1.0p-53 - 0.5;
                }
                l.x[k] = 2.0 * R * i + jitter * R * u[0];
                l.y[k] = 2.0 * R * j + jitter * R * u[1];
                l.z[k] = 2.0 * R * m + jitter * R * u[2];
                l.r[k] = R * (1.0 + 0.1 * u[3]);
                l.g[k] = DEM_FREE;
            }
    return l;
}

static void random_motion(dem_t *d, size_t n, double v, double w)
{
    uint64_t s = 99;
    for (size_t i = 0; i < n; i++) {
        double u[6];
        for (int q = 0; q < 6; q++) {
            s = s * 6364136223846793005ULL + 1442695040888963407ULL;
            u[q] = (double)(s >> 11) * 0x1.0p-53 - 0.5;
        }
        dem_particle_set_motion(d, i, (const double[3]){ v * u[0], v * u[1], v * u[2] },
                                (const double[3]){ w * u[3], w * u[4], w * u[5] });
    }
}

/* No damping, nothing breaks: velocity Verlet keeps the energy. With the
 * leapfrog's kinetic energy (1/2 m v(n-1/2).v(n+1/2)) the energy is exactly
 * constant for linear springs; what moves it is the geometric non-linearity
 * (turning bonds, the shear law carried into the new contact plane), which the
 * integrator follows with an error of order (omega dt)^2 times the strain. At
 * a fifth of the critical step and vibrations of 1e-5 strain that is below 1e-6
 * (at 0.8 of it, as the specimen runs, about 1e-5: docs/dem.md). */
static void energy_is_conserved_without_damping(void **state)
{
    (void)state;
    lattice_t l = jittered_block(4, 0.1);
    dem_config_t c = dem_config_default();
    c.damping = 0.0;
    c.bond_gap = 0.5; /* diagonals stay unbonded; axis pairs all bond */
    c.nbond_n = c.sbond_n = 1e9;
    c.dt_safety = 0.2;
    dem_t *d = build(&c, &l);
    /* Vibrations of about 1e-5 strain, spins of the same order. */
    random_motion(d, l.n, 0.02, 40.0);
    dem_energy_t e0, e1;
    dem_step(d, 10, true); /* springs loaded, by the first moves */
    dem_energy(d, &e0);
    dem_step(d, 99999, false);
    dem_step(d, 1, true);
    dem_energy(d, &e1);
    double E0 = e0.kinetic_j + e0.strain_j, E1 = e1.kinetic_j + e1.strain_j;
    dem_stats_t st;
    dem_stats(d, &st);
    assert_int_equal(st.steps, 100010);
    assert_int_equal(st.bonds_broken, 0);
    assert_true(e0.strain_j > 0.0 && e1.strain_j > 0.0 && e0.kinetic_j > 0.0);
    print_message("energy drift over 1e5 steps: %.3e (E = %.4e J)\n", fabs(E1 - E0) / E0, E0);
    assert_true(fabs(E1 - E0) < 1e-6 * E0);
    dem_destroy(d);
    lattice_free(&l);
}

/* Newton's third law: forces and moments of every pair cancel over the model. */
static void internal_forces_sum_to_zero(void **state)
{
    (void)state;
    const dem_bond_model_t models[2] = { DEM_BOND_CONTACT, DEM_BOND_PARALLEL };
    for (int m = 0; m < 2; m++) {
        lattice_t l = jittered_block(5, 0.2);
        dem_config_t c = dem_config_default();
        c.bond_model = models[m];
        c.bond_gap = 0.3;
        dem_t *d = build(&c, &l);
        random_motion(d, l.n, 0.5, 1000.0);
        dem_step(d, 200, false);
        double f[3], mo[3], scale_f = 0.0, scale_m = 0.0;
        dem_force_balance(d, f, mo);
        for (size_t i = 0; i < l.n; i++) {
            dem_particle_t p;
            dem_particle(d, i, &p);
            double fa = sqrt(p.force[0] * p.force[0] + p.force[1] * p.force[1] + p.force[2] * p.force[2]);
            scale_f += fa;
            scale_m += fa * sqrt(p.pos[0] * p.pos[0] + p.pos[1] * p.pos[1] + p.pos[2] * p.pos[2]);
        }
        assert_true(scale_f > 0.0);
        for (int k = 0; k < 3; k++) {
            assert_true(fabs(f[k]) < 1e-13 * scale_f);
            assert_true(fabs(mo[k]) < 1e-12 * scale_m);
        }
        dem_destroy(d);
        lattice_free(&l);
    }
}

/* The strain energy a step reports is summed by the force pass of the step
 * before it (dem_step with more than one step), or counted by a pass of its
 * own (a single step): both must give the same energy, bonds breaking and
 * contacts closing included, for both bond models. */
static void strain_energy_from_the_force_pass(void **state)
{
    (void)state;
    const dem_bond_model_t models[2] = { DEM_BOND_CONTACT, DEM_BOND_PARALLEL };
    for (int m = 0; m < 2; m++) {
        lattice_t l = jittered_block(6, 0.2);
        dem_config_t c = dem_config_default();
        c.bond_model = models[m];
        c.bond_gap = 0.3;
        c.nbond_n = c.sbond_n = 0.2;                       /* weak enough to break */
        c.pb_sigma_pa = c.pb_tau_pa = 3e5;
        dem_t *fused = build(&c, &l), *apart = build(&c, &l);
        random_motion(fused, l.n, 1.0, 2000.0);
        random_motion(apart, l.n, 1.0, 2000.0);
        double worst = 0.0;
        for (int round = 0; round < 40; round++) {
            dem_step(fused, 5, true);
            dem_step(apart, 4, false);
            dem_step(apart, 1, true);
            dem_energy_t ef, ea;
            dem_energy(fused, &ef);
            dem_energy(apart, &ea);
            assert_true(ea.strain_j > 0.0);
            double rel = fabs(ef.strain_j - ea.strain_j) / ea.strain_j;
            worst = rel > worst ? rel : worst;
            assert_true(ef.kinetic_j == ea.kinetic_j); /* the same motion, bit for bit */
        }
        dem_stats_t sf, sa;
        dem_stats(fused, &sf);
        dem_stats(apart, &sa);
        print_message("model %d: %zu of %zu bonds broken, %zu contacts; worst relative "
                      "difference %.2e\n", m, sf.bonds_broken, sf.bonds_made, sf.contacts, worst);
        assert_int_equal(sf.bonds_broken, sa.bonds_broken);
        assert_true(sf.bonds_broken > 0 && sf.bonds_broken < sf.bonds_made);
        assert_true(worst < 1e-12); /* the same terms, summed in another order */
        dem_destroy(fused);
        dem_destroy(apart);
        lattice_free(&l);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(simple_cubic_modulus_is_kn_over_2r),
        cmocka_unit_test(triangular_sheet_modulus_and_poisson_ratio),
        cmocka_unit_test(energy_is_conserved_without_damping),
        cmocka_unit_test(internal_forces_sum_to_zero),
        cmocka_unit_test(strain_energy_from_the_force_pass),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
