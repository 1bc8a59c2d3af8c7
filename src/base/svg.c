/* svg.c - panels of curves as an SVG document (see svg.h). */
#include "base/svg.h"

#include <math.h>
#include <string.h>

#define MARGIN 16.0             /* around the whole grid */
#define HEADER 34.0             /* the document's title line */
#define TITLE 18.0              /* a panel's title line */
#define FOOTER 16.0             /* a panel's x label */
#define GAP 14.0                /* between panels */
#define PAD 8.0                 /* inside a panel's frame */

static const char *const colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                                     "#8c564b"};
#define NCOLORS (sizeof colors / sizeof colors[0])

lg_svg_layout lg_svg_default_layout(void)
{
    lg_svg_layout l = {NULL, NULL, 3, 320.0, 150.0, 0.0, 1.0};
    return l;
}

/* Text content with &, <, >, " escaped. */
static void put_text(lg_strbuf *b, const char *s)
{
    for (; s && *s; s++) {
        switch (*s) {
        case '&': lg_strbuf_puts(b, "&amp;"); break;
        case '<': lg_strbuf_puts(b, "&lt;"); break;
        case '>': lg_strbuf_puts(b, "&gt;"); break;
        case '"': lg_strbuf_puts(b, "&quot;"); break;
        default: lg_strbuf_append(b, s, 1); break;
        }
    }
}

static double panel_scale(const lg_svg_panel *p)
{
    double big = 0;
    for (int c = 0; c < p->ncurves; c++)
        for (int i = 0; i < p->curves[c].n; i++)
            if (isfinite(p->curves[c].y[i])) big = fmax(big, fabs(p->curves[c].y[i]));
    return big;
}

static void curve(lg_strbuf *b, const lg_svg_layout *l, const lg_svg_curve *c, const char *color,
                  double w, double h, double big)
{
    lg_strbuf_printf(b, "    <polyline class=\"curve\" fill=\"none\" stroke=\"%s\" "
                        "stroke-width=\"1.8\" points=\"", color);
    for (int i = 0, first = 1; i < c->n; i++) {
        if (!isfinite(c->y[i]) || !isfinite(c->x[i])) continue;
        double px = PAD + (w - 2 * PAD) * (c->x[i] - l->xmin) / (l->xmax - l->xmin);
        double py = h / 2 - (big > 0 ? c->y[i] / big : 0) * (h / 2 - PAD);
        lg_strbuf_printf(b, "%s%.2f,%.2f", first ? "" : " ", px, py);
        first = 0;
    }
    lg_strbuf_puts(b, "\"/>\n");
}

static void legend(lg_strbuf *b, const lg_svg_panel *p, double w)
{
    for (int c = 0; c < p->ncurves; c++) {
        if (!p->curves[c].label) continue;
        lg_strbuf_printf(b, "    <text class=\"legend\" x=\"%.2f\" y=\"%.2f\" font-size=\"10\" "
                            "text-anchor=\"end\" fill=\"%s\">", w - PAD, PAD + 10.0 + 11.0 * c,
                         colors[(size_t)c % NCOLORS]);
        put_text(b, p->curves[c].label);
        lg_strbuf_puts(b, "</text>\n");
    }
}

static void panel(lg_strbuf *b, const lg_svg_layout *l, const lg_svg_panel *p, double x0,
                  double y0)
{
    double w = l->panel_width, h = l->panel_height, big = panel_scale(p);
    lg_strbuf_printf(b, "  <g class=\"panel\" transform=\"translate(%.2f,%.2f)\">\n", x0, y0);
    lg_strbuf_printf(b, "    <text class=\"title\" x=\"%.2f\" y=\"-5\" font-size=\"13\" "
                        "text-anchor=\"middle\">", w / 2);
    put_text(b, p->title);
    lg_strbuf_puts(b, "</text>\n");
    lg_strbuf_printf(b, "    <rect class=\"frame\" x=\"0\" y=\"0\" width=\"%.2f\" height=\"%.2f\" "
                        "fill=\"#fbfbfb\" stroke=\"#999\"/>\n", w, h);
    lg_strbuf_printf(b, "    <line class=\"axis\" x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" "
                        "stroke=\"#bbb\" stroke-dasharray=\"4 3\"/>\n", PAD, h / 2, w - PAD, h / 2);
    for (int c = 0; c < p->ncurves; c++)
        curve(b, l, &p->curves[c], colors[(size_t)c % NCOLORS], w, h, big);
    if (p->ncurves > 1) legend(b, p, w);
    if (l->xlabel) {
        lg_strbuf_printf(b, "    <text class=\"xlabel\" x=\"%.2f\" y=\"%.2f\" font-size=\"10\" "
                            "text-anchor=\"middle\" fill=\"#555\">", w / 2, h + 12);
        put_text(b, l->xlabel);
        lg_strbuf_puts(b, "</text>\n");
    }
    lg_strbuf_puts(b, "  </g>\n");
}

int lg_svg_panels(lg_strbuf *out, const lg_svg_layout *l, int npanels, const lg_svg_panel *panels)
{
    if (!l || l->columns < 1 || !(l->xmax > l->xmin) || !(l->panel_width > 2 * PAD) ||
        !(l->panel_height > 2 * PAD) || npanels < 0)
        return -1;
    int cols = npanels < l->columns ? (npanels > 0 ? npanels : 1) : l->columns;
    int rows = (npanels + cols - 1) / cols;
    double cell_w = l->panel_width + GAP, cell_h = TITLE + l->panel_height + FOOTER + GAP;
    double width = 2 * MARGIN + cols * cell_w - GAP;
    double height = 2 * MARGIN + HEADER + rows * cell_h - GAP;
    lg_strbuf_printf(out, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                          "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" "
                          "width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\" "
                          "font-family=\"sans-serif\">\n", width, height, width, height);
    lg_strbuf_printf(out, "  <rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n");
    if (l->title) {
        lg_strbuf_printf(out, "  <text class=\"heading\" x=\"%.2f\" y=\"%.2f\" font-size=\"16\">",
                         MARGIN, MARGIN + 16);
        put_text(out, l->title);
        lg_strbuf_puts(out, "</text>\n");
    }
    for (int i = 0; i < npanels; i++) {
        double x0 = MARGIN + (i % cols) * cell_w;
        double y0 = MARGIN + HEADER + (i / cols) * cell_h + TITLE;
        panel(out, l, &panels[i], x0, y0);
    }
    lg_strbuf_puts(out, "</svg>\n");
    return lg_strbuf_status(out) == LG_STRBUF_OK ? 0 : -1;
}
