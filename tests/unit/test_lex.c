/* test_lex.c - the model lexer (tokens, locations, bad bytes, limits) and
 * the diagnostics printer (exact text, carets under tabs and UTF-8). */
#include "base/diag.h"
#include "harness.h"
#include "lang/lex.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

enum { MAXTOK = 64 };

typedef struct lexed {
    lg_token tok[MAXTOK];
    int n;
    lg_diags diags;
} lexed;

/* Lexes up to and including EOF (at most MAXTOK tokens). */
static void lex_all(lexed *out, const char *text, size_t len)
{
    lg_lexer lx;
    lg_diags_init(&out->diags, "t.lgr", text, len);
    lg_lex_init(&lx, text, len, &out->diags);
    out->n = 0;
    do {
        out->tok[out->n] = lg_lex_next(&lx);
    } while (out->tok[out->n++].kind != LG_TK_EOF && out->n < MAXTOK);
}

static void lex_str(lexed *out, const char *text) { lex_all(out, text, strlen(text)); }

static bool has_message(const lg_diags *d, int i, const char *needle)
{
    return i < d->count && strstr(d->items[i].message, needle) != NULL;
}

TEST(statement_tokens)
{
    lexed L;
    lex_str(&L, "param EI = 2.0e4 [N*m^2]  # bending stiffness\n");
    lg_tok_kind want[] = {LG_TK_NAME, LG_TK_NAME,    LG_TK_EQUALS, LG_TK_NUMBER,
                          LG_TK_UNIT, LG_TK_NEWLINE, LG_TK_EOF};
    int cols[] = {1, 7, 10, 12, 18, 46, 1};
    size_t lens[] = {5, 2, 1, 5, 7, 1, 0};
    CHECK(L.n == 7);
    for (int i = 0; i < 7 && i < L.n; i++) {
        CHECK(L.tok[i].kind == want[i]);
        CHECK(L.tok[i].col == cols[i]);
        CHECK(L.tok[i].len == lens[i]);
    }
    CHECK(L.tok[0].line == 1 && L.tok[5].line == 1 && L.tok[6].line == 2);
    CHECK(L.tok[3].number == 2.0e4);
    lg_lexer lx;
    lg_lex_init(&lx, "[N*m^2]", 7, NULL);
    lg_token u = lg_lex_next(&lx);
    size_t n;
    const char *s = lg_lex_unit_text(&lx, &u, &n);
    CHECK(u.kind == LG_TK_UNIT && n == 5 && memcmp(s, "N*m^2", 5) == 0);
    CHECK(L.diags.count == 0);
    lg_diags_clear(&L.diags);
}

TEST(operators)
{
    lexed L;
    lex_str(&L, "+-*/^(),=:;");
    lg_tok_kind want[] = {LG_TK_PLUS,   LG_TK_MINUS,  LG_TK_STAR,   LG_TK_SLASH,
                          LG_TK_CARET,  LG_TK_LPAREN, LG_TK_RPAREN, LG_TK_COMMA,
                          LG_TK_EQUALS, LG_TK_COLON,  LG_TK_SEMI,   LG_TK_EOF};
    CHECK(L.n == 12);
    for (int i = 0; i < 12 && i < L.n; i++) {
        CHECK(L.tok[i].kind == want[i]);
        CHECK(L.tok[i].col == i + 1);
    }
    CHECK(L.diags.count == 0);
    lg_diags_clear(&L.diags);
}

TEST(numbers)
{
    lexed L;
    lex_str(&L, "2 1.5e-3 .5 1. 3E+8 0.25e2 007 1e-400");
    double want[] = {2, 1.5e-3, 0.5, 1.0, 3e8, 25.0, 7.0, 0.0};
    CHECK(L.n == 9);
    for (int i = 0; i < 8 && i < L.n; i++) {
        CHECK(L.tok[i].kind == LG_TK_NUMBER);
        CHECK(L.tok[i].number == want[i]);
    }
    CHECK(L.tok[1].col == 3 && L.tok[1].len == 6);
    CHECK(L.diags.count == 0);
    lg_diags_clear(&L.diags);
}

