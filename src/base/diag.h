/* diag.h - located diagnostics, collected in a list (no global state) and
 * printed as compilers print them:
 *
 *   FILE:LINE:COL: error: MESSAGE
 *      3 | potential 1/2*k*x'^2
 *        |                  ^~
 *
 * Prefix: lg_diag_.
 */
#ifndef LG_DIAG_H
#define LG_DIAG_H

#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

/* lg_model_parse and others return this when memory ran out (diags.nomem is
 * then set too). */
#define LG_DIAG_NOMEM (-1)

typedef enum lg_diag_level { LG_DIAG_ERROR, LG_DIAG_WARNING, LG_DIAG_NOTE } lg_diag_level;

typedef struct lg_diag {
    lg_diag_level level;
    int line, col; /* 1-based; 0 when not located in the text */
    int span;      /* characters to underline (>= 1) */
    char *message;
} lg_diag;

typedef struct lg_diags {
    const char *file; /* not owned */
    const char *text; /* the source, for the quoted line; not owned; may be NULL */
    size_t text_len;
    lg_diag *items;
    int count;
    size_t cap; /* of items */
    int errors;
    bool nomem;     /* a diagnostic could not be stored */
    int max_errors; /* stop collecting beyond this (default 20;
                       <= 0: no limit) */
    int dropped;    /* errors not stored because max_errors was reached */
} lg_diags;

void lg_diags_init(lg_diags *d, const char *file, const char *text, size_t len);
void lg_diags_clear(lg_diags *d); /* frees the items */
/* printf-style; line/col 0 for an unlocated message. */
void lg_diag_add(lg_diags *d, lg_diag_level lv, int line, int col, int span, const char *fmt,
                 ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 6, 7)))
#endif
    ;
/* The same with a va_list, for a module's own printf-style reporter. */
void lg_diag_addv(lg_diags *d, lg_diag_level lv, int line, int col, int span, const char *fmt,
                  va_list ap)
#if defined(__GNUC__)
    __attribute__((format(printf, 6, 0)))
#endif
    ;
/* True once max_errors errors are stored: a parser should stop. */
bool lg_diags_full(const lg_diags *d);
/* Print every diagnostic with its source line and caret.  Bytes that are
 * neither printable ASCII, tab, nor part of a valid UTF-8 sequence are shown
 * as '?', so a bad byte in the model cannot garble the terminal; a UTF-8
 * sequence counts as one column for the caret, a tab stays a tab. */
void lg_diags_print(const lg_diags *d, FILE *out);
/* One diagnostic, as lg_diags_print prints it. */
void lg_diag_print(const lg_diags *d, const lg_diag *g, FILE *out);
#endif
