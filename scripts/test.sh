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
if [ -x "$root/scripts/tsan.sh" ] && [ "${FVG_SKIP_TSAN:-0}" != 1 ]; then
  "$root/scripts/tsan.sh"
fi
echo "[test] all done in $(( $(date +%s) - start )) s" >&2
