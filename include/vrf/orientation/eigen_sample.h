#pragma once
/// \file The eigen method's state at one render sample, straight from the velocity gradient: the
/// closed form of analyzeClosedForm() (eigen_method.h, docs/model.md §2.2) reduced to what
/// eigenState() reads. The renderer calls it for every sample of the eigen model (placement
/// Sample), so it skips what a state does not need: the ISO test comes first (before any
/// invariant), case 1 solves only for its smallest eigenvalue and cases 2, 3 for the real one
/// without libm (cubic_roots.h), both null vectors come from one cofactor matrix, and nothing is
/// kept for output (eigenvalues, invariants). The invariants are rounded as the full analysis
/// rounds them, so states agree with eigenState(analyzeClosedForm(j)) to round-off, the case
/// included at exactly repeated eigenvalues (tests/orientation/eigen_sample_test.cpp, also
/// against GSL). The code is in src/orientation/eigen_sample_core.h.

#include <span>

#include "vrf/core/types.h"
#include "vrf/orientation/eigen_method.h"
#include "vrf/orientation/orientation_state.h"

namespace vrf::orientation {

/// eigenState(analyzeClosedForm(j), params), computed for one sample.
OrientationState eigenSampleState(const Mat3d& j, const EigenParams& params);
/// The same for J given as 9 floats, row-major (the renderer's interpolated gradient): the same
/// values as the Mat3d overload of j.cast<double>(), without building the matrix.
/// On x86-64 CPUs with AVX2 and FMA it runs a build of the same code for them (fused multiply-adds
/// round once where the portable build rounds twice: states agree to ~1e-16).
OrientationState eigenSampleState(std::span<const float, 9> j, const EigenParams& params);

namespace detail {
/// The two builds behind the float overload, for tests that compare them.
OrientationState eigenSampleStatePortable(std::span<const float, 9> j, const EigenParams& params);
/// Only to be called where eigenSampleAvx2Available().
OrientationState eigenSampleStateAvx2(std::span<const float, 9> j, const EigenParams& params);
bool eigenSampleAvx2Available();
}  // namespace detail

}  // namespace vrf::orientation
