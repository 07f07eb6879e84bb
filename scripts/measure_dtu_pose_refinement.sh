#!/usr/bin/env bash
# Measures camera pose refinement on the real DTU scan 24 photos (49 views, 800x600): the table
# "Real photos: DTU scan 24" of docs/pose-refinement.md comes from this one command:
#
#   scripts/measure_dtu_pose_refinement.sh [BUILD_DIR] [OUT_DIR] [BEFORE_BINARY]
#
# Imports the scan (fvg-import --format dtu-npz, the published calibration taken as truth),
# perturbs every pose by 1 deg / 5 mm and 2 deg / 10 mm (random axis and direction per view,
# seeds 1-3; scripts/perturb_dataset_poses.py), runs `fvg-refine-poses` with its defaults on
# each and reports wall time, each stage's time and the pose errors before and after (absolute,
# and relative after the best similarity alignment to the truth). With BEFORE_BINARY (another
# fvg-refine-poses build) the same inputs are refined by it right after, for the time ratio.
# Needs: fvg-import and fvg-refine-poses in BUILD_DIR/bin, jq, python3, ../shared/datasets.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD=${1:-$root/build}
OUT=${2:-/tmp/fvg-measure-dtu-pose-refinement}
BEFORE=${3:-}
BIN="$BUILD/bin"
DTU=${FVG_DTU_SCAN:-$root/../shared/datasets/images/dtu_scan24}
LEVELS=${FVG_MEASURE_LEVELS:-"1:5 2:10"}
SEEDS=${FVG_MEASURE_SEEDS:-"1 2 3"}
for tool in "$BIN/fvg-import" "$BIN/fvg-refine-poses"; do
  [[ -x "$tool" ]] || { echo "measure_dtu_pose_refinement: missing $tool (build it first)" >&2; exit 1; }
done
[[ -d "$DTU" ]] || { echo "measure_dtu_pose_refinement: $DTU not found" >&2; exit 1; }
command -v jq >/dev/null || { echo "measure_dtu_pose_refinement: jq is required" >&2; exit 1; }
mkdir -p "$OUT"
{
  date -u
  uptime
  lscpu | grep -E 'Model name|^CPU\(s\)'
} > "$OUT/machine.txt"

[[ -f "$OUT/truth/dataset.json" ]] ||
  "$BIN/fvg-import" --format dtu-npz --input "$DTU" --out "$OUT/truth" >/dev/null

CSV="$OUT/dtu_pose_refinement.csv"
echo "tool,level,seed,status,wall_s,cpu_s,read_s,features_s,matching_s,tracks_s,relocation_s,bundle_s,uncertainty_s,acceptance_s,rot_abs_before_deg,rot_abs_after_deg,rot_abs_factor,ctr_abs_before_mm,ctr_abs_after_mm,ctr_abs_factor,rot_rel_before_deg,rot_rel_after_deg,rot_rel_factor,ctr_rel_before_mm,ctr_rel_after_mm,ctr_rel_factor,rms_before_px,rms_after_px,observations,tracks,views_not_observable,load_1min" > "$CSV"

