#!/usr/bin/env bash
# check_format.sh - fail when a C file differs from what clang-format makes of
# it (.clang-format at the top of the tree describes the house style).
#
#   bash scripts/check_format.sh [CLANG_FORMAT]     from the top of the tree
#   bash scripts/check_format.sh --fix [CLANG_FORMAT]   reformat in place
#
# Checked: src/, cli/, include/, tests/unit/, fuzz/, bench/ (*.c, *.h, *.inc),
# the files git tracks (or, outside a checkout, every such file).
set -euo pipefail
fix=0
if [ "${1:-}" = "--fix" ]; then fix=1; shift; fi
cf=${1:-clang-format}
cd "$(dirname "${BASH_SOURCE[0]}")/.."
dirs=(src cli include tests/unit fuzz bench)
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    mapfile -t files < <(git ls-files -- "${dirs[@]}" | grep -E '\.(c|h|inc)$')
else
    mapfile -t files < <(find "${dirs[@]}" -name '*.[ch]' -o -name '*.inc' | sort)
fi
if [ "$fix" -eq 1 ]; then
    "$cf" -i --style=file "${files[@]}"
    echo "check_format: reformatted ${#files[@]} files"
    exit 0
fi
bad=0
for f in "${files[@]}"; do
    # .inc files are C text included into a .c file: format them as C.
    if ! "$cf" --style=file --assume-filename="${f%.inc}.c" < "$f" | cmp -s - "$f"; then
        echo "check_format: $f is not formatted (bash scripts/check_format.sh --fix)"
        bad=$((bad + 1))
    fi
done
echo "check_format: ${#files[@]} files, $bad not formatted"
[ "$bad" -eq 0 ]
