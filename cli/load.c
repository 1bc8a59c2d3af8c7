/* load.c - loading a command's model and applying --set (see load.h). */
#include "load.h"

#include "outfile.h"
#include "report.h"

#include <stdbool.h>
#include <stdio.h>
#include <string.h>

static bool has_param(const lg_system *s, const char *name)
{
    for (int k = 0; k < lg_system_nparams(s); k++) {
        const char *p = lg_system_param_name(s, k);
        if (p && strcmp(p, name) == 0) return true;
    }
    return false;
}

/* The library words a refused value "parameter 'NAME' = V: WHY" (WHY: the
 * located errors the value causes); the program says it of its option, as
 * "error: --set NAME=V: WHY". */
static int set_failed(lg_status st, const char *name, double v, char *err)
{
    char lib[300];
    snprintf(lib, sizeof lib, "parameter '%s' = %g: ", name, v);
    size_t n = strlen(lib);
    if (!err || strncmp(err, lib, n) != 0) return cli_report(st, err);
    fprintf(stderr, "error: --set %s=%g: ", name, v);
    memmove(err, err + n, strlen(err + n) + 1);
    return cli_report(st, err);
}

int cli_load(const cli_args *a, lg_system **out)
{
    *out = NULL;
    if (!a->model) return cli_fail(LG_ERR_USAGE, "no MODEL given (see --help)");
    if (strcmp(a->model, "-") != 0) cli_outfile_protect(a->model);
    char *err = NULL;
    lg_status st = lg_system_load_file(a->model, out, &err);
    if (st != LG_OK) return cli_report(st, err);
    for (int i = 0; i < a->nopts; i++) {
        if (strcmp(a->opts[i].key, "--set") != 0) continue;
        const char *kv = a->opts[i].value;
        const char *eq = strchr(kv, '=');
        double v;
        if (!eq || eq == kv || !cli_parse_double(eq + 1, &v)) {
            lg_system_free(*out);
            *out = NULL;
            return cli_fail(LG_ERR_USAGE, "--set expects NAME=NUMBER, got '%s'", kv);
        }
        char name[256];
        if ((size_t)(eq - kv) >= sizeof name) {
            lg_system_free(*out);
            *out = NULL;
            return cli_fail(LG_ERR_USAGE, "--set: the name '%.40s...' is longer than %d bytes",
                            kv, (int)sizeof name - 1);
        }
        snprintf(name, sizeof name, "%.*s", (int)(eq - kv), kv);
        /* The option's words are the program's: the library's message
         * for an unknown name speaks of the parameter, not of --set.  (A
         * value that is not finite never gets here: cli_parse_double
         * refuses it above.) */
        if (!has_param(*out, name)) {
            lg_system_free(*out);
            *out = NULL;
            return cli_error(LG_ERR_USAGE, "--set %s: the model has no parameter '%s'", name,
                             name);
        }
        st = lg_system_set_param(*out, name, v, &err);
        if (st != LG_OK) {
            lg_system_free(*out);
            *out = NULL;
            return set_failed(st, name, v, err);
        }
    }
    return 0;
}
