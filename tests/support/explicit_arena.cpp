#include "support/explicit_arena.h"

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

namespace vrf::test {

void runInArena(int threads, const std::function<void()>& work) {
  // Without raising the global limit TBB keeps at most (cores - 1) workers, so an arena of 8 on
  // a 2-core machine would still run on 2 threads.
  const tbb::global_control allow(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  tbb::task_arena arena(threads);
  arena.execute(work);
}

}  // namespace vrf::test
