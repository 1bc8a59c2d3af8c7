#define _POSIX_C_SOURCE 200809L /* open_memstream */
/* api.c - the public API (include/lagrange.h): loading, deriving, writing
 * and evaluating the equations, and the `check` summary.  Modes and the
 * time response live in their own files (api_modes.c, api_simulate.c).
 */
#include "api/api.h"
#include "base/alloc.h"
#include "mech/constraint.h"
#include "mech/dimcheck.h"
#include "sym/print.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

const char *lg_status_name(lg_status s)
{
    switch (s) {
    case LG_OK: return "ok";
    case LG_ERR_MODEL: return "error in the model";
    case LG_ERR_USAGE: return "usage error";
    case LG_ERR_NUMERIC: return "numerical failure";
    case LG_ERR_IO: return "input/output error";
    case LG_ERR_NOMEM: return "out of memory";
    case LG_ERR_LIMIT: return "input beyond a size limit";
    }
    return "unknown status";
}

void lg_string_free(char *s) { lg_free(s); }

lg_status lg_api_fail(char **err, lg_status st, const char *fmt, ...)
{
    if (!err) return st;
    va_list ap;
    va_start(ap, fmt);
    char tmp[1024];
    vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    *err = lg_strdup(tmp);
    return st;
}

/* ---- loading --------------------------------------------------------------- */

static char *diags_to_string(const lg_diags *d)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&buf, &len);
    if (!mem) return NULL;
    lg_diags_print(d, mem);
    fclose(mem);
    if (!buf) return NULL;
    char *copy = lg_strdup(buf);    /* callers free with lg_string_free */
    free(buf);
    return copy;
}

lg_status lg_system_load(const char *file, const char *text, size_t len,
                         lg_system **out, char **err)
{
    *out = NULL;
    if (err) *err = NULL;
    if (len > LG_MAX_MODEL_BYTES)
        return lg_api_fail(err, LG_ERR_LIMIT,
                           "%s: error: the model is %zu bytes; the limit is %d MiB",
                           file, len, LG_MAX_MODEL_BYTES >> 20);
    lg_system *s = lg_calloc(1, sizeof *s);
    if (!s) return lg_api_fail(err, LG_ERR_NOMEM, "out of memory");
    s->file = lg_strdup(file);
    s->text = lg_strndup(text, len);
    if (!s->file || !s->text) {
        lg_system_free(s);
        return lg_api_fail(err, LG_ERR_NOMEM, "out of memory");
    }
    lg_diags d;
    lg_diags_init(&d, s->file, s->text, len);
    int rc = lg_model_parse(s->file, s->text, len, &d, &s->model);
    lg_status st = LG_OK;
    if (rc != 0) {
        st = d.nomem || rc < 0 ? LG_ERR_NOMEM : LG_ERR_MODEL;
        if (err) *err = diags_to_string(&d);
        lg_system_free(s);
        s = NULL;
    }
    lg_diags_clear(&d);
    *out = s;
    return st;
}

lg_status lg_system_load_file(const char *path, lg_system **out, char **err)
{
    *out = NULL;
    bool is_stdin = strcmp(path, "-") == 0;
    const char *label = is_stdin ? "<stdin>" : path;
    FILE *f = is_stdin ? stdin : fopen(path, "rb");
    if (!f)
        return lg_api_fail(err, LG_ERR_IO, "%s: error: cannot open: %s", label,
                           strerror(errno));
    size_t cap = 1 << 16, len = 0;
    char *buf = lg_malloc(cap);
    lg_status st = buf ? LG_OK : LG_ERR_NOMEM;
    while (st == LG_OK) {
        if (len == cap) {
            if (cap > LG_MAX_MODEL_BYTES) {
                st = lg_api_fail(err, LG_ERR_LIMIT,
                                 "%s: error: the model is larger than the limit of %d MiB",
                                 label, LG_MAX_MODEL_BYTES >> 20);
                break;
            }
            char *nb = lg_realloc(buf, cap * 2);
            if (!nb) {
                st = LG_ERR_NOMEM;
                break;
            }
            buf = nb;
            cap *= 2;
        }
        size_t got = fread(buf + len, 1, cap - len, f);
        len += got;
        if (got == 0) {
            if (ferror(f))
                st = lg_api_fail(err, LG_ERR_IO, "%s: error: read failed", label);
            break;
        }
    }
    if (!is_stdin) fclose(f);
    if (st == LG_ERR_NOMEM) lg_api_fail(err, st, "out of memory");
    if (st == LG_OK) st = lg_system_load(label, buf, len, out, err);
    lg_free(buf);
    return st;
}

