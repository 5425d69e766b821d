#include "vrf/field/inverse_trilinear.h"

#include <gtest/gtest.h>

#include <random>

#include "vrf/field/hex_shape.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::field {
namespace {

TEST(InverseTrilinear, RecoversParametricPointOfACurvedCell) {
  std::array<Vec3d, 8> x;
  for (std::size_t i = 0; i < 8; ++i) {
    const auto& c = mesh::kHexCorner[i];
    x[i] = Vec3d(c[0] + 0.2 * c[1] * c[2], c[1] + 0.15 * c[0], c[2] * (1.0 + 0.3 * c[0] * c[1]));
  }
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3d target(u(rng), u(rng), u(rng));
    const auto w = field::hexShape(target);
    Vec3d p = Vec3d::Zero();
    for (std::size_t i = 0; i < 8; ++i) p += w[i] * x[i];
    Vec3d xi = Vec3d::Constant(0.5);
    ASSERT_GT(inverseTrilinear(x, p, xi), 0);
    EXPECT_LT((xi - target).norm(), 1e-9);
  }
}

TEST(InverseTrilinear, ChordRefinementFromTheAffineStartMeetsTheSampleTolerance) {
  // The renderer's per-sample location: affine start from the centre, chord steps with the
  // centre's inverse Jacobian. On a mildly curved cell it converges and lands within the
  // tolerance of the exact parametric point; on a strongly curved one it may give up (-1), and
  // then full Newton (solve) still finds the point.
  for (const double bend : {0.05, 0.6}) {
    std::array<Vec3d, 8> x;
    for (std::size_t i = 0; i < 8; ++i) {
      const auto& c = mesh::kHexCorner[i];
      x[i] = Vec3d(c[0] + bend * c[1] * c[2], c[1] + 0.5 * bend * c[0], c[2] * (1.0 + bend * c[0] * c[1]));
    }
    const TrilinearMap map(x);
    Mat3d inverse = Mat3d::Zero();
    ASSERT_TRUE(map.inverseJacobian(Vec3d::Constant(0.5), inverse));
    const Vec3d centreImage = map.point(Vec3d::Constant(0.5));
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int refined = 0;
    for (int trial = 0; trial < 500; ++trial) {
      const Vec3d target(u(rng), u(rng), u(rng));
      const Vec3d p = map.point(target);
      Vec3d xi = Vec3d::Constant(0.5) + inverse * (p - centreImage);
      if (map.refine(p, xi, inverse, kSampleLocationTolerance) > 0) {
        ++refined;
        EXPECT_LT((xi - target).cwiseAbs().maxCoeff(), kSampleLocationTolerance) << "bend " << bend;
      } else {
        xi = Vec3d::Constant(0.5);
        ASSERT_GT(map.solve(p, xi), 0);
        EXPECT_LT((xi - target).norm(), 1e-9);
      }
    }
    if (bend < 0.1) {
      EXPECT_EQ(refined, 500);
    }
  }
}

}  // namespace
}  // namespace vrf::field
