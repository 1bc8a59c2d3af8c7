/* beam.c - shape functions, characteristic roots, quadrature and the
 * generalized matrices of assumed-modes beams (see beam.h for the formulas). */
#include "model/beam.h"
#include "base/alloc.h"
#include "base/grow.h"
#include "base/hash.h"

#include <float.h>
#include <math.h>
#include <string.h>

#define PI        3.14159265358979323846
#define SQRT2     1.41421356237309504880
#define SQRT3     1.73205080756887729353
#define MAX_GAUSS 10000
/* A quadrature sum within this many rounding errors of its terms' sum of
 * magnitudes has no correct digit: it is an integral that vanishes (by
 * symmetry or orthogonality) and is stored as an exact 0, so that zero
 * entries stay out of the equations.  Each term's own rounding error grows
 * with the shapes' wavenumber (cos(b xi) with b xi ~ 1000 is known to
 * about 1000 eps), so the slack is scaled by (1 + b_N) for modes and
 * (1 + N) for polynomials (lg_beam_basis::slack). */
#define ROUNDING_SLACK 64.0

static double snap(double sum, double abs_sum, double slack)
{
    return fabs(sum) <= slack * DBL_EPSILON * abs_sum ? 0.0 : sum;
}

/* ---------------------------------------------------------------------------
 * Names.
 * ------------------------------------------------------------------------- */
static const char *const support_names[LG_BEAM_SUPPORT_COUNT_] = {
    "clamped-free",   "free-clamped",   "pinned-pinned", "clamped-clamped",
    "clamped-pinned", "pinned-clamped", "free-free",
};
static const char *const kind_names[LG_BEAM_KIND_COUNT_] = {"normal", "sine", "polynomial"};

static int lookup(const char *const *names, int count, const char *s, size_t len)
{
    for (int i = 0; i < count; i++)
        if (strlen(names[i]) == len && memcmp(names[i], s, len) == 0) return i;
    return -1;
}

const char *lg_beam_support_name(lg_beam_support s)
{
    return (unsigned)s < LG_BEAM_SUPPORT_COUNT_ ? support_names[s] : "?";
}
int lg_beam_support_lookup(const char *s, size_t len)
{
    return lookup(support_names, LG_BEAM_SUPPORT_COUNT_, s, len);
}
const char *lg_beam_kind_name(lg_beam_kind k)
{
    return (unsigned)k < LG_BEAM_KIND_COUNT_ ? kind_names[k] : "?";
}
int lg_beam_kind_lookup(const char *s, size_t len)
{
    return lookup(kind_names, LG_BEAM_KIND_COUNT_, s, len);
}

/* ---------------------------------------------------------------------------
 * Characteristic equations.  Multiplied by 2 e^-b so that cosh and sinh
 * become (1 +- E^2), E = e^-b, and nothing overflows at any mode number.
 * ------------------------------------------------------------------------- */
typedef enum family {
    FAM_CANTILEVER,
    FAM_CLAMPED_CLAMPED,
    FAM_CLAMPED_PINNED,
    FAM_PINNED
} family;

static family family_of(lg_beam_support s)
{
    switch (s) {
    case LG_BEAM_CLAMPED_FREE:
    case LG_BEAM_FREE_CLAMPED: return FAM_CANTILEVER;
    case LG_BEAM_CLAMPED_CLAMPED:
    case LG_BEAM_FREE_FREE: return FAM_CLAMPED_CLAMPED;
    case LG_BEAM_CLAMPED_PINNED:
    case LG_BEAM_PINNED_CLAMPED: return FAM_CLAMPED_PINNED;
    default: return FAM_PINNED;
    }
}

/* g(b) and g'(b):
 *   cantilever        cos b cosh b + 1 = 0  ->  cos b (1 + E^2) + 2E
 *   clamped-clamped   cos b cosh b - 1 = 0  ->  cos b (1 + E^2) - 2E
 *   clamped-pinned    sin b cosh b - cos b sinh b = 0
 *                                           ->  sin b (1 + E^2) - cos b (1 - E^2)
 *   pinned            sin b                                                    */
static double characteristic(family f, double b, double *deriv)
{
    double E = exp(-b), E2 = E * E, c = cos(b), s = sin(b);
    double g, d;
    switch (f) {
    case FAM_CANTILEVER:
        g = c * (1 + E2) + 2 * E;
        d = -s * (1 + E2) - 2 * E2 * c - 2 * E;
        break;
    case FAM_CLAMPED_CLAMPED:
        g = c * (1 + E2) - 2 * E;
        d = -s * (1 + E2) - 2 * E2 * c + 2 * E;
        break;
    case FAM_CLAMPED_PINNED:
        g = s * (1 + E2) - c * (1 - E2);
        d = c * (1 + E2) - 2 * E2 * s + s * (1 - E2) - 2 * E2 * c;
        break;
    default:
        g = s;
        d = c;
        break;
    }
    if (deriv) *deriv = d;
    return g;
}

double lg_beam_characteristic(lg_beam_support s, double b)
{
    if ((unsigned)s >= LG_BEAM_SUPPORT_COUNT_) return NAN;
    return characteristic(family_of(s), b, NULL);
}

/* Newton's method kept inside [lo, hi], where g changes sign once: a step
 * that would leave the bracket is replaced by bisection, and each new
 * iterate shrinks the bracket.  Finally the neighbouring doubles are tried,
 * so the result is the double with the smallest |g| near the root. */
static double bracketed_root(family f, double lo, double hi, double x)
{
    double glo = characteristic(f, lo, NULL);
    for (int it = 0; it < 200 && hi - lo > 0; it++) {
        double d, g = characteristic(f, x, &d);
        if (g == 0) return x;
        if ((g < 0) == (glo < 0)) {
            lo = x;
            glo = g;
        } else {
            hi = x;
        }
        double next = d != 0 ? x - g / d : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        bool done = fabs(next - x) <= 2 * DBL_EPSILON * fabs(x);
        x = next;
        if (done) break;
    }
    double best = x, gbest = fabs(characteristic(f, x, NULL));
    for (int k = 0; k < 2; k++) {
        double y = nextafter(x, k ? INFINITY : -INFINITY);
        double gy = fabs(characteristic(f, y, NULL));
        if (gy < gbest) {
            best = y;
            gbest = gy;
        }
    }
    return best;
}

