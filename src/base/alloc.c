/* alloc.c - the allocator hook (see alloc.h). */
#include "base/alloc.h"

#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

/* The tests' hooks, atomic so that threads allocating at once (the API's
 * thread test) are no data race.  Outside the tests both are idle and an
 * allocation pays two relaxed loads (plain loads on x86), no locked add. */
static atomic_long fail_after = -1; /* allocations left before failing; -1 = never */
static atomic_long count;
static atomic_int counting; /* set once a test reset the counter */

static int should_fail(void)
{
    if (atomic_load_explicit(&counting, memory_order_relaxed))
        atomic_fetch_add_explicit(&count, 1, memory_order_relaxed);
    /* n > 0: this one succeeds and n - 1 are left; 0: every one fails */
    long left = atomic_load_explicit(&fail_after, memory_order_relaxed);
    while (left > 0 && !atomic_compare_exchange_weak_explicit(&fail_after, &left, left - 1,
                                                              memory_order_relaxed,
                                                              memory_order_relaxed)) {}
    return left == 0;
}

void *lg_malloc(size_t n)
{
    if (should_fail()) return NULL;
    return malloc(n ? n : 1);
}

void *lg_calloc(size_t c, size_t s)
{
    if (should_fail()) return NULL;
    return calloc(c ? c : 1, s ? s : 1);
}

void *lg_realloc(void *p, size_t n)
{
    if (should_fail()) return NULL;
    return realloc(p, n ? n : 1);
}

void lg_free(void *p) { free(p); }

char *lg_strndup(const char *s, size_t n)
{
    char *d = lg_malloc(n + 1);
    if (!d) return NULL;
    memcpy(d, s, n);
    d[n] = '\0';
    return d;
}

char *lg_strdup(const char *s) { return lg_strndup(s, strlen(s)); }

void lg_alloc_fail_after(long n) { atomic_store(&fail_after, n); }
long lg_alloc_count(void) { return atomic_load(&count); }
void lg_alloc_reset_count(void)
{
    atomic_store(&count, 0);
    atomic_store(&counting, 1);
}
