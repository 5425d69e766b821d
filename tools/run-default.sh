#!/usr/bin/env bash
# The main job: set up, build (Release), generate the built-in default dataset and describe it.
# Output goes to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh release
mkdir -p out
vrf=build/release/vrf
"$vrf" generate wavy-vortex --resolution 16,192,64 --gradient -o out/default.vtu
"$vrf" info out/default.vtu
