/* test_run.c - whole virtual tests in lockstep, judged on the plant's ground truth.
 *
 * Controller, plant and console run as `tensile run` runs them; the test watches
 * the plant's truth (what really happened to the crosshead and the specimen) and
 * compares it with what the firmware reported over the bus. */
#include <stdarg.h>              /* cmocka */
#include <stddef.h>              /* cmocka */
#include <setjmp.h>              /* cmocka */
#include <cmocka.h>
#include <math.h>                /* fabs */
#include <stdlib.h>              /* malloc */
#include <string.h>              /* strcpy */
#include "dem_core/dumbbell.h"   /* dumbbell_compliance */
#include "firmware/controller.h" /* ctl_view */
#include "firmware/params.h"     /* param_get */
#include "firmware/safety.h"     /* SAFETY_BIT */
#include "hal/hal_sim.h"         /* hal_sim_stats */
#include "host/lockstep/run.h"   /* run_* */
#include "tests/test_util.h"     /* assert_near, assert_rel */
#include "proto/proto_text.h"    /* proto_*_name */

static run_t run;

static void open_run(run_config_t *cfg)
{
    char err[512];
    if (run_open(&run, cfg, NULL, err, sizeof err) != 0)
        fail_msg("run_open: %s", err);
}

static void set(run_config_t *cfg, const char *kv)
{
    char err[512];
    if (settings_assign(&cfg->settings, kv, err, sizeof err) != 0)
        fail_msg("%s", err);
}

static double result(const run_t *r, int index)
{
    assert_true(r->console.have_result[index]);
    const proto_result_t *res = &r->console.results[index];
    assert_true(res->quality & PROTO_QUALITY_VALID);
    return res->value;
}

/* The elastic specimen on a 100 N load cell (its 10.9 N peak is inside the
 * verified range): speed, peak, break, return, strength and stiffness. */
static void test_elastic_specimen(void **state)
{
    (void)state;
    static run_config_t cfg;
    run_config_defaults(&cfg);
    strcpy(cfg.specimen, "elastic");
    set(&cfg, "load_cell_capacity_n=100");
    open_run(&cfg);

    const double speed_m_per_s = 5e-3 / 60.0;
    /* least squares of true crosshead position against time during PULL */
    double n = 0, st = 0, sx = 0, stt = 0, stx = 0, t0 = -1;
    double true_peak_n = 0, fracture_s = -1, stopped_s = -1;
    double start_position_m = run.plant.truth.position_m;
    for (bool more = true; more;) {
        more = run_tick(&run);
        const plant_truth_t *t = plant_truth(&run.plant);
        const ctl_view_t *v = ctl_view();
        if (t->force_n > true_peak_n)
            true_peak_n = t->force_n;
        if (v->state == PROTO_STATE_PULL && t->fracture_time_s < 0) {
            if (t0 < 0)
                t0 = t->time_s;
            double tt = t->time_s - t0;
            n++, st += tt, sx += t->position_m, stt += tt * tt, stx += tt * t->position_m;
        }
        if (t->fracture_time_s >= 0 && fracture_s < 0)
            fracture_s = t->fracture_time_s;
        if (fracture_s >= 0 && stopped_s < 0 && fabs(t->velocity_m_per_s) < 0.01 * speed_m_per_s &&
            !v->drive_enable)
            stopped_s = t->time_s;
    }
    assert_int_equal(run.console.phase, CONSOLE_DONE);

    /* movement accuracy: the machine's +/-0.02 %, the aim 0.002 % */
    double slope = (n * stx - st * sx) / (n * stt - st * st);
    double pull_s = n * 1e-3;
    print_message("pull %.2f s, true speed %.7f mm/min (error %.6f %%)\n", pull_s, slope * 6e4,
                  100.0 * (slope / speed_m_per_s - 1.0));
    assert_true(pull_s > 5.0);
    assert_rel(slope, speed_m_per_s, 2e-5);

    /* peak force: the firmware's against the specimen's true peak, 0.5 % */
    double peak_n = result(&run, PROTO_RES_PEAK_FORCE) * 1e-3;
    print_message("peak: true %.4f N, reported %.4f N\n", true_peak_n, peak_n);
    assert_rel(peak_n, true_peak_n, 5e-3);
    assert_false(run.console.results[PROTO_RES_PEAK_FORCE].quality & PROTO_QUALITY_BELOW_RANGE);
    /* the true peak is the specimen's strength times its neck area */
    dumbbell_t g = settings_geometry(&run.cfg.settings);
    assert_rel(true_peak_n, 1.09e6 * dumbbell_neck_area(&g), 1e-3);
    assert_rel(result(&run, PROTO_RES_TENSILE_STRENGTH) * 1e-6, 1.09, 5e-3);

    /* break detected and the crosshead stopped within 10 ms of fracture */
    assert_true(fracture_s > 0);
    assert_true(stopped_s > 0);
    print_message("fracture at %.3f s, crosshead stopped %.1f ms later\n", fracture_s,
                  (stopped_s - fracture_s) * 1e3);
    assert_true(stopped_s - fracture_s <= 10e-3 + 1e-9);

    /* back at the start position at the end */
    print_message("end position %.1f nm from the start\n", (run.plant.truth.position_m - start_position_m) * 1e9);
    assert_near(run.plant.truth.position_m, start_position_m, 2e-6);

    /* elongation at break: the true specimen elongation plus grip slip (the
     * firmware has no extensometer: crosshead minus frame compliance) */
    double elong_mm = result(&run, PROTO_RES_ELONGATION_AT_BREAK) * 1e-6;
    /* the grips' slip (toe 0.05 mm, seat force 0.3 N) reaches into the ISO
     * window, so by default (toe_compensation 2) it is compensated: measured
     * from where the linear part meets zero force, the elongation is the
     * specimen's own, F / k (the frame's compliance, which the firmware
     * knows, is not in it either). From the end of the preload (0.1 N, where
     * extension is zeroed) it would be (F - 0.1 N) / k plus the slip after it. */
    double k_spec = 1.0 / dumbbell_compliance(&g, 60e6);
    double f_brk = result(&run, PROTO_RES_FORCE_AT_BREAK) * 1e-3;
    double expect_mm = f_brk / k_spec * 1e3;
    print_message("elongation at break %.4f mm (toe compensated), expected about %.4f mm\n", elong_mm, expect_mm);
    assert_true(run.console.results[PROTO_RES_ELONGATION_AT_BREAK].quality & PROTO_QUALITY_TOE);
    assert_rel(elong_mm, expect_mm, 0.005);
    run_close(&run);
}

