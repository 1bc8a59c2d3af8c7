/* linalg.c - Cholesky and LU solves (see linalg.h).
 *
 * LAPACK is called through the column-major LAPACKE *_work entry points: they
 * neither allocate nor transpose, which matters on the integrator's hot path.
 * A row-major lower triangle read as a column-major matrix is the upper
 * triangle, so the LAPACK path factors with uplo = 'U' on the same storage the
 * unblocked path reads, and both read exactly the entries M[i*n + j], j <= i.
 */
#include "num/linalg.h"
#include "base/alloc.h"

#include <lapacke.h>
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

struct lg_la_chol {
    int n;
    bool use_lapack;
    bool valid;       /* a successful factor is held */
    double *factor;   /* n*n: L (row-major lower) or LAPACK's 'U' factor */
    double *inv_diag; /* n: 1 / L_kk for the unblocked path */
};

struct lg_la_lu {
    int n;
    bool valid;
    double *factor;   /* n*n: LU of A^T in column-major (= A row-major) */
    lapack_int *ipiv; /* n */
};

static size_t square(int n) { return (size_t)n * (size_t)n; }

lg_la_chol *lg_la_chol_create_impl(int n, lg_la_chol_impl impl)
{
    if (n < 1) return NULL;
    lg_la_chol *c = lg_calloc(1, sizeof *c);
    if (!c) return NULL;
    c->n = n;
    c->use_lapack =
        impl == LG_LA_CHOL_LAPACK || (impl == LG_LA_CHOL_AUTO && n >= LG_LA_CHOL_CROSSOVER);
    c->factor = lg_malloc(square(n) * sizeof *c->factor);
    c->inv_diag = lg_malloc((size_t)n * sizeof *c->inv_diag);
    if (!c->factor || !c->inv_diag) {
        lg_la_chol_free(c);
        return NULL;
    }
    return c;
}

lg_la_chol *lg_la_chol_create(int n) { return lg_la_chol_create_impl(n, LG_LA_CHOL_AUTO); }

void lg_la_chol_free(lg_la_chol *c)
{
    if (!c) return;
    lg_free(c->factor);
    lg_free(c->inv_diag);
    lg_free(c);
}

int lg_la_chol_size(const lg_la_chol *c) { return c ? c->n : 0; }

/* The pivot floor: a pivot at or below it is rounding noise, not mass. */
static double diag_pivot_floor(const double *M, int n)
{
    double scale = 0.0;
    for (int i = 0; i < n; i++) {
        double a = fabs(M[(size_t)i * (size_t)n + (size_t)i]);
        if (a > scale) scale = a;
    }
    return LG_LA_PIVOT_RTOL * (double)n * scale;
}

/* Short rows: one sum has the least overhead.  Longer rows: four partial
 * sums, independent chains the CPU can overlap (the compiler may not
 * reassociate a single sum by itself).  Measured with bench/linalg_crossover.c
 * chol on the unblocked path: four sums everywhere cost 50% more at n = 8,
 * one sum everywhere 1.5x more at n = 96; switching at 16 keeps the best of
 * both within noise. */
static inline double dot_prefix(const double *x, const double *y, int len)
{
    if (len < 16) {
        double s = 0.0;
        for (int k = 0; k < len; k++) s += x[k] * y[k];
        return s;
    }
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    int k = 0;
    for (; k + 4 <= len; k += 4) {
        s0 += x[k] * y[k];
        s1 += x[k + 1] * y[k + 1];
        s2 += x[k + 2] * y[k + 2];
        s3 += x[k + 3] * y[k + 3];
    }
    for (; k < len; k++) s0 += x[k] * y[k];
    return (s0 + s1) + (s2 + s3);
}

/* Cholesky-Banachiewicz, row by row: every inner product runs over two
 * contiguous rows of L, which is what makes it fast for small n. */
static int chol_unblocked(lg_la_chol *c, const double *M, double floor)
{
    const int n = c->n;
    double *L = c->factor;
    for (int i = 0; i < n; i++) {
        double *Li = L + (size_t)i * (size_t)n;
        const double *Mi = M + (size_t)i * (size_t)n;
        for (int j = 0; j < i; j++) {
            const double *Lj = L + (size_t)j * (size_t)n;
            Li[j] = (Mi[j] - dot_prefix(Li, Lj, j)) * c->inv_diag[j];
        }
        double d = Mi[i] - dot_prefix(Li, Li, i);
        if (!(d > floor)) /* also catches NaN */
            return i + 1;
        Li[i] = sqrt(d);
        c->inv_diag[i] = 1.0 / Li[i];
    }
    return 0;
}

static void chol_unblocked_solve(const lg_la_chol *c, double *b)
{
    const int n = c->n;
    const double *L = c->factor;
    for (int i = 0; i < n; i++) /* L y = b */
        b[i] = (b[i] - dot_prefix(L + (size_t)i * (size_t)n, b, i)) * c->inv_diag[i];
    for (int i = n - 1; i >= 0; i--) { /* L^T x = y, column-oriented on rows of L */
        const double *Li = L + (size_t)i * (size_t)n;
        b[i] *= c->inv_diag[i];
        for (int k = 0; k < i; k++) b[k] -= Li[k] * b[i];
    }
}

/* dpotrf only rejects pivots <= 0; the same floor as the unblocked path is
 * applied to the diagonal of its factor so both report the same index. */
static int chol_lapack(lg_la_chol *c, const double *M, double floor)
{
    const int n = c->n;
    memcpy(c->factor, M, square(n) * sizeof *M);
    lapack_int info = LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, 'U', n, c->factor, n);
    if (info < 0) return 1;
    int limit = info > 0 ? (int)info - 1 : n;
    for (int k = 0; k < limit; k++) {
        double u = c->factor[(size_t)k * (size_t)n + (size_t)k];
        if (!(u * u > floor)) return k + 1;
    }
    return info > 0 ? (int)info : 0;
}

