/* ode.h - time integration of first-order systems y' = F(t, y), and
 * Newmark's average-acceleration scheme for linear structural systems.
 *
 * With num/dae.c (IDA, for the constrained DAE), the only module that
 * includes SUNDIALS (6.x API: SUNContext, ERKStep, CVODE).  It knows nothing of the rest of
 * lagrange: the system comes in as callbacks, the results go out through a callback, and every
 * failure comes back as a status with a message that names the time reached.
 *
 * Methods:
 *   LG_ODE_ERK  adaptive explicit Runge-Kutta, ARKODE's ERKStep with the
 *               Dormand-Prince 5(4) table (7 stages, FSAL); the default.
 *   LG_ODE_BDF  variable-order BDF (orders 1-5), CVODE, Newton iteration
 *               with a dense direct linear solver; the Jacobian comes from
 *               lg_ode_system.jac when given, else from SUNDIALS'
 *               difference quotients.  For stiff systems.
 *
 * Output: the callback sees t0 and t_k = t0 + k*dt for k = 1, 2, ...,
 * the last time clamped to exactly t_end (see lg_ode_grid_count).  The
 * integrators step freely (their step sizes do not depend on dt) and
 * return interpolated values at the output times; they never step past
 * t_end (it is set as their stop time).
 *
 * Errors: the report (lg_ode_report: status, time reached, message), not
 * an lg_err, because it carries the time and the counters too; the status
 * list below gives each status its public code (lg_ode_status_code).
 *
 * Prefix: lg_ode_.
 */
#ifndef LG_ODE_H
#define LG_ODE_H

#include <stdbool.h>
#include <stddef.h>

#include "base/error.h"

/* Size of the message buffers: the report's and the one handed to the
 * callbacks. */
#define LG_ODE_MSG_MAX 256

/* Defaults (lg_ode_default_options). */
#define LG_ODE_DEFAULT_RTOL 1e-8
#define LG_ODE_DEFAULT_ATOL 1e-10
/* Internal steps allowed between two consecutive output times.  SUNDIALS'
 * own default (500) is too small for a coarse output grid on a fast
 * oscillation; 1e5 per interval still stops a stiff problem given to the
 * explicit method in well under a second per interval, with a message that
 * points to BDF. */
#define LG_ODE_DEFAULT_MAX_STEPS 100000L

/* Every status, with its public code (what api/ reports it as) and the
 * summary that starts its message.  One list: the enum, lg_ode_status_name,
 * lg_ode_status_code and the messages all come from it. */
#define LG_ODE_STATUS_LIST(X)                                                                \
    X(LG_ODE_OK, LG_OK, "ok")                                                                \
    X(LG_ODE_BAD_INPUT, LG_ERR_NUMERIC, "invalid input")                                     \
    X(LG_ODE_NOMEM, LG_ERR_NOMEM, "out of memory")                                           \
    X(LG_ODE_OUTPUT_STOPPED, LG_ERR_IO, "the output callback stopped the integration")       \
    X(LG_ODE_RHS_FAILED, LG_ERR_NUMERIC, "the right-hand side failed")                       \
    X(LG_ODE_RHS_REPEATED, LG_ERR_NUMERIC,                                                   \
      "the right-hand side kept failing (recoverable errors) although the step was reduced") \
    X(LG_ODE_JAC_FAILED, LG_ERR_NUMERIC, "the Jacobian callback failed")                     \
    X(LG_ODE_FORCE_FAILED, LG_ERR_NUMERIC, "the force callback failed")                      \
    X(LG_ODE_NONFINITE, LG_ERR_NUMERIC, "the solution became non-finite")                    \
    X(LG_ODE_TOO_MUCH_WORK, LG_ERR_NUMERIC,                                                  \
      "too much work: the maximum number of steps per output interval was reached")          \
    X(LG_ODE_TOO_MUCH_ACC, LG_ERR_NUMERIC,                                                   \
      "too much accuracy requested for the machine precision")                               \
    X(LG_ODE_ERR_FAILURE, LG_ERR_NUMERIC, "the error test failed repeatedly")                \
    X(LG_ODE_CONV_FAILURE, LG_ERR_NUMERIC,                                                   \
      "the Newton iteration failed to converge repeatedly")                                  \
    X(LG_ODE_STEP_UNDERFLOW, LG_ERR_NUMERIC, "the step size underflowed")                    \
    X(LG_ODE_LINSOL_FAILED, LG_ERR_NUMERIC,                                                  \
      "the linear solver failed (singular iteration matrix)")                                \
    X(LG_ODE_SINGULAR, LG_ERR_NUMERIC, "the matrix is singular")                             \
    X(LG_ODE_SOLVER_ERROR, LG_ERR_NUMERIC, "internal integrator error")

