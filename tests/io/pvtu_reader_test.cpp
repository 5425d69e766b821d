#include "vrf/io/pvtu_reader.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "support/error_capture.h"
#include "support/temp_directory.h"
#include "vrf/core/error.h"
#include "vrf/io/vtu_reader.h"

namespace vrf::io {
namespace {

namespace fs = std::filesystem;

/// A box of nx x ny x nz unit-spaced cells, cut into slabs along x at the given cell planes; each
/// slab is a piece that repeats the nodes of the planes it shares with its neighbours.
struct SplitBox {
  int nx = 4, ny = 3, nz = 2;

  int nodeId(int i, int j, int k) const { return i + (nx + 1) * (j + (ny + 1) * k); }
  std::size_t nodeCount() const { return static_cast<std::size_t>((nx + 1) * (ny + 1) * (nz + 1)); }
  std::size_t cellCount() const { return static_cast<std::size_t>(nx * ny * nz); }

  /// Cells with i in [i0, i1); nodes listed in reverse global order when `reversed`, so merged
  /// order has to come from first appearance, not from the pieces agreeing.
  mesh::HexMesh piece(int i0, int i1, bool withIds, bool reversed) const {
    std::vector<int> globals;
    for (int k = 0; k <= nz; ++k)
      for (int j = 0; j <= ny; ++j)
        for (int i = i0; i <= i1; ++i) globals.push_back(nodeId(i, j, k));
    if (reversed) std::reverse(globals.begin(), globals.end());
    std::vector<int> local(nodeCount(), -1);
    mesh::HexMesh piece;
    mesh::DataArray p{"p", 1, {}, ScalarType::Float32};
    for (std::size_t n = 0; n < globals.size(); ++n) {
      const int g = globals[n];
      local[static_cast<std::size_t>(g)] = static_cast<int>(n);
      const int i = g % (nx + 1), j = (g / (nx + 1)) % (ny + 1), k = g / ((nx + 1) * (ny + 1));
      piece.points.emplace_back(static_cast<float>(i), static_cast<float>(j) * 0.5f, static_cast<float>(k) * 0.25f);
      // Each piece has its own value on shared nodes, so the test sees which one wins.
      p.values.push_back(static_cast<float>(g) + 0.5f * static_cast<float>(i0));
      if (withIds) piece.globalNodeIds.push_back(5000000000LL + g);
    }
    mesh::DataArray c{"c", 2, {}, ScalarType::Int32};
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = i0; i < i1; ++i) {
          mesh::Hex hex{};
          for (std::size_t corner = 0; corner < 8; ++corner) {
            const auto& o = mesh::kHexCorner[corner];
            hex[corner] =
                static_cast<mesh::NodeId>(local[static_cast<std::size_t>(nodeId(i + o[0], j + o[1], k + o[2]))]);
          }
          piece.cells.push_back(hex);
          c.values.push_back(static_cast<float>(i + 10 * j + 100 * k));
          c.values.push_back(static_cast<float>(i0));
        }
    piece.pointData.add(p);
    piece.cellData.add(c);
    return piece;
  }

