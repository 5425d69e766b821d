// Analytic flows (docs/model.md §4): exact gradients against central differences, traces,
// reference values from vrf-model-check.py, and the special points the document names.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "support/error_capture.h"
#include "vrf/core/error.h"
#include "vrf/gen/flow.h"

namespace vrf::gen {
namespace {

constexpr double kPi = std::numbers::pi;

/// Central difference of the velocity, step h.
Mat3d finiteDifference(const Flow& flow, const Vec3d& x, double h) {
  Mat3d j;
  for (int c = 0; c < 3; ++c) {
    Vec3d step = Vec3d::Zero();
    step[c] = h;
    j.col(c) = (flow.velocity(x + step) - flow.velocity(x - step)) / (2.0 * h);
  }
  return j;
}

/// A random point of the flow's domain, kept `margin` (relative) away from its walls.
Vec3d samplePoint(const FlowDomain& d, std::mt19937& random) {
  std::uniform_real_distribution<double> unit(0.02, 0.98);
  switch (d.shape) {
    case DomainShape::Box: {
      const Vec3d t(unit(random), unit(random), unit(random));
      return d.lower + (d.upper - d.lower).cwiseProduct(t);
    }
    case DomainShape::Annulus: {
      const double r = d.innerRadius + (d.outerRadius - d.innerRadius) * unit(random);
      const double theta = 2.0 * kPi * unit(random);
      return {r * std::cos(theta), r * std::sin(theta), d.height * unit(random)};
    }
    default: {
      std::normal_distribution<double> normal;
      const Vec3d direction = Vec3d(normal(random), normal(random), normal(random)).normalized();
      const double r = d.innerRadius + (d.outerRadius - d.innerRadius) * unit(random);
      return r * direction;
    }
  }
}

struct FlowCase {
  std::string name;
  FlowParameters parameters;
};

std::vector<FlowCase> allCases() {
  return {{"couette", {}},
          {"couette", {{"Omega2", "-0.5"}, {"eta", "0.5"}}},
          {"taylor-vortex", {}},
          {"taylor-vortex", {{"R1", "1"}, {"R2", "2"}, {"k", "2.5"}, {"eps", "0.3"}}},
          {"wavy-vortex", {}},
          {"wavy-vortex", {{"m", "6"}, {"a_w", "0.05"}, {"t", "1.3"}, {"Omega2", "0.2"}}},
          {"abc", {}},
          {"abc", {{"A", "1"}, {"B", "1"}, {"C", "1"}}},
          {"burgers", {}},
          {"burgers", {{"alpha", "-0.4"}, {"delta", "0.7"}, {"Gamma", "3"}}},
          {"hill", {}},
          {"hill", {{"a", "2"}, {"U", "-0.5"}}},
          {"stokes-sphere", {}},
          {"stokes-sphere", {{"a", "0.5"}, {"U", "2"}, {"Router", "4"}}},
          {"linear", {}},
          {"linear", {{"J0", "1,3,0,0,-1,0,0,0,0"}}},
          {"toy-cases", {}}};
}

TEST(Flows, GradientsMatchCentralDifferencesAndAreTraceless) {
  std::mt19937 random(20240601);
  for (const FlowCase& c : allCases()) {
    const auto flow = makeFlow(c.name, c.parameters);
    const FlowDomain domain = flow->domain();
    const double scale = domain.shape == DomainShape::Box ? (domain.upper - domain.lower).maxCoeff() : domain.outerRadius;
    int checked = 0;
    for (int n = 0; n < 200; ++n) {
      const Vec3d x = samplePoint(domain, random);
      const double h = 1e-6 * scale;
      // J jumps at Hill's sphere and at the toy slab planes: stay off them.
      if (c.name == "hill" && std::abs(x.norm() - domain.outerRadius / 2.0) < 10 * h) continue;
      if (c.name == "toy-cases" && (std::abs(x.x() - 1.0) < 10 * h || std::abs(x.x() - 2.0) < 10 * h)) continue;
      const Mat3d j = flow->gradient(x);
      const Mat3d fd = finiteDifference(*flow, x, h);
      const double size = std::max(1.0, j.cwiseAbs().maxCoeff());
      EXPECT_LT((j - fd).cwiseAbs().maxCoeff() / size, 1e-6) << c.name << " at " << x.transpose();
      EXPECT_TRUE(flow->incompressible()) << c.name;
      EXPECT_LT(std::abs(j.trace()) / size, 1e-12) << c.name << " at " << x.transpose();
      ++checked;
    }
    EXPECT_GT(checked, 190) << c.name;
  }
}

void expectNear(const Vec3d& a, const std::array<double, 3>& b, double tolerance) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[static_cast<std::size_t>(i)], tolerance) << "component " << i;
}
void expectNear(const Mat3d& a, const std::array<double, 9>& b, double tolerance) {
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(a(i / 3, i % 3), b[static_cast<std::size_t>(i)], tolerance) << "entry " << i;
}

