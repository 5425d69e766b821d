// Cell data to point data: node values against hand-computed averages on a 2 x 2 x 1 mesh (each
// node the plain mean of the cells that use it, as ParaView's Cell Data to Point Data), a
// degenerate cell counted once, an unused node 0; and on the OpenFOAM case, the conversion of
// foamToVTK's cell U against the point U foamToVTK itself wrote at the interior nodes.
#include "vrf/field/cell_to_point.h"

#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <string>

#include "vrf/core/error.h"
#include "vrf/io/mesh_reader.h"

namespace vrf::field {
namespace {

/// Node (i, j, k) of the 3 x 3 x 2 grid of nodes.
mesh::NodeId node(int i, int j, int k) { return static_cast<mesh::NodeId>(i + 3 * j + 9 * k); }

/// 2 x 2 x 1 unit cells, cell c = i + 2 j, plus one node (18) that no cell uses. Cell c holds
/// (c + 1, 10 (c + 1), -(c + 1)) in the cell array "U".
mesh::HexMesh twoByTwoByOne() {
  mesh::HexMesh m;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) m.points.emplace_back(float(i), float(j), float(k));
  m.points.emplace_back(5.0f, 5.0f, 5.0f);  // used by no cell
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i)
      m.cells.push_back({node(i, j, 0), node(i + 1, j, 0), node(i + 1, j + 1, 0), node(i, j + 1, 0), node(i, j, 1),
                         node(i + 1, j, 1), node(i + 1, j + 1, 1), node(i, j + 1, 1)});
  mesh::DataArray u{"U", 3, {}, ScalarType::Float64};
  for (int c = 0; c < 4; ++c) u.values.insert(u.values.end(), {float(c + 1), float(10 * (c + 1)), -float(c + 1)});
  m.cellData.add(std::move(u));
  return m;
}

void expectNode(const mesh::DataArray& a, mesh::NodeId n, double mean) {
  EXPECT_FLOAT_EQ(a.at(n, 0), static_cast<float>(mean)) << "node " << n;
  EXPECT_FLOAT_EQ(a.at(n, 1), static_cast<float>(10.0 * mean)) << "node " << n;
  EXPECT_FLOAT_EQ(a.at(n, 2), static_cast<float>(-mean)) << "node " << n;
}

TEST(CellToPoint, EachNodeIsThePlainMeanOfItsCells) {
  const mesh::HexMesh m = twoByTwoByOne();
  const mesh::DataArray p = cellToPoint(m, *m.cellData.find("U"));
  EXPECT_EQ(p.name, "U");
  EXPECT_EQ(p.components, 3);
  EXPECT_EQ(p.sourceType, ScalarType::Float64);
  ASSERT_EQ(p.tuples(), m.nodeCount());
  // Values 1, 2 (bottom row of cells), 3, 4 (top row); both node layers alike.
  for (int k = 0; k < 2; ++k) {
    expectNode(p, node(0, 0, k), 1.0);
    expectNode(p, node(1, 0, k), 1.5);  // values 1 and 2
    expectNode(p, node(2, 0, k), 2.0);
    expectNode(p, node(0, 1, k), 2.0);  // values 1 and 3
    expectNode(p, node(1, 1, k), 2.5);  // values 1 to 4
    expectNode(p, node(2, 1, k), 3.0);  // values 2 and 4
    expectNode(p, node(0, 2, k), 3.0);
    expectNode(p, node(1, 2, k), 3.5);
    expectNode(p, node(2, 2, k), 4.0);
  }
  expectNode(p, 18, 0.0);
}

TEST(CellToPoint, ADegenerateCellCountsOncePerNode) {
  mesh::HexMesh m = twoByTwoByOne();
  m.cells[0][7] = node(1, 1, 1);  // cell 0 lists node (1,1,1) twice and drops (0,1,1)
  const mesh::DataArray p = cellToPoint(m, *m.cellData.find("U"));
  expectNode(p, node(1, 1, 1), 2.5);  // (1 + 2 + 3 + 4) / 4, not (1 + 1 + 2 + 3 + 4) / 5
  expectNode(p, node(0, 1, 1), 3.0);  // only the cell of value 3 left
}

TEST(CellToPoint, AddsThePointArrayOnlyWhenThereIsNone) {
  mesh::HexMesh m = twoByTwoByOne();
  const std::optional<std::string> note = addPointDataFromCells(m, "U", "m.vtu");
  ASSERT_TRUE(note.has_value());
  EXPECT_EQ(note->rfind("m.vtu: note: 'U' is cell data only; converted to point data", 0), 0u) << *note;
  ASSERT_NE(m.pointData.find("U"), nullptr);
  EXPECT_FLOAT_EQ(m.pointData.find("U")->at(node(1, 1, 0), 0), 2.5f);
  EXPECT_FALSE(addPointDataFromCells(m, "U", "m.vtu").has_value()) << "the point array exists now";
  EXPECT_FALSE(addPointDataFromCells(m, "p", "m.vtu").has_value()) << "no such cell array";
  EXPECT_EQ(m.pointData.size(), 1u);
}

TEST(CellToPoint, AWrongTupleCountIsAnInternalError) {
  const mesh::HexMesh m = twoByTwoByOne();
  const mesh::DataArray shortArray{"short", 3, std::vector<float>(9, 0.0f), ScalarType::Float32};
  EXPECT_THROW((void)cellToPoint(m, shortArray), InternalError);
}

// foamToVTK interpolates its own point U (volPointInterpolation); at a node with 8 equal cells
// around it both that and the plain mean of a linear field's cell values give U at the node.
TEST(CellToPoint, MatchesFoamToVtkAtInteriorNodes) {
  const mesh::HexMesh m =
      io::readMesh(std::filesystem::path(VRF_TEST_SOURCE_DIR) / "data/openfoam/vtk-legacy-ascii/cavity432_0.vtk").mesh;
  const mesh::DataArray converted = cellToPoint(m, *m.cellData.find("U"));
  const mesh::DataArray& foam = *m.pointData.find("U");
  int interior = 0;
  for (std::size_t n = 0; n < m.nodeCount(); ++n) {
    const Vec3f x = m.points[n];
    const bool inside = x.x() > 0.1f && x.x() < 0.9f && x.y() > 0.1f && x.y() < 0.65f && x.z() > 0.1f && x.z() < 0.4f;
    if (!inside) continue;
    ++interior;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(converted.at(n, c), foam.at(n, c), 1e-6) << "node " << n << " component " << c;
  }
  EXPECT_EQ(interior, 3 * 2 * 1);
}

}  // namespace
}  // namespace vrf::field
