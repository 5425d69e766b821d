#include "vrf/mesh/cell_statistics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "vrf/core/error.h"
#include "vrf/core/parallel.h"

namespace vrf::mesh {
namespace {

/// Cells per chunk; partial sums are kept per chunk and added in chunk order, so the result does
/// not depend on which thread measured which chunk.
constexpr std::size_t kChunk = 8192;

}  // namespace

Vec3f cellCentroid(const HexMesh& mesh, const Hex& cell) {
  Vec3d sum = Vec3d::Zero();
  for (const NodeId n : cell) sum += mesh.points[n].cast<double>();
  return (sum / 8.0).cast<float>();
}

Bounds3f cellBounds(const HexMesh& mesh, const Hex& cell) {
  Bounds3f b;
  for (const NodeId n : cell) b.extend(mesh.points[n]);
  return b;
}

CellStatistics measureCells(const HexMesh& mesh, std::span<const std::uint8_t> cellMask) {
  const std::size_t cells = mesh.cells.size();
  if (!cellMask.empty() && cellMask.size() != cells)
    throw InternalError("measureCells: mask of " + std::to_string(cellMask.size()) + " entries for " +
                        std::to_string(cells) + " cells");
  const std::size_t chunks = (cells + kChunk - 1) / kChunk;
  std::vector<CellStatistics> partial(chunks);
  parallelForChunks(cells, kChunk, [&](std::size_t begin, std::size_t end) {
    CellStatistics s;
    for (std::size_t c = begin; c < end; ++c) {
      if (!cellMask.empty() && cellMask[c] == 0) continue;
      const Hex& h = mesh.cells[c];
      // Each corner converted once; the shortest edge compared squared and rooted once (the
      // root is monotonic, so this is the same number as the shortest of the rooted lengths).
      std::array<Vec3d, 8> x;
      Bounds3f b;
      for (std::size_t k = 0; k < 8; ++k) {
        const Vec3f& p = mesh.points[h[k]];
        x[k] = p.cast<double>();
        b.extend(p);
      }
      double shortestSquared = std::numeric_limits<double>::infinity();
      for (const auto& edge : kHexEdges) {
        const double squared = (x[edge[1]] - x[edge[0]]).squaredNorm();
        if (squared > 0.0) shortestSquared = std::min(shortestSquared, squared);
      }
      if (std::isfinite(shortestSquared)) {
        s.shortestEdgeSum += std::sqrt(shortestSquared);
        ++s.measuredCells;
      }
      s.maxDiagonal = std::max(s.maxDiagonal, (b.upper - b.lower).cast<double>().norm());
      s.bounds.extend(b);
    }
    partial[begin / kChunk] = s;
  });
  CellStatistics total;
  for (const CellStatistics& s : partial) {
    total.shortestEdgeSum += s.shortestEdgeSum;
    total.measuredCells += s.measuredCells;
    total.maxDiagonal = std::max(total.maxDiagonal, s.maxDiagonal);
    total.bounds.extend(s.bounds);
  }
  return total;
}

}  // namespace vrf::mesh
