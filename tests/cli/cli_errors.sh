#!/usr/bin/env bash
# cli_errors.sh - bad invocations and bad models, and what the program must
# do with them: the exit status of include/lagrange.h's lg_status (1 model
# error, 2 usage, 3 numerical, 4 input/output), a message on standard
# error, model errors located as FILE:LINE:COL: error: (FILE is <stdin> for
# `-`), and no result presented: nothing on standard output for a model or
# usage error or a failed derive/modes, and never a "nan" or "inf" there.
set -u
. "$(dirname "$0")/lib/common.bash"
exec "$PYTHON" - <<'PY'
import os
import re
import sys
from lgcheck import Checker, run, tmpfile, example, TMP

c = Checker()
OK = "coord x\nkinetic 1/2*x'^2\npotential 1/2*x^2\n"
ok_model = tmpfile("ok.lgr", OK)
div_param = tmpfile("div_param.lgr", "param a = 2\nparam b = 1/(a-1)\ncoord x\n"
                    "kinetic 1/2*x'^2\npotential 1/2*b*x^2\n")

# (name, model text or None, arguments (MODEL stands for the model file),
#  exit status, then for a model error (line, column) and otherwise a
#  string the message must contain)
MODEL_ERRORS = [
    ("unknown name", "param m = 1\ncoord x\nkinetic 1/2*mm*x'^2\n", ["check"], 3, 13),
    ("q'' in a model", "coord x\nkinetic 1/2*x'^2\npotential x''^2\n", ["check"], 3, 11),
    ("a velocity in the potential", "coord x\nkinetic 1/2*x'^2\npotential 1/2*x'^2\n",
     ["derive"], 3, 15),
    ("duplicate coordinate", "coord x, y\ncoord x\nkinetic 1/2*x'^2\n", ["check"], 2, 7),
    ("2-D plus 3-D vector", "coord x\npoint p = (x, 0)\npoint r = p + (0, 0, x)\nmass 1 at r\n",
     ["check"], 3, 13),
    ("division by zero in a param", "param a = 1\nparam b = a/(a-1)\ncoord x\n"
     "kinetic 1/2*x'^2\n", ["modes"], 2, 11),
    ("unbalanced parenthesis", "coord x\nkinetic 1/2*x'^2 + (\n", ["check"], 2, 21),
    ("force on an unknown coordinate", "coord x\nkinetic 1/2*x'^2\nforce y: 1\n",
     ["check"], 3, 7),
    ("mass at an unknown point", "coord x\nkinetic 1/2*x'^2\nmass 1 at nowhere\n",
     ["check"], 3, 11),
    ("a param from a coordinate", "coord x\nparam a = x\nkinetic 1/2*x'^2\n", ["check"], 2, 11),
    ("t declared", "param t = 1\ncoord x\nkinetic 1/2*x'^2\n", ["check"], 1, 7),
    ("unknown statement", "coord x\nkinetic 1/2*x'^2\nfrobnicate x\n", ["check"], 3, 1),
    ("init of an unknown coordinate", OK + "init y = 1\n", ["simulate", "--t-end", "1"], 4, 6),
    ("a constant outside the reals", OK + "force x: sqrt(-1)\n", ["check"], 4, 10),
]

USAGE_ERRORS = [  # (name, arguments, exit status, message must contain)
    ("--set of an unknown param", ["derive", ok_model, "--set", "zz=1"], 2, "zz"),
    ("--set without a value", ["derive", ok_model, "--set", "x"], 2, "--set"),
    ("--set to inf", ["modes", div_param, "--set", "a=inf"], 2, "--set"),
    ("--set making a dependent param infinite", ["modes", div_param, "--set", "a=1"], 2, "b"),
    ("--set making a dependent param infinite, in the option's words",
     ["modes", div_param, "--set", "a=1"], 2, "error: --set a=1: "),
    ("unknown option", ["derive", ok_model, "--frobnicate"], 2, "--frobnicate"),
    ("flag given a value", ["modes", ok_model, "--json=3"], 2, "--json"),
    ("unknown command", ["frobnicate", ok_model], 2, "frobnicate"),
    ("no arguments", [], 2, "usage"),
    ("no MODEL", ["derive"], 2, "MODEL"),
    ("two MODELs", ["derive", ok_model, ok_model], 2, ok_model),
    ("simulate without --t-end", ["simulate", ok_model], 2, "--t-end"),
    ("simulate --t-end -1", ["simulate", ok_model, "--t-end", "-1"], 2, "--t-end"),
    ("simulate --t-end 0", ["simulate", ok_model, "--t-end", "0"], 2, "--t-end"),
    ("simulate --t-end nan", ["simulate", ok_model, "--t-end", "nan"], 2, "--t-end"),
    ("simulate --dt -0.1", ["simulate", ok_model, "--t-end", "1", "--dt", "-0.1"], 2, "--dt"),
    ("simulate --rtol abc", ["simulate", ok_model, "--t-end", "1", "--rtol", "abc"], 2, "--rtol"),
    ("simulate --rtol -1", ["simulate", ok_model, "--t-end", "1", "--rtol", "-1"], 2, "--rtol"),
    ("simulate --method euler", ["simulate", ok_model, "--t-end", "1", "--method", "euler"], 2,
     "euler"),
    ("newmark without --dt", ["simulate", ok_model, "--t-end", "1", "--method", "newmark"], 2,
     "--dt"),
    ("derive --format xml", ["derive", ok_model, "--format", "xml"], 2, "xml"),
    ("derive --at an unknown name", ["derive", ok_model, "--format", "json", "--at", "zz=1"], 2,
     "zz"),
    ("derive --at without a value", ["derive", ok_model, "--format", "json", "--at", "x"], 2,
     "x"),
    ("modes --about an unknown name", ["modes", ok_model, "--about", "zz=1"], 2, "zz"),
    ("missing model file", ["derive", os.path.join(TMP, "no-such.lgr")], 4, "no-such.lgr"),
    ("--csv into a missing directory",
     ["simulate", ok_model, "--t-end", "1", "--csv", os.path.join(TMP, "no", "dir", "x.csv")], 4,
     "x.csv"),
]

