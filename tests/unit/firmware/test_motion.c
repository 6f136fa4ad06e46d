/* test_motion.c - exact-rate reference, position loop, jog, return and stop. */
#include <setjmp.h>          /* for cmocka.h */
#include <stdarg.h>          /* for cmocka.h */
#include <stddef.h>          /* for cmocka.h */
#include <cmocka.h>          /* the test framework */
#include <math.h>            /* floor, exp, fabs: the reference plant */
#include <stdint.h>          /* int64_t */
#include "firmware/motion.h" /* under test */

#define NM_PER_COUNT (5000000.0 / 1048576.0) /* default leadscrew and encoder */

static const motion_cfg_t cfg = { .gain_per_s = 50, .max_velocity_nm_per_s = 16666666 };
static const motion_cfg_t ff_only = { .gain_per_s = 0, .max_velocity_nm_per_s = 16666666 };

/* A reference crosshead in doubles: a velocity-mode drive with a first-order
 * lag, integrated exactly over each 1 ms step, read through a floor encoder. */
typedef struct {
    double pos_nm, vel_nm_per_s, tau_s;
} plant_t;

static void plant_step(plant_t *p, const motion_out_t *o)
{
    double cmd = o->enable ? o->velocity_nm_per_s : 0.0, dt = 0.001;
    double a = exp(-dt / p->tau_s), v0 = p->vel_nm_per_s;
    p->pos_nm += cmd * dt + (v0 - cmd) * p->tau_s * (1.0 - a);
    p->vel_nm_per_s = cmd + (v0 - cmd) * a;
}

static int32_t encoder_nm(const plant_t *p)
{
    return (int32_t)llround(floor(p->pos_nm / NM_PER_COUNT) * NM_PER_COUNT);
}

static void test_dda_lands_exactly_after_ten_minutes(void **state)
{
    (void)state;
    const int32_t speeds[] = { 5000, 1, 7, 1234, 59999, 1000000 };
    for (unsigned s = 0; s < sizeof speeds / sizeof speeds[0]; s++) {
        motion_dda_t d;
        motion_dda_set(&d, speeds[s], 60);
        int64_t sum = 0;
        for (int64_t n = 1; n <= 600000; n++) {
            sum += motion_dda_step(&d);
            if (n % 7919 == 0) /* partial sums: floor(n * speed / 60), checked in double */
                assert_true(sum == (int64_t)floor((double)n * speeds[s] / 60.0));
        }
        /* 10 min at v um/min is v * 10 um = v * 10 000 nm, to the nm */
        assert_true(sum == (int64_t)speeds[s] * 10000);
    }
}

static void test_reference_moves_exactly_at_5_mm_per_min(void **state)
{
    (void)state;
    motion_t m;
    motion_init(&m, &ff_only); /* no P term: the output is the feed-forward */
    motion_run_um_per_min(&m, 5000, 1000);
    int64_t ff_sum = 0;
    for (int n = 0; n < 600000; n++) {
        motion_out_t o = motion_tick(&m, 0);
        ff_sum += o.velocity_nm_per_s;
        assert_true(o.enable);
    }
    assert_true(m.ref_nm == 1000 + 50000000); /* 50 mm exactly */
    /* feed-forward mean = 83 333.33 nm/s: over 600 s its sum is exactly 5e7 * 1000 */
    assert_true(ff_sum == (int64_t)50000000 * 1000);
}

static void test_jog_rate_and_direction(void **state)
{
    (void)state;
    motion_t m;
    motion_init(&m, &ff_only);
    motion_run_nm_per_s(&m, -12345, 0);
    int32_t v = 0;
    for (int n = 0; n < 3000; n++) {
        motion_out_t o = motion_tick(&m, 0);
        v = o.velocity_nm_per_s;
    }
    assert_true(m.ref_nm == -3 * 12345);
    assert_int_equal(v, -12345); /* the feed-forward is the jog velocity itself */
}

static void test_position_loop_p_term_and_saturation(void **state)
{
    (void)state;
    motion_t m;
    motion_init(&m, &cfg);
    motion_run_um_per_min(&m, 6000, 0); /* 100 nm per tick, 100 000 nm/s */
    motion_out_t o = { 0 };
    for (int n = 0; n < 10; n++)
        o = motion_tick(&m, 0); /* crosshead stuck at 0 */
    assert_int_equal(o.following_error_nm, 1000);
    assert_int_equal(o.velocity_nm_per_s, 100000 + 50 * 1000);

    motion_cfg_t slow = { .gain_per_s = 50, .max_velocity_nm_per_s = 120000 };
    motion_configure(&m, &slow);
    o = motion_tick(&m, 0);
    assert_int_equal(o.following_error_nm, 1100);
    assert_int_equal(o.velocity_nm_per_s, 120000); /* 155 000 clipped */
    motion_run_um_per_min(&m, -6000, 0);
    for (int n = 0; n < 100; n++)
        o = motion_tick(&m, 1000000);
    assert_int_equal(o.velocity_nm_per_s, -120000);
    assert_true(o.following_error_nm < -1000000);
}

