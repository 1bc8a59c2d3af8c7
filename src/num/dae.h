/* dae.h - implicit differential-algebraic systems F(t, y, y') = 0 by
 * SUNDIALS IDA: variable-order BDF (orders 1-5), Newton iteration with a
 * dense direct linear solver and the Jacobian dF/dy + cj dF/dy' from IDA's
 * difference quotients.
 *
 * The second module that includes SUNDIALS (after ode.c).  Like ode.c it
 * knows nothing of the rest of lagrange: the system comes in as a
 * residual callback, the results go out through a callback, and a failure
 * comes back as one of ode.h's statuses with a message naming the time
 * reached.  It reuses ode.h's status list, report and output grid.
 *
 * Algebraic variables (those whose derivative does not appear in F, such
 * as Lagrange multipliers) are flagged, and left out of the local error
 * test: that is what lets IDA integrate index-2 systems such as the
 * stabilized (Gear-Gupta-Leimkuhler) form of constrained mechanics, whose
 * multipliers are index-2 variables.
 *
 * Output: the callback sees t0 and every grid time of lg_ode_grid_count.
 * IDA steps freely (its stop time is t_end only) and the rows are its
 * interpolated solution at the grid times: stopping at every output time
 * would cut the steps to the grid and, with the frequent step changes,
 * cost accuracy (measured: a conserved energy drifted 14 times more at
 * dt = 0.01 than at dt = 1 with rtol 1e-10).  An interpolated state
 * satisfies the algebraic equations only to the interpolation error (of
 * the order of the local error); a caller that needs them exactly at the
 * rows projects the rows (api_constraint.c does).
 *
 * Prefix: lg_dae_.
 */
#ifndef LG_DAE_H
#define LG_DAE_H

#include "num/ode.h"

#include <stdbool.h>
#include <stddef.h>

/* res: r = F(t, y, y'), all of length n.  Return 0, > 0 for a recoverable
 *   failure (IDA retries with a smaller step), < 0 for a fatal one; a
 *   message may go into msg.  A non-finite residual is recoverable.
 * out: at each output time with y and y'; non-zero stops the run
 *   (LG_ODE_OUTPUT_STOPPED). */
typedef int (*lg_dae_res_fn)(double t, const double *y, const double *yp, double *res,
                             void *user, char *msg, size_t msg_cap);
typedef int (*lg_dae_out_fn)(double t, const double *y, const double *yp, void *user);

typedef struct lg_dae_system {
    int n;                 /* number of equations and variables, >= 1 */
    lg_dae_res_fn res;     /* required */
    const bool *algebraic; /* n flags: true where y_i' does not appear in F;
                              NULL: none (an implicit ODE) */
    void *user;            /* passed to res */
} lg_dae_system;

typedef struct lg_dae_options {
    double rtol, atol; /* scalar tolerances, > 0 and >= 0 */
    long max_steps;    /* internal steps per output interval, > 0 */
    double h_max;      /* largest internal step; 0 = no limit */
} lg_dae_options;

/* rtol 1e-8, atol 1e-10, LG_ODE_DEFAULT_MAX_STEPS, no h_max. */
lg_dae_options lg_dae_default_options(void);

/* Integrates from (y0, yp0) at t0 to t_end, calling out (may be NULL) at
 * every grid time.  y0 and yp0 must be consistent (F(t0, y0, yp0) = 0; the
 * caller knows how to make them so, IDA's own IDACalcIC is not used).  opt
 * NULL means the defaults.  Returns rep->status; rep must not be NULL.  All
 * SUNDIALS objects are freed before returning, on every path. */
lg_ode_status lg_dae_solve(const lg_dae_system *sys, const double *y0, const double *yp0,
                           double t0, double t_end, double dt, const lg_dae_options *opt,
                           lg_dae_out_fn out, void *out_user, lg_ode_report *rep);
#endif
