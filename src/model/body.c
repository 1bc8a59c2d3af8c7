/* body.c - the rules for a rigid body's mass and inertia, and `check`'s
 * list of bodies (body.h). */
#include "model/body.h"
#include "sym/print.h"

#include <math.h>
#include <stdio.h>

void lg_body_tensor(const double In[6], double out[9])
{
    out[0] = In[0], out[1] = In[3], out[2] = In[5];
    out[3] = In[3], out[4] = In[1], out[5] = In[4];
    out[6] = In[5], out[7] = In[4], out[8] = In[2];
}

/* Whether the symmetric 3 x 3 matrix A is positive semi-definite: all its
 * principal minors >= 0, to a rounding tolerance relative to its scale
 * (the leading minors alone would pass [[0, 0], [0, -1]]). */
static bool semi_definite(const double A[9])
{
    double scale = fmax(fabs(A[0]), fmax(fabs(A[4]), fabs(A[8])));
    for (int i = 0; i < 9; i++) scale = fmax(scale, fabs(A[i]));
    double tol = 1e-12 * scale;
    for (int i = 0; i < 3; i++)
        if (A[4 * i] < -tol) return false;
    static const int pairs[3][2] = {{0, 1}, {1, 2}, {0, 2}};
    for (int k = 0; k < 3; k++) {
        int i = pairs[k][0], j = pairs[k][1];
        if (A[4 * i] * A[4 * j] - A[3 * i + j] * A[3 * i + j] < -tol * scale) return false;
    }
    double det = A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) +
                 A[2] * (A[3] * A[7] - A[4] * A[6]);
    return det >= -tol * scale * scale;
}

lg_body_fault lg_body_examine(double m, const double In[6], int ninertia, char *why, size_t n)
{
    if (!(isfinite(m) && m > 0)) {
        snprintf(why, n, "a body's mass must be positive, not %g", m);
        return LG_BODY_MASS;
    }
    for (int i = 0; i < 6; i++)
        if (!isfinite(In[i])) {
            snprintf(why, n, "a body's inertia components must be finite numbers");
            return LG_BODY_NONFINITE;
        }
    double A[9], J[9];
    lg_body_tensor(In, A);
    if (!semi_definite(A)) {
        if (ninertia == 1)
            snprintf(why, n, "a 2-D body's moment of inertia must be >= 0, not %g", In[2]);
        else if (ninertia == 3)
            snprintf(why, n,
                     "a body's principal moments of inertia must be >= 0, not (%g, %g, %g)",
                     In[0], In[1], In[2]);
        else
            snprintf(why, n,
                     "the inertia tensor (%g, %g, %g, %g, %g, %g) is not positive "
                     "semi-definite (some rotation would have a negative kinetic energy): "
                     "the products Ixy, Iyz, Izx are tensor components, -integral of "
                     "x*y dm; check their signs and sizes",
                     In[0], In[1], In[2], In[3], In[4], In[5]);
        return LG_BODY_INDEFINITE;
    }
    if (ninertia == 1) return LG_BODY_SOUND;
    double half_trace = (In[0] + In[1] + In[2]) / 2;
    for (int i = 0; i < 9; i++) J[i] = -A[i];
    for (int i = 0; i < 3; i++) J[4 * i] += half_trace;
    if (!semi_definite(J)) {
        snprintf(why, n,
                 "no rigid body has this inertia: its principal moments break the "
                 "triangle inequality I1 + I2 >= I3 (the equations use the numbers as "
                 "given)");
        return LG_BODY_NOT_PHYSICAL;
    }
    return LG_BODY_SOUND;
}

void lg_body_values(const lg_model *mod, const lg_body *b, const double *vals, double *m,
                    double In[6])
{
    *m = lg_ex_eval(mod->ar, b->m, vals);
    for (int i = 0; i < 6; i++) In[i] = lg_ex_eval(mod->ar, b->inertia[i], vals);
}

/* "B (N -> A -> B)": the frame and the chain of rotations that makes it. */
static void write_frame_chain(const lg_model *mod, int frame, lg_strbuf *b)
{
    if (frame == LG_FRAME_N) {
        lg_strbuf_puts(b, "N");
        return;
    }
    int chain[64], depth = 0;
    for (int k = frame; k != LG_FRAME_N && depth < 64; k = mod->frames[k].parent)
        chain[depth++] = k;
    lg_strbuf_printf(b, "%s (N", mod->frames[frame].name);
    while (depth > 0) lg_strbuf_printf(b, " -> %s", mod->frames[chain[--depth]].name);
    lg_strbuf_puts(b, ")");
}

/* "torques (K): TAU on F, ...", nothing when there are none. */
static void write_torques(const lg_model *mod, lg_strbuf *b)
{
    if (mod->ntorques <= 0) return;
    lg_strbuf_printf(b, "torques (%d):", mod->ntorques);
    for (int i = 0; i < mod->ntorques; i++) {
        const lg_torque *tq = &mod->torques[i];
        lg_strbuf_puts(b, i ? ", " : " ");
        if (tq->tau.dim == 3) {
            lg_strbuf_puts(b, "(");
            for (int c = 0; c < 3; c++) {
                if (c) lg_strbuf_puts(b, ", ");
                lg_print_text(mod->ar, tq->tau.c[c], b);
            }
            lg_strbuf_puts(b, ")");
        } else {
            lg_print_text(mod->ar, tq->tau.c[2], b);
        }
        lg_strbuf_printf(b, " on %s",
                         tq->frame == LG_FRAME_N ? "N" : mod->frames[tq->frame].name);
    }
    lg_strbuf_puts(b, "\n");
}

/* The load-time checks refuse what cannot be; an inertia that no mass
 * distribution has is allowed, and said here. */
static void warn_if_not_physical(const lg_model *mod, const lg_body *bd, const double *vals,
                                 lg_strbuf *b)
{
    if (!vals) return;
    double m, In[6];
    lg_body_values(mod, bd, vals, &m, In);
    char why[400];
    if (lg_body_examine(m, In, bd->ninertia, why, sizeof why) == LG_BODY_NOT_PHYSICAL)
        lg_strbuf_printf(b, "    warning: %s\n", why);
}

void lg_body_write_list(const lg_model *mod, const double *vals, lg_strbuf *b)
{
    write_torques(mod, b);
    if (mod->nbodies <= 0) return;
    lg_strbuf_printf(b, "bodies (%d):\n", mod->nbodies);
    static const int order[3][6] = {{2}, {0, 1, 2}, {0, 1, 2, 3, 4, 5}};
    for (int i = 0; i < mod->nbodies; i++) {
        const lg_body *bd = &mod->bodies[i];
        lg_strbuf_printf(b, "  %s: mass ", bd->name);
        lg_print_text(mod->ar, bd->m, b);
        lg_strbuf_puts(b, ", inertia ");
        int which = bd->ninertia == 1 ? 0 : bd->ninertia == 3 ? 1 : 2;
        if (bd->ninertia != 1) lg_strbuf_puts(b, "(");
        for (int k = 0; k < bd->ninertia; k++) {
            if (k) lg_strbuf_puts(b, ", ");
            lg_print_text(mod->ar, bd->inertia[order[which][k]], b);
        }
        if (bd->ninertia != 1) lg_strbuf_puts(b, ")");
        lg_strbuf_puts(b, ", frame ");
        write_frame_chain(mod, bd->frame, b);
        lg_strbuf_printf(b, ", at %s\n", mod->points[bd->point].name);
        warn_if_not_physical(mod, bd, vals, b);
    }
}
