/* test_print_names.c - the named sub-expressions of sym/print.h.
 *
 * Which nodes are named (shared and long enough, never a node left with one
 * use once its named ancestors print their names), the names (x1, x2, ...
 * skipping the symbols x<k> and x_<k>; x_{k} in LaTeX), the definition order
 * (each definition uses only earlier names), no names at all when nothing
 * is worth naming (the output then equals the plain printer's), and a DAG
 * whose tree is exponential (2^40 leaves) printed in linear room. */
#include "../harness.h"
#include "sym/expr.h"
#include "sym/print.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static lg_arena *A;
static lg_ex a, b, c, v;

static void setup(void)
{
    A = lg_arena_new();
    a = lg_sym(A, "a", LG_SYM_PARAM, 0);
    b = lg_sym(A, "b", LG_SYM_PARAM, 1);
    c = lg_sym(A, "c", LG_SYM_PARAM, 2);
    v = lg_sym(A, "v", LG_SYM_COORD, 0);
}

/* sum_k k*cos(x + k): about 15 characters a term */
static lg_ex big(lg_ex x, int terms)
{
    lg_ex s = lg_ex_int(A, 0);
    for (int k = 1; k <= terms; k++)
        s = lg_ex_add(A, s,
                      lg_ex_mul(A, lg_ex_int(A, k),
                                lg_ex_fn1(A, LG_FN_COS, lg_ex_add(A, x, lg_ex_int(A, k)))));
    return s;
}

/* The buffer's text, copied (NULL when the print failed), and the buffer
 * freed. */
static char *take(int rc, lg_strbuf *b0)
{
    char *s = NULL;
    if (rc == 0 && (s = malloc(b0->len + 1)) != NULL)
        memcpy(s, lg_strbuf_cstr(b0), b0->len + 1);
    lg_strbuf_free(b0);
    return s;
}

static char *text_of(lg_print_names *nm, lg_ex e)
{
    lg_strbuf b0;
    lg_strbuf_init(&b0);
    return take(lg_print_named(A, nm, e, &b0), &b0);
}

static char *define_of(lg_print_names *nm, size_t i)
{
    lg_strbuf b0;
    lg_strbuf_init(&b0);
    return take(lg_print_names_define(nm, i, &b0), &b0);
}

static char *name_of(lg_print_names *nm, size_t i)
{
    lg_strbuf b0;
    lg_strbuf_init(&b0);
    return take(lg_print_names_name(nm, i, &b0), &b0);
}

static char *plain(lg_ex e)
{
    lg_strbuf b0;
    lg_strbuf_init(&b0);
    return take(lg_print_text(A, e, &b0), &b0);
}

static lg_print_names *choose(size_t n, const lg_ex *roots, bool latex)
{
    lg_strbuf err;
    lg_strbuf_init(&err);
    lg_print_names *nm = lg_print_names_new(A, n, roots, latex, &err);
    CHECK(nm != NULL);
    CHECK(err.status == LG_STRBUF_OK);
    lg_strbuf_free(&err);
    return nm;
}

TEST(shared_long_node_is_named)
{
    lg_ex e = big(v, 14);
    char *whole = plain(e);
    CHECK(whole && strlen(whole) >= LG_PRINT_NAME_MIN);
    lg_ex roots[2] = {lg_ex_mul(A, a, lg_ex_fn1(A, LG_FN_SIN, e)),
                      lg_ex_mul(A, b, lg_ex_fn1(A, LG_FN_SIN, e))};
    lg_print_names *nm = choose(2, roots, false);
    /* e is named, and then sin(x1) is too short to be */
    CHECK(lg_print_names_count(nm) == 1);
    CHECK(lg_print_names_expr(nm, 0) == e);
    char *n0 = name_of(nm, 0), *d0 = define_of(nm, 0), *r0 = text_of(nm, roots[0]),
         *r1 = text_of(nm, roots[1]);
    CHECK_STR(n0, "x1");
    CHECK_STR(d0, whole);
    CHECK_STR(r0, "a*sin(x1)");
    CHECK_STR(r1, "b*sin(x1)");
    free(n0), free(d0), free(r0), free(r1), free(whole);
    lg_print_names_free(nm);
}

