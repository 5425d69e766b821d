#pragma once
/// \file The unstructured hexahedral mesh: the data every later stage reads.
///
/// Node order within a cell is VTK_HEXAHEDRON: the bottom quad 0-1-2-3 counter-clockwise seen
/// from the top, then the top quad 4-5-6-7 above it (node 4 above node 0). For the unit cube,
/// node i sits at (x,y,z) = kHexCorner[i].
///
/// Indices are 32-bit: a mesh (or one rank's piece of it) holds at most kMaxNodes nodes and
/// kMaxCells cells. Past that, data must come as pieces (.pvtu): each rank indexes its own piece
/// locally with 32 bits, and a 64-bit global node id array ties the pieces together. Readers
/// check the limits and fail with a clear error instead of wrapping.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "vrf/core/types.h"
#include "vrf/mesh/data_array.h"
#include "vrf/mesh/skipped_array.h"

namespace vrf::mesh {

using NodeId = std::uint32_t;
using CellId = std::uint32_t;

/// Largest node count a HexMesh may hold (the top value stays free as an invalid marker).
inline constexpr std::uint64_t kMaxNodes = std::numeric_limits<NodeId>::max() - 1u;
/// Largest cell count a HexMesh may hold.
inline constexpr std::uint64_t kMaxCells = std::numeric_limits<CellId>::max() - 1u;

/// Eight node ids in VTK_HEXAHEDRON order.
using Hex = std::array<NodeId, 8>;

/// Parametric corner (0 or 1 per axis) of each VTK_HEXAHEDRON node.
inline constexpr std::array<std::array<int, 3>, 8> kHexCorner{{
    {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};

/// VTK_VOXEL node i goes to VTK_HEXAHEDRON position kVoxelToHex[i] (voxels order x fastest).
inline constexpr std::array<int, 8> kVoxelToHex{0, 1, 3, 2, 4, 5, 7, 6};

/// Higher-order hexahedra a file held, by VTK type, and the linear hexahedra they became on load
/// (mesh/higher_order_hex.h).
struct SubdivisionCounts {
  std::uint64_t quadratic = 0;     ///< VTK_QUADRATIC_HEXAHEDRON (25) cells.
  std::uint64_t triquadratic = 0;  ///< VTK_TRIQUADRATIC_HEXAHEDRON (29) cells.
  std::uint64_t lagrange = 0;      ///< VTK_LAGRANGE_HEXAHEDRON (72) cells.
  std::uint64_t childCells = 0;    ///< Linear hexahedra they were subdivided into.

  std::uint64_t sourceCells() const { return quadratic + triquadratic + lagrange; }
  SubdivisionCounts& operator+=(const SubdivisionCounts& other) {
    quadratic += other.quadratic;
    triquadratic += other.triquadratic;
    lagrange += other.lagrange;
    childCells += other.childCells;
    return *this;
  }
};

/// An unstructured mesh of hexahedra with named point and cell arrays. Immutable once the
/// pipeline starts; readers and generators fill it.
struct HexMesh {
  std::vector<Vec3f> points;
  std::vector<Hex> cells;
  FieldSet pointData;  ///< Each array has points.size() tuples.
  FieldSet cellData;   ///< Each array has cells.size() tuples.
  /// Optional 64-bit global node ids (from a "GlobalNodeIds" array), used to merge pieces.
  std::vector<std::int64_t> globalNodeIds;
  /// How many of the cells were VTK_VOXEL in the file (reordered to hexahedra on load).
  std::uint64_t voxelsConverted = 0;
  /// Arrays of the file that were not read because vrf does not read their type.
  std::vector<SkippedArray> skippedArrays;
  /// The higher-order cells of the file, subdivided into linear hexahedra on load.
  SubdivisionCounts subdivided;

  std::size_t nodeCount() const { return points.size(); }
  std::size_t cellCount() const { return cells.size(); }

  /// Bounds of all nodes.
  Bounds3f bounds() const;

  /// Bytes held by the mesh in memory (coordinates, connectivity, arrays, ids).
  std::size_t memoryBytes() const;
};

}  // namespace vrf::mesh
