#include "vrf/field/float_trilinear_map.h"

#include <gtest/gtest.h>

#include <random>

#include "vrf/field/inverse_trilinear.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::field {
namespace {

/// A hex of size `size` at `offset`, bent by `bend` and with every node moved by up to `jitter`
/// (both relative to the size), nodes in float like a mesh's.
std::array<Vec3f, 8> cell(double size, const Vec3d& offset, double bend, double jitter, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::array<Vec3f, 8> x;
  for (std::size_t i = 0; i < 8; ++i) {
    const auto& c = mesh::kHexCorner[i];
    const Vec3d unit(c[0] + bend * c[1] * c[2] + jitter * u(rng), c[1] + 0.5 * bend * c[0] + jitter * u(rng),
                     c[2] * (1.0 + bend * c[0] * c[1]) + jitter * u(rng));
    x[i] = (offset + size * unit).cast<float>();
  }
  return x;
}

/// The float map of `x` relative to its node 0, as the renderer builds it.
FloatTrilinearMap floatMap(const std::array<Vec3f, 8>& x) {
  std::array<Lane4f, 8> local;
  for (std::size_t i = 0; i < 8; ++i) {
    const Vec3f d = x[i] - x[0];
    local[i] = Lane4f(d.x(), d.y(), d.z(), 0.0f);
  }
  FloatTrilinearMap map;
  map.assign(local);
  return map;
}

TrilinearMap doubleMap(const std::array<Vec3f, 8>& x) {
  std::array<Vec3d, 8> xd;
  for (std::size_t i = 0; i < 8; ++i) xd[i] = x[i].cast<double>();
  return TrilinearMap(xd);
}

Lane4f lanes(const Vec3d& v, const Vec3f& origin) {
  const Vec3d d = v - origin.cast<double>();
  return Lane4f(static_cast<float>(d.x()), static_cast<float>(d.y()), static_cast<float>(d.z()), 0.0f);
}

TEST(FloatTrilinearMap, NewtonFindsTheParametricPointOfASmallCellFarFromTheOrigin) {
  // A 1e-3 cell at 100: absolute float coordinates would place points only to 1e-2 of the cell;
  // relative to node 0 the map is good to the float tolerance. The truth is the double map's image.
  for (const double bend : {0.0, 0.2, 0.6}) {
    const auto x = cell(1e-3, Vec3d(100.0, -50.0, 30.0), bend, 0.05, 7);
    const FloatTrilinearMap map = floatMap(x);
    const TrilinearMap exact = doubleMap(x);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int trial = 0; trial < 300; ++trial) {
      const Vec3d target(u(rng), u(rng), u(rng));
      Lane4f xi(0.5f, 0.5f, 0.5f, 0.0f);
      Columns3f inverse;
      ASSERT_GT(map.solve(lanes(exact.point(target), x[0]), xi, inverse, 0.125f * kFloatSampleLocationTolerance), 0)
          << "bend " << bend;
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(xi[a], target[a], kFloatSampleLocationTolerance) << "bend " << bend;
    }
  }
}

TEST(FloatTrilinearMap, InverseJacobianMatchesTheDoubleMap) {
  const auto x = cell(0.01, Vec3d(1.0, 2.0, 3.0), 0.3, 0.1, 5);
  const FloatTrilinearMap map = floatMap(x);
  const TrilinearMap exact = doubleMap(x);
  const Vec3d at(0.2, 0.7, 0.4);
  Mat3d expected;
  ASSERT_TRUE(exact.inverseJacobian(at, expected));
  Columns3f inverse;
  ASSERT_TRUE(map.inverseJacobian(Lane4f(0.2f, 0.7f, 0.4f, 0.0f), inverse));
  const Lane4f* columns[3] = {&inverse.c0, &inverse.c1, &inverse.c2};
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      EXPECT_NEAR((*columns[c])[r], expected(r, c), 1e-5 * expected.cwiseAbs().maxCoeff()) << r << "," << c;
}

