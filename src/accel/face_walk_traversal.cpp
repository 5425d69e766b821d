#include "vrf/accel/face_walk_traversal.h"

#include <algorithm>
#include <chrono>
#include <limits>

#include "vrf/core/error.h"

namespace vrf::accel {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Most cells a walk may step through at one point (a ray through a vertex visits the cells
/// around it at one t) before it counts as lost.
constexpr int kMaxClusterSteps = 64;
/// Boundary triangles one ray may enter by before the rest goes to the fallback.
constexpr int kMaxEntries = 64;

FaceTopology timedTopology(const mesh::HexMesh& mesh, double& seconds) {
  const auto start = std::chrono::steady_clock::now();
  FaceTopology topology(mesh);
  seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return topology;
}

/// Boundary face `prim` of the BVH: both its triangles (boundary triangles 2 prim and 2 prim + 1).
/// One primitive per face rather than per triangle halves the BVH's primitives, its build time
/// and its memory; the visitor tests both triangles, so the same triangles are found.
struct BoundaryScene {
  const CellGeometry* geometry;
  const FaceTopology* topology;
};

Bounds3f boundaryFaceBounds(const void* user, std::uint32_t prim) {
  const auto& scene = *static_cast<const BoundaryScene*>(user);
  const CellFace& face = scene.topology->boundaryFaces()[prim];
  const mesh::Hex& nodes = scene.geometry->cell(face.cell);
  Bounds3f box;
  for (std::uint8_t local : kHexFaces[face.face]) box.extend(scene.geometry->point(nodes[local]));
  return box;
}

/// The closest boundary hits at or after tLow: one entering, one exiting (ties: lower prim).
struct EntrySearch {
  const CellGeometry* geometry;
  const FaceTopology* topology;
  const ShearedRay* ray;
  double tLow;
  double tolerance;
  bool enteringOnly;
  const std::uint32_t* excluded;  ///< Boundary triangles this ray already entered by.
  int excludedCount;
  double enterT = kInf;
  std::uint32_t enterPrim = 0;
  double exitT = kInf;
  std::uint32_t exitPrim = 0;
};

/// Tests boundary triangle `prim` (triangle prim % 2 of boundary face prim / 2) and keeps it if
/// it is the closest entering or exiting hit so far.
void testBoundaryTriangle(EntrySearch& s, std::uint32_t prim) {
  const CellFace& face = s.topology->boundaryFaces()[prim / 2];
  const SortedTriangle tri = s.geometry->triangle(face.cell, face.face, prim % 2);
  const mesh::Hex& nodes = s.geometry->cell(face.cell);
  const ShearedVertex a = shearVertex(*s.ray, s.geometry->point(nodes[tri.a]));
  const ShearedVertex b = shearVertex(*s.ray, s.geometry->point(nodes[tri.b]));
  const ShearedVertex c = shearVertex(*s.ray, s.geometry->point(nodes[tri.c]));
  double t = 0.0;
  bool exiting = false;
  if (!intersectSortedTriangle(a, b, c, tri.odd, t, exiting)) return;
  if (t < s.tLow - s.tolerance) return;
  if (exiting) {
    if (s.enteringOnly) return;
    if (t < s.exitT || (t == s.exitT && prim < s.exitPrim)) {
      s.exitT = t;
      s.exitPrim = prim;
    }
  } else {
    if (std::find(s.excluded, s.excluded + s.excludedCount, prim) != s.excluded + s.excludedCount) return;
    if (t < s.enterT || (t == s.enterT && prim < s.enterPrim)) {
      s.enterT = t;
      s.enterPrim = prim;
    }
  }
}

double visitBoundaryFace(void* user, std::uint32_t prim, double tFar) {
  auto& s = *static_cast<EntrySearch*>(user);
  testBoundaryTriangle(s, 2 * prim);
  testBoundaryTriangle(s, 2 * prim + 1);
  // Keep hits within the tie tolerance of the best one: which of them wins must not depend on
  // the order Embree visits them in.
  const double best = std::min(s.enterT, s.exitT);
  return std::min(tFar, best + s.tolerance);
}

}  // namespace

FaceWalkTraversal::FaceWalkTraversal(std::shared_ptr<const CellGeometry> geometry, ExitKernel kernel)
    : geometry_(std::move(geometry)),
      topology_(timedTopology(geometry_->mesh(), topologySeconds_)),
      exitTest_(*geometry_, kernel) {
  buildBoundaryBvh();
}

FaceWalkTraversal::FaceWalkTraversal(std::shared_ptr<const CellGeometry> geometry, FaceTopology topology,
                                     ExitKernel kernel)
    : geometry_(std::move(geometry)), topology_(std::move(topology)), exitTest_(*geometry_, kernel) {
  if (topology_.cellCount() != geometry_->mesh().cellCount())
    throw InternalError("face walk: the given face table is not the mesh's");
  buildBoundaryBvh();
}

void FaceWalkTraversal::buildBoundaryBvh() {
  // Boundary triangles are numbered 2 face + which in 32 bits (the entry search's prims).
  const std::size_t faces = topology_.boundaryFaces().size();
  if (faces == 0 || faces > std::numeric_limits<std::uint32_t>::max() / 2) {
    throw InternalError("face walk: unusable boundary face count " + std::to_string(faces));
  }
  const BoundaryScene scene{geometry_.get(), &topology_};
  const auto start = std::chrono::steady_clock::now();
  boundary_ = std::make_unique<BoxBvh>(static_cast<std::uint32_t>(faces), boundaryFaceBounds, &scene,
                                       BvhQuality::High);
  boundaryBvhSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

FaceWalkTraversal::~FaceWalkTraversal() = default;

const AllHitsTraversal& FaceWalkTraversal::fallback() const {
  std::call_once(fallbackOnce_, [this] { fallback_ = std::make_unique<AllHitsTraversal>(geometry_); });
  return *fallback_;
}

std::size_t FaceWalkTraversal::memoryBytes() const {
  std::size_t bytes = geometry_->memoryBytes() + topology_.memoryBytes() + boundary_->memoryBytes();
  if (fallback_) bytes += fallback_->memoryBytes() - geometry_->memoryBytes();
  return bytes;
}

FaceWalkTraversal::WalkEnd FaceWalkTraversal::walk(const ExitRay& ray, mesh::CellId cell,
                                                   std::uint8_t entryFace, double& t, double tEnd,
                                                   IntervalSink& sink, TraversalStats& stats) const {
  // Triangles crossed at the current point: a ray through an edge or a vertex crosses several
  // triangles at one t, in an order rounding cannot tell. A line crosses a triangle at most once,
  // so none of these may be used again; walking greedily through the unused exits then always
  // ends in the cell the ray goes on in (the crossings form an Euler path between the cells
  // around the point), and the detours on the way have zero length.
  struct Crossed {
    mesh::CellId cell;
    unsigned triangle;
  };
  Crossed crossed[kMaxClusterSteps];
  int crossedCount = 0;
  double clusterT = t;
  FaceHit hits[kMaxCellHits];
  for (;;) {
    ++stats.cellVisits;
    const int count = exitTest_.exits(cell, ray, hits);  // = intersectCell<true>, from a sign mask
    // The exit is the nearest unused exiting hit at or after the entry. Hits a rounding error
    // before the entry belong to the same point, hence the tolerance.
    const double tolerance = geometry_->tieTolerance(t);
    int exit = -1;
    for (int i = 0; i < count; ++i) {
      const FaceHit& h = hits[i];
      if (h.t < t - tolerance || (exit >= 0 && h.t >= hits[exit].t)) continue;
      const unsigned triangle = h.face * 2u + h.which;
      bool used = false;
      for (int k = 0; k < crossedCount && !used; ++k) {
        used = crossed[k].cell == cell && crossed[k].triangle == triangle;
      }
      if (!used) exit = i;
    }
    if (exit < 0) return WalkEnd::Lost;
    const double tOut = std::max(t, hits[exit].t);
    const double clippedOut = std::min(tOut, tEnd);
    if (clippedOut > t) {
      const CellInterval interval{t, clippedOut, cell, entryFace,
                                  clippedOut < tOut ? kNoFace : hits[exit].face};
      ++stats.intervals;
      if (!sink.accept(interval)) return WalkEnd::Stopped;
    }
    if (tOut >= tEnd) return WalkEnd::ReachedEnd;
    if (tOut > clusterT + geometry_->tieTolerance(clusterT)) {
      crossedCount = 0;
      clusterT = tOut;
    }
    if (crossedCount == kMaxClusterSteps) return WalkEnd::Lost;
    const unsigned face = hits[exit].face;
    crossed[crossedCount++] = {cell, face * 2u + hits[exit].which};
    t = tOut;
    const CellFace next = topology_.across(cell, face);
    if (next.cell == kNoCell) return WalkEnd::LeftMesh;
    entryFace = next.face;
    cell = next.cell;
  }
}

void FaceWalkTraversal::intervals(const Ray& ray, IntervalSink& sink, TraversalStats& stats) const {
  ++stats.rays;
  double t = ray.tMin;
  const double tEnd = ray.tMax;
  if (!(t < tEnd)) return;
  const ScopedFlushDenormals flush;
  const ShearedRay sheared(ray);
  const ExitRay exitRay(sheared, *geometry_);
  std::uint32_t entered[kMaxEntries];
  int enteredCount = 0;
  bool outside = false;  // known to be outside the mesh at t
  for (;;) {
    EntrySearch search{geometry_.get(), &topology_, &sheared, t, geometry_->tieTolerance(t),
                       outside, entered, enteredCount};
    ++stats.entrySearches;
    boundary_->traverse(ray, t - search.tolerance, tEnd, visitBoundaryFace, &search);
    if (!outside && search.exitT < search.enterT - search.tolerance) {
      // The first boundary crossing leaves the mesh: the ray starts inside. The stretch up to
      // that exit has no boundary crossing, so the all-hits traversal covers it exactly.
      ++stats.startsInside;
      const double exitT = std::min(search.exitT, tEnd);
      if (!fallback().intervalsInRange(ray, t, exitT, sink, stats)) return;
      if (exitT >= tEnd) return;
      t = std::max(t, search.exitT);
      outside = true;
      continue;
    }
    if (search.enterT == kInf || search.enterT >= tEnd) return;
    if (enteredCount == kMaxEntries) {
      ++stats.fallbacks;
      fallback().intervalsInRange(ray, t, tEnd, sink, stats);
      return;
    }
    entered[enteredCount++] = search.enterPrim;
    const CellFace& face = topology_.boundaryFaces()[search.enterPrim / 2];
    t = std::max(t, search.enterT);
    const WalkEnd end = walk(exitRay, face.cell, face.face, t, tEnd, sink, stats);
    switch (end) {
      case WalkEnd::Stopped:
      case WalkEnd::ReachedEnd: return;
      case WalkEnd::Lost:
        ++stats.fallbacks;
        fallback().intervalsInRange(ray, t, tEnd, sink, stats);
        return;
      case WalkEnd::LeftMesh: outside = true; break;
    }
  }
}

std::unique_ptr<CellTraversal> makeCellTraversal(const mesh::HexMesh& mesh, TraversalKind kind) {
  auto geometry = std::make_shared<const CellGeometry>(mesh);
  switch (kind) {
    case TraversalKind::AllHits: return std::make_unique<AllHitsTraversal>(std::move(geometry));
    case TraversalKind::BruteForce: return std::make_unique<BruteForceTraversal>(std::move(geometry));
    case TraversalKind::FaceWalk: break;
  }
  return std::make_unique<FaceWalkTraversal>(std::move(geometry));
}

std::unique_ptr<CellTraversal> makeFaceWalkTraversal(const mesh::HexMesh& mesh, FaceTopology topology) {
  return std::make_unique<FaceWalkTraversal>(std::make_shared<const CellGeometry>(mesh), std::move(topology));
}

}  // namespace vrf::accel
