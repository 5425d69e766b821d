#pragma once
/// \file Large arrays that a reader fills once: their memory is asked for in transparent huge
/// pages before it is first touched. On virtual machines a page fault can cost tens of
/// microseconds, so faulting in a gigabyte of 4 KiB pages takes seconds; 2 MiB pages take 512
/// times fewer faults. Where the kernel offers no huge pages the advice is a no-op.

#include <cstddef>
#include <vector>

namespace vrf {

/// Advises the kernel to back the whole 2 MiB pages inside [data, data + bytes) with huge pages
/// (madvise MADV_HUGEPAGE); errors are ignored, since it is only advice.
void adviseHugePages(void* data, std::size_t bytes);

/// Gives the whole 4 KiB pages inside [data, data + bytes) back to the kernel (madvise
/// MADV_DONTNEED) at once: for a large buffer consumed piece by piece, whose pieces are not read
/// again, so its resident size falls as it is consumed instead of when it is freed. The pages
/// read as zero afterwards. Small ranges skip the system call.
void releasePages(void* data, std::size_t bytes);

/// Resizes an empty `values` to `count` elements, advising huge pages between allocating the
/// storage and value-initialising it (the first touch). Small sizes skip the advice.
template <class T>
void resizeInHugePages(std::vector<T>& values, std::size_t count) {
  values.reserve(count);
  adviseHugePages(values.data(), values.capacity() * sizeof(T));
  values.resize(count);
}

}  // namespace vrf