void lg_system_free(lg_system *s)
{
    if (!s) return;
    lg_eom_free(s->eom);
    lg_cons_free(s->cons);
    lg_api_units_free(s->units);
    lg_model_free(s->model);
    lg_free(s->file);
    lg_free(s->text);
    lg_free(s);
}

lg_status lg_system_set_param(lg_system *s, const char *name, double value, char **err)
{
    if (lg_model_find_param(s->model, name) < 0)
        return lg_api_fail(err, LG_ERR_USAGE, "error: --set %s: the model has no parameter '%s'",
                           name, name);
    if (!isfinite(value))
        return lg_api_fail(err, LG_ERR_USAGE, "error: --set %s: the value is not a finite number",
                           name);
    lg_diags d;
    lg_diags_init(&d, s->file, s->text, strlen(s->text));
    int rc = lg_model_set_param(s->model, name, value, &d);
    lg_status st = LG_OK;
    if (rc != 0) {
        char *msg = diags_to_string(&d);
        st = lg_api_fail(err, LG_ERR_USAGE, "error: --set %s=%g: %s", name, value,
                         msg ? msg : "rejected");
        lg_free(msg);
    }
    lg_diags_clear(&d);
    return st;
}

int lg_system_ncoords(const lg_system *s) { return s->model->ncoords; }
const char *lg_system_coord_name(const lg_system *s, int k) { return s->model->coords[k].name; }
int lg_system_nparams(const lg_system *s) { return s->model->nparams; }
const char *lg_system_param_name(const lg_system *s, int k) { return s->model->params[k].name; }
double lg_system_param_value(const lg_system *s, int k) { return s->model->params[k].value; }

/* ---- equations ------------------------------------------------------------------- */

lg_status lg_system_derive(lg_system *s, char **err)
{
    if (s->eom) return LG_OK;
    lg_err e = LG_ERR_INIT;
    if (lg_eom_derive(s->model, &s->eom, &e) != LG_OK)
        return lg_api_fail(err, LG_ERR_NOMEM, "%s: error: %s", s->file, e.msg);
    return lg_api_derive_constraints(s, err);
}

/* sum_k M_jk q_k'' as an expression (the zero entries cost nothing). */
static lg_ex inertia_side(lg_system *s, int j)
{
    lg_model *m = s->model;
    int n = m->ncoords;
    size_t count = 0;
    lg_ex *terms = lg_malloc((size_t)n * sizeof *terms);
    if (!terms) return lg_ex_fail(m->ar, LG_EX_ENOMEM);
    for (int k = 0; k < n; k++) {
        lg_ex mjk = s->eom->M[j * n + k];
        if (!lg_ex_is_zero(m->ar, mjk))
            terms[count++] = lg_ex_mul(m->ar, mjk, lg_eom_accel_symbol(m, k));
    }
    lg_ex acc = lg_ex_sum(m->ar, count, terms);
    lg_free(terms);
    return acc;
}

lg_status lg_api_flush(lg_strbuf *b, FILE *out, char **err)
{
    lg_status st = LG_OK;
    if (lg_strbuf_status(b) != LG_PRINT_OK)
        st = lg_api_fail(err, lg_strbuf_status(b) == LG_PRINT_ENOMEM ? LG_ERR_NOMEM : LG_ERR_LIMIT,
                         "error: %s", lg_strbuf_message(b));
    else if (fputs(lg_strbuf_cstr(b), out) == EOF || fflush(out) != 0)
        st = lg_api_fail(err, LG_ERR_IO, "error: writing the output failed");
    lg_strbuf_free(b);
    return st;
}

