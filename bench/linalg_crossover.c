/* linalg_crossover.c - the crossovers of the dense linear-algebra modules,
 * measured (medians of repeated runs, CLOCK_MONOTONIC):
 *
 *   chol [max_n]      inlined unblocked Cholesky vs LAPACK dpotrf/dpotrs for
 *                     one factor + one solve (what the integrator does at
 *                     every step): sets LG_LA_CHOL_CROSSOVER in linalg.h.
 *   chain [N,N,...]   lg_eig_solve end to end (all modes, shapes, generalized
 *                     masses, orthogonality residual) on the fixed-free
 *                     spring chain (m = k = 1) by the dense, banded and
 *                     tridiagonal methods, with the error against the closed
 *                     form omega_j = 2 sin((2j-1) pi / (2(2N+1))).
 *   band [n]          dense (dsygvd) vs banded (dsbgvd) lg_eig_solve on an
 *                     n x n problem of half-bandwidth b: sets
 *                     LG_EIG_BANDED_MAX_HALFBAND in eigen.c.
 *
 *   gcc -std=c11 -O2 -D_POSIX_C_SOURCE=200809L -Isrc bench/linalg_crossover.c \
 *       src/num/linalg.c src/num/eigen.c -llapacke -lopenblas -lm -o /tmp/linalg_crossover
 *   /tmp/linalg_crossover chol | chain 500,1000,2000 | band 1000
 */
#include "num/eigen.h"
#include "num/linalg.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define REPEATS 15
#define PI      3.14159265358979323846

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int compare_doubles(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* A mass-matrix-like SPD matrix: diagonally dominant with a smooth coupling. */
static void fill_spd(double *M, int n)
{
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            M[i * n + j] =
                i == j ? (double)n + 1.0 : 1.0 / (1.0 + (double)(i > j ? i - j : j - i));
}

/* Median seconds per factor+solve; the checksum keeps the work observable. */
static double time_impl(int n, lg_la_chol_impl impl, const double *M, double *checksum)
{
    lg_la_chol *c = lg_la_chol_create_impl(n, impl);
    double *b = malloc((size_t)n * sizeof *b);
    double samples[REPEATS];
    if (!c || !b) {
        fprintf(stderr, "out of memory\n");
        exit(1);
    }
    long calls = 1;
    for (;;) { /* size a batch to last about 2 ms */
        double t0 = now_seconds();
        for (long r = 0; r < calls; r++) {
            for (int i = 0; i < n; i++) b[i] = 1.0;
            lg_la_chol_factor(c, M);
            lg_la_chol_solve(c, b);
        }
        if (now_seconds() - t0 > 2e-3 || calls > (1L << 24)) break;
        calls *= 2;
    }
    for (int s = 0; s < REPEATS; s++) {
        double t0 = now_seconds();
        for (long r = 0; r < calls; r++) {
            for (int i = 0; i < n; i++) b[i] = 1.0;
            lg_la_chol_factor(c, M);
            lg_la_chol_solve(c, b);
        }
        samples[s] = (now_seconds() - t0) / (double)calls;
        *checksum += b[0];
    }
    qsort(samples, REPEATS, sizeof samples[0], compare_doubles);
    lg_la_chol_free(c);
    free(b);
    return samples[REPEATS / 2];
}

static void bench_chol(int max_n)
{
    static const int sizes[] = {2,  3,  4,  6,  8,  12, 16,  20,  24,  32,
                                40, 48, 56, 64, 80, 96, 128, 160, 192, 256};
    double checksum = 0.0;
    int crossover = 0;
    printf("%6s %14s %14s %8s\n", "n", "unblocked_us", "lapack_us", "ratio");
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0] && sizes[s] <= max_n; s++) {
        int n = sizes[s];
        double *M = malloc((size_t)n * (size_t)n * sizeof *M);
        if (!M) exit(1);
        fill_spd(M, n);
        double tu = time_impl(n, LG_LA_CHOL_UNBLOCKED, M, &checksum);
        double tl = time_impl(n, LG_LA_CHOL_LAPACK, M, &checksum);
        printf("%6d %14.3f %14.3f %8.2f\n", n, tu * 1e6, tl * 1e6, tu / tl);
        if (tl < tu && crossover == 0) crossover = n;
        else if (tl >= tu) crossover = 0;
        free(M);
    }
    printf("LAPACK faster from n = %d on (0: never within the table); checksum %.6g\n",
           crossover, checksum);
}

/* Median seconds of lg_eig_solve over reps runs; the last result is kept. */
static double time_eig(int n, const double *M, const double *K, lg_eig_method method, int reps,
                       lg_eig_result *res)
{
    double samples[REPEATS];
    lg_eig_opts o = lg_eig_default_opts();
    o.method = method;
    if (reps > REPEATS) reps = REPEATS;
    for (int r = 0; r < reps; r++) {
        lg_eig_result_free(res);
        double t0 = now_seconds();
        lg_err err = LG_ERR_INIT;
        int st = lg_eig_solve(n, M, NULL, K, &o, res, &err);
        samples[r] = now_seconds() - t0;
        if (st != LG_EIG_OK) {
            fprintf(stderr, "lg_eig_solve (%s): %s\n", lg_eig_method_name(method), err.msg);
            exit(1);
        }
    }
    qsort(samples, (size_t)reps, sizeof samples[0], compare_doubles);
    return samples[reps / 2];
}

static void fixed_free_chain(int n, double *M, double *K)
{
    memset(M, 0, (size_t)n * (size_t)n * sizeof *M);
    memset(K, 0, (size_t)n * (size_t)n * sizeof *K);
    for (int i = 0; i < n; i++) {
        M[i * n + i] = 1.0;
        K[i * n + i] = i + 1 < n ? 2.0 : 1.0;
        if (i + 1 < n) K[i * n + i + 1] = K[(i + 1) * n + i] = -1.0;
    }
}

