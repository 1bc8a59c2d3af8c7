#!/usr/bin/env bash
# modes_steady.sh - `lagrange modes --about` with velocities: the modes about
# a steady motion (issue 17), against the Routhian reduction's closed forms.
#
#   particle on a cone    half-angle al, vertex down, s along the surface,
#                         ph the azimuth (cyclic): T = 1/2 m (s'^2 + s^2
#                         sin(al)^2 ph'^2), V = m g s cos(al).  Steady orbit
#                         at the rate W: s0 = g cos(al) / (W^2 sin(al)^2);
#                         the effective potential U = p^2/(2 m s^2 sin^2 al)
#                         + m g s cos al (p = m s^2 sin^2 al W) gives the
#                         radial frequency omega^2 = U''(s0)/m
#                         = 3 p^2/(m^2 s0^4 sin^2 al) = 3 W^2 sin^2 al.
#   heavy symmetric top   examples/heavy_top.lgr about its steady precession
#                         (th0, ph' = W, ps' = n - W cos th0): with the
#                         momenta p_ps = I3 n, p_ph = I1 sin^2 th0 W + I3 n
#                         cos th0, U(th) = (p_ph - p_ps cos th)^2 /
#                         (2 I1 sin^2 th) + m g l cos th and the nutation
#                         omega^2 = U''(th0)/I1 (U'' by SymPy, exactly).
#   Newton finds the orbit's s0 from a start away from it; the steady
#   velocities are reported; a velocity of a coordinate that is not cyclic
#   is refused (exit 2) naming the cyclic ones; --count K keeps the K lowest
#   modes and --no-shapes drops the shapes from the JSON.
set -u
. "$(dirname "$0")/lib/common.bash"
exec "$PYTHON" - <<'PY'
import math
from lgcheck import Checker, tmpfile, example, run

RTOL = 1e-9
c = Checker()
m, g, al, W = 1.3, 9.81, 0.6, 2.5
cone = tmpfile("cone.lgr", """param m = %r, g = %r, al = %r
coord s, ph
kinetic 1/2*m*(s'^2 + s^2*sin(al)^2*ph'^2)
potential m*g*s*cos(al)
""" % (m, g, al))
s0 = g * math.cos(al) / (W ** 2 * math.sin(al) ** 2)
j = c.json("cone: modes about the steady orbit",
           ["modes", cone, "--json", "--about", "s=%r,ph'=%r" % (1.5 * s0, W)])
if j:
    c.rel("cone: Newton finds the orbit's radius s0 = g cos(al)/(W^2 sin(al)^2)",
          j["equilibrium"][0], s0, RTOL)
    c.vec("cone: the steady velocities are reported", j.get("steady_velocities"), [0, W],
          RTOL)
    osc = [md for md in j["modes"] if md.get("oscillatory") and md["omega"] > 1e-6]
    c.check("cone: one oscillating mode", len(osc) == 1, repr(j["modes"]))
    if osc:
        c.rel("cone: radial frequency omega^2 = 3 W^2 sin^2(al)", osc[0]["omega"] ** 2,
              3 * W ** 2 * math.sin(al) ** 2, RTOL)
r = run(["modes", cone, "--about", "s=%r,ph'=%r" % (s0, W)])
c.check("cone: the table says steady motion and its velocities",
        r.rc == 0 and r.out.startswith("steady motion (Newton") and "ph' = 2.5" in r.out,
        r.describe() + r.out[:300])
j = c.json("cone: --count 1 --no-shapes",
           ["modes", cone, "--json", "--count", "1", "--no-shapes", "--about",
            "s=%r,ph'=%r" % (s0, W)])
if j:
    c.check("cone: --count 1 keeps the lowest mode only, --no-shapes drops the shapes",
            len(j["modes"]) == 1 and "shape" not in j["modes"][0]
            and j["modes"][0]["omega"] == 0.0, repr(j["modes"]))
r = run(["modes", cone, "--about", "s=1,s'=0.5"])
c.check("cone: s' is refused: s is not cyclic (exit 2, naming ph)",
        r.rc == 2 and "not cyclic" in r.err and "(ph)" in r.err, r.describe())

try:
    import sympy as sp
except ImportError:
    sp = None
c.check("SymPy present (make test installs python3-sympy)", sp is not None)
if sp:
    mt, gt, lt, I1c, I3, th0, n = 0.5, 9.81, 0.04, 2.0e-4, 4.0e-4, 0.5, 150.0
    I1 = I1c + mt * lt ** 2
    Wt = (I3 * n - math.sqrt((I3 * n) ** 2 - 4 * I1 * math.cos(th0) * mt * gt * lt)) / (
        2 * I1 * math.cos(th0))
    p_ps = I3 * n
    p_ph = I1 * math.sin(th0) ** 2 * Wt + I3 * n * math.cos(th0)
    th = sp.Symbol("th")
    U = (p_ph - p_ps * sp.cos(th)) ** 2 / (2 * I1 * sp.sin(th) ** 2) + mt * gt * lt * sp.cos(th)
    c.near("top: the closed-form state is a steady precession (U'(th0) = 0)",
           float(sp.diff(U, th).subs(th, th0)), 0.0, 1e-12 * mt * gt * lt)
    w2 = float(sp.diff(U, th, 2).subs(th, th0)) / I1
    about = "th=%r,ph'=%r,ps'=%r" % (th0, Wt, n - Wt * math.cos(th0))
    j = c.json("top: modes about the steady precession",
               ["modes", example("heavy_top.lgr"), "--json", "--about", about])
    if j:
        osc = [md for md in j["modes"] if md.get("oscillatory") and md["omega"] > 1e-6]
        c.check("top: one oscillating mode (the nutation)", len(osc) == 1, repr(j["modes"]))
        if osc:
            c.rel("top: nutation omega^2 = U''(th0)/I1 (Routhian)", osc[0]["omega"] ** 2, w2,
                  RTOL)
        c.rel("top: th stays th0", j["equilibrium"][1], th0, RTOL)
raise SystemExit(c.summary())
PY
