/* test_ode.c - the integrators against closed forms.
 *
 * Every check compares with an analytic solution (or an exactly known
 * discrete solution for Newmark) with a stated tolerance; measured figures
 * are printed as "info:" lines so a regression in accuracy is visible even
 * while it still passes.
 */
#include "../harness.h"
#include "num/ode.h"

#include <stdlib.h>

#define PI 3.14159265358979323846

static void info(const char *what, double value) { printf("info: %-58s %.3g\n", what, value); }

/* ---- output trackers ---- */

#define MAX_ROWS 4096

/* Collects grid times and the max error of component 0 against exact(t). */
typedef struct tracker {
    double (*exact)(double t, const void *p);
    const void *p;
    double max_err;
    long rows;
    double times[MAX_ROWS];
    double y0[MAX_ROWS];
    int stop_at; /* return non-zero on this call (1-based); 0 never */
} tracker;

static int track(double t, const double *y, void *user)
{
    tracker *tr = user;
    if (tr->rows < MAX_ROWS) {
        tr->times[tr->rows] = t;
        tr->y0[tr->rows] = y[0];
    }
    tr->rows++;
    if (tr->exact) {
        double e = fabs(y[0] - tr->exact(t, tr->p));
        if (!(e <= tr->max_err)) /* NaN sticks */
            tr->max_err = e;
    }
    return tr->stop_at > 0 && tr->rows == tr->stop_at;
}

static tracker *tracker_new(double (*exact)(double, const void *), const void *p)
{
    tracker *tr = calloc(1, sizeof *tr);
    if (tr) {
        tr->exact = exact;
        tr->p = p;
    }
    return tr;
}

static lg_ode_options opts(lg_ode_method m, double rtol, double atol)
{
    lg_ode_options o = lg_ode_default_options();
    o.method = m;
    o.rtol = rtol;
    o.atol = atol;
    return o;
}

/* ---- oscillators: y = (x, x') ---- */

typedef struct oscillator {
    double m, c, k; /* m x'' + c x' + k x = P0 sin(w t) */
    double p0, w;
} oscillator;

static int oscillator_rhs(double t, const double *y, double *dy, void *user, char *msg,
                          size_t cap)
{
    const oscillator *o = user;
    (void)msg, (void)cap;
    dy[0] = y[1];
    dy[1] = (o->p0 * sin(o->w * t) - o->c * y[1] - o->k * y[0]) / o->m;
    return 0;
}

/* Undamped, from rest: x = P0/(K - m w^2) (sin w t - (w/omega) sin omega t). */
static double forced_exact(double t, const void *p)
{
    const oscillator *o = p;
    double omega = sqrt(o->k / o->m);
    double amp = o->p0 / (o->k - o->m * o->w * o->w);
    return amp * (sin(o->w * t) - o->w / omega * sin(omega * t));
}

/* Unforced, underdamped, x(0) = 0.1, x'(0) = 0. */
static double decay_exact(double t, const void *p)
{
    const oscillator *o = p;
    double omega = sqrt(o->k / o->m), zeta = o->c / (2.0 * sqrt(o->k * o->m));
    double wd = omega * sqrt(1.0 - zeta * zeta), x0 = 0.1;
    return exp(-zeta * omega * t) * (x0 * cos(wd * t) + zeta * omega * x0 / wd * sin(wd * t));
}

static const oscillator forced = {2.0, 0.0, 50.0, 1.5, 3.0}; /* omega = 5 */
static const oscillator damped = {1.0, 0.4, 25.0, 0.0, 0.0}; /* zeta = 0.04 */

static double forced_error(lg_ode_method m, double rtol, double atol, lg_ode_report *rep)
{
    lg_ode_system sys = {2, oscillator_rhs, NULL, (void *)&forced};
    lg_ode_options o = opts(m, rtol, atol);
    double y0[2] = {0.0, 0.0};
    tracker *tr = tracker_new(forced_exact, &forced);
    if (!tr) return INFINITY;
    lg_ode_solve(&sys, y0, 0.0, 10.0, 0.05, &o, track, tr, rep);
    double e = tr->rows == 201 ? tr->max_err : INFINITY;
    free(tr);
    return e;
}

TEST(forced_oscillator_erk)
{
    lg_ode_report rep;
    double amp = forced.p0 / (forced.k - forced.m * forced.w * forced.w);
    double e = forced_error(LG_ODE_ERK, 1e-10, 1e-12, &rep);
    CHECK(rep.status == LG_ODE_OK);
    info("forced oscillator, ERK rtol 1e-10: max error / amplitude", e / amp);
    info("forced oscillator, ERK rtol 1e-10: steps", (double)rep.steps);
    info("forced oscillator, ERK rtol 1e-10: rhs evals", (double)rep.rhs_evals);
    CHECK(e < 1e-7 * amp);
    /* Dormand-Prince is first-same-as-last: 6 new evaluations per step,
     * plus those of rejected steps. */
    CHECK(rep.rhs_evals >= 6 * rep.steps && rep.rhs_evals < 8 * rep.steps);
    /* The default tolerances give a proportionally larger error. */
    e = forced_error(LG_ODE_ERK, LG_ODE_DEFAULT_RTOL, LG_ODE_DEFAULT_ATOL, &rep);
    info("forced oscillator, ERK defaults: max error / amplitude", e / amp);
    CHECK(rep.status == LG_ODE_OK);
    CHECK(e < 2e-7 * amp);
}

