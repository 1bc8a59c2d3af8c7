/* test_eom.c - Lagrange's equations against closed forms, the particle
 * road against the Hessian road, and the linearization against central
 * finite differences of the nonlinear equations. */
#include "../harness.h"
#include "api/api.h"
#include "mech/linear.h"

#include <stdlib.h>
#include <string.h>

static lg_system *load(const char *text)
{
    lg_system *s = NULL;
    char *err = NULL;
    lg_status st = lg_system_load("<test>", text, strlen(text), &s, &err);
    if (st != LG_OK) fprintf(stderr, "load failed: %s\n", err ? err : "?");
    lg_string_free(err);
    if (s && lg_system_derive(s, NULL) != LG_OK) {
        lg_system_free(s);
        return NULL;
    }
    return s;
}

static void eval(lg_system *s, const double *q, const double *v, double t, double *M,
                 double *f)
{
    lg_state st = {q, v, t};
    CHECK(lg_system_eval(s, st, M, f, NULL) == LG_OK);
}

static const char *double_pendulum = "param m1 = 1.3, m2 = 0.7, l1 = 1.1, l2 = 0.6, g = 9.81\n"
                                     "coord th1 [rad], th2 [rad]\n"
                                     "point p1 = (l1*sin(th1), -l1*cos(th1))\n"
                                     "point p2 = p1 + (l2*sin(th2), -l2*cos(th2))\n"
                                     "mass m1 at p1\nmass m2 at p2\ngravity (0, -g)\n";

/* The textbook equations of the double pendulum (absolute angles). */
TEST(double_pendulum_closed_form)
{
    lg_system *s = load(double_pendulum);
    CHECK(s != NULL);
    if (!s) return;
    const double m1 = 1.3, m2 = 0.7, l1 = 1.1, l2 = 0.6, g = 9.81;
    const double states[3][4] = {
        {0.3, -0.2, 0.5, 1.1}, {2.0, 1.0, -0.7, 0.4}, {-1.2, 0.9, 2.2, -1.5}};
    for (int i = 0; i < 3; i++) {
        double q[2] = {states[i][0], states[i][1]}, v[2] = {states[i][2], states[i][3]};
        double M[4], f[2], d = q[0] - q[1];
        eval(s, q, v, 0, M, f);
        CHECK_REL(M[0], (m1 + m2) * l1 * l1, 1e-14);
        CHECK_REL(M[1], m2 * l1 * l2 * cos(d), 1e-13);
        CHECK_REL(M[2], M[1], 0);
        CHECK_REL(M[3], m2 * l2 * l2, 1e-14);
        double f1 = -m2 * l1 * l2 * v[1] * v[1] * sin(d) - (m1 + m2) * g * l1 * sin(q[0]);
        double f2 = m2 * l1 * l2 * v[0] * v[0] * sin(d) - m2 * g * l2 * sin(q[1]);
        CHECK_NEAR(f[0], f1, 1e-12 * (fabs(f1) + 1));
        CHECK_NEAR(f[1], f2, 1e-12 * (fabs(f2) + 1));
    }
    lg_system_free(s);
}

/* The same pendulum written with a kinetic line goes through the Hessian
 * formula; both roads must give the same equations. */
TEST(particles_agree_with_hessian)
{
    const char *by_lines =
        "param m1 = 1.3, m2 = 0.7, l1 = 1.1, l2 = 0.6, g = 9.81\n"
        "coord th1 [rad], th2 [rad]\n"
        "let x1 = l1*sin(th1)\nlet y1 = -l1*cos(th1)\n"
        "let x2 = x1 + l2*sin(th2)\nlet y2 = y1 - l2*cos(th2)\n"
        "kinetic 1/2*m1*(der(x1)^2 + der(y1)^2) + 1/2*m2*(der(x2)^2 + der(y2)^2)\n"
        "potential m1*g*y1 + m2*g*y2\n";
    lg_system *a = load(double_pendulum), *b = load(by_lines);
    CHECK(a && b);
    if (!a || !b) return;
    double q[2] = {0.7, -1.9}, v[2] = {1.3, 0.2}, Ma[4], fa[2], Mb[4], fb[2];
    eval(a, q, v, 0, Ma, fa);
    eval(b, q, v, 0, Mb, fb);
    for (int i = 0; i < 4; i++) CHECK_NEAR(Ma[i], Mb[i], 1e-13);
    for (int i = 0; i < 2; i++) CHECK_NEAR(fa[i], fb[i], 1e-12);
    lg_system_free(a);
    lg_system_free(b);
}

static const char *hoop = "param m = 0.2, R = 0.5, W = 7, g = 9.81\n"
                          "coord th [rad]\n"
                          "point p = (R*sin(th)*cos(W*t), R*sin(th)*sin(W*t), -R*cos(th))\n"
                          "mass m at p\ngravity (0, 0, -g)\n";

