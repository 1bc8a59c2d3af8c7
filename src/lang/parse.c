/* parse.c - the model language parser: text -> lg_model.
 *
 * Recursive descent in the manner of Lua's lparser.c: one function per
 * production, the production written above it, and expressions parsed by
 * `subexpr` with a {left, right} priority table (^ right-associative and
 * binding tighter than unary minus, so -x^2 = -(x^2) and 2^-1 works).
 *
 * Expressions are built straight into the model's arena as they are parsed
 * (no syntax tree).  A value is a scalar or a 2-D/3-D vector of expressions,
 * so "a vector where a scalar is expected" is caught at the operator or the
 * statement that sees it.  Runs of + and - (and of * and /) at one level are
 * collected and built with one lg_ex_sum (lg_ex_product): adding terms one
 * at a time to a canonical sum would cost time quadratic in their number.
 *
 * Errors: each is reported where it is seen, with its line and column; the
 * statement is then skipped up to its end (newline or ';') and parsing goes
 * on, until diags->max_errors.  The lexer reports its own errors and hands
 * the parser an LG_TK_ERROR token, which fails the statement silently.
 *
 * Names must be declared before use, and only t and pi are reserved: the
 * statement keywords and function names are recognized by position (a
 * statement's first word; a name directly followed by '(').
 */
#include "lang/parse_internal.h"
#include "model/beam.h"
#include "mech/constraint.h"
#include "mech/dimcheck.h"
#include "model/lifting.h"
#include "sym/units.h"
#include "base/alloc.h"

#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#define MAX_DEPTH 200               /* nested subexpressions */
#define MAX_STATEMENTS 1000000

/* ---------------------------------------------------------------------------
 * Names: an open-addressing hash table of everything declared.
 * ------------------------------------------------------------------------- */

static uint64_t hash_name(const char *s, size_t n)
{
    uint64_t h = 1469598103934665603ULL;
    for (size_t i = 0; i < n; i++) {
        h ^= (unsigned char)s[i];
        h *= 1099511628211ULL;
    }
    return h;
}

static name_entry *names_slot(const name_table *t, const char *s, size_t n)
{
    size_t mask = t->cap - 1;
    for (size_t j = hash_name(s, n) & mask;; j = (j + 1) & mask) {
        name_entry *e = &t->slots[j];
        if (!e->name || (e->len == n && memcmp(e->name, s, n) == 0)) return e;
    }
}

static const name_entry *names_find(const name_table *t, const char *s, size_t n)
{
    if (t->cap == 0) return NULL;
    const name_entry *e = names_slot(t, s, n);
    return e->name ? e : NULL;
}

static bool names_grow(name_table *t)
{
    size_t nc = t->cap ? 2 * t->cap : 64;
    name_entry *ns = lg_calloc(nc, sizeof *ns);
    if (!ns) return false;
    name_table nt = {ns, nc, t->used};
    for (size_t i = 0; i < t->cap; i++)
        if (t->slots[i].name) *names_slot(&nt, t->slots[i].name, t->slots[i].len) = t->slots[i];
    lg_free(t->slots);
    *t = nt;
    return true;
}

/* Adds a name known to be absent; false when out of memory. */
static bool names_add(name_table *t, name_entry e)
{
    if (2 * (t->used + 1) > t->cap && !names_grow(t)) return false;
    char *copy = lg_strndup(e.name, e.len);
    if (!copy) return false;
    e.name = copy;
    *names_slot(t, copy, e.len) = e;
    t->used++;
    return true;
}

static void names_free(name_table *t)
{
    for (size_t i = 0; i < t->cap; i++) lg_free(t->slots[i].name);
    lg_free(t->slots);
}

static const char *kind_article(name_kind k)
{
    switch (k) {
    case NAME_PARAM: return "a param";
    case NAME_LET: return "a let";
    case NAME_COORD: return "a coordinate";
    case NAME_POINT: return "a point";
    case NAME_BEAM: return "a beam";
    }
    return "a name";
}


/* ---- errors --------------------------------------------------------------- */

static void report(parser *p, int line, int col, size_t len, const char *fmt, va_list ap)
{
    char msg[1024];
    vsnprintf(msg, sizeof msg, fmt, ap);
    int span_len = len > INT_MAX ? INT_MAX : (int)len;
    lg_diag_add(p->diags, LG_DIAG_ERROR, line, col, span_len, "%s", msg);
    if (p->diags->nomem) p->nomem = true;
}


/* An error at a token; silent for an LG_TK_ERROR token (already reported).
 * Returns false, so a parse function can `return error_at(...)`. */
static bool error_at(parser *p, const lg_token *t, const char *fmt, ...) PRINTF_LIKE(3, 4);
static bool error_at(parser *p, const lg_token *t, const char *fmt, ...)
{
    if (t->kind == LG_TK_ERROR) return false;
    va_list ap;
    va_start(ap, fmt);
    report(p, t->line, t->col, t->len ? t->len : 1, fmt, ap);
    va_end(ap);
    return false;
}

static bool error_span(parser *p, span s, const char *fmt, ...) PRINTF_LIKE(3, 4);
static bool error_span(parser *p, span s, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    report(p, s.line, s.col, s.end > s.pos ? s.end - s.pos : 1, fmt, ap);
    va_end(ap);
    return false;
}

static bool out_of_memory(parser *p)
{
    p->nomem = true;
    return false;
}

/* Checks a builder's result; maps the arena's error to a located one at
 * `at` (the operator or function name that built it). */
static bool built(parser *p, lg_ex e, const lg_token *at)
{
    if (e != LG_EX_NONE) return true;
    lg_ex_status s = lg_ex_error(p->ar);
    lg_ex_clear_error(p->ar);
    switch (s) {
    case LG_EX_EDIV0:
        return error_at(p, at, "division by zero");
    case LG_EX_EDOMAIN:
        return error_at(p, at, "the value is not a finite real number (%s)",
                        lg_ex_status_message(s));
    case LG_EX_EVEL:
        return error_at(p, at, "der() of an expression that depends on a velocity would "
                               "need accelerations, which a model cannot use");
    case LG_EX_ETOOBIG:
        p->fatal = true;
        return error_at(p, at, "the expressions grew too large (%s)", lg_ex_status_message(s));
    case LG_EX_ENOMEM:
    case LG_EX_OK:
        break;
    }
    return out_of_memory(p);
}

/* ---- tokens ------------------------------------------------------------------ */

static const char *tok_text(const parser *p, const lg_token *t) { return p->lx.text + t->pos; }

static void advance(parser *p)
{
    p->prev_end = p->tok.pos + p->tok.len;
    if (p->has_ahead) {
        p->tok = p->ahead;
        p->has_ahead = false;
    } else {
        p->tok = lg_lex_next(&p->lx);
    }
}

static const lg_token *peek(parser *p)
{
    if (!p->has_ahead) {
        p->ahead = lg_lex_next(&p->lx);
        p->has_ahead = true;
    }
    return &p->ahead;
}

static bool text_is(const char *s, size_t n, const char *word)
{
    return strlen(word) == n && memcmp(s, word, n) == 0;
}

static bool tok_is(const parser *p, const lg_token *t, const char *word)
{
    return t->kind == LG_TK_NAME && text_is(tok_text(p, t), t->len, word);
}

static bool at_statement_end(const parser *p)
{
    lg_tok_kind k = p->tok.kind;
    return k == LG_TK_NEWLINE || k == LG_TK_SEMI || k == LG_TK_EOF;
}

/* "'x'", "end of line", ... : what was found, for "expected ..., got %s". */
static const char *describe(const parser *p, const lg_token *t, char *buf, size_t n)
{
    switch (t->kind) {
    case LG_TK_NAME:
    case LG_TK_VELOCITY:
    case LG_TK_NUMBER:
    case LG_TK_UNIT: {
        int shown = t->len > 40 ? 40 : (int)t->len;
        snprintf(buf, n, "'%.*s%s'", shown, tok_text(p, t), t->len > 40 ? "..." : "");
        return buf;
    }
    default:
        return lg_lex_kind_name(t->kind);
    }
}

static bool expect(parser *p, lg_tok_kind k, const char *context)
{
    if (p->tok.kind == k) {
        advance(p);
        return true;
    }
    char buf[64];
    return error_at(p, &p->tok, "expected %s %s, got %s", lg_lex_kind_name(k), context,
                    describe(p, &p->tok, buf, sizeof buf));
}

static span span_from(const parser *p, const lg_token *first)
{
    span s = {first->line, first->col, first->pos, p->prev_end};
    if (s.end < s.pos) s.end = s.pos + first->len;
    return s;
}

/* ---- growable arrays ------------------------------------------------------ */

static bool grow_int(void **arr, int *cap, int need, size_t elem)
{
    if (need <= *cap) return true;
    if (*cap > INT_MAX / 2) return false;
    int nc = *cap ? 2 * *cap : 8;
    while (nc < need) nc *= 2;
    void *na = lg_realloc(*arr, (size_t)nc * elem);
    if (!na) return false;
    *arr = na;
    *cap = nc;
    return true;
}

static bool grow_size(void **arr, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap) return true;
    size_t nc = *cap ? 2 * *cap : 16;
    while (nc < need) nc *= 2;
    if (nc > SIZE_MAX / elem) return false;
    void *na = lg_realloc(*arr, nc * elem);
    if (!na) return false;
    *arr = na;
    *cap = nc;
    return true;
}

static bool push_ex(parser *p, ex_list *l, lg_ex e)
{
    if (!grow_size((void **)&l->v, &l->cap, l->n + 1, sizeof *l->v)) return out_of_memory(p);
    l->v[l->n++] = e;
    return true;
}

/* The values array covers every symbol made so far (new ones are 0). */
static bool values_cover_symbols(parser *p)
{
    size_t need = lg_sym_count(p->ar);
    if (need <= p->nvalues) return true;
    double *nv = lg_realloc(p->values, need * sizeof *nv);
    if (!nv) return out_of_memory(p);
    for (size_t i = p->nvalues; i < need; i++) nv[i] = 0.0;
    p->values = nv;
    p->nvalues = need;
    return true;
}

/* ---------------------------------------------------------------------------
 * Expressions.
 * ------------------------------------------------------------------------- */
static bool expr(parser *p, value *out);

static value scalar_value(lg_ex e, span at)
{
    value v = {0, {e, LG_EX_NONE, LG_EX_NONE}, -1, at};
    return v;
}

