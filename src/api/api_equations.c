/* api_equations.c - the derived equations written out: derive's text,
 * LaTeX and JSON, and the JSON of the equations evaluated at a state.
 * The constraints' part is api_constraint.c's, the units' api_units.c's.
 */
#include "api/api.h"
#include "base/alloc.h"
#include "sym/print.h"

/* ---- derive ---------------------------------------------------------------------- */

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

static void write_text_equations(lg_system *s, lg_strbuf *b, bool latex)
{
    lg_model *m = s->model;
    if (latex) lg_strbuf_puts(b, "\\begin{align*}\n");
    else
        lg_strbuf_printf(b, "# M(q, t) q'' = f(q, q', t)%s for %s\n",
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

static void json_coordinates(lg_json *j, const lg_model *m)
{
    lg_json_key(j, "coordinates");
    lg_json_begin_array(j);
    for (int k = 0; k < m->ncoords; k++) lg_json_string(j, m->coords[k].name);
    lg_json_end_array(j);
}

/* "mass_matrix" and "forcing" as expressions, on the line or a member each. */
static void json_eom_exprs(lg_json *j, const lg_system *s, bool members)
{
    const lg_model *m = s->model;
    if (members) lg_api_json_member(j, "mass_matrix");
    else lg_json_key(j, "mass_matrix");
    lg_api_json_expr_matrix(j, m->ar, s->eom->M, m->ncoords, m->ncoords);
    if (members) lg_api_json_member(j, "forcing");
    else lg_json_key(j, "forcing");
    lg_api_json_expr_array(j, m->ar, s->eom->f, m->ncoords);
}

static void write_json_equations(lg_system *s, lg_strbuf *b)
{
    lg_json j;
    lg_json_init(&j, b, LG_JSON_NONFINITE_FAIL);
    lg_json_begin_object(&j);
    json_coordinates(&j, s->model);
    json_eom_exprs(&j, s, true);
    lg_api_json_constraint_exprs(s, &j);
    lg_api_units_json_derive(s, &j);
    lg_json_end_object(&j);
    lg_strbuf_puts(b, "\n");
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

/* ---- evaluated at a state --------------------------------------------------------- */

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
        lg_json j;
        lg_json_init(&j, &b, LG_JSON_NONFINITE_FAIL);
        lg_json_begin_object(&j);
        json_coordinates(&j, s->model);
        lg_api_json_member(&j, "t");
        lg_json_number(&j, st.t);
        lg_api_json_member(&j, "mass_matrix");
        lg_json_number_matrix(&j, M, (size_t)n, (size_t)n);
        lg_api_json_member(&j, "forcing");
        lg_json_number_array(&j, f, (size_t)n);
        lg_status cs = lg_api_json_constraint_values(s, st, M, f, &j, err);
        lg_api_json_member(&j, "equations");
        lg_json_begin_object(&j);
        json_eom_exprs(&j, s, false);
        lg_api_json_constraint_exprs(s, &j);
        lg_json_end_object(&j);
        lg_api_units_json_derive(s, &j);
        lg_json_end_object(&j);
        lg_strbuf_puts(&b, "\n");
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
