/* test_print.c - the text, LaTeX and JSON printers.
 *
 * Exact expected strings for precedence, signs, rationals, powers and
 * functions; shortest round-trip doubles; LaTeX symbols and fractions; JSON
 * escapes; the size, depth and out-of-memory guards.  Then a property test:
 * 500 random expressions (fixed seed) printed as text are read back by a
 * small evaluator written here (the model parser is another module) and
 * compared with lg_ex_eval; removing any pair of grouping parentheses must
 * change the value (so none is redundant); and the output must not depend
 * on the order in which nodes were created. */
#include "../harness.h"
#include "base/alloc.h"
#include "sym/expr.h"
#include "sym/print.h"

#include <float.h>
#include <stdint.h>
#include <stdlib.h>

static lg_arena *A;
static lg_strbuf B;

/* Symbols of the tests: name, kind. */
static const char *const sym_names[] = {"a",  "b",   "c",  "x",   "y",   "z",    "m", "l",
                                        "q1", "q1'", "q2", "q10", "th1", "K_11", "I", "t"};
#define NSYMS (sizeof sym_names / sizeof *sym_names)
static lg_ex S[NSYMS];

static lg_ex sym(const char *name)
{
    for (size_t i = 0; i < NSYMS; i++)
        if (strcmp(sym_names[i], name) == 0) return S[i];
    return LG_EX_NONE;
}

static lg_sym_kind kind_of(const char *name)
{
    if (strchr(name, '\'')) return LG_SYM_VEL;
    if (strcmp(name, "t") == 0) return LG_SYM_TIME;
    if (name[0] == 'q' || name[0] == 't') return LG_SYM_COORD;
    return LG_SYM_PARAM;
}

static void make_symbols(lg_arena *ar, lg_ex *out, bool reversed)
{
    for (size_t k = 0; k < NSYMS; k++) {
        size_t i = reversed ? NSYMS - 1 - k : k;
        out[i] = strcmp(sym_names[i], "t") == 0
                     ? lg_sym_time(ar)
                     : lg_sym(ar, sym_names[i], kind_of(sym_names[i]), (int)i);
    }
}

static void setup(void)
{
    A = lg_arena_new();
    make_symbols(A, S, false);
    lg_strbuf_init(&B);
}

static void teardown(void)
{
    lg_strbuf_free(&B);
    lg_arena_free(A);
}

static const char *text(lg_ex e)
{
    lg_strbuf_reset(&B);
    return lg_print_text(A, e, &B) == 0 ? lg_strbuf_cstr(&B) : NULL;
}

static const char *latex(lg_ex e)
{
    lg_strbuf_reset(&B);
    return lg_print_latex(A, e, &B) == 0 ? lg_strbuf_cstr(&B) : NULL;
}

/* short builders */
static lg_ex I(int64_t v) { return lg_ex_int(A, v); }
static lg_ex R(int64_t p, int64_t q) { return lg_ex_rat(A, p, q); }
static lg_ex D(double v) { return lg_ex_num(A, v); }
static lg_ex add(lg_ex x, lg_ex y) { return lg_ex_add(A, x, y); }
static lg_ex sub(lg_ex x, lg_ex y) { return lg_ex_sub(A, x, y); }
static lg_ex mul(lg_ex x, lg_ex y) { return lg_ex_mul(A, x, y); }
static lg_ex dv(lg_ex x, lg_ex y) { return lg_ex_div(A, x, y); }
static lg_ex neg(lg_ex x) { return lg_ex_neg(A, x); }
static lg_ex pw(lg_ex x, lg_ex y) { return lg_ex_pow(A, x, y); }
static lg_ex pwi(lg_ex x, int64_t n) { return lg_ex_powi(A, x, n); }
static lg_ex fn(lg_fn f, lg_ex x) { return lg_ex_fn1(A, f, x); }
static lg_ex mul3(lg_ex x, lg_ex y, lg_ex z) { return mul(mul(x, y), z); }

/* ---------------------------------------------------------------------------
 * Text: exact strings.
 * ------------------------------------------------------------------------- */
TEST(text_precedence)
{
    lg_ex a = sym("a"), b = sym("b"), c = sym("c"), x = sym("x");
    CHECK_STR(text(add(a, mul(b, c))), "b*c + a"); /* degree 2 before 1 */
    CHECK_STR(text(mul(add(a, b), c)), "c*(a + b)");
    CHECK_STR(text(pw(a, add(b, c))), "a^(b + c)");
    CHECK_STR(text(pw(add(a, b), c)), "(a + b)^c");
    CHECK_STR(text(pw(neg(a), R(1, 3))), "(-a)^(1/3)");
    CHECK_STR(text(pw(neg(a), b)), "(-a)^b");
    CHECK_STR(text(neg(pwi(a, 2))), "-a^2");
    CHECK_STR(text(pw(I(-2), x)), "(-2)^x");
    CHECK_STR(text(pw(R(1, 2), x)), "(1/2)^x");
    CHECK_STR(text(pw(I(2), x)), "2^x");
    CHECK_STR(text(dv(a, mul(b, c))), "a/(b*c)");
    CHECK_STR(text(pwi(x, -1)), "1/x");
    CHECK_STR(text(mul(a, pwi(b, -2))), "a/b^2");
    CHECK_STR(text(dv(add(a, b), add(c, x))), "(a + b)/(c + x)");
    CHECK_STR(text(pwi(add(a, b), -1)), "1/(a + b)");
    CHECK_STR(text(pw(pw(x, a), b)), "(x^a)^b");
    CHECK_STR(text(pw(x, pw(a, b))), "x^(a^b)");
    CHECK_STR(text(pw(x, neg(a))), "x^(-a)");
    CHECK_STR(text(pw(x, mul(a, b))), "x^(a*b)");
    CHECK_STR(text(pwi(add(x, I(1)), 2)), "(x + 1)^2");
    CHECK_STR(text(fn(LG_FN_EXP, neg(x))), "exp(-x)");
    CHECK_STR(text(pw(fn(LG_FN_SIN, x), I(2))), "sin(x)^2");
}

