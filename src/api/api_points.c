/* api_points.c - the model's points as numbers: their names, the
 * dimension of the model, and a compiled evaluator of their positions at
 * a state (what a drawing of the mechanism needs: `lagrange report`'s
 * animation and mode shapes).  Built as the outputs' evaluator is
 * (api_modes.c): one program (mech/program.h) of 3 expressions per point.
 */
#include "api/api.h"
#include "base/alloc.h"
#include "mech/program.h"

#include <math.h>

struct lg_points {
    const lg_system *sys;
    lg_prog *prog; /* NULL when the model has no point */
};

int lg_system_npoints(const lg_system *s) { return s->model->npoints; }
const char *lg_system_point_name(const lg_system *s, int k)
{
    return s->model->points[k].name;
}

int lg_system_dimension(const lg_system *s)
{
    const lg_model *m = s->model;
    for (int k = 0; k < m->npoints; k++)
        if (m->points[k].r.dim == 3) return 3;
    return 2;
}

lg_status lg_points_new(lg_system *s, lg_points **out, char **err)
{
    lg_model *m = s->model;
    *out = NULL;
    size_t nout = 3 * (size_t)m->npoints;
    lg_points *p = lg_calloc(1, sizeof *p);
    lg_ex *es = lg_malloc((nout ? nout : 1) * sizeof *es);
    if (!p || !es) {
        lg_free(p);
        lg_free(es);
        return lg_api_fail(err, LG_ERR_NOMEM, "out of memory");
    }
    p->sys = s;
    lg_ex zero = lg_ex_num(m->ar, 0);
    for (int k = 0; k < m->npoints; k++)
        for (int c = 0; c < 3; c++) {
            lg_ex e = m->points[k].r.c[c];
            es[3 * k + c] = (c < m->points[k].r.dim && e != LG_EX_NONE) ? e : zero;
        }
    char msg[256];
    lg_err pe = LG_ERR_INIT;
    if (nout > 0) p->prog = lg_prog_new(m, nout, es, &pe);
    lg_err_copy(&pe, msg, sizeof msg);
    lg_free(es);
    if (nout > 0 && !p->prog) {
        lg_free(p);
        return lg_api_fail(err, LG_ERR_NOMEM, "%s: error: compiling the points: %s", s->file,
                           msg);
    }
    *out = p;
    return LG_OK;
}

lg_status lg_points_eval(lg_points *p, lg_state st, double *xyz, char **err)
{
    const lg_model *m = p->sys->model;
    if (!p->prog) return LG_OK;
    lg_prog_eval(p->prog, st.q, st.v, st.t, xyz);
    for (int k = 0; k < 3 * m->npoints; k++)
        if (!isfinite(xyz[k]))
            return lg_api_fail(err, LG_ERR_NUMERIC,
                               "error: the point '%s' is not finite at t = %g",
                               m->points[k / 3].name, st.t);
    return LG_OK;
}

void lg_points_free(lg_points *p)
{
    if (!p) return;
    lg_prog_free(p->prog);
    lg_free(p);
}