  std::vector<mesh::HexMesh> pieces(bool withIds) const {
    return {piece(0, 1, withIds, false), piece(1, 3, withIds, true), piece(3, 4, withIds, false)};
  }
};

/// Every merged cell has the geometry of the cell it came from, and every node is distinct.
void expectMergedBox(const mesh::HexMesh& merged, const SplitBox& box) {
  ASSERT_EQ(merged.nodeCount(), box.nodeCount());  // 5 x 4 x 3 = 60
  ASSERT_EQ(merged.cellCount(), box.cellCount());  // 24
  std::vector<mesh::HexMesh> pieces = box.pieces(false);
  std::size_t cell = 0;
  for (const mesh::HexMesh& piece : pieces)
    for (const mesh::Hex& hex : piece.cells) {
      for (std::size_t corner = 0; corner < 8; ++corner)
        EXPECT_EQ(merged.points[merged.cells[cell][corner]], piece.points[hex[corner]]) << "cell " << cell;
      ++cell;
    }
  for (std::size_t a = 0; a < merged.nodeCount(); ++a)
    for (std::size_t b = a + 1; b < merged.nodeCount(); ++b) ASSERT_NE(merged.points[a], merged.points[b]);
  // Piece 0 (cells i in [0, 1)) comes first, unchanged: its 24 nodes keep their order.
  EXPECT_EQ(merged.points[1], Vec3f(1.0f, 0.0f, 0.0f));
  // Shared nodes keep the first piece's value: node (1, 0, 0) has global id 1 and i0 = 0.
  EXPECT_EQ(merged.pointData.find("p")->values[1], 1.0f);
  // Piece 1 lists its nodes in reverse: its first new node is its last one, (3, 3, 2), id 58.
  EXPECT_EQ(merged.points[24], Vec3f(3.0f, 1.5f, 0.5f));
  EXPECT_EQ(merged.pointData.find("p")->values[24], 58.5f);
  const mesh::DataArray& c = *merged.cellData.find("c");
  ASSERT_EQ(c.values.size(), 48u);
  EXPECT_EQ(c.at(6, 0), 1.0f);  // piece 1's first cell: i = 1, j = 0, k = 0
  EXPECT_EQ(c.at(6, 1), 1.0f);
  EXPECT_EQ(c.at(23, 0), 123.0f);
  EXPECT_EQ(c.at(23, 1), 3.0f);
}

TEST(MergePieces, ByGlobalNodeIds) {
  const SplitBox box;
  const mesh::HexMesh merged = mergePieces(box.pieces(true), "box.pvtu");
  expectMergedBox(merged, box);
  ASSERT_EQ(merged.globalNodeIds.size(), box.nodeCount());
  EXPECT_EQ(merged.globalNodeIds[24], 5000000058LL);
}

TEST(MergePieces, ByCoordinates) {
  const SplitBox box;
  const mesh::HexMesh merged = mergePieces(box.pieces(false), "box.pvtu");
  expectMergedBox(merged, box);
  EXPECT_TRUE(merged.globalNodeIds.empty());
}

TEST(MergePieces, IdsWinOverCoordinates) {
  // Shared nodes written with a rounding difference still merge when ids say they are one node.
  const SplitBox box;
  std::vector<mesh::HexMesh> pieces = box.pieces(true);
  for (Vec3f& p : pieces[1].points) p.y() = std::nextafter(p.y(), 100.0f);
  EXPECT_EQ(mergePieces(pieces, "box.pvtu").nodeCount(), 60u);
  for (mesh::HexMesh& piece : pieces) piece.globalNodeIds.clear();
  // Without ids, piece 1's perturbed nodes match nobody: 60 + 2 shared planes of 12 nodes.
  EXPECT_EQ(mergePieces(pieces, "box.pvtu").nodeCount(), 84u);
}

TEST(MergePieces, IdsOnSomePiecesOnlyFallsBackToCoordinates) {
  const SplitBox box;
  std::vector<mesh::HexMesh> pieces = box.pieces(true);
  pieces[2].globalNodeIds.clear();
  const mesh::HexMesh merged = mergePieces(pieces, "box.pvtu");
  expectMergedBox(merged, box);
  EXPECT_TRUE(merged.globalNodeIds.empty());
}

TEST(MergePieces, NegativeZeroEqualsZero) {
  const SplitBox box;
  std::vector<mesh::HexMesh> pieces = box.pieces(false);
  for (Vec3f& p : pieces[1].points)
    if (p.z() == 0.0f) p.z() = -0.0f;
  EXPECT_EQ(mergePieces(pieces, "box.pvtu").nodeCount(), 60u);
}

TEST(MergePieces, KeepsCoincidentNodesWithinOnePiece) {
  // A piece may hold two nodes at one place on purpose (a baffle); merging is across pieces only.
  const SplitBox box;
  std::vector<mesh::HexMesh> pieces = box.pieces(false);
  pieces[0].points.push_back(pieces[0].points[0]);
  pieces[0].pointData.find("p")->values.push_back(-1.0f);
  EXPECT_EQ(mergePieces(pieces, "box.pvtu").nodeCount(), 61u);
}

TEST(MergePieces, IsDeterministic) {
  const SplitBox box;
  const mesh::HexMesh a = mergePieces(box.pieces(false), "box.pvtu");
  const mesh::HexMesh b = mergePieces(box.pieces(false), "box.pvtu");
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.cells, b.cells);
}