TEST(text_signs_and_numbers)
{
    lg_ex a = sym("a"), b = sym("b"), x = sym("x"), y = sym("y");
    CHECK_STR(text(sub(a, mul(I(2), b))), "a - 2*b");
    CHECK_STR(text(sub(y, x)), "-x + y");
    CHECK_STR(text(neg(x)), "-x");
    CHECK_STR(text(neg(add(x, y))), "-x - y");
    CHECK_STR(text(sub(x, I(1))), "x - 1");
    CHECK_STR(text(add(x, R(1, 2))), "x + 1/2");
    CHECK_STR(text(sub(x, R(1, 2))), "x - 1/2");
    CHECK_STR(text(R(1, 3)), "1/3");
    CHECK_STR(text(R(-2, 3)), "-2/3");
    CHECK_STR(text(I(-7)), "-7");
    CHECK_STR(text(I(-INT64_MAX)), "-9223372036854775807");
    CHECK_STR(text(D(0.1)), "0.1");
    CHECK_STR(text(D(2.5)), "5/2"); /* dyadic: exact */
    CHECK_STR(text(mul(D(0.1), x)), "0.1*x");
    CHECK_STR(text(mul(D(-0.1), x)), "-0.1*x");
    CHECK_STR(text(dv(mul(D(0.1), x), y)), "0.1*x/y");
    CHECK_STR(text(dv(mul(D(-0.3), x), y)), "-0.3*x/y");
    CHECK_STR(text(pw(x, D(0.1))), "x^0.1");
    CHECK_STR(text(pw(x, D(-0.1))), "1/x^0.1");
    CHECK_STR(text(pw(x, D(1e-300))), "x^1e-300");
    CHECK_STR(text(dv(neg(x), y)), "-x/y");
    CHECK_STR(text(dv(I(-1), x)), "-1/x");
    CHECK_STR(text(dv(I(3), mul(I(2), x))), "3/(2*x)");
    CHECK_STR(text(mul(R(-3, 2), x)), "-3/2*x");
    CHECK_STR(text(sub(a, mul(R(3, 2), b))), "a - 3/2*b");
    CHECK_STR(text(add(mul(D(0.1), x), D(0.2))), "0.1*x + 0.2");
}

TEST(text_products_and_powers)
{
    lg_ex m = sym("m"), l = sym("l"), v = sym("q1'"), x = sym("x"), y = sym("y");
    lg_ex th = sym("th1");
    CHECK_STR(text(mul3(R(1, 2), m, pwi(v, 2))), "1/2*m*q1'^2");
    CHECK_STR(text(dv(m, mul(I(2), l))), "m/(2*l)");
    CHECK_STR(text(mul3(m, fn(LG_FN_SIN, th), l)), "l*m*sin(th1)");
    CHECK_STR(text(mul3(pwi(l, 2), m, pwi(v, 2))), "l^2*m*q1'^2");
    CHECK_STR(text(mul(x, pwi(y, 3))), "x*y^3");
    CHECK_STR(text(lg_ex_sqrt(A, x)), "sqrt(x)");
    CHECK_STR(text(lg_ex_sqrt(A, add(x, I(1)))), "sqrt(x + 1)");
    CHECK_STR(text(pw(x, R(-1, 2))), "1/sqrt(x)");
    CHECK_STR(text(pw(x, R(3, 2))), "x^(3/2)");
    CHECK_STR(text(pw(x, R(-3, 2))), "1/x^(3/2)");
    CHECK_STR(text(dv(x, lg_ex_sqrt(A, y))), "x/sqrt(y)");
    CHECK_STR(text(lg_ex_sqrt(A, I(2))), "sqrt(2)");
    CHECK_STR(text(mul(I(3), lg_ex_sqrt(A, I(2)))), "3*sqrt(2)");
    CHECK_STR(text(mul(lg_ex_sqrt(A, I(2)), x)), "sqrt(2)*x");
    CHECK_STR(text(mul(pw(I(2), x), x)), "2^x*x");
    CHECK_STR(text(mul(pw(x, y), pwi(y, 2))), "x^y*y^2");
    CHECK_STR(text(mul(pw(y, x), pwi(x, 2))), "x^2*y^x");
    CHECK_STR(text(mul(pwi(x, -2), pwi(y, -1))), "1/(x^2*y)");
    CHECK_STR(text(mul3(R(1, 2), pwi(x, -2), y)), "y/(2*x^2)");
}

/* A number or minus sign written right before a sum would be distributed
 * over it when the text is read back (2*(a + b)*c -> (2*a + 2*b)*c, another
 * node), so these forms keep the product together. */
TEST(text_forms_that_read_back_as_the_same_node)
{
    lg_ex a = sym("a"), b = sym("b"), c = sym("c"), x = sym("x"), y = sym("y");
    lg_ex s1 = add(a, b), s2 = add(c, x);
    CHECK_STR(text(mul(I(2), mul(s1, s2))), "2*((a + b)*(c + x))");
    CHECK_STR(text(neg(mul(s1, s2))), "-((a + b)*(c + x))");
    CHECK_STR(text(neg(dv(s1, x))), "-((a + b)/x)");
    CHECK_STR(text(mul(I(2), dv(s1, x))), "2*((a + b)/x)");
    CHECK_STR(text(dv(s1, x)), "(a + b)/x");
    CHECK_STR(text(mul(R(3, 4), dv(I(1), s1))), "3/4/(a + b)");
    CHECK_STR(text(mul(R(3, 4), dv(s1, s2))), "3/4*((a + b)/(c + x))");
    CHECK_STR(text(mul(R(3, 4), pwi(s1, -2))), "3/(4*(a + b)^2)");
    CHECK_STR(text(mul(R(3, 4), dv(I(1), mul(s1, s2)))), "3/4/((a + b)*(c + x))");
    CHECK_STR(text(mul(R(3, 4), dv(I(1), mul(x, s1)))), "3/(4*x*(a + b))");
    CHECK_STR(text(mul(I(2), mul(x, s1))), "2*x*(a + b)");
    CHECK_STR(text(mul(I(3), pw(s1, x))), "3*(a + b)^x");
    CHECK_STR(text(add(neg(mul(s1, s2)), y)), "-((a + b)*(c + x)) + y");
    CHECK_STR(text(sub(pwi(y, 3), mul(s1, s2))), "y^3 - (a + b)*(c + x)");
    CHECK_STR(text(sub(pwi(y, 3), mul(I(2), mul(s1, s2)))), "y^3 - 2*((a + b)*(c + x))");
}