static unsigned value_flags(const parser *p, const value *v)
{
    unsigned f = 0;
    for (int i = 0; i < (v->dim ? v->dim : 1); i++) f |= lg_ex_flags(p->ar, v->c[i]);
    return f;
}

/* Remembers the first primary that brings in a velocity, for a located
 * "depends on a velocity" error on the whole statement. */
static void note_velocity(parser *p, const value *v)
{
    if (!p->vel_seen && (value_flags(p, v) & LG_DEP_VEL)) {
        p->vel_seen = true;
        p->vel_at = v->at;
    }
}

/* ---- where things were written, for the units check after parsing --------- */

static int span_length(span s)
{
    size_t n = s.end > s.pos ? s.end - s.pos : 1;
    return n > INT_MAX ? INT_MAX : (int)n;
}

/* Room in p->ex_seen for node ids below `need`, the new part zeroed. */
static bool seen_fit(parser *p, size_t need)
{
    size_t old = p->ex_seen_cap, cap = old;
    if (need <= old) return true;
    if (!grow_size((void **)&p->ex_seen, &cap, need, 1)) return false;
    memset(p->ex_seen + old, 0, cap - old);
    p->ex_seen_cap = cap;
    return true;
}

/* The first place a sum, product, power or call was written (m->ex_locs):
 * dimcheck_locate.c points at a sub-expression with it.  Names and numbers
 * recur everywhere and are not recorded. */
static void note_node(parser *p, lg_ex e, span at)
{
    if (e == LG_EX_NONE || p->nomem) return;
    lg_op op = lg_ex_op(p->ar, e);
    if (op == LG_OP_NUM || op == LG_OP_SYM) return;
    if (!seen_fit(p, (size_t)e + 1)) {
        out_of_memory(p);
        return;
    }
    lg_model *m = p->m;
    if (p->ex_seen[e]) return;
    if (!grow_size((void **)&m->ex_locs, &p->capexlocs, m->nex_locs + 1, sizeof *m->ex_locs)) {
        out_of_memory(p);
        return;
    }
    p->ex_seen[e] = 1;
    m->ex_locs[m->nex_locs++] = (lg_ex_loc){e, {at.line, at.col}, span_length(at)};
}

static void note_value(parser *p, const value *v)
{
    for (int i = 0; i < (v->dim ? v->dim : 1); i++) note_node(p, v->c[i], v->at);
}

/* Which statement added e to T, V, D or Q[coord] (m->terms). */
static bool note_term(parser *p, lg_term_kind kind, int coord, lg_ex e, span at)
{
    lg_model *m = p->m;
    if (!grow_int((void **)&m->terms, &p->capterms, m->nterms + 1, sizeof *m->terms))
        return out_of_memory(p);
    m->terms[m->nterms++] = (lg_term){kind, coord, e, {at.line, at.col}, span_length(at)};
    return true;
}

static bool restricted(parser *p, const lg_token *t, const char *kind)
{
    return error_at(p, t, "'%.*s' is %s; %s may use only numbers%s and earlier params",
                    (int)t->len, tok_text(p, t), kind, p->what,
                    p->beam_x != LG_EX_NONE ? ", x (the position along the beam)" : "");
}

/* `x` in a beam's mass, EI or beam_load: the position along the beam.  A
 * declared x would make it ambiguous, so that is an error where it is used. */
static bool beam_position(parser *p, const lg_token *t, value *out)
{
    const name_entry *e = names_find(&p->names, tok_text(p, t), t->len);
    if (e)
        return error_at(p, t, "in %s, x is the position along the beam, but 'x' is also "
                              "declared, as %s at %d:%d: rename that", p->what,
                        kind_article(e->kind), e->line, e->col);
    *out = scalar_value(p->beam_x, span_from(p, t));
    return true;
}

static bool is_defining(const parser *p, const char *s, size_t n)
{
    return p->defining && p->defining_len == n && memcmp(p->defining, s, n) == 0;
}

/* name = NAME   (a param, let, coordinate or point, t or pi) */
static bool name_value(parser *p, value *out)
{
    lg_token t = p->tok;
    const char *s = tok_text(p, &t);
    advance(p);
    span at = span_from(p, &t);
    if (tok_is(p, &t, "pi")) {
        *out = scalar_value(lg_ex_num(p->ar, PI_VALUE), at);
        return built(p, out->c[0], &t);
    }
    if (tok_is(p, &t, "t")) {
        if (p->allow == NUMERIC_ONLY) return restricted(p, &t, "time");
        *out = scalar_value(p->m->t, at);
        return true;
    }
    if (p->beam_x != LG_EX_NONE && tok_is(p, &t, "x")) return beam_position(p, &t, out);
    const name_entry *e = names_find(&p->names, s, t.len);
    if (!e && is_defining(p, s, t.len))
        return error_at(p, &t, "'%.*s' is used in its own definition", (int)t.len, s);
    if (!e) return error_at(p, &t, "unknown name '%.*s'", (int)t.len, s);
    if (p->allow == NUMERIC_ONLY && e->kind != NAME_PARAM)
        return restricted(p, &t, kind_article(e->kind));
    if (e->kind == NAME_BEAM)
        return error_at(p, &t, "'%.*s' is a beam; its deflection is w(%.*s, X) and its "
                               "rotation slope(%.*s, X)", (int)t.len, s, (int)t.len, s,
                        (int)t.len, s);
    if (e->kind == NAME_POINT) {
        const lg_vec *r = &p->m->points[e->index].r;
        *out = (value){r->dim, {r->c[0], r->c[1], r->c[2]}, e->index, at};
        return true;
    }
    *out = scalar_value(e->ex, at);
    return true;
}

/* velocity = NAME "'"   (of a declared coordinate) */
static bool velocity_value(parser *p, value *out)
{
    lg_token t = p->tok;
    const char *s = tok_text(p, &t);
    int n = (int)t.len - 1;
    advance(p);
    const name_entry *e = names_find(&p->names, s, (size_t)n);
    if (!e && (text_is(s, (size_t)n, "t") || text_is(s, (size_t)n, "pi")))
        return error_at(p, &t, "'%.*s' is reserved, not a coordinate: it has no velocity", n, s);
    if (!e) return error_at(p, &t, "unknown coordinate '%.*s' in %.*s'", n, s, n, s);
    if (e->kind != NAME_COORD)
        return error_at(p, &t, "'%.*s' is %s, not a coordinate: only a coordinate has a "
                               "velocity (der(EXPR) is the time derivative of an expression)",
                        n, s, kind_article(e->kind));
    if (p->allow == NUMERIC_ONLY) return restricted(p, &t, "a velocity");
    *out = scalar_value(p->m->coords[e->index].v, span_from(p, &t));
    return true;
}

/* ---- function calls ---------------------------------------------------------- */

typedef enum fn_kind { FN_ONE, FN_TWO, FN_SQRT, FN_DER, FN_BEAM } fn_kind;

static const struct function {
    const char *name;
    fn_kind kind;
    lg_fn fn;
    int arity;
} functions[] = {
    {"sin", FN_ONE, LG_FN_SIN, 1},     {"cos", FN_ONE, LG_FN_COS, 1},
    {"tan", FN_ONE, LG_FN_TAN, 1},     {"asin", FN_ONE, LG_FN_ASIN, 1},
    {"acos", FN_ONE, LG_FN_ACOS, 1},   {"atan", FN_ONE, LG_FN_ATAN, 1},
    {"atan2", FN_TWO, LG_FN_ATAN2, 2}, {"sinh", FN_ONE, LG_FN_SINH, 1},
    {"cosh", FN_ONE, LG_FN_COSH, 1},   {"tanh", FN_ONE, LG_FN_TANH, 1},
    {"exp", FN_ONE, LG_FN_EXP, 1},     {"log", FN_ONE, LG_FN_LOG, 1},
    {"abs", FN_ONE, LG_FN_ABS, 1},     {"sign", FN_ONE, LG_FN_SIGN, 1},
    {"sqrt", FN_SQRT, LG_FN_SIN, 1},
    {"der", FN_DER, LG_FN_SIN, 1},     {"w", FN_BEAM, LG_FN_SIN, 2},
    {"slope", FN_BEAM, LG_FN_SIN, 2},  {"twist", FN_BEAM, LG_FN_SIN, 2},
};

static const struct function *find_function(const parser *p, const lg_token *t)
{
    for (size_t i = 0; i < sizeof functions / sizeof functions[0]; i++)
        if (tok_is(p, t, functions[i].name)) return &functions[i];
    return NULL;
}

/* args = "(" [ expr { "," expr } ] ")"   (scalars; the first 3 are kept) */
static bool call_args(parser *p, const lg_token *name, lg_ex args[3], int *count)
{
    advance(p);                         /* '(' */
    *count = 0;
    if (p->tok.kind != LG_TK_RPAREN) {
        for (;;) {
            value a;
            if (!expr(p, &a)) return false;
            if (a.dim)
                return error_span(p, a.at, "the arguments of %.*s() are scalars; this is a "
                                           "vector", (int)name->len, tok_text(p, name));
            if (*count < 3) args[*count] = a.c[0];
            if (*count < INT_MAX) (*count)++;
            if (p->tok.kind != LG_TK_COMMA) break;
            advance(p);
        }
    }
    return expect(p, LG_TK_RPAREN, "to close the arguments");
}

static bool apply_function(parser *p, const struct function *f, const lg_token *name,
                           const lg_ex *args, lg_ex *out)
{
    *out = LG_EX_NONE;
    switch (f->kind) {
    case FN_ONE: *out = lg_ex_fn1(p->ar, f->fn, args[0]); break;
    case FN_TWO: *out = lg_ex_fn2(p->ar, f->fn, args[0], args[1]); break;
    case FN_SQRT: *out = lg_ex_sqrt(p->ar, args[0]); break;
    case FN_DER:
        *out = lg_ex_total_dt(p->ar, args[0], (size_t)p->m->ncoords, p->qs, p->vs);
        break;
    case FN_BEAM: *out = LG_EX_NONE; break;
    }
    return built(p, *out, name);
}

