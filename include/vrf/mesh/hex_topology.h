#pragma once
/// \file The edges of a VTK_HEXAHEDRON (node i at kHexCorner[i], hex_mesh.h): the one list that
/// the cell statistics (shortest edge) and the ray-cell kernel (edge functions per edge slot,
/// accel/hex_intersect.h) share.

#include <cstdint>

namespace vrf::mesh {

/// The 12 edges of a hex as (lower, higher) local node pairs; the index is the edge's slot.
/// Bottom ring (z = 0), top ring (z = 1), then the four vertical edges. The ray-cell kernel
/// evaluates each edge function from the lower to the higher node and its triangle codes index
/// these slots, so both the order and the orientation are fixed.
inline constexpr std::uint8_t kHexEdges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {0, 3}, {4, 5}, {5, 6},
                                                  {6, 7}, {4, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

}  // namespace vrf::mesh
