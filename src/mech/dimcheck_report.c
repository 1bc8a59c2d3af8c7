/* dimcheck_report.c - the `units:` section of `lagrange check`, from an
 * lg_dimcheck result (see dimcheck.h for its layout).
 *
 * Up to LG_DIMCHECK_LIST_MAX coordinates every coordinate, Q_j, M_jk and
 * K_jk has its line; beyond, the coordinates and the matrices are
 * summarized by dimension (with counts), the first Q_j are listed and the
 * rest counted by verdict, so that the report of a 2000-coordinate chain
 * stays a screenful.  Problems are always listed in full.
 */
#include "mech/dimcheck.h"

#include <stdio.h>
#include <string.h>

static lg_dim dim_time(void) { return lg_dim_base(LG_DIM_TIME); }

static const char *fmt_dim(lg_dim d, char *buf, size_t n)
{
    lg_dim_format(d, buf, n);
    return buf;
}

static const char *quantity_name(lg_dim d)
{
    static const struct {
        int m, l, t;
        const char *name;
    } table[] = {
        {0, 0, 0, "dimensionless"}, {0, 1, 0, "length"},     {1, 0, 0, "mass"},
        {0, 0, 1, "time"},          {0, 2, 0, "area"},       {0, 3, 0, "volume"},
        {0, 1, -1, "velocity"},     {1, 1, -2, "force"},     {1, 2, -2, "energy"},
        {1, 2, 0, "mass*length^2"}, {0, 0, -1, "frequency"}, {1, 1, -1, "momentum"},
    };
    for (size_t i = 0; i < sizeof table / sizeof table[0]; i++)
        if (lg_dim_equal(d, lg_dim_make(table[i].m, table[i].l, table[i].t, 0, 0, 0, 0)))
            return table[i].name;
    return NULL;
}

static bool listed(const lg_dimcheck *d) { return d->n <= LG_DIMCHECK_LIST_MAX; }

/* "q1: m (length)", "x: m (length, inferred from T)", "z: no unit" */
static void write_coord(const lg_model *m, const lg_dimcheck *d, int j, lg_strbuf *out)
{
    char db[48];
    const lg_dimcheck_coord *c = &d->coords[j];
    if (c->source == LG_DIMCHECK_NO_UNIT) {
        lg_strbuf_printf(out, "%s: no unit", m->coords[j].name);
        return;
    }
    const char *q = quantity_name(c->dim);
    const char *text = c->source == LG_DIMCHECK_GIVEN && m->coords[j].unit
                           ? m->coords[j].unit
                           : fmt_dim(c->dim, db, sizeof db);
    const char *from = c->source == LG_DIMCHECK_FROM_T   ? ", inferred from T"
                       : c->source == LG_DIMCHECK_FROM_V ? ", inferred from V"
                                                         : "";
    if (q || *from)
        lg_strbuf_printf(out, "%s: %s (%s%s)", m->coords[j].name, text, q ? q : "",
                         q ? from : from + 2);
    else lg_strbuf_printf(out, "%s: %s", m->coords[j].name, text);
}

/* Four to a line. */
static void write_coord_list(const lg_model *m, const lg_dimcheck *d, lg_strbuf *out)
{
    for (int j = 0; j < d->n; j++) {
        lg_strbuf_puts(out, j % 4 == 0 ? "  " : "    ");
        write_coord(m, d, j, out);
        if (j % 4 == 3 || j == d->n - 1) lg_strbuf_puts(out, "\n");
    }
}

/* Coordinates of the same description as j (dimension and source). */
static bool same_class(const lg_dimcheck *d, int j, int k)
{
    const lg_dimcheck_coord *a = &d->coords[j], *b = &d->coords[k];
    if (a->source != b->source) return false;
    return a->source == LG_DIMCHECK_NO_UNIT || lg_dim_equal(a->dim, b->dim);
}

