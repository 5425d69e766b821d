#pragma once
/// \file VTK XML multiblock ".vtm" (vtkMultiBlockDataSet: nested `<Block>`s, `<Piece>`s and
/// `<DataSet file=>` leaves, paths relative to the .vtm), as foamToVTK and ParaView write it:
/// the volume blocks are read and merged into one mesh, the boundary patches skipped.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "vrf/io/read_limits.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::io {

/// One `<DataSet file=>` of a .vtm.
struct MultiBlockLeaf {
  std::filesystem::path file;  ///< Resolved against the .vtm's folder (listed_file.h).
  std::string name;            ///< The file name as written.
  std::string place;           ///< Its position: "Block 1 'boundary' > DataSet 0 'walls' (line 7)".
};

/// Deepest nesting of Block/Piece elements followed (foamToVTK writes 2, ParaView a few more).
inline constexpr int kMaxMultiBlockDepth = 32;

/// The leaves of .vtm text `bytes` in file order; `path` is its location. DataSets without a
/// file (empty blocks) are left out. InputError for malformed XML, a type other than
/// vtkMultiBlockDataSet, nesting past kMaxMultiBlockDepth, a file named twice, or, unless
/// `allowOutsideFiles` (`--allow-outside-pieces`), a file that is absolute or leaves the .vtm's
/// folder.
std::vector<MultiBlockLeaf> parseVtmBlockList(std::string_view bytes, const std::filesystem::path& path,
                                              bool allowOutsideFiles = defaultReadLimits().allowOutsidePieces);

/// Whether a leaf is a boundary patch that a volume render skips: polygonal data (".vtp": points,
/// lines and polygons only, never a 3-D cell).
bool isSurfaceBlock(const std::filesystem::path& file);

/// Reads the volume leaves (any mesh format but a .vtm) and merges them as the pieces of a
/// .pvtu (mesh/node_merge.h). Surface leaves are skipped, each with a line in `notes` (when not
/// null). Every error names the .vtm and the leaf ("x.vtm: DataSet 0 'internal' (line 4): file
/// 'a.vtu': not found"); a .vtm with no volume leaf is an error. The leaves share
/// `limits.memoryBudgetBytes`.
mesh::HexMesh readVtm(const std::filesystem::path& path, const ReadLimits& limits = defaultReadLimits(),
                      std::vector<std::string>* notes = nullptr);

}  // namespace vrf::io
