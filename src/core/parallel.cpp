#include "vrf/core/parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

// ThreadSanitizer sees only instrumented code, and Debian's libtbb is not: the hand-over of a
// task to a worker happens inside the library, so TSan would miss the order parallel_for
// guarantees (the caller's writes before every body; every body before the return) and report
// races that cannot happen. These annotations state exactly that guarantee and no more: each
// body acquires what the caller released and releases what the caller acquires after the loop.
// Bodies do not synchronise with one another, so a race between two bodies is still reported.
#if defined(__SANITIZE_THREAD__)
#define VRF_TSAN_ANNOTATIONS 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define VRF_TSAN_ANNOTATIONS 1
#endif
#endif
#ifdef VRF_TSAN_ANNOTATIONS
extern "C" void __tsan_acquire(void* address);
extern "C" void __tsan_release(void* address);
#endif

namespace vrf {
namespace {

/// The two happens-before edges of one parallel loop, as TSan annotations (no-ops otherwise).
class LoopOrdering {
 public:
  void callerStarts() { release(&start_); }
  void bodyStarts() { acquire(&start_); }
  void bodyEnds() { release(&end_); }
  void callerResumes() { acquire(&end_); }

 private:
#ifdef VRF_TSAN_ANNOTATIONS
  static void acquire(void* token) { __tsan_acquire(token); }
  static void release(void* token) { __tsan_release(token); }
#else
  static void acquire(void*) {}
  static void release(void*) {}
#endif
  char start_ = 0, end_ = 0;
};

}  // namespace

void parallelForChunks(std::size_t count, std::size_t grain,
                       const std::function<void(std::size_t, std::size_t)>& body) {
  if (count == 0) return;
  if (grain == 0) grain = 1;
  const std::size_t chunks = (count + grain - 1) / grain;
  LoopOrdering ordering;
  ordering.callerStarts();
  // simple_partitioner with grain 1 over chunk indices: every call sees exactly one fixed chunk.
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, chunks, 1),
      [&](const tbb::blocked_range<std::size_t>& range) {
        ordering.bodyStarts();
        for (std::size_t c = range.begin(); c != range.end(); ++c) {
          const std::size_t begin = c * grain;
          const std::size_t end = begin + grain < count ? begin + grain : count;
          body(begin, end);
        }
        ordering.bodyEnds();
      },
      tbb::simple_partitioner());
  ordering.callerResumes();
}

ThreadLimit::ThreadLimit(int threads) {
  if (threads > 0)
    control_ = new tbb::global_control(tbb::global_control::max_allowed_parallelism,
                                       static_cast<std::size_t>(threads));
}

ThreadLimit::~ThreadLimit() { delete static_cast<tbb::global_control*>(control_); }

int activeThreadCount() {
  return static_cast<int>(
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

}  // namespace vrf
