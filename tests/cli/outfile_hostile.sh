#!/usr/bin/env bash
# outfile_hostile.sh - output files under hostile conditions (issue 19,
# items 1-3): links, two runs on one file, signals mid-run.
#
#   - --csv through a link to a regular file replaces the target, the link
#     stays a link;
#   - --csv through a link to our own stand-in for /dev/stdout
#     (LINK -> /proc/self/fd/1) writes in place into the redirection, with
#     no sidecar and no file created beside the link; with standard output
#     closed it fails (exit 4), never 0;
#   - a dangling link gets its target created;
#   - two runs writing one file at once: each file that results is one
#     run's text whole (same rows, no torn line), and no temporary is left;
#   - SIGTERM, SIGINT, SIGHUP and SIGQUIT mid-run: the process dies of the
#     signal, the old FILE is untouched and no temporary is left;
#   - --csv "" is a usage error (exit 2) and creates nothing; --csv MODEL
#     (or a link to it) is refused; --help > /dev/full fails (exit 4); a
#     subnormal --set value is a number.
set -u
. "$(dirname "$0")/lib/common.bash"
exec "$PYTHON" - <<'PY'
import os
import signal
import subprocess
import time
from lgcheck import Checker, LAGRANGE, SRCDIR, TMP

c = Checker()
MODEL = os.path.join(SRCDIR, "examples", "double_pendulum.lgr")
work = os.path.join(TMP, "outfile")
os.makedirs(work, exist_ok=True)
os.chdir(work)


def sim(csv, t_end="1", dt="0.5", stdout=subprocess.PIPE):
    return subprocess.run([LAGRANGE, "simulate", MODEL, "--t-end", t_end, "--dt", dt,
                           "--csv", csv], stdout=stdout, stderr=subprocess.PIPE, text=True,
                          timeout=120)


def leftovers():
    return sorted(f for f in os.listdir(".") if f.startswith(".") or f.endswith(".partial"))


with open("real.csv", "w") as f:
    f.write("old\n")
os.symlink("real.csv", "link.csv")
r = sim("link.csv")
c.check("link to a file: exit 0", r.returncode == 0, r.stderr)
c.check("link to a file: the link stays a link", os.path.islink("link.csv"))
c.check("link to a file: the target holds the rows",
        open("real.csv").read().startswith("t,th1,th2"), open("real.csv").read()[:80])

os.symlink("/proc/self/fd/1", "mystdout")
with open("redirected.txt", "w") as out:
    r = sim("mystdout", stdout=out)
text = open("redirected.txt").read()
c.check("stand-in for /dev/stdout: exit 0", r.returncode == 0, r.stderr)
c.check("stand-in for /dev/stdout: the rows reach the redirection",
        text.startswith("t,th1,th2") and len(text.splitlines()) == 4, text[:200])
c.check("stand-in for /dev/stdout: still a link, no sidecar beside it",
        os.path.islink("mystdout") and not os.path.exists("mystdout.units.json"))
r = subprocess.run([LAGRANGE, "simulate", MODEL, "--t-end", "1", "--dt", "0.5", "--csv",
                    "mystdout"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                   timeout=60, preexec_fn=lambda: os.close(1))
c.check("stand-in for /dev/stdout, stdout closed: exit 4", r.returncode == 4,
        "rc %d: %s" % (r.returncode, r.stderr))

os.symlink("made.csv", "dangling.csv")
r = sim("dangling.csv")
c.check("dangling link: its target is created",
        r.returncode == 0 and os.path.islink("dangling.csv") and os.path.isfile("made.csv"),
        r.stderr)

# two runs at once, different lengths: whichever finishes last wins whole
procs = [subprocess.Popen([LAGRANGE, "simulate", MODEL, "--t-end", t, "--dt", "0.001",
                           "--csv", "both.csv"], stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE) for t in ("20", "21")]
rcs = [p.wait(timeout=300) for p in procs]
rows = open("both.csv").read().splitlines()
ts = [float(line.split(",")[0]) for line in rows[1:]]
c.check("two writers: both exit 0", rcs == [0, 0], str(rcs))
c.check("two writers: one run's rows whole (no torn line, time increasing)",
        all(len(line.split(",")) == 5 for line in rows[1:]) and
        all(b > a for a, b in zip(ts, ts[1:])) and ts[-1] in (20.0, 21.0),
        "%d rows, last t %r" % (len(rows), ts[-1] if ts else None))
c.check("two writers: no temporary left", leftovers() == [], str(leftovers()))

for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP, signal.SIGQUIT):
    with open("keep.csv", "w") as f:
        f.write("old\n")
    p = subprocess.Popen([LAGRANGE, "simulate", MODEL, "--t-end", "2000", "--dt", "1e-3",
                          "--csv", "keep.csv"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.time() + 20
    while time.time() < deadline and not any(f.startswith(".keep.csv.") for f in os.listdir(".")):
        time.sleep(0.02)
    time.sleep(0.2)
    p.send_signal(sig)
    rc = p.wait(timeout=60)
    name = signal.Signals(sig).name
    c.check("%s mid-run: the process dies of it" % name, rc == -sig, "rc %r" % rc)
    c.check("%s mid-run: the old file untouched" % name, open("keep.csv").read() == "old\n")
    c.check("%s mid-run: no temporary left" % name, leftovers() == [], str(leftovers()))

import shutil
shutil.copy(MODEL, "model.lgr")
r = subprocess.run([LAGRANGE, "simulate", "model.lgr", "--t-end", "1", "--csv", "model.lgr"],
                   capture_output=True, text=True, timeout=60)
c.check("--csv MODEL: refused (exit 2), the model intact",
        r.returncode == 2 and open("model.lgr").read() == open(MODEL).read(), r.stderr)
os.symlink("model.lgr", "model-link.lgr")
r = subprocess.run([LAGRANGE, "codegen", "model.lgr", "-o", "model-link.lgr"],
                   capture_output=True, text=True, timeout=60)
c.check("codegen -o LINK-TO-MODEL: refused, the model intact",
        r.returncode == 2 and open("model.lgr").read() == open(MODEL).read(), r.stderr)
r = subprocess.run([LAGRANGE, "--help"], stdout=open("/dev/full", "w"),
                   stderr=subprocess.PIPE, text=True, timeout=60)
c.check("--help > /dev/full: exit 4, said", r.returncode == 4 and "standard output" in r.stderr,
        "rc %d %s" % (r.returncode, r.stderr))
r = subprocess.run([LAGRANGE, "derive", MODEL, "--set", "m1=4.9e-320", "--format", "json",
                    "--at", "th1=0.1"], capture_output=True, text=True, timeout=60)
c.check("--set with a subnormal value is a number", r.returncode == 0, r.stderr)

before = set(os.listdir("."))
r = sim("")
c.check('--csv "": exit 2', r.returncode == 2, r.stderr)
c.check('--csv "": nothing created', set(os.listdir(".")) == before,
        str(set(os.listdir(".")) - before))
raise SystemExit(c.summary())
PY