TEST(forced_oscillator_bdf)
{
    lg_ode_report rep;
    double amp = forced.p0 / (forced.k - forced.m * forced.w * forced.w);
    double e = forced_error(LG_ODE_BDF, 1e-10, 1e-12, &rep);
    CHECK(rep.status == LG_ODE_OK);
    info("forced oscillator, BDF rtol 1e-10: max error / amplitude", e / amp);
    info("forced oscillator, BDF rtol 1e-10: steps", (double)rep.steps);
    CHECK(e < 5e-7 * amp);
}

static double decay_error(lg_ode_method m, double rtol, double atol, lg_ode_report *rep)
{
    lg_ode_system sys = {2, oscillator_rhs, NULL, (void *)&damped};
    lg_ode_options o = opts(m, rtol, atol);
    double y0[2] = {0.1, 0.0};
    tracker *tr = tracker_new(decay_exact, &damped);
    if (!tr) return INFINITY;
    lg_ode_solve(&sys, y0, 0.0, 20.0, 0.01, &o, track, tr, rep);
    double e = tr->rows == 2001 ? tr->max_err : INFINITY;
    free(tr);
    return e;
}

TEST(damped_free_decay)
{
    lg_ode_report rep;
    double e = decay_error(LG_ODE_ERK, 1e-10, 1e-12, &rep);
    CHECK(rep.status == LG_ODE_OK);
    info("damped decay, ERK rtol 1e-10: max error / x0", e / 0.1);
    CHECK(e < 1e-8 * 0.1);
    e = decay_error(LG_ODE_BDF, 1e-10, 1e-12, &rep);
    CHECK(rep.status == LG_ODE_OK);
    info("damped decay, BDF rtol 1e-10: max error / x0", e / 0.1);
    CHECK(e < 1e-7 * 0.1);
}

/* ---- pendulum: theta'' = -(g/l) sin theta ---- */

static int pendulum_rhs(double t, const double *y, double *dy, void *user, char *msg,
                        size_t cap)
{
    (void)t, (void)user, (void)msg, (void)cap;
    dy[0] = y[1];
    dy[1] = -9.81 * sin(y[0]);
    return 0;
}

typedef struct energy_track {
    double e0, max_drift;
    long rows;
} energy_track;

static int pendulum_energy(double t, const double *y, void *user)
{
    energy_track *et = user;
    double e = 0.5 * y[1] * y[1] - 9.81 * cos(y[0]);
    (void)t;
    if (et->rows++ == 0) et->e0 = e;
    double drift = fabs(e - et->e0) / fabs(et->e0);
    if (!(drift <= et->max_drift)) et->max_drift = drift;
    return 0;
}

TEST(pendulum_energy_conservation)
{
    lg_ode_system sys = {2, pendulum_rhs, NULL, NULL};
    lg_ode_options o = opts(LG_ODE_ERK, 1e-11, 1e-13);
    double y0[2] = {1.0, 0.0};
    energy_track et = {0.0, 0.0, 0};
    lg_ode_report rep;
    CHECK(lg_ode_solve(&sys, y0, 0.0, 20.0, 0.02, &o, pendulum_energy, &et, &rep) ==
          LG_ODE_OK);
    CHECK(et.rows == 1001);
    info("pendulum 20 s, ERK rtol 1e-11: max relative energy drift", et.max_drift);
    CHECK(et.max_drift < 1e-9);
}

/* ---- stiff linear: eigenvalues -1 and -1e6 ----
 * A = V diag(-1, -1e6) V^-1 with V = [[1, 1], [1, -1]], y0 = (1, 0):
 * y = 0.5 e^-t (1, 1) + 0.5 e^(-1e6 t) (1, -1). */

#define FAST 1e6

typedef struct stiff {
    long jac_calls;
} stiff;

static int stiff_rhs(double t, const double *y, double *dy, void *user, char *msg, size_t cap)
{
    double a = -(1.0 + FAST) / 2.0, b = (FAST - 1.0) / 2.0;
    (void)t, (void)user, (void)msg, (void)cap;
    dy[0] = a * y[0] + b * y[1];
    dy[1] = b * y[0] + a * y[1];
    return 0;
}

static int stiff_jac(double t, const double *y, const double *fy, double *jac, void *user,
                     char *msg, size_t cap)
{
    stiff *s = user;
    double a = -(1.0 + FAST) / 2.0, b = (FAST - 1.0) / 2.0;
    (void)t, (void)y, (void)fy, (void)msg, (void)cap;
    s->jac_calls++;
    jac[0] = a, jac[1] = b;
    jac[2] = b, jac[3] = a;
    return 0;
}

static double stiff_exact(double t, const void *p)
{
    (void)p;
    return 0.5 * exp(-t) + 0.5 * exp(-FAST * t);
}

static double stiff_error(lg_ode_method m, lg_ode_jac_fn jac, stiff *s, lg_ode_report *rep)
{
    lg_ode_system sys = {2, stiff_rhs, jac, s};
    lg_ode_options o = opts(m, 1e-8, 1e-10);
    double y0[2] = {1.0, 0.0};
    tracker *tr = tracker_new(stiff_exact, NULL);
    if (!tr) return INFINITY;
    lg_ode_solve(&sys, y0, 0.0, 1.0, 0.1, &o, track, tr, rep);
    double e = tr->rows == 11 ? tr->max_err : INFINITY;
    free(tr);
    return e;
}

