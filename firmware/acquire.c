/* acquire.c - calibration, tare, filter, position and extension (see acquire.h). */
#include "acquire.h"
#include "fixed.h" /* fx_div_round_sat, fx_sat_i32 */

static acq_status_t check_cfg(const acq_cfg_t *cfg)
{
    if (cfg->cal_span_counts == cfg->cal_zero_counts)
        return ACQ_E_CAL;
    if (cfg->counts_per_rev <= 0)
        return ACQ_E_ENCODER;
    return ACQ_OK;
}

acq_status_t acq_init(acq_t *a, const acq_cfg_t *cfg)
{
    *a = (acq_t){ 0 };
    return acq_configure(a, cfg);
}

acq_status_t acq_configure(acq_t *a, const acq_cfg_t *cfg)
{
    a->cfg = *cfg;
    acq_status_t st = check_cfg(cfg);
    a->cal_ok = st == ACQ_OK;
    return st;
}

/* (counts - zero) fits 25 bits, span_mN 31: the product is below 2^56. */
int32_t acq_force_mN(const acq_cfg_t *cfg, int32_t adc_counts)
{
    int64_t span = (int64_t)cfg->cal_span_counts - cfg->cal_zero_counts;
    if (span == 0)
        return 0;
    return fx_div_round_sat(((int64_t)adc_counts - cfg->cal_zero_counts) * cfg->cal_span_mN, span);
}

/* |counts| < 2^31 and lead <= 10^8 < 2^27: the product is below 2^58. */
int32_t acq_position_nm(const acq_cfg_t *cfg, int32_t encoder_counts)
{
    if (cfg->counts_per_rev <= 0)
        return 0;
    return fx_div_round_sat((int64_t)encoder_counts * cfg->lead_nm, cfg->counts_per_rev);
}

/* mN * nm/kN = 10^-6 nm; |force| < 2^32 (a difference) and compliance <= 10^9
 * < 2^30 keep the product below 2^62. */
static int32_t compliance_of(const acq_cfg_t *cfg, int64_t force_mN)
{
    return fx_div_round_sat(force_mN * cfg->compliance_nm_per_kN, 1000000);
}

int32_t acq_compliance_nm(const acq_cfg_t *cfg, int32_t force_mN)
{
    return compliance_of(cfg, force_mN);
}

static void filter_push(acq_t *a, int32_t force_mN)
{
    if (a->ring_fill == ACQ_FILTER_LEN)
        a->ring_sum_mN -= a->ring_mN[a->ring_pos];
    else
        a->ring_fill++;
    a->ring_mN[a->ring_pos] = force_mN;
    a->ring_sum_mN += force_mN;
    a->ring_pos = (uint8_t)((a->ring_pos + 1U) % ACQ_FILTER_LEN);
}

bool acq_tick(acq_t *a, const hal_sample_t *s)
{
    a->inputs = s->inputs;
    if (!s->fresh) {
        if (a->stale_ticks < UINT32_MAX)
            a->stale_ticks++;
        return false;
    }
    int32_t position_nm = acq_position_nm(&a->cfg, s->encoder_counts);
    a->position_step_nm = a->seen ? fx_sub_sat(position_nm, a->position_nm) : 0;
    a->position_step_ticks = a->stale_ticks + 1U;
    if (a->seen && fx_abs_sat(a->position_step_nm) <= ACQ_STILL_STEP_NM)
        a->still_samples += a->still_samples < UINT32_MAX;
    else
        a->still_samples = 0;
    /* The counter is 4 bits: (seq - last - 1) mod 16 samples went missing. */
    if (a->seen)
        a->seq_gaps += (uint32_t)((s->seq - a->last_seq - 1U) & 0x0FU);
    a->seen = true;
    a->last_seq = s->seq;
    a->stale_ticks = 0;
    a->samples++;

    a->adc_counts = s->adc_counts;
    a->force_cal_mN = acq_force_mN(&a->cfg, s->adc_counts);
    a->position_nm = position_nm;
    filter_push(a, a->force_cal_mN);

    if (a->tare_active) {
        a->tare_sum_mN += a->force_cal_mN;
        if (++a->tare_count >= a->cfg.tare_samples) {
            a->tare_mN = fx_div_round_sat(a->tare_sum_mN, (int64_t)a->tare_count);
            a->tare_active = false;
            a->tared = true;
        }
    }

    a->force_mN = fx_sub_sat(a->force_cal_mN, a->tare_mN);
    a->force_filt_mN = fx_sub_sat(fx_div_round_sat(a->ring_sum_mN, a->ring_fill), a->tare_mN);
    if (a->ext_zeroed) {
        int64_t travel_nm = (int64_t)a->position_nm - a->ext_zero_pos_nm;
        int64_t dforce_mN = (int64_t)a->force_mN - a->ext_zero_force_mN;
        a->extension_nm = fx_sat_i32(travel_nm - compliance_of(&a->cfg, dforce_mN));
    }
    return true;
}

void acq_tare_begin(acq_t *a)
{
    a->tare_active = true;
    a->tare_count = 0;
    a->tare_sum_mN = 0;
    if (a->cfg.tare_samples == 0)
        a->cfg.tare_samples = 1;
}

bool acq_tare_done(const acq_t *a)
{
    return !a->tare_active;
}

void acq_zero_extension(acq_t *a)
{
    a->ext_zeroed = true;
    a->ext_zero_pos_nm = a->position_nm;
    a->ext_zero_force_mN = a->force_mN;
    a->extension_nm = 0;
}
