/* test_beam.c - assumed-modes beams (src/beam.c and the beam statements)
 * against closed forms and independent references:
 *   - roots of the characteristic equations: the published digits, and an
 *     independent bisection on the unscaled equations for n = 1..50;
 *   - the shapes: the textbook cosh/cos form for low modes, orthonormality
 *     and int phi''^2 = b^4 by an independent composite Gauss rule up to
 *     mode 50, the end conditions just inside the ends;
 *   - Example 4 (sine series): omega_n = (n pi/l)^2 sqrt(EI/m), generalized
 *     mass m l/2; Example 5 (normal modes): omega_n = (k_n l)^2
 *     sqrt(EI/(m l^4)) for n = 1..50, generalized mass m l;
 *   - a cantilever with a tip mass (and rotary inertia) against the roots of
 *     its frequency equation, converging as modes are added;
 *   - the static tip deflection P l^3/(3 EI) under a tip load;
 *   - a tapered cantilever against a shooting solution of
 *     (EI w'')'' = m omega^2 w (RK4, independent of the assumed modes);
 *   - Example 3 as a weightless free-free beam with lumped masses: rigid
 *     modes at 0 and the lumped-mass closed forms approached;
 *   - stations X/l that depend on params, the coordinates' order, located
 *     parse errors, and allocation failures.
 */
#include "base/alloc.h"
#include "harness.h"
#include "lagrange.h"
#include "model/beam.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

/* ---------------------------------------------------------------------------
 * Independent references.
 * ------------------------------------------------------------------------- */

/* Bisection to the last bit on [lo, hi] (f changes sign). */
static double bisect(double (*f)(double, const double *), const double *par, double lo,
                     double hi)
{
    double flo = f(lo, par);
    for (int i = 0; i < 200; i++) {
        double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi) break;
        double fm = f(mid, par);
        if ((fm < 0) == (flo < 0)) {
            lo = mid;
            flo = fm;
        } else {
            hi = mid;
        }
    }
    return 0.5 * (lo + hi);
}

/* The unscaled characteristic equations, divided by cosh b only where
 * that keeps them finite: cos b + 1/cosh b (clamped-free), cos b - 1/cosh b
 * (clamped-clamped, free-free), sin b - cos b tanh b (clamped-pinned). */
static double eq_cf(double b, const double *par)
{
    (void)par;
    return cos(b) + 1 / cosh(b);
}
static double eq_cc(double b, const double *par)
{
    (void)par;
    return cos(b) - 1 / cosh(b);
}
static double eq_cp(double b, const double *par)
{
    (void)par;
    return sin(b) - cos(b) * tanh(b);
}

/* Roots refined from the asymptotic values by bisection. */
static double ref_root(lg_beam_support s, int n)
{
    switch (s) {
    case LG_BEAM_CLAMPED_FREE: {
        double a = (2 * n - 1) * PI / 2;
        return bisect(eq_cf, NULL, a - 0.6, a + 0.6);
    }
    case LG_BEAM_CLAMPED_CLAMPED:
    case LG_BEAM_FREE_FREE: {
        double a = (2 * n + 1) * PI / 2;
        return bisect(eq_cc, NULL, a - 0.6, a + 0.6);
    }
    case LG_BEAM_CLAMPED_PINNED: {
        double a = (4 * n + 1) * PI / 4;
        return bisect(eq_cp, NULL, a - 0.3, a + 0.3);
    }
    default: return n * PI;
    }
}

/* An independent rule: composite 5-point Gauss-Legendre (tabulated nodes)
 * over `panels` equal panels of [0, 1]. */
static const double g5x[5] = {-0.90617984593866399280, -0.53846931010568309104, 0.0,
                              0.53846931010568309104, 0.90617984593866399280};
static const double g5w[5] = {0.23692688505618908751, 0.47862867049936646804,
                              0.56888888888888888889, 0.47862867049936646804,
                              0.23692688505618908751};

/* G[m][n] += int phi_m^(d) phi_n^(d), Kahan-compensated. */
static void gram_by_panels(const lg_beam_basis *b, int deriv, int panels, double *G)
{
    int N = lg_beam_basis_count(b);
    double *c = calloc((size_t)(N * N), sizeof *c), *f = malloc((size_t)N * sizeof *f);
    double(*d)[4] = malloc((size_t)N * sizeof *d);
    for (int i = 0; i < N * N; i++) G[i] = 0;
    for (int p = 0; p < panels; p++)
        for (int j = 0; j < 5; j++) {
            double x = (p + 0.5 + 0.5 * g5x[j]) / panels, w = 0.5 * g5w[j] / panels;
            lg_beam_shapes(b, x, d);
            for (int n = 0; n < N; n++) f[n] = d[n][deriv];
            for (int m = 0; m < N; m++)
                for (int n = m; n < N; n++) {
                    double y = w * f[m] * f[n] - c[m * N + n];
                    double t = G[m * N + n] + y;
                    c[m * N + n] = (t - G[m * N + n]) - y;
                    G[m * N + n] = t;
                }
        }
    for (int m = 0; m < N; m++)
        for (int n = 0; n < m; n++) G[m * N + n] = G[n * N + m];
    free(c);
    free(f);
    free(d);
}

/* ---------------------------------------------------------------------------
 * Roots.
 * ------------------------------------------------------------------------- */
