/* strbuf.c - the growable string buffer (see strbuf.h). */
#include "base/strbuf.h"
#include "base/alloc.h"

#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

void lg_strbuf_init(lg_strbuf *b)
{
    memset(b, 0, sizeof *b);
    b->limit = LG_STRBUF_DEFAULT_LIMIT;
}

void lg_strbuf_free(lg_strbuf *b)
{
    if (!b) return;
    size_t limit = b->limit;
    lg_free(b->data);
    lg_strbuf_init(b);
    b->limit = limit;
}

void lg_strbuf_truncate(lg_strbuf *b, size_t len)
{
    b->len = len;
    if (b->data) b->data[len] = '\0';
}

void lg_strbuf_reset(lg_strbuf *b)
{
    lg_strbuf_truncate(b, 0);
    b->status = LG_STRBUF_OK;
    b->message[0] = '\0';
}

void lg_strbuf_set_limit(lg_strbuf *b, size_t max_chars)
{
    /* Half the address space keeps len + n + 1 from overflowing. */
    b->limit = max_chars < SIZE_MAX / 2 ? max_chars : SIZE_MAX / 2;
}

/* Records the first failure only: later ones are consequences. */
int lg_strbuf_fail(lg_strbuf *b, lg_strbuf_code s, const char *fmt, ...)
{
    if (b->status != LG_STRBUF_OK) return -1;
    b->status = s;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(b->message, sizeof b->message, fmt, ap);
    va_end(ap);
    return -1;
}

static int strbuf_reserve(lg_strbuf *b, size_t extra)
{
    if (b->status != LG_STRBUF_OK) return -1;
    if (extra > b->limit || b->len > b->limit - extra)
        return lg_strbuf_fail(b, LG_STRBUF_ETOOLARGE,
                              "text too large (more than %zu characters)", b->limit);
    size_t need = b->len + extra + 1;
    if (need <= b->cap) return 0;
    size_t cap = b->cap ? b->cap : 64;
    while (cap < need) cap = cap <= SIZE_MAX / 2 ? cap * 2 : need;
    char *p = lg_realloc(b->data, cap);
    if (!p) return lg_strbuf_fail(b, LG_STRBUF_ENOMEM, "out of memory while printing");
    b->data = p;
    b->cap = cap;
    return 0;
}

int lg_strbuf_append(lg_strbuf *b, const char *s, size_t n)
{
    if (strbuf_reserve(b, n) != 0) return -1;
    if (n) memcpy(b->data + b->len, s, n);
    lg_strbuf_truncate(b, b->len + n);
    return 0;
}

int lg_strbuf_puts(lg_strbuf *b, const char *s) { return lg_strbuf_append(b, s, strlen(s)); }

int lg_strbuf_printf(lg_strbuf *b, const char *fmt, ...)
{
    if (b->status != LG_STRBUF_OK) return -1;
    char small[256];
    va_list ap, again;
    va_start(ap, fmt);
    va_copy(again, ap);
    int n = vsnprintf(small, sizeof small, fmt, ap);
    va_end(ap);
    int rc;
    if (n < 0) rc = lg_strbuf_fail(b, LG_STRBUF_EINVAL, "bad format string");
    else if ((size_t)n < sizeof small) rc = lg_strbuf_append(b, small, (size_t)n);
    else if ((rc = strbuf_reserve(b, (size_t)n)) == 0) {
        vsnprintf(b->data + b->len, (size_t)n + 1, fmt, again);
        lg_strbuf_truncate(b, b->len + (size_t)n);
    }
    va_end(again);
    return rc;
}

int lg_strbuf_drain(lg_strbuf *b)
{
    if (!b->sink || b->status != LG_STRBUF_OK || b->len < ((size_t)1 << 20)) return 0;
    if (fwrite(b->data, 1, b->len, b->sink) != b->len)
        return lg_strbuf_fail(b, LG_STRBUF_EINVAL, "writing the output failed");
    b->len = 0;
    b->data[0] = '\0';
    return 0;
}

const char *lg_strbuf_cstr(const lg_strbuf *b) { return b->data ? b->data : ""; }
lg_strbuf_code lg_strbuf_status(const lg_strbuf *b) { return b->status; }
const char *lg_strbuf_message(const lg_strbuf *b)
{
    return b->status == LG_STRBUF_OK ? "" : b->message;
}

void lg_strbuf_puts_xml(lg_strbuf *b, const char *s)
{
    for (; s && *s; s++) {
        size_t run = strcspn(s, "&<>\"");
        lg_strbuf_append(b, s, run);
        s += run;
        if (!*s) break;
        lg_strbuf_puts(b, *s == '&'   ? "&amp;"
                          : *s == '<' ? "&lt;"
                          : *s == '>' ? "&gt;"
                                      : "&quot;");
    }
}
