#pragma once
/// \file What one camera ray produced.

#include <cstdint>
#include <limits>

#include "vrf/core/types.h"

namespace vrf::render {

/// What one ray produced.
struct RayResult {
  Vec3d color = Vec3d::Zero();  ///< Premultiplied colour, background not applied.
  double alpha = 0.0;
  double depth = std::numeric_limits<double>::infinity();  ///< t where alpha passed the depth threshold.
  std::uint32_t samples = 0;
  std::uint32_t newtonFailures = 0;
};

}  // namespace vrf::render
