// The streaming .vtu writer: the exact byte layout (decoded here by a minimal parser of the
// writer's own format), block structure, spool cleanup on failure, and round trips through
// the project's reader (parseVtu).
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>
#include <filesystem>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/temp_directory.h"
#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/io/vtu_reader.h"
#include "vrf/io/vtu_writer.h"

namespace vrf::io {
namespace {

namespace fs = std::filesystem;

/// One DataArray of a decoded file: attributes and the decoded bytes.
struct DecodedArray {
  std::string type, name;
  int components = 1;
  std::vector<std::uint8_t> bytes;
  std::uint64_t blocks = 0, blockSize = 0, lastBlockSize = 0;  ///< Compressed only.
};

std::string attribute(const std::string& tag, const std::string& key) {
  const std::size_t at = tag.find(" " + key + "=\"");
  if (at == std::string::npos) return {};
  const std::size_t begin = at + key.size() + 3;
  return tag.substr(begin, tag.find('"', begin) - begin);
}

std::uint64_t readU64(const std::string& data, std::size_t at) {
  if (at + 8 > data.size()) throw std::runtime_error("truncated header");
  std::uint64_t v;
  std::memcpy(&v, data.data() + at, 8);
  return v;
}

/// Minimal decoder of exactly what the writer produces: appended raw, UInt64 headers.
std::map<std::string, DecodedArray> decode(const std::string& file, bool* compressed = nullptr) {
  const std::size_t appended = file.find("<AppendedData encoding=\"raw\">");
  if (appended == std::string::npos) throw std::runtime_error("no AppendedData");
  const std::size_t base = file.find('_', appended) + 1;
  const bool zlib = file.find("compressor=\"vtkZLibDataCompressor\"") < appended;
  if (compressed) *compressed = zlib;
  std::map<std::string, DecodedArray> out;
  for (std::size_t at = file.find("<DataArray"); at < appended; at = file.find("<DataArray", at + 1)) {
    const std::string tag = file.substr(at, file.find('>', at) - at);
    DecodedArray a;
    a.type = attribute(tag, "type");
    a.name = attribute(tag, "Name");
    const std::string comps = attribute(tag, "NumberOfComponents");
    a.components = comps.empty() ? 1 : std::stoi(comps);
    EXPECT_EQ(attribute(tag, "format"), "appended");
    std::size_t p = base + std::stoull(attribute(tag, "offset"));
    if (!zlib) {
      const std::uint64_t n = readU64(file, p);
      a.bytes.assign(file.begin() + static_cast<std::ptrdiff_t>(p + 8), file.begin() + static_cast<std::ptrdiff_t>(p + 8 + n));
    } else {
      a.blocks = readU64(file, p);
      a.blockSize = readU64(file, p + 8);
      a.lastBlockSize = readU64(file, p + 16);
      std::size_t data = p + 24 + 8 * a.blocks;
      for (std::uint64_t b = 0; b < a.blocks; ++b) {
        const std::uint64_t csize = readU64(file, p + 24 + 8 * b);
        uLongf size = static_cast<uLongf>(b + 1 == a.blocks ? a.lastBlockSize : a.blockSize);
        std::vector<std::uint8_t> block(size);
        if (uncompress(block.data(), &size, reinterpret_cast<const Bytef*>(file.data() + data), static_cast<uLong>(csize)) != Z_OK)
          throw std::runtime_error("bad zlib block");
        a.bytes.insert(a.bytes.end(), block.begin(), block.begin() + static_cast<std::ptrdiff_t>(size));
        data += csize;
      }
    }
    out[a.name] = a;
  }
  return out;
}

template <class T>
std::vector<T> as(const DecodedArray& a) {
  std::vector<T> v(a.bytes.size() / sizeof(T));
  std::memcpy(v.data(), a.bytes.data(), v.size() * sizeof(T));
  return v;
}

/// A 2-cell grid with 12 points and arrays of several types, produced by formulas.
VtuGrid smallGrid(std::vector<std::pair<std::uint64_t, std::uint64_t>>* pointCalls = nullptr) {
  VtuGrid g;
  g.points = 12;
  g.cells = 2;
  g.pointType = ScalarType::Float64;
  g.fillPoints = [pointCalls](std::uint64_t b, std::uint64_t e, std::span<std::byte> out) {
    if (pointCalls) pointCalls->push_back({b, e});
    for (std::uint64_t i = b; i < e; ++i) {
      const double xyz[3] = {static_cast<double>(i % 3), static_cast<double>(i / 3 % 2), static_cast<double>(i / 6)};
      std::memcpy(out.data() + (i - b) * sizeof xyz, xyz, sizeof xyz);
    }
  };
  g.fillConnectivity = [](std::uint64_t b, std::uint64_t e, std::span<std::int64_t> out) {
    for (std::uint64_t c = b; c < e; ++c) {
      const std::int64_t o = static_cast<std::int64_t>(c);
      const std::int64_t ids[8] = {o, o + 1, o + 4, o + 3, o + 6, o + 7, o + 10, o + 9};
      std::copy(ids, ids + 8, out.begin() + static_cast<std::ptrdiff_t>((c - b) * 8));
    }
  };
  g.pointData.push_back({"speed <&\"'>", 1, ScalarType::Float32, 12, [](std::uint64_t b, std::uint64_t e, std::span<std::byte> out) {
                           for (std::uint64_t i = b; i < e; ++i) {
                             const float v = 0.5f * static_cast<float>(i);
                             std::memcpy(out.data() + (i - b) * 4, &v, 4);
                           }
                         }});
  g.cellData.push_back({"tag", 2, ScalarType::Int32, 2, [](std::uint64_t b, std::uint64_t e, std::span<std::byte> out) {
                          for (std::uint64_t i = b; i < e; ++i) {
                            const std::int32_t v[2] = {static_cast<std::int32_t>(i) - 7, 1000};
                            std::memcpy(out.data() + (i - b) * 8, v, 8);
                          }
                        }});
  return g;
}

void checkSmallGrid(const std::map<std::string, DecodedArray>& arrays) {
  ASSERT_EQ(arrays.size(), 6u);
  const auto points = as<double>(arrays.at("Points"));
  ASSERT_EQ(points.size(), 36u);
  EXPECT_EQ(arrays.at("Points").type, "Float64");
  EXPECT_EQ(arrays.at("Points").components, 3);
  EXPECT_EQ(points[3 * 11 + 0], 2.0);
  EXPECT_EQ(points[3 * 11 + 1], 1.0);
  EXPECT_EQ(points[3 * 11 + 2], 1.0);
  EXPECT_EQ(as<std::int64_t>(arrays.at("connectivity")),
            (std::vector<std::int64_t>{0, 1, 4, 3, 6, 7, 10, 9, 1, 2, 5, 4, 7, 8, 11, 10}));
  EXPECT_EQ(arrays.at("connectivity").type, "Int64");
  EXPECT_EQ(as<std::int64_t>(arrays.at("offsets")), (std::vector<std::int64_t>{8, 16}));
  EXPECT_EQ(arrays.at("types").type, "UInt8");
  EXPECT_EQ(arrays.at("types").bytes, (std::vector<std::uint8_t>{12, 12}));
  // The minimal decoder keeps names as written: XML-escaped.
  const auto speed = as<float>(arrays.at("speed &lt;&amp;&quot;&apos;&gt;"));
  ASSERT_EQ(speed.size(), 12u);
  EXPECT_EQ(speed[11], 5.5f);
  EXPECT_EQ(as<std::int32_t>(arrays.at("tag")), (std::vector<std::int32_t>{-7, 1000, -6, 1000}));
  EXPECT_EQ(arrays.at("tag").components, 2);
}

TEST(VtuWriter, UncompressedLayoutDecodes) {
  const test::TemporaryDirectory dir("vtu-writer");
  const fs::path path = dir.path() / "small.vtu";
  writeVtu(smallGrid(), path, {.compress = false});
  const std::string file = readWholeFile(path);
  EXPECT_NE(file.find("<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"),
            std::string::npos);
  EXPECT_NE(file.find("Name=\"speed &lt;&amp;&quot;&apos;&gt;\""), std::string::npos);
  EXPECT_NE(file.find("<Piece NumberOfPoints=\"12\" NumberOfCells=\"2\">"), std::string::npos);
  bool compressed = true;
  const auto arrays = decode(file, &compressed);
  EXPECT_FALSE(compressed);
  checkSmallGrid(arrays);
  EXPECT_EQ(file.substr(file.size() - 30), "\n  </AppendedData>\n</VTKFile>\n");
  EXPECT_EQ(dir.entryCount(), 1u);  // the spool is gone
}

TEST(VtuWriter, CompressedBlocksDecode) {
  const test::TemporaryDirectory dir("vtu-writer");
  const fs::path path = dir.path() / "small.vtu";
  writeVtu(smallGrid(), path, {.compress = true, .compressionLevel = 9, .blockBytes = 64});
  bool compressed = false;
  const auto arrays = decode(readWholeFile(path), &compressed);
  EXPECT_TRUE(compressed);
  checkSmallGrid(arrays);
  // Blocks hold whole tuples: 64 / 24 -> 2 points = 48 bytes per block, 6 blocks, last full.
  EXPECT_EQ(arrays.at("Points").blockSize, 48u);
  EXPECT_EQ(arrays.at("Points").blocks, 6u);
  EXPECT_EQ(arrays.at("Points").lastBlockSize, 48u);
  // 128 connectivity bytes in 64-byte blocks: 2 blocks.
  EXPECT_EQ(arrays.at("connectivity").blocks, 2u);
  EXPECT_EQ(arrays.at("types").blocks, 1u);
  EXPECT_EQ(arrays.at("types").lastBlockSize, 2u);
  EXPECT_EQ(dir.entryCount(), 1u);
}

TEST(VtuWriter, ManyBatchesAreFilledInIncreasingRangesAndCoverAll) {
  const test::TemporaryDirectory dir("vtu-writer");
  VtuGrid g;
  g.points = 10007;  // prime: the last block is partial
  g.cells = 0;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> calls;
  std::mt19937 random(5);
  std::vector<float> coords(3 * g.points);
  for (float& c : coords) c = std::uniform_real_distribution<float>(-1, 1)(random);
  g.fillPoints = [&](std::uint64_t b, std::uint64_t e, std::span<std::byte> out) {
    calls.push_back({b, e});
    ASSERT_EQ(out.size(), (e - b) * 12);
    std::memcpy(out.data(), coords.data() + 3 * b, out.size());
  };
  const fs::path path = dir.path() / "points.vtu";
  writeVtu(g, path, {.compress = true, .compressionLevel = 1, .blockBytes = 1200});
  // 100 points per block, 101 blocks, 16 blocks per fill call.
  ASSERT_EQ(calls.size(), 7u);
  std::uint64_t next = 0;
  for (const auto& [b, e] : calls) {
    EXPECT_EQ(b, next);
    EXPECT_GT(e, b);
    next = e;
  }
  EXPECT_EQ(next, g.points);
  const auto arrays = decode(readWholeFile(path));
  EXPECT_EQ(arrays.at("Points").blocks, 101u);
  EXPECT_EQ(arrays.at("Points").lastBlockSize, 7u * 12u);
  EXPECT_EQ(as<float>(arrays.at("Points")), coords);
  EXPECT_TRUE(arrays.at("connectivity").bytes.empty());
  EXPECT_EQ(arrays.at("connectivity").blocks, 0u);
}

TEST(VtuWriter, ConnectivityBlocksMayCutCellsAndStillMatch) {
  const test::TemporaryDirectory dir("vtu-writer");
  VtuGrid g = smallGrid();
  // 24-byte blocks = 3 ids: blocks start inside cells.
  writeVtu(g, dir.path() / "cut.vtu", {.compress = true, .blockBytes = 24});
  const auto arrays = decode(readWholeFile(dir.path() / "cut.vtu"));
  EXPECT_EQ(arrays.at("connectivity").blocks, 6u);
  checkSmallGrid(arrays);
}

TEST(VtuWriter, FailingProducerLeavesNoFiles) {
  const test::TemporaryDirectory dir("vtu-writer");
  VtuGrid g = smallGrid();
  g.pointData[0].fill = [](std::uint64_t, std::uint64_t, std::span<std::byte>) { throw InputError("producer failed"); };
  for (const bool compress : {true, false}) {
    EXPECT_THROW(writeVtu(g, dir.path() / "broken.vtu", {.compress = compress}), InputError);
    EXPECT_EQ(dir.entryCount(), 0u);
  }
}

TEST(VtuWriter, RejectsInconsistentGridsAndBadPaths) {
  const test::TemporaryDirectory dir("vtu-writer");
  VtuGrid g = smallGrid();
  g.pointData[0].tuples = 11;
  try {
    writeVtu(g, dir.path() / "bad.vtu");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("has 11 tuples, expected 12"), std::string::npos) << e.what();
  }
  g = smallGrid();
  g.pointType = ScalarType::Int32;
  EXPECT_THROW(writeVtu(g, dir.path() / "bad.vtu"), InputError);
  EXPECT_THROW(writeVtu(smallGrid(), dir.path() / "missing" / "dir" / "x.vtu"), InputError);
  EXPECT_THROW(writeVtu(smallGrid(), dir.path() / "bad.vtu", {.compress = true, .compressionLevel = 0}), InputError);
  EXPECT_EQ(dir.entryCount(), 0u);
}

mesh::HexMesh twoCellMesh() {
  mesh::HexMesh m;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i)
        m.points.push_back(Vec3f(0.1f * static_cast<float>(i) + 1e-7f, static_cast<float>(j) / 3.0f, static_cast<float>(k) * 1.7f));
  m.cells.push_back({0, 1, 4, 3, 6, 7, 10, 9});
  m.cells.push_back({1, 2, 5, 4, 7, 8, 11, 10});
  mesh::DataArray velocity{"velocity", 3, {}, ScalarType::Float32};
  for (std::size_t i = 0; i < 36; ++i) velocity.values.push_back(std::sin(static_cast<float>(i)) * 1e-3f);
  mesh::DataArray wide{"pressure", 1, {}, ScalarType::Float64};
  for (std::size_t i = 0; i < 12; ++i) wide.values.push_back(1.0f / static_cast<float>(i + 3));
  mesh::DataArray cellTensor{"J", 9, {}, ScalarType::Float32};
  for (std::size_t i = 0; i < 18; ++i) cellTensor.values.push_back(static_cast<float>(i) - 8.25f);
  m.pointData.add(velocity);
  m.pointData.add(wide);
  m.cellData.add(cellTensor);
  for (std::int64_t i = 0; i < 12; ++i) m.globalNodeIds.push_back((std::int64_t{1} << 40) + 3 * i);
  return m;
}

