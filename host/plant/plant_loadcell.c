/* plant_loadcell.c - load cell and ADC (see plant_loadcell.h). */
#include "plant_loadcell.h"
#include <math.h> /* isnan, ldexp, round */

void plant_loadcell_init(plant_loadcell_t *lc, const plant_loadcell_config_t *cfg, uint64_t seed)
{
    lc->cfg = *cfg;
    rng_seed(&lc->rng, seed);
}

double plant_loadcell_bridge_v(const plant_loadcell_config_t *cfg, double force_n)
{
    return force_n / cfg->capacity_n * cfg->sensitivity_v_per_v * cfg->excitation_v + cfg->offset_v;
}

double plant_loadcell_counts_per_v(const plant_loadcell_config_t *cfg)
{
    return cfg->gain / cfg->vref_v * ldexp(1.0, cfg->bits - 1);
}

double plant_loadcell_n_per_count(const plant_loadcell_config_t *cfg)
{
    return cfg->capacity_n / (cfg->sensitivity_v_per_v * cfg->excitation_v) /
           plant_loadcell_counts_per_v(cfg);
}

plant_adc_sample_t plant_loadcell_convert(const plant_loadcell_config_t *cfg, double bridge_v)
{
    double full = ldexp(1.0, cfg->bits - 1); /* exact: a power of two */
    /* Clamp before converting: a value beyond the rails (or a NaN from a
     * broken model, sent to the negative rail) must never reach the int cast. */
    double c = round(bridge_v * cfg->gain / cfg->vref_v * full);
    plant_adc_sample_t s = { 0, false };
    if (c >= full - 1.0) {
        s.counts = (int32_t)(full - 1.0);
        s.saturated = true; /* at the rail: the firmware cannot tell more */
    } else if (c <= -full || isnan(c)) {
        s.counts = (int32_t)-full;
        s.saturated = true;
    } else {
        s.counts = (int32_t)c;
    }
    return s;
}

plant_adc_sample_t plant_loadcell_sample(plant_loadcell_t *lc, double force_n)
{
    double v = plant_loadcell_bridge_v(&lc->cfg, force_n);
    if (lc->cfg.noise_rms_v > 0.0)
        v += lc->cfg.noise_rms_v * rng_gaussian(&lc->rng);
    return plant_loadcell_convert(&lc->cfg, v);
}
