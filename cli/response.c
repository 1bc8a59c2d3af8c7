/* response.c - `lagrange response MODEL --input NAME --freqs F0:F1:N
 * [--json] [--csv FILE] [--plot FILE.svg] [--set NAME=VALUE]...`: the
 * frequency response to one input, as a table or JSON on standard output,
 * as CSV (magnitude and phase) and as a Bode plot, the files whole or
 * absent (cli_outfile). */
#include "commands.h"
#include "load.h"
#include "outfile.h"
#include "report.h"

#include <stdio.h>
#include <string.h>

/* "F0:F1:N" with 0 <= F0 <= F1 and N a whole number >= 1. */
static int parse_freqs(const char *text, lg_response_opts *o)
{
    char buf[256];
    if (!text || strlen(text) >= sizeof buf)
        return cli_fail(LG_ERR_USAGE, "response needs --freqs F0:F1:N (see --help)");
    strcpy(buf, text);
    char *c1 = strchr(buf, ':'), *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
    double n = 0;
    if (!c1 || !c2)
        return cli_fail(LG_ERR_USAGE, "--freqs expects F0:F1:N (in Hz), got '%s'", text);
    *c1 = *c2 = '\0';
    if (!cli_parse_double(buf, &o->f0_hz) || !cli_parse_double(c1 + 1, &o->f1_hz) ||
        !cli_parse_double(c2 + 1, &n))
        return cli_fail(LG_ERR_USAGE, "--freqs expects numbers F0:F1:N, got '%s'", text);
    if (o->f0_hz < 0 || o->f1_hz < 0)
        return cli_fail(LG_ERR_USAGE, "--freqs %s: a frequency is negative", text);
    if (o->f0_hz > o->f1_hz)
        return cli_fail(LG_ERR_USAGE, "--freqs %s: F0 = %g Hz is above F1 = %g Hz", text,
                        o->f0_hz, o->f1_hz);
    if (n != (double)(long)n || n < 1 || n > 1000000)
        return cli_fail(LG_ERR_USAGE, "--freqs %s: N must be a whole number from 1 to 1e6",
                        text);
    o->nfreqs = (int)n;
    return 0;
}

static int parse_options(const cli_args *a, lg_response_opts *o)
{
    int rc = cli_check_known(a);
    if (rc) return rc;
    *o = lg_response_default_opts();
    o->input = cli_opt(a, "--input");
    if (!o->input || !*o->input)
        return cli_fail(LG_ERR_USAGE, "response needs --input NAME (see --help)");
    if ((rc = parse_freqs(cli_opt(a, "--freqs"), o)) != 0) return rc;
    const char *files[] = {"--csv", "--plot"};
    for (int i = 0; i < 2; i++) {
        const char *f = cli_opt(a, files[i]);
        if (f && !*f) return cli_fail(LG_ERR_USAGE, "%s needs a file name", files[i]);
    }
    return 0;
}

/* The CSV (svg false) or the Bode plot to PATH, whole or not at all. */
static int write_file(const char *path, const lg_response *r, bool svg, const char *title)
{
    cli_outfile out;
    int rc = cli_outfile_open(&out, path);
    if (rc) return rc;
    char *err = NULL;
    lg_status st = svg ? lg_response_write_svg(r, title, out.f, &err)
                       : lg_response_write_csv(r, out.f, &err);
    st = cli_outfile_close(&out, st, false);
    return cli_report(st, err);
}

int cli_cmd_response(const cli_args *a)
{
    lg_response_opts o;
    int rc = parse_options(a, &o);
    if (rc) return rc;
    lg_system *s;
    if ((rc = cli_load(a, &s)) != 0) return rc;
    char *err = NULL;
    lg_response *r = NULL;
    lg_status st = lg_system_response(s, &o, &r, &err);
    if (st != LG_OK) {
        lg_system_free(s);
        return cli_report(st, err);
    }
    const char *csv = cli_opt(a, "--csv"), *plot = cli_opt(a, "--plot");
    if (csv) rc = write_file(csv, r, false, NULL);
    if (rc == 0 && plot) rc = write_file(plot, r, true, a->model);
    if (rc == 0) {
        lg_format fmt = cli_flag(a, "--json") ? LG_FORMAT_JSON : LG_FORMAT_TEXT;
        st = lg_response_write(r, fmt, stdout, &err);
        rc = cli_report(st, err);
    }
    lg_response_free(r);
    lg_system_free(s);
    return rc;
}