static void write_text_equations(lg_system *s, lg_strbuf *b, bool latex)
{
    lg_model *m = s->model;
    if (latex) lg_strbuf_puts(b, "\\begin{align*}\n");
    else lg_strbuf_printf(b, "# M(q, t) q'' = f(q, q', t)%s for %s\n",
                          s->cons ? " + G^T lambda" : "", s->file);
    if (!latex) lg_api_units_text_comment(s, b);
    for (int j = 0; j < m->ncoords; j++) {
        lg_ex lhs = inertia_side(s, j);
        if (latex) {
            lg_print_latex(m->ar, lhs, b);
            lg_strbuf_puts(b, " &= ");
            lg_print_latex(m->ar, lg_api_constrained_force(s, j), b);
            lg_strbuf_puts(b, j + 1 < m->ncoords || s->cons ? " \\\\\n" : "\n");
        } else {
            lg_print_text(m->ar, lhs, b);
            lg_strbuf_puts(b, " = ");
            lg_print_text(m->ar, lg_api_constrained_force(s, j), b);
            lg_strbuf_puts(b, "\n");
        }
    }
    lg_api_write_constraint_equations(s, b, latex);
    if (latex) lg_strbuf_puts(b, "\\end{align*}\n");
}

static void json_string_list(lg_strbuf *b, int n, const char *(*name)(const lg_system *, int),
                             const lg_system *s)
{
    lg_strbuf_puts(b, "[");
    for (int k = 0; k < n; k++) {
        if (k) lg_strbuf_puts(b, ", ");
        lg_print_json_string(name(s, k), b);
    }
    lg_strbuf_puts(b, "]");
}

static void json_expr_matrix(lg_strbuf *b, const lg_arena *a, const lg_ex *M, int n)
{
    lg_strbuf_puts(b, "[");
    for (int j = 0; j < n; j++) {
        lg_strbuf_puts(b, j ? ", [" : "[");
        for (int k = 0; k < n; k++) {
            if (k) lg_strbuf_puts(b, ", ");
            lg_print_json_expr(a, M[j * n + k], b);
        }
        lg_strbuf_puts(b, "]");
    }
    lg_strbuf_puts(b, "]");
}

static void json_expr_vector(lg_strbuf *b, const lg_arena *a, const lg_ex *f, int n)
{
    lg_strbuf_puts(b, "[");
    for (int j = 0; j < n; j++) {
        if (j) lg_strbuf_puts(b, ", ");
        lg_print_json_expr(a, f[j], b);
    }
    lg_strbuf_puts(b, "]");
}

static void write_json_equations(lg_system *s, lg_strbuf *b)
{
    lg_model *m = s->model;
    lg_strbuf_puts(b, "{\"coordinates\": ");
    json_string_list(b, m->ncoords, lg_system_coord_name, s);
    lg_strbuf_puts(b, ",\n \"mass_matrix\": ");
    json_expr_matrix(b, m->ar, s->eom->M, m->ncoords);
    lg_strbuf_puts(b, ",\n \"forcing\": ");
    json_expr_vector(b, m->ar, s->eom->f, m->ncoords);
    lg_api_json_constraint_exprs(s, b);
    lg_api_units_json_derive(s, b);
    lg_strbuf_puts(b, "}\n");
}

lg_status lg_system_write_equations(lg_system *s, lg_format fmt, FILE *out, char **err)
{
    lg_status st = lg_system_derive(s, err);
    if (st == LG_OK && fmt != LG_FORMAT_LATEX) st = lg_api_units_get(s, err);
    if (st != LG_OK) return st;
    lg_strbuf b;
    lg_strbuf_init(&b);
    if (fmt == LG_FORMAT_JSON) write_json_equations(s, &b);
    else write_text_equations(s, &b, fmt == LG_FORMAT_LATEX);
    if (lg_ex_error(s->model->ar) != LG_EX_OK) {
        lg_strbuf_free(&b);
        return lg_api_fail(err, LG_ERR_NOMEM, "error: %s",
                           lg_ex_status_message(lg_ex_error(s->model->ar)));
    }
    return lg_api_flush(&b, out, err);
}

/* ---- evaluation ------------------------------------------------------------------ */

