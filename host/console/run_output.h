/* run_output.h - the files a test leaves: curve.csv, results.csv, report.txt, can.log.
 *
 * One writer for `tensile run` and `tensile console`: the files are opened as
 * part files, the curve's samples are kept as the console records them, and
 * run_output_finish() writes the curve, the results and the report and
 * renames all four into place (outfile.h), so a directory holds a whole test
 * or nothing of one.
 *
 * curve.csv, one row per telemetry sample (every telemetry_period_ms):
 *   time_s        the controller's time since it accepted START (its STATUS
 *                 left IDLE), not since it booted: the bus's SampleTime and
 *                 STATUS's Tick count from the boot, 37 ticks earlier in
 *                 lockstep, a few hundred over a real bus (configuring takes
 *                 longer there)
 *   position_mm   crosshead position
 *   extension_mm  crosshead travel since the end of the preload less the
 *                 frame's deflection: the firmware's extension, as sent
 *   force_n       the tared, unfiltered force, as sent
 *   stress_mpa    force_n / (neck_width_mm * thickness_mm)
 *   strain_pct    100 * (extension_mm - zero) / gauge_length_mm
 *   state         the controller's state
 * These are the definitions by which the firmware computes the results
 * (docs/analysis.md, "Stress and strain"), with the same zero: the toe
 * offset where the strains are toe-compensated (results.csv's toe_offset
 * row says "the zero of every strain"), else 0, the end of the preload
 * (results_strain_zero_mm). As the zero is known only at the break, the
 * curve is written at the end; the samples wait in memory (40 bytes each,
 * 20 kB per second of test at the default 2 ms). */
#ifndef RUN_OUTPUT_H
#define RUN_OUTPUT_H

#include <stdbool.h>              /* bool */
#include <stddef.h>               /* size_t */
#include <stdio.h>                /* FILE */
#include "console.h"              /* console_t, console_sample_t */
#include "host/common/csvio.h"    /* csv_out_t */
#include "host/common/outfile.h"  /* outfile_t */
#include "host/common/settings.h" /* settings_t */
#include "report_page.h"            /* report_page_t */

typedef struct {
    outfile_t curve, results, report, log;
    csv_out_t curve_csv;
    double area_mm2; /* the neck's cross-section, for the stress column */
    double gauge_mm; /* for the strain column */
    console_sample_t *rows; /* the curve until it is written */
    size_t rows_n, rows_cap;
    bool rows_lost;         /* a sample found no memory: the curve is incomplete */
    report_page_t page;     /* the report page's data files (report_page.h) */
    bool with_page;
} run_output_t;

/* Create dir and the four part files, and write the curve's header. 0, or -1
 * with errno set and nothing left behind. */
int run_output_open(run_output_t *o, const char *dir, const settings_t *s);
/* Also the report page's data files (report_page.h), after run_output_open:
 * written and committed with the others; 0, or -1 with errno set (the
 * test's other files stay open). */
int run_output_open_page(run_output_t *o, const char *dir);
/* The console's sample event (ctx: the run_output_t): one curve row, kept. */
void run_output_sample(void *ctx, const console_sample_t *sample);
/* Where the CAN log goes (candump -l lines, canlog.h). */
FILE *run_output_log(const run_output_t *o);
/* The curve (strains from results_strain_zero_mm), results and report
 * (notes: see results_write_report), then every file into place. 0, or -1
 * with errno set (ENOMEM: a sample found no memory, nothing is committed). */
int run_output_finish(run_output_t *o, const console_t *c, const settings_t *s, const char *specimen,
                      unsigned long long seed, double machine_time_s, const char *notes);
/* Remove the part files and the kept samples (a run that is given up). */
void run_output_discard(run_output_t *o);

#endif /* RUN_OUTPUT_H */
