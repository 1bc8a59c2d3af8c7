/* dimcheck.h - dimensional analysis of a derived model, for `lagrange check`.
 *
 * Question answered: where units are given, do T, V, D*t and every Q_j q_j
 * have the dimension of energy?  (A generalized coordinate need not be a
 * length, nor a generalized force a force, but Q_j dq_j is always work.)
 *
 * Every symbol gets a dimension from its declaration: a coordinate from its
 * unit, its velocity that over time, t time, a parameter from its unit (or,
 * without one, from its defining expression when that is made of other
 * parameters).  A symbol without one is UNKNOWN.  Dimensions are then
 * inferred over the expression DAG, memoized per node:
 *   - a number is dimensionless (so `x + 1` with x in m is a mismatch, and
 *     `10*sin(30*t)` needs its 10 and 30 given as params with units);
 *   - the terms of a sum must agree; unknown terms are skipped (no error,
 *     but the result is marked partial);
 *   - products multiply; x^(p/q) scales exponents; a symbolic or irrational
 *     exponent needs a dimensionless base and exponent;
 *   - sin cos tan asin acos atan sinh cosh tanh exp log need a dimensionless
 *     argument and give a dimensionless result; atan2's two arguments must
 *     agree; abs keeps the dimension; sign is dimensionless;
 *   - unknown propagates through products and powers (unknown * x is
 *     unknown).
 * The one leniency: a whole T, V, D or Q_j made of numbers and t only (a
 * forcing written `10*sin(30*t)`) is taken as written without units and is
 * not checked, rather than reported as a force of dimension 1 with the sine
 * of a time; so is such a line (lg_model.terms) beside others that have
 * units, which is left out of its root (lg_dimcheck_item.unitless).  Inside
 * an expression that has units, the rules are strict.
 * A coordinate without a unit is inferred, where possible, from T (its
 * generalized mass M_jj = d2T/dq_j'^2: dim(q_j)^2 = J s^2 / dim(M_jj)), or
 * from V (K_jj = d2V/dq_j^2, or dV/dq_j), or from a mixed entry M_jk / K_jk
 * with q_k known; the inference repeats until nothing more is learnt.
 *
 * Every problem is counted once, at the node where it arises (a shared
 * subexpression is reported in the first root that reaches it: V, T, D,
 * Q_1..Q_n, then the points, gravity and loads).  lg_dimcheck_locate
 * places the problems in the model text.
 *
 * Cost: linear in the model for sparse couplings (second derivatives of V
 * only where dV/dq_j contains q_k; M and K entries only where nonzero, at
 * most LG_DIMCHECK_ENTRY_BUDGET off the diagonal).
 *
 * Errors: base/error.h's convention (lg_err last, an lg_status or NULL
 * back); the problems found and the located errors counted are results.
 *
 * Prefix: lg_dimcheck_.
 */
#ifndef LG_DIMCHECK_H
#define LG_DIMCHECK_H

#include "mech/eom.h"
#include "model/model.h"
#include "sym/print.h"
#include "sym/units.h"

#include <stdbool.h>

/* The verdict on one expression X that should make energy E:
 * T and V (E = X), D (E = D*t), Q_j (E = Q_j q_j), M_jk (E = M_jk q_j' q_k'),
 * K_jk (E = K_jk q_j q_k). */
typedef enum lg_dimcheck_verdict {
    LG_DIMCHECK_OK = 0,       /* E has the dimension of energy            */
    LG_DIMCHECK_MISMATCH,     /* E has a dimension, and not energy's      */
    LG_DIMCHECK_INCONSISTENT, /* X has no single dimension: a problem inside
                                 (unlike terms, a dimensioned sin argument) */
    LG_DIMCHECK_UNKNOWN,      /* not checked: a unit it needs is missing   */
    LG_DIMCHECK_ABSENT        /* X is 0: nothing to check                  */
} lg_dimcheck_verdict;

