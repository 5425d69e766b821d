// Angular responses of orientation states (docs/model.md §2.4, §3.3): closed forms, the energy
// consistency of §2.4 (every state averages to the isotropic value over the sphere), the glossy
// constants, and the reference-direction switch of the eigen-method intensities.
#include "vrf/orientation/orientation_state.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace vrf::orientation {
namespace {

/// Mean of f(d) over a Fibonacci lattice of `count` unit directions (equal-area points).
template <typename F>
double sphereMean(int count, F f) {
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  double sum = 0.0;
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / count;
    const double r = std::sqrt(1.0 - z * z);
    sum += f(Vec3d(r * std::cos(golden * i), r * std::sin(golden * i), z));
  }
  return sum / count;
}

std::array<OrientationState, 4> someStates() {
  const Vec3d n = Vec3d(0.3, -0.5, 0.8).normalized();
  const Vec3d a = Vec3d(-0.6, 0.2, 0.4).normalized();
  return {OrientationState::oriented(n, 1.0), OrientationState::tumbling(a, n, 1.0, FlakeCase::Case3),
          OrientationState::iso(), OrientationState::tumbling(a, n, 0.3, FlakeCase::Case2)};
}

TEST(OrientationState, ResponseClosedForms) {
  const Vec3d d = Vec3d(1, 2, 2) / 3.0;
  EXPECT_DOUBLE_EQ(response(OrientationState::oriented(Vec3d::UnitZ(), 1.0), d), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(response(OrientationState::oriented(-Vec3d::UnitZ(), 1.0), d), 2.0 / 3.0);  // two-sided
  EXPECT_NEAR(response(OrientationState::tumbling(Vec3d::UnitZ(), Vec3d::Zero(), 1.0, FlakeCase::Case3), d),
              2.0 / std::numbers::pi * std::sqrt(1.0 - 4.0 / 9.0), 1e-15);
  EXPECT_EQ(response(OrientationState::iso(), d), 0.5);
  // ORIENTED(n, c): c |n.d| + (1 - c)/2.
  EXPECT_DOUBLE_EQ(response(OrientationState::oriented(Vec3d::UnitZ(), 0.25), d), 0.25 * 2.0 / 3.0 + 0.75 * 0.5);
}

TEST(OrientationState, EveryStateAveragesToOneHalfOverTheSphere) {
  for (const OrientationState& s : someStates())
    EXPECT_NEAR(sphereMean(200000, [&](const Vec3d& d) { return response(s, d); }), 0.5, 2e-6);
}

TEST(OrientationState, GlossyConstantsAndSphereMeans) {
  EXPECT_NEAR(GlossyLobe(1.0).tumblingScale, 2.0 / std::numbers::pi, 1e-15);
  EXPECT_NEAR(GlossyLobe(2.0).tumblingScale, 0.5, 1e-15);
  EXPECT_NEAR(GlossyLobe(20.0).isoValue, 1.0 / 21.0, 1e-15);
  for (double p : {1.0, 2.0, 7.5, 20.0}) {
    const GlossyLobe lobe(p);
    // The tumbling constant is the circle mean of |cos|^p.
    double circle = 0.0;
    const int steps = 20000;
    for (int k = 0; k < steps; ++k) circle += std::pow(std::abs(std::cos(2 * std::numbers::pi * (k + 0.5) / steps)), p);
    EXPECT_NEAR(lobe.tumblingScale, circle / steps, 1e-8) << p;  // midpoint rule; kink of |cos| at p = 1
    for (const OrientationState& s : someStates())
      EXPECT_NEAR(sphereMean(100000, [&](const Vec3d& d) { return glossyResponse(s, d, lobe); }), 1.0 / (p + 1.0), 2e-5)
          << "p=" << p;
  }
  // p = 1 reduces to the plain response.
  const Vec3d d = Vec3d(0.2, -0.4, 0.7).normalized();
  for (const OrientationState& s : someStates()) EXPECT_NEAR(glossyResponse(s, d, GlossyLobe(1.0)), response(s, d), 1e-15);
}

TEST(OrientationState, TumblingIntensityUsesTheSelectedDirection) {
  const Vec3d axis = Vec3d::UnitZ();
  const Vec3d l = Vec3d::UnitX();
  const Vec3d v = Vec3d::UnitZ();
  // Light: alpha = 90 deg -> A 2/pi. Half vector h = (1, 0, 1)/sqrt2: alpha = 45 deg.
  EXPECT_NEAR(tumblingIntensity(axis, l, v, ReferenceDirection::Light, 3.0), 3.0 * 2.0 / std::numbers::pi, 1e-15);
  EXPECT_NEAR(tumblingIntensity(axis, l, v, ReferenceDirection::Half, 3.0), 3.0 * 2.0 / std::numbers::pi * std::sqrt(0.5),
              1e-15);
  EXPECT_NEAR(stableIntensity(axis, l, v, ReferenceDirection::Half, 2.0), 2.0 * std::sqrt(0.5), 1e-15);
  EXPECT_EQ(stableIntensity(axis, l, v, ReferenceDirection::Light, 2.0), 0.0);
  // Headlight (l = v): both choices coincide.
  const Vec3d head = Vec3d(0.6, 0, 0.8);
  EXPECT_NEAR(tumblingIntensity(axis, head, head, ReferenceDirection::Light),
              tumblingIntensity(axis, head, head, ReferenceDirection::Half), 1e-15);
  // Light exactly behind the sample: h undefined, falls back to l.
  EXPECT_EQ(referenceDirection(ReferenceDirection::Half, l, -l), l);
  // A blended state's intensity is A P(d).
  const OrientationState s = OrientationState::tumbling(axis, Vec3d::UnitX(), 0.25, FlakeCase::Case2);
  EXPECT_NEAR(flakeIntensity(s, l, v, ReferenceDirection::Light, 2.0),
              2.0 * (0.75 * 1.0 + 0.25 * 2.0 / std::numbers::pi), 1e-15);
}

}  // namespace
}  // namespace vrf::orientation
