#!/usr/bin/env bash
# modes_linear.sh - `lagrange modes` on the cases of issue 17 against closed
# forms:
#   free-free two-mass chain  from x1 = 0.1: the minimum-norm Newton step
#                             gives the nearest equilibrium (0.05, 0.05);
#                             free direction x1 + x2; omega 0 (rigid) and
#                             omega^2 = k (1/m1 + 1/m2)
#   cart and inverted pendulum  (cart M at x, point mass m on a massless
#                             rod l, th from upright).  Linearized:
#                             (M+m) x'' + m l th'' = 0,
#                             m l x'' + m l^2 th'' -+ m g l th = 0, so
#                             th'' = +-(M+m) g/(M l) th: from th = 0.05 the
#                             upright th = 0, omega^2 = -(M+m) g/(M l)
#                             (unstable); from th = 3 the hanging th = pi,
#                             omega^2 = (M+m) g/(M l); free direction x
#   free mass under gravity   no equilibrium, the message names gravity and y
#   pendulum on a vertically oscillating pivot y0 = a cos(W t): a note on
#                             standard error, and omega^2 = (g + y0''(t0))/l
#                             with y0'' = -a W^2 cos(W t0), at --t0 T
#   turntable                 a mass on springs kx, ky in a frame turning at W:
#                             (m s^2 + a) X - 2 m W s Y = 0, 2 m W s X +
#                             (m s^2 + b) Y = 0 (a = kx - m W^2, b = ky - m W^2):
#                             m^2 w^4 - (m (a + b) + 4 m^2 W^2) w^2 + a b = 0,
#                             shape Y/X = -i (a - m w^2)/(2 m W w), largest
#                             entry 1; gen. mass s^H M s
#   constrained pair          x2 - x1 = 1 with nothing else: from (0, 1.3) the
#                             nearest equilibrium (0.15, 1.15) and a rigid mode;
#                             pushed by a force, the free motion x1 + x2 named
#   overdamped oscillator     zeta = 2: real roots -zeta w +- w sqrt(zeta^2 - 1),
#                             "oscillatory": false, time constants -1/lambda
set -u
. "$(dirname "$0")/lib/common.bash"
exec "$PYTHON" - <<'PY'
import cmath
import math
from math import sqrt, pi, cos
from lgcheck import Checker, tmpfile, run

RTOL = 1e-10
c = Checker()


def modes(label, path, args=()):
    return c.json(label + ": modes --json", ["modes", path, "--json"] + list(args))


# ---- free-free chain ------------------------------------------------------
m1, m2, k = 1.0, 2.0, 3.0
chain = tmpfile("chain.lgr", """param m1 = %r, m2 = %r, k = %r
coord x1, x2
kinetic 1/2*m1*x1'^2 + 1/2*m2*x2'^2
potential 1/2*k*(x1 - x2)^2
init x1 = 0.1
""" % (m1, m2, k))
j = modes("chain", chain)
if j:
    c.vec("chain: the equilibrium nearest the start (0.05, 0.05)", j["equilibrium"],
          [0.05, 0.05], RTOL)
    fd = j.get("free_directions", [])
    c.check("chain: one free direction, x1 + x2",
            len(fd) == 1 and fd[0]["combination"] == "x1 + x2", repr(fd))
    if len(fd) == 1:
        c.vec("chain: the free direction's vector (1, 1)", fd[0]["vector"], [1, 1], RTOL)
    om = [md["omega"] for md in j["modes"]]
    c.check("chain: a rigid mode at omega exactly 0", len(om) == 2 and om[0] == 0.0, repr(om))
    if len(om) == 2:
        c.rel("chain: omega^2 = k (1/m1 + 1/m2)", om[1] ** 2, k * (1 / m1 + 1 / m2), RTOL)
r = run(["modes", chain])
c.check("chain: the table says `free: x1 + x2`",
        r.rc == 0 and "\nfree: x1 + x2 (" in r.out, r.describe())

