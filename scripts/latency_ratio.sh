#!/usr/bin/env bash
# Images in memory -> final grasp: this tree against a reference revision, back to back on the
# same inputs (tests/bench/pipeline/pipeline_bench, BM_ImagesToGrasp: the paper's 13 stations,
# 640 x 480, ns 6144, the two threads, threaded as fvg-run and lock-step; the YCB mug and mustard
# bottle when ../shared/datasets is there, the smooth prism). The lock-step rows' final grasps
# must be the same in both builds (the threaded ones depend on timing when there are several
# snapshots).
#
# The reference revision is exported (git archive) into a scratch folder outside the repository,
# given this tree's bench source (it uses only interfaces both have, so both builds run the same
# benchmark code), configured and built in its own build/ (the repository's layout, so that the
# shared ccache finds the files both revisions have; only pipeline_bench and its libraries). Then both benches run alternately, ROUNDS times each,
# and the script prints per object the median latency of each, the ratio, the stage breakdown,
# the final contacts of both, the machine load (uptime, before and after) and the CPU model and
# vector extensions.
#
# Usage: scripts/latency_ratio.sh
#   FVG_REF=REV         reference revision (default 955fd7d)
#   FVG_REF_DIR=DIR     its export and build (default ../scratch/latency-ref-REV next to the
#                       repository; never inside it)
#   FVG_BUILD_DIR=DIR   this tree's build (default build/; pipeline_bench is built there)
#   FVG_JOBS=N          build jobs (default 2)
#   ROUNDS=N            alternating runs of each bench (default 3)
#   REPS=N              repetitions per run and object (default 3; each the mean of the iterations
#                       Google Benchmark runs in its 0.5 s; the median over all is reported)
#   FILTER=REGEX        benchmarks (default ImagesToGrasp)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
ref="${FVG_REF:-955fd7d}"
ref_dir="${FVG_REF_DIR:-$(dirname "$root")/scratch/latency-ref-$ref}"
build="${FVG_BUILD_DIR:-$root/build}"
jobs="${FVG_JOBS:-2}"
rounds="${ROUNDS:-3}"
reps="${REPS:-3}"
filter="${FILTER:-ImagesToGrasp}"
case "$(realpath -m "$ref_dir")" in "$root"|"$root"/*) echo "latency_ratio: FVG_REF_DIR must be outside the repository" >&2; exit 2;; esac
git -C "$root" rev-parse --verify -q "$ref^{commit}" >/dev/null || { echo "latency_ratio: error: unknown revision '$ref'" >&2; exit 2; }
shared="$root/../shared/datasets"

# ---- The reference build (once per revision; the bench source refreshed every time) ----
if [[ ! -f "$ref_dir/src/CMakeLists.txt" ]]; then
  mkdir -p "$ref_dir/src"
  git -C "$root" archive "$ref" | tar -x -C "$ref_dir/src"
fi
cp "$root/tests/bench/pipeline/pipeline_bench.cpp" "$root/tests/bench/pipeline/CMakeLists.txt" "$ref_dir/src/tests/bench/pipeline/"
# (tests/bench lives under tests; only pipeline_bench is built)
cmake -S "$ref_dir/src" -B "$ref_dir/src/build" -DCMAKE_BUILD_TYPE=Release -DFVG_BUILD_TESTS=ON -DFVG_BUILD_BENCHMARKS=ON -DFVG_BUILD_PYTHON=ON \
      -DFVG_SHARED_DATASETS="$(realpath -m "$shared")" >"$ref_dir/configure.log" 2>&1 ||
  { tail -20 "$ref_dir/configure.log" >&2; echo "latency_ratio: error: configuring the reference failed" >&2; exit 1; }
echo "latency_ratio: building the reference ($ref) pipeline_bench in $ref_dir/src/build ..." >&2
cmake --build "$ref_dir/src/build" -j"$jobs" --target pipeline_bench >"$ref_dir/build.log" 2>&1 ||
  { tail -20 "$ref_dir/build.log" >&2; echo "latency_ratio: error: the reference build failed ($ref_dir/build.log)" >&2; exit 1; }
echo "latency_ratio: building this tree's pipeline_bench in $build ..." >&2
[[ -f "$build/CMakeCache.txt" ]] || cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j"$jobs" --target pipeline_bench >"$ref_dir/build-current.log" 2>&1 ||
  { tail -20 "$ref_dir/build-current.log" >&2; echo "latency_ratio: error: this tree's build failed" >&2; exit 1; }

# ---- Back to back ----
out="$ref_dir/runs"
rm -rf "$out" && mkdir -p "$out"
load_before="$(uptime)"
for ((r = 1; r <= rounds; ++r)); do
  for side in reference current; do
    if [[ $side == reference ]]; then bench="$ref_dir/src/build/bench/pipeline_bench"; else bench="$build/bench/pipeline_bench"; fi
    echo "latency_ratio: round $r/$rounds: $side" >&2
    FVG_SHARED_DATASETS="$(realpath -m "$shared")" "$bench" --benchmark_filter="$filter" \
      --benchmark_repetitions="$reps" --benchmark_format=json --benchmark_out_format=json \
      --benchmark_out="$out/$side-$r.json" >/dev/null 2>"$out/$side-$r.log" ||
      { cat "$out/$side-$r.log" >&2; echo "latency_ratio: error: $bench failed" >&2; exit 1; }
  done
done
load_after="$(uptime)"

python3 - "$out" "$ref" "$(git -C "$root" rev-parse --short HEAD)$(git -C "$root" diff --quiet HEAD -- || echo +changes)" <<'EOF'
import glob, json, statistics, sys
out, ref, cur = sys.argv[1:4]
runs = {}
for side in ("reference", "current"):
    for path in sorted(glob.glob(f"{out}/{side}-*.json")):
        for b in json.load(open(path))["benchmarks"]:
            if b.get("run_type", "iteration") != "iteration":
                continue
            runs.setdefault(b["name"], {}).setdefault(side, []).append(b)
stages = ["silhouettes_ms", "setup_ms", "reconstruction_ms", "planner_initialize_ms", "planner_final_update_ms",
          "to_grasp_ms", "latency_ms"]
print(f"reference {ref} against this tree {cur}; medians over every repetition of every round")
for name, sides in runs.items():
    if any(b.get("error_occurred") for side in sides.values() for b in side):
        msg = next(b.get("error_message", "") for side in sides.values() for b in side if b.get("error_occurred"))
        print(f"{name}: skipped: {msg}")
        continue
    med = {side: {k: statistics.median(b[k] for b in bs) for k in stages if k in bs[0]} for side, bs in sides.items()}
    r, c = med["reference"], med["current"]
    print(f"{name}: latency {r['latency_ms']:.1f} ms -> {c['latency_ms']:.1f} ms: {r['latency_ms'] / c['latency_ms']:.1f}x")
    for k in stages[:-1]:
        if k in r and k in c:
            print(f"    {k:26s} {r[k]:9.2f} -> {c[k]:8.2f} ms")
    grasp = lambda b: [int(b[k]) for k in ("contact0", "contact1", "contact2") if k in b] + \
        [round(b[k], 9) for k in ("cei_deg", "eegi_deg", "prism_cm2") if k in b]
    rg, cg = grasp(sides["reference"][-1]), grasp(sides["current"][-1])
    same = rg == cg
    note = "same" if same else ("differ" if "lockstep:1" in name else "differ (threaded: timing-dependent)")
    print(f"    final grasp (contacts, CEI, EEGI, prism cm2) {rg} -> {cg}: {note}; status "
          f"{sides['reference'][-1].get('label', '')} -> {sides['current'][-1].get('label', '')}")
EOF
echo "load before: $load_before"
echo "load after:  $load_after"
lscpu | sed -n 's/^Model name:[[:space:]]*/cpu: /p'
echo "vector extensions: $(grep -o -w -E 'sse4_2|avx|avx2|fma|avx512f|avx512bw|avx512vl' /proc/cpuinfo | sort -u | tr '\n' ' ')"
