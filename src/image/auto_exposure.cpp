#include "vrf/image/auto_exposure.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace vrf::image {

double luminance(double r, double g, double b) { return 0.2126 * r + 0.7152 * g + 0.0722 * b; }

std::optional<double> coveredLuminancePercentile(const Image& image, double percent) {
  const auto r = image.plane(image.channel("R")), g = image.plane(image.channel("G")), b = image.plane(image.channel("B"));
  const int alpha = image.findChannel("A");
  std::vector<double> covered;
  covered.reserve(image.pixelCount());
  for (std::size_t p = 0; p < image.pixelCount(); ++p) {
    if (alpha >= 0 && !(image.plane(alpha)[p] > 0.0f)) continue;
    const double y = luminance(r[p], g[p], b[p]);
    if (std::isfinite(y)) covered.push_back(y);
  }
  if (covered.empty()) return std::nullopt;
  const double rank = std::ceil(std::clamp(percent, 0.0, 100.0) / 100.0 * static_cast<double>(covered.size()));
  const auto index = static_cast<std::size_t>(std::clamp(rank, 1.0, static_cast<double>(covered.size()))) - 1;
  // The k-th smallest value is unique, whatever order nth_element visits the values in.
  std::nth_element(covered.begin(), covered.begin() + static_cast<std::ptrdiff_t>(index), covered.end());
  return covered[index];
}

double automaticExposure(const Image& image) {
  const std::optional<double> level = coveredLuminancePercentile(image, kAutoExposurePercentile);
  if (!level || !(*level > 0.0)) return 0.0;
  return std::clamp(std::log2(kAutoExposureLevel / *level), -kMaxExposureStops, kMaxExposureStops);
}

}  // namespace vrf::image
