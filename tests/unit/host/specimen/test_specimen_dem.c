/* test_specimen_dem.c - the DEM specimen behind host/specimen/specimen.h: presets and keys,
 * the step/stiffness/broken contract, VTK snapshots, bad keys refused. */
#include <setjmp.h>                         /* jmp_buf, for cmocka */
#include <stdarg.h>                         /* va_list, for cmocka */
#include <stddef.h>                         /* size_t, for cmocka */
#include <stdint.h>                         /* uint64_t */
#include <cmocka.h>                         /* test runner and asserts */
#include <math.h>                           /* fabs */
#include <stdio.h>                          /* snprintf, fopen */
#include <stdlib.h>                         /* mkdtemp, system */
#include <string.h>                         /* strstr */
#include <sys/stat.h>                       /* stat */
#include "dem_core/dumbbell.h"              /* dumbbell_default */
#include "host/common/hparams.h"            /* hparams_t, hparam_table */
#include "host/plant/plant_chain.h"         /* plant_chain_solve: the plant's series solve */
#include "host/specimen/specimen_dem.h"     /* the unit under test */
#include "host/specimen/specimen_elastic.h" /* a specimen that is not DEM */

static hparams_t defaults(void)
{
    hparams_t p;
    hparams_defaults(&p);
    return p;
}

/* The keys' defaults are the default preset, value for value, and every
 * preset can be laid into the keys. */
static void table_defaults_are_the_default_preset(void **state)
{
    (void)state;
    hparams_t p = defaults(), q = p;
    char err[256];
    assert_int_equal(specimen_dem_preset_apply("", &q, NULL, err, sizeof err), 0);
    for (int i = 0; i < HPARAM_COUNT; i++)
        if (p.v[i] != q.v[i])
            fail_msg("%s: table default %.17g, preset %.17g", hparam_table[i].key, p.v[i], q.v[i]);
    q = p;
    assert_int_equal(specimen_dem_preset_apply("model1", &q, NULL, err, sizeof err), 0);
    assert_true(q.v[HPARAM_DEM_KN_N_PER_M] == 1.5e6 && q.v[HPARAM_DEM_KS_N_PER_M] == 1.0e6);
    assert_true(q.v[HPARAM_DEM_NBOND_N] == 10.0 && q.v[HPARAM_DEM_SBOND_N] == 10.0);
    assert_true(q.v[HPARAM_DEM_DENSITY_KG_PER_M3] == 753.0 && q.v[HPARAM_DEM_FRICTION] == 1.0);
    q = p;
    bool set[HPARAM_COUNT] = { false };
    set[HPARAM_DEM_KN_N_PER_M] = true; /* the user's stays */
    assert_int_equal(specimen_dem_preset_apply("model2", &q, set, err, sizeof err), 0);
    assert_true(q.v[HPARAM_DEM_KN_N_PER_M] == p.v[HPARAM_DEM_KN_N_PER_M]);
    assert_true(q.v[HPARAM_DEM_NBOND_N] == 50.0);
    assert_int_equal(specimen_dem_preset_apply("model9", &q, NULL, err, sizeof err), -1);
    assert_non_null(strstr(err, "unknown DEM preset 'model9'"));
}

/* A preset fills the keys left at their defaults; a key set otherwise wins. */
static void preset_under_the_users_keys(void **state)
{
    (void)state;
    dumbbell_t g = dumbbell_default();
    hparams_t p = defaults();
    p.v[HPARAM_DEM_NBOND_N] = 12.0;
    char err[256];
    specimen_t *s = specimen_dem_create("model1", &g, &p, 5, err, sizeof err);
    if (s == NULL)
        fail_msg("%s", err);
    const dem_specimen_config_t *c = dem_specimen_config(specimen_dem_core(s));
    assert_true(c->model.kn_n_per_m == 1.5e6);  /* the preset's */
    assert_true(c->model.nbond_n == 12.0);      /* the user's */
    assert_true(c->pack.seed == 5);
    assert_true(c->pack.radius_max_m == 0.5e-3);
    s->ops->destroy(s);
}

/* The plant's contract: positive force in tension rising with elongation, a
 * stiffness near the curve's slope, not broken while elastic. */