static void test_closed_loop_speed_is_exact_over_ten_minutes(void **state)
{
    (void)state;
    motion_t m;
    motion_init(&m, &cfg);
    plant_t p = { .tau_s = 0.002 };
    int32_t sample = encoder_nm(&p);
    motion_run_um_per_min(&m, 5000, sample);
    double pos_1min = 0;
    int32_t worst_error = 0;
    for (int n = 1; n <= 600000; n++) {
        /* as on the bus: the drive takes the command, the plant steps 1 ms,
         * its sample is what the next tick reads (one tick of latency) */
        motion_out_t o = motion_tick(&m, sample);
        plant_step(&p, &o);
        sample = encoder_nm(&p);
        int32_t e = o.following_error_nm < 0 ? -o.following_error_nm : o.following_error_nm;
        if (n > 1000 && e > worst_error)
            worst_error = e;
        if (n == 60000)
            pos_1min = p.pos_nm;
    }
    /* 9 minutes at 5 mm/min = 45 mm; 0.002 % of it is 900 nm */
    double speed_err = (p.pos_nm - pos_1min - 45e6) / 45e6;
    assert_true(fabs(speed_err) < 2e-5);
    /* no drift: the crosshead leads the reference by the one tick of sensor
     * latency the loop closes over (83 nm at this speed) and no more */
    assert_true(fabs(p.pos_nm - 50e6 - 83.3) < 10.0);
    assert_true(worst_error < 200);                /* nm, once started */
    print_message("closed loop: travel error after 10 min %.1f nm, speed error %.2e, worst following error %d nm\n",
                  p.pos_nm - 50e6, speed_err, worst_error);
}

static void test_return_slows_and_settles(void **state)
{
    (void)state;
    motion_t m;
    motion_init(&m, &cfg);
    plant_t p = { .pos_nm = 10e6, .tau_s = 0.002 };
    int32_t sample = encoder_nm(&p);
    motion_goto(&m, 0, 50000, sample); /* 50 mm/min = 833 333 nm/s */
    int n = 0;
    double v_cruise = 0, overshoot = 0;
    motion_out_t o = { 0 };
    for (; n < 20000 && !o.done; n++) {
        o = motion_tick(&m, sample);
        plant_step(&p, &o);
        sample = encoder_nm(&p);
        if (n == 5000)
            v_cruise = p.vel_nm_per_s;
        if (-p.pos_nm > overshoot)
            overshoot = -p.pos_nm;
    }
    assert_true(o.done);
    assert_true(fabs(v_cruise + 833333.3) < 100.0); /* cruising at the return speed */
    /* 10 mm at 50 mm/min is 12 s; the slow-down and settling add well under 1 s */
    assert_in_range(n, 12000, 12800);
    assert_true(fabs(p.pos_nm) <= MOTION_SETTLE_NM + NM_PER_COUNT);
    assert_true(overshoot < MOTION_SETTLE_NM);
    assert_true(fabs(p.vel_nm_per_s) < 20000.0); /* arrives slowly */
    motion_off(&m);
    o = motion_tick(&m, sample);
    assert_false(o.enable);
    assert_int_equal(o.velocity_nm_per_s, 0);
}

static void test_goto_already_there_and_speed_change_keeps_reference(void **state)
{
    (void)state;
    motion_t m;
    motion_init(&m, &cfg);
    motion_goto(&m, 777, 50000, 777);
    motion_out_t o = { 0 };
    int n = 0;
    while (!o.done && n++ < 100)
        o = motion_tick(&m, 777);
    assert_int_equal(n, MOTION_SETTLE_TICKS);
    assert_int_equal(o.velocity_nm_per_s, 0);

    motion_off(&m);
    motion_run_nm_per_s(&m, 1000, 0);
    for (int i = 0; i < 500; i++)
        motion_tick(&m, 0);
    int64_t ref = m.ref_nm;
    motion_run_nm_per_s(&m, 2000, 0); /* a running motion keeps its reference */
    assert_true(m.ref_nm == ref);
    motion_off(&m);
    motion_run_nm_per_s(&m, 2000, 5); /* a new one starts at the crosshead */
    assert_true(m.ref_nm == 5);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dda_lands_exactly_after_ten_minutes),
        cmocka_unit_test(test_reference_moves_exactly_at_5_mm_per_min),
        cmocka_unit_test(test_jog_rate_and_direction),
        cmocka_unit_test(test_position_loop_p_term_and_saturation),
        cmocka_unit_test(test_closed_loop_speed_is_exact_over_ten_minutes),
        cmocka_unit_test(test_return_slows_and_settles),
        cmocka_unit_test(test_goto_already_there_and_speed_change_keeps_reference),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
