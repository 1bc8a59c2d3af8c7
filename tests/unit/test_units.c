/* test_units.c - dimensions and unit parsing: exact conversion factors
 * against their legal definitions, prefixes, dimension algebra, formatting
 * (including format-then-parse round trips) and a table of bad units with
 * their offsets and messages. */
#include "../harness.h"
#include "sym/units.h"

#include <stdlib.h>

/* pi from libm, independent of the constant in units.c */
#define PI_REF acos(-1.0)

/* lg_unit_parse with its message copied to msg (the tests read it as text). */
static lg_unit_status unit_parse(const char *text, size_t len, lg_unit *out, int *off,
                                 char *msg, size_t msglen)
{
    lg_err e = LG_ERR_INIT;
    lg_unit_status st = lg_unit_parse(text, len, out, off, &e);
    lg_err_copy(&e, msg, msglen);
    return st;
}

static lg_unit must_parse(const char *text)
{
    lg_unit u = {-1.0, lg_dim_invalid()};
    char msg[200];
    int off = -1;
    lg_unit_status st = unit_parse(text, strlen(text), &u, &off, msg, sizeof msg);
    if (st != LG_UNIT_OK) fprintf(stderr, "parse of '%s' failed at %d: %s\n", text, off, msg);
    return u;
}

static double scale_of(const char *text) { return must_parse(text).scale; }

static bool dim_is(const char *text, lg_dim want)
{
    return lg_dim_equal(must_parse(text).dim, want);
}

static lg_dim mlt(int m, int l, int t) { return lg_dim_make(m, l, t, 0, 0, 0, 0); }

/* ---- exact conversion factors ---- */

TEST(length_factors_are_exact)
{
    CHECK(30.0 * scale_of("ft") == 9.144); /* exact in double */
    CHECK(scale_of("ft") == 0.3048);
    CHECK(scale_of("in") == 0.0254);
    CHECK_REL(12.0 * scale_of("in"), scale_of("ft"), 1e-15);
    CHECK(dim_is("ft", lg_dim_base(LG_DIM_LENGTH)));
    CHECK(dim_is("in", lg_dim_base(LG_DIM_LENGTH)));
}

TEST(mass_and_force_factors)
{
    CHECK(scale_of("lb") == 0.45359237);
    CHECK(scale_of("lbm") == 0.45359237);
    CHECK_REL(scale_of("lbf"), 0.45359237 * 9.80665, 1e-15);
    CHECK_REL(scale_of("lbf"), 4.4482216152605, 1e-16);
    CHECK(dim_is("lbf", mlt(1, 1, -2)));
    CHECK(dim_is("lb", lg_dim_base(LG_DIM_MASS)));
}

TEST(slug_is_lbf_s2_per_ft)
{
    double ref = 0.45359237 * 9.80665 / 0.3048; /* from the definitions */
    CHECK_REL(scale_of("slug"), ref, 1e-15);
    CHECK_REL(scale_of("slug"), 14.593902937206364, 1e-15);
    CHECK_REL(scale_of("lbf*s^2/ft"), ref, 1e-15);
    CHECK(dim_is("slug", lg_dim_base(LG_DIM_MASS)));
    CHECK(dim_is("lbf*s^2/ft", lg_dim_base(LG_DIM_MASS)));
}

TEST(psi_is_lbf_per_square_inch)
{
    double ref = 0.45359237 * 9.80665 / (0.0254 * 0.0254);
    CHECK_REL(scale_of("psi"), ref, 1e-15);
    CHECK_REL(scale_of("psi"), 6894.757293168361, 1e-15);
    CHECK_REL(scale_of("lbf/in^2"), ref, 1e-15);
    CHECK(dim_is("psi", mlt(1, -1, -2)));
    CHECK(dim_is("psi", must_parse("Pa").dim));
}

TEST(speed_factors)
{
    CHECK_REL(scale_of("knot"), 1852.0 / 3600.0, 1e-16);
    CHECK_REL(scale_of("knot"), 0.51444444444444444, 1e-15);
    CHECK(scale_of("kt") == scale_of("knot"));
    CHECK_REL(scale_of("mph"), 1609.344 / 3600.0, 1e-15);
    CHECK_REL(scale_of("mph"), 5280.0 * 0.3048 / 3600.0, 1e-15);
    CHECK_REL(scale_of("ft/s"), 0.3048, 1e-16);
    CHECK(dim_is("knot", mlt(0, 1, -1)));
    CHECK(dim_is("mph", mlt(0, 1, -1)));
}

