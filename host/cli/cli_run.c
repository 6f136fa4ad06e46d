/* cli_run.c - `tensile run`: a complete virtual test, its curve, results and CAN log. */
#include <errno.h>                          /* errno */
#include <signal.h>                         /* SIGINT, SIGTERM, SIGHUP */
#include <fcntl.h>                          /* open */
#include <getopt.h>                         /* getopt_long */
#include <stdio.h>                          /* fprintf, rename */
#include <stdlib.h>                         /* strtod */
#include <string.h>                         /* strerror */
#include <sys/wait.h>                       /* waitpid */
#include <time.h>                           /* clock_gettime */
#include <unistd.h>                         /* fork, execlp, chdir */
#include "host/console/canlog.h"            /* canlog_write */
#include "cli.h"                            /* exit codes */
#include "cli_options.h"                    /* cli_test_option */
#include "host/console/results_out.h"       /* results_write_report */
#include "host/lockstep/run.h"              /* run_* */
#include "host/console/run_output.h"        /* run_output_* */
#include "host/specimen/specimen_dem.h"     /* specimen_dem_set_output */
#include "host/specimen/specimen_factory.h" /* specimen_default_name */
#include "proto/proto_text.h"               /* proto_state_name */

static void usage(FILE *out)
{
    fprintf(out,
            "usage: tensile run [--out DIR] [--seed N] [--specimen NAME] [--set KEY=VALUE]...\n"
            "                   [--max-time S] [--vtk S] [--no-plot] [--quiet] [--controller C]\n\n"
            "Runs controller, plant and console in lockstep on the in-process CAN bus until\n"
            "the specimen breaks and the crosshead is back, and writes into DIR (default out):\n"
            "  curve.csv    one row per telemetry sample: time, position, extension, force,\n"
            "               stress, strain (from the results' zero), state (units in the header)\n"
            "  results.csv  name,value,unit,method,valid,note\n"
            "  report.txt   the results for a person\n"
            "  can.log      every frame of the run, candump -l format\n"
            "  plot.png     force against extension (when gnuplot is installed)\n"
            "  vtk/         with --vtk S: DEM particles and bonds every S s, for ParaView\n\n"
            "  --specimen NAME  dem (bonded particles, the default: %s), dem:fresh, dem:dry,\n"
            "                   dem:model1, dem:model2 (the paper's Table 3), elastic\n"
            "                   (linear-elastic brittle), csv:FILE (replay a force-elongation\n"
            "                   curve: an elongation and a force column with units, e.g.\n"
            "                   elongation_mm,force_n or \"Extension (mm)\",\"Force (N)\")\n"
            "  --set KEY=VALUE  any key of `tensile params`, in the unit the key names\n"
            "  --seed N         noise and packing seed (default 1); same seed, same files\n"
            "  --max-time S     give up after S seconds of machine time (default 3600)\n"
            "  --controller C   firmware (the default: the controller built for this host),\n"
            "                   qemu (the same firmware built for a Cortex-M3 board, make\n"
            "                   firmware-arm, under qemu-system-arm in lockstep: the same\n"
            "                   files; docs/mcu.md) or qemu:ELF (that board image)\n\n"
            "exit status: 0 completed, 1 fault or no break, 2 bad usage or input (nothing\n"
            "written), 3 an output file could not be written, 128 + N stopped by signal N\n"
            "(SIGINT, SIGTERM, SIGHUP: the crosshead stopped, the files whole and marked\n"
            "interrupted; nothing written if the test had not begun)\n",
            specimen_default_name);
}

typedef struct {
    run_t *run;
    run_output_t files;
} run_log_t;

static void log_frame(void *ctx, const can_port_t *sender, const struct can_frame *f)
{
    (void)sender;
    run_log_t *o = ctx;
    canlog_write(run_output_log(&o->files), o->run->ticks * 1000U, "vcan0", f);
}

/* What the DEM specimen did, for the report: only this process has the model.
 * Machine-time figures only, so that the report stays the same byte for byte. */
