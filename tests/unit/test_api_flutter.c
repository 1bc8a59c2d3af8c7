/* test_api_flutter.c - `flutter` through the public API and the model
 * language (airfoil, torsion, lifting_surface, air): the same answers as
 * the numerical core given hand-assembled matrices, closed forms for
 * divergence, p-k against k, continuation against QZ at every point, the
 * air's time-domain forces (quasi-steady, Jones's lag coordinates) against
 * the core's state-space flutter speeds, and the errors. */
#include "../harness.h"

#include "base/alloc.h"
#include "lagrange.h"
#include "num/aero.h"
#include "num/aeroelastic.h"

#include <complex.h>
#include <stdlib.h>

#define PI 3.14159265358979323846

#include "goland_wing.h" /* the Goland wing assembled by hand, needs PI */

/* Hodges & Pierce's section with b = 1 m, omega_alpha = 50 rad/s, rho =
 * 1.225 (as examples/hodges_pierce_section.lgr); AIR is the air line. */
#define HP_MODEL(AIR)                                                              \
    "param b = 1, span = 1, a = -0.2, xa = 0.1, r2 = 0.24, mu = 20, sigma = 0.4\n" \
    "param wa = 50, rho = 1.225, U = 40\n"                                         \
    "param m = mu*pi*rho*b^2*span, Sa = m*b*xa, Ia = m*b^2*r2\n"                   \
    "param kh = m*(sigma*wa)^2, ka = Ia*wa^2\n"                                    \
    "coord h, alpha\n"                                                             \
    "kinetic 1/2*m*h'^2 + Sa*h'*alpha' + 1/2*Ia*alpha'^2\n"                        \
    "potential 1/2*kh*h^2 + 1/2*ka*alpha^2\n"                                      \
    "airfoil sec plunge = h, pitch = alpha, semichord = b, axis = a, span = span\n" AIR "\n"

static lg_system *load(const char *text)
{
    lg_system *s = NULL;
    char *err = NULL;
    if (lg_system_load("<test>", text, strlen(text), &s, &err) != LG_OK) {
        fprintf(stderr, "load failed: %s\n", err ? err : "?");
        lg_string_free(err);
        return NULL;
    }
    return s;
}

static lg_flutter *run(lg_system *s, double U0, double U1, int n, lg_flutter_kind kind,
                       const char *theory)
{
    lg_flutter_run_opts o = lg_flutter_run_default_opts();
    o.speed_min = U0;
    o.speed_max = U1;
    o.nspeeds = n;
    o.kind = kind;
    o.theory = theory;
    lg_flutter *f = NULL;
    char *err = NULL;
    if (lg_system_flutter(s, &o, &f, &err) != LG_OK) {
        fprintf(stderr, "flutter failed: %s\n", err ? err : "?");
        lg_string_free(err);
    }
    return f;
}

/* --- the typical section ---------------------------------------------------------- */

/* The language's section against the core's lg_aeroelastic_section_build on
 * the same speeds: the same flutter point to rounding; and 2.18391 b w_a. */
