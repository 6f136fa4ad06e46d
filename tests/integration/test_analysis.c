/* test_analysis.c - the analysis through the whole machine: known curves as CSV specimens, a grip-slip toe, bad input.
 *
 * The curves of tests/analysis_ref.h go into CSV files and through drive,
 * grips, load cell and firmware (`--specimen csv:FILE`, a 100 N cell so that
 * the forces are inside its verified range, grips that do not slip). The
 * reference is computed here from the plant's ground truth at every sample
 * the firmware took (the specimen's elongation plus the grips' slip: what the
 * firmware's crosshead travel less the frame's compliance measures), by the
 * double-precision code of analysis_ref.h: every result within 0.1 % of it,
 * and it within 1 % of the curve's known value. Then the elastic specimen
 * with a 0.2 mm grip toe: compensated, modulus and strain within 1 % of the
 * toe-free machine's; a default run (the default grips' toe compensated by
 * default); a brittle fall over 30 readings. And what must be refused: bad
 * CSV files (the error names the line), out-of-range and crossed method
 * parameters. */
#include <stdarg.h>              /* cmocka */
#include <stddef.h>              /* cmocka */
#include <setjmp.h>              /* cmocka */
#include <cmocka.h>
#include <math.h>                /* fabs */
#include <stdio.h>               /* fopen, fprintf */
#include <stdlib.h>              /* mkstemp, malloc */
#include <string.h>              /* strstr, strcpy */
#include <unistd.h>              /* unlink */
#include "dem_core/dumbbell.h"   /* dumbbell_compliance */
#include "firmware/controller.h" /* ctl_view */
#include "host/lockstep/run.h"   /* run_* */
#include "tests/analysis_ref.h"  /* the reference, the curves, the checks */
#include "tests/test_util.h"     /* assert_rel */

static run_t run;
static char csv_path[64];

/* The curve as a CSV file: force at every micrometre of elongation up to u_end. */
static const char *write_curve(curve_fn F, double u_end_nm)
{
    strcpy(csv_path, "/tmp/test_analysis_XXXXXX");
    int fd = mkstemp(csv_path);
    assert_true(fd >= 0);
    FILE *fp = fdopen(fd, "w");
    fprintf(fp, "# analytic curve for test_analysis\nelongation_mm,force_n\n");
    for (double u = 0; u < u_end_nm + 0.5; u += 1000)
        fprintf(fp, "%.6f,%.9f\n", u * 1e-6, F(u) * 1e-3);
    fclose(fp);
    return csv_path;
}

static void write_text(const char *text)
{
    strcpy(csv_path, "/tmp/test_analysis_XXXXXX");
    int fd = mkstemp(csv_path);
    assert_true(fd >= 0);
    FILE *fp = fdopen(fd, "w");
    fputs(text, fp);
    fclose(fp);
}

static void set(run_config_t *cfg, const char *kv)
{
    char err[512];
    if (settings_assign(&cfg->settings, kv, err, sizeof err) != 0)
        fail_msg("%s", err);
}

/* The firmware's test method, as the run's settings give it (for the reference). */
static analysis_cfg_t method_of(const settings_t *s)
{
    return (analysis_cfg_t){
        .neck_width_um = s->fw[PARAM_NECK_WIDTH_UM], .thickness_um = s->fw[PARAM_THICKNESS_UM],
        .gauge_length_um = s->fw[PARAM_GAUGE_LENGTH_UM], .capacity_N = s->fw[PARAM_CAPACITY_N],
        .verified_min_pct_x100 = s->fw[PARAM_VERIFIED_MIN_PCT_X100],
        .compliance_nm_per_kN = s->fw[PARAM_FRAME_COMPLIANCE_NM_PER_KN],
        .activation_mN = s->fw[PARAM_BREAK_ACTIVATION_MN], .modulus_method = (uint8_t)s->fw[PARAM_MODULUS_METHOD],
        .strain_lo_ppm = s->fw[PARAM_MODULUS_STRAIN_LO_PPM], .strain_hi_ppm = s->fw[PARAM_MODULUS_STRAIN_HI_PPM],
        .force_lo_mN = s->fw[PARAM_MODULUS_FORCE_LO_MN], .force_hi_mN = s->fw[PARAM_MODULUS_FORCE_HI_MN],
        .toe_compensation = (uint8_t)s->fw[PARAM_TOE_COMPENSATION],
        .yield_dip_pct_x100 = s->fw[PARAM_YIELD_DIP_PCT_X100], .yield_offset_ppm = s->fw[PARAM_YIELD_OFFSET_PPM],
    };
}

