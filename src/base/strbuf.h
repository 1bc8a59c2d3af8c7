/* strbuf.h - a growable, NUL-terminated string buffer with a size limit
 * and a sticky status: the one output buffer of the library (printers of
 * expressions, JSON, SVG, reports).
 *
 * Errors.  After the first failure every call returns -1 and leaves the
 * buffer as it is; the status and a sentence saying what failed stay until
 * lg_strbuf_reset.  A writer that fails part-way can take back what it had
 * appended with lg_strbuf_truncate (remember b->len first), so that a
 * buffer never holds half an item.  The limit (lg_strbuf_set_limit) bounds
 * what one buffer may hold; passing it fails with LG_STRBUF_ETOOLARGE.
 * Writers built on the buffer record their own failures in it with
 * lg_strbuf_fail (LG_STRBUF_EDEPTH, LG_STRBUF_ENONFINITE, ...).
 *
 * Ownership.  The buffer owns its text (lg_strbuf_free releases it); the
 * sink, when set, is the caller's and is never closed.  Memory comes from
 * base/alloc.h.
 *
 * Prefix: lg_strbuf_.
 */
#ifndef LG_STRBUF_H
#define LG_STRBUF_H

#include <stddef.h>
#include <stdio.h>

#define LG_STRBUF_DEFAULT_LIMIT ((size_t)1 << 26) /* 64 MiB */

typedef enum lg_strbuf_code {
    LG_STRBUF_OK = 0,
    LG_STRBUF_ENOMEM,     /* allocation failed                            */
    LG_STRBUF_ETOOLARGE,  /* the output would pass the buffer's limit      */
    LG_STRBUF_EDEPTH,     /* a writer's input nested deeper than it goes   */
    LG_STRBUF_ENONFINITE, /* a NaN or infinity cannot be written           */
    LG_STRBUF_EINVAL      /* nothing to write, a bad format, a write error */
} lg_strbuf_code;

typedef struct lg_strbuf {
    char *data; /* NUL-terminated; NULL until something is added */
    size_t len, cap;
    size_t limit;          /* most characters the buffer may hold */
    lg_strbuf_code status; /* first failure; sticky */
    char message[96];      /* that failure, in words */
    FILE *sink;            /* optional: lg_strbuf_drain writes here */
} lg_strbuf;

void lg_strbuf_init(lg_strbuf *b);  /* empty, default limit */
void lg_strbuf_free(lg_strbuf *b);  /* frees the text; b is empty again */
void lg_strbuf_reset(lg_strbuf *b); /* empty, status cleared, memory kept */
void lg_strbuf_set_limit(lg_strbuf *b, size_t max_chars);
int lg_strbuf_append(lg_strbuf *b, const char *s, size_t n);
int lg_strbuf_puts(lg_strbuf *b, const char *s);
/* s as XML or HTML text: &, <, > and " escaped, plain runs in one append
 * (the SVG writer, the HTML report); s may be NULL (nothing). */
void lg_strbuf_puts_xml(lg_strbuf *b, const char *s);
int lg_strbuf_printf(lg_strbuf *b, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* Cuts the text back to its first len characters (len <= b->len): how a
 * writer that failed takes back its partial output.  The status stays. */
void lg_strbuf_truncate(lg_strbuf *b, size_t len);
/* Records a failure (only the first one counts: later ones are its
 * consequences) with a printf-style sentence.  Always returns -1. */
int lg_strbuf_fail(lg_strbuf *b, lg_strbuf_code s, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
const char *lg_strbuf_cstr(const lg_strbuf *b); /* "" when empty */
/* At a point where no writer is half-way (between two items of a long
 * output): when the buffer has a sink and holds more than 1 MiB, writes it
 * there and empties it, so that outputs of any size stream in bounded
 * memory.  Returns 0, or -1 on a write error (status LG_STRBUF_EINVAL). */
int lg_strbuf_drain(lg_strbuf *b);
lg_strbuf_code lg_strbuf_status(const lg_strbuf *b);
/* The failure as a sentence, e.g. "text too large (more than 67108864
 * characters)"; "" while the status is LG_STRBUF_OK. */
const char *lg_strbuf_message(const lg_strbuf *b);
#endif