/* Ten minutes of pull on a specimen that does not break: every minute the
 * crosshead travels the set distance, with no drift. At 5 mm/min a minute is
 * exactly one leadscrew turn (2^20 counts), so the loop's state repeats each
 * minute; 7 mm/min (1.4 turns) has no such luck and is checked too. */
static void ten_minute_pull(double speed_mm_per_min)
{
    static run_config_t cfg;
    char kv[64];
    run_config_defaults(&cfg);
    strcpy(cfg.specimen, "elastic");
    set(&cfg, "specimen_strength_mpa=1000");
    snprintf(kv, sizeof kv, "speed_mm_per_min=%g", speed_mm_per_min);
    set(&cfg, kv);
    set(&cfg, "travel_max_mm=100");
    open_run(&cfg);
    double t0 = -1, p0 = 0, minute_start = 0, worst = 0, first = 0, last = 0;
    int minute = 0;
    while (minute < 10 && run_tick(&run)) {
        const plant_truth_t *t = plant_truth(&run.plant);
        if (ctl_view()->state != PROTO_STATE_PULL)
            continue;
        if (t0 < 0) {
            t0 = t->time_s;
            p0 = minute_start = t->position_m;
            continue;
        }
        if (t->time_s - t0 >= 60.0 * (minute + 1) - 1e-9) {
            double err_mm = (t->position_m - minute_start) * 1e3 - speed_mm_per_min;
            if (minute == 0)
                first = err_mm;
            last = err_mm;
            if (fabs(err_mm) > fabs(worst))
                worst = err_mm;
            minute_start = t->position_m;
            minute++;
        }
    }
    assert_int_equal(minute, 10);
    assert_int_equal(ctl_view()->state, PROTO_STATE_PULL);
    double total_err_mm = (run.plant.truth.position_m - p0) * 1e3 - 10.0 * speed_mm_per_min;
    print_message("10 min at %g mm/min: total %+.1f nm, worst minute %+.1f nm, drift first->last minute %+.1f nm\n",
                  speed_mm_per_min, total_err_mm * 1e6, worst * 1e6, (last - first) * 1e6);
    double travel_mm = 10.0 * speed_mm_per_min;
    assert_near(total_err_mm, 0.0, travel_mm * 2e-5);      /* 0.002 % over ten minutes */
    assert_near(worst, 0.0, speed_mm_per_min * 2e-5);      /* and in every minute */
    assert_near(last - first, 0.0, speed_mm_per_min * 1e-5); /* no drift */
    run_close(&run);
}

