/* outfile.h - an output file written whole or not at all.
 *
 * Prefix cli_outfile_.  The text goes to PATH.partial, renamed over PATH
 * when complete; a PATH that is not a regular file (a FIFO, /dev/null) is
 * written in place.  Failures are reported (report.h).
 */
#ifndef LG_CLI_OUTFILE_H
#define LG_CLI_OUTFILE_H

#include "lagrange.h"

#include <stdbool.h>
#include <stdio.h>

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
#endif
