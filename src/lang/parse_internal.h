/* parse_internal.h - what the parser's files share: the parser state, the
 * name table, the values expressions denote, and the helpers that the
 * statement files (stmt_*.c) call.  Private to src/lang/: nothing outside
 * the parser includes it (the model-building code, elaborate.h, never sees
 * a token).
 *
 * Files:
 *   parse.c       the parser proper: names, errors, tokens, the expression
 *                 core, the statement table and its dispatch, the entry
 *                 point lg_model_parse (model/model.h)
 *   stmt_*.c      the statements, by family; each `NAME_stmt(p, kw)` parses
 *                 one statement after its keyword `kw` and is listed in the
 *                 table in parse.c
 *
 * Prefix: lg_parse_ for the shared helpers (file-local ones are static and
 * unprefixed).  Conventions: a parse function returns false after it has
 * reported an error (or silently, on a token the lexer already reported,
 * or when memory ran out: p->nomem); the parser then skips to the end of
 * the statement.  The model (p->m) owns everything added to it.
 */
#ifndef LG_PARSE_INTERNAL_H
#define LG_PARSE_INTERNAL_H

#include "model/model.h"
#include "lang/lex.h"

#include <stdbool.h>
#include <stddef.h>

#define PI_VALUE 3.14159265358979323846

#if defined(__GNUC__)
#define PRINTF_LIKE(f, a) __attribute__((format(printf, f, a)))
#else
#define PRINTF_LIKE(f, a)
#endif

/* ---- names: an open-addressing hash table of everything declared ---------- */

typedef enum name_kind { NAME_PARAM = 1, NAME_LET, NAME_COORD, NAME_POINT, NAME_BEAM } name_kind;

typedef struct name_entry {
    char *name;                 /* owned; NULL marks an empty slot */
    size_t len;
    name_kind kind;
    int index;                  /* into params, coords or points */
    lg_ex ex;                   /* a param's or coordinate's symbol, a let's expression */
    int line, col;              /* where it was declared */
} name_entry;

typedef struct name_table {
    name_entry *slots;
    size_t cap, used;           /* cap is 0 or a power of two */
} name_table;

/* ---- the parser state ------------------------------------------------------ */
typedef struct span {           /* a stretch of one line */
    int line, col;
    size_t pos, end;            /* byte offsets */
} span;

typedef struct value {          /* what an expression denotes */
    int dim;                    /* 0: a scalar in c[0]; 2 or 3: a vector */
    lg_ex c[3];
    int point;                  /* >= 0 when it is just a point's name */
    span at;
} value;

typedef struct force_item {
    int coord;
    lg_ex e;
} force_item;

typedef struct ex_list {        /* a growable array of terms */
    lg_ex *v;
    size_t n, cap;
} ex_list;

typedef enum restriction {
    ANY_NAME,                   /* coordinates, velocities, t, lets, points */
    NUMERIC_ONLY                /* numbers and params (param and init values) */
} restriction;

typedef struct parser {
    lg_lexer lx;
    lg_diags *diags;
    lg_model *m;
    lg_arena *ar;
    lg_token tok;               /* the current token */
    lg_token ahead;             /* one token of lookahead, if has_ahead */
    bool has_ahead;
    size_t prev_end;            /* end of the last token consumed */
    int depth;
    bool nomem, fatal;
    long statements;
    name_table names;
    ex_list stack;              /* terms of the + and * runs being collected */
    ex_list T, V, D;            /* kinetic, potential, dissipation lines */
    force_item *forces;
    size_t nforces, capforces;
    lg_ex *qs, *vs;             /* coordinate and velocity symbols, for der() */
    int capcoords, capparams, cappoints, capmasses, caploads, capinits, capbeams, capoutputs;
    int capconstraints;
    double *values;             /* symbol values while params are evaluated */
    size_t nvalues;
    bool *initialized;          /* [2*k + velocity]: an init was given */
    /* the restriction on names in the expression being parsed */
    restriction allow;
    const char *what;           /* "a param's value", for messages */
    lg_ex beam_x;               /* in a beam's mass, EI or load: the symbol
                                   that `x` names (else LG_EX_NONE) */
    const char *defining;       /* the name being declared, for "used in its own" */
    size_t defining_len;
    bool vel_seen;              /* a velocity-dependent primary was parsed ... */
    span vel_at;                /* ... here (the first) */
    int dim;                    /* 2 or 3 once a vector statement fixed it */
    lg_loc dim_loc;
    const char *dim_what;
    bool saw_coord;
    lg_loc gravity_loc;
    int errors_before;          /* diags->errors when the parse began */
    int capterms;               /* of m->terms */
    size_t capexlocs;           /* of m->ex_locs */
    unsigned char *ex_seen;     /* by node id: already in m->ex_locs */
    size_t ex_seen_cap;
} parser;

#endif
