/* test_oom.c - every allocation failure is a clean error.
 *
 * For N = 0, 1, 2, ... the library's N-th allocation (counted from the
 * start of a run, src/alloc.h) and every one after it fail, along the whole
 * pipeline: load -> derive -> the equations in text, LaTeX and JSON -> the
 * check summary -> M and f at a state -> modes (and their table) -> a
 * simulate of a few steps.  The loop ends at the first N the run no longer
 * reaches, which must be the allocation count of a run without failures.
 *
 * Each run must return either
 *   - an error status (1..6) at the stage that ran out, with a message or
 *     NULL (a message may itself need memory), or
 *   - success with the very results of the run without failures (a
 *     failure the library recovers from must not change a number).
 * Crashes and leaks are caught by the build: under build-asan this binary
 * runs with ASan and LeakSanitizer, so a leak on any error path fails it.
 * Allocations made by LAPACK and SUNDIALS (plain malloc) are not counted.
 *
 * Models: the double pendulum (points, masses, gravity: nonlinear M),
 * simulated with the adaptive Runge-Kutta method and BDF, and the source's
 * Example 2 with damping and a force (a linear model: constant M, C, K),
 * simulated with Runge-Kutta, BDF and Newmark.
 */
#include "harness.h"

#include "base/alloc.h"
#include "lagrange.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char pendulum_text[] =
    "param m1 = 1 [kg], m2 = 1 [kg], l1 = 1 [m], l2 = 1 [m], g = 9.81 [m/s^2]\n"
    "coord th1 [rad], th2 [rad]\n"
    "point p1 = (l1*sin(th1), -l1*cos(th1))\n"
    "point p2 = p1 + (l2*sin(th2), -l2*cos(th2))\n"
    "mass m1 at p1\n"
    "mass m2 at p2\n"
    "gravity (0, -g)\n"
    "init th1 = 0.5, th2 = 0.5\n";

static const char example2_text[] = "param EI = 2.0e4 [N*m^2]\n"
                                    "param l  = 1.2   [m]\n"
                                    "param m  = 3.0   [kg]\n"
                                    "param I  = 0.02  [kg*m^2]\n"
                                    "param c  = 0.5   [N*s/m], F0 = 10 [N], w = 30 [rad/s]\n"
                                    "let K11 = 12*EI/l^3\n"
                                    "let K12 = -6*EI/l^2\n"
                                    "let K22 = 4*EI/l\n"
                                    "coord q1 [m], q2 [rad]\n"
                                    "kinetic   1/2*m*q1'^2 + 1/2*I*q2'^2\n"
                                    "potential 1/2*K11*q1^2 + K12*q1*q2 + 1/2*K22*q2^2\n"
                                    "dissipation 1/2*c*q1'^2\n"
                                    "force q1: F0*sin(w*t)\n"
                                    "init q1 = 0.001, q2' = 0.1\n";

#define MAXN     4          /* coordinates of the models above, at most */
#define MAXMODES (2 * MAXN) /* a damped system has up to 2n (state space) */
#define MAXSIMS  3          /* simulate runs per scenario */

typedef enum stage {
    ST_LOAD,
    ST_DERIVE,
    ST_TEXT,
    ST_LATEX,
    ST_JSON,
    ST_CHECK,
    ST_EVAL,
    ST_MODES,
    ST_MODES_WRITE,
    ST_SIMULATE,
    ST_DONE
} stage;

static const char *const stage_names[] = {"load",        "derive",   "text", "latex",
                                          "json",        "check",    "eval", "modes",
                                          "modes table", "simulate", "done"};

/* What one run produced: where it stopped, and the numbers to compare. */
typedef struct outcome {
    stage reached; /* the stage that failed, or ST_DONE */
    lg_status status;
    int n, nmodes;
    double M[MAXN * MAXN], f[MAXN];
    double omega[MAXMODES];
    int nsims;
    double t_last[MAXSIMS], q_last[MAXSIMS][MAXN], v_last[MAXSIMS][MAXN];
    long rows[MAXSIMS];
} outcome;

typedef struct scenario {
    const char *name;
    const char *text;
    int nmethods;
    lg_method methods[MAXSIMS]; /* simulated one after the other */
    double t_end, dt;
} scenario;

static int keep_last_row(double t, const double *q, const double *v, const double *energy,
                         const double *lambda, void *user)
{
    (void)energy;
    (void)lambda;
    outcome *o = user;
    int i = o->nsims;
    o->t_last[i] = t;
    memcpy(o->q_last[i], q, (size_t)o->n * sizeof *q);
    memcpy(o->v_last[i], v, (size_t)o->n * sizeof *v);
    o->rows[i]++;
    return 0;
}

