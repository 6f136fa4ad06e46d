/* plant.c - the virtual testing machine: configuration, one step, sensors (see plant.h). */
#include "plant.h"
#include <math.h>          /* isfinite, llround */
#include <stdio.h>         /* snprintf */
#include "hal/hal.h"       /* HAL_IN_* */

/* ---- configuration ---------------------------------------------------------- */

/* A host parameter, refused outside its table range (or not a number). */
static int hp_get(const hparams_t *hp, hparam_id_t id, double *out, char *err, size_t err_len)
{
    const hparam_desc_t *d = &hparam_table[id];
    double v = hp->v[id];
    if (!(v >= d->min && v <= d->max)) {
        snprintf(err, err_len, "%s = %g %s is outside its range %g .. %g", d->key, v, d->unit,
                 d->min, d->max);
        return -1;
    }
    *out = v;
    return 0;
}

/* A controller value of a shared key, refused outside its table range. */
static int fw_get(const int32_t fw_values[PARAM_COUNT], param_id_t id, int32_t *out, char *err,
                  size_t err_len)
{
    const param_desc_t *d = &param_table[id];
    int32_t v = fw_values[id];
    if (v < d->min || v > d->max) {
        snprintf(err, err_len, "%s: stored value %ld is outside its range %ld .. %ld", d->key,
                 (long)v, (long)d->min, (long)d->max);
        return -1;
    }
    *out = v;
    return 0;
}

int plant_config_from_params(plant_config_t *cfg, const hparams_t *hp,
                             const int32_t fw_values[PARAM_COUNT], char *err, size_t err_len)
{
    static const hparam_id_t used[] = {
        HPARAM_GRIP_TOE_MM, HPARAM_GRIP_SEAT_FORCE_N, HPARAM_FRAME_STIFFNESS_N_PER_MM,
        HPARAM_DRIVE_TIME_CONSTANT_MS, HPARAM_DRIVE_MAX_SPEED_MM_PER_MIN, HPARAM_DRIVE_BRAKE_MS,
        HPARAM_DRIVE_WATCHDOG_MS, HPARAM_LIMIT_LOWER_MM, HPARAM_LIMIT_UPPER_MM,
        HPARAM_LOAD_CELL_SENSITIVITY_MV_PER_V, HPARAM_EXCITATION_V, HPARAM_ADC_GAIN,
        HPARAM_ADC_VREF_V, HPARAM_ADC_BITS, HPARAM_ADC_NOISE_UV, HPARAM_ADC_OFFSET_UV,
        HPARAM_FAULT_ESTOP_AT_S, HPARAM_FAULT_JAM_AT_S, HPARAM_FAULT_DRIVE_AT_S,
        HPARAM_FAULT_FORCE_SPIKE_AT_S, HPARAM_FAULT_FORCE_SPIKE_MS, HPARAM_FAULT_FORCE_SPIKE_PCT,
        HPARAM_FAULT_ADC_SATURATE_AT_S, HPARAM_FAULT_ADC_OPEN_AT_S, HPARAM_FAULT_ENCODER_STUCK_AT_S,
    };
    double v[HPARAM_COUNT] = { 0 };
    for (size_t i = 0; i < sizeof used / sizeof used[0]; i++)
        if (hp_get(hp, used[i], &v[used[i]], err, err_len) != 0)
            return -1;
    int32_t capacity_n, lead_nm, cpr;
    if (fw_get(fw_values, PARAM_CAPACITY_N, &capacity_n, err, err_len) != 0 ||
        fw_get(fw_values, PARAM_LEAD_NM, &lead_nm, err, err_len) != 0 ||
        fw_get(fw_values, PARAM_ENCODER_COUNTS_PER_REV, &cpr, err, err_len) != 0)
        return -1;
    if (v[HPARAM_ADC_BITS] != (double)(int)v[HPARAM_ADC_BITS]) {
        snprintf(err, err_len, "adc_bits = %g must be a whole number", v[HPARAM_ADC_BITS]);
        return -1;
    }
    *cfg = (plant_config_t){
        .drive = {
            .time_constant_s = v[HPARAM_DRIVE_TIME_CONSTANT_MS] * 1e-3,
            .max_speed_m_per_s = v[HPARAM_DRIVE_MAX_SPEED_MM_PER_MIN] * 1e-3 / 60.0,
            .brake_s = v[HPARAM_DRIVE_BRAKE_MS] * 1e-3,
            .watchdog_s = v[HPARAM_DRIVE_WATCHDOG_MS] * 1e-3,
        },
        .lead_m = lead_nm * 1e-9,
        .encoder_counts_per_rev = cpr,
        .chain = {
            .frame_stiffness_n_per_m = v[HPARAM_FRAME_STIFFNESS_N_PER_MM] * 1e3,
            .toe_m = v[HPARAM_GRIP_TOE_MM] * 1e-3,
            .seat_force_n = v[HPARAM_GRIP_SEAT_FORCE_N],
        },
        .loadcell = {
            .capacity_n = (double)capacity_n,
            .sensitivity_v_per_v = v[HPARAM_LOAD_CELL_SENSITIVITY_MV_PER_V] * 1e-3,
            .excitation_v = v[HPARAM_EXCITATION_V],
            .offset_v = v[HPARAM_ADC_OFFSET_UV] * 1e-6,
            .gain = v[HPARAM_ADC_GAIN],
            .vref_v = v[HPARAM_ADC_VREF_V],
            .bits = (int)v[HPARAM_ADC_BITS],
            .noise_rms_v = v[HPARAM_ADC_NOISE_UV] * 1e-6,
        },
        .limit_lower_m = v[HPARAM_LIMIT_LOWER_MM] * 1e-3,
        .limit_upper_m = v[HPARAM_LIMIT_UPPER_MM] * 1e-3,
        .estop_at_s = v[HPARAM_FAULT_ESTOP_AT_S],
        .jam_at_s = v[HPARAM_FAULT_JAM_AT_S],
        .drive_fault_at_s = v[HPARAM_FAULT_DRIVE_AT_S],
        .force_spike_at_s = v[HPARAM_FAULT_FORCE_SPIKE_AT_S],
        .force_spike_s = v[HPARAM_FAULT_FORCE_SPIKE_MS] * 1e-3,
        .force_spike_n = v[HPARAM_FAULT_FORCE_SPIKE_PCT] * 1e-2 * (double)capacity_n,
        .adc_saturate_at_s = v[HPARAM_FAULT_ADC_SATURATE_AT_S],
        .adc_open_at_s = v[HPARAM_FAULT_ADC_OPEN_AT_S],
        .encoder_stuck_at_s = v[HPARAM_FAULT_ENCODER_STUCK_AT_S],
        .seed = PLANT_DEFAULT_SEED,
    };
    return plant_config_check(cfg, err, err_len);
}

