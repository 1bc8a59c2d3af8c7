#define _POSIX_C_SOURCE 200809L /* strdup */
/* test_dimcheck_locate.c - units problems located in the model text.
 *
 * Models go through the parser (which records where each sum, product,
 * power and call was written, and which statement made each part of T, V,
 * D and Q), lg_eom_derive, lg_dimcheck_run and lg_dimcheck_locate; each
 * table entry lists the (line, column) of every diagnostic expected, worked
 * out by counting characters in the model text, and a fragment of its
 * message.  Also: the spans the parser records, the leniency for a line
 * written without units, the summaries of M and K for a model too large to
 * itemize (counted by hand for a chain), the writers' coordinate units, the
 * engineers' unit texts, and allocation failures.
 */
#include "../harness.h"

#include "base/alloc.h"
#include "base/diag.h"
#include "mech/dimcheck.h"
#include "mech/eom.h"
#include "model/model.h"
#include "sym/units.h"

#include <stdlib.h>
#include <string.h>

typedef struct parsed {
    lg_diags diags; /* the parse's and then the units' */
    lg_model *m;
    lg_eom *e;
    lg_dimcheck d;
    bool ok;
} parsed;

static bool parse(parsed *p, const char *text)
{
    memset(p, 0, sizeof *p);
    size_t len = strlen(text);
    lg_diags_init(&p->diags, "m.lgr", text, len);
    lg_err err = LG_ERR_INIT;
    if (lg_model_parse("m.lgr", text, len, &p->diags, &p->m) != 0) {
        lg_diags_print(&p->diags, stderr);
        return false;
    }
    p->ok =
        lg_eom_derive(p->m, &p->e, &err) == 0 && lg_dimcheck_run(p->m, p->e, &p->d, NULL) == 0;
    return p->ok;
}

static void parsed_free(parsed *p)
{
    if (p->ok) lg_dimcheck_free(&p->d);
    lg_eom_free(p->e);
    lg_model_free(p->m);
    lg_diags_clear(&p->diags);
}

/* lg_dimcheck_locate's count of errors, or -1 when it failed. */
static int locate(const lg_model *m, const lg_dimcheck *d, lg_diags *diags)
{
    int n = 0;
    return lg_dimcheck_locate(m, d, diags, &n, NULL) == LG_OK ? n : -1;
}

/* ---- the table ---------------------------------------------------------------- */

#define HEAD                                                               \
    "param m = 2 [kg], k = 8 [N/m], E = 3 [J], F = 1 [N], tau = 0.5 [s]\n" \
    "coord x [m]\n"                                                        \
    "kinetic 1/2*m*x'^2\n"

typedef struct want {
    int level;           /* LG_DIAG_ERROR or LG_DIAG_WARNING */
    int line, col, span; /* span 0: not checked */
    const char *fragment;
} want;

typedef struct located_case {
    const char *name, *text;
    want w[3];
    int nw;
} located_case;

static const located_case cases[] = {
    {"unlike terms: the odd term",
     HEAD "potential 1/2*k*x^2 + E*x\n",
     {{LG_DIAG_ERROR, 4, 23, 3, "terms of unlike dimension in a sum: E*x is kg*m^3/s^2"}},
     1},
    {"the sine of a length: the call",
     HEAD "potential 1/2*k*x^2 + E*sin(x)\n",
     {{LG_DIAG_ERROR, 4, 25, 6, "the argument of sin has dimension m"}},
     1},
    {"a product followed by a sum keeps its own span",
     HEAD "potential E*cos(x*x) + 1/2*k*x^2\n",
     {{LG_DIAG_ERROR, 4, 13, 8, "the argument of cos has dimension m^2"}},
     1},
    {"a difference: the negated term",
     HEAD "potential 1/2*k*x^2 - F*tau*x\n",
     {{LG_DIAG_ERROR, 4, 23, 7, "terms of unlike dimension in a sum: -F*tau*x is"}},
     1},
    {"V not energy: the statement",
     HEAD "potential 1/2*F*x^2\n",
     {{LG_DIAG_ERROR, 4, 11, 9, "this potential energy has dimension N*m^2, not energy"}},
     1},
    {"a force times its coordinate not work",
     HEAD "potential 1/2*k*x^2\nforce x: E\n",
     {{LG_DIAG_ERROR, 5, 10, 1, "a force on it must be N"}},
     1},
    {"errors in text order, each place once",
     HEAD "potential 1/2*k*x^2 + E*exp(t)\nforce x: F*log(t)\nforce x: F*sin(x)\n",
     {{LG_DIAG_ERROR, 4, 25, 6, "exp"},
      {LG_DIAG_ERROR, 5, 12, 6, "log"},
      {LG_DIAG_ERROR, 6, 12, 6, "sin"}},
     3},
    {"a missing unit: a warning at the param",
     HEAD "param c = 2\npotential 1/2*k*x^2 + c*x^3\n",
     {{LG_DIAG_WARNING, 4, 7, 1, "param 'c' has no unit"}},
     1},
    {"a coordinate nothing determines",
     HEAD "coord z\npotential 1/2*k*x^2\nforce z: F\n",
     {{LG_DIAG_WARNING, 4, 7, 1, "coordinate 'z' has no unit"}},
     1},
};

