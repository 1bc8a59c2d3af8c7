/* test_eigen.c - modes against closed forms and independent checks. */
#include "../harness.h"
#include "num/eigen.h"

#include <complex.h>
#include <stdlib.h>

#define PI 3.14159265358979323846

static double *zeros(int n) { return calloc((size_t)n * (size_t)n, sizeof(double)); }

/* Chain of N equal masses m and springs k; first spring to ground when
 * grounded (fixed-free), none when free-free. */
static void chain(int N, double m, double k, bool grounded, double *M, double *K)
{
    for (int i = 0; i < N; i++) {
        M[i * N + i] = m;
        double kd = 0.0;
        if (i > 0 || grounded) kd += k;
        if (i + 1 < N) {
            kd += k;
            K[i * N + i + 1] = K[(i + 1) * N + i] = -k;
        }
        K[i * N + i] = kd;
    }
}

static double fixed_free_omega(int N, double m, double k, int j) /* j = 1..N */
{
    return 2.0 * sqrt(k / m) * sin((2.0 * j - 1.0) * PI / (2.0 * (2.0 * N + 1.0)));
}

/* The entry of largest magnitude is positive (the contract's sign rule). */
static bool dominant_positive(const double *phi, int n)
{
    int p = 0;
    for (int i = 1; i < n; i++)
        if (fabs(phi[i]) > fabs(phi[p]) * (1.0 + 1e-8)) p = i;
    return phi[p] > 0.0;
}

/* max_i |(K phi - omega^2 M phi)_i| / (max|K| max|phi|): an independent
 * residual of the undamped eigen-equation. */
static double eig_residual(int n, const double *M, const double *K, const lg_eig_mode *md)
{
    double w2 = md->eig_re, worst = 0.0, kmax = 0.0, pmax = 0.0;
    for (int i = 0; i < n * n; i++) kmax = fmax(kmax, fabs(K[i]));
    for (int i = 0; i < n; i++) pmax = fmax(pmax, fabs(md->shape[i]));
    for (int i = 0; i < n; i++) {
        double r = 0.0;
        for (int j = 0; j < n; j++) r += (K[i * n + j] - w2 * M[i * n + j]) * md->shape[j];
        worst = fmax(worst, fabs(r));
    }
    return worst / (kmax * pmax);
}

static void check_fixed_free(int N, double m, double k, lg_eig_method method, int nlowest,
                             lg_eig_method expect)
{
    double *M = zeros(N), *K = zeros(N);
    CHECK(M && K);
    if (!M || !K) return;
    chain(N, m, k, true, M, K);
    lg_eig_opts o = lg_eig_default_opts();
    o.method = method;
    o.nlowest = nlowest;
    lg_eig_result r;
    lg_err err = LG_ERR_INIT;
    int st = lg_eig_solve(N, M, NULL, K, &o, &r, &err);
    CHECK(st == LG_EIG_OK);
    if (st != LG_EIG_OK) {
        fprintf(stderr, "  %s\n", err.msg);
        goto done;
    }
    CHECK(r.method == expect);
    CHECK(r.nmodes == (nlowest ? nlowest : N));
    if (r.nmodes != (nlowest ? nlowest : N)) goto done;
    CHECK(!r.damped && r.ncondensed == 0);
    CHECK(r.ortho_residual < 1e-10);
    double worst = 0.0, worst_mass = 0.0, worst_stiff = 0.0;
    int bad_sign = 0;
    for (int j = 0; j < r.nmodes; j++) {
        double exact = fixed_free_omega(N, m, k, j + 1);
        worst = fmax(worst, fabs(r.modes[j].omega - exact) / exact);
        worst_mass = fmax(worst_mass, fabs(r.modes[j].gen_mass - 1.0));
        worst_stiff =
            fmax(worst_stiff, fabs(r.modes[j].gen_stiff - exact * exact) / (exact * exact));
        bad_sign += !dominant_positive(r.modes[j].shape, N);
        CHECK(!r.modes[j].rigid && !r.modes[j].unstable);
        CHECK(r.modes[j].damping_ratio == 0.0);
    }
    CHECK(worst < 1e-9);
    CHECK(worst_mass < 1e-10);
    CHECK(worst_stiff < 2e-9);
    CHECK(bad_sign == 0);
    CHECK_REL(r.modes[0].freq_hz, r.modes[0].omega / (2 * PI), 1e-15);
    if (worst >= 1e-9 || worst_mass >= 1e-10 || worst_stiff >= 2e-9)
        fprintf(stderr, "  %s N=%d: omega rel %g, mass %g, stiff %g\n",
                lg_eig_method_name(method), N, worst, worst_mass, worst_stiff);
    /* the lowest mode of a fixed-free chain: all entries one sign, growing to the tip */
    for (int i = 1; i < N; i++) CHECK(r.modes[0].shape[i] > r.modes[0].shape[i - 1]);
done:
    lg_eig_result_free(&r);
    free(M);
    free(K);
}

TEST(fixed_free_chain_500_dense)
{
    check_fixed_free(500, 2.0, 50.0, LG_EIG_DENSE, 0, LG_EIG_DENSE);
}

