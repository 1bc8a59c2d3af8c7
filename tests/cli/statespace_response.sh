#!/usr/bin/env bash
# statespace_response.sh - inputs, `lagrange statespace`, `lagrange response`
# and `simulate --drive` against closed forms.
#
#   a 2-DOF mass-spring-damper (M, C, K known): A = [[0, I], [-M^-1 K,
#     -M^-1 C]] and B = [[0], [M^-1 b]] to 1e-13 (rounding of M^-1), the
#     Octave script's matrices the same, C, D of its outputs; the FRF of
#     every coordinate and output against (K - w^2 M + i w C)^-1 b solved
#     here by complex Gaussian elimination (the standard library: CI has no
#     numpy), to 1e-10 of the largest magnitude;
#   a 1-DOF oscillator: the refined peak of |X| at the closed form
#     f_n sqrt(1 - 2 zeta^2) to 1e-7, on a grid 50 times coarser;
#   an undamped resonance on the grid: exit 3, naming mode 1 and 1 Hz;
#   a damped vibration absorber driven by F = F0 sin(W t): the steady-state
#     amplitudes of simulate --drive (the last periods of 80 s) against
#     |X_j(W)| F0, to 1e-3;
#   examples/base_excitation.lgr: the transmitted force per unit m a against
#     the transmissibility sqrt(1 + (2 zeta r)^2) / |1 - r^2 + 2 i zeta r|
#     to 1e-10; the CSV's magnitude and phase columns; the Bode SVG exists.
set -u
. "$(dirname "$0")/lib/common.bash"
exec "$PYTHON" - <<'PY'
import cmath
import sys
import json
import math
import os
from lgcheck import Checker, example, run, tmpfile, parse_csv, TMP

c = Checker()

m1, m2, k1, k2, c1, c2 = 2.0, 1.0, 100.0, 50.0, 0.4, 0.2
TWO = tmpfile("two.lgr", """
param m1 = 2, m2 = 1, k1 = 100, k2 = 50, c1 = 0.4, c2 = 0.2
coord x1, x2
input F, P
kinetic 1/2*m1*x1'^2 + 1/2*m2*x2'^2
potential 1/2*k1*x1^2 + 1/2*k2*(x2 - x1)^2
dissipation 1/2*c1*x1'^2 + 1/2*c2*(x2' - x1')^2
force x1: F
force x2: 3*P
output d = x2 - x1 + 0.5*F
output v2 = x2'
""")
M = [[m1, 0], [0, m2]]
K = [[k1 + k2, -k2], [-k2, k2]]
C = [[c1 + c2, -c2], [-c2, c2]]
Bq = [[1.0, 0.0], [0.0, 3.0]]  # dQ/du: columns F, P


def solve(A, b):
    """A x = b by Gaussian elimination with partial pivoting (complex)."""
    n = len(A)
    a = [list(map(complex, A[i])) + [complex(b[i])] for i in range(n)]
    for j in range(n):
        p = max(range(j, n), key=lambda i: abs(a[i][j]))
        a[j], a[p] = a[p], a[j]
        for i in range(j + 1, n):
            f = a[i][j] / a[j][j]
            for k in range(j, n + 1):
                a[i][k] -= f * a[j][k]
    x = [0j] * n
    for i in reversed(range(n)):
        x[i] = (a[i][n] - sum(a[i][k] * x[k] for k in range(i + 1, n))) / a[i][i]
    return x


def frf(M, C, K, b, w):
    n = len(M)
    return solve([[K[i][j] - w * w * M[i][j] + 1j * w * C[i][j] for j in range(n)]
                  for i in range(n)], b)


