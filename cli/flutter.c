/* flutter.c - `lagrange flutter MODEL --speeds U0:U1:N [--method pk|k]
 * [--theory T] [--speed-unit UNIT] [--json] [--plot FILE.svg]
 * [--set NAME=VALUE]...`: the flutter summary table (or JSON) of the
 * model's lifting surfaces, and the V-g and V-f diagrams.  The SVG is
 * written to FILE.partial and renamed when complete, so FILE is whole or
 * absent. */
#include "commands.h"
#include "load.h"
#include "outfile.h"
#include "report.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* --speeds, required. */
static int parse_speeds(const char *text, lg_flutter_run_opts *o)
{
    if (!text) return cli_fail(LG_ERR_USAGE, "flutter needs --speeds U0:U1:N (see --help)");
    return cli_parse_speeds(text, "", &o->speed_min, &o->speed_max, &o->nspeeds);
}

static int parse_options(const cli_args *a, lg_flutter_run_opts *o)
{
    int rc = cli_check_known(a);
    if (rc) return rc;
    *o = lg_flutter_run_default_opts();
    if ((rc = parse_speeds(cli_opt(a, "--speeds"), o)) != 0) return rc;
    const char *method = cli_opt(a, "--method");
    if (method && strcmp(method, "k") == 0) o->kind = LG_FLUTTER_KIND_K;
    else if (method && strcmp(method, "pk") != 0)
        return cli_fail(LG_ERR_USAGE, "--method must be pk or k, not '%s'", method);
    o->theory = cli_opt(a, "--theory");
    o->speed_unit = cli_opt(a, "--speed-unit");
    const char *plot = cli_opt(a, "--plot");
    if (plot && !*plot) return cli_fail(LG_ERR_USAGE, "--plot needs a file name");
    return 0;
}

/* The SVG to PATH, whole or not at all (cli_outfile). */
static int write_plot(const char *path, const lg_flutter *f, const char *title)
{
    cli_outfile out;
    int rc = cli_outfile_open(&out, path);
    if (rc) return rc;
    char *err = NULL;
    lg_status st = cli_outfile_close(&out, lg_flutter_write_svg(f, title, out.f, &err), false);
    return cli_report(st, err);
}

int cli_cmd_flutter(const cli_args *a)
{
    lg_flutter_run_opts o;
    int rc = parse_options(a, &o);
    if (rc) return rc;
    lg_system *s;
    if ((rc = cli_load(a, &s)) != 0) return rc;
    char *err = NULL;
    lg_flutter *f = NULL;
    lg_status st = lg_system_flutter(s, &o, &f, &err);
    if (st != LG_OK) {
        lg_system_free(s);
        return cli_report(st, err);
    }
    const char *plot = cli_opt(a, "--plot");
    rc = plot ? write_plot(plot, f, a->model) : 0;
    if (rc == 0) {
        lg_format fmt = cli_flag(a, "--json") ? LG_FORMAT_JSON : LG_FORMAT_TEXT;
        st = lg_flutter_write(f, fmt, stdout, &err); /* before err is read */
        rc = cli_report(st, err);
    }
    lg_flutter_free(f);
    lg_system_free(s);
    return rc;
}
