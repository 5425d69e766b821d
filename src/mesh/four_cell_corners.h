#pragma once
/// \file Internal to the mesh module: the corners of four consecutive cells, one cell per vector
/// lane, for the AVX2 forms of the corner Jacobian (mesh_validation.cpp) and the cell statistics
/// (cell_statistics.cpp). Included only by code compiled for AVX2 (target attribute) and called
/// only where the CPU has it.
///
/// Each corner's point is read as 4 floats (x, y, z and the next point's x) and the four cells'
/// points transposed into x, y and z vectors: on this AMD EPYC VM AVX2 gathers of the same
/// values took longer than the scalar code they replaced, though they need fewer instructions.

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

#include <cstddef>

#include "vrf/mesh/hex_mesh.h"

namespace vrf::mesh::detail {

/// xf[k][r]: coordinate r of corner k of cells first .. first + 3 (lane l = cell first + l), from
/// `points` (3 floats per node, `nodeCount` nodes) and `cellNodes` (8 ids per cell). Returns false,
/// with xf unset, when one of the corners is the last node, whose 4-float read would pass the
/// end of the points: the caller then measures those cells one by one.
__attribute__((target("avx2"), always_inline)) inline bool fourCellCorners(const float* points, std::size_t nodeCount,
                                                                           const NodeId* cellNodes, std::size_t first,
                                                                           __m128 (&xf)[8][3]) {
  const NodeId* nodes = cellNodes + first * 8;
  const __m256i last = _mm256_set1_epi32(static_cast<int>(static_cast<NodeId>(nodeCount - 1)));
  __m256i hits = _mm256_setzero_si256();
  for (std::size_t l = 0; l < 4; ++l)
    hits = _mm256_or_si256(hits, _mm256_cmpeq_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(nodes + 8 * l)), last));
  if (!_mm256_testz_si256(hits, hits)) return false;
#pragma GCC unroll 8
  for (std::size_t k = 0; k < 8; ++k) {
    __m128 p0 = _mm_loadu_ps(points + 3 * static_cast<std::size_t>(nodes[k]));
    __m128 p1 = _mm_loadu_ps(points + 3 * static_cast<std::size_t>(nodes[8 + k]));
    __m128 p2 = _mm_loadu_ps(points + 3 * static_cast<std::size_t>(nodes[16 + k]));
    __m128 p3 = _mm_loadu_ps(points + 3 * static_cast<std::size_t>(nodes[24 + k]));
    _MM_TRANSPOSE4_PS(p0, p1, p2, p3);
    xf[k][0] = p0;
    xf[k][1] = p1;
    xf[k][2] = p2;
  }
  return true;
}

}  // namespace vrf::mesh::detail
#endif