TEST(roots_match_the_published_digits)
{
    /* k_n l to 9 significant digits (Blevins, Formulas for natural frequency
     * and mode shape, table 8-1); |error| <= half a unit in the last digit */
    static const double cf[4] = {1.87510407, 4.69409113, 7.85475744, 10.99554073};
    static const double cc[4] = {4.73004074, 7.85320462, 10.9956078, 14.1371655};
    static const double cp[4] = {3.92660231, 7.06858275, 10.2101761, 13.3517688};
    for (int n = 1; n <= 4; n++) {
        CHECK_NEAR(lg_beam_root(LG_BEAM_CLAMPED_FREE, n), cf[n - 1], 5e-9);
        CHECK_NEAR(lg_beam_root(LG_BEAM_FREE_CLAMPED, n), cf[n - 1], 5e-9);
        CHECK_NEAR(lg_beam_root(LG_BEAM_CLAMPED_CLAMPED, n), cc[n - 1], n <= 2 ? 5e-9 : 5e-8);
        CHECK_NEAR(lg_beam_root(LG_BEAM_FREE_FREE, n), cc[n - 1], n <= 2 ? 5e-9 : 5e-8);
        CHECK_NEAR(lg_beam_root(LG_BEAM_CLAMPED_PINNED, n), cp[n - 1], n <= 2 ? 5e-9 : 5e-8);
        CHECK_NEAR(lg_beam_root(LG_BEAM_PINNED_PINNED, n), n * PI, 0);
    }
}

TEST(roots_agree_with_bisection_to_mode_200)
{
    const lg_beam_support s[4] = {LG_BEAM_CLAMPED_FREE, LG_BEAM_CLAMPED_CLAMPED,
                                  LG_BEAM_FREE_FREE, LG_BEAM_CLAMPED_PINNED};
    double worst = 0;
    for (int k = 0; k < 4; k++)
        for (int n = 1; n <= 200; n++) {
            double got = lg_beam_root(s[k], n), want = ref_root(s[k], n);
            CHECK_REL(got, want, 1e-12);
            worst = fmax(worst, fabs(got - want) / want);
            /* the scaled equation's residual is that of rounding b (|g'| <= 2) */
            CHECK(fabs(lg_beam_characteristic(s[k], got)) <= 8 * DBL_EPSILON * got);
        }
    printf("roots n = 1..200: max relative difference from bisection %.2e\n", worst);
    CHECK(isnan(lg_beam_root(LG_BEAM_CLAMPED_FREE, 0)));
}

/* ---------------------------------------------------------------------------
 * Shapes.
 * ------------------------------------------------------------------------- */
TEST(normal_modes_match_the_textbook_form_for_low_modes)
{
    lg_err err = LG_ERR_INIT;
    const lg_beam_support s[3] = {LG_BEAM_CLAMPED_FREE, LG_BEAM_CLAMPED_CLAMPED,
                                  LG_BEAM_FREE_FREE};
    for (int k = 0; k < 3; k++) {
        lg_beam_basis *b = lg_beam_basis_new(s[k], LG_BEAM_NORMAL, 6, &err);
        CHECK(b != NULL);
        if (!b) continue;
        int first = s[k] == LG_BEAM_FREE_FREE ? 2 : 0;
        for (int n = first; n < 6; n++) {
            double B = lg_beam_root(s[k], n - first + 1), d[4];
            double alpha = s[k] == LG_BEAM_CLAMPED_FREE
                               ? (cosh(B) + cos(B)) / (sinh(B) + sin(B))
                               : (cosh(B) - cos(B)) / (sinh(B) - sin(B));
            double sg = s[k] == LG_BEAM_FREE_FREE ? 1 : -1;
            for (int i = 0; i <= 20; i++) {
                double x = i / 20.0, u = B * x;
                /* cosh -+ cos - alpha (sinh -+ sin): exact up to rounding of
                 * its cosh-sized terms, about 1e-16 cosh(B) */
                double f = cosh(u) + sg * cos(u) - alpha * (sinh(u) + sg * sin(u));
                lg_beam_shape(b, n, x, d);
                CHECK_NEAR(d[0], f, 1e-15 * cosh(B) + 1e-13);
            }
        }
        lg_beam_basis_free(b);
    }
}

TEST(cantilever_modes_end_at_plus_minus_two)
{
    /* with (1/l) int f^2 = 1 the clamped-free mode has f(l) = 2 (-1)^(n+1) */
    lg_err err = LG_ERR_INIT;
    lg_beam_basis *b = lg_beam_basis_new(LG_BEAM_CLAMPED_FREE, LG_BEAM_NORMAL, 60, &err);
    double d[4];
    for (int n = 0; n < 60; n++) {
        lg_beam_shape(b, n, 1.0, d);
        CHECK_NEAR(d[0], n % 2 ? -2.0 : 2.0, 1e-13);
    }
    lg_beam_basis_free(b);
}

/* Orthonormality, int phi''_m phi''_n = b^4 delta, and the end conditions
 * just inside the ends (where the exact-end snapping does not act). */
static void check_normal_basis(lg_beam_support s, int N, double *worst0, double *worst2)
{
    lg_err err = LG_ERR_INIT;
    lg_beam_basis *b = lg_beam_basis_new(s, LG_BEAM_NORMAL, N, &err);
    CHECK(b != NULL);
    if (!b) return;
    double *G = malloc((size_t)(N * N) * sizeof *G), *H = malloc((size_t)(N * N) * sizeof *H);
    gram_by_panels(b, 0, 1000, G);
    gram_by_panels(b, 2, 1000, H);
    for (int m = 0; m < N; m++)
        for (int n = 0; n < N; n++) {
            double e0 = fabs(G[m * N + n] - (m == n ? 1.0 : 0.0));
            double bm = lg_beam_basis_beta(b, m), bn = lg_beam_basis_beta(b, n);
            double scale = fmax(bm * bm * bn * bn, 1.0);
            double e2 = fabs(H[m * N + n] - (m == n ? pow(bm, 4) : 0.0)) / scale;
            *worst0 = fmax(*worst0, e0);
            *worst2 = fmax(*worst2, e2);
            CHECK(e0 <= 1e-12);
            CHECK(e2 <= 1e-11);
        }
    const char *ends = lg_beam_support_name(s), *far = strchr(ends, '-') + 1;
    double in = ldexp(1.0, -40), d[4];
    for (int n = 0; n < N; n++) {
        double B = fmax(lg_beam_basis_beta(b, n), 1.0);
        for (int e = 0; e < 2; e++) {
            lg_beam_shape(b, n, e ? 1 - in : in, d);
            char kind = e ? far[0] : ends[0]; /* 'c', 'p' or 'f' */
            /* at a distance 2^-40 the vanishing values are O(B^k 2^-40) */
            double tol = 1e-9;
            if (kind == 'c') CHECK(fabs(d[0]) < tol && fabs(d[1]) / B < tol);
            if (kind == 'p') CHECK(fabs(d[0]) < tol && fabs(d[2]) / (B * B) < tol);
            if (kind == 'f')
                CHECK(fabs(d[2]) / (B * B) < tol && fabs(d[3]) / (B * B * B) < tol);
        }
    }
    free(G);
    free(H);
    lg_beam_basis_free(b);
}

