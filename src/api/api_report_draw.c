/* api_report_draw.c - the report's figures (see api_report.h): the time
 * response as curves, the mechanism displaced in each mode and moving
 * through the time response, all drawn by base/svg.h from numbers the
 * public API gives (lg_points_eval, lg_modes_*, lg_modes_write_beam_svg).
 *
 * A mechanism is drawn in a square plot of equal scales: the points
 * themselves in 2-D, a cabinet projection in 3-D (x to the right, z up, y
 * receding at 45 degrees, halved), joined in their order of declaration.
 */
#include "api/api_report.h"
#include "base/alloc.h"
#include "base/svg.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MODE_FRAMES   40   /* frames of one back-and-forth of a mode */
#define MAX_MODE_DRAW 12   /* mode shapes drawn (the table lists all) */
#define MODE_SWING    0.15 /* a mode's largest displacement, of the drawing's size */

void lg_api_report_inline_svg(lg_strbuf *b, const char *svg)
{
    if (strncmp(svg, "<?xml", 5) == 0) {
        const char *end = strstr(svg, "?>");
        if (end) svg = end + 2 + (end[2] == '\n');
    }
    lg_strbuf_puts(b, svg);
}

/* ---- the mechanism's view ------------------------------------------------------- */

static void project(int dim, const double *p, double *sx, double *sy)
{
    if (dim == 2) {
        *sx = p[0];
        *sy = p[1];
    } else { /* cabinet projection: y recedes at 45 degrees, halved */
        *sx = p[0] + 0.3536 * p[1];
        *sy = p[2] + 0.3536 * p[1];
    }
}

/* An axis from lo, n steps of `step`. */
static lg_svg_axis axis_from(double centre, double span, double step)
{
    lg_svg_axis a;
    a.step = step;
    a.lo = floor((centre - span / 2) / step) * step;
    a.hi = a.lo + ceil(span / step + 1) * step;
    return a;
}

/* A square frame at (x0, y0) of `size` px around every projected position
 * of the `count` point sets in xyz, with one scale on both axes. */
static lg_svg_plot mech_plot(int dim, int count, int npts, const double *xyz, double x0,
                             double y0, double size)
{
    double lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
    for (int i = 0; i < count * npts; i++) {
        double s[2];
        project(dim, xyz + 3 * (size_t)i, &s[0], &s[1]);
        for (int c = 0; c < 2; c++) {
            lo[c] = fmin(lo[c], s[c]);
            hi[c] = fmax(hi[c], s[c]);
        }
    }
    double span = fmax(hi[0] - lo[0], hi[1] - lo[1]);
    if (!(span > 0) || !isfinite(span)) span = fabs(lo[0]) + fabs(lo[1]) > 0 ? 1e-3 : 1;
    span *= 1.15;
    if (!isfinite(lo[0])) lo[0] = hi[0] = lo[1] = hi[1] = 0;
    double step = lg_svg_nice_axis(0, span).step;
    lg_svg_plot p = {x0,
                     y0,
                     size,
                     size,
                     axis_from((lo[0] + hi[0]) / 2, span, step),
                     axis_from((lo[1] + hi[1]) / 2, span, step)};
    double L = fmax(p.x.hi - p.x.lo, p.y.hi - p.y.lo); /* the same length: one scale */
    p.x.hi = p.x.lo + L;
    p.y.hi = p.y.lo + L;
    return p;
}

/* The points of one set as "x,y x,y ..." in px. */
static void px_list(lg_strbuf *b, const lg_svg_plot *p, int dim, int npts, const double *xyz,
                    const char *sep_pt, const char *sep_xy)
{
    for (int k = 0; k < npts; k++) {
        double sx, sy;
        project(dim, xyz + 3 * k, &sx, &sy);
        lg_strbuf_printf(b, "%s%.1f%s%.1f", k ? sep_pt : "", lg_svg_px(p, sx), sep_xy,
                         lg_svg_py(p, sy));
    }
}

/* The equilibrium as a grey dashed line under a mode's motion. */
static void mech_ghost(lg_strbuf *b, const lg_svg_plot *p, int dim, int npts,
                       const double *xyz)
{
    lg_strbuf_puts(b, "  <polyline class=\"lg-ghost\" fill=\"none\" stroke=\"#aaa\" "
                      "stroke-dasharray=\"4 3\" stroke-width=\"1.5\" points=\"");
    px_list(b, p, dim, npts, xyz, " ", ",");
    lg_strbuf_puts(b, "\"/>\n");
}

