/* test_linalg.c - Cholesky and LU solves against constructed exact answers. */
#include "../harness.h"
#include "num/linalg.h"

#include <float.h>
#include <stdlib.h>

static const lg_la_chol_impl IMPLS[] = {LG_LA_CHOL_UNBLOCKED, LG_LA_CHOL_LAPACK,
                                        LG_LA_CHOL_AUTO};
#define NIMPLS 3

/* M = L L^T for a known lower-triangular L with positive diagonal, so the
 * factor and the solution of M x = M x_true are known exactly in theory. */
static void spd_from_factor(int n, double *L, double *M)
{
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            L[i * n + j] = j > i ? 0.0 : (i == j ? 1.0 + 0.1 * i : 0.3 / (1.0 + i - j));
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double s = 0.0;
            for (int k = 0; k < n; k++) s += L[i * n + k] * L[j * n + k];
            M[i * n + j] = s;
        }
}

static void matvec(int n, const double *A, const double *x, double *y)
{
    for (int i = 0; i < n; i++) {
        y[i] = 0.0;
        for (int j = 0; j < n; j++) y[i] += A[i * n + j] * x[j];
    }
}

TEST(chol_3x3_by_hand)
{
    /* M = [[4, 2, -2], [2, 10, 2], [-2, 2, 6]] = L L^T with
     * L = [[2, 0, 0], [1, 3, 0], [-1, 1, 2]]; x = (1, -2, 3) gives
     * b = M x = (-6, -12, 12). */
    const double M[9] = {4, 2, -2, 2, 10, 2, -2, 2, 6};
    for (int t = 0; t < NIMPLS; t++) {
        lg_la_chol *c = lg_la_chol_create_impl(3, IMPLS[t]);
        CHECK(c != NULL);
        if (!c) continue;
        CHECK(lg_la_chol_size(c) == 3);
        double b[3] = {-6, -12, 12};
        CHECK(lg_la_chol_factor(c, M) == 0);
        lg_la_chol_solve(c, b);
        CHECK_NEAR(b[0], 1.0, 1e-14);
        CHECK_NEAR(b[1], -2.0, 1e-14);
        CHECK_NEAR(b[2], 3.0, 1e-14);
        lg_la_chol_free(c);
    }
}

/* Every size on both sides of the crossover, every implementation. */
TEST(chol_sizes_and_impls_agree_with_exact_solution)
{
    for (int n = 1; n <= 70; n += (n < 30 ? 1 : 7)) {
        double *L = malloc(sizeof(double) * (size_t)(n * n));
        double *M = malloc(sizeof(double) * (size_t)(n * n));
        double *x = malloc(sizeof(double) * (size_t)n),
               *b = malloc(sizeof(double) * (size_t)n);
        CHECK(L && M && x && b);
        if (!L || !M || !x || !b) return;
        spd_from_factor(n, L, M);
        for (int t = 0; t < NIMPLS; t++) {
            for (int i = 0; i < n; i++) x[i] = 1.0 + (i % 5) - 0.25 * i;
            matvec(n, M, x, b);
            lg_la_chol *c = lg_la_chol_create_impl(n, IMPLS[t]);
            CHECK(c != NULL);
            if (!c) continue;
            CHECK(lg_la_chol_factor(c, M) == 0);
            lg_la_chol_solve(c, b);
            double err = 0.0, scale = 0.0;
            for (int i = 0; i < n; i++) {
                err = fmax(err, fabs(b[i] - x[i]));
                scale = fmax(scale, fabs(x[i]));
            }
            CHECK(err <= 1e-12 * scale);
            if (err > 1e-12 * scale)
                fprintf(stderr, "  n = %d impl %d: max error %g\n", n, t, err);
            lg_la_chol_free(c);
        }
        free(L);
        free(M);
        free(x);
        free(b);
    }
}

/* Only the lower triangle is read: NaN above the diagonal changes nothing. */
TEST(chol_reads_only_lower_triangle)
{
    double M[9] = {4, NAN, NAN, 2, 10, NAN, -2, 2, 6};
    for (int t = 0; t < NIMPLS; t++) {
        lg_la_chol *c = lg_la_chol_create_impl(3, IMPLS[t]);
        double b[3] = {-6, -12, 12};
        CHECK(c && lg_la_chol_factor(c, M) == 0);
        lg_la_chol_solve(c, b);
        CHECK_NEAR(b[0], 1.0, 1e-14);
        CHECK_NEAR(b[1], -2.0, 1e-14);
        CHECK_NEAR(b[2], 3.0, 1e-14);
        lg_la_chol_free(c);
    }
}

TEST(chol_reports_first_bad_pivot)
{
    /* pivots of [[1, 0, 0], [0, 2, 0], [0, 0, -3]]: the third is negative */
    const double neg[9] = {1, 0, 0, 0, 2, 0, 0, 0, -3};
    /* [[1, 1], [1, 1]]: second pivot exactly 0 (a massless combination) */
    const double sing[4] = {1, 1, 1, 1};
    /* second pivot one ulp of 1: rounding noise, below n * eps * scale */
    const double noise[4] = {1, 1, 1, 1 + DBL_EPSILON};
    /* NaN on the diagonal */
    const double nan2[4] = {1, 0, 0, NAN};
    /* leading minor 1x1 fine, 2x2 indefinite: [[1, 2], [2, 1]] */
    const double indef[4] = {1, 2, 2, 1};
    for (int t = 0; t < NIMPLS; t++) {
        lg_la_chol *c3 = lg_la_chol_create_impl(3, IMPLS[t]);
        lg_la_chol *c2 = lg_la_chol_create_impl(2, IMPLS[t]);
        CHECK(c3 && c2);
        if (!c3 || !c2) continue;
        CHECK(lg_la_chol_factor(c3, neg) == 3);
        CHECK(lg_la_chol_factor(c2, sing) == 2);
        CHECK(lg_la_chol_factor(c2, noise) == 2);
        CHECK(lg_la_chol_factor(c2, nan2) == 2);
        CHECK(lg_la_chol_factor(c2, indef) == 2);
        /* no valid factor: solve leaves b alone */
        double b[2] = {5, 7};
        lg_la_chol_solve(c2, b);
        CHECK(b[0] == 5 && b[1] == 7);
        lg_la_chol_free(c3);
        lg_la_chol_free(c2);
    }
}

