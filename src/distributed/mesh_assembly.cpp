#include "vrf/distributed/mesh_assembly.h"

#include <bit>
#include <cstring>
#include <limits>
#include <utility>

#include "vrf/core/error.h"

namespace vrf::distributed {
namespace {

constexpr mesh::NodeId kNoNode = std::numeric_limits<mesh::NodeId>::max();

/// The value at element `i` of an unaligned array of T.
template <class T>
T loadAt(const std::byte* base, std::size_t i) {
  T value;
  std::memcpy(&value, base + i * sizeof(T), sizeof(T));
  return value;
}

/// Maps a well-mixed 64-bit hash onto [0, size).
std::size_t reduceHash(std::uint64_t hash, std::size_t size) { return static_cast<std::size_t>(hash % size); }

std::uint64_t mixBits(std::uint64_t x) {
  x ^= x >> 31;
  x *= 0x9E3779B97F4A7C15ull;
  return x ^ (x >> 29);
}

/// The exact bit patterns of a node's coordinates, with -0 folded onto +0 (equal values).
struct CoordinateKey {
  std::uint32_t x = 0, y = 0, z = 0;
  bool operator==(const CoordinateKey&) const = default;
};

CoordinateKey coordinateKey(const Vec3f& p) {
  const auto bits = [](float v) { return std::bit_cast<std::uint32_t>(v == 0.0f ? 0.0f : v); };
  return {bits(p.x()), bits(p.y()), bits(p.z())};
}

std::uint64_t hashOf(std::int64_t id) { return mixBits(static_cast<std::uint64_t>(id)); }
std::uint64_t hashOf(const CoordinateKey& k) {
  return mixBits((static_cast<std::uint64_t>(k.x) << 32 | k.y) ^ mixBits(k.z));
}

/// Open addressing with linear probing; a slot whose value is kNoNode is free. The capacity is
/// fixed (the caller knows how many keys can come), so there is no rehashing.
template <class Key>
class FlatNodeMap {
 public:
  explicit FlatNodeMap(std::size_t capacity) : keys_(capacity), values_(capacity, kNoNode) {}
  /// The value slot of `key`, claimed (value kNoNode) when the key is new.
  mesh::NodeId& slot(const Key& key) {
    std::size_t i = reduceHash(hashOf(key), keys_.size());
    while (values_[i] != kNoNode && !(keys_[i] == key)) i = i + 1 == keys_.size() ? 0 : i + 1;
    keys_[i] = key;
    return values_[i];
  }

 private:
  std::vector<Key> keys_;
  std::vector<mesh::NodeId> values_;
};

}  // namespace

std::int64_t PieceView::id(std::size_t node) const { return loadAt<std::int64_t>(ids, node); }

Vec3f PieceView::point(std::size_t node) const {
  return Vec3f(loadAt<float>(xyz, 3 * node), loadAt<float>(xyz, 3 * node + 1), loadAt<float>(xyz, 3 * node + 2));
}

/// Global id or coordinates -> merged node. A dense table over the id range when it costs less
/// than a hash table of 1.5 slots per node (a k-d block of a partitioned mesh spans a modest id
/// range), else a hash table.
class MeshAssembler::NodeIndex {
 public:
  NodeIndex(bool byId, std::size_t totalNodes, std::int64_t minId, std::int64_t maxId) : minId_(minId) {
    const std::size_t capacity = totalNodes + totalNodes / 2 + 16;
    if (byId) {
      const std::uint64_t hashBytes = capacity * (sizeof(std::int64_t) + sizeof(mesh::NodeId));
      // Unsigned arithmetic: any two int64 ids are at most 2^64 - 1 apart.
      const std::uint64_t span = static_cast<std::uint64_t>(maxId) - static_cast<std::uint64_t>(minId);
      if (maxId >= minId && span < hashBytes / sizeof(mesh::NodeId))
        dense_.assign(static_cast<std::size_t>(span) + 1, kNoNode);
      else
        ids_ = std::make_unique<FlatNodeMap<std::int64_t>>(capacity);
    } else {
      points_ = std::make_unique<FlatNodeMap<CoordinateKey>>(capacity);
    }
  }
  mesh::NodeId& slotOfId(std::int64_t id) {
    if (!dense_.empty()) {
      const std::uint64_t at = static_cast<std::uint64_t>(id) - static_cast<std::uint64_t>(minId_);
      if (id < minId_ || at >= dense_.size()) throw InternalError("mesh assembly: node id outside the declared range");
      return dense_[static_cast<std::size_t>(at)];
    }
    return ids_->slot(id);
  }
  mesh::NodeId& slotOfPoint(const Vec3f& p) { return points_->slot(coordinateKey(p)); }

