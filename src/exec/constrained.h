/* constrained.h - the equilibrium and the modes of a holonomically
 * constrained model, below the API.
 *
 * The equilibrium f + G^T lambda = 0, c = 0 is found by Newton's method on
 * (q, lambda); the linearization there has the tangent stiffness with the
 * constraints' curvature, and the modes are those of the system projected
 * onto the null space of G (constrained.c explains the steps).
 *
 * Takes the model, its derived equations (eom.h) and constraints
 * (constraint.h) and keeps none of them.  Errors (base/error.h): LG_OK, or
 * with err filled LG_ERR_NUMERIC (no equilibrium, non-holonomic
 * constraints, an eigensolver failure) or LG_ERR_NOMEM; the outputs are
 * then empty.
 *
 * Prefix: lg_constrained_.
 */
#ifndef LG_CONSTRAINED_H
#define LG_CONSTRAINED_H

#include "mech/constraint.h"
#include "mech/eom.h"
#include "mech/linear.h"
#include "model/model.h"
#include "num/eigen.h"

#include <stddef.h>

/* What the constraints add to the modes. */
typedef struct lg_constrained_result {
    int m, r;       /* constraints; independent motions n - m */
    double *lambda; /* m: the multipliers at the equilibrium */
    double *G;      /* m*n: the constraint Jacobian there */
} lg_constrained_result;

/* The equilibrium from start (n values), the linearization (lin: M, C and
 * the tangent stiffness, all n x n), the nlowest (0: all) modes projected
 * onto the null space of G (eig: shapes of n entries) and the multipliers
 * and G there (out). */
lg_status lg_constrained_modes(const lg_model *m, const lg_eom *e, const lg_cons *c,
                               const double *start, int nlowest, lg_linear *lin,
                               lg_eig_result *eig, lg_constrained_result *out, lg_err *err);
void lg_constrained_result_free(lg_constrained_result *r);
#endif
