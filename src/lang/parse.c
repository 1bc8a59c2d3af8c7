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
 *
 * This file is the parser proper: names, errors, tokens, expressions, and
 * the statement table with its dispatch.  The statements themselves are in
 * stmt_core.c, stmt_beam.c and stmt_aero.c; parse_internal.h is what they
 * share with this file.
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

const name_entry *lg_parse_names_find(const name_table *t, const char *s, size_t n)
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

const char *lg_parse_kind_article(name_kind k)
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
bool lg_parse_error_at(parser *p, const lg_token *t, const char *fmt, ...)
{
    if (t->kind == LG_TK_ERROR) return false;
    va_list ap;
    va_start(ap, fmt);
    report(p, t->line, t->col, t->len ? t->len : 1, fmt, ap);
    va_end(ap);
    return false;
}

bool lg_parse_error_span(parser *p, span s, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    report(p, s.line, s.col, s.end > s.pos ? s.end - s.pos : 1, fmt, ap);
    va_end(ap);
    return false;
}

bool lg_parse_out_of_memory(parser *p)
{
    p->nomem = true;
    return false;
}

/* Checks a builder's result; maps the arena's error to a located one at
 * `at` (the operator or function name that built it). */
bool lg_parse_built(parser *p, lg_ex e, const lg_token *at)
{
    if (e != LG_EX_NONE) return true;
    lg_ex_status s = lg_ex_error(p->ar);
    lg_ex_clear_error(p->ar);
    switch (s) {
    case LG_EX_EDIV0:
        return lg_parse_error_at(p, at, "division by zero");
    case LG_EX_EDOMAIN:
        return lg_parse_error_at(p, at, "the value is not a finite real number (%s)",
                        lg_ex_status_message(s));
    case LG_EX_EVEL:
        return lg_parse_error_at(p, at, "der() of an expression that depends on a velocity would "
                               "need accelerations, which a model cannot use");
    case LG_EX_ETOOBIG:
        p->fatal = true;
        return lg_parse_error_at(p, at, "the expressions grew too large (%s)", lg_ex_status_message(s));
    case LG_EX_ENOMEM:
    case LG_EX_OK:
        break;
    }
    return lg_parse_out_of_memory(p);
}

/* ---- tokens ------------------------------------------------------------------ */

const char *lg_parse_tok_text(const parser *p, const lg_token *t) { return p->lx.text + t->pos; }

void lg_parse_advance(parser *p)
{
    p->prev_end = p->tok.pos + p->tok.len;
    if (p->has_ahead) {
        p->tok = p->ahead;
        p->has_ahead = false;
    } else {
        p->tok = lg_lex_next(&p->lx);
    }
}

const lg_token *lg_parse_peek(parser *p)
{
    if (!p->has_ahead) {
        p->ahead = lg_lex_next(&p->lx);
        p->has_ahead = true;
    }
    return &p->ahead;
}

bool lg_parse_text_is(const char *s, size_t n, const char *word)
{
    return strlen(word) == n && memcmp(s, word, n) == 0;
}

bool lg_parse_tok_is(const parser *p, const lg_token *t, const char *word)
{
    return t->kind == LG_TK_NAME && lg_parse_text_is(lg_parse_tok_text(p, t), t->len, word);
}

static bool at_statement_end(const parser *p)
{
    lg_tok_kind k = p->tok.kind;
    return k == LG_TK_NEWLINE || k == LG_TK_SEMI || k == LG_TK_EOF;
}

/* "'x'", "end of line", ... : what was found, for "expected ..., got %s". */
const char *lg_parse_describe(const parser *p, const lg_token *t, char *buf, size_t n)
{
    switch (t->kind) {
    case LG_TK_NAME:
    case LG_TK_VELOCITY:
    case LG_TK_NUMBER:
    case LG_TK_UNIT: {
        int shown = t->len > 40 ? 40 : (int)t->len;
        snprintf(buf, n, "'%.*s%s'", shown, lg_parse_tok_text(p, t), t->len > 40 ? "..." : "");
        return buf;
    }
    default:
        return lg_lex_kind_name(t->kind);
    }
}

