/* api_constraint.c - constraint equations through the public API: the
 * augmented equations M q'' = f + G^T lambda in derive's writers and JSON,
 * the multipliers at a state, `check`'s list, the time response as a DAE
 * (SUNDIALS IDA through dae.c) and the modes of a holonomically
 * constrained system.  The expressions and dense numerics are
 * constraint.c's.
 *
 * Simulation: the stabilized index-2 form of Gear, Gupta and Leimkuhler
 * (GGL), with the multipliers integrated.  With y = (q, v, xi, eta), xi
 * one per constraint and eta one per holonomic constraint,
 *
 *   q' = v + G_h^T eta'          (G_h: the holonomic rows of G)
 *   M v' = f + G^T xi'           (so lambda = xi')
 *   0 = w(q, v, t)               (every constraint at the velocity level)
 *   0 = c_h(q, t)                (the holonomic ones at the position level)
 *
 * Both the position and the velocity constraints are equations of the
 * system, so they hold at every step to the Newton tolerance and cannot
 * drift; mu = eta', zero for the exact solution, absorbs the difference.
 * Why integrated: with lambda and mu themselves as unknowns, Newton's
 * matrix couples them to the rest through entries of size 1 against the
 * others' cj = O(1/h), and the rounding noise of c and w (eps |c|) comes
 * back amplified by cj in mu and lambda, so at the small first steps the
 * iteration cannot converge to the tolerances; xi and eta enter through
 * cj G^T, the same scale as q and v, and the matrix stays well
 * conditioned as h -> 0.  xi and eta are left out of IDA's error test
 * (their values carry no information, only their derivatives do).  The
 * multipliers reported with the rows are solved from the row's state by
 * the augmented system (constraint.h), so they are as accurate as q and v.
 *
 * Modes: the equilibrium solves f + G^T lambda = 0, c = 0 by Newton's
 * method on (q, lambda); linearized there, M dq'' + C dq' + K_t dq =
 * G^T dlambda with K_t = -df/dq - sum_i lambda_i d2c_i/dq2 (the curvature
 * of a constraint stiffens or softens it, a pendulum's m g / l); with dq =
 * N eta, N an orthonormal basis of the null space of G, the reduced
 * problem N^T M N, N^T C N, N^T K_t N has the n - m modes of the system
 * reduced to its independent motions.
 */
#include "api/api.h"
#include "base/alloc.h"
#include "mech/constraint.h"
#include "num/dae.h"
#include "num/eigen.h"
#include "num/linalg.h"
#include "mech/linear.h"
#include "mech/program.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- derivation and printing ----------------------------------------------------- */

lg_status lg_api_derive_constraints(lg_system *s, char **err)
{
    if (s->model->nconstraints == 0 || s->cons) return LG_OK;
    char msg[256];
    lg_err e = LG_ERR_INIT;
    if (lg_cons_derive(s->model, &s->cons, &e) == LG_OK) return LG_OK;
    lg_eom_free(s->eom);
    s->eom = NULL;
    lg_err_copy(&e, msg, sizeof msg);
    return lg_api_fail(err, LG_ERR_NOMEM, "%s: error: %s", s->file, msg);
}

int lg_system_nconstraints(const lg_system *s) { return s->model->nconstraints; }

bool lg_system_constraint_holonomic(const lg_system *s, int k)
{
    return k >= 0 && k < s->model->nconstraints && s->model->constraints[k].holonomic;
}

lg_ex lg_api_constrained_force(lg_system *s, int j)
{
    lg_ex f = s->eom->f[j];
    const lg_cons *c = s->cons;
    if (!c) return f;
    lg_arena *a = s->model->ar;
    for (int i = 0; i < c->m; i++) {
        lg_ex g = c->G[(size_t)i * (size_t)c->n + (size_t)j];
        if (!lg_ex_is_zero(a, g)) f = lg_ex_add(a, f, lg_ex_mul(a, g, c->lambda[i]));
    }
    return f;
}

static const char *kind_name(const lg_model *m, int i)
{
    return m->constraints[i].holonomic ? "holonomic" : "non-holonomic";
}

void lg_api_write_constraint_equations(lg_system *s, lg_strbuf *b, bool latex)
{
    const lg_cons *c = s->cons;
    if (!c) return;
    const lg_model *m = s->model;
    if (!latex) lg_strbuf_puts(b, "# constraints c = 0, each with its multiplier\n");
    for (int i = 0; i < c->m; i++) {
        if (latex) {
            lg_print_latex(m->ar, c->c[i], b);
            lg_strbuf_puts(b, " &= 0 \\qquad (");
            lg_print_latex(m->ar, c->lambda[i], b);
            lg_strbuf_printf(b, ", \\text{%s})%s", kind_name(m, i),
                             i + 1 < c->m ? " \\\\\n" : "\n");
        } else {
            lg_print_text(m->ar, c->c[i], b);
            lg_strbuf_printf(b, " = 0  # lambda_%d, %s\n", i + 1, kind_name(m, i));
        }
    }
}

static void json_exprs(lg_strbuf *b, const lg_arena *a, const lg_ex *e, int count)
{
    lg_strbuf_puts(b, "[");
    for (int i = 0; i < count; i++) {
        if (i) lg_strbuf_puts(b, ", ");
        lg_print_json_expr(a, e[i], b);
    }
    lg_strbuf_puts(b, "]");
}

static void json_kinds(lg_strbuf *b, const lg_model *m)
{
    lg_strbuf_puts(b, "[");
    for (int i = 0; i < m->nconstraints; i++)
        lg_strbuf_printf(b, "%s\"%s\"", i ? ", " : "", kind_name(m, i));
    lg_strbuf_puts(b, "]");
}

void lg_api_json_constraint_exprs(lg_system *s, lg_strbuf *b)
{
    const lg_cons *c = s->cons;
    if (!c) return;
    const lg_arena *a = s->model->ar;
    lg_strbuf_puts(b, ", \"constraints\": ");
    json_exprs(b, a, c->c, c->m);
    lg_strbuf_puts(b, ", \"constraint_kinds\": ");
    json_kinds(b, s->model);
    lg_strbuf_puts(b, ", \"multiplier_names\": ");
    json_exprs(b, a, c->lambda, c->m);
    lg_strbuf_puts(b, ", \"constraint_jacobian\": [");
    for (int i = 0; i < c->m; i++) {
        if (i) lg_strbuf_puts(b, ", ");
        json_exprs(b, a, c->G + (size_t)i * (size_t)c->n, c->n);
    }
    lg_strbuf_puts(b, "], \"constraint_rhs\": ");
    json_exprs(b, a, c->gamma, c->m);
}

/* ---- values at a state --------------------------------------------------------------- */

typedef struct cons_values {    /* one block: c, w, gamma (m each), G (m*n) */
    double *c, *w, *gamma, *G;
} cons_values;

static bool values_alloc(cons_values *cv, int m, int n)
{
    cv->c = lg_malloc(((size_t)m * (3 + (size_t)n) + 1) * sizeof *cv->c);
    if (!cv->c) return false;
    cv->w = cv->c + m;
    cv->gamma = cv->w + m;
    cv->G = cv->gamma + m;
    return true;
}

