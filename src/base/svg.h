/* svg.h - small self-made SVG plots: a grid of panels, each with a title,
 * a frame, a zero line and one or more curves y(x).  Used for the mode
 * shapes of beams (`lagrange modes --plot`).
 *
 * The document is plain SVG 1.1 text (no scripts, no external resources);
 * each panel is one <g class="panel"> element, so a test can count them.
 * Curves are scaled to their panel: x over [xmin, xmax] of the layout, y
 * symmetric about 0 by the largest |y| of the panel's curves.
 *
 * Prefix: lg_svg_.
 */
#ifndef LG_SVG_H
#define LG_SVG_H

#include "base/strbuf.h"

typedef struct lg_svg_curve {
    const char *label;          /* for the legend (may be NULL) */
    int n;
    const double *x, *y;        /* n points each; non-finite y are skipped */
} lg_svg_curve;

typedef struct lg_svg_panel {
    const char *title;          /* e.g. "mode 2: 198.8 Hz" */
    int ncurves;
    const lg_svg_curve *curves;
} lg_svg_panel;

typedef struct lg_svg_layout {
    const char *title;          /* the document's heading (may be NULL) */
    const char *xlabel;         /* under each panel (may be NULL) */
    int columns;                /* panels per row, >= 1 */
    double panel_width, panel_height;   /* in px */
    double xmin, xmax;          /* the x range of every panel, xmax > xmin */
} lg_svg_layout;

lg_svg_layout lg_svg_default_layout(void);

/* Appends the whole SVG document to out.  Returns 0, or -1 when the buffer
 * failed (see lg_strbuf_status) or the layout is unusable. */
int lg_svg_panels(lg_strbuf *out, const lg_svg_layout *layout, int npanels,
                  const lg_svg_panel *panels);
#endif
