/* cli_method.c - `tensile method save FILE`: a test method file from the defaults and --set. */
#include <errno.h>                 /* errno */
#include <getopt.h>                /* getopt_long */
#include <stdio.h>                 /* fprintf */
#include <string.h>                /* strcmp, strrchr, strerror */
#include "cli.h"                   /* exit codes */
#include "cli_options.h"           /* cli_test_option, CLI_OPTION_METHOD */
#include "host/common/method.h"    /* method_write */
#include "host/common/outfile.h"   /* outfile_* */

static void usage(FILE *out)
{
    fprintf(out,
            "usage: tensile method save FILE [--method FILE] [--set KEY=VALUE]...\n\n"
            "Writes a test method: the method's keys (the pull, the specimen, the load cell,\n"
            "modulus, toe, yield and break) with their current values, the defaults unless\n"
            "--method or --set gave others, each with its unit, range and meaning as a\n"
            "comment; then every other key a --set (or the method loaded) gave. FILE '-' is\n"
            "the standard output. A run takes it back with --method FILE:\n\n"
            "  tensile method save lab.method --set speed_mm_per_min=10 --set neck_width_mm=4\n"
            "  tensile run --method lab.method --out t1\n\n"
            "The file: one KEY = VALUE a line, in the unit the key names ('#' starts a\n"
            "comment); every KEY one of `tensile params`, each at most once. A bad line (an\n"
            "unknown key, a bad value, a key twice) is an error naming the file and the line,\n"
            "and nothing runs or is written. A --set wins over the method file, before or\n"
            "after --method. docs/methods.md has the whole story.\n\n"
            "exit status: 0 written, 2 bad usage or input (nothing written), 3 FILE could not\n"
            "be written\n");
}

/* FILE into its directory and name, for outfile_open (a part file renamed). */
static int write_method_file(const char *path, const settings_t *s)
{
    if (strcmp(path, "-") == 0) {
        method_write(stdout, s);
        return fflush(stdout) == 0 ? 0 : -1;
    }
    char dir[4096];
    const char *slash = strrchr(path, '/');
    const char *name = slash ? slash + 1 : path;
    size_t dir_len = slash ? (size_t)(slash - path) : 0;
    if (dir_len >= sizeof dir || *name == '\0') {
        errno = *name == '\0' ? EISDIR : ENAMETOOLONG;
        return -1;
    }
    if (slash) {
        memcpy(dir, path, dir_len);
        dir[dir_len] = '\0';
        if (dir_len == 0)
            strcpy(dir, "/");
    } else {
        strcpy(dir, ".");
    }
    outfile_t f;
    if (outfile_open(&f, dir, name) != 0)
        return -1;
    method_write(f.fp, s);
    return outfile_commit(&f);
}

int cli_method(int argc, char **argv)
{
    static const struct option options[] = {
        { "set", required_argument, NULL, CLI_OPT_SET },
        CLI_OPTION_METHOD,
        { "help", no_argument, NULL, 'h' },
        { 0, 0, 0, 0 },
    };
    if (argc >= 2 && (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0)) {
        usage(stdout);
        return CLI_EXIT_OK;
    }
    if (argc < 3 || strcmp(argv[1], "save") != 0) {
        fprintf(stderr, "tensile method: %s\n", argc < 2 ? "which? (save)" :
                strcmp(argv[1], "save") != 0 ? "unknown action (save is the one)" : "save wants a FILE");
        usage(stderr);
        return CLI_EXIT_USAGE;
    }
    static run_config_t cfg;
    run_config_defaults(&cfg);
    int opt;
    argc--; /* "save" in the program name's place: FILE may come before or after the options */
    argv++;
    optind = 0; /* glibc: 0 resets getopt's state too (1 keeps its place inside an old argv's -abc) */
    opterr = 0;
    while ((opt = getopt_long(argc, argv, "S:M:h", options, NULL)) != -1) {
        int shared = cli_test_option("method", opt, optarg, &cfg);
        if (shared < 0)
            return CLI_EXIT_USAGE;
        if (shared > 0)
            continue;
        if (opt == 'h') {
            usage(stdout);
            return CLI_EXIT_OK;
        }
        return cli_bad_option("method", argv, usage);
    }
    if (optind != argc - 1) {
        fprintf(stderr, "tensile method save: %s\n", optind >= argc ? "wants a FILE" : "one FILE only");
        return CLI_EXIT_USAGE;
    }
    const char *path = argv[optind];
    char err[512];
    if (settings_check(&cfg.settings, err, sizeof err) != 0) { /* a method that could never run */
        fprintf(stderr, "tensile method save: %s; nothing written\n", err);
        return CLI_EXIT_USAGE;
    }
    if (write_method_file(path, &cfg.settings) != 0) {
        fprintf(stderr, "tensile method save: cannot write %s: %s\n", path, strerror(errno));
        return CLI_EXIT_IO;
    }
    return CLI_EXIT_OK;
}
