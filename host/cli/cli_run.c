/* cli_run.c - `tensile run`: a complete virtual test, its curve, results and CAN log. */
#include <errno.h>                          /* errno */
#include <signal.h>                         /* SIGINT, SIGTERM, SIGHUP */
#include <getopt.h>                         /* getopt_long */
#include <stdio.h>                          /* fprintf */
#include <stdlib.h>                         /* strtod */
#include <string.h>                         /* strerror */
#include <time.h>                           /* clock_gettime */
#include "host/console/canlog.h"            /* canlog_write */
#include "cli.h"                            /* exit codes */
#include "cli_options.h"                    /* cli_test_option */
#include "cli_progress.h"                   /* cli_progress_* */
#include "host/console/results_out.h"       /* results_write_report */
#include "host/lockstep/run.h"              /* run_* */
#include "host/console/run_output.h"        /* run_output_* */
#include "proto/proto_text.h"               /* proto_state_name */
#include "host/specimen/specimen_dem.h"     /* specimen_dem_set_output */
#include "host/specimen/specimen_factory.h" /* specimen_default_name */
#include "proto/proto_text.h"               /* proto_state_name */

static void usage(FILE *out)
{
    fprintf(out,
            "usage: tensile run [--out DIR] [--seed N] [--specimen NAME] [--method FILE]\n"
            "                   [--set KEY=VALUE]... [--max-time S] [--vtk S] [--no-plot] [--quiet]\n"
            "                   [--controller C]\n\n"
            "Runs controller, plant and console in lockstep on the in-process CAN bus until\n"
            "the specimen breaks and the crosshead is back, and writes into DIR (default out):\n"
            "  curve.csv    one row per telemetry sample: time, position, extension, force,\n"
            "               stress, strain (from the results' zero), state (units in the header)\n"
            "  results.csv  name,value,unit,method,valid,note\n"
            "  report.txt   the results for a person: specimen, machine, method, results\n"
            "  can.log      every frame of the run, candump -l format\n"
            "  report.pdf   one page to file: the annotated force-extension and stress-strain\n"
            "               charts (modulus line over its window, yield, peak, break) and\n"
            "               report.txt (gnuplot with its cairo terminals; not with --no-plot)\n"
            "  plot.png     the two charts; report.gp and plot_*.csv: gnuplot's script and\n"
            "               data behind them (`gnuplot report.gp` in DIR redraws them)\n"
            "  vtk/         with --vtk S: DEM particles and bonds every S s, for ParaView\n\n"
            "  --specimen NAME  dem (bonded particles, the default: %s), dem:fresh, dem:dry,\n"
            "                   dem:model1, dem:model2 (the paper's Table 3), elastic\n"
            "                   (linear-elastic brittle), csv:FILE (replay a force-elongation\n"
            "                   curve: an elongation and a force column with units, e.g.\n"
            "                   elongation_mm,force_n or \"Extension (mm)\",\"Force (N)\")\n"
            "  --method FILE    a test method (`tensile method save`, docs/methods.md): its\n"
            "                   keys, echoed in report.txt; a bad line stops with its number\n"
            "  --set KEY=VALUE  any key of `tensile params`, in the unit the key names; wins\n"
            "                   over --method\n"
            "  --seed N         noise and packing seed (default 1); same seed, same files\n"
            "  --max-time S     give up after S seconds of machine time (default 3600)\n"
            "  --quiet          no report on stdout, no messages but errors, no progress line\n"
            "                   (on a terminal, a line on stderr shows machine time, state,\n"
            "                   force, strain, broken bonds and an estimate of the time left)\n"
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
    console_sample_t last; /* the latest sample, for the progress line */
    bool have_last;
} run_log_t;

static void record_sample(void *ctx, const console_sample_t *sample)
{
    run_log_t *o = ctx;
    run_output_sample(&o->files, sample);
    o->last = *sample;
    o->have_last = true;
}

/* The specimens whose nominal break strain the keys give: the elastic one,
 * and the default DEM, calibrated to the same strength and modulus. */
static bool nominal_break_known(const char *specimen)
{
    return strcmp(specimen, "elastic") == 0 || strcmp(specimen, "dem") == 0 || strcmp(specimen, "dem:fresh") == 0;
}

static void show_progress(cli_progress_t *p, const run_t *run, const run_log_t *o, const char *specimen)
{
    if (!o->have_last)
        return;
    const settings_t *s = &run->cfg.settings;
    const console_sample_t *x = &o->last;
    specimen_dem_stats_t st;
    cli_progress_values_t v = {
        .machine_s = run_time_s(run),
        .state = proto_state_name(x->state),
        .force_n = x->force_n,
        .strain_pct = 100.0 * x->extension_mm / settings_fw_user(s, PARAM_GAUGE_LENGTH_UM),
        .bonds_broken = specimen_dem_stats(run->specimen, &st) == 0 ? (long)st.dem.bonds_broken : -1,
        .machine_left_s = cli_progress_machine_left_s(s, x->state, x->extension_mm, x->position_mm,
                                                      nominal_break_known(specimen)),
    };
    cli_progress_draw(p, &v);
}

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

int cli_run(int argc, char **argv)
{
    static const struct option options[] = {
        { "out", required_argument, NULL, 'o' },      { "seed", required_argument, NULL, 's' },
        { "specimen", required_argument, NULL, 'p' }, { "set", required_argument, NULL, 'S' },
        { "max-time", required_argument, NULL, 'm' }, { "no-plot", no_argument, NULL, 'n' },
        { "quiet", no_argument, NULL, 'q' },          { "help", no_argument, NULL, 'h' },
        { "vtk", required_argument, NULL, 'v' },      CLI_OPTION_METHOD,
        { "controller", required_argument, NULL, 'C' },
        { 0, 0, 0, 0 },
    };
    static run_config_t cfg;
    run_config_defaults(&cfg);
    const char *out_dir = "out";
    bool quiet = false, want_plot = true;
    double vtk_every_s = 0.0;
    char err[512];
    int opt;
    optind = 0; /* glibc: 0 resets getopt's state too (1 keeps its place inside an old argv's -abc) */
    opterr = 0;
    while ((opt = getopt_long(argc, argv, "o:s:p:S:M:m:v:nqhC:", options, NULL)) != -1) {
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
            return cli_bad_option("run", argv, usage);
        }
    }
    if (cli_extra_argument("run", argc, argv))
        return CLI_EXIT_USAGE;

    /* From here on a signal stops the test instead of the process; one that
     * comes before the test has started leaves nothing behind. */
    cli_catch_stop_signals();
    /* Everything is checked before the first file exists. */
    static run_t run;
    static run_log_t out;
    console_events_t events = { .sample = record_sample, .ctx = &out };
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
    if (run_output_open(&out.files, out_dir, s) != 0 ||
        (want_plot && run_output_open_page(&out.files, out_dir) != 0)) {
        int saved = errno;
        run_output_discard(&out.files);
        fprintf(stderr, "tensile run: cannot write into %s: %s\n", out_dir, strerror(saved));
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

    const char *specimen = cfg.specimen[0] ? cfg.specimen : specimen_default_name;
    static cli_progress_t progress;
    cli_progress_start(&progress, quiet);
    const double wall0_s = wall_now_s();
    while (run_tick(&run) && !cli_stop_signal()) {
        if (cli_progress_due(&progress))
            show_progress(&progress, &run, &out, specimen);
    }
    cli_progress_end(&progress);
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
    int rc = CLI_EXIT_OK;
    static char notes[1024];
    dem_notes(run.specimen, notes, sizeof notes);
    if (run_output_finish(&out.files, c, s, specimen, (unsigned long long)cfg.seed, run_time_s(&run), notes) != 0) {
        fprintf(stderr, "tensile run: writing into %s failed: %s\n", out_dir, strerror(errno));
        rc = CLI_EXIT_IO;
    }
    if (rc == CLI_EXIT_OK && want_plot) {
        report_page_render_t drawn = report_page_render(out_dir);
        if (drawn != REPORT_PAGE_RENDERED && !quiet)
            fprintf(stderr, "tensile run: %s\n", report_page_render_text(drawn));
    }
    if (!quiet) {
        results_write_report(stdout, c, s, specimen, (unsigned long long)cfg.seed, run_time_s(&run), notes);
        dem_speed(run.specimen, run_time_s(&run), wall_s);
    }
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
