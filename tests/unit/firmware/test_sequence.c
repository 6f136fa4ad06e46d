/* test_sequence.c - the test sequence: command matrix alone, then a whole test on a scripted plant. */
#include <setjmp.h>                 /* for cmocka.h */
#include <stdarg.h>                 /* for cmocka.h */
#include <stddef.h>                 /* for cmocka.h */
#include <cmocka.h>                 /* the test framework */
#include <math.h>                   /* fabs */
#include <stdint.h>                 /* int32_t */
#include <stdlib.h>                 /* abs */
#include "firmware/analysis.h"      /* ANALYSIS_MODULUS_REGRESSION */
#include "firmware/controller.h"    /* ctl_view */
#include "firmware/motion.h"        /* MOTION_SETTLE_NM */
#include "firmware/params.h"        /* param_get */
#include "proto/proto.h"            /* PROTO_* */
#include "firmware/safety.h"        /* SAFETY_LIMIT_* */
#include "firmware/sequence.h"      /* the module, by itself */
#include "tests/mocks/fw_harness.h" /* fw_boot, fw_step, fw_plant */
#include "tests/mocks/hal_mock.h"   /* hal_mock */

static const seq_cfg_t cfg = {
    .preload_mN = 100, .break_activation_mN = 1000, .break_threshold_pct = 50, .break_sharp_pct = 5,
    .max_velocity_nm_per_s = 16666666,
};

static seq_in_t ready(void)
{
    return (seq_in_t){ .peer_ok = true, .ready = true, .can_move = true, .fault_clearable = true, .fresh = true,
                       .at_rest = true };
}

static seq_t idle(void)
{
    seq_t s;
    seq_init(&s, &cfg);
    assert_int_equal(s.state, PROTO_STATE_INIT);
    seq_event_t ev = seq_start(&s);
    assert_true(ev.entered);
    assert_int_equal(ev.state, PROTO_STATE_IDLE);
    return s;
}

static void expect_refused(seq_t *s, uint8_t cmd, int32_t arg, const seq_in_t *in, seq_verdict_t why)
{
    uint8_t before = s->state;
    uint32_t refused = s->refused;
    seq_event_t ev = seq_command(s, cmd, arg, in);
    assert_int_equal(ev.verdict, why);
    assert_false(ev.entered);
    assert_int_equal(s->state, before);
    assert_int_equal(s->refused, refused + 1);
}

