// Traversal tests: the face walk (b), the all-hits traversal (a) and the brute-force reference on
// jittered boxes, a curvilinear annulus (periodic in theta) and a box with a through-hole, over
// thousands of random rays including rays through vertices, along edges, through face diagonals,
// grazing the boundary and starting inside.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <functional>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "support/collect_intervals.h"
#include "vrf/accel/all_hits_traversal.h"
#include "vrf/accel/cell_traversal.h"
#include "vrf/accel/face_walk_traversal.h"
#include "vrf/core/parallel.h"
#include "vrf/mesh/mesh_validation.h"

namespace vrf::accel {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// Meshes

/// Structured block of na x nb x nc cells: position(a, b, c) gives node (a, b, c); `periodicB`
/// wraps the b index (a ring); `keep(a, b, c)` drops cells. Node ids are shuffled with `seed`
/// (0: no shuffle) so that face diagonals, chosen by lowest id, vary from face to face.
struct Block {
  int na = 1, nb = 1, nc = 1;
  bool periodicB = false;
  std::function<Vec3d(int, int, int)> position;
  std::function<bool(int, int, int)> keep = [](int, int, int) { return true; };
  std::uint64_t seed = 0;
};

mesh::HexMesh buildBlock(const Block& block) {
  const int pb = block.periodicB ? block.nb : block.nb + 1;
  const std::size_t nodes = std::size_t(block.na + 1) * pb * (block.nc + 1);
  std::vector<mesh::NodeId> id(nodes);
  std::iota(id.begin(), id.end(), 0u);
  if (block.seed != 0) {
    std::mt19937_64 rng(block.seed);
    std::shuffle(id.begin(), id.end(), rng);
  }
  auto index = [&](int a, int b, int c) {
    return std::size_t(a) + std::size_t(block.na + 1) * (std::size_t(b % pb) + std::size_t(pb) * c);
  };
  mesh::HexMesh m;
  m.points.resize(nodes);
  for (int c = 0; c <= block.nc; ++c)
    for (int b = 0; b < pb; ++b)
      for (int a = 0; a <= block.na; ++a) m.points[id[index(a, b, c)]] = block.position(a, b, c).cast<float>();
  for (int c = 0; c < block.nc; ++c)
    for (int b = 0; b < block.nb; ++b)
      for (int a = 0; a < block.na; ++a) {
        if (!block.keep(a, b, c)) continue;
        mesh::Hex h{};
        for (int n = 0; n < 8; ++n) {
          const auto& o = mesh::kHexCorner[n];
          h[n] = id[index(a + o[0], b + o[1], c + o[2])];
        }
        m.cells.push_back(h);
      }
  return m;
}

/// A deterministic jitter in [-amplitude, amplitude] per node and axis.
double jitter(int a, int b, int c, int axis, double amplitude) {
  std::mt19937_64 rng(std::uint64_t(a) * 73856093u ^ std::uint64_t(b) * 19349663u ^
                      std::uint64_t(c) * 83492791u ^ std::uint64_t(axis) * 2654435761u);
  return amplitude * std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
}

/// Unit box of n^3 cells, interior nodes jittered by +-0.2 h (boundary stays planar).
mesh::HexMesh jitteredBox(int n, std::uint64_t seed) {
  Block block;
  block.na = block.nb = block.nc = n;
  block.seed = seed;
  const double h = 1.0 / n;
  block.position = [=](int a, int b, int c) {
    Vec3d p(a * h, b * h, c * h);
    const bool interior = a > 0 && b > 0 && c > 0 && a < n && b < n && c < n;
    if (interior) {
      for (int axis = 0; axis < 3; ++axis) p[axis] += jitter(a, b, c, axis, 0.2 * h);
    }
    return p;
  };
  return buildBlock(block);
}

/// Unit box of n^3 cells with the cells of columns [lo, hi)^2 removed (a through-hole in z).
/// Nodes with all 8 surrounding cells present are jittered.
mesh::HexMesh boxWithHole(int n, int lo, int hi, std::uint64_t seed) {
  Block block;
  block.na = block.nb = block.nc = n;
  block.seed = seed;
  const double h = 1.0 / n;
  auto inHole = [=](int a, int b) { return a >= lo && a < hi && b >= lo && b < hi; };
  block.keep = [=](int a, int b, int) { return !inHole(a, b); };
  block.position = [=](int a, int b, int c) {
    Vec3d p(a * h, b * h, c * h);
    bool interior = a > 0 && b > 0 && c > 0 && a < n && b < n && c < n;
    for (int da = -1; da <= 0 && interior; ++da)
      for (int db = -1; db <= 0; ++db) interior = interior && !inHole(a + da, b + db);
    if (interior) {
      for (int axis = 0; axis < 3; ++axis) p[axis] += jitter(a, b, c, axis, 0.2 * h);
    }
    return p;
  };
  return buildBlock(block);
}

/// Annulus r in [1, 2], theta periodic with nt cells, z in [0, 1]. Index a = r, b = theta,
/// c = z (right-handed). Interior nodes jittered in r, theta and z; boundary nodes stay on the
/// regular nt-gon prisms (only z moves on the curved walls, only r/theta on the flat ends).
mesh::HexMesh annulus(int nr, int nt, int nz, std::uint64_t seed) {
  Block block;
  block.na = nr;
  block.nb = nt;
  block.nc = nz;
  block.periodicB = true;
  block.seed = seed;
  block.position = [=](int a, int b, int c) {
    double r = 1.0 + double(a) / nr;
    double theta = 2.0 * kPi * b / nt;
    double z = double(c) / nz;
    const bool wall = a == 0 || a == nr;
    const bool end = c == 0 || c == nz;
    if (!wall) {
      r += jitter(a, b, c, 0, 0.2 / nr);
      theta += jitter(a, b, c, 1, 0.2 * 2.0 * kPi / nt);
    }
    if (!end) z += jitter(a, b, c, 2, 0.2 / nz);
    if (wall) theta = 2.0 * kPi * b / nt;  // keep walls planar
    return Vec3d(r * std::cos(theta), r * std::sin(theta), z);
  };
  return buildBlock(block);
}

// ---------------------------------------------------------------------------------------------
// Exact chords of the faceted geometry

/// Length of [t0, t1] inside the box [lo, hi] (slab test), 0 if none.
double slabChord(const Ray& ray, const Vec3d& lo, const Vec3d& hi, double t0, double t1) {
  return clipToBounds(ray, lo, hi, t0, t1) ? std::max(0.0, t1 - t0) : 0.0;
}

/// Parameter range of the ray inside a convex prism: polygon (counter-clockwise) x [z0, z1].
bool prismRange(const Ray& ray, const std::vector<Vec3d>& polygon, double z0, double z1,
                double& t0, double& t1) {
  if (!clipToBounds(ray, Vec3d(-1e30, -1e30, z0), Vec3d(1e30, 1e30, z1), t0, t1)) return false;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Vec3d& p = polygon[i];
    const Vec3d& q = polygon[(i + 1) % polygon.size()];
    // Inside: cross(q - p, x - p).z >= 0.
    const double ex = q.x() - p.x(), ey = q.y() - p.y();
    const double f0 = ex * (ray.origin.y() - p.y()) - ey * (ray.origin.x() - p.x());
    const double df = ex * ray.direction.y() - ey * ray.direction.x();
    if (df == 0.0) {
      if (f0 < 0.0) return false;
      continue;
    }
    const double t = -f0 / df;
    if (df > 0.0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
  }
  return t0 <= t1;
}

// ---------------------------------------------------------------------------------------------
// Test cases

/// A mesh under test with its exact chord function and inside test.
struct Case {
  std::string name;
  mesh::HexMesh mesh;
  std::function<double(const Ray&)> chord;           ///< Length inside over [tMin, tMax].
  std::function<bool(const Vec3d&)> inside;          ///< Point strictly inside (for gaps).
  std::vector<Vec3d> interiorPoints;                 ///< Points for rays starting inside.
};

Case boxCase(int n, std::uint64_t seed) {
  Case c;
  c.name = "jittered box " + std::to_string(n);
  c.mesh = jitteredBox(n, seed);
  c.chord = [](const Ray& r) { return slabChord(r, Vec3d::Zero(), Vec3d::Ones(), r.tMin, r.tMax); };
  c.inside = [](const Vec3d& p) { return (p.array() > 0.0).all() && (p.array() < 1.0).all(); };
  c.interiorPoints = {{0.5, 0.5, 0.5}, {0.1, 0.9, 0.3}, {0.77, 0.2, 0.6}};
  return c;
}

Case holeCase() {
  const int n = 6, lo = 2, hi = 4;
  Case c;
  c.name = "box with hole";
  c.mesh = boxWithHole(n, lo, hi, 99);
  const double a = static_cast<double>(static_cast<float>(double(lo) / n));
  const double b = static_cast<double>(static_cast<float>(double(hi) / n));
  c.chord = [=](const Ray& r) {
    return slabChord(r, Vec3d::Zero(), Vec3d::Ones(), r.tMin, r.tMax) -
           slabChord(r, Vec3d(a, a, 0.0), Vec3d(b, b, 1.0), r.tMin, r.tMax);
  };
  c.inside = [=](const Vec3d& p) {
    const bool box = (p.array() > 0.0).all() && (p.array() < 1.0).all();
    const bool hole = p.x() >= a && p.x() <= b && p.y() >= a && p.y() <= b;
    return box && !hole;
  };
  c.interiorPoints = {{0.1, 0.5, 0.5}, {0.5, 0.9, 0.2}};
  return c;
}

Case annulusCase() {
  const int nr = 3, nt = 24, nz = 3;
  Case c;
  c.name = "annulus";
  c.mesh = annulus(nr, nt, nz, 1234);
  // The walls are the nt-gon prisms through the (float) boundary nodes.
  std::vector<Vec3d> inner, outer;
  for (int b = 0; b < nt; ++b) {
    const double theta = 2.0 * kPi * b / nt;
    inner.push_back(Vec3f(float(std::cos(theta)), float(std::sin(theta)), 0.0f).cast<double>());
    outer.push_back(Vec3f(float(2.0 * std::cos(theta)), float(2.0 * std::sin(theta)), 0.0f).cast<double>());
  }
  c.chord = [=](const Ray& r) {
    double o0 = r.tMin, o1 = r.tMax, i0 = r.tMin, i1 = r.tMax;
    const double out = prismRange(r, outer, 0.0, 1.0, o0, o1) ? o1 - o0 : 0.0;
    const double in = prismRange(r, inner, 0.0, 1.0, i0, i1) ? i1 - i0 : 0.0;
    return out - in;
  };
  c.inside = [=](const Vec3d& p) {
    Ray r;
    r.origin = p;
    r.direction = Vec3d::UnitZ();
    double a0 = 0, a1 = 0, b0 = 0, b1 = 0;
    return p.z() > 0.0 && p.z() < 1.0 && prismRange(r, outer, -1e9, 1e9, a0, a1) &&
           !prismRange(r, inner, -1e9, 1e9, b0, b1);
  };
  c.interiorPoints = {{1.5, 0.0, 0.5}, {-1.2, 0.7, 0.3}, {0.0, -1.9, 0.9}};
  return c;
}

enum class RayKind { Random, Vertex, EdgePoint, AlongEdge, Diagonal, Grazing, AxisAligned, Inside };
const char* kindName(RayKind k) {
  static const char* names[] = {"random", "vertex", "edge point", "along edge",
                                "diagonal", "grazing", "axis aligned", "inside"};
  return names[static_cast<int>(k)];
}

/// Generates test rays of every kind for a mesh.
class RayFactory {
 public:
  explicit RayFactory(const Case& c, std::uint64_t seed) : case_(c), rng_(seed) {
    const Bounds3f b = c.mesh.bounds();
    lo_ = b.lower.cast<double>();
    hi_ = b.upper.cast<double>();
    center_ = 0.5 * (lo_ + hi_);
    radius_ = 2.0 * (hi_ - lo_).norm();
  }

