// A deliberate data race between two bodies of one parallelForChunks loop: the TSan stage of
// tools/test.sh runs this and requires ThreadSanitizer to report it. It shows that the
// fork-join annotations (include/vrf/core/fork_join_ordering.h) and tools/tsan.supp do not hide
// races between loop bodies, the kind vrf's parallel code could have.
#include <chrono>
#include <cstdio>
#include <thread>

#include "vrf/core/parallel.h"

int main() {
  const vrf::ThreadLimit twoThreads(2);
  long shared = 0;  // written by every chunk without synchronisation: the race
  vrf::parallelForChunks(64, 1, [&](std::size_t, std::size_t) {
    ++shared;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));  // let a second worker take chunks
  });
  std::printf("race_canary: %ld increments\n", shared);
  return 0;
}
