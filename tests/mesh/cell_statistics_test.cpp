// Cell statistics behind the default sample step and the distributed margins, on a box whose
// cell sizes are known by construction: 2 x 1 x 1 cells of 2 x 1 x 0.5 (shortest edge 0.5,
// bounding-box diagonal sqrt(4 + 1 + 0.25)).
#include "vrf/mesh/cell_statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "support/test_meshes.h"

namespace vrf::mesh {
namespace {

HexMesh box() {
  return test::structuredMesh(2, 1, 1, [](double s, double t, double w) { return Vec3d(4.0 * s, t, 0.5 * w); });
}

TEST(CellStatistics, ShortestEdgeDiagonalAndBounds) {
  const CellStatistics s = measureCells(box());
  EXPECT_EQ(s.measuredCells, 2u);
  EXPECT_DOUBLE_EQ(s.shortestEdgeSum, 1.0);
  EXPECT_DOUBLE_EQ(s.defaultStep(), 0.25);  // half the mean shortest edge
  EXPECT_NEAR(s.maxDiagonal, std::sqrt(5.25), 1e-6);
  EXPECT_EQ(s.bounds.lower, Vec3f(0.0f, 0.0f, 0.0f));
  EXPECT_EQ(s.bounds.upper, Vec3f(4.0f, 1.0f, 0.5f));
}

TEST(CellStatistics, MaskSelectsCells) {
  HexMesh mesh = box();
  // Stretch the second cell's far end to x = 10: its shortest edge stays 0.5, its box grows.
  for (Vec3f& p : mesh.points)
    if (p.x() == 4.0f) p.x() = 10.0f;
  const std::vector<std::uint8_t> second{0, 1};
  const CellStatistics s = measureCells(mesh, second);
  EXPECT_EQ(s.measuredCells, 1u);
  EXPECT_DOUBLE_EQ(s.shortestEdgeSum, 0.5);
  EXPECT_NEAR(s.maxDiagonal, std::sqrt(64.0 + 1.0 + 0.25), 1e-6);
  EXPECT_EQ(s.bounds.lower.x(), 2.0f);
  EXPECT_EQ(s.bounds.upper.x(), 10.0f);
}

TEST(CellStatistics, CentroidIsTheCornerMean) {
  const HexMesh mesh = box();
  EXPECT_EQ(cellCentroid(mesh, mesh.cells[1]), Vec3f(3.0f, 0.5f, 0.25f));
}

}  // namespace
}  // namespace vrf::mesh
