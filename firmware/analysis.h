/* analysis.h - the test's results (ISO 527 / ASTM D638), from the samples of the pull, in bounded memory.
 *
 * analysis_begin() at the end of the preload, analysis_sample() once per tick
 * of the pull, analysis_finish() at the break (docs/analysis.md has the whole
 * story, with the standards' clauses and the figures).
 *
 * Per tick (analysis_sample, about 140 host instructions): the peak (largest
 * filtered force), a 16-sample history, the fall in progress (where the break
 * point is when the break is seen), the yield search
 * (first local maximum of the filtered force followed by a dip of
 * YIELD_DIP_PCT_X100 of it and of ten times its noise, armed above
 * BREAK_ACTIVATION_MN) and the
 * decimated record (record.h: 256 points, 2 KiB, any length of test; the
 * sample leaving the history goes into it, so it holds a sample after the
 * break point only when the fall took longer than the history, and those
 * points are left off the curve at the break).
 *
 * At the break (analysis_finish, bounded by the record's 256 points; the
 * controller spreads it over the ticks after the break, analysis_finish_step,
 * a bounded amount of work a tick), in this order:
 *  1. the break point, the last sample the specimen carried whole: the sample
 *     before the fall in progress (readings in a row in which the filtered
 *     force fell by more than 4 sigma of its reading-to-reading noise, however
 *     many: a fracture may take tens of readings); where none is in progress
 *     (a slow decline), the sample before the largest one-reading fall of the
 *     raw force in the history. The history up to it goes into the record;
 *     record points holding later samples (a fall longer than the history)
 *     are left off the curve every method reads;
 *  2. the auto segment (modulus.h) up to the peak (or the local-maximum
 *     yield); its line extended to zero force is the toe offset (ASTM D638
 *     X1). A toe is detected when that straight run starts after the strain
 *     window's lower end (chord and regression would read the toe) and the
 *     toe offset is positive (the curve reached the preload before its
 *     linear part would: slack the preload did not take up); TOE on the toe
 *     offset says so. With TOE_COMPENSATION 1, or 2 (the default) and a toe
 *     detected, the strains are measured from the toe offset and the curve
 *     below the segment is replaced by that line;
 *  3. chord and regression between MODULUS_STRAIN_LO/HI_PPM of strain (from
 *     the zero), the force window between MODULUS_FORCE_LO/HI_MN;
 *     MODULUS_METHOD picks the one reported as the modulus;
 *  4. yield: the local maximum if its dip came before the break point, else
 *     the 0.2 % offset (YIELD_OFFSET_PPM) of the modulus line, where the
 *     curve first falls below it;
 *  5. strain (ppm of GAUGE_LENGTH_UM) and elongation at yield, at the peak
 *     and at break, from the zero.
 * Units: tensile strength and yield stress = force / (NECK_WIDTH_UM *
 * THICKNESS_UM), mN / um^2 = 10^9 Pa; modulus in kPa (fit.h).
 *
 * Quality: VALID on every result that stands; BELOW_RANGE on a force result
 * below VERIFIED_MIN_PCT_X100 of the capacity (ISO 7500-1 verifies a force
 * system only above a lower limit), and on a modulus whose window starts
 * there; CROSSHEAD on strain, elongation and modulus (grip travel, not an
 * extensometer), COMPLIANCE with it when FRAME_COMPLIANCE is subtracted; TOE
 * on what is measured from the compensated zero, and on the toe offset when a
 * toe was detected (compensated or not); FEW_POINTS (not valid) on a
 * method whose window held fewer than MOD_MIN_POINTS record points. */
#ifndef ANALYSIS_H
#define ANALYSIS_H

#include <stdbool.h>     /* bool */
#include <stdint.h>      /* int32_t, uint8_t, uint32_t */
#include "fit.h"         /* fit_line_t */
#include "modulus.h"     /* mod_result_t */
#include "proto/proto.h" /* PROTO_RES_COUNT */
#include "record.h"      /* rec_t */

