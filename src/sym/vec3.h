/* vec3.h - vector algebra on expressions: dot and cross products, the norm
 * and the time derivative of 2-D or 3-D vectors whose components are
 * expressions of one arena.
 *
 * A vector is an array of `dim` (2 or 3) lg_ex components.  These are the
 * operations the model language's dot(), cross(), norm() and der() of a
 * vector denote, and that model/frame.c composes rotations with.
 *
 * Prefix: lg_vec3_.  Errors: as the builders of sym/expr.h: a result is
 * LG_EX_NONE (a false return) with the arena's sticky error set; an
 * LG_EX_NONE component makes the result LG_EX_NONE.
 */
#ifndef LG_VEC3_H
#define LG_VEC3_H

#include "sym/expr.h"

#include <stdbool.h>
#include <stddef.h>

/* u . v = sum_i u_i v_i over the first `dim` components. */
lg_ex lg_vec3_dot(lg_arena *a, int dim, const lg_ex *u, const lg_ex *v);
/* out = u x v (3-D); out may not alias u or v.  False on failure. */
bool lg_vec3_cross(lg_arena *a, const lg_ex u[3], const lg_ex v[3], lg_ex out[3]);
/* |u| = sqrt(u . u). */
lg_ex lg_vec3_norm(lg_arena *a, int dim, const lg_ex *u);
/* out = s u + r v, componentwise (out may alias u or v).  False on failure. */
bool lg_vec3_combine(lg_arena *a, int dim, lg_ex s, const lg_ex *u, lg_ex r, const lg_ex *v,
                     lg_ex *out);
/* out_i = d u_i / dt in the total sense of lg_ex_total_dt (n coordinates
 * and their velocities); out may alias u.  False on failure (LG_EX_EVEL
 * when a component depends on a velocity). */
bool lg_vec3_total_dt(lg_arena *a, int dim, const lg_ex *u, size_t n, const lg_ex *coords,
                      const lg_ex *vels, lg_ex *out);

#endif
