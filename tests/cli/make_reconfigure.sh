#!/usr/bin/env bash
# make_reconfigure.sh - `make` after a configure that failed.
#
# A first `make` on a machine without the libraries fails in CMake and
# leaves BUILD_DIR/CMakeCache.txt behind but no Makefile; the next `make`
# (after the packages are installed) must configure again instead of
# running a Makefile that is not there.  The failed configure is played by
# a stand-in for cmake that writes a cache and exits 1; then the real cmake
# (CMAKE, as CTest passes it) must run and leave the generated Makefile.
# A build directory that was configured is left alone by a second
# `make configure` (cmake is not run again: the stand-in would fail).
set -u
. "$(dirname "$0")/lib/common.bash"
export CMAKE="${CMAKE:-cmake}"
exec "$PYTHON" - <<'PY'
import os
import subprocess
from lgcheck import Checker, SRCDIR, TMP

c = Checker()
cmake = os.environ["CMAKE"]
build = os.path.join(TMP, "reconfigure-build")
fake = os.path.join(TMP, "failing-cmake")
with open(fake, "w") as f:
    f.write("#!/bin/sh\n"
            "# a configure that fails after writing its cache, as CMake does\n"
            "while [ $# -gt 0 ]; do [ \"$1\" = -B ] && dir=$2; shift; done\n"
            "mkdir -p \"$dir\" && echo '# failed' > \"$dir/CMakeCache.txt\"\n"
            "echo 'CMake Error: Could NOT find SUNDIALS (stand-in)' >&2\n"
            "exit 1\n")
os.chmod(fake, 0o755)


def make(cm):
    return subprocess.run(["make", "-C", SRCDIR, "configure", "BUILD_DIR=" + build,
                           "CMAKE=" + cm], capture_output=True, text=True, timeout=600)


r = make(fake)
c.check("a failing configure fails make", r.returncode != 0, r.stdout + r.stderr)
c.check("... and leaves a cache without a Makefile",
        os.path.exists(os.path.join(build, "CMakeCache.txt"))
        and not os.path.exists(os.path.join(build, "Makefile")), str(os.listdir(build)))
r = make(cmake)
c.check("the next make configures again", r.returncode == 0, r.stdout + r.stderr)
c.check("... and generates the Makefile", os.path.exists(os.path.join(build, "Makefile")),
        str(os.listdir(build)))
r = make(fake)
c.check("a configured directory is not configured again", r.returncode == 0,
        r.stdout + r.stderr)
raise SystemExit(c.summary())
PY
