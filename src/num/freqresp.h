/* freqresp.h - the complex frequency response of a linear second-order
 * system M q'' + C q' + K q = g u: X(omega) = (K - omega^2 M + i omega C)^-1 g
 * (LAPACK zgesv), with the solve's reciprocal condition number so that a
 * frequency at an undamped resonance is told from a large finite response,
 * and the refinement of a peak of |X_j| between grid frequencies.
 *
 * Matrices are dense row-major n x n (entry (i, j) at [i*n + j]); inputs
 * are never modified.  Like eigen.c this module includes LAPACKE; callers
 * call lg_lapack_require (linalg.h) before the first solve.
 *
 * Prefix: lg_frf_.
 */
#ifndef LG_FREQRESP_H
#define LG_FREQRESP_H

#include "base/complex_compat.h"
#include "base/error.h"

/* Below this reciprocal condition number (1-norm) of K - omega^2 M +
 * i omega C the matrix is singular to working precision: the frequency is
 * an undamped resonance (100 n eps: the rounding of omega^2 alone leaves
 * rcond near n eps there, while a damping ratio of 1e-10 leaves about
 * 1e-10). */
#define LG_FRF_SINGULAR_RCOND(n) (100.0 * (n)*2.220446049250313e-16)

typedef struct lg_frf {
    int n;
    const double *M, *C, *K; /* n*n each; C may be NULL (undamped) */
    double complex *a;       /* n*n workspace */
    int *ipiv;               /* n */
} lg_frf;

/* A workspace for the system (the matrices are referred to, not copied).
 * LG_ERR_NOMEM. */
lg_status lg_frf_init(lg_frf *f, int n, const double *M, const double *C, const double *K,
                      lg_err *err);
void lg_frf_free(lg_frf *f);
/* x = (K - w^2 M + i w C)^-1 g (n values each).  Returns LG_OK, or
 * LG_ERR_NUMERIC when the matrix is singular to working precision
 * (*rcond, which may be NULL, says how close; x is then not valid). */
lg_status lg_frf_solve(lg_frf *f, double w, const double *g, double complex *x, double *rcond);

/* The maximum of |x_j(w)| on [lo, hi] (a peak bracketed by grid points) by
 * golden-section search to a relative width of 1e-12: *w_peak and
 * *mag_peak.  LG_ERR_NUMERIC when a solve in the bracket is singular (an
 * undamped resonance: *w_peak is then where). */
lg_status lg_frf_refine_peak(lg_frf *f, const double *g, int j, double lo, double hi,
                             double *w_peak, double *mag_peak);
#endif
