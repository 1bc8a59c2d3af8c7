#define _POSIX_C_SOURCE 200809L /* open_memstream */
/* api_units.c - units in the outputs, and the units part of `check`.
 *
 * Everything the writers print is in SI (params are converted when the
 * model is read; a coordinate's unit is SI-coherent), so a quantity's unit
 * follows from the coordinates' dimensions alone: with u_j the unit of q_j
 * and J the joule, Q_j is in J/u_j, and the entries of the equations are
 *   M_jk in [Q_j]/[q_k''] = J s^2/(u_j u_k),  C_jk in J s/(u_j u_k),
 *   K_jk in J/(u_j u_k),  f_j in [Q_j].
 * A coordinate's unit is the one written, else the one `check` infers from
 * T or V (lg_dimcheck_coords), else unknown: then every quantity that needs
 * it is null.  The units are computed once per system (they do not change
 * with --set) and kept in lg_system.units.
 *
 * Coordinates with the same unit form a class; the strings of the matrix
 * entries are made once per pair of classes, so the JSON of a 2000-coordinate
 * chain costs no formatting per entry.
 */
#include "api/api.h"
#include "base/alloc.h"
#include "mech/dimcheck.h"
#include "sym/units.h"

#include <stdlib.h>
#include <string.h>

enum { UNIT_TEXT = 64, PAIR_TABLE_MAX = 64 };

/* The JSON lists the units of every matrix entry up to this many
 * coordinates; beyond, an entry's unit is the row's over the column's
 * (generalized_forces[j] / accelerations[k] for M), and n*n strings would
 * outgrow the numbers they describe. */
#define UNITS_MATRIX_MAX 64

typedef char unit_text[UNIT_TEXT];

typedef struct unit_class {
    bool known;
    lg_dim dim;
    unit_text coord, velocity, acceleration, force;
} unit_class;

struct lg_api_units {
    int n;
    int *cls;                   /* n: the class of coordinate j */
    int ncls;
    unit_class *classes;
    unit_text *pair;            /* ncls*ncls*3 (M, C, K) when ncls <= PAIR_TABLE_MAX */
    bool any;                   /* some coordinate's unit is known */
    int nlambda;
    unit_text *lambda;          /* nlambda: the multipliers' ("" when unknown) */
};

/* ---- unit strings ---------------------------------------------------------- */

static lg_dim seconds(int p) { return lg_dim_pow(lg_dim_base(LG_DIM_TIME), p, 1); }

/* The written unit when it is one plain name (rad, m), so its velocity
 * reads rad/s; NULL for a compound one. */
