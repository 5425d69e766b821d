// minScaledCornerJacobian (mesh/mesh_validation.cpp) in scalar form against the Eigen form it
// replaced, written out here as the reference: Eigen's Vec3d::squaredNorm over the 24 corner
// edges and Mat3d::determinant of each corner's edge matrix. The value must be bitwise the same,
// since load-time validation classifies cells by it, on cells of every kind: jittered, inverted,
// collapsed (repeated nodes), flat, tiny, huge, and with NaN or infinite coordinates.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "vrf/mesh/hex_mesh.h"
#include "vrf/mesh/mesh_validation.h"

namespace vrf::mesh {
namespace {

/// The Eigen form: for each corner the three edges to its parametric neighbours.
double referenceJacobian(const HexMesh& mesh, CellId cell) {
  const Hex& hex = mesh.cells[cell];
  std::array<Vec3d, 8> x;
  for (std::size_t i = 0; i < 8; ++i) x[i] = mesh.points[hex[i]].cast<double>();
  const auto neighbour = [](std::size_t c, std::size_t axis) {
    std::array<int, 3> p = kHexCorner[c];
    p[axis] ^= 1;
    for (std::size_t i = 0; i < 8; ++i)
      if (kHexCorner[i] == p) return i;
    return std::size_t{0};
  };
  double longest = 0.0;
  for (std::size_t c = 0; c < 8; ++c)
    for (std::size_t axis = 0; axis < 3; ++axis)
      longest = std::max(longest, (x[neighbour(c, axis)] - x[c]).squaredNorm());
  longest = std::sqrt(longest);
  if (!(longest > 0.0)) return 0.0;
  double smallest = std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < 8; ++c) {
    Mat3d jac;
    for (std::size_t axis = 0; axis < 3; ++axis) {
      const double sign = kHexCorner[c][axis] ? -1.0 : 1.0;
      jac.col(static_cast<Eigen::Index>(axis)) = sign * (x[neighbour(c, axis)] - x[c]);
    }
    smallest = std::min(smallest, jac.determinant());
  }
  return smallest / (longest * longest * longest);
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

TEST(CornerJacobian, SameBitsAsTheEigenFormOnCellsOfEveryKind) {
  std::mt19937_64 random(11);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::uniform_int_distribution<int> pick(0, 7);
  HexMesh mesh;
  std::size_t differing = 0, checked = 0, negative = 0, zero = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    mesh.points.clear();
    mesh.cells.assign(1, Hex{0, 1, 2, 3, 4, 5, 6, 7});
    const float scale = std::array<float, 4>{1.0f, 1e-6f, 1e6f, 3.0f}[static_cast<std::size_t>(trial % 4)];
    const float jitter = std::array<float, 3>{0.05f, 0.4f, 1.2f}[static_cast<std::size_t>(trial % 3)];
    for (const auto& corner : kHexCorner)
      mesh.points.emplace_back(scale * (float(corner[0]) + jitter * unit(random)),
                               scale * (float(corner[1]) + jitter * unit(random)),
                               scale * (float(corner[2]) + jitter * unit(random)));
    Hex& cell = mesh.cells[0];
    switch (trial % 7) {
      case 1:  // inverted: bottom and top swapped
        for (std::size_t k = 0; k < 4; ++k) std::swap(cell[k], cell[k + 4]);
        break;
      case 2:  // a repeated node
        cell[static_cast<std::size_t>(pick(random))] = cell[static_cast<std::size_t>(pick(random))];
        break;
      case 3:  // flat: every node at z = 0
        for (Vec3f& p : mesh.points) p.z() = 0.0f;
        break;
      case 4:  // one node non-finite
        mesh.points[static_cast<std::size_t>(pick(random))].x() =
            trial % 2 ? std::numeric_limits<float>::quiet_NaN() : std::numeric_limits<float>::infinity();
        break;
      case 5:  // all nodes in one point
        cell.fill(cell[0]);
        break;
      default:
        break;
    }
    const double expected = referenceJacobian(mesh, 0);
    const double actual = minScaledCornerJacobian(mesh, 0);
    ++checked;
    if (expected < 0.0) ++negative;
    if (expected == 0.0) ++zero;
    if (!sameBits(expected, actual) && differing++ < 5)
      ADD_FAILURE() << "trial " << trial << ": " << actual << " instead of " << expected;
  }
  EXPECT_EQ(differing, 0u) << "of " << checked;
  // The trials reach both signs and the zero of degenerate cells.
  EXPECT_GT(negative, 1000u);
  EXPECT_GT(zero, 1000u);
}

// The batch form validateMesh uses (four cells per AVX2 vector where the CPU has it, the rest
// one by one) against the Eigen form, cell by cell, on one mesh of the same kinds of cells, from
// several first cells and lengths so that every lane and the scalar tail see every kind.
TEST(CornerJacobian, BatchFormHasTheSameBitsAsTheEigenForm) {
  std::mt19937_64 random(23);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::uniform_int_distribution<int> pick(0, 7);
  HexMesh mesh;
  constexpr std::size_t kCells = 20003;
  for (std::size_t cell = 0; cell < kCells; ++cell) {
    const auto base = static_cast<NodeId>(mesh.points.size());
    const float scale = std::array<float, 4>{1.0f, 1e-6f, 1e6f, 3.0f}[cell % 4];
    const float jitter = std::array<float, 3>{0.05f, 0.4f, 1.2f}[cell % 3];
    for (const auto& corner : kHexCorner)
      mesh.points.emplace_back(scale * (float(corner[0]) + jitter * unit(random)),
                               scale * (float(corner[1]) + jitter * unit(random)),
                               scale * (float(corner[2]) + jitter * unit(random)));
    Hex hex{};
    for (std::size_t k = 0; k < 8; ++k) hex[k] = base + static_cast<NodeId>(k);
    // The kinds of the test above, in a cycle of 11 so that they fall in every lane.
    switch (cell % 11) {
      case 1:
        for (std::size_t k = 0; k < 4; ++k) std::swap(hex[k], hex[k + 4]);
        break;
      case 2:
        hex[static_cast<std::size_t>(pick(random))] = hex[static_cast<std::size_t>(pick(random))];
        break;
      case 3:
        for (std::size_t k = 0; k < 8; ++k) mesh.points[base + k].z() = 0.0f;
        break;
      case 4:
        mesh.points[base + static_cast<std::size_t>(pick(random))].y() =
            cell % 2 ? std::numeric_limits<float>::quiet_NaN() : -std::numeric_limits<float>::infinity();
        break;
      case 5:
        hex.fill(hex[0]);
        break;
      case 6:  // nodes of another cell: far apart, often inverted
        for (std::size_t k = 0; k < 8; ++k) hex[k] = static_cast<NodeId>(random() % mesh.points.size());
        break;
      default:
        break;
    }
    mesh.cells.push_back(hex);
  }
  std::vector<double> expected(kCells);
  std::size_t negative = 0, zero = 0;
  for (std::size_t c = 0; c < kCells; ++c) {
    expected[c] = referenceJacobian(mesh, static_cast<CellId>(c));
    negative += expected[c] < 0.0;
    zero += expected[c] == 0.0;
  }
  for (const auto& [first, count] : std::array<std::pair<std::size_t, std::size_t>, 4>{
           {{0, kCells}, {1, kCells - 1}, {2, 7}, {kCells - 3, 3}}}) {
    std::vector<double> actual(count);
    minScaledCornerJacobians(mesh, static_cast<CellId>(first), actual);
    std::size_t differing = 0;
    for (std::size_t i = 0; i < count; ++i)
      if (!sameBits(expected[first + i], actual[i]) && differing++ < 5)
        ADD_FAILURE() << "cell " << first + i << ": " << actual[i] << " instead of " << expected[first + i];
    EXPECT_EQ(differing, 0u) << "from cell " << first << ", " << count << " cells";
  }
  EXPECT_GT(negative, 2000u);
  EXPECT_GT(zero, 2000u);
}

}  // namespace
}  // namespace vrf::mesh
