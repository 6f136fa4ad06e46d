/* fuzz_cli.c - the `tensile` command line (host/cli/) on any bytes.
 *
 * The bytes, split on NUL, are the arguments after "tensile": the subcommand
 * and its options, each in a buffer of its own (so that ASan sees a read past
 * one). The real main() (host/cli/main.c, built as tensile_main) and the real
 * subcommands parse them; the linker (--wrap, see the Makefile) stops each
 * subcommand where its parsing ends and the test, the bus or a file would
 * begin: run_open (tensile run), run_specimen_create (tensile plant), can_open
 * (firmware, console), outfile_open (eds --out). Pinning to a CPU and the stop
 * signals' handlers are not installed in the fuzzing process.
 *
 * Rules, checked on every input:
 *  - no crash, no undefined behaviour, no leak (ASan, UBSan, LeakSanitizer);
 *  - a command that refuses its options says why on stderr and exits 2;
 *  - every number an option takes (cli_parse_number) is finite and in the
 *    range asked for, every shared option (cli_test_option) holds what was
 *    given, --out is a non-empty name;
 *  - options accepted up to the stop have every setting in its key's range
 *    and pass the machine's own checks (run_machine_config). */
#define _GNU_SOURCE /* fmemopen */
#include <math.h>                /* isfinite */
#include <stdint.h>              /* uint8_t */
#include <stdio.h>               /* fmemopen */
#include <stdlib.h>              /* abort, malloc */
#include <string.h>              /* memcpy, strcmp */
#include <getopt.h>              /* optind, opterr */
#include <errno.h>               /* EINVAL */
#include "host/cli/cli.h"        /* CLI_EXIT_* */
#include "host/cli/cli_options.h"
#include "host/common/outfile.h" /* outfile_t */
#include "host/series/collect.h"  /* collect_read: a stop */
#include "host/series/runner.h"   /* runner_run: a stop */
#include "host/series/series_dir.h" /* series_dir_prepare: a stop */
#include "hal/can_open.h"        /* can_open */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int tensile_main(int argc, char **argv); /* host/cli/main.c's main, renamed */

/* The real functions behind the wrappers (ld --wrap=NAME). */
bool __real_cli_parse_number(const char *cmd, const char *opt, const char *text, double lo, double hi, double *out);
int __real_cli_test_option(const char *cmd, int opt, const char *arg, run_config_t *cfg);
bool __real_cli_out_dir(const char *cmd, const char *text, const char **out);
bool __wrap_cli_parse_number(const char *cmd, const char *opt, const char *text, double lo, double hi, double *out);
int __wrap_cli_test_option(const char *cmd, int opt, const char *arg, run_config_t *cfg);
bool __wrap_cli_out_dir(const char *cmd, const char *text, const char **out);
void __wrap_cli_catch_stop_signals(void);
int __wrap_paced_pin_cpu(int cpu);
int __wrap_run_open(run_t *r, const run_config_t *cfg, const console_events_t *events, char *err, size_t err_len);
specimen_t *__wrap_run_specimen_create(const run_config_t *cfg, char *err, size_t err_len);
can_open_status_t __wrap_can_open(can_link_t *link, const char *name, can_mem_bus_t *mem_bus, const char *port_name);
int __wrap_outfile_open(outfile_t *f, const char *dir, const char *name);
int __wrap_runner_run(const char *exe, const runner_job_t *jobs, size_t n, int parallel,
                      void (*progress)(void *ctx, size_t finished, size_t total), void *ctx, int (*stop)(void),
                      runner_result_t *result);
int __wrap_series_dir_prepare(const char *dir, const char *plan_path, char *err, size_t err_len);
int __wrap_collect_read(const plan_t *p, const char *series_dir, const series_job_t *jobs, size_t n,
                        series_results_t *out, char *err, size_t err_len);

#define MAX_ARGS 64

static FILE *captured; /* stderr while a command runs */
static char captured_buf[1 << 16];
static bool stopped;   /* the command's parsing ended at one of the stops */
/* Known, reported, not fixed here (host/cli/cli_nodes.c is another's work):
 * pin_cpu refuses --cpu 1.5 with exit 2 and no message. Remove this and the
 * corpus input firmware-cpu-frac checks the fix. */

static FILE *real_stderr; /* the fuzzer's own */

