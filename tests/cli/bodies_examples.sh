#!/usr/bin/env bash
# bodies_examples.sh - the examples written with rigid bodies against their
# closed forms (each stated in the example's header):
#
#   heavy_top.lgr       steady precession: derive gives th'' = 0 at
#                       m g l = W (I3 n - I1 W cos th0), not at 1.01 W;
#                       simulate keeps th at th0 to 1e-6 for 5 s; the
#                       C of `lagrange codegen`, compiled, gives the same.
#   sleeping_top.lgr    the upright top's linearization about the spin
#                       c' = w3 (from derive's f by central differences):
#                       the precession rates (I3 w3 +- sqrt(I3^2 w3^2 -
#                       4 I1 m g l)) / (2 I1), stable at 1.1x the threshold
#                       spin, not at 0.9x; modes of the same top with its
#                       spin prescribed gives the same rates; simulate's
#                       tilt stays at the linear bound.
#   gyroscope.lgr       modes: the nutation I3 w3 / I1 and the rigid modes;
#                       derive: steady precession W = Mt / (I3 w3); simulate:
#                       the nutation period.
#   compound_double_pendulum.lgr  modes: omega^2 = (g/l)(3 -+ 6/sqrt 7) and
#                       the shapes.
#   rolling_disk.lgr    straight upright rolling is exact (simulate), the
#                       energy is conserved, the lean oscillates at
#                       omega^2 = (4/5)(3 w^2 - g/R) and falls below
#                       w^2 = g/(3R); derive: the steady turn's condition
#                       and its friction force (the multipliers).
#   example3_airplane_body.lgr  modes: two rigid modes and the two elastic
#                       frequencies of example3_airplane.lgr's header.
#   slider_crank.lgr    every simulated row against the closed-form
#                       kinematics and energy; derive's th'' against the
#                       one-degree-of-freedom energy equation.
set -u
. "$(dirname "$0")/lib/common.bash"
exec "$PYTHON" - <<'PY'
import cmath
import math
import os
import subprocess
from lgcheck import Checker, example, at_arg, parse_csv, tmpfile, TMP

c = Checker()


def derive_at(model, state, sets=()):
    args = ["derive", model, "--format", "json", "--at", at_arg(state)]
    for kv in sets:
        args += ["--set", kv]
    return c.json("derive %s" % model, args)


def simulate(model, t_end, dt, extra=()):
    r = c.call("simulate %s" % model, ["simulate", model, "--t-end", str(t_end), "--dt", str(dt),
                                        "--rtol", "1e-10", "--atol", "1e-12"] + list(extra))
    return parse_csv(r.out) if r else ([], [])


def modes(model, sets=()):
    args = ["modes", model, "--json"]
    for kv in sets:
        args += ["--set", kv]
    return c.json("modes %s" % model, args)


def crossings(t, v):
    """Times where v crosses zero downwards (linear interpolation)."""
    out = []
    for i in range(len(v) - 1):
        if v[i] > 0 >= v[i + 1]:
            out.append(t[i] + (t[i + 1] - t[i]) * v[i] / (v[i] - v[i + 1]))
    return out


def measured_omega(header, rows, name):
    k, kt = header.index(name), header.index("t")
    cr = crossings([r[kt] for r in rows], [r[k] for r in rows])
    if len(cr) < 3:
        return None
    return 2 * math.pi * (len(cr) - 1) / (cr[-1] - cr[0])


# ---- heavy_top.lgr: steady precession -------------------------------------
TOP = example("heavy_top.lgr")
m, g, l, I1c, I3 = 0.5, 9.81, 0.04, 2.0e-4, 4.0e-4
I1 = I1c + m * l ** 2
th0, n = 0.5, 150.0
W = (I3 * n - math.sqrt((I3 * n) ** 2 - 4 * I1 * math.cos(th0) * m * g * l)) / (
    2 * I1 * math.cos(th0))
c.rel("heavy top: W solves m g l = W (I3 n - I1 W cos th0)",
      W * (I3 * n - I1 * W * math.cos(th0)), m * g * l, 1e-13)


def top_state(rate):
    return {"ph": 0.3, "th": th0, "ps": 0.1, "ph'": rate, "th'": 0.0,
            "ps'": n - rate * math.cos(th0)}


