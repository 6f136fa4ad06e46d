/* bench_run.c - whole lockstep tests: machine seconds per wall second.
 *
 * Usage: bench_run [RUNS] [--once]
 *   prints `bench: lockstep_realtime_factor VALUE machine_s_per_wall_s` (median
 *   of RUNS whole tests of the elastic specimen) and the ticks of one test;
 *   --once runs one test and prints its tick count (for callgrind). */
#include <stdio.h>             /* printf */
#include <stdlib.h>            /* atoi, qsort */
#include <string.h>            /* strcmp */
#include <time.h>              /* clock_gettime */
#include "host/lockstep/run.h" /* run_* */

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

static run_t run;

static double one_test(unsigned long long *ticks)
{
    static run_config_t cfg;
    char err[512];
    run_config_defaults(&cfg);
    strcpy(cfg.specimen, "elastic");
    if (run_open(&run, &cfg, NULL, err, sizeof err) != 0) {
        fprintf(stderr, "bench_run: %s\n", err);
        exit(1);
    }
    double t0 = now_s();
    while (run_tick(&run)) {
    }
    double wall = now_s() - t0;
    if (run.console.phase != CONSOLE_DONE) {
        fprintf(stderr, "bench_run: the test did not complete: %s\n", run.console.error);
        exit(1);
    }
    *ticks = run.ticks;
    run_close(&run);
    return run_time_s(&run) / wall;
}

int main(int argc, char **argv)
{
    unsigned long long ticks = 0;
    if (argc > 1 && strcmp(argv[argc - 1], "--once") == 0) {
        one_test(&ticks);
        printf("ticks %llu\n", ticks);
        return 0;
    }
    int runs = argc > 1 ? atoi(argv[1]) : 7;
    if (runs < 1 || runs > 1000)
        runs = 7;
    double factors[1000];
    for (int i = 0; i < runs; i++)
        factors[i] = one_test(&ticks);
    qsort(factors, (size_t)runs, sizeof factors[0], cmp);
    printf("bench: lockstep_realtime_factor %.0f machine_s_per_wall_s\n", factors[runs / 2]);
    printf("bench: lockstep_test_machine_time %.3f s\n", ticks * 1e-3);
    return 0;
}
