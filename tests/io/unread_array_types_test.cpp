// Arrays of a type vrf does not read never stop a load: VTK's Bit and String arrays in a .vtu
// (ascii and appended), a string FIELD array and an ASCII FIELD array of an unknown type in a
// legacy file are skipped with a note, the arrays vrf reads are unchanged, and naming a skipped
// array as the velocity says why it is missing. A binary legacy array of an unknown type (whose
// width is unknown) is still an error.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/temp_directory.h"
#include "vrf/core/error.h"
#include "vrf/field/velocity_array.h"
#include "vrf/io/mesh_reader.h"

namespace vrf::io {
namespace {

namespace fs = std::filesystem;

fs::path write(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
  return file;
}

/// One unit hex with point velocity (1, 2, 3) everywhere, and `extraPoint` / `extraCell`
/// DataArrays beside it; `appended` goes into an <AppendedData> section.
std::string oneHexVtu(const std::string& extraPoint, const std::string& extraCell, const std::string& appended = "") {
  std::string xml = R"(<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt32">
  <UnstructuredGrid>
    <Piece NumberOfPoints="8" NumberOfCells="1">
      <PointData>
        <DataArray type="Float32" Name="velocity" NumberOfComponents="3" format="ascii">
          1 2 3 1 2 3 1 2 3 1 2 3 1 2 3 1 2 3 1 2 3 1 2 3
        </DataArray>
)" + extraPoint + R"(
      </PointData>
      <CellData>
        <DataArray type="Float64" Name="p" format="ascii">7</DataArray>
)" + extraCell + R"(
      </CellData>
      <Points>
        <DataArray type="Float32" NumberOfComponents="3" format="ascii">
          0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1
        </DataArray>
      </Points>
      <Cells>
        <DataArray type="Int32" Name="connectivity" format="ascii">0 1 2 3 4 5 6 7</DataArray>
        <DataArray type="Int32" Name="offsets" format="ascii">8</DataArray>
        <DataArray type="UInt8" Name="types" format="ascii">12</DataArray>
      </Cells>
    </Piece>
  </UnstructuredGrid>
)";
  if (!appended.empty()) xml += "  <AppendedData encoding=\"raw\">_" + appended + "\n  </AppendedData>\n";
  return xml + "</VTKFile>\n";
}

void expectReadArraysIntact(const mesh::HexMesh& m) {
  ASSERT_EQ(m.pointData.size(), 1u);
  ASSERT_EQ(m.cellData.size(), 1u);
  ASSERT_NE(m.pointData.find("velocity"), nullptr);
  EXPECT_EQ(m.pointData.find("velocity")->at(5, 2), 3.0f);
  ASSERT_NE(m.cellData.find("p"), nullptr);
  EXPECT_EQ(m.cellData.find("p")->at(0, 0), 7.0f);
}

TEST(UnreadArrayTypes, VtuBitAndStringArraysAreSkippedWithANote) {
  const fs::path dir = test::makeTempDirectory("unread_types");
  const fs::path file = write(dir / "flags.vtu",
                              oneHexVtu(R"(<DataArray type="Bit" Name="vtkGhostFlags" format="ascii">0 1 0 1 1 0 0 1</DataArray>)",
                                        R"(<DataArray type="String" Name="zone" format="ascii">102 108 117 105 100 0</DataArray>)"));
  const LoadedMesh loaded = readMesh(file);
  expectReadArraysIntact(loaded.mesh);
  ASSERT_EQ(loaded.mesh.skippedArrays.size(), 2u);
  EXPECT_EQ(loaded.mesh.skippedArrays[0].describe(), "point array 'vtkGhostFlags' of type Bit");
  EXPECT_EQ(loaded.mesh.skippedArrays[1].describe(), "cell array 'zone' of type String");
  ASSERT_EQ(loaded.warnings.size(), 2u);
  EXPECT_EQ(loaded.warnings[0],
            file.string() + ": note: skipped point array 'vtkGhostFlags' of type Bit (vrf reads numeric arrays only)");
  EXPECT_EQ(loaded.warnings[1],
            file.string() + ": note: skipped cell array 'zone' of type String (vrf reads numeric arrays only)");
  // The velocity rule passes over them; asking for one by name says why it is not there.
  EXPECT_EQ(field::resolveVelocityArray(loaded.mesh, "", file.string()).name, "velocity");
  try {
    (void)field::resolveVelocityArray(loaded.mesh, "vtkGhostFlags", file.string());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), file.string() +
                                         ": velocity array: the point array 'vtkGhostFlags' of type Bit was skipped: "
                                         "vrf reads numeric arrays only");
  }
  fs::remove_all(dir);
}

