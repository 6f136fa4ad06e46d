/* test_stats.c - host/series/stats.c: summaries, one-way and two-way ANOVA and
 * the range analysis, on data built so that every sum of squares is known by
 * hand (effects that add up exactly, errors of +/-d inside each cell). */
#include <setjmp.h>              /* jmp_buf, for cmocka */
#include <stdarg.h>              /* va_list, for cmocka */
#include <stddef.h>              /* size_t, for cmocka */
#include <stdint.h>              /* for cmocka */
#include <cmocka.h>              /* test runner and asserts */
#include <math.h>                /* sqrt, isnan */
#include "host/series/fdist.h"   /* fdist_sf */
#include "host/series/stats.h"   /* stats_*, anova_* */
#include "tests/test_util.h"     /* assert_near */

static void test_summary(void **state)
{
    (void)state;
    const double y[] = { 2, 4, 4, 4, 5, 5, 7, 9 };
    stats_summary_t s;
    stats_summarize(y, 8, &s);
    assert_int_equal(s.n, 8);
    assert_near(s.mean, 5.0, 1e-15);
    assert_near(s.sd, sqrt(32.0 / 7.0), 1e-15); /* sum of squares about 5 is 32 */
    assert_near(s.min, 2.0, 0.0);
    assert_near(s.max, 9.0, 0.0);
    stats_summarize(y, 1, &s);
    assert_true(isnan(s.sd));
}

static void test_oneway_by_hand(void **state)
{
    (void)state;
    /* groups {1,2,3} and {4,5,6}: SSB = 3 (1.5^2) 2 = 13.5, SSW = 2 + 2 = 4 */
    const double y[] = { 1, 2, 3, 4, 5, 6 };
    const int g[] = { 0, 0, 0, 1, 1, 1 };
    anova_term_t f, e;
    assert_int_equal(anova_oneway(y, g, 6, 2, &f, &e), 0);
    assert_near(f.ss, 13.5, 1e-12);
    assert_near(e.ss, 4.0, 1e-12);
    assert_near(f.df, 1, 0);
    assert_near(e.df, 4, 0);
    assert_near(f.f, 13.5, 1e-12);
    /* F(1, 4) = t(4)^2; t = sqrt(13.5) = 3.674: two-sided p of Student's t
     * with 4 df, closed form 1 - t (t^2 + 6) / (t^2 + 4)^1.5 */
    const double t = sqrt(13.5);
    assert_near(f.p, 1.0 - t * (t * t + 6.0) / pow(t * t + 4.0, 1.5), 1e-12);
    assert_near(f.p, 0.0213, 1e-4);
    /* a level without values is refused */
    const int g3[] = { 0, 0, 0, 2, 2, 2 };
    assert_int_equal(anova_oneway(y, g3, 6, 3, &f, &e), -1);
}

static void test_twoway_known_effects(void **state)
{
    (void)state;
    /* 2 x 3 cells, r = 2: y = 10 + a_i + b_j + ab_ij +/- d */
    const double a[2] = { -1.5, 1.5 }, b[3] = { -1, 0, 1 }, d = 0.5;
    const double ab[2][3] = { { 0.2, -0.1, -0.1 }, { -0.2, 0.1, 0.1 } };
    double y[12];
    int la[12], lb[12];
    size_t n = 0;
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 3; j++)
            for (int k = 0; k < 2; k++) {
                y[n] = 10 + a[i] + b[j] + ab[i][j] + (k ? d : -d);
                la[n] = i;
                lb[n] = j;
                n++;
            }
    anova2_t r;
    char why[128];
    assert_int_equal(anova_twoway(y, la, 2, lb, 3, n, &r, why, sizeof why), 0);
    assert_true(r.interaction);
    assert_int_equal(r.replicates, 2);
    assert_near(r.a.ss, 6 * (1.5 * 1.5 * 2), 1e-12);       /* b r sum a^2 = 27 */
    assert_near(r.b.ss, 4 * 2.0, 1e-12);                    /* a r sum b^2 = 8 */
    assert_near(r.ab.ss, 2 * (4 * 0.01 + 2 * 0.04), 1e-12); /* r sum ab^2 = 0.24 */
    assert_near(r.error.ss, 12 * d * d, 1e-12);             /* 3 */
    assert_near(r.error.df, 6, 0);
    assert_near(r.a.f, 27.0 / (3.0 / 6.0), 1e-10);
    assert_near(r.a.p, fdist_sf(54.0, 1, 6), 1e-15);
    assert_near(r.ab.f, (0.24 / 2) / 0.5, 1e-10);
    /* one value per cell: the additive model, the interaction as error */
    double y1[6];
    int la1[6], lb1[6];
    for (int c = 0; c < 6; c++) {
        y1[c] = y[2 * c] + d; /* the cell's mean */
        la1[c] = la[2 * c];
        lb1[c] = lb[2 * c];
    }
    assert_int_equal(anova_twoway(y1, la1, 2, lb1, 3, 6, &r, why, sizeof why), 0);
    assert_false(r.interaction);
    assert_near(r.a.ss, 3 * 2 * 2.25, 1e-12);
    assert_near(r.error.ss, 4 * 0.01 + 2 * 0.04, 1e-12);
    assert_near(r.error.df, 2, 0);
    /* unbalanced */
    assert_int_equal(anova_twoway(y, la, 2, lb, 3, 11, &r, why, sizeof why), -1);
}

static void test_range_analysis_of_an_l9(void **state)
{
    (void)state;
    /* L9(3^4): response = sum of per-factor effects; each factor's level
     * means then differ by exactly its effects (the array is balanced) */
    static const int l9[9][4] = { { 0, 0, 0, 0 }, { 0, 1, 1, 1 }, { 0, 2, 2, 2 }, { 1, 0, 1, 2 }, { 1, 1, 2, 0 },
                                  { 1, 2, 0, 1 }, { 2, 0, 2, 1 }, { 2, 1, 0, 2 }, { 2, 2, 1, 0 } };
    const double eff[4][3] = { { 0, 1, 2 }, { 0, 0, 0.5 }, { 5, 0, 10 }, { 0.1, 0.2, 0.3 } };
    double y[9];
    int lev[4][9];
    for (int r = 0; r < 9; r++) {
        y[r] = 0;
        for (int f = 0; f < 4; f++) {
            y[r] += eff[f][l9[r][f]];
            lev[f][r] = l9[r][f];
        }
    }
    const double ranges[4] = { 2, 0.5, 10, 0.2 };
    for (int f = 0; f < 4; f++) {
        double k[3], range;
        assert_int_equal(stats_range(y, lev[f], 9, 3, k, &range), 0);
        assert_near(range, ranges[f], 1e-12);
        assert_near(k[1] - k[0], eff[f][1] - eff[f][0], 1e-12);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_summary),
        cmocka_unit_test(test_oneway_by_hand),
        cmocka_unit_test(test_twoway_known_effects),
        cmocka_unit_test(test_range_analysis_of_an_l9),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
