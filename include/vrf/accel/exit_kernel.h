#pragma once
/// \file The face walk's exit test as a sign mask: the float kernel and its tables.
///
/// Which triangle of a cell a ray leaves through is decided by signs alone. In a face's outward
/// (counter-clockwise from outside) order n0, n1, n2 a triangle is an exit exactly when its three
/// edge functions E(n0, n1), E(n1, n2), E(n2, n0) (hex_intersect.h, edgeFunction) are negative:
/// that is intersectSortedTriangle's "hit and exiting" on the key-ordered vertices, since
/// reordering a triangle permutes its edge functions and an odd reordering also negates them.
/// A cell has 24 candidate edges (its 12 hex edges and both diagonals of each face, slots below,
/// each run from the lower to the higher local node), so the signs of 24 edge functions form a
/// 24-bit mask and each of the 24 candidate triangles (4 per face: 2 per diagonal) is an exit when
/// (negative & slots) == required. The cell's diagonal choice (CellGeometry::diagonalMask) picks
/// the 12 triangles that exist.
///
/// The kernel evaluates the edge functions in float, in a frame centred on the cell's local node
/// 0 (its sheared position comes from the double path), and bounds their error against the
/// double path's values conservatively; an edge whose float value is not safely away from zero is
/// reported as uncertain, and the caller decides it with the double path (cell_exit_test.h). So
/// the mask is exactly the double path's and both cells of a shared face agree.
///
/// This header is included by the AVX2 translation unit: it holds only constant tables and
/// declarations (no inline floating-point code, whose AVX2 copy the linker could pick for the
/// whole program).

#include <array>
#include <cstdint>

namespace vrf::accel::exit_kernel {

/// The six faces in kHexFaces order (hex_intersect.h; repeated here for the reason above,
/// checked equal in cell_exit_test.cpp).
inline constexpr std::uint8_t kFaces[6][4] = {{0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4},
                                              {3, 7, 6, 2}, {0, 3, 2, 1}, {4, 5, 6, 7}};
/// The 12 hex edges in mesh::kHexEdges order (checked equal in cell_exit_test.cpp).
inline constexpr std::uint8_t kEdges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {0, 3}, {4, 5}, {5, 6},
                                               {6, 7}, {4, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

/// Number of edge slots and candidate triangles.
inline constexpr int kSlotCount = 24;

/// Endpoints (lower, higher local node) of the 24 edge slots: 0..11 the hex edges, 12 + 2 f the
/// diagonal (q0, q2) of face f, 13 + 2 f its diagonal (q1, q3).
inline constexpr auto kSlotNodes = [] {
  std::array<std::array<std::uint8_t, 2>, kSlotCount> slots{};
  for (int e = 0; e < 12; ++e) slots[e] = {kEdges[e][0], kEdges[e][1]};
  for (int f = 0; f < 6; ++f) {
    const auto* q = kFaces[f];
    for (int d = 0; d < 2; ++d) {
      const std::uint8_t a = q[d], b = q[d + 2];
      slots[12 + 2 * f + d] = {a < b ? a : b, a < b ? b : a};
    }
  }
  return slots;
}();

/// Candidate triangle 4 f + 2 d + h: triangle h of face f split along diagonal d, as
/// the slots of its three edges and the negative-bits those slots need for an exit.
struct CandidateTriangle {
  std::uint32_t slots = 0;      ///< Its three edge slots.
  std::uint32_t negative = 0;   ///< The slots whose (lower -> higher) edge function must be < 0.
};

inline constexpr auto kCandidates = [] {
  std::array<CandidateTriangle, kSlotCount> triangles{};
  const auto slotOf = [](std::uint8_t a, std::uint8_t b) {
    for (int s = 0; s < kSlotCount; ++s) {
      if ((kSlotNodes[s][0] == a && kSlotNodes[s][1] == b) || (kSlotNodes[s][0] == b && kSlotNodes[s][1] == a)) return s;
    }
    return -1;
  };
  for (int f = 0; f < 6; ++f) {
    const auto* q = kFaces[f];
    for (int d = 0; d < 2; ++d) {
      // Split along (q_d, q_d+2): triangles (q_d, q_d+1, q_d+2) and (q_d, q_d+2, q_d+3), in the
      // face's outward order.
      const std::uint8_t corners[2][3] = {{q[d], q[d + 1], q[d + 2]}, {q[d], q[d + 2], q[(d + 3) % 4]}};
      for (int h = 0; h < 2; ++h) {
        CandidateTriangle& t = triangles[4 * f + 2 * d + h];
        for (int k = 0; k < 3; ++k) {
          const std::uint8_t from = corners[h][k], to = corners[h][(k + 1) % 3];
          const int slot = slotOf(from, to);
          t.slots |= 1u << slot;
          // E(from, to) < 0: the stored lower -> higher value is negative iff from is the lower.
          if (from < to) t.negative |= 1u << slot;
        }
      }
    }
  }
  return triangles;
}();

/// For each diagonal mask (bit f: face f split along (q1, q3)): the 18 slots its triangles use.
inline constexpr auto kUsedSlots = [] {
  std::array<std::uint32_t, 64> used{};
  for (unsigned mask = 0; mask < 64; ++mask) {
    used[mask] = 0xFFFu;
    for (unsigned f = 0; f < 6; ++f) used[mask] |= 1u << (12 + 2 * f + ((mask >> f) & 1u));
  }
  return used;
}();

/// For each diagonal mask: the 12 candidate triangles that exist.
inline constexpr auto kActiveTriangles = [] {
  std::array<std::uint32_t, 64> active{};
  for (unsigned mask = 0; mask < 64; ++mask) {
    for (unsigned f = 0; f < 6; ++f) active[mask] |= 3u << (4 * f + 2 * ((mask >> f) & 1u));
  }
  return active;
}();

/// The ray in float for the kernel: the sheared frame's axes and shear (ShearedRay), and a
/// bound on the double path's own error in a sheared coordinate (see cell_exit_test.cpp).
struct RayFrame {
  std::int32_t kx = 0, ky = 1, kz = 2;
  float sx = 0.0f, sy = 0.0f;
  float doubleError = 0.0f;
};

/// Kernel output for one cell (all masks over the 24 slots or candidates).
struct CellSigns {
  std::uint32_t negative = 0;   ///< Slots whose float edge function is negative.
  std::uint32_t uncertain = 0;  ///< Used slots whose float value may have the wrong sign.
  std::uint32_t exits = 0;      ///< Existing candidates that are exits; only when uncertain == 0.
};

/// The kernel: the cell's nodes `nodes` (8 ids) at `points` (x, y, z floats per node), local
/// node 0 at (x0, y0) in the sheared frame (rounded from the double path), the diagonal mask of
/// the cell. Both versions compute the same float operations in the same order (no FMA).
CellSigns cellSignsPortable(const float* points, const std::uint32_t* nodes, const RayFrame& ray, float x0,
                            float y0, unsigned diagonals);
/// The same with AVX2 (only where the CPU has it; x86-64 builds only).
CellSigns cellSignsAvx2(const float* points, const std::uint32_t* nodes, const RayFrame& ray, float x0, float y0,
                        unsigned diagonals);
/// The existing exit candidates of a complete sign mask.
std::uint32_t exitCandidates(std::uint32_t negative, unsigned diagonals);

}  // namespace vrf::accel::exit_kernel
