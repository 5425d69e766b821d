// The Exodus II and CGNS readers on files other tools wrote (tests/data/real/, written by
// make_exodus_cgns_fixtures.py through ParaView 5.11's vtkExodusIIWriter and vtkCGNSWriter and
// the CGNS tools' plot3d_to_cgns), and on truncated, corrupt and wrong-format files. The expected
// values are the formulas the writers were given, not anything vrf wrote.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "support/temp_directory.h"
#include "vrf/core/error.h"
#include "vrf/io/cgns_reader.h"
#include "vrf/io/exodus_reader.h"
#include "vrf/io/input_file.h"
#include "vrf/io/mesh_reader.h"

namespace vrf::io {
namespace {

const std::filesystem::path kReal = std::filesystem::path(VRF_TEST_SOURCE_DIR) / "data" / "real";

// The box: 6 x 4 x 3 hexahedra, node (i, j, k) at (0.25 i, 0.25 j + 0.0625 i, 0.5 k);
// Velocity = s (y, -x, 0.5 z), omega = (x z, y z, s), p = x y + z + t, cell c = cx + 2 cy + 3 cz + t,
// s = 1 + t, t in {0, 0.5, 1}.
constexpr std::size_t kNodes = 7 * 5 * 4;
constexpr std::size_t kCells = 6 * 4 * 3;

void expectNear(double actual, double expected, const std::string& what) {
  EXPECT_NEAR(actual, expected, 1e-6 * std::max(1.0, std::abs(expected))) << what;
}

/// Every node lies on the box lattice, every cell is a lattice cell with its corners in
/// VTK_HEXAHEDRON order, and the point and cell values follow the formulas at time t.
void expectBox(const mesh::HexMesh& m, double t, bool hasOmegaAndP, bool hasCellC, const std::string& file) {
  ASSERT_EQ(m.nodeCount(), kNodes) << file;
  ASSERT_EQ(m.cellCount(), kCells) << file;
  const Bounds3f bounds = m.bounds();
  EXPECT_EQ(bounds.lower, Vec3f(0.0f, 0.0f, 0.0f)) << file;
  EXPECT_EQ(bounds.upper, Vec3f(1.5f, 1.375f, 1.5f)) << file;
  const double s = 1.0 + t;
  const mesh::DataArray* velocity = m.pointData.find("Velocity");
  ASSERT_NE(velocity, nullptr) << file << ": VelocityX/Y/Z assembled into Velocity";
  ASSERT_EQ(velocity->components, 3) << file;
  EXPECT_EQ(m.pointData.find("VelocityX"), nullptr) << file << ": components taken apart";
  const mesh::DataArray* omega = m.pointData.find("omega");
  const mesh::DataArray* p = m.pointData.find("p");
  if (hasOmegaAndP) {
    ASSERT_NE(omega, nullptr) << file << ": omega_x/y/z assembled into omega";
    ASSERT_EQ(omega->components, 3) << file;
    ASSERT_NE(p, nullptr) << file;
  }
  for (std::size_t n = 0; n < m.nodeCount(); ++n) {
    const double x = m.points[n].x(), y = m.points[n].y(), z = m.points[n].z();
    const double i = x / 0.25, j = (y - 0.0625 * i) / 0.25, k = z / 0.5;
    EXPECT_EQ(i, std::round(i)) << file << " node " << n;
    EXPECT_EQ(j, std::round(j)) << file << " node " << n;
    EXPECT_EQ(k, std::round(k)) << file << " node " << n;
    const std::string at = file + " node " + std::to_string(n);
    expectNear(velocity->at(n, 0), s * y, at + " Velocity x");
    expectNear(velocity->at(n, 1), -s * x, at + " Velocity y");
    expectNear(velocity->at(n, 2), s * 0.5 * z, at + " Velocity z");
    if (hasOmegaAndP) {
      expectNear(omega->at(n, 0), x * z, at + " omega x");
      expectNear(omega->at(n, 1), y * z, at + " omega y");
      expectNear(omega->at(n, 2), s, at + " omega z");
      expectNear(p->at(n, 0), x * y + z + t, at + " p");
    }
  }
  const mesh::DataArray* c = m.cellData.find("c");
  if (hasCellC) {
    ASSERT_NE(c, nullptr) << file;
  }
  for (std::size_t e = 0; e < m.cellCount(); ++e) {
    const Vec3f origin = m.points[m.cells[e][0]];
    Vec3f centre = Vec3f::Zero();
    for (std::size_t corner = 0; corner < 8; ++corner) {
      // Corner (a, b, d) of the lattice cell at lattice offset (a, b, d) from corner 0.
      const auto& o = mesh::kHexCorner[corner];
      const Vec3f expected = origin + Vec3f(0.25f * float(o[0]), 0.25f * float(o[1]) + 0.0625f * float(o[0]), 0.5f * float(o[2]));
      EXPECT_EQ(m.points[m.cells[e][corner]], expected) << file << " cell " << e << " corner " << corner;
      centre += m.points[m.cells[e][corner]] / 8.0f;
    }
    if (hasCellC)
      expectNear(c->at(e, 0), double(centre.x()) + 2.0 * double(centre.y()) + 3.0 * double(centre.z()) + t,
                 file + " cell " + std::to_string(e) + " c");
  }
}

std::string errorOf(const std::function<void()>& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

/// A copy of the first `keep` bytes of `from`.
std::filesystem::path truncatedCopy(const test::TemporaryDirectory& dir, const std::filesystem::path& from,
                                    std::size_t keep) {
  const std::string bytes = readInputFile(from);
  const std::filesystem::path to = dir / ("truncated" + from.extension().string());
  std::ofstream(to, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(std::min(keep, bytes.size())));
  return to;
}

std::filesystem::path textFile(const test::TemporaryDirectory& dir, const std::string& name) {
  const std::filesystem::path to = dir / name;
  std::ofstream(to) << "# vtk DataFile Version 3.0\nnot an Exodus II or CGNS file\n";
  return to;
}

// ---- Exodus II ------------------------------------------------------------------------------

TEST(ExodusReader, ListsTheThreeTimeStepsVtkWrote) {
  EXPECT_EQ(exodusTimeValues(kReal / "box.exo"), (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_EQ(meshTimeValues(kReal / "box.exo"), (std::vector<double>{0.0, 0.5, 1.0}));
}

TEST(ExodusReader, ReadsCountsCoordinatesAndVariablesAtEveryStep) {
  for (std::size_t step = 0; step < 3; ++step) {
    SCOPED_TRACE(step);
    ReadOptions options;
    options.timeStep = step;
    const LoadedMesh loaded = readMesh(kReal / "box.exo", options);
    EXPECT_EQ(loaded.format, "exodus");
    EXPECT_TRUE(loaded.validation.clean());
    expectBox(loaded.mesh, 0.5 * double(step), true, true, "box.exo");
  }
}

TEST(ExodusReader, KeepsBothHex8BlocksInBlockOrder) {
  const mesh::HexMesh m = readExodus(kReal / "box.exo", 0, defaultReadLimits());
  // ElementBlockIds (1 for i < 3, 2 for i >= 3) decided the blocks: block 1's 36 cells come first.
  for (std::size_t e = 0; e < m.cellCount(); ++e) {
    const float x0 = m.points[m.cells[e][0]].x();
    EXPECT_EQ(x0 < 0.75f, e < 36) << "cell " << e;
  }
}

TEST(ExodusReader, RejectsTetrahedraWithTheirCountAndSkipsSurfaceBlocksWithANote) {
  // box_mixed.exo: 72 HEX8, 2 TETRA, 3 quads (VTK_QUAD); box_quads.exo: the same without tets.
  const std::string message = errorOf([] { readMesh(kReal / "box_mixed.exo"); });
  EXPECT_NE(message.find("box_mixed.exo: element blocks: 2 of 77 elements are not HEX8 (2 TETRA (4 nodes), 72 HEX8)"),
            std::string::npos)
      << message;
  std::vector<std::string> notes;
  const mesh::HexMesh m = readExodus(kReal / "box_quads.exo", 0, defaultReadLimits(), &notes);
  EXPECT_EQ(m.cellCount(), kCells);
  EXPECT_EQ(m.nodeCount(), kNodes);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("box_quads.exo: element block 4: 3 quad elements"), std::string::npos) << notes[0];
  EXPECT_NE(notes[0].find("elements skipped (not volume cells)"), std::string::npos) << notes[0];
}

TEST(ExodusReader, RefusesAStepPastTheLast) {
  const std::string message = errorOf([] { readExodus(kReal / "box.exo", 3, defaultReadLimits()); });
  EXPECT_NE(message.find("box.exo: time steps: step 3 requested; the file has 3"), std::string::npos) << message;
}

TEST(ExodusReader, TruncatedAndForeignFilesGiveOneLineInputErrors) {
  const test::TemporaryDirectory dir("exodus_reader");
  const std::filesystem::path full = kReal / "box.exo";
  const std::size_t size = std::filesystem::file_size(full);
  for (std::size_t keep : {std::size_t{0}, std::size_t{3}, std::size_t{200}, size / 2, size - 8}) {
    SCOPED_TRACE(keep);
    const std::filesystem::path cut = truncatedCopy(dir, full, keep);
    const std::string message = errorOf([&] { readMesh(cut); });
    EXPECT_EQ(message.rfind(cut.string() + ": ", 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  const std::filesystem::path text = textFile(dir, "text.exo");
  EXPECT_EQ(errorOf([&] { readMesh(text); }).rfind(text.string() + ": not a readable Exodus II file", 0), 0u);
  const std::filesystem::path cgnsNamedExo = dir / "cgns.e";
  std::filesystem::copy_file(kReal / "box.cgns", cgnsNamedExo);
  EXPECT_EQ(errorOf([&] { readMesh(cgnsNamedExo); }).rfind(cgnsNamedExo.string() + ": ", 0), 0u);
}

TEST(ExodusReader, ATimeDimensionLongerThanTheFileIsRefusedBeforeAllocating) {
  // Found by exodus_fuzz (kept as its seed): a 2,589-byte classic file whose time_step dimension
  // declares 268,484,704 steps that no variable stores; listing the times allocated 2 GB first.
  const std::filesystem::path file =
      std::filesystem::path(VRF_TEST_SOURCE_DIR) / "fuzz" / "seeds" / "exodus" / "time-dimension-without-values.exo";
  ASSERT_EQ(std::filesystem::file_size(file), 2589u);
  const std::string expected = file.string() + ": time steps: declares 268484704 time steps; a file of 2589 bytes";
  EXPECT_EQ(errorOf([&] { exodusTimeValues(file); }).rfind(expected, 0), 0u);
  EXPECT_EQ(errorOf([&] { readExodus(file, 0, defaultReadLimits()); }).rfind(file.string() + ": ", 0), 0u);
}

TEST(ExodusReader, AMemoryBudgetBelowTheCoordinatesFailsBeforeReading) {
  ReadLimits tight = defaultReadLimits();
  tight.memoryBudgetBytes = 1000;  // the coordinates alone need 140 * 12 B
  const std::string message = errorOf([&] { readExodus(kReal / "box.exo", 0, tight); });
  EXPECT_NE(message.find("box.exo: coordinates: the node coordinates brings the read to an estimated"), std::string::npos)
      << message;
}

// ---- CGNS -----------------------------------------------------------------------------------

TEST(CgnsReader, ReadsAnUnstructuredZoneWithVertexAndCellCentreSolutions) {
  const LoadedMesh loaded = readMesh(kReal / "box.cgns");
  EXPECT_EQ(loaded.format, "cgns");
  EXPECT_TRUE(loaded.validation.clean());
  expectBox(loaded.mesh, 0.0, false, false, "box.cgns");
  // One zone: the Tecplot node order survives (node (i, j, k) is number i + 7 j + 35 k).
  EXPECT_EQ(loaded.mesh.points[1 + 7 * 2 + 35 * 3], Vec3f(0.25f, 0.5625f, 1.5f));
  // convert_location's CellCenter solution: each cell's mean corner value, for the linear
  // Velocity its value at the centre.
  const mesh::DataArray* cellVelocity = loaded.mesh.cellData.find("Velocity");
  ASSERT_NE(cellVelocity, nullptr);
  ASSERT_EQ(cellVelocity->components, 3);
  ASSERT_NE(loaded.mesh.cellData.find("p"), nullptr);
  for (std::size_t e = 0; e < loaded.mesh.cellCount(); ++e) {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (mesh::NodeId n : loaded.mesh.cells[e]) centre += loaded.mesh.points[n].cast<double>() / 8.0;
    expectNear(cellVelocity->at(e, 0), centre.y(), "cell " + std::to_string(e));
    expectNear(cellVelocity->at(e, 1), -centre.x(), "cell " + std::to_string(e));
    expectNear(cellVelocity->at(e, 2), 0.5 * centre.z(), "cell " + std::to_string(e));
  }
  EXPECT_TRUE(cgnsTimeValues(kReal / "box.cgns").empty()) << "no BaseIterativeData";
}

TEST(CgnsReader, RefusesParaViewsCgns4FileWithTheLibrarysReason) {
  // ParaView 5.11 writes CGNS 4; Debian 12's CGNS 3.4 cannot read it.
  const std::string message = errorOf([] { readMesh(kReal / "box_cgns4.cgns"); });
  EXPECT_NE(message.find("box_cgns4.cgns: not a readable CGNS file (The file"), std::string::npos) << message;
  EXPECT_NE(message.find("more recent version of the CGNS library"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

TEST(CgnsReader, MergesTwoStructuredZonesOfPlot3dToCgnsAlongTheirSharedFace) {
  const LoadedMesh loaded = readMesh(kReal / "box_zones.cgns");
  EXPECT_EQ(loaded.format, "cgns");
  EXPECT_TRUE(loaded.validation.clean()) << "right-handed zones give positive cells";
  // 2 zones of 4 x 5 x 4 vertices: 160 read, the 20 of the face i = 3 merged.
  expectBox(loaded.mesh, 0.0, false, false, "box_zones.cgns");
  const mesh::DataArray* density = loaded.mesh.pointData.find("Density");
  ASSERT_NE(density, nullptr);
  for (float value : density->values) EXPECT_EQ(value, 1.0f);
  EXPECT_TRUE(cgnsTimeValues(kReal / "box_zones.cgns").empty()) << "no BaseIterativeData";
}

TEST(CgnsReader, RejectsATetraZoneWithTheCountOfEachType) {
  // box_tets.cgns: tecplot_to_cgns on a BRICK zone of 72 and a TETRAHEDRON zone of 2.
  const std::string message = errorOf([] { readMesh(kReal / "box_tets.cgns"); });
  EXPECT_NE(message.find("box_tets.cgns: sections: 2 volume elements are not HEXA_8 (2 TETRA_4, 72 HEXA_8)"),
            std::string::npos)
      << message;
}

TEST(CgnsReader, RefusesAStepPastTheLast) {
  const std::string message = errorOf([] { readCgns(kReal / "box.cgns", 1, defaultReadLimits()); });
  EXPECT_NE(message.find("box.cgns: BaseIterativeData: step 1 requested; the file has 1"), std::string::npos) << message;
}

TEST(CgnsReader, TruncatedAndForeignFilesGiveOneLineInputErrors) {
  const test::TemporaryDirectory dir("cgns_reader");
  for (const char* name : {"box.cgns", "box_zones.cgns"}) {
    const std::filesystem::path full = kReal / name;
    const std::size_t size = std::filesystem::file_size(full);
    for (std::size_t keep : {std::size_t{0}, std::size_t{8}, std::size_t{600}, size / 2, size - 16}) {
      SCOPED_TRACE(std::string(name) + " " + std::to_string(keep));
      const std::filesystem::path cut = truncatedCopy(dir, full, keep);
      const std::string message = errorOf([&] { readMesh(cut); });
      EXPECT_EQ(message.rfind(cut.string() + ": ", 0), 0u) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  }
  const std::filesystem::path text = textFile(dir, "text.cgns");
  EXPECT_EQ(errorOf([&] { readMesh(text); }), text.string() + ": not a CGNS file (neither HDF5 nor ADF)");
  const std::filesystem::path exoNamedCgns = dir / "exodus.cgns";
  std::filesystem::copy_file(kReal / "box.exo", exoNamedCgns);
  EXPECT_EQ(errorOf([&] { readMesh(exoNamedCgns); }).rfind(exoNamedCgns.string() + ": ", 0), 0u);
}

}  // namespace
}  // namespace vrf::io