static void run_case(const located_case *lc)
{
    parsed p;
    if (!parse(&p, lc->text)) {
        fprintf(stderr, "case \"%s\": the model did not load\n", lc->name);
        CHECK(false);
        parsed_free(&p);
        return;
    }
    int errors = locate(p.m, &p.d, &p.diags);
    int want_errors = 0;
    for (int i = 0; i < lc->nw; i++) want_errors += lc->w[i].level == LG_DIAG_ERROR;
    bool ok = errors == want_errors && p.diags.count == lc->nw &&
              (want_errors > 0) == (p.d.problems > 0);
    for (int i = 0; ok && i < lc->nw; i++) {
        const lg_diag *g = &p.diags.items[i];
        const want *w = &lc->w[i];
        ok = (int)g->level == w->level && g->line == w->line && g->col == w->col &&
             (w->span == 0 || g->span == w->span) && strstr(g->message, w->fragment) != NULL;
    }
    if (!ok) {
        fprintf(stderr, "case \"%s\": %d errors (want %d); got:\n", lc->name, errors,
                want_errors);
        lg_diags_print(&p.diags, stderr);
    }
    CHECK(ok);
    parsed_free(&p);
}

TEST(dimension_errors_are_located)
{
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) run_case(&cases[i]);
}

/* The parser's records: each composite node's first span, and the terms. */
TEST(parser_records_spans_and_terms)
{
    parsed p;
    CHECK(parse(&p, HEAD "potential 1/2*k*x^2 + E*(1 - cos(x/F*k))\nforce x: F*sin(t/tau)\n"));
    if (!p.m) return;
    /* terms: kinetic (3:9), potential (4:11), force on x (5:10) */
    CHECK(p.m->nterms == 3);
    if (p.m->nterms == 3) {
        CHECK(p.m->terms[0].kind == LG_TERM_KINETIC && p.m->terms[0].loc.line == 3 &&
              p.m->terms[0].loc.col == 9);
        CHECK(p.m->terms[0].span == 10);
        CHECK(p.m->terms[1].kind == LG_TERM_POTENTIAL && p.m->terms[1].loc.col == 11 &&
              p.m->terms[1].span == 30);
        CHECK(p.m->terms[2].kind == LG_TERM_FORCE && p.m->terms[2].coord == 0 &&
              p.m->terms[2].loc.line == 5);
        CHECK(p.m->terms[2].loc.col == 10 && p.m->terms[2].span == 12);
    }
    /* the node of cos(x/F*k) was written at 4:30, 10 characters, its
     * argument at 4:34, 5 characters */
    lg_ex arg =
        lg_ex_product(p.m->ar, 3,
                      (lg_ex[]){p.m->coords[0].q, lg_ex_powi(p.m->ar, p.m->params[3].sym, -1),
                                p.m->params[1].sym});
    lg_ex cosine = lg_ex_fn1(p.m->ar, LG_FN_COS, arg);
    int found = 0;
    for (size_t i = 0; i < p.m->nex_locs; i++) {
        const lg_ex_loc *l = &p.m->ex_locs[i];
        if (l->e == cosine) {
            found++;
            CHECK(l->loc.line == 4 && l->loc.col == 30 && l->span == 10);
        }
        if (l->e == arg) {
            found++;
            CHECK(l->loc.line == 4 && l->loc.col == 34 && l->span == 5);
        }
        CHECK(lg_ex_op(p.m->ar, l->e) != LG_OP_SYM && lg_ex_op(p.m->ar, l->e) != LG_OP_NUM);
    }
    CHECK(found == 2); /* and each only once */
    parsed_free(&p);
}