/* The slow path (lg_ex_eval): derive's JSON and the API's single states. */
static lg_status values_at(lg_system *s, lg_state st, cons_values *cv, char **err)
{
    const lg_cons *c = s->cons;
    const lg_model *m = s->model;
    double *vals = lg_api_state_values(s, st);
    if (!vals) return lg_api_fail(err, LG_ERR_NOMEM, "out of memory");
    lg_status rc = LG_OK;
    for (int i = 0; i < c->m && rc == LG_OK; i++) {
        cv->c[i] = lg_ex_eval(m->ar, c->c[i], vals);
        cv->w[i] = lg_ex_eval(m->ar, c->w[i], vals);
        cv->gamma[i] = lg_ex_eval(m->ar, c->gamma[i], vals);
        bool finite = isfinite(cv->c[i]) && isfinite(cv->w[i]) && isfinite(cv->gamma[i]);
        for (int k = 0; k < c->n; k++) {
            size_t at = (size_t)i * (size_t)c->n + (size_t)k;
            cv->G[at] = lg_ex_eval(m->ar, c->G[at], vals);
            finite = finite && isfinite(cv->G[at]);
        }
        if (!finite)
            rc = lg_api_fail(err, LG_ERR_NUMERIC,
                             "error: constraint %d (lambda_%d) or its derivatives are not "
                             "finite at this state (a division by zero or a function outside "
                             "its domain)", i + 1, i + 1);
    }
    lg_free(vals);
    return rc;
}

lg_status lg_system_eval_constraints(lg_system *s, lg_state st, double *c, double *G,
                                     double *gamma, char **err)
{
    lg_status rc = lg_system_derive(s, err);
    if (rc != LG_OK || !s->cons) return rc;
    int m = s->cons->m, n = s->cons->n;
    cons_values cv;
    if (!values_alloc(&cv, m, n)) return lg_api_fail(err, LG_ERR_NOMEM, "out of memory");
    rc = values_at(s, st, &cv, err);
    if (rc == LG_OK) {
        if (c) memcpy(c, cv.c, (size_t)m * sizeof *c);
        if (gamma) memcpy(gamma, cv.gamma, (size_t)m * sizeof *gamma);
        if (G) memcpy(G, cv.G, (size_t)m * (size_t)n * sizeof *G);
    }
    lg_free(cv.c);
    return rc;
}

static lg_status augmented_failure(int rc, char **err)
{
    if (rc == -2) return lg_api_fail(err, LG_ERR_NOMEM, "out of memory");
    return lg_api_fail(err, LG_ERR_NUMERIC,
                       "error: the accelerations and multipliers are undetermined at this "
                       "state: [M G^T; G 0] is singular (the constraints' Jacobian G is rank "
                       "deficient there, or M is singular on its null space)");
}

/* acc and lambda from M, f and the constraint values (m may be 0). */
static lg_status solve_state(int n, int m, const double *M, const double *f,
                             const cons_values *cv, double *acc, double *lambda, char **err)
{
    int rc = lg_cons_accelerations(n, m, M, f, m ? cv->G : NULL, m ? cv->gamma : NULL, acc,
                                   lambda);
    return rc == 0 ? LG_OK : augmented_failure(rc, err);
}

lg_status lg_system_eval_constrained(lg_system *s, lg_state st, double *acc, double *lambda,
                                     char **err)
{
    lg_status rc = lg_system_derive(s, err);
    if (rc != LG_OK) return rc;
    int n = s->model->ncoords, m = s->model->nconstraints;
    double *M = lg_malloc(((size_t)n * (size_t)n + 2 * (size_t)n + (size_t)m + 1) * sizeof *M);
    cons_values cv = {NULL, NULL, NULL, NULL};
    if (!M || (m && !values_alloc(&cv, m, n))) {
        lg_free(M);
        return lg_api_fail(err, LG_ERR_NOMEM, "out of memory");
    }
    double *f = M + (size_t)n * (size_t)n, *a = f + n, *l = a + n;
    rc = lg_system_eval(s, st, M, f, err);
    if (rc == LG_OK && m) rc = values_at(s, st, &cv, err);
    if (rc == LG_OK) rc = solve_state(n, m, M, f, &cv, a, l, err);
    if (rc == LG_OK && acc) memcpy(acc, a, (size_t)n * sizeof *acc);
    if (rc == LG_OK && lambda && m) memcpy(lambda, l, (size_t)m * sizeof *lambda);
    lg_free(M);
    lg_free(cv.c);
    return rc;
}

static void json_rows(lg_strbuf *b, const double *A, int rows, int cols)
{
    lg_strbuf_puts(b, "[");
    for (int i = 0; i < rows; i++) {
        if (i) lg_strbuf_puts(b, ", ");
        lg_api_json_number_vector(b, A + (size_t)i * (size_t)cols, cols);
    }
    lg_strbuf_puts(b, "]");
}

static void json_values(lg_strbuf *b, const lg_system *s, const cons_values *cv)
{
    int m = s->cons->m, n = s->cons->n;
    lg_strbuf_puts(b, ",\n \"constraint_kinds\": ");
    json_kinds(b, s->model);
    lg_strbuf_puts(b, ",\n \"multiplier_names\": ");
    json_exprs(b, s->model->ar, s->cons->lambda, m);
    lg_strbuf_puts(b, ",\n \"constraint_residual\": ");
    lg_api_json_number_vector(b, cv->c, m);
    lg_strbuf_puts(b, ",\n \"velocity_constraint_residual\": ");
    lg_api_json_number_vector(b, cv->w, m);
    lg_strbuf_puts(b, ",\n \"constraint_jacobian\": ");
    json_rows(b, cv->G, m, n);
    lg_strbuf_puts(b, ",\n \"constraint_rhs\": ");
    lg_api_json_number_vector(b, cv->gamma, m);
}

lg_status lg_api_json_constraint_values(lg_system *s, lg_state st, const double *M,
                                        const double *f, lg_strbuf *b, char **err)
{
    if (!s->cons) return LG_OK;
    int m = s->cons->m, n = s->cons->n;
    cons_values cv;
    double *acc = lg_malloc(((size_t)n + (size_t)m) * sizeof *acc);
    if (!acc || !values_alloc(&cv, m, n)) {
        lg_free(acc);
        return lg_api_fail(err, LG_ERR_NOMEM, "out of memory");
    }
    lg_status rc = values_at(s, st, &cv, err);
    if (rc == LG_OK) {
        json_values(b, s, &cv);
        int solved = lg_cons_accelerations(n, m, M, f, cv.G, cv.gamma, acc, acc + n);
        if (solved == -2) rc = lg_api_fail(err, LG_ERR_NOMEM, "out of memory");
        if (solved == 0) {
            lg_strbuf_puts(b, ",\n \"multipliers\": ");
            lg_api_json_number_vector(b, acc + n, m);
            lg_strbuf_puts(b, ",\n \"accelerations\": ");
            lg_api_json_number_vector(b, acc, n);
        } else {
            /* G rank deficient here (a pendulum at q = 0): no numbers to give */
            lg_strbuf_puts(b, ",\n \"multipliers\": null, \"accelerations\": null");
        }
    }
    lg_free(acc);
    lg_free(cv.c);
    return rc;
}

