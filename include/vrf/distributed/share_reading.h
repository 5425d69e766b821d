#pragma once
/// \file Which part of the input a rank reads in a distributed load, and reading it (local work,
/// no communication). Each rank gets a disjoint share of the cells:
/// - a generator creates only the cells of the rank's index range (shareRange);
/// - a .pvtu is read piece by piece, rank r reading pieces r, r + P, ... (memory per rank ~1/P);
///   the pieces stay apart (their shared nodes are merged once, where the cells arrive);
/// - a single .vtk/.vtu file is read whole by every rank (the formats have no random access to
///   cells), which then keeps its index range; the peak memory of that read is the whole mesh on
///   every rank.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "vrf/gen/generator.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/mesh/mesh_validation.h"

namespace vrf::distributed {

/// The input of a distributed load: a generator, or a mesh file.
struct ShareSource {
  std::optional<gen::GenerateOptions> generator;  ///< Set: generate the mesh.
  std::filesystem::path file;                     ///< Else: the .vtk/.vtu/.pvtu to read (resolved).
  mesh::ValidationPolicy validation = mesh::ValidationPolicy::Error;
  std::size_t timeStep = 0;  ///< The file's stored time step to read (io::ReadOptions::timeStep).
};

/// What one rank read or generated.
struct Share {
  /// The cells as read: one mesh per .pvtu piece file, else one mesh. The pieces have the same
  /// point and cell arrays (names and components), else readShare fails.
  std::vector<mesh::HexMesh> pieces;
  /// Every piece's globalNodeIds identifies nodes across pieces and ranks (generators and single
  /// files: the node's index in the whole mesh; a .pvtu: its GlobalNodeIds when every piece has
  /// them; without, the pieces' ids are cleared).
  bool hasIds = false;
  std::string source;                  ///< Names the input in messages.
  std::vector<std::string> warnings;   ///< Validation warnings (a single file: rank 0's only).

  std::size_t cellCount() const;
};

/// Rank `rank` of `size`'s contiguous range [first, second) of `count` items; the ranges of all
/// ranks partition [0, count) and differ in length by at most one.
std::pair<std::uint64_t, std::uint64_t> shareRange(std::uint64_t count, int rank, int size);

/// Reads or generates rank `rank` of `size`'s share of `input`. InputError for unreadable input.
Share readShare(const ShareSource& input, int rank, int size);

}  // namespace vrf::distributed
