"""lgsympy.py - the SymPy side of the tests that compare `lagrange derive`
with SymPy's physics.mechanics (frames_sympy.sh, bodies_sympy.sh): M and f
of LagrangesMethod as numeric functions, and the comparison at random
states.  Imported only by tests that need SymPy (they check for it first)."""
import random

import sympy as sp
import sympy.physics.mechanics as me

from lgcheck import tmpfile, at_arg

t = me.dynamicsymbols._t


def numeric(q, L, forces, N):
    """M(q, q', t) and f of LagrangesMethod as functions of (q values, q'
    values, t)."""
    lm = me.LagrangesMethod(L, q, forcelist=forces or None, frame=N)
    lm.form_lagranges_equations()
    n = len(q)
    qs = sp.symbols("x0:%d" % n)
    us = sp.symbols("u0:%d" % n)
    ts = sp.Symbol("tt")
    sub = {qi.diff(t): ui for qi, ui in zip(q, us)}
    sub2 = {qi: xi for qi, xi in zip(q, qs)}
    M = lm.mass_matrix.subs(sub).subs(sub2).subs(t, ts)
    f = lm.forcing.subs(sub).subs(sub2).subs(t, ts)
    return (sp.lambdify([qs, us, ts], M.tolist(), "math"),
            sp.lambdify([qs, us, ts], list(f), "math"))


def compare(c, label, text, build, names, rtol, states=3):
    """The model `text` against SymPy's `build()` = (q, L, forces, N): M and
    f of `derive --format json --at` at `states` random states, norm-wise
    relative to rtol (the caller seeds `random`).  Returns the model's path."""
    path = tmpfile(label + ".lgr", text)
    Mf, ff = numeric(*build())
    for s in range(states):
        q = [random.uniform(-1.5, 1.5) for _ in names]
        v = [random.uniform(-2, 2) for _ in names]
        tt = random.uniform(0, 3)
        at = {"t": tt}
        for name, qk, vk in zip(names, q, v):
            at[name] = qk
            at[name + "'"] = vk
        j = c.json("%s: derive at state %d" % (label, s + 1),
                   ["derive", path, "--format", "json", "--at", at_arg(at)])
        if j is None:
            continue
        c.check("%s: coordinates" % label, j.get("coordinates") == names,
                "got %r" % j.get("coordinates"))
        M = [[float(x) for x in row] for row in Mf(q, v, tt)]
        f = [float(x) for x in ff(q, v, tt)]
        c.vec("%s: mass_matrix at state %d" % (label, s + 1), j.get("mass_matrix"), M, rtol)
        c.vec("%s: forcing at state %d" % (label, s + 1), j.get("forcing"), f, rtol)
    return path
