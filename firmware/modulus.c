/* modulus.c - modulus methods, toe and offset lines on the record (see modulus.h). */
#include "modulus.h"
#include "fixed.h" /* fx_sat_i32, fx_div_round_sat */

/* What a step costs, in units of about one line evaluation or one point of a
 * least-squares pass (some 300-600 instructions on a Cortex-M3): the
 * prescan's compare-and-keep is much less, a window's sums and 128-bit
 * comparisons about twice, a refit's three 128-bit divisions about four. */
#define AUTO_SCAN_POINTS_PER_UNIT 16U
#define MOD_UNITS_WINDOW 2U
#define MOD_UNITS_REFIT 4U
#define MOD_UNITS_CHECK 2U /* the regression's two look-ups of the window's ends */

/* Take a step's cost off the budget (the last step may overrun it). */
static void charge(uint32_t *budget, uint32_t units)
{
    *budget = units < *budget ? *budget - units : 0U;
}

int32_t mod_force(const mod_curve_t *c, uint16_t i)
{
    const rec_point_t *p = &c->rec->pt[i];
    if (c->toe && p->ext_nm < c->x_join_nm)
        return fit_f_at(&c->toe_line, p->ext_nm);
    return p->force;
}

/* The force at x in 1/256 of the record's unit: the chord's two ends keep the
 * interpolation's fraction. */
static bool force_at_q8(const mod_curve_t *c, int32_t x_nm, int64_t *f_q8)
{
    if (c->toe && x_nm < c->x_join_nm) {
        /* the compensated curve is the line there */
        const fit_line_t *l = &c->toe_line;
        *f_q8 = (int64_t)l->f * 256 + fit_scale(l->k_q40, (int64_t)x_nm - l->x_nm, 8, 1, FIT_Q);
        return true;
    }
    const rec_point_t *pt = c->rec->pt;
    for (uint16_t i = 0; i < c->end; i++) {
        if (pt[i].ext_nm < x_nm)
            continue;
        if (pt[i].ext_nm == x_nm) {
            *f_q8 = (int64_t)mod_force(c, i) * 256;
            return true;
        }
        if (i == 0)
            return false; /* before the first point */
        int32_t fa = mod_force(c, (uint16_t)(i - 1U)), fb = mod_force(c, i);
        int64_t dx = (int64_t)pt[i].ext_nm - pt[i - 1].ext_nm;
        *f_q8 = (int64_t)fa * 256 + fit_scale((int64_t)fb - fa, (int64_t)x_nm - pt[i - 1].ext_nm, 8, dx, 0);
        return true;
    }
    return false; /* beyond the last point */
}

bool mod_force_at(const mod_curve_t *c, int32_t x_nm, int32_t *f)
{
    int64_t f_q8;
    if (!force_at_q8(c, x_nm, &f_q8))
        return false;
    *f = fx_div_round_sat(f_q8, 256);
    return true;
}

static mod_result_t not_found(void)
{
    return (mod_result_t){ .status = MOD_NOT_FOUND };
}

/* Points of the curve with x in [x1, x2]. */
static uint16_t points_in(const mod_curve_t *c, int32_t x1_nm, int32_t x2_nm)
{
    uint16_t n = 0;
    for (uint16_t i = 0; i < c->end; i++)
        if (c->rec->pt[i].ext_nm >= x1_nm && c->rec->pt[i].ext_nm <= x2_nm)
            n++;
    return n;
}

mod_result_t mod_chord(const mod_curve_t *c, int32_t x1_nm, int32_t x2_nm)
{
    int64_t f1_q8, f2_q8;
    if (x2_nm <= x1_nm || !force_at_q8(c, x1_nm, &f1_q8) || !force_at_q8(c, x2_nm, &f2_q8))
        return not_found();
    int32_t f1 = fx_div_round_sat(f1_q8, 256);
    mod_result_t r = { .x_start_nm = x1_nm, .x_end_nm = x2_nm, .f_low = f1 };
    r.points = points_in(c, x1_nm, x2_nm);
    r.status = r.points < MOD_MIN_POINTS ? MOD_FEW_POINTS : MOD_OK;
    /* (f2 - f1) / 256 * 2^40 / (x2 - x1); the difference of two int32 * 256 fits */
    r.line = (fit_line_t){ fit_scale(f2_q8 - f1_q8, 1, FIT_Q, (int64_t)x2_nm - x1_nm, 8), x1_nm, f1 };
    return r;
}

