/* beam.h - Euler-Bernoulli beams by assumed modes: shape functions, the
 * roots of their characteristic equations, Gauss-Legendre quadrature, and the
 * generalized masses, stiffnesses and forces as expressions.
 *
 * A beam lies along 0 <= x <= l.  Its deflection is
 *     w(x, t) = sum_n q_n(t) phi_n(x / l),
 * with the shape functions phi_n written in the normalized coordinate
 * xi = x / l, so that every matrix is a number times the params:
 *     T = 1/2 sum M_mn q_m' q_n',  M_mn = l     int_0^1 mass(l xi) phi_m phi_n dxi
 *     V = 1/2 sum K_mn q_m q_n,    K_mn = l^-3  int_0^1 EI(l xi) phi_m'' phi_n'' dxi
 *     Q_n = l int_0^1 p(l xi, t) phi_n dxi
 * (primes on phi are d/dxi).
 *
 * Bases (lg_beam_kind):
 *   NORMAL      the free-vibration modes of the uniform beam with the given
 *               supports, normalized to int_0^1 phi_m phi_n dxi = delta_mn
 *               (the source's (1/l) int f_m f_n dx = delta_mn); free-free
 *               starts with its two rigid-body modes 1 and sqrt(3)(2 xi - 1).
 *               Written as
 *                 a1 cos(b xi) + a2 sin(b xi) + a3 e^{-b xi} + a4 e^{-b (1 - xi)}
 *               (every term O(1)), not as cosh - cos - alpha (sinh - sin),
 *               which cancels e^b against e^b and has no digit left past
 *               the 10th mode.
 *   SINE        sin(n pi xi), not normalized (int = 1/2): the source's Example
 *               4.  Pinned-pinned only.
 *   POLYNOMIAL  g(xi) P_{n-1}^{(2q, 2p)}(2 xi - 1), g = xi^p (1 - xi)^q the
 *               factor that meets the geometric conditions (clamped: power 2,
 *               pinned: 1, free: 0), P^{(a,b)} the Jacobi polynomials: they
 *               span g(xi) {1, xi, ..., xi^(N-1)} (xi^2 .. xi^(N+1) for
 *               clamped-free) and are orthonormal in L2(0, 1) by construction
 *               (Gram-Schmidt done analytically), so the mass matrix of a
 *               uniform beam is exactly m l I and the basis stays well
 *               conditioned at 50 terms, where plain monomials would not.
 *
 * Errors: base/error.h's convention (lg_err last; lg_status or NULL).
 *
 * Prefix: lg_beam_.
 */
#ifndef LG_BEAM_H
#define LG_BEAM_H

#include "base/error.h"
#include "sym/expr.h"

#include <stdbool.h>
#include <stddef.h>

#define LG_BEAM_MAX_MODES 500
/* Modes of a beam whose mass or stiffness matrix is dense (a property that
 * varies along x, or the polynomial basis's stiffness): N^2 terms each. */
#define LG_BEAM_MAX_DENSE_MODES 100
/* A beam whose mass or EI varies with x puts N(N+1)/2 entries times R
 * distinct param factors at the quadrature points into T or V, and the
 * derivation's cost grows with their number times N: beyond this many (a
 * load: N times R) the beam is refused with a message.  An 80-mode
 * EI = EI0*(1 - x + 2*l)^6 with l a param has R = 282: 913680 terms, which
 * took 8 s to check (tests/bad case 112). */
#define LG_BEAM_MAX_DENSE_TERMS 20000
/* Quadrature terms of a varying torsion field (lifting.c): beyond this it
 * is refused rather than left to fill the arena. */
#define LG_BEAM_MAX_TERMS 4000000

typedef enum lg_beam_support { /* the end at x = 0 first */
                               LG_BEAM_CLAMPED_FREE,
                               LG_BEAM_FREE_CLAMPED,
                               LG_BEAM_PINNED_PINNED,
                               LG_BEAM_CLAMPED_CLAMPED,
                               LG_BEAM_CLAMPED_PINNED,
                               LG_BEAM_PINNED_CLAMPED,
                               LG_BEAM_FREE_FREE,
                               LG_BEAM_SUPPORT_COUNT_
} lg_beam_support;

typedef enum lg_beam_kind {
    LG_BEAM_NORMAL,
    LG_BEAM_SINE,
    LG_BEAM_POLYNOMIAL,
    LG_BEAM_KIND_COUNT_
} lg_beam_kind;

/* "clamped-free", ...; lookup returns -1 for an unknown name. */
const char *lg_beam_support_name(lg_beam_support s);
int lg_beam_support_lookup(const char *name, size_t len);
const char *lg_beam_kind_name(lg_beam_kind k);
int lg_beam_kind_lookup(const char *name, size_t len);

/* The n-th positive root (n >= 1) of the support's characteristic equation,
 * b = k l, to full double precision:
 *   clamped-free, free-clamped     cos b cosh b + 1 = 0   (1.8751, 4.6941, ...)
 *   clamped-clamped, free-free     cos b cosh b = 1       (4.7300, 7.8532, ...)
 *   clamped-pinned, pinned-clamped tan b = tanh b         (3.9266, 7.0686, ...)
 *   pinned-pinned                  sin b = 0              (n pi)
 * Each is solved in a form scaled by e^-b (so nothing overflows) by
 * Newton's method inside a bracket that holds exactly that root, from the
 * asymptotic estimate (2n-1) pi/2, (2n+1) pi/2, (4n+1) pi/4.  NaN for
 * n < 1 or a bad support. */
