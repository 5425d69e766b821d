#pragma once
/// \file Eigen method (Hecht, Mucha & Turk 2010; docs/model.md §2): the long-time orientation of a
/// thin flake under a constant velocity gradient J (J_ij = du_i/dx_j).
///
/// Classification uses the deviator J_dev = J - (tr J / 3) I, scaled to unit Frobenius norm (same
/// eigenvectors; scale-free invariants):
///   case 1: three real eigenvalues     -> normal = LEFT eigenvector (of J^T) of the smallest one;
///   case 2: complex pair, real one < 0 -> normal = LEFT eigenvector of the real eigenvalue;
///   case 3: complex pair, real one > 0 -> tumbling axis = RIGHT eigenvector (of J) of the real one.
/// In cases 2 and 3 both the left and the right eigenvector of the real eigenvalue are returned,
/// for the blend of §2.6b. Two solvers: a closed form through the invariants Q, R and
/// Delta = (Q/3)^3 + (R/2)^2 (the renderer's path), and GSL's gsl_eigen_nonsymmv (reference).
/// Vectors are unit and sign-canonical: the component of largest magnitude is positive.

#include <algorithm>
#include <array>

#include "vrf/core/types.h"
#include "vrf/orientation/orientation_state.h"

namespace vrf::orientation {

/// Result of the eigen analysis of one velocity gradient.
struct EigenAnalysis {
  FlakeCase flakeCase = FlakeCase::Iso;  ///< Iso only when J_dev is exactly zero.
  std::array<double, 3> realEigenvalues{};  ///< Case 1: lambda1 >= lambda2 >= lambda3 of J_dev.
  double lambdaReal = 0.0;  ///< Cases 2, 3: the real eigenvalue of J_dev; case 1: lambda3.
  double mu = 0.0;          ///< Cases 2, 3: real part of the complex pair (= -lambdaReal / 2).
  double nu = 0.0;          ///< Cases 2, 3: imaginary part (> 0) of the complex pair.
  Vec3d normal = Vec3d::Zero();  ///< Left eigenvector: of lambda3 (case 1) or of lambdaReal (cases 2, 3).
  Vec3d axis = Vec3d::Zero();    ///< Right eigenvector of lambdaReal (cases 2, 3); zero in case 1.
  double devNorm = 0.0;     ///< |J_dev|_F.
  double q = 0.0;           ///< Q = -tr(Jn^2)/2 of Jn = J_dev / |J_dev|_F.
  double r = 0.0;           ///< R = -det(Jn).
  double delta = 0.0;       ///< (Q/3)^3 + (R/2)^2 of Jn: < 0 case 1, > 0 cases 2/3.
};

/// Closed-form analysis through the invariants (docs/model.md §2.2); eigenvalues are polished by a
/// Newton step on the characteristic polynomial, eigenvectors are cross products of rows/columns
/// of J_dev - lambda I, with rank-1 fallbacks for repeated eigenvalues (e.g. simple shear gives
/// case 1 with normal y^, the flow's long-time limit).
EigenAnalysis analyzeClosedForm(const Mat3d& j);

/// The same analysis with GSL's nonsymmetric eigen solver (src/orientation/gsl_eigen.cpp).
/// Throws InternalError if GSL fails. Thread-safe (per-thread workspaces).
EigenAnalysis analyzeGsl(const Mat3d& j);

/// Degeneracy handling of the eigen method (docs/model.md §2.6).
struct EigenParams {
  double epsJ = 1e-6;  ///< ISO where |J_dev|_F < epsJ * sRef (§2.6a).
  double sRef = 1.0;   ///< Strain-rate scale (default in the pipeline: max |J_dev|_F over the data).
  double tau = 0.05;   ///< Blend width: w3 = smoothstep(-tau, tau, lambdaReal / nu) (§2.6b); 0 = hard switch.
};

/// Hermite smoothstep: 0 below e0, 1 above e1, 3t^2 - 2t^3 between.
inline double smoothstep(double e0, double e1, double x) {
  if (!(e1 > e0)) return x < e0 ? 0.0 : 1.0;
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

/// Orientation state from an analysis: ISO below the threshold, ORIENTED in case 1, and in the
/// complex cases the blend w3 TUMBLING(axis) + (1 - w3) ORIENTED(normal).
inline OrientationState eigenState(const EigenAnalysis& e, const EigenParams& p) {
  if (e.flakeCase == FlakeCase::Iso || !(e.devNorm >= p.epsJ * p.sRef)) return OrientationState::iso();
  if (e.flakeCase == FlakeCase::Case1) return OrientationState::oriented(e.normal, 1.0, FlakeCase::Case1);
  const double w3 = e.nu > 0.0 ? smoothstep(-p.tau, p.tau, e.lambdaReal / e.nu) : (e.lambdaReal > 0.0 ? 1.0 : 0.0);
  return OrientationState::tumbling(e.axis, e.normal, w3, e.flakeCase);
}

/// Flips `v` so that its component of largest magnitude is positive (a flake is a line element).
inline Vec3d canonicalSign(const Vec3d& v) {
  Eigen::Index k = 0;
  v.cwiseAbs().maxCoeff(&k);
  return v[k] < 0.0 ? Vec3d(-v) : v;
}

}  // namespace vrf::orientation
