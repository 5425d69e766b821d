// io::peekMeshCounts: the counts a mesh file's head declares, read without loading the mesh.
#include "vrf/io/mesh_counts.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/temp_directory.h"

namespace vrf::io {
namespace {

namespace fs = std::filesystem;

void writeText(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

TEST(PeekMeshCounts, LegacyAsciiReadsThePointsAndCellsLines) {
  test::TemporaryDirectory dir("peek-legacy");
  writeText(dir / "m.vtk",
            "# vtk DataFile Version 3.0\nPOINTS in the title 99 float\nASCII\nDATASET UNSTRUCTURED_GRID\n"
            "POINTS 8 float\n0 0 0 1 0 0 1 1 0 0 1 0\n0 0 1 1 0 1 1 1 1 0 1 1\nCELLS 1 9\n8 0 1 2 3 4 5 6 7\n"
            "CELL_TYPES 1\n12\n");
  const MeshCounts counts = peekMeshCounts(dir / "m.vtk");
  EXPECT_EQ(counts.nodes, std::optional<std::uint64_t>(8));
  EXPECT_EQ(counts.cells, std::optional<std::uint64_t>(1));
}

TEST(PeekMeshCounts, Legacy51CellsCountsOffsets) {
  test::TemporaryDirectory dir("peek-legacy51");
  writeText(dir / "m.vtk",
            "# vtk DataFile Version 5.1\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 float\n"
            "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\nCELLS 3 16\nOFFSETS vtktypeint64\n0 8 16\n");
  EXPECT_EQ(peekMeshCounts(dir / "m.vtk").cells, std::optional<std::uint64_t>(2));
}

TEST(PeekMeshCounts, LegacyBinaryStopsAtTheFirstBinaryBlock) {
  test::TemporaryDirectory dir("peek-binary");
  std::string text = "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 2 float\n";
  text += std::string(24, '\n');  // bytes that happen to look like empty lines
  text += "CELLS 7 8\n";           // inside binary data: not a line to trust
  writeText(dir / "m.vtk", text);
  const MeshCounts counts = peekMeshCounts(dir / "m.vtk");
  EXPECT_EQ(counts.nodes, std::optional<std::uint64_t>(2));
  EXPECT_FALSE(counts.cells.has_value());
}

TEST(PeekMeshCounts, VtuReadsTheFirstPieceAndPvtuSumsItsPieces) {
  test::TemporaryDirectory dir("peek-vtu");
  writeText(dir / "a.vtu", "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid>\n"
                           "<Piece  NumberOfCells='3' NumberOfPoints=\"16\" >\n");
  writeText(dir / "b.vtu", "<VTKFile><UnstructuredGrid><Piece NumberOfPoints=\"12\" NumberOfCells=\"2\">");
  const MeshCounts a = peekMeshCounts(dir / "a.vtu");
  EXPECT_EQ(a.nodes, std::optional<std::uint64_t>(16));
  EXPECT_EQ(a.cells, std::optional<std::uint64_t>(3));
  writeText(dir / "m.pvtu", "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\">\n"
                            "<PUnstructuredGrid GhostLevel=\"0\">\n<PPoints><PDataArray type=\"Float32\" "
                            "NumberOfComponents=\"3\"/></PPoints>\n<Piece Source=\"a.vtu\"/>\n<Piece Source=\"b.vtu\"/>\n"
                            "</PUnstructuredGrid>\n</VTKFile>\n");
  const MeshCounts sum = peekMeshCounts(dir / "m.pvtu");
  EXPECT_EQ(sum.nodes, std::optional<std::uint64_t>(28));
  EXPECT_EQ(sum.cells, std::optional<std::uint64_t>(5));
}

TEST(PeekMeshCounts, WhatCannotBeReadIsLeftToTheReader) {
  test::TemporaryDirectory dir("peek-missing");
  EXPECT_FALSE(peekMeshCounts(dir / "missing.vtu").nodes.has_value());
  ASSERT_EQ(::mkfifo((dir / "f.vtk").c_str(), 0600), 0);
  EXPECT_FALSE(peekMeshCounts(dir / "f.vtk").nodes.has_value());  // returns: a FIFO is not opened
}

}  // namespace
}  // namespace vrf::io