static void test_commands_that_do_not_fit_are_refused_whole(void **state)
{
    (void)state;
    seq_in_t in = ready();
    seq_t s = idle();
    expect_refused(&s, PROTO_CMD_RETURN, 0, &in, SEQ_REFUSED_STATE); /* no start position yet */
    expect_refused(&s, PROTO_CMD_CLEAR_FAULT, 0, &in, SEQ_REFUSED_STATE);
    expect_refused(&s, PROTO_CMD_JOG, 16666667, &in, SEQ_REFUSED_VALUE);
    in.peer_ok = false;
    expect_refused(&s, PROTO_CMD_START, 0, &in, SEQ_REFUSED_NO_PLANT);
    expect_refused(&s, PROTO_CMD_TARE, 0, &in, SEQ_REFUSED_NO_PLANT);
    in = ready();
    in.ready = false; /* unusable calibration */
    expect_refused(&s, PROTO_CMD_START, 0, &in, SEQ_REFUSED_CALIBRATION);
    in = ready();
    in.can_move = false; /* NMT not operational */
    expect_refused(&s, PROTO_CMD_JOG, 1000, &in, SEQ_REFUSED_NOT_OPERATIONAL);
    in = ready();
    in.limits = SAFETY_LIMIT_UPPER;
    expect_refused(&s, PROTO_CMD_START, 0, &in, SEQ_REFUSED_LIMIT);
    expect_refused(&s, PROTO_CMD_JOG, 1000, &in, SEQ_REFUSED_LIMIT);
    assert_int_equal(seq_command(&s, PROTO_CMD_JOG, -1000, &in).state, PROTO_STATE_JOG);
    assert_int_equal(seq_command(&s, PROTO_CMD_JOG, 0, &in).state, PROTO_STATE_IDLE);
    in = ready();

    /* START: TARE; then everything but STOP is refused until the test ends */
    in.position_nm = 123456;
    seq_event_t ev = seq_command(&s, PROTO_CMD_START, 0, &in);
    assert_true(ev.entered);
    assert_int_equal(ev.state, PROTO_STATE_TARE);
    assert_int_equal(s.start_position_nm, 123456);
    assert_int_equal(s.tests, 1);
    assert_true(seq_busy(&s));
    expect_refused(&s, PROTO_CMD_START, 0, &in, SEQ_REFUSED_STATE);
    expect_refused(&s, PROTO_CMD_TARE, 0, &in, SEQ_REFUSED_STATE);
    expect_refused(&s, PROTO_CMD_JOG, 1000, &in, SEQ_REFUSED_STATE);
    expect_refused(&s, PROTO_CMD_RETURN, 0, &in, SEQ_REFUSED_STATE);
    in.tare_done = true;
    assert_int_equal(seq_tick(&s, &in).state, PROTO_STATE_PRELOAD);
    assert_int_equal(seq_command(&s, PROTO_CMD_STOP, 0, &in).state, PROTO_STATE_HOLD);
    /* HOLD: RETURN goes back; a second STOP ends the hold */
    assert_int_equal(seq_command(&s, PROTO_CMD_RETURN, 0, &in).state, PROTO_STATE_RETURN);
    assert_int_equal(seq_command(&s, PROTO_CMD_STOP, 0, &in).state, PROTO_STATE_HOLD);
    assert_int_equal(seq_command(&s, PROTO_CMD_STOP, 0, &in).state, PROTO_STATE_IDLE);
    ev = seq_command(&s, PROTO_CMD_STOP, 0, &in); /* idle: nothing to stop, not refused */
    assert_int_equal(ev.verdict, SEQ_ACCEPTED);
    assert_false(ev.entered);
    /* RETURN from IDLE now that a start position exists */
    assert_int_equal(seq_command(&s, PROTO_CMD_RETURN, 0, &in).state, PROTO_STATE_RETURN);
    in.motion_done = true;
    assert_int_equal(seq_tick(&s, &in).state, PROTO_STATE_IDLE);
    /* TARE alone: back to IDLE, not on to the preload */
    in.tare_done = false;
    assert_int_equal(seq_command(&s, PROTO_CMD_TARE, 0, &in).state, PROTO_STATE_TARE);
    assert_int_equal(seq_tick(&s, &in).state, PROTO_STATE_TARE);
    in.tare_done = true;
    assert_int_equal(seq_tick(&s, &in).state, PROTO_STATE_IDLE);
    /* FAULT: only CLEAR (with no cause left), STOP and RESULTS are taken */
    assert_int_equal(seq_fault(&s).state, PROTO_STATE_FAULT);
    expect_refused(&s, PROTO_CMD_START, 0, &in, SEQ_REFUSED_STATE);
    expect_refused(&s, PROTO_CMD_JOG, 5, &in, SEQ_REFUSED_STATE);
    in.fault_clearable = false;
    expect_refused(&s, PROTO_CMD_CLEAR_FAULT, 0, &in, SEQ_REFUSED_CLEAR);
    in.fault_clearable = true;
    assert_int_equal(seq_command(&s, PROTO_CMD_CLEAR_FAULT, 0, &in).state, PROTO_STATE_IDLE);
}

/* Feed a PULL with filtered forces; returns the break method seen at the last one. */
static uint8_t feed(seq_t *s, const int32_t *forces, int n)
{
    seq_in_t in = ready();
    uint8_t method = PROTO_METHOD_NONE;
    for (int i = 0; i < n; i++) {
        in.force_filt_mN = forces[i];
        seq_event_t ev = seq_tick(s, &in);
        method = ev.break_method;
    }
    return method;
}

static seq_t pulling(void)
{
    seq_t s = idle();
    seq_in_t in = ready();
    seq_command(&s, PROTO_CMD_START, 0, &in);
    in.tare_done = true;
    seq_tick(&s, &in);
    in.force_filt_mN = 99;
    assert_int_equal(seq_tick(&s, &in).state, PROTO_STATE_PRELOAD); /* 99 < 100 mN */
    in.force_filt_mN = 100;
    assert_int_equal(seq_tick(&s, &in).state, PROTO_STATE_PULL);
    return s;
}

