/* outfile.h - an output file written whole or not at all.
 *
 * Prefix cli_outfile_.  The text goes to a temporary of its own (mkstemp:
 * .NAME.XXXXXX beside the file), renamed over the file when complete, so
 * a reader never sees half a file and two runs writing one file never mix
 * (the last to finish wins whole).  A path through symbolic links is
 * resolved first and the target replaced, never the link.  A path that is
 * not a regular file (a FIFO, /dev/null) and every path under /dev/ or
 * /proc/ (/dev/stdout, /proc/self/fd/1) is written in place.  While a
 * temporary exists, SIGINT, SIGTERM, SIGHUP and SIGQUIT remove it before
 * the program dies of the signal (exit 128 + the signal).  Failures are
 * reported (report.h).
 */
#ifndef LG_CLI_OUTFILE_H
#define LG_CLI_OUTFILE_H

#include "lagrange.h"

#include <stdbool.h>
#include <stdio.h>

#define CLI_OUTFILE_PATH_MAX 4096

typedef struct cli_outfile {
    FILE *f;
    const char *path; /* as the user wrote it, for messages */
    bool in_place;
    char target[CLI_OUTFILE_PATH_MAX];  /* the file replaced (links resolved) */
    char temp[CLI_OUTFILE_PATH_MAX];    /* the temporary, while it exists */
    char partial[CLI_OUTFILE_PATH_MAX]; /* TARGET.partial: where a kept
                                           failed run's text ends up */
} cli_outfile;

/* The model file being read: no output may replace it (`--csv MODEL`). */
void cli_outfile_protect(const char *input_path);
/* 0, or the exit code of a failure it has reported. */
int cli_outfile_open(cli_outfile *o, const char *path);
/* Closes the file; when st is LG_OK and all was written, puts it in place
 * (LG_ERR_IO, reported, when that fails).  Otherwise removes the temporary,
 * or with keep_partial renames it to o->partial.  Returns the status. */
lg_status cli_outfile_close(cli_outfile *o, lg_status st, bool keep_partial);
#endif
