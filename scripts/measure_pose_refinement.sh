#!/usr/bin/env bash
# Measures camera pose refinement (SPEC stage 4) on rendered, textured scenes; the figures of
# docs/pose-refinement.md come from this one command:
#
#   scripts/measure_pose_refinement.sh [BUILD_DIR] [OUT_DIR]
#
# For pose errors 0.5 deg/2 mm, 1 deg/5 mm, 2 deg/10 mm per view plus a shared camera-frame
# hand-eye offset of half that size, and two camera layouts (the paper's 13 stations and a
# denser 25-station one), it renders a dataset (fvg-render), refines the poses
# (fvg-refine-poses) and reports rotation/translation errors before and after, absolute and
# relative (after the best rigid / similarity alignment to the truth), the shared offset's parts
# (tilt, height, yaw, horizontal shift, scale), and the accuracy of a visual hull carved with
# the true, given and refined poses (calib_hull_accuracy; fvg-eval too when it exists).
# Also: exact given poses and an untextured scene (both must keep the input poses).
# Needs: fvg-render, fvg-refine-poses, calib_hull_accuracy built in BUILD_DIR; jq.
set -euo pipefail

BUILD=${1:-/work/build-calib}
OUT=${2:-/tmp/fvg-measure-pose-refinement}
BIN="$BUILD/bin"
HULL="$BUILD/bench/calib_hull_accuracy"
OBJECT=${FVG_MEASURE_OBJECT:-smooth-prism}
for tool in "$BIN/fvg-render" "$BIN/fvg-refine-poses" "$HULL"; do
  [[ -x "$tool" ]] || { echo "measure_pose_refinement: missing $tool (build it first)" >&2; exit 1; }
done
command -v jq >/dev/null || { echo "measure_pose_refinement: jq is required" >&2; exit 1; }
mkdir -p "$OUT"
echo "case,poses,status,cei_deg,eegi_deg,prism_area,epsilon_l1,force_closure" > "$OUT/grasp_quality.csv"
CSV="$OUT/pose_refinement.csv"
echo "layout,views,level,status,rot_abs_before_deg,rot_abs_after_deg,rot_rel_before_deg,rot_rel_after_deg,rot_factor,ctr_abs_before_mm,ctr_abs_after_mm,ctr_rel_rigid_before_mm,ctr_rel_rigid_after_mm,ctr_rel_sim_before_mm,ctr_rel_sim_after_mm,ctr_sim_factor,tilt_before_deg,tilt_after_deg,height_before_mm,height_after_mm,yaw_before_deg,yaw_after_deg,horiz_before_mm,horiz_after_mm,scale_before,scale_after,tracks,table_points,rms_before_px,rms_after_px,refine_s,hull_true_acc_mm,hull_given_acc_mm,hull_refined_acc_mm,hull_refined_aligned_acc_mm,hull_true_chamfer_mm,hull_given_chamfer_mm,hull_refined_chamfer_mm,hull_refined_aligned_chamfer_mm,vol_true,vol_given,vol_refined,vol_refined_aligned,torn_given,torn_refined,torn_refined_aligned" > "$CSV"

render() {  # out, extra args...
  local out=$1; shift
  "$BIN/fvg-render" --object "$OBJECT" --texture noise --table-texture noise --texture-cell 0.004 \
    --out "$out" --quiet "$@"
}
hull() {  # dataset -> "chamfer_mm acc_mm volume_ratio outside_fraction"
  "$HULL" "$1" --json "$1/hull_accuracy.json" >/dev/null
  jq -r '[.chamfer_m*1000, .surface_to_mesh_m.mean*1000, .volume_ratio, .mesh_outside_fraction] | @tsv' "$1/hull_accuracy.json"
}

