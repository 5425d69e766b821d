// Placement of the orientation model (docs/model.md §2.5): per sample (interpolate J, then
// classify) is continuous across a case boundary; per node (classify at nodes, take the dominant
// state) jumps there. Plus the renderer-facing OrientationField on both placements.
#include "vrf/orientation/orientation_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>

#include "support/test_meshes.h"
#include "vrf/field/gradient.h"
#include "vrf/field/hex_shape.h"

namespace vrf::orientation {
namespace {

using test::structuredMesh;

/// L4 of docs/model.md §4.1 with omega = 1: case 2 for alpha < 0, case 3 for alpha > 0.
Mat3d vortex(double alpha) {
  Mat3d j;
  j << -alpha / 2, -1.0, 0.0, 1.0, -alpha / 2, 0.0, 0.0, 0.0, alpha;
  return j;
}

mesh::DataArray gradientArray(const mesh::HexMesh& m, const std::function<Mat3d(const Vec3d&)>& j) {
  mesh::DataArray a{std::string(field::kVelocityGradientName), 9, {}, ScalarType::Float32};
  for (const Vec3f& p : m.points) {
    const Mat3d g = j(p.cast<double>());
    for (Eigen::Index r = 0; r < 3; ++r)
      for (Eigen::Index c = 0; c < 3; ++c) a.values.push_back(float(g(r, c)));
  }
  return a;
}

/// Response P(x^) at `samples` points along the centre line of a row of 8 cells on [0,1] x
/// [0,0.1]^2 whose nodal J crosses the case 2 / case 3 boundary at x = 0.53.
std::vector<double> responseAlongLine(Placement placement, int samples) {
  const mesh::HexMesh m = structuredMesh(8, 1, 1, [](double s, double t, double w) { return Vec3d(s, 0.1 * t, 0.1 * w); });
  const mesh::DataArray g = gradientArray(m, [](const Vec3d& x) { return vortex(2.0 * (x.x() - 0.53)); });
  OrientationConfig config;
  config.method = Method::Eigen;
  config.placement = placement;
  const OrientationField field(g, nullptr, config);
  std::vector<double> out;
  for (int k = 0; k < samples; ++k) {
    const double x = (k + 0.5) / samples;
    const int cell = std::min(7, static_cast<int>(8.0 * x));
    const auto w = field::hexShape(Vec3d(8.0 * x - cell, 0.5, 0.5));
    out.push_back(response(field.evaluate(m.cells[static_cast<std::size_t>(cell)], w), Vec3d::UnitX()));
  }
  return out;
}

double maxJump(const std::vector<double>& v) {
  double worst = 0.0;
  for (std::size_t k = 1; k < v.size(); ++k) worst = std::max(worst, std::abs(v[k] - v[k - 1]));
  return worst;
}

TEST(Placement, PerSampleIsContinuousAcrossCaseBoundaryPerNodeIsNot) {
  const std::vector<double> sample = responseAlongLine(Placement::Sample, 2000);
  const std::vector<double> node = responseAlongLine(Placement::Node, 2000);
  // Far from the boundary both see the pure states: ORIENTED(z^) gives 0, TUMBLING(z^) gives 2/pi.
  EXPECT_NEAR(sample.front(), 0.0, 1e-6);
  EXPECT_NEAR(sample.back(), 2.0 / std::numbers::pi, 1e-6);
  EXPECT_NEAR(node.front(), 0.0, 1e-6);
  EXPECT_NEAR(node.back(), 2.0 / std::numbers::pi, 1e-6);
  // Per sample: w3 = smoothstep over |alpha| < 0.05, alpha' = 2, dx = 1/2000 -> jump <= 0.0096.
  const double jumpSample = maxJump(sample);
  const double jumpNode = maxJump(node);
  std::printf("max neighbour jump: per sample %.4f, per node %.4f\n", jumpSample, jumpNode);
  EXPECT_LT(jumpSample, 0.01);
  EXPECT_GT(jumpNode, 0.6);  // the dominant kind flips inside cell 4: a jump of the full 2/pi
  // Doubling the sampling halves the per-sample jump (Lipschitz), the per-node one stays.
  EXPECT_LT(maxJump(responseAlongLine(Placement::Sample, 4000)), 0.55 * jumpSample);
  EXPECT_GT(maxJump(responseAlongLine(Placement::Node, 4000)), 0.6);
}

TEST(Placement, NodeStatesInterpolateSignFree) {
  std::array<OrientationState, 8> nodes;
  const Vec3d n = Vec3d(0.6, 0.0, 0.8);
  for (std::size_t i = 0; i < 8; ++i) nodes[i] = OrientationState::oriented(i % 2 ? Vec3d(-n) : n, 1.0);
  const auto w = field::hexShape(Vec3d(0.3, 0.6, 0.2));
  const OrientationState s = sampleFromNodeStates(nodes, w);
  EXPECT_NEAR(std::abs(s.normal.dot(n)), 1.0, 1e-12);  // a signed average would nearly cancel
  EXPECT_EQ(s.wOriented, 1.0);
  // Mostly isotropic nodes win over one oriented node.
  for (std::size_t i = 1; i < 8; ++i) nodes[i] = OrientationState::iso();
  EXPECT_EQ(sampleFromNodeStates(nodes, w).flakeCase, FlakeCase::Iso);
}

TEST(Placement, TensorMethodPerSampleOnLinearField) {
  // Affine cells reproduce linear u and constant J exactly, so the sample state equals the
  // point state of the exact field.
  const mesh::HexMesh m = structuredMesh(2, 2, 2, [](double s, double t, double w) { return Vec3d(s, t, 2.0 * w); });
  Mat3d j0;
  j0 << 0.2, 1.0, 0.0, -0.3, 0.1, 0.5, 0.0, 0.4, -0.3;
  const Vec3d b(1.0, 0.5, -0.2);
  mesh::DataArray u{"velocity", 3, {}, ScalarType::Float32};
  for (const Vec3f& p : m.points) {
    const Vec3d v = j0 * p.cast<double>() + b;
    u.values.insert(u.values.end(), {float(v.x()), float(v.y()), float(v.z())});
  }
  const mesh::DataArray g = gradientArray(m, [&](const Vec3d&) { return j0; });
  OrientationConfig config;
  config.method = Method::Tensor;
  config = calibrate(config, measureScales(g, &u));
  const OrientationField field(g, &u, config);
  const Vec3d xi(0.3, 0.8, 0.45);
  const Vec3d x = Vec3d(0.5 * xi.x(), 0.5 * xi.y(), xi.z());  // in cell 0 (extent 0.5 x 0.5 x 1)
  const OrientationState s = field.evaluate(m.cells[0], field::hexShape(xi));
  const OrientationState expected = tensorState(j0, j0 * x + b, config.tensor);
  EXPECT_LT((s.normal - expected.normal).norm(), 1e-6);
  EXPECT_NEAR(s.wOriented, expected.wOriented, 1e-9);
  // Calibration: U_ref = max |u| over the nodes, s0 = 1e-3 max |n| (n is the same at all nodes
  // only if u^ is, so compare with the node maximum).
  double uMax = 0.0, nMax = 0.0;
  for (std::size_t k = 0; k < m.nodeCount(); ++k) {
    uMax = std::max(uMax, field::vectorAt(u, k).norm());
    nMax = std::max(nMax, tensorNormal(field::gradientAt(g, k), field::vectorAt(u, k)).norm());
  }
  EXPECT_EQ(config.tensor.uRef, uMax);
  EXPECT_EQ(config.tensor.s0, 1e-3 * nMax);
}

}  // namespace
}  // namespace vrf::orientation
