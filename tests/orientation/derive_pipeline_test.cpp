// The derive pipeline: gradient -> orientation -> clip / threshold, and the arrays it writes.
#include "vrf/orientation/derive_pipeline.h"

#include <gtest/gtest.h>

#include <functional>

#include "vrf/core/error.h"

namespace vrf::orientation {
namespace {

/// Unit-cube mesh of n^3 cells with point array "velocity" = u(x).
mesh::HexMesh boxMesh(int n, const std::function<Vec3d(const Vec3d&)>& u) {
  mesh::HexMesh m;
  const auto id = [n](int i, int j, int k) { return static_cast<mesh::NodeId>((k * (n + 1) + j) * (n + 1) + i); };
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) m.points.push_back(Vec3f(float(i) / float(n), float(j) / float(n), float(k) / float(n)));
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        m.cells.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                           id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
  mesh::DataArray v{"velocity", 3, {}, ScalarType::Float32};
  for (const Vec3f& p : m.points) {
    const Vec3d x = u(p.cast<double>());
    v.values.insert(v.values.end(), {float(x.x()), float(x.y()), float(x.z())});
  }
  m.pointData.add(std::move(v));
  return m;
}

Mat3d l5() {
  Mat3d j;
  j << -0.3, -2, 1, 2, -0.3, 0, 0, 0, 0.6;
  return j;
}

const mesh::DataArray& array(const mesh::HexMesh& m, std::string_view name) {
  const mesh::DataArray* a = m.pointData.find(name);
  if (!a) throw std::runtime_error("missing array " + std::string(name));
  return *a;
}

TEST(DerivePipeline, EigenMethodArraysOnLinearField) {
  const mesh::HexMesh input = boxMesh(4, [](const Vec3d& x) { return Vec3d(l5() * x + Vec3d(0.1, 0.2, 0.3)); });
  DeriveOptions options;
  options.orientation.method = Method::Eigen;
  options.derived = field::parseDerivedSelection("strain6,vorticity,q,speed", "test");
  const DeriveResult r = deriveMesh(input, options);
  const mesh::HexMesh& m = r.mesh;
  EXPECT_EQ(m.nodeCount(), 125u);
  EXPECT_EQ(r.caseCounts, (std::array<std::uint64_t, 4>{0, 0, 0, 125}));
  EXPECT_EQ(r.cellsRemoved, 0u);
  for (const char* name : {"velocity", "velocity_gradient", "vrf_normal", "vrf_axis", "vrf_case", "vrf_weights",
                           "strain_rate", "vorticity", "q_criterion", "speed"})
    EXPECT_NE(m.pointData.find(name), nullptr) << name;
  EXPECT_EQ(array(m, "velocity_gradient").components, 9);
  EXPECT_EQ(array(m, "strain_rate").components, 6);
  const Vec3d axis(0.1702, 0.3783, 0.9099);
  for (std::size_t n = 0; n < m.nodeCount(); ++n) {
    EXPECT_LT((field::gradientAt(array(m, "velocity_gradient"), n) - l5()).cwiseAbs().maxCoeff(), 2e-5);
    EXPECT_EQ(array(m, "vrf_case").at(n, 0), 3.0f);
    EXPECT_LT((field::vectorAt(array(m, "vrf_axis"), n) - axis).norm(), 2e-4);
    EXPECT_NEAR(std::abs(array(m, "vrf_normal").at(n, 2)), 1.0, 1e-5);
    // lambda_r / nu = 0.3 > tau: fully tumbling.
    EXPECT_EQ(array(m, "vrf_weights").at(n, 1), 1.0f);
    EXPECT_LT((field::vectorAt(array(m, "vorticity"), n) - Vec3d(0, 1, 4)).norm(), 2e-5);
  }
  EXPECT_EQ(r.config.eigen.sRef, r.scales.sMax);
  EXPECT_NEAR(r.scales.sMax, l5().norm(), 1e-4);  // l5 is traceless
}

TEST(DerivePipeline, TensorMethodOnShearFlow) {
  const mesh::HexMesh input = boxMesh(3, [](const Vec3d& x) { return Vec3d(1.0 + 2.0 * x.y(), 0.0, 0.0); });
  DeriveOptions options;  // tensor method by default
  const DeriveResult r = deriveMesh(input, options);
  EXPECT_EQ(r.caseCounts[1], input.nodeCount());
  EXPECT_NEAR(r.scales.nMax, 2.0, 1e-5);
  EXPECT_DOUBLE_EQ(r.config.tensor.s0, 1e-3 * r.scales.nMax);
  EXPECT_DOUBLE_EQ(r.config.tensor.uRef, 3.0);
  for (std::size_t n = 0; n < r.mesh.nodeCount(); ++n) {
    EXPECT_LT((field::vectorAt(array(r.mesh, "vrf_normal"), n) - Vec3d::UnitY()).norm(), 1e-6);
    EXPECT_EQ(field::vectorAt(array(r.mesh, "vrf_axis"), n), Vec3d::Zero());
    EXPECT_NEAR(array(r.mesh, "vrf_weights").at(n, 0), 4.0 / (4.0 + 4e-6), 1e-6);
  }
}

TEST(DerivePipeline, ClipAndThreshold) {
  const mesh::HexMesh input = boxMesh(4, [](const Vec3d& x) { return Vec3d(l5() * x); });
  DeriveOptions options;
  options.orientation.method = Method::Eigen;
  options.planes.push_back({Vec3d(0.5, 0, 0), Vec3d(1, 0, 0)});  // keep x >= 0.5
  DeriveResult r = deriveMesh(input, options);
  EXPECT_EQ(r.mesh.cellCount(), 32u);
  EXPECT_EQ(r.mesh.nodeCount(), 75u);
  EXPECT_EQ(r.cellsRemoved, 32u);
  for (const Vec3f& p : r.mesh.points) EXPECT_GE(p.x(), 0.5f);
  for (const mesh::DataArray& a : r.mesh.pointData.arrays()) EXPECT_EQ(a.tuples(), 75u) << a.name;
  // The gradient is computed before the cut: nodes on the cut plane keep their two-sided value.
  for (std::size_t n = 0; n < r.mesh.nodeCount(); ++n)
    EXPECT_LT((field::gradientAt(array(r.mesh, "velocity_gradient"), n) - l5()).cwiseAbs().maxCoeff(), 2e-5);

  options.planes.clear();
  options.box = ClipBox{Vec3d(0, 0, 0), Vec3d(0.5, 0.5, 0.5)};
  r = deriveMesh(input, options);
  EXPECT_EQ(r.mesh.cellCount(), 8u);
  EXPECT_EQ(r.mesh.nodeCount(), 27u);

  options.box.reset();
  options.derived.speed = true;
  options.threshold = Threshold{"speed", -1, 0.0, 1.0};
  r = deriveMesh(input, options);
  ASSERT_GT(r.mesh.cellCount(), 0u);
  ASSERT_LT(r.mesh.cellCount(), 64u);
  for (std::size_t n = 0; n < r.mesh.nodeCount(); ++n) EXPECT_LE(array(r.mesh, "speed").at(n, 0), 1.0f);
  // The threshold tests all nodes of a cell: here, equivalently, cells whose far corner has |u| <= 1.
  std::size_t expected = 0;
  for (const mesh::Hex& hex : input.cells) {
    bool all = true;
    for (mesh::NodeId id : hex) all = all && (l5() * input.points[id].cast<double>()).norm() <= 1.0 + 1e-6;
    expected += all ? 1 : 0;
  }
  EXPECT_EQ(r.mesh.cellCount(), expected);
}

TEST(DerivePipeline, GivenGradientArrayNeedsNoVelocityForEigen) {
  mesh::HexMesh input = boxMesh(1, [](const Vec3d& x) { return x; });
  mesh::DataArray g{"grad", 9, {}, ScalarType::Float32};
  for (std::size_t n = 0; n < input.nodeCount(); ++n)
    for (Eigen::Index k = 0; k < 9; ++k) g.values.push_back(float(l5()(k / 3, k % 3)));
  input.pointData.remove("velocity");
  input.pointData.add(g);
  DeriveOptions options;
  options.orientation.method = Method::Eigen;
  options.gradient.gradientArray = "grad";
  const DeriveResult r = deriveMesh(input, options);
  EXPECT_EQ(r.caseCounts[3], 8u);
  options.orientation.method = Method::Tensor;  // needs u
  options.gradient.source = "in.vtu";
  try {
    deriveMesh(input, options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "in.vtu: velocity array: no 3-component point or cell array to use as the velocity; the mesh has "
                 "point 'grad' (9 components)");
  }
}

TEST(DerivePipeline, RejectsBadClipAndThreshold) {
  const mesh::HexMesh input = boxMesh(1, [](const Vec3d& x) { return x; });
  DeriveOptions options;
  options.gradient.source = "in.vtu";
  options.planes.push_back({Vec3d::Zero(), Vec3d::Zero()});
  EXPECT_THROW(deriveMesh(input, options), InputError);
  options.planes.clear();
  options.threshold = Threshold{"pressure", -1, 0.0, 1.0};
  try {
    deriveMesh(input, options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "in.vtu: threshold: no point array named 'pressure'");
  }
  options.threshold = Threshold{"velocity", 3, 0.0, 1.0};
  try {
    deriveMesh(input, options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "in.vtu: threshold 'velocity': component 3 out of range (array has 3)");
  }
}

TEST(DerivePipeline, ExtractCellsKeepsCellDataAndGlobalIds) {
  mesh::HexMesh input = boxMesh(2, [](const Vec3d& x) { return x; });
  input.cellData.add({"id", 1, {0, 1, 2, 3, 4, 5, 6, 7}, ScalarType::Int32});
  for (std::size_t n = 0; n < input.nodeCount(); ++n) input.globalNodeIds.push_back(std::int64_t(100 + n));
  const mesh::HexMesh out = extractCells(input, {0, 0, 0, 0, 0, 0, 0, 1});
  ASSERT_EQ(out.cellCount(), 1u);
  EXPECT_EQ(out.cellData.find("id")->values, std::vector<float>{7});
  EXPECT_EQ(out.nodeCount(), 8u);
  EXPECT_EQ(out.cells[0], (mesh::Hex{0, 1, 3, 2, 4, 5, 7, 6}));
  EXPECT_EQ(out.globalNodeIds.front(), 100 + 13);  // node (1,1,1) of the 3x3x3 lattice
  EXPECT_EQ(out.points[6], input.points[25]);      // node (1,2,2): survivors keep their order
}

}  // namespace
}  // namespace vrf::orientation
