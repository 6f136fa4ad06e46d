/* bench_paced.c - paced mode for real: tick lateness and missed ticks of the firmware node.
 *
 * The three nodes as three processes (tensile plant, firmware, console) on the
 * UDP bus inside a private network namespace of this process, the firmware
 * ticking on the wall clock at 1 kHz for TENSILE_BENCH_PACED_S seconds
 * (default 60) while the console runs one slow test (0.9 mm/min, about 55 s).
 * The firmware has the last CPU to itself; the plant and the console share the first.
 * Prints, one line per figure:
 *   bench: paced_tick_lateness_p50_us / _p99_us / _max_us, paced_missed_ticks,
 *   bench: paced_sensor_latency_p99_us (SYNC sent to SENSOR received)
 * Needs root for the namespace; says SKIP otherwise. Run from the repository root. */
#define _GNU_SOURCE          /* unshare, CLONE_NEWNET */
#include <fcntl.h>             /* open */
#include <sched.h>             /* unshare */
#include <signal.h>            /* kill, SIGTERM */
#include <stdio.h>             /* printf, fdopen */
#include <stdlib.h>            /* getenv, atof, system, mkdtemp */
#include <string.h>            /* strncmp, sscanf */
#include <sys/wait.h>          /* waitpid */
#include <unistd.h>            /* fork, pipe, dup2, usleep */
#include "host/cli/cli.h"      /* cli_plant, cli_firmware, cli_console */
#include "host/common/paced.h" /* paced_pin_cpu */

/* A node in a child process, pinned to cpu (-1: anywhere). */
static pid_t spawn(int (*entry)(int, char **), char **argv, int out_fd, int cpu)
{
    fflush(stdout);
    pid_t pid = fork();
    if (pid != 0)
        return pid;
    if (cpu >= 0)
        paced_pin_cpu(cpu);
    int null = open("/dev/null", O_WRONLY);
    dup2(out_fd >= 0 ? out_fd : null, 1);
    dup2(null, 2);
    int argc = 0;
    while (argv[argc])
        argc++;
    int rc = entry(argc, argv);
    fflush(NULL); /* _exit does not flush: the report is in stdio's buffer */
    _exit(rc);
}

int main(void)
{
    const char *env = getenv("TENSILE_BENCH_PACED_S");
    double seconds = env ? atof(env) : 60.0;
    if (!(seconds > 0)) {
        printf("bench: SKIP paced: TENSILE_BENCH_PACED_S is not a positive number\n");
        return 0;
    }
    if (unshare(CLONE_NEWNET) != 0 || system("sh tests/interop/netns_setup.sh") != 0) {
        printf("bench: SKIP paced: no private network namespace for the UDP bus (needs root)\n");
        return 0;
    }
    char dir[] = "/tmp/tensile-bench-paced.XXXXXX";
    if (mkdtemp(dir) == NULL)
        return 1;
    char duration[32];
    snprintf(duration, sizeof duration, "%g", seconds);
    char *plant_argv[] = { "plant", "--bus", "udp", "--specimen", "elastic", "--idle-exit", "1", NULL };
    char *fw_argv[] = { "firmware", "--bus", "udp", "--duration", duration, NULL };
    char *console_argv[] = { "console", "--bus", "udp", "--specimen", "elastic", "--quiet", "--out", dir,
                             "--set", "speed_mm_per_min=0.9", NULL };
    int fds[2];
    if (pipe(fds) != 0)
        return 1;
    /* The firmware on a core of its own, the other two on the first one. */
    long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    int fw_cpu = cpus >= 2 ? (int)cpus - 1 : -1, rest_cpu = cpus >= 2 ? 0 : -1;
    pid_t plant = spawn(cli_plant, plant_argv, -1, rest_cpu);
    usleep(300000); /* the plant joins before the first SYNC */
    pid_t fw = spawn(cli_firmware, fw_argv, fds[1], fw_cpu);
    close(fds[1]);
    pid_t console = spawn(cli_console, console_argv, -1, rest_cpu);

    long long p50 = -1, p99 = -1, max = -1, missed = -1, sensor_p99 = -1;
    FILE *in = fdopen(fds[0], "r");
    char line[256];
    while (in && fgets(line, sizeof line, in)) {
        sscanf(line, "firmware: tick_lateness_p50 %lld", &p50);
        sscanf(line, "firmware: tick_lateness_p99 %lld", &p99);
        sscanf(line, "firmware: tick_lateness_max %lld", &max);
        sscanf(line, "firmware: missed_ticks %lld", &missed);
        sscanf(line, "firmware: sensor_latency_p99 %lld", &sensor_p99);
    }
    waitpid(fw, NULL, 0);
    kill(console, SIGTERM);
    waitpid(console, NULL, 0);
    waitpid(plant, NULL, 0);
    char cleanup[128];
    snprintf(cleanup, sizeof cleanup, "rm -rf '%s'", dir);
    if (system(cleanup) != 0)
        return 1;
    if (p99 < 0 || missed < 0) {
        printf("bench: FAILED paced: the firmware node gave no report\n");
        return 1;
    }
    printf("bench: paced_seconds %g s\n", seconds);
    printf("bench: paced_tick_lateness_p50_us %lld us\n", p50);
    printf("bench: paced_tick_lateness_p99_us %lld us\n", p99);
    printf("bench: paced_tick_lateness_max_us %lld us\n", max);
    printf("bench: paced_missed_ticks %lld ticks\n", missed);
    printf("bench: paced_sensor_latency_p99_us %lld us\n", sensor_p99);
    return 0;
}
