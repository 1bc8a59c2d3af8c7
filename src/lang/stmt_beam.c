/* stmt_beam.c - the beams of the model language: the beam and beam_load
 * statements, and w(BEAM, X) and slope(BEAM, X) in expressions.
 *
 * A beam declares its mode amplitudes as coordinates (NAME_1 .. NAME_N,
 * moved after every `coord` once the model is read) and adds its energies
 * at once; beam.c builds the matrices.  Conventions: those of
 * parse_internal.h.  docs/language.md is the reference.
 */
#include "lang/parse_internal.h"
#include "model/beam.h"
#include "mech/dimcheck.h"
#include "base/alloc.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* ---- beams in expressions --------------------------------------------------- */

/* The beam named by the current token, which is consumed. */
bool lg_parse_beam_named(parser *p, const char *what, int *index)
{
    lg_token t = p->tok;
    char buf[64];
    if (t.kind != LG_TK_NAME)
        return lg_parse_error_at(p, &t, "expected a beam's name %s, got %s", what,
                        lg_parse_describe(p, &t, buf, sizeof buf));
    const char *s = lg_parse_tok_text(p, &t);
    const name_entry *e = lg_parse_names_find(&p->names, s, t.len);
    if (!e) return lg_parse_error_at(p, &t, "unknown beam '%.*s'", (int)t.len, s);
    if (e->kind != NAME_BEAM)
        return lg_parse_error_at(p, &t, "'%.*s' is %s, not a beam", (int)t.len, s, lg_parse_kind_article(e->kind));
    lg_parse_advance(p);
    *index = e->index;
    return true;
}

/* Where X lies on the beam: the stations must be on it.  A station X/l
 * that is a number, or one of params only (checked at their values now),
 * outside [0, 1] is an error; one that moves (coordinates, t) is not
 * checked. */
bool lg_parse_station_on_beam(parser *p, const lg_beam *b, lg_ex ratio, const value *X)
{
    if (lg_ex_flags(p->ar, ratio) & ~(unsigned)LG_DEP_PARAM) return true;
    if (!lg_parse_values_cover_symbols(p)) return false;
    double r = lg_ex_eval(p->ar, ratio, p->values);
    if (r >= 0 && r <= 1) return true;
    double l = lg_ex_eval(p->ar, b->length, p->values);
    return lg_parse_error_span(p, X->at, "this position, %g, is not on the beam '%s' (0 <= X <= %g, "
                                "its length)", r * l, b->name, l);
}

/* w(BEAM, X) = sum_n q_n phi_n(X/l), slope(BEAM, X) = sum_n q_n phi_n'(X/l)/l */
static bool beam_field(parser *p, const lg_beam *b, bool slope, const value *X, lg_ex *out,
                       const lg_token *fname)
{
    lg_arena *a = p->ar;
    lg_ex inv_l = lg_ex_powi(a, b->length, -1);
    lg_ex ratio = lg_ex_mul(a, X->c[0], inv_l);
    if (!lg_parse_built(p, ratio, fname) || !lg_parse_station_on_beam(p, b, ratio, X)) return false;
    lg_ex sum = lg_beam_field_ex(a, b->basis, slope ? 1 : 0, ratio, p->qs + b->first_coord);
    *out = slope ? lg_ex_mul(a, sum, inv_l) : sum;
    return lg_parse_built(p, *out, fname);
}

