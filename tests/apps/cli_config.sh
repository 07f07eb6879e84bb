#!/usr/bin/env bash
# One command-line language (docs/cli.md): a bad enumeration value exits 2 naming the allowed
# values; every run writes config.toml into --out, and the run repeated from it (--config) gives
# the same results as the original (the summaries agree but for times and the command line).
# Usage: cli_config.sh BIN_DIR
set -u
bin="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# A bad value of an enumeration: exit 2, one line, the allowed values named.
"$bin/fvg-reconstruct" --dataset "$work/none" --out "$work/r" --method voxl 2>"$work/err"
rc=$?
[ "$rc" -eq 2 ] || fail "fvg-reconstruct --method voxl exited $rc, not 2"
grep -q "sphere-paper" "$work/err" && grep -q "exact-hull" "$work/err" ||
  fail "fvg-reconstruct --method voxl does not name the allowed values: $(cat "$work/err")"

# Same summary, times and the command line aside.
same_summary() {
  python3 - "$1" "$2" <<'PY' || fail "$1 and $2 differ"
import json, sys
def strip(value):
    if isinstance(value, dict):
        return {k: strip(v) for k, v in value.items()
                if not (k.endswith("_ms") or "time_ms" in k or k in ("command_line", "finished_at", "dataset",
                        "rays_per_second", "stage_ms", "timing"))}
    if isinstance(value, list):
        return [strip(v) for v in value]
    return value
a, b = (strip(json.load(open(p))) for p in sys.argv[1:3])
if a != b:
    for key in sorted(set(a) | set(b)):
        if a.get(key) != b.get(key):
            print(f"{key}: {a.get(key)!r} vs {b.get(key)!r}", file=sys.stderr)
    sys.exit(1)
PY
}

# fvg-render with options off their defaults (--dilate-like "given or not" options: a default
# written as a setting would read back as given; config.toml writes defaults as comments), then again from its config.toml into another folder.
"$bin/fvg-render" --quiet --object cube --width 96 --height 72 --fx 110 --n1 4 --n2 4 --noise-sigma 2 --seed 7 \
  --center 0,0,0.04 --out "$work/a" || fail "fvg-render failed"
[ -f "$work/a/config.toml" ] || fail "fvg-render wrote no config.toml"
grep -q '^fx=110' "$work/a/config.toml" || fail "config.toml lacks fx=110: $(cat "$work/a/config.toml")"
"$bin/fvg-render" --config "$work/a/config.toml" --out "$work/b" || fail "fvg-render --config failed"
same_summary "$work/a/summary.json" "$work/b/summary.json"
cmp -s "$work/a/images/view_001.png" "$work/b/images/view_001.png" || fail "the repeated render's image differs"

# fvg-silhouettes: its defaults differ from a given --dilate 0 (the classic recipe form), so the
# defaults in config.toml must stay comments.
"$bin/fvg-silhouettes" --quiet --dataset "$work/a" --from-images --out "$work/sa" || fail "fvg-silhouettes failed"
grep -q '^# dilate=0' "$work/sa/config.toml" || fail "config.toml: the default --dilate is not a comment"
"$bin/fvg-silhouettes" --quiet --config "$work/sa/config.toml" --out "$work/sb" || fail "fvg-silhouettes --config failed"
same_summary "$work/sa/summary.json" "$work/sb/summary.json"
cmp -s "$work/sa/masks/view_001.png" "$work/sb/masks/view_001.png" || fail "the repeated silhouettes' mask differs"

# fvg-reconstruct likewise (the config names the dataset and every reconstruction option).
"$bin/fvg-reconstruct" --quiet --dataset "$work/a" --ns 600 --max-centers 2 --outside-image inside \
  --out "$work/ra" || fail "fvg-reconstruct failed"
"$bin/fvg-reconstruct" --config "$work/ra/config.toml" --out "$work/rb" || fail "fvg-reconstruct --config failed"
same_summary "$work/ra/summary.json" "$work/rb/summary.json"
cmp -s "$work/ra/surface.ply" "$work/rb/surface.ply" || fail "the repeated reconstruction's surface differs"
grep -q '^outside-image="inside"' "$work/ra/config.toml" || fail "config.toml lacks outside-image: $(cat "$work/ra/config.toml")"
# fvg-plan: flags that switch something off (--no-global-search) and a point (--center x,y,z).
"$bin/fvg-plan" --quiet --surface "$work/ra/surface.ply" --no-global-search --replay-steps 2 --center 0,0,0.03 \
  --out "$work/pa" || fail "fvg-plan failed"
grep -q '^no-global-search=true' "$work/pa/config.toml" || fail "config.toml lacks no-global-search=true"
"$bin/fvg-plan" --config "$work/pa/config.toml" --out "$work/pb" || fail "fvg-plan --config failed"
same_summary "$work/pa/summary.json" "$work/pb/summary.json"
same_summary "$work/pa/grasp.json" "$work/pb/grasp.json"
echo "ok"
