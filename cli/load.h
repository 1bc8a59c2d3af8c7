/* load.h - the model of a command: MODEL read and every --set applied.
 *
 * Prefix cli_.  On success *out is the caller's (lg_system_free); on
 * failure it is NULL and the failure has been reported (report.h).
 */
#ifndef LG_CLI_LOAD_H
#define LG_CLI_LOAD_H

#include "lagrange.h"

#include "args.h"

int cli_load(const cli_args *a, lg_system **out);
#endif
