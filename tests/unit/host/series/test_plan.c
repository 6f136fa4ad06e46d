/* test_plan.c - host/series/plan.c and jobs.c: a plan file read whole, the
 * designs' groups (full factorial, L4, L9: every pair of columns balanced),
 * and the jobs made of it: seeds, keys in order (a level's win), the
 * material's scatter drawn from each specimen's seed, the same every time. */
#include <setjmp.h>              /* jmp_buf, for cmocka */
#include <stdarg.h>              /* va_list, for cmocka */
#include <stddef.h>              /* size_t, for cmocka */
#include <stdint.h>              /* for cmocka */
#include <cmocka.h>              /* test runner and asserts */
#include <stdbool.h>             /* bool */
#include <stdio.h>               /* fopen */
#include <stdlib.h>              /* mkstemp, free */
#include <string.h>              /* strcmp, strstr */
#include <unistd.h>              /* close, unlink */
#include "host/series/jobs.h"    /* jobs_make */
#include "host/series/plan.h"    /* plan_load */
#include "tests/test_util.h"     /* assert_near */

static char path[64];

static void write_plan(const char *text)
{
    strcpy(path, "/tmp/test_plan_XXXXXX");
    const int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *fp = fdopen(fd, "w");
    assert_non_null(fp);
    fputs(text, fp);
    fclose(fp);
}

static plan_t plan;

static const char good[] = "# a plan\n"
                           "specimen = dem\n"
                           "replicates = 2   # two per group\n"
                           "seed = 10\n"
                           "variability_modulus = 0.1\n"
                           "set speed_mm_per_min = 10\n"
                           "factor moisture = fresh dry\n"
                           "level moisture fresh = specimen=dem:fresh\n"
                           "level moisture dry = specimen=dem:dry dem_strength_cov=0.25\n"
                           "factor variety = A B C\n";

static void test_reads_a_plan(void **state)
{
    (void)state;
    write_plan(good);
    char err[512];
    assert_int_equal(plan_load(&plan, path, err, sizeof err), 0);
    unlink(path);
    assert_int_equal(plan.replicates, 2);
    assert_int_equal(plan.seed, 10);
    assert_near(plan.var_modulus, 0.1, 0);
    assert_near(plan.var_strength, 0, 0);
    assert_int_equal(plan.factors, 2);
    assert_int_equal(plan.factor[1].levels, 3);
    assert_string_equal(plan.factor[0].set[1][1].key, "dem_strength_cov");
    assert_string_equal(plan.response[0], "tensile_strength");
    assert_int_equal(plan_groups(&plan), 6);
    int lv[PLAN_MAX_FACTORS];
    plan_group_levels(&plan, 4, lv); /* the last factor fastest: dry, B */
    assert_int_equal(lv[0], 1);
    assert_int_equal(lv[1], 1);
}

static void test_jobs_have_seeds_keys_and_scatter(void **state)
{
    (void)state;
    write_plan(good);
    char err[512];
    assert_int_equal(plan_load(&plan, path, err, sizeof err), 0);
    unlink(path);
    series_job_t *jobs, *again;
    size_t n, m;
    assert_int_equal(jobs_make(&plan, "S", &jobs, &n, err, sizeof err), 0);
    assert_int_equal(n, 12);
    assert_int_equal(jobs[0].seed, 10);
    assert_int_equal(jobs[11].seed, 21);
    assert_string_equal(jobs[11].dir, "specimens/s0012");
    assert_string_equal(jobs[11].specimen, "dem:dry");
    assert_string_equal(jobs[0].specimen, "dem:fresh");
    /* the arguments: run --out S/specimens/s0001.part ... and the scattered kn, ks */
    assert_string_equal(jobs[0].argv[0], "run");
    assert_string_equal(jobs[0].argv[2], "S/specimens/s0001.part");
    const char *kn = NULL, *ks = NULL;
    bool cov = false;
    for (int a = 0; a < jobs[11].argc; a++) {
        if (strncmp(jobs[11].argv[a], "dem_kn_n_per_m=", 15) == 0)
            kn = jobs[11].argv[a] + 15;
        if (strncmp(jobs[11].argv[a], "dem_ks_n_per_m=", 15) == 0)
            ks = jobs[11].argv[a] + 15;
        cov = cov || strcmp(jobs[11].argv[a], "dem_strength_cov=0.25") == 0;
    }
    assert_true(cov);
    assert_non_null(kn);
    assert_non_null(ks);
    /* the dry preset's kn and ks, both times the drawn factor: their ratio stays */
    const double f = jobs[11].modulus_factor;
    assert_true(f != 1.0 && f > 0.7 && f < 1.3);
    assert_near(atof(kn), 5.696e4 * f, 1e-3);
    assert_near(atof(ks), 3.743e4 * f, 1e-3);
    assert_near(jobs[11].strength_factor, 1.0, 0); /* no strength scatter asked */
    /* the factors differ between specimens, and are the same every time */
    assert_true(jobs[0].modulus_factor != jobs[1].modulus_factor);
    assert_int_equal(jobs_make(&plan, "S", &again, &m, err, sizeof err), 0);
    for (size_t i = 0; i < n; i++)
        assert_true(jobs[i].modulus_factor == again[i].modulus_factor);
    free(jobs);
    free(again);
}

