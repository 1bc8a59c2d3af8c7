/* eigen_complex.c - general eigenproblems by QZ (see eigen_complex.h).
 *
 * The inputs are copied into column-major work arrays (LAPACK's order), the
 * QZ driver runs, and the eigenvalues alpha/beta and right eigenvectors are
 * unpacked into the caller's arrays.
 */
#include "num/eigen_complex.h"

#include "base/alloc.h"
#include "num/eigen.h"

#include <float.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

/* Every failure goes through here: err gets the message and the public
 * code of status (lg_eig_status_code); returns status. */
#define fail(err, status, ...) lg_err_fail(err, lg_eig_status_code, status, __VA_ARGS__)

static size_t sq(int n) { return (size_t)n * (size_t)n; }

static bool all_finite_real(size_t count, const double *a)
{
    for (size_t i = 0; i < count; i++)
        if (!isfinite(a[i])) return false;
    return true;
}

static bool all_finite_complex(size_t count, const double complex *a)
{
    for (size_t i = 0; i < count; i++)
        if (!isfinite(creal(a[i])) || !isfinite(cimag(a[i]))) return false;
    return true;
}

static int check_args(int n, const void *A, const void *B, const void *lambda,
                      const void *finite, lg_err *err)
{
    if (n <= 0 || !A || !B || !lambda || !finite)
        return fail(err, LG_EIG_EINVAL, "eigen: bad arguments (n = %d)", n);
    return LG_EIG_OK;
}

/* Unit 2-norm, largest-modulus entry real positive (the first within a
 * relative 1e-8 of the largest, so ties between equal entries are stable). */
static void normalize(int n, double complex *v)
{
    double norm2 = 0.0, big = 0.0;
    for (int i = 0; i < n; i++) {
        double m = cabs(v[i]);
        norm2 += m * m;
        big = fmax(big, m);
    }
    if (norm2 <= 0.0) return;
    int at = 0;
    for (int i = 0; i < n; i++)
        if (cabs(v[i]) >= big * (1.0 - 1e-8)) {
            at = i;
            break;
        }
    double complex phase = conj(v[at]) / cabs(v[at]);
    double scale = 1.0 / sqrt(norm2);
    for (int i = 0; i < n; i++) v[i] *= phase * scale;
}

/* beta within 16 n eps ||B|| of zero is an infinite eigenvalue (the
 * tolerance eigen.c uses for the same question). */
static int classify(int n, double complex alpha, double complex beta, double normA,
                    double normB, double complex *lambda, bool *finite)
{
    double tolA = 16.0 * (double)n * DBL_EPSILON * normA;
    double tolB = 16.0 * (double)n * DBL_EPSILON * normB;
    if (cabs(beta) <= tolB) {
        if (cabs(alpha) <= tolA) return -1;
        *lambda = INFINITY;
        *finite = false;
        return 0;
    }
    *lambda = alpha / beta;
    *finite = true;
    return 0;
}

static double frob_real(size_t count, const double *a)
{
    double s = 0.0;
    for (size_t i = 0; i < count; i++) s += a[i] * a[i];
    return sqrt(s);
}

static double frob_complex(size_t count, const double complex *a)
{
    double s = 0.0;
    for (size_t i = 0; i < count; i++) {
        double m = cabs(a[i]);
        s += m * m;
    }
    return sqrt(s);
}

/* Real pencil: LAPACK's vr holds a complex pair (j, j+1) as columns
 * re = vr[:, j], im = vr[:, j+1]; eigenvector j is re + i im, j+1 its
 * conjugate. */
static void unpack_real_vectors(int n, const double *vr, const double *alphai,
                                double complex *vectors)
{
    for (int j = 0; j < n; j++) {
        double complex *v = vectors + (size_t)j * (size_t)n;
        const double *re = vr + (size_t)j * (size_t)n;
        if (alphai[j] == 0.0) {
            for (int i = 0; i < n; i++) v[i] = re[i];
        } else if (alphai[j] > 0.0 && j + 1 < n) {
            const double *im = re + n;
            double complex *w = v + n;
            for (int i = 0; i < n; i++) {
                v[i] = CMPLX(re[i], im[i]);
                w[i] = CMPLX(re[i], -im[i]);
            }
            normalize(n, w);
            normalize(n, v);
            j++;
            continue;
        }
        normalize(n, v);
    }
}