/* The moving drawing at its first frame (see api_report.h). */
static void mech_group(lg_strbuf *b, const lg_system *s, const char *id, const lg_svg_plot *p,
                       const double *xyz)
{
    int dim = lg_system_dimension(s), npts = lg_system_npoints(s);
    lg_strbuf_printf(b,
                     "  <g class=\"lg-mech\" id=\"%s\">\n   <polyline class=\"lg-link\" "
                     "fill=\"none\" stroke=\"#444\" stroke-width=\"2.5\" points=\"",
                     id);
    px_list(b, p, dim, npts, xyz, " ", ",");
    lg_strbuf_puts(b, "\"/>\n");
    for (int k = 0; k < npts; k++) {
        double sx, sy;
        project(dim, xyz + 3 * k, &sx, &sy);
        lg_strbuf_printf(b,
                         "   <circle class=\"lg-pt\" r=\"5\" cx=\"%.1f\" cy=\"%.1f\" "
                         "fill=\"%s\"><title>",
                         lg_svg_px(p, sx), lg_svg_py(p, sy), lg_svg_color(k));
        lg_strbuf_puts_xml(b, lg_system_point_name(s, k));
        lg_strbuf_puts(b, "</title></circle>\n");
    }
    lg_strbuf_puts(b, "  </g>\n");
}

/* The frames of a moving drawing, as api_report.h says. */
static void mech_frames(lg_strbuf *b, const lg_system *s, const char *id, const lg_svg_plot *p,
                        int nframes, const double *xyz, const double *times)
{
    int dim = lg_system_dimension(s), npts = lg_system_npoints(s);
    lg_strbuf_printf(b,
                     "<script type=\"application/json\" class=\"lg-frames\" "
                     "data-target=\"%s\">{",
                     id);
    if (times) {
        lg_strbuf_puts(b, "\"t\":[");
        for (int i = 0; i < nframes; i++)
            lg_strbuf_printf(b, "%s%.6g", i ? "," : "", times[i]);
        lg_strbuf_puts(b, "],");
    }
    lg_strbuf_puts(b, "\"frames\":[");
    for (int i = 0; i < nframes; i++) {
        lg_strbuf_puts(b, i ? ",[" : "[");
        px_list(b, p, dim, npts, xyz + 3 * (size_t)npts * (size_t)i, ",", ",");
        lg_strbuf_puts(b, "]");
    }
    lg_strbuf_puts(b, "]}</script>\n");
}

static const char *dim_xlabel(int dim) { return dim == 2 ? "x [m]" : "x, y receding [m]"; }
static const char *dim_ylabel(int dim) { return dim == 2 ? "y [m]" : "z [m]"; }

/* ---- the modes ------------------------------------------------------------------ */

static void mode_title(const lg_modes *md, int i, char *buf, size_t n)
{
    double w = lg_modes_omega(md, i);
    if (w < 0) snprintf(buf, n, "mode %d: unstable", i + 1);
    else if (w == 0) snprintf(buf, n, "mode %d: 0 Hz (rigid)", i + 1);
    else snprintf(buf, n, "mode %d: %.4g Hz", i + 1, w / (2 * 3.14159265358979323846));
}

/* The largest distance any point moves between two point sets. */
static double max_move(int npts, const double *a, const double *b)
{
    double d = 0;
    for (int k = 0; k < npts; k++)
        d = fmax(d, hypot(hypot(a[3 * k] - b[3 * k], a[3 * k + 1] - b[3 * k + 1]),
                          a[3 * k + 2] - b[3 * k + 2]));
    return d;
}

static double max_extent(int npts, const double *a)
{
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (int k = 0; k < npts; k++)
        for (int c = 0; c < 3; c++) {
            lo[c] = fmin(lo[c], a[3 * k + c]);
            hi[c] = fmax(hi[c], a[3 * k + c]);
        }
    double e = fmax(fmax(hi[0] - lo[0], hi[1] - lo[1]), hi[2] - lo[2]);
    return e > 0 ? e : 1;
}

/* The points at q0 + amp sin(2 pi f / MODE_FRAMES) phi for every frame f,
 * amp making the largest displacement MODE_SWING of the mechanism's size. */
