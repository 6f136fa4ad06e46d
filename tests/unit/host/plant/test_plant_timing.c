/* test_plant_timing.c - the plant's tick accounting with made-up times (no clock
 * is read): steps on time, a long step that leaves SYNCs queued and answers
 * late, the arrival estimate of a queued SYNC, stepped mode; the probe's
 * verdicts at their thresholds; and a real probe of an elastic plant. */
#include <setjmp.h>                         /* jmp_buf, for cmocka */
#include <stdarg.h>                         /* va_list, for cmocka */
#include <stddef.h>                         /* size_t, for cmocka */
#include <stdint.h>                         /* int64_t */
#include <cmocka.h>                         /* the test framework */
#include "host/plant/plant_timing.h"        /* the unit under test */
#include "host/common/settings.h"           /* settings_defaults */
#include "host/specimen/specimen_factory.h" /* specimen_create */

#define US 1000LL
#define MS 1000000LL

/* One tick: the SYNC taken at t, its SENSOR at t + step, then the port empty. */
static int64_t tick(plant_timing_t *t, int64_t at, int64_t step, bool empty_after)
{
    plant_timing_sync(t, at);
    int64_t a = plant_timing_sensor(t, at + step);
    if (empty_after)
        plant_timing_empty(t);
    return a;
}

static void test_on_time(void **state)
{
    (void)state;
    static plant_timing_t t;
    plant_timing_init(&t, 1 * MS, false);
    plant_timing_empty(&t);
    for (int k = 0; k < 100; k++)
        assert_int_equal(tick(&t, k * MS, 200 * US, true), 200 * US);
    paced_summary_t s;
    paced_hist_summary(&t.step, &s);
    assert_int_equal(s.count, 100);
    assert_int_equal(s.p99_us, 201); /* the bucket's top */
    assert_int_equal(t.overruns, 0);
    assert_int_equal(t.queued, 0);
    assert_int_equal(t.late, 0);
    assert_int_equal(t.behind_max_ns, 200 * US);
}

/* A 2.5 ms step at tick 0: SYNCs 1 and 2 come during it and are queued. SYNC 1
 * came at 1 ms (estimated from the pace), answered at 2.7 ms: late; SYNC 2 at
 * 2 ms, answered at 2.9 ms: in time. SYNC 3 finds the plant idle again. */
static void test_a_long_step_leaves_syncs_queued(void **state)
{
    (void)state;
    static plant_timing_t t;
    plant_timing_init(&t, 1 * MS, false);
    assert_int_equal(tick(&t, 0, 2500 * US, false), 2500 * US);
    assert_int_equal(tick(&t, 2500 * US, 200 * US, false), 1700 * US);
    assert_int_equal(tick(&t, 2700 * US, 200 * US, true), 900 * US);
    assert_int_equal(tick(&t, 3000 * US, 200 * US, true), 200 * US);
    assert_int_equal(t.overruns, 1);
    assert_int_equal(t.queued, 2);
    assert_int_equal(t.late, 2);
    assert_int_equal(t.behind_max_ns, 2500 * US);
    paced_summary_t s;
    paced_hist_summary(&t.step, &s);
    assert_int_equal(s.max_us, 2500);
}

/* A queued SYNC cannot have come after it was taken: the firmware's pace
 * (one period after the last) is only an upper bound. */
static void test_queued_arrival_never_after_taken(void **state)
{
    (void)state;
    static plant_timing_t t;
    plant_timing_init(&t, 10 * MS, false);
    tick(&t, 0, 1 * MS, false);
    assert_int_equal(tick(&t, 3 * MS, 1 * MS, false), 1 * MS); /* due at 10 ms, taken at 3 */
    assert_int_equal(t.queued, 1);
    assert_int_equal(t.late, 0);
}

/* Stepped: the firmware waits for each answer, so nothing queues or is late;
 * the step times still count against the nominal tick. */
