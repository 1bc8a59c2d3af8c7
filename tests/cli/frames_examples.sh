#!/usr/bin/env bash
# frames_examples.sh - the example written with frames against its closed
# forms: examples/spherical_pendulum_frames.lgr.
#
#   - derive at the conical pendulum's state (th = th0, th' = 0, ph'^2 =
#     g / (l cos th0)) gives th'' = 0: f[th] vanishes to 1e-12 of m g l
#     sin(th0), and not at another rate;
#   - simulate from the example's init (that steady rate, to 7 digits)
#     keeps th within 1e-5 of th0 for 5 s;
#   - its M and f equal those of examples/spherical_pendulum.lgr (the same
#     pendulum written with components) at three states, to 1e-12.
set -u
. "$(dirname "$0")/lib/common.bash"
exec "$PYTHON" - <<'PY'
import math
from lgcheck import Checker, example, at_arg, parse_csv

c = Checker()
FRAMES = example("spherical_pendulum_frames.lgr")
PLAIN = example("spherical_pendulum.lgr")
m, l, g, th0 = 1.0, 1.0, 9.81, 0.8
rate = math.sqrt(g / (l * math.cos(th0)))


def f_at(model, th, ph, dth, dph, sets=()):
    args = ["derive", model, "--format", "json",
            "--at", at_arg({"th": th, "ph": ph, "th'": dth, "ph'": dph, "t": 0.0})]
    for kv in sets:
        args += ["--set", kv]
    return c.json("derive %s" % model, args)


j = f_at(FRAMES, th0, 0.3, 0.0, rate)
if j:
    c.near("conical pendulum: th'' = 0 at ph'^2 = g/(l cos th0)", j["forcing"][0], 0.0,
           1e-12 * m * g * l * math.sin(th0))
    c.near("conical pendulum: ph'' = 0 there too", j["forcing"][1], 0.0, 1e-12)
j = f_at(FRAMES, th0, 0.3, 0.0, 1.1 * rate)
if j:
    c.check("conical pendulum: a faster rate lifts the bob", j["forcing"][0] > 1e-3,
            "f[th] = %r" % j["forcing"][0])

r = c.call("simulate the conical pendulum",
           ["simulate", FRAMES, "--t-end", "5", "--dt", "0.05", "--rtol", "1e-10",
            "--atol", "1e-12"])
if r:
    header, rows = parse_csv(r.out)
    k = header.index("th")
    worst = max(abs(row[k] - th0) for row in rows)
    c.check("conical pendulum: th stays at th0 for 5 s", len(rows) > 50 and worst < 1e-5,
            "max |th - th0| = %g over %d rows" % (worst, len(rows)))

sets = ["m=1.7", "l=0.65", "g=9.7"]
for i, (th, ph, dth, dph) in enumerate([(0.7321, -1.2093, 0.4417, -2.1356),
                                        (-0.2718, 0.5772, -1.4142, 0.6931),
                                        (1.9045, 0.1618, 3.0103, -0.4771)]):
    a, b = f_at(FRAMES, th, ph, dth, dph, sets), f_at(PLAIN, th, ph, dth, dph, sets)
    if a and b:
        c.vec("frames = components: M at state %d" % (i + 1), a["mass_matrix"],
              b["mass_matrix"], 1e-12)
        c.vec("frames = components: f at state %d" % (i + 1), a["forcing"], b["forcing"], 1e-12)
raise SystemExit(c.summary())
PY
