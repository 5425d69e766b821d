// The spatial order of a mesh (mesh/spatial_order.h): the Morton code against hand-interleaved
// bits, the cell order of planar grids against the Z-curve visited by hand (and, past the sort's
// merge rounds, against an independent bit-by-bit interleave), both maps bijections, cells that
// keep their corners, the mesh renumbered back bitwise, the same face neighbours, and the same
// order for any thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "support/test_meshes.h"
#include "vrf/accel/face_topology.h"
#include "vrf/core/error.h"
#include "vrf/core/parallel.h"
#include "vrf/mesh/spatial_order.h"

namespace vrf::mesh {
namespace {

/// A flat grid nx x ny x 1 of unit cells, x from 0 to nx, y from 0 to ny.
HexMesh flatGrid(int nx, int ny) {
  return test::structuredMesh(nx, ny, 1, [nx, ny](double s, double t, double w) {
    return Vec3d(s * nx, t * ny, w);
  });
}

/// Adds point and cell arrays that hold each item's own input number (and a second component),
/// plus global node ids, so that every array's permutation can be checked.
void addNumberedArrays(HexMesh& mesh) {
  DataArray nodeNumber{"node_number", 2, {}, ScalarType::Float32};
  for (std::size_t n = 0; n < mesh.nodeCount(); ++n) {
    nodeNumber.values.push_back(static_cast<float>(n));
    nodeNumber.values.push_back(-static_cast<float>(n));
    mesh.globalNodeIds.push_back(1000 + static_cast<std::int64_t>(n));
  }
  mesh.pointData.add(nodeNumber);
  DataArray cellNumber{"cell_number", 1, {}, ScalarType::Float32};
  for (std::size_t c = 0; c < mesh.cellCount(); ++c) cellNumber.values.push_back(static_cast<float>(c));
  mesh.cellData.add(cellNumber);
}

bool isPermutation(std::vector<std::uint32_t> v) {
  std::sort(v.begin(), v.end());
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] != i) return false;
  return true;
}

/// Bit-by-bit interleave, written independently of mortonCode's magic-number spreading.
std::uint64_t interleaveByBits(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  std::uint64_t code = 0;
  for (int b = 0; b < kMortonBitsPerAxis; ++b) {
    code |= std::uint64_t((x >> b) & 1u) << (3 * b);
    code |= std::uint64_t((y >> b) & 1u) << (3 * b + 1);
    code |= std::uint64_t((z >> b) & 1u) << (3 * b + 2);
  }
  return code;
}

TEST(SpatialOrder, MortonCodeInterleavesXYZFromTheLowestBit) {
  EXPECT_EQ(mortonCode(1, 0, 0), 1u);
  EXPECT_EQ(mortonCode(0, 1, 0), 2u);
  EXPECT_EQ(mortonCode(0, 0, 1), 4u);
  // x = 0b11, y = 0b101, z = 0b110: bits (z y x) per level 0: 0 1 1, 1: 1 0 1, 2: 1 1 0.
  EXPECT_EQ(mortonCode(3, 5, 6), 0b110'101'011u);
  EXPECT_EQ(mortonCode((1u << 21) - 1, (1u << 21) - 1, (1u << 21) - 1), (std::uint64_t{1} << 63) - 1);
  EXPECT_EQ(mortonCode(1u << 20, 0, 0), std::uint64_t{1} << 60);
  EXPECT_EQ(mortonCode(123456, 654321, 1048575), interleaveByBits(123456, 654321, 1048575));
}

TEST(SpatialOrder, CellsOfAFlatGridFollowTheZCurve) {
  // 4 x 4 cells: the centroids' top two bits per axis are the cell's (i, j), z is the same for
  // all, so the curve visits the 2 x 2 blocks in Z order, each block in Z order.
  HexMesh mesh = flatGrid(4, 4);
  const SpatialOrder order = computeSpatialOrder(mesh);
  const std::vector<CellId> expected{0, 1, 4, 5, 2, 3, 6, 7, 8, 9, 12, 13, 10, 11, 14, 15};
  EXPECT_EQ(order.inputCell, expected);
  // Nodes by first use: cell 0's eight corners come first, in corner order. Node (i, j, k) of
  // the 5 x 5 x 2 node grid is (k * 5 + j) * 5 + i.
  const std::vector<NodeId> firstCell{0, 1, 6, 5, 25, 26, 31, 30};
  EXPECT_TRUE(std::equal(firstCell.begin(), firstCell.end(), order.inputNode.begin()));
  // Cell 1 (i = 1) then adds its corners not yet used: (2,0,0), (2,1,0), (2,0,1), (2,1,1).
  const std::vector<NodeId> secondCell{2, 7, 27, 32};
  EXPECT_TRUE(std::equal(secondCell.begin(), secondCell.end(), order.inputNode.begin() + 8));
  EXPECT_TRUE(isPermutation(order.inputNode));
}

