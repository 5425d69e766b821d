// The analytic flows of docs/model.md §4, in double precision with exact gradients. Formulas
// follow the document (and vrf-model-check.py) term by term; tests compare every gradient with
// central differences of the velocity.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <numbers>

#include "vrf/core/error.h"
#include "vrf/gen/flow.h"

namespace vrf::gen {
namespace {

constexpr double kPi = std::numbers::pi;

/// Cartesian J from the cylindrical one at azimuth (cos θ, sin θ): J = Q J_cyl Qᵀ.
Mat3d cylindricalToCartesian(const Mat3d& cylindrical, double c, double s) {
  Mat3d q;
  q << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return q * cylindrical * q.transpose();
}

/// Shared geometry of the Taylor–Couette flows: cylinders and the circular Couette profile.
struct Cylinders {
  double r1 = 0.875, r2 = 1.0, omega1 = 1.0, omega2 = 0.0, aspect = 8.0;
  double d() const { return r2 - r1; }
  double a() const { return (omega2 * r2 * r2 - omega1 * r1 * r1) / (r2 * r2 - r1 * r1); }
  double b() const { return (omega1 - omega2) * r1 * r1 * r2 * r2 / (r2 * r2 - r1 * r1); }
  FlowDomain domain() const {
    FlowDomain out;
    out.shape = DomainShape::Annulus;
    out.innerRadius = r1;
    out.outerRadius = r2;
    out.height = aspect * d();
    out.resolution = {16, 256, static_cast<int>(std::lround(std::max(1.0, 16.0 * aspect)))};
    return out;
  }
};

/// §4.2 circular Couette flow: u = (A + B/r²)(−y, x, 0).
class CouetteFlow final : public Flow {
 public:
  explicit CouetteFlow(const Cylinders& cylinders) : c_(cylinders), a_(c_.a()), b_(c_.b()) {}
  Vec3d velocity(const Vec3d& x) const override {
    const double w = a_ + b_ / (x.x() * x.x() + x.y() * x.y());
    return {-w * x.y(), w * x.x(), 0.0};
  }
  Mat3d gradient(const Vec3d& x) const override {
    const double r2 = x.x() * x.x() + x.y() * x.y();
    const double r4 = r2 * r2;
    const double shear = b_ * (x.y() * x.y() - x.x() * x.x()) / r4;
    Mat3d j;
    j << 2.0 * b_ * x.x() * x.y() / r4, -a_ + shear, 0.0,  //
        a_ + shear, -2.0 * b_ * x.x() * x.y() / r4, 0.0,   //
        0.0, 0.0, 0.0;
    return j;
  }
  FlowDomain domain() const override { return c_.domain(); }

 private:
  Cylinders c_;
  double a_, b_;
};

/// §4.3/§4.4 kinematic Taylor-vortex model, optionally displaced by an azimuthal wave
/// (wavy vortex flow). With waveAmplitude = 0 it is the axisymmetric TVF model.
class TaylorCouetteFlow final : public Flow {
 public:
  struct Wave {
    int m = 4;
    double amplitude = 0.0;
    double speed = 0.0;
    double time = 0.0;
  };
  TaylorCouetteFlow(const Cylinders& cylinders, double k, double eps, double delta, Wave wave)
      : c_(cylinders), a_(c_.a()), b_(c_.b()), k_(k), eps_(eps), delta_(delta), wave_(wave) {}

  Vec3d velocity(const Vec3d& x) const override { return evaluate(x, nullptr); }
  Mat3d gradient(const Vec3d& x) const override {
    Mat3d j;
    evaluate(x, &j);
    return j;
  }
  FlowDomain domain() const override { return c_.domain(); }

