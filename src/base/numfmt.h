/* numfmt.h - the one way the library writes a double: the shortest
 * decimal that strtod reads back as exactly the same value.
 *
 * "0.1", "1e-300", "9007199254740994" (integers written out when that is no
 * longer than the exponent form), "1e20" and "1e-5" (exponents without '+'
 * or leading zeros), -0 as "0".  Every form is at once a JSON number, a
 * number of the model language and a C literal (after ".0" where needed).
 * The text and LaTeX printers (sym/print.h) and the JSON writer
 * (base/json.h) all go through it, so a value reads the same everywhere.
 *
 * Prefix: lg_numfmt_.
 */
#ifndef LG_NUMFMT_H
#define LG_NUMFMT_H

#define LG_NUMFMT_CHARS 40 /* "-1.2345678901234567e-308" and room */

/* Writes the shortest form of v into buf.  v must be finite: callers
 * decide what a NaN or infinity becomes (an error, JSON null, ...). */
void lg_numfmt_shortest(double v, char buf[LG_NUMFMT_CHARS]);
#endif
