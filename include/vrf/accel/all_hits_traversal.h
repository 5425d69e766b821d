#pragma once
/// \file Traversal (a), "all hits": an Embree BVH over the boxes of all cells. Every cell whose
/// box the ray touches is intersected exactly (hex_intersect.h), and its intervals are collected,
/// sorted and delivered. The ray is processed in depth windows [w0, w1) that start at about 8 cells
/// and double, each holding the intervals whose tIn falls in it, so a sink that stops early saves
/// the cells behind the current window. Also the fallback of the face walk.

#include <memory>

#include "vrf/accel/box_bvh.h"
#include "vrf/accel/cell_traversal.h"
#include "vrf/accel/hex_intersect.h"

namespace vrf::accel {

/// All-hits traversal over an Embree user-geometry BVH of cell boxes.
class AllHitsTraversal final : public CellTraversal {
 public:
  /// Builds the BVH over every cell of `geometry`.
  explicit AllHitsTraversal(std::shared_ptr<const CellGeometry> geometry,
                            BvhQuality quality = BvhQuality::Medium);

  using CellTraversal::intervals;
  /// See CellTraversal::intervals.
  void intervals(const Ray& ray, IntervalSink& sink, TraversalStats& stats) const override;

  /// Delivers the intervals clipped to [t0, t1] (within [ray.tMin, ray.tMax]); returns false if
  /// the sink stopped the ray. Used by the face walk to finish a ray it lost.
  bool intervalsInRange(const Ray& ray, double t0, double t1, IntervalSink& sink,
                        TraversalStats& stats) const;

  std::size_t memoryBytes() const override;
  double buildSeconds() const override { return bvh_->buildSeconds(); }
  TraversalBuildTimes buildTimes() const override {
    return {geometry_->buildSeconds(), 0.0, 0.0, cellBvhSeconds_};
  }
  const char* name() const override { return "all-hits"; }

 private:
  std::shared_ptr<const CellGeometry> geometry_;
  std::unique_ptr<BoxBvh> bvh_;
  double firstWindow_ = 0.0;  ///< Length of the first depth window (about 8 cells).
  double cellBvhSeconds_ = 0.0;  ///< Wall seconds of the whole BVH construction.
};

/// The reference: every cell against every ray, sorted. For tests on small meshes only.
class BruteForceTraversal final : public CellTraversal {
 public:
  /// Keeps `geometry`; builds nothing.
  explicit BruteForceTraversal(std::shared_ptr<const CellGeometry> geometry);

  using CellTraversal::intervals;
  /// See CellTraversal::intervals.
  void intervals(const Ray& ray, IntervalSink& sink, TraversalStats& stats) const override;

  std::size_t memoryBytes() const override { return geometry_->memoryBytes(); }
  double buildSeconds() const override { return 0.0; }
  TraversalBuildTimes buildTimes() const override { return {geometry_->buildSeconds(), 0.0, 0.0, 0.0}; }
  const char* name() const override { return "brute-force"; }

 private:
  std::shared_ptr<const CellGeometry> geometry_;
};

}  // namespace vrf::accel
