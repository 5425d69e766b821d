#pragma once
/// \file The part of the sample lattice one rank of a distributed run evaluates.

#include "vrf/parallel/kd_decomposition.h"

namespace vrf::render {

/// The samples one rank of a distributed run evaluates: those whose point the k-d decomposition
/// locates in block `block`. Every lattice point has exactly one owner, so the rank images
/// composite to the one-process image; rays that miss the block's box are not traced at all
/// (the block's screen footprint is all that costs).
struct SampleRegion {
  const parallel::KdDecomposition* decomposition = nullptr;
  int block = 0;
};

}  // namespace vrf::render