static void test_orthogonal_arrays_are_balanced(void **state)
{
    (void)state;
    write_plan("design = L9\nfactor a = 1 2 3\nfactor b = 1 2 3\nfactor c = 1 2 3\nfactor d = 1 2 3\n");
    char err[512];
    assert_int_equal(plan_load(&plan, path, err, sizeof err), 0);
    unlink(path);
    assert_int_equal(plan_groups(&plan), 9);
    /* every pair of columns holds every pair of levels exactly once */
    for (int x = 0; x < 4; x++)
        for (int y = x + 1; y < 4; y++) {
            int seen[3][3] = { { 0 } };
            for (size_t g = 0; g < 9; g++) {
                int lv[PLAN_MAX_FACTORS];
                plan_group_levels(&plan, g, lv);
                seen[lv[x]][lv[y]]++;
            }
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++)
                    assert_int_equal(seen[i][j], 1);
        }
    write_plan("design = L4\nfactor a = x y\nfactor b = x y\nfactor c = x y\n");
    assert_int_equal(plan_load(&plan, path, err, sizeof err), 0);
    unlink(path);
    for (int x = 0; x < 3; x++)
        for (int y = x + 1; y < 3; y++) {
            int seen[2][2] = { { 0 } };
            for (size_t g = 0; g < 4; g++) {
                int lv[PLAN_MAX_FACTORS];
                plan_group_levels(&plan, g, lv);
                seen[lv[x]][lv[y]]++;
            }
            for (int i = 0; i < 2; i++)
                for (int j = 0; j < 2; j++)
                    assert_int_equal(seen[i][j], 1);
        }
}

static void test_bad_lines_are_named(void **state)
{
    (void)state;
    static const struct {
        const char *text, *want;
    } cases[] = {
        { "replicates = 0\n", ":1: replicates: '0' is not a number in 1..10000" },
        { "\nvariability = 0.5\n", ":2: variability: '0.5' is not a number in 0..0.3" },
        { "factor a = x y\nlevel a x = speed_mm_per_min=abc\n", ":2: " },
        { "factor a = x y\nlevel a x = speed_mm_per_min\n", ":2: expected KEY=VALUE" },
        { "factor a = x y\nlevel a x = specimen=dem:dry\nlevel a x = specimen=dem:fresh\n",
          ":3: level a x is given again (first on line 2)" },
        { "set speed_mm_per_min = 5\nset speed_mm_per_min = 6\n", ":2: speed_mm_per_min is set twice" },
        { "set specimen = dem\n", ":1: the base specimen is 'specimen = NAME'" },
        { "design = L27\n", ":1: design: 'L27' is none of full, L4, L9" },
        { "factor group = a b\n", ":1: factor 'group' is a reserved name" },
        { "seed = -3\n", ":1: seed: '-3' is not a whole number" },
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        write_plan(cases[i].text);
        char err[512] = "";
        assert_int_equal(plan_load(&plan, path, err, sizeof err), -1);
        unlink(path);
        if (strstr(err, cases[i].want) == NULL || strstr(err, path) == NULL)
            fail_msg("case %zu: '%s' does not hold '%s' and the file's name", i, err, cases[i].want);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reads_a_plan),
        cmocka_unit_test(test_jobs_have_seeds_keys_and_scatter),
        cmocka_unit_test(test_orthogonal_arrays_are_balanced),
        cmocka_unit_test(test_bad_lines_are_named),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
