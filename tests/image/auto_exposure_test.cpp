#include "vrf/image/auto_exposure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace vrf::image {
namespace {

/// A 20 x 10 image: the left half covered (A = 1) with grey levels 0.01, 0.02, ..., 1.00 in
/// shuffled order (so the 99th percentile by nearest rank is the 99th smallest, 0.99), the right
/// half uncovered and far brighter (A = 0 must not count).
Image greyRamp() {
  Image img(20, 10);
  const int r = img.channel("R"), g = img.channel("G"), b = img.channel("B"), a = img.channel("A");
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 20; ++x) {
      const bool covered = x < 10;
      const int k = (37 * (y * 10 + x) + 11) % 100;  // a permutation of 0..99 over the covered half
      const float v = covered ? static_cast<float>(k + 1) / 100.0f : 50.0f;
      img.at(x, y, r) = img.at(x, y, g) = img.at(x, y, b) = v;
      img.at(x, y, a) = covered ? 1.0f : 0.0f;
    }
  return img;
}

TEST(AutoExposure, LuminanceUsesRec709Weights) {
  EXPECT_DOUBLE_EQ(luminance(1, 0, 0), 0.2126);
  EXPECT_DOUBLE_EQ(luminance(0, 1, 0), 0.7152);
  EXPECT_DOUBLE_EQ(luminance(0, 0, 1), 0.0722);
  EXPECT_NEAR(luminance(0.5, 0.5, 0.5), 0.5, 1e-15);
}

TEST(AutoExposure, PercentilesByNearestRankOverCoveredPixelsOnly) {
  const Image img = greyRamp();
  // Nearest rank of 100 values: the ceil(p)-th smallest, (ceil(p)) / 100.
  EXPECT_NEAR(*coveredLuminancePercentile(img, 99.0), 0.99, 1e-6);
  EXPECT_NEAR(*coveredLuminancePercentile(img, 50.0), 0.50, 1e-6);
  EXPECT_NEAR(*coveredLuminancePercentile(img, 5.0), 0.05, 1e-6);
  EXPECT_NEAR(*coveredLuminancePercentile(img, 98.5), 0.99, 1e-6);
  EXPECT_NEAR(*coveredLuminancePercentile(img, 100.0), 1.00, 1e-6);
  EXPECT_NEAR(*coveredLuminancePercentile(img, 0.0), 0.01, 1e-6);
}

TEST(AutoExposure, PutsThe99thPercentileAtLinear08) {
  const Image img = greyRamp();
  const double stops = automaticExposure(img);
  EXPECT_NEAR(stops, std::log2(0.8 / 0.99), 1e-6);
  // Applied, the 99th percentile lands on the documented level.
  EXPECT_NEAR(0.99 * std::exp2(stops), 0.8, 1e-6);
}

TEST(AutoExposure, IgnoresNonFiniteSamplesAndHandlesNothingCovered) {
  Image img = greyRamp();
  img.at(0, 0, img.channel("R")) = std::numeric_limits<float>::quiet_NaN();  // was 0.12
  // 99 values left: nearest rank ceil(0.99 · 99) = 99, the largest, 1.00 (0.99 with the NaN counted).
  EXPECT_NEAR(*coveredLuminancePercentile(img, 99.0), 1.0, 1e-6);

  Image empty(4, 4);  // all zero: nothing covered
  EXPECT_FALSE(coveredLuminancePercentile(empty, 99.0).has_value());
  EXPECT_EQ(automaticExposure(empty), 0.0);
  empty.fill(empty.channel("A"), 1.0f);  // covered but black: nothing to expose
  EXPECT_EQ(automaticExposure(empty), 0.0);
}

TEST(AutoExposure, IsClampedToTheSceneRange) {
  Image dim(2, 2);
  dim.fill(1e-30f);
  dim.fill(dim.channel("A"), 1.0f);
  EXPECT_EQ(automaticExposure(dim), kMaxExposureStops);
  Image bright(2, 2);
  bright.fill(1e30f);
  EXPECT_EQ(automaticExposure(bright), -kMaxExposureStops);
}

}  // namespace
}  // namespace vrf::image
