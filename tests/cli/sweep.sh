#!/usr/bin/env bash
# sweep.sh - `lagrange sweep` (issue 22): the cases, their rows, resuming,
# threads and MPI.
#
#   - the grid (the last --vary fastest) of a two-mass chain: omega_1,2 =
#     sqrt(k/m (3 -+ sqrt 5)/2) in every row, to 1e-10; a case whose value
#     makes a parameter non-finite is a row with its status, and the sweep
#     goes on;
#   - the Goland wing: divergence_speed in every row equals the torsion
#     closed form sqrt(2 q_D / rho), q_D = pi^2 GJ / (4 e c 2 pi l^2), to
#     1e-6, and a row equals `lagrange flutter --set ...` of that case;
#   - a parameter set after deriving (the sweep) gives what --set before
#     it gives (flutter and modes), for every parameter of the Goland wing,
#     its length, chord and axis too, to 1e-12;
#   - the sampler: the same --seed gives the same rows, another seed other
#     values; Latin hypercube: each of the N strata of equal probability
#     (by the uniform, normal and log-normal CDFs, from math.erf) holds
#     exactly one case;
#   - --resume after SIGTERM mid-sweep: whole rows only, then every case
#     exactly once, the rows those of an uninterrupted run; --resume of a
#     file from another sweep (model, --run, --vary) is refused, saying
#     which, and the file is left as it was; an existing FILE without
#     --resume is refused;
#   - --jobs 2 writes the serial sweep's rows; under mpirun -np 3 too, and
#     a rank killed mid-sweep is completed by --resume (skipped, and said,
#     when there is no mpirun or the build has no MPI);
#   - --plot draws a panel per varied parameter with a point per case;
#   - bad --vary and --run: exit 2 before any case, nothing written.
set -u
. "$(dirname "$0")/lib/common.bash"
exec "$PYTHON" - <<'PY'
import csv, hashlib, io, json, math, os, shutil, signal, subprocess, time
from lgcheck import Checker, example, run, tmpfile, LAGRANGE, TMP

c = Checker()
env = dict(os.environ, OPENBLAS_NUM_THREADS="1")

CHAIN = tmpfile("chain.lgr", """param m = 1 [kg], k = 4 [N/m]
param kk = 1/(k - 2) [N/m]
coord x1 [m], x2 [m]
kinetic 1/2*m*x1'^2 + 1/2*m*x2'^2
potential 1/2*k*x1^2 + 1/2*k*(x2 - x1)^2
""")
GOLAND = example("goland_wing.lgr")
FLUTTER = "flutter --speeds 100:300:21"


def rows_of(text):
    r = list(csv.reader(io.StringIO(text)))
    return r[0], r[1:]


def sweep(args, timeout=300):
    p = subprocess.run([LAGRANGE, "sweep"] + args, capture_output=True, text=True,
                       timeout=timeout, env=env)
    return p.returncode, p.stdout, p.stderr


def by_case(rows):
    return sorted(rows, key=lambda r: int(r[0]))


def md5(path):
    with open(path, "rb") as f:
        return hashlib.md5(f.read()).hexdigest()


def read(path):
    with open(path) as f:
        return f.read()


# ---- the grid -------------------------------------------------------------------
rc, out, err = sweep([CHAIN, "--vary", "k=1:3:3", "--vary", "m=1:2:2", "--run", "modes"])
c.check("grid: exit 0 with a failing case", rc == 0, err)
head, rows = rows_of(out)
c.check("grid: header", head == ["case", "k", "m", "status", "omega_1", "omega_2"], repr(head))
c.check("grid: 6 rows", len(rows) == 6, out)
want = [(k, m) for k in (1.0, 2.0, 3.0) for m in (1.0, 2.0)]
for r in rows:
    i = int(r[0])
    k, m = want[i]
    c.check("grid: case %d is k=%g m=%g (the last fastest)" % (i, k, m),
            float(r[1]) == k and float(r[2]) == m, repr(r))
    if k == 2.0:
        c.check("grid: case %d fails (kk = 1/(k - 2)) with its status" % i,
                r[3].startswith("usage: ") and "kk" in r[3] and r[4] == r[5] == "", repr(r))
        continue
    c.check("grid: case %d ok" % i, r[3] == "ok", repr(r))
    lo = math.sqrt(k / m * (3 - math.sqrt(5)) / 2)
    hi = math.sqrt(k / m * (3 + math.sqrt(5)) / 2)
    c.rel("grid: case %d omega_1" % i, float(r[4]), lo, 1e-10)
    c.rel("grid: case %d omega_2" % i, float(r[5]), hi, 1e-10)
