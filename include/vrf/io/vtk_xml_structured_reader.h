#pragma once
/// \file VTK XML structured datasets: ".vts" StructuredGrid (explicit points), ".vtr"
/// RectilinearGrid (one coordinate array per axis), ".vti" ImageData (Origin, Spacing and the
/// optional Direction matrix), and their parallel forms ".pvts", ".pvtr", ".pvti", whose pieces
/// carry their Extent inside the WholeExtent. Each grid becomes hexahedra as
/// structured_grid.h describes: cells blanked or duplicated by vtkGhostType skipped, point and
/// cell data kept (vtkGhostType itself is not), nodes shared by pieces merged by their global
/// (i, j, k) index. Data arrays decode as in the .vtu reader (every encoding, compression and
/// byte order); a GlobalNodeIds array is dropped, since the grid indices identify the nodes.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "vrf/io/read_limits.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::io {

/// Parses the bytes of a .vts, .vtr or .vti file (the dataset type is read from its VTKFile
/// element); `source` names it in errors. Declared extents are checked (a grid with one node
/// along an axis is refused: it has no hexahedra; node counts within the 32-bit limits) and every
/// array is charged to the memory estimate before it is allocated, as parseVtu does.
mesh::HexMesh parseVtkXmlStructured(std::string_view bytes, const std::string& source,
                                    std::uint64_t memoryBudgetBytes = defaultReadLimits().memoryBudgetBytes);

/// True for ".vts", ".vtr", ".vti" (any case).
bool isXmlStructuredPath(const std::filesystem::path& path);
/// True for ".pvts", ".pvtr", ".pvti" (any case).
bool isParallelXmlStructuredPath(const std::filesystem::path& path);

/// The piece files a .pvts, .pvtr or .pvti names, resolved and checked as readParallelVtkXmlStructured
/// does (its WholeExtent too); `bytes` is the file's text, `path` its location.
std::vector<std::filesystem::path> parseParallelStructuredPieceList(
    std::string_view bytes, const std::filesystem::path& path,
    bool allowOutsidePieces = defaultReadLimits().allowOutsidePieces);

/// Reads a .pvts, .pvtr or .pvti: its WholeExtent, then each piece (paths checked as for .pvtu:
/// PiecePathList, `limits.allowOutsidePieces`), which must be of the matching serial type and lie
/// in the whole extent. The pieces share `limits.memoryBudgetBytes` with the assembled grid.
/// Errors name the parallel file, then the piece ("<pvts>: piece 1: <piece>: <place>: <what>").
mesh::HexMesh readParallelVtkXmlStructured(const std::filesystem::path& path,
                                           const ReadLimits& limits = defaultReadLimits());

}  // namespace vrf::io
