#include "vrf/distributed/share_reading.h"

#include <algorithm>

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/io/pvtu_reader.h"
#include "vrf/mesh/submesh.h"

namespace vrf::distributed {
namespace {

namespace fs = std::filesystem;

std::uint64_t rangeBegin(std::uint64_t count, int rank, int size) {
  return count * static_cast<std::uint64_t>(rank) / static_cast<std::uint64_t>(size);
}

/// InputError unless `other` has the arrays of `first` (names and components), and no others.
void checkSameArrays(const mesh::FieldSet& first, std::size_t firstIndex, const mesh::FieldSet& other,
                     std::size_t index, const char* kind, const std::string& source) {
  bool same = first.size() == other.size();
  for (const mesh::DataArray& a : first.arrays()) {
    const mesh::DataArray* match = other.find(a.name);
    same = same && match != nullptr && match->components == a.components;
  }
  if (same) return;
  const auto describe = [](const mesh::FieldSet& set) {
    std::string s;
    for (const mesh::DataArray& a : set.arrays()) s += (s.empty() ? "" : ", ") + a.name + "(" + std::to_string(a.components) + ")";
    return s.empty() ? std::string("none") : s;
  };
  throwInputError(source, "piece " + std::to_string(index),
                  std::string(kind) + " arrays " + describe(other) + " differ from piece " + std::to_string(firstIndex) +
                      "'s " + describe(first));
}

Share readPieces(const fs::path& path, mesh::ValidationPolicy validation, int rank, int size) {
  Share share;
  share.source = path.string();
  const std::vector<fs::path> pieces = io::parsePvtuPieceList(readWholeFile(path), path);
  std::vector<mesh::HexMesh>& mine = share.pieces;
  bool allIds = true;
  for (std::size_t i = static_cast<std::size_t>(rank); i < pieces.size(); i += static_cast<std::size_t>(size)) {
    if (!fs::exists(pieces[i]))
      throwInputError(path.string(), "piece " + std::to_string(i), "cannot open '" + pieces[i].string() + "'");
    io::LoadedMesh loaded = io::readMesh(pieces[i], {validation});
    for (std::string& w : loaded.warnings) share.warnings.push_back(std::move(w));
    // A piece without nodes has nothing to match, so it does not veto merging by ids.
    allIds = allIds && (loaded.mesh.globalNodeIds.size() == loaded.mesh.nodeCount());
    if (!mine.empty()) {
      const std::size_t first = static_cast<std::size_t>(rank);
      checkSameArrays(mine.front().pointData, first, loaded.mesh.pointData, i, "point", share.source);
      checkSameArrays(mine.front().cellData, first, loaded.mesh.cellData, i, "cell", share.source);
    }
    mine.push_back(std::move(loaded.mesh));
  }
  share.hasIds = allIds && std::any_of(mine.begin(), mine.end(), [](const mesh::HexMesh& m) { return !m.globalNodeIds.empty(); });
  if (!share.hasIds)
    for (mesh::HexMesh& m : mine) m.globalNodeIds.clear();
  return share;
}

}  // namespace

std::size_t Share::cellCount() const {
  std::size_t cells = 0;
  for (const mesh::HexMesh& piece : pieces) cells += piece.cellCount();
  return cells;
}

std::pair<std::uint64_t, std::uint64_t> shareRange(std::uint64_t count, int rank, int size) {
  return {rangeBegin(count, rank, size), rangeBegin(count, rank + 1, size)};
}

Share readShare(const ShareSource& input, int rank, int size) {
  if (input.generator) {
    Share share;
    const gen::Dataset dataset(*input.generator);
    const auto [first, last] = shareRange(dataset.shape().cellCount(), rank, size);
    share.pieces.push_back(dataset.toMeshPart(first, last));
    share.hasIds = true;
    share.source = "generator " + input.generator->flow;
    return share;
  }
  if (io::isPartitionedMeshPath(input.file)) return readPieces(input.file, input.validation, rank, size);
  Share share;
  share.source = input.file.string();
  io::LoadedMesh loaded = io::readMesh(input.file, {input.validation, io::defaultReadLimits(), input.timeStep});
  // Every rank read the same file: one of them reports its warnings.
  if (rank == 0) share.warnings = std::move(loaded.warnings);
  const auto [first, last] = shareRange(loaded.mesh.cellCount(), rank, size);
  loaded.mesh.globalNodeIds.clear();  // the file's own node order identifies its nodes
  share.pieces.push_back(
      mesh::extractCells(loaded.mesh, static_cast<std::size_t>(first), static_cast<std::size_t>(last)));
  share.hasIds = true;
  return share;
}

}  // namespace vrf::distributed
