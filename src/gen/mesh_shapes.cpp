#include "vrf/gen/mesh_shapes.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "vrf/core/error.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::gen {
namespace {

constexpr double kPi = std::numbers::pi;
using U64 = std::uint64_t;

U64 u(int v) { return static_cast<U64>(v); }

/// Maps lattice corner offsets to VTK_HEXAHEDRON order: `at(a, b, c)` gives the node at
/// parametric corner (a, b, c) in a right-handed (ξ, η, ζ) frame.
template <class At>
CellNodes hexFrom(At at) {
  CellNodes out{};
  for (std::size_t k = 0; k < 8; ++k)
    out[k] = at(mesh::kHexCorner[k][0], mesh::kHexCorner[k][1], mesh::kHexCorner[k][2]);
  return out;
}

class BoxShape final : public MeshShape {
 public:
  BoxShape(const Vec3d& lower, const Vec3d& upper, const std::array<int, 3>& n)
      : lower_(lower), upper_(upper), nx_(u(n[0])), ny_(u(n[1])), nz_(u(n[2])) {}
  U64 nodeCount() const override { return (nx_ + 1) * (ny_ + 1) * (nz_ + 1); }
  U64 cellCount() const override { return nx_ * ny_ * nz_; }
  Vec3d node(U64 id) const override {
    const U64 i = id % (nx_ + 1), j = id / (nx_ + 1) % (ny_ + 1), k = id / ((nx_ + 1) * (ny_ + 1));
    const Vec3d t(static_cast<double>(i) / static_cast<double>(nx_), static_cast<double>(j) / static_cast<double>(ny_),
                  static_cast<double>(k) / static_cast<double>(nz_));
    return lower_ + (upper_ - lower_).cwiseProduct(t);
  }
  CellNodes cell(U64 id) const override {
    const U64 i = id % nx_, j = id / nx_ % ny_, k = id / (nx_ * ny_);
    return hexFrom([&](int a, int b, int c) { return (i + u(a)) + (nx_ + 1) * ((j + u(b)) + (ny_ + 1) * (k + u(c))); });
  }
  bool onBoundary(U64 id) const override {
    const U64 i = id % (nx_ + 1), j = id / (nx_ + 1) % (ny_ + 1), k = id / ((nx_ + 1) * (ny_ + 1));
    return i == 0 || i == nx_ || j == 0 || j == ny_ || k == 0 || k == nz_;
  }
  double localSize(U64) const override {
    const Vec3d h = (upper_ - lower_).cwiseQuotient(Vec3d(static_cast<double>(nx_), static_cast<double>(ny_),
                                                          static_cast<double>(nz_)));
    return h.minCoeff();
  }

 private:
  Vec3d lower_, upper_;
  U64 nx_, ny_, nz_;
};

class AnnulusShape final : public MeshShape {
 public:
  AnnulusShape(double r1, double r2, double height, const std::array<int, 3>& n)
      : r1_(r1), r2_(r2), height_(height), nr_(u(n[0])), nt_(u(n[1])), nz_(u(n[2])) {}
  U64 nodeCount() const override { return (nr_ + 1) * nt_ * (nz_ + 1); }
  U64 cellCount() const override { return nr_ * nt_ * nz_; }
  Vec3d node(U64 id) const override {
    const U64 i = id % (nr_ + 1), j = id / (nr_ + 1) % nt_, k = id / ((nr_ + 1) * nt_);
    const double r = r1_ + (r2_ - r1_) * static_cast<double>(i) / static_cast<double>(nr_);
    const double theta = 2.0 * kPi * static_cast<double>(j) / static_cast<double>(nt_);
    return {r * std::cos(theta), r * std::sin(theta), height_ * static_cast<double>(k) / static_cast<double>(nz_)};
  }
  CellNodes cell(U64 id) const override {
    // (r, θ, z) is right-handed, so ξ = r, η = θ, ζ = z gives positive Jacobians.
    const U64 i = id % nr_, j = id / nr_ % nt_, k = id / (nr_ * nt_);
    return hexFrom([&](int a, int b, int c) { return (i + u(a)) + (nr_ + 1) * ((j + u(b)) % nt_ + nt_ * (k + u(c))); });
  }
  bool onBoundary(U64 id) const override {
    const U64 i = id % (nr_ + 1), k = id / ((nr_ + 1) * nt_);
    return i == 0 || i == nr_ || k == 0 || k == nz_;
  }
  double localSize(U64) const override {
    const double dr = (r2_ - r1_) / static_cast<double>(nr_);
    const double chord = 2.0 * r1_ * std::sin(kPi / static_cast<double>(nt_));
    return std::min({dr, chord, height_ / static_cast<double>(nz_)});
  }

