#!/usr/bin/env bash
# bodies_aero.sh - a rigid body carrying a lifting surface: Hodges &
# Pierce's typical section written as a 2-D body
# (examples/typical_section_body.lgr) against its closed forms and against
# the hand-written section (examples/hodges_pierce_section.lgr).
#
#   - divergence at sqrt(mu r^2 / (1 + 2a)) b omega_alpha = sqrt(8) * 50
#     m/s, to 1e-9 relative (p-k and k);
#   - flutter at 2.18391 b omega_alpha (the published figure, 6 digits:
#     to 5e-6 relative) and omega_F = 0.64898 omega_alpha (5e-5);
#   - flutter and divergence speeds, frequencies and the in-vacuo omegas
#     equal the hand-written model's to 1e-9 relative;
#   - the linearized M and K (modes --json) equal the hand-written ones to
#     1e-12 relative, and the body's kinetic energy at a large pitch is the
#     exact one, not the linearized one (derive --at).
set -u
. "$(dirname "$0")/lib/common.bash"
exec "$PYTHON" - <<'PY'
import math
from lgcheck import Checker, example, at_arg

c = Checker()
BODY = example("typical_section_body.lgr")
HAND = example("hodges_pierce_section.lgr")
b, wa, a, r2, mu, xa = 1.0, 50.0, -0.2, 0.24, 20.0, 0.1
rho, span = 1.225, 1.0
m = mu * math.pi * rho * b * b * span

for method in ("pk", "k"):
    args = ["flutter", None, "--speeds", "10:150:57", "--method", method, "--json"]
    jb = c.json("flutter --method %s (body)" % method, [args[0], BODY] + args[2:])
    jh = c.json("flutter --method %s (hand-written)" % method, [args[0], HAND] + args[2:])
    if not jb or not jh:
        continue
    ud = math.sqrt(mu * r2 / (1 + 2 * a)) * b * wa
    c.near("%s: divergence speed sqrt(mu r^2/(1+2a)) b w_a" % method,
           jb["divergence"]["speed"], ud, 1e-9 * ud)
    if method == "pk":
        c.near("pk: flutter speed 2.18391 b w_a", jb["flutter"]["speed"], 2.18391 * b * wa,
               5e-6 * 2.18391 * b * wa)
        c.near("pk: flutter frequency 0.64898 w_a", jb["flutter"]["omega"], 0.64898 * wa,
               5e-5 * 0.64898 * wa)
    for key in ("speed", "omega", "k"):
        x, y = jb["flutter"][key], jh["flutter"][key]
        c.near("%s: flutter %s equals the hand-written section's" % (method, key), x, y,
               1e-9 * abs(y))
    c.vec("%s: in-vacuo omegas equal the hand-written section's" % method,
          jb["in_vacuo_omega"], jh["in_vacuo_omega"], 1e-9)

mb = c.json("modes --json (body)", ["modes", BODY, "--json"])
mh = c.json("modes --json (hand-written)", ["modes", HAND, "--json"])
if mb and mh:
    for key in ("mass_matrix", "stiffness_matrix"):
        flat_b = [x for row in mb[key] for x in row]
        flat_h = [x for row in mh[key] for x in row]
        c.vec("modes: %s equals the hand-written one" % key, flat_b, flat_h, 1e-12)

# At alpha = 1 rad the body's T is exact: M_h,alpha = S_alpha cos(alpha).
al = 1.0
j = c.json("derive at alpha = 1", ["derive", BODY, "--format", "json",
                                   "--at", at_arg({"alpha": al})])
if j:
    c.near("derive: M[h, alpha] = S_alpha cos(alpha) at a large pitch",
           j["mass_matrix"][0][1], m * b * xa * math.cos(al), 1e-12 * m * b)
    c.near("derive: M[alpha, alpha] = I_alpha at any pitch",
           j["mass_matrix"][1][1], m * b * b * r2, 1e-12 * m * b * b)
raise SystemExit(c.summary())
PY