void lg_api_write_constraints_check(lg_system *s, lg_strbuf *b)
{
    const lg_cons *c = s->cons;
    if (!c) return;
    const lg_model *m = s->model;
    lg_strbuf_printf(b, "constraints (%d; M q'' = f + G^T lambda):\n", c->m);
    for (int i = 0; i < c->m; i++) {
        lg_strbuf_printf(b, "  lambda_%d: ", i + 1);
        lg_print_text(m->ar, c->c[i], b);
        lg_strbuf_printf(b, " = 0 (%s)\n", kind_name(m, i));
    }
    if (c->mh == c->m)
        lg_strbuf_printf(b, "independent motions: %d (%d coordinates, %d constraints)\n",
                         c->n - c->m, c->n, c->m);
    else
        lg_strbuf_printf(b, "independent positions: %d (%d coordinates, %d holonomic "
                            "constraints); independent velocities: %d\n",
                         c->n - c->mh, c->n, c->mh, c->n - c->m);
}

/* ---- the time response ------------------------------------------------------------------- */

typedef struct csim {
    lg_system *sys;
    const lg_cons *cons;
    int n, m, mh, N;            /* N = 2n + m + mh unknowns */
    lg_prog *prog;              /* f, c, w, gamma, then the M and G entries */
    int *where;                 /* per matrix entry: j*n + k of M, or n*n + i*n + k of G */
    size_t nentries;
    double *out;
    cons_values cv;             /* c, w, gamma, G at the last evaluation */
    double *M, *f;
    double *acc, *lambda;       /* the outputs' multipliers (scratch) */
    bool *algebraic;
    lg_cons_eval *ce;           /* for projecting the rows */
    double *qv;                 /* a row's q and v (2n) */
    lg_prog *energy;
    const lg_sim_opts *opts;
    lg_sim_row_fn row;
    lg_sim_reactions_fn reactions;
    void *user;
    long rows;
} csim;

static void csim_free(csim *s)
{
    lg_prog_free(s->prog);
    lg_prog_free(s->energy);
    lg_free(s->where);
    lg_free(s->out);
    lg_free(s->cv.c);
    lg_free(s->M);
    lg_free(s->acc);
    lg_free(s->algebraic);
    lg_cons_eval_free(s->ce);
    lg_free(s->qv);
}

static int csim_alloc(csim *s)
{
    size_t n = (size_t)s->n, m = (size_t)s->m, N = (size_t)s->N;
    size_t entries = n * n + m * n;
    s->where = lg_malloc((entries + 1) * sizeof *s->where);
    s->out = lg_malloc((n + 3 * m + entries + 1) * sizeof *s->out);
    s->M = lg_calloc(n * n + n, sizeof *s->M);
    s->acc = lg_malloc((n + m) * sizeof *s->acc);
    s->algebraic = lg_calloc(N, sizeof *s->algebraic);
    s->qv = lg_malloc(2 * n * sizeof *s->qv);
    if (!s->where || !s->out || !s->M || !s->acc || !s->algebraic || !s->qv ||
        !values_alloc(&s->cv, s->m, s->n))
        return -1;
    s->f = s->M + n * n;
    s->lambda = s->acc + n;
    for (size_t i = 2 * n; i < N; i++) s->algebraic[i] = true;
    return 0;
}

/* One program for the residual: f (n), c (m), w (m), gamma (m), then the
 * nonzero entries of M and of G. */
static int build_program(csim *s, char *msg, size_t len)
{
    const lg_model *m = s->sys->model;
    const lg_eom *e = s->sys->eom;
    const lg_cons *c = s->cons;
    size_t n = (size_t)s->n, mc = (size_t)s->m, base = n + 3 * mc;
    lg_ex *outs = lg_malloc((base + n * n + mc * n + 1) * sizeof *outs);
    if (!outs) {
        snprintf(msg, len, "out of memory");
        return -1;
    }
    memcpy(outs, e->f, n * sizeof *outs);
    memcpy(outs + n, c->c, mc * sizeof *outs);
    memcpy(outs + n + mc, c->w, mc * sizeof *outs);
    memcpy(outs + n + 2 * mc, c->gamma, mc * sizeof *outs);
    for (size_t i = 0; i < n * n + mc * n; i++) {
        lg_ex x = i < n * n ? e->M[i] : c->G[i - n * n];
        if (lg_ex_is_zero(m->ar, x)) continue;
        outs[base + s->nentries] = x;
        s->where[s->nentries++] = (int)i;
    }
    s->prog = lg_prog_new(m, base + s->nentries, outs, msg, len);
    lg_free(outs);
    return s->prog ? 0 : -1;
}

/* Evaluates at the state into M, f and cv.  0, or 1 (not finite there:
 * recoverable, the integrator tries a smaller step) with a message. */
static int evaluate(csim *s, const double *q, const double *v, double t, char *msg,
                    size_t len)
{
    size_t n = (size_t)s->n, mc = (size_t)s->m, base = n + 3 * mc;
    lg_prog_eval(s->prog, q, v, t, s->out);
    for (size_t i = 0; i < base + s->nentries; i++) {
        if (isfinite(s->out[i])) continue;
        char why[200];
        if (lg_prog_eval_checked(s->prog, q, v, t, s->out, why, sizeof why) == 0)
            snprintf(why, sizeof why, "a value is not finite");
        snprintf(msg, len, "at t = %.9g: %s", t, why);
        return 1;
    }
    memcpy(s->f, s->out, n * sizeof *s->f);
    memcpy(s->cv.c, s->out + n, mc * sizeof *s->cv.c);
    memcpy(s->cv.w, s->out + n + mc, mc * sizeof *s->cv.w);
    memcpy(s->cv.gamma, s->out + n + 2 * mc, mc * sizeof *s->cv.gamma);
    memset(s->M, 0, n * n * sizeof *s->M);
    memset(s->cv.G, 0, mc * n * sizeof *s->cv.G);
    for (size_t i = 0; i < s->nentries; i++) {
        size_t w = (size_t)s->where[i];
        if (w < n * n) s->M[w] = s->out[base + i];
        else s->cv.G[w - n * n] = s->out[base + i];
    }
    return 0;
}

