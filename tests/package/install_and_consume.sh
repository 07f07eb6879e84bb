#!/usr/bin/env bash
# install_and_consume.sh BUILD_DIR CONSUMER_SOURCE WORK_DIR VERSION [PYTHON]
# Installs BUILD_DIR into WORK_DIR/prefix, builds and runs the consumer project against it, and
# checks the installed apps' --version and the installed Python module.
set -euo pipefail
build=$1 consumer=$2 work=$3 version=$4 python=${5:-}
rm -rf "$work"
mkdir -p "$work"
prefix="$work/prefix"
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
echo "[package] installed into $prefix: $(find "$prefix" -type f | wc -l) files" >&2
for f in lib/cmake/fvg/fvgConfig.cmake lib/cmake/fvg/fvgConfigVersion.cmake include/fvg/recon/sphere_compression.h \
         share/fvg/hands/trifinger.json bin/fvg-reconstruct; do
  [[ -e "$prefix/$f" ]] || { echo "[package] error: $prefix/$f was not installed" >&2; exit 1; }
done
launcher=()
if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# A sanitized build installs instrumented libraries: the consumer needs the same sanitizers.
sanitize=()
if [[ -n "${FVG_CONSUMER_SANITIZE:-}" ]]; then
  sanitize=(-DCMAKE_CXX_FLAGS="$FVG_CONSUMER_SANITIZE" -DCMAKE_EXE_LINKER_FLAGS="$FVG_CONSUMER_SANITIZE")
fi
cmake -S "$consumer" -B "$work/build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" \
      -DFVG_EXPECTED_VERSION="$version" "${launcher[@]}" ${sanitize[@]+"${sanitize[@]}"} > "$work/configure.log" 2>&1 \
  || { cat "$work/configure.log" >&2; exit 1; }
cmake --build "$work/build" -j"${FVG_JOBS:-2}" > "$work/build.log" 2>&1 || { cat "$work/build.log" >&2; exit 1; }
"$work/build/sphere_consumer"
"$work/build/all_components"
line=$("$prefix/bin/fvg-reconstruct" --version)
[[ "$line" == "fvg-reconstruct $version (git "* ]] || { echo "[package] error: installed fvg-reconstruct --version printed '$line'" >&2; exit 1; }
if [[ -n "$python" ]]; then
  site=$(find "$prefix" -name "_fvg*.so" -printf '%h\n' | head -1)
  [[ -n "$site" ]] || { echo "[package] error: the Python module was not installed" >&2; exit 1; }
  env ${FVG_PYTHON_PRELOAD:+LD_PRELOAD="$FVG_PYTHON_PRELOAD"} ASAN_OPTIONS="${ASAN_OPTIONS:-}${FVG_PYTHON_PRELOAD:+:detect_leaks=0}" \
    PYTHONPATH="$(dirname "$site")" "$python" -c "
import fvg, sys
assert fvg.__version__ == '$version', fvg.__version__
assert fvg.__file__.startswith('$prefix'), fvg.__file__
print('[package] python: fvg', fvg.version_string, 'from', fvg.__file__, file=sys.stderr)"
fi
echo "[package] ok" >&2
