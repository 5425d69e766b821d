#pragma once
/// \file Runs work in an explicit TBB arena of a given size (tests only): the thread-determinism
/// tests need a real pool of n threads, not just a cap, and TBB stays out of the test files.

#include <functional>

namespace vrf::test {

/// Runs `work` inside a task arena of exactly `threads` slots, with the process-wide
/// parallelism raised to allow that many threads even above the core count, so that parallel
/// loops inside `work` (parallelForChunks) run on up to `threads` threads.
void runInArena(int threads, const std::function<void()>& work);

}  // namespace vrf::test