static void test_stepped_has_no_deadline(void **state)
{
    (void)state;
    static plant_timing_t t;
    plant_timing_init(&t, 1 * MS, true);
    for (int k = 0; k < 10; k++)
        tick(&t, k * 3 * MS, 2 * MS, false);
    assert_int_equal(t.queued, 0);
    assert_int_equal(t.late, 0);
    assert_int_equal(t.overruns, 10);
    assert_int_equal(t.behind_max_ns, 0);
    assert_int_equal(plant_timing_sensor(&t, 100 * MS), -1); /* no SYNC pending */
}

static plant_probe_t probe_on(bool fifo, int64_t p50, int64_t p99, int64_t cpu50)
{
    plant_probe_t p = { .steps = 200, .budget_us = 1000, .fifo = fifo };
    p.wall.p50_us = p50;
    p.wall.p99_us = p99;
    p.wall.max_us = p99;
    p.cpu.p50_us = cpu50;
    plant_probe_judge(&p);
    return p;
}

static plant_probe_t probe(int64_t p50, int64_t p99, int64_t cpu50)
{
    return probe_on(true, p50, p99, cpu50);
}

static void test_probe_verdicts(void **state)
{
    (void)state;
    assert_int_equal(probe(500, 900, 500).verdict, PLANT_PROBE_FITS);
    assert_int_equal(probe(501, 900, 500).verdict, PLANT_PROBE_TIGHT);
    assert_int_equal(probe(200, 1001, 200).verdict, PLANT_PROBE_TIGHT); /* a bad tail */
    assert_int_equal(probe(900, 950, 900).verdict, PLANT_PROBE_TIGHT);
    assert_int_equal(probe(901, 950, 900).verdict, PLANT_PROBE_TOO_SLOW);
    assert_false(probe(500, 900, 500).shared);
    assert_true(probe(800, 900, 500).shared);   /* wall 1.6x the CPU */
    assert_false(probe(10, 12, 2).shared);      /* too short to tell */
    assert_false(probe(500, 600, 1).shared);    /* a CPU clock that does not count (UML) */
    assert_string_equal(plant_probe_verdict_name(PLANT_PROBE_TOO_SLOW), "too slow");
    /* on the ordinary scheduler: never better than tight, too slow from half the tick */
    assert_int_equal(probe_on(false, 100, 200, 100).verdict, PLANT_PROBE_TIGHT);
    assert_int_equal(probe_on(false, 500, 900, 500).verdict, PLANT_PROBE_TIGHT);
    assert_int_equal(probe_on(false, 501, 900, 500).verdict, PLANT_PROBE_TOO_SLOW);
}

/* The real probe on an elastic plant: 200 steps, each far inside 1 ms. */
static void test_probe_runs_a_plant(void **state)
{
    (void)state;
    static settings_t s;
    settings_defaults(&s);
    char err[256];
    static plant_config_t cfg;
    assert_int_equal(plant_config_from_params(&cfg, &s.hp, s.fw, err, sizeof err), 0);
    specimen_t *sp = specimen_create("elastic", &s, 1, err, sizeof err);
    assert_non_null(sp);
    static plant_t p;
    plant_init(&p, &cfg, sp);
    plant_probe_t pr;
    plant_probe_run(&pr, &p, 5e-3 / 60.0, 1 * MS, true);
    assert_true(pr.fifo);
    assert_int_equal(pr.steps, PLANT_PROBE_STEPS);
    assert_int_equal(pr.wall.count, PLANT_PROBE_STEPS);
    assert_int_equal(pr.budget_us, 1000);
    assert_true(pr.wall.p50_us < 500);
    assert_true(plant_truth(&p)->position_m > 0.0); /* it was pulled */
    sp->ops->destroy(sp);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_on_time),
        cmocka_unit_test(test_a_long_step_leaves_syncs_queued),
        cmocka_unit_test(test_queued_arrival_never_after_taken),
        cmocka_unit_test(test_stepped_has_no_deadline),
        cmocka_unit_test(test_probe_verdicts),
        cmocka_unit_test(test_probe_runs_a_plant),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
