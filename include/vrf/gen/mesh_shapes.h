#pragma once
/// \file Structured hexahedral meshes described by formulas: a node's position and a cell's
/// node ids are computed from their index alone, so a generator can stream a mesh far larger
/// than memory chunk by chunk, or build it whole. Every cell is in VTK_HEXAHEDRON order with
/// positive corner Jacobians. Shapes: box, Taylor–Couette annulus (periodic in θ, nodes shared
/// across the seam), cubed-sphere shell and cubed-sphere ball (nodes shared between patches).

#include <array>
#include <cstdint>
#include <memory>

#include "vrf/core/types.h"
#include "vrf/gen/flow.h"

namespace vrf::gen {

/// Eight node ids of a cell in VTK_HEXAHEDRON order.
using CellNodes = std::array<std::uint64_t, 8>;

/// A mesh given by index formulas.
class MeshShape {
 public:
  virtual ~MeshShape() = default;
  /// Number of distinct nodes.
  virtual std::uint64_t nodeCount() const = 0;
  /// Number of hexahedra.
  virtual std::uint64_t cellCount() const = 0;
  /// Position of node `id` (no jitter).
  virtual Vec3d node(std::uint64_t id) const = 0;
  /// Node ids of cell `id`, VTK_HEXAHEDRON order, positive orientation.
  virtual CellNodes cell(std::uint64_t id) const = 0;
  /// True for nodes on the domain boundary, which jitter never moves.
  virtual bool onBoundary(std::uint64_t id) const = 0;
  /// A lower bound on the length of the edges meeting at node `id`: the scale of its jitter.
  virtual double localSize(std::uint64_t id) const = 0;
};

/// Box [lower, upper] with n[0] x n[1] x n[2] equal cells; node id = i + (nx+1)(j + (ny+1)k).
std::unique_ptr<MeshShape> makeBoxShape(const Vec3d& lower, const Vec3d& upper, const std::array<int, 3>& n);

/// Annulus r1 <= r <= r2, 0 <= z <= height: n = (nr, ntheta, nz) cells; nodes lie on circles, the
/// θ direction is periodic (ntheta >= 3) and the seam shares its nodes.
std::unique_ptr<MeshShape> makeAnnulusShape(double r1, double r2, double height, const std::array<int, 3>& n);

/// Cubed-sphere shell rInner <= R <= rOuter: 6 equiangular patches of n x n cells, nR layers;
/// no pole singularity, every node on patch edges and corners shared.
std::unique_ptr<MeshShape> makeShellShape(double rInner, double rOuter, int n, int nR);

/// Cubed-sphere ball R <= radius: an inner (equiangularly graded) cube of n^3 cells with
/// half-width 0.45·radius, and nR layers of 6 patches blending from the cube surface to the sphere.
std::unique_ptr<MeshShape> makeBallShape(double radius, int n, int nR);

/// The shape of `domain` at resolution `n` (see FlowDomain::resolution for the meaning of n).
/// Throws InputError (source "--resolution") for counts the shape cannot take.
std::unique_ptr<MeshShape> makeShape(const FlowDomain& domain, const std::array<int, 3>& n);

/// Largest accepted jitter fraction: below 1/6 of the local size per component, every edge
/// vector of a (near-orthogonal) cell stays diagonally dominant, so corner Jacobians stay positive.
inline constexpr double kMaxJitter = 0.15;

/// Position of node `id` moved by a deterministic pseudo-random offset of up to
/// fraction·localSize(id) per component (hash of seed and id; boundary nodes do not move).
Vec3d jitteredNode(const MeshShape& shape, std::uint64_t id, double fraction, std::uint64_t seed);

}  // namespace vrf::gen