typedef struct {
    samples_t s;       /* the truth at every sample the analysis took, from the preload's end */
    double zero_nm;    /* the truth's elongation + slip where the firmware zeroed its extension */
    analysis_result_t res[PROTO_RES_COUNT]; /* what the console received */
} machine_t;

/* One whole test. The firmware reads, in tick t, the sample the plant took at
 * the end of tick t - 1: so the truth of the previous tick is what it saw. */
static void run_machine(run_config_t *cfg, machine_t *m)
{
    char err[512];
    if (run_open(&run, cfg, NULL, err, sizeof err) != 0)
        fail_msg("run_open: %s", err);
    int cap = 200000, n = 0;
    double *x = malloc(sizeof(double) * (size_t)cap), *f = malloc(sizeof(double) * (size_t)cap);
    plant_truth_t prev = *plant_truth(&run.plant);
    bool was_pull = false, zeroed = false;
    for (bool more = true; more;) {
        more = run_tick(&run);
        const ctl_view_t *v = ctl_view();
        if (v->state == PROTO_STATE_PULL && !zeroed) {
            m->zero_nm = (prev.elongation_m + prev.slip_m) * 1e9; /* acq_zero_extension's sample */
            zeroed = true;
        }
        if (was_pull && prev.fracture_time_s < 0 && n < cap) { /* analysis_sample's sample, specimen whole */
            x[n] = (prev.elongation_m + prev.slip_m) * 1e9 - m->zero_nm;
            f[n] = prev.force_n * 1e3;
            n++;
        }
        was_pull = v->state == PROTO_STATE_PULL;
        prev = *plant_truth(&run.plant);
    }
    assert_int_equal(run.console.phase, CONSOLE_DONE);
    /* the 8-sample mean the firmware's filter takes */
    m->s = (samples_t){ n, x, f, malloc(sizeof(double) * (size_t)n) };
    for (int i = 0; i < n; i++) {
        double sum = 0;
        int k = 0;
        for (int j = i; j >= 0 && j > i - 8; j--, k++)
            sum += f[j];
        m->s.ff[i] = sum / k;
    }
    for (int i = 0; i < PROTO_RES_COUNT; i++) {
        assert_true(run.console.have_result[i]);
        const proto_result_t *r = &run.console.results[i];
        m->res[i] = (analysis_result_t){ r->value, r->method, r->quality };
    }
}

static void csv_config(run_config_t *cfg, const char *path)
{
    run_config_defaults(cfg);
    snprintf(cfg->specimen, sizeof cfg->specimen, "csv:%s", path);
    set(cfg, "load_cell_capacity_n=100");
    set(cfg, "grip_toe_mm=0");
}

/* ---- known curves through the machine ---------------------------------------------- */
static void test_linear_curve(void **state)
{
    (void)state;
    static run_config_t cfg;
    static machine_t m;
    csv_config(&cfg, write_curve(linear, 10900 / 0.015));
    run_machine(&cfg, &m);
    unlink(csv_path);
    analysis_cfg_t ac = method_of(&run.cfg.settings);
    ref_t r = reference(&m.s, &ac);
    print_message("%d samples from the truth, zero at %.0f nm\n", m.s.n, m.zero_nm);
    check_modulus(m.res, &r, 75000);
    check_break(m.res, &r, 10900 / 0.015 - m.zero_nm);
    assert_int_equal(m.res[PROTO_RES_YIELD_STRESS].quality & PROTO_QUALITY_VALID, 0);
    /* the line meets zero force where the curve does: the preload's elongation back */
    assert_near(value(m.res, PROTO_RES_TOE_OFFSET), r.toe_nm, 30);
    assert_near(r.toe_nm, -m.zero_nm, 30);
    uint8_t xq = PROTO_QUALITY_VALID | PROTO_QUALITY_CROSSHEAD | PROTO_QUALITY_COMPLIANCE;
    assert_int_equal(m.res[PROTO_RES_STRAIN_AT_BREAK].quality, xq);
    assert_int_equal(m.res[PROTO_RES_MODULUS_FORCE_WINDOW].quality, xq);
    assert_int_equal(m.res[PROTO_RES_PEAK_FORCE].quality, PROTO_QUALITY_VALID);
    samples_free(&m.s);
    run_close(&run);
}

