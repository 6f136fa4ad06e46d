/* test_analysis_methods.c - modulus, toe, yield and strains on curves with known answers, against double references.
 *
 * Each curve is analytic (linear; bilinear with a yield dip; bilinear without;
 * an exponential grip-slip toe), sampled as the controller samples it (1 kHz,
 * 5 mm/min, force rounded to mN, the 8-sample filter), fed to the analysis
 * and broken. The reference is computed here in doubles from the same samples
 * at full rate, by its own code (no record, no fixed point): every result
 * must agree with it within 0.1 % (the fixed point's error), and the
 * reference with the curve's known value within 1 % (ISO 527's modulus
 * accuracy). Further: the 128-bit helpers against __int128, the record's
 * bound over a ten-minute test, too few points, noise that must not make a
 * yield, the method parameters refused, a brittle fall over many readings
 * (no yield, the break point where it starts) and the default toe
 * compensation (where a toe is detected). */
#include <setjmp.h>                 /* for cmocka.h */
#include <stdarg.h>                 /* for cmocka.h */
#include <stddef.h>                 /* for cmocka.h */
#include <cmocka.h>                 /* the test framework */
#include <math.h>                   /* fabs, llround */
#include <stdint.h>                 /* int32_t, int64_t */
#include <stdlib.h>                 /* malloc, free */
#include "firmware/analysis.h"      /* under test */
#include "firmware/controller.h"    /* ctl_view: START refused */
#include "firmware/params.h"        /* PARAM_* object indices */
#include "firmware/sdo.h"           /* sdo_handle: range aborts */
#include "firmware/sequence.h"      /* SEQ_REFUSED_METHOD */
#include "tests/mocks/fw_harness.h" /* fw_boot, fw_send_sdo */
#include "tests/mocks/hal_mock.h"   /* hal_mock_tx_nth */
#include "tests/analysis_ref.h"     /* the reference, the curves, the checks */
#include "tests/test_util.h"        /* assert_near, assert_rel */

static analysis_cfg_t method(void)
{
    return (analysis_cfg_t){
        .neck_width_um = 5000, .thickness_um = 2000, .gauge_length_um = 50000,
        .capacity_N = 100, .verified_min_pct_x100 = 100, /* a 100 N cell: verified from 1 N */
        .compliance_nm_per_kN = 50000, .activation_mN = 1000,
        .modulus_method = ANALYSIS_MODULUS_CHORD, .strain_lo_ppm = 500, .strain_hi_ppm = 2500,
        .force_lo_mN = 1000, .force_hi_mN = 5000, .toe_compensation = false,
        .yield_dip_pct_x100 = 200, .yield_offset_ppm = 2000,
    };
}

/* ---- sampling, as the controller samples ------------------------------------------- */
/* Pull until the force passes break_mN (or n_max samples), then fracture:
 * the raw force falls to ~0, the filter follows, and the test ends 3
 * readings later (as the sharp-drop criterion would end it). */
static void pull_open(analysis_t *a, const analysis_cfg_t *cfg, curve_fn F, double v_nm, double break_mN,
                      double noise_mN, int n_max, samples_t *s)
{
    analysis_init(a, cfg);
    analysis_begin(a, 0);
    s->x = malloc(sizeof(double) * (size_t)n_max);
    s->f = malloc(sizeof(double) * (size_t)n_max);
    s->ff = malloc(sizeof(double) * (size_t)n_max);
    int32_t ring[8] = { 0 };
    int fill = 0, pos = 0;
    int64_t sum = 0;
    int i = 0;
    s->n = 0;
    for (bool broken = false; i < n_max + 3; i++) {
        double x = v_nm * i;
        double fx = broken ? 0.0 : F(x);
        if (!broken && (fx >= break_mN || i == n_max - 1)) {
            broken = true; /* this sample is the last whole one */
            s->n = i + 1;
        }
        int32_t raw = (int32_t)llround(fx + noise_mN * gauss());
        if (fill == 8)
            sum -= ring[pos];
        else
            fill++;
        ring[pos] = raw;
        sum += raw;
        pos = (pos + 1) % 8;
        int32_t filt = (int32_t)llround((double)sum / fill);
        if (s->n == 0 || i < s->n) { /* up to the last whole sample */
            s->x[i] = llround(x);
            s->f[i] = raw;
            s->ff[i] = filt;
        }
        analysis_sample_t smp = { .tick = (uint32_t)i, .force_mN = raw, .force_filt_mN = filt,
                                  .position_nm = (int32_t)llround(x), .extension_nm = (int32_t)llround(x) };
        analysis_sample(a, &smp);
        if (s->n > 0 && i == s->n + 2)
            break;
    }
}

/* pull_open, then the break: the results at once */
static void pull(analysis_t *a, const analysis_cfg_t *cfg, curve_fn F, double v_nm, double break_mN,
                 double noise_mN, int n_max, samples_t *s)
{
    pull_open(a, cfg, F, v_nm, break_mN, noise_mN, n_max, s);
    analysis_finish(a, PROTO_METHOD_BREAK_SHARP);
}