 private:
  double r1_, r2_, height_;
  U64 nr_, nt_, nz_;
};

/// Node numbering on the surface of an (n+1)³ cube lattice: the bottom layer k = 0 (full),
/// rings of 4n nodes for 0 < k < n, the top layer k = n (full).
class CubeSurface {
 public:
  explicit CubeSurface(U64 n) : n_(n) {}
  U64 count() const { return (n_ + 1) * (n_ + 1) * (n_ + 1) - (n_ - 1) * (n_ - 1) * (n_ - 1); }
  U64 index(U64 i, U64 j, U64 k) const {
    const U64 layer = (n_ + 1) * (n_ + 1);
    if (k == 0) return i + (n_ + 1) * j;
    if (k == n_) return layer + (n_ - 1) * 4 * n_ + i + (n_ + 1) * j;
    return layer + (k - 1) * 4 * n_ + ring(i, j);
  }
  std::array<U64, 3> lattice(U64 q) const {
    const U64 layer = (n_ + 1) * (n_ + 1);
    if (q < layer) return {q % (n_ + 1), q / (n_ + 1), 0};
    q -= layer;
    if (q >= (n_ - 1) * 4 * n_) {
      q -= (n_ - 1) * 4 * n_;
      return {q % (n_ + 1), q / (n_ + 1), n_};
    }
    const U64 k = 1 + q / (4 * n_), t = q % (4 * n_);
    if (t < n_) return {t, 0, k};
    if (t < 2 * n_) return {n_, t - n_, k};
    if (t < 3 * n_) return {3 * n_ - t, n_, k};
    return {0, 4 * n_ - t, k};
  }
  /// Lattice node (i, j, k) of patch `face` at patch coordinates (a, b) in [0, n]². Each patch's
  /// (a, b, outward) frame is right-handed.
  std::array<U64, 3> onFace(int face, U64 a, U64 b) const {
    switch (face) {
      case 0: return {n_, a, b};  // +x: a along +y, b along +z
      case 1: return {0, b, a};   // -x: a along +z, b along +y
      case 2: return {b, n_, a};  // +y: a along +z, b along +x
      case 3: return {a, 0, b};   // -y: a along +x, b along +z
      case 4: return {a, b, n_};  // +z: a along +x, b along +y
      default: return {b, a, 0};  // -z: a along +y, b along +x
    }
  }
  /// Equiangular cube coordinate in [-1, 1] of lattice index i.
  double coordinate(U64 i) const {
    return std::tan(0.25 * kPi * (2.0 * static_cast<double>(i) / static_cast<double>(n_) - 1.0));
  }
  Vec3d point(const std::array<U64, 3>& ijk) const {
    return {coordinate(ijk[0]), coordinate(ijk[1]), coordinate(ijk[2])};
  }
  /// Smallest angle between neighbouring surface directions (at the cube edges).
  double minimumAngle() const {
    double smallest = kPi;
    for (U64 i = 0; i < n_; ++i) {
      const Vec3d p(1.0, 1.0, coordinate(i)), q(1.0, 1.0, coordinate(i + 1));
      const Vec3d e(1.0, 0.0, coordinate(i)), f(1.0, 0.0, coordinate(i + 1));
      smallest = std::min({smallest, std::acos(std::clamp(p.normalized().dot(q.normalized()), -1.0, 1.0)),
                           std::acos(std::clamp(e.normalized().dot(f.normalized()), -1.0, 1.0))});
    }
    return smallest;
  }
  U64 n() const { return n_; }

