#!/usr/bin/env bash
# frames_sympy.sh - frames and vector algebra (`frame`, F.x, dot, cross,
# norm, omega, der) against SymPy's physics.mechanics.
#
# Two models use every vector function: a 3-D one with a yaw-pitch-roll
# chain whose first angle turns with t (rheonomic), two particles written
# in the rotated frames, rotor-like kinetic terms of omega(), a spring
# along norm(), a load with der() and cross(); and a 2-D double pendulum
# written with frames, omega() as a scalar.  The same systems are built
# with ReferenceFrame.orientnew('Axis'), Point.locatenew, .dt(N) and
# LagrangesMethod, and `lagrange derive --format json --at STATE` must give
# the same M and f at random states, to 1e-10 norm-wise relative.  `check`
# lists the frames.  Without SymPy it fails, saying so (`make test`
# installs python3-sympy: scripts/install-deps.sh --test).
set -u
. "$(dirname "$0")/lib/common.bash"
if ! "$PYTHON" -c "import sympy.physics.mechanics" 2>/dev/null; then
    echo "frames_sympy: python3-sympy is not installed (scripts/install-deps.sh --test installs it)"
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
random.seed(16)
t = me.dynamicsymbols._t

MODEL3 = """
param m1 = 1.3, m2 = 0.7, l1 = 0.9, l2 = 0.6, d = 0.25, g = 9.81, J = 0.35
param k = 40, L0 = 0.5, c = 0.8, W = 1.7, e = 0.3
coord ps, th, ph
frame A = rotate(N, z, ps + W*t)
frame B = rotate(A, y, th)
frame C = rotate(B, x, ph)
point P1 = l1*B.x
point P2 = P1 + l2*C.z + d*C.y
point Q = (0.2, -0.4, 1.1)
mass m1 at P1
mass m2 at P2
gravity (0, 0, -g)
kinetic 1/2*J*dot(omega(C), C.z)^2 + 1/2*J*norm(cross(omega(B), B.x))^2
potential 1/2*k*(norm(P2 - Q) - L0)^2
load -c*der(P2) + e*cross(N.z, P2) at P2
"""


def sympy3():
    m1, m2, l1, l2, d, g, J = 1.3, 0.7, 0.9, 0.6, 0.25, 9.81, 0.35
    k, L0, cc, W, e = 40, 0.5, 0.8, 1.7, 0.3
    q = me.dynamicsymbols("ps th ph")
    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", [q[0] + W * t, N.z])
    B = A.orientnew("B", "Axis", [q[1], A.y])
    C = B.orientnew("C", "Axis", [q[2], B.x])
    O = me.Point("O")
    O.set_vel(N, 0)
    P1 = O.locatenew("P1", l1 * B.x)
    P2 = P1.locatenew("P2", l2 * C.z + d * C.y)
    r1, r2 = P1.pos_from(O), P2.pos_from(O)
    v1, v2 = r1.dt(N), r2.dt(N)
    rq = 0.2 * N.x - 0.4 * N.y + 1.1 * N.z
    wB, wC = B.ang_vel_in(N), C.ang_vel_in(N)
    T = (m1 * v1.dot(v1) + m2 * v2.dot(v2)) / 2
    T += J * wC.dot(C.z) ** 2 / 2 + J * wB.cross(B.x).magnitude() ** 2 / 2
    V = m1 * g * r1.dot(N.z) + m2 * g * r2.dot(N.z)
    V += k * ((r2 - rq).magnitude() - L0) ** 2 / 2
    P2.set_vel(N, v2)
    F = -cc * v2 + e * N.z.cross(r2)
    return q, T - V, [(P2, F)], N


MODEL2 = """
param m1 = 1.1, m2 = 0.8, l1 = 0.75, l2 = 1.2, g = 9.81, J = 0.2, k = 25, L0 = 0.4, c = 0.6
coord a, b
frame A = rotate(N, z, a)
frame B = rotate(A, z, b)
point P1 = -l1*A.y
point P2 = P1 - l2*B.y + 0.1*B.x
point H = (0.3, 0.5)
mass m1 at P1
mass m2 at P2
gravity (0, -g)
kinetic 1/2*J*omega(B)^2
potential 1/2*k*(norm(P2 - H) - L0)^2
load -c*der(P1) at P1
"""


def sympy2():
    m1, m2, l1, l2, g, J, k, L0, cc = 1.1, 0.8, 0.75, 1.2, 9.81, 0.2, 25, 0.4, 0.6
    q = me.dynamicsymbols("a b")
    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", [q[0], N.z])
    B = A.orientnew("B", "Axis", [q[1], A.z])
    O = me.Point("O")
    P1 = O.locatenew("P1", -l1 * A.y)
    P2 = P1.locatenew("P2", -l2 * B.y + 0.1 * B.x)
    r1, r2 = P1.pos_from(O), P2.pos_from(O)
    v1, v2 = r1.dt(N), r2.dt(N)
    w = B.ang_vel_in(N).dot(N.z)
    T = (m1 * v1.dot(v1) + m2 * v2.dot(v2)) / 2 + J * w ** 2 / 2
    V = m1 * g * r1.dot(N.y) + m2 * g * r2.dot(N.y)
    V += k * ((r2 - 0.3 * N.x - 0.5 * N.y).magnitude() - L0) ** 2 / 2
    P1.set_vel(N, v1)
    return q, T - V, [(P1, -cc * v1)], N


p3 = sympy_compare(c, "euler-3d", MODEL3, sympy3, ["ps", "th", "ph"], RTOL)
sympy_compare(c, "pendulum-2d", MODEL2, sympy2, ["a", "b"], RTOL)

r = run(["check", p3])
c.check("check lists the frames",
        r.rc == 0 and "frames (3): A = rotate(N, z, " in r.out
        and "B = rotate(A, y, th), C = rotate(B, x, ph)" in r.out, r.describe() + r.out)
sys_exit = c.summary()
raise SystemExit(sys_exit)
PY
