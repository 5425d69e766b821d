// The EnSight Gold reader: the foamToEnsight fixture (tests/data/openfoam/ensight/, checked against
// the same case exported by foamToVTK and the field the case was given), hand-written ASCII and
// C Binary cases built here from the format's rules, and malformed and hostile cases.

#include "vrf/io/ensight_reader.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "support/error_capture.h"
#include "support/file_text.h"
#include "support/temp_directory.h"
#include "vrf/core/error.h"
#include "vrf/io/ensight_case.h"
#include "vrf/io/mesh_files.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/mesh/mesh_validation.h"

namespace vrf::io {
namespace {

namespace fs = std::filesystem;
using test::inputErrorOf;

const fs::path kFoam = fs::path(VRF_TEST_SOURCE_DIR) / "data" / "openfoam";
const fs::path kFoamCase = kFoam / "ensight" / "cavity432.case";

void writeFile(const fs::path& path, std::string_view bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string readFile(const fs::path& path) { return test::readFileText(path); }

Vec3f centroid(const mesh::HexMesh& m, std::size_t cell) {
  Vec3f c = Vec3f::Zero();
  for (mesh::NodeId n : m.cells[cell]) c += m.points[n] / 8.0f;
  return c;
}

/// The field the OpenFOAM case was given at time 0 (tests/data/openfoam/README.md).
Vec3f foamVelocity(const Vec3f& x) { return {x.y(), -x.x(), 0.5f * x.z()}; }

/// The cell of `other` whose centroid is that of `cell` in `m`, or -1.
int matchingCell(const mesh::HexMesh& m, std::size_t cell, const mesh::HexMesh& other) {
  const Vec3f c = centroid(m, cell);
  for (std::size_t k = 0; k < other.cellCount(); ++k)
    if ((centroid(other, k) - c).norm() < 1e-6f) return static_cast<int>(k);
  return -1;
}

// ---- the foamToEnsight fixture ----------------------------------------------------------------

TEST(EnsightFixture, FoamToEnsightMatchesTheFoamToVtkExportOfTheSameCase) {
  const EnsightMesh ensight = readEnsight(kFoamCase);
  const mesh::HexMesh vtk = readMesh(kFoam / "vtk-legacy-ascii" / "cavity432_0.vtk").mesh;
  const mesh::HexMesh& m = ensight.mesh;
  EXPECT_TRUE(ensight.binary);
  EXPECT_EQ(ensight.time, 0.0);
  ASSERT_EQ(m.cellCount(), 24u);  // 4 x 3 x 2 blockMesh cells
  ASSERT_EQ(m.nodeCount(), 60u);  // 5 x 4 x 3 nodes
  EXPECT_EQ(m.bounds().lower, vtk.bounds().lower);
  EXPECT_EQ(m.bounds().upper, vtk.bounds().upper);
  EXPECT_EQ(m.bounds().upper, Vec3f(1.0f, 0.75f, 0.5f));
  const mesh::DataArray* u = m.cellData.find("U");
  const mesh::DataArray* p = m.cellData.find("p");
  ASSERT_NE(u, nullptr);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(u->components, 3);
  EXPECT_TRUE(m.pointData.empty());  // foamToEnsight writes per-element values only
  const mesh::DataArray* vtkU = vtk.cellData.find("U");
  ASSERT_NE(vtkU, nullptr);
  for (std::size_t c = 0; c < m.cellCount(); ++c) {
    const int k = matchingCell(m, c, vtk);
    ASSERT_GE(k, 0) << "cell " << c << " has no cell of the same centre in the VTK export";
    // Same corners in the same order: EnSight's hexa8 order is VTK_HEXAHEDRON's.
    for (std::size_t corner = 0; corner < 8; ++corner)
      EXPECT_EQ(m.points[m.cells[c][corner]], vtk.points[vtk.cells[static_cast<std::size_t>(k)][corner]])
          << "cell " << c << " corner " << corner;
    const Vec3f expected = foamVelocity(centroid(m, c));
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(u->at(c, a), vtkU->at(static_cast<std::size_t>(k), a), 1e-6f) << "cell " << c;
      EXPECT_NEAR(u->at(c, a), expected[a], 1e-6f) << "cell " << c;
    }
    EXPECT_EQ(p->at(c, 0), 0.0f);
  }
  EXPECT_TRUE(mesh::validateMesh(m).clean());
  // Part 2 is the wall patch: 2 (4 x 3 + 4 x 2 + 3 x 2) = 52 quad4 faces, skipped with a note.
  ASSERT_EQ(ensight.notes.size(), 1u);
  EXPECT_NE(ensight.notes[0].find("part 2 \"walls\": skipped, it has no 3-D elements (52 quad4"), std::string::npos)
      << ensight.notes[0];
}

TEST(EnsightFixture, StepsAreTheTimeSetsAndMatchTheXmlSeries) {
  const std::vector<double> times = listEnsightSteps(kFoamCase);
  ASSERT_EQ(times.size(), 3u);
  EXPECT_EQ(times[0], 0.0);
  EXPECT_DOUBLE_EQ(times[1], 0.01);
  EXPECT_DOUBLE_EQ(times[2], 0.02);
  const EnsightMesh first = readEnsight(kFoamCase, 0);
  for (std::uint64_t step : {1u, 2u}) {
    SCOPED_TRACE(step);
    const EnsightMesh later = readEnsight(kFoamCase, step);
    EXPECT_DOUBLE_EQ(later.time, times[step]);
    EXPECT_EQ(later.mesh.points, first.mesh.points);
    EXPECT_EQ(later.mesh.cells, first.mesh.cells);
    // icoFoam's step, as foamToVTK wrote it in the XML series (float32 both).
    const mesh::HexMesh xml =
        readMesh(kFoam / "vtk" / ("cavity432_" + std::to_string(step)) / "internal.vtu").mesh;
    const mesh::DataArray& u = *later.mesh.cellData.find("U");
    EXPECT_NE(u.values, first.mesh.cellData.find("U")->values);
    for (std::size_t c = 0; c < later.mesh.cellCount(); ++c) {
      const int k = matchingCell(later.mesh, c, xml);
      ASSERT_GE(k, 0);
      for (int a = 0; a < 3; ++a)
        EXPECT_EQ(u.at(c, a), xml.cellData.find("U")->at(static_cast<std::size_t>(k), a)) << "cell " << c;
    }
  }
  EXPECT_EQ(inputErrorOf([&] { (void)readEnsight(kFoamCase, 3); }),
            kFoamCase.string() + ": step 3 requested, the case has 3 steps");
}

TEST(EnsightFixture, ReadMeshDispatchesACaseAndPassesTheNotesOn) {
  const LoadedMesh loaded = readMesh(kFoamCase);
  EXPECT_EQ(loaded.format, "ensight-gold-binary");
  EXPECT_EQ(loaded.mesh.cellCount(), 24u);
  EXPECT_TRUE(loaded.validation.clean());
  ASSERT_EQ(loaded.warnings.size(), 1u);
  EXPECT_NE(loaded.warnings[0].find("walls"), std::string::npos);
  // The run's inputs: the case, its geometry and every step's variable files.
  const std::vector<fs::path> files = meshFiles(kFoamCase);
  EXPECT_EQ(files.size(), 1u + 1u + 3u * 2u);
  EXPECT_EQ(files[1], (kFoam / "ensight" / "geometry").lexically_normal());
  EXPECT_EQ(files.back(), (kFoam / "ensight" / "data" / "00000002" / "p").lexically_normal());
}

TEST(EnsightFixture, EveryTruncationOfTheGeometryIsAnInputErrorOrFewerParts) {
  const std::string bytes = readFile(kFoam / "ensight" / "geometry");
  std::size_t errors = 0;
  for (std::size_t size = 0; size < bytes.size(); ++size) {
    MemoryEstimate memory(std::uint64_t{1} << 30, "geometry");
    try {
      const EnsightGeometry geometry = parseEnsightGeometry(std::string_view(bytes).substr(0, size), "geometry", memory);
      // Only a cut at a record boundary after a whole part parses: fewer or shorter blocks.
      ASSERT_LE(geometry.parts.size(), 2u) << size;
    } catch (const InputError&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, bytes.size() * 9 / 10);
  MemoryEstimate memory(std::uint64_t{1} << 30, "geometry");
  // Cut inside part 1's coordinates (60 x, y, z floats from byte 0x288).
  EXPECT_EQ(inputErrorOf([&] { (void)parseEnsightGeometry(std::string_view(bytes).substr(0, 0x300), "g", memory); }),
            "g: byte 648: 180 values of coordinates declared, but only 120 bytes are left in the file");
}

// ---- hand-written cases -------------------------------------------------------------------------
// Two unit cubes side by side in x, each its own hexa8 part (part 1: x in [0, 1], part 2: x in
// [1, 2], listing its nodes in another order), and a quad4 part on the bottom faces. The parts
// repeat the four nodes of the face x = 1. Node ids are given and not contiguous; element ids too.
// Values: node vector v = (y, -x, 0.5 z) + (0, 0, part) on each part's nodes... the shared face
// has one value per node, so both parts write (y, -x, 0.5 z); element scalar c = 10 * part.

struct HandCase {
  struct Part {
    int number;
    std::string name;
    std::vector<Vec3f> nodes;
    std::vector<std::int32_t> ids;
    std::string type;  ///< "hexa8" or "quad4"
    std::vector<std::vector<std::int32_t>> elements;  ///< 1-based local nodes
  };
  std::vector<Part> parts;

  static std::vector<Vec3f> cube(float x0, bool reversed) {
    std::vector<Vec3f> nodes;
    for (const auto& corner : mesh::kHexCorner)
      nodes.emplace_back(x0 + static_cast<float>(corner[0]), static_cast<float>(corner[1]), static_cast<float>(corner[2]));
    if (reversed) std::reverse(nodes.begin(), nodes.end());
    return nodes;
  }

  HandCase() {
    parts.push_back({1, "left", cube(0.0f, false), {101, 102, 103, 104, 205, 206, 207, 999}, "hexa8",
                     {{1, 2, 3, 4, 5, 6, 7, 8}}});
    // Reversed listing: local node k + 1 is corner 7 - k.
    parts.push_back({2, "right", cube(1.0f, true), {8, 7, 6, 5, 4, 3, 2, 1}, "hexa8", {{8, 7, 6, 5, 4, 3, 2, 1}}});
    std::vector<Vec3f> floor{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}};
    parts.push_back({3, "floor", floor, {1, 2, 3, 4, 5, 6}, "quad4", {{1, 2, 5, 4}, {2, 3, 6, 5}}});
  }

  static Vec3f velocity(const Vec3f& x) { return {x.y(), -x.x(), 0.5f * x.z()}; }
};

std::string fixed(float v) {
  char text[32];
  std::snprintf(text, sizeof text, "%12.5e", static_cast<double>(v));
  return text;
}

std::string fixed(std::int32_t v) {
  char text[32];
  std::snprintf(text, sizeof text, "%10d", v);
  return text;
}

/// The ASCII files of HandCase, one value per line as the manual writes them (or, with
/// `touching`, the vector values as touching fixed-width fields six per line).
std::map<std::string, std::string> asciiFiles(const HandCase& hand, bool touching = false) {
  std::string g = "hand-written\nASCII geometry\nnode id given\nelement id given\nextents\n";
  g += fixed(0.0f) + fixed(2.0f) + "\n" + fixed(0.0f) + fixed(1.0f) + "\n" + fixed(0.0f) + fixed(1.0f) + "\n";
  std::string v = "velocity per node\n";
  std::string c = "cell scalar\n";
  for (const HandCase::Part& part : hand.parts) {
    g += "part\n" + fixed(part.number) + "\n" + part.name + "\ncoordinates\n" + fixed(static_cast<std::int32_t>(part.nodes.size())) + "\n";
    for (std::int32_t id : part.ids) g += fixed(id) + "\n";
    for (int a = 0; a < 3; ++a)
      for (const Vec3f& x : part.nodes) g += fixed(x[a]) + "\n";
    g += part.type + "\n" + fixed(static_cast<std::int32_t>(part.elements.size())) + "\n";
    for (std::size_t e = 0; e < part.elements.size(); ++e) g += fixed(static_cast<std::int32_t>(1000 + e)) + "\n";
    for (const auto& element : part.elements) {
      for (std::int32_t n : element) g += fixed(n);
      g += "\n";
    }
    v += "part\n" + fixed(part.number) + "\ncoordinates\n";
    std::size_t onLine = 0;
    for (int a = 0; a < 3; ++a)
      for (const Vec3f& x : part.nodes) {
        v += fixed(HandCase::velocity(x)[a]);
        if (!touching || ++onLine % 6 == 0) v += "\n";
      }
    if (touching) v += "\n";
    c += "part\n" + fixed(part.number) + "\n" + part.type + "\n";
    for (std::size_t e = 0; e < part.elements.size(); ++e) c += fixed(10.0f * static_cast<float>(part.number)) + "\n";
  }
  return {{"hand.geo", g}, {"velocity.dat", v}, {"cells.dat", c}};
}

/// C Binary writer: 80-byte strings, 4-byte integers and floats in the chosen byte order.
class BinaryWriter {
 public:
  explicit BinaryWriter(bool bigEndian) : big_(bigEndian) {}
  void text(std::string_view s) {
    std::string record(s);
    record.resize(80, '\0');
    bytes_ += record;
  }
  void i32(std::int32_t v) { word(static_cast<std::uint32_t>(v)); }
  void f32(float v) { word(std::bit_cast<std::uint32_t>(v)); }
  const std::string& bytes() const { return bytes_; }

