/* linear.c - equilibrium by Newton's method and linearization (linear.h). */
#include "mech/linear.h"
#include "base/alloc.h"
#include "num/linalg.h"
#include "mech/program.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* The nonzero entries of M, C = -df/dq' and K = -df/dq as expressions, and
 * where each goes: one program evaluates f and all of them. */
typedef struct entries {
    lg_ex *ex;                  /* f_1..f_n first, then the matrix entries */
    int *where;                 /* per matrix entry: matrix * n*n + j*n + k */
    size_t count, cap;
} entries;

enum { MAT_M, MAT_C, MAT_K };

static bool push(entries *es, lg_ex e, int where)
{
    if (es->count == es->cap) {
        size_t nc = es->cap ? 2 * es->cap : 256;
        lg_ex *ne = lg_realloc(es->ex, nc * sizeof *ne);
        if (!ne) return false;
        es->ex = ne;
        int *nw = lg_realloc(es->where, nc * sizeof *nw);
        if (!nw) return false;
        es->where = nw;
        es->cap = nc;
    }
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
            if (!lg_ex_is_zero(a, mjk) && !push(es, mjk, (MAT_M * n + j) * n + k)) return false;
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

static double max_abs(const double *x, int n)
{
    double r = 0;
    for (int i = 0; i < n; i++) r = fmax(r, fabs(x[i]));
    return r;
}

typedef struct newton {
    const lg_model *m;
    lg_prog *prog;
    const entries *es;
    int n;
    double t0;
    double *vals, *f, *mats[3], *q, *trial, *step;
    lg_err *err;
} newton;

/* Evaluates everything at q; -1 with a message in err (may be NULL: the
 * line search's trial points, whose failure is no error) when a value is
 * not finite. */
static int eval_at(newton *nw, const double *q, lg_err *err)
{
    char why[200];
    if (lg_prog_eval_checked(nw->prog, q, NULL, nw->t0, nw->vals, why, sizeof why)) {
        char at[200] = "";
        size_t used = 0;
        for (int k = 0; k < nw->n && k < 6 && used < sizeof at; k++)
            used += (size_t)snprintf(at + used, sizeof at - used, "%s%s = %.6g", k ? ", " : "",
                                     nw->m->coords[k].name, q[k]);
        lg_err_set(err, LG_ERR_NUMERIC, "a non-finite value at the state %s%s: %s", at,
                   nw->n > 6 ? ", ..." : "", why);
        return -1;
    }
    scatter(nw->es, nw->vals, nw->n, nw->f, nw->mats);
    return 0;
}

/* The size below which |f| counts as zero: relative to the stiffness. */
static double tolerance(const newton *nw, const double *q)
{
    double kmax = max_abs(nw->mats[MAT_K], nw->n * nw->n);
    return 1e-11 * fmax(1.0, kmax * fmax(1.0, max_abs(q, nw->n)));
}

/* Converged when |f| is below a tolerance fixed at the starting point and
 * the last step was small: a residual that only decays along a runaway
 * (V = exp(x) as x -> -inf) is not an equilibrium. */
static int newton_solve(newton *nw, int max_iter, int *iters)
{
    int n = nw->n;
    bool fresh = false;         /* the last evaluation was at nw->q */
    double tol = 0, last_step = 0;
    for (int it = 0;; it++) {
        if (!fresh && eval_at(nw, nw->q, nw->err) != 0) return -1;
        if (it == 0) tol = tolerance(nw, nw->q);
        double res = max_abs(nw->f, n);
        bool settled = it == 0 || last_step <= 1e-6 * fmax(1.0, max_abs(nw->q, n));
        if (res <= tol && settled) {
            *iters = it;
            return 0;
        }
        if (it == max_iter) {
            lg_err_set(nw->err, LG_ERR_NUMERIC,
                       "Newton's method found no static equilibrium in %d iterations "
                       "(max |f| = %.3g); try another starting point (the `about` option)",
                       max_iter, res);
            return -1;
        }
        memcpy(nw->step, nw->f, (size_t)n * sizeof *nw->step);
        if (lg_la_lu_solve_once(n, nw->mats[MAT_K], nw->step) != 0) {
            lg_err_set(nw->err, LG_ERR_NUMERIC,
                       "no static equilibrium: the stiffness matrix is singular and the "
                       "generalized forces do not vanish (max |f| = %.3g); a constant force "
                       "on a coordinate without stiffness?",
                       res);
            return -1;
        }
        /* backtrack until |f| decreases */
        double alpha = 1.0;
        fresh = false;
        for (int ls = 0; ls < 30 && !fresh; ls++, alpha *= 0.5) {
            for (int k = 0; k < n; k++) nw->trial[k] = nw->q[k] + alpha * nw->step[k];
            fresh = eval_at(nw, nw->trial, NULL) == 0 && max_abs(nw->f, n) < res;
        }
        memcpy(nw->q, nw->trial, (size_t)n * sizeof *nw->q);
        last_step = alpha * 2 * max_abs(nw->step, n); /* alpha was halved once more */
    }
}

lg_linear_opts lg_linear_default_opts(void)
{
    lg_linear_opts o = {NULL, 0.0, 100};
    return o;
}

static int alloc_linear(lg_linear *l, int n)
{
    size_t nn = (size_t)n * (size_t)n;
    memset(l, 0, sizeof *l);
    l->n = n;
    l->q0 = lg_calloc((size_t)n, sizeof *l->q0);
    l->M = lg_calloc(nn, sizeof *l->M);
    l->C = lg_calloc(nn, sizeof *l->C);
    l->K = lg_calloc(nn, sizeof *l->K);
    return l->q0 && l->M && l->C && l->K ? 0 : -1;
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
    newton nw = {m, NULL, &es, n, o->t0, NULL, NULL, {NULL, NULL, NULL}, NULL, NULL, NULL, err};
    lg_status st = alloc_linear(out, n) == 0 && collect(m, e, &es) ? LG_OK : LG_ERR_NOMEM;
    if (st != LG_OK) lg_err_set(err, st, "out of memory while linearizing");
    if (st == LG_OK && !(nw.prog = new_prog(m, &es, err))) st = LG_ERR_NOMEM;
    if (st == LG_OK) {
        nw.vals = lg_malloc(es.count * sizeof *nw.vals);
        nw.f = lg_malloc((size_t)n * sizeof *nw.f);
        nw.q = lg_calloc((size_t)n, sizeof *nw.q);
        nw.trial = lg_calloc((size_t)n, sizeof *nw.trial);
        nw.step = lg_calloc((size_t)n, sizeof *nw.step);
        nw.mats[MAT_M] = out->M;
        nw.mats[MAT_C] = out->C;
        nw.mats[MAT_K] = out->K;
        if (!nw.vals || !nw.f || !nw.q || !nw.trial || !nw.step)
            st = lg_err_set(err, LG_ERR_NOMEM, "out of memory while linearizing");
    }
    if (st == LG_OK) {
        if (o->q_start) memcpy(nw.q, o->q_start, (size_t)n * sizeof *nw.q);
        if (newton_solve(&nw, o->max_iterations, &out->iterations) != 0) st = LG_ERR_NUMERIC;
    }
    if (st == LG_OK) {
        memcpy(out->q0, nw.q, (size_t)n * sizeof *nw.q);
        out->t0 = o->t0;
        out->residual = max_abs(nw.f, n);
        out->damped = max_abs(out->C, n * n) > 0;
    } else {
        lg_linear_free(out);
    }
    lg_prog_free(nw.prog);
    lg_free(nw.vals);
    lg_free(nw.f);
    lg_free(nw.q);
    lg_free(nw.trial);
    lg_free(nw.step);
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
