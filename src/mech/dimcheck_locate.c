/* dimcheck_locate.c - the units problems of lg_dimcheck_run, located in the
 * model text: FILE:LINE:COL: error: MESSAGE, the source line and a caret.
 *
 * A problem inside an expression (unlike terms of a sum, the sine of a
 * length, a dimensioned exponent, a point that is not a length) arises at a
 * node; the parser recorded where each sum, product, power and call was
 * first written (lg_model.ex_locs), so the caret goes under the odd term or
 * the call.  A whole T, V, D*t or Q_j q_j that is not energy belongs to no
 * one node: it is taken apart into its statements (lg_model.terms: each
 * kinetic, potential, dissipation and force line; and the particles,
 * gravity and loads), and each statement whose own contribution is not
 * energy gets the error.  What cannot be placed is still reported, without
 * a line.  Each place gets one error, however many problems lead there.
 */
#include "base/alloc.h"
#include "base/grow.h"
#include "mech/dimcheck.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct locator {
    const lg_model *m;
    const lg_dimcheck *d;
    lg_diags *diags;
    lg_dimcheck_ctx *ctx; /* dimensions with the inferred coordinates */
    lg_ex_loc *sorted;    /* m->ex_locs by node id */
    lg_loc *placed;       /* where errors went, so each place gets one */
    int nplaced;
    size_t capplaced;
    int errors;
    bool nomem;
} locator;

/* N/m rather than kg/s^2: the messages speak of stiffnesses and forces. */
static const char *fmt_dim(lg_dim d, char *buf, size_t n)
{
    lg_dim_format_mechanical(d, buf, n);
    return buf;
}

static int cmp_loc(const void *a, const void *b)
{
    lg_ex x = ((const lg_ex_loc *)a)->e, y = ((const lg_ex_loc *)b)->e;
    return (x > y) - (x < y);
}

static const lg_ex_loc *find_node(const locator *L, lg_ex e)
{
    if (e == LG_EX_NONE || !L->sorted) return NULL;
    lg_ex_loc key = {e, {0, 0}, 0};
    return bsearch(&key, L->sorted, L->m->nex_locs, sizeof key, cmp_loc);
}

static bool already_placed(const locator *L, lg_loc at)
{
    for (int i = 0; i < L->nplaced; i++)
        if (L->placed[i].line == at.line && L->placed[i].col == at.col) return true;
    return false;
}

/* One error at `at` (line 0: not located).  True when the place holds an
 * error now (also when it held one before). */
