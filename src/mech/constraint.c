/* constraint.c - constraint equations: classification, G and the
 * acceleration level, rank and null space, the augmented system, and the
 * projection of a state onto the constraints (see constraint.h). */
#include "mech/constraint.h"
#include "base/alloc.h"
#include "num/linalg.h"
#include "num/newton.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* ---- classification ------------------------------------------------------------- */

lg_cons_kind lg_cons_classify(lg_arena *a, lg_ex e, int n, const lg_coord *coords, int *which)
{
    unsigned flags = lg_ex_flags(a, e);
    if (!(flags & (LG_DEP_COORD | LG_DEP_VEL))) return LG_CONS_NO_COORDINATE;
    if (!(flags & LG_DEP_VEL)) return LG_CONS_HOLONOMIC;
    /* linear in the velocities: every coefficient dc/dv_k is free of them */
    for (int k = 0; k < n; k++) {
        if (!lg_ex_may_contain(a, e, coords[k].v)) continue;
        lg_ex d = lg_ex_diff(a, e, coords[k].v);
        if (d == LG_EX_NONE) return LG_CONS_FAILED;
        if (lg_ex_flags(a, d) & LG_DEP_VEL) {
            if (which) *which = k;
            return LG_CONS_NONLINEAR;
        }
    }
    return LG_CONS_NONHOLONOMIC;
}

/* ---- derivation ------------------------------------------------------------------ */

void lg_cons_free(lg_cons *c)
{
    if (!c) return;
    lg_free(c->holonomic);
    lg_free(c->c);
    lg_free(c->w);
    lg_free(c->G);
    lg_free(c->gamma);
    lg_free(c->lambda);
    lg_free(c);
}

static lg_cons *cons_alloc(int m, int n)
{
    lg_cons *c = lg_calloc(1, sizeof *c);
    if (!c) return NULL;
    size_t mm = (size_t)(m > 0 ? m : 1);
    c->m = m;
    c->n = n;
    c->holonomic = lg_calloc(mm, sizeof *c->holonomic);
    c->c = lg_calloc(mm, sizeof *c->c);
    c->w = lg_calloc(mm, sizeof *c->w);
    c->G = lg_calloc(mm * (size_t)(n > 0 ? n : 1), sizeof *c->G);
    c->gamma = lg_calloc(mm, sizeof *c->gamma);
    c->lambda = lg_calloc(mm, sizeof *c->lambda);
    if (!c->holonomic || !c->c || !c->w || !c->G || !c->gamma || !c->lambda) {
        lg_cons_free(c);
        return NULL;
    }
    return c;
}

/* -(sum_k dw/dq_k v_k + dw/dt): what G q'' must equal for dw/dt = 0. */
static lg_ex acceleration_rhs(const lg_model *m, lg_ex w)
{
    lg_arena *a = m->ar;
    lg_ex sum = lg_ex_diff(a, w, m->t);
    for (int k = 0; k < m->ncoords; k++) {
        if (!lg_ex_may_contain(a, w, m->coords[k].q)) continue;
        lg_ex d = lg_ex_diff(a, w, m->coords[k].q);
        sum = lg_ex_add(a, sum, lg_ex_mul(a, d, m->coords[k].v));
    }
    return lg_ex_neg(a, sum);
}

static void derive_one(const lg_model *m, lg_cons *c, int i)
{
    lg_arena *a = m->ar;
    const lg_constraint *k = &m->constraints[i];
    int n = m->ncoords;
    c->c[i] = k->e;
    for (int j = 0; j < n; j++) {
        lg_ex by = k->holonomic ? m->coords[j].q : m->coords[j].v;
        c->G[(size_t)i * (size_t)n + (size_t)j] =
            lg_ex_may_contain(a, k->e, by) ? lg_ex_diff(a, k->e, by) : lg_ex_int(a, 0);
    }
    if (k->holonomic) {
        /* w = dc/dt along the motion, G v + dc/dt */
        lg_ex sum = lg_ex_diff(a, k->e, m->t);
        for (int j = 0; j < n; j++) {
            lg_ex g = c->G[(size_t)i * (size_t)n + (size_t)j];
            if (!lg_ex_is_zero(a, g)) sum = lg_ex_add(a, sum, lg_ex_mul(a, g, m->coords[j].v));
        }
        c->w[i] = sum;
    } else {
        c->w[i] = k->e;
    }
    c->gamma[i] = acceleration_rhs(m, c->w[i]);
    char name[32];
    snprintf(name, sizeof name, "lambda_%d", i + 1);
    c->lambda[i] = lg_sym(a, name, LG_SYM_OTHER, i);
}

