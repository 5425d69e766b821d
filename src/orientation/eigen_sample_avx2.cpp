// The per-sample eigen state built for AVX2 and FMA (eigen_sample_core.h); eigen_sample.cpp calls
// it only where the CPU has both.
#include "vrf/orientation/eigen_sample.h"

#if defined(VRF_EIGEN_SAMPLE_AVX2)
#include "eigen_sample_core.h"

namespace vrf::orientation::detail {

OrientationState eigenSampleStateAvx2(std::span<const float, 9> j, const EigenParams& params) {
  const double entries[9] = {j[0], j[1], j[2], j[3], j[4], j[5], j[6], j[7], j[8]};
  return stateFromEntries(entries, params);
}

}  // namespace vrf::orientation::detail
#endif