TEST(text_functions_and_symbols)
{
    lg_ex x = sym("x"), y = sym("y"), th = sym("th1");
    CHECK_STR(text(lg_ex_fn2(A, LG_FN_ATAN2, y, x)), "atan2(y, x)");
    CHECK_STR(text(lg_ex_fn2(A, LG_FN_ATAN2, add(x, y), neg(x))), "atan2(x + y, -x)");
    CHECK_STR(text(fn(LG_FN_ABS, x)), "abs(x)");
    CHECK_STR(text(fn(LG_FN_SIGN, x)), "sign(x)");
    CHECK_STR(text(fn(LG_FN_LOG, add(x, I(2)))), "log(x + 2)");
    CHECK_STR(text(fn(LG_FN_SIN, neg(th))), "-sin(th1)");
    CHECK_STR(text(fn(LG_FN_COS, fn(LG_FN_SIN, mul(I(30), sym("t"))))), "cos(sin(30*t))");
    CHECK_STR(text(sym("q1'")), "q1'");
    lg_ex acc = lg_sym(A, "q1''", LG_SYM_OTHER, 0);
    CHECK_STR(text(mul(sym("m"), acc)), "m*q1''");
    CHECK_STR(text(add(sym("q10"), sym("q2"))), "q2 + q10"); /* digits as numbers */
    CHECK_STR(text(add(add(sym("a"), sym("b")), add(sym("c"), I(1)))), "a + b + c + 1");
    /* 1/2*m*q1'^2 + 1/2*I*q2'^2: same degree, ordered by factors */
    lg_ex v2 = lg_sym(A, "q2'", LG_SYM_VEL, 10);
    lg_ex T =
        add(mul3(R(1, 2), sym("m"), pwi(sym("q1'"), 2)), mul3(R(1, 2), sym("I"), pwi(v2, 2)));
    CHECK_STR(text(T), "1/2*I*q2'^2 + 1/2*m*q1'^2");
    lg_ex k = sym("K_11"), c = sym("c");
    CHECK_STR(text(sub(add(mul(k, x), I(1)), mul(c, pwi(x, 3)))), "-c*x^3 + K_11*x + 1");
}

TEST(text_error_cases)
{
    lg_strbuf_reset(&B);
    CHECK(lg_print_text(A, LG_EX_NONE, &B) == -1);
    CHECK(lg_strbuf_status(&B) == LG_STRBUF_EINVAL);
    CHECK(strlen(lg_strbuf_message(&B)) > 0);
    /* sticky until reset */
    CHECK(lg_strbuf_puts(&B, "x") == -1);
    CHECK(lg_print_text(A, sym("x"), &B) == -1);
    lg_strbuf_reset(&B);
    CHECK(lg_strbuf_status(&B) == LG_STRBUF_OK);
    CHECK_STR(lg_strbuf_message(&B), "");
    CHECK(lg_print_text(A, sym("x"), &B) == 0);
    CHECK_STR(lg_strbuf_cstr(&B), "x");
    CHECK(lg_print_text(A, (lg_ex)(lg_arena_size(A) + 1), &B) == -1);
    CHECK_STR(lg_strbuf_cstr(&B), "x"); /* nothing half-written */
}

/* ---------------------------------------------------------------------------
 * Doubles.
 * ------------------------------------------------------------------------- */
static const char *dbl(double v)
{
    lg_strbuf_reset(&B);
    return lg_print_double(v, &B) == 0 ? lg_strbuf_cstr(&B) : NULL;
}

TEST(doubles_shortest_round_trip)
{
    CHECK_STR(dbl(0.1), "0.1");
    CHECK_STR(dbl(-0.1), "-0.1");
    CHECK_STR(dbl(1e-300), "1e-300");
    CHECK_STR(dbl(1.5e-5), "1.5e-5");
    CHECK_STR(dbl(1e20), "1e20");
    CHECK_STR(dbl(9007199254740994.0), "9007199254740994"); /* 2^53 + 2 */
    CHECK_STR(dbl(9007199254740992.0 * 4 + 8), "36028797018963976");
    CHECK_STR(dbl(1152921504606846976.0), "1152921504606847000"); /* 2^60 */
    CHECK_STR(dbl(-1152921504606846976.0), "-1152921504606847000");
    CHECK_STR(dbl(-0.0), "0");
    CHECK_STR(dbl(0.0), "0");
    CHECK_STR(dbl(5e-324), "5e-324");
    CHECK_STR(dbl(DBL_MAX), "1.7976931348623157e308");
    CHECK_STR(dbl(1.0 / 3.0), "0.3333333333333333");
    CHECK_STR(dbl(0.1 + 0.2), "0.30000000000000004");
    CHECK_STR(dbl(123.456), "123.456");
    CHECK_STR(dbl(100), "100");
    CHECK_STR(dbl(1e6), "1e6");
    CHECK_STR(dbl(0.0001), "0.0001");
    CHECK_STR(dbl(-2.5), "-2.5");
    /* random bit patterns: read back exactly, and one digit fewer does not */
    uint64_t s = 0x9E3779B97F4A7C15u;
    int bad = 0, tested = 0;
    for (int i = 0; i < 3000; i++) {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        double v;
        memcpy(&v, &s, sizeof v);
        if (!isfinite(v)) continue;
        const char *p = dbl(v);
        tested++;
        if (!p || strtod(p, NULL) != v) {
            fprintf(stderr, "no round trip: %.17g -> %s\n", v, p ? p : "(null)");
            bad++;
            continue;
        }
        /* significant digits: no leading zeros, nor an integer's trailing ones */
        char mant[64];
        size_t nm = 0;
        for (const char *c = p; *c && *c != 'e' && nm < 63; c++)
            if (*c >= '0' && *c <= '9' && (nm || *c != '0')) mant[nm++] = *c;
        while (nm > 1 && mant[nm - 1] == '0') nm--;
        int digits = (int)nm;
        char fewer[64];
        snprintf(fewer, sizeof fewer, "%.*e", digits - 2 >= 0 ? digits - 2 : 0, v);
        if (digits > 1 && strtod(fewer, NULL) == v) {
            fprintf(stderr, "not shortest: %s (%s)\n", p, fewer);
            bad++;
        }
    }
    CHECK(tested > 2900);
    CHECK(bad == 0);
}

