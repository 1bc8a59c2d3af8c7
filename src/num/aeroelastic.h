/* aeroelastic.h - divergence and flutter of a linear aeroelastic system
 *
 *     M q'' + C q' + K q = q_dyn Q(k) q,     q_dyn = rho U^2 / 2,
 *
 * n generalized coordinates (a typical section's h and alpha, or a wing's
 * assumed modes), with the aerodynamic matrix Q(k) of an lg_aero_model
 * (aero.h) under one aerodynamic theory; k = omega b / U with b the model's
 * reference semi-chord (aero->bref).
 *
 * Methods:
 *  - Divergence: K - q_dyn A0 singular, A0 = Q(0) (real): the generalized
 *    eigenproblem K x = q_dyn A0 x (QZ), lowest positive real root.
 *  - p-k (the default, as Nastran's PK): at each speed U and for each mode,
 *    the aerodynamics split into stiffness and damping at the mode's own k,
 *        [M p^2 + (C - q_dyn (b/U) Im Q(k)/k) p + (K - q_dyn Re Q(k))] phi = 0,
 *    and k iterated to k = Im(p) b / U.  Reported per mode: p, the
 *    frequency Im p, Nastran's damping g = 2 Re p / Im p, and the damping
 *    ratio zeta = -Re p / |p|.  Exact wherever Re p = 0 (so at a flutter
 *    point), an approximation of the true damping elsewhere.
 *  - k (V-g): for each given k, harmonic motion with an artificial
 *    structural damping g sustaining it,
 *        [-omega^2 M + (1 + i g) K - q_dyn Q(k)] phi = 0,  U = omega b / k,
 *    i.e. (M + rho b^2/(2 k^2) Q(k)) phi = lambda K phi (complex QZ) with
 *    lambda = (1 + i g)/omega^2.  g > 0 means the real structure (g = 0) is
 *    unstable there.  Viscous damping C must be zero (use g, or p-k).
 *
 * Modes are labelled by the in-vacuo natural modes (ascending frequency)
 * and tracked from point to point by eigenvector correlation (MAC of the
 * displacement part), never by sorting frequencies.  A crossing is where a
 * tracked mode's damping (p-k: Re p; k: g) changes sign between two
 * points; it is refined by Brent's method (p-k: on the speed; k: on the
 * reduced frequency) to a relative tolerance opts.rtol on the speed.
 *
 * Errors: the lg_aeroelastic_status enum (tests and callers tell its cases apart)
 * with err filled as base/error.h says.
 *
 * Prefix: lg_aeroelastic_ (the public lg_flutter_* of lagrange.h are api/api_flutter.c's).
 */
#ifndef LG_AEROELASTIC_H
#define LG_AEROELASTIC_H

#include "num/aero.h"

#include "base/complex_compat.h"
#include <stdbool.h>
#include <stddef.h>

#include "base/error.h"

typedef enum lg_aeroelastic_status {
    LG_AEROELASTIC_OK = 0,
    LG_AEROELASTIC_EINVAL, /* bad arguments (sizes, speeds, density, C with the k method) */
    LG_AEROELASTIC_ENONFINITE, /* a NaN or infinite input */
    LG_AEROELASTIC_ENOMEM,
    LG_AEROELASTIC_ESTRUCT, /* M singular, or the structure unstable at U = 0 */
    LG_AEROELASTIC_EEIGEN,  /* an eigen solution failed */
    LG_AEROELASTIC_EAERO    /* the aerodynamic model failed */
} lg_aeroelastic_status;

typedef enum lg_aeroelastic_method {
    LG_AEROELASTIC_PK = 0,
    LG_AEROELASTIC_K
} lg_aeroelastic_method;

typedef struct lg_aeroelastic_opts {
    double ktol;       /* p-k: |k_new - k| <= ktol max(k, kmin) is converged (1e-9) */
    int maxiter;       /* p-k: iterations per mode and speed (200) */
    double kmin;       /* p-k: floor on k; a root with Im p b/U below it is a real
                        * (zero-frequency) root, its aerodynamics evaluated at kmin,
                        * where Theodorsen's Im C(k)/k ~ ln k is finite (1e-4) */
    double rtol;       /* crossing refinement: relative tolerance on the speed (1e-10) */
    bool refine;       /* refine crossings (true) */
    bool continuation; /* p-k: solve each speed from the last by Newton's method on
                        * the bordered eigenproblem, verified, with QZ where it is in
                        * doubt (true); false: QZ at every iteration */
} lg_aeroelastic_opts;

lg_aeroelastic_opts lg_aeroelastic_default_opts(void);

typedef struct lg_aeroelastic_problem {
    int n;
    const double *M, *C, *K;   /* n x n row-major; C may be NULL */
    double rho;                /* air density, > 0 */
    const lg_aero_model *aero; /* aero->n == n; aero->bref is b */
    lg_aero_theory theory;
    const lg_aeroelastic_opts *opts; /* NULL: lg_aeroelastic_default_opts() */
} lg_aeroelastic_problem;

typedef enum lg_aeroelastic_point_status {
    LG_AEROELASTIC_PT_OK = 0,
    LG_AEROELASTIC_PT_REAL,   /* p-k: a real (zero-frequency) root; g undefined (NaN) */
    LG_AEROELASTIC_PT_NOCONV, /* p-k: k did not converge (values of the last iterate) */
    LG_AEROELASTIC_PT_NONE    /* k method: no root with omega^2 > 0 left for the mode */
} lg_aeroelastic_point_status;

