#pragma once
/// \file Structured grids (VTK's structured grid, rectilinear grid and image data) as hexahedra:
/// blocks of i x j x k nodes on a whole extent, VTK's ghost/blanking flags, and the conversion
/// that every structured reader (legacy and XML, single and parallel) ends in.
///
/// Nodes are numbered i fastest, then j, then k, as VTK stores them; cell (i, j, k) spans nodes
/// (i..i+1, j..j+1, k..k+1) and becomes a VTK_HEXAHEDRON (hex_mesh.h) with node 0 at (i, j, k),
/// node 1 at (i+1, j, k), node 3 at (i, j+1, k) and node 4 at (i, j, k+1). A left-handed grid
/// (negative spacing, mirrored coordinates) would make every such hex inverted, so its cells are
/// written mirrored in i instead (node 0 at (i+1, j, k), node 1 at (i, j, k), ...): the hexes are
/// then positively oriented, as mesh validation requires.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "vrf/core/types.h"
#include "vrf/io/read_limits.h"
#include "vrf/mesh/data_array.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::io {

/// VTK's ghost array (vtkDataSetAttributes::GhostArrayName()): one uint8 of flag bits per point
/// or cell. vrf uses it to skip cells and never passes it on as data.
inline constexpr std::string_view kGhostArrayName = "vtkGhostType";
/// Cell flag vtkDataSetAttributes::DUPLICATECELL: another piece owns this cell.
inline constexpr std::uint8_t kDuplicateCell = 1;
/// Cell flag vtkDataSetAttributes::HIDDENCELL: the cell is blanked (vtkStructuredGrid::BlankCell).
inline constexpr std::uint8_t kHiddenCell = 32;
/// Point flag vtkDataSetAttributes::HIDDENPOINT: the point is blanked, and so is every cell on it
/// (vtkStructuredGrid::IsCellVisible).
inline constexpr std::uint8_t kHiddenPoint = 2;

/// A box of node indices, inclusive on both ends per axis: VTK's Extent "i0 i1 j0 j1 k0 k1".
struct GridExtent {
  std::array<std::int64_t, 3> lo{0, 0, 0};
  std::array<std::int64_t, 3> hi{0, 0, 0};

  /// Nodes along each axis (hi - lo + 1); the extent must be valid (lo <= hi).
  std::array<std::uint64_t, 3> nodeDims() const;
  /// True when `inner` lies inside this extent.
  bool contains(const GridExtent& inner) const;
  bool operator==(const GridExtent&) const = default;
};

/// Parses "i0 i1 j0 j1 k0 k1" (six integers, lo <= hi on each axis, within +-2^62); InputError
/// naming `place` otherwise.
GridExtent parseGridExtent(std::string_view text, const std::string& source, const std::string& place);

/// Checks the node dimensions of a whole grid before anything is allocated: at least 2 nodes on
/// every axis (an i x j x 1 grid holds quadrilaterals, not hexahedra), and node and cell counts,
/// computed without overflow, within the 32-bit limits. Returns the node count; InputError
/// "<source>: <place>: ..." otherwise.
std::uint64_t checkGridDimensions(const std::array<std::uint64_t, 3>& nodeDims, const std::string& source,
                                  const std::string& place);

/// The data of one block of a grid on its extent (which has at least 2 nodes on every axis).
struct StructuredPiece {
  GridExtent extent;
  std::vector<Vec3f> points;           ///< One per node of the extent, i fastest.
  mesh::FieldSet pointData;            ///< One tuple per node.
  mesh::FieldSet cellData;             ///< One tuple per cell.
  std::vector<std::uint8_t> pointGhost;  ///< vtkGhostType of the points, or empty.
  std::vector<std::uint8_t> cellGhost;   ///< vtkGhostType of the cells, or empty.
};

/// Removes the array named vtkGhostType from `fields` and returns its flag bytes (empty when
/// there is none). InputError naming `place` if it has more than one component or a value that
/// is not an integer in [0, 255].
std::vector<std::uint8_t> takeGhostArray(mesh::FieldSet& fields, const std::string& source, const std::string& place);

/// Gathers the pieces of a grid on its whole extent and turns the result into a HexMesh.
/// Nodes shared by pieces (their common faces) are one node, by their global (i, j, k) index.
/// A cell is kept when some piece holds it without the DUPLICATECELL flag, no piece marks it
/// HIDDENCELL and none of its nodes is HIDDENPOINT. Only nodes of kept cells are kept, in grid
/// order, with their point data; cell data follows the kept cells.
class StructuredAssembly {
 public:
  /// `whole` must have passed checkGridDimensions. Global buffers are charged to `memory`.
  StructuredAssembly(GridExtent whole, std::string source, MemoryEstimate& memory);

  /// Adds a piece. Its extent must lie in the whole extent, its arrays must hold one tuple per
  /// node or cell of it, and its arrays must match the first piece's in names and components;
  /// InputError naming `place` otherwise. `alreadyCharged`: the piece's buffers are charged to
  /// the memory estimate already (the first piece of a one-file grid is adopted, not copied).
  void add(StructuredPiece piece, const std::string& place, bool alreadyCharged);

  /// The hexahedral mesh of the kept cells (after at least one add()).
  mesh::HexMesh finish();

 private:
  void allocate(const StructuredPiece& shape);
  std::uint64_t nodeIndex(std::int64_t i, std::int64_t j, std::int64_t k) const;
  std::uint64_t cellIndex(std::int64_t i, std::int64_t j, std::int64_t k) const;

  GridExtent whole_;
  std::array<std::uint64_t, 3> dims_;
  std::string source_;
  MemoryEstimate& memory_;
  bool started_ = false;
  std::vector<Vec3f> points_;
  mesh::FieldSet pointData_;
  mesh::FieldSet cellData_;
  std::vector<std::uint8_t> pointHidden_;  ///< 1 where a piece flags the node HIDDENPOINT.
  std::vector<std::uint8_t> cellState_;    ///< CellState per cell of the whole extent.
};

}  // namespace vrf::io