 private:
  U64 ring(U64 i, U64 j) const {
    if (j == 0 && i < n_) return i;
    if (i == n_ && j < n_) return n_ + j;
    if (j == n_ && i > 0) return 2 * n_ + (n_ - i);
    return 3 * n_ + (n_ - j);
  }
  U64 n_;
};

class ShellShape final : public MeshShape {
 public:
  ShellShape(double rInner, double rOuter, int n, int nR)
      : r0_(rInner), r1_(rOuter), surface_(u(n)), nR_(u(nR)), angle_(surface_.minimumAngle()) {}
  U64 nodeCount() const override { return (nR_ + 1) * surface_.count(); }
  U64 cellCount() const override { return nR_ * 6 * surface_.n() * surface_.n(); }
  Vec3d node(U64 id) const override {
    const U64 layer = id / surface_.count();
    return radius(layer) * surface_.point(surface_.lattice(id % surface_.count())).normalized();
  }
  CellNodes cell(U64 id) const override {
    const U64 n = surface_.n(), perLayer = 6 * n * n;
    const U64 layer = id / perLayer, rest = id % perLayer;
    const int face = static_cast<int>(rest / (n * n));
    const U64 a = rest % (n * n) % n, b = rest % (n * n) / n;
    return hexFrom([&](int da, int db, int dl) {
      const auto ijk = surface_.onFace(face, a + u(da), b + u(db));
      return (layer + u(dl)) * surface_.count() + surface_.index(ijk[0], ijk[1], ijk[2]);
    });
  }
  bool onBoundary(U64 id) const override {
    const U64 layer = id / surface_.count();
    return layer == 0 || layer == nR_;
  }
  double localSize(U64 id) const override {
    const U64 layer = id / surface_.count();
    const double dR = (r1_ - r0_) / static_cast<double>(nR_);
    return std::min(dR, radius(layer == 0 ? 0 : layer - 1) * angle_);
  }

 private:
  double radius(U64 layer) const { return r0_ + (r1_ - r0_) * static_cast<double>(layer) / static_cast<double>(nR_); }
  double r0_, r1_;
  CubeSurface surface_;
  U64 nR_;
  double angle_;
};

class BallShape final : public MeshShape {
 public:
  static constexpr double kCubeFraction = 0.45;
  BallShape(double radius, int n, int nR)
      : radius_(radius), half_(kCubeFraction * radius), surface_(u(n)), nR_(u(nR)) {
    const double dn = static_cast<double>(n);
    const double cubeSpacing = half_ * 0.5 * kPi / dn;  // tan' >= 1 bounds the graded spacing below
    const double cornerGap = (radius_ - half_ * std::sqrt(3.0)) / static_cast<double>(nR_);
    size_ = std::min({cubeSpacing, radius_ * surface_.minimumAngle(), cornerGap});
  }
  U64 nodeCount() const override { return cubeNodes() + nR_ * surface_.count(); }
  U64 cellCount() const override {
    const U64 n = surface_.n();
    return n * n * n + nR_ * 6 * n * n;
  }
  Vec3d node(U64 id) const override {
    const U64 m = surface_.n() + 1;
    if (id < cubeNodes()) return half_ * surface_.point({id % m, id / m % m, id / (m * m)});
    const U64 rest = id - cubeNodes();
    const U64 layer = 1 + rest / surface_.count();
    const Vec3d c = surface_.point(surface_.lattice(rest % surface_.count()));
    const double t = static_cast<double>(layer) / static_cast<double>(nR_);
    return (1.0 - t) * half_ * c + t * radius_ * c.normalized();
  }
  CellNodes cell(U64 id) const override {
    const U64 n = surface_.n(), m = n + 1;
    if (id < n * n * n) {
      const U64 i = id % n, j = id / n % n, k = id / (n * n);
      return hexFrom([&](int a, int b, int c) { return (i + u(a)) + m * ((j + u(b)) + m * (k + u(c))); });
    }
    const U64 rest = id - n * n * n, perLayer = 6 * n * n;
    const U64 layer = rest / perLayer, onLayer = rest % perLayer;
    const int face = static_cast<int>(onLayer / (n * n));
    const U64 a = onLayer % (n * n) % n, b = onLayer % (n * n) / n;
    return hexFrom([&](int da, int db, int dl) {
      const auto ijk = surface_.onFace(face, a + u(da), b + u(db));
      const U64 l = layer + u(dl);
      if (l == 0) return ijk[0] + m * (ijk[1] + m * ijk[2]);  // the cube's own surface nodes
      return cubeNodes() + (l - 1) * surface_.count() + surface_.index(ijk[0], ijk[1], ijk[2]);
    });
  }
  bool onBoundary(U64 id) const override { return id >= cubeNodes() + (nR_ - 1) * surface_.count(); }
  double localSize(U64) const override { return size_; }