/* A brittle fracture that takes time: the curve F up to the last whole sample
 * (where it passes break_mN), then a straight fall to zero over fall_nm of
 * extension, sampled on until the sequence would see the break
 * (firmware/sequence.c, at the defaults: armed above the activation force,
 * the filtered force below 50 % of its peak, or a fall of more than 5 % of
 * the peak between two readings). s holds the samples up to the last whole
 * one, as pull() gives them. */
static void pull_fall(analysis_t *a, const analysis_cfg_t *cfg, curve_fn F, double v_nm, double break_mN,
                      double fall_nm, double noise_mN, int n_max, samples_t *s)
{
    analysis_init(a, cfg);
    analysis_begin(a, 0);
    s->x = malloc(sizeof(double) * (size_t)n_max);
    s->f = malloc(sizeof(double) * (size_t)n_max);
    s->ff = malloc(sizeof(double) * (size_t)n_max);
    int32_t ring[8] = { 0 };
    int fill = 0, pos = 0;
    int64_t sum = 0;
    int32_t peak = INT32_MIN, last = 0;
    bool armed = false;
    double x_b = -1, f_b = 0; /* where the fall starts, and its force */
    s->n = 0;
    for (int i = 0; i < n_max; i++) {
        double x = v_nm * i, fx;
        if (x_b < 0 && F(x) >= break_mN) {
            x_b = x; /* this sample is the last whole one */
            f_b = F(x);
            s->n = i + 1;
        }
        fx = x_b < 0 || x == x_b ? F(x) : (x - x_b >= fall_nm ? 0.0 : f_b * (1 - (x - x_b) / fall_nm));
        int32_t raw = (int32_t)llround(fx + noise_mN * gauss());
        if (fill == 8)
            sum -= ring[pos];
        else
            fill++;
        ring[pos] = raw;
        sum += raw;
        pos = (pos + 1) % 8;
        int32_t filt = (int32_t)llround((double)sum / fill);
        if (s->n == 0 || i < s->n) {
            s->x[i] = llround(x);
            s->f[i] = raw;
            s->ff[i] = filt;
        }
        analysis_sample_t smp = { .tick = (uint32_t)i, .force_mN = raw, .force_filt_mN = filt,
                                  .position_nm = (int32_t)llround(x), .extension_nm = (int32_t)llround(x) };
        analysis_sample(a, &smp);
        /* the sequence's break check on the same sample */
        peak = i == 0 || filt > peak ? filt : peak;
        armed = armed || filt > cfg->activation_mN;
        bool drop = (int64_t)filt * 100 < (int64_t)peak * 50;
        bool sharp = i > 0 && ((int64_t)last - filt) * 100 > (int64_t)peak * 5;
        last = filt;
        if (armed && (drop || sharp)) {
            analysis_finish(a, drop ? PROTO_METHOD_BREAK_DROP : PROTO_METHOD_BREAK_SHARP);
            return;
        }
    }
    fail_msg("no break in %d samples", n_max);
}

/* ---- the end-of-test job, a bounded share at a time ---------------------------------- */
static void assert_mod_equal(const mod_result_t *x, const mod_result_t *y)
{
    assert_int_equal(x->status, y->status);
    assert_true(x->line.k_q40 == y->line.k_q40);
    assert_int_equal(x->line.x_nm, y->line.x_nm);
    assert_int_equal(x->line.f, y->line.f);
    assert_int_equal(x->x_start_nm, y->x_start_nm);
    assert_int_equal(x->x_end_nm, y->x_end_nm);
    assert_int_equal(x->f_low, y->f_low);
    assert_int_equal(x->points, y->points);
}

/* The job cut at every budget from 1 unit a call up to one that no method
 * phase exhausts gives analysis_finish's results, bit for bit; the set is
 * final only in the call that returns true. Returns the calls at the
 * controller's budget (ANALYSIS_JOB_UNITS_PER_TICK). */