scale = m * g * l * math.sin(th0)
j = derive_at(TOP, top_state(W))
if j:
    c.near("heavy top: th'' = 0 at the steady precession rate", j["forcing"][1] / scale, 0.0,
           1e-12)
    c.near("heavy top: ph'' = ps'' = 0 there (f[ph], f[ps])",
           max(abs(j["forcing"][0]), abs(j["forcing"][2])), 0.0, 1e-12 * scale)
    c.rel("heavy top: M[th,th] = I1c + m l^2", j["mass_matrix"][1][1], I1, 1e-14)
j = derive_at(TOP, top_state(1.01 * W))
if j:
    # th'' = (I1 W'^2 cos th0 - I3 n W' + m g l) sin th0 / I1 with the spin n kept
    w1 = 1.01 * W
    want = (I1 * w1 ** 2 * math.cos(th0) - I3 * n * w1 + m * g * l) * math.sin(th0)
    c.rel("heavy top: at 1.01 W, f[th] = (I1 W^2 cos th0 - I3 n W + m g l) sin th0",
          j["forcing"][1], want, 1e-9)
    c.check("heavy top: at 1.01 W, th'' != 0", abs(j["forcing"][1]) > 1e-3 * scale,
            "f[th] = %r" % j["forcing"][1])
h, rows = simulate(TOP, 5, 0.01)
if rows:
    k = h.index("th")
    worst = max(abs(r[k] - th0) for r in rows)
    c.check("heavy top: simulate keeps th at th0 to 1e-6 for 5 s", len(rows) > 400 and worst < 1e-6,
            "max |th - th0| = %g over %d rows" % (worst, len(rows)))

# codegen: the generated C for the body model, compiled, gives the same
# closed forms (M[th,th] = I1, f[th] at W and at 1.01 W).
CC = os.environ.get("CC_FOR_TESTS", "cc")
DRIVER = r"""
#include <stdio.h>
#include <stdlib.h>
#include "heavy_top.c"
int main(int argc, char **argv)
{
    heavy_top_params p;
    double q[3], v[3], M[9], f[3];
    int k;
    if (argc != 7) return 2;
    for (k = 0; k < 3; k++) { q[k] = atof(argv[1 + k]); v[k] = atof(argv[4 + k]); }
    heavy_top_params_default(&p);
    heavy_top_mass(&p, q, 0.0, M);
    heavy_top_forcing(&p, q, v, 0.0, f);
    printf("%.17g %.17g %.17g %.17g\n", M[4], f[0], f[1], f[2]);
    return 0;
}
"""
src = os.path.join(TMP, "heavy_top.c")
r = c.call("codegen heavy_top.lgr", ["codegen", TOP, "-o", src])
if r:
    drv = tmpfile("heavy_top_driver.c", DRIVER)
    exe = os.path.join(TMP, "heavy_top_driver")
    p = subprocess.run([CC, "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-I", TMP,
                        drv, "-o", exe, "-lm"], capture_output=True, text=True)
    if c.check("codegen heavy_top: compiles as strict C99", p.returncode == 0, p.stderr[:400]):
        for rate in (W, 1.01 * W):
            st = top_state(rate)
            p = subprocess.run([exe] + ["%r" % st[k] for k in
                                        ("ph", "th", "ps", "ph'", "th'", "ps'")],
                               capture_output=True, text=True)
            out = [float(x) for x in p.stdout.split()] if p.returncode == 0 else []
            if not c.check("codegen heavy_top: the driver runs", len(out) == 4, p.stderr[:300]):
                continue
            want = (I1 * rate ** 2 * math.cos(th0) - I3 * n * rate + m * g * l) * math.sin(th0)
            c.rel("codegen heavy_top: M[th,th] = I1", out[0], I1, 1e-14)
            c.near("codegen heavy_top: f[th] at %.4g W = the closed form" % (rate / W), out[2],
                   want, 1e-12 * scale + 1e-9 * abs(want))

# ---- sleeping_top.lgr: the upright top, stable iff I3^2 w3^2 > 4 I1 m g l ----
SLEEP = example("sleeping_top.lgr")
w_crit = 2 * math.sqrt(I1 * m * g * l) / I3


def rates(w3):
    """The two precession rates of the linearized sleeping top (real or not)."""
    H = I3 * w3
    d = cmath.sqrt(H * H - 4 * I1 * m * g * l)
    return sorted([((H - d) / (2 * I1)).real, ((H + d) / (2 * I1)).real])