TEST(angles_and_time)
{
    CHECK_REL(90.0 * scale_of("deg"), PI_REF / 2.0, 1e-15);
    CHECK_REL(180.0 * scale_of("deg"), PI_REF, 1e-15);
    CHECK(scale_of("rad") == 1.0);
    CHECK(dim_is("rad", lg_dim_none()));
    CHECK(dim_is("deg", lg_dim_none()));
    CHECK(scale_of("min") == 60.0);
    CHECK(scale_of("h") == 3600.0);
    CHECK_REL(60.0 * scale_of("rpm"), 2.0 * PI_REF, 1e-15);
    CHECK(dim_is("rpm", must_parse("Hz").dim));
    CHECK_REL(scale_of("deg/s"), PI_REF / 180.0, 1e-15);
}

/* ---- prefixes ---- */

TEST(prefixes_scale_by_powers_of_ten)
{
    CHECK(scale_of("MPa") == 1e6);
    CHECK(scale_of("GPa") == 1e9);
    CHECK(scale_of("mm") == 1e-3);
    CHECK(scale_of("cm") == 1e-2);
    CHECK(scale_of("dm") == 1e-1);
    CHECK(scale_of("km") == 1e3);
    CHECK(scale_of("g") == 1e-3);
    CHECK(scale_of("kg") == 1.0);
    CHECK(scale_of("mg") == 1e-6); /* nearest double, not 1e-3 * 1e-3 */
    CHECK(scale_of("Mg") == 1e3);
    CHECK(scale_of("pg") == 1e-15);
    CHECK(scale_of("Tm") == 1e12);
    CHECK(scale_of("kN") == 1e3);
    CHECK(scale_of("ms") == 1e-3);
    CHECK(scale_of("kHz") == 1e3);
    CHECK(scale_of("mrad") == 1e-3);
    CHECK(scale_of("nm") == 1e-9);
    CHECK(scale_of("um") == 1e-6);
    CHECK(scale_of("\xc2\xb5m") == 1e-6); /* micro sign */
    CHECK(scale_of("\xce\xbcs") == 1e-6); /* Greek mu */
    CHECK(scale_of("mmol") == 1e-3);
    CHECK_REL(scale_of("kN*m^2"), 1e3, 1e-16);
    CHECK_REL(scale_of("cm^2"), 1e-4, 1e-15);
    CHECK_REL(scale_of("mm^3"), 1e-9, 1e-15);
    CHECK(dim_is("kN*m^2", mlt(1, 3, -2)));
    CHECK(dim_is("ms", lg_dim_base(LG_DIM_TIME)));
    CHECK(dim_is("mg", lg_dim_base(LG_DIM_MASS)));
    CHECK(dim_is("mrad", lg_dim_none()));
}

TEST(exact_names_win_over_prefixed_readings)
{
    CHECK(scale_of("m") == 1.0 && dim_is("m", lg_dim_base(LG_DIM_LENGTH)));
    CHECK(scale_of("min") == 60.0 && dim_is("min", lg_dim_base(LG_DIM_TIME)));
    CHECK(scale_of("cd") == 1.0 && dim_is("cd", lg_dim_base(LG_DIM_LUMINOSITY)));
    CHECK(scale_of("Pa") == 1.0 && dim_is("Pa", mlt(1, -1, -2)));
    CHECK(scale_of("kt") == 1852.0 / 3600.0);
    CHECK(scale_of("mol") == 1.0 && dim_is("mol", lg_dim_base(LG_DIM_AMOUNT)));
    CHECK(dim_is("A", lg_dim_base(LG_DIM_CURRENT)));
    CHECK(dim_is("K", lg_dim_base(LG_DIM_TEMPERATURE)));
}

