#!/usr/bin/env bash
# The bad-input corpus (docs/robustness.md): one case per class of hostile or broken input, run
# against the real apps. Each case sets up its input in a fresh folder, runs one app and checks
# the exit code, that stderr is one line "fvg-x: error: ..." holding the expected fragment (the
# file or option and what is wrong), and what must hold afterwards (inputs unchanged, nothing
# written outside --out, a failed run leaves --out as it was).
#
#   bad_input.sh BIN_DIR BASE_DIR DATA_DIR setup      renders the shared base inputs into BASE_DIR
#   bad_input.sh BIN_DIR BASE_DIR DATA_DIR CASE       runs one case (names: the case_* functions)
set -u
bin="$1"; base="$2"; data="$3"; name="$4"

fail() { echo "FAIL $name: $*" >&2; exit 1; }
note() { echo "[$name] $*" >&2; }

# Checksums of every file below a folder (names and contents), to prove it unchanged.
tree_sum() { (cd "$1" && find . -type f -print0 | LC_ALL=C sort -z | xargs -0 sha256sum | sha256sum); }

# expect RC FRAGMENT [--timeout S] [--vmem KB] -- APP ARGS...
# Runs the app (with --quiet), checks its exit code, one line on stderr holding FRAGMENT.
expect() {
  local want_rc="$1" fragment="$2" limit=120 vmem=""
  shift 2
  while [ "$1" != "--" ]; do
    case "$1" in
      --timeout) limit="$2"; shift 2 ;;
      --vmem) vmem="$2"; shift 2 ;;
      *) fail "expect: unknown flag $1" ;;
    esac
  done
  shift
  local app="$1"; shift
  local err="$work/stderr"
  (
    if [ -n "$vmem" ]; then
      # AddressSanitizer reserves terabytes of shadow address space, which ulimit -v forbids: a
      # sanitized app gets the same bound as ASan's own allocation limit instead.
      if ldd "$bin/$app" 2>/dev/null | grep -q libasan; then
        export ASAN_OPTIONS="${ASAN_OPTIONS:-}:allocator_may_return_null=0:max_allocation_size_mb=$((vmem / 1024))"
      else
        ulimit -v "$vmem"
      fi
    fi
    exec timeout -s KILL "$limit" "$bin/$app" --quiet "$@"
  ) >"$work/stdout" 2>"$err" </dev/null
  local rc=$?
  [ "$rc" -ne 137 ] || fail "$app was killed after ${limit}s (hang) or by the memory limit"
  [ "$rc" -eq "$want_rc" ] || fail "$app exited $rc, expected $want_rc; stderr: $(cat "$err")"
  if [ "$want_rc" -ne 0 ]; then
    [ "$(grep -c . "$err")" -eq 1 ] || fail "expected one line on stderr, got: $(cat "$err")"
    grep -q "^$app: error: " "$err" || fail "stderr is not '$app: error: ...': $(cat "$err")"
    grep -qF -- "$fragment" "$err" || fail "stderr lacks '$fragment': $(cat "$err")"
  fi
  note "ok: $app -> $rc $(head -c 300 "$err")"
}

# A fresh copy of the rendered base dataset (13 views of a sphere, 160x120, masks, object.ply).
copy_dataset() { cp -r "$base/sphere" "$1"; }

# A dataset.json edit: sed expression applied to the copy's dataset.json.
edit_json() { sed -i "$2" "$1/dataset.json"; }

# PLY point cloud with the given "x y z" lines (ascii).
write_points_ply() {
  local file="$1"; shift
  { printf 'ply\nformat ascii 1.0\nelement vertex %d\nproperty double x\nproperty double y\nproperty double z\nend_header\n' "$#"
    for p in "$@"; do echo "$p"; done; } >"$file"
}

setup() {
  rm -rf "$base"; mkdir -p "$base"
  "$bin/fvg-render" --quiet --object sphere --width 160 --height 120 --fx 200 --out "$base/sphere" ||
    fail "cannot render the base dataset"
  "$bin/fvg-reconstruct" --quiet --dataset "$base/sphere" --ns 600 --out "$base/recon" ||
    fail "cannot reconstruct the base surface"
  echo "setup done: $base"
}