TEST(SpatialOrder, OrderPastTheSortRunsIsTheMortonOrderOfTheCellIndices) {
  // 512 x 256 cells (more than one sort run, so the merge rounds run): with one step length on
  // both axes, the quantised centroid of cell (i, j) has i and j as its top bits.
  const int nx = 512, ny = 256;
  const HexMesh mesh = flatGrid(nx, ny);
  std::vector<CellId> expected(mesh.cellCount());
  std::iota(expected.begin(), expected.end(), CellId{0});
  std::sort(expected.begin(), expected.end(), [&](CellId a, CellId b) {
    return interleaveByBits(a % nx, a / nx, 0) < interleaveByBits(b % nx, b / nx, 0);
  });
  EXPECT_EQ(computeSpatialOrder(mesh).inputCell, expected);
}

class SpatialOrderOfAJitteredBox : public ::testing::Test {
 protected:
  void SetUp() override {
    input = test::jitteredShearBox(41, 0.15, 7);  // 68,921 cells: past one sort run
    addNumberedArrays(input);
    order = computeSpatialOrder(input);
  }
  HexMesh input;
  SpatialOrder order;
};

TEST_F(SpatialOrderOfAJitteredBox, BothMapsAreBijections) {
  ASSERT_EQ(order.inputCell.size(), input.cellCount());
  ASSERT_EQ(order.inputNode.size(), input.nodeCount());
  EXPECT_TRUE(isPermutation(order.inputCell));
  EXPECT_TRUE(isPermutation(order.inputNode));
  // It is a real reordering of an i-j-k mesh, not the identity.
  std::vector<CellId> identity(input.cellCount());
  std::iota(identity.begin(), identity.end(), CellId{0});
  EXPECT_NE(order.inputCell, identity);
}

TEST_F(SpatialOrderOfAJitteredBox, CellsKeepTheirCornersAndArraysFollowTheirItems) {
  HexMesh mesh = input;
  applySpatialOrder(mesh, order);
  ASSERT_EQ(mesh.cellCount(), input.cellCount());
  for (std::size_t c = 0; c < mesh.cellCount(); ++c) {
    const Hex& before = input.cells[order.inputCell[c]];
    for (std::size_t k = 0; k < 8; ++k) {
      ASSERT_EQ(order.inputNode[mesh.cells[c][k]], before[k]) << "cell " << c << " corner " << k;
      ASSERT_EQ(mesh.points[mesh.cells[c][k]], input.points[before[k]]);
    }
  }
  const DataArray& nodeNumber = *mesh.pointData.find("node_number");
  const DataArray& cellNumber = *mesh.cellData.find("cell_number");
  for (std::size_t n = 0; n < mesh.nodeCount(); ++n) {
    ASSERT_EQ(nodeNumber.at(n, 0), static_cast<float>(order.inputNode[n]));
    ASSERT_EQ(nodeNumber.at(n, 1), -static_cast<float>(order.inputNode[n]));
    ASSERT_EQ(mesh.globalNodeIds[n], 1000 + static_cast<std::int64_t>(order.inputNode[n]));
  }
  for (std::size_t c = 0; c < mesh.cellCount(); ++c)
    ASSERT_EQ(cellNumber.at(c, 0), static_cast<float>(order.inputCell[c]));
  // Nodes come in order of first use: each cell's new node numbers are at most one past the
  // largest number used by the cells before it.
  NodeId next = 0;
  for (const Hex& hex : mesh.cells)
    for (NodeId n : hex) {
      ASSERT_LE(n, next);
      if (n == next) ++next;
    }
}

TEST_F(SpatialOrderOfAJitteredBox, RenumberedBackIsTheInputBitwise) {
  HexMesh mesh = input;
  applySpatialOrder(mesh, order);
  EXPECT_NE(mesh.cells, input.cells);
  restoreInputOrder(mesh, order);
  EXPECT_EQ(mesh.cells, input.cells);
  EXPECT_EQ(mesh.points, input.points);
  EXPECT_EQ(mesh.globalNodeIds, input.globalNodeIds);
  EXPECT_EQ(mesh.pointData.find("node_number")->values, input.pointData.find("node_number")->values);
  EXPECT_EQ(mesh.cellData.find("cell_number")->values, input.cellData.find("cell_number")->values);
}