static bool error_at(locator *L, lg_loc at, int span, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
static bool error_at(locator *L, lg_loc at, int span, const char *fmt, ...)
{
    if (at.line > 0 && already_placed(L, at)) return true;
    char msg[640];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    lg_diag_add(L->diags, LG_DIAG_ERROR, at.line, at.col, span > 0 ? span : 1, "%s", msg);
    if (L->diags->nomem) L->nomem = true;
    L->errors++;
    if (at.line <= 0) return true;
    if (!lg_grow((void **)&L->placed, &L->capplaced, (size_t)L->nplaced + 1,
                 sizeof *L->placed)) {
        L->nomem = true;
        return true;
    }
    L->placed[L->nplaced++] = at;
    return true;
}

/* ---- the contributions of one statement ------------------------------------- */

/* The dimension of e, when known (problems inside or not). */
static bool dim_of(locator *L, lg_ex e, lg_dim *d)
{
    lg_dimcheck_found f = lg_dimcheck_dim_of(L->ctx, e, d, NULL);
    if (f == LG_DIMCHECK_FOUND_NOMEM) L->nomem = true;
    return f == LG_DIMCHECK_FOUND_DIM;
}

/* A vector's dimension: its first known nonzero component's. */
static bool vec_dim(locator *L, const lg_vec *v, lg_dim *d)
{
    for (int i = 0; i < v->dim && i < 3; i++)
        if (v->c[i] != LG_EX_NONE && dim_of(L, v->c[i], d)) return true;
    return false;
}

static bool is_energy(lg_dim d) { return lg_dim_equal(d, lg_dim_energy()); }

static const char *term_what(lg_term_kind k)
{
    switch (k) {
    case LG_TERM_KINETIC: return "this kinetic energy";
    case LG_TERM_POTENTIAL: return "this potential energy";
    case LG_TERM_DISSIPATION: return "this dissipation function";
    case LG_TERM_FORCE: return "this generalized force";
    }
    return "this";
}

/* Statement t's contribution, times its factor (t for D, q for Q_j), is not
 * energy: an error at it.  True when it got one. */
static bool check_term(locator *L, const lg_term *t)
{
    lg_dim d, f = lg_dim_none();
    char d1[48], d2[48], d3[48], d4[48];
    if ((lg_ex_flags(L->m->ar, t->e) & ~(unsigned)LG_DEP_TIME) == 0) return false;
    if (!dim_of(L, t->e, &d)) return false;
    if (t->kind == LG_TERM_DISSIPATION) f = lg_dim_base(LG_DIM_TIME);
    if (t->kind == LG_TERM_FORCE) {
        const lg_dimcheck_coord *c = &L->d->coords[t->coord];
        if (c->source == LG_DIMCHECK_NO_UNIT) return false;
        f = c->dim;
    }
    lg_dim w = lg_dim_mul(d, f);
    if (is_energy(w)) return false;
    if (t->kind == LG_TERM_FORCE) {
        const lg_coord *q = &L->m->coords[t->coord];
        const char *unit = L->d->coords[t->coord].source == LG_DIMCHECK_GIVEN && q->unit
                               ? q->unit
                               : fmt_dim(f, d3, sizeof d3);
        lg_dim_format_mechanical(d, d1, sizeof d1);
        lg_dim_format_mechanical(lg_dim_div(lg_dim_energy(), f), d4, sizeof d4);
        return error_at(
            L, t->loc, t->span,
            "this generalized force on %s has dimension %s, so Q[%s]*%s is %s, not work "
            "(with %s in %s, a force on it must be %s)",
            q->name, d1, q->name, q->name, fmt_dim(w, d2, sizeof d2), q->name, unit, d4);
    }
    if (t->kind == LG_TERM_DISSIPATION)
        return error_at(L, t->loc, t->span,
                        "this dissipation function has dimension %s, so D*t is %s, not energy "
                        "(D is a power: W)",
                        fmt_dim(d, d1, sizeof d1), fmt_dim(w, d2, sizeof d2));
    return error_at(L, t->loc, t->span, "%s has dimension %s, not energy (J)",
                    term_what(t->kind), fmt_dim(d, d1, sizeof d1));
}

/* The statements of one kind (and coordinate), each checked. */
static bool check_terms(locator *L, lg_term_kind kind, int coord)
{
    bool any = false;
    for (int i = 0; i < L->m->nterms && !L->nomem; i++) {
        const lg_term *t = &L->m->terms[i];
        if (t->kind != kind || (kind == LG_TERM_FORCE && t->coord != coord)) continue;
        any |= check_term(L, t);
    }
    return any;
}

static const lg_point *point_of(const locator *L, int k)
{
    return k >= 0 && k < L->m->npoints ? &L->m->points[k] : NULL;
}

/* 1/2 m |r'|^2 of each particle. */
static bool check_particles(locator *L)
{
    bool any = false;
    char d1[48], d2[48], d3[48];
    for (int i = 0; i < L->m->nmasses && !L->nomem; i++) {
        const lg_mass *ms = &L->m->masses[i];
        const lg_point *p = point_of(L, ms->point);
        lg_dim dm, dr;
        if (!p || !dim_of(L, ms->m, &dm) || !vec_dim(L, &p->r, &dr)) continue;
        lg_dim e = lg_dim_mul(dm, lg_dim_pow(lg_dim_div(dr, lg_dim_base(LG_DIM_TIME)), 2, 1));
        if (is_energy(e)) continue;
        any |= error_at(
            L, ms->loc, 4,
            "the kinetic energy 1/2 m |v|^2 of this mass has dimension %s, not energy "
            "(the mass is %s, the point '%s' %s)",
            fmt_dim(e, d1, sizeof d1), fmt_dim(dm, d2, sizeof d2), p->name,
            fmt_dim(dr, d3, sizeof d3));
    }
    return any;
}

/* A body's 1/2 m |v|^2 (as a particle's) and 1/2 w . I w: with angles
 * without dimension, each inertia component is a mass times a length
 * squared. */
static bool check_bodies(locator *L)
{
    bool any = false;
    char d1[48], d2[48], d3[48];
    lg_dim want =
        lg_dim_mul(lg_dim_base(LG_DIM_MASS), lg_dim_pow(lg_dim_base(LG_DIM_LENGTH), 2, 1));
    for (int i = 0; i < L->m->nbodies && !L->nomem; i++) {
        const lg_body *b = &L->m->bodies[i];
        const lg_point *p = point_of(L, b->point);
        lg_dim dm, dr, di;
        if (p && dim_of(L, b->m, &dm) && vec_dim(L, &p->r, &dr)) {
            lg_dim e =
                lg_dim_mul(dm, lg_dim_pow(lg_dim_div(dr, lg_dim_base(LG_DIM_TIME)), 2, 1));
            if (!is_energy(e))
                any |=
                    error_at(L, b->mass_loc, b->mass_span,
                             "the kinetic energy 1/2 m |v|^2 of body '%s' has dimension %s, "
                             "not energy (its mass is %s, its point '%s' %s)",
                             b->name, fmt_dim(e, d1, sizeof d1), fmt_dim(dm, d2, sizeof d2),
                             p->name, fmt_dim(dr, d3, sizeof d3));
        }
        for (int k = 0; k < 6; k++) {
            if (lg_ex_is_zero(L->m->ar, b->inertia[k]) || !dim_of(L, b->inertia[k], &di) ||
                lg_dim_equal(di, want))
                continue;
            any |= error_at(L, b->inertia_loc, b->inertia_span,
                            "the inertia of body '%s' has dimension %s, not mass times length "
                            "squared (kg*m^2)",
                            b->name, fmt_dim(di, d1, sizeof d1));
            break;
        }
    }
    return any;
}

/* tau . delta(theta) of each torque: with angles without dimension, a
 * torque is an energy (N*m). */
static bool check_torques(locator *L)
{
    bool any = false;
    char d1[48];
    for (int i = 0; i < L->m->ntorques && !L->nomem; i++) {
        const lg_torque *tq = &L->m->torques[i];
        lg_dim dt;
        lg_vec tau = tq->tau;
        if (tau.dim == 2) tau = (lg_vec){3, {LG_EX_NONE, LG_EX_NONE, tq->tau.c[2]}};
        if (!vec_dim(L, &tau, &dt) || is_energy(dt)) continue;
        any |= error_at(L, tq->loc, 6,
                        "this torque has dimension %s, not a force times a length (N*m)",
                        fmt_dim(dt, d1, sizeof d1));
    }
    return any;
}

/* The potential -m g . r of one mass at point k; true when it is not energy
 * (reported at gravity, naming the mass's line). */
static bool weight_not_energy(locator *L, lg_dim dg, lg_ex mass, int k, lg_loc from)
{
    char d1[48], d2[48], d3[48];
    const lg_point *p = point_of(L, k);
    lg_dim dm, dr;
    if (!p || !dim_of(L, mass, &dm) || !vec_dim(L, &p->r, &dr)) return false;
    lg_dim e = lg_dim_mul(lg_dim_mul(dm, dg), dr);
    if (is_energy(e)) return false;
    return error_at(L, L->m->gravity_loc, 1,
                    "the potential m g.r of the mass at '%s' (line %d) has dimension %s, not "
                    "energy (gravity is %s, the mass %s)",
                    p->name, from.line, fmt_dim(e, d1, sizeof d1), fmt_dim(dg, d2, sizeof d2),
                    fmt_dim(dm, d3, sizeof d3));
}

/* -m g . r of each particle and each body. */
static bool check_gravity(locator *L)
{
    bool any = false;
    lg_dim dg;
    if (!L->m->has_gravity || !vec_dim(L, &L->m->gravity, &dg)) return false;
    for (int i = 0; i < L->m->nmasses && !L->nomem; i++) {
        const lg_mass *ms = &L->m->masses[i];
        any |= weight_not_energy(L, dg, ms->m, ms->point, ms->loc);
    }
    for (int i = 0; i < L->m->nbodies && !L->nomem; i++) {
        const lg_body *b = &L->m->bodies[i];
        any |= weight_not_energy(L, dg, b->m, b->point, b->loc);
    }
    return any;
}

/* F . r of each load: the work of F over the point's motion. */
static bool check_loads(locator *L)
{
    bool any = false;
    char d1[48], d2[48], d3[48];
    for (int i = 0; i < L->m->nloads && !L->nomem; i++) {
        const lg_load *ld = &L->m->loads[i];
        const lg_point *p = point_of(L, ld->point);
        lg_dim df, dr;
        if (!p || !vec_dim(L, &ld->F, &df) || !vec_dim(L, &p->r, &dr)) continue;
        lg_dim e = lg_dim_mul(df, dr);
        if (is_energy(e)) continue;
        any |= error_at(
            L, ld->loc, 4,
            "the work F.dr of this load has dimension %s, not energy (the load is %s, "
            "the point '%s' %s)",
            fmt_dim(e, d1, sizeof d1), fmt_dim(df, d2, sizeof d2), p->name,
            fmt_dim(dr, d3, sizeof d3));
    }
    return any;
}

/* The statements that make up the root of problem p, checked one by one:
 * every check runs (each reports what it finds), so no short circuit. */
static bool attribute(locator *L, const lg_dimcheck_problem *p)
{
    bool found[4] = {false, false, false, false};
    switch (p->root) {
    case LG_DIMCHECK_IN_T:
        found[0] = check_terms(L, LG_TERM_KINETIC, -1);
        found[1] = check_particles(L);
        found[2] = check_bodies(L);
        break;
    case LG_DIMCHECK_IN_V:
        found[0] = check_terms(L, LG_TERM_POTENTIAL, -1);
        found[1] = check_gravity(L);
        break;
    case LG_DIMCHECK_IN_D: found[0] = check_terms(L, LG_TERM_DISSIPATION, -1); break;
    case LG_DIMCHECK_IN_Q:
        found[0] = check_terms(L, LG_TERM_FORCE, p->index);
        found[1] = check_loads(L);
        found[2] = check_terms(L, LG_TERM_DISSIPATION, -1);
        found[3] = check_torques(L);
        break;
    default: break;
    }
    return found[0] || found[1] || found[2] || found[3];
}

/* ---- where a root begins, when nothing more precise is known ----------------- */

static bool first_term(const locator *L, lg_term_kind kind, int coord, lg_loc *at, int *span)
{
    for (int i = 0; i < L->m->nterms; i++) {
        const lg_term *t = &L->m->terms[i];
        if (t->kind != kind || (kind == LG_TERM_FORCE && t->coord != coord)) continue;
        *at = t->loc;
        *span = t->span;
        return true;
    }
    return false;
}

/* A root's first statement; for T and V without kinetic or potential lines
 * the first particle or gravity, for Q_j without force lines the first load
 * (that is what made them). */
static bool root_place(const locator *L, const lg_dimcheck_problem *p, lg_loc *at, int *span)
{
    const lg_model *m = L->m;
    int k = p->index;
    *span = 1;
    switch (p->root) {
    case LG_DIMCHECK_IN_T:
        if (first_term(L, LG_TERM_KINETIC, -1, at, span)) return true;
        if (m->nmasses == 0) return false;
        *at = m->masses[0].loc;
        *span = 4;
        return true;
    case LG_DIMCHECK_IN_V:
        if (first_term(L, LG_TERM_POTENTIAL, -1, at, span)) return true;
        *at = m->gravity_loc;
        return m->has_gravity && at->line > 0;
    case LG_DIMCHECK_IN_D: return first_term(L, LG_TERM_DISSIPATION, -1, at, span);
    case LG_DIMCHECK_IN_Q:
        if (first_term(L, LG_TERM_FORCE, k, at, span)) return true;
        if (m->nloads == 0) return false;
        *at = m->loads[0].loc;
        *span = 4;
        return true;
    case LG_DIMCHECK_IN_POINT:
        if (k < 0 || k >= m->npoints) return false;
        *at = m->points[k].loc;
        *span = (int)strlen(m->points[k].name);
        return true;
    case LG_DIMCHECK_IN_LOAD:
        if (k < 0 || k >= m->nloads) return false;
        *at = m->loads[k].loc;
        return true;
    case LG_DIMCHECK_IN_GRAVITY: *at = m->gravity_loc; return at->line > 0;
    case LG_DIMCHECK_IN_PARAM:
        if (k < 0 || k >= m->nparams) return false;
        *at = m->params[k].loc;
        *span = (int)strlen(m->params[k].name);
        return true;
    case LG_DIMCHECK_IN_COORD:
        if (k < 0 || k >= m->ncoords) return false;
        *at = m->coords[k].loc;
        *span = (int)strlen(m->coords[k].name);
        return true;
    case LG_DIMCHECK_IN_CONSTRAINT:
        if (k < 0 || k >= m->nconstraints) return false;
        *at = m->constraints[k].loc;
        *span = m->constraints[k].span;
        return true;
    case LG_DIMCHECK_IN_MODEL: return false;
    }
    return false;
}

static bool on_line(const locator *L, int line)
{
    for (int i = 0; i < L->nplaced; i++)
        if (L->placed[i].line == line) return true;
    return false;
}

/* Places p at its node or statements; false when neither is known (the
 * second pass, place_at_root, then takes it). */
static bool locate_problem(locator *L, const lg_dimcheck_problem *p)
{
    /* A problem inside an expression names the expression; one of a point,
     * a load or a param needs the root's name ("point p2: ..."). */
    bool inside = p->kind == LG_DIMCHECK_SUM || p->kind == LG_DIMCHECK_FN_ARG ||
                  p->kind == LG_DIMCHECK_ATAN2 || p->kind == LG_DIMCHECK_EXPONENT;
    const char *detail = p->text;
    if (inside && p->detail >= 0 && (size_t)p->detail < sizeof p->text) detail += p->detail;
    if (p->kind == LG_DIMCHECK_NOT_ENERGY && attribute(L, p)) return true;
    const lg_ex_loc *at = find_node(L, p->focus);
    if (!at) at = find_node(L, p->where);
    if (at) return error_at(L, at->loc, at->span, "%s", detail);
    return p->kind != LG_DIMCHECK_NOT_ENERGY && attribute(L, p);
}

static void place_at_root(locator *L, const lg_dimcheck_problem *p)
{
    lg_loc where;
    int span;
    /* the root's first statement, unless that line has an error already
     * (the likely cause: a load's own mismatch, say) */
    if (root_place(L, p, &where, &span)) {
        if (!on_line(L, where.line)) error_at(L, where, span, "%s", p->text);
    } else {
        error_at(L, (lg_loc){0, 0}, 1, "units: %s", p->text);
    }
}

/* ---- warnings: what a missing unit left unchecked ------------------------------ */

static void warn(locator *L, lg_loc at, int span, const char *fmt, const char *name)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 0)))
#endif
    ;