/* Records a stage's status; true when the run goes on. */
static bool stage_ok(outcome *o, stage s, lg_status st, char *err)
{
    if (st != LG_OK) {
        o->reached = s;
        o->status = st;
        /* The message, when there is one, must be a real string. */
        if (err && err[0] == '\0') o->status = (lg_status)-1;
    }
    lg_string_free(err);
    return st == LG_OK;
}

static bool run_modes(lg_system *s, outcome *o, FILE *sink)
{
    char *err = NULL;
    lg_modes *md = NULL;
    lg_status st = lg_system_modes(s, NULL, &md, &err);
    if (!stage_ok(o, ST_MODES, st, err)) return false;
    o->nmodes = lg_modes_nmodes(md);
    for (int i = 0; i < o->nmodes && i < MAXMODES; i++) o->omega[i] = lg_modes_omega(md, i);
    err = NULL;
    lg_modes_write_opts wo = lg_modes_write_default_opts();
    st = lg_modes_write(md, &wo, sink, &err);
    wo.format = LG_FORMAT_JSON;
    if (st == LG_OK) st = lg_modes_write(md, &wo, sink, &err);
    lg_modes_free(md);
    return stage_ok(o, ST_MODES_WRITE, st, err);
}

static bool run_equations(lg_system *s, outcome *o, FILE *sink)
{
    static const lg_format formats[] = {LG_FORMAT_TEXT, LG_FORMAT_LATEX, LG_FORMAT_JSON};
    static const stage stages[] = {ST_TEXT, ST_LATEX, ST_JSON};
    for (int i = 0; i < 3; i++) {
        char *err = NULL;
        lg_status st = lg_system_write_equations(s, formats[i], sink, &err);
        if (!stage_ok(o, stages[i], st, err)) return false;
    }
    char *err = NULL;
    lg_status st = lg_system_write_check(s, sink, &err); /* sets err: call first */
    return stage_ok(o, ST_CHECK, st, err);
}

static bool run_eval(lg_system *s, outcome *o, FILE *sink)
{
    double q[MAXN] = {0.3, -0.2, 0.1, 0.05}, v[MAXN] = {0.5, 0.25, -0.1, 0.2};
    lg_state state = {q, v, 0.25};
    char *err = NULL;
    lg_status st = lg_system_eval(s, state, o->M, o->f, &err);
    if (st == LG_OK) st = lg_system_write_eval_json(s, state, sink, &err);
    return stage_ok(o, ST_EVAL, st, err);
}

static void run_pipeline(const scenario *sc, outcome *o, FILE *sink)
{
    memset(o, 0, sizeof *o);
    o->reached = ST_DONE;
    rewind(sink);
    lg_system *s = NULL;
    char *err = NULL;
    lg_status st = lg_system_load("oom.lgr", sc->text, strlen(sc->text), &s, &err);
    if (!stage_ok(o, ST_LOAD, st, err)) return;
    o->n = lg_system_ncoords(s);
    err = NULL;
    st = lg_system_derive(s, &err);
    bool ok = stage_ok(o, ST_DERIVE, st, err);
    ok = ok && run_equations(s, o, sink);
    ok = ok && run_eval(s, o, sink);
    ok = ok && run_modes(s, o, sink);
    for (int i = 0; ok && i < sc->nmethods; i++) {
        lg_sim_opts so = lg_sim_default_opts();
        so.t_end = sc->t_end;
        so.dt = sc->dt;
        so.method = sc->methods[i];
        so.energy = true;
        err = NULL;
        st = lg_system_simulate(s, &so, keep_last_row, o, NULL, &err);
        ok = stage_ok(o, ST_SIMULATE, st, err);
        if (ok) o->nsims++;
    }
    lg_system_free(s);
}

/* A recovered failure must give exactly the reference's numbers: the same
 * expressions evaluated the same way. */
static bool same_results(const outcome *a, const outcome *ref)
{
    int n = ref->n;
    if (a->n != n || a->nmodes != ref->nmodes || a->nsims != ref->nsims) return false;
    if (memcmp(a->M, ref->M, (size_t)(n * n) * sizeof *a->M) != 0) return false;
    if (memcmp(a->f, ref->f, (size_t)n * sizeof *a->f) != 0) return false;
    int nm = ref->nmodes < MAXMODES ? ref->nmodes : MAXMODES;
    if (memcmp(a->omega, ref->omega, (size_t)nm * sizeof *a->omega) != 0) return false;
    for (int i = 0; i < ref->nsims; i++)
        if (a->rows[i] != ref->rows[i] || a->t_last[i] != ref->t_last[i] ||
            memcmp(a->q_last[i], ref->q_last[i], (size_t)n * sizeof(double)) != 0 ||
            memcmp(a->v_last[i], ref->v_last[i], (size_t)n * sizeof(double)) != 0)
            return false;
    return true;
}

