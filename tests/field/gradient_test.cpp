// Nodal velocity gradient: exactness for linear fields on distorted hexes, observed second-order
// convergence on a curved (twisted annulus) mesh, determinism across thread counts, and the
// option to take J from a mesh array.
#include "vrf/field/gradient.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

#include "support/test_meshes.h"
#include "vrf/core/error.h"
#include "vrf/core/parallel.h"
#include "vrf/field/hex_shape.h"
#include "vrf/mesh/mesh_validation.h"

namespace vrf::field {
namespace {

using VelocityField = std::function<Vec3d(const Vec3d&)>;

using test::structuredMesh;

/// Adds point array "velocity" = u(x) at the stored (float) node positions.
void addVelocity(mesh::HexMesh& m, const VelocityField& u) {
  mesh::DataArray a{"velocity", 3, {}, ScalarType::Float32};
  for (const Vec3f& p : m.points) {
    const Vec3d v = u(p.cast<double>());
    a.values.insert(a.values.end(), {float(v.x()), float(v.y()), float(v.z())});
  }
  m.pointData.add(std::move(a));
}

/// Quarter annulus 1 <= r <= 2, 0 <= theta <= pi/2, 0 <= z <= 0.5, with a smooth twist.
Vec3d twistedAnnulus(double s, double t, double w) {
  const double r = 1.0 + s;
  const double theta = 0.5 * std::numbers::pi * t + 0.3 * w * s;
  return {r * std::cos(theta), r * std::sin(theta), 0.5 * w + 0.05 * std::sin(std::numbers::pi * s)};
}

// A smooth nonlinear field with its exact gradient.
Vec3d smoothU(const Vec3d& x) {
  return {std::sin(x.x()) * std::cos(x.y()) + 0.5 * x.z() * x.z(), std::exp(0.3 * x.y()) * x.z() + x.x() * x.x(),
          x.x() * x.y() * x.z()};
}
Mat3d smoothJ(const Vec3d& x) {
  Mat3d j;
  const double e = std::exp(0.3 * x.y());
  j << std::cos(x.x()) * std::cos(x.y()), -std::sin(x.x()) * std::sin(x.y()), x.z(),  //
      2.0 * x.x(), 0.3 * e * x.z(), e,                                                  //
      x.y() * x.z(), x.x() * x.z(), x.x() * x.y();
  return j;
}

Mat3d generalLinear() {
  Mat3d j;
  j << 0.7, -2.0, 1.0, 2.0, -0.3, 0.4, -0.5, 1.2, 0.6;  // not traceless, not normal
  return j;
}

TEST(HexShape, PartitionOfUnityAndCorners) {
  const Vec3d xi(0.3, 0.7, 0.2);
  const auto n = hexShape(xi);
  double sum = 0.0;
  for (double v : n) sum += v;
  EXPECT_NEAR(sum, 1.0, 1e-15);
  const auto dn = hexShapeDerivatives(xi);
  Vec3d dsum = Vec3d::Zero();
  for (const Vec3d& d : dn) dsum += d;
  EXPECT_LT(dsum.norm(), 1e-15);
  for (std::size_t c = 0; c < 8; ++c) {
    const auto& p = mesh::kHexCorner[c];
    const auto nc = hexShape(Vec3d(p[0], p[1], p[2]));
    for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(nc[i], i == c ? 1.0 : 0.0);
  }
}

TEST(HexShape, CornerEdgeDifferencesEqualShapeDerivatives) {
  std::array<Vec3d, 8> x;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  for (std::size_t i = 0; i < 8; ++i)
    x[i] = Vec3d(mesh::kHexCorner[i][0], mesh::kHexCorner[i][1], mesh::kHexCorner[i][2]) +
           Vec3d(jitter(rng), jitter(rng), jitter(rng));
  for (int c = 0; c < 8; ++c) {
    const auto& p = mesh::kHexCorner[static_cast<std::size_t>(c)];
    const Mat3d full = hexParametricGradient(x, hexShapeDerivatives(Vec3d(p[0], p[1], p[2])));
    EXPECT_LT((full - hexCornerParametricGradient(x, c)).norm(), 1e-14) << "corner " << c;
  }
}

TEST(Gradient, CornerGradientIsExactForLinearFieldOnDistortedHex) {
  // A non-affine hex (no face is planar), in double precision: every corner returns J to round-off.
  const std::array<Vec3d, 8> x{Vec3d(0, 0, 0),        Vec3d(1.3, 0.1, -0.1), Vec3d(1.1, 0.9, 0.2), Vec3d(-0.2, 1.2, 0.1),
                               Vec3d(0.1, -0.1, 1.0), Vec3d(1.0, 0.2, 1.4),  Vec3d(1.4, 1.3, 0.9), Vec3d(0.2, 0.8, 1.1)};
  const Mat3d j0 = generalLinear();
  const Vec3d b(0.3, -1.0, 2.0);
  std::array<Vec3d, 8> u;
  for (std::size_t i = 0; i < 8; ++i) u[i] = j0 * x[i] + b;
  for (int c = 0; c < 8; ++c) {
    double det = 0.0;
    const Mat3d j = cornerGradient(x, u, c, det);
    EXPECT_GT(det, 0.0);
    EXPECT_LT((j - j0).norm(), 1e-13) << "corner " << c;
  }
}

TEST(Gradient, ExactForLinearFieldOnRandomlyDistortedMesh) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-0.06, 0.06);  // 1/4 of the cell size 0.25
  mesh::HexMesh m = structuredMesh(4, 4, 4, [](double s, double t, double w) { return Vec3d(s, t, w); });
  for (Vec3f& p : m.points) p += Vec3d(jitter(rng), jitter(rng), jitter(rng)).cast<float>();
  for (std::size_t c = 0; c < m.cellCount(); ++c) ASSERT_GT(mesh::minScaledCornerJacobian(m, static_cast<mesh::CellId>(c)), 0.05);
  const Mat3d j0 = generalLinear();
  addVelocity(m, [&](const Vec3d& x) { return Vec3d(j0 * x + Vec3d(0.3, -1.0, 2.0)); });
  const GradientResult g = computeVelocityGradient(m);
  EXPECT_EQ(g.gradient.name, "velocity_gradient");
  ASSERT_EQ(g.gradient.values.size(), m.nodeCount() * 9);
  EXPECT_EQ(g.nodesWithoutValidCorner, 0u);
  // The only error is the float storage of u (~6e-8 |u| <= 2e-7) divided by an edge (>= 0.13).
  double worst = 0.0;
  for (std::size_t n = 0; n < m.nodeCount(); ++n) worst = std::max(worst, (gradientAt(g.gradient, n) - j0).cwiseAbs().maxCoeff());
  EXPECT_LT(worst, 1e-5);
}

