#!/usr/bin/env bash
# help_docs.sh - the options `--help` lists and docs/cli.md agree (issue
# 20): every command of `lagrange --help` has a section `## COMMAND` in
# docs/cli.md, and every option of `lagrange COMMAND --help` appears in that
# section or in the synopsis at the top, so the two cannot drift apart.
set -u
. "$(dirname "$0")/lib/common.bash"
exec "$PYTHON" - <<'PY'
import os
import re
from lgcheck import Checker, run, SRCDIR

c = Checker()
doc = open(os.path.join(SRCDIR, "docs", "cli.md")).read()
synopsis = doc.split("```", 2)[1]
sections = {m.group(1): m.start() for m in re.finditer(r"^## (\w+)", doc, re.M)}
starts = sorted(sections.values()) + [len(doc)]
r = run(["--help"])
commands = re.findall(r"^  lagrange (\w+) ", r.out, re.M)
c.check("--help lists the commands", len(commands) >= 10, r.out)
for cmd in commands:
    if not c.check("docs/cli.md has a section '## %s'" % cmd, cmd in sections):
        continue
    start = sections[cmd]
    text = doc[start:min(s for s in starts if s > start)]
    h = run([cmd, "--help"])
    opts = sorted(set(re.findall(r"^  (-[a-z]|--[a-z0-9-]+)", h.out, re.M)))
    c.check("%s --help lists options" % cmd, h.rc == 0 and len(opts) >= 1, h.describe())
    missing = [o for o in opts if o not in text and o not in synopsis]
    c.check("%s: every option of --help is in docs/cli.md" % cmd, not missing,
            "missing: %s" % missing)
raise SystemExit(c.summary())
PY