TEST(section_matches_core)
{
    lg_system *s = load(HP_MODEL("air density = rho, theory = theodorsen"));
    CHECK(s != NULL);
    if (!s) return;
    lg_flutter *f = run(s, 10, 150, 57, LG_FLUTTER_KIND_PK, NULL);
    CHECK(f != NULL);
    lg_aeroelastic_section sec = {1.0,        -0.2, 0.1,   0.24, 20.0,
                                  0.4 * 50.0, 50.0, 1.225, 0.0,  0.0};
    lg_aeroelastic_section_system sys;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_aeroelastic_section_build(&sec, &sys, &err) == LG_AEROELASTIC_OK);
    lg_aeroelastic_problem p = lg_aeroelastic_section_problem(&sys, 1.225, LG_AERO_THEODORSEN);
    double U[57];
    for (int i = 0; i < 57; i++) U[i] = 10.0 + 140.0 * i / 56.0;
    lg_aeroelastic_result r;
    CHECK(lg_aeroelastic_pk(&p, U, 57, &r, &err) == LG_AEROELASTIC_OK);
    if (f) {
        CHECK(lg_flutter_found(f) && r.flutter);
        CHECK_REL(lg_flutter_speed(f), r.first.speed, 1e-10);
        CHECK_REL(lg_flutter_omega(f), r.first.omega, 1e-10);
        CHECK(lg_flutter_mode(f) == r.first.mode);
        /* the core's value, checked there against a determinant solution */
        CHECK_REL(lg_flutter_speed(f) / 50.0, 2.1839149593, 1e-9);
        CHECK_REL(lg_flutter_divergence_speed(f) / 50.0, sqrt(8.0), 1e-10);
        CHECK(lg_flutter_nmodes(f) == 2 && lg_flutter_npoints(f) == 57);
        for (int i = 0; i < 57; i++)
            for (int j = 0; j < 2; j++) {
                lg_flutter_sample a = lg_flutter_sample_at(f, j, i);
                const lg_aeroelastic_point *b = &r.points[i * 2 + j];
                CHECK(a.real_root == (b->status == LG_AEROELASTIC_PT_REAL));
                CHECK_NEAR(a.p_re, b->p_re, 1e-8 * fabs(b->p_im) + 1e-9);
                CHECK_REL(a.p_im + 1.0, b->p_im + 1.0, 1e-9);
            }
        printf("H&P section through the language: U_F = %.10f b w_a, w_F = %.10f w_a, "
               "U_D = %.10f b w_a\n",
               lg_flutter_speed(f) / 50, lg_flutter_omega(f) / 50,
               lg_flutter_divergence_speed(f) / 50);
    }
    lg_aeroelastic_result_free(&r);
    lg_aeroelastic_section_system_free(&sys);
    lg_flutter_free(f);
    lg_system_free(s);
}

/* The k method's g = 0 and the p-k flutter point are one equation. */
TEST(section_pk_equals_k)
{
    lg_system *s = load(HP_MODEL("air density = rho"));
    lg_flutter *pk = s ? run(s, 10, 150, 57, LG_FLUTTER_KIND_PK, NULL) : NULL;
    lg_flutter *k = s ? run(s, 10, 150, 120, LG_FLUTTER_KIND_K, NULL) : NULL;
    CHECK(pk && k);
    if (pk && k) {
        CHECK(lg_flutter_found(pk) && lg_flutter_found(k));
        CHECK_REL(lg_flutter_speed(k), lg_flutter_speed(pk), 1e-8);
        CHECK_REL(lg_flutter_omega(k), lg_flutter_omega(pk), 1e-8);
        CHECK_REL(lg_flutter_reduced_frequency(k), lg_flutter_reduced_frequency(pk), 1e-8);
    }
    lg_flutter_free(pk);
    lg_flutter_free(k);
    lg_system_free(s);
}

/* q_D = k_alpha / (2 slope b^2 (1/2 + a) span) for a section with another
 * slope, another span and the axis elsewhere, in a model of its own. */
TEST(section_divergence_closed_form)
{
    static const char text[] =
        "param b = 0.4, span = 2.5, a = -0.1, slope = 5.7, rho = 1.1\n"
        "param m = 30, S = 1.2, Ia = 2.4, kh = 9e4, ka = 7e3\n"
        "coord h, al\n"
        "kinetic 1/2*m*h'^2 + S*h'*al' + 1/2*Ia*al'^2\n"
        "potential 1/2*kh*h^2 + 1/2*ka*al^2\n"
        "airfoil w plunge = h, pitch = al, semichord = b, axis = a, slope = slope, span "
        "= span\n"
        "air density = rho, theory = steady\n";
    lg_system *s = load(text);
    lg_flutter *f = s ? run(s, 1, 200, 40, LG_FLUTTER_KIND_PK, NULL) : NULL;
    CHECK(f != NULL);
    if (f) {
        double qD = 7e3 / (2.0 * 5.7 * 0.16 * 0.4 * 2.5), UD = sqrt(2.0 * qD / 1.1);
        CHECK_REL(lg_flutter_divergence_speed(f), UD, 1e-10);
        printf("section divergence: U_D = %.10f, closed form %.10f\n",
               lg_flutter_divergence_speed(f), UD);
    }
    lg_flutter_free(f);
    lg_system_free(s);
}

