#include "vrf/parallel/collective_failure.h"

#include <cstdint>
#include <string>

namespace vrf::parallel {

void agreeOnFailure(Communicator& communicator, const std::exception_ptr& failure) {
  const auto none = static_cast<std::uint64_t>(communicator.size());
  const std::uint64_t first =
      communicator.allreduce(failure ? static_cast<std::uint64_t>(communicator.rank()) : none, ReduceOp::Min);
  if (first == none) return;
  if (first == static_cast<std::uint64_t>(communicator.rank())) std::rethrow_exception(failure);
  // The reporting rank ends the run (MPI_Abort, or the in-process group's abort); the barrier
  // only holds this rank until then.
  communicator.barrier();
  throw InternalError("rank " + std::to_string(first) + " failed but the run was not ended");
}

}  // namespace vrf::parallel