 private:
  std::int64_t minId_;
  std::vector<mesh::NodeId> dense_;
  std::unique_ptr<FlatNodeMap<std::int64_t>> ids_;
  std::unique_ptr<FlatNodeMap<CoordinateKey>> points_;
};

MeshAssembler::MeshAssembler(std::vector<ArrayLayout> pointLayout, std::vector<ArrayLayout> cellLayout, bool byId,
                             std::size_t totalNodes, std::size_t totalCells, std::int64_t minId, std::int64_t maxId,
                             std::string source)
    : pointLayout_(std::move(pointLayout)),
      cellLayout_(std::move(cellLayout)),
      byId_(byId),
      source_(std::move(source)),
      index_(std::make_unique<NodeIndex>(byId, totalNodes, minId, maxId)) {
  if (totalCells > mesh::kMaxCells)
    throwInputError(source_, "", std::to_string(totalCells) + " cells exceed the 32-bit limit of " +
                                     std::to_string(mesh::kMaxCells));
  // Upper bounds: the pages of what shared nodes leave unused are never touched.
  mesh_.points.reserve(totalNodes);
  if (byId_) mesh_.globalNodeIds.reserve(totalNodes);
  mesh_.cells.reserve(totalCells);
  for (const ArrayLayout& a : pointLayout_) {
    mesh::DataArray array{a.name, a.components, {}, a.sourceType};
    array.values.reserve(totalNodes * static_cast<std::size_t>(a.components));
    mesh_.pointData.add(std::move(array));
  }
  for (const ArrayLayout& a : cellLayout_) {
    mesh::DataArray array{a.name, a.components, {}, a.sourceType};
    array.values.reserve(totalCells * static_cast<std::size_t>(a.components));
    mesh_.cellData.add(std::move(array));
  }
}

MeshAssembler::~MeshAssembler() = default;

void MeshAssembler::add(const PieceView& piece) {
  if (piece.pointValues.size() != pointLayout_.size() || piece.cellValues.size() != cellLayout_.size())
    throw InternalError("mesh assembly: piece arrays differ from the layout");
  if (piece.cells == 0 && piece.nodes == 0) return;
  empty_ = false;
  // Arrays by position, looked up once per piece rather than by name per node.
  std::vector<mesh::DataArray*> pointArrays, cellArrays;
  for (const ArrayLayout& a : pointLayout_) pointArrays.push_back(mesh_.pointData.find(a.name));
  for (const ArrayLayout& a : cellLayout_) cellArrays.push_back(mesh_.cellData.find(a.name));

  // A node found with an id from this piece is a second node of this piece with the same key:
  // nodes within one piece never merge, and the first one keeps the key.
  const auto pieceStart = static_cast<mesh::NodeId>(mesh_.points.size());
  remap_.resize(piece.nodes);
  for (std::size_t node = 0; node < piece.nodes; ++node) {
    const Vec3f p = piece.point(node);
    mesh::NodeId& known = byId_ ? index_->slotOfId(piece.id(node)) : index_->slotOfPoint(p);
    if (known != kNoNode && known < pieceStart) {
      remap_[node] = known;
      continue;
    }
    if (mesh_.points.size() >= mesh::kMaxNodes)
      throwInputError(source_, "", "merged mesh exceeds the 32-bit node limit of " + std::to_string(mesh::kMaxNodes));
    const auto id = static_cast<mesh::NodeId>(mesh_.points.size());
    if (known == kNoNode) known = id;
    remap_[node] = id;
    mesh_.points.push_back(p);
    if (byId_) mesh_.globalNodeIds.push_back(piece.id(node));
    for (std::size_t a = 0; a < pointArrays.size(); ++a) {
      const auto comps = static_cast<std::size_t>(pointArrays[a]->components);
      std::vector<float>& out = pointArrays[a]->values;
      for (std::size_t k = 0; k < comps; ++k) out.push_back(loadAt<float>(piece.pointValues[a], comps * node + k));
    }
  }
  for (std::size_t c = 0; c < piece.cells; ++c) {
    mesh::Hex cell;
    for (std::size_t k = 0; k < 8; ++k) {
      const auto n = loadAt<std::uint32_t>(piece.corners, 8 * c + k);
      if (n >= piece.nodes) throw InternalError("mesh assembly: a corner refers to node " + std::to_string(n) + " of " +
                                                std::to_string(piece.nodes));
      cell[k] = remap_[n];
    }
    mesh_.cells.push_back(cell);
  }
  for (std::size_t a = 0; a < cellArrays.size(); ++a) {
    const std::size_t count = piece.cells * static_cast<std::size_t>(cellArrays[a]->components);
    std::vector<float>& out = cellArrays[a]->values;
    const std::size_t at = out.size();
    out.resize(at + count);
    if (count > 0) std::memcpy(out.data() + at, piece.cellValues[a], count * sizeof(float));
  }
}

mesh::HexMesh MeshAssembler::finish() {
  index_.reset();
  std::vector<mesh::NodeId>().swap(remap_);
  if (empty_) return {};
  return std::exchange(mesh_, mesh::HexMesh{});
}

}  // namespace vrf::distributed
