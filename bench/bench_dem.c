/* bench_dem.c - the DEM specimen's speed: particle-steps and bond-steps per second,
 * threads, whole 5 mm/min tests to fracture, cost per step against size.
 *
 * Usage: bench_dem [--quick | --steps-only | --scaling | --instructions | --once-default]
 * Prints one line per figure, `bench: NAME VALUE UNIT`. For every instruction-set
 * path this processor has (TENSILE_SIMD forced to each; the others are reported
 * as skipped), with the path's name as the suffix:
 *   dem_particle_steps_per_s_PATH, dem_free_particle_steps_per_s_PATH (free
 *   spheres only), dem_bonds_per_s_PATH: the default specimen (0.43-0.5 mm
 *   spheres, about 2 200, of which 1 400 in the grips, as DEM codes count them),
 *   median of runs of DEM steps alone on one thread;
 *   dem_thread_speedup_2_PATH: the same steps on two threads against one;
 *   dem_realtime_factor_PATH: a whole test to fracture of the whole machine,
 *   firmware, plant and console in lockstep, the DEM on every core (its
 *   automatic thread count), machine seconds per wall second; _1core: on one;
 *   dem_5k_realtime_factor_PATH: the same for 0.33-0.37 mm spheres (about 5 300);
 *   dem_53k_realtime_factor_PATH: the first 2 s of a test of 0.15-0.17 mm
 *   spheres (about 53 000; a whole one takes minutes).
 * Then the same names without the suffix for the path auto picks, the 5k
 * model's steps on one core (the figure set beside LAMMPS), the DEM alone to
 * fracture, the cost per step at 1 000 to 107 000 particles, the ratios for
 * ten times the particles, and callgrind's instructions per step.
 * --steps-only: the step figures alone; --once-default: one whole-machine
 * test of the default specimen on one thread, printing its ticks (callgrind). */
#include <stdio.h>                      /* printf, popen */
#include <stdlib.h>                     /* qsort, exit, atol, system */
#include <string.h>                     /* strcmp, strcpy */
#include <time.h>                       /* clock_gettime */
#include "dem_core/dem.h"               /* dem_stats */
#include "dem_core/dem_specimen.h"      /* dem_specimen_* */
#include "dem_core/dumbbell.h"          /* dumbbell_default */
#include "host/lockstep/run.h"          /* run_*: the whole machine */
#include "host/specimen/specimen_dem.h" /* specimen_dem_create, specimen_dem_stats */

#define SPEED_M_PER_S (5e-3 / 60.0)

typedef struct {
    const char *name;
    double rmin_mm, rmax_mm, porosity;
    double plan_scale; /* length and widths times this (thickness kept); 0 = 1 */
} spec_t;

static const spec_t specimens[] = {
    { "default", 0.43, 0.5, 0.51, 0 },
    { "5k", 0.33, 0.37, 0.50, 0 },
};

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static dem_specimen_config_t config(const spec_t *sp)
{
    dem_specimen_config_t c;
    char err[256];
    if (dem_specimen_preset("", &c, err, sizeof err) != 0) {
        fprintf(stderr, "bench_dem: %s\n", err);
        exit(1);
    }
    c.pack.radius_min_m = sp->rmin_mm * 1e-3;
    c.pack.radius_max_m = sp->rmax_mm * 1e-3;
    c.pack.porosity = sp->porosity;
    return c;
}

static dumbbell_t geometry(const spec_t *sp)
{
    dumbbell_t g = dumbbell_default();
    double k = sp->plan_scale > 0.0 ? sp->plan_scale : 1.0;
    g.length_m *= k;
    g.end_width_m *= k;
    g.neck_width_m *= k;
    g.neck_length_m *= k;
    g.fillet_radius_m *= k;
    g.grip_distance_m *= k;
    return g;
}

static dem_specimen_t *make(const dem_specimen_config_t *c, const spec_t *sp)
{
    dumbbell_t g = geometry(sp);
    char err[256];
    dem_specimen_t *s = dem_specimen_create(&g, c, err, sizeof err);
    if (s == NULL) {
        fprintf(stderr, "bench_dem: %s\n", err);
        exit(1);
    }
    return s;
}

