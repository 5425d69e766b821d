// The partitioned writer: pieces repeat the nodes on shared faces, and reading the .pvtu back
// (merging by GlobalNodeIds or by coordinates) gives the original mesh.
#include "vrf/io/pvtu_writer.h"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include "support/run_command.h"
#include "vrf/core/atomic_file.h"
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

TEST(PvtuWriter, AFullDiskLeavesNoPieceAndThePreviousFilesIntact) {
  // Piece 1 carries 1 MiB of random cell data that piece 0 lacks, so a file-size limit between
  // the two piece sizes lets piece 0 be written and makes piece 1 fail, like a disk filling up.
  gen::GenerateOptions g;
  g.flow = "abc";
  g.resolution = std::array<int, 3>{32, 32, 32};
  mesh::HexMesh whole = gen::generateMesh(g);
  const std::size_t cells = whole.cellCount(), components = 16;
  mesh::DataArray noise{"noise", static_cast<int>(components), std::vector<float>(cells * components, 0.0f)};
  std::mt19937 random(7);
  std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
  for (std::size_t i = cells / 2 * components; i < noise.values.size(); ++i) noise.values[i] = uniform(random);
  whole.cellData.add(noise);

  const fs::path dir = test::makeTempDirectory("pvtu_full");
  fs::create_directory(dir / "reference");
  io::PvtuWriteOptions options;
  options.pieces = 2;
  io::writePvtu(whole, dir / "reference" / "p.pvtu", options);
  const auto small = fs::file_size(dir / "reference" / "p_0.vtu"), large = fs::file_size(dir / "reference" / "p_1.vtu");
  ASSERT_GT(large, small + 500'000);

  fs::create_directory(dir / "run");
  for (const char* name : {"p.pvtu", "p_0.vtu"}) std::ofstream(dir / "run" / name) << "previous " << name;
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto savedHandler = ::signal(SIGXFSZ, SIG_IGN);
  rlimit limit = saved;
  limit.rlim_cur = (small + large) / 2;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &limit), 0);
  bool failed = false;
  try {
    io::writePvtu(whole, dir / "run" / "p.pvtu", options);
  } catch (const InputError&) {
    failed = true;
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);
  ::signal(SIGXFSZ, savedHandler);
  EXPECT_TRUE(failed);
  EXPECT_EQ(readWholeFile(dir / "run" / "p.pvtu"), "previous p.pvtu");
  EXPECT_EQ(readWholeFile(dir / "run" / "p_0.vtu"), "previous p_0.vtu");
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir / "run")) names.insert(entry.path().filename().string());
  EXPECT_EQ(names, (std::set<std::string>{"p.pvtu", "p_0.vtu"}));  // no p_1.vtu, no temporaries
  fs::remove_all(dir);
}

}  // namespace
