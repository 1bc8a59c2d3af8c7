#define _POSIX_C_SOURCE 200809L /* strdup */
/* test_dimcheck.c - dimensional analysis of derived models.
 *
 * Models are built by hand (coordinates, params with units, T, V, D, Q,
 * points, masses, gravity, loads) and derived with lg_eom_derive; the
 * expected dimensions are worked out by hand in the comments, so each check
 * compares against an independent derivation, not against the code's output.
 */
#include "../harness.h"

#include "base/alloc.h"
#include "base/diag.h"
#include "mech/dimcheck.h"
#include "mech/eom.h"
#include "model/model.h"
#include "sym/expr.h"
#include "sym/print.h"
#include "sym/units.h"

#include <stdlib.h>
#include <string.h>

/* ---- a model built by hand ------------------------------------------------- */

enum { MAXC = 4, MAXP = 12, MAXPT = 4 };

typedef struct fixture {
    lg_model m;
    lg_coord coords[MAXC];
    lg_param params[MAXP];
    lg_point points[MAXPT];
    lg_mass masses[MAXPT];
    lg_load loads[2];
    lg_ex Q[MAXC];
    lg_eom *e;
} fixture;

static void fx_init(fixture *f)
{
    memset(f, 0, sizeof *f);
    f->m.ar = lg_arena_new();
    f->m.file = (char *)"test";
    f->m.t = lg_sym_time(f->m.ar);
    f->m.coords = f->coords;
    f->m.params = f->params;
    f->m.points = f->points;
    f->m.masses = f->masses;
    f->m.loads = f->loads;
    f->m.Q = f->Q;
    lg_ex zero = lg_ex_int(f->m.ar, 0);
    f->m.T = f->m.V = f->m.D = zero;
    for (int j = 0; j < MAXC; j++) f->Q[j] = zero;
}

static void fx_free(fixture *f)
{
    lg_eom_free(f->e);
    lg_arena_free(f->m.ar);
}

/* name and name' (the names must live as long as the fixture: literals). */
static lg_ex coord(fixture *f, const char *name, const char *vname, const char *unit)
{
    int k = f->m.ncoords++;
    lg_coord *c = &f->coords[k];
    c->name = (char *)name;
    c->unit = (char *)unit;
    c->q = lg_sym(f->m.ar, name, LG_SYM_COORD, k);
    c->v = lg_sym(f->m.ar, vname, LG_SYM_VEL, k);
    return c->q;
}

static lg_ex vel(const fixture *f, int k) { return f->coords[k].v; }

/* A param whose definition is the number `value`. */
static lg_ex param(fixture *f, const char *name, double value, const char *unit)
{
    int k = f->m.nparams++;
    lg_param *p = &f->params[k];
    p->name = (char *)name;
    p->unit = (char *)unit;
    p->value = value;
    p->unit_scale = 1;
    p->def = lg_ex_num(f->m.ar, value);
    p->sym = lg_sym(f->m.ar, name, LG_SYM_PARAM, k);
    return p->sym;
}

/* A param defined by an expression of earlier params. */
static lg_ex param_def(fixture *f, const char *name, lg_ex def, const char *unit)
{
    lg_ex s = param(f, name, 0, unit);
    f->params[f->m.nparams - 1].def = def;
    return s;
}

static lg_status derive(fixture *f)
{
    lg_err err = LG_ERR_INIT;
    if (lg_ex_error(f->m.ar) != LG_EX_OK) return LG_ERR_NOMEM;
    return lg_eom_derive(&f->m, &f->e, &err);
}

/* Shorthands over the fixture's arena. */
#define AR         (f->m.ar)
#define NUM(x)     lg_ex_num(AR, (x))
#define RAT(p, q)  lg_ex_rat(AR, (p), (q))
#define ADD(x, y)  lg_ex_add(AR, (x), (y))
#define SUB(x, y)  lg_ex_sub(AR, (x), (y))
#define MUL(x, y)  lg_ex_mul(AR, (x), (y))
#define DIV(x, y)  lg_ex_div(AR, (x), (y))
#define POWI(x, n) lg_ex_powi(AR, (x), (n))
#define FN(fn, x)  lg_ex_fn1(AR, (fn), (x))
#define HALF(x)    MUL(RAT(1, 2), (x))

static bool dim_is(lg_dim d, int m, int l, int t)
{
    return lg_dim_equal(d, lg_dim_make(m, l, t, 0, 0, 0, 0));
}

static char *report(fixture *f)
{
    lg_strbuf b;
    lg_strbuf_init(&b);
    if (lg_dimcheck_report(&f->m, f->e, &b, NULL) != 0) {
        lg_strbuf_free(&b);
        return NULL;
    }
    char *s = strdup(lg_strbuf_cstr(&b));
    lg_strbuf_free(&b);
    return s;
}

static bool contains(const char *hay, const char *needle)
{
    return hay && strstr(hay, needle) != NULL;
}

/* ---- the source's Example 2 -------------------------------------------------- */

typedef struct ex2 {
    lg_ex EI, l, m, I, F0, M0, w, q1, q2;
} ex2;

/* k22_over_l2: write K22 = 4*EI/l^2 (a wrong stiffness: N, not N*m) instead
 * of 4*EI/l.  moment_in_newton: the generalized force on q2 is F0 [N]
 * instead of M0 [N*m]. */
