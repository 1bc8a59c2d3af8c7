/* sweep.c - `lagrange sweep MODEL --vary NAME=LO:HI:N ... --run "COMMAND
 * ARGS" [--sample N --seed S] [--out FILE.csv] [--resume] [--jobs J]`:
 * the command, and its serial and threaded drivers (sweep.h says which
 * module does what; MPI is sweep_mpi.c).
 *
 * Everything that can be refused is refused before the first case: the
 * options, --run's command and options, every --vary against the model,
 * the command run once at the model's own values (an unknown --theory),
 * and with --resume the file against this sweep.  The model is read once;
 * each worker (the main thread, each further thread, each MPI rank) loads
 * and derives its own system from that text, since one system must not be
 * used by two threads at once (docs/internals.md, "Threads").
 */
#define _POSIX_C_SOURCE 200809L
#include "sweep.h"
#include "commands.h"
#include "report.h"

#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define MAX_JOBS  256
#define MODEL_MAX (16u << 20) /* the library's own limit on model text */

typedef struct sweep_options {
    const char *out, *plot;
    bool resume;
    int jobs;
} sweep_options;

static int parse_options(const cli_args *a, sweep_options *o)
{
    int rc = cli_check_known(a);
    if (rc) return rc;
    o->out = cli_opt(a, "--out");
    if (o->out && !*o->out) return cli_fail(LG_ERR_USAGE, "--out needs a file name");
    o->resume = cli_flag(a, "--resume");
    o->plot = cli_opt(a, "--plot");
    if (o->plot && !*o->plot) return cli_fail(LG_ERR_USAGE, "--plot needs a file name");
    o->jobs = 1;
    const char *jobs = cli_opt(a, "--jobs");
    double j;
    if (jobs && (!cli_parse_double(jobs, &j) || j != (double)(int)j || j < 1 || j > MAX_JOBS))
        return cli_fail(LG_ERR_USAGE, "--jobs expects a whole number from 1 to %d, got '%s'",
                        MAX_JOBS, jobs);
    if (jobs) o->jobs = (int)j;
    if (!a->model) return cli_fail(LG_ERR_USAGE, "no MODEL given (see --help)");
    return 0;
}

/* The model's text, read once for every worker and for the record's hash. */
static char *read_model(const char *path, size_t *len)
{
    FILE *f = strcmp(path, "-") == 0 ? stdin : fopen(path, "rb");
    if (!f) {
        cli_fail(LG_ERR_IO, "cannot read %s: %s", path, strerror(errno));
        return NULL;
    }
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap + 1);
    while (buf) {
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0 || n > MODEL_MAX) break;
        if (n == cap) {
            char *more = realloc(buf, 2 * cap + 1);
            if (!more) free(buf);
            buf = more;
            cap *= 2;
        }
    }
    bool failed = ferror(f);
    if (f != stdin) fclose(f);
    if (!buf || failed) {
        free(buf);
        cli_fail(buf ? LG_ERR_IO : LG_ERR_NOMEM, "cannot read %s", path);
        return NULL;
    }
    buf[n] = '\0';
    *len = n;
    return buf;
}

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* ---- the threaded driver (the serial one is one thread of it) --------------------- */

typedef struct pool {
    pthread_mutex_t lock;
    const long *todo;
    long ntodo, next;
    sweep_sink *k;
    int rc;
    const char *file, *text;
    size_t len;
    const sweep_plan *plan;
    const sweep_run *run;
} pool;

typedef struct job {
    pool *p;
    sweep_worker *w; /* the main thread's, or NULL: load one */
    int rc;
} job;

static bool take(pool *p, long *c)
{
    pthread_mutex_lock(&p->lock);
    bool any = p->rc == 0 && p->next < p->ntodo;
    if (any) *c = p->todo[p->next++];
    pthread_mutex_unlock(&p->lock);
    return any;
}

static void *work(void *arg)
{
    job *j = arg;
    pool *p = j->p;
    sweep_worker own, *w = j->w;
    if (!w) {
        pthread_mutex_lock(&p->lock); /* the first messages of a failed load, once */
        j->rc = sweep_worker_init(&own, p->file, p->text, p->len, p->plan, p->run);
        pthread_mutex_unlock(&p->lock);
        if (j->rc) return NULL;
        w = &own;
    }
    long c;
    while (take(p, &c)) {
        sweep_result r;
        sweep_worker_case(w, c, &r);
        pthread_mutex_lock(&p->lock);
        if (p->rc == 0) p->rc = sweep_sink_put(p->k, &r);
        pthread_mutex_unlock(&p->lock);
    }
    if (!j->w) sweep_worker_free(&own);
    return NULL;
}

