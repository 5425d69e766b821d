#!/usr/bin/env bash
# Renders one scalar-mode scene with vrf and with ParaView (unstructured-grid volume rendering,
# headless under Xvfb) and compares the two images with `vrf compare`.
#
# Usage: tools/compare-paraview.sh [OUTDIR]      (default out/paraview-compare)
#   VRF=path/to/vrf      the vrf executable (default build/release/vrf; build it with tools/setup.sh)
#   MAPPER=...           ParaView mapper: projected-tetra (default), bunyk, z-sweep, resample
#   MIN_PSNR, MIN_SSIM   thresholds passed to vrf compare (default 35 dB, 0.99): exit 3 below them
#
# Installs ParaView, its Python module and Xvfb with apt-get when missing. They are deliberately not
# in tools/setup.sh: CI and the main build never pull ParaView.
#
# The scene is scenes/paraview-compare.json: Hill's spherical vortex on a 12 x 12 x 8 cubed-sphere
# ball (8,640 curvilinear hexahedra), velocity magnitude through explicit colour and opacity maps
# and unit distance, explicit perspective camera, 400 x 400. ParaView's framebuffer holds linear
# (not sRGB-encoded) colour, so tools/paraview_render.py also writes its screenshot as a float TIFF
# and that, not the PNG, is compared with vrf's linear EXR (see README.md, "Comparing with
# ParaView and VisIt").
set -euo pipefail
cd "$(dirname "$0")/.."

out=${1:-out/paraview-compare}
vrf=${VRF:-build/release/vrf}
mapper=${MAPPER:-projected-tetra}
min_psnr=${MIN_PSNR:-35}
min_ssim=${MIN_SSIM:-0.99}
scene=scenes/paraview-compare.json

if [ ! -x "$vrf" ]; then
  echo "compare-paraview: $vrf is not built (run tools/setup.sh, or set VRF=path/to/vrf)" >&2
  exit 1
fi

packages=(paraview python3-paraview xvfb xauth)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "compare-paraview: installing ${missing[*]}" >&2
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

mkdir -p "$out"
out=$(cd "$out" && pwd)  # absolute: vrf resolves scene-relative paths against the scene's folder

echo "== vrf generate"
"$vrf" generate hill --resolution 12,12,8 -o "$out/hill.vtu"
echo "== vrf render"
"$vrf" render "$scene" --input "$out/hill.vtu" -o "$out/vrf.exr"
echo "== ParaView ($mapper)"
# On a loaded machine pvpython sometimes connects before Xvfb is ready ("bad X server
# connection"): try up to three times.
for attempt in 1 2 3; do
  if xvfb-run -a pvpython tools/paraview_render.py "$scene" --input "$out/hill.vtu" --mapper "$mapper" --vrf "$vrf" \
       -o "$out/paraview.png" --linear-tiff "$out/paraview.tiff" --report "$out/paraview.json"; then
    break
  fi
  [ "$attempt" -eq 3 ] && { echo "compare-paraview: pvpython failed 3 times" >&2; exit 1; }
  echo "compare-paraview: pvpython failed (attempt $attempt), retrying" >&2
  sleep 2
done
echo "== vrf compare (display space: both sides sRGB-encoded from linear)"
status=0
"$vrf" compare "$out/vrf.exr" "$out/paraview.tiff" --diff "$out/diff.png" \
  --threshold-psnr "$min_psnr" --min-ssim "$min_ssim" || status=$?
"$vrf" compare "$out/vrf.exr" "$out/paraview.tiff" --json >"$out/compare.json" || true
echo "== images: $out/vrf.png (sRGB preview), $out/paraview.png (ParaView's raw codes), $out/diff.png"
exit "$status"
