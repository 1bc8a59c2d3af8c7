/* eom.c - Lagrange's equations (see eom.h for the formulas). */
#include "mech/eom.h"
#include "base/alloc.h"
#include "base/grow.h"
#include "sym/vec3.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Terms waiting to be summed into one slot of the result: M_jk, f_j, Q_j
 * or T.  Adding term by term to a canonical sum would copy the sum each
 * time (quadratic in its length: a 30-link pendulum's f_j has hundreds of
 * terms), so terms are collected and each slot is summed once at the end. */
typedef struct pending {
    size_t slot;
    lg_ex term;
} pending;

typedef struct build {
    const lg_model *m;
    lg_arena *a;
    int n;
    lg_ex *q, *v; /* coordinate and velocity symbols */
    lg_eom *e;
    pending *pend;
    size_t npend, cappend;
    bool oom;
} build;

/* Slot numbers: M_jk, then f_j, then Q_j, then T. */
static size_t slot_M(const build *b, int j, int k)
{
    return (size_t)j * (size_t)b->n + (size_t)k;
}
static size_t slot_f(const build *b, int j) { return (size_t)b->n * (size_t)b->n + (size_t)j; }
static size_t slot_Q(const build *b, int j) { return slot_f(b, b->n) + (size_t)j; }
static size_t slot_T(const build *b) { return slot_Q(b, b->n); }

/* Above this many tree operations in x and y together, dot() leaves the
 * product of their sums as it is.  A chain of frames nests each axis in
 * its parent's (a DAG of linear size whose tree doubles per rotation):
 * multiplying that out is exponential in the chain's length (3.3 s and
 * 130 MB for a 4-link 3-D chain of rods without a bound).  Every model of
 * examples/ derives byte-identically with any bound from 200 up (120
 * leaves the spherical pendulum's and the spinning hoop's sin^2 + cos^2
 * unfolded).  Measured on the 3-link chain of rods (callgrind, derive to
 * text): 123 M instructions at 500, 31 M at 200, and the printed
 * equations' operations 11397 at 500, 10045 at 200 (SymPy's 79130). */
#define DOT_EXPAND_BUDGET 200

static lg_ex plain_dot(lg_arena *a, const lg_vec *x, const lg_vec *y)
{
    return lg_vec3_dot(a, x->dim, x->c, y->c);
}

/* x . y with products of sums multiplied out, so that like terms of
 * different components meet and s*sin^2 + s*cos^2 folds: this is what
 * removes the explicit t of a rotating frame (the spinning hoop).  Large
 * operands (DOT_EXPAND_BUDGET) are multiplied as they are. */
static lg_ex dot(lg_arena *a, const lg_vec *x, const lg_vec *y)
{
    if (!lg_ex_tree_within(a, (size_t)x->dim, x->c, DOT_EXPAND_BUDGET / 2) ||
        !lg_ex_tree_within(a, (size_t)y->dim, y->c, DOT_EXPAND_BUDGET / 2))
        return plain_dot(a, x, y);

    size_t cap = 0, n = 0;
    lg_ex *terms = NULL;
    bool ok = true;
    for (int c = 0; c < x->dim && ok; c++) {
        lg_ex u = x->c[c], w = y->c[c];
        if (!u || !w) {
            lg_free(terms);
            return LG_EX_NONE;
        }
        bool us = lg_ex_op(a, u) == LG_OP_ADD, ws = lg_ex_op(a, w) == LG_OP_ADD;
        uint32_t nu = us ? lg_ex_nargs(a, u) : 1, nw = ws ? lg_ex_nargs(a, w) : 1;
        for (uint32_t i = 0; i < nu && ok; i++)
            for (uint32_t k = 0; k < nw && ok; k++) {
                ok = lg_grow((void **)&terms, &cap, n + 1, sizeof *terms);
                if (ok)
                    terms[n++] =
                        lg_ex_mul(a, us ? lg_ex_arg(a, u, i) : u, ws ? lg_ex_arg(a, w, k) : w);
            }
    }
    if (!ok) {
        lg_free(terms);
        return lg_ex_fail(a, LG_EX_ENOMEM);
    }
    lg_ex r = lg_ex_expand(a, lg_ex_sum(a, n, terms));
    lg_free(terms);
    return r;
}

static lg_vec vec_diff(lg_arena *a, const lg_vec *r, lg_ex s)
{
    lg_vec d = {r->dim, {LG_EX_NONE, LG_EX_NONE, LG_EX_NONE}};
    for (int c = 0; c < r->dim; c++) d.c[c] = lg_ex_diff(a, r->c[c], s);
    return d;
}

