/* cli_operator.h - `tensile console` on a terminal: the operator's interactive session (docs/console.md). */
#ifndef CLI_OPERATOR_H
#define CLI_OPERATOR_H

#include <stdbool.h>           /* bool */
#include <stddef.h>            /* size_t */
#include "hal/can_open.h"      /* can_link_t */
#include "host/lockstep/run.h" /* run_config_t */

/* A run's settings completed for a console process (cli_nodes.c): the
 * machine's checks and calibration, the separate processes' sensor timeout,
 * the telemetry decimated to fit the bus. 0, or -1 with why in err. */
typedef int (*cli_console_settings_fn)(run_config_t *cfg, double bitrate, char *err, size_t err_len);

typedef struct {
    const run_config_t *base; /* the options, without --method */
    const char *method;       /* --method FILE, or NULL */
    cli_console_settings_fn complete;
    can_link_t *link;         /* the bus, open */
    const char *bus;          /* its name, for the screen */
    const char *out_dir;      /* the first test's directory; the next ones DIR-2, DIR-3 ... */
    double bitrate;
    double wait_s;            /* how long a START waits for the plant */
    bool want_plot;
} cli_operator_args_t;

/* The session until `quit` (or a stop signal): an exit status. */
int cli_operator(const cli_operator_args_t *a);

#endif /* CLI_OPERATOR_H */
