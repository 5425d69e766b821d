#pragma once
/// \file Watertight ray / hex-cell intersection: the geometric kernel every traversal shares.
///
/// Faces. A hex has six faces, numbered as VTK's vtkHexahedron does (kHexFaces below): 0 = x-, 1 =
/// x+, 2 = y-, 3 = y+, 4 = z-, 5 = z+ in parametric terms, each listed counter-clockwise seen from
/// outside the cell. A face is in general a non-planar bilinear quad, so it is split into two
/// triangles along the diagonal through its first node in the node order: by position (x, then y,
/// then z; ties, only in degenerate cells, by global node id or index). The order depends neither
/// on which cell looks at the face nor on the node numbering, so the two cells sharing a face
/// split it identically, in one process and on every rank of a distributed run, and the union of
/// all cells is a closed polyhedral complex with no gaps or overlaps.
///
/// Triangles. A ray is tested against a triangle with the Woop-Benthin-Wald watertight scheme: the
/// ray is sheared to the +z axis once (ShearedRay), every vertex is sheared on its own
/// (shearVertex), and the three 2D edge functions decide inside/outside. Each edge function is a
/// function of its two endpoints only, exactly antisymmetric under swapping them, and has an exact
/// sign (a floating-point filter with an error-free fallback). So of two triangles sharing an edge
/// the ray hits at least one, and a point strictly on one side of the edge is in exactly one: no
/// ray falls through a crack nor is counted twice, through edges and vertices included. The
/// vertices of every triangle are put in node order before the test, so both cells sharing a
/// triangle compute a bitwise identical t; the orientation (entering/exiting this cell) comes from
/// the sign of the determinant and the parity of that reordering.
///
/// The code relies on IEEE double arithmetic without FMA contraction (ISO C++ mode; GCC's default
/// for -std=c++20 is -ffp-contract=off). Do not build this module with -ffast-math.

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "vrf/accel/ray.h"
#include "vrf/core/tolerances.h"
#include "vrf/core/types.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/mesh/hex_topology.h"

namespace vrf::accel {

/// Local node indices of the six faces of a VTK_HEXAHEDRON, counter-clockwise seen from outside.
inline constexpr std::array<std::array<std::uint8_t, 4>, 6> kHexFaces{{
    {0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 3, 2, 1}, {4, 5, 6, 7}}};

/// A ray prepared for watertight tests: the dominant axis kz and the shear that maps the direction
/// to +z (Woop, Benthin, Wald 2013). kx/ky are swapped for negative dz to keep the winding.
struct ShearedRay {
  Vec3d origin;
  int kx = 0, ky = 1, kz = 2;
  double sx = 0.0, sy = 0.0, sz = 1.0;