static void example2(fixture *f, ex2 *x, bool units, bool k22_over_l2, bool moment_in_newton)
{
    fx_init(f);
    x->EI = param(f, "EI", 2.0e4, units ? "N*m^2" : NULL);
    x->l = param(f, "l", 1.2, units ? "m" : NULL);
    x->m = param(f, "m", 3.0, units ? "kg" : NULL);
    x->I = param(f, "I", 0.02, units ? "kg*m^2" : NULL);
    x->F0 = param(f, "F0", 10, units ? "N" : NULL);
    x->M0 = param(f, "M0", 2, units ? "N*m" : NULL);
    x->w = param(f, "w", 30, units ? "rad/s" : NULL);
    x->q1 = coord(f, "q1", "q1'", units ? "m" : NULL);
    x->q2 = coord(f, "q2", "q2'", units ? "rad" : NULL);
    lg_ex K11 = DIV(MUL(NUM(12), x->EI), POWI(x->l, 3));
    lg_ex K12 = DIV(MUL(NUM(-6), x->EI), POWI(x->l, 2));
    lg_ex K22 = DIV(MUL(NUM(4), x->EI), k22_over_l2 ? POWI(x->l, 2) : x->l);
    f->m.T = ADD(HALF(MUL(x->m, POWI(vel(f, 0), 2))), HALF(MUL(x->I, POWI(vel(f, 1), 2))));
    f->m.V = ADD(ADD(HALF(MUL(K11, POWI(x->q1, 2))), MUL(K12, MUL(x->q1, x->q2))),
                 HALF(MUL(K22, POWI(x->q2, 2))));
    lg_ex wt = MUL(x->w, f->m.t);
    f->Q[0] = MUL(x->F0, FN(LG_FN_SIN, wt));
    f->Q[1] = MUL(moment_in_newton ? x->F0 : x->M0, FN(LG_FN_COS, wt));
}

TEST(example2_is_consistent)
{
    fixture fs, *f = &fs;
    ex2 x;
    example2(f, &x, true, false, false);
    CHECK(derive(f) == 0);
    lg_dimcheck d;
    CHECK(lg_dimcheck_run(&f->m, f->e, &d, NULL) == 0);
    CHECK(d.any_units);
    CHECK(d.problems == 0);
    CHECK(d.unchecked == 0);
    CHECK(d.nmissing == 0);
    CHECK(d.coords[0].source == LG_DIMCHECK_GIVEN && dim_is(d.coords[0].dim, 0, 1, 0));
    CHECK(d.coords[1].source == LG_DIMCHECK_GIVEN && dim_is(d.coords[1].dim, 0, 0, 0));
    CHECK(d.T.verdict == LG_DIMCHECK_OK && dim_is(d.T.dim, 1, 2, -2) && !d.T.partial);
    CHECK(d.V.verdict == LG_DIMCHECK_OK && dim_is(d.V.dim, 1, 2, -2) && !d.V.partial);
    CHECK(d.D.verdict == LG_DIMCHECK_ABSENT);
    /* Q1 = F0 sin(w t): N; Q2 = M0 cos(w t): N*m; both do work in J. */
    CHECK(d.Q[0].verdict == LG_DIMCHECK_OK && dim_is(d.Q[0].dim, 1, 1, -2));
    CHECK(d.Q[1].verdict == LG_DIMCHECK_OK && dim_is(d.Q[1].dim, 1, 2, -2));
    /* M11 = m (kg), M22 = I (kg m^2), M12 = 0. */
    CHECK(d.M[0].verdict == LG_DIMCHECK_OK && dim_is(d.M[0].dim, 1, 0, 0));
    CHECK(d.M[1].verdict == LG_DIMCHECK_ABSENT && d.M[2].verdict == LG_DIMCHECK_ABSENT);
    CHECK(d.M[3].verdict == LG_DIMCHECK_OK && dim_is(d.M[3].dim, 1, 2, 0));
    /* K11 = 12 EI/l^3: N/m; K12 = -6 EI/l^2: N; K22 = 4 EI/l: N*m. */
    CHECK(d.K[0].verdict == LG_DIMCHECK_OK && dim_is(d.K[0].dim, 1, 0, -2));
    CHECK(d.K[1].verdict == LG_DIMCHECK_OK && dim_is(d.K[1].dim, 1, 1, -2));
    CHECK(d.K[2].verdict == LG_DIMCHECK_OK && dim_is(d.K[2].dim, 1, 1, -2));
    CHECK(d.K[3].verdict == LG_DIMCHECK_OK && dim_is(d.K[3].dim, 1, 2, -2));
    lg_dimcheck_free(&d);

    char *r = report(f);
    CHECK(contains(r, "units:\n"));
    CHECK(contains(r, "q1: m (length)    q2: rad (dimensionless)\n"));
    CHECK(contains(r, "  T: J ok\n"));
    CHECK(contains(r, "  V: J ok\n"));
    CHECK(contains(r, "  D*t: (no dissipation)\n"));
    CHECK(contains(r, "  Q[q1]*q1: J ok (Q[q1]: N)\n"));
    CHECK(contains(r, "  Q[q2]*q2: J ok (Q[q2]: J)\n"));
    CHECK(contains(r, "K[q1,q1]: kg/s^2    K[q1,q2]: N\n"));
    CHECK(contains(r, "  verdict: consistent\n"));
    CHECK(!contains(r, "problem:"));
    if (getenv("DIMCHECK_SHOW")) printf("%s", r ? r : "(null)\n");
    free(r);
    fx_free(f);
}

