#pragma once
/// \file The flake orientation at a point and its angular responses (docs/model.md §2.4, §3.3).
///
/// A state is a blend of the three pure states ORIENTED(n) (flakes share the normal n),
/// TUMBLING(a) (flakes spin about the axis a, normal uniformly on the circle perpendicular to a)
/// and ISO (isotropic), with weights wOriented + wTumbling + wIso = 1. ORIENTED(n, c) of the tensor
/// method is {c, 0, 1-c}; the eigen method's complex-case blend is {1-w3, w3, 0}.
/// Everything here is inline and branch-light: the renderer calls it per sample.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "vrf/core/types.h"

namespace vrf::orientation {

/// Eigen-method class of a point (docs/model.md §2.2); also the value stored in `vrf_case`.
/// The tensor method uses Iso and Case1 (= oriented) only.
enum class FlakeCase : std::uint8_t {
  Iso = 0,    ///< Degenerate (J or u ~ 0): isotropic flakes.
  Case1 = 1,  ///< Three real eigenvalues: fixed normal.
  Case2 = 2,  ///< Complex pair, real eigenvalue < 0: fixed normal.
  Case3 = 3,  ///< Complex pair, real eigenvalue > 0: tumbling about the axis.
};

/// Orientation state at a point: a blend of ORIENTED(normal), TUMBLING(axis) and ISO.
struct OrientationState {
  Vec3d normal = Vec3d::Zero();  ///< Unit flake normal (sign irrelevant); zero when none.
  Vec3d axis = Vec3d::Zero();    ///< Unit tumbling axis (sign irrelevant); zero when none.
  double wOriented = 0.0;        ///< Weight of ORIENTED(normal).
  double wTumbling = 0.0;        ///< Weight of TUMBLING(axis).
  double wIso = 1.0;             ///< Weight of ISO.
  FlakeCase flakeCase = FlakeCase::Iso;  ///< Class the state came from (for output and statistics).

  /// ISO.
  static OrientationState iso() { return {}; }
  /// ORIENTED(n, c): confidence c in [0, 1], the rest isotropic (tensor method, §1.2).
  static OrientationState oriented(const Vec3d& n, double confidence, FlakeCase flakeCase = FlakeCase::Case1) {
    OrientationState s;
    s.normal = n;
    s.wOriented = confidence;
    s.wIso = 1.0 - confidence;
    s.flakeCase = flakeCase;
    return s;
  }
  /// Blend of TUMBLING(a) with weight w3 and ORIENTED(n) with weight 1 - w3 (eigen method, §2.6b).
  static OrientationState tumbling(const Vec3d& a, const Vec3d& n, double w3, FlakeCase flakeCase) {
    OrientationState s;
    s.axis = a;
    s.normal = n;
    s.wTumbling = w3;
    s.wOriented = 1.0 - w3;
    s.wIso = 0.0;
    s.flakeCase = flakeCase;
    return s;
  }
};

/// Angular response P(d) = orientation average of |n.d| for unit d (§3.3):
/// ORIENTED |n.d|, TUMBLING (2/pi) sqrt(1 - (a.d)^2), ISO 1/2, blended by the weights.
inline double response(const OrientationState& s, const Vec3d& d) {
  // The tumbling term only where it has weight (never for the tensor method): it costs a sqrt.
  double value = s.wOriented * std::abs(s.normal.dot(d));
  if (s.wTumbling != 0.0) {
    const double ad = s.axis.dot(d);
    value += s.wTumbling * (std::numbers::inv_pi * 2.0 * std::sqrt(std::max(0.0, 1.0 - ad * ad)));
  }
  return value + s.wIso * 0.5;
}

/// The constants of a glossy lobe |n.d|^p, computed once per render (no tgamma per sample).
struct GlossyLobe {
  double p = 1.0;              ///< Exponent.
  double tumblingScale = 0.0;  ///< c_p = Gamma((p+1)/2) / (sqrt(pi) Gamma(p/2+1)): circle mean of |cos|^p.
  double isoValue = 0.5;       ///< 1/(p+1): sphere mean of |cos|^p.
  unsigned wholeExponent = 1;  ///< p when it is a whole number in [1, 64] (repeated squaring), else 0.