/* Seconds per DEM step over `ticks` ticks of the pull (after a warm-up tick). */
static double seconds_per_step(dem_specimen_t *s, long ticks, long *t)
{
    dem_specimen_pull(s, (double)++*t * SPEED_M_PER_S * 1e-3, 1e-3);
    dem_specimen_stats_t a, b;
    dem_specimen_stats(s, &a);
    double t0 = now_s();
    for (long k = 0; k < ticks; k++)
        dem_specimen_pull(s, (double)++*t * SPEED_M_PER_S * 1e-3, 1e-3);
    double wall = now_s() - t0;
    dem_specimen_stats(s, &b);
    return wall / (double)(b.steps - a.steps);
}

typedef struct {
    size_t particles, free, bonds;
    double s_per_step;
} step_figures_t;

/* Median seconds per DEM step on `threads` threads (the path: TENSILE_SIMD). */
static step_figures_t steps(const spec_t *sp, int runs, long ticks, int threads)
{
    dem_specimen_config_t c = config(sp);
    c.model.threads = threads;
    dem_specimen_t *s = make(&c, sp);
    double per[32];
    long t = 0;
    for (int r = 0; r < runs; r++)
        per[r] = seconds_per_step(s, ticks, &t);
    dem_specimen_stats_t st;
    dem_specimen_stats(s, &st);
    step_figures_t f = { st.particles, st.free, st.bonds_intact, median(per, runs) };
    dem_specimen_destroy(s);
    return f;
}

/* The figures of one specimen's steps; suffix "" or "_PATH". */
static void print_steps(const char *name, const char *suffix, const step_figures_t *f)
{
    printf("bench: dem_%s_particles%s %zu particles\n", name, suffix, f->particles);
    printf("bench: dem_%s_free_particles%s %zu particles\n", name, suffix, f->free);
    printf("bench: dem_%s_bonds%s %zu bonds\n", name, suffix, f->bonds);
    printf("bench: dem_%s_particle_steps_per_s%s %.3g particle_steps/s\n", name, suffix,
           f->particles / f->s_per_step);
    printf("bench: dem_%s_free_particle_steps_per_s%s %.3g particle_steps/s\n", name, suffix,
           f->free / f->s_per_step);
    printf("bench: dem_%s_bonds_per_s%s %.3g bond_steps/s\n", name, suffix, f->bonds / f->s_per_step);
    printf("bench: dem_%s_us_per_step%s %.1f us\n", name, suffix, f->s_per_step * 1e6);
}

/* The DEM alone pulled at 5 mm/min until it has fractured and the force is down
 * to a fifth of the peak: machine seconds per wall second. */
static void dem_only(const spec_t *sp)
{
    dem_specimen_config_t c = config(sp);
    dem_specimen_t *s = make(&c, sp);
    dem_specimen_stats_t st;
    double t0 = now_s();
    for (long t = 1; t < 60000; t++) {
        dem_specimen_pull(s, (double)t * SPEED_M_PER_S * 1e-3, 1e-3);
        dem_specimen_stats(s, &st);
        if (st.broken && st.force_n < 0.2 * st.peak_force_n)
            break;
    }
    double wall = now_s() - t0;
    printf("bench: dem_%s_realtime_factor_dem_only %.2f machine_s_per_wall_s\n", sp->name,
           st.time_s / wall);
    printf("bench: dem_%s_test_machine_time %.2f s\n", sp->name, st.time_s);
    printf("bench: dem_%s_peak_force %.2f N\n", sp->name, st.peak_force_n);
    dem_specimen_destroy(s);
}

static run_t run;

/* A whole lockstep test with the DEM specimen: firmware, plant, console, as
 * `tensile run --specimen dem` makes it (the radii and porosity set as a user
 * would). Returns the real-time factor; ticks and the DEM's share of the wall
 * time are set. */
static double whole_test(const spec_t *sp, int threads, double max_time_s, unsigned long long *ticks,
                         double *dem_share)
{
    static run_config_t cfg;
    char err[512];
    run_config_defaults(&cfg);
    const struct { hparam_id_t id; double v; } keys[4] = {
        { HPARAM_DEM_RADIUS_MIN_MM, sp->rmin_mm },
        { HPARAM_DEM_RADIUS_MAX_MM, sp->rmax_mm },
        { HPARAM_DEM_POROSITY, sp->porosity },
        { HPARAM_DEM_THREADS, threads },
    };
    for (int k = 0; k < 4; k++) {
        cfg.settings.hp.v[keys[k].id] = keys[k].v;
        cfg.settings.hp_set[keys[k].id] = true;
    }
    cfg.seed = 1;
    strcpy(cfg.specimen, "dem");
    if (max_time_s > 0.0)
        cfg.max_time_s = max_time_s;
    if (run_open(&run, &cfg, NULL, err, sizeof err) != 0) {
        fprintf(stderr, "bench_dem: %s\n", err);
        exit(1);
    }
    double t0 = now_s();
    while (run_tick(&run)) {
    }
    double wall = now_s() - t0;
    if (max_time_s <= 0.0 && run.console.phase != CONSOLE_DONE) {
        fprintf(stderr, "bench_dem: the test did not complete: %s\n", run.console.error);
        exit(1);
    }
    specimen_dem_stats_t st;
    if (specimen_dem_stats(run.specimen, &st) != 0 || (max_time_s <= 0.0 && !st.dem.broken)) {
        fprintf(stderr, "bench_dem: the DEM specimen did not fracture\n");
        exit(1);
    }
    *ticks = run.ticks;
    *dem_share = st.wall_s / wall;
    double factor = run_time_s(&run) / wall;
    run_close(&run);
    return factor;
}

