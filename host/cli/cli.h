/* cli.h - the `tensile` subcommands and their exit codes (host/cli/main.c's table). */
#ifndef CLI_H
#define CLI_H

#include "host/common/version.h" /* TENSILE_VERSION */

#define CLI_VERSION TENSILE_VERSION

enum {
    CLI_EXIT_OK = 0,
    CLI_EXIT_TEST_FAILED = 1, /* the test ran but did not complete */
    CLI_EXIT_USAGE = 2,       /* bad option, key or value; nothing written */
    CLI_EXIT_IO = 3,          /* an output could not be written */
    CLI_EXIT_SIGNAL = 128,    /* + the signal: stopped by SIGINT (130), SIGTERM (143), SIGHUP (129);
                                 the drive stopped, the files written whole and marked interrupted */
};

int cli_run(int argc, char **argv);
int cli_params(int argc, char **argv);
int cli_eds(int argc, char **argv);
int cli_method(int argc, char **argv);
/* host/cli/cli_series.c, cli_calibrate.c: test series and calibration (docs/series.md) */
int cli_series(int argc, char **argv);
int cli_calibrate(int argc, char **argv);
/* host/cli/cli_nodes.c: each node as its own process on a real bus */
int cli_firmware(int argc, char **argv);
int cli_plant(int argc, char **argv);
int cli_console(int argc, char **argv);
int cli_gateway(int argc, char **argv);

#endif /* CLI_H */
