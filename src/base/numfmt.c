/* numfmt.c - the shortest round-trip form of a double (see numfmt.h). */
#include "base/numfmt.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* "1e+20" -> "1e20", "1e-05" -> "1e-5": what people write, and what every
 * reader of numbers (strtod, JSON, the model lexer) accepts. */
static void tidy_exponent(char *s)
{
    char *e = strchr(s, 'e');
    if (!e) return;
    char *src = e + 1, *dst = e + 1;
    if (*src == '+') src++;
    else if (*src == '-') *dst++ = *src++;
    while (*src == '0' && src[1] != '\0') src++;
    memmove(dst, src, strlen(src) + 1);
}

/* An integral value in exponent form as plain digits, the shortest digits
 * padded with zeros (2^60 -> 1152921504606847000), when that is no longer. */
static void prefer_plain_integer(char buf[LG_NUMFMT_CHARS])
{
    char *e = strchr(buf, 'e');
    if (!e || e[1] == '-') return;
    long x = strtol(e + 1, NULL, 10);
    char plain[LG_NUMFMT_CHARS];
    size_t n = 0, digits = 0;
    for (const char *c = buf; c < e; c++) {
        if (*c == '.') continue;
        if (*c != '-') digits++;
        plain[n++] = *c;
    }
    if (x < 0 || (size_t)x + 1 < digits || (size_t)x + 1 - digits + n >= LG_NUMFMT_CHARS)
        return;
    for (size_t k = digits; k < (size_t)x + 1; k++) plain[n++] = '0';
    plain[n] = '\0';
    if (n <= strlen(buf)) strcpy(buf, plain);
}

/* The fewest significant digits that read back as v.  A normal double
 * whose shortest form has k <= 15 digits rounds to exactly that form at 15
 * digits (it is far closer to it than half a unit of the 15th digit), so
 * the 15-digit mantissa with its trailing zeros dropped has k digits; only
 * 16 and 17 need trying beyond it.  Subnormals have less precision: search. */
static int shortest_digits(double v)
{
    char tmp[LG_NUMFMT_CHARS];
    if (fabs(v) < DBL_MIN) {
        for (int digits = 1; digits < 17; digits++) {
            snprintf(tmp, sizeof tmp, "%.*g", digits, v);
            if (strtod(tmp, NULL) == v) return digits;
        }
        return 17;
    }
    snprintf(tmp, sizeof tmp, "%.14e", v);
    if (strtod(tmp, NULL) != v) {
        snprintf(tmp, sizeof tmp, "%.15e", v);
        return strtod(tmp, NULL) == v ? 16 : 17;
    }
    const char *mant = tmp + (tmp[0] == '-');
    const char *e = strchr(mant, 'e');
    int digits = 0, last = 0;
    for (const char *c = mant; c < e; c++) {
        if (*c < '0' || *c > '9') continue;
        digits++;
        if (*c != '0') last = digits;
    }
    return last > 0 ? last : 1;
}

void lg_numfmt_shortest(double v, char buf[LG_NUMFMT_CHARS])
{
    if (v == 0.0) { /* -0 too: one zero in the output */
        strcpy(buf, "0");
        return;
    }
    snprintf(buf, LG_NUMFMT_CHARS, "%.*g", shortest_digits(v), v);
    tidy_exponent(buf);
    if (v == floor(v)) prefer_plain_integer(buf);
}
