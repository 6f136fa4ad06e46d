/* cli_options.c - the options every test-running subcommand shares (see cli_options.h). */
#include "cli_options.h"
#include <errno.h>  /* errno */
#include <getopt.h> /* optind */
#include <signal.h> /* sigaction */
#include <stdio.h>  /* fprintf */
#include <stdint.h> /* UINT64_MAX */
#include <stdlib.h> /* strtod, strtoull */
#include <string.h> /* strlen, strcpy */
#include "cli.h"                /* CLI_EXIT_USAGE */
#include "host/common/method.h" /* method_load */

int cli_bad_option(const char *cmd, char *const argv[], void (*usage)(FILE *))
{
    fprintf(stderr, "tensile %s: unknown or incomplete option '%s'\n", cmd, argv[optind - 1]);
    usage(stderr);
    return CLI_EXIT_USAGE;
}

bool cli_extra_argument(const char *cmd, int argc, char *const argv[])
{
    if (optind >= argc)
        return false;
    fprintf(stderr, "tensile %s: unexpected argument '%s'\n", cmd, argv[optind]);
    return true;
}

bool cli_parse_number(const char *cmd, const char *opt, const char *text, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (*text == '\0' || *end != '\0' || errno || !(v >= lo && v <= hi)) {
        fprintf(stderr, "tensile %s: %s wants a number in [%g, %g], got '%s'\n", cmd, opt, lo, hi, text);
        return false;
    }
    *out = v;
    return true;
}

static volatile sig_atomic_t stop_signal;

static void on_stop_signal(int sig)
{
    stop_signal = sig;
}

void cli_catch_stop_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal; /* no SA_RESTART: a blocking wait returns */
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
}

int cli_stop_signal(void)
{
    return stop_signal;
}

bool cli_out_dir(const char *cmd, const char *text, const char **out)
{
    if (text[0] == '\0') {
        fprintf(stderr, "tensile %s: --out wants a directory name, got an empty one\n", cmd);
        return false;
    }
    *out = text;
    return true;
}

int cli_test_option(const char *cmd, int opt, const char *arg, run_config_t *cfg)
{
    char err[512], *end;
    switch (opt) {
    case CLI_OPT_SEED:
        /* Decimal digits only: strtoull alone takes " -1" (as 2^64 - 1), "010"
         * (as 8) and "0x10". */
        errno = 0;
        cfg->seed = strtoull(arg, &end, 10);
        if (strspn(arg, "0123456789") != strlen(arg) || *arg == '\0' || *end != '\0' || errno) {
            fprintf(stderr, "tensile %s: --seed wants a decimal integer from 0 to %llu, got '%s'\n", cmd,
                    (unsigned long long)UINT64_MAX, arg);
            return -1;
        }
        return 1;
    case CLI_OPT_SPECIMEN:
        if (strlen(arg) >= sizeof cfg->specimen) {
            fprintf(stderr, "tensile %s: --specimen name too long\n", cmd);
            return -1;
        }
        strcpy(cfg->specimen, arg);
        return 1;
    case CLI_OPT_MAX_TIME:
        return cli_parse_number(cmd, "--max-time", arg, 0.001, 1e7, &cfg->max_time_s) ? 1 : -1;
    case CLI_OPT_SET:
        if (settings_assign(&cfg->settings, arg, err, sizeof err) != 0) {
            fprintf(stderr, "tensile %s: --set %s\n", cmd, err);
            return -1;
        }
        return 1;
    case CLI_OPT_METHOD: /* the file whole or not at all; a --set keeps its value */
        if (method_load(&cfg->settings, arg, err, sizeof err) != 0) {
            fprintf(stderr, "tensile %s: --method %s\n", cmd, err);
            return -1;
        }
        return 1;
    default:
        return 0;
    }
}
