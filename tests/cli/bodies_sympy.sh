#!/usr/bin/env bash
# bodies_sympy.sh - rigid bodies (`body NAME mass = .., inertia = ..,
# frame = .., at = ..`) and torques (`torque VEXPR on FRAME`) against
# SymPy's physics.mechanics (RigidBody, inertia(), LagrangesMethod with
# (frame, torque) and (point, force) in its forcelist).
#
# Four models:
#   top-3d     one body with a full inertia tensor (all six components, a
#              physical tensor), a 3-2-1 chain of frames, its mass centre
#              off the rotation point, on a base sliding along an incline
#              (an extra coordinate), gravity, a torque -c omega(C) plus a
#              constant vector of another frame, and a load at a point of
#              the body that is not its mass centre;
#   gimbal-3d  two linked bodies on a turntable driven at W (rheonomic:
#              an angle W*t), one with principal inertia only, the other
#              with a full tensor, a spring-damper torque between them
#              (equal and opposite on both frames);
#   links-2d   a 2-D double compound pendulum: scalar inertias, a scalar
#              joint torque `torque tau on A` and `torque -tau on B`;
#   cart-rod   a block whose frame is N (no rotation) carrying a slender
#              rod, inertia = (a, a, 0), as a spherical pendulum.
# `lagrange derive --format json --at STATE` must give SymPy's M and f at
# three random states each, to 1e-10 norm-wise relative; `check` lists the
# bodies.  Without SymPy it fails, saying so (`make test` installs
# python3-sympy: scripts/install-deps.sh --test).
set -u
. "$(dirname "$0")/lib/common.bash"
if ! "$PYTHON" -c "import sympy.physics.mechanics" 2>/dev/null; then
    echo "bodies_sympy: python3-sympy is not installed (scripts/install-deps.sh --test installs it)"
    echo "0 passed, 1 failed"
    exit 1
fi
exec "$PYTHON" - <<'PY'
import random
import sympy as sp
import sympy.physics.mechanics as me
from lgcheck import Checker, run
from lgsympy import compare as sympy_compare

RTOL = 1e-10
c = Checker()
random.seed(17)
t = me.dynamicsymbols._t


def moving(name, origin, r, N):
    """A point at r from the fixed origin, its velocity d r/dt in N."""
    p = origin.locatenew(name, r)
    p.set_vel(N, r.dt(N))
    return p


def body(name, G, frame, mass, I):
    return me.RigidBody(name, G, frame, mass, (I, G))


# ---- 1. one body, full tensor, 3-2-1, moving base, torque and load --------

TOP = """
param m = 1.3, g = 9.81, l = 0.5, d = 0.1, k = 3, c = 0.4, c2 = 0.25
param Ixx = 0.2, Iyy = 0.3, Izz = 0.15, Ixy = 0.01, Iyz = -0.02, Izx = 0.03
coord ps, th, ph, x
frame A = rotate(N, z, ps)
frame B = rotate(A, y, th)
frame C = rotate(B, x, ph)
point O = (0.6*x, 0, 0.8*x)
point G = O + l*C.z + d*C.x
point P = O + 0.7*C.z - 0.2*C.y
body top mass = m, inertia = (Ixx, Iyy, Izz, Ixy, Iyz, Izx), frame = C, at = G
gravity (0, 0, -g)
potential 1/2*k*x^2
torque -c*omega(C) + 0.2*B.y on C
load -c2*der(P) + (0.3, 0, 0.1) at P
"""

# The tensor above is physical: positive principal moments obeying the
# triangle inequality (checked below from its eigenvalues).
TOP_TENSOR = [[0.2, 0.01, 0.03], [0.01, 0.3, -0.02], [0.03, -0.02, 0.15]]


def sympy_top():
    m, g, l, d, k, cc, c2 = 1.3, 9.81, 0.5, 0.1, 3, 0.4, 0.25
    q = me.dynamicsymbols("ps th ph x")
    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", [q[0], N.z])
    B = A.orientnew("B", "Axis", [q[1], A.y])
    C = B.orientnew("C", "Axis", [q[2], B.x])
    O0 = me.Point("O0")
    O0.set_vel(N, 0)
    base = 0.6 * q[3] * N.x + 0.8 * q[3] * N.z
    G = moving("G", O0, base + l * C.z + d * C.x, N)
    P = moving("P", O0, base + 0.7 * C.z - 0.2 * C.y, N)
    I = me.inertia(C, 0.2, 0.3, 0.15, 0.01, -0.02, 0.03)
    T = body("top", G, C, m, I).kinetic_energy(N)
    V = m * g * G.pos_from(O0).dot(N.z) + k * q[3] ** 2 / 2
    tau = -cc * C.ang_vel_in(N) + 0.2 * B.y
    load = -c2 * P.vel(N) + 0.3 * N.x + 0.1 * N.z
    return q, T - V, [(C, tau), (P, load)], N