TEST(normal_modes_are_orthonormal_to_mode_50)
{
    const lg_beam_support s[7] = {LG_BEAM_CLAMPED_FREE,   LG_BEAM_FREE_CLAMPED,
                                  LG_BEAM_PINNED_PINNED,  LG_BEAM_CLAMPED_CLAMPED,
                                  LG_BEAM_CLAMPED_PINNED, LG_BEAM_PINNED_CLAMPED,
                                  LG_BEAM_FREE_FREE};
    for (int k = 0; k < 7; k++) {
        double w0 = 0, w2 = 0;
        check_normal_basis(s[k], 50, &w0, &w2);
        printf("%-16s 50 modes: max |int phi_m phi_n - delta| %.1e, "
               "max |int phi_m'' phi_n'' - b^4 delta|/(b_m b_n)^2 %.1e\n",
               lg_beam_support_name(s[k]), w0, w2);
    }
}

TEST(free_free_starts_with_the_rigid_modes)
{
    lg_err err = LG_ERR_INIT;
    lg_beam_basis *b = lg_beam_basis_new(LG_BEAM_FREE_FREE, LG_BEAM_NORMAL, 4, &err);
    double d[4];
    for (int i = 0; i <= 10; i++) {
        double x = i / 10.0;
        lg_beam_shape(b, 0, x, d);
        CHECK(d[0] == 1 && d[1] == 0 && d[2] == 0);
        lg_beam_shape(b, 1, x, d);
        CHECK_NEAR(d[0], sqrt(3.0) * (2 * x - 1), 1e-15);
        CHECK(d[2] == 0);
    }
    CHECK(lg_beam_basis_beta(b, 0) == 0 && lg_beam_basis_beta(b, 1) == 0);
    CHECK_REL(lg_beam_basis_beta(b, 2), 4.730040744862704, 1e-15);
    lg_beam_basis_free(b);
}

TEST(polynomials_are_admissible_and_orthonormal)
{
    lg_err err = LG_ERR_INIT;
    const lg_beam_support s[7] = {LG_BEAM_CLAMPED_FREE,   LG_BEAM_FREE_CLAMPED,
                                  LG_BEAM_PINNED_PINNED,  LG_BEAM_CLAMPED_CLAMPED,
                                  LG_BEAM_CLAMPED_PINNED, LG_BEAM_PINNED_CLAMPED,
                                  LG_BEAM_FREE_FREE};
    for (int k = 0; k < 7; k++) {
        int N = 50;
        lg_beam_basis *b = lg_beam_basis_new(s[k], LG_BEAM_POLYNOMIAL, N, &err);
        CHECK(b != NULL);
        if (!b) continue;
        /* degree-100 polynomials steepen near the ends: 2000 panels */
        double *G = malloc((size_t)(N * N) * sizeof *G), worst = 0;
        gram_by_panels(b, 0, 2000, G);
        for (int i = 0; i < N * N; i++)
            worst = fmax(worst, fabs(G[i] - (i % (N + 1) ? 0 : 1)));
        CHECK(worst < 1e-12);
        /* the stiffness Gram matrix summed by beam.c's rule against ours */
        gram_by_panels(b, 2, 2000, G);
        const double *G2 = lg_beam_basis_gram(b, 2);
        double w2 = 0;
        for (int i = 0; i < N * N; i++) {
            int m = i / N, n = i % N;
            double scale = sqrt(fabs(G2[m * N + m] * G2[n * N + n])) + 1e-300;
            w2 = fmax(w2, fabs(G[i] - G2[i]) / (G2[i] == 0 && G[i] == 0 ? 1 : scale));
        }
        CHECK(w2 < 1e-11);
        printf("%-16s polynomial, 50: max |G0 - I| %.1e, max rel. diff of G2 %.1e\n",
               lg_beam_support_name(s[k]), worst, w2);
        /* geometric conditions hold exactly at the ends */
        const char *ends = lg_beam_support_name(s[k]), *far = strchr(ends, '-') + 1;
        double d[4];
        for (int n = 0; n < N; n++)
            for (int e = 0; e < 2; e++) {
                char kind = e ? far[0] : ends[0];
                lg_beam_shape(b, n, e, d);
                if (kind != 'f') CHECK(d[0] == 0);
                if (kind == 'c') CHECK(d[1] == 0);
            }
        free(G);
        lg_beam_basis_free(b);
    }
    /* clamped-free: phi_1 is a multiple of xi^2, phi_2 of a cubic */
    lg_beam_basis *b = lg_beam_basis_new(LG_BEAM_CLAMPED_FREE, LG_BEAM_POLYNOMIAL, 2, &err);
    double d[4];
    lg_beam_shape(b, 0, 0.5, d);
    CHECK_NEAR(d[0], sqrt(5.0) * 0.25, 1e-15); /* ||xi^2|| = 1/sqrt 5 */
    CHECK_NEAR(d[3], 0, 1e-12);
    lg_beam_basis_free(b);
}

