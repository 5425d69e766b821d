#pragma once
/// \file Building a rank's mesh from the pieces of cells other ranks sent it, straight from the
/// message bytes: each piece's nodes are looked up by global id (or exact coordinates) and
/// appended when new, its corners renumbered, its values copied once. It applies
/// mesh::mergeSharedNodes' rule (nodes within one piece never merge, output nodes in order of
/// first appearance) without an intermediate HexMesh per piece and without a node-based hash map:
/// the node index is a flat table over the pieces' id range when that is smaller than a hash
/// table, else open addressing, so a 10^8-cell load spends neither a per-node allocation nor a
/// second copy of the cells.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "vrf/mesh/hex_mesh.h"

namespace vrf::distributed {

/// Name, components and stored type of an array that travels with the cells.
struct ArrayLayout {
  std::string name;
  int components = 1;
  ScalarType sourceType = ScalarType::Float32;
};

/// One piece of cells as it lies in a message (unaligned bytes): `nodes` nodes with their global
/// ids (int64), coordinates (3 floats) and point values (one block per point array, tuple-major),
/// then the cell values (one block per cell array) and 8 node indices (uint32, < nodes) per cell.
struct PieceView {
  std::size_t cells = 0, nodes = 0;
  const std::byte* ids = nullptr;
  const std::byte* xyz = nullptr;
  std::vector<const std::byte*> pointValues, cellValues;
  const std::byte* corners = nullptr;

  std::int64_t id(std::size_t node) const;
  Vec3f point(std::size_t node) const;
};

/// Collects pieces into one mesh. The totals are upper bounds that size the arrays up front.
class MeshAssembler {
 public:
  /// `byId`: merge by global id and keep the ids, else by exact coordinates (-0 equal to +0).
  /// [minId, maxId] bounds the pieces' ids (byId only); `source` names the input in errors.
  MeshAssembler(std::vector<ArrayLayout> pointLayout, std::vector<ArrayLayout> cellLayout, bool byId,
                std::size_t totalNodes, std::size_t totalCells, std::int64_t minId, std::int64_t maxId,
                std::string source);
  ~MeshAssembler();
  MeshAssembler(const MeshAssembler&) = delete;
  MeshAssembler& operator=(const MeshAssembler&) = delete;

  /// Appends a piece; InternalError for a corner index out of range, InputError past the 32-bit
  /// limits.
  void add(const PieceView& piece);
  /// The merged mesh (empty, without arrays, when no piece had cells or nodes). Frees the index.
  mesh::HexMesh finish();

 private:
  class NodeIndex;
  std::vector<ArrayLayout> pointLayout_, cellLayout_;
  bool byId_;
  std::string source_;
  std::unique_ptr<NodeIndex> index_;
  mesh::HexMesh mesh_;
  std::vector<mesh::NodeId> remap_;
  bool empty_ = true;
};

}  // namespace vrf::distributed