TEST(doubles_non_finite_refused)
{
    lg_strbuf_reset(&B);
    CHECK(lg_strbuf_puts(&B, "[") == 0);
    CHECK(lg_print_json_number(NAN, &B) == -1);
    CHECK(lg_strbuf_status(&B) == LG_STRBUF_ENONFINITE);
    CHECK_STR(lg_strbuf_cstr(&B), "[");
    lg_strbuf_reset(&B);
    CHECK(lg_print_double(INFINITY, &B) == -1);
    lg_strbuf_reset(&B);
    CHECK(lg_print_json_number(-INFINITY, &B) == -1);
    CHECK(lg_strbuf_status(&B) == LG_STRBUF_ENONFINITE);
    lg_strbuf_reset(&B);
    CHECK(lg_print_json_number(-0.0, &B) == 0);
    CHECK(lg_strbuf_puts(&B, ",") == 0);
    CHECK(lg_print_json_number(2.5e-8, &B) == 0);
    CHECK_STR(lg_strbuf_cstr(&B), "0,2.5e-8");
}

/* ---------------------------------------------------------------------------
 * JSON strings.
 * ------------------------------------------------------------------------- */
TEST(json_escapes)
{
    lg_strbuf_reset(&B);
    CHECK(lg_print_json_string("a\"b\\c\n\t\r\b\f\x01\x1f\x7f/\xc3\xa9", &B) == 0);
    CHECK_STR(lg_strbuf_cstr(&B), "\"a\\\"b\\\\c\\n\\t\\r\\b\\f\\u0001\\u001f\x7f/\xc3\xa9\"");
    lg_strbuf_reset(&B);
    CHECK(lg_print_json_string_n("a\0b", 3, &B) == 0);
    CHECK_STR(lg_strbuf_cstr(&B), "\"a\\u0000b\"");
    lg_strbuf_reset(&B);
    CHECK(lg_print_json_string("", &B) == 0);
    CHECK_STR(lg_strbuf_cstr(&B), "\"\"");
    lg_strbuf_reset(&B);
    lg_ex e = mul3(R(1, 2), sym("m"), pwi(sym("q1'"), 2));
    CHECK(lg_print_json_expr(A, e, &B) == 0);
    CHECK_STR(lg_strbuf_cstr(&B), "\"1/2*m*q1'^2\"");
}

/* ---------------------------------------------------------------------------
 * LaTeX.
 * ------------------------------------------------------------------------- */
static const char *tex_name(const char *name)
{
    lg_strbuf_reset(&B);
    return lg_print_latex_name(name, &B) == 0 ? lg_strbuf_cstr(&B) : NULL;
}

TEST(latex_symbols)
{
    CHECK_STR(tex_name("th1"), "\\theta_{1}");
    CHECK_STR(tex_name("q2'"), "\\dot{q}_{2}");
    CHECK_STR(tex_name("q2''"), "\\ddot{q}_{2}");
    CHECK_STR(tex_name("th1'"), "\\dot{\\theta}_{1}");
    CHECK_STR(tex_name("EI"), "\\mathrm{EI}");
    CHECK_STR(tex_name("K_11"), "K_{11}");
    CHECK_STR(tex_name("K11"), "K_{11}");
    CHECK_STR(tex_name("q1"), "q_{1}");
    CHECK_STR(tex_name("x"), "x");
    CHECK_STR(tex_name("alpha"), "\\alpha");
    CHECK_STR(tex_name("Omega"), "\\Omega");
    CHECK_STR(tex_name("lambda_1"), "\\lambda_{1}");
    CHECK_STR(tex_name("theta12"), "\\theta_{12}");
    CHECK_STR(tex_name("m_tip"), "m_{\\mathrm{tip}}");
    CHECK_STR(tex_name("a_b"), "a_{b}");
    CHECK_STR(tex_name("b_1'"), "\\dot{b}_{1}");
    CHECK_STR(tex_name("q1_a"), "q_{1,a}");
    CHECK_STR(tex_name("EI2"), "\\mathrm{EI}_{2}");
    CHECK_STR(tex_name("x''''"), "x^{(4)}");
    CHECK_STR(tex_name("beta"), "\\beta");
    CHECK_STR(tex_name("Alpha"), "\\mathrm{Alpha}");
}