TEST(all_shapes_at_once_equal_one_at_a_time)
{
    lg_err err = LG_ERR_INIT;
    for (int k = 0; k < LG_BEAM_KIND_COUNT_; k++) {
        lg_beam_support s = k == LG_BEAM_SINE ? LG_BEAM_PINNED_PINNED : LG_BEAM_CLAMPED_PINNED;
        lg_beam_basis *b = lg_beam_basis_new(s, (lg_beam_kind)k, 30, &err);
        double all[30][4], one[4];
        for (int i = 0; b && i <= 10; i++) {
            lg_beam_shapes(b, i / 10.0, all);
            for (int n = 0; n < 30; n++) {
                lg_beam_shape(b, n, i / 10.0, one);
                for (int j = 0; j < 4; j++) CHECK(all[n][j] == one[j]);
            }
        }
        lg_beam_basis_free(b);
    }
}

TEST(gauss_rules_are_exact_for_their_degree)
{
    double x[40], w[40];
    for (int n = 1; n <= 40; n++) {
        CHECK(lg_beam_gauss(n, x, w) == 0);
        for (int k = 0; k <= 2 * n - 1; k++) {
            double s = 0;
            for (int i = 0; i < n; i++) s += w[i] * pow(x[i], k);
            CHECK_NEAR(s, 1.0 / (k + 1), 1e-14);
        }
        for (int i = 1; i < n; i++) CHECK(x[i] > x[i - 1]);
    }
    CHECK(lg_beam_gauss(0, x, w) == -1);
}

TEST(bad_bases_are_refused)
{
    lg_err err = LG_ERR_INIT;
    CHECK(lg_beam_basis_new(LG_BEAM_CLAMPED_FREE, LG_BEAM_SINE, 3, &err) == NULL);
    CHECK(strstr(err.msg, "pinned-pinned") != NULL);
    CHECK(lg_beam_basis_new(LG_BEAM_CLAMPED_FREE, LG_BEAM_NORMAL, 0, &err) == NULL);
    CHECK(lg_beam_basis_new(LG_BEAM_CLAMPED_FREE, LG_BEAM_NORMAL, LG_BEAM_MAX_MODES + 1,
                            &err) == NULL);
}

/* ---------------------------------------------------------------------------
 * Through the public API.
 * ------------------------------------------------------------------------- */
static lg_system *load_text(const char *text)
{
    lg_system *s = NULL;
    char *err = NULL;
    lg_status st = lg_system_load("beam.lgr", text, strlen(text), &s, &err);
    if (st != LG_OK) fprintf(stderr, "load failed: %s\n", err ? err : "?");
    lg_string_free(err);
    return s;
}

static lg_modes *modes_of(lg_system *s)
{
    lg_modes *md = NULL;
    char *err = NULL;
    if (s && lg_system_modes(s, NULL, &md, &err) != LG_OK)
        fprintf(stderr, "modes failed: %s\n", err ? err : "?");
    lg_string_free(err);
    return md;
}

/* Loads the model text made by printf-style formatting. */
static lg_system *load(const char *fmt, ...)
{
    char text[4096];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    if (n < 0 || (size_t)n >= sizeof text) return NULL;
    return load_text(text);
}

TEST(example4_sine_series_frequencies_are_exact)
{
    const double EI = 2.0e4, l = 2.0, m = 3.0;
    lg_system *s = load("param EI = %g, l = %g, m = %g\n"
                        "beam a length = l, mass = m, EI = EI, support = pinned-pinned, "
                        "modes = 50, basis = sine\n",
                        EI, l, m);
    lg_modes *md = modes_of(s);
    CHECK(md && lg_modes_nmodes(md) == 50);
    for (int n = 1; md && n <= 50; n++)
        CHECK_REL(lg_modes_omega(md, n - 1), pow(n * PI / l, 2) * sqrt(EI / m), 1e-12);
    const double *M = md ? lg_modes_matrix(md, LG_MATRIX_M) : NULL;
    for (int i = 0; M && i < 50; i++)
        for (int j = 0; j < 50; j++) CHECK(M[i * 50 + j] == (i == j ? m * l / 2 : 0.0));
    lg_modes_free(md);
    lg_system_free(s);
}

TEST(example5_normal_mode_frequencies_to_mode_50)
{
    const double EI = 2.0e4, l = 1.2, m = 3.0;
    lg_system *s = load("param EI = %g, l = %g, m = %g\n"
                        "beam b length = l, mass = m, EI = EI, support = clamped-free, "
                        "modes = 50\n",
                        EI, l, m);
    lg_modes *md = modes_of(s);
    CHECK(md && lg_modes_nmodes(md) == 50);
    double worst = 0;
    for (int n = 1; md && n <= 50; n++) {
        double k = ref_root(LG_BEAM_CLAMPED_FREE, n);
        double want = k * k * sqrt(EI / (m * pow(l, 4)));
        CHECK_REL(lg_modes_omega(md, n - 1), want, 1e-12);
        worst = fmax(worst, fabs(lg_modes_omega(md, n - 1) - want) / want);
    }
    printf("example 5, 50 modes: max relative error of omega_n %.1e\n", worst);
    /* generalized mass m l, exactly diagonal */
    const double *M = md ? lg_modes_matrix(md, LG_MATRIX_M) : NULL;
    for (int i = 0; M && i < 50; i++)
        for (int j = 0; j < 50; j++) CHECK(M[i * 50 + j] == (i == j ? m * l : 0.0));
    lg_modes_free(md);
    /* --set l: the frequencies follow (params stay symbols) */
    char *err = NULL;
    CHECK(lg_system_set_param(s, "l", 2.0, &err) == LG_OK);
    md = modes_of(s);
    double k1 = ref_root(LG_BEAM_CLAMPED_FREE, 1);
    CHECK(md && fabs(lg_modes_omega(md, 0) / (k1 * k1 * sqrt(EI / (m * 16))) - 1) < 1e-12);
    CHECK(lg_system_set_param(s, "l", -1.0, &err) == LG_ERR_USAGE);
    CHECK(err && strstr(err, "not positive"));
    lg_string_free(err);
    lg_modes_free(md);
    lg_system_free(s);
}

