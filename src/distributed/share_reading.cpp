#include "vrf/distributed/share_reading.h"

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/io/pvtu_reader.h"
#include "vrf/mesh/node_merge.h"
#include "vrf/mesh/submesh.h"

namespace vrf::distributed {
namespace {

namespace fs = std::filesystem;

std::uint64_t rangeBegin(std::uint64_t count, int rank, int size) {
  return count * static_cast<std::uint64_t>(rank) / static_cast<std::uint64_t>(size);
}

Share readPieces(const fs::path& path, mesh::ValidationPolicy validation, int rank, int size) {
  Share share;
  share.source = path.string();
  const std::vector<fs::path> pieces = io::parsePvtuPieceList(readWholeFile(path), path);
  std::vector<mesh::HexMesh> mine;
  bool allIds = true;
  for (std::size_t i = static_cast<std::size_t>(rank); i < pieces.size(); i += static_cast<std::size_t>(size)) {
    if (!fs::exists(pieces[i]))
      throwInputError(path.string(), "piece " + std::to_string(i), "cannot open '" + pieces[i].string() + "'");
    io::LoadedMesh loaded = io::readMesh(pieces[i], {validation});
    for (std::string& w : loaded.warnings) share.warnings.push_back(std::move(w));
    allIds = allIds && !loaded.mesh.globalNodeIds.empty();
    mine.push_back(std::move(loaded.mesh));
  }
  share.hasIds = allIds;
  if (!mine.empty()) share.mesh = mesh::mergeSharedNodes(std::move(mine), path.string());
  if (!share.hasIds) share.mesh.globalNodeIds.clear();
  return share;
}

}  // namespace

std::pair<std::uint64_t, std::uint64_t> shareRange(std::uint64_t count, int rank, int size) {
  return {rangeBegin(count, rank, size), rangeBegin(count, rank + 1, size)};
}

Share readShare(const ShareSource& input, int rank, int size) {
  if (input.generator) {
    Share share;
    const gen::Dataset dataset(*input.generator);
    const auto [first, last] = shareRange(dataset.shape().cellCount(), rank, size);
    share.mesh = dataset.toMeshPart(first, last);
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
  share.mesh = mesh::extractCells(loaded.mesh, static_cast<std::size_t>(first), static_cast<std::size_t>(last));
  share.hasIds = true;
  return share;
}

}  // namespace vrf::distributed
