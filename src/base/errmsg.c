/* errmsg.c - see errmsg.h. */
#include "base/errmsg.h"

#include <stdarg.h>
#include <stdio.h>

int lg_errmsg(char *err, size_t errlen, int status, const char *fmt, ...)
{
    if (err && errlen > 0) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, errlen, fmt, ap);
        va_end(ap);
    }
    return status;
}
