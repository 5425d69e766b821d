#pragma once
/// \file Face-neighbour table of a hex mesh: for each of the 6 faces of each cell (numbered as in
/// kHexFaces, hex_intersect.h: 0 = x-, 1 = x+, 2 = y-, 3 = y+, 4 = z-, 5 = z+ in parametric terms)
/// the cell on the other side and that cell's number for the same face, or "boundary". Two faces
/// match when they have the same four nodes.
///
/// Built by a parallel two-level counting sort of the faces by their lowest node (a coarse pass
/// into bins of consecutive nodes, per fixed chunk of cells; then, per bin, a fine pass by node
/// in a cache-sized scratch), the faces of one node sorted by their other three nodes and face
/// index, equal faces paired in one pass. Every step works on pieces whose boundaries depend on
/// the mesh alone, and what is matched depends only on the sorted keys, so the table is the same
/// for any thread count. Extra memory while building: one entry per cell and bin its faces'
/// lowest nodes fall in (about two per cell, 4 bytes each below 2^26 cells, else 8), a
/// chunk-by-bin histogram of at most 2^22 counts and a cache-sized scratch per thread.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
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

/// How the table is built (the result does not depend on it).
struct FaceTopologyOptions {
  /// Use 64-bit bin entries even where 32 bits would do (a mesh of 2^26 cells or more needs
  /// them; tests force them on small meshes).
  bool wideEntries = false;
};

/// The face-neighbour table and the list of boundary faces.
class FaceTopology {
 public:
  /// Builds the table. Throws InputError ("mesh: cell C face F: ...") if a face is shared by more
  /// than two cells, which a conforming hex mesh never does; C, F is the smallest face that is a
  /// third (in face-index order) on its four nodes.
  explicit FaceTopology(const mesh::HexMesh& mesh, const FaceTopologyOptions& options = {});

  /// The table of a mesh of `cells` cells from its two arrays as neighbourCells() and
  /// neighbourFaces() gave them (a prepared cache, io/prepared_cache.h): copied, checked (every
  /// neighbour a cell, every face 0..5, every pairing mutual; else InputError "<source>: face
  /// table: cell C face F: ..."), the boundary list rebuilt. The same table as building it.
  static FaceTopology fromStored(std::size_t cells, std::span<const mesh::CellId> neighbourCells,
                                 std::span<const std::uint8_t> neighbourFaces, const std::string& source);
  /// The same, taking the two arrays over instead of copying them (no second copy of the table
  /// in memory, no fresh pages to fault in); the same checks and errors.
  static FaceTopology fromStored(std::size_t cells, std::vector<mesh::CellId>&& neighbourCells,
                                 std::vector<std::uint8_t>&& neighbourFaces, const std::string& source);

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
  /// The whole table, 6 entries per cell in (cell, face) order: what a prepared cache stores.
  std::span<const mesh::CellId> neighbourCells() const { return {neighbourCell_, faceCount_}; }
  std::span<const std::uint8_t> neighbourFaces() const { return {neighbourFace_, faceCount_}; }

 private:
  FaceTopology() = default;
  /// Fills boundary_ from the neighbour table.
  void collectBoundaryFaces();
  /// fromStored's checks on the table now held, and the boundary list.
  void checkStored(const std::string& source);

  std::size_t faceCount_ = 0;
  // Arrays rather than vectors where the table is built: every entry is written once by the
  // parallel matching, so the serial zero-fill a vector would do first is skipped. A stored
  // table taken over stays in its vectors. The pointers name whichever holds the table (both
  // kinds of buffer keep their address when the object is moved).
  std::unique_ptr<mesh::CellId[]> builtCells_;
  std::unique_ptr<std::uint8_t[]> builtFaces_;
  std::vector<mesh::CellId> storedCells_;
  std::vector<std::uint8_t> storedFaces_;
  const mesh::CellId* neighbourCell_ = nullptr;  ///< 6 per cell.
  const std::uint8_t* neighbourFace_ = nullptr;  ///< 6 per cell.
  std::vector<CellFace> boundary_;
  std::size_t interiorFaces_ = 0;
};

}  // namespace vrf::accel