  /// Lobe of exponent p > 0.
  explicit GlossyLobe(double exponent)
      : p(exponent),
        tumblingScale(std::exp(std::lgamma(0.5 * (exponent + 1.0)) - std::lgamma(0.5 * exponent + 1.0)) /
                      std::sqrt(std::numbers::pi)),
        isoValue(1.0 / (exponent + 1.0)),
        wholeExponent(exponent >= 1.0 && exponent <= 64.0 && exponent == std::floor(exponent)
                          ? static_cast<unsigned>(exponent)
                          : 0u) {}
};

/// x^n by repeated squaring (exact up to the roundings of the products).
inline double wholePower(double x, unsigned n) {
  double result = 1.0, base = x;
  while (n != 0) {
    if (n & 1u) result *= base;
    base *= base;
    n >>= 1u;
  }
  return result;
}

/// x^p (x >= 0) for the lobe's exponent: repeated squaring when p is a small whole number,
/// std::pow otherwise, decided once when the lobe was made (per sample, the test would cost a
/// floor() call on targets without SSE4.1).
inline double lobePower(double x, const GlossyLobe& lobe) {
  return lobe.wholeExponent != 0 ? wholePower(x, lobe.wholeExponent) : std::pow(x, lobe.p);
}

/// Glossy response P_p(d) = orientation average of |n.d|^p (§3.3):
/// ORIENTED |n.d|^p, TUMBLING c_p (1 - (a.d)^2)^(p/2), ISO 1/(p+1).
inline double glossyResponse(const OrientationState& s, const Vec3d& d, const GlossyLobe& lobe) {
  // Only evaluate the terms whose weight is non-zero: pow() dominates the per-sample cost, and
  // integer exponents (the default p = 20) use exact repeated squaring instead.
  double value = s.wIso * lobe.isoValue;
  if (s.wOriented != 0.0) value += s.wOriented * lobePower(std::abs(s.normal.dot(d)), lobe);
  if (s.wTumbling != 0.0) {
    const double ad = s.axis.dot(d);
    const double sin2 = std::max(0.0, 1.0 - ad * ad);
    value += s.wTumbling * lobe.tumblingScale * lobePower(std::sqrt(sin2), lobe);
  }
  return value;
}

/// Which direction d enters the eigen-method intensities (§2.4): the light vector l (diffuse
/// flake) or the half vector h = normalize(l + v) (mirror-like flake, the default).
enum class ReferenceDirection { Light, Half };

/// The reference direction d for light vector `l` and view vector `v` (both unit, pointing away
/// from the sample). For l = -v (light exactly behind) the half vector is undefined: returns l.
inline Vec3d referenceDirection(ReferenceDirection which, const Vec3d& l, const Vec3d& v) {
  if (which == ReferenceDirection::Light) return l;
  const Vec3d h = l + v;
  const double n = h.norm();
  return n > 1e-12 ? Vec3d(h / n) : l;
}

/// Tumbling intensity I_rot = A (2/pi) sin(alpha), cos(alpha) = |a.d| (§2.4), d from the switch.
inline double tumblingIntensity(const Vec3d& axis, const Vec3d& l, const Vec3d& v, ReferenceDirection which,
                                double a = 1.0) {
  const double ad = axis.dot(referenceDirection(which, l, v));
  return a * std::numbers::inv_pi * 2.0 * std::sqrt(std::max(0.0, 1.0 - ad * ad));
}

/// Stable-flake intensity I = A |n.d| (§2.4), d from the switch.
inline double stableIntensity(const Vec3d& normal, const Vec3d& l, const Vec3d& v, ReferenceDirection which,
                              double a = 1.0) {
  return a * std::abs(normal.dot(referenceDirection(which, l, v)));
}

/// Intensity of a blended state, A P(d) with d from the switch: the weighted sum of the stable,
/// tumbling and isotropic intensities.
inline double flakeIntensity(const OrientationState& s, const Vec3d& l, const Vec3d& v, ReferenceDirection which,
                             double a = 1.0) {
  return a * response(s, referenceDirection(which, l, v));
}

}  // namespace vrf::orientation