typedef struct lg_aeroelastic_point {
    double speed; /* U */
    double k;     /* omega b / U */
    double omega; /* rad/s */
    double freq_hz;
    double g;          /* p-k: 2 Re p / Im p; k method: the required structural damping */
    double zeta;       /* p-k: -Re p / |p|; k method: -g/2 */
    double p_re, p_im; /* p-k: the root p; k method: (g omega / 2, omega) */
    double mac;        /* correlation with the same mode at the previous point
                        * (first point: with its in-vacuo mode) */
    int status;        /* lg_aeroelastic_point_status */
} lg_aeroelastic_point;

typedef struct lg_aeroelastic_crossing {
    int mode;        /* 0-based, in the in-vacuo labelling */
    bool onset;      /* the damping becomes positive as the speed increases */
    bool divergence; /* p-k: a real root crossing zero (static divergence) */
    bool refined;    /* refined to opts.rtol (else linear interpolation) */
    double speed, k, omega, freq_hz;
} lg_aeroelastic_crossing;

typedef struct lg_aeroelastic_result {
    lg_aeroelastic_method method;
    lg_aero_theory theory;
    int n;
    int nmodes;                   /* = n */
    int npoints;                  /* speeds (p-k) or reduced frequencies (k) */
    lg_aeroelastic_point *points; /* point i of mode j at points[i*nmodes + j] */
    double *omega0;               /* nmodes in-vacuo natural frequencies, rad/s */
    int ncrossings;
    lg_aeroelastic_crossing *crossings; /* in order of speed */
    size_t capcrossings;                /* allocated length of crossings */
    bool flutter;                       /* an onset crossing that is not divergence */
    lg_aeroelastic_crossing first;      /* when flutter: the lowest-speed such onset */
    int nunconverged;                   /* points with status NOCONV */
    int nambiguous;                     /* p-k: two modes converged on one root at a speed */
    int ncontinued;                     /* p-k: speeds solved by continuation (no QZ) */
} lg_aeroelastic_result;

/* The p-k method at nspeeds strictly increasing positive speeds. */
int lg_aeroelastic_pk(const lg_aeroelastic_problem *prob, const double *speeds, int nspeeds,
                      lg_aeroelastic_result *out, lg_err *err);

/* The k method at nk positive reduced frequencies, in the order given
 * (tracking follows that order; descending k is ascending speed). */
int lg_aeroelastic_k(const lg_aeroelastic_problem *prob, const double *kvals, int nk,
                     lg_aeroelastic_result *out, lg_err *err);

void lg_aeroelastic_result_free(lg_aeroelastic_result *r);

typedef struct lg_aeroelastic_divergence_result {
    bool found;
    double qdyn;   /* lowest positive divergence dynamic pressure */
    double speed;  /* sqrt(2 qdyn / rho) */
    double *shape; /* n: its shape (unit 2-norm, largest entry positive) */
    int nroots;
    double *roots; /* all positive real divergence pressures, ascending */
} lg_aeroelastic_divergence_result;

int lg_aeroelastic_divergence(const lg_aeroelastic_problem *prob,
                              lg_aeroelastic_divergence_result *out, lg_err *err);
void lg_aeroelastic_divergence_result_free(lg_aeroelastic_divergence_result *d);

/* --- the typical section ---------------------------------------------------- */

/* Plunge h (down) and pitch alpha (nose up) about the elastic axis; per unit
 * span.  m = mu pi rho b^2, S_alpha = m b x_alpha, I_alpha = m b^2 r_alpha2,
 * K = diag(m omega_h^2, I_alpha omega_alpha^2), uncoupled viscous damping
 * C = diag(2 zeta_h m omega_h, 2 zeta_alpha I_alpha omega_alpha). */
typedef struct lg_aeroelastic_section {
    double b;                    /* semi-chord */
    double a;                    /* elastic axis, semi-chords aft of mid-chord */
    double x_alpha;              /* centre of mass, semi-chords aft of the elastic axis */
    double r_alpha2;             /* (radius of gyration about the elastic axis / b)^2 */
    double mu;                   /* mass ratio m / (pi rho b^2) */
    double omega_h, omega_alpha; /* uncoupled natural frequencies, rad/s */
    double rho;                  /* air density */
    double zeta_h, zeta_alpha;   /* structural damping ratios (0 for none) */
} lg_aeroelastic_section;

typedef struct lg_aeroelastic_section_system {
    double M[4], C[4], K[4];
    double mass; /* m per unit span */
    lg_aero_model aero;
} lg_aeroelastic_section_system;

int lg_aeroelastic_section_build(const lg_aeroelastic_section *s,
                                 lg_aeroelastic_section_system *out, lg_err *err);
void lg_aeroelastic_section_system_free(lg_aeroelastic_section_system *sys);

/* A problem over a built section (pointers into *sys; C NULL when undamped).
 * rho is the flight condition's density; the section's own rho fixed its
 * mass through mu, so passing the same value keeps mu as given. */
lg_aeroelastic_problem lg_aeroelastic_section_problem(const lg_aeroelastic_section_system *sys,
                                                      double rho, lg_aero_theory theory);

const char *lg_aeroelastic_status_name(int status);
/* The public code of a status: LG_ERR_NOMEM, LG_ERR_USAGE for
 * LG_AEROELASTIC_EINVAL, else LG_ERR_NUMERIC.  After a failure err->code is
 * that of the innermost failure (an eigen or aero one, see their
 * lg_*_status_code), which the first-error rule keeps. */
lg_status lg_aeroelastic_status_code(int status);
/* A point's status as a public code: LG_ERR_NUMERIC for
 * LG_AEROELASTIC_PT_NOCONV, LG_OK for the others (answers, not failures). */
lg_status lg_aeroelastic_point_status_code(int status);

#endif
