/* errmsg.h - the one way numerical modules fill a caller's message buffer.
 *
 * Modules that report failures as (status, message in a caller-owned
 * buffer) write   return lg_errmsg(err, errlen, STATUS, "fmt", ...);
 * err may be NULL or errlen 0 (no message wanted).
 *
 * Prefix: lg_errmsg.
 */
#ifndef LG_ERRMSG_H
#define LG_ERRMSG_H

#include <stddef.h>

/* Formats the message into err (when there is room) and returns status. */
int lg_errmsg(char *err, size_t errlen, int status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
#endif