TEST(stiff_bdf_vs_erk)
{
    stiff s = {0};
    lg_ode_report dq, an, erk;
    double e_dq = stiff_error(LG_ODE_BDF, NULL, &s, &dq);
    CHECK(dq.status == LG_ODE_OK);
    CHECK(s.jac_calls == 0);
    double e_an = stiff_error(LG_ODE_BDF, stiff_jac, &s, &an);
    CHECK(an.status == LG_ODE_OK);
    CHECK(s.jac_calls > 0);
    double e_erk = stiff_error(LG_ODE_ERK, NULL, &s, &erk);
    CHECK(erk.status == LG_ODE_OK);
    info("stiff, BDF difference-quotient Jacobian: max error", e_dq);
    info("stiff, BDF analytic Jacobian: max error", e_an);
    info("stiff, ERK: max error", e_erk);
    info("stiff, BDF (DQ) steps", (double)dq.steps);
    info("stiff, BDF (DQ) rhs evals", (double)dq.rhs_evals);
    info("stiff, BDF (analytic) steps", (double)an.steps);
    info("stiff, BDF (analytic) rhs evals", (double)an.rhs_evals);
    info("stiff, BDF (analytic) Jacobian calls", (double)s.jac_calls);
    info("stiff, ERK steps", (double)erk.steps);
    CHECK(e_dq < 2e-7);
    CHECK(e_an < 2e-7);
    CHECK(e_erk < 2e-7);
    /* The explicit method is held at h ~ 3.3/1e6 by stability. */
    CHECK(dq.steps * 100 < erk.steps);
    CHECK(an.steps * 100 < erk.steps);
}

/* Non-symmetric: u' = 1e6 (w - u), w' = -w, u(0) = 0, w(0) = 1, so
 * u = 1e6/(1e6 - 1) (e^-t - e^-1e6 t).  A Jacobian read with the wrong
 * storage order would be the transpose, far from the true one, and
 * Newton would need many more steps or fail. */
static int lower_rhs(double t, const double *y, double *dy, void *user, char *msg, size_t cap)
{
    (void)t, (void)user, (void)msg, (void)cap;
    dy[0] = FAST * (y[1] - y[0]);
    dy[1] = -y[1];
    return 0;
}

static int lower_jac(double t, const double *y, const double *fy, double *jac, void *user,
                     char *msg, size_t cap)
{
    stiff *s = user;
    (void)t, (void)y, (void)fy, (void)msg, (void)cap;
    s->jac_calls++;
    jac[0 * 2 + 0] = -FAST, jac[0 * 2 + 1] = FAST; /* row-major: row 0 */
    jac[1 * 2 + 0] = 0.0, jac[1 * 2 + 1] = -1.0;
    return 0;
}

static double lower_exact(double t, const void *p)
{
    (void)p;
    return FAST / (FAST - 1.0) * (exp(-t) - exp(-FAST * t));
}

TEST(jacobian_is_row_major)
{
    stiff s = {0};
    lg_ode_report dq, an;
    double y0[2] = {0.0, 1.0};
    lg_ode_options o = opts(LG_ODE_BDF, 1e-8, 1e-10);
    tracker *t1 = tracker_new(lower_exact, NULL), *t2 = tracker_new(lower_exact, NULL);
    if (!t1 || !t2) {
        free(t1), free(t2);
        CHECK(0);
        return;
    }
    lg_ode_system sys_dq = {2, lower_rhs, NULL, &s}, sys_an = {2, lower_rhs, lower_jac, &s};
    CHECK(lg_ode_solve(&sys_dq, y0, 0.0, 1.0, 0.1, &o, track, t1, &dq) == LG_ODE_OK);
    CHECK(lg_ode_solve(&sys_an, y0, 0.0, 1.0, 0.1, &o, track, t2, &an) == LG_ODE_OK);
    info("non-symmetric stiff, BDF (DQ): steps", (double)dq.steps);
    info("non-symmetric stiff, BDF (analytic): steps", (double)an.steps);
    info("non-symmetric stiff, BDF (analytic): max error", t2->max_err);
    CHECK(s.jac_calls > 0);
    CHECK(t1->max_err < 2e-7);
    CHECK(t2->max_err < 2e-7);
    /* The same Newton matrix up to difference-quotient error. */
    CHECK(labs(an.steps - dq.steps) * 10 <= dq.steps);
    free(t1);
    free(t2);
}

static int failing_jac(double t, const double *y, const double *fy, double *jac, void *user,
                       char *msg, size_t cap)
{
    (void)y, (void)fy, (void)jac, (void)user;
    snprintf(msg, cap, "d/dq of the mass matrix undefined at t = %g", t);
    return -1;
}

TEST(jacobian_failure_stops)
{
    lg_ode_system sys = {2, lower_rhs, failing_jac, NULL};
    lg_ode_options o = opts(LG_ODE_BDF, 1e-8, 1e-10);
    double y0[2] = {0.0, 1.0};
    lg_ode_report rep;
    lg_ode_status s = lg_ode_solve(&sys, y0, 0.0, 1.0, 0.1, &o, NULL, NULL, &rep);
    printf("info: Jacobian < 0: %s: %s\n", lg_ode_status_name(s), rep.message);
    CHECK(s == LG_ODE_JAC_FAILED);
    CHECK(strstr(rep.message, "mass matrix undefined") != NULL);
    CHECK(strstr(rep.message, "at t = 0:") == rep.message);
}