/// Max |J_h - J| over interior nodes of the twisted annulus at resolution n x 2n x n/2.
double interiorError(int n) {
  const int nx = n, ny = 2 * n, nz = n / 2;
  mesh::HexMesh m = structuredMesh(nx, ny, nz, twistedAnnulus);
  addVelocity(m, smoothU);
  const GradientResult g = computeVelocityGradient(m);
  double worst = 0.0;
  for (int k = 1; k < nz; ++k)
    for (int j = 1; j < ny; ++j)
      for (int i = 1; i < nx; ++i) {
        const auto node = static_cast<std::size_t>((k * (ny + 1) + j) * (nx + 1) + i);
        const Mat3d exact = smoothJ(m.points[node].cast<double>());
        worst = std::max(worst, (gradientAt(g.gradient, node) - exact).cwiseAbs().maxCoeff());
      }
  return worst;
}

TEST(Gradient, SecondOrderOnSmoothCurvedMesh) {
  // Refinement 8 -> 16 -> 32 (up to 36k nodes). The order approaches 2 from below (1.70, then
  // 1.86): the coarse levels still carry visible higher-order terms.
  const std::array<int, 3> levels{8, 16, 32};
  std::array<double, 3> error{};
  for (std::size_t l = 0; l < levels.size(); ++l) error[l] = interiorError(levels[l]);
  for (std::size_t l = 1; l < levels.size(); ++l) {
    const double order = std::log2(error[l - 1] / error[l]);
    RecordProperty("order_" + std::to_string(levels[l]), std::to_string(order));
    std::printf("n=%d max interior error %.3e observed order %.3f\n", levels[l], error[l], order);
    if (l == levels.size() - 1) {
      EXPECT_GE(order, 1.8) << "between n=" << levels[l - 1] << " and n=" << levels[l];
    }
  }
  EXPECT_LT(error[2], 2e-3);
}

