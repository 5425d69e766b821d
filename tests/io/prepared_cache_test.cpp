// The prepared-data cache file (io/prepared_cache.h): what is written reads back bit for bit,
// and a truncated, corrupt or stale cache is refused with a one-line InputError, never a crash.
#include <gtest/gtest.h>

#include <bit>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "support/error_capture.h"
#include "support/temp_directory.h"
#include "support/test_meshes.h"
#include "vrf/accel/face_topology.h"
#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/core/version_config.h"
#include "vrf/io/prepared_cache.h"

namespace vrf {
namespace {

namespace fs = std::filesystem;
using test::inputErrorOf;
using test::oneLineInputErrorOf;

constexpr std::uint64_t kBudget = std::uint64_t{1} << 30;

/// A 2 x 2 x 1 box (4 cells, 18 nodes) with a velocity, a "gradient" and its face table.
io::PreparedCacheContents tinyContents(const fs::path& sourceFile) {
  io::PreparedCacheContents contents;
  contents.mesh = test::structuredMesh(2, 2, 1, [](double s, double t, double w) { return Vec3d(s, 2 * t, w); });
  mesh::DataArray velocity{"U", 3, {}};
  mesh::DataArray gradient{std::string(io::kCachedGradientName), 9, {}};
  for (std::size_t n = 0; n < contents.mesh.nodeCount(); ++n) {
    for (int c = 0; c < 3; ++c) velocity.values.push_back(static_cast<float>(n) + 0.25f * static_cast<float>(c));
    for (int c = 0; c < 9; ++c) gradient.values.push_back(-static_cast<float>(n) - 0.125f * static_cast<float>(c));
  }
  contents.mesh.pointData.add(velocity);
  contents.mesh.pointData.add(gradient);
  const accel::FaceTopology topology(contents.mesh);
  contents.neighbourCells = topology.neighbourCellArray();
  contents.neighbourFaces = topology.neighbourFaceArray();
  contents.header.vrfVersion = VRF_VERSION_STRING;
  contents.header.velocityArray = "U";
  // Negative zero and a denormal: the values must come back bit for bit.
  contents.header.derivedValues = {{"default_step", 0.125}, {"scales.u_max", -0.0}, {"scales.s_max", 4.9e-324}};
  contents.header.sources.push_back(io::stampSourceFile(sourceFile));
  return contents;
}

std::string writeCache(const io::PreparedCacheContents& contents, const fs::path& path) {
  AtomicOutputFile out(path);
  io::writePreparedCache(contents, out);
  out.commit();
  return readWholeFile(path);
}

template <class T>
std::string bytesOf(const std::vector<T>& values) {
  return std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

class PreparedCacheFile : public ::testing::Test {
 protected:
  void SetUp() override {
    std::ofstream(source_) << "a source mesh";
    contents_ = tinyContents(source_);
    bytes_ = writeCache(contents_, cache_);
  }
  test::TemporaryDirectory dir_{"prepared-cache"};
  fs::path source_ = dir_ / "source.vtu";
  fs::path cache_ = dir_ / "tiny.vrfcache";
  io::PreparedCacheContents contents_;
  std::string bytes_;
};

TEST_F(PreparedCacheFile, ReadsBackWhatWasWritten) {
  const io::PreparedCacheContents back = io::readPreparedCache(cache_, {kBudget, false});
  EXPECT_EQ(back.header.nodes, 18u);
  EXPECT_EQ(back.header.cells, 4u);
  EXPECT_TRUE(back.header.hasFaceTopology);
  EXPECT_EQ(back.header.velocityArray, "U");
  EXPECT_EQ(back.header.vrfVersion, VRF_VERSION_STRING);
  ASSERT_EQ(back.header.derivedValues.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back.header.derivedValues[i].first, contents_.header.derivedValues[i].first);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back.header.derivedValues[i].second),
              std::bit_cast<std::uint64_t>(contents_.header.derivedValues[i].second));
  }
  ASSERT_EQ(back.header.sources.size(), 1u);
  EXPECT_EQ(back.header.sources[0].size, 13u);  // "a source mesh"
  EXPECT_EQ(back.header.sources[0].path, fs::absolute(source_).lexically_normal().string());
  EXPECT_EQ(bytesOf(back.mesh.points), bytesOf(contents_.mesh.points));
  EXPECT_EQ(back.mesh.cells, contents_.mesh.cells);
  EXPECT_EQ(back.neighbourCells, contents_.neighbourCells);
  EXPECT_EQ(back.neighbourFaces, contents_.neighbourFaces);
  ASSERT_EQ(back.mesh.pointData.size(), 2u);
  EXPECT_EQ(back.mesh.pointData.find("U")->values, contents_.mesh.pointData.find("U")->values);
  EXPECT_EQ(back.mesh.pointData.find(io::kCachedGradientName)->components, 9);
  EXPECT_EQ(back.mesh.pointData.find(io::kCachedGradientName)->values,
            contents_.mesh.pointData.find(io::kCachedGradientName)->values);
  // The face walk's table from the stored arrays is the one matched from the mesh: 2 x 2 x 1
  // cells share (2-1)*2 + 2*(2-1) = 4 interior faces; the other 24 - 8 = 16 are boundary.
  const accel::FaceTopology stored =
      accel::FaceTopology::fromStored(4, back.neighbourCells, back.neighbourFaces, "tiny.vrfcache");
  EXPECT_EQ(stored.interiorFaceCount(), 4u);
  EXPECT_EQ(stored.boundaryFaces().size(), 16u);
  const accel::FaceTopology built(contents_.mesh);
  for (mesh::CellId c = 0; c < 4; ++c)
    for (unsigned f = 0; f < 6; ++f) {
      EXPECT_EQ(stored.neighbour(c, f), built.neighbour(c, f));
      if (built.neighbour(c, f) != accel::kNoCell) {
        EXPECT_EQ(stored.neighbourFace(c, f), built.neighbourFace(c, f));
      }
    }
}

