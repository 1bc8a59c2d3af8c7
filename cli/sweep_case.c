/* sweep_case.c - the command of each case and one case's run (see
 * sweep.h).
 *
 * --run "COMMAND ARGS" is split at spaces (no quoting: no option of modes
 * or flutter takes a value with a space) and held against the lists below,
 * the command's options as commands.c lists them (kept here, not taken
 * from the table: the table calls the sweep, and the layers check forbids
 * the cycle; an option added to modes or flutter is added here too), so
 * `--run "flutter --speds 1:2:3"` is the unknown option it would be for
 * `lagrange flutter`.  The options that write files or change the output
 * (--json, --plot, --shapes...) mean nothing per case and are refused.  Each case is run
 * through the public API on the worker's system, derived once: lg_system_set_param for the
 * varied parameters (--set semantics: those defined from them follow), then
 * lg_system_modes or lg_system_flutter, which linearize at the current
 * values on every call.
 */
#define _POSIX_C_SOURCE 200809L
#include "sweep.h"

#include "report.h"
#include "state.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define MAX_WORDS 64

static const cli_option modes_options[] = {{"--json", NULL, NULL},
                                           {"--about", "NAME=VALUE,...", NULL},
                                           {"--shapes", "K", NULL},
                                           {"--shapes-csv", "FILE", NULL},
                                           {"--plot", "FILE.svg", NULL},
                                           {"--set", "NAME=VALUE", NULL},
                                           {NULL, NULL, NULL}};

static const cli_option flutter_options[] = {
    {"--speeds", "U0:U1:N", NULL},  {"--method", "pk|k", NULL}, {"--theory", "T", NULL},
    {"--speed-unit", "UNIT", NULL}, {"--json", NULL, NULL},     {"--plot", "FILE.svg", NULL},
    {"--set", "NAME=VALUE", NULL},  {NULL, NULL, NULL}};

static bool takes_value(const char *name)
{
    for (const cli_option *o = modes_options; o->name; o++)
        if (o->value && strcmp(o->name, name) == 0) return true;
    for (const cli_option *o = flutter_options; o->name; o++)
        if (o->value && strcmp(o->name, name) == 0) return true;
    return false;
}

static int refuse_outputs(const cli_args *a, const char *cmd)
{
    static const char *const per_run[] = {"--json", "--plot", "--shapes", "--shapes-csv",
                                          NULL};
    for (int i = 0; per_run[i]; i++)
        if (cli_opt(a, per_run[i]))
            return cli_fail(LG_ERR_USAGE,
                            "--run %s: %s has no meaning in a sweep (each case is one row of "
                            "the CSV)",
                            cmd, per_run[i]);
    if (a->model)
        return cli_fail(LG_ERR_USAGE,
                        "--run %s: unexpected argument '%s' (the sweep's MODEL is used)", cmd,
                        a->model);
    return 0;
}

/* --speeds of --run flutter, required. */
static int parse_speeds(const char *text, lg_flutter_run_opts *o)
{
    if (!text) return cli_fail(LG_ERR_USAGE, "--run flutter needs --speeds U0:U1:N");
    return cli_parse_speeds(text, "--run flutter: ", &o->speed_min, &o->speed_max,
                            &o->nspeeds);
}

static int copy_word(char *dst, size_t size, const char *src, const char *what)
{
    if (!src) return 0;
    if (strlen(src) >= size)
        return cli_fail(LG_ERR_USAGE, "--run: %s '%s' is too long", what, src);
    snprintf(dst, size, "%s", src);
    return 0;
}

static int parse_flutter(const cli_args *a, sweep_run *r)
{
    r->flutter = lg_flutter_run_default_opts();
    int rc = parse_speeds(cli_opt(a, "--speeds"), &r->flutter);
    if (rc) return rc;
    const char *method = cli_opt(a, "--method");
    if (method && strcmp(method, "k") == 0) r->flutter.kind = LG_FLUTTER_KIND_K;
    else if (method && strcmp(method, "pk") != 0)
        return cli_fail(LG_ERR_USAGE, "--run flutter: --method must be pk or k, not '%s'",
                        method);
    if ((rc = copy_word(r->theory, sizeof r->theory, cli_opt(a, "--theory"), "--theory")) ||
        (rc = copy_word(r->speed_unit, sizeof r->speed_unit, cli_opt(a, "--speed-unit"),
                        "--speed-unit")))
        return rc;
    /* the pointers are set by the worker: a sweep_run is copied (MPI) */
    return 0;
}

