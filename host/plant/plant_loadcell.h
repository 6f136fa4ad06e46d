/* plant_loadcell.h - the strain-gauge load cell and the ADC that reads it.
 *
 * Bridge:  v_bridge = F / capacity * sensitivity * excitation + offset + noise
 * ADC:     counts = round(gain * v_bridge / vref * 2^(bits-1)), held at the rails
 *          -2^(bits-1) and 2^(bits-1) - 1.
 * The noise is input-referred (at the bridge, before the gain) and Gaussian,
 * from the plant's seeded generator, one draw per sample. */
#ifndef PLANT_LOADCELL_H
#define PLANT_LOADCELL_H

#include <stdbool.h>         /* bool */
#include <stdint.h>          /* int32_t */
#include "lib/rng.h" /* rng_t */

typedef struct {
    double capacity_n;             /* rated force, > 0 */
    double sensitivity_v_per_v;    /* bridge output at capacity per volt excitation */
    double excitation_v;
    double offset_v;               /* bridge output at zero force */
    double gain;                   /* programmable gain amplifier */
    double vref_v;                 /* full scale is +/- vref at the ADC input */
    int bits;                      /* 8..24 (the SENSOR frame carries 24) */
    double noise_rms_v;            /* input-referred, >= 0 */
} plant_loadcell_config_t;

typedef struct {
    plant_loadcell_config_t cfg;
    rng_t rng;
} plant_loadcell_t;

typedef struct {
    int32_t counts;
    bool saturated; /* at or beyond a rail */
} plant_adc_sample_t;

void plant_loadcell_init(plant_loadcell_t *lc, const plant_loadcell_config_t *cfg, uint64_t seed);

/* The bridge output (V) for a force, without noise. */
double plant_loadcell_bridge_v(const plant_loadcell_config_t *cfg, double force_n);

/* The ADC reading of a bridge voltage: deterministic, no noise added. */
plant_adc_sample_t plant_loadcell_convert(const plant_loadcell_config_t *cfg, double bridge_v);

/* One sample of the force: bridge, one noise draw, ADC. */
plant_adc_sample_t plant_loadcell_sample(plant_loadcell_t *lc, double force_n);

/* Force per count (N), i.e. the resolution, and counts per input-referred volt. */
double plant_loadcell_n_per_count(const plant_loadcell_config_t *cfg);
double plant_loadcell_counts_per_v(const plant_loadcell_config_t *cfg);

#endif /* PLANT_LOADCELL_H */
