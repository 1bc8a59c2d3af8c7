/* frame.h - reference frames: the inertial frame N and the frames made from
 * it by successive simple rotations, with their direction cosine matrices
 * and angular velocities as exact expressions.
 *
 * `frame B = rotate(A, AXIS, ANGLE)` turns A about A's own AXIS (x, y or z)
 * by ANGLE, an expression of coordinates, params and t.  A chain of such
 * rotations from N gives any Euler or Tait-Bryan sequence (body-fixed
 * axes).  Each frame keeps, relative to N:
 *   - axes[j], its unit vector j (x, y, z) with components in N: column j
 *     of the direction cosine matrix, built from the parent's by
 *       B.a = A.a,  B.b = cos(ANGLE) A.b + sin(ANGLE) A.c,
 *       B.c = -sin(ANGLE) A.b + cos(ANGLE) A.c      ((a, b, c) cyclic);
 *   - w, its angular velocity, components in N, by the kinematics of the
 *     rotations: w_B = w_A + ANGLE' A.a, with ANGLE' the total time
 *     derivative (sym/expr.h's lg_ex_total_dt), never a numerical one;
 *   - wb, the same angular velocity with components in the frame's own
 *     axes, built by the same recursion in the rotated axes,
 *       wb_B.a = wb_A.a + ANGLE',  wb_B.b = c wb_A.b + s wb_A.c,
 *       wb_B.c = -s wb_A.b + c wb_A.c,
 *     which gives the textbook body rates (p, q, r of a 3-2-1 sequence)
 *     directly instead of as w . axes[j], whose sin^2 + cos^2 would have
 *     to cancel.  A rigid body (mech/eom.c) takes its rotational kinetic
 *     energy and Euler's equations from wb and its central inertia tensor
 *     in the same axes, so no tensor is ever rotated.
 * The same convention as SymPy's ReferenceFrame.orientnew(.., 'Axis',
 * (ANGLE, A.AXIS)).
 *
 * Prefix: lg_frame_.  The model (model.h: frames, nframes) owns the table
 * and each frame's name; N is not in it (LG_FRAME_N).  Errors: as the
 * builders of sym/expr.h (false with the arena's sticky error set).
 */
#ifndef LG_FRAME_H
#define LG_FRAME_H

#include "base/strbuf.h"
#include "sym/expr.h"

#include <stdbool.h>
#include <stddef.h>

#define LG_FRAME_N (-1) /* the inertial frame's index, as a parent */

typedef struct lg_frame {
    char *name;       /* owned by the model */
    int parent;       /* index into the model's frames, or LG_FRAME_N */
    int axis;         /* 0, 1, 2: the parent's x, y or z */
    lg_ex angle;      /* of coordinates, params and t */
    lg_ex axes[3][3]; /* axes[j][i]: component i in N of unit vector j */
    lg_ex w[3];       /* angular velocity relative to N, components in N */
    lg_ex wb[3];      /* the same, components in the frame's own axes */
    bool planar;      /* every rotation from N is about z (a 2-D frame) */
    int line, col;    /* where the frame's name is declared */
} lg_frame;

/* N: the identity axes, no angular velocity, planar. */
bool lg_frame_inertial(lg_arena *a, lg_frame *out);
/* out's axes, w and planar for a rotation of `parent` (N when NULL) about
 * its axis `axis` by `angle`; coords and vels are the model's n coordinate
 * and velocity symbols (for ANGLE').  Sets out->axis and out->angle, not
 * out's name, parent index or place.  False on an arena failure. */
bool lg_frame_rotate(lg_arena *a, const lg_frame *parent, int axis, lg_ex angle, size_t n,
                     const lg_ex *coords, const lg_ex *vels, lg_frame *out);
/* "x", "y" or "z". */
const char *lg_frame_axis_name(int axis);
/* The axis named by the n bytes at s (x, y or z): 0, 1, 2, or -1. */
int lg_frame_axis_of(const char *s, size_t n);
/* `check`'s line "frames (K): B = rotate(N, z, psi), ...", nothing when
 * there are none. */
void lg_frame_write_list(const lg_frame *frames, int nframes, const lg_arena *a, lg_strbuf *b);

#endif
