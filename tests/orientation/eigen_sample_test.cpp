// The renderer's per-sample eigen state (eigen_sample.h) against the full analyses: GSL's
// nonsymmetric solver (an independent implementation) and the closed form it is reduced from, on
// random gradients over many decades and on the analytic cases of docs/model.md §2.3 and §2.6.
#include "vrf/orientation/eigen_sample.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace vrf::orientation {
namespace {

double alignment(const Vec3d& a, const Vec3d& b) { return std::abs(a.dot(b)); }

/// The angle between two unit line directions (sign-free), to first order: |a x b| = sin angle.
/// Unlike 1 - |a.b| it is linear in a small angle, so a bound on it is a bound on the angle.
double angleBetween(const Vec3d& a, const Vec3d& b) { return a.cross(b).norm(); }

Mat3d matrix(std::initializer_list<double> rowMajor) {
  Mat3d m;
  auto it = rowMajor.begin();
  for (Eigen::Index r = 0; r < 3; ++r)
    for (Eigen::Index c = 0; c < 3; ++c) m(r, c) = *it++;
  return m;
}

/// The largest difference between two states: weights, and vectors up to sign (where weighted).
double stateDifference(const OrientationState& a, const OrientationState& b) {
  double d = std::max({std::abs(a.wOriented - b.wOriented), std::abs(a.wTumbling - b.wTumbling),
                       std::abs(a.wIso - b.wIso)});
  if (a.wOriented > 0.0 || b.wOriented > 0.0) d = std::max(d, angleBetween(a.normal, b.normal));
  if (a.wTumbling > 0.0 || b.wTumbling > 0.0) d = std::max(d, angleBetween(a.axis, b.axis));
  return d;
}

TEST(EigenSampleState, AgreesWithGslAndTheClosedFormOnRandomGradients) {
  std::mt19937_64 rng(77);
  std::normal_distribution<double> gauss(0.0, 1.0);
  EigenParams p;
  p.sRef = 1.0;
  p.epsJ = 1e-2;
  int compared = 0, isoCount = 0, tumbling = 0;
  double worstGsl = 0.0, worstClosed = 0.0;
  for (int trial = 0; trial < 20000; ++trial) {
    Mat3d j;
    for (Eigen::Index k = 0; k < 9; ++k) j(k / 3, k % 3) = gauss(rng);
    j *= std::exp(3.0 * gauss(rng));  // about 3 % below eps_J S_ref: ISO
    const EigenAnalysis full = analyzeClosedForm(j);
    if (std::abs(full.delta) < 1e-4) continue;  // the case is round-off's choice there
    const OrientationState fast = eigenSampleState(j, p);
    const OrientationState viaGsl = eigenState(analyzeGsl(j), p);
    const OrientationState viaClosed = eigenState(full, p);
    ASSERT_EQ(fast.flakeCase, viaGsl.flakeCase) << trial;
    ASSERT_EQ(fast.flakeCase, viaClosed.flakeCase) << trial;
    worstGsl = std::max(worstGsl, stateDifference(fast, viaGsl));
    worstClosed = std::max(worstClosed, stateDifference(fast, viaClosed));
    ++compared;
    isoCount += fast.flakeCase == FlakeCase::Iso;
    tumbling += fast.wTumbling > 0.0;
  }
  EXPECT_GT(compared, 15000);
  EXPECT_GT(isoCount, 200);
  EXPECT_GT(tumbling, 2000);
  // Angles in radians (and weights). Both measured 9.5e-15 and 3.0e-15, the same before and after
  // the cube root, the smallest root and the null vectors were replaced (cubic_roots.h, cofactors):
  // round-off of the double analysis, far below what the images resolve (1e-6).
  EXPECT_LT(worstGsl, 1e-13);
  EXPECT_LT(worstClosed, 1e-13);
}

TEST(EigenSampleState, FloatEntriesGiveTheStateOfTheSameMatrixInDouble) {
  // The renderer passes its interpolated float gradient. The portable build must give the state
  // of the same values as a double matrix bit for bit (no float arithmetic on the way); the AVX2
  // build (fused multiply-adds) the same state to round-off.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss(0.0, 1.0);
  EigenParams p;
  p.sRef = 1.0;
  const bool avx2 = detail::eigenSampleAvx2Available();
  double worstAvx2 = 0.0;
  for (int trial = 0; trial < 20000; ++trial) {
    float entries[9];
    Mat3d j;
    for (Eigen::Index k = 0; k < 9; ++k) {
      entries[k] = static_cast<float>(gauss(rng) * std::exp(2.0 * gauss(rng)));
      j(k / 3, k % 3) = entries[k];
    }
    const std::span<const float, 9> view(entries, 9);
    const OrientationState portable = detail::eigenSampleStatePortable(view, p);
    const OrientationState fromDouble = eigenSampleState(j, p);
    ASSERT_EQ(portable.flakeCase, fromDouble.flakeCase);
    ASSERT_EQ(portable.normal, fromDouble.normal);
    ASSERT_EQ(portable.axis, fromDouble.axis);
    ASSERT_EQ(portable.wTumbling, fromDouble.wTumbling);
    if (!avx2) continue;
    const OrientationState fused = detail::eigenSampleStateAvx2(view, p);
    if (std::abs(analyzeClosedForm(j).delta) < 1e-4) continue;  // the case is round-off's choice there
    ASSERT_EQ(fused.flakeCase, portable.flakeCase) << trial;
    worstAvx2 = std::max(worstAvx2, stateDifference(fused, portable));
  }
  EXPECT_LT(worstAvx2, 1e-13);
  if (!avx2) GTEST_SKIP() << "no AVX2 + FMA on this CPU: the portable build alone was checked";
}

TEST(EigenSampleState, AnalyticCases) {
  EigenParams p;
  // Pure strain diag(2, -0.5, -1.5): normal along the most compressive axis, z.
  OrientationState s = eigenSampleState(matrix({2, 0, 0, 0, -0.5, 0, 0, 0, -1.5}), p);
  EXPECT_EQ(s.flakeCase, FlakeCase::Case1);
  EXPECT_EQ(s.wOriented, 1.0);
  EXPECT_NEAR(alignment(s.normal, Vec3d::UnitZ()), 1.0, 1e-15);
  // Simple shear u = (3 y, 0, 0), nilpotent: the long-time normal is the gradient direction y.
  s = eigenSampleState(matrix({0, 3, 0, 0, 0, 0, 0, 0, 0}), p);
  EXPECT_EQ(s.flakeCase, FlakeCase::Case1);
  EXPECT_NEAR(alignment(s.normal, Vec3d::UnitY()), 1.0, 1e-15);
  // Stretched vortex (rotation about z, stretching 0.6 along z): tumbling about z.
  s = eigenSampleState(matrix({-0.3, -2, 0, 2, -0.3, 0, 0, 0, 0.6}), p);
  EXPECT_EQ(s.flakeCase, FlakeCase::Case3);
  EXPECT_EQ(s.wTumbling, 1.0);  // lambda_r / nu = 0.6 / 2 = 0.3 > tau
  EXPECT_NEAR(alignment(s.axis, Vec3d::UnitZ()), 1.0, 1e-14);
  // Compressed vortex: case 2, oriented normal to z.
  s = eigenSampleState(matrix({0.3, -2, 0, 2, 0.3, 0, 0, 0, -0.6}), p);
  EXPECT_EQ(s.flakeCase, FlakeCase::Case2);
  EXPECT_EQ(s.wOriented, 1.0);
  EXPECT_NEAR(alignment(s.normal, Vec3d::UnitZ()), 1.0, 1e-14);
  // The trace is removed first, and the blend across Re lambda = 0 is the smoothstep of §2.6b.
  for (double ratio : {-0.2, -0.02, 0.0, 0.03, 0.2}) {
    const Mat3d j = matrix({-ratio / 2, -1, 0, 1, -ratio / 2, 0, 0, 0, ratio}) + 0.7 * Mat3d::Identity();
    const double t = std::clamp((ratio + 0.05) / 0.1, 0.0, 1.0);
    EXPECT_NEAR(eigenSampleState(j, p).wTumbling, t * t * (3 - 2 * t), 1e-12) << ratio;
  }
  // Exactly repeated eigenvalues (nodes of the toy-cases flow): Delta is zero up to round-off and
  // the rounding of the invariants decides the case; it must be the closed form's, or node images
  // change (eigen_node_toy by 0.06 when the invariants were taken in another order).
  for (const Mat3d& j : {matrix({-1.5, 0, 0, -2.75, -0.5, 0, -1.5, 0, -1.5}), matrix({-0.5, 0, 0, -3.5, -0.5, 0, -1, 0, -1.5}),
                         matrix({-0.5, 0, 0, -3.5, -0.5, 0, -0.5, 0, -1.5})}) {
    const OrientationState closed = eigenState(analyzeClosedForm(j), p);
    s = eigenSampleState(j, p);
    EXPECT_EQ(s.flakeCase, closed.flakeCase) << j;
    // A defective double root: both get the eigenvalue to ~sqrt(eps), the vector to ~1e-8.
    EXPECT_LT(s.normal.cross(closed.normal).norm(), 1e-8) << j;
  }
  // The first one's left eigenvector of the double root -1.5 is exactly x.
  EXPECT_LT(eigenSampleState(matrix({-1.5, 0, 0, -2.75, -0.5, 0, -1.5, 0, -1.5}), p).normal.cross(Vec3d::UnitX()).norm(), 1e-8);
  // ISO: a zero or pure-expansion gradient, one below eps_J S_ref, and a non-finite one.
  p.sRef = 2.0;
  p.epsJ = 1e-3;
  EXPECT_EQ(eigenSampleState(Mat3d::Zero(), p).wIso, 1.0);
  EXPECT_EQ(eigenSampleState(3.0 * Mat3d::Identity(), p).wIso, 1.0);
  EXPECT_EQ(eigenSampleState(1e-4 * matrix({2, 0, 0, 0, -0.5, 0, 0, 0, -1.5}), p).wIso, 1.0);
  EXPECT_EQ(eigenSampleState(1e-2 * matrix({2, 0, 0, 0, -0.5, 0, 0, 0, -1.5}), p).flakeCase, FlakeCase::Case1);
  EXPECT_EQ(eigenSampleState(matrix({NAN, 0, 0, 0, 0, 0, 0, 0, 0}), p).wIso, 1.0);
}

}  // namespace
}  // namespace vrf::orientation