TEST(node_left_with_one_use_stays_in_place)
{
    /* C is shared only through P; P is long without C too, so both would
     * be named, but inside P's one definition C has one use */
    lg_ex C = big(a, 14), P = lg_ex_add(A, big(v, 14), lg_ex_fn1(A, LG_FN_SIN, C));
    lg_ex roots[2] = {lg_ex_mul(A, b, P), lg_ex_mul(A, c, P)};
    lg_print_names *nm = choose(2, roots, false);
    CHECK(lg_print_names_count(nm) == 1);
    CHECK(lg_print_names_expr(nm, 0) == P);
    char *d0 = define_of(nm, 0), *whole = plain(P), *r0 = text_of(nm, roots[0]);
    CHECK_STR(d0, whole);
    CHECK_STR(r0, "b*x1");
    free(d0), free(whole), free(r0);
    lg_print_names_free(nm);
}

TEST(nothing_worth_naming_prints_as_plain)
{
    lg_ex once = big(v, 14), small = big(a, 3);
    lg_ex roots[3] = {lg_ex_mul(A, b, once), lg_ex_mul(A, b, lg_ex_fn1(A, LG_FN_SIN, small)),
                      lg_ex_mul(A, c, lg_ex_fn1(A, LG_FN_SIN, small))};
    lg_print_names *nm = choose(3, roots, false);
    CHECK(lg_print_names_count(nm) == 0);
    for (int i = 0; i < 3; i++) {
        char *x = text_of(nm, roots[i]), *y = plain(roots[i]);
        CHECK_STR(x, y);
        free(x), free(y);
    }
    lg_print_names_free(nm);
    /* no names object at all: the plain printer */
    char *x = text_of(NULL, roots[0]), *y = plain(roots[0]);
    CHECK_STR(x, y);
    free(x), free(y);
}

TEST(names_skip_the_models_symbols)
{
    lg_ex x1 = lg_sym(A, "x1", LG_SYM_PARAM, 3), x_2 = lg_sym(A, "x_2", LG_SYM_PARAM, 4);
    lg_ex e = lg_ex_fn1(A, LG_FN_SIN, big(lg_ex_add(A, v, x1), 14));
    lg_ex roots[2] = {lg_ex_mul(A, x_2, e), lg_ex_mul(A, b, e)}; /* e's argument is named */
    lg_print_names *nm = choose(2, roots, false);
    CHECK(lg_print_names_count(nm) == 1);
    char *n0 = name_of(nm, 0), *r0 = text_of(nm, roots[0]);
    CHECK_STR(n0, "x3");
    CHECK_STR(r0, "x_2*sin(x3)");
    free(n0), free(r0);
    lg_print_names_free(nm);
    nm = choose(2, roots, true);
    n0 = name_of(nm, 0);
    CHECK_STR(n0, "x_{3}");
    free(n0);
    lg_strbuf out;
    lg_strbuf_init(&out);
    CHECK(lg_print_latex_named(A, nm, roots[1], &out) == 0);
    CHECK(strstr(lg_strbuf_cstr(&out), "x_{3}") != NULL);
    CHECK(lg_print_named(A, nm, roots[1], &out) == -1); /* names of the other printer */
    CHECK(out.status == LG_STRBUF_EINVAL);
    lg_strbuf_free(&out);
    lg_print_names_free(nm);
}

/* Does s use the name x<k> for some k >= first (as a whole word)? */
static bool uses_name_from(const char *s, unsigned first)
{
    for (const char *p = s; (p = strchr(p, 'x')) != NULL; p++) {
        if (p > s && (p[-1] == '_' || (p[-1] >= 'a' && p[-1] <= 'z'))) continue;
        char *end;
        unsigned long k = strtoul(p + 1, &end, 10);
        if (end != p + 1 && k >= first) return true;
    }
    return false;
}

TEST(exponential_tree_prints_in_linear_room)
{
    /* e_{k+1} = sin(e_k + a) * cos(e_k + b): the tree doubles at each
     * level, 2^40 copies of e_0 at the bottom */
    lg_ex e = big(v, 4);
    for (int k = 0; k < 40; k++)
        e = lg_ex_mul(A, lg_ex_fn1(A, LG_FN_SIN, lg_ex_add(A, e, a)),
                      lg_ex_fn1(A, LG_FN_COS, lg_ex_add(A, e, b)));
    lg_strbuf out;
    lg_strbuf_init(&out);
    CHECK(lg_print_text(A, e, &out) == -1);
    CHECK(out.status == LG_STRBUF_ETOOLARGE);
    lg_strbuf_free(&out);
    lg_print_names *nm = choose(1, &e, false);
    size_t n = lg_print_names_count(nm);
    /* a level doubles the text below it and adds about 25 characters, so a
     * name every 3 levels: x -> 2*4 + 25 -> 91 -> 207 characters */
    CHECK(n >= 10 && n <= 20);
    size_t total = 0;
    for (size_t i = 0; i < n; i++) {
        char *d = define_of(nm, i), *name = name_of(nm, i);
        CHECK(d != NULL);
        if (!d || !name) break;
        /* each definition uses only earlier names */
        CHECK(!uses_name_from(d, (unsigned)strtoul(name + 1, NULL, 10)));
        total += strlen(d);
        free(d), free(name);
    }
    char *r = text_of(nm, e);
    CHECK(r != NULL);
    if (r) total += strlen(r);
    free(r);
    CHECK(total < 40 * 2 * LG_PRINT_NAME_MIN);
    lg_print_names_free(nm);
}