/* ---- output grid ---- */

static int constant_rate(double t, const double *y, double *dy, void *user, char *msg,
                         size_t cap)
{
    (void)t, (void)y, (void)user, (void)msg, (void)cap;
    dy[0] = 1.0;
    return 0;
}

static double identity(double t, const void *p)
{
    (void)p;
    return t;
}

TEST(output_grid)
{
    /* dt does not divide the span: 0.5, 0.8, 1.1, 1.4, 1.7, 1.75 */
    double t0 = 0.5, t_end = 1.75, dt = 0.3;
    long count = lg_ode_grid_count(t0, t_end, dt);
    CHECK(count == (long)ceil((t_end - t0) / dt) + 1);
    CHECK(count == 6);
    lg_ode_system sys = {1, constant_rate, NULL, NULL};
    double y0[1] = {0.5};
    for (int m = 0; m < 2; m++) {
        lg_ode_options o = opts(m ? LG_ODE_BDF : LG_ODE_ERK, 1e-10, 1e-12);
        tracker *tr = tracker_new(identity, NULL);
        lg_ode_report rep;
        if (!tr) {
            CHECK(0);
            return;
        }
        CHECK(lg_ode_solve(&sys, y0, t0, t_end, dt, &o, track, tr, &rep) == LG_ODE_OK);
        CHECK(tr->rows == count);
        CHECK(rep.outputs == count);
        CHECK(tr->times[0] == t0);
        for (long k = 1; k < count - 1; k++) CHECK(tr->times[k] == t0 + (double)k * dt);
        CHECK(tr->times[count - 1] == t_end);
        CHECK(rep.t_reached == t_end);
        CHECK(tr->max_err < 1e-12);
        free(tr);
    }
    /* Rounding in the division must neither add a near-duplicate row nor
     * drop the last one. */
    CHECK(lg_ode_grid_count(0.0, 1.0, 0.1) == 11);
    CHECK(lg_ode_grid_count(0.0, 0.3, 0.1) == 4);
    CHECK(lg_ode_grid_count(0.0, 0.7, 0.1) == 8);
    CHECK(lg_ode_grid_count(0.0, 10.0, 0.01) == 1001);
    CHECK(lg_ode_grid_count(0.0, 1.0, 0.3) == 5);
    CHECK(lg_ode_grid_count(2.0, 2.0, 0.1) == 1);
    CHECK(lg_ode_grid_count(0.0, 1.0, 0.0) == 0);
    CHECK(lg_ode_grid_count(0.0, -1.0, 0.1) == 0);
    CHECK(lg_ode_grid_count(0.0, NAN, 0.1) == 0);
    CHECK(lg_ode_grid_time(0.0, 1.0, 0.1, 11, 3) == 3.0 * 0.1);
    CHECK(lg_ode_grid_time(0.0, 1.0, 0.1, 11, 10) == 1.0);
}

TEST(max_step_option)
{
    lg_ode_system sys = {1, constant_rate, NULL, NULL};
    double y0[1] = {0.0};
    for (int m = 0; m < 2; m++) {
        lg_ode_options o = opts(m ? LG_ODE_BDF : LG_ODE_ERK, 1e-8, 1e-10);
        lg_ode_report free_run, capped;
        CHECK(lg_ode_solve(&sys, y0, 0.0, 1.0, 0.5, &o, NULL, NULL, &free_run) == LG_ODE_OK);
        o.h_max = 0.01;
        CHECK(lg_ode_solve(&sys, y0, 0.0, 1.0, 0.5, &o, NULL, NULL, &capped) == LG_ODE_OK);
        CHECK(free_run.steps < 50); /* y' = 1 is integrated exactly */
        CHECK(capped.steps >= 100);
        CHECK(capped.h_last <= 0.01 * (1.0 + 1e-12));
    }
}

TEST(output_callback_stops)
{
    lg_ode_system sys = {1, constant_rate, NULL, NULL};
    double y0[1] = {0.0};
    tracker *tr = tracker_new(NULL, NULL);
    lg_ode_report rep;
    if (!tr) {
        CHECK(0);
        return;
    }
    tr->stop_at = 3;
    CHECK(lg_ode_solve(&sys, y0, 0.0, 1.0, 0.1, NULL, track, tr, &rep) ==
          LG_ODE_OUTPUT_STOPPED);
    CHECK(tr->rows == 3);
    CHECK(rep.outputs == 2);
    CHECK_NEAR(rep.t_reached, 0.2, 1e-15);
    free(tr);
}

/* ---- failures ---- */

static int blowup_rhs(double t, const double *y, double *dy, void *user, char *msg, size_t cap)
{
    (void)t, (void)user, (void)msg, (void)cap;
    dy[0] = y[0] * y[0];
    return 0;
}

/* The time written after "at t = " in the message. */
static double time_in_message(const char *msg)
{
    const char *p = strstr(msg, "at t = ");
    return p ? strtod(p + 7, NULL) : NAN;
}

