// Tensor method (docs/model.md §1): closed-form normals of simple shear, unidirectional flow,
// Couette and rotation, and the degenerate-case handling of §1.2.
#include "vrf/orientation/tensor_method.h"

#include <gtest/gtest.h>

#include <cmath>

namespace vrf::orientation {
namespace {

TEST(TensorMethod, SimpleShearNormalIsShearRateTimesY) {
  const double gamma = 2.5;
  Mat3d j = Mat3d::Zero();
  j(0, 1) = gamma;  // u = (U0 + gamma y, 0, 0)
  for (double y : {-0.3, 0.0, 0.7}) {
    const Vec3d u(1.0 + gamma * y, 0.0, 0.0);
    EXPECT_LT((tensorNormal(j, u) - gamma * Vec3d::UnitY()).norm(), 1e-15) << y;
  }
}

TEST(TensorMethod, UnidirectionalFlowNormalIsSpeedGradient) {
  // u = f(y, z) x^ with grad f = (0, 1.5, -0.8): n = grad f.
  Mat3d j = Mat3d::Zero();
  j(0, 1) = 1.5;
  j(0, 2) = -0.8;
  EXPECT_LT((tensorNormal(j, Vec3d(2.0, 0, 0)) - Vec3d(0, 1.5, -0.8)).norm(), 1e-15);
}

TEST(TensorMethod, CouetteNormalIsRadial) {
  // u = (A + B/r^2)(-y, x, 0): n = -(2B/r^2) r^ (docs/model.md §1.1).
  const double r1 = 0.875, r2 = 1.0, omega1 = 1.0;
  const double a = -omega1 * r1 * r1 / (r2 * r2 - r1 * r1), b = omega1 * r1 * r1 * r2 * r2 / (r2 * r2 - r1 * r1);
  for (double r : {0.875, 0.9, 0.95, 0.99}) {  // not R2: the outer wall is at rest, u = 0 there
    for (double theta : {0.0, 0.7, 2.5}) {
      const double x = r * std::cos(theta), y = r * std::sin(theta), r4 = r * r * r * r;
      Mat3d j;
      j << 2 * b * x * y / r4, -a + b * (y * y - x * x) / r4, 0, a + b * (y * y - x * x) / r4, -2 * b * x * y / r4, 0, 0, 0, 0;
      const Vec3d u = (a + b / (r * r)) * Vec3d(-y, x, 0);
      const Vec3d expected = -(2 * b / (r * r)) * Vec3d(std::cos(theta), std::sin(theta), 0);
      EXPECT_LT((tensorNormal(j, u) - expected).norm(), 1e-12 * expected.norm()) << r << " " << theta;
    }
  }
}

TEST(TensorMethod, RotationAndUniformFlowGiveNoNormal) {
  Mat3d rotation;
  rotation << 0, -1, 0, 1, 0, 0, 0, 0, 0;
  EXPECT_EQ(tensorNormal(rotation, Vec3d(-0.3, 0.5, 0)), Vec3d::Zero());
  EXPECT_EQ(tensorState(rotation, Vec3d(-0.3, 0.5, 0), TensorParams{}).wIso, 1.0);
  EXPECT_EQ(tensorNormal(Mat3d::Zero(), Vec3d(1, 2, 3)), Vec3d::Zero());
  // Pure strain with u on a principal axis: n = 0.
  Mat3d strain = Mat3d::Zero();
  strain.diagonal() << 1, -0.5, -0.5;
  EXPECT_EQ(tensorNormal(strain, Vec3d(3, 0, 0)), Vec3d::Zero());
}

TEST(TensorMethod, DegenerateCases) {
  Mat3d j = Mat3d::Zero();
  j(0, 1) = 2.0;
  TensorParams p;
  p.uRef = 10.0;
  p.epsU = 1e-3;
  p.s0 = 0.5;
  // |u| <= eps_u U_ref: ISO.
  EXPECT_EQ(tensorState(j, Vec3d(0.009, 0, 0), p).flakeCase, FlakeCase::Iso);
  EXPECT_EQ(tensorState(j, Vec3d::Zero(), p).wIso, 1.0);
  // Otherwise ORIENTED(n^, c) with c = |n|^2 / (|n|^2 + s0^2) = 4 / 4.25.
  const OrientationState s = tensorState(j, Vec3d(0.011, 0, 0), p);
  EXPECT_EQ(s.flakeCase, FlakeCase::Case1);
  EXPECT_LT((s.normal - Vec3d::UnitY()).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(s.wOriented, 4.0 / 4.25);
  EXPECT_DOUBLE_EQ(s.wIso, 1.0 - 4.0 / 4.25);
  EXPECT_EQ(s.wTumbling, 0.0);
  // s0 = 0 reproduces the raw formula (c = 1).
  p.s0 = 0.0;
  EXPECT_EQ(tensorState(j, Vec3d(1, 0, 0), p).wOriented, 1.0);
}

}  // namespace
}  // namespace vrf::orientation
