#include "vrf/core/atomic_file.h"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <random>
#include <system_error>

#include "vrf/core/error.h"
#include "vrf/core/signal_cleanup.h"

namespace vrf {
namespace {

namespace fs = std::filesystem;

std::string systemReason() { return std::strerror(errno); }

/// What is at `path` when it is not a regular file, for the refusal message.
std::string describeNonRegular(const struct stat& info) {
  if (S_ISDIR(info.st_mode)) return "a directory";
  if (S_ISCHR(info.st_mode)) return "a character device";
  if (S_ISBLK(info.st_mode)) return "a block device";
  if (S_ISFIFO(info.st_mode)) return "a FIFO";
  if (S_ISSOCK(info.st_mode)) return "a socket";
  return "not a regular file";
}

/// The PID in a scratch name's tail "PID.N" (after ".NAME.KIND."), or 0 when it is not one.
pid_t scratchOwner(std::string_view tail) {
  const std::size_t dot = tail.find('.');
  if (dot == std::string_view::npos || dot == 0 || dot + 1 == tail.size()) return 0;
  for (char c : tail.substr(dot + 1))
    if (c < '0' || c > '9') return 0;
  long pid = 0;
  const auto [end, error] = std::from_chars(tail.data(), tail.data() + dot, pid);
  if (error != std::errc() || end != tail.data() + dot || pid <= 0) return 0;
  return static_cast<pid_t>(pid);
}

bool processIsGone(pid_t pid) { return ::kill(pid, 0) != 0 && errno == ESRCH; }

}  // namespace

std::filesystem::path siblingScratchPath(const std::filesystem::path& target, std::string_view kind) {
  std::random_device device;
  // Built by appending: GCC 12 at -O3 reports a false -Wrestrict for "literal" + std::string.
  std::string name = ".";
  name += target.filename().string();
  name += '.';
  name += kind;
  name += '.';
  name += std::to_string(::getpid());
  name += '.';
  name += std::to_string(device() % 1000000u);
  return target.parent_path() / name;
}

void requireReplaceableTarget(const std::filesystem::path& target) {
  struct stat info {};
  if (::stat(target.c_str(), &info) != 0) {
    if (errno == ENOENT) return;  // nothing there yet (or a dangling link, which rename replaces)
    throwInputError(target.string(), "output", "cannot inspect the output path: " + systemReason());
  }
  if (!S_ISREG(info.st_mode))
    throwInputError(target.string(), "output",
                    "is " + describeNonRegular(info) + ", not a regular file: refusing to replace it");
}

int removeStaleScratchFiles(const std::filesystem::path& target) {
  const fs::path directory = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string prefix = ".";
  prefix += target.filename().string();
  prefix += '.';
  int removed = 0;
  std::error_code error;
  for (fs::directory_iterator it(directory, error), end; !error && it != end; it.increment(error)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string_view rest = std::string_view(name).substr(prefix.size());
    for (std::string_view kind : {std::string_view("tmp."), std::string_view("spool.")}) {
      if (rest.substr(0, kind.size()) != kind) continue;
      const pid_t owner = scratchOwner(rest.substr(kind.size()));
      std::error_code ignored;
      if (owner != 0 && owner != ::getpid() && processIsGone(owner) && fs::remove(it->path(), ignored)) ++removed;
    }
  }
  return removed;
}

AtomicOutputFile::AtomicOutputFile(std::filesystem::path target) : target_(std::move(target)) {
  requireReplaceableTarget(target_);
  removeStaleScratchFiles(target_);
  temporary_ = siblingScratchPath(target_, "tmp");
  // Registered before it exists: a signal between fopen and registration would otherwise leak it.
  cleanupSlot_ = registerTemporary(temporary_);
  file_ = std::fopen(temporary_.c_str(), "wbx");
  if (file_ == nullptr) {
    unregisterTemporary(cleanupSlot_);
    throwInputError(target_.string(), "", "cannot create output file: " + systemReason());
  }
}

AtomicOutputFile::~AtomicOutputFile() {
  if (file_ != nullptr) std::fclose(file_);
  if (!committed_) {
    std::error_code ignored;
    std::filesystem::remove(temporary_, ignored);
  }
  unregisterTemporary(cleanupSlot_);
}

void AtomicOutputFile::write(std::span<const std::byte> bytes) {
  if (file_ == nullptr) throw InternalError(target_.string() + ": write after close");
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throwInputError(target_.string(), "", "write failed: " + systemReason());
  written_ += bytes.size();
}

void AtomicOutputFile::write(std::string_view text) {
  write(std::as_bytes(std::span<const char>(text.data(), text.size())));
}

void AtomicOutputFile::closeHandle() {
  if (file_ != nullptr) {
    const bool ok = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!ok) throwInputError(target_.string(), "", "close failed: " + systemReason());
  }
}

void AtomicOutputFile::finish() {
  if (finished_) return;
  if (file_ != nullptr) {
    if (std::fflush(file_) != 0 || ::fsync(::fileno(file_)) != 0)
      throwInputError(target_.string(), "", "flush failed: " + systemReason());
    closeHandle();
  }
  finished_ = true;
}

void AtomicOutputFile::commit() {
  if (committed_) return;
  finish();
  // Again at the last moment: something may have appeared at the target while we wrote.
  requireReplaceableTarget(target_);
  std::error_code error;
  std::filesystem::rename(temporary_, target_, error);
  if (error) throwInputError(target_.string(), "", "cannot rename output into place: " + error.message());
  committed_ = true;
  unregisterTemporary(cleanupSlot_);
  cleanupSlot_ = -1;
}

namespace {

const char* fileKind(std::filesystem::file_type type) {
  switch (type) {
    case std::filesystem::file_type::directory:
      return "a directory";
    case std::filesystem::file_type::fifo:
      return "a FIFO";
    case std::filesystem::file_type::character:
      return "a character device";
    case std::filesystem::file_type::block:
      return "a block device";
    case std::filesystem::file_type::socket:
      return "a socket";
    default:
      return "not a plain file";
  }
}

}  // namespace

void requireRegularInputFile(const std::filesystem::path& path) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (error || status.type() == std::filesystem::file_type::not_found)
    throwInputError(path.string(), "",
                    "cannot open: " +
                        (error ? error : std::make_error_code(std::errc::no_such_file_or_directory)).message());
  if (status.type() != std::filesystem::file_type::regular)
    throwInputError(path.string(), "", std::string("not a regular file (") + fileKind(status.type()) +
                                           "); inputs must be regular files");
}

std::string readWholeFile(const std::filesystem::path& path) {
  // Checked before opening: opening a FIFO for reading blocks until a writer appears.
  requireRegularInputFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throwInputError(path.string(), "", "cannot open: " + systemReason());
  std::error_code error;
  const auto size = std::filesystem::file_size(path, error);
  if (error || std::filesystem::is_directory(path))
    throwInputError(path.string(), "", "not a regular file");
  std::string bytes(size, '\0');
  if (size > 0 && !in.read(bytes.data(), static_cast<std::streamsize>(size)))
    throwInputError(path.string(), "", "read failed: " + systemReason());
  return bytes;
}

}  // namespace vrf