// Reference values printed by the functions of vrf-model-check.py at the same points.
TEST(Flows, MatchReferenceScript) {
  {
    const auto f = makeFlow("taylor-vortex");
    const Vec3d x(0.62, 0.6, 0.11);
    expectNear(f->velocity(x), {-0.69588877650999348, 0.70747846971249539, 0.020163177975601881}, 1e-13);
    expectNear(f->gradient(x), {6.035474377450547, 4.699687349609408, -0.22783014547003672, -3.7542588623731552,
                                -4.7555549902159466, 0.11993004334343679, -1.0501681818085071, -1.0162917888469425,
                                -1.2799193872346002},
               1e-12);
  }
  {
    const auto f = makeFlow("wavy-vortex", {{"t", "0.7"}});  // a_w = 0.3 d, m = 4, c = 0.34
    const Vec3d x(0.9, -0.1, 0.05);
    expectNear(f->velocity(x), {0.042843910630125444, 0.61336706352937331, -0.075024864618885315}, 1e-13);
    expectNear(f->gradient(x), {-2.2342753456685132, -0.40318877906194983, -1.0297080103095482, -7.9126473316777544,
                                0.96013200012252442, -1.1415634735016624, -0.083107387578992831,
                                -0.053344733590355534, 1.2741433455459887},
               1e-12);
  }
  {
    const auto f = makeFlow("hill");
    expectNear(f->velocity({0.3, 0.2, 0.4}), {0.18, 0.12, 0.87}, 1e-14);
    expectNear(f->gradient({0.3, 0.2, 0.4}), {0.6, 0, 0.45, 0, 0.6, 0.3, -1.8, -1.2, -1.2}, 1e-14);
    expectNear(f->velocity({0.9, 0.8, -0.5}), {-0.1791354212705796, -0.15923148557384856, -1.12605825941263}, 1e-14);
    expectNear(f->gradient({0.9, 0.8, -0.5}),
               {0.27514264051363535, 0.42149510887195207, 0.094836399496189216, 0.42149510887195207,
                0.1756229620299801, 0.084299021774390442, 0.094836399496189216, 0.084299021774390442,
                -0.45076560254361525},
               1e-14);
  }
  {
    const auto f = makeFlow("stokes-sphere");
    const Vec3d x(1.3, 0.2, 0.4);
    expectNear(f->velocity(x), {-0.07068057977185499, -0.010873935349516153, 0.33649140272509948}, 1e-14);
    expectNear(f->gradient(x), {-0.017770910335782486, 0.0056305794479689503, -0.16544029053369955,
                                0.0056305794479689503, -0.053503433755585521, -0.025452352389799926,
                                0.5850445171562213, 0.090006848793264815, 0.071274344091368153},
               1e-14);
  }
  {
    const auto f = makeFlow("burgers");
    const Vec3d x(0.3, 0.4, 0.2);
    expectNear(f->velocity(x), {-0.42891874708575223, 0.16543906031431413, 0.1}, 1e-14);
    expectNear(f->gradient(x), {-0.14824375874274343, -0.74912187937137176, 0, 0.80847968677143811,
                                -0.35175624125725663, 0, 0, 0, 0.5},
               1e-13);
  }
  {
    const auto f = makeFlow("abc");
    const Vec3d x(0.4, 1.9, -2.2);
    expectNear(f->velocity(x), {-1.7236464160157574, -0.4685931342675661, 2.2488770371791387}, 1e-14);
    expectNear(f->gradient(x), {0, -0.94630008768741447, -1.0193138353973081, 1.3025769494917241, 0,
                                1.400356849152254, -0.55072070112974203, -0.32328956686350335, 0},
               1e-14);
  }
}

