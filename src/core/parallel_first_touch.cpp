#include "vrf/core/parallel_first_touch.h"

#include "vrf/core/parallel.h"

namespace vrf {

void touchPagesInParallel(void* data, std::size_t bytes) {
  constexpr std::size_t kPage = 4096;
  // Below a few MiB one thread faults the pages faster than tasks can be handed out.
  if (data == nullptr || bytes < (std::size_t{8} << 20)) return;
  auto* first = static_cast<volatile unsigned char*>(data);
  const std::size_t pages = (bytes + kPage - 1) / kPage;
  // 512 pages per chunk: one 2 MiB huge page, or 512 small ones, per task.
  parallelForChunks(pages, 512, [&](std::size_t begin, std::size_t end) {
    for (std::size_t page = begin; page < end; ++page) first[page * kPage] = 0;
  });
}

}  // namespace vrf