TEST(fixed_free_chain_500_banded)
{
    check_fixed_free(500, 2.0, 50.0, LG_EIG_BANDED, 0, LG_EIG_BANDED);
}

TEST(fixed_free_chain_500_auto_is_tridiagonal)
{
    check_fixed_free(500, 2.0, 50.0, LG_EIG_AUTO, 0, LG_EIG_TRIDIAGONAL);
}

TEST(fixed_free_chain_lowest_10_each_method)
{
    check_fixed_free(300, 1.0, 1.0, LG_EIG_DENSE, 10, LG_EIG_DENSE);
    check_fixed_free(300, 1.0, 1.0, LG_EIG_BANDED, 10, LG_EIG_BANDED);
    check_fixed_free(300, 1.0, 1.0, LG_EIG_TRIDIAGONAL, 10, LG_EIG_TRIDIAGONAL);
}

/* The state-space pencil on an undamped chain reproduces the closed form,
 * with damping ratio exactly 0 after the noise snap. */
TEST(fixed_free_chain_through_state_space)
{
    int N = 20;
    double *M = zeros(N), *K = zeros(N);
    chain(N, 3.0, 12.0, true, M, K);
    lg_eig_opts o = lg_eig_default_opts();
    o.method = LG_EIG_STATE_SPACE;
    lg_eig_result r;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_eig_solve(N, M, NULL, K, &o, &r, &err) == LG_EIG_OK);
    CHECK(r.method == LG_EIG_STATE_SPACE && r.nmodes == N);
    for (int j = 0; j < r.nmodes && j < N; j++) {
        CHECK_REL(r.modes[j].omega, fixed_free_omega(N, 3.0, 12.0, j + 1), 1e-10);
        CHECK(r.modes[j].damping_ratio == 0.0 && !r.modes[j].unstable);
    }
    lg_eig_result_free(&r);
    free(M);
    free(K);
}

/* 2-dof, non-diagonal (consistent-like) mass: det(K - lambda M) = 0 is
 * 1.75 lambda^2 - 6 lambda + 2 = 0 for M = [[2, .5], [.5, 1]], K = [[3, -1], [-1, 1]]. */
TEST(two_dof_against_characteristic_equation)
{
    const double M[4] = {2, 0.5, 0.5, 1}, K[4] = {3, -1, -1, 1};
    double disc = sqrt(36.0 - 4 * 1.75 * 2);
    double l1 = (6.0 - disc) / 3.5, l2 = (6.0 + disc) / 3.5;
    static const lg_eig_method methods[] = {LG_EIG_DENSE, LG_EIG_BANDED};
    for (int t = 0; t < 2; t++) {
        lg_eig_opts o = lg_eig_default_opts();
        o.method = methods[t];
        lg_eig_result r;
        lg_err err = LG_ERR_INIT;
        CHECK(lg_eig_solve(2, M, NULL, K, &o, &r, &err) == LG_EIG_OK);
        CHECK(r.nmodes == 2 && r.method == methods[t] && r.halfband == 1);
        if (r.nmodes != 2) continue;
        CHECK_REL(r.modes[0].omega, sqrt(l1), 1e-13);
        CHECK_REL(r.modes[1].omega, sqrt(l2), 1e-13);
        for (int j = 0; j < r.nmodes; j++) {
            const double *p = r.modes[j].shape;
            double lam = j == 0 ? l1 : l2;
            /* first row of (K - lambda M) phi = 0 fixes the ratio p1 / p0 */
            CHECK_REL(p[1] / p[0], (3 - 2 * lam) / (1 + 0.5 * lam), 1e-12);
            double mass = 2 * p[0] * p[0] + 2 * 0.5 * p[0] * p[1] + p[1] * p[1];
            CHECK_NEAR(mass, 1.0, 1e-13);
            CHECK_NEAR(r.modes[j].gen_mass, 1.0, 1e-13);
            CHECK_REL(r.modes[j].gen_stiff, lam, 1e-12);
            CHECK(dominant_positive(p, 2));
        }
        CHECK(r.ortho_residual < 1e-14);
        lg_eig_result_free(&r);
    }
}

/* Free-free chain: omega_j = 2 sqrt(k/m) sin(j pi / (2N)), j = 0..N-1; the
 * rigid mode exactly 0 with the uniform shape 1/sqrt(N m). */
TEST(free_free_chain_rigid_mode)
{
    static const lg_eig_method methods[] = {LG_EIG_AUTO, LG_EIG_DENSE, LG_EIG_BANDED};
    int N = 40;
    double m = 1.5, k = 6.0;
    double *M = zeros(N), *K = zeros(N);
    chain(N, m, k, false, M, K);
    for (int t = 0; t < 3; t++) {
        lg_eig_opts o = lg_eig_default_opts();
        o.method = methods[t];
        lg_eig_result r;
        lg_err err = LG_ERR_INIT;
        CHECK(lg_eig_solve(N, M, NULL, K, &o, &r, &err) == LG_EIG_OK);
        CHECK(r.nmodes == N);
        if (r.nmodes != N) continue;
        CHECK(r.modes[0].omega == 0.0);
        CHECK(r.modes[0].eig_re == 0.0);
        CHECK(r.modes[0].rigid && !r.modes[0].unstable);
        for (int i = 0; i < N; i++) CHECK_NEAR(r.modes[0].shape[i], 1.0 / sqrt(N * m), 1e-12);
        for (int j = 1; j < N; j++) {
            CHECK(!r.modes[j].rigid);
            CHECK_REL(r.modes[j].omega, 2 * sqrt(k / m) * sin(j * PI / (2.0 * N)), 1e-11);
        }
        CHECK(r.ortho_residual < 1e-10);
        lg_eig_result_free(&r);
    }
    free(M);
    free(K);
}