/* The GGL residual (see the top of the file). */
static int residual(double t, const double *y, const double *yp, double *r, void *user,
                    char *msg, size_t len)
{
    csim *s = user;
    size_t n = (size_t)s->n, mc = (size_t)s->m;
    const double *q = y, *v = y + n, *lam = yp + 2 * n, *mu = yp + 2 * n + mc;
    if (evaluate(s, q, v, t, msg, len) != 0) return 1;
    const double *G = s->cv.G;
    for (size_t k = 0; k < n; k++) {
        double sum = yp[k] - v[k];
        for (int a = 0; a < s->mh; a++) sum -= G[(size_t)s->cons->holonomic[a] * n + k] * mu[a];
        r[k] = sum;
    }
    for (size_t j = 0; j < n; j++) {
        double sum = -s->f[j];
        for (size_t k = 0; k < n; k++) sum += s->M[j * n + k] * yp[n + k];
        for (size_t i = 0; i < mc; i++) sum -= G[i * n + j] * lam[i];
        r[n + j] = sum;
    }
    for (size_t i = 0; i < mc; i++) r[2 * n + i] = s->cv.w[i];
    for (int a = 0; a < s->mh; a++) r[2 * n + mc + (size_t)a] = s->cv.c[s->cons->holonomic[a]];
    return 0;
}

/* The multipliers at a row: solved from the row's state; IDA's own lambda
 * = xi' (an index-2 variable, less accurate) only if that system is
 * singular there. */
static const double *row_multipliers(csim *s, double t, const double *q, const double *v,
                                     const double *yp)
{
    size_t n = (size_t)s->n;
    char msg[256];
    if (evaluate(s, q, v, t, msg, sizeof msg) == 0 &&
        lg_cons_accelerations(s->n, s->m, s->M, s->f, s->cv.G, s->cv.gamma, s->acc,
                              s->lambda) == 0)
        return s->lambda;
    return yp + 2 * n;
}

/* A row: IDA's interpolated state (dae.h) projected back onto the
 * constraints, which it satisfies only to the interpolation error; the
 * projection moves it by no more than that (the steps themselves satisfy
 * the constraints to the Newton tolerance). */
static int out_fn(double t, const double *y, const double *yp, void *user)
{
    csim *s = user;
    size_t n = (size_t)s->n;
    double *q = s->qv, *v = s->qv + n;
    memcpy(q, y, 2 * n * sizeof *q);
    if (lg_cons_project(s->ce, q, v, t, NULL, NULL) != LG_OK)
        memcpy(q, y, 2 * n * sizeof *q);    /* singular there: the state as it is */
    if (s->reactions && s->reactions(t, row_multipliers(s, t, q, v, yp), s->user) != 0)
        return 1;
    double ev[2];
    const double *energy = NULL;
    if (s->energy) {
        lg_prog_eval(s->energy, q, v, t, ev);
        energy = ev;
    }
    s->rows++;
    return s->row(t, q, v, energy, s->user);
}

/* "x = 0.479426, y = -0.877583": the coordinates (and velocities) moved. */
static void describe_moves(const lg_model *m, const double *q, bool vel, char *buf, size_t len)
{
    size_t used = strlen(buf);
    int shown = 0;
    for (int k = 0; k < m->ncoords && used < len; k++) {
        double before = vel ? m->coords[k].v0 : m->coords[k].q0;
        if (q[k] == before) continue;
        if (shown == 4) {
            snprintf(buf + used, len - used, ", ...");
            return;
        }
        used += (size_t)snprintf(buf + used, len - used, "%s%s%s = %.9g", used ? ", " : "",
                                 m->coords[k].name, vel ? "'" : "", q[k]);
        shown++;
    }
}

static void projection_note(const csim *s, const lg_cons_projection *rep, const double *q,
                            const double *v, lg_sim_stats *stats)
{
    char moved[200] = "";
    const lg_model *m = s->sys->model;
    if (rep->moved_q) describe_moves(m, q, false, moved, sizeof moved);
    if (rep->moved_v) describe_moves(m, v, true, moved, sizeof moved);
    snprintf(stats->note, sizeof stats->note,
             "the initial values violate constraint %d (residual %.3g); projected onto the "
             "constraints: %.140s", rep->worst + 1, rep->worst_residual, moved);
}

static void append_note(lg_sim_stats *stats, const char *text)
{
    size_t used = strlen(stats->note);
    snprintf(stats->note + used, sizeof stats->note - used, "%s%s", used ? "; " : "", text);
}

/* Projects the model's initial values onto the constraints and makes
 * (y0, yp0) consistent: xi = eta = 0, lambda = xi' and the accelerations
 * from the augmented system, mu = eta' = 0. */
static lg_status initial_state(csim *s, double *y0, double *yp0, lg_sim_stats *stats,
                               char **err)
{
    const lg_model *m = s->sys->model;
    size_t n = (size_t)s->n;
    double *q = y0, *v = y0 + n;
    for (size_t k = 0; k < n; k++) {
        q[k] = m->coords[k].q0;
        v[k] = m->coords[k].v0;
    }
    char msg[300];
    lg_cons_projection rep;
    lg_err e = LG_ERR_INIT;
    int rc = lg_cons_project(s->ce, q, v, 0.0, &rep, &e);
    lg_err_copy(&e, msg, sizeof msg);
    if (rc == LG_ERR_NOMEM) return lg_api_fail(err, LG_ERR_NOMEM, "out of memory");
    if (rc != LG_OK)
        return lg_api_fail(err, LG_ERR_NUMERIC, "%s: error: the initial values cannot be "
                           "projected onto the constraints: %s", s->sys->file, msg);
    if ((rep.moved_q || rep.moved_v) && stats) projection_note(s, &rep, q, v, stats);
    if (evaluate(s, q, v, 0.0, msg, sizeof msg) != 0)
        return lg_api_fail(err, LG_ERR_NUMERIC, "%s: error: %s", s->sys->file, msg);
    double *lam = yp0 + 2 * n;
    rc = lg_cons_accelerations(s->n, s->m, s->M, s->f, s->cv.G, s->cv.gamma, yp0 + n, lam);
    if (rc != 0) {
        lg_status st = augmented_failure(rc, err);
        if (st == LG_ERR_NUMERIC && err && *err) {
            lg_free(*err);
            *err = NULL;
            lg_api_fail(err, st, "%s: error: at the initial state [M G^T; G 0] is singular: "
                        "the constraints are dependent there, or M is singular on the "
                        "motions they allow", s->sys->file);
        }
        return st;
    }
    memcpy(yp0, v, n * sizeof *yp0);
    for (size_t i = 2 * n; i < (size_t)s->N; i++) y0[i] = 0.0;
    for (size_t i = 2 * n + (size_t)s->m; i < (size_t)s->N; i++) yp0[i] = 0.0;
    return LG_OK;
}

static lg_status report_status(const csim *s, const lg_ode_report *rep, char **err)
{
    if (rep->status == LG_ODE_OK) return LG_OK;
    if (rep->status == LG_ODE_OUTPUT_STOPPED)
        return lg_api_fail(err, LG_ERR_IO, "error: writing the output failed at t = %.9g",
                           rep->t_reached);
    if (rep->status == LG_ODE_NOMEM) return lg_api_fail(err, LG_ERR_NOMEM, "out of memory");
    return lg_api_fail(err, LG_ERR_NUMERIC,
                       "%s: error: the integration (IDA, constrained) failed at t = %.9g "
                       "(%ld rows written): %s", s->sys->file, rep->t_reached, s->rows,
                       rep->message[0] ? rep->message : lg_ode_status_summary(rep->status));
}