typedef struct lg_dimcheck_item {
    lg_dimcheck_verdict verdict;
    bool known;    /* dim is X's own dimension                 */
    bool partial;  /* known, but some terms had no unit and were
                      not checked                              */
    bool no_units; /* X is made of numbers and t only (such as
                      10*sin(30*t)): no units were given in it,
                      so it is not checked (UNKNOWN)           */
    lg_dim dim;    /* X's dimension when known (J, W, N, ...)   */
    int unitless;  /* statements of X written without units (as
                      10*sin(30*t)) beside others that have
                      units: left out of X, and not checked     */
} lg_dimcheck_item;

typedef enum lg_dimcheck_source {
    LG_DIMCHECK_GIVEN = 0, /* from the coordinate's unit               */
    LG_DIMCHECK_FROM_T,    /* inferred from the kinetic energy         */
    LG_DIMCHECK_FROM_V,    /* inferred from the potential energy       */
    LG_DIMCHECK_NO_UNIT    /* no unit and nothing to infer it from     */
} lg_dimcheck_source;

typedef struct lg_dimcheck_coord {
    lg_dimcheck_source source;
    lg_dim dim; /* valid unless source is LG_DIMCHECK_NO_UNIT */
} lg_dimcheck_coord;

typedef enum lg_dimcheck_kind {
    LG_DIMCHECK_SUM,        /* terms of a sum have unlike dimensions    */
    LG_DIMCHECK_FN_ARG,     /* sin, exp, log, ... of a dimensioned value */
    LG_DIMCHECK_ATAN2,      /* atan2 of two unlike dimensions            */
    LG_DIMCHECK_EXPONENT,   /* a dimensioned base or exponent where only a
                               number may be (x^y, x^1.234..., range)    */
    LG_DIMCHECK_NOT_ENERGY, /* T, V, D*t or Q_j q_j is not energy       */
    LG_DIMCHECK_VECTOR,     /* a point's, load's or gravity's components
                               disagree, or a point is not a length      */
    LG_DIMCHECK_PARAM,      /* a param's definition disagrees with its unit */
    LG_DIMCHECK_BAD_UNIT    /* a unit text that does not parse           */
} lg_dimcheck_kind;

/* What a problem belongs to (for locating it in the text). */
typedef enum lg_dimcheck_root {
    LG_DIMCHECK_IN_MODEL = 0, /* nothing in particular                   */
    LG_DIMCHECK_IN_T,
    LG_DIMCHECK_IN_V,
    LG_DIMCHECK_IN_D,
    LG_DIMCHECK_IN_Q,     /* index: the coordinate                    */
    LG_DIMCHECK_IN_POINT, /* index: the point                         */
    LG_DIMCHECK_IN_GRAVITY,
    LG_DIMCHECK_IN_LOAD,      /* index: the load                          */
    LG_DIMCHECK_IN_PARAM,     /* index: the param                         */
    LG_DIMCHECK_IN_COORD,     /* index: the coordinate (its unit)         */
    LG_DIMCHECK_IN_CONSTRAINT /* index: the constraint                    */
} lg_dimcheck_root;

typedef struct lg_dimcheck_problem {
    lg_dimcheck_kind kind;
    lg_ex where; /* the offending node, or LG_EX_NONE         */
    lg_ex focus; /* the node to point at: the odd term of a sum,
                    else `where`                              */
    lg_dimcheck_root root;
    int index;      /* of the root's coordinate, point, ...; or -1 */
    int detail;     /* text + detail: the message without the
                       "V: " that names the root                 */
    char text[320]; /* in words: "V: terms of unlike dimension ..." */
} lg_dimcheck_problem;

