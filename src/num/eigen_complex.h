/* eigen_complex.h - general (non-symmetric) eigenproblems for the flutter
 * module: the real pencil A x = lambda B x (LAPACK dggev) and the complex
 * pencil (zggev), with complex eigenvalues and right eigenvectors.
 *
 * Prefix: lg_eig_ (part of the eigen module; status codes lg_eig_status of
 * eigen.h); like eigen.c it is the only kind of file that includes LAPACKE.
 *
 * Conventions:
 *  - Matrices in are dense row-major: entry (i, j) of an n x n matrix A is
 *    A[i*n + j].  Inputs are never modified.
 *  - Out: lambda[j] and finite[j] for j < n; an infinite eigenvalue (beta
 *    zero within 16 n eps ||B||: what a singular B gives) has finite[j]
 *    false and lambda[j] = INFINITY.  A singular pencil (alpha and beta both
 *    zero: det(A - lambda B) identically 0) is LG_EIG_EDEGENERATE.
 *  - vectors (may be NULL): eigenvector j in vectors[j*n .. j*n + n-1]
 *    (each one contiguous), scaled to unit 2-norm with its largest-modulus
 *    entry real and positive, so that equal vectors compare equal.  For a
 *    real pencil a complex pair gets conjugate vectors.
 *  - Nothing is sorted and nothing is snapped to zero: the flutter module
 *    needs the sign of small real parts.
 */
#ifndef LG_EIGEN_COMPLEX_H
#define LG_EIGEN_COMPLEX_H

#include "base/complex_compat.h"
#include <stdbool.h>
#include <stddef.h>

#include "base/error.h"

/* A x = lambda B x for real A, B (dggev). */
int lg_eig_pencil_real(int n, const double *A, const double *B, double complex *lambda,
                       bool *finite, double complex *vectors, lg_err *err);

/* A x = lambda B x for complex A, B (zggev). */
int lg_eig_pencil_complex(int n, const double complex *A, const double complex *B,
                          double complex *lambda, bool *finite, double complex *vectors,
                          lg_err *err);

/* The modal assurance criterion |a^H b|^2 / ((a^H a)(b^H b)) of two complex
 * n-vectors: 1 for parallel vectors, 0 for orthogonal ones (0 when either
 * is zero). */
double lg_eig_mac(int n, const double complex *a, const double complex *b);

#endif
