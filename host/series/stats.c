/* stats.c - summaries, ANOVA and range analysis (see stats.h). */
#include "stats.h"
#include <math.h>   /* sqrt, NAN */
#include <stdio.h>  /* snprintf */
#include <stdlib.h> /* calloc, free */
#include "fdist.h"  /* fdist_sf */

void stats_summarize(const double *y, size_t n, stats_summary_t *s)
{
    s->n = n;
    s->mean = s->sd = s->min = s->max = NAN;
    if (n == 0)
        return;
    /* two passes: the mean, then the squares about it (no cancellation) */
    double sum = 0.0;
    s->min = s->max = y[0];
    for (size_t i = 0; i < n; i++) {
        sum += y[i];
        if (y[i] < s->min)
            s->min = y[i];
        if (y[i] > s->max)
            s->max = y[i];
    }
    s->mean = sum / (double)n;
    if (n < 2)
        return;
    double ss = 0.0;
    for (size_t i = 0; i < n; i++)
        ss += (y[i] - s->mean) * (y[i] - s->mean);
    s->sd = sqrt(ss / (double)(n - 1));
}

static double mean_of(const double *y, size_t n)
{
    double sum = 0.0;
    for (size_t i = 0; i < n; i++)
        sum += y[i];
    return sum / (double)n;
}

static void term_finish(anova_term_t *t, const anova_term_t *error)
{
    t->ms = t->ss / t->df;
    t->f = error != NULL ? t->ms / error->ms : NAN;
    t->p = error != NULL ? fdist_sf(t->f, t->df, error->df) : NAN;
}

int anova_oneway(const double *y, const int *level, size_t n, int levels, anova_term_t *factor,
                 anova_term_t *error)
{
    if (levels < 2 || n <= (size_t)levels)
        return -1;
    double *sum = calloc((size_t)levels, sizeof *sum);
    size_t *cnt = calloc((size_t)levels, sizeof *cnt);
    if (sum == NULL || cnt == NULL) {
        free(sum);
        free(cnt);
        return -1;
    }
    for (size_t i = 0; i < n; i++) {
        sum[level[i]] += y[i];
        cnt[level[i]]++;
    }
    const double grand = mean_of(y, n);
    double ssb = 0.0, ssw = 0.0;
    int rc = 0;
    for (int l = 0; l < levels; l++)
        if (cnt[l] == 0)
            rc = -1;
        else
            ssb += (double)cnt[l] * (sum[l] / (double)cnt[l] - grand) * (sum[l] / (double)cnt[l] - grand);
    for (size_t i = 0; rc == 0 && i < n; i++) {
        const double m = sum[level[i]] / (double)cnt[level[i]];
        ssw += (y[i] - m) * (y[i] - m);
    }
    free(sum);
    free(cnt);
    if (rc != 0)
        return -1;
    *error = (anova_term_t){ .ss = ssw, .df = (double)(n - (size_t)levels) };
    term_finish(error, NULL);
    *factor = (anova_term_t){ .ss = ssb, .df = (double)(levels - 1) };
    term_finish(factor, error);
    return 0;
}

int anova_twoway(const double *y, const int *level_a, int levels_a, const int *level_b, int levels_b,
                 size_t n, anova2_t *out, char *why, size_t why_len)
{
    const size_t cells = (size_t)levels_a * (size_t)levels_b;
    if (levels_a < 2 || levels_b < 2 || n == 0 || n % cells != 0) {
        snprintf(why, why_len, "not a balanced %d x %d layout (%zu values)", levels_a, levels_b, n);
        return -1;
    }
    double *cell = calloc(cells, sizeof *cell);
    size_t *cnt = calloc(cells, sizeof *cnt);
    double *ra = calloc((size_t)levels_a, sizeof *ra), *rb = calloc((size_t)levels_b, sizeof *rb);
    int rc = 0;
    if (cell == NULL || cnt == NULL || ra == NULL || rb == NULL) {
        snprintf(why, why_len, "out of memory");
        rc = -1;
        goto done;
    }
    for (size_t i = 0; i < n; i++) {
        const size_t c = (size_t)level_a[i] * (size_t)levels_b + (size_t)level_b[i];
        cell[c] += y[i];
        cnt[c]++;
        ra[level_a[i]] += y[i];
        rb[level_b[i]] += y[i];
    }
    const size_t r = n / cells;
    for (size_t c = 0; c < cells; c++)
        if (cnt[c] != r) {
            snprintf(why, why_len, "unbalanced: cell %zu has %zu values, not %zu", c, cnt[c], r);
            rc = -1;
            goto done;
        }
    const double grand = mean_of(y, n);
    double ss_total = 0.0, ss_a = 0.0, ss_b = 0.0, ss_cells = 0.0;
    for (size_t i = 0; i < n; i++)
        ss_total += (y[i] - grand) * (y[i] - grand);
    for (int a = 0; a < levels_a; a++) {
        const double m = ra[a] / (double)(r * (size_t)levels_b);
        ss_a += (double)(r * (size_t)levels_b) * (m - grand) * (m - grand);
    }
    for (int b = 0; b < levels_b; b++) {
        const double m = rb[b] / (double)(r * (size_t)levels_a);
        ss_b += (double)(r * (size_t)levels_a) * (m - grand) * (m - grand);
    }
    for (size_t c = 0; c < cells; c++) {
        const double m = cell[c] / (double)r;
        ss_cells += (double)r * (m - grand) * (m - grand);
    }
    const double dfa = levels_a - 1, dfb = levels_b - 1;
    out->replicates = r;
    out->a = (anova_term_t){ .ss = ss_a, .df = dfa };
    out->b = (anova_term_t){ .ss = ss_b, .df = dfb };
    if (r >= 2) {
        out->interaction = true;
        out->ab = (anova_term_t){ .ss = ss_cells - ss_a - ss_b, .df = dfa * dfb };
        out->error = (anova_term_t){ .ss = ss_total - ss_cells, .df = (double)(n - cells) };
    } else {
        /* one value per cell: the interaction is the only estimate of the error */
        out->interaction = false;
        out->ab = (anova_term_t){ .ss = NAN, .df = NAN, .ms = NAN, .f = NAN, .p = NAN };
        out->error = (anova_term_t){ .ss = ss_total - ss_a - ss_b, .df = dfa * dfb };
    }
    if (!(out->error.df > 0.0)) {
        snprintf(why, why_len, "no degrees of freedom left for the error");
        rc = -1;
        goto done;
    }
    term_finish(&out->error, NULL);
    term_finish(&out->a, &out->error);
    term_finish(&out->b, &out->error);
    if (out->interaction)
        term_finish(&out->ab, &out->error);
done:
    free(cell);
    free(cnt);
    free(ra);
    free(rb);
    return rc;
}

int stats_range(const double *y, const int *level, size_t n, int levels, double *k, double *r)
{
    if (levels < 1 || levels > 16)
        return -1;
    double sum[16] = { 0 };
    size_t cnt[16] = { 0 };
    for (size_t i = 0; i < n; i++) {
        sum[level[i]] += y[i];
        cnt[level[i]]++;
    }
    double lo = INFINITY, hi = -INFINITY;
    for (int l = 0; l < levels; l++) {
        if (cnt[l] == 0)
            return -1;
        k[l] = sum[l] / (double)cnt[l];
        lo = k[l] < lo ? k[l] : lo;
        hi = k[l] > hi ? k[l] : hi;
    }
    *r = hi - lo;
    return 0;
}
