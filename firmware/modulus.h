/* modulus.h - the linear part of the curve on the record: four modulus methods, the toe line, the offset line.
 *
 * All methods read a mod_curve_t: the record's points up to the break point,
 * optionally toe-compensated (ASTM D638 X1): below the join (the start of the
 * steepest straight segment, where the curve has become linear) the curve is
 * replaced by the toe line, the extension of that segment down to zero force,
 * so a toe of grip slip is gone from every method that reads the curve there.
 * Each method returns a line (slope Q40 through a point), the window it
 * used and how many record points that window held; fewer than
 * MOD_MIN_POINTS is MOD_FEW_POINTS (the line is then not a result). Forces
 * here are in the record's unit (2^-f_shift mN, record.h), slopes in that
 * unit per nm; the analysis converts what it reports.
 *
 *  - chord (ISO 527-1): the forces at two extensions, interpolated linearly
 *    between the neighbouring points (exact wherever the curve is straight
 *    across them);
 *  - regression (ISO 527-1): least squares over the points in the same window;
 *  - force window: least squares over the points of the first rise with a
 *    force in [f1, f2];
 *  - auto segment: the extension up to the peak is spanned by windows of
 *    1/MOD_AUTO_DIVISIONS of it (at most a given width), one starting at
 *    every point; the steepest
 *    least-squares slope among the straight ones (the slopes of the window's
 *    two halves agree within 1/2^MOD_AUTO_STRAIGHT_LOG2) wins. That window is
 *    then grown, both ways, over every further point within the noise band
 *    of its line (the straight run: ASTM D638's linear region), the line
 *    refitted and the run grown again with it, up to MOD_GROW_ROUNDS times: the slope is the auto-segment modulus, the run's start
 *    is where the toe ends, and the line's zero-force point the toe offset.
 *    One steepest window of a long straight run is only as good as its 1/8
 *    of the points; the whole run is ~3x less noisy, and the steepest of
 *    many noisy windows is biased high by their noise, the run is not.
 * Cost at the break: the auto segment is one pass with sliding sums (each
 * point enters and leaves twice, one 128-bit comparison per window); the
 * others one pass over at most REC_POINTS points. */
#ifndef MODULUS_H
#define MODULUS_H

#include <stdbool.h> /* bool */
#include <stdint.h>  /* int32_t, uint8_t, uint16_t */
#include "fit.h"     /* fit_line_t */
#include "record.h"  /* rec_t */

#define MOD_MIN_POINTS 8          /* a window needs this many record points */
#define MOD_AUTO_DIVISIONS 8      /* an auto segment spans 1/8 of the extension up to the peak */
#define MOD_AUTO_STRAIGHT_LOG2 3  /* its halves' slopes agree within 1/8 (12.5 %) */
#define MOD_GROW_ROUNDS 8         /* grow-and-refit rounds of the straight run, at most */

typedef enum {
    MOD_OK = 0,
    MOD_FEW_POINTS = 1, /* the window held fewer than MOD_MIN_POINTS points */
    MOD_NOT_FOUND = 2,  /* the window lies outside the curve, or no straight segment */
} mod_status_t;

typedef struct {
    uint8_t status;        /* mod_status_t */
    fit_line_t line;       /* the modulus line (MOD_OK) */
    int32_t x_start_nm;    /* the window */
    int32_t x_end_nm;
    int32_t f_low;         /* the lowest force in it (for the verified range) */
    uint16_t points;       /* record points in it */
} mod_result_t;

typedef struct {
    const rec_t *rec;
    uint16_t end;          /* points pt[0..end) are the curve */
    bool toe;              /* toe-compensated: */
    fit_line_t toe_line;   /* below x_join the force is this line's */
    int32_t x_join_nm;
    /* how far a point may lie off a straight line and still be on it (its
     * noise): points before rec->head (frozen head) and the others */
    int32_t band_head, band_tail;
} mod_curve_t;

/* Force of point i on the curve (the toe line's below the join). */
int32_t mod_force(const mod_curve_t *c, uint16_t i);
/* Force at extension x: the toe line below the join, else interpolated
 * between the points around x; false when x is outside the curve. */