/* The beam named by the current token, which is consumed. */
static bool beam_named(parser *p, const char *what, int *index)
{
    lg_token t = p->tok;
    char buf[64];
    if (t.kind != LG_TK_NAME)
        return error_at(p, &t, "expected a beam's name %s, got %s", what,
                        describe(p, &t, buf, sizeof buf));
    const char *s = tok_text(p, &t);
    const name_entry *e = names_find(&p->names, s, t.len);
    if (!e) return error_at(p, &t, "unknown beam '%.*s'", (int)t.len, s);
    if (e->kind != NAME_BEAM)
        return error_at(p, &t, "'%.*s' is %s, not a beam", (int)t.len, s, kind_article(e->kind));
    advance(p);
    *index = e->index;
    return true;
}

/* Where X lies on the beam: the stations must be on it.  A station X/l
 * that is a number, or one of params only (checked at their values now),
 * outside [0, 1] is an error; one that moves (coordinates, t) is not
 * checked. */
static bool station_on_beam(parser *p, const lg_beam *b, lg_ex ratio, const value *X)
{
    if (lg_ex_flags(p->ar, ratio) & ~(unsigned)LG_DEP_PARAM) return true;
    if (!values_cover_symbols(p)) return false;
    double r = lg_ex_eval(p->ar, ratio, p->values);
    if (r >= 0 && r <= 1) return true;
    double l = lg_ex_eval(p->ar, b->length, p->values);
    return error_span(p, X->at, "this position, %g, is not on the beam '%s' (0 <= X <= %g, "
                                "its length)", r * l, b->name, l);
}

/* w(BEAM, X) = sum_n q_n phi_n(X/l), slope(BEAM, X) = sum_n q_n phi_n'(X/l)/l */
static bool beam_field(parser *p, const lg_beam *b, bool slope, const value *X, lg_ex *out,
                       const lg_token *fname)
{
    lg_arena *a = p->ar;
    lg_ex inv_l = lg_ex_powi(a, b->length, -1);
    lg_ex ratio = lg_ex_mul(a, X->c[0], inv_l);
    if (!built(p, ratio, fname) || !station_on_beam(p, b, ratio, X)) return false;
    lg_ex sum = lg_beam_field_ex(a, b->basis, slope ? 1 : 0, ratio, p->qs + b->first_coord);
    *out = slope ? lg_ex_mul(a, sum, inv_l) : sum;
    return built(p, *out, fname);
}

/* beam_call = ( "w" | "slope" ) "(" NAME "," expr ")" */
static bool beam_call(parser *p, const lg_token *fname, value *out)
{
    bool slope = tok_is(p, fname, "slope");
    if (p->m->nbeams == 0)
        return error_at(p, fname, "%s() needs a beam declared with `beam` (%s(BEAM, X)), and "
                                  "none is declared before this line", slope ? "slope" : "w",
                        slope ? "slope" : "w");
    if (p->allow == NUMERIC_ONLY)
        return restricted(p, fname, slope ? "a beam's rotation" : "a beam's deflection");
    advance(p);                         /* '(' */
    int k;
    char what[40];
    snprintf(what, sizeof what, "first in %s()", slope ? "slope" : "w");
    if (!beam_named(p, what, &k)) return false;
    if (!expect(p, LG_TK_COMMA, "after the beam's name (the position X comes next)"))
        return false;
    value X;
    if (!expr(p, &X)) return false;
    if (X.dim) return error_span(p, X.at, "the position on the beam is a scalar; this is a vector");
    if (value_flags(p, &X) & LG_DEP_VEL)
        return error_span(p, X.at, "the position on the beam depends on a velocity; it may "
                                   "depend on params, coordinates and t");
    if (!expect(p, LG_TK_RPAREN, "to close the arguments")) return false;
    lg_ex e;
    if (!beam_field(p, &p->m->beams[k], slope, &X, &e, fname)) return false;
    *out = scalar_value(e, span_from(p, fname));
    return true;
}

/* twist(BEAM, X): a torsion field's angle (parse_lifting.inc) */
static bool twist_call(parser *p, const lg_token *fname, value *out);

/* call = NAME "(" [ expr { "," expr } ] ")" */
static bool call_value(parser *p, value *out)
{
    lg_token name = p->tok;
    const char *s = tok_text(p, &name);
    advance(p);
    const struct function *f = find_function(p, &name);
    if (!f) return error_at(p, &name, "unknown function '%.*s'", (int)name.len, s);
    if (f->kind == FN_BEAM && tok_is(p, &name, "twist")) return twist_call(p, &name, out);
    if (f->kind == FN_BEAM) return beam_call(p, &name, out);
    lg_ex args[3];
    int count;
    if (!call_args(p, &name, args, &count)) return false;
    if (count != f->arity)
        return error_at(p, &name, "%s takes %d argument%s, got %d", f->name, f->arity,
                        f->arity == 1 ? "" : "s", count);
    lg_ex e;
    if (!apply_function(p, f, &name, args, &e)) return false;
    *out = scalar_value(e, span_from(p, &name));
    return true;
}

/* ---- parentheses and vectors ------------------------------------------------ */

/* group = "(" expr ")" | "(" expr "," expr [ "," expr ] ")"
 * The '(' is ambiguous until the first expression is read: then ')' makes
 * it a parenthesized expression and ',' a vector. */
static bool group_value(parser *p, value *out)
{
    lg_token open = p->tok;
    advance(p);
    value first;
    if (!expr(p, &first)) return false;
    if (p->tok.kind != LG_TK_COMMA) {
        if (!expect(p, LG_TK_RPAREN, "to close the '('")) return false;
        *out = first;
        out->at = span_from(p, &open);
        return true;
    }
    value v = {0, {LG_EX_NONE, LG_EX_NONE, LG_EX_NONE}, -1, first.at};
    int count = 0;
    for (value c = first;;) {
        if (c.dim) return error_span(p, c.at, "a vector's components are scalars; this is a vector");
        if (count < 3) v.c[count] = c.c[0];
        if (count < INT_MAX) count++;
        if (p->tok.kind != LG_TK_COMMA) break;
        advance(p);
        if (!expr(p, &c)) return false;
    }
    if (!expect(p, LG_TK_RPAREN, "to close the vector")) return false;
    v.at = span_from(p, &open);
    if (count > 3) return error_span(p, v.at, "a vector has 2 or 3 components, got %d", count);
    v.dim = count;
    *out = v;
    return true;
}

/* primary = NUMBER | name | velocity | call | group */
static bool primary(parser *p, value *out)
{
    lg_token t = p->tok;
    bool ok;
    switch (t.kind) {
    case LG_TK_NUMBER:
        advance(p);
        *out = scalar_value(lg_ex_num(p->ar, t.number), span_from(p, &t));
        ok = built(p, out->c[0], &t);
        break;
    case LG_TK_NAME:
        ok = peek(p)->kind == LG_TK_LPAREN ? call_value(p, out) : name_value(p, out);
        break;
    case LG_TK_VELOCITY: ok = velocity_value(p, out); break;
    case LG_TK_LPAREN: ok = group_value(p, out); break;
    default: {
        char buf[64];
        return error_at(p, &t, "expected an expression, got %s", describe(p, &t, buf, sizeof buf));
    }
    }
    if (ok) {
        note_velocity(p, out);
        note_value(p, out);
    }
    return ok;
}

/* ---- operators ------------------------------------------------------------------ */

typedef enum binop { OP_ADD, OP_SUB, OP_MUL, OP_DIV, OP_POW, OP_NONE } binop;

static const struct {
    int left, right;
} priority[] = {
    {10, 10}, {10, 10},     /* + -  */
    {11, 11}, {11, 11},     /* * /  */
    {14, 13},               /* ^ (right associative) */
};
#define UNARY_PRIORITY 12   /* above * /, below ^: -x^2 = -(x^2) */

static binop binop_of(lg_tok_kind k)
{
    switch (k) {
    case LG_TK_PLUS: return OP_ADD;
    case LG_TK_MINUS: return OP_SUB;
    case LG_TK_STAR: return OP_MUL;
    case LG_TK_SLASH: return OP_DIV;
    case LG_TK_CARET: return OP_POW;
    default: return OP_NONE;
    }
}

static bool negate(parser *p, value *v, const lg_token *op)
{
    for (int i = 0; i < (v->dim ? v->dim : 1); i++) {
        v->c[i] = lg_ex_neg(p->ar, v->c[i]);
        if (!built(p, v->c[i], op)) return false;
    }
    v->point = -1;
    return true;
}

static bool power(parser *p, value *base, const lg_token *op, const value *expo)
{
    if (base->dim || expo->dim)
        return error_at(p, op, "'^' needs scalars; its %s is a vector",
                        base->dim ? "base" : "exponent");
    base->c[0] = lg_ex_pow(p->ar, base->c[0], expo->c[0]);
    base->point = -1;
    return built(p, base->c[0], op);
}

/* A run of operands joined by + and - (a sum) or by * and / (a product),
 * collected on p->stack from `base` and built once at the end. */
typedef enum run_kind { RUN_NONE, RUN_SUM, RUN_PRODUCT } run_kind;

typedef struct run {
    run_kind kind;
    size_t base;                /* first entry on p->stack */
    size_t n;                   /* operands (a sum's vector operand takes dim entries) */
    int dim;                    /* sum: every operand's; product: the vector factor's or 0 */
    lg_ex vec[3];               /* product: the vector factor */
    lg_token first_op;          /* where a failure of the final build is reported */
    span at;
    size_t end;                 /* where its last operand ends (0: none yet) */
} run;

static bool push_components(parser *p, const value *v)
{
    for (int i = 0; i < (v->dim ? v->dim : 1); i++)
        if (!push_ex(p, &p->stack, v->c[i])) return false;
    return true;
}

static void run_start(parser *p, run *r, run_kind kind, const value *first, const lg_token *op)
{
    *r = (run){kind, p->stack.n, 0, 0, {0, 0, 0}, *op, first->at, 0};
}

static bool run_add_term(parser *p, run *r, binop op, const lg_token *optok, value *w)
{
    if (r->n > 0 && w->dim != r->dim) {
        if (r->dim && w->dim)
            return error_at(p, optok, "cannot %s a %d-D and a %d-D vector",
                            op == OP_ADD ? "add" : "subtract", r->dim, w->dim);
        return error_at(p, optok, "cannot %s a scalar and a vector",
                        op == OP_ADD ? "add" : "subtract");
    }
    if (op == OP_SUB && !negate(p, w, optok)) return false;
    if (op == OP_SUB) note_value(p, w);
    r->dim = w->dim;
    r->n++;
    return push_components(p, w);
}