/* A line written without units beside lines with units is left out of the
 * check, not reported against them (Q = 10 sin(30 t) - c x'). */
TEST(a_line_without_units_is_left_out)
{
    parsed p;
    CHECK(parse(&p, HEAD "param c = 0.3 [N*s/m]\npotential 1/2*k*x^2\ndissipation 1/2*c*x'^2\n"
                         "force x: 10*sin(30*t)\n"));
    if (!p.ok) return;
    CHECK(p.d.problems == 0);
    CHECK(p.d.Q[0].verdict == LG_DIMCHECK_OK && p.d.Q[0].unitless == 1 && !p.d.Q[0].no_units);
    CHECK(lg_dim_equal(p.d.Q[0].dim, lg_dim_make(1, 1, -2, 0, 0, 0, 0))); /* -c x': N */
    CHECK(p.d.unchecked == 1);
    parsed_free(&p);
    /* ... but strictly inside a line that has units: sin(30 t) with F */
    CHECK(parse(&p, HEAD "potential 1/2*k*x^2\nforce x: F*sin(30*t)\n"));
    if (!p.ok) return;
    CHECK(p.d.problems == 1 && p.d.list[0].kind == LG_DIMCHECK_FN_ARG);
    parsed_free(&p);
}

/* A chain of n masses and springs: M is diagonal (n entries m, kg), K
 * tridiagonal (n diagonal and n-1 off-diagonal entries, N/m); too large
 * to itemize, so only summarized. */
TEST(large_models_are_summarized)
{
    enum { N = 150 };
    static char text[N * 64 + 256];
    size_t len = (size_t)snprintf(text, sizeof text,
                                  "param m = 1 [kg], k = 1 [N/m], c = 2\ncoord q1 [m]");
    for (int i = 2; i <= N; i++)
        len += (size_t)snprintf(text + len, sizeof text - len, ", q%d [m]", i);
    len += (size_t)snprintf(text + len, sizeof text - len, "\npotential 1/2*k*q1^2\n");
    for (int i = 1; i <= N; i++) {
        len += (size_t)snprintf(text + len, sizeof text - len, "kinetic 1/2*m*q%d'^2\n", i);
        if (i < N)
            len += (size_t)snprintf(text + len, sizeof text - len,
                                    "potential 1/2*k*(q%d - q%d)^2\n", i + 1, i);
    }
    snprintf(text + len, sizeof text - len, "potential c*q%d^4\n", N); /* c: no unit */
    parsed p;
    CHECK(parse(&p, text));
    if (!p.ok) return;
    CHECK(p.d.M == NULL && p.d.K == NULL);
    CHECK(p.d.Msum.nonzero == N && p.d.Msum.ndims == 1 && p.d.Msum.count[0] == N);
    CHECK(lg_dim_equal(p.d.Msum.dim[0], lg_dim_make(1, 0, 0, 0, 0, 0, 0)));
    /* K_NN = k + 12 c q_N^2: known only partly (c), still N/m */
    CHECK(p.d.Ksum.nonzero == 2 * N - 1 && p.d.Ksum.mismatch == 0 && p.d.Ksum.bad_j == -1);
    CHECK(p.d.Ksum.ndims == 1 &&
          lg_dim_equal(p.d.Ksum.dim[0], lg_dim_make(1, 0, -2, 0, 0, 0, 0)));
    CHECK(!p.d.Msum.diagonal_only && !p.d.Ksum.diagonal_only);
    CHECK(p.d.problems == 0 && p.d.V.partial);
    lg_strbuf b;
    lg_strbuf_init(&b);
    CHECK(lg_dimcheck_write(p.m, &p.d, &b, NULL) == 0);
    const char *r = lg_strbuf_cstr(&b);
    CHECK(strstr(r, "  150 coordinates, as q1: m (length): q1, q2, q3, q4, ...\n") != NULL);
    CHECK(strstr(r, "  M: 150 nonzero entries with j <= k: kg (150)\n") != NULL);
    CHECK(strstr(r, "  K: 299 nonzero entries with j <= k: kg/s^2 (299)\n") != NULL);
    CHECK(strstr(r, "M[q") == NULL);
    lg_strbuf_free(&b);
    parsed_free(&p);
}