/* mod_fit_t's phases */
enum { FIT_CHECK, FIT_FIRST_RISE, FIT_EXTENT, FIT_SUMS, FIT_DONE };

void mod_regression_begin(mod_fit_t *j, int32_t x1_nm, int32_t x2_nm)
{
    *j = (mod_fit_t){ .phase = FIT_CHECK, .x_lo = x1_nm, .x_hi = x2_nm, .f_lo = INT32_MIN, .f_hi = INT32_MAX };
}

void mod_force_window_begin(mod_fit_t *j, int32_t f1, int32_t f2)
{
    *j = (mod_fit_t){ .phase = FIT_FIRST_RISE, .x_lo = INT32_MIN, .x_hi = INT32_MAX, .f_lo = f1, .f_hi = f2 };
}

/* The least squares over the points i in [from, to) with x in [x_lo, x_hi]
 * and force (on the curve) in [f_lo, f_hi] start: the first pass finds the
 * window's extent, for the frame. */
static void fit_extent_begin(mod_fit_t *j, uint16_t to)
{
    j->to = to;
    j->i = 0;
    j->f_max = INT32_MIN;
    j->result = (mod_result_t){ .x_start_nm = INT32_MAX, .x_end_nm = INT32_MIN, .f_low = INT32_MAX };
    j->phase = FIT_EXTENT;
}

static bool in_window(const mod_fit_t *j, int32_t x, int32_t f)
{
    return x >= j->x_lo && x <= j->x_hi && f >= j->f_lo && f <= j->f_hi;
}

/* One step: the window checks (regression), one point of the first rise
 * (force window) or of either pass, or the fit; returns its cost. */
static uint32_t fit_unit(mod_fit_t *j, const mod_curve_t *c)
{
    mod_result_t *r = &j->result;
    switch (j->phase) {
    case FIT_CHECK: { /* the whole window must lie on the curve, as for the chord */
        int32_t f;
        j->phase = FIT_DONE;
        if (j->x_hi <= j->x_lo || !mod_force_at(c, j->x_lo, &f) || !mod_force_at(c, j->x_hi, &f))
            *r = not_found();
        else
            fit_extent_begin(j, c->end);
        return MOD_UNITS_CHECK;
    }
    case FIT_FIRST_RISE: /* up to the first point above f2 */
        if (j->to < c->end && mod_force(c, j->to) <= j->f_hi) {
            j->to++;
        } else if (j->to == c->end || j->f_hi <= j->f_lo) {
            *r = not_found(); /* the curve never passed f2 */
            j->phase = FIT_DONE;
        } else {
            fit_extent_begin(j, j->to);
        }
        break;
    case FIT_EXTENT:
        if (j->i < j->to) {
            int32_t x = c->rec->pt[j->i].ext_nm, f = mod_force(c, j->i);
            j->i++;
            if (!in_window(j, x, f))
                break;
            r->points++;
            r->x_start_nm = x < r->x_start_nm ? x : r->x_start_nm;
            r->x_end_nm = x > r->x_end_nm ? x : r->x_end_nm;
            r->f_low = f < r->f_low ? f : r->f_low;
            j->f_max = f > j->f_max ? f : j->f_max;
        } else if (r->points < MOD_MIN_POINTS) {
            r->status = MOD_FEW_POINTS;
            j->phase = FIT_DONE;
        } else {
            j->fr = fit_frame(r->x_start_nm, r->x_end_nm, r->f_low, j->f_max);
            j->s = (fit_sums_t){ 0 };
            j->i = 0;
            j->phase = FIT_SUMS;
        }
        break;
    case FIT_SUMS:
        if (j->i < j->to) {
            int32_t x = c->rec->pt[j->i].ext_nm, f = mod_force(c, j->i);
            j->i++;
            if (in_window(j, x, f))
                fit_add(&j->s, &j->fr, x, f);
        } else {
            r->status = fit_line(&j->s, &j->fr, &r->line) ? MOD_OK : MOD_NOT_FOUND;
            j->phase = FIT_DONE;
            return MOD_UNITS_REFIT;
        }
        break;
    default:
        break;
    }
    return 1;
}

