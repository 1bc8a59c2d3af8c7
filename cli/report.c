/* report.c - failures on standard error (see report.h). */
#include "report.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static int vreport(lg_status st, const char *prefix, const char *fmt, va_list ap)
{
    fputs(prefix, stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    return (int)st;
}

int cli_fail(lg_status st, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = vreport(st, "lagrange: ", fmt, ap);
    va_end(ap);
    return rc;
}

int cli_error(lg_status st, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = vreport(st, "error: ", fmt, ap);
    va_end(ap);
    return rc;
}

/* The library names its option fields (docs/internals.md, the error
 * convention); where such a field is one of the program's options, the
 * program says the option.  The first entry found in a text is replaced,
 * once; more specific entries come first. */
static const struct {
    const char *field, *option;
} option_words[] = {
    {"jit has no effect with method newmark", "--jit has no effect with --method newmark"},
    {"jit does not apply", "--jit does not apply"},
    {"error: method newmark ", "error: --method newmark "},
    {"jit: ", "--jit: "}, /* "jit: WHY; using the tape" */
};

/* text in the program's words, and a newline when it has none. */
static void put_in_option_words(const char *text)
{
    const char *at = NULL;
    size_t k = 0, n = sizeof option_words / sizeof option_words[0];
    for (; k < n && !at; k++) at = strstr(text, option_words[k].field);
    if (at) {
        fwrite(text, 1, (size_t)(at - text), stderr);
        fputs(option_words[k - 1].option, stderr);
        text = at + strlen(option_words[k - 1].field);
    }
    fputs(text, stderr);
    size_t len = strlen(text);
    if (len == 0 || text[len - 1] != '\n') fputc('\n', stderr);
}

void cli_note(const char *note)
{
    if (!note[0]) return;
    fputs("lagrange: note: ", stderr);
    put_in_option_words(note);
}

int cli_report(lg_status st, char *err)
{
    if (st != LG_OK) {
        if (err) put_in_option_words(err);
        else fprintf(stderr, "lagrange: %s\n", lg_status_name(st));
    }
    lg_string_free(err);
    return (int)st;
}
