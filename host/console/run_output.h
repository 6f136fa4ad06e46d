/* run_output.h - the files a test leaves: curve.csv, results.csv, report.txt, can.log.
 *
 * One writer for `tensile run` and `tensile console`: the files are opened as
 * part files, the curve is written sample by sample as the console records it,
 * and run_output_finish() writes the results and renames all four into place
 * (outfile.h), so a directory holds a whole test or nothing of one. */
#ifndef RUN_OUTPUT_H
#define RUN_OUTPUT_H

#include <stdio.h>                /* FILE */
#include "console.h"              /* console_t, console_sample_t */
#include "host/common/csvio.h"    /* csv_out_t */
#include "host/common/outfile.h"  /* outfile_t */
#include "host/common/settings.h" /* settings_t */

typedef struct {
    outfile_t curve, results, report, log;
    csv_out_t curve_csv;
    double area_mm2; /* the neck's cross-section, for the stress column */
    double gauge_mm; /* for the strain column */
} run_output_t;

/* Create dir and the four part files, and write the curve's header. 0, or -1
 * with errno set and nothing left behind. */
int run_output_open(run_output_t *o, const char *dir, const settings_t *s);
/* The console's sample event (ctx: the run_output_t): one curve row. */
void run_output_sample(void *ctx, const console_sample_t *sample);
/* Where the CAN log goes (candump -l lines, canlog.h). */
FILE *run_output_log(const run_output_t *o);
/* Results and report (notes: see results_write_report), then every file into
 * place. 0, or -1 with errno set. */
int run_output_finish(run_output_t *o, const console_t *c, const settings_t *s, const char *specimen,
                      unsigned long long seed, double machine_time_s, const char *notes);
/* Remove the part files (a run that is given up). */
void run_output_discard(run_output_t *o);

#endif /* RUN_OUTPUT_H */