bool mod_fit_step(mod_fit_t *j, const mod_curve_t *c, uint32_t *budget)
{
    while (j->phase != FIT_DONE && *budget > 0)
        charge(budget, fit_unit(j, c));
    return j->phase == FIT_DONE;
}

static mod_result_t fit_all(mod_fit_t *j, const mod_curve_t *c)
{
    uint32_t budget = UINT32_MAX;
    mod_fit_step(j, c, &budget);
    return j->result;
}

mod_result_t mod_regression(const mod_curve_t *c, int32_t x1_nm, int32_t x2_nm)
{
    mod_fit_t j;
    mod_regression_begin(&j, x1_nm, x2_nm);
    return fit_all(&j, c);
}

mod_result_t mod_force_window(const mod_curve_t *c, int32_t f1, int32_t f2)
{
    mod_fit_t j;
    mod_force_window_begin(&j, f1, f2);
    return fit_all(&j, c);
}

/* Is raw point i within its noise band of the line? (both in int32: the
 * difference fits int64) */
static bool on_line(const mod_curve_t *c, const fit_line_t *l, uint16_t i)
{
    const rec_point_t *p = &c->rec->pt[i];
    int64_t d = (int64_t)p->force - fit_f_at(l, p->ext_nm);
    int64_t band = (c->rec->head != 0 && i < c->rec->head) ? c->band_head : c->band_tail;
    return d <= band && -d <= band;
}

/* mod_auto_t's phases */
enum { AUTO_SCAN, AUTO_WINDOWS, AUTO_GROW, AUTO_REFIT, AUTO_DONE };


void mod_auto_begin(mod_auto_t *j, uint16_t end, int32_t max_width_nm)
{
    *j = (mod_auto_t){ .end = end, .max_width_nm = max_width_nm, .phase = AUTO_SCAN,
                       .x_min = INT32_MAX, .x_max = INT32_MIN, .f_min = INT32_MAX, .f_max = INT32_MIN };
    if (end < MOD_MIN_POINTS) {
        j->result = (mod_result_t){ .status = MOD_FEW_POINTS, .points = end };
        j->phase = AUTO_DONE;
    }
}

/* The frame and the window's width, once the extent of [0, end) is known;
 * false when the windows would be empty (the result is set). */
static bool auto_windows_begin(mod_auto_t *j, const rec_point_t *pt)
{
    j->width = ((int64_t)pt[j->end - 1].ext_nm - pt[0].ext_nm) / MOD_AUTO_DIVISIONS;
    if (j->width > j->max_width_nm)
        j->width = j->max_width_nm;
    if (j->width <= 0) {
        j->result = not_found();
        return false;
    }
    j->fr = fit_frame(j->x_min, j->x_max, j->f_min, j->f_max);
    j->s1 = (fit_sums_t){ 0 }; /* in the extent's bytes */
    j->s2 = (fit_sums_t){ 0 };
    return true;
}

/* One window position a: [x_a, x_a + width] = first half [a, m) + second half
 * [m, b), split at x_a + width / 2; the pointers only move forward. False
 * once the window would pass the curve's end (only whole windows). */