static bool run_add_factor(parser *p, run *r, binop op, const lg_token *optok, value *w)
{
    if (op == OP_DIV) {
        if (w->dim) return error_at(p, optok, "cannot divide by a vector");
        w->c[0] = lg_ex_powi(p->ar, w->c[0], -1);
        if (!built(p, w->c[0], optok)) return false;
    }
    if (w->dim) {
        if (r->dim)
            return error_at(p, optok, "cannot multiply two vectors (there is no dot or cross "
                                      "product in the language)");
        r->dim = w->dim;
        memcpy(r->vec, w->c, sizeof r->vec);
        return true;
    }
    r->n++;
    return push_ex(p, &p->stack, w->c[0]);
}

/* Builds component i of a sum of vectors: its terms are every dim-th entry. */
static lg_ex sum_component(parser *p, const run *r, int i)
{
    size_t top = p->stack.n;
    for (size_t k = 0; k < r->n; k++)
        if (!push_ex(p, &p->stack, p->stack.v[r->base + k * (size_t)r->dim + (size_t)i]))
            return LG_EX_NONE;
    lg_ex e = lg_ex_sum(p->ar, r->n, p->stack.v + top);
    p->stack.n = top;
    return e;
}

static lg_ex product_component(parser *p, const run *r, int i)
{
    if (!push_ex(p, &p->stack, r->vec[i])) return LG_EX_NONE;
    lg_ex e = lg_ex_product(p->ar, r->n + 1, p->stack.v + r->base);
    p->stack.n--;
    return e;
}

/* Builds the run into *v and pops its operands. */
static bool run_finish(parser *p, run *r, value *v)
{
    if (r->kind == RUN_NONE) return true;
    value out = {r->dim, {LG_EX_NONE, LG_EX_NONE, LG_EX_NONE}, -1, r->at};
    bool ok = true;
    if (r->kind == RUN_SUM && r->dim == 0) {
        out.c[0] = lg_ex_sum(p->ar, r->n, p->stack.v + r->base);
        ok = built(p, out.c[0], &r->first_op);
    } else if (r->kind == RUN_PRODUCT && r->dim == 0) {
        out.c[0] = lg_ex_product(p->ar, r->n, p->stack.v + r->base);
        ok = built(p, out.c[0], &r->first_op);
    } else {
        for (int i = 0; ok && i < r->dim; i++) {
            out.c[i] = r->kind == RUN_SUM ? sum_component(p, r, i) : product_component(p, r, i);
            ok = !p->nomem && built(p, out.c[i], &r->first_op);
        }
    }
    p->stack.n = r->base;
    r->kind = RUN_NONE;
    /* r->end, not prev_end: a run finished because an operator of another
     * kind came (a*b + c) ends before that operator's right operand. */
    out.at.end = r->end > out.at.pos ? r->end : p->prev_end;
    if (ok) {
        *v = out;
        note_value(p, v);
    }
    return ok;
}

/* Joins `w` to the left operand `v` (or to the run in progress) with op. */
static bool combine(parser *p, run *r, value *v, binop op, const lg_token *optok, value *w)
{
    run_kind kind = op == OP_ADD || op == OP_SUB ? RUN_SUM
                  : op == OP_MUL || op == OP_DIV ? RUN_PRODUCT : RUN_NONE;
    if (r->kind != kind && !run_finish(p, r, v)) return false;
    if (kind == RUN_NONE) {
        if (!power(p, v, optok, w)) return false;
        v->at.end = p->prev_end;
        note_value(p, v);
        return true;
    }
    if (r->kind == RUN_NONE) {
        run_start(p, r, kind, v, optok);
        bool ok = kind == RUN_SUM ? run_add_term(p, r, OP_ADD, optok, v)
                                  : run_add_factor(p, r, OP_MUL, optok, v);
        if (!ok) return false;
    }
    bool ok = kind == RUN_SUM ? run_add_term(p, r, op, optok, w)
                              : run_add_factor(p, r, op, optok, w);
    r->end = p->prev_end;
    return ok;
}

static bool subexpr(parser *p, int limit, value *out);

/* subexpr = ( "-" subexpr | primary ) { binop subexpr }
 * where each binop's right operand is parsed at its right priority, so
 * the loop here sees only operators that bind looser than `limit`. */
static bool subexpr_body(parser *p, int limit, value *out)
{
    value v;
    if (p->tok.kind == LG_TK_MINUS) {
        lg_token minus = p->tok;
        advance(p);
        if (!subexpr(p, UNARY_PRIORITY, &v) || !negate(p, &v, &minus)) return false;
        v.at = span_from(p, &minus);
        note_value(p, &v);
    } else if (!primary(p, &v)) {
        return false;
    }
    run r = {RUN_NONE, 0, 0, 0, {0, 0, 0}, p->tok, v.at, 0};
    for (binop op; (op = binop_of(p->tok.kind)) != OP_NONE && priority[op].left > limit;) {
        lg_token optok = p->tok;
        advance(p);
        value w;
        if (!subexpr(p, priority[op].right, &w) || !combine(p, &r, &v, op, &optok, &w)) {
            if (r.kind != RUN_NONE) p->stack.n = r.base;
            return false;
        }
    }
    if (!run_finish(p, &r, &v)) return false;
    *out = v;
    return true;
}

static bool subexpr(parser *p, int limit, value *out)
{
    if (p->depth >= MAX_DEPTH)
        return error_at(p, &p->tok, "expression nested too deeply (more than %d levels)",
                        MAX_DEPTH);
    p->depth++;
    bool ok = subexpr_body(p, limit, out);
    p->depth--;
    return ok;
}

/* expr = subexpr */
static bool expr(parser *p, value *out) { return subexpr(p, 0, out); }

/* An expression in a statement: resets the per-expression state first. */
static bool statement_expr(parser *p, restriction allow, const char *what, value *out)
{
    p->allow = allow;
    p->what = what;
    p->vel_seen = false;
    bool ok = expr(p, out);
    p->allow = ANY_NAME;
    return ok;
}

static bool scalar_expr(parser *p, restriction allow, const char *what, lg_ex *out, span *at)
{
    value v;
    if (!statement_expr(p, allow, what, &v)) return false;
    if (at) *at = v.at;
    if (v.dim && v.point >= 0)
        return error_span(p, v.at, "'%s' is a point (a vector); %s is a scalar",
                          p->m->points[v.point].name, what);
    if (v.dim) return error_span(p, v.at, "%s is a scalar, but this is a %d-D vector", what, v.dim);
    *out = v.c[0];
    return true;
}

static bool vector_expr(parser *p, const char *what, value *out)
{
    if (!statement_expr(p, ANY_NAME, what, out)) return false;
    if (!out->dim)
        return error_span(p, out->at, "%s is a vector, such as (x, y) or a point's name; "
                                      "this is a scalar", what);
    return true;
}

/* The model's vectors are all 2-D or all 3-D: the first one decides.
 * `what` names this vector ("this point"), `first` the same kind of
 * vector when it is the first one ("the point"). */
static bool check_dimension(parser *p, const value *v, const char *what, const char *first)
{
    if (p->dim == 0) {
        p->dim = v->dim;
        p->dim_loc = (lg_loc){v->at.line, v->at.col};
        p->dim_what = first;
        return true;
    }
    if (v->dim == p->dim) return true;
    return error_span(p, v->at, "%s is %d-D, but %s at %d:%d is %d-D: a model's vectors are "
                                "all 2-D or all 3-D", what, v->dim, p->dim_what,
                      p->dim_loc.line, p->dim_loc.col, p->dim);
}

static bool no_velocity(parser *p, unsigned flags, span whole, const char *rule)
{
    if (!(flags & LG_DEP_VEL)) return true;
    return error_span(p, p->vel_seen ? p->vel_at : whole, "%s", rule);
}

/* ---------------------------------------------------------------------------
 * Declarations.
 * ------------------------------------------------------------------------- */

/* The current token must be a NAME that may be declared; it is consumed. */
static bool declared_name(parser *p, const char *what, lg_token *out)
{
    lg_token t = p->tok;
    char buf[64];
    if (t.kind != LG_TK_NAME)
        return error_at(p, &t, "expected the name of %s, got %s", what,
                        describe(p, &t, buf, sizeof buf));
    const char *s = tok_text(p, &t);
    if (tok_is(p, &t, "t") || tok_is(p, &t, "pi"))
        return error_at(p, &t, "'%.*s' is reserved (%s) and cannot be declared", (int)t.len, s,
                        s[0] == 't' ? "time" : "the number pi");
    const name_entry *e = names_find(&p->names, s, t.len);
    if (e)
        return error_at(p, &t, "'%.*s' is already declared, as %s at %d:%d", (int)t.len, s,
                        kind_article(e->kind), e->line, e->col);
    advance(p);
    *out = t;
    return true;
}

static bool add_name_text(parser *p, const char *s, size_t len, lg_loc at, name_kind kind,
                          int index, lg_ex ex)
{
    name_entry e = {(char *)s, len, kind, index, ex, at.line, at.col};
    return names_add(&p->names, e) || out_of_memory(p);
}

static bool add_name(parser *p, const lg_token *t, name_kind kind, int index, lg_ex ex)
{
    return add_name_text(p, tok_text(p, t), t->len, (lg_loc){t->line, t->col}, kind, index, ex);
}

static char *copy_token(parser *p, const lg_token *t, const char *suffix)
{
    size_t n = strlen(suffix);
    char *s = lg_malloc(t->len + n + 1);
    if (!s) {
        p->nomem = true;
        return NULL;
    }
    memcpy(s, tok_text(p, t), t->len);
    memcpy(s + t->len, suffix, n + 1);
    return s;
}

/* UNIT: parses the text between the brackets; *scale is its factor to SI.
 * A unit error is reported at the column of the offending part. */
static bool unit_of(parser *p, const lg_token *u, double *scale, char **text)
{
    size_t n;
    const char *s = lg_lex_unit_text(&p->lx, u, &n);
    size_t lead = 0;                    /* [ kg ] is [kg] */
    while (lead < n && (s[lead] == ' ' || s[lead] == '\t')) lead++;
    s += lead;
    n -= lead;
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t')) n--;
    lg_unit unit;
    int off = 0;
    char msg[256];
    lg_unit_status st = lg_unit_parse(s, n, &unit, &off, msg, sizeof msg);
    if (st != LG_UNIT_OK) {
        if (off < 0 || (size_t)off > n) off = 0;
        lg_token at = *u;
        size_t col = (size_t)u->col + 1 + lead + (size_t)off;
        at.col = col > INT_MAX ? INT_MAX : (int)col;
        at.pos = u->pos + 1 + lead + (size_t)off;
        at.len = 1;
        return error_at(p, &at, "in the unit [%.*s]: %s", (int)(n > 60 ? 60 : n), s, msg);
    }
    *scale = unit.scale;
    *text = lg_strndup(s, n);
    return *text || out_of_memory(p);
}