# ---- cart and pendulum ----------------------------------------------------
M, m, l, g = 2.0, 0.5, 0.8, 9.81
cart = tmpfile("cart.lgr", """param M = %r, m = %r, l = %r, g = %r
coord x, th
point C = (x, 0)
point P = (x + l*sin(th), l*cos(th))
mass M at C
mass m at P
gravity (0, -g)
""" % (M, m, l, g))
w2 = (M + m) * g / (M * l)
for start, th0, sign in (("th=0.05", 0.0, -1), ("th=3", pi, 1), ("th=-3", -pi, 1)):
    label = "cart from " + start
    j = modes(label, cart, ["--about", start])
    if not j:
        continue
    c.near(label + ": th", j["equilibrium"][1], th0, 1e-12)
    c.check(label + ": x stays where it started (0)", j["equilibrium"][0] == 0.0,
            repr(j["equilibrium"]))
    fd = j.get("free_directions", [])
    c.check(label + ": free direction x", [d["combination"] for d in fd] == ["x"], repr(fd))
    el = [md for md in j["modes"] if not md.get("rigid")]
    c.check(label + ": one rigid mode and one other",
            len(el) == 1 and len(j["modes"]) == 2, repr(j["modes"]))
    if len(el) == 1:
        got = el[0]["omega"] ** 2 * (-1 if el[0].get("unstable") else 1)
        c.rel(label + ": omega^2 = %s(M+m) g/(M l)" % ("-" if sign < 0 else ""), got,
              sign * w2, RTOL)
        c.check(label + ": unstable" if sign < 0 else label + ": stable",
                bool(el[0].get("unstable")) == (sign < 0), repr(el[0]))
        if sign < 0:
            c.check(label + ": the unstable root is real (oscillatory false)",
                    el[0].get("oscillatory") is False, repr(el[0]))
            c.rel(label + ": its eigenvalue +sqrt((M+m) g/(M l))", (el[0].get("eigenvalue") or [None])[0],
                  sqrt(w2), RTOL)

# ---- free mass under gravity ----------------------------------------------
free = tmpfile("free.lgr", """param m = 1, g = 9.81
coord y
point P = (0, y)
mass m at P
gravity (0, -g)
""")
r = run(["modes", free])
c.check("free mass: refused (exit 3)", r.rc == 3, r.describe())
c.check("free mass: the message names gravity and the free motion y",
        "gravity" in r.err and "drives a free motion, y " in r.err, r.err)

# ---- pendulum on an oscillating pivot ---------------------------------------
pm, pl, pg, pa, pW = 1.0, 0.5, 9.81, 0.01, 20.0
pivot = tmpfile("pivot.lgr", """param m = %r, l = %r, g = %r, a = %r, W = %r
coord th
point P = (l*sin(th), a*cos(W*t) - l*cos(th))
mass m at P
gravity (0, -g)
""" % (pm, pl, pg, pa, pW))
for t0 in (0.0, 0.1, 0.3):
    args = ["modes", pivot, "--json"] + (["--t0", repr(t0)] if t0 else [])
    r = run(args)
    label = "pivot at t0 = %g" % t0
    c.check(label + ": exit 0 with a note naming t and the time", r.rc == 0 and
            "note:" in r.err and "depend on the time t" in r.err and
            ("t = %g" % t0) in r.err and "simulate" in r.err, r.describe())
    if r.rc != 0:
        continue
    import json
    j = json.loads(r.out)
    c.check(label + ": JSON t0 and time_dependent", j.get("t0") == t0 and
            j.get("time_dependent") is True, repr((j.get("t0"), j.get("time_dependent"))))
    geff = pg - pa * pW ** 2 * cos(pW * t0)
    c.rel(label + ": omega^2 = (g + y0''(t0))/l", j["modes"][0]["omega"] ** 2, geff / pl,
          RTOL)
r = run(["modes", chain])
c.check("chain (no t): no note on standard error", r.rc == 0 and r.err == "", r.describe())

# ---- turntable ------------------------------------------------------------
tm, kx, ky, W = 1.0, 10.0, 20.0, 1.0
turn = tmpfile("turntable.lgr", """param m = %r, kx = %r, ky = %r, W = %r
coord x, y
point P = (x*cos(W*t) - y*sin(W*t), x*sin(W*t) + y*cos(W*t))
mass m at P
potential 1/2*kx*x^2 + 1/2*ky*y^2
""" % (tm, kx, ky, W))
j = modes("turntable", turn)
r = run(["modes", turn])
c.check("turntable: no time note (the equations are free of t)",
        r.rc == 0 and "note:" not in r.err, r.describe())
