/* codegen.c - `lagrange codegen`: the equations as a self-contained C99
 * file.
 *
 * With -o FILE the code goes to FILE.partial first and is renamed to FILE
 * when it is complete, so FILE is whole or absent (and an older FILE stays
 * as it was when generation fails).
 */
#include "commands.h"
#include "load.h"
#include "outfile.h"
#include "report.h"

#include <stdio.h>
#include <string.h>

static lg_status write_to_file(lg_system *s, const lg_codegen_opts *o, const char *path,
                               char **err)
{
    cli_outfile out;
    int rc = cli_outfile_open(&out, path);
    if (rc) return (lg_status)rc;
    return cli_outfile_close(&out, lg_system_write_c(s, o, out.f, err), false);
}

int cli_cmd_codegen(const cli_args *a)
{
    int rc = cli_check_known(a);
    if (rc) return rc;
    lg_codegen_opts o = lg_codegen_default_opts();
    o.name = cli_opt(a, "--name");
    o.header_only = cli_flag(a, "--header");
    const char *path = cli_opt(a, "-o");
    const char *long_path = cli_opt(a, "--output");
    if (path && long_path)
        return cli_fail(LG_ERR_USAGE, "give the output file once (-o or --output)");
    if (!path) path = long_path;
    if (path && (!*path || strcmp(path, "-") == 0)) path = NULL; /* standard output */
    lg_system *s;
    if ((rc = cli_load(a, &s)) != 0) return rc;
    char *err = NULL;
    lg_status st =
        path ? write_to_file(s, &o, path, &err) : lg_system_write_c(s, &o, stdout, &err);
    lg_system_free(s);
    if (st != LG_OK && !err) return (int)st; /* already reported by cli_fail */
    return cli_report(st, err);
}