static uint32_t check_job_at_every_budget(const analysis_t *open)
{
    static analysis_t ref, j;
    ref = *open;
    analysis_finish(&ref, PROTO_METHOD_BREAK_SHARP);
    assert_true(ref.final);
    uint32_t calls_at_1 = 0, calls_at_tick = 0, calls_prev = 0;
    for (uint32_t budget = 1;; budget++) {
        j = *open;
        analysis_finish_begin(&j, PROTO_METHOD_BREAK_SHARP);
        uint32_t calls = 1;
        for (; !analysis_finish_step(&j, budget); calls++) {
            assert_true(analysis_finishing(&j));
            assert_false(j.final);
            assert_true(calls < 100000);
        }
        assert_false(analysis_finishing(&j));
        assert_true(j.final);
        for (uint32_t i = 0; i < PROTO_RES_COUNT; i++) {
            assert_int_equal(j.res[i].value, ref.res[i].value);
            assert_int_equal(j.res[i].method, ref.res[i].method);
            assert_int_equal(j.res[i].quality, ref.res[i].quality);
        }
        assert_mod_equal(&j.auto_seg, &ref.auto_seg);
        assert_mod_equal(&j.chord, &ref.chord);
        assert_mod_equal(&j.regression, &ref.regression);
        assert_mod_equal(&j.force_window, &ref.force_window);
        assert_int_equal(j.zero_nm, ref.zero_nm);
        assert_int_equal(j.toe_detected, ref.toe_detected);
        assert_int_equal(j.break_tick, ref.break_tick);
        if (budget == 1)
            calls_at_1 = calls;
        if (budget == ANALYSIS_JOB_UNITS_PER_TICK)
            calls_at_tick = calls;
        assert_true(budget == 1 || calls <= calls_prev); /* a larger budget never takes more calls */
        if (budget > 1 && calls == calls_prev && budget > calls_at_1)
            break; /* no phase has more units than this: every cut has been made */
        calls_prev = calls;
    }
    /* one unit a call: one call a unit, a few hundred of them */
    assert_true(calls_at_1 > 300);
    return calls_at_tick;
}

static void test_job_cut_at_every_budget_gives_the_same_results(void **state)
{
    (void)state;
    static analysis_t a;
    samples_t s;
    struct {
        curve_fn F;
        double break_mN;
        int n_max;
        uint8_t modulus_method, toe;
    } cases[] = {
        { linear, 10900, 20000, ANALYSIS_MODULUS_CHORD, ANALYSIS_TOE_OFF },
        { bilinear_dip, 8000, 40000, ANALYSIS_MODULUS_REGRESSION, ANALYSIS_TOE_OFF },  /* local-maximum yield */
        { bilinear, 9000, 40000, ANALYSIS_MODULUS_CHORD, ANALYSIS_TOE_OFF },           /* offset yield */
        { bilinear, 9000, 40000, ANALYSIS_MODULUS_AUTO_SEGMENT, ANALYSIS_TOE_OFF },    /* its offset line */
        { toe, 10900, 20000, ANALYSIS_MODULUS_FORCE_WINDOW, ANALYSIS_TOE_ALWAYS },     /* the toe line below the join */
        { toe, 10900, 20000, ANALYSIS_MODULUS_REGRESSION, ANALYSIS_TOE_DETECTED },
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        analysis_cfg_t cfg = method();
        cfg.modulus_method = cases[k].modulus_method;
        cfg.toe_compensation = cases[k].toe;
        pull_open(&a, &cfg, cases[k].F, V_NM, cases[k].break_mN, 0.3, cases[k].n_max, &s);
        uint32_t calls = check_job_at_every_budget(&a);
        analysis_finish(&a, PROTO_METHOD_BREAK_SHARP);
        print_message("case %zu: modulus %d kPa, %u calls of %u units\n", k, a.res[PROTO_RES_MODULUS].value, calls,
                      ANALYSIS_JOB_UNITS_PER_TICK);
        /* the results are real ones: every curve's linear part is 15 N/mm, 75 MPa */
        assert_rel(value(a.res, PROTO_RES_MODULUS), 75000, 0.01);
        /* within the BROKEN state's 100 ticks, or soon after */
        assert_true(calls > 20 && calls < 250);
        samples_free(&s);
    }
}

/* ---- the curves -------------------------------------------------------------------- */
static void test_linear_brittle(void **state)
{
    (void)state;
    static analysis_t a;
    samples_t s;
    analysis_cfg_t cfg = method();
    pull(&a, &cfg, linear, V_NM, 10900, 0.3, 20000, &s);
    ref_t r = reference(&s, &cfg);
    check_modulus(a.res, &r, 75000);
    check_break(a.res, &r, 10900 / 0.015);
    /* no yield: no maximum before the break, the offset line never meets it */
    assert_false(r.yield);
    assert_int_equal(a.res[PROTO_RES_YIELD_STRESS].method, PROTO_METHOD_OFFSET);
    assert_int_equal(a.res[PROTO_RES_YIELD_STRESS].quality & PROTO_QUALITY_VALID, 0);
    /* the line goes through the origin: a toe offset of about nothing */
    assert_near(value(a.res, PROTO_RES_TOE_OFFSET), r.toe_nm, 100);
    assert_near(r.toe_nm, 0, 100);
    /* quality: strain from crosshead travel less the compliance; the chord's
     * window starts at 0.37 N, below the 1 N verified from; the force
     * window's does not */
    uint8_t xq = PROTO_QUALITY_VALID | PROTO_QUALITY_CROSSHEAD | PROTO_QUALITY_COMPLIANCE;
    assert_int_equal(a.res[PROTO_RES_STRAIN_AT_BREAK].quality, xq);
    assert_int_equal(a.res[PROTO_RES_MODULUS_CHORD].quality, xq | PROTO_QUALITY_BELOW_RANGE);
    assert_int_equal(a.res[PROTO_RES_MODULUS_FORCE_WINDOW].quality, xq);
    assert_int_equal(a.res[PROTO_RES_PEAK_FORCE].quality, PROTO_QUALITY_VALID);
    samples_free(&s);
}

