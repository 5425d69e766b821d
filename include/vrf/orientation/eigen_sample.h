#pragma once
/// \file The eigen method's state at one render sample, straight from the velocity gradient: the
/// closed form of analyzeClosedForm() (eigen_method.h, docs/model.md §2.2) reduced to what
/// eigenState() reads. The renderer calls it for every sample of the eigen model (placement
/// Sample), so it skips what a state does not need: the ISO test comes first (before any
/// invariant), case 1 solves only for its smallest eigenvalue (the two lower trigonometric roots,
/// one cosine fewer, no sort), each null vector is one pass over squared norms, and nothing is
/// kept for output (eigenvalues, invariants). The same formulas in the same order as the full
/// analysis, so states agree with eigenState(analyzeClosedForm(j)) to round-off
/// (tests/orientation/eigen_sample_test.cpp, also against GSL).

#include "vrf/core/types.h"
#include "vrf/orientation/eigen_method.h"
#include "vrf/orientation/orientation_state.h"

namespace vrf::orientation {

/// eigenState(analyzeClosedForm(j), params), computed for one sample.
OrientationState eigenSampleState(const Mat3d& j, const EigenParams& params);

}  // namespace vrf::orientation
