/* analysis_ref.h - the analysis's double-precision reference and the curves with known answers, for its tests.
 *
 * The reference computes every result the firmware's analysis reports from
 * samples at full rate (no record, no fixed point, its own code), by the
 * definitions in docs/analysis.md; the curves are analytic, so each result
 * has a known value too. Used by tests/unit/firmware/test_analysis_methods.c (the
 * analysis fed directly) and tests/integration/test_analysis.c (the same
 * curves through the whole machine as a CSV specimen). */
#ifndef ANALYSIS_REF_H
#define ANALYSIS_REF_H

#include <math.h>              /* exp, fabs, fmin, pow, sqrt */
#include <stdbool.h>           /* bool */
#include <stdint.h>            /* int32_t, uint64_t */
#include <stdlib.h>            /* malloc, free */
#include "firmware/analysis.h" /* analysis_cfg_t, analysis_result_t, PROTO_RES_* */
#include "test_util.h"         /* assert_rel */
#include "proto/proto_text.h"  /* proto_*_name */

#define L0_UM 50000.0   /* gauge length */
#define AREA_MM2 10.0   /* 5 mm x 2 mm neck */
#define V_NM 83.3333333 /* 5 mm/min, nm per tick */

/* ---- the curves: force in mN at extension x nm ------------------------------------ */
typedef double (*curve_fn)(double x_nm);

static inline double linear(double x) { return 0.015 * x; } /* 15 N/mm: 75 MPa on 50 mm / 10 mm^2 */

/* 15 N/mm to 6 N at 0.4 mm, a fall to 5.4 N over 20 um, then 2 N/mm */
static inline double bilinear_dip(double x)
{
    if (x <= 400000)
        return 0.015 * x;
    if (x <= 420000)
        return 6000 - 600 * (x - 400000) / 20000;
    return 5400 + 0.002 * (x - 420000);
}

/* 15 N/mm to 6 N at 0.4 mm, then 3 N/mm: no maximum, the offset finds the yield */
static inline double bilinear(double x) { return x <= 400000 ? 0.015 * x : 6000 + 0.003 * (x - 400000); }

/* grip slip: x = F/k + t (1 - exp(-F/F0)), t = 0.2 mm, F0 = 0.3 N, k = 15 N/mm */
#define TOE_NM 200000.0
static inline double toe(double x)
{
    double f = 0.015 * (x - TOE_NM) > 0 ? 0.015 * (x - TOE_NM) : 0.0;
    for (int i = 0; i < 60; i++) { /* Newton on the monotonic x(F) */
        double g = f / 0.015 + TOE_NM * (1 - exp(-f / 300)) - x;
        double dg = 1 / 0.015 + TOE_NM / 300 * exp(-f / 300);
        f -= g / dg;
        if (f < 0)
            f = 0;
    }
    return f;
}

/* ---- sampling, as the controller samples ------------------------------------------- */
typedef struct {
    int n;        /* samples up to and including the last whole one */
    double *x, *f, *ff; /* extension nm, raw and filtered force mN (as fed) */
} samples_t;

static inline double gauss(void) /* Irwin-Hall, 12 uniforms: unit variance, bounded */
{
    static uint64_t gauss_rng = 88172645463325252ULL; /* xorshift64, the same sequence every run */
    double s = 0;
    for (int i = 0; i < 12; i++) {
        gauss_rng ^= gauss_rng << 13, gauss_rng ^= gauss_rng >> 7, gauss_rng ^= gauss_rng << 17;
        s += (double)(gauss_rng >> 11) / 9007199254740992.0;
    }
    return s - 6.0;
}

static inline void samples_free(samples_t *s)
{
    free(s->x);
    free(s->f);
    free(s->ff);
}

/* ---- the reference, in doubles, at full rate ------------------------------------- */
typedef struct {
    double k, xc, fc; /* slope mN/nm through (xc, fc) */
    int n;
    bool ok;
} ref_line_t;

