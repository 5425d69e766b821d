#include "vrf/accel/hex_intersect.h"

#include <bit>
#include <chrono>
#include <cmath>
#include <limits>

#include "vrf/core/error.h"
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

/// The rank code of cellRankCode, fast: integer keys compared without branches. Returns false
/// (leaving the work to cellRankCode and slowTriangleCodes) for a cell with a NaN coordinate or
/// two corners at one position, where the order needs the node ids.
bool fastCellRankCode(const mesh::HexMesh& mesh, mesh::CellId cell, std::uint32_t& code) {
  const mesh::Hex& nodes = mesh.cells[cell];
  PositionKey keys[8];
  bool finite = true;
  for (unsigned i = 0; i < 8; ++i) {
    const Vec3f& p = mesh.points[nodes[i]];
    finite &= !(std::isnan(p.x()) || std::isnan(p.y()) || std::isnan(p.z()));
    keys[i] = {(std::uint64_t{orderedBits(p.x())} << 32) | orderedBits(p.y()), orderedBits(p.z())};
  }
  if (!finite) return false;
  code = 0;
  unsigned ties = 0;
  for (unsigned i = 0; i < 8; ++i) {
    unsigned rank = 0;
    for (unsigned j = 0; j < 8; ++j) {
      const bool sameXy = keys[j].xy == keys[i].xy;
      rank += static_cast<unsigned>((keys[j].xy < keys[i].xy) | (sameXy & (keys[j].z < keys[i].z)));
      ties += static_cast<unsigned>(sameXy & (keys[j].z == keys[i].z));
    }
    code |= rank << (3u * i);
  }
  return ties == 8;  // each corner equals itself only
}

/// The triangle-code words of any rank code, face by face (with a NaN coordinate the ranks need
/// not be a permutation, which the table below assumes).
std::array<std::uint64_t, 2> slowTriangleCodes(std::uint32_t ranks) {
  std::array<std::uint64_t, 2> code{0, 0};
  for (unsigned index = 0; index < 12; ++index) {
    const SortedTriangle t = faceTriangle(ranks, index / 2u, index % 2u);
    const std::uint64_t bits = t.a | (t.b << 3u) | (t.c << 6u) | (t.odd ? 1u << 9u : 0u);
    code[index / 6u] |= bits << (10u * (index % 6u));
  }
  for (unsigned face = 0; face < 6; ++face) {
    if ((faceSplitCorner(ranks, face) & 1u) != 0)
      code[face / 3u] |= std::uint64_t{1} << (CellGeometry::kDiagonalShift + face % 3u);
  }
  return code;
}

/// Bits of one face in the triangle-code words, for each relative order of its four corners'
/// ranks: the two triangles (10 bits each, at 20 * (face % 3)) and the diagonal bit (at
/// kDiagonalShift + face % 3), as faceTriangle and faceSplitCorner give them. Indexed by face
/// and by the order, o0 + 4 o1 + 16 o2 + 64 o3, o_i the number of the face's corners ranked
/// below corner i of kHexFaces.
class FaceCodeTable {
 public:
  FaceCodeTable() {
    for (unsigned face = 0; face < 6; ++face) {
      for (unsigned order = 0; order < 256; ++order) {
        const unsigned o[4] = {order & 3u, (order >> 2) & 3u, (order >> 4) & 3u, (order >> 6) & 3u};
        if ((1u << o[0] | 1u << o[1] | 1u << o[2] | 1u << o[3]) != 15u) continue;  // not a permutation
        // A rank code with these relative ranks on the face (the other corners above them).
        std::uint32_t rankCode = 0;
        unsigned next = 4;
        for (unsigned corner = 0; corner < 8; ++corner) {
          unsigned rank = next;
          for (unsigned i = 0; i < 4; ++i)
            if (kHexFaces[face][i] == corner) rank = o[i];
          if (rank == next) ++next;
          rankCode |= rank << (3u * corner);
        }
        std::uint64_t bits = 0;
        for (unsigned which = 0; which < 2; ++which) {
          const SortedTriangle t = faceTriangle(rankCode, face, which);
          const std::uint64_t triangle = t.a | (t.b << 3u) | (t.c << 6u) | (t.odd ? 1u << 9u : 0u);
          bits |= triangle << (10u * ((face * 2u + which) % 6u));
        }
        if ((faceSplitCorner(rankCode, face) & 1u) != 0)
          bits |= std::uint64_t{1} << (CellGeometry::kDiagonalShift + face % 3u);
        bits_[face][order] = bits;
      }
    }
  }

  /// The triangle-code words of a cell with the given rank code.
  std::array<std::uint64_t, 2> codes(std::uint32_t rankCode) const {
    std::array<std::uint64_t, 2> code{0, 0};
    for (unsigned face = 0; face < 6; ++face) {
      const auto& q = kHexFaces[face];
      const unsigned r[4] = {nodeRank(rankCode, q[0]), nodeRank(rankCode, q[1]), nodeRank(rankCode, q[2]),
                             nodeRank(rankCode, q[3])};
      unsigned order = 0;
      for (unsigned i = 0; i < 4; ++i) {
        const unsigned below = static_cast<unsigned>(r[0] < r[i]) + static_cast<unsigned>(r[1] < r[i]) +
                               static_cast<unsigned>(r[2] < r[i]) + static_cast<unsigned>(r[3] < r[i]);
        order |= below << (2u * i);
      }
      code[face / 3u] |= bits_[face][order];
    }
    return code;
  }

 private:
  std::uint64_t bits_[6][256] = {};
};

}  // namespace

CellGeometry::CellGeometry(const mesh::HexMesh& mesh) : mesh_(&mesh) {
  const auto start = std::chrono::steady_clock::now();
  if (mesh.cells.empty()) throwInputError("mesh", "", "no cells to trace rays through");
  triangleCodes_ = std::vector<std::array<std::uint64_t, 2>>(mesh.cells.size());
  static const FaceCodeTable table;
  parallelForChunks(mesh.cells.size(), 1u << 14, [&](std::size_t begin, std::size_t end) {
    for (std::size_t c = begin; c < end; ++c) {
      const auto cell = static_cast<mesh::CellId>(c);
      std::uint32_t ranks = 0;
      triangleCodes_[c] = fastCellRankCode(mesh, cell, ranks) ? table.codes(ranks) : slowTriangleCodes(cellRankCode(mesh, cell));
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
