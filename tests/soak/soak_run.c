/* soak_run.c - back-to-back lockstep tests with random fault plans, in one process.
 *
 * Usage: soak_run SECONDS [SEED]
 * Runs whole tests (`tensile run` in lockstep: controller, plant, console on
 * the in-process bus) one after the other for SECONDS of wall time, each with
 * a plan drawn from SEED: the elastic specimen (now and then the DEM), a
 * random fault of the table at a random moment or none, random frame loss
 * (0..3 %) now and then. After every test it checks what must always hold:
 *   - the test ended (completed, or failed with a reason), and after the
 *     settling time the crosshead is at rest with the drive off;
 *   - every frame is accounted for: each one sent was lost to the loss model,
 *     or reached every other node (received, overrun, or still queued);
 *   - a test that completed has its results;
 * and the process's resident memory after each test: it must not grow once
 * the first 100 tests have warmed the allocator (the DEM specimens of other seeds, other sizes, leave the heap a little larger the first times) (a leak in run_open/run_close,
 * the specimen or the DEM would). Prints a line per test and the totals as
 * `soak: NAME VALUE UNIT`; exits 1 at the first broken rule. Not in make
 * test: `make soak` (tools/soak.sh) runs it with the UDP soak. */
#include <stdbool.h>           /* bool */
#include <stdint.h>            /* uint64_t */
#include <stdio.h>             /* printf, fopen */
#include <stdlib.h>            /* strtoull, exit */
#include <string.h>            /* strcpy */
#include <time.h>              /* clock_gettime */
#include "host/lockstep/run.h" /* run_* */
#include "lib/rng.h"           /* rng_t */

static run_t run;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* Resident set in kB, from /proc/self/statm (pages). */
static long rss_kb(void)
{
    FILE *f = fopen("/proc/self/statm", "r");
    long size = 0, resident = 0;
    if (f == NULL)
        return -1;
    if (fscanf(f, "%ld %ld", &size, &resident) != 2)
        resident = -1;
    fclose(f);
    return resident < 0 ? -1 : resident * 4;
}

static void set(run_config_t *cfg, const char *kv)
{
    char err[512];
    if (settings_assign(&cfg->settings, kv, err, sizeof err) != 0) {
        fprintf(stderr, "soak: %s: %s\n", kv, err);
        exit(2);
    }
}

/* The faults a plan draws from: key (its time set to the draw), or NULL. */
static const char *const faults[] = {
    NULL, NULL, NULL, /* a clean test now and then */
    "fault_estop_at_s", "fault_jam_at_s", "fault_heartbeat_stop_at_s", "fault_sensor_stop_at_s",
    "fault_force_spike_at_s", "fault_drive_at_s", "fault_adc_saturate_at_s", "fault_adc_open_at_s",
    "fault_encoder_stuck_at_s", "fault_sensor_corrupt_at_s", "fault_bus_drop_at_s", "fault_bus_off_at_s",
    "fault_controller_reset_at_s", "fault_host_stop_at_s",
};

typedef struct {
    char text[256];
} plan_t;

static plan_t draw_plan(rng_t *r, run_config_t *cfg, uint64_t n)
{
    plan_t p = { "" };
    run_config_defaults(cfg);
    cfg->seed = n + 1;
    cfg->max_time_s = 60.0;
    bool dem = rng_next_u64(r) % 10 == 0;
    strcpy(cfg->specimen, dem ? "dem" : "elastic");
    int len = snprintf(p.text, sizeof p.text, "%s seed %llu", cfg->specimen, (unsigned long long)cfg->seed);
    const char *fault = faults[rng_next_u64(r) % (sizeof faults / sizeof faults[0])];
    char kv[128];
    if (fault != NULL) {
        double at = 0.5 + 8.0 * rng_uniform(r);
        snprintf(kv, sizeof kv, "%s=%.3f", fault, at);
        set(cfg, kv);
        if (strcmp(fault, "fault_sensor_corrupt_at_s") == 0 && rng_next_u64(r) % 2)
            set(cfg, "fault_sensor_corrupt_mode=2");
        len += snprintf(p.text + len, sizeof p.text - (size_t)len, ", %s", kv);
    }
    if (rng_next_u64(r) % 4 == 0) {
        snprintf(kv, sizeof kv, "fault_bus_drop_pct=%.2f", 3.0 * rng_uniform(r));
        set(cfg, kv);
        snprintf(p.text + len, sizeof p.text - (size_t)len, ", %s", kv);
    }
    return p;
}