static void test_bilinear_with_a_yield_dip(void **state)
{
    (void)state;
    static run_config_t cfg;
    static machine_t m;
    csv_config(&cfg, write_curve(bilinear_dip, 420000 + 2600 / 0.002));
    run_machine(&cfg, &m);
    unlink(csv_path);
    analysis_cfg_t ac = method_of(&run.cfg.settings);
    ref_t r = reference(&m.s, &ac);
    check_modulus(m.res, &r, 75000);
    check_yield(m.res, &r, PROTO_METHOD_LOCAL_MAXIMUM, 6000, 400000 - m.zero_nm);
    check_break(m.res, &r, 420000 + 2600 / 0.002 - m.zero_nm);
    samples_free(&m.s);
    run_close(&run);
}

static void test_bilinear_offset_yield(void **state)
{
    (void)state;
    static run_config_t cfg;
    static machine_t m;
    csv_config(&cfg, write_curve(bilinear, 400000 + 3000 / 0.003));
    run_machine(&cfg, &m);
    unlink(csv_path);
    analysis_cfg_t ac = method_of(&run.cfg.settings);
    ref_t r = reference(&m.s, &ac);
    check_modulus(m.res, &r, 75000);
    /* the chord's line is the curve's first branch wherever the zero is, so
     * the offset meets the second at u = 525 um, 6375 mN, as without a machine;
     * the firmware counts x from the preload's end, z = zero_nm: x = u - z */
    check_yield(m.res, &r, PROTO_METHOD_OFFSET, 6375, 525000 - m.zero_nm);
    check_break(m.res, &r, 1400000 - m.zero_nm);
    samples_free(&m.s);
    run_close(&run);
}

/* The toe is in the curve itself here: compensated, the firmware finds the
 * curve's own zero and its linear part. */
static void test_toe_curve_compensated(void **state)
{
    (void)state;
    static run_config_t cfg;
    static machine_t m;
    csv_config(&cfg, write_curve(toe, 10900 / 0.015 + TOE_NM));
    set(&cfg, "toe_compensation=1");
    run_machine(&cfg, &m);
    unlink(csv_path);
    analysis_cfg_t ac = method_of(&run.cfg.settings);
    ref_t r = reference(&m.s, &ac);
    print_message("toe offset %d nm (ref %.0f, known %.0f)\n", m.res[PROTO_RES_TOE_OFFSET].value, r.toe_nm,
                  TOE_NM - m.zero_nm);
    assert_rel(value(m.res, PROTO_RES_TOE_OFFSET), r.toe_nm, FW_REL);
    assert_rel(r.toe_nm, TOE_NM - m.zero_nm, KNOWN_REL);
    check_modulus(m.res, &r, 75000);
    check_break(m.res, &r, 10900 / 0.015);
    assert_true(m.res[PROTO_RES_STRAIN_AT_BREAK].quality & PROTO_QUALITY_TOE);
    samples_free(&m.s);
    run_close(&run);
}

/* A brittle specimen whose fracture takes 2.5 um (30 ms at 5 mm/min): the
 * linear curve to 10.896 N at 726.4 um, then straight down to zero. No yield
 * (the fall is no dip after a maximum), and the break point is where the fall
 * starts: force at break the peak's, elongation at break the peak's. */