TEST(no_prefix_on_non_si_or_prefixed_units)
{
    const char *bad[] = {"kft", "mdeg", "kpsi", "mkg", "kmin", "Mlb", "kkm"};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        lg_unit u;
        int off = -1;
        lg_unit_status st = lg_unit_parse(bad[k], strlen(bad[k]), &u, &off, NULL);
        CHECK(st == LG_UNIT_EUNKNOWN);
        CHECK(off == 0);
    }
}

/* ---- dimensions ---- */

TEST(dimensions_of_products_and_quotients)
{
    CHECK(dim_is("N*m^2", mlt(1, 3, -2)));
    CHECK(dim_is("J", must_parse("N*m").dim));
    CHECK(dim_is("N*m*rad", lg_dim_energy())); /* a moment through an angle */
    CHECK(dim_is("Pa*m^2", must_parse("N").dim));
    CHECK(dim_is("Hz", must_parse("1/s").dim));
    CHECK(dim_is("W", must_parse("J/s").dim));
    CHECK(dim_is("kg*m^2", mlt(1, 2, 0)));
    CHECK(dim_is("N/m", mlt(1, 0, -2)));
    CHECK(dim_is("m/s^2", mlt(0, 1, -2)));
    CHECK(dim_is("kg/(m*s^2)", must_parse("Pa").dim));
    CHECK(dim_is("kg*m^-3", mlt(1, -3, 0)));
    CHECK(dim_is("m/s*s", lg_dim_base(LG_DIM_LENGTH))); /* left to right */
    CHECK(dim_is(" kg * m ^ 2 / s ", mlt(1, 2, -1)));
    CHECK(dim_is("1", lg_dim_none()));
    CHECK(dim_is("(m^2)^3", mlt(0, 6, 0)));
    CHECK(dim_is("m^+2", mlt(0, 2, 0)));
    CHECK(dim_is("A*s", lg_dim_make(0, 0, 1, 1, 0, 0, 0)));
    CHECK_REL(scale_of("N*m/(kN*mm)"), 1.0, 1e-15);
}

TEST(rational_exponents)
{
    lg_dim half = lg_dim_pow(lg_dim_base(LG_DIM_TIME), 1, 2);
    CHECK(dim_is("s^(1/2)", half));
    CHECK(dim_is("s^(2/4)", half));
    CHECK(dim_is("s^-(1/2)", lg_dim_pow(half, -1, 1)));
    CHECK(dim_is("s^(-1/2)", lg_dim_pow(half, -1, 1)));
    CHECK(dim_is("s^(1/2)*s^(1/2)", lg_dim_base(LG_DIM_TIME)));
    CHECK(dim_is("(m^2)^(1/2)", lg_dim_base(LG_DIM_LENGTH)));
    CHECK(dim_is("s^(1/2)*s^(1/3)", lg_dim_pow(lg_dim_base(LG_DIM_TIME), 5, 6)));
    CHECK_REL(scale_of("(km^2)^(1/2)"), 1e3, 1e-15);
    CHECK_REL(scale_of("ms^(1/2)"), sqrt(1e-3), 1e-15);

    int32_t num = 0, den = 0;
    CHECK(lg_dim_exponent(must_parse("kg*s^(-3/2)").dim, LG_DIM_TIME, &num, &den));
    CHECK(num == -3 && den == 2);
    CHECK(lg_dim_exponent(must_parse("kg*s^(-3/2)").dim, LG_DIM_MASS, &num, &den));
    CHECK(num == 1 && den == 1);
    CHECK(!lg_dim_exponent(lg_dim_none(), LG_DIM_COUNT, &num, &den));
}

TEST(dimension_algebra)
{
    lg_dim f = mlt(1, 1, -2), l = lg_dim_base(LG_DIM_LENGTH);
    CHECK(lg_dim_equal(lg_dim_mul(f, l), lg_dim_energy()));
    CHECK(lg_dim_equal(lg_dim_div(lg_dim_energy(), l), f));
    CHECK(lg_dim_is_dimensionless(lg_dim_div(f, f)));
    CHECK(!lg_dim_is_dimensionless(f));
    CHECK(lg_dim_equal(lg_dim_pow(lg_dim_pow(f, 2, 3), 3, 2), f));
    CHECK(lg_dim_equal(lg_dim_pow(f, 0, 5), lg_dim_none()));
    CHECK(lg_dim_equal(lg_dim_pow(f, 2, -1), lg_dim_pow(f, -2, 1)));
    CHECK(!lg_dim_equal(f, l));
    /* the 7 base dimensions are distinct */
    for (int a = 0; a < LG_DIM_COUNT; a++)
        for (int b = 0; b < LG_DIM_COUNT; b++)
            CHECK(lg_dim_equal(lg_dim_base(a), lg_dim_base(b)) == (a == b));
}

