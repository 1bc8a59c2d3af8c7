/* linear.c - equilibrium by Newton's method and linearization (linear.h). */
#include "mech/linear.h"
#include "base/alloc.h"
#include "base/grow.h"
#include "mech/program.h"
#include "num/linalg.h"
#include "num/newton.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* The nonzero entries of M, C = -df/dq' and K = -df/dq as expressions, and
 * where each goes: one program evaluates f and all of them. */
typedef struct entries {
    lg_ex *ex;  /* f_1..f_n first, then the matrix entries */
    int *where; /* per matrix entry: matrix * n*n + j*n + k */
    size_t count, capex, capwhere;
} entries;

enum { MAT_M, MAT_C, MAT_K };

static bool push(entries *es, lg_ex e, int where)
{
    if (!lg_grow((void **)&es->ex, &es->capex, es->count + 1, sizeof *es->ex) ||
        !lg_grow((void **)&es->where, &es->capwhere, es->count + 1, sizeof *es->where))
        return false;
    es->ex[es->count] = e;
    es->where[es->count] = where;
    es->count++;
    return true;
}

static bool collect(const lg_model *m, const lg_eom *e, entries *es)
{
    lg_arena *a = m->ar;
    int n = e->n;
    for (int j = 0; j < n; j++)
        if (!push(es, e->f[j], -1)) return false;
    for (int j = 0; j < n; j++) {
        for (int k = 0; k < n; k++) {
            lg_ex mjk = e->M[j * n + k];
            if (!lg_ex_is_zero(a, mjk) && !push(es, mjk, (MAT_M * n + j) * n + k))
                return false;
            if (lg_ex_may_contain(a, e->f[j], m->coords[k].v)) {
                lg_ex c = lg_ex_neg(a, lg_ex_diff(a, e->f[j], m->coords[k].v));
                if (c && !lg_ex_is_zero(a, c) && !push(es, c, (MAT_C * n + j) * n + k))
                    return false;
            }
            if (lg_ex_may_contain(a, e->f[j], m->coords[k].q)) {
                lg_ex kk = lg_ex_neg(a, lg_ex_diff(a, e->f[j], m->coords[k].q));
                if (kk && !lg_ex_is_zero(a, kk) && !push(es, kk, (MAT_K * n + j) * n + k))
                    return false;
            }
        }
    }
    return lg_ex_error(a) == LG_EX_OK;
}

/* Scatters the program's outputs into f and the dense matrices. */
static void scatter(const entries *es, const double *vals, int n, double *f, double *mats[3])
{
    size_t nn = (size_t)n * (size_t)n;
    for (int i = 0; i < 3; i++) memset(mats[i], 0, nn * sizeof(double));
    memcpy(f, vals, (size_t)n * sizeof *f);
    for (size_t i = (size_t)n; i < es->count; i++) {
        int w = es->where[i];
        mats[w / (int)nn][w % (int)nn] = vals[i];
    }
}

typedef struct newton {
    const lg_model *m;
    lg_prog *prog;
    const entries *es;
    int n;
    double t0;
    double *vals, *f, *mats[3];
    double tol; /* |f| counting as zero, fixed at the start (< 0: not yet) */
} newton;

/* Evaluates everything at q; fails with a message in err (may be NULL: the
 * line search's trial points, whose failure is no error) when a value is
 * not finite.  F is f (newton.h's residual). */
static lg_status forces_at(void *user, const double *q, double *F, lg_err *err)
{
    newton *nw = user;
    char why[200];
    if (lg_prog_eval_checked(nw->prog, q, NULL, nw->t0, nw->vals, why, sizeof why)) {
        char at[200] = "";
        size_t used = 0;
        for (int k = 0; k < nw->n && k < 6 && used < sizeof at; k++)
            used += (size_t)snprintf(at + used, sizeof at - used, "%s%s = %.6g", k ? ", " : "",
                                     nw->m->coords[k].name, q[k]);
        return lg_err_set(err, LG_ERR_NUMERIC, "a non-finite value at the state %s%s: %s", at,
                          nw->n > 6 ? ", ..." : "", why);
    }
    scatter(nw->es, nw->vals, nw->n, F, nw->mats);
    return LG_OK;
}

/* The Newton step K^-1 f (K = -df/dq) at the last evaluation. */
static lg_status stiffness_step(void *user, const double *q, const double *f, double *step,
                                lg_err *err)
{
    (void)q;
    newton *nw = user;
    int n = nw->n;
    memcpy(step, f, (size_t)n * sizeof *step);
    int rc = lg_la_lu_solve_once(n, nw->mats[MAT_K], step);
    if (rc == -2) return lg_err_set(err, LG_ERR_NOMEM, "out of memory");
    if (rc != 0)
        return lg_err_set(
            err, LG_ERR_NUMERIC,
            "no static equilibrium: the stiffness matrix is singular and the "
            "generalized forces do not vanish (max |f| = %.3g); a constant force "
            "on a coordinate without stiffness?",
            lg_newton_max_abs(f, n));
    return LG_OK;
}

