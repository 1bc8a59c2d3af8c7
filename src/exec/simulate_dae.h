/* simulate_dae.h - the time response of a constrained model as a DAE
 * (SUNDIALS IDA through dae.h), below the API.
 *
 * The stabilized index-2 form of Gear, Gupta and Leimkuhler with the
 * multipliers integrated (simulate_dae.c explains why).  The initial
 * values are projected onto the constraints first when they violate them
 * (stats->note says so).  Options, callbacks, statistics and the error
 * convention are simulate.h's; opts->method other than Newmark is
 * ignored (IDA integrates), Newmark is refused, and opts->jit only adds a
 * note.
 *
 * Prefix: lg_simulate_dae_.
 */
#ifndef LG_SIMULATE_DAE_H
#define LG_SIMULATE_DAE_H

#include "exec/simulate.h"
#include "mech/constraint.h"

/* Integrates e of m with the constraints c (derived, c->m > 0) from the
 * init values; reactions may be NULL. */
lg_status lg_simulate_dae_run(const lg_model *m, const lg_eom *e, const lg_cons *c,
                              const char *file, const lg_simulate_opts *o,
                              lg_simulate_row_fn row, lg_simulate_reactions_fn reactions,
                              void *user, lg_simulate_stats *stats, lg_err *err);
#endif