# ---- Data loss on failure ----
case_silhouettes_out_is_input_fails_late() {
  copy_dataset "$work/ds"
  # The tenth view's mask is black: --clean-masks fails there, after nine masks were made.
  cp "$work/ds/masks/view_000.png" "$work/keep.png"
  "$bin/fvg-render" --quiet --object sphere --width 160 --height 120 --fx 200 --mask-grow -100 --out "$work/empty" ||
    fail "cannot render empty masks"
  cp "$work/empty/masks/view_009.png" "$work/ds/masks/view_009.png"
  local before; before="$(tree_sum "$work/ds")"
  expect 1 "view_009.png: empty silhouette" -- fvg-silhouettes --dataset "$work/ds" --out "$work/ds" --clean-masks --erode 3
  [ "$(tree_sum "$work/ds")" = "$before" ] || fail "the input folder changed"
  ls -a "$work" | grep -q 'fvg-tmp' && fail "a temporary folder was left behind"
  # And when it succeeds, --out = --dataset is made safe: images kept, masks replaced.
  cp "$work/keep.png" "$work/ds/masks/view_009.png"
  expect 0 "" -- fvg-silhouettes --dataset "$work/ds" --out "$work/ds" --clean-masks --erode 1
  [ -f "$work/ds/images/view_000.png" ] && [ -f "$work/ds/object.ply" ] || fail "the dataset lost files"
  expect 0 "" -- fvg-reconstruct --dataset "$work/ds" --ns 96 --out "$work/recon"
}

case_import_into_existing_dataset_fails() {
  copy_dataset "$work/ds"
  # A p-matrices import whose second image is corrupt fails while writing images.
  mkdir -p "$work/src/images"
  cp "$work/ds/images/view_000.png" "$work/src/images/a.png"
  printf 'not a png' >"$work/src/images/b.png"
  local p="200 0 79.5 0 0 200 59.5 0 0 0 1 0.5"
  printf 'a %s\nb %s\n' "$p" "$p" >"$work/src/cameras.txt"
  local before; before="$(tree_sum "$work/ds")"
  expect 1 "b.png: cannot decode image" -- fvg-import --format p-matrices --input "$work/src/cameras.txt" --out "$work/ds"
  [ "$(tree_sum "$work/ds")" = "$before" ] || fail "the existing dataset folder changed"
  # A successful re-import replaces the dataset but keeps files the import does not own.
  cp "$work/src/images/a.png" "$work/src/images/b.png"
  echo "my notes" >"$work/ds/notes.txt"
  expect 0 "" -- fvg-import --format p-matrices --input "$work/src/cameras.txt" --out "$work/ds"
  grep -q '"b"' "$work/ds/dataset.json" || fail "the new dataset.json is not in place"
  [ -f "$work/ds/notes.txt" ] || fail "a file of the user's in --out was lost"
}

case_render_interrupted_keeps_old() {
  copy_dataset "$work/ds"
  local before; before="$(tree_sum "$work/ds")"
  # Killed (SIGKILL: no clean-up code runs) while rendering large images into the old folder.
  timeout -s KILL 1 "$bin/fvg-render" --quiet --object sphere --width 2000 --height 1500 --antialias 4 \
    --out "$work/ds" >/dev/null 2>&1
  [ $? -eq 137 ] || fail "the render finished before it could be interrupted"
  [ "$(tree_sum "$work/ds")" = "$before" ] || fail "the interrupted render changed the old dataset"
  # The next run into the same --out removes the killed run's temporary folder.
  expect 0 "" -- fvg-render --object cube --width 160 --height 120 --fx 200 --out "$work/ds"
  ls -a "$work" | grep -q 'fvg-tmp' && fail "the killed run's temporary folder is still there"
  grep -q '"cube"' "$work/ds/dataset.json" || fail "the new render is not in place"
}

