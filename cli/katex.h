/* katex.h - KaTeX for `lagrange report`, from Debian's libjs-katex and
 * fonts-katex: the script as it is, and the style sheet with every font it
 * names inlined as a data: URL (only the woff2 files: every browser that
 * runs KaTeX reads them), so the page needs no file beside itself.
 *
 * Prefix cli_katex_.  The files are looked for in $LAGRANGE_KATEX_DIR, else
 * /usr/share/javascript/katex (katex.min.js, katex.min.css, fonts/).  A file
 * missing is reported (report.h) with the packages that provide it.
 */
#ifndef LG_CLI_KATEX_H
#define LG_CLI_KATEX_H

typedef struct cli_katex {
    char *js;  /* katex.min.js */
    char *css; /* katex.min.css, fonts inlined */
} cli_katex;

/* 0, or the exit code of a failure it has reported (LG_ERR_IO). */
int cli_katex_load(cli_katex *k);
void cli_katex_free(cli_katex *k);
#endif