TEST(blowup_is_reported)
{
    lg_ode_system sys = {1, blowup_rhs, NULL, NULL};
    double y0[1] = {1.0};
    for (int m = 0; m < 2; m++) {
        lg_ode_options o = opts(m ? LG_ODE_BDF : LG_ODE_ERK, 1e-8, 1e-10);
        lg_ode_report rep;
        tracker *tr = tracker_new(NULL, NULL);
        if (!tr) {
            CHECK(0);
            return;
        }
        lg_ode_status s = lg_ode_solve(&sys, y0, 0.0, 2.0, 0.1, &o, track, tr, &rep);
        printf("info: y' = y^2 (%s): %s: %s\n", m ? "BDF" : "ERK", lg_ode_status_name(s),
               rep.message);
        CHECK(s != LG_ODE_OK);
        CHECK(rep.status == s);
        CHECK_NEAR(rep.t_reached, 1.0, 1e-3);
        CHECK_NEAR(time_in_message(rep.message), rep.t_reached, 1e-9);
        CHECK(tr->rows == 10 || tr->rows == 11); /* t = 0 .. 0.9 (or 1.0-) */
        free(tr);
    }
}

typedef struct failing {
    double t_fail;
    long calls_failed;
    int budget;
} failing;

static int fatal_rhs(double t, const double *y, double *dy, void *user, char *msg, size_t cap)
{
    failing *f = user;
    if (t > f->t_fail) {
        snprintf(msg, cap, "mass matrix singular at t = %.4f", t);
        return -1;
    }
    dy[0] = -y[0];
    return 0;
}

TEST(rhs_fatal_error_stops)
{
    for (int m = 0; m < 2; m++) {
        failing f = {0.5, 0, 0};
        lg_ode_system sys = {1, fatal_rhs, NULL, &f};
        lg_ode_options o = opts(m ? LG_ODE_BDF : LG_ODE_ERK, 1e-8, 1e-10);
        double y0[1] = {1.0};
        lg_ode_report rep;
        tracker *tr = tracker_new(NULL, NULL);
        if (!tr) {
            CHECK(0);
            return;
        }
        lg_ode_status s = lg_ode_solve(&sys, y0, 0.0, 1.0, 0.1, &o, track, tr, &rep);
        printf("info: RHS < 0 (%s): %s: %s\n", m ? "BDF" : "ERK", lg_ode_status_name(s),
               rep.message);
        CHECK(s == LG_ODE_RHS_FAILED);
        CHECK(strstr(rep.message, "mass matrix singular at t = 0.5") != NULL);
        CHECK(rep.t_reached <= 0.5);
        CHECK(rep.t_reached > 0.3);
        CHECK(tr->rows >= 5 && tr->rows <= 6);
        CHECK(rep.outputs == tr->rows);
        free(tr);
    }
}

/* Fails recoverably `budget` times once t > t_fail, then works. */
static int flaky_rhs(double t, const double *y, double *dy, void *user, char *msg, size_t cap)
{
    failing *f = user;
    if (t > f->t_fail && f->budget > 0) {
        f->budget--;
        f->calls_failed++;
        snprintf(msg, cap, "outside the table");
        return 1;
    }
    dy[0] = -y[0];
    return 0;
}

static double decay(double t, const void *p)
{
    (void)p;
    return exp(-t);
}

TEST(rhs_recoverable_error_retries)
{
    for (int m = 0; m < 2; m++) {
        failing f = {0.3, 0, 3};
        lg_ode_system sys = {1, flaky_rhs, NULL, &f};
        lg_ode_options o = opts(m ? LG_ODE_BDF : LG_ODE_ERK, 1e-10, 1e-12);
        double y0[1] = {1.0};
        lg_ode_report rep;
        tracker *tr = tracker_new(decay, NULL);
        if (!tr) {
            CHECK(0);
            return;
        }
        lg_ode_status s = lg_ode_solve(&sys, y0, 0.0, 1.0, 0.1, &o, track, tr, &rep);
        printf("info: 3 recoverable failures (%s): %s, %ld steps, %ld rhs evals\n",
               m ? "BDF" : "ERK", rep.message, rep.steps, rep.rhs_evals);
        CHECK(s == LG_ODE_OK);
        CHECK(f.calls_failed == 3);
        CHECK(tr->rows == 11);
        CHECK(tr->max_err < 1e-8);
        free(tr);
    }
}

TEST(rhs_recoverable_forever_stops)
{
    for (int m = 0; m < 2; m++) {
        failing f = {0.3, 0, 1 << 30};
        lg_ode_system sys = {1, flaky_rhs, NULL, &f};
        lg_ode_options o = opts(m ? LG_ODE_BDF : LG_ODE_ERK, 1e-8, 1e-10);
        double y0[1] = {1.0};
        lg_ode_report rep;
        lg_ode_status s = lg_ode_solve(&sys, y0, 0.0, 1.0, 0.1, &o, NULL, NULL, &rep);
        printf("info: recoverable forever (%s): %s: %s\n", m ? "BDF" : "ERK",
               lg_ode_status_name(s), rep.message);
        CHECK(s == LG_ODE_RHS_REPEATED || s == LG_ODE_STEP_UNDERFLOW);
        CHECK(strstr(rep.message, "at t = 0.3") != NULL);
        CHECK_NEAR(rep.t_reached, 0.3, 1e-3);
    }
}

/* y0' = 1, y1' = sqrt(1 - t): the derivative is NaN past t = 1. */
static int nan_rhs(double t, const double *y, double *dy, void *user, char *msg, size_t cap)
{
    (void)y, (void)user, (void)msg, (void)cap;
    dy[0] = 1.0;
    dy[1] = sqrt(1.0 - t);
    return 0;
}

