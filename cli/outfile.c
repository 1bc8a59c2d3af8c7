/* outfile.c - output files written whole or not at all (see outfile.h).
 *
 * Why each rule:
 *   - a temporary of its own (mkstemp), not PATH.partial: two runs writing
 *     one file truncated and interleaved each other's PATH.partial;
 *   - links resolved: renaming over a link replaced the link itself (as
 *     root, `--csv /dev/stdout` turned /dev/stdout into a regular file);
 *     the temporary goes beside the target so the rename stays atomic;
 *   - /dev/ and /proc/ in place: /dev/stdout -> /proc/self/fd/1 -> the
 *     shell's redirection, which must receive the text, not be replaced;
 *   - the signal handler only unlinks (async-signal-safe) the registered
 *     temporaries and re-raises the signal with its default action. */
#define _POSIX_C_SOURCE 200809L
#include "outfile.h"

#include "report.h"

#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- the temporaries a signal must remove ------------------------------------ */

enum { MAX_TEMPS = 4 };
static char temp_paths[MAX_TEMPS][CLI_OUTFILE_PATH_MAX];
static volatile sig_atomic_t temp_live[MAX_TEMPS];
static const int fatal_signals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};

static void on_fatal_signal(int sig)
{
    for (int i = 0; i < MAX_TEMPS; i++)
        if (temp_live[i]) unlink(temp_paths[i]);
    signal(sig, SIG_DFL);
    raise(sig);
}

static void install_handlers(void)
{
    static bool installed;
    if (installed) return;
    installed = true;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_fatal_signal;
    sigemptyset(&sa.sa_mask);
    for (size_t i = 0; i < sizeof fatal_signals / sizeof fatal_signals[0]; i++) {
        struct sigaction old;
        /* a signal the parent set to be ignored (nohup) stays ignored */
        if (sigaction(fatal_signals[i], NULL, &old) == 0 && old.sa_handler == SIG_IGN)
            continue;
        sigaction(fatal_signals[i], &sa, NULL);
    }
}

/* Registers (live) or forgets (!live) a temporary; signals are blocked
 * meanwhile so the handler never sees half a path. */
static void track_temp(const char *path, bool live)
{
    sigset_t all, old;
    sigfillset(&all);
    sigprocmask(SIG_BLOCK, &all, &old);
    for (int i = 0; i < MAX_TEMPS; i++) {
        if (live && !temp_live[i]) {
            snprintf(temp_paths[i], sizeof temp_paths[i], "%s", path);
            temp_live[i] = 1;
            break;
        }
        if (!live && temp_live[i] && strcmp(temp_paths[i], path) == 0) {
            temp_live[i] = 0;
            break;
        }
    }
    sigprocmask(SIG_SETMASK, &old, NULL);
}

/* ---- where the text goes ----------------------------------------------------- */

static bool under_dev_or_proc(const char *p)
{
    return strncmp(p, "/dev/", 5) == 0 || strncmp(p, "/proc/", 6) == 0;
}

/* The file a path names: the path itself unless it is a link; a link is
 * followed hop by hop (its text relative to the link's directory, at most
 * 40 hops, as the kernel allows), so that a hop through /dev/ or /proc/
 * (/dev/stdout -> /proc/self/fd/1 -> the shell's redirection) is seen:
 * *special is then set, and the text must go in place.  False when the
 * result does not fit or the links loop. */
static bool resolve(const char *path, char out[CLI_OUTFILE_PATH_MAX], bool *special)
{
    char buf[PATH_MAX];
    *special = under_dev_or_proc(path);
    if (snprintf(out, CLI_OUTFILE_PATH_MAX, "%s", path) >= CLI_OUTFILE_PATH_MAX) return false;
    for (int hops = 0; hops < 40; hops++) {
        struct stat sb;
        if (lstat(out, &sb) != 0 || !S_ISLNK(sb.st_mode)) return true;
        ssize_t n = readlink(out, buf, sizeof buf - 1);
        if (n < 0) return true;
        buf[n] = '\0';
        char *slash = strrchr(out, '/');
        size_t dir = buf[0] == '/' || !slash ? 0 : (size_t)(slash - out) + 1;
        if (dir + (size_t)n >= CLI_OUTFILE_PATH_MAX) return false;
        memmove(out + dir, buf, (size_t)n + 1);
        *special = *special || under_dev_or_proc(out);
    }
    return false;
}