# ---- Writes outside --out ----
case_view_name_escapes() {
  mkdir -p "$work/a/b"
  copy_dataset "$work/a/b/ds"
  edit_json "$work/a/b/ds" 's#"name": "view_003"#"name": "../../../x"#'
  expect 1 "view name '../../../x' holds a path separator" -- fvg-silhouettes --dataset "$work/a/b/ds" --out "$work/a/b/out"
  [ ! -e "$work/x.png" ] && [ ! -e "$work/masks" ] && [ ! -e "$work/a/b/out" ] || fail "something was written"
  expect 1 "view name" -- fvg-run --dataset "$work/a/b/ds" --out "$work/a/b/run" --no-figures
}

case_image_path_escapes() {
  copy_dataset "$work/ds"
  cp "$work/ds/images/view_002.png" "$work/outside.png"
  edit_json "$work/ds" 's#"images/view_002.png"#"../outside.png"#'
  expect 1 "'../outside.png' climbs out with '..'" -- fvg-silhouettes --dataset "$work/ds" --out "$work/out"
  edit_json "$work/ds" "s#\"../outside.png\"#\"$work/outside.png\"#"
  expect 1 "is absolute" -- fvg-silhouettes --dataset "$work/ds" --out "$work/out"
}

# ---- Hangs and runaway cost from one accepted number ----
case_focal_1e18() {
  copy_dataset "$work/ds"
  edit_json "$work/ds" '0,/"fx": [0-9.e+]*/s//"fx": 1e18/'
  expect 1 "focal lengths" --timeout 60 -- fvg-reconstruct --dataset "$work/ds" --out "$work/out"
}

case_tolerance_1e300() {
  expect 2 "tolerance_px must lie in" --timeout 60 -- fvg-reconstruct --dataset "$base/sphere" --tolerance-px 1e-300 --out "$work/out"
}

case_hand_12_fingers() {
  expect 1 "9^12 = 282429536481 candidate combinations per planner move is above the limit" --timeout 60 -- \
    fvg-plan --surface "$base/recon/surface.ply" --hand "$data/hand-12-fingers.json" --out "$work/out"
}

case_replay_steps_100000() {
  expect 2 "--replay-steps: 100000 replay steps is above the limit of 10000" --timeout 60 -- \
    fvg-plan --surface "$base/recon/surface.ply" --replay-steps 100000 --out "$work/out"
  # Within the step limit, the snapshots' memory on a large surface is bounded too.
  FVG_MAX_SNAPSHOT_POINTS=1000 expect 2 "snapshot points (replay steps x surface points) is above the limit" -- \
    fvg-plan --surface "$base/recon/surface.ply" --replay-steps 100 --out "$work/out"
}

case_ns_1e8() {
  expect 2 "sphere points is above the limit" --timeout 30 -- fvg-reconstruct --dataset "$base/sphere" --ns 100000000 --out "$work/out"
  expect 2 "sphere points is above the limit" --timeout 30 -- fvg-run --object sphere --ns 100000000 --out "$work/out"
}

case_eval_samples_4e9() {
  expect 2 "samples is above the limit" --timeout 30 -- fvg-eval --dataset "$base/sphere" --methods sphere --samples 4000000000 --out "$work/out"
}

case_ply_header_claims_2e8_vertices() {
  printf 'ply\nformat ascii 1.0\nelement vertex 200000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n' \
    >"$work/huge.ply"
  # 2e8 vertices would take gigabytes: the header is checked against the file size first.
  expect 1 "huge.ply: header declares 200000000 vertices" --vmem 4000000 -- fvg-plan --surface "$work/huge.ply" --out "$work/out"
  printf 'ply\nformat ascii 1.0\nelement vertex 200000000\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n' \
    >"$work/mesh.ply"
  expect 1 "mesh.ply: header declares" --vmem 4000000 -- fvg-render --object "$work/mesh.ply" --out "$work/out"
}

