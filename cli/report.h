/* report.h - how the program reports a failure: one message on standard
 * error, and the lg_status of include/lagrange.h as the exit code.
 *
 * Prefix cli_.  A message the program composes is written
 * "lagrange: MESSAGE"; an err string of the library is written as it is
 * (it carries its own "FILE:LINE:COL: error:" or "error:" prefix), and
 * the program's own checks of what the library would refuse are written as
 * the library wrote them, "error: MESSAGE" (cli_error).  Every
 * function returns its st as an int, so a caller can `return cli_fail(...)`.
 */
#ifndef LG_CLI_REPORT_H
#define LG_CLI_REPORT_H

#include "lagrange.h"

int cli_fail(lg_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* "error: MESSAGE" on standard error: an option the library would refuse,
 * in the words (and the form) the library used for it. */
int cli_error(lg_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* Prints err (if any) as the library wrote it, with the library's option
 * fields in the program's words (--jit, --method newmark), frees it,
 * returns st. */
int cli_report(lg_status st, char *err);
/* "lagrange: note: NOTE" for a library's note (nothing when ""), in the
 * program's words as cli_report. */
void cli_note(const char *note);
#endif