static void test_ten_minute_pull(void **state)
{
    (void)state;
    ten_minute_pull(5.0);
    ten_minute_pull(7.0);
}

/* The curve the console recorded: force against extension has the specimen's
 * stiffness above the toe. */
static double fx_n, fsx, fsy, fsxx, fsxy;
static void collect(void *ctx, const console_sample_t *s)
{
    (void)ctx;
    if (s->state == PROTO_STATE_PULL && s->force_n > 3.0 && s->force_n < 9.0) {
        fx_n++, fsx += s->extension_mm, fsy += s->force_n;
        fsxx += s->extension_mm * s->extension_mm, fsxy += s->extension_mm * s->force_n;
    }
}

static void test_curve_stiffness(void **state)
{
    (void)state;
    static run_config_t cfg;
    run_config_defaults(&cfg);
    strcpy(cfg.specimen, "elastic");
    set(&cfg, "load_cell_capacity_n=100");
    char err[512];
    console_events_t ev = { .sample = collect };
    fx_n = fsx = fsy = fsxx = fsxy = 0;
    assert_int_equal(run_open(&run, &cfg, &ev, err, sizeof err), 0);
    while (run_tick(&run)) {
    }
    assert_int_equal(run.console.phase, CONSOLE_DONE);
    assert_true(fx_n > 1000);
    double k_n_per_mm = (fx_n * fsxy - fsx * fsy) / (fx_n * fsxx - fsx * fsx);
    dumbbell_t g = settings_geometry(&run.cfg.settings);
    double k_true = 1.0 / dumbbell_compliance(&g, 60e6) * 1e-3;
    print_message("curve stiffness %.4f N/mm, specimen %.4f N/mm\n", k_n_per_mm, k_true);
    assert_rel(k_n_per_mm, k_true, 0.01);
    assert_int_equal(run.console.stats.telemetry_lost, 0);
    assert_int_equal(run.console.stats.malformed, 0);
    run_close(&run);
}

/* A fault: from the tick its cause exists in the plant (the E-stop pressed,
 * the crosshead past a limit, the timeout of a lost node expired, ...), the
 * controller's drive command is off within 2 ticks, the plant's power stage
 * follows, and the console gets the fault's own EMCY code. */
typedef struct {
    const char *name;
    const char *sets[4];
    uint16_t emcy;
    double cause_at_s;       /* >= 0: the cause exists from this plant time on */
    double cause_position_m; /* > 0: the cause exists once the crosshead is here */
    long ticks_allowed;      /* 0: 2 ticks */
} fault_case_t;

static void run_fault(const fault_case_t *fc)
{
    static run_config_t cfg;
    run_config_defaults(&cfg);
    strcpy(cfg.specimen, "elastic");
    for (int i = 0; i < 4 && fc->sets[i]; i++)
        set(&cfg, fc->sets[i]);
    open_run(&cfg);
    long cause_tick = -1, off_tick = -1, power_off_tick = -1, tick = 0;
    for (bool more = true; more && tick < 60000;) {
        more = run_tick(&run);
        tick++;
        const plant_truth_t *t = plant_truth(&run.plant);
        const ctl_view_t *v = ctl_view();
        bool cause = (fc->cause_at_s >= 0 && t->time_s >= fc->cause_at_s - 1e-9) ||
                     (fc->cause_position_m > 0 && t->position_m >= fc->cause_position_m);
        if (cause_tick < 0 && cause) {
            assert_true(v->drive_enable); /* the motor was running when it struck */
            cause_tick = tick;
        }
        if (cause_tick >= 0 && off_tick < 0 && !v->drive_enable)
            off_tick = tick;
        if (off_tick >= 0 && power_off_tick < 0 && !t->drive_enabled)
            power_off_tick = tick;
    }
    assert_true(cause_tick > 0);
    assert_true(off_tick > 0);
    print_message("%s: cause at %.3f s, drive command off %ld tick(s) later, EMCY 0x%04X (%s)\n", fc->name,
                  cause_tick * 1e-3, off_tick - cause_tick, run.console.status.fault_code,
                  proto_emcy_name(run.console.status.fault_code));
    assert_true(off_tick - cause_tick <= (fc->ticks_allowed ? fc->ticks_allowed : 2));
    assert_true(power_off_tick > 0 && power_off_tick - off_tick <= 1);
    assert_int_equal(run.console.phase, CONSOLE_FAILED);
    /* the fault's code (the first cause by precedence) in STATUS and the
     * controller; a second cause may add an EMCY of its own after it */
    assert_int_equal(run.console.status.fault_code, fc->emcy);
    assert_int_equal(ctl_view()->fault_code, fc->emcy);
    assert_true(run.console.stats.emcys >= 1);
    /* the motor really stopped: a few ticks on, the crosshead is at rest */
    for (int i = 0; i < 20; i++)
        run_tick(&run);
    assert_near(run.plant.truth.velocity_m_per_s, 0.0, 1e-12);
    run_close(&run);
}

