/* alloc.c - the allocator hook (see alloc.h). */
#include "base/alloc.h"

#include <stdlib.h>
#include <string.h>

static long fail_after = -1; /* allocations left before failing; -1 = never */
static long count;

static int should_fail(void)
{
    count++;
    if (fail_after < 0) return 0;
    if (fail_after == 0) return 1;
    fail_after--;
    return 0;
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

void lg_alloc_fail_after(long n) { fail_after = n; }
long lg_alloc_count(void) { return count; }
void lg_alloc_reset_count(void) { count = 0; }
