#pragma once
/// \file Atomic output: write to a temporary file beside the target, then rename over it, so a
/// reader (or a crashed run) never sees a half-written frame or mesh, and a failed run leaves
/// the previous file as it was. The target must be a regular file or absent: a device, FIFO,
/// directory or socket at the target is refused, never renamed over (see docs/reliability.md).

#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

namespace vrf {

/// A hidden, unique path beside `target` for scratch data of the given kind:
/// DIR/.NAME.KIND.PID.RANDOM. Same directory, so a final rename never crosses a file system;
/// the PID lets a later run recognise (and remove) the leftovers of a killed one.
std::filesystem::path siblingScratchPath(const std::filesystem::path& target, std::string_view kind);

/// Throws InputError("<target>: output: ...") when something other than a regular file (or a
/// symbolic link to one) exists at `target`: renaming over it would destroy a device node, FIFO
/// or socket, and a directory cannot take a file's place.
void requireReplaceableTarget(const std::filesystem::path& target);

/// Removes the scratch files (".NAME.tmp.PID.N", ".NAME.spool.PID.N") beside `target` whose PID
/// names no running process: what a SIGKILLed or crashed run left. Returns how many it removed.
/// Files of live processes (another run writing now) are kept.
int removeStaleScratchFiles(const std::filesystem::path& target);

/// A file that becomes visible at its final path only when commit() succeeds. If the object is
/// destroyed without commit() (an exception, an error), the temporary file is removed; on SIGINT
/// or SIGTERM the signal handler removes it (signal_cleanup.h).
class AtomicOutputFile {
 public:
  /// Checks the target (requireReplaceableTarget), sweeps stale scratch files beside it and
  /// creates the temporary; throws InputError naming the target on failure.
  explicit AtomicOutputFile(std::filesystem::path target);
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  /// Appends bytes; throws InputError naming the target on a write failure (disk full, ...).
  void write(std::span<const std::byte> bytes);
  void write(std::string_view text);

  /// Bytes written so far.
  std::uint64_t size() const { return written_; }

  /// Flushes, fsyncs and closes the temporary: everything that can fail short of the rename.
  /// A run with several outputs finishes all of them before it commits the first.
  void finish();

  /// finish(), checks the target again, and renames the temporary onto it.
  void commit();

  /// The temporary path (for libraries that want to write a path themselves).
  const std::filesystem::path& temporaryPath() const { return temporary_; }
  const std::filesystem::path& targetPath() const { return target_; }
  bool committed() const { return committed_; }

  /// For libraries that write the temporary path themselves: close our handle first.
  void closeHandle();

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  std::FILE* file_ = nullptr;
  std::uint64_t written_ = 0;
  int cleanupSlot_ = -1;
  bool finished_ = false;
  bool committed_ = false;
};

/// InputError "<path>: not a regular file (a FIFO); inputs must be regular files" unless `path`
/// is a regular file (symbolic links followed), or "<path>: cannot open: <reason>" when it does
/// not exist. io::requireRegularFile is this rule.
void requireRegularInputFile(const std::filesystem::path& path);

/// Reads a whole file into memory after requireRegularInputFile (a FIFO or device is refused
/// before it is opened); throws InputError("<path>: cannot open: <reason>") on failure.
std::string readWholeFile(const std::filesystem::path& path);

}  // namespace vrf