TEST(MergePieces, RejectsDifferentArraySets) {
  const SplitBox box;
  std::vector<mesh::HexMesh> pieces = box.pieces(false);
  pieces[2].pointData.find("p")->name = "q";
  EXPECT_EQ(test::inputErrorOf([&] { mergePieces(pieces, "set.pvtu"); }),
            "set.pvtu: piece 2: has no point array \"p\" (piece 0 has it)");
  pieces = box.pieces(false);
  pieces[1].cellData.find("c")->components = 1;
  EXPECT_EQ(test::inputErrorOf([&] { mergePieces(pieces, "set.pvtu"); }),
            "set.pvtu: piece 1: cell array \"c\" has 1 components, piece 0 has 2");
  pieces = box.pieces(false);
  pieces[1].cellData.add({"extra", 1, std::vector<float>(pieces[1].cellCount(), 0.0f), ScalarType::Float32});
  EXPECT_EQ(test::inputErrorOf([&] { mergePieces(pieces, "set.pvtu"); }),
            "set.pvtu: piece 1: has cell array \"extra\" that piece 0 lacks");
}

// ---------------------------------------------------------------------------------------------
// .pvtu files.

std::string fixture(const std::string& name) { return std::string(VRF_TEST_SOURCE_DIR) + "/data/vtu/" + name; }

void expectFixtureBox(const mesh::HexMesh& mesh) {
  // The 2x1x1 unit box; piece 0 holds x in [0, 1], piece 1 x in [1, 2] listed in reverse.
  ASSERT_EQ(mesh.nodeCount(), 12u);
  ASSERT_EQ(mesh.cellCount(), 2u);
  const std::vector<float> expectedP{0, 1, 3, 4, 6, 7, 9, 10, 11.5f, 8.5f, 5.5f, 2.5f};
  EXPECT_EQ(mesh.pointData.find("p")->values, expectedP);
  EXPECT_EQ(mesh.points[8], Vec3f(2.0f, 1.0f, 1.0f));
  EXPECT_EQ(mesh.cells[0], (mesh::Hex{0, 1, 3, 2, 4, 5, 7, 6}));
  EXPECT_EQ(mesh.cells[1], (mesh::Hex{1, 11, 10, 3, 5, 9, 8, 7}));
  EXPECT_EQ(mesh.cellData.find("c")->values, (std::vector<float>{10.0f, 11.0f}));
}

TEST(ReadPvtu, FixtureWithGlobalNodeIds) {
  const mesh::HexMesh mesh = readPvtu(fixture("box_ids.pvtu"));
  expectFixtureBox(mesh);
  EXPECT_EQ(mesh.globalNodeIds,
            (std::vector<std::int64_t>{1000, 1001, 1003, 1004, 1006, 1007, 1009, 1010, 1011, 1008, 1005, 1002}));
}

TEST(ReadPvtu, FixtureWithoutGlobalNodeIds) {
  const mesh::HexMesh mesh = readPvtu(fixture("box_coords.pvtu"));
  expectFixtureBox(mesh);
  EXPECT_TRUE(mesh.globalNodeIds.empty());
}

TEST(ParsePvtuPieceList, ResolvesAgainstTheDirectory) {
  const std::string text = R"(<?xml version="1.0"?>
<VTKFile type="PUnstructuredGrid" version="0.1">
  <PUnstructuredGrid GhostLevel="0">
    <Piece Source="run_0.vtu"/>
    <Piece Source="sub/run_1.vtu"/>
    <Piece Source="/abs/run_2.vtu"/>
  </PUnstructuredGrid>
</VTKFile>)";
  // The absolute piece is followed only when outside pieces are allowed (issue 13).
  const std::vector<fs::path> pieces = parsePvtuPieceList(text, "/data/case/run.pvtu", true);
  ASSERT_EQ(pieces.size(), 3u);
  EXPECT_EQ(pieces[0], fs::path("/data/case/run_0.vtu"));
  EXPECT_EQ(pieces[1], fs::path("/data/case/sub/run_1.vtu"));
  EXPECT_EQ(pieces[2], fs::path("/abs/run_2.vtu"));
}

TEST(ParsePvtuPieceList, Errors) {
  EXPECT_EQ(test::inputErrorOf([] {
              parsePvtuPieceList("<VTKFile type=\"PUnstructuredGrid\"><PUnstructuredGrid/></VTKFile>", "a.pvtu");
            }),
            "a.pvtu: PUnstructuredGrid: no <Piece> element");
  EXPECT_EQ(test::inputErrorOf([] {
              parsePvtuPieceList(
                  "<VTKFile type=\"PUnstructuredGrid\"><PUnstructuredGrid>\n<Piece/>"
                  "</PUnstructuredGrid></VTKFile>",
                  "b.pvtu");
            }),
            "b.pvtu: Piece 0 (line 2): missing Source");
  const std::string message = test::inputErrorOf([] { parsePvtuPieceList("<VTKFile>\n<a></b></VTKFile>", "c.pvtu"); });
  EXPECT_EQ(message.rfind("c.pvtu: line 2: XML error", 0), 0u) << message;
}