TEST(wrong_stiffness_makes_V_inconsistent)
{
    fixture fs, *f = &fs;
    ex2 x;
    example2(f, &x, true, true, false);
    CHECK(derive(f) == 0);
    lg_dimcheck d;
    CHECK(lg_dimcheck_run(&f->m, f->e, &d, NULL) == 0);
    /* 1/2 K22 q2^2 is now N while the other two terms are J. */
    CHECK(d.problems == 1);
    CHECK(d.nlist == 1 && d.list[0].kind == LG_DIMCHECK_SUM);
    CHECK(d.nlist == 1 && strncmp(d.list[0].text, "V: ", 3) == 0);
    CHECK(d.nlist == 1 && contains(d.list[0].text, " is N, where the other 2 terms are J"));
    CHECK(d.V.verdict == LG_DIMCHECK_INCONSISTENT && !d.V.known);
    CHECK(d.T.verdict == LG_DIMCHECK_OK);
    /* K22 = 4 EI/l^2: N, and K22 q2 q2 is not energy; K11, K12 unchanged. */
    CHECK(d.K[3].known && dim_is(d.K[3].dim, 1, 1, -2) &&
          d.K[3].verdict == LG_DIMCHECK_MISMATCH);
    CHECK(d.K[0].verdict == LG_DIMCHECK_OK && d.K[1].verdict == LG_DIMCHECK_OK);
    lg_dimcheck_free(&d);
    char *r = report(f);
    CHECK(contains(r, "  V: inconsistent"));
    CHECK(contains(r, "  problem: V: terms of unlike dimension in a sum: "));
    CHECK(contains(r, "K[q2,q2]: N (K*q*q not energy)"));
    CHECK(contains(r, "  verdict: inconsistent (1 problem)\n"));
    if (getenv("DIMCHECK_SHOW")) printf("%s", r ? r : "(null)\n");
    free(r);
    fx_free(f);
}

TEST(force_on_an_angle_in_newton_is_reported)
{
    fixture fs, *f = &fs;
    ex2 x;
    example2(f, &x, true, false, true);
    CHECK(derive(f) == 0);
    lg_dimcheck d;
    CHECK(lg_dimcheck_run(&f->m, f->e, &d, NULL) == 0);
    CHECK(d.problems == 1);
    CHECK(d.nlist == 1 && d.list[0].kind == LG_DIMCHECK_NOT_ENERGY);
    CHECK(d.nlist == 1 && strncmp(d.list[0].text, "Q[q2]: Q[q2]*q2 has dimension N", 31) == 0);
    CHECK(d.Q[0].verdict == LG_DIMCHECK_OK);
    CHECK(d.Q[1].verdict == LG_DIMCHECK_MISMATCH && dim_is(d.Q[1].dim, 1, 1, -2));
    lg_dimcheck_free(&d);
    char *r = report(f);
    CHECK(contains(r, "  Q[q2]*q2: mismatch: N is not energy (Q[q2]: N)\n"));
    CHECK(contains(r, "  verdict: inconsistent (1 problem)\n"));
    free(r);
    fx_free(f);
}

TEST(no_units_says_so)
{
    fixture fs, *f = &fs;
    ex2 x;
    example2(f, &x, false, false, false);
    CHECK(derive(f) == 0);
    lg_dimcheck d;
    CHECK(lg_dimcheck_run(&f->m, f->e, &d, NULL) == 0);
    CHECK(!d.any_units);
    CHECK(d.problems == 0);
    CHECK(d.T.verdict == LG_DIMCHECK_UNKNOWN && d.V.verdict == LG_DIMCHECK_UNKNOWN);
    lg_dimcheck_free(&d);
    char *r = report(f);
    CHECK_STR(r, "units: none given; dimensions not checked\n");
    free(r);
    fx_free(f);
}

/* V = k (1 - cos x) with x in m: cos of a length. */
TEST(sin_of_a_length_is_reported)
{
    fixture fs, *f = &fs;
    fx_init(f);
    lg_ex k = param(f, "k", 5, "J"), m = param(f, "m", 1, "kg");
    lg_ex q = coord(f, "x", "x'", "m");
    f->m.T = HALF(MUL(m, POWI(vel(f, 0), 2)));
    f->m.V = MUL(k, SUB(NUM(1), FN(LG_FN_COS, q)));
    CHECK(derive(f) == 0);
    lg_dimcheck d;
    CHECK(lg_dimcheck_run(&f->m, f->e, &d, NULL) == 0);
    /* Counted once, though cos(x) also appears in dV/dx, K and f. */
    CHECK(d.problems == 1);
    CHECK(d.nlist == 1 && d.list[0].kind == LG_DIMCHECK_FN_ARG);
    CHECK(d.nlist == 1 && contains(d.list[0].text, "the argument of cos has dimension m"));
    /* cos(...) is dimensionless whatever its argument, so V is J, but not
     * consistent. */
    CHECK(d.V.verdict == LG_DIMCHECK_INCONSISTENT && d.V.known && dim_is(d.V.dim, 1, 2, -2));
    CHECK(d.T.verdict == LG_DIMCHECK_OK);
    lg_dimcheck_free(&d);
    char *r = report(f);
    CHECK(contains(r, "problem: V: cos(x): the argument of cos has dimension m; it must be "
                      "dimensionless\n"));
    free(r);
    fx_free(f);
}

/* T = 1/2 m x'^2 pins x down: x'^2 is J/kg = m^2/s^2, so x is m.  V = m g y
 * pins y down through dV/dy = m g (N): y is J/N = m.  z only appears in a
 * force, so nothing tells its unit. */
