#include "support/image_quality.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vrf::test {
namespace {

constexpr int kColorChannels = 3;  // R, G, B: channels 0..2 of every render (image::kRgbaChannels)

void requireSameSize(const image::Image& a, const image::Image& b) {
  if (a.width() != b.width() || a.height() != b.height() || a.channelCount() < kColorChannels ||
      b.channelCount() < kColorChannels)
    throw std::invalid_argument("image_quality: images of different sizes or without R, G, B");
}

double difference(const image::Image& a, const image::Image& b, int x, int y, int c) {
  return static_cast<double>(a.at(x, y, c)) - static_cast<double>(b.at(x, y, c));
}

double luminance(const image::Image& image, int x, int y) {
  return 0.2126 * static_cast<double>(image.at(x, y, 0)) + 0.7152 * static_cast<double>(image.at(x, y, 1)) +
         0.0722 * static_cast<double>(image.at(x, y, 2));
}

}  // namespace

double psnrRgb(const image::Image& a, const image::Image& b) {
  requireSameSize(a, b);
  double sum = 0.0;
  for (int c = 0; c < kColorChannels; ++c)
    for (int y = 0; y < a.height(); ++y)
      for (int x = 0; x < a.width(); ++x) sum += std::pow(difference(a, b, x, y, c), 2);
  const double mse = sum / (static_cast<double>(a.pixelCount()) * kColorChannels);
  return mse > 0.0 ? 10.0 * std::log10(1.0 / mse) : std::numeric_limits<double>::infinity();
}

double maxAbsRgb(const image::Image& a, const image::Image& b) {
  requireSameSize(a, b);
  double largest = 0.0;
  for (int c = 0; c < kColorChannels; ++c)
    for (int y = 0; y < a.height(); ++y)
      for (int x = 0; x < a.width(); ++x) largest = std::max(largest, std::abs(difference(a, b, x, y, c)));
  return largest;
}

double laplacianEnergy(const image::Image& a, const image::Image& b) {
  requireSameSize(a, b);
  double sum = 0.0;
  std::size_t count = 0;
  for (int c = 0; c < kColorChannels; ++c)
    for (int y = 1; y + 1 < a.height(); ++y)
      for (int x = 1; x + 1 < a.width(); ++x) {
        const double laplacian = 4.0 * difference(a, b, x, y, c) - difference(a, b, x - 1, y, c) -
                                 difference(a, b, x + 1, y, c) - difference(a, b, x, y - 1, c) -
                                 difference(a, b, x, y + 1, c);
        sum += laplacian * laplacian;
        ++count;
      }
  return count > 0 ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
}

double coherentError(const image::Image& a, const image::Image& b, int radius) {
  requireSameSize(a, b);
  const int side = 2 * radius + 1;
  double sum = 0.0;
  std::size_t count = 0;
  for (int c = 0; c < kColorChannels; ++c)
    for (int y = radius; y + radius < a.height(); ++y)
      for (int x = radius; x + radius < a.width(); ++x) {
        double box = 0.0;
        for (int dy = -radius; dy <= radius; ++dy)
          for (int dx = -radius; dx <= radius; ++dx) box += difference(a, b, x + dx, y + dy, c);
        box /= side * side;
        sum += box * box;
        ++count;
      }
  return count > 0 ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
}

double errorCorrelation(const image::Image& a, const image::Image& b, int window) {
  requireSameSize(a, b);
  const auto d = [&](int x, int y) { return luminance(a, x, y) - luminance(b, x, y); };
  constexpr int kLags[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
  double weighted = 0.0, energy = 0.0;
  for (int y0 = 1; y0 + window + 1 <= a.height(); y0 += window)
    for (int x0 = 0; x0 + window + 1 <= a.width(); x0 += window) {
      double own = 0.0;
      for (int y = y0; y < y0 + window; ++y)
        for (int x = x0; x < x0 + window; ++x) own += d(x, y) * d(x, y);
      if (!(own > 0.0)) continue;
      double strongest = 0.0;
      for (const auto& lag : kLags) {
        double product = 0.0;
        for (int y = y0; y < y0 + window; ++y)
          for (int x = x0; x < x0 + window; ++x) product += d(x, y) * d(x + lag[0], y + lag[1]);
        strongest = std::max(strongest, std::abs(product) / own);
      }
      weighted += own * std::min(strongest, 1.0);
      energy += own;
    }
  return energy > 0.0 ? weighted / energy : 0.0;
}

std::size_t countDarkSpeckles(const image::Image& image, double fraction, double floor) {
  std::size_t count = 0;
  for (int y = 1; y + 1 < image.height(); ++y)
    for (int x = 1; x + 1 < image.width(); ++x) {
      double darkestNeighbour = std::numeric_limits<double>::infinity();
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (dx != 0 || dy != 0) darkestNeighbour = std::min(darkestNeighbour, luminance(image, x + dx, y + dy));
      if (darkestNeighbour >= floor && luminance(image, x, y) < fraction * darkestNeighbour) ++count;
    }
  return count;
}

std::size_t countLostPixels(const image::Image& image, const image::Image& reference, double covered) {
  requireSameSize(image, reference);
  const int alpha = 3;  // A, the fourth channel of every render
  std::size_t count = 0;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) {
      const double expected = reference.at(x, y, alpha);
      if (expected > covered && static_cast<double>(image.at(x, y, alpha)) < 0.1 * expected) ++count;
    }
  return count;
}

}  // namespace vrf::test
