#include <gtest/gtest.h>

#include <random>

#include "vrf/orientation/tensor_method.h"

namespace vrf::orientation {
namespace {

TEST(TensorStateFromFloats, AgreesWithTheDoubleMethodToFloatPrecision) {
  // The renderer's float sample path against the double tensor method on the same float data.
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  TensorParams p;
  p.uRef = 2.0;
  p.s0 = 0.05;
  for (int trial = 0; trial < 500; ++trial) {
    float j[9], v[3];
    for (float& x : j) x = 3.0f * u(rng);
    for (float& x : v) x = u(rng);
    Mat3d jd;
    jd << j[0], j[1], j[2], j[3], j[4], j[5], j[6], j[7], j[8];
    const OrientationState expected = tensorState(jd, Vec3d(v[0], v[1], v[2]), p);
    const OrientationState got = tensorStateFromFloats(j, v, p);
    ASSERT_EQ(got.flakeCase, expected.flakeCase);
    EXPECT_NEAR(got.wOriented, expected.wOriented, 1e-5);
    EXPECT_NEAR(got.wIso, expected.wIso, 1e-5);
    // The normal's sign is irrelevant, but both forms produce it from the same formula.
    EXPECT_LT((got.normal - expected.normal).cwiseAbs().maxCoeff(), 1e-5) << trial;
  }
}

TEST(TensorStateFromFloats, IsIsoForSlowFlowAndPureStretchingAlongTheFlow) {
  TensorParams p;
  p.uRef = 1.0;
  p.epsU = 1e-3;
  const float j[9] = {1, 0, 0, 0, -0.5f, 0, 0, 0, -0.5f};
  const float slow[3] = {1e-4f, 0, 0};
  EXPECT_EQ(tensorStateFromFloats(j, slow, p).flakeCase, FlakeCase::Iso);
  // u along an eigenvector of the symmetric J: D u^ is parallel to u^, so n = 0.
  const float along[3] = {0.5f, 0, 0};
  EXPECT_EQ(tensorStateFromFloats(j, along, p).flakeCase, FlakeCase::Iso);
  // Simple shear u = (y, 0, 0) at y = 1: n is along y, unit, confidence 1 with s0 = 0.
  const float shear[9] = {0, 1, 0, 0, 0, 0, 0, 0, 0};
  const float flow[3] = {1, 0, 0};
  const OrientationState s = tensorStateFromFloats(shear, flow, p);
  EXPECT_EQ(s.flakeCase, FlakeCase::Case1);
  EXPECT_NEAR(std::abs(s.normal.y()), 1.0, 1e-7);
  EXPECT_NEAR(s.wOriented, 1.0, 1e-12);
}

}  // namespace
}  // namespace vrf::orientation
