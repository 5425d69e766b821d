#pragma once
/// \file The thin seam over TBB: the only place that includes TBB headers. Work is split into
/// fixed chunks whose boundaries do not depend on the thread count, so results that are reduced
/// per chunk in chunk order are identical for any number of threads.

#include <cstddef>
#include <functional>

namespace vrf {

/// Calls body(begin, end) for consecutive chunks [begin, end) of [0, count) of at most `grain`
/// items, in parallel. Chunk boundaries are multiples of `grain`, independent of thread count.
void parallelForChunks(std::size_t count, std::size_t grain,
                       const std::function<void(std::size_t begin, std::size_t end)>& body);

/// Limits the worker threads for the lifetime of the object (0 = all hardware threads).
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  void* control_ = nullptr;
};

/// Runs `work` in a TBB task arena of `threads` threads (0 = all hardware threads): the parallel
/// work inside uses at most that many, without changing the process-wide limit, so that callers
/// in one process (the Python module) can each choose their own count.
void runWithThreads(int threads, const std::function<void()>& work);

/// The number of threads parallel work currently uses.
int activeThreadCount();

}  // namespace vrf