TEST_F(SpatialOrderOfAJitteredBox, FaceNeighboursAreTheSameFaces) {
  HexMesh mesh = input;
  applySpatialOrder(mesh, order);
  const accel::FaceTopology before(input), after(mesh);
  EXPECT_EQ(after.interiorFaceCount(), before.interiorFaceCount());
  EXPECT_EQ(after.boundaryFaces().size(), before.boundaryFaces().size());
  for (CellId c = 0; c < mesh.cellCount(); ++c)
    for (unsigned f = 0; f < 6; ++f) {
      const CellId n = after.neighbour(c, f);
      const CellId expected = before.neighbour(order.inputCell[c], f);
      if (expected == accel::kNoCell) {
        ASSERT_EQ(n, accel::kNoCell);
        continue;
      }
      ASSERT_NE(n, accel::kNoCell);
      ASSERT_EQ(order.inputCell[n], expected) << "cell " << c << " face " << f;
      ASSERT_EQ(after.neighbourFace(c, f), before.neighbourFace(order.inputCell[c], f));
    }
}

TEST_F(SpatialOrderOfAJitteredBox, TheOrderIsTheSameForOneAndTwoThreads) {
  SpatialOrder one, two;
  runWithThreads(1, [&] { one = computeSpatialOrder(input); });
  runWithThreads(2, [&] { two = computeSpatialOrder(input); });
  EXPECT_EQ(one.inputCell, two.inputCell);
  EXPECT_EQ(one.inputNode, two.inputNode);
  EXPECT_EQ(one.inputCell, order.inputCell);
}

TEST_F(SpatialOrderOfAJitteredBox, ALaterStepsArraysAndAComposedOrderLineUp) {
  HexMesh mesh = input;
  applySpatialOrder(mesh, order);
  // A later time step's arrays, in the file's numbering, land on the same items.
  FieldSet points = input.pointData, cells = input.cellData;
  applyNodeOrder(points, order);
  applyCellOrder(cells, order);
  EXPECT_EQ(points.find("node_number")->values, mesh.pointData.find("node_number")->values);
  EXPECT_EQ(cells.find("cell_number")->values, mesh.cellData.find("cell_number")->values);
  // Reordering the reordered mesh again and composing the orders maps back to the input.
  HexMesh twice = mesh;
  const SpatialOrder again = computeSpatialOrder(twice);
  applySpatialOrder(twice, again);
  const SpatialOrder both = composeOrders(order, again);
  restoreInputOrder(twice, both);
  EXPECT_EQ(twice.cells, input.cells);
  EXPECT_EQ(twice.points, input.points);
}

TEST(SpatialOrder, ACollapsedCellIntroducesARepeatedNodeOnce) {
  HexMesh mesh = flatGrid(2, 1);
  // Collapse cell 1's top face onto one node (a pyramid-like degenerate hexahedron).
  Hex& hex = mesh.cells[1];
  hex[5] = hex[6] = hex[7] = hex[4];
  const SpatialOrder order = computeSpatialOrder(mesh);
  EXPECT_TRUE(isPermutation(order.inputNode));
  EXPECT_TRUE(isPermutation(order.inputCell));
}

TEST(SpatialOrder, MessagesNameTheInputsCells) {
  SpatialOrder order;
  order.inputCell = {5, 3, 9, 0, 1, 2, 4, 6, 7, 8};
  EXPECT_EQ(withInputCellNumbers("mesh: cell 2 face 4: face shared by more than two cells", order),
            "mesh: cell 9 face 4: face shared by more than two cells");
  EXPECT_EQ(withInputCellNumbers("cell 0 and cell 1", order), "cell 5 and cell 3");
  // Not a cell number of this mesh, not a number, or another word: left as it is.
  EXPECT_EQ(withInputCellNumbers("cell 10 of 10", order), "cell 10 of 10");
  EXPECT_EQ(withInputCellNumbers("cell x, subcell 1, cell ", order), "cell x, subcell 1, cell ");
}

TEST(SpatialOrder, AnOrderForOtherCountsIsRefused) {
  HexMesh mesh = flatGrid(2, 2);
  const SpatialOrder order = computeSpatialOrder(flatGrid(3, 2));
  EXPECT_THROW(applySpatialOrder(mesh, order), InternalError);
}

}  // namespace
}  // namespace vrf::mesh
