/* cli.h - what the command-line program's files share. */
#ifndef LG_CLI_H
#define LG_CLI_H

#include "lagrange.h"

#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>

#define CLI_MAX_OPTS 256

typedef struct cli_opt_item {
    const char *name;           /* as written */
    char key[64];               /* the option name without "=value" */
    const char *value;          /* NULL for a flag */
} cli_opt_item;

typedef struct cli_args {
    const char *model;
    bool help;
    cli_opt_item opts[CLI_MAX_OPTS];
    int nopts;
} cli_args;

typedef struct cli_state {      /* a state from --at or --about */
    double *q, *v, t;
} cli_state;

int cli_fail(lg_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* Prints err (if any), frees it, returns st as an exit code. */
int cli_report(lg_status st, char *err);
bool cli_parse_double(const char *s, double *out);
/* The last value of an option ("" for a flag), or NULL when absent. */
const char *cli_opt(const cli_args *a, const char *key);
bool cli_flag(const cli_args *a, const char *key);
int cli_check_known(const cli_args *a, const char *const *known);
int cli_load(const cli_args *a, lg_system **out);
/* Parses "q1=0.1,q1'=2,t=0.5" (velocities and t only when `full`). */
int cli_parse_state(const lg_system *s, const char *text, bool full, cli_state *out);
void cli_state_free(cli_state *st);

/* An output file written whole or not at all (outfile.c): PATH.partial,
 * renamed over PATH when complete; a PATH that is not a regular file (a
 * FIFO, /dev/null) is written in place. */
typedef struct cli_outfile {
    FILE *f;
    const char *path;
    bool in_place;
    char partial[4096];
} cli_outfile;

/* 0, or the exit code of a failure it has reported. */
int cli_outfile_open(cli_outfile *o, const char *path);
/* Closes the file; when st is LG_OK and all was written, puts it in place
 * (LG_ERR_IO, reported, when that fails).  Otherwise removes the partial
 * file unless keep_partial.  Returns the status. */
lg_status cli_outfile_close(cli_outfile *o, lg_status st, bool keep_partial);

int cli_cmd_modes(const cli_args *a);
int cli_cmd_simulate(const cli_args *a);
int cli_cmd_codegen(const cli_args *a);
int cli_cmd_flutter(const cli_args *a);
#endif