TEST(nonfinite_derivative_is_reported)
{
    for (int m = 0; m < 2; m++) {
        lg_ode_system sys = {2, nan_rhs, NULL, NULL};
        lg_ode_options o = opts(m ? LG_ODE_BDF : LG_ODE_ERK, 1e-8, 1e-10);
        double y0[2] = {0.0, 0.0};
        lg_ode_report rep;
        lg_ode_status s = lg_ode_solve(&sys, y0, 0.0, 2.0, 0.25, &o, NULL, NULL, &rep);
        printf("info: NaN derivative (%s): %s: %s\n", m ? "BDF" : "ERK", lg_ode_status_name(s),
               rep.message);
        CHECK(s == LG_ODE_NONFINITE);
        CHECK(strstr(rep.message, "component 1 is NaN") != NULL);
        CHECK_NEAR(rep.t_reached, 1.0, 1e-3);
        CHECK_NEAR(time_in_message(rep.message), rep.t_reached, 1e-9);
    }
}

TEST(bad_input)
{
    lg_ode_system sys = {1, constant_rate, NULL, NULL};
    lg_ode_system no_rhs = {1, NULL, NULL, NULL};
    double y0[1] = {0.0}, ynan[1] = {NAN};
    lg_ode_options o = lg_ode_default_options();
    lg_ode_report rep;
    CHECK(lg_ode_solve(&sys, y0, 0.0, 1.0, 0.0, NULL, NULL, NULL, &rep) == LG_ODE_BAD_INPUT);
    CHECK(strstr(rep.message, "dt > 0") != NULL);
    CHECK(lg_ode_solve(&no_rhs, y0, 0.0, 1.0, 0.1, NULL, NULL, NULL, &rep) ==
          LG_ODE_BAD_INPUT);
    CHECK(lg_ode_solve(&sys, ynan, 0.0, 1.0, 0.1, NULL, NULL, NULL, &rep) == LG_ODE_BAD_INPUT);
    CHECK(strstr(rep.message, "component 0 is NaN") != NULL);
    o.rtol = 0.0;
    CHECK(lg_ode_solve(&sys, y0, 0.0, 1.0, 0.1, &o, NULL, NULL, &rep) == LG_ODE_BAD_INPUT);
    o = lg_ode_default_options();
    o.max_steps = 0;
    CHECK(lg_ode_solve(&sys, y0, 0.0, 1.0, 0.1, &o, NULL, NULL, &rep) == LG_ODE_BAD_INPUT);
    CHECK(lg_ode_solve(&sys, y0, 0.0, 1.0, 0.1, NULL, NULL, NULL, NULL) == LG_ODE_BAD_INPUT);
}

TEST(too_much_work)
{
    /* The stiff system with the explicit method and a small step budget. */
    stiff s = {0};
    lg_ode_system sys = {2, stiff_rhs, NULL, &s};
    lg_ode_options o = opts(LG_ODE_ERK, 1e-8, 1e-10);
    double y0[2] = {1.0, 0.0};
    lg_ode_report rep;
    o.max_steps = 1000;
    lg_ode_status s1 = lg_ode_solve(&sys, y0, 0.0, 1.0, 0.1, &o, NULL, NULL, &rep);
    printf("info: max_steps 1000, ERK on the stiff system: %s\n", rep.message);
    CHECK(s1 == LG_ODE_TOO_MUCH_WORK);
    CHECK(strstr(rep.message, "try BDF") != NULL);
    CHECK(rep.t_reached > 0.0 && rep.t_reached < 0.1);
    CHECK_NEAR(time_in_message(rep.message), rep.t_reached, 1e-9);
}

TEST(status_names)
{
    CHECK_STR(lg_ode_status_name(LG_ODE_OK), "LG_ODE_OK");
    CHECK_STR(lg_ode_status_name(LG_ODE_NONFINITE), "LG_ODE_NONFINITE");
    CHECK_STR(lg_ode_status_name(LG_ODE_SOLVER_ERROR), "LG_ODE_SOLVER_ERROR");
    CHECK_STR(lg_ode_status_name(LG_ODE_STATUS_COUNT), "LG_ODE_?");
    CHECK(strstr(lg_ode_status_summary(LG_ODE_TOO_MUCH_WORK), "maximum number of steps") !=
          NULL);
}

/* ---- Newmark ----
 * M = diag(2, 1), K = [[6, -2], [-2, 4]]: det(K - lambda M) = 0 gives
 * lambda = 2, 5 with modes phi1 = (1, 1), phi2 = (1, -2) (M-orthogonal,
 * phi'M phi = 3 and 6). */

static const double nm_M[4] = {2.0, 0.0, 0.0, 1.0};
static const double nm_K[4] = {6.0, -2.0, -2.0, 4.0};
static const double nm_phi[2][2] = {{1.0, 1.0}, {1.0, -2.0}};
static const double nm_lambda[2] = {2.0, 5.0};
static const double nm_q0[2] = {0.1, -0.05}, nm_v0[2] = {0.0, 0.2};

typedef struct modal {
    double eta0[2], etad0[2]; /* modal initial values */
    double h;                 /* Newmark step, for the discrete solution */
    double max_err_exact, max_err_discrete, max_excess, max_drift, e0;
    long rows;
    double t_last;
} modal;

