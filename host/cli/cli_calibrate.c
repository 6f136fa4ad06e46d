/* cli_calibrate.c - `tensile calibrate`: the DEM micro-parameters for a target
 * modulus and strength through the whole machine, saved as a material file
 * that `--specimen dem:FILE` takes (docs/series.md, "Calibration"). */
#include <errno.h>                           /* errno */
#include <getopt.h>                          /* getopt_long */
#include <libgen.h>                          /* dirname, basename */
#include <math.h>                            /* isnan */
#include <stdio.h>                           /* fprintf */
#include <string.h>                          /* strcmp */
#include <time.h>                            /* clock_gettime */
#include <unistd.h>                          /* isatty, sysconf */
#include "cli.h"                             /* exit codes */
#include "cli_options.h"                     /* cli_parse_number, cli_catch_stop_signals */
#include "host/common/csvio.h"               /* csv_out_* */
#include "host/common/outfile.h"             /* outfile_* */
#include "host/series/calibrate.h"           /* calibrate_run */
#include "host/series/runner.h"              /* runner_self_exe */
#include "host/specimen/specimen_material.h" /* material_write */

static void usage(FILE *out)
{
    fprintf(out,
            "usage: tensile calibrate (--material fresh|dry | --modulus MPA --strength MPA [--start NAME])\n"
            "                         [--out FILE] [--work DIR] [--seeds N] [--first-seed N]\n"
            "                         [--iterations N] [--tol PCT] [-j N] [--quiet]\n\n"
            "Finds kn (ks in its ratio) and the bond strengths (n-bond, s-bond in their ratio)\n"
            "that make the DEM specimen's mean modulus and tensile strength over N packing\n"
            "seeds, as the firmware measures them through the whole machine (tensile run),\n"
            "match the targets, and writes them as a material file (CSV: key,value,unit)\n"
            "for --specimen dem:FILE. At most ITERATIONS x SEEDS runs (default 6 x 8 = 48).\n\n"
            "  --material M     the paper's measured pith: fresh (60 MPa, 1.09 MPa) or dry\n"
            "                   (120 MPa, 0.86 MPa), starting from the preset of that name\n"
            "  --modulus, --strength  the targets (MPa); --start the material to begin from\n"
            "                   (a preset or a material file; default fresh)\n"
            "  --out FILE       the material file (default M.material.csv, or calibrated.material.csv)\n"
            "  --work DIR       every run's files, kept (default calibrate-work): a rerun resumes\n"
            "  --seeds N        packing seeds averaged (default 8), from --first-seed (default 1)\n"
            "  --iterations N   at most N iterations (default 6)\n"
            "  --tol PCT        stop when both means are within PCT %% (default 0.5)\n"
            "  -j N             runs at a time (default: the cores, %ld)\n\n"
            "exit status: 0 converged (file written), 1 not within --tol after the iterations\n"
            "(the best step written), 2 bad usage, 3 an output failed\n",
            sysconf(_SC_NPROCESSORS_ONLN));
}

