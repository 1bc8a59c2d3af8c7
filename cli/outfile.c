/* outfile.c - output files written whole or not at all (see outfile.h).
 *
 * The text goes to PATH.partial and is renamed over PATH once it is all
 * written, so a reader never sees half a file and a failed run leaves an
 * older PATH as it was.  A PATH that exists and is not a regular file -- a
 * FIFO, /dev/stdout, /dev/null -- is written in place instead: renaming
 * over it would replace it, and a program run as root would turn /dev/null
 * into a regular file for everyone. */
#include "outfile.h"

#include "report.h"

#include <stdio.h>
#include <sys/stat.h>

int cli_outfile_open(cli_outfile *o, const char *path)
{
    struct stat sb;
    o->path = path;
    o->in_place = stat(path, &sb) == 0 && !S_ISREG(sb.st_mode);
    int len =
        snprintf(o->partial, sizeof o->partial, "%s%s", path, o->in_place ? "" : ".partial");
    if (len < 0 || (size_t)len >= sizeof o->partial)
        return cli_fail(LG_ERR_USAGE, "the file name '%s' is too long", path);
    o->f = fopen(o->partial, "w");
    if (!o->f) return cli_fail(LG_ERR_IO, "cannot write %s", o->partial);
    return 0;
}

lg_status cli_outfile_close(cli_outfile *o, lg_status st, bool keep_partial)
{
    bool closed = fclose(o->f) == 0;
    o->f = NULL;
    if (st == LG_OK && (!closed || (!o->in_place && rename(o->partial, o->path) != 0))) {
        fprintf(stderr, "lagrange: cannot write %s\n", o->path);
        st = LG_ERR_IO;
    }
    if (st != LG_OK && !o->in_place && !keep_partial) remove(o->partial);
    return st;
}
