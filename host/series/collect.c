/* collect.c - results back from the specimens, and the series' statistics (see collect.h). */
#include "collect.h"
#include <errno.h>               /* errno */
#include <stdarg.h>              /* va_list */
#include <math.h>                /* isfinite, NAN */
#include <stdlib.h>              /* calloc, strtod */
#include <string.h>              /* strcmp */
#include "host/common/csvio.h"   /* csv_in_read, csv_out_* */
#include "host/common/outfile.h" /* outfile_*: files that appear whole */
#include "stats.h"               /* stats_*, anova_* */

typedef struct {
    const plan_t *p;
    series_result_t *r;
    series_results_t *all;
    int col_name, col_value, col_unit;
    bool header;
    const char *path;
} results_reader_t;

static int on_result_row(void *ctx, long line, char **f, int n, char *err, size_t err_len)
{
    results_reader_t *x = ctx;
    if (!x->header) {
        x->header = true;
        x->col_name = x->col_value = x->col_unit = -1;
        for (int i = 0; i < n; i++) {
            if (strcmp(f[i], "name") == 0)
                x->col_name = i;
            if (strcmp(f[i], "value") == 0)
                x->col_value = i;
            if (strcmp(f[i], "unit") == 0)
                x->col_unit = i;
        }
        if (x->col_name < 0 || x->col_value < 0) {
            snprintf(err, err_len, "%s line %ld: no name and value columns", x->path, line);
            return -1;
        }
        return 0;
    }
    if (n <= x->col_name || n <= x->col_value)
        return 0;
    for (int k = 0; k < x->p->responses; k++)
        if (strcmp(f[x->col_name], x->p->response[k]) == 0) {
            char *end;
            const double v = strtod(f[x->col_value], &end);
            if (end != f[x->col_value] && *end == '\0' && isfinite(v)) {
                x->r->have[k] = true;
                x->r->value[k] = v;
                if (x->all->unit[k][0] == '\0' && x->col_unit >= 0 && x->col_unit < n)
                    snprintf(x->all->unit[k], sizeof x->all->unit[k], "%s", f[x->col_unit]);
            }
        }
    return 0;
}

int collect_read(const plan_t *p, const char *series_dir, const series_job_t *jobs, size_t n, series_results_t *out,
                 char *err, size_t err_len)
{
    memset(out, 0, sizeof *out);
    out->r = calloc(n ? n : 1, sizeof *out->r);
    if (out->r == NULL) {
        snprintf(err, err_len, "out of memory");
        return -1;
    }
    out->n = n;
    for (size_t i = 0; i < n; i++) {
        char dir[4200], path[4300];
        snprintf(dir, sizeof dir, "%s/%s", series_dir, jobs[i].dir);
        snprintf(path, sizeof path, "%s/results.csv", dir);
        FILE *probe = fopen(path, "r");
        if (probe == NULL)
            continue; /* not finished (or not yet) */
        fclose(probe);
        results_reader_t x = { .p = p, .r = &out->r[i], .all = out, .path = path };
        if (csv_in_read(path, 1 << 20, on_result_row, &x, err, err_len) != 0) {
            collect_free(out);
            return -1;
        }
        out->r[i].done = true;
        out->done++;
    }
    return 0;
}

void collect_free(series_results_t *r)
{
    free(r->r);
    r->r = NULL;
}

/* The values of response k of the finished specimens, with their levels. */
typedef struct {
    double *y;
    int *level[PLAN_MAX_FACTORS];
    int *group;
    size_t n;
} column_t;

static int column_make(const plan_t *p, const series_job_t *jobs, const series_results_t *res, int k, column_t *c)
{
    memset(c, 0, sizeof *c);
    c->y = calloc(res->n + 1, sizeof *c->y);
    c->group = calloc(res->n + 1, sizeof *c->group);
    int ok = c->y != NULL && c->group != NULL;
    for (int f = 0; f < p->factors; f++)
        ok = ok && (c->level[f] = calloc(res->n + 1, sizeof(int))) != NULL;
    if (!ok)
        return -1;
    for (size_t i = 0; i < res->n; i++) {
        if (!res->r[i].done || !res->r[i].have[k])
            continue;
        c->y[c->n] = res->r[i].value[k];
        c->group[c->n] = (int)jobs[i].group;
        for (int f = 0; f < p->factors; f++)
            c->level[f][c->n] = jobs[i].level[f];
        c->n++;
    }
    return 0;
}

static void column_free(const plan_t *p, column_t *c)
{
    free(c->y);
    free(c->group);
    for (int f = 0; f < p->factors; f++)
        free(c->level[f]);
}

/* The files being written, and the text. */
typedef struct {
    FILE *text, *echo;
    csv_out_t summary, anova, range;
} sinks_t;

