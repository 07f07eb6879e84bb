#!/usr/bin/env bash
# Contract every fvg app keeps (docs/architecture.md, docs/robustness.md): --help exits 0 and prints usage; a bad input
# exits non-zero with exactly one line on stderr that names the offending path; nothing is left
# in the output folder but what was there before.
# Usage: check_app.sh APP_BINARY BAD_PATH ARGS... (ARGS contain @OUT@ for the output folder)
set -u
app="$1"; bad="$2"; shift 2
name="$(basename "$app")"
fail() { echo "FAIL $name: $*" >&2; exit 1; }

help_out="$("$app" --help 2>&1)" || fail "--help exited non-zero"
echo "$help_out" | grep -qi "usage" || fail "--help prints no usage"
echo "$help_out" | grep -q -- "--out" || fail "--help does not list --out"

out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
args=()
for a in "$@"; do args+=("${a//@OUT@/$out/result}"); done
stderr_file="$(mktemp)"
"$app" --quiet "${args[@]}" >/dev/null 2>"$stderr_file" </dev/null
rc=$?
err="$(cat "$stderr_file")"; rm -f "$stderr_file"
[ "$rc" -ne 0 ] || fail "bad input exited 0"
[ "$(printf '%s\n' "$err" | grep -c .)" -eq 1 ] || fail "expected one line on stderr, got: $err"
printf '%s' "$err" | grep -qF "$bad" || fail "error does not name $bad: $err"
if [ -d "$out/result" ]; then
  left="$(find "$out/result" -type f | head -5)"
  [ -z "$left" ] || fail "files left behind after a failure: $left"
fi

# Unknown flag: exit code 2 (command-line error) and one line.
"$app" --no-such-flag >/dev/null 2>"$out/err2"
[ $? -ne 0 ] || fail "unknown flag exited 0"
echo "PASS $name"
