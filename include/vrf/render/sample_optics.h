#pragma once
/// \file The optical properties of one sample, as the compositor consumes them.

#include "vrf/core/types.h"

namespace vrf::render {

/// Extinction (per unit length) and colour of one sample; or, for the 2012 paper's preset, an
/// opacity of the sample itself.
struct SampleOptics {
  double sigma = 0.0;
  Vec3d color = Vec3d::Zero();
  double paperAlpha = -1.0;  ///< >= 0: opacity of the sample itself (paper2012 preset).
};

}  // namespace vrf::render