static inline ref_line_t ls(const double *x, const double *f, int from, int to)
{
    ref_line_t l = { 0 };
    double sx = 0, sf = 0, sxx = 0, sxf = 0;
    int n = to - from;
    for (int i = from; i < to; i++)
        sx += x[i], sf += f[i];
    if (n < 2)
        return l;
    l.xc = sx / n, l.fc = sf / n;
    for (int i = from; i < to; i++)
        sxx += (x[i] - l.xc) * (x[i] - l.xc), sxf += (x[i] - l.xc) * (f[i] - l.fc);
    l.k = sxf / sxx, l.n = n, l.ok = sxx > 0;
    return l;
}

static inline double line_at(const ref_line_t *l, double x) { return l->fc + l->k * (x - l->xc); }

typedef struct {
    const samples_t *s;
    bool toe;            /* the compensated curve: the line below x_join */
    ref_line_t toe_line;
    double x_join;
} ref_curve_t;

static inline double ref_f(const ref_curve_t *c, int i)
{
    return (c->toe && c->s->x[i] < c->x_join) ? line_at(&c->toe_line, c->s->x[i]) : c->s->f[i];
}

/* The force at x: the line below the join, else a local least-squares line
 * over the 33 samples around x (the samples' mN rounding averaged out). */
static inline double ref_f_at(const ref_curve_t *c, double x)
{
    if (c->toe && x < c->x_join)
        return line_at(&c->toe_line, x);
    int i = 0;
    while (i < c->s->n && c->s->x[i] < x)
        i++;
    int lo = i - 16 < 0 ? 0 : i - 16, hi = i + 17 > c->s->n ? c->s->n : i + 17;
    static double fx[64];
    for (int k = lo; k < hi; k++)
        fx[k - lo] = ref_f(c, k);
    ref_line_t l = ls(c->s->x + lo, fx, 0, hi - lo);
    return line_at(&l, x);
}

/* Least squares over the samples [from, to) with x in [xlo, xhi] and the
 * curve's force in [flo, fhi]. */
static inline ref_line_t ref_ls_where(const ref_curve_t *c, int from, int to, double xlo, double xhi, double flo,
                               double fhi)
{
    int n = 0;
    double *x = malloc(sizeof(double) * (size_t)c->s->n), *f = malloc(sizeof(double) * (size_t)c->s->n);
    for (int i = from; i < to; i++) {
        double fi = ref_f(c, i);
        if (c->s->x[i] >= xlo && c->s->x[i] <= xhi && fi >= flo && fi <= fhi)
            x[n] = c->s->x[i], f[n] = fi, n++;
    }
    ref_line_t l = ls(x, f, 0, n);
    free(x);
    free(f);
    return l;
}

/* Least squares of samples [a, b) from prefix sums (x centred on the curve's
 * start, so the differences of large sums keep ~12 digits). */
typedef struct {
    double *sx, *sf, *sxx, *sxf; /* sums of samples [0, i) */
} prefix_t;

static inline prefix_t prefix(const samples_t *s, int end)
{
    prefix_t p = { malloc(sizeof(double) * (size_t)(end + 1)), malloc(sizeof(double) * (size_t)(end + 1)),
                   malloc(sizeof(double) * (size_t)(end + 1)), malloc(sizeof(double) * (size_t)(end + 1)) };
    p.sx[0] = p.sf[0] = p.sxx[0] = p.sxf[0] = 0;
    for (int i = 0; i < end; i++) {
        double x = s->x[i] - s->x[0];
        p.sx[i + 1] = p.sx[i] + x, p.sf[i + 1] = p.sf[i] + s->f[i];
        p.sxx[i + 1] = p.sxx[i] + x * x, p.sxf[i + 1] = p.sxf[i] + x * s->f[i];
    }
    return p;
}

