#!/usr/bin/env bash
# Installs exactly the Debian 12 packages vrf needs (idempotent), then configures and builds the
# given CMake preset (default: release). Usage: tools/setup.sh [preset ...]
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config clang libclang-rt-14-dev
  libembree-dev libtbb-dev libeigen3-dev libgsl-dev libopenexr-dev
  libopenmpi-dev openmpi-bin libpugixml-dev nlohmann-json3-dev libcli11-dev
  libpng-dev libtiff-dev zlib1g-dev libdeflate-dev libgtest-dev libgmock-dev libbenchmark-dev
  libexodusii-dev libnetcdf-dev libcgns-dev
  python3 python3-matplotlib ffmpeg
  pybind11-dev python3-dev python3-numpy python3-pytest
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

presets=("$@")
[ ${#presets[@]} -gt 0 ] || presets=(release)
jobs=$(nproc)
for preset in "${presets[@]}"; do
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
done
