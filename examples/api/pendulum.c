/* pendulum.c - the lagrange library from a C program: a plane pendulum
 * loaded from a string, its equation printed and evaluated, its
 * linearization and mode, and its swing integrated with a row callback that
 * stops the run once the pendulum has passed the bottom.
 *
 * Build against an installed lagrange:
 *   cc pendulum.c $(pkg-config --cflags --libs lagrange) -o pendulum
 * or with CMake (CMakeLists.txt beside this file):
 *   find_package(lagrange) ... target_link_libraries(pendulum lagrange::lagrange)
 *
 * Run: ./pendulum [THETA0]   (default 0.5 rad, released at rest)
 * Prints the equation, then `key = value` lines: omega_modes and
 * omega_linearized (both sqrt(g/l) for small swings), and quarter_period,
 * the time of the first pass through the bottom: K(sin(theta0/2)) /
 * sqrt(g/l) with K the complete elliptic integral of the first kind.
 */
#include <lagrange.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char model[] =
    "param m = 0.8 [kg], l = 1.25 [m], g = 9.81 [m/s^2]\n"
    "coord th [rad]\n"
    "point bob = (l*sin(th), -l*cos(th))\n"
    "mass m at bob\n"
    "gravity (0, -g)\n"
    "init th = 0.5\n";

/* The first downward pass through th = 0, located between two output rows
 * by cubic Hermite interpolation of (th, th'). */
typedef struct crossing {
    double t0, q0, v0;          /* the previous row */
    bool have_previous;
    double t_cross;             /* NAN until found */
} crossing;

static double hermite(double h, double s, double q0, double v0, double q1, double v1)
{
    double s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * q0 + (s3 - 2 * s2 + s) * h * v0 + (-2 * s3 + 3 * s2) * q1 +
           (s3 - s2) * h * v1;
}

static double locate(const crossing *c, double t1, double q1, double v1)
{
    double h = t1 - c->t0, lo = 0, hi = 1;
    for (int i = 0; i < 60; i++) {      /* bisection: q decreases through 0 */
        double mid = 0.5 * (lo + hi);
        if (hermite(h, mid, c->q0, c->v0, q1, v1) > 0) lo = mid;
        else hi = mid;
    }
    return c->t0 + 0.5 * (lo + hi) * h;
}

static int on_row(double t, const double *q, const double *v, const double *energy,
                  const double *lambda, void *user)
{
    (void)energy;
    (void)lambda;
    crossing *c = user;
    if (c->have_previous && c->q0 > 0 && q[0] <= 0) {
        c->t_cross = locate(c, t, q[0], v[0]);
        return 1;               /* found: stop the run (reported as LG_ERR_IO) */
    }
    c->t0 = t;
    c->q0 = q[0];
    c->v0 = v[0];
    c->have_previous = true;
    return 0;
}

static int fail(const char *what, lg_status st, char *err)
{
    fprintf(stderr, "pendulum: %s: %s\n%s\n", what, lg_status_name(st), err ? err : "");
    lg_string_free(err);
    return 1;
}

int main(int argc, char **argv)
{
    double theta0 = argc > 1 ? atof(argv[1]) : 0.5;
    char text[sizeof model + 64];
    snprintf(text, sizeof text, "%.*s", (int)(strstr(model, "init") - model), model);
    snprintf(text + strlen(text), sizeof text - strlen(text), "init th = %.17g\n", theta0);

    printf("lagrange %s (compiled against %s)\n", lg_version(), LAGRANGE_VERSION);
    lg_system *s = NULL;
    char *err = NULL;
    lg_status st = lg_system_load("pendulum", text, strlen(text), &s, &err);
    if (st != LG_OK) return fail("load", st, err);
    if ((st = lg_system_write_equations(s, LG_FORMAT_TEXT, stdout, &err)) != LG_OK) {
        lg_system_free(s);
        return fail("derive", st, err);
    }

    /* M and f at th = theta0, th' = 0 */
    double M, f;
    lg_state at = {&theta0, NULL, 0.0};
    if ((st = lg_system_eval(s, at, &M, &f, &err)) != LG_OK) {
        lg_system_free(s);
        return fail("eval", st, err);
    }
    printf("M = %.15g\nf = %.15g\n", M, f);

    /* the linearization about the bottom, and the mode */
    double bottom = 0.0;
    lg_linearize_opts lo = lg_linearize_default_opts();
    lo.about = &bottom;
    lg_linearization *lin = NULL;
    lg_modes *modes = NULL;
    st = lg_system_linearize(s, &lo, &lin, &err);
    if (st == LG_OK) {
        double K = lg_linearization_matrix(lin, LG_MATRIX_K)[0];
        double Ml = lg_linearization_matrix(lin, LG_MATRIX_M)[0];
        printf("omega_linearized = %.15g\n", sqrt(K / Ml));
        lg_modes_opts mo = lg_modes_default_opts();
        mo.about = &bottom;
        st = lg_system_modes(s, &mo, &modes, &err);
    }
    if (st == LG_OK) printf("omega_modes = %.15g\n", lg_modes_omega(modes, 0));
    lg_modes_free(modes);
    lg_linearization_free(lin);
    if (st != LG_OK) {
        lg_system_free(s);
        return fail("linearize", st, err);
    }

    /* the swing, until the first pass through the bottom */
    lg_sim_opts so = lg_sim_default_opts();
    so.t_end = 10.0;
    so.dt = 1e-3;
    so.rtol = 1e-12;
    so.atol = 1e-12;
    crossing c = {0, 0, 0, false, NAN};
    lg_sim_stats stats;
    st = lg_system_simulate(s, &so, on_row, &c, &stats, &err);
    lg_system_free(s);
    if (st == LG_ERR_IO && !isnan(c.t_cross)) {     /* our callback stopped it */
        lg_string_free(err);
        printf("quarter_period = %.15g\n", c.t_cross);
        printf("rows = %ld\n", stats.rows);
        return 0;
    }
    return fail("simulate", st == LG_OK ? LG_ERR_NUMERIC : st, err);
}
