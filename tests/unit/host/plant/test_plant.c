/* test_plant.c - the whole plant: configuration, sensors, switches, fault injection, determinism. */
#include <setjmp.h>                         /* jmp_buf, for cmocka */
#include <stdarg.h>                         /* va_list, for cmocka */
#include <stddef.h>                         /* size_t, for cmocka */
#include <stdint.h>                         /* int32_t */
#include <cmocka.h>                         /* test runner and asserts */
#include <math.h>                           /* fabs, llround */
#include <stdlib.h>                         /* abs */
#include <string.h>                         /* strstr */
#include "dem_core/dumbbell.h"              /* dumbbell_default */
#include "hal/hal.h"                        /* HAL_IN_* */
#include "host/plant/plant.h"               /* the unit under test */
#include "host/specimen/specimen_elastic.h" /* a specimen to load */
#include "tests/test_util.h"                /* assert_close */

static hparams_t hp;
static int32_t fw[PARAM_COUNT];

static int setup(void **state)
{
    (void)state;
    hparams_defaults(&hp);
    for (int i = 0; i < PARAM_COUNT; i++)
        fw[i] = param_table[i].def;
    return 0;
}

static void config(plant_config_t *cfg)
{
    char err[200] = "";
    int rc = plant_config_from_params(cfg, &hp, fw, err, sizeof err);
    if (rc != 0)
        print_error("%s\n", err);
    assert_int_equal(rc, 0);
}

/* Step 1 ms at a time, commanding v, until plant time reaches t_s. */
static void run_until(plant_t *p, double t_s, double v, bool enable)
{
    while (plant_truth(p)->time_s < t_s - 1e-9) {
        plant_command(p, v, enable);
        plant_step(p, 1e-3);
    }
}

/* ADC counts of a force by the formula, for a noise-free cell. */
static int32_t counts_of(const plant_config_t *c, double force_n)
{
    const plant_loadcell_config_t *l = &c->loadcell;
    double v = force_n / l->capacity_n * l->sensitivity_v_per_v * l->excitation_v + l->offset_v;
    return (int32_t)llround(v * l->gain / l->vref_v * (double)(1L << (l->bits - 1)));
}

/* The defaults convert to SI as documented. */
static void defaults_convert(void **state)
{
    (void)state;
    plant_config_t c;
    config(&c);
    assert_close(c.drive.time_constant_s, 2e-3, 1e-15);
    assert_close(c.drive.max_speed_m_per_s, 1.0 / 60.0, 1e-15);
    assert_close(c.drive.watchdog_s, 3e-3, 1e-15);
    assert_close(c.lead_m, 5e-3, 1e-15);
    assert_int_equal(c.encoder_counts_per_rev, 1048576);
    assert_close(c.chain.frame_stiffness_n_per_m, 2e7, 1e-6);
    assert_close(c.chain.toe_m, 0.05e-3, 1e-15);
    assert_close(c.loadcell.capacity_n, 10000.0, 0.0);
    assert_close(c.loadcell.sensitivity_v_per_v, 2e-3, 1e-15);
    assert_close(c.loadcell.noise_rms_v, 0.02e-6, 1e-18);
    assert_close(c.limit_lower_m, -25e-3, 1e-15);
    assert_close(c.limit_upper_m, 250e-3, 1e-15);
    assert_close(c.force_spike_n, 16000.0, 1e-9);
    assert_close(c.estop_at_s, -1.0, 0.0);
    assert_true(c.seed == PLANT_DEFAULT_SEED);
}

/* A bad value is refused with its key in the message. */
static void bad_values_are_refused(void **state)
{
    (void)state;
    const struct { hparam_id_t id; double v; const char *word; } bad[] = {
        { HPARAM_FRAME_STIFFNESS_N_PER_MM, 0.0, "frame_stiffness_n_per_mm" },
        { HPARAM_ADC_BITS, 23.5, "adc_bits" },
        { HPARAM_ADC_BITS, 25.0, "adc_bits" },
        { HPARAM_GRIP_SEAT_FORCE_N, NAN, "grip_seat_force_n" },
        { HPARAM_LIMIT_LOWER_MM, 0.0, "limit switch" }, /* with the upper at 0 too, below */
        { HPARAM_DRIVE_WATCHDOG_MS, 0.0, "drive_watchdog_ms" },
        { HPARAM_FAULT_JAM_AT_S, -2.0, "fault_jam_at_s" },
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        hparams_t h = hp;
        h.v[bad[i].id] = bad[i].v;
        if (bad[i].id == HPARAM_LIMIT_LOWER_MM)
            h.v[HPARAM_LIMIT_UPPER_MM] = 0.0;
        plant_config_t c;
        char err[200] = "";
        assert_int_equal(plant_config_from_params(&c, &h, fw, err, sizeof err), -1);
        if (strstr(err, bad[i].word) == NULL)
            print_error("message '%s' lacks '%s'\n", err, bad[i].word);
        assert_non_null(strstr(err, bad[i].word));
    }
    int32_t f[PARAM_COUNT];
    memcpy(f, fw, sizeof f);
    f[PARAM_LEAD_NM] = 0;
    plant_config_t c;
    char err[200] = "";
    assert_int_equal(plant_config_from_params(&c, &hp, f, err, sizeof err), -1);
    assert_non_null(strstr(err, "leadscrew_lead_mm"));
    /* hand-built configurations get the same checks */
    config(&c);
    c.loadcell.bits = 32;
    assert_int_equal(plant_config_check(&c, err, sizeof err), -1);
    assert_non_null(strstr(err, "ADC bits"));
    config(&c);
    c.encoder_counts_per_rev = 0;
    assert_int_equal(plant_config_check(&c, err, sizeof err), -1);
    assert_non_null(strstr(err, "encoder"));
}