 private:
  /// Velocity in Cartesian components; the Cartesian gradient into *j if asked.
  Vec3d evaluate(const Vec3d& p, Mat3d* j) const {
    const double r = std::hypot(p.x(), p.y());
    const double cs = p.x() / r, sn = p.y() / r;
    const double theta = std::atan2(p.y(), p.x());
    const double d = c_.d(), rm = 0.5 * (c_.r1 + c_.r2);
    const double xi = (r - c_.r1) / d;
    const double g = std::pow(std::sin(kPi * xi), 2), gp = kPi * std::sin(2.0 * kPi * xi),
                 gpp = 2.0 * kPi * kPi * std::cos(2.0 * kPi * xi);
    const double h = std::sin(kPi * xi), hp = kPi * std::cos(kPi * xi);
    const double phase = wave_.m * (theta - wave_.speed * wave_.time);
    const double s = wave_.amplitude * std::sin(phase);
    const double st = wave_.amplitude * wave_.m * std::cos(phase);
    const double stt = -wave_.amplitude * wave_.m * wave_.m * std::sin(phase);
    const double zeta = p.z() - s;
    const double cz = std::cos(k_ * zeta), sz = std::sin(k_ * zeta);
    const double v = a_ * r + b_ / r, vp = a_ - b_ / (r * r);

    const double ur = eps_ * rm / r * g * cz;
    const double ut = v + delta_ * h * cz;
    const double uz0 = -eps_ * rm / (k_ * d * r) * gp * sz;
    const double uzWave = st / r * delta_ * h * cz;  // keeps the wavy field solenoidal (§4.4)
    if (j != nullptr) {
      // Partial derivatives at fixed (r, θ, z); ζ depends on θ through s, so ∂θ = −s_θ ∂z.
      const double durDr = eps_ * rm * cz * (gp / (d * r) - g / (r * r));
      const double durDz = -eps_ * rm / r * g * k_ * sz;
      const double dutDr = vp + delta_ * hp / d * cz;
      const double dutDz = -delta_ * h * k_ * sz;
      const double duz0Dr = -eps_ * rm / (k_ * d) * sz * (gpp / (d * r) - gp / (r * r));
      const double duz0Dz = -eps_ * rm / (d * r) * gp * cz;
      const double duzWDr = st * delta_ * cz * (hp / (d * r) - h / (r * r));
      const double duzWDz = -st / r * delta_ * h * k_ * sz;
      const double durDt = -st * durDz, dutDt = -st * dutDz, duz0Dt = -st * duz0Dz;
      const double duzWDt = stt / r * delta_ * h * cz - st * duzWDz;
      Mat3d cyl;
      cyl << durDr, durDt / r - ut / r, durDz,  //
          dutDr, dutDt / r + ur / r, dutDz,     //
          duz0Dr + duzWDr, (duz0Dt + duzWDt) / r, duz0Dz + duzWDz;
      *j = cylindricalToCartesian(cyl, cs, sn);
    }
    return {ur * cs - ut * sn, ur * sn + ut * cs, uz0 + uzWave};
  }

  Cylinders c_;
  double a_, b_, k_, eps_, delta_;
  Wave wave_;
};

/// §4.8 ABC flow, 2π-periodic Beltrami field.
class AbcFlow final : public Flow {
 public:
  AbcFlow(double a, double b, double c) : a_(a), b_(b), c_(c) {}
  Vec3d velocity(const Vec3d& x) const override {
    return {a_ * std::sin(x.z()) + c_ * std::cos(x.y()), b_ * std::sin(x.x()) + a_ * std::cos(x.z()),
            c_ * std::sin(x.y()) + b_ * std::cos(x.x())};
  }
  Mat3d gradient(const Vec3d& x) const override {
    Mat3d j;
    j << 0.0, -c_ * std::sin(x.y()), a_ * std::cos(x.z()),  //
        b_ * std::cos(x.x()), 0.0, -a_ * std::sin(x.z()),   //
        -b_ * std::sin(x.x()), c_ * std::cos(x.y()), 0.0;
    return j;
  }
  FlowDomain domain() const override {
    FlowDomain out;
    out.lower = Vec3d::Zero();
    out.upper = Vec3d::Constant(2.0 * kPi);
    out.resolution = {32, 32, 32};
    return out;
  }