static void test_brittle_fall_through_the_machine(void **state)
{
    (void)state;
    static run_config_t cfg;
    static machine_t m;
    strcpy(csv_path, "/tmp/test_analysis_XXXXXX");
    int fd = mkstemp(csv_path);
    assert_true(fd >= 0);
    FILE *fp = fdopen(fd, "w");
    fprintf(fp, "elongation_mm,force_n\n");
    for (double u = 0; u < 726000 + 0.5; u += 1000)
        fprintf(fp, "%.6f,%.9f\n", u * 1e-6, linear(u) * 1e-3);
    fprintf(fp, "0.726400,10.896\n0.728900,0\n");
    fclose(fp);
    csv_config(&cfg, csv_path);
    run_machine(&cfg, &m);
    unlink(csv_path);
    /* the truth up to the last sample before the fall */
    while (m.s.n > 0 && m.s.x[m.s.n - 1] + m.zero_nm > 726400)
        m.s.n--;
    analysis_cfg_t ac = method_of(&run.cfg.settings);
    ref_t r = reference(&m.s, &ac);
    print_message("yield %s (%s), force at break %.3f N (peak %.3f N), elongation at break %.0f nm (ref %.0f)\n",
                  m.res[PROTO_RES_YIELD_STRESS].quality & PROTO_QUALITY_VALID ? "valid" : "none",
                  proto_method_name(m.res[PROTO_RES_YIELD_STRESS].method),
                  m.res[PROTO_RES_FORCE_AT_BREAK].value * 1e-3, m.res[PROTO_RES_PEAK_FORCE].value * 1e-3,
                  (double)m.res[PROTO_RES_ELONGATION_AT_BREAK].value, r.break_nm);
    assert_false(r.yield);
    assert_int_equal(m.res[PROTO_RES_YIELD_STRESS].quality & PROTO_QUALITY_VALID, 0);
    assert_int_equal(m.res[PROTO_RES_YIELD_STRESS].method, PROTO_METHOD_OFFSET);
    check_modulus(m.res, &r, 75000);
    check_break(m.res, &r, 726400 - m.zero_nm);
    assert_rel(value(m.res, PROTO_RES_FORCE_AT_BREAK), m.s.ff[m.s.n - 1], FW_REL);
    samples_free(&m.s);
    run_close(&run);
}

/* ---- the elastic specimen with a 0.2 mm grip toe ----------------------------------- */
static void elastic(double toe_mm, bool compensate, machine_t *m)
{
    static run_config_t cfg;
    char kv[64];
    run_config_defaults(&cfg);
    strcpy(cfg.specimen, "elastic");
    set(&cfg, "load_cell_capacity_n=100");
    snprintf(kv, sizeof kv, "grip_toe_mm=%g", toe_mm);
    set(&cfg, kv);
    set(&cfg, compensate ? "toe_compensation=1" : "toe_compensation=0");
    run_machine(&cfg, m);
}

static void test_grip_toe_compensated(void **state)
{
    (void)state;
    static machine_t free_, toe_, raw;
    elastic(0.0, true, &free_);
    dumbbell_t g = settings_geometry(&run.cfg.settings);
    double k_n_per_m = 1.0 / dumbbell_compliance(&g, run.cfg.settings.hp.v[HPARAM_SPECIMEN_MODULUS_MPA] * 1e6);
    /* the specimen's stiffness as a modulus over the gauge length and the neck */
    double known_kpa = kpa(k_n_per_m * 1e-6);
    /* compensated, the elongation at break counts from zero force: F / k */
    double known_break_nm = value(free_.res, PROTO_RES_FORCE_AT_BREAK) * 1e-3 / k_n_per_m * 1e9;
    analysis_cfg_t ac = method_of(&run.cfg.settings);
    ref_t r0 = reference(&free_.s, &ac);
    check_modulus(free_.res, &r0, known_kpa);
    run_close(&run);

    elastic(0.2, true, &toe_);
    ref_t r = reference(&toe_.s, &ac);
    check_modulus(toe_.res, &r, known_kpa);
    check_break(toe_.res, &r, known_break_nm);
    double e0 = value(free_.res, PROTO_RES_MODULUS), e = value(toe_.res, PROTO_RES_MODULUS);
    double s0 = value(free_.res, PROTO_RES_STRAIN_AT_BREAK), s = value(toe_.res, PROTO_RES_STRAIN_AT_BREAK);
    print_message("0.2 mm toe, compensated: modulus %.3f MPa (no toe %.3f, specimen %.3f), strain at break %.4f %% "
                  "(no toe %.4f), toe offset %.4f mm\n",
                  e * 1e-3, e0 * 1e-3, known_kpa * 1e-3, s * 1e-4, s0 * 1e-4,
                  value(toe_.res, PROTO_RES_TOE_OFFSET) * 1e-6);
    assert_rel(e, e0, 0.01);
    assert_rel(s, s0, 0.01);
    assert_rel(e, known_kpa, 0.01);
    run_close(&run);

    /* the same toe uncompensated: the chord sits in the slip, the strain has it */
    elastic(0.2, false, &raw);
    double er = value(raw.res, PROTO_RES_MODULUS), sr = value(raw.res, PROTO_RES_STRAIN_AT_BREAK);
    print_message("uncompensated: modulus %.3f MPa, strain at break %.4f %%\n", er * 1e-3, sr * 1e-4);
    assert_true(er < 0.5 * e0);
    assert_true(sr > s0 + 0.2); /* > 20 um of slip on 50 mm: > 0.02 % = 200 ppm */
    run_close(&run);
    samples_free(&free_.s);
    samples_free(&toe_.s);
    samples_free(&raw.s);
}