#define ANALYSIS_HISTORY 16 /* samples kept to find the break point; a power of two */
#define ANALYSIS_HEAD_EXTRA_PPM 10000 /* the record's head: the modulus window's top + 1 % strain */
#define ANALYSIS_YIELD_NOISE_FACTOR 2  /* a yield dip is at least 2 mean |2nd differences| (11 sigma filtered) */
#define ANALYSIS_NOISE_SAMPLES_MAX (1U << 24) /* the noise estimate stops growing here (sums < 2^58) */
#define ANALYSIS_BAND_SIGMAS 4 /* a point within 4 sigma of its noise is on a straight run */
#define ANALYSIS_FALL_MIN_MN 1 /* a falling reading falls by more than this (the filtered force's rounding) */

/* MODULUS_METHOD: which method the MODULUS result reports */
typedef enum {
    ANALYSIS_MODULUS_CHORD = 1,
    ANALYSIS_MODULUS_REGRESSION = 2,
    ANALYSIS_MODULUS_AUTO_SEGMENT = 3,
    ANALYSIS_MODULUS_FORCE_WINDOW = 4,
} analysis_modulus_method_t;

/* TOE_COMPENSATION: when the strains count from the toe-compensated zero */
typedef enum {
    ANALYSIS_TOE_OFF = 0,      /* never: from the end of the preload (ISO 527) */
    ANALYSIS_TOE_ALWAYS = 1,   /* always (ASTM D638 X1) */
    ANALYSIS_TOE_DETECTED = 2, /* where a toe is detected: the straight run starts after the strain window's
                                  lower end, and its line meets zero force after the preload's end */
} analysis_toe_t;

/* The test method's consistency, checked when a test starts. */
typedef enum {
    ANALYSIS_CFG_OK = 0,
    ANALYSIS_CFG_STRAIN_WINDOW = 1, /* modulus strain window: lower >= upper */
    ANALYSIS_CFG_FORCE_WINDOW = 2,  /* modulus force window: lower >= upper */
    ANALYSIS_CFG_METHOD = 3,        /* no such modulus method */
} analysis_cfg_status_t;

typedef struct {
    int32_t neck_width_um;
    int32_t thickness_um;
    int32_t gauge_length_um;
    int32_t capacity_N;
    int32_t verified_min_pct_x100;
    int32_t compliance_nm_per_kN; /* > 0: the extension has the frame's deflection taken off */
    int32_t activation_mN;        /* the yield search is armed above this filtered force */
    uint8_t modulus_method;       /* analysis_modulus_method_t */
    int32_t strain_lo_ppm, strain_hi_ppm;
    int32_t force_lo_mN, force_hi_mN;
    uint8_t toe_compensation;     /* analysis_toe_t */
    int32_t yield_dip_pct_x100;
    int32_t yield_offset_ppm;
} analysis_cfg_t;

typedef struct {
    uint32_t tick;
    int32_t force_mN;      /* tared, unfiltered */
    int32_t force_filt_mN; /* tared, filtered */
    int32_t position_nm;
    int32_t extension_nm;
} analysis_sample_t;

typedef struct {
    int32_t value;   /* in the index's unit (proto.h) */
    uint8_t method;  /* proto_method_t */
    uint8_t quality; /* PROTO_QUALITY_* */
} analysis_result_t;

/* The end-of-test job's state (analysis.c): the steps of analysis_finish,
 * a bounded amount at a time. */
typedef struct {
    uint8_t phase;             /* 0: none runs */
    uint8_t break_method;
    uint32_t bi;               /* the break point: its running index ... */
    analysis_sample_t br;      /* ... and the sample */
    bool local_yield;
    mod_curve_t curve;         /* its rec is pointed at the analysis's own at every step */
    uint8_t xq, zq;            /* quality of what is from crosshead travel, and from the zero */
    uint8_t sel_index;         /* the MODULUS_METHOD's result index */
    union {                    /* the method running now */
        mod_auto_t seg;
        mod_fit_t fit;
        mod_offset_t off;
    } m;
} analysis_job_t;

