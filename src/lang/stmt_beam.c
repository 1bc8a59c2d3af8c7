/* stmt_beam.c - the beams of the model language: the beam and beam_load
 * statements (w(BEAM, X) and slope(BEAM, X) are parse_expr.c's).
 *
 * A beam declares its mode amplitudes as coordinates (NAME_1 .. NAME_N,
 * moved after every `coord` once the model is read) and adds its energies
 * at once; beam.c builds the matrices, elaborate.c the energies.  Conventions: those of
 * parse_internal.h.  docs/language.md is the reference.
 */
#include "base/alloc.h"
#include "lang/parse_internal.h"
#include "mech/dimcheck.h"
#include "model/beam.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* ---- beams ------------------------------------------------------------------ */

enum { KEY_LENGTH, KEY_MASS, KEY_EI, KEY_SUPPORT, KEY_MODES, KEY_BASIS, KEY_COUNT };
static const char *const beam_keys[KEY_COUNT] = {"length",  "mass",  "EI",
                                                 "support", "modes", "basis"};

typedef struct beam_spec {
    bool have[KEY_COUNT];
    lg_token at[KEY_COUNT]; /* each property's value, for messages */
    lg_ex length, mass, EI;
    int support, kind, nmodes;
} beam_spec;

/* An expression in which `x` is the position along the beam. */
bool lg_parse_beam_expr(parser *p, restriction allow, const char *what, lg_ex *out)
{
    p->beam_x = lg_elab_beam_x(p->ar);
    bool ok = lg_parse_built(p, p->beam_x, &p->tok) &&
              lg_parse_scalar_expr(p, allow, what, out, NULL);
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
    return lg_parse_error_span(p, lg_parse_span_from(p, &first),
                               "expected a support, the end at x = 0 first: "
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
        return lg_parse_error_at(p, &t,
                                 "the number of modes is a whole number from 1 to %d; got %s",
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
        return lg_parse_error_at(p, &t,
                                 "expected a basis (normal, sine or polynomial), got %s",
                                 lg_parse_describe(p, &t, buf, sizeof buf));
    lg_parse_advance(p);
    *out = k;
    return true;
}

/* beam_item = KEY "=" value   (KEY one of beam_keys) */
static bool beam_item(parser *p, beam_spec *b)
{
    int k = lg_parse_property_key(p, beam_keys, KEY_COUNT, b->have, "beam",
                                  "length, mass, EI, support, modes or basis");
    if (k < 0) return false;
    b->at[k] = p->tok;
    switch (k) {
    case KEY_LENGTH: return beam_length(p, &b->length);
    case KEY_MASS:
        return lg_parse_beam_expr(p, NUMERIC_ONLY, "a beam's mass per unit length", &b->mass);
    case KEY_EI:
        return lg_parse_beam_expr(p, NUMERIC_ONLY, "a beam's bending stiffness EI", &b->EI);
    case KEY_SUPPORT: return beam_support(p, &b->support);
    case KEY_MODES: return beam_modes(p, &b->nmodes);
    default: return beam_basis(p, &b->kind);
    }
}

/* The beam's coordinates are deflections: in m when the length is known to
 * be a length; otherwise without a unit (check infers one from T). */
static bool length_in_metres(parser *p, lg_ex length)
{
    lg_dimcheck_ctx *c = lg_dimcheck_ctx_new(p->m, NULL);
    if (!c) return false;
    lg_dim d;
    lg_dimcheck_found known = lg_dimcheck_expr(c, length, &d, NULL, NULL);
    lg_dimcheck_ctx_free(c);
    return known == LG_DIMCHECK_FOUND_DIM && lg_dim_equal(d, lg_dim_base(LG_DIM_LENGTH));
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
        return lg_parse_error_at(p, at, "too many coordinates (the limit is %d)",
                                 LG_MAX_COORDS);
    char cname[2 * LG_LEX_MAX_NAME]; /* stems are names plus "_theta" */
    for (int n = 1; n <= count; n++) {
        int len = snprintf(cname, sizeof cname, "%s_%d", stem, n);
        const name_entry *e = lg_parse_names_find(&p->names, cname, (size_t)len);
        if (e)
            return lg_parse_error_at(p, at,
                                     "the %s's coordinate '%s' is already declared, as %s "
                                     "at %d:%d",
                                     field, cname, lg_parse_kind_article(e->kind), e->line,
                                     e->col);
    }
    for (int n = 1; n <= count; n++) {
        int len = snprintf(cname, sizeof cname, "%s_%d", stem, n);
        char *u = unit ? lg_strdup(unit) : NULL;
        if (unit && !u) return lg_parse_out_of_memory(p);
        if (!lg_parse_add_coord_text(p, cname, (size_t)len, (lg_loc){at->line, at->col}, u,
                                     owner, at))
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

/* Appends the beam to the model, which then owns `basis`. */
static bool add_beam(parser *p, const lg_token *name, const beam_spec *bs,
                     lg_beam_basis *basis)
{
    lg_model *m = p->m;
    if (!lg_elab_grow_one((void **)&m->beams, &p->capbeams, m->nbeams, sizeof *m->beams)) {
        lg_beam_basis_free(basis);
        return lg_parse_out_of_memory(p);
    }
    int k = m->nbeams;
    lg_beam *b = &m->beams[k];
    *b = (lg_beam){lg_parse_copy_token(p, name, ""),
                   {name->line, name->col},
                   basis,
                   bs->nmodes,
                   m->ncoords,
                   bs->length,
                   bs->mass,
                   bs->EI};
    m->nbeams++;
    /* The name last: a beam that failed (its coordinates, or its matrices
     * refused as too large) cannot be used by later lines. */
    return b->name && beam_coords(p, name, b, k) &&
           lg_elab_beam_energies(&p->el, &m->beams[k], lg_parse_at_token(name)) &&
           lg_parse_add_name(p, name, NAME_BEAM, k, LG_EX_NONE);
}

/* beam_stmt = "beam" NAME beam_item { "," beam_item } */
/* The beam statement after its name. */
static bool beam_after_name(parser *p, const lg_token *name_tok)
{
    lg_token name = *name_tok;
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
            return lg_parse_error_at(p, &name,
                                     "the beam has no %s (a beam gives length, mass, EI, "
                                     "support and modes)",
                                     beam_keys[k]);
    lg_err err = LG_ERR_INIT;
    lg_beam_basis *basis =
        lg_beam_basis_new((lg_beam_support)bs.support, (lg_beam_kind)bs.kind, bs.nmodes, &err);
    if (!basis) {
        char bname[300];
        snprintf(bname, sizeof bname, "%.*s", (int)name.len, lg_parse_tok_text(p, &name));
        return lg_elab_beam_failure(
            &p->el, lg_parse_at_token(bs.have[KEY_BASIS] ? &bs.at[KEY_BASIS] : &name), bname,
            &err);
    }
    return add_beam(p, &name, &bs, basis);
}

bool lg_parse_beam_stmt(parser *p, const lg_token *kw)
{
    (void)kw;
    p->saw_coord = true; /* it declares coordinates, even if it fails */
    return lg_parse_declaration(p, "a beam", NAME_BEAM, beam_after_name);
}

/* beam_load_stmt = "beam_load" NAME ":" expr   (force per unit length, of x, t, ...) */
bool lg_parse_beam_load_stmt(parser *p, const lg_token *kw)
{
    (void)kw;
    int k = 0; /* set by lg_parse_beam_named */
    lg_token at = p->tok;
    if (!lg_parse_beam_named(p, "after 'beam_load'", &k) ||
        !lg_parse_expect(p, LG_TK_COLON, "after the beam's name"))
        return false;
    lg_ex load;
    if (!lg_parse_beam_expr(p, ANY_NAME, "a beam's distributed load", &load)) return false;
    return lg_elab_beam_load(&p->el, &p->m->beams[k], load, lg_parse_at_token(&at));
}