/* --- a wing: beam + torsion + lifting surface ------------------------------------------
 */

/* In feet, slugs and pounds as numbers (the model is in whatever units its
 * numbers are: this one is consistent in US units). */
static char *goland_text(int N, const char *basis, const char *air)
{
    char *t = malloc(1200);
    snprintf(t, 1200,
             "param l = 20, b = 3, d = 0.6, a = -0.34, m = 0.746, Ia = 1.943\n"
             "param EI = 23.65e6, GJ = 2.39e6, rho = 0.002378, U = 300\n"
             "beam wing length = l, mass = m, EI = EI, support = clamped-free, modes = %d%s\n"
             "torsion wing GJ = GJ, inertia = Ia, offset = d, modes = %d\n"
             "lifting_surface wing semichord = b, axis = a, strips = 40\n"
             "%s\n",
             N, basis, N, air);
    return t;
}

/* Same space of assumed modes, so the same flutter point; divergence is
 * the torsion's closed form pi^2 GJ / (4 e c 2 pi l^2) (e = 0.48 ft). */
TEST(goland_matches_hand_assembly)
{
    char *text = goland_text(3, ", basis = polynomial", "air density = rho");
    lg_system *s = load(text);
    lg_flutter *f = s ? run(s, 300, 600, 31, LG_FLUTTER_KIND_PK, NULL) : NULL;
    wing_system hw;
    CHECK(goland_wing(3, 3, &hw) == LG_AERO_OK);
    lg_aeroelastic_problem p = {hw.n, hw.M, NULL, hw.K, 0.002378, &hw.aero, LG_AERO_THEODORSEN,
                                NULL};
    double U[31];
    for (int i = 0; i < 31; i++) U[i] = 300.0 + 10.0 * i;
    lg_aeroelastic_result r;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_aeroelastic_pk(&p, U, 31, &r, &err) == LG_AEROELASTIC_OK);
    CHECK(f != NULL);
    if (f) {
        double qD = PI * PI * 2.39e6 / (4.0 * 0.48 * 6.0 * 2.0 * PI * 400.0);
        CHECK(lg_flutter_found(f) && r.flutter);
        CHECK_REL(lg_flutter_speed(f), r.first.speed, 1e-9);
        CHECK_REL(lg_flutter_omega(f), r.first.omega, 1e-9);
        CHECK_REL(lg_flutter_divergence_speed(f), sqrt(2.0 * qD / 0.002378), 1e-10);
        printf("Goland 3+3 (polynomials) through the language: U_F = %.6f ft/s, w_F = %.6f "
               "rad/s (by hand %.6f, %.6f)\n",
               lg_flutter_speed(f), lg_flutter_omega(f), r.first.speed, r.first.omega);
    }
    lg_aeroelastic_result_free(&r);
    lg_aero_model_free(&hw.aero);
    lg_flutter_free(f);
    lg_system_free(s);
    free(text);
}

/* --- continuation and QZ
 * ---------------------------------------------------------------- */

/* Every point of the sweep, solved by continuation or by QZ at every
 * iteration, is the same root; so are the flutter points. */