case_fifo_and_device_inputs() {
  mkfifo "$work/surface.ply"
  expect 1 "surface.ply: is not a regular file" --timeout 20 -- fvg-plan --surface "$work/surface.ply" --out "$work/out"
  ln -s /dev/zero "$work/zero.obj"
  expect 1 "zero.obj: is not a regular file" --timeout 20 -- fvg-render --object "$work/zero.obj" --out "$work/out"
  copy_dataset "$work/ds"
  rm "$work/ds/dataset.json"; mkfifo "$work/ds/dataset.json"
  expect 1 "dataset.json: is not a regular file" --timeout 20 -- fvg-reconstruct --dataset "$work/ds" --out "$work/out"
}

# ---- Crashes ----
case_render_threads_100000() {
  expect 2 "threads is above the limit" --timeout 30 -- fvg-render --object sphere --threads 100000 --out "$work/out"
}

case_points_beyond_float_range() {
  write_points_ply "$work/far.ply" "0 0 0" "1 0 0" "0 1 0" "0 0 1e39" "1 1 1"
  expect 1 "far.ply: vertex 3 has a coordinate beyond" -- fvg-plan --surface "$work/far.ply" --out "$work/out"
}

case_ground_truth_mesh_1e300() {
  copy_dataset "$work/ds"
  printf 'OFF\n4 4 0\n0 0 0\n1e300 0 0\n0 1e300 0\n0 0 1e300\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n' >"$work/ds/far.off"
  edit_json "$work/ds" 's#"object.ply"#"far.off"#'
  expect 1 "far.off: mesh has a vertex coordinate beyond" -- fvg-eval --dataset "$work/ds" --methods sphere --ns 96 --out "$work/out"
}

# ---- Silent wrong results ----
case_colmap_images_without_points2d() {
  mkdir -p "$work/model/images"
  cp "$base/sphere/images/view_000.png" "$work/model/images/a.png"
  cp "$base/sphere/images/view_001.png" "$work/model/images/b.png"
  echo "1 PINHOLE 160 120 200 200 80 60" >"$work/model/cameras.txt"
  printf '1 1 0 0 0 0 0 0.5 1 a.png\n2 1 0 0 0 0 0 0.6 1 b.png\n' >"$work/model/images.txt"
  expect 1 "images.txt:2: expected the POINTS2D line of the image on line 1" -- \
    fvg-import --format colmap --input "$work/model" --out "$work/out"
  printf '1 1 0 0 0 0 0 0.5 1 a.png\n\n2 1 0 0 0 0 0 0.6 1 b.png\n\n' >"$work/model/images.txt"
  expect 0 "" -- fvg-import --format colmap --input "$work/model" --out "$work/out"
  [ "$(grep -c '"name"' "$work/out/dataset.json")" -eq 2 ] || fail "expected two views"
}

case_plan_degenerate_surface() {
  write_points_ply "$work/three.ply" "0 0 0" "0.1 0 0" "0 0.1 0"
  expect 1 "three.ply: 3 points" -- fvg-plan --surface "$work/three.ply" --out "$work/out"
  write_points_ply "$work/line.ply" "0 0 0" "0.01 0 0" "0.02 0 0" "0.03 0 0" "0.04 0 0" "0.05 0 0"
  expect 1 "line.ply: the points are collinear" -- fvg-plan --surface "$work/line.ply" --out "$work/out"
  write_points_ply "$work/plane.ply" "0 0 0" "0.1 0 0" "0 0.1 0" "0.1 0.1 0" "0.05 0.02 0"
  expect 1 "plane.ply: the points are coplanar" -- fvg-plan --surface "$work/plane.ply" --out "$work/out"
  [ ! -e "$work/out" ] || fail "an output folder was made"
}

case_sphere_radius_negative() {
  expect 2 "--sphere-radius" -- fvg-plan --surface "$base/recon/surface.ply" --sphere-radius -1 --out "$work/out"
}

