/* test_fdist.c - host/series/fdist.c: the F distribution's tail against three
 * independent references: published table values (the 5 % and 1 % critical
 * values of F, NIST/SEMATECH e-Handbook of Statistical Methods, 1.3.6.7.3),
 * the closed forms that exist for d1 = 2 and d2 = 2, and a numeric
 * integration of the F density (Simpson's rule). */
#include <setjmp.h>              /* jmp_buf, for cmocka */
#include <stdarg.h>              /* va_list, for cmocka */
#include <stddef.h>              /* size_t, for cmocka */
#include <stdint.h>              /* for cmocka */
#include <cmocka.h>              /* test runner and asserts */
#include <math.h>                /* pow, sqrt, lgamma, exp */
#include "host/series/fdist.h"   /* fdist_* */
#include "tests/test_util.h"     /* assert_near */

typedef struct {
    double d1, d2, f05, f01; /* the table's critical values, three decimals */
} table_row_t;

static const table_row_t table[] = {
    { 1, 1, 161.448, 4052.181 }, { 1, 10, 4.965, 10.044 }, { 2, 10, 4.103, 7.559 },
    { 3, 20, 3.098, 4.938 },     { 4, 16, 3.007, 4.773 },  { 5, 30, 2.534, 3.699 },
    { 10, 10, 2.978, 4.849 },    { 1, 30, 4.171, 7.562 },  { 2, 60, 3.150, 4.977 },
};

static void test_critical_values_match_the_published_table(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof table / sizeof table[0]; i++) {
        const table_row_t *t = &table[i];
        /* the table rounds to three decimals: half a unit of the last one */
        assert_near(fdist_critical(0.05, t->d1, t->d2), t->f05, 0.0005 + 1e-9 * t->f05);
        assert_near(fdist_critical(0.01, t->d1, t->d2), t->f01, 0.0005 + 1e-6 * t->f01);
        /* and the tail at the table's value is the table's probability */
        assert_near(fdist_sf(t->f05, t->d1, t->d2), 0.05, 5e-5);
        assert_near(fdist_sf(t->f01, t->d1, t->d2), 0.01, 1e-5);
    }
}

static void test_closed_forms_for_two_degrees_of_freedom(void **state)
{
    (void)state;
    const double fs[] = { 0.01, 0.3, 1.0, 2.5, 7.0, 40.0 };
    const double dfs[] = { 1, 3, 4, 7, 12, 50 };
    for (size_t i = 0; i < 6; i++)
        for (size_t j = 0; j < 6; j++) {
            const double f = fs[i], d = dfs[j];
            /* d1 = 2: P(F > f) = (1 + 2 f / d2)^(-d2 / 2) */
            assert_near(fdist_sf(f, 2, d), pow(1.0 + 2.0 * f / d, -d / 2.0), 1e-12);
            /* d2 = 2: P(F > f) = 1 - (d1 f / (2 + d1 f))^(d1 / 2) */
            assert_near(fdist_sf(f, d, 2), 1.0 - pow(d * f / (2.0 + d * f), d / 2.0), 1e-12);
        }
}

/* The F(d1, d2) density at x > 0. */
static double f_density(double x, double d1, double d2)
{
    const double lb = lgamma(d1 / 2) + lgamma(d2 / 2) - lgamma((d1 + d2) / 2);
    return exp(0.5 * (d1 * log(d1 * x) + d2 * log(d2) - (d1 + d2) * log(d1 * x + d2)) - log(x) - lb);
}

/* P(F > f) by Simpson's rule over t in [0, 1), x = f + t / (1 - t). */
static double sf_by_integration(double f, double d1, double d2)
{
    const int n = 200000; /* even */
    double sum = 0.0;
    for (int k = 0; k < n; k++) { /* the t = 1 end contributes 0 for d2 > 2 */
        const double t = (double)k / n, x = f + t / (1.0 - t);
        const double g = f_density(x, d1, d2) / ((1.0 - t) * (1.0 - t));
        sum += g * (k == 0 ? 1.0 : (k % 2 ? 4.0 : 2.0));
    }
    return sum / (3.0 * n);
}

static void test_tail_matches_a_numeric_integration(void **state)
{
    (void)state;
    const double cases[][3] = { { 0.5, 1, 5 }, { 1.7, 3, 8 }, { 4.2, 1, 16 }, { 2.9, 5, 40 },
                                { 11.0, 4, 9 }, { 0.2, 12, 6 }, { 6.5, 2, 3 } };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const double *c = cases[i];
        assert_near(fdist_sf(c[0], c[1], c[2]), sf_by_integration(c[0], c[1], c[2]), 1e-8);
    }
}

static void test_edges(void **state)
{
    (void)state;
    assert_true(fdist_sf(0.0, 3, 4) == 1.0);
    assert_true(fdist_sf(-1.0, 3, 4) == 1.0);
    assert_true(fdist_sf(INFINITY, 3, 4) == 0.0);
    assert_true(isnan(fdist_sf(1.0, 0, 4)));
    assert_true(isnan(incbeta_regularized(1, 1, 1.5)));
    assert_near(incbeta_regularized(1, 1, 0.3), 0.3, 1e-15); /* the uniform's cdf */
    assert_near(incbeta_regularized(2, 3, 0.4) + incbeta_regularized(3, 2, 0.6), 1.0, 1e-14);
    /* a huge F is significant, a tiny one is not */
    assert_true(fdist_sf(1e6, 1, 30) < 1e-20);
    assert_true(fdist_sf(1e-6, 1, 30) > 0.99);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_critical_values_match_the_published_table),
        cmocka_unit_test(test_closed_forms_for_two_degrees_of_freedom),
        cmocka_unit_test(test_tail_matches_a_numeric_integration),
        cmocka_unit_test(test_edges),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