static bool auto_window(mod_auto_t *j, const rec_point_t *pt)
{
    const uint16_t end = j->end, a = j->a;
    int64_t x_end = (int64_t)pt[a].ext_nm + j->width, x_mid = (int64_t)pt[a].ext_nm + j->width / 2;
    if (x_end > pt[end - 1].ext_nm)
        return false;
    while (j->b < end && pt[j->b].ext_nm <= x_end) {
        fit_add(&j->s2, &j->fr, pt[j->b].ext_nm, pt[j->b].force);
        j->b++;
    }
    while (j->m < j->b && pt[j->m].ext_nm <= x_mid) {
        fit_remove(&j->s2, &j->fr, pt[j->m].ext_nm, pt[j->m].force);
        fit_add(&j->s1, &j->fr, pt[j->m].ext_nm, pt[j->m].force);
        j->m++;
    }
    if (j->s1.n + j->s2.n < MOD_MIN_POINTS || j->s1.n < 2 || j->s2.n < 2) {
        j->few = true;
    } else {
        fit_sums_t w = j->s1;
        fit_merge(&w, &j->s2);
        int64_t num = fit_num(&w), den = fit_den(&w);
        bool straight = fit_slopes_agree(fit_num(&j->s1), fit_den(&j->s1), fit_num(&j->s2), fit_den(&j->s2),
                                         MOD_AUTO_STRAIGHT_LOG2);
        if (straight && den > 0 && num > 0 &&
            (!j->found || fit_slope_cmp(num, den, fit_num(&j->best), fit_den(&j->best)) > 0)) {
            j->best = w;
            j->best_a = a;
            j->best_b = j->b;
            j->found = true;
        }
    }
    if (a < j->m) /* point a leaves the window */
        fit_remove(&j->s1, &j->fr, pt[a].ext_nm, pt[a].force);
    else
        fit_remove(&j->s2, &j->fr, pt[a].ext_nm, pt[a].force);
    if (j->m < a + 1U)
        j->m = (uint16_t)(a + 1U);
    if (j->b < a + 1U)
        j->b = (uint16_t)(a + 1U);
    j->a++;
    return j->a < end;
}

/* The windows are done: the steepest straight one's line starts the run;
 * false when there is none (the result is set). */
static bool auto_grow_begin(mod_auto_t *j)
{
    if (!j->found || !fit_line(&j->best, &j->fr, &j->line)) {
        j->result = (mod_result_t){ .status = (!j->found && j->few) ? MOD_FEW_POINTS : MOD_NOT_FOUND };
        return false;
    }
    j->lo = j->lo0 = j->best_a;
    j->hi = j->hi0 = j->best_b;
    j->run = j->best;
    j->round = 0;
    return true;
}

/* One step of the straight run's growth: one neighbour looked at, below the
 * run first, then above; false once neither grows (the round's refit next).
 * The run grows over the neighbours within their noise band of the line. */
static bool auto_grow(mod_auto_t *j, const mod_curve_t *c)
{
    const rec_point_t *pt = c->rec->pt;
    if (!j->below_done) {
        if (j->lo > 0 && on_line(c, &j->line, (uint16_t)(j->lo - 1U))) {
            j->lo--;
            fit_add(&j->run, &j->fr, pt[j->lo].ext_nm, pt[j->lo].force);
        } else {
            j->below_done = true;
        }
        return true;
    }
    if (j->hi < j->end && on_line(c, &j->line, j->hi)) {
        fit_add(&j->run, &j->fr, pt[j->hi].ext_nm, pt[j->hi].force);
        j->hi++;
        return true;
    }
    return false;
}

/* The round's end: the run refitted and grown again with the better line (a
 * short window's slope error grows with the distance from it), until it
 * stops growing, the refit fails or MOD_GROW_ROUNDS; false then. */
static bool auto_refit(mod_auto_t *j)
{
    j->below_done = false;
    if ((j->lo == j->lo0 && j->hi == j->hi0) || !fit_line(&j->run, &j->fr, &j->line) ||
        ++j->round >= MOD_GROW_ROUNDS)
        return false;
    j->lo0 = j->lo;
    j->hi0 = j->hi;
    return true;
}

static void auto_result(mod_auto_t *j, const rec_point_t *pt)
{
    mod_result_t r = { .status = MOD_OK, .line = j->line, .x_start_nm = pt[j->lo].ext_nm,
                       .x_end_nm = pt[j->hi - 1U].ext_nm, .points = (uint16_t)(j->hi - j->lo), .f_low = INT32_MAX };
    for (uint16_t i = j->lo; i < j->hi; i++)
        r.f_low = pt[i].force < r.f_low ? pt[i].force : r.f_low;
    j->result = r;
}

