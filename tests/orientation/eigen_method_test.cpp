// Eigen method: the analytic cases of docs/model.md §2.3 and §4 (L1-L5, simple shear, Couette
// tilt, Burgers core, ABC and Taylor-vortex case fractions), degeneracy handling (§2.6), and the
// closed-form solver cross-checked against GSL on random matrices.
#include "vrf/orientation/eigen_method.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

namespace vrf::orientation {
namespace {

using Analyzer = EigenAnalysis (*)(const Mat3d&);

struct Solver {
  const char* name;
  Analyzer analyze;
};
const std::array<Solver, 2> kSolvers{{{"closed-form", analyzeClosedForm}, {"gsl", analyzeGsl}}};

/// |a.b| for unit vectors: 1 when they agree up to sign.
double alignment(const Vec3d& a, const Vec3d& b) { return std::abs(a.dot(b.normalized())); }

Mat3d matrix(std::initializer_list<double> rowMajor) {
  Mat3d m;
  auto it = rowMajor.begin();
  for (Eigen::Index r = 0; r < 3; ++r)
    for (Eigen::Index c = 0; c < 3; ++c) m(r, c) = *it++;
  return m;
}

Mat3d cylToCart(const Mat3d& jc, double theta) {
  Mat3d q;
  q << std::cos(theta), -std::sin(theta), 0.0, std::sin(theta), std::cos(theta), 0.0, 0.0, 0.0, 1.0;
  return q * jc * q.transpose();
}

TEST(EigenMethod, L1PureStrain) {
  for (const Solver& s : kSolvers) {
    const EigenAnalysis e = s.analyze(matrix({2, 0, 0, 0, -0.5, 0, 0, 0, -1.5}));
    EXPECT_EQ(e.flakeCase, FlakeCase::Case1) << s.name;
    EXPECT_NEAR(alignment(e.normal, Vec3d::UnitZ()), 1.0, 1e-12) << s.name;
    EXPECT_NEAR(e.realEigenvalues[0], 2.0, 1e-12) << s.name;
    EXPECT_NEAR(e.realEigenvalues[1], -0.5, 1e-12) << s.name;
    EXPECT_NEAR(e.realEigenvalues[2], -1.5, 1e-12) << s.name;
    EXPECT_EQ(e.axis, Vec3d::Zero());
  }
}

TEST(EigenMethod, L2SimpleShearGivesGradientDirection) {
  // Nilpotent (Q = R = 0): the closed form's rank-1 fallback returns y^, the true long-time limit.
  const EigenAnalysis e = analyzeClosedForm(matrix({0, 3, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(e.flakeCase, FlakeCase::Case1);
  EXPECT_NEAR(alignment(e.normal, Vec3d::UnitY()), 1.0, 1e-15);
  EXPECT_EQ(e.realEigenvalues, (std::array<double, 3>{0.0, 0.0, 0.0}));
}

TEST(EigenMethod, L3NonNormalNeedsLeftEigenvector) {
  // u = (x + 3y, -y, 0): planes y = const are material, so the normal is y^, not the right
  // eigenvector (3, -2, 0)/sqrt(13) of lambda = -1.
  for (const Solver& s : kSolvers) {
    const EigenAnalysis e = s.analyze(matrix({1, 3, 0, 0, -1, 0, 0, 0, 0}));
    EXPECT_EQ(e.flakeCase, FlakeCase::Case1) << s.name;
    EXPECT_NEAR(alignment(e.normal, Vec3d::UnitY()), 1.0, 1e-12) << s.name;
    EXPECT_LT(alignment(e.normal, Vec3d(3, -2, 0)), 0.6) << s.name;
    EXPECT_NEAR(e.realEigenvalues[0], 1.0, 1e-12);
    EXPECT_NEAR(e.realEigenvalues[1], 0.0, 1e-12);
    EXPECT_NEAR(e.realEigenvalues[2], -1.0, 1e-12);
  }
}

TEST(EigenMethod, L4StretchedAndCompressedVortex) {
  const auto l4 = [](double alpha, double omega) {
    return matrix({-alpha / 2, -omega, 0, omega, -alpha / 2, 0, 0, 0, alpha});
  };
  for (const Solver& s : kSolvers) {
    const EigenAnalysis stretched = s.analyze(l4(0.4, 1.0));
    EXPECT_EQ(stretched.flakeCase, FlakeCase::Case3) << s.name;
    EXPECT_NEAR(alignment(stretched.axis, Vec3d::UnitZ()), 1.0, 1e-12) << s.name;
    EXPECT_NEAR(stretched.lambdaReal, 0.4, 1e-12);
    EXPECT_NEAR(stretched.mu, -0.2, 1e-12);
    EXPECT_NEAR(stretched.nu, 1.0, 1e-12);
    const EigenAnalysis compressed = s.analyze(l4(-0.4, 1.0));
    EXPECT_EQ(compressed.flakeCase, FlakeCase::Case2) << s.name;
    EXPECT_NEAR(alignment(compressed.normal, Vec3d::UnitZ()), 1.0, 1e-12) << s.name;
  }
  // alpha = 0 is the knife edge (Re lambda = 0): the blend sits exactly half way.
  const OrientationState knife = eigenState(analyzeClosedForm(l4(0.0, 1.0)), EigenParams{});
  EXPECT_NEAR(knife.wTumbling, 0.5, 1e-12);
  EXPECT_NEAR(knife.wOriented, 0.5, 1e-12);
}

TEST(EigenMethod, L5NonNormalTumblingAxisIsRightEigenvector) {
  const Mat3d j = matrix({-0.3, -2, 1, 2, -0.3, 0, 0, 0, 0.6});
  for (const Solver& s : kSolvers) {
    const EigenAnalysis e = s.analyze(j);
    EXPECT_EQ(e.flakeCase, FlakeCase::Case3) << s.name;
    EXPECT_NEAR(e.lambdaReal, 0.6, 1e-12) << s.name;
    EXPECT_NEAR(e.mu, -0.3, 1e-12) << s.name;
    EXPECT_NEAR(e.nu, 2.0, 1e-12) << s.name;
    EXPECT_LT((e.axis - Vec3d(0.1702, 0.3783, 0.9099)).norm(), 1e-4) << s.name;
    EXPECT_LT((j * e.axis - 0.6 * e.axis).norm(), 1e-12) << s.name;
    // The left eigenvector of lambda_r (z^) is the wrong answer for the axis.
    EXPECT_NEAR(alignment(e.normal, Vec3d::UnitZ()), 1.0, 1e-12) << s.name;
  }
}

TEST(EigenMethod, ClosedFormAgreesWithGslOnRandomMatrices) {
  std::mt19937_64 rng(2024);
  std::normal_distribution<double> gauss(0.0, 1.0);
  int compared = 0, caseMismatch = 0, vectorMismatch = 0;
  std::array<int, 4> cases{};
  double worstVector = 0.0, worstEigen = 0.0;
  for (int trial = 0; trial < 12000; ++trial) {
    Mat3d j;
    for (Eigen::Index k = 0; k < 9; ++k) j(k / 3, k % 3) = gauss(rng);
    j *= std::exp(3.0 * gauss(rng));  // scales over many decades: the analysis is scale-free
    const EigenAnalysis a = analyzeClosedForm(j);
    const EigenAnalysis b = analyzeGsl(j);
    if (std::abs(a.delta) < 1e-4) continue;  // near Delta = 0 the case is decided by round-off
    ++compared;
    ++cases[static_cast<std::size_t>(a.flakeCase)];
    if (a.flakeCase != b.flakeCase) {
      ++caseMismatch;
      continue;
    }
    const double dn = 1.0 - alignment(a.normal, b.normal);
    const double da = a.flakeCase == FlakeCase::Case1 ? 0.0 : 1.0 - alignment(a.axis, b.axis);
    worstVector = std::max({worstVector, std::sqrt(2.0 * dn), std::sqrt(2.0 * da)});  // ~ angle
    if (dn > 0.5e-12 || da > 0.5e-12) ++vectorMismatch;  // |v - (+-w)| > 1e-6
    worstEigen = std::max(worstEigen, std::abs(a.lambdaReal - b.lambdaReal) / a.devNorm);
  }
  std::printf("compared %d (case1 %d, case2 %d, case3 %d), worst vector angle %.2e, worst eigenvalue %.2e\n",
              compared, cases[1], cases[2], cases[3], worstVector, worstEigen);
  EXPECT_GE(compared, 10000);
  EXPECT_GT(cases[1], 1000);
  EXPECT_GT(cases[2], 1000);
  EXPECT_GT(cases[3], 1000);
  EXPECT_EQ(caseMismatch, 0);
  EXPECT_EQ(vectorMismatch, 0);
  EXPECT_LT(worstEigen, 1e-10);
}

TEST(EigenMethod, TraceIsRemovedBeforeClassifying) {
  const Mat3d j = matrix({-0.3, -2, 1, 2, -0.3, 0, 0, 0, 0.6});
  const EigenAnalysis e = analyzeClosedForm(j + 0.7 * Mat3d::Identity());  // compressible part
  EXPECT_EQ(e.flakeCase, FlakeCase::Case3);
  EXPECT_NEAR(e.lambdaReal, 0.6, 1e-12);
}

TEST(EigenMethod, DegeneracyHandling) {
  EigenParams p;
  p.sRef = 2.0;
  p.epsJ = 1e-3;
  // (a) |J_dev| below eps_J S_ref, or J = 0 / a pure expansion: ISO.
  EXPECT_EQ(eigenState(analyzeClosedForm(Mat3d::Zero()), p).flakeCase, FlakeCase::Iso);
  EXPECT_EQ(eigenState(analyzeClosedForm(3.0 * Mat3d::Identity()), p).wIso, 1.0);
  const Mat3d tiny = 1e-4 * matrix({2, 0, 0, 0, -0.5, 0, 0, 0, -1.5});
  EXPECT_EQ(eigenState(analyzeClosedForm(tiny), p).flakeCase, FlakeCase::Iso);
  EXPECT_EQ(eigenState(analyzeClosedForm(100.0 * tiny), p).flakeCase, FlakeCase::Case1);
  // (b) w3 = smoothstep(-tau, tau, lambda_r / nu) across Re lambda = 0.
  for (double ratio : {-0.2, -0.05, -0.02, 0.0, 0.02, 0.05, 0.2}) {
    const Mat3d j = matrix({-ratio / 2, -1, 0, 1, -ratio / 2, 0, 0, 0, ratio});
    const EigenAnalysis e = analyzeClosedForm(j);
    const OrientationState s = eigenState(e, p);
    const double t = std::clamp((ratio + 0.05) / 0.1, 0.0, 1.0);  // nu = 1, lambda_r = ratio
    EXPECT_NEAR(e.lambdaReal / e.nu, ratio, 1e-12);
    EXPECT_NEAR(s.wTumbling, t * t * (3 - 2 * t), 1e-12) << ratio;
    EXPECT_NEAR(s.wOriented + s.wTumbling, 1.0, 1e-15);
    EXPECT_NEAR(alignment(s.axis, Vec3d::UnitZ()), 1.0, 1e-12);
    EXPECT_NEAR(alignment(s.normal, Vec3d::UnitZ()), 1.0, 1e-12);
  }
}

// ----------------------------------------------------------------------------- analytic flows

struct Couette {
  double r1 = 0.875, r2 = 1.0, omega1 = 1.0, omega2 = 0.0;
  double a() const { return (omega2 * r2 * r2 - omega1 * r1 * r1) / (r2 * r2 - r1 * r1); }
  double b() const { return (omega1 - omega2) * r1 * r1 * r2 * r2 / (r2 * r2 - r1 * r1); }
  Mat3d j(const Vec3d& x) const {
    const double r2_ = x.x() * x.x() + x.y() * x.y(), r4 = r2_ * r2_;
    const double bb = b(), aa = a();
    return matrix({2 * bb * x.x() * x.y() / r4, -aa + bb * (x.y() * x.y() - x.x() * x.x()) / r4, 0,
                   aa + bb * (x.y() * x.y() - x.x() * x.x()) / r4, -2 * bb * x.x() * x.y() / r4, 0, 0, 0, 0});
  }
};

TEST(EigenMethod, CouetteTiltMatchesFormula) {
  // §2.6: n ~ r^ + tan(phi) theta^ with tan(phi) = sqrt((B/r^2 + A)/(B/r^2 - A)).
  const Couette c;
  const std::array<std::pair<double, double>, 4> expectedDegrees{{{0.875, 20.0}, {0.9, 18.0}, {0.9375, 14.2}, {0.97, 9.9}}};
  for (const auto& [r, degrees] : expectedDegrees) {
    const double theta = 0.4;
    const Vec3d x(r * std::cos(theta), r * std::sin(theta), 0.3);
    for (const Solver& s : kSolvers) {
      const EigenAnalysis e = s.analyze(c.j(x));
      ASSERT_EQ(e.flakeCase, FlakeCase::Case1) << r;
      const Vec3d radial(std::cos(theta), std::sin(theta), 0.0);
      const double tilt = std::acos(std::min(1.0, alignment(e.normal, radial)));
      const double bound = c.b() / (r * r);
      const double predicted = std::atan(std::sqrt((bound + c.a()) / (bound - c.a())));
      EXPECT_NEAR(tilt, predicted, 1e-9) << s.name << " r=" << r;
      EXPECT_NEAR(tilt * 180.0 / std::numbers::pi, degrees, 0.05) << s.name << " r=" << r;
      EXPECT_NEAR(e.normal.z(), 0.0, 1e-12);
    }
  }
}

TEST(EigenMethod, BurgersCoreTumblesAboutTheAxis) {
  const double alpha = 0.5, gamma = 2.0 * std::numbers::pi, delta = 1.0;
  const auto jAt = [&](double r, double theta) {
    const double e = std::exp(-r * r / (delta * delta));
    const double ut = gamma / (2 * std::numbers::pi * r) * (1 - e);
    const double utp = gamma / (2 * std::numbers::pi) * (-(1 - e) / (r * r) + 2 * e / (delta * delta));
    return cylToCart(matrix({-alpha / 2, -ut / r, 0, utp, -alpha / 2, 0, 0, 0, alpha}), theta);
  };
  for (double r : {0.2, 0.6, 1.0, 1.1, 1.12, 1.125, 1.15, 1.5, 3.0}) {
    for (const Solver& s : kSolvers) {
      const EigenAnalysis e = s.analyze(jAt(r, 1.3));
      if (r < 1.12091 * delta) {
        EXPECT_EQ(e.flakeCase, FlakeCase::Case3) << s.name << " r=" << r;
        EXPECT_NEAR(alignment(e.axis, Vec3d::UnitZ()), 1.0, 1e-12) << s.name << " r=" << r;
      } else {
        EXPECT_EQ(e.flakeCase, FlakeCase::Case1) << s.name << " r=" << r;
      }
    }
  }
}

/// Case fractions of `count` gradients drawn by `draw`.
template <typename Draw>
std::array<double, 4> caseFractions(int count, Draw draw) {
  std::array<double, 4> f{};
  for (int i = 0; i < count; ++i) f[static_cast<std::size_t>(analyzeClosedForm(draw()).flakeCase)] += 1.0 / count;
  return f;
}

TEST(EigenMethod, AbcFlowCaseFractions) {
  const double a = std::sqrt(3.0), b = std::sqrt(2.0), c = 1.0;
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * std::numbers::pi);
  const auto f = caseFractions(100000, [&] {
    const double x = angle(rng), y = angle(rng), z = angle(rng);
    return matrix({0, -c * std::sin(y), a * std::cos(z), b * std::cos(x), 0, -a * std::sin(z), -b * std::sin(x),
                   c * std::cos(y), 0});
  });
  std::printf("ABC case fractions: %.4f %.4f %.4f\n", f[1], f[2], f[3]);
  // Spec: 21 / 39 / 40 %. Sampling error of 1e5 draws is ~0.15 %; the spec rounds to 1 %.
  EXPECT_NEAR(f[1], 0.21, 0.006);
  EXPECT_NEAR(f[2], 0.39, 0.008);
  EXPECT_NEAR(f[3], 0.40, 0.006);
  EXPECT_EQ(f[0], 0.0);
}

/// Taylor-vortex kinematic model of docs/model.md §4.3 at theta = 0 (so J_cart = J_cyl).
Mat3d taylorVortexJ(double r, double z) {
  const double r1 = 0.875, r2 = 1.0, d = r2 - r1, rm = 0.5 * (r1 + r2), omega1 = 1.0;
  const double a = -omega1 * r1 * r1 / (r2 * r2 - r1 * r1), b = omega1 * r1 * r1 * r2 * r2 / (r2 * r2 - r1 * r1);
  const double k = std::numbers::pi / d, eps = 0.1 * omega1 * r1, dl = 0.1 * omega1 * r1;
  const double x = (r - r1) / d, pi = std::numbers::pi;
  const double g = std::pow(std::sin(pi * x), 2), gp = pi * std::sin(2 * pi * x), gpp = 2 * pi * pi * std::cos(2 * pi * x);
  const double h = std::sin(pi * x), hp = pi * std::cos(pi * x);
  const double cz = std::cos(k * z), sz = std::sin(k * z);
  const double v = a * r + b / r, vp = a - b / (r * r);
  const double ur = eps * rm / r * g * cz, ut = v + dl * h * cz;
  return matrix({eps * rm * cz * (gp / (d * r) - g / (r * r)), -ut / r, -eps * rm / r * g * k * sz,  //
                 vp + dl * hp / d * cz, ur / r, -dl * h * k * sz,                                   //
                 -eps * rm / (k * d) * sz * (gpp / (d * r) - gp / (r * r)), 0, -eps * rm / (d * r) * gp * cz});
}

TEST(EigenMethod, TaylorVortexCaseFractions) {
  EXPECT_NEAR(taylorVortexJ(0.91, 0.07).trace(), 0.0, 1e-12);  // the model is solenoidal
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> radius(0.8751, 0.9999), height(0.0, 0.25);  // one wavelength 2d
  const auto f = caseFractions(100000, [&] { return taylorVortexJ(radius(rng), height(rng)); });
  std::printf("TVF case fractions: %.4f %.4f %.4f\n", f[1], f[2], f[3]);
  // Spec: 62 / 10 / 29 % from 4000 draws of the reference script; 1e5 draws of that same script
  // give 62.9 / 10.1 / 27.0 %, so the case-3 figure is checked to 2.5 points.
  EXPECT_NEAR(f[1], 0.62, 0.012);
  EXPECT_NEAR(f[2], 0.10, 0.006);
  EXPECT_NEAR(f[3], 0.29, 0.025);
  EXPECT_NEAR(f[3], 0.270, 0.006);
}

}  // namespace
}  // namespace vrf::orientation
