#!/usr/bin/env bash
# jit.sh - `lagrange simulate --jit` against the tape.
#
# The native right-hand side is the tape's own straight-line code with an
# unrolled Cholesky solve, so the two runs differ only by the rounding of
# the solve, which the integrator's step-size control carries along.  So at
# rtol = atol = 1e-10, against a reference run at 1e-13: the jit's rows are
# as accurate as the tape's (max error at most 1.2 times the tape's), and
# the two differ by at most a quarter of the tape's own global error
# (measured: 0 for the double pendulum; 6.8e-10 against an error of 1.4e-8
# for the triple pendulum over 2 s).  Checked: the double and triple
# pendulums (with --set), Example 2 with BDF, a harmonic oscillator against
# x0 cos(omega t) to 1e-7; the fallback with PATH pointing at an empty
# directory (exit 0, a note on stderr, CSV identical to the tape's byte for
# byte); a force that blows up at t = 0.5 fails with the tape's message
# (the native code hands a state it rejects back to the tape, which names
# the fault); --method newmark notes that --jit has no effect.
set -u
. "$(dirname "$0")/lib/common.bash"
exec "$PYTHON" - <<'PY'
import os
import subprocess
from math import cos, sqrt
from lgcheck import Checker, example, parse_csv, run, tmpfile, LAGRANGE, TMP

c = Checker()


def simulate(model, args, env=None, stdin=None):
    p = subprocess.run([LAGRANGE, "simulate", model] + args, capture_output=True, text=True,
                       env=env, input=stdin, timeout=120)
    return p


def max_diff(a, b):
    _, ra = parse_csv(a)
    _, rb = parse_csv(b)
    if len(ra) != len(rb) or not ra:
        return float("inf")
    return max(abs(x - y) for r1, r2 in zip(ra, rb) for x, y in zip(r1, r2))


def agree(label, model, args):
    tape = simulate(model, args + ["--rtol", "1e-10", "--atol", "1e-10"])
    jit = simulate(model, args + ["--rtol", "1e-10", "--atol", "1e-10", "--jit"])
    ref = simulate(model, args + ["--rtol", "1e-13", "--atol", "1e-13"])
    ok = tape.returncode == 0 and jit.returncode == 0 and ref.returncode == 0
    c.check("%s: the runs succeed" % label, ok, tape.stderr + jit.stderr + ref.stderr)
    if not ok:
        return
    c.check("%s: no note when cc is on PATH" % label, "note" not in jit.stderr, jit.stderr)
    e_tape, e_jit = max_diff(tape.stdout, ref.stdout), max_diff(jit.stdout, ref.stdout)
    d = max_diff(tape.stdout, jit.stdout)
    c.check("%s: the jit is as accurate as the tape" % label, e_jit <= 1.2 * e_tape + 1e-12,
            "errors: jit %.3g, tape %.3g" % (e_jit, e_tape))
    c.check("%s: jit and tape differ by < 1/4 of the tape's error" % label,
            d <= 0.25 * e_tape + 1e-12, "max |diff| %.3g, tape error %.3g" % (d, e_tape))
    print("     %s: max |jit - tape| = %.3g; errors against rtol 1e-13: tape %.3g, jit %.3g"
          % (label, d, e_tape, e_jit))


agree("double pendulum", example("double_pendulum.lgr"),
      ["--t-end", "3", "--dt", "0.01", "--set", "m2=0.7", "--set", "l2=1.6"])
agree("triple pendulum", example("triple_pendulum.lgr"),
      ["--t-end", "2", "--dt", "0.01", "--set", "g=9.7"])
agree("example2 bdf", example("example2_cantilever_tip.lgr"),
      ["--t-end", "0.5", "--dt", "0.005", "--method", "bdf"])

osc = tmpfile("osc.lgr", "param m = 2, k = 18\ncoord x\nkinetic 1/2*m*x'^2\n"
                         "potential 1/2*k*x^2\ninit x = 0.5\n")
p = simulate(osc, ["--t-end", "2", "--dt", "0.1", "--rtol", "1e-11", "--atol", "1e-12",
                   "--jit"])
if c.check("oscillator --jit runs", p.returncode == 0, p.stderr):
    _, rows = parse_csv(p.stdout)
    err = max(abs(r[1] - 0.5 * cos(3 * r[0])) for r in rows)
    c.check("oscillator --jit: x = x0 cos(3 t) to 1e-7", err <= 1e-7, "max err %.3g" % err)

# ---- no compiler: PATH is an empty directory -------------------------------------
empty = os.path.join(TMP, "empty-bin")
os.mkdir(empty)
env = dict(os.environ, PATH=empty)
args = ["--t-end", "1", "--dt", "0.05"]
tape = simulate(example("double_pendulum.lgr"), args)
fallback = simulate(example("double_pendulum.lgr"), args + ["--jit"], env=env)
c.check("no compiler: exit 0", fallback.returncode == 0, fallback.stderr)
c.check("no compiler: a note on stderr", "note: --jit: " in fallback.stderr
        and "no C compiler" in fallback.stderr, repr(fallback.stderr))
c.check("no compiler: the tape's CSV, byte for byte", fallback.stdout == tape.stdout)

# ---- a fault is named as the tape names it ---------------------------------------
blow = tmpfile("blow.lgr", "coord x\nkinetic 1/2*x'^2\npotential 1/2*x^2\n"
                           "force x: 1/(t - 0.5)\ninit x = 1\n")
tape = simulate(blow, ["--t-end", "1"])
jit = simulate(blow, ["--t-end", "1", "--jit"])
c.check("a blow-up fails with --jit too", tape.returncode != 0 and jit.returncode ==
        tape.returncode, "tape %d, jit %d" % (tape.returncode, jit.returncode))
c.check("... with the tape's message", jit.stderr == tape.stderr,
        "tape: %r\njit: %r" % (tape.stderr[:300], jit.stderr[:300]))

p = simulate(example("example2_cantilever_tip.lgr"),
             ["--t-end", "0.1", "--dt", "0.001", "--method", "newmark", "--jit"])
c.check("newmark: --jit noted as without effect, in the options' words", p.returncode == 0
        and "note: --jit has no effect with --method newmark" in p.stderr, p.stderr)
r = run(["simulate", "--help"])
c.check("simulate --help lists --jit", r.rc == 0 and "--jit" in r.out, r.describe())
raise SystemExit(c.summary())
PY