/* Everything printed with the names of `roots`, in one string. */
static char *all_named(lg_arena *ar, size_t n, const lg_ex *roots)
{
    lg_strbuf out, err;
    lg_strbuf_init(&out);
    lg_strbuf_init(&err);
    lg_print_names *nm = lg_print_names_new(ar, n, roots, false, &err);
    bool chosen = nm != NULL;
    for (size_t i = 0; i < lg_print_names_count(nm); i++) {
        lg_print_names_name(nm, i, &out);
        lg_strbuf_puts(&out, " = ");
        lg_print_names_define(nm, i, &out);
        lg_strbuf_puts(&out, "\n");
    }
    for (size_t i = 0; i < n; i++) {
        lg_print_named(ar, nm, roots[i], &out);
        lg_strbuf_puts(&out, "\n");
    }
    lg_print_names_free(nm);
    lg_strbuf_free(&err);
    return take(out.status == LG_STRBUF_OK && chosen ? 0 : -1, &out);
}

/* Two roots of nested sin/cos levels over the symbols p, r, s. */
static void two_roots(lg_arena *ar, const lg_ex *sy, lg_ex *roots)
{
    lg_ex e = lg_ex_int(ar, 0);
    for (int k = 1; k <= 6; k++)
        e = lg_ex_add(
            ar, e,
            lg_ex_mul(ar, lg_ex_int(ar, k),
                      lg_ex_fn1(ar, LG_FN_COS, lg_ex_add(ar, sy[0], lg_ex_int(ar, k)))));
    for (int k = 0; k < 12; k++)
        e = lg_ex_mul(ar, lg_ex_fn1(ar, LG_FN_SIN, lg_ex_add(ar, e, sy[1])),
                      lg_ex_fn1(ar, LG_FN_COS, lg_ex_add(ar, e, sy[2])));
    roots[0] = lg_ex_mul(ar, sy[1], e);
    roots[1] = lg_ex_add(ar, e, sy[2]);
}

TEST(names_independent_of_creation_order)
{
    const char *names[3] = {"p", "r", "s"};
    char *text[2] = {NULL, NULL};
    for (int pass = 0; pass < 2; pass++) {
        lg_arena *ar = lg_arena_new();
        lg_ex sy[3];
        for (int i = 0; i < 3; i++) {
            int k = pass ? 2 - i : i;
            sy[k] = lg_sym(ar, names[k], LG_SYM_PARAM, k);
        }
        if (pass) (void)lg_ex_fn1(ar, LG_FN_SIN, lg_ex_add(ar, sy[2], sy[1])); /* other ids */
        lg_ex roots[2];
        two_roots(ar, sy, roots);
        text[pass] = all_named(ar, 2, roots);
        lg_arena_free(ar);
    }
    CHECK(text[0] && strstr(text[0], "x1 = ") == text[0]);
    CHECK_STR(text[1], text[0]);
    free(text[0]), free(text[1]);
}

TEST(bad_roots_fail)
{
    lg_strbuf err;
    lg_strbuf_init(&err);
    lg_ex none = LG_EX_NONE;
    CHECK(lg_print_names_new(A, 1, &none, false, &err) == NULL);
    CHECK(err.status == LG_STRBUF_EINVAL);
    lg_strbuf_free(&err);
    CHECK(lg_print_names_count(NULL) == 0);
    lg_print_names_free(NULL);
}

int main(void)
{
    setup();
    RUN(shared_long_node_is_named);
    RUN(node_left_with_one_use_stays_in_place);
    RUN(nothing_worth_naming_prints_as_plain);
    RUN(names_skip_the_models_symbols);
    RUN(exponential_tree_prints_in_linear_room);
    RUN(names_independent_of_creation_order);
    RUN(bad_roots_fail);
    lg_arena_free(A);
    return harness_summary();
}
