#pragma once
/// \file Traversal (b), "face walk" (Garrity 1990; the default). An Embree BVH over the boundary
/// faces only (each split into its two triangles as in hex_intersect.h) finds where a ray enters
/// the mesh and, after it leaves, where it re-enters (annuli, shells, holes). Inside, the walk
/// goes cell to cell through the face-neighbour table, intersecting only the current cell to find
/// its exit; the exit of one cell is bitwise the entry of the next.
///
/// Special cases, all counted in TraversalStats:
/// - a ray whose tMin lies inside the mesh (the first boundary hit is an exit) gets its first
///   stretch from the all-hits traversal (startsInside);
/// - a walk that finds no exit (degenerate cells) or steps through more than 64 cells at one point
///   finishes the ray with the all-hits traversal (fallbacks).
/// The all-hits BVH is built on first need (thread-safe), so rays from outside never pay for it.

#include <memory>
#include <mutex>

#include "vrf/accel/all_hits_traversal.h"
#include "vrf/accel/box_bvh.h"
#include "vrf/accel/cell_exit_test.h"
#include "vrf/accel/cell_traversal.h"
#include "vrf/accel/face_topology.h"
#include "vrf/accel/hex_intersect.h"

namespace vrf::accel {

/// Boundary-entry plus face-neighbour walk.
class FaceWalkTraversal final : public CellTraversal {
 public:
  /// Builds the face-neighbour table and the boundary BVH; `kernel` picks the exit test's
  /// implementation (cell_exit_test.h; all give the same intervals).
  explicit FaceWalkTraversal(std::shared_ptr<const CellGeometry> geometry, ExitKernel kernel = ExitKernel::Auto);
  /// Takes a face-neighbour table built before (FaceTopology::fromStored) and builds the
  /// boundary BVH only; topologySeconds() is then 0.
  FaceWalkTraversal(std::shared_ptr<const CellGeometry> geometry, FaceTopology topology,
                    ExitKernel kernel = ExitKernel::Auto);
  ~FaceWalkTraversal() override;

  using CellTraversal::intervals;
  /// See CellTraversal::intervals.
  void intervals(const Ray& ray, IntervalSink& sink, TraversalStats& stats) const override;

  /// The face-neighbour table.
  const FaceTopology& topology() const { return topology_; }
  /// The per-cell exit test (its kernel() says which implementation runs).
  const CellExitTest& exitTest() const { return exitTest_; }
  /// Seconds spent on the face-neighbour table.
  double topologySeconds() const { return topologySeconds_; }
  /// Seconds spent on the boundary BVH (its whole construction).
  double boundaryBvhSeconds() const { return boundaryBvhSeconds_; }
  /// Bytes of the boundary BVH alone.
  std::size_t boundaryBvhBytes() const { return boundary_->memoryBytes(); }
  /// The fallback (built now if it was not yet).
  const AllHitsTraversal& fallback() const;

  /// Bytes of the table, the rank codes and the boundary BVH (plus the fallback once built).
  std::size_t memoryBytes() const override;
  /// Seconds for the table and the boundary BVH.
  double buildSeconds() const override { return topologySeconds_ + boundaryBvhSeconds_; }
  /// The diagonal masks, the table and the boundary BVH; the fallback is built on demand while
  /// rendering and counted there.
  TraversalBuildTimes buildTimes() const override {
    return {geometry_->buildSeconds(), topologySeconds_, boundaryBvhSeconds_, 0.0};
  }
  const char* name() const override { return "face-walk"; }

 private:
  enum class WalkEnd { Stopped, ReachedEnd, LeftMesh, Lost };
  void buildBoundaryBvh();
  /// Walks from `cell` (entered by `entryFace` at t) until the sink stops, tEnd, the boundary
  /// or a dead end; leaves t at the last exit.
  WalkEnd walk(const ExitRay& ray, mesh::CellId cell, std::uint8_t entryFace, double& t,
               double tEnd, IntervalSink& sink, TraversalStats& stats) const;

  std::shared_ptr<const CellGeometry> geometry_;
  double topologySeconds_ = 0.0;  // before topology_: set while topology_ is built
  FaceTopology topology_;
  CellExitTest exitTest_;
  std::unique_ptr<BoxBvh> boundary_;
  double boundaryBvhSeconds_ = 0.0;
  mutable std::once_flag fallbackOnce_;
  mutable std::unique_ptr<AllHitsTraversal> fallback_;
};

}  // namespace vrf::accel
