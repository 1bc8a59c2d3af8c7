#!/usr/bin/env bash
# fuzz.sh - build the libFuzzer targets (fuzz/*.c) with Clang and run each.
#
#   scripts/fuzz.sh                 (or: make fuzz FUZZ_SECONDS=N)
#
# Environment:
#   FUZZ_SECONDS    seconds per target (default 60)
#   FUZZ_BUILD_DIR  the build directory (default build-fuzz), configured
#                   with -DLG_FUZZ=ON on first use
#   FUZZ_CC         the compiler (default: clang, else clang-14)
#   FUZZ_JOBS       parallel fuzzing processes per target (default 1; more
#                   uses libFuzzer's -fork=N)
#   FUZZ_CONCURRENT 1: run the targets side by side rather than in turn
#                   (what `make test` does, 60 s each)
#
# The seed corpus is collected by fuzz/make_seeds.sh (examples, the
# bad-input corpus, the unit tests' models); each target keeps its own
# growing corpus in FUZZ_BUILD_DIR/corpus/TARGET, so later runs start where
# earlier ones stopped.  An input that crashes, leaks, trips a sanitizer or
# runs over 10 s (or 2 GB) is saved in FUZZ_BUILD_DIR/artifacts/ and the
# script exits 1 with the command that reproduces it.  Each target's final
# executions and coverage (libFuzzer's cov:/ft:) are printed.
set -eu
src=$(cd "$(dirname "$0")/.." && pwd)
seconds=${FUZZ_SECONDS:-60}
build=${FUZZ_BUILD_DIR:-build-fuzz}
case $build in /*) ;; *) build=$src/$build ;; esac
jobs=${FUZZ_JOBS:-1}

cc=${FUZZ_CC:-}
if [ -z "$cc" ]; then
    for candidate in clang clang-14; do
        if command -v "$candidate" > /dev/null 2>&1; then cc=$candidate; break; fi
    done
fi
if [ -z "$cc" ] || ! command -v "$cc" > /dev/null 2>&1; then
    echo "fuzz: Clang not found (Debian: apt-get install clang libclang-rt-14-dev)" >&2
    exit 1
fi

if [ ! -f "$build/CMakeCache.txt" ] || { [ ! -f "$build/Makefile" ] && [ ! -f "$build/build.ninja" ]; }; then
    # Static only: a shared library would need the sanitizer runtimes linked in.
    CC=$cc cmake -S "$src" -B "$build" -DLG_FUZZ=ON -DLG_BUILD_TESTS=OFF -DLG_BUILD_SHARED=OFF
fi
cmake --build "$build" -j "$(nproc 2> /dev/null || echo 2)"

seeds=$build/seeds
bash "$src/fuzz/make_seeds.sh" "$seeds"
mkdir -p "$build/artifacts"

# fuzz_target TARGET: runs one target; its exit status is libFuzzer's.
fuzz_target() {
    local target=$1 name corpus log parallel=()
    name=$(basename "$target")
    corpus=$build/corpus/$name
    log=$build/$name.log
    mkdir -p "$corpus"
    [ "$jobs" -gt 1 ] && parallel=(-fork="$jobs")
    echo "fuzz: $name for $seconds s ($jobs process(es)); log in $log"
    "$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
        -dict="$src/fuzz/model.dict" -print_final_stats=1 \
        -artifact_prefix="$build/artifacts/$name-" "${parallel[@]}" \
        "$corpus" "$seeds" > "$log" 2>&1
}

# report TARGET STATUS: what the run found, its executions and coverage.
report() {
    local name log last execs
    name=$(basename "$1")
    log=$build/$name.log
    if [ "$2" -ne 0 ]; then
        echo "fuzz: $name FOUND A FAILURE:" >&2
        grep -E 'ERROR|SUMMARY|Test unit written' "$log" | head -n 10 >&2
        echo "fuzz: reproduce with: $1 ARTIFACT (artifacts in $build/artifacts/)" >&2
    fi
    last=$(grep -E 'cov: [0-9]+' "$log" | tail -n 1)
    execs=$(grep -E '^stat::number_of_executed_units' "$log" | awk '{s += $2} END {print s + 0}')
    echo "fuzz: $name: ${execs:-?} executions; last status: $last"
}

targets=()
for target in "$build"/fuzz/fuzz_*; do
    [ -x "$target" ] && targets+=("$target")
done

# FUZZ_CONCURRENT=1 runs the targets side by side (make test: one per core),
# else one after another.
concurrent=${FUZZ_CONCURRENT:-0}
status=0
pids=()
# finish I: waits for target I and reports what it found.
finish() {
    local rc=0
    wait "${pids[$1]}" || rc=$?
    report "${targets[$1]}" "$rc"
    [ "$rc" -eq 0 ] || status=1
}
for i in "${!targets[@]}"; do
    fuzz_target "${targets[$i]}" &
    pids+=($!)
    [ "$concurrent" = 1 ] || finish "$i"
done
if [ "$concurrent" = 1 ]; then
    for i in "${!targets[@]}"; do finish "$i"; done
fi
exit "$status"