/* Power-on: at rest, nothing on the switches, the ADC reads the offset. */
static void power_on_state(void **state)
{
    (void)state;
    plant_config_t c;
    config(&c);
    c.loadcell.noise_rms_v = 0.0;
    plant_t p;
    plant_init(&p, &c, NULL);
    const plant_sensors_t *s = plant_sensors(&p);
    assert_int_equal(s->encoder_counts, 0);
    assert_int_equal(s->inputs, 0);
    assert_int_equal(s->adc_counts, counts_of(&c, 0.0));
    assert_close(plant_truth(&p)->time_s, 0.0, 0.0);
    assert_close(plant_truth(&p)->fracture_time_s, -1.0, 0.0);
}

/* What the sensors say follows from the truth through the sensor models. */
static void sensors_follow_truth(void **state)
{
    (void)state;
    plant_config_t c;
    config(&c);
    c.loadcell.noise_rms_v = 0.0;
    dumbbell_t g = dumbbell_default();
    char err[200];
    specimen_t *sp = specimen_elastic_create(&g, 60e6, 1.09e6, err, sizeof err);
    plant_t p;
    plant_init(&p, &c, sp);
    long double q = (long double)c.lead_m / c.encoder_counts_per_rev;
    for (int i = 0; i < 3000; i++) {
        plant_command(&p, 5e-3 / 60.0, true);
        plant_step(&p, 1e-3);
        const plant_truth_t *t = plant_truth(&p);
        const plant_sensors_t *s = plant_sensors(&p);
        assert_int_equal(s->adc_counts, counts_of(&c, t->force_n));
        long double x = t->position_m;
        assert_true(s->encoder_counts * q <= x + 1e-18L && x < (s->encoder_counts + 1) * q + 1e-18L);
        assert_int_equal(s->inputs, 0);
    }
    /* 3 s at 5 mm/min: 0.25 mm, less the drive's 2 ms lag */
    assert_close(plant_truth(&p)->position_m, 5e-3 / 60.0 * (3.0 - 2e-3), 1e-12);
    sp->ops->destroy(sp);
}

/* Limit switches: active at and beyond their positions, both ways. */
static void limit_switches(void **state)
{
    (void)state;
    plant_config_t c;
    config(&c);
    c.limit_lower_m = -0.1e-3;
    c.limit_upper_m = 0.2e-3;
    plant_t p;
    plant_init(&p, &c, NULL);
    const double v = 10e-3 / 60.0; /* 10 mm/min */
    bool seen_upper = false;
    for (int i = 0; i < 3000; i++) {
        plant_command(&p, v, true);
        plant_step(&p, 1e-3);
        double x = plant_truth(&p)->position_m;
        uint8_t in = plant_sensors(&p)->inputs;
        assert_int_equal((in & HAL_IN_LIMIT_UPPER) != 0, x >= c.limit_upper_m);
        assert_int_equal(in & HAL_IN_LIMIT_LOWER, 0);
        seen_upper |= (in & HAL_IN_LIMIT_UPPER) != 0;
    }
    assert_true(seen_upper); /* the switch only reports: the controller stops */
    bool seen_lower = false;
    for (int i = 0; i < 6000; i++) {
        plant_command(&p, -v, true);
        plant_step(&p, 1e-3);
        double x = plant_truth(&p)->position_m;
        uint8_t in = plant_sensors(&p)->inputs;
        assert_int_equal((in & HAL_IN_LIMIT_LOWER) != 0, x <= c.limit_lower_m);
        seen_lower |= (in & HAL_IN_LIMIT_LOWER) != 0;
    }
    assert_true(seen_lower);
}

