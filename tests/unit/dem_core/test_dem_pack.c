/* test_dem_pack.c - the random packing of the dumb-bell: inside, overlap-free,
 * at the porosity asked for, reproducible from the seed, bad input refused. */
#include <setjmp.h>            /* jmp_buf, for cmocka */
#include <stdarg.h>            /* va_list, for cmocka */
#include <stddef.h>            /* size_t, for cmocka */
#include <stdint.h>            /* uint64_t */
#include <cmocka.h>            /* test runner and asserts */
#include <math.h>              /* sqrt, fabs */
#include <string.h>            /* strstr, memcmp */
#include "dem_core/dem_pack.h" /* the unit under test */
#include "dem_core/dumbbell.h" /* dumbbell_default, dumbbell_width_at */

#define PI 3.14159265358979323846

/* Volume by brute midpoint integration of the width, independent of the closed form. */
static double volume_by_width(const dumbbell_t *g)
{
    const int n = 200000;
    double h = g->length_m / n, a = 0.0;
    for (int i = 0; i < n; i++)
        a += dumbbell_width_at(g, -0.5 * g->length_m + (i + 0.5) * h) * h;
    return a * g->thickness_m;
}

static void volume_matches_the_width_integral(void **state)
{
    (void)state;
    dumbbell_t g = dumbbell_default();
    double v = dem_dumbbell_volume(&g), ref = volume_by_width(&g);
    assert_true(fabs(v - ref) < 1e-6 * ref);
    /* Nearly a plain bar: a neck a micrometre narrower than the ends. */
    g.neck_width_m = 14.999e-3;
    assert_true(fabs(dem_dumbbell_volume(&g) - volume_by_width(&g)) < 1e-6 * volume_by_width(&g));
}

static void depth_is_the_distance_to_the_nearest_face(void **state)
{
    (void)state;
    dumbbell_t g = dumbbell_default();
    /* Centre of the neck: the faces are 1 mm away, the neck edges 2.5 mm. */
    assert_true(fabs(dem_dumbbell_depth(&g, 0.0, 0.0, 0.0) - 1e-3) < 1e-15);
    assert_true(fabs(dem_dumbbell_depth(&g, 0.0, 2.0e-3, 0.0) - 0.5e-3) < 1e-15);
    assert_true(fabs(dem_dumbbell_depth(&g, 44.5e-3, -7.0e-3, 0.9e-3) - 0.1e-3) < 1e-15);
    assert_true(dem_dumbbell_depth(&g, 0.0, 3.0e-3, 0.0) < 0.0);   /* beside the neck */
    assert_true(dem_dumbbell_depth(&g, 46e-3, 0.0, 0.0) < 0.0);    /* past the end */
    /* In the fillet, the edge is the arc centred at (12.5, 2.5 + 12.5) mm. */
    double x = 17.5e-3, yc = 15e-3, r = 12.5e-3;
    double edge = yc - sqrt(r * r - 5e-3 * 5e-3); /* the arc's y at this x */
    double y = edge - 0.3e-3;                      /* below the arc, at this x */
    double d = r - sqrt(5e-3 * 5e-3 + (y - yc) * (y - yc)); /* distance to the circle */
    assert_true(fabs(-dem_dumbbell_depth(&g, x, y, 0.0) - d) < 1e-12);
}

typedef struct {
    dem_packing_t p;
    dumbbell_t g;
    dem_pack_config_t c;
} packed_t;