static lg_status prepare(csim *s, char **err)
{
    char msg[512] = "";
    lg_system *sy = s->sys;
    if (s->opts->method == LG_METHOD_NEWMARK)
        return lg_api_fail(err, LG_ERR_USAGE, "%s: error: --method newmark is for "
                           "unconstrained linear models; a model with constraints is "
                           "integrated by IDA", sy->file);
    if (csim_alloc(s) != 0) return lg_api_fail(err, LG_ERR_NOMEM, "out of memory");
    int rc = build_program(s, msg, sizeof msg);
    lg_err e = LG_ERR_INIT;
    if (rc == 0 && !(s->ce = lg_cons_eval_new(sy->model, s->cons, &e))) {
        lg_err_copy(&e, msg, sizeof msg);
        rc = -1;
    }
    if (rc == 0 && s->opts->energy) {
        lg_ex tv[2] = {sy->eom->T, sy->eom->V};
        s->energy = lg_prog_new(sy->model, 2, tv, msg, sizeof msg);
        rc = s->energy ? 0 : -1;
    }
    if (rc != 0) return lg_api_fail(err, LG_ERR_NOMEM, "%s: error: %s", sy->file, msg);
    return LG_OK;
}

static lg_status run_dae(csim *s, lg_sim_stats *stats, lg_ode_report *rep, char **err)
{
    size_t N = (size_t)s->N;
    double *y0 = lg_calloc(2 * N, sizeof *y0);
    if (!y0) return lg_api_fail(err, LG_ERR_NOMEM, "out of memory");
    lg_status st = initial_state(s, y0, y0 + N, stats, err);
    if (st == LG_OK) {
        const lg_sim_opts *o = s->opts;
        lg_dae_system ds = {s->N, residual, s->algebraic, s};
        lg_dae_options dopt = lg_dae_default_options();
        dopt.rtol = o->rtol;
        dopt.atol = o->atol;
        if (o->max_steps > 0) dopt.max_steps = o->max_steps;
        double dt = o->dt > 0 ? o->dt : o->t_end / 1000;
        lg_dae_solve(&ds, y0, y0 + N, 0.0, o->t_end, dt, &dopt, out_fn, s, rep);
        st = report_status(s, rep, err);
    }
    lg_free(y0);
    return st;
}

lg_status lg_api_simulate_constrained(lg_system *sy, const lg_sim_opts *o, lg_sim_row_fn row,
                                      lg_sim_reactions_fn reactions, void *user,
                                      lg_sim_stats *stats, char **err)
{
    if (stats) memset(stats, 0, sizeof *stats);
    csim s;
    memset(&s, 0, sizeof s);
    s.sys = sy;
    s.cons = sy->cons;
    s.n = sy->model->ncoords;
    s.m = s.cons->m;
    s.mh = s.cons->mh;
    s.N = 2 * s.n + s.m + s.mh;
    s.opts = o;
    s.row = row;
    s.reactions = reactions;
    s.user = user;
    lg_ode_report rep;
    memset(&rep, 0, sizeof rep);
    lg_status st = prepare(&s, err);
    if (st == LG_OK) st = run_dae(&s, stats, &rep, err);
    if (stats) {
        if (o->jit) append_note(stats, "--jit does not apply to a model with constraints");
        stats->steps = rep.steps;
        stats->rhs_evals = rep.rhs_evals;
        stats->rows = s.rows;
        stats->t_reached = rep.t_reached;
    }
    csim_free(&s);
    return st;
}

lg_status lg_system_simulate_reactions(lg_system *s, const lg_sim_opts *o, lg_sim_row_fn row,
                                       lg_sim_reactions_fn reactions, void *user,
                                       lg_sim_stats *stats, char **err)
{
    if (stats) memset(stats, 0, sizeof *stats);
    lg_status st = lg_api_check_sim_opts(o, err);
    if (st == LG_OK) st = lg_system_derive(s, err);
    if (st != LG_OK) return st;
    if (s->model->nconstraints == 0) return lg_system_simulate(s, o, row, user, stats, err);
    return lg_api_simulate_constrained(s, o, row, reactions, user, stats, err);
}

/* ---- modes ------------------------------------------------------------------------------ */

enum { E_M, E_DFDV, E_DFDQ, E_G, E_H, E_KINDS };

typedef struct entry {
    int kind;
    size_t index;               /* M, df/dv, df/dq: j*n + k; G: i*n + k; H: (i*n + k)*n + l */
} entry;

typedef struct cmodes {
    lg_system *sys;
    int n, m;
    lg_prog *prog;              /* f (n), c (m), then the entries */
    entry *entries;
    size_t count, cap;
    lg_ex *outs;
    double *out;
    double *f, *c;              /* n, m (into out) */
    double *mat[E_KINDS];       /* M, df/dv, df/dq (n*n), G (m*n), H (m*n*n) */
} cmodes;

static bool push_entry(cmodes *cm, lg_ex e, int kind, size_t index)
{
    if (e == LG_EX_NONE || lg_ex_is_zero(cm->sys->model->ar, e)) return true;
    if (cm->count == cm->cap) {
        size_t nc = cm->cap ? 2 * cm->cap : 256;
        entry *ne = lg_realloc(cm->entries, nc * sizeof *ne);
        if (!ne) return false;
        cm->entries = ne;
        lg_ex *no = lg_realloc(cm->outs, (nc + (size_t)(cm->n + cm->m)) * sizeof *no);
        if (!no) return false;
        cm->outs = no;
        cm->cap = nc;
    }
    cm->outs[(size_t)(cm->n + cm->m) + cm->count] = e;
    cm->entries[cm->count++] = (entry){kind, index};
    return true;
}

static lg_ex partial(lg_arena *a, lg_ex e, lg_ex by)
{
    return lg_ex_may_contain(a, e, by) ? lg_ex_diff(a, e, by) : LG_EX_NONE;
}

static bool collect_entries(cmodes *cm)
{
    const lg_model *m = cm->sys->model;
    const lg_eom *e = cm->sys->eom;
    const lg_cons *c = cm->sys->cons;
    lg_arena *a = m->ar;
    size_t n = (size_t)cm->n;
    bool ok = true;
    for (size_t j = 0; ok && j < n; j++)
        for (size_t k = 0; ok && k < n; k++) {
            lg_ex q = m->coords[k].q, v = m->coords[k].v;
            ok = push_entry(cm, e->M[j * n + k], E_M, j * n + k) &&
                 push_entry(cm, partial(a, e->f[j], v), E_DFDV, j * n + k) &&
                 push_entry(cm, partial(a, e->f[j], q), E_DFDQ, j * n + k);
        }
    for (size_t i = 0; ok && i < (size_t)cm->m; i++)
        for (size_t k = 0; ok && k < n; k++) {
            lg_ex g = c->G[i * n + k];
            ok = push_entry(cm, g, E_G, i * n + k);
            for (size_t l = 0; ok && l < n; l++)
                ok = push_entry(cm, partial(a, g, m->coords[l].q), E_H, (i * n + k) * n + l);
        }
    return ok && lg_ex_error(a) == LG_EX_OK;
}