/* Tip mass M = mu m l (rotary inertia J = j m l^3): with xi = x/l and
 * w = A (cosh - cos)(b xi) + B (sinh - sin)(b xi) (clamped at 0), the tip
 * conditions w'' = j b^4 w' and w''' = -mu b^4 w at xi = 1.  The published
 * form for j = 0 is 1 + cos b cosh b + b mu (cos b sinh b - sin b cosh b). */
static double tip_det(double b, const double *par)
{
    double mu = par[0], j = par[1], b4 = pow(b, 4);
    double ch = cosh(b), sh = sinh(b), c = cos(b), s = sin(b);
    double C0 = ch - c, C1 = b * (sh + s), C2 = b * b * (ch + c), C3 = b * b * b * (sh - s);
    double S0 = sh - s, S1 = b * (ch - c), S2 = b * b * (sh + s), S3 = b * b * b * (ch + c);
    double r11 = C2 - j * b4 * C1, r12 = S2 - j * b4 * S1;
    double r21 = C3 + mu * b4 * C0, r22 = S3 + mu * b4 * S0;
    return (r11 * r22 - r12 * r21) / (ch * ch * b4 * b);
}

static double tip_published(double b, const double *par)
{
    return 1 + cos(b) * cosh(b) + b * par[0] * (cos(b) * sinh(b) - sin(b) * cosh(b));
}

/* The first root of f by scanning from 0.3 and bisecting. */
static double first_root(double (*f)(double, const double *), const double *par)
{
    double lo = 0.3, flo = f(lo, par);
    for (double b = 0.31; b < 20; b += 0.01) {
        double fb = f(b, par);
        if ((fb < 0) != (flo < 0)) return bisect(f, par, b - 0.01, b);
        flo = fb;
    }
    return NAN;
}

static double tip_mass_omega(int N, double mu, double j, const char *basis)
{
    const double EI = 2.0e4, l = 1.2, m = 3.0;
    lg_system *s = load("param EI = %g, l = %g, m = %g, M = %.17g, J = %.17g\n"
                        "beam b length = l, mass = m, EI = EI, support = clamped-free, "
                        "modes = %d, basis = %s\n"
                        "point tip = (l, w(b, l))\nmass M at tip\n"
                        "kinetic 1/2*J*der(slope(b, l))^2\n",
                        EI, l, m, mu * m * l, j * m * l * l * l, N, basis);
    lg_modes *md = modes_of(s);
    double w = md ? lg_modes_omega(md, 0) : NAN;
    lg_modes_free(md);
    lg_system_free(s);
    return w / sqrt(EI / (m * pow(l, 4))); /* b^2 */
}

TEST(tip_mass_frequency_converges_to_its_equation)
{
    /* Rayleigh-Ritz: from above.  The normal modes converge like N^-3 (the
     * tip mass's inertia load excites mode n like phi_n(1)/b_n^4), the
     * polynomials geometrically; with a rotary inertia the normal modes
     * converge like 1/N, for every one of them has phi'' = 0 at the tip
     * where the exact shape has EI w'' = J omega^2 w'. */
    for (int with_j = 0; with_j < 2; with_j++) {
        double par[2] = {0.5, with_j ? 0.05 : 0.0};
        double b = first_root(with_j ? tip_det : tip_published, par);
        if (!with_j) CHECK_REL(first_root(tip_det, par), b, 1e-12); /* the two agree */
        printf("cantilever, tip mass M = 0.5 m l%s: b^2 = %.12f\n"
               "  modes  normal error  polynomial error\n",
               with_j ? ", J = 0.05 m l^3" : "", b * b);
        double prev = INFINITY, e = 0, ep = 0;
        for (int N = 2; N <= 16; N *= 2) {
            e = tip_mass_omega(N, par[0], par[1], "normal") / (b * b) - 1;
            ep = tip_mass_omega(N, par[0], par[1], "polynomial") / (b * b) - 1;
            printf("  %5d  %12.3e  %16.3e\n", N, e, ep);
            CHECK(e >= -1e-13 && ep >= -1e-13);
            CHECK(e < (with_j ? 0.7 : 1 / 6.0) * prev);
            prev = e;
        }
        CHECK(e < (with_j ? 5e-4 : 3e-6));
        CHECK(fabs(ep) < 1e-12);
    }
}

static double tip_deflection(int N, const char *basis)
{
    const double EI = 2.0e4, l = 1.2, m = 3.0, P = 100;
    lg_system *s = load("param EI = %g, l = %g, m = %g, P = %g\n"
                        "beam b length = l, mass = m, EI = EI, support = clamped-free, "
                        "modes = %d, basis = %s\n"
                        "point tip = (l, w(b, l))\nload (0, P) at tip\n",
                        EI, l, m, P, N, basis);
    lg_modes *md = modes_of(s);
    double w = NAN, x = l;
    char *err = NULL;
    if (md &&
        lg_system_beam_field(s, 0, lg_modes_equilibrium(md), 0, 1, &x, &w, &err) != LG_OK)
        w = NAN;
    lg_string_free(err);
    lg_modes_free(md);
    lg_system_free(s);
    return w / (P * l * l * l / (3 * EI));
}

TEST(static_tip_deflection_approaches_pl3_over_3ei)
{
    printf("static tip deflection / (P l^3/3EI) - 1:\n  modes  normal\n");
    double prev = INFINITY;
    for (int N = 2; N <= 16; N *= 2) {
        double e = 1 - tip_deflection(N, "normal");
        printf("  %5d  %.3e\n", N, -e);
        CHECK(e > 0 && e < prev); /* a stiffer model deflects less */
        prev = e;
    }
    CHECK(prev < 2e-5);
    /* xi^2 and xi^3 hold the exact cubic */
    CHECK_NEAR(tip_deflection(2, "polynomial"), 1, 1e-12);
}

