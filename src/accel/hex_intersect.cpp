#include "vrf/accel/hex_intersect.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>

#include "vrf/core/error.h"
#include "vrf/core/huge_pages.h"
#include "vrf/core/parallel.h"

namespace vrf::accel {
namespace {

/// Rank code of one cell: rank[i] = number of its corners that come before corner i in the
/// node order. The order is by position (x, then y, then z), so it depends on the geometry
/// alone: one process and every rank of a distributed run, whatever their node numbering, split
/// each face along the same diagonal. Nodes at the same position (only a degenerate cell has
/// them) are ordered by global id (or index), then by corner, so the ranks stay a permutation.
std::uint32_t cellRankCode(const mesh::HexMesh& mesh, mesh::CellId cell) {
  const mesh::Hex& nodes = mesh.cells[cell];
  const bool global = mesh.globalNodeIds.size() == mesh.points.size();
  const auto before = [&](unsigned j, unsigned i) {
    const Vec3f& a = mesh.points[nodes[j]];
    const Vec3f& b = mesh.points[nodes[i]];
    for (int axis = 0; axis < 3; ++axis)
      if (a[axis] != b[axis]) return a[axis] < b[axis];
    const std::int64_t kj = global ? mesh.globalNodeIds[nodes[j]] : static_cast<std::int64_t>(nodes[j]);
    const std::int64_t ki = global ? mesh.globalNodeIds[nodes[i]] : static_cast<std::int64_t>(nodes[i]);
    return kj < ki || (kj == ki && j < i);
  };
  std::uint32_t code = 0;
  for (unsigned i = 0; i < 8; ++i) {
    std::uint32_t rank = 0;
    for (unsigned j = 0; j < 8; ++j) {
      if (j != i && before(j, i)) ++rank;
    }
    code |= rank << (3u * i);
  }
  return code;
}

/// Whether position b comes before position a in cellRankCode's float order (x, then y, then
/// z), for coordinates without NaN; two equal positions set `tie` (their order needs the node
/// ids). Branches rather than masks: one coordinate almost always decides, and which one is the
/// same for every cell of a regular grid, so the branches predict well (and cost a third of the
/// instructions of comparing order-preserving integer keys).
inline bool positionBefore(const Vec3f& b, const Vec3f& a, bool& tie) {
  if (b.x() != a.x()) return b.x() < a.x();
  if (b.y() != a.y()) return b.y() < a.y();
  if (b.z() != a.z()) return b.z() < a.z();
  tie = true;
  return false;
}

/// The diagonal mask of a cell without NaN coordinates, fast: per face the lowest of its four
/// corners (a tournament of three comparisons), its position's parity the face's bit, as
/// faceSplitCorner gives it. Returns false (leaving the work to cellRankCode) where two compared
/// corners share a position.
bool fastDiagonalMask(const mesh::HexMesh& mesh, const mesh::Hex& nodes, unsigned& mask) {
  // Pointers, not copies: the comparisons read the one or two coordinates they need.
  const Vec3f* p[8];
  for (unsigned i = 0; i < 8; ++i) p[i] = &mesh.points[nodes[i]];
  bool tie = false;
  mask = 0;
#pragma GCC unroll 6
  for (unsigned face = 0; face < 6; ++face) {
    const auto& q = kHexFaces[face];
    const bool low1 = positionBefore(*p[q[1]], *p[q[0]], tie);
    const bool low3 = positionBefore(*p[q[3]], *p[q[2]], tie);
    const Vec3f& first = low1 ? *p[q[1]] : *p[q[0]];
    const Vec3f& second = low3 ? *p[q[3]] : *p[q[2]];
    // The lowest corner is at an odd position (q1 or q3) when the winner of its pair is.
    const bool odd = positionBefore(second, first, tie) ? low3 : low1;
    mask |= static_cast<unsigned>(odd) << face;
  }
  return !tie;
}

/// Whether a node coordinate of the cell is NaN.
bool hasNaN(const mesh::HexMesh& mesh, const mesh::Hex& nodes) {
  bool nan = false;
  for (unsigned i = 0; i < 8; ++i) {
    const Vec3f& p = mesh.points[nodes[i]];
    nan |= std::isnan(p.x()) | std::isnan(p.y()) | std::isnan(p.z());
  }
  return nan;
}

/// The diagonal mask of any rank code.
unsigned rankDiagonalMask(std::uint32_t ranks) {
  unsigned mask = 0;
  for (unsigned face = 0; face < 6; ++face) mask |= (faceSplitCorner(ranks, face) & 1u) << face;
  return mask;
}

}  // namespace

CellGeometry::CellGeometry(const mesh::HexMesh& mesh) : mesh_(&mesh) {
  const auto start = std::chrono::steady_clock::now();
  if (mesh.cells.empty()) throwInputError("mesh", "", "no cells to trace rays through");
  resizeInHugePages(diagonals_, mesh.cells.size());
  // One pass over the nodes first: in a mesh without NaN coordinates (every mesh a reader
  // accepts today) no cell needs its own check.
  std::atomic<bool> anyNaN{false};
  parallelForChunks(mesh.points.size(), 1u << 16, [&](std::size_t begin, std::size_t end) {
    bool nan = false;
    for (std::size_t n = begin; n < end; ++n) {
      const Vec3f& p = mesh.points[n];
      nan |= std::isnan(p.x()) | std::isnan(p.y()) | std::isnan(p.z());
    }
    if (nan) anyNaN = true;
  });
  const bool checkCells = anyNaN.load();
  parallelForChunks(mesh.cells.size(), 1u << 14, [&](std::size_t begin, std::size_t end) {
    for (std::size_t c = begin; c < end; ++c) {
      const mesh::Hex& nodes = mesh.cells[c];
      unsigned mask = 0;
      if (checkCells && hasNaN(mesh, nodes)) {
        mask = rankDiagonalMask(cellRankCode(mesh, static_cast<mesh::CellId>(c))) | 1u << kIrregularBit;
      } else if (!fastDiagonalMask(mesh, nodes, mask)) {
        mask = rankDiagonalMask(cellRankCode(mesh, static_cast<mesh::CellId>(c)));
      }
      diagonals_[c] = static_cast<std::uint8_t>(mask);
    }
  });
  bounds_ = mesh.bounds();
  const Vec3f size = bounds_.upper - bounds_.lower;
  extent_ = static_cast<double>(size.maxCoeff());
  if (!(extent_ > 0.0) || !std::isfinite(extent_)) {
    throwInputError("mesh", "bounds", "mesh has zero or non-finite extent");
  }
  buildSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

SortedTriangle CellGeometry::irregularTriangle(mesh::CellId cell, unsigned face, unsigned which) const {
  return faceTriangle(cellRankCode(*mesh_, cell), face, which);
}

CellTriangles CellGeometry::triangles(mesh::CellId cell) const {
  CellTriangles out;
  if ((diagonals_[cell] >> kIrregularBit) != 0) {
    const std::uint32_t ranks = cellRankCode(*mesh_, cell);
    for (unsigned index = 0; index < 12; ++index) out[index] = faceTriangle(ranks, index / 2u, index % 2u);
    return out;
  }
  for (unsigned index = 0; index < 12; ++index) out[index] = triangle(cell, index / 2u, index % 2u);
  return out;
}

ShearedRay::ShearedRay(const Ray& ray) : origin(ray.origin) {
  const Vec3d& d = ray.direction;
  kz = 0;
  if (std::abs(d[1]) > std::abs(d[kz])) kz = 1;
  if (std::abs(d[2]) > std::abs(d[kz])) kz = 2;
  kx = (kz + 1) % 3;
  ky = (kx + 1) % 3;
  if (d[kz] < 0.0) std::swap(kx, ky);  // keeps the winding of triangles in the projection
  sx = d[kx] / d[kz];
  sy = d[ky] / d[kz];
  sz = 1.0 / d[kz];
}

double exactEdgeFunction(const ShearedVertex& p, const ShearedVertex& q) {
  // a*b - c*d with both products split into value + exact rounding error. In this branch the
  // products agree to a few ulps, so a - b is exact (Sterbenz) and the sign of the sum is right.
  // Every operation is sign-symmetric, so swapping p and q negates the result exactly.
  const double a = q.x * p.y;
  const double ea = std::fma(q.x, p.y, -a);
  const double b = q.y * p.x;
  const double eb = std::fma(q.y, p.x, -b);
  const double e = (a - b) + (ea - eb);
  if (e != 0.0) return e;
  // Origin moved to (eps, eps^2): E + eps (q.y - p.y) + eps^2 (p.x - q.x). A floating-point
  // difference has the exact sign of the true one, so the first non-zero term decides.
  // The magnitude is tiny but far from the denormals FTZ/DAZ would flush.
  constexpr double kTiny = 1e-200;
  if (q.y != p.y) return q.y > p.y ? kTiny : -kTiny;
  if (p.x != q.x) return p.x > q.x ? kTiny : -kTiny;
  return 0.0;  // p == q: a degenerate edge
}

bool clipToBounds(const Ray& ray, const Vec3d& lower, const Vec3d& upper, double& t0, double& t1) {
  for (int axis = 0; axis < 3; ++axis) {
    const double d = ray.direction[axis];
    const double o = ray.origin[axis];
    if (d == 0.0) {
      if (o < lower[axis] || o > upper[axis]) return false;
      continue;
    }
    // Divided, not multiplied by 1/d: the correctly rounded slab ends (the renderer's region
    // clip and the traversals' mesh clip are one function, and the renderer's samples were
    // always bounded by the quotients).
    double tNear = (lower[axis] - o) / d;
    double tFar = (upper[axis] - o) / d;
    if (tNear > tFar) std::swap(tNear, tFar);
    t0 = std::max(t0, tNear);
    t1 = std::min(t1, tFar);
  }
  return t0 <= t1;
}

}  // namespace vrf::accel