c.check("grid: the summary counts the failure", "(2 failed)" in err, err)

# ---- flutter: divergence against its closed form ----------------------------------
LBF, FT, SLUG = 4.4482216152605, 0.3048, 14.593902937206364
rc, out, err = sweep([GOLAND, "--vary", "GJ=2e6:3e6:3", "--vary", "rho=0.002:0.0025:2",
                      "--run", FLUTTER])
head, rows = rows_of(out)
c.check("flutter: header", head == ["case", "GJ", "rho", "status", "flutter_speed",
                                    "flutter_omega", "flutter_k", "divergence_speed"],
        repr(head))
c.check("flutter: 6 rows, ok", rc == 0 and len(rows) == 6 and all(r[3] == "ok" for r in rows),
        err)
l, b, a = 20 * FT, 3 * FT, -0.34
e, chord = b * (a + 0.5), 2 * b
for r in rows:
    gj, rho = float(r[1]) * LBF * FT * FT, float(r[2]) * SLUG / FT ** 3
    qd = math.pi ** 2 * gj / (4 * e * chord * 2 * math.pi * l * l)
    c.rel("flutter: case %s divergence_speed = sqrt(2 q_D/rho)" % r[0], float(r[7]),
          math.sqrt(2 * qd / rho), 1e-6)
r = by_case(rows)[3]
p = run(["flutter", GOLAND, "--speeds", "100:300:21", "--json", "--set", "GJ=" + r[1],
         "--set", "rho=" + r[2]])
if c.check("flutter: lagrange flutter --set of case 3 runs", p.rc == 0, p.describe()):
    j = json.loads(p.out)
    c.rel("flutter: case 3's flutter_speed is flutter's", float(r[4]), j["flutter"]["speed"],
          1e-12)

# ---- a set after deriving is --set before it: every Goland parameter, geometry too -----
for name, spec in [("l", "18:22:2"), ("b", "2.5:3.5:2"), ("a", "-0.4:-0.3:2"),
                   ("d", "0.4:0.8:2"), ("m", "0.7:0.8:2"), ("Ia", "1.8:2.1:2"),
                   ("EI", "20e6:27e6:2"), ("GJ", "2e6:3e6:2"), ("rho", "0.002:0.0025:2")]:
    rc, out, err = sweep([GOLAND, "--vary", "%s=%s" % (name, spec), "--run", FLUTTER])
    _, rows = rows_of(out)
    last = by_case(rows)[-1] if rc == 0 and rows else None
    p = run(["flutter", GOLAND, "--speeds", "100:300:21", "--json", "--set",
             "%s=%s" % (name, last[1] if last else "1")])
    if c.check("set after derive: %s: the sweep and flutter --set run" % name,
               last is not None and p.rc == 0, err + p.err):
        j = json.loads(p.out)
        c.vec("set after derive: %s: flutter speed, omega, k, divergence" % name,
              [float(v) for v in last[3:7]],
              [j["flutter"]["speed"], j["flutter"]["omega"], j["flutter"]["k"],
               j["divergence"]["speed"]], 1e-12)