static bool vec_is_zero(const lg_arena *a, const lg_vec *r)
{
    for (int c = 0; c < r->dim; c++)
        if (!lg_ex_is_zero(a, r->c[c])) return false;
    return true;
}

static void add_to(build *b, size_t slot, lg_ex term)
{
    if (!lg_grow((void **)&b->pend, &b->cappend, b->npend + 1, sizeof *b->pend)) {
        b->oom = true;
        return;
    }
    b->pend[b->npend++] = (pending){slot, term};
}

static int cmp_pending(const void *x, const void *y)
{
    const pending *p = x, *q = y;
    return (p->slot > q->slot) - (p->slot < q->slot);
}

static lg_ex *slot_ref(build *b, size_t slot)
{
    size_t nn = (size_t)b->n * (size_t)b->n, n = (size_t)b->n;
    if (slot < nn) return &b->e->M[slot];
    if (slot < nn + n) return &b->e->f[slot - nn];
    if (slot < nn + 2 * n) return &b->e->Q[slot - nn - n];
    return &b->e->T;
}

/* Sums every slot's pending terms (and what the slot held) at once. */
static void flush_pending(build *b)
{
    if (b->npend) qsort(b->pend, b->npend, sizeof *b->pend, cmp_pending);
    size_t i = 0;
    lg_ex *terms = NULL;
    size_t cap = 0;
    while (i < b->npend && !b->oom) {
        size_t j = i, slot = b->pend[i].slot;
        while (j < b->npend && b->pend[j].slot == slot) j++;
        size_t count = j - i + 1;
        if (!lg_grow((void **)&terms, &cap, count, sizeof *terms)) {
            b->oom = true;
            break;
        }
        lg_ex *ref = slot_ref(b, slot);
        terms[0] = *ref;
        for (size_t k = i; k < j; k++) terms[k - i + 1] = b->pend[k].term;
        *ref = lg_ex_sum(b->a, count, terms);
        i = j;
    }
    lg_free(terms);
    b->npend = 0;
}

/* The Jacobian of a point: J[j] = dr/dq_j, plus rt = dr/dt. */
static lg_vec *point_jacobian(build *b, const lg_vec *r, lg_vec *rt)
{
    lg_vec *J = lg_calloc((size_t)b->n, sizeof *J);
    if (!J) return NULL;
    for (int j = 0; j < b->n; j++) J[j] = vec_diff(b->a, r, b->q[j]);
    *rt = vec_diff(b->a, r, lg_sym_time(b->a));
    return J;
}

/* Component c of the point's acceleration with all q'' = 0:
 * sum_j d(J_j)/dt v_j + d(rt)/dt, time derivatives total. */
static lg_ex convective_accel(build *b, const lg_vec *J, const lg_vec *rt, int c)
{
    lg_ex acc = lg_ex_total_dt(b->a, rt->c[c], (size_t)b->n, b->q, b->v);
    for (int j = 0; j < b->n; j++) {
        if (lg_ex_is_zero(b->a, J[j].c[c])) continue;
        lg_ex dJ = lg_ex_total_dt(b->a, J[j].c[c], (size_t)b->n, b->q, b->v);
        acc = lg_ex_add(b->a, acc, lg_ex_mul(b->a, dJ, b->v[j]));
    }
    return acc;
}

/* A particle of mass `mass` at point `point` (a `mass` line, or a body's
 * mass centre): M_jk += m J_j.J_k, f_j -= m J_j.a0, T += 1/2 m |v|^2. */
static int add_particle(build *b, lg_ex mass, int point)
{
    lg_arena *a = b->a;
    const lg_vec *r = &b->m->points[point].r;
    lg_vec rt;
    lg_vec *J = point_jacobian(b, r, &rt);
    if (!J) return -1;
    lg_vec acc = {r->dim, {LG_EX_NONE, LG_EX_NONE, LG_EX_NONE}};
    lg_vec vel = rt;
    for (int c = 0; c < r->dim; c++) {
        acc.c[c] = convective_accel(b, J, &rt, c);
        for (int j = 0; j < b->n; j++)
            if (!lg_ex_is_zero(a, J[j].c[c]))
                vel.c[c] = lg_ex_add(a, vel.c[c], lg_ex_mul(a, J[j].c[c], b->v[j]));
    }
    for (int j = 0; j < b->n; j++) {
        if (vec_is_zero(a, &J[j])) continue;
        for (int k = j; k < b->n; k++) {
            if (vec_is_zero(a, &J[k])) continue;
            add_to(b, slot_M(b, j, k), lg_ex_mul(a, mass, dot(a, &J[j], &J[k])));
        }
        add_to(b, slot_f(b, j), lg_ex_neg(a, lg_ex_mul(a, mass, dot(a, &J[j], &acc))));
    }
    lg_ex half_m = lg_ex_mul(a, lg_ex_rat(a, 1, 2), mass);
    add_to(b, slot_T(b), lg_ex_mul(a, half_m, dot(a, &vel, &vel)));
    lg_free(J);
    return 0;
}