static inline ref_line_t ls_prefix(const prefix_t *p, const samples_t *s, int a, int b)
{
    ref_line_t l = { 0 };
    double n = b - a;
    if (n < 2)
        return l;
    double sx = p->sx[b] - p->sx[a], sf = p->sf[b] - p->sf[a];
    double sxx = p->sxx[b] - p->sxx[a] - sx * sx / n, sxf = p->sxf[b] - p->sxf[a] - sx * sf / n;
    l.n = b - a, l.ok = sxx > 0, l.k = sxf / sxx, l.xc = sx / n + s->x[0], l.fc = sf / n;
    return l;
}

/* Steepest straight window of 1/8 of the rise, at most max_width (its halves within 1/8), then
 * the straight run around it: samples within 4 rms of the window's residuals
 * (+1 mN for the rounding) of the line, refitted until it stops growing. */
static inline ref_line_t ref_auto(const samples_t *s, int end, double max_width, double *x_start)
{
    prefix_t p = prefix(s, end);
    double w = fmin((s->x[end - 1] - s->x[0]) / 8, max_width);
    double best = -1;
    int ba = -1, bb = -1;
    for (int a = 0, b = 0, m = 0; a < end && s->x[a] + w <= s->x[end - 1]; a++) {
        while (b < end && s->x[b] <= s->x[a] + w)
            b++;
        if (m < a)
            m = a;
        while (m < b && s->x[m] <= s->x[a] + w / 2)
            m++;
        ref_line_t h1 = ls_prefix(&p, s, a, m), h2 = ls_prefix(&p, s, m, b), l = ls_prefix(&p, s, a, b);
        if (!h1.ok || !h2.ok || h1.k <= 0 || h2.k <= 0 || fabs(h1.k - h2.k) > (h1.k + h2.k) / 8)
            continue;
        if (l.k > best)
            best = l.k, ba = a, bb = b;
    }
    if (ba < 0)
        fail_msg("reference: no straight window in %d samples (w %.0f nm)", end, w);
    ref_line_t l = ls_prefix(&p, s, ba, bb);
    double rms = 0;
    for (int i = ba; i < bb; i++)
        rms += pow(s->f[i] - line_at(&l, s->x[i]), 2);
    double band = 4 * sqrt(rms / (bb - ba)) + 1.0;
    int lo = ba, hi = bb;
    for (int round = 0; round < 20; round++) {
        int lo0 = lo, hi0 = hi;
        while (lo > 0 && fabs(s->f[lo - 1] - line_at(&l, s->x[lo - 1])) <= band)
            lo--;
        while (hi < end && fabs(s->f[hi] - line_at(&l, s->x[hi])) <= band)
            hi++;
        l = ls_prefix(&p, s, lo, hi);
        if (lo == lo0 && hi == hi0)
            break;
    }
    *x_start = s->x[lo];
    free(p.sx), free(p.sf), free(p.sxx), free(p.sxf);
    return l;
}

typedef struct {
    double chord, regression, auto_seg, force_window; /* kPa */
    double toe_nm, zero_nm;
    bool toe_detected;          /* the straight run starts inside the strain window, its line meets zero force
                                   right of the curve's start */
    bool compensated;           /* toe_compensation 1, or 2 and detected */
    bool yield;
    double yield_mN, yield_nm;  /* from the zero */
    double break_nm;            /* from the zero */
    double peak_mN;
} ref_t;

static inline double kpa(double k_mN_per_nm) { return k_mN_per_nm * 1e6 * (L0_UM * 1e-6) / (AREA_MM2 * 1e-6) * 1e-3; }

