#include "vrf/core/output_plan.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

#include "vrf/core/error.h"

namespace vrf {

namespace fs = std::filesystem;

namespace {

/// Exclusive advisory locks (flock) on the directories of a commit, taken in sorted order (no
/// deadlock between two committing runs) and released on destruction. Two vrf runs committing
/// outputs in one directory thus rename their sets one after the other, never interleaved: a
/// frame's EXR and PNG always come from the same run. Nothing is created, so nothing is left.
class DirectoryLocks {
 public:
  explicit DirectoryLocks(std::vector<fs::path> directories) {
    std::sort(directories.begin(), directories.end());
    directories.erase(std::unique(directories.begin(), directories.end()), directories.end());
    for (const fs::path& directory : directories) {
      const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
      if (fd < 0) continue;  // the rename reports a missing directory
      while (::flock(fd, LOCK_EX) != 0 && errno == EINTR) {
      }
      descriptors_.push_back(fd);
    }
  }
  ~DirectoryLocks() {
    for (const int fd : descriptors_) ::close(fd);  // closing releases the lock
  }
  DirectoryLocks(const DirectoryLocks&) = delete;
  DirectoryLocks& operator=(const DirectoryLocks&) = delete;

 private:
  std::vector<int> descriptors_;
};

}  // namespace

OutputPlan::~OutputPlan() { discard(); }

OutputPlan::FileIdentity OutputPlan::identify(const fs::path& path) {
  FileIdentity identity;
  std::error_code error;
  identity.resolved = fs::weakly_canonical(fs::absolute(path, error), error);
  if (error) identity.resolved = fs::absolute(path).lexically_normal();
  struct stat info {};
  if (::stat(path.c_str(), &info) == 0) {
    identity.exists = true;
    identity.device = static_cast<std::uint64_t>(info.st_dev);
    identity.inode = static_cast<std::uint64_t>(info.st_ino);
  }
  return identity;
}

void OutputPlan::addInput(const fs::path& path) { inputs_.emplace_back(path, identify(path)); }

std::size_t OutputPlan::addOutput(const fs::path& path, std::string_view role) {
  if (path.empty()) throwInputError(role, "", "the output path is empty");
  if (!path.has_filename() || path.filename() == "." || path.filename() == "..")
    throwInputError(path.string(), role, "names a directory, not an output file");
  requireReplaceableTarget(path);
  // The parent must exist as a directory or be creatable: its nearest existing ancestor must be one.
  for (fs::path ancestor = fs::absolute(path).parent_path();; ancestor = ancestor.parent_path()) {
    std::error_code error;
    const fs::file_status status = fs::status(ancestor, error);
    if (fs::exists(status)) {
      if (!fs::is_directory(status))
        throwInputError(path.string(), role, ancestor.string() + " is not a directory: cannot create the output there");
      break;
    }
    if (ancestor == ancestor.parent_path()) break;
  }
  const FileIdentity identity = identify(path);
  for (const auto& [inputPath, input] : inputs_) {
    const bool sameFile = identity.exists && input.exists && identity.device == input.device && identity.inode == input.inode;
    if (sameFile || identity.resolved == input.resolved)
      throwInputError(path.string(), role,
                      "is the input " + inputPath.string() + " of this run: refusing to overwrite an input");
  }
  for (const Output& other : outputs_)
    if (identity.resolved == other.identity.resolved ||
        (identity.exists && other.identity.exists && identity.device == other.identity.device &&
         identity.inode == other.identity.inode))
      throwInputError(path.string(), role, "is also this run's " + other.role + " output: two outputs cannot share a path");
  outputs_.push_back({path, std::string(role), identity, nullptr});
  return outputs_.size() - 1;
}

AtomicOutputFile& OutputPlan::open(std::size_t index) {
  Output& output = outputs_.at(index);
  if (output.file && !output.file->committed()) return *output.file;
  if (output.path.has_parent_path()) {
    std::error_code error;
    fs::create_directories(output.path.parent_path(), error);
    if (error)
      throwInputError(output.path.string(), output.role, "cannot create the output directory: " + error.message());
  }
  output.file = std::make_unique<AtomicOutputFile>(output.path);
  return *output.file;
}

void OutputPlan::commit() {
  std::vector<AtomicOutputFile*> pending;
  for (Output& output : outputs_)
    if (output.file && !output.file->committed()) pending.push_back(output.file.get());
  for (AtomicOutputFile* file : pending) file->finish();
  std::vector<fs::path> directories;
  for (const AtomicOutputFile* file : pending) directories.push_back(identify(file->targetPath()).resolved.parent_path());
  const DirectoryLocks locks(std::move(directories));
  for (AtomicOutputFile* file : pending) requireReplaceableTarget(file->targetPath());
  for (AtomicOutputFile* file : pending) file->commit();
}

void OutputPlan::discard() {
  for (Output& output : outputs_)
    if (output.file && !output.file->committed()) output.file.reset();
}

}  // namespace vrf
