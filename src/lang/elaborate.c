/* elaborate.c - the model assembled from what the statements recorded
 * (elaborate.h): the energies' and forces' lines, the beams' and torsion
 * fields' energies and loads, the coordinates' final order, the sums, the
 * air's terms and the constraints' check.
 */
#include "lang/elaborate.h"
#include "base/alloc.h"
#include "base/grow.h"
#include "mech/constraint.h"
#include "model/beam.h"

#include <limits.h>
#include <stdarg.h>
#include <stdint.h>
#include <string.h>

void lg_elab_init(lg_elab *el, lg_model *m, lg_diags *diags)
{
    memset(el, 0, sizeof *el);
    el->m = m;
    el->ar = m->ar;
    el->diags = diags;
}

void lg_elab_free(lg_elab *el)
{
    lg_free(el->T.v);
    lg_free(el->V.v);
    lg_free(el->D.v);
    lg_free(el->forces);
}

/* ---- errors --------------------------------------------------------------- */

bool lg_elab_out_of_memory(lg_elab *el)
{
    el->nomem = true;
    return false;
}

/* An error at `at`; false, so `return error(...)`. */
static bool error(lg_elab *el, lg_elab_at at, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static bool error(lg_elab *el, lg_elab_at at, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    lg_diag_addv(el->diags, LG_DIAG_ERROR, at.line, at.col, at.len, fmt, ap);
    va_end(ap);
    if (el->diags->nomem) el->nomem = true;
    return false;
}

bool lg_elab_ex_failure(lg_elab *el, const lg_elab_at *at)
{
    lg_ex_status s = lg_ex_error(el->ar);
    lg_ex_clear_error(el->ar);
    if (s == LG_EX_ENOMEM || s == LG_EX_OK) return lg_elab_out_of_memory(el);
    if (s == LG_EX_ETOOBIG) el->fatal = true;
    if (!at) return false;
    switch (s) {
    case LG_EX_EDIV0: return error(el, *at, "division by zero");
    case LG_EX_EDOMAIN:
        return error(el, *at, "the value is not a finite real number (%s)",
                     lg_ex_status_message(s));
    case LG_EX_EVEL:
        return error(el, *at,
                     "der() of an expression that depends on a velocity would "
                     "need accelerations, which a model cannot use");
    case LG_EX_ETOOBIG:
        return error(el, *at, "the expressions grew too large (%s)", lg_ex_status_message(s));
    case LG_EX_ENOMEM:
    case LG_EX_OK: break;
    }
    return false;
}

bool lg_elab_built(lg_elab *el, lg_ex e, lg_elab_at at)
{
    return e != LG_EX_NONE || lg_elab_ex_failure(el, &at);
}

static bool push(lg_elab *el, lg_elab_terms *l, lg_ex e)
{
    if (!lg_grow((void **)&l->v, &l->cap, l->n + 1, sizeof *l->v))
        return lg_elab_out_of_memory(el);
    l->v[l->n++] = e;
    return true;
}

/* ---- the lines of T, V, D and Q ----------------------------------------------- */

bool lg_elab_term(lg_elab *el, lg_term_kind kind, int coord, lg_ex e, lg_elab_at at)
{
    lg_model *m = el->m;
    if (!lg_elab_grow_one((void **)&m->terms, &el->capterms, m->nterms, sizeof *m->terms))
        return lg_elab_out_of_memory(el);
    m->terms[m->nterms++] = (lg_term){kind, coord, e, {at.line, at.col}, at.len};
    return true;
}

static lg_elab_terms *energy_lines(lg_elab *el, lg_term_kind kind)
{
    return kind == LG_TERM_KINETIC ? &el->T : kind == LG_TERM_POTENTIAL ? &el->V : &el->D;
}

bool lg_elab_energy(lg_elab *el, lg_term_kind kind, lg_ex e, lg_elab_at at)
{
    return push(el, energy_lines(el, kind), e) && lg_elab_term(el, kind, -1, e, at);
}

bool lg_elab_force(lg_elab *el, int coord, lg_ex e, lg_elab_at at)
{
    if (!lg_grow((void **)&el->forces, &el->capforces, el->nforces + 1, sizeof *el->forces))
        return lg_elab_out_of_memory(el);
    el->forces[el->nforces++] = (lg_elab_force_line){coord, e};
    return lg_elab_term(el, LG_TERM_FORCE, coord, e, at);
}

/* ---- beams and torsion fields ------------------------------------------------ */

lg_ex lg_elab_beam_x(lg_arena *ar) { return lg_sym(ar, "x@beam", LG_SYM_OTHER, 0); }

bool lg_elab_beam_failure(lg_elab *el, lg_elab_at at, const char *name, const lg_err *e)
{
    if (lg_ex_error(el->ar) != LG_EX_OK) return lg_elab_built(el, LG_EX_NONE, at);
    if (e->code == LG_ERR_NOMEM) return lg_elab_out_of_memory(el);
    return error(el, at, "beam '%s': %s", name, e->msg);
}

/* Pushes 1/2 sum_mn A_mn u_m u_n (the upper triangle, doubled off the
 * diagonal) onto T or V (kind). */
static bool quadratic_form(lg_elab *el, const lg_ex *A, int N, const lg_ex *u,
                           lg_term_kind kind, lg_elab_at at)
{
    lg_arena *a = el->ar;
    lg_ex half = lg_ex_rat(a, 1, 2);
    for (int m = 0; m < N; m++)
        for (int n = m; n < N; n++) {
            lg_ex c = A[m * N + n];
            if (lg_ex_is_zero(el->ar, c)) continue;
            lg_ex term =
                lg_ex_product(a, 3, (lg_ex[]){m == n ? lg_ex_mul(a, half, c) : c, u[m], u[n]});
            if (!lg_elab_built(el, term, at) || !lg_elab_energy(el, kind, term, at))
                return false;
        }
    return true;
}

bool lg_elab_beam_energies(lg_elab *el, const lg_beam *b, lg_elab_at at)
{
    lg_model *m = el->m;
    size_t N = (size_t)b->nmodes;
    lg_ex *M = lg_malloc(2 * N * N * sizeof *M), *u = lg_malloc(2 * N * sizeof *u);
    if (!M || !u) {
        lg_free(M);
        lg_free(u);
        return lg_elab_out_of_memory(el);
    }
    lg_ex *K = M + N * N, x = lg_elab_beam_x(el->ar);
    for (size_t n = 0; n < N; n++) {
        u[n] = m->coords[b->first_coord + (int)n].v;
        u[N + n] = m->coords[b->first_coord + (int)n].q;
    }
    lg_err err = LG_ERR_INIT;
    bool ok = true;
    if (lg_beam_matrix(el->ar, b->basis, 0, b->length, b->mass, x, M, &err) != LG_OK ||
        lg_beam_matrix(el->ar, b->basis, 2, b->length, b->EI, x, K, &err) != LG_OK)
        ok = lg_elab_beam_failure(el, at, b->name, &err);
    ok = ok && quadratic_form(el, M, b->nmodes, u, LG_TERM_KINETIC, at) &&
         quadratic_form(el, K, b->nmodes, u + N, LG_TERM_POTENTIAL, at);
    if (m->kinetic_loc.line == 0) m->kinetic_loc = b->loc;
    if (m->potential_loc.line == 0) m->potential_loc = b->loc;
    lg_free(M);
    lg_free(u);
    return ok;
}

bool lg_elab_beam_load(lg_elab *el, const lg_beam *b, lg_ex load, lg_elab_at at)
{
    size_t N = (size_t)b->nmodes;
    if (!lg_grow((void **)&el->forces, &el->capforces, el->nforces + N, sizeof *el->forces))
        return lg_elab_out_of_memory(el);
    lg_ex *Q = lg_malloc(N * sizeof *Q);
    if (!Q) return lg_elab_out_of_memory(el);
    lg_err err = LG_ERR_INIT;
    bool ok = true;
    if (lg_beam_load(el->ar, b->basis, b->length, load, lg_elab_beam_x(el->ar), Q, &err) !=
        LG_OK)
        ok = lg_elab_beam_failure(el, at, b->name, &err);
    for (size_t n = 0; ok && n < N; n++)
        if (!lg_ex_is_zero(el->ar, Q[n]))
            ok = lg_elab_force(el, b->first_coord + (int)n, Q[n], at);
    lg_free(Q);
    return ok;
}

/* T += sum_mn A_mn u_m v_n for an nr x nc matrix A. */
static bool bilinear_form(lg_elab *el, const lg_ex *A, int nr, int nc, const lg_ex *u,
                          const lg_ex *v, lg_elab_at at)
{
    for (int m = 0; m < nr; m++)
        for (int n = 0; n < nc; n++) {
            if (lg_ex_is_zero(el->ar, A[m * nc + n])) continue;
            lg_ex term = lg_ex_product(el->ar, 3, (lg_ex[]){A[m * nc + n], u[m], v[n]});
            if (!lg_elab_built(el, term, at) || !push(el, &el->T, term)) return false;
        }
    return true;
}

/* The torsion field's T and V (lifting.c makes the matrices). */
bool lg_elab_torsion_energies(lg_elab *el, const lg_lifting_torsion *t, lg_elab_at at)
{
    const lg_model *m = el->m;
    const lg_beam *b = &m->beams[t->beam];
    size_t nb = (size_t)b->nmodes, nt = (size_t)t->nmodes;
    lg_ex *C = lg_malloc((nb * nt + 2 * nt * nt) * sizeof *C);
    lg_ex *u = lg_malloc((nb + 2 * nt) * sizeof *u);
    if (!C || !u) {
        lg_free(C);
        lg_free(u);
        return lg_elab_out_of_memory(el);
    }
    lg_ex *J = C + nb * nt, *G = J + nt * nt, *wv = u, *tv = u + nb, *tq = u + nb + nt;
    for (size_t n = 0; n < nb; n++) wv[n] = m->coords[b->first_coord + (int)n].v;
    for (size_t n = 0; n < nt; n++) {
        tv[n] = m->coords[t->first_coord + (int)n].v;
        tq[n] = m->coords[t->first_coord + (int)n].q;
    }
    lg_err err = LG_ERR_INIT;
    bool ok = lg_lifting_torsion_matrices(el->ar, b, t, lg_elab_beam_x(el->ar), C, J, G,
                                          &err) == LG_OK;
    if (!ok) ok = lg_elab_beam_failure(el, at, b->name, &err);
    ok = ok && bilinear_form(el, C, (int)nb, (int)nt, wv, tv, at) &&
         quadratic_form(el, J, (int)nt, tv, LG_TERM_KINETIC, at) &&
         quadratic_form(el, G, (int)nt, tq, LG_TERM_POTENTIAL, at);
    lg_free(C);
    lg_free(u);
    return ok;
}

/* ---- the model, once it is read ---------------------------------------------- */

/* The torsion coordinates follow the beams' (called by beam_coords_last
 * with the renumbering being built); their records are renumbered too. */
static int torsion_coords_last(lg_elab *el, int *to, int next)
{
    lg_lifting *L = el->m->lifting;
    for (int i = 0; L && i < L->ntorsions; i++) {
        lg_lifting_torsion *t = &L->torsions[i];
        for (int j = 0; j < t->nmodes; j++) to[t->first_coord + j] = next++;
        t->first_coord = to[t->first_coord];
    }
    return next;
}

/* The beams' coordinates come after every `coord`, in the order of the beam
 * statements, wherever those stood: the coordinates are renumbered, and
 * with them the inits, the force lines and the beams' first coordinates.
 * (A coordinate symbol keeps the index it was made with; nothing reads
 * it: the model's order is coords[].) */
static bool beam_coords_last(lg_elab *el)
{
    lg_model *m = el->m;
    if (m->nbeams == 0) return true;
    size_t n = (size_t)m->ncoords;
    int *to = lg_malloc(n * sizeof *to);
    lg_coord *c = lg_malloc(n * sizeof *c);
    if (!to || !c) {
        lg_free(to);
        lg_free(c);
        return lg_elab_out_of_memory(el);
    }
    int next = 0;
    for (int k = 0; k < m->ncoords; k++)
        if (m->coords[k].beam < 0) to[k] = next++;
    for (int b = 0; b < m->nbeams; b++)
        for (int j = 0; j < m->beams[b].nmodes; j++) to[m->beams[b].first_coord + j] = next++;
    next = torsion_coords_last(el, to, next);
    for (int k = 0; k < m->ncoords; k++) c[to[k]] = m->coords[k];
    memcpy(m->coords, c, n * sizeof *c);
    for (int b = 0; b < m->nbeams; b++) m->beams[b].first_coord = to[m->beams[b].first_coord];
    for (int i = 0; i < m->ninits; i++) m->inits[i].coord = to[m->inits[i].coord];
    for (size_t i = 0; i < el->nforces; i++) el->forces[i].coord = to[el->forces[i].coord];
    for (int i = 0; i < m->nterms; i++)
        if (m->terms[i].kind == LG_TERM_FORCE) m->terms[i].coord = to[m->terms[i].coord];
    lg_free(to);
    lg_free(c);
    return true;
}

/* Q_k = the sum of the force lines on coordinate k, grouped by a counting sort. */
static bool build_forces(lg_elab *el, lg_elab_at end)
{
    lg_model *m = el->m;
    size_t n = (size_t)m->ncoords;
    m->Q = lg_calloc(n, sizeof *m->Q);
    size_t *start = lg_calloc(n + 1, sizeof *start);
    lg_ex *sorted = lg_malloc((el->nforces ? el->nforces : 1) * sizeof *sorted);
    bool ok = m->Q && start && sorted;
    if (ok) {
        for (size_t i = 0; i < el->nforces; i++) start[el->forces[i].coord + 1]++;
        for (size_t k = 0; k < n; k++) start[k + 1] += start[k];
        for (size_t i = 0; i < el->nforces; i++)
            sorted[start[el->forces[i].coord]++] = el->forces[i].e;
        for (size_t k = 0, from = 0; ok && k < n; from = start[k++]) {
            m->Q[k] = lg_ex_sum(el->ar, start[k] - from, sorted + from);
            ok = lg_elab_built(el, m->Q[k], end);
        }
    } else {
        lg_elab_out_of_memory(el);
    }
    lg_free(start);
    lg_free(sorted);
    return ok;
}

bool lg_elab_aero_failure(lg_elab *el, lg_loc at, lg_elab_at end, const lg_err *e)
{
    if (lg_ex_error(el->ar) != LG_EX_OK) return lg_elab_built(el, LG_EX_NONE, end);
    if (e->code == LG_ERR_NOMEM) return lg_elab_out_of_memory(el);
    return error(el, (lg_elab_at){at.line, at.col, 1}, "%s", e->msg);
}

/* The lifting surfaces' strips; the structure's T and Q are kept (flutter
 * linearizes them alone). */
static bool aero_structure(lg_elab *el, lg_elab_at end)
{
    lg_model *m = el->m;
    lg_lifting *L = m->lifting;
    if (!L) return true;
    lg_err err = LG_ERR_INIT;
    lg_loc at = L->nsurfaces ? L->surfaces[0].loc : L->air_loc;
    if (lg_lifting_build_strips(L, m, lg_elab_beam_x(el->ar), &err) != LG_OK)
        return lg_elab_aero_failure(el, at, end, &err);
    L->nstructure = m->ncoords;
    L->T_structure = m->T;
    L->Q_structure = lg_malloc((size_t)m->ncoords * sizeof *L->Q_structure);
    if (!L->Q_structure) return lg_elab_out_of_memory(el);
    memcpy(L->Q_structure, m->Q, (size_t)m->ncoords * sizeof *m->Q);
    return true;
}

bool lg_elab_assemble(lg_elab *el, lg_elab_at end)
{
    lg_model *m = el->m;
    if (!beam_coords_last(el)) return false;
    m->T = lg_ex_sum(el->ar, el->T.n, el->T.v);
    m->V = lg_ex_sum(el->ar, el->V.n, el->V.v);
    m->D = lg_ex_sum(el->ar, el->D.n, el->D.v);
    return lg_elab_built(el, m->T, end) && lg_elab_built(el, m->V, end) &&
           lg_elab_built(el, m->D, end) && build_forces(el, end) && aero_structure(el, end);
}

/* Q of the lag coordinates (declared after the structure's) is 0 before
 * the air's terms join. */
static bool lag_forces(lg_elab *el, const lg_lifting *L)
{
    lg_ex *Q = lg_realloc(el->m->Q, (size_t)el->m->ncoords * sizeof *Q);
    if (!Q) return lg_elab_out_of_memory(el);
    el->m->Q = Q;
    for (int k = L->nstructure; k < el->m->ncoords; k++) Q[k] = lg_ex_int(el->ar, 0);
    return true;
}

/* With a speed, the air's terms and lag coordinates join the model's. */
bool lg_elab_air(lg_elab *el, lg_elab_at end)
{
    lg_model *m = el->m;
    lg_lifting *L = m->lifting;
    if (!L || !L->has_speed || L->nsurfaces == 0) return true;
    if (!lag_forces(el, L)) return false;
    lg_err err = LG_ERR_INIT;
    lg_ex T_air, *Q_air = lg_malloc((size_t)m->ncoords * sizeof *Q_air);
    if (!Q_air) return lg_elab_out_of_memory(el);
    bool ok = lg_lifting_air_terms(L, m, &T_air, Q_air, &err) == LG_OK;
    if (!ok) ok = lg_elab_aero_failure(el, L->air_loc, end, &err);
    for (int k = 0; ok && k < m->ncoords; k++) {
        m->Q[k] = lg_ex_add(el->ar, m->Q[k], Q_air[k]);
        ok = lg_elab_built(el, m->Q[k], end);
    }
    lg_free(Q_air);
    if (!ok) return false;
    m->T = lg_ex_add(el->ar, m->T, T_air);
    if (m->kinetic_loc.line == 0) m->kinetic_loc = L->air_loc;
    return lg_elab_built(el, m->T, end);
}

/* The constraints at the initial values, once every init is known: finite,
 * independent (G of full rank) and satisfiable nearby (constraint.c). */
bool lg_elab_constraints(lg_elab *el)
{
    int rc = lg_cons_validate(el->m, el->diags);
    if (rc == LG_DIAG_NOMEM) return lg_elab_out_of_memory(el);
    return rc == 0;
}
