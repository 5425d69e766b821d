// StructuredAssembly and the extent checks on grids built here from formulas: pieces merged by
// their (i, j, k) index, VTK's ghost flags (values from vtkDataSetAttributes: DUPLICATECELL 1,
// HIDDENCELL 32, HIDDENPOINT 2), left-handed grids, dimension and memory checks.

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "support/error_capture.h"
#include "vrf/io/structured_grid.h"
#include "vrf/mesh/mesh_validation.h"

namespace vrf::io {
namespace {

constexpr std::uint64_t kBudget = std::uint64_t{1} << 30;

/// A piece on `extent` of the grid x = sx i, y = 0.5 j, z = 0.25 k, with point array "x" (the
/// node's x) and cell array "cell" (the global cell index on a 4 x 2 x 2-cell whole grid).
StructuredPiece piece(const GridExtent& extent, double sx = 1.0) {
  StructuredPiece p;
  p.extent = extent;
  mesh::DataArray x{"x", 1, {}, ScalarType::Float32};
  mesh::DataArray cell{"cell", 1, {}, ScalarType::Int32};
  for (std::int64_t k = extent.lo[2]; k <= extent.hi[2]; ++k)
    for (std::int64_t j = extent.lo[1]; j <= extent.hi[1]; ++j)
      for (std::int64_t i = extent.lo[0]; i <= extent.hi[0]; ++i) {
        p.points.emplace_back(static_cast<float>(sx * static_cast<double>(i)), 0.5f * static_cast<float>(j),
                              0.25f * static_cast<float>(k));
        x.values.push_back(static_cast<float>(sx * static_cast<double>(i)));
        if (i < extent.hi[0] && j < extent.hi[1] && k < extent.hi[2])
          cell.values.push_back(static_cast<float>(i + 4 * j + 8 * k));
      }
  p.pointData.add(std::move(x));
  p.cellData.add(std::move(cell));
  return p;
}

const GridExtent kWhole{{0, 0, 0}, {4, 2, 2}};

std::set<int> cellValues(const mesh::HexMesh& mesh) {
  std::set<int> out;
  for (float v : mesh.cellData.find("cell")->values) out.insert(static_cast<int>(v));
  return out;
}

TEST(StructuredAssembly, PiecesSharingAFaceMergeByIndex) {
  MemoryEstimate memory(kBudget, "t");
  StructuredAssembly assembly(kWhole, "t", memory);
  assembly.add(piece({{0, 0, 0}, {2, 2, 2}}), "piece 0", false);
  assembly.add(piece({{2, 0, 0}, {4, 2, 2}}), "piece 1", false);
  const mesh::HexMesh mesh = assembly.finish();
  EXPECT_EQ(mesh.nodeCount(), 5u * 3u * 3u);  // the i = 2 plane once
  ASSERT_EQ(mesh.cellCount(), 16u);
  EXPECT_EQ(cellValues(mesh).size(), 16u);
  // Cell (3, 1, 1) = 15: node 0 at (3, 0.5, 0.25), node 6 at (4, 1, 0.5).
  const mesh::Hex& hex = mesh.cells[15];
  EXPECT_EQ(mesh.cellData.find("cell")->values[15], 15.0f);
  EXPECT_EQ(mesh.points[hex[0]], Vec3f(3.0f, 0.5f, 0.25f));
  EXPECT_EQ(mesh.points[hex[6]], Vec3f(4.0f, 1.0f, 0.5f));
  EXPECT_EQ(mesh.pointData.find("x")->values[hex[6]], 4.0f);
  EXPECT_TRUE(mesh::validateMesh(mesh).clean());
}

TEST(StructuredAssembly, GhostFlagsSkipCells) {
  MemoryEstimate memory(kBudget, "t");
  StructuredAssembly assembly(kWhole, "t", memory);
  // Ghost level 1: each piece also holds the other's first cell layer, flagged DUPLICATECELL.
  StructuredPiece left = piece({{0, 0, 0}, {3, 2, 2}});
  left.cellGhost.assign(12, 0);
  for (std::size_t c = 2; c < 12; c += 3) left.cellGhost[c] = kDuplicateCell;  // i = 2 belongs to the right
  left.cellGhost[0] = kHiddenCell;                                              // cell 0 blanked
  StructuredPiece right = piece({{1, 0, 0}, {4, 2, 2}});
  right.cellGhost.assign(12, 0);
  for (std::size_t c = 0; c < 12; c += 3) right.cellGhost[c] = kDuplicateCell;  // i = 1 belongs to the left
  right.pointGhost.assign(right.points.size(), 0);
  right.pointGhost.back() = kHiddenPoint;  // node (4, 2, 2): hides cell (3, 1, 1) = 15
  assembly.add(std::move(left), "left", false);
  assembly.add(std::move(right), "right", false);
  const mesh::HexMesh mesh = assembly.finish();
  const std::set<int> cells = cellValues(mesh);
  EXPECT_EQ(cells.size(), 14u);
  EXPECT_FALSE(cells.contains(0));
  EXPECT_FALSE(cells.contains(15));
  EXPECT_TRUE(cells.contains(2));  // held by the right piece as its own
  EXPECT_EQ(mesh.nodeCount(), 5u * 3u * 3u - 2u);  // (4, 2, 2) and (0, 0, 0) are each on no kept cell
}

TEST(StructuredAssembly, LeftHandedGridIsMirrored) {
  MemoryEstimate memory(kBudget, "t");
  StructuredAssembly assembly(kWhole, "t", memory);
  assembly.add(piece(kWhole, -1.0), "p", false);
  const mesh::HexMesh mesh = assembly.finish();
  EXPECT_TRUE(mesh::validateMesh(mesh).clean());
  // Node 0 of cell 0 at grid node (1, 0, 0) = x -1, node 1 at (0, 0, 0).
  EXPECT_EQ(mesh.points[mesh.cells[0][0]], Vec3f(-1.0f, 0.0f, 0.0f));
  EXPECT_EQ(mesh.points[mesh.cells[0][1]], Vec3f(0.0f, 0.0f, 0.0f));
  EXPECT_EQ(mesh.points[mesh.cells[0][4]], Vec3f(-1.0f, 0.0f, 0.25f));
}

TEST(StructuredAssembly, MismatchedPiecesAreRefused) {
  MemoryEstimate memory(kBudget, "t");
  StructuredAssembly assembly(kWhole, "t", memory);
  assembly.add(piece({{0, 0, 0}, {2, 2, 2}}), "piece 0", false);
  StructuredPiece other = piece({{2, 0, 0}, {4, 2, 2}});
  other.pointData.find("x")->name = "y";
  EXPECT_EQ(test::inputErrorOf([&] { assembly.add(std::move(other), "piece 1", false); }),
            "t: piece 1: point array \"y\" (1 components) does not match the first piece's arrays");
  EXPECT_NE(test::inputErrorOf([&] { assembly.add(piece({{3, 0, 0}, {5, 2, 2}}), "piece 2", false); })
                .find("leaves the whole extent"),
            std::string::npos);
  EXPECT_NE(test::inputErrorOf([&] { assembly.add(piece({{1, 0, 0}, {1, 2, 2}}), "piece 3", false); }).find("is flat"),
            std::string::npos);
}

TEST(StructuredGrid, DimensionsAreChecked) {
  EXPECT_EQ(checkGridDimensions({5, 4, 3}, "g", "here"), 60u);
  EXPECT_EQ(test::inputErrorOf([] { checkGridDimensions({5, 1, 3}, "g", "here"); }),
            "g: here: the grid is 5 x 1 x 3 nodes: with 1 node along j it has no hexahedra (vrf renders 3-D grids only)");
  // 2^22 per axis: 2^66 nodes, which a 64-bit product would wrap to 0.
  const std::uint64_t n = std::uint64_t{1} << 22;
  EXPECT_NE(test::inputErrorOf([&] { checkGridDimensions({n, n, n}, "g", "here"); }).find("exceed the 32-bit limit"),
            std::string::npos);
  EXPECT_NE(test::inputErrorOf([] { checkGridDimensions({70000, 70000, 2}, "g", "here"); }).find("32-bit"),
            std::string::npos);
}

TEST(StructuredGrid, ExtentsAreParsed) {
  const GridExtent e = parseGridExtent(" 0 4\n-1 3 2 2 ", "f", "p");
  EXPECT_EQ(e.lo, (std::array<std::int64_t, 3>{0, -1, 2}));
  EXPECT_EQ(e.hi, (std::array<std::int64_t, 3>{4, 3, 2}));
  EXPECT_NE(test::inputErrorOf([] { parseGridExtent("0 4 0 3 0", "f", "p"); }), test::kNoInputError);
  EXPECT_NE(test::inputErrorOf([] { parseGridExtent("0 4 0 3 2 1", "f", "p"); }).find("ends before it starts along k"),
            std::string::npos);
  EXPECT_NE(test::inputErrorOf([] { parseGridExtent("0 4 0 3 0 9223372036854775807", "f", "p"); }),
            test::kNoInputError);
}

TEST(StructuredGrid, AllocationIsChargedToTheBudget) {
  MemoryEstimate memory(4096, "t");
  StructuredAssembly assembly({{0, 0, 0}, {99, 99, 99}}, "t", memory);
  EXPECT_NE(test::inputErrorOf([&] { assembly.add(piece({{0, 0, 0}, {2, 2, 2}}), "p", false); }).find("memory budget"),
            std::string::npos);
}

TEST(StructuredGrid, GhostArrayIsTakenOut) {
  mesh::FieldSet fields;
  fields.add({"vtkGhostType", 1, {0.0f, 32.0f, 1.0f}, ScalarType::UInt8});
  fields.add({"p", 1, {1.0f, 2.0f, 3.0f}, ScalarType::Float32});
  EXPECT_EQ(takeGhostArray(fields, "f", "CellData"), (std::vector<std::uint8_t>{0, 32, 1}));
  EXPECT_EQ(fields.size(), 1u);
  fields.add({"vtkGhostType", 1, {0.0f, 256.0f}, ScalarType::Float32});
  EXPECT_NE(test::inputErrorOf([&] { takeGhostArray(fields, "f", "CellData"); }).find("not a flag byte"),
            std::string::npos);
}

}  // namespace
}  // namespace vrf::io