/* The value of a numeric expression (numbers and params), checked finite. */
static bool numeric_value(parser *p, lg_ex e, span at, const char *what, double *out)
{
    if (!values_cover_symbols(p)) return false;
    double v = lg_ex_eval(p->ar, e, p->values);
    /* lg_ex_eval gives NaN for anything non-finite, so the cause is a guess */
    if (!isfinite(v))
        return error_span(p, at, "%s is not a finite number (a division by zero, an overflow, "
                                 "or the log or square root of a negative number)", what);
    *out = v;
    return true;
}

/* An expression that defines `name`, which may not refer to itself. */
static bool defining_expr(parser *p, const lg_token *name, restriction allow,
                          const char *what, lg_ex *out, span *at)
{
    p->defining = tok_text(p, name);
    p->defining_len = name->len;
    bool ok = scalar_expr(p, allow, what, out, at);
    p->defining = NULL;
    return ok;
}

/* The unit after a param's value (the current token). */
static bool param_unit(parser *p, lg_ex def, double *scale, char **unit)
{
    lg_token u = p->tok;
    advance(p);
    if (!unit_of(p, &u, scale, unit)) return false;
    if (*scale == 1.0 || !(lg_ex_flags(p->ar, def) & LG_DEP_PARAM)) return true;
    lg_free(*unit);
    *unit = NULL;
    return error_at(p, &u, "a unit with a scale (this one is %g in SI) cannot follow an "
                           "expression of params, which are in SI already: give the value "
                           "as a number, or in SI units", *scale);
}

static bool param_value(parser *p, const lg_token *name, lg_ex def, span at, double scale,
                        double *out)
{
    char what[300];
    snprintf(what, sizeof what, "the value of '%.*s'", (int)name->len, tok_text(p, name));
    double v = 0.0;
    if (!numeric_value(p, def, at, what, &v)) return false;
    if (!isfinite(v * scale)) return error_span(p, at, "%s in SI units overflows", what);
    *out = v * scale;
    return true;
}

/* Appends the param to the model (which then owns `unit`) and declares it. */
static bool add_param(parser *p, const lg_token *name, lg_ex def, double si, double scale,
                      char *unit)
{
    lg_model *m = p->m;
    if (!grow_int((void **)&m->params, &p->capparams, m->nparams + 1, sizeof *m->params)) {
        lg_free(unit);
        return out_of_memory(p);
    }
    int k = m->nparams++;
    lg_param *pa = &m->params[k];
    *pa = (lg_param){copy_token(p, name, ""), LG_EX_NONE, def, si, scale, unit, false,
                     {name->line, name->col}};
    if (!pa->name) return false;
    pa->sym = lg_sym(p->ar, pa->name, LG_SYM_PARAM, k);
    if (!built(p, pa->sym, name) || !values_cover_symbols(p)) return false;
    p->values[lg_sym_number(p->ar, pa->sym)] = si;
    return add_name(p, name, NAME_PARAM, k, pa->sym);
}

/* param_item = NAME "=" expr [ UNIT ] */
static bool param_item(parser *p)
{
    lg_token name;
    if (!declared_name(p, "a param", &name)) return false;
    if (!expect(p, LG_TK_EQUALS, "after the param's name")) return false;
    lg_ex def;
    span at;
    if (!defining_expr(p, &name, NUMERIC_ONLY, "a param's value", &def, &at)) return false;
    double scale = 1.0, si = 0.0;
    char *unit = NULL;
    if (p->tok.kind == LG_TK_UNIT && !param_unit(p, def, &scale, &unit)) return false;
    if (!param_value(p, &name, def, at, scale, &si)) {
        lg_free(unit);
        return false;
    }
    return add_param(p, &name, def, si, scale, unit);
}

/* param_stmt = "param" param_item { "," param_item } */
static bool param_stmt(parser *p, const lg_token *kw)
{
    (void)kw;
    for (;;) {
        if (!param_item(p)) return false;
        if (p->tok.kind != LG_TK_COMMA) return true;
        advance(p);
    }
}

/* let_stmt = "let" NAME "=" expr */
static bool let_stmt(parser *p, const lg_token *kw)
{
    (void)kw;
    lg_token name;
    if (!declared_name(p, "a let", &name)) return false;
    if (!expect(p, LG_TK_EQUALS, "after the let's name")) return false;
    lg_ex e;
    return defining_expr(p, &name, ANY_NAME, "a let", &e, NULL) &&
           add_name(p, &name, NAME_LET, 0, e);
}

/* Grows the per-coordinate arrays together (the model's and der()'s). */
static bool grow_coords(parser *p, int need)
{
    if (need <= p->capcoords) return true;
    if (p->capcoords > INT_MAX / 2) return out_of_memory(p);
    int nc = p->capcoords ? 2 * p->capcoords : 8;
    lg_coord *c = lg_realloc(p->m->coords, (size_t)nc * sizeof *c);
    if (!c) return out_of_memory(p);
    p->m->coords = c;
    lg_ex *q = lg_realloc(p->qs, (size_t)nc * sizeof *q);
    if (!q) return out_of_memory(p);
    p->qs = q;
    lg_ex *v = lg_realloc(p->vs, (size_t)nc * sizeof *v);
    if (!v) return out_of_memory(p);
    p->vs = v;
    bool *b = lg_realloc(p->initialized, 2 * (size_t)nc * sizeof *b);
    if (!b) return out_of_memory(p);
    p->initialized = b;
    p->capcoords = nc;
    return true;
}

/* The unit after a coordinate's name (the current token). */
static bool coord_unit(parser *p, char **unit)
{
    lg_token u = p->tok;
    advance(p);
    double scale;
    if (!unit_of(p, &u, &scale, unit)) return false;
    if (scale == 1.0) return true;
    lg_free(*unit);
    *unit = NULL;
    size_t n;
    const char *text = lg_lex_unit_text(&p->lx, &u, &n);
    return error_at(p, &u, "a coordinate's unit must be coherent SI, such as m or rad (the "
                           "equations are in SI), but 1 %.*s is %g in SI units",
                    (int)(n > 60 ? 60 : n), text, scale);
}

static char *concat(parser *p, const char *s, size_t n, const char *suffix)
{
    size_t ns = strlen(suffix);
    char *r = lg_malloc(n + ns + 1);
    if (!r) {
        p->nomem = true;
        return NULL;
    }
    memcpy(r, s, n);
    memcpy(r + n, suffix, ns + 1);
    return r;
}

/* Appends coordinate k named s[0..n) with its symbols q and q' (the model
 * then owns `unit`); `beam` is the beam it belongs to, or -1. */
static bool add_coord_text(parser *p, const char *s, size_t n, lg_loc at, char *unit, int beam,
                           const lg_token *where)
{
    lg_model *m = p->m;
    int k = m->ncoords;
    if (!grow_coords(p, k + 1)) {
        lg_free(unit);
        return false;
    }
    lg_coord c = {concat(p, s, n, ""), LG_EX_NONE, LG_EX_NONE, unit, at, 0.0, 0.0, beam};
    char *vname = concat(p, s, n, "'");
    bool ok = c.name && vname;
    if (ok) {
        c.q = lg_sym(p->ar, c.name, LG_SYM_COORD, k);
        c.v = lg_sym(p->ar, vname, LG_SYM_VEL, k);
        ok = built(p, c.q, where) && built(p, c.v, where);
    }
    lg_free(vname);
    if (!ok) {
        lg_free(c.name);
        lg_free(c.unit);
        return false;
    }
    m->coords[k] = c;
    m->ncoords++;
    p->qs[k] = c.q;
    p->vs[k] = c.v;
    p->initialized[2 * k] = p->initialized[2 * k + 1] = false;
    return add_name_text(p, c.name, n, at, NAME_COORD, k, c.q);
}

static bool add_coord(parser *p, const lg_token *name, char *unit)
{
    return add_coord_text(p, tok_text(p, name), name->len, (lg_loc){name->line, name->col}, unit,
                          -1, name);
}

/* coord_item = NAME [ UNIT ] */
static bool coord_item(parser *p)
{
    lg_token name;
    if (!declared_name(p, "a coordinate", &name)) return false;
    if (p->m->ncoords >= LG_MAX_COORDS)
        return error_at(p, &name, "too many coordinates (the limit is %d)", LG_MAX_COORDS);
    char *unit = NULL;
    if (p->tok.kind == LG_TK_UNIT && !coord_unit(p, &unit)) return false;
    return add_coord(p, &name, unit);
}

/* coord_stmt = "coord" coord_item { "," coord_item } */
static bool coord_stmt(parser *p, const lg_token *kw)
{
    (void)kw;
    p->saw_coord = true;
    for (;;) {
        if (!coord_item(p)) return false;
        if (p->tok.kind != LG_TK_COMMA) return true;
        advance(p);
    }
}

/* ---- energies and forces -------------------------------------------------- */

static bool energy(parser *p, const lg_token *kw, ex_list *terms, lg_loc *first,
                   const char *what, const char *velocity_rule)
{
    lg_ex e;
    span at;
    if (!scalar_expr(p, ANY_NAME, what, &e, &at)) return false;
    if (velocity_rule && !no_velocity(p, lg_ex_flags(p->ar, e), at, velocity_rule))
        return false;
    if (first->line == 0) *first = (lg_loc){kw->line, kw->col};
    lg_term_kind kind = terms == &p->T ? LG_TERM_KINETIC
                        : terms == &p->V ? LG_TERM_POTENTIAL : LG_TERM_DISSIPATION;
    return push_ex(p, terms, e) && note_term(p, kind, -1, e, at);
}

/* kinetic_stmt = "kinetic" expr */
static bool kinetic_stmt(parser *p, const lg_token *kw)
{
    return energy(p, kw, &p->T, &p->m->kinetic_loc, "the kinetic energy", NULL);
}

