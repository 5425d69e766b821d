#include "vrf/render/ray_integrator.h"

#include <gtest/gtest.h>

#include <vector>

#include "vrf/render/stretch_segments.h"

namespace vrf::render {
namespace {

/// A traversal that delivers a fixed list of intervals, whatever the ray: the interval loop is
/// tested without any geometry.
class ListedIntervals final : public accel::CellTraversal {
 public:
  explicit ListedIntervals(std::vector<accel::CellInterval> intervals) : intervals_(std::move(intervals)) {}
  void intervals(const accel::Ray&, accel::IntervalSink& sink, accel::TraversalStats& stats) const override {
    ++stats.rays;
    for (const accel::CellInterval& interval : intervals_) {
      ++stats.intervals;
      if (!sink.accept(interval)) return;
    }
  }
  std::size_t memoryBytes() const override { return 0; }
  double buildSeconds() const override { return 0.0; }
  const char* name() const override { return "listed"; }

 private:
  std::vector<accel::CellInterval> intervals_;
};

accel::CellInterval interval(double tIn, double tOut, mesh::CellId cell) {
  accel::CellInterval i;
  i.tIn = tIn;
  i.tOut = tOut;
  i.cell = cell;
  return i;
}

struct SegmentRecorder {
  std::vector<std::array<double, 3>> segments;  // t, lower, upper
  bool composite(const SampleOptics&, double t, double lower, double upper) {
    segments.push_back({t, lower, upper});
    return true;
  }
};

struct Walk {
  std::vector<mesh::CellId> loaded;
  std::vector<double> samples;
  SegmentRecorder recorder;
  accel::TraversalStats stats;
};

/// Step 0.2 (lattice 0.1, 0.3, ...): a stretch [0.13, 0.91] over cells 0 and 1, a sliver [1.2,
/// 1.25] (cell 2) without a lattice point, and a stretch [1.4, 1.6] (cell 3).
Walk walk(double lastUsefulT) {
  const ListedIntervals traversal({interval(0.13, 0.55, 0), interval(0.55, 0.91, 1), interval(1.2, 1.25, 2),
                                   interval(1.4, 1.6, 3)});
  Walk w;
  StretchSegments<SegmentRecorder> segments(0.2, w.recorder);
  integrateRay(
      traversal, accel::Ray{}, SampleLattice(0.2), lastUsefulT, segments,
      [&](const accel::CellInterval& interval) { w.loaded.push_back(interval.cell); },
      [&](double t) {
        w.samples.push_back(t);
        return segments.take(t, {});
      },
      w.stats);
  return w;
}

TEST(IntegrateRay, LoadsOnlyCellsWithLatticePointsAndSamplesThemInOrder) {
  const Walk w = walk(std::numeric_limits<double>::infinity());
  EXPECT_EQ(w.loaded, (std::vector<mesh::CellId>{0, 1, 3}));
  ASSERT_EQ(w.samples.size(), 5u);
  const double expected[] = {0.3, 0.5, 0.7, 0.9, 1.5};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_NEAR(w.samples[i], expected[i], 1e-15) << i;
  // The segments: the first stretch partitioned, then the lone sample of the last stretch.
  ASSERT_EQ(w.recorder.segments.size(), 5u);
  EXPECT_EQ(w.recorder.segments[0][1], 0.13);
  EXPECT_EQ(w.recorder.segments[3][2], 0.91);
  EXPECT_EQ(w.recorder.segments[4][1], 1.4);
  EXPECT_EQ(w.recorder.segments[4][2], 1.6);
}

TEST(IntegrateRay, StopsAtTheFirstIntervalPastTheLastUsefulParameter) {
  const Walk w = walk(1.0);
  EXPECT_EQ(w.loaded, (std::vector<mesh::CellId>{0, 1}));
  EXPECT_EQ(w.stats.intervals, 3u);  // the third interval was offered and refused
  ASSERT_EQ(w.recorder.segments.size(), 4u);
  EXPECT_EQ(w.recorder.segments[3][2], 0.91);  // the pending sample still ends its stretch
}

}  // namespace
}  // namespace vrf::render
