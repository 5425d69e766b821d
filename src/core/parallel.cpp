#include "vrf/core/parallel.h"

#include "vrf/core/fork_join_ordering.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

namespace vrf {

void parallelForChunks(std::size_t count, std::size_t grain,
                       const std::function<void(std::size_t, std::size_t)>& body) {
  if (count == 0) return;
  if (grain == 0) grain = 1;
  const std::size_t chunks = (count + grain - 1) / grain;
  // Static, so that a body finds it without reading the caller's lambda object: that read
  // would come before taskStarts() and so be unordered. Concurrent loops share it, which can
  // only hide races between them, never report one that cannot happen.
  static constinit ForkJoinOrdering ordering;
  const auto runChunk = [&](std::size_t chunk) {
    ordering.taskStarts();
    const std::size_t begin = chunk * grain;
    const std::size_t end = begin + grain < count ? begin + grain : count;
    body(begin, end);
    ordering.taskEnds();
  };
  ordering.fork();  // after runChunk is built: its captures are among what the bodies read
  // simple_partitioner with step 1 over chunk indices: every call sees exactly one fixed chunk.
  // (The index form, not a blocked_range: the body then reads only the caller's own objects,
  // never a range that a splitting worker wrote into a task, which TSan cannot see ordered.)
  tbb::parallel_for(std::size_t{0}, chunks, std::size_t{1}, runChunk, tbb::simple_partitioner());
  ordering.join();
}

ThreadLimit::ThreadLimit(int threads) {
  if (threads > 0)
    control_ = new tbb::global_control(tbb::global_control::max_allowed_parallelism,
                                       static_cast<std::size_t>(threads));
}

ThreadLimit::~ThreadLimit() { delete static_cast<tbb::global_control*>(control_); }

void runWithThreads(int threads, const std::function<void()>& work) {
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute([&] { work(); });
}

int activeThreadCount() {
  return static_cast<int>(
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

}  // namespace vrf
