#include "vrf/accel/cell_exit_test.h"

#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace vrf::accel {

static_assert(sizeof(Vec3f) == 3 * sizeof(float), "the kernels read node positions as x, y, z floats");
static_assert([] {
  for (int f = 0; f < 6; ++f)
    for (int i = 0; i < 4; ++i)
      if (exit_kernel::kFaces[f][i] != kHexFaces[f][i]) return false;
  for (int e = 0; e < 12; ++e)
    for (int i = 0; i < 2; ++i)
      if (exit_kernel::kEdges[e][i] != mesh::kHexEdges[e][i]) return false;
  return true;
}(), "exit_kernel.h's tables must follow kHexFaces and mesh::kHexEdges");

namespace exit_kernel {
namespace {

/// max as the SSE/AVX max instructions compute it (b when either is NaN), so that both kernels
/// round the bound identically.
float maxOf(float a, float b) { return a > b ? a : b; }

/// The bound on |float edge function - double path's exact one| for a cell (the same formula,
/// operation for operation, is in exit_kernel_avx2.cpp). With u = 2^-24, M >= |x|, |y| of the
/// float sheared nodes and D >= |p_i - p_0| per axis:
/// - each float sheared coordinate x0 + ((p - p0)_x - sx (p - p0)_z) is within
///   eps = u (2 M + 6 D) (1 + O(u)) + doubleError of the double path's (x0 rounded from it, the
///   differences, the product and the two sums, with |sx|, |sy| <= 1, plus the double path's own
///   rounding of both node 0 and node i against exact arithmetic);
/// - q.x p.y - q.y p.x then differs by at most 4 u M^2 (1 + u) (two products and a difference)
///   plus 4 eps M + 6 eps^2 (the coordinates' errors).
/// The factors 1.001 and 1.01 cover the rounding of this evaluation itself; the absolute terms
/// cover flush-to-zero (the walk runs with FTZ/DAZ), below the float normal range. An infinite
/// or NaN bound makes every edge uncertain.
float cellBound(float m, float d, float doubleError) {
  constexpr float kU = 0x1p-24f;
  const float eps = ((2.0f * m + 6.0f * d) * (1.001f * kU) + doubleError) + 0x1p-120f;
  return (((4.01f * kU) * m) * m + (4.0f * eps) * m + (6.0f * eps) * eps) * 1.01f + 0x1p-118f;
}

}  // namespace

std::uint32_t exitCandidates(std::uint32_t negative, unsigned diagonals) {
  // The two existing candidates of each face (the AVX2 kernel tests all 24 and masks).
  std::uint32_t exits = 0;
#pragma GCC unroll 6
  for (unsigned face = 0; face < 6; ++face) {
    const unsigned first = 4 * face + 2 * ((diagonals >> face) & 1u);
    const CandidateTriangle& t0 = kCandidates[first];
    const CandidateTriangle& t1 = kCandidates[first + 1];
    exits |= (static_cast<std::uint32_t>((negative & t0.slots) == t0.negative) |
              static_cast<std::uint32_t>((negative & t1.slots) == t1.negative) << 1)
             << first;
  }
  return exits;
}

CellSigns cellSignsPortable(const float* points, const std::uint32_t* nodes, const RayFrame& ray, float x0,
                            float y0, unsigned diagonals) {
  const float* p0 = points + 3 * std::size_t{nodes[0]};
  const float p0x = p0[ray.kx], p0y = p0[ray.ky], p0z = p0[ray.kz];
  float x[8], y[8];
  float m = 0.0f, d = 0.0f;
  // Unrolled, so that the slot tables below become constant register indices.
#pragma GCC unroll 8
  for (unsigned i = 0; i < 8; ++i) {
    const float* p = points + 3 * std::size_t{nodes[i]};
    const float dx = p[ray.kx] - p0x, dy = p[ray.ky] - p0y, dz = p[ray.kz] - p0z;
    x[i] = x0 + (dx - ray.sx * dz);
    y[i] = y0 + (dy - ray.sy * dz);
    m = maxOf(m, maxOf(std::abs(x[i]), std::abs(y[i])));
    d = maxOf(d, maxOf(std::abs(dx), maxOf(std::abs(dy), std::abs(dz))));
  }
  const float bound = cellBound(m, d, ray.doubleError);
  CellSigns out;
  std::uint32_t certain = 0;
#pragma GCC unroll 24
  for (unsigned s = 0; s < static_cast<unsigned>(kSlotCount); ++s) {
    const unsigned p = kSlotNodes[s][0], q = kSlotNodes[s][1];
    const float e = x[q] * y[p] - y[q] * x[p];
    out.negative |= static_cast<std::uint32_t>(std::signbit(e)) << s;
    certain |= static_cast<std::uint32_t>(std::abs(e) > bound) << s;
  }
  out.uncertain = ~certain & kUsedSlots[diagonals & 63u];
  if (out.uncertain == 0) out.exits = exitCandidates(out.negative, diagonals);
  return out;
}

}  // namespace exit_kernel