 private:
  U64 cubeNodes() const { return (surface_.n() + 1) * (surface_.n() + 1) * (surface_.n() + 1); }
  double radius_, half_;
  CubeSurface surface_;
  U64 nR_;
  double size_ = 0.0;
};

U64 mix(U64 x) {
  // splitmix64 finaliser: a cheap, well-mixed hash, so jitter depends only on (seed, id).
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

[[noreturn]] void badResolution(const std::string& what) { throwInputError("--resolution", "", what); }

}  // namespace

std::unique_ptr<MeshShape> makeBoxShape(const Vec3d& lower, const Vec3d& upper, const std::array<int, 3>& n) {
  return std::make_unique<BoxShape>(lower, upper, n);
}
std::unique_ptr<MeshShape> makeAnnulusShape(double r1, double r2, double height, const std::array<int, 3>& n) {
  return std::make_unique<AnnulusShape>(r1, r2, height, n);
}
std::unique_ptr<MeshShape> makeShellShape(double rInner, double rOuter, int n, int nR) {
  return std::make_unique<ShellShape>(rInner, rOuter, n, nR);
}
std::unique_ptr<MeshShape> makeBallShape(double radius, int n, int nR) {
  return std::make_unique<BallShape>(radius, n, nR);
}

std::unique_ptr<MeshShape> makeShape(const FlowDomain& domain, const std::array<int, 3>& n) {
  constexpr int kMaxPerAxis = 1 << 20;
  for (const int v : n)
    if (v < 1 || v > kMaxPerAxis)
      badResolution("cell counts must be in 1.." + std::to_string(kMaxPerAxis) + ", got " + std::to_string(v));
  std::unique_ptr<MeshShape> shape;
  switch (domain.shape) {
    case DomainShape::Box: shape = makeBoxShape(domain.lower, domain.upper, n); break;
    case DomainShape::Annulus:
      if (n[1] < 3) badResolution("the annulus needs at least 3 cells around (ntheta), got " + std::to_string(n[1]));
      shape = makeAnnulusShape(domain.innerRadius, domain.outerRadius, domain.height, n);
      break;
    case DomainShape::SphericalShell:
    case DomainShape::Ball:
      if (n[0] != n[1])
        badResolution("cubed-sphere patches are square: the first two counts must be equal, got " +
                      std::to_string(n[0]) + "," + std::to_string(n[1]));
      shape = domain.shape == DomainShape::Ball ? makeBallShape(domain.outerRadius, n[0], n[2])
                                                : makeShellShape(domain.innerRadius, domain.outerRadius, n[0], n[2]);
      break;
  }
  if (shape->cellCount() > mesh::kMaxCells || shape->nodeCount() > mesh::kMaxNodes)
    badResolution(std::to_string(shape->cellCount()) + " cells is more than the " + std::to_string(mesh::kMaxCells) +
                  " a mesh may hold");
  return shape;
}

Vec3d jitteredNode(const MeshShape& shape, std::uint64_t id, double fraction, std::uint64_t seed) {
  const Vec3d x = shape.node(id);
  if (fraction <= 0.0 || shape.onBoundary(id)) return x;
  U64 state = mix(seed ^ mix(id));
  Vec3d offset;
  for (int k = 0; k < 3; ++k) {
    state = mix(state);
    offset[k] = static_cast<double>(state >> 11) * 0x1.0p-52 - 1.0;  // uniform in [-1, 1)
  }
  return x + fraction * shape.localSize(id) * offset;
}

}  // namespace vrf::gen
