#pragma once
/// \file Higher-order hexahedra (VTK_QUADRATIC_HEXAHEDRON, VTK_TRIQUADRATIC_HEXAHEDRON,
/// VTK_LAGRANGE_HEXAHEDRON, as FEA and spectral-element codes write them) replaced on load by
/// linear hexahedra through their nodes, so that the rest of vrf sees a plain HexMesh.
///
/// A cell of orders (p, q, r) has a lattice of (p+1)(q+1)(r+1) nodes; node (i, j, k) of the
/// lattice sits at parametric (i/p, j/q, k/r). The cell becomes the p·q·r linear hexahedra
/// between neighbouring lattice nodes (i fastest, then j, then k). VTK_TRIQUADRATIC_HEXAHEDRON
/// is the lattice of order 2 (8 children), VTK_LAGRANGE_HEXAHEDRON of order p has p³ children.
/// VTK_QUADRATIC_HEXAHEDRON (20 nodes, serendipity) lacks the six face centres and the body
/// centre of its order-2 lattice: they are created from the serendipity interpolation of the
/// cell at those points (docs/model.md, "Higher-order hexahedra"), for the coordinates and for
/// every point array alike:
///   face centre = ½ Σ(the face's 4 mid-edge nodes) − ¼ Σ(its 4 corners)
///   body centre = ¼ Σ(the 12 mid-edge nodes)       − ¼ Σ(the 8 corners)
/// A face centre is created once per face (found by the face's four corner ids), so two cells
/// sharing a face share its centre node and the face walk finds them neighbours.
///
/// The error this implies: the children interpolate geometry and fields trilinearly between
/// the nodes, so the cell's curved faces become piecewise flat and its polynomial field
/// piecewise trilinear; both are exact at the nodes, and the deviation between them is
/// O(h²·curvature) for a lattice spacing h (a quadratic cell's midpoint bulge δ shows up as at
/// most δ/4 between a node and its neighbour).
///
/// Node order within a cell is VTK's, that of vtkHigherOrderHexahedron::PointIndexFromIJK in
/// VTK 9 (corners; edges; faces; interior): see lagrangeHexPointIndex. Types 25 and 29 follow
/// the same order (their first 20 and 27 nodes are those of the order-2 Lagrange hexahedron).

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "vrf/mesh/hex_mesh.h"

namespace vrf::mesh {

/// Whether `vtkType` is a higher-order hexahedron this module subdivides (25, 29 or 72).
bool isHigherOrderHex(int vtkType);

/// The index, in VTK's node order, of lattice node (i, j, k) of a Lagrange hexahedron of orders
/// `order` (each >= 1; 0 <= i <= order[0], ...).
std::size_t lagrangeHexPointIndex(int i, int j, int k, const std::array<int, 3>& order);

/// One higher-order cell as a reader met it: its nodes are nodes[firstNode, firstNode + nodeCount).
struct HigherOrderCell {
  std::uint64_t fileIndex = 0;        ///< Cell number in the file (messages; cell-array tuple).
  int vtkType = 0;                    ///< 25, 29 or 72.
  std::uint64_t linearCellsBefore = 0;  ///< Linear cells of the file that came before it.
  std::size_t firstNode = 0;
  std::size_t nodeCount = 0;
};

/// The higher-order cells of a file, in file order.
struct HigherOrderCells {
  std::vector<HigherOrderCell> cells;
  std::vector<NodeId> nodes;
  /// The cell array that holds each VTK_LAGRANGE_HEXAHEDRON's orders (3 components, VTK's
  /// "HigherOrderDegrees"); without it a Lagrange cell's order comes from its node count,
  /// (p+1)³ nodes for order p. The array is used up: the subdivided mesh does not carry it.
  std::string degreesArray = "HigherOrderDegrees";

  bool empty() const { return cells.empty(); }
};

/// Subdivides `cells` into `mesh`. On entry mesh.cells holds the file's linear cells in file
/// order and every cell array one tuple per file cell (`fileCells` of them); on return every
/// cell is linear, in file order with each higher-order cell replaced by its children, and each
/// child carries its parent's cell values. New nodes (quadratic face and body centres) are
/// appended to mesh.points with their interpolated point values; when the mesh has
/// GlobalNodeIds they get negative ids hashed from their face's (or cell's) corner ids, the same
/// in every piece of a .pvtu. Counts go to mesh.subdivided. Throws InputError
/// ("<source>: cell N: ...") for an impossible order or node count, or when the result passes
/// the 32-bit limits.
void subdivideHigherOrderHexes(HexMesh& mesh, const HigherOrderCells& cells, std::uint64_t fileCells,
                               const std::string& source);

}  // namespace vrf::mesh
