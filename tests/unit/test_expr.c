/* test_expr.c - the symbolic engine: canonical forms, hash-consing,
 * derivatives against central finite differences, substitution. */
#include "../harness.h"
#include "sym/expr.h"

#include <stdlib.h>

static lg_arena *A;
static lg_ex X, Y, Z, T;

static void setup(void)
{
    A = lg_arena_new();
    X = lg_sym(A, "x", LG_SYM_COORD, 0);
    Y = lg_sym(A, "y", LG_SYM_COORD, 1);
    Z = lg_sym(A, "z", LG_SYM_PARAM, 0);
    T = lg_sym_time(A);
}

static double at(lg_ex e, double x, double y, double z, double t)
{
    double v[16] = {0};
    v[lg_sym_number(A, X)] = x;
    v[lg_sym_number(A, Y)] = y;
    v[lg_sym_number(A, Z)] = z;
    v[lg_sym_number(A, T)] = t;
    return lg_ex_eval(A, e, v);
}

TEST(hash_consing_and_commutativity)
{
    lg_ex a = lg_ex_add(A, X, Y), b = lg_ex_add(A, Y, X);
    CHECK(a == b);
    CHECK(lg_ex_mul(A, X, Y) == lg_ex_mul(A, Y, X));
    CHECK(lg_ex_add(A, lg_ex_add(A, X, Y), Z) == lg_ex_add(A, X, lg_ex_add(A, Y, Z)));
    CHECK(lg_ex_sub(A, X, X) == lg_ex_int(A, 0));
    CHECK(lg_ex_div(A, X, X) == lg_ex_int(A, 1));
}

TEST(like_terms_and_rationals)
{
    lg_ex half = lg_ex_rat(A, 1, 2);
    int64_t p, q;
    CHECK(lg_ex_num_rational(A, half, &p, &q) && p == 1 && q == 2);
    CHECK(lg_ex_num(A, 0.5) == half); /* dyadic doubles are exact */
    CHECK(lg_ex_num(A, -0.0) == lg_ex_int(A, 0));
    lg_ex e = lg_ex_add(A, lg_ex_mul(A, half, X), lg_ex_mul(A, half, X));
    CHECK(e == X);
    lg_ex two_x = lg_ex_mul(A, lg_ex_int(A, 2), X);
    CHECK(lg_ex_add(A, X, X) == two_x);
    CHECK(lg_ex_mul(A, X, X) == lg_ex_powi(A, X, 2));
    CHECK(lg_ex_mul(A, lg_ex_powi(A, X, 2), lg_ex_powi(A, X, -2)) == lg_ex_int(A, 1));
    /* 2*(x + y) - 2*x = 2*y: numbers distribute over a sum */
    lg_ex s = lg_ex_sub(A, lg_ex_mul(A, lg_ex_int(A, 2), lg_ex_add(A, X, Y)), two_x);
    CHECK(s == lg_ex_mul(A, lg_ex_int(A, 2), Y));
    CHECK(lg_ex_div(A, lg_ex_int(A, 1), lg_ex_int(A, 3)) == lg_ex_rat(A, 1, 3));
    CHECK(lg_ex_add(A, lg_ex_rat(A, 1, 3), lg_ex_rat(A, 1, 6)) == half);
    CHECK(lg_ex_sqrt(A, lg_ex_int(A, 4)) == lg_ex_int(A, 2));
    CHECK(lg_ex_op(A, lg_ex_sqrt(A, lg_ex_int(A, 2))) == LG_OP_POW);
    CHECK(lg_ex_powi(A, lg_ex_mul(A, X, Y), 2) ==
          lg_ex_mul(A, lg_ex_powi(A, X, 2), lg_ex_powi(A, Y, 2)));
}