lg_status lg_cons_derive(const lg_model *m, lg_cons **out, lg_err *err)
{
    *out = NULL;
    lg_cons *c = cons_alloc(m->nconstraints, m->ncoords);
    if (!c)
        return lg_err_set(err, LG_ERR_NOMEM, "deriving the constraints failed: out of memory");
    for (int i = 0; i < m->nconstraints; i++) {
        derive_one(m, c, i);
        if (m->constraints[i].holonomic) c->holonomic[c->mh++] = i;
    }
    lg_ex_status st = lg_ex_error(m->ar);
    if (st != LG_EX_OK) {
        lg_cons_free(c);
        lg_status code = lg_ex_status_code(st);
        return lg_err_set(err, code, "deriving the constraints failed: %s",
                          lg_ex_status_message(st));
    }
    *out = c;
    return LG_OK;
}

/* ---- evaluation -------------------------------------------------------------------- */

void lg_cons_eval_free(lg_cons_eval *e)
{
    if (!e) return;
    lg_prog_free(e->prog);
    lg_free(e->g_where);
    lg_free(e->out);
    lg_free(e->c);
    lg_free(e->G);
    lg_free(e);
}

/* Outputs: c (m), w (m), gamma (m), then the nonzero entries of G. */
lg_cons_eval *lg_cons_eval_new(const lg_model *m, const lg_cons *c, lg_err *err)
{
    size_t mm = (size_t)c->m, mn = mm * (size_t)c->n, cap = 3 * mm + mn + 1;
    lg_cons_eval *e = lg_calloc(1, sizeof *e);
    lg_ex *outs = lg_malloc(cap * sizeof *outs);
    if (e) {
        e->cons = c;
        e->g_where = lg_malloc((mn + 1) * sizeof *e->g_where);
        e->out = lg_malloc(cap * sizeof *e->out);
        e->c = lg_calloc(3 * mm + 1, sizeof *e->c);
        e->G = lg_calloc(mn + 1, sizeof *e->G);
    }
    if (!e || !outs || !e->g_where || !e->out || !e->c || !e->G) {
        lg_free(outs);
        lg_cons_eval_free(e);
        lg_err_set(err, LG_ERR_NOMEM, "out of memory");
        return NULL;
    }
    e->w = e->c + mm;
    e->gamma = e->w + mm;
    size_t count = 0;
    for (size_t i = 0; i < mm; i++) {
        outs[i] = c->c[i];
        outs[mm + i] = c->w[i];
        outs[2 * mm + i] = c->gamma[i];
    }
    for (size_t i = 0; i < mn; i++) {
        if (lg_ex_is_zero(m->ar, c->G[i])) continue;
        outs[3 * mm + count] = c->G[i];
        e->g_where[count++] = (int)i;
    }
    e->g_count = count;
    e->prog = lg_prog_new(m, 3 * mm + count, outs, err);
    lg_free(outs);
    if (!e->prog) {
        lg_cons_eval_free(e);
        return NULL;
    }
    return e;
}

bool lg_cons_values_alloc(lg_cons_values *cv, int m, int n)
{
    cv->c = lg_malloc(((size_t)m * (3 + (size_t)n) + 1) * sizeof *cv->c);
    if (!cv->c) return false;
    cv->w = cv->c + m;
    cv->gamma = cv->w + m;
    cv->G = cv->gamma + m;
    return true;
}

void lg_cons_values_free(lg_cons_values *cv)
{
    lg_free(cv->c);
    memset(cv, 0, sizeof *cv);
}