TEST(continuation_equals_qz)
{
    wing_system hw;
    CHECK(goland_wing(3, 3, &hw) == LG_AERO_OK);
    lg_aeroelastic_opts on = lg_aeroelastic_default_opts(), off = on;
    off.continuation = false;
    double U[120];
    for (int i = 0; i < 120; i++) U[i] = 100.0 + 6.0 * i; /* to 814 ft/s: real roots too */
    lg_aeroelastic_problem p = {hw.n, hw.M, NULL, hw.K, 0.002378, &hw.aero, LG_AERO_THEODORSEN,
                                &on};
    lg_aeroelastic_result a, b;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_aeroelastic_pk(&p, U, 120, &a, &err) == LG_AEROELASTIC_OK);
    p.opts = &off;
    CHECK(lg_aeroelastic_pk(&p, U, 120, &b, &err) == LG_AEROELASTIC_OK);
    CHECK(a.ncontinued > 100 && b.ncontinued == 0);
    double worst = 0;
    int reals = 0;
    for (int i = 0; i < 120 * hw.n; i++) {
        CHECK(a.points[i].status == b.points[i].status);
        reals += a.points[i].status == LG_AEROELASTIC_PT_REAL;
        double scale = fabs(b.points[i].p_re) + fabs(b.points[i].p_im);
        double d = fabs(a.points[i].p_re - b.points[i].p_re) +
                   fabs(a.points[i].p_im - b.points[i].p_im);
        worst = fmax(worst, d / scale);
    }
    CHECK(worst <= 1e-8);
    CHECK(reals > 0);
    CHECK(a.flutter && b.flutter);
    CHECK_REL(a.first.speed, b.first.speed, 1e-10);
    CHECK(a.ncrossings == b.ncrossings);
    printf("continuation: %d of 119 speeds without QZ, largest difference %.2g of |p| "
           "(%d real-root points)\n",
           a.ncontinued, worst, reals);
    lg_aeroelastic_result_free(&a);
    lg_aeroelastic_result_free(&b);
    lg_aero_model_free(&hw.aero);
}

/* --- the air in time: modes at a speed
 * -------------------------------------------------------- */

/* The largest damping ratio's sign of the oscillatory modes at speed U
 * (negative: a mode is unstable). */
static double least_damping(lg_system *s, double U)
{
    char *err = NULL;
    if (lg_system_set_param(s, "U", U, &err) != LG_OK) {
        lg_string_free(err);
        return NAN;
    }
    lg_modes *md = NULL;
    double least = INFINITY;
    if (lg_system_modes(s, NULL, &md, &err) == LG_OK) {
        for (int i = 0; i < lg_modes_nmodes(md); i++)
            if (lg_modes_omega(md, i) > 1.0 && lg_modes_damping_ratio(md, i) < 0.999)
                least = fmin(least, lg_modes_damping_ratio(md, i));
    } else {
        lg_string_free(err);
    }
    lg_modes_free(md);
    return least;
}

/* The quasi-steady forces in the model flutter where the core's exact
 * state matrix does (0.9376493121 b w_a); Jones's lag coordinates where the
 * core's Jones state space does (2.1703618928 b w_a). */
TEST(air_in_time_flutters_where_core_does)
{
    static const struct {
        const char *air;
        double UF;
    } cases[] = {{"air density = rho, speed = U, theory = quasi_steady", 0.9376493121},
                 {"air density = rho, speed = U, theory = jones", 2.1703618928}};
    for (int c = 0; c < 2; c++) {
        char text[1200];
        snprintf(text, sizeof text, HP_MODEL("%s"), cases[c].air);
        lg_system *s = load(text);
        CHECK(s != NULL);
        if (!s) continue;
        CHECK(lg_system_ncoords(s) == (c == 0 ? 2 : 4));
        double below = least_damping(s, 50.0 * cases[c].UF * (1 - 2e-6));
        double above = least_damping(s, 50.0 * cases[c].UF * (1 + 2e-6));
        CHECK(below > 0 && above < 0);
        printf("%s: damping ratio %.3g just below U_F, %.3g just above\n", cases[c].air, below,
               above);
        lg_system_free(s);
    }
}