/* One line per class: "  2000 coordinates like q1: m (length): q1, q2, q3, ..." */
static void write_coord_summary(const lg_model *m, const lg_dimcheck *d, lg_strbuf *out)
{
    int classes = 0;
    for (int j = 0; j < d->n && classes < 8; j++) {
        bool first = true;
        for (int i = 0; i < j && first; i++) first = !same_class(d, i, j);
        if (!first) continue;
        int count = 0, shown = 0;
        for (int k = j; k < d->n; k++) count += same_class(d, j, k);
        lg_strbuf_printf(out, "  %d coordinate%s, as ", count, count == 1 ? "" : "s");
        write_coord(m, d, j, out);
        lg_strbuf_puts(out, ":");
        for (int k = j; k < d->n && shown < 4; k++)
            if (same_class(d, j, k))
                lg_strbuf_printf(out, "%s %s", shown++ ? "," : "", m->coords[k].name);
        lg_strbuf_puts(out, count > shown ? ", ...\n" : "\n");
        classes++;
    }
    if (classes == 8) lg_strbuf_puts(out, "  (and coordinates of other dimensions)\n");
}

/* "J ok", "mismatch: kg*m is not energy", ... for E = X * factor. */
static void write_verdict(const lg_dimcheck_item *it, lg_dim factor, const char *absent,
                          lg_strbuf *out)
{
    char db[48];
    switch (it->verdict) {
    case LG_DIMCHECK_OK:
        lg_strbuf_printf(out, "%s ok%s", fmt_dim(lg_dim_mul(it->dim, factor), db, sizeof db),
                         it->partial ? " (partly: some terms have no unit)" : "");
        break;
    case LG_DIMCHECK_MISMATCH:
        lg_strbuf_printf(out, "mismatch: %s is not energy",
                         fmt_dim(lg_dim_mul(it->dim, factor), db, sizeof db));
        break;
    case LG_DIMCHECK_INCONSISTENT:
        lg_strbuf_puts(out, "inconsistent (see the problems below)");
        break;
    case LG_DIMCHECK_UNKNOWN:
        lg_strbuf_puts(out, it->no_units ? "not checked (written without units)"
                                         : "not checked (a unit is missing)");
        break;
    case LG_DIMCHECK_ABSENT: lg_strbuf_puts(out, absent); break;
    }
    if (it->unitless > 0 && it->verdict != LG_DIMCHECK_ABSENT)
        lg_strbuf_printf(out, "; %d line%s written without units not checked", it->unitless,
                         it->unitless == 1 ? "" : "s");
}

static void write_force(const lg_model *m, const lg_dimcheck *d, int j, lg_strbuf *out)
{
    char db[48];
    const lg_dimcheck_item *q = &d->Q[j];
    const char *name = m->coords[j].name;
    lg_strbuf_printf(out, "  Q[%s]*%s: ", name, name);
    if (q->no_units)
        lg_strbuf_printf(out, "not checked (Q[%s] is written without units)", name);
    else if (q->verdict == LG_DIMCHECK_UNKNOWN && q->known)
        lg_strbuf_printf(out, "not checked (%s has no unit)", name);
    else write_verdict(q, d->coords[j].dim, "", out);
    if (q->known) lg_strbuf_printf(out, " (Q[%s]: %s)", name, fmt_dim(q->dim, db, sizeof db));
    lg_strbuf_puts(out, "\n");
}

/* The Q_j beyond the first LG_DIMCHECK_LIST_MAX, counted by verdict. */
static void write_force_rest(const lg_dimcheck *d, int from, lg_strbuf *out)
{
    static const char *const names[] = {"ok", "mismatch", "inconsistent", "not checked", ""};
    long count[5] = {0, 0, 0, 0, 0}, total = 0;
    for (int j = from; j < d->n; j++)
        if (d->Q[j].verdict != LG_DIMCHECK_ABSENT) {
            count[d->Q[j].verdict]++;
            total++;
        }
    if (total == 0) return;
    lg_strbuf_printf(out, "  ... %ld more Q[q]*q:", total);
    for (int v = 0, k = 0; v < 4; v++)
        if (count[v]) lg_strbuf_printf(out, "%s %ld %s", k++ ? "," : "", count[v], names[v]);
    lg_strbuf_puts(out, "\n");
}

