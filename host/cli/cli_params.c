/* cli_params.c - `tensile params`: every key with unit, default and range. */
#include <getopt.h>               /* getopt_long */
#include <stdio.h>                /* printf */
#include "cli.h"                  /* exit codes */
#include "cli_options.h"          /* cli_extra_argument */
#include "host/common/settings.h" /* settings_print_table */

int cli_params(int argc, char **argv)
{
    static const struct option options[] = { { "help", no_argument, NULL, 'h' }, { 0, 0, 0, 0 } };
    int opt;
    optind = 0; /* glibc: 0 resets getopt's state too (1 keeps its place inside an old argv's -abc) */
    while ((opt = getopt_long(argc, argv, "h", options, NULL)) != -1) {
        if (opt == 'h') {
            printf("usage: tensile params\n\nLists every KEY that `tensile run --set KEY=VALUE` takes, with its "
                   "unit,\ndefault, allowed range and meaning. Values are in the unit the key names.\n"
                   "A controller key also has its object INDEX (subindex 0) in the controller's\n"
                   "dictionary and the STORED unit of the integer SDO carries (`tensile eds`).\n");
            return CLI_EXIT_OK;
        }
        return CLI_EXIT_USAGE;
    }
    if (cli_extra_argument("params", argc, argv))
        return CLI_EXIT_USAGE;
    settings_print_table(stdout);
    return CLI_EXIT_OK;
}