/// A piece as an ascii .vtu (Float32 point arrays, Int32 cell arrays, Int64 GlobalNodeIds).
std::string asciiVtu(const mesh::HexMesh& piece) {
  std::ostringstream out;
  out.precision(9);
  out << "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n"
      << "<Piece NumberOfPoints=\"" << piece.nodeCount() << "\" NumberOfCells=\"" << piece.cellCount() << "\">\n";
  out << "<PointData>\n";
  for (const mesh::DataArray& a : piece.pointData.arrays()) {
    out << "<DataArray type=\"Float32\" Name=\"" << a.name << "\" NumberOfComponents=\"" << a.components
        << "\" format=\"ascii\">";
    for (float v : a.values) out << v << ' ';
    out << "</DataArray>\n";
  }
  if (!piece.globalNodeIds.empty()) {
    out << "<DataArray type=\"Int64\" Name=\"GlobalNodeIds\" format=\"ascii\">";
    for (std::int64_t id : piece.globalNodeIds) out << id << ' ';
    out << "</DataArray>\n";
  }
  out << "</PointData>\n<CellData>\n";
  for (const mesh::DataArray& a : piece.cellData.arrays()) {
    out << "<DataArray type=\"Int32\" Name=\"" << a.name << "\" NumberOfComponents=\"" << a.components
        << "\" format=\"ascii\">";
    for (float v : a.values) out << v << ' ';
    out << "</DataArray>\n";
  }
  out << "</CellData>\n<Points>\n<DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">";
  for (const Vec3f& p : piece.points) out << p.x() << ' ' << p.y() << ' ' << p.z() << ' ';
  out << "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">";
  for (const mesh::Hex& hex : piece.cells)
    for (mesh::NodeId id : hex) out << id << ' ';
  out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">";
  for (std::size_t c = 1; c <= piece.cellCount(); ++c) out << 8 * c << ' ';
  out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">";
  for (std::size_t c = 0; c < piece.cellCount(); ++c) out << "12 ";
  out << "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  return out.str();
}

class PvtuFiles : public ::testing::Test {
 protected:
  void SetUp() override { fs::create_directories(directory_ / "pieces"); }

  fs::path writeSet(bool withIds) {
    std::string pvtu =
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"0.1\">\n"
        "<PUnstructuredGrid GhostLevel=\"0\">\n";
    const std::vector<mesh::HexMesh> pieces = SplitBox().pieces(withIds);
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      const std::string name = "pieces/box_" + std::to_string(i) + ".vtu";
      std::ofstream(directory_ / name) << asciiVtu(pieces[i]);
      pvtu += "<Piece Source=\"" + name + "\"/>\n";
    }
    const fs::path path = directory_ / "box.pvtu";
    std::ofstream(path) << pvtu + "</PUnstructuredGrid>\n</VTKFile>\n";
    return path;
  }

  test::TemporaryDirectory scratch_{"pvtu-reader"};
  const fs::path directory_ = scratch_.path();
};

TEST_F(PvtuFiles, SplitBoxMergesToTheSingleMeshNodeCount) {
  for (bool withIds : {true, false}) {
    SCOPED_TRACE(withIds ? "GlobalNodeIds" : "coordinates");
    const mesh::HexMesh mesh = readPvtu(writeSet(withIds));
    expectMergedBox(mesh, SplitBox());
    EXPECT_EQ(mesh.globalNodeIds.size(), withIds ? 60u : 0u);
  }
}

