#include "vrf/mesh/cell_statistics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "four_cell_corners.h"

#include "vrf/core/error.h"
#include "vrf/core/parallel.h"

namespace vrf::mesh {
namespace {

/// Cells per chunk; partial sums are kept per chunk and added in chunk order, so the result does
/// not depend on which thread measured which chunk.
constexpr std::size_t kChunk = 8192;

/// One cell's measures: the bounds of its corners, its shortest positive squared edge (+inf when
/// none) and that edge's length, and the diagonal of its bounds.
struct CellMeasures {
  Bounds3f bounds;
  double shortestSquared = std::numeric_limits<double>::infinity();
  double shortest = std::numeric_limits<double>::infinity();
  double diagonal = 0.0;
};

/// Adds one cell's measures to the running statistics, as the cells come, in cell order.
void accumulate(CellStatistics& s, const CellMeasures& m) {
  if (std::isfinite(m.shortestSquared)) {
    s.shortestEdgeSum += m.shortest;
    ++s.measuredCells;
  }
  s.maxDiagonal = std::max(s.maxDiagonal, m.diagonal);
  s.bounds.extend(m.bounds);
}

CellMeasures measureCell(const HexMesh& mesh, const Hex& h) {
  // Each corner converted once; the shortest edge compared squared and rooted once (the root is
  // monotonic, so this is the same number as the shortest of the rooted lengths).
  CellMeasures m;
  std::array<Vec3d, 8> x;
  for (std::size_t k = 0; k < 8; ++k) {
    const Vec3f& p = mesh.points[h[k]];
    x[k] = p.cast<double>();
    m.bounds.extend(p);
  }
  for (const auto& edge : kHexEdges) {
    const double squared = (x[edge[1]] - x[edge[0]]).squaredNorm();
    if (squared > 0.0) m.shortestSquared = std::min(m.shortestSquared, squared);
  }
  m.shortest = std::sqrt(m.shortestSquared);
  m.diagonal = (m.bounds.upper - m.bounds.lower).cast<double>().norm();
  return m;
}

#if defined(__x86_64__) && defined(__GNUC__)
#define VRF_CELL_MEASURES_AVX2 1

/// measureCell of cells [first, first + 4), one per vector lane (about a third of the scalar
/// instructions); false, writing nothing, where fourCellCorners cannot read the corners. Each lane does the scalar operations in their order, without FMA (the target
/// has none): float bounds by Eigen's cwiseMin / cwiseMax (std::min / std::max: `b < a ? b : a`,
/// `a < b ? b : a`), squared norms as (x^2 + y^2) + z^2, the float difference of the bounds
/// converted to double for the diagonal; so every measure has the scalar form's bits. Only this
/// function is compiled for AVX2; it is called where the CPU has it.
__attribute__((target("avx2"))) bool measureFourCellsAvx2(const float* points, std::size_t nodeCount,
                                                           const NodeId* cellNodes, std::size_t first, CellMeasures* out) {
  __m128 xf[8][3];
  if (!detail::fourCellCorners(points, nodeCount, cellNodes, first, xf)) return false;
  __m256d x[8][3];
  __m128 lower[3];
  __m128 upper[3];
  // Bounds3f starts at (+inf, -inf), and extends by cwiseMin / cwiseMax corner by corner.
  const __m128 inf = _mm_set1_ps(std::numeric_limits<float>::infinity());
  const __m128 minusInf = _mm_set1_ps(-std::numeric_limits<float>::infinity());
  for (std::size_t r = 0; r < 3; ++r) {
    lower[r] = inf;
    upper[r] = minusInf;
  }
#pragma GCC unroll 8
  for (std::size_t k = 0; k < 8; ++k)
#pragma GCC unroll 3
    for (std::size_t r = 0; r < 3; ++r) {
      const __m128 p = xf[k][r];
      x[k][r] = _mm256_cvtps_pd(p);
      lower[r] = p < lower[r] ? p : lower[r];
      upper[r] = upper[r] < p ? p : upper[r];
    }
  const __m256d zero = _mm256_setzero_pd();
  __m256d shortest = _mm256_set1_pd(std::numeric_limits<double>::infinity());
#pragma GCC unroll 12
  for (const auto& edge : kHexEdges) {
    const __m256d dx = x[edge[1]][0] - x[edge[0]][0];
    const __m256d dy = x[edge[1]][1] - x[edge[0]][1];
    const __m256d dz = x[edge[1]][2] - x[edge[0]][2];
    const __m256d squared = dx * dx + dy * dy + dz * dz;
    shortest = ((squared > zero) & (squared < shortest)) ? squared : shortest;
  }
  const __m256d root = _mm256_sqrt_pd(shortest);
  const __m256d ex = _mm256_cvtps_pd(upper[0] - lower[0]);
  const __m256d ey = _mm256_cvtps_pd(upper[1] - lower[1]);
  const __m256d ez = _mm256_cvtps_pd(upper[2] - lower[2]);
  const __m256d diagonal = _mm256_sqrt_pd(ex * ex + ey * ey + ez * ez);
  alignas(32) double shortestLanes[4], rootLanes[4], diagonalLanes[4];
  alignas(16) float lowerLanes[3][4], upperLanes[3][4];
  _mm256_store_pd(shortestLanes, shortest);
  _mm256_store_pd(rootLanes, root);
  _mm256_store_pd(diagonalLanes, diagonal);
  for (std::size_t r = 0; r < 3; ++r) {
    _mm_store_ps(lowerLanes[r], lower[r]);
    _mm_store_ps(upperLanes[r], upper[r]);
  }
  for (std::size_t lane = 0; lane < 4; ++lane) {
    CellMeasures& m = out[lane];
    m.shortestSquared = shortestLanes[lane];
    m.shortest = rootLanes[lane];
    m.diagonal = diagonalLanes[lane];
    m.bounds.lower = Vec3f(lowerLanes[0][lane], lowerLanes[1][lane], lowerLanes[2][lane]);
    m.bounds.upper = Vec3f(upperLanes[0][lane], upperLanes[1][lane], upperLanes[2][lane]);
  }
  return true;
}

bool cellMeasuresAvx2Available() {
  static const bool available = __builtin_cpu_supports("avx2");
  return available;
}
#endif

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
  static_assert(sizeof(Vec3f) == 3 * sizeof(float) && sizeof(Hex) == 8 * sizeof(NodeId),
                "the AVX2 form reads points as 3 floats and cells as 8 node ids");
  parallelForChunks(cells, kChunk, [&](std::size_t begin, std::size_t end) {
    CellStatistics s;
    std::size_t c = begin;
#if defined(VRF_CELL_MEASURES_AVX2)
    if (cellMeasuresAvx2Available()) {
      const auto* points = reinterpret_cast<const float*>(mesh.points.data());
      const auto* cellNodes = reinterpret_cast<const NodeId*>(mesh.cells.data());
      std::array<CellMeasures, 4> four;
      for (; c + 4 <= end; c += 4) {
        const bool measured = measureFourCellsAvx2(points, mesh.points.size(), cellNodes, c, four.data());
        for (std::size_t lane = 0; lane < 4; ++lane)
          if (cellMask.empty() || cellMask[c + lane] != 0)
            accumulate(s, measured ? four[lane] : measureCell(mesh, mesh.cells[c + lane]));
      }
    }
#endif
    for (; c < end; ++c)
      if (cellMask.empty() || cellMask[c] != 0) accumulate(s, measureCell(mesh, mesh.cells[c]));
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