 private:
  double a_, b_, c_;
};

/// §4.5 Burgers vortex, in Cartesian form u = −(α/2)(x, y) + ω(r²)(−y, x) + α z ẑ with the
/// angular velocity ω = u_θ/r = Γ/(2πδ²)·f(s), f(s) = (1 − e^{−s})/s, s = r²/δ², which is
/// smooth on the axis (series for small s).
class BurgersFlow final : public Flow {
 public:
  BurgersFlow(double alpha, double circulation, double delta)
      : alpha_(alpha), scale_(circulation / (2.0 * kPi * delta * delta)), delta_(delta) {}
  Vec3d velocity(const Vec3d& x) const override {
    const double w = scale_ * f(s(x));
    return {-0.5 * alpha_ * x.x() - w * x.y(), -0.5 * alpha_ * x.y() + w * x.x(), alpha_ * x.z()};
  }
  Mat3d gradient(const Vec3d& x) const override {
    const double sv = s(x);
    const double w = scale_ * f(sv);
    const double dw = scale_ * fPrime(sv) / (delta_ * delta_);  // dω/d(r²)
    Mat3d j;
    j << -0.5 * alpha_ - 2.0 * dw * x.x() * x.y(), -w - 2.0 * dw * x.y() * x.y(), 0.0,  //
        w + 2.0 * dw * x.x() * x.x(), -0.5 * alpha_ + 2.0 * dw * x.x() * x.y(), 0.0,    //
        0.0, 0.0, alpha_;
    return j;
  }
  FlowDomain domain() const override {
    FlowDomain out;
    out.lower = Vec3d(-3.0 * delta_, -3.0 * delta_, -1.5 * delta_);
    out.upper = Vec3d(3.0 * delta_, 3.0 * delta_, 1.5 * delta_);
    out.resolution = {48, 48, 24};
    return out;
  }

 private:
  double s(const Vec3d& x) const { return (x.x() * x.x() + x.y() * x.y()) / (delta_ * delta_); }
  static double f(double v) {
    if (v < 1e-4) return 1.0 - v / 2.0 + v * v / 6.0 - v * v * v / 24.0;
    return -std::expm1(-v) / v;
  }
  static double fPrime(double v) {
    if (v < 1e-3) return -0.5 + v / 3.0 - v * v / 8.0 + v * v * v / 30.0;
    return (std::exp(-v) * (1.0 + v) - 1.0) / (v * v);
  }
  double alpha_, scale_, delta_;
};

/// Potential-dipole part shared by Hill (outside) and Stokes: the gradient of
/// c·(ẑ/R³ − 3 z x/R⁵), i.e. c·[−3δ_iz x_j/R⁵ − 3(δ_jz x_i + z δ_ij)/R⁵ + 15 z x_i x_j/R⁷].
Mat3d dipoleGradient(const Vec3d& x, double c) {
  const double r2 = x.squaredNorm(), r = std::sqrt(r2);
  const double r5 = r2 * r2 * r, r7 = r5 * r2;
  Mat3d j;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k)
      j(i, k) = c * (-3.0 * (i == 2) * x[k] / r5 - 3.0 * ((k == 2) * x[i] + x.z() * (i == k)) / r5 +
                     15.0 * x.z() * x[i] * x[k] / r7);
  return j;
}

/// §4.6 Hill's spherical vortex in the frame moving with it (far stream −U ẑ).
class HillFlow final : public Flow {
 public:
  HillFlow(double a, double u) : a_(a), u_(u), k_(1.5 * u / (a * a)) {}
  Vec3d velocity(const Vec3d& x) const override {
    const double r2 = x.squaredNorm();
    if (r2 < a_ * a_)
      return k_ * Vec3d(x.x() * x.z(), x.y() * x.z(), a_ * a_ - 2.0 * (x.x() * x.x() + x.y() * x.y()) - x.z() * x.z());
    const double r = std::sqrt(r2), r3 = r2 * r, r5 = r3 * r2;
    const double f = 0.5 * u_ * a_ * a_ * a_;
    return {3.0 * f * x.z() * x.x() / r5, 3.0 * f * x.z() * x.y() / r5, -u_ - f * (1.0 / r3 - 3.0 * x.z() * x.z() / r5)};
  }
  Mat3d gradient(const Vec3d& x) const override {
    if (x.squaredNorm() < a_ * a_) {
      Mat3d j;
      j << x.z(), 0.0, x.x(), 0.0, x.z(), x.y(), -4.0 * x.x(), -4.0 * x.y(), -2.0 * x.z();
      return k_ * j;
    }
    return dipoleGradient(x, -0.5 * u_ * a_ * a_ * a_);
  }
  FlowDomain domain() const override {
    FlowDomain out;
    out.shape = DomainShape::Ball;
    out.outerRadius = 2.0 * a_;
    out.resolution = {16, 16, 12};
    return out;
  }

