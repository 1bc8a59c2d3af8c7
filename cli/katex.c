/* katex.c - KaTeX's files read and its fonts inlined (see katex.h). */
#include "katex.h"

#include "lagrange.h"
#include "report.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEFAULT_DIR "/usr/share/javascript/katex"

/* A whole file, NUL-terminated; NULL when it cannot be read. */
static char *read_all(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap + 1);
    for (size_t got; buf && (got = fread(buf + n, 1, cap - n, f)) > 0;) {
        n += got;
        if (n == cap) {
            char *bigger = realloc(buf, 2 * cap + 1);
            if (!bigger) {
                free(buf);
                buf = NULL;
            }
            buf = bigger;
            cap *= 2;
        }
    }
    if (buf && ferror(f)) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    if (buf) buf[n] = '\0';
    if (len) *len = n;
    return buf;
}

/* The text being built: grows by doubling; NULL data after a failure. */
typedef struct text {
    char *data;
    size_t len, cap;
    int failed;
} text;

static void put(text *t, const char *s, size_t n)
{
    if (t->failed) return;
    if (t->len + n + 1 > t->cap) {
        size_t cap = t->cap ? t->cap : 1 << 16;
        while (t->len + n + 1 > cap) cap *= 2;
        char *d = realloc(t->data, cap);
        if (!d) {
            t->failed = 1;
            return;
        }
        t->data = d;
        t->cap = cap;
    }
    memcpy(t->data + t->len, s, n);
    t->len += n;
    t->data[t->len] = '\0';
}

static void put_base64(text *t, const unsigned char *in, size_t n)
{
    static const char digits[] =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (size_t i = 0; i < n; i += 3) {
        unsigned v = (unsigned)in[i] << 16;
        if (i + 1 < n) v |= (unsigned)in[i + 1] << 8;
        if (i + 2 < n) v |= in[i + 2];
        char out[4] = {digits[v >> 18 & 63], digits[v >> 12 & 63],
                       i + 1 < n ? digits[v >> 6 & 63] : '=',
                       i + 2 < n ? digits[v & 63] : '='};
        put(t, out, 4);
    }
}

static int missing(const char *path)
{
    return cli_fail(LG_ERR_IO,
                    "report needs KaTeX: cannot read %s (install the Debian packages "
                    "libjs-katex and fonts-katex, or set LAGRANGE_KATEX_DIR)",
                    path);
}

/* Each "src:url(fonts/NAME.woff2) format('woff2'),..." of the style sheet
 * becomes "src:url(data:font/woff2;base64,...) format('woff2')". */
static int inline_fonts(const char *dir, const char *css, text *out)
{
    const char *p = css;
    for (const char *src; (src = strstr(p, "src:url(")) != NULL;) {
        const char *name = src + strlen("src:url(");
        const char *close = strchr(name, ')');
        const char *end = strpbrk(name, ";}");
        if (!close || !end) break;
        char path[4096];
        snprintf(path, sizeof path, "%s/%.*s", dir, (int)(close - name), name);
        size_t n;
        char *font = strstr(path, ".woff2") ? read_all(path, &n) : NULL;
        if (!font) return missing(path);
        put(out, p, (size_t)(src - p));
        put(out, "src:url(data:font/woff2;base64,", strlen("src:url(data:font/woff2;base64,"));
        put_base64(out, (const unsigned char *)font, n);
        put(out, ") format('woff2')", strlen(") format('woff2')"));
        free(font);
        p = end;
    }
    put(out, p, strlen(p));
    return out->failed ? cli_fail(LG_ERR_NOMEM, "out of memory") : 0;
}

int cli_katex_load(cli_katex *k)
{
    k->js = k->css = NULL;
    const char *dir = getenv("LAGRANGE_KATEX_DIR");
    if (!dir || !*dir) dir = DEFAULT_DIR;
    char path[4096];
    snprintf(path, sizeof path, "%s/katex.min.js", dir);
    if (!(k->js = read_all(path, NULL))) return missing(path);
    snprintf(path, sizeof path, "%s/katex.min.css", dir);
    char *css = read_all(path, NULL);
    if (!css) {
        cli_katex_free(k);
        return missing(path);
    }
    text out = {NULL, 0, 0, 0};
    int rc = inline_fonts(dir, css, &out);
    free(css);
    k->css = out.data;
    if (rc) cli_katex_free(k);
    return rc;
}

void cli_katex_free(cli_katex *k)
{
    free(k->js);
    free(k->css);
    k->js = k->css = NULL;
}
