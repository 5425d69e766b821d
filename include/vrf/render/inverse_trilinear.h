#pragma once
/// \file Inverse of the trilinear isoparametric map of a hex: the parametric point xi in [0,1]^3
/// whose image is a given physical point. Newton's method on x(xi) - p = 0 with the map Jacobian;
/// the tolerances are named here and cited by the tests.

#include <array>
#include <cmath>

#include "vrf/core/types.h"
#include "vrf/field/hex_shape.h"

namespace vrf::render {

/// Newton stops when the parametric step is below this (xi is dimensionless, cells are [0,1]^3).
inline constexpr double kInverseMapTolerance = 1e-10;
/// Newton gives up after this many iterations (warm-started samples converge in 1-3).
inline constexpr int kInverseMapMaxIterations = 20;
/// Iterates are kept within [-kInverseMapMargin, 1 + kInverseMapMargin] so a wild step on a
/// strongly curved cell cannot leave the map's well-behaved region.
inline constexpr double kInverseMapMargin = 0.25;

/// Solves x(xi) = p for xi, starting from `xi` (a warm start: the previous sample's value).
/// Returns the number of iterations used, or -1 if Newton did not converge (xi then holds the
/// last iterate). The result is clamped to [0,1]^3: callers only ask for points inside the cell.
inline int inverseTrilinear(const std::array<Vec3d, 8>& nodes, const Vec3d& p, Vec3d& xi) {
  for (int iteration = 1; iteration <= kInverseMapMaxIterations; ++iteration) {
    const std::array<double, 8> n = field::hexShape(xi);
    Vec3d x = Vec3d::Zero();
    for (std::size_t i = 0; i < 8; ++i) x += n[i] * nodes[i];
    const Mat3d jacobian = field::hexParametricGradient(nodes, field::hexShapeDerivatives(xi));
    // Cramer's rule through the adjugate: a valid cell has det > 0 everywhere inside.
    const Vec3d c0 = jacobian.col(0), c1 = jacobian.col(1), c2 = jacobian.col(2);
    const Vec3d r0 = c1.cross(c2), r1 = c2.cross(c0), r2 = c0.cross(c1);
    const double det = c0.dot(r0);
    if (!(std::abs(det) > 0.0)) return -1;
    const Vec3d residual = x - p;
    const Vec3d step = Vec3d(r0.dot(residual), r1.dot(residual), r2.dot(residual)) / det;
    if (!step.allFinite()) return -1;
    xi = (xi - step).cwiseMax(-kInverseMapMargin).cwiseMin(1.0 + kInverseMapMargin);
    if (step.cwiseAbs().maxCoeff() < kInverseMapTolerance) {
      xi = xi.cwiseMax(0.0).cwiseMin(1.0);
      return iteration;
    }
  }
  xi = xi.cwiseMax(0.0).cwiseMin(1.0);
  return -1;
}

}  // namespace vrf::render