bool lg_parse_expect(parser *p, lg_tok_kind k, const char *context)
{
    if (p->tok.kind == k) {
        lg_parse_advance(p);
        return true;
    }
    char buf[64];
    return lg_parse_error_at(p, &p->tok, "expected %s %s, got %s", lg_lex_kind_name(k), context,
                    lg_parse_describe(p, &p->tok, buf, sizeof buf));
}

span lg_parse_span_from(const parser *p, const lg_token *first)
{
    span s = {first->line, first->col, first->pos, p->prev_end};
    if (s.end < s.pos) s.end = s.pos + first->len;
    return s;
}

/* ---- growable arrays ------------------------------------------------------ */

bool lg_parse_grow_int(void **arr, int *cap, int need, size_t elem)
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

bool lg_parse_grow_size(void **arr, size_t *cap, size_t need, size_t elem)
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

bool lg_parse_push_ex(parser *p, ex_list *l, lg_ex e)
{
    if (!lg_parse_grow_size((void **)&l->v, &l->cap, l->n + 1, sizeof *l->v)) return lg_parse_out_of_memory(p);
    l->v[l->n++] = e;
    return true;
}

/* The values array covers every symbol made so far (new ones are 0). */
bool lg_parse_values_cover_symbols(parser *p)
{
    size_t need = lg_sym_count(p->ar);
    if (need <= p->nvalues) return true;
    double *nv = lg_realloc(p->values, need * sizeof *nv);
    if (!nv) return lg_parse_out_of_memory(p);
    for (size_t i = p->nvalues; i < need; i++) nv[i] = 0.0;
    p->values = nv;
    p->nvalues = need;
    return true;
}

/* ---------------------------------------------------------------------------
 * Expressions.
 * ------------------------------------------------------------------------- */

value lg_parse_scalar_value(lg_ex e, span at)
{
    value v = {0, {e, LG_EX_NONE, LG_EX_NONE}, -1, at};
    return v;
}

unsigned lg_parse_value_flags(const parser *p, const value *v)
{
    unsigned f = 0;
    for (int i = 0; i < (v->dim ? v->dim : 1); i++) f |= lg_ex_flags(p->ar, v->c[i]);
    return f;
}

/* Remembers the first primary that brings in a velocity, for a located
 * "depends on a velocity" error on the whole statement. */
