#pragma once
/// \file Piecewise-linear colour and opacity transfer functions for the scalar volume mode, with
/// ParaView's "scalar opacity unit distance" semantics: a sample of opacity a taken over a segment
/// of length L contributes 1 - (1 - a)^(L / unitDistance).

#include <array>
#include <vector>

#include "vrf/core/types.h"

namespace vrf::render {

class TransferFunction {
 public:
  /// `colors`: (value, r, g, b) and `opacities`: (value, opacity) control points with increasing
  /// values (at least one each). Values outside the control range clamp to the end points.
  TransferFunction(std::vector<std::array<double, 4>> colors, std::vector<std::array<double, 2>> opacities,
                   double unitDistance);

  /// A grey ramp from black at `lo` to white at `hi`, opacity rising linearly from 0 to 1.
  static TransferFunction ramp(double lo, double hi, double unitDistance);

  Vec3d color(double value) const;
  double opacity(double value) const;

  /// Extinction coefficient equivalent to `opacity(value)` per unitDistance: -ln(1 - a) / unitDistance
  /// (infinite for a = 1), so that 1 - exp(-sigma L) = 1 - (1 - a)^(L / unitDistance).
  double extinction(double value) const;

  double unitDistance() const { return unitDistance_; }

 private:
  std::vector<std::array<double, 4>> colors_;
  std::vector<std::array<double, 2>> opacities_;
  double unitDistance_;
};

}  // namespace vrf::render
