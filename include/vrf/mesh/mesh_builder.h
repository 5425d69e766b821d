#pragma once
/// \file Turns the cells a reader finds (VTK type code + node ids) into a HexMesh: checks node
/// counts and index ranges, reorders VTK_VOXEL to VTK_HEXAHEDRON, subdivides higher-order
/// hexahedra into linear ones (mesh/higher_order_hex.h), and rejects meshes with other cell types
/// with an error that gives the count per type.

#include <cstdint>
#include <map>
#include <span>
#include <string>

#include "vrf/mesh/hex_mesh.h"
#include "vrf/mesh/higher_order_hex.h"

namespace vrf::mesh {

class MeshBuilder {
 public:
  /// `source` names the file in error messages.
  explicit MeshBuilder(std::string source);

  /// Sets the node coordinates; throws InputError if there are more than kMaxNodes.
  void setPoints(std::vector<Vec3f> points);
  /// Reserves room for `cells` cells; throws InputError if `cells` exceeds kMaxCells.
  void reserveCells(std::uint64_t cells);

  /// Adds cell number `cellIndex` of the file (used in messages) with VTK type `vtkType`.
  /// Hexahedra and voxels are stored, higher-order hexahedra kept for finish() to subdivide;
  /// other types are counted and reported by finish().
  /// Throws InputError for a wrong node count or an out-of-range node id.
  void addCell(std::uint64_t cellIndex, int vtkType, std::span<const std::int64_t> nodeIds);

  /// Stores `cells`, VTK_HEXAHEDRON cells in file order with node ids a reader has checked
  /// against the points, instead of adding them one by one (the fast path of large meshes);
  /// only before any addCell. Throws InputError past kMaxCells.
  void setHexahedra(std::vector<Hex> cells);

  /// Number of cells added so far (stored or not).
  std::uint64_t cellsSeen() const { return cellsSeen_; }

  /// Cell arrays are given for every cell of the file; cells that were not stored would
  /// misalign them, so finish() only succeeds when every cell was a hex or voxel.
  FieldSet& pointData() { return mesh_.pointData; }
  FieldSet& cellData() { return mesh_.cellData; }
  std::vector<std::int64_t>& globalNodeIds() { return mesh_.globalNodeIds; }
  /// Names the cell array that holds VTK_LAGRANGE_HEXAHEDRON orders (a .vtu's CellData
  /// HigherOrderDegrees attribute); "HigherOrderDegrees" unless a reader says otherwise.
  void setHigherOrderDegreesArray(std::string name) { higherOrder_.degreesArray = std::move(name); }

  /// Returns the mesh; throws InputError listing the count per cell type if any cell was
  /// not a hexahedron or voxel, or if an array's tuple count does not match.
  HexMesh finish();

 private:
  std::string source_;
  HexMesh mesh_;
  std::uint64_t cellsSeen_ = 0;
  std::map<int, std::uint64_t> unsupported_;  ///< VTK type -> count.
  HigherOrderCells higherOrder_;              ///< Subdivided by finish(), once point data is known.
};

}  // namespace vrf::mesh
