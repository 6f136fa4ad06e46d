/* main.c - the `tensile` command: one table of subcommands.
 *
 * Exit status (every subcommand): 0 done, 1 the test did not complete (a
 * fault, no break, a timeout), 2 bad usage or input (nothing was written),
 * 3 an output file could not be written. */
#include <stdio.h>  /* fprintf */
#include <string.h> /* strcmp */
#include "cli.h"    /* the subcommands */

typedef struct {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} subcommand_t;

static const subcommand_t subcommands[] = {
    { "run", cli_run, "run a complete virtual tensile test (controller + plant + console, lockstep)" },
    { "params", cli_params, "list every KEY of --set with unit, default and range" },
    { "method", cli_method, "save a test method file (tensile method save FILE); --method FILE loads one" },
    { "series", cli_series, "a test series from a plan file (-j N, --emit gnu-parallel|slurm): summary, ANOVA" },
    { "calibrate", cli_calibrate, "find the DEM micro-parameters for a target modulus and strength: a material file" },
    { "eds", cli_eds, "the controller's object dictionary as an EDS file (CiA 306) for CANopen tools" },
    { "firmware", cli_firmware, "the controller as its own node on a real bus (--bus), paced on the wall clock" },
    { "plant", cli_plant, "the plant (drive, sensors, specimen) as its own node on a real bus" },
    { "console", cli_console, "the operator's console as its own node: configure, start, record a test" },
    { "gateway", cli_gateway, "a controller board's serial line (SLCAN, e.g. qemu's) onto a real bus" },
};
#define SUBCOMMAND_COUNT (sizeof subcommands / sizeof subcommands[0])

static void usage(FILE *out)
{
    fprintf(out, "usage: tensile COMMAND [OPTIONS]\n\ncommands:\n");
    for (size_t i = 0; i < SUBCOMMAND_COUNT; i++)
        fprintf(out, "  %-10s %s\n", subcommands[i].name, subcommands[i].summary);
    fprintf(out, "\n'tensile COMMAND --help' describes a command's options.\n"
                 "exit status: 0 done, 1 test not completed, 2 bad usage or input, 3 output error,\n"
                 "128 + N stopped by signal N\n");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return CLI_EXIT_USAGE;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "help") == 0) {
        usage(stdout);
        return CLI_EXIT_OK;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("tensile %s\n", CLI_VERSION);
        return CLI_EXIT_OK;
    }
    for (size_t i = 0; i < SUBCOMMAND_COUNT; i++)
        if (strcmp(argv[1], subcommands[i].name) == 0)
            return subcommands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "tensile: unknown command '%s'\n", argv[1]);
    usage(stderr);
    return CLI_EXIT_USAGE;
}
