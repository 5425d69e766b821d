#pragma once
/// \file Face-neighbour table of a hex mesh: for each of the 6 faces of each cell (numbered as in
/// kHexFaces, hex_intersect.h: 0 = x-, 1 = x+, 2 = y-, 3 = y+, 4 = z-, 5 = z+ in parametric terms)
/// the cell on the other side and that cell's number for the same face, or "boundary". Two faces
/// match when they have the same four nodes.
///
/// One 32-bit word per face, 24 bytes per cell: the neighbour cell shifted left by 3 with its
/// face number in the low 3 bits, all ones on the boundary. So a process holds the table of at
/// most kMaxFaceTableCells = 2^29 cells (larger meshes are rendered as pieces, one per rank).
///
/// Built in parallel: a counting sort lists the cells by bins of consecutive nodes that hold
/// their faces' lowest nodes (per fixed chunk of cells), then per bin each face, in face-index
/// order, is looked up by its four nodes in a hash table of the bin (at most half full, sized to
/// the bin): the first on some nodes is boundary until a second pairs with it; a third is an
/// error. Every step works on pieces whose boundaries depend on the mesh alone, and what is
/// matched depends only on which faces share nodes, so the table is the same for any thread
/// count. Extra memory while building: one entry per cell and bin its faces' lowest nodes fall
/// in (about two per cell, 4 bytes each below 2^26 cells, else 8; given back run by run as the
/// matching consumes them), a chunk-by-bin histogram of at most 2^22 counts and per thread a
/// hash table of 40 to 80 bytes per face of its bin.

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

/// The most cells whose face table one process holds: a neighbour cell shifted left by 3 bits
/// (room for its face number) must fit 32 bits and stay below the boundary mark.
inline constexpr std::size_t kMaxFaceTableCells = std::size_t{1} << 29;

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
  /// One face's word: neighbour cell << 3 | its face number, or kBoundaryWord.
  using FaceWord = std::uint32_t;
  static constexpr FaceWord kBoundaryWord = ~FaceWord{0};

  /// Builds the table. Throws InputError ("mesh: cell C face F: ...") if a face is shared by more
  /// than two cells, which a conforming hex mesh never does; C, F is the smallest face that is a
  /// third (in face-index order) on its four nodes. A mesh of more than kMaxFaceTableCells cells
  /// is refused (InputError "mesh: N cells: ...") before anything is allocated.
  explicit FaceTopology(const mesh::HexMesh& mesh, const FaceTopologyOptions& options = {});

  /// Throws the InputError of a mesh too large for the table, naming `source`, if `cells` is
  /// more than kMaxFaceTableCells.
  static void requireCellsFit(std::size_t cells, const std::string& source);

  /// The table of a mesh of `cells` cells from its two arrays as neighbourCellArray() and
  /// neighbourFaceArray() give them (a prepared cache, io/prepared_cache.h; the face of a
  /// boundary entry is ignored): packed, checked (every neighbour a cell, every face 0..5, every
  /// pairing mutual; else InputError "<source>: face table: cell C face F: ..."), the boundary
  /// list rebuilt. The same table as building it.
  static FaceTopology fromStored(std::size_t cells, std::span<const mesh::CellId> neighbourCells,
                                 std::span<const std::uint8_t> neighbourFaces, const std::string& source);
  /// The same, packing the table into the neighbour cells' own buffer, which it keeps, and
  /// freeing the faces' (no second copy of the table in memory, no fresh pages to fault in);
  /// the same checks and errors.
  static FaceTopology fromStored(std::size_t cells, std::vector<mesh::CellId>&& neighbourCells,
                                 std::vector<std::uint8_t>&& neighbourFaces, const std::string& source);

  /// The face across face `face` of `cell`: the neighbour and its number for the shared face,
  /// or {kNoCell, 7} on the boundary. One load: what the walk asks at every step.
  CellFace across(mesh::CellId cell, unsigned face) const {
    const FaceWord word = word_[std::size_t{cell} * 6 + face];
    return {word == kBoundaryWord ? kNoCell : word >> 3, static_cast<std::uint8_t>(word & 7u)};
  }
  /// The cell across face `face` of `cell`, or kNoCell on the boundary.
  mesh::CellId neighbour(mesh::CellId cell, unsigned face) const { return across(cell, face).cell; }
  /// The neighbour's number (0..5) for the shared face; meaningless on the boundary.
  std::uint8_t neighbourFace(mesh::CellId cell, unsigned face) const { return across(cell, face).face; }
  /// Every boundary face, ordered by (cell, face).
  const std::vector<CellFace>& boundaryFaces() const { return boundary_; }
  /// Number of interior faces (each counted once).
  std::size_t interiorFaceCount() const { return interiorFaces_; }
  /// Number of cells the table is for.
  std::size_t cellCount() const { return faceCount_ / 6; }
  /// Bytes held by the table (face words, boundary list).
  std::size_t memoryBytes() const;
  /// The face words, 6 per cell in (cell, face) order.
  std::span<const FaceWord> faceWords() const { return {word_, faceCount_}; }
  /// The table as the two arrays a prepared cache stores (format 2, docs/vrfcache.md): the
  /// neighbour cell of every face (kNoCell on the boundary) and its face number (0 there).
  std::vector<mesh::CellId> neighbourCellArray() const;
  std::vector<std::uint8_t> neighbourFaceArray() const;

 private:
  FaceTopology() = default;
  /// Fills boundary_ from the table.
  void collectBoundaryFaces();
  /// fromStored's mutual check on the packed table now held (`firstBad`: the first entry the
  /// packing found out of range, or all ones), its error, and the boundary list.
  void checkStored(std::uint64_t firstBad, const std::string& source);

  std::size_t faceCount_ = 0;
  // An array rather than a vector where the table is built: every entry is written once by the
  // parallel matching, so the serial zero-fill a vector would do first is skipped. A stored
  // table taken over stays in its vector. word_ names whichever holds the table (both kinds of
  // buffer keep their address when the object is moved).
  std::unique_ptr<FaceWord[]> built_;
  std::vector<FaceWord> stored_;
  const FaceWord* word_ = nullptr;  ///< 6 per cell.
  std::vector<CellFace> boundary_;
  std::size_t interiorFaces_ = 0;
};

}  // namespace vrf::accel