/* m x'' + c x' + k x = 0: omega = sqrt(k/m), zeta = c / (2 sqrt(k m)). */
TEST(damped_single_oscillator)
{
    const double m = 2.0, c = 3.0, k = 50.0;
    lg_eig_result r;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_eig_solve(1, &m, &c, &k, NULL, &r, &err) == LG_EIG_OK);
    CHECK(r.damped && r.method == LG_EIG_STATE_SPACE && r.nmodes == 1);
    CHECK_STR(err.msg, "");
    if (r.nmodes != 1) return;
    double wn = sqrt(k / m), zeta = c / (2 * sqrt(k * m));
    CHECK_REL(r.modes[0].omega, wn, 1e-12);
    CHECK_REL(r.modes[0].damping_ratio, zeta, 1e-12);
    CHECK_REL(r.modes[0].eig_re, -zeta * wn, 1e-12);
    CHECK_REL(r.modes[0].eig_im, wn * sqrt(1 - zeta * zeta), 1e-12);
    CHECK(r.modes[0].shape[0] == 1.0);
    CHECK(!r.modes[0].unstable && !r.modes[0].rigid);
    CHECK_REL(r.modes[0].gen_mass, m, 1e-15);
    CHECK_REL(r.modes[0].gen_stiff, k, 1e-15);
    lg_eig_result_free(&r);
}

/* Overdamped: two real roots of m l^2 + c l + k, both listed, ratio +1. */
TEST(overdamped_single_oscillator_lists_both_real_roots)
{
    const double m = 1.0, c = 10.0, k = 9.0; /* roots -1 and -9 */
    lg_eig_result r;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_eig_solve(1, &m, &c, &k, NULL, &r, &err) == LG_EIG_OK);
    CHECK(r.nmodes == 2);
    if (r.nmodes == 2) {
        CHECK_REL(r.modes[0].omega, 1.0, 1e-13);
        CHECK_REL(r.modes[1].omega, 9.0, 1e-13);
        CHECK(r.modes[0].damping_ratio == 1.0 && r.modes[1].damping_ratio == 1.0);
        CHECK(r.modes[0].eig_im == 0.0 && r.modes[1].eig_im == 0.0);
        CHECK_REL(r.modes[0].eig_re, -1.0, 1e-13);
    }
    lg_eig_result_free(&r);
}

/* Coefficients (ascending) of det(l^2 M + l C + K) for 2 x 2 matrices. */
static void char_poly_2x2(const double *M, const double *C, const double *K, double p[5])
{
    double a[2][2][3];
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) {
            a[i][j][0] = K[2 * i + j];
            a[i][j][1] = C[2 * i + j];
            a[i][j][2] = M[2 * i + j];
        }
    for (int d = 0; d < 5; d++) p[d] = 0.0;
    for (int u = 0; u < 3; u++)
        for (int v = 0; v < 3; v++)
            p[u + v] += a[0][0][u] * a[1][1][v] - a[0][1][u] * a[1][0][v];
}

static double poly_residual(const double p[5], double complex l)
{
    double complex s = 0.0, pw = 1.0;
    double scale = 0.0;
    for (int d = 0; d < 5; d++) {
        s += p[d] * pw;
        scale += fabs(p[d]) * cabs(pw);
        pw *= l;
    }
    return cabs(s) / scale;
}

/* Damped 2-dof: each eigenvalue is a root of det(l^2 M + l C + K) and the
 * four roots (two conjugate pairs) satisfy Vieta's relations. */