static void write_energies(const lg_model *m, const lg_dimcheck *d, lg_strbuf *out)
{
    char db[48];
    lg_strbuf_puts(out, "  T: ");
    write_verdict(&d->T, lg_dim_none(), "(none)", out);
    lg_strbuf_puts(out, "\n  V: ");
    write_verdict(&d->V, lg_dim_none(), "(none)", out);
    lg_strbuf_puts(out, "\n  D*t: ");
    write_verdict(&d->D, dim_time(), "(no dissipation)", out);
    if (d->D.known) lg_strbuf_printf(out, " (D: %s)", fmt_dim(d->D.dim, db, sizeof db));
    lg_strbuf_puts(out, "\n");
    int shown = 0, j = 0;
    for (; j < d->n && shown < LG_DIMCHECK_LIST_MAX; j++) {
        if (d->Q[j].verdict == LG_DIMCHECK_ABSENT) continue;
        write_force(m, d, j, out);
        shown++;
    }
    write_force_rest(d, j, out);
    if (!shown) lg_strbuf_puts(out, "  Q: (no non-conservative forces)\n");
}

static void write_entry(const lg_model *m, const lg_dimcheck_item *it, char sym, int j, int k,
                        lg_strbuf *out)
{
    char db[48];
    lg_strbuf_printf(out, "%c[%s,%s]: ", sym, m->coords[j].name, m->coords[k].name);
    if (!it->known)
        lg_strbuf_puts(out,
                       it->verdict == LG_DIMCHECK_INCONSISTENT ? "inconsistent" : "unknown");
    else lg_strbuf_puts(out, fmt_dim(it->dim, db, sizeof db));
    if (it->verdict == LG_DIMCHECK_MISMATCH)
        lg_strbuf_puts(out, sym == 'M' ? " (M*q'*q' not energy)" : " (K*q*q not energy)");
}

/* One line per row, the nonzero entries of the upper triangle. */
static void write_matrix(const lg_model *m, const lg_dimcheck_item *x, int n, char sym,
                         lg_strbuf *out)
{
    bool any = false;
    for (int j = 0; j < n; j++) {
        bool row = false;
        for (int k = j; k < n; k++) {
            const lg_dimcheck_item *it = &x[j * n + k];
            if (it->verdict == LG_DIMCHECK_ABSENT) continue;
            lg_strbuf_puts(out, row ? "    " : "  ");
            write_entry(m, it, sym, j, k, out);
            row = any = true;
        }
        if (row) lg_strbuf_puts(out, "\n");
    }
    if (!any) lg_strbuf_printf(out, "  %c: all zero\n", sym);
}

/* "  K: 3999 nonzero entries j <= k: kg/s^2 (3999)" and what is wrong. */
static void write_matrix_summary(const lg_model *m, const lg_dimcheck_matrix *s, char sym,
                                 lg_strbuf *out)
{
    char db[48];
    if (s->nonzero == 0) {
        lg_strbuf_printf(out, "  %c: all zero\n", sym);
        return;
    }
    lg_strbuf_printf(
        out, "  %c: %ld nonzero entr%s %s:", sym, s->nonzero, s->nonzero == 1 ? "y" : "ies",
        s->diagonal_only ? "on the diagonal (too many off it to examine)" : "with j <= k");
    for (int i = 0; i < s->ndims; i++)
        lg_strbuf_printf(out, "%s %s (%ld)", i ? "," : "", fmt_dim(s->dim[i], db, sizeof db),
                         s->count[i]);
    if (s->more_dims) lg_strbuf_puts(out, ", ...");
    if (s->unknown) lg_strbuf_printf(out, "%s %ld unknown", s->ndims ? "," : "", s->unknown);
    lg_strbuf_puts(out, "\n");
    if (s->mismatch)
        lg_strbuf_printf(out, "  %c: %ld entr%s not energy-consistent, the first %c[%s,%s]\n",
                         sym, s->mismatch, s->mismatch == 1 ? "y" : "ies", sym,
                         m->coords[s->bad_j].name, m->coords[s->bad_k].name);
}

static void write_matrices(const lg_model *m, const lg_dimcheck *d, lg_strbuf *out)
{
    if (listed(d) && d->M && d->K) {
        write_matrix(m, d->M, d->n, 'M', out);
        write_matrix(m, d->K, d->n, 'K', out);
        return;
    }
    write_matrix_summary(m, &d->Msum, 'M', out);
    write_matrix_summary(m, &d->Ksum, 'K', out);
}

