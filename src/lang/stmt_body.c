/* stmt_body.c - rigid bodies and torques: the `body` and `torque`
 * statements (model.h's lg_body and lg_torque; mech/eom.c derives their
 * energies and forces, model/body.h says what a mass and an inertia must
 * be).
 *
 *   body NAME mass = EXPR, inertia = INERTIA, frame = FRAME, at = POINT
 *   torque VEXPR on FRAME          (2-D: a scalar about z)
 *
 * INERTIA is the central inertia tensor in FRAME's axes: (Ixx, Iyy, Izz)
 * or (Ixx, Iyy, Izz, Ixy, Iyz, Izx) in 3-D, one scalar about z in 2-D.
 * The mass and the inertia are numbers and params, so they are checked
 * here, at the statement.  Conventions: those of parse_internal.h.
 * docs/language.md and docs/bodies.md are the reference.
 */
#include "lang/parse_internal.h"
#include "model/body.h"

#include <stdio.h>
#include <string.h>

enum { KEY_MASS, KEY_INERTIA, KEY_FRAME, KEY_AT, KEY_COUNT };
static const char *const body_keys[KEY_COUNT] = {"mass", "inertia", "frame", "at"};

typedef struct body_spec {
    bool have[KEY_COUNT];
    span at[KEY_COUNT]; /* each property's value, for messages */
    lg_body b;
} body_spec;

/* The model's dimension, which the inertia's form follows: decided by the
 * time a body is declared whenever its `at` point exists. */
static bool body_dimension(parser *p, const lg_token *at, int *dim)
{
    if (p->dim) {
        *dim = p->dim;
        return true;
    }
    return lg_parse_error_at(
        p, at,
        "a body's inertia is a scalar in a 2-D model and (Ixx, Iyy, Izz) "
        "in a 3-D one, but no vector has decided this model's dimension "
        "yet: declare the body's point (`point G = ...`) before the body");
}

/* One inertia component: numbers and params. */
static bool inertia_component(parser *p, lg_ex *out)
{
    return lg_parse_scalar_expr(p, NUMERIC_ONLY, "an inertia component", out, NULL);
}

/* 3-D: "(" Ixx "," Iyy "," Izz [ "," Ixy "," Iyz "," Izx ] ")" */
static bool inertia_list(parser *p, lg_body *b)
{
    lg_token open = p->tok;
    char buf[64];
    if (open.kind != LG_TK_LPAREN)
        return lg_parse_error_at(p, &open,
                                 "a 3-D body's inertia is (Ixx, Iyy, Izz), its principal "
                                 "moments in its frame's axes, or (Ixx, Iyy, Izz, Ixy, Iyz, "
                                 "Izx); got %s",
                                 lg_parse_describe(p, &open, buf, sizeof buf));
    lg_parse_advance(p);
    int count = 0;
    for (;;) {
        lg_ex c;
        if (!inertia_component(p, &c)) return false;
        if (count < 6) b->inertia[count] = c;
        count++;
        if (p->tok.kind != LG_TK_COMMA) break;
        lg_parse_advance(p);
    }
    if (!lg_parse_expect(p, LG_TK_RPAREN, "to close the inertia's components")) return false;
    if (count != 3 && count != 6)
        return lg_parse_error_span(p, lg_parse_span_from(p, &open),
                                   "a 3-D body's inertia has 3 components (Ixx, Iyy, Izz) or "
                                   "6 (Ixx, Iyy, Izz, Ixy, Iyz, Izx), got %d",
                                   count);
    b->ninertia = count;
    return true;
}

static bool body_inertia(parser *p, lg_body *b)
{
    int dim = 0;
    lg_token first = p->tok;
    if (!body_dimension(p, &first, &dim)) return false;
    lg_ex zero = lg_ex_int(p->ar, 0);
    for (int i = 0; i < 6; i++) b->inertia[i] = zero;
    if (dim == 3) return inertia_list(p, b);
    value v;
    p->allow = NUMERIC_ONLY;
    p->what = "a 2-D body's inertia";
    bool ok = lg_parse_expr(p, &v);
    p->allow = ANY_NAME;
    if (!ok) return false;
    if (v.dim)
        return lg_parse_error_span(p, v.at,
                                   "a 2-D body's inertia is one scalar, its moment about z "
                                   "through the mass centre; this is a %d-D vector",
                                   v.dim);
    b->inertia[2] = v.c[0];
    b->ninertia = 1;
    return true;
}