TEST(Gradient, SameBitsForOneAndTwoThreads) {
  mesh::HexMesh m = structuredMesh(8, 16, 8, twistedAnnulus);
  addVelocity(m, smoothU);
  std::vector<float> one;
  std::vector<float> two;
  {
    ThreadLimit limit(1);
    one = computeNodalGradient(m, *m.pointData.find("velocity"), 256).gradient.values;
  }
  {
    ThreadLimit limit(2);
    two = computeNodalGradient(m, *m.pointData.find("velocity"), 256).gradient.values;
  }
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(float)), 0);
}

// The node-to-corner table is built for one range of nodes at a time; the split must neither
// lose nor reorder a node's corners. 16 x 32 x 16 cells: 9,537 nodes in three blocks of the
// table's cell ranges. With the cells in a random order every slab reads nearly all cells, and
// the sum of a node runs in another order, so that result agrees with the ordered one only to
// rounding.
TEST(Gradient, SameBitsForAnySlabSize) {
  mesh::HexMesh ordered = structuredMesh(16, 32, 16, twistedAnnulus);
  addVelocity(ordered, smoothU);
  mesh::HexMesh shuffled = ordered;
  std::shuffle(shuffled.cells.begin(), shuffled.cells.end(), std::mt19937_64(3));
  std::vector<float> reference[2];
  for (int which = 0; which < 2; ++which) {
    const mesh::HexMesh& m = which == 0 ? ordered : shuffled;
    const mesh::DataArray& u = *m.pointData.find("velocity");
    reference[which] = computeNodalGradient(m, u).gradient.values;  // One slab: 2^22 corners at least.
    for (const std::uint64_t cornersPerSlab : {1u, 37u, 5000u, 40000u}) {
      ThreadLimit limit(2);
      const std::vector<float> split = computeNodalGradient(m, u, 64, cornersPerSlab).gradient.values;
      ASSERT_EQ(split.size(), reference[which].size());
      EXPECT_EQ(std::memcmp(split.data(), reference[which].data(), split.size() * sizeof(float)), 0)
          << (which == 0 ? "ordered" : "shuffled") << " cells, " << cornersPerSlab << " corners per slab";
    }
  }
  double worst = 0.0;
  for (std::size_t i = 0; i < reference[0].size(); ++i)
    worst = std::max(worst, double(std::abs(reference[0][i] - reference[1][i])) / (1.0 + double(std::abs(reference[0][i]))));
  EXPECT_LT(worst, 4e-7);  // A float rounding of the same value, not a lost or extra corner.
}

// A cell that repeats a node (a hexahedron collapsed along an edge, as some meshers write
// prisms) lists that node at two corners, both collapsed (det = 0) and skipped; the node's other
// cells and the collapsed cell's other corners still count, and a linear field is reproduced
// exactly at every node.
TEST(Gradient, RepeatedNodeInACellKeepsLinearFieldsExact) {
  mesh::HexMesh m = structuredMesh(2, 2, 1, [](double s, double t, double w) { return Vec3d(s, t + 0.2 * s, w); });
  mesh::Hex& collapsed = m.cells[0];
  collapsed[5] = collapsed[6];  // Top edge 5-6 collapsed onto the centre node, shared by all four cells.
  const Mat3d j0 = generalLinear();
  addVelocity(m, [&](const Vec3d& x) { return Vec3d(j0 * x + Vec3d(1.0, 0.5, -2.0)); });
  const GradientResult g = computeVelocityGradient(m);
  std::size_t used = 0;
  for (std::size_t n = 0; n < m.nodeCount(); ++n) {
    const bool inSomeCell = std::any_of(m.cells.begin(), m.cells.end(), [&](const mesh::Hex& h) {
      return std::find(h.begin(), h.end(), mesh::NodeId(n)) != h.end();
    });
    if (!inSomeCell) continue;
    ++used;
    EXPECT_LT((gradientAt(g.gradient, n) - j0).cwiseAbs().maxCoeff(), 2e-5) << "node " << n;
  }
  EXPECT_EQ(used, m.nodeCount());  // The collapsed cell's old node 5 is still in cell 1.
  EXPECT_EQ(std::count(collapsed.begin(), collapsed.end(), collapsed[6]), 2);
  EXPECT_EQ(g.nodesWithoutValidCorner, 0u);
}

