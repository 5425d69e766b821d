#pragma once
/// \file Atomic output: write to a temporary file beside the target, then rename over it, so a
/// reader (or a crashed run) never sees a half-written frame or mesh.

#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

namespace vrf {

/// A hidden, unique path beside `target` for scratch data of the given kind:
/// DIR/.NAME.KIND.PID.RANDOM. Same directory, so a final rename never crosses a file system.
std::filesystem::path siblingScratchPath(const std::filesystem::path& target, std::string_view kind);

/// A file that becomes visible at its final path only when commit() succeeds. If the object is
/// destroyed without commit() (an exception, an error), the temporary file is removed.
class AtomicOutputFile {
 public:
  explicit AtomicOutputFile(std::filesystem::path target);
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  /// Appends bytes; throws InputError naming the target on a write failure (disk full, ...).
  void write(std::span<const std::byte> bytes);
  void write(std::string_view text);

  /// Bytes written so far.
  std::uint64_t size() const { return written_; }

  /// Flushes, fsyncs and renames the temporary file onto the target.
  void commit();

  /// The temporary path (for libraries that want to write a path themselves).
  const std::filesystem::path& temporaryPath() const { return temporary_; }
  const std::filesystem::path& targetPath() const { return target_; }

  /// For libraries that write the temporary path themselves: close our handle first.
  void closeHandle();

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  std::FILE* file_ = nullptr;
  std::uint64_t written_ = 0;
  bool committed_ = false;
};

/// Reads a whole file into memory; throws InputError("<path>: cannot open: <reason>") on failure.
std::string readWholeFile(const std::filesystem::path& path);

}  // namespace vrf
