#!/usr/bin/env bash
# The README's main command: installs what is missing, builds, and runs the whole method (fvg-run)
# on a bundled example, writing meshes, a grasp, figures and a report into out/example (or $1).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FVG_BUILD_DIR:-$root/build}"
out="${1:-$root/out/example}"
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
mug="$root/../shared/datasets/meshes/ycb/025_mug/mug_visual.obj"
if [ -f "$mug" ]; then object="$mug"; else object="smooth-prism"; fi
echo "[run-example] fvg-run --object $object --out $out" >&2
"$build/bin/fvg-run" --object "$object" --out "$out"
echo "[run-example] open $out/report.html (figures in $out/figures, grasp in $out/grasp.json)" >&2
