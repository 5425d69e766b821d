#include "vrf/render/segment_compositor.h"

#include <gtest/gtest.h>

#include <cmath>

namespace vrf::render {
namespace {

SampleOptics extinction(double sigma, const Vec3d& color = Vec3d(1.0, 0.5, 0.25)) {
  SampleOptics o;
  o.sigma = sigma;
  o.color = color;
  return o;
}

TEST(SegmentCompositor, UniformMediumCutIntoSegmentsGivesBeerLambert) {
  // Beer–Lambert: T = exp(-sigma·L) for the whole length, however it is cut; a uniform colour c
  // emitted along it composites to c·(1 - T).
  const double sigma = 2.5;
  const double lengths[] = {0.01, 0.2, 0.037, 0.5, 0.003, 0.25};
  SegmentCompositor compositor(1.0, 2.0);  // never terminate, never record a depth
  double lower = 0.3, total = 0.0;
  for (const double length : lengths) {
    EXPECT_TRUE(compositor.composite(extinction(sigma), lower + 0.5 * length, lower, lower + length));
    lower += length;
    total += length;
  }
  const double expected = std::exp(-sigma * 1.0);  // the lengths sum to 1
  EXPECT_NEAR(total, 1.0, 1e-15);
  EXPECT_NEAR(compositor.transmittance(), expected, 1e-14);
  EXPECT_NEAR(compositor.alpha(), 1.0 - expected, 1e-14);
  EXPECT_NEAR(compositor.color().x(), 1.0 * (1.0 - expected), 1e-14);
  EXPECT_NEAR(compositor.color().y(), 0.5 * (1.0 - expected), 1e-14);
  EXPECT_NEAR(compositor.color().z(), 0.25 * (1.0 - expected), 1e-14);
  EXPECT_TRUE(std::isinf(compositor.depth()));
}

TEST(SegmentCompositor, OverOperatorWeightsLaterSegmentsByTheTransmittanceInFront) {
  // Two opacities a1 = 0.5 (red) then a2 = 0.25 (green): C = a1·red + (1 - a1)·a2·green.
  SegmentCompositor compositor(1.0, 2.0);
  SampleOptics front, back;
  front.paperAlpha = 0.5;
  front.color = Vec3d(1, 0, 0);
  back.paperAlpha = 0.25;
  back.color = Vec3d(0, 1, 0);
  compositor.composite(front, 0.0, 0.0, 1.0);
  compositor.composite(back, 1.0, 1.0, 2.0);
  EXPECT_DOUBLE_EQ(compositor.color().x(), 0.5);
  EXPECT_DOUBLE_EQ(compositor.color().y(), 0.125);
  EXPECT_DOUBLE_EQ(compositor.alpha(), 1.0 - 0.5 * 0.75);
}

TEST(SegmentCompositor, EarlyTerminationStopsAtTheFirstSegmentPastTheThreshold) {
  // Opacity 0.5 per segment: alpha after k segments is 1 - 0.5^k, which first reaches 0.995 at
  // k = ceil(log(0.005) / log(0.5)) = 8.
  const int expectedStop = static_cast<int>(std::ceil(std::log(1.0 - 0.995) / std::log(0.5)));
  ASSERT_EQ(expectedStop, 8);
  SegmentCompositor compositor(0.995, 2.0);
  SampleOptics half;
  half.paperAlpha = 0.5;
  half.color = Vec3d::Ones();
  int calls = 0;
  while (calls < 100) {
    ++calls;
    if (!compositor.composite(half, calls, calls - 1.0, calls)) break;
  }
  EXPECT_EQ(calls, expectedStop);
  EXPECT_DOUBLE_EQ(compositor.alpha(), 1.0 - std::ldexp(1.0, -8));
}

TEST(SegmentCompositor, DepthIsTheSampleWhoseSegmentCrossesTheThreshold) {
  // Segments of 0.1 at sigma 3: alpha(k) = 1 - exp(-0.3 k) passes 0.5 first at k = 3
  // (ln 2 / 0.3 = 2.31); the third sample sits at t = 0.25.
  SegmentCompositor compositor(1.0, 0.5);
  for (int k = 0; k < 6; ++k) compositor.composite(extinction(3.0), 0.05 + 0.1 * k, 0.1 * k, 0.1 * (k + 1));
  EXPECT_DOUBLE_EQ(compositor.depth(), 0.05 + 0.1 * 2);
}

TEST(SegmentCompositor, InfiniteExtinctionIsOpaqueAndAReversedSegmentIsTransparent) {
  SegmentCompositor reversed(0.995, 0.5);
  EXPECT_TRUE(reversed.composite(extinction(5.0), 1.0, 1.0, 0.5));
  EXPECT_EQ(reversed.alpha(), 0.0);
  SegmentCompositor opaque(0.995, 0.5);
  EXPECT_FALSE(opaque.composite(extinction(std::numeric_limits<double>::infinity()), 0.7, 0.6, 0.6));
  EXPECT_EQ(opaque.alpha(), 1.0);
  EXPECT_EQ(opaque.depth(), 0.7);
}

}  // namespace
}  // namespace vrf::render

// Edge cases the tests above do not reach: an opacity that lands exactly on the early-termination
// or depth threshold (docs/model.md §3.3: the ray stops when A >= early_termination; depth is the
// t at which A first reaches depth_threshold), and a segment so thin that 1 - exp(-sigma L)
// would lose most of its digits to cancellation (alpha = sigma L - (sigma L)^2 / 2 + ...).
namespace vrf::render {
namespace {

TEST(SegmentCompositorThresholds, OpacityExactlyAtTheEarlyTerminationStopsTheRay) {
  SegmentCompositor compositor(0.75, 2.0);
  SampleOptics half;
  half.paperAlpha = 0.5;
  EXPECT_TRUE(compositor.composite(half, 0.5, 0.0, 1.0));   // A = 0.5
  EXPECT_FALSE(compositor.composite(half, 1.5, 1.0, 2.0));  // A = 0.75 exactly: opaque enough
  EXPECT_EQ(compositor.alpha(), 0.75);
}

TEST(SegmentCompositorThresholds, OpacityExactlyAtTheDepthThresholdRecordsTheDepth) {
  SegmentCompositor compositor(1.0, 0.75);
  SampleOptics half;
  half.paperAlpha = 0.5;
  compositor.composite(half, 0.5, 0.0, 1.0);   // A = 0.5
  compositor.composite(half, 1.5, 1.0, 2.0);   // A = 0.75 exactly: reaches the threshold here
  compositor.composite(half, 2.5, 2.0, 3.0);   // A = 0.875
  EXPECT_EQ(compositor.depth(), 1.5);
}

TEST(SegmentCompositorThresholds, ThinFaintSegmentKeepsItsOpacityDigits) {
  SegmentCompositor compositor(1.0, 2.0);
  SampleOptics faint;
  faint.sigma = 1e-3;
  faint.color = Vec3d::Ones();
  compositor.composite(faint, 0.5e-9, 0.0, 1e-9);  // sigma L = 1e-12
  const double expected = 1e-12 - 0.5e-24;        // the series to well below double precision
  // The colour carries the segment's alpha itself (alpha() = 1 - transmittance has lost the
  // digits already, whichever formula made them).
  EXPECT_NEAR(compositor.color().x(), expected, 1e-12 * 1e-9);
}

}  // namespace
}  // namespace vrf::render
