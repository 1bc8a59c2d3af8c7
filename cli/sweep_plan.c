/* sweep_plan.c - the cases of a sweep (see sweep.h): the grid of the
 * --vary ranges, or a Latin hypercube sample of their distributions.
 *
 * The sampler is written here, not taken from a library: the C library has
 * no generator whose stream is the same on every platform, and the sample
 * must be reproducible from --seed alone (a resumed sweep recomputes it and
 * compares).  xoshiro256** seeded by splitmix64 (Blackman and Vigna), the
 * normal quantile by Acklam's rational approximation refined by one Halley
 * step on erfc (relative error ~1e-15).
 */
#include "sweep.h"

#include "report.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* ---- parsing -------------------------------------------------------------- */

static bool has_param(const lg_system *s, const char *name)
{
    for (int k = 0; k < lg_system_nparams(s); k++)
        if (strcmp(lg_system_param_name(s, k), name) == 0) return true;
    return false;
}

/* Splits "A:B:C" into at most 3 fields; returns the count. */
static int split3(char *text, char *field[3])
{
    int n = 0;
    for (char *p = text; n < 3;) {
        field[n++] = p;
        char *c = strchr(p, ':');
        if (!c) return n;
        *c = '\0';
        p = c + 1;
    }
    return strchr(field[2], ':') ? 4 : n;
}

static int bad_spec(const sweep_var *v, const char *why)
{
    return cli_fail(LG_ERR_USAGE, "--vary %s=%s: %s", v->name, v->spec, why);
}

/* LO:HI:N, N a whole number >= 1 (1 only when LO = HI). */
static int parse_grid(sweep_var *v, char *f[3], int nf)
{
    double n;
    if (nf != 3 || !cli_parse_double(f[0], &v->a) || !cli_parse_double(f[1], &v->b) ||
        !cli_parse_double(f[2], &n) || n != floor(n) || n < 1 || n > SWEEP_MAX_CASES)
        return bad_spec(v,
                        "expected LO:HI:N with a whole N from 1 to 10000000 (or, with "
                        "--sample, uniform:LO:HI, normal:MEAN:SD or lognormal:MEDIAN:SIGMA)");
    if (n == 1 && v->a != v->b) return bad_spec(v, "one value (N = 1) needs LO = HI");
    if (n > 1 && !(v->b > v->a)) return bad_spec(v, "needs LO < HI");
    v->dist = SWEEP_GRID;
    v->n = (long)n;
    return 0;
}

static int parse_dist(sweep_var *v, char *f[3], int nf)
{
    static const struct {
        const char *word;
        sweep_dist dist;
        const char *form;
    } dists[] = {{"uniform", SWEEP_UNIFORM, "uniform:LO:HI with LO < HI"},
                 {"normal", SWEEP_NORMAL, "normal:MEAN:SD with SD > 0"},
                 {"lognormal", SWEEP_LOGNORMAL, "lognormal:MEDIAN:SIGMA with both > 0"}};
    for (size_t i = 0; i < sizeof dists / sizeof dists[0]; i++) {
        if (strcmp(f[0], dists[i].word) != 0) continue;
        v->dist = dists[i].dist;
        bool ok = nf == 3 && cli_parse_double(f[1], &v->a) && cli_parse_double(f[2], &v->b);
        if (ok && v->dist == SWEEP_UNIFORM) ok = v->b > v->a;
        if (ok && v->dist == SWEEP_NORMAL) ok = v->b > 0;
        if (ok && v->dist == SWEEP_LOGNORMAL) ok = v->a > 0 && v->b > 0;
        if (!ok) {
            char why[128];
            snprintf(why, sizeof why, "expected %s", dists[i].form);
            return bad_spec(v, why);
        }
        return 0;
    }
    return -1; /* not a distribution */
}

