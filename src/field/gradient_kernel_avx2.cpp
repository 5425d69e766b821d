// Built with -mavx2 -ffp-contract=off (src/CMakeLists.txt), without FMA: every product and sum
// is rounded on its own, as in gradient.cpp's portable code. Includes only gradient_kernel.h
// and the intrinsics (no header with inline floating-point code: see gradient_kernel.h).
#include "gradient_kernel.h"

#if defined(VRF_GRADIENT_KERNEL_AVX2)
#include <immintrin.h>

namespace vrf::field::gradient_kernel {
namespace {

/// x, y, z of node `node` of a 3-floats-per-node array as doubles, lane 3 zero. The masked load
/// reads no byte past the node's 12, so the last node of the array is safe.
inline __m256d loadNode(const float* values, std::size_t node) {
  return _mm256_cvtps_pd(_mm_maskload_ps(values + 3 * node, _mm_setr_epi32(-1, -1, -1, 0)));
}

/// (y, z, x, w) and (z, x, y, w).
inline __m256d yzx(__m256d v) { return _mm256_permute4x64_pd(v, _MM_SHUFFLE(3, 0, 2, 1)); }
inline __m256d zxy(__m256d v) { return _mm256_permute4x64_pd(v, _MM_SHUFFLE(3, 1, 0, 2)); }

/// a x b: lane i = a[i+1] b[i+2] - a[i+2] b[i+1], the portable code's rows of adj(dx)
/// (c[0] = e1 x e2, c[1] = e2 x e0, c[2] = e0 x e1), operand for operand.
inline __m256d cross(__m256d a, __m256d b) {
  return _mm256_sub_pd(_mm256_mul_pd(yzx(a), zxy(b)), _mm256_mul_pd(zxy(a), yzx(b)));
}

/// Lane r of v in every lane.
template <int R>
inline __m256d broadcast(__m256d v) {
  return _mm256_permute4x64_pd(v, R * 0x55);
}

/// Row r of the corner's det * J before its parity: d0[r] c0 + d1[r] c1 + d2[r] c2, summed left
/// to right as the portable code does.
template <int R>
inline __m256d row(const __m256d d[3], const __m256d c[3]) {
  return _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(broadcast<R>(d[0]), c[0]), _mm256_mul_pd(broadcast<R>(d[1]), c[1])),
                       _mm256_mul_pd(broadcast<R>(d[2]), c[2]));
}

/// One lane of the portable code: the rows of the sum of det * J and the sum of det.
struct Accumulator {
  __m256d sum[3] = {_mm256_setzero_pd(), _mm256_setzero_pd(), _mm256_setzero_pd()};
  double weight = 0.0;
};

/// Adds corner `corner` (cell * 8 + k) of the node at xn with velocity un, if valid (det > 0).
template <typename CornerId>
inline void addCorner(const GradientInputs& in, const std::array<std::array<int, 3>, 8>& neighbour,
                      const std::array<double, 8>& parity, CornerId corner, __m256d xn, __m256d un, Accumulator& to) {
  const std::uint32_t* hex = in.cellNodes + 8 * static_cast<std::size_t>(corner >> 3);
  const auto k = static_cast<std::size_t>(corner & 7);
  __m256d e[3];
  __m256d d[3];
  for (std::size_t a = 0; a < 3; ++a) {
    const std::uint32_t other = hex[neighbour[k][a]];
    e[a] = _mm256_sub_pd(loadNode(in.points, other), xn);
    d[a] = _mm256_sub_pd(loadNode(in.velocity, other), un);
  }
  const __m256d c[3] = {cross(e[1], e[2]), cross(e[2], e[0]), cross(e[0], e[1])};
  // e0 . c0 as (x + y) + z.
  const __m256d products = _mm256_mul_pd(e[0], c[0]);
  const __m128d low = _mm256_castpd256_pd128(products);
  const __m128d dot = _mm_add_sd(_mm_add_sd(low, _mm_unpackhi_pd(low, low)), _mm256_extractf128_pd(products, 1));
  const double det = parity[k] * _mm_cvtsd_f64(dot);
  // An invalid corner (det <= 0 or NaN) adds nothing: the portable code adds +0.0, which
  // leaves every sum as it is (a sum that starts at +0.0 is never -0.0).
  if (!(det > 0.0)) return;
  const __m256d sign = _mm256_set1_pd(parity[k]);
  to.sum[0] = _mm256_add_pd(to.sum[0], _mm256_mul_pd(sign, row<0>(d, c)));
  to.sum[1] = _mm256_add_pd(to.sum[1], _mm256_mul_pd(sign, row<1>(d, c)));
  to.sum[2] = _mm256_add_pd(to.sum[2], _mm256_mul_pd(sign, row<2>(d, c)));
  to.weight += det;
}

template <typename CornerId>
std::uint64_t nodeGradients(const GradientInputs& in, const CornerId* ends, const CornerId* corners,
                            std::size_t slabFirst, std::size_t begin, std::size_t end, float* gradient) {
  const std::array<std::array<int, 3>, 8>& neighbour = *in.edgeNeighbour;
  const std::array<double, 8>& parity = *in.cornerParity;
  const __m128i rowMask = _mm_setr_epi32(-1, -1, -1, 0);
  std::uint64_t without = 0;
  for (std::size_t n = begin; n < end; ++n) {
    const std::size_t local = n - slabFirst;
    const CornerId first = local == 0 ? 0 : ends[local - 1];
    const CornerId last = ends[local];
    const __m256d xn = loadNode(in.points, n);
    const __m256d un = loadNode(in.velocity, n);
    // The node's corners 0, 2, 4, ... go to `even`, corners 1, 3, 5, ... to `odd` (the portable
    // lanes), two at a time so that both accumulators stay in registers.
    Accumulator even;
    Accumulator odd;
    for (CornerId i = first; i < last; i += 2) {
      addCorner(in, neighbour, parity, corners[i], xn, un, even);
      if (i + 1 < last) addCorner(in, neighbour, parity, corners[i + 1], xn, un, odd);
    }
    const double total = even.weight + odd.weight;
    if (!(total > 0.0)) {
      ++without;
      continue;
    }
    const __m256d divisor = _mm256_set1_pd(total);
    float* out = gradient + 9 * n;
    for (std::size_t r = 0; r < 3; ++r)
      _mm_maskstore_ps(out + 3 * r, rowMask,
                       _mm256_cvtpd_ps(_mm256_div_pd(_mm256_add_pd(even.sum[r], odd.sum[r]), divisor)));
  }
  return without;
}

}  // namespace

std::uint64_t nodeGradientsAvx2(const GradientInputs& inputs, const std::uint32_t* ends, const std::uint32_t* corners,
                                std::size_t slabFirst, std::size_t begin, std::size_t end, float* gradient) {
  return nodeGradients(inputs, ends, corners, slabFirst, begin, end, gradient);
}

std::uint64_t nodeGradientsAvx2(const GradientInputs& inputs, const std::uint64_t* ends, const std::uint64_t* corners,
                                std::size_t slabFirst, std::size_t begin, std::size_t end, float* gradient) {
  return nodeGradients(inputs, ends, corners, slabFirst, begin, end, gradient);
}

}  // namespace vrf::field::gradient_kernel

#endif