static void cmodes_free(cmodes *cm)
{
    lg_prog_free(cm->prog);
    lg_free(cm->entries);
    lg_free(cm->outs);
    lg_free(cm->out);
    for (int k = 0; k < E_KINDS; k++) lg_free(cm->mat[k]);
}

static bool cmodes_alloc(cmodes *cm)
{
    size_t n = (size_t)cm->n, mc = (size_t)cm->m;
    size_t sizes[E_KINDS] = {n * n, n * n, n * n, mc * n, mc * n * n};
    bool ok = true;
    for (int k = 0; k < E_KINDS; k++) {
        cm->mat[k] = lg_calloc(sizes[k] + 1, sizeof(double));
        ok = ok && cm->mat[k];
    }
    cm->cap = 256;
    cm->entries = lg_malloc(cm->cap * sizeof *cm->entries);
    cm->outs = lg_malloc((n + mc + cm->cap) * sizeof *cm->outs);
    return ok && cm->entries && cm->outs;
}

static int cmodes_build(cmodes *cm, char *msg, size_t len)
{
    size_t n = (size_t)cm->n, mc = (size_t)cm->m;
    bool ok = cmodes_alloc(cm) && collect_entries(cm);
    if (ok) cm->out = lg_malloc((n + mc + cm->count) * sizeof *cm->out);
    if (!ok || !cm->out) {
        snprintf(msg, len, "out of memory while linearizing the constrained system");
        return -2;
    }
    memcpy(cm->outs, cm->sys->eom->f, n * sizeof *cm->outs);
    memcpy(cm->outs + n, cm->sys->cons->c, mc * sizeof *cm->outs);
    size_t total = n + mc + cm->count;
    cm->prog = lg_prog_new(cm->sys->model, total, cm->outs, msg, len);
    return cm->prog ? 0 : -1;
}

/* Everything at (q, 0, t = 0); -1 with a message when a value is not finite. */
static int cmodes_eval(cmodes *cm, const double *q, char *msg, size_t len)
{
    size_t n = (size_t)cm->n, mc = (size_t)cm->m;
    size_t sizes[E_KINDS] = {n * n, n * n, n * n, mc * n, mc * n * n};
    char why[200];
    if (lg_prog_eval_checked(cm->prog, q, NULL, 0.0, cm->out, why, sizeof why) != 0) {
        snprintf(msg, len, "a non-finite value while seeking the constrained equilibrium: %s",
                 why);
        return -1;
    }
    cm->f = cm->out;
    cm->c = cm->out + n;
    for (int k = 0; k < E_KINDS; k++) memset(cm->mat[k], 0, sizes[k] * sizeof(double));
    for (size_t i = 0; i < cm->count; i++)
        cm->mat[cm->entries[i].kind][cm->entries[i].index] = cm->out[n + mc + i];
    return 0;
}

/* The tangent stiffness with its sign as a Jacobian: df/dq + sum_i lambda_i H_i. */
static void tangent(const cmodes *cm, const double *lambda, double *J)
{
    size_t n = (size_t)cm->n;
    memcpy(J, cm->mat[E_DFDQ], n * n * sizeof *J);
    for (size_t i = 0; i < (size_t)cm->m; i++)
        for (size_t jk = 0; jk < n * n; jk++) {
            size_t k = jk / n, l = jk % n;  /* d(G_ik)/dq_l: row k of (G^T lambda), column l */
            J[k * n + l] += lambda[i] * cm->mat[E_H][(i * n + k) * n + l];
        }
}

typedef struct newton {
    cmodes *cm;
    double *z, *trial, *step, *F, *J;  /* z = (q, lambda) */
    double tol_f;
} newton;

/* F = (f + G^T lambda, c) at z; 0 or -1. */
static int residual_at(newton *nw, const double *z, char *msg, size_t len)
{
    cmodes *cm = nw->cm;
    size_t n = (size_t)cm->n, mc = (size_t)cm->m;
    if (cmodes_eval(cm, z, msg, len) != 0) return -1;
    const double *G = cm->mat[E_G], *lam = z + n;
    for (size_t j = 0; j < n; j++) {
        double sum = cm->f[j];
        for (size_t i = 0; i < mc; i++) sum += G[i * n + j] * lam[i];
        nw->F[j] = sum;
    }
    for (size_t i = 0; i < mc; i++) nw->F[n + i] = cm->c[i];
    return 0;
}

static double vmax_abs(const double *x, size_t n)
{
    double r = 0;
    for (size_t i = 0; i < n; i++) r = fmax(r, fabs(x[i]));
    return r;
}

/* Balanced when |f + G^T lambda| <= tol_f and every |c_i| is below the
 * constraints' own relative level. */
static bool balanced(const newton *nw)
{
    const cmodes *cm = nw->cm;
    size_t n = (size_t)cm->n;
    if (vmax_abs(nw->F, n) > nw->tol_f) return false;
    double qmax = vmax_abs(nw->z, n);
    for (size_t i = 0; i < (size_t)cm->m; i++) {
        double g = 0;
        for (size_t k = 0; k < n; k++) g += cm->mat[E_G][i * n + k] * cm->mat[E_G][i * n + k];
        if (fabs(nw->F[n + i]) > 1e2 * LG_CONS_SATISFIED_RTOL * fmax(1.0, sqrt(g) * qmax))
            return false;
    }
    return true;
}

/* The multipliers that balance f best at the starting point:
 * (G G^T) lambda = -G f. */
static int starting_multipliers(newton *nw, char *msg, size_t len)
{
    cmodes *cm = nw->cm;
    size_t n = (size_t)cm->n, mc = (size_t)cm->m;
    const double *G = cm->mat[E_G];
    int dep = lg_cons_first_dependent(cm->m, cm->n, G);
    if (dep == -2) return -2;
    if (dep >= 0) {
        snprintf(msg, len, "constraint %d is redundant or its Jacobian vanishes at the "
                           "starting point of the equilibrium search (try --about)", dep + 1);
        return -1;
    }
    double *A = nw->J, *y = nw->z + n;
    for (size_t a = 0; a < mc; a++) {
        double s = 0;
        for (size_t k = 0; k < n; k++) s -= G[a * n + k] * cm->f[k];
        y[a] = s;
        for (size_t b = 0; b < mc; b++) {
            double g = 0;
            for (size_t k = 0; k < n; k++) g += G[a * n + k] * G[b * n + k];
            A[a * mc + b] = g;
        }
    }
    int rc = lg_la_lu_solve_once(cm->m, A, y);
    return rc == 0 ? 0 : rc == -2 ? -2 : -1;
}

