#pragma once
/// \file Face-neighbour table of a hex mesh: for each of the 6 faces of each cell (numbered as in
/// kHexFaces, hex_intersect.h: 0 = x-, 1 = x+, 2 = y-, 3 = y+, 4 = z-, 5 = z+ in parametric terms)
/// the cell on the other side and that cell's number for the same face, or "boundary". Two faces
/// match when they have the same four nodes. Built in O(N) passes (faces bucketed by their lowest
/// node, matched within buckets in parallel); deterministic.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "vrf/mesh/hex_mesh.h"

namespace vrf::accel {

/// Marks a face with no neighbour (on the mesh boundary).
inline constexpr mesh::CellId kNoCell = static_cast<mesh::CellId>(-1);

/// A face of a cell.
struct CellFace {
  mesh::CellId cell = 0;
  std::uint8_t face = 0;  ///< 0..5.
};

/// The face-neighbour table and the list of boundary faces.
class FaceTopology {
 public:
  /// Builds the table. Throws InputError ("mesh: cell C face F: ...") if a face is shared by more
  /// than two cells, which a conforming hex mesh never does.
  explicit FaceTopology(const mesh::HexMesh& mesh);

  /// The cell across face `face` of `cell`, or kNoCell on the boundary.
  mesh::CellId neighbour(mesh::CellId cell, unsigned face) const {
    return neighbourCell_[std::size_t{cell} * 6 + face];
  }
  /// The neighbour's number (0..5) for the shared face; meaningless on the boundary.
  std::uint8_t neighbourFace(mesh::CellId cell, unsigned face) const {
    return neighbourFace_[std::size_t{cell} * 6 + face];
  }
  /// Every boundary face, ordered by (cell, face).
  const std::vector<CellFace>& boundaryFaces() const { return boundary_; }
  /// Number of interior faces (each counted once).
  std::size_t interiorFaceCount() const { return interiorFaces_; }
  /// Bytes held by the table (neighbour cells and faces, boundary list).
  std::size_t memoryBytes() const;

 private:
  std::vector<mesh::CellId> neighbourCell_;  ///< 6 per cell.
  std::vector<std::uint8_t> neighbourFace_;  ///< 6 per cell.
  std::vector<CellFace> boundary_;
  std::size_t interiorFaces_ = 0;
};

}  // namespace vrf::accel
