/* frame.c - reference frames by successive simple rotations (frame.h). */
#include "model/frame.h"
#include "sym/print.h"
#include "sym/vec3.h"

#include <string.h>

bool lg_frame_inertial(lg_arena *a, lg_frame *out)
{
    lg_ex zero = lg_ex_int(a, 0), one = lg_ex_int(a, 1);
    for (int j = 0; j < 3; j++) {
        for (int i = 0; i < 3; i++) out->axes[j][i] = i == j ? one : zero;
        out->w[j] = out->wb[j] = zero;
    }
    out->planar = true;
    return zero != LG_EX_NONE && one != LG_EX_NONE;
}

bool lg_frame_rotate(lg_arena *a, const lg_frame *parent, int axis, lg_ex angle, size_t n,
                     const lg_ex *coords, const lg_ex *vels, lg_frame *out)
{
    lg_frame n_frame;
    if (!parent) {
        if (!lg_frame_inertial(a, &n_frame)) return false;
        parent = &n_frame;
    }
    int b = (axis + 1) % 3, c = (axis + 2) % 3;
    lg_ex cs = lg_ex_fn1(a, LG_FN_COS, angle), sn = lg_ex_fn1(a, LG_FN_SIN, angle);
    lg_ex rate = lg_ex_total_dt(a, angle, n, coords, vels);
    lg_ex one = lg_ex_int(a, 1);
    bool ok = cs != LG_EX_NONE && sn != LG_EX_NONE && rate != LG_EX_NONE;
    memcpy(out->axes[axis], parent->axes[axis], sizeof out->axes[axis]);
    ok = ok && lg_vec3_combine(a, 3, cs, parent->axes[b], sn, parent->axes[c], out->axes[b]);
    ok = ok && lg_vec3_combine(a, 3, lg_ex_neg(a, sn), parent->axes[b], cs, parent->axes[c],
                               out->axes[c]);
    ok = ok && lg_vec3_combine(a, 3, one, parent->w, rate, parent->axes[axis], out->w);
    out->wb[axis] = lg_ex_add(a, parent->wb[axis], rate);
    out->wb[b] =
        lg_ex_add(a, lg_ex_mul(a, cs, parent->wb[b]), lg_ex_mul(a, sn, parent->wb[c]));
    out->wb[c] =
        lg_ex_sub(a, lg_ex_mul(a, cs, parent->wb[c]), lg_ex_mul(a, sn, parent->wb[b]));
    ok =
        ok && out->wb[0] != LG_EX_NONE && out->wb[1] != LG_EX_NONE && out->wb[2] != LG_EX_NONE;
    out->axis = axis;
    out->angle = angle;
    out->planar = parent->planar && axis == 2;
    return ok;
}

const char *lg_frame_axis_name(int axis)
{
    static const char *const names[] = {"x", "y", "z"};
    return axis >= 0 && axis < 3 ? names[axis] : "?";
}

int lg_frame_axis_of(const char *s, size_t n)
{
    if (n != 1) return -1;
    return s[0] == 'x' ? 0 : s[0] == 'y' ? 1 : s[0] == 'z' ? 2 : -1;
}

void lg_frame_write_list(const lg_frame *frames, int nframes, const lg_arena *a, lg_strbuf *b)
{
    if (nframes <= 0) return;
    lg_strbuf_printf(b, "frames (%d):", nframes);
    for (int k = 0; k < nframes; k++) {
        const lg_frame *f = &frames[k];
        lg_strbuf_printf(b, "%s %s = rotate(%s, %s, ", k ? "," : "", f->name,
                         f->parent == LG_FRAME_N ? "N" : frames[f->parent].name,
                         lg_frame_axis_name(f->axis));
        lg_print_text(a, f->angle, b);
        lg_strbuf_puts(b, ")");
    }
    lg_strbuf_puts(b, "\n");
}