TEST(coordinate_units_are_inferred)
{
    fixture fs, *f = &fs;
    fx_init(f);
    lg_ex m = param(f, "m", 2, "kg"), k = param(f, "k", 100, "N/m"),
          g = param(f, "g", 9.81, "m/s^2");
    lg_ex F = param(f, "F", 1, "N");
    lg_ex x = coord(f, "x", "x'", NULL);
    lg_ex y = coord(f, "y", "y'", NULL);
    coord(f, "z", "z'", NULL);
    f->m.T = HALF(MUL(m, POWI(vel(f, 0), 2)));
    f->m.V = ADD(HALF(MUL(k, POWI(x, 2))), MUL(MUL(m, g), y));
    f->Q[2] = F;
    CHECK(derive(f) == 0);
    lg_dimcheck d;
    CHECK(lg_dimcheck_run(&f->m, f->e, &d, NULL) == 0);
    CHECK(d.coords[0].source == LG_DIMCHECK_FROM_T && dim_is(d.coords[0].dim, 0, 1, 0));
    CHECK(d.coords[1].source == LG_DIMCHECK_FROM_V && dim_is(d.coords[1].dim, 0, 1, 0));
    CHECK(d.coords[2].source == LG_DIMCHECK_NO_UNIT);
    CHECK(d.problems == 0);
    CHECK(d.T.verdict == LG_DIMCHECK_OK && d.V.verdict == LG_DIMCHECK_OK);
    CHECK(d.Q[2].verdict == LG_DIMCHECK_UNKNOWN && d.Q[2].known &&
          dim_is(d.Q[2].dim, 1, 1, -2));
    CHECK(d.unchecked == 1);
    CHECK(d.nmissing == 1 && d.missing[0] == f->coords[2].q);
    lg_dimcheck_free(&d);
    char *r = report(f);
    CHECK(contains(
        r,
        "x: m (length, inferred from T)    y: m (length, inferred from V)    z: no unit\n"));
    CHECK(contains(r, "Q[z]*z: not checked (z has no unit) (Q[z]: N)\n"));
    CHECK(contains(r, "verdict: partly checked (no unit: coordinate z)\n"));
    free(r);
    fx_free(f);
}

/* A chain: T = 1/2 m x'^2 + m x' y' gives x from M_xx = m (round 1); only
 * then does M_xy = m give y: kg * (m/s) * y' = J, so y is m (round 2). */
TEST(inference_follows_a_chain)
{
    fixture fs, *f = &fs;
    fx_init(f);
    lg_ex m = param(f, "m", 2, "kg");
    coord(f, "x", "x'", NULL);
    coord(f, "y", "y'", NULL);
    f->m.T = ADD(HALF(MUL(m, POWI(vel(f, 0), 2))), MUL(m, MUL(vel(f, 0), vel(f, 1))));
    CHECK(derive(f) == 0);
    lg_dimcheck d;
    CHECK(lg_dimcheck_run(&f->m, f->e, &d, NULL) == 0);
    CHECK(d.coords[0].source == LG_DIMCHECK_FROM_T && dim_is(d.coords[0].dim, 0, 1, 0));
    CHECK(d.coords[1].source == LG_DIMCHECK_FROM_T && dim_is(d.coords[1].dim, 0, 1, 0));
    CHECK(d.problems == 0 && d.unchecked == 0 && d.T.verdict == LG_DIMCHECK_OK);
    lg_dimcheck_free(&d);
    fx_free(f);
}

/* An inferred coordinate is then checked against the rest: with x from T
 * (m), V = 1/2 k x^2 with k in N (not N/m) is not energy. */
TEST(inferred_unit_exposes_a_wrong_potential)
{
    fixture fs, *f = &fs;
    fx_init(f);
    lg_ex m = param(f, "m", 2, "kg"), k = param(f, "k", 100, "N");
    lg_ex x = coord(f, "x", "x'", NULL);
    f->m.T = HALF(MUL(m, POWI(vel(f, 0), 2)));
    f->m.V = HALF(MUL(k, POWI(x, 2)));
    CHECK(derive(f) == 0);
    lg_dimcheck d;
    CHECK(lg_dimcheck_run(&f->m, f->e, &d, NULL) == 0);
    CHECK(d.coords[0].source == LG_DIMCHECK_FROM_T);
    CHECK(d.V.verdict == LG_DIMCHECK_MISMATCH && dim_is(d.V.dim, 1, 3, -2));
    CHECK(d.problems == 1 && d.list[0].kind == LG_DIMCHECK_NOT_ENERGY);
    lg_dimcheck_free(&d);
    fx_free(f);
}

/* The double pendulum by transformation equations, in SI units. */
static void pendulum(fixture *f, bool mixed_point)
{
    fx_init(f);
    lg_ex m1 = param(f, "m1", 1, "kg"), m2 = param(f, "m2", 1, "kg");
    lg_ex l1 = param(f, "l1", 1, "m"), l2 = param(f, "l2", 1, "m");
    lg_ex g = param(f, "g", 9.81, "m/s^2");
    lg_ex th1 = coord(f, "th1", "th1'", "rad"), th2 = coord(f, "th2", "th2'", "rad");
    lg_vec p1 = {
        2,
        {MUL(l1, FN(LG_FN_SIN, th1)), lg_ex_neg(AR, MUL(l1, FN(LG_FN_COS, th1))), LG_EX_NONE}};
    lg_ex y2 = mixed_point ? lg_ex_neg(AR, MUL(POWI(l2, 2), FN(LG_FN_COS, th2)))
                           : lg_ex_neg(AR, MUL(l2, FN(LG_FN_COS, th2)));
    lg_vec p2 = {2, {ADD(p1.c[0], MUL(l2, FN(LG_FN_SIN, th2))), ADD(p1.c[1], y2), LG_EX_NONE}};
    f->points[0] = (lg_point){(char *)"p1", p1, {0, 0}};
    f->points[1] = (lg_point){(char *)"p2", p2, {0, 0}};
    f->m.npoints = 2;
    f->masses[0] = (lg_mass){m1, 0, {0, 0}};
    f->masses[1] = (lg_mass){m2, 1, {0, 0}};
    f->m.nmasses = 2;
    f->m.has_gravity = true;
    f->m.gravity = (lg_vec){2, {NUM(0), lg_ex_neg(AR, g), LG_EX_NONE}};
}

