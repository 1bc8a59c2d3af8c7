/* args.h - the command line of one subcommand: its options and the model.
 *
 * Prefix cli_.  The commands' options are described by cli_option lists
 * (commands.c holds them, one list per command); cli_args_parse splits argv
 * into options and the MODEL, and cli_check_known then holds the options
 * against the command's list.  The cli_args keeps pointers into argv and
 * into the list, so it lives no longer than they do.  Errors are reported
 * at once (report.h) and returned as the exit code; 0 is success.
 */
#ifndef LG_CLI_ARGS_H
#define LG_CLI_ARGS_H

#include <stdbool.h>

#define CLI_MAX_OPTS 256

/* One option a command knows. */
typedef struct cli_option {
    const char *name;  /* "--t-end", "-o"; NULL ends a list */
    const char *value; /* its value as the help writes it ("T"), NULL for a flag */
    const char *about; /* one line: what it does */
} cli_option;

/* One option as given. */
typedef struct cli_opt_item {
    char key[64];      /* the option name without "=value" */
    const char *value; /* NULL for a flag */
} cli_opt_item;

typedef struct cli_args {
    const char *model;
    bool help;
    const cli_option *known; /* the command's options (set by the caller) */
    cli_opt_item opts[CLI_MAX_OPTS];
    int nopts;
    const char *stray; /* a second MODEL argument, reported by cli_check_known
                          after the options: `--nmodes 3` is the unknown
                          option --nmodes, not an unexpected '3' */
} cli_args;

/* Whether an option, written anywhere, takes a value: the splitter needs it
 * to know whether `--dt 0.1` is one option or an option and the MODEL. */
typedef bool (*cli_takes_value_fn)(const char *name);

/* Splits argv (after the command) into the MODEL, --help and options. */
int cli_args_parse(int argc, char **argv, cli_takes_value_fn takes_value, cli_args *a);
/* Rejects an option not in a->known, a value given to a flag, and then a
 * stray argument. */
int cli_check_known(const cli_args *a);
/* The last value of an option ("" for a flag), or NULL when absent. */
const char *cli_opt(const cli_args *a, const char *key);
bool cli_flag(const cli_args *a, const char *key);
/* A whole finite number, nothing after it. */
bool cli_parse_double(const char *s, double *out);
/* --speeds "U0:U1:N" with 0 < U0 < U1 and N a whole number from 2 to
 * 100000 (flutter, report, sweep's --run flutter); 0, or the exit code of
 * the failure it reported (`context` begins the message: "" or "--run
 * flutter: "). */
int cli_parse_speeds(const char *text, const char *context, double *u0, double *u1, int *n);
#endif
