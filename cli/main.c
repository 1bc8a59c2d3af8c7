/* main.c - the `lagrange` command-line program: a thin client of the public
 * API (include/lagrange.h).  It finds the command in the table (commands.c),
 * splits the arguments (args.c) and runs the command, which checks its
 * options, loads the model, applies --set and calls the library.
 *
 * Exit status: the lg_status of the first failure (see lagrange.h), 0 on
 * success.
 */
#include "commands.h"

#include "lagrange.h"

#include <stdio.h>
#include <string.h>

/* What went to standard output must have arrived: `--help > /dev/full`
 * is a failure to write (exit 4), not a success. */
static int finish(int rc)
{
    if (fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, "lagrange: cannot write the standard output\n");
        return rc ? rc : LG_ERR_IO;
    }
    return rc;
}

static int dispatch(int argc, char **argv)
{
    if (argc < 2) {
        cli_command_usage(stderr);
        return LG_ERR_USAGE;
    }
    const char *name = argv[1];
    if (strcmp(name, "--help") == 0 || strcmp(name, "-h") == 0 || strcmp(name, "help") == 0) {
        cli_command_usage(stdout);
        return 0;
    }
    if (strcmp(name, "--version") == 0) {
        printf("lagrange %s\n", LAGRANGE_VERSION);
        return 0;
    }
    const cli_command *cmd = cli_command_find(name);
    if (!cmd) {
        fprintf(stderr, "lagrange: unknown command '%s'\n", name);
        cli_command_usage(stderr);
        return LG_ERR_USAGE;
    }
    cli_args args;
    int rc = cli_args_parse(argc - 2, argv + 2, cli_command_takes_value, &args);
    if (rc) return rc;
    if (args.help) {
        fputs(cmd->help, stdout);
        return 0;
    }
    args.known = cmd->options;
    return cmd->run(&args);
}

int main(int argc, char **argv) { return finish(dispatch(argc, argv)); }
