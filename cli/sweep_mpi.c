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
#include <mpi.h>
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

static bool initialized;

int sweep_mpi_init(int *rank)
{
    *rank = 0;
    if (!sweep_mpi_launched()) return 1; /* serial: no MPI_Init, no MPI start-up cost */
    if (MPI_Init(NULL, NULL) != MPI_SUCCESS) return -cli_fail(LG_ERR_IO, "MPI_Init failed");
    initialized = true;
    int size;
    MPI_Comm_rank(MPI_COMM_WORLD, rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    return size;
}

void sweep_mpi_finalize(void)
{
    if (initialized) MPI_Finalize();
    initialized = false;
}

int sweep_mpi_share(int rc)
{
    if (!initialized) return rc;
    int mine = rc;
    MPI_Bcast(&rc, 1, MPI_INT, 0, MPI_COMM_WORLD);
    if (mine && !rc) MPI_Abort(MPI_COMM_WORLD, mine); /* rank 0 would wait for it */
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
        MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, st);
        if (flag) return;
        nanosleep(&pause, NULL);
    }
}

static void send_case(int to, long c)
{
    MPI_Send(&c, 1, MPI_LONG, to, TAG_CASE, MPI_COMM_WORLD);
}

static void compute(sweep_worker *w)
{
    for (;;) {
        long c;
        MPI_Status st;
        wait_message(0, TAG_CASE, &st);
        MPI_Recv(&c, 1, MPI_LONG, 0, TAG_CASE, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (c < 0) return;
        sweep_result r;
        sweep_worker_case(w, c, &r);
        MPI_Send(&r, (int)sizeof r, MPI_BYTE, 0, TAG_RESULT, MPI_COMM_WORLD);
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
        else MPI_Iprobe(MPI_ANY_SOURCE, TAG_RESULT, MPI_COMM_WORLD, &flag, &st);
        if (!flag) return;
        sweep_result r;
        MPI_Recv(&r, (int)sizeof r, MPI_BYTE, MPI_ANY_SOURCE, TAG_RESULT, MPI_COMM_WORLD, &st);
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
    if (!m.queued) MPI_Abort(MPI_COMM_WORLD, LG_ERR_NOMEM);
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
