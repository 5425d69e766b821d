#pragma once
/// \file VTK legacy ".vtk" reader: UNSTRUCTURED_GRID, and the structured STRUCTURED_GRID,
/// RECTILINEAR_GRID and STRUCTURED_POINTS as hexahedra (legacy_structured.h, structured_grid.h:
/// vtkGhostType blanking, 2-D grids refused). ASCII and BINARY (big-endian), the classic
/// CELLS layout and the 5.1 OFFSETS/CONNECTIVITY layout, POINT_DATA and CELL_DATA with SCALARS
/// (+ LOOKUP_TABLE), VECTORS, NORMALS, TENSORS, TENSORS6 and FIELD arrays, float or double or
/// integer element types.
///
/// What the reader keeps: coordinates and hex/voxel cells (through mesh::MeshBuilder, which
/// checks node ids, reorders voxels and rejects other cell types with counts per type), and every
/// numeric point or cell array as a float DataArray with its on-disk sourceType. TENSORS6
/// (xx yy zz xy yz xz) is expanded to 9 row-major components. An integer point array named
/// "GlobalNodeIds" with one component goes to HexMesh::globalNodeIds as int64 instead.
/// What it parses and drops: dataset-level FIELD data (TIME, CYCLE, ...), string arrays,
/// LOOKUP_TABLE and COLOR_SCALARS sections, and the METADATA blocks (COMPONENT_NAMES, INFORMATION)
/// that VTK 8+ and ParaView 5.x write after arrays. Keywords are case-insensitive, as in VTK.
///
/// Errors are InputError "<source>: line N: <what>" (N counts every newline before the offending
/// token, as an editor shows it) or "<source>: byte N: <what>" inside binary data; MeshBuilder's
/// errors name the cell instead ("<source>: cell 12: ..."). NaN and infinity are values, not
/// errors: mesh validation reports them.

#include <string>
#include <string_view>

#include "vrf/io/read_limits.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::io {

class MappedFile;

/// Parses the bytes of a legacy file. `source` names it in errors. Never allocates more than the
/// input can justify (declared counts are checked against the bytes left before reserving: ASCII
/// needs at least 2 bytes per value, BINARY exactly the element size).
/// `isBinary`, when given, receives whether the file was BINARY. Every block is charged to a
/// memory estimate (the file's bytes, then each block's decoded values) before it is decoded:
/// InputError with the estimate once it passes `memoryBudgetBytes`. Two arrays of one name in
/// POINT_DATA (or in CELL_DATA) are an InputError naming both lines.
/// BINARY data decode in parallel, straight into the mesh's arrays; hexahedra in either regular
/// CELLS layout skip the general path's int64 copies. With `mapping` (the MappedFile `bytes` views)
/// the pages of each block are handed back once decoded, so a load holds the mesh plus a window.
mesh::HexMesh parseVtkLegacy(std::string_view bytes, const std::string& source, bool* isBinary = nullptr,
                             std::uint64_t memoryBudgetBytes = defaultReadLimits().memoryBudgetBytes,
                             const MappedFile* mapping = nullptr);

}  // namespace vrf::io