TEST(latex_expressions)
{
    lg_ex m = sym("m"), l = sym("l"), v = sym("q1'"), x = sym("x"), a = sym("a"), b = sym("b");
    lg_ex c = sym("c"), th = sym("th1");
    CHECK_STR(latex(mul3(R(1, 2), m, pwi(v, 2))), "\\frac{1}{2}\\,m\\,\\dot{q}_{1}^{2}");
    CHECK_STR(latex(dv(m, mul(I(2), l))), "\\frac{m}{2\\,l}");
    CHECK_STR(latex(mul(a, pwi(b, -2))), "\\frac{a}{b^{2}}");
    CHECK_STR(latex(pwi(x, -1)), "\\frac{1}{x}");
    CHECK_STR(latex(dv(neg(x), mul(I(2), a))), "-\\frac{x}{2\\,a}");
    CHECK_STR(latex(dv(add(a, b), add(c, x))), "\\frac{a + b}{c + x}");
    CHECK_STR(latex(dv(mul(a, add(b, c)), x)), "\\frac{a\\,\\left(b + c\\right)}{x}");
    CHECK_STR(latex(lg_ex_sqrt(A, x)), "\\sqrt{x}");
    CHECK_STR(latex(pw(add(x, I(1)), R(-1, 2))), "\\frac{1}{\\sqrt{x + 1}}");
    CHECK_STR(latex(pw(x, R(3, 2))), "x^{\\frac{3}{2}}");
    CHECK_STR(latex(pwi(fn(LG_FN_SIN, th), 2)), "\\sin^{2}\\left(\\theta_{1}\\right)");
    CHECK_STR(latex(pwi(add(a, b), 2)), "\\left(a + b\\right)^{2}");
    CHECK_STR(latex(mul(add(a, b), c)), "c\\,\\left(a + b\\right)");
    CHECK_STR(latex(sub(a, mul(I(2), b))), "a - 2\\,b");
    CHECK_STR(latex(fn(LG_FN_ABS, x)), "\\left|x\\right|");
    CHECK_STR(latex(fn(LG_FN_LOG, x)), "\\ln\\left(x\\right)");
    CHECK_STR(latex(lg_ex_fn2(A, LG_FN_ATAN2, a, x)),
              "\\operatorname{atan2}\\left(a, x\\right)");
    CHECK_STR(latex(mul(I(3), pw(I(2), sym("t")))), "3 \\cdot 2^{t}");
    CHECK_STR(latex(mul(D(1.5e-5), x)), "1.5 \\cdot 10^{-5}\\,x");
    CHECK_STR(latex(D(1e-300)), "10^{-300}");
    CHECK_STR(latex(pw(D(1e-300), x)), "\\left(10^{-300}\\right)^{x}");
    CHECK_STR(latex(pw(x, add(a, b))), "x^{a + b}");
    CHECK_STR(latex(pw(neg(a), b)), "\\left(-a\\right)^{b}");
    CHECK_STR(latex(mul(sym("K_11"), pwi(sym("q1"), 2))), "K_{11}\\,q_{1}^{2}");
    CHECK_STR(latex(R(-1, 2)), "-\\frac{1}{2}");
    CHECK_STR(latex(sub(x, R(1, 2))), "x - \\frac{1}{2}");
}

/* ---------------------------------------------------------------------------
 * Guards.
 * ------------------------------------------------------------------------- */
TEST(size_guard_on_shared_dag)
{
    /* e_k = sin(e_{k-1}) + cos(e_{k-1}): 2k nodes, a tree of 2^k leaves */
    lg_ex e = sym("x");
    for (int k = 0; k < 40; k++) e = add(fn(LG_FN_SIN, e), fn(LG_FN_COS, e));
    lg_strbuf_reset(&B);
    lg_strbuf_set_limit(&B, 100000);
    CHECK(lg_strbuf_puts(&B, "prefix ") == 0);
    CHECK(lg_print_text(A, e, &B) == -1);
    CHECK(lg_strbuf_status(&B) == LG_STRBUF_ETOOLARGE);
    CHECK_STR(lg_strbuf_message(&B),
              "expression too large to print (more than 100000 characters)");
    CHECK_STR(lg_strbuf_cstr(&B), "prefix ");
    lg_strbuf_reset(&B);
    CHECK(lg_print_latex(A, e, &B) == -1);
    CHECK(lg_strbuf_status(&B) == LG_STRBUF_ETOOLARGE);
    lg_strbuf_reset(&B);
    CHECK(lg_print_json_expr(A, e, &B) == -1);
    CHECK(lg_strbuf_status(&B) == LG_STRBUF_ETOOLARGE);
    CHECK(B.len == 0);
    /* a small one still fits, exactly to the character */
    lg_strbuf_reset(&B);
    lg_strbuf_set_limit(&B, 5);
    CHECK(lg_print_text(A, add(sym("x"), sym("y")), &B) == 0);
    CHECK_STR(lg_strbuf_cstr(&B), "x + y");
    lg_strbuf_reset(&B);
    lg_strbuf_set_limit(&B, 4);
    CHECK(lg_print_text(A, add(sym("x"), sym("y")), &B) == -1);
    lg_strbuf_set_limit(&B, LG_STRBUF_DEFAULT_LIMIT);
    lg_strbuf_reset(&B);
}

TEST(depth_guard)
{
    /* two chains differing only at the bottom: ordering their sum compares
     * them all the way down, so this exercises the comparison's depth too */
    lg_ex u = sym("x"), w = sym("y");
    int deep = LG_PRINT_MAX_DEPTH - 10;
    for (int k = 0; k < deep; k++) {
        u = fn(LG_FN_SIN, u);
        w = fn(LG_FN_SIN, w);
    }
    lg_ex sum = add(u, w);
    CHECK(lg_ex_error(A) == LG_EX_OK);
    const char *s = text(sum);
    CHECK(s != NULL);
    CHECK(s && strncmp(s, "sin(sin(", 8) == 0 && B.len == 2 * (5 * (size_t)deep + 1) + 3);
    CHECK(s && strstr(s, "(x)") && strstr(s, "(y)") && strstr(s, "(x)") < strstr(s, "(y)"));
    CHECK(latex(sum) != NULL);
    for (int k = 0; k < 20; k++) u = fn(LG_FN_SIN, u);
    CHECK(text(u) == NULL);
    CHECK(lg_strbuf_status(&B) == LG_STRBUF_EDEPTH);
    CHECK(B.len == 0);
    CHECK(latex(u) == NULL);
    CHECK(lg_strbuf_status(&B) == LG_STRBUF_EDEPTH);
    lg_strbuf_reset(&B);
}

/* Every allocation the printers make, failed in turn: each failure is a
 * clean -1 / LG_STRBUF_ENOMEM with the buffer as it was (ASan sees leaks). */