/* at = POINT (a declared point) */
static bool body_point(parser *p, int *k)
{
    lg_token t;
    if (!lg_parse_expect_name(p, "a point's name", "after 'at =' (the body's mass centre)",
                              &t))
        return false;
    const char *s = lg_parse_tok_text(p, &t);
    const name_entry *e = lg_parse_names_find(&p->names, s, t.len);
    if (!e)
        return lg_parse_error_at(p, &t,
                                 "unknown point '%.*s': a body is at its mass centre, a point "
                                 "declared before it (`point %.*s = ...`)",
                                 (int)t.len, s, (int)t.len, s);
    if (lg_parse_refused(p, &t)) return false;
    if (e->kind != NAME_POINT)
        return lg_parse_error_at(
            p, &t,
            "a body is at a point, its mass centre; '%.*s' is %s (declare "
            "`point G = ...` and write at = G)",
            (int)t.len, s, lg_parse_kind_article(e->kind));
    lg_parse_advance(p);
    lg_token next = p->tok;
    if (next.kind != LG_TK_COMMA && next.kind != LG_TK_NEWLINE && next.kind != LG_TK_SEMI &&
        next.kind != LG_TK_EOF)
        return lg_parse_error_at(p, &next,
                                 "a body's `at` is the name of its mass centre, a point: for "
                                 "an expression, declare it first (`point G = %.*s ...`) and "
                                 "write at = G",
                                 (int)t.len, s);
    *k = e->index;
    return true;
}

/* body_item = KEY "=" value   (KEY one of body_keys) */
static bool body_item(parser *p, body_spec *bs)
{
    int k = lg_parse_property_key(p, body_keys, KEY_COUNT, bs->have, "body",
                                  "mass, inertia, frame or at");
    if (k < 0) return false;
    lg_token first = p->tok;
    bool ok;
    switch (k) {
    case KEY_MASS:
        ok = lg_parse_scalar_expr(p, NUMERIC_ONLY, "a body's mass", &bs->b.m, NULL);
        break;
    case KEY_INERTIA: ok = body_inertia(p, &bs->b); break;
    case KEY_FRAME:
        ok = lg_parse_frame_named(p, "after 'frame =' (the body's orientation)",
                                  "a body's frame is N or a frame declared before it, with "
                                  "`frame B = rotate(PARENT, AXIS, ANGLE)`",
                                  &bs->b.frame);
        break;
    default: ok = body_point(p, &bs->b.point); break;
    }
    bs->at[k] = lg_parse_span_from(p, &first);
    return ok;
}

/* The mass and inertia at the params' values, checked (model/body.h). */
static bool body_values(parser *p, const body_spec *bs)
{
    double m, In[6];
    if (!lg_parse_numeric_value(p, bs->b.m, bs->at[KEY_MASS], "the body's mass", &m))
        return false;
    for (int i = 0; i < 6; i++)
        if (!lg_parse_numeric_value(p, bs->b.inertia[i], bs->at[KEY_INERTIA],
                                    "an inertia component", &In[i]))
            return false;
    char why[400];
    lg_body_fault f = lg_body_examine(m, In, bs->b.ninertia, why, sizeof why);
    if (f == LG_BODY_SOUND || f == LG_BODY_NOT_PHYSICAL) return true; /* check warns */
    return lg_parse_error_span(p, bs->at[f == LG_BODY_MASS ? KEY_MASS : KEY_INERTIA], "%s",
                               why);
}