/* beam_call = ( "w" | "slope" ) "(" NAME "," expr ")" */
bool lg_parse_beam_call(parser *p, const lg_token *fname, value *out)
{
    bool slope = lg_parse_tok_is(p, fname, "slope");
    if (p->m->nbeams == 0)
        return lg_parse_error_at(p, fname, "%s() needs a beam declared with `beam` (%s(BEAM, X)), and "
                                  "none is declared before this line", slope ? "slope" : "w",
                        slope ? "slope" : "w");
    if (p->allow == NUMERIC_ONLY)
        return lg_parse_restricted(p, fname, slope ? "a beam's rotation" : "a beam's deflection");
    lg_parse_advance(p);                         /* '(' */
    int k;
    char what[40];
    snprintf(what, sizeof what, "first in %s()", slope ? "slope" : "w");
    if (!lg_parse_beam_named(p, what, &k)) return false;
    if (!lg_parse_expect(p, LG_TK_COMMA, "after the beam's name (the position X comes next)"))
        return false;
    value X;
    if (!lg_parse_expr(p, &X)) return false;
    if (X.dim) return lg_parse_error_span(p, X.at, "the position on the beam is a scalar; this is a vector");
    if (lg_parse_value_flags(p, &X) & LG_DEP_VEL)
        return lg_parse_error_span(p, X.at, "the position on the beam depends on a velocity; it may "
                                   "depend on params, coordinates and t");
    if (!lg_parse_expect(p, LG_TK_RPAREN, "to close the arguments")) return false;
    lg_ex e;
    if (!beam_field(p, &p->m->beams[k], slope, &X, &e, fname)) return false;
    *out = lg_parse_scalar_value(e, lg_parse_span_from(p, fname));
    return true;
}

/* ---- beams ------------------------------------------------------------------ */

enum { KEY_LENGTH, KEY_MASS, KEY_EI, KEY_SUPPORT, KEY_MODES, KEY_BASIS, KEY_COUNT };
static const char *const beam_keys[KEY_COUNT] = {"length", "mass",  "EI",
                                                 "support", "modes", "basis"};

typedef struct beam_spec {
    bool have[KEY_COUNT];
    lg_token at[KEY_COUNT];     /* each property's value, for messages */
    lg_ex length, mass, EI;
    int support, kind, nmodes;
} beam_spec;

/* The symbol `x` stands for in a beam's expressions.  Its name cannot be
 * written in a model, so it never meets a declared name; one symbol serves
 * every beam, since each beam substitutes it away at once. */
lg_ex lg_parse_beam_x_symbol(parser *p) { return lg_sym(p->ar, "x@beam", LG_SYM_OTHER, 0); }

/* An expression in which `x` is the position along the beam. */
bool lg_parse_beam_expr(parser *p, restriction allow, const char *what, lg_ex *out)
{
    p->beam_x = lg_parse_beam_x_symbol(p);
    bool ok = lg_parse_built(p, p->beam_x, &p->tok) && lg_parse_scalar_expr(p, allow, what, out, NULL);
    p->beam_x = LG_EX_NONE;
    return ok;
}

static bool beam_length(parser *p, lg_ex *out)
{
    span at;
    double l = 0;
    if (!lg_parse_scalar_expr(p, NUMERIC_ONLY, "a beam's length", out, &at) ||
        !lg_parse_numeric_value(p, *out, at, "the beam's length", &l))
        return false;
    if (l > 0) return true;
    return lg_parse_error_span(p, at, "a beam's length must be positive, not %g", l);
}

/* support = NAME { "-" NAME }   (clamped-free, ..., the end at x = 0 first) */
static bool beam_support(parser *p, int *out)
{
    lg_token first = p->tok;
    char text[80];
    size_t n = 0;
    for (;;) {
        if (p->tok.kind != LG_TK_NAME) break;
        int w = snprintf(text + n, sizeof text - n, "%s%.*s", n ? "-" : "", (int)p->tok.len,
                         lg_parse_tok_text(p, &p->tok));
        n = w < 0 || (size_t)w >= sizeof text - n ? sizeof text - 1 : n + (size_t)w;
        lg_parse_advance(p);
        if (p->tok.kind != LG_TK_MINUS || lg_parse_peek(p)->kind != LG_TK_NAME) break;
        lg_parse_advance(p);
    }
    int s = n ? lg_beam_support_lookup(text, n) : -1;
    if (s >= 0) {
        *out = s;
        return true;
    }
    char buf[64];
    return lg_parse_error_span(p, lg_parse_span_from(p, &first), "expected a support, the end at x = 0 first: "
                      "clamped-free, free-clamped, pinned-pinned, clamped-clamped, "
                      "clamped-pinned, pinned-clamped or free-free; got %s",
                      n ? text : lg_parse_describe(p, &first, buf, sizeof buf));
}