 private:
  void word(std::uint32_t w) {
    for (int b = 0; b < 4; ++b) {
      const int shift = big_ ? 8 * (3 - b) : 8 * b;
      bytes_ += static_cast<char>((w >> shift) & 0xffu);
    }
  }
  bool big_;
  std::string bytes_;
};

std::map<std::string, std::string> binaryFiles(const HandCase& hand, bool bigEndian) {
  BinaryWriter g(bigEndian), v(bigEndian), c(bigEndian);
  g.text("C Binary");
  g.text("hand-written");
  g.text("binary geometry");
  g.text("node id given");
  g.text("Element ID  given");  // case and spacing as some writers have them
  v.text("velocity per node");
  c.text("cell scalar");
  for (const HandCase::Part& part : hand.parts) {
    g.text("part");
    g.i32(part.number);
    g.text(part.name);
    g.text("coordinates");
    g.i32(static_cast<std::int32_t>(part.nodes.size()));
    for (std::int32_t id : part.ids) g.i32(id);
    for (int a = 0; a < 3; ++a)
      for (const Vec3f& x : part.nodes) g.f32(x[a]);
    g.text(part.type);
    g.i32(static_cast<std::int32_t>(part.elements.size()));
    for (std::size_t e = 0; e < part.elements.size(); ++e) g.i32(static_cast<std::int32_t>(1000 + e));
    for (const auto& element : part.elements)
      for (std::int32_t n : element) g.i32(n);
    v.text("part");
    v.i32(part.number);
    v.text("coordinates");
    for (int a = 0; a < 3; ++a)
      for (const Vec3f& x : part.nodes) v.f32(HandCase::velocity(x)[a]);
    c.text("part");
    c.i32(part.number);
    c.text(part.type);
    for (std::size_t e = 0; e < part.elements.size(); ++e) c.f32(10.0f * static_cast<float>(part.number));
  }
  return {{"hand.geo", g.bytes()}, {"velocity.dat", v.bytes()}, {"cells.dat", c.bytes()}};
}

const char* const kHandCase =
    "# written by ensight_reader_test\n"
    "FORMAT\n"
    "type:  ensight gold\n"
    "\n"
    "GEOMETRY\n"
    "model:  hand.geo\n"
    "\n"
    "VARIABLE\n"
    "vector per node:     velocity   velocity.dat\n"
    "scalar per element:  c          cells.dat\n";

fs::path writeCase(const fs::path& dir, const std::map<std::string, std::string>& files,
                   const std::string& caseText = kHandCase) {
  for (const auto& [name, bytes] : files) writeFile(dir / name, bytes);
  writeFile(dir / "hand.case", caseText);
  return dir / "hand.case";
}

/// What HandCase must read as, whatever the encoding: 12 nodes (the face x = 1 merged), 2 cells
/// whose corners sit where VTK_HEXAHEDRON puts them, v at every node, c = 10 and 20.
void expectHandMesh(const EnsightMesh& read) {
  const mesh::HexMesh& m = read.mesh;
  ASSERT_EQ(m.cellCount(), 2u);
  ASSERT_EQ(m.nodeCount(), 12u);
  for (std::size_t cell = 0; cell < 2; ++cell)
    for (std::size_t corner = 0; corner < 8; ++corner) {
      const auto& o = mesh::kHexCorner[corner];
      EXPECT_EQ(m.points[m.cells[cell][corner]],
                Vec3f(static_cast<float>(cell) + static_cast<float>(o[0]), static_cast<float>(o[1]),
                      static_cast<float>(o[2])))
          << "cell " << cell << " corner " << corner;
    }
  const mesh::DataArray* v = m.pointData.find("velocity");
  ASSERT_NE(v, nullptr);
  ASSERT_EQ(v->components, 3);
  for (std::size_t n = 0; n < m.nodeCount(); ++n)
    for (int a = 0; a < 3; ++a) EXPECT_EQ(v->at(n, a), HandCase::velocity(m.points[n])[a]) << "node " << n;
  const mesh::DataArray* c = m.cellData.find("c");
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->values, (std::vector<float>{10.0f, 20.0f}));
  EXPECT_TRUE(mesh::validateMesh(m).clean());
  ASSERT_EQ(read.notes.size(), 1u);
  EXPECT_NE(read.notes[0].find("part 3 \"floor\": skipped, it has no 3-D elements (2 quad4"), std::string::npos)
      << read.notes[0];
}

TEST(EnsightHandWritten, AsciiPartsAreMergedOnTheirSharedFace) {
  test::TemporaryDirectory dir("ensight-ascii");
  const EnsightMesh read = readEnsight(writeCase(dir.path(), asciiFiles(HandCase())));
  EXPECT_FALSE(read.binary);
  expectHandMesh(read);
  EXPECT_EQ(readMesh(dir / "hand.case").format, "ensight-gold-ascii");
}

TEST(EnsightHandWritten, AsciiValuesInTouchingFixedWidthFieldsAreSeparateNumbers) {
  test::TemporaryDirectory dir("ensight-touching");
  const auto files = asciiFiles(HandCase(), true);
  ASSERT_NE(files.at("velocity.dat").find("e+00-"), std::string::npos);  // the case under test
  expectHandMesh(readEnsight(writeCase(dir.path(), files)));
}

TEST(EnsightHandWritten, CBinaryInEitherByteOrder) {
  for (bool big : {false, true}) {
    SCOPED_TRACE(big ? "big-endian" : "little-endian");
    test::TemporaryDirectory dir("ensight-binary");
    const EnsightMesh read = readEnsight(writeCase(dir.path(), binaryFiles(HandCase(), big)));
    EXPECT_TRUE(read.binary);
    expectHandMesh(read);
  }
}

TEST(EnsightHandWritten, TimeSetWithListedFileNumbersAndWildcards) {
  test::TemporaryDirectory dir("ensight-times");
  const HandCase hand;
  std::map<std::string, std::string> files = asciiFiles(hand);
  // Step files vel005.dat and vel010.dat: the second has the velocity doubled.
  std::string doubled = "velocity doubled\n";
  for (const HandCase::Part& part : hand.parts) {
    doubled += "part\n" + fixed(part.number) + "\ncoordinates\n";
    for (int a = 0; a < 3; ++a)
      for (const Vec3f& x : part.nodes) doubled += fixed(2.0f * HandCase::velocity(x)[a]) + "\n";
  }
  files["vel005.dat"] = files.at("velocity.dat");
  files["vel010.dat"] = doubled;
  const std::string text =
      "FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: hand.geo\nVARIABLE\n"
      "vector per node: 1 velocity vel***.dat\nscalar per element: c cells.dat\n"
      "TIME\ntime set: 1 the only one\nnumber of steps: 2\nfilename numbers: 5\n  10\ntime values:\n 0.5\n 1.5e+00\n";
  const fs::path path = writeCase(dir.path(), files, text);
  EXPECT_EQ(listEnsightSteps(path), (std::vector<double>{0.5, 1.5}));
  expectHandMesh(readEnsight(path, 0));
  const EnsightMesh second = readEnsight(path, 1);
  EXPECT_EQ(second.time, 1.5);
  const mesh::DataArray& v = *second.mesh.pointData.find("velocity");
  for (std::size_t n = 0; n < second.mesh.nodeCount(); ++n)
    EXPECT_EQ(v.at(n, 1), 2.0f * HandCase::velocity(second.mesh.points[n]).y());
}

TEST(EnsightHandWritten, UndefinedValuesBecomeNaN) {
  test::TemporaryDirectory dir("ensight-undef");
  std::map<std::string, std::string> files = asciiFiles(HandCase());
  std::string c = "cells\npart\n1\nhexa8 undef\n-1.0e+30\n-1.0e+30\npart\n2\nhexa8\n20\n";
  files["cells.dat"] = c;
  const EnsightMesh read = readEnsight(writeCase(dir.path(), files));
  const mesh::DataArray& values = *read.mesh.cellData.find("c");
  EXPECT_TRUE(std::isnan(values.values[0]));
  EXPECT_EQ(values.values[1], 20.0f);
  EXPECT_EQ(mesh::validateMesh(read.mesh).arrays.size(), 1u);
}

// ---- malformed geometry ---------------------------------------------------------------------

std::string parseError(std::string_view bytes) {
  return inputErrorOf([&] {
    MemoryEstimate memory(std::uint64_t{1} << 30, "g");
    (void)parseEnsightGeometry(bytes, "g", memory);
  });
}

/// A one-part binary geometry with `type` blocks of `count` elements of `nodes` nodes each.
std::string binaryGeometry(const std::vector<std::tuple<std::string, int, int>>& blocks, int nodes = 8,
                           std::int32_t declaredNodes = -1) {
  BinaryWriter g(false);
  for (const char* s : {"C Binary", "d1", "d2", "node id off", "element id off", "part"}) g.text(s);
  g.i32(1);
  g.text("volume");
  g.text("coordinates");
  g.i32(declaredNodes >= 0 ? declaredNodes : nodes);
  const std::vector<Vec3f> cube = HandCase::cube(0.0f, false);
  for (int a = 0; a < 3; ++a)
    for (int n = 0; n < nodes; ++n) g.f32(cube[static_cast<std::size_t>(n % 8)][a]);
  for (const auto& [type, count, perElement] : blocks) {
    g.text(type);
    g.i32(count);
    for (int e = 0; e < count * perElement; ++e) g.i32(e % perElement + 1);
  }
  return g.bytes();
}

TEST(EnsightGeometryErrors, OtherThreeDimensionalElementsAreCountedAndRejected) {
  EXPECT_EQ(parseError(binaryGeometry({{"hexa8", 2, 8}, {"tetra4", 3, 4}, {"penta6", 1, 6}, {"quad4", 5, 4}})),
            "g: elements: 4 of 6 3-D elements are not hexa8 (2 hexa8, 1 penta6, 3 tetra4); vrf renders hexahedral "
            "meshes only");
}

TEST(EnsightGeometryErrors, SurfaceElementsInAVolumePartAreSkippedWithANote) {
  MemoryEstimate memory(std::uint64_t{1} << 30, "g");
  const std::string bytes = binaryGeometry({{"quad4", 2, 4}, {"hexa8", 1, 8}, {"nsided", 0, 0}, {"g_hexa8", 1, 8}});
  const EnsightGeometry geometry = parseEnsightGeometry(bytes, "g", memory);
  ASSERT_EQ(geometry.pieces.size(), 1u);
  EXPECT_EQ(geometry.pieces[0].cellCount(), 1u);
  ASSERT_EQ(geometry.notes.size(), 2u);
  EXPECT_EQ(geometry.notes[0], "g: part 1 \"volume\": ghost element blocks (g_ types) skipped");
  EXPECT_EQ(geometry.notes[1], "g: part 1 \"volume\": its 2 quad4 elements are skipped (vrf keeps the 3-D elements)");
}

TEST(EnsightGeometryErrors, ManyBoundaryPartsAreSummedUpInOneNote) {
  std::string g = "d1\nd2\nnode id off\nelement id off\n";
  for (int part = 1; part <= 8; ++part)
    g += "part\n" + std::to_string(part) + "\npatch" + std::to_string(part) + "\ncoordinates\n3\n0\n1\n0\n0\n0\n1\n0\n0\n0\n"
         "tria3\n1\n1 2 3\n";
  MemoryEstimate memory(std::uint64_t{1} << 30, "g");
  const EnsightGeometry geometry = parseEnsightGeometry(g, "g", memory);
  EXPECT_TRUE(geometry.pieces.empty());
  EXPECT_EQ(mergeEnsightPieces(geometry, "g").cellCount(), 0u);
  ASSERT_EQ(geometry.notes.size(), 6u);
  EXPECT_EQ(geometry.notes[4], "g: part 5 \"patch5\": skipped, it has no 3-D elements (1 tria3; a boundary patch or surface)");
  EXPECT_EQ(geometry.notes[5], "g: 3 more parts without 3-D elements skipped");
}

TEST(EnsightGeometryErrors, UnknownElementTypeStructuredPartAndFortranAreRefused) {
  EXPECT_EQ(parseError(binaryGeometry({{"hexa9", 1, 9}})),
            "g: byte 744: unknown element type 'hexa9' in part 1 \"volume\"");
  BinaryWriter structured(false);
  for (const char* s : {"C Binary", "d1", "d2", "node id off", "element id off", "part"}) structured.text(s);
  structured.i32(1);
  structured.text("grid");
  structured.text("block");
  EXPECT_EQ(parseError(structured.bytes()),
            "g: byte 564: part 1 \"grid\" is a structured part ('block'); vrf reads unstructured parts (coordinates "
            "and element blocks) only");
  std::string fortran(4, '\0');
  fortran[0] = 80;
  fortran += "Fortran Binary";
  fortran.resize(200, ' ');
  EXPECT_EQ(parseError(fortran),
            "g: byte 0: Fortran binary EnSight files are not supported; write the case as C Binary or ASCII");
}

TEST(EnsightGeometryErrors, CountsPastTheFileAndBadConnectivityAreRefusedBeforeAllocation) {
  EXPECT_EQ(parseError(binaryGeometry({}, 8, 0x7fffffff)),
            "g: byte 648: 6442450941 values of coordinates declared, but only 96 bytes are left in the file");
  EXPECT_EQ(parseError(binaryGeometry({{"hexa8", 0x40000000, 0}})),
            "g: byte 828: 8589934592 values of hexa8 elements declared, but only 0 bytes are left in the file");
  std::string bytes = binaryGeometry({{"hexa8", 1, 8}});
  bytes[bytes.size() - 4] = 9;  // node 9 of a part of 8 nodes
  EXPECT_EQ(parseError(bytes), "g: byte 860: hexa8 element 1 of part 1 \"volume\": node 9 out of range [1, 8]");
  bytes = binaryGeometry({{"hexa8", 1, 8}});
  bytes.replace(480, 4, std::string("\x7f\x7f\x7f\x7f", 4));  // the part number
  EXPECT_EQ(parseError(bytes),
            "g: byte 480: part number 2139062143 (byte-swapped 2139062143) is not in [1, 65536] in either byte "
            "order: not an EnSight Gold C Binary part");
  EXPECT_EQ(parseError("C Binary"), "g: byte 0: unexpected end of file in the 'C Binary' record");
  EXPECT_EQ(parseError("d1\nd2\nnode id given\nelement id sometimes\n"),
            "g: line 4: unknown element id option 'sometimes' (expected off, given, assign or ignore)");
  EXPECT_EQ(parseError("d1\nd2\nnode id off\nelement id off\npart\n1\nbox\ncoordinates\n1\n0.5\n0.5\nx\n"),
            "g: line 12: expected a number (coordinates), got 'x'");
}

TEST(EnsightGeometryErrors, TheMemoryBudgetStopsTheReadBeforeTheCoordinates) {
  MemoryEstimate memory(64, "g");
  EXPECT_EQ(inputErrorOf([&] { (void)parseEnsightGeometry(binaryGeometry({{"hexa8", 1, 8}}), "g", memory); }),
            "g: byte 648: coordinates brings the read to an estimated 96 B in memory, more than the memory budget "
            "of 64 B (raise it with --max-memory)");
}

// ---- malformed and hostile cases ---------------------------------------------------------------

std::string caseError(const std::string& text, bool allowOutside = false) {
  return inputErrorOf([&] { (void)parseEnsightCase(text, "dir/x.case", allowOutside); });
}

TEST(EnsightCaseErrors, FileNamesMustStayInTheCaseFolder) {
  const std::string head = "FORMAT\ntype: ensight gold\nGEOMETRY\n";
  EXPECT_EQ(caseError(head + "model: ../outside/geo\n"),
            "dir/x.case: line 4: file \"../outside/geo\" leaves the folder of the .case; its files must lie in it or "
            "below it (--allow-outside-pieces follows such paths)");
  EXPECT_NE(caseError(head + "model: /etc/passwd\n").find("leaves the folder of the .case"), std::string::npos);
  EXPECT_NE(caseError(head + "model: geo\nVARIABLE\nscalar per node: p a/../../p\n").find("line 6: file \"a/../../p\""),
            std::string::npos);
  EXPECT_EQ(parseEnsightCase(head + "model: ../outside/geo\n", "dir/x.case", true).geometryPath(0),
            fs::path("outside/geo"));
  EXPECT_EQ(parseEnsightCase(head + "model: sub/./geo\n", "dir/x.case").geometryPath(0), fs::path("dir/sub/geo"));
}

TEST(EnsightCaseErrors, AGeometryThatIsAFifoIsRefusedWithoutOpeningIt) {
  test::TemporaryDirectory dir("ensight-fifo");
  ASSERT_EQ(::mkfifo((dir / "geo").c_str(), 0600), 0);
  writeFile(dir / "x.case", "FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: geo\n");
  const std::string error = inputErrorOf([&] { (void)readEnsight(dir / "x.case"); });
  EXPECT_EQ(error.find((dir / "x.case").string() + ": geometry: cannot read "), 0u) << error;
  EXPECT_NE(error.find("not a regular file"), std::string::npos) << error;
}

TEST(EnsightCaseErrors, UnsupportedAndMalformedEntries) {
  EXPECT_EQ(caseError("FORMAT\ntype: ensight\n"),
            "dir/x.case: line 2: EnSight6 cases (type: ensight) are not supported; vrf reads EnSight Gold");
  EXPECT_EQ(caseError("FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: g\nFILE\n"),
            "dir/x.case: line 5: file sets (the FILE section: several steps in one file) are not supported; write "
            "one file per step");
  EXPECT_EQ(caseError("FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: g***\n"),
            "dir/x.case: line 4: file name 'g***' has wildcards but no time set");
  EXPECT_EQ(caseError("FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: 2 g***\n"),
            "dir/x.case: line 4: time set 2 is not defined in TIME");
  EXPECT_EQ(caseError("FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: 1 g**\nTIME\ntime set: 1\nnumber of steps: 3\n"
                      "filename start number: 0\nfilename increment: 1\ntime values: 0 1\n"),
            "dir/x.case: time set 1 (line 6): 2 time values for 3 steps");
  EXPECT_EQ(caseError("FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: 1 g**\nTIME\ntime set: 1\nnumber of steps: 2\n"
                      "filename start number: 0\nfilename increment: -1\ntime values: 0 1\n"),
            "dir/x.case: time set 1 (line 6): filename numbers from start and increment become negative");
  EXPECT_EQ(caseError("FORMAT\ntype: ensight gold\nTIME\ntime set: 1\nnumber of steps: 99999999999\n"),
            "dir/x.case: line 5: number of steps '99999999999' is not a positive integer that the file can list");
  EXPECT_EQ(caseError("FORMAT\ntype: ensight gold\nVARIABLE\nscalar per node: p p\n"),
            "dir/x.case: GEOMETRY: no model entry (the geometry file)");
  EXPECT_EQ(caseError("FORMAT\ntype: ensight gold\nMATERIAL\n"),
            "dir/x.case: line 3: unknown section MATERIAL (expected FORMAT, GEOMETRY, VARIABLE or TIME)");
  EXPECT_EQ(caseError("FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: g\nVARIABLE\nscalar per node: 1 2 p p\n"),
            "dir/x.case: line 6: file sets (a file set number in a variable) are not supported");
  EXPECT_EQ(caseError("FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: g\nVARIABLE\nvector per node: U u\n"
                      "vector per node: U v\n"),
            "dir/x.case: line 7: a second per-node variable named 'U' (line 6)");
  EXPECT_EQ(caseError("FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: 1 g*\nVARIABLE\nscalar per node: 2 p p*\nTIME\n"
                      "time set: 1\nnumber of steps: 1\ntime values: 0\ntime set: 2\nnumber of steps: 1\ntime values: 1\n"),
            "dir/x.case: line 6: time set 2 has other times than time set 1; vrf needs one timeline for all files");
  EXPECT_EQ(caseError(""), "dir/x.case: empty .case file (expected a FORMAT section)");
}

TEST(EnsightCaseErrors, SkippedVariableKindsLeaveANote) {
  const EnsightCase c = parseEnsightCase(
      "FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: g\nVARIABLE\ntensor symm per node: S s\nscalar per node: p p\n",
      "dir/x.case");
  ASSERT_EQ(c.variables.size(), 1u);
  EXPECT_EQ(c.variables[0].name, "p");
  ASSERT_EQ(c.notes.size(), 1u);
  EXPECT_EQ(c.notes[0],
            "dir/x.case: line 6: variable kind 'tensor symm per node' skipped (vrf reads scalars and vectors per node "
            "or element)");
}

TEST(EnsightVariableErrors, ValuesMustCoverTheMeshParts) {
  const HandCase hand;
  const std::map<std::string, std::string> files = asciiFiles(hand);
  const auto variableError = [&](const std::string& bytes, EnsightVariableKind kind) {
    return inputErrorOf([&] {
      MemoryEstimate memory(std::uint64_t{1} << 30, "g");
      EnsightGeometry geometry = parseEnsightGeometry(files.at("hand.geo"), "g", memory);
      parseEnsightVariable(bytes, "v", kind, "v", geometry, memory);
    });
  };
  EXPECT_EQ(variableError("d\npart\n1\nhexa8\n1\n", EnsightVariableKind::ScalarPerElement),
            "v: no values for part 2 \"right\" (a part of the mesh)");
  EXPECT_EQ(variableError("d\npart\n7\n", EnsightVariableKind::ScalarPerElement),
            "v: line 3: part 7 is not in the geometry file");
  EXPECT_EQ(variableError("d\npart\n1\ntetra4\n1\n", EnsightVariableKind::ScalarPerElement),
            "v: line 4: part 1 \"left\" has no 'tetra4' block in the geometry file");
  EXPECT_EQ(variableError("d\npart\n1\nhexa8\n1\nhexa8\n1\n", EnsightVariableKind::ScalarPerElement),
            "v: line 6: part 1 \"left\" has no further 'hexa8' block in the geometry file");
  EXPECT_EQ(variableError("d\npart\n1\nhexa8 partial\n", EnsightVariableKind::ScalarPerElement),
            "v: line 4: 'hexa8 partial' (values for some elements only) is not supported");
  EXPECT_EQ(variableError("d\npart\n1\ncoordinates\n1\n2\n", EnsightVariableKind::ScalarPerNode),
            "v: line 5: 8 values of values of part 1 \"left\" declared, but only 4 bytes are left in the file");
}

}  // namespace
}  // namespace vrf::io
