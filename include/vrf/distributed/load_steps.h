#pragma once
/// \file The wall time of each step of a distributed load (distributed/domain_loading.h), so that
/// a slow load can be attributed to reading, agreeing, routing, moving or assembling cells.

namespace vrf::distributed {

/// Seconds spent by one rank in each step of loadDomain, summed over the loads of a run.
struct LoadSteps {
  double read = 0.0;           ///< Reading or generating this rank's share (pieces merged).
  double decomposition = 0.0;  ///< Whole-mesh facts, layout agreement, centroids, the k-d tree.
  double pack = 0.0;           ///< Routing cells to blocks and serialising the messages.
  double exchange = 0.0;       ///< The all-to-all (includes waiting for slower ranks).
  double assembly = 0.0;       ///< Unpacking the messages and merging shared nodes.
  double classify = 0.0;       ///< Core, owned and trusted flags, and the ownership check.

  LoadSteps& operator+=(const LoadSteps& other) {
    read += other.read;
    decomposition += other.decomposition;
    pack += other.pack;
    exchange += other.exchange;
    assembly += other.assembly;
    classify += other.classify;
    return *this;
  }
};

}  // namespace vrf::distributed