int plant_config_check(const plant_config_t *c, char *err, size_t err_len)
{
    const struct { const char *what; double v; } positive[] = {
        { "drive time constant", c->drive.time_constant_s },
        { "drive top speed", c->drive.max_speed_m_per_s },
        { "drive brake time", c->drive.brake_s },
        { "drive watchdog time", c->drive.watchdog_s },
        { "leadscrew lead", c->lead_m },
        { "frame stiffness", c->chain.frame_stiffness_n_per_m },
        { "grip seat force", c->chain.seat_force_n },
        { "load-cell capacity", c->loadcell.capacity_n },
        { "load-cell sensitivity", c->loadcell.sensitivity_v_per_v },
        { "bridge excitation", c->loadcell.excitation_v },
        { "ADC gain", c->loadcell.gain },
        { "ADC reference", c->loadcell.vref_v },
        { "force spike duration", c->force_spike_s },
    };
    for (size_t i = 0; i < sizeof positive / sizeof positive[0]; i++) {
        if (!(positive[i].v > 0.0) || !isfinite(positive[i].v)) {
            snprintf(err, err_len, "plant: %s must be a positive number (got %g)",
                     positive[i].what, positive[i].v);
            return -1;
        }
    }
    const struct { const char *what; double v; } finite[] = {
        { "grip toe", c->chain.toe_m }, { "ADC noise", c->loadcell.noise_rms_v },
        { "bridge offset", c->loadcell.offset_v }, { "lower limit switch", c->limit_lower_m },
        { "upper limit switch", c->limit_upper_m }, { "E-stop time", c->estop_at_s },
        { "jam time", c->jam_at_s }, { "drive fault time", c->drive_fault_at_s },
        { "force spike time", c->force_spike_at_s }, { "force spike", c->force_spike_n },
        { "ADC saturation time", c->adc_saturate_at_s }, { "open bridge time", c->adc_open_at_s },
        { "encoder stuck time", c->encoder_stuck_at_s },
    };
    for (size_t i = 0; i < sizeof finite / sizeof finite[0]; i++) {
        if (!isfinite(finite[i].v)) {
            snprintf(err, err_len, "plant: %s must be a finite number", finite[i].what);
            return -1;
        }
    }
    if (c->chain.toe_m < 0.0 || c->loadcell.noise_rms_v < 0.0) {
        snprintf(err, err_len, "plant: grip toe and ADC noise may not be negative");
        return -1;
    }
    if (c->encoder_counts_per_rev <= 0) {
        snprintf(err, err_len, "plant: encoder counts per revolution must be positive (got %ld)",
                 (long)c->encoder_counts_per_rev);
        return -1;
    }
    if (c->loadcell.bits < 8 || c->loadcell.bits > 24) {
        snprintf(err, err_len, "plant: ADC bits must be 8 .. 24, the SENSOR frame's width (got %d)",
                 c->loadcell.bits);
        return -1;
    }
    if (!(c->limit_lower_m < c->limit_upper_m)) {
        snprintf(err, err_len, "plant: lower limit switch (%g mm) must be below the upper one (%g mm)",
                 c->limit_lower_m * 1e3, c->limit_upper_m * 1e3);
        return -1;
    }
    /* Times become int64 nanoseconds: keep them where that is exact enough. */
    const double times[] = { c->estop_at_s, c->jam_at_s, c->drive_fault_at_s, c->force_spike_at_s,
                             c->force_spike_s, c->adc_saturate_at_s, c->adc_open_at_s,
                             c->encoder_stuck_at_s };
    for (size_t i = 0; i < sizeof times / sizeof times[0]; i++) {
        if (times[i] > 1e9) {
            snprintf(err, err_len, "plant: fault time %g s is beyond 1e9 s", times[i]);
            return -1;
        }
    }
    return 0;
}