TEST(malformed_numbers)
{
    const struct {
        const char *text;
        size_t span;
        const char *msg;
    } cases[] = {
        {"2x", 2, "malformed number '2x'"}, {"1.5.3", 5, "malformed number '1.5.3'"},
        {"1e", 2, "malformed number '1e'"}, {"1e+", 2, "malformed number '1e'"},
        {".5e_", 4, "malformed number"},    {"1e999", 5, "out of range"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        lexed L;
        lex_str(&L, cases[i].text);
        CHECK(L.tok[0].kind == LG_TK_ERROR);
        CHECK(L.tok[0].len == cases[i].span);
        CHECK(L.diags.count == 1 && L.diags.items[0].col == 1);
        CHECK(has_message(&L.diags, 0, cases[i].msg));
        lg_diags_clear(&L.diags);
    }
    /* 256 digits: too long; 255 digits: a number */
    char buf[300];
    memset(buf, '1', 256);
    buf[256] = '\0';
    lexed L;
    lex_str(&L, buf);
    CHECK(L.tok[0].kind == LG_TK_ERROR && has_message(&L.diags, 0, "number too long"));
    lg_diags_clear(&L.diags);
    buf[255] = '\0';
    lex_str(&L, buf);
    CHECK(L.tok[0].kind == LG_TK_NUMBER && L.tok[0].len == 255 && L.diags.count == 0);
    lg_diags_clear(&L.diags);
}

TEST(names_and_velocities)
{
    lexed L;
    lex_str(&L, "q1' _x9 th'*2");
    CHECK(L.n == 6);
    CHECK(L.tok[0].kind == LG_TK_VELOCITY && L.tok[0].len == 3);
    CHECK(L.tok[1].kind == LG_TK_NAME && L.tok[1].col == 5 && L.tok[1].len == 3);
    CHECK(L.tok[2].kind == LG_TK_VELOCITY && L.tok[2].col == 9 && L.tok[2].len == 3);
    CHECK(L.tok[3].kind == LG_TK_STAR && L.tok[3].col == 12);
    CHECK(L.tok[4].kind == LG_TK_NUMBER);
    CHECK(L.diags.count == 0);
    lg_diags_clear(&L.diags);
}

TEST(double_prime_is_rejected)
{
    lexed L;
    lex_str(&L, "kinetic x + q''\n");
    CHECK(L.tok[3].kind == LG_TK_ERROR && L.tok[3].col == 13 && L.tok[3].len == 3);
    CHECK(L.tok[4].kind == LG_TK_NEWLINE);
    CHECK(L.diags.count == 1);
    CHECK(has_message(&L.diags, 0, "q'' is not allowed in a model: "));
    CHECK(L.diags.items[0].line == 1 && L.diags.items[0].col == 13);
    CHECK(L.diags.items[0].span == 3);
    lg_diags_clear(&L.diags);
    lex_str(&L, "x''' ' ]"); /* three primes, a stray prime, a stray bracket */
    CHECK(L.diags.count == 3);
    CHECK(has_message(&L.diags, 0, "x'' is not allowed"));
    CHECK(has_message(&L.diags, 1, "prime ' must follow"));
    CHECK(L.diags.items[1].col == 6);
    CHECK(has_message(&L.diags, 2, "']' without"));
    lg_diags_clear(&L.diags);
}

TEST(name_length_limit)
{
    char buf[LG_LEX_MAX_NAME + 10];
    memset(buf, 'a', LG_LEX_MAX_NAME);
    buf[LG_LEX_MAX_NAME] = '\0';
    lexed L;
    lex_str(&L, buf);
    CHECK(L.tok[0].kind == LG_TK_NAME && L.tok[0].len == LG_LEX_MAX_NAME);
    CHECK(L.diags.count == 0);
    lg_diags_clear(&L.diags);
    strcat(buf, "b'");
    lex_str(&L, buf);
    CHECK(L.tok[0].kind == LG_TK_ERROR && L.tok[0].len == LG_LEX_MAX_NAME + 2);
    CHECK(L.n == 2 && has_message(&L.diags, 0, "name too long"));
    lg_diags_clear(&L.diags);
}

TEST(ten_megabyte_identifier)
{
    size_t n = 10u << 20;
    char *buf = malloc(n + 3);
    CHECK(buf != NULL);
    if (!buf) return;
    memset(buf, 'z', n);
    memcpy(buf + n, " 1", 3);
    lexed L;
    lex_all(&L, buf, n + 2);
    CHECK(L.n == 3);
    CHECK(L.tok[0].kind == LG_TK_ERROR && L.tok[0].len == n);
    CHECK(L.tok[1].kind == LG_TK_NUMBER && L.tok[1].pos == n + 1);
    CHECK(L.diags.count == 1 && has_message(&L.diags, 0, "name too long (10485760"));
    lg_diags_clear(&L.diags);
    free(buf);
}

TEST(lines_columns_tabs_crlf)
{
    lexed L;
    lex_str(&L, "a\n\tb  c\r\n\n  d");
    /* a NL b c NL NL d EOF */
    CHECK(L.n == 8);
    CHECK(L.tok[0].line == 1 && L.tok[0].col == 1);
    CHECK(L.tok[1].kind == LG_TK_NEWLINE && L.tok[1].col == 2);
    CHECK(L.tok[2].line == 2 && L.tok[2].col == 2); /* a tab is one byte */
    CHECK(L.tok[3].line == 2 && L.tok[3].col == 5);
    CHECK(L.tok[4].kind == LG_TK_NEWLINE && L.tok[4].line == 2 && L.tok[4].col == 7);
    CHECK(L.tok[5].kind == LG_TK_NEWLINE && L.tok[5].line == 3);
    CHECK(L.tok[6].line == 4 && L.tok[6].col == 3 && L.tok[6].pos == 12);
    CHECK(L.tok[7].kind == LG_TK_EOF && L.tok[7].line == 4 && L.tok[7].col == 4);
    CHECK(L.diags.count == 0);
    lg_diags_clear(&L.diags);
}

TEST(comments)
{
    lexed L;
    const char text[] = "x # caf\xC3\xA9 \x01 ' ]] [ \0 still a comment\ny";
    lex_all(&L, text, sizeof text - 1);
    CHECK(L.n == 4);
    CHECK(L.tok[0].kind == LG_TK_NAME && L.tok[1].kind == LG_TK_NEWLINE);
    CHECK(L.tok[2].kind == LG_TK_NAME && L.tok[2].line == 2);
    CHECK(L.diags.count == 0);
    lg_diags_clear(&L.diags);
}

TEST(bad_bytes)
{
    const char text[] = "a\0b \x01 caf\xC3\xA9 @ \x7F";
    lexed L;
    lex_all(&L, text, sizeof text - 1);
    /* a ERR b ERR caf ERR ERR ERR EOF */
    CHECK(L.n == 9);
    CHECK(L.tok[1].kind == LG_TK_ERROR && L.tok[1].col == 2);
    CHECK(L.tok[2].kind == LG_TK_NAME && L.tok[2].col == 3);
    CHECK(L.tok[3].kind == LG_TK_ERROR && L.tok[3].col == 5);
    CHECK(L.tok[5].kind == LG_TK_ERROR && L.tok[5].col == 10 && L.tok[5].len == 2);
    CHECK(L.tok[6].kind == LG_TK_ERROR && L.tok[6].col == 13);
    CHECK(L.tok[7].kind == LG_TK_ERROR && L.tok[7].col == 15);
    CHECK(L.diags.count == 5);
    CHECK(has_message(&L.diags, 0, "NUL"));
    CHECK(has_message(&L.diags, 1, "control character 0x01"));
    CHECK(has_message(&L.diags, 2, "non-ASCII"));
    CHECK(L.diags.items[2].span == 2);
    CHECK(has_message(&L.diags, 3, "unexpected character '@'"));
    CHECK(has_message(&L.diags, 4, "control character 0x7F"));
    lg_diags_clear(&L.diags);
}

TEST(units)
{
    lexed L;
    lex_str(&L, "[kg*m^2] [ 1/s ] [\xC2\xB5m]");
    CHECK(L.n == 4);
    CHECK(L.tok[0].kind == LG_TK_UNIT && L.tok[0].len == 8);
    CHECK(L.tok[1].kind == LG_TK_UNIT && L.tok[1].col == 10);
    CHECK(L.tok[2].kind == LG_TK_UNIT && L.tok[2].len == 5); /* UTF-8 micro sign passes */
    CHECK(L.diags.count == 0);
    lg_diags_clear(&L.diags);
    lex_str(&L, "x [m\ny");
    CHECK(L.tok[1].kind == LG_TK_ERROR && L.tok[1].col == 3);
    CHECK(L.tok[2].kind == LG_TK_NEWLINE);
    CHECK(L.diags.count == 1 && has_message(&L.diags, 0, "missing ']'"));
    lg_diags_clear(&L.diags);
    lex_str(&L, "[k\x02g] z");
    CHECK(L.tok[0].kind == LG_TK_ERROR && L.tok[0].len == 5);
    CHECK(L.tok[1].kind == LG_TK_NAME);
    CHECK(L.diags.count == 1 && L.diags.items[0].col == 3);
    lg_diags_clear(&L.diags);
}

TEST(eof_repeats_and_quiet)
{
    lg_diags d;
    lg_diags_init(&d, "t", "@", 1);
    lg_lexer lx;
    lg_lex_init(&lx, "@", 1, &d);
    lx.quiet = true;
    CHECK(lg_lex_next(&lx).kind == LG_TK_ERROR);
    CHECK(lg_lex_next(&lx).kind == LG_TK_EOF);
    CHECK(lg_lex_next(&lx).kind == LG_TK_EOF);
    CHECK(d.count == 0);
    lg_lex_init(&lx, NULL, 5, &d);
    CHECK(lg_lex_next(&lx).kind == LG_TK_EOF);
    lg_diags_clear(&d);
}

static uint64_t rng_state = 0x9E3779B97F4A7C15ULL;

static uint32_t rng_next(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (uint32_t)(rng_state >> 32);
}

/* Random bytes (biased towards the language's characters): every token must
 * advance, and the stream must reach EOF in at most len+1 tokens. */
TEST(random_bytes_progress)
{
    static const char alphabet[] = "q'x1.e+-*/^(),=:;[]# \n\t_9E";
    char buf[300];
    bool ok = true;
    for (int iter = 0; iter < 2000 && ok; iter++) {
        size_t len = rng_next() % sizeof buf;
        for (size_t i = 0; i < len; i++) {
            uint32_t r = rng_next();
            buf[i] = (r & 1) ? (char)(r >> 8) : alphabet[(r >> 8) % (sizeof alphabet - 1)];
        }
        lg_diags d;
        lg_diags_init(&d, "r", buf, len);
        d.max_errors = 0;
        lg_lexer lx;
        lg_lex_init(&lx, buf, len, &d);
        size_t count = 0, last = 0;
        int errors = 0;
        for (;;) {
            lg_token t = lg_lex_next(&lx);
            if (t.kind == LG_TK_EOF) break;
            if (t.kind == LG_TK_ERROR) errors++;
            if (count > 0 && t.pos < last) ok = false;
            if (t.len == 0 || t.pos + t.len > len || t.col < 1 || t.line < 1) ok = false;
            last = t.pos + t.len;
            if (++count > len) {
                ok = false;
                break;
            }
        }
        if (d.count < errors) ok = false; /* a unit may report inside, one each */
        lg_diags_clear(&d);
    }
    CHECK(ok);
}

/* ---- printing ------------------------------------------------------------ */

/* What lg_diags_print writes, as a malloc'd string. */
static char *printed(const lg_diags *d)
{
    FILE *f = tmpfile();
    if (!f) return NULL;
    lg_diags_print(d, f);
    long n = ftell(f);
    rewind(f);
    char *s = malloc((size_t)n + 1);
    if (s) {
        size_t got = fread(s, 1, (size_t)n, f);
        s[got] = '\0';
    }
    fclose(f);
    return s;
}

TEST(print_exact)
{
    const char *text = "coord x\npotential 1/2*k*x'^2\n";
    lg_diags d;
    lg_diags_init(&d, "spring.lgr", text, strlen(text));
    lg_diag_add(&d, LG_DIAG_ERROR, 2, 17, 2, "the potential depends on a velocity (%s)", "x'");
    char *s = printed(&d);
    CHECK_STR(s, "spring.lgr:2:17: error: the potential depends on a velocity (x')\n"
                 "   2 | potential 1/2*k*x'^2\n"
                 "     |                 ^~\n");
    free(s);
    CHECK(d.errors == 1 && d.count == 1);
    lg_diags_clear(&d);
}

TEST(print_tabs_unlocated_and_past_end)
{
    const char *text = "\tpotential\tk*x\nmass m";
    lg_diags d;
    lg_diags_init(&d, "m", text, strlen(text));
    lg_diag_add(&d, LG_DIAG_ERROR, 1, 12, 1, "unknown name 'k'");
    lg_diag_add(&d, LG_DIAG_WARNING, 0, 0, 1, "no location");
    lg_diag_add(&d, LG_DIAG_ERROR, 2, 7, 1, "expected 'at'");
    char *s = printed(&d);
    CHECK_STR(s, "m:1:12: error: unknown name 'k'\n"
                 "   1 | \tpotential\tk*x\n"
                 "     | \t         \t^\n"
                 "m: warning: no location\n"
                 "m:2:7: error: expected 'at'\n"
                 "   2 | mass m\n"
                 "     |       ^\n");
    free(s);
    CHECK(d.errors == 2 && d.count == 3);
    lg_diags_clear(&d);
}

TEST(print_utf8_and_bad_bytes)
{
    /* "é" is two bytes but one column on the terminal; \x01 prints as '?' */
    const char *text = "# \xC3\xA9t\xC3\xA9\nx\x01 = \xC3\xA9 @";
    lg_diags d;
    lg_diags_init(&d, "u", text, strlen(text));
    lg_diag_add(&d, LG_DIAG_ERROR, 2, 9, 1, "unexpected character '@'");
    char *s = printed(&d);
    CHECK_STR(s, "u:2:9: error: unexpected character '@'\n"
                 "   2 | x? = \xC3\xA9 @\n"
                 "     |        ^\n");
    free(s);
    lg_diags_clear(&d);
}

TEST(print_long_line_window)
{
    char text[1001];
    for (int i = 0; i < 1000; i++) text[i] = (char)('a' + i % 26);
    text[1000] = '\0';
    lg_diags d;
    lg_diags_init(&d, "w", text, 1000);
    lg_diag_add(&d, LG_DIAG_ERROR, 1, 901, 3, "here");
    char *s = printed(&d);
    CHECK(s != NULL);
    if (s) {
        char *l2 = strchr(s, '\n') + 1, *l3 = strchr(l2, '\n') + 1;
        char *caret = strchr(l3, '^');
        size_t at = (size_t)(caret - l3);
        CHECK(strncmp(l2 + at, text + 900, 3) == 0); /* the caret is under byte 901 */
        CHECK(strncmp(caret, "^~~\n", 4) == 0);
        CHECK(strchr(l2, '\n') - l2 < 420); /* a window, not the whole line */
        CHECK(strncmp(l2, "   1 | ...", 10) == 0);
    }
    free(s);
    lg_diags_clear(&d);
}

TEST(max_errors)
{
    lg_diags d;
    lg_diags_init(&d, "f", NULL, 0);
    for (int i = 0; i < 25; i++) lg_diag_add(&d, LG_DIAG_ERROR, i + 1, 1, 1, "e%d", i);
    lg_diag_add(&d, LG_DIAG_NOTE, 0, 0, 1, "a note is still kept");
    CHECK(d.errors == 20 && d.dropped == 5 && d.count == 21 && lg_diags_full(&d));
    CHECK_STR(d.items[19].message, "e19");
    char *s = printed(&d);
    CHECK(s && strstr(s, "f:20:1: error: e19\n") &&
          strstr(s, "f: note: 5 more errors not shown\n"));
    free(s);
    lg_diags_clear(&d);
    CHECK(d.count == 0 && d.errors == 0 && !lg_diags_full(&d));
}

int main(void)
{
    RUN(statement_tokens);
    RUN(operators);
    RUN(numbers);
    RUN(malformed_numbers);
    RUN(names_and_velocities);
    RUN(double_prime_is_rejected);
    RUN(name_length_limit);
    RUN(ten_megabyte_identifier);
    RUN(lines_columns_tabs_crlf);
    RUN(comments);
    RUN(bad_bytes);
    RUN(units);
    RUN(eof_repeats_and_quiet);
    RUN(random_bytes_progress);
    RUN(print_exact);
    RUN(print_tabs_unlocated_and_past_end);
    RUN(print_utf8_and_bad_bytes);
    RUN(print_long_line_window);
    RUN(max_errors);
    return harness_summary();
}
