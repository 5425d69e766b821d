#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "vrf/accel/hex_intersect.h"

namespace vrf::accel {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Ray makeRay(const Vec3d& origin, const Vec3d& direction) {
  Ray ray;
  ray.origin = origin;
  ray.direction = direction;
  return ray;
}

TEST(ClipToBounds, ObliqueRayGetsTheIntersectionOfItsSlabs) {
  // Box [1,3] x [-1,1] x [-1,1], ray from the origin along (1, 0.5, 0): x-slab t in [1, 3],
  // y-slab [-2, 2], z parallel and inside: t in [1, 2].
  double t0 = -kInf, t1 = kInf;
  ASSERT_TRUE(clipToBounds(makeRay(Vec3d::Zero(), Vec3d(1, 0.5, 0)), Vec3d(1, -1, -1), Vec3d(3, 1, 1), t0, t1));
  EXPECT_EQ(t0, 1.0);
  EXPECT_EQ(t1, 2.0);
}

TEST(ClipToBounds, SlabsThatDoNotOverlapMiss) {
  // Along (1, 2, 0): x-slab [1, 3], y-slab [-0.5, 0.5].
  double t0 = -kInf, t1 = kInf;
  EXPECT_FALSE(clipToBounds(makeRay(Vec3d::Zero(), Vec3d(1, 2, 0)), Vec3d(1, -1, -1), Vec3d(3, 1, 1), t0, t1));
}

TEST(ClipToBounds, ParallelRayIsKeptOnTheSlabBoundaryAndDroppedOutsideIt) {
  double t0 = -kInf, t1 = kInf;
  // z = 1 exactly on the upper z bound, running along x: kept, clipped by x only.
  ASSERT_TRUE(clipToBounds(makeRay(Vec3d(0, 0, 1), Vec3d(1, 0, 0)), Vec3d(1, -1, -1), Vec3d(3, 1, 1), t0, t1));
  EXPECT_EQ(t0, 1.0);
  EXPECT_EQ(t1, 3.0);
  t0 = -kInf;
  t1 = kInf;
  EXPECT_FALSE(clipToBounds(makeRay(Vec3d(0, 0, 1.5), Vec3d(1, 0, 0)), Vec3d(1, -1, -1), Vec3d(3, 1, 1), t0, t1));
}

TEST(ClipToBounds, ClipsAnExistingRangeAndMissesBehindIt) {
  double t0 = 1.5, t1 = 2.5;
  ASSERT_TRUE(clipToBounds(makeRay(Vec3d::Zero(), Vec3d(1, 0, 0)), Vec3d(1, -1, -1), Vec3d(2, 1, 1), t0, t1));
  EXPECT_EQ(t0, 1.5);
  EXPECT_EQ(t1, 2.0);
  t0 = 2.5;
  t1 = 4.0;
  EXPECT_FALSE(clipToBounds(makeRay(Vec3d::Zero(), Vec3d(1, 0, 0)), Vec3d(1, -1, -1), Vec3d(2, 1, 1), t0, t1));
}

TEST(ClipToBounds, SlabEndsAreTheCorrectlyRoundedQuotients) {
  // (0.3 - 0) / 0.7 rounded once differs from 0.3 · (1 / 0.7) rounded twice; the renderer's
  // region clip has always used the quotient, and so does the one slab test.
  const double d = 0.7, lower = 0.3;
  ASSERT_NE(lower / d, lower * (1.0 / d));
  const Vec3d direction(d, std::sqrt(1.0 - d * d), 0.0);
  double t0 = -kInf, t1 = kInf;
  ASSERT_TRUE(clipToBounds(makeRay(Vec3d::Zero(), direction), Vec3d(lower, -100, -1), Vec3d(100, 100, 1), t0, t1));
  EXPECT_EQ(t0, lower / d);
}

}  // namespace
}  // namespace vrf::accel