static void test_fault_estop(void **state)
{
    (void)state;
    fault_case_t fc = { "estop", { "fault_estop_at_s=2", NULL }, PROTO_EMCY_ESTOP, 2.0, 0, 0 };
    run_fault(&fc);
}

static void test_fault_overload(void **state)
{
    (void)state;
    fault_case_t fc = { "overload", { "fault_force_spike_at_s=2", NULL }, PROTO_EMCY_OVERLOAD, 2.0, 0, 0 };
    run_fault(&fc);
}

static void test_fault_soft_travel_limit(void **state)
{
    (void)state;
    fault_case_t fc = { "soft travel limit", { "travel_max_mm=0.3", "specimen_strength_mpa=100", NULL },
                        PROTO_EMCY_TRAVEL_LIMIT, -1, 0.3e-3, 0 };
    run_fault(&fc);
}

static void test_fault_limit_switch(void **state)
{
    (void)state;
    /* the upper switch at 0.25 mm, inside the soft limit: the switch trips */
    fault_case_t fc = { "limit switch", { "limit_upper_mm=0.25", "specimen_strength_mpa=100", NULL },
                        PROTO_EMCY_TRAVEL_LIMIT, -1, 0.25e-3, 0 };
    run_fault(&fc);
}

static void test_fault_heartbeat(void **state)
{
    (void)state;
    /* the last heartbeat goes out at 1.9 s; the consumer time is 300 ms */
    fault_case_t fc = { "lost heartbeat", { "fault_heartbeat_stop_at_s=2", NULL }, PROTO_EMCY_HEARTBEAT,
                        1.9 + 0.3, 0, 0 };
    run_fault(&fc);
}

static void test_fault_sensor_frames(void **state)
{
    (void)state;
    /* the frames stop at 2 s; the fault is "no sample for sensor_timeout_ms =
     * 5 ms", so the drive may run 5 ticks longer, then has 2 ticks to stop */
    fault_case_t fc = { "lost sensor frames", { "fault_sensor_stop_at_s=2", NULL }, PROTO_EMCY_SENSOR_LOST,
                        2.0, 0, 5 + 2 };
    run_fault(&fc);
}

static void test_fault_stall(void **state)
{
    (void)state;
    /* jammed at 2 s; the following error reaches 0.1 mm after 1.2 s at 5 mm/min */
    fault_case_t fc = { "stall", { "fault_jam_at_s=2", NULL }, PROTO_EMCY_STALL, 2.0 + 1.2, 0, 0 };
    run_fault(&fc);
}


static void test_fault_host_lost(void **state)
{
    (void)state;
    /* the console goes silent at 2 s, its last heartbeat went out just
     * before; the controller's consumer time is 500 ms: 2.5 s, then 2 ticks */
    fault_case_t fc = { "host lost", { "fault_host_stop_at_s=2", NULL }, PROTO_EMCY_HOST_LOST, 2.0 + 0.5, 0,
                        2 };
    run_fault(&fc);
}

static void test_fault_sensor_frames_wrong_length(void **state)
{
    (void)state;
    /* 7-byte SENSOR frames from 2 s: they do not decode, so no sample is
     * fresh; as frames lost: 5 ticks, then 2 */
    fault_case_t fc = { "sensor frames of the wrong length", { "fault_sensor_corrupt_at_s=2", NULL },
                        PROTO_EMCY_SENSOR_LOST, 2.0, 0, 5 + 2 };
    run_fault(&fc);
    assert_true(run.plant_node.stats.sensor_corrupted >= 5);
}

