#!/usr/bin/env bash
# Installs the Debian 12 packages fvg needs, only those that are missing (quiet when all are there).
# --fuzz: also what scripts/fuzz.sh needs (clang-14 and its libFuzzer runtime).
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config ccache
  libcgal-dev libpcl-dev libopencv-dev libceres-dev libeigen3-dev libboost-dev
  nlohmann-json3-dev libcli11-dev libtbb-dev libgtest-dev libgmock-dev libbenchmark-dev
  libqhull-dev libzip-dev libjs-three chromium
  pybind11-dev python3-dev python3-numpy python3-pytest snakemake
)
# scripts/fuzz.sh: libFuzzer comes with clang.
if [ "${1:-}" = "--fuzz" ]; then packages+=(clang-14 libclang-rt-14-dev); fi
missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "[install-deps] installing ${#missing[@]} missing packages: ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "[install-deps] error: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "[install-deps] done" >&2
