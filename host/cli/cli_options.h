/* cli_options.h - the options every test-running subcommand shares. */
#ifndef CLI_OPTIONS_H
#define CLI_OPTIONS_H

#include "host/lockstep/run.h" /* run_config_t */

/* getopt_long letters of the shared options: --seed N, --specimen NAME,
 * --set KEY=VALUE. Put them in each command's option table. */
#define CLI_OPT_SEED 's'
#define CLI_OPT_SPECIMEN 'p'
#define CLI_OPT_SET 'S'

/* Handle one shared option for command cmd ("run", "plant", ...): 1 handled,
 * 0 not a shared option, -1 refused (the message is printed). */
int cli_test_option(const char *cmd, int opt, const char *arg, run_config_t *cfg);

#endif /* CLI_OPTIONS_H */