/* potential_stmt = "potential" expr   (no velocities) */
static bool potential_stmt(parser *p, const lg_token *kw)
{
    return energy(p, kw, &p->V, &p->m->potential_loc, "the potential",
                  "the potential depends on a velocity, but V is a function of position "
                  "only (velocity terms belong in kinetic, dissipation or force)");
}

/* dissipation_stmt = "dissipation" expr */
static bool dissipation_stmt(parser *p, const lg_token *kw)
{
    return energy(p, kw, &p->D, &p->m->dissipation_loc, "the dissipation function", NULL);
}

/* The coordinate named by the current NAME token, for `force` and `init`. */
static bool coordinate_named(parser *p, const lg_token *t, size_t n, const char *what, int *k)
{
    const char *s = tok_text(p, t);
    const name_entry *e = names_find(&p->names, s, n);
    if (!e) return error_at(p, t, "%s unknown coordinate '%.*s'", what, (int)n, s);
    if (e->kind != NAME_COORD)
        return error_at(p, t, "%s '%.*s', which is %s, not a coordinate", what, (int)n, s,
                        kind_article(e->kind));
    *k = e->index;
    return true;
}

/* force_stmt = "force" NAME ":" expr */
static bool force_stmt(parser *p, const lg_token *kw)
{
    (void)kw;
    lg_token t = p->tok;
    char buf[64];
    int k;
    if (t.kind != LG_TK_NAME)
        return error_at(p, &t, "expected a coordinate's name after 'force', got %s",
                        describe(p, &t, buf, sizeof buf));
    if (!coordinate_named(p, &t, t.len, "force on", &k)) return false;
    advance(p);
    if (!expect(p, LG_TK_COLON, "after the force's coordinate")) return false;
    lg_ex e;
    span at;
    if (!scalar_expr(p, ANY_NAME, "a generalized force", &e, &at)) return false;
    if (!grow_size((void **)&p->forces, &p->capforces, p->nforces + 1, sizeof *p->forces))
        return out_of_memory(p);
    p->forces[p->nforces++] = (force_item){k, e};
    return note_term(p, LG_TERM_FORCE, k, e, at);
}

/* ---- points, masses, gravity, loads ------------------------------------------ */

/* point_stmt = "point" NAME "=" expr   (a vector of coordinates and t) */
static bool point_stmt(parser *p, const lg_token *kw)
{
    (void)kw;
    lg_token name;
    if (!declared_name(p, "a point", &name)) return false;
    if (!expect(p, LG_TK_EQUALS, "after the point's name")) return false;
    value v;
    p->defining = tok_text(p, &name);
    p->defining_len = name.len;
    bool ok = vector_expr(p, "a point's position", &v);
    p->defining = NULL;
    if (!ok || !no_velocity(p, value_flags(p, &v), v.at,
                            "a point's position depends on a velocity, but it may depend on "
                            "the coordinates and t only") ||
        !check_dimension(p, &v, "this point", "the point"))
        return false;
    lg_model *m = p->m;
    if (!grow_int((void **)&m->points, &p->cappoints, m->npoints + 1, sizeof *m->points))
        return out_of_memory(p);
    lg_point pt = {copy_token(p, &name, ""), {v.dim, {v.c[0], v.c[1], v.c[2]}},
                   {name.line, name.col}};
    if (!pt.name) return false;
    m->points[m->npoints] = pt;
    return add_name(p, &name, NAME_POINT, m->npoints++, LG_EX_NONE);
}

/* at_point = "at" NAME   (a declared point) */
static bool at_point(parser *p, const char *what, int *k)
{
    char buf[64];
    if (!tok_is(p, &p->tok, "at"))
        return error_at(p, &p->tok, "expected 'at' and a point after the %s, got %s", what,
                        describe(p, &p->tok, buf, sizeof buf));
    advance(p);
    lg_token t = p->tok;
    if (t.kind != LG_TK_NAME)
        return error_at(p, &t, "expected a point's name after 'at', got %s",
                        describe(p, &t, buf, sizeof buf));
    const char *s = tok_text(p, &t);
    const name_entry *e = names_find(&p->names, s, t.len);
    if (!e) return error_at(p, &t, "%s at unknown point '%.*s'", what, (int)t.len, s);
    if (e->kind != NAME_POINT)
        return error_at(p, &t, "%s at '%.*s', which is %s, not a point", what, (int)t.len, s,
                        kind_article(e->kind));
    advance(p);
    *k = e->index;
    return true;
}

/* mass_stmt = "mass" expr "at" NAME */
static bool mass_stmt(parser *p, const lg_token *kw)
{
    lg_ex mass;
    int k;
    if (!scalar_expr(p, ANY_NAME, "a mass", &mass, NULL) || !at_point(p, "mass", &k))
        return false;
    lg_model *m = p->m;
    if (!grow_int((void **)&m->masses, &p->capmasses, m->nmasses + 1, sizeof *m->masses))
        return out_of_memory(p);
    m->masses[m->nmasses++] = (lg_mass){mass, k, {kw->line, kw->col}};
    return true;
}

/* gravity_stmt = "gravity" expr   (a vector, at most once) */
static bool gravity_stmt(parser *p, const lg_token *kw)
{
    lg_model *m = p->m;
    if (m->has_gravity)
        return error_at(p, kw, "gravity is already given at %d:%d (at most one gravity "
                               "statement)", p->gravity_loc.line, p->gravity_loc.col);
    value v;
    if (!vector_expr(p, "gravity", &v) ||
        !no_velocity(p, value_flags(p, &v), v.at,
                     "gravity depends on a velocity, but it adds to the potential, a "
                     "function of position only") ||
        !check_dimension(p, &v, "gravity", "gravity"))
        return false;
    m->has_gravity = true;
    m->gravity = (lg_vec){v.dim, {v.c[0], v.c[1], v.c[2]}};
    p->gravity_loc = (lg_loc){kw->line, kw->col};
    m->gravity_loc = (lg_loc){v.at.line, v.at.col};
    return true;
}

/* load_stmt = "load" expr "at" NAME */
static bool load_stmt(parser *p, const lg_token *kw)
{
    value v;
    int k;
    if (!vector_expr(p, "a load", &v) || !check_dimension(p, &v, "this load", "the load") ||
        !at_point(p, "load", &k))
        return false;
    lg_model *m = p->m;
    if (!grow_int((void **)&m->loads, &p->caploads, m->nloads + 1, sizeof *m->loads))
        return out_of_memory(p);
    m->loads[m->nloads++] = (lg_load){{v.dim, {v.c[0], v.c[1], v.c[2]}}, k, {kw->line, kw->col}};
    return true;
}

/* ---- initial values ------------------------------------------------------------ */

/* init_item = ( NAME | NAME "'" ) "=" expr   (numbers and params) */
static bool init_item(parser *p)
{
    lg_token t = p->tok;
    char buf[64];
    if (t.kind != LG_TK_NAME && t.kind != LG_TK_VELOCITY)
        return error_at(p, &t, "expected a coordinate (q) or a velocity (q') to initialize, "
                               "got %s", describe(p, &t, buf, sizeof buf));
    bool velocity = t.kind == LG_TK_VELOCITY;
    int k;
    if (!coordinate_named(p, &t, velocity ? t.len - 1 : t.len, "init of", &k)) return false;
    if (p->initialized[2 * k + velocity])
        return error_at(p, &t, "'%.*s' is already initialized", (int)t.len, tok_text(p, &t));
    advance(p);
    if (!expect(p, LG_TK_EQUALS, "after the name to initialize")) return false;
    lg_ex e;
    span at;
    double x = 0.0;
    if (!scalar_expr(p, NUMERIC_ONLY, "an initial value", &e, &at) ||
        !numeric_value(p, e, at, "the initial value", &x))
        return false;
    lg_model *m = p->m;
    if (!grow_int((void **)&m->inits, &p->capinits, m->ninits + 1, sizeof *m->inits))
        return out_of_memory(p);
    m->inits[m->ninits++] = (lg_init_item){k, velocity, e, {t.line, t.col}};
    if (velocity) m->coords[k].v0 = x;
    else m->coords[k].q0 = x;
    p->initialized[2 * k + velocity] = true;
    return true;
}

/* init_stmt = "init" init_item { "," init_item } */
static bool init_stmt(parser *p, const lg_token *kw)
{
    (void)kw;
    for (;;) {
        if (!init_item(p)) return false;
        if (p->tok.kind != LG_TK_COMMA) return true;
        advance(p);
    }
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
static lg_ex beam_x_symbol(parser *p) { return lg_sym(p->ar, "x@beam", LG_SYM_OTHER, 0); }

/* An expression in which `x` is the position along the beam. */
static bool beam_expr(parser *p, restriction allow, const char *what, lg_ex *out)
{
    p->beam_x = beam_x_symbol(p);
    bool ok = built(p, p->beam_x, &p->tok) && scalar_expr(p, allow, what, out, NULL);
    p->beam_x = LG_EX_NONE;
    return ok;
}

static bool beam_length(parser *p, lg_ex *out)
{
    span at;
    double l = 0;
    if (!scalar_expr(p, NUMERIC_ONLY, "a beam's length", out, &at) ||
        !numeric_value(p, *out, at, "the beam's length", &l))
        return false;
    if (l > 0) return true;
    return error_span(p, at, "a beam's length must be positive, not %g", l);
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
                         tok_text(p, &p->tok));
        n = w < 0 || (size_t)w >= sizeof text - n ? sizeof text - 1 : n + (size_t)w;
        advance(p);
        if (p->tok.kind != LG_TK_MINUS || peek(p)->kind != LG_TK_NAME) break;
        advance(p);
    }
    int s = n ? lg_beam_support_lookup(text, n) : -1;
    if (s >= 0) {
        *out = s;
        return true;
    }
    char buf[64];
    return error_span(p, span_from(p, &first), "expected a support, the end at x = 0 first: "
                      "clamped-free, free-clamped, pinned-pinned, clamped-clamped, "
                      "clamped-pinned, pinned-clamped or free-free; got %s",
                      n ? text : describe(p, &first, buf, sizeof buf));
}

static bool beam_modes(parser *p, int *out)
{
    lg_token t = p->tok;
    char buf[64];
    if (t.kind != LG_TK_NUMBER || t.number != floor(t.number) || t.number < 1 ||
        t.number > LG_BEAM_MAX_MODES)
        return error_at(p, &t, "the number of modes is a whole number from 1 to %d; got %s",
                        LG_BEAM_MAX_MODES, describe(p, &t, buf, sizeof buf));
    advance(p);
    *out = (int)t.number;
    return true;
}