/* A wing with Jones's theory shares the lag filters per coordinate: 2 per
 * coordinate, not 2 per strip. */
TEST(wing_lag_coordinates_per_coordinate)
{
    char *text = goland_text(2, "", "air density = rho, speed = U, theory = jones");
    lg_system *s = load(text);
    CHECK(s != NULL);
    if (s) {
        CHECK(lg_system_ncoords(s) == 4 + 8);
        CHECK(strcmp(lg_system_coord_name(s, 2), "wing_theta_1") == 0);
        CHECK(strcmp(lg_system_coord_name(s, 4), "wing_1_lag1") == 0);
        CHECK(strcmp(lg_system_coord_name(s, 11), "wing_theta_2_lag2") == 0);
        /* the flutter analysis sees the structure only */
        lg_flutter *f = run(s, 300, 600, 31, LG_FLUTTER_KIND_PK, "theodorsen");
        CHECK(f && lg_flutter_nmodes(f) == 4);
        lg_flutter_free(f);
    }
    lg_system_free(s);
    free(text);
}

/* A wing's strip forces written into the model (quasi-steady, and Jones's
 * lag filters shared per coordinate) make `modes` unstable exactly where
 * `flutter` with the same theory (the core's strip model in the frequency
 * domain) puts the flutter speed. */
TEST(wing_air_in_time_matches_flutter)
{
    static const char *const theories[] = {"quasi_steady", "jones"};
    for (int c = 0; c < 2; c++) {
        char air[100];
        snprintf(air, sizeof air, "air density = rho, speed = U, theory = %s", theories[c]);
        char *text = goland_text(3, "", air);
        lg_system *s = load(text);
        lg_flutter *f = s ? run(s, 50, 900, 86, LG_FLUTTER_KIND_PK, theories[c]) : NULL;
        CHECK(f && lg_flutter_found(f));
        if (f && lg_flutter_found(f)) {
            double UF = lg_flutter_speed(f);
            double below = least_damping(s, UF * (1 - 2e-6)),
                   above = least_damping(s, UF * (1 + 2e-6));
            CHECK(below > 0 && above < 0);
            printf("Goland 3+3, %s: flutter at %.6f ft/s; modes with the air in the model: "
                   "damping ratio %.3g below, %.3g above\n",
                   theories[c], UF, below, above);
        }
        lg_flutter_free(f);
        lg_system_free(s);
        free(text);
    }
}

/* twist(BEAM, X) is sum_n theta_n psi_n(X/l) with the clamped-free shaft's
 * psi_n = sqrt(2) sin((2n-1) pi xi/2). */
TEST(twist_function)
{
    static const char text[] =
        "param l = 2\n"
        "beam b length = l, mass = 1, EI = 1, support = clamped-free, modes = 2\n"
        "torsion b GJ = 1, inertia = 1, modes = 2\n"
        "output tip = twist(b, l)\n"
        "output third = twist(b, l/3)\n"
        "output moving = twist(b, l*b_1)\n";
    lg_system *s = load(text);
    lg_outputs *o = NULL;
    char *err = NULL;
    CHECK(s && lg_outputs_new(s, &o, &err) == LG_OK);
    if (s && o) {
        double q[4] = {0.25, 0, 0.3, 0.2}, v[3];
        lg_state st = {q, NULL, 0.0};
        CHECK(lg_outputs_eval(o, st, v, &err) == LG_OK);
        double r2 = sqrt(2.0);
        CHECK_NEAR(v[0], r2 * (0.3 * sin(PI / 2) + 0.2 * sin(3 * PI / 2)), 1e-15);
        CHECK_NEAR(v[1], r2 * (0.3 * sin(PI / 6) + 0.2 * sin(3 * PI / 6)), 1e-15);
        CHECK_NEAR(v[2], r2 * (0.3 * sin(PI / 8) + 0.2 * sin(3 * PI / 8)), 1e-15);
    }
    lg_string_free(err);
    lg_outputs_free(o);
    lg_system_free(s);
}

