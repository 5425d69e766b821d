// Multiblock .vtm (io/vtm_reader.h): the volume blocks read and merged like .pvtu pieces, the
// boundary surfaces skipped with a note, and every defect a one-line InputError naming the .vtm
// and the block. Expected meshes come from files foamToVTK and VTK wrote (tests/data/openfoam,
// tests/data/real/box_pieces*).
#include "vrf/io/vtm_reader.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <fstream>
#include <string>

#include "support/error_capture.h"
#include "support/temp_directory.h"
#include "vrf/core/error.h"
#include "vrf/io/mesh_files.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/io/pvtu_reader.h"

namespace vrf::io {
namespace {

namespace fs = std::filesystem;
const fs::path kData = fs::path(VRF_TEST_SOURCE_DIR) / "data";

void writeText(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::string vtm(const std::string& blocks) {
  return "<?xml version=\"1.0\"?>\n<VTKFile type=\"vtkMultiBlockDataSet\" version=\"1.0\">\n<vtkMultiBlockDataSet>\n" +
         blocks + "</vtkMultiBlockDataSet>\n</VTKFile>\n";
}

std::string errorOf(const std::function<void()>& body) { return test::oneLineInputErrorOf(body); }

TEST(VtmReader, ReadsFoamToVtkMultiblock) {
  // foamToVTK's cavity432: 4 x 3 x 2 hexahedra on 60 nodes (tests/data/openfoam/README.md).
  const LoadedMesh loaded = readMesh(kData / "openfoam/vtk/cavity432_1.vtm");
  EXPECT_EQ(loaded.format, "vtm");
  EXPECT_EQ(loaded.mesh.cellCount(), 24u);
  EXPECT_EQ(loaded.mesh.nodeCount(), 60u);
  EXPECT_NE(loaded.mesh.pointData.find("U"), nullptr);
  EXPECT_TRUE(loaded.warnings.empty());
  const std::vector<fs::path> files = meshFiles(kData / "openfoam/vtk/cavity432_1.vtm");
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[1], (kData / "openfoam/vtk/cavity432_1/internal.vtu").lexically_normal());
}

TEST(VtmReader, MergesVolumeBlocksLikePvtuPiecesAndSkipsSurfaces) {
  test::TemporaryDirectory dir("vtm-merge");
  fs::create_directories(dir / "volume");
  for (const char* piece : {"box_pieces_0.vtu", "box_pieces_1.vtu"})
    fs::copy_file(kData / "real" / piece, dir / "volume" / piece);
  writeText(dir / "walls.vtp", "polygonal data, never opened");
  writeText(dir / "m.vtm", vtm("<Block index=\"0\" name=\"internal\">\n"
                               "  <Piece index=\"0\"><DataSet index=\"0\" file=\"volume/box_pieces_0.vtu\"/></Piece>\n"
                               "  <Piece index=\"1\"><DataSet index=\"0\" file=\"volume/box_pieces_1.vtu\"/></Piece>\n"
                               "</Block>\n"
                               "<Block index=\"1\" name=\"boundary\">\n"
                               "  <DataSet index=\"0\" name=\"walls\" file=\"walls.vtp\"/>\n"
                               "  <DataSet index=\"1\" name=\"empty\"/>\n"
                               "</Block>\n"));
  std::vector<std::string> notes;
  const mesh::HexMesh merged = readVtm(dir / "m.vtm", defaultReadLimits(), &notes);
  const mesh::HexMesh expected = readPvtu(kData / "real/box_pieces.pvtu");
  EXPECT_EQ(merged.cellCount(), 12u);  // the 3 x 2 x 2 box of make_vtk_fixtures.py
  EXPECT_EQ(merged.nodeCount(), 36u);
  EXPECT_EQ(merged.points, expected.points);
  EXPECT_EQ(merged.cells, expected.cells);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0], "note: " + (dir / "m.vtm").string() +
                          ": Block 1 'boundary' > DataSet 0 'walls' (line 9): skipped (polygonal data: a boundary "
                          "surface, no 3-D cells)");
  // readMesh hands the note on as a warning line (printed by render, dropped by --quiet).
  const LoadedMesh loaded = readMesh(dir / "m.vtm");
  ASSERT_EQ(loaded.warnings.size(), 1u);
  EXPECT_EQ(loaded.warnings[0], notes[0]);
  EXPECT_EQ(meshFiles(dir / "m.vtm").size(), 4u);  // the .vtm, two pieces, the surface
}

