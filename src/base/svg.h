/* svg.h - the library's one SVG plotter: small self-made plots of curves
 * y(x), as plain SVG 1.1 text (no scripts, no external resources).
 *
 * Two levels:
 *   - pieces to build any plot from: the document (lg_svg_begin/_end),
 *     text with its characters escaped, a plot frame with round ticks,
 *     grid lines, tick labels and axis titles (lg_svg_axes), curves that
 *     break where a point is missing (lg_svg_polyline), point marks and a
 *     legend.  The V-g/V-f diagrams of `lagrange flutter --plot` are made
 *     of these.
 *   - lg_svg_panels: a grid of small panels, each with a title, a frame, a
 *     zero line and one or more curves scaled to it (x over the layout's
 *     range, y symmetric about 0 by the panel's largest |y|): the mode
 *     shapes of beams (`lagrange modes --plot`).
 *
 * Every panel is one <g class="panel"> element and every curve a
 * <polyline class="curve">, so a test can count them.  Curve colors come
 * from one palette (lg_svg_color), the same in every plot.
 *
 * Errors are the buffer's (base/strbuf.h): the writers append and leave
 * failures in its sticky status; lg_svg_end and lg_svg_panels return 0 or
 * -1 from it.  Nothing here allocates beyond the buffer or owns anything.
 *
 * Prefix: lg_svg_.
 */
#ifndef LG_SVG_H
#define LG_SVG_H

#include "base/strbuf.h"

/* ---- the document and text -------------------------------------------------- */
/* The XML declaration, the <svg> root (width x height px) and a white
 * background. */
void lg_svg_begin(lg_strbuf *b, double width, double height);
/* Closes the root.  0, or -1 when the buffer has failed. */
int lg_svg_end(lg_strbuf *b);
/* Curve color i of the palette (any i >= 0; it repeats). */
const char *lg_svg_color(int i);

typedef struct lg_svg_font {
    int size;           /* px */
    const char *anchor; /* "start", "middle", "end"; NULL: start */
    const char *fill;   /* NULL: black */
    const char *cls;    /* a class attribute, NULL: none */
    double rotate;      /* degrees about (x, y); 0: none */
} lg_svg_font;

/* A <text> element at (x, y); &, <, > and " in `text` are escaped. */
void lg_svg_text(lg_strbuf *b, double x, double y, lg_svg_font font, const char *text);

/* ---- plots with axes ------------------------------------------------------- */
typedef struct lg_svg_axis {
    double lo, hi, step; /* ticks at lo, lo + step, ..., hi */
} lg_svg_axis;

/* [lo, hi] widened to round ticks (1, 2 or 5 times a power of ten, about
 * six of them); an empty range is widened around its value. */
lg_svg_axis lg_svg_nice_axis(double lo, double hi);

typedef struct lg_svg_plot {
    double x0, y0, w, h; /* the frame, in px */
    lg_svg_axis x, y;    /* the ranges it shows */
} lg_svg_plot;

double lg_svg_px(const lg_svg_plot *p, double x); /* data -> px */
double lg_svg_py(const lg_svg_plot *p, double y);

/* Opens <g class="panel"> and draws the frame, the grid lines and tick
 * labels of both axes (the line y = 0 darker), the title above the frame,
 * the x label below and the y label rotated on the left.  Curves and marks
 * drawn next belong to the panel until lg_svg_panel_end. */
void lg_svg_axes(lg_strbuf *b, const lg_svg_plot *p, const char *title, const char *xlabel,
                 const char *ylabel);
void lg_svg_panel_end(lg_strbuf *b);

/* A curve through (x[i], y[i]), i < n, in `color`.  A point that is not
 * finite or lies outside the plot's ranges breaks the curve: what is on
 * either side becomes its own polyline, so a gap is never bridged. */
void lg_svg_polyline(lg_strbuf *b, const lg_svg_plot *p, int n, const double *x,
                     const double *y, const char *color);
/* A small open circle at (x, y), with a class for tests (e.g. "flutter");
 * nothing when the point is outside the ranges. */
void lg_svg_mark(lg_strbuf *b, const lg_svg_plot *p, double x, double y, const char *cls);
/* One entry per label from (x, y) down, 16 px apart: a short line in
 * lg_svg_color(i) and the label beside it. */
void lg_svg_legend(lg_strbuf *b, double x, double y, int n, const char *const *labels);

/* ---- a grid of panels -------------------------------------------------------- */
typedef struct lg_svg_curve {
    const char *label; /* for the legend (may be NULL) */
    int n;
    const double *x, *y; /* n points each; a non-finite y breaks the curve */
} lg_svg_curve;

typedef struct lg_svg_panel {
    const char *title; /* e.g. "mode 2: 198.8 Hz" */
    int ncurves;
    const lg_svg_curve *curves;
} lg_svg_panel;

typedef struct lg_svg_layout {
    const char *title;                /* the document's heading (may be NULL) */
    const char *xlabel;               /* under each panel (may be NULL) */
    int columns;                      /* panels per row, >= 1 */
    double panel_width, panel_height; /* in px */
    double xmin, xmax;                /* the x range of every panel, xmax > xmin */
} lg_svg_layout;

lg_svg_layout lg_svg_default_layout(void);

/* Appends the whole SVG document to out.  Returns 0, or -1 when the buffer
 * failed (see lg_strbuf_status) or the layout is unusable. */
int lg_svg_panels(lg_strbuf *out, const lg_svg_layout *layout, int npanels,
                  const lg_svg_panel *panels);
#endif