/* Units of work of the end-of-test job per tick (modulus.h: a unit is about
 * one line evaluation or one point of a least-squares pass, some 300-600
 * instructions on a Cortex-M3; a step between the methods takes a tick of its
 * own). The job then takes about 135 ticks of the default elastic test. */
#define ANALYSIS_JOB_UNITS_PER_TICK 8U

typedef struct {
    analysis_cfg_t cfg;
    bool running;
    bool final;                /* results hold a finished test (set when the job has finished) */
    analysis_job_t job;        /* the results of the break being computed */
    uint32_t start_tick;
    uint32_t samples;
    analysis_sample_t peak;    /* the sample of the largest filtered force */
    analysis_sample_t hist[ANALYSIS_HISTORY];
    uint32_t hist_next;        /* index of the next slot, wrapping modulo 2^32 */
    rec_t rec;                 /* the curve, decimated */
    /* yield search: the running maximum of the filtered force since armed */
    bool yield_armed;
    bool yield_found;          /* a dip of YIELD_DIP followed the maximum */
    int32_t ymax_mN;           /* the maximum (filtered) ... */
    int32_t ymax_ext_nm;       /* ... the extension of the same instant (the filter's delay taken off) */
    uint32_t ymax_tick;
    uint32_t yield_tick;       /* the sample that completed the dip */
    int64_t noise_sum_mN;      /* sum of |second difference| of the raw force ... */
    uint32_t noise_n;          /* ... over this many samples */
    /* the fall in progress: readings in a row in which the filtered force fell
     * by more than its noise (analysis.c, fall_track) */
    bool falling;
    uint32_t fall_index;       /* the sample before its first reading: its index (= its record sample) ... */
    analysis_sample_t fall_from; /* ... and the sample */
    /* what analysis_finish found (for the tests and the view) */
    uint32_t break_tick;
    bool toe_detected;         /* the toe reaches into the modulus strain window (ANALYSIS_TOE_DETECTED) */
    int32_t zero_nm;           /* strains are measured from here: 0 or the toe offset */
    mod_result_t auto_seg, chord, regression, force_window;
    analysis_result_t res[PROTO_RES_COUNT];
} analysis_t;

void analysis_init(analysis_t *a, const analysis_cfg_t *cfg);
void analysis_configure(analysis_t *a, const analysis_cfg_t *cfg);
/* A new test: forget the last results. */
void analysis_begin(analysis_t *a, uint32_t tick);
/* One sample of the pull; bounded work (see above). */
void analysis_sample(analysis_t *a, const analysis_sample_t *s);
/* The test ended without a break (stop, fault): no results from it. */
void analysis_abort(analysis_t *a);
/* The break: compute the result set at once. break_method: PROTO_METHOD_BREAK_*.
 * analysis_finish_begin and analysis_finish_step until it returns true. */
void analysis_finish(analysis_t *a, uint8_t break_method);
/* The same spread over ticks (the controller's, after the break): begin
 * forgets the last results and starts the job; each step does at most about
 * budget units of work (ANALYSIS_JOB_UNITS_PER_TICK a tick) and returns true
 * in the call that finished it: then, and only then, res holds the whole set
 * and final is set. The results are bit for bit analysis_finish's. */
void analysis_finish_begin(analysis_t *a, uint8_t break_method);
bool analysis_finish_step(analysis_t *a, uint32_t budget);
/* Is the result set of a break being computed? */
bool analysis_finishing(const analysis_t *a);
/* The peak below the verified range? (force mN against the configuration) */
bool analysis_below_range(const analysis_cfg_t *cfg, int32_t force_mN);
/* Cross-parameter checks of the test method (the table checks each range). */
analysis_cfg_status_t analysis_window_check(int32_t strain_lo_ppm, int32_t strain_hi_ppm, int32_t force_lo_mN,
                                            int32_t force_hi_mN);
analysis_cfg_status_t analysis_cfg_check(const analysis_cfg_t *cfg);
/* The same configuration, field by field? */
bool analysis_cfg_equal(const analysis_cfg_t *a, const analysis_cfg_t *b);

#endif /* ANALYSIS_H */
