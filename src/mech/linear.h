/* linear.h - static equilibrium and linearization.
 *
 * The equilibrium solves f(q, 0, t0) = 0 by Newton's method with the
 * symbolic Jacobian and a backtracking line search.  About it,
 *   M = M(q0),  C = -df/dq' (q0, 0),  K = -df/dq (q0, 0),
 * all from symbolic derivatives, so centrifugal stiffening, gravity
 * stiffness and gyroscopic terms come out exactly.
 *
 * Prefix: lg_linear_.
 */
#ifndef LG_LINEAR_H
#define LG_LINEAR_H

#include "mech/eom.h"

typedef struct lg_linear {
    int n;
    double t0;
    double *q0;        /* the equilibrium */
    double *M, *C, *K; /* n*n, row-major */
    int iterations;    /* Newton iterations taken */
    double residual;   /* max |f_j(q0, 0, t0)| */
    bool damped;       /* C has a nonzero entry */
} lg_linear;

typedef struct lg_linear_opts {
    const double *q_start; /* Newton's starting point (n), NULL: zeros */
    double t0;             /* the time frozen for the equilibrium */
    int max_iterations;    /* default 100 */
} lg_linear_opts;

lg_linear_opts lg_linear_default_opts(void);
/* Returns LG_OK, or with err filled (base/error.h) LG_ERR_NUMERIC (no
 * convergence, no equilibrium, a non-finite value at some state) or
 * LG_ERR_NOMEM. */
lg_status lg_linear_about(const lg_model *m, const lg_eom *e, const lg_linear_opts *o,
                          lg_linear *out, lg_err *err);
/* Zeroes l and allocates q0, M, C and K for n coordinates (zeros);
 * LG_ERR_NOMEM (nothing filled in err: the caller words it) leaves what it
 * got for lg_linear_free. */
lg_status lg_linear_alloc(lg_linear *l, int n);
void lg_linear_free(lg_linear *l);
#endif
