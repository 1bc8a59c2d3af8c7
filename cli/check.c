/* check.c - `lagrange check`: the model's report (coordinates, parameters,
 * energies, forces, the units verdicts). */
#include "commands.h"
#include "load.h"
#include "report.h"

#include <stdio.h>

int cli_cmd_check(const cli_args *a)
{
    int rc = cli_check_known(a);
    if (rc) return rc;
    lg_system *s;
    if ((rc = cli_load(a, &s)) != 0) return rc;
    char *err = NULL;
    lg_status st = lg_system_write_check(s, stdout, &err);
    lg_system_free(s);
    return cli_report(st, err);
}