TEST(pythagoras)
{
    lg_ex s2 = lg_ex_powi(A, lg_ex_fn1(A, LG_FN_SIN, X), 2);
    lg_ex c2 = lg_ex_powi(A, lg_ex_fn1(A, LG_FN_COS, X), 2);
    CHECK(lg_ex_add(A, s2, c2) == lg_ex_int(A, 1));
    /* 1 + 2 sin^2 + 2 cos^2 is the number 3, not 1 + 2*1 */
    lg_ex two = lg_ex_int(A, 2);
    CHECK(lg_ex_sum(A, 3,
                    (lg_ex[]){lg_ex_int(A, 1), lg_ex_mul(A, two, s2),
                              lg_ex_mul(A, two, c2)}) == lg_ex_int(A, 3));
    /* a*y^2*sin^2 + a*y^2*cos^2 + z = a*y^2 + z, nested */
    lg_ex k = lg_ex_mul(A, Z, lg_ex_powi(A, Y, 2));
    lg_ex e = lg_ex_sum(A, 3, (lg_ex[]){lg_ex_mul(A, k, s2), lg_ex_mul(A, k, c2), Z});
    CHECK(e == lg_ex_add(A, k, Z));
    /* the spinning hoop: cos^2 th (cos^2 wt + sin^2 wt) + sin^2 th = 1 */
    lg_ex wt = lg_ex_mul(A, Z, T);
    lg_ex cwt2 = lg_ex_powi(A, lg_ex_fn1(A, LG_FN_COS, wt), 2);
    lg_ex swt2 = lg_ex_powi(A, lg_ex_fn1(A, LG_FN_SIN, wt), 2);
    lg_ex h = lg_ex_sum(A, 3, (lg_ex[]){lg_ex_mul(A, c2, cwt2), lg_ex_mul(A, c2, swt2), s2});
    CHECK(h == lg_ex_int(A, 1));
    /* unequal coefficients are left alone, and stay correct */
    lg_ex u = lg_ex_add(A, lg_ex_mul(A, lg_ex_int(A, 2), s2), c2);
    CHECK_NEAR(at(u, 0.3, 0, 0, 0), 2 * pow(sin(0.3), 2) + pow(cos(0.3), 2), 1e-15);
}

TEST(functions_fold_and_parity)
{
    CHECK(lg_ex_fn1(A, LG_FN_SIN, lg_ex_int(A, 0)) == lg_ex_int(A, 0));
    CHECK(lg_ex_fn1(A, LG_FN_COS, lg_ex_int(A, 0)) == lg_ex_int(A, 1));
    CHECK(lg_ex_add(A, lg_ex_fn1(A, LG_FN_SIN, lg_ex_neg(A, X)), lg_ex_fn1(A, LG_FN_SIN, X)) ==
          lg_ex_int(A, 0));
    CHECK(lg_ex_fn1(A, LG_FN_COS, lg_ex_neg(A, X)) == lg_ex_fn1(A, LG_FN_COS, X));
    lg_arena *b = lg_arena_new();
    CHECK(lg_ex_fn1(b, LG_FN_LOG, lg_ex_int(b, -1)) == LG_EX_NONE);
    CHECK(lg_ex_error(b) == LG_EX_EDOMAIN);
    lg_ex_clear_error(b);
    CHECK(lg_ex_div(b, lg_ex_int(b, 1), lg_ex_int(b, 0)) == LG_EX_NONE);
    CHECK(lg_ex_error(b) == LG_EX_EDIV0);
    lg_ex_clear_error(b);
    CHECK(lg_ex_pow(b, lg_ex_int(b, 0), lg_ex_int(b, -2)) == LG_EX_NONE);
    CHECK(lg_ex_error(b) == LG_EX_EDIV0);
    /* errors propagate through builders */
    CHECK(lg_ex_add(b, LG_EX_NONE, lg_ex_int(b, 1)) == LG_EX_NONE);
    lg_arena_free(b);
}

/* A random expression over x, y, z, t of depth up to d (fixed seed). */
static unsigned long rng = 12345;
static unsigned rnd(unsigned n)
{
    rng = rng * 6364136223846793005UL + 1442695040888963407UL;
    return (unsigned)((rng >> 33) % n);
}