static void warn(locator *L, lg_loc at, int span, const char *fmt, const char *name)
{
    lg_diag_add(L->diags, LG_DIAG_WARNING, at.line, at.col, span > 0 ? span : 1, fmt, name);
    if (L->diags->nomem) L->nomem = true;
}

static void warn_missing(locator *L)
{
    const lg_model *m = L->m;
    if (!L->d->any_units) return;
    for (int j = 0; j < m->ncoords; j++)
        if (L->d->coords[j].source == LG_DIMCHECK_NO_UNIT)
            warn(L, m->coords[j].loc, (int)strlen(m->coords[j].name),
                 "coordinate '%s' has no unit, and T and V do not determine one: the checks "
                 "that need it are skipped",
                 m->coords[j].name);
    for (int i = 0; i < L->d->nmissing; i++) {
        lg_ex s = L->d->missing[i];
        if (lg_sym_kind_of(m->ar, s) != LG_SYM_PARAM) continue;
        int k = lg_model_find_param(m, lg_sym_name(m->ar, s));
        if (k < 0) continue;
        warn(L, m->params[k].loc, (int)strlen(m->params[k].name),
             "param '%s' has no unit: the terms it is in are not checked", m->params[k].name);
    }
}

/* Before: located first, by line and column; the unlocated last. */
static bool before(const lg_diag *a, const lg_diag *b)
{
    if ((a->line > 0) != (b->line > 0)) return a->line > 0;
    return a->line < b->line || (a->line == b->line && a->col < b->col);
}

