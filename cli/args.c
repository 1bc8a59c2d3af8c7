/* args.c - splitting and checking a subcommand's arguments (see args.h). */
#include "args.h"

#include "report.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

bool cli_parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    /* ERANGE on underflow still gives the subnormal (or 0) that was meant */
    bool overflow = errno == ERANGE && !(fabs(v) <= DBL_MIN);
    if (end == s || *end != '\0' || overflow || !isfinite(v)) return false;
    *out = v;
    return true;
}

int cli_args_parse(int argc, char **argv, cli_takes_value_fn takes_value, cli_args *a)
{
    memset(a, 0, sizeof *a);
    for (int i = 0; i < argc; i++) {
        const char *arg = argv[i];
        if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
            a->help = true;
            continue;
        }
        if (arg[0] == '-' && arg[1] != '\0') {
            const char *eq = strchr(arg, '=');
            char name[sizeof a->opts[0].key];
            size_t nlen = eq ? (size_t)(eq - arg) : strlen(arg);
            if (nlen >= sizeof name) return cli_fail(LG_ERR_USAGE, "unknown option '%s'", arg);
            memcpy(name, arg, nlen);
            name[nlen] = '\0';
            const char *value = eq ? eq + 1 : NULL;
            if (takes_value(name) && !value) {
                if (i + 1 >= argc)
                    return cli_fail(LG_ERR_USAGE, "option %s needs a value", name);
                value = argv[++i];
            }
            if (a->nopts >= CLI_MAX_OPTS) return cli_fail(LG_ERR_USAGE, "too many options");
            snprintf(a->opts[a->nopts].key, sizeof a->opts[a->nopts].key, "%s", name);
            a->opts[a->nopts].value = value;
            a->nopts++;
            continue;
        }
        if (a->model && !a->stray) a->stray = arg;
        if (!a->model) a->model = arg;
    }
    return 0;
}

static const cli_option *find_known(const cli_args *a, const char *key)
{
    for (const cli_option *o = a->known; o && o->name; o++)
        if (strcmp(o->name, key) == 0) return o;
    return NULL;
}

int cli_check_known(const cli_args *a)
{
    for (int i = 0; i < a->nopts; i++) {
        const cli_option *o = find_known(a, a->opts[i].key);
        if (!o)
            return cli_fail(LG_ERR_USAGE, "unknown option '%s' (see --help)", a->opts[i].key);
        if (!o->value && a->opts[i].value)
            return cli_fail(LG_ERR_USAGE, "option %s takes no value", a->opts[i].key);
    }
    if (a->stray) return cli_fail(LG_ERR_USAGE, "unexpected argument '%s'", a->stray);
    return 0;
}

const char *cli_opt(const cli_args *a, const char *key)
{
    const char *v = NULL;
    for (int i = 0; i < a->nopts; i++)
        if (strcmp(a->opts[i].key, key) == 0) v = a->opts[i].value ? a->opts[i].value : "";
    return v;
}

bool cli_flag(const cli_args *a, const char *key) { return cli_opt(a, key) != NULL; }

int cli_parse_speeds(const char *text, const char *context, double *u0, double *u1, int *n)
{
    char buf[256];
    double count = 0;
    if (strlen(text) < sizeof buf) {
        snprintf(buf, sizeof buf, "%s", text);
        char *c1 = strchr(buf, ':'), *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
        if (c1 && c2) {
            *c1 = *c2 = '\0';
            if (cli_parse_double(buf, u0) && cli_parse_double(c1 + 1, u1) &&
                cli_parse_double(c2 + 1, &count) && count == floor(count) && count >= 2 &&
                count <= 100000 && *u0 > 0 && *u1 > *u0) {
                *n = (int)count;
                return 0;
            }
        }
    }
    return cli_fail(LG_ERR_USAGE,
                    "%s--speeds expects U0:U1:N with 0 < U0 < U1 and a whole N from 2 to "
                    "100000, got '%s'",
                    context, text);
}
