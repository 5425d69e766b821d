#pragma once
/// \file Nodal velocity gradient J_ij = du_i/dx_j on an unstructured hex mesh (docs/model.md §0:
/// row = velocity component, column = derivative direction), stored as a 9-component point array
/// in row-major order (the same order as VTK's gradient filter: du/dx, du/dy, du/dz, dv/dx, ...).
///
/// Method: in every cell, at each of its 8 corners, the trilinear isoparametric map gives
/// J_corner = (du/dxi)(dx/dxi)^-1 from the three edges leaving the corner. A node's gradient is the
/// average of the corner gradients of all cells sharing it, weighted by the corner Jacobian
/// determinant det(dx/dxi) (the volume of the corner's edge parallelepiped).
///  - Exact for linear u on any valid hex: a trilinear map reproduces linear fields, so every
///    corner gradient equals J, and any positive weighting of equal values returns J.
///  - Second order at interior nodes of smooth meshes: each corner gradient is a one-sided
///    difference with an O(h) error whose sign flips between the cells on opposite sides of the
///    node; the weights of those cells differ by O(h) on a smooth mesh, so the O(h) terms cancel
///    to O(h^2). Volume weighting (rather than, say, inverse distance) also lets thin or nearly
///    collapsed corners, whose inverse map is least accurate, count least. Boundary nodes have
///    cells on one side only and are first order.
/// Corners with det <= 0 (inverted/degenerate cells that validation let through) are skipped.
/// Parallel over nodes via a node-to-corner table built for one range of nodes at a time (so the
/// table adds about 4 bytes per cell to the memory peak, not 36); each node's sum runs in the
/// order of its corners in the mesh, so the result is bitwise identical for any thread count.
/// Computed in double (the corner terms as du adj(dx), no division per corner), stored in float.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "vrf/core/types.h"
#include "vrf/mesh/data_array.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::field {

/// Name of the 9-component point array holding J (row-major).
inline constexpr std::string_view kVelocityGradientName = "velocity_gradient";

/// Inputs of the gradient computation.
struct GradientOptions {
  std::string source = "mesh";       ///< Names the input in error messages (usually the file).
  std::string velocityArray;         ///< Array with u (3 components); empty = the rule of field/velocity_array.h.
  std::string gradientArray;         ///< If set: take J from this 9-component point array instead of computing it.
  std::size_t grain = 1u << 13;      ///< Nodes per parallel chunk.
};

/// The gradient and what the computation noticed.
struct GradientResult {
  mesh::DataArray gradient;                ///< kVelocityGradientName, 9 components, one tuple per node.
  std::uint64_t nodesWithoutValidCorner = 0;  ///< Nodes in no valid cell corner (unused or only in inverted cells): J = 0.
};

/// The velocity point array that field/velocity_array.h's rule selects with the options' name;
/// throws InputError naming the source if there is none, it is ambiguous, it is not a
/// 3-component array with one tuple per node, or it is cell data (convert it first:
/// field/cell_to_point.h).
const mesh::DataArray& findVelocity(const mesh::HexMesh& mesh, const GradientOptions& options);

/// Computes (or, with options.gradientArray, takes from the mesh) the nodal velocity gradient.
GradientResult computeVelocityGradient(const mesh::HexMesh& mesh, const GradientOptions& options = {});

/// Which code sums the corners of a node. Both give bitwise the same gradient (tested); Auto takes
/// AVX2 where the CPU has it, unless the environment sets VRF_GRADIENT_KERNEL=portable.
enum class GradientKernel { Auto, Portable, Avx2 };

/// Whether GradientKernel::Avx2 can run here (an x86-64 build on a CPU with AVX2); where it
/// cannot, asking for it gives the portable code.
bool gradientAvx2Available();

/// Computes the nodal gradient of the given 3-component nodal field (one tuple per node).
/// `cornersPerSlab` bounds the node-to-corner table built at a time (0: a sixteenth of the mesh's
/// corners, at least 2^22); the result is bitwise the same for any value, any `grain` and either kernel.
GradientResult computeNodalGradient(const mesh::HexMesh& mesh, const mesh::DataArray& velocity,
                                    std::size_t grain = 1u << 13, std::uint64_t cornersPerSlab = 0,
                                    GradientKernel kernel = GradientKernel::Auto);

/// Per-corner gradient of one cell: J at corner `corner` from coordinates and velocities of its
/// 8 nodes; writes the corner Jacobian determinant to `det` (J is zero if det <= 0).
Mat3d cornerGradient(const std::array<Vec3d, 8>& x, const std::array<Vec3d, 8>& u, int corner, double& det);

/// J of node `node` read from a 9-component row-major array.
inline Mat3d gradientAt(const mesh::DataArray& gradient, std::size_t node) {
  const float* g = gradient.values.data() + node * 9;
  Mat3d j;
  j << g[0], g[1], g[2], g[3], g[4], g[5], g[6], g[7], g[8];
  return j;
}

/// Vector (3 components) of node `node` in double precision.
inline Vec3d vectorAt(const mesh::DataArray& array, std::size_t node) {
  const float* v = array.values.data() + node * 3;
  return Vec3d(v[0], v[1], v[2]);
}

}  // namespace vrf::field
