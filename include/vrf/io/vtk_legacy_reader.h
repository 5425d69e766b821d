#pragma once
/// \file VTK legacy ".vtk" UNSTRUCTURED_GRID reader: ASCII and BINARY (big-endian), the classic
/// CELLS layout and the 5.1 OFFSETS/CONNECTIVITY layout, POINT_DATA and CELL_DATA with SCALARS
/// (+ LOOKUP_TABLE), VECTORS, NORMALS, TENSORS, TENSORS6 and FIELD arrays, float or double or
/// integer element types.

#include <string>
#include <string_view>

#include "vrf/mesh/hex_mesh.h"

namespace vrf::io {

/// Parses the bytes of a legacy file. `source` names it in errors. Never allocates more than the
/// input can justify (declared counts are checked against the bytes left).
/// `isBinary`, when given, receives whether the file was BINARY.
mesh::HexMesh parseVtkLegacy(std::string_view bytes, const std::string& source, bool* isBinary = nullptr);

}  // namespace vrf::io