TEST(Flows, CouetteMatchesClosedForm) {
  // eta = 0.875, Omega1 = 1, Omega2 = 0: A = -R1²/(R2²-R1²), B = R1²R2²/(R2²-R1²).
  const auto f = makeFlow("couette");
  const double r1s = 0.875 * 0.875, a = -r1s / (1.0 - r1s), b = r1s / (1.0 - r1s);
  const Vec3d x(0.6, 0.5, 0.3);
  const double r2 = 0.61, r4 = r2 * r2;
  const std::array<double, 9> expected{2 * b * 0.3 / r4, -a + b * (0.25 - 0.36) / r4, 0,
                                       a + b * (0.25 - 0.36) / r4, -2 * b * 0.3 / r4, 0, 0, 0, 0};
  expectNear(f->gradient(x), expected, 1e-13);
  // No slip: the inner wall moves at Omega1 R1, the outer wall is at rest.
  EXPECT_NEAR(f->velocity({0.875, 0, 0}).y(), 0.875, 1e-15);
  EXPECT_NEAR(f->velocity({0, 1, 0}).norm(), 0.0, 1e-15);
  // Cylindrical J at θ = 0: J(1,0) = V' = A - B/r², J(0,1) = -V/r = -(A + B/r²).
  const Mat3d j = f->gradient({0.9, 0, 0});
  EXPECT_NEAR(j(1, 0), a - b / 0.81, 1e-13);
  EXPECT_NEAR(j(0, 1), -(a + b / 0.81), 1e-13);
  const auto domain = f->domain();
  EXPECT_EQ(domain.shape, DomainShape::Annulus);
  EXPECT_NEAR(domain.height, 8 * 0.125, 1e-15);
}

TEST(Flows, TaylorVortexIsNoSlipAndReducesToCouette) {
  const auto tvf = makeFlow("taylor-vortex");
  for (const double z : {0.0, 0.03, 0.11, 0.2}) {
    const Vec3d inner = tvf->velocity({0.875, 0, z}), outer = tvf->velocity({0, 1.0, z});
    EXPECT_NEAR(inner.x(), 0.0, 1e-15);
    EXPECT_NEAR(inner.y(), 0.875, 1e-15);
    EXPECT_NEAR(inner.z(), 0.0, 1e-15);
    EXPECT_NEAR(outer.norm(), 0.0, 1e-15);
  }
  const auto plain = makeFlow("taylor-vortex", {{"eps", "0"}, {"delta", "0"}});
  const auto couette = makeFlow("couette");
  const Vec3d x(0.7, -0.55, 0.37);
  EXPECT_LT((plain->gradient(x) - couette->gradient(x)).cwiseAbs().maxCoeff(), 1e-13);
  // Period 2π/k = 2d along z.
  EXPECT_LT((tvf->velocity(x) - tvf->velocity(x + Vec3d(0, 0, 0.25))).norm(), 1e-14);
  // The wavy pattern has period 2π/m in θ.
  const auto wvf = makeFlow("wavy-vortex");
  const double t = 2 * kPi / 4;
  const Vec3d y(std::cos(t) * x.x() - std::sin(t) * x.y(), std::sin(t) * x.x() + std::cos(t) * x.y(), x.z());
  const Vec3d uy = wvf->velocity(y), ux = wvf->velocity(x);
  EXPECT_NEAR(uy.z(), ux.z(), 1e-14);
  EXPECT_NEAR(std::hypot(uy.x(), uy.y()), std::hypot(ux.x(), ux.y()), 1e-14);
}

