/* error.c - see error.h. */
#include "base/error.h"

#include <stdio.h>
#include <string.h>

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

int lg_err_fail(lg_err *err, int ret, lg_status code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    lg_err_setv(err, code, fmt, ap);
    va_end(ap);
    return ret;
}

bool lg_err_ok(const lg_err *err) { return !err || err->code == LG_OK; }

void lg_err_clear(lg_err *err)
{
    if (err) {
        err->code = LG_OK;
        err->msg[0] = '\0';
    }
}

void lg_err_prefix(lg_err *err, const char *fmt, ...)
{
    if (lg_err_ok(err))
        return;
    char old[LG_ERR_MSG_MAX];
    memcpy(old, err->msg, sizeof old);
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
    if (k >= 0 && (size_t)k < sizeof err->msg)
        snprintf(err->msg + k, sizeof err->msg - (size_t)k, "%s", old);
}

lg_status lg_err_copy(const lg_err *err, char *buf, size_t len)
{
    if (buf && len > 0)
        snprintf(buf, len, "%s", err ? err->msg : "");
    return err ? err->code : LG_OK;
}
