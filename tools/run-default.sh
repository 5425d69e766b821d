#!/usr/bin/env bash
# The main job: install what is missing, build (Release), render the built-in default scene
# (Taylor–Couette wavy vortex flow, tensor method) to out/default.exr and out/default.png,
# and describe the dataset it rendered.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh release
vrf=build/release/vrf
mkdir -p out
"$vrf" render scenes/default.json -o out/default.exr
"$vrf" generate wavy-vortex --resolution 16,192,64 -o out/default.vtu
"$vrf" info out/default.vtu
