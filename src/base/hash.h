/* hash.h - the library's hash functions, for its open-addressing tables.
 *
 *   lg_hash_mix64(x)      a 64-bit integer key, all bits mixed (the
 *                         finalizer of MurmurHash3: every input bit
 *                         reaches every output bit), so that masking the
 *                         low bits gives a good slot;
 *   lg_hash_bytes(p, n)   bytes (a name, a double's representation) by
 *                         64-bit FNV-1a (with the standard offset basis;
 *                         the copies it replaced had lost its last digit);
 *                         feed it through lg_hash_mix64 before masking when
 *                         the keys are short and alike.
 *
 * Both are inline: they sit in the hash-consing of expressions (sym/expr.c)
 * and the tape compiler's maps, which are hot.  Results are not stable
 * across versions: never store or print them.
 *
 * Prefix: lg_hash_.
 */
#ifndef LG_HASH_H
#define LG_HASH_H

#include <stddef.h>
#include <stdint.h>

#define LG_HASH_FNV_OFFSET 14695981039346656037ULL /* 0xcbf29ce484222325 */
#define LG_HASH_FNV_PRIME  1099511628211ULL

static inline uint64_t lg_hash_mix64(uint64_t x)
{
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdULL;
    x ^= x >> 33;
    x *= 0xc4ceb9fe1a85ec53ULL;
    x ^= x >> 33;
    return x;
}

static inline uint64_t lg_hash_bytes(const void *p, size_t n)
{
    const unsigned char *s = p;
    uint64_t h = LG_HASH_FNV_OFFSET;
    for (size_t i = 0; i < n; i++) {
        h ^= s[i];
        h *= LG_HASH_FNV_PRIME;
    }
    return h;
}
#endif
