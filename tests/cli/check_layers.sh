#!/usr/bin/env bash
# check_layers.sh - scripts/check_layers.py finds what it is there to find:
# an include of a later layer, an include not written "layer/x.h", a use of
# a later layer's symbol, a cycle between two files, a program file that
# reaches into src/, and an internal name with a public object's prefix; and
# it passes a tree that has none of them.
set -u
: "${SRCDIR:?}"
check="$SRCDIR/scripts/check_layers.py"
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
expect() {   # expect WANT_RC PATTERN LABEL TREE [BUILD]
    local want=$1 pattern=$2 label=$3; shift 3
    local out rc
    out=$(python3 "$check" "$@" 2>&1); rc=$?
    if [ "$rc" -eq "$want" ] && printf '%s\n' "$out" | grep -q -- "$pattern"; then
        pass=$((pass + 1))
    else
        fail=$((fail + 1)); echo "FAIL: $label (rc $rc)"; printf '%s\n' "$out" | sed 's/^/  /'
    fi
}
tree() {     # tree NAME: the layer folders, cli/, and a public header
    mkdir -p "$tmp/$1/src/base" "$tmp/$1/src/num" "$tmp/$1/src/api" "$tmp/$1/cli" \
             "$tmp/$1/include"
    printf '#define LG_API\nLG_API int lg_thing_count(void);\n' > "$tmp/$1/include/lagrange.h"
    echo "$tmp/$1"
}
# Objects laid out as CMake does: BUILD/CMakeFiles/TARGET.dir/src/LAYER/x.c.o
compile() {  # compile TREE TARGET REL...
    local t=$1 target=$2; shift 2
    for rel in "$@"; do
        mkdir -p "$t/build/CMakeFiles/$target.dir/$(dirname "$rel")"
        cc -c -I"$t/src" "$t/$rel" -o "$t/build/CMakeFiles/$target.dir/$rel.o" || exit 1
    done
}

t=$(tree good)
printf 'int lg_a(void);\n' > "$t/src/base/a.h"
printf '#include "base/a.h"\nint lg_a(void) { return 1; }\n' > "$t/src/base/a.c"
printf '#include "base/a.h"\nint lg_b(void) { return lg_a(); }\n' > "$t/src/api/b.c"
printf 'int main(void) { return 0; }\n' > "$t/cli/main.c"
compile "$t" lagrange_objects src/base/a.c src/api/b.c
compile "$t" lagrange cli/main.c
expect 0 "0 finding" "a clean tree passes" "$t" "$t/build"

t=$(tree later)
printf '#include "api/b.h"\n' > "$t/src/base/a.c"; : > "$t/src/api/b.h"
expect 1 "may not use the later layer api" "an include of a later layer" "$t"

t=$(tree bare)
printf '#include "b.h"\n' > "$t/src/base/a.c"
expect 1 'is not "layer/header.h"' "an include without its layer" "$t"

t=$(tree cli)
printf '#include "base/a.h"\n' > "$t/cli/main.c"
expect 1 "the program sees only" "the program reaching into src/" "$t"

t=$(tree cycle)
printf 'int lg_b(void);\nint lg_a(void) { return lg_b(); }\nint lg_c(void) { return 3; }\n' > "$t/src/base/a.c"
printf 'int lg_c(void);\nint lg_b(void) { return lg_c(); }\n' > "$t/src/base/b.c"
printf 'int main(void) { return 0; }\n' > "$t/cli/main.c"
compile "$t" lagrange_objects src/base/a.c src/base/b.c
compile "$t" lagrange cli/main.c
expect 1 "cycle among src/base/a.c, src/base/b.c" "a cycle of two files" "$t" "$t/build"

t=$(tree upward)
printf 'int lg_b(void);\nint lg_a(void) { return lg_b(); }\n' > "$t/src/base/a.c"
printf 'int lg_b(void) { return 2; }\n' > "$t/src/api/b.c"
printf 'int main(void) { return 0; }\n' > "$t/cli/main.c"
compile "$t" lagrange_objects src/base/a.c src/api/b.c
compile "$t" lagrange cli/main.c
expect 1 "uses lg_b of the later layer api" "a symbol of a later layer" "$t" "$t/build"

t=$(tree prefix)
printf 'int lg_thing_count(void) { return 1; }\nint lg_thing_helper(void) { return 2; }\n' \
    > "$t/src/api/b.c"
printf 'int main(void) { return 0; }\n' > "$t/cli/main.c"
compile "$t" lagrange_objects src/api/b.c
compile "$t" lagrange cli/main.c
expect 1 "internal lg_thing_helper has the public prefix lg_thing_" \
    "an internal name with a public prefix" "$t" "$t/build"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