ExitRay::ExitRay(const ShearedRay& ray, const CellGeometry& geometry) : sheared(&ray) {
  frame.kx = ray.kx;
  frame.ky = ray.ky;
  frame.kz = ray.kz;
  frame.sx = static_cast<float>(ray.sx);
  frame.sy = static_cast<float>(ray.sy);
  // shearVertex's double rounding, for node 0 and node i together: at most 10.02 u R per
  // coordinate (u = 2^-53), R the largest |p - origin| along any axis over the mesh bounds.
  const Bounds3f& bounds = geometry.bounds();
  double reach = 0.0;
  for (int axis = 0; axis < 3; ++axis) {
    reach = std::max({reach, std::abs(static_cast<double>(bounds.lower[axis]) - ray.origin[axis]),
                      std::abs(static_cast<double>(bounds.upper[axis]) - ray.origin[axis])});
  }
  frame.doubleError = static_cast<float>(reach * (11.0 * 0x1p-53) * (1.0 + 0x1p-20));
}

bool CellExitTest::avx2Available() {
#if defined(VRF_EXIT_KERNEL_AVX2)
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

CellExitTest::CellExitTest(const CellGeometry& geometry, ExitKernel kernel)
    : geometry_(&geometry), points_(reinterpret_cast<const float*>(geometry.mesh().points.data())) {
  if (kernel == ExitKernel::Auto) {
    const char* forced = std::getenv("VRF_EXIT_KERNEL");
    kernel = ExitKernel::Avx2;
    if (forced != nullptr && std::strcmp(forced, "portable") == 0) kernel = ExitKernel::Portable;
    if (forced != nullptr && std::strcmp(forced, "triangles") == 0) kernel = ExitKernel::TriangleTests;
  }
  // The AVX2 gathers index floats with 32-bit offsets (3 per node).
  const bool gatherable = geometry.mesh().points.size() <= std::size_t{INT_MAX / 3};
  kernel_ = kernel == ExitKernel::Avx2 && !(gatherable && avx2Available()) ? ExitKernel::Portable : kernel;
  signs_ = exit_kernel::cellSignsPortable;
#if defined(VRF_EXIT_KERNEL_AVX2)
  if (kernel_ == ExitKernel::Avx2) signs_ = exit_kernel::cellSignsAvx2;
#endif
}

int CellExitTest::exits(mesh::CellId cell, const ExitRay& ray, FaceHit* hits) const {
  const CellGeometry& geometry = *geometry_;
  const mesh::Hex& nodes = geometry.cell(cell);
  const ShearedRay& sheared = *ray.sheared;
  if (kernel_ == ExitKernel::TriangleTests) return intersectCell<true>(geometry, cell, sheared, hits);
  const ShearedVertex v0 = shearVertex(sheared, geometry.point(nodes[0]));  // only x, y kept
  const unsigned diagonals = geometry.diagonalMask(cell);
  const exit_kernel::CellSigns signs =
      signs_(points_, nodes.data(), ray.frame, static_cast<float>(v0.x), static_cast<float>(v0.y), diagonals);
  std::uint32_t exits = signs.exits;
  if (signs.uncertain != 0) {
    // Rare (a ray within rounding of an edge's line): those signs from the double path.
    ShearedVertex v[8];
    for (unsigned i = 0; i < 8; ++i) v[i] = shearVertex(sheared, geometry.point(nodes[i]));
    std::uint32_t negative = signs.negative;
    for (std::uint32_t open = signs.uncertain; open != 0; open &= open - 1) {
      const auto slot = static_cast<unsigned>(std::countr_zero(open));
      const double e = edgeFunction(v[exit_kernel::kSlotNodes[slot][0]], v[exit_kernel::kSlotNodes[slot][1]]);
      // Zero (coincident nodes) or NaN: the triangle tests' own rules apply.
      if (!(e < 0.0 || e > 0.0)) return intersectCell<true>(geometry, cell, sheared, hits);
      negative = (negative & ~(1u << slot)) | (static_cast<std::uint32_t>(e < 0.0) << slot);
    }
    exits = exit_kernel::exitCandidates(negative, diagonals);
  }
  int count = 0;
  for (; exits != 0; exits &= exits - 1) {
    const auto candidate = static_cast<unsigned>(std::countr_zero(exits));
    const unsigned face = candidate / 4u;
    // The candidate in key order, and which of the face's two triangles (CellGeometry::triangle)
    // it is: candidate 4 f + 2 d + h is half h of face f on diagonal d (exit_kernel.h), and the
    // cell's diagonal is d.
    unsigned which = 0;
    const SortedTriangle tri = geometry.diagonalTriangle(cell, face, candidate & 1u, which);
    const ShearedVertex a = shearVertex(sheared, geometry.point(nodes[tri.a]));
    const ShearedVertex b = shearVertex(sheared, geometry.point(nodes[tri.b]));
    const ShearedVertex c = shearVertex(sheared, geometry.point(nodes[tri.c]));
    FaceHit hit;
    bool exiting = false;
    // The signs are the double path's, so this is a hit and an exit; the check only guards the
    // equivalence.
    if (!intersectSortedTriangle(a, b, c, tri.odd, hit.t, exiting) || !exiting) {
      return intersectCell<true>(geometry, cell, sheared, hits);
    }
    hit.exiting = true;
    hit.face = static_cast<std::uint8_t>(face);
    hit.which = static_cast<std::uint8_t>(which);
    // intersectCell's order (face, then triangle): only two exits of one face can be out of it.
    int at = count++;
    while (at > 0 && hits[at - 1].face == hit.face && hits[at - 1].which > hit.which) {
      hits[at] = hits[at - 1];
      --at;
    }
    hits[at] = hit;
  }
  return count;
}

}  // namespace vrf::accel
