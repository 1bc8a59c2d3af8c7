/* elaborate.h - the model assembled from what the statements recorded.
 *
 * The parser hands over, as it reads them, the lines of the energies and
 * the forces (lg_elab_energy, lg_elab_force) and the fields that bring
 * their own (a beam's energies and loads, a torsion field's energies);
 * once the whole model is read it calls, in this order:
 *   lg_elab_assemble     the coordinates in their final order (the beams'
 *                        after every `coord`, the torsion fields' after
 *                        those), T, V, D and Q as sums, the lifting
 *                        surfaces' strips and the structure's T and Q;
 *   (the parser declares the air's lag coordinates, lg_lifting_plan_lags)
 *   lg_elab_air          the air's terms, when the air has a speed;
 *   lg_elab_constraints  the constraints checked at the initial state.
 *
 * It never sees a token: a place is an lg_elab_at (line, column, length
 * of the text an error points at).  beam.c, lifting.c and constraint.c
 * make the expressions; this module sums them into the model.
 *
 * Prefix: lg_elab_.  Errors: a function returns false after it has added
 * an error to el->diags, or with el->nomem set when memory ran out
 * (nothing reported: the parser returns LG_DIAG_NOMEM), or with el->fatal
 * when the expressions grew too large (reported; parsing stops).  The
 * model (el->m) owns what is added to it; lg_elab_free frees the lists.
 */
#ifndef LG_ELABORATE_H
#define LG_ELABORATE_H

#include "base/diag.h"
#include "base/grow.h"
#include "model/lifting.h"
#include "model/model.h"

#include <limits.h>
#include <stdbool.h>
#include <stddef.h>

typedef struct lg_elab_at { /* where an error points: a stretch of one line */
    int line, col, len;
} lg_elab_at;

typedef struct lg_elab_terms { /* a growable array of terms */
    lg_ex *v;
    size_t n, cap;
} lg_elab_terms;

typedef struct lg_elab_force_line { /* one force line, on coordinate `coord` */
    int coord;
    lg_ex e;
} lg_elab_force_line;

typedef struct lg_elab {
    lg_model *m;
    lg_arena *ar; /* m->ar */
    lg_diags *diags;
    lg_elab_terms T, V, D; /* kinetic, potential, dissipation lines */
    lg_elab_force_line *forces;
    size_t nforces, capforces;
    size_t capterms; /* of m->terms */
    bool nomem, fatal;
} lg_elab;

void lg_elab_init(lg_elab *el, lg_model *m, lg_diags *diags);
void lg_elab_free(lg_elab *el);

/* Reports the arena's failure (division by zero, ...) at *at, or not at
 * all when at is NULL (the place already holds an error), and clears it.
 * Returns false: after the report, or with el->nomem set when the failure
 * was memory.  Sets el->fatal when the expressions grew too large. */
bool lg_elab_ex_failure(lg_elab *el, const lg_elab_at *at);
/* True when e was built, else reports the arena's failure at `at`. */
bool lg_elab_built(lg_elab *el, lg_ex e, lg_elab_at at);
bool lg_elab_out_of_memory(lg_elab *el);

/* Room for one element after the n (an int count: lg_model's arrays
 * count in int) of *arr, by base/grow.h's lg_grow; false when out of
 * memory or n is already INT_MAX (nothing is changed then). */
static inline bool lg_elab_grow_one(void **arr, size_t *cap, int n, size_t elem)
{
    return n < INT_MAX && lg_grow(arr, cap, (size_t)n + 1, elem);
}

/* Which statement added e to T, V, D or Q[coord] (m->terms), for the
 * units check to point at. */
bool lg_elab_term(lg_elab *el, lg_term_kind kind, int coord, lg_ex e, lg_elab_at at);
/* A line of T, V or D (kind LG_TERM_KINETIC, _POTENTIAL, _DISSIPATION). */
bool lg_elab_energy(lg_elab *el, lg_term_kind kind, lg_ex e, lg_elab_at at);
/* A line of Q[coord]. */
bool lg_elab_force(lg_elab *el, int coord, lg_ex e, lg_elab_at at);

/* The symbol `x` stands for in a beam's expressions (the position along
 * it).  Its name cannot be written in a model, so it never meets a
 * declared name; one symbol serves every beam, since each beam substitutes
 * it away at once. */
lg_ex lg_elab_beam_x(lg_arena *ar);
/* A failure of beam.c or lifting.c for beam `name`: the arena's error,
 * memory (e->code LG_ERR_NOMEM), or e's message, reported at `at` as
 * "beam 'NAME': MSG". */
bool lg_elab_beam_failure(lg_elab *el, lg_elab_at at, const char *name, const lg_err *e);
/* T = 1/2 q'^T M q', V = 1/2 q^T K q of the beam's generalized matrices;
 * the beam's coordinates are declared already.  Errors point at `at`. */
bool lg_elab_beam_energies(lg_elab *el, const lg_beam *b, lg_elab_at at);
/* Q of the beam's coordinates from a load per unit length (of x, t, ...). */
bool lg_elab_beam_load(lg_elab *el, const lg_beam *b, lg_ex load, lg_elab_at at);
/* The torsion field's T and V; its coordinates are declared already. */
bool lg_elab_torsion_energies(lg_elab *el, const lg_lifting_torsion *t, lg_elab_at at);

/* Once the model is read; `end` is where an arena failure is reported. */
bool lg_elab_assemble(lg_elab *el, lg_elab_at end);
/* A failure of lifting.c at `at` (length 1): the arena's error (at `end`),
 * memory (e->code LG_ERR_NOMEM), or e's message. */
bool lg_elab_aero_failure(lg_elab *el, lg_loc at, lg_elab_at end, const lg_err *e);
bool lg_elab_air(lg_elab *el, lg_elab_at end);
bool lg_elab_constraints(lg_elab *el);

#endif
