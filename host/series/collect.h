/* collect.h - a series' results, read back from its specimens' results.csv
 * (libcsv), and what is made of them: summary.csv, anova.csv, range.csv,
 * summary.txt (docs/series.md). The same directories give the same files,
 * byte for byte, whichever route ran them (-j, GNU parallel, Slurm). */
#ifndef COLLECT_H
#define COLLECT_H

#include <stdbool.h> /* bool */
#include <stddef.h>  /* size_t */
#include <stdio.h>   /* FILE */
#include "jobs.h"    /* series_job_t */
#include "plan.h"    /* plan_t */

typedef struct {
    bool done;                           /* the specimen's directory is there */
    bool have[PLAN_MAX_RESPONSES];       /* the response is in its results.csv */
    double value[PLAN_MAX_RESPONSES];
} series_result_t;

typedef struct {
    series_result_t *r; /* one per job */
    size_t n, done;
    char unit[PLAN_MAX_RESPONSES][32];
} series_results_t;

/* Read every finished specimen's results. 0, or -1 with a message (a
 * results.csv that cannot be read). */
int collect_read(const plan_t *p, const char *series_dir, const series_job_t *jobs, size_t n, series_results_t *out,
                 char *err, size_t err_len);
void collect_free(series_results_t *r);

/* summary.txt (also to text, NULL: not), summary.csv, anova.csv and, for an
 * orthogonal design, range.csv into series_dir, each whole or not at all.
 * 0, or -1 with a message. */
int collect_write(const plan_t *p, const char *series_dir, const series_job_t *jobs, const series_results_t *res,
                  FILE *text, char *err, size_t err_len);

#endif /* COLLECT_H */
