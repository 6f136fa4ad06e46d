/* test_specimen_csv.c - the CSV curve reader (libcsv) and the replaying specimen. */
#include <stdarg.h>                     /* cmocka */
#include <stddef.h>                     /* cmocka */
#include <setjmp.h>                     /* cmocka */
#include <cmocka.h>
#include <stdio.h>                      /* fopen */
#include <stdlib.h>                     /* mkstemp */
#include <string.h>                     /* strstr */
#include <unistd.h>                     /* unlink */
#include "host/specimen/csv_curve.h"    /* csv_curve_load */
#include "host/specimen/specimen_csv.h" /* specimen_csv_create */
#include "tests/test_util.h"            /* assert_near */

static char path[64];

static const char *write_file(const char *text)
{
    strcpy(path, "/tmp/test_csv_XXXXXX");
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *fp = fdopen(fd, "w");
    fputs(text, fp);
    fclose(fp);
    return path;
}

static void expect_error(const char *text, const char *want)
{
    csv_curve_t c;
    char err[256];
    assert_int_equal(csv_curve_load(&c, write_file(text), err, sizeof err), -1);
    if (!strstr(err, want))
        fail_msg("error '%s' does not say '%s'", err, want);
    unlink(path);
}

static void test_reads_columns_in_any_order(void **state)
{
    (void)state;
    csv_curve_t c;
    char err[256];
    const char *file = write_file("# digitized from a figure\n"
                                  "time_s,force_n,\"note, quoted\",extension_mm\n"
                                  "0,0,a,0\n"
                                  "1,2.5,b,0.1\n"
                                  "2,4.0,\"c\"\"d\",0.25\n");
    assert_int_equal(csv_curve_load(&c, file, err, sizeof err), 0);
    unlink(path);
    assert_int_equal(c.count, 3);
    assert_near(c.elongation_m[2], 0.25e-3, 1e-15);
    assert_near(c.force_n[1], 2.5, 0);
    csv_curve_free(&c);
}

static void test_errors_name_the_line(void **state)
{
    (void)state;
    expect_error("elongation_mm,force_n\n0,0\n0.1,x1\n", "line 3, column force_n: 'x1' is not a number");
    expect_error("elongation_mm,force_n\n0,0\n0.2,1\n0.2,2\n", "line 4, column elongation_mm: elongation 0.2 mm does not rise");
    expect_error("elongation_mm,force_n\n0,0\n0.3,1\n0.1,2\n", "line 4");
    expect_error("elongation_mm,load\n0,0\n", "line 1: the header needs a force column with its unit");
    expect_error("a,b\n", "an elongation and a force column");
    /* without a unit, or in one it does not know: refused, with what it takes */
    expect_error("Extension,Force\n0,0\n", "understood: force_n, force_kn, \"Force (N)\"");
    expect_error("elongation_mm,force_lbf\n0,0\n", "units N, kN, mN; mm, m, um");
    /* MN is meganewtons, too easily millinewtons in capitals: refused */
    expect_error("ELONGATION (MM),FORCE (MN)\n0,0\n", "the header needs a force column");
    /* a third word makes it another column: "force (N) raw" is not the force */
    expect_error("elongation_mm,force (N) raw\n0,0\n", "the header needs a force column");
    /* a short row names the column it lacks, as the header spells it */
    expect_error("Extension (mm),Load [kN]\n0,0\n0.1\n", "line 3: missing Load [kN]");
    expect_error("", "empty file");
    expect_error("elongation_mm,force_n\n", "at least two rows");
    expect_error("elongation_mm,force_n\n0,0\n0.1\n", "line 3: missing force_n");
    expect_error("elongation_mm,force_n\n0,0\n0.1,\"2\n", "line 3");
    csv_curve_t c;
    char err[256];
    assert_int_equal(csv_curve_load(&c, "/nonexistent/curve.csv", err, sizeof err), -1);
    assert_non_null(strstr(err, "No such file"));
}

/* The specimen interpolates the curve, extrapolates below it and breaks past it. */
/* Spreadsheets and rigs write the header their own way: case, spaces,
 * brackets and the unit all vary; the values come out in N and m. */
static void test_reads_common_header_spellings(void **state)
{
    (void)state;
    static const struct {
        const char *header;
        double to_n, to_m; /* a value of 1 in the file, in N and m */
    } cases[] = {
        { "elongation_mm,force_N", 1.0, 1e-3 },
        { "Extension (mm),Force (N)", 1.0, 1e-3 },
        { "time_s,Displacement [mm],Load [kN]", 1e3, 1e-3 },
        { "extension_m,force_mn", 1e-3, 1.0 },
        { "ELONGATION (um),FORCE (N)", 1.0, 1e-6 },
        { "Elongation (\xc2\xb5m),force_kn", 1e3, 1e-6 },
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        char text[256];
        const char *h = cases[k].header;
        const int three = strncmp(h, "time_s", 6) == 0;
        snprintf(text, sizeof text, three ? "%s\n0,0,0\n1,1,1\n2,2,3\n" : "%s\n0,0\n1,1\n2,3\n", h);
        csv_curve_t c;
        char err[256];
        if (csv_curve_load(&c, write_file(text), err, sizeof err) != 0)
            fail_msg("%s: %s", h, err);
        unlink(path);
        assert_int_equal(c.count, 3);
        assert_near(c.elongation_m[1], cases[k].to_m, 1e-15 * cases[k].to_m);
        assert_near(c.elongation_m[2], 2.0 * cases[k].to_m, 1e-15 * cases[k].to_m);
        assert_near(c.force_n[1], cases[k].to_n, 1e-15 * cases[k].to_n);
        assert_near(c.force_n[2], 3.0 * cases[k].to_n, 1e-15 * cases[k].to_n);
        csv_curve_free(&c);
    }
}