TEST(invalid_dimensions_propagate)
{
    lg_dim zero;
    memset(&zero, 0, sizeof zero);
    CHECK(!lg_dim_is_valid(zero));
    CHECK(!lg_dim_is_valid(lg_dim_pow(lg_dim_base(LG_DIM_MASS), 1, 0)));
    CHECK(!lg_dim_is_valid(lg_dim_base(-1)));
    CHECK(!lg_dim_is_valid(lg_dim_base(LG_DIM_COUNT)));
    lg_dim bad = lg_dim_invalid();
    CHECK(!lg_dim_equal(bad, bad));
    CHECK(!lg_dim_is_dimensionless(bad));
    CHECK(!lg_dim_is_valid(lg_dim_mul(bad, lg_dim_none())));
    CHECK(!lg_dim_is_valid(lg_dim_div(lg_dim_none(), bad)));
    CHECK(!lg_dim_is_valid(lg_dim_pow(bad, 1, 1)));
    /* overflow becomes invalid rather than wrapping */
    lg_dim big = lg_dim_pow(lg_dim_base(LG_DIM_LENGTH), LG_DIM_LIMIT, 1);
    CHECK(lg_dim_is_valid(big));
    CHECK(!lg_dim_is_valid(lg_dim_mul(big, lg_dim_base(LG_DIM_LENGTH))));
    CHECK(!lg_dim_is_valid(lg_dim_pow(big, INT32_MAX, 1)));
    CHECK(!lg_dim_is_valid(lg_dim_pow(lg_dim_base(LG_DIM_LENGTH), 1, INT32_MAX)));
    lg_dim tiny = lg_dim_pow(lg_dim_base(LG_DIM_LENGTH), 1, 999983); /* a prime */
    CHECK(lg_dim_is_valid(tiny));
    CHECK(!lg_dim_is_valid(lg_dim_mul(tiny, lg_dim_pow(lg_dim_base(LG_DIM_MASS), 1, 999979))));
}

/* ---- formatting ---- */

static const char *fmt(lg_dim d)
{
    static char buf[64];
    lg_dim_format(d, buf, sizeof buf);
    return buf;
}

TEST(format_prefers_named_units)
{
    CHECK_STR(fmt(mlt(1, 1, -2)), "N");
    CHECK_STR(fmt(lg_dim_energy()), "J");
    CHECK_STR(fmt(must_parse("N*m*rad").dim), "J");
    CHECK_STR(fmt(mlt(1, 2, -3)), "W");
    CHECK_STR(fmt(mlt(1, -1, -2)), "Pa");
    CHECK_STR(fmt(must_parse("psi").dim), "Pa");
    CHECK_STR(fmt(mlt(0, 0, -1)), "Hz");
    CHECK_STR(fmt(lg_dim_none()), "1");
    CHECK_STR(fmt(lg_dim_invalid()), "(invalid)");
}