/* I v for the inertia tensor I (row-major 3 x 3) and a body-axes vector v. */
static lg_vec tensor_times(lg_arena *a, const lg_ex I3[9], const lg_vec *v)
{
    lg_vec out = {3, {LG_EX_NONE, LG_EX_NONE, LG_EX_NONE}};
    for (int r = 0; r < 3; r++) {
        lg_ex t[3];
        for (int c = 0; c < 3; c++) t[c] = lg_ex_mul(a, I3[3 * r + c], v->c[c]);
        out.c[r] = lg_ex_sum(a, 3, t);
    }
    return out;
}

/* de/dt at q'' = 0 for an e linear in the velocities (a body rate):
 * de/dt + sum_k de/dq_k q_k'.  lg_ex_total_dt refuses velocities, so the
 * sum is taken here. */
static lg_ex dt_at_zero_accel(build *b, lg_ex e)
{
    lg_arena *a = b->a;
    lg_ex r = lg_ex_diff(a, e, lg_sym_time(a));
    for (int k = 0; k < b->n; k++)
        if (lg_ex_may_contain(a, e, b->q[k]))
            r = lg_ex_add(a, r, lg_ex_mul(a, lg_ex_diff(a, e, b->q[k]), b->v[k]));
    return r;
}

/* The body's rotation, by Euler's equations in its own axes (Kane's form
 * of Lagrange's equations, which is the same for holonomic coordinates):
 * with w its angular velocity in its axes (frame.h's wb), W_j = dw/dq_j'
 * its partial angular velocities and a0 = dw/dt at q'' = 0,
 *   M_jk += W_j . I W_k,   f_j -= W_j . (I a0 + w x I w),
 *   T += 1/2 w . I w.
 * Summing the products of this form keeps each entry a short sum where
 * differentiating T twice would multiply the direction cosines out.  In
 * 2-D only the rate about z (w.z) is used. */
static void add_rotation(build *b, const lg_body *bd)
{
    lg_arena *a = b->a;
    if (bd->frame == LG_FRAME_N) return; /* N does not turn */
    const lg_frame *f = &b->m->frames[bd->frame];
    int lo = bd->ninertia == 1 ? 2 : 0;
    const lg_ex *In = bd->inertia; /* Ixx, Iyy, Izz, Ixy, Iyz, Izx */
    const lg_ex I3[9] = {In[0], In[3], In[5], In[3], In[1], In[4], In[5], In[4], In[2]};
    lg_ex zero = lg_ex_int(a, 0);
    lg_vec w = {3, {zero, zero, zero}}, a0 = w;
    for (int c = lo; c < 3; c++) {
        w.c[c] = f->wb[c];
        a0.c[c] = dt_at_zero_accel(b, w.c[c]);
    }
    lg_vec Iw = tensor_times(a, I3, &w), rhs = tensor_times(a, I3, &a0), gyro;
    if (lo == 0 && lg_vec3_cross(a, w.c, Iw.c, gyro.c))
        for (int r = 0; r < 3; r++) rhs.c[r] = lg_ex_add(a, rhs.c[r], gyro.c[r]);
    lg_vec *W = lg_calloc((size_t)b->n, sizeof *W);
    if (!W) {
        b->oom = true;
        return;
    }
    for (int j = 0; j < b->n; j++) {
        W[j] = (lg_vec){3, {zero, zero, zero}};
        for (int c = lo; c < 3; c++)
            if (lg_ex_may_contain(a, w.c[c], b->v[j]))
                W[j].c[c] = lg_ex_diff(a, w.c[c], b->v[j]);
    }
    for (int j = 0; j < b->n; j++) {
        if (vec_is_zero(a, &W[j])) continue;
        lg_vec IWj = tensor_times(a, I3, &W[j]);
        for (int k = j; k < b->n; k++)
            if (!vec_is_zero(a, &W[k])) add_to(b, slot_M(b, j, k), dot(a, &W[k], &IWj));
        add_to(b, slot_f(b, j), lg_ex_neg(a, dot(a, &W[j], &rhs)));
    }
    add_to(b, slot_T(b), lg_ex_mul(a, lg_ex_rat(a, 1, 2), dot(a, &w, &Iw)));
    lg_free(W);
}