static void steps_like_a_specimen(void **state)
{
    (void)state;
    dumbbell_t g = dumbbell_default();
    hparams_t p = defaults();
    char err[256];
    specimen_t *s = specimen_dem_create(NULL, &g, &p, 1, err, sizeof err);
    if (s == NULL)
        fail_msg("%s", err);
    assert_true(specimen_is_dem(s));
    assert_string_equal(s->ops->name, "dem");
    double k0 = s->ops->stiffness(s);
    assert_true(k0 > 0.0);
    double f = 0.0, u = 0.0;
    for (int t = 1; t <= 2000; t++) {
        u = t * 83.3333e-9; /* 5 mm/min */
        f = s->ops->step(s, u, 1e-3);
    }
    assert_false(s->ops->broken(s));
    /* The default is the fresh pith, 60 MPa through the whole machine: its
     * material modulus is 48.6 MPa (docs/series.md), so k = 1 / C(48.6 MPa). */
    double k_pith = 1.0 / dumbbell_compliance(&g, 48.6e6);
    assert_true(fabs(f / u - k_pith) < 0.1 * k_pith);
    specimen_dem_stats_t st;
    assert_int_equal(specimen_dem_stats(s, &st), 0);
    assert_true(fabs(st.dem.tangent_stiffness_n_per_m - f / u) < 0.03 * f / u);
    assert_true(s->ops->stiffness(s) >= st.dem.tick_stiffness_n_per_m);
    assert_true(st.dem.particles > 2000 && st.dem.particles < 2400);
    assert_int_equal(st.dem.steps, 2000 * 5); /* 5 steps per ms */
    assert_true(fabs(st.dem.time_s - 2.0) < 1e-9);
    assert_true(st.realtime_factor > 0.0);
    assert_true(st.dem.qs_ratio < 1e-2);
    /* Compressed back through zero: it pushes. */
    for (int t = 1; t <= 300; t++)
        f = s->ops->step(s, u - t * 1e-6, 1e-3);
    assert_true(f < 0.0);
    s->ops->destroy(s);
    /* Not a DEM specimen: the DEM calls say so. */
    specimen_t *e = specimen_elastic_create(&g, 60e6, 1.09e6, err, sizeof err);
    assert_non_null(e);
    assert_false(specimen_is_dem(e));
    assert_int_equal(specimen_dem_stats(e, &st), -1);
    assert_null(specimen_dem_core(e));
    assert_int_equal(specimen_dem_set_output(e, "/tmp", 0.1, err, sizeof err), -1);
    e->ops->destroy(e);
}

/* Keeps the specimen's force but reports only the quasi-static tangent: the
 * stiffness a static specimen would have. */
typedef struct {
    specimen_t base;
    specimen_t *inner;
} tangent_only_t;

static double to_step(specimen_t *s, double u, double dt)
{
    specimen_t *in = ((tangent_only_t *)s)->inner;
    return in->ops->step(in, u, dt);
}

static double to_stiffness(const specimen_t *s)
{
    specimen_dem_stats_t st;
    specimen_dem_stats(((const tangent_only_t *)s)->inner, &st);
    return st.dem.tangent_stiffness_n_per_m;
}

/* The plant's series solve (frame, grips that slip before they bite, specimen),
 * one specimen step per tick, at 5 mm/min: with the DEM's stiffness the force
 * climbs smoothly through the grips' toe; told only the quasi-static tangent,
 * the solve overshoots and rings (the mass-scaled spheres answer a 1 ms move
 * some 70 times stiffer). */
static void stable_in_the_plants_series_solve(void **state)
{
    (void)state;
    dumbbell_t g = dumbbell_default();
    hparams_t p = defaults();
    const plant_chain_config_t chain = {
        .frame_stiffness_n_per_m = p.v[HPARAM_FRAME_STIFFNESS_N_PER_MM] * 1e3,
        .toe_m = p.v[HPARAM_GRIP_TOE_MM] * 1e-3,
        .seat_force_n = p.v[HPARAM_GRIP_SEAT_FORCE_N],
    };
    for (int told_tangent = 0; told_tangent < 2; told_tangent++) {
        char err[256];
        specimen_t *dem = specimen_dem_create("", &g, &p, 1, err, sizeof err);
        assert_non_null(dem);
        static const specimen_ops_t ops = { "tangent", to_step, to_stiffness, NULL, NULL };
        tangent_only_t wrap = { { &ops }, dem };
        specimen_t *s = told_tangent ? &wrap.base : dem;
        double f = 0.0, u = 0.0, worst_dip = 0.0, fmax = 0.0;
        /* 1.8 s: the softer fresh preset of the whole-machine calibration
         * (docs/series.md) is past the toe and above 1 N by then */
        for (int t = 1; t <= 1800; t++) {
            double x = t * 83.3333e-9;
            plant_chain_specimen_t last = { .elongation_m = u, .force_n = f,
                                            .stiffness_n_per_m = s->ops->stiffness(s) };
            plant_chain_solution_t sol = plant_chain_solve(&chain, x, &last);
            u = sol.elongation_m;
            f = s->ops->step(s, u, 1e-3);
            if (fmax - f > worst_dip)
                worst_dip = fmax - f;
            fmax = f > fmax ? f : fmax;
        }
        print_message("told %s: force %.4f N after 1.8 s, worst dip %.3g N\n",
                      told_tangent ? "the tangent" : "its stiffness", f, worst_dip);
        if (!told_tangent) {
            /* Through the toe (about 1 N) to a steady rise, no dip to speak of. */
            assert_true(f > 1.0 && f < 2.0);
            assert_true(worst_dip < 1e-3 * f);
        } else {
            assert_true(worst_dip > 0.1 || !(f > 1.0 && f < 2.0));
        }
        dem->ops->destroy(dem);
    }
}