/* The dimensions of a matrix's nonzero entries j <= k, in summary. */
typedef struct lg_dimcheck_matrix {
    long nonzero;      /* entries examined (nonzero, upper triangle) */
    long mismatch;     /* X_jk a_j a_k is a dimension, not energy    */
    long inconsistent; /* an entry with a problem inside             */
    long unknown;      /* dimension not known (a unit is missing)    */
    int ndims;         /* the distinct known dimensions, by count    */
    lg_dim dim[4];
    long count[4];
    bool more_dims;     /* more than 4 distinct: the rest uncounted   */
    int bad_j, bad_k;   /* the first mismatch, or -1                  */
    bool diagonal_only; /* too many nonzero entries: only the
                           diagonal was examined                      */
} lg_dimcheck_matrix;

/* M and K are itemized (lg_dimcheck.M, .K) up to this many coordinates; the
 * report lists their entries, and every coordinate and Q_j, up to
 * LG_DIMCHECK_LIST_MAX and summarizes beyond. */
#define LG_DIMCHECK_DENSE_MAX 64
#define LG_DIMCHECK_LIST_MAX  12
/* Off-diagonal entries examined at most (M and K each); beyond, only the
 * diagonal is, so that check of a large coupled model stays quick. */
#define LG_DIMCHECK_ENTRY_BUDGET 200000L

typedef struct lg_dimcheck {
    bool any_units;            /* some coordinate or param has a unit      */
    int problems;              /* == nlist: each a real inconsistency      */
    int unchecked;             /* of T, V, D, Q_j: checks skipped or only
                                  partly done for want of a unit            */
    int n;                     /* coordinates                              */
    lg_dimcheck_coord *coords; /* n                                         */
    lg_dimcheck_item T, V, D;
    lg_dimcheck_item *Q; /* n: Q_j's dimension, verdict on Q_j q_j    */
    /* n*n, row-major, symmetric, when n <= LG_DIMCHECK_DENSE_MAX (else
     * NULL; the summaries are always there).  Informational (they follow
     * from T and V, so their verdicts never add to `problems`). */
    lg_dimcheck_item *M; /* generalized masses  M_jk                  */
    lg_dimcheck_item *K; /* stiffnesses K_jk = d2V/dq_j dq_k          */
    lg_dimcheck_matrix Msum, Ksum;
    lg_dimcheck_problem *list;
    int nlist;
    lg_ex *missing;
    int nmissing; /* symbols whose missing unit left a check
                     undone, in the order met              */
} lg_dimcheck;

/* Runs the analysis (model m, equations e derived from it).  Returns LG_OK
 * and fills *out (free it with lg_dimcheck_free), or LG_ERR_NOMEM (or the
 * arena's status, by lg_ex_status_code) with a message in err when memory
 * ran out or the arena failed while differentiating V (*out is then empty
 * and needs no free, though lg_dimcheck_free on it is harmless).  The
 * problems found are a result (out->list), not a failure. */
lg_status lg_dimcheck_run(const lg_model *m, const lg_eom *e, lg_dimcheck *out, lg_err *err);
void lg_dimcheck_free(lg_dimcheck *d);

/* Appends the `units:` section of the check report to out
 * (dimcheck_report.c; beyond LG_DIMCHECK_LIST_MAX coordinates the
 * coordinates and matrices are summarized):
 *
 *   units:
 *     q1: m (length)    q2: rad (dimensionless)
 *     T: J ok
 *     V: J ok
 *     D*t: (no dissipation)
 *     Q[q1]*q1: J ok (Q[q1]: N)
 *     M[q1,q1]: kg    M[q2,q2]: kg*m^2
 *     K[q1,q1]: N/m    K[q1,q2]: N    K[q2,q2]: J
 *     problem: ...
 *     verdict: consistent | inconsistent (N problems) | not checked (...) |
 *              partly checked (no unit: coordinate q3, c; written without
 *              units: Q[q1])
 *
 * or the one line "units: none given; dimensions not checked".  Returns
 * LG_OK, or the status with a message in err when memory ran out in the
 * analysis (as lg_dimcheck_run) or out failed (LG_ERR_NOMEM, LG_ERR_IO for
 * a write error of its sink). */