lg_status lg_cons_eval_at(lg_cons_eval *e, const double *q, const double *v, double t,
                          lg_err *err)
{
    size_t mm = (size_t)e->cons->m, total = 3 * mm + e->g_count;
    lg_prog_eval(e->prog, q, v, t, e->out);
    for (size_t i = 0; i < total; i++) {
        if (isfinite(e->out[i])) continue;
        char why[LG_ERR_MSG_MAX];
        if (lg_prog_eval_checked(e->prog, q, v, t, e->out, why, sizeof why) == 0)
            snprintf(why, sizeof why, "a constraint is not finite");
        return lg_err_set(err, LG_ERR_NUMERIC, "%s", why);
    }
    memcpy(e->c, e->out, 3 * mm * sizeof *e->c);
    memset(e->G, 0, mm * (size_t)e->cons->n * sizeof *e->G);
    for (size_t i = 0; i < e->g_count; i++) e->G[e->g_where[i]] = e->out[3 * mm + i];
    return LG_OK;
}

/* ---- dense numerics ------------------------------------------------------------------ */

static double norm2(const double *x, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++) s += x[i] * x[i];
    return sqrt(s);
}

/* Householder QR of A = G^T, stored column by column (column j = row j of
 * G, A[j*n + i]), in place: reflector j is I - beta_j u u^T with u in
 * A[j*n + j .. j*n + n).  Stops at the first column that lies in the span
 * of the ones before it and returns its index; -1 when all are
 * independent.  A reflector keeps a column's length, so |column| is the
 * row's original length throughout. */
static int householder(int m, int n, double *A, double *beta)
{
    for (int j = 0; j < m; j++) {
        double *a = A + (size_t)j * (size_t)n;
        double whole = norm2(a, n);
        if (j >= n) return j;
        double below = norm2(a + j, n - j);
        if (!(below > LG_CONS_RANK_RTOL * whole)) return j; /* NaN too */
        double alpha = a[j] >= 0 ? -below : below;          /* H a = alpha e_j */
        a[j] -= alpha;
        double uu = 0;
        for (int i = j; i < n; i++) uu += a[i] * a[i];
        beta[j] = 2.0 / uu;
        for (int k = j + 1; k < m; k++) {
            double *b = A + (size_t)k * (size_t)n, s = 0;
            for (int i = j; i < n; i++) s += a[i] * b[i];
            s *= beta[j];
            for (int i = j; i < n; i++) b[i] -= s * a[i];
        }
    }
    return -1;
}

static double *transpose_copy(int m, int n, const double *G)
{
    double *A = lg_malloc((size_t)m * (size_t)n * sizeof *A + sizeof *A);
    if (A) memcpy(A, G, (size_t)m * (size_t)n * sizeof *A); /* rows of G = columns of A */
    return A;
}

int lg_cons_first_dependent(int m, int n, const double *G)
{
    double *A = transpose_copy(m, n, G);
    double *beta = lg_malloc((size_t)(m > 0 ? m : 1) * sizeof *beta);
    int rc = A && beta ? householder(m, n, A, beta) : -2;
    lg_free(A);
    lg_free(beta);
    return rc;
}

int lg_cons_null_space(int m, int n, const double *G, double *N)
{
    double *A = transpose_copy(m, n, G);
    double *beta = lg_malloc((size_t)(m > 0 ? m : 1) * sizeof *beta);
    double *x = lg_malloc((size_t)n * sizeof *x);
    int rc = A && beta && x ? householder(m, n, A, beta) : -2;
    if (rc == -1 && m >= n) rc = 1;
    if (rc == -1) {
        /* column l of N is Q e_(m+l), Q = H_0 H_1 ... H_(m-1) */
        int r = n - m;
        for (int l = 0; l < r; l++) {
            memset(x, 0, (size_t)n * sizeof *x);
            x[m + l] = 1.0;
            for (int j = m - 1; j >= 0; j--) {
                const double *u = A + (size_t)j * (size_t)n;
                double s = 0;
                for (int i = j; i < n; i++) s += u[i] * x[i];
                s *= beta[j];
                for (int i = j; i < n; i++) x[i] -= s * u[i];
            }
            for (int i = 0; i < n; i++) N[(size_t)i * (size_t)r + (size_t)l] = x[i];
        }
        rc = 0;
    } else if (rc >= 0) {
        rc = 1;
    }
    lg_free(A);
    lg_free(beta);
    lg_free(x);
    return rc;
}

