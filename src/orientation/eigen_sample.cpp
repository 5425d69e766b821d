#include "vrf/orientation/eigen_sample.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vrf::orientation {
namespace {

/// As in eigen_method.cpp: below this (relative to the largest row) two rows' cross product no
/// longer defines a direction (rank <= 1).
constexpr double kRankTolerance = 1e-9;

/// Row-major 3x3 in plain doubles: the compiler keeps it in registers.
struct Rows {
  double m[3][3];
};

/// Flips v so that its component of largest magnitude (the first of equal ones) is positive.
Vec3d signCanonical(double x, double y, double z) {
  const double ax = std::abs(x), ay = std::abs(y), az = std::abs(z);
  const double pick = (ay > ax) ? (az > ay ? z : y) : (az > ax ? z : x);
  return pick < 0.0 ? Vec3d(-x, -y, -z) : Vec3d(x, y, z);
}

/// Unit vector orthogonal to the three rows of `a` (nullOfRows of eigen_method.cpp): the longest
/// of the rows' three cross products for rank 2, the rank-1 fallback otherwise.
Vec3d nullOfRows(const Rows& a) {
  const auto& r = a.m;
  double bestX = 0.0, bestY = 0.0, bestZ = 0.0, bestSquared = -1.0;
  constexpr int kPairs[3][2] = {{0, 1}, {1, 2}, {0, 2}};
  for (const auto& pair : kPairs) {
    const double* p = r[pair[0]];
    const double* q = r[pair[1]];
    const double cx = p[1] * q[2] - p[2] * q[1];
    const double cy = p[2] * q[0] - p[0] * q[2];
    const double cz = p[0] * q[1] - p[1] * q[0];
    const double squared = cx * cx + cy * cy + cz * cz;
    if (squared > bestSquared) {
      bestX = cx, bestY = cy, bestZ = cz, bestSquared = squared;
    }
  }
  int rowIndex = 0;
  double rowSquared = -1.0;
  for (int i = 0; i < 3; ++i) {
    const double s = r[i][0] * r[i][0] + r[i][1] * r[i][1] + r[i][2] * r[i][2];
    if (s > rowSquared) rowIndex = i, rowSquared = s;
  }
  const double rowNorm = std::sqrt(rowSquared);
  const double bestNorm = std::sqrt(bestSquared);
  if (bestNorm > kRankTolerance * rowNorm * rowNorm) {
    const double inverse = 1.0 / bestNorm;
    return signCanonical(bestX * inverse, bestY * inverse, bestZ * inverse);
  }
  if (!(rowNorm > 0.0)) return Vec3d::UnitZ();
  // Rank 1: the null space is the plane orthogonal to the rows; the largest column projected on it.
  const Vec3d row = Vec3d(r[rowIndex][0], r[rowIndex][1], r[rowIndex][2]) / rowNorm;
  int colIndex = 0;
  double colSquared = -1.0;
  for (int c = 0; c < 3; ++c) {
    const double s = r[0][c] * r[0][c] + r[1][c] * r[1][c] + r[2][c] * r[2][c];
    if (s > colSquared) colIndex = c, colSquared = s;
  }
  const Vec3d column(r[0][colIndex], r[1][colIndex], r[2][colIndex]);
  Vec3d w = column - column.dot(row) * row;
  if (!(w.norm() > kRankTolerance * rowNorm)) w = row.unitOrthogonal();
  w.normalize();
  return signCanonical(w.x(), w.y(), w.z());
}

/// One Newton step on l^3 + q l + r, skipped at a repeated root (as in eigen_method.cpp).
double polishRoot(double l, double q, double r) {
  const double dp = 3.0 * l * l + q;
  if (std::abs(dp) < 1e-8) return l;
  return l - (l * l * l + q * l + r) / dp;
}

/// `a` - l I and its transpose.
void shifted(const Rows& a, double l, Rows& m, Rows& mT) {
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) {
      const double v = a.m[i][k] - (i == k ? l : 0.0);
      m.m[i][k] = v;
      mT.m[k][i] = v;
    }
}

}  // namespace

