#include "vrf/io/vtk_legacy_reader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "support/error_capture.h"
#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/core/parallel.h"
#include "vrf/mesh/mesh_validation.h"

namespace vrf::io {
namespace {

const std::filesystem::path kTestDir = VRF_TEST_SOURCE_DIR;

mesh::HexMesh parse(const std::string& text, bool* binary = nullptr) {
  return parseVtkLegacy(text, "test.vtk", binary);
}

/// The message of the InputError that parsing `text` throws (test::kNoInputError if none).
std::string parseError(const std::string& text) {
  return test::inputErrorOf([&] { parse(text); });
}

/// Test-only emitter of legacy BINARY files: text lines plus big-endian values.
class BigEndianFile {
 public:
  BigEndianFile& text(std::string_view line) {
    bytes_ += line;
    return *this;
  }
  template <class T>
  BigEndianFile& values(std::initializer_list<T> list) {
    for (T v : list) put(v);
    return *this;
  }
  template <class T>
  BigEndianFile& values(const std::vector<T>& list) {
    for (T v : list) put(v);
    return *this;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  template <class T>
  void put(T value) {
    std::array<char, sizeof(T)> raw{};
    std::memcpy(raw.data(), &value, sizeof(T));
    if constexpr (std::endian::native == std::endian::little) std::reverse(raw.begin(), raw.end());
    bytes_.append(raw.data(), raw.size());
  }
  std::string bytes_;
};

const std::vector<float> kCube{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};

const std::string kAsciiHeader =
    "# vtk DataFile Version 3.0\nunit cube\nASCII\nDATASET UNSTRUCTURED_GRID\n";

const std::string kAsciiCubePoints =
    "POINTS 8 float\n0 0 0 1 0 0 1 1 0 0 1 0\n0 0 1 1 0 1 1 1 1 0 1 1\n";

const std::string kAsciiCubeCells = "CELLS 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\n";

void expectUnitCube(const mesh::HexMesh& m) {
  ASSERT_EQ(m.nodeCount(), 8u);
  for (std::size_t i = 0; i < 8; ++i)
    for (int a = 0; a < 3; ++a) EXPECT_EQ(m.points[i][a], kCube[3 * i + static_cast<std::size_t>(a)]) << i;
  ASSERT_EQ(m.cellCount(), 1u);
  EXPECT_EQ(m.cells[0], (mesh::Hex{0, 1, 2, 3, 4, 5, 6, 7}));
}

BigEndianFile binaryCube(std::string_view pointType = "float") {
  BigEndianFile f;
  f.text("# vtk DataFile Version 3.0\nunit cube\nBINARY\nDATASET UNSTRUCTURED_GRID\n");
  f.text("POINTS 8 ").text(pointType).text("\n");
  if (pointType == "double")
    for (float v : kCube) f.values({static_cast<double>(v)});
  else
    f.values(kCube);
  f.text("\n");
  return f;
}

// ---- geometry -------------------------------------------------------------------------------

TEST(VtkLegacyReader, AsciiClassicFloat) {
  bool binary = true;
  const mesh::HexMesh m = parse(kAsciiHeader + kAsciiCubePoints + kAsciiCubeCells, &binary);
  EXPECT_FALSE(binary);
  expectUnitCube(m);
  EXPECT_TRUE(m.pointData.empty());
  EXPECT_TRUE(m.cellData.empty());
}

TEST(VtkLegacyReader, AsciiDoublePointsRoundToNearestFloat) {
  const std::string text = kAsciiHeader +
                           "POINTS 8 double\n0.1 0 0 1 0 0 1 1 0 0 1 0\n0 0 1 1 0 1 1 1 1 0 1 1.0000000001\n" +
                           kAsciiCubeCells;
  const mesh::HexMesh m = parse(text);
  EXPECT_EQ(m.points[0].x(), static_cast<float>(0.1));
  EXPECT_EQ(m.points[7].z(), 1.0f);
}

TEST(VtkLegacyReader, IntegerPointsAndPlusSigns) {
  const std::string text = kAsciiHeader +
                           "POINTS 8 int\n0 0 0 +1 0 0 1 1 0 0 1 0\n0 0 1 1 0 1 1 1 1 0 1 1\n" + kAsciiCubeCells;
  expectUnitCube(parse(text));
}

TEST(VtkLegacyReader, KeywordsAreCaseInsensitiveAndCrlfIsAccepted) {
  std::string text =
      "# vtk DataFile Version 3.0\r\ncube\r\nascii\r\ndataset unstructured_grid\r\n"
      "points 8 FLOAT\r\n0 0 0 1 0 0 1 1 0 0 1 0\r\n0 0 1 1 0 1 1 1 1 0 1 1\r\n"
      "Cells 1 9\r\n8 0 1 2 3 4 5 6 7\r\ncell_types 1\r\n12\r\n"
      "point_data 8\r\nscalars p Float 1\r\nlookup_table default\r\n0 1 2 3 4 5 6 7\r\n";
  const mesh::HexMesh m = parse(text);
  expectUnitCube(m);
  ASSERT_NE(m.pointData.find("p"), nullptr);
  EXPECT_EQ(m.pointData.find("p")->at(7, 0), 7.0f);
}

TEST(VtkLegacyReader, AsciiVtk51OffsetsConnectivity) {
  const std::string text =
      "# vtk DataFile Version 5.1\nvtk output\nASCII\nDATASET UNSTRUCTURED_GRID\n" + kAsciiCubePoints +
      "CELLS 2 8\nOFFSETS vtktypeint64\n0 8\nCONNECTIVITY vtktypeint64\n0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\n";
  expectUnitCube(parse(text));
}

TEST(VtkLegacyReader, BinaryClassicFloat) {
  BigEndianFile f = binaryCube();
  f.text("CELLS 1 9\n").values<std::int32_t>({8, 0, 1, 2, 3, 4, 5, 6, 7}).text("\n");
  f.text("CELL_TYPES 1\n").values<std::int32_t>({12}).text("\n");
  bool binary = false;
  const mesh::HexMesh m = parse(f.bytes(), &binary);
  EXPECT_TRUE(binary);
  expectUnitCube(m);
}

TEST(VtkLegacyReader, BinaryDoubleWithVtk51Int64Layout) {
  BigEndianFile f = binaryCube("double");
  f.text("CELLS 2 8\nOFFSETS vtktypeint64\n").values<std::int64_t>({0, 8}).text("\n");
  f.text("CONNECTIVITY vtktypeint64\n").values<std::int64_t>({0, 1, 2, 3, 4, 5, 6, 7}).text("\n");
  f.text("CELL_TYPES 1\n").values<std::int32_t>({12}).text("\n");
  expectUnitCube(parse(f.bytes()));
}

TEST(VtkLegacyReader, BinaryVtk51Int32Layout) {
  BigEndianFile f = binaryCube();
  f.text("CELLS 2 8\nOFFSETS vtktypeint32\n").values<std::int32_t>({0, 8}).text("\n");
  f.text("CONNECTIVITY int\n").values<std::int32_t>({0, 1, 2, 3, 4, 5, 6, 7}).text("\n");
  f.text("CELL_TYPES 1\n").values<std::int32_t>({12}).text("\n");
  expectUnitCube(parse(f.bytes()));
}

TEST(VtkLegacyReader, VoxelIsReorderedToHexWithPositiveJacobian) {
  // Voxel nodes are ordered x fastest, then y, then z: (0,0,0) (1,0,0) (0,1,0) (1,1,0) ...
  const std::string text = kAsciiHeader +
                           "POINTS 8 float\n0 0 0 2 0 0 0 2 0 2 2 0\n0 0 2 2 0 2 0 2 2 2 2 2\n"
                           "CELLS 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 1\n11\n";
  const mesh::HexMesh m = parse(text);
  ASSERT_EQ(m.cellCount(), 1u);
  EXPECT_EQ(m.cells[0], (mesh::Hex{0, 1, 3, 2, 4, 5, 7, 6}));
  for (std::size_t i = 0; i < 8; ++i) {
    const Vec3f& p = m.points[m.cells[0][i]];
    EXPECT_EQ(p.x(), 2.0f * static_cast<float>(mesh::kHexCorner[i][0])) << i;
    EXPECT_EQ(p.y(), 2.0f * static_cast<float>(mesh::kHexCorner[i][1])) << i;
    EXPECT_EQ(p.z(), 2.0f * static_cast<float>(mesh::kHexCorner[i][2])) << i;
  }
  EXPECT_NEAR(mesh::minScaledCornerJacobian(m, 0), 1.0, 1e-12);
}

TEST(VtkLegacyReader, MixedTetraWedgeMeshIsRejectedWithCountsPerType) {
  const std::string text = kAsciiHeader + kAsciiCubePoints +
                           "CELLS 4 26\n8 0 1 2 3 4 5 6 7\n4 0 1 2 4\n4 1 2 3 5\n6 0 1 2 4 5 6\n"
                           "CELL_TYPES 4\n12\n10\n10\n13\n";
  const std::string message = parseError(text);
  EXPECT_NE(message.find("test.vtk: cells: 3 of 4 cells are not hexahedra"), std::string::npos) << message;
  EXPECT_NE(message.find("2 VTK_TETRA"), std::string::npos) << message;
  EXPECT_NE(message.find("1 VTK_WEDGE"), std::string::npos) << message;
  EXPECT_NE(message.find("1 VTK_HEXAHEDRON/VTK_VOXEL"), std::string::npos) << message;
}

TEST(VtkLegacyReader, EmptyGridAndPointsOnlyGrid) {
  const mesh::HexMesh empty = parse(kAsciiHeader + "POINTS 0 float\nCELLS 0 0\nCELL_TYPES 0\n");
  EXPECT_EQ(empty.nodeCount(), 0u);
  EXPECT_EQ(empty.cellCount(), 0u);
  const mesh::HexMesh pointsOnly = parse(kAsciiHeader + kAsciiCubePoints);
  EXPECT_EQ(pointsOnly.nodeCount(), 8u);
  EXPECT_EQ(pointsOnly.cellCount(), 0u);
}

// ---- attributes -----------------------------------------------------------------------------

TEST(VtkLegacyReader, AsciiAttributesInPointAndCellData) {
  const std::string text = kAsciiHeader + kAsciiCubePoints + kAsciiCubeCells +
                           "POINT_DATA 8\n"
                           "SCALARS pressure float\nLOOKUP_TABLE default\n0 1 2 3 4 5 6 7\n"
                           "SCALARS pair double 2\nLOOKUP_TABLE default\n"
                           "0 0.5 1 1.5 2 2.5 3 3.5 4 4.5 5 5.5 6 6.5 7 7.5\n"
                           "VECTORS U float\n"
                           "1 2 3 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 -4 -5 -6\n"
                           "NORMALS n float\n"
                           "0 0 1 0 0 1 0 0 1 0 0 1 0 0 1 0 0 1 0 0 1 0 0 1\n"
                           "FIELD attributes 2\n"
                           "k 1 8 int\n10 11 12 13 14 15 16 17\n"
                           "vtkOriginalPointIds 1 8 vtkIdType\n7 6 5 4 3 2 1 0\n"
                           "CELL_DATA 1\n"
                           "TENSORS J float\n1 2 3 4 5 6 7 8 9\n"
                           "TENSORS6 S double\n11 22 33 12 23 13\n"
                           "SCALARS id int 1\nLOOKUP_TABLE default\n42\n"
                           "FIELD FieldData 1\nrho 1 1 float\n998.25\n";
  const mesh::HexMesh m = parse(text);
  const mesh::DataArray* p = m.pointData.find("pressure");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->components, 1);
  EXPECT_EQ(p->values, (std::vector<float>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(p->sourceType, ScalarType::Float32);
  const mesh::DataArray* pair = m.pointData.find("pair");
  ASSERT_NE(pair, nullptr);
  EXPECT_EQ(pair->components, 2);
  EXPECT_EQ(pair->at(7, 1), 7.5f);
  EXPECT_EQ(pair->sourceType, ScalarType::Float64);
  const mesh::DataArray* u = m.pointData.find("U");
  ASSERT_NE(u, nullptr);
  EXPECT_EQ(u->components, 3);
  EXPECT_EQ(u->at(0, 0), 1.0f);
  EXPECT_EQ(u->at(0, 2), 3.0f);
  EXPECT_EQ(u->at(7, 1), -5.0f);
  ASSERT_NE(m.pointData.find("n"), nullptr);
  EXPECT_EQ(m.pointData.find("n")->at(4, 2), 1.0f);
  const mesh::DataArray* k = m.pointData.find("k");
  ASSERT_NE(k, nullptr);
  EXPECT_EQ(k->at(3, 0), 13.0f);
  EXPECT_EQ(k->sourceType, ScalarType::Int32);
  ASSERT_NE(m.pointData.find("vtkOriginalPointIds"), nullptr);
  EXPECT_EQ(m.pointData.find("vtkOriginalPointIds")->at(0, 0), 7.0f);
  EXPECT_EQ(m.pointData.size(), 6u);

  const mesh::DataArray* j = m.cellData.find("J");
  ASSERT_NE(j, nullptr);
  EXPECT_EQ(j->components, 9);
  EXPECT_EQ(j->values, (std::vector<float>{1, 2, 3, 4, 5, 6, 7, 8, 9}));
  const mesh::DataArray* s = m.cellData.find("S");
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->components, 9);
  // xx yy zz xy yz xz -> row-major [xx xy xz; xy yy yz; xz yz zz]
  EXPECT_EQ(s->values, (std::vector<float>{11, 12, 13, 12, 22, 23, 13, 23, 33}));
  EXPECT_EQ(s->sourceType, ScalarType::Float64);
  ASSERT_NE(m.cellData.find("id"), nullptr);
  EXPECT_EQ(m.cellData.find("id")->at(0, 0), 42.0f);
  ASSERT_NE(m.cellData.find("rho"), nullptr);
  EXPECT_EQ(m.cellData.find("rho")->at(0, 0), 998.25f);
}

TEST(VtkLegacyReader, BinaryAttributesInPointAndCellData) {
  BigEndianFile f = binaryCube();
  f.text("CELLS 1 9\n").values<std::int32_t>({8, 0, 1, 2, 3, 4, 5, 6, 7}).text("\n");
  f.text("CELL_TYPES 1\n").values<std::int32_t>({12}).text("\n");
  f.text("POINT_DATA 8\nSCALARS T double 1\nLOOKUP_TABLE default\n")
      .values<double>({0.5, 1.5, 2.5, 3.5, 4.5, 5.5, 6.5, 7.5})
      .text("\n");
  std::vector<float> velocity;
  for (int i = 0; i < 8; ++i) velocity.insert(velocity.end(), {static_cast<float>(i), -1.0f, 0.25f});
  f.text("VECTORS U float\n").values(velocity).text("\n");
  f.text("FIELD attributes 2\nflag 1 8 unsigned_char\n").values<std::uint8_t>({0, 1, 2, 3, 4, 5, 6, 255}).text("\n");
  f.text("GlobalNodeIds 1 8 vtktypeint64\n")
      .values<std::int64_t>({10, 11, 12, 13, 14, 15, 16, 9000000000LL})
      .text("\n");
  f.text("CELL_DATA 1\nTENSORS6 S float\n").values<float>({1, 2, 3, 4, 5, 6}).text("\n");
  f.text("TENSORS J double\n").values<double>({1, 0, 0, 0, 2, 0, 0, 0, -3}).text("\n");
  f.text("SCALARS s short 1\nLOOKUP_TABLE default\n").values<std::int16_t>({-7}).text("\n");
  f.text("FIELD FieldData 1\nid 1 1 vtkIdType\n").values<std::int32_t>({123456}).text("\n");

  const mesh::HexMesh m = parse(f.bytes());
  expectUnitCube(m);
  const mesh::DataArray* t = m.pointData.find("T");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->values, (std::vector<float>{0.5f, 1.5f, 2.5f, 3.5f, 4.5f, 5.5f, 6.5f, 7.5f}));
  EXPECT_EQ(t->sourceType, ScalarType::Float64);
  const mesh::DataArray* u = m.pointData.find("U");
  ASSERT_NE(u, nullptr);
  EXPECT_EQ(u->values, velocity);
  const mesh::DataArray* flag = m.pointData.find("flag");
  ASSERT_NE(flag, nullptr);
  EXPECT_EQ(flag->at(7, 0), 255.0f);
  EXPECT_EQ(flag->sourceType, ScalarType::UInt8);
  // GlobalNodeIds goes to the 64-bit id array, not to the float arrays.
  EXPECT_EQ(m.pointData.find("GlobalNodeIds"), nullptr);
  EXPECT_EQ(m.globalNodeIds, (std::vector<std::int64_t>{10, 11, 12, 13, 14, 15, 16, 9000000000LL}));
  const mesh::DataArray* s6 = m.cellData.find("S");
  ASSERT_NE(s6, nullptr);
  EXPECT_EQ(s6->values, (std::vector<float>{1, 4, 6, 4, 2, 5, 6, 5, 3}));
  const mesh::DataArray* j = m.cellData.find("J");
  ASSERT_NE(j, nullptr);
  EXPECT_EQ(j->values, (std::vector<float>{1, 0, 0, 0, 2, 0, 0, 0, -3}));
  ASSERT_NE(m.cellData.find("s"), nullptr);
  EXPECT_EQ(m.cellData.find("s")->at(0, 0), -7.0f);
  EXPECT_EQ(m.cellData.find("s")->sourceType, ScalarType::Int16);
  ASSERT_NE(m.cellData.find("id"), nullptr);
  EXPECT_EQ(m.cellData.find("id")->at(0, 0), 123456.0f);
}

TEST(VtkLegacyReader, BinaryBitArrayAndStringArraysAreHandled) {
  BigEndianFile f = binaryCube();
  f.text("CELLS 1 9\n").values<std::int32_t>({8, 0, 1, 2, 3, 4, 5, 6, 7}).text("\n");
  f.text("CELL_TYPES 1\n").values<std::int32_t>({12}).text("\n");
  f.text("POINT_DATA 8\nFIELD attributes 2\nmask 1 8 bit\n").values<std::uint8_t>({0b10100001}).text("\n");
  // A string array: one-byte length headers (top bits 11) then the bytes.
  f.text("names 1 8 string\n");
  for (int i = 0; i < 8; ++i) f.values<std::uint8_t>({0xc0 | 2}).text(std::string(1, 'n') + char('0' + i));
  f.text("\n");
  const mesh::HexMesh m = parse(f.bytes());
  const mesh::DataArray* mask = m.pointData.find("mask");
  ASSERT_NE(mask, nullptr);
  EXPECT_EQ(mask->values, (std::vector<float>{1, 0, 1, 0, 0, 0, 0, 1}));
  EXPECT_EQ(m.pointData.find("names"), nullptr);
}

TEST(VtkLegacyReader, MetadataLookupTablesNullArraysAndDatasetFieldsAreSkipped) {
  const std::string text = kAsciiHeader +
                           "FIELD FieldData 3\nTIME 1 1 double\n12.5\nCYCLE 1 1 int\n7\n"
                           "title 1 1 string\nhello%20world\n" +
                           kAsciiCubePoints +
                           "METADATA\nINFORMATION 2\nNAME L2_NORM_RANGE LOCATION vtkDataArray\nDATA 2 0 1.73205\n"
                           "NAME L2_NORM_FINITE_RANGE LOCATION vtkDataArray\nDATA 2 0 1.73205\n\n" +
                           kAsciiCubeCells +
                           "POINT_DATA 8\n"
                           "SCALARS my%20scalar float 1\nLOOKUP_TABLE rainbow\n0 1 2 3 4 5 6 7\n"
                           "LOOKUP_TABLE rainbow 2\n0 0 1 1 1 0 0 1\n"
                           "VECTORS v float\n0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 1 2 3\n"
                           "METADATA\nCOMPONENT_NAMES\nX\n\nZ\nINFORMATION 0\n\n"
                           "FIELD FieldData 2\nNULL_ARRAY\nw 1 8 float\n8 7 6 5 4 3 2 1\n"
                           "COLOR_SCALARS c 3\n"
                           "0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 1 1 1\n";
  const mesh::HexMesh m = parse(text);
  expectUnitCube(m);
  ASSERT_NE(m.pointData.find("my scalar"), nullptr);
  EXPECT_EQ(m.pointData.find("my scalar")->at(6, 0), 6.0f);
  ASSERT_NE(m.pointData.find("v"), nullptr);
  EXPECT_EQ(m.pointData.find("v")->at(7, 2), 3.0f);
  ASSERT_NE(m.pointData.find("w"), nullptr);
  EXPECT_EQ(m.pointData.find("w")->at(0, 0), 8.0f);
  EXPECT_EQ(m.pointData.size(), 3u);
  EXPECT_TRUE(m.cellData.empty());
}

TEST(VtkLegacyReader, NanAndInfinityAreValuesNotErrors) {
  const std::string text = kAsciiHeader + kAsciiCubePoints + kAsciiCubeCells +
                           "POINT_DATA 8\nSCALARS p float\nLOOKUP_TABLE default\nnan -nan inf -inf 1e-50 1e60 0 0\n";
  const mesh::HexMesh m = parse(text);
  const mesh::DataArray* p = m.pointData.find("p");
  ASSERT_NE(p, nullptr);
  EXPECT_TRUE(std::isnan(p->values[0]));
  EXPECT_TRUE(std::isnan(p->values[1]));
  EXPECT_EQ(p->values[2], std::numeric_limits<float>::infinity());
  EXPECT_EQ(p->values[3], -std::numeric_limits<float>::infinity());
  EXPECT_EQ(p->values[4], 0.0f);  // underflows float: rounds to zero as stream input does
  EXPECT_EQ(p->values[5], std::numeric_limits<float>::infinity());
}

// ---- errors ---------------------------------------------------------------------------------

TEST(VtkLegacyReader, ErrorsNameTheLine) {
  const std::string text = kAsciiHeader + kAsciiCubePoints + kAsciiCubeCells +
                           "POINT_DATA 8\nSCALARS p float\nLOOKUP_TABLE default\n0 1 2 3\n4 x 6 7\n";
  EXPECT_EQ(parseError(text), "test.vtk: line 16: array 'p': value 5 'x' is not a valid Float32 number");
}

TEST(VtkLegacyReader, BinaryErrorsNameTheByte) {
  BigEndianFile f = binaryCube();
  f.text("CELLS 1 9\n").values<std::int32_t>({8, 0, 1});
  const std::size_t dataStart = f.bytes().size() - 12;
  const std::string message = parseError(f.bytes());
  EXPECT_EQ(message, "test.vtk: byte " + std::to_string(dataStart) +
                         ": CELLS needs 9 values of 4 bytes but only 12 bytes remain (file truncated or count wrong)");
}

TEST(VtkLegacyReader, AbsurdCountsFailBeforeAllocating) {
  EXPECT_NE(parseError(kAsciiHeader + "POINTS 99999999999999 float\n0 0 0\n").find("bytes remain"), std::string::npos);
  EXPECT_NE(parseError(kAsciiHeader + "POINTS 6148914691236517206 float\n").find("is too large"), std::string::npos);
  EXPECT_NE(parseError(kAsciiHeader + "POINTS 99999999999999999999999 float\n").find("is too large"),
            std::string::npos);
  EXPECT_NE(parseError(kAsciiHeader + "FIELD FieldData 1\na 65536 99999999999 float\n0\n").find("bytes remain"),
            std::string::npos);
  BigEndianFile f = binaryCube();
  f.text("CELLS 2 8\nOFFSETS vtktypeint64\n").values<std::int64_t>({0, 8}).text("\n");
  f.text("CONNECTIVITY vtktypeint64\n").values<std::int64_t>({0, 1, 2, 3, 4, 5, 6, 7}).text("\n");
  f.text("CELL_TYPES 1\n").values<std::int32_t>({12}).text("\n");
  f.text("POINT_DATA 8\nFIELD FieldData 1\nnames 1 8 string\n").values<std::uint64_t>({1ull << 40});
  EXPECT_NE(parseError(f.bytes()).find("runs past the end of the file"), std::string::npos);
}

TEST(VtkLegacyReader, FloatOffsetsAreRejected) {
  const std::string text = kAsciiHeader + kAsciiCubePoints +
                           "CELLS 2 8\nOFFSETS float\n0 8\nCONNECTIVITY vtktypeint64\n0 1 2 3 4 5 6 7\n";
  EXPECT_EQ(parseError(text), "test.vtk: line 9: OFFSETS must have an integer type, got 'Float32'");
}

TEST(VtkLegacyReader, CellDataCountMustMatchCells) {
  const std::string text = kAsciiHeader + kAsciiCubePoints + kAsciiCubeCells + "CELL_DATA 2\n";
  EXPECT_EQ(parseError(text), "test.vtk: line 12: CELL_DATA 2 does not match the 1 cells");
}

// ---- fixtures -------------------------------------------------------------------------------
// Files written by VTK's legacy writer and foamToVTK -legacy are tested in
// real_writer_fixtures_test.cpp.

// ---- corpus ---------------------------------------------------------------------------------

TEST(VtkLegacyReader, MalformedCorpusThrowsOneLineInputErrors) {
  const std::filesystem::path corpus = kTestDir / "corpus";
  std::ifstream tsv(corpus / "legacy.tsv");
  ASSERT_TRUE(tsv) << "cannot open legacy.tsv";
  std::string line;
  int files = 0;
  while (std::getline(tsv, line)) {
    if (line.empty() || line.front() == '#') continue;
    const std::size_t tab = line.find('\t');
    ASSERT_NE(tab, std::string::npos) << line;
    const std::string name = line.substr(0, tab);
    const std::string expected = line.substr(tab + 1);
    const std::filesystem::path path = corpus / name;
    SCOPED_TRACE(name);
    ++files;
    try {
      parseVtkLegacy(readWholeFile(path), path.string());
      ADD_FAILURE() << name << " parsed without error";
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(name), std::string::npos) << message;
      EXPECT_NE(message.find(expected), std::string::npos) << message << "\n  expected: " << expected;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  }
  EXPECT_GE(files, 13);
}

// Issue 13: duplicate array names and the memory budget.

TEST(VtkLegacyReaderLimits, DuplicateArrayNamesAreRefusedNamingBothLines) {
  const std::string text = kAsciiHeader + kAsciiCubePoints + kAsciiCubeCells +
                           "POINT_DATA 8\nSCALARS p float 1\nLOOKUP_TABLE default\n0 1 2 3 4 5 6 7\n"
                           "VECTORS p float\n0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";
  // Lines: 1-4 header, 5-7 points, 8-11 cells, 12 POINT_DATA, 13 SCALARS, 15 values, 16 VECTORS.
  EXPECT_EQ(parseError(text), "test.vtk: line 16: POINT_DATA array 'p' is defined twice (line 13 and line 16): rename one");
  // The same name in POINT_DATA and CELL_DATA is two different arrays.
  const std::string both = kAsciiHeader + kAsciiCubePoints + kAsciiCubeCells +
                           "POINT_DATA 8\nSCALARS p float 1\nLOOKUP_TABLE default\n0 1 2 3 4 5 6 7\n"
                           "CELL_DATA 1\nSCALARS p float 1\nLOOKUP_TABLE default\n9\n";
  const mesh::HexMesh m = parse(both);
  ASSERT_NE(m.pointData.find("p"), nullptr);
  ASSERT_NE(m.cellData.find("p"), nullptr);
  EXPECT_EQ(m.cellData.find("p")->values[0], 9.0f);
}

TEST(VtkLegacyReaderLimits, MemoryBudgetStopsTheBlockThatPassesIt) {
  const std::string text = kAsciiHeader + kAsciiCubePoints + kAsciiCubeCells;
  bool binary = false;
  EXPECT_EQ(parseVtkLegacy(text, "cube.vtk", &binary, 4096).cellCount(), 1u);
  // The file (held whole) plus the 24 point values as floats: 96 bytes more than the file.
  const std::string message = [&] {
    try {
      parseVtkLegacy(text, "cube.vtk", &binary, text.size() + 95);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_EQ(message.rfind("cube.vtk: line 5: POINTS brings the read to an estimated ", 0), 0u) << message;
  EXPECT_NE(message.find(describeBytes(text.size() + 96)), std::string::npos) << message;
}

// ---- BINARY hexahedra fast paths ----------------------------------------------------------------
// Large BINARY hex meshes are decoded in parallel straight into the cells (no int64 copies of the
// CELLS block). ASCII files always take the general path, so the ASCII form of the same mesh is
// the reference: every fast-path file must read to the same mesh, bit for bit, or to the same
// error, for any thread count.

namespace fast_path {

/// A jittered nx x ny x nz block of hexahedra with shuffled node numbers and a velocity per node:
/// enough values (> 2^16 per block) for the decode to run in several parallel chunks.
struct BlockMesh {
  std::vector<float> xyz;
  std::vector<std::array<std::int64_t, 8>> cells;
  std::vector<float> velocity;
  std::vector<int> types;
};

BlockMesh blockMesh(int nx, int ny, int nz) {
  BlockMesh m;
  std::mt19937 random(20261218);
  std::uniform_real_distribution<float> jitter(-0.2f, 0.2f);
  const int nodes = (nx + 1) * (ny + 1) * (nz + 1);
  std::vector<std::int64_t> label(static_cast<std::size_t>(nodes));
  std::iota(label.begin(), label.end(), 0);
  std::shuffle(label.begin(), label.end(), random);
  m.xyz.resize(static_cast<std::size_t>(nodes) * 3);
  m.velocity.resize(m.xyz.size());
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        const auto n = static_cast<std::size_t>(label[static_cast<std::size_t>((k * (ny + 1) + j) * (nx + 1) + i)]);
        m.xyz[3 * n] = static_cast<float>(i) + jitter(random);
        m.xyz[3 * n + 1] = static_cast<float>(j) + jitter(random);
        m.xyz[3 * n + 2] = static_cast<float>(k) + jitter(random);
        for (int c = 0; c < 3; ++c) m.velocity[3 * n + static_cast<std::size_t>(c)] = jitter(random);
      }
  const auto node = [&](int i, int j, int k) {
    return label[static_cast<std::size_t>((k * (ny + 1) + j) * (nx + 1) + i)];
  };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        m.cells.push_back({node(i, j, k), node(i + 1, j, k), node(i + 1, j + 1, k), node(i, j + 1, k),
                           node(i, j, k + 1), node(i + 1, j, k + 1), node(i + 1, j + 1, k + 1), node(i, j + 1, k + 1)});
  m.types.assign(m.cells.size(), 12);
  return m;
}

std::string shortest(float value) {
  std::array<char, 32> text{};
  const auto end = std::to_chars(text.data(), text.data() + text.size(), value).ptr;
  return std::string(text.data(), end);
}

std::string ascii(const BlockMesh& m) {
  std::string s = kAsciiHeader;
  const auto put = [&s](std::string_view text) { s.append(text); };
  put("POINTS ");
  put(std::to_string(m.xyz.size() / 3));
  put(" float\n");
  for (float v : m.xyz) {
    put(shortest(v));
    put(" ");
  }
  put("\nCELLS ");
  put(std::to_string(m.cells.size()));
  put(" ");
  put(std::to_string(m.cells.size() * 9));
  put("\n");
  for (const auto& cell : m.cells) {
    put("8");
    for (std::int64_t id : cell) {
      put(" ");
      put(std::to_string(id));
    }
    put("\n");
  }
  put("CELL_TYPES ");
  put(std::to_string(m.types.size()));
  put("\n");
  for (int type : m.types) {
    put(std::to_string(type));
    put("\n");
  }
  put("POINT_DATA ");
  put(std::to_string(m.xyz.size() / 3));
  put("\nVECTORS velocity float\n");
  for (float v : m.velocity) {
    put(shortest(v));
    put(" ");
  }
  put("\n");
  return s;
}

enum class Layout { Classic, Offsets64, Offsets32 };

std::string binary(const BlockMesh& m, Layout layout) {
  BigEndianFile f;
  f.text("# vtk DataFile Version 5.1\nblock\nBINARY\nDATASET UNSTRUCTURED_GRID\n");
  f.text("POINTS " + std::to_string(m.xyz.size() / 3) + " float\n").values(m.xyz).text("\n");
  const std::string cells = std::to_string(m.cells.size());
  if (layout == Layout::Classic) {
    std::vector<std::int32_t> records;
    for (const auto& cell : m.cells) {
      records.push_back(8);
      for (std::int64_t id : cell) records.push_back(static_cast<std::int32_t>(id));
    }
    f.text("CELLS " + cells + " " + std::to_string(records.size()) + "\n").values(records).text("\n");
  } else {
    std::vector<std::int64_t> offsets;
    std::vector<std::int64_t> ids;
    for (std::size_t c = 0; c <= m.cells.size(); ++c) offsets.push_back(static_cast<std::int64_t>(8 * c));
    for (const auto& cell : m.cells) ids.insert(ids.end(), cell.begin(), cell.end());
    f.text("CELLS " + std::to_string(offsets.size()) + " " + std::to_string(ids.size()) + "\n");
    if (layout == Layout::Offsets64) {
      f.text("OFFSETS vtktypeint64\n").values(offsets).text("\n");
      f.text("CONNECTIVITY vtktypeint64\n").values(ids).text("\n");
    } else {
      const auto narrow = [](const std::vector<std::int64_t>& wide) {
        return std::vector<std::int32_t>(wide.begin(), wide.end());
      };
      f.text("OFFSETS vtktypeint32\n").values(narrow(offsets)).text("\n");
      f.text("CONNECTIVITY vtktypeint32\n").values(narrow(ids)).text("\n");
    }
  }
  std::vector<std::int32_t> types(m.types.begin(), m.types.end());
  f.text("CELL_TYPES " + cells + "\n").values(types).text("\n");
  f.text("POINT_DATA " + std::to_string(m.xyz.size() / 3) + "\nVECTORS velocity float\n").values(m.velocity).text("\n");
  return f.bytes();
}

void expectSameMesh(const mesh::HexMesh& a, const mesh::HexMesh& b) {
  ASSERT_EQ(a.nodeCount(), b.nodeCount());
  ASSERT_EQ(a.cellCount(), b.cellCount());
  EXPECT_EQ(std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(Vec3f)), 0);
  EXPECT_TRUE(a.cells == b.cells);
  const mesh::DataArray* ua = a.pointData.find("velocity");
  const mesh::DataArray* ub = b.pointData.find("velocity");
  ASSERT_NE(ua, nullptr);
  ASSERT_NE(ub, nullptr);
  EXPECT_EQ(std::memcmp(ua->values.data(), ub->values.data(), ua->values.size() * sizeof(float)), 0);
  EXPECT_EQ(ua->values.size(), ub->values.size());
}

mesh::HexMesh parseWithThreads(const std::string& bytes, int threads) {
  mesh::HexMesh mesh;
  runWithThreads(threads, [&] { mesh = parse(bytes); });
  return mesh;
}

}  // namespace fast_path

TEST(VtkLegacyFastPath, EveryBinaryHexLayoutReadsTheSameMeshAsAsciiForAnyThreadCount) {
  using namespace fast_path;
  const BlockMesh block = blockMesh(40, 30, 20);  // 24,000 cells, 192,000 ids, 79,773 point values
  const mesh::HexMesh reference = parse(ascii(block));
  ASSERT_EQ(reference.cellCount(), 24000u);
  for (Layout layout : {Layout::Classic, Layout::Offsets64, Layout::Offsets32}) {
    const std::string bytes = binary(block, layout);
    for (int threads : {1, 2, 3}) {
      SCOPED_TRACE("layout " + std::to_string(static_cast<int>(layout)) + ", threads " + std::to_string(threads));
      expectSameMesh(parseWithThreads(bytes, threads), reference);
    }
  }
}

TEST(VtkLegacyFastPath, AVoxelAmongHexahedraIsReorderedAsTheGeneralPathDoes) {
  using namespace fast_path;
  BlockMesh block = blockMesh(20, 10, 10);
  // A voxel's nodes are ordered x fastest: swap 2,3 and 6,7 so the cell is the same box.
  auto& cell = block.cells[777];
  std::swap(cell[2], cell[3]);
  std::swap(cell[6], cell[7]);
  block.types[777] = 11;
  const mesh::HexMesh reference = parse(ascii(block));
  for (Layout layout : {Layout::Classic, Layout::Offsets64, Layout::Offsets32})
    expectSameMesh(parse(binary(block, layout)), reference);
  // And the voxel is the box the hexahedron was: its nodes back in hexahedron order.
  const BlockMesh plain = blockMesh(20, 10, 10);
  for (std::size_t k = 0; k < 8; ++k) EXPECT_EQ(reference.cells[777][k], static_cast<mesh::NodeId>(plain.cells[777][k]));
}

TEST(VtkLegacyFastPath, DefectsGiveTheGeneralPathsErrors) {
  using namespace fast_path;
  const BlockMesh good = blockMesh(40, 30, 20);
  // A node id past the points in the last cell, a negative one in the first chunk.
  for (const auto& [cell, slot, id] : {std::tuple{23999, 7, std::int64_t{999999}}, std::tuple{5, 3, std::int64_t{-4}}}) {
    BlockMesh bad = good;
    bad.cells[static_cast<std::size_t>(cell)][static_cast<std::size_t>(slot)] = id;
    const std::string expected = parseError(ascii(bad));
    ASSERT_NE(expected, test::kNoInputError);
    EXPECT_NE(expected.find("cell " + std::to_string(cell)), std::string::npos) << expected;
    for (Layout layout : {Layout::Classic, Layout::Offsets64, Layout::Offsets32})
      EXPECT_EQ(parseError(binary(bad, layout)), expected);
  }
  // Irregular records (a 7-node record, so the general path must find the defect) and a short
  // block: the general path's messages, unchanged.
  BigEndianFile f = binaryCube();
  f.text("CELLS 1 9\n").values<std::int32_t>({7, 0, 1, 2, 3, 4, 5, 6, 7}).text("\n");
  f.text("CELL_TYPES 1\n").values<std::int32_t>({12}).text("\n");
  EXPECT_NE(parseError(f.bytes()).find("does not match its 1 records"), std::string::npos) << parseError(f.bytes());
  BigEndianFile g = binaryCube();
  g.text("CELLS 2 8\nOFFSETS vtktypeint64\n").values<std::int64_t>({0, 8}).text("\n");
  g.text("CONNECTIVITY vtktypeint64\n").values<std::int64_t>({0, 1, 2, 3, 4, 5, 6});
  EXPECT_NE(parseError(g.bytes()).find("CONNECTIVITY needs 8 values of 8 bytes"), std::string::npos)
      << parseError(g.bytes());
}

}  // namespace
}  // namespace vrf::io
