#pragma once
/// The intervals a traversal delivers for one ray, in order: what traversal tests compare.

#include <vector>

#include "vrf/accel/cell_traversal.h"

namespace vrf::test {

inline std::vector<accel::CellInterval> collectIntervals(const accel::CellTraversal& traversal, const accel::Ray& ray,
                                                         accel::TraversalStats& stats) {
  std::vector<accel::CellInterval> out;
  auto sink = accel::makeSink([&](const accel::CellInterval& interval) {
    out.push_back(interval);
    return true;
  });
  traversal.intervals(ray, sink, stats);
  return out;
}

}  // namespace vrf::test