typedef enum lg_ode_status {
#define LG_ODE_ENUM_(name, code, summary) name,
    LG_ODE_STATUS_LIST(LG_ODE_ENUM_)
#undef LG_ODE_ENUM_
        LG_ODE_STATUS_COUNT
} lg_ode_status;

/* "LG_ODE_OK", ...; "LG_ODE_?" for a value outside the list. */
const char *lg_ode_status_name(lg_ode_status s);
/* The summary text of the list above. */
const char *lg_ode_status_summary(lg_ode_status s);
/* The public code of the list above; LG_ERR_NUMERIC outside it. */
lg_status lg_ode_status_code(lg_ode_status s);

typedef enum lg_ode_method { LG_ODE_ERK, LG_ODE_BDF } lg_ode_method;

/* Callbacks.  Each gets a message buffer `msg` of `msg_cap` bytes (empty on
 * entry) where it may explain a failure; the text ends up in the report.
 *
 * rhs: ydot = F(t, y), y and ydot of length n.  Return 0 on success, > 0
 *   for a recoverable failure (the integrator retries with a smaller step;
 *   e.g. y left the domain of F), < 0 for a fatal one (e.g. the mass matrix
 *   became singular).  A non-finite entry of ydot is treated as a
 *   recoverable failure; if reducing the step does not cure it, the status
 *   is LG_ODE_NONFINITE naming the component.
 * jac: jac[i*n + j] = dF_i/dy_j (ROW-major n*n, like the Newmark matrices
 *   below); same return convention.  BDF only.
 * out: called at every output time with the state; non-zero stops the
 *   integration (LG_ODE_OUTPUT_STOPPED), e.g. when writing failed. */
typedef int (*lg_ode_rhs_fn)(double t, const double *y, double *ydot, void *user, char *msg,
                             size_t msg_cap);
typedef int (*lg_ode_jac_fn)(double t, const double *y, const double *fy, double *jac,
                             void *user, char *msg, size_t msg_cap);
typedef int (*lg_ode_out_fn)(double t, const double *y, void *user);

typedef struct lg_ode_system {
    int n;             /* number of first-order equations, >= 1 */
    lg_ode_rhs_fn rhs; /* required */
    lg_ode_jac_fn jac; /* optional, used by BDF only */
    void *user;        /* passed to rhs and jac */
} lg_ode_system;

typedef struct lg_ode_options {
    lg_ode_method method; /* default LG_ODE_ERK */
    double rtol, atol;    /* scalar tolerances, > 0 and >= 0 */
    long max_steps;       /* internal steps per output interval, > 0 */
    double h_max;         /* largest internal step; 0 = no limit */
} lg_ode_options;

lg_ode_options lg_ode_default_options(void);

/* What happened.  On failure t_reached is the time up to which the
 * integrator had a solution (its internal time), and the message starts
 * "at t = T: <summary>" followed by details. */
typedef struct lg_ode_report {
    lg_ode_status status;
    double t_reached;
    long steps;     /* internal steps taken (accepted) */
    long rhs_evals; /* F evaluations, difference quotients
                       included; Newmark: force evaluations */
    long outputs;   /* output callbacks that returned 0 */
    double h_last;  /* last step size used */
    char message[LG_ODE_MSG_MAX];
} lg_ode_report;

/* The output grid: t0 + k*dt for k = 0 .. count-2, then t_end.  count is
 * ceil((t_end - t0)/dt) + 1, except that a grid time t0 + k*dt landing
 * within 1e-9*dt of t_end (rounding in the division) is merged with t_end,
 * so no near-duplicate row appears.  t_end == t0 gives one time.
 * lg_ode_grid_count returns 0 for invalid input (dt <= 0, t_end < t0,
 * non-finite values, or more than 1e12 times). */