bool mod_force_at(const mod_curve_t *c, int32_t x_nm, int32_t *f);

mod_result_t mod_chord(const mod_curve_t *c, int32_t x1_nm, int32_t x2_nm);
mod_result_t mod_regression(const mod_curve_t *c, int32_t x1_nm, int32_t x2_nm);
mod_result_t mod_force_window(const mod_curve_t *c, int32_t f1, int32_t f2);
/* Over points [0, end) of the raw record (c->toe is not used); the windows
 * span 1/MOD_AUTO_DIVISIONS of the rise, at most max_width_nm (so a short
 * linear start of a long test is not averaged away). */
mod_result_t mod_auto_segment(const mod_curve_t *c, uint16_t end, int32_t max_width_nm);

/* The auto segment a bounded step at a time (the analysis spreads it over
 * the ticks after the break, analysis.h): the same computation as
 * mod_auto_segment, which is mod_auto_begin and one unbounded step. A unit of
 * work is about one line evaluation (one neighbour of the straight run looked
 * at) or one point of a least-squares pass: 16 points of the extent's
 * prescan are one, a window position two, a refit four (modulus.c). */
typedef struct {
    uint16_t end;
    int32_t max_width_nm;
    uint8_t phase;
    union { /* what each phase keeps, in the same bytes (8 KiB of RAM on the board) */
        struct {
            int32_t x_min, x_max, f_min, f_max; /* the prescan: the extent of [0, end) */
        };
        struct {
            fit_sums_t s1, s2;         /* the windows: the window's halves */
        };
        fit_sums_t run;                /* the growth: the straight run's sums */
    };
    int64_t width;
    fit_frame_t fr;
    fit_sums_t best;                   /* the steepest straight window */
    uint16_t a, m, b, best_a, best_b;  /* a: the prescan's cursor, then the window's start */
    bool found, few;
    fit_line_t line;                   /* the straight run: its line, points [lo, hi) */
    uint16_t lo, hi, lo0, hi0;
    uint8_t round;
    bool below_done;                   /* this round has grown the run downwards as far as it goes */
    mod_result_t result;               /* when done */
} mod_auto_t;

void mod_auto_begin(mod_auto_t *j, uint16_t end, int32_t max_width_nm);
/* At most *budget units of work (taken off it); true once j->result holds
 * the auto segment. The curve and its record must not change meanwhile. */
bool mod_auto_step(mod_auto_t *j, const mod_curve_t *c, uint32_t *budget);

/* Where the curve, from extension from_nm on, first falls below the line moved
 * offset_nm to the right (the offset yield); false when it never does. */
bool mod_offset_crossing(const mod_curve_t *c, const fit_line_t *l, int32_t offset_nm, int32_t from_nm,
                         int32_t *x_nm, int32_t *f);

/* Regression and force window a bounded step at a time, as mod_auto_t: one
 * point of the force window's first rise or of either least-squares pass is
 * a unit, the regression's check of its window's ends two, the fit four. */
typedef struct {
    uint8_t phase;
    int32_t x_lo, x_hi, f_lo, f_hi; /* the window */
    uint16_t i, to;                 /* the pass's cursor over points [0, to) */
    int32_t f_max;
    fit_frame_t fr;
    fit_sums_t s;
    mod_result_t result;            /* when done */
} mod_fit_t;

void mod_regression_begin(mod_fit_t *j, int32_t x1_nm, int32_t x2_nm);
void mod_force_window_begin(mod_fit_t *j, int32_t f1, int32_t f2);
bool mod_fit_step(mod_fit_t *j, const mod_curve_t *c, uint32_t *budget);

/* The offset crossing a bounded step at a time: a unit is one point. */
typedef struct {
    fit_line_t o;       /* the offset line */
    int32_t from_nm;
    uint16_t i, prev;
    bool above;
    int64_t g_prev;
    bool done, found;   /* found: the crossing is x_nm, f */
    int32_t x_nm, f;
} mod_offset_t;

void mod_offset_begin(mod_offset_t *j, const fit_line_t *l, int32_t offset_nm, int32_t from_nm);
bool mod_offset_step(mod_offset_t *j, const mod_curve_t *c, uint32_t *budget);

#endif /* MODULUS_H */