static int parse_var(const char *text, bool sampled, const lg_system *s, sweep_var *v)
{
    const char *eq = strchr(text, '=');
    if (!eq || eq == text || (size_t)(eq - text) >= sizeof v->name ||
        strlen(eq + 1) >= sizeof v->spec)
        return cli_fail(LG_ERR_USAGE, "--vary expects NAME=LO:HI:N, got '%s'", text);
    memset(v, 0, sizeof *v);
    snprintf(v->name, sizeof v->name, "%.*s", (int)(eq - text), text);
    snprintf(v->spec, sizeof v->spec, "%s", eq + 1);
    if (!has_param(s, v->name))
        return cli_error(LG_ERR_USAGE, "--vary %s: the model has no parameter '%s'", v->name,
                         v->name);
    char buf[sizeof v->spec], *f[3];
    snprintf(buf, sizeof buf, "%s", v->spec);
    int nf = split3(buf, f);
    int rc = parse_dist(v, f, nf);
    if (rc >= 0) {
        if (rc == 0 && !sampled)
            return bad_spec(v, "a distribution needs --sample N (a grid is LO:HI:N)");
        return rc;
    }
    if (sampled)
        return bad_spec(v, "with --sample, give a distribution: uniform:LO:HI, "
                           "normal:MEAN:SD or lognormal:MEDIAN:SIGMA");
    return parse_grid(v, f, nf);
}

/* --sample N and --seed S: whole numbers. */
static int parse_sample(const cli_args *a, sweep_plan *p)
{
    const char *n = cli_opt(a, "--sample"), *seed = cli_opt(a, "--seed");
    double v;
    p->seed = 1;
    if (seed) {
        if (!n) return cli_fail(LG_ERR_USAGE, "--seed goes with --sample N");
        if (!cli_parse_double(seed, &v) || v != floor(v) || v < 0 || v > 9007199254740992.0)
            return cli_fail(LG_ERR_USAGE, "--seed expects a whole number >= 0, got '%s'",
                            seed);
        p->seed = (unsigned long long)v;
    }
    if (!n) return 0;
    if (!cli_parse_double(n, &v) || v != floor(v) || v < 1 || v > SWEEP_MAX_CASES)
        return cli_fail(LG_ERR_USAGE,
                        "--sample expects a whole number of cases from 1 to "
                        "10000000, got '%s'",
                        n);
    p->sampled = true;
    p->ncases = (long)v;
    return 0;
}

/* ---- the sampler -------------------------------------------------------------- */

typedef struct rng {
    uint64_t s[4];
} rng;

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

static uint64_t rng_next(rng *r)
{
    uint64_t *s = r->s, out = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return out;
}

/* Uniform on (0, 1), never 0 or 1 (53 random bits, offset by half a step). */
static double rng_open01(rng *r)
{
    return ((double)(rng_next(r) >> 11) + 0.5) / 9007199254740992.0;
}

/* Uniform on 0..n-1 without modulo bias (Lemire's rejection). */
static long rng_below(rng *r, long n)
{
    uint64_t bound = (uint64_t)n, threshold = -bound % bound, x;
    do x = rng_next(r);
    while (x < threshold);
    return (long)(x % bound);
}

/* The standard normal quantile. */
static double normal_quantile(double p)
{
    static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                               -2.759285104469687e+02, 1.383577518672690e+02,
                               -3.066479806614716e+01, 2.506628277459239e+00};
    static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                               -1.556989798598866e+02, 6.680131188771972e+01,
                               -1.328068155288572e+01};
    static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                               -2.400758277161838e+00, -2.549732539343734e+00,
                               4.374664141464968e+00,  2.938163982698783e+00};
    static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                               2.445134137142996e+00, 3.754408661907416e+00};
    double x, q = fmin(p, 1 - p);
    if (q < 0.02425) {
        double t = sqrt(-2 * log(q));
        x = (((((c[0] * t + c[1]) * t + c[2]) * t + c[3]) * t + c[4]) * t + c[5]) /
            ((((d[0] * t + d[1]) * t + d[2]) * t + d[3]) * t + 1);
        if (p > 0.5) x = -x;
    } else {
        double u = p - 0.5, r = u * u;
        x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * u /
            (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
    }
    double e = 0.5 * erfc(-x / sqrt(2.0)) - p,
           u = e * 2.5066282746310002 /* sqrt(2 pi) */ * exp(x * x / 2);
    return x - u / (1 + x * u / 2);
}

