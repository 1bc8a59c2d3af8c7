/* report.c - failures on standard error (see report.h). */
#include "report.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

int cli_fail(lg_status st, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("lagrange: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return (int)st;
}

int cli_error(lg_status st, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("error: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return (int)st;
}

int cli_report(lg_status st, char *err)
{
    if (st != LG_OK) {
        if (err) {
            fputs(err, stderr);
            size_t n = strlen(err);
            if (n && err[n - 1] != '\n') fputc('\n', stderr);
        } else {
            fprintf(stderr, "lagrange: %s\n", lg_status_name(st));
        }
    }
    lg_string_free(err);
    return (int)st;
}
