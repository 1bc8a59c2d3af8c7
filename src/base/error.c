/* error.c - see error.h. */
#include "base/error.h"

#include <stdio.h>

lg_status lg_err_setv(lg_err *err, lg_status code, const char *fmt, va_list ap)
{
    if (err && err->code == LG_OK && code != LG_OK) {
        err->code = code;
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    }
    return code;
}

lg_status lg_err_set(lg_err *err, lg_status code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    lg_err_setv(err, code, fmt, ap);
    va_end(ap);
    return code;
}

int lg_err_fail(lg_err *err, lg_err_status_map *map, int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    lg_err_setv(err, map(status), fmt, ap);
    va_end(ap);
    return status;
}

bool lg_err_ok(const lg_err *err) { return !err || err->code == LG_OK; }

void lg_err_clear(lg_err *err)
{
    if (err) {
        err->code = LG_OK;
        err->msg[0] = '\0';
    }
}

lg_status lg_err_copy(const lg_err *err, char *buf, size_t len)
{
    if (buf && len > 0) snprintf(buf, len, "%s", err ? err->msg : "");
    return err ? err->code : LG_OK;
}
