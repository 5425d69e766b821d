#pragma once
/// \file A mesh file mapped read-only into memory, instead of copied into a string: the readers
/// decode straight from the page cache, and the parts already decoded are handed back
/// (release()) so that a load holds the mesh it builds plus a bounded window of the file.

#include <cstddef>
#include <filesystem>
#include <string_view>

namespace vrf::io {

class MappedFile {
 public:
  /// Maps `path` (requireRegularFile first: a FIFO or device is refused before it is opened).
  /// InputError "<path>: cannot open: <reason>" when it cannot be opened or mapped.
  explicit MappedFile(const std::filesystem::path& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  /// The file's bytes; valid while the object lives. Empty for an empty file.
  std::string_view bytes() const { return {data_, size_}; }

  /// Drops this process's pages of the whole pages inside `range` (a view into bytes()) from
  /// its resident memory; they stay in the page cache and read back unchanged if used again.
  void release(std::string_view range) const;

  /// Asks the kernel to read the whole file ahead now (MADV_WILLNEED), for a reader that will
  /// touch every byte soon: the disk reads then overlap the work on the bytes already in.
  void prefetch() const;

 private:
  const char* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace vrf::io