row() {  # tool level seed summary.json wall_s cpu_s
  local s=$4
  local load
  load=$(cut -d' ' -f1 /proc/loadavg)
  jq -r --arg tool "$1" --arg level "$2" --arg seed "$3" --arg wall "$5" --arg cpu "$6" --arg load "$load" '
    def r(x): (x * 1000 | round) / 1000;
    def st(k): (if .stages then (.stages[k] // 0) else 0 end) / 1000 | r(.);
    .pose_errors as $e |
    [$tool, $level, $seed, .status, $wall, $cpu,
     st("read_ms"), (if .stages then st("features_ms") else (.features_ms / 1000 | r(.)) end),
     (if .stages then st("matching_ms") else (.matching_ms / 1000 | r(.)) end),
     st("tracks_ms"), st("relocation_ms"),
     (if .stages then st("bundle_ms") else (.bundle_ms / 1000 | r(.)) end),
     st("uncertainty_ms"), st("acceptance_ms"),
     r($e.given.absolute.rotation_mean_deg), r($e.refined.absolute.rotation_mean_deg),
     r($e.given.absolute.rotation_mean_deg / $e.refined.absolute.rotation_mean_deg),
     r($e.given.absolute.center_mean_m * 1000), r($e.refined.absolute.center_mean_m * 1000),
     r($e.given.absolute.center_mean_m / $e.refined.absolute.center_mean_m),
     r($e.given.relative_similarity.rotation_mean_deg), r($e.refined.relative_similarity.rotation_mean_deg),
     r($e.given.relative_similarity.rotation_mean_deg / $e.refined.relative_similarity.rotation_mean_deg),
     r($e.given.relative_similarity.center_mean_m * 1000), r($e.refined.relative_similarity.center_mean_m * 1000),
     r($e.given.relative_similarity.center_mean_m / $e.refined.relative_similarity.center_mean_m),
     r(.rms_before_px), r(.rms_after_px), .observations, .tracks_triangulated,
     (.views_not_observable // 0), $load] | @csv' "$s" >> "$CSV"
}

refine() {  # tool binary level seed input
  local tool=$1 binary=$2 level=$3 seed=$4 input=$5
  local out="$OUT/$tool-${level/:/deg-}mm-s$seed"
  rm -rf "$out"
  local t0 t1
  t0=$(date +%s.%N)
  /usr/bin/time -f "%U %S" -o "$out.cpu" "$binary" --dataset "$input" --out "$out" 2> "$out.log"
  t1=$(date +%s.%N)
  row "$tool" "$level" "$seed" "$out/summary.json" "$(awk -v a="$t0" -v b="$t1" 'BEGIN{printf "%.1f", b - a}')" \
    "$(awk '{printf "%.1f", $1 + $2}' "$out.cpu")"
  tail -n 1 "$out.log"
}

for level in $LEVELS; do
  deg=${level%%:*} mm=${level##*:}
  for seed in $SEEDS; do
    input="$OUT/given-${deg}deg-${mm}mm-s$seed"
    python3 "$root/scripts/perturb_dataset_poses.py" "$OUT/truth" "$input" "$deg" "$mm" "$seed"
    refine after "$BIN/fvg-refine-poses" "$level" "$seed" "$input"
    if [[ -n "$BEFORE" ]]; then
      refine before "$BEFORE" "$level" "$seed" "$input"
      BEFORE=""
    fi
  done
done
uptime >> "$OUT/machine.txt"
column -s, -t < "$CSV" | cut -c1-400
echo "measure_dtu_pose_refinement: $CSV"

# Reconstruction with the true, given and refined poses: held-out silhouette IoU (3 folds) of
# voxel carving and the sphere method, one fvg-eval run over every dataset.
if [[ -x "$BIN/fvg-eval" && -z "${FVG_MEASURE_NO_EVAL:-}" ]]; then
  eval_args=(--dataset "$OUT/truth")
  for level in $LEVELS; do
    deg=${level%%:*} mm=${level##*:}
    for seed in $SEEDS; do
      eval_args+=(--dataset "$OUT/given-${deg}deg-${mm}mm-s$seed" --dataset "$OUT/after-${deg}deg-${mm}mm-s$seed")
    done
  done
  rm -rf "$OUT/eval"
  "$BIN/fvg-eval" "${eval_args[@]}" --methods voxel,sphere --folds 3 --out "$OUT/eval" > "$OUT/eval.log" 2>&1
  python3 - "$OUT/eval/metrics.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
iou = {(r["dataset"], r["method"]): float(r["sil_iou_kfold"] or "nan") for r in rows}
print("dataset,method,sil_iou_kfold,vs_truth_percent")
for (dataset, method), value in sorted(iou.items()):
    truth = iou.get(("truth", method), float("nan"))
    print(f"{dataset},{method},{value:.4f},{100 * (value - truth) / truth:+.1f}")
PY
fi
