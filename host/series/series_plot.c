/* series_plot.c - curves.png and groups.png through gnuplot (see series_plot.h). */
#include "series_plot.h"
#include <errno.h>               /* errno, EINTR */
#include <fcntl.h>               /* open */
#include <math.h>                /* isnan */
#include <stdlib.h>              /* calloc, free */
#include <string.h>              /* strerror */
#include <sys/wait.h>            /* waitpid */
#include <unistd.h>              /* fork, chdir, execlp */
#include "host/common/csvio.h"   /* csv_out_* */
#include "host/common/outfile.h" /* outfile_* */
#include "stats.h"               /* stats_summarize */

/* groups.csv: group index, name, then mean and sd of every response. */
static int write_groups(const plan_t *p, const char *dir, const series_job_t *jobs, const series_results_t *res)
{
    outfile_t f;
    if (outfile_open(&f, dir, "groups.csv") != 0)
        return -1;
    csv_out_t w;
    csv_out_init(&w, f.fp);
    csv_out_text(&w, "index");
    csv_out_text(&w, "group");
    for (int k = 0; k < p->responses; k++) {
        char h[96];
        snprintf(h, sizeof h, "%s_mean", p->response[k]);
        csv_out_text(&w, h);
        snprintf(h, sizeof h, "%s_sd", p->response[k]);
        csv_out_text(&w, h);
    }
    csv_out_end_row(&w);
    double *y = calloc(res->n + 1, sizeof *y);
    if (y == NULL) {
        outfile_discard(&f);
        return -1;
    }
    for (size_t g = 0; g < plan_groups(p); g++) {
        int level[PLAN_MAX_FACTORS] = { 0 };
        plan_group_levels(p, g, level);
        char name[512];
        jobs_group_name(p, level, name, sizeof name);
        csv_out_num(&w, "%.0f", (double)g);
        csv_out_text(&w, name);
        for (int k = 0; k < p->responses; k++) {
            size_t m = 0;
            for (size_t i = 0; i < res->n; i++)
                if (jobs[i].group == g && res->r[i].done && res->r[i].have[k])
                    y[m++] = res->r[i].value[k];
            stats_summary_t s;
            stats_summarize(y, m, &s);
            csv_out_num(&w, "%.9g", m ? s.mean : 0.0);
            csv_out_num(&w, "%.9g", isnan(s.sd) ? 0.0 : s.sd);
        }
        csv_out_end_row(&w);
    }
    free(y);
    return outfile_commit(&f);
}

/* series.gp: the names in it are the project's own (sNNNN, groups.csv);
 * the group names are checked to be letters, digits, '_-./' (plan.c). */
static int write_script(const plan_t *p, const char *dir, const series_job_t *jobs, const series_results_t *res)
{
    outfile_t f;
    if (outfile_open(&f, dir, "series.gp") != 0)
        return -1;
    FILE *o = f.fp;
    fprintf(o, "# by tensile series (host/series/series_plot.c): `gnuplot series.gp` in this directory\n"
               "if (!exists('curves_out')) curves_out = 'curves.png'\n"
               "if (!exists('groups_out')) groups_out = 'groups.png'\n"
               "set datafile separator ','\n"
               "set terminal pngcairo size 1100,750 noenhanced\n"
               "set output curves_out\n"
               "set title 'every specimen to its break, one colour per group'\n"
               "set xlabel 'strain (%%)'\nset ylabel 'stress (MPa)'\nset grid\nset key top left\n"
               "# the test itself: preload and pull, not the tare before nor the return after\n"
               "pulling(c) = strcol(c) eq 'pull' || strcol(c) eq 'preload'\n"
               "plot");
    bool first = true, titled[PLAN_MAX_LEVELS * PLAN_MAX_LEVELS * 4] = { 0 };
    for (size_t i = 0; i < res->n; i++) {
        if (!res->r[i].done)
            continue;
        char name[512];
        jobs_group_name(p, jobs[i].level, name, sizeof name);
        const size_t g = jobs[i].group;
        const bool title = g < sizeof titled / sizeof titled[0] && !titled[g];
        if (title)
            titled[g] = true;
        fprintf(o, "%s \\\n  '%s/curve.csv' skip 1 using 6:(pulling(7) ? $5 : NaN) with lines lc %zu lw 1 %s%s%s", first ? "" : ",",
                jobs[i].dir, g + 1, title ? "title '" : "notitle", title ? name : "", title ? "'" : "");
        first = false;
    }
    if (first)
        fprintf(o, " 0 notitle");
    fprintf(o, "\nset output groups_out\nset multiplot layout 1,%d\nunset key\nset style fill solid 0.4\n"
               "set boxwidth 0.6\nset xtics rotate by -30\nset xlabel 'group'\nset yrange [0:*]\n"
               "set xrange [-0.6:%.1f]\n",
            p->responses, (double)plan_groups(p) - 0.4);
    for (int k = 0; k < p->responses; k++) {
        fprintf(o, "set title '%s: mean +/- sd'\nset ylabel '%s (%s)'\n"
                   "plot 'groups.csv' skip 1 using 1:%d:%d:xtic(2) with boxerrorbars lc %d\n",
                p->response[k], p->response[k], res->unit[k][0] ? res->unit[k] : "-", 3 + 2 * k, 4 + 2 * k, k + 1);
    }
    fprintf(o, "unset multiplot\n");
    return outfile_commit(&f);
}

const char *series_plot(const plan_t *p, const char *dir, const series_job_t *jobs, const series_results_t *res)
{
    if (write_groups(p, dir, jobs, res) != 0 || write_script(p, dir, jobs, res) != 0)
        return "series.gp or groups.csv could not be written";
    fflush(NULL);
    const pid_t pid = fork();
    if (pid == 0) {
        const int null_fd = open("/dev/null", O_WRONLY);
        if (null_fd >= 0) {
            dup2(null_fd, STDOUT_FILENO);
            dup2(null_fd, STDERR_FILENO);
        }
        if (chdir(dir) != 0)
            _exit(126);
        execlp("gnuplot", "gnuplot", "-e", "curves_out = '.curves.png.part'; groups_out = '.groups.png.part'",
               "series.gp", (char *)NULL);
        _exit(127);
    }
    int status = 0;
    pid_t done = pid;
    if (pid > 0)
        while ((done = waitpid(pid, &status, 0)) < 0 && errno == EINTR) {
        }
    char a[4200], b[4200], c[4200], d[4200];
    snprintf(a, sizeof a, "%s/.curves.png.part", dir);
    snprintf(b, sizeof b, "%s/curves.png", dir);
    snprintf(c, sizeof c, "%s/.groups.png.part", dir);
    snprintf(d, sizeof d, "%s/groups.png", dir);
    const char *why = NULL;
    if (pid < 0 || done != pid || !WIFEXITED(status))
        why = "gnuplot failed";
    else if (WEXITSTATUS(status) == 127)
        why = "gnuplot not installed (apt-get install gnuplot-nox); `gnuplot series.gp` draws them later";
    else if (WEXITSTATUS(status) != 0)
        why = "gnuplot failed (no cairo terminal?)";
    else if (rename(a, b) != 0 || rename(c, d) != 0)
        why = "the PNG files could not be put in place";
    if (why != NULL) {
        remove(a);
        remove(c);
    }
    return why;
}
