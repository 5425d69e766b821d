#include "vrf/accel/hex_intersect.h"

#include <bit>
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

/// A corner's position as an integer key that orders like the float comparison of
/// cellRankCode (x, then y, then z): each coordinate's bits made order-preserving, -0 and +0
/// made one. Only for cells without NaN coordinates (a NaN compares unlike any integer).
struct PositionKey {
  std::uint64_t xy = 0;
  std::uint32_t z = 0;
};

std::uint32_t orderedBits(float v) {
  const auto bits = std::bit_cast<std::uint32_t>(v + 0.0f);  // -0 + 0 = +0
  return (bits & 0x80000000u) != 0 ? ~bits : bits | 0x80000000u;
}

/// The diagonal mask of a cell without NaN coordinates, fast: per face the lowest of its four
/// corners by integer keys (three comparisons, no branches), its position's parity the face's
/// bit, as faceSplitCorner gives it. Returns false (leaving the work to cellRankCode) where two
/// compared corners share a position, whose order needs the node ids.
bool fastDiagonalMask(const PositionKey* keys, unsigned& mask) {
  bool tie = false;
  // Corner b is lower than corner a: keys[b] < keys[a]; ties noted.
  const auto lower = [&](unsigned a, unsigned b) {
    const bool sameXy = keys[b].xy == keys[a].xy;
    tie |= sameXy & (keys[b].z == keys[a].z);
    return (keys[b].xy < keys[a].xy) | (sameXy & (keys[b].z < keys[a].z));
  };
  mask = 0;
  for (unsigned face = 0; face < 6; ++face) {
    const auto& q = kHexFaces[face];
    // faceSplitCorner keeps the first of equal ranks; a tie falls back anyway.
    const unsigned low01 = lower(q[0], q[1]) ? 1u : 0u;
    const unsigned low23 = lower(q[2], q[3]) ? 3u : 2u;
    const unsigned corner = lower(q[low01], q[low23]) ? low23 : low01;
    mask |= (corner & 1u) << face;
  }
  return !tie;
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
  parallelForChunks(mesh.cells.size(), 1u << 14, [&](std::size_t begin, std::size_t end) {
    for (std::size_t c = begin; c < end; ++c) {
      const mesh::Hex& nodes = mesh.cells[c];
      PositionKey keys[8];
      bool finite = true;
      for (unsigned i = 0; i < 8; ++i) {
        const Vec3f& p = mesh.points[nodes[i]];
        finite &= !(std::isnan(p.x()) || std::isnan(p.y()) || std::isnan(p.z()));
        keys[i] = {(std::uint64_t{orderedBits(p.x())} << 32) | orderedBits(p.y()), orderedBits(p.z())};
      }
      unsigned mask = 0;
      if (!finite) {
        mask = rankDiagonalMask(cellRankCode(mesh, static_cast<mesh::CellId>(c))) | 1u << kIrregularBit;
      } else if (!fastDiagonalMask(keys, mask)) {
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
