/* cli_series.c - `tensile series`: a test series from a plan file, on the
 * cores of this machine (-j N) or as a job list for GNU parallel or Slurm,
 * and its statistics (docs/series.md). */
#include <getopt.h>                  /* getopt_long */
#include <limits.h>                  /* PATH_MAX */
#include <stdio.h>                   /* fprintf */
#include <stdlib.h>                  /* free, realpath */
#include <string.h>                  /* strcmp */
#include <unistd.h>                  /* isatty, sysconf */
#include "cli.h"                     /* exit codes */
#include "cli_options.h"             /* cli_parse_number, cli_out_dir, cli_catch_stop_signals */
#include "host/series/collect.h"     /* collect_* */
#include "host/series/jobs.h"        /* jobs_make */
#include "host/series/plan.h"        /* plan_load */
#include "host/series/runner.h"      /* runner_* */
#include "host/series/series_dir.h"  /* series_dir_* */
#include "host/series/series_plot.h" /* series_plot */

static void usage(FILE *out)
{
    fprintf(out,
            "usage: tensile series PLAN [--out DIR] [-j N] [--no-plot] [--quiet]\n"
            "       tensile series PLAN --emit gnu-parallel|slurm [--out DIR]\n"
            "       tensile series --job K [--out DIR]\n"
            "       tensile series --collect DIR [--no-plot] [--quiet]\n\n"
            "Runs the specimens of a plan file (factors and levels, replicates, keys;\n"
            "docs/series.md), each a tensile run with its own seed in DIR/specimens/sNNNN,\n"
            "and writes DIR/summary.txt (also on stdout), summary.csv (n, mean, sd, min, max\n"
            "per group), anova.csv (one-way per factor, two-way per pair: F and p),\n"
            "range.csv (an orthogonal design's range analysis) and the plots (curves.png,\n"
            "groups.png: gnuplot). A specimen already finished is not run again: a\n"
            "stopped series resumes where it stopped.\n\n"
            "  --out DIR        the series' directory (default series)\n"
            "  -j, --jobs N     specimens run at a time (default: the cores, %ld)\n"
            "  --emit KIND      write the jobs for another engine instead of running them:\n"
            "                   gnu-parallel: DIR/jobs.txt (parallel -j N < DIR/jobs.txt);\n"
            "                   slurm: DIR/series.sbatch (sbatch DIR/series.sbatch, an array)\n"
            "  --job K          run specimen K (0-based) of DIR's plan: what each emitted job is\n"
            "  --collect DIR    the statistics of DIR's finished specimens, run by any route\n"
            "  --no-plot        no PNG plots\n"
            "  --quiet          no summary on stdout, no progress line\n\n"
            "exit status: 0 every specimen finished, 1 some did not (the rest are kept; run\n"
            "it again to resume), 2 bad usage or plan (nothing written), 3 an output failed\n",
            sysconf(_SC_NPROCESSORS_ONLN));
}

typedef struct {
    bool show;
} progress_t;

static void on_progress(void *ctx, size_t finished, size_t total)
{
    const progress_t *p = ctx;
    if (p->show)
        fprintf(stderr, "\rtensile series: %zu of %zu specimens run%s", finished, total, finished == total ? "\n" : "");
}

/* The runner's jobs over the series' jobs. */
static runner_job_t *runner_jobs(const char *dir, const series_job_t *jobs, size_t n, char (**dirs)[4200])
{
    runner_job_t *r = calloc(n ? n : 1, sizeof *r);
    *dirs = calloc(n ? n : 1, sizeof **dirs);
    if (r == NULL || *dirs == NULL) {
        free(r);
        free(*dirs);
        return NULL;
    }
    for (size_t i = 0; i < n; i++) {
        snprintf((*dirs)[i], sizeof (*dirs)[i], "%s/%s", dir, jobs[i].dir);
        r[i].argv = jobs[i].argv;
        r[i].dir = (*dirs)[i];
    }
    return r;
}