static const spec_t sizes[] = {
    { "1k", 0.55, 0.60, 0.58, 0 },
    { "2k", 0.43, 0.50, 0.51, 0 },
    { "5k", 0.33, 0.37, 0.50, 0 },
    { "53k_finer", 0.1523, 0.1726, 0.50, 0 }, /* radii for ten times 5k's spheres */
    { "53k_big", 0.33, 0.37, 0.50, 3.16227766 },
    { "11k_big", 0.33, 0.37, 0.50, 1.41421356 },
    { "106k_big", 0.33, 0.37, 0.50, 4.47213595 },
};
enum { NS = sizeof sizes / sizeof sizes[0] };

/* --ticks NAME N: N ticks of one of the sizes, for callgrind (toggle on dem_step). */
static int ticks_of(const char *name, long n)
{
    for (int k = 0; k < NS; k++) {
        if (strcmp(sizes[k].name, name) != 0)
            continue;
        dem_specimen_config_t c = config(&sizes[k]);
        dem_specimen_t *s = make(&c, &sizes[k]);
        for (long t = 1; t <= n; t++)
            dem_specimen_pull(s, (double)t * SPEED_M_PER_S * 1e-3, 1e-3);
        dem_specimen_stats_t st;
        dem_specimen_stats(s, &st);
        printf("steps %llu particles %zu bonds %zu\n", (unsigned long long)st.steps, st.particles,
               st.bonds_intact);
        dem_specimen_destroy(s);
        return 0;
    }
    fprintf(stderr, "bench_dem: no size %s\n", name);
    return 1;
}

/* Instructions per DEM step (callgrind, on dem_step and all it calls) of the
 * 5 300 sphere model and of the same spheres in ten times the area:
 * these do not depend on the load of a shared machine. valgrind has no
 * AVX-512, so auto takes the AVX2 path under it (TENSILE_SIMD=scalar for the
 * reference). */
static void instructions(const char *self)
{
    if (system("command -v valgrind >/dev/null 2>&1") != 0) {
        printf("bench: SKIP dem instruction counts: valgrind not installed\n");
        return;
    }
    static const char *const which[2] = { "5k", "53k_big" };
    double per[2] = { 0, 0 }, np[2] = { 0, 0 };
    for (int w = 0; w < 2; w++) {
        char cmd[1024], line[256];
        snprintf(cmd, sizeof cmd,
                 "valgrind --tool=callgrind --callgrind-out-file=/tmp/bench_dem.cg.%d "
                 "--collect-atstart=no --toggle-collect=dem_step %s --ticks %s 4 2>/dev/null; "
                 "awk '/^(summary|totals):/ {print $2; exit}' /tmp/bench_dem.cg.%d; rm -f /tmp/bench_dem.cg.%d",
                 w, self, which[w], w, w);
        FILE *p = popen(cmd, "r");
        unsigned long long steps = 0, ir = 0;
        size_t parts = 0, bonds = 0;
        while (p != NULL && fgets(line, sizeof line, p) != NULL) {
            if (sscanf(line, "steps %llu particles %zu bonds %zu", &steps, &parts, &bonds) == 3)
                continue;
            sscanf(line, "%llu", &ir);
        }
        if (p != NULL)
            pclose(p);
        if (steps == 0 || ir == 0) {
            printf("bench: FAILED dem instruction counts (%s)\n", which[w]);
            return;
        }
        per[w] = (double)ir / (double)steps;
        np[w] = (double)parts;
        printf("bench: dem_%s_instructions_per_step %.0f instructions\n", which[w], per[w]);
        printf("bench: dem_%s_instructions_per_particle_step %.1f instructions\n", which[w],
               per[w] / np[w]);
    }
    printf("bench: dem_instruction_ratio_10x_bigger %.2f x\n", per[1] / per[0]);
}

