#!/usr/bin/python3
"""The SymPy peer of derive.py's rigid-body case: an n-link 3-D chain of
rods on universal joints, built with physics.mechanics the way its manual
does it (ReferenceFrame.orientnew 'Axis', Point.locatenew + v2pt_theory,
inertia(), RigidBody, Lagrangian, LagrangesMethod), the model of
gen_models.py's rigid_chain:

  frame A_i = B_(i-1).orientnew(Axis, a_i, B_(i-1).x)   (B_0 = N)
  frame B_i = A_i.orientnew(Axis, b_i, A_i.y)
  rod i from joint P_(i-1) to P_i = P_(i-1) - l B_i.z, mass centre at the
  middle, inertia (Ia, Ia, 0) in B_i, gravity -g N.z;

m, l, g and Ia are symbols (as lagrange keeps them).  One n per process, so
that the caller can stop it at a timeout.

Timed (time.perf_counter, one run): `build` (frames, points, bodies,
Lagrangian) and `form` (LagrangesMethod + form_lagranges_equations +
mass_matrix + forcing, what it takes to have M and f); `total` = both.
Then, outside the timing: M and f at the state given (m = l = 1, g = 9.81,
Ia = 1/12), written to OUT at once, and sympy.count_ops of M (all entries)
and f, written to OUT again when done (so a caller that stops the process
during the count keeps the times and values).

Usage: rigid_chain_sympy.py N OUT q1,...,q2n,u1,...,u2n
  (coordinates a1, b1, a2, b2, ...; u their rates)
"""
import json
import sys
import time

import sympy as sp
import sympy.physics.mechanics as me

VALUES = {"m": 1.0, "l": 1.0, "g": 9.81, "Ia": 1.0 / 12.0}


def build(n):
    """(q, bodies, N, first joint, (m, l, g, Ia)) of the n-link chain."""
    m, l, g, Ia = sp.symbols("m l g Ia")
    q = []
    for i in range(1, n + 1):
        q += me.dynamicsymbols(f"a{i} b{i}")
    N = me.ReferenceFrame("N")
    top = me.Point("P0")
    top.set_vel(N, 0)
    parent, joint, bodies = N, top, []
    for i in range(n):
        A = parent.orientnew(f"A{i + 1}", "Axis", [q[2 * i], parent.x])
        B = A.orientnew(f"B{i + 1}", "Axis", [q[2 * i + 1], A.y])
        G = joint.locatenew(f"G{i + 1}", -l / 2 * B.z)
        G.v2pt_theory(joint, N, B)
        nxt = joint.locatenew(f"P{i + 1}", -l * B.z)
        nxt.v2pt_theory(joint, N, B)
        bodies.append(me.RigidBody(f"rod{i + 1}", G, B, m, (me.inertia(B, Ia, Ia, 0), G)))
        parent, joint = B, nxt
    return q, bodies, N, top, (m, l, g, Ia)


def lagrangian(bodies, N, top, g):
    """T - V, V the weight of each rod at its mass centre's height."""
    V = sum(b.mass * g * b.masscenter.pos_from(top).dot(N.z) for b in bodies)
    return me.Lagrangian(N, *bodies) - V


def main(argv):
    if len(argv) != 4:
        sys.stderr.write(__doc__)
        return 2
    n, out = int(argv[1]), argv[2]
    state = [float(v) for v in argv[3].split(",")]
    rec = {"n": n}

    t0 = time.perf_counter()
    q, bodies, N, top, syms = build(n)
    L = lagrangian(bodies, N, top, syms[2])
    t1 = time.perf_counter()
    lm = me.LagrangesMethod(L, q, frame=N)
    lm.form_lagranges_equations()
    M, f = lm.mass_matrix, lm.forcing
    t2 = time.perf_counter()
    rec.update(build=t1 - t0, form=t2 - t1, total=t2 - t0)

    t = me.dynamicsymbols._t
    nq = len(q)
    xs, us = sp.symbols(f"x0:{nq}"), sp.symbols(f"u0:{nq}")
    sub = {qi.diff(t): ui for qi, ui in zip(q, us)}
    sub.update({qi: xi for qi, xi in zip(q, xs)})
    sub.update({s: VALUES[s.name] for s in syms})
    num = dict(zip(xs, state[:nq]))
    num.update(zip(us, state[nq:]))
    Mv = M.subs(sub).subs(num).evalf()
    fv = f.subs(sub).subs(num).evalf()
    rec["M"] = [[float(Mv[i, j]) for j in range(nq)] for i in range(nq)]
    rec["f"] = [float(fv[i]) for i in range(nq)]
    write(out, rec)

    rec["ops_M"] = int(sum(sp.count_ops(e) for e in M))
    rec["ops_f"] = int(sum(sp.count_ops(e) for e in f))
    write(out, rec)
    print(f"n={n}: build {rec['build']:.3f} s, form {rec['form']:.3f} s,"
          f" ops M {rec['ops_M']} f {rec['ops_f']}", flush=True)
    return 0


def write(path, rec):
    with open(path, "w") as fh:
        json.dump(rec, fh)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
