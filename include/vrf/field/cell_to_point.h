#pragma once
/// \file Cell data to point data, the way ParaView's "Cell Data to Point Data" filter
/// (vtkCellDataToPointData) does it: the value at a node is the plain average of the values of
/// the cells that use the node, every cell weighted equally (not by volume or distance), a cell
/// that lists the node twice (a degenerate hex) counted once. A node that no cell uses gets 0.
///
/// Finite-volume solvers write the velocity per cell; vrf samples nodal fields, so such a field
/// is converted once after loading. The sum runs in double, in ascending cell order, so the
/// result does not depend on the thread count. In a distributed run each rank converts its own
/// part: a node whose cells are all present (every node of a core cell, docs/distributed.md)
/// gets the one-process value.

#include <optional>
#include <string>
#include <string_view>

#include "vrf/mesh/data_array.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::field {

/// The point-data version of cell array `cellArray` (one tuple per cell of `mesh`): same name,
/// components and source type, one tuple per node. InternalError if the tuple count is wrong.
mesh::DataArray cellToPoint(const mesh::HexMesh& mesh, const mesh::DataArray& cellArray);

/// When `mesh` has a cell array `name` and no point array of that name, adds its conversion to
/// mesh.pointData under the same name and returns the note to print (it says what was converted
/// and how); otherwise changes nothing and returns nullopt. `source` begins the note.
std::optional<std::string> addPointDataFromCells(mesh::HexMesh& mesh, std::string_view name,
                                                 const std::string& source);

}  // namespace vrf::field
