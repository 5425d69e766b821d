#pragma once
/// \file The traversal interface: given a ray, deliver the ray's cell intervals in ray order.
///
/// Usage (one traversal object per mesh, shared by all render threads):
/// \code
///   auto traversal = vrf::accel::makeCellTraversal(mesh);          // face walk (default)
///   vrf::accel::TraversalStats stats;                                // one per thread
///   double transmittance = 1.0;
///   auto sink = vrf::accel::makeSink([&](const vrf::accel::CellInterval& interval) {
///     transmittance *= std::exp(-sigma * interval.length());       // or sample inside
///     return transmittance > 1e-3;                                   // false: stop this ray
///   });
///   traversal->intervals(ray, sink, stats);
/// \endcode
///
/// Guarantees of every implementation, for any ray (origin inside or outside the mesh):
/// - intervals arrive in increasing tIn, each with tMin <= tIn < tOut <= tMax, at most one per
///   (cell, stretch of ray inside it); they cover exactly the part of [tMin, tMax] inside the
///   mesh's faceted geometry (faces split as in hex_intersect.h), with no gap and no overlap;
/// - the walk stops as soon as the sink returns false: cells behind are not visited;
/// - `intervals` is const and thread-safe (scratch is thread_local), and deterministic: the same
///   ray gives the same intervals bit for bit whatever the thread or thread count.
/// The traversal keeps a reference to the mesh, which must outlive it and not change.

#include <cstddef>
#include <cstdint>
#include <memory>

#include "vrf/accel/face_topology.h"
#include "vrf/accel/ray.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::accel {

/// Counters a traversal adds to (keep one per thread and sum them at the end).
struct TraversalStats {
  std::uint64_t rays = 0;           ///< Rays traced.
  std::uint64_t intervals = 0;      ///< Intervals delivered to sinks.
  std::uint64_t cellVisits = 0;     ///< Cells whose faces were intersected.
  std::uint64_t entrySearches = 0;  ///< Boundary-scene queries (face walk: entry and re-entry).
  std::uint64_t fallbacks = 0;      ///< Face walks that got lost and finished with all-hits.
  std::uint64_t startsInside = 0;   ///< Rays starting inside the mesh (face walk: first stretch by all-hits).

  /// Adds another set of counters.
  TraversalStats& operator+=(const TraversalStats& other);
};

/// Wall seconds of the steps that built a traversal (zero for a step it does not have).
struct TraversalBuildTimes {
  double triangleCodes = 0.0;  ///< Per-cell diagonal masks (CellGeometry), shared by every traversal.
  double faceTopology = 0.0;   ///< Face-neighbour table (face walk).
  double boundaryBvh = 0.0;    ///< BVH over the boundary faces (face walk).
  double cellBvh = 0.0;        ///< BVH over all cell boxes (all-hits; the face walk's fallback, once built).

  /// Adds another build's steps (a job that rebuilds the traversal for a timestep).
  TraversalBuildTimes& operator+=(const TraversalBuildTimes& other);
};

/// Produces the ordered cell intervals of rays. One virtual call per ray; none per sample.
class CellTraversal {
 public:
  virtual ~CellTraversal() = default;

  /// Delivers the intervals of `ray` to `sink` in ray order until the ray leaves [tMin, tMax]
  /// or the sink returns false; adds to `stats`.
  virtual void intervals(const Ray& ray, IntervalSink& sink, TraversalStats& stats) const = 0;

  /// The same without statistics.
  void intervals(const Ray& ray, IntervalSink& sink) const {
    TraversalStats stats;
    intervals(ray, sink, stats);
  }

  /// Bytes of the acceleration structures this traversal holds (the mesh itself excluded).
  virtual std::size_t memoryBytes() const = 0;
  /// Seconds spent building them.
  virtual double buildSeconds() const = 0;
  /// The same per step; a traversal that reports no steps returns zeros.
  virtual TraversalBuildTimes buildTimes() const { return {}; }
  /// Short name for logs and benchmarks ("face-walk", "all-hits", "brute-force").
  virtual const char* name() const = 0;
};

/// The available traversals.
enum class TraversalKind {
  FaceWalk,    ///< Boundary-face BVH for (re-)entry, then a face-neighbour walk (default, fastest).
  AllHits,     ///< BVH over all cell boxes, every touched cell intersected, sorted in depth windows.
  BruteForce,  ///< Every cell against every ray: a reference for tests on tiny meshes.
};

/// Builds a traversal of `mesh` (which must outlive it). Throws InputError for a mesh without
/// cells or with a face shared by three cells, InternalError if Embree fails.
std::unique_ptr<CellTraversal> makeCellTraversal(const mesh::HexMesh& mesh,
                                                 TraversalKind kind = TraversalKind::FaceWalk);

/// The face walk of `mesh` over its face table built before (a prepared cache: only the
/// diagonal masks and the boundary BVH are built here). The table must be `mesh`'s.
std::unique_ptr<CellTraversal> makeFaceWalkTraversal(const mesh::HexMesh& mesh, FaceTopology topology);

}  // namespace vrf::accel
