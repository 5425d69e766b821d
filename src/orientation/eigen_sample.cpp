#include "vrf/orientation/eigen_sample.h"

#include <cstdlib>
#include <cstring>

#include "eigen_sample_core.h"

namespace vrf::orientation {

namespace detail {

OrientationState eigenSampleStatePortable(std::span<const float, 9> j, const EigenParams& params) {
  const double entries[9] = {j[0], j[1], j[2], j[3], j[4], j[5], j[6], j[7], j[8]};
  return stateFromEntries(entries, params);
}

bool eigenSampleAvx2Available() {
#if defined(VRF_EIGEN_SAMPLE_AVX2)
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

}  // namespace detail

namespace {

using Kernel = OrientationState (*)(std::span<const float, 9>, const EigenParams&);

/// Chosen once: the AVX2 build where the CPU runs it (the same arithmetic with fused multiply-adds
/// and three-operand instructions, about a fifth fewer instructions per sample), unless
/// VRF_EIGEN_KERNEL=portable asks for the baseline build (as VRF_EXIT_KERNEL does for the walk).
Kernel chooseKernel() {
#if defined(VRF_EIGEN_SAMPLE_AVX2)
  const char* forced = std::getenv("VRF_EIGEN_KERNEL");
  const bool portable = forced != nullptr && std::strcmp(forced, "portable") == 0;
  if (!portable && detail::eigenSampleAvx2Available()) return detail::eigenSampleStateAvx2;
#endif
  return detail::eigenSampleStatePortable;
}

const Kernel kKernel = chooseKernel();

}  // namespace

OrientationState eigenSampleState(const Mat3d& j, const EigenParams& params) {
  const double entries[9] = {j(0, 0), j(0, 1), j(0, 2), j(1, 0), j(1, 1), j(1, 2), j(2, 0), j(2, 1), j(2, 2)};
  return stateFromEntries(entries, params);
}

OrientationState eigenSampleState(std::span<const float, 9> j, const EigenParams& params) { return kKernel(j, params); }

}  // namespace vrf::orientation