typedef struct tally {
    long runs, nomem, other, recovered;
    long per_stage[ST_DONE + 1];
} tally;

static void print_tally(const scenario *sc, long total, const tally *t)
{
    printf("%s: %ld allocations, %ld runs: %ld out of memory, %ld other errors, "
           "%ld recovered;",
           sc->name, total, t->runs, t->nomem, t->other, t->recovered);
    for (int s = 0; s < ST_DONE; s++)
        if (t->per_stage[s]) printf(" %s %ld", stage_names[s], t->per_stage[s]);
    printf("\n");
}

static void check_scenario(const scenario *sc)
{
    FILE *sink = tmpfile(); /* the outputs go here, each overwriting the last */
    CHECK(sink != NULL);
    if (!sink) return;
    outcome ref, o;
    lg_alloc_fail_after(-1);
    lg_alloc_reset_count();
    run_pipeline(sc, &ref, sink);
    long total = lg_alloc_count();
    CHECK(ref.reached == ST_DONE);
    if (ref.reached != ST_DONE) {
        fprintf(stderr, "%s: the run without failures stopped at %s (status %d)\n", sc->name,
                stage_names[ref.reached], (int)ref.status);
        fclose(sink);
        return;
    }
    /* The reference itself must be meaningful: modes found, rows written. */
    CHECK(ref.nmodes > 0);
    CHECK(ref.nsims == sc->nmethods);
    for (int i = 0; i < ref.nsims; i++) {
        CHECK(ref.rows[i] >= 2);
        CHECK_NEAR(ref.t_last[i], sc->t_end, 1e-12);
    }

    tally t;
    memset(&t, 0, sizeof t);
    for (long n = 0;; n++) {
        lg_alloc_reset_count();
        lg_alloc_fail_after(n);
        run_pipeline(sc, &o, sink);
        lg_alloc_fail_after(-1);
        long used = lg_alloc_count();
        t.runs++;
        if (used <= n) {
            /* No allocation was refused: this is the end, and it must be
             * where the reference run ended. */
            CHECK(n == total);
            CHECK(o.reached == ST_DONE && same_results(&o, &ref));
            break;
        }
        if (o.reached == ST_DONE) {
            t.recovered++;
            if (!same_results(&o, &ref)) {
                fprintf(stderr,
                        "%s: allocation %ld failed and the run succeeded with "
                        "different results\n",
                        sc->name, n);
                CHECK(same_results(&o, &ref));
            }
            continue;
        }
        t.per_stage[o.reached]++;
        bool clean = o.status >= LG_ERR_MODEL && o.status <= LG_ERR_LIMIT;
        if (!clean) {
            fprintf(stderr, "%s: allocation %ld failed: status %d at %s\n", sc->name, n,
                    (int)o.status, stage_names[o.reached]);
            CHECK(clean);
        }
        if (o.status == LG_ERR_NOMEM) t.nomem++;
        else {
            t.other++;
            fprintf(stderr, "note: %s: allocation %ld failed: %s at %s (not LG_ERR_NOMEM)\n",
                    sc->name, n, lg_status_name(o.status), stage_names[o.reached]);
        }
        if (n > total + 1) { /* the count must be the same from run to run */
            CHECK(n <= total + 1);
            break;
        }
    }
    print_tally(sc, total, &t);
    fclose(sink);
}

TEST(oom_double_pendulum)
{
    scenario sc = {"double pendulum (rk, bdf)",   pendulum_text, 2,
                   {LG_METHOD_RK, LG_METHOD_BDF}, 0.05,          0.01};
    check_scenario(&sc);
}

TEST(oom_example2)
{
    scenario sc = {"example 2 (rk, bdf, newmark)",
                   example2_text,
                   3,
                   {LG_METHOD_RK, LG_METHOD_BDF, LG_METHOD_NEWMARK},
                   0.02,
                   0.005};
    check_scenario(&sc);
}

/* The hook itself: with fail_after(0) the very first allocation fails and
 * load says so; a load without failures then works again. */
TEST(oom_first_allocation)
{
    lg_system *s = NULL;
    char *err = NULL;
    lg_alloc_fail_after(0);
    lg_status st = lg_system_load("x.lgr", example2_text, strlen(example2_text), &s, &err);
    lg_alloc_fail_after(-1);
    CHECK(st == LG_ERR_NOMEM);
    CHECK(s == NULL);
    lg_string_free(err);
    err = NULL;
    st = lg_system_load("x.lgr", example2_text, strlen(example2_text), &s, &err);
    CHECK(st == LG_OK);
    CHECK(s != NULL && lg_system_ncoords(s) == 2);
    lg_string_free(err);
    lg_system_free(s);
}

int main(void)
{
    RUN(oom_first_allocation);
    RUN(oom_double_pendulum);
    RUN(oom_example2);
    return harness_summary();
}
