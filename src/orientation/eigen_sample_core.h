#pragma once
// The per-sample eigen state (eigen_sample.h) as inline code, compiled twice: for baseline
// x86-64 in eigen_sample.cpp and with AVX2 and FMA in eigen_sample_avx2.cpp, chosen at run time.
// Everything here has internal linkage (the anonymous namespace), so neither translation unit can
// lend the other an out-of-line copy built for the wrong instruction set.

#include <algorithm>
#include <cmath>
#include <limits>

#include "vrf/orientation/cubic_roots.h"
#include "vrf/orientation/eigen_method.h"
#include "vrf/orientation/orientation_state.h"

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

/// The unit right (`left` false) or left null vector of M = D - l I, for an eigenvalue l of
/// the deviator D (scale `squared` = |D|_F^2), from the cofactor matrix C of M. For M of rank 2,
/// C = k a w^T with M a = 0 and w^T M = 0: every row of C is a right null vector (row i is the
/// cross product of the other two rows of M) and every column a left null vector (the cross
/// product of two columns). So both eigenvectors come from one set of 9 products, where
/// nullOfRows (eigen_method.cpp) forms three cross products of M's rows for one and three of its
/// columns for the other; the longest row (column) of C is the longest cross product it picks.
/// Its rank test compares that length with the square of M's largest row; here with
/// |M|_F^2 = |D|_F^2 + 3 l^2 (D traceless), within a factor 3 of it and free. Below it, M has
/// rank <= 1 and the fallback decides.
struct NullVectors {
  double c[9];  // C row-major
  double mSquared;

  NullVectors(const double (&d)[9], double l, double squared) {
    const double m00 = d[0] - l, m01 = d[1], m02 = d[2];
    const double m10 = d[3], m11 = d[4] - l, m12 = d[5];
    const double m20 = d[6], m21 = d[7], m22 = d[8] - l;
    c[0] = m11 * m22 - m12 * m21;
    c[1] = m12 * m20 - m10 * m22;
    c[2] = m10 * m21 - m11 * m20;
    c[3] = m02 * m21 - m01 * m22;
    c[4] = m00 * m22 - m02 * m20;
    c[5] = m01 * m20 - m00 * m21;
    c[6] = m01 * m12 - m02 * m11;
    c[7] = m02 * m10 - m00 * m12;
    c[8] = m00 * m11 - m01 * m10;
    mSquared = squared + 3.0 * l * l;
  }

  /// The unit vector (x, y, z) / sqrt(length2), sign-canonical.
  static Vec3d unit(double x, double y, double z, double length2) {
    const double ax = std::abs(x), ay = std::abs(y), az = std::abs(z);
    const double pick = (ay > ax) ? (az > ay ? z : y) : (az > ax ? z : x);
    const double inverse = std::copysign(1.0 / std::sqrt(length2), pick);
    return Vec3d(x * inverse, y * inverse, z * inverse);
  }

  /// Left null vector: the longest column of C.
  Vec3d left(const double (&d)[9], double l) const {
    const double s0 = c[0] * c[0] + c[3] * c[3] + c[6] * c[6];
    const double s1 = c[1] * c[1] + c[4] * c[4] + c[7] * c[7];
    const double s2 = c[2] * c[2] + c[5] * c[5] + c[8] * c[8];
    const int k = s2 > (s1 > s0 ? s1 : s0) ? 2 : (s1 > s0 ? 1 : 0);
    const double best = k == 2 ? s2 : (k == 1 ? s1 : s0);
    if (!(best > kRankTolerance * kRankTolerance * mSquared * mSquared)) [[unlikely]]
      return rankOneNullVector(shifted(d, l, true));
    return unit(c[k], c[k + 3], c[k + 6], best);
  }

  /// Right null vector: the longest row of C.
  Vec3d right(const double (&d)[9], double l) const {
    const double s0 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    const double s1 = c[3] * c[3] + c[4] * c[4] + c[5] * c[5];
    const double s2 = c[6] * c[6] + c[7] * c[7] + c[8] * c[8];
    const int i = s2 > (s1 > s0 ? s1 : s0) ? 2 : (s1 > s0 ? 1 : 0);
    const double best = i == 2 ? s2 : (i == 1 ? s1 : s0);
    if (!(best > kRankTolerance * kRankTolerance * mSquared * mSquared)) [[unlikely]]
      return rankOneNullVector(shifted(d, l, false));
    return unit(c[3 * i], c[3 * i + 1], c[3 * i + 2], best);
  }

  /// D - l I (rows) or its transpose, for the rank-1 fallback.
  static Rows shifted(const double (&d)[9], double l, bool transpose) {
    Rows m;
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) (transpose ? m.m[k][i] : m.m[i][k]) = d[3 * i + k] - (i == k ? l : 0.0);
    return m;
  }
};

/// The state from the 9 entries of J, row-major (docs/model.md §2.2, §2.6). The invariants are
/// those of the unit deviator A = D / |D|_F (the scale the tolerances of cubic_roots.h and of the
/// rank test are set for), formed and rounded exactly as analyzeClosedForm forms them: where
/// Delta is 0 up to round-off (exactly repeated eigenvalues, as at some nodes of analytic flows)
/// the rounding decides the case, and any other order of operations flips some of those nodes
/// (eigen_node_toy's image by 0.06). The null vectors are taken from D itself (they do not
/// depend on the scale), with the eigenvalue scaled back.
inline OrientationState stateFromEntries(const double (&j)[9], const EigenParams& params) {
  const double third = (j[0] + j[4] + j[8]) / 3.0;
  const double d[9] = {j[0] - third, j[1], j[2], j[3], j[4] - third, j[5], j[6], j[7], j[8] - third};
  const double squared = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + d[3] * d[3] + d[4] * d[4] + d[5] * d[5] +
                         d[6] * d[6] + d[7] * d[7] + d[8] * d[8];
  const double devNorm = std::sqrt(squared);
  // ISO below the threshold (and for a zero or non-finite deviator): nothing else is needed.
  if (!(devNorm > 0.0) || !(devNorm >= params.epsJ * params.sRef) || !(devNorm <= std::numeric_limits<double>::max()))
    return OrientationState::iso();
  const double inverse = 1.0 / devNorm;
  double n[3][3];
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) n[i][k] = d[3 * i + k] * inverse;
  // Invariants: Q = -tr(A^2)/2, R = -det A, Delta = (Q/3)^3 + (R/2)^2.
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
    const double l = lr * devNorm;
    const NullVectors vectors(d, l, squared);
    // lambda_r / nu is scale-free: the ratio for A is that for J_dev.
    const double w3 = nu > 0.0 ? smoothstep(-params.tau, params.tau, lr / nu) : (lr > 0.0 ? 1.0 : 0.0);
    return OrientationState::tumbling(vectors.right(d, l), vectors.left(d, l), w3,
                                      lr > 0.0 ? FlakeCase::Case3 : FlakeCase::Case2);
  }
  // Case 1: the left eigenvector of the smallest of three real eigenvalues. q >= 0 with
  // Delta <= 0 means a nilpotent deviator: all eigenvalues zero.
  const double l = q < 0.0 ? smallestOfThreeRealRoots(q, r) * devNorm : 0.0;
  return OrientationState::oriented(NullVectors(d, l, squared).left(d, l), 1.0, FlakeCase::Case1);
}

}  // namespace
}  // namespace vrf::orientation