 private:
  double a_, u_, k_;
};

/// §4.7 Stokes flow past a sphere of radius a, uniform stream U ẑ far away.
class StokesSphereFlow final : public Flow {
 public:
  StokesSphereFlow(double a, double u, double outer) : a_(a), u_(u), outer_(outer) {}
  Vec3d velocity(const Vec3d& x) const override {
    const double r = x.norm(), r3 = r * r * r, r5 = r3 * r * r;
    Vec3d out;
    for (int i = 0; i < 3; ++i)
      out[i] = u_ * (i == 2) - 0.75 * a_ * u_ * ((i == 2) / r + x.z() * x[i] / r3) -
               0.25 * a_ * a_ * a_ * u_ * ((i == 2) / r3 - 3.0 * x.z() * x[i] / r5);
    return out;
  }
  Mat3d gradient(const Vec3d& x) const override {
    const double r = x.norm(), r3 = r * r * r, r5 = r3 * r * r;
    Mat3d j = dipoleGradient(x, -0.25 * a_ * a_ * a_ * u_);
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k)
        j(i, k) += -0.75 * a_ * u_ *
                   (-(i == 2) * x[k] / r3 + ((k == 2) * x[i] + x.z() * (i == k)) / r3 - 3.0 * x.z() * x[i] * x[k] / r5);
    return j;
  }
  FlowDomain domain() const override {
    FlowDomain out;
    out.shape = DomainShape::SphericalShell;
    out.innerRadius = a_;
    out.outerRadius = outer_;
    out.resolution = {16, 16, 16};
    return out;
  }

 private:
  double a_, u_, outer_;
};

/// §4.1 linear flow u = J0 x.
class LinearFlow final : public Flow {
 public:
  explicit LinearFlow(const Mat3d& j0) : j0_(j0) {}
  Vec3d velocity(const Vec3d& x) const override { return j0_ * x; }
  Mat3d gradient(const Vec3d&) const override { return j0_; }
  FlowDomain domain() const override { return {}; }
  bool incompressible() const override { return std::abs(j0_.trace()) <= 1e-12 * std::max(1.0, j0_.norm()); }

 private:
  Mat3d j0_;
};

/// Three slabs along x of the box [0,3]×[0,1]², each a linear flow about its own centre
/// c_r = (r + ½, ½, ½): x < 1 is L1 = diag(2, −0.5, −1.5) (eigen case 1, n = ẑ);
/// 1 ≤ x < 2 is L4 with α = −alpha (case 2, n = ẑ); x ≥ 2 is L4 with α = +alpha (case 3,
/// â = ẑ). u jumps at the slab planes; J is constant inside each slab.
class ToyCasesFlow final : public Flow {
 public:
  ToyCasesFlow(double alpha, double omega) {
    j_[0] << 2.0, 0.0, 0.0, 0.0, -0.5, 0.0, 0.0, 0.0, -1.5;
    j_[1] = l4(-alpha, omega);
    j_[2] = l4(alpha, omega);
  }
  Vec3d velocity(const Vec3d& x) const override {
    const int r = region(x);
    return j_[static_cast<std::size_t>(r)] * (x - Vec3d(r + 0.5, 0.5, 0.5));
  }
  Mat3d gradient(const Vec3d& x) const override { return j_[static_cast<std::size_t>(region(x))]; }
  FlowDomain domain() const override {
    FlowDomain out;
    out.lower = Vec3d::Zero();
    out.upper = Vec3d(3.0, 1.0, 1.0);
    out.resolution = {48, 16, 16};
    return out;
  }

 private:
  static Mat3d l4(double alpha, double omega) {
    Mat3d j;
    j << -0.5 * alpha, -omega, 0.0, omega, -0.5 * alpha, 0.0, 0.0, 0.0, alpha;
    return j;
  }
  static int region(const Vec3d& x) { return x.x() < 1.0 ? 0 : (x.x() < 2.0 ? 1 : 2); }
  std::array<Mat3d, 3> j_;
};

// ------------------------------------------------------------------------- parameters