static void test_bilinear_with_a_yield_dip(void **state)
{
    (void)state;
    static analysis_t a;
    samples_t s;
    analysis_cfg_t cfg = method();
    pull(&a, &cfg, bilinear_dip, V_NM, 8000, 0.3, 40000, &s);
    ref_t r = reference(&s, &cfg);
    check_modulus(a.res, &r, 75000);
    check_yield(a.res, &r, PROTO_METHOD_LOCAL_MAXIMUM, 6000, 400000);
    check_break(a.res, &r, 420000 + 2600 / 0.002);
    assert_int_equal(a.res[PROTO_RES_YIELD_STRESS].quality, PROTO_QUALITY_VALID);
    /* the auto segment kept to the rise before the yield */
    assert_true(a.auto_seg.x_end_nm <= 400000);
    samples_free(&s);
}

static void test_bilinear_offset_yield(void **state)
{
    (void)state;
    static analysis_t a;
    samples_t s;
    analysis_cfg_t cfg = method();
    pull(&a, &cfg, bilinear, V_NM, 9000, 0.3, 40000, &s);
    ref_t r = reference(&s, &cfg);
    check_modulus(a.res, &r, 75000);
    /* 15 (x - 100 um) = 6000 + 3 (x - 400 um): x = 525 um, 6375 mN */
    check_yield(a.res, &r, PROTO_METHOD_OFFSET, 6375, 525000);
    check_break(a.res, &r, 400000 + 3000 / 0.003);
    samples_free(&s);
}

/* A 0.2 mm grip-slip toe: compensated, every modulus is the linear part's and
 * strains count from where its line meets zero force. */
static void test_toe_compensation(void **state)
{
    (void)state;
    static analysis_t a;
    samples_t s;
    analysis_cfg_t cfg = method();
    cfg.toe_compensation = true;
    pull(&a, &cfg, toe, V_NM, 10900, 0.3, 20000, &s);
    ref_t r = reference(&s, &cfg);
    print_message("toe offset %d nm (ref %.0f, known %.0f)\n", a.res[PROTO_RES_TOE_OFFSET].value, r.toe_nm, TOE_NM);
    assert_rel(value(a.res, PROTO_RES_TOE_OFFSET), r.toe_nm, FW_REL);
    assert_rel(r.toe_nm, TOE_NM, KNOWN_REL);
    check_modulus(a.res, &r, 75000);
    check_break(a.res, &r, 10900 / 0.015);
    uint8_t zq = PROTO_QUALITY_VALID | PROTO_QUALITY_CROSSHEAD | PROTO_QUALITY_COMPLIANCE | PROTO_QUALITY_TOE;
    assert_int_equal(a.res[PROTO_RES_STRAIN_AT_BREAK].quality, zq);
    assert_int_equal(a.res[PROTO_RES_ELONGATION_AT_BREAK].quality, zq);
    assert_true(a.res[PROTO_RES_MODULUS_CHORD].quality & PROTO_QUALITY_TOE);
    assert_false(a.res[PROTO_RES_MODULUS_AUTO_SEGMENT].quality & PROTO_QUALITY_TOE);
    samples_free(&s);

    /* without compensation the chord sits in the toe: far from the modulus,
     * and the strain at break carries the slip */
    cfg.toe_compensation = false;
    pull(&a, &cfg, toe, V_NM, 10900, 0.3, 20000, &s);
    print_message("uncompensated: chord %d kPa, strain at break %.4f %%\n", a.res[PROTO_RES_MODULUS_CHORD].value,
                  a.res[PROTO_RES_STRAIN_AT_BREAK].value * 1e-4);
    assert_true(value(a.res, PROTO_RES_MODULUS_CHORD) < 0.5 * 75000);
    assert_true(value(a.res, PROTO_RES_STRAIN_AT_BREAK) > 1.2 * (10900 / 0.015) / L0_UM * 1e3);
    assert_false(a.res[PROTO_RES_STRAIN_AT_BREAK].quality & PROTO_QUALITY_TOE);
    samples_free(&s);
}

/* A linear curve to 10.896 N that falls to zero over 2.5 um (30 readings at
 * 5 mm/min): the fall is the fracture, not the dip after a maximum (ISO 527
 * reports no yield for a specimen that breaks without one), and the break
 * point is where the fall starts, the last sample the specimen carried whole:
 * its force is the peak's, not one from inside the fall. On the 100 N cell
 * (0.3 mN) and with the 10 kN cell's 20 mN of noise; and a fall over 25 um
 * (300 readings), so long that a few record points lie in it: the curve the
 * methods read ends before them (else the offset line meets the fall). */
