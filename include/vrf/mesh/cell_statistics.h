#pragma once
/// \file Per-cell geometry the renderer's defaults and the domain decomposition need: centroids,
/// bounding boxes, and statistics whose partial sums over disjoint sets of cells combine into the
/// statistics of the whole mesh (so every rank of a distributed run can measure its own cells and
/// an allreduce gives the one-process value).

#include <cstdint>
#include <span>

#include "vrf/core/types.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/mesh/hex_topology.h"  // kHexEdges (the shortest edge of a cell)

namespace vrf::mesh {

/// Mean of the 8 corners (summed in double, rounded once): the same bits on every rank.
Vec3f cellCentroid(const HexMesh& mesh, const Hex& cell);

/// Axis-aligned bounds of the 8 corners.
Bounds3f cellBounds(const HexMesh& mesh, const Hex& cell);

/// Sums and maxima over a set of cells.
struct CellStatistics {
  double shortestEdgeSum = 0.0;  ///< Sum over cells of the shortest non-degenerate edge.
  std::uint64_t measuredCells = 0;  ///< Cells with at least one edge of positive length.
  double maxDiagonal = 0.0;         ///< Largest bounding-box diagonal of a cell.
  Bounds3f bounds;                  ///< Bounds of the cells' corners.

  /// Half the mean shortest edge: the default sample spacing (at least two samples across the
  /// thinnest dimension of a typical cell); 1 when nothing was measured.
  double defaultStep() const {
    return measuredCells > 0 ? 0.5 * shortestEdgeSum / static_cast<double>(measuredCells) : 1.0;
  }
};

/// Statistics of every cell, or of the cells c with cellMask[c] != 0. Deterministic: the same
/// sums for any thread count.
CellStatistics measureCells(const HexMesh& mesh, std::span<const std::uint8_t> cellMask = {});

}  // namespace vrf::mesh
