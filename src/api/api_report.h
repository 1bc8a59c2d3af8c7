/* api_report.h - what the HTML report's two files share (not installed):
 * api_report.c writes the page (text, equations, tables, the script);
 * api_report_draw.c its figures (the time response, the mechanism in its
 * modes and in motion) and the text helpers both use, all on base/svg.h
 * and the public API; api_report.c depends on it, never the reverse.
 *
 * Every figure is a <figure class="lg-fig">.  A drawing that moves is a
 * <g class="lg-mech" id=ID> (one <polyline class="lg-link"> through the
 * points in their order of declaration and a <circle class="lg-pt"> per
 * point) followed by <script type="application/json" class="lg-frames"
 * data-target=ID> holding its frames, each the points' pixel positions
 * x0,y0,x1,y1,...: the page's script moves the elements, nothing is
 * computed in the browser. */
#ifndef LG_API_REPORT_H
#define LG_API_REPORT_H

#include "base/strbuf.h"
#include "lagrange.h"

/* The time response as the report keeps it: rows at t[i] of the
 * coordinates (n each), T and V, the outputs (nout each) and the points'
 * positions (3 * npoints each). */
typedef struct lg_api_run {
    int n, nout, npoints;
    int nrows, cap;
    double *t, *q, *energy, *outputs, *xyz;
} lg_api_run;

/* An SVG document (base/svg.h's) inline in the page: its XML declaration
 * dropped. */
void lg_api_report_inline_svg(lg_strbuf *b, const char *svg);

/* The figures of the modes' shapes: the beams' curves, the mechanism
 * displaced back and forth (one panel per mode), or without beams and
 * points the shape's entries per coordinate.  Failures are written in
 * the page. */
void lg_api_report_mode_figures(lg_system *s, const lg_modes *md, const char *title,
                                lg_strbuf *b);
/* The time response: coordinates, energies and outputs against t. */
void lg_api_report_time_figure(const lg_system *s, const lg_api_run *r, const char *title,
                               lg_strbuf *b);
/* The mechanism moving through the run's rows, with play/pause and a
 * time slider (a model with points). */
void lg_api_report_animation(const lg_system *s, const lg_api_run *r, lg_strbuf *b);
#endif
