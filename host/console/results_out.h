/* results_out.h - the result set as the operator gets it: results.csv, report, plot. */
#ifndef RESULTS_OUT_H
#define RESULTS_OUT_H

#include <stdio.h>                /* FILE */
#include "console.h"              /* console_t */
#include "host/common/settings.h" /* settings_t */

/* A result in its user unit ("N", "MPa", "%", "mm", "s"): the RESULT message's
 * own factor and unit from the protocol table, so there is one definition. */
double result_value(const proto_result_t *r, const char **unit, int *decimals);

/* The zero of the strains, mm from the end of the preload: the toe offset
 * where the firmware measured them from it (TOE on elongation_at_break:
 * toe_compensation 1, or 2 and a toe detected), else 0. curve.csv's strain
 * column takes it, so curve and results share one definition of strain
 * (docs/analysis.md, "Stress and strain"). */
double results_strain_zero_mm(const console_t *c);

/* name,value,unit,method,valid,note - one row per result of the set. */
void results_write_csv(FILE *fp, const console_t *c);
/* A human-readable summary of the test; notes (may be NULL): lines about the
 * specimen model that only the process running it knows. */
void results_write_report(FILE *fp, const console_t *c, const settings_t *s, const char *specimen,
                          unsigned long long seed, double machine_time_s, const char *notes);

#endif /* RESULTS_OUT_H */