static void test_brittle_fall_is_no_yield(void **state)
{
    (void)state;
    static analysis_t a;
    const struct { double noise_mN, fall_nm; int32_t capacity_N; } cases[] = {
        { 0.3, 2500, 100 }, { 20.0, 2500, 10000 }, { 0.3, 25000, 100 },
    };
    for (int k = 0; k < 3; k++) {
        samples_t s;
        analysis_cfg_t cfg = method();
        cfg.capacity_N = cases[k].capacity_N;
        pull_fall(&a, &cfg, linear, V_NM, 10896, cases[k].fall_nm, cases[k].noise_mN, 20000, &s);
        ref_t r = reference(&s, &cfg);
        print_message("%.1f mN noise, fall %.1f um: yield %s (%s), force at break %d mN (last whole sample: "
                      "filtered %.0f mN), peak %d mN; curve %u of %u record points\n",
                      cases[k].noise_mN, cases[k].fall_nm * 1e-3,
                      a.res[PROTO_RES_YIELD_STRESS].quality & PROTO_QUALITY_VALID ? "valid" : "none",
                      proto_method_name(a.res[PROTO_RES_YIELD_STRESS].method),
                      a.res[PROTO_RES_FORCE_AT_BREAK].value, s.ff[s.n - 1], a.res[PROTO_RES_PEAK_FORCE].value,
                      rec_points_through(&a.rec, (uint32_t)s.n), a.rec.count);
        assert_false(r.yield);
        assert_int_equal(a.res[PROTO_RES_YIELD_STRESS].method, PROTO_METHOD_OFFSET);
        assert_int_equal(a.res[PROTO_RES_YIELD_STRESS].quality & PROTO_QUALITY_VALID, 0);
        assert_int_equal(a.res[PROTO_RES_FORCE_AT_YIELD].quality & PROTO_QUALITY_VALID, 0);
        if (cases[k].noise_mN < 1) /* a chord end on the 10 kN cell carries 0.3 % of noise (test_noise_is_no_yield) */
            check_modulus(a.res, &r, 75000);
        check_break(a.res, &r, 10896 / 0.015);
        assert_rel(value(a.res, PROTO_RES_FORCE_AT_BREAK), s.ff[s.n - 1], FW_REL);
        assert_true(a.res[PROTO_RES_FORCE_AT_BREAK].value <= a.res[PROTO_RES_PEAK_FORCE].value);
        samples_free(&s);
    }
}

/* The default toe_compensation (2: where a toe is detected). The 0.2 mm toe
 * reaches into the ISO window (the straight run starts after 0.05 %, its
 * line meets zero force right of the curve's start): compensated, and said
 * so: TOE on toe_offset (detected) and on what is measured from its zero.
 * The linear curve has no toe: nothing compensated, no TOE anywhere. With
 * toe_compensation=0 the toe is still reported as detected, not compensated. */
static void test_toe_compensated_when_detected(void **state)
{
    (void)state;
    static analysis_t a;
    samples_t s;
    analysis_cfg_t cfg = method();
    cfg.toe_compensation = param_table[PARAM_TOE_COMPENSATION].def;
    pull(&a, &cfg, toe, V_NM, 10900, 0.3, 20000, &s);
    ref_t r = reference(&s, &cfg);
    print_message("default, 0.2 mm toe: chord %d kPa, toe offset %d nm (quality 0x%02x), strain at break %.4f %%\n",
                  a.res[PROTO_RES_MODULUS_CHORD].value, a.res[PROTO_RES_TOE_OFFSET].value,
                  a.res[PROTO_RES_TOE_OFFSET].quality, a.res[PROTO_RES_STRAIN_AT_BREAK].value * 1e-4);
    assert_true(r.toe_detected && r.compensated);
    assert_true(a.res[PROTO_RES_TOE_OFFSET].quality & PROTO_QUALITY_TOE);
    assert_rel(value(a.res, PROTO_RES_TOE_OFFSET), r.toe_nm, FW_REL);
    check_modulus(a.res, &r, 75000);
    check_break(a.res, &r, 10900 / 0.015);
    const int from_zero[] = { PROTO_RES_MODULUS, PROTO_RES_MODULUS_CHORD, PROTO_RES_MODULUS_REGRESSION,
                              PROTO_RES_STRAIN_AT_BREAK, PROTO_RES_ELONGATION_AT_BREAK, PROTO_RES_ELONGATION_AT_PEAK };
    for (int i = 0; i < 6; i++)
        assert_true(a.res[from_zero[i]].quality & PROTO_QUALITY_TOE);
    samples_free(&s);

    pull(&a, &cfg, linear, V_NM, 10900, 0.3, 20000, &s);
    r = reference(&s, &cfg);
    assert_false(r.toe_detected);
    check_modulus(a.res, &r, 75000);
    check_break(a.res, &r, 10900 / 0.015);
    for (int i = 0; i < PROTO_RES_COUNT; i++)
        assert_int_equal(a.res[i].quality & PROTO_QUALITY_TOE, 0);
    samples_free(&s);

    cfg.toe_compensation = 0;
    pull(&a, &cfg, toe, V_NM, 10900, 0.3, 20000, &s);
    assert_true(a.res[PROTO_RES_TOE_OFFSET].quality & PROTO_QUALITY_TOE); /* detected ... */
    assert_int_equal(a.res[PROTO_RES_STRAIN_AT_BREAK].quality & PROTO_QUALITY_TOE, 0); /* ... not compensated */
    assert_int_equal(a.res[PROTO_RES_MODULUS_CHORD].quality & PROTO_QUALITY_TOE, 0);
    assert_true(value(a.res, PROTO_RES_MODULUS_CHORD) < 0.5 * 75000);
    samples_free(&s);
}

