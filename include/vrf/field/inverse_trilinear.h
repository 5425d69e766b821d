#pragma once
/// \file Inverse of the trilinear isoparametric map of a hex: the parametric point xi in [0,1]^3
/// whose image is a given physical point. Newton's method on x(xi) - p = 0 with the map Jacobian;
/// the tolerances are named here and cited by the tests.
///
/// The map is kept in monomial form x(r,s,t) = a0 + a1 r + a2 s + a3 t + a4 rs + a5 rt + a6 st
/// + a7 rst, built once per cell interval: one Newton iteration then costs a few vector
/// multiply-adds instead of evaluating eight shape functions and their derivatives.

#include <array>
#include <cmath>
#include <limits>

#include "vrf/core/types.h"

namespace vrf::field {

/// Newton stops when the parametric step is below this (xi is dimensionless, cells are [0,1]^3).
inline constexpr double kInverseMapTolerance = 1e-10;
/// Newton gives up after this many iterations (predicted starts converge in 1-3).
inline constexpr int kInverseMapMaxIterations = 20;
/// The renderer's per-sample stopping rule for the chord iteration (TrilinearMap::refine): the
/// parametric error left is below this. Node coordinates are float, so they place a point only to
/// 6e-8 of its coordinates' magnitude, which for any cell not touching the origin is more than
/// 1e-7 of the cell: the geometry itself is not defined more finely.
inline constexpr double kSampleLocationTolerance = 1e-7;
/// Chord iterations before refine() hands over to full Newton.
inline constexpr int kChordMaxIterations = 6;
/// Iterates are kept within [-kInverseMapMargin, 1 + kInverseMapMargin] so a wild step on a
/// strongly curved cell cannot leave the map's well-behaved region.
inline constexpr double kInverseMapMargin = 0.25;

/// The trilinear map of one hex (nodes in VTK_HEXAHEDRON order) in monomial form.
class TrilinearMap {
 public:
  /// A map to be assigned before use (the renderer's per-ray cell sampler holds one).
  TrilinearMap() = default;

  explicit TrilinearMap(const std::array<Vec3d, 8>& x)
      : a0_(x[0]),
        a1_(x[1] - x[0]),
        a2_(x[3] - x[0]),
        a3_(x[4] - x[0]),
        a4_(x[2] - x[1] - x[3] + x[0]),
        a5_(x[5] - x[1] - x[4] + x[0]),
        a6_(x[7] - x[3] - x[4] + x[0]),
        a7_(x[6] - x[2] - x[5] - x[7] + x[1] + x[3] + x[4] - x[0]) {}

  /// x(xi).
  Vec3d point(const Vec3d& xi) const {
    const double r = xi.x(), s = xi.y(), t = xi.z();
    return a0_ + r * a1_ + s * a2_ + t * a3_ + (r * s) * a4_ + (r * t) * a5_ + (s * t) * a6_ + (r * s * t) * a7_;
  }

  /// dx/dxi at xi (column a = derivative along xi_a).
  Mat3d jacobian(const Vec3d& xi) const {
    const double r = xi.x(), s = xi.y(), t = xi.z();
    Mat3d j;
    j.col(0) = a1_ + s * a4_ + t * a5_ + (s * t) * a7_;
    j.col(1) = a2_ + r * a4_ + t * a6_ + (r * t) * a7_;
    j.col(2) = a3_ + r * a5_ + s * a6_ + (r * s) * a7_;
    return j;
  }

  /// (dx/dxi)^-1 at xi by the adjugate; false (inverse untouched) where the map is singular.
  bool inverseJacobian(const Vec3d& xi, Mat3d& inverse) const {
    Vec3d r0, r1, r2;
    const double det = adjugateRows(xi, r0, r1, r2);
    if (!(std::abs(det) > 0.0)) return false;
    const double scale = 1.0 / det;
    inverse.row(0) = scale * r0.transpose();
    inverse.row(1) = scale * r1.transpose();
    inverse.row(2) = scale * r2.transpose();
    return inverse.allFinite();
  }

  /// Chord (simplified Newton) iteration for x(xi) = p with a fixed approximate inverse Jacobian,
  /// from the start value in `xi`: each step costs one map evaluation and a 3x3 product instead of
  /// a Jacobian and its inverse. It converges linearly with the rate q = |I - inverse·dx/dxi|,
  /// small when `inverse` comes from a nearby point of a mildly curved cell. It stops once a step
  /// is below `tolerance`; while every step at least halves the previous one (q <= 1/2), the
  /// error left is at most q/(1 - q) <= 1 times that step. Returns the iterations used, or -1 (xi
  /// unspecified) when a step fails to halve the previous one or kChordMaxIterations pass: the
  /// caller should then use solve(). On success xi is clamped to [0,1]^3.
  ///
  /// (Estimating q from the ratio of the last two steps and stopping one step earlier was tried:
  /// the estimate runs low when the first step still carries the start's affine error, and the
  /// test of this function caught errors of 1-4x the tolerance.)
  int refine(const Vec3d& p, Vec3d& xi, const Mat3d& inverse, double tolerance) const {
    double previous = std::numeric_limits<double>::infinity();
    for (int iteration = 1; iteration <= kChordMaxIterations; ++iteration) {
      const Vec3d step = inverse * (point(xi) - p);
      const double size = step.cwiseAbs().maxCoeff();
      if (!(size <= 0.5 * previous)) return -1;  // also catches NaN
      xi -= step;
      if (size < tolerance) {
        xi = xi.cwiseMax(0.0).cwiseMin(1.0);
        return iteration;
      }
      previous = size;
    }
    return -1;
  }

  /// Solves x(xi) = p by Newton from the start value in `xi`. Returns the iterations used, or -1
  /// if Newton did not converge (xi then holds the clamped last iterate). The result is clamped to
  /// [0,1]^3: callers only ask for points inside the cell.
  int solve(const Vec3d& p, Vec3d& xi) const {
    for (int iteration = 1; iteration <= kInverseMapMaxIterations; ++iteration) {
      // Cramer's rule through the adjugate: a valid cell has det > 0 everywhere inside.
      Vec3d r0, r1, r2;
      const double det = adjugateRows(xi, r0, r1, r2);
      if (!(std::abs(det) > 0.0)) return -1;
      const Vec3d residual = point(xi) - p;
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

 private:
  /// Rows r0, r1, r2 of the adjugate of dx/dxi at xi (det · inverse); returns the determinant.
  double adjugateRows(const Vec3d& xi, Vec3d& r0, Vec3d& r1, Vec3d& r2) const {
    const Mat3d j = jacobian(xi);
    const Vec3d c0 = j.col(0), c1 = j.col(1), c2 = j.col(2);
    r0 = c1.cross(c2);
    r1 = c2.cross(c0);
    r2 = c0.cross(c1);
    return c0.dot(r0);
  }

  Vec3d a0_, a1_, a2_, a3_, a4_, a5_, a6_, a7_;
};

/// One-shot form: solves x(xi) = p for the hex with nodes `nodes`, starting from `xi`.
inline int inverseTrilinear(const std::array<Vec3d, 8>& nodes, const Vec3d& p, Vec3d& xi) {
  return TrilinearMap(nodes).solve(p, xi);
}

}  // namespace vrf::field
