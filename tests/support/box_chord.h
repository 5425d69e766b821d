#pragma once
// The chord of a ray through the cube [-1, 1]^3 by the slab test, written here for the tests
// that check renders against closed forms (analytic_image_test, volume_renderer_test), so the
// expected optical depth never comes from the traversal or clip code under test.

#include <algorithm>
#include <cmath>

#include "vrf/core/types.h"

namespace vrf::test {

struct BoxChord {
  double enter = 0.0, exit = 0.0;  ///< Ray parameters; exit <= enter when the ray misses.
};

/// The part of the ray origin + t·direction, t >= 0, inside [-1, 1]^3: the slab test.
inline BoxChord chordThroughUnitBox(const Vec3d& origin, const Vec3d& direction) {
  double t0 = 0.0, t1 = 1e300;
  for (int a = 0; a < 3; ++a) {
    if (direction[a] == 0.0) {
      if (std::abs(origin[a]) > 1.0) return {};
      continue;
    }
    const double ta = (-1.0 - origin[a]) / direction[a], tb = (1.0 - origin[a]) / direction[a];
    t0 = std::max(t0, std::min(ta, tb));
    t1 = std::min(t1, std::max(ta, tb));
  }
  return {t0, t1};
}

}  // namespace vrf::test
