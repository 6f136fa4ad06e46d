/* fdist.c - the regularized incomplete beta function and the F tail (see fdist.h). */
#include "fdist.h"
#include <math.h> /* lgamma, exp, log, fabs, NAN */

/* The continued fraction of I_x(a, b) (Abramowitz and Stegun 26.5.8), by the
 * modified Lentz method; it converges fast for x < (a + 1) / (a + b + 2). */
static double beta_fraction(double a, double b, double x)
{
    const double tiny = 1e-300, eps = 1e-15;
    double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
    if (fabs(d) < tiny)
        d = tiny;
    d = 1.0 / d;
    double h = d;
    for (int m = 1; m <= 10000; m++) {
        const double m2 = 2.0 * m;
        /* the even step d_{2m} */
        double num = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
        d = 1.0 + num * d;
        c = 1.0 + num / c;
        if (fabs(d) < tiny)
            d = tiny;
        if (fabs(c) < tiny)
            c = tiny;
        d = 1.0 / d;
        h *= d * c;
        /* the odd step d_{2m+1} */
        num = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
        d = 1.0 + num * d;
        c = 1.0 + num / c;
        if (fabs(d) < tiny)
            d = tiny;
        if (fabs(c) < tiny)
            c = tiny;
        d = 1.0 / d;
        const double delta = d * c;
        h *= delta;
        if (fabs(delta - 1.0) < eps)
            break;
    }
    return h;
}

double incbeta_regularized(double a, double b, double x)
{
    if (!(a > 0.0) || !(b > 0.0) || !(x >= 0.0) || !(x <= 1.0))
        return NAN;
    if (x == 0.0 || x == 1.0)
        return x;
    /* x^a (1-x)^b / (a B(a, b)), in logarithms against overflow */
    const double front = exp(lgamma(a + b) - lgamma(a) - lgamma(b) + a * log(x) + b * log1p(-x));
    if (x < (a + 1.0) / (a + b + 2.0))
        return front * beta_fraction(a, b, x) / a;
    /* the symmetry I_x(a, b) = 1 - I_{1-x}(b, a) keeps the fraction convergent */
    return 1.0 - front * beta_fraction(b, a, 1.0 - x) / b;
}

double fdist_sf(double f, double d1, double d2)
{
    if (!(d1 > 0.0) || !(d2 > 0.0) || isnan(f))
        return NAN;
    if (f <= 0.0)
        return 1.0;
    if (isinf(f))
        return 0.0;
    return incbeta_regularized(d2 / 2.0, d1 / 2.0, d2 / (d2 + d1 * f));
}

double fdist_critical(double p, double d1, double d2)
{
    if (!(p > 0.0) || !(p < 1.0) || !(d1 > 0.0) || !(d2 > 0.0))
        return NAN;
    double lo = 0.0, hi = 1.0;
    while (fdist_sf(hi, d1, d2) > p && hi < 1e300)
        hi *= 2.0;
    for (int i = 0; i < 200 && hi - lo > 1e-13 * hi; i++) {
        const double mid = 0.5 * (lo + hi);
        if (fdist_sf(mid, d1, d2) > p)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}