/* Cost per step against the particle count: 1 000 to 53 000 spheres in the
 * paper's dumb-bell (finer spheres: more layers across the 2 mm, so more bonds
 * per sphere), and 5 300 against 53 000 spheres of the same size in a dumb-bell
 * ten times the area (the same packing, so the same bonds per sphere: the
 * algorithm's own scaling), and 10 700 against 107 000 (two and twenty times the
 * area: both too big to stay in the second-level cache between steps, which the
 * 5 300 sphere model does). */
static void scaling(void)
{
    enum { NS = sizeof sizes / sizeof sizes[0] };
    double us[NS] = { 0 }, n[NS] = { 0 }, nb[NS] = { 0 };
    for (int k = 0; k < NS; k++) {
        dem_specimen_config_t c = config(&sizes[k]);
        double t0 = now_s();
        dem_specimen_t *s = make(&c, &sizes[k]);
        double build = now_s() - t0;
        /* Medians of 11 windows: a window with a neighbour-list rebuild (or a
         * busy neighbour on the machine) is an outlier, not the typical step. */
        double per[11];
        long t = 0;
        long ticks = k >= 3 ? 30 : 200;
        for (int r = 0; r < 11; r++)
            per[r] = seconds_per_step(s, ticks, &t);
        dem_specimen_stats_t st;
        dem_specimen_stats(s, &st);
        us[k] = median(per, 11) * 1e6;
        n[k] = (double)st.particles;
        nb[k] = (double)st.bonds_intact;
        printf("bench: dem_%s_particles %zu particles\n", sizes[k].name, st.particles);
        printf("bench: dem_%s_us_per_step %.1f us\n", sizes[k].name, us[k]);
        printf("bench: dem_%s_ns_per_particle_step %.3g ns\n", sizes[k].name, 1e3 * us[k] / n[k]);
        printf("bench: dem_%s_ns_per_bond_step %.3g ns\n", sizes[k].name, 1e3 * us[k] / nb[k]);
        printf("bench: dem_%s_build_s %.2f s\n", sizes[k].name, build);
        dem_specimen_destroy(s);
    }
    /* Ten times the particles: the issue allows at most 12 times the time. */
    static const struct { const char *name; int small, big; } pairs[] = {
        { "10x_finer", 2, 3 },
        { "10x_bigger", 2, 4 },
        { "10x_bigger_out_of_l2", 5, 6 }, /* both beyond the 1 MB second-level cache */
    };
    for (size_t p = 0; p < sizeof pairs / sizeof pairs[0]; p++) {
        const double cost = us[pairs[p].big] / us[pairs[p].small];
        const double parts = n[pairs[p].big] / n[pairs[p].small];
        printf("bench: dem_cost_ratio_%s %.2f x\n", pairs[p].name, cost);
        printf("bench: dem_particle_ratio_%s %.2f x\n", pairs[p].name, parts);
        printf("bench: dem_bond_ratio_%s %.2f x\n", pairs[p].name,
               nb[pairs[p].big] / nb[pairs[p].small]);
    }
}

/* The figures of one instruction-set path (TENSILE_SIMD set to it): steps on
 * one and two threads, whole tests on every core and on one. */
typedef struct {
    step_figures_t one, two;
    double rt_all, rt_1core, rt_5k;
} path_figures_t;

static path_figures_t path_figures(const char *path, bool steps_only, bool quick)
{
    path_figures_t f = { 0 };
    char suffix[32];
    snprintf(suffix, sizeof suffix, "_%s", path);
    f.one = steps(&specimens[0], quick ? 3 : 7, 1000, 1);
    f.two = steps(&specimens[0], quick ? 3 : 7, 1000, 2);
    print_steps("default", suffix, &f.one);
    printf("bench: dem_particle_steps_per_s%s %.3g particle_steps/s\n", suffix,
           f.one.particles / f.one.s_per_step);
    printf("bench: dem_free_particle_steps_per_s%s %.3g particle_steps/s\n", suffix,
           f.one.free / f.one.s_per_step);
    printf("bench: dem_bonds_per_s%s %.3g bond_steps/s\n", suffix, f.one.bonds / f.one.s_per_step);
    printf("bench: dem_thread_speedup_2%s %.2f x\n", suffix, f.one.s_per_step / f.two.s_per_step);
    if (steps_only)
        return f;
    unsigned long long ticks;
    double share;
    f.rt_all = whole_test(&specimens[0], 0, 0.0, &ticks, &share);
    printf("bench: dem_realtime_factor%s %.2f machine_s_per_wall_s\n", suffix, f.rt_all);
    printf("bench: dem_whole_test_dem_share%s %.1f %%\n", suffix, 100.0 * share);
    f.rt_1core = whole_test(&specimens[0], 1, 0.0, &ticks, &share);
    printf("bench: dem_realtime_factor_1core%s %.2f machine_s_per_wall_s\n", suffix, f.rt_1core);
    f.rt_5k = whole_test(&specimens[1], 0, 0.0, &ticks, &share);
    printf("bench: dem_5k_realtime_factor%s %.2f machine_s_per_wall_s\n", suffix, f.rt_5k);
    return f;
}

