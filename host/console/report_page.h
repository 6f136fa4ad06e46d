/* report_page.h - the report a lab files: a one-page report.pdf and plot.png.
 *
 * The page (docs/report.md): the force-elongation curve annotated with the
 * modulus line over its window, the yield, the peak and the break; the
 * stress-strain view with the same marks; under them report.txt itself (the
 * specimen, the machine, the method, the results with their methods and
 * validity). plot.png is the two charts.
 *
 * gnuplot draws it (its cairo terminals, pdfcairo and pngcairo) from files
 * kept in the test's directory, which the tests read back:
 *   report.gp          the gnuplot script: fixed text, no user data in it
 *                      (re-render with `gnuplot report.gp` in the directory)
 *   plot_modulus.csv   the modulus line: its window's ends and the line's, in both views
 *   plot_marks.csv     yield, peak and break: where and what
 *   plot_report.csv    report.txt's lines, wrapped to the page's width
 * and curve.csv. Every string a user gave (a specimen file's name, a method
 * file's) reaches gnuplot only as data in these files, never as a command,
 * and gnuplot runs without a shell. */
#ifndef REPORT_PAGE_H
#define REPORT_PAGE_H

#include <stdbool.h>              /* bool */
#include <stddef.h>               /* size_t */
#include "console.h"              /* console_t, console_sample_t */
#include "host/common/outfile.h"  /* outfile_t */
#include "host/common/settings.h" /* settings_t */

/* The page's data files, written as part files with the test's others. */
typedef struct {
    outfile_t script, modulus, marks, text;
} report_page_t;

/* A point in both views: force-extension (extension as in curve.csv, from
 * the end of the preload) and stress-strain (strain from the results' zero). */
typedef struct {
    double extension_mm, force_n, strain_pct, stress_mpa;
} report_point_t;

/* The modulus line of the `modulus` result: false where it is not valid.
 * ends[0..1] are its window's ends, ends[2..3] the same line from zero
 * stress to the peak's. Its slope is the reported modulus; it lies over the
 * method's window: a chord through the curve at the window's ends, a fit
 * (regression, force window) through its points' centroid; where the strains
 * are toe-compensated, through the curve at the window's upper end (the
 * lower part is read on the toe replaced by a line, not on curve.csv's raw
 * curve). The auto segment, whose window is not among the results: ends[0..1]
 * are the line's too, from the toe offset, where the straight run meets zero
 * force, up to the peak's stress; plot_modulus.csv has only its line. */
bool report_page_modulus_line(const console_t *c, const settings_t *s, const console_sample_t *rows, size_t n,
                              report_point_t ends[4], char *label, size_t label_len);

/* Open the four part files in dir; 0, or -1 with errno set. */
int report_page_open(report_page_t *p, const char *dir);
/* Write them: the curve's rows (for the modulus line's place) and the report
 * as report.txt has it. */
void report_page_write(report_page_t *p, const console_t *c, const settings_t *s, const console_sample_t *rows,
                       size_t n, const char *report_text);
/* Into place; 0, or -1 with errno set (the rest are discarded). */
int report_page_commit(report_page_t *p);
void report_page_discard(report_page_t *p);

typedef enum {
    REPORT_PAGE_RENDERED,   /* report.pdf and plot.png in place */
    REPORT_PAGE_NO_GNUPLOT, /* gnuplot is not installed */
    REPORT_PAGE_NO_CAIRO,   /* this gnuplot has no pdfcairo or pngcairo terminal */
    REPORT_PAGE_FAILED,     /* gnuplot ran and failed, or a file could not be renamed */
} report_page_render_t;

/* Run gnuplot on dir/report.gp (fork and exec, in dir, never a shell; its
 * output to /dev/null) and rename report.pdf and plot.png into place when
 * both are whole. */
report_page_render_t report_page_render(const char *dir);
/* What to tell the user about a render that did not happen. */
const char *report_page_render_text(report_page_render_t r);

#endif /* REPORT_PAGE_H */