/* The Newton matrix [[df/dq + sum lambda H, G^T], [G, 0]] at nw->z. */
static void newton_matrix(newton *nw)
{
    cmodes *cm = nw->cm;
    size_t n = (size_t)cm->n, mc = (size_t)cm->m, N = n + mc;
    double *K = lg_malloc(n * n * sizeof *K + sizeof *K);
    memset(nw->J, 0, N * N * sizeof *nw->J);
    if (!K) return;     /* caught by the solve of a zero matrix */
    tangent(cm, nw->z + n, K);
    for (size_t j = 0; j < n; j++)
        for (size_t k = 0; k < n; k++) nw->J[j * N + k] = K[j * n + k];
    for (size_t i = 0; i < mc; i++)
        for (size_t k = 0; k < n; k++) {
            double g = cm->mat[E_G][i * n + k];
            nw->J[(n + i) * N + k] = g;
            nw->J[k * N + n + i] = g;
        }
    lg_free(K);
}

#define MODES_MAX_NEWTON 100

static int newton_iterate(newton *nw, int *iterations, char *msg, size_t len)
{
    cmodes *cm = nw->cm;
    size_t n = (size_t)cm->n, N = n + (size_t)cm->m;
    double last_step = 0;
    for (int it = 0;; it++) {
        if (residual_at(nw, nw->z, msg, len) != 0) return -1;
        double res = vmax_abs(nw->F, N);
        bool settled = it == 0 || last_step <= 1e-6 * fmax(1.0, vmax_abs(nw->z, n));
        if (balanced(nw) && settled) {
            *iterations = it;
            return 0;
        }
        if (it == MODES_MAX_NEWTON) {
            snprintf(msg, len, "Newton's method found no constrained static equilibrium in %d "
                               "iterations (max |f + G^T lambda|, |c| = %.3g); try another "
                               "starting point with --about", it, res);
            return -1;
        }
        newton_matrix(nw);
        for (size_t i = 0; i < N; i++) nw->step[i] = -nw->F[i];
        if (lg_la_lu_solve_once((int)N, nw->J, nw->step) != 0) {
            snprintf(msg, len, "no constrained static equilibrium: [K_t G^T; G 0] is singular "
                               "(a motion the constraints allow meets no stiffness, or the "
                               "constraints are dependent)");
            return -1;
        }
        double alpha = 1.0;
        bool better = false;
        for (int ls = 0; ls < 30 && !better; ls++, alpha *= 0.5) {
            for (size_t i = 0; i < N; i++) nw->trial[i] = nw->z[i] + alpha * nw->step[i];
            better = residual_at(nw, nw->trial, msg, len) == 0 && vmax_abs(nw->F, N) < res;
        }
        memcpy(nw->z, nw->trial, N * sizeof *nw->z);
        last_step = alpha * 2 * vmax_abs(nw->step, n);
    }
}

static int equilibrium(cmodes *cm, const double *start, double *z, int *iterations, char *msg,
                       size_t len)
{
    size_t n = (size_t)cm->n, N = n + (size_t)cm->m;
    newton nw = {cm, z, NULL, NULL, NULL, NULL, 0};
    nw.trial = lg_malloc(N * sizeof *nw.trial);
    nw.step = lg_malloc(N * sizeof *nw.step);
    nw.F = lg_malloc(N * sizeof *nw.F);
    nw.J = lg_malloc(N * N * sizeof *nw.J);
    int rc = nw.trial && nw.step && nw.F && nw.J ? 0 : -2;
    if (rc == 0) {
        memcpy(z, start, n * sizeof *z);
        rc = cmodes_eval(cm, z, msg, len);
    }
    if (rc == 0) rc = starting_multipliers(&nw, msg, len);
    if (rc == 0) {
        double *K = nw.J;   /* scratch: the scale of the stiffness fixes tol_f */
        tangent(cm, z + n, K);
        nw.tol_f = 1e-11 * fmax(1.0, vmax_abs(K, n * n) * fmax(1.0, vmax_abs(z, n)));
        rc = newton_iterate(&nw, iterations, msg, len);
    }
    if (rc == -2) snprintf(msg, len, "out of memory while seeking the constrained equilibrium");
    lg_free(nw.trial);
    lg_free(nw.step);
    lg_free(nw.F);
    lg_free(nw.J);
    return rc;
}

/* B = N^T A N (r x r) for A n x n and N n x r. */
static int project_matrix(const double *A, const double *N, int n, int r, double *B)
{
    size_t nn = (size_t)n, rr = (size_t)r;
    double *AN = lg_malloc(nn * rr * sizeof *AN + sizeof *AN);
    if (!AN) return -2;
    for (size_t i = 0; i < nn; i++)
        for (size_t b = 0; b < rr; b++) {
            double s = 0;
            for (size_t k = 0; k < nn; k++) s += A[i * nn + k] * N[k * rr + b];
            AN[i * rr + b] = s;
        }
    for (size_t a = 0; a < rr; a++)
        for (size_t b = 0; b < rr; b++) {
            double s = 0;
            for (size_t i = 0; i < nn; i++) s += N[i * rr + a] * AN[i * rr + b];
            B[a * rr + b] = s;
        }
    lg_free(AN);
    return 0;
}

/* The reduced shapes psi (r entries) become phi = N psi (n entries),
 * normalized as the contract says for the full coordinates: undamped
 * shapes keep phi^T M phi = psi^T (N^T M N) psi = 1 and turn their
 * largest-magnitude entry positive; damped ones are scaled so it is 1.
 * The new storage comes from malloc because lg_eig_result_free releases
 * it with free (eigen.c's allocator). */
static int expand_shapes(lg_eig_result *eig, int n, int r, const double *N)
{
    size_t nn = (size_t)n, rr = (size_t)r, count = (size_t)eig->nmodes;
    double *storage = malloc((count ? count : 1) * nn * sizeof *storage);
    if (!storage) return -2;
    for (size_t i = 0; i < count; i++) {
        const double *psi = eig->modes[i].shape;
        double *phi = storage + i * nn, big = 0;
        for (size_t k = 0; k < nn; k++) {
            double s = 0;
            for (size_t b = 0; b < rr; b++) s += N[k * rr + b] * psi[b];
            phi[k] = s;
            if (fabs(s) > fabs(big)) big = s;
        }
        double scale = eig->damped ? (big != 0 ? 1.0 / big : 1.0) : (big < 0 ? -1.0 : 1.0);
        for (size_t k = 0; k < nn; k++) phi[k] = phi[k] * scale + 0.0;
    }
    for (size_t i = 0; i < count; i++) eig->modes[i].shape = storage + i * nn;
    free(eig->shape_storage);
    eig->shape_storage = storage;
    eig->n = n;
    return 0;
}

static int holonomic_only(const lg_model *m, char *msg, size_t len)
{
    for (int i = 0; i < m->nconstraints; i++)
        if (!m->constraints[i].holonomic) {
            snprintf(msg, len, "modes need holonomic constraints, and constraint %d is "
                               "non-holonomic (it restricts the velocities, not the "
                               "configuration): simulate such a model instead", i + 1);
            return -1;
        }
    return 0;
}