double *lg_api_state_values(lg_system *s, lg_state st)
{
    lg_model *m = s->model;
    double *vals = lg_model_symbol_values(m);
    if (!vals) return NULL;
    for (int k = 0; k < m->ncoords; k++) {
        vals[lg_sym_number(m->ar, m->coords[k].q)] = st.q ? st.q[k] : 0.0;
        vals[lg_sym_number(m->ar, m->coords[k].v)] = st.v ? st.v[k] : 0.0;
    }
    vals[lg_sym_number(m->ar, m->t)] = st.t;
    return vals;
}

lg_status lg_system_eval(lg_system *s, lg_state st, double *M, double *f, char **err)
{
    lg_status rc = lg_system_derive(s, err);
    if (rc != LG_OK) return rc;
    lg_model *m = s->model;
    int n = m->ncoords;
    double *vals = lg_api_state_values(s, st);
    if (!vals) return lg_api_fail(err, LG_ERR_NOMEM, "out of memory");
    for (int i = 0; i < n * n && rc == LG_OK; i++) {
        M[i] = lg_ex_eval(m->ar, s->eom->M[i], vals);
        if (!isfinite(M[i]))
            rc = lg_api_fail(err, LG_ERR_NUMERIC,
                             "error: the mass matrix entry M[%s][%s] is not finite at this "
                             "state (a division by zero or a function outside its domain)",
                             m->coords[i / n].name, m->coords[i % n].name);
    }
    for (int j = 0; j < n && rc == LG_OK; j++) {
        f[j] = lg_ex_eval(m->ar, s->eom->f[j], vals);
        if (!isfinite(f[j]))
            rc = lg_api_fail(err, LG_ERR_NUMERIC,
                             "error: the forcing f[%s] is not finite at this state (a division "
                             "by zero or a function outside its domain)",
                             m->coords[j].name);
    }
    lg_free(vals);
    return rc;
}

static void json_number_matrix(lg_strbuf *b, const double *M, int n)
{
    lg_strbuf_puts(b, "[");
    for (int j = 0; j < n; j++) {
        lg_strbuf_puts(b, j ? ", [" : "[");
        for (int k = 0; k < n; k++) {
            if (k) lg_strbuf_puts(b, ", ");
            lg_print_json_number(M[j * n + k], b);
        }
        lg_strbuf_puts(b, "]");
        lg_strbuf_drain(b);
    }
    lg_strbuf_puts(b, "]");
}

void lg_api_json_number_vector(lg_strbuf *b, const double *f, int n)
{
    lg_strbuf_puts(b, "[");
    for (int j = 0; j < n; j++) {
        if (j) lg_strbuf_puts(b, ", ");
        lg_print_json_number(f[j], b);
    }
    lg_strbuf_puts(b, "]");
    lg_strbuf_drain(b);
}

void lg_api_json_number_matrix(lg_strbuf *b, const double *M, int n)
{
    json_number_matrix(b, M, n);
}

lg_status lg_system_write_eval_json(lg_system *s, lg_state st, FILE *out, char **err)
{
    lg_status rc = lg_system_derive(s, err);
    if (rc == LG_OK) rc = lg_api_units_get(s, err);
    if (rc != LG_OK) return rc;
    int n = s->model->ncoords;
    double *M = lg_malloc((size_t)n * (size_t)n * sizeof *M);
    double *f = lg_malloc((size_t)n * sizeof *f);
    if (!M || !f) rc = lg_api_fail(err, LG_ERR_NOMEM, "out of memory");
    if (rc == LG_OK) rc = lg_system_eval(s, st, M, f, err);
    if (rc == LG_OK) {
        lg_strbuf b;
        lg_strbuf_init(&b);
        lg_strbuf_puts(&b, "{\"coordinates\": ");
        json_string_list(&b, n, lg_system_coord_name, s);
        lg_strbuf_puts(&b, ",\n \"t\": ");
        lg_print_json_number(st.t, &b);
        lg_strbuf_puts(&b, ",\n \"mass_matrix\": ");
        json_number_matrix(&b, M, n);
        lg_strbuf_puts(&b, ",\n \"forcing\": ");
        lg_api_json_number_vector(&b, f, n);
        lg_status cs = lg_api_json_constraint_values(s, st, M, f, &b, err);
        lg_strbuf_puts(&b, ",\n \"equations\": {\"mass_matrix\": ");
        json_expr_matrix(&b, s->model->ar, s->eom->M, n);
        lg_strbuf_puts(&b, ", \"forcing\": ");
        json_expr_vector(&b, s->model->ar, s->eom->f, n);
        lg_api_json_constraint_exprs(s, &b);
        lg_strbuf_puts(&b, "}");
        lg_api_units_json_derive(s, &b);
        lg_strbuf_puts(&b, "}\n");
        if (cs == LG_OK) {
            rc = lg_api_flush(&b, out, err);
        } else {
            lg_strbuf_free(&b);
            rc = cs;
        }
    }
    lg_free(M);
    lg_free(f);
    return rc;
}