# ---- 2. two bodies on a driven turntable (rheonomic) ----------------------

GIMBAL = """
param m1 = 0.9, m2 = 0.6, l1 = 0.8, d2 = 0.35, e = 0.05, g = 9.81, W = 1.3
param J1 = 0.05, J2 = 0.07, J3 = 0.02, k = 4, c = 0.3
coord th, ph, be
frame A = rotate(N, z, W*t)
frame B = rotate(A, x, th)
frame C = rotate(B, y, ph)
frame D = rotate(C, x, be)
point O = (0, 0, 0)
point G1 = O - l1/2*C.z
point P1 = O - l1*C.z
point G2 = P1 - d2*D.z + e*D.x
body link mass = m1, inertia = (J1, J2, J3), frame = C, at = G1
body bob mass = m2, inertia = (0.03, 0.04, 0.02, 0.004, -0.003, 0.002), frame = D, at = G2
gravity (0, 0, -g)
torque -k*be*C.x - c*(omega(D) - omega(C)) on D
torque k*be*C.x + c*(omega(D) - omega(C)) on C
"""


def sympy_gimbal():
    m1, m2, l1, d2, e, g, W = 0.9, 0.6, 0.8, 0.35, 0.05, 9.81, 1.3
    J1, J2, J3, k, cc = 0.05, 0.07, 0.02, 4, 0.3
    q = me.dynamicsymbols("th ph be")
    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", [W * t, N.z])
    B = A.orientnew("B", "Axis", [q[0], A.x])
    C = B.orientnew("C", "Axis", [q[1], B.y])
    D = C.orientnew("D", "Axis", [q[2], C.x])
    O = me.Point("O")
    O.set_vel(N, 0)
    G1 = moving("G1", O, -l1 / 2 * C.z, N)
    G2 = moving("G2", O, -l1 * C.z - d2 * D.z + e * D.x, N)
    b1 = body("link", G1, C, m1, me.inertia(C, J1, J2, J3))
    b2 = body("bob", G2, D, m2, me.inertia(D, 0.03, 0.04, 0.02, 0.004, -0.003, 0.002))
    T = b1.kinetic_energy(N) + b2.kinetic_energy(N)
    V = g * (m1 * G1.pos_from(O).dot(N.z) + m2 * G2.pos_from(O).dot(N.z))
    tau = -k * q[2] * C.x - cc * (D.ang_vel_in(N) - C.ang_vel_in(N))
    return q, T - V, [(D, tau), (C, -tau)], N


# ---- 3. 2-D: two links, scalar inertias, a joint torque -------------------

LINKS = """
param m1 = 1.1, m2 = 0.7, l1 = 0.9, l2 = 0.6, g = 9.81, I1 = 0.08, I2 = 0.03
param k = 6, c = 0.2, tau0 = 0.5
coord a, b
frame A = rotate(N, z, a)
frame B = rotate(A, z, b)
point P1 = -l1*A.y
point G1 = -l1/2*A.y + 0.05*A.x
point G2 = P1 - l2/2*B.y
body upper mass = m1, inertia = I1, frame = A, at = G1
body lower mass = m2, inertia = I2, frame = B, at = G2
gravity (0, -g)
let tau = k*b + c*b' - tau0
torque tau on A
torque -tau on B
"""


def sympy_links():
    m1, m2, l1, l2, g, I1, I2, k, cc, tau0 = 1.1, 0.7, 0.9, 0.6, 9.81, 0.08, 0.03, 6, 0.2, 0.5
    q = me.dynamicsymbols("a b")
    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", [q[0], N.z])
    B = A.orientnew("B", "Axis", [q[1], A.z])
    O = me.Point("O")
    O.set_vel(N, 0)
    G1 = moving("G1", O, -l1 / 2 * A.y + 0.05 * A.x, N)
    G2 = moving("G2", O, -l1 * A.y - l2 / 2 * B.y, N)
    # planar: only the z moment matters (omega is along z); x, y ones are 0
    b1 = body("upper", G1, A, m1, me.inertia(A, 0, 0, I1))
    b2 = body("lower", G2, B, m2, me.inertia(B, 0, 0, I2))
    T = b1.kinetic_energy(N) + b2.kinetic_energy(N)
    V = g * (m1 * G1.pos_from(O).dot(N.y) + m2 * G2.pos_from(O).dot(N.y))
    tau = k * q[1] + cc * q[1].diff(t) - tau0
    return q, T - V, [(A, tau * N.z), (B, -tau * N.z)], N