static int parse_sets(const cli_args *a, sweep_run *r)
{
    for (int i = 0; i < a->nopts; i++) {
        if (strcmp(a->opts[i].key, "--set") != 0) continue;
        const char *kv = a->opts[i].value, *eq = strchr(kv, '=');
        if (r->nsets == 32) return cli_fail(LG_ERR_USAGE, "--run: at most 32 --set");
        if (!eq || eq == kv || (size_t)(eq - kv) >= sizeof r->set_names[0] ||
            !cli_parse_double(eq + 1, &r->set_values[r->nsets]))
            return cli_fail(LG_ERR_USAGE, "--run: --set expects NAME=NUMBER, got '%s'", kv);
        snprintf(r->set_names[r->nsets], sizeof r->set_names[0], "%.*s", (int)(eq - kv), kv);
        r->nsets++;
    }
    return 0;
}

int sweep_run_parse(const char *text, sweep_run *r)
{
    memset(r, 0, sizeof *r);
    if (!text || !*text)
        return cli_fail(LG_ERR_USAGE, "sweep needs --run \"COMMAND ARGS\" (modes or flutter)");
    if (strlen(text) >= sizeof r->text) return cli_fail(LG_ERR_USAGE, "--run is too long");
    snprintf(r->text, sizeof r->text, "%s", text);
    char buf[sizeof r->text], *words[MAX_WORDS];
    snprintf(buf, sizeof buf, "%s", text);
    int n = 0;
    for (char *w = strtok(buf, " \t"); w; w = strtok(NULL, " \t")) {
        if (n == MAX_WORDS) return cli_fail(LG_ERR_USAGE, "--run has too many words");
        words[n++] = w;
    }
    if (n == 0)
        return cli_fail(LG_ERR_USAGE, "sweep needs --run \"COMMAND ARGS\" (modes or flutter)");
    const char *cmd = words[0];
    if (strcmp(cmd, "modes") == 0) r->kind = SWEEP_MODES;
    else if (strcmp(cmd, "flutter") == 0) r->kind = SWEEP_FLUTTER;
    else
        return cli_fail(LG_ERR_USAGE,
                        "--run: '%s' is not a command a sweep runs (modes or "
                        "flutter)",
                        cmd);
    cli_args *a = malloc(sizeof *a); /* large: 256 options */
    if (!a) return cli_fail(LG_ERR_NOMEM, "out of memory");
    int rc = cli_args_parse(n - 1, words + 1, takes_value, a);
    if (rc == 0) {
        a->known = r->kind == SWEEP_FLUTTER ? flutter_options : modes_options;
        rc = cli_check_known(a);
    }
    if (rc == 0) rc = refuse_outputs(a, cmd);
    if (rc == 0) rc = parse_sets(a, r);
    if (rc == 0 && r->kind == SWEEP_FLUTTER) rc = parse_flutter(a, r);
    if (rc == 0 && r->kind == SWEEP_MODES)
        rc = copy_word(r->about, sizeof r->about, cli_opt(a, "--about"), "--about");
    free(a);
    return rc;
}

int sweep_run_ncolumns(const sweep_run *r, int ncoords)
{
    if (r->kind == SWEEP_FLUTTER) return 4;
    return ncoords < SWEEP_MAX_VALUES ? ncoords : SWEEP_MAX_VALUES;
}

void sweep_run_column(const sweep_run *r, int k, char *buf, size_t size)
{
    static const char *const flutter[] = {"flutter_speed", "flutter_omega", "flutter_k",
                                          "divergence_speed"};
    if (r->kind == SWEEP_FLUTTER) snprintf(buf, size, "%s", flutter[k]);
    else snprintf(buf, size, "omega_%d", k + 1);
}

/* ---- the worker ------------------------------------------------------------------ */

int sweep_worker_init(sweep_worker *w, const char *file, const char *text, size_t len,
                      const sweep_plan *plan, const sweep_run *run)
{
    memset(w, 0, sizeof *w);
    w->plan = plan;
    w->run = run;
    char *err = NULL;
    lg_status st = lg_system_load(file, text, len, &w->s, &err);
    if (st != LG_OK) return cli_report(st, err);
    for (int i = 0; i < run->nsets; i++) {
        st = lg_system_set_param(w->s, run->set_names[i], run->set_values[i], &err);
        if (st != LG_OK) {
            lg_system_free(w->s);
            w->s = NULL;
            fprintf(stderr, "lagrange: --run: --set %s: ", run->set_names[i]);
            return cli_report(st, err);
        }
    }
    if ((st = lg_system_derive(w->s, &err)) != LG_OK) {
        lg_system_free(w->s);
        w->s = NULL;
        return cli_report(st, err);
    }
    return 0;
}