  /// Prepares `ray` (its direction must be non-zero).
  explicit ShearedRay(const Ray& ray);
};

/// A vertex in the sheared frame of a ray: (x, y) is its offset from the ray in the projection
/// plane and z its ray parameter as if it lay on the ray.
struct ShearedVertex {
  double x = 0.0, y = 0.0, z = 0.0;
};

/// Shears one node position. A pure function of (ray, node): every triangle sees the same value.
inline ShearedVertex shearVertex(const ShearedRay& ray, const Vec3f& p) {
  const double ax = static_cast<double>(p[ray.kx]) - ray.origin[ray.kx];
  const double ay = static_cast<double>(p[ray.ky]) - ray.origin[ray.ky];
  const double az = static_cast<double>(p[ray.kz]) - ray.origin[ray.kz];
  return {ax - ray.sx * az, ay - ray.sy * az, ray.sz * az};
}

/// Exact-sign value of q.x*p.y - q.y*p.x for the rare near-zero case (error-free products),
/// with exact zeros resolved by symbolic perturbation (see edgeFunction).
double exactEdgeFunction(const ShearedVertex& p, const ShearedVertex& q);

/// The 2D edge function of edge p->q at the ray (the origin of the projection plane):
/// q.x*p.y - q.y*p.x. Exactly antisymmetric (edgeFunction(q,p) == -edgeFunction(p,q)), with the
/// exact sign, and never zero for p != q: outside a band of a few ulps around zero the plain
/// evaluation is trusted; inside it an error-free evaluation decides, and an exact zero (the ray
/// passes exactly through the edge's line, common for rays aimed at vertices) takes the sign of a
/// symbolic perturbation of the ray by (eps, eps^2) in the projection plane, returned as a tiny
/// value of that sign. The perturbation is a real (infinitesimal) move of the ray, so every
/// predicate stays consistent and a ray through an edge or vertex behaves like a generic ray.
inline double edgeFunction(const ShearedVertex& p, const ShearedVertex& q) {
  const double a = q.x * p.y;
  const double b = q.y * p.x;
  const double e = a - b;
  // |fl(a - b) - (q.x p.y - q.y p.x)| <= 2u(|a| + |b|) with u = 2^-53; 1e-15 leaves margin.
  if (std::abs(e) > 1e-15 * (std::abs(a) + std::abs(b))) return e;
  return exactEdgeFunction(p, q);
}

/// A triangle of a cell face as local node indices in key order, plus whether that order is an
/// odd permutation of the face's outward order.
struct SortedTriangle {
  std::uint8_t a = 0, b = 0, c = 0;
  bool odd = false;
};

/// Rank of local node `node` in a rank code.
inline unsigned nodeRank(std::uint32_t rankCode, unsigned node) { return (rankCode >> (3u * node)) & 7u; }

/// Position (0..3, in kHexFaces order) of the lowest-ranked node of face `face`: the face is split
/// along the diagonal from it, (q0, q2) for an even position, (q1, q3) for an odd one.
inline unsigned faceSplitCorner(std::uint32_t rankCode, unsigned face) {
  const auto& q = kHexFaces[face];
  unsigned c0 = 0;
  for (unsigned i = 1; i < 4; ++i) {
    if (nodeRank(rankCode, q[i]) < nodeRank(rankCode, q[c0])) c0 = i;
  }
  return c0;
}

/// Triangle `which` (0 or 1) of face `face` of a cell with the given rank code. The face is split
/// along the diagonal through its lowest-ranked node n0: triangles (n0, n1, n2) and (n0, n2, n3) in
/// the face's outward cyclic order starting at n0.
inline SortedTriangle faceTriangle(std::uint32_t rankCode, unsigned face, unsigned which) {
  const auto& q = kHexFaces[face];
  const unsigned c0 = faceSplitCorner(rankCode, face);
  std::uint8_t v[3] = {q[c0], q[(c0 + 1u + which) & 3u], q[(c0 + 2u + which) & 3u]};
  // Three-element sort by rank, counting swaps for the parity.
  bool odd = false;
  auto order = [&](int i, int j) {
    if (nodeRank(rankCode, v[i]) > nodeRank(rankCode, v[j])) {
      std::swap(v[i], v[j]);
      odd = !odd;
    }
  };
  order(0, 1);
  order(1, 2);
  order(0, 1);
  return {v[0], v[1], v[2], odd};
}

/// The 12 triangles of a cell (face * 2 + which), as faceTriangle() gives them.
using CellTriangles = std::array<SortedTriangle, 12>;

/// Read-only view of a mesh plus the per-cell data the intersection kernel needs: one byte per
/// cell, the diagonal that splits each face (bits 0..5) and whether the cell has a NaN
/// coordinate (bit kIrregularBit). A face's triangles in key order are derived where they are
/// needed from the corner positions, with the same node order as the rank code (x, then y, then
/// z; then global id or index; then corner): the split corner is one of the two ends of the
/// stored diagonal (one comparison) and a triangle's other two corners are put in order (one
/// more). So triangle() equals faceTriangle() on the cell's ranks, bit for bit, at 1 instead of
/// 16 bytes per cell. The mesh must outlive this object and must not change.
class CellGeometry {
 public:
  /// Computes the diagonal masks in parallel. Throws InputError if the mesh has no cells.
  explicit CellGeometry(const mesh::HexMesh& mesh);