/* --- errors ----------------------------------------------------------------------------
 */

static lg_status flutter_status(const char *text, double U0, double U1, int n,
                                const char *theory, const char *unit)
{
    lg_system *s = load(text);
    if (!s) return LG_ERR_MODEL;
    lg_flutter_run_opts o = lg_flutter_run_default_opts();
    o.speed_min = U0;
    o.speed_max = U1;
    o.nspeeds = n;
    o.theory = theory;
    o.speed_unit = unit;
    lg_flutter *f = NULL;
    char *err = NULL;
    lg_status st = lg_system_flutter(s, &o, &f, &err);
    CHECK((st == LG_OK) == (f != NULL));
    CHECK((st == LG_OK) == (err == NULL));
    lg_string_free(err);
    lg_flutter_free(f);
    lg_system_free(s);
    return st;
}

static lg_status load_status(const char *text)
{
    lg_system *s = NULL;
    char *err = NULL;
    lg_status st = lg_system_load("<test>", text, strlen(text), &s, &err);
    lg_string_free(err);
    lg_system_free(s);
    return st;
}

TEST(errors)
{
    const char *ok = HP_MODEL("air density = rho");
    CHECK(flutter_status(ok, 10, 150, 5, NULL, NULL) == LG_OK);
    CHECK(flutter_status(ok, 10, 150, 5, NULL, "ft/s") == LG_OK);
    CHECK(flutter_status(ok, 150, 10, 5, NULL, NULL) == LG_ERR_USAGE);
    CHECK(flutter_status(ok, 0, 10, 5, NULL, NULL) == LG_ERR_USAGE);
    CHECK(flutter_status(ok, 10, 150, 1, NULL, NULL) == LG_ERR_USAGE);
    CHECK(flutter_status(ok, 10, 150, 5, "vortex", NULL) == LG_ERR_USAGE);
    CHECK(flutter_status(ok, 10, 150, 5, NULL, "kg") == LG_ERR_USAGE);
    CHECK(flutter_status(ok, 10, 150, 5, NULL, "furlong") == LG_ERR_USAGE);
    CHECK(flutter_status("coord x\nkinetic x'^2\npotential x^2\n", 1, 2, 3, NULL, NULL) ==
          LG_ERR_USAGE);
    CHECK(flutter_status(HP_MODEL(""), 10, 150, 5, NULL, NULL) == LG_ERR_USAGE);
    /* the model language */
    CHECK(load_status(HP_MODEL("air density = rho, speed = U, theory = theodorsen")) ==
          LG_ERR_MODEL);
    CHECK(load_status(HP_MODEL("air density = rho\nair density = rho")) == LG_ERR_MODEL);
    CHECK(load_status(HP_MODEL("air density = -rho")) == LG_ERR_MODEL);
    CHECK(load_status(HP_MODEL("air speed = U")) == LG_ERR_MODEL);
    CHECK(load_status(HP_MODEL("air density = rho, theory = potential")) == LG_ERR_MODEL);
    CHECK(load_status(HP_MODEL("airfoil sec plunge = h, pitch = alpha, semichord = b, "
                               "axis = a")) == LG_ERR_MODEL);
    CHECK(load_status(HP_MODEL("airfoil s2 plunge = h', pitch = alpha, semichord = b, "
                               "axis = a")) == LG_ERR_MODEL);
    CHECK(load_status(HP_MODEL("airfoil s2 plunge = h, pitch = alpha, semichord = -b, "
                               "axis = a")) == LG_ERR_MODEL);
    CHECK(load_status(HP_MODEL("airfoil s2 plunge = h, semichord = b, axis = a")) ==
          LG_ERR_MODEL);
    CHECK(load_status(HP_MODEL("torsion sec GJ = 1, inertia = 1, modes = 2")) == LG_ERR_MODEL);
    CHECK(load_status("coord x\nkinetic x'^2\nlifting_surface x semichord = 1, axis = 0\n") ==
          LG_ERR_MODEL);
    CHECK(load_status("param l = 1\nbeam b length = l, mass = 1, EI = 1, support = "
                      "clamped-free, modes = 2\ntorsion b GJ = 1, inertia = 1, modes = 0\n") ==
          LG_ERR_MODEL);
    CHECK(load_status("param l = 1\nbeam b length = l, mass = 1, EI = 1, support = "
                      "clamped-free, modes = 2\ntorsion b GJ = 1, inertia = 1, modes = 2\n"
                      "torsion b GJ = 1, inertia = 1, modes = 2\n") == LG_ERR_MODEL);
    CHECK(load_status("param l = 1\nbeam b length = l, mass = 1, EI = 1, support = "
                      "clamped-free, modes = 2\nlifting_surface b semichord = 1, axis = 0, "
                      "strips = 201\n") == LG_ERR_MODEL);
    /* twist() of a beam without torsion, and off the beam */
    CHECK(load_status("param l = 1\nbeam b length = l, mass = 1, EI = 1, support = "
                      "clamped-free, modes = 2\noutput o = twist(b, l)\n") == LG_ERR_MODEL);
    CHECK(load_status("param l = 1\nbeam b length = l, mass = 1, EI = 1, support = "
                      "clamped-free, modes = 2\ntorsion b GJ = 1, inertia = 1, modes = 2\n"
                      "output o = twist(b, 2*l)\n") == LG_ERR_MODEL);
}

