#include "vrf/mesh/node_merge.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <unordered_map>
#include <utility>

#include "vrf/core/error.h"

namespace vrf::mesh {
namespace {

std::string pieceName(std::size_t index) { return "piece " + std::to_string(index); }

/// Pieces must carry the same arrays: a field present on only some nodes could not be rendered.
void checkSameArrays(const FieldSet& first, const FieldSet& other, const char* kind, std::size_t index,
                     const std::string& source) {
  for (const DataArray& array : first.arrays()) {
    const DataArray* match = other.find(array.name);
    if (!match)
      throwInputError(source, pieceName(index),
                      std::string("has no ") + kind + " array \"" + array.name + "\" (piece 0 has it)");
    if (match->components != array.components)
      throwInputError(source, pieceName(index),
                      std::string(kind) + " array \"" + array.name + "\" has " + std::to_string(match->components) +
                          " components, piece 0 has " + std::to_string(array.components));
  }
  for (const DataArray& array : other.arrays())
    if (!first.find(array.name))
      throwInputError(source, pieceName(index),
                      std::string("has ") + kind + " array \"" + array.name + "\" that piece 0 lacks");
}

/// The exact bit patterns of a node's coordinates, with -0 folded onto +0 (equal values).
struct CoordinateKey {
  std::uint32_t x, y, z;
  bool operator==(const CoordinateKey&) const = default;
};

struct CoordinateKeyHash {
  std::size_t operator()(const CoordinateKey& key) const {
    std::uint64_t h = key.x;
    h = h * 0x9E3779B97F4A7C15ull ^ key.y;
    h = h * 0x9E3779B97F4A7C15ull ^ key.z;
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

CoordinateKey coordinateKey(const Vec3f& p) {
  const auto bits = [](float v) { return std::bit_cast<std::uint32_t>(v == 0.0f ? 0.0f : v); };
  return {bits(p.x()), bits(p.y()), bits(p.z())};
}

/// Merges nodes whose key (from keyOf(piece, node)) matches one of an earlier piece. Each piece is
/// released once merged, so the peak memory is the pieces plus what is merged so far.
template <class Key, class Hash, class KeyOf>
HexMesh mergeBy(std::vector<HexMesh>& pieces, const std::string& source, bool keepIds, KeyOf keyOf) {
  HexMesh merged;
  std::size_t totalNodes = 0;
  std::size_t totalCells = 0;
  for (const HexMesh& piece : pieces) {
    totalNodes += piece.nodeCount();
    totalCells += piece.cellCount();
    merged.voxelsConverted += piece.voxelsConverted;
    merged.subdivided += piece.subdivided;
  }
  if (totalCells > kMaxCells)
    throwInputError(source, "",
                    std::to_string(totalCells) + " cells exceed the 32-bit limit of " + std::to_string(kMaxCells));
  const HexMesh& first = pieces.front();
  for (const DataArray& array : first.pointData.arrays())
    merged.pointData.add({array.name, array.components, {}, array.sourceType});
  for (const DataArray& array : first.cellData.arrays())
    merged.cellData.add({array.name, array.components, {}, array.sourceType});
  merged.skippedArrays = first.skippedArrays;  // the pieces of one file skip the same arrays
  merged.cells.reserve(totalCells);

  std::unordered_map<Key, NodeId, Hash> known;
  known.reserve(totalNodes);
  std::vector<std::pair<Key, NodeId>> added;
  std::vector<NodeId> remap;
  for (std::size_t p = 0; p < pieces.size(); ++p) {
    const HexMesh& piece = pieces[p];
    remap.assign(piece.nodeCount(), 0);
    added.clear();
    for (std::size_t node = 0; node < piece.nodeCount(); ++node) {
      const Key key = keyOf(piece, node);
      if (const auto found = known.find(key); found != known.end()) {
        remap[node] = found->second;
        continue;
      }
      if (merged.points.size() >= kMaxNodes)
        throwInputError(source, pieceName(p),
                        "merged mesh exceeds the 32-bit node limit of " + std::to_string(kMaxNodes));
      const auto id = static_cast<NodeId>(merged.points.size());
      remap[node] = id;
      added.emplace_back(key, id);
      merged.points.push_back(piece.points[node]);
      if (keepIds) merged.globalNodeIds.push_back(piece.globalNodeIds[node]);
      for (DataArray& out : merged.pointData.arrays()) {
        const DataArray& in = *piece.pointData.find(out.name);
        const auto c = static_cast<std::size_t>(in.components);
        out.values.insert(out.values.end(), in.values.begin() + static_cast<std::ptrdiff_t>(node * c),
                          in.values.begin() + static_cast<std::ptrdiff_t>((node + 1) * c));
      }
    }
    for (const auto& [key, id] : added) known.emplace(key, id);
    for (Hex cell : piece.cells) {
      for (NodeId& node : cell) node = remap[node];
      merged.cells.push_back(cell);
    }
    for (DataArray& out : merged.cellData.arrays()) {
      const DataArray& in = *piece.cellData.find(out.name);
      out.values.insert(out.values.end(), in.values.begin(), in.values.end());
    }
    pieces[p] = HexMesh{};
  }
  return merged;
}

}  // namespace

HexMesh mergeSharedNodes(std::vector<HexMesh> pieces, const std::string& source) {
  if (pieces.empty()) return {};
  if (pieces.size() == 1) return std::move(pieces.front());
  for (std::size_t i = 1; i < pieces.size(); ++i) {
    checkSameArrays(pieces.front().pointData, pieces[i].pointData, "point", i, source);
    checkSameArrays(pieces.front().cellData, pieces[i].cellData, "cell", i, source);
  }
  // A piece without nodes has nothing to match, so it does not veto merging by ids.
  const bool byIds = std::all_of(pieces.begin(), pieces.end(),
                                 [](const HexMesh& piece) {
                                   return piece.globalNodeIds.size() == piece.nodeCount() &&
                                          (!piece.globalNodeIds.empty() || piece.points.empty());
                                 }) &&
                     std::any_of(pieces.begin(), pieces.end(), [](const HexMesh& piece) { return !piece.globalNodeIds.empty(); });
  if (byIds)
    return mergeBy<std::int64_t, std::hash<std::int64_t>>(
        pieces, source, true, [](const HexMesh& piece, std::size_t node) { return piece.globalNodeIds[node]; });
  return mergeBy<CoordinateKey, CoordinateKeyHash>(
      pieces, source, false, [](const HexMesh& piece, std::size_t node) { return coordinateKey(piece.points[node]); });
}

}  // namespace vrf::mesh