static lg_status mode_frames(lg_points *pts, int n, int npts, const double *q0,
                             const double *phi, double *xyz, double *q, char **err)
{
    lg_state st = {q, NULL, 0};
    memcpy(q, q0, (size_t)n * sizeof *q);
    lg_status rc = lg_points_eval(pts, st, xyz, err); /* the equilibrium, for the size */
    double pmax = 0;
    for (int j = 0; j < n; j++) pmax = fmax(pmax, fabs(phi[j]));
    double h = pmax > 0 ? 1e-4 / pmax : 0, *probe = xyz + 3 * (size_t)npts;
    for (int j = 0; j < n; j++) q[j] = q0[j] + h * phi[j];
    if (rc == LG_OK) rc = lg_points_eval(pts, st, probe, err);
    if (rc != LG_OK) return rc;
    double d = max_move(npts, xyz, probe);
    double amp = d > 0 ? h * MODE_SWING * max_extent(npts, xyz) / d : 0;
    for (int f = 0; f < MODE_FRAMES && rc == LG_OK; f++) {
        double a = amp * sin(2 * 3.14159265358979323846 * f / MODE_FRAMES);
        for (int j = 0; j < n; j++) q[j] = q0[j] + a * phi[j];
        rc = lg_points_eval(pts, st, xyz + 3 * (size_t)npts * (size_t)(f + 1), err);
    }
    return rc;
}

static void write_failure(lg_strbuf *b, const char *what, const char *msg)
{
    lg_strbuf_printf(b, "<p class=\"lg-failed\">%s: ", what);
    lg_strbuf_puts_xml(b, msg ? msg : "failed");
    lg_strbuf_puts(b, "</p>\n");
}

/* One square panel per mode (up to MAX_MODE_DRAW), 3 to a row. */
static void mechanism_modes(lg_system *s, const lg_modes *md, const char *title, lg_strbuf *b)
{
    int n = lg_system_ncoords(s), npts = lg_system_npoints(s), dim = lg_system_dimension(s);
    int nm = lg_modes_nmodes(md) < MAX_MODE_DRAW ? lg_modes_nmodes(md) : MAX_MODE_DRAW;
    const double size = 220, cell = 300;
    char *err = NULL;
    lg_points *pts = NULL;
    double *xyz = lg_malloc(3 * (size_t)npts * (MODE_FRAMES + 1) * sizeof *xyz);
    double *q = lg_malloc((size_t)n * sizeof *q);
    lg_status rc = xyz && q ? lg_points_new(s, &pts, &err) : LG_ERR_NOMEM;
    lg_strbuf svg, frames;
    lg_strbuf_init(&svg);
    lg_strbuf_init(&frames);
    int rows = (nm + 2) / 3;
    lg_svg_begin(&svg, 3 * cell, 40 + rows * cell);
    const lg_svg_font head = {15, "start", NULL, NULL, 0};
    lg_svg_text(&svg, 10, 22, head, title);
    for (int i = 0; i < nm && rc == LG_OK; i++) {
        rc = mode_frames(pts, n, npts, lg_modes_equilibrium(md), lg_modes_shape(md, i), xyz, q,
                         &err);
        if (rc != LG_OK) break;
        lg_svg_plot p = mech_plot(dim, MODE_FRAMES + 1, npts, xyz, 60 + (i % 3) * cell,
                                  70 + (i / 3) * cell, size);
        char t[64], id[32];
        mode_title(md, i, t, sizeof t);
        snprintf(id, sizeof id, "lg-mode-%d", i + 1);
        lg_svg_axes(&svg, &p, t, dim_xlabel(dim), dim_ylabel(dim));
        mech_ghost(&svg, &p, dim, npts, xyz);
        mech_group(&svg, s, id, &p, xyz + 3 * (size_t)npts);
        lg_svg_panel_end(&svg);
        mech_frames(&frames, s, id, &p, MODE_FRAMES, xyz + 3 * (size_t)npts, NULL);
    }
    lg_svg_end(&svg);
    if (rc == LG_OK) {
        lg_strbuf_puts(b, "<figure class=\"lg-fig\" id=\"lg-fig-modes\">\n");
        lg_api_report_inline_svg(b, lg_strbuf_cstr(&svg));
        lg_strbuf_append(b, lg_strbuf_cstr(&frames), frames.len);
        lg_strbuf_puts(b, "<figcaption>The mechanism displaced back and forth in each mode "
                          "(dashed: the equilibrium).</figcaption>\n</figure>\n");
    } else write_failure(b, "the mode shapes could not be drawn", err);
    lg_string_free(err);
    lg_strbuf_free(&svg);
    lg_strbuf_free(&frames);
    lg_points_free(pts);
    lg_free(xyz);
    lg_free(q);
}

/* A captured writer's output (tmpfile, rewound) appended to b. */
static void append_file(lg_strbuf *b, FILE *f)
{
    char chunk[8192];
    size_t got;
    rewind(f);
    while ((got = fread(chunk, 1, sizeof chunk, f)) > 0) lg_strbuf_append(b, chunk, got);
}

