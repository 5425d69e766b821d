// The partitioned writer: pieces repeat the nodes on shared faces, and reading the .pvtu back
// (merging by GlobalNodeIds or by coordinates) gives the original mesh.
#include "vrf/io/pvtu_writer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "support/run_command.h"
#include "vrf/core/error.h"
#include "vrf/gen/generator.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/io/pvtu_reader.h"

namespace {

using namespace vrf;
namespace fs = std::filesystem;

mesh::HexMesh smallMesh() {
  gen::GenerateOptions g;
  g.flow = "abc";
  g.resolution = std::array<int, 3>{4, 3, 5};
  g.jitter = 0.1;
  return gen::generateMesh(g);
}

/// The cells of `m` as sets of node coordinates, comparable across node numberings.
std::multiset<std::vector<float>> cellsByCoordinates(const mesh::HexMesh& m) {
  std::multiset<std::vector<float>> out;
  for (const mesh::Hex& h : m.cells) {
    std::vector<float> xyz;
    for (const mesh::NodeId n : h) xyz.insert(xyz.end(), {m.points[n].x(), m.points[n].y(), m.points[n].z()});
    out.insert(xyz);
  }
  return out;
}

TEST(PvtuWriter, PiecesRepeatSharedNodesAndReadBackAsTheOriginalMesh) {
  const mesh::HexMesh whole = smallMesh();
  const fs::path dir = test::makeTempDirectory("pvtu_writer");
  for (const bool ids : {true, false}) {
    io::PvtuWriteOptions options;
    options.pieces = 4;
    options.globalIds = ids;
    const fs::path path = dir / (ids ? "ids.pvtu" : "noids.pvtu");
    const auto pieces = io::writePvtu(whole, path, options);
    ASSERT_EQ(pieces.size(), 4u);
    std::size_t pieceNodes = 0, pieceCells = 0;
    for (const fs::path& p : pieces) {
      const mesh::HexMesh piece = io::readMesh(p).mesh;
      pieceNodes += piece.nodeCount();
      pieceCells += piece.cellCount();
      EXPECT_EQ(piece.globalNodeIds.empty(), !ids);
    }
    EXPECT_EQ(pieceCells, whole.cellCount());
    EXPECT_GT(pieceNodes, whole.nodeCount());  // shared faces repeat their nodes
    const mesh::HexMesh merged = io::readMesh(path).mesh;
    EXPECT_EQ(merged.nodeCount(), whole.nodeCount());
    EXPECT_EQ(merged.cellCount(), whole.cellCount());
    EXPECT_EQ(cellsByCoordinates(merged), cellsByCoordinates(whole));
    ASSERT_NE(merged.pointData.find("velocity"), nullptr);
  }
  fs::remove_all(dir);
}

TEST(PvtuWriter, RejectsMorePiecesThanCells) {
  const mesh::HexMesh whole = smallMesh();
  io::PvtuWriteOptions options;
  options.pieces = static_cast<int>(whole.cellCount()) + 1;
  EXPECT_THROW(io::writePvtu(whole, "/tmp/never.pvtu", options), InputError);
}

}  // namespace