TEST(damped_two_dof_against_determinant)
{
    const double M[4] = {2, 0, 0, 1};
    const double C[4] = {0.4, -0.1, -0.1, 0.1};
    const double K[4] = {30, -10, -10, 10};
    double p[5];
    char_poly_2x2(M, C, K, p);
    lg_eig_result r;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_eig_solve(2, M, C, K, NULL, &r, &err) == LG_EIG_OK);
    CHECK(r.nmodes == 2 && r.damped);
    if (r.nmodes != 2) return;
    double complex l1 = r.modes[0].eig_re + I * r.modes[0].eig_im;
    double complex l2 = r.modes[1].eig_re + I * r.modes[1].eig_im;
    CHECK(poly_residual(p, l1) < 1e-14);
    CHECK(poly_residual(p, l2) < 1e-14);
    /* product of the four roots = p0/p4, their sum = -p3/p4 */
    CHECK_REL(cabs(l1) * cabs(l1) * cabs(l2) * cabs(l2), p[0] / p[4], 1e-13);
    CHECK_REL(2 * creal(l1) + 2 * creal(l2), -p[3] / p[4], 1e-12);
    CHECK(r.modes[0].omega < r.modes[1].omega);
    for (int j = 0; j < 2; j++) {
        CHECK(r.modes[j].eig_im > 0.0);
        CHECK_REL(r.modes[j].omega, cabs(j ? l2 : l1), 1e-15);
        CHECK_REL(r.modes[j].damping_ratio, -r.modes[j].eig_re / r.modes[j].omega, 1e-15);
        CHECK(r.modes[j].damping_ratio > 0.0 && !r.modes[j].unstable);
        const double *s = r.modes[j].shape;
        CHECK(fmax(fabs(s[0]), fabs(s[1])) == 1.0);
        /* the null vector of A(l) = l^2 M + l C + K is (-a01, a00); scaled so
         * its larger entry is 1, its real part is the contract's shape (the
         * damping is not proportional, so the phase matters) */
        double complex l = j ? l2 : l1, a[4];
        for (int e = 0; e < 4; e++) a[e] = l * l * M[e] + l * C[e] + K[e];
        double complex v[2] = {-a[1], a[0]};
        double complex piv = cabs(v[0]) >= cabs(v[1]) ? v[0] : v[1];
        CHECK_NEAR(s[0], creal(v[0] / piv), 1e-10);
        CHECK_NEAR(s[1], creal(v[1] / piv), 1e-10);
        CHECK(fabs(cimag(v[1] / piv)) + fabs(cimag(v[0] / piv)) > 1e-3); /* really complex */
    }
    lg_eig_result_free(&r);
}

/* Negative stiffness (an inverted pendulum): omega = -sqrt(|omega^2|), flagged. */
TEST(unstable_negative_stiffness)
{
    const double M[4] = {1, 0, 0, 4}, K[4] = {-4, 0, 0, 36};
    lg_eig_result r;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_eig_solve(2, M, NULL, K, NULL, &r, &err) == LG_EIG_OK);
    CHECK(r.nmodes == 2);
    if (r.nmodes != 2) return;
    CHECK_REL(r.modes[0].omega, -2.0, 1e-14);
    CHECK(r.modes[0].unstable && !r.modes[0].rigid);
    CHECK_REL(r.modes[0].eig_re, -4.0, 1e-14);
    CHECK_REL(r.modes[0].freq_hz, -2.0 / (2 * PI), 1e-14);
    CHECK_REL(r.modes[1].omega, 3.0, 1e-14);
    CHECK(!r.modes[1].unstable);
    CHECK_NEAR(r.modes[0].shape[0], 1.0, 1e-15);
    CHECK_NEAR(r.modes[1].shape[1], 0.5, 1e-15); /* 4 * 0.5^2 = 1 */
    lg_eig_result_free(&r);
}

/* q1 (m1) -k1- q2 (massless) -k2- q3 (m3), free: the middle node condenses
 * to springs in series, k_eq = k1 k2 / (k1 + k2): a rigid mode and
 * omega^2 = k_eq (1/m1 + 1/m3); q2 = (k1 q1 + k2 q3) / (k1 + k2). */
TEST(singular_mass_massless_middle_node)
{
    const double m1 = 2.0, m3 = 3.0, k1 = 40.0, k2 = 10.0;
    const double M[9] = {m1, 0, 0, 0, 0, 0, 0, 0, m3};
    const double K[9] = {k1, -k1, 0, -k1, k1 + k2, -k2, 0, -k2, k2};
    double keq = k1 * k2 / (k1 + k2);
    lg_eig_result r;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_eig_solve(3, M, NULL, K, NULL, &r, &err) == LG_EIG_OK);
    CHECK(r.ncondensed == 1 && r.nmodes == 2);
    if (r.nmodes != 2) return;
    CHECK(r.modes[0].omega == 0.0 && r.modes[0].rigid);
    for (int i = 0; i < 3; i++) CHECK_NEAR(r.modes[0].shape[i], 1.0 / sqrt(m1 + m3), 1e-14);
    CHECK_REL(r.modes[1].omega, sqrt(keq * (1 / m1 + 1 / m3)), 1e-13);
    const double *p = r.modes[1].shape;
    CHECK_REL(p[1], (k1 * p[0] + k2 * p[2]) / (k1 + k2), 1e-13);
    CHECK_REL(p[0] / p[2], -m3 / m1, 1e-13); /* momentum balance */
    CHECK_NEAR(m1 * p[0] * p[0] + m3 * p[2] * p[2], 1.0, 1e-14);
    CHECK_NEAR(r.modes[1].gen_mass, 1.0, 1e-14);
    CHECK_REL(r.modes[1].gen_stiff, keq * (1 / m1 + 1 / m3), 1e-13);
    CHECK(r.ortho_residual < 1e-14);
    lg_eig_result_free(&r);
}