static void beam_modes(const lg_modes *md, const char *title, lg_strbuf *b)
{
    FILE *f = tmpfile();
    char *err = NULL;
    lg_status rc = f ? lg_modes_write_beam_svg(md, 101, title, f, &err) : LG_ERR_IO;
    if (rc == LG_OK) {
        lg_strbuf svg;
        lg_strbuf_init(&svg);
        append_file(&svg, f);
        lg_strbuf_puts(b, "<figure class=\"lg-fig\" id=\"lg-fig-beams\">\n");
        lg_api_report_inline_svg(b, lg_strbuf_cstr(&svg));
        lg_strbuf_puts(b, "<figcaption>The beams' deflection w(x) in each mode."
                          "</figcaption>\n</figure>\n");
        lg_strbuf_free(&svg);
    } else write_failure(b, "the beams' mode shapes could not be drawn", err);
    lg_string_free(err);
    if (f) fclose(f);
}

/* Neither beams nor points: each shape's entries against the coordinate's
 * number, a panel per mode. */
static void coordinate_modes(const lg_system *s, const lg_modes *md, const char *title,
                             lg_strbuf *b)
{
    int n = lg_system_ncoords(s);
    int nm = lg_modes_nmodes(md) < MAX_MODE_DRAW ? lg_modes_nmodes(md) : MAX_MODE_DRAW;
    double *x = lg_malloc((size_t)(n + 1) * sizeof *x);
    lg_svg_panel *panels = lg_calloc((size_t)(nm ? nm : 1), sizeof *panels);
    lg_svg_curve *curves = lg_calloc((size_t)(nm ? nm : 1), sizeof *curves);
    char(*titles)[64] = lg_calloc((size_t)(nm ? nm : 1), sizeof *titles);
    if (x && panels && curves && titles) {
        for (int j = 0; j < n; j++) x[j] = j + 1;
        for (int i = 0; i < nm; i++) {
            mode_title(md, i, titles[i], sizeof titles[i]);
            curves[i] = (lg_svg_curve){"shape", n, x, lg_modes_shape(md, i)};
            panels[i] = (lg_svg_panel){titles[i], 1, curves + i};
        }
        lg_svg_layout lay = lg_svg_default_layout();
        lay.title = title;
        lay.xlabel = "coordinate number";
        lay.xmin = n > 1 ? 1 : 0.5;
        lay.xmax = n > 1 ? n : 1.5;
        lg_strbuf svg;
        lg_strbuf_init(&svg);
        lg_svg_panels(&svg, &lay, nm, panels);
        lg_strbuf_puts(b, "<figure class=\"lg-fig\" id=\"lg-fig-shapes\">\n");
        lg_api_report_inline_svg(b, lg_strbuf_cstr(&svg));
        lg_strbuf_puts(b, "<figcaption>Each mode's shape, entry by coordinate."
                          "</figcaption>\n</figure>\n");
        lg_strbuf_free(&svg);
    } else write_failure(b, "the mode shapes could not be drawn", "out of memory");
    lg_free(x);
    lg_free(panels);
    lg_free(curves);
    lg_free(titles);
}

void lg_api_report_mode_figures(lg_system *s, const lg_modes *md, const char *title,
                                lg_strbuf *b)
{
    if (lg_modes_nmodes(md) == 0) return;
    if (lg_system_nbeams(s) > 0) beam_modes(md, title, b);
    if (lg_system_npoints(s) > 0) mechanism_modes(s, md, title, b);
    if (lg_system_nbeams(s) == 0 && lg_system_npoints(s) == 0)
        coordinate_modes(s, md, title, b);
}

/* ---- the time response ---------------------------------------------------------- */

/* The range of column c of `count` rows of `stride` values. */
static lg_svg_axis column_axis(int count, int stride, int c0, int ncols, const double *v)
{
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int i = 0; i < count; i++)
        for (int c = c0; c < c0 + ncols; c++) {
            double y = v[(size_t)i * (size_t)stride + (size_t)c];
            if (isfinite(y)) {
                lo = fmin(lo, y);
                hi = fmax(hi, y);
            }
        }
    if (!(lo <= hi)) lo = hi = 0;
    return lg_svg_nice_axis(lo, hi);
}