/* A rigid body: its mass at its mass centre, then its rotation. */
static int add_body(build *b, const lg_body *bd)
{
    if (add_particle(b, bd->m, bd->point) != 0) return -1;
    add_rotation(b, bd);
    return b->oom ? -1 : 0;
}

/* V -= m g.r at the mass's point. */
static void add_weight(build *b, lg_ex mass, int point)
{
    const lg_vec *r = &b->m->points[point].r;
    lg_ex mg_r = lg_ex_mul(b->a, mass, dot(b->a, &b->m->gravity, r));
    b->e->V = lg_ex_sub(b->a, b->e->V, mg_r);
}

/* V += -m g.r for every particle and every body's mass centre. */
static void add_gravity(build *b)
{
    const lg_model *m = b->m;
    if (!m->has_gravity) return;
    for (int i = 0; i < m->nmasses; i++) add_weight(b, m->masses[i].m, m->masses[i].point);
    for (int i = 0; i < m->nbodies; i++) add_weight(b, m->bodies[i].m, m->bodies[i].point);
}

/* Q_j += tau . d(omega)/dq_j' (the torque's virtual work tau . delta theta,
 * the partial angular velocities in N); 2-D: the scalar about z. */
static void add_torque(build *b, const lg_torque *tq)
{
    if (tq->frame == LG_FRAME_N) return; /* N does not turn: no virtual work */
    const lg_frame *f = &b->m->frames[tq->frame];
    int lo = tq->tau.dim == 3 ? 0 : 2;
    for (int j = 0; j < b->n; j++) {
        lg_ex terms[3];
        size_t n = 0;
        for (int c = lo; c < 3; c++)
            if (lg_ex_may_contain(b->a, f->w[c], b->v[j]))
                terms[n++] = lg_ex_mul(b->a, tq->tau.c[c], lg_ex_diff(b->a, f->w[c], b->v[j]));
        if (n) add_to(b, slot_Q(b, j), lg_ex_sum(b->a, n, terms));
    }
}

/* Q_j += F . dr/dq_j (the source's Eq. 7). */
static int add_load(build *b, const lg_load *ld)
{
    const lg_vec *r = &b->m->points[ld->point].r;
    for (int j = 0; j < b->n; j++) {
        lg_vec J = vec_diff(b->a, r, b->q[j]);
        add_to(b, slot_Q(b, j), dot(b->a, &ld->F, &J));
    }
    return 0;
}

/* The kinetic lines and V through the general formula. */
static void add_lagrangian(build *b, lg_ex T, lg_ex V)
{
    lg_arena *a = b->a;
    lg_ex L = lg_ex_sub(a, T, V), t = lg_sym_time(a);
    for (int j = 0; j < b->n; j++) {
        lg_ex dLdv = lg_ex_diff(a, L, b->v[j]);
        lg_ex fj = lg_ex_diff(a, L, b->q[j]);
        unsigned deps = lg_ex_flags(a, dLdv);
        for (int k = j; k < b->n && (deps & LG_DEP_VEL); k++)
            if (lg_ex_may_contain(a, dLdv, b->v[k]))
                add_to(b, slot_M(b, j, k), lg_ex_diff(a, dLdv, b->v[k]));
        for (int k = 0; k < b->n && (deps & LG_DEP_COORD); k++) {
            if (!lg_ex_may_contain(a, dLdv, b->q[k])) continue;
            lg_ex mixed = lg_ex_diff(a, dLdv, b->q[k]);
            add_to(b, slot_f(b, j), lg_ex_neg(a, lg_ex_mul(a, mixed, b->v[k])));
        }
        if (deps & LG_DEP_TIME) add_to(b, slot_f(b, j), lg_ex_neg(a, lg_ex_diff(a, dLdv, t)));
        add_to(b, slot_f(b, j), fj);
    }
}

