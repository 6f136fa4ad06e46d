/* test_report_page.c - host/console/report_page.c's modulus line on curves with
 * a known answer: a straight curve of a known modulus puts every method's line
 * on it, over the method's window, with the reported modulus as its slope; a
 * modulus that is not valid draws no line. */
#include <setjmp.h>                  /* jmp_buf, for cmocka */
#include <stdarg.h>                  /* va_list, for cmocka */
#include <stddef.h>                  /* size_t, for cmocka */
#include <stdint.h>                  /* int32_t */
#include <cmocka.h>                  /* test runner and asserts */
#include <string.h>                  /* strstr */
#include "host/console/report_page.h" /* report_page_modulus_line */
#include "tests/test_util.h"         /* assert_near */

#define ROWS 2000
static console_sample_t rows[ROWS];
static console_t console;
static settings_t settings;

/* A linear curve of e_mpa on the default specimen (5 x 2 mm, 50 mm): the pull
 * from 0 to 1 mm, then the break's fall. */
static void straight_test(double e_mpa, uint8_t method)
{
    settings_defaults(&settings);
    memset(&console, 0, sizeof console);
    const double n_per_mm = e_mpa * 10.0 / 50.0;
    for (int i = 0; i < ROWS; i++) {
        double x = i < ROWS - 10 ? 1.0 * i / (ROWS - 10) : 1.0;
        rows[i] = (console_sample_t){ .time_s = i * 0.002, .extension_mm = x, .position_mm = x,
                                      .force_n = i < ROWS - 10 ? n_per_mm * x : 0.0,
                                      .state = i < ROWS - 10 ? PROTO_STATE_PULL : PROTO_STATE_BROKEN };
    }
    console.have_result[PROTO_RES_MODULUS] = true;
    console.results[PROTO_RES_MODULUS] = (proto_result_t){ .index = PROTO_RES_MODULUS, .method = method,
                                                           .quality = PROTO_QUALITY_VALID,
                                                           .value = (int32_t)(e_mpa * 1000.0) }; /* 0.001 MPa */
    console.have_result[PROTO_RES_TOE_OFFSET] = true;
    console.results[PROTO_RES_TOE_OFFSET] = (proto_result_t){ .index = PROTO_RES_TOE_OFFSET, .method = PROTO_METHOD_TOE,
                                                              .quality = PROTO_QUALITY_VALID, .value = 0 };
}

static void assert_on_the_curve(const report_point_t *p, double e_mpa)
{
    assert_near(p->force_n, e_mpa * 10.0 / 50.0 * p->extension_mm, 1e-9);
    assert_near(p->stress_mpa, e_mpa * p->strain_pct / 100.0, 1e-9);
    assert_near(p->strain_pct, 100.0 * p->extension_mm / 50.0, 1e-12);
}

static void test_every_method_on_a_straight_curve(void **state)
{
    (void)state;
    static const uint8_t methods[] = { PROTO_METHOD_CHORD, PROTO_METHOD_REGRESSION, PROTO_METHOD_FORCE_WINDOW,
                                       PROTO_METHOD_AUTO_SEGMENT };
    for (size_t k = 0; k < sizeof methods / sizeof methods[0]; k++) {
        straight_test(120.0, methods[k]);
        report_point_t ends[4];
        char label[96];
        assert_true(report_page_modulus_line(&console, &settings, rows, ROWS, ends, label, sizeof label));
        for (int i = 0; i < 4; i++)
            assert_on_the_curve(&ends[i], 120.0);
        assert_non_null(strstr(label, "E = 120.000 MPa"));
        /* the window: the strain window of the chord and the regression, the
         * forces of the force window (1..5 N: the first and last sample in it) */
        if (methods[k] == PROTO_METHOD_CHORD || methods[k] == PROTO_METHOD_REGRESSION) {
            assert_near(ends[0].strain_pct, 0.05, 1e-12);
            assert_near(ends[1].strain_pct, 0.25, 1e-12);
        } else if (methods[k] == PROTO_METHOD_FORCE_WINDOW) {
            assert_true(ends[0].force_n >= 1.0 && ends[0].force_n < 1.0 + 0.03);
            assert_true(ends[1].force_n <= 5.0 && ends[1].force_n > 5.0 - 0.03);
        }
        /* the line: from zero stress to the peak's (the last pull sample's, 24 N near 1 mm) */
        assert_near(ends[2].force_n, 0.0, 1e-9);
        assert_near(ends[3].force_n, rows[ROWS - 11].force_n, 1e-9);
        assert_near(ends[3].force_n, 24.0, 0.02);
    }
}

static void test_no_line_for_a_modulus_not_valid(void **state)
{
    (void)state;
    straight_test(120.0, PROTO_METHOD_CHORD);
    console.results[PROTO_RES_MODULUS].quality = 0;
    report_point_t ends[4];
    char label[96];
    assert_false(report_page_modulus_line(&console, &settings, rows, ROWS, ends, label, sizeof label));
    console.have_result[PROTO_RES_MODULUS] = false;
    assert_false(report_page_modulus_line(&console, &settings, rows, ROWS, ends, label, sizeof label));
}

/* The reported modulus, not the curve's, is the slope: a chord reported at
 * 110 MPa on a 120 MPa curve has that slope, through the curve at its
 * window's upper end. */
static void test_slope_is_the_reported_one(void **state)
{
    (void)state;
    straight_test(120.0, PROTO_METHOD_CHORD);
    console.results[PROTO_RES_MODULUS].value = 110000;
    report_point_t ends[4];
    char label[96];
    assert_true(report_page_modulus_line(&console, &settings, rows, ROWS, ends, label, sizeof label));
    assert_near((ends[1].stress_mpa - ends[0].stress_mpa) / (ends[1].strain_pct - ends[0].strain_pct) * 100.0, 110.0,
                1e-9);
    assert_on_the_curve(&ends[1], 120.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_method_on_a_straight_curve),
        cmocka_unit_test(test_no_line_for_a_modulus_not_valid),
        cmocka_unit_test(test_slope_is_the_reported_one),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
