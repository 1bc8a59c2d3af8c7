/* stmt_frame.c - the `frame` statement: a reference frame made from N or an
 * earlier frame by one simple rotation (model/frame.h keeps its direction
 * cosines and angular velocity).
 *
 * The rotation decides the model's dimension when nothing has yet: one
 * about x or y makes the model 3-D (a 2-D model's frames turn about z
 * only); one about z leaves it open (the frame's unit vectors then take
 * the dimension of the model, parse_expr.c).  Conventions: those of
 * parse_internal.h.  docs/language.md and docs/bodies.md are the reference.
 */
#include "base/grow.h"
#include "lang/parse_internal.h"
#include "model/frame.h"

#include <stdio.h>

/* The rotation's axis (the current token, consumed): x, y or z of the
 * parent, and about z only in a 2-D model. */
static bool rotation_axis(parser *p, int *axis)
{
    lg_token t;
    if (!lg_parse_expect_name(p, "the axis (x, y or z)", "second in rotate()", &t))
        return false;
    const char *s = lg_parse_tok_text(p, &t);
    *axis = lg_frame_axis_of(s, t.len);
    if (*axis < 0)
        return lg_parse_error_at(
            p, &t,
            "the axis of a rotation is x, y or z (of the parent frame), got "
            "'%.*s': write rotate(PARENT, x, ANGLE), or y, or z",
            (int)t.len, s);
    static const char *const about[] = {"the rotation about x", "the rotation about y"};
    if (*axis != 2 && p->dim == 2)
        return lg_parse_error_at(
            p, &t,
            "a rotation about %s makes a 3-D frame, but this model is 2-D "
            "(%s at %d:%d is 2-D): a 2-D model's frames turn about z only "
            "(rotate(PARENT, z, ANGLE)); for a 3-D model write its "
            "vectors with 3 components",
            lg_frame_axis_name(*axis), p->dim_what, p->dim_loc.line, p->dim_loc.col);
    if (*axis != 2 && p->dim == 0) {
        p->dim = 3;
        p->dim_loc = (lg_loc){t.line, t.col};
        p->dim_what = about[*axis];
    }
    lg_parse_advance(p);
    return true;
}

/* rotate(PARENT, AXIS, ANGLE) after "frame NAME =" */
static bool rotation(parser *p, int *parent, int *axis, lg_ex *angle)
{
    char buf[64];
    if (!lg_parse_tok_is(p, &p->tok, "rotate") || lg_parse_peek(p)->kind != LG_TK_LPAREN)
        return lg_parse_error_at(p, &p->tok,
                                 "expected rotate(PARENT, AXIS, ANGLE) after '=', got %s",
                                 lg_parse_describe(p, &p->tok, buf, sizeof buf));
    lg_parse_advance(p);
    lg_parse_advance(p); /* '(' */
    span at;
    if (!lg_parse_frame_named(p, "first in rotate() (the parent frame)",
                              "rotate() turns N or a frame declared before", parent) ||
        !lg_parse_expect(p, LG_TK_COMMA, "after the parent frame (the axis comes next)") ||
        !rotation_axis(p, axis) ||
        !lg_parse_expect(p, LG_TK_COMMA, "after the axis (the angle comes next)") ||
        !lg_parse_scalar_expr(p, ANY_NAME, "a rotation's angle", angle, &at))
        return false;
    unsigned flags = lg_ex_flags(p->ar, *angle);
    return lg_parse_no_velocity(
               p, flags, at,
               "a rotation's angle depends on a velocity, but it may depend on "
               "the coordinates, params and t only") &&
           lg_parse_expect(p, LG_TK_RPAREN, "to close rotate()");
}

/* frame_stmt = "frame" NAME "=" "rotate" "(" FRAME "," AXIS "," expr ")" */
bool lg_parse_frame_stmt(parser *p, const lg_token *kw)
{
    (void)kw;
    if (lg_parse_tok_is(p, &p->tok, "N") && !lg_parse_names_find(&p->names, "N", 1))
        return lg_parse_error_at(p, &p->tok,
                                 "'N' is the inertial frame, there already: give this frame "
                                 "another name");
    const name_entry *old =
        lg_parse_names_find(&p->names, lg_parse_tok_text(p, &p->tok), p->tok.len);
    if (p->tok.kind == LG_TK_NAME && old)
        return lg_parse_error_at(p, &p->tok,
                                 "'%.*s' is already declared, as %s at %d:%d: give this frame "
                                 "another name",
                                 (int)p->tok.len, lg_parse_tok_text(p, &p->tok),
                                 lg_parse_kind_article(old->kind), old->line, old->col);
    lg_token name;
    int parent = 0, axis = 0;
    lg_ex angle;
    if (!lg_parse_declared_name(p, "a frame", &name)) return false;
    if (!lg_parse_expect(p, LG_TK_EQUALS, "after the frame's name") ||
        !rotation(p, &parent, &axis, &angle)) {
        lg_parse_refuse_name(p, &name, NAME_FRAME);
        return false;
    }
    lg_model *m = p->m;
    lg_frame f;
    if (!lg_frame_rotate(p->ar, parent == LG_FRAME_N ? NULL : &m->frames[parent], axis, angle,
                         (size_t)m->ncoords, p->qs, p->vs, &f))
        return lg_parse_built(p, LG_EX_NONE, &name);
    if (!lg_elab_grow_one((void **)&m->frames, &p->capframes, m->nframes, sizeof *m->frames))
        return lg_parse_out_of_memory(p);
    f.name = lg_parse_copy_token(p, &name, "");
    if (!f.name) return false;
    f.parent = parent;
    f.line = name.line;
    f.col = name.col;
    m->frames[m->nframes] = f;
    return lg_parse_add_name(p, &name, NAME_FRAME, m->nframes++, LG_EX_NONE);
}
