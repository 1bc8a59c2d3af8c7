/* statespace.c - `lagrange statespace MODEL [--json] [--octave FILE.m]
 * [--set NAME=VALUE]...`: A, B (and C, D for the outputs) about the static
 * equilibrium, as tables or JSON on standard output, and optionally as a
 * MATLAB/Octave script, whole or absent (cli_outfile). */
#include "commands.h"
#include "load.h"
#include "outfile.h"
#include "report.h"

#include <stdio.h>

static int write_octave(const char *path, const lg_statespace *ss)
{
    if (!*path) return cli_fail(LG_ERR_USAGE, "--octave needs a file name");
    cli_outfile out;
    int rc = cli_outfile_open(&out, path);
    if (rc) return rc;
    char *err = NULL;
    lg_status st =
        cli_outfile_close(&out, lg_statespace_write(ss, LG_SS_OCTAVE, out.f, &err), false);
    return cli_report(st, err);
}

int cli_cmd_statespace(const cli_args *a)
{
    int rc = cli_check_known(a);
    if (rc) return rc;
    lg_system *s;
    if ((rc = cli_load(a, &s)) != 0) return rc;
    char *err = NULL;
    lg_statespace *ss = NULL;
    lg_status st = lg_system_statespace(s, &ss, &err);
    if (st != LG_OK) {
        lg_system_free(s);
        return cli_report(st, err);
    }
    const char *octave = cli_opt(a, "--octave");
    rc = octave ? write_octave(octave, ss) : 0;
    if (rc == 0) {
        lg_ss_format fmt = cli_flag(a, "--json") ? LG_SS_JSON : LG_SS_TEXT;
        st = lg_statespace_write(ss, fmt, stdout, &err);
        rc = cli_report(st, err);
    }
    lg_statespace_free(ss);
    lg_system_free(s);
    return rc;
}
