// The readers on higher-order hexahedra that VTK 9.2's own writers wrote (ParaView 5.11's
// pvpython, tests/data/real/higher_order/make_higher_order_fixtures.py). Expected values come
// from the formulas that script was given (its maps of the parametric cube and the polynomial
// velocity), not from vrf.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "support/error_capture.h"
#include "support/temp_directory.h"
#include "vrf/accel/face_topology.h"
#include "vrf/image/image_compare.h"
#include "vrf/image/image_file.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/mesh/mesh_validation.h"
#include "vrf/render/render_job.h"
#include "vrf/render/scene.h"

namespace vrf::io {
namespace {

namespace fs = std::filesystem;
const fs::path kDir = fs::path(VRF_TEST_SOURCE_DIR) / "data" / "real" / "higher_order";

using Map = std::function<Vec3d(double, double, double)>;

/// make_higher_order_fixtures.py's maps and fields.
Map curved(double x0) {
  return [x0](double r, double s, double t) { return Vec3d(x0 + r + 0.15 * s * t, s + 0.1 * r * r, t + 0.1 * r * s); };
}
Map sheared(double x0) {
  return [x0](double r, double s, double t) {
    return Vec3d(x0 + r + 0.2 * s, 0.5 * s + 0.1 * t, 0.75 * t + 0.1 * (x0 + r));
  };
}
Vec3d velocity(const Vec3d& x) { return {x.x() * x.y(), x.y() * x.y() - x.z(), x.x() + x.z() * x.z()}; }

/// Tolerance of the files' float32 values (the legacy ASCII writer keeps 6 digits).
void expectNear(const Vec3f& actual, const Vec3d& expected, double tolerance, const std::string& what) {
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(actual[a], expected[a], tolerance * std::max(1.0, std::abs(expected[a]))) << what << " axis " << a;
}

/// Children of one cell of orders `order`, starting at `first`: child (a, b, c), i fastest, has
/// its corner n at map((a + dx_n) / p, (b + dy_n) / q, (c + dz_n) / r).
void expectChildren(const mesh::HexMesh& m, std::size_t first, const std::array<int, 3>& order, const Map& map,
                    double tolerance, const std::string& what) {
  std::size_t cell = first;
  for (int c = 0; c < order[2]; ++c)
    for (int b = 0; b < order[1]; ++b)
      for (int a = 0; a < order[0]; ++a, ++cell)
        for (std::size_t n = 0; n < 8; ++n)
          expectNear(m.points[m.cells[cell][n]],
                     map(double(a + mesh::kHexCorner[n][0]) / order[0], double(b + mesh::kHexCorner[n][1]) / order[1],
                         double(c + mesh::kHexCorner[n][2]) / order[2]),
                     tolerance, what + " child " + std::to_string(cell - first) + " corner " + std::to_string(n));
}

void expectMixed(const fs::path& file, double tolerance) {
  const LoadedMesh loaded = readMesh(file);
  const mesh::HexMesh& m = loaded.mesh;
  const std::string name = file.filename().string();
  // VTK_QUADRATIC_HEXAHEDRON, VTK_TRIQUADRATIC_HEXAHEDRON, order-3 VTK_LAGRANGE_HEXAHEDRON, VTK_HEXAHEDRON.
  ASSERT_EQ(m.cellCount(), 8u + 8u + 27u + 1u) << name;
  EXPECT_EQ(m.nodeCount(), 119u + 7u) << name;  // the quadratic cell's six face centres and body centre
  EXPECT_EQ(m.subdivided.quadratic, 1u);
  EXPECT_EQ(m.subdivided.triquadratic, 1u);
  EXPECT_EQ(m.subdivided.lagrange, 1u);
  EXPECT_EQ(m.subdivided.childCells, 43u);
  EXPECT_TRUE(loaded.validation.clean()) << name;
  // The map is quadratic in (r, s, t): the quadratic cell's created nodes lie on it too.
  expectChildren(m, 0, {2, 2, 2}, curved(0), tolerance, name + " quadratic");
  expectChildren(m, 8, {2, 2, 2}, curved(2), tolerance, name + " triquadratic");
  expectChildren(m, 16, {3, 3, 3}, curved(4), tolerance, name + " lagrange");
  expectChildren(m, 43, {1, 1, 1}, curved(6), tolerance, name + " hexahedron");
  const mesh::DataArray& cellId = *m.cellData.find("cell_id");
  for (std::size_t cell = 0; cell < m.cellCount(); ++cell) {
    const float parent = cell < 8 ? 0 : cell < 16 ? 1 : cell < 43 ? 2 : 3;
    EXPECT_EQ(cellId.at(cell, 0), 10 * parent + 1) << name << " cell " << cell;
  }
  // The file's nodes carry the polynomial; the created ones its serendipity interpolation:
  // face centre ½ Σ mid-edge − ¼ Σ corners of the face, body centre ¼ Σ mid-edge − ¼ Σ corners.
  const mesh::DataArray& u = *m.pointData.find("velocity");
  const auto uAt = [&](mesh::NodeId n) { return Vec3f(u.at(n, 0), u.at(n, 1), u.at(n, 2)); };
  for (mesh::NodeId n = 0; n < 119; ++n)
    expectNear(uAt(n), velocity(m.points[n].cast<double>()), 10 * tolerance, name + " velocity at node " + std::to_string(n));
  const Map map = curved(0);
  const auto uOf = [&](double r, double s, double t) { return velocity(map(r, s, t)); };
  // Face t = 0 (lattice k = 0): its centre, lattice (1, 1, 0), is corner 2 of child (0, 0, 0).
  Vec3d faceCentre = Vec3d::Zero();
  for (int j = 0; j <= 2; ++j)
    for (int i = 0; i <= 2; ++i)
      if (i != 1 || j != 1) faceCentre += (i != 1 && j != 1 ? -0.25 : 0.5) * uOf(i / 2.0, j / 2.0, 0);
  const mesh::NodeId face = m.cells[0][2];
  EXPECT_GE(face, 119u);
  expectNear(m.points[face], map(0.5, 0.5, 0), tolerance, name + " the t = 0 face centre");
  expectNear(uAt(face), faceCentre, 10 * tolerance, name + " velocity at the t = 0 face centre");
  // There the flow's own value differs by 6.25e-4 (x + z^2 holds r^2 s^2, beyond the serendipity
  // space): the check above tells the serendipity value from the flow's.
  EXPECT_NEAR((velocity(map(0.5, 0.5, 0)) - faceCentre).norm(), 6.25e-4, 1e-9);
  Vec3d body = Vec3d::Zero();
  for (int k = 0; k <= 2; ++k)
    for (int j = 0; j <= 2; ++j)
      for (int i = 0; i <= 2; ++i) {
        const int middles = (i == 1) + (j == 1) + (k == 1);
        if (middles <= 1) body += (middles == 0 ? -0.25 : 0.25) * uOf(i / 2.0, j / 2.0, k / 2.0);
      }
  expectNear(uAt(m.cells[0][6]), body, 10 * tolerance, name + " velocity at the body centre");
}

TEST(HigherOrderReader, VtuHoldingEachKindIsSubdivided) { expectMixed(kDir / "mixed.vtu", 1e-6); }

TEST(HigherOrderReader, LegacyVtkHoldingEachKindIsSubdivided) { expectMixed(kDir / "mixed.vtk", 2e-5); }

TEST(HigherOrderReader, AffineQuadraticPairIsWatertightAndExactForAQuadraticField) {
  const LoadedMesh loaded = readMesh(kDir / "quadratic_pair.vtu");
  const mesh::HexMesh& m = loaded.mesh;
  ASSERT_EQ(m.cellCount(), 16u);
  EXPECT_EQ(m.nodeCount(), 32u + 11u + 2u);  // one face centre for the shared face
  EXPECT_TRUE(loaded.validation.clean());
  expectChildren(m, 0, {2, 2, 2}, sheared(0), 1e-6, "first");
  expectChildren(m, 8, {2, 2, 2}, sheared(1), 1e-6, "second");
  const accel::FaceTopology faces(m);
  EXPECT_EQ(faces.interiorFaceCount(), 28u);  // 12 inside each cell, 4 on the shared face
  EXPECT_EQ(faces.boundaryFaces().size(), 40u);
  for (mesh::CellId b = 0; b < 2; ++b)
    for (mesh::CellId c = 0; c < 2; ++c)
      EXPECT_EQ(faces.neighbour(1 + 2 * b + 4 * c, 1), 8 + 2 * b + 4 * c);  // x+ of the first -> x- of the second
  // An affine 20-node cell holds every quadratic polynomial: exact at the created nodes too.
  const mesh::DataArray& u = *m.pointData.find("velocity");
  for (mesh::NodeId n = 0; n < m.nodeCount(); ++n)
    expectNear(Vec3f(u.at(n, 0), u.at(n, 1), u.at(n, 2)), velocity(m.points[n].cast<double>()), 1e-5,
               "velocity at node " + std::to_string(n));
}

TEST(HigherOrderReader, LagrangeOrdersFromHigherOrderDegrees) {
  const LoadedMesh loaded = readMesh(kDir / "lagrange_degrees.vtu");
  const mesh::HexMesh& m = loaded.mesh;
  ASSERT_EQ(m.cellCount(), 1u + 6u);  // a hexahedron, then orders 2 x 3 x 1
  EXPECT_TRUE(loaded.validation.clean());
  EXPECT_EQ(m.cellData.find("HigherOrderDegrees"), nullptr);
  expectChildren(m, 0, {1, 1, 1}, curved(-2), 1e-6, "hexahedron");
  expectChildren(m, 1, {2, 3, 1}, curved(0), 1e-6, "lagrange");
  EXPECT_EQ(m.cellData.find("cell_id")->at(6, 0), 11.0f);
}

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The error reading `text` (written as `name`) gives.
std::string errorReading(const std::string& text, const std::string& name) {
  const fs::path dir = test::makeTempDirectory("higher-order");
  const fs::path file = dir / name;
  std::ofstream(file, std::ios::binary) << text;
  const std::string message = test::inputErrorOf([&] { readMesh(file); });
  fs::remove_all(dir);
  return message;
}

void replaceOnce(std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
}

TEST(HigherOrderReader, MalformedHigherOrderCellsAreRefused) {
  // Orders that do not fit the node count.
  std::string degrees = readText(kDir / "lagrange_degrees.vtu");
  replaceOnce(degrees, "1 1 1 2 3 1", "1 1 1 2 3 2");
  EXPECT_NE(errorReading(degrees, "d.vtu").find("cell 1: VTK_LAGRANGE_HEXAHEDRON of orders 2 x 3 x 2 needs 36 nodes, got 24"),
            std::string::npos);
  replaceOnce(degrees, "1 1 1 2 3 2", "1 1 1 2 0 1");
  EXPECT_NE(errorReading(degrees, "d.vtu").find("cell 1: VTK_LAGRANGE_HEXAHEDRON order 0"), std::string::npos);
  // The legacy file's triquadratic cell declared as quadratic: 27 nodes for a 20-node type.
  std::string legacy = readText(kDir / "mixed.vtk");
  replaceOnce(legacy, "CELL_TYPES 4\n25\n29\n", "CELL_TYPES 4\n25\n25\n");
  EXPECT_NE(errorReading(legacy, "m.vtk").find("cell 1: VTK_QUADRATIC_HEXAHEDRON needs 20 nodes, got 27"),
            std::string::npos);
  // The order-3 Lagrange cell (64 nodes) as a triquadratic one.
  legacy = readText(kDir / "mixed.vtk");
  replaceOnce(legacy, "CELL_TYPES 4\n25\n29\n72\n", "CELL_TYPES 4\n25\n29\n29\n");
  EXPECT_NE(errorReading(legacy, "m.vtk").find("cell 2: VTK_TRIQUADRATIC_HEXAHEDRON needs 27 nodes, got 64"),
            std::string::npos);
  // The triquadratic cell (27 nodes) as a Lagrange cell: order 2, a valid cell; the quadratic one
  // (20 nodes) as a Lagrange cell: no order p has (p+1)^3 = 20 nodes.
  legacy = readText(kDir / "mixed.vtk");
  replaceOnce(legacy, "CELL_TYPES 4\n25\n", "CELL_TYPES 4\n72\n");
  EXPECT_NE(errorReading(legacy, "m.vtk").find("cell 0: VTK_LAGRANGE_HEXAHEDRON with 20 nodes"), std::string::npos);
}

/// Renders `mesh` with a small automatic-camera scene and returns the image.
image::Image render(const fs::path& mesh, const fs::path& dir, const std::string& name) {
  const fs::path out = dir / (name + ".exr");
  render::SceneDesc scene = render::parseScene("{\"input\": {\"file\": \"" + mesh.string() + "\"}}", "scene.json",
                                               {"output=\"" + out.string() + "\"", "image.png=false",
                                                "image.width=64", "image.height=48"});
  render::RenderJobOptions options;
  options.quiet = true;
  render::runRenderJob(scene, options);
  return image::readImageFile(out);
}

TEST(HigherOrderReader, TriquadraticRendersAsTheSameMeshWrittenAsLinearHexahedra) {
  // VTK wrote the same nodes once as 4 triquadratic cells, once as their 32 children.
  const mesh::HexMesh quadratic = readMesh(kDir / "annulus_triquadratic.vtu").mesh;
  const mesh::HexMesh linear = readMesh(kDir / "annulus_linear.vtu").mesh;
  ASSERT_EQ(quadratic.cellCount(), 32u);
  ASSERT_EQ(quadratic.nodeCount(), linear.nodeCount());
  EXPECT_EQ(quadratic.cells, linear.cells);
  EXPECT_EQ(quadratic.points, linear.points);
  const fs::path dir = test::makeTempDirectory("higher-order-render");
  const image::Image a = render(kDir / "annulus_triquadratic.vtu", dir, "triquadratic");
  const image::Image b = render(kDir / "annulus_linear.vtu", dir, "linear");
  const image::CompareMetrics m = image::compareImages(a, b);
  EXPECT_LE(m.maxAbsDifference, 1e-6) << "RMSE " << m.rmse;
  // Not an empty picture: the mesh covers part of the frame.
  EXPECT_GT(image::compareImages(a, image::Image(a.width(), a.height(), a.channelNames())).maxAbsDifference, 0.05);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vrf::io