static bool beam_modes(parser *p, int *out)
{
    lg_token t = p->tok;
    char buf[64];
    if (t.kind != LG_TK_NUMBER || t.number != floor(t.number) || t.number < 1 ||
        t.number > LG_BEAM_MAX_MODES)
        return lg_parse_error_at(p, &t, "the number of modes is a whole number from 1 to %d; got %s",
                        LG_BEAM_MAX_MODES, lg_parse_describe(p, &t, buf, sizeof buf));
    lg_parse_advance(p);
    *out = (int)t.number;
    return true;
}

static bool beam_basis(parser *p, int *out)
{
    lg_token t = p->tok;
    char buf[64];
    int k = t.kind == LG_TK_NAME ? lg_beam_kind_lookup(lg_parse_tok_text(p, &t), t.len) : -1;
    if (k < 0)
        return lg_parse_error_at(p, &t, "expected a basis (normal, sine or polynomial), got %s",
                        lg_parse_describe(p, &t, buf, sizeof buf));
    lg_parse_advance(p);
    *out = k;
    return true;
}

/* beam_item = KEY "=" value   (KEY one of beam_keys) */
static bool beam_item(parser *p, beam_spec *b)
{
    lg_token key = p->tok;
    char buf[64];
    int k = -1;
    for (int i = 0; i < KEY_COUNT && key.kind == LG_TK_NAME; i++)
        if (lg_parse_tok_is(p, &key, beam_keys[i])) k = i;
    if (k < 0)
        return lg_parse_error_at(p, &key, "expected a beam property (length, mass, EI, support, modes "
                                 "or basis), got %s", lg_parse_describe(p, &key, buf, sizeof buf));
    if (b->have[k]) return lg_parse_error_at(p, &key, "the beam's %s is already given", beam_keys[k]);
    lg_parse_advance(p);
    if (!lg_parse_expect(p, LG_TK_EQUALS, "after the beam property's name")) return false;
    b->have[k] = true;
    b->at[k] = p->tok;
    switch (k) {
    case KEY_LENGTH: return beam_length(p, &b->length);
    case KEY_MASS:
        return lg_parse_beam_expr(p, NUMERIC_ONLY, "a beam's mass per unit length", &b->mass);
    case KEY_EI: return lg_parse_beam_expr(p, NUMERIC_ONLY, "a beam's bending stiffness EI", &b->EI);
    case KEY_SUPPORT: return beam_support(p, &b->support);
    case KEY_MODES: return beam_modes(p, &b->nmodes);
    default: return beam_basis(p, &b->kind);
    }
}

/* A failure of beam.c: the arena's error, memory, or a message. */
bool lg_parse_beam_failure(parser *p, const lg_token *at, const char *name, const char *msg)
{
    if (lg_ex_error(p->ar) != LG_EX_OK) return lg_parse_built(p, LG_EX_NONE, at);
    if (strstr(msg, "out of memory")) return lg_parse_out_of_memory(p);
    return lg_parse_error_at(p, at, "beam '%s': %s", name, msg);
}

/* The beam's coordinates are deflections: in m when the length is known to
 * be a length; otherwise without a unit (check infers one from T). */
static bool length_in_metres(parser *p, lg_ex length)
{
    lg_dimcheck_ctx *c = lg_dimcheck_ctx_new(p->m);
    if (!c) return false;
    lg_dim d;
    char msg[8];
    int known = lg_dimcheck_expr(c, length, &d, NULL, msg, sizeof msg);
    lg_dimcheck_ctx_free(c);
    return known == 1 && lg_dim_equal(d, lg_dim_base(LG_DIM_LENGTH));
}

/* Declares the coordinates STEM_1 .. STEM_COUNT (a beam's mode amplitudes,
 * a torsion field's twists), each in `unit` (NULL: none), owned by beam
 * `owner`.  Every name is checked before the first is added: a statement
 * that fails here leaves no half-declared field behind for later lines to
 * reach (the parser goes on to the next statement after an error). */