static bool beam_basis(parser *p, int *out)
{
    lg_token t = p->tok;
    char buf[64];
    int k = t.kind == LG_TK_NAME ? lg_beam_kind_lookup(tok_text(p, &t), t.len) : -1;
    if (k < 0)
        return error_at(p, &t, "expected a basis (normal, sine or polynomial), got %s",
                        describe(p, &t, buf, sizeof buf));
    advance(p);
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
        if (tok_is(p, &key, beam_keys[i])) k = i;
    if (k < 0)
        return error_at(p, &key, "expected a beam property (length, mass, EI, support, modes "
                                 "or basis), got %s", describe(p, &key, buf, sizeof buf));
    if (b->have[k]) return error_at(p, &key, "the beam's %s is already given", beam_keys[k]);
    advance(p);
    if (!expect(p, LG_TK_EQUALS, "after the beam property's name")) return false;
    b->have[k] = true;
    b->at[k] = p->tok;
    switch (k) {
    case KEY_LENGTH: return beam_length(p, &b->length);
    case KEY_MASS:
        return beam_expr(p, NUMERIC_ONLY, "a beam's mass per unit length", &b->mass);
    case KEY_EI: return beam_expr(p, NUMERIC_ONLY, "a beam's bending stiffness EI", &b->EI);
    case KEY_SUPPORT: return beam_support(p, &b->support);
    case KEY_MODES: return beam_modes(p, &b->nmodes);
    default: return beam_basis(p, &b->kind);
    }
}