static lg_ex random_expr(int d)
{
    if (d == 0 || rnd(4) == 0) {
        switch (rnd(6)) {
        case 0: return X;
        case 1: return Y;
        case 2: return Z;
        case 3: return T;
        case 4: return lg_ex_rat(A, (int64_t)rnd(7) - 3, (int64_t)rnd(3) + 1);
        default: return lg_ex_num(A, 0.1 * (double)rnd(20) + 0.05);
        }
    }
    lg_ex a = random_expr(d - 1), b = random_expr(d - 1);
    switch (rnd(9)) {
    case 0:
    case 1: return lg_ex_add(A, a, b);
    case 2: return lg_ex_sub(A, a, b);
    case 3:
    case 4: return lg_ex_mul(A, a, b);
    case 5: return lg_ex_powi(A, a, (int64_t)rnd(4) + 1);
    case 6: return lg_ex_fn1(A, LG_FN_SIN, a);
    case 7: return lg_ex_fn1(A, LG_FN_COS, lg_ex_add(A, a, b));
    default: return lg_ex_fn1(A, LG_FN_EXP, lg_ex_mul(A, lg_ex_rat(A, 1, 10), a));
    }
}

/* Derivatives agree with central differences at random points. */
TEST(derivatives_vs_finite_differences)
{
    int checked = 0;
    for (int k = 0; k < 400; k++) {
        lg_ex e = random_expr(5);
        if (!e) continue;
        lg_ex dx = lg_ex_diff(A, e, X), dt = lg_ex_diff(A, e, T);
        CHECK(dx != LG_EX_NONE && dt != LG_EX_NONE);
        double x = 0.3 + 0.01 * rnd(50), y = -0.2 + 0.01 * rnd(40), z = 0.7, t = 0.4;
        double h = 1e-4;
        /* Richardson-extrapolated central difference: error O(h^4) */
        double d1 = (at(e, x + h, y, z, t) - at(e, x - h, y, z, t)) / (2 * h);
        double d2 = (at(e, x + h / 2, y, z, t) - at(e, x - h / 2, y, z, t)) / h;
        double fd = (4 * d2 - d1) / 3;
        double an = at(dx, x, y, z, t);
        double scale = fabs(at(e, x, y, z, t)) + fabs(fd) + 1;
        if (!isfinite(fd) || !isfinite(an) || scale > 1e6) continue;
        CHECK_NEAR(an, fd, 1e-7 * scale);
        double t1 = (at(e, x, y, z, t + h) - at(e, x, y, z, t - h)) / (2 * h);
        double t2 = (at(e, x, y, z, t + h / 2) - at(e, x, y, z, t - h / 2)) / h;
        double fdt = (4 * t2 - t1) / 3;
        CHECK_NEAR(at(dt, x, y, z, t), fdt, 1e-7 * (fabs(fdt) + scale));
        checked++;
    }
    CHECK(checked > 300);
}

TEST(derivative_rules_exact)
{
    lg_ex two = lg_ex_int(A, 2);
    CHECK(lg_ex_diff(A, lg_ex_powi(A, X, 2), X) == lg_ex_mul(A, two, X));
    CHECK(lg_ex_diff(A, lg_ex_fn1(A, LG_FN_SIN, X), X) == lg_ex_fn1(A, LG_FN_COS, X));
    CHECK(lg_ex_diff(A, lg_ex_mul(A, Z, Y), X) == lg_ex_int(A, 0));
    lg_ex d = lg_ex_diff(A, lg_ex_fn2(A, LG_FN_ATAN2, Y, X), X);
    CHECK_NEAR(at(d, 0.5, 0.3, 0, 0), -0.3 / (0.25 + 0.09), 1e-15);
    lg_ex xx = lg_ex_pow(A, X, X); /* d x^x = x^x (log x + 1) */
    CHECK_NEAR(at(lg_ex_diff(A, xx, X), 1.7, 0, 0, 0), pow(1.7, 1.7) * (log(1.7) + 1), 1e-13);
    CHECK(lg_ex_diff(A, lg_ex_fn1(A, LG_FN_ABS, X), X) == lg_ex_fn1(A, LG_FN_SIGN, X));
}