/* The first two seconds of machine time of a whole test of the 53 000-sphere
 * model (a whole one takes minutes): its real-time factor on every core. */
static void big_test(const char *suffix)
{
    static const spec_t big = { "53k", 0.1523, 0.1726, 0.50, 0 };
    unsigned long long ticks;
    double share;
    const double f = whole_test(&big, 0, 2.0, &ticks, &share);
    printf("bench: dem_53k_realtime_factor%s %.2f machine_s_per_wall_s\n", suffix, f);
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
    int steps_only = argc > 1 && strcmp(argv[1], "--steps-only") == 0;
    if (argc > 1 && strcmp(argv[1], "--scaling") == 0) {
        scaling();
        return 0;
    }
    if (argc > 3 && strcmp(argv[1], "--ticks") == 0)
        return ticks_of(argv[2], atol(argv[3]));
    if (argc > 1 && strcmp(argv[1], "--instructions") == 0) {
        instructions(argv[0]);
        return 0;
    }
    if (argc > 1 && strcmp(argv[1], "--once-default") == 0) {
        unsigned long long ticks;
        double share;
        whole_test(&specimens[0], 1, 0.0, &ticks, &share);
        printf("ticks %llu\n", ticks);
        return 0;
    }
    printf("bench: dem_cores %d cores\n", dem_threads_available());
    /* Every path this processor has, each forced by TENSILE_SIMD; then the
     * issue's plain names: the path auto picks (what a user gets). */
    const char *asked = getenv("TENSILE_SIMD");
    path_figures_t best = { 0 };
    for (int p = 0; p < DEM_SIMD_PATHS; p++) {
        if (!dem_simd_supported((dem_simd_t)p)) {
            printf("bench: SKIP dem %s path: not on this processor or build\n",
                   dem_simd_name((dem_simd_t)p));
            continue;
        }
        setenv("TENSILE_SIMD", dem_simd_name((dem_simd_t)p), 1);
        path_figures_t f = path_figures(dem_simd_name((dem_simd_t)p), steps_only, quick);
        if ((dem_simd_t)p == dem_simd_best())
            best = f;
        if (!steps_only && !quick && (dem_simd_t)p != DEM_SIMD_SCALAR) {
            char suffix[32];
            snprintf(suffix, sizeof suffix, "_%s", dem_simd_name((dem_simd_t)p));
            big_test(suffix);
        }
    }
    if (asked != NULL)
        setenv("TENSILE_SIMD", asked, 1);
    else
        unsetenv("TENSILE_SIMD");
    printf("bench: dem_auto_path %s\n", dem_simd_name(dem_simd_best()));
    print_steps("default", "", &best.one);
    printf("bench: dem_particle_steps_per_s %.3g particle_steps/s\n",
           best.one.particles / best.one.s_per_step);
    printf("bench: dem_bonds_per_s %.3g bond_steps/s\n", best.one.bonds / best.one.s_per_step);
    printf("bench: dem_thread_speedup_2 %.2f x\n", best.one.s_per_step / best.two.s_per_step);
    /* The 5 300-sphere model's steps on one core: the figure LAMMPS is set beside. */
    const step_figures_t five = steps(&specimens[1], quick ? 3 : 7, 400, 1);
    print_steps("5k", "", &five);
    if (steps_only)
        return 0;
    printf("bench: dem_realtime_factor %.2f machine_s_per_wall_s\n", best.rt_all);
    printf("bench: dem_realtime_factor_1core %.2f machine_s_per_wall_s\n", best.rt_1core);
    printf("bench: dem_5k_realtime_factor %.2f machine_s_per_wall_s\n", best.rt_5k);
    dem_only(&specimens[0]);
    if (!quick) {
        scaling();
        instructions(argv[0]);
    }
    return 0;
}
