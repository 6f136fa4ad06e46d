/* test_dem_vtk.c - the legacy VTK snapshots: well-formed, every particle and
 * bond in them, values as the model has them, broken bonds marked. */
#include <setjmp.h>           /* jmp_buf, for cmocka */
#include <stdarg.h>           /* va_list, for cmocka */
#include <stddef.h>           /* size_t, for cmocka */
#include <stdint.h>           /* int8_t */
#include <cmocka.h>           /* test runner and asserts */
#include <math.h>             /* fabs */
#include <stdio.h>            /* tmpfile, fgets, sscanf */
#include <stdlib.h>           /* atoi, atof */
#include <string.h>           /* strlen, strncmp */
#include "dem_core/dem.h"     /* the model */
#include "dem_core/dem_vtk.h" /* the unit under test */

#define R 0.5e-3

/* A chain: fixed grip sphere, three free ones, moving grip sphere. */
static dem_t *chain(void)
{
    const double x[5] = { 0, 2 * R, 4 * R, 6 * R, 8 * R }, y[5] = { 0 }, z[5] = { 0 };
    const double r[5] = { R, R, R, R, R };
    const int8_t g[5] = { 0, DEM_FREE, DEM_FREE, DEM_FREE, 1 };
    dem_config_t c = dem_config_default();
    c.bond_gap = 0.1;
    c.strength_cov = 0.3; /* so that one bond goes first */
    const dem_input_t in = { 5, x, y, z, r, g };
    char err[256];
    dem_t *d = dem_create(&c, &in, 3, err, sizeof err);
    if (d == NULL)
        fail_msg("%s", err);
    return d;
}

/* Reads the next line that is not blank. */
static int line(FILE *f, char *buf, size_t len)
{
    while (fgets(buf, (int)len, f) != NULL)
        if (buf[0] != '\n')
            return 1;
    return 0;
}

static void expect(FILE *f, const char *text)
{
    char buf[256];
    assert_true(line(f, buf, sizeof buf));
    if (strncmp(buf, text, strlen(text)) != 0)
        fail_msg("expected '%s', got '%s'", text, buf);
}

static void skip_points(FILE *f, size_t n)
{
    char buf[256];
    for (size_t i = 0; i < n; i++)
        assert_true(line(f, buf, sizeof buf));
}

static void particles_file_has_every_sphere_and_its_state(void **state)
{
    (void)state;
    dem_t *d = chain();
    dem_group_set_motion(d, 1, (const double[3]){ 1e-2, 0, 0 }, NULL);
    dem_step(d, 50, false);
    FILE *f = tmpfile();
    assert_non_null(f);
    assert_int_equal(dem_vtk_write_particles(d, f), 0);
    rewind(f);
    expect(f, "# vtk DataFile Version 3.0");
    expect(f, "tensile DEM particles t=");
    expect(f, "ASCII");
    expect(f, "DATASET POLYDATA");
    expect(f, "POINTS 5 double");
    char buf[256];
    for (size_t i = 0; i < 5; i++) {
        dem_particle_t p;
        dem_particle(d, i, &p);
        double x, y, z;
        assert_true(line(f, buf, sizeof buf));
        assert_int_equal(sscanf(buf, "%lf %lf %lf", &x, &y, &z), 3);
        assert_true(fabs(x - p.pos[0]) < 1e-9 * R && fabs(y - p.pos[1]) < 1e-12);
    }
    expect(f, "VERTICES 5 10");
    skip_points(f, 5);
    expect(f, "POINT_DATA 5");
    expect(f, "SCALARS radius double 1");
    expect(f, "LOOKUP_TABLE default");
    skip_points(f, 5);
    expect(f, "VECTORS velocity double");
    skip_points(f, 5);
    expect(f, "VECTORS force double");
    for (size_t i = 0; i < 5; i++) {
        dem_particle_t p;
        dem_particle(d, i, &p);
        double fx, fy, fz;
        assert_true(line(f, buf, sizeof buf));
        assert_int_equal(sscanf(buf, "%lf %lf %lf", &fx, &fy, &fz), 3);
        assert_true(fabs(fx - p.force[0]) <= 1e-5 * fabs(p.force[0]) + 1e-300);
    }
    expect(f, "VECTORS spin double");
    skip_points(f, 5);
    expect(f, "SCALARS group int 1");
    expect(f, "LOOKUP_TABLE default");
    int g[5];
    for (int i = 0; i < 5; i++) {
        assert_true(line(f, buf, sizeof buf));
        g[i] = atoi(buf);
    }
    assert_int_equal(g[0], 0);
    assert_int_equal(g[2], -1);
    assert_int_equal(g[4], 1);
    expect(f, "SCALARS bonds int 1");
    fclose(f);
    dem_destroy(d);
}