/* What is read is bounded, and every refusal says what is wrong. */
static void test_input_is_bounded_and_named(void **state)
{
    (void)state;
    csv_curve_t c;
    char err[256];
    /* /dev/zero: no text, refused at its first byte (it grew to 24 GB) */
    assert_int_equal(csv_curve_load(&c, "/dev/zero", err, sizeof err), -1);
    if (!strstr(err, "line 1: a NUL byte"))
        fail_msg("/dev/zero: %s", err);
    /* an endless line, refused at the bound */
    static char longline[5001];
    memset(longline, 'x', 5000);
    assert_int_equal(csv_curve_load(&c, write_file(longline), err, sizeof err), -1);
    unlink(path);
    if (!strstr(err, "line 1: longer than 4096 bytes"))
        fail_msg("long line: %s", err);
    /* a directory is not an empty file */
    assert_int_equal(csv_curve_load(&c, "/tmp", err, sizeof err), -1);
    if (!strstr(err, "is a directory"))
        fail_msg("/tmp: %s", err);
    /* a step of no width to speak of (the plant's force became NaN) */
    expect_error("elongation_mm,force_n\n0,0\n1e-320,1\n", "does not rise by 1 pm at least");
    /* a NUL byte: no text file, refused with its line (csvio's line loop) */
    static const char nul[] = "elongation_mm,force_n\n0,0\n0.1,1\0002\n";
    strcpy(path, "/tmp/test_csv_XXXXXX");
    int nfd = mkstemp(path);
    assert_true(nfd >= 0);
    assert_true(write(nfd, nul, sizeof nul - 1) == (ssize_t)(sizeof nul - 1));
    close(nfd);
    assert_int_equal(csv_curve_load(&c, path, err, sizeof err), -1);
    unlink(path);
    if (!strstr(err, "line 3: a NUL byte"))
        fail_msg("NUL: %s", err);
    /* too large a number is out of range; a subnormal one is a number */
    expect_error("elongation_mm,force_n\n0,0\n0.1,1e400\n", "'1e400' is out of range");
    assert_int_equal(csv_curve_load(&c, write_file("elongation_mm,force_n\n0,0\n0.1,1e-320\n"), err, sizeof err), 0);
    unlink(path);
    assert_true(c.force_n[1] > 0.0 && c.force_n[1] < 1e-300);
    csv_curve_free(&c);
    /* more rows than a curve has */
    strcpy(path, "/tmp/test_csv_XXXXXX");
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *fp = fdopen(fd, "w");
    fputs("elongation_mm,force_n\n", fp);
    for (long i = 0; i <= CSV_CURVE_MAX_ROWS; i++)
        fprintf(fp, "%ld,1\n", i);
    fclose(fp);
    assert_int_equal(csv_curve_load(&c, path, err, sizeof err), -1);
    unlink(path);
    if (!strstr(err, "rows"))
        fail_msg("rows: %s", err);
}

static void test_specimen_replays(void **state)
{
    (void)state;
    char err[256];
    specimen_t *s = specimen_csv_create(write_file("elongation_mm,force_n\n0,0\n0.5,10\n1.0,12\n1.2,6\n"), err,
                                        sizeof err);
    unlink(path);
    assert_non_null(s);
    /* a reference: the same curve, evaluated independently */
    const double u[] = { 0, 0.5, 1.0, 1.2 }, f[] = { 0, 10, 12, 6 };
    for (double x = -0.1e-3; x <= 1.2e-3; x += 0.013e-3) {
        double want;
        if (x <= 0.5e-3)
            want = 20000.0 * x; /* first segment, continued below 0 */
        else {
            int i = x <= 1.0e-3 ? 1 : 2;
            want = f[i] + (f[i + 1] - f[i]) / ((u[i + 1] - u[i]) * 1e-3) * (x - u[i] * 1e-3);
        }
        assert_near(s->ops->step(s, x, 1e-3), want, 1e-9);
        assert_false(s->ops->broken(s));
    }
    s->ops->step(s, 0.6e-3, 1e-3);
    assert_near(s->ops->stiffness(s), 2.0 / 0.5e-3, 1e-6);
    s->ops->step(s, 1.1e-3, 1e-3);
    assert_near(s->ops->stiffness(s), 0.0, 0); /* falling: a force source */
    assert_near(s->ops->step(s, 1.21e-3, 1e-3), 0.0, 0);
    assert_true(s->ops->broken(s));
    assert_near(s->ops->step(s, 0.5e-3, 1e-3), 0.0, 0); /* broken for good */
    s->ops->destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reads_columns_in_any_order),
        cmocka_unit_test(test_errors_name_the_line),
        cmocka_unit_test(test_reads_common_header_spellings),
        cmocka_unit_test(test_input_is_bounded_and_named),
        cmocka_unit_test(test_specimen_replays),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