#define CHECK(cond) \
    do { \
        if (!(cond)) { \
            fprintf(real_stderr, "fuzz_cli: broken rule at line %d: %s\n", __LINE__, #cond); \
            abort(); \
        } \
    } while (0)

/* Something on stderr since the command began. */
static bool said_something(void)
{
    fflush(captured);
    return ftell(captured) > 0;
}

static void check_settings(const settings_t *s)
{
    for (int i = 0; i < PARAM_COUNT; i++)
        CHECK(s->fw[i] >= param_table[i].min && s->fw[i] <= param_table[i].max);
    for (int i = 0; i < HPARAM_COUNT; i++)
        CHECK(isfinite(s->hp.v[i]) && s->hp.v[i] >= hparam_table[i].min && s->hp.v[i] <= hparam_table[i].max);
}

/* A whole configuration at the end of parsing: in range, and the machine's
 * checks either pass or refuse with a message. */
static void check_config(const run_config_t *cfg, char *err, size_t err_len)
{
    CHECK(memchr(cfg->specimen, '\0', sizeof cfg->specimen) != NULL);
    CHECK(isfinite(cfg->max_time_s) && cfg->max_time_s >= 0.001 && cfg->max_time_s <= 1e7);
    check_settings(&cfg->settings);
    static run_config_t copy;
    static plant_config_t plant;
    plant_node_config_t node;
    copy = *cfg;
    err[0] = '\0';
    if (run_machine_config(&copy, &plant, &node, err, err_len) != 0) {
        CHECK(err[0] != '\0');
        if (getenv("FUZZ_CLI_VERBOSE"))
            fprintf(real_stderr, "fuzz_cli: the machine's checks refuse: %s\n", err);
    } else {
        check_settings(&copy.settings); /* the calibration too */
    }
}

bool __wrap_cli_parse_number(const char *cmd, const char *opt, const char *text, double lo, double hi, double *out)
{
    const bool ok = __real_cli_parse_number(cmd, opt, text, lo, hi, out);
    if (ok)
        CHECK(isfinite(*out) && *out >= lo && *out <= hi);
    else
        CHECK(said_something());
    return ok;
}

int __wrap_cli_test_option(const char *cmd, int opt, const char *arg, run_config_t *cfg)
{
    const int rc = __real_cli_test_option(cmd, opt, arg, cfg);
    CHECK(rc >= -1 && rc <= 1);
    if (rc < 0) {
        CHECK(said_something());
    } else if (rc > 0) {
        switch (opt) {
        case CLI_OPT_SEED: { /* decimal digits only, and their value */
            CHECK(arg[0] != '\0' && strspn(arg, "0123456789") == strlen(arg));
            char back[32];
            snprintf(back, sizeof back, "%llu", (unsigned long long)cfg->seed);
            const char *digits = arg + strspn(arg, "0");
            CHECK(strcmp(back, *digits ? digits : "0") == 0);
            break;
        }
        case CLI_OPT_SPECIMEN: CHECK(strcmp(cfg->specimen, arg) == 0); break;
        case CLI_OPT_MAX_TIME: CHECK(isfinite(cfg->max_time_s) && cfg->max_time_s >= 0.001 && cfg->max_time_s <= 1e7); break;
        case CLI_OPT_SET: check_settings(&cfg->settings); break;
        case CLI_OPT_METHOD: /* the file's name kept, every key it set in range */
            CHECK(strcmp(cfg->settings.method_file, arg) == 0);
            check_settings(&cfg->settings);
            break;
        default: CHECK(!"an option handled that is not shared");
        }
    }
    return rc;
}

bool __wrap_cli_out_dir(const char *cmd, const char *text, const char **out)
{
    const bool ok = __real_cli_out_dir(cmd, text, out);
    if (ok)
        CHECK(*out != NULL && (*out)[0] != '\0');
    else
        CHECK(said_something());
    return ok;
}

/* The fuzzer keeps its own SIGINT handler. */
void __wrap_cli_catch_stop_signals(void)
{
}

/* Checked as paced_pin_cpu checks, but this process stays where it is. */
int __wrap_paced_pin_cpu(int cpu)
{
    return cpu >= 0 && cpu < 1024 ? 0 : EINVAL;
}

/* The stops: parsing is over, the rest would run a test or open a bus or a file. */
int __wrap_run_open(run_t *r, const run_config_t *cfg, const console_events_t *events, char *err, size_t err_len)
{
    (void)r;
    (void)events;
    check_config(cfg, err, err_len);
    stopped = true;
    snprintf(err, err_len, "fuzz: stopped before the test");
    return -1;
}

specimen_t *__wrap_run_specimen_create(const run_config_t *cfg, char *err, size_t err_len)
{
    check_config(cfg, err, err_len); /* cli_plant ran run_machine_config already */
    stopped = true;
    snprintf(err, err_len, "fuzz: stopped before the specimen");
    return NULL;
}

can_open_status_t __wrap_can_open(can_link_t *link, const char *name, can_mem_bus_t *mem_bus, const char *port_name)
{
    (void)mem_bus;
    (void)port_name;
    CHECK(name != NULL);
    stopped = true;
    link->port = NULL;
    /* The name's parser is the command line's too: a name it takes is whole. */
    const can_open_status_t st = can_bus_parse(name, &link->spec);
    if (st != CAN_OPEN_OK)
        return st;
    CHECK(link->spec.kind == CAN_LINK_MEM || link->spec.kind == CAN_LINK_SOCKETCAN || link->spec.kind == CAN_LINK_UDP);
    CHECK(memchr(link->spec.ifname, '\0', sizeof link->spec.ifname) != NULL);
    CHECK(memchr(link->spec.group, '\0', sizeof link->spec.group) != NULL);
    if (link->spec.kind == CAN_LINK_SOCKETCAN)
        CHECK(link->spec.ifname[0] != '\0');
    link->sys_errno = ECANCELED;
    return CAN_OPEN_E_SYS;
}

int __wrap_outfile_open(outfile_t *f, const char *dir, const char *name)
{
    (void)f;
    CHECK(dir[0] != '\0' && name[0] != '\0');
    stopped = true;
    errno = EINVAL;
    return -1;
}

/* tensile series and calibrate: stopped where a directory would be made or
 * a run started (the plan file and the options are parsed for real). */
int __wrap_runner_run(const char *exe, const runner_job_t *jobs, size_t n, int parallel,
                      void (*progress)(void *ctx, size_t finished, size_t total), void *ctx, int (*stop)(void),
                      runner_result_t *result)
{
    (void)exe, (void)progress, (void)ctx, (void)stop;
    CHECK(n > 0 && parallel >= 1 && jobs[0].argv[0] != NULL && jobs[0].dir[0] != '\0');
    stopped = true;
    memset(result, 0, sizeof *result);
    snprintf(result->first_failure, sizeof result->first_failure, "fuzz: stopped before the runs");
    return -1;
}

int __wrap_series_dir_prepare(const char *dir, const char *plan_path, char *err, size_t err_len)
{
    CHECK(dir[0] != '\0' && plan_path[0] != '\0');
    stopped = true;
    snprintf(err, err_len, "fuzz: stopped before the series' directory");
    return -1;
}

int __wrap_collect_read(const plan_t *p, const char *series_dir, const series_job_t *jobs, size_t n,
                        series_results_t *out, char *err, size_t err_len)
{
    (void)p, (void)series_dir, (void)jobs, (void)n;
    memset(out, 0, sizeof *out);
    stopped = true;
    snprintf(err, err_len, "fuzz: stopped before the results");
    return -1;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (captured == NULL) { /* once: stdout to nowhere, stderr into a buffer while a command runs */
        real_stderr = stderr;
        captured = fmemopen(captured_buf, sizeof captured_buf, "w");
        if (freopen("/dev/null", "w", stdout) == NULL || captured == NULL)
            abort();
    }
    char *argv[MAX_ARGS + 2];
    int argc = 0;
    argv[argc++] = "tensile";
    for (size_t at = 0; at <= size && argc <= MAX_ARGS;) {
        const uint8_t *nul = memchr(data + at, '\0', size - at);
        const size_t len = nul ? (size_t)(nul - (data + at)) : size - at;
        char *arg = malloc(len + 1);
        if (arg == NULL)
            abort();
        memcpy(arg, data + at, len);
        arg[len] = '\0';
        argv[argc++] = arg;
        at += len + 1;
    }
    argv[argc] = NULL;

    /* getopt's state as a fresh process has it: optind = 0 makes glibc forget
     * the previous argv (as every subcommand does again), opterr = 1. */
    optind = 0;
    char *reset[] = { "tensile", NULL };
    (void)getopt(1, reset, "");
    opterr = 1;
    stopped = false;
    rewind(captured);
    stderr = captured;
    const int rc = tensile_main(argc, argv);
    fflush(stdout);
    const bool message = said_something();
    stderr = real_stderr;
    if (getenv("FUZZ_CLI_VERBOSE")) /* what the command said, to read one input's run */
        fprintf(real_stderr, "fuzz_cli: exit %d%s, stderr:\n%.*s", rc, stopped ? " (stopped)" : "",
                (int)ftell(captured), captured_buf);

    /* 0: done (help, params, eds to stdout); 2: refused, with a message; the
     * stops make the command give up (2, or 3 for eds' file). */
    if (!stopped) {
        CHECK(rc == CLI_EXIT_OK || rc == CLI_EXIT_USAGE);
        if (rc != CLI_EXIT_OK)
            CHECK(message);
    }
    for (int i = 1; i < argc; i++)
        free(argv[i]);
    return 0;
}