/* One workspace, two matrices in turn (what happens step after step). */
TEST(chol_workspace_reuse)
{
    const double M1[4] = {2, 0, 0, 8};
    const double M2[4] = {4, 2, 2, 10}; /* L = [[2, 0], [1, 3]] */
    lg_la_chol *c = lg_la_chol_create(2);
    CHECK(c != NULL);
    if (!c) return;
    double b1[2] = {2, 8};
    CHECK(lg_la_chol_factor(c, M1) == 0);
    lg_la_chol_solve(c, b1);
    CHECK_NEAR(b1[0], 1.0, 1e-15);
    CHECK_NEAR(b1[1], 1.0, 1e-15);
    double b2[2] = {4 * 1 + 2 * -1, 2 * 1 + 10 * -1}; /* x = (1, -1) */
    CHECK(lg_la_chol_factor(c, M2) == 0);
    lg_la_chol_solve(c, b2);
    CHECK_NEAR(b2[0], 1.0, 1e-15);
    CHECK_NEAR(b2[1], -1.0, 1e-15);
    lg_la_chol_free(c);
}

TEST(chol_create_rejects_bad_size)
{
    CHECK(lg_la_chol_create(0) == NULL);
    CHECK(lg_la_chol_create(-3) == NULL);
    lg_la_chol_free(NULL); /* harmless */
    CHECK(lg_la_chol_size(NULL) == 0);
}

TEST(lu_non_symmetric_needs_pivoting)
{
    /* A[0][0] = 0 forces a row exchange; x = (1, 2, 3). */
    const double A[9] = {0, 2, 1, 1, -1, 4, 3, 0, -2};
    double b[3] = {0 * 1 + 2 * 2 + 1 * 3, 1 * 1 - 1 * 2 + 4 * 3, 3 * 1 + 0 * 2 - 2 * 3};
    lg_la_lu *lu = lg_la_lu_create(3);
    CHECK(lu != NULL);
    if (!lu) return;
    CHECK(lg_la_lu_factor(lu, A) == 0);
    lg_la_lu_solve(lu, b);
    CHECK_NEAR(b[0], 1.0, 1e-14);
    CHECK_NEAR(b[1], 2.0, 1e-14);
    CHECK_NEAR(b[2], 3.0, 1e-14);
    /* a second right-hand side with the same factor, x = (-1, 0, 1) */
    double c[3] = {0 * -1 + 2 * 0 + 1 * 1, 1 * -1 - 1 * 0 + 4 * 1, 3 * -1 + 0 * 0 - 2 * 1};
    lg_la_lu_solve(lu, c);
    CHECK_NEAR(c[0], -1.0, 1e-14);
    CHECK_NEAR(c[1], 0.0, 1e-14);
    CHECK_NEAR(c[2], 1.0, 1e-14);
    lg_la_lu_free(lu);
}

TEST(lu_singular_and_nonfinite)
{
    /* third row = first + second: singular, the zero pivot is the third */
    const double S[9] = {1, 2, 3, 4, 5, 6, 5, 7, 9};
    /* second column all zero: singular at pivot 2 */
    const double Z[4] = {1, 0, 3, 0};
    const double N[4] = {1, 2, INFINITY, 4};
    double b[3] = {1, 2, 3};
    CHECK(lg_la_lu_solve_once(3, S, b) == 3);
    CHECK(b[0] == 1 && b[1] == 2 && b[2] == 3); /* untouched on failure */
    CHECK(lg_la_lu_solve_once(2, Z, b) == 2);
    CHECK(lg_la_lu_solve_once(2, N, b) == -1);
    CHECK(lg_la_lu_solve_once(0, N, b) == -2);
    CHECK(lg_la_lu_create(0) == NULL);
}

TEST(lu_solve_once_matches_closed_form)
{
    /* [[a, b], [c, d]]^{-1} = [[d, -b], [-c, a]] / (ad - bc) */
    const double A[4] = {3, -1.5, 2, 7};
    double r[2] = {1, 2};
    double det = 3 * 7 - (-1.5) * 2;
    double x0 = (7 * 1 - (-1.5) * 2) / det, x1 = (-2 * 1 + 3 * 2) / det;
    CHECK(lg_la_lu_solve_once(2, A, r) == 0);
    CHECK_REL(r[0], x0, 1e-15);
    CHECK_REL(r[1], x1, 1e-15);
}

int main(void)
{
    RUN(chol_3x3_by_hand);
    RUN(chol_sizes_and_impls_agree_with_exact_solution);
    RUN(chol_reads_only_lower_triangle);
    RUN(chol_reports_first_bad_pivot);
    RUN(chol_workspace_reuse);
    RUN(chol_create_rejects_bad_size);
    RUN(lu_non_symmetric_needs_pivoting);
    RUN(lu_singular_and_nonfinite);
    RUN(lu_solve_once_matches_closed_form);
    return harness_summary();
}