/* A failure of beam.c: the arena's error, memory, or a message. */
static bool beam_failure(parser *p, const lg_token *at, const char *name, const char *msg)
{
    if (lg_ex_error(p->ar) != LG_EX_OK) return built(p, LG_EX_NONE, at);
    if (strstr(msg, "out of memory")) return out_of_memory(p);
    return error_at(p, at, "beam '%s': %s", name, msg);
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
static bool add_numbered_coords(parser *p, const lg_token *at, const char *stem, int count,
                                const char *unit, int owner, const char *field)
{
    if (p->m->ncoords + count > LG_MAX_COORDS)
        return error_at(p, at, "too many coordinates (the limit is %d)", LG_MAX_COORDS);
    char cname[2 * LG_LEX_MAX_NAME];   /* stems are names plus "_theta" */
    for (int n = 1; n <= count; n++) {
        int len = snprintf(cname, sizeof cname, "%s_%d", stem, n);
        const name_entry *e = names_find(&p->names, cname, (size_t)len);
        if (e)
            return error_at(p, at, "the %s's coordinate '%s' is already declared, as %s "
                                   "at %d:%d", field, cname, kind_article(e->kind), e->line,
                            e->col);
    }
    for (int n = 1; n <= count; n++) {
        int len = snprintf(cname, sizeof cname, "%s_%d", stem, n);
        char *u = unit ? lg_strdup(unit) : NULL;
        if (unit && !u) return out_of_memory(p);
        if (!add_coord_text(p, cname, (size_t)len, (lg_loc){at->line, at->col}, u, owner, at))
            return false;
    }
    return true;
}

/* NAME_1 .. NAME_N, in order after the coordinates declared so far (they
 * are moved after later `coord`s at the end: beam_coords_last). */
static bool beam_coords(parser *p, const lg_token *name, const lg_beam *b, int index)
{
    const char *unit = length_in_metres(p, b->length) ? "m" : NULL;
    return add_numbered_coords(p, name, b->name, b->nmodes, unit, index, "beam");
}

/* Pushes 1/2 sum_mn A_mn u_m u_n (the upper triangle, doubled off the
 * diagonal) onto an energy's terms. */
static bool quadratic_form(parser *p, const lg_ex *A, int N, const lg_ex *u, ex_list *terms,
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
            if (!built(p, term, at) || !push_ex(p, terms, term)) return false;
            span where = {at->line, at->col, at->pos, at->pos + at->len};
            if (!note_term(p, terms == &p->T ? LG_TERM_KINETIC : LG_TERM_POTENTIAL, -1, term,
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
        return out_of_memory(p);
    }
    lg_ex *K = M + N * N, x = beam_x_symbol(p);
    for (size_t n = 0; n < N; n++) {
        u[n] = m->coords[b->first_coord + (int)n].v;
        u[N + n] = m->coords[b->first_coord + (int)n].q;
    }
    char err[400];
    bool ok = true;
    if (lg_beam_matrix(p->ar, b->basis, 0, b->length, b->mass, x, M, err, sizeof err) != 0 ||
        lg_beam_matrix(p->ar, b->basis, 2, b->length, b->EI, x, K, err, sizeof err) != 0)
        ok = beam_failure(p, name, b->name, err);
    ok = ok && quadratic_form(p, M, b->nmodes, u, &p->T, name) &&
         quadratic_form(p, K, b->nmodes, u + N, &p->V, name);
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
    if (!grow_int((void **)&m->beams, &p->capbeams, m->nbeams + 1, sizeof *m->beams)) {
        lg_beam_basis_free(basis);
        return out_of_memory(p);
    }
    int k = m->nbeams;
    lg_beam *b = &m->beams[k];
    *b = (lg_beam){copy_token(p, name, ""), {name->line, name->col}, basis, bs->nmodes,
                   m->ncoords, bs->length, bs->mass, bs->EI};
    m->nbeams++;
    /* The name last: a beam that failed (its coordinates, or its matrices
     * refused as too large) cannot be used by later lines. */
    return b->name && beam_coords(p, name, b, k) && beam_energies(p, name, &m->beams[k]) &&
           add_name(p, name, NAME_BEAM, k, LG_EX_NONE);
}

/* beam_stmt = "beam" NAME beam_item { "," beam_item } */
static bool beam_stmt(parser *p, const lg_token *kw)
{
    (void)kw;
    p->saw_coord = true;                /* it declares coordinates, even if it fails */
    lg_token name;
    if (!declared_name(p, "a beam", &name)) return false;
    beam_spec bs;
    memset(&bs, 0, sizeof bs);
    bs.kind = LG_BEAM_NORMAL;
    for (;;) {
        if (!beam_item(p, &bs)) return false;
        if (p->tok.kind != LG_TK_COMMA) break;
        advance(p);
    }
    for (int k = 0; k < KEY_COUNT; k++)
        if (!bs.have[k] && k != KEY_BASIS)
            return error_at(p, &name, "the beam has no %s (a beam gives length, mass, EI, "
                                      "support and modes)", beam_keys[k]);
    char err[300];
    lg_beam_basis *basis = lg_beam_basis_new((lg_beam_support)bs.support, (lg_beam_kind)bs.kind,
                                             bs.nmodes, err, sizeof err);
    if (!basis) {
        char bname[300];
        snprintf(bname, sizeof bname, "%.*s", (int)name.len, tok_text(p, &name));
        return beam_failure(p, bs.have[KEY_BASIS] ? &bs.at[KEY_BASIS] : &name, bname, err);
    }
    return add_beam(p, &name, &bs, basis);
}

/* beam_load_stmt = "beam_load" NAME ":" expr   (force per unit length, of x, t, ...) */
static bool beam_load_stmt(parser *p, const lg_token *kw)
{
    (void)kw;
    int k;
    lg_token at = p->tok;
    if (!beam_named(p, "after 'beam_load'", &k) ||
        !expect(p, LG_TK_COLON, "after the beam's name"))
        return false;
    lg_ex load;
    if (!beam_expr(p, ANY_NAME, "a beam's distributed load", &load)) return false;
    const lg_beam *b = &p->m->beams[k];
    size_t N = (size_t)b->nmodes;
    if (!grow_size((void **)&p->forces, &p->capforces, p->nforces + N, sizeof *p->forces))
        return out_of_memory(p);
    lg_ex *Q = lg_malloc(N * sizeof *Q);
    if (!Q) return out_of_memory(p);
    char err[400];
    bool ok = true;
    if (lg_beam_load(p->ar, b->basis, b->length, load, beam_x_symbol(p), Q, err, sizeof err) != 0)
        ok = beam_failure(p, &at, b->name, err);
    span where = {at.line, at.col, at.pos, at.pos + at.len};
    for (size_t n = 0; ok && n < N; n++)
        if (!lg_ex_is_zero(p->ar, Q[n])) {
            p->forces[p->nforces++] = (force_item){b->first_coord + (int)n, Q[n]};
            ok = note_term(p, LG_TERM_FORCE, b->first_coord + (int)n, Q[n], where);
        }
    lg_free(Q);
    return ok;
}

/* output_stmt = "output" NAME "=" expr
 * A named quantity for the writers (a deflection at a station, a tip
 * velocity); like a let, the name stands for the expression afterwards. */
static bool output_stmt(parser *p, const lg_token *kw)
{
    lg_token name;
    if (!declared_name(p, "an output", &name) ||
        !expect(p, LG_TK_EQUALS, "after the output's name"))
        return false;
    lg_ex e;
    if (!defining_expr(p, &name, ANY_NAME, "an output", &e, NULL)) return false;
    lg_model *m = p->m;
    if (!grow_int((void **)&m->outputs, &p->capoutputs, m->noutputs + 1, sizeof *m->outputs))
        return out_of_memory(p);
    lg_output o = {copy_token(p, &name, ""), e, {kw->line, kw->col}};
    if (!o.name) return false;
    m->outputs[m->noutputs++] = o;
    return add_name(p, &name, NAME_LET, 0, e);
}

/* constraint_stmt = "constraint" expr
 * EXPR = 0, with the multiplier lambda_K (K: the statement's place among
 * the constraints): holonomic when EXPR depends on the coordinates and t
 * only, non-holonomic when it is linear in the velocities.  Whether the
 * constraints are independent at the initial state is tested once the
 * whole model is read (check_constraints). */
static bool constraint_stmt(parser *p, const lg_token *kw)
{
    lg_ex e;
    span at;
    if (!scalar_expr(p, ANY_NAME, "a constraint", &e, &at)) return false;
    lg_model *m = p->m;
    int which = -1;
    lg_cons_kind kind = lg_cons_classify(p->ar, e, m->ncoords, m->coords, &which);
    if (kind == LG_CONS_FAILED) return built(p, LG_EX_NONE, kw);
    if (kind == LG_CONS_NO_COORDINATE)
        return error_span(p, at, "the constraint depends on no coordinate and no velocity, "
                                 "so it constrains no motion");
    if (kind == LG_CONS_NONLINEAR)
        return error_span(p, at, "the constraint is neither holonomic (a function of the "
                                 "coordinates and t) nor linear in the velocities: its "
                                 "coefficient of %s' depends on a velocity",
                          m->coords[which].name);
    if (!grow_int((void **)&m->constraints, &p->capconstraints, m->nconstraints + 1,
                  sizeof *m->constraints))
        return out_of_memory(p);
    size_t len = at.end > at.pos ? at.end - at.pos : 1;
    m->constraints[m->nconstraints++] =
        (lg_constraint){e, kind == LG_CONS_HOLONOMIC, {at.line, at.col},
                        len > INT_MAX ? INT_MAX : (int)len};
    return true;
}

/* airfoil, torsion, lifting_surface, air: parse_lifting.inc */
#include "lang/parse_lifting.inc"

/* ---------------------------------------------------------------------------
 * Statements and the model.
 * ------------------------------------------------------------------------- */
static const struct statement {
    const char *keyword;
    bool (*parse)(parser *p, const lg_token *kw);
} statements[] = {
    {"param", param_stmt},         {"let", let_stmt},
    {"coord", coord_stmt},         {"kinetic", kinetic_stmt},
    {"potential", potential_stmt}, {"dissipation", dissipation_stmt},
    {"force", force_stmt},         {"point", point_stmt},
    {"mass", mass_stmt},           {"gravity", gravity_stmt},
    {"load", load_stmt},           {"init", init_stmt},
    {"beam", beam_stmt},           {"beam_load", beam_load_stmt},
    {"output", output_stmt},       {"constraint", constraint_stmt},
    {"airfoil", airfoil_stmt},     {"torsion", torsion_stmt},
    {"lifting_surface", lifting_surface_stmt}, {"air", air_stmt},
};

static const struct statement *find_statement(const parser *p, const lg_token *t)
{
    for (size_t i = 0; i < sizeof statements / sizeof statements[0]; i++)
        if (tok_is(p, t, statements[i].keyword)) return &statements[i];
    return NULL;
}

static bool unknown_statement(parser *p, const lg_token *t)
{
    char buf[64];
    if (t->kind != LG_TK_NAME)
        return error_at(p, t, "expected a statement (param, let, coord, kinetic, potential, "
                              "...), got %s", describe(p, t, buf, sizeof buf));
    return error_at(p, t, "unknown statement '%.*s'", (int)t->len, tok_text(p, t));
}

/* statement = param_stmt | let_stmt | coord_stmt | kinetic_stmt | ... */
static bool statement(parser *p)
{
    lg_token kw = p->tok;
    const struct statement *st = find_statement(p, &kw);
    if (!st) return unknown_statement(p, &kw);
    if (++p->statements > MAX_STATEMENTS) {
        p->fatal = true;
        return error_at(p, &kw, "too many statements (the limit is %d)", MAX_STATEMENTS);
    }
    advance(p);
    if (!st->parse(p, &kw)) return false;
    if (at_statement_end(p)) return true;
    char buf[64];
    if (p->tok.kind == LG_TK_UNIT)
        return error_at(p, &p->tok, "a unit may follow only a param's value or a coordinate's "
                                    "name");
    return error_at(p, &p->tok, "expected an operator or the end of the statement, got %s",
                    describe(p, &p->tok, buf, sizeof buf));
}

static bool stopped(const parser *p)
{
    return p->nomem || p->fatal || lg_diags_full(p->diags);
}

/* After an error: on to the statement's end, without reporting more. */
static void skip_statement(parser *p)
{
    p->lx.quiet = true;
    while (!at_statement_end(p)) advance(p);
    p->lx.quiet = false;
}

/* model = { [ statement ] ( NEWLINE | ";" ) } EOF */
static void model_body(parser *p)
{
    advance(p);
    while (p->tok.kind != LG_TK_EOF && !stopped(p)) {
        if (p->tok.kind == LG_TK_NEWLINE || p->tok.kind == LG_TK_SEMI) {
            advance(p);
            continue;
        }
        p->depth = 0;
        if (!statement(p) && !stopped(p)) skip_statement(p);
    }
}

/* Q_k = the sum of the force lines on coordinate k, grouped by a counting sort. */
static bool build_forces(parser *p)
{
    lg_model *m = p->m;
    size_t n = (size_t)m->ncoords;
    m->Q = lg_calloc(n, sizeof *m->Q);
    size_t *start = lg_calloc(n + 1, sizeof *start);
    lg_ex *sorted = lg_malloc((p->nforces ? p->nforces : 1) * sizeof *sorted);
    bool ok = m->Q && start && sorted;
    if (ok) {
        for (size_t i = 0; i < p->nforces; i++) start[p->forces[i].coord + 1]++;
        for (size_t k = 0; k < n; k++) start[k + 1] += start[k];
        for (size_t i = 0; i < p->nforces; i++)
            sorted[start[p->forces[i].coord]++] = p->forces[i].e;
        for (size_t k = 0, from = 0; ok && k < n; from = start[k++]) {
            m->Q[k] = lg_ex_sum(p->ar, start[k] - from, sorted + from);
            ok = built(p, m->Q[k], &p->tok);
        }
    } else {
        out_of_memory(p);
    }
    lg_free(start);
    lg_free(sorted);
    return ok;
}

/* The beams' coordinates come after every `coord`, in the order of the beam
 * statements, wherever those stood: the coordinates are renumbered, and
 * with them the inits, the force lines and the beams' first coordinates.
 * (A coordinate symbol keeps the index it was made with; nothing reads
 * it: the model's order is coords[].) */
static bool beam_coords_last(parser *p)
{
    lg_model *m = p->m;
    if (m->nbeams == 0) return true;
    size_t n = (size_t)m->ncoords;
    int *to = lg_malloc(n * sizeof *to);
    lg_coord *c = lg_malloc(n * sizeof *c);
    if (!to || !c) {
        lg_free(to);
        lg_free(c);
        return out_of_memory(p);
    }
    int next = 0;
    for (int k = 0; k < m->ncoords; k++)
        if (m->coords[k].beam < 0) to[k] = next++;
    for (int b = 0; b < m->nbeams; b++)
        for (int j = 0; j < m->beams[b].nmodes; j++) to[m->beams[b].first_coord + j] = next++;
    next = torsion_coords_last(p, to, next);
    for (int k = 0; k < m->ncoords; k++) c[to[k]] = m->coords[k];
    memcpy(m->coords, c, n * sizeof *c);
    for (int b = 0; b < m->nbeams; b++) m->beams[b].first_coord = to[m->beams[b].first_coord];
    for (int i = 0; i < m->ninits; i++) m->inits[i].coord = to[m->inits[i].coord];
    for (size_t i = 0; i < p->nforces; i++) p->forces[i].coord = to[p->forces[i].coord];
    for (int i = 0; i < m->nterms; i++)
        if (m->terms[i].kind == LG_TERM_FORCE) m->terms[i].coord = to[m->terms[i].coord];
    lg_free(to);
    lg_free(c);
    return true;
}

/* The constraints at the initial values, once every init is known: finite,
 * independent (G of full rank) and satisfiable nearby (constraint.c). */
static bool check_constraints(parser *p)
{
    int rc = lg_cons_validate(p->m, p->diags);
    if (rc == LG_DIAG_NOMEM) return out_of_memory(p);
    return rc == 0;
}

static bool finish_model(parser *p)
{
    lg_model *m = p->m;
    if (!p->saw_coord && m->nbeams == 0 && !stopped(p))
        return error_at(p, &p->tok, "the model declares no coordinates (a `coord` or `beam` "
                                    "statement is needed)");
    if (p->diags->errors > p->errors_before || stopped(p)) return false;
    if (!beam_coords_last(p)) return false;
    m->T = lg_ex_sum(p->ar, p->T.n, p->T.v);
    m->V = lg_ex_sum(p->ar, p->V.n, p->V.v);
    m->D = lg_ex_sum(p->ar, p->D.n, p->D.v);
    return built(p, m->T, &p->tok) && built(p, m->V, &p->tok) && built(p, m->D, &p->tok) &&
           build_forces(p) && aero_finish(p) && check_constraints(p);
}

static void parser_free(parser *p)
{
    names_free(&p->names);
    lg_free(p->stack.v);
    lg_free(p->T.v);
    lg_free(p->V.v);
    lg_free(p->D.v);
    lg_free(p->forces);
    lg_free(p->qs);
    lg_free(p->vs);
    lg_free(p->values);
    lg_free(p->initialized);
    lg_free(p->ex_seen);
}

static lg_model *model_new(const char *file)
{
    lg_model *m = lg_calloc(1, sizeof *m);
    if (!m) return NULL;
    m->file = lg_strdup(file ? file : "<input>");
    m->ar = lg_arena_new();
    if (!m->file || !m->ar) {
        lg_model_free(m);
        return NULL;
    }
    m->t = lg_sym_time(m->ar);
    m->T = m->V = m->D = lg_ex_int(m->ar, 0);
    if (!m->T) {
        lg_model_free(m);
        return NULL;
    }
    return m;
}

int lg_model_parse(const char *file, const char *text, size_t len, lg_diags *diags,
                   lg_model **out)
{
    *out = NULL;
    if (!diags->text && !diags->file) lg_diags_init(diags, file, text, len);
    int before = diags->errors + diags->dropped;
    parser p;
    memset(&p, 0, sizeof p);
    p.diags = diags;
    p.errors_before = diags->errors;
    p.m = model_new(file);
    if (!p.m) {
        diags->nomem = true;
        return LG_DIAG_NOMEM;
    }
    p.ar = p.m->ar;
    lg_lex_init(&p.lx, text, len, diags);
    model_body(&p);
    bool ok = finish_model(&p);
    parser_free(&p);
    int errors = diags->errors + diags->dropped - before;
    if (p.nomem || diags->nomem) {
        diags->nomem = true;
        lg_model_free(p.m);
        return LG_DIAG_NOMEM;
    }
    if (!ok || errors > 0) {
        lg_model_free(p.m);
        return errors > 0 ? errors : 1;
    }
    *out = p.m;
    return 0;
}