lg_status lg_dimcheck_report(const lg_model *m, const lg_eom *e, lg_strbuf *out, lg_err *err);
/* The same from a result already computed. */
lg_status lg_dimcheck_write(const lg_model *m, const lg_dimcheck *d, lg_strbuf *out,
                            lg_err *err);

/* Only the coordinates' dimensions (given, or inferred from T and V as in
 * lg_dimcheck_run), for the writers of units: out has e->n entries.
 * Returns LG_OK, or the status with a message in err as lg_dimcheck_run. */
lg_status lg_dimcheck_coords(const lg_model *m, const lg_eom *e, lg_dimcheck_coord *out,
                             lg_err *err);

/* ---- located diagnostics (dimcheck_locate.c) ----------------------------- */

/* Adds to diags, located in the model text, an error for each of d's
 * problems (at the sub-expression it arises in when the parser recorded
 * it, else at the statement: the kinetic line whose energy is not J, the
 * force line whose product with its coordinate is not work, ...), and a
 * warning for each coordinate or param whose missing unit left checks
 * undone; in the order of the text.  Each place gets one error, so there
 * may be fewer errors than problems, but at least one when there are
 * problems.  Nothing when d->any_units is false (nothing was checked).
 * Returns LG_OK with the number of errors added in *nerrors (a result:
 * the located problems), or LG_ERR_NOMEM with a message in err when memory
 * ran out (*nerrors is then 0; diags may hold some of them). */
lg_status lg_dimcheck_locate(const lg_model *m, const lg_dimcheck *d, lg_diags *diags,
                             int *nerrors, lg_err *err);

/* ---- single expressions (for located errors in a parser) ---------------- */
typedef struct lg_dimcheck_ctx lg_dimcheck_ctx;

/* What lg_dimcheck_expr and lg_dimcheck_dim_of found: callers tell the
 * cases apart, so they are this enum (base/error.h's rule for statuses that
 * say more than lg_status), with err filled for the two failures through
 * lg_dimcheck_found_code. */
typedef enum lg_dimcheck_found {
    LG_DIMCHECK_FOUND_NOMEM = -2,   /* memory ran out (LG_ERR_NOMEM)            */
    LG_DIMCHECK_FOUND_PROBLEM = -1, /* a problem inside e (LG_ERR_MODEL: err says
                                       which, without location)             */
    LG_DIMCHECK_FOUND_NONE = 0,     /* the dimension is not known            */
    LG_DIMCHECK_FOUND_DIM = 1       /* *dim is e's dimension                  */
} lg_dimcheck_found;
lg_status lg_dimcheck_found_code(lg_dimcheck_found f);

/* Symbol dimensions from the model's coordinates and params as they are
 * now (no inference).  NULL with LG_ERR_NOMEM in err when memory ran out. */
lg_dimcheck_ctx *lg_dimcheck_ctx_new(const lg_model *m, lg_err *err);
void lg_dimcheck_ctx_free(lg_dimcheck_ctx *c);
/* The dimension of e (see lg_dimcheck_found).  *partial (may be NULL)
 * tells that some terms were not checked. */
lg_dimcheck_found lg_dimcheck_expr(lg_dimcheck_ctx *c, lg_ex e, lg_dim *dim, bool *partial,
                                   lg_err *err);
/* Gives the coordinates (and their velocities) the dimensions in coords[]
 * (m->ncoords entries; those of source LG_DIMCHECK_NO_UNIT stay unknown). */
void lg_dimcheck_ctx_set_coords(lg_dimcheck_ctx *c, const lg_dimcheck_coord *coords);
/* e's dimension whenever one is known, even with a problem inside (which is
 * not reported): FOUND_DIM and *dim, FOUND_NONE when unknown or e is 0,
 * FOUND_NOMEM (err filled) when memory ran out. */
lg_dimcheck_found lg_dimcheck_dim_of(lg_dimcheck_ctx *c, lg_ex e, lg_dim *dim, lg_err *err);
#endif