def linearize(w3, hstep=1e-6):
    """M, C = -df/dq', K = -df/dq of the tilt coordinates a, b at a = b = 0,
    c' = w3, by central differences of derive's f."""
    names = ["a", "b"]
    base = {"a": 0.0, "b": 0.0, "c": 0.0, "a'": 0.0, "b'": 0.0, "c'": w3}
    sets = ["w3=%r" % w3]
    j0 = derive_at(SLEEP, base, sets)
    if not j0:
        return None
    Mm = [[j0["mass_matrix"][i][k] for k in range(2)] for i in range(2)]
    cols = {}
    for var in names + [v + "'" for v in names]:
        fp, fm = dict(base), dict(base)
        fp[var] += hstep
        fm[var] -= hstep
        jp, jm = derive_at(SLEEP, fp, sets), derive_at(SLEEP, fm, sets)
        if not (jp and jm):
            return None
        cols[var] = [-(jp["forcing"][i] - jm["forcing"][i]) / (2 * hstep) for i in range(2)]
    K = [[cols[v][i] for v in names] for i in range(2)]
    C = [[cols[v + "'"][i] for v in names] for i in range(2)]
    return Mm, C, K


def polymul(p, q):
    out = [0.0] * (len(p) + len(q) - 1)
    for i, a in enumerate(p):
        for k, b in enumerate(q):
            out[i + k] += a * b
    return out


def charpoly(Mm, C, K):
    """det(M s^2 + C s + K) for 2x2, coefficients of s^0 .. s^4."""
    e = [[[K[i][k], C[i][k], Mm[i][k]] for k in range(2)] for i in range(2)]
    p = polymul(e[0][0], e[1][1])
    q = polymul(e[0][1], e[1][0])
    return [a - b for a, b in zip(p, q)]


for factor, stable in ((1.1, True), (0.9, False)):
    w3 = factor * w_crit
    lin = linearize(w3)
    if not lin:
        continue
    p = charpoly(*lin)
    c.near("sleeping top %.1fx: the characteristic polynomial is even in s" % factor,
           max(abs(p[1]), abs(p[3])) / abs(p[2]), 0.0, 1e-6)
    # p(s) = p4 z^2 + p2 z + p0 with z = s^2: stable iff both z real and < 0
    disc = p[2] ** 2 - 4 * p[4] * p[0]
    c.check("sleeping top %.1fx: discriminant %s 0 (%s)" % (factor, ">" if stable else "<",
                                                           "stable" if stable else "unstable"),
            (disc > 0) == stable and p[2] / p[4] > 0 and p[0] / p[4] > 0,
            "p = %r, discriminant %r" % (p, disc))
    # p = (I1 z - m g l)^2 + H^2 z, H = I3 w3: discriminant H^2 (H^2 - 4 I1 m g l)
    H = I3 * w3
    want_disc = H * H * (H * H - 4 * I1 * m * g * l)
    c.rel("sleeping top %.1fx: discriminant = H^2 (H^2 - 4 I1 m g l)" % factor, disc,
          want_disc, 1e-6)
    if stable:
        got = sorted(math.sqrt(-z) for z in ((-p[2] + math.sqrt(disc)) / (2 * p[4]),
                                            (-p[2] - math.sqrt(disc)) / (2 * p[4])))
        c.vec("sleeping top 1.1x: the precession rates from derive's linearization", got,
              rates(w3), 1e-6)

# The same top with its spin prescribed: the same linear equations, and
# modes solves them (a gyroscopic system, in state space).
with open(SLEEP) as f:
    text = f.read()
spun = (text.replace("coord a [rad], b [rad], c [rad]", "coord a [rad], b [rad]")
        .replace("rotate(B, z, c)", "rotate(B, z, w3*t)").replace("init a = 0.01, c' = w3", ""))
c.check("sleeping top: the prescribed-spin variant was made", "rotate(B, z, c)" not in spun
        and "init a = 0.01" not in spun and "coord a [rad], b [rad]\n" in spun)
