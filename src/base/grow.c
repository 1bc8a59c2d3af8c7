/* grow.c - the slow path of lg_grow (see grow.h). */
#include "base/grow.h"
#include "base/alloc.h"

#include <stdint.h>

bool lg_grow_slow(void **p, size_t *cap, size_t need, size_t elem)
{
    if (elem == 0) return false;
    size_t limit = SIZE_MAX / elem; /* the most elements that fit in size_t bytes */
    if (need > limit) return false;
    size_t nc = *cap ? *cap : LG_GROW_FIRST;
    while (nc < need) nc = nc <= limit / 2 ? nc * 2 : need;
    if (nc > limit) nc = limit;
    void *np = lg_realloc(*p, nc * elem);
    if (!np) return false;
    *p = np;
    *cap = nc;
    return true;
}
