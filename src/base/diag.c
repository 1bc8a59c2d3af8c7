/* diag.c - located diagnostics: collected in a list, printed gcc style.
 *
 *   FILE:LINE:COL: error: MESSAGE
 *      3 | potential 1/2*k*x'^2
 *        |                 ^~
 *
 * The caret line is built unit by unit from the quoted line, so that a tab
 * stays a tab (the terminal expands both lines alike) and a UTF-8 sequence
 * takes one column, like the character it draws.
 */
#include "base/diag.h"
#include "base/alloc.h"
#include "base/grow.h"

#include <limits.h>
#include <stdarg.h>
#include <string.h>

void lg_diags_init(lg_diags *d, const char *file, const char *text, size_t len)
{
    memset(d, 0, sizeof *d);
    d->file = file;
    d->text = text;
    d->text_len = text ? len : 0;
    d->max_errors = 20;
}

void lg_diags_clear(lg_diags *d)
{
    for (int i = 0; i < d->count; i++) lg_free(d->items[i].message);
    lg_free(d->items);
    d->items = NULL;
    d->count = 0;
    d->cap = 0;
    d->errors = 0;
    d->dropped = 0;
    d->nomem = false;
}

bool lg_diags_full(const lg_diags *d)
{
    return d->max_errors > 0 && d->errors >= d->max_errors;
}

static char *format_message(const char *fmt, va_list ap)
{
    va_list ap2;
    va_copy(ap2, ap);
    int n = vsnprintf(NULL, 0, fmt, ap2);
    va_end(ap2);
    if (n < 0) return NULL;
    char *s = lg_malloc((size_t)n + 1);
    if (s) vsnprintf(s, (size_t)n + 1, fmt, ap);
    return s;
}

/* Room for one more item; the count is an int, so it stops at INT_MAX. */
static bool reserve_item(lg_diags *d)
{
    return d->count < INT_MAX &&
           lg_grow((void **)&d->items, &d->cap, (size_t)d->count + 1, sizeof *d->items);
}

void lg_diag_add(lg_diags *d, lg_diag_level lv, int line, int col, int span, const char *fmt,
                 ...)
{
    va_list ap;
    va_start(ap, fmt);
    lg_diag_addv(d, lv, line, col, span, fmt, ap);
    va_end(ap);
}

void lg_diag_addv(lg_diags *d, lg_diag_level lv, int line, int col, int span, const char *fmt,
                  va_list ap)
{
    if (lv == LG_DIAG_ERROR && lg_diags_full(d)) {
        d->dropped++;
        return;
    }
    if (!reserve_item(d)) {
        d->nomem = true;
        return;
    }
    char *msg = format_message(fmt, ap);
    if (!msg) {
        d->nomem = true;
        return;
    }
    bool located = line > 0 && col > 0;
    d->items[d->count++] =
        (lg_diag){lv, located ? line : 0, located ? col : 0, span > 0 ? span : 1, msg};
    if (lv == LG_DIAG_ERROR) d->errors++;
}

/* ---- printing ----------------------------------------------------------- */

static const char *level_name(lg_diag_level lv)
{
    switch (lv) {
    case LG_DIAG_ERROR: return "error";
    case LG_DIAG_WARNING: return "warning";
    case LG_DIAG_NOTE: return "note";
    }
    return "error";
}

/* Length of the valid UTF-8 sequence at s (at most n bytes), or 0. */
static size_t utf8_length(const unsigned char *s, size_t n)
{
    size_t k;
    if (s[0] >= 0xC2 && s[0] <= 0xDF) k = 2;
    else if (s[0] >= 0xE0 && s[0] <= 0xEF) k = 3;
    else if (s[0] >= 0xF0 && s[0] <= 0xF4) k = 4;
    else return 0;
    if (k > n) return 0;
    for (size_t i = 1; i < k; i++)
        if ((s[i] & 0xC0) != 0x80) return 0;
    return k;
}

/* Bytes of one display unit at s: a valid UTF-8 sequence, else one byte. */
static size_t unit_length(const unsigned char *s, size_t n)
{
    size_t k = s[0] >= 0x80 ? utf8_length(s, n) : 0;
    return k ? k : 1;
}