  /// The mesh this view reads.
  const mesh::HexMesh& mesh() const { return *mesh_; }
  /// Number of cells.
  std::size_t cellCount() const { return mesh_->cells.size(); }
  /// Node coordinates.
  const Vec3f& point(mesh::NodeId node) const { return mesh_->points[node]; }
  /// Connectivity of a cell.
  const mesh::Hex& cell(mesh::CellId cell) const { return mesh_->cells[cell]; }
  /// Whether local corner j of `cell` comes before corner i in the node order of the rank code.
  /// A strict total order on the corners of a cell without NaN coordinates.
  bool cornerBefore(mesh::CellId cell, unsigned j, unsigned i) const {
    const mesh::Hex& nodes = mesh_->cells[cell];
    const Vec3f& a = mesh_->points[nodes[j]];
    const Vec3f& b = mesh_->points[nodes[i]];
    if (a.x() != b.x()) return a.x() < b.x();
    if (a.y() != b.y()) return a.y() < b.y();
    if (a.z() != b.z()) return a.z() < b.z();
    return tiedCornerBefore(nodes, j, i);
  }
  /// Triangle `which` of face `face` of `cell`: the same as faceTriangle() on the cell's ranks.
  SortedTriangle triangle(mesh::CellId cell, unsigned face, unsigned which) const {
    const unsigned flags = diagonals_[cell];
    if ((flags >> kIrregularBit) != 0) return irregularTriangle(cell, face, which);
    const auto& q = kHexFaces[face];
    const unsigned d = (flags >> face) & 1u;
    // faceSplitCorner: the lower of the diagonal's two ends.
    const unsigned c0 = cornerBefore(cell, q[d + 2u], q[d]) ? d + 2u : d;
    return orderedTriangle(cell, q[c0], q[(c0 + 1u + which) & 3u], q[(c0 + 2u + which) & 3u]);
  }
  /// Triangle `half` (0: (q_d, q_d+1, q_d+2), 1: (q_d, q_d+2, q_d+3) in kHexFaces order, d the
  /// face's diagonal) of face `face` in key order, and in `which` its number for triangle().
  SortedTriangle diagonalTriangle(mesh::CellId cell, unsigned face, unsigned half, unsigned& which) const {
    const unsigned flags = diagonals_[cell];
    const auto& q = kHexFaces[face];
    const unsigned d = (flags >> face) & 1u;
    if ((flags >> kIrregularBit) != 0) {
      // Triangle 0 starts at the split corner; it is half 0 when that corner is q_d.
      which = half ^ static_cast<unsigned>(irregularTriangle(cell, face, 0).a != q[d]);
      return irregularTriangle(cell, face, which);
    }
    const bool far = cornerBefore(cell, q[d + 2u], q[d]);
    which = half ^ static_cast<unsigned>(far);
    const unsigned c0 = far ? d + 2u : d;
    return orderedTriangle(cell, q[c0], q[(c0 + 1u + which) & 3u], q[(c0 + 2u + which) & 3u]);
  }
  /// All 12 triangles of `cell` (face * 2 + which).
  CellTriangles triangles(mesh::CellId cell) const;
  /// Which diagonal splits each face: bit f set when face f of `cell` is split along its nodes
  /// (1, 3) of kHexFaces, clear for (0, 2).
  unsigned diagonalMask(mesh::CellId cell) const { return diagonals_[cell] & 63u; }
  /// Bit of the per-cell byte that marks a cell with a NaN coordinate, whose ranks need not be a
  /// permutation: its triangles come from the rank code itself.
  static constexpr unsigned kIrregularBit = 7;
  /// Bounds of all nodes.
  const Bounds3f& bounds() const { return bounds_; }
  /// Longest side of the bounds: the length scale of tolerances.
  double extent() const { return extent_; }
  /// Tolerance on t for "the same point" along a ray near parameter t (core/tolerances.h).
  double tieTolerance(double t) const { return kTieTolerance * (extent_ + std::abs(t)); }
  /// Bytes of the data this object adds to the mesh.
  std::size_t memoryBytes() const { return diagonals_.size() * sizeof(diagonals_[0]); }
  /// Wall seconds the constructor took (the diagonal masks).
  double buildSeconds() const { return buildSeconds_; }

 private:
  /// cornerBefore for two corners at one position: by global id (or index), then corner.
  bool tiedCornerBefore(const mesh::Hex& nodes, unsigned j, unsigned i) const {
    const bool global = mesh_->globalNodeIds.size() == mesh_->points.size();
    const std::int64_t kj = global ? mesh_->globalNodeIds[nodes[j]] : static_cast<std::int64_t>(nodes[j]);
    const std::int64_t ki = global ? mesh_->globalNodeIds[nodes[i]] : static_cast<std::int64_t>(nodes[i]);
    return kj < ki || (kj == ki && j < i);
  }
  /// The triangle (v0, v1, v2), v0 its lowest corner, in key order: faceTriangle's three-element
  /// sort, of which only the exchange of v1 and v2 can happen.
  SortedTriangle orderedTriangle(mesh::CellId cell, std::uint8_t v0, std::uint8_t v1, std::uint8_t v2) const {
    if (cornerBefore(cell, v2, v1)) return {v0, v2, v1, true};
    return {v0, v1, v2, false};
  }
  /// triangle() of a cell with a NaN coordinate: faceTriangle() on its rank code.
  SortedTriangle irregularTriangle(mesh::CellId cell, unsigned face, unsigned which) const;

