/* derive.c - `lagrange derive`: the equations of motion as text, LaTeX, or
 * JSON evaluated at the state of --at. */
#include "commands.h"
#include "load.h"
#include "report.h"
#include "state.h"

#include <stdio.h>
#include <string.h>

int cli_cmd_derive(const cli_args *a)
{
    int rc = cli_check_known(a);
    if (rc) return rc;
    const char *fmt = cli_opt(a, "--format");
    lg_format f = LG_FORMAT_TEXT;
    if (fmt && strcmp(fmt, "latex") == 0) f = LG_FORMAT_LATEX;
    else if (fmt && strcmp(fmt, "json") == 0) f = LG_FORMAT_JSON;
    else if (fmt && strcmp(fmt, "text") != 0)
        return cli_fail(LG_ERR_USAGE, "--format must be text, latex or json, not '%s'", fmt);
    const char *at = cli_opt(a, "--at");
    if (at && f != LG_FORMAT_JSON)
        return cli_fail(LG_ERR_USAGE, "--at goes with --format json");
    lg_system *s;
    if ((rc = cli_load(a, &s)) != 0) return rc;
    char *err = NULL;
    lg_status st;
    if (f == LG_FORMAT_JSON) {
        cli_state state;
        rc = cli_parse_state(s, at, CLI_STATE_FULL, &state);
        if (rc) {
            lg_system_free(s);
            return rc;
        }
        lg_state ls = {state.q, state.v, state.t};
        st = lg_system_write_eval_json(s, ls, stdout, &err);
        cli_state_free(&state);
    } else {
        st = lg_system_write_equations(s, f, stdout, &err);
    }
    lg_system_free(s);
    return cli_report(st, err);
}