SPUN = tmpfile("sleeping_top_spun.lgr", spun)
for factor in (1.1, 0.9):
    j = modes(SPUN, ["w3=%r" % (factor * w_crit)])
    if not j:
        continue
    unstable = [md for md in j["modes"] if md.get("unstable")]
    if factor > 1:
        c.check("sleeping top 1.1x (modes): no unstable mode", not unstable, repr(j["modes"]))
        c.vec("sleeping top 1.1x (modes): omega = the precession rates",
              sorted(md["omega"] for md in j["modes"]), rates(factor * w_crit), 1e-9)
    else:
        c.check("sleeping top 0.9x (modes): an unstable mode", len(unstable) >= 1,
                repr(j["modes"]))

# simulate: from the tilt u0 = 0.01 at rest, the linear motion
# u = A e^{i w1 t} + B e^{i w2 t} reaches |u| = u0 (w1 + w2)/(w1 - w2).
w3 = 1.1 * w_crit
w_lo, w_hi = rates(w3)
bound = 0.01 * (w_hi + w_lo) / (w_hi - w_lo)
h, rows = simulate(SLEEP, 2, 0.001, ["--set", "w3=%r" % w3])
if rows:
    ka, kb = h.index("a"), h.index("b")
    tilt = max(math.acos(math.cos(r[ka]) * math.cos(r[kb])) for r in rows)
    c.rel("sleeping top 1.1x (simulate): the largest tilt is the linear bound", tilt, bound, 0.02)
h, rows = simulate(SLEEP, 2, 0.01, ["--set", "w3=%r" % (0.9 * w_crit)])
if rows:
    ka, kb = h.index("a"), h.index("b")
    tilt = max(math.acos(math.cos(r[ka]) * math.cos(r[kb])) for r in rows)
    c.check("sleeping top 0.9x (simulate): the top falls (tilt > 0.2 rad)", tilt > 0.2,
            "largest tilt %g" % tilt)

# ---- gyroscope.lgr -----------------------------------------------------------
GYRO = example("gyroscope.lgr")
gI1, gI3, gw3 = 2.0e-3, 4.0e-3, 50.0
for w3 in (gw3, 73.0):
    j = modes(GYRO, ["w3=%r" % w3])
    if j:
        om = sorted(md["omega"] for md in j["modes"])
        c.check("gyroscope w3=%g: two rigid modes" % w3,
                len(om) == 3 and sum(1 for md in j["modes"] if md.get("rigid")) == 2, repr(om))
        c.rel("gyroscope w3=%g: nutation omega = I3 w3 / I1" % w3, om[-1], gI3 * w3 / gI1, 1e-9)
Mt = 0.01
Wg = Mt / (gI3 * gw3)
for rate, zero in ((Wg, True), (1.05 * Wg, False)):
    j = derive_at(GYRO, {"ph": 0.2, "th": math.pi / 2, "ph'": rate, "th'": 0.0, "t": 0.3},
                  ["Mt=%r" % Mt])
    if not j:
        continue
    if zero:
        c.near("gyroscope: th'' = 0 at W = Mt/(I3 w3)", j["forcing"][1] / Mt, 0.0, 1e-12)
        c.near("gyroscope: ph'' = 0 there", j["forcing"][0] / Mt, 0.0, 1e-12)
    else:
        c.rel("gyroscope: at 1.05 W, f[th] = Mt - I3 w3 W", j["forcing"][1],
              Mt - gI3 * gw3 * rate, 1e-9)
# nutation from the init (th = pi/2, th' = 0.1): th' = 0.1 cos(omega t) to
# first order; the amplitude 1e-3 rad makes the nonlinear terms 1e-6.
h, rows = simulate(GYRO, 1, 0.0005)
if rows:
    om = measured_omega(h, rows, "th'")
    c.check("gyroscope: simulate shows the nutation", om is not None)
    if om:
        c.rel("gyroscope: simulated nutation omega = I3 w3 / I1", om, gI3 * gw3 / gI1, 1e-4)

