// The AVX2 exit kernel (exit_kernel.h): compiled with -mavx2 -mfma (src/CMakeLists.txt) and only
// called where the CPU has both (CellExitTest). It includes no header with inline floating-point
// code, so no AVX2 copy of a shared inline function can reach the rest of the program. FMA is
// never used: every sign is decided on the products and differences cellSignsPortable rounds
// (the module builds with -ffp-contract=off, and the intrinsics below are separate mul and sub).
#include "vrf/accel/exit_kernel.h"

#if defined(VRF_EXIT_KERNEL_AVX2)
#include <immintrin.h>

namespace vrf::accel::exit_kernel {
namespace {

/// Slot endpoints as permutation indices, 8 slots per vector.
struct SlotLanes {
  alignas(32) std::int32_t lower[3][8];
  alignas(32) std::int32_t higher[3][8];
  alignas(32) std::int32_t triangleSlots[3][8];
  alignas(32) std::int32_t triangleNegative[3][8];
};

constexpr SlotLanes kLanes = [] {
  SlotLanes lanes{};
  for (int s = 0; s < kSlotCount; ++s) {
    lanes.lower[s / 8][s % 8] = kSlotNodes[s][0];
    lanes.higher[s / 8][s % 8] = kSlotNodes[s][1];
    lanes.triangleSlots[s / 8][s % 8] = static_cast<std::int32_t>(kCandidates[s].slots);
    lanes.triangleNegative[s / 8][s % 8] = static_cast<std::int32_t>(kCandidates[s].negative);
  }
  return lanes;
}();

__m256i load(const std::int32_t* lanes) { return _mm256_load_si256(reinterpret_cast<const __m256i*>(lanes)); }

/// The maximum of the 8 lanes, in every lane.
__m256 horizontalMax(__m256 v) {
  v = _mm256_max_ps(v, _mm256_permute2f128_ps(v, v, 1));
  v = _mm256_max_ps(v, _mm256_shuffle_ps(v, v, _MM_SHUFFLE(1, 0, 3, 2)));
  return _mm256_max_ps(v, _mm256_shuffle_ps(v, v, _MM_SHUFFLE(2, 3, 0, 1)));
}

}  // namespace

CellSigns cellSignsAvx2(const float* points, const std::uint32_t* nodes, const RayFrame& ray, float x0, float y0,
                        unsigned diagonals) {
  const __m256i ids = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(nodes));
  const __m256i offsets = _mm256_add_epi32(ids, _mm256_add_epi32(ids, ids));  // 3 floats per node
  const __m256 px = _mm256_i32gather_ps(points + ray.kx, offsets, 4);
  const __m256 py = _mm256_i32gather_ps(points + ray.ky, offsets, 4);
  const __m256 pz = _mm256_i32gather_ps(points + ray.kz, offsets, 4);
  const __m256i lane0 = _mm256_setzero_si256();
  const __m256 dx = _mm256_sub_ps(px, _mm256_permutevar8x32_ps(px, lane0));
  const __m256 dy = _mm256_sub_ps(py, _mm256_permutevar8x32_ps(py, lane0));
  const __m256 dz = _mm256_sub_ps(pz, _mm256_permutevar8x32_ps(pz, lane0));
  // x0 + (dx - sx dz), as cellSignsPortable.
  const __m256 x = _mm256_add_ps(_mm256_set1_ps(x0), _mm256_sub_ps(dx, _mm256_mul_ps(_mm256_set1_ps(ray.sx), dz)));
  const __m256 y = _mm256_add_ps(_mm256_set1_ps(y0), _mm256_sub_ps(dy, _mm256_mul_ps(_mm256_set1_ps(ray.sy), dz)));
  const __m256 absMask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
  const __m256 m = horizontalMax(_mm256_max_ps(_mm256_and_ps(x, absMask), _mm256_and_ps(y, absMask)));
  const __m256 d = horizontalMax(_mm256_max_ps(
      _mm256_and_ps(dx, absMask), _mm256_max_ps(_mm256_and_ps(dy, absMask), _mm256_and_ps(dz, absMask))));
  // cellBound of cell_exit_test.cpp, operation for operation.
  const float kU = 0x1p-24f;
  const __m256 eps = _mm256_add_ps(
      _mm256_add_ps(_mm256_mul_ps(_mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(2.0f), m), _mm256_mul_ps(_mm256_set1_ps(6.0f), d)),
                                  _mm256_set1_ps(1.001f * kU)),
                    _mm256_set1_ps(ray.doubleError)),
      _mm256_set1_ps(0x1p-120f));
  const __m256 sum = _mm256_add_ps(
      _mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(_mm256_set1_ps(4.01f * kU), m), m),
                    _mm256_mul_ps(_mm256_mul_ps(_mm256_set1_ps(4.0f), eps), m)),
      _mm256_mul_ps(_mm256_mul_ps(_mm256_set1_ps(6.0f), eps), eps));
  const __m256 bound = _mm256_add_ps(_mm256_mul_ps(sum, _mm256_set1_ps(1.01f)), _mm256_set1_ps(0x1p-118f));

  std::uint32_t negative = 0, certain = 0;
  for (int group = 0; group < 3; ++group) {
    const __m256i lower = load(kLanes.lower[group]);
    const __m256i higher = load(kLanes.higher[group]);
    const __m256 e = _mm256_sub_ps(
        _mm256_mul_ps(_mm256_permutevar8x32_ps(x, higher), _mm256_permutevar8x32_ps(y, lower)),
        _mm256_mul_ps(_mm256_permutevar8x32_ps(y, higher), _mm256_permutevar8x32_ps(x, lower)));
    negative |= static_cast<std::uint32_t>(_mm256_movemask_ps(e)) << (8 * group);
    certain |= static_cast<std::uint32_t>(_mm256_movemask_ps(_mm256_cmp_ps(_mm256_and_ps(e, absMask), bound, _CMP_GT_OQ)))
               << (8 * group);
  }
  CellSigns out;
  out.negative = negative;
  out.uncertain = ~certain & kUsedSlots[diagonals & 63u];
  if (out.uncertain == 0) {
    // exitCandidates, 8 candidates per vector.
    const __m256i signs = _mm256_set1_epi32(static_cast<std::int32_t>(negative));
    std::uint32_t exits = 0;
    for (int group = 0; group < 3; ++group) {
      const __m256i match = _mm256_cmpeq_epi32(_mm256_and_si256(signs, load(kLanes.triangleSlots[group])),
                                               load(kLanes.triangleNegative[group]));
      exits |= static_cast<std::uint32_t>(_mm256_movemask_ps(_mm256_castsi256_ps(match))) << (8 * group);
    }
    out.exits = exits & kActiveTriangles[diagonals & 63u];
  }
  return out;
}

}  // namespace vrf::accel::exit_kernel
#endif