void expectSameMesh(const mesh::HexMesh& a, const mesh::HexMesh& b) {
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i)
    EXPECT_EQ(std::memcmp(a.points[i].data(), b.points[i].data(), 12), 0) << "point " << i;
  EXPECT_EQ(a.cells, b.cells);
  EXPECT_EQ(a.globalNodeIds, b.globalNodeIds);
  for (const auto* sets : {&a.pointData, &a.cellData}) {
    const mesh::FieldSet& other = sets == &a.pointData ? b.pointData : b.cellData;
    ASSERT_EQ(sets->size(), other.size());
    for (const mesh::DataArray& array : sets->arrays()) {
      const mesh::DataArray* read = other.find(array.name);
      ASSERT_NE(read, nullptr) << array.name;
      EXPECT_EQ(read->components, array.components);
      EXPECT_EQ(read->sourceType, array.sourceType) << array.name;
      ASSERT_EQ(read->values.size(), array.values.size());
      EXPECT_EQ(std::memcmp(read->values.data(), array.values.data(), 4 * array.values.size()), 0) << array.name;
    }
  }
}

TEST(VtuWriter, HexMeshRoundTripsThroughParseVtuBitwise) {
  const test::TemporaryDirectory dir("vtu-writer");
  const mesh::HexMesh original = twoCellMesh();
  for (const bool compress : {true, false}) {
    for (const std::size_t block : {std::size_t{64}, std::size_t{1} << 20}) {
      const fs::path path = dir.path() / "mesh.vtu";
      writeVtu(original, path, {.compress = compress, .blockBytes = block});
      const mesh::HexMesh read = parseVtu(readWholeFile(path), path.string());
      SCOPED_TRACE(std::string(compress ? "compressed" : "raw") + " block " + std::to_string(block));
      expectSameMesh(original, read);
    }
  }
}

TEST(VtuWriter, DescribeMeshWritesGlobalNodeIdsAsInt64) {
  const mesh::HexMesh m = twoCellMesh();
  const VtuGrid g = describeMesh(m);
  ASSERT_EQ(g.pointData.size(), 3u);
  EXPECT_EQ(g.pointData[2].name, "GlobalNodeIds");
  EXPECT_EQ(g.pointData[2].type, ScalarType::Int64);
  EXPECT_EQ(g.pointData[1].type, ScalarType::Float64);  // sourceType Float64 is kept
  EXPECT_EQ(g.cellData[0].components, 9);
}

TEST(VtuWriter, EmptyMeshRoundTrips) {
  const test::TemporaryDirectory dir("vtu-writer");
  const mesh::HexMesh empty;
  for (const bool compress : {true, false}) {
    writeVtu(empty, dir.path() / "empty.vtu", {.compress = compress});
    const mesh::HexMesh read = parseVtu(readWholeFile(dir.path() / "empty.vtu"), "empty.vtu");
    EXPECT_EQ(read.points.size(), 0u);
    EXPECT_EQ(read.cells.size(), 0u);
  }
}

}  // namespace
}  // namespace vrf::io