/* ---- running ------------------------------------------------------------------ */

static int64_t at_ns(double at_s)
{
    return at_s < 0.0 ? INT64_MAX : (int64_t)llround(at_s * 1e9);
}

/* The switches and the drive's fault output, as HAL_IN_* bits. */
static uint8_t inputs_of(const plant_t *p)
{
    uint8_t in = 0;
    if (p->truth.position_m <= p->cfg.limit_lower_m)
        in |= HAL_IN_LIMIT_LOWER;
    if (p->truth.position_m >= p->cfg.limit_upper_m)
        in |= HAL_IN_LIMIT_UPPER;
    if (p->truth.estop)
        in |= HAL_IN_ESTOP;
    if (p->truth.drive_fault || p->truth.watchdog_fault)
        in |= HAL_IN_DRIVE_FAULT;
    return in;
}

/* End of a step (or power-on): read every sensor, with the faults in force now. */
static void sample(plant_t *p)
{
    plant_truth_t *t = &p->truth;
    int64_t now = p->time_ns;
    t->estop = now >= p->estop_at_ns;
    t->drive_fault = now >= p->drive_fault_at_ns;
    t->force_spike = now >= p->spike_at_ns && now < p->spike_end_ns;
    t->measured_force_n = t->force_n + (t->force_spike ? p->cfg.force_spike_n : 0.0);
    plant_adc_sample_t adc = plant_loadcell_sample(&p->loadcell, t->measured_force_n);
    /* An amplifier in saturation reads its positive rail; an open bridge, its
     * negative one (the ADC's burn-out current sources pull an open input
     * there, so that a broken wire cannot read as a plausible force). */
    const int32_t rail = (int32_t)((1L << (p->cfg.loadcell.bits - 1)) - 1);
    t->adc_fault = now >= p->adc_saturate_at_ns || now >= p->adc_open_at_ns;
    if (now >= p->adc_open_at_ns)
        adc = (plant_adc_sample_t){ .counts = -rail - 1, .saturated = true };
    else if (now >= p->adc_saturate_at_ns)
        adc = (plant_adc_sample_t){ .counts = rail, .saturated = true };
    t->adc_saturated = adc.saturated;
    p->sensors.adc_counts = adc.counts;
    int32_t counts = plant_encoder_counts(t->position_m, p->cfg.lead_m, p->cfg.encoder_counts_per_rev);
    if (now >= p->encoder_stuck_at_ns && !t->encoder_stuck)
        p->encoder_stuck_counts = counts; /* the count it shows from now on */
    t->encoder_stuck = now >= p->encoder_stuck_at_ns;
    p->sensors.encoder_counts = t->encoder_stuck ? p->encoder_stuck_counts : counts;
    p->sensors.inputs = inputs_of(p);
}