/* "; written without units: T, Q[q1])" - the roots of numbers and t only. */
static void write_unitless(const lg_model *m, const lg_dimcheck *d, bool open, lg_strbuf *out)
{
    const char *fixed_name[3] = {"T", "V", "D"};
    const lg_dimcheck_item *fixed[3] = {&d->T, &d->V, &d->D};
    int k = 0;
    for (int i = 0; i < 3 + d->n && k < 8; i++) {
        const lg_dimcheck_item *it = i < 3 ? fixed[i] : &d->Q[i - 3];
        if (!it->no_units && it->unitless == 0) continue;
        lg_strbuf_puts(out, k      ? ", "
                            : open ? "; written without units: "
                                   : " (written without units: ");
        if (i < 3) lg_strbuf_puts(out, fixed_name[i]);
        else lg_strbuf_printf(out, "Q[%s]", m->coords[i - 3].name);
        k++;
    }
    if (k == 8) lg_strbuf_puts(out, ", ...");
    lg_strbuf_puts(out, open || k ? ")\n" : "\n");
}

static bool checked(const lg_dimcheck_item *it)
{
    return it->verdict != LG_DIMCHECK_UNKNOWN && it->verdict != LG_DIMCHECK_ABSENT;
}

static void write_verdict_line(const lg_model *m, const lg_dimcheck *d, lg_strbuf *out)
{
    int done = checked(&d->T) + checked(&d->V) + checked(&d->D);
    for (int j = 0; j < d->n; j++) done += checked(&d->Q[j]);
    if (d->problems > 0) {
        lg_strbuf_printf(out, "  verdict: inconsistent (%d problem%s)\n", d->problems,
                         d->problems == 1 ? "" : "s");
        return;
    }
    if (d->unchecked == 0) {
        lg_strbuf_puts(out, "  verdict: consistent\n");
        return;
    }
    lg_strbuf_printf(out, "  verdict: %s", done ? "partly checked" : "not checked");
    for (int i = 0; i < d->nmissing && i < 8; i++) {
        lg_ex s = d->missing[i];
        const char *kind = lg_sym_kind_of(m->ar, s) == LG_SYM_COORD ? "coordinate " : "";
        lg_strbuf_printf(out, "%s%s%s", i ? ", " : " (no unit: ", kind, lg_sym_name(m->ar, s));
    }
    if (d->nmissing > 8) lg_strbuf_printf(out, ", and %d more", d->nmissing - 8);
    write_unitless(m, d, d->nmissing > 0, out);
}

/* The buffer's failure, if it has one, as a status in err. */
static lg_status written(const lg_strbuf *out, lg_err *err)
{
    lg_strbuf_code st = lg_strbuf_status(out);
    if (st == LG_STRBUF_OK) return LG_OK;
    return lg_err_set(err, st == LG_STRBUF_EINVAL ? LG_ERR_IO : LG_ERR_NOMEM,
                      "writing the units report: %s", lg_strbuf_message(out));
}

lg_status lg_dimcheck_write(const lg_model *m, const lg_dimcheck *d, lg_strbuf *out,
                            lg_err *err)
{
    if (!d->any_units) {
        lg_strbuf_puts(out, "units: none given; dimensions not checked\n");
        return written(out, err);
    }
    lg_strbuf_puts(out, "units:\n");
    if (listed(d)) write_coord_list(m, d, out);
    else write_coord_summary(m, d, out);
    write_energies(m, d, out);
    write_matrices(m, d, out);
    for (int i = 0; i < d->nlist; i++)
        lg_strbuf_printf(out, "  problem: %s\n", d->list[i].text);
    write_verdict_line(m, d, out);
    return written(out, err);
}

lg_status lg_dimcheck_report(const lg_model *m, const lg_eom *e, lg_strbuf *out, lg_err *err)
{
    lg_dimcheck d;
    lg_status st = lg_dimcheck_run(m, e, &d, err);
    if (st != LG_OK) {
        lg_strbuf_puts(out, "units: not checked (out of memory)\n");
        return st;
    }
    st = lg_dimcheck_write(m, &d, out, err);
    lg_dimcheck_free(&d);
    return st;
}
