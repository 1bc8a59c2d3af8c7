/* constraint.h - constraint equations and the forces of constraint.
 *
 * A model's `constraint EXPR` statements say EXPR = 0.  With the n
 * coordinates q and their velocities v = q':
 *
 *   holonomic      c(q, t) = 0                 G = dc/dq,  w = G v + dc/dt
 *   non-holonomic  c(q, v, t) = A(q, t) v + b  G = dc/dv,  w = c
 *
 * so that in both cases G = dw/dv and w = 0 is the constraint at the
 * velocity level.  Differentiating w once more gives the acceleration level
 *
 *   G q'' = gamma,   gamma = -(sum_k dw/dq_k v_k + dw/dt),
 *
 * what makes the second derivative of a holonomic constraint (the first of
 * a non-holonomic one) vanish.  Each constraint K brings a multiplier
 * lambda_K (K in statement order) and Lagrange's equations become
 *
 *   M q'' = f + G^T lambda,
 *
 * G^T lambda being the generalized forces of constraint.  At a state
 * (q, v, t) the accelerations and multipliers solve the augmented system
 *
 *   [ M  G^T ] [ q''     ]   [ f     ]
 *   [ G  0   ] [ -lambda ] = [ gamma ],
 *
 * which is regular when M is positive definite on the null space of G and
 * G has full row rank.
 *
 * This module derives those expressions, evaluates them, tests the rank of
 * G in statement order (so an error can name the first redundant
 * constraint), finds the null space of G (for modes), solves the augmented
 * system and projects a state onto the constraints.  The integration of the
 * constrained equations is dae.c's; the public API's use of all this is
 * api_constraint.c.
 *
 * Prefix: lg_cons_.
 */
#ifndef LG_CONSTRAINT_H
#define LG_CONSTRAINT_H

#include "base/diag.h"
#include "base/error.h"
#include "mech/program.h"
#include "model/model.h"

/* ---- classification (the parser's) ------------------------------------------ */

typedef enum lg_cons_kind {
    LG_CONS_HOLONOMIC,     /* a function of the coordinates and t */
    LG_CONS_NONHOLONOMIC,  /* linear in the velocities */
    LG_CONS_NO_COORDINATE, /* depends on no coordinate and no velocity */
    LG_CONS_NONLINEAR,     /* depends on velocities, not linearly */
    LG_CONS_FAILED         /* the arena failed (memory, size limit) */
} lg_cons_kind;

/* What kind of constraint EXPR = 0 is, over the coordinates coords[0..n).
 * For LG_CONS_NONLINEAR, *which (may be NULL) is the coordinate whose
 * velocity's coefficient still depends on a velocity. */
lg_cons_kind lg_cons_classify(lg_arena *a, lg_ex e, int n, const lg_coord *coords, int *which);

/* ---- the derived expressions ---------------------------------------------------- */

typedef struct lg_cons {
    int m, n;       /* constraints, coordinates */
    int mh;         /* how many are holonomic */
    int *holonomic; /* mh: their indices, ascending */
    lg_ex *c;       /* m: the constraints as written */
    lg_ex *w;       /* m: at the velocity level */
    lg_ex *G;       /* m*n, row-major: dw/dv */
    lg_ex *gamma;   /* m: the acceleration level's right-hand side */
    lg_ex *lambda;  /* m: the multipliers' symbols lambda_1 .. */
} lg_cons;

/* Derives the expressions in the model's arena.  Returns LG_OK, or with err
 * filled LG_ERR_NOMEM (memory, or the arena's limit) or LG_ERR_NUMERIC. */
lg_status lg_cons_derive(const lg_model *m, lg_cons **out, lg_err *err);
void lg_cons_free(lg_cons *c); /* NULL is a no-op */

/* ---- evaluation --------------------------------------------------------------- */

/* The constraint quantities at a state, from one compiled program. */
typedef struct lg_cons_eval {
    const lg_cons *cons;
    lg_prog *prog;
    int *g_where; /* for each nonzero G entry compiled: i*n + k */
    size_t g_count;
    double *out;           /* the program's outputs */
    double *c, *w, *gamma; /* m each */
    double *G;             /* m*n */
} lg_cons_eval;

