/* test_plant_drive.c - servo drive, leadscrew and encoder against their closed forms. */
#include <setjmp.h>                 /* jmp_buf, for cmocka */
#include <stdarg.h>                 /* va_list, for cmocka */
#include <stddef.h>                 /* size_t, for cmocka */
#include <stdint.h>                 /* int32_t */
#include <cmocka.h>                 /* test runner and asserts */
#include <math.h>                   /* exp, fabs, nextafter */
#include "host/plant/plant_drive.h" /* the unit under test */
#include "lib/rng.h"        /* random positions */
#include "tests/test_util.h"        /* assert_close */

static const plant_drive_config_t cfg = {
    .time_constant_s = 2e-3,
    .max_speed_m_per_s = 1000e-3 / 60.0, /* 1000 mm/min */
    .brake_s = 1e-3,
    .watchdog_s = 3e-3,
};
static const plant_drive_inputs_t normal = { .jammed = false, .power_off = false };

/* v(t) = vc (1 - e^-t/tau), x(t) = vc (t - tau (1 - e^-t/tau)) from rest. */
static void step_response_matches_first_order(void **state)
{
    (void)state;
    const double vc = 5e-3 / 60.0; /* 5 mm/min */
    const double dts[] = { 1e-3, 1e-4, 3.7e-3 };
    for (size_t k = 0; k < sizeof dts / sizeof dts[0]; k++) {
        plant_drive_t d;
        plant_drive_init(&d, &cfg);
        double t = 0.0;
        for (int i = 0; i < 200; i++) {
            plant_drive_command(&d, vc, true); /* keep the watchdog fed */
            assert_true(plant_drive_step(&d, dts[k], &normal));
            t += dts[k];
            double decay = exp(-t / cfg.time_constant_s);
            assert_close(d.velocity_m_per_s, vc * (1.0 - decay), 1e-12 * vc);
            assert_close(d.position_m, vc * (t - cfg.time_constant_s * (1.0 - decay)), 1e-12 * vc * t);
        }
    }
}

/* The command is clamped to the top speed, both ways. */
static void command_is_clamped(void **state)
{
    (void)state;
    plant_drive_t d;
    plant_drive_init(&d, &cfg);
    for (int i = 0; i < 100; i++) {
        plant_drive_command(&d, 3.0 * cfg.max_speed_m_per_s, true);
        plant_drive_step(&d, 1e-3, &normal);
    }
    assert_close(d.velocity_m_per_s, cfg.max_speed_m_per_s, 1e-9 * cfg.max_speed_m_per_s);
    for (int i = 0; i < 100; i++) {
        plant_drive_command(&d, -1e9, true);
        plant_drive_step(&d, 1e-3, &normal);
    }
    assert_close(d.velocity_m_per_s, -cfg.max_speed_m_per_s, 1e-9 * cfg.max_speed_m_per_s);
}

/* Disabled: constant deceleration a = vmax / brake_s, stop distance v^2 / 2a,
 * standstill within brake_s from the top speed. */
static void disable_brakes_to_standstill(void **state)
{
    (void)state;
    plant_drive_t d;
    plant_drive_init(&d, &cfg);
    for (int i = 0; i < 100; i++) {
        plant_drive_command(&d, cfg.max_speed_m_per_s, true);
        plant_drive_step(&d, 1e-3, &normal);
    }
    double v0 = d.velocity_m_per_s, x0 = d.position_m;
    double a = cfg.max_speed_m_per_s / cfg.brake_s;
    plant_drive_command(&d, cfg.max_speed_m_per_s, false); /* enable off, speed ignored */
    assert_false(plant_drive_step(&d, 0.25e-3, &normal));
    assert_close(d.velocity_m_per_s, v0 - a * 0.25e-3, 1e-12);
    plant_drive_step(&d, 1e-3, &normal); /* the rest of the stop fits in here */
    assert_close(d.velocity_m_per_s, 0.0, 0.0);
    assert_close(d.position_m - x0, v0 * v0 / (2.0 * a), 1e-15);
    /* and it stays put */
    plant_drive_step(&d, 1e-3, &normal);
    assert_close(d.position_m - x0, v0 * v0 / (2.0 * a), 1e-15);
}

/* No power (E-stop / drive fault) brakes even with enable set. */
static void power_off_overrides_enable(void **state)
{
    (void)state;
    plant_drive_t d;
    plant_drive_init(&d, &cfg);
    plant_drive_inputs_t off = { .jammed = false, .power_off = true };
    for (int i = 0; i < 10; i++) {
        plant_drive_command(&d, 1e-3, true);
        assert_false(plant_drive_step(&d, 1e-3, &off));
    }
    assert_close(d.position_m, 0.0, 0.0);
}

/* Fed every step it never trips; silent for watchdog_s it trips and brakes;
 * enable = false clears it. */