OrientationState eigenSampleState(const Mat3d& j, const EigenParams& params) {
  const double third = j.trace() / 3.0;
  Rows d;
  double squared = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) {
      d.m[i][k] = j(i, k) - (i == k ? third : 0.0);
      squared += d.m[i][k] * d.m[i][k];
    }
  const double devNorm = std::sqrt(squared);
  // ISO below the threshold (and for a zero or non-finite deviator): nothing else is needed.
  if (!(devNorm > 0.0) || !std::isfinite(devNorm) || !(devNorm >= params.epsJ * params.sRef))
    return OrientationState::iso();
  Rows a;
  const double inverse = 1.0 / devNorm;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) a.m[i][k] = d.m[i][k] * inverse;
  const auto& n = a.m;
  // Invariants of the unit deviator: Q = -tr(A^2)/2, R = -det A, Delta = (Q/3)^3 + (R/2)^2.
  const double trSquare = n[0][0] * n[0][0] + n[1][1] * n[1][1] + n[2][2] * n[2][2] +
                          2.0 * (n[0][1] * n[1][0] + n[0][2] * n[2][0] + n[1][2] * n[2][1]);
  const double q = -0.5 * trSquare;
  const double det = n[0][0] * (n[1][1] * n[2][2] - n[1][2] * n[2][1]) - n[0][1] * (n[1][0] * n[2][2] - n[1][2] * n[2][0]) +
                     n[0][2] * (n[1][0] * n[2][1] - n[1][1] * n[2][0]);
  const double r = -det;
  const double q3 = q / 3.0;
  const double delta = q3 * q3 * q3 + 0.25 * r * r;
  Rows m, mT;
  if (delta > 0.0) {
    // Cases 2 and 3: the real eigenvalue by Cardano's branch without cancellation.
    const double s = std::sqrt(delta);
    const double w = -0.5 * r - std::copysign(s, r);
    const double u = std::cbrt(w);
    const double lr = polishRoot(u - q / (3.0 * u), q, r);
    const double nu = std::sqrt(std::max(q + 0.75 * lr * lr, 0.0));
    shifted(a, lr, m, mT);
    const Vec3d axis = nullOfRows(m);
    const Vec3d normal = nullOfRows(mT);
    const double lambdaReal = lr * devNorm, nuScaled = nu * devNorm;
    const double w3 = nuScaled > 0.0 ? smoothstep(-params.tau, params.tau, lambdaReal / nuScaled) : (lambdaReal > 0.0 ? 1.0 : 0.0);
    return OrientationState::tumbling(axis, normal, w3, lr > 0.0 ? FlakeCase::Case3 : FlakeCase::Case2);
  }
  // Case 1: the smallest of three real eigenvalues. Of the trigonometric roots m cos(theta -
  // 2 pi k / 3), theta in [0, pi/3], k = 0 is the largest (>= m/2 > 0) and only k = 1, 2 can be
  // the smallest (they meet at theta = 0, where the polish step may order them either way).
  double smallest = 0.0;  // q >= 0 with Delta <= 0: nilpotent, all eigenvalues zero
  if (q < 0.0) {
    const double amplitude = 2.0 * std::sqrt(-q / 3.0);
    const double arg = std::clamp((1.5 * r / q) * std::sqrt(-3.0 / q), -1.0, 1.0);
    const double theta = std::acos(arg) / 3.0;
    const double l1 = polishRoot(amplitude * std::cos(theta - 2.0 * std::numbers::pi * 1 / 3.0), q, r);
    const double l2 = polishRoot(amplitude * std::cos(theta - 2.0 * std::numbers::pi * 2 / 3.0), q, r);
    smallest = std::min(l1, l2);
  }
  shifted(a, smallest, m, mT);
  return OrientationState::oriented(nullOfRows(mT), 1.0, FlakeCase::Case1);
}

}  // namespace vrf::orientation
