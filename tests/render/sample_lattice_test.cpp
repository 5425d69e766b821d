#include "vrf/render/sample_lattice.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace vrf::render {
namespace {

// Step 0.25 is exact in binary, so the lattice points t_k = (k + 1/2)/4 are exact too.
TEST(SampleLattice, FirstPointOnALatticePointIsThatPoint) {
  const SampleLattice lattice(0.25);
  EXPECT_EQ(lattice.firstAtOrAfter(0.125), 0.0);
  EXPECT_EQ(lattice.firstAtOrAfter(0.375), 1.0);
  EXPECT_EQ(lattice.firstAtOrAfter(100.125), 400.0);
  EXPECT_EQ(lattice.point(400.0), 100.125);
}

TEST(SampleLattice, FirstPointFromAHalfPointIsTheNextLatticePoint) {
  // t = k·Δs lies halfway between t_{k-1} and t_k.
  const SampleLattice lattice(0.25);
  EXPECT_EQ(lattice.firstAtOrAfter(0.0), 0.0);
  EXPECT_EQ(lattice.firstAtOrAfter(0.25), 1.0);
  EXPECT_EQ(lattice.firstAtOrAfter(0.5), 2.0);
  EXPECT_EQ(lattice.firstAtOrAfter(std::nextafter(0.375, 1.0)), 2.0);
  EXPECT_EQ(lattice.firstAtOrAfter(std::nextafter(0.375, 0.0)), 1.0);
}

TEST(SampleLattice, NegativeParametersIndexBelowZero) {
  // Lattice points ... -0.375 (k = -2), -0.125 (k = -1), 0.125 (k = 0).
  const SampleLattice lattice(0.25);
  EXPECT_EQ(lattice.firstAtOrAfter(-0.3), -1.0);
  EXPECT_EQ(lattice.firstAtOrAfter(-0.125), -1.0);
  EXPECT_EQ(lattice.firstAtOrAfter(-0.375), -2.0);
  EXPECT_EQ(lattice.firstAtOrAfter(-0.376), -2.0);
  EXPECT_EQ(lattice.firstAtOrAfter(-0.626), -3.0);
  EXPECT_EQ(lattice.point(-1.0), -0.125);
}

TEST(SampleLattice, FirstPointIsExactForAnInexactStep) {
  // Step 0.1 is not a binary fraction: the rounded guess can be off by one, the result must not.
  const SampleLattice lattice(0.1);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> t(-50.0, 1000.0);
  for (int trial = 0; trial < 20000; ++trial) {
    const double tIn = t(rng);
    const double k = lattice.firstAtOrAfter(tIn);
    ASSERT_GE((k + 0.5) * 0.1, tIn) << tIn;
    ASSERT_LT((k - 0.5) * 0.1, tIn) << tIn;
  }
}

TEST(SampleLattice, FirstPointIsExactForAnyOffset) {
  // The per-pixel lattices t_k = (k + o)·Δs, o in [0, 1): the same exactness at every offset.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> t(-50.0, 1000.0), offset(0.0, 1.0);
  for (int trial = 0; trial < 20000; ++trial) {
    const double o = offset(rng), tIn = t(rng);
    const SampleLattice lattice(0.1, o);
    const double k = lattice.firstAtOrAfter(tIn);
    ASSERT_GE((k + o) * 0.1, tIn) << tIn << " " << o;
    ASSERT_LT((k - 1.0 + o) * 0.1, tIn) << tIn << " " << o;
    ASSERT_EQ(lattice.point(k), (k + o) * 0.1);
  }
}

TEST(SampleLattice, OffsetZeroPutsPointsOnTheStepMultiples) {
  // o = 0: t_k = k/4, so t = 0.5 is itself the point k = 2 and just past it the next is k = 3.
  const SampleLattice lattice(0.25, 0.0);
  EXPECT_EQ(lattice.firstAtOrAfter(0.5), 2.0);
  EXPECT_EQ(lattice.firstAtOrAfter(std::nextafter(0.5, 1.0)), 3.0);
  EXPECT_EQ(lattice.point(3.0), 0.75);
}

TEST(SampleLattice, ForEachVisitsThePointsOfAHalfOpenRangeInOrderAndStopsOnRequest) {
  const SampleLattice lattice(0.25);
  std::vector<double> visited;
  EXPECT_TRUE(lattice.forEach(lattice.firstAtOrAfter(0.2), 1.125, [&](double t) {
    visited.push_back(t);
    return true;
  }));
  EXPECT_EQ(visited, (std::vector<double>{0.375, 0.625, 0.875}));  // 1.125 itself is outside
  visited.clear();
  EXPECT_FALSE(lattice.forEach(0.0, 10.0, [&](double t) {
    visited.push_back(t);
    return visited.size() < 2;
  }));
  EXPECT_EQ(visited, (std::vector<double>{0.125, 0.375}));
}

TEST(SampleLattice, ForEachLeavesTheFirstIndexAtOrAfterTheRangeEnd) {
  // The renderer chains cells with it: the index after a cell's loop must be exactly what
  // firstAtOrAfter gives for the next cell's tIn = this cell's tOut, also for an inexact step, any
  // offset, ranges without a point and ends that fall on a lattice point.
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> t(-20.0, 500.0), length(0.0, 0.35), offset(0.0, 1.0);
  int empty = 0, onPoint = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const SampleLattice lattice(0.1, trial % 4 == 0 ? kCentredLatticeOffset : offset(rng));
    const double tIn = t(rng);
    const double first = lattice.firstAtOrAfter(tIn);
    double tOut = tIn + length(rng);
    if (trial % 5 == 0) {  // end exactly on a lattice point: that point belongs to the next range
      tOut = lattice.point(first + static_cast<double>(trial % 3));
      if (!(tOut > tIn)) tOut = lattice.point(first + 1.0);
      ++onPoint;
    }
    double next = -1e300;
    int visits = 0;
    ASSERT_TRUE(lattice.forEach(first, tOut, [&](double) {
      ++visits;
      return true;
    }, next));
    if (visits == 0) ++empty;
    ASSERT_EQ(next, lattice.firstAtOrAfter(tOut)) << tIn << " " << tOut << " " << lattice.offset();
    ASSERT_EQ(next - first, static_cast<double>(visits));
  }
  EXPECT_GT(empty, 1000);
  EXPECT_GT(onPoint, 3000);
}

}  // namespace
}  // namespace vrf::render