# ---- compound_double_pendulum.lgr ------------------------------------------
CDP = example("compound_double_pendulum.lgr")
for ml, ll, gg in ((1.0, 1.0, 9.81), (2.3, 0.7, 9.7)):
    sets = ["m=%r" % ml, "l=%r" % ll, "g=%r" % gg]
    j = modes(CDP, sets)
    if not j:
        continue
    want = [math.sqrt(gg / ll * (3 - 6 / math.sqrt(7))), math.sqrt(gg / ll * (3 + 6 / math.sqrt(7)))]
    got = [md["omega"] for md in j["modes"]]
    c.vec("compound double pendulum %s: omega^2 = (g/l)(3 -+ 6/sqrt 7)" % sets, got, want, 1e-9)
    for md, w in zip(j["modes"], want):
        s = w * w * ll / gg
        ratio = (1.5 - 4.0 / 3.0 * s) / (s / 2)     # phi2/phi1 from (K - w^2 M) phi = 0
        sh = md["shape"]
        c.rel("compound double pendulum %s: shape phi2/phi1 at omega %.4f" % (sets, w),
              sh[1] / sh[0], ratio, 1e-9)
    c.vec("compound double pendulum %s: M = m l^2 [[4/3, 1/2], [1/2, 1/3]]" % sets,
          j["mass_matrix"], [[4 / 3 * ml * ll ** 2, ml * ll ** 2 / 2],
                             [ml * ll ** 2 / 2, ml * ll ** 2 / 3]], 1e-12)

# ---- rolling_disk.lgr --------------------------------------------------------
DISK = example("rolling_disk.lgr")
R, gd, w = 0.1, 9.81, 20.0
h, rows = simulate(DISK, 2, 0.01, ["--energy"])
if rows:
    col = {name: h.index(name) for name in h}
    worst_lean = max(abs(r[col["th"]]) for r in rows)
    worst_v = max(abs(r[col["x'"]] - R * w) + abs(r[col["y'"]]) for r in rows)
    worst_x = max(abs(r[col["x"]] - R * w * r[col["t"]]) for r in rows)
    c.check("rolling disk: upright straight rolling keeps th = 0", worst_lean < 1e-12,
            "max |th| %g" % worst_lean)
    c.check("rolling disk: speed R w along N.x", worst_v < 1e-9, "max |v - R w| %g" % worst_v)
    c.check("rolling disk: x = R w t", worst_x < 1e-8, "max |x - R w t| %g" % worst_x)
# a lean of 1e-3 rad: energy, the rolling constraints, the lean's frequency
with open(DISK) as f:
    text = f.read()
leaned = text.replace("init ph' = w, x' = R*w", "init th = 0.001, ph' = w, x' = R*w")
c.check("rolling disk: the leaned variant was made", leaned != text)
LEAN = tmpfile("rolling_disk_lean.lgr", leaned)
for w1 in (w, 1.2 * math.sqrt(gd / (3 * R))):
    sets = ["--set", "w=%r" % w1]
    want = math.sqrt(0.8 * (3 * w1 ** 2 - gd / R))
    h, rows = simulate(LEAN, round(5 * 2 * math.pi / want, 2), 0.0005, ["--energy"] + sets)
    if not rows:
        continue
    col = {name: h.index(name) for name in h}
    E = [r[col["T+V"]] for r in rows]
    c.near("rolling disk w=%.4g: T+V conserved to 1e-8 relative" % w1,
           max(abs(e - E[0]) for e in E) / abs(E[0]), 0.0, 1e-8)
    # The material point at P moves with x' N.x + y' N.y - R ph' B.x (the
    # terms of h' and th' cancel between der(G) and omega x (P - G)), and
    # B.x = A.x = (cos h, sin h, 0): its components along A.x and A.y.
    worst = 0.0
    for r in rows:
        ca, sa = math.cos(r[col["h"]]), math.sin(r[col["h"]])
        vA = r[col["x'"]] * ca + r[col["y'"]] * sa - R * r[col["ph'"]]
        vN = -r[col["x'"]] * sa + r[col["y'"]] * ca
        worst = max(worst, abs(vA), abs(vN))
    c.near("rolling disk w=%.4g: the contact point does not slip" % w1, worst, 0.0, 1e-8)
    om = measured_omega(h, rows, "th'")
    c.check("rolling disk w=%.4g: the lean oscillates" % w1, om is not None)
    if om:
        c.rel("rolling disk w=%.4g: lean omega^2 = (4/5)(3 w^2 - g/R)" % w1, om, want, 1e-4)