static void bonds_file_marks_the_broken_ones(void **state)
{
    (void)state;
    dem_t *d = chain();
    /* Pull until one bond has gone. */
    dem_group_set_motion(d, 1, (const double[3]){ 1e-3, 0, 0 }, NULL);
    dem_stats_t st;
    for (int i = 0; i < 100000; i++) {
        dem_step(d, 10, false);
        dem_stats(d, &st);
        if (st.bonds_broken > 0)
            break;
    }
    assert_true(st.bonds_broken >= 1);
    assert_int_equal(st.bonds_made, 4);
    FILE *f = tmpfile();
    assert_non_null(f);
    assert_int_equal(dem_vtk_write_bonds(d, f), 0);
    rewind(f);
    expect(f, "# vtk DataFile Version 3.0");
    expect(f, "tensile DEM bonds t=");
    expect(f, "ASCII");
    expect(f, "DATASET POLYDATA");
    expect(f, "POINTS 5 double");
    skip_points(f, 5);
    expect(f, "LINES 4 12");
    char buf[256];
    for (size_t k = 0; k < 4; k++) {
        dem_bond_info_t b;
        dem_bond(d, k, &b);
        unsigned two, i, j;
        assert_true(line(f, buf, sizeof buf));
        assert_int_equal(sscanf(buf, "%u %u %u", &two, &i, &j), 3);
        assert_int_equal(two, 2);
        assert_int_equal(i, b.i);
        assert_int_equal(j, b.j);
    }
    expect(f, "CELL_DATA 4");
    expect(f, "SCALARS normal_force double 1");
    expect(f, "LOOKUP_TABLE default");
    for (size_t k = 0; k < 4; k++) {
        dem_bond_info_t b;
        dem_bond(d, k, &b);
        assert_true(line(f, buf, sizeof buf));
        assert_true(fabs(atof(buf) - b.normal_n) <= 1e-5 * fabs(b.normal_n) + 1e-300);
    }
    for (int c = 0; c < 3; c++) { /* shear, |force|, broke_at_s */
        assert_true(line(f, buf, sizeof buf));
        assert_int_equal(strncmp(buf, "SCALARS ", 8), 0);
        expect(f, "LOOKUP_TABLE default");
        skip_points(f, 4);
    }
    expect(f, "SCALARS broken int 1");
    expect(f, "LOOKUP_TABLE default");
    size_t broken = 0;
    for (size_t k = 0; k < 4; k++) {
        dem_bond_info_t b;
        dem_bond(d, k, &b);
        assert_true(line(f, buf, sizeof buf));
        assert_int_equal(atoi(buf), b.intact ? 0 : 1);
        broken += b.intact ? 0 : 1;
    }
    assert_int_equal(broken, st.bonds_broken);
    assert_false(line(f, buf, sizeof buf)); /* nothing after */
    fclose(f);
    dem_destroy(d);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(particles_file_has_every_sphere_and_its_state),
        cmocka_unit_test(bonds_file_marks_the_broken_ones),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