NUMERIC_ERRORS = [  # (name, model text, arguments, message must contain)
    ("modes: constant force, no stiffness",
     "param g = 9.81\ncoord x\nkinetic 1/2*x'^2\nforce x: g\n", ["modes", "--json"],
     "no static equilibrium"),
    ("modes: a potential without a stationary point (exp(x))",
     "coord x\nkinetic 1/2*x'^2\npotential exp(x)\n", ["modes", "--json"],
     "no static equilibrium"),
    ("derive --at: log(0) in a force", OK + "force x: log(x)\n",
     ["derive", "--format", "json", "--at", "x=0"], "x"),
    ("modes: 1/x at the equilibrium", OK + "force x: 1/x\n", ["modes"], "x"),
    ("simulate: a coordinate without inertia",
     "coord x, y\nkinetic 1/2*x'^2\npotential 1/2*x^2 + 1/2*y^2\n", ["simulate", "--t-end", "1"],
     "y"),
    ("simulate: a solution that blows up in finite time",
     "coord x\nkinetic 1/2*x'^2\npotential -1/2*x^4\ninit x = 1\n", ["simulate", "--t-end", "10"],
     "t ="),
]

NONFINITE = re.compile(r"(?<![A-Za-z_])(nan|inf|infinity)(?![A-Za-z_])", re.IGNORECASE)


def common(name, r, status, stdout_empty):
    c.check("%s: exit status %d" % (name, status), r.rc == status,
            "got %d; stderr %r" % (r.rc, r.err[:300]))
    c.check(name + ": a message on standard error", r.err.strip() != "")
    if stdout_empty:
        c.check(name + ": nothing on standard output", r.out == "", "stdout %r" % r.out[:200])
    c.check(name + ": no nan/inf on standard output", not NONFINITE.search(r.out),
            "stdout %r" % NONFINITE.findall(r.out)[:5])


def with_model(args, path):
    return args[:1] + [path] + args[1:]


for i, (name, text, args, line, col) in enumerate(MODEL_ERRORS):
    path = tmpfile("model_error_%d.lgr" % i, text)
    r = run(with_model(args, path))
    common(name, r, 1, True)
    prefix = "%s:%d:%d: error:" % (path, line, col)
    c.check(name + ": located as " + prefix.replace(path, "FILE"), r.err.startswith(prefix),
            "stderr %r" % r.err[:300])

# the same error read from standard input
r = run(["check", "-"], stdin=MODEL_ERRORS[0][1])
common("unknown name on stdin", r, 1, True)
c.check("unknown name on stdin: located as <stdin>:3:13: error:",
        r.err.startswith("<stdin>:3:13: error:"), "stderr %r" % r.err[:300])

for name, args, status, needle in USAGE_ERRORS:
    r = run(args)
    common(name, r, status, True)
    c.check("%s: the message names %r" % (name, needle), needle in r.err,
            "stderr %r" % r.err[:300])

for i, (name, text, args, needle) in enumerate(NUMERIC_ERRORS):
    path = tmpfile("numeric_error_%d.lgr" % i, text)
    r = run(with_model(args, path))
    # simulate streams its rows; only derive and modes promise silence
    common(name, r, 3, args[0] != "simulate")
    c.check("%s: the message says %r" % (name, needle), needle in r.err,
            "stderr %r" % r.err[:300])

# a failed simulate to --csv FILE leaves no FILE
out = os.path.join(TMP, "blowup.csv")
r = run(["simulate", tmpfile("blowup.lgr", NUMERIC_ERRORS[-1][1]), "--t-end", "10", "--csv", out])
common("simulate --csv: blow-up", r, 3, True)
c.check("simulate --csv: blow-up: FILE not written", not os.path.exists(out))

# and the good model really is good, so the failures above are the options' fault
r = run(["simulate", ok_model, "--t-end", "1"])
c.check("control: the model used for the usage errors simulates", r.rc == 0, r.describe())

sys.exit(c.summary())
PY