static bool plain_name(const char *u)
{
    if (!u || !*u) return false;
    for (const char *c = u; *c; c++)
        if (!((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z'))) return false;
    return true;
}

static void class_texts(unit_class *c, const char *written)
{
    if (!c->known) return;
    if (written) snprintf(c->coord, sizeof c->coord, "%s", written);
    else lg_dim_format(c->dim, c->coord, sizeof c->coord);
    if (plain_name(written)) {
        snprintf(c->velocity, sizeof c->velocity, "%s/s", written);
        snprintf(c->acceleration, sizeof c->acceleration, "%s/s^2", written);
    } else {
        lg_dim_format(lg_dim_mul(c->dim, seconds(-1)), c->velocity, sizeof c->velocity);
        lg_dim_format(lg_dim_mul(c->dim, seconds(-2)), c->acceleration, sizeof c->acceleration);
    }
    lg_dim_format_mechanical(lg_dim_div(lg_dim_energy(), c->dim), c->force, sizeof c->force);
}

/* Entry (a, b) of M (which 0), C (1) or K (2): J s^(2-which) / (u_a u_b). */
static void pair_text(const unit_class *a, const unit_class *b, int which, char *buf, size_t n)
{
    if (!a->known || !b->known) {
        buf[0] = '\0';
        return;
    }
    lg_dim d = lg_dim_div(lg_dim_mul(lg_dim_energy(), seconds(2 - which)), lg_dim_mul(a->dim, b->dim));
    lg_dim_format_mechanical(d, buf, n);
}

/* ---- the classes --------------------------------------------------------------- */

static bool same_class(const unit_class *c, const lg_dimcheck_coord *q, const char *written,
                       const char *class_written)
{
    bool known = q->source != LG_DIMCHECK_NO_UNIT;
    if (c->known != known) return false;
    if (!known) return true;
    if (!lg_dim_equal(c->dim, q->dim)) return false;
    if (!written || !class_written) return written == class_written;
    return strcmp(written, class_written) == 0;
}

static int class_of(lg_api_units *u, const lg_model *m, const lg_dimcheck_coord *coords, int j,
                    const int *first)
{
    const char *w = coords[j].source == LG_DIMCHECK_GIVEN ? m->coords[j].unit : NULL;
    for (int c = 0; c < u->ncls; c++) {
        int f = first[c];
        const char *fw = coords[f].source == LG_DIMCHECK_GIVEN ? m->coords[f].unit : NULL;
        if (same_class(&u->classes[c], &coords[j], w, fw)) return c;
    }
    unit_class *c = &u->classes[u->ncls];
    memset(c, 0, sizeof *c);
    c->known = coords[j].source != LG_DIMCHECK_NO_UNIT;
    c->dim = coords[j].dim;
    class_texts(c, w);
    return u->ncls++;
}

static bool make_pairs(lg_api_units *u)
{
    if (u->ncls > PAIR_TABLE_MAX) return true;
    size_t nc = (size_t)u->ncls;
    size_t count = nc * nc * 3;
    u->pair = lg_malloc((count > 0 ? count : 1) * sizeof *u->pair);
    if (!u->pair) return false;
    for (size_t a = 0; a < nc; a++)
        for (size_t b = 0; b < nc; b++)
            for (int w = 0; w < 3; w++)
                pair_text(&u->classes[a], &u->classes[b], w, u->pair[(a * nc + b) * 3 + (size_t)w], UNIT_TEXT);
    return true;
}

/* lambda_K: G^T lambda adds to Q_j, with G_Kj = dC_K/dq_j (holonomic) or
 * dC_K/dq_j' (on the velocities), so lambda_K is J/[C_K] or W/[C_K]. */
static bool make_multipliers(lg_api_units *u, const lg_model *m, const lg_dimcheck_coord *coords)
{
    u->nlambda = m->nconstraints;
    u->lambda = lg_calloc((size_t)(u->nlambda ? u->nlambda : 1), sizeof *u->lambda);
    if (!u->lambda) return false;
    if (u->nlambda == 0) return true;
    lg_dimcheck_ctx *c = lg_dimcheck_ctx_new(m);
    if (!c) return false;
    lg_dimcheck_ctx_set_coords(c, coords);
    int rc = 0;
    for (int k = 0; k < u->nlambda && rc != -2; k++) {
        lg_dim d;
        rc = lg_dimcheck_dim_of(c, m->constraints[k].e, &d);
        if (rc != 1) continue;
        lg_dim work = m->constraints[k].holonomic ? lg_dim_energy() : lg_dim_mul(lg_dim_energy(), seconds(-1));
        lg_dim_format_mechanical(lg_dim_div(work, d), u->lambda[k], UNIT_TEXT);
    }
    lg_dimcheck_ctx_free(c);
    return rc != -2;
}

static lg_api_units *units_make(const lg_system *s, const lg_dimcheck_coord *coords)
{
    const lg_model *m = s->model;
    int n = m->ncoords;
    lg_api_units *u = lg_calloc(1, sizeof *u);
    int *first = lg_malloc((size_t)(n ? n : 1) * sizeof *first);
    if (u) {
        u->n = n;
        u->cls = lg_malloc((size_t)(n ? n : 1) * sizeof *u->cls);
        u->classes = lg_malloc((size_t)(n ? n : 1) * sizeof *u->classes);
    }
    bool ok = u && first && u->cls && u->classes;
    for (int j = 0; ok && j < n; j++) {
        int before = u->ncls;
        u->cls[j] = class_of(u, m, coords, j, first);
        if (u->ncls > before) first[u->cls[j]] = j;
        u->any |= u->classes[u->cls[j]].known;
    }
    ok = ok && make_pairs(u) && make_multipliers(u, m, coords);
    lg_free(first);
    if (!ok) {
        lg_api_units_free(u);
        return NULL;
    }
    return u;
}

void lg_api_units_free(lg_api_units *u)
{
    if (!u) return;
    lg_free(u->lambda);
    lg_free(u->cls);
    lg_free(u->classes);
    lg_free(u->pair);
    lg_free(u);
}

lg_status lg_api_units_get(lg_system *s, char **err)
{
    if (s->units) return LG_OK;
    lg_status st = lg_system_derive(s, err);
    if (st != LG_OK) return st;
    int n = s->model->ncoords;
    lg_dimcheck_coord *coords = lg_calloc((size_t)(n ? n : 1), sizeof *coords);
    if (coords && lg_dimcheck_coords(s->model, s->eom, coords) == 0) s->units = units_make(s, coords);
    lg_free(coords);
    if (!s->units) return lg_api_fail(err, LG_ERR_NOMEM, "error: out of memory (the units of the output)");
    return LG_OK;
}

/* ---- accessors ------------------------------------------------------------------ */

static const unit_class *cls(const lg_api_units *u, int j) { return &u->classes[u->cls[j]]; }

static const char *or_null(const char *s) { return s && s[0] ? s : NULL; }

const char *lg_api_units_coord(const lg_system *s, int j)
{
    return s->units && cls(s->units, j)->known ? cls(s->units, j)->coord : NULL;
}

/* Entry (j, k) of M (0), C (1) or K (2); NULL when unknown. */
static const char *entry(const lg_api_units *u, int j, int k, int which, unit_text scratch)
{
    if (u->pair) {
        size_t nc = (size_t)u->ncls;
        return or_null(u->pair[((size_t)u->cls[j] * nc + (size_t)u->cls[k]) * 3 + (size_t)which]);
    }
    pair_text(cls(u, j), cls(u, k), which, scratch, UNIT_TEXT);
    return or_null(scratch);
}

/* ---- JSON ----------------------------------------------------------------------- */

static void json_unit(lg_strbuf *b, const char *s)
{
    if (s && s[0]) lg_print_json_string(s, b);
    else lg_strbuf_puts(b, "null");
}

typedef enum per_coord { PC_COORD, PC_VELOCITY, PC_ACCELERATION, PC_FORCE } per_coord;

static void json_per_coord(lg_strbuf *b, const lg_api_units *u, const char *key, per_coord what)
{
    lg_strbuf_printf(b, "\"%s\": [", key);
    for (int j = 0; j < u->n; j++) {
        const unit_class *c = cls(u, j);
        const char *s = !c->known ? NULL
                        : what == PC_COORD ? c->coord
                        : what == PC_VELOCITY ? c->velocity
                        : what == PC_ACCELERATION ? c->acceleration : c->force;
        if (j) lg_strbuf_puts(b, ", ");
        json_unit(b, s);
        if (j % 64 == 63) lg_strbuf_drain(b);
    }
    lg_strbuf_puts(b, "]");
}

static void json_matrix(lg_strbuf *b, const lg_api_units *u, const char *key, int which)
{
    unit_text scratch;
    lg_strbuf_printf(b, "\"%s\": [", key);
    for (int j = 0; j < u->n; j++) {
        lg_strbuf_puts(b, j ? ", [" : "[");
        for (int k = 0; k < u->n; k++) {
            if (k) lg_strbuf_puts(b, ", ");
            json_unit(b, entry(u, j, k, which, scratch));
        }
        lg_strbuf_puts(b, "]");
        lg_strbuf_drain(b);
    }
    lg_strbuf_puts(b, "]");
}

void lg_api_units_json_derive(const lg_system *s, lg_strbuf *b)
{
    const lg_api_units *u = s->units;
    if (!u) return;
    lg_strbuf_puts(b, ",\n \"units\": {\"t\": \"s\", ");
    json_per_coord(b, u, "coordinates", PC_COORD);
    lg_strbuf_puts(b, ",\n   ");
    json_per_coord(b, u, "velocities", PC_VELOCITY);
    lg_strbuf_puts(b, ",\n   ");
    json_per_coord(b, u, "accelerations", PC_ACCELERATION);
    if (u->n <= UNITS_MATRIX_MAX) {
        lg_strbuf_puts(b, ",\n   ");
        json_matrix(b, u, "mass_matrix", 0);
    }
    lg_strbuf_puts(b, ",\n   ");
    json_per_coord(b, u, "forcing", PC_FORCE);
    lg_strbuf_puts(b, "}");
}

void lg_api_units_json_modes(const lg_system *s, lg_strbuf *b)
{
    const lg_api_units *u = s->units;
    if (!u) return;
    lg_strbuf_puts(b, ",\n \"units\": {");
    json_per_coord(b, u, "coordinates", PC_COORD);
    lg_strbuf_puts(b, ",\n   ");
    json_per_coord(b, u, "equilibrium", PC_COORD);
    lg_strbuf_puts(b, ",\n   ");
    json_per_coord(b, u, "velocities", PC_VELOCITY);
    lg_strbuf_puts(b, ",\n   ");
    json_per_coord(b, u, "accelerations", PC_ACCELERATION);
    lg_strbuf_puts(b, ",\n   ");
    json_per_coord(b, u, "generalized_forces", PC_FORCE);
    if (u->n <= UNITS_MATRIX_MAX) {
        lg_strbuf_puts(b, ",\n   ");
        json_matrix(b, u, "mass_matrix", 0);
        lg_strbuf_puts(b, ",\n   ");
        json_matrix(b, u, "damping_matrix", 1);
        lg_strbuf_puts(b, ",\n   ");
        json_matrix(b, u, "stiffness_matrix", 2);
    }
    lg_strbuf_puts(b, ",\n   \"omega\": \"rad/s\", \"frequency_hz\": \"Hz\", \"damping_ratio\": \"1\",\n   ");
    json_per_coord(b, u, "shape", PC_COORD);
    /* u^T M u and u^T K u for a shape u in the coordinates' units */
    lg_strbuf_puts(b, ",\n   \"generalized_mass\": \"kg*m^2\", \"generalized_stiffness\": \"J\"}");
}

/* ---- text ------------------------------------------------------------------------ */

void lg_api_units_text_comment(const lg_system *s, lg_strbuf *b)
{
    const lg_api_units *u = s->units;
    if (!u || !u->any) return;
    const lg_model *m = s->model;
    int shown = u->n < LG_DIMCHECK_LIST_MAX ? u->n : LG_DIMCHECK_LIST_MAX;
    lg_strbuf_puts(b, "# units (SI):");
    for (int j = 0; j < shown; j++)
        lg_strbuf_printf(b, "%s %s [%s]", j ? "," : "", m->coords[j].name,
                         cls(u, j)->known ? cls(u, j)->coord : "?");
    lg_strbuf_puts(b, u->n > shown ? ", ...;" : ";");
    lg_strbuf_puts(b, " the equation of");
    for (int j = 0; j < shown; j++)
        lg_strbuf_printf(b, "%s %s in %s", j ? "," : "", m->coords[j].name,
                         cls(u, j)->known ? cls(u, j)->force : "?");
    lg_strbuf_puts(b, u->n > shown ? ", ...\n" : "\n");
}

void lg_api_units_param(const lg_system *s, int k, lg_strbuf *b)
{
    const lg_param *p = &s->model->params[k];
    if (!p->unit) return;
    lg_unit u;
    char si[UNIT_TEXT];
    if (p->unit_scale == 1.0 || lg_unit_parse(p->unit, strlen(p->unit), &u, NULL, NULL, 0) != LG_UNIT_OK) {
        lg_strbuf_printf(b, " [%s]", p->unit);
        return;
    }
    /* the value is SI: its SI unit, then the value as written */
    lg_dim_format_mechanical(u.dim, si, sizeof si);
    /* 15 digits: the division may not give the written number back exactly */
    lg_strbuf_printf(b, " [%s] (%.15g [%s])", si, p->value / p->unit_scale, p->unit);
}

/* The units of a matrix's entries under its table: one line when they are
 * all alike, else a block laid out like the numbers (%13s columns). */
void lg_api_units_table_matrix(const lg_system *s, char which, lg_strbuf *b)
{
    const lg_api_units *u = s->units;
    if (!u || !u->any || u->n == 0) return;
    int w = which == 'M' ? 0 : which == 'C' ? 1 : 2;
    unit_text scratch, first;
    const char *e0 = entry(u, 0, 0, w, scratch);
    snprintf(first, sizeof first, "%s", e0 ? e0 : "?");
    bool alike = e0 != NULL;
    for (int j = 0; j < u->n && alike; j++)
        for (int k = 0; k < u->n && alike; k++) {
            const char *e = entry(u, j, k, w, scratch);
            alike = e && strcmp(e, first) == 0;
        }
    if (alike) {
        lg_strbuf_printf(b, "  (every entry in %s)\n", first);
        return;
    }
    for (int j = 0; j < u->n; j++) {
        lg_strbuf_printf(b, "  %-10.10s", j == 0 ? "(units)" : "");
        for (int k = 0; k < u->n; k++) {
            const char *e = entry(u, j, k, w, scratch);
            lg_strbuf_printf(b, " %13s", e ? e : "?");
        }
        lg_strbuf_puts(b, "\n");
    }
}

/* ---- simulate's columns ----------------------------------------------------------- */

lg_status lg_system_write_column_units(lg_system *s, bool energy, bool reactions, FILE *out, char **err)
{
    lg_status st = lg_api_units_get(s, err);
    if (st != LG_OK) return st;
    const lg_api_units *u = s->units;
    lg_strbuf b;
    lg_strbuf_init(&b);
    b.sink = out;
    lg_strbuf_puts(&b, "[\"s\"");
    for (int j = 0; j < u->n; j++) {
        lg_strbuf_puts(&b, ", ");
        json_unit(&b, cls(u, j)->known ? cls(u, j)->coord : NULL);
    }
    for (int j = 0; j < u->n; j++) {
        lg_strbuf_puts(&b, ", ");
        json_unit(&b, cls(u, j)->known ? cls(u, j)->velocity : NULL);
        if (j % 64 == 63) lg_strbuf_drain(&b);
    }
    for (int k = 0; reactions && k < u->nlambda; k++) {
        lg_strbuf_puts(&b, ", ");
        json_unit(&b, u->lambda[k]);
    }
    if (energy) lg_strbuf_puts(&b, ", \"J\", \"J\", \"J\"");
    lg_strbuf_puts(&b, "]");
    return lg_api_flush(&b, out, err);
}

/* ---- check ---------------------------------------------------------------------- */

/* The diagnostics of one level, as lg_diags_print prints them. */
static char *diags_text(const lg_diags *d, lg_diag_level level)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&buf, &len);
    if (!mem) return NULL;
    for (int i = 0; i < d->count; i++)
        if (d->items[i].level == level) lg_diag_print(d, &d->items[i], mem);
    if (level == LG_DIAG_ERROR && d->dropped > 0)
        fprintf(mem, "%s: note: %d more error%s not shown\n", d->file ? d->file : "<input>", d->dropped,
                d->dropped == 1 ? "" : "s");
    fclose(mem);
    if (!buf) return NULL;
    char *copy = lg_strdup(buf);
    free(buf);                  /* open_memstream's buffer comes from malloc */
    return copy;
}

lg_status lg_api_write_units_check(lg_system *s, lg_strbuf *b, char **err)
{
    lg_dimcheck d;
    if (lg_dimcheck_run(s->model, s->eom, &d) != 0)
        return lg_api_fail(err, LG_ERR_NOMEM, "%s: error: out of memory (checking the units)", s->file);
    lg_diags dg;
    lg_diags_init(&dg, s->file, s->text, strlen(s->text));
    dg.max_errors = 0;          /* the report lists every problem: so do the errors */
    int errors = lg_dimcheck_write(s->model, &d, b) == 0 ? lg_dimcheck_locate(s->model, &d, &dg) : -1;
    char *warnings = errors >= 0 ? diags_text(&dg, LG_DIAG_WARNING) : NULL;
    char *located = errors > 0 ? diags_text(&dg, LG_DIAG_ERROR) : NULL;
    lg_status st = LG_OK;
    if (errors < 0 || !warnings || (errors > 0 && !located))
        st = lg_api_fail(err, LG_ERR_NOMEM, "%s: error: out of memory (checking the units)", s->file);
    else if (warnings[0])
        lg_strbuf_puts(b, warnings);
    if (st == LG_OK && errors > 0) {
        st = LG_ERR_MODEL;
        if (err) *err = located;
        else lg_free(located);
        located = NULL;
    }
    lg_free(warnings);
    lg_free(located);
    lg_diags_clear(&dg);
    lg_dimcheck_free(&d);
    return st;
}