/* T = 1/2 m (x' + y')^2: M is singular but has no zero row.  With V =
 * 1/2 k1 x^2 + 1/2 k2 y^2 the massless direction minimizes V at fixed
 * u = x + y: omega^2 = k1 k2 / ((k1 + k2) m), x / y = k2 / k1. */
TEST(singular_mass_rotated_null_space)
{
    const double m = 2.0, k1 = 3.0, k2 = 6.0;
    const double M[4] = {m, m, m, m}, K[4] = {k1, 0, 0, k2};
    lg_eig_result r;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_eig_solve(2, M, NULL, K, NULL, &r, &err) == LG_EIG_OK);
    CHECK(r.ncondensed == 1 && r.nmodes == 1);
    CHECK_STR(err.msg, "");
    if (r.nmodes != 1) return;
    CHECK_REL(r.modes[0].omega, sqrt(k1 * k2 / ((k1 + k2) * m)), 1e-13);
    const double *p = r.modes[0].shape;
    CHECK_REL(p[0] / p[1], k2 / k1, 1e-13);
    CHECK_NEAR(m * (p[0] + p[1]) * (p[0] + p[1]), 1.0, 1e-13);
    CHECK(dominant_positive(p, 2));
    lg_eig_result_free(&r);
}

TEST(neither_inertia_nor_stiffness_names_the_coordinate)
{
    const double M[9] = {1, 0, 0, 0, 1, 0, 0, 0, 0}, K[9] = {2, -1, 0, -1, 1, 0, 0, 0, 0};
    const char *names[3] = {"q1", "q2", "q3"};
    lg_eig_opts o = lg_eig_default_opts();
    o.names = names;
    lg_eig_result r;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_eig_solve(3, M, NULL, K, &o, &r, &err) == LG_EIG_EDEGENERATE);
    CHECK_STR(err.msg, "coordinate 'q3' has neither inertia nor stiffness");
    CHECK(r.nmodes == 0 && r.modes == NULL);
    lg_err_clear(&err);
    CHECK(lg_eig_solve(3, M, NULL, K, NULL, &r, &err) == LG_EIG_EDEGENERATE);
    CHECK_STR(err.msg, "coordinate 3 has neither inertia nor stiffness");
    lg_eig_result_free(&r);
}

/* A dense SPD pair: mass normalization, orthogonality and the eigen-equation
 * residual computed here, independently of the solver. */
TEST(dense_pair_normalization_orthogonality_residual)
{
    int n = 30;
    double *M = zeros(n), *K = zeros(n);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double d = fabs((double)(i - j));
            M[i * n + j] = (i == j ? 4.0 + 0.1 * i : 0.0) + 0.5 / (1.0 + d * d);
            K[i * n + j] = (i == j ? 50.0 + i : 0.0) + 10.0 * cos(0.3 * (i + j)) / (1.0 + d);
        }
    lg_eig_result r;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_eig_solve(n, M, NULL, K, NULL, &r, &err) == LG_EIG_OK);
    CHECK(r.nmodes == n && r.method == LG_EIG_DENSE && r.halfband == n - 1);
    CHECK(r.ortho_residual < 1e-10);
    double worst_res = 0.0, worst_ortho = 0.0;
    for (int a = 0; a < r.nmodes; a++) {
        CHECK_NEAR(r.modes[a].gen_mass, 1.0, 1e-10);
        CHECK_REL(r.modes[a].gen_stiff, r.modes[a].eig_re, 1e-10);
        CHECK(dominant_positive(r.modes[a].shape, n));
        if (a > 0) CHECK(r.modes[a].omega >= r.modes[a - 1].omega);
        worst_res = fmax(worst_res, eig_residual(n, M, K, &r.modes[a]));
        for (int b = 0; b < a; b++) {
            double s = 0.0;
            for (int i = 0; i < n; i++)
                for (int j = 0; j < n; j++)
                    s += r.modes[a].shape[i] * M[i * n + j] * r.modes[b].shape[j];
            worst_ortho = fmax(worst_ortho, fabs(s));
        }
    }
    CHECK(worst_res < 1e-12);
    CHECK(worst_ortho < 1e-10);
    CHECK_NEAR(worst_ortho, r.ortho_residual, 1e-13);
    lg_eig_result_free(&r);
    free(M);
    free(K);
}

/* A pentadiagonal pair through the banded solver agrees with the dense one. */
TEST(banded_agrees_with_dense_on_pentadiagonal)
{
    int n = 120;
    double *M = zeros(n), *K = zeros(n);
    for (int i = 0; i < n; i++) {
        M[i * n + i] = 4.0;
        K[i * n + i] = 6.0 + 0.01 * i;
        if (i + 1 < n) {
            M[i * n + i + 1] = M[(i + 1) * n + i] = 1.0;
            K[i * n + i + 1] = K[(i + 1) * n + i] = -4.0;
        }
        if (i + 2 < n) K[i * n + i + 2] = K[(i + 2) * n + i] = 1.0;
    }
    lg_eig_result rb, rd;
    lg_err err = LG_ERR_INIT;
    lg_eig_opts o = lg_eig_default_opts();
    CHECK(lg_eig_solve(n, M, NULL, K, &o, &rb, &err) == LG_EIG_OK);
    CHECK(rb.method == LG_EIG_BANDED && rb.halfband == 2);
    o.method = LG_EIG_DENSE;
    CHECK(lg_eig_solve(n, M, NULL, K, &o, &rd, &err) == LG_EIG_OK);
    CHECK(rb.nmodes == n && rd.nmodes == n);
    for (int j = 0; j < rb.nmodes && j < rd.nmodes; j++) {
        CHECK_NEAR(rb.modes[j].eig_re, rd.modes[j].eig_re, 1e-12 * rd.modes[n - 1].eig_re);
        CHECK(eig_residual(n, M, K, &rb.modes[j]) < 1e-12);
    }
    CHECK(rb.ortho_residual < 1e-10);
    lg_eig_result_free(&rb);
    lg_eig_result_free(&rd);
    free(M);
    free(K);
}

