// Assembling a mesh from cell pieces laid out as in a message: the pieces of a generated mesh cut
// into overlapping cell ranges must give back the whole mesh's cells (the same corners by global
// id, the same coordinates and velocities); merging rules are mesh::mergeSharedNodes' (an
// independent implementation over HexMesh pieces), whichever node index (dense table over the id
// range, hash table by id, hash table by coordinates) the assembler picks.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "vrf/core/error.h"
#include "vrf/distributed/mesh_assembly.h"
#include "vrf/gen/generator.h"
#include "vrf/mesh/node_merge.h"
#include "vrf/mesh/submesh.h"

namespace {

using namespace vrf;

/// A piece serialized in the PieceView layout, with the bytes it points into.
struct PackedPiece {
  std::vector<std::byte> bytes;
  distributed::PieceView view;
};

template <class T>
std::size_t append(std::vector<std::byte>& bytes, const T* values, std::size_t count) {
  const std::size_t at = bytes.size();
  bytes.resize(at + count * sizeof(T));
  if (count > 0) std::memcpy(bytes.data() + at, values, count * sizeof(T));
  return at;
}

PackedPiece pack(const mesh::HexMesh& piece, bool withIds, std::int64_t idScale = 1) {
  PackedPiece p;
  std::vector<std::int64_t> ids(piece.globalNodeIds);
  for (std::int64_t& id : ids) id *= idScale;
  // One odd byte first, so that no value is aligned: the view must not assume alignment.
  p.bytes.push_back(std::byte{0});
  const std::size_t idsAt = withIds ? append(p.bytes, ids.data(), ids.size()) : 0;
  const std::size_t xyzAt = append(p.bytes, piece.points.front().data(), 3 * piece.nodeCount());
  std::vector<std::size_t> pointAt, cellAt;
  for (const mesh::DataArray& a : piece.pointData.arrays()) pointAt.push_back(append(p.bytes, a.values.data(), a.values.size()));
  for (const mesh::DataArray& a : piece.cellData.arrays()) cellAt.push_back(append(p.bytes, a.values.data(), a.values.size()));
  const std::size_t cornersAt = append(p.bytes, piece.cells.front().data(), 8 * piece.cellCount());
  p.view.cells = piece.cellCount();
  p.view.nodes = piece.nodeCount();
  p.view.ids = withIds ? p.bytes.data() + idsAt : nullptr;
  p.view.xyz = p.bytes.data() + xyzAt;
  for (const std::size_t at : pointAt) p.view.pointValues.push_back(p.bytes.data() + at);
  for (const std::size_t at : cellAt) p.view.cellValues.push_back(p.bytes.data() + at);
  p.view.corners = p.bytes.data() + cornersAt;
  return p;
}

std::vector<distributed::ArrayLayout> layoutOf(const mesh::FieldSet& set) {
  std::vector<distributed::ArrayLayout> layout;
  for (const mesh::DataArray& a : set.arrays()) layout.push_back({a.name, a.components, a.sourceType});
  return layout;
}

mesh::HexMesh assemble(const std::vector<mesh::HexMesh>& pieces, bool byId, std::int64_t idScale = 1) {
  std::vector<PackedPiece> packed;
  std::size_t nodes = 0, cells = 0;
  std::int64_t minId = INT64_MAX, maxId = INT64_MIN;
  for (const mesh::HexMesh& piece : pieces) {
    packed.push_back(pack(piece, byId, idScale));
    nodes += piece.nodeCount();
    cells += piece.cellCount();
    for (const std::int64_t id : piece.globalNodeIds) {
      minId = std::min(minId, id * idScale);
      maxId = std::max(maxId, id * idScale);
    }
  }
  distributed::MeshAssembler assembler(layoutOf(pieces.front().pointData), layoutOf(pieces.front().cellData), byId,
                                       nodes, cells, minId, maxId, "test");
  for (const PackedPiece& p : packed) assembler.add(p.view);
  return assembler.finish();
}

/// Cell ranges of a 4 x 6 x 5 wavy vortex; cells 40..59 are in two pieces (as a cell two senders
/// hold would be).
std::vector<mesh::HexMesh> overlappingPieces(const mesh::HexMesh& whole) {
  return {mesh::extractCells(whole, 0, 60), mesh::extractCells(whole, 40, 100), mesh::extractCells(whole, 100, 120)};
}

mesh::HexMesh wholeMesh() {
  gen::GenerateOptions options;
  options.flow = "wavy-vortex";
  options.resolution = std::array<int, 3>{4, 6, 5};
  options.jitter = 0.1;
  return gen::generateMesh(options);
}

void expectEqualMeshes(const mesh::HexMesh& a, const mesh::HexMesh& b) {
  ASSERT_EQ(a.cells, b.cells);
  ASSERT_EQ(a.points, b.points);
  EXPECT_EQ(a.globalNodeIds, b.globalNodeIds);
  ASSERT_EQ(a.pointData.size(), b.pointData.size());
  for (const mesh::DataArray& array : a.pointData.arrays()) {
    const mesh::DataArray* other = b.pointData.find(array.name);
    ASSERT_NE(other, nullptr) << array.name;
    EXPECT_EQ(array.values, other->values) << array.name;
  }
}

TEST(MeshAssembly, OverlappingPiecesGiveBackTheWholeMeshByIdWithTheDenseTable) {
  const mesh::HexMesh whole = wholeMesh();
  ASSERT_EQ(whole.cellCount(), 120u);
  const std::vector<mesh::HexMesh> pieces = overlappingPieces(whole);
  const mesh::HexMesh merged = assemble(pieces, true);
  // 140 cells (20 twice), and exactly the whole mesh's nodes: each shared node merged once.
  ASSERT_EQ(merged.cellCount(), 140u);
  EXPECT_EQ(merged.nodeCount(), whole.nodeCount());
  const mesh::DataArray* velocity = merged.pointData.find("velocity");
  const mesh::DataArray* wholeVelocity = whole.pointData.find("velocity");
  ASSERT_NE(velocity, nullptr);
  ASSERT_NE(wholeVelocity, nullptr);
  const std::size_t starts[] = {0, 40, 100};
  std::size_t c = 0;
  for (std::size_t p = 0; p < pieces.size(); ++p)
    for (std::size_t i = 0; i < pieces[p].cellCount(); ++i, ++c)
      for (std::size_t k = 0; k < 8; ++k) {
        const mesh::NodeId local = merged.cells[c][k];
        const mesh::NodeId original = whole.cells[starts[p] + i][k];
        ASSERT_EQ(merged.globalNodeIds[local], static_cast<std::int64_t>(original));
        ASSERT_EQ(merged.points[local], whole.points[original]);
        for (int d = 0; d < 3; ++d) ASSERT_EQ(velocity->at(local, d), wholeVelocity->at(original, d));
      }
  expectEqualMeshes(merged, mesh::mergeSharedNodes(pieces, "test"));
}

TEST(MeshAssembly, SparseIdsTakeTheHashTableAndMergeTheSame) {
  const mesh::HexMesh whole = wholeMesh();
  std::vector<mesh::HexMesh> pieces = overlappingPieces(whole);
  // Ids a million apart span far more than a table the size of the pieces.
  const mesh::HexMesh merged = assemble(pieces, true, 1000000);
  for (mesh::HexMesh& piece : pieces)
    for (std::int64_t& id : piece.globalNodeIds) id *= 1000000;
  expectEqualMeshes(merged, mesh::mergeSharedNodes(pieces, "test"));
}

TEST(MeshAssembly, WithoutIdsNodesMergeByExactCoordinates) {
  const mesh::HexMesh whole = wholeMesh();
  std::vector<mesh::HexMesh> pieces = overlappingPieces(whole);
  for (mesh::HexMesh& piece : pieces) piece.globalNodeIds.clear();
  const mesh::HexMesh merged = assemble(pieces, false);
  EXPECT_EQ(merged.nodeCount(), whole.nodeCount());
  EXPECT_TRUE(merged.globalNodeIds.empty());
  expectEqualMeshes(merged, mesh::mergeSharedNodes(pieces, "test"));
}

TEST(MeshAssembly, CoincidentNodesWithinOnePieceStayApart) {
  // Two cells sharing a face position but not its nodes (a baffle), then a piece that reuses them.
  mesh::HexMesh baffle;
  for (int x = 0; x < 2; ++x)
    for (int copy = 0; copy < (x == 1 ? 2 : 1); ++copy)
      for (int y = 0; y < 2; ++y)
        for (int z = 0; z < 2; ++z) baffle.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  baffle.points.emplace_back(2.0f, 0.0f, 0.0f);  // unused by cells: still a node of the piece
  // Nodes: 0-3 at x = 0, 4-7 at x = 1 (first copy), 8-11 at x = 1 (second copy).
  baffle.cells.push_back({0, 4, 6, 2, 1, 5, 7, 3});
  baffle.cells.push_back({8, 8, 10, 10, 9, 9, 11, 11});
  const std::vector<mesh::HexMesh> pieces{baffle, baffle};
  const mesh::HexMesh merged = assemble(pieces, false);
  EXPECT_EQ(merged.nodeCount(), baffle.nodeCount());  // the second piece adds nothing
  EXPECT_EQ(merged.cells[1], baffle.cells[1]);        // the second copy of x = 1 kept its nodes
  // A later piece's node matches the first node with its key: both copies map onto nodes 4-7.
  EXPECT_EQ(merged.cells[3], (mesh::Hex{4, 4, 6, 6, 5, 5, 7, 7}));
  expectEqualMeshes(merged, mesh::mergeSharedNodes(pieces, "test"));
}

TEST(MeshAssembly, ACornerOutsideThePieceIsAnInternalError) {
  const mesh::HexMesh whole = wholeMesh();
  mesh::HexMesh piece = mesh::extractCells(whole, 0, 2);
  piece.cells[1][3] = static_cast<mesh::NodeId>(piece.nodeCount());
  PackedPiece packed = pack(piece, true);
  distributed::MeshAssembler assembler(layoutOf(piece.pointData), {}, true, piece.nodeCount(), piece.cellCount(), 0,
                                       static_cast<std::int64_t>(whole.nodeCount()), "test");
  EXPECT_THROW(assembler.add(packed.view), InternalError);
}

TEST(MeshAssembly, NoPiecesGiveAnEmptyMesh) {
  distributed::MeshAssembler assembler({{"velocity", 3, ScalarType::Float32}}, {}, true, 0, 0, INT64_MAX, INT64_MIN,
                                       "test");
  const mesh::HexMesh merged = assembler.finish();
  EXPECT_EQ(merged.nodeCount(), 0u);
  EXPECT_TRUE(merged.pointData.empty());
}

}  // namespace