static void print_unit(const unsigned char *s, size_t k, FILE *out)
{
    if (k > 1) fwrite(s, 1, k, out);
    else if (s[0] == '\t' || (s[0] >= 0x20 && s[0] < 0x7F)) fputc(s[0], out);
    else fputc('?', out);
}

/* Start offset of 1-based `line`, searching on from a cursor (line, offset)
 * when the wanted line is not before it; updates the cursor.  Returns false
 * when the text has fewer lines. */
static bool find_line(const lg_diags *d, int line, int *cur_line, size_t *cur_pos)
{
    if (line < *cur_line) {
        *cur_line = 1;
        *cur_pos = 0;
    }
    while (*cur_line < line) {
        const char *nl = memchr(d->text + *cur_pos, '\n', d->text_len - *cur_pos);
        if (!nl) return false;
        *cur_pos = (size_t)(nl - d->text) + 1;
        (*cur_line)++;
    }
    return true;
}

/* A quoted line longer than this is shown as a window around the caret. */
enum { QUOTE_MAX = 400, QUOTE_BEFORE = 200 };

static void print_quote(const lg_diags *d, const lg_diag *g, size_t start, FILE *out)
{
    const unsigned char *s = (const unsigned char *)d->text + start;
    size_t n = d->text_len - start;
    const unsigned char *nl = memchr(s, '\n', n);
    size_t len = nl ? (size_t)(nl - s) : n;
    if (len > 0 && s[len - 1] == '\r') len--;

    size_t caret = (size_t)g->col - 1;
    size_t end = caret + (size_t)g->span;
    size_t ws = 0, we = len; /* the window shown */
    if (len > QUOTE_MAX) {
        ws = caret > QUOTE_BEFORE ? caret - QUOTE_BEFORE : 0;
        if (ws > len) ws = len;
        we = ws + QUOTE_MAX < len ? ws + QUOTE_MAX : len;
    }
    if (caret > we + 1) caret = we + 1; /* a column past the end of the text */
    const char *pre = ws > 0 ? "..." : "";

    fprintf(out, "%4d | %s", g->line, pre);
    for (size_t i = ws; i < we;) {
        size_t k = unit_length(s + i, we - i);
        print_unit(s + i, k, out);
        i += k;
    }
    fputs(we < len ? "...\n" : "\n", out);

    fprintf(out, "%4s | %s", "", ws > 0 ? "   " : "");
    size_t i = ws;
    while (i < caret && i < we) {
        fputc(s[i] == '\t' ? '\t' : ' ', out);
        i += unit_length(s + i, we - i);
    }
    for (; i < caret; i++) fputc(' ', out); /* past the end of the line */
    fputc('^', out);
    i += i < we ? unit_length(s + i, we - i) : 1;
    while (i < end && i < we) {
        fputc('~', out);
        i += unit_length(s + i, we - i);
    }
    fputc('\n', out);
}

static void print_one(const lg_diags *d, const lg_diag *g, FILE *out, int *cur_line,
                      size_t *cur_pos)
{
    const char *file = d->file ? d->file : "<input>";
    if (g->line > 0)
        fprintf(out, "%s:%d:%d: %s: %s\n", file, g->line, g->col, level_name(g->level),
                g->message);
    else fprintf(out, "%s: %s: %s\n", file, level_name(g->level), g->message);
    if (g->line > 0 && d->text && find_line(d, g->line, cur_line, cur_pos))
        print_quote(d, g, *cur_pos, out);
}

void lg_diag_print(const lg_diags *d, const lg_diag *g, FILE *out)
{
    int cur_line = 1;
    size_t cur_pos = 0;
    print_one(d, g, out, &cur_line, &cur_pos);
}

void lg_diags_print(const lg_diags *d, FILE *out)
{
    int cur_line = 1;
    size_t cur_pos = 0;
    for (int i = 0; i < d->count; i++) print_one(d, &d->items[i], out, &cur_line, &cur_pos);
    if (d->dropped > 0)
        fprintf(out, "%s: note: %d more error%s not shown\n", d->file ? d->file : "<input>",
                d->dropped, d->dropped == 1 ? "" : "s");
    if (d->nomem)
        fprintf(out, "%s: error: out of memory while reporting errors\n",
                d->file ? d->file : "<input>");
}