static void watchdog_trips_after_silence(void **state)
{
    (void)state;
    plant_drive_t d;
    plant_drive_init(&d, &cfg);
    /* not armed before the first command */
    for (int i = 0; i < 10; i++)
        plant_drive_step(&d, 1e-3, &normal);
    assert_false(d.watchdog_fault);
    for (int i = 0; i < 50; i++) {
        plant_drive_command(&d, 1e-3, true);
        assert_true(plant_drive_step(&d, 1e-3, &normal));
    }
    assert_false(d.watchdog_fault);
    /* silence: steps 1 and 2 still run, the 3rd (3 ms of silence) trips */
    assert_true(plant_drive_step(&d, 1e-3, &normal));
    assert_true(plant_drive_step(&d, 1e-3, &normal));
    assert_false(d.watchdog_fault);
    assert_false(plant_drive_step(&d, 1e-3, &normal));
    assert_true(d.watchdog_fault);
    for (int i = 0; i < 5; i++)
        plant_drive_step(&d, 1e-3, &normal);
    assert_close(d.velocity_m_per_s, 0.0, 0.0);
    /* enable = true alone does not clear the latched fault */
    plant_drive_command(&d, 1e-3, true);
    assert_false(plant_drive_step(&d, 1e-3, &normal));
    assert_true(d.watchdog_fault);
    /* a fault reset (enable = false), then enable again */
    plant_drive_command(&d, 0.0, false);
    plant_drive_step(&d, 1e-3, &normal);
    assert_false(d.watchdog_fault);
    plant_drive_command(&d, 1e-3, true);
    assert_true(plant_drive_step(&d, 1e-3, &normal));
}

/* A disabled drive that hears nothing is not a fault. */
static void watchdog_ignores_disabled_drive(void **state)
{
    (void)state;
    plant_drive_t d;
    plant_drive_init(&d, &cfg);
    plant_drive_command(&d, 0.0, false);
    for (int i = 0; i < 100; i++)
        plant_drive_step(&d, 1e-3, &normal);
    assert_false(d.watchdog_fault);
}

/* A jam stops the crosshead dead with the motor commanded. */
static void jam_stops_dead(void **state)
{
    (void)state;
    plant_drive_t d;
    plant_drive_init(&d, &cfg);
    for (int i = 0; i < 20; i++) {
        plant_drive_command(&d, 1e-3, true);
        plant_drive_step(&d, 1e-3, &normal);
    }
    double x = d.position_m;
    assert_true(d.velocity_m_per_s > 0.9e-3);
    plant_drive_inputs_t jam = { .jammed = true, .power_off = false };
    for (int i = 0; i < 20; i++) {
        plant_drive_command(&d, 1e-3, true);
        assert_true(plant_drive_step(&d, 1e-3, &jam)); /* still powered: a stall */
        assert_close(d.position_m, x, 0.0);
        assert_close(d.velocity_m_per_s, 0.0, 0.0);
    }
}

/* counts = floor(x / lead * cpr): the count c satisfies c * q <= x < (c+1) q
 * with q = lead / cpr, checked in long double at random positions, at exact
 * count boundaries and just below them. */
static void encoder_quantises_by_floor(void **state)
{
    (void)state;
    const double lead = 5e-3;
    const int32_t cpr = 1048576;
    const long double q = (long double)lead / cpr; /* 4.77 nm */
    rng_t r;
    rng_seed(&r, 42);
    for (int i = 0; i < 100000; i++) {
        double x = (rng_uniform(&r) - 0.5) * 0.6; /* +/- 300 mm */
        int32_t c = plant_encoder_counts(x, lead, cpr);
        long double lo = c * q, hi = (c + 1.0L) * q;
        /* half an ulp of x of slack for the double division */
        long double slack = 1e-16L * fabs(x);
        assert_true((long double)x >= lo - slack && (long double)x < hi + slack);
    }
    /* exact boundaries: with a lead of 2^-8 m (3.906 mm) every quotient below
     * is exact in binary, so one ulp below a boundary must read one count less */
    const double lead2 = 0x1p-8;
    const int32_t cpr2 = 4096;
    for (int32_t k = -5000; k <= 5000; k += 37) {
        double x = k * (lead2 / cpr2);
        assert_int_equal(plant_encoder_counts(x, lead2, cpr2), k);
        assert_int_equal(plant_encoder_counts(nextafter(x, -1.0), lead2, cpr2), k - 1);
    }
    /* far out of range saturates instead of wrapping */
    assert_int_equal(plant_encoder_counts(1e6, lead, cpr), INT32_MAX);
    assert_int_equal(plant_encoder_counts(-1e6, lead, cpr), INT32_MIN);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(step_response_matches_first_order),
        cmocka_unit_test(command_is_clamped),
        cmocka_unit_test(disable_brakes_to_standstill),
        cmocka_unit_test(power_off_overrides_enable),
        cmocka_unit_test(watchdog_trips_after_silence),
        cmocka_unit_test(watchdog_ignores_disabled_drive),
        cmocka_unit_test(jam_stops_dead),
        cmocka_unit_test(encoder_quantises_by_floor),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
