/* api_plot.c - a page of scatter panels through the public API (lagrange.h),
 * on base/svg.h: what `lagrange sweep --plot` draws (a result against each
 * varied parameter), for any caller with points to show.
 */
#include "api/api.h"
#include "base/svg.h"

#include <math.h>

enum { PANEL_W = 420, PANEL_H = 260, LEFT = 70, TOP = 50, GAP = 80, COLUMNS = 2 };

/* The range of the finite values, or [0, 1] when there are none. */
static lg_svg_axis finite_axis(int n, const double *v)
{
    double lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i < n; i++)
        if (isfinite(v[i])) {
            lo = fmin(lo, v[i]);
            hi = fmax(hi, v[i]);
        }
    return lo <= hi ? lg_svg_nice_axis(lo, hi) : lg_svg_nice_axis(0, 1);
}

static void panel(lg_strbuf *b, const lg_points_panel *p, double x0, double y0)
{
    lg_svg_plot plot = {
        x0, y0, PANEL_W, PANEL_H, finite_axis(p->n, p->x), finite_axis(p->n, p->y)};
    lg_svg_axes(b, &plot, p->title, p->xlabel, p->ylabel);
    for (int i = 0; i < p->n; i++)
        if (isfinite(p->x[i]) && isfinite(p->y[i]))
            lg_svg_mark(b, &plot, p->x[i], p->y[i], "point");
    lg_svg_panel_end(b);
}

lg_status lg_write_points_svg(const char *title, int npanels, const lg_points_panel *panels,
                              FILE *out, char **err)
{
    if (npanels < 1) return lg_api_fail(err, LG_ERR_USAGE, "error: no panel to draw");
    int rows = (npanels + COLUMNS - 1) / COLUMNS;
    int cols = npanels < COLUMNS ? npanels : COLUMNS;
    lg_strbuf b;
    lg_strbuf_init(&b);
    lg_svg_begin(&b, LEFT + cols * (PANEL_W + GAP), TOP + rows * (PANEL_H + GAP));
    if (title)
        lg_svg_text(&b, LEFT, 24, (lg_svg_font){16, "start", NULL, "heading", 0}, title);
    for (int k = 0; k < npanels; k++)
        panel(&b, &panels[k], LEFT + (k % COLUMNS) * (PANEL_W + GAP),
              TOP + (k / COLUMNS) * (PANEL_H + GAP));
    lg_svg_end(&b);
    return lg_api_flush(&b, out, err);
}