/* The writers' units: given, inferred from T, none. */
TEST(coordinate_units_for_the_writers)
{
    parsed p;
    CHECK(parse(&p, "param m = 2 [kg], c = 3\ncoord x [m], y, z\nkinetic 1/2*m*x'^2 + "
                    "1/2*m*y'^2 + 1/2*c*z'^2\n"));
    if (!p.ok) return;
    lg_dimcheck_coord q[3];
    CHECK(lg_dimcheck_coords(p.m, p.e, q, NULL) == 0);
    CHECK(q[0].source == LG_DIMCHECK_GIVEN &&
          lg_dim_equal(q[0].dim, lg_dim_base(LG_DIM_LENGTH)));
    CHECK(q[1].source == LG_DIMCHECK_FROM_T &&
          lg_dim_equal(q[1].dim, lg_dim_base(LG_DIM_LENGTH)));
    CHECK(q[2].source == LG_DIMCHECK_NO_UNIT);
    parsed_free(&p);
}

/* Each text parses back to the same dimension. */
TEST(mechanical_unit_texts)
{
    struct {
        int m, l, t;
        const char *text;
    } table[] = {
        {1, 0, -2, "N/m"},   {1, -1, -2, "N/m^2"}, {1, 1, -2, "N"},     {1, 2, -2, "N*m"},
        {1, 3, -2, "N*m^2"}, {1, 0, -1, "N*s/m"},  {1, 1, -1, "N*s"},   {1, 2, -1, "N*m*s"},
        {1, 2, 0, "kg*m^2"}, {1, 2, -3, "W"},      {0, 1, -2, "m/s^2"}, {2, 0, -2, "kg^2/s^2"},
    };
    for (size_t i = 0; i < sizeof table / sizeof table[0]; i++) {
        char buf[64];
        lg_dim d = lg_dim_make(table[i].m, table[i].l, table[i].t, 0, 0, 0, 0);
        lg_dim_format_mechanical(d, buf, sizeof buf);
        CHECK_STR(buf, table[i].text);
        lg_unit u;
        CHECK(lg_unit_parse(buf, strlen(buf), &u, NULL, NULL) == LG_UNIT_OK &&
              lg_dim_equal(u.dim, d) && u.scale == 1.0);
    }
}

/* Every allocation failure in locating is -1, never a crash or a leak. */
TEST(out_of_memory_is_clean)
{
    parsed p;
    CHECK(parse(&p, HEAD "param c = 2\npotential 1/2*k*x^2 + E*x + c*x\nforce x: E\n"));
    if (!p.ok) return;
    int failures = 0, successes = 0;
    for (long n = 0; n < 200 && successes == 0; n++) {
        lg_diags d;
        lg_diags_init(&d, "m.lgr", "", 0);
        lg_alloc_fail_after(n);
        int rc = locate(p.m, &p.d, &d);
        lg_alloc_fail_after(-1);
        if (rc >= 0) {
            successes++;
            CHECK(rc == 2 && d.count == 3);
        } else {
            failures++;
        }
        lg_diags_clear(&d);
    }
    CHECK(failures > 3 && successes == 1);
    parsed_free(&p);
}

int main(void)
{
    RUN(dimension_errors_are_located);
    RUN(parser_records_spans_and_terms);
    RUN(a_line_without_units_is_left_out);
    RUN(large_models_are_summarized);
    RUN(coordinate_units_for_the_writers);
    RUN(mechanical_unit_texts);
    RUN(out_of_memory_is_clean);
    return harness_summary();
}