levels=("0.5 2 0.25 1" "1 5 0.5 2.5" "2 10 1 5")
layouts=("paper:--n1 4 --n2 8" "dense:--n1 8 --n2 16")
for layout_spec in "${layouts[@]}"; do
  layout=${layout_spec%%:*}
  layout_args=${layout_spec#*:}
  for level in "${levels[@]}"; do
    read -r deg mm he_deg he_mm <<<"$level"
    name="$layout-${deg}deg-${mm}mm"
    dir="$OUT/$name"
    echo "== $name (hand-eye ${he_deg} deg / ${he_mm} mm)" >&2
    # shellcheck disable=SC2086
    render "$dir/given" $layout_args --pose-error-deg "$deg" --pose-error-mm "$mm" \
      --hand-eye-deg "$he_deg" --hand-eye-mm "$he_mm" --seed 7
    "$BIN/fvg-refine-poses" --dataset "$dir/given" --out "$dir/true" --use-true-poses --quiet
    start=$(date +%s.%N)
    "$BIN/fvg-refine-poses" --dataset "$dir/given" --out "$dir/refined" --quiet
    end=$(date +%s.%N)
    # The refined poses re-expressed after their best similarity alignment to the truth: what
    # the hull would be if the shared offset (invisible in images) were known.
    "$BIN/fvg-refine-poses" --dataset "$dir/refined" --out "$dir/refined_aligned" --quiet \
      --keep-input --align-to-truth similarity
    read -r ch_t acc_t vol_t torn_t <<<"$(hull "$dir/true")"
    read -r ch_g acc_g vol_g torn_g <<<"$(hull "$dir/given")"
    read -r ch_r acc_r vol_r torn_r <<<"$(hull "$dir/refined")"
    read -r ch_a acc_a vol_a torn_a <<<"$(hull "$dir/refined_aligned")"
    if [[ -x "$BIN/fvg-eval" ]]; then
      "$BIN/fvg-eval" --dataset "$dir/true" --dataset "$dir/given" --dataset "$dir/refined" \
        --dataset "$dir/refined_aligned" --out "$dir/eval" --quiet || echo "fvg-eval failed on $name" >&2
    fi
    # Grasp quality with true / given / refined poses, when the reconstruction and planner
    # apps are built (sphere compression -> fvg-plan).
    if [[ -x "$BIN/fvg-reconstruct" && -x "$BIN/fvg-plan" ]]; then
      for variant in true given refined refined_aligned; do
        if "$BIN/fvg-reconstruct" --dataset "$dir/$variant" --method sphere --out "$dir/$variant.recon" --quiet &&
           "$BIN/fvg-plan" --surface "$dir/$variant.recon/surface.ply" --out "$dir/$variant.plan" --quiet; then
          jq -r --arg name "$name" --arg variant "$variant" \
            '[$name, $variant, .status, .cei_deg, .eegi_deg, .prism_area, .epsilon_l1, .force_closure] | @csv' \
            "$dir/$variant.plan/grasp.json" >> "$OUT/grasp_quality.csv"
        else
          echo "\"$name\",\"$variant\",\"reconstruct/plan failed\"" >> "$OUT/grasp_quality.csv"
        fi
      done
    fi
    S="$dir/refined/summary.json"
    row=$(jq -r --arg layout "$layout" --arg level "${deg}deg/${mm}mm" --arg secs "$(echo "$end - $start" | bc)" '
      .pose_errors as $e |
      [$layout, (.views|length), $level, .status,
       $e.given.absolute.rotation_mean_deg, $e.refined.absolute.rotation_mean_deg,
       $e.given.relative_similarity.rotation_mean_deg, $e.refined.relative_similarity.rotation_mean_deg,
       ($e.given.relative_similarity.rotation_mean_deg / $e.refined.relative_similarity.rotation_mean_deg),
       $e.given.absolute.center_mean_m*1000, $e.refined.absolute.center_mean_m*1000,
       $e.given.relative_rigid.center_mean_m*1000, $e.refined.relative_rigid.center_mean_m*1000,
       $e.given.relative_similarity.center_mean_m*1000, $e.refined.relative_similarity.center_mean_m*1000,
       ($e.given.relative_similarity.center_mean_m / $e.refined.relative_similarity.center_mean_m),
       $e.given.rigid_offset.tilt_deg, $e.refined.rigid_offset.tilt_deg,
       $e.given.similarity_offset.height_m*1000, $e.refined.similarity_offset.height_m*1000,
       $e.given.rigid_offset.yaw_deg, $e.refined.rigid_offset.yaw_deg,
       $e.given.rigid_offset.horizontal_m*1000, $e.refined.rigid_offset.horizontal_m*1000,
       $e.given.similarity_offset.scale, $e.refined.similarity_offset.scale,
       .tracks_triangulated, .table_points, .rms_before_px, .rms_after_px, ($secs|tonumber)] | @csv' "$S")
    echo "$row,$acc_t,$acc_g,$acc_r,$acc_a,$ch_t,$ch_g,$ch_r,$ch_a,$vol_t,$vol_g,$vol_r,$vol_a,$torn_g,$torn_r,$torn_a" >> "$CSV"
  done
done

# Exact given poses and an untextured scene: the input poses must be kept.
echo "== exact poses / no texture" >&2
"$BIN/fvg-render" --object "$OBJECT" --texture noise --table-texture noise --texture-cell 0.004 \
  --out "$OUT/exact/given" --quiet --seed 7
"$BIN/fvg-refine-poses" --dataset "$OUT/exact/given" --out "$OUT/exact/refined" --quiet
"$BIN/fvg-render" --object "$OBJECT" --out "$OUT/untextured/given" --quiet --seed 7 \
  --pose-error-deg 1 --pose-error-mm 5
"$BIN/fvg-refine-poses" --dataset "$OUT/untextured/given" --out "$OUT/untextured/refined" --quiet
{
  echo "exact poses:      $(jq -r '.status + " | " + .message + " | would-be change max " + ([.views[].rotation_change_deg]|max|tostring) + " deg"' "$OUT/exact/refined/summary.json")"
  echo "untextured scene: $(jq -r '.status + " | " + .message' "$OUT/untextured/refined/summary.json")"
} | tee "$OUT/keep_cases.txt"

# A readable table (markdown) of the main figures.
{
  echo "| layout | level | status | rot. abs before→after (°) | rot. rel before→after (°) | × | centre rel (sim.) before→after (mm) | × | tilt before→after (°) | height before→after (mm) | yaw before→after (°) | horiz. before→after (mm) | hull chamfer true / given / refined / refined-aligned (mm) | hull volume ratio true / given / refined | mesh carved away given / refined |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
  tail -n +2 "$CSV" | tr -d '"' | awk -F, '{printf "| %s (%s) | %s | %s | %.3f→%.3f | %.3f→%.3f | %.1f | %.2f→%.2f | %.1f | %.3f→%.3f | %.2f→%.2f | %.3f→%.3f | %.2f→%.2f | %.2f / %.2f / %.2f / %.2f | %.2f / %.2f / %.2f | %.1f%% / %.1f%% |\n", $1,$2,$3,$4,$5,$6,$7,$8,$9,$14,$15,$16,$17,$18,$19,$20,$21,$22,$23,$24,$36,$37,$38,$39,$40,$41,$42,100*$44,100*$45}'
} | tee "$OUT/pose_refinement.md"
echo "CSV: $CSV" >&2
if [[ $(wc -l < "$OUT/grasp_quality.csv") -gt 1 ]]; then
  echo "grasp quality (fvg-reconstruct --method sphere, fvg-plan):" >&2
  cat "$OUT/grasp_quality.csv"
fi