TEST_F(PreparedCacheFile, EveryTruncationIsRefused) {
  for (std::size_t length = 0; length < bytes_.size(); ++length) {
    const std::string message =
        oneLineInputErrorOf([&] { (void)io::decodePreparedCache(std::string_view(bytes_).substr(0, length), "t.vrfcache", kBudget); });
    ASSERT_NE(message, "") << "prefix of " << length << " bytes was accepted";
    EXPECT_NE(message.find("t.vrfcache"), std::string::npos) << message;
  }
}

TEST_F(PreparedCacheFile, EveryFlippedByteIsRefused) {
  for (std::size_t at = 0; at < bytes_.size(); ++at) {
    std::string corrupt = bytes_;
    corrupt[at] = static_cast<char>(corrupt[at] ^ 0x5a);
    const std::string message = oneLineInputErrorOf([&] { (void)io::decodePreparedCache(corrupt, "c.vrfcache", kBudget); });
    ASSERT_NE(message, "") << "byte " << at << " flipped was accepted";
  }
}

TEST_F(PreparedCacheFile, AFlippedByteInEachSectionFailsItsChecksum) {
  const std::vector<std::pair<std::string, std::string>> sections{
      {"points", bytesOf(contents_.mesh.points)},
      {"cells", bytesOf(contents_.mesh.cells)},
      {"neighbour cells", bytesOf(contents_.neighbourCells)},
      {"neighbour faces", bytesOf(contents_.neighbourFaces)},
      {"point array 'U'", bytesOf(contents_.mesh.pointData.find("U")->values)},
      {"point array 'vrf_cache_velocity_gradient'", bytesOf(contents_.mesh.pointData.find(io::kCachedGradientName)->values)}};
  for (const auto& [name, data] : sections) {
    const std::size_t offset = bytes_.find(data);
    ASSERT_NE(offset, std::string::npos) << name;
    EXPECT_EQ(offset % 64, 0u) << name;  // sections are aligned for mapping
    std::string corrupt = bytes_;
    const std::size_t at = offset + data.size() / 2;
    corrupt[at] = static_cast<char>(corrupt[at] ^ 1);
    EXPECT_EQ(oneLineInputErrorOf([&] { (void)io::decodePreparedCache(corrupt, "c.vrfcache", kBudget); }),
              "c.vrfcache: " + name + ": checksum mismatch (the cache is corrupt)");
  }
}

