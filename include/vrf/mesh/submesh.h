#pragma once
/// \file A contiguous range of a mesh's cells as a mesh of its own: the share of a rank, or a
/// piece of a partitioned file. The piece carries only the nodes its cells use, so nodes on the
/// faces it shares with other pieces repeat there, as solvers' partitioned output does.

#include <cstddef>

#include "vrf/mesh/hex_mesh.h"

namespace vrf::mesh {

/// Cells [begin, end) of `whole` and the nodes they use, in order of first use, with all point
/// arrays; globalNodeIds holds each node's index in `whole` (or whole.globalNodeIds when it has
/// them). Cell arrays are copied for the range.
HexMesh extractCells(const HexMesh& whole, std::size_t begin, std::size_t end);

}  // namespace vrf::mesh
