/* cli_progress.h - one refreshing progress line on a terminal for a long command.
 *
 * `tensile run` (and later a series or a calibration) shows where its test
 * is: machine time, state, force, strain, the DEM's broken bonds and an
 * estimate of the wall time left, redrawn in place on stderr ten times a
 * second. Only for a person watching: silent with --quiet or when stdout or
 * stderr is not a terminal (a script, a pipe, a log file gets none of it),
 * and the line is erased before anything else is printed. */
#ifndef CLI_PROGRESS_H
#define CLI_PROGRESS_H

#include <stdbool.h>              /* bool */
#include <stdint.h>               /* uint8_t */
#include "host/common/settings.h" /* settings_t */

typedef struct {
    bool enabled;
    double wall0_s;      /* wall clock at cli_progress_start */
    double next_draw_s;  /* wall clock of the next redraw */
    bool drawn;          /* a line is on the terminal */
} cli_progress_t;

typedef struct {
    double machine_s;     /* machine time of the run */
    const char *state;    /* the controller's state, by name */
    double force_n;
    double strain_pct;    /* from the end of the preload (the toe's zero is known only at the end) */
    long bonds_broken;    /* a DEM specimen's broken bonds; < 0 for another specimen */
    double machine_left_s; /* estimate of the machine time still to run; < 0 unknown */
} cli_progress_values_t;

/* Enabled unless quiet, when both stdout and stderr are terminals. */
void cli_progress_start(cli_progress_t *p, bool quiet);
/* True when a redraw is due (the first call, then every 0.1 s): fill the
 * values then and call cli_progress_draw. */
bool cli_progress_due(cli_progress_t *p);
void cli_progress_draw(cli_progress_t *p, const cli_progress_values_t *v);
/* Erase the line (before the command prints its results). */
void cli_progress_end(cli_progress_t *p);

/* The machine time a tensile test still needs, from the method: in the
 * pull, the crosshead travel to the nominal break strain (the elastic
 * specimen's strength / modulus, also the calibration target of the default
 * DEM) at the test speed, then the way back at the return speed; in the
 * return, the way back. < 0 where there is no estimate (the pull has gone
 * past the nominal break, a CSV curve, a hold, a fault). */
double cli_progress_machine_left_s(const settings_t *s, uint8_t state, double extension_mm, double position_mm,
                                   bool nominal_break_known);

#endif /* CLI_PROGRESS_H */