TEST(format_base_units)
{
    CHECK_STR(fmt(mlt(1, 2, 0)), "kg*m^2");
    CHECK_STR(fmt(mlt(1, 0, -2)), "kg/s^2");
    CHECK_STR(fmt(mlt(1, 3, -2)), "kg*m^3/s^2");
    CHECK_STR(fmt(mlt(1, -1, -1)), "kg/(m*s)");
    CHECK_STR(fmt(mlt(1, -3, 0)), "kg/m^3");
    CHECK_STR(fmt(mlt(0, 1, -2)), "m/s^2");
    CHECK_STR(fmt(mlt(0, -1, 0)), "1/m");
    CHECK_STR(fmt(mlt(0, -1, -1)), "1/(m*s)");
    CHECK_STR(fmt(mlt(1, 2, -1)), "kg*m^2/s");
    CHECK_STR(fmt(lg_dim_make(0, 0, 1, 1, 0, 0, 0)), "s*A");
    CHECK_STR(fmt(lg_dim_make(0, -3, 0, 0, 0, 1, 0)), "mol/m^3");
    CHECK_STR(fmt(lg_dim_make(0, 0, 0, 0, 1, 0, 0)), "K");
    CHECK_STR(fmt(lg_dim_make(0, 0, 0, 0, 0, 0, 1)), "cd");
    CHECK_STR(fmt(lg_dim_pow(lg_dim_base(LG_DIM_LENGTH), 1, 2)), "m^(1/2)");
    CHECK_STR(fmt(lg_dim_pow(lg_dim_base(LG_DIM_TIME), -1, 2)), "1/s^(1/2)");
    CHECK_STR(fmt(must_parse("kg*m^(3/2)/s^(1/3)").dim), "kg*m^(3/2)/s^(1/3)");
    CHECK_STR(fmt(lg_dim_pow(lg_dim_energy(), 791, 1)), "kg^791*m^1582/s^1582");
}

TEST(format_truncates_like_snprintf)
{
    char buf[4];
    CHECK(lg_dim_format(mlt(1, 2, 0), buf, sizeof buf) == 6);
    CHECK_STR(buf, "kg*");
    CHECK(lg_dim_format(mlt(1, 2, 0), NULL, 0) == 6);
    char one[1] = {'x'};
    CHECK(lg_dim_format(lg_dim_energy(), one, 1) == 1);
    CHECK(one[0] == '\0');
}

/* Formatting then parsing gives the same dimension and a scale of exactly 1,
 * over every combination of small exponents of M, L, T, I and some
 * rational ones. */
TEST(format_then_parse_round_trips)
{
    int bad = 0, count = 0;
    for (int m = -2; m <= 2; m++)
        for (int l = -3; l <= 3; l++)
            for (int t = -3; t <= 3; t++)
                for (int i = -1; i <= 1; i++)
                    for (int den = 1; den <= 3; den++) {
                        lg_dim d = lg_dim_pow(lg_dim_make(m, l, t, i, t == 0, 0, 0), 1, den);
                        char buf[128];
                        lg_dim_format(d, buf, sizeof buf);
                        lg_unit u = {0.0, lg_dim_invalid()};
                        lg_unit_status st = lg_unit_parse(buf, strlen(buf), &u, NULL, NULL);
                        count++;
                        if (st != LG_UNIT_OK || !lg_dim_equal(u.dim, d) || u.scale != 1.0) {
                            if (bad++ < 5) fprintf(stderr, "round trip failed: '%s'\n", buf);
                        }
                    }
    /* extremes: the largest exponents a valid dimension can hold */
    lg_dim extremes[] = {
        lg_dim_pow(lg_dim_energy(), 791, 1),
        lg_dim_pow(lg_dim_base(LG_DIM_LENGTH), LG_DIM_LIMIT, 1),
        lg_dim_pow(lg_dim_base(LG_DIM_TIME), -LG_DIM_LIMIT, 1),
        lg_dim_pow(lg_dim_base(LG_DIM_MASS), LG_DIM_LIMIT - 1, LG_DIM_LIMIT),
    };
    for (size_t k = 0; k < sizeof extremes / sizeof extremes[0]; k++) {
        char buf[128];
        lg_dim_format(extremes[k], buf, sizeof buf);
        lg_unit u = {0.0, lg_dim_invalid()};
        CHECK(lg_dim_is_valid(extremes[k]));
        CHECK(lg_unit_parse(buf, strlen(buf), &u, NULL, NULL) == LG_UNIT_OK);
        CHECK(lg_dim_equal(u.dim, extremes[k]));
    }
    CHECK(count == 5 * 7 * 7 * 3 * 3);
    CHECK(bad == 0);
}

/* ---- bad units ---- */

typedef struct bad_case {
    const char *text;
    lg_unit_status status;
    int offset;
    const char *message;
} bad_case;