rc, out, err = sweep([GOLAND, "--vary", "l=18:22:2", "--run", "modes"])
_, rows = rows_of(out)
p = run(["modes", GOLAND, "--json", "--set", "l=22"])
if c.check("set after derive: modes with l varied", rc == 0 and p.rc == 0, err + p.err):
    c.vec("set after derive: modes: omega_1..6 of l = 22 are modes --set l=22's",
          [float(v) for v in by_case(rows)[-1][3:9]],
          [m["omega"] for m in json.loads(p.out)["modes"]], 1e-12)

# ---- --plot: the first result against each varied parameter --------------------------
svg = os.path.join(TMP, "sweep.svg")
rc, out, err = sweep([GOLAND, "--vary", "GJ=2e6:3e6:3", "--vary", "rho=0.002:0.0025:2",
                      "--run", FLUTTER, "--plot", svg])
text = read(svg) if os.path.exists(svg) else ""
c.check("--plot: one panel per varied parameter, a point per case in each",
        rc == 0 and text.count('class="panel"') == 2 and text.count('class="point"') == 12,
        err)

# ---- the sampler --------------------------------------------------------------------
N = 200
SAMPLE = [CHAIN, "--sample", str(N), "--vary", "k=uniform:3:5", "--vary", "m=normal:1:0.1",
          "--run", "modes"]
rc1, out1, _ = sweep(SAMPLE + ["--seed", "7"])
rc2, out2, _ = sweep(SAMPLE + ["--seed", "7"])
rc3, out3, _ = sweep(SAMPLE + ["--seed", "8"])
c.check("sample: the same seed, the same rows", rc1 == rc2 == 0 and out1 == out2)
c.check("sample: another seed, other values", rc3 == 0 and out3 != out1)
_, rows = rows_of(out1)
c.check("sample: N rows, all ok", len(rows) == N and all(r[3] == "ok" for r in rows))
phi = lambda z: 0.5 * (1 + math.erf(z / math.sqrt(2)))
def strata(u):
    return sorted(min(int(x * N), N - 1) for x in u) == list(range(N))
c.check("sample: uniform k, one case per stratum",
        strata([(float(r[1]) - 3) / 2 for r in rows]))
c.check("sample: normal m, one case per stratum of the CDF",
        strata([phi((float(r[2]) - 1) / 0.1) for r in rows]))
for r in rows[:20]:
    k, m = float(r[1]), float(r[2])
    c.rel("sample: case %s omega_1" % r[0], float(r[4]),
          math.sqrt(k / m * (3 - math.sqrt(5)) / 2), 1e-10)
rc, out, _ = sweep([CHAIN, "--sample", str(N), "--vary", "k=lognormal:4:0.3", "--run", "modes"])
_, rows = rows_of(out)
c.check("sample: log-normal k, one case per stratum of the CDF",
        rc == 0 and strata([phi(math.log(float(r[1]) / 4) / 0.3) for r in rows]))

# ---- the reference for the rest: a serial run to a file --------------------------------
BIG = [GOLAND, "--vary", "EI=20e6:27e6:8", "--vary", "GJ=2e6:3e6:5", "--vary",
       "rho=0.002:0.0025:4", "--run", FLUTTER]
NBIG = 160
ref = os.path.join(TMP, "ref.csv")
rc, _, err = sweep(BIG + ["--out", ref])
ref_head, ref_rows = rows_of(read(ref))
ref_rows = by_case(ref_rows)
c.check("serial: %d rows in FILE" % NBIG, rc == 0 and len(ref_rows) == NBIG, err)
c.check("serial: FILE.sweep records the sweep",
        "run " + FLUTTER in read(ref + ".sweep") and "vary GJ=2e6:3e6:5" in read(ref + ".sweep"))


def complete(path, name):
    """Whole rows only, each case once, then equal to the reference."""
    text = read(path)
    c.check(name + ": the file ends with a whole row", text.endswith("\n"))
    head, rows = rows_of(text)
    cases = [int(r[0]) for r in rows]
    c.check(name + ": every case exactly once", sorted(cases) == list(range(NBIG)),
            "%d rows, %d distinct" % (len(cases), len(set(cases))))
    c.check(name + ": the rows of the serial sweep", head == ref_head and
            by_case(rows) == ref_rows)


