/* series_dir.h - a series' directory: its plan, its job list, the scripts
 * that run it elsewhere (docs/series.md).
 *
 *     DIR/plan.series      the plan, copied byte for byte: a resumed series,
 *                          a --job and --collect read it from here
 *     DIR/jobs.csv         one row per specimen: index, directory, seed,
 *                          group, levels, scatter, the full tensile command
 *     DIR/jobs.txt         --emit gnu-parallel: one command per line
 *     DIR/series.sbatch    --emit slurm: an array job, one task per specimen
 *     DIR/specimens/sNNNN  each specimen's files (sNNNN.part while it runs) */
#ifndef SERIES_DIR_H
#define SERIES_DIR_H

#include <stddef.h> /* size_t */
#include "jobs.h"   /* series_job_t */
#include "plan.h"   /* plan_t */

/* Make dir and put the plan file plan_path in it as plan.series; a dir that
 * holds another plan is refused (a resumed series must be the same series).
 * 0, or -1 with a message. */
int series_dir_prepare(const char *dir, const char *plan_path, char *err, size_t err_len);

/* DIR/plan.series's path. */
void series_dir_plan(const char *dir, char *buf, size_t n);

/* jobs.csv, exe being the tensile program's path. 0 or -1 with a message. */
int series_dir_write_jobs(const char *dir, const char *exe, const series_job_t *jobs, size_t n, const plan_t *p,
                          char *err, size_t err_len);

/* --emit: jobs.txt (GNU parallel) or series.sbatch (Slurm), each job being
 * `exe series --job K --out DIR`, DIR absolute. 0 or -1 with a message. */
int series_dir_emit_parallel(const char *abs_dir, const char *exe, size_t n, char *err, size_t err_len);
int series_dir_emit_slurm(const char *abs_dir, const char *exe, size_t n, char *err, size_t err_len);

/* Text quoted for a POSIX shell: '...' with every ' as '\'' (the emitted
 * scripts are the only place a shell meets a path). */
void series_shell_quote(const char *text, char *buf, size_t n);

#endif /* SERIES_DIR_H */