int lg_la_chol_factor(lg_la_chol *c, const double *M)
{
    if (!c || !M) return 1;
    double floor = diag_pivot_floor(M, c->n);
    int k = c->use_lapack ? chol_lapack(c, M, floor) : chol_unblocked(c, M, floor);
    c->valid = k == 0;
    return k;
}

void lg_la_chol_solve(lg_la_chol *c, double *b_inout)
{
    if (!c || !c->valid || !b_inout) return;
    if (c->use_lapack)
        LAPACKE_dpotrs_work(LAPACK_COL_MAJOR, 'U', c->n, 1, c->factor, c->n, b_inout, c->n);
    else chol_unblocked_solve(c, b_inout);
}

/* ---- LU ---------------------------------------------------------------- */

lg_la_lu *lg_la_lu_create(int n)
{
    if (n < 1) return NULL;
    lg_la_lu *lu = lg_calloc(1, sizeof *lu);
    if (!lu) return NULL;
    lu->n = n;
    lu->factor = lg_malloc(square(n) * sizeof *lu->factor);
    lu->ipiv = lg_malloc((size_t)n * sizeof *lu->ipiv);
    if (!lu->factor || !lu->ipiv) {
        lg_la_lu_free(lu);
        return NULL;
    }
    return lu;
}

void lg_la_lu_free(lg_la_lu *lu)
{
    if (!lu) return;
    lg_free(lu->factor);
    lg_free(lu->ipiv);
    lg_free(lu);
}

/* max |A_ij|, or -1 when an entry is not finite. */
static double max_abs_or_nonfinite(const double *A, size_t count)
{
    double m = 0.0;
    for (size_t i = 0; i < count; i++) {
        if (!isfinite(A[i])) return -1.0;
        if (fabs(A[i]) > m) m = fabs(A[i]);
    }
    return m;
}

/* The row-major A is A^T to column-major LAPACK: factor A^T = P L U and
 * solve with trans = 'T', which avoids LAPACKE's transposing copy. */
int lg_la_lu_factor(lg_la_lu *lu, const double *A)
{
    if (!lu || !A) return -1;
    const int n = lu->n;
    lu->valid = false;
    double scale = max_abs_or_nonfinite(A, square(n));
    if (scale < 0.0) return -1;
    memcpy(lu->factor, A, square(n) * sizeof *A);
    lapack_int info = LAPACKE_dgetrf_work(LAPACK_COL_MAJOR, n, n, lu->factor, n, lu->ipiv);
    if (info < 0) return -1;
    double floor = LG_LA_PIVOT_RTOL * (double)n * scale;
    for (int k = 0; k < n; k++) {
        double u = lu->factor[(size_t)k * (size_t)n + (size_t)k];
        if (!(fabs(u) > floor)) return k + 1;
    }
    lu->valid = true;
    return 0;
}

void lg_la_lu_solve(lg_la_lu *lu, double *b_inout)
{
    if (!lu || !lu->valid || !b_inout) return;
    LAPACKE_dgetrs_work(LAPACK_COL_MAJOR, 'T', lu->n, 1, lu->factor, lu->n, lu->ipiv, b_inout,
                        lu->n);
}

int lg_la_lu_solve_once(int n, const double *A, double *b_inout)
{
    lg_la_lu *lu = lg_la_lu_create(n);
    if (!lu) return -2;
    int k = lg_la_lu_factor(lu, A);
    if (k == 0) lg_la_lu_solve(lu, b_inout);
    lg_la_lu_free(lu);
    return k;
}

int lg_la_svd(int n, const double *A, double *U, double *s, double *VT)
{
    size_t nn = (size_t)n * (size_t)n;
    double *a = lg_malloc(nn * sizeof *a), *superb = lg_malloc((size_t)n * sizeof *superb);
    int rc = -2;
    if (a && superb) {
        memcpy(a, A, nn * sizeof *a);
        lapack_int info =
            LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'A', 'A', n, n, a, n, s, U, n, VT, n, superb);
        rc = info == 0 ? 0 : -1;
    }
    lg_free(a);
    lg_free(superb);
    return rc;
}

int lg_la_min_norm_solve(int n, const double *A, const double *b, double rtol, double *x,
                         double *residual, double *u, double *v)
{
    size_t nn = (size_t)n * (size_t)n;
    double *U = lg_malloc((2 * nn + (size_t)n) * sizeof *U);
    if (!U) return -2;
    double *VT = U + nn, *s = VT + nn;
    int rc = lg_la_svd(n, A, U, s, VT);
    if (rc == 0) {
        int worst = -1;
        double worst_ub = 0;
        memset(x, 0, (size_t)n * sizeof *x);
        for (int i = 0; i < n; i++) {
            double ub = 0;
            for (int k = 0; k < n; k++) ub += U[k * n + i] * b[k];
            if (!(s[i] > rtol * s[0])) { /* a zero singular value: no x reaches u_i */
                if (fabs(ub) > fabs(worst_ub)) worst = i, worst_ub = ub;
                continue;
            }
            for (int k = 0; k < n; k++) x[k] += VT[i * n + k] * ub / s[i];
        }
        *residual = worst_ub;
        for (int k = 0; worst >= 0 && k < n; k++) {
            if (u) u[k] = U[k * n + worst];
            if (v) v[k] = VT[(size_t)worst * (size_t)n + (size_t)k];
        }
    }
    lg_free(U);
    return rc;
}