TEST(total_time_derivative)
{
    lg_ex xv = lg_sym(A, "x'", LG_SYM_VEL, 0), yv = lg_sym(A, "y'", LG_SYM_VEL, 1);
    lg_ex q[2] = {X, Y}, v[2] = {xv, yv};
    lg_ex e = lg_ex_mul(A, lg_ex_fn1(A, LG_FN_SIN, X), lg_ex_mul(A, Y, T));
    lg_ex d = lg_ex_total_dt(A, e, 2, q, v);
    double vals[16] = {0};
    vals[lg_sym_number(A, X)] = 0.4;
    vals[lg_sym_number(A, Y)] = 1.3;
    vals[lg_sym_number(A, T)] = 0.7;
    vals[lg_sym_number(A, xv)] = -0.2;
    vals[lg_sym_number(A, yv)] = 0.9;
    double want = cos(0.4) * -0.2 * 1.3 * 0.7 + sin(0.4) * 0.9 * 0.7 + sin(0.4) * 1.3;
    CHECK_NEAR(lg_ex_eval(A, d, vals), want, 1e-15);
    CHECK(lg_ex_total_dt(A, xv, 2, q, v) == LG_EX_NONE);
    CHECK(lg_ex_error(A) == LG_EX_EVEL);
    lg_ex_clear_error(A);
}

TEST(substitution_and_contains)
{
    lg_ex e = lg_ex_add(A, lg_ex_powi(A, X, 2), lg_ex_fn1(A, LG_FN_SIN, Y));
    lg_ex from[1] = {X}, to[1] = {lg_ex_add(A, Y, Z)};
    lg_ex s = lg_ex_subst(A, e, 1, from, to);
    CHECK(!lg_ex_contains(A, s, X));
    CHECK(lg_ex_contains(A, s, Z));
    CHECK_NEAR(at(s, 9, 0.2, 0.5, 0), pow(0.7, 2) + sin(0.2), 1e-15);
    CHECK(lg_ex_subst(A, e, 1, (lg_ex[]){Y}, (lg_ex[]){Y}) == e);
}

TEST(counts)
{
    /* x*y + sin(x*y): tree 1 + 1 + 1 + 1 = 4 operations, DAG 3 */
    lg_ex xy = lg_ex_mul(A, X, Y);
    lg_ex e = lg_ex_add(A, xy, lg_ex_fn1(A, LG_FN_SIN, xy));
    CHECK(lg_ex_count_ops_tree(A, 1, &e) == 4);
    CHECK(lg_ex_count_ops_dag(A, 1, &e) == 3);
}

TEST(node_limit)
{
    lg_arena *b = lg_arena_new();
    lg_arena_set_limit(b, 40);
    lg_ex x = lg_sym(b, "x", LG_SYM_COORD, 0), acc = x;
    for (int i = 0; i < 100 && acc; i++) acc = lg_ex_fn1(b, LG_FN_SIN, acc);
    CHECK(acc == LG_EX_NONE);
    CHECK(lg_ex_error(b) == LG_EX_ETOOBIG);
    lg_arena_free(b);
}

int main(void)
{
    setup();
    RUN(hash_consing_and_commutativity);
    RUN(like_terms_and_rationals);
    RUN(pythagoras);
    RUN(functions_fold_and_parity);
    RUN(derivatives_vs_finite_differences);
    RUN(derivative_rules_exact);
    RUN(total_time_derivative);
    RUN(substitution_and_contains);
    RUN(counts);
    RUN(node_limit);
    lg_arena_free(A);
    return harness_summary();
}
