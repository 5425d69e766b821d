#pragma once
/// \file Assembling 3-vectors from the per-component scalar arrays that Exodus II and CGNS files
/// store (they have no vector type): the one naming rule both readers use.
///
/// The rule: a scalar named `B` + x-suffix is joined with `B` + y-suffix and `B` + z-suffix, in
/// that component order, into a 3-component array named `B`, for the suffix families, tried in
/// this order:
///   `_x _y _z`  (MOOSE: vel_x, vel_y, vel_z -> vel)
///   `_X _Y _Z`  (vel_X -> vel)
///   `x y z`     (Ux, Uy, Uz -> U)
///   `X Y Z`     (CGNS SIDS and VTK's writers: VelocityX, VelocityY, VelocityZ -> Velocity)
/// The base `B` must not be empty and all three components must be present with the same
/// family (a lone `vel_x`, or `vel_x` with `velY`, stays scalar). A name takes part in at most
/// one vector (the first family that completes a triple wins: `vel_x` is `_x`, never base
/// `vel_` with `x`). A vector is placed where its x component was, the components are removed,
/// and its source type is the x component's. A vector whose base name is also a scalar's name
/// in the file keeps the components as they are (nothing is overwritten).

#include <vector>

#include "vrf/mesh/data_array.h"

namespace vrf::io {

/// Replaces, in `arrays` (all one-component, in file order), every complete component triple by
/// its 3-vector; arrays that are not components of a triple stay where they are.
std::vector<mesh::DataArray> assembleComponentVectors(std::vector<mesh::DataArray> arrays);

}  // namespace vrf::io