static void add_dissipation_and_forces(build *b)
{
    lg_arena *a = b->a;
    for (int j = 0; j < b->n; j++) {
        add_to(b, slot_Q(b, j), b->m->Q[j]);
        if (!lg_ex_is_zero(a, b->m->D))
            add_to(b, slot_Q(b, j), lg_ex_neg(a, lg_ex_diff(a, b->m->D, b->v[j])));
    }
}

static void mirror_and_classify(build *b)
{
    lg_arena *a = b->a;
    lg_eom *e = b->e;
    int n = b->n;
    for (int j = 0; j < n; j++)
        for (int k = 0; k < j; k++) e->M[j * n + k] = e->M[k * n + j];
    unsigned mdeps = 0;
    for (int i = 0; i < n * n; i++) mdeps |= lg_ex_flags(a, e->M[i]);
    e->rheonomic = (mdeps & LG_DEP_TIME) || (lg_ex_flags(a, e->T) & LG_DEP_TIME);
    e->velocity_dependent_mass = (mdeps & LG_DEP_VEL) != 0;
    bool any_q = false;
    for (int j = 0; j < n; j++) any_q = any_q || !lg_ex_is_zero(a, e->Q[j]);
    e->conservative = !any_q && lg_ex_is_zero(a, b->m->D);
}

static int alloc_eom(build *b)
{
    size_t n = (size_t)b->n;
    lg_eom *e = lg_calloc(1, sizeof *e);
    b->e = e;
    b->q = lg_calloc(n, sizeof *b->q);
    b->v = lg_calloc(n, sizeof *b->v);
    if (!e || !b->q || !b->v) return -1;
    e->n = b->n;
    e->M = lg_calloc(n * n, sizeof *e->M);
    e->f = lg_calloc(n, sizeof *e->f);
    e->Q = lg_calloc(n, sizeof *e->Q);
    if (!e->M || !e->f || !e->Q) return -1;
    lg_ex zero = lg_ex_int(b->a, 0);
    for (size_t i = 0; i < n * n; i++) e->M[i] = zero;
    for (size_t j = 0; j < n; j++) {
        e->f[j] = e->Q[j] = zero;
        b->q[j] = b->m->coords[j].q;
        b->v[j] = b->m->coords[j].v;
    }
    e->T = e->V = zero;
    return 0;
}

lg_status lg_eom_derive(const lg_model *m, lg_eom **out, lg_err *err)
{
    build b;
    memset(&b, 0, sizeof b);
    b.m = m;
    b.a = m->ar;
    b.n = m->ncoords;
    *out = NULL;
    int rc = alloc_eom(&b);
    for (int i = 0; rc == 0 && i < m->nmasses; i++)
        rc = add_particle(&b, m->masses[i].m, m->masses[i].point);
    for (int i = 0; rc == 0 && i < m->nbodies; i++) rc = add_body(&b, &m->bodies[i]);
    if (rc == 0) {
        b.e->V = m->V;
        add_gravity(&b);
        for (int i = 0; i < m->nloads; i++) add_load(&b, &m->loads[i]);
        for (int i = 0; i < m->ntorques; i++) add_torque(&b, &m->torques[i]);
        add_lagrangian(&b, m->T, b.e->V);
        add_to(&b, slot_T(&b), m->T);
        b.e->D = m->D;
        add_dissipation_and_forces(&b);
        flush_pending(&b);
        for (int j = 0; j < b.n; j++) b.e->f[j] = lg_ex_add(b.a, b.e->f[j], b.e->Q[j]);
        if (b.oom) rc = -1;
    }
    lg_free(b.pend);
    lg_ex_status st = lg_ex_error(b.a);
    if (rc != 0 || st != LG_EX_OK) {
        lg_status code = rc != 0 ? LG_ERR_NOMEM : lg_ex_status_code(st);
        lg_err_set(err, code, "deriving the equations of motion failed: %s",
                   rc != 0 ? "out of memory" : lg_ex_status_message(st));
        lg_eom_free(b.e);
        lg_free(b.q);
        lg_free(b.v);
        return code;
    }
    mirror_and_classify(&b);
    lg_free(b.q);
    lg_free(b.v);
    *out = b.e;
    return LG_OK;
}

void lg_eom_free(lg_eom *e)
{
    if (!e) return;
    lg_free(e->M);
    lg_free(e->f);
    lg_free(e->Q);
    lg_free(e);
}

lg_ex lg_eom_accel_symbol(const lg_model *m, int k)
{
    char name[300];
    snprintf(name, sizeof name, "%s''", m->coords[k].name);
    return lg_sym(m->ar, name, LG_SYM_OTHER, k);
}
