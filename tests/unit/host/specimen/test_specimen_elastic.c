/* test_specimen_elastic.c - the elastic-brittle dumb-bell: stiffness, break at strength, refusals. */
#include <setjmp.h>                         /* jmp_buf, for cmocka */
#include <stdarg.h>                         /* va_list, for cmocka */
#include <stddef.h>                         /* size_t, for cmocka */
#include <stdint.h>                         /* for cmocka */
#include <cmocka.h>                         /* test runner and asserts */
#include <math.h>                           /* fabs, nextafter, INFINITY, NAN */
#include <string.h>                         /* strstr, strcmp */
#include "dem_core/dumbbell.h"              /* geometry and compliance */
#include "host/specimen/specimen_elastic.h" /* the unit under test */
#include "tests/test_util.h"                /* assert_close */

static const double E = 60e6, S = 1.09e6; /* fresh pith, the paper's averages */

static specimen_t *make(const dumbbell_t *g, double e, double s)
{
    char err[200] = "";
    specimen_t *sp = specimen_elastic_create(g, e, s, err, sizeof err);
    assert_non_null(sp);
    return sp;
}

/* F = u / compliance, and the stiffness lies between a bar all of neck width
 * and one all of end width, both as long as the free length. */
static void stiffness_is_inverse_compliance(void **state)
{
    (void)state;
    dumbbell_t g = dumbbell_default();
    specimen_t *s = make(&g, E, S);
    double c = dumbbell_compliance(&g, E);
    assert_string_equal(s->ops->name, "elastic");
    assert_close(s->ops->stiffness(s), 1.0 / c, 1e-12 / c);
    const double us[] = { 1e-9, 1e-6, 1e-4, 0.5e-3, -1e-4 };
    for (size_t i = 0; i < sizeof us / sizeof us[0]; i++)
        assert_close(s->ops->step(s, us[i], 1e-3), us[i] / c, 1e-12 * fabs(us[i] / c));
    double k = 1.0 / c;
    double k_neck = E * g.thickness_m * g.neck_width_m / g.grip_distance_m;
    double k_end = E * g.thickness_m * g.end_width_m / g.grip_distance_m;
    assert_true(k > k_neck && k < k_end);
    assert_false(s->ops->broken(s));
    s->ops->destroy(s);
}

/* The force does not depend on the step length (no rate, no inertia). */
static void no_rate_dependence(void **state)
{
    (void)state;
    dumbbell_t g = dumbbell_default();
    specimen_t *s = make(&g, E, S);
    double f1 = s->ops->step(s, 0.2e-3, 1e-3);
    double f2 = s->ops->step(s, 0.2e-3, 10.0);
    assert_true(f1 == f2);
    s->ops->destroy(s);
}

/* Find the smallest elongation whose neck stress reaches the strength, to
 * the last bit: one ulp less holds (with the stress just below), that one
 * breaks and returns 0, and the specimen stays broken. */
static void breaks_exactly_at_strength(void **state)
{
    (void)state;
    dumbbell_t g = dumbbell_default();
    double k = 1.0 / dumbbell_compliance(&g, E), a = dumbbell_neck_area(&g);
    double u = S * a / k;
    while (k * u / a < S)
        u = nextafter(u, INFINITY);
    while (k * nextafter(u, 0.0) / a >= S)
        u = nextafter(u, 0.0);
    specimen_t *s = make(&g, E, S);
    double below = nextafter(u, 0.0);
    double f = s->ops->step(s, below, 1e-3);
    assert_close(f, k * below, 1e-12 * f);
    assert_true(f / a < S);
    assert_close(f / a, S, 1e-9 * S);
    assert_false(s->ops->broken(s));
    assert_close(s->ops->step(s, u, 1e-3), 0.0, 0.0);
    assert_true(s->ops->broken(s));
    assert_close(s->ops->stiffness(s), 0.0, 0.0);
    /* for good: unloading and reloading carry nothing */
    assert_close(s->ops->step(s, 0.0, 1e-3), 0.0, 0.0);
    assert_close(s->ops->step(s, 0.5 * u, 1e-3), 0.0, 0.0);
    assert_close(s->ops->step(s, -u, 1e-3), 0.0, 0.0);
    assert_true(s->ops->broken(s));
    s->ops->destroy(s);
}

/* Another strength, another geometry: the break force is strength x neck area. */
static void break_force_scales_with_neck(void **state)
{
    (void)state;
    dumbbell_t g = dumbbell_default();
    g.neck_width_m = 4e-3;
    g.thickness_m = 3e-3;
    const double strength = 0.86e6;
    double k = 1.0 / dumbbell_compliance(&g, 120e6);
    specimen_t *s = make(&g, 120e6, strength);
    double f_break = strength * 12e-6;
    double f = s->ops->step(s, 0.999 * f_break / k, 1e-3);
    assert_close(f, 0.999 * f_break, 1e-9 * f_break);
    assert_close(s->ops->step(s, 1.001 * f_break / k, 1e-3), 0.0, 0.0);
    assert_true(s->ops->broken(s));
    s->ops->destroy(s);
}

/* Compression is elastic and never breaks it. */
static void compression_never_breaks(void **state)
{
    (void)state;
    dumbbell_t g = dumbbell_default();
    specimen_t *s = make(&g, E, S);
    double k = 1.0 / dumbbell_compliance(&g, E);
    double u = -10.0 * S * dumbbell_neck_area(&g) / k;
    assert_close(s->ops->step(s, u, 1e-3), k * u, 1e-12 * fabs(k * u));
    assert_false(s->ops->broken(s));
    s->ops->destroy(s);
}

static void refuses_impossible_values(void **state)
{
    (void)state;
    char err[200];
    dumbbell_t g = dumbbell_default();
    const struct { double e, s; const char *word; } bad[] = {
        { 0.0, S, "modulus" }, { -1.0, S, "modulus" }, { NAN, S, "modulus" },
        { INFINITY, S, "modulus" }, { E, 0.0, "strength" }, { E, -5.0, "strength" },
        { E, NAN, "strength" },
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        err[0] = '\0';
        assert_null(specimen_elastic_create(&g, bad[i].e, bad[i].s, err, sizeof err));
        assert_non_null(strstr(err, bad[i].word));
    }
    dumbbell_t wide = g;
    wide.neck_width_m = 20e-3; /* wider than the ends */
    err[0] = '\0';
    assert_null(specimen_elastic_create(&wide, E, S, err, sizeof err));
    assert_non_null(strstr(err, "neck width"));
    dumbbell_t thin = g;
    thin.thickness_m = 0.0;
    err[0] = '\0';
    assert_null(specimen_elastic_create(&thin, E, S, err, sizeof err));
    assert_non_null(strstr(err, "thickness"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(stiffness_is_inverse_compliance),
        cmocka_unit_test(no_rate_dependence),
        cmocka_unit_test(breaks_exactly_at_strength),
        cmocka_unit_test(break_force_scales_with_neck),
        cmocka_unit_test(compression_never_breaks),
        cmocka_unit_test(refuses_impossible_values),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
