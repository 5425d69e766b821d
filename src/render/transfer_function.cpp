#include "vrf/render/transfer_function.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vrf/core/error.h"

namespace vrf::render {
namespace {

/// Index i with points[i][0] <= value < points[i+1][0] and the blend weight; clamps at the ends.
template <std::size_t N>
std::pair<std::size_t, double> locate(const std::vector<std::array<double, N>>& points, double value) {
  if (value <= points.front()[0] || points.size() == 1) return {0, 0.0};
  if (value >= points.back()[0]) return {points.size() - 1, 0.0};
  const auto it = std::upper_bound(points.begin(), points.end(), value,
                                   [](double v, const std::array<double, N>& p) { return v < p[0]; });
  const std::size_t i = static_cast<std::size_t>(it - points.begin()) - 1;
  const double span = points[i + 1][0] - points[i][0];
  return {i, span > 0.0 ? (value - points[i][0]) / span : 0.0};
}

}  // namespace

TransferFunction::TransferFunction(std::vector<std::array<double, 4>> colors,
                                   std::vector<std::array<double, 2>> opacities, double unitDistance)
    : colors_(std::move(colors)), opacities_(std::move(opacities)), unitDistance_(unitDistance) {
  if (colors_.empty() || opacities_.empty())
    throwInputError("transfer_function", "", "needs at least one colour and one opacity point");
  if (!(unitDistance_ > 0.0)) throwInputError("transfer_function", "unit_distance", "must be positive");
}

TransferFunction TransferFunction::ramp(double lo, double hi, double unitDistance) {
  if (!(hi > lo)) hi = lo + 1.0;
  return TransferFunction({{lo, 0, 0, 0}, {hi, 1, 1, 1}}, {{lo, 0}, {hi, 1}}, unitDistance);
}

Vec3d TransferFunction::color(double value) const {
  const auto [i, t] = locate(colors_, value);
  const auto& a = colors_[i];
  const auto& b = colors_[std::min(i + 1, colors_.size() - 1)];
  return Vec3d((1 - t) * a[1] + t * b[1], (1 - t) * a[2] + t * b[2], (1 - t) * a[3] + t * b[3]);
}

double TransferFunction::opacity(double value) const {
  const auto [i, t] = locate(opacities_, value);
  const auto& a = opacities_[i];
  const auto& b = opacities_[std::min(i + 1, opacities_.size() - 1)];
  return (1 - t) * a[1] + t * b[1];
}

double TransferFunction::extinction(double value) const {
  const double a = std::clamp(opacity(value), 0.0, 1.0);
  if (a >= 1.0) return std::numeric_limits<double>::infinity();
  return -std::log1p(-a) / unitDistance_;
}

}  // namespace vrf::render