def interrupt(cmd, path, min_rows, kill):
    """Starts cmd, waits for min_rows rows in path, then kill(proc)."""
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None:
        if os.path.exists(path) and read(path).count("\n") > min_rows:
            break
        time.sleep(0.02)
    running = proc.poll() is None
    if running:
        kill(proc)
    proc.wait(timeout=60)
    return running


# ---- --jobs 2 ------------------------------------------------------------------------
path = os.path.join(TMP, "jobs.csv")
rc, _, err = sweep(BIG + ["--out", path, "--jobs", "2"])
c.check("--jobs 2: exit 0", rc == 0, err)
complete(path, "--jobs 2")

# ---- resume after SIGTERM -----------------------------------------------------------
path = os.path.join(TMP, "term.csv")
hit = interrupt([LAGRANGE, "sweep"] + BIG + ["--out", path], path, 5,
                lambda p: p.send_signal(signal.SIGTERM))
c.check("SIGTERM: it was stopped mid-sweep", hit)
text = read(path)
done = text.count("\n") - 1
head, rows = rows_of(text)
c.check("SIGTERM: whole rows only", text.endswith("\n") and
        all(len(r) == len(ref_head) for r in rows))
c.check("SIGTERM: the rows so far are the reference's",
        all(r == ref_rows[int(r[0])] for r in rows))
rc, _, err = sweep(BIG + ["--out", path, "--resume"])
c.check("--resume: exit 0", rc == 0, err)
c.check("--resume: it ran only the missing cases",
        "%d run now" % (NBIG - done) in err and "%d already in the file" % done in err, err)
complete(path, "--resume")
rc, _, err = sweep(BIG + ["--out", path, "--resume"])
c.check("--resume of a finished sweep runs nothing", rc == 0 and "0 run now" in err, err)

# ---- --resume of another sweep, an existing FILE ----------------------------------------
before = md5(path)
other_model = tmpfile("goland2.lgr", read(GOLAND) + "\n# changed\n")
for what, args, says in [
        ("the model", [other_model] + BIG[1:], "the model's text differs"),
        ("--run", BIG[:-1] + ["flutter --speeds 100:300:22"], "the --run command differs"),
        ("--vary", BIG[:2] + ["EI=20e6:28e6:8"] + BIG[3:], "the --vary parameters")]:
    rc, out, err = sweep(args + ["--out", path, "--resume"])
    c.check("--resume with another %s: refused, saying so" % what,
            rc == 2 and says in err and out == "", err)
c.check("--resume refused: the file is as it was", md5(path) == before)
rc, _, err = sweep(BIG + ["--out", path])
c.check("an existing FILE without --resume: refused", rc == 2 and "--resume" in err, err)
c.check("... and the file is as it was", md5(path) == before)

# ---- bad --vary and --run ------------------------------------------------------------
for name, args, says in [
        ("an unknown parameter", ["--vary", "EJ=1:2:3", "--run", "modes"],
         "no parameter 'EJ'"),
        ("a malformed range", ["--vary", "EI=1:2", "--run", "modes"], "LO:HI:N"),
        ("HI below LO", ["--vary", "EI=2:1:3", "--run", "modes"], "LO < HI"),
        ("a distribution without --sample", ["--vary", "EI=normal:1:2", "--run", "modes"],
         "--sample"),
        ("an unknown command", ["--vary", "EI=1:2:3", "--run", "simulate --t-end 1"],
         "not a command a sweep runs"),
        ("an unknown option of the command", ["--vary", "EI=1:2:3", "--run",
                                              "flutter --speds 1:2:3"], "--speds"),
        ("flutter without --speeds", ["--vary", "EI=1:2:3", "--run", "flutter"], "--speeds"),
        ("an option writing a file", ["--vary", "EI=1:2:3", "--run", "modes --json"],
         "no meaning in a sweep"),
        ("a theory the library refuses", ["--vary", "EI=1:2:3", "--run",
                                          "flutter --speeds 1:2:3 --theory strip"], "strip")]:
    out_path = os.path.join(TMP, "bad.csv")
    rc, out, err = sweep([GOLAND] + args + ["--out", out_path])
    c.check("bad: %s: exit 2, said, nothing written" % name,
            rc == 2 and says in err and out == "" and not os.path.exists(out_path), err)