/* A default run on a 100 N cell: the elastic specimen at its default 60 MPa,
 * the default grips' 0.05 mm toe (0.3 N seat force, above the 0.1 N
 * preload). The toe reaches into the ISO window, so the default
 * toe_compensation (2) compensates it and says so (TOE on toe_offset and on
 * the moduli and strains): the modulus is the specimen's stiffness as a
 * modulus over the gauge length and the neck (73.84 MPa: the dumb-bell's
 * wider ends are stiffer than the neck, which crosshead travel cannot tell
 * apart; 60 MPa would need an extensometer on the neck) within 1 %. */
static void test_default_run_toe_compensated(void **state)
{
    (void)state;
    static run_config_t cfg;
    static machine_t m;
    run_config_defaults(&cfg);
    strcpy(cfg.specimen, "elastic");
    set(&cfg, "load_cell_capacity_n=100");
    run_machine(&cfg, &m);
    dumbbell_t g = settings_geometry(&run.cfg.settings);
    double k_n_per_m = 1.0 / dumbbell_compliance(&g, run.cfg.settings.hp.v[HPARAM_SPECIMEN_MODULUS_MPA] * 1e6);
    double known_kpa = kpa(k_n_per_m * 1e-6);
    analysis_cfg_t ac = method_of(&run.cfg.settings);
    ref_t r = reference(&m.s, &ac);
    print_message("default run: modulus %.3f MPa (%s, quality 0x%02x), specimen %.3f MPa, toe offset %.4f mm "
                  "(quality 0x%02x)\n",
                  m.res[PROTO_RES_MODULUS].value * 1e-3, proto_method_name(m.res[PROTO_RES_MODULUS].method),
                  m.res[PROTO_RES_MODULUS].quality, known_kpa * 1e-3, m.res[PROTO_RES_TOE_OFFSET].value * 1e-6,
                  m.res[PROTO_RES_TOE_OFFSET].quality);
    assert_int_equal(m.res[PROTO_RES_MODULUS].method, PROTO_METHOD_CHORD);
    assert_rel(value(m.res, PROTO_RES_MODULUS), known_kpa, 0.01);
    assert_true(r.toe_detected);
    check_modulus(m.res, &r, known_kpa);
    check_break(m.res, &r, value(m.res, PROTO_RES_FORCE_AT_BREAK) * 1e-3 / k_n_per_m * 1e9);
    assert_true(m.res[PROTO_RES_TOE_OFFSET].quality & PROTO_QUALITY_TOE);
    assert_true(m.res[PROTO_RES_MODULUS].quality & PROTO_QUALITY_TOE);
    assert_true(m.res[PROTO_RES_STRAIN_AT_BREAK].quality & PROTO_QUALITY_TOE);
    samples_free(&m.s);
    run_close(&run);
}

/* RESULTS after the test: the same set again, every index once. */
static unsigned result_frames;
static void count_results(void *ctx, const can_port_t *sender, const struct can_frame *f)
{
    (void)ctx;
    (void)sender;
    result_frames += f->can_id == PROTO_ID_RESULT;
}