long lg_ode_grid_count(double t0, double t_end, double dt);
/* Time k of that grid, 0 <= k < count; computed as t0 + k*dt (no
 * accumulation), the last one exactly t_end. */
double lg_ode_grid_time(double t0, double t_end, double dt, long count, long k);

/* ---- the report, as the integrators behind it write it (ode.c, dae.c) ---- */

/* A fresh report at t0: LG_ODE_OK, nothing counted yet. */
void lg_ode_report_reset(lg_ode_report *rep, double t0);
/* A failure during integration: "at t = T: summary[; detail]" (detail from
 * fmt, may be "").  The first failure wins: later calls (e.g. cleanup) do
 * not overwrite it. */
void lg_ode_report_fail(lg_ode_report *rep, lg_ode_status s, double t, const char *fmt, ...)
    LG_ERR_PRINTF(4, 5);
/* Invalid arguments: no time to name, the integration never started
 * ("summary: what"); returns LG_ODE_BAD_INPUT. */
lg_ode_status lg_ode_report_bad_input(lg_ode_report *rep, const char *what);
/* The step h no longer changes t: the solution is (nearly) singular there. */
bool lg_ode_step_underflowed(double t, double h);
/* SUNDIALS' last error as a report quotes it: "MODULE FUNCTION: MSG"
 * (NULLs as ""), into buf of len bytes. */
void lg_ode_sundials_message(char *buf, size_t len, const char *module, const char *function,
                             const char *msg);

/* Integrate sys from y(t0) = y0 to t_end, calling out (may be NULL) at
 * every grid time; y0 is not modified.  opt NULL means the defaults.
 * Returns rep->status; rep must not be NULL.  All SUNDIALS objects are
 * freed before returning, on every path. */
lg_ode_status lg_ode_solve(const lg_ode_system *sys, const double *y0, double t0, double t_end,
                           double dt, const lg_ode_options *opt, lg_ode_out_fn out,
                           void *out_user, lg_ode_report *rep);

/* ---- Newmark, average acceleration (gamma = 1/2, beta = 1/4) ----
 *
 * For M q'' + C q' + K q = F(t) with constant dense ROW-major n*n matrices
 * (C may be NULL for no damping; force may be NULL for F = 0).  The
 * effective stiffness K + 2/h C + 4/h^2 M is LU-factored (partial
 * pivoting) once, so M, C, K need not be symmetric.  The initial
 * acceleration solves M a0 = F(t0) - C v0 - K q0 (M must be invertible).
 * The step is h = (t_end - t0)/(count - 1) with count =
 * lg_ode_grid_count(t0, t_end, dt), i.e. dt itself when it divides the
 * span, slightly less otherwise, so the last step lands on t_end.
 * The scheme is unconditionally stable, conserves the energy
 * 1/2 v'Mv + 1/2 q'Kq of an undamped free system (M, K symmetric) exactly,
 * and elongates periods: a mode of frequency w is computed with frequency
 * (2/h) atan(w h/2) ~ w (1 - (w h)^2/12).
 *
 * force: f = F(t), length n; return 0, or non-zero on failure (message in
 * msg).  out: at t0 and after every step, with q and q'; non-zero stops. */
typedef int (*lg_ode_force_fn)(double t, double *f, void *user, char *msg, size_t msg_cap);
typedef int (*lg_ode_newmark_out_fn)(double t, const double *q, const double *v, void *user);

typedef struct lg_ode_linear {
    int n;                   /* degrees of freedom, >= 1 */
    const double *M, *C, *K; /* row-major n*n; C may be NULL */
    lg_ode_force_fn force;   /* may be NULL: free vibration */
    void *user;              /* passed to force */
} lg_ode_linear;

lg_ode_status lg_ode_newmark(const lg_ode_linear *sys, const double *q0, const double *v0,
                             double t0, double t_end, double dt, lg_ode_newmark_out_fn out,
                             void *out_user, lg_ode_report *rep);

#endif
