#include "vrf/orientation/eigen_sample.h"

#include <algorithm>
#include <cmath>

#include "vrf/orientation/cubic_roots.h"

namespace vrf::orientation {
namespace {

/// As in eigen_method.cpp: below this (relative to the size of the matrix) two rows' cross product
/// no longer defines a direction (rank <= 1).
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

/// Unit vector orthogonal to the rows of `a` when they span one direction only (a repeated
/// eigenvalue; the rank-1 branch of nullOfRows in eigen_method.cpp): the largest column projected
/// on the plane orthogonal to the rows. For simple shear this is the direction the flake normal
/// drifts to for ever (docs/model.md §2.2). Rare: only the exactly or nearly repeated roots get here.
Vec3d rankOneNullVector(const Rows& a) {
  const auto& r = a.m;
  int rowIndex = 0;
  double rowSquared = -1.0;
  for (int i = 0; i < 3; ++i) {
    const double s = r[i][0] * r[i][0] + r[i][1] * r[i][1] + r[i][2] * r[i][2];
    if (s > rowSquared) rowIndex = i, rowSquared = s;
  }
  const double rowNorm = std::sqrt(rowSquared);
  if (!(rowNorm > 0.0)) return Vec3d::UnitZ();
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

/// The cofactor matrix C of M = A - l I at an eigenvalue l of A, with the squared norms of its rows
/// and columns. For M of rank 2, C = k a w^T with M a = 0 and w^T M = 0: every row of C is a
/// right null vector (row i of C is the cross product of the other two rows of M) and every
/// column a left null vector (the cross product of two columns of M). So both eigenvectors come
/// from one set of 9 products, where nullOfRows (eigen_method.cpp) forms three cross products of
/// M's rows for one and three of its columns for the other. The longest row (column) is the
/// longest cross product nullOfRows picks.
struct Cofactors {
  double c[3][3];
  double rowSquared[3];
  double columnSquared[3];

  explicit Cofactors(const Rows& a, double l) {
    const double m00 = a.m[0][0] - l, m01 = a.m[0][1], m02 = a.m[0][2];
    const double m10 = a.m[1][0], m11 = a.m[1][1] - l, m12 = a.m[1][2];
    const double m20 = a.m[2][0], m21 = a.m[2][1], m22 = a.m[2][2] - l;
    c[0][0] = m11 * m22 - m12 * m21;
    c[0][1] = m12 * m20 - m10 * m22;
    c[0][2] = m10 * m21 - m11 * m20;
    c[1][0] = m02 * m21 - m01 * m22;
    c[1][1] = m00 * m22 - m02 * m20;
    c[1][2] = m01 * m20 - m00 * m21;
    c[2][0] = m01 * m12 - m02 * m11;
    c[2][1] = m02 * m10 - m00 * m12;
    c[2][2] = m00 * m11 - m01 * m10;
    double squares[3][3];
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) squares[i][k] = c[i][k] * c[i][k];
    for (int i = 0; i < 3; ++i) {
      rowSquared[i] = squares[i][0] + squares[i][1] + squares[i][2];
      columnSquared[i] = squares[0][i] + squares[1][i] + squares[2][i];
    }
  }
};

/// Index of the largest of three values (the first of equal ones), by selects rather than branches.
int largestOf(const double (&v)[3]) {
  const int first = v[1] > v[0] ? 1 : 0;
  return v[2] > v[first] ? 2 : first;
}

/// `a` - l I, for the rank-1 fallback (rows) and its transpose (columns).
Rows shifted(const Rows& a, double l, bool transpose) {
  Rows m;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) {
      const double v = a.m[i][k] - (i == k ? l : 0.0);
      (transpose ? m.m[k][i] : m.m[i][k]) = v;
    }
  return m;
}

/// The unit right (`left` false) or left null vector of A - l I from its cofactors. The rank test
/// of nullOfRows compares the longest cross product with the square of M's largest row; here with
/// |M|_F^2 = |A|_F^2 - 2 l tr A + 3 l^2 = 1 + 3 l^2 (A traceless, unit norm), which lies within a
/// factor 3 of it, for free. Below it, M has rank <= 1 and the fallback decides.
Vec3d nullVector(const Cofactors& cof, const Rows& a, double l, bool left) {
  const double scale = 1.0 + 3.0 * l * l;
  const double tolerance = kRankTolerance * kRankTolerance * scale * scale;
  if (left) {
    const int k = largestOf(cof.columnSquared);
    const double squared = cof.columnSquared[k];
    if (!(squared > tolerance)) return rankOneNullVector(shifted(a, l, true));
    const double inverse = 1.0 / std::sqrt(squared);
    return signCanonical(cof.c[0][k] * inverse, cof.c[1][k] * inverse, cof.c[2][k] * inverse);
  }
  const int i = largestOf(cof.rowSquared);
  const double squared = cof.rowSquared[i];
  if (!(squared > tolerance)) return rankOneNullVector(shifted(a, l, false));
  const double inverse = 1.0 / std::sqrt(squared);
  return signCanonical(cof.c[i][0] * inverse, cof.c[i][1] * inverse, cof.c[i][2] * inverse);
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
  if (delta > 0.0) {
    // Cases 2 and 3: the real eigenvalue by Cardano's branch without cancellation, then both of
    // its eigenvectors from one cofactor matrix.
    const double s = std::sqrt(delta);
    const double w = -0.5 * r - std::copysign(s, r);
    const double u = cubeRoot(w);
    const double lr = cubicNewtonStep(u - q / (3.0 * u), q, r);
    const double nu = std::sqrt(std::max(q + 0.75 * lr * lr, 0.0));
    const Cofactors cofactors(a, lr);
    const Vec3d axis = nullVector(cofactors, a, lr, false);
    const Vec3d normal = nullVector(cofactors, a, lr, true);
    // lambda_r / nu is scale-free: the ratio of the unit deviator's values is that of J_dev's.
    const double w3 = nu > 0.0 ? smoothstep(-params.tau, params.tau, lr / nu) : (lr > 0.0 ? 1.0 : 0.0);
    return OrientationState::tumbling(axis, normal, w3, lr > 0.0 ? FlakeCase::Case3 : FlakeCase::Case2);
  }
  // Case 1: the left eigenvector of the smallest of three real eigenvalues. q >= 0 with
  // Delta <= 0 means a nilpotent deviator: all eigenvalues zero.
  const double smallest = q < 0.0 ? smallestOfThreeRealRoots(q, r) : 0.0;
  const Cofactors cofactors(a, smallest);
  return OrientationState::oriented(nullVector(cofactors, a, smallest, true), 1.0, FlakeCase::Case1);
}

}  // namespace vrf::orientation
