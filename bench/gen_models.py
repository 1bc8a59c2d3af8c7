#!/usr/bin/python3
"""Writes the benchmark models in lagrange's model language.

  pendulum N   an N-link planar pendulum: absolute angles th1..thN from the
               downward vertical, bob i at x = sum_{j<=i} l_j sin th_j,
               y = -sum_{j<=i} l_j cos th_j, m_i = l_i = 1, g = 9.81, started
               from th_i = 0.5 at rest -- exactly the model of the peers
               lagrange_pendulum.py, simulate_pendulum.py and pendulum_ref.c.
  chain N      a fixed-free chain of N equal masses m and springs k
               (m = k = 1): T = sum 1/2 m qi'^2,
               V = 1/2 k q1^2 + sum_{i>1} 1/2 k (qi - q(i-1))^2 -- the matrices
               of the peer eigen_chain.py.

Usage:
  gen_models.py DIR pendulum 2,3,4      -> DIR/pendulum_2.lg ...
  gen_models.py DIR chain 500,1000      -> DIR/chain_500.lg ...
  gen_models.py DIR rigid_chain 2,3     -> DIR/rigid_chain_2.lg ...
Prints the paths written, one a line.

The chain's energies go one term per `kinetic`/`potential` line (the lines
add up), so a large N never becomes one enormous source line or one deeply
nested sum for the parser.
"""
import os
import sys


def pendulum(n):
    lines = [f"# {n}-link planar pendulum (absolute angles), as the SymPy peers",
             "param g = 9.81"]
    for i in range(1, n + 1):
        lines.append(f"param m{i} = 1, l{i} = 1")
    lines.append("coord " + ", ".join(f"th{i} [rad]" for i in range(1, n + 1)))
    for i in range(1, n + 1):
        link = f"(l{i}*sin(th{i}), -l{i}*cos(th{i}))"
        lines.append(f"point p{i} = " + (link if i == 1 else f"p{i - 1} + {link}"))
    for i in range(1, n + 1):
        lines.append(f"mass m{i} at p{i}")
    lines.append("gravity (0, -g)")
    lines.append("init " + ", ".join(f"th{i} = 0.5" for i in range(1, n + 1)))
    return "\n".join(lines) + "\n"


def chain(n):
    lines = [f"# fixed-free chain of {n} equal masses and springs, as eigen_chain.py",
             "param m = 1 [kg], k = 1 [N/m]"]
    for i in range(0, n, 20):
        lines.append("coord " + ", ".join(f"q{j} [m]" for j in range(i + 1, min(n, i + 20) + 1)))
    for i in range(1, n + 1):
        lines.append(f"kinetic 1/2*m*q{i}'^2")
    lines.append("potential 1/2*k*q1^2")
    for i in range(2, n + 1):
        lines.append(f"potential 1/2*k*(q{i} - q{i - 1})^2")
    return "\n".join(lines) + "\n"


def rigid_chain(n):
    lines = [f"# {n}-link 3-D chain of rods on universal joints, as rigid_chain_sympy.py",
             "param m = 1, l = 1, g = 9.81",
             "param Ia = m*l^2/12",
             "coord " + ", ".join(f"a{i}, b{i}" for i in range(1, n + 1)),
             "point P0 = (0, 0, 0)"]
    for i in range(1, n + 1):
        parent = "N" if i == 1 else f"B{i - 1}"
        lines.append(f"frame A{i} = rotate({parent}, x, a{i})")
        lines.append(f"frame B{i} = rotate(A{i}, y, b{i})")
        lines.append(f"point G{i} = P{i - 1} - l/2*B{i}.z")
        lines.append(f"point P{i} = P{i - 1} - l*B{i}.z")
        lines.append(f"body rod{i} mass = m, inertia = (Ia, Ia, 0), frame = B{i}, at = G{i}")
    lines.append("gravity (0, 0, -g)")
    return "\n".join(lines) + "\n"


KINDS = {"pendulum": pendulum, "chain": chain, "rigid_chain": rigid_chain}


def main(argv):
    if len(argv) != 4 or argv[2] not in KINDS:
        sys.stderr.write(__doc__)
        return 2
    outdir, kind = argv[1], argv[2]
    make = KINDS[kind]
    os.makedirs(outdir, exist_ok=True)
    for tok in argv[3].split(","):
        n = int(tok)
        if n < 1:
            sys.stderr.write(f"gen_models.py: N must be >= 1, got {n}\n")
            return 2
        path = os.path.join(outdir, f"{kind}_{n}.lg")
        with open(path, "w") as fh:
            fh.write(make(n))
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
