#pragma once
/// \file The trilinear map of one hex in float, relative to its node 0, for the renderer's sample
/// path: 4-lane vectors (x, y, z, 0), so that one map evaluation is seven vector multiply-adds and
/// one chord step three more, on baseline x86-64 (SSE2) as on anything wider.
///
/// Why float is enough: the node coordinates are float already. Taken relative to node 0 (the
/// differences formed in double, then rounded once), every coefficient is of the cell's size h and
/// carries a relative error of 6e-8, so a residual is good to a few 1e-7 h and a parametric step to
/// a few 1e-7 times the cell's condition. That is well inside kFloatSampleLocationTolerance; where
/// a cell is so stretched or curved that it is not, the iterations below report failure and the
/// caller uses the double map (TrilinearMap).

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>

#include "vrf/field/inverse_trilinear.h"

namespace vrf::field {

/// Four float lanes: x, y, z and a fourth lane kept at zero.
using Lane4f = Eigen::Array4f;

/// The renderer's per-sample location tolerance on the float path: a parametric error below this.
/// It moves an interpolated value by at most 1e-5 of its variation across the cell, two orders below
/// what the sampling step itself leaves (docs/performance.md, "Float sample path"), and stays above
/// the float map's own noise for cells up to an aspect ratio of about 30.
inline constexpr float kFloatSampleLocationTolerance = 1e-5f;
/// Chord steps on the float path before it hands the point to the double map.
inline constexpr int kFloatChordMaxIterations = 6;

/// A 3x3 matrix as its three columns (lane 3 zero): M v = c0 v.x + c1 v.y + c2 v.z, three
/// broadcasts and multiply-adds.
struct Columns3f {
  Lane4f c0 = Lane4f::Zero(), c1 = Lane4f::Zero(), c2 = Lane4f::Zero();

  Lane4f apply(const Lane4f& v) const { return c0 * v[0] + c1 * v[1] + c2 * v[2]; }
};

/// The largest |lane| of the first three lanes (the fourth is zero by construction).
inline float maxAbs3(const Lane4f& v) { return v.abs().maxCoeff(); }

/// The trilinear map x(xi) - x_0 of one hex in monomial form, in float.
class FloatTrilinearMap {
 public:
  FloatTrilinearMap() = default;

  /// `local[i]` = node i minus node 0 (so local[0] is zero), VTK_HEXAHEDRON order.
  void assign(const std::array<Lane4f, 8>& local) {
    a1_ = local[1];
    a2_ = local[3];
    a3_ = local[4];
    a4_ = local[2] - local[1] - local[3];
    a5_ = local[5] - local[1] - local[4];
    a6_ = local[7] - local[3] - local[4];
    a7_ = local[6] - local[2] - local[5] - local[7] + local[1] + local[3] + local[4];
  }

  /// x(xi) - x_0.
  Lane4f point(const Lane4f& xi) const {
    const float r = xi[0], s = xi[1], t = xi[2];
    return a1_ * r + a2_ * s + a3_ * t + a4_ * (r * s) + a5_ * (r * t) + a6_ * (s * t) + a7_ * (r * s * t);
  }

  /// Half the second derivative of xi(t) along the straight line x(xi(t)) = p + t d through xi
  /// with tangent dxi/dt = `tangent`, given the inverse Jacobian there: x'' = 0 gives
  /// xi'' = -(dx/dxi)^-1 sum_ab (d2x/dxi_a dxi_b) xi'_a xi'_b, and the only second derivatives of a
  /// trilinear map are the mixed ones.
  Lane4f halfCurvature(const Lane4f& xi, const Lane4f& tangent, const Columns3f& inverse) const {
    const float r = xi[0], s = xi[1], t = xi[2];
    const float dr = tangent[0], ds = tangent[1], dt = tangent[2];
    const Lane4f mixed = (a4_ + a7_ * t) * (dr * ds) + (a5_ + a7_ * s) * (dr * dt) + (a6_ + a7_ * r) * (ds * dt);
    return -inverse.apply(mixed);
  }