static inline ref_t reference(const samples_t *s, const analysis_cfg_t *cfg)
{
    ref_t r = { 0 };
    int n = s->n;
    /* the local-maximum yield: the filtered force's running maximum once past
     * the activation, followed by the dip; its extension 3.5 samples back */
    int imax = -1;
    bool armed = false;
    for (int i = 0; i < n && !r.yield; i++) {
        if (!armed && s->ff[i] > cfg->activation_mN)
            armed = true;
        if (!armed)
            continue;
        if (imax < 0 || s->ff[i] > s->ff[imax])
            imax = i;
        else if (s->ff[imax] - s->ff[i] >= s->ff[imax] * cfg->yield_dip_pct_x100 * 1e-4)
            r.yield = true;
    }
    int end = 0; /* the rise: up to the largest force, or the yield */
    for (int i = 0; i < n; i++)
        if (s->f[i] > s->f[end])
            end = i;
    end++;
    if (r.yield) {
        r.yield_mN = s->ff[imax];
        r.yield_nm = (s->x[imax - 4] + s->x[imax - 3]) / 2;
        while (end > 0 && s->x[end - 1] > r.yield_nm)
            end--;
    }
    double x_join;
    ref_line_t a = ref_auto(s, end, 2 * L0_UM * (cfg->strain_hi_ppm - cfg->strain_lo_ppm) * 1e-3, &x_join);
    r.auto_seg = kpa(a.k);
    r.toe_nm = a.xc - a.fc / a.k;
    ref_curve_t c = { .s = s };
    /* toe_compensation: 0 never, 1 always, 2 where a toe is detected */
    int toe_mode = (int)cfg->toe_compensation;
    r.toe_detected = x_join > L0_UM * cfg->strain_lo_ppm * 1e-3 && r.toe_nm > 0;
    r.compensated = toe_mode == 1 || (toe_mode == 2 && r.toe_detected);
    if (r.compensated) {
        c.toe = true, c.toe_line = a, c.x_join = x_join;
        r.zero_nm = r.toe_nm;
    }
    double x1 = r.zero_nm + L0_UM * cfg->strain_lo_ppm * 1e-3, x2 = r.zero_nm + L0_UM * cfg->strain_hi_ppm * 1e-3;
    double f1 = ref_f_at(&c, x1), f2 = ref_f_at(&c, x2);
    r.chord = kpa((f2 - f1) / (x2 - x1));
    r.regression = kpa(ref_ls_where(&c, 0, n, x1, x2, -1e300, 1e300).k);
    int rise = 0;
    while (rise < n && ref_f(&c, rise) <= cfg->force_hi_mN)
        rise++;
    r.force_window = kpa(ref_ls_where(&c, 0, rise, -1e300, 1e300, cfg->force_lo_mN, cfg->force_hi_mN).k);
    if (!r.yield) { /* the offset of the chord's line */
        double k = (f2 - f1) / (x2 - x1), off = L0_UM * cfg->yield_offset_ppm * 1e-3;
        double gp = 0;
        bool above = false;
        for (int i = 0; i < n; i++) {
            if (s->x[i] < x1)
                continue;
            double g = ref_f(&c, i) - (f1 + k * (s->x[i] - x1 - off));
            if (g > 0) {
                above = true;
            } else if (above) {
                double xy = s->x[i - 1] + (s->x[i] - s->x[i - 1]) * gp / (gp - g);
                r.yield = true, r.yield_nm = xy, r.yield_mN = f1 + k * (xy - x1 - off);
                break;
            }
            gp = g;
        }
    }
    r.yield_nm -= r.zero_nm;
    r.break_nm = s->x[n - 1] - r.zero_nm;
    for (int i = 0; i < n; i++)
        r.peak_mN = s->ff[i] > r.peak_mN ? s->ff[i] : r.peak_mN;
    return r;
}

/* ---- checks ------------------------------------------------------------------------ */
static inline double value(const analysis_result_t *a, int index)
{
    if (!(a[index].quality & PROTO_QUALITY_VALID))
        fail_msg("%s is not valid (method %s, quality 0x%02x)", proto_result_name((uint8_t)index),
                 proto_method_name(a[index].method), a[index].quality);
    return a[index].value;
}

/* firmware against the reference: 0.1 % */
#define FW_REL 1e-3
/* reference against the known value: 1 % */
#define KNOWN_REL 1e-2

