/* sweep.h - `lagrange sweep`: many runs of one derived model, one CSV row
 * per case, on threads or MPI ranks, resumable.
 *
 * Prefix sweep_.  The modules, each for one concern, in the order they
 * depend on each other (none calls back into an earlier one's caller):
 *   sweep_plan.c  the cases: the --vary grid (the last fastest) or the
 *                 --sample Latin hypercube, each case's parameter values;
 *   sweep_case.c  the --run command (modes or flutter, its options checked
 *                 once) and one case run on a worker's own lg_system;
 *   sweep_file.c  the output: the header, one row per case written whole
 *                 (one write), the FILE.sweep record of what the sweep is,
 *                 --resume's reading of what is done, the summary;
 *   sweep_mpi.c   the MPI driver (rank 0 hands out cases and writes);
 *   sweep.c       the command: options, the serial and threaded drivers.
 * Failures are reported (report.h) and returned as the exit code.
 */
#ifndef LG_CLI_SWEEP_H
#define LG_CLI_SWEEP_H

#include "lagrange.h"

#include "args.h"

#include <stdbool.h>
#include <stddef.h>

#define SWEEP_MAX_VARS    16
#define SWEEP_MAX_VALUES  10       /* result numbers per case: omega_1..omega_10 */
#define SWEEP_MAX_CASES   10000000 /* 1e7: the done-set and a sample stay small */
#define SWEEP_MESSAGE_MAX 400

/* ---- the cases (sweep_plan.c) --------------------------------------------- */
typedef enum sweep_dist {
    SWEEP_GRID,      /* LO:HI:N, N equally spaced values */
    SWEEP_UNIFORM,   /* uniform:LO:HI */
    SWEEP_NORMAL,    /* normal:MEAN:SD */
    SWEEP_LOGNORMAL, /* lognormal:MEDIAN:SIGMA, ln X ~ N(ln MEDIAN, SIGMA^2) */
} sweep_dist;

typedef struct sweep_var {
    char name[64];
    char spec[192]; /* the text after NAME= as given, for the record */
    sweep_dist dist;
    double a, b; /* LO, HI / MEAN, SD / MEDIAN, SIGMA */
    long n;      /* the grid's count */
} sweep_var;

typedef struct sweep_plan {
    int nvars;
    sweep_var vars[SWEEP_MAX_VARS];
    long ncases;
    bool sampled;            /* --sample: the values are in `samples` */
    unsigned long long seed; /* --seed */
    double *samples;         /* ncases * nvars, case-major, when sampled */
} sweep_plan;

/* Parses every --vary of a, and --sample/--seed; checks the names against s.
 * 0 or the reported exit code; free the plan with sweep_plan_free. */
int sweep_plan_parse(const cli_args *a, const lg_system *s, sweep_plan *p);
void sweep_plan_free(sweep_plan *p);
/* Case c's values (nvars) of the parameters, in the model's units. */
void sweep_plan_values(const sweep_plan *p, long c, double *out);

/* ---- the command of each case (sweep_case.c) ------------------------------ */
typedef enum sweep_kind { SWEEP_MODES, SWEEP_FLUTTER } sweep_kind;

typedef struct sweep_run {
    sweep_kind kind;
    char text[1024];                 /* --run as given */
    lg_flutter_run_opts flutter;     /* flutter's options */
    char speed_unit[32], theory[32]; /* what flutter's pointers point to */
    int nsets;                       /* --set inside --run: fixed overrides */
    char set_names[32][64];
    double set_values[32];
    char about[512]; /* modes --about, "" when none */
} sweep_run;

/* What one case gave. */
typedef struct sweep_result {
    long c;         /* the case number */
    int status;     /* an lg_status */
    double seconds; /* its time */
    int nvalues;
    double values[SWEEP_MAX_VALUES]; /* NaN: none (an empty field) */
    char message[SWEEP_MESSAGE_MAX]; /* the failure, "" when none */
} sweep_result;

