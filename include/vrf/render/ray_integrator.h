#pragma once
/// \file The interval loop of one ray: the traversal's cell intervals, in ray order, become
/// stretches and lattice samples. Shaped like pbrt-v4's SampleTmaj (media.h): one loop, and
/// callbacks that return whether to go on; the segment bookkeeping is its own type
/// (StretchSegments), as VTK's vtkUnstructuredGridVolumeRayIntegrator makes the integration over
/// a list of segments its own type.

#include <limits>
#include <utility>

#include "vrf/accel/cell_traversal.h"
#include "vrf/accel/ray.h"
#include "vrf/render/sample_lattice.h"

namespace vrf::render {

/// Walks `ray` through `traversal`: each interval is announced to `segments`
/// (StretchSegments::enterInterval), then, if the interval holds lattice points, `loadCell(interval)`
/// is called once and `sample(t)` for each of its lattice points in order; at the end
/// `segments.finish()`. Intervals starting after `lastUsefulT` stop the walk (nothing is left to
/// evaluate there), as does any callback returning false. The callbacks are template parameters,
/// so the traversal makes one (virtual) sink call per interval and nothing per sample is virtual
/// or type-erased: the compiler sees every call and inlines what pays.
template <class Segments, class LoadCell, class Sample>
void integrateRay(const accel::CellTraversal& traversal, const accel::Ray& ray, const SampleLattice& lattice,
                  double lastUsefulT, Segments& segments, LoadCell&& loadCell, Sample&& sample,
                  accel::TraversalStats& stats) {
  // The first lattice index at or after the previous interval's tOut: where the next interval
  // starts exactly there (the face walk's shared faces, bitwise), it is that interval's first index.
  double chainedT = -std::numeric_limits<double>::infinity(), chainedIndex = 0.0;
  auto sink = accel::makeSink([&](const accel::CellInterval& interval) {
    if (interval.tIn > lastUsefulT) return false;
    if (!segments.enterInterval(interval.tIn, interval.tOut)) return false;
    const double first = interval.tIn == chainedT ? chainedIndex : lattice.firstAtOrAfter(interval.tIn);
    chainedT = interval.tOut;
    if (lattice.point(first) >= interval.tOut) {  // no sample in this cell
      chainedIndex = first;  // t_{first-1} < tIn <= tOut <= t_first: also the first at or after tOut
      return true;
    }
    loadCell(interval);
    return lattice.forEach(first, interval.tOut, sample, chainedIndex);
  });
  traversal.intervals(ray, sink, stats);
  segments.finish();
}

}  // namespace vrf::render