static void test_break_detection(void **state)
{
    (void)state;
    /* below the activation force nothing counts, not even a fall to zero */
    seq_t s = pulling();
    const int32_t low[] = { 500, 900, 999, 100, 0 };
    assert_int_equal(feed(&s, low, 5), PROTO_METHOD_NONE);
    assert_false(s.armed);
    /* armed above 1 N; a slow decline to below 50 % of the peak: BREAK_DROP */
    s = pulling();
    int32_t slow[200];
    for (int i = 0; i < 100; i++)
        slow[i] = 100 + 100 * i;          /* up to 10 000 mN */
    for (int i = 100; i < 200; i++)
        slow[i] = 10000 - 60 * (i - 99); /* 60 mN per reading: below 5 % of the peak */
    int i = 0;
    uint8_t m = PROTO_METHOD_NONE;
    for (; i < 200 && m == PROTO_METHOD_NONE; i++)
        m = feed(&s, &slow[i], 1);
    assert_int_equal(m, PROTO_METHOD_BREAK_DROP);
    assert_int_equal(s.state, PROTO_STATE_BROKEN);
    assert_true(slow[i - 1] < 5000 && slow[i - 2] >= 5000);
    assert_int_equal(s.peak_mN, 10000);
    /* a sharp fall: 1/8 of 10 N in one filtered reading is more than 5 % */
    s = pulling();
    const int32_t sharp[] = { 5000, 10000, 10000, 8750 };
    assert_int_equal(feed(&s, sharp, 3), PROTO_METHOD_NONE);
    assert_int_equal(feed(&s, &sharp[3], 1), PROTO_METHOD_BREAK_SHARP);
    /* 5 % exactly is not yet sharp */
    s = pulling();
    const int32_t edge[] = { 10000, 9500, 9000 };
    assert_int_equal(feed(&s, edge, 3), PROTO_METHOD_NONE);
    /* after the break: stand still, then return by itself */
    s = pulling();
    feed(&s, sharp, 4);
    seq_in_t in = ready();
    for (int t = 1; t < SEQ_BROKEN_DWELL_TICKS; t++)
        assert_int_equal(seq_tick(&s, &in).state, PROTO_STATE_BROKEN);
    assert_int_equal(seq_tick(&s, &in).state, PROTO_STATE_RETURN);
    assert_true(s.broken);
}

/* ---- a whole test through the controller on the harness plant ----------------------- */
/* Boot with a 12 N/mm specimen that takes up 50 um of slack and breaks at
 * 10.9 N, 20 mN rms noise and 0.5 N of load-cell offset (the tare's job),
 * the crosshead 1 mm up; returns where it stands. */
static int32_t boot_scripted_plant(void)
{
    fw_boot();
    fw_plant.k_mN_per_nm = 0.012;
    fw_plant.slack_nm = 50000;
    fw_plant.break_mN = 10900;
    fw_plant.noise_mN = 20;
    fw_plant.offset_mN = 500;
    fw_place(1000000);
    fw_steps(10);
    return ctl_view()->position_nm;
}

