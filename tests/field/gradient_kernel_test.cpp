// The nodal gradient's AVX2 kernel (src/field/gradient_kernel_avx2.cpp) against the portable
// two-lane code it replaces where the CPU has AVX2: bitwise the same gradient and the same count
// of nodes without a valid corner, on meshes that reach every branch of the sum (odd and even
// corner counts, inverted, collapsed and repeated-node cells, non-finite velocities, unused
// nodes, the last node of the arrays, shuffled cells, several slabs), for one and two threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "support/test_meshes.h"
#include "vrf/core/parallel.h"
#include "vrf/field/gradient.h"

namespace vrf::field {
namespace {

using test::structuredMesh;

Vec3d twistedAnnulus(double s, double t, double w) {
  const double r = 1.0 + s;
  const double theta = 0.5 * std::numbers::pi * t + 0.3 * w * s;
  return {r * std::cos(theta), r * std::sin(theta), 0.5 * w + 0.05 * std::sin(std::numbers::pi * s)};
}

/// A smooth velocity at the stored node positions, jittered so that no two corners agree.
void addVelocity(mesh::HexMesh& m, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<float> jitter(-1e-3f, 1e-3f);
  mesh::DataArray a{"velocity", 3, {}, ScalarType::Float32};
  for (const Vec3f& p : m.points) {
    const Vec3d x = p.cast<double>();
    a.values.insert(a.values.end(), {float(std::sin(x.x()) * std::cos(x.y())) + jitter(random),
                                     float(std::exp(0.3 * x.y()) * x.z()) + jitter(random),
                                     float(x.x() * x.y() * x.z()) + jitter(random)});
  }
  m.pointData.add(std::move(a));
}

/// Both kernels on `m` (grain and slab size as given), compared bit for bit.
void expectSameBits(const mesh::HexMesh& m, std::size_t grain, std::uint64_t cornersPerSlab, const std::string& what) {
  const mesh::DataArray& u = *m.pointData.find("velocity");
  for (const int threads : {1, 2}) {
    ThreadLimit limit(threads);
    const GradientResult portable = computeNodalGradient(m, u, grain, cornersPerSlab, GradientKernel::Portable);
    const GradientResult avx2 = computeNodalGradient(m, u, grain, cornersPerSlab, GradientKernel::Avx2);
    ASSERT_EQ(portable.gradient.values.size(), avx2.gradient.values.size()) << what;
    EXPECT_EQ(portable.nodesWithoutValidCorner, avx2.nodesWithoutValidCorner) << what;
    std::size_t differing = 0;
    std::size_t first = 0;
    for (std::size_t i = 0; i < portable.gradient.values.size(); ++i)
      if (std::memcmp(&portable.gradient.values[i], &avx2.gradient.values[i], sizeof(float)) != 0 && differing++ == 0)
        first = i;
    EXPECT_EQ(differing, 0u) << what << ", " << threads << " thread(s): first at value " << first << " ("
                             << portable.gradient.values[first] << " vs " << avx2.gradient.values[first] << ")";
  }
}

class GradientKernel : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!gradientAvx2Available()) GTEST_SKIP() << "this CPU or build has no AVX2 gradient kernel";
  }
};

TEST_F(GradientKernel, Avx2SameBitsAsPortableOnACurvedMesh) {
  mesh::HexMesh m = structuredMesh(12, 20, 9, twistedAnnulus);
  addVelocity(m, 1);
  // The boundary nodes have 1, 2 or 4 corners, the interior ones 8: odd and even counts.
  expectSameBits(m, 1u << 13, 0, "one slab");
  expectSameBits(m, 37, 501, "many slabs, small chunks");
}

TEST_F(GradientKernel, Avx2SameBitsAsPortableOnShuffledCells) {
  mesh::HexMesh m = structuredMesh(10, 12, 8, twistedAnnulus);
  std::shuffle(m.cells.begin(), m.cells.end(), std::mt19937_64(5));
  addVelocity(m, 2);
  expectSameBits(m, 64, 3000, "shuffled cells");
}

TEST_F(GradientKernel, Avx2SameBitsAsPortableOnDefectiveCells) {
  mesh::HexMesh m = structuredMesh(6, 7, 5, twistedAnnulus);
  std::mt19937_64 random(7);
  std::uniform_int_distribution<std::size_t> pickCell(0, m.cells.size() - 1);
  for (int i = 0; i < 12; ++i) {  // inverted: bottom and top quads swapped
    mesh::Hex& cell = m.cells[pickCell(random)];
    for (std::size_t k = 0; k < 4; ++k) std::swap(cell[k], cell[k + 4]);
  }
  for (int i = 0; i < 12; ++i) {  // collapsed along an edge: a node repeated (det 0 at two corners)
    mesh::Hex& cell = m.cells[pickCell(random)];
    cell[1] = cell[0];
  }
  for (int i = 0; i < 6; ++i) {  // fully collapsed: every corner det 0
    mesh::Hex& cell = m.cells[pickCell(random)];
    cell.fill(cell[3]);
  }
  m.points.push_back(Vec3f(9, 9, 9));  // unused, and the last node: J stays 0
  addVelocity(m, 3);
  // Non-finite velocities: NaN and infinite terms from valid corners reach the sums as they are.
  std::vector<float>& u = m.pointData.find("velocity")->values;
  u[3 * 17] = std::numeric_limits<float>::quiet_NaN();
  u[3 * 40 + 1] = std::numeric_limits<float>::infinity();
  u[3 * 41 + 2] = -std::numeric_limits<float>::infinity();
  expectSameBits(m, 16, 200, "inverted, collapsed, non-finite");
}

TEST_F(GradientKernel, Avx2SameBitsAsPortableWhenTheLastNodeIsUsed) {
  // The kernel's masked loads read exactly a node's 12 bytes: the last node of the arrays, used
  // by the last cell, sits at the end of both allocations.
  mesh::HexMesh m = structuredMesh(3, 2, 2, twistedAnnulus);
  addVelocity(m, 4);
  m.points.shrink_to_fit();
  ASSERT_EQ(m.cells.back()[6], m.points.size() - 1);
  expectSameBits(m, 1, 1, "last node used");
}

}  // namespace
}  // namespace vrf::field