static void dem_notes(const specimen_t *specimen, char *buf, size_t n)
{
    specimen_dem_stats_t st;
    buf[0] = '\0';
    if (specimen_dem_stats(specimen, &st) != 0)
        return;
    const dem_specimen_stats_t *d = &st.dem;
    int len = snprintf(buf, n,
                       "DEM specimen: %zu spheres (%zu free, %zu in the grips), %zu bonds, %zu broken (%zu by the peak)\n"
                       "  time step %.3g s with mass scaling %.3g; kinetic / strain energy at most %.2g on the way\n"
                       "  to the peak (quasi-static when small); %zu DEM steps\n",
                       d->particles, d->free, d->gripped, d->bonds_made, d->bonds_broken, d->bonds_broken_at_peak,
                       d->dt_s, d->mass_scale, d->qs_ratio_max, (size_t)d->steps);
    if (d->broken && len > 0 && (size_t)len < n)
        snprintf(buf + len, n - (size_t)len,
                 "  fracture at %.3f s: %zu broken bonds across it at x = %+.2f mm from the centre (spread %.2f mm)%s\n",
                 d->fracture_time_s, d->fracture_bonds, d->fracture_x_m * 1e3, d->fracture_spread_m * 1e3,
                 d->parted ? ", grips parted" : "");
}

/* How the DEM was computed and how fast, for the person at the terminal (not
 * in report.txt: no result depends on it, and the files stay the same). */
static void dem_speed(const specimen_t *specimen, double machine_s, double wall_s)
{
    specimen_dem_stats_t st;
    if (specimen_dem_stats(specimen, &st) != 0 || !(wall_s > 0.0))
        return;
    char threads[96];
    if (st.threads_auto && st.threads > 1)
        snprintf(threads, sizeof threads, "%d threads for %.0f %% of the steps, 1 for the rest",
                 st.threads, 100.0 * st.threads_share);
    else
        snprintf(threads, sizeof threads, "%d thread%s", st.threads, st.threads == 1 ? "" : "s");
    printf("DEM computed on the %s path, %s: %.2f s of wall time for %.2f s of machine time "
           "(real-time factor %.2f; the DEM alone %.2f)\n",
           st.simd, threads, wall_s, machine_s, machine_s / wall_s, st.realtime_factor);
}

/* The emulated board's figures after a run on it: what its ticks cost (from
 * the instruction count), its stack, its SLCAN counters. On stdout, one
 * `mcu: NAME VALUE [UNIT]` line each, as the nodes print theirs. */
static void board_report(board_qemu_t *b, bool quiet, double machine_s, double wall_s)
{
    if (board_qemu_read_figures(b, NULL) != 0 || quiet)
        return;
    const double per_clock = BOARD_QEMU_INSN_PER_CLOCK;
    printf("mcu: board qemu mps2-an385 (Cortex-M3), lockstep, -icount shift=0\n");
    printf("mcu: ticks %llu\n", (unsigned long long)b->ticks);
    if (b->ticks > 0) {
        /* Two figures: the tick as this board runs it, and without the SLCAN
         * text its frames cost on the serial line (a board with a CAN
         * controller writes a mailbox instead). */
        const double n = (double)b->ticks;
        printf("mcu: instructions_per_tick_mean %.0f (%.0f of them writing SLCAN lines)\n",
               per_clock * (double)b->clocks_sum / n, per_clock * (double)b->line_clocks_sum / n);
        printf("mcu: instructions_per_tick_mean_without_slcan %.0f\n",
               per_clock * (double)(b->clocks_sum - b->line_clocks_sum) / n);
        printf("mcu: instructions_per_tick_worst %.0f (tick %llu, %.0f writing SLCAN lines, state %s afterwards)\n",
               per_clock * b->clocks_max, (unsigned long long)b->worst_tick, per_clock * b->worst_line_clocks,
               proto_state_name(b->worst_state));
    }
    printf("mcu: frames_in_per_tick_max %u\n", b->frames_in_max);
    if (b->noise_every > 0)
        printf("mcu: host_noise_lines %u\n", b->noise_lines);
    printf("mcu: host_slcan_rejected %u\nmcu: board_refusals %u\n", can_slcan_rejected(&b->line), b->bells);
    for (size_t i = 0; i < b->nfigures; i++)
        printf("mcu: %s %u\n", b->figures[i].name, b->figures[i].value);
    if (wall_s > 0)
        printf("mcu: realtime_factor %.2f (%.2f s of machine time in %.2f s)\n", machine_s / wall_s, machine_s,
               wall_s);
}

static double wall_now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* plot.png from curve.csv: gnuplot run with its script as one argument in the
 * output directory, never through a shell, so that no part of a path a user
 * gave is ever read as a command. It writes a part file, renamed when whole. */