/* Parses --run "COMMAND ARGS": 0 or the reported exit code. */
int sweep_run_parse(const char *text, sweep_run *r);
/* The number of result columns for a model of n coordinates. */
int sweep_run_ncolumns(const sweep_run *r, int ncoords);
/* Column k's name ("flutter_speed", "omega_3"), into buf. */
void sweep_run_column(const sweep_run *r, int k, char *buf, size_t size);

/* A worker: its own system (the API's threading rule), derived once. */
typedef struct sweep_worker {
    lg_system *s;
    const sweep_plan *plan;
    const sweep_run *run;
} sweep_worker;

/* Loads text as the model, applies --run's --set and derives. */
int sweep_worker_init(sweep_worker *w, const char *file, const char *text, size_t len,
                      const sweep_plan *plan, const sweep_run *run);
void sweep_worker_free(sweep_worker *w);
/* Runs the command once at the model's own values before any case: an
 * option the library refuses (a --theory, a --speed-unit, a model without
 * a lifting surface) is reported then, not in every row. */
int sweep_worker_probe(sweep_worker *w);
/* Runs case c: sets its parameters and runs the command; never fails as a
 * whole (a failing case is a result with its status). */
void sweep_worker_case(sweep_worker *w, long c, sweep_result *out);

/* ---- the output (sweep_file.c) --------------------------------------------- */
typedef struct sweep_sink {
    int fd;           /* where rows go (the file, or standard output) */
    const char *path; /* --out FILE, NULL: standard output */
    const sweep_plan *plan;
    int ncolumns;
    const char *columns[SWEEP_MAX_VALUES]; /* their names, for the summary */
    char column_names[SWEEP_MAX_VALUES][32];
    /* the summary of the cases run now */
    long written, failures;
    double seconds; /* the sum of the cases' times */
    double lowest[SWEEP_MAX_VALUES];
    long lowest_case[SWEEP_MAX_VALUES]; /* -1: no value yet */
    /* for --plot: every case's first result (NaN: none), from the file too */
    double *plot_y;
} sweep_sink;

/* The identity of a sweep: what --resume must find again. */
typedef struct sweep_identity {
    const char *model_path;
    unsigned long long model_hash;
    const char *run_text;
    const sweep_plan *plan;
} sweep_identity;

/* Opens the sink: standard output, or FILE (new, or with resume the
 * existing one after checking it is this sweep's; done[c] is set for each
 * case it holds).  0 or the reported exit code. */
int sweep_sink_open(sweep_sink *k, const char *path, bool resume, const sweep_identity *id,
                    const sweep_run *run, int ncolumns, unsigned char *done, long *ndone);
/* Writes one row (one write(2)) and counts it in the summary. */
int sweep_sink_put(sweep_sink *k, const sweep_result *r);
/* Keeps every case's first result for sweep_sink_plot (before open). */
int sweep_sink_keep_points(sweep_sink *k, long ncases);
/* The SVG of the first result against each varied parameter, whole or not
 * at all (outfile.h).  0 or the reported exit code. */
int sweep_sink_plot(const sweep_sink *k, const char *path, const char *title);
/* The summary on standard error; closes the file. */
void sweep_sink_close(sweep_sink *k, double wall_seconds, int jobs, long skipped);
/* FNV-1a, 64 bits: the model's identity in the record. */
unsigned long long sweep_hash(const char *text, size_t len);

/* ---- MPI (sweep_mpi.c) -------------------------------------------------------- */
/* Whether the process was started by mpirun (Open MPI or PMIx variables). */
bool sweep_mpi_launched(void);
/* The ranks in the job: 1 when not under MPI.  Initializes MPI once. */
int sweep_mpi_init(int *rank);
void sweep_mpi_finalize(void);
/* Rank 0's rc (its file opened or not) to every rank; rc when not under
 * MPI. */
int sweep_mpi_share(int rc);
/* The driver under MPI with size > 1: rank 0 hands out the cases still to
 * do (todo[0..ntodo)) and writes to k; the others compute.  0 or an exit
 * code. */
int sweep_mpi_run(int rank, int size, sweep_worker *w, const long *todo, long ntodo,
                  sweep_sink *k);
#endif