/* NULL with err filled (LG_ERR_NOMEM) when compiling fails. */
lg_cons_eval *lg_cons_eval_new(const lg_model *m, const lg_cons *c, lg_err *err);
void lg_cons_eval_free(lg_cons_eval *e);
/* Fills e->c, w, gamma and G at the state.  Returns LG_OK, or
 * LG_ERR_NUMERIC when a value is not finite (described in err). */
lg_status lg_cons_eval_at(lg_cons_eval *e, const double *q, const double *v, double t,
                          lg_err *err);

/* c, w, gamma (m each) and G (m*n, row-major) at one state, in one block
 * that c owns (lg_cons_values_free): for the callers that evaluate the
 * constraints themselves (the DAE's residual, the API's single states). */
typedef struct lg_cons_values {
    double *c, *w, *gamma, *G;
} lg_cons_values;

/* false when out of memory (cv is then empty). */
bool lg_cons_values_alloc(lg_cons_values *cv, int m, int n);
void lg_cons_values_free(lg_cons_values *cv);

/* ---- dense numerics ------------------------------------------------------------- */

/* A row of G counts as dependent on the rows before it when its distance
 * from their span is at most this times its own length. */
#define LG_CONS_RANK_RTOL 1e-9

/* The rank test, in statement order (Householder QR of G^T without
 * pivoting): -1 when the m rows of G (m x n) are independent, else the index
 * of the first row that lies in the span of the rows before it (or is 0,
 * or has no room: index >= n).  -2 when out of memory. */
int lg_cons_first_dependent(int m, int n, const double *G);

/* An orthonormal basis of the null space of G (m x n of full row rank,
 * m < n) into N, n x (n - m) row-major.  Returns 0, 1 when G is rank
 * deficient, -2 when out of memory. */
int lg_cons_null_space(int m, int n, const double *G, double *N);

/* Solves the augmented system above for acc (n) and lambda (m).  Returns 0,
 * 1 when it is singular (G rank deficient, or M not definite on the null
 * space of G), -1 for a non-finite entry, -2 when out of memory. */
int lg_cons_accelerations(int n, int m, const double *M, const double *f, const double *G,
                          const double *gamma, double *acc, double *lambda);

/* ---- projection onto the constraints -------------------------------------------- */

/* A constraint value counts as satisfied when |c_i| <= this times
 * max(1, |G_i| |q|) (positions) or max(1, |G_i| |v|) (velocities): a
 * relative test, since constraints come in any unit. */
#define LG_CONS_SATISFIED_RTOL 1e-12

typedef struct lg_cons_projection {
    bool moved_q, moved_v; /* the positions / velocities were changed */
    int worst;             /* the constraint violated most before, or -1 */
    double worst_residual; /* its value before */
    int iterations;        /* Gauss-Newton iterations on the positions */
} lg_cons_projection;

/* Moves q (n) by the least change onto the holonomic constraints (Gauss-
 * Newton, minimum-norm steps), then v by the least change onto every
 * constraint's velocity level, at time t.  A state that already satisfies
 * them (LG_CONS_SATISFIED_RTOL) is left exactly as it is.  Returns LG_OK;
 * LG_ERR_NUMERIC when no state nearby satisfies them (G rank deficient on
 * the way, or no convergence); LG_ERR_NOMEM; err filled (may be NULL).
 * rep may be NULL. */
lg_status lg_cons_project(lg_cons_eval *e, double *q, double *v, double t,
                          lg_cons_projection *rep, lg_err *err);

/* ---- the parser's check at the initial state -------------------------------------- */

/* Tests the model's constraints at its initial values (t = 0): each must be
 * finite there, G must have full row rank (an error at the first redundant
 * or inconsistent constraint), and the initial values must be projectable
 * onto the constraints.  Errors are located at the constraints, in diags.
 * Returns the number of errors added, or LG_DIAG_NOMEM. */
int lg_cons_validate(const lg_model *m, lg_diags *diags);
#endif