# ---- Contract nits ----
case_errors_name_the_file() {
  copy_dataset "$work/ds"
  edit_json "$work/ds" '0,/"cx": [0-9.e+]*/s//"cx": 1e999/'
  expect 1 "ds/dataset.json: invalid JSON: [json.exception.out_of_range.406] number overflow parsing '1e999'" -- \
    fvg-reconstruct --dataset "$work/ds" --out "$work/out"
  # A PNG whose header claims 16384 x 16384 pixels in 69 bytes: refused before OpenCV allocates.
  copy_dataset "$work/ds2"
  printf '\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR\x00\x00\x40\x00\x00\x00\x40\x00\x08\x02\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00' \
    >"$work/ds2/masks/view_004.png"
  expect 1 "view_004.png: image header says 16384x16384, more than a file of" -- \
    fvg-reconstruct --dataset "$work/ds2" --out "$work/out"
}

case_bad_option_values_exit_2() {
  expect 2 "--boundary: fuzzy not in {subpixel,pixel}" -- fvg-reconstruct --dataset "$base/sphere" --boundary fuzzy --out "$work/out"
  expect 2 "--threshold: sometimes not in {auto,fixed,otsu,colour-key}" -- fvg-silhouettes --dataset "$base/sphere" --threshold sometimes --out "$work/out"
  expect 2 "camera (--width, --height" -- fvg-render --object sphere --width 100000 --height 100000 --out "$work/out"
  expect 2 "objective" -- fvg-plan --surface "$base/recon/surface.ply" --objective best --out "$work/out"
  expect 2 "unknown method 'magic'" -- fvg-eval --dataset "$base/sphere" --methods magic --out "$work/out"
  [ ! -e "$work/out" ] || fail "an output folder was made"
}

case_run_late_failure_and_stale_report() {
  # A complete run with figures, then a run into the same --out killed late: the old run stays whole.
  expect 0 "" --timeout 300 -- fvg-run --object sphere --width 160 --height 120 --fx 200 --ns 600 --out "$work/run"
  [ -f "$work/run/figures/grasp.png" ] && [ -f "$work/run/report.html" ] || fail "the first run wrote no figures/report"
  local before; before="$(tree_sum "$work/run")"
  timeout -s KILL 2 "$bin/fvg-run" --quiet --object sphere --width 1600 --height 1200 --fx 2000 --ns 20000 \
    --out "$work/run" >/dev/null 2>&1
  [ "$(tree_sum "$work/run")" = "$before" ] || fail "the killed run changed the earlier run's folder"
  # A second complete run without figures: no figure of the first run stays beside its grasp.
  expect 0 "" --timeout 300 -- fvg-run --object cube --width 160 --height 120 --fx 200 --ns 600 --no-figures --out "$work/run"
  [ ! -e "$work/run/figures/grasp.png" ] || fail "the earlier run's figures are still there"
  grep -q '"cube"' "$work/run/summary.json" || fail "summary.json is not the new run's"
}

case_run_silhouettes_folder_moves() {
  expect 0 "" --timeout 300 -- fvg-run --dataset "$base/sphere" --ns 600 --no-figures --out "$work/run"
  grep -q '\.\./' "$work/run/silhouettes/dataset.json" && fail "silhouettes/dataset.json points outside itself"
  mv "$work/run" "$work/moved"
  expect 0 "" -- fvg-reconstruct --dataset "$work/moved/silhouettes" --ns 96 --out "$work/recon"
}

case_unicode_paths() {
  copy_dataset "$work/données ✓"
  expect 0 "" -- fvg-silhouettes --dataset "$work/données ✓" --out "$work/sortie é"
  expect 0 "" -- fvg-reconstruct --dataset "$work/sortie é" --ns 96 --out "$work/recon ✓"
}

if [ "$name" = setup ]; then setup; exit $?; fi
declare -F "case_$name" >/dev/null || fail "no such case"
[ -d "$base/sphere" ] || fail "base inputs missing in $base (run the setup case first)"
work="$(mktemp -d "${TMPDIR:-/tmp}/fvg-bad-input.XXXXXX")"
trap 'rm -rf "$work"' EXIT
"case_$name"
echo "PASS $name"
