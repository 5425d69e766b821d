#pragma once
/// \file Spatial order of a mesh: cells sorted along a Morton (Z-order) curve through their
/// centroids, nodes renumbered in the order the sorted cells first use them.
///
/// Generators and most solvers write cells in lexicographic i-j-k order, so a cell's neighbours
/// in j and k lie a row or a plane away in memory and the face walk's cell -> nodes -> neighbour
/// chain misses the cache at almost every step. Along a space-filling curve, cells close in space
/// are (mostly) close in memory, and so are their nodes.
///
/// The order depends on the mesh alone (keys from the coordinates, ties broken by the input's
/// cell number), never on the thread count. It keeps the maps back to the input's numbering, so
/// that anything that names a cell or node can use the numbers of the file.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "vrf/mesh/hex_mesh.h"

namespace vrf::mesh {

/// A renumbering of a mesh's cells and nodes. Both maps go from the reordered numbering to the
/// input's: cell c of the reordered mesh is cell inputCell[c] of the input, node n is input node
/// inputNode[n]. Each is a bijection onto [0, count).
struct SpatialOrder {
  std::vector<CellId> inputCell;
  std::vector<NodeId> inputNode;

  std::size_t memoryBytes() const {
    return inputCell.capacity() * sizeof(CellId) + inputNode.capacity() * sizeof(NodeId);
  }
};

/// Bits per axis of the Morton key: 3 x 21 = 63 bits.
inline constexpr int kMortonBitsPerAxis = 21;

/// The Morton code of integer coordinates below 2^21: bit b of x goes to bit 3b, of y to 3b + 1,
/// of z to 3b + 2.
std::uint64_t mortonCode(std::uint32_t x, std::uint32_t y, std::uint32_t z);

/// The spatial order of `mesh`: cells by the Morton code of their centroid, quantised to 2^21
/// steps per axis over the mesh bounds (one step length on all axes, so that the curve's cells
/// are cubes), ties by input number; then nodes in order of first use by the sorted cells (within
/// a cell in corner order), nodes no cell uses last, in input order. Parallel, deterministic.
SpatialOrder computeSpatialOrder(const HexMesh& mesh);

/// Renumbers `mesh` by `order` (computed for a mesh of the same counts): cells with their nodes
/// renumbered (each keeps its corner order), points, every point and cell array and the global
/// node ids. Parallel; the extra peak is one array's worth at a time (the cells plus a node map).
void applySpatialOrder(HexMesh& mesh, const SpatialOrder& order);

/// The inverse of applySpatialOrder: `mesh` back in the input's numbering, bitwise.
void restoreInputOrder(HexMesh& mesh, const SpatialOrder& order);

/// Point arrays (pointData) or cell arrays (cellData) in the input's numbering, such as a later
/// timestep's over the same geometry, into `order`'s numbering.
void applyNodeOrder(FieldSet& pointData, const SpatialOrder& order);
void applyCellOrder(FieldSet& cellData, const SpatialOrder& order);

/// The order that applies `first` and then `second` (an order of the mesh `first` produced).
SpatialOrder composeOrders(const SpatialOrder& first, const SpatialOrder& second);

/// `message` with every "cell N" naming a reordered cell replaced by the input's number of it,
/// for errors raised by code that works on the reordered mesh (a non-conforming face found while
/// matching faces names the cell the user can look up in the file).
std::string withInputCellNumbers(std::string_view message, const SpatialOrder& order);

}  // namespace vrf::mesh