static void test_a_whole_test_on_a_scripted_plant(void **state)
{
    (void)state;
    int32_t start = boot_scripted_plant();
    hal_mock_tx_clear();
    fw_send_cmd(PROTO_CMD_START, 0);
    fw_step();
    assert_int_equal(ctl_view()->state, PROTO_STATE_TARE);
    assert_false(hal_mock.drive_enable);
    assert_true(fw_run_until_state(PROTO_STATE_PRELOAD, 250));
    assert_true(fabs(ctl_view()->tare_mN - 500.0) < 10.0);
    assert_true(ctl_view()->flags & PROTO_FLAG_TARED);
    assert_true(fw_run_until_state(PROTO_STATE_PULL, 5000));
    /* the preload: 100 mN filtered, i.e. ~ 50 um + 8.3 um of travel */
    assert_true(fabs(ctl_view()->force_filt_mN - 100.0) < 30.0);
    uint32_t preload_tick = ctl_view()->tick;
    /* keep only the frames of the tick that sees the break, and after */
    for (uint32_t n = 0; n < 20000 && ctl_view()->state == PROTO_STATE_PULL; n++) {
        hal_mock_tx_clear();
        fw_step();
    }
    assert_int_equal(ctl_view()->state, PROTO_STATE_BROKEN);
    assert_true(fw_plant.broken);
    /* the break: seen and the crosshead stopped within 10 ms of the fracture */
    uint32_t seen = ctl_view()->tick;
    assert_false(hal_mock.drive_enable);
    print_message("fracture at tick %u, drive off at tick %u\n", fw_plant.break_tick, seen);
    assert_true(seen - fw_plant.break_tick <= 10);

    /* the result set: computed over the ticks after the break (a bounded
     * share a tick, analysis_finish_step), flagged in STATUS once it is
     * whole, then sent one frame a tick, every index once, set 1 */
    assert_false(ctl_view()->results_final);
    assert_false(ctl_view()->flags & PROTO_FLAG_RESULTS);
    /* RESULTS asked for meanwhile is deferred, not refused: the set follows
     * once, whole, when it is computed */
    uint32_t refused = ctl_view()->commands_refused;
    fw_send_cmd(PROTO_CMD_RESULTS, 0);
    uint32_t ticks = 0;
    while (!ctl_view()->results_final && ticks < 1000) {
        assert_int_equal(hal_mock_tx_count(PROTO_ID_RESULT, NULL), 0); /* nothing partial */
        fw_step();
        ticks++;
    }
    print_message("results computed in %u ticks after the break\n", ticks);
    assert_true(ctl_view()->results_final);
    assert_true(ticks > 1 && ticks < 200); /* spread, and done within the BROKEN state's 100 ms or soon after */
    assert_true(ctl_view()->flags & PROTO_FLAG_RESULTS);
    assert_int_equal(ctl_view()->commands_refused, refused);
    assert_int_equal(hal_mock_tx_count(PROTO_ID_EMCY(PROTO_NODE_CONTROLLER), NULL), 0);
    fw_steps(2 * PROTO_RES_COUNT);
    assert_int_equal(hal_mock_tx_count(PROTO_ID_RESULT, NULL), PROTO_RES_COUNT);
    proto_result_t r[PROTO_RES_COUNT];
    for (uint32_t i = 0; i < PROTO_RES_COUNT; i++) {
        assert_int_equal(proto_decode_result(hal_mock_tx_nth(PROTO_ID_RESULT, i), &r[i]), PROTO_OK);
        assert_int_equal(r[i].index, i);
        assert_int_equal(r[i].total, PROTO_RES_COUNT);
        assert_int_equal(r[i].set_seq, 1);
    }
    /* the peak within 0.5 % of the true one; the strength is peak / 10 mm^2 */
    double peak = r[PROTO_RES_PEAK_FORCE].value;
    print_message("peak %.0f mN, true %.1f mN (%.3f %%)\n", peak, fw_plant.peak_mN,
                  100.0 * (peak - fw_plant.peak_mN) / fw_plant.peak_mN);
    assert_true(fabs(peak - fw_plant.peak_mN) < 0.005 * fw_plant.peak_mN);
    assert_true(fabs(r[PROTO_RES_TENSILE_STRENGTH].value - peak * 1e-3 / 10e-6) <= 0.5);
    assert_int_equal(r[PROTO_RES_PEAK_FORCE].method, PROTO_METHOD_MAXIMUM);
    assert_int_equal(r[PROTO_RES_PEAK_FORCE].quality, PROTO_QUALITY_VALID | PROTO_QUALITY_BELOW_RANGE);
    assert_int_equal(r[PROTO_RES_FORCE_AT_BREAK].method, PROTO_METHOD_BREAK_SHARP);
    /* the modulus (issue 4): computed, from crosshead travel less the frame's compliance */
    assert_int_equal(r[PROTO_RES_MODULUS].quality, PROTO_QUALITY_VALID | PROTO_QUALITY_BELOW_RANGE |
                                                       PROTO_QUALITY_CROSSHEAD | PROTO_QUALITY_COMPLIANCE);
    /* elongation at break: the specimen's stretch at 10.9 N beyond the preload
     * (10.8 N / 12 N/mm = 0.9 mm) plus the frame term (50 nm/N x 10.8 N) that the
     * firmware takes off but this plant does not have */
    double want_ext = (fw_plant.peak_mN - 100.0) / 0.012 - (fw_plant.peak_mN - 100.0) * 0.05;
    double ext = r[PROTO_RES_ELONGATION_AT_BREAK].value;
    assert_true(fabs(ext - want_ext) < 3000.0); /* 0.3 %: preload filter lag and noise */
    assert_true(fabs(r[PROTO_RES_STRAIN_AT_BREAK].value - ext * 1000.0 / 50000.0) <= 0.5);
    assert_int_equal(r[PROTO_RES_STRAIN_AT_BREAK].quality,
                     PROTO_QUALITY_VALID | PROTO_QUALITY_CROSSHEAD | PROTO_QUALITY_COMPLIANCE);
    /* test time: preload end to break, at 5 mm/min for ~0.9 mm */
    assert_true(fabs(r[PROTO_RES_TEST_TIME].value - (double)(fw_plant.break_tick - preload_tick)) <= 2.0);

    /* back to where START found the crosshead, then IDLE */
    assert_true(fw_run_until_state(PROTO_STATE_IDLE, 5000));
    assert_true(fabs((double)ctl_view()->position_nm - start) <= MOTION_SETTLE_NM);
    assert_false(hal_mock.drive_enable);
    assert_true(ctl_view()->flags & PROTO_FLAG_RESULTS);
    assert_true(ctl_view()->results_final);
    assert_int_equal(ctl_view()->results[PROTO_RES_PEAK_FORCE].value, (int32_t)peak);

    /* RESULTS sends the same set again */
    hal_mock_tx_clear();
    fw_send_cmd(PROTO_CMD_RESULTS, 0);
    fw_steps(PROTO_RES_COUNT + 1);
    assert_int_equal(hal_mock_tx_count(PROTO_ID_RESULT, NULL), PROTO_RES_COUNT);
    proto_result_t again;
    proto_decode_result(hal_mock_tx_nth(PROTO_ID_RESULT, 0), &again);
    assert_int_equal(again.value, (int32_t)peak);
    assert_int_equal(again.set_seq, 1);
}