/* ---- tapered cantilever: shooting --------------------------------------- */

/* e(xi) = (1 - c xi)^3, mu(xi) = 1 - c xi (a linear depth taper) */
#define TAPER 0.5
static void taper_rhs(double xi, const double y[4], double lam, double dy[4])
{
    double h = 1 - TAPER * xi;
    dy[0] = y[1];
    dy[1] = y[2] / (h * h * h);
    dy[2] = y[3];
    dy[3] = lam * h * y[0];
}

/* (e w'')(1) and (e w'')'(1) of the solution from a clamped root with
 * (e w'', (e w'')') = (a, b) at xi = 0, by RK4 in 4000 steps. */
static void taper_shoot(double lam, double a, double b, double out[2])
{
    double y[4] = {0, 0, a, b}, k[4][4], t[4];
    int steps = 4000;
    double h = 1.0 / steps;
    for (int i = 0; i < steps; i++) {
        double x = i * h;
        taper_rhs(x, y, lam, k[0]);
        for (int j = 0; j < 4; j++) t[j] = y[j] + 0.5 * h * k[0][j];
        taper_rhs(x + 0.5 * h, t, lam, k[1]);
        for (int j = 0; j < 4; j++) t[j] = y[j] + 0.5 * h * k[1][j];
        taper_rhs(x + 0.5 * h, t, lam, k[2]);
        for (int j = 0; j < 4; j++) t[j] = y[j] + h * k[2][j];
        taper_rhs(x + h, t, lam, k[3]);
        for (int j = 0; j < 4; j++)
            y[j] += h / 6 * (k[0][j] + 2 * k[1][j] + 2 * k[2][j] + k[3][j]);
    }
    out[0] = y[2];
    out[1] = y[3];
}

static double taper_det(double s, const double *par)
{
    (void)par;
    double u[2], v[2], lam = pow(s, 4);
    taper_shoot(lam, 1, 0, u);
    taper_shoot(lam, 0, 1, v);
    return (u[0] * v[1] - u[1] * v[0]) / cosh(s) / cosh(s);
}

/* The first three roots s_k (omega = s_k^2 sqrt(EI0/(m0 l^4))). */
static void taper_reference(double s[3])
{
    int found = 0;
    double prev = taper_det(0.5, NULL);
    for (double x = 0.55; x < 20 && found < 3; x += 0.05) {
        double f = taper_det(x, NULL);
        if ((f < 0) != (prev < 0)) s[found++] = bisect(taper_det, NULL, x - 0.05, x);
        prev = f;
    }
}

TEST(tapered_cantilever_against_shooting)
{
    double s[3] = {NAN, NAN, NAN};
    taper_reference(s);
    const double EI0 = 2.0e4, l = 1.2, m0 = 3.0, unit = sqrt(EI0 / (m0 * pow(l, 4)));
    printf("tapered cantilever (depth 1 - x/2l): reference s^2 = %.10f %.10f %.10f\n"
           "  basis       modes  rel. error of omega_1..3\n",
           s[0] * s[0], s[1] * s[1], s[2] * s[2]);
    const char *bases[2] = {"normal", "polynomial"};
    for (int k = 0; k < 2; k++)
        for (int N = 4; N <= 16; N *= 2) {
            lg_system *sys =
                load("param EI0 = %g, l = %g, m0 = %g\n"
                     "beam b length = l, mass = m0*(1 - 0.5*x/l), EI = EI0*(1 - 0.5*x/l)^3, "
                     "support = clamped-free, modes = %d, basis = %s\n",
                     EI0, l, m0, N, bases[k]);
            lg_modes *md = modes_of(sys);
            double e[3] = {NAN, NAN, NAN};
            for (int i = 0; md && i < 3; i++)
                e[i] = lg_modes_omega(md, i) / (s[i] * s[i] * unit) - 1;
            printf("  %-10s  %5d  %.2e %.2e %.2e\n", bases[k], N, e[0], e[1], e[2]);
            for (int i = 0; i < 3; i++) CHECK(e[i] > -1e-9); /* from above */
            if (N == 16)
                for (int i = 0; i < 3; i++) CHECK(e[i] < (k == 0 ? 1e-6 : 1e-9));
            lg_modes_free(md);
            lg_system_free(sys);
        }
}

/* ---- Example 3: a weightless free-free wing with lumped masses ----------- */

TEST(example3_weightless_free_free_beam_tends_to_the_lumped_answer)
{
    const double EI = 1e6, b = 5, M = 1000, J = 200, m = 100, k = 3 * EI / (b * b * b);
    double sym = sqrt(k / m + 2 * k / M), anti = sqrt(k / m + 2 * k * b * b / J);
    printf("example 3 (free-free, mass = 0): lumped-mass omega = %.10g, %.10g\n"
           "  modes  condensed  rigid omegas  rel. error sym.  rel. error antisym.\n",
           sym, anti);
    double prev_s = INFINITY, prev_a = INFINITY;
    for (int N = 4; N <= 64; N *= 2) {
        lg_system *s =
            load("param EI = %g, b = %g, M = %g, J = %g, m = %g\n"
                 "beam wing length = 2*b, mass = 0, EI = EI, support = free-free, modes = %d\n"
                 "point left = (0, w(wing, 0))\npoint body = (b, w(wing, b))\n"
                 "point right = (2*b, w(wing, 2*b))\n"
                 "mass m at left\nmass M at body\nmass m at right\n"
                 "kinetic 1/2*J*der(slope(wing, b))^2\n",
                 EI, b, M, J, m, N);
        lg_modes *md = modes_of(s);
        CHECK(md && lg_modes_nmodes(md) == 4);
        if (!md) {
            lg_system_free(s);
            continue;
        }
        double es = lg_modes_omega(md, 2) / sym - 1, ea = lg_modes_omega(md, 3) / anti - 1;
        printf("  %5d  %9d  %g %g      %.3e        %.3e\n", N, N - 4, lg_modes_omega(md, 0),
               lg_modes_omega(md, 1), es, ea);
        CHECK(lg_modes_omega(md, 0) == 0 && lg_modes_omega(md, 1) == 0);
        CHECK(es > -1e-12 && es < prev_s && ea > -1e-12 && ea < prev_a);
        prev_s = es;
        prev_a = ea;
        lg_modes_free(md);
        lg_system_free(s);
    }
    /* the symmetric mode converges fast; the antisymmetric one, which bends
     * the wing under the fuselage's rolling moment, like 1/N (its slope
     * series decays like 1/n^2) */
    CHECK(prev_s < 1e-5);
    CHECK(prev_a < 0.015);
}