/* Ten minutes at 5 mm/min (600 000 samples): the record stays 256 points, its
 * head still resolves the modulus window and the results still agree. */
static void test_record_bounded_over_a_long_test(void **state)
{
    (void)state;
    static analysis_t a;
    samples_t s;
    analysis_cfg_t cfg = method();
    pull(&a, &cfg, bilinear, V_NM, 1e9, 0.3, 600000, &s);
    print_message("record: %u samples in %u points, head %u points of 2^%u samples, tail 2^%u\n", a.rec.samples,
                  a.rec.count, a.rec.head, a.rec.head_shift, a.rec.shift);
    assert_int_equal(a.rec.samples, s.n);
    assert_true(a.rec.count <= REC_POINTS);
    assert_true(a.rec.head >= REC_POINTS / 4 && a.rec.head <= REC_POINTS / 2);
    assert_true(a.chord.points >= MOD_MIN_POINTS && a.regression.points >= MOD_MIN_POINTS);
    assert_true(sizeof a.rec.pt == REC_POINTS * 8);
    ref_t r = reference(&s, &cfg);
    check_modulus(a.res, &r, 75000);
    check_yield(a.res, &r, PROTO_METHOD_OFFSET, 6375, 525000);
    samples_free(&s);
}

/* A window crossed in fewer than MOD_MIN_POINTS samples: not valid, and said
 * why; a window beyond the break: not valid, not FEW_POINTS. */
static void test_too_few_points_and_beyond_the_break(void **state)
{
    (void)state;
    static analysis_t a;
    samples_t s;
    analysis_cfg_t cfg = method();
    pull(&a, &cfg, linear, 25000, 10900, 0.3, 1000, &s); /* 1500 mm/min: the 0.2 % window in 4 samples */
    const analysis_result_t *c = &a.res[PROTO_RES_MODULUS_CHORD];
    assert_int_equal(c->method, PROTO_METHOD_CHORD);
    assert_int_equal(c->quality & (PROTO_QUALITY_VALID | PROTO_QUALITY_FEW_POINTS), PROTO_QUALITY_FEW_POINTS);
    assert_int_equal(c->value, 0);
    assert_int_equal(a.res[PROTO_RES_MODULUS].quality, c->quality);
    samples_free(&s);

    cfg.strain_lo_ppm = 30000; /* 3 % .. 4 %: the specimen breaks at 1.45 % */
    cfg.strain_hi_ppm = 40000;
    pull(&a, &cfg, linear, V_NM, 10900, 0.3, 20000, &s);
    c = &a.res[PROTO_RES_MODULUS_REGRESSION];
    assert_int_equal(c->method, PROTO_METHOD_REGRESSION);
    assert_int_equal(c->quality & (PROTO_QUALITY_VALID | PROTO_QUALITY_FEW_POINTS), 0);
    assert_true(a.res[PROTO_RES_MODULUS_FORCE_WINDOW].quality & PROTO_QUALITY_VALID);
    samples_free(&s);
}

/* The 10 kN cell's 20 mN rms at 1 N: the running maximum of noise is no yield. */
static void test_noise_is_no_yield(void **state)
{
    (void)state;
    static analysis_t a;
    samples_t s;
    analysis_cfg_t cfg = method();
    cfg.capacity_N = 10000;
    for (int speed = 1; speed <= 10; speed *= 10) { /* 5 and 0.5 mm/min */
        pull(&a, &cfg, linear, V_NM / speed, 10900, 20.0, 200000, &s);
        assert_true(!a.yield_found || a.yield_tick > a.break_tick); /* only the fracture's own dip */
        assert_int_equal(a.res[PROTO_RES_YIELD_STRESS].method, PROTO_METHOD_OFFSET);
        /* and the modulus from 10 mN-noisy points still holds to 1 % */
        assert_rel(value(a.res, PROTO_RES_MODULUS_AUTO_SEGMENT), 75000, 0.01);
        samples_free(&s);
    }
}