static int linear_alloc(lg_linear *lin, int n)
{
    size_t nn = (size_t)n * (size_t)n;
    memset(lin, 0, sizeof *lin);
    lin->n = n;
    lin->q0 = lg_calloc((size_t)n, sizeof *lin->q0);
    lin->M = lg_calloc(nn, sizeof *lin->M);
    lin->C = lg_calloc(nn, sizeof *lin->C);
    lin->K = lg_calloc(nn, sizeof *lin->K);
    return lin->q0 && lin->M && lin->C && lin->K ? 0 : -2;
}

/* M, C = -df/dv, K_t = -(df/dq + sum lambda H) at the equilibrium z. */
static void fill_linearization(cmodes *cm, const double *z, int iterations, lg_linear *lin)
{
    size_t n = (size_t)cm->n, nn = n * n;
    tangent(cm, z + n, lin->K);
    for (size_t i = 0; i < nn; i++) {
        lin->K[i] = -lin->K[i] + 0.0;
        lin->C[i] = -cm->mat[E_DFDV][i] + 0.0;
        lin->M[i] = cm->mat[E_M][i];
    }
    memcpy(lin->q0, z, n * sizeof *lin->q0);
    lin->iterations = iterations;
    lin->damped = vmax_abs(lin->C, nn) > 0;
}

/* The reduced eigenproblem and the shapes back in the coordinates. */
static int reduced_modes(const lg_linear *lin, const double *G, int m, int nlowest,
                         lg_eig_result *eig, double *Nsp, char *msg, size_t len)
{
    int n = lin->n, r = n - m;
    size_t rr = (size_t)r * (size_t)r;
    if (r < 1) {
        snprintf(msg, len, "the %d constraints leave no motion to the %d coordinates", m, n);
        return -1;
    }
    int rc = lg_cons_null_space(m, n, G, Nsp);
    if (rc == 1) snprintf(msg, len, "the constraints are dependent at the equilibrium");
    double *Mr = lg_malloc(3 * rr * sizeof *Mr);
    if (!Mr) rc = -2;
    if (rc == 0) {
        double *Cr = Mr + rr, *Kr = Cr + rr;
        rc = project_matrix(lin->M, Nsp, n, r, Mr);
        if (rc == 0) rc = project_matrix(lin->C, Nsp, n, r, Cr);
        if (rc == 0) rc = project_matrix(lin->K, Nsp, n, r, Kr);
        lg_eig_opts eo = lg_eig_default_opts();
        eo.nlowest = nlowest < r ? nlowest : 0;
        lg_err e = LG_ERR_INIT;
        int er = rc == 0 ? lg_eig_solve(r, Mr, lin->damped ? Cr : NULL, Kr, &eo, eig, &e)
                         : LG_EIG_OK;
        if (er != LG_EIG_OK) rc = lg_err_copy(&e, msg, len) == LG_ERR_NOMEM ? -2 : -1;
        if (rc == 0) rc = expand_shapes(eig, n, r, Nsp);
    }
    if (rc == -2) snprintf(msg, len, "out of memory in the constrained modes");
    lg_free(Mr);
    return rc;
}

/* max_j |f_j + (G^T lambda)_j| at the last evaluation (z = (q, lambda)). */
static double balance_residual(const cmodes *cm, const double *z)
{
    size_t n = (size_t)cm->n;
    double worst = 0;
    for (size_t j = 0; j < n; j++) {
        double sum = cm->f[j];
        for (size_t i = 0; i < (size_t)cm->m; i++) sum += cm->mat[E_G][i * n + j] * z[n + i];
        worst = fmax(worst, fabs(sum));
    }
    return worst;
}

int lg_api_constrained_modes(lg_system *s, const double *start, int nlowest,
                             struct lg_linear *lin, struct lg_eig_result *eig,
                             lg_api_cons_modes *out, char *msg, size_t len)
{
    int n = s->model->ncoords, mc = s->model->nconstraints;
    memset(out, 0, sizeof *out);
    memset(lin, 0, sizeof *lin);
    memset(eig, 0, sizeof *eig);
    if (holonomic_only(s->model, msg, len) != 0) return -1;
    cmodes cm;
    memset(&cm, 0, sizeof cm);
    cm.sys = s;
    cm.n = n;
    cm.m = mc;
    double *z = lg_calloc((size_t)(n + mc), sizeof *z);
    double *Nsp = lg_malloc((size_t)n * (size_t)n * sizeof *Nsp + sizeof *Nsp);
    out->lambda = lg_malloc((size_t)mc * sizeof *out->lambda);
    out->G = lg_malloc((size_t)mc * (size_t)n * sizeof *out->G);
    int rc = z && Nsp && out->lambda && out->G ? linear_alloc(lin, n) : -2;
    if (rc == -2) snprintf(msg, len, "out of memory in the constrained modes");
    if (rc == 0) rc = cmodes_build(&cm, msg, len);
    int iterations = 0;
    if (rc == 0) rc = equilibrium(&cm, start, z, &iterations, msg, len);
    if (rc == 0) {
        fill_linearization(&cm, z, iterations, lin);
        lin->residual = balance_residual(&cm, z);
        memcpy(out->lambda, z + n, (size_t)mc * sizeof *out->lambda);
        memcpy(out->G, cm.mat[E_G], (size_t)mc * (size_t)n * sizeof *out->G);
        out->m = mc;
        out->r = n - mc;
        rc = reduced_modes(lin, out->G, mc, nlowest, eig, Nsp, msg, len);
    }
    cmodes_free(&cm);
    lg_free(z);
    lg_free(Nsp);
    if (rc != 0) {
        lg_linear_free(lin);
        lg_eig_result_free(eig);
        lg_api_cons_modes_free(out);
    }
    return rc;
}

void lg_api_cons_modes_free(lg_api_cons_modes *cm)
{
    lg_free(cm->lambda);
    lg_free(cm->G);
    memset(cm, 0, sizeof *cm);
}

void lg_api_cons_modes_json(const lg_api_cons_modes *cm, int n, lg_strbuf *b)
{
    if (cm->m == 0) return;
    lg_strbuf_printf(b, ",\n \"independent_motions\": %d", cm->r);
    lg_strbuf_puts(b, ",\n \"multipliers\": ");
    lg_api_json_number_vector(b, cm->lambda, cm->m);
    lg_strbuf_puts(b, ",\n \"constraint_jacobian\": ");
    json_rows(b, cm->G, cm->m, n);
}

void lg_api_cons_modes_table(const lg_api_cons_modes *cm, lg_strbuf *b)
{
    if (cm->m == 0) return;
    lg_strbuf_printf(b, "constraints: %d, leaving %d independent motion%s (modes of the system "
                        "projected onto them); multipliers at the equilibrium:", cm->m, cm->r,
                     cm->r == 1 ? "" : "s");
    for (int i = 0; i < cm->m && i < 12; i++)
        lg_strbuf_printf(b, "%s lambda_%d = %.10g", i ? "," : "", i + 1, cm->lambda[i] + 0.0);
    lg_strbuf_puts(b, cm->m > 12 ? ", ...\n" : "\n");
}