/* ---- a load that depends on the deflection ------------------------------ */

TEST(elastic_foundation_adds_k_over_m_to_omega_squared)
{
    /* beam_load -k w(b, x): a Winkler foundation.  With orthonormal modes
     * it adds k l to every diagonal stiffness, so omega_n^2 =
     * (EI b_n^4/l^4 + k)/m exactly; w(b, x) at the symbolic station x is
     * the shapes written out, sampled by the load's quadrature. */
    const double EI = 2.0e4, l = 1.2, m = 3.0, k = 5e5;
    lg_system *s = load("param EI = %g, l = %g, m = %g, k = %g\n"
                        "beam b length = l, mass = m, EI = EI, support = clamped-free, "
                        "modes = 8\nbeam_load b: -k*w(b, x)\n",
                        EI, l, m, k);
    lg_modes *md = modes_of(s);
    for (int n = 1; md && n <= 8; n++) {
        double B = ref_root(LG_BEAM_CLAMPED_FREE, n);
        CHECK_REL(lg_modes_omega(md, n - 1), sqrt((EI * pow(B / l, 4) + k) / m), 1e-12);
    }
    const double *K = md ? lg_modes_matrix(md, LG_MATRIX_K) : NULL;
    for (int i = 0; K && i < 8; i++)
        for (int j = 0; j < 8; j++)
            if (i != j) CHECK(K[i * 8 + j] == 0); /* orthogonality: exact zeros */
    lg_modes_free(md);
    lg_system_free(s);
}

/* ---- stations, outputs, order, errors ------------------------------------ */

TEST(stations_that_depend_on_params_follow_set)
{
    lg_system *s =
        load("param l = 2, d = 0.5, m = 1, EI = 1\n"
             "beam b length = l, mass = m, EI = EI, support = clamped-free, modes = 3\n"
             "output wd = w(b, d)\noutput sd = slope(b, d)\noutput tip = w(b, l)\n");
    CHECK(s && lg_system_noutputs(s) == 3);
    if (!s) return;
    CHECK_STR(lg_system_output_name(s, 0), "wd");
    double q[3] = {0.3, -0.2, 0.1}, want[2], x;
    char *err = NULL;
    for (int pass = 0; pass < 2; pass++) {
        lg_outputs *o = NULL;
        double got[3];
        CHECK(lg_outputs_new(s, &o, &err) == LG_OK);
        CHECK(lg_outputs_eval(o, (lg_state){q, NULL, 0}, got, &err) == LG_OK);
        x = pass ? 1.7 : 0.5;
        CHECK(lg_system_beam_field(s, 0, q, 0, 1, &x, &want[0], &err) == LG_OK);
        CHECK(lg_system_beam_field(s, 0, q, 1, 1, &x, &want[1], &err) == LG_OK);
        CHECK_NEAR(got[0], want[0], 1e-14);
        CHECK_NEAR(got[1], want[1], 1e-14);
        CHECK_NEAR(got[2], 2 * (q[0] - q[1] + q[2]), 1e-14); /* phi_n(1) = +-2 */
        lg_outputs_free(o);
        CHECK(lg_system_set_param(s, "d", 1.7, &err) == LG_OK);
    }
    x = 2.5;
    CHECK(lg_system_beam_field(s, 0, q, 0, 1, &x, want, &err) == LG_ERR_USAGE);
    lg_string_free(err);
    lg_system_free(s);
}

TEST(beam_coordinates_come_after_every_coord)
{
    lg_system *s =
        load("param l = 1\n"
             "beam b length = l, mass = 1, EI = 1, support = pinned-pinned, modes = 2\n"
             "coord z\nkinetic 1/2*z'^2\npotential 1/2*4*z^2\n"
             "beam c length = 2, mass = 1, EI = 1, support = clamped-clamped, modes = 3\n"
             "coord y\nkinetic 1/2*y'^2\npotential 1/2*9*y^2\n"
             "init b_2 = 0.25, y = 1\nforce b_1: 1\n");
    CHECK(s && lg_system_ncoords(s) == 7);
    if (!s) return;
    const char *want[7] = {"z", "y", "b_1", "b_2", "c_1", "c_2", "c_3"};
    for (int k = 0; k < 7; k++) CHECK_STR(lg_system_coord_name(s, k), want[k]);
    CHECK(lg_system_nbeams(s) == 2 && lg_system_beam_first_coord(s, 1) == 4);
    CHECK(lg_system_beam_nmodes(s, 0) == 2 && lg_system_beam_length(s, 1) == 2);
    /* init and force followed their coordinates */
    double M[49], f[49], q[7] = {0};
    char *err = NULL;
    CHECK(lg_system_eval(s, (lg_state){q, NULL, 0}, M, f, &err) == LG_OK);
    CHECK(f[2] == 1 && f[0] == 0 && f[1] == 0);
    lg_modes *md = modes_of(s);
    CHECK(md && lg_modes_equilibrium(md)[2] != 0);
    lg_modes_free(md);
    lg_string_free(err);
    lg_system_free(s);
}