/* Follower force below flutter: M = I, K not symmetric with real positive
 * eigenvalues mu of K; lambda^2 = -mu, so omega = sqrt(mu), damping 0. */
TEST(nonsymmetric_follower_force_stable)
{
    const double M[4] = {1, 0, 0, 1}, K[4] = {3, -1, 0.5, 1};
    double mu1 = (4 - sqrt(2.0)) / 2, mu2 = (4 + sqrt(2.0)) / 2;
    const char *names[2] = {"a", "b"};
    lg_eig_opts o = lg_eig_default_opts();
    o.names = names;
    lg_eig_result r;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_eig_solve(2, M, NULL, K, &o, &r, &err) == LG_EIG_OK);
    CHECK(r.method == LG_EIG_STATE_SPACE && !r.damped && r.nmodes == 2);
    CHECK_STR(r.note, "K is not symmetric: K('b', 'a') = 0.5 but K('a', 'b') = -1");
    if (r.nmodes != 2) return;
    CHECK_REL(r.modes[0].omega, sqrt(mu1), 1e-13);
    CHECK_REL(r.modes[1].omega, sqrt(mu2), 1e-13);
    for (int j = 0; j < 2; j++) {
        CHECK(r.modes[j].damping_ratio == 0.0 && !r.modes[j].unstable);
        /* (K - mu I) phi = 0, first row: (3 - mu) p0 - p1 = 0 */
        const double *p = r.modes[j].shape;
        double mu = j ? mu2 : mu1;
        CHECK_NEAR((3 - mu) * p[0] - p[1], 0.0, 1e-13);
    }
    /* forcing a symmetric solver on it is refused, naming the entry */
    o.method = LG_EIG_DENSE;
    lg_eig_result r2;
    CHECK(lg_eig_solve(2, M, NULL, K, &o, &r2, &err) == LG_EIG_EINVAL);
    CHECK(strstr(err.msg, "K('b', 'a')") != NULL);
    lg_eig_result_free(&r);
    lg_eig_result_free(&r2);
}

/* Beyond flutter: mu complex, lambda = +-sqrt(-mu) gives a growing and a
 * decaying mode of the same |lambda| = sqrt|mu|. */
TEST(nonsymmetric_follower_force_flutter)
{
    const double M[4] = {1, 0, 0, 1}, K[4] = {2, -2, 1, 1};
    double complex mu = 1.5 + I * sqrt(7.0) / 2; /* eigenvalue of K */
    double complex l = csqrt(-mu);
    double zeta = fabs(creal(l)) / cabs(l);
    lg_eig_result r;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_eig_solve(2, M, NULL, K, NULL, &r, &err) == LG_EIG_OK);
    CHECK(r.nmodes == 2);
    if (r.nmodes != 2) return;
    CHECK_REL(r.modes[0].omega, sqrt(2.0), 1e-13);
    CHECK_REL(r.modes[1].omega, sqrt(2.0), 1e-13);
    /* equal omegas: either order; one grows, one decays */
    int g = r.modes[0].unstable ? 0 : 1;
    CHECK(r.modes[g].unstable && !r.modes[1 - g].unstable);
    CHECK_REL(r.modes[g].damping_ratio, -zeta, 1e-12);
    CHECK_REL(r.modes[1 - g].damping_ratio, zeta, 1e-12);
    CHECK(r.modes[g].eig_re > 0.0);
    lg_eig_result_free(&r);
}

/* m q1'' + k (q1 - q2) = 0, c q2' + k (q2 - q1) = 0 (a massless node on a
 * damper): det = l (m c l^2 + m k l + c k), one infinite eigenvalue. */
TEST(damped_massless_node_gives_infinite_eigenvalue)
{
    const double m = 1.0, c = 2.0, k = 4.0;
    const double M[4] = {m, 0, 0, 0}, C[4] = {0, 0, 0, c}, K[4] = {k, -k, -k, k};
    lg_eig_result r;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_eig_solve(2, M, C, K, NULL, &r, &err) == LG_EIG_OK);
    CHECK(r.ninfinite == 1 && r.ncondensed == 0 && r.halfband == -1);
    double disc = m * m * k * k - 4 * m * c * c * k; /* < 0: a complex pair */
    CHECK(disc < 0);
    double complex root = (-m * k + I * sqrt(-disc)) / (2 * m * c);
    CHECK(r.nmodes == 2);
    if (r.nmodes != 2) return;
    CHECK(r.modes[0].rigid && r.modes[0].omega == 0.0);
    CHECK_NEAR(r.modes[0].shape[0], 1.0, 1e-12); /* both move together */
    CHECK_NEAR(r.modes[0].shape[1], 1.0, 1e-12);
    CHECK_REL(r.modes[1].eig_re, creal(root), 1e-12);
    CHECK_REL(r.modes[1].eig_im, cimag(root), 1e-12);
    lg_eig_result_free(&r);
}

