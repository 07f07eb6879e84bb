#!/usr/bin/env bash
# Measures camera pose refinement (stage 4) on rendered, textured scenes; the figures of
# docs/pose-refinement.md come from this one command:
#
#   scripts/measure_pose_refinement.sh [BUILD_DIR] [OUT_DIR]
#
# For pose errors 0.5 deg/2 mm, 1 deg/5 mm, 2 deg/10 mm per view plus a shared camera-frame
# hand-eye offset of half that size, and two camera layouts (the paper's 13 stations and a
# denser 25-station one), it renders a dataset (fvg-render), refines the poses
# (fvg-refine-poses) and reports rotation/translation errors before and after, absolute and
# relative (after the best rigid / similarity alignment to the truth), the shared offset's parts
# (tilt, height, yaw, horizontal shift, scale), and the reconstruction accuracy with the true,
# given, refined and refined-then-aligned poses from fvg-eval (voxel carving and the paper's
# sphere method, in one fvg-eval run per case). Also: exact given poses and an untextured scene
# (both must keep the input poses), an ablation on the paper layout (keypoint refinement off,
# hand-eye block on) and two other objects (bottle, cylinder) at 1 deg / 5 mm.
# Needs: fvg-render, fvg-refine-poses, fvg-eval built in BUILD_DIR (fvg-reconstruct and
# fvg-plan too for the grasp-quality table); jq; python3 (plain) for the oracle gauge.
set -euo pipefail

BUILD=${1:-/work/build-calib}
OUT=${2:-/tmp/fvg-measure-pose-refinement}
BIN="$BUILD/bin"
OBJECT=${FVG_MEASURE_OBJECT:-smooth-prism}
for tool in "$BIN/fvg-render" "$BIN/fvg-refine-poses" "$BIN/fvg-eval"; do
  [[ -x "$tool" ]] || { echo "measure_pose_refinement: missing $tool (build it first)" >&2; exit 1; }
done
command -v jq >/dev/null || { echo "measure_pose_refinement: jq is required" >&2; exit 1; }
mkdir -p "$OUT"
echo "case,poses,status,cei_deg,eegi_deg,prism_area,epsilon_l1,force_closure" > "$OUT/grasp_quality.csv"
CSV="$OUT/pose_refinement.csv"
echo "layout,views,level,status,rot_abs_before_deg,rot_abs_after_deg,rot_rel_before_deg,rot_rel_after_deg,rot_factor,ctr_abs_before_mm,ctr_abs_after_mm,ctr_rel_rigid_before_mm,ctr_rel_rigid_after_mm,ctr_rel_sim_before_mm,ctr_rel_sim_after_mm,ctr_sim_factor,tilt_before_deg,tilt_after_deg,height_before_mm,height_after_mm,yaw_before_deg,yaw_after_deg,horiz_before_mm,horiz_after_mm,scale_before,scale_after,tracks,table_points,rms_before_px,rms_after_px,refine_s,voxel_chamfer_true_mm,voxel_chamfer_given_mm,voxel_chamfer_refined_mm,voxel_chamfer_refined_aligned_mm,voxel_iou_true,voxel_iou_given,voxel_iou_refined,voxel_iou_refined_aligned,sphere_chamfer_true_mm,sphere_chamfer_given_mm,sphere_chamfer_refined_mm,sphere_chamfer_refined_aligned_mm,voxel_acc_true_mm,voxel_acc_refined_mm,voxel_comp_true_mm,voxel_comp_refined_mm,keypoints_refined,keypoint_shift_px,hand_eye_est_deg" > "$CSV"