# steady turning: lean th0, h' = Om, ph' = w from the header's condition
# g s/R + (5/4) Om^2 s c + (3/2) Om w c = 0; the contact point turns on
# a circle (x'' = -R w Om sin h, y'' = R w Om cos h) and the multipliers
# are the friction force m Om^2 (R w/Om + R s) A.y.
md = 0.2
for th0, Om, hd in ((-0.3, 2.0, 0.4), (0.5, -3.0, -1.1)):
    s, co = math.sin(th0), math.cos(th0)
    wt = -(gd * s / R + 1.25 * Om ** 2 * s * co) / (1.5 * Om * co)
    j = derive_at(DISK, {"x": 0.1, "y": 0.2, "h": hd, "th": th0, "ph": 0.5,
                         "x'": R * wt * math.cos(hd), "y'": R * wt * math.sin(hd),
                         "h'": Om, "th'": 0.0, "ph'": wt})
    if not j:
        continue
    label = "rolling disk, steady turn th=%g Om=%g" % (th0, Om)
    acc = j["accelerations"]
    c.near(label + ": h'' = th'' = ph'' = 0", max(abs(v) for v in acc[2:]), 0.0,
           1e-12 * abs(wt * Om))
    c.vec(label + ": x'', y'' of the circle", acc[:2],
          [-R * wt * Om * math.sin(hd), R * wt * Om * math.cos(hd)], 1e-12)
    fr = md * Om ** 2 * (R * wt / Om + R * s)
    c.vec(label + ": multipliers = the friction force", j["multipliers"],
          [-fr * math.sin(hd), fr * math.cos(hd)], 1e-12)
    j = derive_at(DISK, {"x": 0.1, "y": 0.2, "h": hd, "th": th0, "ph": 0.5,
                         "x'": R * 1.02 * wt * math.cos(hd), "y'": R * 1.02 * wt * math.sin(hd),
                         "h'": Om, "th'": 0.0, "ph'": 1.02 * wt})
    if j:
        c.check(label + ": at 1.02 w the lean changes", abs(j["accelerations"][3]) > 1e-3,
                "th'' = %r" % j["accelerations"][3])
# held upright (th = th' = 0), the disk is constrained_rolling_disk.lgr's,
# written by hand (its th the heading h here, the same m, R): M's rows and
# columns of x, y, h, ph and the constraint Jacobian agree.
HAND = example("constrained_rolling_disk.lgr")
for hd, dh, dph in ((0.7, 0.5, 2.0), (-2.1, -1.3, 0.4)):
    a = derive_at(DISK, {"h": hd, "h'": dh, "ph'": dph, "x'": 0.3 * dph * math.cos(hd),
                         "y'": 0.3 * dph * math.sin(hd)}, ["m=2", "R=0.3"])
    b = derive_at(HAND, {"th": hd, "th'": dh, "ph'": dph, "x'": 0.3 * dph * math.cos(hd),
                         "y'": 0.3 * dph * math.sin(hd)})
    if a and b:
        keep = [0, 1, 2, 4]                     # x, y, h, ph of (x, y, h, th, ph)
        c.vec("rolling disk upright = constrained_rolling_disk.lgr: M at h=%g" % hd,
              [[a["mass_matrix"][i][k] for k in keep] for i in keep], b["mass_matrix"], 1e-12)
        c.vec("rolling disk upright = constrained_rolling_disk.lgr: G at h=%g" % hd,
              [[row[k] for k in keep] for row in a["constraint_jacobian"]],
              b["constraint_jacobian"], 1e-12)
        c.vec("rolling disk upright = constrained_rolling_disk.lgr: q'' at h=%g" % hd,
              [a["accelerations"][k] for k in keep], b["accelerations"], 1e-12)
h, rows = simulate(LEAN, 3, 0.01, ["--set", "w=%r" % (0.8 * math.sqrt(gd / (3 * R)))])
if rows:
    k = h.index("th")
    lean = max(abs(r[k]) for r in rows)
    c.check("rolling disk below w^2 = g/(3R): the lean grows past 0.1 rad", lean > 0.1,
            "largest lean %g" % lean)

# ---- example3_airplane_body.lgr ------------------------------------------------
AIR = example("example3_airplane_body.lgr")
EI, b, M, J, mt = 1.0e6, 5.0, 1000.0, 200.0, 100.0
k = 3 * EI / b ** 3
j = modes(AIR)
if j:
    om = [md["omega"] for md in j["modes"]]
    c.check("airplane body: two rigid modes", len(om) == 4 and
            sum(1 for md in j["modes"] if md.get("rigid")) == 2 and om[0] == 0 and om[1] == 0,
            repr(om))
    c.rel("airplane body: symmetric bending omega^2 = k/m + 2k/M", om[2],
          math.sqrt(k / mt + 2 * k / M), 1e-9)
    c.rel("airplane body: antisymmetric bending omega^2 = k/m + 2 k b^2/J", om[3],
          math.sqrt(k / mt + 2 * k * b * b / J), 1e-9)
    c.vec("airplane body: M = diag(m, M, J, m)", j["mass_matrix"],
          [[mt, 0, 0, 0], [0, M, 0, 0], [0, 0, J, 0], [0, 0, 0, mt]], 1e-14)