static void test_results_on_request(void **state)
{
    (void)state;
    static run_config_t cfg;
    static machine_t m;
    csv_config(&cfg, write_curve(linear, 10900 / 0.015));
    run_machine(&cfg, &m);
    unlink(csv_path);
    proto_result_t before[PROTO_RES_COUNT];
    memcpy(before, run.console.results, sizeof before);
    memset(run.console.have_result, 0, sizeof run.console.have_result);
    result_frames = 0;
    can_mem_set_tap(&run.bus, count_results, NULL);
    struct can_frame f;
    proto_host_cmd_t cmd = { PROTO_CMD_RESULTS, 0, PROTO_NODE_HOST };
    proto_encode_host_cmd(&f, &cmd);
    assert_int_equal(can_send(run.host_port, &f), CAN_OK);
    for (int i = 0; i < 2 * PROTO_RES_COUNT; i++)
        run_tick(&run);
    assert_int_equal(result_frames, PROTO_RES_COUNT);
    for (int i = 0; i < PROTO_RES_COUNT; i++) {
        assert_true(run.console.have_result[i]);
        assert_int_equal(run.console.results[i].value, before[i].value);
        assert_int_equal(run.console.results[i].quality, before[i].quality);
    }
    samples_free(&m.s);
    run_close(&run);
}

/* ---- refused --------------------------------------------------------------------- */
static void expect_open_error(const char *text, const char *want)
{
    static run_config_t cfg;
    char err[512];
    write_text(text);
    csv_config(&cfg, csv_path);
    int rc = run_open(&run, &cfg, NULL, err, sizeof err);
    unlink(csv_path);
    assert_int_equal(rc, -1);
    if (!strstr(err, want) || !strstr(err, csv_path))
        fail_msg("error '%s' does not name %s and say '%s'", err, csv_path, want);
    print_message("refused: %s\n", err);
}

static void test_bad_csv_curves(void **state)
{
    (void)state;
    expect_open_error("elongation_mm,force_n\n0,0\n0.1,1.5\n0.2,abc\n", "line 4, column force_n: 'abc' is not a number");
    expect_open_error("elongation_mm,force_n\n0,0\n0.2,1\n0.1,2\n", "line 4, column elongation_mm");
    expect_open_error("elongation_mm,weight_g\n0,0\n0.1,1\n", "line 1: the header needs a force column");
    expect_open_error("elongation_mm,force_n\n0,0\n0.1\n", "line 3: missing force_n");
    expect_open_error("", "empty file");
}

static void test_method_parameters_refused(void **state)
{
    (void)state;
    static run_config_t cfg;
    char err[512];
    run_config_defaults(&cfg);
    const char *bad[] = { "modulus_method=5", "modulus_method=0", "toe_compensation=3", "yield_dip_pct=0",
                          "modulus_strain_hi_pct=60", "yield_offset_pct=0.00001", "modulus_strain_lo_pct=-1" };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(settings_assign(&cfg.settings, bad[i], err, sizeof err), -1);
        print_message("--set %s: %s\n", bad[i], err);
    }
    /* each in range, crossed together: refused before anything starts */
    set(&cfg, "modulus_strain_lo_pct=0.3");
    assert_int_equal(run_open(&run, &cfg, NULL, err, sizeof err), -1);
    assert_non_null(strstr(err, "modulus_strain_lo_pct (0.3 %) must be below modulus_strain_hi_pct (0.25 %)"));
    set(&cfg, "modulus_strain_hi_pct=0.5");
    set(&cfg, "modulus_force_hi_n=0.5");
    assert_int_equal(run_open(&run, &cfg, NULL, err, sizeof err), -1);
    assert_non_null(strstr(err, "modulus_force_lo_n (1 N) must be below modulus_force_hi_n (0.5 N)"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_linear_curve),
        cmocka_unit_test(test_bilinear_with_a_yield_dip),
        cmocka_unit_test(test_bilinear_offset_yield),
        cmocka_unit_test(test_toe_curve_compensated),
        cmocka_unit_test(test_brittle_fall_through_the_machine),
        cmocka_unit_test(test_grip_toe_compensated),
        cmocka_unit_test(test_default_run_toe_compensated),
        cmocka_unit_test(test_results_on_request),
        cmocka_unit_test(test_bad_csv_curves),
        cmocka_unit_test(test_method_parameters_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