/* Every allocation failure in loading (the lifting statements, the torsion
 * energies, the air's terms and lag coordinates) and in the analysis is a
 * clean LG_ERR_NOMEM (nothing leaks: the sanitizer build checks). */
TEST(allocation_failures)
{
    char *wing = goland_text(2, "", "air density = rho, speed = U, theory = jones");
    const char *texts[2] = {HP_MODEL("air density = rho, speed = U, theory = jones"), wing};
    for (int t = 0; t < 2; t++) {
        int clean = 0, completed = -1;
        for (long n = 0; n < 200000 && completed < 0; n += 1 + n / 50) {
            lg_alloc_fail_after(n);
            lg_system *s = NULL;
            char *err = NULL;
            lg_status st = lg_system_load("<oom>", texts[t], strlen(texts[t]), &s, &err);
            lg_flutter *f = NULL;
            if (st == LG_OK) {
                lg_flutter_run_opts o = lg_flutter_run_default_opts();
                o.speed_min = t ? 300 : 10;
                o.speed_max = t ? 600 : 150;
                o.nspeeds = 7;
                o.theory = "theodorsen";
                st = lg_system_flutter(s, &o, &f, &err);
            }
            lg_alloc_fail_after(-1);
            if (st == LG_OK) completed = (int)n;
            else clean += st == LG_ERR_NOMEM;
            if (!(st == LG_OK || st == LG_ERR_NOMEM || st == LG_ERR_MODEL))
                fprintf(stderr, "allocation %ld: status %d: %s\n", n, (int)st, err ? err : "");
            CHECK(st == LG_OK || st == LG_ERR_NOMEM || st == LG_ERR_MODEL);
            lg_string_free(err);
            lg_flutter_free(f);
            lg_system_free(s);
        }
        CHECK(completed > 0 && clean > 0);
    }
    free(wing);
}

int main(void)
{
    RUN(section_matches_core);
    RUN(section_pk_equals_k);
    RUN(section_divergence_closed_form);
    RUN(goland_matches_hand_assembly);
    RUN(continuation_equals_qz);
    RUN(air_in_time_flutters_where_core_does);
    RUN(wing_lag_coordinates_per_coordinate);
    RUN(wing_air_in_time_matches_flutter);
    RUN(twist_function);
    RUN(errors);
    RUN(allocation_failures);
    return harness_summary();
}