TEST_F(PvtuFiles, MissingPieceNamesPieceAndPvtu) {
  const fs::path path = writeSet(false);
  fs::remove(directory_ / "pieces/box_1.vtu");
  const std::string message = test::inputErrorOf([&] { readPvtu(path); });
  EXPECT_EQ(message.rfind(path.string() + ": piece 1 \"box_1.vtu\": cannot read piece file", 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

TEST_F(PvtuFiles, BrokenPieceNamesThePieceFile) {
  const fs::path path = writeSet(false);
  std::ofstream(directory_ / "pieces/box_2.vtu") << "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid/></VTKFile>";
  const std::string message = test::inputErrorOf([&] { readPvtu(path); });
  // One line naming the .pvtu, the piece, then the piece file's own place and problem.
  EXPECT_EQ(message, (directory_ / "box.pvtu").string() + ": piece 2: " + (directory_ / "pieces/box_2.vtu").string() +
                         ": UnstructuredGrid (line 1): no <Piece> element");
}

std::string pvtuNaming(const std::vector<std::string>& sources) {
  std::string text = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"0.1\">\n<PUnstructuredGrid>\n";
  for (const std::string& source : sources) text += "<Piece Source=\"" + source + "\"/>\n";
  return text + "</PUnstructuredGrid>\n</VTKFile>\n";
}

TEST(ParsePvtuPieceList, RefusesPiecesOutsideTheFolder) {
  EXPECT_EQ(test::inputErrorOf([] { parsePvtuPieceList(pvtuNaming({"a.vtu", "/etc/shadow"}), "/data/case/run.pvtu"); }),
            "/data/case/run.pvtu: Piece 1 (line 5): Source \"/etc/shadow\" leaves the folder of the .pvtu; pieces must "
            "lie in it or below it (--allow-outside-pieces follows such paths)");
  EXPECT_NE(test::inputErrorOf([] { parsePvtuPieceList(pvtuNaming({"sub/../../x.vtu"}), "/data/case/run.pvtu"); })
                .find("leaves the folder"),
            std::string::npos);
  // Climbing within the folder stays inside it; "..x.vtu" is a name, not a parent.
  const std::vector<fs::path> inside =
      parsePvtuPieceList(pvtuNaming({"sub/../a.vtu", "..x.vtu"}), "/data/case/run.pvtu");
  ASSERT_EQ(inside.size(), 2u);
  EXPECT_EQ(inside[0], fs::path("/data/case/a.vtu"));
  EXPECT_EQ(inside[1], fs::path("/data/case/..x.vtu"));
  const std::vector<fs::path> allowed = parsePvtuPieceList(pvtuNaming({"../b.vtu"}), "/data/case/run.pvtu", true);
  ASSERT_EQ(allowed.size(), 1u);
  EXPECT_EQ(allowed[0], fs::path("/data/b.vtu"));
}

TEST(ParsePvtuPieceList, RefusesAPieceListedTwice) {
  EXPECT_EQ(test::inputErrorOf([] { parsePvtuPieceList(pvtuNaming({"a.vtu", "b.vtu", "./a.vtu"}), "/d/run.pvtu"); }),
            "/d/run.pvtu: Piece 2 (line 6): Source \"./a.vtu\" names the same file as piece 0; every piece must be "
            "listed once");
}

TEST_F(PvtuFiles, PiecesShareTheMemoryBudget) {
  const fs::path path = writeSet(true);
  // A budget smaller than the first piece's file stops at piece 0; a large one reads everything.
  EXPECT_EQ(readPvtu(path, {std::uint64_t{1} << 30, false}).cellCount(), SplitBox().cellCount());
  // The .pvtu's own text is charged first; piece 0 gets what it leaves.
  const std::uint64_t pvtuBytes = fs::file_size(path);
  const std::string message = test::inputErrorOf([&] { readPvtu(path, {pvtuBytes + 100, false}); });
  EXPECT_EQ(message.rfind(path.string() + ": piece 0: " + (directory_ / "pieces/box_0.vtu").string() +
                              ": the file brings the read to an estimated ", 0),
            0u)
      << message;
  EXPECT_NE(message.find("memory budget of 100 B"), std::string::npos) << message;
  // A budget the first pieces use up stops at the piece that finds nothing left: the smallest
  // budget (in 256-byte steps) that gets piece 0 through fails at a later piece.
  std::uint64_t budget = pvtuBytes + 100;
  std::string later = message;
  while (later.find(path.string() + ": piece 0") != std::string::npos && budget < (std::uint64_t{1} << 24)) {
    budget += 256;
    later = test::inputErrorOf([&] { readPvtu(path, {budget, false}); });
  }
  EXPECT_NE(later.find(path.string() + ": piece "), std::string::npos) << later;
  EXPECT_NE(later.find("memory budget"), std::string::npos) << later;
}

}  // namespace
}  // namespace vrf::io