/* A new test method downloaded (in IDLE, STOP twice after the break) while
 * the result set is still being computed: the set is finished at once, with
 * the broken test's method, before the new one applies. */
static void test_a_method_download_finishes_the_result_set_first(void **state)
{
    (void)state;
    boot_scripted_plant();
    fw_send_cmd(PROTO_CMD_START, 0);
    assert_true(fw_run_until_state(PROTO_STATE_BROKEN, 30000));
    fw_send_cmd(PROTO_CMD_STOP, 0);
    fw_step();
    fw_send_cmd(PROTO_CMD_STOP, 0);
    fw_step();
    assert_int_equal(ctl_view()->state, PROTO_STATE_IDLE);
    assert_false(ctl_view()->results_final); /* a few ticks after the break */
    fw_send_sdo(0x2F, 0x2090, 0, ANALYSIS_MODULUS_REGRESSION); /* modulus_method */
    fw_step();
    assert_int_equal(ctl_view()->sdo_downloads, 1);
    assert_true(ctl_view()->results_final);
    assert_int_equal(ctl_view()->results[PROTO_RES_MODULUS].method, PROTO_METHOD_CHORD);
    assert_true(ctl_view()->results[PROTO_RES_MODULUS].quality & PROTO_QUALITY_VALID);
    assert_int_equal(ctl_view()->results[PROTO_RES_MODULUS].value,
                     ctl_view()->results[PROTO_RES_MODULUS_CHORD].value);
    assert_true(abs(ctl_view()->results[PROTO_RES_PEAK_FORCE].value - 10900) < 100);
}

static void test_stop_during_the_pull_holds_and_returns(void **state)
{
    (void)state;
    fw_boot();
    fw_plant.k_mN_per_nm = 0.012;
    fw_plant.break_mN = 10900;
    fw_steps(10);
    int32_t start = ctl_view()->position_nm;
    fw_send_cmd(PROTO_CMD_START, 0);
    assert_true(fw_run_until_state(PROTO_STATE_PULL, 2000));
    fw_steps(500);
    fw_send_cmd(PROTO_CMD_STOP, 0);
    fw_step();
    assert_int_equal(ctl_view()->state, PROTO_STATE_HOLD);
    assert_false(hal_mock.drive_enable); /* the same tick */
    assert_false(ctl_view()->flags & PROTO_FLAG_RESULTS);
    uint32_t refused = ctl_view()->commands_refused;
    fw_send_cmd(PROTO_CMD_JOG, 1000); /* not from HOLD */
    fw_send_cmd(PROTO_CMD_RESULTS, 0); /* no result set yet */
    fw_step();
    assert_int_equal(ctl_view()->commands_refused, refused + 2);
    fw_send_cmd(PROTO_CMD_RETURN, 0);
    fw_step();
    assert_int_equal(ctl_view()->state, PROTO_STATE_RETURN);
    assert_true(fw_run_until_state(PROTO_STATE_IDLE, 5000));
    assert_true(fabs((double)ctl_view()->position_nm - start) <= MOTION_SETTLE_NM);
    assert_int_equal(hal_mock_tx_count(PROTO_ID_RESULT, NULL), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_commands_that_do_not_fit_are_refused_whole),
        cmocka_unit_test(test_break_detection),
        cmocka_unit_test(test_a_whole_test_on_a_scripted_plant),
        cmocka_unit_test(test_a_method_download_finishes_the_result_set_first),
        cmocka_unit_test(test_stop_during_the_pull_holds_and_returns),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
