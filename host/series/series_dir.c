/* series_dir.c - a series' directory, its job list and its scripts (see series_dir.h). */
#include "series_dir.h"
#include <errno.h>               /* errno */
#include <stdio.h>               /* fopen, fread */
#include <stdlib.h>              /* malloc, free */
#include <string.h>              /* memcmp, strerror */
#include "host/common/csvio.h"   /* csv_out_* */
#include "host/common/outfile.h" /* outfile_*, make_dirs */

#define PLAN_COPY_MAX (1 << 20)

void series_dir_plan(const char *dir, char *buf, size_t n)
{
    snprintf(buf, n, "%s/plan.series", dir);
}

/* The whole file into a new buffer (at most PLAN_COPY_MAX bytes); NULL if absent or too long. */
static char *slurp(const char *path, size_t *len)
{
    FILE *fp = fopen(path, "rb");
    if (fp == NULL)
        return NULL;
    char *buf = malloc(PLAN_COPY_MAX + 1);
    size_t n = buf ? fread(buf, 1, PLAN_COPY_MAX + 1, fp) : 0;
    const int bad = ferror(fp) || n > PLAN_COPY_MAX;
    fclose(fp);
    if (buf == NULL || bad) {
        free(buf);
        return NULL;
    }
    *len = n;
    return buf;
}

int series_dir_prepare(const char *dir, const char *plan_path, char *err, size_t err_len)
{
    size_t plen = 0, olen = 0;
    char *plan = slurp(plan_path, &plen);
    if (plan == NULL) {
        snprintf(err, err_len, "%s: cannot read it", plan_path);
        return -1;
    }
    char copy[4200];
    series_dir_plan(dir, copy, sizeof copy);
    if (strcmp(copy, plan_path) == 0) { /* the plan is the directory's own (--collect, --job) */
        free(plan);
        return 0;
    }
    if (make_dirs(dir) != 0) {
        snprintf(err, err_len, "%s: %s", dir, strerror(errno));
        free(plan);
        return -1;
    }
    char *old = slurp(copy, &olen);
    int rc = 0;
    if (old != NULL) {
        if (olen != plen || memcmp(old, plan, plen) != 0) {
            snprintf(err, err_len, "%s holds another series (its plan.series differs from %s): use another --out",
                     dir, plan_path);
            rc = -1;
        }
    } else {
        outfile_t f;
        if (outfile_open(&f, dir, "plan.series") != 0 || fwrite(plan, 1, plen, f.fp) != plen ||
            outfile_commit(&f) != 0) {
            snprintf(err, err_len, "%s: cannot write plan.series: %s", dir, strerror(errno));
            outfile_discard(&f);
            rc = -1;
        }
    }
    free(old);
    free(plan);
    return rc;
}

void series_shell_quote(const char *text, char *buf, size_t n)
{
    size_t o = 0;
    if (n < 3) {
        if (n)
            buf[0] = '\0';
        return;
    }
    buf[o++] = '\'';
    for (const char *c = text; *c && o + 6 < n; c++) {
        if (*c == '\'') {
            memcpy(buf + o, "'\\''", 4);
            o += 4;
        } else {
            buf[o++] = *c;
        }
    }
    buf[o++] = '\'';
    buf[o] = '\0';
}