TEST(double_pendulum_is_consistent)
{
    fixture fs, *f = &fs;
    pendulum(f, false);
    CHECK(derive(f) == 0);
    lg_dimcheck d;
    CHECK(lg_dimcheck_run(&f->m, f->e, &d, NULL) == 0);
    CHECK(d.problems == 0 && d.unchecked == 0);
    CHECK(d.T.verdict == LG_DIMCHECK_OK && d.V.verdict == LG_DIMCHECK_OK);
    /* M11 = (m1 + m2) l1^2, M12 = m2 l1 l2 cos(th1 - th2), M22 = m2 l2^2:
     * all kg m^2; K_jk = d2V/dth_j dth_k: all J. */
    for (int i = 0; i < 4; i++) {
        CHECK(d.M[i].verdict == LG_DIMCHECK_OK && dim_is(d.M[i].dim, 1, 2, 0));
        CHECK(d.K[i].verdict == LG_DIMCHECK_OK || d.K[i].verdict == LG_DIMCHECK_ABSENT);
        CHECK(d.K[i].verdict == LG_DIMCHECK_ABSENT || dim_is(d.K[i].dim, 1, 2, -2));
    }
    CHECK(d.K[0].verdict == LG_DIMCHECK_OK && d.K[3].verdict == LG_DIMCHECK_OK);
    lg_dimcheck_free(&d);
    char *r = report(f);
    CHECK(contains(r, "th1: rad (dimensionless)    th2: rad (dimensionless)\n"));
    CHECK(contains(r, "  verdict: consistent\n"));
    if (getenv("DIMCHECK_SHOW")) printf("%s", r ? r : "(null)\n");
    free(r);
    fx_free(f);
}

/* p2's y is -l1 cos th1 - l2^2 cos th2: a length plus an area. */
TEST(point_of_mixed_dimension_is_reported)
{
    fixture fs, *f = &fs;
    pendulum(f, true);
    CHECK(derive(f) == 0);
    lg_dimcheck d;
    CHECK(lg_dimcheck_run(&f->m, f->e, &d, NULL) == 0);
    CHECK(d.problems >= 1);
    bool sum_in_y = false;
    for (int i = 0; i < d.nlist; i++)
        sum_in_y =
            sum_in_y || (d.list[i].kind == LG_DIMCHECK_SUM && contains(d.list[i].text, "m^2"));
    CHECK(sum_in_y);
    CHECK(d.T.verdict == LG_DIMCHECK_INCONSISTENT || d.T.verdict == LG_DIMCHECK_MISMATCH);
    lg_dimcheck_free(&d);
    fx_free(f);
}

/* D = 1/2 c x'^2: with c in N*s/m, D is W and D*t is J. */
TEST(dissipation_times_time_is_energy)
{
    for (int wrong = 0; wrong < 2; wrong++) {
        fixture fs, *f = &fs;
        fx_init(f);
        lg_ex m = param(f, "m", 1, "kg"), c = param(f, "c", 0.3, wrong ? "N/m" : "N*s/m");
        coord(f, "x", "x'", "m");
        f->m.T = HALF(MUL(m, POWI(vel(f, 0), 2)));
        f->m.D = HALF(MUL(c, POWI(vel(f, 0), 2)));
        CHECK(derive(f) == 0);
        lg_dimcheck d;
        CHECK(lg_dimcheck_run(&f->m, f->e, &d, NULL) == 0);
        if (!wrong) {
            CHECK(d.D.verdict == LG_DIMCHECK_OK && dim_is(d.D.dim, 1, 2, -3));
            /* Q = -dD/dx' = -c x': N. */
            CHECK(d.Q[0].verdict == LG_DIMCHECK_OK && dim_is(d.Q[0].dim, 1, 1, -2));
            CHECK(d.problems == 0);
        } else {
            /* c x'^2 with c in N/m: kg/s^2 * m^2/s^2 = kg m^2/s^4, so D*t is
             * kg m^2/s^3 (W), and Q x = c x' x is W too. */
            CHECK(d.D.verdict == LG_DIMCHECK_MISMATCH && dim_is(d.D.dim, 1, 2, -4));
            CHECK(d.Q[0].verdict == LG_DIMCHECK_MISMATCH);
            CHECK(d.problems == 2);
        }
        lg_dimcheck_free(&d);
        char *r = report(f);
        CHECK(contains(r, wrong ? "  D*t: mismatch: W is not energy (D: kg*m^2/s^4)\n"
                                : "  D*t: J ok (D: W)\n"));
        free(r);
        fx_free(f);
    }
}