static int exists(const char *dir, const char *name)
{
    char path[512];
    struct stat sb;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return stat(path, &sb) == 0 && sb.st_size > 0;
}

/* Snapshots every 50 ms: at the first step, 50 and 100 ms; the series lists them. */
static void writes_vtk_snapshots(void **state)
{
    (void)state;
    char dir[] = "/tmp/test_specimen_dem_XXXXXX";
    assert_non_null(mkdtemp(dir));
    dumbbell_t g = dumbbell_default();
    hparams_t p = defaults();
    char err[256];
    specimen_t *s = specimen_dem_create("", &g, &p, 1, err, sizeof err);
    assert_non_null(s);
    char sub[300];
    snprintf(sub, sizeof sub, "%s/vtk", dir);
    assert_int_equal(specimen_dem_set_output(s, sub, 0.05, err, sizeof err), 0);
    for (int t = 1; t <= 120; t++)
        s->ops->step(s, t * 83.3333e-9, 1e-3);
    specimen_dem_stats_t st;
    specimen_dem_stats(s, &st);
    assert_int_equal(st.snapshots, 3);
    assert_string_equal(st.output_error, "");
    assert_true(exists(sub, "dem_particles_000000.vtk") && exists(sub, "dem_bonds_000002.vtk"));
    assert_false(exists(sub, "dem_particles_000003.vtk"));
    assert_true(exists(sub, "dem_particles.vtk.series") && exists(sub, "dem_bonds.vtk.series"));
    char path[400], text[4096];
    snprintf(path, sizeof path, "%s/dem_bonds.vtk.series", sub);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    size_t n = fread(text, 1, sizeof text - 1, f);
    text[n] = '\0';
    fclose(f);
    assert_non_null(strstr(text, "\"dem_bonds_000001.vtk\", \"time\" : 0.05 }"));
    s->ops->destroy(s);
    /* A directory that cannot be made is refused up front. */
    s = specimen_dem_create("", &g, &p, 1, err, sizeof err);
    assert_int_equal(specimen_dem_set_output(s, "/proc/no/such/dir", 0.05, err, sizeof err), -1);
    assert_non_null(strstr(err, "cannot create /proc/no/such/dir"));
    s->ops->destroy(s);
    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

static void expect_refused(hparam_id_t id, double v, const char *preset, const char *words)
{
    dumbbell_t g = dumbbell_default();
    hparams_t p = defaults();
    p.v[id] = v;
    char err[256] = "";
    specimen_t *s = specimen_dem_create(preset, &g, &p, 1, err, sizeof err);
    assert_null(s);
    if (strstr(err, words) == NULL)
        fail_msg("message '%s' does not say '%s'", err, words);
}

static void bad_keys_are_refused_with_their_names(void **state)
{
    (void)state;
    expect_refused(HPARAM_DEM_KN_N_PER_M, -2e6, "", "dem_kn_n_per_m: -2e+06 N/m is outside");
    expect_refused(HPARAM_DEM_POROSITY, 1.0, "model1", "dem_porosity: 1  is outside 0.001..0.999");
    expect_refused(HPARAM_DEM_POROSITY, 0.2, "", "porosity 0.2 is too dense");
    expect_refused(HPARAM_DEM_RADIUS_MAX_MM, 1.2, "", "particle radius 1.2 mm does not fit the 2 mm thickness");
    expect_refused(HPARAM_DEM_BOND_MODEL, 0.5, "", "dem_bond_model: 0.5 is neither 0");
    expect_refused(HPARAM_DEM_DAMPING, 1.5, "", "dem_damping: 1.5  is outside");
    dumbbell_t g = dumbbell_default();
    g.neck_width_m = 16e-3;
    hparams_t p = defaults();
    char err[256];
    assert_null(specimen_dem_create("", &g, &p, 1, err, sizeof err));
    assert_non_null(strstr(err, "neck width 16 mm must be less than the end width 15 mm"));
    assert_null(specimen_dem_create("model7", &g, &p, 1, err, sizeof err));
    assert_non_null(strstr(err, "unknown DEM preset 'model7'"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(table_defaults_are_the_default_preset),
        cmocka_unit_test(preset_under_the_users_keys),
        cmocka_unit_test(steps_like_a_specimen),
        cmocka_unit_test(stable_in_the_plants_series_solve),
        cmocka_unit_test(writes_vtk_snapshots),
        cmocka_unit_test(bad_keys_are_refused_with_their_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
