/* cli_options.h - the options every test-running subcommand shares. */
#ifndef CLI_OPTIONS_H
#define CLI_OPTIONS_H

#include "host/lockstep/run.h" /* run_config_t */

#include <stdbool.h>           /* bool */
#include <stdio.h>             /* FILE */

/* getopt_long letters of the shared options: --seed N, --specimen NAME,
 * --set KEY=VALUE, --max-time S, --method FILE. Put them in each command's
 * option table (CLI_OPTION_METHOD is --method's entry). */
#define CLI_OPT_SEED 's'
#define CLI_OPT_SPECIMEN 'p'
#define CLI_OPT_SET 'S'
#define CLI_OPT_MAX_TIME 'm'
#define CLI_OPT_METHOD 'M'
#define CLI_OPTION_METHOD { "method", required_argument, NULL, CLI_OPT_METHOD }

/* Handle one shared option for command cmd ("run", "plant", ...): 1 handled,
 * 0 not a shared option, -1 refused (the message is printed). */
int cli_test_option(const char *cmd, int opt, const char *arg, run_config_t *cfg);

/* The number in text for option opt of command cmd, within [lo, hi]; false
 * with the message printed. Every command's numeric options go through here. */
/* SIGINT, SIGTERM and SIGHUP set a flag instead of ending the process, so
 * that a node stops its drive and writes whole files before it leaves (a lab
 * stops a test with Ctrl-C). cli_stop_signal() is the signal seen, 0 if none. */
void cli_catch_stop_signals(void);
int cli_stop_signal(void);

/* --out DIR: a directory name (not empty); false with the message printed. */
bool cli_out_dir(const char *cmd, const char *text, const char **out);
bool cli_parse_number(const char *cmd, const char *opt, const char *text, double lo, double hi, double *out);

/* An option getopt refused (unknown, or its argument missing): the message
 * naming it, the command's usage on stderr; returns CLI_EXIT_USAGE. */
int cli_bad_option(const char *cmd, char *const argv[], void (*usage)(FILE *));
/* Arguments left after the options (argv[optind] on): the message naming the
 * first; true when there is one. */
bool cli_extra_argument(const char *cmd, int argc, char *const argv[]);

#endif /* CLI_OPTIONS_H */
