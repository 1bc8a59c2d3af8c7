/* alloc.h - the library's one allocator hook.
 *
 * Every allocation in the library goes through these, so that a test can
 * make the N-th allocation fail (lg_alloc_fail_after) and check that each
 * failure becomes a clean error with nothing leaked.  The hook is process
 * wide by necessity (it stands in for malloc); it is for tests only, and the
 * library itself keeps no other global state (the hooks are atomic).
 *
 * Prefix: lg_ (allocation), lg_alloc_ (test controls).
 */
#ifndef LG_ALLOC_H
#define LG_ALLOC_H

#include <stddef.h>

void *lg_malloc(size_t n);
void *lg_calloc(size_t count, size_t size);
void *lg_realloc(void *p, size_t n);
void lg_free(void *p);
char *lg_strdup(const char *s);
char *lg_strndup(const char *s, size_t n);

/* Tests: fail every allocation after `n` more succeed (n < 0: never fail). */
void lg_alloc_fail_after(long n);
/* Tests: how many allocations were made since the counter was last reset. */
long lg_alloc_count(void);
void lg_alloc_reset_count(void);
#endif