static void check_packing(const packed_t *k)
{
    const dem_packing_t *p = &k->p;
    double solid = 0.0, worst_ov = 0.0, worst_wall = 0.0;
    for (size_t i = 0; i < p->n; i++) {
        assert_true(p->r[i] >= k->c.radius_min_m && p->r[i] <= k->c.radius_max_m);
        solid += 4.0 / 3.0 * PI * p->r[i] * p->r[i] * p->r[i];
        double out = p->r[i] - dem_dumbbell_depth(&k->g, p->x[i], p->y[i], p->z[i]);
        if (out / p->r[i] > worst_wall)
            worst_wall = out / p->r[i];
        /* All pairs, not the grid's: an independent check of the overlaps. */
        for (size_t j = i + 1; j < p->n; j++) {
            double dx = p->x[j] - p->x[i], dy = p->y[j] - p->y[i], dz = p->z[j] - p->z[i];
            double ov = p->r[i] + p->r[j] - sqrt(dx * dx + dy * dy + dz * dz);
            double rm = p->r[i] < p->r[j] ? p->r[i] : p->r[j];
            if (ov / rm > worst_ov)
                worst_ov = ov / rm;
        }
    }
    double porosity = 1.0 - solid / dem_dumbbell_volume(&k->g);
    /* Within one sphere of the target, and the reported value is the real one. */
    assert_true(fabs(porosity - k->c.porosity) < 1.5 / (double)p->n);
    assert_true(fabs(porosity - p->porosity) < 1e-12);
    /* Relaxed below the tolerance, or jammed with overlaps below the jammed limit;
     * either way what it reports is what there is. */
    const double limit = p->max_overlap <= k->c.overlap_tol ? k->c.overlap_tol : k->c.overlap_jammed;
    assert_true(p->max_overlap <= limit);
    assert_true(worst_ov <= p->max_overlap * (1.0 + 1e-9) + 1e-12);
    assert_true(worst_wall <= p->max_overlap * (1.0 + 1e-9) + 1e-12);
    for (size_t i = 1; i < p->n; i++) /* sorted along the specimen */
        assert_true(p->x[i] >= p->x[i - 1]);
}

static void default_packing_is_dense_inside_and_overlap_free(void **state)
{
    (void)state;
    packed_t k = { .g = dumbbell_default(), .c = dem_pack_config_default() };
    char err[256];
    assert_int_equal(dem_pack_dumbbell(&k.g, &k.c, &k.p, err, sizeof err), 0);
    /* The "about 2 200 spheres" at 0.43-0.5 mm. */
    assert_true(k.p.n > 2000 && k.p.n < 2400);
    check_packing(&k);
    /* Both layers used: spheres sit across the whole thickness. */
    double zmin = 1.0, zmax = -1.0;
    for (size_t i = 0; i < k.p.n; i++) {
        zmin = k.p.z[i] < zmin ? k.p.z[i] : zmin;
        zmax = k.p.z[i] > zmax ? k.p.z[i] : zmax;
    }
    assert_true(zmin < -0.4e-3 && zmax > 0.4e-3);
    dem_packing_free(&k.p);
}

static void count_follows_the_radius(void **state)
{
    (void)state;
    /* About 1 000 and over 5 000 particles, each count the one the porosity asks:
     * N = (1 - porosity) V / <4/3 pi r^3> for radii uniform in [a, b]. */
    const struct { double a, b, porosity; size_t lo, hi; } cases[] = {
        { 0.55e-3, 0.6e-3, 0.58, 900, 1100 },
        { 0.33e-3, 0.37e-3, 0.50, 5000, 5600 },
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        packed_t k = { .g = dumbbell_default(), .c = dem_pack_config_default() };
        k.c.radius_min_m = cases[c].a;
        k.c.radius_max_m = cases[c].b;
        k.c.porosity = cases[c].porosity;
        char err[256];
        assert_int_equal(dem_pack_dumbbell(&k.g, &k.c, &k.p, err, sizeof err), 0);
        double a = cases[c].a, b = cases[c].b;
        double mean_r3 = (b * b * b * b - a * a * a * a) / (4.0 * (b - a));
        double expect = (1.0 - cases[c].porosity) * dem_dumbbell_volume(&k.g) / (4.0 / 3.0 * PI * mean_r3);
        assert_true(k.p.n >= cases[c].lo && k.p.n <= cases[c].hi);
        assert_true(fabs((double)k.p.n - expect) < 0.03 * expect);
        check_packing(&k);
        dem_packing_free(&k.p);
    }
}

/* Every seed packs the default: where one jams just short of the porosity, the
 * overlaps left are small (a compacted assembly; the bonds are stress free). */
