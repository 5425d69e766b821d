#pragma once
/// \file The segment each lattice sample stands for, so that the segments of a stretch (a
/// maximal piece of the ray inside the mesh) partition it exactly.

#include <algorithm>
#include <cmath>
#include <limits>

#include "vrf/render/sample_optics.h"
#include "vrf/render/tolerances.h"

namespace vrf::render {

/// Sample k covers [t_k - Δs/2, t_k + Δs/2], except that the first and the last sample of a
/// stretch extend to the stretch's ends: the segments partition every stretch exactly, whatever
/// the cells it crosses. A sample is handed to the compositor once the next lattice point exists
/// or its stretch has ended (until then it is "pending"), because only then is its upper end
/// known. (A stretch shorter than the step that holds no lattice point contributes nothing: a
/// grazing-ray limitation.)
///
/// `Compositor` has `bool composite(const SampleOptics&, double t, double lower, double upper)`
/// that returns false once the ray is opaque (SegmentCompositor).
template <class Compositor>
class StretchSegments {
 public:
  StretchSegments(double step, Compositor& compositor) : halfStep_(0.5 * step), compositor_(compositor) {}

  /// The ray enters a cell over [tIn, tOut]. Unless it continues the previous interval (within
  /// kContiguityTolerance), the previous stretch ends and its last sample is composited. Returns
  /// false once the ray is opaque.
  bool enterInterval(double tIn, double tOut) {
    const double scale = std::max(1.0, std::abs(tIn));
    const bool contiguous = std::isfinite(lastOut_) && std::abs(tIn - lastOut_) <= kContiguityTolerance * scale;
    if (!contiguous) {
      if (pending_ && !resolvePending(lastOut_)) return false;
      stretchStart_ = tIn;
      sampleInStretch_ = false;
    }
    lastOut_ = tOut;
    return true;
  }

  /// The next lattice sample in ray order, at t with `optics`: composites the pending one up to
  /// the midpoint and keeps this one pending. Returns false once the ray is opaque.
  bool take(double t, const SampleOptics& optics) {
    if (pending_ && !resolvePending(t - halfStep_)) return false;
    pending_ = true;
    pendingT_ = t;
    pendingLower_ = sampleInStretch_ ? t - halfStep_ : stretchStart_;
    pendingOptics_ = optics;
    sampleInStretch_ = true;
    return true;
  }

  /// A lattice point that another rank evaluates: it still bounds the segments of this rank's
  /// neighbouring samples, exactly as in one process. Returns false once the ray is opaque.
  bool pass(double t) {
    if (pending_ && !resolvePending(t - halfStep_)) return false;
    sampleInStretch_ = true;
    return true;
  }

  /// The ray ends (or the traversal stopped): the pending sample extends to the last interval's end.
  void finish() {
    if (pending_ && !stopped_) resolvePending(lastOut_);
  }

  /// Whether the compositor reported the ray opaque.
  bool stopped() const { return stopped_; }

 private:
  bool resolvePending(double upper) {
    pending_ = false;
    if (!compositor_.composite(pendingOptics_, pendingT_, pendingLower_, upper)) stopped_ = true;
    return !stopped_;
  }

  double halfStep_;
  Compositor& compositor_;
  double stretchStart_ = -std::numeric_limits<double>::infinity();
  double lastOut_ = -std::numeric_limits<double>::infinity();
  bool pending_ = false;
  bool sampleInStretch_ = false;
  bool stopped_ = false;
  double pendingT_ = 0.0, pendingLower_ = 0.0;
  SampleOptics pendingOptics_;
};

}  // namespace vrf::render
