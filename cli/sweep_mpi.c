/* sweep_mpi.c - a sweep over MPI ranks (see sweep.h).
 *
 * Rank 0 reads and writes the file, hands out the cases one at a time on
 * demand (cases differ in cost: a flutter case that finds no crossing
 * refines nothing) and computes cases itself between the messages, so that
 * `mpirun -np 2` uses both cores; ranks 1.. compute.  Each worker keeps
 * QUEUE cases in hand, so it never waits while rank 0 finishes a case of
 * its own before it answers.  A case is a message of one long (TAG_CASE;
 * -1: stop), a result the bytes of a sweep_result (TAG_RESULT): the ranks
 * are the same program on the same kind of machine.
 *
 * Every rank parses the options and derives the model itself (the plan,
 * the sample too, is the same from the same options), so nothing but case
 * numbers and results travels.  A rank that dies takes the job down with
 * it (mpirun's default); the rows rank 0 wrote stay, and --resume runs the
 * rest.
 *
 * Built without MPI (LG_WITH_MPI off), the same functions say so when the
 * program was started by mpirun with more than one rank, instead of every
 * rank running the whole sweep into one file.
 */
#define _POSIX_C_SOURCE 200809L
#include "sweep.h"

#include "report.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifdef LG_WITH_MPI
#include <dlfcn.h>
#include <mpi.h>
#include <stdio.h>
#endif

bool sweep_mpi_launched(void)
{
    return getenv("OMPI_COMM_WORLD_SIZE") || getenv("PMIX_RANK") || getenv("PMI_RANK");
}

#ifndef LG_WITH_MPI

int sweep_mpi_init(int *rank)
{
    *rank = 0;
    const char *n = getenv("OMPI_COMM_WORLD_SIZE");
    if (!n) n = getenv("PMI_SIZE");
    if (sweep_mpi_launched() && (!n || atoi(n) != 1))
        return -cli_fail(LG_ERR_USAGE,
                         "this lagrange was built without MPI (LG_WITH_MPI=OFF, or no MPI "
                         "found at configure): under mpirun each rank would run the whole "
                         "sweep. Rebuild with libopenmpi-dev installed, or run it without "
                         "mpirun (--jobs J for threads)");
    return 1;
}

void sweep_mpi_finalize(void) {}

int sweep_mpi_share(int rc) { return rc; }

int sweep_mpi_run(int rank, int size, sweep_worker *w, const long *todo, long ntodo,
                  sweep_sink *k)
{
    (void)rank, (void)size, (void)w, (void)todo, (void)ntodo, (void)k;
    return cli_fail(LG_ERR_USAGE, "built without MPI");
}

#else

enum { TAG_CASE = 1, TAG_RESULT = 2, QUEUE = 4 };

/* Open MPI is loaded when a sweep runs under mpirun, not linked: linking it
 * (libmpi, hwloc, libevent, PMIx) cost every run of every command 1.3 to
 * 1.9 ms of start-up (lagrange --version: 1.1 ms without it, 2.4 to 3.1
 * with it), as LAPACK would (src/num/lapack_load.c).  RTLD_GLOBAL: Open
 * MPI's own plugins, which it dlopens, resolve their symbols in libmpi. */
static struct {
    void *lib;
    int (*Init)(int *, char ***);
    int (*Finalize)(void);
    int (*Comm_rank)(MPI_Comm, int *);
    int (*Comm_size)(MPI_Comm, int *);
    int (*Bcast)(void *, int, MPI_Datatype, int, MPI_Comm);
    int (*Abort)(MPI_Comm, int);
    int (*Iprobe)(int, int, MPI_Comm, int *, MPI_Status *);
    int (*Send)(const void *, int, MPI_Datatype, int, int, MPI_Comm);
    int (*Recv)(void *, int, MPI_Datatype, int, int, MPI_Comm, MPI_Status *);
    MPI_Comm world;
    MPI_Datatype t_int, t_long, t_byte;
} mpi;

/* One symbol of the loaded library into *slot; false when it is missing. */
static bool bind(const char *name, void *slot)
{
    void *sym = dlsym(mpi.lib, name);
    memcpy(slot, &sym, sizeof sym); /* a data pointer into a function pointer */
    return sym != NULL;
}

static bool load_mpi(char *why, size_t n)
{
    mpi.lib = dlopen(LG_MPI_LIBRARY, RTLD_NOW | RTLD_GLOBAL);
    if (!mpi.lib) {
        snprintf(why, n, "cannot load %s (%s): install the Debian package libopenmpi-dev",
                 LG_MPI_LIBRARY, dlerror());
        return false;
    }
    static const char *const fns[] = {"MPI_Init",      "MPI_Finalize", "MPI_Comm_rank",
                                      "MPI_Comm_size", "MPI_Bcast",    "MPI_Abort",
                                      "MPI_Iprobe",    "MPI_Send",     "MPI_Recv"};
    void *slots[] = {&mpi.Init,  &mpi.Finalize, &mpi.Comm_rank, &mpi.Comm_size, &mpi.Bcast,
                     &mpi.Abort, &mpi.Iprobe,   &mpi.Send,      &mpi.Recv};
    for (size_t i = 0; i < sizeof fns / sizeof fns[0]; i++)
        if (!bind(fns[i], slots[i])) {
            snprintf(why, n, "%s lacks %s", LG_MPI_LIBRARY, fns[i]);
            return false;
        }
#ifdef OPEN_MPI /* the predefined handles are the addresses of these objects */
    mpi.world = (MPI_Comm)dlsym(mpi.lib, "ompi_mpi_comm_world");
    mpi.t_int = (MPI_Datatype)dlsym(mpi.lib, "ompi_mpi_int");
    mpi.t_long = (MPI_Datatype)dlsym(mpi.lib, "ompi_mpi_long");
    mpi.t_byte = (MPI_Datatype)dlsym(mpi.lib, "ompi_mpi_byte");
    if (!mpi.world || !mpi.t_int || !mpi.t_long || !mpi.t_byte) {
        snprintf(why, n, "%s lacks Open MPI's predefined handles", LG_MPI_LIBRARY);
        return false;
    }
#else           /* MPICH and its kin: the handles are constants */
    mpi.world = MPI_COMM_WORLD;
    mpi.t_int = MPI_INT;
    mpi.t_long = MPI_LONG;
    mpi.t_byte = MPI_BYTE;
#endif
    return true;
}