static void plot(const char *dir, bool quiet)
{
    static const char script[] =
        "set terminal png size 900,600; set output '.plot.png.part';"
        " set datafile separator ','; set key autotitle columnhead; set grid;"
        " set xlabel 'extension (mm)'; set ylabel 'force (N)'; set title 'tensile test';"
        " plot 'curve.csv' using 3:(stringcolumn(7) eq 'pull' || stringcolumn(7) eq 'preload' ? $4 : 1/0)"
        " with lines title 'force'";
    fflush(NULL);
    const pid_t pid = fork();
    if (pid == 0) {
        const int null_fd = open("/dev/null", O_WRONLY);
        if (null_fd >= 0) {
            dup2(null_fd, STDOUT_FILENO);
            dup2(null_fd, STDERR_FILENO);
        }
        if (chdir(dir) != 0)
            _exit(126);
        execlp("gnuplot", "gnuplot", "-e", script, (char *)NULL);
        _exit(127); /* not installed */
    }
    int status = 0;
    pid_t done = pid;
    if (pid > 0)
        while ((done = waitpid(pid, &status, 0)) < 0 && errno == EINTR) {
        } /* a stop signal has its handler, not SA_RESTART */
    if (pid < 0 || done != pid || !WIFEXITED(status)) {
        if (!quiet)
            fprintf(stderr, "tensile run: gnuplot could not be run, no plot.png\n");
        return;
    }
    char part[4200], png[4200];
    snprintf(part, sizeof part, "%s/.plot.png.part", dir);
    snprintf(png, sizeof png, "%s/plot.png", dir);
    if (WEXITSTATUS(status) == 127) {
        if (!quiet)
            fprintf(stderr, "tensile run: gnuplot not installed, no plot.png (apt-get install gnuplot-nox)\n");
    } else if (WEXITSTATUS(status) != 0 || rename(part, png) != 0) {
        remove(part);
        if (!quiet)
            fprintf(stderr, "tensile run: gnuplot failed, no plot.png\n");
    }
}