bool lg_parse_add_numbered_coords(parser *p, const lg_token *at, const char *stem, int count,
                                const char *unit, int owner, const char *field)
{
    if (p->m->ncoords + count > LG_MAX_COORDS)
        return lg_parse_error_at(p, at, "too many coordinates (the limit is %d)", LG_MAX_COORDS);
    char cname[2 * LG_LEX_MAX_NAME];   /* stems are names plus "_theta" */
    for (int n = 1; n <= count; n++) {
        int len = snprintf(cname, sizeof cname, "%s_%d", stem, n);
        const name_entry *e = lg_parse_names_find(&p->names, cname, (size_t)len);
        if (e)
            return lg_parse_error_at(p, at, "the %s's coordinate '%s' is already declared, as %s "
                                   "at %d:%d", field, cname, lg_parse_kind_article(e->kind), e->line,
                            e->col);
    }
    for (int n = 1; n <= count; n++) {
        int len = snprintf(cname, sizeof cname, "%s_%d", stem, n);
        char *u = unit ? lg_strdup(unit) : NULL;
        if (unit && !u) return lg_parse_out_of_memory(p);
        if (!lg_parse_add_coord_text(p, cname, (size_t)len, (lg_loc){at->line, at->col}, u, owner, at))
            return false;
    }
    return true;
}

/* NAME_1 .. NAME_N, in order after the coordinates declared so far (they
 * are moved after later `coord`s at the end: beam_coords_last). */
static bool beam_coords(parser *p, const lg_token *name, const lg_beam *b, int index)
{
    const char *unit = length_in_metres(p, b->length) ? "m" : NULL;
    return lg_parse_add_numbered_coords(p, name, b->name, b->nmodes, unit, index, "beam");
}

/* Pushes 1/2 sum_mn A_mn u_m u_n (the upper triangle, doubled off the
 * diagonal) onto an energy's terms. */
bool lg_parse_quadratic_form(parser *p, const lg_ex *A, int N, const lg_ex *u, ex_list *terms,
                           const lg_token *at)
{
    lg_arena *a = p->ar;
    lg_ex half = lg_ex_rat(a, 1, 2);
    for (int m = 0; m < N; m++)
        for (int n = m; n < N; n++) {
            lg_ex c = A[m * N + n];
            if (lg_ex_is_zero(p->ar, c)) continue;
            lg_ex term = lg_ex_product(a, 3, (lg_ex[]){m == n ? lg_ex_mul(a, half, c) : c,
                                                       u[m], u[n]});
            if (!lg_parse_built(p, term, at) || !lg_parse_push_ex(p, terms, term)) return false;
            span where = {at->line, at->col, at->pos, at->pos + at->len};
            if (!lg_parse_note_term(p, terms == &p->T ? LG_TERM_KINETIC : LG_TERM_POTENTIAL, -1, term,
                           where))
                return false;
        }
    return true;
}

/* T = 1/2 q'^T M q', V = 1/2 q^T K q of the beam's generalized matrices. */
static bool beam_energies(parser *p, const lg_token *name, const lg_beam *b)
{
    lg_model *m = p->m;
    size_t N = (size_t)b->nmodes;
    lg_ex *M = lg_malloc(2 * N * N * sizeof *M), *u = lg_malloc(2 * N * sizeof *u);
    if (!M || !u) {
        lg_free(M);
        lg_free(u);
        return lg_parse_out_of_memory(p);
    }
    lg_ex *K = M + N * N, x = lg_parse_beam_x_symbol(p);
    for (size_t n = 0; n < N; n++) {
        u[n] = m->coords[b->first_coord + (int)n].v;
        u[N + n] = m->coords[b->first_coord + (int)n].q;
    }
    char err[400];
    bool ok = true;
    if (lg_beam_matrix(p->ar, b->basis, 0, b->length, b->mass, x, M, err, sizeof err) != 0 ||
        lg_beam_matrix(p->ar, b->basis, 2, b->length, b->EI, x, K, err, sizeof err) != 0)
        ok = lg_parse_beam_failure(p, name, b->name, err);
    ok = ok && lg_parse_quadratic_form(p, M, b->nmodes, u, &p->T, name) &&
         lg_parse_quadratic_form(p, K, b->nmodes, u + N, &p->V, name);
    if (m->kinetic_loc.line == 0) m->kinetic_loc = b->loc;
    if (m->potential_loc.line == 0) m->potential_loc = b->loc;
    lg_free(M);
    lg_free(u);
    return ok;
}