/* A load F at a point (x, 0): Q_x = F . d(x, 0)/dx = F, in N. */
TEST(load_at_a_point)
{
    fixture fs, *f = &fs;
    fx_init(f);
    lg_ex m = param(f, "m", 1, "kg"), F = param(f, "F", 3, "N"), T0 = param(f, "T0", 2, "s");
    lg_ex x = coord(f, "x", "x'", "m");
    f->points[0] = (lg_point){(char *)"p", {2, {x, NUM(0), LG_EX_NONE}}, {0, 0}};
    f->m.npoints = 1;
    f->masses[0] = (lg_mass){m, 0, {0, 0}};
    f->m.nmasses = 1;
    /* (F exp(-t/T0), F*T0): the second component is N*s, unlike the first. */
    lg_ex decay = FN(LG_FN_EXP, lg_ex_neg(AR, DIV(f->m.t, T0)));
    f->loads[0] = (lg_load){{2, {MUL(F, decay), MUL(F, T0), LG_EX_NONE}}, 0, {0, 0}};
    f->m.nloads = 1;
    CHECK(derive(f) == 0);
    lg_dimcheck d;
    CHECK(lg_dimcheck_run(&f->m, f->e, &d, NULL) == 0);
    CHECK(d.Q[0].verdict == LG_DIMCHECK_OK && dim_is(d.Q[0].dim, 1, 1, -2));
    CHECK(d.T.verdict == LG_DIMCHECK_OK);
    CHECK(d.problems == 1 && d.list[0].kind == LG_DIMCHECK_VECTOR);
    CHECK(d.nlist == 1 &&
          strncmp(d.list[0].text, "load at p: component 2 has dimension kg*m/s, component 1 N",
                  58) == 0);
    lg_dimcheck_free(&d);
    fx_free(f);
}

/* Params: without a unit, one defined by other params takes their dimension;
 * a definition that disagrees with its own unit is reported. */
TEST(params_defined_by_params)
{
    fixture fs, *f = &fs;
    fx_init(f);
    lg_ex EI = param(f, "EI", 2e4, "N*m^2"), l = param(f, "l", 1.2, "m"),
          m = param(f, "m", 3, "kg");
    lg_ex K = param_def(f, "K", DIV(MUL(NUM(12), EI), POWI(l, 3)), NULL); /* N/m */
    param_def(f, "K2", DIV(EI, POWI(l, 2)), "N/m");                       /* N: wrong */
    lg_ex x = coord(f, "x", "x'", "m");
    f->m.T = HALF(MUL(m, POWI(vel(f, 0), 2)));
    f->m.V = HALF(MUL(K, POWI(x, 2)));
    CHECK(derive(f) == 0);
    lg_dimcheck d;
    CHECK(lg_dimcheck_run(&f->m, f->e, &d, NULL) == 0);
    CHECK(d.V.verdict == LG_DIMCHECK_OK);
    CHECK(d.K[0].known && dim_is(d.K[0].dim, 1, 0, -2));
    CHECK(d.problems == 1 && d.list[0].kind == LG_DIMCHECK_PARAM);
    CHECK(d.nlist == 1 &&
          strncmp(d.list[0].text,
                  "param K2: its definition has dimension N but its unit [N/m]", 59) == 0);
    lg_dimcheck_free(&d);
    fx_free(f);
}

/* A param without unit leaves what it touches unknown: the sum it is in is
 * still checked among its other terms, and the verdict names it. */
TEST(partial_check_names_the_missing_param)
{
    fixture fs, *f = &fs;
    fx_init(f);
    lg_ex m = param(f, "m", 1, "kg"), c = param(f, "c", 2, NULL), k = param(f, "k", 4, "N/m");
    lg_ex x = coord(f, "x", "x'", "m");
    f->m.T = HALF(MUL(m, POWI(vel(f, 0), 2)));
    f->m.V = ADD(HALF(MUL(k, POWI(x, 2))), MUL(c, POWI(x, 4)));
    CHECK(derive(f) == 0);
    lg_dimcheck d;
    CHECK(lg_dimcheck_run(&f->m, f->e, &d, NULL) == 0);
    CHECK(d.problems == 0);
    CHECK(d.V.verdict == LG_DIMCHECK_OK && d.V.partial);
    CHECK(d.unchecked == 1);
    CHECK(d.nmissing == 1 && d.missing[0] == c);
    lg_dimcheck_free(&d);
    char *r = report(f);
    CHECK(contains(r, "  V: J ok (partly: some terms have no unit)\n"));
    CHECK(contains(r, "  verdict: partly checked (no unit: c)\n"));
    free(r);
    fx_free(f);
}

/* lg_dimcheck_expr with its message copied to msg (the tests read it as text). */
static int expr_msg(lg_dimcheck_ctx *c, lg_ex e, lg_dim *dim, bool *partial, char *msg,
                    size_t msglen)
{
    lg_err err = LG_ERR_INIT;
    lg_dimcheck_found f = lg_dimcheck_expr(c, e, dim, partial, &err);
    lg_err_copy(&err, msg, msglen);
    return (int)f;
}

