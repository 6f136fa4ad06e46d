/* stats.h - what a test series reports: per-group summaries, the analysis of
 * variance (one-way per factor, two-way per pair of factors) and the range
 * analysis of an orthogonal design, as the paper reports them (docs/series.md). */
#ifndef STATS_H
#define STATS_H

#include <stdbool.h> /* bool */
#include <stddef.h>  /* size_t */

typedef struct {
    size_t n;
    double mean, sd, min, max; /* sd: the sample's (n - 1); NaN below 2 values */
} stats_summary_t;

void stats_summarize(const double *y, size_t n, stats_summary_t *s);

/* One line of an ANOVA table: sum of squares, degrees of freedom, mean
 * square, F and its p value (NaN where there is no F: the error line). */
typedef struct {
    double ss, df, ms, f, p;
} anova_term_t;

/* One-way: y[i] in group level[i] (0..levels-1). 0, or -1 when it cannot be
 * done (a level without values, no degrees of freedom left for the error). */
int anova_oneway(const double *y, const int *level, size_t n, int levels, anova_term_t *factor,
                 anova_term_t *error);

/* Two-way with both factors fixed, on a balanced layout (every cell of
 * levels_a x levels_b holds the same number r of values): with r >= 2 the
 * interaction is tested against the variation within the cells; with r = 1
 * there is no interaction line and the residual is the error. */
typedef struct {
    anova_term_t a, b, ab, error;
    bool interaction;  /* ab is filled (r >= 2) */
    size_t replicates; /* r */
} anova2_t;

/* 0, or -1 with why written (unbalanced, empty cell, no error df). */
int anova_twoway(const double *y, const int *level_a, int levels_a, const int *level_b, int levels_b,
                 size_t n, anova2_t *out, char *why, size_t why_len);

/* Range analysis of one factor of an orthogonal design: the mean response at
 * each level (k[l], at most 16 levels) and R = max - min of them. 0 or -1
 * (a level without runs). */
int stats_range(const double *y, const int *level, size_t n, int levels, double *k, double *r);

#endif /* STATS_H */