/* The methods take turns within each repetition so that all see the same
 * load; medians and minima. */
static void bench_chain(const char *list)
{
    static const lg_eig_method methods[] = {LG_EIG_DENSE, LG_EIG_BANDED, LG_EIG_TRIDIAGONAL,
                                            LG_EIG_AUTO};
    enum { NM = sizeof methods / sizeof methods[0] };
    printf("%6s %12s %10s %10s %14s %12s %s\n", "N", "method", "median_s", "min_s",
           "max_rel_err", "ortho", "(auto chose)");
    for (const char *p = list; *p;) {
        int n = atoi(p);
        int reps = n <= 1000 ? 5 : 3;
        double *M = malloc((size_t)n * (size_t)n * sizeof *M);
        double *K = malloc((size_t)n * (size_t)n * sizeof *K);
        double t[NM][REPEATS];
        lg_eig_result res[NM];
        memset(res, 0, sizeof res);
        if (!M || !K) exit(1);
        fixed_free_chain(n, M, K);
        for (int r = 0; r < reps; r++)
            for (int m = 0; m < NM; m++) t[m][r] = time_eig(n, M, K, methods[m], 1, &res[m]);
        for (int m = 0; m < NM; m++) {
            double err = 0.0;
            for (int j = 0; j < res[m].nmodes; j++) {
                double exact = 2.0 * sin((2.0 * (j + 1) - 1.0) * PI / (2.0 * (2.0 * n + 1.0)));
                err = fmax(err, fabs(res[m].modes[j].omega - exact) / exact);
            }
            qsort(t[m], (size_t)reps, sizeof t[m][0], compare_doubles);
            printf("%6d %12s %10.4f %10.4f %14.3g %12.3g %s\n", n,
                   lg_eig_method_name(methods[m]), t[m][reps / 2], t[m][0], err,
                   res[m].ortho_residual,
                   methods[m] == LG_EIG_AUTO ? lg_eig_method_name(res[m].method) : "");
            lg_eig_result_free(&res[m]);
        }
        free(M);
        free(K);
        const char *comma = strchr(p, ',');
        p = comma ? comma + 1 : p + strlen(p);
    }
}

/* SPD of half-bandwidth b with delocalized modes (a Laplacian-like K:
 * negative couplings 1/(1+|i-j|), diagonal = 1/100 + their sum), and a
 * consistent-mass-like tridiagonal M.  A strongly diagonal K would have
 * near-diagonal eigenvectors that divide and conquer deflates: flattering
 * for the dense solver and not what structures give. */
static void banded_problem(int n, int b, double *M, double *K)
{
    memset(M, 0, (size_t)n * (size_t)n * sizeof *M);
    memset(K, 0, (size_t)n * (size_t)n * sizeof *K);
    for (int i = 0; i < n; i++) {
        double sum = 0.0;
        for (int j = i - b; j <= i + b; j++)
            if (j >= 0 && j < n && j != i) {
                K[i * n + j] = -1.0 / (1.0 + fabs((double)(i - j)));
                sum -= K[i * n + j];
            }
        K[i * n + i] = 0.01 + sum;
        M[i * n + i] = 4.0;
        if (i + 1 < n) M[i * n + i + 1] = M[(i + 1) * n + i] = 1.0;
    }
}

/* Dense and banded runs alternate so both see the same load from whatever
 * else the machine runs; medians and minima of 7 each. */
static void bench_band(int n)
{
    static const int bands[] = {1, 2, 3, 4, 6, 8, 16, 32, 64};
    enum { REPS = 7 };
    double *M = malloc((size_t)n * (size_t)n * sizeof *M);
    double *K = malloc((size_t)n * (size_t)n * sizeof *K);
    if (!M || !K) exit(1);
    printf("%6s %6s %10s %10s %8s %10s %10s %8s\n", "n", "b", "dense_med", "band_med", "ratio",
           "dense_min", "band_min", "ratio");
    for (size_t t = 0; t < sizeof bands / sizeof bands[0] && bands[t] < n; t++) {
        double td[REPS], tb[REPS];
        banded_problem(n, bands[t], M, K);
        for (int r = 0; r < REPS; r++) {
            lg_eig_result res = {0};
            td[r] = time_eig(n, M, K, LG_EIG_DENSE, 1, &res);
            lg_eig_result_free(&res);
            tb[r] = time_eig(n, M, K, LG_EIG_BANDED, 1, &res);
            lg_eig_result_free(&res);
        }
        qsort(td, REPS, sizeof td[0], compare_doubles);
        qsort(tb, REPS, sizeof tb[0], compare_doubles);
        printf("%6d %6d %10.4f %10.4f %8.2f %10.4f %10.4f %8.2f\n", n, bands[t], td[REPS / 2],
               tb[REPS / 2], tb[REPS / 2] / td[REPS / 2], td[0], tb[0], tb[0] / td[0]);
    }
    free(M);
    free(K);
}

int main(int argc, char **argv)
{
    const char *what = argc > 1 ? argv[1] : "chol";
    if (strcmp(what, "chol") == 0) bench_chol(argc > 2 ? atoi(argv[2]) : 160);
    else if (strcmp(what, "chain") == 0) bench_chain(argc > 2 ? argv[2] : "500,1000,2000");
    else if (strcmp(what, "band") == 0) bench_band(argc > 2 ? atoi(argv[2]) : 1000);
    else {
        fprintf(stderr, "usage: %s chol [max_n] | chain [N,...] | band [n]\n", argv[0]);
        return 2;
    }
    return 0;
}
