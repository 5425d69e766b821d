#pragma once
/// \file Real roots of the depressed cubic p(l) = l^3 + q l + r, the characteristic polynomial of a
/// traceless 3x3 matrix (docs/model.md §2.2), from arithmetic and square roots only. The per-sample
/// eigen state (eigen_sample.h) needs one root per sample: the trigonometric form's acos and two
/// cosines, or Cardano's cube root, were a third of its instructions in libm. Both functions here
/// end in Newton or Halley steps, so they return the root to round-off, as the forms they replace
/// (tests/orientation/cubic_roots_test.cpp checks them against cubics built from known roots).

#include <bit>
#include <cmath>
#include <cstdint>

namespace vrf::orientation {

/// One Newton step on l^3 + q l + r for a cubic of unit scale (|q|, |r| <= 1, as for a matrix of
/// unit Frobenius norm), skipped where p' is below 1e-8: at a repeated root the step would divide
/// by (almost) zero and move an accurate root.
inline double cubicNewtonStep(double l, double q, double r) {
  const double slope = 3.0 * l * l + q;
  if (std::abs(slope) < 1e-8) return l;
  return l - (l * l * l + q * l + r) / slope;
}

/// The smallest root of l^3 + q l + r when all three are real: q < 0 and
/// (q/3)^3 + (r/2)^2 <= 0, unit scale as for cubicNewtonStep.
///
/// With t = sqrt(-q/3) and l = 2 t y, the cubic becomes 4y^3 - 3y = x, x = -r / (2 t^3) in [-1, 1]
/// (Chebyshev's cos 3phi), whose smallest root is y = -1/2 - z with z in [0, 1/2] and
/// z^2 (6 + 4z) = 1 - x. So z = s h(s) with s = sqrt(1 - x) in [0, sqrt 2] and
/// h = 1/sqrt(6 + 4z) smooth and within [0.35, 0.41] (h(0) = 1/sqrt 6): a degree-4 polynomial in s
/// gives h, hence z, to a relative 1.2e-5 (a Chebyshev fit, coefficients below). The error of the
/// start relative to the distance to the middle root (which is 4 t z for small s) is then the
/// same 1.2e-5, and each Newton step on p squares it (the step's error factor p''/2p' is at most
/// 2 / that distance), so two steps reach round-off (< 1e-19 before rounding) at every x,
/// the nearly repeated root at x -> 1 included. It replaces acos plus two cosines and a sort.
inline double smallestOfThreeRealRoots(double q, double r) {
  const double t = std::sqrt(-q / 3.0);
  const double ratio = -r / (2.0 * t * t * t);
  const double x = ratio < -1.0 ? -1.0 : (ratio > 1.0 ? 1.0 : ratio);  // rounding can step outside
  const double s = std::sqrt(1.0 - x);
  // h(s) = z / s, fitted on Chebyshev nodes of [0, sqrt 2] to the exact z (Newton to round-off on
  // z^2 (6 + 4z) = s^2); worst relative error 1.13e-5.
  const double h = 0.40824370718299147 +
                   s * (-0.05538185824852504 + s * (0.017805340265002967 +
                                                    s * (-0.0056162409032294702 + s * 0.00097734841458164425)));
  const double start = -t * (1.0 + 2.0 * s * h);
  return cubicNewtonStep(cubicNewtonStep(start, q, r), q, r);
}

/// The real cube root of w, to round-off, without libm's cbrt (which normalises through frexp and
/// ldexp): a start from the bit pattern (the exponent divided by 3, the mantissa linearly; relative
/// error <= 5.9 %) and three Halley steps y <- y (y^3 + 2a) / (2 y^3 + a), each of which cubes the
/// relative error (5.9 % -> 1.3e-4 -> 1.2e-12 -> round-off). Zero, subnormal, huge and non-finite
/// arguments, where the bit start is not within 6 %, go to std::cbrt.
inline double cubeRoot(double w) {
  const double a = std::abs(w);
  if (!(a > 1e-300 && a < 1e300)) return std::cbrt(w);
  // The bits of a read as an integer are 2^52 (log2 a + 1023) to within the mantissa's linear
  // interpolation of log2; a third of that, plus two thirds of the bias, is a start for a^(1/3).
  constexpr std::uint64_t kTwoThirdsOfTheBias = 0x2AA0000000000000ull;
  double y = std::bit_cast<double>(std::bit_cast<std::uint64_t>(a) / 3u + kTwoThirdsOfTheBias);
  const double twiceA = 2.0 * a;
  for (int step = 0; step < 3; ++step) {
    const double cube = y * y * y;
    y *= (cube + twiceA) / (2.0 * cube + a);
  }
  return std::copysign(y, w);
}

}  // namespace vrf::orientation
