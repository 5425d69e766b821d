#!/usr/bin/env bash
# Regenerates the regression images tests/data/regression/<name>.exr by rendering
# tests/data/regression/<name>.json with vrf (64 x 64, no PNG), the same overrides
# tests/render/regression_image_test.cpp applies. Run it only after an intended change of the
# picture, look at the images, and commit them with the change. ctest never runs this: the test
# binary only reads the images.
#
# Usage: tools/update-regression-images.sh [path/to/vrf]   (default build/release/vrf)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
vrf="${1:-$root/build/release/vrf}"
[[ -x "$vrf" ]] || { echo "update-regression-images: $vrf is not an executable (build vrf first)" >&2; exit 1; }
dir="$root/tests/data/regression"
for scene in "$dir"/*.json; do
  name="$(basename "$scene" .json)"
  "$vrf" render "$scene" --quiet --set image.png=false --set image.width=64 --set image.height=64 \
    -o "$dir/$name.exr"
  echo "wrote $dir/$name.exr"
done
