#!/usr/bin/env bash
# Configures and builds fvg (Release, -j2 by default; Ninja and ccache when present) into build/ (or $FVG_BUILD_DIR).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FVG_BUILD_DIR:-$root/build}"
jobs="${FVG_JOBS:-2}"
# Ninja when present: it compiles a target's sources while the libraries it links are still being
# built (Make waits for each library), so both cores stay busy. An existing build folder keeps the
# generator it was made with.
generator=()
if [ ! -f "$build/CMakeCache.txt" ] && command -v ninja >/dev/null; then generator=(-G Ninja); fi
cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build" -j"$jobs"