TEST(Flows, BurgersCoreBoundaryIsWhereAngularProfilePeaks) {
  const auto f = makeFlow("burgers");  // delta = 1
  // At θ = 0 the Cartesian J is the cylindrical one: J(1,0) = u_θ'.
  EXPECT_NEAR(f->gradient({1.12091, 0, 0.3})(1, 0), 0.0, 1e-5);
  EXPECT_GT(f->gradient({1.11, 0, 0})(1, 0), 0.0);
  EXPECT_LT(f->gradient({1.13, 0, 0})(1, 0), 0.0);
  // Inside: in-plane eigenvalues -alpha/2 ± sqrt(-(u_θ/r) u_θ') are complex (tumbling core).
  const Mat3d core = f->gradient({0.5, 0, 0});
  EXPECT_LT(core(0, 1) * core(1, 0), 0.0);
  const Mat3d outside = f->gradient({1.5, 0, 0});
  EXPECT_GT(outside(0, 1) * outside(1, 0), 0.0);
  // The axis is regular: solid-body rotation Γ/(2πδ²) plus strain.
  const Mat3d axis = f->gradient(Vec3d::Zero());
  EXPECT_NEAR(axis(1, 0), 1.0, 1e-15);
  EXPECT_NEAR(axis(0, 1), -1.0, 1e-15);
  EXPECT_NEAR(axis(2, 2), 0.5, 1e-15);
  // nu instead of delta: delta² = 4 nu / alpha.
  const auto g = makeFlow("burgers", {{"nu", "0.5"}, {"alpha", "2"}});
  EXPECT_NEAR(g->gradient({1.12091, 0, 0})(1, 0), 0.0, 1e-5);
  EXPECT_NEAR(g->domain().upper.x(), 3.0, 1e-15);
}

int eigenCase(const Mat3d& j) {
  const Eigen::Vector3cd l = Eigen::EigenSolver<Mat3d>(j).eigenvalues();
  int real = -1;
  for (int i = 0; i < 3; ++i)
    if (std::abs(l[i].imag()) < 1e-12) real = real < 0 ? i : real;
  const bool allReal = (l.imag().cwiseAbs().array() < 1e-12).all();
  if (allReal) return 1;
  return l[real].real() < 0 ? 2 : 3;
}

TEST(Flows, LinearDefaultIsL5WithTheDocumentedAxis) {
  const auto f = makeFlow("linear");
  const Mat3d j = f->gradient(Vec3d(3, 1, 2));
  const Vec3d axis(0.1702, 0.3783, 0.9099);
  EXPECT_LT((j * axis - 0.6 * axis).norm(), 1e-3);
  EXPECT_EQ(eigenCase(j), 3);
  EXPECT_LT((f->velocity({1, 2, 3}) - j * Vec3d(1, 2, 3)).norm(), 1e-15);
  const auto compressible = makeFlow("linear", {{"J0", "1,0,0,0,1,0,0,0,1"}});
  EXPECT_FALSE(compressible->incompressible());
}

TEST(Flows, ToyCasesHaveOneEigenCasePerSlab) {
  const auto f = makeFlow("toy-cases");
  EXPECT_EQ(eigenCase(f->gradient({0.5, 0.5, 0.5})), 1);
  EXPECT_EQ(eigenCase(f->gradient({1.5, 0.2, 0.9})), 2);
  EXPECT_EQ(eigenCase(f->gradient({2.5, 0.7, 0.1})), 3);
  EXPECT_EQ(eigenCase(f->gradient({1.0, 0.5, 0.5})), 2);  // a plane belongs to the slab above it
  EXPECT_NEAR(f->gradient({0.2, 0.5, 0.5})(0, 0), 2.0, 0.0);
  EXPECT_NEAR(f->gradient({2.2, 0.5, 0.5})(2, 2), 0.5, 0.0);
  EXPECT_NEAR(f->velocity({2.5, 0.5, 0.5}).norm(), 0.0, 0.0);  // each slab's stagnation point is its centre
}

