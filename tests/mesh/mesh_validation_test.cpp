#include "vrf/mesh/mesh_validation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "support/test_meshes.h"
#include "vrf/core/error.h"
#include "vrf/core/parallel.h"

namespace vrf::mesh {
namespace {

/// nx*ny*nz unit hexes of a structured grid: node (i, j, k) at (i, j, k).
HexMesh grid(int nx, int ny, int nz) {
  return test::structuredMesh(nx, ny, nz, [&](double s, double t, double w) { return Vec3d(s * nx, t * ny, w * nz); });
}

TEST(MeshValidation, CleanGridHasNoProblems) {
  const HexMesh mesh = grid(4, 3, 2);
  const ValidationReport report = validateMesh(mesh);
  EXPECT_TRUE(report.clean());
  EXPECT_TRUE(enforceValidation(report, ValidationPolicy::Error, "grid.vtu").empty());
}

TEST(MeshValidation, ScaledJacobianIsSizeIndependent) {
  HexMesh mesh = grid(1, 1, 1);
  for (Vec3f& p : mesh.points) p *= 1e-3f;
  EXPECT_NEAR(minScaledCornerJacobian(mesh, 0), 1.0, 1e-6);
  // A sheared parallelepiped: x += 0.5 z keeps det = 1 but the longest edge grows to sqrt(1.25).
  mesh = grid(1, 1, 1);
  for (Vec3f& p : mesh.points) p.x() += 0.5f * p.z();
  EXPECT_NEAR(minScaledCornerJacobian(mesh, 0), 1.0 / std::pow(1.25, 1.5), 1e-6);
}

TEST(MeshValidation, DetectsInvertedAndDegenerateCells) {
  HexMesh mesh = grid(3, 1, 1);
  std::swap(mesh.cells[1][0], mesh.cells[1][4]);  // mirror cell 1: inverted
  mesh.cells[2][6] = mesh.cells[2][2];             // collapse an edge of cell 2: degenerate corner
  const ValidationReport report = validateMesh(mesh);
  EXPECT_EQ(report.invertedCells, 1u);
  EXPECT_EQ(report.firstInvertedCell, 1u);
  EXPECT_EQ(report.degenerateCells, 1u);
  EXPECT_EQ(report.firstDegenerateCell, 2u);
  try {
    enforceValidation(report, ValidationPolicy::Error, "bad.vtu");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "bad.vtu: validation: 1 inverted cell(s) (negative Jacobian at a corner; first: cell 1); "
              "1 degenerate cell(s) (zero Jacobian at a corner; first: cell 2) (use --invalid=warn to "
              "load anyway)");
  }
  const auto warnings = enforceValidation(report, ValidationPolicy::Warn, "bad.vtu");
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_EQ(warnings[0], "bad.vtu: warning: 1 inverted cell(s) (negative Jacobian at a corner; first: cell 1)");
}

TEST(MeshValidation, CountsNonFiniteValuesAndFirstIndexForAnyThreadCount) {
  HexMesh mesh = grid(40, 40, 40);
  DataArray velocity{"velocity", 3, std::vector<float>(mesh.points.size() * 3, 1.0f), ScalarType::Float32};
  velocity.values[3 * 65000 + 1] = std::numeric_limits<float>::quiet_NaN();
  velocity.values[3 * 17 + 2] = std::numeric_limits<float>::infinity();
  mesh.pointData.add(velocity);
  mesh.points[60000].y() = std::numeric_limits<float>::quiet_NaN();
  for (int threads : {1, 2}) {
    ThreadLimit limit(threads);
    const ValidationReport report = validateMesh(mesh);
    EXPECT_EQ(report.nonFinitePoints, 1u);
    EXPECT_EQ(report.firstNonFinitePoint, 60000u);
    ASSERT_EQ(report.arrays.size(), 1u);
    EXPECT_EQ(report.arrays[0].nonFiniteValues, 2u);
    EXPECT_EQ(report.arrays[0].firstTuple, 17u);
  }
}

}  // namespace
}  // namespace vrf::mesh
