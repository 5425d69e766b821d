#pragma once
/// \file The points the automatic camera fits (render/camera_framing.h) in place of the eight
/// corners of the bounds: the corners of the cells of a coarse occupancy grid over the bounds that
/// hold a mesh node. A round mesh (a sphere in a box, a cylinder) no longer frames as its bounding
/// box, whose corners stick out of the image's limiting dimension long before the mesh does.
///
/// Why the fit stays exact: every quantity the framing maximises over points (the projected
/// offsets across and up, perspective or orthographic, and the depth toward the camera) is a
/// convex function of the point, so its maximum over the mesh is at a vertex of the convex hull of
/// its nodes (a trilinear hex lies inside the hull of its eight nodes). Every node lies in an
/// occupied grid cell, so the hull of the occupied cells' corners contains the mesh: the framing
/// never crops it, and overshoots by at most one grid cell (1/kFramingGridCells of the extent).
/// A box-shaped mesh gives back exactly its bounds' corners.

#include <cstdint>
#include <span>
#include <vector>

#include "vrf/core/types.h"
#include "vrf/parallel/communicator.h"

namespace vrf::render {

/// Grid cells per axis of the occupancy grid.
inline constexpr int kFramingGridCells = 32;

/// Which cells of a kFramingGridCells^3 grid over `bounds` hold a node: one flag per cell (0 or
/// 1), x fastest. A 64-bit flag per cell, so that ranks merge their grids with one Max allreduce.
struct FramingOccupancy {
  Bounds3f bounds;
  std::vector<std::uint64_t> occupied;
};

/// The occupancy of `points` (all inside `bounds`, the whole mesh's bounds).
FramingOccupancy framingOccupancy(std::span<const Vec3f> points, const Bounds3f& bounds);

/// Merges every rank's occupancy, so that all ranks hold the whole mesh's (the same on any rank
/// count: a flag is set where any rank has a node).
void mergeFramingOccupancy(FramingOccupancy& occupancy, parallel::Communicator& communicator);

/// The corners of the occupied cells that can be vertices of the hull: a cell whose six face
/// neighbours are all occupied is skipped (each of its corners lies midway between corners of two
/// neighbours). Each corner once, in grid order. Empty occupancy: no points.
std::vector<Vec3d> framingPoints(const FramingOccupancy& occupancy);

/// The framing points of the whole mesh from this rank's nodes `points` (all inside `bounds`, the
/// whole mesh's bounds): occupancy, merged over `communicator` when there is one (every rank calls
/// it), then framingPoints().
std::vector<Vec3d> meshFramingPoints(std::span<const Vec3f> points, const Bounds3f& bounds,
                                     parallel::Communicator* communicator);

}  // namespace vrf::render