# ---- state space ------------------------------------------------------------
ss = c.json("2-DOF: statespace --json", ["statespace", TWO, "--json"])
if ss:
    c.check("states in the contract's order", ss["states"] == ["x1", "x2", "x1'", "x2'"],
            str(ss["states"]))
    c.check("inputs in statement order", ss["inputs"] == ["F", "P"], str(ss["inputs"]))
    Minv = [[1 / m1, 0], [0, 1 / m2]]
    want_A = [[0, 0, 1, 0], [0, 0, 0, 1]]
    for i in range(2):
        want_A.append([-sum(Minv[i][l] * K[l][j] for l in range(2)) for j in range(2)] +
                      [-sum(Minv[i][l] * C[l][j] for l in range(2)) for j in range(2)])
    want_B = [[0, 0], [0, 0]] + [[sum(Minv[i][l] * Bq[l][u] for l in range(2))
                                  for u in range(2)] for i in range(2)]
    c.vec("A = [[0, I], [-M^-1 K, -M^-1 C]]", ss["A"], want_A, 1e-13)
    c.vec("B = [[0], [M^-1 dQ/du]]", ss["B"], want_B, 1e-13)
    c.vec("C of the outputs d, v2", ss["C"], [[-1, 1, 0, 0], [0, 0, 0, 1]], 1e-15)
    c.vec("D of the outputs (d depends on F)", ss["D"], [[0.5, 0], [0, 0]], 1e-15)
    oct_path = os.path.join(TMP, "two.m")
    r = c.call("statespace --octave", ["statespace", TWO, "--octave", oct_path])
    if r and c.check("the .m file is written", os.path.exists(oct_path)):
        text = open(oct_path).read()
        mats = {}
        for name in "ABCD":
            body = text.split(name + " = [", 1)[1].split("];", 1)[0]
            mats[name] = [[float(v) for v in row.split()] for row in body.strip().split(";")]
        c.vec("Octave's A is the JSON's", mats["A"], ss["A"], 0)
        c.vec("Octave's B is the JSON's", mats["B"], ss["B"], 0)
        c.vec("Octave's D is the JSON's", mats["D"], ss["D"], 0)

# ---- frequency response -----------------------------------------------------
fr = c.json("2-DOF: response --json", ["response", TWO, "--input", "P", "--freqs",
                                         "0:3:61", "--json"])
if fr:
    c.check("input named", fr["input"] == "P")
    fs = fr["frequencies_hz"]
    c.vec("61 equally spaced frequencies", fs, [3.0 * i / 60 for i in range(61)], 1e-15)
    worst, scale = 0.0, 0.0
    for i, f in enumerate(fs):
        w = 2 * math.pi * f
        x = frf(M, C, K, [Bq[0][1], Bq[1][1]], w)
        ys = {"x1": x[0], "x2": x[1], "d": x[1] - x[0], "v2": 1j * w * x[1]}
        for name, want in ys.items():
            got = complex(fr["response"][name]["re"][i], fr["response"][name]["im"][i])
            worst = max(worst, abs(got - want))
            scale = max(scale, abs(want))
    c.check("FRF of x1, x2, d, v2 against (K - w^2 M + i w C)^-1 b to 1e-10",
            worst <= 1e-10 * scale, "max error %.3g of %.3g" % (worst, scale))

# ---- the source's Example 2 with a tip force as its input --------------------
# examples/example2_cantilever_tip.lgr's structure (a weightless cantilever
# EI, l with a tip mass m and rotary inertia I; q1 the tip deflection, q2
# its slope) with its harmonic force replaced by an input P on q1.
EI, l, me, Ie = 2.0e4, 1.2, 3.0, 0.02
EX2 = tmpfile("ex2.lgr", """
param EI = 2.0e4 [N*m^2], l = 1.2 [m], m = 3.0 [kg], I = 0.02 [kg*m^2]
let K11 = 12*EI/l^3
let K12 = -6*EI/l^2
let K22 = 4*EI/l
coord q1 [m], q2 [rad]
input P [N]
kinetic   1/2*m*q1'^2 + 1/2*I*q2'^2
potential 1/2*K11*q1^2 + K12*q1*q2 + 1/2*K22*q2^2
force q1: P
""")
K2 = [[12 * EI / l ** 3, -6 * EI / l ** 2], [-6 * EI / l ** 2, 4 * EI / l]]
M2 = [[me, 0.0], [0.0, Ie]]
ss2 = c.json("Example 2: statespace --json", ["statespace", EX2, "--json"])
if ss2:
    want_A = [[0, 0, 1, 0], [0, 0, 0, 1],
              [-K2[0][0] / me, -K2[0][1] / me, 0, 0], [-K2[1][0] / Ie, -K2[1][1] / Ie, 0, 0]]
    c.vec("Example 2: A = [[0, I], [-M^-1 K, 0]] to 1e-10", ss2["A"], want_A, 1e-10)
    c.vec("Example 2: B = [[0], [M^-1 e1]] to 1e-10", ss2["B"], [[0], [0], [1 / me], [0]],
          1e-10)