static void modal_init(modal *md)
{
    memset(md, 0, sizeof *md);
    for (int i = 0; i < 2; i++) {
        double norm = 0.0, mq = 0.0, mv = 0.0;
        for (int r = 0; r < 2; r++) {
            norm += nm_phi[i][r] * nm_M[r * 2 + r] * nm_phi[i][r];
            mq += nm_phi[i][r] * nm_M[r * 2 + r] * nm_q0[r];
            mv += nm_phi[i][r] * nm_M[r * 2 + r] * nm_v0[r];
        }
        md->eta0[i] = mq / norm;
        md->etad0[i] = mv / norm;
    }
}

/* q(t) with modal frequencies w_i: the exact solution with w_i = omega_i,
 * the exact Newmark (trapezoidal) solution with w_i = (2/h) atan(omega_i h/2)
 * (the amplitude of the sine term keeps the true omega_i). */
static void modal_q(const modal *md, double t, int discrete, double q[2])
{
    q[0] = q[1] = 0.0;
    for (int i = 0; i < 2; i++) {
        double om = sqrt(nm_lambda[i]);
        double w = discrete ? 2.0 / md->h * atan(om * md->h / 2.0) : om;
        double eta = md->eta0[i] * cos(w * t) + md->etad0[i] / om * sin(w * t);
        q[0] += nm_phi[i][0] * eta;
        q[1] += nm_phi[i][1] * eta;
    }
}

/* Bound on |q_newmark - q_exact|: phase lag (omega - w) t <= omega^3 h^2 t/12
 * (the atan series alternates), times each mode's amplitude. */
static double modal_bound(const modal *md, double t)
{
    double b = 0.0;
    for (int i = 0; i < 2; i++) {
        double om = sqrt(nm_lambda[i]);
        double amp = (fabs(md->eta0[i]) + fabs(md->etad0[i]) / om) * 2.0; /* |phi|_inf <= 2 */
        b += amp * om * om * om * md->h * md->h * t / 12.0;
    }
    return b;
}

static double nm_energy(const double *q, const double *v)
{
    double e = 0.0;
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++)
            e += 0.5 * v[i] * nm_M[i * 2 + j] * v[j] + 0.5 * q[i] * nm_K[i * 2 + j] * q[j];
    return e;
}

static int modal_track(double t, const double *q, const double *v, void *user)
{
    modal *md = user;
    double qe[2], qd[2];
    modal_q(md, t, 0, qe);
    modal_q(md, t, 1, qd);
    double e = nm_energy(q, v);
    if (md->rows++ == 0) md->e0 = e;
    for (int i = 0; i < 2; i++) {
        double err = fabs(q[i] - qe[i]), errd = fabs(q[i] - qd[i]);
        md->max_err_exact = fmax(md->max_err_exact, err);
        md->max_err_discrete = fmax(md->max_err_discrete, errd);
        md->max_excess = fmax(md->max_excess, err - modal_bound(md, t));
    }
    md->max_drift = fmax(md->max_drift, fabs(e - md->e0) / md->e0);
    md->t_last = t;
    return 0;
}

TEST(newmark_two_dof_modal)
{
    lg_ode_linear sys = {2, nm_M, NULL, nm_K, NULL, NULL};
    double t_min = 2.0 * PI / sqrt(nm_lambda[1]), t_max = 2.0 * PI / sqrt(nm_lambda[0]);
    double dt = t_min / 200.0, t_end = 10.0 * t_max;
    modal md;
    lg_ode_report rep;
    modal_init(&md);
    long count = lg_ode_grid_count(0.0, t_end, dt);
    md.h = t_end / (double)(count - 1);
    CHECK(lg_ode_newmark(&sys, nm_q0, nm_v0, 0.0, t_end, dt, modal_track, &md, &rep) ==
          LG_ODE_OK);
    CHECK(md.rows == count);
    CHECK(md.t_last == t_end);
    CHECK(rep.h_last <= dt);
    CHECK_NEAR(rep.h_last, md.h, 1e-15);
    info("Newmark 2-dof: steps", (double)rep.steps);
    info("Newmark 2-dof: max error vs exact solution", md.max_err_exact);
    info("Newmark 2-dof: phase-error bound at t_end", modal_bound(&md, t_end));
    info("Newmark 2-dof: max error vs exact discrete solution", md.max_err_discrete);
    info("Newmark 2-dof: max relative energy drift", md.max_drift);
    CHECK(md.max_excess <= 1e-12);                           /* within the dt-derived bound */
    CHECK(md.max_err_exact > 0.1 * modal_bound(&md, t_end)); /* the lag is real */
    CHECK(md.max_err_discrete < 1e-12);
    CHECK(md.max_drift < 1e-12);
}

/* Second order in h, with damping and forcing: the error of the forced,
 * damped SDOF falls 4x when h halves. Reference: the damped oscillator
 * m x'' + c x' + k x = P0 sin(w t) from rest, closed form. */
static const oscillator nm_osc = {2.0, 0.6, 50.0, 1.5, 3.0};

