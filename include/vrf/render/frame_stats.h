#pragma once
/// \file Counters of one rendered frame.

#include <cstdint>

#include "vrf/accel/cell_traversal.h"

namespace vrf::render {

/// Counters of one frame.
struct FrameStats {
  accel::TraversalStats traversal;
  std::uint64_t samples = 0;
  std::uint64_t newtonFailures = 0;  ///< Samples whose inverse map did not converge (clamped iterate used).
  double seconds = 0.0;
};

}  // namespace vrf::render
