#include "vrf/render/stretch_segments.h"

#include <gtest/gtest.h>

#include <vector>

namespace vrf::render {
namespace {

/// Records the segments instead of compositing them; reports opaque after `opaqueAfter` segments.
struct SegmentRecorder {
  struct Segment {
    double t, lower, upper;
  };
  std::vector<Segment> segments;
  std::size_t opaqueAfter = 1000;

  bool composite(const SampleOptics&, double t, double lower, double upper) {
    segments.push_back({t, lower, upper});
    return segments.size() < opaqueAfter;
  }
};

constexpr double kStep = 0.2;  // lattice points 0.1, 0.3, 0.5, ...

TEST(StretchSegments, SegmentsPartitionAStretchWithTheEndSamplesExtendedToItsEnds) {
  // One stretch [0.13, 0.91] over two cells; samples 0.3, 0.5, 0.7, 0.9.
  SegmentRecorder recorder;
  StretchSegments<SegmentRecorder> segments(kStep, recorder);
  ASSERT_TRUE(segments.enterInterval(0.13, 0.55));
  ASSERT_TRUE(segments.take(0.3, {}));
  ASSERT_TRUE(segments.take(0.5, {}));
  ASSERT_TRUE(segments.enterInterval(0.55, 0.91));
  ASSERT_TRUE(segments.take(0.7, {}));
  ASSERT_TRUE(segments.take(0.9, {}));
  segments.finish();
  ASSERT_EQ(recorder.segments.size(), 4u);
  const double lower[] = {0.13, 0.4, 0.6, 0.8}, upper[] = {0.4, 0.6, 0.8, 0.91};
  double length = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(recorder.segments[i].lower, lower[i], 1e-15) << i;
    EXPECT_NEAR(recorder.segments[i].upper, upper[i], 1e-15) << i;
    length += recorder.segments[i].upper - recorder.segments[i].lower;
  }
  EXPECT_NEAR(length, 0.91 - 0.13, 1e-15);
  EXPECT_EQ(recorder.segments[3].t, 0.9);
}

TEST(StretchSegments, AGapEndsTheStretchAndANearlyTouchingIntervalDoesNot) {
  SegmentRecorder recorder;
  StretchSegments<SegmentRecorder> segments(kStep, recorder);
  // Stretch [0.13, 0.45], a gap, then [0.62, 0.95]; the interval at 0.45 + 1e-12 continues the first.
  ASSERT_TRUE(segments.enterInterval(0.13, 0.45));
  ASSERT_TRUE(segments.take(0.3, {}));
  ASSERT_TRUE(segments.enterInterval(0.45 + 1e-12, 0.5));
  ASSERT_TRUE(segments.enterInterval(0.62, 0.95));
  ASSERT_TRUE(segments.take(0.7, {}));
  ASSERT_TRUE(segments.take(0.9, {}));
  segments.finish();
  ASSERT_EQ(recorder.segments.size(), 3u);
  EXPECT_EQ(recorder.segments[0].lower, 0.13);
  EXPECT_EQ(recorder.segments[0].upper, 0.5);  // the first stretch ends where its last interval does
  EXPECT_EQ(recorder.segments[1].lower, 0.62);
  EXPECT_NEAR(recorder.segments[1].upper, 0.8, 1e-15);
  EXPECT_EQ(recorder.segments[2].upper, 0.95);
}

TEST(StretchSegments, AStretchWithoutALatticePointContributesNothing) {
  SegmentRecorder recorder;
  StretchSegments<SegmentRecorder> segments(kStep, recorder);
  ASSERT_TRUE(segments.enterInterval(0.31, 0.49));  // between lattice points 0.3 and 0.5
  segments.finish();
  EXPECT_TRUE(recorder.segments.empty());
}

TEST(StretchSegments, ASampleOfAnotherRankStillBoundsItsNeighbours) {
  SegmentRecorder recorder;
  StretchSegments<SegmentRecorder> segments(kStep, recorder);
  ASSERT_TRUE(segments.enterInterval(0.13, 0.91));
  ASSERT_TRUE(segments.take(0.3, {}));
  ASSERT_TRUE(segments.pass(0.5));
  ASSERT_TRUE(segments.take(0.7, {}));
  segments.finish();
  ASSERT_EQ(recorder.segments.size(), 2u);
  EXPECT_NEAR(recorder.segments[0].upper, 0.4, 1e-15);
  EXPECT_NEAR(recorder.segments[1].lower, 0.6, 1e-15);  // not the stretch start: 0.5 came before
  EXPECT_EQ(recorder.segments[1].upper, 0.91);
}

TEST(StretchSegments, AnOpaqueRayCompositesNothingMore) {
  SegmentRecorder recorder;
  recorder.opaqueAfter = 2;
  StretchSegments<SegmentRecorder> segments(kStep, recorder);
  ASSERT_TRUE(segments.enterInterval(0.0, 2.0));
  ASSERT_TRUE(segments.take(0.1, {}));
  ASSERT_TRUE(segments.take(0.3, {}));
  EXPECT_FALSE(segments.take(0.5, {}));
  EXPECT_TRUE(segments.stopped());
  segments.finish();
  EXPECT_EQ(recorder.segments.size(), 2u);
}

}  // namespace
}  // namespace vrf::render