static void note_velocity(parser *p, const value *v)
{
    if (!p->vel_seen && (lg_parse_value_flags(p, v) & LG_DEP_VEL)) {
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
    if (!lg_parse_grow_size((void **)&p->ex_seen, &cap, need, 1)) return false;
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
        lg_parse_out_of_memory(p);
        return;
    }
    lg_model *m = p->m;
    if (p->ex_seen[e]) return;
    if (!lg_parse_grow_size((void **)&m->ex_locs, &p->capexlocs, m->nex_locs + 1, sizeof *m->ex_locs)) {
        lg_parse_out_of_memory(p);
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
bool lg_parse_note_term(parser *p, lg_term_kind kind, int coord, lg_ex e, span at)
{
    lg_model *m = p->m;
    if (!lg_parse_grow_int((void **)&m->terms, &p->capterms, m->nterms + 1, sizeof *m->terms))
        return lg_parse_out_of_memory(p);
    m->terms[m->nterms++] = (lg_term){kind, coord, e, {at.line, at.col}, span_length(at)};
    return true;
}

bool lg_parse_restricted(parser *p, const lg_token *t, const char *kind)
{
    return lg_parse_error_at(p, t, "'%.*s' is %s; %s may use only numbers%s and earlier params",
                    (int)t->len, lg_parse_tok_text(p, t), kind, p->what,
                    p->beam_x != LG_EX_NONE ? ", x (the position along the beam)" : "");
}

/* `x` in a beam's mass, EI or beam_load: the position along the beam.  A
 * declared x would make it ambiguous, so that is an error where it is used. */
static bool beam_position(parser *p, const lg_token *t, value *out)
{
    const name_entry *e = lg_parse_names_find(&p->names, lg_parse_tok_text(p, t), t->len);
    if (e)
        return lg_parse_error_at(p, t, "in %s, x is the position along the beam, but 'x' is also "
                              "declared, as %s at %d:%d: rename that", p->what,
                        lg_parse_kind_article(e->kind), e->line, e->col);
    *out = lg_parse_scalar_value(p->beam_x, lg_parse_span_from(p, t));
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
    const char *s = lg_parse_tok_text(p, &t);
    lg_parse_advance(p);
    span at = lg_parse_span_from(p, &t);
    if (lg_parse_tok_is(p, &t, "pi")) {
        *out = lg_parse_scalar_value(lg_ex_num(p->ar, PI_VALUE), at);
        return lg_parse_built(p, out->c[0], &t);
    }
    if (lg_parse_tok_is(p, &t, "t")) {
        if (p->allow == NUMERIC_ONLY) return lg_parse_restricted(p, &t, "time");
        *out = lg_parse_scalar_value(p->m->t, at);
        return true;
    }
    if (p->beam_x != LG_EX_NONE && lg_parse_tok_is(p, &t, "x")) return beam_position(p, &t, out);
    const name_entry *e = lg_parse_names_find(&p->names, s, t.len);
    if (!e && is_defining(p, s, t.len))
        return lg_parse_error_at(p, &t, "'%.*s' is used in its own definition", (int)t.len, s);
    if (!e) return lg_parse_error_at(p, &t, "unknown name '%.*s'", (int)t.len, s);
    if (p->allow == NUMERIC_ONLY && e->kind != NAME_PARAM)
        return lg_parse_restricted(p, &t, lg_parse_kind_article(e->kind));
    if (e->kind == NAME_BEAM)
        return lg_parse_error_at(p, &t, "'%.*s' is a beam; its deflection is w(%.*s, X) and its "
                               "rotation slope(%.*s, X)", (int)t.len, s, (int)t.len, s,
                        (int)t.len, s);
    if (e->kind == NAME_POINT) {
        const lg_vec *r = &p->m->points[e->index].r;
        *out = (value){r->dim, {r->c[0], r->c[1], r->c[2]}, e->index, at};
        return true;
    }
    *out = lg_parse_scalar_value(e->ex, at);
    return true;
}

/* velocity = NAME "'"   (of a declared coordinate) */
static bool velocity_value(parser *p, value *out)
{
    lg_token t = p->tok;
    const char *s = lg_parse_tok_text(p, &t);
    int n = (int)t.len - 1;
    lg_parse_advance(p);
    const name_entry *e = lg_parse_names_find(&p->names, s, (size_t)n);
    if (!e && (lg_parse_text_is(s, (size_t)n, "t") || lg_parse_text_is(s, (size_t)n, "pi")))
        return lg_parse_error_at(p, &t, "'%.*s' is reserved, not a coordinate: it has no velocity", n, s);
    if (!e) return lg_parse_error_at(p, &t, "unknown coordinate '%.*s' in %.*s'", n, s, n, s);
    if (e->kind != NAME_COORD)
        return lg_parse_error_at(p, &t, "'%.*s' is %s, not a coordinate: only a coordinate has a "
                               "velocity (der(EXPR) is the time derivative of an expression)",
                        n, s, lg_parse_kind_article(e->kind));
    if (p->allow == NUMERIC_ONLY) return lg_parse_restricted(p, &t, "a velocity");
    *out = lg_parse_scalar_value(p->m->coords[e->index].v, lg_parse_span_from(p, &t));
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
        if (lg_parse_tok_is(p, t, functions[i].name)) return &functions[i];
    return NULL;
}

/* args = "(" [ expr { "," expr } ] ")"   (scalars; the first 3 are kept) */
static bool call_args(parser *p, const lg_token *name, lg_ex args[3], int *count)
{
    lg_parse_advance(p);                         /* '(' */
    *count = 0;
    if (p->tok.kind != LG_TK_RPAREN) {
        for (;;) {
            value a;
            if (!lg_parse_expr(p, &a)) return false;
            if (a.dim)
                return lg_parse_error_span(p, a.at, "the arguments of %.*s() are scalars; this is a "
                                           "vector", (int)name->len, lg_parse_tok_text(p, name));
            if (*count < 3) args[*count] = a.c[0];
            if (*count < INT_MAX) (*count)++;
            if (p->tok.kind != LG_TK_COMMA) break;
            lg_parse_advance(p);
        }
    }
    return lg_parse_expect(p, LG_TK_RPAREN, "to close the arguments");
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
    return lg_parse_built(p, *out, name);
}

/* call = NAME "(" [ expr { "," expr } ] ")" */
static bool call_value(parser *p, value *out)
{
    lg_token name = p->tok;
    const char *s = lg_parse_tok_text(p, &name);
    lg_parse_advance(p);
    const struct function *f = find_function(p, &name);
    if (!f) return lg_parse_error_at(p, &name, "unknown function '%.*s'", (int)name.len, s);
    if (f->kind == FN_BEAM && lg_parse_tok_is(p, &name, "twist")) return lg_parse_twist_call(p, &name, out);
    if (f->kind == FN_BEAM) return lg_parse_beam_call(p, &name, out);
    lg_ex args[3];
    int count;
    if (!call_args(p, &name, args, &count)) return false;
    if (count != f->arity)
        return lg_parse_error_at(p, &name, "%s takes %d argument%s, got %d", f->name, f->arity,
                        f->arity == 1 ? "" : "s", count);
    lg_ex e;
    if (!apply_function(p, f, &name, args, &e)) return false;
    *out = lg_parse_scalar_value(e, lg_parse_span_from(p, &name));
    return true;
}

/* ---- parentheses and vectors ------------------------------------------------ */

/* group = "(" expr ")" | "(" expr "," expr [ "," expr ] ")"
 * The '(' is ambiguous until the first expression is read: then ')' makes
 * it a parenthesized expression and ',' a vector. */
static bool group_value(parser *p, value *out)
{
    lg_token open = p->tok;
    lg_parse_advance(p);
    value first;
    if (!lg_parse_expr(p, &first)) return false;
    if (p->tok.kind != LG_TK_COMMA) {
        if (!lg_parse_expect(p, LG_TK_RPAREN, "to close the '('")) return false;
        *out = first;
        out->at = lg_parse_span_from(p, &open);
        return true;
    }
    value v = {0, {LG_EX_NONE, LG_EX_NONE, LG_EX_NONE}, -1, first.at};
    int count = 0;
    for (value c = first;;) {
        if (c.dim) return lg_parse_error_span(p, c.at, "a vector's components are scalars; this is a vector");
        if (count < 3) v.c[count] = c.c[0];
        if (count < INT_MAX) count++;
        if (p->tok.kind != LG_TK_COMMA) break;
        lg_parse_advance(p);
        if (!lg_parse_expr(p, &c)) return false;
    }
    if (!lg_parse_expect(p, LG_TK_RPAREN, "to close the vector")) return false;
    v.at = lg_parse_span_from(p, &open);
    if (count > 3) return lg_parse_error_span(p, v.at, "a vector has 2 or 3 components, got %d", count);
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
        lg_parse_advance(p);
        *out = lg_parse_scalar_value(lg_ex_num(p->ar, t.number), lg_parse_span_from(p, &t));
        ok = lg_parse_built(p, out->c[0], &t);
        break;
    case LG_TK_NAME:
        ok = lg_parse_peek(p)->kind == LG_TK_LPAREN ? call_value(p, out) : name_value(p, out);
        break;
    case LG_TK_VELOCITY: ok = velocity_value(p, out); break;
    case LG_TK_LPAREN: ok = group_value(p, out); break;
    default: {
        char buf[64];
        return lg_parse_error_at(p, &t, "expected an expression, got %s", lg_parse_describe(p, &t, buf, sizeof buf));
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
        if (!lg_parse_built(p, v->c[i], op)) return false;
    }
    v->point = -1;
    return true;
}

static bool power(parser *p, value *base, const lg_token *op, const value *expo)
{
    if (base->dim || expo->dim)
        return lg_parse_error_at(p, op, "'^' needs scalars; its %s is a vector",
                        base->dim ? "base" : "exponent");
    base->c[0] = lg_ex_pow(p->ar, base->c[0], expo->c[0]);
    base->point = -1;
    return lg_parse_built(p, base->c[0], op);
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
        if (!lg_parse_push_ex(p, &p->stack, v->c[i])) return false;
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
            return lg_parse_error_at(p, optok, "cannot %s a %d-D and a %d-D vector",
                            op == OP_ADD ? "add" : "subtract", r->dim, w->dim);
        return lg_parse_error_at(p, optok, "cannot %s a scalar and a vector",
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
        if (w->dim) return lg_parse_error_at(p, optok, "cannot divide by a vector");
        w->c[0] = lg_ex_powi(p->ar, w->c[0], -1);
        if (!lg_parse_built(p, w->c[0], optok)) return false;
    }
    if (w->dim) {
        if (r->dim)
            return lg_parse_error_at(p, optok, "cannot multiply two vectors (there is no dot or cross "
                                      "product in the language)");
        r->dim = w->dim;
        memcpy(r->vec, w->c, sizeof r->vec);
        return true;
    }
    r->n++;
    return lg_parse_push_ex(p, &p->stack, w->c[0]);
}

/* Builds component i of a sum of vectors: its terms are every dim-th entry. */
static lg_ex sum_component(parser *p, const run *r, int i)
{
    size_t top = p->stack.n;
    for (size_t k = 0; k < r->n; k++)
        if (!lg_parse_push_ex(p, &p->stack, p->stack.v[r->base + k * (size_t)r->dim + (size_t)i]))
            return LG_EX_NONE;
    lg_ex e = lg_ex_sum(p->ar, r->n, p->stack.v + top);
    p->stack.n = top;
    return e;
}

static lg_ex product_component(parser *p, const run *r, int i)
{
    if (!lg_parse_push_ex(p, &p->stack, r->vec[i])) return LG_EX_NONE;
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
        ok = lg_parse_built(p, out.c[0], &r->first_op);
    } else if (r->kind == RUN_PRODUCT && r->dim == 0) {
        out.c[0] = lg_ex_product(p->ar, r->n, p->stack.v + r->base);
        ok = lg_parse_built(p, out.c[0], &r->first_op);
    } else {
        for (int i = 0; ok && i < r->dim; i++) {
            out.c[i] = r->kind == RUN_SUM ? sum_component(p, r, i) : product_component(p, r, i);
            ok = !p->nomem && lg_parse_built(p, out.c[i], &r->first_op);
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
        lg_parse_advance(p);
        if (!subexpr(p, UNARY_PRIORITY, &v) || !negate(p, &v, &minus)) return false;
        v.at = lg_parse_span_from(p, &minus);
        note_value(p, &v);
    } else if (!primary(p, &v)) {
        return false;
    }
    run r = {RUN_NONE, 0, 0, 0, {0, 0, 0}, p->tok, v.at, 0};
    for (binop op; (op = binop_of(p->tok.kind)) != OP_NONE && priority[op].left > limit;) {
        lg_token optok = p->tok;
        lg_parse_advance(p);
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
        return lg_parse_error_at(p, &p->tok, "expression nested too deeply (more than %d levels)",
                        MAX_DEPTH);
    p->depth++;
    bool ok = subexpr_body(p, limit, out);
    p->depth--;
    return ok;
}

/* expr = subexpr */
bool lg_parse_expr(parser *p, value *out) { return subexpr(p, 0, out); }

/* An expression in a statement: resets the per-expression state first. */
static bool statement_expr(parser *p, restriction allow, const char *what, value *out)
{
    p->allow = allow;
    p->what = what;
    p->vel_seen = false;
    bool ok = lg_parse_expr(p, out);
    p->allow = ANY_NAME;
    return ok;
}

bool lg_parse_scalar_expr(parser *p, restriction allow, const char *what, lg_ex *out, span *at)
{
    value v;
    if (!statement_expr(p, allow, what, &v)) return false;
    if (at) *at = v.at;
    if (v.dim && v.point >= 0)
        return lg_parse_error_span(p, v.at, "'%s' is a point (a vector); %s is a scalar",
                          p->m->points[v.point].name, what);
    if (v.dim) return lg_parse_error_span(p, v.at, "%s is a scalar, but this is a %d-D vector", what, v.dim);
    *out = v.c[0];
    return true;
}

bool lg_parse_vector_expr(parser *p, const char *what, value *out)
{
    if (!statement_expr(p, ANY_NAME, what, out)) return false;
    if (!out->dim)
        return lg_parse_error_span(p, out->at, "%s is a vector, such as (x, y) or a point's name; "
                                      "this is a scalar", what);
    return true;
}

/* The model's vectors are all 2-D or all 3-D: the first one decides.
 * `what` names this vector ("this point"), `first` the same kind of
 * vector when it is the first one ("the point"). */
bool lg_parse_check_dimension(parser *p, const value *v, const char *what, const char *first)
{
    if (p->dim == 0) {
        p->dim = v->dim;
        p->dim_loc = (lg_loc){v->at.line, v->at.col};
        p->dim_what = first;
        return true;
    }
    if (v->dim == p->dim) return true;
    return lg_parse_error_span(p, v->at, "%s is %d-D, but %s at %d:%d is %d-D: a model's vectors are "
                                "all 2-D or all 3-D", what, v->dim, p->dim_what,
                      p->dim_loc.line, p->dim_loc.col, p->dim);
}

bool lg_parse_no_velocity(parser *p, unsigned flags, span whole, const char *rule)
{
    if (!(flags & LG_DEP_VEL)) return true;
    return lg_parse_error_span(p, p->vel_seen ? p->vel_at : whole, "%s", rule);
}

/* ---------------------------------------------------------------------------
 * Declarations.
 * ------------------------------------------------------------------------- */

/* The current token must be a NAME that may be declared; it is consumed. */
bool lg_parse_declared_name(parser *p, const char *what, lg_token *out)
{
    lg_token t = p->tok;
    char buf[64];
    if (t.kind != LG_TK_NAME)
        return lg_parse_error_at(p, &t, "expected the name of %s, got %s", what,
                        lg_parse_describe(p, &t, buf, sizeof buf));
    const char *s = lg_parse_tok_text(p, &t);
    if (lg_parse_tok_is(p, &t, "t") || lg_parse_tok_is(p, &t, "pi"))
        return lg_parse_error_at(p, &t, "'%.*s' is reserved (%s) and cannot be declared", (int)t.len, s,
                        s[0] == 't' ? "time" : "the number pi");
    const name_entry *e = lg_parse_names_find(&p->names, s, t.len);
    if (e)
        return lg_parse_error_at(p, &t, "'%.*s' is already declared, as %s at %d:%d", (int)t.len, s,
                        lg_parse_kind_article(e->kind), e->line, e->col);
    lg_parse_advance(p);
    *out = t;
    return true;
}

bool lg_parse_add_name_text(parser *p, const char *s, size_t len, lg_loc at, name_kind kind,
                          int index, lg_ex ex)
{
    name_entry e = {(char *)s, len, kind, index, ex, at.line, at.col};
    return names_add(&p->names, e) || lg_parse_out_of_memory(p);
}

bool lg_parse_add_name(parser *p, const lg_token *t, name_kind kind, int index, lg_ex ex)
{
    return lg_parse_add_name_text(p, lg_parse_tok_text(p, t), t->len, (lg_loc){t->line, t->col}, kind, index, ex);
}

char *lg_parse_copy_token(parser *p, const lg_token *t, const char *suffix)
{
    size_t n = strlen(suffix);
    char *s = lg_malloc(t->len + n + 1);
    if (!s) {
        p->nomem = true;
        return NULL;
    }
    memcpy(s, lg_parse_tok_text(p, t), t->len);
    memcpy(s + t->len, suffix, n + 1);
    return s;
}

/* UNIT: parses the text between the brackets; *scale is its factor to SI.
 * A unit error is reported at the column of the offending part. */
bool lg_parse_unit_of(parser *p, const lg_token *u, double *scale, char **text)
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
        return lg_parse_error_at(p, &at, "in the unit [%.*s]: %s", (int)(n > 60 ? 60 : n), s, msg);
    }
    *scale = unit.scale;
    *text = lg_strndup(s, n);
    return *text || lg_parse_out_of_memory(p);
}

/* The value of a numeric expression (numbers and params), checked finite. */
bool lg_parse_numeric_value(parser *p, lg_ex e, span at, const char *what, double *out)
{
    if (!lg_parse_values_cover_symbols(p)) return false;
    double v = lg_ex_eval(p->ar, e, p->values);
    /* lg_ex_eval gives NaN for anything non-finite, so the cause is a guess */
    if (!isfinite(v))
        return lg_parse_error_span(p, at, "%s is not a finite number (a division by zero, an overflow, "
                                 "or the log or square root of a negative number)", what);
    *out = v;
    return true;
}

/* An expression that defines `name`, which may not refer to itself. */
bool lg_parse_defining_expr(parser *p, const lg_token *name, restriction allow,
                          const char *what, lg_ex *out, span *at)
{
    p->defining = lg_parse_tok_text(p, name);
    p->defining_len = name->len;
    bool ok = lg_parse_scalar_expr(p, allow, what, out, at);
    p->defining = NULL;
    return ok;
}

/* ---------------------------------------------------------------------------
 * Statements and the model.
 * ------------------------------------------------------------------------- */

/* Every statement, by its keyword.  A statement's parse function lives in
 * the stmt_*.c file of its family (declared in parse_internal.h): a new
 * statement is a function there and a line here. */
static const struct statement {
    const char *keyword;
    bool (*parse)(parser *p, const lg_token *kw);
} statements[] = {
    /* stmt_core.c */
    {"param", lg_parse_param_stmt},
    {"let", lg_parse_let_stmt},
    {"coord", lg_parse_coord_stmt},
    {"kinetic", lg_parse_kinetic_stmt},
    {"potential", lg_parse_potential_stmt},
    {"dissipation", lg_parse_dissipation_stmt},
    {"force", lg_parse_force_stmt},
    {"point", lg_parse_point_stmt},
    {"mass", lg_parse_mass_stmt},
    {"gravity", lg_parse_gravity_stmt},
    {"load", lg_parse_load_stmt},
    {"init", lg_parse_init_stmt},
    {"output", lg_parse_output_stmt},
    {"constraint", lg_parse_constraint_stmt},
    /* stmt_beam.c */
    {"beam", lg_parse_beam_stmt},
    {"beam_load", lg_parse_beam_load_stmt},
    /* stmt_aero.c */
    {"airfoil", lg_parse_airfoil_stmt},
    {"torsion", lg_parse_torsion_stmt},
    {"lifting_surface", lg_parse_lifting_surface_stmt},
    {"air", lg_parse_air_stmt},
};

static const struct statement *find_statement(const parser *p, const lg_token *t)
{
    for (size_t i = 0; i < sizeof statements / sizeof statements[0]; i++)
        if (lg_parse_tok_is(p, t, statements[i].keyword)) return &statements[i];
    return NULL;
}

static bool unknown_statement(parser *p, const lg_token *t)
{
    char buf[64];
    if (t->kind != LG_TK_NAME)
        return lg_parse_error_at(p, t, "expected a statement (param, let, coord, kinetic, potential, "
                              "...), got %s", lg_parse_describe(p, t, buf, sizeof buf));
    return lg_parse_error_at(p, t, "unknown statement '%.*s'", (int)t->len, lg_parse_tok_text(p, t));
}

/* statement = param_stmt | let_stmt | coord_stmt | kinetic_stmt | ... */
static bool statement(parser *p)
{
    lg_token kw = p->tok;
    const struct statement *st = find_statement(p, &kw);
    if (!st) return unknown_statement(p, &kw);
    if (++p->statements > MAX_STATEMENTS) {
        p->fatal = true;
        return lg_parse_error_at(p, &kw, "too many statements (the limit is %d)", MAX_STATEMENTS);
    }
    lg_parse_advance(p);
    if (!st->parse(p, &kw)) return false;
    if (at_statement_end(p)) return true;
    char buf[64];
    if (p->tok.kind == LG_TK_UNIT)
        return lg_parse_error_at(p, &p->tok, "a unit may follow only a param's value or a coordinate's "
                                    "name");
    return lg_parse_error_at(p, &p->tok, "expected an operator or the end of the statement, got %s",
                    lg_parse_describe(p, &p->tok, buf, sizeof buf));
}

static bool stopped(const parser *p)
{
    return p->nomem || p->fatal || lg_diags_full(p->diags);
}

/* After an error: on to the statement's end, without reporting more. */
static void skip_statement(parser *p)
{
    p->lx.quiet = true;
    while (!at_statement_end(p)) lg_parse_advance(p);
    p->lx.quiet = false;
}

/* model = { [ statement ] ( NEWLINE | ";" ) } EOF */
static void model_body(parser *p)
{
    lg_parse_advance(p);
    while (p->tok.kind != LG_TK_EOF && !stopped(p)) {
        if (p->tok.kind == LG_TK_NEWLINE || p->tok.kind == LG_TK_SEMI) {
            lg_parse_advance(p);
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
            ok = lg_parse_built(p, m->Q[k], &p->tok);
        }
    } else {
        lg_parse_out_of_memory(p);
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
        return lg_parse_out_of_memory(p);
    }
    int next = 0;
    for (int k = 0; k < m->ncoords; k++)
        if (m->coords[k].beam < 0) to[k] = next++;
    for (int b = 0; b < m->nbeams; b++)
        for (int j = 0; j < m->beams[b].nmodes; j++) to[m->beams[b].first_coord + j] = next++;
    next = lg_parse_torsion_coords_last(p, to, next);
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
    if (rc == LG_DIAG_NOMEM) return lg_parse_out_of_memory(p);
    return rc == 0;
}

static bool finish_model(parser *p)
{
    lg_model *m = p->m;
    if (!p->saw_coord && m->nbeams == 0 && !stopped(p))
        return lg_parse_error_at(p, &p->tok, "the model declares no coordinates (a `coord` or `beam` "
                                    "statement is needed)");
    if (p->diags->errors > p->errors_before || stopped(p)) return false;
    if (!beam_coords_last(p)) return false;
    m->T = lg_ex_sum(p->ar, p->T.n, p->T.v);
    m->V = lg_ex_sum(p->ar, p->V.n, p->V.v);
    m->D = lg_ex_sum(p->ar, p->D.n, p->D.v);
    return lg_parse_built(p, m->T, &p->tok) && lg_parse_built(p, m->V, &p->tok) && lg_parse_built(p, m->D, &p->tok) &&
           build_forces(p) && lg_parse_aero_finish(p) && check_constraints(p);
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
