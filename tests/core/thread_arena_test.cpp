// runWithThreads: the parallel work inside runs on at most the asked number of threads (the
// Python module's `threads=N`), the result of fixed-chunk work does not depend on it, and an
// InputError thrown inside reaches the caller with its message.
#include "vrf/core/parallel.h"

#include <gtest/gtest.h>

#include <chrono>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "vrf/core/error.h"

namespace vrf {
namespace {

/// The distinct threads that ran the chunks of work over 512 one-item chunks that each take a
/// moment (so that a free worker would pick some up).
std::size_t threadsUsed(int threads) {
  std::mutex mutex;
  std::set<std::thread::id> ids;
  runWithThreads(threads, [&] {
    parallelForChunks(512, 1, [&](std::size_t, std::size_t) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      const std::lock_guard lock(mutex);
      ids.insert(std::this_thread::get_id());
    });
  });
  return ids.size();
}

TEST(ThreadArena, OneThreadRunsEveryChunkOnOneThread) { EXPECT_EQ(threadsUsed(1), 1u); }

TEST(ThreadArena, TwoThreadsUseAtMostTwo) {
  const std::size_t used = threadsUsed(2);
  EXPECT_GE(used, 1u);
  EXPECT_LE(used, 2u);
}

TEST(ThreadArena, ChunkResultsDoNotDependOnTheThreadCount) {
  const auto sums = [](int threads) {
    std::vector<double> perChunk(100, 0.0);
    runWithThreads(threads, [&] {
      parallelForChunks(1000, 10, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) perChunk[begin / 10] += 1.0 / static_cast<double>(i + 1);
      });
    });
    return perChunk;
  };
  EXPECT_EQ(sums(1), sums(3));
  EXPECT_EQ(sums(1), sums(0));
}

TEST(ThreadArena, InputErrorReachesTheCaller) {
  try {
    runWithThreads(2, [] { throwInputError("mesh.vtu", "cells", "bad"); });
    FAIL() << "no exception";
  } catch (const InputError& error) {
    EXPECT_STREQ(error.what(), "mesh.vtu: cells: bad");
  }
}

}  // namespace
}  // namespace vrf