/* ---- the integer tools ------------------------------------------------------------- */
static uint64_t rng = 0x9E3779B97F4A7C15ULL;
static int64_t rnd64(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (int64_t)rng >> (rng % 62); /* every magnitude */
}

static void test_fit_scale_against_int128(void **state)
{
    (void)state;
    for (int i = 0; i < 200000; i++) {
        int64_t a = rnd64(), b = rnd64(), c = rnd64();
        uint8_t p = (uint8_t)(rng % 64), q = (uint8_t)((rng >> 8) % 64);
        if (c == 0)
            continue;
        __int128 num = (__int128)a * b, den = (__int128)c;
        int64_t got = fit_scale(a, b, p, c, q);
        /* the exact quotient, where it is representable without overflow */
        unsigned __int128 un = num < 0 ? -(unsigned __int128)num : (unsigned __int128)num;
        unsigned __int128 ud = den < 0 ? -(unsigned __int128)den : (unsigned __int128)den;
        if (p && (un >> (127 - p)))
            continue; /* would not fit 128 bits: fit_scale saturates, checked below */
        un <<= p;
        ud <<= q;
        unsigned __int128 qq = un / ud, rr = un % ud;
        if (rr >= ud - rr)
            qq++;
        bool neg = (num < 0) != (den < 0) && un != 0;
        __int128 want;
        if (neg)
            want = qq > ((unsigned __int128)1 << 63) ? INT64_MIN : -(__int128)qq;
        else
            want = qq > (unsigned __int128)INT64_MAX ? INT64_MAX : (__int128)qq;
        if ((int64_t)want != got)
            fail_msg("fit_scale(%lld, %lld, %u, %lld, %u) = %lld, want %lld", (long long)a, (long long)b, p,
                     (long long)c, q, (long long)got, (long long)want);
    }
    assert_int_equal(fit_scale(INT64_MAX, INT64_MAX, 10, 1, 0), INT64_MAX);
    assert_int_equal(fit_scale(INT64_MIN, INT64_MAX, 10, 1, 0), INT64_MIN);
    assert_int_equal(fit_scale(5, 1, 0, 2, 0), 3);   /* 2.5: away from zero */
    assert_int_equal(fit_scale(-5, 1, 0, 2, 0), -3);
    assert_int_equal(fit_scale(7, 1, 0, 0, 0), 0);   /* no divisor */
    for (int i = 0; i < 20000; i++) {
        int64_t na = rnd64() >> 4, da = (rnd64() >> 4) | 1, nb = rnd64() >> 4, db = (rnd64() >> 4) | 1;
        if (da < 0)
            da = -da;
        if (db < 0)
            db = -db;
        __int128 l = (__int128)na * db, r = (__int128)nb * da;
        assert_int_equal(fit_slope_cmp(na, da, nb, db), (l > r) - (l < r));
        if (na > 0 && nb > 0) {
            __int128 d = l > r ? l - r : r - l;
            assert_int_equal(fit_slopes_agree(na, da, nb, db, 3), d * 8 <= l + r);
        }
    }
}

/* Least squares in a frame: exact sums, the slope against doubles, for
 * spans below and far above 2^22 (shifted frames). */
static void test_fit_line_frames(void **state)
{
    (void)state;
    const double spans[] = { 1e3, 4e6, 1.5e9 };
    for (int k = 0; k < 3; k++) {
        double xs = spans[k], slope = 0.0137;
        fit_frame_t fr = fit_frame(-1000, (int32_t)(xs - 1000), -50, (int32_t)(slope * xs + 50));
        fit_sums_t s = { 0 };
        double x[256], f[256];
        for (int i = 0; i < 256; i++) {
            x[i] = llround(-1000 + xs * i / 255);
            f[i] = llround(slope * (x[i] + 1000) + 50 * gauss() / 6);
            fit_add(&s, &fr, (int32_t)llround(x[i]), (int32_t)f[i]);
        }
        fit_line_t l;
        assert_true(fit_line(&s, &fr, &l));
        ref_line_t r = ls(x, f, 0, 256);
        print_message("span %.0f nm: shifts %u/%u, slope %.9f (ref %.9f)\n", xs, fr.x_shift, fr.f_shift,
                      l.k_q40 / 1099511627776.0, r.k);
        assert_rel(l.k_q40 / 1099511627776.0, r.k, xs < 1e4 ? 1e-6 : 1e-5);
        assert_near(fit_f_at(&l, 0), line_at(&r, 0), 1.0 + fabs(r.k) * (1 << fr.x_shift));
    }
    /* the modulus of 15 N/mm in 1/256 mN units on 50 mm / 10 mm^2: 75 MPa */
    assert_int_equal(fit_modulus_kPa((int64_t)llround(0.015 * 256 * 1099511627776.0), 8, 50000, 10000000), 75000);
}