int lg_eig_pencil_real(int n, const double *A, const double *B, double complex *lambda,
                       bool *finite, double complex *vectors, lg_err *err)
{
    int st = check_args(n, A, B, lambda, finite, err);
    if (st != LG_EIG_OK) return st;
    size_t nn = sq(n);
    if (!all_finite_real(nn, A) || !all_finite_real(nn, B))
        return fail(err, LG_EIG_ENONFINITE, "eigen: a NaN or infinite matrix entry");

    double *work = lg_malloc((3 * nn + 3 * (size_t)n) * sizeof *work);
    if (!work) return fail(err, LG_EIG_ENOMEM, "eigen: out of memory (n = %d)", n);
    double *a = work, *b = a + nn, *vr = b + nn;
    double *ar = vr + nn, *ai = ar + n, *be = ai + n;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            a[(size_t)i + (size_t)j * (size_t)n] = A[(size_t)i * (size_t)n + (size_t)j];
            b[(size_t)i + (size_t)j * (size_t)n] = B[(size_t)i * (size_t)n + (size_t)j];
        }
    double normA = frob_real(nn, a), normB = frob_real(nn, b);
    double dummy = 0.0;
    lapack_int info =
        LAPACKE_dggev(LAPACK_COL_MAJOR, 'N', vectors ? 'V' : 'N', n, a, n, b, n, ar, ai, be,
                      &dummy, 1, vectors ? vr : &dummy, vectors ? n : 1);
    if (info != 0) {
        lg_free(work);
        return fail(err, LG_EIG_ELAPACK, "eigen: dggev failed (info %d)", (int)info);
    }
    for (int j = 0; j < n; j++)
        if (classify(n, CMPLX(ar[j], ai[j]), be[j], normA, normB, &lambda[j], &finite[j]) <
            0) {
            lg_free(work);
            return fail(err, LG_EIG_EDEGENERATE,
                        "eigen: singular pencil (det(A - lambda B) is identically 0)");
        }
    if (vectors) unpack_real_vectors(n, vr, ai, vectors);
    lg_free(work);
    return LG_EIG_OK;
}

int lg_eig_pencil_complex(int n, const double complex *A, const double complex *B,
                          double complex *lambda, bool *finite, double complex *vectors,
                          lg_err *err)
{
    int st = check_args(n, A, B, lambda, finite, err);
    if (st != LG_EIG_OK) return st;
    size_t nn = sq(n);
    if (!all_finite_complex(nn, A) || !all_finite_complex(nn, B))
        return fail(err, LG_EIG_ENONFINITE, "eigen: a NaN or infinite matrix entry");

    double complex *work = lg_malloc((3 * nn + 2 * (size_t)n) * sizeof *work);
    if (!work) return fail(err, LG_EIG_ENOMEM, "eigen: out of memory (n = %d)", n);
    double complex *a = work, *b = a + nn, *vr = b + nn, *al = vr + nn, *be = al + n;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            a[(size_t)i + (size_t)j * (size_t)n] = A[(size_t)i * (size_t)n + (size_t)j];
            b[(size_t)i + (size_t)j * (size_t)n] = B[(size_t)i * (size_t)n + (size_t)j];
        }
    double normA = frob_complex(nn, a), normB = frob_complex(nn, b);
    double complex dummy = 0.0;
    lapack_int info = LAPACKE_zggev(LAPACK_COL_MAJOR, 'N', vectors ? 'V' : 'N', n, a, n, b, n,
                                    al, be, &dummy, 1, vectors ? vr : &dummy, vectors ? n : 1);
    if (info != 0) {
        lg_free(work);
        return fail(err, LG_EIG_ELAPACK, "eigen: zggev failed (info %d)", (int)info);
    }
    for (int j = 0; j < n; j++)
        if (classify(n, al[j], be[j], normA, normB, &lambda[j], &finite[j]) < 0) {
            lg_free(work);
            return fail(err, LG_EIG_EDEGENERATE,
                        "eigen: singular pencil (det(A - lambda B) is identically 0)");
        }
    if (vectors) {
        memcpy(vectors, vr, nn * sizeof *vectors);
        for (int j = 0; j < n; j++) normalize(n, vectors + (size_t)j * (size_t)n);
    }
    lg_free(work);
    return LG_EIG_OK;
}

double lg_eig_mac(int n, const double complex *a, const double complex *b)
{
    double complex ab = 0.0;
    double aa = 0.0, bb = 0.0;
    for (int i = 0; i < n; i++) {
        ab += conj(a[i]) * b[i];
        aa += creal(a[i]) * creal(a[i]) + cimag(a[i]) * cimag(a[i]);
        bb += creal(b[i]) * creal(b[i]) + cimag(b[i]) * cimag(b[i]);
    }
    if (aa <= 0.0 || bb <= 0.0) return 0.0;
    double m = cabs(ab);
    return m * m / (aa * bb);
}