TEST(FloatTrilinearMap, ChordParabolaFromTheMidpointNeedsOneStepOnMildCells) {
  // The renderer's per-sample location: the anchor at a chord's midpoint, the parabola
  // xi_m + dt xi' + dt^2 xi''/2 as the start, then chord steps with the anchor's inverse. On a mild
  // cell one or two steps meet the tolerance (one on an affine cell, where the start is exact);
  // on every cell the result is within it of the truth.
  for (const double bend : {0.0, 0.05, 0.4}) {
    const auto x = cell(0.02, Vec3d(-3.0, 4.0, 0.5), bend, bend > 0.0 ? 0.03 : 0.0, 13);
    const FloatTrilinearMap map = floatMap(x);
    const TrilinearMap exact = doubleMap(x);
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> u(0.05, 0.95);
    int samples = 0, steps = 0;
    for (int chord = 0; chord < 100; ++chord) {
      const Vec3d a = exact.point(Vec3d(u(rng), u(rng), u(rng))), b = exact.point(Vec3d(u(rng), u(rng), u(rng)));
      const double length = (b - a).norm();
      const Vec3d direction = (b - a) / length;
      const Lane4f mid = lanes(0.5 * (a + b), x[0]);
      Lane4f anchor(0.5f, 0.5f, 0.5f, 0.0f);
      Columns3f inverse;
      ASSERT_GT(map.solve(mid, anchor, inverse, 0.125f * kFloatSampleLocationTolerance), 0);
      const Lane4f d(static_cast<float>(direction.x()), static_cast<float>(direction.y()),
                     static_cast<float>(direction.z()), 0.0f);
      const Lane4f tangent = inverse.apply(d);
      const Lane4f curvature = map.halfCurvature(anchor, tangent, inverse);
      for (int k = 0; k <= 4; ++k) {
        const double dt = length * (k / 4.0 - 0.5);
        const Vec3d p = 0.5 * (a + b) + dt * direction;
        Vec3d truth = Vec3d::Constant(0.5);
        ASSERT_GT(exact.solve(p, truth), 0);
        const auto df = static_cast<float>(dt);
        Lane4f xi = anchor + (tangent + curvature * df) * df;
        const int used = map.refine(mid + d * df, xi, inverse, kFloatSampleLocationTolerance);
        ASSERT_GT(used, 0) << "bend " << bend;
        ++samples;
        steps += used;
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(xi[c], truth[c], kFloatSampleLocationTolerance) << "bend " << bend;
      }
    }
    if (bend == 0.0) {
      EXPECT_EQ(steps, samples) << "affine cell: one chord step per sample";
    } else if (bend < 0.1) {
      EXPECT_LE(steps, 2 * samples) << "mild cell: at most two chord steps per sample on average";
    }
  }
}

TEST(FloatTrilinearMap, RefineReportsFailureInsteadOfDivergingOnAFoldedCell) {
  // Node 6 pulled through the cell: the chord iteration with the centre's inverse cannot converge
  // everywhere, and where it cannot it must say so (the caller then uses the double map).
  auto x = cell(1.0, Vec3d::Zero(), 0.0, 0.0, 1);
  x[6] = Vec3f(-0.8f, -0.8f, -0.8f);
  const FloatTrilinearMap map = floatMap(x);
  Columns3f inverse;
  ASSERT_TRUE(map.inverseJacobian(Lane4f(0.5f, 0.5f, 0.5f, 0.0f), inverse));
  int failures = 0;
  for (int k = 0; k < 8; ++k) {
    const float s = 0.3f + 0.1f * static_cast<float>(k);
    Lane4f xi(0.5f, 0.5f, 0.5f, 0.0f);
    const Lane4f target = map.point(Lane4f(0.95f, 0.95f, s, 0.0f));
    if (map.refine(target, xi, inverse, kFloatSampleLocationTolerance) < 0) ++failures;
  }
  EXPECT_GT(failures, 0);
}

}  // namespace
}  // namespace vrf::field
