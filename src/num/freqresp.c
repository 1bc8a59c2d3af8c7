/* freqresp.c - frequency response by complex LU (see freqresp.h). */
#include "num/freqresp.h"
#include "base/alloc.h"

#include <lapacke.h>
#include <math.h>

lg_status lg_frf_init(lg_frf *f, int n, const double *M, const double *C, const double *K,
                      lg_err *err)
{
    *f = (lg_frf){n, M, C, K, NULL, NULL};
    f->a = lg_malloc((size_t)n * (size_t)n * sizeof *f->a);
    f->ipiv = lg_malloc((size_t)n * sizeof *f->ipiv);
    if (!f->a || !f->ipiv) {
        lg_frf_free(f);
        return lg_err_set(err, LG_ERR_NOMEM, "out of memory");
    }
    return LG_OK;
}

void lg_frf_free(lg_frf *f)
{
    lg_free(f->a);
    lg_free(f->ipiv);
    f->a = NULL;
    f->ipiv = NULL;
}

lg_status lg_frf_solve(lg_frf *f, double w, const double *g, double complex *x, double *rcond)
{
    int n = f->n;
    size_t nn = (size_t)n * (size_t)n;
    for (size_t i = 0; i < nn; i++)
        f->a[i] = CMPLX(f->K[i] - w * w * f->M[i], f->C ? w * f->C[i] : 0.0);
    for (int j = 0; j < n; j++) x[j] = CMPLX(g[j], 0.0);
    double anorm = LAPACKE_zlange(LAPACK_ROW_MAJOR, '1', n, n, f->a, n);
    lapack_int info = LAPACKE_zgesv(LAPACK_ROW_MAJOR, n, 1, f->a, n, f->ipiv, x, 1);
    double rc = 0.0;
    if (info == 0 && LAPACKE_zgecon(LAPACK_ROW_MAJOR, '1', n, f->a, n, anorm, &rc) != 0)
        rc = 0.0;
    if (rcond) *rcond = rc;
    return info == 0 && rc > LG_FRF_SINGULAR_RCOND(n) ? LG_OK : LG_ERR_NUMERIC;
}

/* |x_j(w)|; on a singular solve *w_peak is w (where the search stopped). */
static lg_status magnitude(lg_frf *f, const double *g, int j, double w, double complex *x,
                           double *mag, double *w_peak)
{
    lg_status st = lg_frf_solve(f, w, g, x, NULL);
    *mag = st == LG_OK ? cabs(x[j]) : INFINITY;
    if (st != LG_OK) *w_peak = w;
    return st;
}

lg_status lg_frf_refine_peak(lg_frf *f, const double *g, int j, double lo, double hi,
                             double *w_peak, double *mag_peak)
{
    const double r = 0.6180339887498949; /* (sqrt(5) - 1) / 2 */
    double complex *x = lg_malloc((size_t)f->n * sizeof *x);
    if (!x) return LG_ERR_NOMEM;
    double a = lo, b = hi, c = b - r * (b - a), d = a + r * (b - a), fc, fd;
    lg_status st = magnitude(f, g, j, c, x, &fc, w_peak);
    if (st == LG_OK) st = magnitude(f, g, j, d, x, &fd, w_peak);
    while (st == LG_OK && b - a > 1e-12 * b) {
        if (fc > fd) {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            st = magnitude(f, g, j, c, x, &fc, w_peak);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            st = magnitude(f, g, j, d, x, &fd, w_peak);
        }
    }
    if (st == LG_OK) {
        *w_peak = 0.5 * (a + b);
        st = magnitude(f, g, j, *w_peak, x, mag_peak, w_peak);
    }
    lg_free(x);
    return st;
}