static double quantile(const sweep_var *v, double u)
{
    switch (v->dist) {
    case SWEEP_UNIFORM: return v->a + (v->b - v->a) * u;
    case SWEEP_NORMAL: return v->a + v->b * normal_quantile(u);
    case SWEEP_LOGNORMAL: return v->a * exp(v->b * normal_quantile(u));
    case SWEEP_GRID: break;
    }
    return NAN;
}

/* Latin hypercube: each parameter's N values, one in each of N strata of
 * equal probability, the strata shuffled independently per parameter. */
static int make_sample(sweep_plan *p)
{
    long n = p->ncases;
    p->samples = malloc(sizeof(double) * (size_t)n * (size_t)p->nvars);
    long *perm = malloc(sizeof(long) * (size_t)n);
    if (!p->samples || !perm) {
        free(perm);
        return cli_fail(LG_ERR_NOMEM, "out of memory for a sample of %ld cases", n);
    }
    rng r;
    uint64_t x = p->seed;
    for (int i = 0; i < 4; i++) r.s[i] = splitmix64(&x);
    for (int j = 0; j < p->nvars; j++) {
        for (long i = 0; i < n; i++) perm[i] = i;
        for (long i = n - 1; i > 0; i--) { /* Fisher-Yates */
            long k = rng_below(&r, i + 1), t = perm[i];
            perm[i] = perm[k];
            perm[k] = t;
        }
        for (long i = 0; i < n; i++)
            p->samples[i * p->nvars + j] =
                quantile(&p->vars[j], ((double)perm[i] + rng_open01(&r)) / (double)n);
    }
    free(perm);
    return 0;
}

/* ---- the plan ------------------------------------------------------------------ */

int sweep_plan_parse(const cli_args *a, const lg_system *s, sweep_plan *p)
{
    memset(p, 0, sizeof *p);
    int rc = parse_sample(a, p);
    if (rc) return rc;
    for (int i = 0; i < a->nopts; i++) {
        if (strcmp(a->opts[i].key, "--vary") != 0) continue;
        if (p->nvars == SWEEP_MAX_VARS)
            return cli_fail(LG_ERR_USAGE, "at most %d --vary", SWEEP_MAX_VARS);
        sweep_var *v = &p->vars[p->nvars];
        if ((rc = parse_var(a->opts[i].value, p->sampled, s, v)) != 0) return rc;
        for (int j = 0; j < p->nvars; j++)
            if (strcmp(p->vars[j].name, v->name) == 0)
                return cli_fail(LG_ERR_USAGE, "--vary %s is given twice", v->name);
        p->nvars++;
    }
    if (p->nvars == 0) return cli_fail(LG_ERR_USAGE, "sweep needs a --vary NAME=LO:HI:N");
    if (p->sampled) return make_sample(p);
    double cases = 1;
    for (int j = 0; j < p->nvars; j++) cases *= (double)p->vars[j].n;
    if (cases > SWEEP_MAX_CASES)
        return cli_fail(LG_ERR_LIMIT, "the grid has %.0f cases, beyond the limit of 10000000",
                        cases);
    p->ncases = (long)cases;
    return 0;
}

void sweep_plan_free(sweep_plan *p)
{
    free(p->samples);
    p->samples = NULL;
}

void sweep_plan_values(const sweep_plan *p, long c, double *out)
{
    if (p->sampled) {
        memcpy(out, p->samples + c * p->nvars, sizeof(double) * (size_t)p->nvars);
        return;
    }
    for (int j = p->nvars - 1; j >= 0; j--) { /* the last varies fastest */
        const sweep_var *v = &p->vars[j];
        long i = c % v->n;
        c /= v->n;
        /* the ends exactly: HI is HI, not LO + (HI - LO) rounded */
        out[j] = v->n == 1       ? v->a
                 : i == v->n - 1 ? v->b
                                 : v->a + (v->b - v->a) * (double)i / (double)(v->n - 1);
    }
}