/// Reads a flow's parameters: rejects unknown names up front, parses numbers strictly and
/// names the flow and parameter in every error.
class ParameterReader {
 public:
  ParameterReader(const FlowInfo& info, const FlowParameters& given) : info_(info), given_(given) {
    for (const auto& entry : given) {
      const std::string& name = entry.first;  // a plain reference: clang 14 cannot capture a structured binding
      const bool known = std::any_of(info.parameters.begin(), info.parameters.end(),
                                     [&](const FlowParameterInfo& p) { return p.name == name; });
      if (!known) fail(name, "unknown parameter (accepted: " + acceptedList() + ")");
    }
  }
  bool has(const std::string& name) const { return given_.count(name) != 0; }
  double number(const std::string& name, double fallback) const {
    const auto it = given_.find(name);
    return it == given_.end() ? fallback : parse(name, it->second);
  }
  double positive(const std::string& name, double fallback) const {
    const double v = number(name, fallback);
    if (!(v > 0.0)) fail(name, "must be > 0");
    return v;
  }
  Mat3d matrix(const std::string& name, const Mat3d& fallback) const {
    const auto it = given_.find(name);
    if (it == given_.end()) return fallback;
    std::vector<double> values;
    std::string_view text = it->second;
    while (true) {
      const std::size_t comma = text.find(',');
      values.push_back(parse(name, std::string(text.substr(0, comma))));
      if (comma == std::string_view::npos) break;
      text.remove_prefix(comma + 1);
    }
    if (values.size() != 9)
      fail(name, "expected 9 comma-separated numbers (row-major), got " + std::to_string(values.size()));
    Mat3d out;
    for (int i = 0; i < 9; ++i) out(i / 3, i % 3) = values[static_cast<std::size_t>(i)];
    return out;
  }
  [[noreturn]] void fail(const std::string& name, const std::string& what) const {
    throwInputError("flow '" + info_.name + "'", "parameter '" + name + "'", what);
  }

 private:
  double parse(const std::string& name, const std::string& text) const {
    double value = 0.0;
    const char* first = text.data();
    const char* last = text.data() + text.size();
    while (first != last && *first == ' ') ++first;
    if (first != last && *first == '+') ++first;
    const auto [end, error] = std::from_chars(first, last, value);
    if (error != std::errc{} || end != last || !std::isfinite(value))
      fail(name, "'" + text + "' is not a finite number");
    return value;
  }
  std::string acceptedList() const {
    std::string out;
    for (const FlowParameterInfo& p : info_.parameters) out += (out.empty() ? "" : ", ") + p.name;
    return out.empty() ? "none" : out;
  }
  const FlowInfo& info_;
  const FlowParameters& given_;
};

const std::vector<FlowParameterInfo>& cylinderParameters() {
  static const std::vector<FlowParameterInfo> list{
      {"R1", "0.875 (or eta*R2)", "inner cylinder radius"},
      {"R2", "1 (or R1/eta)", "outer cylinder radius"},
      {"eta", "R1/R2", "radius ratio; give with one of R1, R2"},
      {"Omega1", "1", "inner cylinder angular speed"},
      {"Omega2", "0", "outer cylinder angular speed"},
      {"Gamma", "8", "aspect ratio: mesh height L = Gamma*(R2-R1)"},
  };
  return list;
}

