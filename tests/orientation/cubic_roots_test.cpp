// The roots of l^3 + q l + r that the per-sample eigen state takes from cubic_roots.h, against
// references from outside that code: bisection in long double on cubics built from known roots,
// and libm's cbrt.
#include "vrf/orientation/cubic_roots.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace vrf::orientation {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

/// The smallest root of l^3 + q l + r (three real roots, q < 0) by bisection in long double on
/// [-2t, -t], t = sqrt(-q/3), where p changes sign from <= 0 to >= 0 (docs of cubic_roots.h).
long double referenceSmallestRoot(double q, double r) {
  const long double t = std::sqrt(-static_cast<long double>(q) / 3.0L);
  long double lo = -2.0L * t, hi = -t;
  const auto p = [&](long double l) { return (l * l + q) * l + r; };
  for (int i = 0; i < 200 && lo < hi; ++i) {
    const long double mid = 0.5L * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (p(mid) < 0.0L ? lo : hi) = mid;
  }
  return 0.5L * (lo + hi);
}

/// What a backward-stable double method can promise for a root l of the double cubic: the rounding
/// of p near l (a few eps of its terms) divided by the slope there, plus a few ulp of l.
double rootTolerance(double l, double q, double r) {
  const double terms = std::abs(l * l * l) + std::abs(q * l) + std::abs(r);
  const double slope = std::abs(3.0 * l * l + q);
  return 8.0 * kEps * terms / slope + 4.0 * kEps * std::abs(l);
}

TEST(CubicRoots, SmallestOfThreeRealRootsOverTheWholeRangeOfTheChebyshevArgument) {
  // t = 1 (q = -3) and x = -r/2 swept over [-1, 1], densely near x = 1 where the two smaller roots meet.
  double worstRelative = 0.0;
  for (int i = 0; i <= 20000; ++i) {
    const double x = i <= 10000 ? -1.0 + 2.0 * i / 10000.0 : 1.0 - std::pow(10.0, -1.0 - 14.0 * (i - 10000) / 10000.0);
    const double q = -3.0, r = -2.0 * x;
    const double l = smallestOfThreeRealRoots(q, r);
    const auto reference = static_cast<double>(referenceSmallestRoot(q, r));
    if (3.0 * reference * reference + q > 1e-6)  // a slope below this: repeated roots, tested below
      worstRelative = std::max(worstRelative, std::abs(l - reference) / rootTolerance(reference, q, r));
    ASSERT_LE(l, -1.0 + 1e-7) << x;  // the smallest root is 2t y with y in [-1, -1/2]
    ASSERT_GE(l, -2.0 - 1e-15) << x;
  }
  EXPECT_LE(worstRelative, 0.25);  // measured 0.07-0.09 of that bound
}

TEST(CubicRoots, SmallestOfThreeRealRootsOfCubicsWithKnownRoots) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  double worstRelative = 0.0;
  int compared = 0;
  for (int trial = 0; trial < 100000; ++trial) {
    // Roots a, b, c = -a - b (traceless), of the size of a unit-norm matrix's eigenvalues.
    const double a = uniform(rng), b = trial % 4 == 0 ? a + std::pow(10.0, -8.0 * std::abs(uniform(rng))) : uniform(rng);
    const double c = -a - b;
    const double q = a * b + b * c + c * a, r = -a * b * c;
    if (!(q < 0.0) || (q / 3.0) * (q / 3.0) * (q / 3.0) + 0.25 * r * r > 0.0) continue;  // rounding made a pair complex
    const double l = smallestOfThreeRealRoots(q, r);
    const auto reference = static_cast<double>(referenceSmallestRoot(q, r));
    EXPECT_NEAR(l, std::min({a, b, c}), 1e-7) << trial;  // the root of the cubic before rounding q, r
    if (std::abs(3.0 * reference * reference + q) > 1e-6) {
      worstRelative = std::max(worstRelative, std::abs(l - reference) / rootTolerance(reference, q, r));
      ++compared;
    }
  }
  EXPECT_GT(compared, 80000);
  EXPECT_LE(worstRelative, 0.25);  // measured 0.07-0.09 of that bound
}

TEST(CubicRoots, RepeatedSmallestRoot) {
  // (l + 1/2)^2 (l - 1) = l^3 - 3/4 l - 1/4: the double root at -1/2 (x = 1 exactly), and the
  // simple smallest root of (l + 1)(l - 1/2)^2 = l^3 - 3/4 l + 1/4 (x = -1).
  EXPECT_NEAR(smallestOfThreeRealRoots(-0.75, -0.25), -0.5, 1e-15);
  EXPECT_NEAR(smallestOfThreeRealRoots(-0.75, 0.25), -1.0, 1e-15);
  // Scaled: roots -2s, s, s and -s, -s, 2s.
  for (double scale : {1e-3, 0.1, 0.7}) {
    EXPECT_NEAR(smallestOfThreeRealRoots(-3.0 * scale * scale, 2.0 * scale * scale * scale), -2.0 * scale, 1e-15) << scale;
    EXPECT_NEAR(smallestOfThreeRealRoots(-3.0 * scale * scale, -2.0 * scale * scale * scale), -scale, 1e-8 * scale) << scale;
  }
}

TEST(CubicRoots, CubeRootAgreesWithLibmOverAllDecades) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> exponent(-299.0, 299.0);
  double worstUlps = 0.0;
  for (int trial = 0; trial < 200000; ++trial) {
    const double w = (trial % 2 ? -1.0 : 1.0) * std::pow(10.0, exponent(rng));
    const double expected = std::cbrt(w);
    worstUlps = std::max(worstUlps, std::abs(cubeRoot(w) - expected) / (kEps * std::abs(expected)));
  }
  EXPECT_LE(worstUlps, 4.0);  // measured 2.98: the roundings of the last Halley step
  EXPECT_NEAR(cubeRoot(27.0), 3.0, 4.0 * kEps);
  EXPECT_NEAR(cubeRoot(-0.125), -0.5, 2.0 * kEps);
  // Outside the bit start's range: libm.
  EXPECT_EQ(cubeRoot(0.0), 0.0);
  EXPECT_EQ(cubeRoot(-1e-310), std::cbrt(-1e-310));
  EXPECT_EQ(cubeRoot(1e305), std::cbrt(1e305));
  EXPECT_EQ(cubeRoot(std::numeric_limits<double>::infinity()), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(cubeRoot(std::numeric_limits<double>::quiet_NaN())));
}

}  // namespace
}  // namespace vrf::orientation