/* |f| below a size relative to the stiffness at the starting point. */
static bool small_forces(void *user, const double *q, const double *f)
{
    newton *nw = user;
    if (nw->tol < 0) {
        double kmax = lg_newton_max_abs(nw->mats[MAT_K], nw->n * nw->n);
        nw->tol = 1e-11 * fmax(1.0, kmax * fmax(1.0, lg_newton_max_abs(q, nw->n)));
    }
    return lg_newton_max_abs(f, nw->n) <= nw->tol;
}

/* Newton's method (num/newton.h) on f(q, 0, t0) = 0 from q. */
static lg_status newton_solve(newton *nw, double *q, int max_iter, int *iters, lg_err *err)
{
    lg_newton_problem p = {.n = nw->n,
                           .nsettle = nw->n,
                           .max_iterations = max_iter,
                           .max_halvings = 30,
                           .settle_rtol = 1e-6,
                           .residual = forces_at,
                           .step = stiffness_step,
                           .converged = small_forces,
                           .user = nw};
    lg_newton_report rep;
    lg_newton_status st = lg_newton_solve(&p, q, nw->f, &rep, err);
    if (st == LG_NEWTON_MAX_ITER)
        lg_err_set(err, LG_ERR_NUMERIC,
                   "Newton's method found no static equilibrium in %d iterations "
                   "(max |f| = %.3g); try another starting point (the `about` option)",
                   max_iter, rep.residual);
    if (st == LG_NEWTON_NOMEM)
        lg_err_set(err, LG_ERR_NOMEM, "out of memory while linearizing");
    *iters = rep.iterations;
    return st == LG_NEWTON_OK ? LG_OK : st == LG_NEWTON_NOMEM ? LG_ERR_NOMEM : LG_ERR_NUMERIC;
}

lg_linear_opts lg_linear_default_opts(void)
{
    lg_linear_opts o = {NULL, 0.0, 100};
    return o;
}

lg_status lg_linear_alloc(lg_linear *l, int n)
{
    size_t nn = (size_t)n * (size_t)n;
    memset(l, 0, sizeof *l);
    l->n = n;
    l->q0 = lg_calloc((size_t)n, sizeof *l->q0);
    l->M = lg_calloc(nn, sizeof *l->M);
    l->C = lg_calloc(nn, sizeof *l->C);
    l->K = lg_calloc(nn, sizeof *l->K);
    return l->q0 && l->M && l->C && l->K ? LG_OK : LG_ERR_NOMEM;
}

static lg_prog *new_prog(const lg_model *m, const entries *es, lg_err *err)
{
    return lg_prog_new(m, es->count, es->ex, err);
}

lg_status lg_linear_about(const lg_model *m, const lg_eom *e, const lg_linear_opts *o,
                          lg_linear *out, lg_err *err)
{
    int n = e->n;
    entries es = {0};
    newton nw = {m, NULL, &es, n, o->t0, NULL, NULL, {NULL, NULL, NULL}, -1.0};
    double *q = NULL;
    lg_status st =
        lg_linear_alloc(out, n) == LG_OK && collect(m, e, &es) ? LG_OK : LG_ERR_NOMEM;
    if (st != LG_OK) lg_err_set(err, st, "out of memory while linearizing");
    if (st == LG_OK && !(nw.prog = new_prog(m, &es, err))) st = LG_ERR_NOMEM;
    if (st == LG_OK) {
        nw.vals = lg_malloc(es.count * sizeof *nw.vals);
        nw.f = lg_malloc((size_t)n * sizeof *nw.f);
        q = lg_calloc((size_t)n, sizeof *q);
        nw.mats[MAT_M] = out->M;
        nw.mats[MAT_C] = out->C;
        nw.mats[MAT_K] = out->K;
        if (!nw.vals || !nw.f || !q)
            st = lg_err_set(err, LG_ERR_NOMEM, "out of memory while linearizing");
    }
    if (st == LG_OK) {
        if (o->q_start) memcpy(q, o->q_start, (size_t)n * sizeof *q);
        st = newton_solve(&nw, q, o->max_iterations, &out->iterations, err);
    }
    if (st == LG_OK) {
        memcpy(out->q0, q, (size_t)n * sizeof *q);
        out->t0 = o->t0;
        out->residual = lg_newton_max_abs(nw.f, n);
        out->damped = lg_newton_max_abs(out->C, n * n) > 0;
    } else {
        lg_linear_free(out);
    }
    lg_prog_free(nw.prog);
    lg_free(nw.vals);
    lg_free(nw.f);
    lg_free(q);
    lg_free(es.ex);
    lg_free(es.where);
    return st;
}

void lg_linear_free(lg_linear *l)
{
    lg_free(l->q0);
    lg_free(l->M);
    lg_free(l->C);
    lg_free(l->K);
    memset(l, 0, sizeof *l);
}
