"""What the benchmark scripts share: where things are, timing a command,
running a peer script, and printing a table.

Environment (all optional):
  SRCDIR      the project root (default: the folder above bench/)
  LAGRANGE    the program (default: $SRCDIR/build/lagrange)
  PEER_BENCH  the peers' folder (default: $SRCDIR/../shared/peer-bench, else
              /work/shared/peer-bench)
  PEER_OUT    where the peers write JSON (default: $SRCDIR/bench/peer-results,
              git-ignored)
  BENCH_WORK  scratch folder for models and builds (default: a new folder
              under /tmp, removed at the end)
  BENCH_QUICK 1 = a quick check (fewer and smaller peer cases)
  PYTHON      the interpreter for the peers (default /usr/bin/python3, which
              has SymPy/SciPy; pyenv's python3 does not)
"""
import atexit
import json
import math
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SRCDIR = os.path.abspath(os.environ.get("SRCDIR", os.path.dirname(HERE)))
LAGRANGE = os.path.abspath(os.environ.get("LAGRANGE",
                                          os.path.join(SRCDIR, "build", "lagrange")))
PYTHON = os.environ.get("PYTHON", "/usr/bin/python3")
QUICK = os.environ.get("BENCH_QUICK", "0") not in ("", "0")


def _peer_dir():
    if os.environ.get("PEER_BENCH"):
        return os.path.abspath(os.environ["PEER_BENCH"])
    beside = os.path.join(os.path.dirname(SRCDIR), "shared", "peer-bench")
    return beside if os.path.isdir(beside) else "/work/shared/peer-bench"


PEER_DIR = _peer_dir()
PEER_OUT = os.path.abspath(os.environ.get("PEER_OUT",
                                          os.path.join(SRCDIR, "bench", "peer-results")))


def work_dir():
    """The scratch folder (made once; a temporary one is removed at exit)."""
    if os.environ.get("BENCH_WORK"):
        path = os.path.abspath(os.environ["BENCH_WORK"])
        os.makedirs(path, exist_ok=True)
        return path
    path = tempfile.mkdtemp(prefix="lagrange-bench-")
    atexit.register(shutil.rmtree, path, True)
    os.environ["BENCH_WORK"] = path     # so the same process reuses it
    return path


def require_program():
    if not os.access(LAGRANGE, os.X_OK):
        sys.exit(f"bench: {LAGRANGE} is not an executable (build it with `make`, "
                 "or set LAGRANGE)")


def have_peers():
    return os.path.isfile(os.path.join(PEER_DIR, "README.md"))


def peer_env():
    env = dict(os.environ)
    env["PEER_OUT"] = PEER_OUT
    os.makedirs(PEER_OUT, exist_ok=True)
    return env


def forget_peer_result(name):
    """Peers merge into their JSON; start clean so no stale case is read."""
    path = os.path.join(PEER_OUT, name)
    if os.path.exists(path):
        os.remove(path)
    return path


def run_peer(script, args, timeout=None):
    """Runs a peer script, its output indented under ours; True on success."""
    cmd = [PYTHON, os.path.join(PEER_DIR, script)] + list(args)
    print(f"  $ {os.path.basename(PYTHON)} {script} {' '.join(args)}", flush=True)
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True, env=peer_env(), cwd=PEER_OUT)
    for line in p.stdout:
        print("    | " + line.rstrip(), flush=True)
    rc = p.wait(timeout=timeout)
    if rc != 0:
        print(f"  (peer {script} exited with status {rc})", flush=True)
    return rc == 0


def result_path(name):
    """Where a benchmark script writes its own JSON (in PEER_OUT)."""
    os.makedirs(PEER_OUT, exist_ok=True)
    return os.path.join(PEER_OUT, name)


def load_json(path):
    if not os.path.exists(path):
        return None
    with open(path) as fh:
        return json.load(fh)


class CommandFailed(Exception):
    pass


def run_once(argv, stdout=subprocess.DEVNULL):
    """Wall seconds of one run; CommandFailed with its stderr on a failure."""
    t0 = time.perf_counter()
    p = subprocess.run(argv, stdout=stdout, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise CommandFailed(f"exit {p.returncode}: {p.stderr.strip()[:300]}")
    return wall


def median_wall(argv, reps):
    """(median, all) wall seconds of reps runs with stdout to /dev/null."""
    walls = [run_once(argv) for _ in range(reps)]
    return statistics.median(walls), walls


def median_wall_cpu(argv, reps):
    """(median wall, median user+system CPU) seconds of reps runs.  On a
    shared machine the CPU time shows what waiting for a core adds to the
    wall time."""
    walls, cpus = [], []
    for _ in range(reps):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        walls.append(run_once(argv))
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return statistics.median(walls), statistics.median(cpus)


def capture(argv):
    p = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        raise CommandFailed(f"exit {p.returncode}: {p.stderr.strip()[:300]}")
    return p.stdout


def loglog_slope(xs, ys):
    """Least-squares slope of log y against log x (None with < 2 points)."""
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x > 0 and y and y > 0]
    if len(pts) < 2:
        return None
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx


def fmt(v, spec):
    """A table cell: '-' for a missing value, else v formatted by spec."""
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if isinstance(v, str):
        return v
    return format(v, spec)


def ratio(a, b):
    return a / b if a is not None and b not in (None, 0) else None


def print_table(headers, rows, widths):
    line = " ".join(h.rjust(w) for h, w in zip(headers, widths))
    print(line)
    print("-" * len(line))
    for r in rows:
        print(" ".join(str(c).rjust(w) for c, w in zip(r, widths)), flush=True)


def banner(title):
    print()
    print("=" * 78)
    print(title)
    print("=" * 78, flush=True)


def machine_note():
    try:
        load = os.getloadavg()
        load_s = f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}"
    except OSError:
        load_s = "load average unknown"
    print(f"machine: {os.cpu_count()} cores, {load_s}; program {LAGRANGE}")
    print(f"peers: {PEER_DIR if have_peers() else '(not found)'}; PEER_OUT {PEER_OUT}"
          + ("; BENCH_QUICK=1" if QUICK else ""), flush=True)


def gen_models(kind, ns):
    """Writes the models into the work folder; {n: path}."""
    sys.path.insert(0, HERE)
    import gen_models as gm
    make = gm.KINDS[kind]
    out = {}
    for n in ns:
        path = os.path.join(work_dir(), f"{kind}_{n}.lg")
        with open(path, "w") as fh:
            fh.write(make(n))
        out[n] = path
    return out