fr2 = c.json("Example 2: response --json", ["response", EX2, "--input", "P", "--freqs",
                                            "1:200:37", "--json"])
if fr2:
    worst, scale = 0.0, 0.0
    for i, f in enumerate(fr2["frequencies_hz"]):
        w = 2 * math.pi * f
        x = frf(M2, [[0, 0], [0, 0]], K2, [1.0, 0.0], w)
        for name, want in (("q1", x[0]), ("q2", x[1])):
            got = complex(fr2["response"][name]["re"][i], fr2["response"][name]["im"][i])
            worst = max(worst, abs(got - want))
            scale = max(scale, abs(want))
    c.check("Example 2: FRF against (K - w^2 M)^-1 B to 1e-10", worst <= 1e-10 * scale,
            "max error %.3g of %.3g" % (worst, scale))

# ---- a refined peak ----------------------------------------------------------
mm, kk, cc = 1.5, 600.0, 3.0
ONE = tmpfile("one.lgr", """
param m = 1.5, k = 600, c = 3
coord x
input F
kinetic 1/2*m*x'^2
potential 1/2*k*x^2
dissipation 1/2*c*x'^2
force x: F
""")
pk = c.json("1-DOF: response on a coarse grid", ["response", ONE, "--input", "F",
                                                 "--freqs", "0:6:13", "--json"])
if pk:
    wn = math.sqrt(kk / mm)
    zeta = cc / (2 * math.sqrt(kk * mm))
    fpeak = wn * math.sqrt(1 - 2 * zeta * zeta) / (2 * math.pi)
    peaks = [p for p in pk["peaks"] if p["coordinate"] == "x"]
    c.check("one peak of x", len(peaks) == 1, str(pk["peaks"]))
    if peaks:
        c.rel("its frequency f_n sqrt(1 - 2 zeta^2)", peaks[0]["frequency_hz"], fpeak, 1e-7)
        c.rel("its magnitude 1/(2 zeta sqrt(1 - zeta^2) k)", peaks[0]["magnitude"],
              1 / (2 * zeta * math.sqrt(1 - zeta * zeta) * kk), 1e-9)

UND = tmpfile("und.lgr", """
param m = 1, k = 4*pi^2
coord x
input F
kinetic 1/2*m*x'^2
potential 1/2*k*x^2
force x: F
""")
r = run(["response", UND, "--input", "F", "--freqs", "0:2:3"])
c.check("undamped resonance on the grid: exit 3", r.rc == 3, r.describe())
c.check("... names the frequency and the mode", "1 Hz" in r.err and "mode 1" in r.err
        and "inf" not in r.out, r.err)

# ---- a damped absorber driven in time ------------------------------------------
ma, ka, ca = 0.25, 30.0, 0.6
ABS = tmpfile("absorber.lgr", """
param m1 = 2, k1 = 100, c1 = 0.4, ma = 0.25, ka = 30, ca = 0.6, F0 = 3, W = 9
coord x1, xa
input F
kinetic 1/2*m1*x1'^2 + 1/2*ma*xa'^2
potential 1/2*k1*x1^2 + 1/2*ka*(xa - x1)^2
dissipation 1/2*c1*x1'^2 + 1/2*ca*(xa' - x1')^2
force x1: F
""")
W, F0 = 9.0, 3.0
Ma = [[m1, 0], [0, ma]]
Ka = [[k1 + ka, -ka], [-ka, ka]]
Ca = [[c1 + ca, -ca], [-ca, ca]]
xw = frf(Ma, Ca, Ka, [1.0, 0.0], W)
ra = c.json("absorber: response at W", ["response", ABS, "--input", "F", "--freqs",
                                         "%r:%r:1" % (W / (2 * math.pi), W / (2 * math.pi)),
                                         "--json"])
