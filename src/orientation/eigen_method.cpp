#include "vrf/orientation/eigen_method.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "eigen_common.h"

namespace vrf::orientation {
namespace {

/// Below this (relative to the largest row) the cross product of two rows no longer defines a
/// direction: the matrix has rank <= 1 (a repeated eigenvalue).
constexpr double kRankTolerance = 1e-9;

/// Unit vector orthogonal to every row of `a` (a right null vector). For rank 2 it is the largest
/// of the three row cross products. For rank 1 (rows all along one direction r) the null space is
/// the plane r-perp; we take the largest column projected onto it, which for a nilpotent J - lambda I
/// (simple shear) is the direction the flake normal drifts to for ever.
Vec3d nullOfRows(const Mat3d& a) {
  const std::array<Vec3d, 3> rows{a.row(0).transpose(), a.row(1).transpose(), a.row(2).transpose()};
  Vec3d best = Vec3d::Zero();
  double bestNorm = -1.0;
  for (auto [i, k] : {std::pair{0, 1}, std::pair{1, 2}, std::pair{0, 2}}) {
    const Vec3d c = rows[static_cast<std::size_t>(i)].cross(rows[static_cast<std::size_t>(k)]);
    const double n = c.norm();
    if (n > bestNorm) {
      best = c;
      bestNorm = n;
    }
  }
  Eigen::Index rowIndex = 0;
  const double rowNorm = std::sqrt(a.rowwise().squaredNorm().maxCoeff(&rowIndex));
  if (bestNorm > kRankTolerance * rowNorm * rowNorm) return canonicalSign(best / bestNorm);
  if (!(rowNorm > 0.0)) return Vec3d::UnitZ();  // rank 0 cannot happen for a nonzero traceless J
  const Vec3d r = a.row(rowIndex).transpose() / rowNorm;
  Eigen::Index colIndex = 0;
  a.colwise().squaredNorm().maxCoeff(&colIndex);
  Vec3d w = a.col(colIndex) - a.col(colIndex).dot(r) * r;
  if (!(w.norm() > kRankTolerance * rowNorm)) w = r.unitOrthogonal();
  return canonicalSign(w.normalized());
}

/// One Newton step on the characteristic polynomial p(l) = l^3 + Q l + R of a traceless matrix
/// (skipped at a repeated root, where p' ~ 0 and the step would not help).
double polishRoot(double l, double q, double r) {
  const double dp = 3.0 * l * l + q;
  if (std::abs(dp) < 1e-8) return l;
  return l - (l * l * l + q * l + r) / dp;
}

/// Case 1: three real eigenvalues (trigonometric form) and the left eigenvector of the smallest.
void realCase(const Mat3d& jn, EigenAnalysis& e) {
  std::array<double, 3> l{0.0, 0.0, 0.0};
  if (e.q < 0.0) {  // q >= 0 with delta <= 0 means q = r = 0: nilpotent, all eigenvalues zero
    const double m = 2.0 * std::sqrt(-e.q / 3.0);
    const double arg = std::clamp((1.5 * e.r / e.q) * std::sqrt(-3.0 / e.q), -1.0, 1.0);
    const double theta = std::acos(arg) / 3.0;
    for (int k = 0; k < 3; ++k)
      l[static_cast<std::size_t>(k)] = polishRoot(m * std::cos(theta - 2.0 * std::numbers::pi * k / 3.0), e.q, e.r);
  }
  std::sort(l.begin(), l.end(), std::greater<>());
  const Mat3d m = jn - l[2] * Mat3d::Identity();
  e.flakeCase = FlakeCase::Case1;
  e.normal = nullOfRows(m.transpose());
  for (std::size_t k = 0; k < 3; ++k) e.realEigenvalues[k] = l[k] * e.devNorm;
  e.lambdaReal = e.realEigenvalues[2];
}

/// Cases 2 and 3: the real eigenvalue by Cardano (the branch without cancellation), the pair's
/// imaginary part, and both eigenvectors of the real eigenvalue.
void complexCase(const Mat3d& jn, EigenAnalysis& e) {
  const double s = std::sqrt(e.delta);
  const double w = -0.5 * e.r - std::copysign(s, e.r);  // |w| = |r|/2 + s: no cancellation
  const double u = std::cbrt(w);
  const double lr = polishRoot(u - e.q / (3.0 * u), e.q, e.r);  // u v = -Q/3
  const double nu = std::sqrt(std::max(e.q + 0.75 * lr * lr, 0.0));
  const Mat3d m = jn - lr * Mat3d::Identity();
  e.flakeCase = lr > 0.0 ? FlakeCase::Case3 : FlakeCase::Case2;
  e.axis = nullOfRows(m);
  e.normal = nullOfRows(m.transpose());
  e.lambdaReal = lr * e.devNorm;
  e.mu = -0.5 * e.lambdaReal;
  e.nu = nu * e.devNorm;
}

}  // namespace

EigenAnalysis analyzeClosedForm(const Mat3d& j) {
  EigenAnalysis e;
  Mat3d jn;
  if (!detail::scaledDeviator(j, e, jn)) return e;
  if (e.delta > 0.0)
    complexCase(jn, e);
  else
    realCase(jn, e);
  return e;
}

}  // namespace vrf::orientation
