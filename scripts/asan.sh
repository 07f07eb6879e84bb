#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer run of the whole test suite: configures a
# separate build with the top-level option FVG_ASAN=ON (RelWithDebInfo, no benchmarks), builds
# everything and runs every CTest test (unit tests, app contracts, the bad-input corpus, the fuzz
# replays) with the sanitizers halting on the first report. Exit status: non-zero on a build
# failure, a failing test or any sanitizer report. Opt-in: it is a second full build, and
# sanitized tests run several times slower; it prints the build and test times.
#
#   scripts/asan.sh                          # build dir: <repo>/build-asan
#   FVG_ASAN_BUILD=/tmp/asan scripts/asan.sh
#   scripts/asan.sh -R 'robustness|fuzz'     # extra arguments go to ctest
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FVG_ASAN_BUILD:-$root/build-asan}"
jobs="${FVG_JOBS:-2}"
start=$(date +%s)

mkdir -p "$build"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFVG_ASAN=ON -DFVG_BUILD_BENCHMARKS=OFF \
  >"$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j"$jobs"
echo "[asan] build finished in $(( $(date +%s) - start )) s" >&2

# Leaks are reported too (LeakSanitizer); scripts/asan.supp lists the third-party ones.
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:detect_leaks=1:detect_stack_use_after_return=0:${ASAN_OPTIONS:-}"
export LSAN_OPTIONS="suppressions=$root/scripts/asan.supp:print_suppressions=0:${LSAN_OPTIONS:-}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$root/scripts/ubsan.supp:${UBSAN_OPTIONS:-}"
test_start=$(date +%s)
ctest --test-dir "$build" -j"$jobs" --output-on-failure --timeout 3600 "$@"
echo "[asan] tests finished in $(( $(date +%s) - test_start )) s; all done in $(( $(date +%s) - start )) s" >&2
