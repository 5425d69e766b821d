// One node merge for pieces: two unit hexes sharing the face x = 1 merge to 12 nodes by exact
// coordinates (-0 equal to +0) or by global ids; nodes within one piece never merge; merged nodes
// keep the first piece's values; pieces with different arrays are an InputError.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "vrf/core/error.h"
#include "vrf/mesh/node_merge.h"

namespace {

using namespace vrf;

/// The unit hex [x0, x0+1] x [0,1] x [0,1] with a "speed" point array equal to `value`, and
/// optionally global ids numbering the nodes of a row of hexes by position: x + 3 (y + 2 z).
mesh::HexMesh unitHex(float x0, float value, bool ids) {
  mesh::HexMesh m;
  const float xs[2] = {x0, x0 + 1.0f};
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) m.points.emplace_back(xs[i], static_cast<float>(j), static_cast<float>(k));
  m.cells.push_back({0, 1, 3, 2, 4, 5, 7, 6});
  m.pointData.add({"speed", 1, std::vector<float>(8, value), ScalarType::Float32});
  if (ids)
    for (const Vec3f& p : m.points)
      m.globalNodeIds.push_back(static_cast<std::int64_t>(p.x() + 3.0f * (p.y() + 2.0f * p.z())));
  return m;
}

TEST(NodeMerge, SharedFaceNodesMergeByExactCoordinatesWithNegativeZeroEqualToZero) {
  mesh::HexMesh right = unitHex(1.0f, 2.0f, false);
  for (Vec3f& p : right.points)
    if (p.y() == 0.0f) p.y() = -0.0f;
  std::vector<mesh::HexMesh> pieces;
  pieces.push_back(unitHex(0.0f, 1.0f, false));
  pieces.push_back(std::move(right));
  const mesh::HexMesh merged = mesh::mergeSharedNodes(std::move(pieces), "test");
  ASSERT_EQ(merged.nodeCount(), 12u);
  ASSERT_EQ(merged.cellCount(), 2u);
  EXPECT_TRUE(merged.globalNodeIds.empty());
  // The second hex's x = 1 corners are the first hex's (nodes 1, 3, 5, 7), its others new (8..11).
  EXPECT_EQ(merged.cells[1], (mesh::Hex{1, 8, 9, 3, 5, 10, 11, 7}));
  // Merged nodes carry the first appearance's value.
  const mesh::DataArray& speed = *merged.pointData.find("speed");
  EXPECT_EQ(speed.values[1], 1.0f);
  EXPECT_EQ(speed.values[8], 2.0f);
}

TEST(NodeMerge, GlobalIdsWinOverCoordinatesWhenEveryPieceHasThem) {
  std::vector<mesh::HexMesh> pieces;
  pieces.push_back(unitHex(0.0f, 1.0f, true));
  mesh::HexMesh right = unitHex(1.0f, 2.0f, true);
  // Move the shared nodes slightly: the ids still tie them together.
  for (Vec3f& p : right.points)
    if (p.x() == 1.0f) p.x() = 1.0001f;
  pieces.push_back(std::move(right));
  const mesh::HexMesh merged = mesh::mergeSharedNodes(std::move(pieces), "test");
  EXPECT_EQ(merged.nodeCount(), 12u);
  ASSERT_EQ(merged.globalNodeIds.size(), 12u);
  EXPECT_EQ(merged.points[1].x(), 1.0f);  // the first piece's coordinates
}

TEST(NodeMerge, CoincidentNodesOfOnePieceStayApart) {
  mesh::HexMesh baffle = unitHex(0.0f, 1.0f, false);
  mesh::HexMesh other = unitHex(0.0f, 2.0f, false);  // the same cube again, nodes 8..15
  for (const Vec3f& p : other.points) baffle.points.push_back(p);
  baffle.cells.push_back({8, 9, 11, 10, 12, 13, 15, 14});
  baffle.pointData.find("speed")->values.resize(16, 2.0f);
  std::vector<mesh::HexMesh> pieces;
  pieces.push_back(std::move(baffle));
  pieces.push_back(unitHex(1.0f, 3.0f, false));
  const mesh::HexMesh merged = mesh::mergeSharedNodes(std::move(pieces), "test");
  EXPECT_EQ(merged.nodeCount(), 16u + 4u);
}

TEST(NodeMerge, PiecesWithDifferentArraysAreAnInputErrorNamingThePiece) {
  std::vector<mesh::HexMesh> pieces;
  pieces.push_back(unitHex(0.0f, 1.0f, false));
  mesh::HexMesh right = unitHex(1.0f, 2.0f, false);
  right.pointData = mesh::FieldSet{};
  pieces.push_back(std::move(right));
  try {
    (void)mesh::mergeSharedNodes(std::move(pieces), "set.pvtu");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("set.pvtu: piece 1: has no point array \"speed\""), std::string::npos)
        << e.what();
  }
}

}  // namespace