static void on_progress(void *ctx, const char *text)
{
    const bool *quiet = ctx;
    if (!*quiet)
        fprintf(stderr, "tensile calibrate: %s\n", text);
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The steps, one row each, into WORK/calibration.csv. */
static int write_log(const char *work, const calibrate_config_t *c, const calibrate_result_t *r)
{
    outfile_t f;
    if (outfile_open(&f, work, "calibration.csv") != 0)
        return -1;
    csv_out_t w;
    csv_out_init(&w, f.fp);
    const char *head[] = { "iteration", "dem_kn_n_per_m", "dem_ks_n_per_m", "dem_nbond_n", "dem_sbond_n", "runs",
                           "modulus_mpa", "modulus_sd", "strength_mpa", "strength_sd", "modulus_error_pct",
                           "strength_error_pct" };
    for (size_t i = 0; i < sizeof head / sizeof head[0]; i++)
        csv_out_text(&w, head[i]);
    csv_out_end_row(&w);
    for (int i = 0; i < r->steps; i++) {
        const calibrate_step_t *s = &r->step[i];
        const double v[] = { s->iteration, s->kn, s->ks, s->nbond, s->sbond, s->runs, s->modulus_mpa, s->modulus_sd,
                             s->strength_mpa, s->strength_sd, 100.0 * (s->modulus_mpa / c->modulus_mpa - 1.0),
                             100.0 * (s->strength_mpa / c->strength_mpa - 1.0) };
        for (size_t k = 0; k < sizeof v / sizeof v[0]; k++)
            if (isnan(v[k])) /* the sd of one seed */
                csv_out_empty(&w);
            else
                csv_out_num(&w, "%.9g", v[k]);
        csv_out_end_row(&w);
    }
    return outfile_commit(&f);
}

int cli_calibrate(int argc, char **argv)
{
    static const struct option options[] = {
        { "material", required_argument, NULL, 'M' }, { "modulus", required_argument, NULL, 'E' },
        { "strength", required_argument, NULL, 'S' }, { "start", required_argument, NULL, 's' },
        { "out", required_argument, NULL, 'o' },      { "work", required_argument, NULL, 'w' },
        { "seeds", required_argument, NULL, 'n' },    { "first-seed", required_argument, NULL, 'f' },
        { "iterations", required_argument, NULL, 'i' }, { "tol", required_argument, NULL, 't' },
        { "jobs", required_argument, NULL, 'j' },     { "quiet", no_argument, NULL, 'q' },
        { "help", no_argument, NULL, 'h' },           { 0, 0, 0, 0 },
    };
    static calibrate_config_t c;
    memset(&c, 0, sizeof c);
    snprintf(c.start, sizeof c.start, "fresh");
    snprintf(c.work_dir, sizeof c.work_dir, "calibrate-work");
    c.first_seed = 1;
    c.seeds = 8;
    c.max_iterations = 6;
    c.tol = 0.005;
    c.parallel = (int)sysconf(_SC_NPROCESSORS_ONLN);
    const char *material = NULL, *out = NULL;
    bool start_given = false, quiet = false;
    double x;
    int opt;
    optind = 0;
    opterr = 0;
    while ((opt = getopt_long(argc, argv, "M:E:S:s:o:w:n:f:i:t:j:qh", options, NULL)) != -1) {
        switch (opt) {
        case 'M':
            if (strcmp(optarg, "fresh") != 0 && strcmp(optarg, "dry") != 0) {
                fprintf(stderr, "tensile calibrate: --material takes fresh or dry (the paper's), not '%s'\n", optarg);
                return CLI_EXIT_USAGE;
            }
            material = optarg;
            break;
        case 'E':
            if (!cli_parse_number("calibrate", "--modulus", optarg, 1e-3, 1e6, &c.modulus_mpa))
                return CLI_EXIT_USAGE;
            break;
        case 'S':
            if (!cli_parse_number("calibrate", "--strength", optarg, 1e-6, 1e4, &c.strength_mpa))
                return CLI_EXIT_USAGE;
            break;
        case 's':
            snprintf(c.start, sizeof c.start, "%s", optarg);
            start_given = true;
            break;
        case 'o':
            out = optarg;
            break;
        case 'w':
            if (optarg[0] == '\0') {
                fprintf(stderr, "tensile calibrate: --work needs a directory\n");
                return CLI_EXIT_USAGE;
            }
            snprintf(c.work_dir, sizeof c.work_dir, "%s", optarg);
            break;
        case 'n':
            if (!cli_parse_number("calibrate", "--seeds", optarg, 1, 64, &x) || x != (int)x)
                return CLI_EXIT_USAGE;
            c.seeds = (int)x;
            break;
        case 'f':
            if (!cli_parse_number("calibrate", "--first-seed", optarg, 0, 1e15, &x) || x != (double)(long long)x)
                return CLI_EXIT_USAGE;
            c.first_seed = (uint64_t)x;
            break;
        case 'i':
            if (!cli_parse_number("calibrate", "--iterations", optarg, 1, 32, &x) || x != (int)x)
                return CLI_EXIT_USAGE;
            c.max_iterations = (int)x;
            break;
        case 't':
            if (!cli_parse_number("calibrate", "--tol", optarg, 0.01, 50, &x))
                return CLI_EXIT_USAGE;
            c.tol = x / 100.0;
            break;
        case 'j':
            if (!cli_parse_number("calibrate", "-j", optarg, 1, 256, &x) || x != (int)x)
                return CLI_EXIT_USAGE;
            c.parallel = (int)x;
            break;
        case 'q':
            quiet = true;
            break;
        case 'h':
            usage(stdout);
            return CLI_EXIT_OK;
        default:
            return cli_bad_option("calibrate", argv, usage);
        }
    }
    if (cli_extra_argument("calibrate", argc, argv))
        return CLI_EXIT_USAGE;
    if (material != NULL) {
        const bool dry = strcmp(material, "dry") == 0;
        if (c.modulus_mpa == 0)
            c.modulus_mpa = dry ? 120.0 : 60.0;
        if (c.strength_mpa == 0)
            c.strength_mpa = dry ? 0.86 : 1.09;
        if (!start_given)
            snprintf(c.start, sizeof c.start, "%s", material);
    }
    if (!(c.modulus_mpa > 0) || !(c.strength_mpa > 0)) {
        fprintf(stderr, "tensile calibrate: give --material fresh|dry, or --modulus and --strength\n");
        usage(stderr);
        return CLI_EXIT_USAGE;
    }
    char out_default[64];
    snprintf(out_default, sizeof out_default, "%s.material.csv", material ? material : "calibrated");
    if (out == NULL)
        out = out_default;
    if (runner_self_exe(c.exe, sizeof c.exe) != 0) {
        fprintf(stderr, "tensile calibrate: cannot find the tensile program (/proc/self/exe)\n");
        return CLI_EXIT_IO;
    }
    if (!quiet)
        fprintf(stderr, "tensile calibrate: targets %g MPa and %g MPa from dem:%s, %d seeds from %llu, at most %d x %d runs\n",
                c.modulus_mpa, c.strength_mpa, c.start, c.seeds, (unsigned long long)c.first_seed,
                c.max_iterations, c.seeds);
    cli_catch_stop_signals();
    static calibrate_result_t r;
    char err[1024];
    const double t0 = now_s();
    const int rc = calibrate_run(&c, on_progress, &quiet, cli_stop_signal, &r, err, sizeof err);
    const double wall = now_s() - t0;
    if (rc < 0) {
        fprintf(stderr, "tensile calibrate: %s\n", err);
        if (cli_stop_signal() != 0)
            return CLI_EXIT_SIGNAL + cli_stop_signal();
        return r.steps == 0 && strstr(err, "exited 2") == NULL ? CLI_EXIT_USAGE : CLI_EXIT_TEST_FAILED;
    }
    if (write_log(c.work_dir, &c, &r) != 0)
        fprintf(stderr, "tensile calibrate: %s/calibration.csv not written: %s\n", c.work_dir, strerror(errno));
    /* the material file, whole or not at all */
    char dir_buf[4096], base_buf[4096];
    snprintf(dir_buf, sizeof dir_buf, "%s", out);
    snprintf(base_buf, sizeof base_buf, "%s", out);
    const char *dir = dirname(dir_buf), *base = basename(base_buf);
    outfile_t f;
    if (outfile_open(&f, dir, base) != 0) {
        fprintf(stderr, "tensile calibrate: cannot write %s: %s\n", out, strerror(errno));
        return CLI_EXIT_IO;
    }
    const calibrate_step_t *b = &r.step[r.steps - 1];
    for (int i = 0; i < r.steps; i++)
        if (r.step[i].kn == r.material.v[HPARAM_DEM_KN_N_PER_M] && r.step[i].nbond == r.material.v[HPARAM_DEM_NBOND_N])
            b = &r.step[i];
    char note[512];
    snprintf(note, sizeof note,
             "tensile calibrate from dem:%.200s: modulus %.4g MPa (target %g), strength %.4g MPa (target %g), "
             "means of seeds %llu-%llu through the whole machine, iteration %d",
             c.start, b->modulus_mpa, c.modulus_mpa, b->strength_mpa, c.strength_mpa,
             (unsigned long long)c.first_seed, (unsigned long long)(c.first_seed + (uint64_t)c.seeds - 1), b->iteration);
    material_write(f.fp, &r.material, note);
    if (outfile_commit(&f) != 0) {
        fprintf(stderr, "tensile calibrate: cannot write %s: %s\n", out, strerror(errno));
        return CLI_EXIT_IO;
    }
    if (!quiet)
        printf("%s: modulus %.4g MPa (%+.2f %%), strength %.4g MPa (%+.2f %%) after %d simulations in %.1f s; "
               "--specimen dem:%s\n",
               rc == 0 ? "converged" : "NOT within --tol (best step written)", b->modulus_mpa,
               100.0 * (b->modulus_mpa / c.modulus_mpa - 1.0), b->strength_mpa,
               100.0 * (b->strength_mpa / c.strength_mpa - 1.0), r.simulations, wall, out);
    return rc == 0 ? CLI_EXIT_OK : CLI_EXIT_TEST_FAILED;
}
