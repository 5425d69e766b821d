// The structured readers (legacy STRUCTURED_GRID / RECTILINEAR_GRID / STRUCTURED_POINTS, XML
// .vts / .vtr / .vti and .pvts / .pvtr / .pvti) on files ParaView 5.11's VTK wrote
// (tests/data/real/make_structured_fixtures.py). Expected values are the formulas the script gave
// VTK, never anything vrf wrote; then truncated and corrupted copies of those files.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "support/error_capture.h"
#include "support/temp_directory.h"
#include "vrf/core/error.h"
#include "vrf/io/input_file.h"
#include "vrf/io/mesh_files.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/io/vtk_legacy_reader.h"
#include "vrf/io/vtk_xml_structured_reader.h"
#include "vrf/mesh/mesh_validation.h"

namespace vrf::io {
namespace {

const std::filesystem::path kDir = std::filesystem::path(VRF_TEST_SOURCE_DIR) / "data" / "real" / "structured";
constexpr int kNi = 5, kNj = 4, kNk = 3;  // nodes per axis of every fixture grid

using Position = std::function<Vec3d(int, int, int)>;

Vec3d curvilinear(int i, int j, int k) {
  return {0.5 * i + 0.125 * j + 0.03125 * i * j, 0.25 * j + 0.0625 * k, 1.0 + 0.125 * k};
}
Vec3d rectilinear(int i, int j, int k) {
  static constexpr std::array<double, 5> x{0.0, 0.5, 0.75, 1.5, 2.0};
  static constexpr std::array<double, 4> y{-1.0, -0.5, 0.0, 1.0};
  static constexpr std::array<double, 3> z{2.0, 2.25, 3.0};
  return {x[static_cast<std::size_t>(i)], y[static_cast<std::size_t>(j)], z[static_cast<std::size_t>(k)]};
}
Vec3d image(int i, int j, int k) { return {1.0 + 0.5 * i, -2.0 + 0.25 * j, 0.5 + 0.125 * k}; }
Vec3d mirroredImage(int i, int j, int k) { return {1.0 - 0.5 * i, -2.0 + 0.25 * j, 0.5 + 0.125 * k}; }

mesh::HexMesh read(const std::string& name) { return readMeshUnvalidated(kDir / name); }

/// Every cell of an unblanked 4 x 3 x 2-cell fixture: its corners at the grid formula (node c of
/// cell (i, j, k) at grid node (i, j, k) + kHexCorner[c]), U = (y, -x, z / 2) and p = x y + z at
/// those nodes, cell_id = i + 4 j + 12 k and cell_c = cell_id / 2.
void expectGrid(const mesh::HexMesh& mesh, const Position& position, const std::string& file) {
  ASSERT_EQ(mesh.nodeCount(), static_cast<std::size_t>(kNi * kNj * kNk)) << file;
  ASSERT_EQ(mesh.cellCount(), static_cast<std::size_t>((kNi - 1) * (kNj - 1) * (kNk - 1))) << file;
  const mesh::DataArray* u = mesh.pointData.find("U");
  const mesh::DataArray* p = mesh.pointData.find("p");
  const mesh::DataArray* id = mesh.cellData.find("cell_id");
  const mesh::DataArray* c = mesh.cellData.find("cell_c");
  ASSERT_TRUE(u && p && id && c) << file;
  EXPECT_EQ(mesh.pointData.size(), 2u) << file;
  EXPECT_EQ(mesh.cellData.size(), 2u) << file;
  EXPECT_EQ(u->sourceType, ScalarType::Float32) << file;
  EXPECT_EQ(p->sourceType, ScalarType::Float64) << file;
  EXPECT_EQ(id->sourceType, ScalarType::Int32) << file;
  for (int k = 0; k + 1 < kNk; ++k)
    for (int j = 0; j + 1 < kNj; ++j)
      for (int i = 0; i + 1 < kNi; ++i) {
        const std::size_t cell = static_cast<std::size_t>(i + 4 * j + 12 * k);
        EXPECT_EQ(id->at(cell, 0), static_cast<float>(cell)) << file;
        EXPECT_EQ(c->at(cell, 0), 0.5f * static_cast<float>(cell)) << file;
        for (std::size_t corner = 0; corner < 8; ++corner) {
          const auto& d = mesh::kHexCorner[corner];
          const Vec3d x = position(i + d[0], j + d[1], k + d[2]);
          const mesh::NodeId node = mesh.cells[cell][corner];
          const std::string what = file + " cell " + std::to_string(cell) + " corner " + std::to_string(corner);
          EXPECT_NEAR(mesh.points[node].x(), x.x(), 1e-6) << what;
          EXPECT_NEAR(mesh.points[node].y(), x.y(), 1e-6) << what;
          EXPECT_NEAR(mesh.points[node].z(), x.z(), 1e-6) << what;
          EXPECT_NEAR(u->at(node, 0), x.y(), 1e-6) << what;
          EXPECT_NEAR(u->at(node, 1), -x.x(), 1e-6) << what;
          EXPECT_NEAR(u->at(node, 2), 0.5 * x.z(), 1e-6) << what;
          EXPECT_NEAR(p->at(node, 0), x.x() * x.y() + x.z(), 1e-6) << what;
        }
      }
  EXPECT_TRUE(mesh::validateMesh(mesh).clean()) << file;
}

TEST(StructuredReaders, CurvilinearGridInEveryEncoding) {
  for (const char* name : {"grid.vts", "grid_ascii.vts", "grid_binary.vts", "grid_pieces.pvts",
                           "grid_legacy_ascii.vtk", "grid_legacy_binary.vtk"})
    expectGrid(read(name), curvilinear, name);
}

TEST(StructuredReaders, RectilinearGridInEveryEncoding) {
  for (const char* name : {"rect.vtr", "rect_ascii.vtr", "rect_pieces.pvtr", "rect_legacy_ascii.vtk",
                           "rect_legacy_binary.vtk"})
    expectGrid(read(name), rectilinear, name);
}

TEST(StructuredReaders, ImageDataInEveryEncoding) {
  for (const char* name : {"image.vti", "image_ascii.vti", "image_pieces.pvti", "image_legacy_ascii.vtk",
                           "image_legacy_binary.vtk"})
    expectGrid(read(name), image, name);
}

TEST(StructuredReaders, FormatNames) {
  std::string format;
  readMeshUnvalidated(kDir / "grid.vts", &format);
  EXPECT_EQ(format, "vts");
  readMeshUnvalidated(kDir / "image_pieces.pvti", &format);
  EXPECT_EQ(format, "pvti");
  readMeshUnvalidated(kDir / "rect_legacy_binary.vtk", &format);
  EXPECT_EQ(format, "vtk-legacy-binary");
}

TEST(StructuredReaders, BlankedCellsAndPointsAreSkipped) {
  // BlankCell(5), BlankCell(17) and BlankPoint(59): node 59 is the corner (4, 3, 2), on cell 23 only.
  for (const char* name : {"grid_blanked.vts", "grid_blanked_legacy_ascii.vtk", "grid_blanked_legacy_binary.vtk"}) {
    const mesh::HexMesh mesh = read(name);
    ASSERT_EQ(mesh.cellCount(), 21u) << name;
    EXPECT_EQ(mesh.nodeCount(), 59u) << name;  // node 59 belongs to no kept cell
    EXPECT_EQ(mesh.pointData.find("vtkGhostType"), nullptr) << name;
    EXPECT_EQ(mesh.cellData.find("vtkGhostType"), nullptr) << name;
    const mesh::DataArray* id = mesh.cellData.find("cell_id");
    ASSERT_NE(id, nullptr) << name;
    std::set<int> ids;
    for (float v : id->values) ids.insert(static_cast<int>(v));
    EXPECT_EQ(ids.size(), 21u) << name;
    for (int skipped : {5, 17, 23}) EXPECT_FALSE(ids.contains(skipped)) << name << " kept cell " << skipped;
    // Kept cells keep their own data and geometry: the 7th kept cell is cell 7 = (3, 1, 0).
    EXPECT_EQ(id->at(6, 0), 7.0f) << name;
    const Vec3d corner = curvilinear(3, 1, 0);
    EXPECT_NEAR(mesh.points[mesh.cells[6][0]].x(), corner.x(), 1e-6) << name;
    EXPECT_NEAR(mesh.points[mesh.cells[6][0]].y(), corner.y(), 1e-6) << name;
    const mesh::DataArray* u = mesh.pointData.find("U");
    ASSERT_NE(u, nullptr);
    EXPECT_NEAR(u->at(mesh.cells[6][0], 1), -corner.x(), 1e-6) << name;
    EXPECT_TRUE(mesh::validateMesh(mesh).clean()) << name;
  }
}

TEST(StructuredReaders, LeftHandedGridsGivePositiveHexahedra) {
  // VTK's own conversion keeps the structured node order, which is inverted in a mirrored grid.
  EXPECT_EQ(mesh::validateMesh(read("grid_mirrored.vtu")).invertedCells, 24u);
  EXPECT_EQ(mesh::validateMesh(read("image_mirrored.vtu")).invertedCells, 24u);
  const mesh::HexMesh grid = read("grid_mirrored.vts");
  const mesh::HexMesh img = read("image_mirrored.vti");
  EXPECT_TRUE(mesh::validateMesh(grid).clean());
  EXPECT_TRUE(mesh::validateMesh(img).clean());
  // Mirrored in i: node 0 of cell (0, 0, 0) is grid node (1, 0, 0), node 1 grid node (0, 0, 0).
  const Vec3d x1 = mirroredImage(1, 0, 0);
  const Vec3d x0 = mirroredImage(0, 0, 0);
  EXPECT_NEAR(img.points[img.cells[0][0]].x(), x1.x(), 1e-6);
  EXPECT_NEAR(img.points[img.cells[0][1]].x(), x0.x(), 1e-6);
  EXPECT_NEAR(grid.points[grid.cells[0][0]].x(), -curvilinear(1, 0, 0).x(), 1e-6);
  for (const mesh::HexMesh* mesh : {&grid, &img})
    for (mesh::CellId c = 0; c < mesh->cellCount(); ++c) EXPECT_GT(mesh::minScaledCornerJacobian(*mesh, c), 0.0);
}

TEST(StructuredReaders, TwoDimensionalGridIsRefused) {
  EXPECT_EQ(test::inputErrorOf([] { read("flat.vts"); }),
            (kDir / "flat.vts").string() +
                ": StructuredGrid (line 3): the grid is 5 x 4 x 1 nodes: with 1 node along k it has no hexahedra "
                "(vrf renders 3-D grids only)");
  const std::string legacy = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 4 3 1\n";
  EXPECT_EQ(test::inputErrorOf([&] { parseVtkLegacy(legacy, "flat.vtk"); }),
            "flat.vtk: line 5: the grid is 4 x 3 x 1 nodes: with 1 node along k it has no hexahedra (vrf renders 3-D "
            "grids only)");
}

// ---- hostile and broken files ------------------------------------------------------------

std::string fixture(const std::string& name) { return readInputFile(kDir / name); }

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(StructuredReaders, TruncatedFilesFailCleanly) {
  for (const char* name : {"grid.vts", "grid_ascii.vts", "rect.vtr", "image.vti", "grid_blanked.vts"}) {
    const std::string bytes = fixture(name);
    // Up to the closing tags (past the data, a cut loses nothing the reader needs).
    for (std::size_t length = 0; length + 30 < bytes.size(); length += 97) {
      const std::string message =
          test::inputErrorOf([&] { parseVtkXmlStructured(std::string_view(bytes).substr(0, length), name); });
      EXPECT_NE(message, test::kNoInputError) << name << " cut at " << length;
    }
  }
  for (const char* name : {"grid_legacy_ascii.vtk", "grid_legacy_binary.vtk", "rect_legacy_binary.vtk",
                           "image_legacy_binary.vtk", "grid_blanked_legacy_binary.vtk"}) {
    const std::string bytes = fixture(name);
    // Cut before the first optional part (a legacy file may end after any array or section, and
    // its METADATA may be cut short): every such prefix lacks geometry the header declared.
    const std::size_t geometryEnd =
        std::min({bytes.find("METADATA"), bytes.find("CELL_DATA"), bytes.find("POINT_DATA")});
    ASSERT_NE(geometryEnd, std::string::npos) << name;
    for (std::size_t length = 0; length + 8 < geometryEnd; length += 23) {
      const std::string message =
          test::inputErrorOf([&] { parseVtkLegacy(std::string_view(bytes).substr(0, length), name); });
      EXPECT_NE(message, test::kNoInputError) << name << " cut at " << length;
    }
  }
}

TEST(StructuredReaders, DeclaredSizesAreCheckedBeforeAllocating) {
  const std::string vts = fixture("grid_ascii.vts");
  // 2^21 nodes per axis: 2^63 nodes in all, past 32 bits (and a naive product would wrap).
  const std::string huge = replaced(vts, "WholeExtent=\"0 4 0 3 0 2\"", "WholeExtent=\"0 2097151 0 2097151 0 2097151\"");
  EXPECT_NE(test::inputErrorOf([&] { parseVtkXmlStructured(huge, "huge.vts"); }).find("exceed the 32-bit limit"),
            std::string::npos);
  const std::string outside = replaced(vts, "Extent=\"0 4 0 3 0 2\">", "Extent=\"0 4 0 3 1 3\">");
  EXPECT_NE(test::inputErrorOf([&] { parseVtkXmlStructured(outside, "outside.vts"); }).find("leaves the whole extent"),
            std::string::npos);
  const std::string badExtent = replaced(vts, "WholeExtent=\"0 4 0 3 0 2\"", "WholeExtent=\"0 4 0 3 2\"");
  EXPECT_NE(test::inputErrorOf([&] { parseVtkXmlStructured(badExtent, "bad.vts"); }).find("is not six integers"),
            std::string::npos);
  // Within the limits but past a small memory budget: refused with the estimate.
  // Within the limits but past a small memory budget: refused with the estimate (image data
  // computes its points, so only the budget stands between the header and 12 GB).
  const std::string vti = fixture("image_ascii.vti");
  const std::string big = replaced(replaced(vti, "WholeExtent=\"0 4 0 3 0 2\"", "WholeExtent=\"0 999 0 999 0 999\""),
                                   "Extent=\"0 4 0 3 0 2\">", "Extent=\"0 999 0 999 0 999\">");
  EXPECT_NE(test::inputErrorOf([&] { parseVtkXmlStructured(big, "big.vti", 1 << 20); }).find("memory budget"),
            std::string::npos);

  const std::string legacy = fixture("grid_legacy_ascii.vtk");
  const std::string overflow = replaced(legacy, "DIMENSIONS 5 4 3", "DIMENSIONS 4294967296 4294967296 4294967296");
  EXPECT_NE(test::inputErrorOf([&] { parseVtkLegacy(overflow, "overflow.vtk"); }).find("exceed the 32-bit limit"),
            std::string::npos);
  const std::string fewer = replaced(legacy, "DIMENSIONS 5 4 3", "DIMENSIONS 5 4 4");
  EXPECT_NE(test::inputErrorOf([&] { parseVtkLegacy(fewer, "fewer.vtk"); }), test::kNoInputError);
  const std::string rect = fixture("rect_legacy_ascii.vtk");
  EXPECT_NE(test::inputErrorOf([&] { parseVtkLegacy(replaced(rect, "X_COORDINATES 5", "X_COORDINATES 6"), "r.vtk"); })
                .find("X_COORDINATES holds 6 values, DIMENSIONS says 5"),
            std::string::npos);
  const std::string cells = replaced(legacy, "DIMENSIONS 5 4 3", "DIMENSIONS 5 4 3\nCELLS 0 0");
  EXPECT_NE(test::inputErrorOf([&] { parseVtkLegacy(cells, "cells.vtk"); }).find("unknown keyword 'CELLS'"),
            std::string::npos);
}

TEST(StructuredReaders, CorruptGhostArraysAreRefused) {
  const std::string vts = fixture("grid_blanked.vts");
  const std::string ghost = replaced(vts, "0 0 0 0 0 32", "0 0 0 0 0 300");
  EXPECT_NE(test::inputErrorOf([&] { parseVtkXmlStructured(ghost, "ghost.vts"); }), test::kNoInputError);
  const std::string wrongType = replaced(vts, "type=\"UInt8\" Name=\"vtkGhostType\" format=\"ascii\" RangeMin=\"0\" RangeMax=\"32\"",
                                         "type=\"Float32\" Name=\"vtkGhostType\" format=\"ascii\"");
  const std::string half = replaced(wrongType, "0 0 0 0 0 32", "0 0 0 0 0 0.5");
  EXPECT_NE(test::inputErrorOf([&] { parseVtkXmlStructured(half, "half.vts"); }).find("is not a flag byte"),
            std::string::npos);
}

TEST(StructuredReaders, ParallelPiecesAreConfinedAndChecked) {
  test::TemporaryDirectory dir("structured-pieces");
  for (const char* piece : {"grid_pieces_0.vts", "grid_pieces_1.vts"})
    std::filesystem::copy_file(kDir / piece, dir / piece);
  const std::string pvts = fixture("grid_pieces.pvts");
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name, std::ios::binary) << text;
    return dir / name;
  };
  const std::filesystem::path escaping = write("escape.pvts", replaced(pvts, "Source=\"grid_pieces_1.vts\"", "Source=\"../../etc/passwd\""));
  EXPECT_NE(test::inputErrorOf([&] { readParallelVtkXmlStructured(escaping, ReadLimits{1 << 30, false}); })
                .find("leaves the folder of the .pvts"),
            std::string::npos);
  const std::filesystem::path twice = write("twice.pvts", replaced(pvts, "Source=\"grid_pieces_1.vts\"", "Source=\"./grid_pieces_0.vts\""));
  EXPECT_NE(test::inputErrorOf([&] { readParallelVtkXmlStructured(twice); }).find("names the same file as piece 0"),
            std::string::npos);
  const std::filesystem::path missing = write("missing.pvts", replaced(pvts, "grid_pieces_1.vts", "absent.vts"));
  EXPECT_NE(test::inputErrorOf([&] { readParallelVtkXmlStructured(missing); }).find("cannot read piece file"),
            std::string::npos);
  const std::filesystem::path small = write("small.pvts", replaced(pvts, "WholeExtent=\"0 4 0 3 0 2\"", "WholeExtent=\"0 2 0 3 0 2\""));
  EXPECT_NE(test::inputErrorOf([&] { readParallelVtkXmlStructured(small); }).find("leaves the whole extent"),
            std::string::npos);
  // A serial file of another type named as a piece.
  std::filesystem::copy_file(kDir / "image.vti", dir / "image.vti");
  const std::filesystem::path mixed = write("mixed.pvts", replaced(pvts, "grid_pieces_1.vts", "image.vti"));
  EXPECT_NE(test::inputErrorOf([&] { readParallelVtkXmlStructured(mixed); }).find("is not StructuredGrid"),
            std::string::npos);
  // Only piece 0: the cells of piece 1's half are missing, the rest is read.
  const std::filesystem::path half = write("half.pvts", replaced(pvts, "<Piece Extent=\"2 4 0 3 0 2\" Source=\"grid_pieces_1.vts\"/>", ""));
  const mesh::HexMesh mesh = readMeshUnvalidated(half);
  EXPECT_EQ(mesh.cellCount(), 2u * 3u * 2u);
  EXPECT_EQ(mesh.nodeCount(), 3u * 4u * 3u);
}

TEST(StructuredReaders, ParallelPiecesAreInputsOfTheRun) {
  // meshFiles registers them, so that no output of a run can overwrite a piece (output_plan.h).
  const std::vector<std::filesystem::path> files = meshFiles(kDir / "rect_pieces.pvtr");
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[1], (kDir / "rect_pieces_0.vtr").lexically_normal());
  EXPECT_EQ(files[2], (kDir / "rect_pieces_1.vtr").lexically_normal());
}

TEST(StructuredReaders, SerialReaderRefusesParallelFile) {
  EXPECT_NE(test::inputErrorOf([] { parseVtkXmlStructured(fixture("grid_pieces.pvts"), "x.vts"); })
                .find("this is a .pvts, read it as one"),
            std::string::npos);
}

}  // namespace
}  // namespace vrf::io
