#pragma once
/// \file Merging mesh pieces that repeat the nodes they share: the one rule used wherever pieces
/// come together (the pieces of a .pvtu, the cells ranks send each other in a distributed load).

#include <string>
#include <vector>

#include "vrf/mesh/hex_mesh.h"

namespace vrf::mesh {

/// Merges pieces (in order) into one mesh. Nodes of a piece that match a node of an earlier piece
/// are merged: by globalNodeIds when every piece with nodes has them (the merged mesh keeps them),
/// else by exact coordinates (-0 equal to +0). Nodes within one piece never merge (a piece may
/// hold coincident nodes on purpose, e.g. baffles). Output nodes are in order of first appearance
/// and carry the point values of that appearance; cells and cell arrays are concatenated. Point
/// and cell arrays must agree in name and component count across pieces, and the result must fit
/// the 32-bit limits, else InputError ("<source>: piece N: ..."). One piece is returned as is.
HexMesh mergeSharedNodes(std::vector<HexMesh> pieces, const std::string& source);

}  // namespace vrf::mesh