double lg_beam_root(lg_beam_support s, int n)
{
    if (n < 1 || (unsigned)s >= LG_BEAM_SUPPORT_COUNT_) return NAN;
    double k = (double)n;
    family f = family_of(s);
    switch (f) {
    case FAM_CANTILEVER: /* one root in [(n-1) pi, n pi], near (2n-1) pi/2 */
        return bracketed_root(f, (k - 1) * PI, k * PI, n == 1 ? 1.875 : (2 * k - 1) * PI / 2);
    case FAM_CLAMPED_CLAMPED: /* one in [n pi, (n+1) pi], near (2n+1) pi/2 */
        return bracketed_root(f, k * PI, (k + 1) * PI, (2 * k + 1) * PI / 2);
    case FAM_CLAMPED_PINNED: /* one in [n pi, n pi + pi/2], near (4n+1) pi/4 */
        return bracketed_root(f, k * PI, k * PI + PI / 2, (4 * k + 1) * PI / 4);
    default: return k * PI;
    }
}

/* ---------------------------------------------------------------------------
 * Gauss-Legendre.
 * ------------------------------------------------------------------------- */

/* P_n(s) and P_n'(s) by the three-term recurrence. */
static double legendre(int n, double s, double *deriv)
{
    double p0 = 1, p1 = s;
    if (n == 0) {
        *deriv = 0;
        return 1;
    }
    for (int k = 2; k <= n; k++) {
        double p2 = ((2 * k - 1) * s * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    *deriv = n * (s * p1 - p0) / (s * s - 1);
    return p1;
}

int lg_beam_gauss(int n, double *nodes, double *weights)
{
    if (n < 1 || n > MAX_GAUSS) return -1;
    for (int i = 0; i < (n + 1) / 2; i++) {
        /* the i-th largest root of P_n, from Tricomi's estimate */
        double s = cos(PI * (i + 0.75) / (n + 0.5)), d = 0;
        for (int it = 0; it < 100; it++) {
            double step = legendre(n, s, &d) / d;
            s -= step;
            if (fabs(step) <= 1e-15) {
                s -= legendre(n, s, &d) / d; /* one more: to the last bit */
                break;
            }
        }
        legendre(n, s, &d);
        double w = 1.0 / ((1 - s * s) * d * d); /* 2/((1-s^2) P'^2), halved for [0, 1] */
        nodes[n - 1 - i] = 0.5 * (1 + s);
        nodes[i] = 0.5 * (1 - s);
        weights[i] = weights[n - 1 - i] = w;
    }
    if (n % 2 == 1) nodes[n / 2] = 0.5; /* the middle root is exactly s = 0 */
    return 0;
}

/* ---------------------------------------------------------------------------
 * Shape functions.
 * ------------------------------------------------------------------------- */
struct lg_beam_basis {
    lg_beam_support support;
    lg_beam_kind kind;
    int n;
    bool reversed;   /* free-clamped, pinned-clamped: the mirror image
                        phi(1 - xi) of clamped-free, clamped-pinned */
    int nrigid;      /* free-free normal modes: rigid-body shapes first */
    int p, q;        /* polynomial: g = xi^p (1 - xi)^q */
    double *beta;    /* n: wavenumbers (normal, sine) */
    double *coef;    /* 4n: a1..a4 of the trig-exp form, normalized */
    double *scale;   /* n: polynomial 1/||g P_k||; sine/pinned factor */
    double *G0, *G2; /* n*n Gram matrices */
    int npoints;     /* quadrature for products of shapes */
    double slack;    /* rounding errors that make a sum 0 (snap) */
};

/* sin(pi u) and cos(pi u), exact where u is an integer or half-integer, so
 * that sin(n pi / 2) is exactly 0 or +-1 (the midspan of a sine basis). */
static void sincos_pi(double u, double *s, double *c)
{
    double r = u - 2 * nearbyint(u / 2); /* in [-1, 1] */
    double sign = r < 0 ? -1 : 1, a = fabs(r);
    double sv, cv;
    if (a <= 0.25) {
        sv = sin(PI * a);
        cv = cos(PI * a);
    } else if (a <= 0.75) {
        sv = cos(PI * (a - 0.5));
        cv = -sin(PI * (a - 0.5));
    } else {
        sv = sin(PI * (1 - a));
        cv = -cos(PI * (1 - a));
    }
    *s = sign * sv;
    *c = cv;
}

/* a1 cos(b xi) + a2 sin(b xi) + a3 e^{-b xi} + a4 e^{-b (1 - xi)} and three
 * derivatives.  Each term is O(1) on [0, 1] for any b. */
static void trig_exp(const double a[4], double b, double xi, double d[4])
{
    double c = cos(b * xi), s = sin(b * xi), e0 = exp(-b * xi), e1 = exp(-b * (1 - xi));
    double t[4] = {a[0] * c + a[1] * s, -a[0] * s + a[1] * c, -(a[0] * c + a[1] * s),
                   a[0] * s - a[1] * c};
    double u[4] = {a[2] * e0 + a[3] * e1, -a[2] * e0 + a[3] * e1, a[2] * e0 + a[3] * e1,
                   -a[2] * e0 + a[3] * e1};
    double bk = 1;
    for (int k = 0; k < 4; k++, bk *= b) d[k] = bk * (t[k] + u[k]);
}

/* The trig-exp coefficients of the uniform beam's mode of wavenumber b:
 *   clamped-free     cosh - cos - alpha (sinh - sin),
 *                    alpha = (cosh b + cos b)/(sinh b + sin b)
 *   clamped-clamped,
 *   clamped-pinned   cosh - cos - alpha (sinh - sin),
 *                    alpha = (cosh b - cos b)/(sinh b - sin b)
 *   free-free        cosh + cos - alpha (sinh + sin), alpha as clamped-clamped
 * with cosh u - alpha sinh u = (1 - alpha)/2 e^u + (1 + alpha)/2 e^-u, and
 * (1 - alpha) e^b / 2 computed without the cancellation: for clamped-free
 * it is (sin b - cos b - E) / (1 - E^2 + 2 E sin b), E = e^-b. */
static void mode_coefficients(lg_beam_support base, double b, double a[4])
{
    double E = exp(-b), E2 = E * E, c = cos(b), s = sin(b);
    double alpha, far;
    if (base == LG_BEAM_CLAMPED_FREE) {
        double den = 1 - E2 + 2 * E * s;
        alpha = (1 + E2 + 2 * E * c) / den;
        far = (s - c - E) / den;
    } else {
        double den = 1 - E2 - 2 * E * s;
        alpha = (1 + E2 - 2 * E * c) / den;
        far = (c - s - E) / den;
    }
    bool free_free = base == LG_BEAM_FREE_FREE;
    a[0] = free_free ? 1 : -1;
    a[1] = free_free ? -alpha : alpha;
    a[2] = (1 + alpha) / 2;
    a[3] = far;
}

/* Leibniz: derivatives 0..3 of f*g from theirs. */
static void leibniz(const double f[4], const double g[4], double out[4])
{
    out[0] = f[0] * g[0];
    out[1] = f[1] * g[0] + f[0] * g[1];
    out[2] = f[2] * g[0] + 2 * f[1] * g[1] + f[0] * g[2];
    out[3] = f[3] * g[0] + 3 * f[2] * g[1] + 3 * f[1] * g[2] + f[0] * g[3];
}

/* Derivatives 0..3 in xi of t^e, t = xi (sign +1) or 1 - xi (sign -1). */
static void power_derivs(double t, int e, double sign, double d[4])
{
    for (int j = 0; j < 4; j++) {
        if (j > e) {
            d[j] = 0;
            continue;
        }
        double f = 1;
        for (int i = 0; i < j; i++) f *= (e - i) * sign;
        d[j] = f * pow(t, e - j);
    }
}

/* The Jacobi recurrence P_k = (A s + B) P_{k-1} - C P_{k-2} of P^{(a,b)}. */
static void jacobi_step(int k, int a, int b, double *A, double *B, double *C)
{
    double n = k, ab = a + b;
    double c1 = 2 * n * (n + ab) * (2 * n + ab - 2);
    *A = (2 * n + ab - 1) * (2 * n + ab) * (2 * n + ab - 2) / c1;
    *B = (2 * n + ab - 1) * (double)(a * a - b * b) / c1;
    *C = 2 * (n + a - 1) * (n + b - 1) * (2 * n + ab) / c1;
}

/* P_k^{(a,b)}(s) and its derivatives 0..3 in s, the recurrence
 * differentiated term by term. */
/* P_0 and P_1 (derivatives 0..3 in s) into p0, p1. */
static void jacobi_first(int a, int b, double s, double p0[4], double p1[4])
{
    const double first[4] = {1, 0, 0, 0};
    const double second[4] = {((a + b + 2) * s + (a - b)) / 2, (a + b + 2) / 2.0, 0, 0};
    memcpy(p0, first, sizeof first);
    memcpy(p1, second, sizeof second);
}

/* From (P_{n-2}, P_{n-1}) in (p0, p1) to (P_{n-1}, P_n), n >= 2. */
static void jacobi_next(int n, int a, int b, double s, double p0[4], double p1[4])
{
    double A, B, C, pn[4];
    jacobi_step(n, a, b, &A, &B, &C);
    double L = A * s + B;
    pn[0] = L * p1[0] - C * p0[0];
    for (int j = 1; j < 4; j++) pn[j] = j * A * p1[j - 1] + L * p1[j] - C * p0[j];
    memcpy(p0, p1, 4 * sizeof *p0);
    memcpy(p1, pn, sizeof pn);
}

static void jacobi(int k, int a, int b, double s, double J[4])
{
    double p0[4], p1[4];
    jacobi_first(a, b, s, p0, p1);
    for (int n = 2; n <= k; n++) jacobi_next(n, a, b, s, p0, p1);
    memcpy(J, k == 0 ? p0 : p1, sizeof p1);
}

/* phi_n = scale_n g(xi) P_n(2 xi - 1) from P_n's derivatives in s. */
static void polynomial_from_jacobi(const lg_beam_basis *b, int n, double xi, const double J[4],
                                   double d[4])
{
    double gp[4], gq[4], g[4], Jx[4];
    power_derivs(xi, b->p, 1, gp);
    power_derivs(1 - xi, b->q, -1, gq);
    leibniz(gp, gq, g);
    for (int j = 0, f = 1; j < 4; j++, f *= 2) Jx[j] = f * J[j]; /* d/dxi = 2 d/ds */
    leibniz(g, Jx, d);
    for (int j = 0; j < 4; j++) d[j] *= b->scale[n];
}

static void polynomial_shape(const lg_beam_basis *b, int n, double xi, double d[4])
{
    double J[4];
    jacobi(n, 2 * b->q, 2 * b->p, 2 * xi - 1, J);
    polynomial_from_jacobi(b, n, xi, J, d);
}

/* All N polynomials at xi in one pass of the recurrence. */
static void polynomial_shapes(const lg_beam_basis *b, double xi, double (*d)[4])
{
    int a = 2 * b->q, c = 2 * b->p;
    double s = 2 * xi - 1, p0[4], p1[4];
    jacobi_first(a, c, s, p0, p1);
    for (int n = 0; n < b->n; n++) {
        if (n >= 2) jacobi_next(n, a, c, s, p0, p1);
        polynomial_from_jacobi(b, n, xi, n == 0 ? p0 : p1, d[n]);
    }
}

static void sine_shape(double factor, int n, double xi, double d[4])
{
    double s, c, k = (n + 1) * PI;
    sincos_pi((n + 1) * xi, &s, &c);
    d[0] = factor * s;
    d[1] = factor * k * c;
    d[2] = -factor * k * k * s;
    d[3] = -factor * k * k * k * c;
}

/* The shape of the basis's own orientation, before mirroring. */
static void base_shape(const lg_beam_basis *b, int n, double xi, double d[4])
{
    if (b->kind == LG_BEAM_POLYNOMIAL) {
        polynomial_shape(b, n, xi, d);
    } else if (b->kind == LG_BEAM_SINE || b->support == LG_BEAM_PINNED_PINNED) {
        sine_shape(b->scale[n], n, xi, d);
    } else if (n < b->nrigid) {
        d[0] = n == 0 ? 1 : SQRT3 * (2 * xi - 1);
        d[1] = n == 0 ? 0 : 2 * SQRT3;
        d[2] = d[3] = 0;
    } else {
        trig_exp(b->coef + 4 * n, b->beta[n], xi, d);
    }
}

/* At an end a normal mode meets its end conditions exactly (the trig-exp
 * form leaves rounding residues there): clamped phi = phi' = 0, pinned
 * phi = phi'' = 0, free phi'' = phi''' = 0. */
static void exact_end(lg_beam_support s, int end, double d[4])
{
    static const char ends[LG_BEAM_SUPPORT_COUNT_][2] = {
        {'c', 'f'}, {'f', 'c'}, {'p', 'p'}, {'c', 'c'}, {'c', 'p'}, {'p', 'c'}, {'f', 'f'},
    };
    switch (ends[s][end]) {
    case 'c': d[0] = d[1] = 0; break;
    case 'p': d[0] = d[2] = 0; break;
    default: d[2] = d[3] = 0; break;
    }
}

void lg_beam_shape(const lg_beam_basis *b, int n, double xi, double d[4])
{
    if (!b->reversed) {
        base_shape(b, n, xi, d);
    } else {
        base_shape(b, n, 1 - xi, d); /* phi(1 - xi): odd derivatives change sign */
        d[1] = -d[1];
        d[3] = -d[3];
    }
    if (b->kind == LG_BEAM_NORMAL && (xi == 0 || xi == 1)) exact_end(b->support, xi == 1, d);
}

void lg_beam_shapes(const lg_beam_basis *b, double xi, double (*d)[4])
{
    if (b->kind == LG_BEAM_POLYNOMIAL) polynomial_shapes(b, xi, d);
    else
        for (int n = 0; n < b->n; n++) lg_beam_shape(b, n, xi, d[n]);
}

/* ---------------------------------------------------------------------------
 * Building a basis.
 * ------------------------------------------------------------------------- */
void lg_beam_basis_free(lg_beam_basis *b)
{
    if (!b) return;
    lg_free(b->beta);
    lg_free(b->coef);
    lg_free(b->scale);
    lg_free(b->G0);
    lg_free(b->G2);
    lg_free(b);
}

int lg_beam_basis_count(const lg_beam_basis *b) { return b->n; }
lg_beam_support lg_beam_basis_support(const lg_beam_basis *b) { return b->support; }
lg_beam_kind lg_beam_basis_kind(const lg_beam_basis *b) { return b->kind; }
int lg_beam_basis_quadrature_points(const lg_beam_basis *b) { return b->npoints; }

double lg_beam_basis_beta(const lg_beam_basis *b, int n)
{
    if (b->kind == LG_BEAM_POLYNOMIAL || n < 0 || n >= b->n) return NAN;
    return b->beta[n];
}

const double *lg_beam_basis_gram(const lg_beam_basis *b, int deriv)
{
    return deriv == 0 ? b->G0 : deriv == 2 ? b->G2 : NULL;
}

/* The support the shapes are computed for (mirrored supports use their
 * image) and the powers of the polynomial factor g. */
static lg_beam_support base_support(lg_beam_support s)
{
    if (s == LG_BEAM_FREE_CLAMPED) return LG_BEAM_CLAMPED_FREE;
    if (s == LG_BEAM_PINNED_CLAMPED) return LG_BEAM_CLAMPED_PINNED;
    return s;
}

static void end_powers(lg_beam_support s, int *p, int *q)
{
    static const int pq[LG_BEAM_SUPPORT_COUNT_][2] = {
        {2, 0}, {0, 2}, {1, 1}, {2, 2}, {2, 1}, {1, 2}, {0, 0},
    };
    *p = pq[s][0];
    *q = pq[s][1];
}

/* int_0^1 phi^2 for a trig-exp shape, by a rule (np points) with room to
 * spare for the highest mode, hence for this one. */
static double trig_exp_norm2(const double a[4], double beta, const double *x, const double *w,
                             int np)
{
    double sum = 0, d[4];
    for (int k = 0; k < np; k++) {
        trig_exp(a, beta, x[k], d);
        sum += w[k] * d[0] * d[0];
    }
    return sum;
}

static int normal_modes(lg_beam_basis *b)
{
    lg_beam_support base = base_support(b->support);
    b->nrigid = b->support == LG_BEAM_FREE_FREE ? (b->n < 2 ? b->n : 2) : 0;
    int maxp = 0;
    for (int n = 0; n < b->n; n++) {
        int k = n - b->nrigid + 1; /* elastic mode number */
        b->beta[n] = n < b->nrigid ? 0 : lg_beam_root(base, k);
        int np = (int)ceil(2 * b->beta[n]) + 40;
        if (np > maxp) maxp = np;
    }
    double *x = lg_malloc((size_t)(maxp + 1) * 2 * sizeof *x), *w = x ? x + maxp + 1 : NULL;
    if (!x) return -1;
    if (maxp > 0) lg_beam_gauss(maxp, x, w);
    for (int n = b->nrigid; n < b->n; n++) {
        double *a = b->coef + 4 * n;
        if (base == LG_BEAM_PINNED_PINNED) {
            b->scale[n] = SQRT2;
            continue;
        }
        mode_coefficients(base, b->beta[n], a);
        double s = 1 / sqrt(trig_exp_norm2(a, b->beta[n], x, w, maxp));
        for (int j = 0; j < 4; j++) a[j] *= s;
    }
    lg_free(x);
    for (int n = 0; n < b->n; n++) {
        double b4 = b->beta[n] * b->beta[n] * b->beta[n] * b->beta[n];
        b->G0[n * b->n + n] = 1;
        b->G2[n * b->n + n] = b4;
    }
    return 0;
}

static void sine_series(lg_beam_basis *b)
{
    for (int n = 0; n < b->n; n++) {
        double k = (n + 1) * PI;
        b->beta[n] = k;
        b->scale[n] = 1;
        b->G0[n * b->n + n] = 0.5;
        b->G2[n * b->n + n] = 0.5 * k * k * k * k;
    }
}

/* 1/||g P_k|| with ||g P_k||^2 = prod_{i=1..a} (k+i)/(k+b+i) / (2k+a+b+1)
 * (the Jacobi norm moved to [0, 1]; a = 2q, b = 2p). */
static double jacobi_scale(int k, int a, int b)
{
    double r = 1.0 / (2 * k + a + b + 1);
    for (int i = 1; i <= a; i++) r *= (double)(k + i) / (double)(k + b + i);
    return 1 / sqrt(r);
}

static int polynomials(lg_beam_basis *b)
{
    int N = b->n, P = b->npoints;
    for (int n = 0; n < N; n++) {
        b->beta[n] = NAN;
        b->scale[n] = jacobi_scale(n, 2 * b->q, 2 * b->p);
        b->G0[n * N + n] = 1;
    }
    double *x = lg_malloc((size_t)P * 2 * sizeof *x);
    double *f = lg_malloc((size_t)P * (size_t)N * sizeof *f);
    if (!x || !f) {
        lg_free(x);
        lg_free(f);
        return -1;
    }
    double *w = x + P, (*d)[4] = lg_malloc((size_t)N * sizeof *d);
    if (!d) {
        lg_free(x);
        lg_free(f);
        return -1;
    }
    lg_beam_gauss(P, x, w);
    for (int k = 0; k < P; k++) {
        lg_beam_shapes(b, x[k], d);
        for (int n = 0; n < N; n++) f[(size_t)k * (size_t)N + (size_t)n] = d[n][2];
    }
    lg_free(d);
    for (int m = 0; m < N; m++)
        for (int n = m; n < N; n++) {
            double s = 0, abs_s = 0;
            for (int k = 0; k < P; k++) {
                double t = w[k] * f[(size_t)k * (size_t)N + (size_t)m] *
                           f[(size_t)k * (size_t)N + (size_t)n];
                s += t;
                abs_s += fabs(t);
            }
            b->G2[m * N + n] = b->G2[n * N + m] = snap(s, abs_s, b->slack);
        }
    lg_free(x);
    lg_free(f);
    return 0;
}

lg_beam_basis *lg_beam_basis_new(lg_beam_support s, lg_beam_kind k, int n, lg_err *err)
{
    if ((unsigned)s >= LG_BEAM_SUPPORT_COUNT_ || (unsigned)k >= LG_BEAM_KIND_COUNT_) {
        lg_err_set(err, LG_ERR_USAGE, "unknown support or basis");
        return NULL;
    }
    if (n < 1 || n > LG_BEAM_MAX_MODES) {
        lg_err_set(err, LG_ERR_LIMIT, "the number of modes must be 1 to %d, not %d",
                   LG_BEAM_MAX_MODES, n);
        return NULL;
    }
    if (k == LG_BEAM_SINE && s != LG_BEAM_PINNED_PINNED) {
        lg_err_set(err, LG_ERR_USAGE,
                   "basis = sine meets the end conditions of a pinned-pinned "
                   "beam only, not %s (use normal or polynomial)",
                   support_names[s]);
        return NULL;
    }
    lg_beam_basis *b = lg_calloc(1, sizeof *b);
    size_t N = (size_t)n;
    if (b) {
        b->support = s;
        b->kind = k;
        b->n = n;
        b->reversed = k == LG_BEAM_NORMAL && base_support(s) != s;
        end_powers(s, &b->p, &b->q);
        b->beta = lg_calloc(N, sizeof *b->beta);
        b->coef = lg_calloc(4 * N, sizeof *b->coef);
        b->scale = lg_calloc(N, sizeof *b->scale);
        b->G0 = lg_calloc(N * N, sizeof *b->G0);
        b->G2 = lg_calloc(N * N, sizeof *b->G2);
    }
    int rc = -1;
    if (b && b->beta && b->coef && b->scale && b->G0 && b->G2) {
        if (k == LG_BEAM_POLYNOMIAL) {
            b->npoints = n + b->p + b->q + 24;
            b->slack = ROUNDING_SLACK * (1 + n);
            rc = polynomials(b);
        } else {
            rc = k == LG_BEAM_SINE ? (sine_series(b), 0) : normal_modes(b);
            b->npoints = (int)ceil(b->beta[n - 1]) + 32;
            b->slack = ROUNDING_SLACK * (1 + b->beta[n - 1]);
        }
    }
    if (rc != 0) {
        lg_beam_basis_free(b);
        lg_err_set(err, LG_ERR_NOMEM, "out of memory");
        return NULL;
    }
    return b;
}

/* ---------------------------------------------------------------------------
 * Shapes as expressions.
 * ------------------------------------------------------------------------- */
static lg_ex num(lg_arena *a, double v) { return lg_ex_num(a, v); }

static lg_ex trig_exp_ex(lg_arena *a, const double c[4], double beta, lg_ex u)
{
    lg_ex bu = lg_ex_mul(a, num(a, beta), u);
    lg_ex terms[4] = {
        lg_ex_mul(a, num(a, c[0]), lg_ex_fn1(a, LG_FN_COS, bu)),
        lg_ex_mul(a, num(a, c[1]), lg_ex_fn1(a, LG_FN_SIN, bu)),
        lg_ex_mul(a, num(a, c[2]), lg_ex_fn1(a, LG_FN_EXP, lg_ex_neg(a, bu))),
        lg_ex_mul(a, num(a, c[3]), lg_ex_fn1(a, LG_FN_EXP, lg_ex_sub(a, bu, num(a, beta)))),
    };
    return lg_ex_sum(a, 4, terms);
}

/* All N polynomial shapes in xi from one pass of the Jacobi recurrence:
 * J_k is built from the shared J_{k-1} and J_{k-2}, so the N shapes cost
 * O(N^2) nodes together rather than O(N^2) each. */
static void polynomial_all_ex(lg_arena *a, const lg_beam_basis *b, lg_ex xi, lg_ex *out)
{
    int ja = 2 * b->q, jb = 2 * b->p;
    lg_ex s = lg_ex_sub(a, lg_ex_mul(a, lg_ex_int(a, 2), xi), lg_ex_int(a, 1));
    lg_ex p0 = lg_ex_int(a, 1);
    lg_ex p1 =
        lg_ex_add(a, lg_ex_mul(a, lg_ex_rat(a, ja + jb + 2, 2), s), lg_ex_rat(a, ja - jb, 2));
    lg_ex g = lg_ex_mul(a, lg_ex_powi(a, xi, b->p),
                        lg_ex_powi(a, lg_ex_sub(a, lg_ex_int(a, 1), xi), b->q));
    for (int k = 0; k < b->n; k++) {
        if (k >= 2) {
            double A, B, C;
            jacobi_step(k, ja, jb, &A, &B, &C);
            lg_ex L = lg_ex_add(a, lg_ex_mul(a, num(a, A), s), num(a, B));
            lg_ex J = lg_ex_sub(a, lg_ex_mul(a, L, p1), lg_ex_mul(a, num(a, C), p0));
            p0 = p1;
            p1 = J;
        }
        out[k] = lg_ex_product(a, 3, (lg_ex[]){num(a, b->scale[k]), g, k == 0 ? p0 : p1});
    }
}

/* phi_n in the (symbol or expression) u, before mirroring. */
static lg_ex base_shape_ex(lg_arena *a, const lg_beam_basis *b, int n, lg_ex u)
{
    if (b->kind == LG_BEAM_SINE || b->support == LG_BEAM_PINNED_PINNED)
        return lg_ex_mul(a, num(a, b->scale[n]),
                         lg_ex_fn1(a, LG_FN_SIN, lg_ex_mul(a, num(a, (n + 1) * PI), u)));
    if (n == 0 && b->nrigid > 0) return lg_ex_int(a, 1);
    if (n == 1 && b->nrigid > 1)
        return lg_ex_mul(a, num(a, SQRT3),
                         lg_ex_sub(a, lg_ex_mul(a, lg_ex_int(a, 2), u), lg_ex_int(a, 1)));
    return trig_exp_ex(a, b->coef + 4 * n, b->beta[n], u);
}

/* sum_n amp[n] phi_n^(deriv)(xi) with xi a number: one pass over the shapes. */
static lg_ex field_at_number(lg_arena *a, const lg_beam_basis *b, int deriv, double xi,
                             const lg_ex *amp, lg_ex *terms)
{
    double(*d)[4] = lg_malloc((size_t)b->n * sizeof *d);
    if (!d) return lg_ex_fail(a, LG_EX_ENOMEM);
    lg_beam_shapes(b, xi, d);
    for (int n = 0; n < b->n; n++) terms[n] = lg_ex_mul(a, amp[n], num(a, d[n][deriv]));
    lg_free(d);
    return lg_ex_sum(a, (size_t)b->n, terms);
}

lg_ex lg_beam_field_ex(lg_arena *a, const lg_beam_basis *b, int deriv, lg_ex xi,
                       const lg_ex *amp)
{
    if (xi == LG_EX_NONE) return LG_EX_NONE;
    lg_ex *terms = lg_malloc((size_t)b->n * sizeof *terms);
    if (!terms) return lg_ex_fail(a, LG_EX_ENOMEM);
    lg_ex r;
    if (lg_ex_is_num(a, xi)) {
        r = field_at_number(a, b, deriv, lg_ex_num_value(a, xi), amp, terms);
    } else {
        /* Written in a placeholder u, differentiated in it, and then u := xi
         * once for the whole sum (one substitution shares the work of the
         * recurrence between the shapes). */
        lg_ex u = lg_sym(a, "xi@beam", LG_SYM_OTHER, 0);
        lg_ex arg = b->reversed ? lg_ex_sub(a, lg_ex_int(a, 1), u) : u;
        if (b->kind == LG_BEAM_POLYNOMIAL) polynomial_all_ex(a, b, arg, terms);
        else
            for (int n = 0; n < b->n; n++) terms[n] = base_shape_ex(a, b, n, arg);
        for (int n = 0; n < b->n; n++)
            terms[n] = lg_ex_mul(a, amp[n], deriv ? lg_ex_diff(a, terms[n], u) : terms[n]);
        r = lg_ex_subst(a, lg_ex_sum(a, (size_t)b->n, terms), 1, &u, &xi);
    }
    lg_free(terms);
    return r;
}

/* ---------------------------------------------------------------------------
 * Generalized matrices and forces.
 *
 * A property sampled at the Gauss nodes, prop(l xi_k), is split into terms
 * c * R with c a number and R the rest (a product of params, functions of
 * t, ...).  Equal R (one node in the hash-consed DAG) across nodes share
 * one column, so the quadrature sum over k becomes, per distinct R, a
 * number computed here in double: a tapered beam m0 (1 - x/2l) has one R
 * (m0), and a load p0 sin(W t) one R (p0 sin(W t)).
 * ------------------------------------------------------------------------- */
typedef struct split_term {
    int node; /* quadrature node k */
    int col;  /* which distinct factor */
    double c;
} split_term;

typedef struct splitter {
    lg_ex *R; /* distinct factors */
    int nR;
    size_t capR;
    int *slots; /* hash of R ids -> index + 1 */
    size_t nslots;
    split_term *t;
    size_t nt, capt;
} splitter;

static void splitter_free(splitter *s)
{
    lg_free(s->R);
    lg_free(s->slots);
    lg_free(s->t);
}

static bool splitter_grow_slots(splitter *s)
{
    size_t nn = s->nslots ? 2 * s->nslots : 64;
    int *ns = lg_calloc(nn, sizeof *ns);
    if (!ns) return false;
    for (int i = 0; i < s->nR; i++) {
        size_t j = lg_hash_mix64(s->R[i]) & (nn - 1);
        while (ns[j]) j = (j + 1) & (nn - 1);
        ns[j] = i + 1;
    }
    lg_free(s->slots);
    s->slots = ns;
    s->nslots = nn;
    return true;
}

/* The column of factor R (added when new), or -1 when out of memory. */
static int splitter_column(splitter *s, lg_ex R)
{
    if (2 * ((size_t)s->nR + 1) > s->nslots && !splitter_grow_slots(s)) return -1;
    size_t j = lg_hash_mix64(R) & (s->nslots - 1);
    for (; s->slots[j]; j = (j + 1) & (s->nslots - 1))
        if (s->R[s->slots[j] - 1] == R) return s->slots[j] - 1;
    if (!lg_grow((void **)&s->R, &s->capR, (size_t)s->nR + 1, sizeof *s->R)) return -1;
    s->R[s->nR] = R;
    s->slots[j] = s->nR + 1;
    return s->nR++;
}

static bool splitter_add(splitter *s, lg_arena *a, int node, lg_ex term)
{
    double c = 1;
    lg_ex R = term;
    if (lg_ex_is_num(a, term)) {
        c = lg_ex_num_value(a, term);
        R = lg_ex_int(a, 1);
    } else if (lg_ex_op(a, term) == LG_OP_MUL && lg_ex_is_num(a, lg_ex_arg(a, term, 0))) {
        uint32_t n = lg_ex_nargs(a, term);
        c = lg_ex_num_value(a, lg_ex_arg(a, term, 0));
        lg_ex *rest = lg_malloc((size_t)n * sizeof *rest);
        if (!rest) return false;
        for (uint32_t i = 1; i < n; i++) rest[i - 1] = lg_ex_arg(a, term, i);
        R = lg_ex_product(a, n - 1, rest);
        lg_free(rest);
    }
    if (R == LG_EX_NONE) return false;
    if (c == 0) return true;
    int col = splitter_column(s, R);
    if (col < 0) return false;
    if (!lg_grow((void **)&s->t, &s->capt, s->nt + 1, sizeof *s->t)) return false;
    s->t[s->nt++] = (split_term){node, col, c};
    return true;
}

/* Samples prop at x = l xi_k and splits every sample into terms. */
static bool split_samples(splitter *s, lg_arena *a, lg_ex prop, lg_ex x, lg_ex length,
                          const double *xi, int P)
{
    for (int k = 0; k < P; k++) {
        lg_ex at = lg_ex_mul(a, length, num(a, xi[k]));
        /* multiplied out, so that k*(c1 q1 + c2 q2) at each node splits into
         * terms on the factors k*q1, k*q2 shared by every node */
        lg_ex v = lg_ex_expand(a, lg_ex_subst(a, prop, 1, &x, &at));
        if (v == LG_EX_NONE) return false;
        if (lg_ex_op(a, v) == LG_OP_ADD) {
            for (uint32_t i = 0; i < lg_ex_nargs(a, v); i++)
                if (!splitter_add(s, a, k, lg_ex_arg(a, v, i))) return false;
        } else if (!splitter_add(s, a, k, v)) {
            return false;
        }
    }
    return true;
}

/* The arena's error if it has one, else out of memory (an allocation of
 * this file's own). */
static lg_status failed(lg_arena *a, lg_err *err, const char *what)
{
    lg_ex_status st = lg_ex_error(a);
    if (st == LG_EX_OK) return lg_err_set(err, LG_ERR_NOMEM, "%s: out of memory", what);
    return lg_err_set(err, lg_ex_status_code(st), "%s: %s", what, lg_ex_status_message(st));
}

/* The shapes (derivative `deriv`) at the nodes: f[k*N + n]. */
static double *shape_table(const lg_beam_basis *b, int deriv, const double *xi, int P)
{
    size_t N = (size_t)b->n;
    double *f = lg_malloc((size_t)P * N * sizeof *f), (*d)[4] = lg_malloc(N * sizeof *d);
    if (!f || !d) {
        lg_free(f);
        lg_free(d);
        return NULL;
    }
    for (int k = 0; k < P; k++) {
        lg_beam_shapes(b, xi[k], d);
        for (size_t n = 0; n < N; n++) f[(size_t)k * N + n] = d[n][deriv];
    }
    lg_free(d);
    return f;
}

typedef struct quad {
    int P;
    double *x, *w; /* nodes, weights (one allocation) */
    double *f;     /* shape table */
    splitter s;
} quad;

static void quad_free(quad *q)
{
    lg_free(q->x);
    lg_free(q->f);
    splitter_free(&q->s);
}

static lg_status quad_setup(quad *q, lg_arena *a, const lg_beam_basis *b, int deriv,
                            lg_ex length, lg_ex prop, lg_ex x, lg_err *err)
{
    memset(q, 0, sizeof *q);
    q->P = b->npoints;
    q->x = lg_malloc(2 * (size_t)q->P * sizeof *q->x);
    if (!q->x) return failed(a, err, "beam quadrature");
    q->w = q->x + q->P;
    lg_beam_gauss(q->P, q->x, q->w);
    q->f = shape_table(b, deriv, q->x, q->P);
    if (!q->f || !split_samples(&q->s, a, prop, x, length, q->x, q->P))
        return failed(a, err, "beam quadrature");
    return LG_OK;
}

/* The quadrature sums of a matrix or load, per distinct factor and entry:
 * A, and B the sums of the magnitudes of their terms (for snap); buf is
 * combine's room for one entry's terms. */
typedef struct sums {
    double *A, *B; /* one allocation */
    lg_ex *buf;
    size_t size; /* entries times factors */
} sums;

static bool sums_new(sums *s, size_t entries, size_t nR)
{
    s->size = entries * (nR ? nR : 1);
    s->A = lg_calloc(2 * s->size, sizeof *s->A);
    s->B = s->A ? s->A + s->size : NULL;
    s->buf = lg_malloc((nR ? nR : 1) * sizeof *s->buf);
    return s->A && s->buf;
}

static void sums_snap(sums *s, double slack)
{
    for (size_t i = 0; i < s->size; i++) s->A[i] = snap(s->A[i], s->B[i], slack);
}

static void sums_free(sums *s)
{
    lg_free(s->A);
    lg_free(s->buf);
}

/* Sum over distinct factors: scale * sum_r A[r] R_r (zero A skipped). */
static lg_ex combine(lg_arena *a, lg_ex scale, const splitter *s, const double *A,
                     size_t stride, lg_ex *buf)
{
    size_t n = 0;
    for (int r = 0; r < s->nR; r++) {
        double v = A[(size_t)r * stride];
        if (v != 0) buf[n++] = lg_ex_mul(a, num(a, v), s->R[r]);
    }
    if (n == 0) return lg_ex_int(a, 0);
    return lg_ex_mul(a, scale, lg_ex_sum(a, n, buf));
}

static int uniform_matrix(lg_arena *a, const lg_beam_basis *b, int deriv, lg_ex scale,
                          lg_ex prop, lg_ex *out)
{
    const double *G = lg_beam_basis_gram(b, deriv);
    int N = b->n;
    lg_ex sp = lg_ex_mul(a, scale, prop), zero = lg_ex_int(a, 0);
    for (int i = 0; i < N * N; i++) out[i] = G[i] == 0 ? zero : lg_ex_mul(a, num(a, G[i]), sp);
    return 0;
}

lg_status lg_beam_matrix(lg_arena *a, const lg_beam_basis *b, int deriv, lg_ex length,
                         lg_ex prop, lg_ex x, lg_ex *out, lg_err *err)
{
    int N = b->n;
    lg_ex scale = deriv == 0 ? length : lg_ex_powi(a, length, -3);
    if (scale == LG_EX_NONE || prop == LG_EX_NONE) return failed(a, err, "beam matrix");
    bool varies = lg_ex_contains(a, prop, x);
    if ((varies || (b->kind == LG_BEAM_POLYNOMIAL && deriv == 2)) &&
        N > LG_BEAM_MAX_DENSE_MODES) {
        /* Every pair of modes couples: N^2 terms in T or V, and the
         * derivation's Hessian grows as N^3 (500 modes: about 10 s). */
        return lg_err_set(err, LG_ERR_LIMIT,
                          "%s couples every pair of modes (%d modes: %d distinct %s "
                          "entries); such a beam takes at most %d modes (the normal basis "
                          "of a uniform beam, whose matrices are diagonal, takes up to %d)",
                          varies ? (deriv == 0 ? "a mass that varies along the beam"
                                               : "a stiffness EI that varies along the beam")
                                 : "the polynomial basis",
                          N, N * (N + 1) / 2, deriv == 0 ? "mass" : "stiffness",
                          LG_BEAM_MAX_DENSE_MODES, LG_BEAM_MAX_MODES);
    }
    if (!varies) {
        uniform_matrix(a, b, deriv, scale, prop, out);
        for (int i = 0; i < N * N; i++)
            if (out[i] == LG_EX_NONE) return failed(a, err, "beam matrix");
        return LG_OK;
    }
    quad q;
    lg_status rc = quad_setup(&q, a, b, deriv, length, prop, x, err);
    if (rc != LG_OK) {
        quad_free(&q);
        return rc;
    }
    size_t pairs = (size_t)N * (size_t)(N + 1) / 2, nR = (size_t)q.s.nR;
    if (pairs * nR > LG_BEAM_MAX_DENSE_TERMS) {
        lg_err_set(err, LG_ERR_LIMIT,
                   "the property varies with x in a way that splits into %zu "
                   "distinct factors at the %d quadrature points: %zu terms for %d "
                   "modes, beyond the limit of %d (use fewer modes)",
                   nR, q.P, pairs * nR, N, LG_BEAM_MAX_DENSE_TERMS);
        quad_free(&q);
        return LG_ERR_LIMIT;
    }
    /* A[r * pairs + pair(m, n)]: the quadrature sums per factor */
    sums S;
    rc = sums_new(&S, pairs, nR) ? LG_OK : failed(a, err, "beam matrix");
    double *A = S.A, *B = S.B;
    for (size_t i = 0; rc == LG_OK && i < q.s.nt; i++) {
        const split_term *t = &q.s.t[i];
        const double *fk = q.f + (size_t)t->node * (size_t)N;
        double *Ar = A + (size_t)t->col * pairs, *Br = B + (size_t)t->col * pairs;
        double wc = q.w[t->node] * t->c;
        for (int m = 0, pr = 0; m < N; m++)
            for (int n = m; n < N; n++, pr++) {
                double term = wc * fk[m] * fk[n];
                Ar[pr] += term;
                Br[pr] += fabs(term);
            }
    }
    if (rc == LG_OK) sums_snap(&S, b->slack);
    for (int m = 0, pr = 0; rc == LG_OK && m < N; m++)
        for (int n = m; n < N; n++, pr++) {
            lg_ex e = combine(a, scale, &q.s, A + pr, pairs, S.buf);
            out[m * N + n] = out[n * N + m] = e;
            if (e == LG_EX_NONE) rc = failed(a, err, "beam matrix");
        }
    sums_free(&S);
    quad_free(&q);
    return rc;
}

lg_status lg_beam_load(lg_arena *a, const lg_beam_basis *b, lg_ex length, lg_ex p, lg_ex x,
                       lg_ex *out, lg_err *err)
{
    int N = b->n;
    if (length == LG_EX_NONE || p == LG_EX_NONE) return failed(a, err, "beam load");
    quad q;
    lg_status rc = quad_setup(&q, a, b, 0, length, p, x, err);
    if (rc != LG_OK) {
        quad_free(&q);
        return rc;
    }
    size_t nR = (size_t)q.s.nR;
    if ((size_t)N * nR > LG_BEAM_MAX_DENSE_TERMS) {
        lg_err_set(err, LG_ERR_LIMIT,
                   "the load splits into %zu distinct factors at the %d quadrature "
                   "points: %zu terms for %d modes, beyond the limit of %d",
                   nR, q.P, (size_t)N * nR, N, LG_BEAM_MAX_DENSE_TERMS);
        quad_free(&q);
        return LG_ERR_LIMIT;
    }
    sums S;
    rc = sums_new(&S, (size_t)N, nR) ? LG_OK : failed(a, err, "beam load");
    double *A = S.A, *B = S.B;
    for (size_t i = 0; rc == LG_OK && i < q.s.nt; i++) {
        const split_term *t = &q.s.t[i];
        const double *fk = q.f + (size_t)t->node * (size_t)N;
        double wc = q.w[t->node] * t->c;
        for (int n = 0; n < N; n++) {
            size_t at = (size_t)t->col * (size_t)N + (size_t)n;
            A[at] += wc * fk[n];
            B[at] += fabs(wc * fk[n]);
        }
    }
    if (rc == LG_OK) sums_snap(&S, b->slack);
    for (int n = 0; rc == LG_OK && n < N; n++) {
        out[n] = combine(a, length, &q.s, A + n, (size_t)N, S.buf);
        if (out[n] == LG_EX_NONE) rc = failed(a, err, "beam load");
    }
    sums_free(&S);
    quad_free(&q);
    return rc;
}