static void test_fault_sensor_values_out_of_range(void **state)
{
    (void)state;
    /* the ADC at its rail and the encoder 2^30 counts on: both seen in the
     * tick, the rail first by precedence, the jump's EMCY after it */
    fault_case_t fc = { "sensor values out of range",
                        { "fault_sensor_corrupt_at_s=2", "fault_sensor_corrupt_mode=2", NULL },
                        PROTO_EMCY_SENSOR_RANGE, 2.0, 0, 0 };
    run_fault(&fc);
    assert_true(ctl_view()->fault_causes & SAFETY_BIT(SAFETY_ENCODER) ||
                run.console.last_emcy.code == PROTO_EMCY_ENCODER);
}

static void test_fault_adc_saturated(void **state)
{
    (void)state;
    fault_case_t fc = { "ADC saturated", { "fault_adc_saturate_at_s=2", NULL }, PROTO_EMCY_SENSOR_RANGE, 2.0, 0,
                        0 };
    run_fault(&fc);
    assert_true(run.plant.truth.adc_fault);
}

static void test_fault_adc_open_circuit(void **state)
{
    (void)state;
    fault_case_t fc = { "ADC open circuit", { "fault_adc_open_at_s=2", NULL }, PROTO_EMCY_SENSOR_RANGE, 2.0, 0,
                        0 };
    run_fault(&fc);
    assert_int_equal(run.plant.sensors.adc_counts, -8388608);
}

static void test_fault_encoder_stuck(void **state)
{
    (void)state;
    /* the count freezes at 2 s while the crosshead goes on at 5 mm/min: the
     * following error reaches 0.1 mm within 1.2 s, which bounds the travel
     * the controller cannot see */
    fault_case_t fc = { "encoder stuck", { "fault_encoder_stuck_at_s=2", NULL }, PROTO_EMCY_STALL, 2.0, 0, 1200 + 2 };
    run_fault(&fc);
    assert_true(run.plant.truth.encoder_stuck);
}

/* Faults that cut the controller off from the drive (bus-off, a burst of lost
 * frames, a reset): its command cannot reach the drive, so the drive's own
 * watchdog (drive_watchdog_ms, 3) must stop the motor: the power stage off
 * within watchdog + 1 ticks of the cause, the crosshead at rest soon after. */
static long plant_power_off_after(const char *const sets[], double cause_at_s)
{
    static run_config_t cfg;
    run_config_defaults(&cfg);
    strcpy(cfg.specimen, "elastic");
    for (int i = 0; sets[i]; i++)
        set(&cfg, sets[i]);
    open_run(&cfg);
    long cause_tick = -1, off_tick = -1, tick = 0;
    for (bool more = true; more && tick < 60000;) {
        more = run_tick(&run);
        tick++;
        const plant_truth_t *t = plant_truth(&run.plant);
        if (cause_tick < 0 && t->time_s >= cause_at_s - 1e-9) {
            assert_true(t->drive_enabled); /* the motor was running when it struck */
            cause_tick = tick;
        }
        if (cause_tick >= 0 && off_tick < 0 && !t->drive_enabled)
            off_tick = tick;
    }
    assert_true(cause_tick > 0 && off_tick > 0);
    run_settle(&run, NULL);
    assert_near(run.plant.truth.velocity_m_per_s, 0.0, 1e-12);
    assert_false(run.plant.truth.drive_enabled);
    assert_int_equal(run.console.phase, CONSOLE_FAILED);
    return off_tick - cause_tick;
}

static void test_fault_bus_off(void **state)
{
    (void)state;
    const char *const sets[] = { "fault_bus_off_at_s=2", "fault_bus_off_ms=100", NULL };
    long n = plant_power_off_after(sets, 2.0);
    print_message("bus-off: drive power off %ld ticks after, EMCY 0x%04X once back\n", n, ctl_view()->fault_code);
    assert_true(n <= 3 + 1);
    /* reported when back on the bus, first of its causes */
    assert_int_equal(ctl_view()->fault_code, PROTO_EMCY_BUS_OFF);
    assert_int_equal(run.console.status.fault_code, PROTO_EMCY_BUS_OFF);
    assert_true(hal_sim_stats()->bus_off_lost > 0);
    run_close(&run);
}

