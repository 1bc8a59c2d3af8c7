/* error.h - the one internal error convention: a status and a message.
 *
 * A function that can fail takes `lg_err *err` (last parameter) and either
 *   - returns an lg_status (LG_OK on success), or
 *   - returns a pointer, NULL on failure,
 * and on failure fills *err with the public status code and a message
 * (lg_err_set).  Modules whose statuses say more than lg_status (ode.h's
 * list, eigen, aero, flutter: tests and callers tell their cases apart)
 * return their own enum instead, fill err->code through that enum's one
 * mapping function (lg_ode_status_code, lg_eig_status_code, ...) and say
 * so in their header.
 *
 * Rules: err may be NULL (no message wanted).  The first error wins: a set
 * on an err that already failed is ignored, so the innermost, most precise
 * message survives (a step whose failure is no error, such as a trial that
 * has a fallback, runs with err NULL).  A caller starts with LG_ERR_INIT
 * (or lg_err_clear) and reuses an err only after lg_err_clear.  The message
 * lives in a fixed buffer: no allocation, so out-of-memory is reported too.
 *
 * Every module that can fail follows it.  Those that keep an enum of their
 * own, each with its one mapping: num/ode and num/dae (lg_ode_status,
 * lg_ode_status_code; their report also carries the time reached),
 * num/eigen (lg_eig_status_code), num/aero (lg_aero_status_code),
 * num/aeroelastic (lg_aeroelastic_status_code, and the point statuses of a
 * sweep), sym/units (lg_unit_status_code; the parser's column comes back
 * as an out-parameter), sym/expr (the arena's sticky error,
 * lg_ex_status_code), mech/dimcheck (lg_dimcheck_found_code).  The model
 * language reports located diagnostics instead (base/diag.h).
 * docs/internals.md says the same for maintainers.
 *
 * Prefix: lg_err_.
 */
#ifndef LG_ERROR_H
#define LG_ERROR_H

#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>

#include "lagrange.h" /* lg_status */

#define LG_ERR_MSG_MAX 512

typedef struct lg_err {
    lg_status code;           /* LG_OK until the first failure */
    char msg[LG_ERR_MSG_MAX]; /* "" until then; always terminated */
} lg_err;

#define LG_ERR_INIT  \
    {                \
        LG_OK, { 0 } \
    }

#if defined(__GNUC__)
#define LG_ERR_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define LG_ERR_PRINTF(f, a)
#endif

/* Records code (not LG_OK) and the formatted message unless err is NULL or
 * already failed; returns code either way, so `return lg_err_set(...)`. */
lg_status lg_err_set(lg_err *err, lg_status code, const char *fmt, ...) LG_ERR_PRINTF(3, 4);
lg_status lg_err_setv(lg_err *err, lg_status code, const char *fmt, va_list ap)
    LG_ERR_PRINTF(3, 0);

/* For a module with its own status enum (see above): records map(status)
 * (the enum's one mapping function) and the message as lg_err_set does,
 * and returns status, so `return lg_err_fail(err, lg_eig_status_code,
 * LG_EIG_EINVAL, "...")`.  Such a module binds its map once, in a local
 * `#define fail(err, status, ...)`. */
typedef lg_status lg_err_status_map(int status);
int lg_err_fail(lg_err *err, lg_err_status_map *map, int status, const char *fmt, ...)
    LG_ERR_PRINTF(4, 5);

/* True when err is NULL or has not failed. */
bool lg_err_ok(const lg_err *err);
void lg_err_clear(lg_err *err);
/* Copies the message to buf (len bytes, always terminated when len > 0),
 * for callers that still hand out a plain buffer; returns err->code. */
lg_status lg_err_copy(const lg_err *err, char *buf, size_t len);

#endif