int lg_cons_accelerations(int n, int m, const double *M, const double *f, const double *G,
                          const double *gamma, double *acc, double *lambda)
{
    size_t N = (size_t)(n + m);
    double *K = lg_calloc(N * N, sizeof *K);
    double *x = lg_malloc(N * sizeof *x);
    if (!K || !x) {
        lg_free(K);
        lg_free(x);
        return -2;
    }
    for (size_t j = 0; j < (size_t)n; j++) {
        for (size_t k = 0; k < (size_t)n; k++) K[j * N + k] = M[j * (size_t)n + k];
        x[j] = f[j];
    }
    for (size_t i = 0; i < (size_t)m; i++) {
        for (size_t k = 0; k < (size_t)n; k++) {
            double g = G[i * (size_t)n + k];
            K[((size_t)n + i) * N + k] = g;
            K[k * N + (size_t)n + i] = g;
        }
        x[(size_t)n + i] = gamma[i];
    }
    int rc = lg_la_lu_solve_once((int)N, K, x);
    if (rc == 0) {
        memcpy(acc, x, (size_t)n * sizeof *acc);
        for (size_t i = 0; i < (size_t)m; i++) lambda[i] = -x[(size_t)n + i] + 0.0;
    }
    lg_free(K);
    lg_free(x);
    return rc == 0 ? 0 : rc > 0 ? 1 : rc == -2 ? -2 : -1;
}

/* ---- projection ------------------------------------------------------------------------ */

/* |r_i| relative to max(1, |G_i| |x|): the measure LG_CONS_SATISFIED_RTOL bounds. */
static double relative_residual(const lg_cons_eval *e, int i, double r, const double *x)
{
    int n = e->cons->n;
    double scale = fmax(1.0, norm2(e->G + (size_t)i * (size_t)n, n) * lg_newton_max_abs(x, n));
    return fabs(r) / scale;
}

typedef struct rows { /* a subset of the constraints: the holonomic ones, or all */
    int count;
    const int *index; /* NULL: 0 .. count-1 */
} rows;

static int row_at(const rows *r, int k) { return r->index ? r->index[k] : k; }

/* The worst relative residual of values[] over the rows, and which. */
static double worst_of(const lg_cons_eval *e, const rows *r, const double *values,
                       const double *x, int *which)
{
    double worst = -1;
    *which = -1;
    for (int k = 0; k < r->count; k++) {
        int i = row_at(r, k);
        double rel = relative_residual(e, i, values[i], x);
        if (rel > worst) {
            worst = rel;
            *which = i;
        }
    }
    return worst < 0 ? 0 : worst;
}

/* x -= G_r^T (G_r G_r^T)^-1 values_r: the least change that zeroes the
 * linearized residual of the rows.  Returns 0, 1 singular, -2 memory. */
static int least_change(const lg_cons_eval *e, const rows *r, const double *values, double *x)
{
    int n = e->cons->n, c = r->count;
    double *A = lg_malloc((size_t)c * (size_t)c * sizeof *A + sizeof *A);
    double *y = lg_malloc((size_t)c * sizeof *y + sizeof *y);
    int rc = A && y ? 0 : -2;
    for (int a = 0; rc == 0 && a < c; a++) {
        const double *ga = e->G + (size_t)row_at(r, a) * (size_t)n;
        y[a] = values[row_at(r, a)];
        for (int b = 0; b < c; b++) {
            const double *gb = e->G + (size_t)row_at(r, b) * (size_t)n;
            double s = 0;
            for (int k = 0; k < n; k++) s += ga[k] * gb[k];
            A[(size_t)a * (size_t)c + (size_t)b] = s;
        }
    }
    if (rc == 0) {
        int lu = lg_la_lu_solve_once(c, A, y);
        rc = lu == 0 ? 0 : lu == -2 ? -2 : 1;
    }
    for (int a = 0; rc == 0 && a < c; a++) {
        const double *ga = e->G + (size_t)row_at(r, a) * (size_t)n;
        for (int k = 0; k < n; k++) x[k] -= ga[k] * y[a];
    }
    lg_free(A);
    lg_free(y);
    return rc;
}