TEST(Gradient, TakesGradientFromMeshArray) {
  mesh::HexMesh m = structuredMesh(2, 2, 2, [](double s, double t, double w) { return Vec3d(s, t, w); });
  mesh::DataArray given{"grad", 9, {}, ScalarType::Float64};
  for (std::size_t n = 0; n < m.nodeCount(); ++n)
    for (int k = 0; k < 9; ++k) given.values.push_back(float(n) + 0.1f * float(k));
  m.pointData.add(given);
  GradientOptions options;
  options.gradientArray = "grad";
  const GradientResult g = computeVelocityGradient(m, options);
  EXPECT_EQ(g.gradient.name, "velocity_gradient");
  EXPECT_EQ(g.gradient.values, given.values);
  EXPECT_EQ(gradientAt(g.gradient, 5)(1, 2), double(5.0f + 0.5f));  // row-major: J_12 is component 5
}

TEST(Gradient, RejectsMissingOrMalformedArrays) {
  mesh::HexMesh m = structuredMesh(1, 1, 1, [](double s, double t, double w) { return Vec3d(s, t, w); });
  GradientOptions options;
  options.source = "flow.vtu";
  try {
    computeVelocityGradient(m, options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "flow.vtu: velocity array: no 3-component point or cell array to use as the velocity; the mesh has "
                 "no point or cell arrays");
  }
  m.pointData.add({"grad", 3, std::vector<float>(24, 0.0f), ScalarType::Float32});
  options.gradientArray = "grad";
  try {
    computeVelocityGradient(m, options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "flow.vtu: point array 'grad': has 3 components, expected 9");
  }
  options.gradientArray.clear();
  options.velocityArray = "grad";
  m.pointData.find("grad")->values.resize(9);
  try {
    computeVelocityGradient(m, options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "flow.vtu: point array 'grad': has 3 tuples for 8 nodes");
  }
}

TEST(Gradient, SkipsInvertedCornersAndCountsOrphanNodes) {
  mesh::HexMesh m = structuredMesh(2, 1, 1, [](double s, double t, double w) { return Vec3d(2.0 * s, t, w); });
  mesh::Hex& bad = m.cells[1];  // turn cell 1 inside out: swap its bottom and top quads
  for (std::size_t k = 0; k < 4; ++k) std::swap(bad[k], bad[k + 4]);
  m.points.push_back(Vec3f(5, 5, 5));  // a node no cell uses
  addVelocity(m, [](const Vec3d& x) { return Vec3d(x.y(), 0.0, 0.0); });
  const GradientResult g = computeVelocityGradient(m);
  // Nodes 2, 5, 8, 11 (x = 2) belong to the inverted cell only; node 12 to no cell.
  EXPECT_EQ(g.nodesWithoutValidCorner, 5u);
  EXPECT_EQ(gradientAt(g.gradient, 12), Mat3d::Zero());
  EXPECT_EQ(gradientAt(g.gradient, 2), Mat3d::Zero());
  for (std::size_t n : {0u, 1u, 4u}) EXPECT_NEAR(gradientAt(g.gradient, n)(0, 1), 1.0, 1e-6) << n;
}

}  // namespace
}  // namespace vrf::field

// The weighting of the corner gradients (docs/model.md §2.5: weighted by the corner Jacobian
// determinant), on a graded row of two cells where the corners disagree: cells [0,1] and [1,3]
// in x (unit in y and z), u = (x^2, 0, 0). At the shared nodes x = 1 the corner gradients are
// du/dx = (1 - 0) / 1 = 1 and (9 - 1) / 2 = 4, with determinants 1 and 2, so the nodal value is
// (1·1 + 4·2) / 3 = 3 (an unweighted mean would give 2.5; the exact derivative is 2).
namespace vrf::field {
namespace {

TEST(GradientWeights, CornerGradientsAreWeightedByTheirJacobian) {
  mesh::HexMesh m = structuredMesh(2, 1, 1, [](double s, double t, double w) { return Vec3d(s + 2.0 * s * s, t, w); });
  addVelocity(m, [](const Vec3d& x) { return Vec3d(x.x() * x.x(), 0.0, 0.0); });
  const GradientResult result = computeNodalGradient(m, *m.pointData.find("velocity"));
  int shared = 0;
  for (std::size_t n = 0; n < m.nodeCount(); ++n) {
    if (m.points[n].x() != 1.0f) continue;
    ++shared;
    EXPECT_NEAR(result.gradient.values[n * 9 + 0], 3.0, 1e-6) << "node " << n;
    for (std::size_t k = 1; k < 9; ++k) EXPECT_NEAR(result.gradient.values[n * 9 + k], 0.0, 1e-6) << "node " << n;
  }
  EXPECT_EQ(shared, 4);
}

}  // namespace
}  // namespace vrf::field
