#include "vrf/accel/all_hits_traversal.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <vector>

namespace vrf::accel {
namespace {

/// Per-thread interval buffers, one per nesting level, so that a sink may itself trace rays.
class ScratchBuffer {
 public:
  ScratchBuffer() {
    if (depth_ == pool_.size()) pool_.emplace_back();
    buffer_ = &pool_[depth_++];
    buffer_->clear();
  }
  ~ScratchBuffer() { --depth_; }
  ScratchBuffer(const ScratchBuffer&) = delete;
  ScratchBuffer& operator=(const ScratchBuffer&) = delete;
  std::vector<CellInterval>& get() { return *buffer_; }

 private:
  // A deque: growing it for a nested level keeps the outer levels' buffers in place.
  static thread_local std::deque<std::vector<CellInterval>> pool_;
  static thread_local std::size_t depth_;
  std::vector<CellInterval>* buffer_ = nullptr;
};

thread_local std::deque<std::vector<CellInterval>> ScratchBuffer::pool_;
thread_local std::size_t ScratchBuffer::depth_ = 0;

bool intervalBefore(const CellInterval& a, const CellInterval& b) {
  if (a.tIn != b.tIn) return a.tIn < b.tIn;
  if (a.cell != b.cell) return a.cell < b.cell;
  return a.tOut < b.tOut;
}

/// Intersects one cell and appends its intervals, clipped to [tMin, tMax], whose tIn lies in
/// [windowBegin, windowEnd) (or [windowBegin, windowEnd] for the last window).
void collectCell(const CellGeometry& geometry, mesh::CellId cell, const ShearedRay& ray,
                 double tMin, double tMax, double windowBegin, double windowEnd, bool lastWindow,
                 std::vector<CellInterval>& out) {
  FaceHit hits[kMaxCellHits];
  CellInterval cellIntervals[kMaxCellIntervals];
  const int hitCount = intersectCell(geometry, cell, ray, hits);
  if (hitCount < 2) return;
  const int count = pairCellHits(hits, hitCount, cell, geometry.tieTolerance(hits[0].t),
                                 cellIntervals);
  for (int i = 0; i < count; ++i) {
    CellInterval interval = cellIntervals[i];
    if (interval.tIn < tMin) {
      interval.tIn = tMin;
      interval.entryFace = kNoFace;
    }
    if (interval.tOut > tMax) {
      interval.tOut = tMax;
      interval.exitFace = kNoFace;
    }
    if (!(interval.tOut > interval.tIn)) continue;
    if (interval.tIn < windowBegin) continue;
    if (lastWindow ? interval.tIn > windowEnd : interval.tIn >= windowEnd) continue;
    out.push_back(interval);
  }
}

struct WindowQuery {
  const CellGeometry* geometry;
  const ShearedRay* ray;
  double tMin, tMax, windowBegin, windowEnd;
  bool lastWindow;
  std::vector<CellInterval>* out;
  std::uint64_t visits;
};

double visitCell(void* user, std::uint32_t prim, double tFar) {
  auto& q = *static_cast<WindowQuery*>(user);
  ++q.visits;
  collectCell(*q.geometry, prim, *q.ray, q.tMin, q.tMax, q.windowBegin, q.windowEnd, q.lastWindow,
              *q.out);
  return tFar;  // all hits: never shrink the query
}

Bounds3f cellBounds(const void* user, std::uint32_t prim) {
  const auto& geometry = *static_cast<const CellGeometry*>(user);
  Bounds3f box;
  for (mesh::NodeId node : geometry.cell(prim)) box.extend(geometry.point(node));
  return box;
}

bool deliver(std::vector<CellInterval>& intervals, IntervalSink& sink, TraversalStats& stats) {
  std::sort(intervals.begin(), intervals.end(), intervalBefore);
  for (const CellInterval& interval : intervals) {
    ++stats.intervals;
    if (!sink.accept(interval)) return false;
  }
  return true;
}

/// The parameter range of `ray` within [t0, t1] that meets the mesh bounds (slightly padded).
bool clipToMesh(const CellGeometry& geometry, const Ray& ray, double& t0, double& t1) {
  const double pad = 1e-9 * geometry.extent();
  const Vec3d lower = geometry.bounds().lower.cast<double>().array() - pad;
  const Vec3d upper = geometry.bounds().upper.cast<double>().array() + pad;
  return clipToBounds(ray, lower, upper, t0, t1);
}

}  // namespace

TraversalBuildTimes& TraversalBuildTimes::operator+=(const TraversalBuildTimes& other) {
  triangleCodes += other.triangleCodes;
  faceTopology += other.faceTopology;
  boundaryBvh += other.boundaryBvh;
  cellBvh += other.cellBvh;
  return *this;
}

TraversalStats& TraversalStats::operator+=(const TraversalStats& other) {
  rays += other.rays;
  intervals += other.intervals;
  cellVisits += other.cellVisits;
  entrySearches += other.entrySearches;
  fallbacks += other.fallbacks;
  startsInside += other.startsInside;
  return *this;
}

AllHitsTraversal::AllHitsTraversal(std::shared_ptr<const CellGeometry> geometry, BvhQuality quality)
    : geometry_(std::move(geometry)) {
  const auto start = std::chrono::steady_clock::now();
  bvh_ = std::make_unique<BoxBvh>(static_cast<std::uint32_t>(geometry_->cellCount()), cellBounds,
                                  geometry_.get(), quality);
  cellBvhSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // Mean cell size from the bounds volume; 8 cells deep is a good first window for rays that
  // stop early, and doubling keeps long rays at O(log) windows.
  const Vec3d size = (geometry_->bounds().upper - geometry_->bounds().lower).cast<double>();
  const double volume = std::max(size.prod(), std::pow(geometry_->extent(), 3) * 1e-9);
  const double cell = std::cbrt(volume / static_cast<double>(geometry_->cellCount()));
  firstWindow_ = 8.0 * cell;
}

void AllHitsTraversal::intervals(const Ray& ray, IntervalSink& sink, TraversalStats& stats) const {
  ++stats.rays;
  intervalsInRange(ray, ray.tMin, ray.tMax, sink, stats);
}

bool AllHitsTraversal::intervalsInRange(const Ray& ray, double t0, double t1, IntervalSink& sink,
                                        TraversalStats& stats) const {
  const double tMin = std::max(t0, ray.tMin);
  const double tMax = std::min(t1, ray.tMax);
  double begin = tMin;
  double end = tMax;
  if (!(tMin < tMax) || !clipToMesh(*geometry_, ray, begin, end)) return true;
  const ScopedFlushDenormals flush;
  const ShearedRay sheared(ray);
  ScratchBuffer scratch;
  std::vector<CellInterval>& buffer = scratch.get();
  double window = firstWindow_;
  for (double windowBegin = begin; windowBegin <= end;) {
    double windowEnd = windowBegin + window;
    const bool last = !(windowEnd < end);
    if (last) windowEnd = end;
    buffer.clear();
    WindowQuery query{geometry_.get(), &sheared, tMin, tMax, windowBegin, windowEnd, last,
                      &buffer, 0};
    bvh_->traverse(ray, windowBegin, windowEnd, visitCell, &query);
    stats.cellVisits += query.visits;
    if (!deliver(buffer, sink, stats)) return false;
    if (last) break;
    windowBegin = windowEnd;
    window *= 2.0;
  }
  return true;
}

std::size_t AllHitsTraversal::memoryBytes() const {
  return bvh_->memoryBytes() + geometry_->memoryBytes();
}

BruteForceTraversal::BruteForceTraversal(std::shared_ptr<const CellGeometry> geometry)
    : geometry_(std::move(geometry)) {}

void BruteForceTraversal::intervals(const Ray& ray, IntervalSink& sink,
                                    TraversalStats& stats) const {
  ++stats.rays;
  if (!(ray.tMin < ray.tMax)) return;
  const ScopedFlushDenormals flush;
  const ShearedRay sheared(ray);
  ScratchBuffer scratch;
  std::vector<CellInterval>& buffer = scratch.get();
  const double inf = std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < geometry_->cellCount(); ++c) {
    collectCell(*geometry_, static_cast<mesh::CellId>(c), sheared, ray.tMin, ray.tMax, -inf, inf,
                true, buffer);
  }
  stats.cellVisits += geometry_->cellCount();
  deliver(buffer, sink, stats);
}

}  // namespace vrf::accel