void sweep_worker_free(sweep_worker *w)
{
    lg_system_free(w->s);
    w->s = NULL;
}

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The library's message on one line (a CSV field), or the status's name. */
static void take_message(sweep_result *out, lg_status st, char *err)
{
    out->status = (int)st;
    snprintf(out->message, sizeof out->message, "%s", err ? err : lg_status_name(st));
    for (char *p = out->message; *p; p++)
        if (*p == '\n' || *p == '\r') *p = ' ';
    lg_string_free(err);
}

static lg_status run_flutter(sweep_worker *w, sweep_result *out, char **err)
{
    lg_flutter_run_opts o = w->run->flutter;
    o.theory = w->run->theory[0] ? w->run->theory : NULL;
    o.speed_unit = w->run->speed_unit[0] ? w->run->speed_unit : NULL;
    lg_flutter *f = NULL;
    lg_status st = lg_system_flutter(w->s, &o, &f, err);
    if (st != LG_OK) return st;
    out->values[0] = lg_flutter_speed(f);
    out->values[1] = lg_flutter_omega(f);
    out->values[2] = lg_flutter_reduced_frequency(f);
    out->values[3] = lg_flutter_divergence_speed(f);
    lg_flutter_free(f);
    return LG_OK;
}

static lg_status run_modes(sweep_worker *w, sweep_result *out, char **err)
{
    lg_modes_opts o = lg_modes_default_opts();
    o.nlowest = out->nvalues;
    cli_state about = {NULL, NULL, 0};
    if (w->run->about[0]) {
        /* checked by the probe case before the sweep; quiet per case */
        if (cli_parse_state(w->s, w->run->about, CLI_STATE_Q, &about) != 0) {
            *err = NULL;
            return LG_ERR_USAGE;
        }
        o.about = about.q;
    }
    lg_modes *md = NULL;
    lg_status st = lg_system_modes(w->s, &o, &md, err);
    if (st == LG_OK) {
        int n = lg_modes_nmodes(md);
        for (int i = 0; i < out->nvalues && i < n; i++) out->values[i] = lg_modes_omega(md, i);
    }
    lg_modes_free(md);
    if (w->run->about[0]) cli_state_free(&about);
    return st;
}

void sweep_worker_case(sweep_worker *w, long c, sweep_result *out)
{
    double t0 = now();
    memset(out, 0, sizeof *out);
    out->c = c;
    out->nvalues = sweep_run_ncolumns(w->run, lg_system_ncoords(w->s));
    for (int k = 0; k < out->nvalues; k++) out->values[k] = NAN;
    double v[SWEEP_MAX_VARS];
    sweep_plan_values(w->plan, c, v);
    char *err = NULL;
    lg_status st = LG_OK;
    for (int j = 0; st == LG_OK && j < w->plan->nvars; j++)
        st = lg_system_set_param(w->s, w->plan->vars[j].name, v[j], &err);
    if (st == LG_OK)
        st = w->run->kind == SWEEP_FLUTTER ? run_flutter(w, out, &err)
                                           : run_modes(w, out, &err);
    if (st != LG_OK) {
        for (int k = 0; k < out->nvalues; k++) out->values[k] = NAN;
        take_message(out, st, err);
    }
    out->seconds = now() - t0;
}

int sweep_worker_probe(sweep_worker *w)
{
    sweep_result r;
    memset(&r, 0, sizeof r);
    r.nvalues = sweep_run_ncolumns(w->run, lg_system_ncoords(w->s));
    char *err = NULL;
    lg_status st =
        w->run->kind == SWEEP_FLUTTER ? run_flutter(w, &r, &err) : run_modes(w, &r, &err);
    if (st == LG_ERR_USAGE) {
        if (err) fprintf(stderr, "lagrange: --run \"%s\": ", w->run->text);
        return cli_report(st, err);
    }
    lg_string_free(err); /* a numerical failure at the model's values: the cases say */
    return 0;
}