bool mod_auto_step(mod_auto_t *j, const mod_curve_t *c, uint32_t *budget)
{
    const rec_point_t *pt = c->rec->pt;
    while (j->phase != AUTO_DONE && *budget > 0) {
        switch (j->phase) {
        case AUTO_SCAN:
            charge(budget, 1);
            for (uint32_t n = 0; n < AUTO_SCAN_POINTS_PER_UNIT && j->a < j->end; n++, j->a++) {
                const rec_point_t *p = &pt[j->a];
                j->x_min = p->ext_nm < j->x_min ? p->ext_nm : j->x_min;
                j->x_max = p->ext_nm > j->x_max ? p->ext_nm : j->x_max;
                j->f_min = p->force < j->f_min ? p->force : j->f_min;
                j->f_max = p->force > j->f_max ? p->force : j->f_max;
            }
            if (j->a == j->end) {
                j->a = 0;
                j->phase = auto_windows_begin(j, pt) ? AUTO_WINDOWS : AUTO_DONE;
            }
            break;
        case AUTO_WINDOWS:
            charge(budget, MOD_UNITS_WINDOW);
            if (!auto_window(j, pt))
                j->phase = auto_grow_begin(j) ? AUTO_GROW : AUTO_DONE;
            break;
        case AUTO_GROW:
            charge(budget, 1);
            if (!auto_grow(j, c))
                j->phase = AUTO_REFIT;
            break;
        case AUTO_REFIT:
            charge(budget, MOD_UNITS_REFIT);
            if (auto_refit(j)) {
                j->phase = AUTO_GROW;
            } else {
                auto_result(j, pt);
                j->phase = AUTO_DONE;
            }
            break;
        default:
            break;
        }
    }
    return j->phase == AUTO_DONE;
}

mod_result_t mod_auto_segment(const mod_curve_t *c, uint16_t end, int32_t max_width_nm)
{
    mod_auto_t j;
    uint32_t budget = UINT32_MAX;
    mod_auto_begin(&j, end, max_width_nm);
    mod_auto_step(&j, c, &budget);
    return j.result;
}

void mod_offset_begin(mod_offset_t *j, const fit_line_t *l, int32_t offset_nm, int32_t from_nm)
{
    /* the offset line: l moved right by offset_nm */
    *j = (mod_offset_t){ .o = { l->k_q40, fx_sat_i32((int64_t)l->x_nm + offset_nm), l->f }, .from_nm = from_nm };
}

bool mod_offset_step(mod_offset_t *j, const mod_curve_t *c, uint32_t *budget)
{
    const rec_point_t *pt = c->rec->pt;
    while (!j->done && *budget > 0) {
        charge(budget, 1);
        if (j->i >= c->end) {
            j->done = true; /* never below it */
            break;
        }
        uint16_t i = j->i++;
        if (pt[i].ext_nm < j->from_nm)
            continue;
        /* g: how far the curve is above the offset line (both within int32,
         * so the difference fits int64) */
        int64_t g = (int64_t)mod_force(c, i) - fit_f_at(&j->o, pt[i].ext_nm);
        if (g > 0) {
            j->above = true;
        } else if (j->above) {
            /* linear between the last point above and this one: g_prev > 0 >= g */
            int64_t dx = (int64_t)pt[i].ext_nm - pt[j->prev].ext_nm;
            j->x_nm = fx_sat_i32(pt[j->prev].ext_nm + fit_scale(dx, j->g_prev, 0, j->g_prev - g, 0));
            j->f = fit_f_at(&j->o, j->x_nm);
            j->found = j->done = true;
            break;
        }
        j->g_prev = g;
        j->prev = i;
    }
    return j->done;
}

bool mod_offset_crossing(const mod_curve_t *c, const fit_line_t *l, int32_t offset_nm, int32_t from_nm,
                         int32_t *x_nm, int32_t *f)
{
    mod_offset_t j;
    uint32_t budget = UINT32_MAX;
    mod_offset_begin(&j, l, offset_nm, from_nm);
    mod_offset_step(&j, c, &budget);
    if (j.found) {
        *x_nm = j.x_nm;
        *f = j.f;
    }
    return j.found;
}
