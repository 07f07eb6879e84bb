#!/usr/bin/env bash
# Sphere compression on real and rendered data: both methods at ns = 6000 on the YCB mug,
# mustard bottle and cracker box (fvg-render, 13 views 640x480) and on the Middlebury dino
# (fvg-import + fvg-silhouettes), one run each; prints a markdown table from the summaries.
#   scripts/measure_reconstruction.sh BUILD_DIR OUT_DIR
# Needs ../shared/datasets (skips what is missing). Takes about a minute.
set -euo pipefail
build=${1:?usage: $0 BUILD_DIR OUT_DIR}
out=${2:?usage: $0 BUILD_DIR OUT_DIR}
bin="$build/bin"
here="$(cd "$(dirname "$0")/.." && pwd)"
shared="${FVG_SHARED_DATASETS:-$here/../shared/datasets}"
mkdir -p "$out"

datasets=()
render() {  # name mesh [extra fvg-render options]
  local name=$1 mesh=$2
  shift 2
  if [[ ! -f "$shared/meshes/ycb/$mesh" ]]; then
    echo "skip $name: $shared/meshes/ycb/$mesh not found" >&2
    return
  fi
  [[ -f "$out/$name/dataset.json" ]] || "$bin/fvg-render" --quiet --object "$shared/meshes/ycb/$mesh" --out "$out/$name" "$@"
  datasets+=("$name")
}
render mug 025_mug/mug_visual.obj
render mustard 006_mustard_bottle/mustard_bottle_visual.obj
# At 0.4 m the views clip the box.
render cracker-box 003_cracker_box/cracker_box_visual.obj --distance 0.6 --top-distance 0.6
if [[ -d "$shared/images/middlebury_dinoSparseRing" ]]; then
  [[ -f "$out/dino/dataset.json" ]] ||
    "$bin/fvg-import" --quiet --format middlebury --input "$shared/images/middlebury_dinoSparseRing" --out "$out/dino"
  # The settings of docs/reconstruction.md (the dark base of the dino photos needs the closing).
  [[ -f "$out/dino-sil/dataset.json" ]] ||
    "$bin/fvg-silhouettes" --quiet --dataset "$out/dino" --out "$out/dino-sil" --threshold fixed --threshold-value 48.45 \
      --dilate 10 --erode 7
  datasets+=("dino-sil")
else
  echo "skip dino: $shared/images/middlebury_dinoSparseRing not found" >&2
fi

for d in "${datasets[@]}"; do
  for m in sphere sphere-paper; do
    "$bin/fvg-reconstruct" --quiet --dataset "$out/$d" --method "$m" --ns 6000 --out "$out/rec-$d-$m"
  done
done

python3 - "$out" "${datasets[@]}" <<'EOF'
import json, sys
out, names = sys.argv[1], sys.argv[2:]
print("| dataset | method | fixed / lost | iterations | projections | compression ms | set-up ms |")
print("|---|---|---|---|---|---|---|")
for name in names:
    for method in ("sphere", "sphere-paper"):
        s = json.load(open(f"{out}/rec-{name}-{method}/summary.json"))
        print(f"| {name if method == 'sphere' else ''} | {method} | {s['points_fixed']} / {s['points_lost']} | "
              f"{s['iterations']} | {s['projections_tested'] / 1000:.0f} k | {s['compression_time_ms']:.1f} | "
              f"{s['setup_time_ms']:.0f} |")
EOF