/* ---- the method parameters ------------------------------------------------------------ */
static void test_method_parameters_refused(void **state)
{
    (void)state;
    assert_int_equal(analysis_window_check(500, 2500, 1000, 5000), ANALYSIS_CFG_OK);
    assert_int_equal(analysis_window_check(2500, 2500, 1000, 5000), ANALYSIS_CFG_STRAIN_WINDOW);
    assert_int_equal(analysis_window_check(500, 2500, 6000, 5000), ANALYSIS_CFG_FORCE_WINDOW);
    analysis_cfg_t cfg = method();
    cfg.modulus_method = 5;
    assert_int_equal(analysis_cfg_check(&cfg), ANALYSIS_CFG_METHOD);

    /* out of the table's range: the SDO server aborts and changes nothing */
    param_reset();
    sdo_t sdo;
    sdo_init(&sdo);
    struct { param_id_t id; int32_t v; uint32_t abort; } bad[] = {
        { PARAM_MODULUS_METHOD, 5, PROTO_SDO_ABORT_RANGE_HIGH },
        { PARAM_MODULUS_METHOD, 0, PROTO_SDO_ABORT_RANGE_LOW },
        { PARAM_TOE_COMPENSATION, 3, PROTO_SDO_ABORT_RANGE_HIGH },
        { PARAM_YIELD_DIP_PCT_X100, 0, PROTO_SDO_ABORT_RANGE_LOW },
        { PARAM_MODULUS_STRAIN_HI_PPM, 500001, PROTO_SDO_ABORT_RANGE_HIGH },
        { PARAM_YIELD_OFFSET_PPM, -1, PROTO_SDO_ABORT_RANGE_LOW },
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        struct can_frame req, reply;
        proto_sdo_t m = { PROTO_SDO_CCS_DOWNLOAD, param_table[bad[i].id].od_index, 0, (uint32_t)bad[i].v };
        proto_encode_sdo(&req, PROTO_ID_SDO_RX(PROTO_NODE_CONTROLLER), &m);
        int32_t before = param_get(bad[i].id);
        assert_int_equal(sdo_handle(&sdo, &req, false, &reply), SDO_REPLIED);
        proto_sdo_t ans;
        assert_int_equal(proto_decode_sdo(&reply, PROTO_ID_SDO_TX(PROTO_NODE_CONTROLLER), &ans), PROTO_OK);
        assert_int_equal(ans.command, PROTO_SDO_ABORT);
        assert_int_equal(ans.data, bad[i].abort);
        assert_int_equal(param_get(bad[i].id), before);
    }
}

/* Crossed windows, each in range: every download is taken (the console writes
 * one at a time), START is refused with its reason, nothing moves; set right,
 * START is taken. */
static void test_start_refused_with_crossed_windows(void **state)
{
    (void)state;
    fw_boot();
    fw_steps(10);
    fw_send_sdo(PROTO_SDO_CCS_DOWNLOAD, param_table[PARAM_MODULUS_STRAIN_LO_PPM].od_index, 0, 3000);
    fw_step();
    assert_int_equal(ctl_view()->sdo_downloads, 1);
    uint32_t refused = ctl_view()->commands_refused;
    fw_send_cmd(PROTO_CMD_START, 0);
    fw_step();
    assert_int_equal(ctl_view()->state, PROTO_STATE_IDLE);
    assert_int_equal(ctl_view()->commands_refused, refused + 1);
    assert_int_equal(ctl_view()->last_refusal, SEQ_REFUSED_METHOD);
    assert_false(hal_mock.drive_enable);
    fw_send_sdo(PROTO_SDO_CCS_DOWNLOAD, param_table[PARAM_MODULUS_STRAIN_HI_PPM].od_index, 0, 5000);
    fw_step();
    fw_send_cmd(PROTO_CMD_START, 0);
    fw_step();
    assert_int_equal(ctl_view()->state, PROTO_STATE_TARE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_linear_brittle),
        cmocka_unit_test(test_job_cut_at_every_budget_gives_the_same_results),
        cmocka_unit_test(test_bilinear_with_a_yield_dip),
        cmocka_unit_test(test_bilinear_offset_yield),
        cmocka_unit_test(test_toe_compensation),
        cmocka_unit_test(test_record_bounded_over_a_long_test),
        cmocka_unit_test(test_too_few_points_and_beyond_the_break),
        cmocka_unit_test(test_noise_is_no_yield),
        cmocka_unit_test(test_fit_scale_against_int128),
        cmocka_unit_test(test_fit_line_frames),
        cmocka_unit_test(test_method_parameters_refused),
        cmocka_unit_test(test_start_refused_with_crossed_windows),
        /* last: the noise of the tests before stays as it was */
        cmocka_unit_test(test_brittle_fall_is_no_yield),
        cmocka_unit_test(test_toe_compensated_when_detected),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
