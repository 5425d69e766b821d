#pragma once
// Small meshes built in code for the field and orientation tests, where the expected values come
// from a known map of the parametric box rather than from a file.
#include <cstdint>
#include <functional>

#include "vrf/core/types.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::test {

/// Maps parametric coordinates (s, t, w) in [0,1]^3 to a world position.
using ParametricMap = std::function<Vec3d(double, double, double)>;

/// A structured nx x ny x nz hex mesh of the parametric box [0,1]^3 pushed through `map`: node
/// (i, j, k) has id (k (ny + 1) + j) (nx + 1) + i and sits at map(i/nx, j/ny, k/nz) (stored as
/// float); cells are in VTK hexahedron order, i fastest. No point or cell data.
mesh::HexMesh structuredMesh(int nx, int ny, int nz, const ParametricMap& map);

/// The ABC flow (`vrf generate abc`, default parameters) on a resolution^3 box with the given
/// jitter, scaled from its 2π box to [-1, 1]^3 (the gradient scales with it): the flake-image
/// scene of volume_renderer_test and step_independence_test.
mesh::HexMesh abcBox(int resolution = 10, double jitter = 0.1);

/// A box [-1,1]^3 of n^3 cells whose nodes are jittered by `jitter` of the spacing (curved,
/// non-planar faces; `seed` picks the jitter) carrying the simple shear u = (y, 0, 0): `vrf
/// generate linear` with J0 = (0,1,0, 0,0,0, 0,0,0).
mesh::HexMesh jitteredShearBox(int n, double jitter, std::uint64_t seed);

}  // namespace vrf::test