static const bad_case bad_cases[] = {
    {"m^", LG_UNIT_ESYNTAX, 2,
     "expected an exponent after '^' (an integer like 2 or -1, or a fraction like (1/2))"},
    {"m^x", LG_UNIT_ESYNTAX, 2,
     "expected an exponent after '^' (an integer like 2 or -1, or a fraction like (1/2))"},
    {"kg**m", LG_UNIT_ESYNTAX, 3, "expected a unit after '*'"},
    {"N/", LG_UNIT_ESYNTAX, 2, "expected a unit after '/'"},
    {"m//s", LG_UNIT_ESYNTAX, 2, "expected a unit after '/'"},
    {"m* ", LG_UNIT_ESYNTAX, 3, "expected a unit after '*'"},
    {"fot", LG_UNIT_EUNKNOWN, 0, "unknown unit 'fot' (did you mean 'ft'?)"},
    {"m*fot", LG_UNIT_EUNKNOWN, 2, "unknown unit 'fot' (did you mean 'ft'?)"},
    {"KG", LG_UNIT_EUNKNOWN, 0, "unknown unit 'KG' (did you mean 'kg'?)"},
    {"Mpa", LG_UNIT_EUNKNOWN, 0, "unknown unit 'Mpa' (did you mean 'MPa'?)"},
    {"hz", LG_UNIT_EUNKNOWN, 0, "unknown unit 'hz' (did you mean 'Hz'?)"},
    {"Nm", LG_UNIT_EUNKNOWN, 0, "unknown unit 'Nm': write 'N*m' to multiply units"},
    {"xyzzy", LG_UNIT_EUNKNOWN, 0, "unknown unit 'xyzzy'"},
    {"(m", LG_UNIT_ESYNTAX, 2, "expected ')'"},
    {"kg*(m/s", LG_UNIT_ESYNTAX, 7, "expected ')'"},
    {"m)", LG_UNIT_ESYNTAX, 1, "unexpected ')' without a matching '('"},
    {"()", LG_UNIT_ESYNTAX, 1, "empty parentheses in a unit"},
    {"(*m)", LG_UNIT_ESYNTAX, 1, "expected a unit after '('"},
    {"kg m", LG_UNIT_ESYNTAX, 3, "a space does not multiply units: write 'kg*m'"},
    {"kg m^-3", LG_UNIT_ESYNTAX, 3, "a space does not multiply units: write 'kg*m'"},
    {"N (m)", LG_UNIT_ESYNTAX, 2, "a space does not multiply units: write '*' between them"},
    {"", LG_UNIT_ESYNTAX, 0, "empty unit"},
    {"  \t", LG_UNIT_ESYNTAX, 0, "empty unit"},
    {"*m", LG_UNIT_ESYNTAX, 0, "expected a unit, found '*'"},
    {"m2", LG_UNIT_ESYNTAX, 1,
     "unexpected number after 'm': write a power with '^', as in 'm^2'"},
    {"m^2^3", LG_UNIT_ESYNTAX, 3,
     "a power cannot be raised again without parentheses, as in '(m^2)^3'"},
    {"m(s)", LG_UNIT_ESYNTAX, 1, "expected '*' or '/' after 'm'"},
    {"m-1", LG_UNIT_ESYNTAX, 1, "unexpected '-': write a negative power as 'm^-1'"},
    {"m+s", LG_UNIT_ESYNTAX, 1, "unexpected '+' in a unit"},
    {"2*m", LG_UNIT_ESYNTAX, 0,
     "unexpected number '2': the only number in a unit is 1 (as in '1/s'); write a "
     "fractional power as 's^(1/2)'"},
    {"m^1/2", LG_UNIT_ESYNTAX, 4,
     "unexpected number '2': the only number in a unit is 1 (as in '1/s'); write a "
     "fractional power as 's^(1/2)'"},
    {"m^1.5", LG_UNIT_ESYNTAX, 2,
     "an exponent is an integer or a fraction like (1/2), not a decimal"},
    {"m^(1/0)", LG_UNIT_ESYNTAX, 5, "zero denominator in an exponent"},
    {"m^(1/2", LG_UNIT_ESYNTAX, 6, "expected ')' to close the exponent"},
    {"m^(x)", LG_UNIT_ESYNTAX, 3, "expected an integer in the exponent"},
    {"m^1000001", LG_UNIT_ERANGE, 2, "exponent too large (the limit is 1000000)"},
    {"m^(1/1000001)", LG_UNIT_ERANGE, 5, "exponent too large (the limit is 1000000)"},
    {"m^99999999999999999999", LG_UNIT_ERANGE, 2, "exponent too large (the limit is 1000000)"},
    {"m^1000000*m", LG_UNIT_ERANGE, 9, "unit exponents out of range"},
    {"Tm^1000", LG_UNIT_ERANGE, 2, "unit scale out of range"},
    {"pm^1000", LG_UNIT_ERANGE, 2, "unit scale out of range"},
    {"m$", LG_UNIT_ESYNTAX, 1, "unexpected '$' in a unit"},
    {"\xe2\x84\xa6", LG_UNIT_ESYNTAX, 0, "expected a unit, found byte 0xE2"},
};