TEST_F(PreparedCacheFile, NotACacheAndOtherVersionsAreRefused) {
  EXPECT_EQ(inputErrorOf([&] { (void)io::decodePreparedCache("<?xml version=\"1.0\"?>", "x.vrfcache", kBudget); }),
            "x.vrfcache: header: not a vrf prepared-data cache (no VRFCACHE magic)");
  std::string other = bytes_;
  // A cache of the first layout (before the derived values) is refused, not misread.
  other[8] = 1;
  EXPECT_EQ(inputErrorOf([&] { (void)io::decodePreparedCache(other, "x.vrfcache", kBudget); }),
            "x.vrfcache: header: cache format version 1; this vrf reads version 2 (run vrf prepare again)");
}

TEST_F(PreparedCacheFile, ADerivedValueNamedTwiceIsRefused) {
  io::PreparedCacheContents twice = tinyContents(source_);
  twice.header.derivedValues.emplace_back("default_step", 0.5);
  const std::string written = writeCache(twice, dir_ / "twice.vrfcache");
  EXPECT_EQ(inputErrorOf([&] { (void)io::decodePreparedCache(written, "twice.vrfcache", kBudget); }),
            "twice.vrfcache: header: derived value 'default_step': appears twice");
}

TEST_F(PreparedCacheFile, TheMemoryBudgetIsCheckedBeforeAllocating) {
  const std::string message = inputErrorOf([&] { (void)io::decodePreparedCache(bytes_, "b.vrfcache", 100); });
  EXPECT_NE(message.find("memory budget"), std::string::npos) << message;
}

TEST_F(PreparedCacheFile, ACellNamingAMissingNodeIsRefused) {
  io::PreparedCacheContents bad = contents_;
  bad.mesh.cells[3][5] = 18;  // one past the last node
  const std::string written = writeCache(bad, dir_ / "bad.vrfcache");
  EXPECT_EQ(inputErrorOf([&] { (void)io::decodePreparedCache(written, "bad.vrfcache", kBudget); }),
            "bad.vrfcache: cells: cell 3 names a node past the 18 nodes");
}

TEST_F(PreparedCacheFile, AFaceTableThatDoesNotPairUpIsRefused) {
  std::vector<mesh::CellId> cells = contents_.neighbourCells;
  // Cell 0's x+ face (1) has cell 1 across; point it at cell 2 instead, which does not name it back.
  ASSERT_EQ(cells[1], 1u);
  cells[1] = 2;
  EXPECT_EQ(inputErrorOf([&] { (void)accel::FaceTopology::fromStored(4, cells, contents_.neighbourFaces, "f.vrfcache"); }),
            "f.vrfcache: face table: cell 0 face 1: names a neighbour that is not a cell of the mesh or does not name it back");
  cells[1] = 4;  // past the cells
  EXPECT_NE(inputErrorOf([&] { (void)accel::FaceTopology::fromStored(4, cells, contents_.neighbourFaces, "f.vrfcache"); }),
            test::kNoInputError);
}

TEST_F(PreparedCacheFile, AStaleOrOrphanedCacheIsRefused) {
  const io::PreparedCacheHeader header = io::readPreparedCacheHeader(cache_);
  EXPECT_NO_THROW(io::checkPreparedCacheFresh(header, "tiny.vrfcache"));
  // Touched: the same size, a later modification time.
  fs::last_write_time(source_, fs::last_write_time(source_) + std::chrono::seconds(3));
  std::string message = oneLineInputErrorOf([&] { io::checkPreparedCacheFresh(header, "tiny.vrfcache"); });
  EXPECT_EQ(message.rfind("tiny.vrfcache: source: stale: ", 0), 0u) << message;
  // Gone.
  fs::remove(source_);
  message = oneLineInputErrorOf([&] { io::checkPreparedCacheFresh(header, "tiny.vrfcache"); });
  EXPECT_NE(message.find("is gone"), std::string::npos) << message;
  // Written by another vrf.
  io::PreparedCacheHeader older = header;
  older.vrfVersion = "0.0.1";
  EXPECT_EQ(inputErrorOf([&] { io::checkPreparedCacheFresh(older, "tiny.vrfcache"); }),
            "tiny.vrfcache: header: stale: written by vrf 0.0.1, this is vrf " VRF_VERSION_STRING " (run vrf prepare again)");
  // readPreparedCache checks freshness before decoding.
  EXPECT_NE(inputErrorOf([&] { (void)io::readPreparedCache(cache_, {kBudget, false}); }).find("is gone"),
            std::string::npos);
}

}  // namespace
}  // namespace vrf