double lg_beam_root(lg_beam_support s, int n);
/* The scaled characteristic function whose root lg_beam_root returns
 * (e.g. cos b (1 + e^-2b) + 2 e^-b for clamped-free), for residual checks. */
double lg_beam_characteristic(lg_beam_support s, double b);

/* Gauss-Legendre rule of n points (1 <= n <= 100000) on [0, 1]: nodes in
 * ascending order, weights summing to 1; exact for polynomials of degree
 * 2n - 1.  Returns 0, or -1 for a bad n. */
int lg_beam_gauss(int n, double *nodes, double *weights);

/* ---- a basis: N shape functions of one support and kind ------------------ */
typedef struct lg_beam_basis lg_beam_basis;

/* NULL with a message in err (LG_ERR_USAGE: a sine basis for a support
 * other than pinned-pinned; LG_ERR_LIMIT: n out of 1..LG_BEAM_MAX_MODES;
 * LG_ERR_NOMEM). */
lg_beam_basis *lg_beam_basis_new(lg_beam_support s, lg_beam_kind k, int n, lg_err *err);
void lg_beam_basis_free(lg_beam_basis *b);
int lg_beam_basis_count(const lg_beam_basis *b);
lg_beam_support lg_beam_basis_support(const lg_beam_basis *b);
lg_beam_kind lg_beam_basis_kind(const lg_beam_basis *b);
/* The wavenumber b_n of shape n (0-based) of a NORMAL or SINE basis: the
 * shape satisfies phi'''' = b^4 phi (0 for a rigid-body mode); NaN for a
 * polynomial basis. */
double lg_beam_basis_beta(const lg_beam_basis *b, int n);
/* Gauss points the basis needs for exact products phi_m phi_n (and their
 * second derivatives) times a smooth property. */
int lg_beam_basis_quadrature_points(const lg_beam_basis *b);

/* phi_n and its first three derivatives in xi at xi (0-based n):
 * d[0] = phi, d[1] = phi', d[2] = phi'', d[3] = phi'''. */
void lg_beam_shape(const lg_beam_basis *b, int n, double xi, double d[4]);
/* All N shapes at xi: d[n][0..3] as lg_beam_shape (one pass of the
 * recurrence for polynomials: O(N) rather than O(N^2)). */
void lg_beam_shapes(const lg_beam_basis *b, double xi, double (*d)[4]);
/* The exact Gram matrices of the basis (n*n row-major), used for uniform
 * properties: G0 = int phi_m phi_n, G2 = int phi_m'' phi_n''.  For NORMAL
 * and SINE they are diagonal by orthogonality (exact zeros off it); for
 * POLYNOMIAL G0 = I and G2 is summed by an exact Gauss rule. */
const double *lg_beam_basis_gram(const lg_beam_basis *b, int deriv);

/* ---- expressions ---------------------------------------------------------------- */
/* The field sum_n amp[n] phi_n^(deriv)(xi) (deriv 0 or 1; amp[0..N-1], the
 * modes' amplitudes) as an expression of the expression xi: the shapes are
 * numbers when xi is a number (computed in double), otherwise written out
 * with cos, sin, exp or the Jacobi recurrence in xi (so a station X/l that
 * depends on params, coordinates or t stays exact under --set and in
 * time).  Costs O(N) nodes for a number xi, O(N^2) for a polynomial basis
 * at a symbolic xi. */
lg_ex lg_beam_field_ex(lg_arena *a, const lg_beam_basis *b, int deriv, lg_ex xi,
                       const lg_ex *amp);

/* The generalized mass (deriv 0, scale = l) or stiffness (deriv 2, scale =
 * l^-3) matrix: out[m*N + n] = scale * int_0^1 prop(l xi) phi_m^(d) phi_n^(d).
 * `prop` is an expression of params and of the symbol x (the position along
 * the beam); `length` an expression of params.  When prop does not contain
 * x the exact Gram matrix is used; otherwise a Gauss rule of
 * lg_beam_basis_quadrature_points points, with prop(l xi_k) split into
 * numeric coefficients times a few distinct factors so that the quadrature
 * sums are numbers.  Returns LG_OK, or the status with a message in err
 * (LG_ERR_NOMEM: out of memory or the arena's error, by lg_ex_status_code;
 * LG_ERR_LIMIT: LG_BEAM_MAX_DENSE_MODES or _TERMS exceeded). */
lg_status lg_beam_matrix(lg_arena *a, const lg_beam_basis *b, int deriv, lg_ex length,
                         lg_ex prop, lg_ex x, lg_ex *out, lg_err *err);
/* The generalized forces of a distributed load p(x, t):
 * out[n] = l int_0^1 p(l xi, t) phi_n dxi, with p(l xi_k, t) separated into
 * numeric coefficients times distinct factors as above, so that a load
 * g(x) h(t) costs one multiplication by h(t) per coordinate.  Errors as
 * lg_beam_matrix. */
lg_status lg_beam_load(lg_arena *a, const lg_beam_basis *b, lg_ex length, lg_ex p, lg_ex x,
                       lg_ex *out, lg_err *err);
#endif
