#pragma once
/// \file Writing a mesh as a partitioned ".pvtu" + one ".vtu" per piece, the layout parallel
/// solvers write: pieces are contiguous ranges of the cells and repeat the nodes on the faces
/// they share, with or without a "GlobalNodeIds" point array.

#include <filesystem>
#include <vector>

#include "vrf/io/vtu_writer.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf {
class OutputPlan;
}  // namespace vrf

namespace vrf::io {

struct PvtuWriteOptions {
  int pieces = 2;          ///< Number of pieces, 1 .. number of cells.
  bool globalIds = true;   ///< Write GlobalNodeIds (the node's index in the whole mesh) per piece.
  VtuWriteOptions vtu;     ///< Encoding of the piece files.
};

/// Writes pieces "<stem>_<i>.vtu" beside `path`, then the .pvtu naming them, all or nothing: every
/// file goes to a temporary first and they are renamed into place together, so a failure (a full
/// disk) leaves no piece behind and the previous files as they were. Returns the piece paths.
/// InputError on a bad piece count, a bad output path or an I/O failure.
std::vector<std::filesystem::path> writePvtu(const mesh::HexMesh& mesh, const std::filesystem::path& path,
                                             const PvtuWriteOptions& options = {});

/// The same, with the outputs added to `plan` (which knows the run's inputs: no piece may
/// overwrite one) and committed through it.
std::vector<std::filesystem::path> writePvtu(const mesh::HexMesh& mesh, const std::filesystem::path& path,
                                             const PvtuWriteOptions& options, OutputPlan& plan);

}  // namespace vrf::io
