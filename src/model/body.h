/* body.h - what a rigid body's mass and inertia must be, and how `check`
 * lists the bodies.
 *
 * A body's mass and central inertia tensor are expressions of numbers and
 * params (model.h's lg_body), so they are known whenever the params are:
 * the parser checks them at the statement and lg_model_set_param again
 * when a param changes.  The rules:
 *   - the mass is positive;
 *   - the tensor (the symmetric matrix [[Ixx, Ixy, Izx], [Ixy, Iyy, Iyz],
 *     [Izx, Iyz, Izz]]) is positive semi-definite: every principal minor
 *     is >= 0 (a slender rod's axial moment may be 0);
 *   - a tensor that passes but that no mass distribution has (the
 *     principal moments break the triangle inequality I1 + I2 >= I3) is
 *     only a warning: the equations are still those of the numbers given.
 * The triangle inequality is tested as the positive semi-definiteness of
 * the second moments J = tr(I)/2 - I (J = integral of r r^T dm), so no
 * eigenvalues are needed.
 *
 * Prefix: lg_body_.
 */
#ifndef LG_BODY_H
#define LG_BODY_H

#include "base/strbuf.h"
#include "model/model.h"

#include <stdbool.h>
#include <stddef.h>

typedef enum lg_body_fault {
    LG_BODY_SOUND = 0,
    LG_BODY_MASS,        /* the mass is not positive (or not finite) */
    LG_BODY_NONFINITE,   /* an inertia component is not finite */
    LG_BODY_INDEFINITE,  /* the tensor is not positive semi-definite */
    LG_BODY_NOT_PHYSICAL /* semi-definite, but breaks the triangle inequality */
} lg_body_fault;

/* The 3 x 3 tensor (row-major) of inertia components I (model.h's order:
 * Ixx, Iyy, Izz, Ixy, Iyz, Izx). */
void lg_body_tensor(const double In[6], double out[9]);

/* What is wrong with mass m and inertia I (the 6 components), if anything;
 * `why` gets a sentence that says what and what to write instead. */
lg_body_fault lg_body_examine(double m, const double In[6], int ninertia, char *why, size_t n);

/* Body b's mass and inertia at the symbol values vals (lg_model_symbol_values). */
void lg_body_values(const lg_model *mod, const lg_body *b, const double *vals, double *m,
                    double In[6]);

/* `check`'s lines: "torques (K): ..." and "bodies (K):" with one line per
 * body (mass, inertia, frame and its chain of rotations from N, mass
 * centre, and a warning when no real body has that inertia); nothing for
 * a model without them.  vals: the symbol values (lg_model_symbol_values),
 * for the warning; NULL leaves it out. */
void lg_body_write_list(const lg_model *mod, const double *vals, lg_strbuf *b);

#endif
