/* fuzz_derive.c - libFuzzer target: load, derive, print and evaluate.
 *
 * For any input the chain lg_system_load -> lg_system_derive ->
 * lg_system_write_equations (text, LaTeX and JSON) -> lg_system_eval must
 * return statuses, never crash.  Two bounds keep one input from running
 * for minutes, both of which the library reports as clean errors:
 *   - inputs above MAX_INPUT bytes are skipped (a 4 KB model is plenty to
 *     reach every statement; the parser alone is fuzzed on any size by
 *     fuzz_parse);
 *   - models with more than MAX_COORDS coordinates are only loaded: the
 *     mass matrix has n^2 entries, and a 100-byte `beam ... modes = 500`
 *     line legitimately derives 250000 of them (seconds of work, tens of
 *     MB of output), which would stall the fuzzer without finding bugs;
 *   - the arena's node limit is lowered to NODE_LIMIT, so a model whose
 *     derivatives grow (products of many sums, deep powers) stops with
 *     "expressions grew beyond the node limit" instead of exhausting time
 *     and memory.  The limit is set through the private header (the
 *     program leaves it at the library's default).
 * The equations go to a scratch file rewound before each write (not to
 * /dev/null, which a broken run elsewhere could have replaced by a regular
 * file that would then grow without end): what is printed is checked by
 * the unit tests; here only that printing terminates cleanly matters.
 *
 *   build-fuzz/fuzz/fuzz_derive -max_total_time=60 corpus/ fuzz/seeds/
 */
#include "api/api.h"
#include "base/alloc.h"

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#define MAX_INPUT  4096
#define NODE_LIMIT 200000
#define MAX_COORDS 16 /* derive only models this small (see above) */

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static FILE *sink; /* opened once: a file per input would dominate the run */

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    sink = tmpfile();
    return sink ? 0 : -1;
}

/* A fixed, unremarkable state: distinct nonzero values so that no term
 * vanishes by accident, and t away from 0. */
static void eval_at_fixed_state(lg_system *s)
{
    int n = lg_system_ncoords(s);
    double q[MAX_COORDS], v[MAX_COORDS], M[MAX_COORDS * MAX_COORDS], f[MAX_COORDS];
    for (int k = 0; k < n; k++) {
        q[k] = 0.1 * (k + 1);
        v[k] = -0.05 * (k + 2);
    }
    lg_state st = {q, v, 0.3};
    char *err = NULL;
    lg_system_eval(s, st, M, f, &err);
    lg_string_free(err);
}

static void write_all_formats(lg_system *s)
{
    static const lg_format formats[] = {LG_FORMAT_TEXT, LG_FORMAT_LATEX, LG_FORMAT_JSON};
    for (size_t i = 0; i < sizeof formats / sizeof formats[0]; i++) {
        char *err = NULL;
        rewind(sink); /* the file holds at most one output */
        lg_status st = lg_system_write_equations(s, formats[i], sink, &err);
        lg_string_free(err);
        if (st != LG_OK) return;
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > MAX_INPUT) return -1; /* -1: not added to the corpus */
    lg_system *s = NULL;
    char *err = NULL;
    lg_status st = lg_system_load("fuzz.lgr", (const char *)data, size, &s, &err);
    lg_string_free(err);
    if (st != LG_OK) return 0;
    if (lg_system_ncoords(s) > MAX_COORDS) {
        lg_system_free(s);
        return 0;
    }
    lg_arena_set_limit(s->model->ar, NODE_LIMIT);
    err = NULL;
    st = lg_system_derive(s, &err);
    lg_string_free(err);
    if (st == LG_OK) {
        write_all_formats(s);
        eval_at_fixed_state(s);
    }
    lg_system_free(s);
    return 0;
}