# ---- 4. a body in frame N and a slender rod -------------------------------

CART = """
param M = 2.0, m = 0.5, l = 1.2, a = 0.06, g = 9.81, Jb = 0.4, k = 5
coord x, y, ph, th
frame A = rotate(N, z, ph)
frame B = rotate(A, x, th)
point P = (x, y, 0)
point G = P - l/2*B.z
body cart mass = M, inertia = (Jb, Jb, Jb), frame = N, at = P
body rod mass = m, inertia = (a, a, 0), frame = B, at = G
gravity (0, 0, -g)
potential 1/2*k*(x^2 + y^2)
"""


def sympy_cart():
    M, m, l, a, g, Jb, k = 2.0, 0.5, 1.2, 0.06, 9.81, 0.4, 5
    q = me.dynamicsymbols("x y ph th")
    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", [q[2], N.z])
    B = A.orientnew("B", "Axis", [q[3], A.x])
    O = me.Point("O")
    O.set_vel(N, 0)
    P = moving("P", O, q[0] * N.x + q[1] * N.y, N)
    G = moving("G", O, q[0] * N.x + q[1] * N.y - l / 2 * B.z, N)
    b1 = body("cart", P, N, M, me.inertia(N, Jb, Jb, Jb))
    b2 = body("rod", G, B, m, me.inertia(B, a, a, 0))
    T = b1.kinetic_energy(N) + b2.kinetic_energy(N)
    V = m * g * G.pos_from(O).dot(N.z) + k * (q[0] ** 2 + q[1] ** 2) / 2
    return q, T - V, [], N


moments = sorted(float(e) for e in sp.Matrix(TOP_TENSOR).eigenvals(multiple=True))
c.check("top-3d: the tensor is physical (principal moments %s)" % moments,
        moments[0] > 0 and moments[0] + moments[1] >= moments[2])

paths = {}
paths["top"] = sympy_compare(c, "top-3d", TOP, sympy_top, ["ps", "th", "ph", "x"], RTOL)
paths["gimbal"] = sympy_compare(c, "gimbal-3d", GIMBAL, sympy_gimbal, ["th", "ph", "be"], RTOL)
paths["links"] = sympy_compare(c, "links-2d", LINKS, sympy_links, ["a", "b"], RTOL)
paths["cart"] = sympy_compare(c, "cart-rod", CART, sympy_cart, ["x", "y", "ph", "th"], RTOL)

# `check` lists every body: the count, then one line each with its mass,
# inertia, the chain of frames from N and its point.
LISTED = {
    "top": ["bodies (1):",
            "  top: mass m, inertia (Ixx, Iyy, Izz, Ixy, Iyz, Izx), frame C (N -> A -> B -> C), at G"],
    "gimbal": ["bodies (2):",
               "  link: mass m1, inertia (J1, J2, J3), frame C (N -> A -> B -> C), at G1",
               "  bob: mass m2, inertia (0.03, 0.04, 0.02, 0.004, -0.003, 0.002),"
               " frame D (N -> A -> B -> C -> D), at G2"],
    "links": ["bodies (2):",
              "  upper: mass m1, inertia I1, frame A (N -> A), at G1",
              "  lower: mass m2, inertia I2, frame B (N -> A -> B), at G2"],
    "cart": ["bodies (2):",
             "  cart: mass M, inertia (Jb, Jb, Jb), frame N, at P",
             "  rod: mass m, inertia (a, a, 0), frame B (N -> A -> B), at G"],
}
for key, lines in LISTED.items():
    r = run(["check", paths[key]])
    out = r.out.splitlines()
    missing = [ln for ln in lines if ln not in out]
    c.check("check lists the bodies of %s" % key, r.rc == 0 and not missing,
            r.describe() + " missing %r in:\n%s" % (missing, r.out))
raise SystemExit(c.summary())
PY
