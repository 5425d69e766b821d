#pragma once
/// \file Tensor method (Barth & Burns 2007; docs/model.md §1): flake normal
/// n = 2 D u^ - 2 (u^.D u^) u^ = 2 (I - u^u^T) D u^, |n| = shear rate across the streamline,
/// with the degenerate-case handling of §1.2: ISO where |u| <= eps_u U_ref, otherwise
/// ORIENTED(n/|n|, c) with confidence c = |n|^2 / (|n|^2 + s0^2).

#include <cmath>

#include "vrf/core/types.h"
#include "vrf/orientation/orientation_state.h"

namespace vrf::orientation {

/// Parameters of the tensor method (scales are in the data's units).
struct TensorParams {
  double epsU = 1e-8;  ///< ISO where |u| <= epsU * uRef.
  double uRef = 1.0;   ///< Velocity scale (default in the pipeline: max |u| over the data).
  double s0 = 0.0;     ///< Alignment shear rate (default in the pipeline: 1e-3 max |n| over the data); 0 = raw formula.
};

/// Default s0 as a fraction of max |n| over the data (§1.2).
inline constexpr double kDefaultS0Fraction = 1e-3;

/// The raw (unnormalised) tensor-method normal n = 2 D u^ - (u^ . 2 D u^) u^ for a unit flow
/// direction u^.
inline Vec3d tensorNormalOfDirection(const Mat3d& j, const Vec3d& uh) {
  // 2 D u^ = J u^ + J^T u^ without forming D.
  const Vec3d twoDu = j * uh + j.transpose() * uh;
  return twoDu - uh.dot(twoDu) * uh;
}

/// The raw (unnormalised) tensor-method normal for the velocity `u`; zero for u = 0.
inline Vec3d tensorNormal(const Mat3d& j, const Vec3d& u) {
  const double speed = u.norm();
  if (!(speed > 0.0)) return Vec3d::Zero();
  return tensorNormalOfDirection(j, u / speed);
}

/// Orientation state of the tensor method at a point with gradient `j` and velocity `u`.
inline OrientationState tensorState(const Mat3d& j, const Vec3d& u, const TensorParams& p) {
  // Per sample in the renderer: one norm of u and one of n, shared by the tests and the results.
  const double speed = u.norm();
  if (!(speed > p.epsU * p.uRef) || !(speed > 0.0)) return OrientationState::iso();
  const Vec3d n = tensorNormalOfDirection(j, u * (1.0 / speed));
  const double n2 = n.squaredNorm();
  if (!(n2 > 0.0)) return OrientationState::iso();
  const double c = n2 / (n2 + p.s0 * p.s0);
  return OrientationState::oriented(n * (1.0 / std::sqrt(n2)), c, FlakeCase::Case1);
}

/// The tensor method's ORIENTED(n, c) from float data, for the renderer's float sample path: J
/// (row-major, 9 floats) and u (3 floats) as interpolated from the float node data, the normal
/// formed in float (the data carry no more than float precision). One square root for |u| and one
/// for |n|. False where the state is ISO (no flow, or a normal of zero length).
inline bool tensorNormalFromFloats(const float* j, const float* u, const TensorParams& p, Vec3f& normal,
                                   double& confidence) {
  const float speed = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  if (!(static_cast<double>(speed) > p.epsU * p.uRef) || !(speed > 0.0f)) return false;
  const float inverseSpeed = 1.0f / speed;
  const float h0 = u[0] * inverseSpeed, h1 = u[1] * inverseSpeed, h2 = u[2] * inverseSpeed;
  // 2 D u^ = (J + J^T) u^, row by row.
  const float d0 = (j[0] + j[0]) * h0 + (j[1] + j[3]) * h1 + (j[2] + j[6]) * h2;
  const float d1 = (j[3] + j[1]) * h0 + (j[4] + j[4]) * h1 + (j[5] + j[7]) * h2;
  const float d2 = (j[6] + j[2]) * h0 + (j[7] + j[5]) * h1 + (j[8] + j[8]) * h2;
  const float along = h0 * d0 + h1 * d1 + h2 * d2;
  const float n0 = d0 - along * h0, n1 = d1 - along * h1, n2 = d2 - along * h2;
  const double squared = static_cast<double>(n0 * n0 + n1 * n1 + n2 * n2);
  if (!(squared > 0.0)) return false;
  confidence = squared / (squared + p.s0 * p.s0);
  const auto scale = static_cast<float>(1.0 / std::sqrt(squared));
  normal = Vec3f(n0 * scale, n1 * scale, n2 * scale);
  return true;
}

/// tensorState for the renderer's float sample path (tensorNormalFromFloats, widened).
inline OrientationState tensorStateFromFloats(const float* j, const float* u, const TensorParams& p) {
  Vec3f normal;
  double confidence = 0.0;
  if (!tensorNormalFromFloats(j, u, p, normal, confidence)) return OrientationState::iso();
  return OrientationState::oriented(normal.cast<double>(), confidence, FlakeCase::Case1);
}

}  // namespace vrf::orientation