/* The statistics and plots of dir's finished specimens. */
static int collect(const plan_t *plan, const char *dir, const series_job_t *jobs, size_t n, bool quiet, bool plot)
{
    series_results_t res;
    char err[1024];
    if (collect_read(plan, dir, jobs, n, &res, err, sizeof err) != 0) {
        fprintf(stderr, "tensile series: %s\n", err);
        return CLI_EXIT_IO;
    }
    int rc = CLI_EXIT_OK;
    if (collect_write(plan, dir, jobs, &res, quiet ? NULL : stdout, err, sizeof err) != 0) {
        fprintf(stderr, "tensile series: %s\n", err);
        rc = CLI_EXIT_IO;
    }
    if (rc == CLI_EXIT_OK && plot) {
        const char *why = series_plot(plan, dir, jobs, &res);
        if (why != NULL && !quiet)
            fprintf(stderr, "tensile series: no plots: %s\n", why);
    }
    if (rc == CLI_EXIT_OK && res.done < n) {
        if (!quiet)
            fprintf(stderr, "tensile series: %zu of %zu specimens finished\n", res.done, n);
        rc = CLI_EXIT_TEST_FAILED;
    }
    collect_free(&res);
    return rc;
}

int cli_series(int argc, char **argv)
{
    static const struct option options[] = {
        { "out", required_argument, NULL, 'o' },  { "jobs", required_argument, NULL, 'j' },
        { "emit", required_argument, NULL, 'e' }, { "job", required_argument, NULL, 'k' },
        { "collect", required_argument, NULL, 'c' }, { "no-plot", no_argument, NULL, 'n' },
        { "quiet", no_argument, NULL, 'q' },      { "help", no_argument, NULL, 'h' },
        { 0, 0, 0, 0 },
    };
    const char *dir = "series", *emit = NULL, *collect_dir = NULL;
    double parallel = (double)sysconf(_SC_NPROCESSORS_ONLN), job = -1;
    bool quiet = false, plot = true;
    int opt;
    optind = 0;
    opterr = 0;
    while ((opt = getopt_long(argc, argv, "o:j:e:k:c:nqh", options, NULL)) != -1) {
        switch (opt) {
        case 'o':
            if (!cli_out_dir("series", optarg, &dir))
                return CLI_EXIT_USAGE;
            break;
        case 'j':
            if (!cli_parse_number("series", "-j", optarg, 1, 256, &parallel) || parallel != (int)parallel) {
                fprintf(stderr, "tensile series: -j takes a whole number of jobs, 1 to 256\n");
                return CLI_EXIT_USAGE;
            }
            break;
        case 'e':
            if (strcmp(optarg, "gnu-parallel") != 0 && strcmp(optarg, "slurm") != 0) {
                fprintf(stderr, "tensile series: --emit takes gnu-parallel or slurm, not '%s'\n", optarg);
                return CLI_EXIT_USAGE;
            }
            emit = optarg;
            break;
        case 'k':
            if (!cli_parse_number("series", "--job", optarg, 0, 1e9, &job) || job != (double)(long)job) {
                fprintf(stderr, "tensile series: --job takes a specimen's index, 0, 1, ...\n");
                return CLI_EXIT_USAGE;
            }
            break;
        case 'c':
            collect_dir = optarg;
            break;
        case 'n':
            plot = false;
            break;
        case 'q':
            quiet = true;
            break;
        case 'h':
            usage(stdout);
            return CLI_EXIT_OK;
        default:
            return cli_bad_option("series", argv, usage);
        }
    }
    const char *plan_arg = optind < argc ? argv[optind] : NULL;
    if (optind + 1 < argc) {
        fprintf(stderr, "tensile series: unexpected argument '%s'\n", argv[optind + 1]);
        return CLI_EXIT_USAGE;
    }
    if (collect_dir != NULL)
        dir = collect_dir;
    const bool from_dir = collect_dir != NULL || job >= 0;
    if (from_dir == (plan_arg != NULL) || (emit && from_dir) || (collect_dir && job >= 0)) {
        fprintf(stderr, "tensile series: give a PLAN file, or --job K or --collect DIR without one\n");
        usage(stderr);
        return CLI_EXIT_USAGE;
    }
    char plan_path[4200], err[1024];
    if (from_dir)
        series_dir_plan(dir, plan_path, sizeof plan_path);
    else
        snprintf(plan_path, sizeof plan_path, "%s", plan_arg);
    static plan_t plan;
    if (plan_load(&plan, plan_path, err, sizeof err) != 0) {
        fprintf(stderr, "tensile series: %s\n", err);
        return CLI_EXIT_USAGE;
    }
    series_job_t *jobs = NULL;
    size_t n = 0;
    if (jobs_make(&plan, dir, &jobs, &n, err, sizeof err) != 0) {
        fprintf(stderr, "tensile series: %s\n", err);
        return CLI_EXIT_USAGE;
    }
    int rc = CLI_EXIT_OK;
    char exe[PATH_MAX];
    if (runner_self_exe(exe, sizeof exe) != 0) {
        fprintf(stderr, "tensile series: cannot find the tensile program (/proc/self/exe)\n");
        free(jobs);
        return CLI_EXIT_IO;
    }
    if (collect_dir != NULL) {
        rc = collect(&plan, dir, jobs, n, quiet, plot);
        free(jobs);
        return rc;
    }
    if (job >= (double)n) {
        fprintf(stderr, "tensile series: --job %.0f: the plan has specimens 0 to %zu\n", job, n - 1);
        free(jobs);
        return CLI_EXIT_USAGE;
    }
    if (!from_dir && (series_dir_prepare(dir, plan_path, err, sizeof err) != 0 ||
                      series_dir_write_jobs(dir, exe, jobs, n, &plan, err, sizeof err) != 0)) {
        fprintf(stderr, "tensile series: %s\n", err);
        free(jobs);
        return CLI_EXIT_USAGE;
    }
    if (emit != NULL) {
        char abs[PATH_MAX];
        if (realpath(dir, abs) == NULL) {
            fprintf(stderr, "tensile series: %s: cannot resolve it\n", dir);
            free(jobs);
            return CLI_EXIT_IO;
        }
        const bool slurm = strcmp(emit, "slurm") == 0;
        if ((slurm ? series_dir_emit_slurm : series_dir_emit_parallel)(abs, exe, n, err, sizeof err) != 0) {
            fprintf(stderr, "tensile series: %s\n", err);
            free(jobs);
            return CLI_EXIT_IO;
        }
        if (!quiet)
            printf(slurm ? "%zu jobs: sbatch %s/series.sbatch, then tensile series --collect %s\n"
                         : "%zu jobs: parallel -j N < %s/jobs.txt, then tensile series --collect %s\n",
                   n, abs, abs);
        free(jobs);
        return CLI_EXIT_OK;
    }
    char (*dirs)[4200] = NULL;
    runner_job_t *rj = runner_jobs(dir, jobs, n, &dirs);
    if (rj == NULL) {
        fprintf(stderr, "tensile series: out of memory\n");
        free(jobs);
        return CLI_EXIT_IO;
    }
    cli_catch_stop_signals();
    runner_result_t res;
    progress_t prog = { .show = !quiet && job < 0 && isatty(STDERR_FILENO) };
    if (job >= 0) {
        /* one specimen, as an engine's job: finished already is success */
        if (runner_run(exe, &rj[(size_t)job], 1, 1, NULL, NULL, cli_stop_signal, &res) != 0) {
            fprintf(stderr, "tensile series: %s\n", res.first_failure);
            rc = CLI_EXIT_TEST_FAILED;
        }
    } else {
        if (runner_run(exe, rj, n, (int)parallel, on_progress, &prog, cli_stop_signal, &res) != 0) {
            fprintf(stderr, "tensile series: %zu failed; %s\n", res.failed, res.first_failure);
            rc = CLI_EXIT_TEST_FAILED;
        }
        if (!quiet && res.done_before > 0)
            fprintf(stderr, "tensile series: %zu specimens were finished already, %zu run now\n", res.done_before,
                    res.ran);
        const int crc = collect(&plan, dir, jobs, n, quiet, plot);
        if (crc == CLI_EXIT_IO || rc == CLI_EXIT_OK)
            rc = crc;
        if (cli_stop_signal() != 0)
            rc = CLI_EXIT_SIGNAL + cli_stop_signal();
    }
    free(rj);
    free(dirs);
    free(jobs);
    return rc;
}