int series_dir_write_jobs(const char *dir, const char *exe, const series_job_t *jobs, size_t n, const plan_t *p,
                          char *err, size_t err_len)
{
    outfile_t f;
    if (outfile_open(&f, dir, "jobs.csv") != 0) {
        snprintf(err, err_len, "%s: cannot write jobs.csv: %s", dir, strerror(errno));
        return -1;
    }
    csv_out_t w;
    csv_out_init(&w, f.fp);
    const char *head[] = { "index", "dir", "seed", "group", "replicate" };
    for (int i = 0; i < 5; i++)
        csv_out_text(&w, head[i]);
    for (int fi = 0; fi < p->factors; fi++)
        csv_out_text(&w, p->factor[fi].name);
    csv_out_text(&w, "modulus_factor");
    csv_out_text(&w, "strength_factor");
    csv_out_text(&w, "command");
    csv_out_end_row(&w);
    static char cmd[32768];
    for (size_t i = 0; i < n; i++) {
        const series_job_t *j = &jobs[i];
        char group[512];
        jobs_group_name(p, j->level, group, sizeof group);
        csv_out_num(&w, "%.0f", (double)j->index);
        csv_out_text(&w, j->dir);
        csv_out_num(&w, "%.0f", (double)j->seed);
        csv_out_text(&w, group);
        csv_out_num(&w, "%.0f", (double)j->replicate);
        for (int fi = 0; fi < p->factors; fi++)
            csv_out_text(&w, p->factor[fi].level[j->level[fi]]);
        csv_out_num(&w, "%.9g", j->modulus_factor);
        csv_out_num(&w, "%.9g", j->strength_factor);
        /* the command as a shell would take it, for a person to rerun one specimen */
        size_t used = 0;
        series_shell_quote(exe, cmd, sizeof cmd);
        used = strlen(cmd);
        for (int a = 0; a < j->argc && used + 4 < sizeof cmd; a++) {
            char q[2048];
            series_shell_quote(j->argv[a], q, sizeof q);
            used += (size_t)snprintf(cmd + used, sizeof cmd - used, " %s", q);
        }
        csv_out_text(&w, cmd);
        csv_out_end_row(&w);
    }
    if (outfile_commit(&f) != 0) {
        snprintf(err, err_len, "%s: cannot write jobs.csv: %s", dir, strerror(errno));
        return -1;
    }
    return 0;
}

int series_dir_emit_parallel(const char *abs_dir, const char *exe, size_t n, char *err, size_t err_len)
{
    outfile_t f;
    if (outfile_open(&f, abs_dir, "jobs.txt") != 0) {
        snprintf(err, err_len, "%s: cannot write jobs.txt: %s", abs_dir, strerror(errno));
        return -1;
    }
    char qexe[4200], qdir[4200];
    series_shell_quote(exe, qexe, sizeof qexe);
    series_shell_quote(abs_dir, qdir, sizeof qdir);
    for (size_t k = 0; k < n; k++)
        fprintf(f.fp, "%s series --job %zu --out %s\n", qexe, k, qdir);
    if (outfile_commit(&f) != 0) {
        snprintf(err, err_len, "%s: cannot write jobs.txt: %s", abs_dir, strerror(errno));
        return -1;
    }
    return 0;
}

int series_dir_emit_slurm(const char *abs_dir, const char *exe, size_t n, char *err, size_t err_len)
{
    outfile_t f;
    if (n == 0 || outfile_open(&f, abs_dir, "series.sbatch") != 0) {
        snprintf(err, err_len, "%s: cannot write series.sbatch: %s", abs_dir, n == 0 ? "no jobs" : strerror(errno));
        return -1;
    }
    char qexe[4200], qdir[4200];
    series_shell_quote(exe, qexe, sizeof qexe);
    series_shell_quote(abs_dir, qdir, sizeof qdir);
    /* #SBATCH lines take no shell quoting: the directory goes in as it is,
     * and one with a space or a '%' would be misread; refuse those */
    if (strpbrk(abs_dir, " \t\n%'\"\\") != NULL) {
        outfile_discard(&f);
        snprintf(err, err_len, "%s: a Slurm output path may not hold a space, quote, backslash or '%%'", abs_dir);
        return -1;
    }
    fprintf(f.fp,
            "#!/bin/sh\n"
            "# A tensile series as a Slurm array job: one task per specimen, each an\n"
            "# independent, deterministic tensile run (docs/series.md). Submit with\n"
            "#   sbatch %s/series.sbatch\n"
            "# and when every task has ended: tensile series --collect %s\n"
            "#SBATCH --job-name=tensile-series\n"
            "#SBATCH --array=0-%zu\n"
            "#SBATCH --ntasks=1\n"
            "#SBATCH --cpus-per-task=1\n"
            "#SBATCH --time=01:00:00\n"
            "#SBATCH --output=%s/slurm-%%A_%%a.out\n"
            "exec %s series --job \"$SLURM_ARRAY_TASK_ID\" --out %s\n",
            abs_dir, abs_dir, n - 1, abs_dir, qexe, qdir);
    if (outfile_commit(&f) != 0) {
        snprintf(err, err_len, "%s: cannot write series.sbatch: %s", abs_dir, strerror(errno));
        return -1;
    }
    return 0;
}
