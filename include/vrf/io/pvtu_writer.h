#pragma once
/// \file Writing a mesh as a partitioned ".pvtu" + one ".vtu" per piece, the layout parallel
/// solvers write: pieces are contiguous ranges of the cells and repeat the nodes on the faces
/// they share, with or without a "GlobalNodeIds" point array.

#include <filesystem>
#include <vector>

#include "vrf/io/vtu_writer.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::io {

struct PvtuWriteOptions {
  int pieces = 2;          ///< Number of pieces, 1 .. number of cells.
  bool globalIds = true;   ///< Write GlobalNodeIds (the node's index in the whole mesh) per piece.
  VtuWriteOptions vtu;     ///< Encoding of the piece files.
};

/// Writes pieces "<stem>_<i>.vtu" beside `path`, then the .pvtu naming them (each atomically).
/// Returns the piece paths. InputError on a bad piece count or an I/O failure.
std::vector<std::filesystem::path> writePvtu(const mesh::HexMesh& mesh, const std::filesystem::path& path,
                                             const PvtuWriteOptions& options = {});

}  // namespace vrf::io