render() {  # out, extra args...
  local out=$1; shift
  "$BIN/fvg-render" --object "$OBJECT" --texture noise --table-texture noise --texture-cell 0.004 \
    --out "$out" --quiet "$@"
}
# Reconstruction accuracy from fvg-eval: voxel carving (~1.1 mm voxels) and the paper's sphere
# method on the four pose variants of a case, in one run. metric DIR DATASET METHOD FIELD [SCALE]
evaluate() {  # case dir
  "$BIN/fvg-eval" --dataset "$1/true" --dataset "$1/given" --dataset "$1/refined" \
    --dataset "$1/refined_aligned" --methods voxel,sphere --folds 0 --voxel-resolution 200 \
    --out "$1/eval" --quiet
}
metric() {
  jq -r --arg d "$2" --arg m "$3" --arg f "$4" --argjson s "${5:-1}" \
    '.rows[] | select(.dataset == $d and .method == $m) | (.[$f] // 0) * $s' "$1/eval/metrics.json"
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
    evaluate "$dir"
    recon=""
    for field in "voxel chamfer 1000" "voxel volume_iou 1" "sphere chamfer 1000"; do
      read -r method key scale <<<"$field"
      for variant in true given refined refined_aligned; do
        recon="$recon,$(metric "$dir" "$variant" "$method" "$key" "$scale")"
      done
    done
    recon="$recon,$(metric "$dir" true voxel acc_mean 1000),$(metric "$dir" refined voxel acc_mean 1000)"
    recon="$recon,$(metric "$dir" true voxel comp_mean 1000),$(metric "$dir" refined voxel comp_mean 1000)"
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
    extra=$(jq -r '[.keypoint_refinement.refined, .keypoint_refinement.mean_shift_px, .hand_eye.rotation_deg] | @csv' "$S")
    echo "$row$recon,$extra" >> "$CSV"
  done
done

# Ablation on the paper layout (same datasets): the old observations (keypoint refinement off)
# and the shared hand-eye block on (weak prior 5 deg / 50 mm, and a tighter 5 mm translation
# prior), against the true hand-eye offset of the dataset.
ABL="$OUT/ablation.csv"
echo "layout,level,variant,status,rot_rel_after_deg,ctr_rel_sim_after_mm,rot_abs_after_deg,ctr_abs_after_mm,horiz_after_mm,scale_after,hand_eye_est_deg,hand_eye_est_mm,hand_eye_true_deg,hand_eye_true_mm" > "$ABL"
for level in "${levels[@]}"; do
  read -r deg mm he_deg he_mm <<<"$level"
  dir="$OUT/paper-${deg}deg-${mm}mm"
  for variant_spec in "default:" "no_keypoint_refinement:--keypoint-refinement off" \
                      "hand_eye:--hand-eye on" "hand_eye_prior5mm:--hand-eye on --hand-eye-prior-mm 5"; do
    variant=${variant_spec%%:*}
    args=${variant_spec#*:}
    if [[ "$variant" != default ]]; then
      # shellcheck disable=SC2086
      "$BIN/fvg-refine-poses" --dataset "$dir/given" --out "$dir/ablation_$variant" --quiet $args
      S="$dir/ablation_$variant/summary.json"
    else
      S="$dir/refined/summary.json"
    fi
    truth=$(jq -r '.scene.hand_eye_offset | [(2 * ((.rotation_wxyz[0] | if . > 1 then 1 else . end) | acos) * 180 / 3.141592653589793), ((.translation | map(. * .) | add | sqrt) * 1000)] | @csv' "$dir/given/dataset.json")
    jq -r --arg level "${deg}deg/${mm}mm" --arg variant "$variant" '.pose_errors.refined as $e |
      ["paper", $level, $variant, .status, $e.relative_similarity.rotation_mean_deg, $e.relative_similarity.center_mean_m*1000,
       $e.absolute.rotation_mean_deg, $e.absolute.center_mean_m*1000, $e.rigid_offset.horizontal_m*1000,
       $e.similarity_offset.scale, .hand_eye.rotation_deg, .hand_eye.translation_m*1000] | @csv' "$S" | tr -d '\n' >> "$ABL"
    echo ",$truth" >> "$ABL"
  done
done
echo "ablation: $ABL" >&2
column -s, -t < "$ABL" >&2 || cat "$ABL" >&2

# Other objects (paper layout, 1 deg / 5 mm, other seeds): does it carry over beyond the prism?
OTHER="$OUT/other_objects.csv"
echo "object,seed,status,rot_rel_before_deg,rot_rel_after_deg,rot_factor,ctr_rel_sim_before_mm,ctr_rel_sim_after_mm,ctr_factor,rot_abs_after_deg,ctr_abs_after_mm" > "$OTHER"
for spec in "bottle 8" "cylinder 9"; do
  read -r object seed <<<"$spec"
  dir="$OUT/other-$object"
  "$BIN/fvg-render" --object "$object" --texture noise --table-texture noise --texture-cell 0.004 \
    --out "$dir/given" --quiet --n1 4 --n2 8 --pose-error-deg 1 --pose-error-mm 5 \
    --hand-eye-deg 0.5 --hand-eye-mm 2.5 --seed "$seed"
  "$BIN/fvg-refine-poses" --dataset "$dir/given" --out "$dir/refined" --quiet
  jq -r --arg object "$object" --arg seed "$seed" '.pose_errors as $e |
    [$object, $seed, .status, $e.given.relative_similarity.rotation_mean_deg, $e.refined.relative_similarity.rotation_mean_deg,
     ($e.given.relative_similarity.rotation_mean_deg / $e.refined.relative_similarity.rotation_mean_deg),
     $e.given.relative_similarity.center_mean_m*1000, $e.refined.relative_similarity.center_mean_m*1000,
     ($e.given.relative_similarity.center_mean_m / $e.refined.relative_similarity.center_mean_m),
     $e.refined.absolute.rotation_mean_deg, $e.refined.absolute.center_mean_m*1000] | @csv' "$dir/refined/summary.json" >> "$OTHER"
done
column -s, -t < "$OTHER" >&2 || cat "$OTHER" >&2

# The best absolute error any refinement can reach with these priors: the TRUE relative poses
# (perfect images; tilt and height fixed as the table fixes them) placed by the same priors
# (1 deg, 10 mm) on the given poses, i.e. the world yaw, x/y shift and scale minimising the
# prior cost (Nelder-Mead; plain python3). Compared with the refined absolute error.
ORACLE_PY="$OUT/oracle_gauge.py"
cat > "$ORACLE_PY" <<'PYEOF'
# Oracle gauge: the true relative poses (perfect images) placed by the priors (1 deg, 10 mm) on
# the given poses; the best possible absolute error of any refinement with these priors.
import json, sys, math
def qmat(w,x,y,z):
    return [[1-2*(y*y+z*z),2*(x*y-z*w),2*(x*z+y*w)],[2*(x*y+z*w),1-2*(x*x+z*z),2*(y*z-x*w)],[2*(x*z-y*w),2*(y*z+x*w),1-2*(x*x+y*y)]]
def mm(a,b): return [[sum(a[i][k]*b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
def tr(a): return [[a[j][i] for j in range(3)] for i in range(3)]
def mv(a,v): return [sum(a[i][k]*v[k] for k in range(3)) for i in range(3)]
def pose(p):
    R=qmat(*p['rotation_wxyz']); t=p['translation']; C=[-x for x in mv(tr(R),t)]; return R,C
def ang(A,B):
    M=mm(tr(A),B); c=(M[0][0]+M[1][1]+M[2][2]-1)/2; return math.acos(max(-1,min(1,c)))
d=json.load(open(sys.argv[1]))
T=[pose(v['cam_from_world_true']) for v in d['views']]
G=[pose(v['cam_from_world']) for v in d['views']]
sr=math.radians(1.0); sc=0.01
def apply(x):
    psi,tx,ty,ls=x; s=math.exp(ls); c,sn=math.cos(psi),math.sin(psi)
    Rz=[[c,-sn,0],[sn,c,0],[0,0,1]]
    out=[]
    for R,C in T:
        Ct=mv(Rz,C); out.append((mm(R,tr(Rz)),[s*Ct[0]+tx,s*Ct[1]+ty,s*(Ct[2]-0)+0]))
    return out
def cost(x):
    e=0
    for (R,C),(Rg,Cg) in zip(apply(x),G):
        e+=(ang(R,Rg)/sr)**2+sum((C[k]-Cg[k])**2 for k in range(3))/sc**2
    return e
# Nelder-Mead
import itertools
n=4; pts=[[0,0,0,0]]
steps=[0.01,0.005,0.005,0.01]
for i in range(n):
    p=[0]*n; p[i]=steps[i]; pts.append(p)
vals=[cost(p) for p in pts]
for it in range(3000):
    order=sorted(range(n+1),key=lambda i:vals[i]); pts=[pts[i] for i in order]; vals=[vals[i] for i in order]
    cen=[sum(p[k] for p in pts[:-1])/n for k in range(n)]
    xr=[cen[k]+(cen[k]-pts[-1][k]) for k in range(n)]; fr=cost(xr)
    if fr<vals[0]:
        xe=[cen[k]+2*(cen[k]-pts[-1][k]) for k in range(n)]; fe=cost(xe)
        pts[-1],vals[-1]=(xe,fe) if fe<fr else (xr,fr)
    elif fr<vals[-2]: pts[-1],vals[-1]=xr,fr
    else:
        xc=[cen[k]+0.5*(pts[-1][k]-cen[k]) for k in range(n)]; fc=cost(xc)
        if fc<vals[-1]: pts[-1],vals[-1]=xc,fc
        else:
            pts=[pts[0]]+[[pts[0][k]+0.5*(p[k]-pts[0][k]) for k in range(n)] for p in pts[1:]]; vals=[vals[0]]+[cost(p) for p in pts[1:]]
x=pts[0]
A=apply(x)
ce=sum(math.dist(C,Ct) for (R,C),(Rt,Ct) in zip(A,T))/len(T)
re=sum(math.degrees(ang(R,Rt)) for (R,C),(Rt,Ct) in zip(A,T))/len(T)
print("%.4f,%.3f,%.5f,%.4f,%.3f" % (math.degrees(x[0]), math.hypot(x[1],x[2])*1e3, math.exp(x[3]), re, ce*1e3))
PYEOF
ORACLE="$OUT/oracle.csv"
echo "case,oracle_yaw_deg,oracle_horizontal_mm,oracle_scale,oracle_rot_abs_deg,oracle_ctr_abs_mm,refined_rot_abs_deg,refined_ctr_abs_mm" > "$ORACLE"
if command -v python3 >/dev/null; then
  for layout_spec in "${layouts[@]}"; do
    layout=${layout_spec%%:*}
    for level in "${levels[@]}"; do
      read -r deg mm he_deg he_mm <<<"$level"
      name="$layout-${deg}deg-${mm}mm"
      refined=$(jq -r '[.pose_errors.refined.absolute.rotation_mean_deg, .pose_errors.refined.absolute.center_mean_m*1000] | @csv' "$OUT/$name/refined/summary.json")
      echo "$name,$(python3 "$ORACLE_PY" "$OUT/$name/given/dataset.json"),$refined" >> "$ORACLE"
    done
  done
  column -s, -t < "$ORACLE" >&2 || cat "$ORACLE" >&2
fi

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
  echo "| layout | level | status | rot. abs before→after (°) | rot. rel before→after (°) | × | centre abs before→after (mm) | centre rel (sim.) before→after (mm) | × | tilt before→after (°) | height before→after (mm) | yaw before→after (°) | horiz. before→after (mm) | scale before→after | voxel chamfer true / given / refined / refined-aligned (mm) | voxel IoU true / given / refined / refined-aligned | sphere chamfer true / given / refined / refined-aligned (mm) |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
  tail -n +2 "$CSV" | tr -d '"' | awk -F, '{printf "| %s (%s) | %s | %s | %.3f→%.3f | %.3f→%.3f | %.1f | %.2f→%.2f | %.2f→%.2f | %.1f | %.3f→%.3f | %.2f→%.2f | %.3f→%.3f | %.2f→%.2f | %.4f→%.4f | %.2f / %.2f / %.2f / %.2f | %.3f / %.3f / %.3f / %.3f | %.2f / %.2f / %.2f / %.2f |\n", $1,$2,$3,$4,$5,$6,$7,$8,$9,$10,$11,$14,$15,$16,$17,$18,$19,$20,$21,$22,$23,$24,$25,$26,$32,$33,$34,$35,$36,$37,$38,$39,$40,$41,$42,$43}'
} | tee "$OUT/pose_refinement.md"
echo "CSV: $CSV" >&2
if [[ $(wc -l < "$OUT/grasp_quality.csv") -gt 1 ]]; then
  echo "grasp quality (fvg-reconstruct --method sphere, fvg-plan):" >&2
  cat "$OUT/grasp_quality.csv"
fi