/* The rules one at a time, through lg_dimcheck_expr. */
TEST(expression_rules)
{
    fixture fs, *f = &fs;
    fx_init(f);
    lg_ex L = param(f, "L", 1, "m"), H = param(f, "H", 2, "m"), tau = param(f, "tau", 1, "s");
    lg_ex c = param(f, "c", 1, NULL), E = param(f, "E", 1, "J");
    lg_ex t = f->m.t;
    lg_dimcheck_ctx *ctx = lg_dimcheck_ctx_new(&f->m, NULL);
    CHECK(ctx != NULL);
    if (!ctx) {
        fx_free(f);
        return;
    }
    lg_dim d;
    bool partial;
    char msg[200];
    struct {
        lg_ex e;
        int rc;
        int m, l, t;
        bool partial;
    } cases[] = {
        {ADD(L, H), 1, 0, 1, 0, false},            /* m + m              */
        {ADD(L, NUM(1)), -1, 0, 0, 0, false},      /* m + 1: mismatch    */
        {ADD(L, tau), -1, 0, 0, 0, false},         /* m + s              */
        {MUL(L, DIV(E, tau)), 1, 1, 3, -3, false}, /* m * J / s          */
        {POWI(L, -2), 1, 0, -2, 0, false},
        {lg_ex_fn2(AR, LG_FN_ATAN2, L, H), 1, 0, 0, 0, false},    /* atan2(m, m)        */
        {lg_ex_fn2(AR, LG_FN_ATAN2, L, tau), -1, 0, 0, 0, false}, /* atan2(m, s)        */
        {FN(LG_FN_ABS, SUB(L, H)), 1, 0, 1, 0, false},            /* |m - m|            */
        {FN(LG_FN_EXP, DIV(t, tau)), 1, 0, 0, 0, false},          /* exp(s/s)           */
        {FN(LG_FN_EXP, t), -1, 0, 0, 0, false},                   /* exp(s)             */
        {FN(LG_FN_LOG, DIV(L, H)), 1, 0, 0, 0, false},
        {FN(LG_FN_SIN, c), 1, 0, 0, 0, true},                    /* sin(unknown)       */
        {MUL(c, L), 0, 0, 0, 0, false},                          /* unknown * m        */
        {ADD(MUL(c, L), H), 1, 0, 1, 0, true},                   /* unknown term + m   */
        {lg_ex_pow(AR, L, DIV(t, tau)), -1, 0, 0, 0, false},     /* m^(t/tau)          */
        {lg_ex_pow(AR, NUM(2), t), -1, 0, 0, 0, false},          /* 2^t                */
        {lg_ex_pow(AR, NUM(2), DIV(t, tau)), 1, 0, 0, 0, false}, /* 2^(t/tau)          */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        d = lg_dim_invalid();
        int rc = expr_msg(ctx, cases[i].e, &d, &partial, msg, sizeof msg);
        if (rc != cases[i].rc)
            fprintf(stderr, "case %zu: rc %d, expected %d (%s)\n", i, rc, cases[i].rc, msg);
        CHECK(rc == cases[i].rc);
        if (rc == 1) {
            CHECK(dim_is(d, cases[i].m, cases[i].l, cases[i].t));
            CHECK(partial == cases[i].partial);
        }
        if (rc == -1) CHECK(msg[0] != '\0');
    }
    /* Rational exponents: sqrt(L) is m^(1/2); L^1.5 (a double) is m^(3/2). */
    CHECK(expr_msg(ctx, lg_ex_sqrt(AR, L), &d, NULL, NULL, 0) == 1);
    CHECK(lg_dim_equal(d, lg_dim_pow(lg_dim_base(LG_DIM_LENGTH), 1, 2)));
    CHECK(expr_msg(ctx, lg_ex_pow(AR, L, NUM(1.5)), &d, NULL, NULL, 0) == 1);
    CHECK(lg_dim_equal(d, lg_dim_pow(lg_dim_base(LG_DIM_LENGTH), 3, 2)));
    /* A message names the offending term. */
    CHECK(expr_msg(ctx, ADD(L, tau), &d, NULL, msg, sizeof msg) == -1);
    lg_dimcheck_ctx_free(ctx);
    fx_free(f);
}

/* ---- models as text, through the parser -------------------------------------- */

typedef struct parsed {
    lg_diags diags;
    lg_model *m;
    lg_eom *e;
    lg_dimcheck d;
    char *report;
} parsed;

/* Parses, derives, runs and reports; false (with the diagnostics printed)
 * when any step fails. */
static bool parse_and_check(parsed *p, const char *text)
{
    memset(p, 0, sizeof *p);
    size_t len = strlen(text);
    lg_diags_init(&p->diags, "m.lgr", text, len);
    lg_err err = LG_ERR_INIT;
    if (lg_model_parse("m.lgr", text, len, &p->diags, &p->m) != 0) {
        lg_diags_print(&p->diags, stderr);
        return false;
    }
    if (lg_eom_derive(p->m, &p->e, &err) != 0 || lg_dimcheck_run(p->m, p->e, &p->d, NULL) != 0)
        return false;
    lg_strbuf b;
    lg_strbuf_init(&b);
    lg_status rc = lg_dimcheck_write(p->m, &p->d, &b, NULL);
    p->report = strdup(lg_strbuf_cstr(&b));
    lg_strbuf_free(&b);
    return rc == 0 && p->report != NULL;
}

static void parsed_free(parsed *p)
{
    free(p->report);
    lg_dimcheck_free(&p->d);
    lg_eom_free(p->e);
    lg_model_free(p->m);
    lg_diags_clear(&p->diags);
}