TEST(bad_units_table)
{
    for (size_t k = 0; k < sizeof bad_cases / sizeof bad_cases[0]; k++) {
        const bad_case *c = &bad_cases[k];
        lg_unit u = {-7.0, lg_dim_none()};
        int off = -1;
        char msg[200];
        lg_unit_status st = unit_parse(c->text, strlen(c->text), &u, &off, msg, sizeof msg);
        if (st != c->status || off != c->offset || strcmp(msg, c->message) != 0)
            fprintf(stderr, "case '%s': status %d offset %d message \"%s\"\n", c->text,
                    (int)st, off, msg);
        CHECK(st == c->status);
        CHECK(off == c->offset);
        CHECK_STR(msg, c->message);
        CHECK(u.scale == -7.0); /* *out untouched on error */
    }
}

static char *repeat(char c, size_t n, const char *tail)
{
    size_t tl = strlen(tail);
    char *s = malloc(n + tl + 1);
    if (!s) return NULL;
    memset(s, c, n);
    memcpy(s + n, tail, tl + 1);
    return s;
}

TEST(a_long_identifier)
{
    char *s = repeat('x', 10000, "");
    CHECK(s != NULL);
    if (!s) return;
    lg_unit u;
    int off = -1;
    char msg[200];
    CHECK(unit_parse(s, strlen(s), &u, &off, msg, sizeof msg) == LG_UNIT_EUNKNOWN);
    CHECK(off == 0);
    CHECK_STR(msg, "unknown unit 'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx...'");
    s[0] = 'm';
    s[1] = '*';
    CHECK(unit_parse(s, strlen(s), &u, &off, msg, sizeof msg) == LG_UNIT_EUNKNOWN);
    CHECK(off == 2);
    free(s);
}

/* 100,000 open parentheses: the depth is bounded, so no stack overflow. */
TEST(deep_nesting_is_bounded)
{
    size_t n = 100000;
    char *s = malloc(2 * n + 2);
    CHECK(s != NULL);
    if (!s) return;
    memset(s, '(', n);
    s[n] = 'm';
    memset(s + n + 1, ')', n);
    s[2 * n + 1] = '\0';
    lg_unit u;
    int off = -1;
    char msg[200];
    CHECK(unit_parse(s, 2 * n + 1, &u, &off, msg, sizeof msg) == LG_UNIT_EDEPTH);
    CHECK(off == LG_UNIT_MAX_DEPTH);
    CHECK_STR(msg, "units nested too deeply (more than 32 parentheses)");
    free(s);

    /* exactly at the limit still parses; one more does not */
    char ok[2 * LG_UNIT_MAX_DEPTH + 4];
    memset(ok, '(', LG_UNIT_MAX_DEPTH);
    ok[LG_UNIT_MAX_DEPTH] = 'm';
    memset(ok + LG_UNIT_MAX_DEPTH + 1, ')', LG_UNIT_MAX_DEPTH);
    CHECK(unit_parse(ok, 2 * LG_UNIT_MAX_DEPTH + 1, &u, &off, msg, sizeof msg) == LG_UNIT_OK);
    CHECK(lg_dim_equal(u.dim, lg_dim_base(LG_DIM_LENGTH)));
    char over[2 * LG_UNIT_MAX_DEPTH + 4];
    memset(over, '(', LG_UNIT_MAX_DEPTH + 1);
    over[LG_UNIT_MAX_DEPTH + 1] = 'm';
    memset(over + LG_UNIT_MAX_DEPTH + 2, ')', LG_UNIT_MAX_DEPTH + 1);
    CHECK(lg_unit_parse(over, 2 * LG_UNIT_MAX_DEPTH + 3, &u, &off, NULL) == LG_UNIT_EDEPTH);
    CHECK(off == LG_UNIT_MAX_DEPTH);
}