/* E-stop at 50 ms: the sample at 50 ms shows it, the step from 50 ms has no
 * drive power, and the crosshead brakes to a standstill. */
static void estop_cuts_drive_power(void **state)
{
    (void)state;
    plant_config_t c;
    config(&c);
    c.estop_at_s = 0.050;
    plant_t p;
    plant_init(&p, &c, NULL);
    run_until(&p, 0.049, 1e-3, true);
    assert_int_equal(plant_sensors(&p)->inputs & HAL_IN_ESTOP, 0);
    run_until(&p, 0.050, 1e-3, true);
    assert_true(plant_truth(&p)->drive_enabled);
    assert_int_equal(plant_sensors(&p)->inputs, HAL_IN_ESTOP);
    run_until(&p, 0.051, 1e-3, true);
    assert_false(plant_truth(&p)->drive_enabled);
    run_until(&p, 0.060, 1e-3, true);
    assert_close(plant_truth(&p)->velocity_m_per_s, 0.0, 0.0);
    assert_int_equal(plant_sensors(&p)->inputs, HAL_IN_ESTOP); /* latched */
}

/* Jam at 100 ms: from the step starting then, the crosshead does not move
 * although the drive is powered and commanded; no fault bit (a stall is for
 * the controller to see). */
static void jam_stalls_the_crosshead(void **state)
{
    (void)state;
    plant_config_t c;
    config(&c);
    c.jam_at_s = 0.100;
    plant_t p;
    plant_init(&p, &c, NULL);
    run_until(&p, 0.100, 1e-3, true);
    double x = plant_truth(&p)->position_m;
    int32_t counts = plant_sensors(&p)->encoder_counts;
    assert_true(x > 0.09e-3);
    run_until(&p, 0.300, 1e-3, true);
    assert_close(plant_truth(&p)->position_m, x, 0.0);
    assert_int_equal(plant_sensors(&p)->encoder_counts, counts);
    assert_true(plant_truth(&p)->drive_enabled);
    assert_true(plant_truth(&p)->jammed);
    assert_int_equal(plant_sensors(&p)->inputs, 0);
}

/* An injected drive fault: the fault bit from its time, no power from then. */
static void drive_fault_injection(void **state)
{
    (void)state;
    plant_config_t c;
    config(&c);
    c.drive_fault_at_s = 0.200;
    plant_t p;
    plant_init(&p, &c, NULL);
    run_until(&p, 0.199, 1e-3, true);
    assert_int_equal(plant_sensors(&p)->inputs, 0);
    run_until(&p, 0.200, 1e-3, true);
    assert_int_equal(plant_sensors(&p)->inputs, HAL_IN_DRIVE_FAULT);
    run_until(&p, 0.201, 1e-3, true);
    assert_false(plant_truth(&p)->drive_enabled);
    /* a fault reset does not clear a hardware fault */
    run_until(&p, 0.210, 0.0, false);
    run_until(&p, 0.220, 1e-3, true);
    assert_false(plant_truth(&p)->drive_enabled);
    assert_int_equal(plant_sensors(&p)->inputs, HAL_IN_DRIVE_FAULT);
}

/* Commands stop: after the watchdog time the drive is off and reports it. */
static void watchdog_shows_as_drive_fault(void **state)
{
    (void)state;
    plant_config_t c;
    config(&c);
    plant_t p;
    plant_init(&p, &c, NULL);
    run_until(&p, 0.050, 1e-3, true);
    for (int i = 1; i <= 3; i++) {
        plant_step(&p, 1e-3); /* no command */
        assert_int_equal((plant_sensors(&p)->inputs & HAL_IN_DRIVE_FAULT) != 0, i == 3);
    }
    assert_false(plant_truth(&p)->drive_enabled);
    assert_true(plant_truth(&p)->watchdog_fault);
    plant_command(&p, 0.0, false); /* fault reset */
    plant_step(&p, 1e-3);
    assert_int_equal(plant_sensors(&p)->inputs, 0);
}

/* Force spike at 300 ms for 20 ms: the load cell reads force + 160 % of the
 * capacity in the samples from 300 ms to 319 ms, the specimen feels nothing. */
static void force_spike_window(void **state)
{
    (void)state;
    plant_config_t c;
    config(&c);
    c.loadcell.noise_rms_v = 0.0;
    c.force_spike_at_s = 0.300;
    plant_t p;
    plant_init(&p, &c, NULL);
    for (int ms = 1; ms <= 400; ms++) {
        plant_command(&p, 0.0, true);
        plant_step(&p, 1e-3);
        bool in = ms >= 300 && ms < 320;
        const plant_truth_t *t = plant_truth(&p);
        assert_int_equal(t->force_spike, in);
        assert_close(t->force_n, 0.0, 0.0);
        assert_close(t->measured_force_n, in ? 16000.0 : 0.0, 1e-9);
        assert_int_equal(plant_sensors(&p)->adc_counts, counts_of(&c, in ? 16000.0 : 0.0));
        assert_false(t->adc_saturated); /* 1.6 x capacity is inside the ADC's 1.95 */
    }
}

