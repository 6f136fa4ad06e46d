/* cli_eds.c - `tensile eds`: the controller's object dictionary as an EDS (CiA 306). */
#include <errno.h>                /* errno */
#include <getopt.h>               /* getopt_long */
#include <stdio.h>                /* printf, fprintf */
#include <string.h>               /* strerror, strrchr */
#include "cli.h"                  /* exit codes */
#include "cli_options.h"          /* cli_extra_argument */
#include "host/common/od.h"       /* od_write_eds */
#include "host/common/outfile.h"  /* outfile_t: whole or nothing */

int cli_eds(int argc, char **argv)
{
    static const struct option options[] = {
        { "out", required_argument, NULL, 'o' }, { "help", no_argument, NULL, 'h' }, { 0, 0, 0, 0 }
    };
    const char *out = NULL;
    int opt;
    optind = 0; /* glibc: 0 resets getopt's state too (1 keeps its place inside an old argv's -abc) */
    while ((opt = getopt_long(argc, argv, "o:h", options, NULL)) != -1) {
        if (opt == 'o') {
            out = optarg;
        } else if (opt == 'h') {
            printf("usage: tensile eds [--out FILE]\n\nWrites the controller's object dictionary as an EDS file "
                   "(CiA 306, the INI file\nCANopen tools read): every parameter of `tensile params` with its "
                   "index,\nsubindex 0, INTEGER32, access, default, limits, factor and units. To stdout,\n"
                   "or to FILE, which appears whole or not at all. docs/tensile.eds is its output.\n");
            return CLI_EXIT_OK;
        } else {
            return CLI_EXIT_USAGE;
        }
    }
    if (cli_extra_argument("eds", argc, argv))
        return CLI_EXIT_USAGE;
    if (out == NULL)
        return od_write_eds(stdout) == 0 && fflush(stdout) == 0 ? CLI_EXIT_OK : CLI_EXIT_IO;
    char dir[4096];
    const char *slash = strrchr(out, '/');
    const char *name = slash ? slash + 1 : out;
    if ((size_t)snprintf(dir, sizeof dir, "%.*s", slash ? (int)(slash - out) : 1, slash ? out : ".") >= sizeof dir
        || *name == '\0') {
        fprintf(stderr, "tensile eds: bad output path '%s'\n", out);
        return CLI_EXIT_USAGE;
    }
    if (slash == out)
        snprintf(dir, sizeof dir, "/");
    outfile_t f;
    if (outfile_open(&f, dir, name) != 0) {
        fprintf(stderr, "tensile eds: cannot write %s: %s\n", out, strerror(errno));
        return CLI_EXIT_IO;
    }
    if (od_write_eds(f.fp) != 0 || outfile_commit(&f) != 0) {
        fprintf(stderr, "tensile eds: cannot write %s: %s\n", out, strerror(errno));
        outfile_discard(&f);
        return CLI_EXIT_IO;
    }
    return CLI_EXIT_OK;
}