/* Appends the beam to the model, which then owns `basis`. */
static bool add_beam(parser *p, const lg_token *name, const beam_spec *bs, lg_beam_basis *basis)
{
    lg_model *m = p->m;
    if (!lg_parse_grow_int((void **)&m->beams, &p->capbeams, m->nbeams + 1, sizeof *m->beams)) {
        lg_beam_basis_free(basis);
        return lg_parse_out_of_memory(p);
    }
    int k = m->nbeams;
    lg_beam *b = &m->beams[k];
    *b = (lg_beam){lg_parse_copy_token(p, name, ""), {name->line, name->col}, basis, bs->nmodes,
                   m->ncoords, bs->length, bs->mass, bs->EI};
    m->nbeams++;
    /* The name last: a beam that failed (its coordinates, or its matrices
     * refused as too large) cannot be used by later lines. */
    return b->name && beam_coords(p, name, b, k) && beam_energies(p, name, &m->beams[k]) &&
           lg_parse_add_name(p, name, NAME_BEAM, k, LG_EX_NONE);
}

/* beam_stmt = "beam" NAME beam_item { "," beam_item } */
bool lg_parse_beam_stmt(parser *p, const lg_token *kw)
{
    (void)kw;
    p->saw_coord = true;                /* it declares coordinates, even if it fails */
    lg_token name;
    if (!lg_parse_declared_name(p, "a beam", &name)) return false;
    beam_spec bs;
    memset(&bs, 0, sizeof bs);
    bs.kind = LG_BEAM_NORMAL;
    for (;;) {
        if (!beam_item(p, &bs)) return false;
        if (p->tok.kind != LG_TK_COMMA) break;
        lg_parse_advance(p);
    }
    for (int k = 0; k < KEY_COUNT; k++)
        if (!bs.have[k] && k != KEY_BASIS)
            return lg_parse_error_at(p, &name, "the beam has no %s (a beam gives length, mass, EI, "
                                      "support and modes)", beam_keys[k]);
    char err[300];
    lg_beam_basis *basis = lg_beam_basis_new((lg_beam_support)bs.support, (lg_beam_kind)bs.kind,
                                             bs.nmodes, err, sizeof err);
    if (!basis) {
        char bname[300];
        snprintf(bname, sizeof bname, "%.*s", (int)name.len, lg_parse_tok_text(p, &name));
        return lg_parse_beam_failure(p, bs.have[KEY_BASIS] ? &bs.at[KEY_BASIS] : &name, bname, err);
    }
    return add_beam(p, &name, &bs, basis);
}

/* beam_load_stmt = "beam_load" NAME ":" expr   (force per unit length, of x, t, ...) */
bool lg_parse_beam_load_stmt(parser *p, const lg_token *kw)
{
    (void)kw;
    int k;
    lg_token at = p->tok;
    if (!lg_parse_beam_named(p, "after 'beam_load'", &k) ||
        !lg_parse_expect(p, LG_TK_COLON, "after the beam's name"))
        return false;
    lg_ex load;
    if (!lg_parse_beam_expr(p, ANY_NAME, "a beam's distributed load", &load)) return false;
    const lg_beam *b = &p->m->beams[k];
    size_t N = (size_t)b->nmodes;
    if (!lg_parse_grow_size((void **)&p->forces, &p->capforces, p->nforces + N, sizeof *p->forces))
        return lg_parse_out_of_memory(p);
    lg_ex *Q = lg_malloc(N * sizeof *Q);
    if (!Q) return lg_parse_out_of_memory(p);
    char err[400];
    bool ok = true;
    if (lg_beam_load(p->ar, b->basis, b->length, load, lg_parse_beam_x_symbol(p), Q, err, sizeof err) != 0)
        ok = lg_parse_beam_failure(p, &at, b->name, err);
    span where = {at.line, at.col, at.pos, at.pos + at.len};
    for (size_t n = 0; ok && n < N; n++)
        if (!lg_ex_is_zero(p->ar, Q[n])) {
            p->forces[p->nforces++] = (force_item){b->first_coord + (int)n, Q[n]};
            ok = lg_parse_note_term(p, LG_TERM_FORCE, b->first_coord + (int)n, Q[n], where);
        }
    lg_free(Q);
    return ok;
}