TEST(UnreadArrayTypes, AppendedBitArrayIsSkippedWithoutDecodingIt) {
  const fs::path dir = test::makeTempDirectory("unread_types_appended");
  // The offset points at bytes that are no valid block at all: skipping must not read them.
  const fs::path file =
      write(dir / "appended.vtu",
            oneHexVtu(R"(<DataArray type="Bit" Name="mask" format="appended" offset="0"/>)", "", "\xff\xff\xff"));
  const LoadedMesh loaded = readMesh(file);
  expectReadArraysIntact(loaded.mesh);
  ASSERT_EQ(loaded.mesh.skippedArrays.size(), 1u);
  EXPECT_EQ(loaded.mesh.skippedArrays[0].name, "mask");
  fs::remove_all(dir);
}

TEST(UnreadArrayTypes, AKnownTypeIsStillDecodedAndCheckedStrictly) {
  const fs::path dir = test::makeTempDirectory("unread_types_known");
  // A Float32 array with too few values is still an error: only unknown types are skipped.
  const fs::path file =
      write(dir / "short.vtu", oneHexVtu(R"(<DataArray type="Float32" Name="short" format="ascii">1 2</DataArray>)", ""));
  EXPECT_THROW((void)readMesh(file), InputError);
  fs::remove_all(dir);
}

std::string legacyHex(const std::string& cellData) {
  return "# vtk DataFile Version 3.0\nhex\n"
         "ASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 float\n0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\n"
         "CELLS 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\n" +
         cellData;
}

TEST(UnreadArrayTypes, LegacyStringAndUnknownAsciiFieldArraysAreSkippedWithANote) {
  const fs::path dir = test::makeTempDirectory("unread_types_legacy");
  const fs::path file = write(dir / "field.vtk", legacyHex("CELL_DATA 1\nFIELD FieldData 4\n"
                                                          "zone 1 1 string\nfluid\n"
                                                          "U 3 1 float\n1 2 3\n"
                                                          "when 2 1 vtkTimeStamp\n17 18\n"
                                                          "p 1 1 double\n7\n"));
  const LoadedMesh loaded = readMesh(file);
  ASSERT_EQ(loaded.mesh.cellData.size(), 2u);
  EXPECT_EQ(loaded.mesh.cellData.find("U")->at(0, 1), 2.0f);
  EXPECT_EQ(loaded.mesh.cellData.find("p")->at(0, 0), 7.0f) << "the array after the skipped one is read";
  ASSERT_EQ(loaded.mesh.skippedArrays.size(), 2u);
  EXPECT_EQ(loaded.mesh.skippedArrays[0].describe(), "cell array 'zone' of type string");
  EXPECT_EQ(loaded.mesh.skippedArrays[1].describe(), "cell array 'when' of type vtkTimeStamp");
  ASSERT_EQ(loaded.warnings.size(), 2u);
  EXPECT_NE(loaded.warnings[1].find(": note: skipped cell array 'when' of type vtkTimeStamp"), std::string::npos);
  fs::remove_all(dir);
}

TEST(UnreadArrayTypes, LegacyUnknownAsciiArrayCutShortIsAnError) {
  const fs::path dir = test::makeTempDirectory("unread_types_legacy_short");
  const fs::path file = write(dir / "short.vtk", legacyHex("CELL_DATA 1\nFIELD FieldData 1\nwhen 3 1 vtkTimeStamp\n17 18\n"));
  try {
    (void)readMesh(file);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unexpected end of file in the values of FIELD array 'when' (2 of 3)"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vrf::io