static void test_fault_bus_burst(void **state)
{
    (void)state;
    const char *const sets[] = { "fault_bus_drop_at_s=2", "fault_bus_drop_ms=50", NULL };
    long n = plant_power_off_after(sets, 2.0);
    print_message("50 ms burst: drive power off %ld ticks after, EMCY 0x%04X\n", n, ctl_view()->fault_code);
    assert_true(n <= 3 + 1);
    assert_int_equal(ctl_view()->fault_code, PROTO_EMCY_SENSOR_LOST);
    assert_true(run.bus.dropped > 50 * 2); /* SYNC, DRIVE_CMD, telemetry: the controller's alone */
    run_close(&run);
}

static void test_fault_controller_reset(void **state)
{
    (void)state;
    const char *const sets[] = { "fault_controller_reset_at_s=2", "fault_controller_reset_ms=50", NULL };
    long n = plant_power_off_after(sets, 2.0);
    print_message("controller reset: drive power off %ld ticks after\n", n);
    assert_true(n <= 3 + 1);
    assert_int_equal(run.console.stats.controller_resets, 1);
    assert_non_null(strstr(run.console.error, "controller reset"));
    assert_true(run.plant_ticks_without_sync >= 50); /* the machine went on while it was down */
    run_close(&run);
}

/* Random loss: at 1 % the test completes and its results are the clean run's
 * within 0.5 %; at 10 % three drive commands in a row are lost within about
 * a second (1e-3 a tick), the drive's watchdog stops it, and the controller
 * reports drive_fault. Seeded: the same frames are lost every run. */
static void test_bus_random_loss(void **state)
{
    (void)state;
    static run_config_t cfg;
    double clean[2], lossy[2];
    for (int k = 0; k < 2; k++) {
        run_config_defaults(&cfg);
        strcpy(cfg.specimen, "elastic");
        if (k == 1)
            set(&cfg, "fault_bus_drop_pct=1");
        open_run(&cfg);
        while (run_tick(&run)) {
        }
        assert_int_equal(run.console.phase, CONSOLE_DONE);
        double *r = k ? lossy : clean;
        r[0] = run.console.results[PROTO_RES_PEAK_FORCE].value;
        r[1] = run.console.results[PROTO_RES_MODULUS].value;
        if (k == 1) {
            print_message("1 %% loss: %u frames lost, %u telemetry samples missed, peak %.0f mN (clean %.0f)\n",
                          run.bus.dropped, run.console.stats.telemetry_lost, r[0], clean[0]);
            assert_true(run.bus.dropped > 300); /* of about 44 000 */
            assert_true(run.console.stats.telemetry_lost > 0);
        }
        run_close(&run);
    }
    assert_rel(lossy[0], clean[0], 0.005);
    assert_rel(lossy[1], clean[1], 0.005);

    run_config_defaults(&cfg);
    strcpy(cfg.specimen, "elastic");
    set(&cfg, "fault_bus_drop_pct=10");
    open_run(&cfg);
    while (run_tick(&run)) {
    }
    run_settle(&run, NULL);
    print_message("10 %% loss: %s\n", run.console.error);
    assert_int_equal(run.console.phase, CONSOLE_FAILED);
    assert_near(run.plant.truth.velocity_m_per_s, 0.0, 1e-12);
    assert_false(run.plant.truth.drive_enabled);
    assert_true(ctl_view()->fault_code == PROTO_EMCY_DRIVE_FAULT || ctl_view()->fault_code == PROTO_EMCY_SENSOR_LOST);
    run_close(&run);
}

/* A rogue node on the bus (its own port, node 5) sends START and JOG on the
 * command id before the console's test and during it: nothing moves for it
 * (the plant's truth), each gets refused_not_authorized on the bus, and the
 * console's test runs as if it were not there. */