/* ---- check ------------------------------------------------------------------------- */

static void check_energy_line(lg_strbuf *b, const lg_arena *a, const char *label, lg_ex e)
{
    lg_strbuf_printf(b, "%s", label);
    if (lg_ex_is_zero(a, e)) lg_strbuf_puts(b, "0\n");
    else {
        lg_print_text(a, e, b);
        lg_strbuf_puts(b, "\n");
    }
}

static void check_forces(lg_strbuf *b, const lg_system *s)
{
    const lg_model *m = s->model;
    bool any = false;
    for (int j = 0; j < m->ncoords; j++) {
        if (lg_ex_is_zero(m->ar, s->eom->Q[j])) continue;
        lg_strbuf_printf(b, "  Q[%s] = ", m->coords[j].name);
        lg_print_text(m->ar, s->eom->Q[j], b);
        lg_strbuf_puts(b, "\n");
        any = true;
    }
    if (!any) lg_strbuf_puts(b, "  none\n");
}

lg_status lg_system_write_check(lg_system *s, FILE *out, char **err)
{
    lg_status rc = lg_system_derive(s, err);
    if (rc != LG_OK) return rc;
    const lg_model *m = s->model;
    lg_strbuf b;
    lg_strbuf_init(&b);
    lg_strbuf_printf(&b, "model: %s\n", s->file);
    lg_strbuf_printf(&b, "coordinates (%d):", m->ncoords);
    for (int k = 0; k < m->ncoords; k++)
        lg_strbuf_printf(&b, "%s %s%s%s%s", k ? "," : "", m->coords[k].name,
                         m->coords[k].unit ? " [" : "", m->coords[k].unit ? m->coords[k].unit : "",
                         m->coords[k].unit ? "]" : "");
    lg_strbuf_printf(&b, "\nparameters (%d):", m->nparams);
    for (int k = 0; k < m->nparams; k++) {
        lg_strbuf_printf(&b, "%s %s = ", k ? "," : "", m->params[k].name);
        lg_print_double(m->params[k].value, &b);
        lg_api_units_param(s, k, &b);
    }
    lg_strbuf_puts(&b, "\n");
    check_energy_line(&b, m->ar, "kinetic energy T = ", s->eom->T);
    check_energy_line(&b, m->ar, "potential energy V = ", s->eom->V);
    check_energy_line(&b, m->ar, "dissipation D = ", s->eom->D);
    lg_strbuf_puts(&b, "non-conservative generalized forces:\n");
    check_forces(&b, s);
    lg_strbuf_printf(&b, "conservative: %s\n", s->eom->conservative ? "yes" : "no");
    lg_strbuf_printf(&b, "rheonomic (T or M depends on t): %s\n", s->eom->rheonomic ? "yes" : "no");
    if (s->eom->velocity_dependent_mass)
        lg_strbuf_puts(&b, "note: T is not quadratic in the velocities: M depends on q'\n");
    lg_api_write_constraints_check(s, &b);
    /* The report is whole either way; inconsistent units make it a model
     * error, with the located errors in *err (for standard error). */
    char *units_err = NULL;
    lg_status units = lg_api_write_units_check(s, &b, &units_err);
    if (units != LG_OK && units != LG_ERR_MODEL) {
        lg_strbuf_free(&b);
        if (err) *err = units_err;
        else lg_free(units_err);
        return units;
    }
    lg_status st = lg_api_flush(&b, out, err);
    if (st == LG_OK && units == LG_ERR_MODEL && err) *err = units_err;
    else lg_free(units_err);
    return st == LG_OK ? units : st;
}