  Ray make(RayKind kind) {
    switch (kind) {
      case RayKind::Random: return toward(lerp(lo_ - 0.1 * (hi_ - lo_), hi_ + 0.1 * (hi_ - lo_)));
      case RayKind::Vertex: return toward(node(randomNode()));
      case RayKind::EdgePoint: {
        const auto [p, q] = randomEdge();
        return toward(p + u() * (q - p));
      }
      case RayKind::AlongEdge: {
        // A ray through both ends of an edge with an interior (jittered) node: it runs along the
        // edge, in the planes of all faces around it.
        for (;;) {
          const auto [p, q] = randomEdge();
          if (!strictlyInside(p) && !strictlyInside(q)) continue;
          Ray r;
          r.direction = (q - p).normalized();
          r.origin = p - (radius_ + 0.5) * r.direction;
          return r;
        }
      }
      case RayKind::Diagonal: {
        // Through a point of a face diagonal (between opposite corners of a face).
        const mesh::Hex& h = case_.mesh.cells[cellDist()];
        const unsigned f = static_cast<unsigned>(faceDist(rng_));
        const Vec3d p = node(h[kHexFaces[f][0]]), q = node(h[kHexFaces[f][2]]);
        const Vec3d s = node(h[kHexFaces[f][1]]), t = node(h[kHexFaces[f][3]]);
        return toward(rng_() % 2 ? p + u() * (q - p) : s + u() * (t - s));
      }
      case RayKind::Grazing: return grazing();
      case RayKind::AxisAligned: {
        const int axis = static_cast<int>(rng_() % 3);
        Vec3d o = lerp(lo_, hi_);
        o[axis] = rng_() % 2 ? lo_[axis] - 1.0 : hi_[axis] + 1.0;
        Ray r;
        r.origin = o;
        r.direction = Vec3d::Zero();
        r.direction[axis] = o[axis] < lo_[axis] ? 1.0 : -1.0;
        return r;
      }
      case RayKind::Inside: {
        Ray r;
        r.origin = case_.interiorPoints[rng_() % case_.interiorPoints.size()];
        r.direction = randomDirection();
        return r;
      }
    }
    return {};
  }

