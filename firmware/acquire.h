/* acquire.h - sensor samples to physical values: force, crosshead position, extension.
 *
 * Force: two-point calibration of the load-cell ADC,
 *   force_mN = (counts - CAL_ZERO_COUNTS) * CAL_SPAN_MN / (CAL_SPAN_COUNTS - CAL_ZERO_COUNTS),
 * in int64, rounded to the nearest mN (the default cell is 2.33 mN per count, so
 * the rounding is far below one count). The tare is the mean calibrated force
 * over TARE_MS samples, subtracted from what is reported.
 *
 * Filter (for the peak and the break detection only; telemetry and the safety
 * checks use the unfiltered force): an 8-sample moving average. The plant's
 * noise is ~20 mN rms on the 10 kN cell; the average cuts it to ~7 mN rms, so
 * the largest filtered reading of a test sits a few sigma, ~20 mN, above the
 * true peak (0.2 % of the paper's 10.9 N peak; the 0.5 % budget is 55 mN). Its
 * delay is 3.5 ms, which at the specimen's ~1 N/s rise costs ~4 mN of peak, and
 * its step response is finite: a fracture (a drop of the whole force in a
 * millisecond) moves the filtered force by 1/8 of the drop at the very next
 * reading and has gone through completely 8 readings later, inside the 10 ms
 * that the break detection has. A longer average or a slow IIR would trade that
 * for noise the peak budget does not need.
 *
 * Position: counts * LEAD_NM / ENCODER_COUNTS_PER_REV, int64, rounded (the
 * product is below 2^58 for every allowed parameter).
 * Extension, zeroed by acq_zero_extension() at the end of the preload:
 *   (position - position at zero) - (force - force at zero) * FRAME_COMPLIANCE,
 * the crosshead travel less the frame's own deflection (force in mN times
 * nm/kN, divided by 10^6 and rounded). */
#ifndef ACQUIRE_H
#define ACQUIRE_H

#include <stdbool.h> /* bool */
#include <stdint.h>  /* int32_t, int64_t, uint32_t */
#include "hal/hal.h" /* hal_sample_t */

#define ACQ_FILTER_LEN 8 /* moving-average length, samples (ms) */
#define ACQ_ADC_MAX 8388607    /* signed 24-bit ADC rails */
/* "At rest": ACQ_STILL_SAMPLES fresh samples in a row that moved no more than
 * ACQ_STILL_STEP_NM each (10 ms at 1 kHz; 50 nm a tick is 3 mm/min, below any
 * motion the drive is asked for, above an encoder count's dither). */
#define ACQ_STILL_STEP_NM 50
#define ACQ_STILL_SAMPLES 10U
#define ACQ_AT_REST(a) ((a)->still_samples >= ACQ_STILL_SAMPLES)
#define ACQ_ADC_MIN (-8388608)

typedef enum {
    ACQ_OK = 0,
    ACQ_E_CAL = -1,     /* CAL_SPAN_COUNTS == CAL_ZERO_COUNTS: no force scale */
    ACQ_E_ENCODER = -2, /* counts per revolution <= 0 */
} acq_status_t;

typedef struct {
    int32_t cal_zero_counts;
    int32_t cal_span_counts;
    int32_t cal_span_mN;
    int32_t lead_nm;              /* crosshead travel per encoder revolution */
    int32_t counts_per_rev;
    int32_t compliance_nm_per_kN; /* frame, load cell and grips in series */
    uint32_t tare_samples;        /* samples averaged by a tare (TARE_MS) */
} acq_cfg_t;

typedef struct {
    acq_cfg_t cfg;
    bool cal_ok;
    /* the newest values (held while no fresh sample comes) */
    int32_t adc_counts;
    uint8_t inputs;           /* HAL_IN_* bits of the newest sample */
    int32_t force_cal_mN;     /* calibrated, not tared, not filtered */
    int32_t force_mN;         /* tared, not filtered */
    int32_t force_filt_mN;    /* tared, moving average */
    int32_t position_nm;
    int32_t extension_nm;     /* 0 until zeroed */
    /* moving average of force_cal_mN (so a new tare does not disturb it) */
    int32_t ring_mN[ACQ_FILTER_LEN];
    int64_t ring_sum_mN;
    uint8_t ring_pos, ring_fill;
    /* tare */
    int32_t tare_mN;
    bool tared;
    bool tare_active;
    uint32_t tare_count;
    int64_t tare_sum_mN;
    /* extension zero */
    bool ext_zeroed;
    int32_t ext_zero_pos_nm;
    int32_t ext_zero_force_mN;
    /* sample bookkeeping */
    bool seen;                /* a fresh sample has ever arrived */
    uint8_t last_seq;
    uint32_t stale_ticks;     /* ticks since the last fresh sample (0: fresh now) */
    int32_t position_step_nm; /* the fresh sample's position against the one before (0 for the first) */
    uint32_t still_samples;   /* fresh samples in a row whose step was at most ACQ_STILL_STEP_NM */
    uint32_t position_step_ticks; /* the ticks between those two samples (>= 1) */
    uint32_t samples;         /* fresh samples taken */
    uint32_t seq_gaps;        /* samples missed, from the 4-bit counter */
} acq_t;

/* cfg is copied; an unusable calibration is reported (force then reads 0). */
acq_status_t acq_init(acq_t *a, const acq_cfg_t *cfg);
/* New parameters, keeping tare, zero and filter. */
acq_status_t acq_configure(acq_t *a, const acq_cfg_t *cfg);

/* One tick's sample; returns true when it was fresh (the values moved). */
bool acq_tick(acq_t *a, const hal_sample_t *s);

/* Start averaging the next tare_samples fresh samples; acq_tare_done() says when
 * the new tare is in force. */
void acq_tare_begin(acq_t *a);
bool acq_tare_done(const acq_t *a);

/* Extension := 0 here, now. */
void acq_zero_extension(acq_t *a);

/* The conversions by themselves (exposed for the tests and the view). */
int32_t acq_force_mN(const acq_cfg_t *cfg, int32_t adc_counts);
int32_t acq_position_nm(const acq_cfg_t *cfg, int32_t encoder_counts);
int32_t acq_compliance_nm(const acq_cfg_t *cfg, int32_t force_mN);

#endif /* ACQUIRE_H */