static void test_rogue_node_moves_nothing(void **state)
{
    (void)state;
    static run_config_t cfg;
    run_config_defaults(&cfg);
    strcpy(cfg.specimen, "elastic");
    open_run(&cfg);
    can_port_t *rogue = can_mem_port_open(&run.bus, "rogue");
    assert_non_null(rogue);
    struct can_frame f;
    for (int i = 0; i < 20; i++) /* booted, the console still configuring */
        run_tick(&run);
    proto_encode_host_cmd(&f, &(proto_host_cmd_t){ .command = PROTO_CMD_JOG, .argument = 1000000, .source = 5 });
    assert_int_equal(can_send(rogue, &f), CAN_OK);
    for (int i = 0; i < 10; i++)
        run_tick(&run);
    assert_near(run.plant.truth.velocity_m_per_s, 0.0, 0.0);
    assert_false(run.plant.truth.drive_enabled);
    proto_encode_host_cmd(&f, &(proto_host_cmd_t){ .command = PROTO_CMD_START, .source = 5 });
    assert_int_equal(can_send(rogue, &f), CAN_OK);
    for (int i = 0; i < 10; i++)
        run_tick(&run);
    assert_false(run.plant.truth.drive_enabled);
    int refusals = 0;
    while (can_recv(rogue, &f) == CAN_OK) {
        proto_emcy_t m;
        if (f.can_id == PROTO_ID_EMCY(PROTO_NODE_CONTROLLER) &&
            proto_decode_emcy(&f, PROTO_NODE_CONTROLLER, &m) == PROTO_OK &&
            m.code == PROTO_EMCY_REFUSED(PROTO_REFUSED_NOT_AUTHORIZED))
            refusals++;
    }
    assert_int_equal(refusals, 2);
    /* mid-pull, a rogue JOG backwards changes nothing in the pull */
    while (run_tick(&run) && run.console.phase != CONSOLE_RUNNING) {
    }
    for (int i = 0; i < 1000; i++)
        run_tick(&run);
    double v = run.plant.truth.velocity_m_per_s;
    proto_encode_host_cmd(&f, &(proto_host_cmd_t){ .command = PROTO_CMD_JOG, .argument = -1000000, .source = 5 });
    can_send(rogue, &f);
    for (int i = 0; i < 10; i++)
        run_tick(&run);
    assert_rel(run.plant.truth.velocity_m_per_s, v, 0.01); /* still the pull at 5 mm/min */
    while (run_tick(&run)) {
        while (can_recv(rogue, &f) == CAN_OK) { /* its queue must not fill */
        }
    }
    assert_int_equal(run.console.phase, CONSOLE_DONE);
    assert_int_equal(ctl_view()->commands_foreign, 3);
    run_close(&run);
}

/* The host on another node id (host_node_id = 9): the console sends its
 * commands and heartbeat as node 9 (0x709), the controller downloads the id,
 * follows it, and the test completes; node 3 is then a stranger. */
static void test_host_on_another_node_id(void **state)
{
    (void)state;
    static run_config_t cfg;
    run_config_defaults(&cfg);
    strcpy(cfg.specimen, "elastic");
    set(&cfg, "host_node_id=9");
    open_run(&cfg);
    while (run_tick(&run)) {
    }
    assert_int_equal(run.console.phase, CONSOLE_DONE);
    assert_int_equal(param_get(PARAM_HOST_NODE_ID), 9);
    assert_true(ctl_view()->host_heartbeats > 50);
    assert_int_equal(ctl_view()->commands_foreign, 0);
    run_close(&run);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_elastic_specimen),     cmocka_unit_test(test_ten_minute_pull),
        cmocka_unit_test(test_curve_stiffness),
        cmocka_unit_test(test_fault_estop),          cmocka_unit_test(test_fault_overload),
        cmocka_unit_test(test_fault_soft_travel_limit), cmocka_unit_test(test_fault_limit_switch),
        cmocka_unit_test(test_fault_heartbeat),      cmocka_unit_test(test_fault_sensor_frames),
        cmocka_unit_test(test_fault_stall),
        cmocka_unit_test(test_fault_host_lost),      cmocka_unit_test(test_fault_sensor_frames_wrong_length),
        cmocka_unit_test(test_fault_sensor_values_out_of_range), cmocka_unit_test(test_fault_adc_saturated),
        cmocka_unit_test(test_fault_adc_open_circuit), cmocka_unit_test(test_fault_encoder_stuck),
        cmocka_unit_test(test_fault_bus_off),        cmocka_unit_test(test_fault_bus_burst),
        cmocka_unit_test(test_fault_controller_reset), cmocka_unit_test(test_bus_random_loss),
        cmocka_unit_test(test_rogue_node_moves_nothing), cmocka_unit_test(test_host_on_another_node_id),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
