#pragma once
/// \file Turning a failure on some ranks into one report. A phase of purely local work (reading a
/// piece, parsing a file) may fail on one rank, on several, or on all of them with the same
/// message; the ranks then agree, and only the lowest failing rank reports, so the message is
/// printed once and no rank is left waiting in a collective the failed rank never reaches.

#include <exception>

#include "vrf/parallel/communicator.h"

namespace vrf::parallel {

/// Collective: `failure` is this rank's exception from a local phase (null when it succeeded).
/// Returns when no rank failed. Otherwise the lowest failing rank rethrows its exception (the
/// caller's handler, e.g. runWithMpi, then ends every rank with that message) and the other
/// ranks wait in a barrier for that end; should the barrier return, they throw InternalError.
void agreeOnFailure(Communicator& communicator, const std::exception_ptr& failure);

}  // namespace vrf::parallel
