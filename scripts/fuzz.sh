#!/usr/bin/env bash
# Coverage-guided fuzzing of every reader with libFuzzer: builds the fuzz targets of tests/fuzz
# with clang-14 (-fsanitize=fuzzer,address,undefined; top-level option FVG_FUZZ=ON) in a
# separate build folder and runs them one after another, FVG_FUZZ_SECONDS each (default 600), on
# one core at low priority. Seeds: tests/fuzz/corpus/<target>/ plus, when ../shared/datasets is
# there, real files of that kind (the dino's par file, lego's transforms, DTU's npz, YCB meshes).
# The growing corpus is kept in the build folder between runs. A finding (crash, sanitizer
# report, exception other than fvg::Error, leak, > 2 GB, > FVG_FUZZ_TIMEOUT s (default 10; raise it on a
# loaded machine) per input) stops that target
# with a non-zero exit; its input is in BUILD/findings/<target>/: fix the bug, then add the file
# to tests/fuzz/regressions/<target>/ so the test suite replays it from then on.
#
#   scripts/fuzz.sh                        # every target
#   FVG_FUZZ_SECONDS=60 scripts/fuzz.sh npy colmap_text
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FVG_FUZZ_BUILD:-$root/build-fuzz}"
seconds="${FVG_FUZZ_SECONDS:-600}"
jobs="${FVG_JOBS:-2}"
shared="$root/../shared/datasets"
all=(dataset_json mesh_ply mesh_obj mesh_off mesh_stl point_cloud_ply npy npz middlebury colmap_text colmap_binary nerf
     p_matrices hand_json png_mask)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")

"$root/scripts/install-deps.sh" --fuzz
mkdir -p "$build"
CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFVG_FUZZ=ON \
  -DFVG_BUILD_BENCHMARKS=OFF >"$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j"$jobs" --target "${targets[@]/#/fuzz_}"

# Real files of each kind as extra seeds (read-only: copied, never written).
extra_seeds() {
  case "$1" in
    middlebury) ls "$shared"/images/middlebury_dinoSparseRing/*_par.txt ;;
    nerf) ls "$shared"/images/nerf_synthetic_lego/transforms_train.json ;;
    npz) ls "$shared"/images/dtu_scan24/cameras_sphere.npz ;;
    mesh_obj) ls "$shared"/meshes/ycb/*/*.obj ;;
    mesh_ply) ls "$shared"/meshes/classic/stanford_bunny/*.ply ;;
    png_mask) ls "$shared"/images/dtu_scan24/mask/000.png "$shared"/images/nerf_synthetic_lego/train/r_0.png ;;
  esac 2>/dev/null || true
}

status=0
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"; findings="$build/findings/$t"
  mkdir -p "$corpus" "$findings"
  cp -n "$root/tests/fuzz/corpus/$t"/* "$corpus"/ 2>/dev/null || true
  for f in $(extra_seeds "$t"); do cp -n "$f" "$corpus/shared-$(basename "$f")"; done
  echo "[fuzz] $t: ${seconds}s" >&2
  if ! nice -n 10 "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout="${FVG_FUZZ_TIMEOUT:-10}" -max_len=65536 \
      -print_final_stats=1 -artifact_prefix="$findings/" "$corpus" 2>"$build/fuzz-$t.log"; then
    echo "[fuzz] $t: FINDING, see $build/fuzz-$t.log and $findings/" >&2
    tail -40 "$build/fuzz-$t.log" >&2
    status=1
  else
    echo "[fuzz] $t: no finding ($(grep -o 'stat::number_of_executed_units: [0-9]*' "$build/fuzz-$t.log" | tail -1))" >&2
  fi
done
exit $status