 private:
  double u() { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_); }
  Vec3d lerp(const Vec3d& a, const Vec3d& b) { return a + Vec3d(u(), u(), u()).cwiseProduct(b - a); }
  Vec3d randomDirection() {
    for (;;) {
      const Vec3d d(2 * u() - 1, 2 * u() - 1, 2 * u() - 1);
      if (d.norm() > 0.1 && d.norm() < 1.0) return d.normalized();
    }
  }
  Ray toward(const Vec3d& target) {
    Ray r;
    r.origin = center_ + radius_ * randomDirection();
    r.direction = (target - r.origin).normalized();
    return r;
  }
  Vec3d node(mesh::NodeId id) const { return case_.mesh.points[id].cast<double>(); }
  std::size_t cellDist() { return rng_() % case_.mesh.cells.size(); }
  mesh::NodeId randomNode() {
    const mesh::Hex& h = case_.mesh.cells[cellDist()];
    return h[rng_() % 8];
  }
  std::pair<Vec3d, Vec3d> randomEdge() {
    static const int edges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                     {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
    const mesh::Hex& h = case_.mesh.cells[cellDist()];
    const auto& e = edges[rng_() % 12];
    return {node(h[e[0]]), node(h[e[1]])};
  }
  bool strictlyInside(const Vec3d& p) const {
    return case_.inside(p) && case_.inside(p + Vec3d::Constant(1e-6)) &&
           case_.inside(p - Vec3d::Constant(1e-6));
  }
  Ray grazing() {
    // Alternate: (1) parallel to a bounding face, 1e-9 inside it; (2) through a point of a
    // boundary edge of the box, tangent from outside; (3) through a boundary vertex, from outside.
    const int axis = static_cast<int>(rng_() % 3);
    const int mode = static_cast<int>(rng_() % 3);
    Ray r;
    if (mode == 0) {
      Vec3d o = lerp(lo_, hi_);
      o[axis] = lo_[axis] + 1e-9;
      Vec3d d = randomDirection();
      d[axis] = 0.0;
      r.direction = d.normalized();
      r.origin = o - radius_ * r.direction;
      return r;
    }
    if (mode == 1) {
      const int other = (axis + 1) % 3;
      Vec3d p = lerp(lo_, hi_);
      p[axis] = lo_[axis];
      p[other] = lo_[other];
      Vec3d d = Vec3d::Zero();
      d[axis] = 1.0;
      d[other] = -1.0;
      d[(axis + 2) % 3] = 2 * u() - 1;
      r.direction = d.normalized();
      r.origin = p - radius_ * r.direction;
      return r;
    }
    return toward(node(randomNode()));
  }

  const Case& case_;
  std::mt19937_64 rng_;
  std::uniform_int_distribution<int> faceDist{0, 5};
  Vec3d lo_, hi_, center_;
  double radius_ = 1.0;
};

std::vector<CellInterval> collect(const CellTraversal& traversal, const Ray& ray, TraversalStats& stats) {
  return test::collectIntervals(traversal, ray, stats);
}

double totalLength(const std::vector<CellInterval>& intervals) {
  double sum = 0.0;
  for (const CellInterval& i : intervals) sum += i.length();
  return sum;
}

/// Checks one traversal's intervals against the exact chord and the ordering guarantees.
double gMaxError = 0.0;  ///< Largest |sum - chord| seen, reported at the end of a case.

void checkIntervals(const Case& c, const Ray& ray, const std::vector<CellInterval>& iv,
                    const std::string& what) {
  const double extent = 1.0;
  const double chord = c.chord(ray);
  const double sum = totalLength(iv);
  gMaxError = std::max(gMaxError, std::abs(sum - chord));
  ASSERT_NEAR(sum, chord, 1e-5 * chord + 1e-9 * extent) << what;
  const double sigma = 3.0;
  ASSERT_NEAR(std::exp(-sigma * sum), std::exp(-sigma * chord), 1e-5) << what;
  for (std::size_t k = 0; k < iv.size(); ++k) {
    ASSERT_GT(iv[k].tOut, iv[k].tIn) << what;
    ASSERT_GE(iv[k].tIn, ray.tMin) << what;
    ASSERT_LE(iv[k].tOut, ray.tMax) << what;
    ASSERT_LT(iv[k].cell, c.mesh.cells.size()) << what;
    if (k == 0) continue;
    const double gap = iv[k].tIn - iv[k - 1].tOut;
    ASSERT_GE(gap, -1e-9) << what << ": overlap at interval " << k;
    if (gap > 1e-9) {  // a gap must be outside the mesh (hole or between annulus walls)
      ASSERT_FALSE(c.inside(ray.at(0.5 * (iv[k].tIn + iv[k - 1].tOut))))
          << what << ": gap " << gap << " inside the mesh at interval " << k;
    }
  }
}

/// Intervals longer than `minLength`, with consecutive pieces of one cell merged. Near an edge
/// or a fold line the traversals produce rounding-size intervals (touching cells, or a detour of
/// the walk through the neighbour across a folded face), which they may split differently.
std::vector<CellInterval> substantial(const std::vector<CellInterval>& iv, double minLength) {
  std::vector<CellInterval> out;
  for (const CellInterval& i : iv) {
    if (i.length() <= minLength) continue;
    if (!out.empty() && out.back().cell == i.cell && i.tIn - out.back().tOut <= minLength) {
      out.back().tOut = i.tOut;
    } else {
      out.push_back(i);
    }
  }
  return out;
}

class TraversalTest : public ::testing::TestWithParam<int> {};

Case caseFor(int index) {
  switch (index) {
    case 0: return boxCase(8, 17);
    case 1: return boxCase(5, 0);  // unshuffled node ids: every face split the same way
    case 2: return holeCase();
    default: return annulusCase();
  }
}

TEST_P(TraversalTest, IntervalsMatchExactChordAndEachOther) {
  const Case c = caseFor(GetParam());
  for (mesh::CellId cell = 0; cell < c.mesh.cells.size(); ++cell) {
    ASSERT_GT(mesh::minScaledCornerJacobian(c.mesh, cell), 0.05) << c.name << " cell " << cell;
  }
  const auto walk = makeCellTraversal(c.mesh, TraversalKind::FaceWalk);
  const FaceTopology& walkTopology = dynamic_cast<const FaceWalkTraversal&>(*walk).topology();
  const auto allHits = makeCellTraversal(c.mesh, TraversalKind::AllHits);
  const auto brute = makeCellTraversal(c.mesh, TraversalKind::BruteForce);
  RayFactory rays(c, 1000 + static_cast<std::uint64_t>(GetParam()));
  const RayKind kinds[] = {RayKind::Random,   RayKind::Vertex,  RayKind::EdgePoint,
                           RayKind::AlongEdge, RayKind::Diagonal, RayKind::Grazing,
                           RayKind::AxisAligned, RayKind::Inside};
  TraversalStats walkStats, allStats, bruteStats;
  int hitting = 0;
  for (RayKind kind : kinds) {
    const int count = kind == RayKind::Random || kind == RayKind::Vertex ? 1500 : 500;
    for (int n = 0; n < count; ++n) {
      Ray ray = rays.make(kind);
      if (n % 7 == 3) {  // clip some rays to a part of their chord
        ray.tMin = 0.4 * rays.make(RayKind::Random).origin.norm();
        ray.tMax = ray.tMin + 1.0;
      }
      const std::string what = c.name + ", " + kindName(kind) + " ray " + std::to_string(n);
      const auto b = collect(*walk, ray, walkStats);
      const auto a = collect(*allHits, ray, allStats);
      const auto r = collect(*brute, ray, bruteStats);
      checkIntervals(c, ray, b, what + " (face walk)");
      checkIntervals(c, ray, a, what + " (all hits)");
      // (a) and the reference run the same cell kernel: identical, bit for bit, and in order.
      ASSERT_EQ(a.size(), r.size()) << what;
      for (std::size_t k = 0; k < a.size(); ++k) {
        ASSERT_EQ(a[k].cell, r[k].cell) << what;
        ASSERT_EQ(a[k].tIn, r[k].tIn) << what;
        ASSERT_EQ(a[k].tOut, r[k].tOut) << what;
      }
      // (a) and (b) interval by interval.
      const auto sa = substantial(a, 1e-9), sb = substantial(b, 1e-9);
      ASSERT_EQ(sa.size(), sb.size()) << what;
      for (std::size_t k = 0; k < sa.size(); ++k) {
        ASSERT_EQ(sa[k].cell, sb[k].cell) << what << " interval " << k;
        ASSERT_NEAR(sa[k].tIn, sb[k].tIn, 1e-9) << what << " interval " << k;
        ASSERT_NEAR(sa[k].tOut, sb[k].tOut, 1e-9) << what << " interval " << k;
      }
      // Within the walk, a cell's exit is bitwise the entry of the neighbour it leads to.
      for (std::size_t k = 1; k < b.size(); ++k) {
        if (b[k - 1].exitFace != kNoFace &&
            walkTopology.neighbour(b[k - 1].cell, b[k - 1].exitFace) == b[k].cell &&
            walkTopology.neighbourFace(b[k - 1].cell, b[k - 1].exitFace) == b[k].entryFace) {
          ASSERT_EQ(b[k].tIn, b[k - 1].tOut) << what;
        }
      }
      if (!b.empty()) ++hitting;
    }
  }
  std::printf("%s: %d rays hit, max |sum - chord| = %.3g, face walk fallbacks %llu, starts inside "
              "%llu, visits walk/all-hits/brute %llu/%llu/%llu\n",
              c.name.c_str(), hitting, gMaxError, static_cast<unsigned long long>(walkStats.fallbacks),
              static_cast<unsigned long long>(walkStats.startsInside), static_cast<unsigned long long>(walkStats.cellVisits),
              static_cast<unsigned long long>(allStats.cellVisits), static_cast<unsigned long long>(bruteStats.cellVisits));
  gMaxError = 0.0;
  EXPECT_GT(hitting, 3000) << c.name;
  EXPECT_EQ(walkStats.fallbacks, 0u) << c.name;
  EXPECT_GT(walkStats.startsInside, 400u) << c.name;
  // The all-hits traversal visits far fewer cells than the reference.
  EXPECT_LT(allStats.cellVisits * 4, bruteStats.cellVisits) << c.name;
}

INSTANTIATE_TEST_SUITE_P(Meshes, TraversalTest, ::testing::Values(0, 1, 2, 3));

TEST(Traversal, EarlyTerminationVisitsNoCellBehind) {
  const Case c = boxCase(16, 5);
  const FaceWalkTraversal walk(std::make_shared<const CellGeometry>(c.mesh));
  const AllHitsTraversal allHits(std::make_shared<const CellGeometry>(c.mesh));
  RayFactory rays(c, 77);
  int tested = 0;
  for (int n = 0; n < 300; ++n) {
    const Ray ray = rays.make(RayKind::Random);
    TraversalStats full;
    const auto everything = collect(walk, ray, full);
    if (everything.size() < 8) continue;
    ++tested;
    for (std::size_t k : {std::size_t{1}, std::size_t{3}, everything.size() / 2}) {
      std::vector<CellInterval> got;
      auto sink = makeSink([&](const CellInterval& i) {
        got.push_back(i);
        return got.size() < k;
      });
      TraversalStats walkStats;
      walk.intervals(ray, sink, walkStats);
      ASSERT_EQ(got.size(), k);
      for (std::size_t i = 0; i < k; ++i) ASSERT_EQ(got[i].cell, everything[i].cell);
      // Generic rays have no zero-length touches: exactly k cells were intersected.
      ASSERT_EQ(walkStats.cellVisits, k) << "ray " << n;

      got.clear();
      TraversalStats allStats, allFull;
      allHits.intervals(ray, sink, allStats);
      collect(allHits, ray, allFull);
      ASSERT_EQ(got.size(), k);
      for (std::size_t i = 0; i < k; ++i) ASSERT_EQ(got[i].cell, everything[i].cell);
      if (k == 1 && everything.size() >= 16) {
        // Only the first depth window (about 8 cells deep) was traversed.
        ASSERT_LT(allStats.cellVisits, allFull.cellVisits) << "ray " << n;
        ASSERT_LT(allStats.cellVisits, 8u * 16u) << "ray " << n;
      }
    }
  }
  EXPECT_GT(tested, 100);
}

TEST(Traversal, ParallelRaysGiveTheSameIntervalsAsSerial) {
  const Case c = annulusCase();
  const auto walk = makeCellTraversal(c.mesh);
  RayFactory rays(c, 4242);
  std::vector<Ray> all;
  for (int n = 0; n < 2000; ++n) all.push_back(rays.make(n % 2 ? RayKind::Random : RayKind::Vertex));
  std::vector<std::vector<CellInterval>> serial(all.size()), parallel(all.size());
  TraversalStats unused;
  for (std::size_t i = 0; i < all.size(); ++i) serial[i] = collect(*walk, all[i], unused);
  parallelForChunks(all.size(), 16, [&](std::size_t begin, std::size_t end) {
    TraversalStats local;
    for (std::size_t i = begin; i < end; ++i) parallel[i] = collect(*walk, all[i], local);
  });
  for (std::size_t i = 0; i < all.size(); ++i) {
    ASSERT_EQ(serial[i].size(), parallel[i].size());
    for (std::size_t k = 0; k < serial[i].size(); ++k) {
      ASSERT_EQ(serial[i][k].cell, parallel[i][k].cell);
      ASSERT_EQ(serial[i][k].tIn, parallel[i][k].tIn);
      ASSERT_EQ(serial[i][k].tOut, parallel[i][k].tOut);
    }
  }
}

TEST(Traversal, NonConvexMeshIsReenteredAfterTheHole) {
  const Case c = holeCase();
  const auto walk = makeCellTraversal(c.mesh);
  Ray ray;  // along x through the middle of the hole: solid, hole, solid
  ray.origin = Vec3d(-1.0, 0.5, 0.5);
  ray.direction = Vec3d::UnitX();
  TraversalStats stats;
  const auto iv = collect(*walk, ray, stats);
  ASSERT_FALSE(iv.empty());
  EXPECT_NEAR(totalLength(iv), 1.0 - (double(float(4.0 / 6)) - double(float(2.0 / 6))), 1e-12);
  EXPECT_EQ(stats.entrySearches, 3u);  // entry, re-entry after the hole, none after the far side
}

}  // namespace
}  // namespace vrf::accel
