#!/usr/bin/env bash
# Local planner against the global search, and both against the real object, on the nine objects
# of docs/planner.md: the smooth prism, the sphere and the seven YCB meshes of ../shared/datasets,
# each rendered by fvg-render (13 views, 640x480) and reconstructed by fvg-reconstruct with its
# defaults, then planned by fvg-plan (defaults: global search on, scored on the dataset's
# ground-truth mesh: each fingertip pad cast onto it, the nearest-point model beside it). Extra
# arguments go to fvg-plan (e.g. --objective penalized). Prints a markdown table, the median of
# local / global epsilon, and a table of the two ground-truth models per finger.
#   scripts/measure_grasps.sh BUILD_DIR OUT_DIR [fvg-plan options...]
# FVG_RECONSTRUCT_OPTIONS (words) go to fvg-reconstruct, e.g. "--center-method centroid-rays".
# Renders and reconstructions are kept in OUT_DIR and reused; about two minutes the first time.
set -euo pipefail
build=${1:?usage: $0 BUILD_DIR OUT_DIR [fvg-plan options]}
out=${2:?usage: $0 BUILD_DIR OUT_DIR [fvg-plan options]}
shift 2
bin="$build/bin"
here="$(cd "$(dirname "$0")/.." && pwd)"
shared="${FVG_SHARED_DATASETS:-$here/../shared/datasets}"
mkdir -p "$out"
read -r -a reconstruct_options <<<"${FVG_RECONSTRUCT_OPTIONS:-}"
tag=$(printf '%s' "${*:-defaults}" | tr -c 'A-Za-z0-9.=-' '_')

objects=()
prepare() {  # name object [extra fvg-render options]
  local name=$1 object=$2
  shift 2
  if [[ "$object" == */* && ! -f "$object" ]]; then
    echo "skip $name: $object not found" >&2
    return
  fi
  [[ -f "$out/$name/dataset/dataset.json" ]] || "$bin/fvg-render" --quiet --object "$object" --out "$out/$name/dataset" "$@"
  [[ -f "$out/$name/reconstruction/surface.ply" ]] ||
    "$bin/fvg-reconstruct" --quiet --dataset "$out/$name/dataset" --method sphere \
      ${reconstruct_options[@]+"${reconstruct_options[@]}"} --out "$out/$name/reconstruction"
  objects+=("$name")
}
prepare smooth-prism smooth-prism
prepare sphere sphere
ycb="$shared/meshes/ycb"
# At 0.4 m the views clip the box.
prepare cracker-box "$ycb/003_cracker_box/cracker_box_visual.obj" --distance 0.6 --top-distance 0.6
prepare tomato-soup-can "$ycb/005_tomato_soup_can/tomato_soup_can_visual.obj"
prepare mustard-bottle "$ycb/006_mustard_bottle/mustard_bottle_visual.obj"
prepare banana "$ycb/011_banana/banana_visual.obj"
prepare apple "$ycb/013_apple/apple_visual.obj"
prepare bowl "$ycb/024_bowl/bowl_visual.obj"
prepare mug "$ycb/025_mug/mug_visual.obj"

for name in "${objects[@]}"; do
  "$bin/fvg-plan" --quiet --surface "$out/$name/reconstruction/surface.ply" --out "$out/$name/plan-$tag" "$@" ||
    echo "fvg-plan failed on $name" >&2
done

python3 - "$out" "$tag" "${objects[@]}" <<'EOF'
import json, math, os, statistics, sys
out, tag, names = sys.argv[1], sys.argv[2], sys.argv[3:]
fmt = lambda v, p=3: "" if v is None else f"{v:.{p}f}"
yes = lambda v: "" if v is None else ("yes" if v else "no")
joined = lambda values, p: " / ".join("misses" if v is None else f"{v:.{p}f}" for v in values)
print("| object | status | source | CEI (deg) | EEGI (deg) | eps local | eps global | local / global | eps on object | "
      "force closure on object | largest gap (mm) | on air | planning (ms) | global search (ms) |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
ratios, truths = [], []
for name in names:
    path = os.path.join(out, name, f"plan-{tag}", "grasp.json")
    if not os.path.exists(path):
        print(f"| {name} | no plan |" + " |" * 12)
        ratios.append(0.0)
        continue
    g = json.load(open(path))
    glob = g.get("global_search", {})
    if g.get("restart", {}).get("palm_rechosen"):
        glob = g["surface_palm"]["global_search"]  # the restart's palm: compare with its own global search
    best = glob.get("best")
    eg = best["epsilon_l1"] if best else None
    ratio = g["epsilon_l1"] / eg if eg else (0.0 if g["epsilon_l1"] == 0 or not g["acceptable"] else None)
    if not g["acceptable"]:
        ratio = 0.0  # no acceptable grasp: counts as nothing
    ratios.append(ratio if ratio is not None else 0.0)
    t = g.get("ground_truth", {})
    if t:
        truths.append((name, t))
    source = g.get("source", "local")
    if "restart" in g:
        local = g["restart"]["local_grasp"]
        if local.get("rejection"):
            source += f" (local fails {local['rejection']})"
        elif not local.get("force_closure"):
            source += " (local not force closure)"
        else:
            source += " (local not force closure with the normal margin)"
    gap = (joined([t["max_gap_mm"]], 2) if "max_gap_mm" in t else "")
    print(f"| {name} | {g['status']}{'' if g['acceptable'] else ' (fails ' + str(g['rejection']) + ')'} | {source} | "
          f"{g['cei_deg']:.2f} | {g['eegi_deg']:.2f} | {g['epsilon_l1']:.3f} | {fmt(eg)} | {fmt(ratio, 2)} | "
          f"{fmt(t.get('epsilon_l1'))} | {yes(t.get('force_closure'))} | {gap} | "
          f"{t.get('contacts_on_air', '')} | {g['planning_time_ms']:.0f} | "
          f"{fmt(glob.get('summary', {}).get('time_ms'), 0)} |")
print(f"\nmedian local / global epsilon over {len(ratios)} objects: {statistics.median(ratios):.3f}")

# The two ground-truth models side by side: the pad cast (the score) and the nearest point.
if truths:
    pad = truths[0][1]["contacts"][0]["pad_radius_mm"]
    print(f"\nground truth: the pad cast (pad radius {pad:.1f} mm) and the nearest point; gaps per finger, signed "
          "(> 0: the fingertip closes beyond the planned contact); normal errors against the planned normals")
    print("| object | force closure (pad) | eps (pad) | gaps (mm, pad) | normal errors (deg, pad) | on air (pad) | "
          "force closure (nearest) | eps (nearest) | gaps (mm, nearest) | normal errors (deg, nearest) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, t in truths:
        c, n = t["contacts"], t["nearest_point"]
        print(f"| {name} | {yes(t['force_closure'])} | {t['epsilon_l1']:.3f} | "
              f"{joined([x['signed_gap_mm'] for x in c], 2)} | {joined([x['normal_error_deg'] for x in c], 0)} | "
              f"{t['contacts_on_air']} | {yes(n['force_closure'])} | {n['epsilon_l1']:.3f} | "
              f"{joined([x['nearest_signed_gap_mm'] for x in c], 2)} | "
              f"{joined([x['nearest_normal_error_deg'] for x in c], 0)} |")
EOF
