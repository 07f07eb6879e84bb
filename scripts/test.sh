#!/usr/bin/env bash
# The README's test command: installs what is missing, builds, and runs every test (CTest).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FVG_BUILD_DIR:-$root/build}"
start=$(date +%s)
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
echo "[test] build finished in $(( $(date +%s) - start )) s" >&2
cd "$build"
ctest --output-on-failure -j"${FVG_JOBS:-2}" --timeout 900
# The ThreadSanitizer build of the pipeline test is a second full build (~25 min cold on 2 cores),
# too long for CI's 30-minute aim: opt in with FVG_RUN_TSAN=1.
if [ "${FVG_RUN_TSAN:-0}" = 1 ]; then
  "$root/scripts/tsan.sh"
fi
echo "[test] all done in $(( $(date +%s) - start )) s" >&2