/* One panel of curves: `ncols` columns of the rows of `stride` values. */
static void time_panel(lg_strbuf *b, const lg_api_run *r, double top, const char *title,
                       int stride, int ncols, const double *v, const char *const *labels,
                       double *ybuf)
{
    lg_svg_plot p = {80,
                     top,
                     560,
                     200,
                     lg_svg_nice_axis(r->t[0], r->t[r->nrows - 1]),
                     column_axis(r->nrows, stride, 0, ncols, v)};
    p.x.lo = r->t[0]; /* the run's own span, not widened */
    lg_svg_axes(b, &p, title, "t [s]", NULL);
    for (int c = 0; c < ncols; c++) {
        for (int i = 0; i < r->nrows; i++) ybuf[i] = v[(size_t)i * (size_t)stride + (size_t)c];
        lg_svg_polyline(b, &p, r->nrows, r->t, ybuf, lg_svg_color(c));
    }
    lg_svg_legend(b, p.x0 + p.w + 20, top + 10, ncols < 12 ? ncols : 12, labels);
    lg_svg_panel_end(b);
}

void lg_api_report_time_figure(const lg_system *s, const lg_api_run *r, const char *title,
                               lg_strbuf *b)
{
    if (r->nrows < 2) return;
    int n = r->n, np = 2 + (r->nout > 0);
    double *ybuf = lg_malloc((size_t)r->nrows * sizeof *ybuf), *tv = NULL;
    const char **labels = lg_malloc((size_t)(n + r->nout + 3) * sizeof *labels);
    tv = lg_malloc(3 * (size_t)r->nrows * sizeof *tv);
    if (!ybuf || !labels || !tv) {
        write_failure(b, "the time response could not be drawn", "out of memory");
    } else {
        for (int i = 0; i < r->nrows; i++) { /* T, V, T + V */
            tv[3 * i] = r->energy[2 * i];
            tv[3 * i + 1] = r->energy[2 * i + 1];
            tv[3 * i + 2] = r->energy[2 * i] + r->energy[2 * i + 1];
        }
        lg_strbuf svg;
        lg_strbuf_init(&svg);
        lg_svg_begin(&svg, 780, 50 + np * 260);
        const lg_svg_font head = {15, "start", NULL, NULL, 0};
        char h[512];
        snprintf(h, sizeof h, "time response of %s", title);
        lg_svg_text(&svg, 10, 22, head, h);
        for (int j = 0; j < n; j++) labels[j] = lg_system_coord_name(s, j);
        time_panel(&svg, r, 60, "coordinates", n, n, r->q, labels, ybuf);
        const char *el[] = {"T", "V", "T + V"};
        time_panel(&svg, r, 320, "energies [J]", 3, 3, tv, el, ybuf);
        for (int k = 0; k < r->nout; k++) labels[k] = lg_system_output_name(s, k);
        if (r->nout > 0)
            time_panel(&svg, r, 580, "outputs", r->nout, r->nout, r->outputs, labels, ybuf);
        lg_svg_end(&svg);
        lg_strbuf_puts(b, "<figure class=\"lg-fig\" id=\"lg-fig-time\">\n");
        lg_api_report_inline_svg(b, lg_strbuf_cstr(&svg));
        lg_strbuf_puts(b, "<figcaption>The time response from the model's initial values."
                          "</figcaption>\n</figure>\n");
        lg_strbuf_free(&svg);
    }
    lg_free(ybuf);
    lg_free(labels);
    lg_free(tv);
}

/* ---- the animation -------------------------------------------------------------- */

void lg_api_report_animation(const lg_system *s, const lg_api_run *r, lg_strbuf *b)
{
    if (r->nrows < 2 || r->npoints == 0 || !r->xyz) return;
    int dim = lg_system_dimension(s), npts = r->npoints;
    lg_svg_plot p = mech_plot(dim, r->nrows, npts, r->xyz, 70, 20, 460);
    lg_strbuf svg;
    lg_strbuf_init(&svg);
    lg_svg_begin(&svg, 580, 530);
    lg_svg_axes(&svg, &p, NULL, dim_xlabel(dim), dim_ylabel(dim));
    mech_group(&svg, s, "lg-anim", &p, r->xyz);
    lg_svg_panel_end(&svg);
    lg_svg_end(&svg);
    lg_strbuf_puts(b, "<figure class=\"lg-fig\" id=\"lg-fig-anim\">\n");
    lg_api_report_inline_svg(b, lg_strbuf_cstr(&svg));
    mech_frames(b, s, "lg-anim", &p, r->nrows, r->xyz, r->t);
    lg_strbuf_printf(b,
                     "<div class=\"lg-controls\"><button type=\"button\" id=\"lg-play\">"
                     "pause</button> <input type=\"range\" id=\"lg-slider\" min=\"0\" "
                     "max=\"%d\" value=\"0\"> <span id=\"lg-time\">t = 0 s</span></div>\n",
                     r->nrows - 1);
    lg_strbuf_puts(b, "<figcaption>The mechanism through the time response (the points "
                      "joined in their order of declaration).</figcaption>\n</figure>\n");
    lg_strbuf_free(&svg);
}