static void every_seed_packs_the_default(void **state)
{
    (void)state;
    packed_t k = { .g = dumbbell_default(), .c = dem_pack_config_default() };
    for (uint64_t seed = 22; seed < 28; seed++) {
        k.c.seed = seed;
        char err[256];
        if (dem_pack_dumbbell(&k.g, &k.c, &k.p, err, sizeof err) != 0)
            fail_msg("seed %lu: %s", (unsigned long)seed, err);
        assert_true(k.p.max_overlap <= k.c.overlap_jammed);
        dem_packing_free(&k.p);
    }
    /* A case that jams (porosity 0.505, seed 1): kept within the jammed limit,
     * refused when no jammed packing is accepted. */
    k.c.seed = 1;
    k.c.porosity = 0.505;
    char err[256];
    assert_int_equal(dem_pack_dumbbell(&k.g, &k.c, &k.p, err, sizeof err), 0);
    assert_true(k.p.max_overlap > k.c.overlap_tol && k.p.max_overlap <= k.c.overlap_jammed);
    check_packing(&k);
    dem_packing_free(&k.p);
    k.c.overlap_jammed = 0.0;
    assert_int_equal(dem_pack_dumbbell(&k.g, &k.c, &k.p, err, sizeof err), -1);
    assert_non_null(strstr(err, "porosity 0.505 is too dense"));
}

static void same_seed_same_packing(void **state)
{
    (void)state;
    dumbbell_t g = dumbbell_default();
    dem_pack_config_t c = dem_pack_config_default();
    c.radius_min_m = c.radius_max_m = 0.5e-3;
    c.porosity = 0.55;
    dem_packing_t a, b, d;
    char err[256];
    assert_int_equal(dem_pack_dumbbell(&g, &c, &a, err, sizeof err), 0);
    assert_int_equal(dem_pack_dumbbell(&g, &c, &b, err, sizeof err), 0);
    c.seed = 2;
    assert_int_equal(dem_pack_dumbbell(&g, &c, &d, err, sizeof err), 0);
    assert_int_equal(a.n, b.n);
    assert_memory_equal(a.x, b.x, a.n * sizeof *a.x);
    assert_memory_equal(a.z, b.z, a.n * sizeof *a.z);
    assert_true(d.n == a.n); /* mono-size: the count is fixed by the porosity */
    assert_true(memcmp(a.x, d.x, a.n * sizeof *a.x) != 0);
    dem_packing_free(&a);
    dem_packing_free(&b);
    dem_packing_free(&d);
}

static void expect_refused(const dumbbell_t *g, const dem_pack_config_t *c, const char *words)
{
    dem_packing_t p;
    char err[256] = "";
    assert_int_equal(dem_pack_dumbbell(g, c, &p, err, sizeof err), -1);
    if (strstr(err, words) == NULL)
        fail_msg("message '%s' does not say '%s'", err, words);
    assert_int_equal(p.n, 0);
}

static void impossible_input_is_refused(void **state)
{
    (void)state;
    const dumbbell_t g0 = dumbbell_default();
    const dem_pack_config_t c0 = dem_pack_config_default();
    dumbbell_t g = g0;
    dem_pack_config_t c = c0;
    c.porosity = 0.0;
    expect_refused(&g, &c, "porosity must be inside (0, 1)");
    c.porosity = 1.0;
    expect_refused(&g, &c, "porosity must be inside (0, 1)");
    c.porosity = -0.2;
    expect_refused(&g, &c, "porosity must be inside (0, 1)");
    c = c0;
    c.radius_min_m = -0.1e-3;
    expect_refused(&g, &c, "radii must be positive");
    c = c0;
    c.radius_min_m = 0.6e-3;
    c.radius_max_m = 2.5e-3; /* larger than the 2 mm thickness */
    expect_refused(&g, &c, "does not fit the 2 mm thickness");
    c = c0;
    c.radius_min_m = 0.6e-3;
    c.radius_max_m = 0.4e-3;
    expect_refused(&g, &c, "min <= max");
    c = c0;
    g.neck_width_m = 16e-3; /* wider than the ends */
    expect_refused(&g, &c, "must be less than the end width");
    g = g0;
    c.porosity = 0.3; /* denser than two layers of spheres can be */
    expect_refused(&g, &c, "too dense");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(volume_matches_the_width_integral),
        cmocka_unit_test(depth_is_the_distance_to_the_nearest_face),
        cmocka_unit_test(default_packing_is_dense_inside_and_overlap_free),
        cmocka_unit_test(count_follows_the_radius),
        cmocka_unit_test(every_seed_packs_the_default),
        cmocka_unit_test(same_seed_same_packing),
        cmocka_unit_test(impossible_input_is_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