#define EXAMPLE2_HEAD                       \
    "param EI = 2.0e4 [N*m^2]\n"            \
    "param l  = 1.2   [m]\n"                \
    "param m  = 3.0   [kg]\n"               \
    "param I  = 0.02  [kg*m^2]\n"           \
    "let K11 = 12*EI/l^3\n"                 \
    "let K12 = -6*EI/l^2\n"                 \
    "let K22 = 4*EI/l\n"                    \
    "coord q1 [m], q2 [rad]\n"              \
    "kinetic   1/2*m*q1'^2 + 1/2*I*q2'^2\n" \
    "potential 1/2*K11*q1^2 + K12*q1*q2 + 1/2*K22*q2^2\n"

/* The contract's text: the force 10*sin(30*t) is written without units, so
 * it is not checked (and not called inconsistent); the rest is. */
TEST(contract_example2_text)
{
    parsed p;
    CHECK(parse_and_check(&p, EXAMPLE2_HEAD "force q1: 10*sin(30*t)\n"));
    CHECK(p.d.problems == 0);
    CHECK(p.d.T.verdict == LG_DIMCHECK_OK && p.d.V.verdict == LG_DIMCHECK_OK);
    CHECK(p.d.Q[0].verdict == LG_DIMCHECK_UNKNOWN && p.d.Q[0].no_units);
    CHECK(p.d.Q[1].verdict == LG_DIMCHECK_ABSENT);
    CHECK(contains(p.report, "  Q[q1]*q1: not checked (Q[q1] is written without units)\n"));
    CHECK(contains(p.report, "  verdict: partly checked (written without units: Q[q1])\n"));
    parsed_free(&p);
}

/* With units on the force, it is checked, strictly: sin(30*t) inside an
 * expression that has units is the sine of a time. */
TEST(example2_text_with_force_units)
{
    parsed p;
    CHECK(parse_and_check(&p, EXAMPLE2_HEAD
                          "param F0 = 10 [N], w = 30 [rad/s]\n"
                          "force q1: F0*sin(w*t)\nforce q2: 0.1*F0*l*cos(w*t)\n"));
    CHECK(p.d.problems == 0 && p.d.unchecked == 0);
    CHECK(contains(p.report, "  verdict: consistent\n"));
    parsed_free(&p);

    CHECK(parse_and_check(&p, EXAMPLE2_HEAD "param F0 = 10 [N]\nforce q1: F0*sin(30*t)\n"));
    CHECK(p.d.problems == 1 && p.d.nlist == 1 && p.d.list[0].kind == LG_DIMCHECK_FN_ARG);
    CHECK(
        contains(p.report, "problem: Q[q1]: sin(30*t): the argument of sin has dimension s"));
    parsed_free(&p);

    /* A moment on the angle written as a force: N*rad is not J. */
    CHECK(parse_and_check(&p, EXAMPLE2_HEAD "param F0 = 10 [N]\nforce q2: F0\n"));
    CHECK(p.d.problems == 1 && p.d.Q[1].verdict == LG_DIMCHECK_MISMATCH);
    CHECK(contains(p.report, "  Q[q2]*q2: mismatch: N is not energy (Q[q2]: N)\n"));
    parsed_free(&p);
}

/* `x + 1` with x in m: a number added to a length. */
TEST(number_added_to_a_length)
{
    parsed p;
    CHECK(parse_and_check(&p,
                          "param m = 1 [kg], k = 2 [N/m]\ncoord x [m]\nkinetic 1/2*m*x'^2\n"
                          "potential 1/2*k*(x + 1)^2\n"));
    CHECK(p.d.problems == 1 && p.d.nlist == 1 && p.d.list[0].kind == LG_DIMCHECK_SUM);
    CHECK(contains(p.report, "problem: V: terms of unlike dimension in a sum: "));
    CHECK(p.d.V.verdict == LG_DIMCHECK_INCONSISTENT);
    parsed_free(&p);
}

/* Every allocation failure becomes -1, never a crash or a leak (ASan). */
TEST(out_of_memory_is_clean)
{
    int failures = 0, successes = 0;
    for (long n = 0; n < 400 && successes == 0; n++) {
        fixture fs, *f = &fs;
        ex2 x;
        example2(f, &x, true, true, false);
        if (derive(f) != 0) {
            fx_free(f);
            break;
        }
        lg_strbuf b;
        lg_strbuf_init(&b);
        lg_alloc_fail_after(n);
        lg_status rc = lg_dimcheck_report(&f->m, f->e, &b, NULL);
        lg_alloc_fail_after(-1);
        if (rc == 0) {
            successes++;
            CHECK(contains(lg_strbuf_cstr(&b), "verdict: inconsistent (1 problem)"));
        } else {
            failures++;
        }
        lg_strbuf_free(&b);
        fx_free(f);
    }
    CHECK(failures > 20); /* the analysis allocates more than that: each point failed */
    CHECK(successes == 1);
}

int main(void)
{
    RUN(example2_is_consistent);
    RUN(wrong_stiffness_makes_V_inconsistent);
    RUN(force_on_an_angle_in_newton_is_reported);
    RUN(no_units_says_so);
    RUN(sin_of_a_length_is_reported);
    RUN(coordinate_units_are_inferred);
    RUN(inference_follows_a_chain);
    RUN(inferred_unit_exposes_a_wrong_potential);
    RUN(double_pendulum_is_consistent);
    RUN(point_of_mixed_dimension_is_reported);
    RUN(dissipation_times_time_is_energy);
    RUN(load_at_a_point);
    RUN(params_defined_by_params);
    RUN(partial_check_names_the_missing_param);
    RUN(expression_rules);
    RUN(contract_example2_text);
    RUN(example2_text_with_force_units);
    RUN(number_added_to_a_length);
    RUN(out_of_memory_is_clean);
    return harness_summary();
}