  const mesh::HexMesh* mesh_;
  std::vector<std::uint8_t> diagonals_;
  Bounds3f bounds_;
  double extent_ = 0.0;
  double buildSeconds_ = 0.0;
};

/// Watertight ray-triangle test on vertices A, B, C in key order. On a hit sets t (the ray
/// parameter) and `exiting` (the ray leaves the cell whose outward order has parity `odd`).
/// A ray lying in the triangle's plane never hits it.
inline bool intersectSortedTriangle(const ShearedVertex& A, const ShearedVertex& B,
                                    const ShearedVertex& C, bool odd, double& t, bool& exiting) {
  const double u = edgeFunction(B, C);
  const double v = edgeFunction(C, A);
  if ((u < 0.0 && v > 0.0) || (u > 0.0 && v < 0.0)) return false;
  const double w = edgeFunction(A, B);
  if ((u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0)) return false;
  const double det = u + v + w;
  if (det == 0.0) return false;
  t = (u * A.z + v * B.z + w * C.z) / det;
  // For an outward counter-clockwise triangle the determinant is negative when the ray leaves.
  exiting = (det < 0.0) != odd;
  return true;
}

/// One ray-triangle hit on a cell's boundary.
struct FaceHit {
  double t = 0.0;
  std::uint8_t face = 0;    ///< Face 0..5 of the cell.
  std::uint8_t which = 0;   ///< Triangle 0 or 1 of that face.
  bool exiting = false;     ///< True where the ray leaves the cell.
};

/// Most hits a cell can produce (12 triangles).
inline constexpr int kMaxCellHits = 12;
/// Most intervals one cell can produce along one ray (a folded cell is entered up to 6 times).
inline constexpr int kMaxCellIntervals = 6;

/// The 18 edges of a cell's triangulation: its 12 hex edges (slots 0..11, mesh::kHexEdges, each
/// run from its lower to its higher node) and one diagonal per face (slot 12 + face).
/// kCellEdgeSlot[i][j] is the slot of local nodes i, j (either order; both possible diagonals of a
/// face share its slot, since a cell uses one of them).
inline constexpr auto kCellEdgeSlot = [] {
  std::array<std::array<std::uint8_t, 8>, 8> slot{};
  for (std::uint8_t e = 0; e < 12; ++e) {
    slot[mesh::kHexEdges[e][0]][mesh::kHexEdges[e][1]] = e;
    slot[mesh::kHexEdges[e][1]][mesh::kHexEdges[e][0]] = e;
  }
  for (std::uint8_t f = 0; f < 6; ++f) {
    const auto& q = kHexFaces[f];
    slot[q[0]][q[2]] = slot[q[2]][q[0]] = static_cast<std::uint8_t>(12 + f);
    slot[q[1]][q[3]] = slot[q[3]][q[1]] = static_cast<std::uint8_t>(12 + f);
  }
  return slot;
}();

/// Intersects the ray with the 12 triangles of `cell`; writes the hits in face order to `hits`
/// and returns their number; with kExitsOnly, only the hits where the ray leaves the cell.
///
/// A triangulated hex has 18 distinct edges, each used by two to four triangle tests, so their
/// edge functions are evaluated once per cell (for the edge from the lower to the higher local
/// node) and negated where a triangle runs the edge the other way. Negation is exact
/// (edgeFunction is exactly antisymmetric), so every triangle sees bitwise the values it would
/// compute itself and the result equals testing the triangles one by one.
template <bool kExitsOnly = false>
inline int intersectCell(const CellGeometry& geometry, mesh::CellId cell, const ShearedRay& ray, FaceHit* hits) {
  const mesh::Hex& nodes = geometry.cell(cell);
  ShearedVertex v[8];
  for (unsigned i = 0; i < 8; ++i) v[i] = shearVertex(ray, geometry.point(nodes[i]));
  double edge[18];
  for (unsigned e = 0; e < 12; ++e) edge[e] = edgeFunction(v[mesh::kHexEdges[e][0]], v[mesh::kHexEdges[e][1]]);
  const unsigned diagonals = geometry.diagonalMask(cell);
  for (unsigned face = 0; face < 6; ++face) {
    const auto& q = kHexFaces[face];
    const bool odd = ((diagonals >> face) & 1u) != 0;
    const std::uint8_t i = odd ? q[1] : q[0], j = odd ? q[3] : q[2];
    edge[12 + face] = edgeFunction(v[std::min(i, j)], v[std::max(i, j)]);
  }
  // edgeFunction(v[p], v[q]) from the table.
  const auto directed = [&edge](unsigned p, unsigned q) {
    const double e = edge[kCellEdgeSlot[p][q]];
    return p < q ? e : -e;
  };
  // The tests of intersectSortedTriangle on the shared edge values, for all 12 triangles
  // without a branch (their outcomes are data-dependent and would be mispredicted): a bit per
  // hit triangle, then only the hits are visited, in triangle (face) order.
  double u[12], w1[12], w2[12];
  unsigned hitMask = 0;
  bool odd[12];
  std::uint8_t a[12], b[12], c[12];
  const CellTriangles triangles = geometry.triangles(cell);
  for (unsigned index = 0; index < 12; ++index) {
    const SortedTriangle tri = triangles[index];
    a[index] = tri.a;
    b[index] = tri.b;
    c[index] = tri.c;
    odd[index] = tri.odd;
    u[index] = directed(tri.b, tri.c);
    w1[index] = directed(tri.c, tri.a);
    w2[index] = directed(tri.a, tri.b);
    const bool anyNegative = (u[index] < 0.0) | (w1[index] < 0.0) | (w2[index] < 0.0);
    const bool anyPositive = (u[index] > 0.0) | (w1[index] > 0.0) | (w2[index] > 0.0);
    const double det = u[index] + w1[index] + w2[index];
    const bool exiting = (det < 0.0) != tri.odd;
    const bool hit = !(anyNegative & anyPositive) & (det != 0.0) & (!kExitsOnly | exiting);
    hitMask |= static_cast<unsigned>(hit) << index;
  }
  int count = 0;
  for (; hitMask != 0; hitMask &= hitMask - 1) {
    const auto index = static_cast<unsigned>(std::countr_zero(hitMask));
    const double det = u[index] + w1[index] + w2[index];
    FaceHit& hit = hits[count++];
    hit.t = (u[index] * v[a[index]].z + w1[index] * v[b[index]].z + w2[index] * v[c[index]].z) / det;
    hit.exiting = (det < 0.0) != odd[index];
    hit.face = static_cast<std::uint8_t>(index / 2u);
    hit.which = static_cast<std::uint8_t>(index % 2u);
  }
  return count;
}

/// Turns one cell's hits into its intervals along the whole line, sorted by t. Hits within
/// `tolerance` of each other are one event (a ray through an edge or vertex of the cell, where
/// rounding leaves the order of the crossings unknown): across such a cluster only the net count
/// of entries minus exits matters, since the crossings alternate along the (perturbed) ray and the
/// stretches between them have zero length. An interval opens when the depth goes 0 -> 1 and
/// closes when it returns to 0; zero-length ones are dropped. Sorts `hits`; returns the count.
inline int pairCellHits(FaceHit* hits, int count, mesh::CellId cell, double tolerance,
                        CellInterval* out) {
  for (int i = 1; i < count; ++i) {  // insertion sort: at most 12 hits, usually 2
    const FaceHit h = hits[i];
    int j = i - 1;
    while (j >= 0 && hits[j].t > h.t) {
      hits[j + 1] = hits[j];
      --j;
    }
    hits[j + 1] = h;
  }
  int intervals = 0;
  int depth = 0;
  for (int i = 0; i < count;) {
    int end = i + 1;
    while (end < count && hits[end].t - hits[end - 1].t <= tolerance) ++end;
    int net = 0;
    int firstIn = -1, lastOut = -1;
    for (int k = i; k < end; ++k) {
      if (hits[k].exiting) {
        --net;
        lastOut = k;
      } else {
        ++net;
        if (firstIn < 0) firstIn = k;
      }
    }
    const int next = std::clamp(depth + net, 0, 1);
    if (depth == 0 && next == 1) {
      out[intervals].tIn = hits[firstIn].t;
      out[intervals].entryFace = hits[firstIn].face;
    } else if (depth == 1 && next == 0) {
      if (hits[lastOut].t > out[intervals].tIn) {
        out[intervals].tOut = hits[lastOut].t;
        out[intervals].exitFace = hits[lastOut].face;
        out[intervals].cell = cell;
        ++intervals;
      }
    }
    depth = next;
    i = end;
  }
  return intervals;
}

/// Intersects `ray` with the box [lower, upper] (slab test in double, each slab end the correctly
/// rounded quotient (bound - origin) / direction) and clips [t0, t1] to it; returns false if the
/// clipped range is empty. An axis the ray runs parallel to clips nothing when the origin lies
/// within the slab (bounds included) and empties the range otherwise. ray.tMin/tMax are not
/// used: pass them (or +-infinity) as t0, t1. The one slab test of vrf: the traversals' mesh and
/// BVH clips and the renderer's per-rank region clip.
bool clipToBounds(const Ray& ray, const Vec3d& lower, const Vec3d& upper, double& t0, double& t1);

}  // namespace vrf::accel