static int run_threads(pool *p, sweep_worker *main_worker, int jobs)
{
    job js[MAX_JOBS];
    pthread_t ids[MAX_JOBS];
    pthread_mutex_init(&p->lock, NULL);
    int started = 0;
    for (int i = 1; i < jobs; i++) {
        js[i] = (job){p, NULL, 0};
        if (pthread_create(&ids[i], NULL, work, &js[i]) != 0) break;
        started = i;
    }
    js[0] = (job){p, main_worker, 0};
    work(&js[0]);
    for (int i = 1; i <= started; i++) pthread_join(ids[i], NULL);
    pthread_mutex_destroy(&p->lock);
    return p->rc;
}

/* ---- the command ----------------------------------------------------------------- */

typedef struct sweep_state {
    sweep_options opt;
    sweep_run run;
    char *text;
    size_t len;
    sweep_worker w;
    sweep_plan plan;
    unsigned char *done;
    long *todo, ntodo, ndone;
    sweep_sink sink;
    bool sink_open;
} sweep_state;

/* What every rank does alike: the options, the model, the plan, the probe. */
static int prepare(const cli_args *a, sweep_state *st, int size)
{
    int rc = parse_options(a, &st->opt);
    if (rc == 0 && size > 1 && st->opt.jobs > 1)
        rc = cli_fail(LG_ERR_USAGE,
                      "--jobs with mpirun: give the cores to ranks (-np) instead");
    if (rc == 0) rc = sweep_run_parse(cli_opt(a, "--run"), &st->run);
    if (rc) return rc;
    if (!(st->text = read_model(a->model, &st->len))) return LG_ERR_IO;
    const char *file = strcmp(a->model, "-") == 0 ? "<stdin>" : a->model;
    if ((rc = sweep_worker_init(&st->w, file, st->text, st->len, &st->plan, &st->run)) != 0)
        return rc;
    if ((rc = sweep_plan_parse(a, st->w.s, &st->plan)) != 0) return rc;
    return sweep_worker_probe(&st->w);
}

/* Rank 0's part: the file (or standard output) and the cases still to do. */
static int open_output(const cli_args *a, sweep_state *st)
{
    st->done = calloc((size_t)st->plan.ncases, 1);
    st->todo = malloc(sizeof(long) * (size_t)st->plan.ncases);
    if (!st->done || !st->todo) return cli_fail(LG_ERR_NOMEM, "out of memory");
    sweep_identity id = {a->model, sweep_hash(st->text, st->len), st->run.text, &st->plan};
    int ncol = sweep_run_ncolumns(&st->run, lg_system_ncoords(st->w.s));
    if (st->opt.plot && sweep_sink_keep_points(&st->sink, st->plan.ncases) != 0)
        return LG_ERR_NOMEM;
    int rc = sweep_sink_open(&st->sink, st->opt.out, st->opt.resume, &id, &st->run, ncol,
                             st->done, &st->ndone);
    if (rc) return rc;
    st->sink_open = true;
    for (long c = 0; c < st->plan.ncases; c++)
        if (!st->done[c]) st->todo[st->ntodo++] = c;
    return 0;
}

static void release(sweep_state *st)
{
    sweep_worker_free(&st->w);
    sweep_plan_free(&st->plan);
    free(st->text);
    free(st->done);
    free(st->todo);
}

static int sweep(const cli_args *a, int rank, int size)
{
    sweep_state st;
    memset(&st, 0, sizeof st);
    const char *file = strcmp(a->model ? a->model : "", "-") == 0 ? "<stdin>" : a->model;
    double t0 = now();
    int rc = prepare(a, &st, size);
    if (rc == 0 || size > 1) {
        /* every rank got here: a failure in prepare is the same on each */
        if (rc == 0 && rank == 0) rc = open_output(a, &st);
        if (size > 1) rc = sweep_mpi_share(rc);
    }
    if (rc == 0) {
        if (size > 1) {
            rc = sweep_mpi_run(rank, size, &st.w, st.todo, st.ntodo, &st.sink);
        } else {
            pool p = {.todo = st.todo,
                      .ntodo = st.ntodo,
                      .k = &st.sink,
                      .file = file,
                      .text = st.text,
                      .len = st.len,
                      .plan = &st.plan,
                      .run = &st.run};
            rc = run_threads(&p, &st.w, st.opt.jobs);
        }
    }
    if (rc == 0 && rank == 0 && st.opt.plot)
        rc = sweep_sink_plot(&st.sink, st.opt.plot, a->model);
    if (st.sink_open)
        sweep_sink_close(&st.sink, now() - t0, size > 1 ? size : st.opt.jobs, st.ndone);
    release(&st);
    return rc;
}

int cli_cmd_sweep(const cli_args *a)
{
    int rank;
    int size = sweep_mpi_init(&rank);
    if (size < 0) return -size;
    /* the other ranks would repeat rank 0's every message */
    if (rank > 0 && !freopen("/dev/null", "w", stderr)) return LG_ERR_IO;
    int rc = sweep(a, rank, size);
    sweep_mpi_finalize();
    return rc;
}