#define PROJECT_MAX_ITER 50

/* Gauss-Newton on the holonomic constraints: on to a residual 100 times
 * below the acceptance level, or until it stops decreasing. */
static lg_status project_positions(lg_cons_eval *e, double *q, const double *v, double t,
                                   lg_cons_projection *rep, lg_err *err)
{
    const lg_cons *c = e->cons;
    rows hr = {c->mh, c->holonomic};
    double last = INFINITY;
    for (int it = 0;; it++) {
        lg_status st = lg_cons_eval_at(e, q, v, t, err);
        if (st != LG_OK) return st;
        int which = -1;
        double worst = worst_of(e, &hr, e->c, q, &which);
        if (it == 0 && worst > LG_CONS_SATISFIED_RTOL) {
            rep->worst = which;
            rep->worst_residual = e->c[which];
        }
        if (it == 0 && worst <= LG_CONS_SATISFIED_RTOL) return LG_OK;
        bool good = worst <= LG_CONS_SATISFIED_RTOL;
        if (good && (worst <= 1e-2 * LG_CONS_SATISFIED_RTOL || worst >= 0.5 * last)) {
            rep->iterations = it;
            return LG_OK;
        }
        if (it == PROJECT_MAX_ITER)
            return lg_err_set(err, LG_ERR_NUMERIC,
                              "the projection onto the constraints did not converge in "
                              "%d iterations (relative residual %.3g)",
                              it, worst);
        int rc = least_change(e, &hr, e->c, q);
        if (rc == 1)
            return lg_err_set(err, LG_ERR_NUMERIC,
                              "the constraints' Jacobian became rank "
                              "deficient while projecting onto them");
        if (rc != 0) return lg_err_set(err, LG_ERR_NOMEM, "out of memory");
        rep->moved_q = true;
        last = worst;
    }
}

/* The velocity level is linear in v: one least change, then a check. */
static lg_status project_velocities(lg_cons_eval *e, const double *q, double *v, double t,
                                    lg_cons_projection *rep, lg_err *err)
{
    const lg_cons *c = e->cons;
    rows all = {c->m, NULL};
    for (int pass = 0; pass < 3; pass++) {
        lg_status st = lg_cons_eval_at(e, q, v, t, err);
        if (st != LG_OK) return st;
        int which = -1;
        double worst = worst_of(e, &all, e->w, v, &which);
        if (worst <= LG_CONS_SATISFIED_RTOL) return LG_OK;
        if (pass == 0 && rep->worst < 0) {
            rep->worst = which;
            rep->worst_residual = e->w[which];
        }
        int rc = least_change(e, &all, e->w, v);
        if (rc == 1)
            return lg_err_set(err, LG_ERR_NUMERIC,
                              "the constraints' Jacobian is rank deficient, so the "
                              "velocities cannot be projected onto them");
        if (rc != 0) return lg_err_set(err, LG_ERR_NOMEM, "out of memory");
        rep->moved_v = true;
    }
    return lg_err_set(err, LG_ERR_NUMERIC,
                      "the velocities could not be projected onto the constraints");
}

lg_status lg_cons_project(lg_cons_eval *e, double *q, double *v, double t,
                          lg_cons_projection *rep, lg_err *err)
{
    lg_cons_projection local;
    if (!rep) rep = &local;
    memset(rep, 0, sizeof *rep);
    rep->worst = -1;
    lg_status st = e->cons->mh > 0 ? project_positions(e, q, v, t, rep, err) : LG_OK;
    if (st == LG_OK) st = project_velocities(e, q, v, t, rep, err);
    return st;
}

/* ---- the parser's check ------------------------------------------------------------------
 */

/* "x = 0, y = 0.5" for the first few coordinates. */
static void describe_state(const lg_model *m, const double *q, char *buf, size_t len)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int k = 0; k < m->ncoords && k < 4 && used < len; k++)
        used += (size_t)snprintf(buf + used, len - used, "%s%s = %.6g", k ? ", " : "",
                                 m->coords[k].name, q[k]);
    if (m->ncoords > 4 && used < len) snprintf(buf + used, len - used, ", ...");
}