static bool add_body(parser *p, const lg_token *name, body_spec *bs)
{
    lg_model *m = p->m;
    if (!lg_elab_grow_one((void **)&m->bodies, &p->capbodies, m->nbodies, sizeof *m->bodies))
        return lg_parse_out_of_memory(p);
    lg_body *b = &bs->b;
    b->name = lg_parse_copy_token(p, name, "");
    if (!b->name) return false;
    b->loc = (lg_loc){name->line, name->col};
    b->mass_loc = (lg_loc){bs->at[KEY_MASS].line, bs->at[KEY_MASS].col};
    b->inertia_loc = (lg_loc){bs->at[KEY_INERTIA].line, bs->at[KEY_INERTIA].col};
    b->mass_span = lg_parse_span_length(bs->at[KEY_MASS]);
    b->inertia_span = lg_parse_span_length(bs->at[KEY_INERTIA]);
    m->bodies[m->nbodies] = *b;
    return lg_parse_add_name(p, name, NAME_BODY, m->nbodies++, LG_EX_NONE);
}

/* The body statement after its name. */
static bool body_after_name(parser *p, const lg_token *name_tok)
{
    lg_token name = *name_tok;
    body_spec bs;
    memset(&bs, 0, sizeof bs);
    for (;;) {
        if (!body_item(p, &bs)) return false;
        if (p->tok.kind != LG_TK_COMMA) break;
        lg_parse_advance(p);
    }
    for (int k = 0; k < KEY_COUNT; k++)
        if (!bs.have[k])
            return lg_parse_error_at(p, &name,
                                     "the body has no %s (a body gives mass, inertia, frame "
                                     "and at: `body %.*s mass = m, inertia = ..., frame = B, "
                                     "at = G`)",
                                     body_keys[k], (int)name.len, lg_parse_tok_text(p, &name));
    return body_values(p, &bs) && add_body(p, &name, &bs);
}

/* body_stmt = "body" NAME body_item { "," body_item } */
bool lg_parse_body_stmt(parser *p, const lg_token *kw)
{
    (void)kw;
    return lg_parse_declaration(p, "a body", NAME_BODY, body_after_name);
}

/* torque_stmt = "torque" expr "on" FRAME */
bool lg_parse_torque_stmt(parser *p, const lg_token *kw)
{
    value v;
    p->allow = ANY_NAME;
    p->what = "a torque";
    p->vel_seen = false;
    if (!lg_parse_expr(p, &v)) return false;
    char buf[64];
    if (v.dim == 0 && p->dim == 3)
        return lg_parse_error_span(p, v.at,
                                   "in a 3-D model a torque is a vector, such as T*B.z or "
                                   "(Tx, Ty, Tz) (components in N); this is a scalar");
    if (v.dim == 0 && p->dim == 0)
        return lg_parse_error_span(p, v.at,
                                   "a scalar torque (about z) belongs to a 2-D model, but no "
                                   "vector has decided this model's dimension yet: declare "
                                   "its points first");
    if (v.dim == 2)
        return lg_parse_error_span(p, v.at,
                                   "in a 2-D model a torque is the scalar about z, such as "
                                   "-c*th'; this is a 2-D vector");
    if (v.dim && !lg_parse_check_dimension(p, &v, "this torque", "the torque")) return false;
    if (!lg_parse_tok_is(p, &p->tok, "on"))
        return lg_parse_error_at(p, &p->tok,
                                 "expected 'on' and a frame after the torque (torque VEXPR on "
                                 "FRAME), got %s",
                                 lg_parse_describe(p, &p->tok, buf, sizeof buf));
    lg_parse_advance(p);
    int frame;
    if (!lg_parse_frame_named(p, "after 'on' (the frame the torque turns)",
                              "a torque acts on N or a frame declared before it (the frame "
                              "of the body it turns)",
                              &frame))
        return false;
    lg_model *m = p->m;
    if (!lg_elab_grow_one((void **)&m->torques, &p->captorques, m->ntorques,
                          sizeof *m->torques))
        return lg_parse_out_of_memory(p);
    lg_torque tq = {{3, {v.c[0], v.c[1], v.c[2]}}, frame, {kw->line, kw->col}};
    if (!v.dim) tq.tau = (lg_vec){2, {LG_EX_NONE, LG_EX_NONE, v.c[0]}};
    m->torques[m->ntorques++] = tq;
    return true;
}