static int broken(const char *plan, const char *rule)
{
    printf("soak: FAILED after %s: %s\n", plan, rule);
    return 1;
}

/* Every frame sent was lost to the loss model or reached every other port
 * (taken, overrun there, or still waiting): exactly (sent - lost) x (ports - 1)
 * arrivals in all. */
static bool frames_accounted(const can_mem_bus_t *bus, uint64_t *sent_total)
{
    uint64_t sent = 0, arrived = 0;
    for (uint32_t i = 0; i < bus->port_count; i++) {
        const can_port_t *p = &bus->ports[i];
        sent += p->stats.tx_frames;
        arrived += (uint64_t)p->stats.rx_frames + p->stats.rx_overruns + can_mem_pending(p);
    }
    *sent_total = sent;
    return arrived == (sent - bus->dropped) * (bus->port_count - 1);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: soak_run SECONDS [SEED]\n");
        return 2;
    }
    const double seconds = strtod(argv[1], NULL);
    rng_t rng;
    rng_seed(&rng, argc > 2 ? strtoull(argv[2], NULL, 10) : 1);
    const double t0 = now_s();
    uint64_t tests = 0, completed = 0, failed = 0, frames = 0, dropped = 0;
    double machine_s = 0.0;
    long rss_warm = -1, rss_max = 0;
    static run_config_t cfg;
    while (now_s() - t0 < seconds) {
        plan_t plan = draw_plan(&rng, &cfg, tests);
        char err[512];
        if (run_open(&run, &cfg, NULL, err, sizeof err) != 0)
            return broken(plan.text, err);
        while (run_tick(&run)) {
        }
        bool done = run.console.phase == CONSOLE_DONE;
        if (!console_finished(&run.console))
            return broken(plan.text, "the test did not end within 60 s of machine time");
        run_settle(&run, NULL);
        /* a completed test ends in the tick IDLE is reported: its drive
         * command (0, off) reaches the drive at the next SYNC, or, lost on a
         * lossy bus, at one of the next (IDLE sends it every tick) */
        for (int k = 0; done && k < 50; k++)
            (void)run_tick(&run);
        const plant_truth_t *t = plant_truth(&run.plant);
        if (t->velocity_m_per_s != 0.0 || t->drive_enabled)
            return broken(plan.text, "the crosshead is not at rest with the drive off after the test");
        if (done && !run.console.results_complete)
            return broken(plan.text, "a completed test without its results");
        uint64_t sent = 0;
        if (!frames_accounted(&run.bus, &sent))
            return broken(plan.text, "frames unaccounted for on the bus");
        frames += sent;
        dropped += run.bus.dropped;
        machine_s += run_time_s(&run);
        completed += done;
        failed += !done;
        run_close(&run);
        tests++;
        long rss = rss_kb();
        if (rss > rss_max)
            rss_max = rss;
        if (tests == 100)
            rss_warm = rss;
        printf("soak: test %llu: %s: %s, rss %ld kB\n", (unsigned long long)tests, plan.text,
               done ? "completed" : run.console.error, rss);
        fflush(stdout);
    }
    long rss_end = rss_kb();
    printf("soak: lockstep_tests %llu tests\n", (unsigned long long)tests);
    printf("soak: lockstep_completed %llu tests\nsoak: lockstep_failed_on_a_fault %llu tests\n",
           (unsigned long long)completed, (unsigned long long)failed);
    printf("soak: lockstep_machine_time %.0f s\nsoak: lockstep_wall_time %.0f s\n", machine_s, now_s() - t0);
    printf("soak: lockstep_frames %llu frames\nsoak: lockstep_frames_lost_by_plan %llu frames\n",
           (unsigned long long)frames, (unsigned long long)dropped);
    printf("soak: lockstep_rss_after_100_tests %ld kB\nsoak: lockstep_rss_end %ld kB\nsoak: lockstep_rss_max %ld kB\n",
           rss_warm, rss_end, rss_max);
    /* Growth: after the warm-up, the end may not exceed the warm figure by
     * more than 1 MB (the allocator's own slack), however many tests ran. */
    if (rss_warm > 0 && rss_end > rss_warm + 1024) {
        printf("soak: FAILED: resident memory grew from %ld kB after 100 tests to %ld kB\n", rss_warm, rss_end);
        return 1;
    }
    if (tests < 100)
        printf("soak: note: fewer than 100 tests, memory growth not judged\n");
    return 0;
}