rc, out, err = sweep(BIG + ["--out", "/nonexistent/dir/x.csv"])
c.check("bad: an unwritable FILE: exit 4, before any case", rc == 4 and "cannot" in err and
        "sweep:" not in err, err)

# ---- MPI -------------------------------------------------------------------------------
mpirun = shutil.which("mpirun")
MPI = [mpirun, "--allow-run-as-root", "--oversubscribe", "-np", "3"] if mpirun else None
# The sanitizer build: its options reach the ranks only when forwarded
# (-x).  Leaks are not checked in the ranks: Open MPI keeps allocations made
# in MPI_Init past MPI_Finalize, in plugins it has unloaded by then, so no
# suppression can name them (the serial and --jobs runs above are checked).
if MPI and "ASAN_OPTIONS" in env:
    env["ASAN_OPTIONS"] += ":detect_leaks=0"
for var in ("ASAN_OPTIONS", "UBSAN_OPTIONS"):
    if MPI and var in env:
        MPI[1:1] = ["-x", var]
if MPI:
    probe = subprocess.run(MPI[:-1] + ["2", LAGRANGE, "sweep", CHAIN, "--vary", "k=3:4:2",
                                       "--run", "modes"], capture_output=True, text=True,
                           env=env, timeout=120)
    if "built without MPI" in probe.stderr:
        c.check("mpirun with a build without MPI: refused, saying so", probe.returncode == 2,
                probe.stderr)
        MPI = None
if not MPI:
    print("skip MPI: %s" % ("no mpirun" if not mpirun else "this build has no MPI"))
else:
    path = os.path.join(TMP, "mpi.csv")
    p = subprocess.run(MPI + [LAGRANGE, "sweep"] + BIG + ["--out", path], capture_output=True,
                       text=True, env=env, timeout=300)
    c.check("mpirun -np 3: exit 0", p.returncode == 0, p.stderr[-400:])
    c.check("mpirun -np 3: one summary (rank 0's)", p.stderr.count("sweep: 160 cases") == 1,
            p.stderr[-400:])
    complete(path, "mpirun -np 3")

    path = os.path.join(TMP, "mpikill.csv")

    def kill_rank(proc, rank="2"):
        for pid in os.listdir("/proc"):
            if not pid.isdigit():
                continue
            try:
                with open("/proc/%s/stat" % pid) as f:
                    ppid = f.read().rsplit(")", 1)[1].split()[1]
                if ppid != str(proc.pid):
                    continue
                with open("/proc/%s/environ" % pid, "rb") as f:
                    envs = f.read().split(b"\0")
            except OSError:
                continue
            if b"OMPI_COMM_WORLD_RANK=" + rank.encode() in envs:
                os.kill(int(pid), signal.SIGKILL)
                return
        proc.send_signal(signal.SIGTERM)  # no rank found: stop the job anyway
    hit = interrupt(MPI + [LAGRANGE, "sweep"] + BIG + ["--out", path], path, 5, kill_rank)
    c.check("mpirun: rank 2 was killed mid-sweep", hit)
    text = read(path)
    c.check("mpirun killed: whole rows only", text.endswith("\n"))
    p = subprocess.run(MPI + [LAGRANGE, "sweep"] + BIG + ["--out", path, "--resume"],
                       capture_output=True, text=True, env=env, timeout=300)
    c.check("mpirun --resume: exit 0", p.returncode == 0, p.stderr[-400:])
    complete(path, "mpirun killed, then --resume")

raise SystemExit(c.summary())
PY
