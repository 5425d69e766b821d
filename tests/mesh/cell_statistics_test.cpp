// Cell statistics behind the default sample step and the distributed margins, on a box whose
// cell sizes are known by construction: 2 x 1 x 1 cells of 2 x 1 x 0.5 (shortest edge 0.5,
// bounding-box diagonal sqrt(4 + 1 + 0.25)).
#include "vrf/mesh/cell_statistics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <span>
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

/// The per-cell loop measureCells ran before its four-cell AVX2 form, written out here as the
/// reference (Eigen operations, one cell at a time, in cell order within chunks of 8192).
CellStatistics referenceStatistics(const HexMesh& mesh, std::span<const std::uint8_t> mask) {
  constexpr std::size_t kChunk = 8192;
  CellStatistics total;
  for (std::size_t begin = 0; begin < mesh.cells.size(); begin += kChunk) {
    CellStatistics s;
    for (std::size_t c = begin; c < std::min(begin + kChunk, mesh.cells.size()); ++c) {
      if (!mask.empty() && mask[c] == 0) continue;
      std::array<Vec3d, 8> x;
      Bounds3f b;
      for (std::size_t k = 0; k < 8; ++k) {
        x[k] = mesh.points[mesh.cells[c][k]].cast<double>();
        b.extend(mesh.points[mesh.cells[c][k]]);
      }
      double shortestSquared = std::numeric_limits<double>::infinity();
      for (const auto& edge : kHexEdges) {
        const double squared = (x[edge[1]] - x[edge[0]]).squaredNorm();
        if (squared > 0.0) shortestSquared = std::min(shortestSquared, squared);
      }
      if (std::isfinite(shortestSquared)) {
        s.shortestEdgeSum += std::sqrt(shortestSquared);
        ++s.measuredCells;
      }
      s.maxDiagonal = std::max(s.maxDiagonal, (b.upper - b.lower).cast<double>().norm());
      s.bounds.extend(b);
    }
    total.shortestEdgeSum += s.shortestEdgeSum;
    total.measuredCells += s.measuredCells;
    total.maxDiagonal = std::max(total.maxDiagonal, s.maxDiagonal);
    total.bounds.extend(s.bounds);
  }
  return total;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool sameBits(const Vec3f& a, const Vec3f& b) { return std::memcmp(a.data(), b.data(), sizeof(float) * 3) == 0; }

// The four-cell form against the reference, bitwise, on a jittered mesh of 20,003 cells (three
// chunks and a tail that is not a multiple of four) whose cells include collapsed ones (all
// nodes in one), cells with one edge of zero length, tiny and huge ones, and, in a second pass,
// non-finite nodes; with and without a mask.
TEST(CellStatistics, SameBitsAsTheOneCellFormOnCellsOfEveryKind) {
  std::mt19937_64 random(5);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  HexMesh mesh;
  constexpr std::size_t kCells = 20003;
  for (std::size_t cell = 0; cell < kCells; ++cell) {
    const auto base = static_cast<NodeId>(mesh.points.size());
    const float scale = std::array<float, 4>{1.0f, 1e-6f, 1e6f, 3.0f}[cell % 4];
    const Vec3f offset(100.0f * unit(random), 100.0f * unit(random), 100.0f * unit(random));
    for (const auto& corner : kHexCorner)
      mesh.points.push_back(offset + scale * Vec3f(float(corner[0]) + 0.3f * unit(random),
                                                   float(corner[1]) + 0.3f * unit(random),
                                                   float(corner[2]) + 0.3f * unit(random)));
    Hex hex{};
    for (std::size_t k = 0; k < 8; ++k) hex[k] = base + static_cast<NodeId>(k);
    if (cell % 7 == 3) hex.fill(base);        // no edge of positive length: not measured
    if (cell % 7 == 5) hex[1] = hex[0];       // one zero edge, skipped
    mesh.cells.push_back(hex);
  }
  std::vector<std::uint8_t> mask(kCells);
  for (std::size_t c = 0; c < kCells; ++c) mask[c] = static_cast<std::uint8_t>(random() % 3 != 0);
  const auto check = [&](const char* what) {
    for (const bool masked : {false, true}) {
      const std::span<const std::uint8_t> m = masked ? std::span<const std::uint8_t>(mask) : std::span<const std::uint8_t>();
      const CellStatistics expected = referenceStatistics(mesh, m);
      const CellStatistics actual = measureCells(mesh, m);
      EXPECT_TRUE(sameBits(actual.shortestEdgeSum, expected.shortestEdgeSum))
          << what << (masked ? ", masked: " : ": ") << actual.shortestEdgeSum << " instead of " << expected.shortestEdgeSum;
      EXPECT_EQ(actual.measuredCells, expected.measuredCells) << what;
      EXPECT_TRUE(sameBits(actual.maxDiagonal, expected.maxDiagonal)) << what;
      EXPECT_TRUE(sameBits(actual.bounds.lower, expected.bounds.lower)) << what;
      EXPECT_TRUE(sameBits(actual.bounds.upper, expected.bounds.upper)) << what;
      EXPECT_LT(expected.measuredCells, masked ? kCells * 2 / 3 : kCells) << what;  // collapsed cells are left out
    }
  };
  check("finite nodes");
  // Non-finite nodes in some cells (a NaN or an infinity per cell), at every lane position.
  for (std::size_t cell = 1; cell < kCells; cell += 13)
    mesh.points[mesh.cells[cell][cell % 8]][static_cast<Eigen::Index>(cell % 3)] =
        cell % 2 ? std::numeric_limits<float>::quiet_NaN() : std::numeric_limits<float>::infinity();
  check("non-finite nodes");
}

}  // namespace
}  // namespace vrf::mesh