/* A transformation that depends on t, whose equations do not. */
TEST(spinning_hoop_loses_t)
{
    lg_system *s = load(hoop);
    CHECK(s != NULL);
    if (!s) return;
    const lg_arena *ar = s->model->ar;
    CHECK(!(lg_ex_flags(ar, s->eom->M[0]) & LG_DEP_TIME));
    CHECK(!(lg_ex_flags(ar, s->eom->f[0]) & LG_DEP_TIME));
    double q = 0.8, v = -0.3, M, f;
    eval(s, &q, &v, 1.234, &M, &f);
    CHECK_REL(M, 0.2 * 0.25, 1e-14);
    double want = 0.2 * 0.25 * 49 * sin(q) * cos(q) - 0.2 * 9.81 * 0.5 * sin(q);
    CHECK_NEAR(f, want, 1e-13);
    lg_system_free(s);
}

/* Dissipation, force lines and loads at points. */
TEST(dissipation_forces_and_loads)
{
    const char *text = "param m = 2, c = 0.3, k = 5, F = 1.5, l = 0.8\n"
                       "coord x [m], th [rad]\n"
                       "kinetic 1/2*m*x'^2 + 1/2*m*l^2*th'^2\n"
                       "potential 1/2*k*x^2\n"
                       "dissipation 1/2*c*x'^2 + 1/2*c*th'^2\n"
                       "force x: 3*cos(t)\n"
                       "point tip = (l*sin(th), -l*cos(th))\n"
                       "load (F, 0) at tip\n";
    lg_system *s = load(text);
    CHECK(s != NULL);
    if (!s) return;
    double q[2] = {0.4, 0.6}, v[2] = {-1.0, 2.0}, M[4], f[2];
    eval(s, q, v, 0.5, M, f);
    CHECK_NEAR(f[0], -5 * 0.4 - 0.3 * -1.0 + 3 * cos(0.5), 1e-14);
    CHECK_NEAR(f[1], -0.3 * 2.0 + 1.5 * 0.8 * cos(0.6), 1e-14);
    CHECK(!s->eom->conservative);
    lg_system_free(s);
}

/* K = -df/dq and C = -df/dq' against central differences of f. */
TEST(linearization_vs_finite_differences)
{
    const char *text =
        "param m1 = 1.3, m2 = 0.7, l1 = 1.1, l2 = 0.6, g = 9.81, c = 0.2, k = 3\n"
        "coord th1 [rad], th2 [rad]\n"
        "point p1 = (l1*sin(th1), -l1*cos(th1))\n"
        "point p2 = p1 + (l2*sin(th2), -l2*cos(th2))\n"
        "mass m1 at p1\nmass m2 at p2\ngravity (0, -g)\n"
        "potential 1/2*k*(th2 - th1 - 0.3)^2\n"
        "dissipation 1/2*c*(th2' - th1')^2\n";
    lg_system *s = load(text);
    CHECK(s != NULL);
    if (!s) return;
    lg_linear lin;
    lg_err msg = LG_ERR_INIT;
    lg_linear_opts o = lg_linear_default_opts();
    CHECK(lg_linear_about(s->model, s->eom, &o, &lin, &msg) == 0);
    double M[4], f0[2], fp[2], fm[2], h = 1e-6;
    eval(s, lin.q0, NULL, 0, M, f0);
    CHECK_NEAR(f0[0], 0, 1e-10);
    CHECK_NEAR(f0[1], 0, 1e-10);
    CHECK(fabs(lin.q0[1] - lin.q0[0]) > 0.01); /* a non-trivial equilibrium */
    for (int k = 0; k < 2; k++) {
        double qp[2] = {lin.q0[0], lin.q0[1]}, qm[2] = {lin.q0[0], lin.q0[1]};
        qp[k] += h;
        qm[k] -= h;
        eval(s, qp, NULL, 0, M, fp);
        eval(s, qm, NULL, 0, M, fm);
        for (int j = 0; j < 2; j++)
            CHECK_NEAR(lin.K[j * 2 + k], -(fp[j] - fm[j]) / (2 * h), 1e-6);
        double vp[2] = {0, 0}, vm[2] = {0, 0};
        vp[k] = h;
        vm[k] = -h;
        eval(s, lin.q0, vp, 0, M, fp);
        eval(s, lin.q0, vm, 0, M, fm);
        for (int j = 0; j < 2; j++)
            CHECK_NEAR(lin.C[j * 2 + k], -(fp[j] - fm[j]) / (2 * h), 1e-8);
    }
    CHECK_NEAR(lin.C[0], 0.2, 1e-15);
    CHECK_NEAR(lin.C[1], -0.2, 1e-15);
    lg_linear_free(&lin);
    lg_system_free(s);
}

/* A constant force with no stiffness has no equilibrium: a clear error. */
TEST(no_equilibrium)
{
    lg_system *s = load("param m = 1\ncoord x [m]\nkinetic 1/2*m*x'^2\nforce x: 2\n");
    CHECK(s != NULL);
    if (!s) return;
    lg_linear lin;
    lg_err msg = LG_ERR_INIT;
    lg_linear_opts o = lg_linear_default_opts();
    CHECK(lg_linear_about(s->model, s->eom, &o, &lin, &msg) != 0);
    CHECK(strstr(msg.msg, "no static equilibrium") != NULL);
    lg_system_free(s);
}

int main(void)
{
    RUN(double_pendulum_closed_form);
    RUN(particles_agree_with_hessian);
    RUN(spinning_hoop_loses_t);
    RUN(dissipation_forces_and_loads);
    RUN(linearization_vs_finite_differences);
    RUN(no_equilibrium);
    return harness_summary();
}