TEST(Flows, HillVelocityIsContinuousAndStokesIsNoSlip) {
  const auto hill = makeFlow("hill");
  const auto stokes = makeFlow("stokes-sphere");
  std::mt19937 random(3);
  std::normal_distribution<double> normal;
  for (int i = 0; i < 50; ++i) {
    const Vec3d d = Vec3d(normal(random), normal(random), normal(random)).normalized();
    EXPECT_LT((hill->velocity(d * (1 - 1e-12)) - hill->velocity(d * (1 + 1e-12))).norm(), 1e-10);
    EXPECT_LT(stokes->velocity(d).norm(), 1e-14);
  }
  // Far from Hill's vortex the stream is -U z.
  EXPECT_NEAR(hill->velocity({0, 0, 1e4}).z(), -1.0, 1e-10);
  EXPECT_EQ(hill->domain().shape, DomainShape::Ball);
  EXPECT_NEAR(hill->domain().outerRadius, 2.0, 0.0);
  EXPECT_NEAR(stokes->domain().innerRadius, 1.0, 0.0);
  EXPECT_NEAR(stokes->domain().outerRadius, 3.0, 0.0);
}

std::string errorOf(const std::string& name, const FlowParameters& parameters) {
  return test::inputErrorOf([&] { makeFlow(name, parameters); });
}

TEST(Flows, BadNamesAndParametersAreOneLineInputErrors) {
  EXPECT_EQ(errorOf("couette", {{"R3", "1"}}),
            "flow 'couette': parameter 'R3': unknown parameter (accepted: R1, R2, eta, Omega1, Omega2, Gamma)");
  EXPECT_EQ(errorOf("abc", {{"A", "x1"}}), "flow 'abc': parameter 'A': 'x1' is not a finite number");
  EXPECT_EQ(errorOf("abc", {{"A", "inf"}}), "flow 'abc': parameter 'A': 'inf' is not a finite number");
  EXPECT_NE(errorOf("vortex", {}).find("unknown flow (accepted: couette, taylor-vortex, wavy-vortex, abc"), std::string::npos);
  EXPECT_NE(errorOf("burgers", {{"nu", "1"}, {"delta", "1"}}).find("either nu or delta"), std::string::npos);
  EXPECT_NE(errorOf("burgers", {{"nu", "1"}, {"alpha", "-1"}}).find("needs alpha > 0"), std::string::npos);
  EXPECT_NE(errorOf("couette", {{"R1", "2"}}).find("must be larger than R1"), std::string::npos);
  EXPECT_NE(errorOf("couette", {{"eta", "1.5"}}).find("(0, 1)"), std::string::npos);
  EXPECT_NE(errorOf("wavy-vortex", {{"m", "2.5"}}).find("integer"), std::string::npos);
  EXPECT_NE(errorOf("linear", {{"J0", "1,2,3"}}).find("expected 9"), std::string::npos);
  EXPECT_NE(errorOf("stokes-sphere", {{"Router", "0.5"}}).find("larger than a"), std::string::npos);
  EXPECT_NE(errorOf("hill", {{"a", "-1"}}).find("must be > 0"), std::string::npos);
  EXPECT_EQ(errorOf("couette", {{"eta", "0.5"}, {"R2", "2"}}), test::kNoInputError);
  EXPECT_NEAR(makeFlow("couette", {{"eta", "0.5"}, {"R2", "2"}})->domain().innerRadius, 1.0, 0.0);
  for (const std::string& n : flowNames()) EXPECT_EQ(errorOf(n, {}), test::kNoInputError) << n;
  EXPECT_EQ(flowNames().size(), flowCatalog().size());
  EXPECT_EQ(flowNames().size(), 9u);
}

}  // namespace
}  // namespace vrf::gen