TEST(out_of_memory)
{
    lg_ex x = sym("x"), y = sym("y"), z = sym("z");
    lg_ex e = x;
    for (int k = 0; k < 12; k++)
        e = add(mul(fn(LG_FN_SIN, e), add(y, I(k))), dv(z, add(pwi(e, 2), I(1))));
    CHECK(lg_ex_error(A) == LG_EX_OK);
    int failures = 0;
    bool done = false;
    for (long n = 0; n < 100000 && !done; n++) {
        int succeeded = 0;
        for (int mode = 0; mode < 3; mode++) {
            lg_strbuf buf;
            lg_strbuf_init(&buf);
            lg_alloc_fail_after(-1);
            bool pre = lg_strbuf_puts(&buf, "keep") == 0;
            lg_alloc_fail_after(n);
            int rc = mode == 0   ? lg_print_text(A, e, &buf)
                     : mode == 1 ? lg_print_latex(A, e, &buf)
                                 : lg_print_json_expr(A, e, &buf);
            lg_alloc_fail_after(-1);
            if (rc == 0) {
                succeeded++;
            } else {
                failures++;
                CHECK(pre && lg_strbuf_status(&buf) == LG_STRBUF_ENOMEM);
                CHECK_STR(lg_strbuf_cstr(&buf), "keep");
            }
            lg_strbuf_free(&buf);
        }
        done = succeeded == 3;
    }
    CHECK(done);
    CHECK(failures > 10);
}

/* ---------------------------------------------------------------------------
 * Property test: a reader of the printed text, written independently.
 *
 * It evaluates the model-language grammar (Lua's precedences: ^ right-
 * associative and above unary minus) and carries, next to each value, the
 * magnitude its rounding errors scale with (|a| + |b| for a sum, the
 * condition-weighted sizes for products, quotients, powers and functions).
 * The printed form and lg_ex_eval evaluate the same expression in different
 * orders, so they may differ by rounding: by a few units of 1e-16 of that
 * magnitude.  1e-12 of it is the tolerance.
 * ------------------------------------------------------------------------- */
typedef struct val {
    double v, s;
} val;

typedef struct reader {
    const char *p;
    bool err;
    const double *values; /* by lg_sym_number */
    bool generic;         /* every function a distinct affine map */
} reader;

static val rd_expr(reader *r);

static void rd_space(reader *r)
{
    while (*r->p == ' ') r->p++;
}

static bool rd_eat(reader *r, char c)
{
    rd_space(r);
    if (*r->p != c) return false;
    r->p++;
    return true;
}

static bool name_char(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           c == '_';
}

static double dfn(const char *f, double x)
{
    if (!strcmp(f, "sin")) return fabs(cos(x));
    if (!strcmp(f, "cos")) return fabs(sin(x));
    if (!strcmp(f, "tan")) return 1 + tan(x) * tan(x);
    if (!strcmp(f, "asin") || !strcmp(f, "acos")) return 1 / sqrt(1 - x * x);
    if (!strcmp(f, "atan")) return 1 / (1 + x * x);
    if (!strcmp(f, "sinh")) return cosh(x);
    if (!strcmp(f, "cosh")) return fabs(sinh(x));
    if (!strcmp(f, "tanh")) return 1 - tanh(x) * tanh(x);
    if (!strcmp(f, "exp")) return exp(x);
    if (!strcmp(f, "log")) return 1 / fabs(x);
    if (!strcmp(f, "sqrt")) return 0.5 / sqrt(x);
    if (!strcmp(f, "abs")) return 1;
    return 0; /* sign */
}

/* In generic mode each function is x*c1 + c2 with constants of its own: a
 * change of parse cannot hide behind sign() or atan2(0, ...) being
 * constant. */
static double generic_fn(const char *f, double x)
{
    unsigned h = 5381;
    for (const char *c = f; *c; c++) h = h * 33 + (unsigned char)*c;
    return x * (0.5 + (h % 97) / 97.0) + (h % 89) / 89.0;
}

static double apply_fn(const char *f, double x, bool *ok)
{
    *ok = true;
    if (!strcmp(f, "sin")) return sin(x);
    if (!strcmp(f, "cos")) return cos(x);
    if (!strcmp(f, "tan")) return tan(x);
    if (!strcmp(f, "asin")) return asin(x);
    if (!strcmp(f, "acos")) return acos(x);
    if (!strcmp(f, "atan")) return atan(x);
    if (!strcmp(f, "sinh")) return sinh(x);
    if (!strcmp(f, "cosh")) return cosh(x);
    if (!strcmp(f, "tanh")) return tanh(x);
    if (!strcmp(f, "exp")) return exp(x);
    if (!strcmp(f, "log")) return log(x);
    if (!strcmp(f, "sqrt")) return sqrt(x);
    if (!strcmp(f, "abs")) return fabs(x);
    if (!strcmp(f, "sign")) return (x > 0) - (x < 0);
    *ok = false;
    return NAN;
}

static val rd_call(reader *r, const char *f)
{
    val x = rd_expr(r);
    if (r->generic) {
        double v = generic_fn(f, x.v);
        if (!strcmp(f, "atan2") && rd_eat(r, ',')) v += 0.37 * rd_expr(r).v;
        if (!rd_eat(r, ')')) r->err = true;
        return (val){v, fabs(v)};
    }
    if (!strcmp(f, "atan2")) {
        if (!rd_eat(r, ',')) r->err = true;
        val y = rd_expr(r); /* atan2(x, y) here: x is the first argument */
        if (!rd_eat(r, ')')) r->err = true;
        double d = x.v * x.v + y.v * y.v, v = atan2(x.v, y.v);
        return (val){v, fabs(v) + (fabs(y.v) * x.s + fabs(x.v) * y.s) / d};
    }
    if (!rd_eat(r, ')')) r->err = true;
    bool ok;
    double v = apply_fn(f, x.v, &ok);
    if (!ok) r->err = true;
    return (val){v, fabs(v) + dfn(f, x.v) * x.s};
}

static val rd_primary(reader *r)
{
    rd_space(r);
    const char *p = r->p;
    if (*p == '(') {
        r->p++;
        val v = rd_expr(r);
        if (!rd_eat(r, ')')) r->err = true;
        return v;
    }
    if ((*p >= '0' && *p <= '9') || *p == '.') {
        char *end;
        double v = strtod(p, &end);
        r->p = end;
        return (val){v, fabs(v)};
    }
    if (!name_char(*p)) {
        r->err = true;
        return (val){NAN, NAN};
    }
    char name[64];
    size_t n = 0;
    while (name_char(p[n]) && n < 60) n++;
    while (p[n] == '\'' && n < 62) n++;
    memcpy(name, p, n);
    name[n] = '\0';
    r->p = p + n;
    if (*r->p == '(') {
        r->p++;
        return rd_call(r, name);
    }
    lg_ex s = sym(name);
    if (!s) {
        r->err = true;
        return (val){NAN, NAN};
    }
    double v = r->values[lg_sym_number(A, s)];
    return (val){v, fabs(v)};
}