# ---- slider_crank.lgr ---------------------------------------------------------
CRANK = example("slider_crank.lgr")
m1, m2, m3, gs, rc, Lc = 1.0, 2.0, 1.5, 9.81, 0.1, 0.3


def crank_kin(th):
    """be, s and their derivatives d/dth (closed form), G2's d/dth."""
    be = math.asin(-rc * math.sin(th) / Lc)
    dbe = -rc * math.cos(th) / (Lc * math.cos(be))
    ds = -rc * math.sin(th) - Lc * math.sin(be) * dbe
    dg2 = (-rc * math.sin(th) - Lc / 2 * math.sin(be) * dbe,
           rc * math.cos(th) + Lc / 2 * math.cos(be) * dbe)
    return be, rc * math.cos(th) + Lc * math.cos(be), dbe, ds, dg2


def crank_J(th):
    """The generalized inertia: T = 1/2 J(th) th'^2."""
    be, s_, dbe, ds, dg2 = crank_kin(th)
    return (m1 * rc ** 2 / 3 + m2 * (dg2[0] ** 2 + dg2[1] ** 2)
            + m2 * Lc ** 2 / 12 * dbe ** 2 + m3 * ds ** 2)


def crank_V(th):
    be = crank_kin(th)[0]
    return gs * (m1 * rc / 2 * math.sin(th) + m2 * (rc * math.sin(th) + Lc / 2 * math.sin(be)))


def crank_E(th, dth):
    return 0.5 * crank_J(th) * dth ** 2 + crank_V(th)


h, rows = simulate(CRANK, 2, 0.002, ["--energy"])
if rows:
    col = {name: h.index(name) for name in h}
    worst_s = worst_be = worst_ds = 0.0
    for r in rows:
        be, s_, dbe, ds, dg2 = crank_kin(r[col["th"]])
        worst_s = max(worst_s, abs(r[col["s"]] - s_))
        worst_be = max(worst_be, abs(r[col["be"]] - be))
        worst_ds = max(worst_ds, abs(r[col["s'"]] - ds * r[col["th'"]]))
    c.near("slider-crank: s = r cos th + sqrt(L^2 - r^2 sin^2 th) at every row", worst_s, 0.0, 1e-9)
    c.near("slider-crank: sin be = -r sin th / L at every row", worst_be, 0.0, 1e-9)
    c.near("slider-crank: s' = ds/dth th' at every row", worst_ds, 0.0, 1e-9)
    E0 = crank_E(rows[0][col["th"]], rows[0][col["th'"]])
    c.rel("slider-crank: the program's T+V = the closed form's at t = 0", rows[0][col["T+V"]], E0,
          1e-12)
    drift = max(abs(crank_E(r[col["th"]], r[col["th'"]]) - E0) for r in rows) / E0
    # measured 1.2e-8 at rtol 1e-10 over 2 s (IDA's BDF)
    c.near("slider-crank: the closed form's T+V conserved to 5e-8 relative", drift, 0.0, 5e-8)
# th'' at a state from the energy: J th'' + 1/2 J'(th) th'^2 + V'(th) = 0
for th, dth in ((0.3, 20.0), (2.2, -7.0)):
    be, s_, dbe, ds, dg2 = crank_kin(th)
    j = derive_at(CRANK, {"th": th, "be": be, "s": s_, "th'": dth, "be'": dbe * dth,
                          "s'": ds * dth})
    if j:
        hh = 1e-5
        dJ = (crank_J(th + hh) - crank_J(th - hh)) / (2 * hh)
        dV = (crank_V(th + hh) - crank_V(th - hh)) / (2 * hh)
        want = -(0.5 * dJ * dth ** 2 + dV) / crank_J(th)
        c.rel("slider-crank: th'' at th=%g from the energy" % th, j["accelerations"][0], want, 1e-7)
raise SystemExit(c.summary())
PY