/* Two masses on a spring and damper, no ground: a defective zero eigenvalue
 * (rigid translation) that must be listed once, and the relative motion
 * mu l^2 + c l + k = 0 with mu = m1 m2 / (m1 + m2). */
TEST(damped_free_pair_lists_rigid_mode_once)
{
    const double m1 = 1.0, m2 = 3.0, c = 0.6, k = 12.0;
    const double M[4] = {m1, 0, 0, m2}, C[4] = {c, -c, -c, c}, K[4] = {k, -k, -k, k};
    double mu = m1 * m2 / (m1 + m2);
    double complex root = (-c + I * sqrt(4 * mu * k - c * c)) / (2 * mu);
    lg_eig_result r;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_eig_solve(2, M, C, K, NULL, &r, &err) == LG_EIG_OK);
    CHECK(r.nmodes == 2);
    if (r.nmodes != 2) return;
    CHECK(r.modes[0].rigid && r.modes[0].omega == 0.0 && r.modes[0].damping_ratio == 0.0);
    CHECK_NEAR(r.modes[0].shape[0], 1.0, 1e-7);
    CHECK_NEAR(r.modes[0].shape[1], 1.0, 1e-7);
    CHECK(!r.modes[1].rigid);
    CHECK_REL(r.modes[1].eig_re, creal(root), 1e-12);
    CHECK_REL(r.modes[1].eig_im, cimag(root), 1e-12);
    CHECK_NEAR(r.modes[1].shape[0], 1.0, 1e-15); /* the light mass moves most */
    CHECK_REL(r.modes[1].shape[1], -m1 / m2, 1e-12);
    lg_eig_result_free(&r);
}

TEST(errors_are_statuses_with_messages)
{
    const char *names[2] = {"x", "y"};
    lg_eig_opts o = lg_eig_default_opts();
    o.names = names;
    lg_eig_result r;
    lg_err err = LG_ERR_INIT;
    const double Mn[4] = {1, 0, 0, NAN}, K[4] = {1, 0, 0, 1};
    CHECK(lg_eig_solve(2, Mn, NULL, K, &o, &r, &err) == LG_EIG_ENONFINITE);
    CHECK_STR(err.msg, "mass matrix entry ('y', 'y') is not finite: nan");
    CHECK(r.nmodes == 0 && r.modes == NULL);
    const double Cn[4] = {0, INFINITY, 0, 0}, M[4] = {1, 0, 0, 1};
    lg_err_clear(&err);
    CHECK(lg_eig_solve(2, M, Cn, K, &o, &r, &err) == LG_EIG_ENONFINITE);
    CHECK_STR(err.msg, "damping matrix entry ('x', 'y') is not finite: inf");
    /* indefinite M: eigenvalues 3 and -1 */
    const double Mi[4] = {1, 2, 2, 1};
    lg_err_clear(&err);
    CHECK(lg_eig_solve(2, Mi, NULL, K, &o, &r, &err) == LG_EIG_EMASS);
    CHECK(strstr(err.msg, "not positive semi-definite: eigenvalue -1") != NULL);
    const double Cd[4] = {0.1, 0, 0, 0.1}; /* the state-space path checks M too */
    lg_err_clear(&err);
    CHECK(lg_eig_solve(2, Mi, Cd, K, &o, &r, &err) == LG_EIG_EMASS);
    CHECK(strstr(err.msg, "not positive semi-definite: eigenvalue -1") != NULL);
    const double Z[4] = {0, 0, 0, 0};
    lg_err_clear(&err);
    CHECK(lg_eig_solve(2, Z, NULL, K, &o, &r, &err) == LG_EIG_EMASS);
    CHECK_STR(err.msg, "the mass matrix is zero: no coordinate has inertia");
    o.nlowest = -1;
    lg_err_clear(&err);
    CHECK(lg_eig_solve(2, M, NULL, K, &o, &r, &err) == LG_EIG_EINVAL);
    o.nlowest = 0;
    lg_err_clear(&err);
    CHECK(lg_eig_solve(0, M, NULL, K, &o, &r, &err) == LG_EIG_EINVAL);
    lg_err_clear(&err);
    CHECK(lg_eig_solve(2, NULL, NULL, K, &o, &r, &err) == LG_EIG_EINVAL);
    /* tridiagonal forced on a dense M */
    const double Md[4] = {2, 1, 1, 2};
    o.method = LG_EIG_TRIDIAGONAL;
    lg_err_clear(&err);
    CHECK(lg_eig_solve(2, Md, NULL, K, &o, &r, &err) == LG_EIG_EINVAL);
    /* a tiny error buffer still terminates */
    char tiny[8];
    lg_err_clear(&err);
    CHECK(lg_eig_solve(2, Mn, NULL, K, NULL, &r, &err) == LG_EIG_ENONFINITE);
    lg_err_copy(&err, tiny, sizeof tiny);
    CHECK(strlen(tiny) == 7);
    lg_eig_result_free(&r);
}

