/* series_plot.h - a series' plots through gnuplot (PNG, pngcairo): every
 * curve overlaid, one colour per group (curves.png), and each response's
 * group means with +/-1 sd error bars (groups.png; the paper's Figs 7 and 8).
 * series.gp and groups.csv are the script and its data: `gnuplot series.gp`
 * in the series' directory draws them again. */
#ifndef SERIES_PLOT_H
#define SERIES_PLOT_H

#include "collect.h" /* series_results_t */

/* NULL when drawn, or why not (no gnuplot, no cairo, a file not written). */
const char *series_plot(const plan_t *p, const char *dir, const series_job_t *jobs, const series_results_t *res);

#endif /* SERIES_PLOT_H */
