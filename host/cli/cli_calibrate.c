/* cli_calibrate.c - `tensile calibrate` (placeholder, filled in below). */
#include "cli.h"
int cli_calibrate(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return CLI_EXIT_USAGE;
}
