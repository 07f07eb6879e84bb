#!/usr/bin/env bash
# Configures and builds fvg (Release, -j2 by default; ccache when present) into build/ (or $FVG_BUILD_DIR).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FVG_BUILD_DIR:-$root/build}"
jobs="${FVG_JOBS:-2}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build" -j"$jobs"