  /// (dx/dxi)^-1 at xi by the adjugate; false where the map is singular or not finite there.
  bool inverseJacobian(const Lane4f& xi, Columns3f& inverse) const {
    const float r = xi[0], s = xi[1], t = xi[2];
    const Lane4f j0 = a1_ + a4_ * s + a5_ * t + a7_ * (s * t);
    const Lane4f j1 = a2_ + a4_ * r + a6_ * t + a7_ * (r * t);
    const Lane4f j2 = a3_ + a5_ * r + a6_ * s + a7_ * (r * s);
    // Rows of the adjugate: j1 x j2, j2 x j0, j0 x j1; the inverse's columns are their transposes.
    const float r00 = j1[1] * j2[2] - j1[2] * j2[1], r01 = j1[2] * j2[0] - j1[0] * j2[2],
                r02 = j1[0] * j2[1] - j1[1] * j2[0];
    const float r10 = j2[1] * j0[2] - j2[2] * j0[1], r11 = j2[2] * j0[0] - j2[0] * j0[2],
                r12 = j2[0] * j0[1] - j2[1] * j0[0];
    const float r20 = j0[1] * j1[2] - j0[2] * j1[1], r21 = j0[2] * j1[0] - j0[0] * j1[2],
                r22 = j0[0] * j1[1] - j0[1] * j1[0];
    const float det = j0[0] * r00 + j0[1] * r01 + j0[2] * r02;
    const float scale = 1.0f / det;
    // A zero, tiny or non-finite det gives a non-finite scale; a non-finite adjugate entry makes
    // det non-finite too, so this one test covers the matrix.
    if (!(std::abs(scale) > 0.0f && std::abs(scale) < std::numeric_limits<float>::infinity())) return false;
    inverse.c0 = Lane4f(r00, r10, r20, 0.0f) * scale;
    inverse.c1 = Lane4f(r01, r11, r21, 0.0f) * scale;
    inverse.c2 = Lane4f(r02, r12, r22, 0.0f) * scale;
    return true;
  }

  /// Chord iteration for x(xi) - x_0 = p from the start in `xi` with a fixed approximate inverse
  /// Jacobian, under the rule of TrilinearMap::refine: stop once a step is below `tolerance`
  /// (while every step at least halves the previous one the error left is at most that step);
  /// -1 when a step fails to halve the previous one or kFloatChordMaxIterations pass. On success
  /// xi is clamped to [0,1]^3 and the iterations used are returned.
  int refine(const Lane4f& p, Lane4f& xi, const Columns3f& inverse, float tolerance) const {
    float previous = std::numeric_limits<float>::infinity();
    for (int iteration = 1; iteration <= kFloatChordMaxIterations; ++iteration) {
      const Lane4f step = inverse.apply(point(xi) - p);
      const float size = maxAbs3(step);
      if (!(size <= 0.5f * previous)) return -1;  // also catches NaN
      xi -= step;
      if (size < tolerance) {
        xi = xi.max(0.0f).min(1.0f);
        return iteration;
      }
      previous = size;
    }
    return -1;
  }

  /// Newton for x(xi) - x_0 = p from the start in `xi` (iterates kept within the margin of
  /// TrilinearMap::solve), stopping once a step is below `tolerance`; leaves in `inverse` the
  /// inverse Jacobian of the last step, which is the chord inverse for points near the result.
  /// Returns the iterations used, or -1 (xi, inverse unspecified) if it did not converge. The
  /// result is not clamped: the caller may use it as an anchor on the cell's boundary.
  int solve(const Lane4f& p, Lane4f& xi, Columns3f& inverse, float tolerance) const {
    constexpr auto lower = static_cast<float>(-kInverseMapMargin);
    constexpr auto upper = static_cast<float>(1.0 + kInverseMapMargin);
    for (int iteration = 1; iteration <= kInverseMapMaxIterations; ++iteration) {
      if (!inverseJacobian(xi, inverse)) return -1;
      const Lane4f step = inverse.apply(point(xi) - p);
      const float size = maxAbs3(step);
      if (!(size < std::numeric_limits<float>::infinity())) return -1;
      xi = (xi - step).max(lower).min(upper);
      xi[3] = 0.0f;
      if (size < tolerance) return iteration;
    }
    return -1;
  }

 private:
  Lane4f a1_ = Lane4f::Zero(), a2_ = Lane4f::Zero(), a3_ = Lane4f::Zero(), a4_ = Lane4f::Zero(),
         a5_ = Lane4f::Zero(), a6_ = Lane4f::Zero(), a7_ = Lane4f::Zero();
};

}  // namespace vrf::field