static inline void check_modulus(const analysis_result_t *a, const ref_t *r, double known_kpa)
{
    print_message("modulus kPa: chord %.1f (ref %.1f), regression %.1f (%.1f), auto %.1f (%.1f), force window %.1f "
                  "(%.1f), known %.1f\n",
                  (double)a[PROTO_RES_MODULUS_CHORD].value, r->chord,
                  (double)a[PROTO_RES_MODULUS_REGRESSION].value, r->regression,
                  (double)a[PROTO_RES_MODULUS_AUTO_SEGMENT].value, r->auto_seg,
                  (double)a[PROTO_RES_MODULUS_FORCE_WINDOW].value, r->force_window, known_kpa);
    assert_rel(value(a, PROTO_RES_MODULUS_CHORD), r->chord, FW_REL);
    assert_rel(value(a, PROTO_RES_MODULUS_REGRESSION), r->regression, FW_REL);
    assert_rel(value(a, PROTO_RES_MODULUS_AUTO_SEGMENT), r->auto_seg, FW_REL);
    assert_rel(value(a, PROTO_RES_MODULUS_FORCE_WINDOW), r->force_window, FW_REL);
    const double refs[] = { r->chord, r->regression, r->auto_seg, r->force_window };
    for (int i = 0; i < 4; i++)
        assert_rel(refs[i], known_kpa, KNOWN_REL);
    /* the modulus row is the selected method's (the chord here) */
    assert_int_equal(a[PROTO_RES_MODULUS].value, a[PROTO_RES_MODULUS_CHORD].value);
    assert_int_equal(a[PROTO_RES_MODULUS].method, PROTO_METHOD_CHORD);
}

static inline void check_break(const analysis_result_t *a, const ref_t *r, double known_break_nm)
{
    print_message("elongation at break %.0f nm (ref %.0f, known %.0f), strain %.4f %%\n",
                  (double)a[PROTO_RES_ELONGATION_AT_BREAK].value, r->break_nm, known_break_nm,
                  a[PROTO_RES_STRAIN_AT_BREAK].value * 1e-4);
    assert_rel(value(a, PROTO_RES_ELONGATION_AT_BREAK), r->break_nm, FW_REL);
    assert_rel(value(a, PROTO_RES_STRAIN_AT_BREAK), r->break_nm / L0_UM * 1e3, FW_REL);
    assert_rel(r->break_nm, known_break_nm, KNOWN_REL);
    assert_rel(value(a, PROTO_RES_PEAK_FORCE), r->peak_mN, FW_REL);
}

static inline void check_yield(const analysis_result_t *a, const ref_t *r, uint8_t method, double known_mN, double known_nm)
{
    print_message("yield (%s): %.1f mN at %.0f nm (ref %.1f mN at %.0f nm, known %.1f at %.0f)\n",
                  proto_method_name(a[PROTO_RES_YIELD_STRESS].method),
                  (double)a[PROTO_RES_FORCE_AT_YIELD].value, (double)a[PROTO_RES_ELONGATION_AT_YIELD].value,
                  r->yield_mN, r->yield_nm, known_mN, known_nm);
    assert_true(r->yield);
    const int rows[] = { PROTO_RES_YIELD_STRESS, PROTO_RES_STRAIN_AT_YIELD, PROTO_RES_ELONGATION_AT_YIELD,
                         PROTO_RES_FORCE_AT_YIELD };
    for (int i = 0; i < 4; i++)
        assert_int_equal(a[rows[i]].method, method);
    assert_rel(value(a, PROTO_RES_FORCE_AT_YIELD), r->yield_mN, FW_REL);
    assert_rel(value(a, PROTO_RES_YIELD_STRESS), r->yield_mN / AREA_MM2 * 1e3, FW_REL); /* mN/mm^2 = kPa */
    assert_rel(value(a, PROTO_RES_ELONGATION_AT_YIELD), r->yield_nm, FW_REL);
    assert_rel(value(a, PROTO_RES_STRAIN_AT_YIELD), r->yield_nm / L0_UM * 1e3, FW_REL);
    assert_rel(r->yield_mN, known_mN, KNOWN_REL);
    assert_rel(r->yield_nm, known_nm, KNOWN_REL);
}

#endif /* ANALYSIS_REF_H */