/* The diagnostics from index `from` on, in the order of the text (stable:
 * an insertion sort, as they come mostly in order). */
static void sort_diags(lg_diags *d, int from)
{
    for (int i = from + 1; i < d->count; i++) {
        lg_diag g = d->items[i];
        int k = i;
        for (; k > from && before(&g, &d->items[k - 1]); k--) d->items[k] = d->items[k - 1];
        d->items[k] = g;
    }
}

lg_status lg_dimcheck_locate(const lg_model *m, const lg_dimcheck *d, lg_diags *diags,
                             int *nerrors, lg_err *err)
{
    int first = diags->count;
    *nerrors = 0;
    if (!d->any_units) return LG_OK; /* nothing was checked: "units: none given" */
    locator L = {m, d, diags, NULL, NULL, NULL, 0, 0, 0, false};
    L.ctx = lg_dimcheck_ctx_new(m, err);
    if (!L.ctx) return LG_ERR_NOMEM;
    lg_dimcheck_ctx_set_coords(L.ctx, d->coords);
    if (m->nex_locs > 0) {
        L.sorted = lg_malloc(m->nex_locs * sizeof *L.sorted);
        if (L.sorted) {
            memcpy(L.sorted, m->ex_locs, m->nex_locs * sizeof *L.sorted);
            qsort(L.sorted, m->nex_locs, sizeof *L.sorted, cmp_loc);
        } else {
            L.nomem = true;
        }
    }
    bool *rest = lg_calloc((size_t)(d->nlist ? d->nlist : 1), sizeof *rest);
    if (!rest) L.nomem = true;
    for (int i = 0; i < d->nlist && !L.nomem; i++) rest[i] = !locate_problem(&L, &d->list[i]);
    for (int i = 0; i < d->nlist && !L.nomem; i++)
        if (rest[i]) place_at_root(&L, &d->list[i]);
    lg_free(rest);
    if (!L.nomem) warn_missing(&L);
    sort_diags(diags, first);
    lg_free(L.sorted);
    lg_free(L.placed);
    lg_dimcheck_ctx_free(L.ctx);
    if (L.nomem)
        return lg_err_set(err, LG_ERR_NOMEM, "locating the units problems: out of memory");
    *nerrors = L.errors;
    return LG_OK;
}