/* The temporary beside target: DIR/.NAME.XXXXXX, created by mkstemp with
 * the mode a new file would get (or the target's, when it exists). */
static int make_temp(cli_outfile *o)
{
    const char *slash = strrchr(o->target, '/');
    size_t dir = slash ? (size_t)(slash - o->target) + 1 : 0;
    int len = snprintf(o->temp, sizeof o->temp, "%.*s.%s.XXXXXX", (int)dir, o->target,
                       o->target + dir);
    if (len < 0 || (size_t)len >= sizeof o->temp) return -1;
    int fd = mkstemp(o->temp);
    if (fd < 0) return -1;
    struct stat sb;
    mode_t mode;
    if (stat(o->target, &sb) == 0) {
        mode = sb.st_mode & 07777;
    } else {
        mode_t mask = umask(0);
        umask(mask);
        mode = 0666 & ~mask;
    }
    (void)fchmod(fd, mode); /* on failure mkstemp's 0600 stays: only less open */
    return fd;
}

static struct stat protected_file;
static bool protecting;

void cli_outfile_protect(const char *input_path)
{
    protecting = input_path && stat(input_path, &protected_file) == 0;
}

static bool is_protected(const char *target)
{
    struct stat sb;
    return protecting && stat(target, &sb) == 0 && sb.st_dev == protected_file.st_dev &&
           sb.st_ino == protected_file.st_ino;
}

int cli_outfile_open(cli_outfile *o, const char *path)
{
    memset(o, 0, sizeof *o);
    o->path = path;
    if (!path[0]) return cli_fail(LG_ERR_USAGE, "an output file's name is empty");
    bool special;
    if (!resolve(path, o->target, &special))
        return cli_fail(LG_ERR_USAGE, "the file name '%s' is too long, or its links loop",
                        path);
    if (is_protected(o->target))
        return cli_fail(LG_ERR_USAGE, "%s is the model being read: write the output elsewhere",
                        path);
    struct stat sb;
    o->in_place = special || (stat(o->target, &sb) == 0 && !S_ISREG(sb.st_mode));
    int len = snprintf(o->partial, sizeof o->partial, "%s.partial", o->target);
    if (len < 0 || (size_t)len >= sizeof o->partial)
        return cli_fail(LG_ERR_USAGE, "the file name '%s' is too long", path);
    if (o->in_place) {
        o->f = fopen(path, "w");
        if (!o->f) return cli_fail(LG_ERR_IO, "cannot write %s: %s", path, strerror(errno));
        return 0;
    }
    install_handlers();
    int fd = make_temp(o);
    if (fd < 0)
        return cli_fail(LG_ERR_IO, "cannot write %s (a temporary beside it: %s)", path,
                        strerror(errno));
    track_temp(o->temp, true);
    o->f = fdopen(fd, "w");
    if (!o->f) {
        close(fd);
        unlink(o->temp);
        track_temp(o->temp, false);
        return cli_fail(LG_ERR_IO, "cannot write %s", path);
    }
    return 0;
}

lg_status cli_outfile_close(cli_outfile *o, lg_status st, bool keep_partial)
{
    bool closed = fclose(o->f) == 0;
    o->f = NULL;
    if (o->in_place) {
        if (st == LG_OK && !closed) {
            fprintf(stderr, "lagrange: cannot write %s\n", o->path);
            st = LG_ERR_IO;
        }
        return st;
    }
    if (st == LG_OK && (!closed || rename(o->temp, o->target) != 0)) {
        fprintf(stderr, "lagrange: cannot write %s\n", o->path);
        st = LG_ERR_IO;
    }
    if (st != LG_OK) {
        if (!(keep_partial && closed && rename(o->temp, o->partial) == 0)) unlink(o->temp);
    }
    track_temp(o->temp, false);
    return st;
}
