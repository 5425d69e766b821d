#include "vrf/io/mapped_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>

#include "vrf/core/error.h"
#include "vrf/io/input_file.h"

namespace vrf::io {
namespace {

[[noreturn]] void failOpen(const std::filesystem::path& path, int error) {
  throwInputError(path.string(), "", "cannot open: " + std::string(std::strerror(error)));
}

std::uintptr_t pageSize() {
  static const auto size = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  return size;
}

}  // namespace

MappedFile::MappedFile(const std::filesystem::path& path) {
  requireRegularFile(path);
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) failOpen(path, errno);
  struct stat status {};
  if (fstat(fd, &status) != 0) {
    const int error = errno;
    close(fd);
    failOpen(path, error);
  }
  if (!S_ISREG(status.st_mode)) {
    close(fd);
    throwInputError(path.string(), "", "not a regular file");
  }
  size_ = static_cast<std::size_t>(status.st_size);
  if (size_ > 0) {
    void* mapped = mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
    if (mapped == MAP_FAILED) {
      const int error = errno;
      close(fd);
      failOpen(path, error);
    }
    data_ = static_cast<const char*>(mapped);
    // The readers go through the file front to back: a long read-ahead suits them.
    madvise(mapped, size_, MADV_SEQUENTIAL);
  }
  // The mapping keeps the file's pages; the descriptor is no longer needed.
  close(fd);
}

MappedFile::~MappedFile() {
  if (data_ != nullptr) munmap(const_cast<char*>(data_), size_);
}

void MappedFile::release(std::string_view range) const {
  if (range.empty() || data_ == nullptr) return;
  const auto begin = reinterpret_cast<std::uintptr_t>(range.data());
  const auto end = begin + range.size();
  const auto mapBegin = reinterpret_cast<std::uintptr_t>(data_);
  if (begin < mapBegin || end > mapBegin + size_) return;
  // Only whole pages inside the range: a page shared with bytes still to be read stays.
  const std::uintptr_t first = (begin + pageSize() - 1) & ~(pageSize() - 1);
  const std::uintptr_t last = end & ~(pageSize() - 1);
  if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_DONTNEED);
}

void MappedFile::prefetch() const {
  if (data_ != nullptr) madvise(const_cast<char*>(data_), size_, MADV_WILLNEED);
}

}  // namespace vrf::io