void plant_init(plant_t *p, const plant_config_t *cfg, specimen_t *specimen)
{
    *p = (plant_t){ .cfg = *cfg, .specimen = specimen };
    plant_drive_init(&p->drive, &cfg->drive);
    plant_loadcell_init(&p->loadcell, &cfg->loadcell, cfg->seed);
    p->estop_at_ns = at_ns(cfg->estop_at_s);
    p->jam_at_ns = at_ns(cfg->jam_at_s);
    p->drive_fault_at_ns = at_ns(cfg->drive_fault_at_s);
    p->spike_at_ns = at_ns(cfg->force_spike_at_s);
    p->spike_end_ns = cfg->force_spike_at_s < 0.0 ? INT64_MAX
                                                  : p->spike_at_ns + at_ns(cfg->force_spike_s);
    p->adc_saturate_at_ns = at_ns(cfg->adc_saturate_at_s);
    p->adc_open_at_ns = at_ns(cfg->adc_open_at_s);
    p->encoder_stuck_at_ns = at_ns(cfg->encoder_stuck_at_s);
    p->truth.fracture_time_s = -1.0;
    sample(p);
}

void plant_command(plant_t *p, double velocity_m_per_s, bool enable)
{
    plant_drive_command(&p->drive, velocity_m_per_s, enable);
}

void plant_step(plant_t *p, double dt_s)
{
    plant_truth_t *t = &p->truth;
    int64_t t0 = p->time_ns;
    /* Faults whose time has come are in force for this whole step. */
    t->jammed = t0 >= p->jam_at_ns;
    plant_drive_inputs_t in = {
        .jammed = t->jammed,
        .power_off = t0 >= p->estop_at_ns || t0 >= p->drive_fault_at_ns,
    };
    t->drive_enabled = plant_drive_step(&p->drive, dt_s, &in);
    t->watchdog_fault = p->drive.watchdog_fault;
    t->position_m = p->drive.position_m;
    t->velocity_m_per_s = p->drive.velocity_m_per_s;

    if (p->specimen != NULL) {
        /* Solve the chain with the specimen linearised about its last state,
         * then step the specimen once with the elongation found. */
        plant_chain_specimen_t last = {
            .elongation_m = t->elongation_m,
            .force_n = t->force_n,
            .stiffness_n_per_m = p->specimen->ops->stiffness(p->specimen),
        };
        plant_chain_solution_t sol = plant_chain_solve(&p->cfg.chain, t->position_m, &last);
        t->elongation_m = sol.elongation_m;
        t->slip_m = sol.slip_m;
        t->chain_iterations = sol.iterations;
        t->force_n = p->specimen->ops->step(p->specimen, sol.elongation_m, dt_s);
    } else {
        /* Empty grips: nothing carries force, the grips just move apart. */
        t->elongation_m = t->position_m;
        t->slip_m = 0.0;
        t->chain_iterations = 0;
        t->force_n = 0.0;
    }

    p->time_ns = t0 + llround(dt_s * 1e9);
    t->time_s = (double)p->time_ns * 1e-9;
    if (t->fracture_time_s < 0.0 && p->specimen != NULL && p->specimen->ops->broken(p->specimen))
        t->fracture_time_s = t->time_s;
    sample(p);
}

const plant_sensors_t *plant_sensors(const plant_t *p)
{
    return &p->sensors;
}

const plant_truth_t *plant_truth(const plant_t *p)
{
    return &p->truth;
}
