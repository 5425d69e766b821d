#include "vrf/io/vtu_reader.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/error_capture.h"
#include "support/temp_directory.h"
#include "vrf/core/parallel.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/io/pvtu_reader.h"

namespace vrf::io {
namespace {

// ---------------------------------------------------------------------------------------------
// A small test-only VTK XML encoder, so every encoding combination can be written and read back.

enum class Format { Ascii, Binary, BinaryOneChunk, AppendedRaw, AppendedBase64 };

struct EncodeOptions {
  Format format = Format::Ascii;
  bool compressed = false;
  bool header64 = false;
  bool bigEndian = false;
  ScalarType pointType = ScalarType::Float32;
  std::size_t blockSize = 40;  ///< Small, so arrays span several zlib blocks with a partial last one.
};

/// Values are given as doubles (exact for every test value) and converted to `type` on encoding.
struct TestArray {
  std::string name;
  ScalarType type = ScalarType::Float32;
  int components = 1;
  std::vector<double> values;
};

std::string base64(std::string_view bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    std::uint32_t bits = 0;
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    for (std::size_t k = 0; k < 3; ++k) bits = (bits << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    for (std::size_t k = 0; k < 4; ++k) out += k <= n ? kAlphabet[(bits >> (18 - 6 * k)) & 63u] : '=';
  }
  return out;
}

std::string zlibCompress(std::string_view bytes) {
  uLongf size = compressBound(static_cast<uLong>(bytes.size()));
  std::string out(size, '\0');
  const int status = compress2(reinterpret_cast<Bytef*>(out.data()), &size,
                               reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uLong>(bytes.size()), 6);
  EXPECT_EQ(status, Z_OK);
  out.resize(size);
  return out;
}

template <class T>
std::string bytesOf(T value, bool bigEndian) {
  std::string out(sizeof(T), '\0');
  std::memcpy(out.data(), &value, sizeof(T));
  if (bigEndian) std::reverse(out.begin(), out.end());
  return out;
}

std::string encodeValues(const TestArray& array, bool bigEndian) {
  std::string out;
  for (double v : array.values) {
    switch (array.type) {
      case ScalarType::Int8:
        out += bytesOf(static_cast<std::int8_t>(v), bigEndian);
        break;
      case ScalarType::UInt8:
        out += bytesOf(static_cast<std::uint8_t>(v), bigEndian);
        break;
      case ScalarType::Int16:
        out += bytesOf(static_cast<std::int16_t>(v), bigEndian);
        break;
      case ScalarType::UInt16:
        out += bytesOf(static_cast<std::uint16_t>(v), bigEndian);
        break;
      case ScalarType::Int32:
        out += bytesOf(static_cast<std::int32_t>(v), bigEndian);
        break;
      case ScalarType::UInt32:
        out += bytesOf(static_cast<std::uint32_t>(v), bigEndian);
        break;
      case ScalarType::Int64:
        out += bytesOf(static_cast<std::int64_t>(v), bigEndian);
        break;
      case ScalarType::UInt64:
        out += bytesOf(static_cast<std::uint64_t>(v), bigEndian);
        break;
      case ScalarType::Float32:
        out += bytesOf(static_cast<float>(v), bigEndian);
        break;
      case ScalarType::Float64:
        out += bytesOf(v, bigEndian);
        break;
    }
  }
  return out;
}

std::string asciiValues(const TestArray& array) {
  std::ostringstream out;
  out.precision(array.type == ScalarType::Float32 ? 9 : 17);
  for (double v : array.values) {
    if (array.type == ScalarType::Float32)
      out << static_cast<float>(v) << ' ';
    else if (isFloating(array.type))
      out << v << ' ';
    else
      out << static_cast<long long>(v) << ' ';
  }
  return out.str();
}

class Encoder {
 public:
  explicit Encoder(EncodeOptions options) : options_(options) {}

  std::string word(std::uint64_t value) const {
    return options_.header64 ? bytesOf(value, options_.bigEndian)
                             : bytesOf(static_cast<std::uint32_t>(value), options_.bigEndian);
  }

  /// Header and data of one binary array: [size] + data, or the zlib block layout
  /// [nblocks, blocksize, lastblocksize, csize...] + the concatenated compressed blocks.
  std::pair<std::string, std::string> binary(const std::string& data) const {
    if (!options_.compressed) return {word(data.size()), data};
    const std::size_t blocks = (data.size() + options_.blockSize - 1) / options_.blockSize;
    std::string header = word(blocks) + word(options_.blockSize) + word(data.size() % options_.blockSize);
    std::string compressed;
    for (std::size_t b = 0; b < blocks; ++b) {
      const std::string block = zlibCompress(std::string_view(data).substr(b * options_.blockSize, options_.blockSize));
      header += word(block.size());
      compressed += block;
    }
    return {header, compressed};
  }

  std::string dataArray(const TestArray& array) {
    std::string element = "<DataArray type=\"" + std::string(xmlName(array.type)) + "\" Name=\"" + array.name +
                          "\" NumberOfComponents=\"" + std::to_string(array.components) + "\" ";
    if (options_.format == Format::Ascii)
      return element + "format=\"ascii\">\n" + asciiValues(array) + "\n</DataArray>\n";
    const auto [header, data] = binary(encodeValues(array, options_.bigEndian));
    // VTK encodes a compressed array's header and data as separately padded base64 chunks.
    const std::string encoded = options_.compressed ? base64(header) + base64(data) : base64(header + data);
    switch (options_.format) {
      case Format::Binary:
        return element + "format=\"binary\">\n  " + encoded + "\n</DataArray>\n";
      case Format::BinaryOneChunk:
        return element + "format=\"binary\">" + base64(header + data) + "</DataArray>\n";
      case Format::AppendedRaw:
        element += "format=\"appended\" offset=\"" + std::to_string(payload_.size()) + "\"/>\n";
        payload_ += header + data;
        return element;
      case Format::AppendedBase64:
        element += "format=\"appended\" offset=\"" + std::to_string(payload_.size()) + "\"/>\n";
        payload_ += encoded;
        return element;
      case Format::Ascii:
        break;
    }
    return element;
  }