std::vector<FlowParameterInfo> concat(std::vector<FlowParameterInfo> a, const std::vector<FlowParameterInfo>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

const std::vector<FlowParameterInfo>& vortexParameters() {
  static const std::vector<FlowParameterInfo> list = concat(cylinderParameters(), {
      {"k", "pi/(R2-R1)", "axial wave number (wavelength 2*pi/k)"},
      {"eps", "0.1*Omega1*R1", "meridional (r, z) amplitude"},
      {"delta", "0.1*Omega1*R1", "azimuthal perturbation amplitude"},
  });
  return list;
}

Cylinders readCylinders(const ParameterReader& p) {
  Cylinders c;
  const bool hasEta = p.has("eta");
  if (hasEta && p.has("R1") && p.has("R2")) p.fail("eta", "give eta with at most one of R1, R2");
  double eta = 0.875;
  if (hasEta) {
    eta = p.number("eta", eta);
    if (!(eta > 0.0 && eta < 1.0)) p.fail("eta", "must be in (0, 1)");
  }
  if (p.has("R1")) {
    c.r1 = p.positive("R1", c.r1);
    c.r2 = hasEta ? c.r1 / eta : p.positive("R2", c.r2);
  } else {
    c.r2 = p.positive("R2", c.r2);
    c.r1 = eta * c.r2;
  }
  if (!(c.r2 > c.r1)) p.fail("R2", "must be larger than R1");
  c.omega1 = p.number("Omega1", c.omega1);
  c.omega2 = p.number("Omega2", c.omega2);
  c.aspect = p.positive("Gamma", c.aspect);
  return c;
}

std::unique_ptr<Flow> makeVortex(const ParameterReader& p, bool wavy) {
  const Cylinders c = readCylinders(p);
  const double k = p.positive("k", kPi / c.d());
  const double eps = p.number("eps", 0.1 * c.omega1 * c.r1);
  const double delta = p.number("delta", 0.1 * c.omega1 * c.r1);
  TaylorCouetteFlow::Wave wave;
  if (wavy) {
    const double m = p.number("m", 4.0);
    if (!(m >= 1.0 && m <= 1000.0 && m == std::floor(m))) p.fail("m", "must be an integer >= 1");
    wave.m = static_cast<int>(m);
    wave.amplitude = p.number("a_w", 0.3 * c.d());
    wave.speed = p.number("c", 0.34 * c.omega1);
    wave.time = p.number("t", 0.0);
  }
  return std::make_unique<TaylorCouetteFlow>(c, k, eps, delta, wave);
}

std::unique_ptr<Flow> makeBurgers(const ParameterReader& p) {
  const double alpha = p.number("alpha", 0.5);
  const double circulation = p.number("Gamma", 2.0 * kPi);
  if (p.has("nu") && p.has("delta")) p.fail("nu", "give either nu or delta, not both");
  double delta = 1.0;
  if (p.has("nu")) {
    const double nu = p.positive("nu", 0.0);
    if (!(alpha > 0.0)) p.fail("nu", "needs alpha > 0 (delta^2 = 4 nu/alpha); give delta instead");
    delta = std::sqrt(4.0 * nu / alpha);
  } else {
    delta = p.positive("delta", delta);
  }
  return std::make_unique<BurgersFlow>(alpha, circulation, delta);
}

Mat3d matrixL5() {
  Mat3d j;
  j << -0.3, -2.0, 1.0, 2.0, -0.3, 0.0, 0.0, 0.0, 0.6;
  return j;
}

struct FlowEntry {
  FlowInfo info;
  std::function<std::unique_ptr<Flow>(const ParameterReader&)> make;
};

const std::vector<FlowEntry>& registry() {
  static const std::vector<FlowEntry> entries{
      {{"couette", "circular Couette flow (exact Navier-Stokes), docs/model.md §4.2",
        "annulus R1..R2, height Gamma*(R2-R1); resolution nr,ntheta,nz", cylinderParameters()},
       [](const ParameterReader& p) -> std::unique_ptr<Flow> { return std::make_unique<CouetteFlow>(readCylinders(p)); }},
      {{"taylor-vortex", "kinematic Taylor-vortex model on Couette flow, 4.3",
        "annulus R1..R2, height Gamma*(R2-R1); resolution nr,ntheta,nz", vortexParameters()},
       [](const ParameterReader& p) { return makeVortex(p, false); }},
      {{"wavy-vortex", "Taylor-vortex model displaced by an azimuthal travelling wave, 4.4",
        "annulus R1..R2, height Gamma*(R2-R1); resolution nr,ntheta,nz",
        concat(vortexParameters(), {{"m", "4", "azimuthal wave number (integer)"},
                                    {"a_w", "0.3*(R2-R1)", "axial wave amplitude"},
                                    {"c", "0.34*Omega1", "wave angular speed"},
                                    {"t", "0", "time"}})},
       [](const ParameterReader& p) { return makeVortex(p, true); }},
      {{"abc", "ABC (Arnold-Beltrami-Childress) flow, 4.8", "box [0,2pi]^3; resolution nx,ny,nz",
        {{"A", "sqrt(3)", ""}, {"B", "sqrt(2)", ""}, {"C", "1", ""}}},
       [](const ParameterReader& p) -> std::unique_ptr<Flow> {
         return std::make_unique<AbcFlow>(p.number("A", std::sqrt(3.0)), p.number("B", std::sqrt(2.0)),
                                          p.number("C", 1.0));
       }},
      {{"burgers", "Burgers vortex (exact Navier-Stokes), 4.5",
        "box [-3delta,3delta]^2 x [-1.5delta,1.5delta]; resolution nx,ny,nz",
        {{"alpha", "0.5", "axial strain rate (< 0: kinematic reversed vortex)"},
         {"Gamma", "2*pi", "circulation"},
         {"nu", "-", "viscosity: delta = sqrt(4 nu/alpha)"},
         {"delta", "1", "core radius"}}},
       makeBurgers},
      {{"hill", "Hill's spherical vortex (exact Euler) in its own frame, 4.6",
        "cubed-sphere ball R <= 2a; resolution n,n,nR (inner cube n^3, nR layers to the sphere)",
        {{"a", "1", "vortex radius"}, {"U", "1", "travel speed (far stream -U z)"}}},
       [](const ParameterReader& p) -> std::unique_ptr<Flow> {
         return std::make_unique<HillFlow>(p.positive("a", 1.0), p.number("U", 1.0));
       }},
      {{"stokes-sphere", "Stokes flow past a sphere (exact Stokes), 4.7",
        "cubed-sphere shell a <= R <= Router; resolution n,n,nR (n cells per cube-face edge)",
        {{"a", "1", "sphere radius"}, {"U", "1", "far stream speed along +z"}, {"Router", "3*a", "outer radius of the mesh"}}},
       [](const ParameterReader& p) -> std::unique_ptr<Flow> {
         const double a = p.positive("a", 1.0);
         const double outer = p.positive("Router", 3.0 * a);
         if (!(outer > a)) p.fail("Router", "must be larger than a");
         return std::make_unique<StokesSphereFlow>(a, p.number("U", 1.0), outer);
       }},
      {{"linear", "linear flow u = J0 x, 4.1", "box [-1,1]^3; resolution nx,ny,nz",
        {{"J0", "-0.3,-2,1,2,-0.3,0,0,0,0.6 (L5)", "9 numbers, row-major J_ij = du_i/dx_j"}}},
       [](const ParameterReader& p) -> std::unique_ptr<Flow> {
         return std::make_unique<LinearFlow>(p.matrix("J0", matrixL5()));
       }},
      {{"toy-cases", "three slabs x<1 | 1<=x<2 | x>=2 in eigen cases 1 | 2 | 3 (L1 | L4 alpha<0 | L4 alpha>0)",
        "box [0,3]x[0,1]^2; resolution nx,ny,nz (nx a multiple of 3 puts nodes on the slab planes)",
        {{"alpha", "0.5", "|alpha| of the two L4 slabs"}, {"Omega", "1", "rotation rate of the L4 slabs"}}},
       [](const ParameterReader& p) -> std::unique_ptr<Flow> {
         return std::make_unique<ToyCasesFlow>(p.positive("alpha", 0.5), p.number("Omega", 1.0));
       }},
  };
  return entries;
}

}  // namespace

const std::vector<FlowInfo>& flowCatalog() {
  static const std::vector<FlowInfo> catalog = [] {
    std::vector<FlowInfo> out;
    for (const FlowEntry& e : registry()) out.push_back(e.info);
    return out;
  }();
  return catalog;
}

std::vector<std::string> flowNames() {
  std::vector<std::string> out;
  for (const FlowEntry& e : registry()) out.push_back(e.info.name);
  return out;
}

std::unique_ptr<Flow> makeFlow(const std::string& name, const FlowParameters& parameters) {
  const std::string resolved = name == kTaylorCouetteAlias ? std::string("wavy-vortex") : name;
  for (const FlowEntry& e : registry()) {
    if (e.info.name != resolved) continue;
    const ParameterReader reader(e.info, parameters);
    return e.make(reader);
  }
  std::string names;
  for (const std::string& n : flowNames()) names += (names.empty() ? "" : ", ") + n;
  throwInputError("flow '" + name + "'", "", "unknown flow (accepted: " + names + ")");
}

}  // namespace vrf::gen
