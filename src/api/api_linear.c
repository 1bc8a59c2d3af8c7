/* api_linear.c - lg_system_linearize (lagrange.h): the static equilibrium
 * and the matrices M, C, K about it, from linear.c, without the
 * eigenproblem. */
#include "api/api.h"
#include "base/alloc.h"
#include "mech/linear.h"

#include <string.h>

struct lg_linearization {
    lg_linear lin;
};

lg_linearize_opts lg_linearize_default_opts(void)
{
    lg_linear_opts d = lg_linear_default_opts();
    lg_linearize_opts o = {NULL, d.t0, d.max_iterations};
    return o;
}

/* Newton's starting point: the caller's, or the model's init values. */
static double *start_point(const lg_system *s, const lg_linearize_opts *o)
{
    const lg_model *m = s->model;
    double *q = lg_calloc((size_t)m->ncoords, sizeof *q);
    if (!q) return NULL;
    for (int k = 0; k < m->ncoords; k++) q[k] = o->about ? o->about[k] : m->coords[k].q0;
    return q;
}

lg_status lg_system_linearize(lg_system *s, const lg_linearize_opts *o, lg_linearization **out,
                              char **err)
{
    *out = NULL;
    lg_linearize_opts defaults = lg_linearize_default_opts();
    if (!o) o = &defaults;
    if (o->max_iterations < 0)
        return lg_api_fail(err, LG_ERR_USAGE, "error: max_iterations must be >= 0");
    lg_status st = lg_system_derive(s, err);
    if (st != LG_OK) return st;
    lg_linearization *l = lg_calloc(1, sizeof *l);
    double *q = start_point(s, o);
    if (!l || !q) {
        lg_free(l);
        lg_free(q);
        return lg_api_fail(err, LG_ERR_NOMEM, "out of memory");
    }
    lg_linear_opts lo = lg_linear_default_opts();
    lo.q_start = q;
    lo.t0 = o->t;
    lo.max_iterations = o->max_iterations;
    lg_err e = LG_ERR_INIT;
    if (lg_linear_about(s->model, s->eom, &lo, &l->lin, &e) != LG_OK) {
        st = lg_api_fail(err, LG_ERR_NUMERIC, "%s: error: %s", s->file, e.msg);
        lg_free(l);
        l = NULL;
    }
    lg_free(q);
    *out = l;
    return st;
}

void lg_linearization_free(lg_linearization *l)
{
    if (!l) return;
    lg_linear_free(&l->lin);
    lg_free(l);
}

int lg_linearization_ncoords(const lg_linearization *l) { return l->lin.n; }
const double *lg_linearization_equilibrium(const lg_linearization *l) { return l->lin.q0; }
int lg_linearization_iterations(const lg_linearization *l) { return l->lin.iterations; }
double lg_linearization_residual(const lg_linearization *l) { return l->lin.residual; }

const double *lg_linearization_matrix(const lg_linearization *l, lg_matrix_kind which)
{
    switch (which) {
    case LG_MATRIX_M: return l->lin.M;
    case LG_MATRIX_C: return l->lin.C;
    case LG_MATRIX_K: return l->lin.K;
    default: return NULL;
    }
}
