/* grow.h - the one way a dynamic array grows.
 *
 *     if (!lg_grow((void **)&v, &cap, n + 1, sizeof *v)) return fail(...);
 *     v[n++] = x;
 *
 * The capacity doubles (from LG_GROW_FIRST elements) until it holds `need`;
 * the byte count elem * capacity is checked against overflow, and the
 * memory comes from base/alloc.h, so a test's allocation-failure hook
 * reaches every array.  On failure (overflow or out of memory) the array
 * and its capacity are left as they were and false is returned; the caller
 * owns the array and frees it with lg_free either way.
 *
 * The check `need <= *cap` is inline: growing sits on hot paths (every new
 * expression node), which then cost one compare.
 *
 * Prefix: lg_grow.
 */
#ifndef LG_GROW_H
#define LG_GROW_H

#include <stdbool.h>
#include <stddef.h>

#define LG_GROW_FIRST 16 /* elements of a first allocation */

/* The slow path of lg_grow: always reallocates (to at least `need`). */
bool lg_grow_slow(void **p, size_t *cap, size_t need, size_t elem);

/* Makes *p (an array of *cap elements of elem bytes) hold at least need
 * elements.  True on success, false (nothing changed) on failure. */
static inline bool lg_grow(void **p, size_t *cap, size_t need, size_t elem)
{
    return need <= *cap || lg_grow_slow(p, cap, need, elem);
}
#endif
