#!/usr/bin/env bash
# ThreadSanitizer check of the two synchronised threads (reconstruction || planning):
# configures a separate build with the top-level option FVG_TSAN=ON, builds only the pipeline
# and core tests and runs the concurrency tests and the table arena's. Exit status: non-zero
# on a build failure, a failing test or any data race reported (halt_on_error).
#
#   scripts/tsan.sh                      # build dir: <repo>/build-tsan
#   FVG_TSAN_BUILD=/tmp/tsan scripts/tsan.sh
#   FVG_TSAN_FILTER='Concurrent.*:EndToEnd.Threaded*' scripts/tsan.sh
#
# The default filter runs the tests that exercise the two threads with the real sphere
# compression and the real planner (analytic silhouettes, no renderer). TBB is not built with
# ThreadSanitizer here, so its own synchronisation would look like races: in this build the
# concurrency tests run TBB's loops on one thread (concurrent_test.cpp), and tests that render
# can report races inside TBB that are not ours.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FVG_TSAN_BUILD:-$root/build-tsan}"
jobs="${JOBS:-2}"
filter="${FVG_TSAN_FILTER:-Concurrent.*}"

mkdir -p "$build"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFVG_TSAN=ON \
  -DFVG_BUILD_BENCHMARKS=OFF >"$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" --target pipeline_test core_test -j"$jobs"

export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 ${TSAN_OPTIONS:-}"
runner=()
# GCC 12's ThreadSanitizer fails on kernels with high mmap randomisation ("unexpected memory
# mapping"); running without address-space randomisation avoids it.
if command -v setarch >/dev/null 2>&1 && setarch "$(uname -m)" -R true 2>/dev/null; then
  runner=(setarch "$(uname -m)" -R)
fi
"${runner[@]}" "$build/tests/pipeline_test" --gtest_filter="$filter"
# The table arena's allocator from plain threads (TableArena.ConcurrentAllocationsDoNotOverlap).
"${runner[@]}" "$build/tests/core_test" --gtest_filter='TableArena.*'
echo "tsan: no data race reported ($filter, TableArena.*)"