/* q1 has mass and a spring to ground; q2, q3 are massless and joined only to
 * each other: a mechanism without inertia that cannot be condensed. */
TEST(massless_mechanism_is_an_error)
{
    const double M[9] = {1, 0, 0, 0, 0, 0, 0, 0, 0};
    const double K[9] = {1, 0, 0, 0, 1, -1, 0, -1, 1};
    const char *names[3] = {"a", "b", "c"};
    lg_eig_opts o = lg_eig_default_opts();
    o.names = names;
    lg_eig_result r;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_eig_solve(3, M, NULL, K, &o, &r, &err) == LG_EIG_EDEGENERATE);
    CHECK(strstr(err.msg, "coordinate 'c'") != NULL);
    lg_eig_result_free(&r);
}

/* A symmetric matrix within LG_EIG_SYM_RTOL (rounding in a derivation) takes
 * the symmetric path on its symmetric part. */
TEST(nearly_symmetric_takes_symmetric_path)
{
    const double M[4] = {1, 0, 0, 1}, K[4] = {2, -1, -1 * (1 + 1e-14), 2};
    lg_eig_result r;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_eig_solve(2, M, NULL, K, NULL, &r, &err) == LG_EIG_OK);
    CHECK(r.method != LG_EIG_STATE_SPACE && r.note[0] == '\0' && r.nmodes == 2);
    CHECK_STR(err.msg, ""); /* nothing written on success */
    if (r.nmodes != 2) return;
    CHECK_REL(r.modes[0].omega, 1.0, 1e-13);
    CHECK_REL(r.modes[1].omega, sqrt(3.0), 1e-13);
    lg_eig_result_free(&r);
}

/* One coordinate, and a system with no stiffness at all (all rigid). */
TEST(single_dof_and_all_rigid)
{
    const double m = 4.0, k = 16.0;
    lg_eig_result r;
    lg_err err = LG_ERR_INIT;
    CHECK(lg_eig_solve(1, &m, NULL, &k, NULL, &r, &err) == LG_EIG_OK);
    CHECK(r.nmodes == 1);
    if (r.nmodes == 1) {
        CHECK_REL(r.modes[0].omega, 2.0, 1e-15);
        CHECK_REL(r.modes[0].shape[0], 0.5, 1e-15);
    }
    lg_eig_result_free(&r);
    const double M[4] = {2, 0, 0, 8}, K[4] = {0, 0, 0, 0};
    CHECK(lg_eig_solve(2, M, NULL, K, NULL, &r, &err) == LG_EIG_OK);
    CHECK(r.nmodes == 2);
    for (int j = 0; j < r.nmodes; j++) CHECK(r.modes[j].rigid && r.modes[j].omega == 0.0);
    lg_eig_result_free(&r);
}

TEST(names_of_enums)
{
    CHECK_STR(lg_eig_method_name(LG_EIG_BANDED), "banded");
    CHECK_STR(lg_eig_status_name(LG_EIG_EMASS), "bad mass matrix");
    lg_eig_opts o = lg_eig_default_opts();
    CHECK(o.nlowest == 0 && o.names == NULL && o.method == LG_EIG_AUTO && !o.skip_ortho);
}

int main(void)
{
    RUN(fixed_free_chain_500_dense);
    RUN(fixed_free_chain_500_banded);
    RUN(fixed_free_chain_500_auto_is_tridiagonal);
    RUN(fixed_free_chain_lowest_10_each_method);
    RUN(fixed_free_chain_through_state_space);
    RUN(two_dof_against_characteristic_equation);
    RUN(free_free_chain_rigid_mode);
    RUN(damped_single_oscillator);
    RUN(overdamped_single_oscillator_lists_both_real_roots);
    RUN(damped_two_dof_against_determinant);
    RUN(unstable_negative_stiffness);
    RUN(singular_mass_massless_middle_node);
    RUN(singular_mass_rotated_null_space);
    RUN(neither_inertia_nor_stiffness_names_the_coordinate);
    RUN(dense_pair_normalization_orthogonality_residual);
    RUN(banded_agrees_with_dense_on_pentadiagonal);
    RUN(nonsymmetric_follower_force_stable);
    RUN(nonsymmetric_follower_force_flutter);
    RUN(damped_massless_node_gives_infinite_eigenvalue);
    RUN(damped_free_pair_lists_rigid_mode_once);
    RUN(errors_are_statuses_with_messages);
    RUN(massless_mechanism_is_an_error);
    RUN(nearly_symmetric_takes_symmetric_path);
    RUN(single_dof_and_all_rigid);
    RUN(names_of_enums);
    return harness_summary();
}