/* 1001 factors m^1000: the exponent passes LG_DIM_LIMIT at the last '*'. */
TEST(dimension_overflow_in_a_long_product)
{
    size_t count = 1001, piece = 6; /* "m^1000" */
    char *s = malloc(count * (piece + 1));
    CHECK(s != NULL);
    if (!s) return;
    size_t len = 0;
    for (size_t k = 0; k < count; k++) {
        if (k > 0) s[len++] = '*';
        memcpy(s + len, "m^1000", piece);
        len += piece;
    }
    lg_unit u;
    int off = -1;
    char msg[200];
    CHECK(unit_parse(s, len, &u, &off, msg, sizeof msg) == LG_UNIT_ERANGE);
    CHECK(off == 7 * 1000 - 1);
    CHECK_STR(msg, "unit exponents out of range");
    CHECK(unit_parse(s, len - piece - 1, &u, &off, msg, sizeof msg) == LG_UNIT_OK);
    CHECK(lg_dim_equal(u.dim, lg_dim_pow(lg_dim_base(LG_DIM_LENGTH), 1000000, 1)));
    free(s);
}

TEST(length_is_respected_and_nul_is_a_character)
{
    lg_unit u;
    int off = -1;
    char msg[200];
    CHECK(unit_parse("mxyz", 1, &u, &off, msg, sizeof msg) == LG_UNIT_OK);
    CHECK(lg_dim_equal(u.dim, lg_dim_base(LG_DIM_LENGTH)));
    CHECK(unit_parse("m\0s", 3, &u, &off, msg, sizeof msg) == LG_UNIT_ESYNTAX);
    CHECK(off == 1);
    CHECK_STR(msg, "unexpected byte 0x00 in a unit");
    CHECK(unit_parse(NULL, 0, &u, &off, msg, sizeof msg) == LG_UNIT_ESYNTAX);
    CHECK_STR(msg, "empty unit");
    /* a half micro sign is not a name */
    CHECK(unit_parse("\xc2m", 2, &u, &off, msg, sizeof msg) == LG_UNIT_ESYNTAX);
    CHECK(off == 0);
}

TEST(optional_outputs_and_short_message_buffers)
{
    CHECK(lg_unit_parse("fot", 3, NULL, NULL, NULL) == LG_UNIT_EUNKNOWN);
    CHECK(lg_unit_parse("N*m", 3, NULL, NULL, NULL) == LG_UNIT_OK);
    char small[8];
    int off = -1;
    CHECK(unit_parse("fot", 3, NULL, &off, small, sizeof small) == LG_UNIT_EUNKNOWN);
    CHECK_STR(small, "unknown");
    CHECK(strcmp(lg_unit_status_name(LG_UNIT_EDEPTH), "units nested too deeply") == 0);
}

int main(void)
{
    RUN(length_factors_are_exact);
    RUN(mass_and_force_factors);
    RUN(slug_is_lbf_s2_per_ft);
    RUN(psi_is_lbf_per_square_inch);
    RUN(speed_factors);
    RUN(angles_and_time);
    RUN(prefixes_scale_by_powers_of_ten);
    RUN(exact_names_win_over_prefixed_readings);
    RUN(no_prefix_on_non_si_or_prefixed_units);
    RUN(dimensions_of_products_and_quotients);
    RUN(rational_exponents);
    RUN(dimension_algebra);
    RUN(invalid_dimensions_propagate);
    RUN(format_prefers_named_units);
    RUN(format_base_units);
    RUN(format_truncates_like_snprintf);
    RUN(format_then_parse_round_trips);
    RUN(bad_units_table);
    RUN(a_long_identifier);
    RUN(deep_nesting_is_bounded);
    RUN(dimension_overflow_in_a_long_product);
    RUN(length_is_respected_and_nul_is_a_character);
    RUN(optional_outputs_and_short_message_buffers);
    return harness_summary();
}