static val rd_unary(reader *r);

static val rd_power(reader *r)
{
    val b = rd_primary(r);
    if (!rd_eat(r, '^')) return b;
    val e = rd_unary(r); /* right-associative, and -x allowed */
    double v = pow(b.v, e.v);
    double s = fabs(v);
    if (b.v != 0) s += fabs(v) * (fabs(e.v) * b.s / fabs(b.v) + fabs(log(fabs(b.v))) * e.s);
    return (val){v, s};
}

static val rd_unary(reader *r)
{
    if (rd_eat(r, '-')) {
        val x = rd_unary(r);
        return (val){-x.v, x.s};
    }
    return rd_power(r);
}

static val rd_term(reader *r)
{
    val x = rd_unary(r);
    for (;;) {
        if (rd_eat(r, '*')) {
            val y = rd_unary(r);
            x = (val){x.v * y.v, x.s * fabs(y.v) + fabs(x.v) * y.s};
        } else if (rd_eat(r, '/')) {
            val y = rd_unary(r);
            x = (val){x.v / y.v, x.s / fabs(y.v) + fabs(x.v) * y.s / (y.v * y.v)};
        } else {
            return x;
        }
    }
}

static val rd_expr(reader *r)
{
    val x = rd_term(r);
    for (;;) {
        if (rd_eat(r, '+')) {
            val y = rd_term(r);
            x = (val){x.v + y.v, x.s + y.s};
        } else if (rd_eat(r, '-')) {
            val y = rd_term(r);
            x = (val){x.v - y.v, x.s + y.s};
        } else {
            return x;
        }
    }
}

static bool read_text(const char *s, const double *values, bool generic, val *out)
{
    reader r = {s, false, values, generic};
    *out = rd_expr(&r);
    rd_space(&r);
    return !r.err && *r.p == '\0';
}

/* Random expressions over the test symbols; `rng` is a xorshift state. */
static uint64_t next(uint64_t *rng)
{
    *rng ^= *rng << 13;
    *rng ^= *rng >> 7;
    *rng ^= *rng << 17;
    return *rng;
}

static int pick(uint64_t *rng, int n) { return (int)(next(rng) % (uint64_t)n); }

static lg_ex rand_leaf(lg_arena *ar, const lg_ex *syms, uint64_t *rng)
{
    switch (pick(rng, 6)) {
    case 0: return lg_ex_int(ar, pick(rng, 9) - 4);
    case 1: return lg_ex_rat(ar, pick(rng, 7) - 3, pick(rng, 4) + 2);
    case 2: return lg_ex_num(ar, (pick(rng, 2001) - 1000) * 1e-3 + 1e-9);
    default: return syms[pick(rng, (int)NSYMS)];
    }
}

/* A positive expression made of x (for bases of non-integer powers, logs). */
static lg_ex positive(lg_arena *ar, lg_ex x)
{
    return lg_ex_add(ar, lg_ex_powi(ar, x, 2), lg_ex_rat(ar, 1, 2));
}

static lg_ex rand_expr(lg_arena *ar, const lg_ex *syms, uint64_t *rng, int depth)
{
    if (depth == 0 || pick(rng, 5) == 0) return rand_leaf(ar, syms, rng);
    lg_ex x = rand_expr(ar, syms, rng, depth - 1);
    switch (pick(rng, 16)) {
    case 0:
    case 1: return lg_ex_add(ar, x, rand_expr(ar, syms, rng, depth - 1));
    case 2: return lg_ex_sub(ar, x, rand_expr(ar, syms, rng, depth - 1));
    case 3:
    case 4: return lg_ex_mul(ar, x, rand_expr(ar, syms, rng, depth - 1));
    case 5: return lg_ex_div(ar, x, positive(ar, rand_expr(ar, syms, rng, depth - 1)));
    case 6: return lg_ex_neg(ar, x);
    case 7: return lg_ex_powi(ar, x, pick(rng, 5) - 1);
    case 8: return lg_ex_powi(ar, positive(ar, x), -pick(rng, 3) - 1);
    case 9: {
        static const int64_t ps[] = {1, -1, 3, -3, 1, 2}, qs[] = {2, 2, 2, 2, 3, 3};
        int k = pick(rng, 6);
        return lg_ex_pow(ar, positive(ar, x), lg_ex_rat(ar, ps[k], qs[k]));
    }
    case 10:
        return lg_ex_pow(ar, positive(ar, x),
                         lg_ex_fn1(ar, LG_FN_SIN, rand_expr(ar, syms, rng, depth - 1)));
    case 11: {
        static const lg_fn fs[] = {LG_FN_SIN,  LG_FN_COS, LG_FN_ATAN,
                                   LG_FN_TANH, LG_FN_ABS, LG_FN_SIGN};
        return lg_ex_fn1(ar, fs[pick(rng, 6)], x);
    }
    case 12: return lg_ex_fn1(ar, LG_FN_EXP, lg_ex_fn1(ar, LG_FN_SIN, x));
    case 13: return lg_ex_fn1(ar, LG_FN_LOG, positive(ar, x));
    case 14:
        return lg_ex_fn2(ar, LG_FN_ATAN2, x,
                         positive(ar, rand_expr(ar, syms, rng, depth - 1)));
    default: return lg_ex_mul(ar, lg_ex_num(ar, 0.1 * (pick(rng, 40) - 20) + 0.05), x);
    }
}

/* Removing a pair of grouping parentheses (not a call's, not around an
 * exponent that is a power or negated: those are kept on purpose) must change
 * the value, or they were not needed.  Read with generic functions. */