static bool initialized;

int sweep_mpi_init(int *rank)
{
    *rank = 0;
    if (!sweep_mpi_launched()) return 1; /* serial: no MPI_Init, no MPI start-up cost */
    char why[600];
    if (!load_mpi(why, sizeof why)) return -cli_fail(LG_ERR_IO, "MPI: %s", why);
    if (mpi.Init(NULL, NULL) != MPI_SUCCESS) return -cli_fail(LG_ERR_IO, "MPI_Init failed");
    initialized = true;
    int size;
    mpi.Comm_rank(mpi.world, rank);
    mpi.Comm_size(mpi.world, &size);
    return size;
}

void sweep_mpi_finalize(void)
{
    if (initialized) mpi.Finalize();
    initialized = false;
}

int sweep_mpi_share(int rc)
{
    if (!initialized) return rc;
    int mine = rc;
    mpi.Bcast(&rc, 1, mpi.t_int, 0, mpi.world);
    if (mine && !rc) mpi.Abort(mpi.world, mine); /* rank 0 would wait for it */
    return rc;
}

/* Waits for a message by probing and sleeping 0.2 ms between probes: a
 * blocking receive of Open MPI spins, and on a node with more ranks than
 * free cores (a shared node, --oversubscribe) the spinning rank takes the
 * core from one that computes.  0.2 ms is a few percent of a case. */
static void wait_message(int source, int tag, MPI_Status *st)
{
    const struct timespec pause = {0, 200000};
    for (int flag = 0;;) {
        mpi.Iprobe(source, tag, mpi.world, &flag, st);
        if (flag) return;
        nanosleep(&pause, NULL);
    }
}

static void send_case(int to, long c) { mpi.Send(&c, 1, mpi.t_long, to, TAG_CASE, mpi.world); }

static void compute(sweep_worker *w)
{
    for (;;) {
        long c;
        MPI_Status st;
        wait_message(0, TAG_CASE, &st);
        mpi.Recv(&c, 1, mpi.t_long, 0, TAG_CASE, mpi.world, MPI_STATUS_IGNORE);
        if (c < 0) return;
        sweep_result r;
        sweep_worker_case(w, c, &r);
        mpi.Send(&r, (int)sizeof r, mpi.t_byte, 0, TAG_RESULT, mpi.world);
    }
}

typedef struct master {
    const long *todo;
    long ntodo, next, pending;
    int size;
    int *queued; /* cases in hand per rank */
    sweep_sink *k;
    int rc;
} master;

/* The next case to `to`, or the stop when none is left and it holds none. */
static void hand_out(master *m, int to)
{
    if (m->next < m->ntodo && m->rc == 0) {
        send_case(to, m->todo[m->next++]);
        m->queued[to]++;
        m->pending++;
    } else if (m->queued[to] == 0) {
        send_case(to, -1);
        m->queued[to] = -1; /* stopped */
    }
}

static void receive(master *m, bool wait)
{
    for (;;) {
        int flag = 1;
        MPI_Status st;
        if (wait) wait_message(MPI_ANY_SOURCE, TAG_RESULT, &st);
        else mpi.Iprobe(MPI_ANY_SOURCE, TAG_RESULT, mpi.world, &flag, &st);
        if (!flag) return;
        sweep_result r;
        mpi.Recv(&r, (int)sizeof r, mpi.t_byte, MPI_ANY_SOURCE, TAG_RESULT, mpi.world, &st);
        m->queued[st.MPI_SOURCE]--;
        m->pending--;
        if (m->rc == 0) m->rc = sweep_sink_put(m->k, &r);
        hand_out(m, st.MPI_SOURCE);
        if (wait) return;
    }
}

static int lead(sweep_worker *w, const long *todo, long ntodo, int size, sweep_sink *k)
{
    master m = {todo, ntodo, 0, 0, size, calloc((size_t)size, sizeof(int)), k, 0};
    if (!m.queued) mpi.Abort(mpi.world, LG_ERR_NOMEM);
    for (int q = 0; q < QUEUE; q++)
        for (int to = 1; to < size; to++)
            if (q == 0 || m.queued[to] > 0) hand_out(&m, to);
    while (m.pending > 0 || (m.next < m.ntodo && m.rc == 0)) {
        receive(&m, false);
        if (m.next < m.ntodo && m.rc == 0) { /* one of its own between the messages */
            sweep_result r;
            sweep_worker_case(w, m.todo[m.next++], &r);
            m.rc = sweep_sink_put(k, &r);
        } else if (m.pending > 0) {
            receive(&m, true);
        }
    }
    for (int to = 1; to < size; to++)
        if (m.queued[to] == 0) send_case(to, -1);
    free(m.queued);
    return m.rc;
}

int sweep_mpi_run(int rank, int size, sweep_worker *w, const long *todo, long ntodo,
                  sweep_sink *k)
{
    if (rank != 0) {
        compute(w);
        return 0;
    }
    return lead(w, todo, ntodo, size, k);
}

#endif