static void expect_error(const char *text, const char *where, const char *what)
{
    lg_system *s = NULL;
    char *err = NULL;
    lg_status st = lg_system_load("bad.lgr", text, strlen(text), &s, &err);
    CHECK(st == LG_ERR_MODEL);
    bool ok = err && strstr(err, where) && strstr(err, what);
    if (!ok)
        fprintf(stderr, "for:\n%s\nwanted %s ... %s, got:\n%s\n", text, where, what,
                err ? err : "(none)");
    CHECK(ok);
    lg_string_free(err);
    lg_system_free(s);
}

#define BEAM "beam b length = 1, mass = 1, EI = 1, support = clamped-free, modes = 2"

TEST(beam_errors_are_located)
{
    expect_error("beam b length = 1, mass = 1, EI = 1, modes = 2\n",
                 "bad.lgr:1:6:", "has no support");
    expect_error("beam b length = 1, mass = 1, EI = 1, support = clamped-hinged, modes = 2\n",
                 "bad.lgr:1:48:", "expected a support");
    expect_error("beam b length = 1, mass = 1, EI = 1, support = clamped-free, modes = 2, "
                 "basis = sine\n",
                 "bad.lgr:1:81:", "pinned-pinned beam only");
    expect_error("beam b length = 1, mass = 1, EI = 1, support = clamped-free, modes = 2.5\n",
                 "bad.lgr:1:70:", "whole number");
    expect_error("beam b length = 0, mass = 1, EI = 1, support = clamped-free, modes = 2\n",
                 "bad.lgr:1:17:", "must be positive");
    expect_error("beam b length = 1, mass = 1, mass = 2\n", "bad.lgr:1:30:", "already given");
    expect_error(
        "param x = 1\nbeam b length = 1, mass = 1 + x, EI = 1, support = clamped-free, "
        "modes = 2\n",
        "bad.lgr:2:31:", "x is the position along the beam");
    expect_error("coord q\nbeam b length = 1, mass = q, EI = 1, support = clamped-free, "
                 "modes = 2\n",
                 "bad.lgr:2:27:", "may use only numbers, x");
    expect_error(BEAM "\ncoord q\nkinetic w(q, 1)*q'^2\n", "bad.lgr:3:11:", "not a beam");
    expect_error(BEAM "\ncoord q\nkinetic w(b, 2)*q'^2\n", "bad.lgr:3:14:", "not on the beam");
    expect_error(BEAM "\nkinetic w(b, b_1')*b_1'^2\n",
                 "bad.lgr:2:14:", "depends on a velocity");
    expect_error("coord b_2\n" BEAM "\n", "bad.lgr:2:6:", "'b_2' is already declared");
    expect_error(BEAM "\nparam b_1 = 3\n", "bad.lgr:2:7:", "already declared");
    expect_error(BEAM "\nbeam_load c: 1\n", "bad.lgr:2:11:", "unknown beam");
    expect_error(BEAM "\nkinetic b\n", "bad.lgr:2:9:", "is a beam");
    expect_error(BEAM "\nparam p = w(b, 1)\n", "bad.lgr:2:11:", "may use only numbers");
    expect_error("coord q\nkinetic w(b, 1)*q'^2\n",
                 "bad.lgr:2:9:", "w() needs a beam declared");
}

TEST(allocation_failures_are_clean)
{
    const char *text = "param l = 1.2, m = 3, EI = 2e4, M = 1, p = 5\n"
                       "beam b length = l, mass = m*(1 - x/(2*l)), EI = EI, "
                       "support = clamped-free, modes = 3\n"
                       "point tip = (l, w(b, l))\nmass M at tip\n"
                       "beam_load b: p*x/l*sin(t)\noutput tw = slope(b, l/2)\n";
    int ok = 0, nomem = 0;
    for (long n = 0; n < 4000; n += 7) {
        lg_system *s = NULL;
        char *err = NULL;
        lg_alloc_fail_after(n);
        lg_status st = lg_system_load("oom.lgr", text, strlen(text), &s, &err);
        lg_alloc_fail_after(-1);
        CHECK(st == LG_OK || st == LG_ERR_NOMEM);
        ok += st == LG_OK;
        nomem += st == LG_ERR_NOMEM;
        lg_string_free(err);
        lg_system_free(s);
    }
    CHECK(ok > 0 && nomem > 0);
}

int main(void)
{
    RUN(roots_match_the_published_digits);
    RUN(roots_agree_with_bisection_to_mode_200);
    RUN(normal_modes_match_the_textbook_form_for_low_modes);
    RUN(cantilever_modes_end_at_plus_minus_two);
    RUN(normal_modes_are_orthonormal_to_mode_50);
    RUN(free_free_starts_with_the_rigid_modes);
    RUN(polynomials_are_admissible_and_orthonormal);
    RUN(all_shapes_at_once_equal_one_at_a_time);
    RUN(gauss_rules_are_exact_for_their_degree);
    RUN(bad_bases_are_refused);
    RUN(example4_sine_series_frequencies_are_exact);
    RUN(example5_normal_mode_frequencies_to_mode_50);
    RUN(tip_mass_frequency_converges_to_its_equation);
    RUN(static_tip_deflection_approaches_pl3_over_3ei);
    RUN(tapered_cantilever_against_shooting);
    RUN(example3_weightless_free_free_beam_tends_to_the_lumped_answer);
    RUN(elastic_foundation_adds_k_over_m_to_omega_squared);
    RUN(stations_that_depend_on_params_follow_set);
    RUN(beam_coordinates_come_after_every_coord);
    RUN(beam_errors_are_located);
    RUN(allocation_failures_are_clean);
    return harness_summary();
}
