/* runner.h - jobs on the cores of one machine: fork/exec of `tensile run`,
 * at most N at a time (the only scheduling the project writes; a cluster's
 * is Slurm's or GNU parallel's, docs/series.md).
 *
 * A job writes into DIR.part; when its run exits 0 the directory is renamed
 * to DIR, so DIR exists only for a finished specimen, and a series that is
 * stopped (a signal, a crash, a lost node) reruns only what had not
 * finished. No shell sees an argument: the arguments go to execv as they are. */
#ifndef RUNNER_H
#define RUNNER_H

#include <stdbool.h> /* bool */
#include <stddef.h>  /* size_t */

typedef struct {
    char *const *argv; /* the `tensile` arguments, NULL-terminated (argv[0] the subcommand) */
    const char *dir;   /* the finished directory; the run's --out is dir + ".part" */
} runner_job_t;

typedef struct {
    size_t done_before; /* found finished: not rerun */
    size_t ran, failed;
    char first_failure[512];
} runner_result_t;

/* The running program's own path (/proc/self/exe), for the jobs' argv[0]. */
int runner_self_exe(char *buf, size_t n);

/* Is dir a finished job's? */
bool runner_job_done(const char *dir);

/* Run every job that is not done, `parallel` at a time, through exe. After
 * each finished job progress(ctx, finished, total) is called (NULL: none);
 * stop() (NULL: never) is asked between jobs and while waiting: once true, no
 * job starts and the running ones are waited for (they see the terminal's
 * signal themselves and write their files marked interrupted, into .part).
 * 0 when every job finished, -1 otherwise (result says what). */
int runner_run(const char *exe, const runner_job_t *jobs, size_t n, int parallel,
               void (*progress)(void *ctx, size_t finished, size_t total), void *ctx, int (*stop)(void),
               runner_result_t *result);

#endif /* RUNNER_H */
