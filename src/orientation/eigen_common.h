#pragma once
// Pieces shared by the two eigen solvers (closed form and GSL): the scaled deviator and its
// invariants, so both paths classify exactly the same matrix.

#include "vrf/orientation/eigen_method.h"

namespace vrf::orientation::detail {

/// J_dev / |J_dev|_F with its invariants filled into `e` (devNorm, q, r, delta). Returns false
/// (and leaves e.flakeCase = Iso) when J_dev is zero or not finite.
inline bool scaledDeviator(const Mat3d& j, EigenAnalysis& e, Mat3d& jn) {
  Mat3d jd = j;
  jd.diagonal().array() -= j.trace() / 3.0;
  e.devNorm = jd.norm();
  if (!(e.devNorm > 0.0) || !std::isfinite(e.devNorm)) {
    e.devNorm = std::isfinite(e.devNorm) ? e.devNorm : 0.0;
    return false;
  }
  jn = jd / e.devNorm;
  e.q = -0.5 * (jn * jn).trace();
  e.r = -jn.determinant();
  const double q3 = e.q / 3.0;
  e.delta = q3 * q3 * q3 + 0.25 * e.r * e.r;
  return true;
}

}  // namespace vrf::orientation::detail