static void say(sinks_t *s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void say(sinks_t *s, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    va_list aq;
    va_copy(aq, ap);
    vfprintf(s->text, fmt, ap);
    if (s->echo)
        vfprintf(s->echo, fmt, aq);
    va_end(aq);
    va_end(ap);
}

static const char *p_text(double p, char *buf, size_t n)
{
    if (isnan(p))
        snprintf(buf, n, "-");
    else
        snprintf(buf, n, "%.4g%s", p, p < 0.01 ? " **" : p < 0.05 ? " *" : "");
    return buf;
}

static void anova_line(sinks_t *s, const char *response, const char *analysis, const char *term, const anova_term_t *t)
{
    char pb[32], fb[32];
    snprintf(fb, sizeof fb, isnan(t->f) ? "-" : "%.4g", t->f);
    say(s, "  %-22s %12.5g %4.0f %12.5g %10s  %s\n", term, t->ss, t->df, t->ms, fb, p_text(t->p, pb, sizeof pb));
    csv_out_text(&s->anova, response);
    csv_out_text(&s->anova, analysis);
    csv_out_text(&s->anova, term);
    csv_out_num(&s->anova, "%.9g", t->ss);
    csv_out_num(&s->anova, "%.0f", t->df);
    csv_out_num(&s->anova, "%.9g", t->ms);
    if (isnan(t->f)) {
        csv_out_empty(&s->anova);
        csv_out_empty(&s->anova);
    } else {
        csv_out_num(&s->anova, "%.9g", t->f);
        csv_out_num(&s->anova, "%.6g", t->p);
    }
    csv_out_end_row(&s->anova);
}

static void write_response(sinks_t *s, const plan_t *p, const series_job_t *jobs, const series_results_t *res, int k,
                           const column_t *c)
{
    const char *name = p->response[k], *unit = res->unit[k];
    say(s, "\n%s (%s): %zu values\n", name, unit[0] ? unit : "-", c->n);
    say(s, "  %-22s %4s %12s %12s %12s %12s\n", "group", "n", "mean", "sd", "min", "max");
    const size_t groups = plan_groups(p);
    double *g = calloc(c->n + 1, sizeof *g);
    if (g == NULL)
        return;
    for (size_t gi = 0; gi < groups; gi++) {
        size_t m = 0;
        for (size_t i = 0; i < c->n; i++)
            if ((size_t)c->group[i] == gi)
                g[m++] = c->y[i];
        stats_summary_t st;
        stats_summarize(g, m, &st);
        int level[PLAN_MAX_FACTORS] = { 0 };
        plan_group_levels(p, gi, level);
        char gname[512];
        jobs_group_name(p, level, gname, sizeof gname);
        char num[4][32];
        const double shown[4] = { st.mean, st.sd, st.min, st.max };
        for (int q = 0; q < 4; q++)
            snprintf(num[q], sizeof num[q], isnan(shown[q]) ? "-" : "%.5g", shown[q]);
        say(s, "  %-22s %4zu %12s %12s %12s %12s\n", gname, m, num[0], num[1], num[2], num[3]);
        csv_out_text(&s->summary, name);
        csv_out_text(&s->summary, unit);
        csv_out_text(&s->summary, gname);
        for (int f = 0; f < p->factors; f++)
            csv_out_text(&s->summary, p->factor[f].level[level[f]]);
        csv_out_num(&s->summary, "%.0f", (double)m);
        const double v[4] = { st.mean, st.sd, st.min, st.max };
        for (int q = 0; q < 4; q++)
            if (isnan(v[q]))
                csv_out_empty(&s->summary);
            else
                csv_out_num(&s->summary, "%.9g", v[q]);
        csv_out_end_row(&s->summary);
    }
    free(g);
    (void)jobs;
    if (p->factors == 0)
        return;
    say(s, "  one-way ANOVA per factor:\n  %-22s %12s %4s %12s %10s  %s\n", "source", "SS", "df", "MS", "F", "p");
    for (int f = 0; f < p->factors; f++) {
        anova_term_t t, e;
        if (anova_oneway(c->y, c->level[f], c->n, p->factor[f].levels, &t, &e) != 0) {
            say(s, "  %-22s (not enough values in every level)\n", p->factor[f].name);
            continue;
        }
        char term[96];
        snprintf(term, sizeof term, "%s", p->factor[f].name);
        anova_line(s, name, "oneway", term, &t);
        snprintf(term, sizeof term, "%s:error", p->factor[f].name);
        anova_line(s, name, "oneway", term, &e);
    }
    if (p->design == PLAN_DESIGN_FULL) {
        for (int a = 0; a < p->factors; a++)
            for (int b = a + 1; b < p->factors; b++) {
                anova2_t r;
                char why[160], analysis[160];
                snprintf(analysis, sizeof analysis, "twoway:%s*%s", p->factor[a].name, p->factor[b].name);
                say(s, "  two-way ANOVA %s x %s:\n", p->factor[a].name, p->factor[b].name);
                if (anova_twoway(c->y, c->level[a], p->factor[a].levels, c->level[b], p->factor[b].levels, c->n, &r,
                                 why, sizeof why) != 0) {
                    say(s, "    not done: %s\n", why);
                    continue;
                }
                anova_line(s, name, analysis, p->factor[a].name, &r.a);
                anova_line(s, name, analysis, p->factor[b].name, &r.b);
                if (r.interaction) {
                    char term[160];
                    snprintf(term, sizeof term, "%s:%s", p->factor[a].name, p->factor[b].name);
                    anova_line(s, name, analysis, term, &r.ab);
                }
                anova_line(s, name, analysis, "error", &r.error);
            }
    } else {
        say(s, "  range analysis (%s): mean at each level, R = max - min\n", plan_design_name(p->design));
        for (int f = 0; f < p->factors; f++) {
            double kv[PLAN_MAX_LEVELS], range;
            if (stats_range(c->y, c->level[f], c->n, p->factor[f].levels, kv, &range) != 0) {
                say(s, "  %-22s (a level without values)\n", p->factor[f].name);
                continue;
            }
            say(s, "  %-22s", p->factor[f].name);
            csv_out_text(&s->range, name);
            csv_out_text(&s->range, p->factor[f].name);
            for (int l = 0; l < p->factor[f].levels; l++) {
                say(s, " K%d=%-11.5g", l + 1, kv[l]);
                csv_out_num(&s->range, "%.9g", kv[l]);
            }
            say(s, " R=%.5g\n", range);
            csv_out_num(&s->range, "%.9g", range);
            csv_out_end_row(&s->range);
        }
    }
}

int collect_write(const plan_t *p, const char *series_dir, const series_job_t *jobs, const series_results_t *res,
                  FILE *text, char *err, size_t err_len)
{
    outfile_t ft, fs, fa, fr;
    const bool ortho = p->design != PLAN_DESIGN_FULL;
    memset(&ft, 0, sizeof ft);
    memset(&fs, 0, sizeof fs);
    memset(&fa, 0, sizeof fa);
    memset(&fr, 0, sizeof fr);
    if (outfile_open(&ft, series_dir, "summary.txt") != 0 || outfile_open(&fs, series_dir, "summary.csv") != 0 ||
        outfile_open(&fa, series_dir, "anova.csv") != 0 || (ortho && outfile_open(&fr, series_dir, "range.csv") != 0)) {
        snprintf(err, err_len, "cannot write into %s: %s", series_dir, strerror(errno));
        outfile_discard(&ft);
        outfile_discard(&fs);
        outfile_discard(&fa);
        outfile_discard(&fr);
        return -1;
    }
    sinks_t s = { .text = ft.fp, .echo = text };
    csv_out_init(&s.summary, fs.fp);
    csv_out_init(&s.anova, fa.fp);
    csv_out_init(&s.range, ortho ? fr.fp : NULL);
    /* headers */
    const char *sh[] = { "response", "unit", "group" };
    for (int i = 0; i < 3; i++)
        csv_out_text(&s.summary, sh[i]);
    for (int f = 0; f < p->factors; f++)
        csv_out_text(&s.summary, p->factor[f].name);
    const char *st[] = { "n", "mean", "sd", "min", "max" };
    for (int i = 0; i < 5; i++)
        csv_out_text(&s.summary, st[i]);
    csv_out_end_row(&s.summary);
    const char *ah[] = { "response", "analysis", "term", "ss", "df", "ms", "f", "p" };
    for (int i = 0; i < 8; i++)
        csv_out_text(&s.anova, ah[i]);
    csv_out_end_row(&s.anova);
    if (ortho) {
        csv_out_text(&s.range, "response");
        csv_out_text(&s.range, "factor");
        for (int l = 0; l < p->factor[0].levels; l++) {
            char kn[16];
            snprintf(kn, sizeof kn, "k%d", l + 1);
            csv_out_text(&s.range, kn);
        }
        csv_out_text(&s.range, "r");
        csv_out_end_row(&s.range);
    }
    say(&s, "series: design %s, %d factor%s, %zu groups x %d replicates, %zu specimens, %zu finished\n",
        plan_design_name(p->design), p->factors, p->factors == 1 ? "" : "s",
        plan_groups(p), p->replicates, res->n, res->done);
    say(&s, "(p < 0.05: *, p < 0.01: **)\n");
    int rc = 0;
    for (int k = 0; k < p->responses && rc == 0; k++) {
        column_t c;
        if (column_make(p, jobs, res, k, &c) != 0) {
            snprintf(err, err_len, "out of memory");
            rc = -1;
        } else {
            write_response(&s, p, jobs, res, k, &c);
        }
        column_free(p, &c);
    }
    if (rc == 0 && (outfile_commit(&ft) != 0 || outfile_commit(&fs) != 0 || outfile_commit(&fa) != 0 ||
                    (ortho && outfile_commit(&fr) != 0))) {
        snprintf(err, err_len, "writing into %s: %s", series_dir, strerror(errno));
        rc = -1;
    }
    outfile_discard(&ft);
    outfile_discard(&fs);
    outfile_discard(&fa);
    outfile_discard(&fr);
    return rc;
}