if j:
    a, b = kx - tm * W ** 2, ky - tm * W ** 2
    B = tm * (a + b) + 4 * tm ** 2 * W ** 2
    disc = sqrt(B * B - 4 * tm ** 2 * a * b)
    ws = sorted(sqrt((B + s * disc) / (2 * tm ** 2)) for s in (-1, 1))
    c.check("turntable: two modes", len(j["modes"]) == 2, repr(j["modes"]))
    for i, (md, w) in enumerate(zip(j["modes"], ws)):
        lab = "turntable mode %d" % (i + 1)
        c.rel(lab + ": omega", md["omega"], w, RTOL)
        c.vec(lab + ": eigenvalue i omega", md.get("eigenvalue"), [0.0, w], RTOL)
        c.check(lab + ": oscillatory", md.get("oscillatory") is True, repr(md))
        X, Y = 1.0, -1j * (a - tm * w * w) / (2 * tm * W * w)
        if abs(Y) > abs(X):
            X, Y = X / Y, 1.0
        shape = [complex(re, im) for re, im in zip(md["shape"], md.get("shape_imag", [0, 0]))]
        c.vec(lab + ": shape (re)", [s.real for s in shape], [X.real, Y.real], RTOL)
        c.vec(lab + ": shape_imag", [s.imag for s in shape], [complex(X).imag,
                                                                complex(Y).imag], RTOL)
        c.rel(lab + ": generalized mass s^H M s", md["generalized_mass"],
              tm * (abs(X) ** 2 + abs(Y) ** 2), RTOL)
r = run(["modes", turn])
c.check("turntable: the table shows the imaginary part (i)",
        r.rc == 0 and "shapes (complex" in r.out and "i\n" in r.out, r.describe())

# ---- overdamped oscillator ------------------------------------------------
om, ok_, zeta = 2.0, 8.0, 2.0
over = tmpfile("over.lgr", """param m = %r, k = %r, zeta = %r
param c = 2*zeta*sqrt(k*m)
coord x
kinetic 1/2*m*x'^2
potential 1/2*k*x^2
dissipation 1/2*c*x'^2
""" % (om, ok_, zeta))
j = modes("overdamped", over)
if j:
    wn = sqrt(ok_ / om)
    roots = sorted((-zeta * wn + s * wn * sqrt(zeta ** 2 - 1) for s in (1, -1)), key=abs)
    c.check("overdamped: two modes", len(j["modes"]) == 2, repr(j["modes"]))
    for i, (md, lam) in enumerate(zip(j["modes"], roots)):
        lab = "overdamped root %d" % (i + 1)
        c.vec(lab + ": eigenvalue (%g, 0)" % lam, md.get("eigenvalue"), [lam, 0.0], RTOL)
        c.check(lab + ": oscillatory false", md.get("oscillatory") is False, repr(md))
        c.rel(lab + ": time constant -1/lambda", md.get("time_constant"), -1 / lam, RTOL)
r = run(["modes", over])
rows = [ln for ln in r.out.splitlines() if ln.startswith("   1 ") or ln.startswith("   2 ")]
c.check("overdamped: the table shows real roots with tau, no frequency or period",
        r.rc == 0 and len(rows) == 2 and all("(real root)" in ln and "tau " in ln
                                             for ln in rows), r.out[:600])

# ---- a constrained pair with a free motion ----------------------------------------
# x2 - x1 = 1 leaves x1 + x2 free: from (0, 1.3) the nearest equilibrium on
# the constraint is (0.15, 1.15) (the minimum-norm step), with a rigid mode;
# a force on x1 drives that motion: no equilibrium, the motion named.
PAIR = '''coord x1, x2
kinetic 1/2*x1'^2 + 1/2*x2'^2
constraint x2 - x1 - 1
init x2 = 1.3
'''
pair = tmpfile("pair.lgr", PAIR)
j = modes("constrained pair", pair)
if j:
    c.vec("constrained pair: the equilibrium nearest the start, (0.15, 1.15)",
          j["equilibrium"], [0.15, 1.15], RTOL)
    om = [md["omega"] for md in j["modes"]]
    c.check("constrained pair: one rigid mode", om == [0.0], repr(om))
r = run(["modes", tmpfile("pair_forced.lgr", PAIR + "force x1: 1\n")])
c.check("constrained pair pushed: no equilibrium, the free motion x1 + x2 named (exit 3)",
        r.rc == 3 and "drives a motion that the constraints allow" in r.err
        and "x1 + x2" in r.err, r.describe())
raise SystemExit(c.summary())
PY
