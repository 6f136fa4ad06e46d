/* fdist.h - the F distribution's tail, for the ANOVA's p values.
 *
 * p = P(F(d1, d2) > f) = I_x(d2/2, d1/2) with x = d2 / (d2 + d1 f), where I is
 * the regularized incomplete beta function, computed here by its continued
 * fraction (modified Lentz), to about 1e-12 relative. Checked against
 * published F tables and a numeric integration of the density
 * (tests/unit/host/series/test_fdist.c). */
#ifndef FDIST_H
#define FDIST_H

/* I_x(a, b) for a, b > 0 and 0 <= x <= 1; NaN outside. */
double incbeta_regularized(double a, double b, double x);
/* P(F > f) for an F(d1, d2) variable, d1, d2 > 0; 1 for f <= 0, NaN for bad df. */
double fdist_sf(double f, double d1, double d2);
/* The f with P(F > f) = p (0 < p < 1), by bisection on fdist_sf. */
double fdist_critical(double p, double d1, double d2);

#endif /* FDIST_H */