/* Same configuration and seed: the same sensor stream, bit for bit; another
 * seed: other noise, same physics. */
static void runs_are_reproducible(void **state)
{
    (void)state;
    plant_config_t c;
    config(&c);
    dumbbell_t g = dumbbell_default();
    char err[200];
    specimen_t *sa = specimen_elastic_create(&g, 60e6, 1.09e6, err, sizeof err);
    specimen_t *sb = specimen_elastic_create(&g, 60e6, 1.09e6, err, sizeof err);
    specimen_t *sc = specimen_elastic_create(&g, 60e6, 1.09e6, err, sizeof err);
    plant_config_t c2 = c;
    c2.seed = 77;
    plant_t a, b, o;
    plant_init(&a, &c, sa);
    plant_init(&b, &c, sb);
    plant_init(&o, &c2, sc);
    int differ = 0;
    for (int i = 0; i < 2000; i++) {
        plant_command(&a, 5e-3 / 60.0, true);
        plant_command(&b, 5e-3 / 60.0, true);
        plant_command(&o, 5e-3 / 60.0, true);
        plant_step(&a, 1e-3);
        plant_step(&b, 1e-3);
        plant_step(&o, 1e-3);
        assert_memory_equal(plant_sensors(&a), plant_sensors(&b), sizeof(plant_sensors_t));
        assert_true(plant_truth(&a)->force_n == plant_truth(&o)->force_n);
        differ += plant_sensors(&a)->adc_counts != plant_sensors(&o)->adc_counts;
    }
    assert_true(differ > 1800);
    sa->ops->destroy(sa);
    sb->ops->destroy(sb);
    sc->ops->destroy(sc);
}


/* The load cell's faults: a saturated amplifier reads the positive rail, an
 * open bridge the negative one (burn-out current), from their time on and
 * whatever the force; the encoder stuck at 0.1 s keeps that count while the
 * crosshead goes on. */
static void sensor_faults(void **state)
{
    (void)state;
    plant_config_t c;
    config(&c);
    c.adc_saturate_at_s = 0.100;
    plant_t p;
    plant_init(&p, &c, NULL);
    run_until(&p, 0.099, 1e-3, true);
    assert_true(abs(plant_sensors(&p)->adc_counts) < 100000);
    assert_false(plant_truth(&p)->adc_fault);
    run_until(&p, 0.100, 1e-3, true);
    assert_int_equal(plant_sensors(&p)->adc_counts, 8388607);
    assert_true(plant_truth(&p)->adc_fault && plant_truth(&p)->adc_saturated);

    config(&c);
    c.adc_open_at_s = 0.050;
    c.adc_saturate_at_s = 0.100; /* an open bridge wins: nothing reaches the amplifier */
    plant_init(&p, &c, NULL);
    run_until(&p, 0.200, 1e-3, true);
    assert_int_equal(plant_sensors(&p)->adc_counts, -8388608);

    config(&c);
    c.encoder_stuck_at_s = 0.100;
    plant_init(&p, &c, NULL);
    run_until(&p, 0.100, 1e-3, true);
    int32_t counts = plant_sensors(&p)->encoder_counts;
    double x = plant_truth(&p)->position_m;
    assert_true(counts > 0);
    run_until(&p, 0.300, 1e-3, true);
    assert_int_equal(plant_sensors(&p)->encoder_counts, counts);
    assert_true(plant_truth(&p)->position_m > x + 0.19e-3); /* 1 mm/s for 0.2 s */
    assert_true(plant_truth(&p)->encoder_stuck);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(defaults_convert, setup),
        cmocka_unit_test_setup(bad_values_are_refused, setup),
        cmocka_unit_test_setup(power_on_state, setup),
        cmocka_unit_test_setup(sensors_follow_truth, setup),
        cmocka_unit_test_setup(limit_switches, setup),
        cmocka_unit_test_setup(estop_cuts_drive_power, setup),
        cmocka_unit_test_setup(jam_stalls_the_crosshead, setup),
        cmocka_unit_test_setup(sensor_faults, setup),
        cmocka_unit_test_setup(drive_fault_injection, setup),
        cmocka_unit_test_setup(watchdog_shows_as_drive_fault, setup),
        cmocka_unit_test_setup(force_spike_window, setup),
        cmocka_unit_test_setup(runs_are_reproducible, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
