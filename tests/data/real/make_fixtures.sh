#!/bin/bash
# Regenerates the fixtures written by real tools: tests/data/real/ (VTK's writers, through
# make_vtk_fixtures.py) and tests/data/openfoam/ (blockMesh, icoFoam, foamToVTK, foamToEnsight on
# a tiny case). Not run by the build or CI: the outputs are checked in, and README.md beside them
# names the tools and versions. Needs Debian 12's python3-vtk9 and openfoam packages.
#   tests/data/real/make_fixtures.sh            # both
#   tests/data/real/make_fixtures.sh vtk|openfoam
#   tests/data/real/make_fixtures.sh exodus-cgns   # needs paraview (pvpython) and cgns-convert
set -eu
here=$(cd "$(dirname "$0")" && pwd)
foam_out=$(cd "$here/../openfoam" 2>/dev/null && pwd || { mkdir -p "$here/../openfoam" && cd "$here/../openfoam" && pwd; })
what=${1:-all}

if [ "$what" = all ] || [ "$what" = vtk ]; then
  for f in "$here"/*.vtk "$here"/*.vtu "$here"/*.pvtu; do  # box_t0.vtu belongs to exodus-cgns
    [ "$(basename "$f")" = box_t0.vtu ] || rm -f "$f"
  done
  /usr/bin/python3 "$here/make_vtk_fixtures.py" "$here"
fi

if [ "$what" = all ] || [ "$what" = exodus-cgns ]; then
  rm -f "$here"/*.exo "$here"/*.cgns "$here"/box_t0.vtu
  /usr/bin/pvpython "$here/make_exodus_cgns_fixtures.py" "$here"
fi

[ "$what" = all ] || [ "$what" = openfoam ] || exit 0

# The applications need OpenFOAM's environment (they look up etc/controlDict through it). Its
# script reads unset variables and, on Debian, calls helpers the package does not ship: source it
# without -u and without its complaints.
set +u
for rc in /usr/share/openfoam/etc/bashrc /usr/lib/openfoam/openfoam*/etc/bashrc; do
  if [ -r "$rc" ]; then . "$rc" 2>/dev/null || true; break; fi
done
set -u
command -v blockMesh >/dev/null || { echo "make_fixtures.sh: blockMesh not found (apt-get install openfoam)" >&2; exit 1; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
case_dir=$work/cavity432       # the case name becomes the converters' file names
/usr/bin/python3 "$here/make_openfoam_case.py" "$case_dir"
cd "$case_dir"
blockMesh >log.blockMesh
icoFoam >log.icoFoam            # two steps: times 0.01 and 0.02 beside the hand-written 0
foamToVTK -legacy -time 0 -no-boundary -with-ids >log.foamToVTK.legacy  # legacy binary
mv VTK VTK-legacy-binary
foamToVTK -legacy -ascii -time 0 -no-boundary >log.foamToVTK.legacy-ascii
mv VTK VTK-legacy-ascii
foamToVTK -no-boundary -with-ids >log.foamToVTK  # default in v1912: XML, all times, a .series file
foamToEnsight >log.foamToEnsight

rm -rf "$foam_out/vtk-legacy-binary" "$foam_out/vtk-legacy-ascii" "$foam_out/vtk" "$foam_out/ensight"
cp -r VTK-legacy-binary "$foam_out/vtk-legacy-binary"
cp -r VTK-legacy-ascii "$foam_out/vtk-legacy-ascii"
cp -r VTK "$foam_out/vtk"
cp -r EnSight "$foam_out/ensight"
echo "OpenFOAM $(foamVersion 2>/dev/null || echo "${WM_PROJECT_VERSION:-?}") wrote $foam_out"