static double damped_forced_exact(double t)
{
    const oscillator *o = &nm_osc;
    double omega = sqrt(o->k / o->m), zeta = o->c / (2.0 * sqrt(o->k * o->m));
    double wd = omega * sqrt(1.0 - zeta * zeta);
    /* steady state X sin(wt - phi) */
    double re = o->k - o->m * o->w * o->w, im = o->c * o->w;
    double den = re * re + im * im;
    double a = o->p0 * re / den, b = -o->p0 * im / den; /* x_p = a sin + b cos */
    /* transient e^{-zeta omega t}(A cos wd t + B sin wd t) cancels x_p(0), x_p'(0) */
    double A = -b, B = (-(a * o->w) + zeta * omega * A) / wd;
    return a * sin(o->w * t) + b * cos(o->w * t) +
           exp(-zeta * omega * t) * (A * cos(wd * t) + B * sin(wd * t));
}

static int nm_force(double t, double *f, void *user, char *msg, size_t cap)
{
    (void)user, (void)msg, (void)cap;
    f[0] = nm_osc.p0 * sin(nm_osc.w * t);
    return 0;
}

typedef struct sdof_err {
    double max_err;
} sdof_err;

static int sdof_track(double t, const double *q, const double *v, void *user)
{
    sdof_err *se = user;
    (void)v;
    se->max_err = fmax(se->max_err, fabs(q[0] - damped_forced_exact(t)));
    return 0;
}

TEST(newmark_second_order_damped_forced)
{
    double M[1] = {nm_osc.m}, C[1] = {nm_osc.c}, K[1] = {nm_osc.k};
    lg_ode_linear sys = {1, M, C, K, nm_force, NULL};
    double q0[1] = {0.0}, v0[1] = {0.0};
    sdof_err e1 = {0.0}, e2 = {0.0};
    lg_ode_report rep;
    /* Check the closed form itself: x(0) = 0 and the ODE residual. */
    double hh = 1e-4, t = 0.7;
    double x = damped_forced_exact(t),
           xp = (damped_forced_exact(t + hh) - damped_forced_exact(t - hh)) / (2 * hh);
    double xpp =
        (damped_forced_exact(t + hh) - 2 * x + damped_forced_exact(t - hh)) / (hh * hh);
    CHECK_NEAR(damped_forced_exact(0.0), 0.0, 1e-15);
    CHECK_NEAR(nm_osc.m * xpp + nm_osc.c * xp + nm_osc.k * x, nm_osc.p0 * sin(nm_osc.w * t),
               1e-5);
    CHECK(lg_ode_newmark(&sys, q0, v0, 0.0, 5.0, 0.01, sdof_track, &e1, &rep) == LG_ODE_OK);
    CHECK(rep.steps == 500);
    CHECK(rep.rhs_evals == 501);
    CHECK(lg_ode_newmark(&sys, q0, v0, 0.0, 5.0, 0.005, sdof_track, &e2, &rep) == LG_ODE_OK);
    info("Newmark damped forced SDOF: max error h = 0.01", e1.max_err);
    info("Newmark damped forced SDOF: error ratio h/(h/2)", e1.max_err / e2.max_err);
    CHECK(e1.max_err / e2.max_err > 3.6 && e1.max_err / e2.max_err < 4.4);
}

static int failing_force(double t, double *f, void *user, char *msg, size_t cap)
{
    (void)user;
    if (t > 0.25) {
        snprintf(msg, cap, "load table ends at 0.25");
        return 1;
    }
    f[0] = 0.0;
    return 0;
}

TEST(newmark_failures)
{
    double M0[1] = {0.0}, M[1] = {1.0}, K[1] = {4.0}, q0[1] = {1.0}, v0[1] = {0.0};
    lg_ode_linear singular = {1, M0, NULL, K, NULL, NULL};
    lg_ode_linear forced_bad = {1, M, NULL, K, failing_force, NULL};
    lg_ode_report rep;
    CHECK(lg_ode_newmark(&singular, q0, v0, 0.0, 1.0, 0.1, NULL, NULL, &rep) ==
          LG_ODE_SINGULAR);
    CHECK(strstr(rep.message, "mass matrix") != NULL);
    CHECK(lg_ode_newmark(&forced_bad, q0, v0, 0.0, 1.0, 0.1, NULL, NULL, &rep) ==
          LG_ODE_FORCE_FAILED);
    CHECK(strstr(rep.message, "F(0.3): load table ends") != NULL);
    CHECK_NEAR(time_in_message(rep.message), 0.2, 1e-12);
    CHECK_NEAR(rep.t_reached, 0.2, 1e-12);
    CHECK(rep.steps == 2);
    CHECK(lg_ode_newmark(&forced_bad, q0, v0, 0.0, 1.0, -0.1, NULL, NULL, &rep) ==
          LG_ODE_BAD_INPUT);
}

int main(void)
{
    RUN(forced_oscillator_erk);
    RUN(forced_oscillator_bdf);
    RUN(damped_free_decay);
    RUN(pendulum_energy_conservation);
    RUN(stiff_bdf_vs_erk);
    RUN(jacobian_is_row_major);
    RUN(jacobian_failure_stops);
    RUN(output_grid);
    RUN(max_step_option);
    RUN(output_callback_stops);
    RUN(blowup_is_reported);
    RUN(rhs_fatal_error_stops);
    RUN(rhs_recoverable_error_retries);
    RUN(rhs_recoverable_forever_stops);
    RUN(nonfinite_derivative_is_reported);
    RUN(bad_input);
    RUN(too_much_work);
    RUN(status_names);
    RUN(newmark_two_dof_modal);
    RUN(newmark_second_order_damped_forced);
    RUN(newmark_failures);
    return harness_summary();
}