TEST(VtmReader, BadBlocksAreOneLineNamingTheVtmAndTheBlock) {
  test::TemporaryDirectory dir("vtm-errors");
  fs::copy_file(kData / "real/box_pieces_0.vtu", dir / "a.vtu");
  writeText(dir / "walls.vtp", "");
  const std::string source = (dir / "m.vtm").string();
  const auto error = [&](const std::string& text) {
    writeText(dir / "m.vtm", text);
    return errorOf([&] { readVtm(dir / "m.vtm"); });
  };
  EXPECT_EQ(error(vtm("<DataSet name=\"internal\" file=\"gone/internal.vtu\"/>\n")),
            source + ": DataSet 0 'internal' (line 4): file 'gone/internal.vtu': not found");
  EXPECT_EQ(error(vtm("<DataSet file=\"../a.vtu\"/>\n")),
            source + ": DataSet 0 (line 4): file '../a.vtu' leaves the folder of the .vtm; its blocks must lie in it or "
                     "below it (--allow-outside-pieces follows such paths)");
  EXPECT_EQ(error(vtm("<DataSet file=\"a.vtu\"/>\n<Block><DataSet file=\"./a.vtu\"/></Block>\n")),
            source + ": Block 1 > DataSet 0 (line 5): file './a.vtu' is also DataSet 0 (line 4); every block file must "
                     "be listed once");
  EXPECT_EQ(error(vtm("<DataSet file=\"walls.vtp\"/>\n")),
            source + ": vtkMultiBlockDataSet: holds no volume block (every block is a boundary surface)");
  EXPECT_EQ(error(vtm("<Block/>\n")), source + ": vtkMultiBlockDataSet: names no block files");
  EXPECT_EQ(error(vtm("<DataSet file=\"m.vtm\"/>\n")),
            source + ": DataSet 0 (line 4): file 'm.vtm': a block must be a mesh file, not another .vtm");
  EXPECT_EQ(error("<VTKFile type=\"UnstructuredGrid\"/>"), source + ": VTKFile (line 1): type 'UnstructuredGrid' is not vtkMultiBlockDataSet");
  EXPECT_EQ(error("<VTKFile type=\"vtkMultiBlockDataSet\"/>"), source + ": VTKFile: no <vtkMultiBlockDataSet> element");
  // Truncated: the XML parser's error with its line.
  EXPECT_EQ(error(vtm("<DataSet file=\"a.vtu\"/>\n").substr(0, 110)).rfind(source + ": line ", 0), 0u);
  // Nesting past the limit.
  std::string deep;
  for (int i = 0; i <= kMaxMultiBlockDepth; ++i) deep += "<Block>";
  for (int i = 0; i <= kMaxMultiBlockDepth; ++i) deep += "</Block>";
  EXPECT_NE(error(vtm(deep)).find("blocks nested deeper than 32"), std::string::npos);
  // A corrupt block: the .vtm and the block, then the block file's own message.
  writeText(dir / "bad.vtu", "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid><Piece NumberOfPoints=\"8\"");
  EXPECT_EQ(error(vtm("<DataSet file=\"bad.vtu\"/>\n")).rfind(source + ": DataSet 0 (line 4): " + (dir / "bad.vtu").string() + ": ", 0),
            0u);
  // Outside files follow the .pvtu policy: allowed with --allow-outside-pieces.
  fs::create_directories(dir / "sub");
  writeText(dir / "sub/up.vtm", vtm("<DataSet file=\"../a.vtu\"/>\n"));
  ReadLimits limits = defaultReadLimits();
  limits.allowOutsidePieces = true;
  EXPECT_EQ(readVtm(dir / "sub/up.vtm", limits).cellCount(), readMesh(dir / "a.vtu").mesh.cellCount());
}

TEST(VtmReader, BlocksShareTheMemoryBudget) {
  test::TemporaryDirectory dir("vtm-budget");
  fs::copy_file(kData / "real/box_pieces_0.vtu", dir / "a.vtu");
  fs::copy_file(kData / "real/box_pieces_1.vtu", dir / "b.vtu");
  writeText(dir / "m.vtm", vtm("<DataSet file=\"a.vtu\"/>\n<DataSet file=\"b.vtu\"/>\n"));
  ReadLimits limits = defaultReadLimits();
  limits.memoryBudgetBytes = 600;  // less than the two files' bytes: the read stops with the budget
  EXPECT_NE(errorOf([&] { readVtm(dir / "m.vtm", limits); }).find("memory budget"), std::string::npos);
}

}  // namespace
}  // namespace vrf::io
