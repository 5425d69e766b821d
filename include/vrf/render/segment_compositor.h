#pragma once
/// \file Front-to-back "over" of ray segments (premultiplied colour), with early termination and
/// the depth at which the opacity passes a threshold. The background is not applied here: the
/// caller applies it once per pixel, with the final alpha.

#include <algorithm>
#include <cmath>
#include <limits>

#include "vrf/core/types.h"
#include "vrf/render/sample_optics.h"

namespace vrf::render {

/// Composites segments in ray order. A segment of length L and extinction sigma has opacity
/// 1 - exp(-sigma·L) (Beer–Lambert: the image does not depend on how a uniform stretch is cut);
/// a paper2012 sample brings its own opacity.
class SegmentCompositor {
 public:
  /// `earlyTermination`: the opacity at which the ray counts as opaque; `depthThreshold`: the
  /// opacity whose crossing records the depth.
  SegmentCompositor(double earlyTermination, double depthThreshold)
      : earlyTermination_(earlyTermination), depthThreshold_(depthThreshold) {}

  /// Composites the sample at `t` over the segment [lower, upper] (an empty or reversed segment
  /// is transparent); returns false once the ray is opaque.
  bool composite(const SampleOptics& optics, double t, double lower, double upper) {
    const double length = std::max(0.0, upper - lower);
    const double alpha = optics.paperAlpha >= 0.0 ? optics.paperAlpha
                         : std::isinf(optics.sigma) ? 1.0
                                                    : -std::expm1(-optics.sigma * length);
    color_ += transmittance_ * alpha * optics.color;
    const double before = 1.0 - transmittance_;
    transmittance_ *= 1.0 - alpha;
    const double after = 1.0 - transmittance_;
    if (before < depthThreshold_ && after >= depthThreshold_) depth_ = t;
    return after < earlyTermination_;
  }

  /// Premultiplied colour so far.
  const Vec3d& color() const { return color_; }
  /// Product of (1 - alpha) over the segments: kept instead of alpha for accuracy near opaque.
  double transmittance() const { return transmittance_; }
  double alpha() const { return 1.0 - transmittance_; }
  /// t of the sample whose segment took the opacity to the threshold; infinity if none did.
  double depth() const { return depth_; }

 private:
  double earlyTermination_;
  double depthThreshold_;
  Vec3d color_ = Vec3d::Zero();
  double transmittance_ = 1.0;
  double depth_ = std::numeric_limits<double>::infinity();
};

}  // namespace vrf::render
