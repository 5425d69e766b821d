// Readers on files written by the real tools: VTK 9.1's own writers (tests/data/real/) and
// OpenFOAM v1912's foamToVTK (tests/data/openfoam/). tests/data/real/make_fixtures.sh wrote them;
// the expected values below are the formulas the generators were given, not anything vrf wrote.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "vrf/core/atomic_file.h"
#include "vrf/core/scalar_type.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/io/pvtu_reader.h"
#include "vrf/io/vtk_legacy_reader.h"
#include "vrf/io/vtu_reader.h"

namespace vrf::io {
namespace {

const std::filesystem::path kData = std::filesystem::path(VRF_TEST_SOURCE_DIR) / "data";

/// The writers stored float32 (or float64 read into vrf's float32): equal to 1e-6 relative,
/// absolute near zero on the scale of the field (every value here is of order 1).
void expectClose(double actual, double expected, const std::string& what) {
  EXPECT_NEAR(actual, expected, 1e-6 * std::max(1.0, std::abs(expected))) << what;
}

std::string where(const std::string& file, const char* what, std::size_t index) {
  return file + ": " + what + " " + std::to_string(index);
}

// ---- the VTK box (make_vtk_fixtures.py) ------------------------------------------------------
// 3 x 2 x 2 hexahedra; node (i, j, k) at (0.5 i, 0.25 j, 1 + 0.125 k), id i + 4 j + 12 k; cell
// (i, j, k) id i + 3 j + 6 k. Point U = (y, -x, 0.5 z), p = x y + z, GlobalNodeIds 5e9 + id;
// cell cell_c = cx + 2 cy + 3 cz at the centre, cell_id = id, vtkOriginalCellIds = id (vtkIdType).

constexpr int kNx = 3, kNy = 2, kNz = 2;
constexpr std::size_t kBoxNodes = (kNx + 1) * (kNy + 1) * (kNz + 1);
constexpr std::size_t kBoxCells = kNx * kNy * kNz;
constexpr std::int64_t kGlobalIdBase = 5000000000LL;

Vec3f boxPoint(int i, int j, int k) {
  return {0.5f * static_cast<float>(i), 0.25f * static_cast<float>(j), 1.0f + 0.125f * static_cast<float>(k)};
}

mesh::NodeId boxNodeId(int i, int j, int k) {
  return static_cast<mesh::NodeId>(i + (kNx + 1) * j + (kNx + 1) * (kNy + 1) * k);
}

/// Cell (i, j, k) of the box in VTK_HEXAHEDRON order.
mesh::Hex boxCell(int i, int j, int k) {
  mesh::Hex hex{};
  for (std::size_t c = 0; c < 8; ++c)
    hex[c] = boxNodeId(i + mesh::kHexCorner[c][0], j + mesh::kHexCorner[c][1], k + mesh::kHexCorner[c][2]);
  return hex;
}

std::array<int, 3> boxCellIndex(std::size_t cellId) {
  const int id = static_cast<int>(cellId);
  return {id % kNx, (id / kNx) % kNy, id / (kNx * kNy)};
}

/// The analytic point values at `x`.
Vec3f velocityAt(const Vec3f& x) { return {x.y(), -x.x(), 0.5f * x.z()}; }
double pressureAt(const Vec3f& x) {
  return static_cast<double>(x.x()) * static_cast<double>(x.y()) + static_cast<double>(x.z());
}

/// Arrays, values at every node (from its own coordinates) and every cell (from the corners
/// of the cell its cell_id names), bounds and counts: what every box file must hold, whatever
/// the node and cell order (a merged .pvtu reorders both).
void expectBoxContents(const mesh::HexMesh& m, const std::string& file) {
  ASSERT_EQ(m.nodeCount(), kBoxNodes) << file;
  ASSERT_EQ(m.cellCount(), kBoxCells) << file;
  const Bounds3f bounds = m.bounds();
  EXPECT_EQ(bounds.lower, Vec3f(0.0f, 0.0f, 1.0f)) << file;
  EXPECT_EQ(bounds.upper, Vec3f(1.5f, 0.5f, 1.25f)) << file;

  ASSERT_EQ(m.pointData.size(), 2u) << file << ": point arrays U and p (GlobalNodeIds is taken apart)";
  const mesh::DataArray* u = m.pointData.find("U");
  const mesh::DataArray* p = m.pointData.find("p");
  ASSERT_NE(u, nullptr) << file;
  ASSERT_NE(p, nullptr) << file;
  EXPECT_EQ(u->components, 3) << file;
  EXPECT_EQ(p->components, 1) << file;
  EXPECT_EQ(u->sourceType, ScalarType::Float32) << file;
  EXPECT_EQ(p->sourceType, ScalarType::Float64) << file;
  for (std::size_t n = 0; n < m.nodeCount(); ++n) {
    const Vec3f& x = m.points[n];
    const Vec3f expected = velocityAt(x);
    for (int c = 0; c < 3; ++c) expectClose(u->at(n, c), expected[c], where(file, "U at node", n));
    expectClose(p->at(n, 0), pressureAt(x), where(file, "p at node", n));
  }

  ASSERT_EQ(m.cellData.size(), 3u) << file;
  const mesh::DataArray* original = m.cellData.find("vtkOriginalCellIds");
  ASSERT_NE(original, nullptr) << file;
  const mesh::DataArray* centre = m.cellData.find("cell_c");
  const mesh::DataArray* ids = m.cellData.find("cell_id");
  ASSERT_NE(centre, nullptr) << file;
  ASSERT_NE(ids, nullptr) << file;
  EXPECT_EQ(centre->sourceType, ScalarType::Float64) << file;
  EXPECT_EQ(ids->sourceType, ScalarType::Int32) << file;
  std::set<int> seen;
  for (std::size_t c = 0; c < m.cellCount(); ++c) {
    const int id = static_cast<int>(ids->at(c, 0));
    ASSERT_TRUE(id >= 0 && static_cast<std::size_t>(id) < kBoxCells) << where(file, "cell_id of cell", c);
    seen.insert(id);
    EXPECT_EQ(original->at(c, 0), static_cast<float>(id)) << where(file, "vtkOriginalCellIds of cell", c);
    const auto [i, j, k] = boxCellIndex(static_cast<std::size_t>(id));
    for (std::size_t corner = 0; corner < 8; ++corner)
      EXPECT_EQ(m.points[m.cells[c][corner]],
                boxPoint(i + mesh::kHexCorner[corner][0], j + mesh::kHexCorner[corner][1], k + mesh::kHexCorner[corner][2]))
          << where(file, "corner of cell", c) << " corner " << corner;
    const Vec3f mid = 0.5f * (boxPoint(i, j, k) + boxPoint(i + 1, j + 1, k + 1));
    const Eigen::Vector3d m3 = mid.cast<double>();
    expectClose(centre->at(c, 0), m3.x() + 2.0 * m3.y() + 3.0 * m3.z(), where(file, "cell_c of cell", c));
  }
  EXPECT_EQ(seen.size(), kBoxCells) << file << ": every cell once";
}

/// A single file keeps VTK's node and cell order and the 64-bit GlobalNodeIds.
void expectBoxInWriterOrder(const mesh::HexMesh& m, const std::string& file) {
  expectBoxContents(m, file);
  if (testing::Test::HasFatalFailure()) return;
  for (int k = 0; k <= kNz; ++k)
    for (int j = 0; j <= kNy; ++j)
      for (int i = 0; i <= kNx; ++i) EXPECT_EQ(m.points[boxNodeId(i, j, k)], boxPoint(i, j, k)) << file;
  for (std::size_t c = 0; c < kBoxCells; ++c) {
    const auto [i, j, k] = boxCellIndex(c);
    EXPECT_EQ(m.cells[c], boxCell(i, j, k)) << where(file, "cell", c);
    EXPECT_EQ(m.cellData.find("cell_id")->at(c, 0), static_cast<float>(c)) << file;
  }
  ASSERT_EQ(m.globalNodeIds.size(), kBoxNodes) << file;
  for (std::size_t n = 0; n < kBoxNodes; ++n)
    EXPECT_EQ(m.globalNodeIds[n], kGlobalIdBase + static_cast<std::int64_t>(n)) << file;
}

LoadedMesh readReal(const std::string& name, const std::string& expectedFormat) {
  LoadedMesh loaded = readMesh(kData / "real" / name);
  EXPECT_EQ(loaded.format, expectedFormat) << name;
  EXPECT_TRUE(loaded.validation.clean()) << name;
  return loaded;
}

TEST(RealWriterFixtures, VtkLegacyAscii) {
  const std::string text = readWholeFile(kData / "real/box_legacy_ascii.vtk");
  ASSERT_EQ(text.rfind("# vtk DataFile Version 5.1\n", 0), 0u) << "VTK 9 writes the OFFSETS/CONNECTIVITY layout";
  for (const char* section : {"METADATA\nINFORMATION", "SCALARS p double", "LOOKUP_TABLE default", "vtkIdType",
                              "vtktypeint64", "FIELD FieldData 1\nTimeValue"})
    EXPECT_NE(text.find(section), std::string::npos) << section;
  expectBoxInWriterOrder(readReal("box_legacy_ascii.vtk", "vtk-legacy-ascii").mesh, "box_legacy_ascii.vtk");
}

TEST(RealWriterFixtures, VtkLegacyBinary) {
  bool binary = false;
  const mesh::HexMesh m =
      parseVtkLegacy(readWholeFile(kData / "real/box_legacy_binary.vtk"), "box_legacy_binary.vtk", &binary);
  EXPECT_TRUE(binary);
  expectBoxInWriterOrder(m, "box_legacy_binary.vtk");
  expectBoxInWriterOrder(readReal("box_legacy_binary.vtk", "vtk-legacy-binary").mesh, "box_legacy_binary.vtk");
}

/// Each vtkXMLUnstructuredGridWriter setting, with the attributes that show the writer used it.
struct XmlCase {
  const char* file;
  std::vector<const char*> markers;
};

TEST(RealWriterFixtures, VtkXmlEveryWriterSetting) {
  const std::vector<XmlCase> cases = {
      {"box_ascii.vtu", {"format=\"ascii\""}},
      {"box_binary_inline.vtu", {"format=\"binary\"", "header_type=\"UInt64\""}},
      {"box_binary_inline_zlib.vtu", {"format=\"binary\"", "compressor=\"vtkZLibDataCompressor\""}},
      {"box_appended_raw.vtu", {"encoding=\"raw\"", "header_type=\"UInt64\""}},
      {"box_appended_raw_uint32.vtu", {"encoding=\"raw\"", "header_type=\"UInt32\""}},
      {"box_appended_base64.vtu", {"encoding=\"base64\"", "header_type=\"UInt64\""}},
      {"box_appended_zlib.vtu", {"encoding=\"raw\"", "header_type=\"UInt64\"", "vtkZLibDataCompressor"}},
      {"box_appended_zlib_uint32.vtu", {"encoding=\"raw\"", "header_type=\"UInt32\"", "vtkZLibDataCompressor"}},
  };
  for (const XmlCase& c : cases) {
    SCOPED_TRACE(c.file);
    const std::string text = readWholeFile(kData / "real" / c.file);
    for (const char* marker : c.markers) EXPECT_NE(text.find(marker), std::string::npos) << marker;
    EXPECT_NE(text.find("<InformationKey"), std::string::npos);
    expectBoxInWriterOrder(parseVtu(text, c.file), c.file);
  }
  // The writer's default would compress; the uncompressed files must not be.
  EXPECT_EQ(readWholeFile(kData / "real/box_appended_raw.vtu").find("compressor="), std::string::npos);
}

TEST(RealWriterFixtures, VtkXmlFloat64Points) {
  const std::string text = readWholeFile(kData / "real/box_points_float64.vtu");
  ASSERT_NE(text.find("type=\"Float64\" Name=\"Points\""), std::string::npos);
  expectBoxInWriterOrder(readReal("box_points_float64.vtu", "vtu").mesh, "box_points_float64.vtu");
}

TEST(RealWriterFixtures, VtkXmlVoxelsBecomeTheSameHexahedra) {
  const LoadedMesh voxels = readReal("box_voxel.vtu", "vtu");
  EXPECT_EQ(voxels.mesh.voxelsConverted, kBoxCells);
  expectBoxInWriterOrder(voxels.mesh, "box_voxel.vtu");
}

/// Every node and cell of `merged` matched by coordinates to `single`, with equal values.
void expectSameMesh(const mesh::HexMesh& merged, const mesh::HexMesh& single, const std::string& file) {
  ASSERT_EQ(merged.nodeCount(), single.nodeCount()) << file;
  ASSERT_EQ(merged.cellCount(), single.cellCount()) << file;
  std::map<std::tuple<float, float, float>, mesh::NodeId> byCoordinates;
  for (std::size_t n = 0; n < single.nodeCount(); ++n)
    byCoordinates[{single.points[n].x(), single.points[n].y(), single.points[n].z()}] = static_cast<mesh::NodeId>(n);
  std::vector<mesh::NodeId> toSingle(merged.nodeCount());
  for (std::size_t n = 0; n < merged.nodeCount(); ++n) {
    const auto found = byCoordinates.find({merged.points[n].x(), merged.points[n].y(), merged.points[n].z()});
    ASSERT_NE(found, byCoordinates.end()) << where(file, "node", n);
    toSingle[n] = found->second;
    for (const mesh::DataArray& array : single.pointData.arrays())
      for (int c = 0; c < array.components; ++c)
        EXPECT_EQ(merged.pointData.find(array.name)->at(n, c), array.at(found->second, c)) << array.name;
  }
  const mesh::DataArray* ids = merged.cellData.find("cell_id");
  for (std::size_t c = 0; c < merged.cellCount(); ++c) {
    const std::size_t original = static_cast<std::size_t>(ids->at(c, 0));
    mesh::Hex mapped{};
    for (std::size_t corner = 0; corner < 8; ++corner) mapped[corner] = toSingle[merged.cells[c][corner]];
    EXPECT_EQ(mapped, single.cells[original]) << where(file, "cell", c);
    for (const mesh::DataArray& array : single.cellData.arrays())
      EXPECT_EQ(merged.cellData.find(array.name)->at(c, 0), array.at(original, 0)) << array.name;
  }
}

TEST(RealWriterFixtures, PvtuPiecesMergeToTheSingleFileMesh) {
  const mesh::HexMesh single = readReal("box_appended_zlib.vtu", "vtu").mesh;
  for (const std::string stem : {"box_pieces", "box_pieces_no_ids"}) {
    SCOPED_TRACE(stem);
    // VTK split the box: two non-empty pieces that repeat the nodes of the faces they share.
    std::size_t pieceCells = 0, pieceNodes = 0;
    for (int piece = 0; piece < 2; ++piece) {
      const std::string name = stem + "_" + std::to_string(piece) + ".vtu";
      const mesh::HexMesh m = parseVtu(readWholeFile(kData / "real" / name), name);
      EXPECT_GT(m.cellCount(), 0u);
      EXPECT_LT(m.cellCount(), kBoxCells);
      pieceCells += m.cellCount();
      pieceNodes += m.nodeCount();
    }
    EXPECT_EQ(pieceCells, kBoxCells);
    EXPECT_GT(pieceNodes, kBoxNodes);

    const LoadedMesh merged = readReal(stem + ".pvtu", "pvtu");
    expectBoxContents(merged.mesh, stem + ".pvtu");
    expectSameMesh(merged.mesh, single, stem + ".pvtu");
    if (stem == "box_pieces") {
      ASSERT_EQ(merged.mesh.globalNodeIds.size(), kBoxNodes);
      for (std::size_t n = 0; n < kBoxNodes; ++n) {
        const auto& x = merged.mesh.points[n];
        const int i = static_cast<int>(std::lround(x.x() / 0.5f)), j = static_cast<int>(std::lround(x.y() / 0.25f)),
                  k = static_cast<int>(std::lround((x.z() - 1.0f) / 0.125f));
        EXPECT_EQ(merged.mesh.globalNodeIds[n], kGlobalIdBase + boxNodeId(i, j, k)) << "node " << n;
      }
    } else {
      EXPECT_TRUE(merged.mesh.globalNodeIds.empty());
    }
  }
}

// ---- the OpenFOAM case (make_openfoam_case.py) -----------------------------------------------
// blockMesh: a 1 x 0.75 x 0.5 box of 4 x 3 x 2 cells of edge 0.25, one wall patch (zeroGradient);
// 0/U per cell is U = (y, -x, 0.5 z) at the cell centre, p uniform 0. foamToVTK writes the cell
// values and interpolates point values (volPointInterpolation): at a node with 8 equal-distance
// cells around it the average of a linear field is exact, so the 6 interior nodes hold U at the
// node itself. icoFoam's two steps (times 0.01, 0.02) are in the XML series.

constexpr int kFoamNx = 4, kFoamNy = 3, kFoamNz = 2;
constexpr double kFoamEdge = 0.25;
constexpr std::size_t kFoamCells = kFoamNx * kFoamNy * kFoamNz;
constexpr std::size_t kFoamNodes = (kFoamNx + 1) * (kFoamNy + 1) * (kFoamNz + 1);

/// Grid index of a node of the blockMesh box; fails the test if `x` is not on the grid.
std::array<int, 3> foamGridIndex(const Vec3f& x) {
  std::array<int, 3> index{};
  for (int a = 0; a < 3; ++a) {
    const double steps = static_cast<double>(x[a]) / kFoamEdge;
    index[static_cast<std::size_t>(a)] = static_cast<int>(std::lround(steps));
    EXPECT_EQ(steps, std::round(steps)) << "coordinate " << x[a] << " is off the blockMesh grid";
  }
  return index;
}

/// What blockMesh was told, and the field the case was given, as foamToVTK wrote them.
/// `withIds`: foamToVTK -with-ids added a cellID cell array (the OpenFOAM cell number).
void expectFoamTimeZero(const mesh::HexMesh& m, const std::string& file, bool withIds = false) {
  ASSERT_EQ(m.cellCount(), kFoamCells) << file;
  ASSERT_EQ(m.nodeCount(), kFoamNodes) << file;
  const Bounds3f bounds = m.bounds();
  EXPECT_EQ(bounds.lower, Vec3f(0.0f, 0.0f, 0.0f)) << file;
  EXPECT_EQ(bounds.upper, Vec3f(1.0f, 0.75f, 0.5f)) << file;
  std::set<std::array<int, 3>> nodes;
  for (const Vec3f& x : m.points) nodes.insert(foamGridIndex(x));
  EXPECT_EQ(nodes.size(), kFoamNodes) << file << ": every grid node once";

  ASSERT_EQ(m.cellData.size(), withIds ? 3u : 2u) << file;
  ASSERT_EQ(m.pointData.size(), 2u) << file;
  if (withIds) {
    const mesh::DataArray* cellIds = m.cellData.find("cellID");
    ASSERT_NE(cellIds, nullptr) << file;
    EXPECT_EQ(cellIds->sourceType, ScalarType::Int32);
    for (std::size_t c = 0; c < kFoamCells; ++c) EXPECT_EQ(cellIds->at(c, 0), static_cast<float>(c)) << file;
  }
  const mesh::DataArray* cellU = m.cellData.find("U");
  const mesh::DataArray* pointU = m.pointData.find("U");
  ASSERT_NE(cellU, nullptr) << file;
  ASSERT_NE(pointU, nullptr) << file;
  ASSERT_NE(m.cellData.find("p"), nullptr) << file;
  ASSERT_NE(m.pointData.find("p"), nullptr) << file;
  EXPECT_EQ(cellU->components, 3);
  EXPECT_EQ(pointU->components, 3);
  EXPECT_EQ(m.pointData.findVector({}), pointU) << file << ": U is the only 3-component point array";
  for (float value : m.cellData.find("p")->values) EXPECT_EQ(value, 0.0f) << file;
  for (float value : m.pointData.find("p")->values) EXPECT_EQ(value, 0.0f) << file;

  for (std::size_t c = 0; c < m.cellCount(); ++c) {
    Vec3f centre = Vec3f::Zero();
    for (mesh::NodeId node : m.cells[c]) centre += m.points[node] / 8.0f;
    const Vec3f expected = velocityAt(centre);
    for (int a = 0; a < 3; ++a) expectClose(cellU->at(c, a), expected[a], where(file, "cell U", c));
  }
  std::size_t interior = 0;
  for (std::size_t n = 0; n < m.nodeCount(); ++n) {
    const std::array<int, 3> g = foamGridIndex(m.points[n]);
    if (g[0] == 0 || g[0] == kFoamNx || g[1] == 0 || g[1] == kFoamNy || g[2] == 0 || g[2] == kFoamNz) continue;
    ++interior;
    const Vec3f expected = velocityAt(m.points[n]);
    for (int a = 0; a < 3; ++a) expectClose(pointU->at(n, a), expected[a], where(file, "point U", n));
  }
  EXPECT_EQ(interior, static_cast<std::size_t>((kFoamNx - 1) * (kFoamNy - 1) * (kFoamNz - 1))) << file;
}

TEST(RealWriterFixtures, FoamToVtkLegacyBinary) {
  const LoadedMesh loaded = readMesh(kData / "openfoam/vtk-legacy-binary/cavity432_0.vtk");
  EXPECT_EQ(loaded.format, "vtk-legacy-binary");
  EXPECT_TRUE(loaded.validation.clean());
  expectFoamTimeZero(loaded.mesh, "vtk-legacy-binary/cavity432_0.vtk", true);
}

TEST(RealWriterFixtures, FoamToVtkLegacyAscii) {
  const LoadedMesh loaded = readMesh(kData / "openfoam/vtk-legacy-ascii/cavity432_0.vtk");
  EXPECT_EQ(loaded.format, "vtk-legacy-ascii");
  EXPECT_TRUE(loaded.validation.clean());
  expectFoamTimeZero(loaded.mesh, "vtk-legacy-ascii/cavity432_0.vtk");
}

TEST(RealWriterFixtures, FoamToVtkXmlTimeSeries) {
  const LoadedMesh first = readMesh(kData / "openfoam/vtk/cavity432_0/internal.vtu");
  EXPECT_EQ(first.format, "vtu");
  EXPECT_TRUE(first.validation.clean());
  expectFoamTimeZero(first.mesh, "vtk/cavity432_0/internal.vtu", true);
  // The icoFoam steps: the same mesh, a U that moved on from the initial field.
  for (const char* step : {"cavity432_1", "cavity432_2"}) {
    SCOPED_TRACE(step);
    const mesh::HexMesh later = readMesh(kData / "openfoam/vtk" / step / "internal.vtu").mesh;
    EXPECT_EQ(later.points, first.mesh.points);
    EXPECT_EQ(later.cells, first.mesh.cells);
    const mesh::DataArray* u = later.cellData.find("U");
    ASSERT_NE(u, nullptr);
    EXPECT_EQ(u->components, 3);
    EXPECT_NE(u->values, first.mesh.cellData.find("U")->values);
  }
}

TEST(RealWriterFixtures, FoamToVtkLegacyAndXmlAgree) {
  const mesh::HexMesh legacy = readMesh(kData / "openfoam/vtk-legacy-binary/cavity432_0.vtk").mesh;
  const mesh::HexMesh ascii = readMesh(kData / "openfoam/vtk-legacy-ascii/cavity432_0.vtk").mesh;
  const mesh::HexMesh xml = readMesh(kData / "openfoam/vtk/cavity432_0/internal.vtu").mesh;
  for (const mesh::HexMesh* other : {&ascii, &xml}) {
    EXPECT_EQ(other->points, legacy.points);
    EXPECT_EQ(other->cells, legacy.cells);
    for (const char* name : {"U", "p"}) {
      EXPECT_EQ(other->pointData.find(name)->values, legacy.pointData.find(name)->values) << name;
      EXPECT_EQ(other->cellData.find(name)->values, legacy.cellData.find(name)->values) << name;
    }
  }
}

}  // namespace
}  // namespace vrf::io