  std::string file(const std::string& pieces) const {
    std::string text = "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"";
    text += options_.bigEndian ? "BigEndian" : "LittleEndian";
    text += "\" header_type=\"";
    text += options_.header64 ? "UInt64" : "UInt32";
    text += "\"";
    if (options_.compressed) text += " compressor=\"vtkZLibDataCompressor\"";
    text += ">\n<UnstructuredGrid>\n" + pieces + "</UnstructuredGrid>\n";
    if (options_.format == Format::AppendedRaw || options_.format == Format::AppendedBase64) {
      text += "<AppendedData encoding=\"";
      text += options_.format == Format::AppendedRaw ? "raw" : "base64";
      text += "\">\n   _" + payload_ + "\n</AppendedData>\n";
    }
    return text + "</VTKFile>\n";
  }

 private:
  EncodeOptions options_;
  std::string payload_;
};

// ---------------------------------------------------------------------------------------------
// The 2x1x1 box: nodes (i, j, k) with i in 0..2, j, k in 0..1, node id i + 3 (j + 2 k).

constexpr std::size_t kBoxNodes = 12;

double boxX(std::size_t i) { return 0.3 + 0.1 * static_cast<double>(i); }

std::vector<double> boxCoordinates() {
  std::vector<double> xyz;
  for (std::size_t k = 0; k < 2; ++k)
    for (std::size_t j = 0; j < 2; ++j)
      for (std::size_t i = 0; i < 3; ++i) {
        xyz.push_back(boxX(i));
        xyz.push_back(-0.7 * static_cast<double>(j));
        xyz.push_back(1.25 * static_cast<double>(k) + 1e-3);
      }
  return xyz;
}

std::vector<double> boxConnectivity() {
  std::vector<double> ids;
  for (double i = 0; i < 2; ++i)
    for (double k = 0; k < 2; ++k) {
      const double base = i + 6 * k;
      for (double id : {base, base + 1, base + 4, base + 3}) ids.push_back(id);
    }
  return ids;
}

/// Point arrays of the box: one per type family, values chosen to expose conversion errors.
std::vector<TestArray> boxPointArrays() {
  TestArray p{"p", ScalarType::Float64, 1, {}};
  TestArray u{"U", ScalarType::Float32, 3, {}};
  TestArray flag{"flag", ScalarType::UInt8, 1, {}};
  TestArray temp{"temp", ScalarType::Int16, 1, {}};
  TestArray ids{"GlobalNodeIds", ScalarType::Int64, 1, {}};
  for (std::size_t n = 0; n < kBoxNodes; ++n) {
    const auto d = static_cast<double>(n);
    p.values.push_back(d / 3.0);
    for (int c = 0; c < 3; ++c) u.values.push_back(d + 0.125 * c - 1.0);
    flag.values.push_back(20.0 * d);
    temp.values.push_back(-100.0 * d);
    ids.values.push_back(1e12 + 7.0 * d);
  }
  return {p, u, flag, temp, ids};
}

std::vector<TestArray> boxCellArrays() {
  return {{"cellID", ScalarType::Int32, 1, {5, -6}},
          {"rank", ScalarType::Int8, 1, {-3, 4}},
          {"count", ScalarType::UInt64, 1, {1099511627776.0, 3}},
          {"w", ScalarType::UInt16, 1, {65535, 1}},
          {"z", ScalarType::UInt32, 2, {4000000000.0, 1, 2, 3}}};
}

std::string boxPiece(Encoder& encoder, const EncodeOptions& options) {
  const ScalarType connectivityType = options.header64 ? ScalarType::Int64 : ScalarType::Int32;
  const ScalarType offsetsType = options.bigEndian ? ScalarType::UInt32 : ScalarType::Int64;
  std::string piece = "<Piece NumberOfPoints=\"12\" NumberOfCells=\"2\">\n<PointData>\n";
  for (const TestArray& array : boxPointArrays()) piece += encoder.dataArray(array);
  piece += "</PointData>\n<CellData>\n";
  for (const TestArray& array : boxCellArrays()) piece += encoder.dataArray(array);
  piece += "</CellData>\n<Points>\n";
  piece += encoder.dataArray({"Points", options.pointType, 3, boxCoordinates()});
  piece += "</Points>\n<Cells>\n";
  piece += encoder.dataArray({"connectivity", connectivityType, 1, boxConnectivity()});
  piece += encoder.dataArray({"offsets", offsetsType, 1, {8, 16}});
  piece += encoder.dataArray({"types", ScalarType::UInt8, 1, {12, 12}});
  return piece + "</Cells>\n</Piece>\n";
}

std::string encodeBox(const EncodeOptions& options) {
  Encoder encoder(options);
  const std::string piece = boxPiece(encoder, options);
  return encoder.file(piece);
}

/// Float32 points were rounded by the encoder, Float64 ones by the reader: the same float.
void expectBox(const mesh::HexMesh& mesh) {
  ASSERT_EQ(mesh.nodeCount(), kBoxNodes);
  ASSERT_EQ(mesh.cellCount(), 2u);
  const std::vector<double> xyz = boxCoordinates();
  for (std::size_t n = 0; n < kBoxNodes; ++n)
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(mesh.points[n][c], static_cast<float>(xyz[3 * n + static_cast<std::size_t>(c)]))
          << "node " << n << " component " << c;
  EXPECT_EQ(mesh.cells[0], (mesh::Hex{0, 1, 4, 3, 6, 7, 10, 9}));
  EXPECT_EQ(mesh.cells[1], (mesh::Hex{1, 2, 5, 4, 7, 8, 11, 10}));

  ASSERT_EQ(mesh.globalNodeIds.size(), kBoxNodes);
  EXPECT_EQ(mesh.globalNodeIds[11], 1000000000077);
  EXPECT_EQ(mesh.pointData.find("GlobalNodeIds"), nullptr);  // ids are not a render field
  ASSERT_EQ(mesh.pointData.size(), 4u);
  const std::vector<TestArray> pointArrays = boxPointArrays();
  for (std::size_t a = 0; a < 4; ++a) {
    const mesh::DataArray* array = mesh.pointData.find(pointArrays[a].name);
    ASSERT_NE(array, nullptr) << pointArrays[a].name;
    EXPECT_EQ(array->components, pointArrays[a].components);
    EXPECT_EQ(array->sourceType, pointArrays[a].type);
    ASSERT_EQ(array->values.size(), pointArrays[a].values.size());
    for (std::size_t i = 0; i < array->values.size(); ++i)
      EXPECT_EQ(array->values[i], static_cast<float>(pointArrays[a].values[i])) << array->name << " " << i;
  }
  EXPECT_EQ(mesh.pointData.find("p")->values[1], static_cast<float>(1.0 / 3.0));
  EXPECT_EQ(mesh.pointData.find("temp")->values[11], -1100.0f);
  EXPECT_EQ(mesh.pointData.find("flag")->values[11], 220.0f);
  ASSERT_EQ(mesh.cellData.size(), 5u);
  EXPECT_EQ(mesh.cellData.find("cellID")->values, (std::vector<float>{5.0f, -6.0f}));
  EXPECT_EQ(mesh.cellData.find("rank")->values, (std::vector<float>{-3.0f, 4.0f}));
  EXPECT_EQ(mesh.cellData.find("count")->values, (std::vector<float>{1099511627776.0f, 3.0f}));
  EXPECT_EQ(mesh.cellData.find("w")->values, (std::vector<float>{65535.0f, 1.0f}));
  EXPECT_EQ(mesh.cellData.find("z")->values, (std::vector<float>{4e9f, 1.0f, 2.0f, 3.0f}));
  EXPECT_EQ(mesh.cellData.find("z")->components, 2);
  EXPECT_EQ(mesh.cellData.find("count")->sourceType, ScalarType::UInt64);
}

// ---------------------------------------------------------------------------------------------
// Every encoding combination reads back exactly.

std::string formatName(Format format) {
  switch (format) {
    case Format::Ascii:
      return "Ascii";
    case Format::Binary:
      return "Binary";
    case Format::BinaryOneChunk:
      return "BinaryOneChunk";
    case Format::AppendedRaw:
      return "AppendedRaw";
    case Format::AppendedBase64:
      return "AppendedBase64";
  }
  return "";
}

std::vector<EncodeOptions> allCombinations() {
  std::vector<EncodeOptions> list;
  for (Format format :
       {Format::Ascii, Format::Binary, Format::BinaryOneChunk, Format::AppendedRaw, Format::AppendedBase64})
    for (bool compressed : {false, true})
      for (bool header64 : {false, true})
        for (bool bigEndian : {false, true})
          for (ScalarType pointType : {ScalarType::Float32, ScalarType::Float64}) {
            if (format == Format::Ascii && (compressed || header64 || bigEndian)) continue;
            list.push_back({format, compressed, header64, bigEndian, pointType});
          }
  return list;
}

class VtuEncodings : public ::testing::TestWithParam<EncodeOptions> {};

TEST_P(VtuEncodings, ReadsBoxExactly) {
  const std::string text = encodeBox(GetParam());
  expectBox(parseVtu(text, "box.vtu"));
}

INSTANTIATE_TEST_SUITE_P(AllFormats, VtuEncodings, ::testing::ValuesIn(allCombinations()),
                         [](const ::testing::TestParamInfo<EncodeOptions>& param) {
                           const EncodeOptions& o = param.param;
                           return formatName(o.format) + (o.compressed ? "Zlib" : "") + (o.header64 ? "H64" : "H32") +
                                  (o.bigEndian ? "Big" : "Little") + std::string(xmlName(o.pointType));
                         });

TEST(VtuReader, Float64PointsAreRoundedToFloat) {
  const mesh::HexMesh mesh =
      parseVtu(encodeBox({Format::AppendedRaw, false, true, false, ScalarType::Float64}), "box.vtu");
  // 0.3 + 0.1 is not 0.4 in double; the reader rounds the stored double once.
  EXPECT_EQ(mesh.points[1].x(), static_cast<float>(0.3 + 0.1));
  EXPECT_EQ(mesh.points[3].y(), -0.7f);
  EXPECT_EQ(mesh.points[6].z(), 1.251f);
}

TEST(VtuReader, OneZlibBlockAndEmptyLastBlock) {
  for (std::size_t blockSize : {std::size_t{1} << 16, std::size_t{8}}) {
    // 8-byte blocks divide every array here exactly, so lastblocksize is 0 (a full last block).
    EncodeOptions options{Format::AppendedBase64, true, false, false, ScalarType::Float64, blockSize};
    expectBox(parseVtu(encodeBox(options), "box.vtu"));
  }
}

TEST(VtuReader, MergesMultiplePiecesInOneFile) {
  // Two pieces, one cell each, repeating the 4 nodes of their shared face (x = 0.4).
  EncodeOptions options{Format::Binary, true, true, false, ScalarType::Float32};
  Encoder encoder(options);
  std::string pieces;
  const std::vector<double> xyz = boxCoordinates();
  for (std::size_t cell = 0; cell < 2; ++cell) {
    std::vector<double> points;
    std::vector<double> p;
    for (std::size_t n = 0; n < kBoxNodes; ++n) {
      const std::size_t i = n % 3;
      if (i != cell && i != cell + 1) continue;
      points.insert(points.end(), xyz.begin() + static_cast<std::ptrdiff_t>(3 * n),
                    xyz.begin() + static_cast<std::ptrdiff_t>(3 * n + 3));
      p.push_back(static_cast<double>(n) + 0.5 * static_cast<double>(cell));
    }
    pieces += "<Piece NumberOfPoints=\"8\" NumberOfCells=\"1\">\n<PointData>\n";
    pieces += encoder.dataArray({"p", ScalarType::Float32, 1, p});
    pieces += "</PointData>\n<CellData>\n" +
              encoder.dataArray({"c", ScalarType::Int32, 1, {10.0 + static_cast<double>(cell)}});
    pieces += "</CellData>\n<Points>\n" + encoder.dataArray({"Points", ScalarType::Float32, 3, points});
    pieces +=
        "</Points>\n<Cells>\n" + encoder.dataArray({"connectivity", ScalarType::Int64, 1, {0, 1, 3, 2, 4, 5, 7, 6}});
    pieces += encoder.dataArray({"offsets", ScalarType::Int64, 1, {8}});
    pieces += encoder.dataArray({"types", ScalarType::UInt8, 1, {12}}) + "</Cells>\n</Piece>\n";
  }
  const mesh::HexMesh mesh = parseVtu(encoder.file(pieces), "two.vtu");
  ASSERT_EQ(mesh.nodeCount(), kBoxNodes);
  ASSERT_EQ(mesh.cellCount(), 2u);
  EXPECT_EQ(mesh.cells[0], (mesh::Hex{0, 1, 3, 2, 4, 5, 7, 6}));
  // Piece 1 reuses nodes 1, 3, 5, 7 of piece 0 and adds 4 nodes at x = 0.5.
  EXPECT_EQ(mesh.cells[1], (mesh::Hex{1, 8, 9, 3, 5, 10, 11, 7}));
  EXPECT_EQ(mesh.points[8].x(), static_cast<float>(boxX(2)));
  // A shared node keeps the first piece's value (node (1,0,0) is file node 1: 1.0, not 1.5).
  EXPECT_EQ(mesh.pointData.find("p")->values[1], 1.0f);
  EXPECT_EQ(mesh.pointData.find("p")->values[8], 2.5f);
  EXPECT_EQ(mesh.cellData.find("c")->values, (std::vector<float>{10.0f, 11.0f}));
}

TEST(VtuReader, ReadsVoxelsAsHexahedra) {
  const std::string text = R"(<VTKFile type="UnstructuredGrid" version="0.1">
<UnstructuredGrid><Piece NumberOfPoints="8" NumberOfCells="1">
<Points><DataArray type="Float32" NumberOfComponents="3" format="ascii">
0 0 0  1 0 0  0 1 0  1 1 0  0 0 1  1 0 1  0 1 1  1 1 1</DataArray></Points>
<Cells><DataArray type="Int32" Name="connectivity" format="ascii">0 1 2 3 4 5 6 7</DataArray>
<DataArray type="Int32" Name="offsets" format="ascii">8</DataArray>
<DataArray type="UInt8" Name="types" format="ascii">11</DataArray></Cells>
</Piece></UnstructuredGrid></VTKFile>)";
  const mesh::HexMesh mesh = parseVtu(text, "voxel.vtu");
  ASSERT_EQ(mesh.cellCount(), 1u);
  EXPECT_EQ(mesh.cells[0], (mesh::Hex{0, 1, 3, 2, 4, 5, 7, 6}));
  EXPECT_EQ(mesh.voxelsConverted, 1u);
}

TEST(VtuReader, AcceptsBase64WithoutPadding) {
  // Some writers drop the trailing '='; uncompressed arrays are one chunk, so only the end pads.
  const std::string padded = encodeBox({Format::Binary, false, false, false, ScalarType::Float64});
  std::string text;
  std::size_t removed = 0;
  for (std::size_t at = 0; at < padded.size();) {
    const std::size_t body = padded.find("format=\"binary\">", at);
    if (body == std::string::npos) {
      text += padded.substr(at);
      break;
    }
    const std::size_t data = body + std::string_view("format=\"binary\">").size();
    const std::size_t close = padded.find("</DataArray>", data);
    text += padded.substr(at, data - at);
    for (char c : padded.substr(data, close - data)) {
      if (c == '=')
        ++removed;
      else
        text += c;
    }
    at = close;
  }
  EXPECT_GT(removed, 0u);
  expectBox(parseVtu(text, "nopad.vtu"));
}

TEST(VtuReader, AsciiValuesAroundInformationKey) {
  // ParaView may put <InformationKey> elements inside a DataArray, next to its values.
  const std::string text = R"(<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian">
<UnstructuredGrid><Piece NumberOfPoints="8" NumberOfCells="1">
<PointData><DataArray type="Float32" Name="s" format="ascii">0 1 2 3
<InformationKey name="L2_NORM_RANGE" location="vtkDataArray" length="2"><Value index="0">9</Value></InformationKey>
4 5 6 7</DataArray></PointData>
<Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">
0 0 0  1 0 0  1 1 0  0 1 0  0 0 1  1 0 1  1 1 1  0 1 1</DataArray></Points>
<Cells><DataArray type="Int64" Name="connectivity" format="ascii">0 1 2 3 4 5 6 7</DataArray>
<DataArray type="Int64" Name="offsets" format="ascii">8</DataArray>
<DataArray type="Int64" Name="types" format="ascii">12</DataArray>
<DataArray type="Int64" Name="faces" format="ascii"></DataArray></Cells>
</Piece></UnstructuredGrid></VTKFile>)";
  const mesh::HexMesh mesh = parseVtu(text, "info.vtu");
  EXPECT_EQ(mesh.pointData.find("s")->values, (std::vector<float>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(mesh.points[6], Vec3f(1.0f, 1.0f, 1.0f));
}

TEST(VtuReader, ErrorInSecondPieceNamesIt) {
  std::string text = encodeBox({Format::Ascii});
  const std::size_t begin = text.find("<Piece");
  const std::size_t end = text.find("</Piece>") + 9;
  std::string second = text.substr(begin, end - begin);
  second.replace(second.find("8 16"), 4, "8 17");
  text.insert(end, second);
  const std::string message = test::inputErrorOf([&] { parseVtu(text, "two.vtu"); });
  EXPECT_EQ(message.rfind("two.vtu: Piece 1 DataArray \"connectivity\" (line ", 0), 0u) << message;
  EXPECT_NE(message.find("holds 16 values, expected 17 (the last offset 17 x 1 components)"), std::string::npos)
      << message;
}

// ---------------------------------------------------------------------------------------------
// Errors built in code, where a file in the corpus would hide what is being tested.

std::string appendedHeader(const std::string& compressor) {
  return "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt32\"" +
         compressor +
         ">\n<UnstructuredGrid><Piece NumberOfPoints=\"100000000\" NumberOfCells=\"0\">\n"
         "<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"appended\" offset=\"0\"/></Points>\n"
         "</Piece></UnstructuredGrid>\n<AppendedData encoding=\"raw\">_";
}

TEST(VtuReaderErrors, RejectsZipBombBeforeAllocating) {
  // One block claiming 1.2 GB from 20 compressed bytes: more than deflate can ever produce.
  Encoder words({Format::AppendedRaw, true});
  const std::string header = words.word(1) + words.word(1200000000) + words.word(1200000000) + words.word(20);
  const std::string text = appendedHeader(" compressor=\"vtkZLibDataCompressor\"") + header + std::string(20, 'x') +
                           "</AppendedData></VTKFile>";
  const std::string message = test::inputErrorOf([&] { parseVtu(text, "bomb.vtu"); });
  EXPECT_NE(message.find("bomb.vtu: Points DataArray (line 3): block 0 claims 1200000000 bytes from 20"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("maximum ratio"), std::string::npos) << message;
}

TEST(VtuReaderErrors, RejectsDeclaredSizeBeyondTheFile) {
  Encoder words({Format::AppendedRaw});
  const std::string text = appendedHeader("") + words.word(1200000000) + "abcd</AppendedData></VTKFile>";
  const std::string message = test::inputErrorOf([&] { parseVtu(text, "short.vtu"); });
  EXPECT_NE(message.find("declares 1200000000 bytes but only 4 remain"), std::string::npos) << message;
}

TEST(VtuReaderErrors, NamesTheArrayAndLine) {
  std::string text = encodeBox({Format::Ascii});
  const std::size_t at = text.find("8 16");
  text.replace(at, 4, "16 8");
  const std::string message = test::inputErrorOf([&] { parseVtu(text, "box.vtu"); });
  EXPECT_EQ(message.rfind("box.vtu: DataArray \"offsets\" (line ", 0), 0u) << message;
  EXPECT_NE(message.find("offsets must not decrease: cell 1 ends at 8 after 16"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

TEST(VtuReaderErrors, BadZlibBlockIsAnInputError) {
  std::string text = encodeBox({Format::AppendedRaw, true});
  // Flip bytes inside the appended payload: some array's zlib stream goes bad.
  const std::size_t start = text.find('_', text.find("<AppendedData")) + 1;
  for (std::size_t i = start + 40; i < start + 60; ++i) text[i] = static_cast<char>(text[i] ^ 0x5a);
  const std::string message = test::inputErrorOf([&] { parseVtu(text, "box.vtu"); });
  EXPECT_EQ(message.rfind("box.vtu: DataArray \"", 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

/// Same nodes, cells, ids and arrays (names, components, source types, values), bit for bit.
void expectSameMesh(const mesh::HexMesh& actual, const mesh::HexMesh& expected) {
  EXPECT_EQ(actual.points, expected.points);
  EXPECT_EQ(actual.cells, expected.cells);
  EXPECT_EQ(actual.globalNodeIds, expected.globalNodeIds);
  for (const auto& [got, want] : {std::pair{&actual.pointData, &expected.pointData},
                                  std::pair{&actual.cellData, &expected.cellData}}) {
    ASSERT_EQ(got->size(), want->size());
    for (std::size_t a = 0; a < want->size(); ++a) {
      const mesh::DataArray& g = got->arrays()[a];
      const mesh::DataArray& w = want->arrays()[a];
      EXPECT_EQ(g.name, w.name);
      EXPECT_EQ(g.components, w.components) << w.name;
      EXPECT_EQ(g.sourceType, w.sourceType) << w.name;
      EXPECT_EQ(g.values, w.values) << w.name;
    }
  }
}

TEST(VtuReaderErrors, EveryTruncationFailsCleanly) {
  // Cutting a valid file anywhere gives a one-line InputError naming the file, except where every
  // byte of data is still there; such a cut must load the uncut mesh. For inline data that means
  // the whole document ("</VTKFile>" kept, only the trailing newline cut). Appended data is read
  // by offset, as VTK's own reader does, without parsing past <AppendedData>: a cut that keeps the
  // payload and loses only its closing tags loads too (base64's '=' padding holds no data and
  // may go as well), one byte less of payload does not.
  for (Format format : {Format::Ascii, Format::Binary, Format::BinaryOneChunk, Format::AppendedRaw,
                        Format::AppendedBase64}) {
    for (bool compressed : {false, true}) {
      if (format == Format::Ascii && compressed) continue;
      SCOPED_TRACE(formatName(format) + (compressed ? " zlib" : ""));
      const std::string text = encodeBox({format, compressed, true});
      const mesh::HexMesh whole = parseVtu(text, "whole.vtu");
      expectBox(whole);
      const std::string closing = "</VTKFile>";
      const std::size_t documentEnd = text.rfind(closing) + closing.size();
      ASSERT_EQ(text.substr(documentEnd), "\n");
      const bool appended = format == Format::AppendedRaw || format == Format::AppendedBase64;
      // The encoder ends the payload with "\n</AppendedData>".
      std::size_t dataEnd = appended ? text.rfind("\n</AppendedData>") : documentEnd;
      ASSERT_NE(dataEnd, std::string::npos);
      if (format == Format::AppendedBase64)
        while (text[dataEnd - 1] == '=') --dataEnd;
      std::size_t loaded = 0;
      for (std::size_t cut = 0; cut < text.size(); ++cut) {
        const bool mayLoad = cut >= dataEnd;
        try {
          const mesh::HexMesh mesh = parseVtu(std::string_view(text).substr(0, cut), "cut.vtu");
          ++loaded;
          EXPECT_TRUE(mayLoad) << "a cut at byte " << cut << " of " << text.size() << " loaded";
          expectSameMesh(mesh, whole);
        } catch (const InputError& error) {
          EXPECT_EQ(std::string(error.what()).rfind("cut.vtu: ", 0), 0u) << "cut " << cut << ": " << error.what();
          EXPECT_EQ(std::string(error.what()).find('\n'), std::string::npos) << "cut " << cut;
        }
      }
      EXPECT_EQ(loaded, text.size() - dataEnd) << "every cut that keeps all the data loads";
    }
  }
}

// ---------------------------------------------------------------------------------------------
// A hand-written fixture. Files written by VTK and foamToVTK themselves are tested in
// real_writer_fixtures_test.cpp.

std::string dataPath(const std::string& name) { return std::string(VRF_TEST_SOURCE_DIR) + "/data/vtu/" + name; }

TEST(VtuFixtures, HandWrittenAscii) {
  const mesh::HexMesh mesh = parseVtu(readWholeFile(dataPath("hex_ascii.vtu")), "hex_ascii.vtu");
  ASSERT_EQ(mesh.nodeCount(), 12u);
  ASSERT_EQ(mesh.cellCount(), 2u);
  EXPECT_EQ(mesh.points[11], Vec3f(2.0f, 1.0f, 1.0f));
  EXPECT_EQ(mesh.cells[1], (mesh::Hex{1, 2, 5, 4, 7, 8, 11, 10}));
  const mesh::DataArray* u = mesh.pointData.find("U");
  ASSERT_NE(u, nullptr);
  EXPECT_EQ(u->components, 3);
  EXPECT_EQ(u->at(5, 0), 1.5f);
  EXPECT_EQ(u->at(5, 2), -0.25f);
  EXPECT_EQ(mesh.cellData.find("p")->values, (std::vector<float>{1e-3f, -2.5e6f}));
}

// ---------------------------------------------------------------------------------------------
// The malformed corpus: every file must fail with a one-line InputError naming it.

TEST(VtuCorpus, EveryFileFailsWithItsMessage) {
  const std::filesystem::path corpus = std::filesystem::path(VRF_TEST_SOURCE_DIR) / "corpus";
  std::ifstream list(corpus / "vtu.tsv");
  ASSERT_TRUE(list) << "missing tests/corpus/vtu.tsv";
  std::string line;
  std::size_t files = 0;
  while (std::getline(list, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t tab = line.find('\t');
    ASSERT_NE(tab, std::string::npos) << line;
    const std::string name = line.substr(0, tab);
    const std::string expected = line.substr(tab + 1);
    const std::filesystem::path path = corpus / name;
    ASSERT_TRUE(std::filesystem::exists(path)) << name;
    std::string message;
    try {
      if (path.extension() == ".pvtu")
        readPvtu(path);
      else
        parseVtu(readWholeFile(path), path.string());
      ADD_FAILURE() << name << " was accepted";
    } catch (const InputError& error) {
      message = error.what();
    }
    SCOPED_TRACE(name + ": " + message);
    EXPECT_NE(message.find(name), std::string::npos);
    EXPECT_NE(message.find(expected), std::string::npos) << "expected: " << expected;
    EXPECT_EQ(message.find('\n'), std::string::npos);
    ++files;
  }
  EXPECT_GE(files, 13u);
}

// ---------------------------------------------------------------------------------------------
// Issue 13: the memory budget and duplicate array names.

TEST(VtuReaderLimits, MemoryBudgetStopsAZlibBombBeforeInflating) {
  // 100 M points (1.2 GB) from 1145 copies of one 1 MiB block of zeros: every block passes the
  // ratio check, so only the budget stops it, from the header, before any block is inflated.
  const std::string zeros(std::size_t{1} << 20, '\0');
  const std::string block = zlibCompress(zeros);
  const std::uint64_t total = 1200000000, blockSize = zeros.size();
  const std::uint64_t blocks = (total + blockSize - 1) / blockSize;
  Encoder words({Format::AppendedRaw, true});
  std::string header = words.word(blocks) + words.word(blockSize) + words.word(total - (blocks - 1) * blockSize);
  std::string payload;
  for (std::uint64_t b = 0; b < blocks; ++b) {
    header += words.word(block.size());
    payload += block;
  }
  const std::string text =
      appendedHeader(" compressor=\"vtkZLibDataCompressor\"") + header + payload + "</AppendedData></VTKFile>";
  ASSERT_LT(text.size(), 4u << 20);
  const std::string message = test::inputErrorOf([&] { parseVtu(text, "bomb.vtu", std::uint64_t{64} << 20); });
  EXPECT_EQ(message.rfind("bomb.vtu: Points DataArray (line 3): this array brings the read to an estimated ", 0), 0u)
      << message;
  // The estimate: the file twice (bytes and XML copy) and 8 B kept per coordinate value (the
  // floats, then the points): already past the budget before the 1.2 GB buffer is considered.
  const std::uint64_t estimate = 2 * text.size() + total / 4 * 8;
  EXPECT_NE(message.find(describeBytes(estimate)), std::string::npos) << message << " vs " << describeBytes(estimate);
  EXPECT_NE(message.find("more than the memory budget of 64.0 MiB (raise it with --max-memory)"), std::string::npos)
      << message;
}

TEST(VtuReaderLimits, AnOrdinaryFileFitsASmallBudget) {
  const std::string text = encodeBox({Format::AppendedRaw, true});
  EXPECT_EQ(parseVtu(text, "box.vtu", std::uint64_t{1} << 20).cellCount(), 2u);
  // Below the file's own size (held twice) nothing can be read.
  const std::string message = test::inputErrorOf([&] { parseVtu(text, "box.vtu", text.size()); });
  EXPECT_EQ(message.rfind("box.vtu: the file brings the read to an estimated ", 0), 0u) << message;
}

TEST(VtuReaderLimits, DuplicateArrayNamesAreRefusedNamingBoth) {
  std::string text = encodeBox({Format::Ascii});
  const std::size_t at = text.find("</PointData>");
  ASSERT_NE(at, std::string::npos);
  text.insert(at, "<DataArray type=\"Float32\" Name=\"p\" format=\"ascii\">1 2 3 4 5 6 7 8 9 10 11 12</DataArray>\n");
  const std::string message = test::inputErrorOf([&] { parseVtu(text, "dup.vtu"); });
  EXPECT_NE(message.find("PointData holds a second array named \"p\" (the first is DataArray \"p\" (line "),
            std::string::npos)
      << message;
  EXPECT_EQ(message.rfind("dup.vtu: DataArray \"p\" (line ", 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Parallel decoding: an n x n x n grid of hexahedra, large enough for many zlib blocks and
// several chunks per array, reads to the same mesh, bit for bit, on 1 thread and on several, in
// every encoding; a defect gives the same message whatever the thread count.

struct GridFile {
  std::size_t n = 16;
  bool firstCellVoxel = false;  ///< Cell 0 written as a VTK_VOXEL: not the all-hexahedra layout.
};

std::size_t gridNode(std::size_t n, std::size_t i, std::size_t j, std::size_t k) {
  return i + (n + 1) * (j + (n + 1) * k);
}

/// The hexahedron (VTK order) of grid cell (i, j, k): the value the reader must produce.
mesh::Hex gridHex(std::size_t n, std::size_t i, std::size_t j, std::size_t k) {
  const auto id = [&](std::size_t di, std::size_t dj, std::size_t dk) {
    return static_cast<mesh::NodeId>(gridNode(n, i + di, j + dj, k + dk));
  };
  return {id(0, 0, 0), id(1, 0, 0), id(1, 1, 0), id(0, 1, 0), id(0, 0, 1), id(1, 0, 1), id(1, 1, 1), id(0, 1, 1)};
}

std::string encodeGrid(const EncodeOptions& options, const GridFile& grid) {
  const std::size_t n = grid.n;
  const std::size_t nodes = (n + 1) * (n + 1) * (n + 1);
  const std::size_t cells = n * n * n;
  TestArray points{"Points", options.pointType, 3, {}};
  TestArray velocity{"velocity", ScalarType::Float32, 3, {}};
  TestArray pressure{"p", ScalarType::Float64, 1, {}};
  for (std::size_t k = 0; k <= n; ++k)
    for (std::size_t j = 0; j <= n; ++j)
      for (std::size_t i = 0; i <= n; ++i) {
        const auto x = static_cast<double>(i) * 0.25, y = static_cast<double>(j) * 0.5, z = static_cast<double>(k);
        points.values.insert(points.values.end(), {x, y - 3.0, z + 0.125});
        velocity.values.insert(velocity.values.end(), {y, -x, 0.5 * z});
        pressure.values.push_back(x / 3.0 + y);
      }
  TestArray connectivity{"connectivity", options.header64 ? ScalarType::Int64 : ScalarType::UInt32, 1, {}};
  TestArray offsets{"offsets", ScalarType::Int64, 1, {}};
  TestArray types{"types", ScalarType::UInt8, 1, {}};
  TestArray cellId{"cellId", ScalarType::Int32, 1, {}};
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t i = 0; i < n; ++i) {
        const mesh::Hex hex = gridHex(n, i, j, k);
        const bool voxel = grid.firstCellVoxel && i + j + k == 0;
        for (std::size_t c = 0; c < 8; ++c)
          connectivity.values.push_back(voxel ? hex[static_cast<std::size_t>(mesh::kVoxelToHex[c])] : hex[c]);
        offsets.values.push_back(static_cast<double>(connectivity.values.size()));
        types.values.push_back(voxel ? 11 : 12);
        cellId.values.push_back(static_cast<double>(offsets.values.size()) - 1000.0);
      }
  Encoder encoder(options);
  std::string piece = "<Piece NumberOfPoints=\"" + std::to_string(nodes) + "\" NumberOfCells=\"" +
                      std::to_string(cells) + "\">\n<PointData>\n";
  piece += encoder.dataArray(velocity) + encoder.dataArray(pressure);
  piece += "</PointData>\n<CellData>\n" + encoder.dataArray(cellId) + "</CellData>\n<Points>\n";
  piece += encoder.dataArray(points) + "</Points>\n<Cells>\n";
  piece += encoder.dataArray(connectivity) + encoder.dataArray(offsets) + encoder.dataArray(types);
  return encoder.file(piece + "</Cells>\n</Piece>\n");
}

mesh::HexMesh parseWithThreads(int threads, std::string_view text) {
  mesh::HexMesh mesh;
  runWithThreads(threads, [&] { mesh = parseVtu(text, "grid.vtu"); });
  return mesh;
}

/// The grid's cells and a few values, from the formulas encodeGrid wrote them with.
void expectGrid(const mesh::HexMesh& mesh, std::size_t n) {
  ASSERT_EQ(mesh.cellCount(), n * n * n);
  ASSERT_EQ(mesh.nodeCount(), (n + 1) * (n + 1) * (n + 1));
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t i = 0; i < n; ++i)
        ASSERT_EQ(mesh.cells[i + n * (j + n * k)], gridHex(n, i, j, k)) << i << " " << j << " " << k;
  const std::size_t last = mesh.nodeCount() - 1;
  EXPECT_EQ(mesh.points[last], Vec3f(0.25f * static_cast<float>(n), 0.5f * static_cast<float>(n) - 3.0f,
                                     static_cast<float>(n) + 0.125f));
  EXPECT_EQ(mesh.pointData.find("p")->values[last], static_cast<float>(static_cast<double>(n) * 0.25 / 3.0 +
                                                                       static_cast<double>(n) * 0.5));
  EXPECT_EQ(mesh.pointData.find("velocity")->at(last, 1), -0.25f * static_cast<float>(n));
  EXPECT_EQ(mesh.cellData.find("cellId")->values.back(), static_cast<float>(n * n * n) - 1000.0f);
}

class VtuParallelEncodings : public ::testing::TestWithParam<EncodeOptions> {};

TEST_P(VtuParallelEncodings, SameMeshForAnyThreadCount) {
  for (const bool voxel : {false, true}) {
    SCOPED_TRACE(voxel ? "first cell a voxel" : "all hexahedra");
    const std::string text = encodeGrid(GetParam(), {10, voxel});
    const mesh::HexMesh serial = parseWithThreads(1, text);
    expectGrid(serial, 10);
    for (const int threads : {2, 4}) expectSameMesh(parseWithThreads(threads, text), serial);
  }
}

/// Blocks of 1004 bytes split 8-byte values (inflated whole, then converted); 4-byte values
/// and the 1-byte types go block by block.
std::vector<EncodeOptions> parallelCombinations() {
  std::vector<EncodeOptions> list = allCombinations();
  for (EncodeOptions& options : list) options.blockSize = 1004;
  return list;
}

INSTANTIATE_TEST_SUITE_P(AllFormats, VtuParallelEncodings, ::testing::ValuesIn(parallelCombinations()),
                         [](const ::testing::TestParamInfo<EncodeOptions>& param) {
                           const EncodeOptions& o = param.param;
                           return formatName(o.format) + (o.compressed ? "Zlib" : "") + (o.header64 ? "H64" : "H32") +
                                  (o.bigEndian ? "Big" : "Little") + std::string(xmlName(o.pointType));
                         });

TEST(VtuParallelLoad, LargeArraysSpanManyChunksAndBatches) {
  // 28^3 cells: the connectivity (Int64) is 1.4 MiB, more than one of the reader's 1 MiB chunks.
  for (const bool compressed : {false, true}) {
    SCOPED_TRACE(compressed ? "zlib, 64 KiB blocks" : "raw");
    EncodeOptions options{Format::AppendedRaw, compressed, true};
    options.blockSize = 64 << 10;
    const std::string text = encodeGrid(options, {28, false});
    const mesh::HexMesh serial = parseWithThreads(1, text);
    expectGrid(serial, 28);
    expectSameMesh(parseWithThreads(3, text), serial);
  }
}

/// The payload offset of the appended array named `name` and its compressed block starts
/// (relative to the payload), read from a UInt32-header zlib file as VTK lays it out.
std::vector<std::size_t> blockStarts(const std::string& text, const std::string& name, std::size_t& payload) {
  payload = text.find('_', text.find("<AppendedData")) + 1;
  const std::size_t element = text.find("Name=\"" + name + "\"");
  const std::size_t offsetAt = text.find("offset=\"", element) + 8;
  const std::size_t offset = std::stoul(text.substr(offsetAt, text.find('"', offsetAt) - offsetAt));
  const auto word = [&](std::size_t index) {
    std::uint32_t value = 0;
    std::memcpy(&value, text.data() + payload + offset + 4 * index, 4);
    return static_cast<std::size_t>(value);
  };
  const std::size_t blocks = word(0);
  std::vector<std::size_t> starts;
  std::size_t position = offset + 4 * (3 + blocks);
  for (std::size_t b = 0; b < blocks; ++b) {
    starts.push_back(position);
    position += word(3 + b);
  }
  return starts;
}

TEST(VtuParallelLoad, FirstCorruptBlockIsReportedForAnyThreadCount) {
  EncodeOptions options{Format::AppendedRaw, true};
  options.blockSize = 1024;
  std::string text = encodeGrid(options, {10, false});
  std::size_t payload = 0;
  const std::vector<std::size_t> starts = blockStarts(text, "connectivity", payload);
  ASSERT_GT(starts.size(), 9u);
  // Blocks 3 and 8 lose their zlib header: both fail, block 3 comes first in the file.
  for (const std::size_t block : {8, 3}) text[payload + starts[block]] = 0x00;
  const std::string serial = test::inputErrorOf([&] { parseWithThreads(1, text); });
  EXPECT_EQ(serial.rfind("grid.vtu: DataArray \"connectivity\" (line ", 0), 0u) << serial;
  EXPECT_NE(serial.find("): block 3: corrupt zlib block"), std::string::npos) << serial;
  for (const int threads : {2, 4})
    EXPECT_EQ(test::inputErrorOf([&] { parseWithThreads(threads, text); }), serial) << threads << " threads";
}

TEST(VtuParallelLoad, ACorruptBlockBeforeBadBase64IsReportedFirst) {
  // Inline base64 zlib: the data chunk of the connectivity starts with block 0's zlib header, and
  // an invalid character sits near its end, in the same batch. Read block by block, block 0 fails
  // first; so it must when the batch is decoded before its blocks are inflated in parallel.
  EncodeOptions options{Format::Binary, true};
  options.blockSize = 1024;
  const std::string text = encodeGrid(options, {10, false});
  const std::size_t element = text.find("Name=\"connectivity\"");
  const std::size_t chunkStart = text.find('>', element) + 4;  // past ">\n  "
  const std::size_t blocks = (8 * 1000 * 4 + options.blockSize - 1) / options.blockSize;
  const std::size_t dataStart = chunkStart + 4 * ((4 * (3 + blocks) + 2) / 3);
  const std::size_t dataEnd = text.find('\n', chunkStart);
  ASSERT_EQ(text.substr(dataStart, 2), "eJ");  // 0x78 0x9c: zlib's header, base64-encoded
  std::string badCharacter = text;
  badCharacter[dataEnd - 10] = '*';
  const std::string onlyBase64 = test::inputErrorOf([&] { parseWithThreads(1, badCharacter); });
  EXPECT_NE(onlyBase64.find("invalid base64 character"), std::string::npos) << onlyBase64;
  std::string both = badCharacter;
  both[dataStart] = 'A';
  for (const int threads : {1, 2, 4}) {
    const std::string message = test::inputErrorOf([&] { parseWithThreads(threads, both); });
    EXPECT_NE(message.find("DataArray \"connectivity\" (line "), std::string::npos) << message;
    EXPECT_NE(message.find("): block 0: corrupt zlib block"), std::string::npos) << threads << ": " << message;
  }
}

TEST(VtuParallelLoad, FirstBadNodeIdIsReportedForAnyThreadCount) {
  // Uncompressed raw UInt32 connectivity: two ids are set past the node count, the first at
  // index 100, the other far behind it.
  const EncodeOptions options{Format::AppendedRaw};
  std::string text = encodeGrid(options, {10, false});
  std::size_t payload = text.find('_', text.find("<AppendedData")) + 1;
  const std::size_t element = text.find("Name=\"connectivity\"");
  const std::size_t offsetAt = text.find("offset=\"", element) + 8;
  payload += std::stoul(text.substr(offsetAt, text.find('"', offsetAt) - offsetAt)) + 4;  // past the size word
  for (const std::uint32_t index : {7000u, 100u}) {
    const std::uint32_t bad = 5000000 + index;
    std::memcpy(text.data() + payload + 4 * index, &bad, 4);
  }
  const std::string serial = test::inputErrorOf([&] { parseWithThreads(1, text); });
  EXPECT_NE(serial.find("node id 5000100 at index 100 is out of range [0, 1331)"), std::string::npos) << serial;
  for (const int threads : {2, 4})
    EXPECT_EQ(test::inputErrorOf([&] { parseWithThreads(threads, text); }), serial) << threads << " threads";
}

TEST(VtuParallelLoad, AMappedFileReadsLikeItsBytes) {
  // readMesh maps the file and hands its pages back as it decodes; the mesh is the same.
  EncodeOptions options{Format::AppendedRaw, true};
  options.blockSize = 8192;
  const std::string text = encodeGrid(options, {12, false});
  const test::TemporaryDirectory directory("vtu-mapped");
  const std::filesystem::path path = directory / "grid.vtu";
  std::ofstream(path, std::ios::binary) << text;
  const mesh::HexMesh expected = parseWithThreads(1, text);
  expectSameMesh(readMeshUnvalidated(path), expected);
  expectSameMesh(readMeshUnvalidated(path), expected);  // read again after the pages were released
}

}  // namespace
}  // namespace vrf::io
