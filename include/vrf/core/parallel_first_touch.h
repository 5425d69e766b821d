#pragma once
/// \file Large arrays whose fresh pages are first touched by all worker threads. A fresh page is
/// zeroed by the kernel on the thread that faults it in; on a virtual machine that costs from
/// 0.1 to more than 2 s per GiB (the host may have to back the memory first), and
/// resizeInHugePages does it on one thread, inside the vector's value-initialisation. Touching
/// one byte of every 4 KiB page in parallel first moves that cost onto every thread; the
/// value-initialisation that follows then writes memory already in place (about 25 GiB/s here).

#include <cstddef>
#include <type_traits>
#include <vector>

#include "vrf/core/huge_pages.h"

namespace vrf {

/// Writes a zero byte to every 4 KiB page of [data, data + bytes), in parallel chunks.
void touchPagesInParallel(void* data, std::size_t bytes);

/// resizeInHugePages (an empty `values` to `count` elements, huge pages advised before the first
/// touch), with the first touch spread over the worker threads. Same contents: value-initialised.
template <class T>
void resizeInHugePagesTouchedInParallel(std::vector<T>& values, std::size_t count) {
  static_assert(std::is_trivially_destructible_v<T>, "the storage is written before its elements exist");
  values.reserve(count);
  adviseHugePages(values.data(), values.capacity() * sizeof(T));
  touchPagesInParallel(values.data(), values.capacity() * sizeof(T));
  values.resize(count);
}

}  // namespace vrf