static void located(lg_diags *d, const lg_constraint *k, const char *msg)
{
    lg_diag_add(d, LG_DIAG_ERROR, k->loc.line, k->loc.col, k->span, "%s", msg);
}

static void rank_error(const lg_model *m, const lg_cons_eval *e, int i, const double *q,
                       lg_diags *d)
{
    char at[200], msg[600];
    int n = m->ncoords;
    describe_state(m, q, at, sizeof at);
    if (i >= n)
        snprintf(msg, sizeof msg,
                 "constraint %d is one too many: %d coordinate%s admit%s at "
                 "most %d independent constraint%s",
                 i + 1, n, n == 1 ? "" : "s", n == 1 ? "s" : "", n, n == 1 ? "" : "s");
    else if (!(norm2(e->G + (size_t)i * (size_t)n, n) > 0))
        snprintf(msg, sizeof msg,
                 "the Jacobian of constraint %d vanishes at the initial state "
                 "(%s), so its force of constraint is undetermined: give "
                 "init values on the constraint",
                 i + 1, at);
    else
        snprintf(msg, sizeof msg,
                 "constraint %d is redundant with, or contradicts, the "
                 "constraints before it at the initial state (%s): its "
                 "Jacobian row is a combination of theirs (G is rank "
                 "deficient)",
                 i + 1, at);
    located(d, &m->constraints[i], msg);
}

/* 0, or the error's count (1) */
static int check_at_initial_state(const lg_model *m, lg_cons_eval *e, lg_diags *d)
{
    int n = m->ncoords, mc = m->nconstraints;
    double *q = lg_malloc(2 * (size_t)n * sizeof *q);
    if (!q) return LG_DIAG_NOMEM;
    double *v = q + n;
    for (int k = 0; k < n; k++) {
        q[k] = m->coords[k].q0;
        v[k] = m->coords[k].v0;
    }
    char why[300], msg[600];
    lg_err err = LG_ERR_INIT;
    int errors = 0;
    if (lg_cons_eval_at(e, q, v, 0.0, &err) != LG_OK) {
        lg_err_copy(&err, why, sizeof why);
        snprintf(msg, sizeof msg,
                 "a constraint or its derivatives is not finite at the "
                 "initial state: %s",
                 why);
        located(d, &m->constraints[0], msg);
        errors = 1;
    }
    int dep = errors ? -1 : lg_cons_first_dependent(mc, n, e->G);
    if (dep == -2) errors = LG_DIAG_NOMEM;
    else if (dep >= 0) {
        rank_error(m, e, dep, q, d);
        errors = 1;
    }
    lg_cons_projection rep;
    lg_status st = errors ? LG_OK : lg_cons_project(e, q, v, 0.0, &rep, &err);
    if (st == LG_ERR_NOMEM) errors = LG_DIAG_NOMEM;
    else if (st != LG_OK) {
        lg_err_copy(&err, why, sizeof why);
        int i = rep.worst >= 0 ? rep.worst : 0;
        snprintf(msg, sizeof msg,
                 "the initial values violate constraint %d and cannot be "
                 "projected onto the constraints: %s",
                 i + 1, why);
        located(d, &m->constraints[i], msg);
        errors = 1;
    }
    lg_free(q);
    return errors;
}

int lg_cons_validate(const lg_model *m, lg_diags *d)
{
    if (m->nconstraints == 0) return 0;
    char why[300];
    lg_err err = LG_ERR_INIT;
    lg_cons *c = NULL;
    if (lg_cons_derive(m, &c, &err) != LG_OK) {
        d->nomem = true;
        return LG_DIAG_NOMEM;
    }
    lg_cons_eval *e = lg_cons_eval_new(m, c, &err);
    int errors;
    if (!e) {
        lg_err_copy(&err, why, sizeof why);
        located(d, &m->constraints[0], why);
        errors = 1;
    } else {
        errors = check_at_initial_state(m, e, d);
    }
    if (errors == LG_DIAG_NOMEM) d->nomem = true;
    lg_cons_eval_free(e);
    lg_cons_free(c);
    return errors;
}