r = c.call("absorber: simulate --drive F=F0*sin(W*t)",
           ["simulate", ABS, "--t-end", "80", "--dt", "0.001", "--rtol", "1e-10",
            "--atol", "1e-12", "--drive", "F=F0*sin(W*t)"])
if ra and r:
    header, rows = parse_csv(r.out)
    T = 2 * math.pi / W
    tail = [row for row in rows if row[0] >= 80 - 3 * T]
    for j, name in enumerate(["x1", "xa"]):
        amp = max(abs(row[1 + j]) for row in tail)
        got = complex(ra["response"][name]["re"][0], ra["response"][name]["im"][0])
        c.rel("%s: the response's |X(W)| is the closed form" % name, abs(got), abs(xw[j]),
              1e-10)
        c.rel("%s: steady-state amplitude of simulate --drive is |X(W)| F0" % name, amp,
              abs(got) * F0, 1e-3)

# ---- base excitation ----------------------------------------------------------------
BASE = example("base_excitation.lgr")
csv_path = os.path.join(TMP, "base.csv")
svg_path = os.path.join(TMP, "base.svg")
be = c.json("base excitation: response", ["response", BASE, "--input", "a", "--freqs",
                                          "0.1:8:80", "--json", "--csv", csv_path,
                                          "--plot", svg_path])
if be:
    m, k, cd = 2.0, 800.0, 4.0
    wn, zeta = math.sqrt(k / m), cd / (2 * math.sqrt(k * m))
    worst = 0.0
    for i, f in enumerate(be["frequencies_hz"]):
        rr = 2 * math.pi * f / wn
        tr = math.sqrt(1 + (2 * zeta * rr) ** 2) / abs(complex(1 - rr * rr, 2 * zeta * rr))
        got = abs(complex(be["response"]["transmitted"]["re"][i],
                          be["response"]["transmitted"]["im"][i])) / m
        worst = max(worst, abs(got - tr) / tr)
    c.check("transmitted force / (m a) is the transmissibility to 1e-10", worst <= 1e-10,
            "max relative error %.3g" % worst)
    header, rows = parse_csv(open(csv_path).read())
    c.check("CSV header", header == ["frequency_hz", "z_mag", "z_phase_deg",
                                     "transmitted_mag", "transmitted_phase_deg"], str(header))
    i = 40
    z = complex(be["response"]["z"]["re"][i], be["response"]["z"]["im"][i])
    c.rel("CSV magnitude", rows[i][1], abs(z), 1e-15)
    c.near("CSV phase in degrees", rows[i][2], math.degrees(cmath.phase(z)), 1e-12)
    c.check("Bode plot written", os.path.exists(svg_path) and
            "<svg" in open(svg_path).read() and "polyline" in open(svg_path).read())

# ---- bad options ---------------------------------------------------------------------
for args, what in [(["--input", "F", "--freqs", "3:1:5"], "F0 > F1"),
                   (["--input", "F", "--freqs", "0:1:0"], "N < 1"),
                   (["--input", "F", "--freqs", "-1:1:5"], "a negative frequency"),
                   (["--input", "G", "--freqs", "0:1:5"], "an unknown input"),
                   (["--input", "k", "--freqs", "0:1:5"], "a param as the input"),
                   (["--freqs", "0:1:5"], "no --input")]:
    r = run(["response", ONE] + args)
    c.check("response with %s: exit 2 and a message" % what, r.rc == 2 and r.err.strip(),
            r.describe())
r = run(["simulate", ONE, "--t-end", "1", "--drive", "F=sin(x)"])
c.check("--drive of a coordinate: exit 2", r.rc == 2 and "x" in r.err, r.describe())
r = run(["simulate", ONE, "--t-end", "1", "--drive", "k=1"])
c.check("--drive of a param: exit 2", r.rc == 2 and "not an input" in r.err, r.describe())
sys.exit(c.summary())
PY