static int redundant_groups(const char *s, const double *values)
{
    val whole;
    if (!read_text(s, values, true, &whole) || !isfinite(whole.v)) return 0;
    double ref = whole.v;
    int redundant = 0;
    size_t n = strlen(s);
    char *t = malloc(n + 1);
    if (!t) return 1;
    for (size_t i = 0; i < n; i++) {
        if (s[i] != '(' || (i > 0 && (name_char(s[i - 1]) || s[i - 1] == '\''))) continue;
        size_t j = i + 1;
        int level = 1, top_pow = 0;
        for (; j < n && level; j++) {
            level += (s[j] == '(') - (s[j] == ')');
            top_pow += level == 1 && s[j] == '^';
        }
        j--; /* s[j] == ')' */
        if (i > 0 && s[i - 1] == '^' && (s[i + 1] == '-' || top_pow)) continue;
        /* -((a + b)*c) and 2*((a + b)/c): kept so that the number is not
         * distributed over the sum when read back */
        if (s[i + 1] == '(' && i > 0 &&
            (s[i - 1] == '-' ||
             (s[i - 1] == '*' && i > 1 && s[i - 2] >= '0' && s[i - 2] <= '9')))
            continue;
        /* (1/2)^x and 1/2^x are equal numbers but not equal nodes */
        if (s[i + 1] == '1' && s[i + 2] == '/' && j + 1 < n && s[j + 1] == '^') continue;
        memcpy(t, s, i);
        memcpy(t + i, s + i + 1, j - i - 1);
        memcpy(t + j - 1, s + j + 1, n - j);
        val v;
        if (read_text(t, values, true, &v) && fabs(v.v - ref) <= 1e-13 * fabs(ref)) {
            fprintf(stderr, "same value without parentheses: %s\n", t);
            redundant++;
        }
    }
    free(t);
    return redundant;
}

static bool balanced_tex(const char *s)
{
    int braces = 0, lr = 0;
    for (const char *p = s; *p; p++) {
        braces += (*p == '{') - (*p == '}');
        if (braces < 0) return false;
    }
    for (const char *p = s; (p = strstr(p, "\\left")); p++) lr++;
    for (const char *p = s; (p = strstr(p, "\\right")); p++) lr--;
    return braces == 0 && lr == 0;
}

TEST(random_expressions_read_back)
{
    uint64_t rng = 20240601;
    int compared = 0, failed = 0, redundant = 0, unbalanced = 0, odd_signs = 0;
    double worst = 0;
    for (int k = 0; k < 500; k++) {
        lg_ex e = rand_expr(A, S, &rng, 4);
        if (!e) {
            lg_ex_clear_error(A);
            continue;
        }
        double values[NSYMS + 8];
        for (size_t i = 0; i < NSYMS + 8; i++) values[i] = (pick(&rng, 2001) - 1000) * 1.5e-3;
        double ref = lg_ex_eval(A, e, values);
        const char *s = text(e);
        if (!s) {
            failed++;
            continue;
        }
        if (strstr(s, "+ -") || strstr(s, "- -") || strstr(s, "*-") || strstr(s, "/-") ||
            strstr(s, "^-") || strstr(s, "--") || strstr(s, "()"))
            odd_signs++;
        if (!isfinite(ref)) continue;
        val v;
        if (!read_text(s, values, false, &v)) {
            fprintf(stderr, "unreadable: %s\n", s);
            failed++;
            continue;
        }
        compared++;
        double err = fabs(v.v - ref) / (v.s > 1e-300 ? v.s : 1e-300);
        if (!(err <= 1e-12)) {
            fprintf(stderr, "mismatch %.17g vs %.17g (scale %.3g): %s\n", v.v, ref, v.s, s);
            failed++;
        }
        if (err > worst) worst = err;
        int r = redundant_groups(s, values);
        if (r) fprintf(stderr, "redundant parentheses: %s\n", s);
        redundant += r;
        const char *tx = latex(e);
        if (!tx || !balanced_tex(tx)) unbalanced++;
    }
    printf("random expressions: %d compared, worst error %.2g of the magnitude\n", compared,
           worst);
    CHECK(compared >= 400);
    CHECK(failed == 0);
    CHECK(redundant == 0);
    CHECK(unbalanced == 0);
    CHECK(odd_signs == 0);
}

/* The same expressions built in an arena where the symbols were created in
 * the opposite order and other nodes first: the same strings. */
TEST(output_independent_of_creation_order)
{
    lg_arena *other = lg_arena_new();
    CHECK(other != NULL);
    if (!other) return;
    lg_ex syms[NSYMS];
    make_symbols(other, syms, true);
    uint64_t noise = 77;
    for (int k = 0; k < 300; k++) (void)rand_expr(other, syms, &noise, 3);
    lg_strbuf b2;
    lg_strbuf_init(&b2);
    uint64_t r1 = 99, r2 = 99;
    int differ = 0, same_id = 0;
    for (int k = 0; k < 300; k++) {
        lg_ex e1 = rand_expr(A, S, &r1, 4), e2 = rand_expr(other, syms, &r2, 4);
        if (!e1 || !e2) continue;
        same_id += e1 == e2;
        lg_strbuf_reset(&b2);
        const char *s1 = text(e1);
        if (!s1 || lg_print_text(other, e2, &b2) != 0 || strcmp(s1, lg_strbuf_cstr(&b2)))
            differ++;
        lg_strbuf_reset(&b2);
        const char *t1 = latex(e1);
        if (!t1 || lg_print_latex(other, e2, &b2) != 0 || strcmp(t1, lg_strbuf_cstr(&b2)))
            differ++;
    }
    CHECK(differ == 0);
    CHECK(same_id < 30); /* the ids really are different */
    lg_strbuf_free(&b2);
    lg_arena_free(other);
}

int main(void)
{
    setup();
    RUN(text_precedence);
    RUN(text_signs_and_numbers);
    RUN(text_products_and_powers);
    RUN(text_forms_that_read_back_as_the_same_node);
    RUN(text_functions_and_symbols);
    RUN(text_error_cases);
    RUN(doubles_shortest_round_trip);
    RUN(doubles_non_finite_refused);
    RUN(json_escapes);
    RUN(latex_symbols);
    RUN(latex_expressions);
    RUN(size_guard_on_shared_dag);
    RUN(depth_guard);
    RUN(out_of_memory);
    RUN(random_expressions_read_back);
    RUN(output_independent_of_creation_order);
    teardown();
    return harness_summary();
}