int cli_run(int argc, char **argv)
{
    static const struct option options[] = {
        { "out", required_argument, NULL, 'o' },      { "seed", required_argument, NULL, 's' },
        { "specimen", required_argument, NULL, 'p' }, { "set", required_argument, NULL, 'S' },
        { "max-time", required_argument, NULL, 'm' }, { "no-plot", no_argument, NULL, 'n' },
        { "quiet", no_argument, NULL, 'q' },          { "help", no_argument, NULL, 'h' },
        { "vtk", required_argument, NULL, 'v' },      { "controller", required_argument, NULL, 'C' },
        { 0, 0, 0, 0 },
    };
    static run_config_t cfg;
    run_config_defaults(&cfg);
    const char *out_dir = "out";
    bool quiet = false, want_plot = true;
    double vtk_every_s = 0.0;
    char err[512];
    int opt;
    optind = 1;
    opterr = 0;
    while ((opt = getopt_long(argc, argv, "o:s:p:S:m:v:nqhC:", options, NULL)) != -1) {
        int shared = cli_test_option("run", opt, optarg, &cfg);
        if (shared < 0)
            return CLI_EXIT_USAGE;
        if (shared > 0)
            continue;
        switch (opt) {
        case 'o':
            if (!cli_out_dir("run", optarg, &out_dir))
                return CLI_EXIT_USAGE;
            break;
        case 'v':
            if (!cli_parse_number("run", "--vtk", optarg, 1e-6, 1e6, &vtk_every_s))
                return CLI_EXIT_USAGE;
            break;
        case 'n':
            want_plot = false;
            break;
        case 'C':
            if (strcmp(optarg, "firmware") == 0) {
                cfg.controller_elf[0] = '\0';
            } else if (strcmp(optarg, "qemu") == 0) {
                board_qemu_default_elf(cfg.controller_elf, sizeof cfg.controller_elf);
            } else if (strncmp(optarg, "qemu:", 5) == 0 && optarg[5] != '\0' &&
                       strlen(optarg + 5) < sizeof cfg.controller_elf) {
                snprintf(cfg.controller_elf, sizeof cfg.controller_elf, "%s", optarg + 5);
            } else {
                fprintf(stderr, "tensile run: --controller %s: firmware, qemu or qemu:ELF\n", optarg);
                return CLI_EXIT_USAGE;
            }
            break;
        case 'q':
            quiet = true;
            break;
        case 'h':
            usage(stdout);
            return CLI_EXIT_OK;
        default:
            fprintf(stderr, "tensile run: unknown or incomplete option '%s'\n", argv[optind - 1]);
            usage(stderr);
            return CLI_EXIT_USAGE;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "tensile run: unexpected argument '%s'\n", argv[optind]);
        return CLI_EXIT_USAGE;
    }

    /* From here on a signal stops the test instead of the process; one that
     * comes before the test has started leaves nothing behind. */
    cli_catch_stop_signals();
    /* Everything is checked before the first file exists. */
    static run_t run;
    static run_log_t out;
    console_events_t events = { .sample = run_output_sample, .ctx = &out.files };
    if (run_open(&run, &cfg, &events, err, sizeof err) != 0) {
        fprintf(stderr, "tensile run: %s\n", err);
        return CLI_EXIT_USAGE;
    }
    if (vtk_every_s > 0.0 && !specimen_is_dem(run.specimen)) {
        fprintf(stderr, "tensile run: --vtk needs a DEM specimen (--specimen dem...)\n");
        run_close(&run);
        return CLI_EXIT_USAGE;
    }
    const settings_t *s = &run.cfg.settings;
    out.run = &run;
    if (cli_stop_signal() != 0) { /* stopped while the specimen was made: no test, no files */
        fprintf(stderr, "tensile run: interrupted before the test began; nothing written\n");
        run_close(&run);
        return CLI_EXIT_SIGNAL + cli_stop_signal();
    }
    if (run_output_open(&out.files, out_dir, s) != 0) {
        fprintf(stderr, "tensile run: cannot write into %s: %s\n", out_dir, strerror(errno));
        run_close(&run);
        return CLI_EXIT_IO;
    }
    if (vtk_every_s > 0.0) {
        char vtk_dir[4200];
        snprintf(vtk_dir, sizeof vtk_dir, "%s/vtk", out_dir);
        if (specimen_dem_set_output(run.specimen, vtk_dir, vtk_every_s, err, sizeof err) != 0)
            fprintf(stderr, "tensile run: no VTK snapshots: %s\n", err);
    }
    can_mem_set_tap(&run.bus, log_frame, &out);

    const double wall0_s = wall_now_s();
    while (run_tick(&run) && !cli_stop_signal()) {
    }
    /* A test that did not complete (a fault, the operator's signal, the
     * time limit): the drive stopped, then the stop itself on record, then
     * whole files. */
    const int sig = cli_stop_signal();
    char why[96];
    if (sig != 0)
        snprintf(why, sizeof why, "interrupted by %s: crosshead stopped, the data up to here kept",
                 sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : sig == SIGHUP ? "SIGHUP" : "a signal");
    else
        snprintf(why, sizeof why, "machine time ran out (--max-time)");
    if (run_error(&run))
        snprintf(why, sizeof why, "the controller board stopped answering");
    run_settle(&run, console_finished(&run.console) && sig == 0 && !run_error(&run) ? NULL : why);
    const double wall_s = wall_now_s() - wall0_s;
    if (run.on_board)
        board_report(&run.board, quiet, run_time_s(&run), wall_s);

    const console_t *c = &run.console;
    const char *specimen = cfg.specimen[0] ? cfg.specimen : specimen_default_name;
    int rc = CLI_EXIT_OK;
    static char notes[1024];
    dem_notes(run.specimen, notes, sizeof notes);
    if (run_output_finish(&out.files, c, s, specimen, (unsigned long long)cfg.seed, run_time_s(&run), notes) != 0) {
        fprintf(stderr, "tensile run: writing into %s failed: %s\n", out_dir, strerror(errno));
        rc = CLI_EXIT_IO;
    }
    if (rc == CLI_EXIT_OK && want_plot)
        plot(out_dir, quiet);
    if (!quiet)
        results_write_report(stdout, c, s, specimen, (unsigned long long)cfg.seed, run_time_s(&run), notes);
    if (!quiet)
        dem_speed(run.specimen, run_time_s(&run), wall_s);
    if (rc == CLI_EXIT_OK && run_error(&run)) {
        fprintf(stderr, "tensile run: the controller board: %s\n", run_error(&run));
        rc = CLI_EXIT_TEST_FAILED;
    } else if (rc == CLI_EXIT_OK && c->phase != CONSOLE_DONE) {
        fprintf(stderr, "tensile run: test not completed: %s\n", c->error);
        rc = sig != 0 ? CLI_EXIT_SIGNAL + sig : CLI_EXIT_TEST_FAILED;
    }
    run_close(&run);
    return rc;
}
